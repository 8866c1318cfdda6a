/* moldseg — field cache (see include/moldseg/fields.h). */
#include "moldseg/fields.h"
#include "io/export_data.h"

#include "moldseg/error.h"

#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static pthread_mutex_t lazy_lock = PTHREAD_MUTEX_INITIALIZER;

/* O(1) bracket look-up on a fixed grid: a table over uniform bins gives a
 * starting index, a short forward scan finishes. */
struct locator {
    double lo, inv_width;
    size_t nbins;
    uint32_t *start;              /* owned */
    double *inv_dx;               /* [n - 1]: 1 / (g[i + 1] - g[i]), owned */
};

struct ms_fields {
    struct ms_export data;        /* owned */
    struct locator loc_vx, loc_fx, loc_fill, loc_zeta;
    double thickness_m;
    enum ms_interp interp;
    double max_speed_m_s;
    int derive_w;                 /* w not exported: derived from continuity */
    int frozen_linear_in_t;       /* frozen fraction linear in t, not sqrt(t - t_fill) */
    double *w_derived;            /* in-memory exports: w of every frame; owned */
};

/* Cached time brackets of the last sample (space uses the cache's own
 * look-up tables). */
/* Frames of a lazy export live here, per thread: a small LRU. A sample
 * needs at most four frames (two times of the velocity and of the frozen
 * fraction), so six slots never evict one in use. */
#define LRU_SLOTS 6
struct lru_slot {
    unsigned q;                   /* MS_Q_VELOCITY or MS_Q_FROZEN, 0: empty */
    size_t k;
    double *a, *b;                /* owned */
    unsigned long used;
};

struct ms_fields_accel {
    size_t tv, tf, tx[3];             /* time-bracket hints: velocity, frozen, extras */
    double front_t, front_x;      /* last front position and its time */
    struct lru_slot lru[LRU_SLOTS];
    size_t slot_size;             /* doubles per slot array */
    unsigned long tick;
    size_t loads;                 /* frames read from the source */
    const ms_fields *owner;
};

static int frame_data(const ms_fields *f, ms_fields_accel *acc, unsigned q, size_t k,
                      const double **a, const double **b);
static void derive_w(const struct ms_frames *fr, size_t k, const double *a, double *w, double H);

/* Index i with grid[i] <= v <= grid[i+1] (n >= 2), starting from *hint. */
static size_t bracket(const double *grid, size_t n, double v, size_t *hint)
{
    size_t i = *hint;
    if (i + 1 < n && grid[i] <= v && v <= grid[i + 1])
        return i;
    if (i + 2 < n && grid[i + 1] <= v && v <= grid[i + 2])
        return *hint = i + 1;
    size_t lo = 0, hi = n - 1; /* grid[lo] <= v <= grid[hi] */
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (grid[mid] <= v)
            lo = mid;
        else
            hi = mid;
    }
    return *hint = lo;
}

static int locator_init(struct locator *L, const double *g, size_t n)
{
    L->nbins = n < 16384 ? 4 * n : 65536;
    L->lo = g[0];
    L->inv_width = (double)L->nbins / (g[n - 1] - g[0]);
    L->start = malloc(L->nbins * sizeof *L->start);
    L->inv_dx = malloc((n - 1) * sizeof *L->inv_dx);
    if (!L->start || !L->inv_dx)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    for (size_t k = 0; k + 1 < n; k++)
        L->inv_dx[k] = 1.0 / (g[k + 1] - g[k]);
    size_t i = 0;
    for (size_t b = 0; b < L->nbins; b++) {
        double v = g[0] + (double)b / L->inv_width;
        while (i + 2 < n && g[i + 1] <= v)
            i++;
        L->start[b] = (uint32_t)i;
    }
    return MS_OK;
}

/* Index i with g[i] <= v <= g[i+1], for v within the grid. */
static size_t locate(const struct locator *L, const double *g, size_t n, double v)
{
    double b = (v - L->lo) * L->inv_width;
    size_t i = L->start[b >= (double)L->nbins ? L->nbins - 1 : (size_t)b];
    while (i + 2 < n && g[i + 1] <= v)
        i++;
    return i;
}

static int strictly_increasing(const double *v, size_t n)
{
    for (size_t i = 1; i < n; i++)
        if (!(v[i] > v[i - 1]))
            return 0;
    return 1;
}

static const char *source_of(const struct ms_export *e)
{
    return e->source[0] ? e->source : "export";
}

static int all_finite(const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* The grids of one quantity: counts, finite and strictly increasing. */
static int check_frames(const struct ms_export *e, const struct ms_frames *fr, const char *what,
                        int layered)
{
    const char *src = source_of(e);
    if (fr->n_frames < 1 || fr->n_stations < 2)
        return ms_error(MS_ERR_INPUT, "%s: %s: needs at least two stations along x (has %zu)", src,
                        what, fr->n_stations);
    if (layered && fr->n_layers < 2)
        return ms_error(MS_ERR_INPUT,
                        "%s: %s: needs at least two layers through the thickness (has %zu)", src,
                        what, fr->n_layers);
    if (!layered && fr->n_layers != 1)
        return ms_error(MS_ERR_INPUT, "%s: %s: has %zu layers, expected one value per station",
                        src, what, fr->n_layers);
    if (!all_finite(fr->t_s, fr->n_frames) || !strictly_increasing(fr->t_s, fr->n_frames))
        return ms_error(MS_ERR_INPUT, "%s: %s: frame times are not finite and strictly increasing",
                        src, what);
    if (!all_finite(fr->x_m, fr->n_stations) || !strictly_increasing(fr->x_m, fr->n_stations))
        return ms_error(MS_ERR_INPUT,
                        "%s: %s: station positions are not finite and strictly increasing", src,
                        what);
    if (layered && (!strictly_increasing(fr->zeta, fr->n_layers) || !(fr->zeta[0] >= -1.0) ||
                    !(fr->zeta[fr->n_layers - 1] <= 1.0)))
        return ms_error(MS_ERR_INPUT,
                        "%s: %s: layers are not strictly increasing within -1..1 (normalized "
                        "thickness)",
                        src, what);
    return MS_OK;
}

/* The values of frame k of quantity q (a, and b when given): finite where
 * the station has a value; frozen fractions in [0, 1]. Every frame passes
 * here once, in memory at creation, from a lazy source when read. */
static int check_values(const struct ms_export *e, unsigned q, size_t k, const double *a,
                        const double *b)
{
    const struct ms_frames *fr = ms_export_frames(e, q);
    size_t ns = fr->n_stations, nl = fr->n_layers;
    for (size_t i = 0; i < ns; i++) {
        if (!fr->valid[k * ns + i])
            continue;
        for (size_t l = 0; l < nl; l++) {
            double v = a[i * nl + l], w = b ? b[i * nl + l] : 0.0;
            if ((q & MS_Q_EXTRAS) && !ms_extra_value_ok(q, v))
                return ms_error(MS_ERR_INPUT,
                                "%s: %s at t = %.6g s, x = %.6g mm, zeta = %g: %g (SI) is not "
                                "possible",
                                source_of(e), ms_quantity_label(q), fr->t_s[k], fr->x_m[i] * 1e3,
                                fr->zeta[l], v);
            if (q == MS_Q_FROZEN && !(v >= 0.0 && v <= 1.0))
                return ms_error(MS_ERR_INPUT,
                                "%s: frozen fraction at t = %.6g s, x = %.6g mm: %g is not a "
                                "fraction in [0, 1]",
                                source_of(e), fr->t_s[k], fr->x_m[i] * 1e3, v);
            if (!isfinite(v) || !isfinite(w))
                return ms_error(MS_ERR_INPUT,
                                "%s: velocity at t = %.6g s, x = %.6g mm, zeta = %g: %g m/s is not "
                                "a finite speed",
                                source_of(e), fr->t_s[k], fr->x_m[i] * 1e3, fr->zeta[l],
                                isfinite(v) ? w : v);
        }
    }
    return MS_OK;
}

/* An optional layered quantity: the velocity's stations and layers (it is
 * sampled through the velocity's look-up tables), its own frame times, and
 * its values (always in memory). */
static int check_extra(const struct ms_export *d, unsigned q)
{
    const struct ms_frames *x = ms_export_frames(d, q), *v = &d->velocity;
    const char *what = ms_quantity_label(q);
    int rc = check_frames(d, x, what, 1);
    if (rc)
        return rc;
    int same = x->n_stations == v->n_stations && x->n_layers == v->n_layers;
    for (size_t i = 0; same && i < v->n_stations; i++)
        same = fabs(x->x_m[i] - v->x_m[i]) <= 1e-9 * (1.0 + fabs(v->x_m[i]));
    for (size_t l = 0; same && l < v->n_layers; l++)
        same = fabs(x->zeta[l] - v->zeta[l]) <= 1e-9;
    if (!same)
        return ms_error(MS_ERR_INPUT,
                        "%s: %s: %zu stations x %zu layers that are not the velocity's (%zu x %zu); "
                        "export it on the same nodes and layers",
                        source_of(d), what, x->n_stations, x->n_layers, v->n_stations, v->n_layers);
    for (size_t k = 0; k < x->n_frames && !rc; k++)
        rc = check_values(d, q, k, x->a + k * x->n_stations * x->n_layers, NULL);
    return rc;
}

/* Everything the cache is given, whatever the importer. */
static int check_export(const struct ms_export *d, const struct ms_fields_options *opt)
{
    const char *src = source_of(d);
    if (!(opt->thickness_m > 0))
        return ms_error(MS_ERR_INPUT, "field cache: thickness %g m must be positive",
                        opt->thickness_m);
    if (!(d->have & MS_Q_VELOCITY) || !(d->have & MS_Q_FILL_TIME))
        return ms_error(MS_ERR_INPUT, "%s: the export needs a velocity and a fill time", src);
    int rc = check_frames(d, &d->velocity, "velocity", 1);
    if (!rc && (d->have & MS_Q_FROZEN))
        rc = check_frames(d, &d->frozen, "frozen fraction", 0);
    if (rc)
        return rc;
    if (d->fill.n < 2)
        return ms_error(MS_ERR_INPUT, "%s: fill time: needs at least two stations along x (has %zu)",
                        src, d->fill.n);
    for (size_t i = 0; i < d->fill.n; i++) {
        double x = d->fill.x_m[i], t = d->fill.value[i];
        if (!isfinite(x) || (i > 0 && !(x > d->fill.x_m[i - 1])))
            return ms_error(MS_ERR_INPUT,
                            "%s: fill time: stations are not finite and strictly increasing in x "
                            "(station %zu at %g mm)",
                            src, i + 1, x * 1e3);
        if (!isfinite(t) || !(t >= 0.0))
            return ms_error(MS_ERR_INPUT,
                            "%s: fill time at x = %.6g mm: %g s is not a time >= 0", src, x * 1e3,
                            t);
        if (i > 0 && t < d->fill.value[i - 1])
            return ms_error(MS_ERR_INPUT,
                            "%s: fill time: decreases along the flow path (%.6g s at x = %.6g mm, "
                            "then %.6g s at x = %.6g mm); moldseg needs a front that moves forward",
                            src, d->fill.value[i - 1], d->fill.x_m[i - 1] * 1e3, t, x * 1e3);
    }
    const struct ms_frames *fz = &d->frozen;
    for (size_t k = 0; !d->lazy.read && k < d->velocity.n_frames && !rc; k++) {
        size_t n = d->velocity.n_stations * d->velocity.n_layers;
        rc = check_values(d, MS_Q_VELOCITY, k, d->velocity.a + k * n,
                          d->velocity.b ? d->velocity.b + k * n : NULL);
    }
    for (size_t k = 0; !d->lazy.read && (d->have & MS_Q_FROZEN) && k < fz->n_frames && !rc; k++)
        rc = check_values(d, MS_Q_FROZEN, k, fz->a + k * fz->n_stations, NULL);
    for (unsigned q = MS_Q_SHEAR_RATE; q <= MS_Q_TEMPERATURE && !rc; q <<= 1)
        if (d->have & q)
            rc = check_extra(d, q);
    return rc;
}

int ms_fields_create(struct ms_export *data, const struct ms_fields_options *opt, ms_fields **out)
{
    *out = NULL;
    int rc = check_export(data, opt);
    ms_fields *f = rc ? NULL : calloc(1, sizeof *f);
    if (!rc && !f)
        rc = ms_error(MS_ERR_NOMEM, "out of memory");
    if (rc) {
        ms_export_clear(data);
        return rc;
    }
    f->data = *data;
    memset(data, 0, sizeof *data);
    f->thickness_m = opt->thickness_m;
    f->interp = opt->interp;
    const struct ms_export *d = &f->data;
    if (locator_init(&f->loc_vx, d->velocity.x_m, d->velocity.n_stations) ||
        locator_init(&f->loc_zeta, d->velocity.zeta, d->velocity.n_layers) ||
        locator_init(&f->loc_fill, d->fill.x_m, d->fill.n) ||
        ((d->have & MS_Q_FROZEN) &&
         locator_init(&f->loc_fx, d->frozen.x_m, d->frozen.n_stations))) {
        ms_fields_free(f);
        return MS_ERR_NOMEM;
    }
    const struct ms_frames *v = &f->data.velocity;
    size_t nl = v->n_layers;
    f->derive_w = !v->has_b && !opt->exported_w_only;
    f->frozen_linear_in_t = opt->frozen_linear_in_t;
    if (f->derive_w && v->a) {
        size_t n = v->n_stations * nl;
        f->w_derived = malloc(v->n_frames * n * sizeof *f->w_derived);
        if (!f->w_derived) {
            ms_fields_free(f);
            return ms_error(MS_ERR_NOMEM, "field cache: out of memory for w");
        }
        for (size_t k = 0; k < v->n_frames; k++)
            derive_w(v, k, v->a + k * n, f->w_derived + k * n, f->thickness_m);
    }
    if (d->max_speed_m_s > 0) {
        f->max_speed_m_s = d->max_speed_m_s;
    } else {
        ms_fields_accel *acc = ms_fields_accel_create();
        for (size_t k = 0; acc && k < v->n_frames; k++) {
            const double *a, *b;
            if (frame_data(f, acc, MS_Q_VELOCITY, k, &a, &b)) {
                ms_fields_accel_free(acc);
                ms_fields_free(f);
                return MS_ERR_INPUT;
            }
            for (size_t i = 0; i < v->n_stations; i++) {
                if (!v->valid[k * v->n_stations + i])
                    continue;
                for (size_t l = 0; l < nl; l++) {
                    /* the exported speeds (a derived w is not part of v_c) */
                    double u = a[i * nl + l], w = v->has_b ? b[i * nl + l] : 0.0;
                    double sp = sqrt(u * u + w * w);
                    if (sp > f->max_speed_m_s)
                        f->max_speed_m_s = sp;
                }
            }
        }
        if (!acc) {
            ms_fields_free(f);
            return ms_error(MS_ERR_NOMEM, "out of memory");
        }
        ms_fields_accel_free(acc);
    }
    *out = f;
    return MS_OK;
}

void ms_fields_free(ms_fields *f)
{
    if (!f)
        return;
    ms_export_clear(&f->data);
    free(f->w_derived);
    struct locator *L[] = {&f->loc_vx, &f->loc_fx, &f->loc_fill, &f->loc_zeta};
    for (size_t i = 0; i < sizeof L / sizeof L[0]; i++) {
        free(L[i]->start);
        free(L[i]->inv_dx);
    }
    free(f);
}

ms_fields_accel *ms_fields_accel_create(void)
{
    ms_fields_accel *a = calloc(1, sizeof *a);
    if (a)
        a->front_t = NAN;
    return a;
}

void ms_fields_accel_free(ms_fields_accel *a)
{
    if (!a)
        return;
    for (int i = 0; i < LRU_SLOTS; i++) {
        free(a->lru[i].a);
        free(a->lru[i].b);
    }
    free(a);
}

size_t ms_fields_accel_loads(const ms_fields_accel *a) { return a->loads; }

/* Thickness-direction velocity from continuity, for exports of u alone
 * (docs/method.md, conserved transport): du/dx + dw/dz = 0 with
 * w = 0 on the mid-plane, w(z) = -integral_0^z du/dx dz'. du/dx by
 * differences between stations that have a value (central inside, one-
 * sided next to an unfilled station or the ends), the integral by the
 * trapezoid rule over the layers (exact for the linear-in-zeta profile the
 * sampler uses), from the mid-plane out to both walls. Where the flow rate
 * q = integral u dz does not change along x, w vanishes at both walls. */
static void derive_w(const struct ms_frames *fr, size_t k, const double *a, double *w, double H)
{
    size_t ns = fr->n_stations, nl = fr->n_layers;
    const unsigned char *valid = fr->valid + k * ns;
    const double *zeta = fr->zeta;
    double half = 0.5 * H; /* dz = (H/2) dzeta */
    for (size_t i = 0; i < ns; i++) {
        double *wi = w + i * nl;
        if (!valid[i]) {
            memset(wi, 0, nl * sizeof *wi);
            continue;
        }
        size_t lo = (i > 0 && valid[i - 1]) ? i - 1 : i;
        size_t hi = (i + 1 < ns && valid[i + 1]) ? i + 1 : i;
        if (lo == hi) {
            memset(wi, 0, nl * sizeof *wi);
            continue;
        }
        double inv_dx = 1.0 / (fr->x_m[hi] - fr->x_m[lo]);
        const double *ua = a + lo * nl, *ub = a + hi * nl;
        /* g = du/dx per layer; F = integral of g from the first layer */
        double F = 0.0, g_prev = (ub[0] - ua[0]) * inv_dx, F0 = 0.0;
        wi[0] = 0.0;
        for (size_t l = 1; l < nl; l++) {
            double g = (ub[l] - ua[l]) * inv_dx, dz = (zeta[l] - zeta[l - 1]) * half;
            if (zeta[l - 1] <= 0.0 && zeta[l] > 0.0) {
                /* F at the mid-plane, on the linear g between the layers */
                double t = (0.0 - zeta[l - 1]) / (zeta[l] - zeta[l - 1]);
                double g0 = g_prev + t * (g - g_prev);
                F0 = F + 0.5 * (g_prev + g0) * t * dz;
            }
            F += 0.5 * (g_prev + g) * dz;
            wi[l] = F;
            g_prev = g;
        }
        /* the mid-plane outside the layers: g held constant beyond them */
        if (zeta[0] > 0.0)
            F0 = -((ub[0] - ua[0]) * inv_dx) * zeta[0] * half;
        else if (zeta[nl - 1] <= 0.0)
            F0 = F - g_prev * zeta[nl - 1] * half;
        for (size_t l = 0; l < nl; l++)
            wi[l] = -(wi[l] - F0);
        /* The export's flow rate is not exactly constant along x (the
         * differences of a discrete profile), which leaves w(wall) =
         * -dq/dx / 2 instead of 0; take that share out linearly in zeta so
         * that no melt crosses a wall. */
        double wlo = wi[0], whi = wi[nl - 1], z0 = zeta[0], z1 = zeta[nl - 1];
        for (size_t l = 0; l < nl; l++) {
            double a = (zeta[l] - z0) / (z1 - z0);
            wi[l] -= (1.0 - a) * wlo + a * whi;
        }
    }
}

/* Values of frame k of quantity q ([station][layer]); b: w or NULL. */
static int frame_data(const ms_fields *f, ms_fields_accel *acc, unsigned q, size_t k,
                      const double **a, const double **b)
{
    const struct ms_frames *fr = ms_export_frames(&f->data, q);
    size_t n = fr->n_stations * fr->n_layers;
    if (fr->a) {
        *a = fr->a + k * n;
        *b = fr->b ? fr->b + k * n : NULL;
        if (q == MS_Q_VELOCITY && f->derive_w)
            *b = f->w_derived + k * n;
        return MS_OK;
    }
    if (acc->owner != f) {
        for (int i = 0; i < LRU_SLOTS; i++)
            acc->lru[i].q = 0;
        acc->owner = f;
    }
    int victim = 0;
    for (int i = 0; i < LRU_SLOTS; i++) {
        struct lru_slot *sl = &acc->lru[i];
        if (sl->q == q && sl->k == k) {
            sl->used = ++acc->tick;
            *a = sl->a;
            *b = (fr->has_b || (q == MS_Q_VELOCITY && f->derive_w)) ? sl->b : NULL;
            return MS_OK;
        }
        if (sl->used < acc->lru[victim].used)
            victim = i;
    }
    size_t need = f->data.velocity.n_stations * f->data.velocity.n_layers;
    if (f->data.frozen.n_stations > need)
        need = f->data.frozen.n_stations;
    if (acc->slot_size < need) {
        for (int i = 0; i < LRU_SLOTS; i++) {
            double *na = realloc(acc->lru[i].a, need * sizeof *na);
            if (na)
                acc->lru[i].a = na;
            double *nb = realloc(acc->lru[i].b, need * sizeof *nb);
            if (nb)
                acc->lru[i].b = nb;
            if (!na || !nb)
                return ms_error(MS_ERR_NOMEM, "field cache: out of memory for frames");
            acc->lru[i].q = 0;
        }
        acc->slot_size = need;
    }
    struct lru_slot *sl = &acc->lru[victim];
    sl->q = 0;
    /* The lazy source (HDF5, a serial build) is not thread-safe: one read
     * at a time, whichever thread's accelerator asks. */
    pthread_mutex_lock(&lazy_lock);
    int rc = ms_export_frame(&f->data, q, k, sl->a, fr->has_b ? sl->b : NULL);
    pthread_mutex_unlock(&lazy_lock);
    if (!rc)
        rc = check_values(&f->data, q, k, sl->a, fr->has_b ? sl->b : NULL);
    if (rc)
        return rc;
    int with_w = fr->has_b || (q == MS_Q_VELOCITY && f->derive_w);
    if (q == MS_Q_VELOCITY && f->derive_w)
        derive_w(fr, k, sl->a, sl->b, f->thickness_m);
    acc->loads++;
    sl->q = q;
    sl->k = k;
    sl->used = ++acc->tick;
    *a = sl->a;
    *b = with_w ? sl->b : NULL;
    return MS_OK;
}

/* Frames used at time t and their weights: one frame (hold, or the last
 * frame exactly) or two. Returns the count, 0 outside the data. */
static int time_weights(const struct ms_frames *fr, enum ms_interp mode, double t, size_t *hint,
                        size_t k[2], double wt[2])
{
    size_t n = fr->n_frames;
    if (!(t >= fr->t_s[0] && t <= fr->t_s[n - 1]))
        return 0;
    if (n == 1) {
        k[0] = 0;
        wt[0] = 1.0;
        return 1;
    }
    size_t i = bracket(fr->t_s, n, t, hint);
    if (mode == MS_INTERP_HOLD) {
        k[0] = (t >= fr->t_s[i + 1]) ? i + 1 : i;
        wt[0] = 1.0;
        return 1;
    }
    double a = (t - fr->t_s[i]) / (fr->t_s[i + 1] - fr->t_s[i]);
    k[0] = i;
    k[1] = i + 1;
    wt[0] = 1.0 - a;
    wt[1] = a;
    return 2;
}

/* Masked (t, x[, layer]) interpolation over the frames' values fa[q]
 * ([station][layer]); the corners without a value are left out. Returns the
 * total weight of the corners used (0: no value here). */
static double interp_tx(const struct ms_frames *fr, const double *const fa[2], int nk,
                        const size_t k[2], const double wt[2], size_t i, double ax, size_t l,
                        double az, double *out)
{
    size_t ns = fr->n_stations, nl = fr->n_layers;
    double sum = 0.0, wsum = 0.0;
    for (int q = 0; q < nk; q++) {
        for (int dx = 0; dx < 2; dx++) {
            size_t s = i + (size_t)dx;
            double w = wt[q] * (dx ? ax : 1.0 - ax);
            if (w == 0.0 || !fr->valid[k[q] * ns + s])
                continue;
            const double *p = fa[q] + s * nl + l;
            double v = (az == 0.0) ? p[0] : (1.0 - az) * p[0] + az * p[1];
            sum += w * v;
            wsum += w;
        }
    }
    for (int q = 0; q < nk && wsum == 0.0; q++) {
        /* No corner has a value: the point lies past the last filled
         * station of the frame(s) in use (the front has moved on since, in
         * hold mode or between sparse frames). The last valid profile
         * reaches the front (docs/method.md), so that the fountain
         * still has a profile to map. */
        size_t s = i + 1;
        while (s > 0 && !fr->valid[k[q] * ns + s])
            s--;
        if (wt[q] > 0.0 && fr->valid[k[q] * ns + s]) {
            const double *p = fa[q] + s * nl + l;
            sum = (az == 0.0) ? p[0] : (1.0 - az) * p[0] + az * p[1];
            wsum = 1.0;
        }
    }
    *out = wsum > 0.0 ? sum / wsum : 0.0;
    return wsum;
}

/* Frozen fraction of frame k at x (station i, weight ax): a station
 * without a value is not filled yet, so it has no frozen layer (0) -- not
 * the neighbour's or the next frame's value. */
static double frozen_value(const struct ms_frames *fr, const double *a, size_t k, size_t i,
                           double ax)
{
    size_t ns = fr->n_stations;
    double v0 = fr->valid[k * ns + i] ? a[i] : 0.0;
    double v1 = fr->valid[k * ns + i + 1] ? a[i + 1] : 0.0;
    return (1.0 - ax) * v0 + ax * v1;
}

/* The values of the (one or two) frames in use. */
static int frames_in_use(const ms_fields *f, ms_fields_accel *acc, unsigned q, int nk,
                         const size_t k[2], const double *fa[2], const double *fb[2])
{
    for (int j = 0; j < nk; j++) {
        int rc = frame_data(f, acc, q, k[j], &fa[j], &fb[j]);
        if (rc)
            return rc;
    }
    return MS_OK;
}

static int domain_error(const char *what, double t, double x, double z)
{
    return ms_error(MS_ERR_RUN,
                    "field cache: %s outside the export at t = %.9g s, x = %.9g mm, z = %.9g mm",
                    what, t, x * 1e3, z * 1e3);
}

/* The velocity frames' checks of a point: x within the stations, z within
 * the layers (zeta = 2 z / H into *zeta). */
static int check_x(const ms_fields *f, double t, double x, double z)
{
    const struct ms_frames *v = &f->data.velocity;
    if (!(x >= v->x_m[0] && x <= v->x_m[v->n_stations - 1]))
        return domain_error("position x", t, x, z);
    return MS_OK;
}

static int check_zeta(const ms_fields *f, double t, double x, double z, double *zeta)
{
    const struct ms_frames *v = &f->data.velocity;
    *zeta = 2.0 * z / f->thickness_m;
    if (!(*zeta >= v->zeta[0] && *zeta <= v->zeta[v->n_layers - 1]))
        return domain_error("position z", t, x, z);
    return MS_OK;
}

int ms_fields_fill_time(const ms_fields *f, double x, double *t)
{
    const struct ms_station_series *s = &f->data.fill;
    if (!(x >= s->x_m[0] && x <= s->x_m[s->n - 1]))
        return domain_error("fill time", NAN, x, NAN);
    size_t i = locate(&f->loc_fill, s->x_m, s->n, x);
    double a = (x - s->x_m[i]) * f->loc_fill.inv_dx[i];
    *t = (1.0 - a) * s->value[i] + a * s->value[i + 1];
    return MS_OK;
}

double ms_fields_front_x(const ms_fields *f, double t)
{
    const struct ms_station_series *s = &f->data.fill;
    if (t >= s->value[s->n - 1])
        return s->x_m[s->n - 1];
    if (t <= s->value[0])
        return s->x_m[0];
    /* Last station with fill time <= t (fill time is non-decreasing). */
    size_t lo = 0, hi = s->n - 1;
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (s->value[mid] <= t)
            lo = mid;
        else
            hi = mid;
    }
    double dt = s->value[lo + 1] - s->value[lo];
    double a = dt > 0 ? (t - s->value[lo]) / dt : 1.0;
    return s->x_m[lo] + a * (s->x_m[lo + 1] - s->x_m[lo]);
}

/* Frozen fraction at (t, x). hold: the frame's value until the next frame
 * (the method's reading). linear: between frames k and k+1 the fraction is
 * linear in tau = sqrt(t - t_fill(x)), the conduction law of a layer that
 * starts growing when the front passes (s ~ sqrt(t - t_fill)): a point the
 * front has just reached has s = 0, and s follows the physics between
 * frames rather than the frame spacing. */
/* The frozen fraction at (t, x) from the frames in use (nk, k, wt, their
 * values fa), x between stations i and i + 1 at weight ax. */
static double frozen_blend(const ms_fields *f, int nk, const size_t k[2], const double wt[2],
                           const double *const fa[2], size_t i, double ax, double t, double x)
{
    const struct ms_frames *fr = &f->data.frozen;
    double v0 = frozen_value(fr, fa[0], k[0], i, ax);
    if (nk == 1)
        return v0;
    double v1 = frozen_value(fr, fa[1], k[1], i, ax), t_fill;
    if (ms_fields_fill_time(f, x, &t_fill))
        return wt[0] * v0 + wt[1] * v1; /* outside the fill-time stations */
    if (f->frozen_linear_in_t)
        return wt[0] * v0 + wt[1] * v1;
    /* (plain comparisons, not fmax: this is on every bead's path) */
    double d = t - t_fill, d0 = fr->t_s[k[0]] - t_fill, d1 = fr->t_s[k[1]] - t_fill;
    double tau = d > 0.0 ? sqrt(d) : 0.0, tau0 = d0 > 0.0 ? sqrt(d0) : 0.0;
    double tau1 = d1 > 0.0 ? sqrt(d1) : 0.0;
    if (!(tau1 > tau0))
        return wt[0] * v0 + wt[1] * v1; /* not filled at either frame */
    if (tau0 == 0.0)
        v0 = 0.0; /* the frame precedes the front at x: no layer there yet */
    double a = (tau - tau0) / (tau1 - tau0);
    a = a < 0.0 ? 0.0 : (a > 1.0 ? 1.0 : a);
    return v0 + a * (v1 - v0);
}

int ms_fields_frozen(const ms_fields *f, ms_fields_accel *acc, double t, double x, double *fraction)
{
    *fraction = 0.0;
    if (!(f->data.have & MS_Q_FROZEN))
        return MS_OK;
    const struct ms_frames *fr = &f->data.frozen;
    size_t k[2];
    double wt[2];
    int nk = time_weights(fr, f->interp, t, &acc->tf, k, wt);
    if (nk == 0)
        return domain_error("time of the frozen fraction", t, x, NAN);
    if (!(x >= fr->x_m[0] && x <= fr->x_m[fr->n_stations - 1]))
        return domain_error("frozen fraction", t, x, NAN);
    size_t i = locate(&f->loc_fx, fr->x_m, fr->n_stations, x);
    double ax = (x - fr->x_m[i]) * f->loc_fx.inv_dx[i];
    const double *fa[2], *fb[2];
    int rc = frames_in_use(f, acc, MS_Q_FROZEN, nk, k, fa, fb);
    if (rc)
        return rc;
    *fraction = frozen_blend(f, nk, k, wt, fa, i, ax, t, x);
    return MS_OK;
}

/* Where a velocity sample at (t, x) lies: the frames in use with their
 * weights and the station bracket. z only goes into the message. */
struct tx_point {
    int nk;
    size_t k[2];
    double wt[2];
    size_t i;                     /* x between stations i and i + 1 */
    double ax;
};

static int velocity_point(const ms_fields *f, ms_fields_accel *acc, double t, double x, double z,
                          struct tx_point *p)
{
    const struct ms_frames *v = &f->data.velocity;
    p->nk = time_weights(v, f->interp, t, &acc->tv, p->k, p->wt);
    if (p->nk == 0)
        return domain_error("time", t, x, z);
    int rc = check_x(f, t, x, z);
    if (rc)
        return rc;
    p->i = locate(&f->loc_vx, v->x_m, v->n_stations, x);
    p->ax = (x - v->x_m[p->i]) / (v->x_m[p->i + 1] - v->x_m[p->i]);
    return MS_OK;
}

/* Where (x, z) lies on the velocity's grid (the extras share it): station
 * bracket i with weight ax, layer bracket l with weight az. */
static int grid_point(const ms_fields *f, double t, double x, double z, size_t *i, double *ax,
                      size_t *l, double *az)
{
    const struct ms_frames *v = &f->data.velocity;
    double zeta;
    int rc = check_x(f, t, x, z);
    if (rc || (rc = check_zeta(f, t, x, z, &zeta)))
        return rc;
    *i = locate(&f->loc_vx, v->x_m, v->n_stations, x);
    *l = locate(&f->loc_zeta, v->zeta, v->n_layers, zeta);
    *ax = (x - v->x_m[*i]) * f->loc_vx.inv_dx[*i];
    *az = (zeta - v->zeta[*l]) * f->loc_zeta.inv_dx[*l];
    return MS_OK;
}

/* An extra quantity q at (t, x, z), masked (t, x) and linear in zeta
 * over its own frames. */
static int extra_sample(const ms_fields *f, ms_fields_accel *acc, unsigned q, double t, double x,
                        double z, double *value)
{
    const struct ms_frames *fr = ms_export_frames(&f->data, q);
    *value = NAN;
    if (!(f->data.have & q))
        return ms_error(MS_ERR_RUN, "field cache: the export has no %s", ms_quantity_label(q));
    size_t k[2], i, l;
    double wt[2], ax, az;
    int nk = time_weights(fr, f->interp, t, &acc->tx[ms_extra_index(q)], k, wt);
    if (nk == 0)
        return domain_error(ms_quantity_label(q), t, x, z);
    int rc = grid_point(f, t, x, z, &i, &ax, &l, &az);
    if (rc)
        return rc;
    size_t n = fr->n_stations * fr->n_layers;
    const double *fa[2] = {fr->a + k[0] * n, fr->a + k[nk - 1] * n};
    interp_tx(fr, fa, nk, k, wt, i, ax, l, az, value);
    return MS_OK;
}

int ms_fields_quantity(const ms_fields *f, ms_fields_accel *acc, unsigned q, double t, double x,
                       double z, double *value)
{
    if (!(q & MS_Q_EXTRAS))
        return ms_error(MS_ERR_RUN, "field cache: ms_fields_quantity reads the shear rate, "
                                    "viscosity or temperature");
    return extra_sample(f, acc, q, t, x, z, value);
}

int ms_fields_has(const ms_fields *f, unsigned q) { return q && (f->data.have & q) == q; }

int ms_fields_shear_rate(const ms_fields *f, ms_fields_accel *acc, double t, double x, double z,
                         double *rate)
{
    const struct ms_frames *v = &f->data.velocity;
    *rate = 0.0;
    if (f->data.have & MS_Q_SHEAR_RATE)
        return extra_sample(f, acc, MS_Q_SHEAR_RATE, t, x, z, rate);
    struct tx_point p;
    int rc = velocity_point(f, acc, t, x, z, &p);
    if (rc)
        return rc;
    double zeta;
    if ((rc = check_zeta(f, t, x, z, &zeta)))
        return rc;
    size_t l = locate(&f->loc_zeta, v->zeta, v->n_layers, zeta);
    const double *fa[2], *fb[2];
    if ((rc = frames_in_use(f, acc, MS_Q_VELOCITY, p.nk, p.k, fa, fb)))
        return rc;
    double u0, u1;
    interp_tx(v, fa, p.nk, p.k, p.wt, p.i, p.ax, l, 0.0, &u0);
    interp_tx(v, fa, p.nk, p.k, p.wt, p.i, p.ax, l + 1, 0.0, &u1);
    *rate = fabs(u1 - u0) / ((v->zeta[l + 1] - v->zeta[l]) * 0.5 * f->thickness_m);
    return MS_OK;
}

int ms_fields_sample(const ms_fields *f, ms_fields_accel *acc, double t, double x, double z,
                     struct ms_field_sample *out)
{
    const struct ms_frames *v = &f->data.velocity;
    memset(out, 0, sizeof *out);
    struct tx_point p;
    int rc = velocity_point(f, acc, t, x, z, &p);
    if (rc)
        return rc;
    double zeta;
    if ((rc = check_zeta(f, t, x, z, &zeta)))
        return rc;
    const struct ms_station_series *fill = &f->data.fill;
    if (!(x >= fill->x_m[0] && x <= fill->x_m[fill->n - 1]))
        return domain_error("fill time", t, x, z);
    if ((rc = ms_fields_frozen(f, acc, t, x, &out->frozen_fraction)))
        return rc;
    /* filled: t >= fill time at x, that is x <= x_f(t) (the fill time is
     * monotone); one front position per time serves every sample */
    if (!(acc->front_t == t)) {
        acc->front_t = t;
        acc->front_x = ms_fields_front_x(f, t);
    }
    out->filled = x <= acc->front_x;
    if (!out->filled)
        return MS_OK;
    size_t l = locate(&f->loc_zeta, v->zeta, v->n_layers, zeta);
    double az = (zeta - v->zeta[l]) / (v->zeta[l + 1] - v->zeta[l]);
    const double *fa[2], *fb[2];
    if ((rc = frames_in_use(f, acc, MS_Q_VELOCITY, p.nk, p.k, fa, fb)))
        return rc;
    interp_tx(v, fa, p.nk, p.k, p.wt, p.i, p.ax, l, az, &out->u_m_s);
    if (v->has_b || f->derive_w)
        interp_tx(v, fb, p.nk, p.k, p.wt, p.i, p.ax, l, az, &out->w_m_s);
    return MS_OK;
}

int ms_fields_profile(const ms_fields *f, ms_fields_accel *acc, double t, double x, double *u)
{
    const struct ms_frames *v = &f->data.velocity;
    struct tx_point p;
    int rc = velocity_point(f, acc, t, x, NAN, &p);
    const double *fa[2], *fb[2];
    if (!rc)
        rc = frames_in_use(f, acc, MS_Q_VELOCITY, p.nk, p.k, fa, fb);
    if (rc)
        return rc;
    for (size_t l = 0; l < v->n_layers; l++)
        interp_tx(v, fa, p.nk, p.k, p.wt, p.i, p.ax, l, 0.0, &u[l]);
    return MS_OK;
}

size_t ms_fields_n_layers(const ms_fields *f) { return f->data.velocity.n_layers; }
const double *ms_fields_layers(const ms_fields *f) { return f->data.velocity.zeta; }
double ms_fields_thickness_m(const ms_fields *f) { return f->thickness_m; }
int ms_fields_has_w(const ms_fields *f) { return f->data.velocity.has_b; }
int ms_fields_has_frozen(const ms_fields *f) { return (f->data.have & MS_Q_FROZEN) != 0; }
enum ms_interp ms_fields_interp(const ms_fields *f) { return f->interp; }
double ms_fields_max_speed(const ms_fields *f) { return f->max_speed_m_s; }
size_t ms_fields_n_frames(const ms_fields *f) { return f->data.velocity.n_frames; }
size_t ms_fields_n_stations(const ms_fields *f) { return f->data.velocity.n_stations; }
double ms_fields_frame_time_s(const ms_fields *f, size_t k) { return f->data.velocity.t_s[k]; }
double ms_fields_station_x_m(const ms_fields *f, size_t i) { return f->data.velocity.x_m[i]; }

double ms_fields_x_min_m(const ms_fields *f)
{
    const struct ms_frames *v = &f->data.velocity;
    return fmax(v->x_m[0], f->data.fill.x_m[0]);
}

double ms_fields_x_max_m(const ms_fields *f)
{
    const struct ms_frames *v = &f->data.velocity;
    return fmin(v->x_m[v->n_stations - 1], f->data.fill.x_m[f->data.fill.n - 1]);
}

double ms_fields_t_min_s(const ms_fields *f) { return f->data.velocity.t_s[0]; }

double ms_fields_t_max_s(const ms_fields *f)
{
    return f->data.velocity.t_s[f->data.velocity.n_frames - 1];
}

double ms_fields_fill_end_s(const ms_fields *f) { return f->data.fill.value[f->data.fill.n - 1]; }

/* q of one station of one frame into *q (-1: no value there). */
static int station_flow(const ms_fields *f, ms_fields_accel *acc, size_t frame, size_t station,
                        double *q)
{
    const struct ms_frames *v = &f->data.velocity;
    *q = -1.0;
    if (!v->valid[frame * v->n_stations + station])
        return MS_OK;
    const double *a, *b;
    int rc = frame_data(f, acc, MS_Q_VELOCITY, frame, &a, &b);
    if (rc)
        return rc;
    const double *u = a + station * v->n_layers;
    double sum = 0.0;
    for (size_t l = 0; l + 1 < v->n_layers; l++)
        sum += 0.5 * (u[l] + u[l + 1]) * (v->zeta[l + 1] - v->zeta[l]);
    *q = sum * 0.5 * f->thickness_m; /* dz = (H/2) dzeta */
    return MS_OK;
}

int ms_fields_station_flow(const ms_fields *f, size_t frame, size_t station, double *q)
{
    *q = -1.0;
    ms_fields_accel *acc = ms_fields_accel_create();
    if (!acc)
        return ms_error(MS_ERR_NOMEM, "field cache: out of memory");
    int rc = station_flow(f, acc, frame, station, q);
    ms_fields_accel_free(acc);
    return rc;
}

int ms_fields_flow_deviation(const ms_fields *f, double q_expected, double *worst, size_t *frame,
                             size_t *station)
{
    const struct ms_frames *v = &f->data.velocity;
    *worst = 0.0;
    ms_fields_accel *acc = ms_fields_accel_create();
    if (!acc)
        return ms_error(MS_ERR_NOMEM, "field cache: out of memory");
    int rc = MS_OK;
    for (size_t k = 0; k < v->n_frames && !rc; k++) {
        for (size_t i = 0; i < v->n_stations && !rc; i++) {
            double q;
            rc = station_flow(f, acc, k, i, &q);
            if (rc || q < 0)
                continue;
            double dev = fabs(q - q_expected) / q_expected;
            if (dev > *worst) {
                *worst = dev;
                if (frame)
                    *frame = k;
                if (station)
                    *station = i;
            }
        }
    }
    ms_fields_accel_free(acc);
    return rc;
}

/* ---- slices: what every sample at one time shares ------------------------ */

/* The frames in use at the slice's time with their weights, and the
 * velocity blended in time per station: nu = sum over the frames in use
 * where the station has a value of wt u (nw likewise for w), den = sum of
 * those wt. A sample divides the x-weighted sums of two stations, which is
 * interp_tx's renormalisation over the (t, x) corners. Frame pointers stay
 * valid while the accelerator reads no other frames (a sample needs at most
 * four of its six slots). */
struct ms_fields_slice {
    const ms_fields *f;
    double t, front_x;
    int has_w;
    int nk, nkf;                  /* velocity and frozen frames in use (nkf 0: no frozen) */
    size_t k[2], kf[2];
    double wt[2], wtf[2];
    const double *fa[2], *fb[2], *fz[2];
    int nkx[3];                   /* frames in use of each extra quantity (0: not exported) */
    size_t kx[3][2];
    double wtx[3][2];
    const double *fx[3][2];
    double *nu, *nw, *den;        /* [ns * nl], [ns * nl], [ns]; owned */
    /* interp_tx's fallback for a bracket (i - 1, i) without any value: the
     * last valid profile at or before station i, of frame in use fq[i]
     * (-1: none) at station fj[i] */
    signed char *fq;
    size_t *fj;
};

void ms_fields_slice_free(ms_fields_slice *s)
{
    if (!s)
        return;
    free(s->nu);
    free(s->nw);
    free(s->den);
    free(s->fq);
    free(s->fj);
    free(s);
}

ms_fields_slice *ms_fields_slice_create(const ms_fields *f)
{
    ms_fields_slice *s = calloc(1, sizeof *s);
    if (!s)
        return NULL;
    const struct ms_frames *v = &f->data.velocity;
    size_t ns = v->n_stations, n = ns * v->n_layers;
    s->f = f;
    s->t = NAN;
    s->has_w = v->has_b || f->derive_w;
    s->nu = malloc(n * sizeof *s->nu);
    s->nw = calloc(n, sizeof *s->nw);
    s->den = malloc(ns * sizeof *s->den);
    s->fq = malloc(ns);
    s->fj = malloc(ns * sizeof *s->fj);
    if (!s->nu || !s->nw || !s->den || !s->fq || !s->fj) {
        ms_fields_slice_free(s);
        return NULL;
    }
    return s;
}

static void slice_blend(ms_fields_slice *s)
{
    const struct ms_frames *v = &s->f->data.velocity;
    size_t ns = v->n_stations, nl = v->n_layers, last[2] = {SIZE_MAX, SIZE_MAX};
    for (size_t i = 0; i < ns; i++) {
        double *nu = s->nu + i * nl, *nw = s->nw + i * nl, d = 0.0;
        int first = 1;
        for (int q = 0; q < s->nk; q++) {
            if (s->wt[q] == 0.0 || !v->valid[s->k[q] * ns + i])
                continue;
            const double *pu = s->fa[q] + i * nl, *pw = s->has_w ? s->fb[q] + i * nl : NULL;
            double w = s->wt[q];
            for (size_t l = 0; l < nl; l++)
                nu[l] = first ? w * pu[l] : nu[l] + w * pu[l];
            for (size_t l = 0; pw && l < nl; l++)
                nw[l] = first ? w * pw[l] : nw[l] + w * pw[l];
            first = 0;
            d += w;
        }
        s->den[i] = d;
        if (first) {
            memset(nu, 0, nl * sizeof *nu);
            if (s->has_w)
                memset(nw, 0, nl * sizeof *nw);
        }
        s->fq[i] = -1;
        for (int q = 0; q < s->nk; q++) {
            if (v->valid[s->k[q] * ns + i])
                last[q] = i;
            if (s->fq[i] < 0 && s->wt[q] > 0.0 && last[q] != SIZE_MAX) {
                s->fq[i] = (signed char)q;
                s->fj[i] = last[q];
            }
        }
    }
}

int ms_fields_slice_set(ms_fields_slice *s, ms_fields_accel *acc, double t)
{
    const ms_fields *f = s->f;
    s->t = NAN;
    s->nk = time_weights(&f->data.velocity, f->interp, t, &acc->tv, s->k, s->wt);
    if (s->nk == 0)
        return domain_error("time", t, NAN, NAN);
    int rc = frames_in_use(f, acc, MS_Q_VELOCITY, s->nk, s->k, s->fa, s->fb);
    if (rc)
        return rc;
    s->nkf = 0;
    if (f->data.have & MS_Q_FROZEN) {
        const double *unused[2];
        s->nkf = time_weights(&f->data.frozen, f->interp, t, &acc->tf, s->kf, s->wtf);
        if (s->nkf == 0)
            return domain_error("time of the frozen fraction", t, NAN, NAN);
        if ((rc = frames_in_use(f, acc, MS_Q_FROZEN, s->nkf, s->kf, s->fz, unused)))
            return rc;
    }
    for (unsigned q = MS_Q_SHEAR_RATE; q <= MS_Q_TEMPERATURE; q <<= 1) {
        int j = ms_extra_index(q);
        s->nkx[j] = 0;
        if (!(f->data.have & q))
            continue;
        const struct ms_frames *fr = ms_export_frames(&f->data, q);
        s->nkx[j] = time_weights(fr, f->interp, t, &acc->tx[j], s->kx[j], s->wtx[j]);
        if (s->nkx[j] == 0)
            return domain_error(ms_quantity_label(q), t, NAN, NAN);
        for (int m = 0; m < s->nkx[j]; m++)
            s->fx[j][m] = fr->a + s->kx[j][m] * fr->n_stations * fr->n_layers;
    }
    slice_blend(s);
    s->t = t;
    s->front_x = ms_fields_front_x(f, t);
    return MS_OK;
}

int ms_fields_slice_quantity(const ms_fields_slice *s, unsigned q, double x, double z,
                             double *value)
{
    const ms_fields *f = s->f;
    int j = ms_extra_index(q);
    *value = NAN;
    if (j < 0 || !(f->data.have & q))
        return ms_error(MS_ERR_RUN, "field cache: the export has no %s",
                        j < 0 ? "such quantity" : ms_quantity_label(q));
    size_t i, l;
    double ax, az;
    int rc = grid_point(f, s->t, x, z, &i, &ax, &l, &az);
    if (rc)
        return rc;
    interp_tx(ms_export_frames(&f->data, q), s->fx[j], s->nkx[j], s->kx[j], s->wtx[j], i, ax, l,
              az, value);
    return MS_OK;
}

double ms_fields_slice_front_x(const ms_fields_slice *s) { return s->front_x; }

/* ms_fields_slice_sample; the frozen fraction only when `frozen`. */
static int slice_sample(const ms_fields_slice *s, double x, double z, int frozen,
                        struct ms_field_sample *out)
{
    const ms_fields *f = s->f;
    const struct ms_frames *v = &f->data.velocity, *fr = &f->data.frozen;
    size_t ns = v->n_stations, nl = v->n_layers;
    double t = s->t, zeta;
    memset(out, 0, sizeof *out);
    int rc = check_x(f, t, x, z);
    if (rc || (rc = check_zeta(f, t, x, z, &zeta)))
        return rc;
    const struct ms_station_series *fill = &f->data.fill;
    if (!(x >= fill->x_m[0] && x <= fill->x_m[fill->n - 1]))
        return domain_error("fill time", t, x, z);
    if (s->nkf && frozen) {
        if (!(x >= fr->x_m[0] && x <= fr->x_m[fr->n_stations - 1]))
            return domain_error("frozen fraction", t, x, NAN);
        size_t j = locate(&f->loc_fx, fr->x_m, fr->n_stations, x);
        double aj = (x - fr->x_m[j]) * f->loc_fx.inv_dx[j];
        out->frozen_fraction = frozen_blend(f, s->nkf, s->kf, s->wtf, s->fz, j, aj, t, x);
    }
    out->filled = x <= s->front_x;
    if (!out->filled)
        return MS_OK;
    size_t i = locate(&f->loc_vx, v->x_m, ns, x), l = locate(&f->loc_zeta, v->zeta, nl, zeta);
    double ax = (x - v->x_m[i]) * f->loc_vx.inv_dx[i];
    double az = (zeta - v->zeta[l]) * f->loc_zeta.inv_dx[l];
    double wsum = (1.0 - ax) * s->den[i] + ax * s->den[i + 1];
    if (wsum > 0.0) {
        const double *u0 = s->nu + i * nl + l, *u1 = u0 + nl;
        double iw = 1.0 / wsum, a0 = (1.0 - ax) * iw, a1 = ax * iw;
        out->u_m_s = a0 * ((1.0 - az) * u0[0] + az * u0[1]) + a1 * ((1.0 - az) * u1[0] + az * u1[1]);
        if (s->has_w) {
            const double *w0 = s->nw + i * nl + l, *w1 = w0 + nl;
            out->w_m_s =
                a0 * ((1.0 - az) * w0[0] + az * w0[1]) + a1 * ((1.0 - az) * w1[0] + az * w1[1]);
        }
    } else if (s->fq[i + 1] >= 0) {
        int q = s->fq[i + 1];
        size_t off = s->fj[i + 1] * nl + l;
        out->u_m_s = (1.0 - az) * s->fa[q][off] + az * s->fa[q][off + 1];
        if (s->has_w)
            out->w_m_s = (1.0 - az) * s->fb[q][off] + az * s->fb[q][off + 1];
    }
    return MS_OK;
}

int ms_fields_slice_sample(const ms_fields_slice *s, double x, double z,
                           struct ms_field_sample *out)
{
    return slice_sample(s, x, z, 1, out);
}

int ms_fields_slice_velocity(const ms_fields_slice *s, double x, double z, double *u, double *w)
{
    struct ms_field_sample fs;
    int rc = slice_sample(s, x, z, 0, &fs);
    *u = fs.u_m_s;
    *w = fs.w_m_s;
    return rc;
}

/* Velocity of layer l at x from the slice's per-station blend (interp_tx
 * at az = 0); 0 where the point has no value. */
static double slice_layer_u(const ms_fields_slice *s, size_t i, double ax, size_t l)
{
    size_t nl = s->f->data.velocity.n_layers;
    double wsum = (1.0 - ax) * s->den[i] + ax * s->den[i + 1];
    if (wsum > 0.0)
        return ((1.0 - ax) * s->nu[i * nl + l] + ax * s->nu[(i + 1) * nl + l]) / wsum;
    if (s->fq[i + 1] >= 0)
        return s->fa[s->fq[i + 1]][s->fj[i + 1] * nl + l];
    return 0.0;
}

int ms_fields_slice_shear_rate(const ms_fields_slice *s, double x, double z, double *rate)
{
    const ms_fields *f = s->f;
    const struct ms_frames *v = &f->data.velocity;
    size_t ns = v->n_stations, nl = v->n_layers;
    double zeta;
    *rate = 0.0;
    if (f->data.have & MS_Q_SHEAR_RATE)
        return ms_fields_slice_quantity(s, MS_Q_SHEAR_RATE, x, z, rate);
    int rc = check_x(f, s->t, x, z);
    if (rc || (rc = check_zeta(f, s->t, x, z, &zeta)))
        return rc;
    size_t i = locate(&f->loc_vx, v->x_m, ns, x), l = locate(&f->loc_zeta, v->zeta, nl, zeta);
    double ax = (x - v->x_m[i]) * f->loc_vx.inv_dx[i];
    double du = slice_layer_u(s, i, ax, l + 1) - slice_layer_u(s, i, ax, l);
    *rate = fabs(du) * f->loc_zeta.inv_dx[l] * 2.0 / f->thickness_m;
    return MS_OK;
}
