/* moldseg — the field cache's slices: what every sample at one time shares
 * (the frames in use, the velocity blended in time per station), so that a
 * bead's sample is a look-up and a blend in x and z. */
#include "fields/fields_private.h"

#include "moldseg/error.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* The frames in use at the slice's time with their weights, and the
 * velocity blended in time per station: nu = the mean over the frames in
 * use that have a value at the station, weighted by wt (nw likewise for an
 * exported w), den = the sum of those wt (0: no value). A sample
 * interpolates two stations linearly in x, which is ms_fields_interp_tx.
 * For w from continuity, each cell's du/dx (g) and w at the layers (cw),
 * from its two blended profiles (ms_fields_cell_w). Frame pointers stay
 * valid while the accelerator reads no other frames (a sample needs at
 * most four of its six slots). */
struct ms_fields_slice {
    const ms_fields *f;
    double t, front_x;
    int has_w;                    /* exported w */
    int nk, nkf;                  /* velocity and frozen frames in use (nkf 0: no frozen) */
    size_t k[2], kf[2];
    double wt[2], wtf[2];
    const double *fa[2], *fb[2], *fz[2];
    int nkx[3];                   /* frames in use of each extra quantity (0: not exported) */
    size_t kx[3][2];
    double wtx[3][2];
    const double *fx[3][2];
    double *nu, *nw, *den;        /* [ns * nl], [ns * nl] (exported w), [ns]; owned */
    double *cg, *cw;              /* w from continuity: [ns * nl] per cell i (stations i,
                                   * i + 1); NULL otherwise; owned */
    /* ms_fields_interp_tx's fallback for a bracket (i - 1, i) without any
     * value: the last valid profile at or before station i, of frame in
     * use fq[i] (-1: none) at station fj[i] */
    signed char *fq;
    size_t *fj;
    /* per frozen-station interval j: the largest frozen fraction of the
     * frames in use at stations j - 1 .. j + 2 (ms_fields_slice_frozen_bound);
     * owned, [frozen stations] */
    double *fbound;
};

void ms_fields_slice_free(ms_fields_slice *s)
{
    if (!s)
        return;
    free(s->nu);
    free(s->nw);
    free(s->den);
    free(s->cg);
    free(s->cw);
    free(s->fq);
    free(s->fj);
    free(s->fbound);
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
    s->has_w = v->has_b;
    s->nu = malloc(n * sizeof *s->nu);
    s->nw = calloc(n, sizeof *s->nw);
    s->den = malloc(ns * sizeof *s->den);
    s->fq = malloc(ns);
    s->fj = malloc(ns * sizeof *s->fj);
    size_t nf = f->data.frozen.n_stations;
    if ((f->data.have & MS_Q_FROZEN) && nf > 0 && !(s->fbound = malloc(nf * sizeof *s->fbound))) {
        ms_fields_slice_free(s);
        return NULL;
    }
    if (f->derive_w) {
        s->cg = calloc(n, sizeof *s->cg);
        s->cw = calloc(n, sizeof *s->cw);
    }
    if (!s->nu || !s->nw || !s->den || !s->fq || !s->fj || (f->derive_w && (!s->cg || !s->cw))) {
        ms_fields_slice_free(s);
        return NULL;
    }
    return s;
}

static void slice_blend(ms_fields_slice *s)
{
    const ms_fields *f = s->f;
    const struct ms_frames *v = &f->data.velocity;
    size_t ns = v->n_stations, nl = v->n_layers, last[2] = {SIZE_MAX, SIZE_MAX};
    for (size_t i = 0; i < ns; i++) {
        double d = ms_fields_station_profile(v, s->fa, s->nk, s->k, s->wt, i, s->nu + i * nl);
        if (s->has_w)
            ms_fields_station_profile(v, s->fb, s->nk, s->k, s->wt, i, s->nw + i * nl);
        s->den[i] = d;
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
    if (!f->derive_w)
        return;
    for (size_t i = 0; i + 1 < ns; i++) {
        double *g = s->cg + i * nl, *w = s->cw + i * nl;
        if (s->den[i] > 0.0 && s->den[i + 1] > 0.0)
            ms_fields_cell_w(s->nu + i * nl, s->nu + (i + 1) * nl, f->loc_vx.inv_dx[i], v->zeta,
                             nl, f->thickness_m, g, w);
        else {
            memset(g, 0, nl * sizeof *g);
            memset(w, 0, nl * sizeof *w);
        }
    }
}

/* fbound: each station's largest frozen fraction over the frames in use
 * (0 where a frame has none: what frozen_value reads), then per interval j
 * the largest of stations j - 1 .. j + 2. A sample in interval j blends
 * two frames' values, each linear in x between stations j and j + 1, with
 * weights in [0, 1] (in t or in the root of the time since the fill), so
 * it lies within those values: the bound holds for x anywhere in
 * intervals j - 1 .. j + 1. */
static void frozen_bounds(ms_fields_slice *s)
{
    const struct ms_frames *fr = &s->f->data.frozen;
    size_t ns = fr->n_stations;
    double *b = s->fbound;
    for (size_t i = 0; i < ns; i++) {
        double m = 0.0;
        for (int q = 0; q < s->nkf; q++) {
            double v = fr->valid[s->kf[q] * ns + i] ? s->fz[q][i] : 0.0;
            m = v > m ? v : m;
        }
        b[i] = m;
    }
    /* b[j] = max of stations j - 1 .. j + 2, in place from the left */
    double prev = 0.0; /* station j - 1's own value */
    for (size_t j = 0; j < ns; j++) {
        double own = b[j], m = own;
        m = j > 0 && prev > m ? prev : m;
        for (size_t k = j + 1; k <= j + 2 && k < ns; k++)
            m = b[k] > m ? b[k] : m;
        prev = own;
        b[j] = m;
    }
}

double ms_fields_slice_frozen_bound(const ms_fields_slice *s, double x)
{
    const ms_fields *f = s->f;
    const struct ms_frames *fr = &f->data.frozen;
    if (!s->nkf)
        return 0.0; /* no frozen fraction: every sample's is 0 */
    if (f->interp == MS_INTERP_HOLD)
        return NAN; /* the layer jumps at each frame: this frame's values bound
                     * nothing after it */
    if (!(x >= fr->x_m[0] && x <= fr->x_m[fr->n_stations - 1]))
        return NAN; /* a sample there is an error */
    return s->fbound[locate(&f->loc_fx, fr->x_m, fr->n_stations, x)];
}

int ms_fields_slice_set(ms_fields_slice *s, ms_fields_accel *acc, double t)
{
    const ms_fields *f = s->f;
    s->t = NAN;
    s->nk = ms_fields_time_weights(&f->data.velocity, f->interp, t, &acc->tv, s->k, s->wt);
    if (s->nk == 0)
        return ms_fields_domain_error("time", t, NAN, NAN);
    int rc = ms_fields_frames_in_use(f, acc, MS_Q_VELOCITY, s->nk, s->k, s->fa, s->fb);
    if (rc)
        return rc;
    s->nkf = 0;
    if (f->data.have & MS_Q_FROZEN) {
        const double *unused[2];
        s->nkf = ms_fields_time_weights(&f->data.frozen, f->interp, t, &acc->tf, s->kf, s->wtf);
        if (s->nkf == 0)
            return ms_fields_domain_error("time of the frozen fraction", t, NAN, NAN);
        if ((rc = ms_fields_frames_in_use(f, acc, MS_Q_FROZEN, s->nkf, s->kf, s->fz, unused)))
            return rc;
        frozen_bounds(s);
    }
    for (unsigned q = MS_Q_SHEAR_RATE; q <= MS_Q_TEMPERATURE; q <<= 1) {
        int j = ms_extra_index(q);
        s->nkx[j] = 0;
        if (!(f->data.have & q))
            continue;
        const struct ms_frames *fr = ms_export_frames(&f->data, q);
        s->nkx[j] = ms_fields_time_weights(fr, f->interp, t, &acc->tx[j], s->kx[j], s->wtx[j]);
        if (s->nkx[j] == 0)
            return ms_fields_domain_error(ms_quantity_label(q), t, NAN, NAN);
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
    int rc = ms_fields_grid_point(f, s->t, x, z, &i, &ax, &l, &az);
    if (rc)
        return rc;
    ms_fields_interp_tx(ms_export_frames(&f->data, q), s->fx[j], s->nkx[j], s->kx[j], s->wtx[j], i,
                        ax, l, az, value);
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
        return ms_fields_domain_error("fill time", t, x, z);
    if (s->nkf && frozen) {
        if (!(x >= fr->x_m[0] && x <= fr->x_m[fr->n_stations - 1]))
            return ms_fields_domain_error("frozen fraction", t, x, NAN);
        size_t j = locate(&f->loc_fx, fr->x_m, fr->n_stations, x);
        double aj = (x - fr->x_m[j]) * f->loc_fx.inv_dx[j];
        out->frozen_fraction = ms_fields_frozen_blend(f, s->nkf, s->kf, s->wtf, s->fz, j, aj, t, x);
    }
    out->filled = x <= s->front_x;
    if (!out->filled)
        return MS_OK;
    size_t i = locate(&f->loc_vx, v->x_m, ns, x), l = locate(&f->loc_zeta, v->zeta, nl, zeta);
    double ax = (x - v->x_m[i]) * f->loc_vx.inv_dx[i];
    double az = (zeta - v->zeta[l]) * f->loc_zeta.inv_dx[l];
    const double *u0 = s->nu + i * nl + l, *u1 = u0 + nl;
    double ua = (1.0 - az) * u0[0] + az * u0[1], ub = (1.0 - az) * u1[0] + az * u1[1];
    int two = s->den[i] > 0.0 && s->den[i + 1] > 0.0;
    if (two || s->den[i] > 0.0 || s->den[i + 1] > 0.0) {
        /* ms_fields_interp_tx: linear in x between two profiles, else the one */
        int only_b = !two && !(s->den[i] > 0.0);
        out->u_m_s = two ? (1.0 - ax) * ua + ax * ub : (only_b ? ub : ua);
        if (s->has_w) {
            const double *w0 = s->nw + i * nl + l, *w1 = w0 + nl;
            double wa = (1.0 - az) * w0[0] + az * w0[1], wb = (1.0 - az) * w1[0] + az * w1[1];
            out->w_m_s = two ? (1.0 - ax) * wa + ax * wb : (only_b ? wb : wa);
        } else if (s->cg && two) {
            double h = (v->zeta[l + 1] - v->zeta[l]) * 0.5 * f->thickness_m;
            out->w_m_s = ms_fields_cell_w_at(s->cg + i * nl, s->cw + i * nl, l, az, h);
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

/* Velocity of layer l at x from the slice's per-station blend
 * (ms_fields_interp_tx at az = 0); 0 where the point has no value. */
static double slice_layer_u(const ms_fields_slice *s, size_t i, double ax, size_t l)
{
    size_t nl = s->f->data.velocity.n_layers;
    double ua = s->nu[i * nl + l], ub = s->nu[(i + 1) * nl + l];
    if (s->den[i] > 0.0 && s->den[i + 1] > 0.0)
        return (1.0 - ax) * ua + ax * ub;
    if (s->den[i] > 0.0 || s->den[i + 1] > 0.0)
        return s->den[i] > 0.0 ? ua : ub;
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
