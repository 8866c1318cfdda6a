/* moldseg — INI scene files and key=value overrides. */
#include "moldseg/scene.h"

#include "common/fileio.h"
#include "common/ini.h"
#include "common/table.h"
#include "scene/psd.h"
#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

enum key_type {
    K_DOUBLE, K_ULONG, K_UINT, K_STRING, K_BOOL, K_INTERP, K_FILE, K_MAP, K_CSV,
    K_PSD_FILE, K_PSD_CLASSES, K_PSD_RANGE, K_PSD_BASIS, K_PSD_DRAW
};

struct key {
    const char *section, *name;
    enum key_type type;
    size_t offset;
    size_t size;          /* K_STRING: buffer size */
    double scale;         /* file value * scale = stored SI value */
    double min, max;      /* allowed range of the value as written */
    int min_open;         /* 1: min itself is not allowed */
    const char *help;
};

#define OFF(f) offsetof(struct ms_scene, f)
#define SZ(f) sizeof(((struct ms_scene *)0)->f)
#define INF HUGE_VAL

static const struct key keys[] = {
    {"case", "name", K_STRING, OFF(name), SZ(name), 0, 0, 0, 0, "label of the case"},
    {"case", "mixture", K_STRING, OFF(mixture), SZ(mixture), 0, 0, 0, 0,
     "mixture label to pick from a burnoff sheet (column 'mixture')"},
    {"export", "format", K_STRING, OFF(format), SZ(format), 0, 0, 0, 0, "importer: auto (by content), csv, moldflow (XML + .pat) or hdf5 (auto)"},
    {"export", "file", K_FILE, 0, 0, 0, 0, 0, 0,
     "an export file, relative to the scene; repeat the key for each table"},
    {"export", "map", K_MAP, 0, 0, 0, 0, 0, 0,
     "NAME=QUANTITY (fill_time, velocity, frozen, shear_rate, viscosity, temperature): read a "
     "result of another name as that quantity (Moldflow XML; repeatable)"},
    {"export", "columns", K_CSV, 0, 0, 0, 0, 0, 0,
     "CSV of another simulator: ROLE=Header [unit], ... (ROLE time, x, zeta, u, w, fill_time, "
     "frozen, shear_rate, viscosity, temperature; {zeta} or {time} in a header for a column per "
     "layer or time); none: our own layout"},
    {"export", "separator", K_CSV, 0, 0, 0, 0, 0, 0,
     "with columns: auto (',' or ';'), comma, semicolon, tab or space (auto)"},
    {"export", "decimal", K_CSV, 0, 0, 0, 0, 0, 0,
     "with columns: auto (a comma with ';'), point or comma (auto)"},
    {"export", "skip_lines", K_CSV, 0, 0, 0, 0, 0, 0,
     "with columns: lines before the header row (0)"},
    {"export", "band_percent", K_DOUBLE, OFF(import.band_fraction), 0, 1e-2, 0, 50, 1,
     "half width of the mid-width band of mesh nodes used, % of the width (5)"},
    {"geometry", "length_mm", K_DOUBLE, OFF(length_m), 0, 1e-3, 0, INF, 1, "flow length L (80)"},
    {"geometry", "width_mm", K_DOUBLE, OFF(width_m), 0, 1e-3, 0, INF, 1, "part width W (80)"},
    {"geometry", "thickness_mm", K_DOUBLE, OFF(thickness_m), 0, 1e-3, 0, INF, 1,
     "cavity thickness H (2)"},
    {"geometry", "gate_thickness_mm", K_DOUBLE, OFF(gate_thickness_m), 0, 1e-3, 0, INF, 1,
     "film gate thickness (1.0)"},
    {"geometry", "gate_length_mm", K_DOUBLE, OFF(gate_length_m), 0, 1e-3, 0, INF, 1,
     "film gate length (1.2)"},
    {"geometry", "strip_width_mm", K_DOUBLE, OFF(strip_width_m), 0, 1e-3, 0, INF, 1,
     "width of the simulated periodic strip (1.0)"},
    {"material", "glass_density_kg_m3", K_DOUBLE, OFF(glass_density_kg_m3), 0, 1, 0, INF, 1,
     "bead density (2600)"},
    {"material", "melt_density_kg_m3", K_DOUBLE, OFF(polymer_density_kg_m3), 0, 1, 0, INF, 1,
     "polymer melt density: the simulated volume is molten, so inserting and reporting use it "
     "(738, PP at 230 C)"},
    {"material", "melt_temperature_C", K_DOUBLE, OFF(melt_temperature_C), 0, 1, -273.15, INF, 1,
     "melt temperature, for its viscosity where the export has none (230, the study's)"},
    {"material", "noflow_temperature_C", K_DOUBLE, OFF(noflow_temperature_C), 0, 1, -273.15, INF,
     1, "no-flow temperature of the frozen layer's surface: the front's viscosity is the law's "
     "eta0 there (130)"},
    {"material", "cross_wlf_n", K_DOUBLE, OFF(wlf_n), 0, 1, 0, 1, 0,
     "Cross-WLF n of the melt's viscosity law (0.2895; the generated fixtures' PP)"},
    {"material", "cross_wlf_tau_star_Pa", K_DOUBLE, OFF(wlf_tau_star_Pa), 0, 1, 0, INF, 1,
     "Cross-WLF tau* (37623.5)"},
    {"material", "cross_wlf_D1_Pa_s", K_DOUBLE, OFF(wlf_D1_Pa_s), 0, 1, 0, INF, 1,
     "Cross-WLF D1 (2.17218e14)"},
    {"material", "cross_wlf_D2_K", K_DOUBLE, OFF(wlf_D2_K), 0, 1, 0, INF, 0,
     "Cross-WLF D2, the glass transition at p = 0 (263.15)"},
    {"material", "cross_wlf_D3_K_Pa", K_DOUBLE, OFF(wlf_D3_K_Pa), 0, 1, 0, INF, 0,
     "Cross-WLF D3 (0)"},
    {"material", "cross_wlf_A1", K_DOUBLE, OFF(wlf_A1), 0, 1, 0, INF, 0, "Cross-WLF A1 (32.463)"},
    {"material", "cross_wlf_A2_K", K_DOUBLE, OFF(wlf_A2_K), 0, 1, 0, INF, 0,
     "Cross-WLF A2 (51.6)"},
    {"filler", "weight_percent", K_DOUBLE, OFF(weight_fraction), 0, 1e-2, 0, 100, 1,
     "nominal filler content, wt% (required)"},
    {"filler", "diameter_um", K_DOUBLE, OFF(diameter_m), 0, 1e-6, 0, INF, 1,
     "bead diameter d of a filler of one size (required unless a size distribution is given)"},
    {"filler", "psd_file", K_PSD_FILE, 0, 0, 0, 0, 0, 0,
     "size distribution: a CSV file, relative to the scene, one row from_um,to_um,percent per "
     "sieve class (a class of zero width is one diameter; percents add up to 100 within 0.5; "
     "docs/mixtures.md); instead of diameter_um"},
    {"filler", "psd_classes", K_PSD_CLASSES, 0, 0, 0, 0, 0, 0,
     "size distribution written inline: FROM-TO:PERCENT, ... (um, %), the rows of a psd_file"},
    {"filler", "diameter_range_um", K_PSD_RANGE, 0, 0, 0, 0, 0, 0,
     "one sieve class FROM-TO (e.g. 125-250): a size distribution of one class"},
    {"filler", "psd_basis", K_PSD_BASIS, OFF(psd_basis), 0, 0, 0, 0, 0,
     "what a class's percent is a share of: the filler's mass (a sieve analysis) or its bead "
     "count (mass)"},
    {"filler", "psd_draw", K_PSD_DRAW, OFF(psd_draw), 0, 0, 0, 0, 0,
     "diameters within a class: uniform in d by the basis, or log_uniform (uniform in ln d) "
     "(uniform)"},
    {"process", "injection_rate_cm3_s", K_DOUBLE, OFF(injection_rate_m3_s), 0, 1e-6, 0, INF, 1,
     "injection rate Q; checks the export's flow rate (optional)"},
    {"process", "flow_tolerance_percent", K_DOUBLE, OFF(flow_tolerance), 0, 1e-2, 0, 100, 1,
     "allowed deviation of the export's flow rate from Q (5)"},
    {"numerics", "seed", K_ULONG, OFF(seed), 0, 1, 0, 4294967295.0, 0, "random seed (1)"},
    {"numerics", "seeds", K_UINT, OFF(seeds), 0, 1, 1, 1000, 0,
     "runs with seeds seed, seed + 1, ...: mean and standard error over them (1)"},
    {"numerics", "threads", K_UINT, OFF(threads), 0, 1, 0, 1024, 0,
     "threads: one per seed at once, more split each run's per-bead work and pair visits (same bytes); 0 = one per seed up to the cores, none inside a run (0)"},
    {"numerics", "scheme", K_STRING, OFF(scheme), SZ(scheme), 0, 0, 0, 0,
     "time-step scheme: method (Eq. 2, the reference) or stokes (inertialess beads, overlaps "
     "resolved in position, step from the shear rate)"},
    {"numerics", "relative_step", K_DOUBLE, OFF(relative_step), 0, 1, 0, 1, 1,
     "stokes scheme: largest motion of neighbours past each other per step, in d; dt = this / "
     "the cavity's largest shear rate, the gate beads in substeps (0.2)"},
    {"numerics", "collisions_per_step", K_DOUBLE, OFF(collisions_per_step), 0, 1, 0, 1, 0,
     "stokes scheme: new neighbours a bead meets per step at the cavity's largest shear rate "
     "(Smoluchowski's (8/pi) phi_v gamma dt); dt is the smallest of the bounds; 0 = this "
     "bound off (0)"},
    {"numerics", "meetings_per_step", K_DOUBLE, OFF(meetings_per_step), 0, 1, 0, 1, 0,
     "stokes scheme: new neighbours a bead meets per step while it touches another, at the "
     "cavity's largest shear rate ((8/pi) phi_v^2 gamma dt); dt is the smallest of the bounds; "
     "0 = this bound off (0.01)"},
    {"numerics", "sort_every", K_UINT, OFF(sort_every), 0, 1, 0, 1000000, 0,
     "the bead arrays are put in the order of the cell list every this many pair-list rebuilds, "
     "so that neighbours in space are neighbours in memory (the order of the contacts' visits "
     "and of the jumps follows: results differ within the seeds' noise); 0 = never, insertion "
     "order (8)"},
    {"numerics", "simd", K_BOOL, OFF(simd), 0, 0, 0, 0, 0,
     "the pair search's candidate test eight at a time with AVX-512 where the processor has "
     "AVX-512F and VL; off = the plain loop everywhere (the same pairs, the same bytes) (on)"},
    {"numerics", "overlap_cap_percent", K_DOUBLE, OFF(overlap_cap), 0, 1e-2, 0, 50, 0,
     "method scheme: bead-bead overlaps above this % of d are moved back to it after each step "
     "(the stiffness rule's design overlap); 0 = the springs alone (5)"},
    {"numerics", "capture", K_STRING, OFF(capture), SZ(capture), 0, 0, 0, 0,
     "reading of the frozen layer: wall (a moving wall, race of front and roll-out), depth "
     "(a wall, e >= theta r: the method's), engulf (no wall: embedded with the front, stays at "
     "theta r) or balance (no wall: captured or torn out by the moment balance about the rim; "
     "default)"},
    {"numerics", "theta", K_DOUBLE, OFF(theta), 0, 1, 0, 2, 1, "capture depth in radii (1)"},
    {"numerics", "rollout_c", K_DOUBLE, OFF(rollout_c), 0, 1, 0, INF, 1,
     "roll-out speed c gamma_w r of a bead on the frozen front, wall reading (0.5)"},
    {"numerics", "tearout_hold_c", K_DOUBLE, OFF(tearout_hold_c), 0, 1, 0, INF, 1,
     "balance reading: the front's resistance to the roll about the rim over its anchor, 14 pi "
     "mu_f r^3 times the embedded share (1)"},
    {"numerics", "tearout_melt_c", K_DOUBLE, OFF(tearout_melt_c), 0, 1, 0, INF, 1,
     "balance reading: the melt's resistance to the roll over the same anchor with mu (1)"},
    {"numerics", "theta_shear_rate_1_s", K_DOUBLE, OFF(theta_shear_rate_1_s), 0, 1, 0, INF, 0,
     "shear rate at the frozen surface above which theta holds in full; below it theta(gamma_w) "
     "falls (moment balance, docs/method.md); 0 = theta fixed (0)"},
    {"numerics", "frozen_sqrt_time", K_BOOL, OFF(frozen_sqrt_time), 0, 0, 0, 0, 0,
     "frozen fraction between frames linear in sqrt(t - t_fill), the conduction law (on); off: "
     "linear in t"},
    {"numerics", "continuity", K_BOOL, OFF(continuity), 0, 0, 0, 0, 0,
     "derive w from continuity where the export has none (on)"},
    {"numerics", "interpolation", K_INTERP, OFF(interp), 0, 0, 0, 0, 0,
     "field interpolation in time: linear or hold (linear)"},
    {"numerics", "stiffness_N_m", K_DOUBLE, OFF(stiffness_N_m), 0, 1, 0, INF, 0,
     "contact stiffness k; 0 = m (v_c / (0.05 d))^2 (0)"},
    {"numerics", "time_step_s", K_DOUBLE, OFF(time_step_s), 0, 1, 0, INF, 0,
     "time step; 0 = Eq. (2) 0.3 sqrt(m/k) (0)"},
    {"numerics", "characteristic_speed_m_s", K_DOUBLE, OFF(characteristic_speed_m_s), 0, 1, 0, INF,
     0, "v_c of the stiffness rule; 0 = largest speed in the export (0)"},
    {"numerics", "end_time_s", K_DOUBLE, OFF(end_time_s), 0, 1, 0, INF, 0,
     "stop time; 0 = end of fill (0)"},
    {"numerics", "contacts", K_BOOL, OFF(contacts), 0, 0, 0, 0, 0, "particle contacts on/off (on)"},
    {"numerics", "freezing", K_BOOL, OFF(freezing), 0, 0, 0, 0, 0,
     "frozen layer acts on the beads (capture and tear-out) on/off (on)"},
    {"numerics", "fountain", K_BOOL, OFF(fountain), 0, 0, 0, 0, 0,
     "fountain deposition at the front on/off (on)"},
    {"numerics", "tracer", K_BOOL, OFF(tracer), 0, 0, 0, 0, 0,
     "beads as point tracers: no contacts, walls or frozen layer, no wall margin (off)"},
    {"numerics", "bins", K_UINT, OFF(bins), 0, 1, 1, 1000, 0, "report bins along x (4)"},
    {"report", "thickness_bins", K_UINT, OFF(thickness_bins), 0, 1, 1, 1000, 0,
     "bins of |zeta| (0 mid-plane, 1 wall) of each quarter's through-thickness profile (10)"},
};

#define N_KEYS (sizeof keys / sizeof keys[0])

/* The range a number must be in, as written ("> 0", ">= 1 and <= 1000"):
 * the same words in the refusal and in the help. */
static void range_text(const struct key *k, char *buf, size_t n)
{
    int at = snprintf(buf, n, "%s %.10g", k->min_open ? ">" : ">=", k->min);
    if (k->max < INF && at > 0 && (size_t)at < n)
        snprintf(buf + at, n - (size_t)at, " and <= %.10g", k->max);
}

/* A number's unit is the end of its key's name (length_mm, theta_shear_rate_1_s);
 * keys in d, radii or counts have none. */
static const char *unit_of(const char *name)
{
    static const char *const units[][2] = {
        {"_cm3_s", "cm3/s"}, {"_kg_m3", "kg/m3"}, {"_N_m", "N/m"}, {"_m_s", "m/s"},
        {"_1_s", "1/s"},     {"_mm", "mm"},       {"_um", "um"},   {"_percent", "%"},
        {"_Pa_s", "Pa s"},   {"_K_Pa", "K/Pa"},   {"_Pa", "Pa"},   {"_K", "K"},
        {"_C", "C"},         {"_s", "s"},
    };
    size_t ln = strlen(name);
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++) {
        size_t ls = strlen(units[i][0]);
        if (ln > ls && strcmp(name + ln - ls, units[i][0]) == 0)
            return units[i][1];
    }
    return "";
}

size_t ms_scene_keys(const struct ms_scene_key_info **out)
{
    static struct ms_scene_key_info info[N_KEYS];
    static char ranges[N_KEYS][64];
    for (size_t i = 0; i < N_KEYS; i++) {
        const struct key *k = &keys[i];
        info[i].section = k->section;
        info[i].key = k->name;
        info[i].help = k->help;
        info[i].unit = "";
        info[i].range = "";
        switch (k->type) {
        case K_DOUBLE:
            info[i].real = 1;
            info[i].min = k->min;
            info[i].max = k->max;
            info[i].min_open = k->min_open;
            /* fall through */
        case K_ULONG:
        case K_UINT:
            info[i].unit = unit_of(k->name);
            range_text(k, ranges[i], sizeof ranges[i]);
            if (k->type != K_DOUBLE)
                strncat(ranges[i], ", whole", sizeof ranges[i] - strlen(ranges[i]) - 1);
            info[i].range = ranges[i];
            break;
        case K_BOOL: info[i].range = "on or off"; break;
        case K_INTERP: info[i].range = "linear or hold"; break;
        case K_PSD_BASIS: info[i].range = "mass or number"; break;
        case K_PSD_DRAW: info[i].range = "uniform or log_uniform"; break;
        case K_PSD_RANGE:
            info[i].unit = unit_of(k->name);
            info[i].range = "FROM-TO, 0 < FROM <= TO";
            break;
        default: break;
        }
    }
    *out = info;
    return N_KEYS;
}

void ms_scene_init(struct ms_scene *s)
{
    memset(s, 0, sizeof *s);
    strcpy(s->format, "auto");
    s->length_m = MS_DEFAULT_LENGTH_M;
    s->width_m = MS_DEFAULT_WIDTH_M;
    s->thickness_m = MS_DEFAULT_THICKNESS_M;
    s->gate_thickness_m = MS_DEFAULT_GATE_THICKNESS_M;
    s->gate_length_m = MS_DEFAULT_GATE_LENGTH_M;
    s->strip_width_m = MS_DEFAULT_STRIP_WIDTH_M;
    s->glass_density_kg_m3 = MS_DEFAULT_GLASS_DENSITY_KG_M3;
    s->polymer_density_kg_m3 = MS_DEFAULT_MELT_DENSITY_KG_M3;
    s->flow_tolerance = MS_DEFAULT_FLOW_TOLERANCE;
    s->seed = 1;
    strcpy(s->scheme, "method");
    strcpy(s->capture, "balance");
    s->theta = MS_DEFAULT_THETA;
    s->interp = MS_INTERP_LINEAR;
    s->contacts = s->freezing = s->fountain = s->continuity = s->frozen_sqrt_time = 1;
    s->rollout_c = MS_DEFAULT_ROLLOUT_C;
    s->tearout_hold_c = MS_DEFAULT_TEAROUT_HOLD_C;
    s->tearout_melt_c = MS_DEFAULT_TEAROUT_MELT_C;
    s->melt_temperature_C = MS_FIXTURE_MELT_TEMPERATURE_K - 273.15;
    s->noflow_temperature_C = MS_FIXTURE_NOFLOW_TEMPERATURE_K - 273.15;
    s->wlf_n = MS_FIXTURE_CROSS_WLF_N;
    s->wlf_tau_star_Pa = MS_FIXTURE_CROSS_WLF_TAU_STAR_PA;
    s->wlf_D1_Pa_s = MS_FIXTURE_CROSS_WLF_D1_PA_S;
    s->wlf_D2_K = MS_FIXTURE_CROSS_WLF_D2_K;
    s->wlf_D3_K_Pa = MS_FIXTURE_CROSS_WLF_D3_K_PA;
    s->wlf_A1 = MS_FIXTURE_CROSS_WLF_A1;
    s->wlf_A2_K = MS_FIXTURE_CROSS_WLF_A2_K;
    s->relative_step = MS_DEFAULT_RELATIVE_STEP;
    s->collisions_per_step = MS_DEFAULT_COLLISIONS_PER_STEP;
    s->meetings_per_step = MS_DEFAULT_MEETINGS_PER_STEP;
    s->overlap_cap = MS_DEFAULT_OVERLAP_CAP;
    s->sort_every = MS_DEFAULT_SORT_EVERY;
    s->simd = 1;
    s->bins = 4;
    s->thickness_bins = MS_DEFAULT_THICKNESS_BINS;
    s->seeds = 1;
}

static const struct key *find_key(const char *section, const char *name)
{
    for (size_t i = 0; i < N_KEYS; i++)
        if (strcasecmp(keys[i].section, section) == 0 && strcasecmp(keys[i].name, name) == 0)
            return &keys[i];
    return NULL;
}

static int section_known(const char *section)
{
    for (size_t i = 0; i < N_KEYS; i++)
        if (strcasecmp(keys[i].section, section) == 0)
            return 1;
    return 0;
}


/* Store one value. On failure writes a message without location into msg
 * and returns MS_ERR_INPUT. */
static int assign(struct ms_scene *s, const char *section, const char *name, const char *value,
                  char *msg, size_t nmsg)
{
    const struct key *k = find_key(section, name);
    if (!k) {
        if (!section_known(section))
            snprintf(msg, nmsg, "unknown section [%s]", section);
        else
            snprintf(msg, nmsg, "unknown key '%s' in [%s]", name, section);
        return MS_ERR_INPUT;
    }
    char *base = (char *)s + k->offset;
    double v;
    switch (k->type) {
    case K_STRING:
        if (strlen(value) >= k->size) {
            snprintf(msg, nmsg, "[%s] %s: value longer than %zu characters", section, name,
                     k->size - 1);
            return MS_ERR_INPUT;
        }
        strcpy(base, value);
        return MS_OK;
    case K_FILE:
        if (s->n_files == MS_SCENE_MAX_FILES) {
            snprintf(msg, nmsg, "[export] file: more than %d files", MS_SCENE_MAX_FILES);
            return MS_ERR_INPUT;
        }
        if (value[0] == '\0') {
            snprintf(msg, nmsg, "[export] file: empty path");
            return MS_ERR_INPUT;
        }
        char resolved[sizeof s->files[0]];
        if (ms_path_beside(s->path, value, resolved, sizeof resolved)) {
            snprintf(msg, nmsg, "[export] file: path too long");
            return MS_ERR_INPUT;
        }
        memcpy(s->files[s->n_files], resolved, sizeof resolved);
        s->n_files++;
        return MS_OK;
    case K_MAP: {
        /* the importer's message, after its key's section: "[export] map = ..." */
        int at = snprintf(msg, nmsg, "[export] ");
        size_t off = at > 0 && (size_t)at < nmsg ? (size_t)at : 0;
        if (ms_import_options_add_map(&s->import, value, msg + off, nmsg - off))
            return MS_ERR_INPUT;
        return MS_OK;
    }
    case K_CSV: {
        int at = snprintf(msg, nmsg, "[export] ");
        size_t off = at > 0 && (size_t)at < nmsg ? (size_t)at : 0;
        if (ms_import_options_set_csv(&s->import, name, value, msg + off, nmsg - off))
            return MS_ERR_INPUT;
        return MS_OK;
    }
    case K_PSD_FILE: {
        char resolved[4096];
        if (value[0] == '\0' || ms_path_beside(s->path, value, resolved, sizeof resolved)) {
            snprintf(msg, nmsg, "[filler] psd_file: %s path", value[0] ? "too long a" : "empty");
            return MS_ERR_INPUT;
        }
        int at = snprintf(msg, nmsg, "[filler] psd_file: ");
        size_t off = at > 0 && (size_t)at < nmsg ? (size_t)at : 0;
        return ms_psd_read_file(s, resolved, msg + off, nmsg - off) ? MS_ERR_INPUT : MS_OK;
    }
    case K_PSD_CLASSES: return ms_psd_read_inline(s, value, msg, nmsg);
    case K_PSD_RANGE: return ms_psd_read_range(s, value, msg, nmsg);
    case K_PSD_BASIS:
    case K_PSD_DRAW: {
        const char *a = k->type == K_PSD_BASIS ? "mass" : "uniform";
        const char *b = k->type == K_PSD_BASIS ? "number" : "log_uniform";
        if (!strcasecmp(value, a))
            *(int *)base = 0;
        else if (!strcasecmp(value, b))
            *(int *)base = 1;
        else {
            snprintf(msg, nmsg, "[%s] %s = %s: expected %s or %s", section, name, value, a, b);
            return MS_ERR_INPUT;
        }
        return MS_OK;
    }
    case K_BOOL:
        if (!strcasecmp(value, "on") || !strcasecmp(value, "true") || !strcmp(value, "1") ||
            !strcasecmp(value, "yes"))
            *(int *)base = 1;
        else if (!strcasecmp(value, "off") || !strcasecmp(value, "false") || !strcmp(value, "0") ||
                 !strcasecmp(value, "no"))
            *(int *)base = 0;
        else {
            snprintf(msg, nmsg, "[%s] %s = %s: expected on or off", section, name, value);
            return MS_ERR_INPUT;
        }
        return MS_OK;
    case K_INTERP:
        if (!strcasecmp(value, "linear"))
            *(enum ms_interp *)base = MS_INTERP_LINEAR;
        else if (!strcasecmp(value, "hold"))
            *(enum ms_interp *)base = MS_INTERP_HOLD;
        else {
            snprintf(msg, nmsg, "[%s] %s = %s: expected linear or hold", section, name, value);
            return MS_ERR_INPUT;
        }
        return MS_OK;
    case K_DOUBLE:
    case K_ULONG:
    case K_UINT:
        if (ms_parse_number(value, 0, &v) != 0) {
            snprintf(msg, nmsg, "[%s] %s = '%s': not a number", section, name, value);
            return MS_ERR_INPUT;
        }
        if (v < k->min || (k->min_open && v == k->min) || v > k->max) {
            char range[96];
            range_text(k, range, sizeof range);
            snprintf(msg, nmsg, "[%s] %s = %s: out of range, must be %s", section, name, value,
                     range);
            return MS_ERR_INPUT;
        }
        if (k->type != K_DOUBLE && v != floor(v)) {
            snprintf(msg, nmsg, "[%s] %s = %s: must be a whole number", section, name, value);
            return MS_ERR_INPUT;
        }
        if (k->type == K_DOUBLE)
            *(double *)base = v * k->scale;
        else if (k->type == K_ULONG)
            *(unsigned long *)base = (unsigned long)v;
        else
            *(unsigned *)base = (unsigned)v;
        return MS_OK;
    }
    return MS_ERR_INPUT;
}

struct ini_ctx {
    struct ms_scene *s;
    char msg[1024];
    int failed;
    unsigned char seen[N_KEYS]; /* keys set so far in this file */
    const char *psd_key;        /* the key that gave the size distribution, NULL: none yet */
};

static int on_ini(void *user, size_t line, const char *section, const char *name,
                  const char *value)
{
    struct ini_ctx *c = user;
    (void)line;
    if (!name)
        return 1; /* a [section] line: its keys are checked one by one */
    if (c->failed)
        return 1; /* only the first error is reported */
    /* a key given twice is an error (the second would silently win), except
     * the repeatable [export] file and map */
    const struct key *k = find_key(section, name);
    if (k && k->type != K_FILE && k->type != K_MAP) {
        size_t i = (size_t)(k - keys);
        if (c->seen[i]) {
            snprintf(c->msg, sizeof c->msg, "[%s] %s is given twice (it is set on an earlier line)",
                     k->section, k->name);
            c->failed = 1;
            return 0;
        }
        c->seen[i] = 1;
        int psd = k->type == K_PSD_FILE || k->type == K_PSD_CLASSES || k->type == K_PSD_RANGE;
        if (psd && c->psd_key) {
            snprintf(c->msg, sizeof c->msg,
                     "[filler] %s and %s both give the size distribution: keep one", c->psd_key,
                     k->name);
            c->failed = 1;
            return 0;
        }
        if (psd)
            c->psd_key = k->name;
    }
    if (assign(c->s, section, name, value, c->msg, sizeof c->msg)) {
        c->failed = 1;
        return 0;
    }
    return 1;
}

int ms_scene_load(struct ms_scene *s, const char *path)
{
    if (strlen(path) >= sizeof s->path)
        return ms_error(MS_ERR_INPUT, "%s: path too long", path);
    strcpy(s->path, path);
    size_t len;
    char *text = ms_file_read_all(path, &len);
    if (!text)
        return ms_error(ms_file_status(errno), "the scene file %s", ms_error_message());
    if (memchr(text, '\0', len)) {
        free(text);
        return ms_error(MS_ERR_INPUT, "%s: a NUL byte: not a text scene file", path);
    }
    struct ini_ctx c = {.s = s};
    int handler_failed;
    size_t line = ms_ini_parse(text, on_ini, &c, &handler_failed);
    free(text);
    if (line > 0 && handler_failed)
        return ms_error(MS_ERR_INPUT, "%s:%zu: %s", path, line, c.msg);
    if (line > 0)
        return ms_error(MS_ERR_INPUT, "%s:%zu: not an INI line (expected [section] or key = value)",
                        path, line);
    return MS_OK;
}

int ms_scene_set(struct ms_scene *s, const char *assignment)
{
    const char *dot = strchr(assignment, '.');
    const char *eq = strchr(assignment, '=');
    if (!dot || !eq || dot > eq || dot == assignment || eq == dot + 1)
        return ms_error(MS_ERR_INPUT, "--set '%s': expected section.key=value", assignment);
    char section[64], name[64];
    size_t ns = (size_t)(dot - assignment), nn = (size_t)(eq - dot - 1);
    if (ns >= sizeof section || nn >= sizeof name)
        return ms_error(MS_ERR_INPUT, "--set '%s': section or key too long", assignment);
    memcpy(section, assignment, ns);
    section[ns] = '\0';
    memcpy(name, dot + 1, nn);
    name[nn] = '\0';
    char msg[1024];
    /* a long value shown cut (the reason must fit in the message) */
    int shown = (int)strlen(assignment) > 120 ? 100 : (int)strlen(assignment);
    if (assign(s, section, name, eq + 1, msg, sizeof msg))
        return ms_error(MS_ERR_INPUT, "--set '%.*s%s': %s", shown, assignment,
                        shown < (int)strlen(assignment) ? "..." : "", msg);
    return MS_OK;
}

int ms_scene_validate(const struct ms_scene *s)
{
    const char *where = s->path[0] ? s->path : "scene";
    if (s->n_files == 0)
        return ms_error(MS_ERR_INPUT, "%s: [export] needs at least one 'file = ...'", where);
    if (!(s->weight_fraction > 0))
        return ms_error(MS_ERR_INPUT, "%s: [filler] weight_percent is required", where);
    if (!(s->weight_fraction < 1))
        return ms_error(MS_ERR_INPUT, "%s: [filler] weight_percent must be below 100", where);
    if (s->n_classes > 0 && s->diameter_m > 0)
        return ms_error(MS_ERR_INPUT,
                        "%s: [filler] diameter_um = %g and a size distribution are both given: "
                        "keep one", where, s->diameter_m * 1e6);
    if (s->n_classes > 0) {
        double top = 0.0;
        for (size_t k = 0; k < s->n_classes; k++)
            top = fmax(top, s->classes[k].to_m);
        if (!(top < s->gate_thickness_m))
            return ms_error(MS_ERR_INPUT,
                            "%s: [filler] the size distribution's largest diameter %g um does "
                            "not fit the gate (%g um thick)",
                            where, top * 1e6, s->gate_thickness_m * 1e6);
    } else if (!(s->diameter_m > 0))
        return ms_error(MS_ERR_INPUT,
                        "%s: [filler] diameter_um (or a size distribution: psd_file, "
                        "diameter_range_um) is required", where);
    if (!(s->gate_thickness_m <= s->thickness_m))
        return ms_error(MS_ERR_INPUT,
                        "%s: [geometry] gate_thickness_mm = %g is thicker than thickness_mm = %g",
                        where, s->gate_thickness_m * 1e3, s->thickness_m * 1e3);
    if (s->n_classes == 0 && !(s->diameter_m < s->gate_thickness_m))
        return ms_error(MS_ERR_INPUT,
                        "%s: [filler] diameter_um = %g does not fit the gate (%g um thick)", where,
                        s->diameter_m * 1e6, s->gate_thickness_m * 1e6);
    if (!(s->strip_width_m <= s->width_m))
        return ms_error(MS_ERR_INPUT, "%s: [geometry] strip_width_mm = %g is wider than the part",
                        where, s->strip_width_m * 1e3);
    return MS_OK;
}

/* A value as written in a scene: the shortest of %.15g / %.17g that reads
 * back (times the key's scale) to the stored SI value exactly. */
static void format_value(double si, double scale, char *out, size_t n)
{
    double v = si / scale;
    snprintf(out, n, "%.15g", v);
    if (strtod(out, NULL) * scale != si)
        snprintf(out, n, "%.17g", v);
}

int ms_scene_describe(const struct ms_scene *s, char *buf, size_t n)
{
    size_t used = 0;
    buf[0] = '\0';
#define PUT(...) \
    do { \
        int w_ = snprintf(buf + used, n - used, __VA_ARGS__); \
        if (w_ < 0 || (size_t)w_ >= n - used) \
            return ms_error(MS_ERR_INPUT, "scene: description longer than %zu bytes", n); \
        used += (size_t)w_; \
    } while (0)
    for (size_t i = 0; i < N_KEYS; i++) {
        const struct key *k = &keys[i];
        const char *base = (const char *)s + k->offset;
        char v[64];
        switch (k->type) {
        case K_FILE:
            break; /* the export's identity, not its paths (ms_export_files_identity) */
        case K_MAP:
            for (size_t m = 0; m < s->import.n_map; m++)
                PUT("[export] map = %s=%s\n", s->import.map_name[m],
                    ms_quantity_name(s->import.map_quantity[m]));
            break;
        case K_CSV: {
            char text[2048];
            ms_import_options_get_csv(&s->import, k->name, text, sizeof text);
            PUT("[export] %s = %s\n", k->name, text);
            break;
        }
        case K_PSD_FILE:
        case K_PSD_RANGE:
            break; /* the classes they gave: psd_classes */
        case K_PSD_CLASSES:
            /* only with a distribution: a one-size scene's text is as before */
            for (size_t c = 0; c < s->n_classes; c++)
                PUT("%s%.17g-%.17g:%.17g%s", c ? ", " : "[filler] psd_classes = ",
                    s->classes[c].from_m * 1e6, s->classes[c].to_m * 1e6,
                    100.0 * s->classes[c].share, c + 1 == s->n_classes ? "\n" : "");
            break;
        case K_PSD_BASIS:
        case K_PSD_DRAW:
            if (s->n_classes)
                PUT("[filler] %s = %s\n", k->name,
                    *(const int *)base ? (k->type == K_PSD_BASIS ? "number" : "log_uniform")
                                       : (k->type == K_PSD_BASIS ? "mass" : "uniform"));
            break;
        case K_STRING: PUT("[%s] %s = %s\n", k->section, k->name, base); break;
        case K_BOOL:
            if (strcmp(k->name, "simd") == 0)
                break; /* the same bytes either way, as threads */
            PUT("[%s] %s = %s\n", k->section, k->name, *(const int *)base ? "on" : "off");
            break;
        case K_INTERP:
            PUT("[%s] %s = %s\n", k->section, k->name,
                *(const enum ms_interp *)base == MS_INTERP_HOLD ? "hold" : "linear");
            break;
        case K_ULONG:
            PUT("[%s] %s = %lu\n", k->section, k->name, *(const unsigned long *)base);
            break;
        case K_UINT:
            if (strcmp(k->name, "threads") == 0)
                break; /* the same bytes for any count */
            PUT("[%s] %s = %u\n", k->section, k->name, *(const unsigned *)base);
            break;
        case K_DOUBLE:
            format_value(*(const double *)base, k->scale, v, sizeof v);
            PUT("[%s] %s = %s\n", k->section, k->name, v);
            break;
        }
    }
#undef PUT
    return MS_OK;
}
