/* moldseg — campaigns: a matrix of cases x seeds, run on the local cores or
 * split into shards (a SLURM job array, GNU parallel) and merged.
 *
 * A campaign file (INI, the scenes' dialect) names a base scene and axes:
 *
 *   [campaign]
 *   name = plaque study
 *   scene = plaque_20cm3s.ini        ; relative to this file
 *   measured = ../burnoff/plaque.csv  ; optional burnoff sheet (.csv or .xlsx)
 *   sheet = Sheet1                    ; the workbook's sheet (default: the first)
 *   seed = 11                         ; the first seed (default 1)
 *   seeds = 3                         ; runs per case: seed, seed + 1, ...
 *   set = numerics.scheme=stokes      ; an override for every case (repeatable)
 *
 *   [axis rate]                       ; one axis: label = assignments
 *   5  = scene=plaque_5cm3s.ini, measured=../burnoff/plaque_5cm3s.csv
 *   20 = scene=plaque_20cm3s.ini, measured=../burnoff/plaque_20cm3s.csv
 *
 *   [axis filler]
 *   125um-25wt = filler.diameter_um=125, filler.weight_percent=25, case.mixture=25wt%-125um
 *
 * An assignment is scene=PATH, measured=PATH, sheet=NAME or SECTION.KEY=VALUE (any scene
 * key, as `run --set`); values hold no commas. The cases are every
 * combination of one entry per axis, the first axis outermost; a case's
 * label is its entries' labels joined by '/'. A job is one case with one
 * seed (numerics.seeds = 1, one thread); job j belongs to shard (j mod N) + 1
 * of N.
 *
 * Results per case: per quarter the mean over seeds and the sample standard
 * deviation (n - 1; 0 with one seed), end - begin (quarter 4 - quarter 1)
 * likewise, and with a sheet the RMSE (Eq. 3) of the mean quarters against
 * the sheet's group of the case's mixture ([case] mixture) and injection
 * rate. A campaign run in one process and the same campaign run in shards
 * and merged give the same bytes.
 */
#ifndef MOLDSEG_SWEEP_H
#define MOLDSEG_SWEEP_H

#include "moldseg/api.h"

#include <stddef.h>
#include <stdio.h>

#include "moldseg/burnoff.h"
#include "moldseg/compare.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MS_SWEEP_MAX_AXES 8
#define MS_SWEEP_LABEL_MAX 256
#define MS_SWEEP_MAX_CASES 4096
#define MS_SWEEP_MAX_SEEDS 1000

struct ms_sweep_case {
    char label[MS_SWEEP_LABEL_MAX];     /* axis labels joined by '/' */
    char mixture[MS_BURNOFF_LABEL_MAX]; /* the effective scene's [case] mixture */
    double rate_cm3_s;                  /* its injection rate (0: none given) */
    double diameter_um, weight_percent; /* its filler (a size distribution's diameter: the
                                           middles of its classes weighted by their shares) */
    char *identity;                     /* effective scene (seed fields fixed) and the export
                                           files' sizes and checksums; owned */
    int has_measured;
    struct ms_burnoff_group measured;   /* the sheet's group of this case */
    char measured_path[4096];           /* the sheet, as the campaign file names it, and
                                           " (sheet NAME)" of a workbook's named sheet */
};

struct ms_sweep_job {
    size_t case_index;
    unsigned long seed;
    int done;
    double wt_percent[MS_QUARTERS];     /* NAN: quarter not filled */
    size_t beads[MS_QUARTERS], captured[MS_QUARTERS];
    double end_minus_begin_wt_percent;
    unsigned long long bead_steps;
    unsigned long long surface_misses; /* the run's (ms_sim_counts; 0 expected) */
};

/* A campaign and the results of (some of) its jobs. */
struct ms_sweep {
    char name[MS_SWEEP_LABEL_MAX];
    char version[64];                   /* moldseg version that ran the jobs, "0.1.0 (commit)" */
    size_t naxes;
    char axes[MS_SWEEP_MAX_AXES][64];   /* axis names */
    size_t ncases;
    struct ms_sweep_case *cases;        /* owned */
    char (*case_axes)[MS_SWEEP_MAX_AXES][MS_SWEEP_LABEL_MAX]; /* per case, its label on each axis */
    unsigned long first_seed;
    unsigned seeds;
    size_t njobs;                       /* ncases x seeds */
    struct ms_sweep_job *jobs;          /* owned; job j: case j / seeds, seed first + j % seeds */
    unsigned shard, nshards;            /* 1..N of N; 0 of 0: the whole campaign */
    unsigned job_threads;               /* threads inside each job (1 after load; the results
                                           are the same bytes for any count) */
    /* private to the module */
    void *priv;
};

/* Read a campaign file: axes, cases, their effective scenes (validated)
 * and sheets (read, groups picked). Errors name the file and line, or the
 * case. */
MS_API int ms_sweep_load(const char *path, struct ms_sweep **out);
MS_API void ms_sweep_free(struct ms_sweep *s);

/* Progress: called from the worker threads (serialised) after each job. */
typedef void (*ms_sweep_progress_fn)(void *arg, size_t jobs_done, size_t jobs_total,
                                     const char *case_label, unsigned long seed);

/* Run the jobs of shard `shard` of `nshards` (0 of 0: all), `threads` jobs
 * at once (0: the cores / s->job_threads), each on s->job_threads threads.
 * Every job's earlier result is forgotten first (a campaign may be run
 * again, after ms_sweep_set). */
MS_API int ms_sweep_run(struct ms_sweep *s, unsigned shard, unsigned nshards, unsigned threads,
                        ms_sweep_progress_fn progress, void *arg);

/* Run only the jobs of the cases c with use[c] non-zero (NULL: every case),
 * as ms_sweep_run otherwise; the other cases' jobs are left not done. The
 * field caches a run reads are kept with the campaign for the next run
 * (until ms_sweep_free, or an ms_sweep_set that changes them). */
MS_API int ms_sweep_run_cases(struct ms_sweep *s, const unsigned char *use, unsigned threads, ms_sweep_progress_fn progress, void *arg);

/* One scene-key override "SECTION.KEY=VALUE" on every case's effective
 * scene, after the campaign's own (as a last `[campaign] set`): each case
 * checked (ms_scene_set, ms_scene_validate) before any is changed, their
 * identities made again. Not numerics.seed, seeds or threads (the
 * campaign's own). MS_ERR_INPUT naming the case. What `fit` uses to try a
 * value. */
MS_API int ms_sweep_set(struct ms_sweep *s, const char *assignment);

/* A shard's jobs as JSON (with the whole campaign's cases, so that merging
 * needs no campaign file). */
MS_API int ms_sweep_write_shard(const struct ms_sweep *s, const char *path);
/* Merge shard files into a whole campaign: refuses, naming the files, sets
 * that are incomplete, hold a shard twice, or come from different moldseg
 * versions, campaigns, scenes, exports or seeds. */
MS_API int ms_sweep_merge(const char *const *paths, size_t n, struct ms_sweep **out);

/* Per-case summary of a whole campaign (every job done). */
struct ms_sweep_summary {
    size_t seeds;
    double wt_mean[MS_QUARTERS], wt_sd[MS_QUARTERS];
    double diff_mean, diff_sd;          /* end - begin, wt% */
    size_t beads[MS_QUARTERS], captured[MS_QUARTERS]; /* summed over seeds */
    int has_comparison;
    struct ms_comparison comparison;    /* mean quarters against the sheet's group */
};
MS_API int ms_sweep_summarise(const struct ms_sweep *s, size_t case_index,
                              struct ms_sweep_summary *out);

/* The results table (one row per case), whole or not at all. */
MS_API int ms_sweep_write_csv(const struct ms_sweep *s, const char *path);
MS_API int ms_sweep_write_json(const struct ms_sweep *s, const char *path);
MS_API void ms_sweep_print(const struct ms_sweep *s, FILE *out);
/* The summary plot (PNG or SVG by extension; plot.h): end - begin against
 * the injection rate, one series per (bead size, content), mean +- sd over
 * seeds, and the sheet's quarter 4 - quarter 1 +- sqrt(sd1^2 + sd4^2) where
 * there is one. Cases whose runs did not reach both end quarters are left
 * out. Not thread-safe (PLplot). */
MS_API int ms_sweep_plot(const struct ms_sweep *s, const char *path);

#ifdef __cplusplus
}
#endif
#endif /* MOLDSEG_SWEEP_H */
