/* moldseg — the field cache's pieces (private to src/fields/):
 *
 *   continuity.c  w from continuity, for exports of u alone
 *   cache.c       the cache made, checked and freed; accelerators; the
 *                 frames of a quantity (in memory, or read lazily into an
 *                 accelerator's slots); the cache's sizes and ranges
 *   sample.c      a sample at (t, x, z): the frames in use and their
 *                 weights, the masked interpolation, the frozen fraction,
 *                 the extras, the flow rate of a station
 *   slice.c       a slice: what every sample at one time shares
 *
 * Each file calls only those above it in this list; the structs below are
 * theirs, the public header (moldseg/fields.h) names them only.
 */
#ifndef MOLDSEG_FIELDS_PRIVATE_H
#define MOLDSEG_FIELDS_PRIVATE_H

#include "moldseg/fields.h"
#include "io/export_data.h"
#include "moldseg/error.h"

#include <stddef.h>
#include <stdint.h>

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
    int derive_w;                 /* w not exported: derived from continuity (per cell,
                                   * from the profiles blended in time) */
    int frozen_linear_in_t;       /* frozen fraction linear in t, not sqrt(t - t_fill) */
};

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

/* A thread's accelerator: the time brackets of the last sample (space uses
 * the cache's own look-up tables), the last front, the LRU. */
struct ms_fields_accel {
    size_t tv, tf, tx[3];             /* time-bracket hints: velocity, frozen, extras */
    double front_t, front_x;      /* last front position and its time */
    struct lru_slot lru[LRU_SLOTS];
    size_t slot_size;             /* doubles per slot array */
    unsigned long tick;
    size_t loads;                 /* frames read from the source */
    double *prof;                 /* ms_fields_sample's w from continuity: two profiles,
                                   * their g and w ([4][n_layers]); owned */
    size_t prof_cap;              /* doubles in prof */
    const ms_fields *owner;
};

/* ---- cache.c ----------------------------------------------------------------- */

/* Values of frame k of quantity q ([station][layer]); b: w or NULL. From
 * memory, or through acc's slots from a lazy source (read and checked);
 * b is the exported w only. */
int ms_fields_frame_data(const ms_fields *f, ms_fields_accel *acc, unsigned q, size_t k,
                         const double **a, const double **b);

/* ---- continuity.c ------------------------------------------------------------ */

/* w of the cell between two stations with profiles ua, ub ([layer]) at
 * 1/dx = inv_dx (0: a cell without a second profile, w = 0), thickness H
 * (m): du/dx per layer into g, w at the layers into w (m/s). */
void ms_fields_cell_w(const double *ua, const double *ub, double inv_dx, const double *zeta,
                      size_t nl, double H, double *g, double *w);

/* w inside layer interval l of a cell at weight az, from its g and w at the
 * layers: the linear blend plus the quadratic share of a g linear in z,
 * (1/2) h (g[l+1] - g[l]) az (1 - az), h the interval in m. */
static inline double ms_fields_cell_w_at(const double *g, const double *w, size_t l, double az,
                                         double h_m)
{
    return (1.0 - az) * w[l] + az * w[l + 1] + 0.5 * h_m * (g[l + 1] - g[l]) * az * (1.0 - az);
}

/* ---- sample.c ---------------------------------------------------------------- */

/* Frames used at time t and their weights (count 1 or 2; 0 outside the
 * data), the bracket searched from *hint. */
int ms_fields_time_weights(const struct ms_frames *fr, enum ms_interp mode, double t,
                           size_t *hint, size_t k[2], double wt[2]);
/* Masked (t, x[, layer]) interpolation over the frames' values fa: in
 * time per station over the frames that have a value there (renormalised),
 * then linear in x between stations that have one; a cell with one
 * station's value holds it. Returns 1, or 0 where no frame in use has a
 * value up to station i + 1 (out 0). */
int ms_fields_interp_tx(const struct ms_frames *fr, const double *const fa[2], int nk,
                        const size_t k[2], const double wt[2], size_t i, double ax, size_t l,
                        double az, double *out);
/* Station s's value of layer l (at az) blended in time over the frames in
 * use that have one: the sum of wt * value into *sum, the sum of those wt
 * returned (0: no value). */
static inline double ms_fields_station_blend(const struct ms_frames *fr,
                                             const double *const fa[2], int nk,
                                             const size_t k[2], const double wt[2], size_t s,
                                             size_t l, double az, double *sum)
{
    size_t ns = fr->n_stations, nl = fr->n_layers;
    double d = 0.0, v = 0.0;
    for (int q = 0; q < nk; q++) {
        if (wt[q] == 0.0 || !fr->valid[k[q] * ns + s])
            continue;
        const double *p = fa[q] + s * nl + l;
        double x = (az == 0.0) ? p[0] : (1.0 - az) * p[0] + az * p[1];
        v = (d == 0.0) ? wt[q] * x : v + wt[q] * x;
        d += wt[q];
    }
    *sum = v;
    return d;
}

/* Station s's whole profile blended in time (ms_fields_station_blend per
 * layer, divided by its weight) into out ([layer]); 0 where no frame in
 * use has a value there. Returns the weight (0: no value). */
static inline double ms_fields_station_profile(const struct ms_frames *fr,
                                               const double *const fa[2], int nk,
                                               const size_t k[2], const double wt[2], size_t s,
                                               double *out)
{
    double d = 0.0;
    for (size_t l = 0; l < fr->n_layers; l++) {
        d = ms_fields_station_blend(fr, fa, nk, k, wt, s, l, 0.0, &out[l]);
        out[l] = d > 0.0 ? out[l] / d : 0.0;
    }
    return d;
}
/* The values of the (one or two) frames in use. */
int ms_fields_frames_in_use(const ms_fields *f, ms_fields_accel *acc, unsigned q, int nk,
                            const size_t k[2], const double *fa[2], const double *fb[2]);
/* The frozen fraction at (t, x) from the frames in use. */
double ms_fields_frozen_blend(const ms_fields *f, int nk, const size_t k[2], const double wt[2],
                              const double *const fa[2], size_t i, double ax, double t, double x);
/* Where (x, z) lies on the velocity's grid: station bracket i (weight ax),
 * layer bracket l (weight az). */
int ms_fields_grid_point(const ms_fields *f, double t, double x, double z, size_t *i, double *ax,
                         size_t *l, double *az);
/* "field cache: WHAT outside the export at t, x, z" (MS_ERR_RUN). */
int ms_fields_domain_error(const char *what, double t, double x, double z);

/* ---- on every sample's path: inline ------------------------------------------- */

/* Index i with g[i] <= v <= g[i+1], for v within the grid. */
static inline size_t locate(const struct locator *L, const double *g, size_t n, double v)
{
    double b = (v - L->lo) * L->inv_width;
    size_t i = L->start[b >= (double)L->nbins ? L->nbins - 1 : (size_t)b];
    while (i + 2 < n && g[i + 1] <= v)
        i++;
    return i;
}

/* The velocity frames' checks of a point: x within the stations, z within
 * the layers (zeta = 2 z / H into *zeta). */
static inline int check_x(const ms_fields *f, double t, double x, double z)
{
    const struct ms_frames *v = &f->data.velocity;
    if (!(x >= v->x_m[0] && x <= v->x_m[v->n_stations - 1]))
        return ms_fields_domain_error("position x", t, x, z);
    return MS_OK;
}

static inline int check_zeta(const ms_fields *f, double t, double x, double z, double *zeta)
{
    const struct ms_frames *v = &f->data.velocity;
    *zeta = 2.0 * z / f->thickness_m;
    if (!(*zeta >= v->zeta[0] && *zeta <= v->zeta[v->n_layers - 1]))
        return ms_fields_domain_error("position z", t, x, z);
    return MS_OK;
}

#endif /* MOLDSEG_FIELDS_PRIVATE_H */
