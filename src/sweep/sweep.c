/* moldseg — campaigns: cases x seeds, on local cores or in shards (sweep.h). */
#include "moldseg/sweep.h"

#include "sweep/sweep_private.h"

#include "common/fileio.h"
#include "common/ini.h"
#include "common/jobs.h"
#include "common/stats.h"
#include "moldseg/error.h"
#include "moldseg/import.h"
#include "moldseg/run.h"
#include "moldseg/scene.h"
#include "ms_config.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_SETS 64      /* [campaign] set lines */
#define MAX_ENTRIES 64   /* entries of one axis */

struct entry {
    char label[MS_SWEEP_LABEL_MAX];
    char value[4096];    /* the assignments as written */
    size_t line;
};

struct axis {
    char name[64];
    size_t line;
    size_t n;
    struct entry e[MAX_ENTRIES];
};

/* What the file says, before the cases are made. */
struct campaign_file {
    const char *path;
    char name[MS_SWEEP_LABEL_MAX];
    char scene[4096], measured[4096], sheet[MS_BURNOFF_LABEL_MAX];
    size_t scene_line, measured_line;
    unsigned long seed;
    unsigned seeds;
    size_t nsets;
    char sets[MAX_SETS][1024];
    size_t set_lines[MAX_SETS];
    size_t naxes;
    struct axis *axes;   /* MS_SWEEP_MAX_AXES */
    char msg[1024];
    int seen_campaign, seen_name, seen_scene, seen_measured, seen_sheet, seen_seed, seen_seeds;
};

/* Per case: its effective scene (seed fields fixed) for the runs, and the
 * field caches of the runs so far, kept for the next run (a fit runs the
 * same campaign many times; reading an export costs about 0.4 s). */
struct sweep_priv {
    struct ms_scene *scenes;
    ms_fields **fields;  /* per case (shared pointers), NULL: not loaded */
    ms_fields **owned;   /* the distinct caches, nowned of them */
    size_t nowned, ncases;
};

static void trim_copy(char *dst, size_t n, const char *s, size_t len)
{
    while (len && (*s == ' ' || *s == '\t')) {
        s++;
        len--;
    }
    while (len && (s[len - 1] == ' ' || s[len - 1] == '\t'))
        len--;
    if (len >= n)
        len = n - 1;
    memcpy(dst, s, len);
    dst[len] = '\0';
}

static int parse_unsigned(const char *v, unsigned long max, unsigned long *out)
{
    char *end;
    if (!*v || *v == '-')
        return 0;
    unsigned long x = strtoul(v, &end, 10);
    if (*end || x > max)
        return 0;
    *out = x;
    return 1;
}

/* Copy a value into a field of n bytes; 0 (and the message) when it does
 * not fit, which would change its meaning. */
static int fits(struct campaign_file *f, char *dst, size_t n, const char *v, const char *what)
{
    int w = snprintf(dst, n, "%s", v);
    if (w < 0 || (size_t)w >= n) {
        snprintf(f->msg, sizeof f->msg, "%s is too long (at most %zu characters)", what, n - 1);
        return 0;
    }
    return 1;
}

/* The keys a campaign sets itself (each job is one seed on one thread):
 * the one `assignment` (KEY or KEY=VALUE) sets, or NULL. */
static const char *campaign_key(const char *assignment)
{
    static const char *const own[] = {"numerics.seeds", "numerics.seed", "numerics.threads"};
    const char *p = assignment;
    while (*p == ' ')
        p++;
    for (size_t k = 0; k < sizeof own / sizeof own[0]; k++) {
        size_t n = strlen(own[k]);
        if (strncmp(p, own[k], n) == 0 && (p[n] == '=' || p[n] == ' ' || p[n] == '\0'))
            return own[k];
    }
    return NULL;
}

#define CAMPAIGN_KEY_MSG "%s is the campaign's own (each job is one seed on one thread): use " \
                         "[campaign] seed and seeds"

static int campaign_owns(struct campaign_file *f, const char *assignment, const char *where)
{
    const char *key = campaign_key(assignment);
    if (key)
        snprintf(f->msg, sizeof f->msg, "%s: " CAMPAIGN_KEY_MSG, where, key);
    return key != NULL;
}

/* INI handler of a campaign file: [campaign] keys, [axis NAME] entries. */
static int on_line(void *user, size_t line, const char *section, const char *name,
                   const char *value)
{
    struct campaign_file *f = user;
    int is_axis = strncmp(section, "axis ", 5) == 0 && section[5];
    if (!name) { /* a [section] line */
        if (strcmp(section, "campaign") == 0) {
            if (f->seen_campaign++) {
                snprintf(f->msg, sizeof f->msg, "[campaign] is given twice");
                return 0;
            }
            return 1;
        }
        if (!is_axis) {
            snprintf(f->msg, sizeof f->msg,
                     "unknown section [%s] (a campaign has [campaign] and [axis NAME] sections)",
                     section);
            return 0;
        }
        const char *an = section + 5;
        for (size_t i = 0; i < f->naxes; i++)
            if (strcmp(f->axes[i].name, an) == 0) {
                snprintf(f->msg, sizeof f->msg, "[axis %s] is given twice (line %zu)", an,
                         f->axes[i].line);
                return 0;
            }
        if (f->naxes == MS_SWEEP_MAX_AXES) {
            snprintf(f->msg, sizeof f->msg, "more than %d axes", MS_SWEEP_MAX_AXES);
            return 0;
        }
        struct axis *a = &f->axes[f->naxes++];
        memset(a, 0, sizeof *a);
        a->line = line;
        return fits(f, a->name, sizeof a->name, an, "an axis name");
    }
    if (strcmp(section, "campaign") == 0) {
        int *seen = NULL;
        if (strcmp(name, "name") == 0) {
            seen = &f->seen_name;
            if (!fits(f, f->name, sizeof f->name, value, "[campaign] name"))
                return 0;
        } else if (strcmp(name, "scene") == 0) {
            seen = &f->seen_scene;
            if (!fits(f, f->scene, sizeof f->scene, value, "[campaign] scene"))
                return 0;
        } else if (strcmp(name, "measured") == 0) {
            seen = &f->seen_measured;
            if (!fits(f, f->measured, sizeof f->measured, value, "[campaign] measured"))
                return 0;
        } else if (strcmp(name, "sheet") == 0) {
            seen = &f->seen_sheet;
            if (!fits(f, f->sheet, sizeof f->sheet, value, "[campaign] sheet"))
                return 0;
        } else if (strcmp(name, "seed") == 0) {
            seen = &f->seen_seed;
            if (!parse_unsigned(value, 4294967295ul, &f->seed)) {
                snprintf(f->msg, sizeof f->msg,
                         "[campaign] seed = '%s': a whole number 0-4294967295", value);
                return 0;
            }
        } else if (strcmp(name, "seeds") == 0) {
            seen = &f->seen_seeds;
            unsigned long v;
            if (!parse_unsigned(value, MS_SWEEP_MAX_SEEDS, &v) || v == 0) {
                snprintf(f->msg, sizeof f->msg, "[campaign] seeds = '%s': a whole number 1-1000",
                         value);
                return 0;
            }
            f->seeds = (unsigned)v;
        } else if (strcmp(name, "set") == 0) {
            if (f->nsets == MAX_SETS) {
                snprintf(f->msg, sizeof f->msg, "[campaign] more than %d 'set' lines", MAX_SETS);
                return 0;
            }
            if (campaign_owns(f, value, "[campaign] set") ||
                !fits(f, f->sets[f->nsets], sizeof f->sets[0], value, "[campaign] set"))
                return 0;
            f->nsets++;
        } else {
            snprintf(f->msg, sizeof f->msg,
                     "[campaign] has no key '%s' (name, scene, measured, sheet, seed, seeds, set)",
                     name);
            return 0;
        }
        if (seen && (*seen)++) {
            snprintf(f->msg, sizeof f->msg, "[campaign] %s is given twice", name);
            return 0;
        }
        return 1;
    }
    if (is_axis) { /* the axis its [axis NAME] line opened */
        struct axis *a = &f->axes[f->naxes - 1];
        if (a->n == MAX_ENTRIES) {
            snprintf(f->msg, sizeof f->msg, "[axis %s] has more than %d entries", a->name,
                     MAX_ENTRIES);
            return 0;
        }
        if (strchr(name, '/')) {
            snprintf(f->msg, sizeof f->msg, "[axis %s] label '%s': no '/' in a label", a->name,
                     name);
            return 0;
        }
        struct entry *e = &a->e[a->n];
        if (!fits(f, e->label, sizeof e->label, name, "a label") ||
            !fits(f, e->value, sizeof e->value, value, "an axis entry"))
            return 0;
        for (size_t i = 0; i < a->n; i++)
            if (strcmp(a->e[i].label, name) == 0) {
                snprintf(f->msg, sizeof f->msg, "[axis %s] label '%s' is given twice (line %zu)",
                         a->name, name, a->e[i].line);
                return 0;
            }
        e->line = line;
        a->n++;
        return 1;
    }
    snprintf(f->msg, sizeof f->msg,
             "a key before any section (a campaign has [campaign] and [axis NAME] sections)");
    return 0;
}

/* A path of the campaign file, resolved against its folder (too long: "",
 * found by no file, and said so by the reader). */
static void resolve(const char *campaign, const char *p, char *out, size_t n)
{
    ms_path_beside(campaign, p, out, n);
}

/* Sheets read once each. */
struct sheets {
    size_t n;
    char path[64][4096];
    char sheet[64][MS_BURNOFF_LABEL_MAX]; /* of a workbook; "": the first */
    struct ms_burnoff *b[64];
};

static int sheet_get(struct sheets *sh, const char *path, const char *sheet,
                     struct ms_burnoff **out)
{
    for (size_t i = 0; i < sh->n; i++)
        if (strcmp(sh->path[i], path) == 0 && strcmp(sh->sheet[i], sheet) == 0) {
            *out = sh->b[i];
            return MS_OK;
        }
    if (sh->n == 64)
        return ms_error(MS_ERR_INPUT, "more than 64 burnoff sheets");
    int rc = ms_burnoff_read_sheet(path, sheet[0] ? sheet : NULL, 0, &sh->b[sh->n]);
    if (rc)
        return rc;
    snprintf(sh->path[sh->n], sizeof sh->path[0], "%s", path);
    snprintf(sh->sheet[sh->n], sizeof sh->sheet[0], "%s", sheet);
    *out = sh->b[sh->n++];
    return MS_OK;
}

/* One assignment of an entry on a case's scene; `scene`/`measured` are
 * taken apart. */
/* What a case reads besides its scene's export: the scene file, the sheet
 * (resolved, and as the campaign writes it) and the workbook's sheet. */
struct case_files {
    char scene[4096], measured[4096], measured_written[4096];
    char sheet[MS_BURNOFF_LABEL_MAX];
};

/* An axis entry on a case: pass 0 takes its scene=, measured= and sheet=
 * into cf; pass 1 (once the scene is loaded) sets its scene keys on sc. */
static int apply_entry(const struct campaign_file *f, const struct axis *a, const struct entry *e,
                       struct ms_scene *sc, struct case_files *cf, int pass)
{
    const char *p = e->value;
    while (*p) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        char item[4096];
        trim_copy(item, sizeof item, p, len);
        p += len + (comma ? 1 : 0);
        if (!item[0])
            return ms_error(MS_ERR_INPUT, "%s:%zu: [axis %s] %s: an empty assignment", f->path,
                            e->line, a->name, e->label);
        char *eq = strchr(item, '=');
        if (!eq)
            return ms_error(MS_ERR_INPUT,
                            "%s:%zu: [axis %s] %s: '%s' is not scene=PATH, measured=PATH, "
                            "sheet=NAME or SECTION.KEY=VALUE", f->path, e->line, a->name, e->label, item);
        char key[256];
        trim_copy(key, sizeof key, item, (size_t)(eq - item));
        const char *val = eq + 1;
        while (*val == ' ')
            val++;
        if (strcmp(key, "scene") == 0) {
            if (pass == 0)
                resolve(f->path, val, cf->scene, sizeof cf->scene);
        } else if (strcmp(key, "sheet") == 0) {
            if (pass == 0)
                snprintf(cf->sheet, sizeof cf->sheet, "%s", val);
        } else if (strcmp(key, "measured") == 0) {
            if (pass == 0) {
                resolve(f->path, val, cf->measured, sizeof cf->measured);
                snprintf(cf->measured_written, sizeof cf->measured_written, "%s", val);
            }
        } else if (campaign_key(key)) {
            return ms_error(MS_ERR_INPUT, "%s:%zu: [axis %s] %s: " CAMPAIGN_KEY_MSG, f->path,
                            e->line, a->name, e->label, campaign_key(key));
        } else if (pass == 1) {
            char set[4096 + 256];
            snprintf(set, sizeof set, "%s=%s", key, val);
            if (ms_scene_set(sc, set))
                return ms_error(MS_ERR_INPUT, "%s:%zu: [axis %s] %s: %s", f->path, e->line,
                                a->name, e->label, ms_error_message());
        }
    }
    return MS_OK;
}

/* A case's identity: its effective scene and the export files. */
static int case_identity(const struct ms_scene *sc, char **out)
{
    size_t n = 65536;
    char *buf = malloc(n);
    if (!buf)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    int rc = ms_scene_describe(sc, buf, n / 2);
    const char *paths[MS_SCENE_MAX_FILES];
    for (size_t i = 0; i < sc->n_files; i++)
        paths[i] = sc->files[i];
    size_t used = strlen(buf);
    if (!rc)
        rc = ms_export_files_identity(paths, sc->n_files, buf + used, n - used);
    if (rc) {
        free(buf);
        return rc;
    }
    char *fit = realloc(buf, strlen(buf) + 1);
    *out = fit ? fit : buf;
    return MS_OK;
}

static int make_cases(struct campaign_file *f, struct ms_sweep *s)
{
    size_t ncases = 1;
    for (size_t i = 0; i < f->naxes; i++) {
        if (f->axes[i].n == 0)
            return ms_error(MS_ERR_INPUT, "%s:%zu: [axis %s] has no entries", f->path,
                            f->axes[i].line, f->axes[i].name);
        ncases *= f->axes[i].n;
        if (ncases > MS_SWEEP_MAX_CASES)
            return ms_error(MS_ERR_INPUT, "%s: more than %d cases", f->path, MS_SWEEP_MAX_CASES);
    }
    struct sweep_priv *pv = calloc(1, sizeof *pv);
    s->priv = pv;
    s->cases = calloc(ncases, sizeof *s->cases);
    s->case_axes = calloc(ncases, sizeof *s->case_axes);
    if (!pv || !s->cases || !s->case_axes || !(pv->scenes = calloc(ncases, sizeof *pv->scenes)) ||
        !(pv->fields = calloc(ncases, sizeof *pv->fields)) ||
        !(pv->owned = calloc(ncases, sizeof *pv->owned)))
        return ms_error(MS_ERR_NOMEM, "out of memory");
    pv->ncases = ncases;
    s->ncases = ncases;
    struct sheets *sh = calloc(1, sizeof *sh);
    if (!sh)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    int rc = MS_OK;
    for (size_t c = 0; !rc && c < ncases; c++) {
        struct ms_sweep_case *cs = &s->cases[c];
        struct ms_scene *sc = &pv->scenes[c];
        size_t pick[MS_SWEEP_MAX_AXES], rest = c;
        for (size_t i = f->naxes; i-- > 0;) { /* the first axis outermost */
            pick[i] = rest % f->axes[i].n;
            rest /= f->axes[i].n;
        }
        struct case_files cf = {.scene = ""};
        snprintf(cf.sheet, sizeof cf.sheet, "%s", f->sheet);
        if (f->seen_scene)
            resolve(f->path, f->scene, cf.scene, sizeof cf.scene);
        if (f->seen_measured) {
            resolve(f->path, f->measured, cf.measured, sizeof cf.measured);
            snprintf(cf.measured_written, sizeof cf.measured_written, "%s", f->measured);
        }
        for (size_t i = 0; !rc && i < f->naxes; i++) {
            const struct entry *e = &f->axes[i].e[pick[i]];
            snprintf(s->case_axes[c][i], sizeof s->case_axes[c][i], "%s", e->label);
            size_t used = strlen(cs->label);
            if (used + 1 + strlen(e->label) >= sizeof cs->label)
                rc = ms_error(MS_ERR_INPUT, "%s: case label too long", f->path);
            else
                snprintf(cs->label + used, sizeof cs->label - used, "%s%s", i ? "/" : "",
                         e->label);
            if (!rc)
                rc = apply_entry(f, &f->axes[i], e, sc, &cf, 0);
        }
        if (!f->naxes)
            snprintf(cs->label, sizeof cs->label, "%s", "all");
        if (!rc && !cf.scene[0])
            rc = ms_error(MS_ERR_INPUT,
                          "%s: case '%s' has no scene ([campaign] scene = FILE, or scene=FILE "
                          "in an axis entry)", f->path, cs->label);
        if (rc)
            break;
        ms_scene_init(sc);
        if ((rc = ms_scene_load(sc, cf.scene)))
            break;
        for (size_t k = 0; !rc && k < f->nsets; k++)
            if (ms_scene_set(sc, f->sets[k]))
                rc = ms_error(MS_ERR_INPUT, "%s: [campaign] set = %s: %s", f->path, f->sets[k],
                              ms_error_message());
        for (size_t i = 0; !rc && i < f->naxes; i++)
            rc = apply_entry(f, &f->axes[i], &f->axes[i].e[pick[i]], sc, &cf, 1);
        /* the runs' own: one seed each, one thread each */
        if (!rc && (ms_scene_set(sc, "numerics.seeds=1") || ms_scene_set(sc, "numerics.threads=1")))
            rc = ms_error(MS_ERR_RUN, "cannot set the seeds of a case");
        sc->seed = s->first_seed;
        if (!rc && ms_scene_validate(sc))
            rc = ms_error(MS_ERR_INPUT, "%s: case '%s': %s", f->path, cs->label,
                          ms_error_message());
        if (rc)
            break;
        snprintf(cs->mixture, sizeof cs->mixture, "%s", sc->mixture);
        cs->rate_cm3_s = sc->injection_rate_m3_s * 1e6;
        cs->diameter_um = sc->diameter_m * 1e6;
        for (size_t c = 0; c < sc->n_classes; c++) /* a size distribution's class middles */
            cs->diameter_um += sc->classes[c].share * 0.5e6 *
                               (sc->classes[c].from_m + sc->classes[c].to_m);
        cs->weight_percent = sc->weight_fraction * 100.0;
        if ((rc = case_identity(sc, &cs->identity)))
            break;
        if (cf.measured[0]) {
            struct ms_burnoff *b = NULL;
            const struct ms_burnoff_group *g;
            /* as the campaign file writes it (the table's, whatever the folder) */
            int w = snprintf(cs->measured_path, sizeof cs->measured_path, "%s%s%s%s",
                             cf.measured_written, cf.sheet[0] ? " (sheet " : "", cf.sheet,
                             cf.sheet[0] ? ")" : "");
            if (w < 0 || (size_t)w >= sizeof cs->measured_path) {
                rc = ms_error(MS_ERR_INPUT, "%s: case '%s': the sheet's path and name are too "
                              "long", f->path, cs->label);
                break;
            }
            if ((rc = sheet_get(sh, cf.measured, cf.sheet, &b)))
                break;
            if (ms_burnoff_select(b, cf.measured, cs->mixture, cs->rate_cm3_s, &g)) {
                rc = ms_error(MS_ERR_INPUT, "%s: case '%s' (mixture '%s', %g cm3/s): %s", f->path,
                              cs->label, cs->mixture, cs->rate_cm3_s, ms_error_message());
                break;
            }
            cs->has_measured = 1;
            cs->measured = *g;
        }
    }
    for (size_t i = 0; i < sh->n; i++)
        ms_burnoff_free(sh->b[i]);
    free(sh);
    return rc;
}

static void drop_fields(struct sweep_priv *pv)
{
    for (size_t k = 0; k < pv->nowned; k++)
        ms_fields_free(pv->owned[k]);
    pv->nowned = 0;
    for (size_t c = 0; pv->fields && c < pv->ncases; c++)
        pv->fields[c] = NULL;
}

int ms_sweep_alloc_jobs(struct ms_sweep *s)
{
    s->njobs = s->ncases * s->seeds;
    s->jobs = calloc(s->njobs ? s->njobs : 1, sizeof *s->jobs);
    if (!s->jobs)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    for (size_t j = 0; j < s->njobs; j++) {
        s->jobs[j].case_index = j / s->seeds;
        s->jobs[j].seed = s->first_seed + j % s->seeds;
    }
    return MS_OK;
}

int ms_sweep_load(const char *path, struct ms_sweep **out)
{
    *out = NULL;
    size_t len;
    char *text = ms_file_read_all(path, &len);
    if (!text)
        return ms_error(ms_file_status(errno), "the campaign file %s", ms_error_message());
    if (memchr(text, '\0', len)) {
        free(text);
        return ms_error(MS_ERR_INPUT, "%s: a NUL byte: not a text campaign file", path);
    }
    struct campaign_file *f = calloc(1, sizeof *f);
    struct ms_sweep *s = calloc(1, sizeof *s);
    if (f)
        f->axes = calloc(MS_SWEEP_MAX_AXES, sizeof *f->axes);
    int rc = (f && s && f->axes) ? MS_OK : ms_error(MS_ERR_NOMEM, "out of memory");
    if (!rc) {
        f->path = path;
        f->seed = 1;
        f->seeds = 1;
        int hf;
        size_t line = ms_ini_parse(text, on_line, f, &hf);
        if (line)
            rc = hf ? ms_error(MS_ERR_INPUT, "%s:%zu: %s", path, line, f->msg)
                    : ms_error(MS_ERR_INPUT, "%s:%zu: not an INI line", path, line);
    }
    if (!rc) {
        /* without a name, the file's name (not the path as typed, which
         * may differ between the shards of one campaign) */
        const char *base = strrchr(path, '/');
        snprintf(s->name, sizeof s->name, "%s", f->name[0] ? f->name : base ? base + 1 : path);
        if ((unsigned long long)f->seed + f->seeds - 1 > 4294967295ull)
            rc = ms_error(MS_ERR_INPUT, "%s: [campaign] seed %lu + seeds %u goes past the "
                          "largest seed, 4294967295", path, f->seed, f->seeds);
        snprintf(s->version, sizeof s->version, "%s", MS_VERSION);
        s->naxes = f->naxes;
        for (size_t i = 0; i < f->naxes; i++)
            snprintf(s->axes[i], sizeof s->axes[i], "%s", f->axes[i].name);
        s->first_seed = f->seed;
        s->seeds = f->seeds;
        s->job_threads = 1;
        if (!rc)
            rc = make_cases(f, s);
    }
    if (!rc)
        rc = ms_sweep_alloc_jobs(s);
    free(text);
    if (f)
        free(f->axes);
    free(f);
    if (rc) {
        ms_sweep_free(s);
        return rc;
    }
    *out = s;
    return MS_OK;
}

void ms_sweep_free(struct ms_sweep *s)
{
    if (!s)
        return;
    for (size_t c = 0; s->cases && c < s->ncases; c++)
        free(s->cases[c].identity);
    free(s->cases);
    free(s->case_axes);
    free(s->jobs);
    struct sweep_priv *pv = s->priv;
    if (pv) {
        drop_fields(pv);
        free(pv->fields);
        free(pv->owned);
        free(pv->scenes);
    }
    free(pv);
    free(s);
}

/* ------------------------------------------------------------------ runs */

/* Fields are shared between the cases whose export and field options are
 * the same (read-only while the runs go). */
static int same_fields(const struct ms_scene *a, const struct ms_scene *b)
{
    if (strcmp(a->format, b->format) || a->n_files != b->n_files ||
        a->thickness_m != b->thickness_m || a->interp != b->interp ||
        a->continuity != b->continuity || a->frozen_sqrt_time != b->frozen_sqrt_time ||
        memcmp(&a->import, &b->import, sizeof a->import))
        return 0;
    for (size_t i = 0; i < a->n_files; i++)
        if (strcmp(a->files[i], b->files[i]))
            return 0;
    return 1;
}

struct work {
    struct ms_sweep *s;
    const struct ms_scene *scenes;
    ms_fields **fields;        /* per case (shared pointers) */
    size_t *list, nlist, done; /* the shard's jobs; done: under the queue's lock */
    ms_sweep_progress_fn progress;
    void *arg;
    unsigned job_threads;      /* threads inside each job */
};

static int run_job(struct work *w, size_t j)
{
    struct ms_sweep_job *job = &w->s->jobs[j];
    struct ms_scene *sc = malloc(sizeof *sc);
    if (!sc)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    *sc = w->scenes[job->case_index];
    sc->seed = job->seed;
    struct ms_report rep;
    int rc = ms_run_seeds(sc, w->fields[job->case_index], w->job_threads, NULL, &rep);
    free(sc);
    if (rc) {
        /* a seed's own failure already says "seed N: ..." (ms_run_seeds) */
        char seed[48];
        snprintf(seed, sizeof seed, "seed %lu: ", job->seed);
        const char *msg = ms_error_message();
        if (strncmp(msg, seed, strlen(seed)) == 0)
            return ms_error(rc, "case '%s', %s", w->s->cases[job->case_index].label, msg);
        return ms_error(rc, "case '%s', seed %lu: %s", w->s->cases[job->case_index].label,
                        job->seed, msg);
    }
    for (int q = 0; q < MS_QUARTERS; q++) {
        job->wt_percent[q] = rep.quarters[q].wt_percent;
        job->beads[q] = rep.quarters[q].particles;
        job->captured[q] = rep.quarters[q].frozen;
    }
    job->end_minus_begin_wt_percent = rep.end_minus_begin_wt_percent;
    job->bead_steps = rep.counts.bead_steps;
    job->surface_misses = rep.counts.surface_misses;
    job->done = 1;
    ms_report_clear(&rep);
    return MS_OK;
}

/* The queue's k-th job: the shard's list[k]. */
static int run_listed(void *ctx, size_t k)
{
    struct work *w = ctx;
    return run_job(w, w->list[k]);
}

/* After each job that did not fail (serialised by the queue). */
static void job_done(void *ctx, size_t k)
{
    struct work *w = ctx;
    const struct ms_sweep_job *job = &w->s->jobs[w->list[k]];
    w->done++;
    if (w->progress)
        w->progress(w->arg, w->done, w->nlist, w->s->cases[job->case_index].label, job->seed);
}

/* The field cache of case c: one already read for a case of the same
 * export and field options, else read now (and kept). */
static int case_fields(struct ms_sweep *s, size_t c)
{
    struct sweep_priv *pv = s->priv;
    if (pv->fields[c])
        return MS_OK;
    for (size_t d = 0; d < s->ncases; d++)
        if (pv->fields[d] && same_fields(&pv->scenes[c], &pv->scenes[d])) {
            pv->fields[c] = pv->fields[d];
            return MS_OK;
        }
    int rc = ms_run_load_fields(&pv->scenes[c], NULL, 0, &pv->owned[pv->nowned]);
    if (rc)
        return ms_error(rc, "case '%s': %s", s->cases[c].label, ms_error_message());
    pv->fields[c] = pv->owned[pv->nowned++];
    return MS_OK;
}

/* The jobs j for which mine(j) holds: the others left not done. */
static int run_jobs(struct ms_sweep *s, unsigned threads, ms_sweep_progress_fn progress,
                    void *arg, unsigned shard, unsigned nshards, const unsigned char *use)
{
    struct sweep_priv *pv = s->priv;
    struct work w = {.s = s, .scenes = pv->scenes, .fields = pv->fields, .progress = progress,
                     .arg = arg, .job_threads = s->job_threads ? s->job_threads : 1};
    w.list = calloc(s->njobs ? s->njobs : 1, sizeof *w.list);
    int rc = w.list ? MS_OK : ms_error(MS_ERR_NOMEM, "out of memory");
    for (size_t j = 0; !rc && j < s->njobs; j++) {
        s->jobs[j].done = 0;
        if ((nshards == 0 || j % nshards == shard - 1) && (!use || use[s->jobs[j].case_index]))
            w.list[w.nlist++] = j;
    }
    /* the field caches these jobs need, each read once */
    for (size_t k = 0; !rc && k < w.nlist; k++)
        rc = case_fields(s, s->jobs[w.list[k]].case_index);
    if (threads == 0) { /* the cores this process may use (a SLURM task's, taskset's) */
        unsigned cpus = ms_cores_available();
        threads = cpus > w.job_threads ? cpus / w.job_threads : 1;
    }
    if (!rc) { /* at most one thread a job */
        struct ms_jobs q = {.n = w.nlist,
                            .threads = threads,
                            .run = run_listed,
                            .ctx = &w,
                            .stop_at_failure = 1,
                            .finished = job_done};
        rc = ms_jobs_run(&q);
    }
    free(w.list);
    return rc;
}

int ms_sweep_run(struct ms_sweep *s, unsigned shard, unsigned nshards, unsigned threads,
                 ms_sweep_progress_fn progress, void *arg)
{
    if (nshards == 0 ? shard != 0 : (shard < 1 || shard > nshards))
        return ms_error(MS_ERR_INPUT, "shard %u/%u: I/N with 1 <= I <= N", shard, nshards);
    s->shard = shard;
    s->nshards = nshards;
    return run_jobs(s, threads, progress, arg, shard, nshards, NULL);
}

int ms_sweep_run_cases(struct ms_sweep *s, const unsigned char *use, unsigned threads,
                       ms_sweep_progress_fn progress, void *arg)
{
    s->shard = s->nshards = 0;
    return run_jobs(s, threads, progress, arg, 0, 0, use);
}

int ms_sweep_set(struct ms_sweep *s, const char *assignment)
{
    struct sweep_priv *pv = s->priv;
    if (!pv)
        return ms_error(MS_ERR_INPUT, "%s: a merged campaign has no scenes to set", assignment);
    if (campaign_key(assignment))
        return ms_error(MS_ERR_INPUT, "%s: " CAMPAIGN_KEY_MSG, assignment,
                        campaign_key(assignment));
    struct ms_scene *sc = malloc(sizeof *sc);
    char **ids = calloc(s->ncases ? s->ncases : 1, sizeof *ids);
    int rc = sc && ids ? MS_OK : ms_error(MS_ERR_NOMEM, "out of memory"), fields_change = 0;
    /* every case checked before any is changed: all or none */
    for (size_t c = 0; !rc && c < s->ncases; c++) {
        *sc = pv->scenes[c];
        if (ms_scene_set(sc, assignment) || ms_scene_validate(sc))
            rc = ms_error(MS_ERR_INPUT, "case '%s': %s", s->cases[c].label, ms_error_message());
        else
            rc = case_identity(sc, &ids[c]);
    }
    for (size_t c = 0; !rc && c < s->ncases; c++) {
        *sc = pv->scenes[c];
        ms_scene_set(sc, assignment); /* as checked above */
        fields_change |= !same_fields(sc, &pv->scenes[c]);
        pv->scenes[c] = *sc;
        free(s->cases[c].identity);
        s->cases[c].identity = ids[c];
        ids[c] = NULL;
    }
    for (size_t c = 0; ids && c < s->ncases; c++)
        free(ids[c]);
    free(ids);
    free(sc);
    if (fields_change) /* read again at the next run */
        drop_fields(pv);
    return rc;
}

/* --------------------------------------------------------------- summary */

int ms_sweep_summarise(const struct ms_sweep *s, size_t c, struct ms_sweep_summary *out)
{
    memset(out, 0, sizeof *out);
    if (c >= s->ncases)
        return ms_error(MS_ERR_INPUT, "no case %zu", c);
    const struct ms_sweep_job *jobs = &s->jobs[c * s->seeds];
    size_t n = s->seeds;
    for (size_t k = 0; k < n; k++)
        if (!jobs[k].done)
            return ms_error(MS_ERR_INPUT, "case '%s', seed %lu: not run", s->cases[c].label,
                            jobs[k].seed);
    out->seeds = n;
    /* mean and sample sd over seeds, summed in seed order (the same bytes
     * in one process and after a merge) */
    double v[MS_SWEEP_MAX_SEEDS];
    for (int q = 0; q <= MS_QUARTERS; q++) {
        for (size_t k = 0; k < n; k++)
            v[k] = q < MS_QUARTERS ? jobs[k].wt_percent[q] : jobs[k].end_minus_begin_wt_percent;
        double ss, mean = ms_mean_ss(v, n, &ss);
        double sd = !isfinite(mean) ? NAN : n > 1 ? sqrt(ss / (double)(n - 1)) : 0.0;
        if (q < MS_QUARTERS) {
            out->wt_mean[q] = mean;
            out->wt_sd[q] = sd;
            for (size_t k = 0; k < n; k++) {
                out->beads[q] += jobs[k].beads[q];
                out->captured[q] += jobs[k].captured[q];
            }
        } else {
            out->diff_mean = mean;
            out->diff_sd = sd;
        }
    }
    /* no RMSE where no quarter is both measured and reached */
    double se[MS_QUARTERS]; /* of the mean over the seeds, as a run of them has it */
    for (int q = 0; q < MS_QUARTERS; q++)
        se[q] = n > 1 ? out->wt_sd[q] / sqrt((double)n) : 0.0;
    out->has_comparison = s->cases[c].has_measured &&
                          ms_compare_quarters(out->wt_mean, se, &s->cases[c].measured,
                                              &out->comparison) == MS_OK;
    return MS_OK;
}
