/* moldseg — calibration of scene constants against a campaign's burnoff
 * sheets (fit.h): the objective, the searches (GSL), the intervals, the
 * leave-one-out refits. The outputs are fit_io.c's. */
#include "moldseg/fit.h"

#include "common/clock.h"
#include "quadratic.h"
#include "moldseg/error.h"
#include "moldseg/scene.h"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_min.h>
#include <gsl/gsl_multimin.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Tolerances of the searches, in the bounded coordinate t in [0, 1] of
 * each parameter (t = L(u) for the simplex). The DEM is chaotic: a change
 * of a key by 0.5 % moves one evaluation's RMSE by as much as a change
 * by 20 % (docs/calibration.md), so a search finer than about 1 % of the
 * range chases that jitter; the response surface (intervals) finds the
 * minimum between. */
#define TOL_T 1e-2
#define SIMPLEX_SIZE 5e-2  /* in u: t moves at most 1/4 as fast */
#define MAX_ITER 60        /* of a bracketing search */

const char *ms_fit_phase_name(enum ms_fit_phase p)
{
    static const char *const names[] = {"search", "interval", "curve", "holdout", "predict"};
    return (unsigned)p < sizeof names / sizeof names[0] ? names[p] : "?";
}

const char *ms_fit_loo_name(int loo)
{
    return loo == MS_FIT_LOO_SURFACE ? "loo-surface" : loo == MS_FIT_LOO_REFIT ? "loo-refit" : "none";
}

/* ------------------------------------------------------------ parameters */

static const struct ms_scene_key_info *key_info(const char *key)
{
    const struct ms_scene_key_info *k;
    size_t n = ms_scene_keys(&k);
    const char *dot = strchr(key, '.');
    if (!dot)
        return NULL;
    for (size_t i = 0; i < n; i++)
        if (strlen(k[i].section) == (size_t)(dot - key) &&
            strncmp(k[i].section, key, (size_t)(dot - key)) == 0 && strcmp(k[i].key, dot + 1) == 0)
            return &k[i];
    return NULL;
}

static int in_range(const struct ms_scene_key_info *k, double v)
{
    return (k->min_open ? v > k->min : v >= k->min) && v <= k->max;
}

int ms_fit_parse_param(const char *arg, struct ms_fit_param *p)
{
    memset(p, 0, sizeof *p);
    const char *eq = strchr(arg, '=');
    if (!eq || eq == arg || (size_t)(eq - arg) >= sizeof p->key)
        return ms_error(MS_ERR_INPUT, "--param %s: not SECTION.KEY=LO:HI", arg);
    memcpy(p->key, arg, (size_t)(eq - arg));
    const struct ms_scene_key_info *k = key_info(p->key);
    if (!k)
        return ms_error(MS_ERR_INPUT, "--param %s: no scene key '%s' (moldseg run --help lists "
                        "them)", arg, p->key);
    if (!k->real)
        return ms_error(MS_ERR_INPUT, "--param %s: [%s] %s is not a real number (%s): only "
                        "real-valued keys can be fitted", arg, k->section, k->key,
                        k->range[0] ? k->range : "text");
    char *end, *end2;
    p->lo = strtod(eq + 1, &end);
    if (end == eq + 1 || *end != ':')
        return ms_error(MS_ERR_INPUT, "--param %s: the bounds are not LO:HI (two numbers)", arg);
    p->hi = strtod(end + 1, &end2);
    if (end2 == end + 1 || *end2 || !isfinite(p->lo) || !isfinite(p->hi))
        return ms_error(MS_ERR_INPUT, "--param %s: the bounds are not LO:HI (two finite numbers)",
                        arg);
    if (!(p->lo < p->hi))
        return ms_error(MS_ERR_INPUT, "--param %s: the bounds are reversed or empty (LO < HI)",
                        arg);
    if (!in_range(k, p->lo) || !in_range(k, p->hi))
        return ms_error(MS_ERR_INPUT, "--param %s: bounds outside the range of [%s] %s (%s%s%s)",
                        arg, k->section, k->key, k->range, k->unit[0] ? ", " : "", k->unit);
    return MS_OK;
}

/* A scale constant (lo > 0, a decade or more): searched in log x. */
static int log_scale(const struct ms_fit_param *p)
{
    return p->lo > 0 && p->hi >= 10 * p->lo;
}

static double x_of_t(const struct ms_fit_param *p, double t)
{
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    if (log_scale(p))
        return t >= 1 ? p->hi : t <= 0 ? p->lo : exp(log(p->lo) + t * log(p->hi / p->lo));
    return t >= 1 ? p->hi : p->lo + t * (p->hi - p->lo);
}

static double t_of_u(double u)
{
    return 1.0 / (1.0 + exp(-u));
}

static double u_of_t(double t)
{
    t = t < 1e-9 ? 1e-9 : t > 1 - 1e-9 ? 1 - 1e-9 : t;
    return log(t / (1 - t));
}

/* ------------------------------------------------------------- the fitter */

struct fitter {
    struct ms_sweep *s;
    const struct ms_fit_options *o;
    struct ms_fit_result *r;
    size_t p;
    unsigned char *use;           /* the cases of the current objective */
    long left_out;                /* -1: all */
    enum ms_fit_phase phase;
    int rc;                       /* the first failure; every later evaluation is refused */
    size_t cap;                   /* of r->evals */
    double best;                  /* of the current search */
    double best_t[MS_FIT_MAX_PARAMS];
    double t[MS_FIT_MAX_PARAMS];  /* the other parameters while one is searched (1-D) */
    size_t planned;               /* evaluations planned for the whole fit, updated */
    double meas_s2;               /* the measurements' part of s^2 */
    int table;                    /* 1: this evaluation's table is the fit's */
    double *case_ss;              /* [evaluation * ncases + case]: that case's sum of squares */
    int has_surface;              /* the intervals' surface is positive definite, at: */
    double stc[MS_FIT_MAX_PARAMS], sh[MS_FIT_MAX_PARAMS]; /* its centre and steps (in t) */
    double t0_wall, t0_cpu;
};

static double cpu_now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The per-case comparison of a run (the used cases) and the pooled sum. */
static int case_comparison(const struct ms_sweep *s, size_t c, struct ms_comparison *cmp,
                           double *se)
{
    struct ms_sweep_summary u;
    int rc = ms_sweep_summarise(s, c, &u);
    if (rc)
        return rc;
    if (!u.has_comparison) {
        memset(cmp, 0, sizeof *cmp);
        cmp->rmse_percent = NAN;
    } else {
        *cmp = u.comparison;
    }
    for (int q = 0; q < MS_QUARTERS; q++)
        se[q] = u.seeds > 1 ? u.wt_sd[q] / sqrt((double)u.seeds) : 0.0;
    return MS_OK;
}

/* Evaluate the objective at t (every parameter in [0, 1]): the RMSE over
 * the used cases. An identical point of the same objective is not run
 * twice. */
static double evaluate(struct fitter *f, const double *t)
{
    if (!f->rc && ms_stop_signal()) /* also between runs, and for a point run before */
        f->rc = ms_error(MS_ERR_STOPPED, "fit: stopped (signal %d)", ms_stop_signal());
    if (f->rc)
        return HUGE_VAL;
    struct ms_fit_result *r = f->r;
    double x[MS_FIT_MAX_PARAMS] = {0};
    for (size_t i = 0; i < f->p; i++)
        x[i] = x_of_t(&r->params[i], t[i]);
    for (size_t k = 0; k < r->nevals; k++)
        if (!f->table && r->evals[k].left_out == f->left_out && r->evals[k].phase != MS_FIT_PREDICT &&
            f->phase != MS_FIT_PREDICT && memcmp(r->evals[k].x, x, sizeof x) == 0)
            return isfinite(r->evals[k].rmse_wt_percent) ? r->evals[k].rmse_wt_percent : HUGE_VAL;
    if (r->nevals == f->cap) {
        size_t cap = f->cap ? 2 * f->cap : 64;
        struct ms_fit_evaluation *e = realloc(r->evals, cap * sizeof *e);
        if (!e) {
            f->rc = ms_error(MS_ERR_NOMEM, "out of memory");
            return HUGE_VAL;
        }
        r->evals = e;
        double *css = realloc(f->case_ss, cap * (f->s->ncases ? f->s->ncases : 1) * sizeof *css);
        if (!css) {
            f->rc = ms_error(MS_ERR_NOMEM, "out of memory");
            return HUGE_VAL;
        }
        f->case_ss = css;
        f->cap = cap;
    }
    double w0 = ms_now_s(), c0 = cpu_now_s();
    int rc = MS_OK;
    for (size_t i = 0; !rc && i < f->p; i++) {
        char set[MS_FIT_KEY_MAX + 40];
        snprintf(set, sizeof set, "%s=%.17g", r->params[i].key, x[i]);
        rc = ms_sweep_set(f->s, set);
    }
    if (!rc)
        rc = ms_sweep_run_cases(f->s, f->use, f->o->jobs, NULL, NULL);
    double ss = 0;
    size_t nq = 0;
    struct ms_comparison *cmp = calloc(f->s->ncases, sizeof *cmp);
    double (*se)[MS_QUARTERS] = calloc(f->s->ncases, sizeof *se);
    if (!rc && (!cmp || !se))
        rc = ms_error(MS_ERR_NOMEM, "out of memory");
    for (size_t c = 0; !rc && c < f->s->ncases; c++) {
        if (!f->use[c])
            continue;
        if ((rc = case_comparison(f->s, c, &cmp[c], se[c])))
            break;
        for (int q = 0; q < MS_QUARTERS; q++)
            if (cmp[c].have[q]) {
                double d = cmp[c].simulated_percent[q] - cmp[c].measured_percent[q];
                ss += d * d;
                nq++;
            }
    }
    double *css = &f->case_ss[r->nevals * f->s->ncases];
    for (size_t c = 0; !rc && c < f->s->ncases; c++) {
        css[c] = 0;
        for (int q = 0; f->use[c] && q < MS_QUARTERS; q++)
            if (cmp[c].have[q]) {
                double d = cmp[c].simulated_percent[q] - cmp[c].measured_percent[q];
                css[c] += d * d;
            }
    }
    struct ms_fit_evaluation *e = &r->evals[r->nevals];
    memset(e, 0, sizeof *e);
    e->index = r->nevals + 1;
    e->phase = f->phase;
    e->left_out = f->left_out;
    memcpy(e->x, x, sizeof x);
    e->quarters = nq;
    e->rmse_wt_percent = nq ? sqrt(ss / (double)nq) : NAN;
    e->wall_s = ms_now_s() - w0;
    e->cpu_s = cpu_now_s() - c0;
    if (rc) {
        f->rc = rc;
        free(cmp);
        free(se);
        return HUGE_VAL;
    }
    r->nevals++;
    double v = nq ? e->rmse_wt_percent : HUGE_VAL;
    int is_search = f->phase == MS_FIT_SEARCH || f->phase == MS_FIT_HOLDOUT;
    int better = is_search && v < f->best;
    if (better) {
        f->best = v;
        memcpy(f->best_t, t, f->p * sizeof *t);
    }
    if ((better && f->phase == MS_FIT_SEARCH) || f->table) { /* the table at the fit's point */
        for (size_t c = 0; c < f->s->ncases; c++) {
            r->cases[c].at_fit = cmp[c];
            memcpy(r->cases[c].simulated_se_percent, se[c], sizeof se[c]);
        }
        memcpy(r->value, x, sizeof x);
        r->rmse_wt_percent = v;
        r->quarters = nq;
    }
    if (f->phase == MS_FIT_PREDICT && f->left_out >= 0)
        r->cases[f->left_out].predicted = cmp[f->left_out];
    free(cmp);
    free(se);
    if (f->o->progress) {
        double spent = ms_now_s() - f->t0_wall;
        size_t left = f->planned > r->nevals ? f->planned - r->nevals : 1;
        f->o->progress(f->o->arg, e, f->best, spent / (double)r->nevals * (double)left);
    }
    return v;
}

/* The objective of GSL's one-dimensional searches: parameter 0 at t. */
static double fn_1d(double t, void *arg)
{
    struct fitter *f = arg;
    double tt[MS_FIT_MAX_PARAMS];
    memcpy(tt, f->t, sizeof tt);
    tt[0] = t;
    return evaluate(f, tt);
}

/* GSL's simplex: every parameter in u. */
static double fn_nd(const gsl_vector *u, void *arg)
{
    struct fitter *f = arg;
    double t[MS_FIT_MAX_PARAMS];
    for (size_t i = 0; i < f->p; i++)
        t[i] = t_of_u(gsl_vector_get(u, i));
    return evaluate(f, t);
}

/* Brent's minimiser on [a, b] around x (f(x) below both ends), to TOL_T. */
static int brent_min(struct fitter *f, double a, double x, double b, double fx, double fa,
                     double fb)
{
    gsl_function F = {.function = fn_1d, .params = f};
    gsl_min_fminimizer *m = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
    if (!m)
        return f->rc = ms_error(MS_ERR_NOMEM, "out of memory");
    int st = gsl_min_fminimizer_set_with_values(m, &F, x, fx, a, fa, b, fb);
    for (int it = 0; st == GSL_SUCCESS && !f->rc && it < MAX_ITER; it++) {
        st = gsl_min_fminimizer_iterate(m);
        if (st)
            break;
        double lo = gsl_min_fminimizer_x_lower(m), hi = gsl_min_fminimizer_x_upper(m);
        if (gsl_min_test_interval(lo, hi, TOL_T, 0.0) == GSL_SUCCESS) {
            if (f->phase == MS_FIT_SEARCH)
                f->r->converged = 1;
            break;
        }
    }
    gsl_min_fminimizer_free(m);
    return f->rc;
}

/* One parameter from a grid over the bounds, the grid's best point then
 * bracketed for Brent. */
static int search_1d_grid(struct fitter *f)
{
    double g[MS_FIT_GRID], ft[MS_FIT_GRID];
    size_t best = 0;
    for (size_t k = 0; k < MS_FIT_GRID && !f->rc; k++) {
        g[k] = (k + 0.5) / MS_FIT_GRID;
        ft[k] = fn_1d(g[k], f);
        if (ft[k] < ft[best])
            best = k;
    }
    if (f->rc)
        return f->rc;
    double a = best ? g[best - 1] : 0.0, b = best + 1 < MS_FIT_GRID ? g[best + 1] : 1.0;
    double fa = best ? ft[best - 1] : fn_1d(a, f), fb = best + 1 < MS_FIT_GRID ? ft[best + 1] : fn_1d(b, f);
    if (f->rc)
        return f->rc;
    if (!(ft[best] < fa && ft[best] < fb)) { /* the least value at a bound (or a flat stretch) */
        f->r->converged = f->phase == MS_FIT_SEARCH;
        return MS_OK;
    }
    return brent_min(f, a, g[best], b, ft[best], fa, fb);
}

/* One parameter from a start t0 (a refit): a bracket grown from t0 (the
 * step doubled, moving to the lower side) for Brent, or the bound where
 * the objective is least. */
static int search_1d_from(struct fitter *f, double t0)
{
    double d = 0.05, x = t0, fx = fn_1d(x, f);
    for (int it = 0; it < 20 && !f->rc; it++) {
        double a = fmax(0.0, x - d), b = fmin(1.0, x + d);
        double fa = fn_1d(a, f), fb = fn_1d(b, f);
        if (f->rc)
            break;
        if (fx < fa && fx < fb)
            return brent_min(f, a, x, b, fx, fa, fb);
        if (fa < fb ? a == 0.0 && fa <= fx : b == 1.0 && fb <= fx)
            return MS_OK; /* least at a bound */
        if (fmin(fa, fb) <= fx) {
            x = fa < fb ? a : b;
            fx = fmin(fa, fb);
        }
        d *= 2;
    }
    return f->rc;
}

/* Two or more parameters: GSL's simplex from t0, steps `step` in u. */
static int search_nd(struct fitter *f, const double *t0, double step)
{
    size_t p = f->p;
    gsl_multimin_function F = {.f = fn_nd, .n = p, .params = f};
    gsl_vector *u = gsl_vector_alloc(p), *ss = gsl_vector_alloc(p);
    gsl_multimin_fminimizer *m = gsl_multimin_fminimizer_alloc(gsl_multimin_fminimizer_nmsimplex2, p);
    if (!u || !ss || !m) {
        f->rc = ms_error(MS_ERR_NOMEM, "out of memory");
    } else {
        for (size_t i = 0; i < p; i++) {
            gsl_vector_set(u, i, u_of_t(t0[i]));
            gsl_vector_set(ss, i, step);
        }
        size_t max = f->o->max_evaluations ? f->o->max_evaluations : MS_FIT_MAX_EVALUATIONS;
        size_t first = f->r->nevals;
        int st = gsl_multimin_fminimizer_set(m, &F, u, ss);
        /* iterations counted too: at a bound every trial point is the
         * bound's (L(u) is 1 to double precision), run once, and the
         * simplex may wander there without new evaluations */
        for (size_t it = 0; st == GSL_SUCCESS && !f->rc && f->r->nevals - first < max &&
                            it < 4 * max; it++) {
            st = gsl_multimin_fminimizer_iterate(m);
            if (st || f->rc)
                break;
            if (gsl_multimin_test_size(gsl_multimin_fminimizer_size(m), SIMPLEX_SIZE) ==
                GSL_SUCCESS) {
                if (f->phase == MS_FIT_SEARCH)
                    f->r->converged = 1;
                break;
            }
        }
    }
    gsl_multimin_fminimizer_free(m);
    gsl_vector_free(u);
    gsl_vector_free(ss);
    return f->rc;
}

/* --------------------------------------------------------------- intervals */

/* The measurements' part of s^2 (fit.h), from the table at the search's
 * best point: the mean over the compared quarters of the sheet's sd^2 / n
 * and the seeds' se^2. */
static void measurement_s2(struct fitter *f)
{
    const struct ms_fit_result *r = f->r;
    double sum = 0;
    size_t n = 0;
    for (size_t c = 0; c < r->ncases; c++)
        for (int q = 0; q < MS_QUARTERS; q++)
            if (r->cases[c].at_fit.have[q]) {
                const struct ms_comparison *m = &r->cases[c].at_fit;
                double sm = m->samples[q] ? m->measured_sd_percent[q] / sqrt((double)m->samples[q]) : 0;
                double ss = r->cases[c].simulated_se_percent[q];
                sum += sm * sm + ss * ss;
                n++;
            }
    f->meas_s2 = n ? sum / (double)n : 0;
}

static double t_of_x(const struct ms_fit_param *p, double x)
{
    if (log_scale(p))
        return log(x / p->lo) / log(p->hi / p->lo);
    return (x - p->lo) / (p->hi - p->lo);
}

/* The design of the quadratic response surface of S = N RMSE^2 around tc
 * (surface_fit): the points tc +- h_i, tc +- 2 h_i and the corners tc +-
 * h_i +- h_j (each in [0, 1]), run; the surface S(tc + d) = c0 + g.d +
 * d.H.d / 2 is fitted to them and to every other evaluation of the whole
 * campaign within 2.5 h of tc. The DEM is chaotic: one evaluation's S jitters with the beads'
 * fates (docs/calibration.md), so the surface, not the lowest point,
 * carries the curvature. */
static int design(struct fitter *f, const double *tc, const double *h)
{
    size_t p = f->p;
    const int sgn[2] = {1, -1};
    for (size_t i = 0; i < p && !f->rc; i++)
        for (int m = 1; m <= 2 && !f->rc; m++)
            for (int k = 0; k < 2 && !f->rc; k++) {
                double t[MS_FIT_MAX_PARAMS];
                memcpy(t, tc, p * sizeof *t);
                t[i] = fmin(1.0, fmax(0.0, tc[i] + sgn[k] * m * h[i]));
                evaluate(f, t);
            }
    for (size_t i = 0; i < p && !f->rc; i++)
        for (size_t j = i + 1; j < p && !f->rc; j++)
            for (int k = 0; k < 4 && !f->rc; k++) {
                double t[MS_FIT_MAX_PARAMS];
                memcpy(t, tc, p * sizeof *t);
                t[i] = fmin(1.0, fmax(0.0, tc[i] + sgn[k & 1] * h[i]));
                t[j] = fmin(1.0, fmax(0.0, tc[j] + sgn[k >> 1] * h[j]));
                evaluate(f, t);
            }
    return f->rc;
}

/* How far from its centre, in design steps h, a surface is fitted to the
 * evaluations, and trusted (our choice: the design's points lie within
 * 2 h; the evaluations of the search near them within this). */
#define SURFACE_REACH 2.5

/* The quadratic response surface of S around tc (design() above) from
 * every evaluation of the whole campaign within 2.5 h of tc: S of all the
 * cases (leave < 0), or of all but case `leave` (leave one out, fit.h).
 * MS_OK or the error (not recorded in f->rc: a leave-one-out surface that
 * cannot be fitted is refitted exactly). */
static int surface_fit(struct fitter *f, const double *tc, const double *h, long leave,
                       double *H, double *g, double *c0)
{
    const struct ms_fit_result *r = f->r;
    size_t p = f->p, n = 0;
    double *d = malloc((r->nevals ? r->nevals : 1) * p * sizeof *d);
    double *y = malloc((r->nevals ? r->nevals : 1) * sizeof *y);
    if (!d || !y) {
        free(d);
        free(y);
        return ms_error(MS_ERR_NOMEM, "out of memory");
    }
    for (size_t k = 0; k < r->nevals; k++) {
        const struct ms_fit_evaluation *e = &r->evals[k];
        if (e->left_out >= 0 || e->phase == MS_FIT_PREDICT || !isfinite(e->rmse_wt_percent))
            continue;
        int near = 1;
        for (size_t i = 0; i < p; i++) {
            d[n * p + i] = t_of_x(&r->params[i], e->x[i]) - tc[i];
            near &= fabs(d[n * p + i]) <= SURFACE_REACH * h[i] + 1e-12;
        }
        if (!near)
            continue;
        if (leave < 0) {
            y[n] = (double)e->quarters * e->rmse_wt_percent * e->rmse_wt_percent;
        } else {
            y[n] = 0;
            for (size_t c = 0; c < r->ncases; c++)
                if (c != (size_t)leave)
                    y[n] += f->case_ss[k * r->ncases + c];
        }
        n++;
    }
    int rc = ms_quadratic_fit(p, n, d, y, H, g, c0);
    free(d);
    free(y);
    return rc;
}

/* The least of the surface S(tc + d) = c0 + g.d + d.H.d / 2 within the
 * bounds (tc + d in [0, 1]), into d: 1 where it lies within the points
 * the surface was fitted to (SURFACE_REACH h of tc along each key), 0
 * where it lies beyond them or H is not positive definite. */
static int least_within_reach(size_t p, const double *H, const double *g, const double *tc,
                              const double *h, double *d)
{
    double lo[MS_FIT_MAX_PARAMS] = {0}, hi[MS_FIT_MAX_PARAMS] = {0};
    for (size_t i = 0; i < p; i++) {
        lo[i] = -tc[i];
        hi[i] = 1.0 - tc[i];
    }
    if (!ms_quadratic_box_min(p, H, g, lo, hi, d))
        return 0;
    for (size_t i = 0; i < p; i++)
        if (fabs(d[i]) > SURFACE_REACH * h[i] + 1e-12)
            return 0;
    return 1;
}

/* The intervals from the response surface (fit.h): its minimum (within
 * the design's reach of the search's best point), covariance 2 s^2 H^-1;
 * the design's steps set again once at about one interval. Then one run at
 * the surface's minimum: the fitted values and their table. */
static int intervals(struct fitter *f)
{
    struct ms_fit_result *r = f->r;
    size_t p = f->p;
    double tc[MS_FIT_MAX_PARAMS], h[MS_FIT_MAX_PARAMS], ts[MS_FIT_MAX_PARAMS] = {0};
    double H[MS_FIT_MAX_PARAMS * MS_FIT_MAX_PARAMS] = {0}, g[MS_FIT_MAX_PARAMS] = {0}, c0 = 0;
    double sd[MS_FIT_MAX_PARAMS] = {0}, s2 = 0, Ss = 0, N = (double)r->quarters;
    memcpy(tc, f->best_t, sizeof tc);
    for (size_t i = 0; i < p; i++)
        h[i] = 0.1;
    r->interval_method = "surface";
    r->not_identified_because = NULL;
    gsl_matrix *m = gsl_matrix_alloc(p, p);
    gsl_vector *gv = gsl_vector_alloc(p), *st = gsl_vector_alloc(p);
    if (!m || !gv || !st)
        f->rc = ms_error(MS_ERR_NOMEM, "out of memory");
    int ok = 0, beyond_before = 0;
    for (int pass = 0; pass < 2 && !f->rc; pass++) {
        if (design(f, tc, h) || (f->rc = surface_fit(f, tc, h, -1, H, g, &c0)))
            break;
        for (size_t i = 0; i < p; i++) {
            gsl_vector_set(gv, i, g[i]);
            for (size_t j = 0; j < p; j++)
                gsl_matrix_set(m, i, j, H[i * p + j]);
        }
        ok = gsl_linalg_cholesky_decomp1(m) == GSL_SUCCESS &&
             gsl_linalg_cholesky_solve(m, gv, st) == GSL_SUCCESS &&
             gsl_linalg_cholesky_invert(m) == GSL_SUCCESS;
        if (!ok) {
            r->not_identified_because = "the surface is not positive definite";
            break;
        }
        /* the minimum -H^-1 g, no further than the design reaches. Where
         * the surface's least within the bounds lies beyond the points it
         * was fitted to (least_within_reach: the leave-one-out surfaces'
         * rule too) it is not the surface's to give: the design
         * moves towards it (the next pass), and if the next surface's
         * least lies beyond its points too, the fit is not identified */
        double d[MS_FIT_MAX_PARAMS], least[MS_FIT_MAX_PARAMS];
        int beyond = !least_within_reach(p, H, g, tc, h, least);
        for (size_t i = 0; i < p; i++) {
            d[i] = -gsl_vector_get(st, i);
            d[i] = fmax(-2 * h[i], fmin(2 * h[i], d[i]));
            ts[i] = fmin(1.0, fmax(0.0, tc[i] + d[i]));
            d[i] = ts[i] - tc[i];
        }
        Ss = c0;
        for (size_t i = 0; i < p; i++) {
            Ss += g[i] * d[i];
            for (size_t j = 0; j < p; j++)
                Ss += 0.5 * d[i] * H[i * p + j] * d[j];
        }
        Ss = fmax(Ss, 0.0);
        double resid = r->quarters > p ? Ss / (double)(r->quarters - p) : 0;
        r->sigma_from = resid > f->meas_s2 ? "residuals" : "measurements";
        s2 = fmax(resid, f->meas_s2);
        int again = beyond;
        for (size_t i = 0; i < p; i++) {
            sd[i] = sqrt(2 * s2 * gsl_matrix_get(m, i, i));
            if (!(sd[i] > h[i] / 3 && sd[i] < 3 * h[i]))
                again = 1;
        }
        memcpy(f->stc, tc, sizeof tc);
        memcpy(f->sh, h, sizeof h);
        if (beyond && beyond_before) {
            ok = 0;
            r->not_identified_because = "the surface's minimum lies beyond the runs it was "
                                        "fitted to, twice";
            break;
        }
        beyond_before = beyond;
        if (!again || pass == 1)
            break;
        for (size_t i = 0; i < p; i++) {
            h[i] = fmax(0.02, fmin(0.25, sd[i]));
            tc[i] = ts[i];
        }
    }
    r->identified = ok;
    f->has_surface = ok;
    if (!f->rc && ok) {
        /* s estimated from the misfit itself (N - p degrees of freedom):
         * Student's t quantile instead of the normal one, which with the
         * few quarters of a campaign (8 quarters, 2 keys: t = 2.45 against
         * 1.96) would leave the intervals too narrow */
        double z = MS_FIT_INTERVAL_Z;
        if (strcmp(r->sigma_from, "residuals") == 0 && r->quarters > p)
            z = gsl_cdf_tdist_Pinv(0.975, (double)(r->quarters - p));
        r->interval_z = z;
        r->sigma_wt_percent = sqrt(s2);
        r->rmse_edge_wt_percent = sqrt((Ss + z * z * s2) / N);
        for (size_t i = 0; i < p; i++) {
            const struct ms_fit_param *q = &r->params[i];
            r->low[i] = x_of_t(q, ts[i] - z * sd[i]);
            r->high[i] = x_of_t(q, ts[i] + z * sd[i]);
            for (size_t j = 0; j < p; j++)
                r->correlation[i][j] = p > 1 ? gsl_matrix_get(m, i, j) /
                                                   sqrt(gsl_matrix_get(m, i, i) *
                                                        gsl_matrix_get(m, j, j))
                                             : NAN;
        }
        f->table = 1; /* the fitted values and their table: one run there */
        evaluate(f, ts);
        f->table = 0;
        memcpy(f->best_t, ts, sizeof ts);
    } else if (!f->rc) { /* not identified: the bounds, the search's best point */
        for (size_t i = 0; i < p; i++) {
            r->low[i] = r->params[i].lo;
            r->high[i] = r->params[i].hi;
        }
    }
    gsl_matrix_free(m);
    gsl_vector_free(gv);
    gsl_vector_free(st);
    return f->rc;
}

/* ---------------------------------------------------------------- the fit */

int ms_fit_check(struct ms_sweep *s, const struct ms_fit_options *o)
{
    if (o->nparams == 0)
        return ms_error(MS_ERR_INPUT, "fit: no --param SECTION.KEY=LO:HI");
    if (o->nparams > MS_FIT_MAX_PARAMS)
        return ms_error(MS_ERR_INPUT, "fit: at most %d parameters", MS_FIT_MAX_PARAMS);
    size_t quarters = 0;
    for (size_t i = 0; i < o->nparams; i++) {
        struct ms_fit_param p;
        char arg[MS_FIT_KEY_MAX + 64];
        snprintf(arg, sizeof arg, "%s=%.17g:%.17g", o->params[i].key, o->params[i].lo,
                 o->params[i].hi);
        int rc = ms_fit_parse_param(arg, &p);
        if (rc)
            return rc;
        for (size_t j = 0; j < i; j++)
            if (strcmp(o->params[i].key, o->params[j].key) == 0)
                return ms_error(MS_ERR_INPUT, "fit: --param %s is given twice", o->params[i].key);
    }
    for (size_t c = 0; c < s->ncases; c++) {
        const struct ms_sweep_case *cs = &s->cases[c];
        if (!cs->has_measured)
            return ms_error(MS_ERR_INPUT, "%s: case '%s' has no measurement (measured = SHEET "
                            "in [campaign] or its axis entry): a fit needs every case measured",
                            s->name, cs->label);
        for (int q = 0; q < MS_QUARTERS; q++)
            quarters += cs->measured.count[q] > 0;
    }
    if (quarters < o->nparams)
        return ms_error(MS_ERR_INPUT, "%s: %zu measured quarter%s for %zu parameters: a fit "
                        "needs at least as many quarters as parameters", s->name, quarters,
                        quarters == 1 ? "" : "s", o->nparams);
    if (o->holdout_loo && s->ncases < 2)
        return ms_error(MS_ERR_INPUT, "%s: --holdout loo needs at least 2 cases", s->name);
    /* every case takes both bounds (a scene's cross-key checks) */
    for (int end = 0; end < 2; end++)
        for (size_t i = 0; i < o->nparams; i++) {
            char set[MS_FIT_KEY_MAX + 40];
            snprintf(set, sizeof set, "%s=%.17g", o->params[i].key,
                     end ? o->params[i].hi : o->params[i].lo);
            int rc = ms_sweep_set(s, set);
            if (rc)
                return ms_error(rc, "--param %s: %s", o->params[i].key, ms_error_message());
        }
    return MS_OK;
}

/* Evaluations a fit usually takes (for the time left; docs/calibration.md). */
static size_t planned(size_t p, size_t ncases, int loo, int curves)
{
    size_t search = p == 1 ? MS_FIT_GRID + 12 : 25 * p;
    size_t interval = 2 * (4 * p + 2 * p * (p - 1)) + 1;
    size_t refit = p == 1 ? 12 : 15 * p;
    return search + interval + (curves && p > 1 ? MS_FIT_GRID * p : 0) +
           (loo == MS_FIT_LOO_REFIT ? ncases * (refit + 1) : loo ? ncases : 0);
}

static void result_free(struct ms_fit_result *r)
{
    if (!r)
        return;
    free(r->cases);
    free(r->evals);
    free(r);
}

void ms_fit_result_free(struct ms_fit_result *r)
{
    result_free(r);
}

static void search(struct fitter *f, const double *t0, double step)
{
    f->best = HUGE_VAL;
    if (f->p == 1) {
        memcpy(f->t, t0, sizeof f->t);
        if (step > 0.5)
            search_1d_grid(f);
        else
            search_1d_from(f, t0[0]);
    } else {
        search_nd(f, t0, step);
    }
}

/* The refit without case k from the others' response surface (fit.h):
 * 1 and its point t, or 0 where that surface is not positive definite or
 * its least (in the bounds) lies beyond the points it was fitted to. */
static int loo_surface(struct fitter *f, size_t k, double *t)
{
    size_t p = f->p;
    double H[MS_FIT_MAX_PARAMS * MS_FIT_MAX_PARAMS], g[MS_FIT_MAX_PARAMS], c0,
        d[MS_FIT_MAX_PARAMS];
    if (!f->has_surface)
        return 0;
    int rc = surface_fit(f, f->stc, f->sh, (long)k, H, g, &c0);
    if (rc == MS_ERR_NOMEM)
        f->rc = rc;
    if (rc || !least_within_reach(p, H, g, f->stc, f->sh, d))
        return 0;
    for (size_t i = 0; i < p; i++)
        t[i] = f->stc[i] + d[i];
    return 1;
}

/* Leave each case out: its refit (the others' surface, or a search from
 * the fit's optimum without it), then the case alone at the refit's
 * values, its prediction. */
static void leave_one_out(struct fitter *f, const double *best_t)
{
    struct ms_fit_result *r = f->r;
    struct ms_sweep *s = f->s;
    double ss = 0;
    size_t nq = 0;
    for (size_t k = 0; k < s->ncases && !f->rc; k++) {
        double t[MS_FIT_MAX_PARAMS] = {0};
        int refit = f->o->holdout_loo == MS_FIT_LOO_REFIT || !loo_surface(f, k, t);
        f->left_out = (long)k;
        if (refit && !f->rc) {
            for (size_t c = 0; c < s->ncases; c++)
                f->use[c] = c != k;
            f->phase = MS_FIT_HOLDOUT;
            search(f, best_t, 0.3);
            if (f->rc || !isfinite(f->best))
                break;
            memcpy(t, f->best_t, sizeof t);
            r->holdout_refits++;
        }
        for (size_t c = 0; c < s->ncases; c++)
            f->use[c] = c == k;
        f->phase = MS_FIT_PREDICT;
        evaluate(f, t);
        if (f->rc)
            break;
        struct ms_fit_case *fc = &r->cases[k];
        for (size_t i = 0; i < f->p; i++)
            fc->loo_value[i] = x_of_t(&r->params[i], t[i]);
        fc->has_loo = 1;
        fc->loo_refit = refit;
        for (int q = 0; q < MS_QUARTERS; q++)
            if (fc->predicted.have[q]) {
                double d = fc->predicted.simulated_percent[q] - fc->predicted.measured_percent[q];
                ss += d * d;
                nq++;
            }
    }
    if (!f->rc) {
        r->held_out_quarters = nq;
        r->held_out_rmse_wt_percent = nq ? sqrt(ss / (double)nq) : NAN;
    }
}

int ms_fit_run(struct ms_sweep *s, const struct ms_fit_options *o, struct ms_fit_result **out)
{
    *out = NULL;
    struct ms_fit_result *r = calloc(1, sizeof *r);
    struct fitter f = {.s = s, .o = o, .r = r, .p = o->nparams, .left_out = -1};
    if (r) {
        r->cases = calloc(s->ncases ? s->ncases : 1, sizeof *r->cases);
        f.use = calloc(s->ncases ? s->ncases : 1, 1);
    }
    if (!r || !r->cases || !f.use) {
        if (r)
            free(r->cases);
        free(r);
        free(f.use);
        return ms_error(MS_ERR_NOMEM, "out of memory");
    }
    r->nparams = o->nparams;
    memcpy(r->params, o->params, sizeof r->params);
    r->ncases = s->ncases;
    r->holdout_loo = o->holdout_loo;
    r->held_out_rmse_wt_percent = NAN;
    r->rmse_wt_percent = NAN;
    r->interval_method = "surface";
    r->sigma_from = "measurements";
    r->interval_z = MS_FIT_INTERVAL_Z;
    for (size_t i = 0; i < MS_FIT_MAX_PARAMS; i++)
        for (size_t j = 0; j < MS_FIT_MAX_PARAMS; j++)
            r->correlation[i][j] = NAN;
    for (size_t c = 0; c < s->ncases; c++) {
        snprintf(r->cases[c].label, sizeof r->cases[c].label, "%s", s->cases[c].label);
        f.use[c] = 1;
    }
    f.planned = planned(f.p, s->ncases, o->holdout_loo, o->curves);
    f.t0_wall = ms_now_s();
    f.t0_cpu = cpu_now_s();
    double mid[MS_FIT_MAX_PARAMS];
    for (size_t i = 0; i < MS_FIT_MAX_PARAMS; i++)
        mid[i] = 0.5;
    /* 1. the search: a grid (one parameter) or the simplex from the middle,
     * steps of 1 in u (t from 0.27 to 0.73) */
    f.phase = MS_FIT_SEARCH;
    search(&f, mid, 1.0);
    double best_t[MS_FIT_MAX_PARAMS];
    memcpy(best_t, f.best_t, sizeof best_t);
    for (size_t i = 0; i < f.p; i++)
        r->low[i] = r->high[i] = r->value[i];
    /* 2. the intervals, and the fitted values at the surface's minimum */
    if (!f.rc && isfinite(f.best)) {
        measurement_s2(&f);
        f.phase = MS_FIT_INTERVAL;
        intervals(&f);
        memcpy(best_t, f.best_t, sizeof best_t);
    }
    /* 3. the objective along each parameter through the optimum (one
     * parameter: the search's own evaluations are that curve) */
    if (!f.rc && o->curves && f.p > 1) {
        f.phase = MS_FIT_CURVE;
        for (size_t i = 0; i < f.p && !f.rc; i++)
            for (size_t k = 0; k < MS_FIT_GRID && !f.rc; k++) {
                double t[MS_FIT_MAX_PARAMS];
                memcpy(t, best_t, sizeof t);
                t[i] = (k + 0.5) / MS_FIT_GRID;
                evaluate(&f, t);
            }
    }
    /* 4. leave one out (fit.h) */
    if (!f.rc && o->holdout_loo && isfinite(f.best))
        leave_one_out(&f, best_t);
    r->wall_s = ms_now_s() - f.t0_wall;
    r->cpu_s = cpu_now_s() - f.t0_cpu;
    r->stopped = f.rc == MS_ERR_STOPPED;
    free(f.use);
    free(f.case_ss);
    if (r->nevals == 0 || !isfinite(r->rmse_wt_percent)) {
        int rc = f.rc ? f.rc : ms_error(MS_ERR_RUN, "%s: no quarter was compared (did the melt "
                                        "reach none?)", s->name);
        result_free(r);
        return rc;
    }
    *out = r;
    return f.rc;
}
