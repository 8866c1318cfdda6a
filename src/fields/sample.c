/* moldseg — the field cache sampled at (t, x, z): the frames in use and
 * their weights, the masked interpolation, the frozen fraction, the extra
 * quantities, the velocity profile, the flow rate of a station. */
#include "fields/fields_private.h"

#include "moldseg/error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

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

/* Frames used at time t and their weights: one frame (hold, or the last
 * frame exactly) or two. Returns the count, 0 outside the data. */
int ms_fields_time_weights(const struct ms_frames *fr, enum ms_interp mode, double t, size_t *hint,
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

int ms_fields_interp_tx(const struct ms_frames *fr, const double *const fa[2], int nk,
                        const size_t k[2], const double wt[2], size_t i, double ax, size_t l,
                        double az, double *out)
{
    size_t ns = fr->n_stations, nl = fr->n_layers;
    double s0, s1, d0 = ms_fields_station_blend(fr, fa, nk, k, wt, i, l, az, &s0);
    double d1 = ms_fields_station_blend(fr, fa, nk, k, wt, i + 1, l, az, &s1);
    if (d0 > 0.0 && d1 > 0.0) {
        *out = (1.0 - ax) * (s0 / d0) + ax * (s1 / d1);
        return 1;
    }
    if (d0 > 0.0 || d1 > 0.0) {
        *out = d0 > 0.0 ? s0 / d0 : s1 / d1;
        return 1;
    }
    for (int q = 0; q < nk; q++) {
        /* No station has a value: the point lies past the last filled
         * station of the frame(s) in use (the front has moved on since, in
         * hold mode or between sparse frames). The last valid profile
         * reaches the front (docs/method.md), so that the fountain
         * still has a profile to map. */
        size_t s = i + 1;
        while (s > 0 && !fr->valid[k[q] * ns + s])
            s--;
        if (wt[q] > 0.0 && fr->valid[k[q] * ns + s]) {
            const double *p = fa[q] + s * nl + l;
            *out = (az == 0.0) ? p[0] : (1.0 - az) * p[0] + az * p[1];
            return 1;
        }
    }
    *out = 0.0;
    return 0;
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
int ms_fields_frames_in_use(const ms_fields *f, ms_fields_accel *acc, unsigned q, int nk,
                            const size_t k[2], const double *fa[2], const double *fb[2])
{
    for (int j = 0; j < nk; j++) {
        int rc = ms_fields_frame_data(f, acc, q, k[j], &fa[j], &fb[j]);
        if (rc)
            return rc;
    }
    return MS_OK;
}

int ms_fields_domain_error(const char *what, double t, double x, double z)
{
    return ms_error(MS_ERR_RUN,
                    "field cache: %s outside the export at t = %.9g s, x = %.9g mm, z = %.9g mm",
                    what, t, x * 1e3, z * 1e3);
}

int ms_fields_fill_time(const ms_fields *f, double x, double *t)
{
    const struct ms_station_series *s = &f->data.fill;
    if (!(x >= s->x_m[0] && x <= s->x_m[s->n - 1]))
        return ms_fields_domain_error("fill time", NAN, x, NAN);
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
double ms_fields_frozen_blend(const ms_fields *f, int nk, const size_t k[2], const double wt[2],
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
    int nk = ms_fields_time_weights(fr, f->interp, t, &acc->tf, k, wt);
    if (nk == 0)
        return ms_fields_domain_error("time of the frozen fraction", t, x, NAN);
    if (!(x >= fr->x_m[0] && x <= fr->x_m[fr->n_stations - 1]))
        return ms_fields_domain_error("frozen fraction", t, x, NAN);
    size_t i = locate(&f->loc_fx, fr->x_m, fr->n_stations, x);
    double ax = (x - fr->x_m[i]) * f->loc_fx.inv_dx[i];
    const double *fa[2], *fb[2];
    int rc = ms_fields_frames_in_use(f, acc, MS_Q_FROZEN, nk, k, fa, fb);
    if (rc)
        return rc;
    *fraction = ms_fields_frozen_blend(f, nk, k, wt, fa, i, ax, t, x);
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
    p->nk = ms_fields_time_weights(v, f->interp, t, &acc->tv, p->k, p->wt);
    if (p->nk == 0)
        return ms_fields_domain_error("time", t, x, z);
    int rc = check_x(f, t, x, z);
    if (rc)
        return rc;
    p->i = locate(&f->loc_vx, v->x_m, v->n_stations, x);
    p->ax = (x - v->x_m[p->i]) / (v->x_m[p->i + 1] - v->x_m[p->i]);
    return MS_OK;
}

/* Where (x, z) lies on the velocity's grid (the extras share it): station
 * bracket i with weight ax, layer bracket l with weight az. */
int ms_fields_grid_point(const ms_fields *f, double t, double x, double z, size_t *i, double *ax,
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
    int nk = ms_fields_time_weights(fr, f->interp, t, &acc->tx[ms_extra_index(q)], k, wt);
    if (nk == 0)
        return ms_fields_domain_error(ms_quantity_label(q), t, x, z);
    int rc = ms_fields_grid_point(f, t, x, z, &i, &ax, &l, &az);
    if (rc)
        return rc;
    size_t n = fr->n_stations * fr->n_layers;
    const double *fa[2] = {fr->a + k[0] * n, fr->a + k[nk - 1] * n};
    ms_fields_interp_tx(fr, fa, nk, k, wt, i, ax, l, az, value);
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
    if ((rc = ms_fields_frames_in_use(f, acc, MS_Q_VELOCITY, p.nk, p.k, fa, fb)))
        return rc;
    double u0, u1;
    ms_fields_interp_tx(v, fa, p.nk, p.k, p.wt, p.i, p.ax, l, 0.0, &u0);
    ms_fields_interp_tx(v, fa, p.nk, p.k, p.wt, p.i, p.ax, l + 1, 0.0, &u1);
    *rate = fabs(u1 - u0) / ((v->zeta[l + 1] - v->zeta[l]) * 0.5 * f->thickness_m);
    return MS_OK;
}

/* w from continuity at p (layer interval l, weight az): the cell's two
 * profiles blended in time as the sampler blends u, then
 * ms_fields_cell_w; 0 in a cell without two profiles (u is constant in x
 * there). The slice does the same per cell once per time. */
static int continuity_w(const ms_fields *f, ms_fields_accel *acc, const struct tx_point *p,
                        const double *const fa[2], size_t l, double az, double *w)
{
    const struct ms_frames *v = &f->data.velocity;
    size_t nl = v->n_layers;
    *w = 0.0;
    if (acc->prof_cap < 4 * nl) {
        double *np = realloc(acc->prof, 4 * nl * sizeof *np);
        if (!np)
            return ms_error(MS_ERR_NOMEM, "field cache: out of memory");
        acc->prof = np;
        acc->prof_cap = 4 * nl;
    }
    double *ua = acc->prof, *ub = ua + nl, *g = ub + nl, *cw = g + nl;
    if (!(ms_fields_station_profile(v, fa, p->nk, p->k, p->wt, p->i, ua) > 0.0 &&
          ms_fields_station_profile(v, fa, p->nk, p->k, p->wt, p->i + 1, ub) > 0.0))
        return MS_OK;
    ms_fields_cell_w(ua, ub, f->loc_vx.inv_dx[p->i], v->zeta, nl, f->thickness_m, g, cw);
    double h = (v->zeta[l + 1] - v->zeta[l]) * 0.5 * f->thickness_m;
    *w = ms_fields_cell_w_at(g, cw, l, az, h);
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
        return ms_fields_domain_error("fill time", t, x, z);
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
    if ((rc = ms_fields_frames_in_use(f, acc, MS_Q_VELOCITY, p.nk, p.k, fa, fb)))
        return rc;
    ms_fields_interp_tx(v, fa, p.nk, p.k, p.wt, p.i, p.ax, l, az, &out->u_m_s);
    if (v->has_b)
        ms_fields_interp_tx(v, fb, p.nk, p.k, p.wt, p.i, p.ax, l, az, &out->w_m_s);
    else if (f->derive_w)
        return continuity_w(f, acc, &p, fa, l, az, &out->w_m_s);
    return MS_OK;
}

int ms_fields_profile(const ms_fields *f, ms_fields_accel *acc, double t, double x, double *u)
{
    const struct ms_frames *v = &f->data.velocity;
    struct tx_point p;
    int rc = velocity_point(f, acc, t, x, NAN, &p);
    const double *fa[2], *fb[2];
    if (!rc)
        rc = ms_fields_frames_in_use(f, acc, MS_Q_VELOCITY, p.nk, p.k, fa, fb);
    if (rc)
        return rc;
    for (size_t l = 0; l < v->n_layers; l++)
        ms_fields_interp_tx(v, fa, p.nk, p.k, p.wt, p.i, p.ax, l, 0.0, &u[l]);
    return MS_OK;
}

/* q of one station of one frame into *q (-1: no value there). */
static int station_flow(const ms_fields *f, ms_fields_accel *acc, size_t frame, size_t station,
                        double *q)
{
    const struct ms_frames *v = &f->data.velocity;
    *q = -1.0;
    if (!v->valid[frame * v->n_stations + station])
        return MS_OK;
    const double *a, *b;
    int rc = ms_fields_frame_data(f, acc, MS_Q_VELOCITY, frame, &a, &b);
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
