/* moldseg — report: filler content per quarter of the flow path.
 *
 * Content of a bin in wt%, from the glass volume V_g of the beads whose
 * centre lies in it and the bin volume V (strip width x H x bin length):
 *   w = rho_g V_g / (rho_g V_g + rho_p,solid (V - V_g))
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

#ifdef __cplusplus
extern "C" {
#endif

struct ms_bin {
    double x_start_m, x_end_m;
    size_t particles;        /* beads in the bin (melt and frozen) */
    size_t frozen;           /* of which captured by the frozen layer */
    double glass_volume_m3, volume_m3; /* volume_m3: the part of the bin the melt filled */
    double filled;           /* share of the bin's length the melt has reached at the end
                                time (1: full; 0: not filled, a short shot) */
    double wt_percent;       /* with several seeds: the mean over seeds; NAN: not filled */
    double wt_se_percent;    /* standard error of the mean over seeds (0: one seed) */
};

struct ms_report {
    struct ms_bin quarters[MS_QUARTERS];
    unsigned nprofile;       /* finer bins ([numerics] bins), 0 when bins = 4 */
    struct ms_bin *profile;  /* owned */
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
/* The scene's [numerics] seeds runs (seed, seed + 1, ...), on `threads`
 * threads (0: the seeds at once up to the cores, one thread each; more
 * threads than seeds split each run), combined: per bin the mean and standard error
 * over seeds, end - begin likewise. */
MS_API int ms_report_run_seeds(const struct ms_scene *scene, const ms_fields *fields,
                               unsigned threads, struct ms_report *out);
/* Checkpoints of a run of several seeds (ms_sim_checkpoint_write: one
 * file, every seed's state). */
#define MS_SNAPSHOT_FRAMES 50 /* snapshots over a run when no interval is given */
struct ms_checkpoint_options {
    const char *path;          /* write checkpoints here; NULL: none */
    double every_s;            /* simulated seconds between checkpoints, at the first step
                                  boundary at or after start + k every_s; 0: only when a
                                  signal stops the run */
    const char *resume;        /* continue from this checkpoint (NULL: from the start) */
    struct ms_run_identity id; /* of this run: written, and checked on resume */
    /* Progress while the seeds run (NULL: none): called about four times a
     * second from the thread that waits for them, with the slowest seed's
     * time (s), the end time, and beads and bead-steps summed over the
     * seeds. */
    void (*progress)(void *arg, double t_s, double end_s, size_t beads,
                     unsigned long long bead_steps);
    void *progress_arg;
    /* Snapshots of the beads (NULL: none; e.g. ms_vis_particles_snapshot):
     * called from the thread that runs the seeds, with every seed's
     * simulation at the same step boundary: where the run starts (or
     * resumes), at the first step boundary at or after start + k
     * snapshot_every_s (k = 1, 2, ...; simulated seconds; <= 0: (end -
     * start) / MS_SNAPSHOT_FRAMES; at most one a step), and at the end
     * time. A non-zero return ends the run with that code (its message
     * is kept). Snapshots split the run into phases like checkpoints do:
     * the report is the same bytes with them as without. */
    double snapshot_every_s;
    int (*snapshot)(void *arg, const ms_sim *const *sims, size_t n);
    void *snapshot_arg;
};
/* ms_report_run_seeds with checkpoints (ck may be NULL: none). With a path,
 * a run stopped by a signal (MS_ERR_STOPPED) writes every seed's state at
 * its step boundary there before it returns, and the message says so;
 * with `resume` the seeds continue from that file, after its identity is
 * checked (MS_ERR_INPUT naming what differs). */
MS_API int ms_report_run_checkpointed(const struct ms_scene *scene, const ms_fields *fields,
                                      unsigned threads, const struct ms_checkpoint_options *ck,
                                      struct ms_report *out);
/* The field cache of a scene's run: its export read (the quantities a run
 * uses; not temperature) and made into fields with the scene's options.
 * `summary` (n bytes; may be NULL) gets the importer's one-line summary. */
MS_API int ms_report_load_fields(const struct ms_scene *scene, char *summary, size_t n,
                                 ms_fields **out);
/* Combine reports of the same case with different seeds. */
MS_API int ms_report_combine(const struct ms_report *runs, size_t n, struct ms_report *out);
/* Attach a comparison (RMSE) to the report. */
MS_API int ms_report_compare(struct ms_report *r, const struct ms_burnoff_group *g);

/* wt% of a bin (formula above). */
MS_API double ms_report_bin_wt_percent(double glass_volume_m3, double volume_m3, double rho_glass,
                                       double rho_polymer);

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
