/* moldseg — field cache (see include/moldseg/fields.h). */
#include "moldseg/fields.h"

#include "moldseg/error.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* O(1) bracket look-up on a fixed grid: a table over uniform bins gives a
 * starting index, a short forward scan finishes. */
struct locator {
    double lo, inv_width;
    size_t nbins;
    uint32_t *start;              /* owned */
};

struct ms_fields {
    struct ms_export data;        /* owned */
    struct locator loc_vx, loc_fx, loc_fill, loc_zeta;
    double thickness_m;
    enum ms_interp interp;
    double max_speed_m_s;
    int frozen_on_velocity_grid;  /* same frame times and stations: share brackets */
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
    size_t tv, tf;
    double front_t, front_x;      /* last front position and its time */
    struct lru_slot lru[LRU_SLOTS];
    size_t slot_size;             /* doubles per slot array */
    unsigned long tick;
    size_t loads;                 /* frames read from the source */
    const ms_fields *owner;
};

static int frame_data(const ms_fields *f, ms_fields_accel *acc, unsigned q, size_t k,
                      const double **a, const double **b);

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
    if (!L->start)
        return ms_error(MS_ERR_NOMEM, "out of memory");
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

static int check_frames(const struct ms_frames *fr, const char *what, int layered)
{
    if (fr->n_frames < 1 || fr->n_stations < 2)
        return ms_error(MS_ERR_INPUT, "%s: needs at least two stations along x (has %zu)", what,
                        fr->n_stations);
    if (layered && fr->n_layers < 2)
        return ms_error(MS_ERR_INPUT, "%s: needs at least two layers through the thickness (has %zu)",
                        what, fr->n_layers);
    if (!strictly_increasing(fr->t_s, fr->n_frames))
        return ms_error(MS_ERR_INPUT, "%s: frame times are not strictly increasing", what);
    if (!strictly_increasing(fr->x_m, fr->n_stations))
        return ms_error(MS_ERR_INPUT, "%s: station positions are not strictly increasing", what);
    if (layered && !strictly_increasing(fr->zeta, fr->n_layers))
        return ms_error(MS_ERR_INPUT, "%s: layers are not strictly increasing", what);
    return MS_OK;
}

int ms_fields_create(struct ms_export *data, const struct ms_fields_options *opt, ms_fields **out)
{
    *out = NULL;
    int rc = MS_OK;
    if (!(opt->thickness_m > 0))
        rc = ms_error(MS_ERR_INPUT, "field cache: thickness %g m must be positive", opt->thickness_m);
    else if (!(data->have & MS_Q_VELOCITY) || !(data->have & MS_Q_FILL_TIME))
        rc = ms_error(MS_ERR_INPUT, "field cache: the export needs a velocity and a fill time");
    if (!rc)
        rc = check_frames(&data->velocity, "velocity", 1);
    if (!rc && (data->have & MS_Q_FROZEN))
        rc = check_frames(&data->frozen, "frozen fraction", 0);
    if (!rc && data->fill.n < 2)
        rc = ms_error(MS_ERR_INPUT, "fill time: needs at least two stations along x (has %zu)",
                      data->fill.n);
    for (size_t i = 1; !rc && i < data->fill.n; i++) {
        if (!(data->fill.x_m[i] > data->fill.x_m[i - 1]))
            rc = ms_error(MS_ERR_INPUT, "fill time: stations are not strictly increasing in x");
        else if (data->fill.value[i] < data->fill.value[i - 1])
            rc = ms_error(MS_ERR_INPUT,
                          "fill time: decreases along the flow path (%.6g s at x = %.6g mm, then "
                          "%.6g s at x = %.6g mm); moldseg needs a front that moves forward",
                          data->fill.value[i - 1], data->fill.x_m[i - 1] * 1e3, data->fill.value[i],
                          data->fill.x_m[i] * 1e3);
    }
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
    const struct ms_frames *v = &f->data.velocity, *fz = &f->data.frozen;
    f->frozen_on_velocity_grid =
        (d->have & MS_Q_FROZEN) && fz->n_frames == v->n_frames && fz->n_stations == v->n_stations &&
        !memcmp(fz->t_s, v->t_s, v->n_frames * sizeof *v->t_s) &&
        !memcmp(fz->x_m, v->x_m, v->n_stations * sizeof *v->x_m);
    size_t nl = v->n_layers;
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
                    double u = a[i * nl + l], w = b ? b[i * nl + l] : 0.0;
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
    free(f->loc_vx.start);
    free(f->loc_fx.start);
    free(f->loc_fill.start);
    free(f->loc_zeta.start);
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

/* Values of frame k of quantity q ([station][layer]); b: w or NULL. */
static int frame_data(const ms_fields *f, ms_fields_accel *acc, unsigned q, size_t k,
                      const double **a, const double **b)
{
    const struct ms_frames *fr = q == MS_Q_VELOCITY ? &f->data.velocity : &f->data.frozen;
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
    int rc = ms_export_frame(&f->data, q, k, sl->a, fr->has_b ? sl->b : NULL);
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
    *out = wsum > 0.0 ? sum / wsum : 0.0;
    return wsum;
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

int ms_fields_fill_time(const ms_fields *f, double x, double *t)
{
    const struct ms_station_series *s = &f->data.fill;
    if (!(x >= s->x_m[0] && x <= s->x_m[s->n - 1]))
        return domain_error("fill time", NAN, x, NAN);
    size_t i = locate(&f->loc_fill, s->x_m, s->n, x);
    double a = (x - s->x_m[i]) / (s->x_m[i + 1] - s->x_m[i]);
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
    double ax = (x - fr->x_m[i]) / (fr->x_m[i + 1] - fr->x_m[i]);
    const double *fa[2], *fb[2];
    int rc = frames_in_use(f, acc, MS_Q_FROZEN, nk, k, fa, fb);
    if (rc)
        return rc;
    interp_tx(fr, fa, nk, k, wt, i, ax, 0, 0.0, fraction);
    return MS_OK;
}

int ms_fields_sample(const ms_fields *f, ms_fields_accel *acc, double t, double x, double z,
                     struct ms_field_sample *out)
{
    const struct ms_frames *v = &f->data.velocity;
    memset(out, 0, sizeof *out);
    size_t k[2];
    double wt[2];
    int nk = time_weights(v, f->interp, t, &acc->tv, k, wt);
    if (nk == 0)
        return domain_error("time", t, x, z);
    if (!(x >= v->x_m[0] && x <= v->x_m[v->n_stations - 1]))
        return domain_error("position x", t, x, z);
    double zeta = 2.0 * z / f->thickness_m;
    if (!(zeta >= v->zeta[0] && zeta <= v->zeta[v->n_layers - 1]))
        return domain_error("position z", t, x, z);
    const struct ms_station_series *fill = &f->data.fill;
    if (!(x >= fill->x_m[0] && x <= fill->x_m[fill->n - 1]))
        return domain_error("fill time", t, x, z);
    size_t i = locate(&f->loc_vx, v->x_m, v->n_stations, x);
    double ax = (x - v->x_m[i]) / (v->x_m[i + 1] - v->x_m[i]);
    if (f->frozen_on_velocity_grid) {
        const double *fa[2], *fb[2];
        int rc = frames_in_use(f, acc, MS_Q_FROZEN, nk, k, fa, fb);
        if (rc)
            return rc;
        interp_tx(&f->data.frozen, fa, nk, k, wt, i, ax, 0, 0.0, &out->frozen_fraction);
    } else {
        int rc = ms_fields_frozen(f, acc, t, x, &out->frozen_fraction);
        if (rc)
            return rc;
    }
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
    int rc = frames_in_use(f, acc, MS_Q_VELOCITY, nk, k, fa, fb);
    if (rc)
        return rc;
    interp_tx(v, fa, nk, k, wt, i, ax, l, az, &out->u_m_s);
    if (v->has_b)
        interp_tx(v, fb, nk, k, wt, i, ax, l, az, &out->w_m_s);
    return MS_OK;
}

int ms_fields_profile(const ms_fields *f, ms_fields_accel *acc, double t, double x, double *u)
{
    const struct ms_frames *v = &f->data.velocity;
    size_t k[2];
    double wt[2];
    int nk = time_weights(v, f->interp, t, &acc->tv, k, wt);
    if (nk == 0)
        return domain_error("time", t, x, NAN);
    if (!(x >= v->x_m[0] && x <= v->x_m[v->n_stations - 1]))
        return domain_error("position x", t, x, NAN);
    size_t i = locate(&f->loc_vx, v->x_m, v->n_stations, x);
    double ax = (x - v->x_m[i]) / (v->x_m[i + 1] - v->x_m[i]);
    const double *fa[2], *fb[2];
    int rc = frames_in_use(f, acc, MS_Q_VELOCITY, nk, k, fa, fb);
    if (rc)
        return rc;
    for (size_t l = 0; l < v->n_layers; l++)
        interp_tx(v, fa, nk, k, wt, i, ax, l, 0.0, &u[l]);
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

static double station_flow(const ms_fields *f, ms_fields_accel *acc, size_t frame,
                           size_t station)
{
    const struct ms_frames *v = &f->data.velocity;
    size_t fs = frame * v->n_stations + station;
    if (!v->valid[fs])
        return -1.0;
    const double *a, *b;
    if (frame_data(f, acc, MS_Q_VELOCITY, frame, &a, &b))
        return -1.0;
    const double *u = a + station * v->n_layers;
    double q = 0.0;
    for (size_t l = 0; l + 1 < v->n_layers; l++)
        q += 0.5 * (u[l] + u[l + 1]) * (v->zeta[l + 1] - v->zeta[l]);
    return q * 0.5 * f->thickness_m; /* dz = (H/2) dzeta */
}

double ms_fields_station_flow(const ms_fields *f, size_t frame, size_t station)
{
    ms_fields_accel *acc = ms_fields_accel_create();
    double q = acc ? station_flow(f, acc, frame, station) : -1.0;
    ms_fields_accel_free(acc);
    return q;
}

double ms_fields_flow_deviation(const ms_fields *f, double q_expected, size_t *frame,
                                size_t *station)
{
    const struct ms_frames *v = &f->data.velocity;
    double worst = 0.0;
    ms_fields_accel *acc = ms_fields_accel_create();
    for (size_t k = 0; acc && k < v->n_frames; k++) {
        for (size_t i = 0; i < v->n_stations; i++) {
            double q = station_flow(f, acc, k, i);
            if (q < 0)
                continue;
            double dev = fabs(q - q_expected) / q_expected;
            if (dev > worst) {
                worst = dev;
                if (frame)
                    *frame = k;
                if (station)
                    *station = i;
            }
        }
    }
    ms_fields_accel_free(acc);
    return worst;
}
