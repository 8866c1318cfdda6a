/* moldseg — report: filler content per quarter of the flow path.
 *
 * Content of a bin in wt%, from the glass volume V_g of the beads whose
 * centre lies in it and the bin volume V (strip width x H x bin length):
 *   w = rho_g V_g / (rho_g V_g + rho_p (V - V_g)),
 * rho_p the melt density (the simulated volume is molten).
 * Beads still in the gate are not in any bin. end - begin is quarter 4
 * minus quarter 1: positive when the end of the flow path is richer, as
 * the literature quotes it.
 */
#ifndef MOLDSEG_REPORT_H
#define MOLDSEG_REPORT_H

#include "moldseg/api.h"

#include <stdio.h>

#include "moldseg/compare.h"
#include "moldseg/dem.h"
#include "moldseg/fields.h"

#ifdef __cplusplus
extern "C" {
#endif

struct ms_bin {
    double x_start_m, x_end_m;
    double zeta_from, zeta_to; /* a thickness bin's |zeta| range (0: mid-plane, 1: the mold
                                  wall); 0 and 1 for a bin along x */
    size_t particles;        /* beads in the bin (melt and frozen) */
    size_t frozen;           /* of which captured by the frozen layer */
    size_t tears;            /* tear-outs of its beads over the run (balance reading) */
    double glass_volume_m3, volume_m3; /* volume_m3: the part of the bin the melt filled */
    double filled;           /* share of the bin's length the melt has reached at the end
                                time (1: full; 0: not filled, a short shot) */
    double wt_percent;       /* with several seeds: the mean over seeds; NAN: not filled */
    double wt_se_percent;    /* standard error of the mean over seeds (0: one seed) */
};

/* A size class of a size distribution in the report: its bounds, its
 * share of the filler by the distribution's basis, as asked and as
 * inserted (every bead the run inserted, the gate's too), and its filler
 * content per quarter (wt%: its beads' glass over the quarter's mass, so
 * the classes add up to the quarter's content). With several seeds: means
 * over seeds. */
struct ms_class_report {
    double from_um, to_um;
    double target_percent, realized_percent;
    double quarters_wt_percent[MS_QUARTERS];   /* NAN: the quarter not filled */
    size_t inserted;                           /* beads (summed over seeds) */
};

struct ms_report {
    struct ms_bin quarters[MS_QUARTERS];
    /* a size distribution's classes (nclasses 0: one size; then none of
     * this is in the outputs) and each quarter's mean bead diameter by
     * number (um; NAN: no beads), the size-segregation figure */
    size_t nclasses;
    int psd_basis;                             /* enum ms_psd_basis */
    struct ms_class_report classes[MS_SCENE_MAX_CLASSES];
    double mean_diameter_um[MS_QUARTERS];
    unsigned nprofile;       /* finer bins ([numerics] bins), 0 when bins = 4 */
    struct ms_bin *profile;  /* owned */
    /* each quarter's through-thickness profile, [report] thickness_bins bins
     * of |zeta| from the mid-plane to the wall (their beads add up to the
     * quarter's); owned, [nthickness] each */
    unsigned nthickness;
    struct ms_bin *thickness[MS_QUARTERS];
    struct ms_sim_skin skin;           /* where the beads sit against the frozen layer at
                                          the end (summed over seeds) */
    double end_minus_begin_wt_percent;
    double end_minus_begin_se_percent; /* standard error over seeds (0: one seed) */
    size_t seeds;                      /* runs combined (1: one seed); particle counts are
                                          summed over them */
    double nominal_wt_percent;
    struct ms_plan plan;
    struct ms_sim_counts counts;
    unsigned long seed;
    double time_s;
    char name[MS_SCENE_NAME_MAX];
    char mixture[MS_SCENE_NAME_MAX];   /* the scene's [case] mixture */
    double injection_rate_cm3_s;       /* the scene's, 0 when not given */
    char interpolation[16];
    char scheme[32], capture[32];      /* the scene's [numerics] scheme and capture */
    int has_comparison;
    struct ms_comparison comparison;
    int timings;                       /* 1: print and JSON carry the stage times (they
                                          differ run to run; off: the JSON is the same bytes
                                          for the same scene and seed) */
    /* Checkpoints (not in the outputs: a resumed run's report is the same
     * bytes as an uninterrupted one's): the simulated time a resumed run
     * continued from (s; -1: not resumed), the bead-steps done before it
     * (summed over seeds), the periodic checkpoints this process wrote and
     * the wall seconds their writing took. */
    double resumed_at_s;
    unsigned long long resumed_bead_steps;
    size_t checkpoints;
    double checkpoint_write_s;
};

/* Bin contents of the beads of a finished (or any) simulation. */
MS_API int ms_report_compute(const ms_sim *sim, struct ms_report *out);
MS_API void ms_report_clear(struct ms_report *r);
/* Combine reports of the same case with different seeds (ms_run_seeds'
 * runs): per bin the mean and standard error over seeds, end - begin
 * likewise, particle counts summed. */
MS_API int ms_report_combine(const struct ms_report *runs, size_t n, struct ms_report *out);
/* Attach a comparison (RMSE) to the report. */
MS_API int ms_report_compare(struct ms_report *r, const struct ms_burnoff_group *g);

/* wt% of a bin (formula above). */
MS_API double ms_report_bin_wt_percent(double glass_volume_m3, double volume_m3, double rho_glass,
                                       double rho_polymer);

/* The (x, zeta) content map at the end of a run (moldseg run --content-map):
 * one cell per station x_i and layer zeta_j of the export (the field
 * cache's), its edges half-way between neighbours and at 0 and L (the
 * plan's length) along x, at -1 and 1 through the thickness. A cell holds
 * the beads whose centre lies in it (the gate's beads in none; a centre
 * beyond 0 or L, or |zeta| > 1, in the nearest cell); its volume is dx x
 * (H/2) dzeta x the strip width, of which the part the melt has filled
 * (the share of dx behind the front), and its content is
 * ms_report_bin_wt_percent of the glass and that volume. Seeds are pooled:
 * beads, glass volume and filled volume summed over them. Arrays [nx][nl],
 * x the outer index; owned. */
struct ms_content_map {
    size_t nx, nl;
    double *x_m;               /* [nx] the stations (m) */
    double *zeta;              /* [nl] the layers, 2z/H */
    double *wt_percent;        /* [nx][nl]; NAN: not filled (beyond the front) */
    double *glass_volume_m3;   /* [nx][nl] summed over seeds */
    double *volume_m3;         /* [nx][nl] filled volume summed over seeds */
    unsigned long long *particles; /* [nx][nl] summed over seeds */
    double nominal_wt_percent;
    double time_s, front_x_m;  /* the end time and the front then (the first seed's) */
    unsigned long seed;        /* the first seed */
    size_t seeds;
};
MS_API int ms_report_content_map(const ms_sim *const *sims, size_t n, const ms_fields *f,
                                 struct ms_content_map *out);
MS_API void ms_report_content_map_clear(struct ms_content_map *m);

/* Outputs. Files are written whole or not at all (moldseg/output.h). */
MS_API void ms_report_print(const struct ms_report *r, FILE *out);
MS_API int ms_report_write_json(const struct ms_report *r, const char *path);
MS_API int ms_report_write_csv(const struct ms_report *r, const char *path);
/* Dry run: the plan alone. */
MS_API void ms_plan_print(const struct ms_plan *p, const struct ms_scene *s, FILE *out);
MS_API int ms_plan_write_json(const struct ms_plan *p, const struct ms_scene *s, const char *path);
/* Quarter contents (wt%) from a result JSON written by ms_report_write_json,
 * and (when not NULL) its mixture label and injection rate ("" and 0 when
 * the run had none). */
MS_API int ms_report_read_quarters(const char *path, double wt_percent[MS_QUARTERS]);
MS_API int ms_report_read_result(const char *path, double wt_percent[MS_QUARTERS], char *mixture,
                                 size_t nmixture, double *rate_cm3_s);
/* A result JSON read back into `out` (what a plot needs): name, mixture,
 * injection rate, nominal content, seeds, the quarters and the profile
 * (x range, wt%, standard error, filled share) and end - begin; the rest
 * zero, no comparison. Free with ms_report_clear. MS_ERR_INPUT, naming
 * the member, when it is not a moldseg result. */
MS_API int ms_report_read_json(const char *path, struct ms_report *out);
/* The side-by-side table of a comparison. */
MS_API void ms_comparison_print(const struct ms_comparison *c, FILE *out);

#ifdef __cplusplus
}
#endif
#endif /* MOLDSEG_REPORT_H */
