/* moldseg — neighbours of the beads: a cell list of reference positions
 * and a Verlet pair list with skin, and the bead-bead spring forces.
 * Cells are at least 2 r_max + skin wide; the list is rebuilt when a bead
 * has moved skin/2; a bead that jumps (gate exit, fountain) gets new pairs
 * at once and its old ones die with a generation bump. Across the periodic
 * strip there are at least three cells, or one when the strip is too
 * narrow for three (then the stencil has no y neighbours: the one cell is
 * its own neighbour through the minimum image). */
#include "dem/sim_private.h"

#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>


size_t ms_dem_cell_axis(double v, double lo, double cs, size_t n)
{
    double c = (v - lo) / cs;
    if (!(c > 0))
        return 0;
    size_t i = (size_t)c;
    return i >= n ? n - 1 : i;
}

static size_t cell_of(const ms_sim *sim, double x, double y, double z)
{
    size_t cx = ms_dem_cell_axis_inv(x, -sim->plan.gate_length_m, sim->csx, sim->icsx, sim->ncx);
    size_t cy = ms_dem_cell_axis_inv(y, 0.0, sim->csy, sim->icsy, sim->ncy);
    size_t cz = ms_dem_cell_axis_inv(z, -0.5 * sim->plan.thickness_m, sim->csz, sim->icsz,
                                     sim->ncz);
    return (cx * sim->ncy + cy) * sim->ncz + cz;
}

/* Put bead i into the cell of its reference position. */
void ms_dem_cell_insert(ms_sim *sim, size_t i)
{
    size_t c = cell_of(sim, sim->x0[i], sim->y0[i], sim->z0[i]);
    if (sim->stamp[c] != sim->epoch) {
        sim->stamp[c] = sim->epoch;
        sim->head[c] = -1;
    }
    sim->cell[i] = (uint32_t)c;
    sim->next[i] = sim->head[c];
    sim->head[c] = (int32_t)i;
}

static void cell_remove(ms_sim *sim, size_t i)
{
    int32_t *p = &sim->head[sim->cell[i]];
    while (*p >= 0 && *p != (int32_t)i)
        p = &sim->next[*p];
    if (*p == (int32_t)i)
        *p = sim->next[i];
}

void ms_dem_set_reference(ms_sim *sim, size_t i)
{
    sim->x0[i] = sim->x[i];
    sim->y0[i] = sim->y[i];
    sim->z0[i] = sim->z[i];
}

static int32_t cell_head(const ms_sim *sim, size_t c)
{
    return sim->stamp[c] == sim->epoch ? sim->head[c] : -1;
}

/* The (up to 27) cells around cell (cx, cy, cz), periodic across the strip
 * (only the own column when the strip has one cell). */
static size_t cells_around(const ms_sim *sim, size_t cx, size_t cy, size_t cz, size_t out[27])
{
    size_t n = 0;
    for (int dx = -1; dx <= 1; dx++) {
        if ((dx < 0 && cx == 0) || (dx > 0 && cx + 1 >= sim->ncx))
            continue;
        for (int dy = -1; dy <= 1; dy++) {
            if (sim->ncy == 1 && dy != 0)
                continue;
            size_t yy = dy == 0 ? cy
                        : dy < 0 ? (cy == 0 ? sim->ncy - 1 : cy - 1)
                                 : (cy + 1 == sim->ncy ? 0 : cy + 1);
            for (int dz = -1; dz <= 1; dz++) {
                if ((dz < 0 && cz == 0) || (dz > 0 && cz + 1 >= sim->ncz))
                    continue;
                out[n++] = ((cx + (size_t)(dx + 1) - 1) * sim->ncy + yy) * sim->ncz +
                           (cz + (size_t)(dz + 1) - 1);
            }
        }
    }
    return n;
}

/* 1 when bead j overlaps a sphere of radius r at (x, y, z). */
static int touches(const ms_sim *sim, size_t j, double x, double y, double z, double r)
{
    double ex = sim->x[j] - x, ez = sim->z[j] - z;
    double ey = ms_dem_wrap_dy(sim->y[j] - y, sim->plan.strip_width_m);
    double c = r + sim->rad[j];
    return ex * ex + ey * ey + ez * ez < c * c;
}

/* Beads in the gate and in the cavity have z in different coordinates (the
 * gate exit maps them): a bead only meets beads of its own region. */
static int same_region(const ms_sim *sim, size_t j, int gate)
{
    return (sim->state[j] == MS_P_GATE) == (gate != 0);
}

/* 1 when a bead of radius r at (x, y, z) in the gate (gate = 1) or the
 * cavity would overlap a bead of that region other than `skip`. Cells hold
 * reference positions, within skin/2 of the current ones, and are at least
 * 2 r_max + skin wide: the 27 cells around cover every bead that could
 * touch it, except beads that jumped this step (their cell is stale): those
 * are in sim->jumped and are checked one by one. */
int ms_dem_overlaps(const ms_sim *sim, double x, double y, double z, double r, size_t skip,
                    int gate)
{
    size_t cells[27];
    size_t n = cells_around(
        sim, ms_dem_cell_axis_inv(x, -sim->plan.gate_length_m, sim->csx, sim->icsx, sim->ncx),
        ms_dem_cell_axis_inv(y, 0.0, sim->csy, sim->icsy, sim->ncy),
        ms_dem_cell_axis_inv(z, -0.5 * sim->plan.thickness_m, sim->csz, sim->icsz, sim->ncz),
        cells);
    for (size_t k = 0; k < n; k++) {
        for (int32_t j = cell_head(sim, cells[k]); j >= 0; j = sim->next[j]) {
            if ((size_t)j == skip || sim->moved[j] || !same_region(sim, (size_t)j, gate))
                continue;
            if (touches(sim, (size_t)j, x, y, z, r))
                return 1;
        }
    }
    for (size_t k = 0; k < sim->njumped; k++) {
        size_t j = (size_t)sim->jumped[k];
        if (j != skip && same_region(sim, j, gate) && touches(sim, j, x, y, z, r))
            return 1;
    }
    return 0;
}

/* ---- Verlet pair list ---------------------------------------------------- */

/* Room for `more` pairs beyond *np in the four arrays of capacity *cap
 * (doubling). */
static int pairs_room(int32_t **pa, int32_t **pb, uint32_t **ga, uint32_t **gb, size_t np,
                      size_t *cap_io, size_t more)
{
    if (np + more <= *cap_io)
        return MS_OK;
    size_t cap = *cap_io ? *cap_io : 4096;
    while (cap < np + more)
        cap *= 2;
    int ok = 1;
    MS_DEM_RESIZE(*pa, cap, ok);
    MS_DEM_RESIZE(*pb, cap, ok);
    MS_DEM_RESIZE(*ga, cap, ok);
    MS_DEM_RESIZE(*gb, cap, ok);
    if (!ok)
        return ms_error(MS_ERR_NOMEM, "DEM: out of memory for %zu contact pairs", cap);
    *cap_io = cap;
    return MS_OK;
}

/* Room for `more` pairs beyond npairs. */
static int pairs_reserve(ms_sim *sim, size_t more)
{
    return pairs_room(&sim->pa, &sim->pb, &sim->ga, &sim->gb, sim->npairs, &sim->cap_pairs, more);
}

static int pair_push(ms_sim *sim, size_t i, size_t j)
{
    int rc = pairs_reserve(sim, 1);
    if (rc)
        return rc;
    size_t p = sim->npairs++;
    sim->pa[p] = (int32_t)i;
    sim->pb[p] = (int32_t)j;
    sim->ga[p] = sim->gen[i];
    sim->gb[p] = sim->gen[j];
    return MS_OK;
}

/* Reference distance below r_i + r_j + skin: a pair to watch. */
static int pair_candidate(const ms_sim *sim, size_t i, size_t j)
{
    if (sim->state[i] == MS_P_FROZEN && sim->state[j] == MS_P_FROZEN)
        return 0;
    double ex = sim->x0[i] - sim->x0[j];
    double ey = ms_dem_wrap_dy(sim->y0[i] - sim->y0[j], sim->plan.strip_width_m);
    double ez = sim->z0[i] - sim->z0[j];
    double lim = sim->rad[i] + sim->rad[j] + sim->plan.skin_m;
    return ex * ex + ey * ey + ez * ez < lim * lim;
}

/* Pairs of bead i with every bead in the 27 cells around it (a bead
 * that was just placed or teleported). */
int ms_dem_pairs_add_around(ms_sim *sim, size_t i)
{
    if (!sim->contacts)
        return MS_OK;
    size_t c = sim->cell[i], cells[27];
    size_t cz = c % sim->ncz, cy = (c / sim->ncz) % sim->ncy, cx = c / (sim->ncz * sim->ncy);
    size_t n = cells_around(sim, cx, cy, cz, cells);
    for (size_t k = 0; k < n; k++) {
        for (int32_t j = cell_head(sim, cells[k]); j >= 0; j = sim->next[j]) {
            if ((size_t)j == i || !pair_candidate(sim, i, (size_t)j))
                continue;
            int rc = pair_push(sim, i, (size_t)j);
            if (rc)
                return rc;
        }
    }
    return MS_OK;
}


/* The beads sorted by cell, the cell list and the reference positions
 * made from the current positions (every bead). A counting sort: the
 * beads of cell c end up in sorted[cell_start[c] .. cell_start[c + 1] - 1]
 * in descending index, which is the order of the chain head -> next that
 * inserting beads 0 .. n - 1 one by one at the head gives (the chain
 * itself is made from it: the same head, next and stamps as that).
 * Only the cells of the columns cx_min .. cx_max + 1 get a cell_start
 * (the half stencil of a bead in column cx reaches columns cx and
 * cx + 1 only); the counts (cell_count) are zero between rebuilds: the
 * placing takes each back to zero. */
static void cells_sort(ms_sim *sim)
{
    size_t n = sim->n, ny = sim->ncy, nz = sim->ncz, col = ny * nz;
    double xlo = -sim->plan.gate_length_m, zlo = -0.5 * sim->plan.thickness_m;
    uint32_t *start = sim->cell_start, *count = sim->cell_count;
    size_t cxmin = sim->ncx, cxmax = 0;
    for (size_t i = 0; i < n; i++) {
        sim->moved[i] = 0;
        double x = sim->x0[i] = sim->x[i], y = sim->y0[i] = sim->y[i], z = sim->z0[i] = sim->z[i];
        size_t cx = ms_dem_cell_axis_inv(x, xlo, sim->csx, sim->icsx, sim->ncx);
        size_t cy = ms_dem_cell_axis_inv(y, 0.0, sim->csy, sim->icsy, ny);
        size_t cz = ms_dem_cell_axis_inv(z, zlo, sim->csz, sim->icsz, nz);
        size_t c = cx * col + cy * nz + cz;
        cxmin = cx < cxmin ? cx : cxmin;
        cxmax = cx > cxmax ? cx : cxmax;
        sim->ccx[i] = (uint32_t)cx;
        sim->ccy[i] = (uint32_t)cy;
        sim->ccz[i] = (uint32_t)cz;
        sim->cell[i] = (uint32_t)c;
        count[c]++;
    }
    if (n == 0)
        return;
    size_t c0 = cxmin * col, c1 = (cxmax + 2 < sim->ncx ? cxmax + 2 : sim->ncx) * col;
    uint32_t sum = 0;
    for (size_t c = c0; c < c1; c++) {
        start[c] = sum;
        sum += count[c];
    }
    start[c1] = sum;
    /* bead i (ascending) at the end of its cell's free slots: the cell's
     * beads in descending index from its start */
    for (size_t i = 0; i < n; i++) {
        size_t c = sim->cell[i];
        sim->sorted[start[c] + --count[c]] = (int32_t)i;
    }
    for (size_t k = 0; k < n; k++) {
        size_t i = (size_t)sim->sorted[k], c = sim->cell[i];
        if (k == start[c]) { /* the cell's first: its head */
            sim->stamp[c] = sim->epoch;
            sim->head[c] = (int32_t)i;
        }
        sim->next[i] = k + 1 < start[c + 1] ? sim->sorted[k + 1] : -1;
        sim->rank[i] = (uint32_t)k;
        sim->slot[k] = (struct ms_dem_slot){.x = sim->x0[i],
                                            .y = sim->y0[i],
                                            .z = sim->z0[i],
                                            .r = sim->rad[i],
                                            .i = (int32_t)i,
                                            .frozen = sim->state[i] == MS_P_FROZEN};
    }
}

/* Rebuild cells and pairs from the current positions.
 *
 * The pairs of bead i (i ascending) are those with the beads after it in
 * its own cell's range (lower indices) and with the beads of the half
 * stencil: the rows of cells (cx + 1, cy - 1 .. cy + 1, cz - 1 .. cz + 1),
 * then (cx, cy + 1, cz - 1 .. cz + 1), then (cx, cy, cz + 1); the cells of
 * a row are consecutive in the cell order, so each row is one contiguous
 * range of the sorted beads. The pairs and their order are those of
 * walking the cell list's chains over the 13 neighbour cells one by one. */
/* The candidates of bead (xi, yi, zi, radius ri, frozen fi) among the
 * sorted beads b .. e - 1: pair_candidate's test, without branches; each
 * bead's index goes to pb[np] and np moves on where it passes (pb has room
 * for e - b more). Returns the new np. */
static inline size_t scan_range(const struct ms_dem_slot *b, const struct ms_dem_slot *e,
                                int32_t *pb, size_t np, double xi, double yi, double zi,
                                double ri, unsigned fi, double ws, double skin)
{
    double hw = 0.5 * ws;
    for (; b < e; b++) {
        double ex = xi - b->x, dy = yi - b->y, ez = zi - b->z;
        double ey = dy > hw ? dy - ws : dy;
        ey = dy < -hw ? dy + ws : ey; /* ms_dem_wrap_dy */
        double lim = ri + b->r + skin;
        unsigned hit = (ex * ex + ey * ey + ez * ez < lim * lim) & ~(fi & b->frozen);
        pb[np] = b->i;
        np += hit & 1u;
    }
    return np;
}

/* The pairs of bead i (after cells_sort) into pb[np ..] (room for n + 1
 * more), and their pa, ga, gb; the new np. */
static size_t bead_pairs(const ms_sim *sim, size_t i, int32_t *restrict pa, int32_t *restrict pb,
                         uint32_t *restrict ga, uint32_t *restrict gb, size_t np)
{
    const uint32_t *start = sim->cell_start;
    const struct ms_dem_slot *slot = sim->slot;
    size_t ncx = sim->ncx, ny = sim->ncy, nz = sim->ncz;
    double ws = sim->plan.strip_width_m, skin = sim->plan.skin_m;
    size_t cx = sim->ccx[i], cy = sim->ccy[i], cz = sim->ccz[i], c = sim->cell[i];
    size_t zlo = cz == 0 ? 0 : cz - 1, zhi = (cz + 1 == nz ? cz : cz + 1) + 1;
    double xi = sim->x0[i], yi = sim->y0[i], zi = sim->z0[i], ri = sim->rad[i];
    unsigned fi = sim->state[i] == MS_P_FROZEN;
    size_t first = np;
#define SCAN(lo, hi) np = scan_range(slot + (lo), slot + (hi), pb, np, xi, yi, zi, ri, fi, ws, skin)
    SCAN(sim->rank[i] + 1, start[c + 1]); /* the own cell, the beads after i */
    if (cx + 1 < ncx) {
        size_t base = (cx + 1) * ny, row;
        if (ny > 1) {
            row = (base + (cy == 0 ? ny - 1 : cy - 1)) * nz;
            SCAN(start[row + zlo], start[row + zhi]);
        }
        row = (base + cy) * nz;
        SCAN(start[row + zlo], start[row + zhi]);
        if (ny > 1) {
            row = (base + (cy + 1 == ny ? 0 : cy + 1)) * nz;
            SCAN(start[row + zlo], start[row + zhi]);
        }
    }
    if (ny > 1) {
        size_t row = (cx * ny + (cy + 1 == ny ? 0 : cy + 1)) * nz;
        SCAN(start[row + zlo], start[row + zhi]);
    }
    if (cz + 1 < nz)
        SCAN(start[c + 1], start[c + 2]);
#undef SCAN
    uint32_t gi = sim->gen[i];
    for (size_t p = first; p < np; p++) {
        pa[p] = (int32_t)i;
        ga[p] = gi;
        gb[p] = sim->gen[pb[p]];
    }
    return np;
}

/* The pairs of beads lo .. hi - 1 appended to the four arrays (*np pairs
 * in them now, capacity *cap). */
static int range_pairs(const ms_sim *sim, size_t lo, size_t hi, int32_t **pa, int32_t **pb,
                       uint32_t **ga, uint32_t **gb, size_t *np, size_t *cap)
{
    for (size_t i = lo; i < hi; i++) {
        /* a bead has fewer than n candidates (one spare slot: a candidate
         * is written before it is counted) */
        if (*np + sim->n + 1 > *cap) {
            int rc = pairs_room(pa, pb, ga, gb, *np, cap, sim->n + 1);
            if (rc)
                return rc;
        }
        *np = bead_pairs(sim, i, *pa, *pb, *ga, *gb, *np);
    }
    return MS_OK;
}

struct rebuild_job {
    ms_sim *sim;
    int rc[MS_SIM_MAX_WORKERS];
};

/* Share t of n: the pairs of beads n_beads t / n .. into pshare[t]. */
static void rebuild_share(void *ctx, unsigned t, unsigned n)
{
    struct rebuild_job *job = ctx;
    ms_sim *sim = job->sim;
    struct ms_dem_pair_share *sh = &sim->pshare[t];
    sh->np = 0;
    job->rc[t] = range_pairs(sim, sim->n * t / n, sim->n * (t + 1) / n, &sh->pa, &sh->pb,
                             &sh->ga, &sh->gb, &sh->np, &sh->cap);
}

int ms_dem_pairs_rebuild(ms_sim *sim)
{
    sim->epoch++;
    cells_sort(sim);
    sim->npairs = 0;
    sim->rebuild = 0;
    sim->rebuilds++;
    if (!sim->contacts)
        return MS_OK;
    size_t n = sim->n;
    unsigned nt = ms_dem_split_threads(sim);
    if (nt == 1)
        return range_pairs(sim, 0, n, &sim->pa, &sim->pb, &sim->ga, &sim->gb, &sim->npairs,
                           &sim->cap_pairs);
    /* the shares' pairs joined in bead order: the list of one thread */
    struct rebuild_job job = {.sim = sim};
    ms_pool_run(sim->pool, rebuild_share, &job);
    size_t total = 0;
    for (unsigned t = 0; t < nt; t++) {
        if (job.rc[t]) /* (the message was made on the share's thread) */
            return ms_error(job.rc[t], "DEM: out of memory for the contact pairs of %zu beads",
                            n);
        total += sim->pshare[t].np;
    }
    int rc = pairs_reserve(sim, total);
    if (rc)
        return rc;
    for (unsigned t = 0; t < nt; t++) {
        const struct ms_dem_pair_share *sh = &sim->pshare[t];
        memcpy(sim->pa + sim->npairs, sh->pa, sh->np * sizeof *sh->pa);
        memcpy(sim->pb + sim->npairs, sh->pb, sh->np * sizeof *sh->pb);
        memcpy(sim->ga + sim->npairs, sh->ga, sh->np * sizeof *sh->ga);
        memcpy(sim->gb + sim->npairs, sh->gb, sh->np * sizeof *sh->gb);
        sim->npairs += sh->np;
    }
    return MS_OK;
}

/* Beads that teleported this step get a new reference and new pairs; their
 * old pairs die with the generation bump. */
int ms_dem_pairs_refresh_moved(ms_sim *sim)
{
    for (size_t i = 0; i < sim->n; i++) {
        if (!sim->moved[i])
            continue;
        sim->moved[i] = 0;
        sim->gen[i]++;
        cell_remove(sim, i);
        ms_dem_set_reference(sim, i);
        ms_dem_cell_insert(sim, i);
        int rc = ms_dem_pairs_add_around(sim, i);
        if (rc)
            return rc;
    }
    return MS_OK;
}

/* The force of pair (i, j) on both beads; what it meets goes to *f. */
static void pair_force(ms_sim *sim, struct ms_dem_found *f, size_t i, size_t j)
{
    double ex = sim->x[i] - sim->x[j];
    double ey = ms_dem_wrap_dy(sim->y[i] - sim->y[j], sim->plan.strip_width_m);
    double ez = sim->z[i] - sim->z[j];
    double r2 = ex * ex + ey * ey + ez * ez, c = sim->rad[i] + sim->rad[j];
    if (r2 >= c * c || r2 == 0.0)
        return;
    if ((sim->state[i] == MS_P_GATE) != (sim->state[j] == MS_P_GATE))
        return; /* gate and cavity coordinates differ (see same_region) */
    double dist = sqrt(r2);
    if (c - dist > 0.5 * sim->scene->overlap_cap * c)
        f->cap_due = 1; /* the cap may be needed after this step's moves */
    if (c - dist > f->max_overlap * c) {
        f->max_overlap = (c - dist) / c;
        f->max_overlap_t = sim->t;
        f->max_overlap_x = sim->x[i];
        if (f->max_overlap > MS_RUN_MAX_OVERLAP && f->bad_a < 0) {
            f->bad_a = (int32_t)i; /* the run stops after this step's contacts */
            f->bad_b = (int32_t)j;
        }
    }
    /* F = k delta along the normal */
    double fo = sim->plan.stiffness_N_m * (c - dist) / dist;
    sim->fx[i] += fo * ex;
    sim->fy[i] += fo * ey;
    sim->fz[i] += fo * ez;
    sim->fx[j] -= fo * ex;
    sim->fy[j] -= fo * ey;
    sim->fz[j] -= fo * ez;
    f->ncontacts++;
}

/* Pairs within this share of their contact distance in the first sweep of
 * a step are the ones later sweeps visit (our choice: later sweeps move
 * beads by a share of the overlaps left, far less than this). */
#define ACTIVE_GAP 0.1
/* (1 + ACTIVE_GAP)^2 (1 + 1e-9): a squared distance beyond NEAR_R2 c^2 is
 * surely more than ACTIVE_GAP of c apart */
#define NEAR_R2 (1.21 * (1.0 + 1e-9))

/* The arrays a projection reads and moves, held in locals by a sweep's
 * loop (sweep_list), so that they are not read again from the run's
 * record after every move. */
struct proj_arrays {
    double *restrict x, *restrict y, *restrict z;
    const double *restrict rad;
    const unsigned char *restrict state;
    double ws;                    /* strip width (m) */
};

static inline struct proj_arrays proj_arrays_of(ms_sim *sim)
{
    return (struct proj_arrays){sim->x, sim->y, sim->z, sim->rad, sim->state,
                                sim->plan.strip_width_m};
}

/* Project beads i and j (a valid pair, of one region, not both captured)
 * apart, to a distance (1 - allowed) of their contact distance (allowed
 * 0: touching); returns the overlap / contact distance before the move
 * (> 0: touching); for a pair apart that share (<= 0) only with `gap` and
 * when it is above -ACTIVE_GAP, else some value <= -ACTIVE_GAP (gap) or 0
 * (no gap); *moved (may be NULL) whether it moved. */
static inline __attribute__((always_inline)) double
project_in(const struct proj_arrays *a, size_t i, size_t j, int move, double allowed, int gap,
           int *moved)
{
    double ex = a->x[i] - a->x[j];
    double ey = ms_dem_wrap_dy(a->y[i] - a->y[j], a->ws);
    double ez = a->z[i] - a->z[j];
    double r2 = ex * ex + ey * ey + ez * ez, c = a->rad[i] + a->rad[j];
    if (moved)
        *moved = 0;
    if (r2 >= c * c || r2 == 0.0) {
        if (!gap || r2 == 0.0)
            return 0.0;
        /* beyond (1 + ACTIVE_GAP) c, with a margin far above rounding: the
         * share is below -ACTIVE_GAP, no need for the root */
        if (r2 >= NEAR_R2 * c * c)
            return -1.0;
        return (c - sqrt(r2)) / c;
    }
    double dist = sqrt(r2), ov = c - dist;
    double lim = (1.0 - allowed) * c; /* the closest the centres may come (c when allowed 0) */
    if (move && dist < lim) {
        int fi = a->state[i] == MS_P_FROZEN, fj = a->state[j] == MS_P_FROZEN;
        double wi = fi ? 0.0 : (fj ? 1.0 : 0.5), wj = 1.0 - wi, g = (lim - dist) / dist;
        a->x[i] += wi * g * ex;
        a->y[i] += wi * g * ey;
        a->z[i] += wi * g * ez;
        a->x[j] -= wj * g * ex;
        a->y[j] -= wj * g * ey;
        a->z[j] -= wj * g * ez;
        if (moved)
            *moved = 1;
    }
    return ov / c;
}

/* project_in on the run's arrays. */
static inline double project_beads(ms_sim *sim, size_t i, size_t j, int move, double allowed,
                                   int gap, int *moved)
{
    struct proj_arrays a = proj_arrays_of(sim);
    return project_in(&a, i, j, move, allowed, gap, moved);
}

/* project_beads for pair p of the list. */
static inline double project_pair(ms_sim *sim, size_t p, int move, double allowed, int gap,
                                  int *moved)
{
    return project_beads(sim, (size_t)sim->pa[p], (size_t)sim->pb[p], move, allowed, gap, moved);
}

static int projectable(const ms_sim *sim, size_t p);

/* Sweeps of the cap: a chain of beads held against the flow needs a few
 * (our choice; what is left over shows in the next step's overlap). */
#define CAP_SWEEPS 4

void ms_dem_cap_overlaps(ms_sim *sim, double cap)
{
    for (int k = 0; k < CAP_SWEEPS; k++) {
        unsigned long long moved = 0;
        for (size_t p = 0; p < sim->npairs; p++) {
            int did;
            if (projectable(sim, p)) {
                project_pair(sim, p, 1, cap, 0, &did);
                moved += (unsigned long long)did;
            }
        }
        sim->overlap_caps += moved;
        if (!moved)
            break;
    }
}

static int projectable(const ms_sim *sim, size_t p)
{
    size_t i = (size_t)sim->pa[p], j = (size_t)sim->pb[p];
    if (sim->ga[p] != sim->gen[i] || sim->gb[p] != sim->gen[j])
        return 0;
    if (sim->state[i] == MS_P_FROZEN && sim->state[j] == MS_P_FROZEN)
        return 0;
    return (sim->state[i] == MS_P_GATE) == (sim->state[j] == MS_P_GATE);
}

/* The largest of two overlaps (> 0; fmax's result). */
static inline double larger(double worst, double ov) { return worst > ov ? worst : ov; }

/* Room for n entries in *list (capacity *cap, doubling from 1024); 0 when
 * out of memory. */
static int list_reserve(uint32_t **list, size_t *cap, size_t n)
{
    if (*cap >= n)
        return 1;
    size_t c = *cap ? 2 * *cap : 1024;
    c = c > n ? c : n;
    uint32_t *a = realloc(*list, c * sizeof *a);
    if (!a)
        return 0;
    *list = a;
    *cap = c;
    return 1;
}

/* Pair index p appended to *list (n entries, capacity *cap, doubling);
 * 0 when out of memory. */
static inline int list_add(uint32_t **list, size_t *n, size_t *cap, size_t p)
{
    if (*n == *cap && !list_reserve(list, cap, *n + 1))
        return 0;
    (*list)[(*n)++] = (uint32_t)p;
    return 1;
}

/* Bead i moved by a sweep after the first: listed once, in its block, for
 * the clamp (the block's own thread, or the pairs across after both). */
static inline void push(ms_sim *sim, size_t i)
{
    if (!sim->push_mark[i]) {
        struct ms_dem_block *B = &sim->blk[ms_dem_bead_block(sim, i)];
        sim->push_mark[i] = 1;
        B->pushed[B->npushed++] = (int32_t)i;
    }
}

/* The block of pair p this step: its beads' (MS_DEM_ACROSS when they
 * differ). */
static inline int pair_block(const ms_sim *sim, size_t p)
{
    int a = ms_dem_bead_block(sim, (size_t)sim->pa[p]), b = ms_dem_bead_block(sim, (size_t)sim->pb[p]);
    return a == b ? a : MS_DEM_ACROSS;
}

void ms_dem_blocks_split(ms_sim *sim)
{
    const struct ms_plan *p = &sim->plan;
    double lo = -p->gate_length_m, hi = fmin(ms_fields_front_x(sim->fields, sim->t), p->length_m);
    double xs = 0.5 * (lo + fmax(hi, lo));
    size_t cx = ms_dem_cell_axis_inv(xs, lo, sim->csx, sim->icsx, sim->ncx);
    sim->split_cell = (uint32_t)(cx * sim->ncy * sim->ncz);
}

struct blocks_job {
    ms_sim *sim;
    void (*fn)(ms_sim *sim, int b, void *ctx);
    void *ctx;
};

static void blocks_thread(void *ctx, unsigned t, unsigned n)
{
    struct blocks_job *job = ctx;
    for (unsigned b = t; b < MS_DEM_BLOCKS; b += n)
        job->fn(job->sim, (int)b, job->ctx);
}

void ms_dem_run_blocks(ms_sim *sim, void (*fn)(ms_sim *sim, int b, void *ctx), void *ctx)
{
    struct blocks_job job = {.sim = sim, .fn = fn, .ctx = ctx};
    if (ms_dem_split_threads(sim) > 1)
        ms_pool_run(sim->pool, blocks_thread, &job);
    else
        blocks_thread(&job, 0, 1);
}

/* A Gauss-Seidel pass over list[0 .. n - 1] (pair indices): project_in
 * of each pair (allowed 0), the arrays held in locals (the hot loop of the
 * stokes scheme); `move` moves the pairs overlapping, `gap` gives the
 * shares of pairs near contact, `listed` lists the beads moved (push),
 * `relist` lists the pairs above -ACTIVE_GAP into B->active (room for n
 * reserved). *worst and *touching as sweep_block's. Called with constant
 * flags: one loop per kind of pass. */
static inline __attribute__((always_inline)) void
sweep_list(ms_sim *sim, struct ms_dem_block *B, const uint32_t *restrict list, size_t n, int move,
           int gap, int listed, int relist, double *worst_out, size_t *touching_out)
{
    const struct proj_arrays a = proj_arrays_of(sim);
    const int32_t *restrict pa = sim->pa, *restrict pb = sim->pb;
    uint32_t *restrict act = relist ? B->active : NULL;
    size_t nact = 0, touching = 0;
    double worst = 0.0;
    for (size_t k = 0; k < n; k++) {
        size_t p = list[k], i = (size_t)pa[p], j = (size_t)pb[p];
        int did;
        double ov = project_in(&a, i, j, move, 0.0, gap, &did);
        if (listed && did) {
            push(sim, i);
            push(sim, j);
        }
        if (relist && ov > -ACTIVE_GAP)
            act[nact++] = (uint32_t)p;
        if (ov > 0.0) {
            worst = larger(worst, ov);
            touching++;
        }
    }
    if (relist)
        B->nactive = nact;
    *worst_out = worst;
    *touching_out = touching;
}

/* A sweep's pass over block b's pairs (MS_DEM_ACROSS: the pairs across);
 * see ms_dem_project_pairs. MS_PROJECT_START and MS_PROJECT_FIRST visit
 * the valid ones listed (by valid_lists) and list those near contact, the
 * first without listing the moved beads. */
static void sweep_block(ms_sim *sim, int b, void *ctx)
{
    int pass = *(const int *)ctx;
    struct ms_dem_block *B = &sim->blk[b];
    struct ms_dem_found *f = &B->found;
    double worst = 0.0;
    size_t touching = 0;
    if (pass == MS_PROJECT_ACTIVE) {
        sweep_list(sim, B, B->active, B->nactive, 1, 0, 1, 0, &worst, &touching);
    } else if (pass == MS_PROJECT_MEASURE) {
        sweep_list(sim, B, B->valid, B->nvalid, 0, 0, 0, 0, &worst, &touching);
    } else if (!list_reserve(&B->active, &B->cap_active, B->nvalid)) {
        B->nomem = 1;
        B->nactive = 0;
    } else if (pass == MS_PROJECT_START) {
        sweep_list(sim, B, B->valid, B->nvalid, 1, 1, 0, 1, &worst, &touching);
    } else {
        sweep_list(sim, B, B->valid, B->nvalid, 1, 1, 1, 1, &worst, &touching);
    }
    f->worst = worst;
    f->ncontacts = touching;
}

/* The valid pairs of the list (projectable this step) into the lists of
 * their blocks, each in pair order (one pass over the list; the first
 * sweep then visits each block's list as the later ones do). */
static void valid_lists(ms_sim *sim)
{
    for (int b = 0; b <= MS_DEM_ACROSS; b++)
        sim->blk[b].nvalid = 0;
    for (size_t p = 0; p < sim->npairs; p++) {
        if (!projectable(sim, p))
            continue;
        struct ms_dem_block *B = &sim->blk[pair_block(sim, p)];
        if (!list_add(&B->valid, &B->nvalid, &B->cap_valid, p))
            B->nomem = 1;
    }
}

double ms_dem_project_pairs(ms_sim *sim, int pass, size_t *touching)
{
    for (int b = 0; b <= MS_DEM_ACROSS; b++)
        sim->blk[b].nomem = 0;
    if (pass == MS_PROJECT_START) {
        ms_dem_blocks_split(sim);
        valid_lists(sim);
    }
    ms_dem_run_blocks(sim, sweep_block, &pass);
    sweep_block(sim, MS_DEM_ACROSS, &pass);
    double worst = 0.0;
    *touching = 0;
    for (int b = 0; b <= MS_DEM_ACROSS; b++) {
        if (sim->blk[b].nomem)
            return -1.0;
        worst = larger(worst, sim->blk[b].found.worst);
        *touching += sim->blk[b].found.ncontacts;
    }
    return worst;
}

/* Gate pairs are listed within this many contact distances at the start
 * of a substep (our choice: the sweeps move a bead by a share of its
 * overlaps, which a substep keeps below MS_STOKES_MAX_RELATIVE_STEP d). */
#define GATE_PAIR_REACH 1.5

static _Thread_local const ms_sim *gate_sort_sim; /* (qsort has no context argument; runs
                                                     of a campaign share the process) */

/* Gate beads by x, then by index. */
static int gate_by_x(const void *a, const void *b)
{
    int32_t i = *(const int32_t *)a, j = *(const int32_t *)b;
    double xi = gate_sort_sim->x[i], xj = gate_sort_sim->x[j];
    return xi < xj ? -1 : xi > xj ? 1 : (i > j) - (i < j);
}

int ms_dem_project_gate(ms_sim *sim, const int32_t *beads, size_t ng)
{
    /* the pairs: beads sorted by x, each against those after it within
     * the reach along x */
    int32_t *order = sim->gate_beads;
    if (order != beads)
        memcpy(order, beads, ng * sizeof *order);
    gate_sort_sim = sim;
    qsort(order, ng, sizeof *order, gate_by_x);
    double ws = sim->plan.strip_width_m, reach = GATE_PAIR_REACH * 2.0 * sim->rmax;
    size_t np = 0;
    for (size_t a = 0; a < ng; a++) {
        size_t i = (size_t)order[a];
        for (size_t b = a + 1; b < ng && sim->x[order[b]] - sim->x[i] < reach; b++) {
            size_t j = (size_t)order[b];
            double ex = sim->x[i] - sim->x[j], ez = sim->z[i] - sim->z[j];
            double ey = ms_dem_wrap_dy(sim->y[i] - sim->y[j], ws);
            double lim = GATE_PAIR_REACH * (sim->rad[i] + sim->rad[j]);
            if (ex * ex + ey * ey + ez * ez >= lim * lim)
                continue;
            if (np + 1 > sim->cap_gate_pairs) {
                size_t cap = sim->cap_gate_pairs ? 2 * sim->cap_gate_pairs : 1024;
                int32_t *g = realloc(sim->gate_pairs, 2 * cap * sizeof *g);
                if (!g)
                    return ms_error(MS_ERR_NOMEM, "DEM: out of memory for %zu gate pairs", cap);
                sim->gate_pairs = g;
                sim->cap_gate_pairs = cap;
            }
            sim->gate_pairs[2 * np] = (int32_t)i;
            sim->gate_pairs[2 * np + 1] = (int32_t)j;
            np++;
        }
    }
    /* Gauss-Seidel sweeps, as the step's (gate beads are free: half each) */
    for (int k = 0; k < MS_STOKES_SWEEPS; k++) {
        double worst = 0.0;
        for (size_t p = 0; p < np; p++) {
            double ov = project_beads(sim, (size_t)sim->gate_pairs[2 * p],
                                      (size_t)sim->gate_pairs[2 * p + 1], 1, 0.0, 0, NULL);
            if (ov > 0.0)
                worst = larger(worst, ov);
        }
        for (size_t a = 0; a < ng; a++)
            ms_dem_clamp_bead(sim, (size_t)order[a]);
        if (worst < MS_STOKES_OVERLAP_TOL)
            break;
    }
    return MS_OK;
}

/* Block b's forces (MS_DEM_ACROSS: the pairs across, which block 0 lists). */
static void force_block(ms_sim *sim, int b, void *ctx)
{
    (void)ctx;
    struct ms_dem_block *B = &sim->blk[b], *X = &sim->blk[MS_DEM_ACROSS];
    B->found = (struct ms_dem_found){.max_overlap = sim->max_overlap, .bad_a = -1, .bad_b = -1};
    if (b == MS_DEM_ACROSS) {
        for (size_t k = 0; k < B->nvalid; k++)
            pair_force(sim, &B->found, (size_t)sim->pa[B->valid[k]], (size_t)sim->pb[B->valid[k]]);
        return;
    }
    B->nomem = 0;
    for (size_t p = 0; p < sim->npairs; p++) {
        size_t i = (size_t)sim->pa[p], j = (size_t)sim->pb[p];
        if (sim->ga[p] != sim->gen[i] || sim->gb[p] != sim->gen[j])
            continue; /* a bead of this pair has teleported since */
        if (sim->state[i] == MS_P_FROZEN && sim->state[j] == MS_P_FROZEN)
            continue;
        int pb = pair_block(sim, p);
        if (pb == b)
            pair_force(sim, &B->found, i, j);
        else if (b == 0 && pb == MS_DEM_ACROSS && !list_add(&X->valid, &X->nvalid, &X->cap_valid, p))
            B->nomem = 1;
    }
}

int ms_dem_contacts_pairs(ms_sim *sim)
{
    ms_dem_blocks_split(sim);
    sim->blk[MS_DEM_ACROSS].nvalid = 0;
    ms_dem_run_blocks(sim, force_block, NULL);
    if (sim->blk[0].nomem)
        return ms_error(MS_ERR_NOMEM, "DEM: out of memory for the contact pairs across blocks");
    force_block(sim, MS_DEM_ACROSS, NULL);
    /* merged in block order: the one-thread result */
    for (int b = 0; b <= MS_DEM_ACROSS; b++) {
        const struct ms_dem_found *f = &sim->blk[b].found;
        if (f->max_overlap > sim->max_overlap) {
            sim->max_overlap = f->max_overlap;
            sim->max_overlap_t = f->max_overlap_t;
            sim->max_overlap_x = f->max_overlap_x;
        }
        if (sim->bad_a < 0 && f->bad_a >= 0) {
            sim->bad_a = f->bad_a;
            sim->bad_b = f->bad_b;
        }
        sim->cap_due |= f->cap_due;
        sim->ncontacts += f->ncontacts;
    }
    return MS_OK;
}
