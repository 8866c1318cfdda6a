/* moldseg — scene: one INI file per case, plus key=value overrides.
 *
 * Keys carry their unit in the name (length_mm, diameter_um, ...); values
 * are stored in SI. Unknown sections or keys and out-of-range values are
 * errors naming the file and line. See docs/usage.md, scene keys.
 */
#ifndef MOLDSEG_SCENE_H
#define MOLDSEG_SCENE_H

#include "moldseg/api.h"

#include <stddef.h>

#include "moldseg/fields.h"
#include "moldseg/import.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MS_SCENE_MAX_FILES 16
#define MS_SCENE_NAME_MAX 128
/* Size classes of a size distribution ([filler] psd_file): sieve fractions. */
#define MS_SCENE_MAX_CLASSES 32

/* A size class: diameters from .. to (m; equal: one diameter) and its share
 * of the filler by the distribution's basis (0..1, the shares add up to 1). */
struct ms_size_class {
    double from_m, to_m, share;
};
/* What a class's percent is a share of: the filler's mass (a sieve
 * analysis weighs what each sieve retains) or its bead count. */
enum ms_psd_basis { MS_PSD_MASS, MS_PSD_NUMBER };
/* How diameters are drawn within a class: uniform in d by the basis (mass
 * basis: each d-interval of the class holds the same mass), or uniform in
 * ln d by the basis. */
enum ms_psd_draw { MS_PSD_UNIFORM, MS_PSD_LOG_UNIFORM };

struct ms_scene {
    char path[4096];                          /* the scene file ("" when built in code) */
    /* [case] */
    char name[MS_SCENE_NAME_MAX];
    char mixture[MS_SCENE_NAME_MAX];          /* burnoff sheet mixture label, optional */
    /* [export] */
    char format[32];                          /* importer name */
    size_t n_files;
    char files[MS_SCENE_MAX_FILES][4096];     /* resolved against the scene's folder */
    struct ms_import_options import;          /* map = NAME=quantity, band_percent */
    /* [geometry], m */
    double length_m, width_m, thickness_m;
    double gate_thickness_m, gate_length_m;
    double strip_width_m;                     /* periodic strip of the 2.5-D model */
    /* [material], kg/m^3 */
    double glass_density_kg_m3;
    double polymer_density_kg_m3;             /* of the melt ([material] melt_density_kg_m3) */
    /* the melt's viscosity law where the export has no viscosity (Cross-WLF,
     * Moldflow's form) and its temperatures, degrees C: for the tear-out
     * balance (the front's viscosity: eta0 at the no-flow temperature) */
    double melt_temperature_C, noflow_temperature_C;
    double wlf_n, wlf_tau_star_Pa, wlf_D1_Pa_s, wlf_D2_K, wlf_D3_K_Pa, wlf_A1, wlf_A2_K;
    /* [filler] */
    double weight_fraction;                   /* 0..1 */
    double diameter_m;                        /* one size; 0 with a size distribution */
    /* a size distribution (psd_file, psd_classes or diameter_range_um);
     * n_classes 0: one size, diameter_m */
    size_t n_classes;
    struct ms_size_class classes[MS_SCENE_MAX_CLASSES];
    enum ms_psd_basis psd_basis;
    enum ms_psd_draw psd_draw;
    /* [process] */
    double injection_rate_m3_s;               /* 0: not given (no flow check) */
    double flow_tolerance;                    /* relative */
    /* [numerics] */
    unsigned long seed;
    unsigned seeds;                           /* runs: seed, seed + 1, ... */
    unsigned threads;                         /* for the seeds, 0: one per seed up to the cores */
    char scheme[32];                          /* time-step scheme, "method" */
    char capture[32];                         /* reading of the frozen layer (a capture rule) */
    double theta;                             /* capture depth in radii */
    double rollout_c;                         /* roll-out speed / (gamma_w r), wall reading */
    double tearout_hold_c, tearout_melt_c;    /* balance reading: the resistances to the roll
                                                 over their anchor, front and melt side */
    double theta_shear_rate_1_s;              /* theta(gamma_w) reaches theta here; 0: fixed */
    double relative_step;                     /* stokes scheme: dt <= this / gamma_max */
    double collisions_per_step;               /* stokes scheme: dt <= this pi / (8 phi_v
                                                 gamma_max); 0: no such bound */
    double meetings_per_step;                 /* stokes scheme: dt <= this pi / (8 phi_v^2
                                                 gamma_max); 0: no such bound */
    double overlap_cap;                       /* method scheme: overlaps held below this / d; 0 off */
    unsigned sort_every;                      /* bead arrays put in cell order every this many
                                                 pair-list rebuilds; 0: never */
    int simd;                                 /* 1: the pair search's AVX-512 test where
                                                 the processor has it; 0: the plain loop */
    enum ms_interp interp;
    double stiffness_N_m;                     /* 0: automatic */
    double time_step_s;                       /* 0: automatic */
    double characteristic_speed_m_s;          /* 0: largest speed of the export */
    double end_time_s;                        /* 0: end of fill */
    int contacts, freezing, fountain;         /* mechanisms on (1) / off (0) */
    int continuity;                           /* derive w where not exported */
    int frozen_sqrt_time;                     /* frozen fraction in sqrt(t - t_fill) */
    int tracer;                               /* point tracers: no size effects at all */
    unsigned bins;                            /* report bins (4 = quarters) */
    unsigned thickness_bins;                  /* |zeta| bins of each quarter's profile */
};

/* Defaults of every key (constants.h); no export files, no filler. */
MS_API void ms_scene_init(struct ms_scene *s);

/* Read an INI scene over the current values. */
MS_API int ms_scene_load(struct ms_scene *s, const char *path);

/* Apply one override "section.key=value". */
MS_API int ms_scene_set(struct ms_scene *s, const char *assignment);

/* Cross-key checks (required keys present, gate thinner than the cavity,
 * strip no wider than the part, ...); the DEM checks its own rules (strip
 * width for the neighbour list) in ms_dem_plan. */
MS_API int ms_scene_validate(const struct ms_scene *s);

/* Read a size distribution file (CSV rows from_um,to_um,percent; an
 * optional header row, blank lines and '#' comments skipped) into
 * s->classes, replacing any there. MS_ERR_INPUT naming the file, line
 * and value for a non-number, a negative or 0 bound, to below from,
 * classes that overlap, a negative percent, percents that do not add up
 * to 100 within 0.5, no rows, or more than MS_SCENE_MAX_CLASSES. */
MS_API int ms_scene_read_psd(struct ms_scene *s, const char *path);

/* The effective scene (after overrides) as text, one "[section] key =
 * value" line per key in the order of the key table, values in the units
 * the keys are written in (%.15g, or %.17g where that does not read back
 * to the stored value exactly): what identifies a run (checkpoints). Left out: the export
 * files (their identity is ms_export_files_identity's, not their paths)
 * and [numerics] threads (the same bytes for any count). MS_ERR_INPUT when
 * it does not fit in n bytes. */
MS_API int ms_scene_describe(const struct ms_scene *s, char *buf, size_t n);

/* Every key of the scene file, for --help and the manual: its meaning and
 * default (help, the default in parentheses at its end), the unit a
 * number is written in (unit: "mm", "%", "cm3/s", ...; "" for keys in d,
 * radii or counts, and for text) and the values it takes (range: "> 0",
 * ">= 1 and <= 1000, whole", "on or off", "linear or hold"; "" for text). */
struct ms_scene_key_info {
    const char *section, *key, *help;
    const char *unit, *range;
    /* a real number (not whole, not text): its range as written, min < v
     * (min_open) or min <= v, and v <= max (HUGE_VAL: none); what `fit`
     * checks bounds against */
    int real;
    double min, max;
    int min_open;
};
MS_API size_t ms_scene_keys(const struct ms_scene_key_info **keys);

#ifdef __cplusplus
}
#endif
#endif /* MOLDSEG_SCENE_H */
