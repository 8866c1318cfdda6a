/* moldseg — the field cache (see include/moldseg/fields.h): made from an
 * export, which it checks whatever the importer, and freed; the
 * accelerators; the frames of a quantity, from memory or read lazily into
 * an accelerator's slots; the cache's sizes and ranges. */
#include "fields/fields_private.h"

#include "moldseg/error.h"

#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static pthread_mutex_t lazy_lock = PTHREAD_MUTEX_INITIALIZER;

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
    if (d->max_speed_m_s > 0) {
        f->max_speed_m_s = d->max_speed_m_s;
    } else {
        ms_fields_accel *acc = ms_fields_accel_create();
        for (size_t k = 0; acc && k < v->n_frames; k++) {
            const double *a, *b;
            if (ms_fields_frame_data(f, acc, MS_Q_VELOCITY, k, &a, &b)) {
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
    free(a->prof);
    free(a);
}

size_t ms_fields_accel_loads(const ms_fields_accel *a) { return a->loads; }

/* Values of frame k of quantity q ([station][layer]); b: w or NULL. */
int ms_fields_frame_data(const ms_fields *f, ms_fields_accel *acc, unsigned q, size_t k,
                         const double **a, const double **b)
{
    const struct ms_frames *fr = ms_export_frames(&f->data, q);
    size_t n = fr->n_stations * fr->n_layers;
    if (fr->a) {
        *a = fr->a + k * n;
        *b = fr->b ? fr->b + k * n : NULL;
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
            *b = fr->has_b ? sl->b : NULL;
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
    acc->loads++;
    sl->q = q;
    sl->k = k;
    sl->used = ++acc->tick;
    *a = sl->a;
    *b = fr->has_b ? sl->b : NULL;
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
