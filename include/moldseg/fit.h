/* moldseg — calibration: scene constants fitted to a campaign's burnoff
 * sheets, with intervals and held-out validation (moldseg fit;
 * docs/calibration.md).
 *
 * The objective is Eq. (3) pooled over the campaign: the RMSE of every
 * case's mean quarter contents (over the campaign's seeds) against the
 * measured means, over all quarters that have a measurement and that the
 * melt reached. Each evaluation sets the trial values on every case
 * (ms_sweep_set) and runs the whole campaign through ms_sweep_run_cases on
 * the local cores, with the campaign's own seeds: common random numbers,
 * so the objective moves with the parameters and not with the dice.
 *
 * The search works in a bounded coordinate u of each parameter: x = lo +
 * (hi - lo) L(u), L the logistic function, or log x on [log lo, log hi]
 * where lo > 0 and hi >= 10 lo (a scale constant). One parameter: a grid
 * of MS_FIT_GRID points over the bounds, then GSL's Brent minimiser
 * (gsl_min_fminimizer_brent) in the grid's best bracket; two or more:
 * GSL's Nelder-Mead simplex (gsl_multimin_fminimizer_nmsimplex2) from the
 * middle of the bounds.
 *
 * The interval of a parameter (95 %) is where the sum of squares S =
 * N RMSE^2 stays within z^2 s^2 of its least value (Delta chi^2 = z^2, z =
 * MS_FIT_INTERVAL_Z, or Student's t at 0.975 with N - p degrees of freedom
 * where s is from the residuals), s^2 the mean squared standard error of a measured
 * quarter (sd^2 / n over the specimens, plus the seeds' standard error
 * where there are several), or S_min / (N - p) where that is larger (the
 * fit worse than the measurements' errors explain: the errors scaled up to
 * the misfit, the Birge ratio; it takes in the simulation's own
 * statistical error). S is not taken from single evaluations: the DEM is
 * chaotic, and one evaluation's RMSE jitters with the beads' fates by more
 * than s (docs/calibration.md). So S is a quadratic response surface,
 * fitted by least squares (gsl_multifit_linear) to a design of points
 * around the search's best (+- h, +- 2 h along each parameter and the
 * corners of each pair, h set again at about one standard deviation) and
 * to the evaluations near it: the fitted values are the surface's minimum
 * (then run once for the table), the covariance is 2 s^2 H^-1 with H the
 * surface's Hessian, the interval +- z times its root on the diagonal (in
 * t, so asymmetric in x on a log scale: the profile of the quadratic
 * surface), the correlations from it. Where H is not positive definite,
 * or the surface's least within the bounds lies beyond the evaluations
 * it was fitted to (2.5 h) both before and after the design has moved
 * towards it, the parameters are not
 * identified: their intervals are the bounds, their values the search's
 * best point.
 *
 * Leave one out (--holdout loo, MS_FIT_LOO_SURFACE): every evaluation of
 * the whole campaign keeps each case's sum of squares, so the sum over
 * the cases other than k is known at every point run. Its quadratic
 * response surface, fitted to the same points as the intervals' surface,
 * has a minimum (inside the bounds) that stands for the refit without k;
 * the campaign's case k alone is run once there, its prediction. Where
 * that surface is not positive definite, or its minimum lies beyond the
 * points it was fitted to (or the fit is not identified), case k is
 * refitted exactly as MS_FIT_LOO_REFIT does for every case (a search from
 * the fit's optimum without k), and counted (holdout_refits).
 */
#ifndef MOLDSEG_FIT_H
#define MOLDSEG_FIT_H

#include "moldseg/api.h"

#include <stddef.h>
#include <stdio.h>

#include "moldseg/compare.h"
#include "moldseg/sweep.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MS_FIT_MAX_PARAMS 4
#define MS_FIT_KEY_MAX 96
#define MS_FIT_GRID 7               /* grid points of a one-parameter search and of a curve */
#define MS_FIT_MAX_EVALUATIONS 200  /* default limit of one search */
#define MS_FIT_INTERVAL_Z 1.96      /* the intervals are 95 % (normal errors) */

struct ms_fit_param {
    char key[MS_FIT_KEY_MAX];       /* SECTION.KEY, a real-valued scene key */
    double lo, hi;                  /* bounds, in the unit the key is written in */
};

/* "SECTION.KEY=LO:HI" into *p, checked against the key table: a real
 * number key (not whole, not text, not on/off), LO < HI, both in the key's
 * range. MS_ERR_INPUT naming the key and its range. */
MS_API int ms_fit_parse_param(const char *arg, struct ms_fit_param *p);

enum ms_fit_phase {
    MS_FIT_SEARCH = 0,              /* the search for the least RMSE */
    MS_FIT_INTERVAL,                /* the interval (profile crossings, Hessian) */
    MS_FIT_CURVE,                   /* the objective along one parameter (for the plot) */
    MS_FIT_HOLDOUT,                 /* a refit with one case left out */
    MS_FIT_PREDICT,                 /* the left-out case at its refit's values */
};
MS_API const char *ms_fit_phase_name(enum ms_fit_phase p);

/* One evaluation: one run of the campaign (or of its cases less one). */
struct ms_fit_evaluation {
    size_t index;                   /* 1, 2, ... in the order run */
    enum ms_fit_phase phase;
    long left_out;                  /* the case left out (HOLDOUT, PREDICT), else -1 */
    double x[MS_FIT_MAX_PARAMS];
    double rmse_wt_percent;         /* NAN: no quarter compared */
    size_t quarters;                /* quarters compared */
    double wall_s, cpu_s;           /* what it cost (the process's CPU time) */
};

/* After each evaluation: it, the best RMSE of its search so far, and an
 * estimate of the time left (s; from the mean cost so far and the
 * evaluations the remaining phases usually take). */
typedef void (*ms_fit_progress_fn)(void *arg, const struct ms_fit_evaluation *e, double best_rmse,
                                   double seconds_left);

enum ms_fit_loo {
    MS_FIT_LOO_NONE = 0,            /* no held-out validation */
    MS_FIT_LOO_SURFACE,             /* --holdout loo: the others' response surface, one run */
    MS_FIT_LOO_REFIT,               /* --holdout loo-refit: a search without each case */
};
/* "loo-surface", "loo-refit" (the JSON's "holdout"), "none" */
MS_API const char *ms_fit_loo_name(int loo);

struct ms_fit_options {
    size_t nparams;
    struct ms_fit_param params[MS_FIT_MAX_PARAMS];
    int holdout_loo;                /* enum ms_fit_loo: how each case is left out */
    int curves;                     /* the objective along each parameter through the optimum */
    unsigned jobs;                  /* jobs at once; 0: the cores */
    size_t max_evaluations;         /* of one search; 0: MS_FIT_MAX_EVALUATIONS */
    ms_fit_progress_fn progress;
    void *arg;
};

/* A campaign's case at the fitted values. */
struct ms_fit_case {
    char label[MS_SWEEP_LABEL_MAX];
    struct ms_comparison at_fit;    /* simulated (mean over seeds) against measured */
    double simulated_se_percent[MS_QUARTERS]; /* sd over seeds / sqrt(seeds); 0: one seed */
    /* --holdout loo: the refit without this case, and its prediction */
    double loo_value[MS_FIT_MAX_PARAMS];
    struct ms_comparison predicted; /* this case at loo_value */
    int has_loo;
    int loo_refit;                  /* 1: loo_value from an exact refit (else the surface) */
};

struct ms_fit_result {
    size_t nparams;
    struct ms_fit_param params[MS_FIT_MAX_PARAMS];
    double value[MS_FIT_MAX_PARAMS], low[MS_FIT_MAX_PARAMS], high[MS_FIT_MAX_PARAMS];
    int identified;                 /* 0: the intervals are the bounds (not_identified_because) */
    const char *not_identified_because; /* NULL when identified */
    const char *interval_method;    /* "surface" (the quadratic response surface) */
    double correlation[MS_FIT_MAX_PARAMS][MS_FIT_MAX_PARAMS]; /* NAN with one parameter */
    double rmse_wt_percent;         /* in-sample, at value */
    size_t quarters;
    double sigma_wt_percent;        /* s, a quarter's error the intervals are drawn at */
    const char *sigma_from;         /* "measurements" or "residuals" */
    double interval_z;              /* the intervals' quantile: 1.96, or Student's t
                                     * (0.975, N - p) where s is from the residuals */
    double rmse_edge_wt_percent;    /* sqrt((S_min + s^2) / N): the RMSE at an interval's edge */
    int holdout_loo;                /* enum ms_fit_loo */
    size_t holdout_refits;          /* cases refitted exactly (all of them with loo-refit) */
    double held_out_rmse_wt_percent; /* Eq. (3) over every left-out case's quarters */
    size_t held_out_quarters;
    size_t ncases;
    struct ms_fit_case *cases;      /* owned */
    size_t nevals;
    struct ms_fit_evaluation *evals; /* owned, in the order run */
    int converged;                  /* the main search met its tolerance */
    int stopped;                    /* stopped by a signal: the best point so far */
    double wall_s, cpu_s;
};

/* What a fit refuses before any run (MS_ERR_INPUT): no parameter, the same
 * key twice, a key the campaign owns (numerics.seed, seeds, threads), a
 * case without a measurement, fewer measured quarters than parameters,
 * --holdout loo with fewer than 2 cases, or a value at the bounds that a
 * case's scene refuses (ms_sweep_set at lo and at hi; the campaign is left
 * at hi). */
MS_API int ms_fit_check(struct ms_sweep *s, const struct ms_fit_options *o);

/* The fit (ms_fit_check first). *out gets the result whenever one
 * evaluation was made, also when a later one failed or a signal stopped
 * it (then stopped = 1 and the values are the best so far; the return is
 * MS_ERR_STOPPED). */
MS_API int ms_fit_run(struct ms_sweep *s, const struct ms_fit_options *o,
                      struct ms_fit_result **out);
MS_API void ms_fit_result_free(struct ms_fit_result *r);

/* The result as JSON (parameters[], rmse, held-out rmse, the per-case
 * table, the evaluations' count), every evaluation as CSV, the table on
 * `out`, and the plot (.png, .svg): the objective along each parameter
 * and the fitted against the measured quarters. Whole or not at all. */
MS_API int ms_fit_write_json(const struct ms_fit_result *r, const struct ms_sweep *s, const char *path);
MS_API int ms_fit_write_csv(const struct ms_fit_result *r, const char *path);
MS_API void ms_fit_print(const struct ms_fit_result *r, FILE *out);
MS_API int ms_fit_plot(const struct ms_fit_result *r, const char *path, const char *title);

#ifdef __cplusplus
}
#endif
#endif /* MOLDSEG_FIT_H */
