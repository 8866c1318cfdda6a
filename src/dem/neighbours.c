/* moldseg — neighbours of the beads: a cell list of reference positions
 * and a Verlet pair list with skin, and the blocks of a step's pair visits.
 * Cells are at least 2 r_max + skin wide; the list is rebuilt when a bead
 * has moved skin/2; a bead that jumps (gate exit, fountain) gets new pairs
 * at once and its old ones die with a generation bump. Across the periodic
 * strip there are at least three cells, or one when the strip is too
 * narrow for three (then the stencil has no y neighbours: the one cell is
 * its own neighbour through the minimum image). */
#include "dem/sim_private.h"

#include "common/cpu.h"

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

/* 1 when bead j overlaps a sphere of radius r at (x, y, z) (j where the
 * moves' pass in bead order sees it, sim->moves_before). */
static int touches(const ms_sim *sim, size_t j, double x, double y, double z, double r)
{
    /* in the moves' pass in bead order, a bead after the one moving is
     * where it was before the step */
    int before = j > sim->moves_before;
    const double *bx = before ? sim->xo : sim->x, *by = before ? sim->yo : sim->y;
    const double *bz = before ? sim->zo : sim->z;
    double ex = bx[j] - x, ez = bz[j] - z;
    double ey = ms_dem_wrap_dy(by[j] - y, sim->plan.strip_width_m);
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
 * cx + 1 only); the counts are zero between rebuilds.
 *
 * On the run's threads, two shares at most, in four passes:
 * - sort_cells: share t of the beads (lo .. hi - 1, in bead order) gets
 *   its cells and reference positions, counted into its own counts
 *   (cell_count for share 0, share_count[1] for share 1);
 * - sort_sums: the cells c0 .. c1 - 1 cut into SORT_BLOCKS blocks, share
 *   t of the blocks summed (both shares' counts);
 * - sort_place: the blocks cut where the beads are halved (their sums),
 *   each share writes the starts of its blocks' cells and places their
 *   beads, scanning every bead from the last: its cells' ranges are its
 *   own part of `sorted`, and a cell's beads go in descending index from
 *   its start whoever places them;
 * - sort_chains: share t of the sorted beads, the chains, ranks and
 *   candidate slots; then each share's counts back to zero, by the
 *   thread that counted them (the lines of a count array stay in one
 *   core's cache).
 * The order does not depend on the split (one thread runs the same
 * passes whole). The placing was on one thread until 2026-12-25
 * (docs/performance.md): it and the starts took about 4 % of a
 * two-thread run's wall time on an 8 mm strip. */
#define SORT_BLOCKS 128

struct sort_job {
    ms_sim *sim;
    size_t cxmin[2], cxmax[2];
    size_t c0, c1;                    /* the cells given a start */
    uint32_t bsum[SORT_BLOCKS];       /* beads in block j's cells (sort_sums) */
    uint32_t boff[SORT_BLOCKS + 1];   /* the start of block j's first cell */
    size_t cut[3];                    /* share t of the placing: blocks cut[t] .. cut[t + 1] - 1 */
};

static uint32_t *share_counts(ms_sim *sim, unsigned t)
{
    return t == 0 ? sim->cell_count : sim->share_count[t];
}

/* The first cell of block j of the cells c0 .. c1 - 1. */
static inline size_t sort_block_cell(const struct sort_job *job, size_t j)
{
    return job->c0 + (job->c1 - job->c0) * j / SORT_BLOCKS;
}

/* Share t: the beads' cells and the reference positions; their counts. */
static void sort_cells(void *ctx, unsigned t, unsigned n)
{
    struct sort_job *job = ctx;
    ms_sim *sim = job->sim;
    size_t lo, hi, ny = sim->ncy, nz = sim->ncz;
    if (!ms_dem_share_of_two(sim->n, t, n, &lo, &hi))
        return;
    size_t col = ny * nz, cxmin = sim->ncx, cxmax = 0;
    double xlo = -sim->plan.gate_length_m, zlo = -0.5 * sim->plan.thickness_m;
    uint32_t *count = share_counts(sim, t);
    for (size_t i = lo; i < hi; i++) {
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
    job->cxmin[t] = cxmin;
    job->cxmax[t] = cxmax;
}

/* Share t of the blocks: their sums of both shares' counts. */
static void sort_sums(void *ctx, unsigned t, unsigned n)
{
    struct sort_job *job = ctx;
    ms_sim *sim = job->sim;
    size_t jlo, jhi;
    if (!ms_dem_share_of_two(SORT_BLOCKS, t, n, &jlo, &jhi))
        return;
    const uint32_t *count = sim->cell_count, *count1 = n > 1 ? sim->share_count[1] : NULL;
    for (size_t j = jlo; j < jhi; j++) {
        uint32_t sum = 0;
        size_t ce = sort_block_cell(job, j + 1);
        for (size_t c = sort_block_cell(job, j); c < ce; c++)
            sum += count[c] + (count1 ? count1[c] : 0);
        job->bsum[j] = sum;
    }
}

/* Share t of the placing: the starts of its blocks' cells, then their
 * beads into their ranges, from the last bead down, each at its cell's
 * start, which then moves on (so that after the placing start[c] is the
 * start of cell c + 1, and the starts are moved back by one cell). */
static void sort_place(void *ctx, unsigned t, unsigned n)
{
    struct sort_job *job = ctx;
    ms_sim *sim = job->sim;
    if (t >= 2 || job->cut[t] == job->cut[t + 1])
        return;
    uint32_t *start = sim->cell_start;
    const uint32_t *count = sim->cell_count, *count1 = n > 1 ? sim->share_count[1] : NULL;
    size_t clo = sort_block_cell(job, job->cut[t]), chi = sort_block_cell(job, job->cut[t + 1]);
    if (clo >= chi) /* (blocks without cells: fewer cells than blocks) */
        return;
    uint32_t first = job->boff[job->cut[t]], sum = first;
    if (count1)
        for (size_t c = clo; c < chi; c++) {
            start[c] = sum;
            sum += count[c] + count1[c];
        }
    else
        for (size_t c = clo; c < chi; c++) {
            start[c] = sum;
            sum += count[c];
        }
    const uint32_t *cell = sim->cell;
    int32_t *sorted = sim->sorted;
    size_t span = chi - clo;
    for (size_t i = sim->n; i-- > 0;) {
        size_t c = cell[i];
        if (c - clo < span) /* (unsigned: c in clo .. chi - 1) */
            sorted[start[c]++] = (int32_t)i;
    }
    for (size_t c = chi - 1; c > clo; c--)
        start[c] = start[c - 1];
    start[clo] = first;
}

/* Share t of the sorted beads: the chains, ranks and candidate slots;
 * then share t's counts back to zero (each share's beads, as sort_cells
 * counted them). */
static void sort_chains(void *ctx, unsigned t, unsigned n)
{
    struct sort_job *job = ctx;
    ms_sim *sim = job->sim;
    const uint32_t *start = sim->cell_start;
    size_t lo = sim->n * t / n, hi = sim->n * (t + 1) / n;
    for (size_t k = lo; k < hi; k++) {
        size_t i = (size_t)sim->sorted[k], c = sim->cell[i];
        if (k == start[c]) { /* the cell's first: its head */
            sim->stamp[c] = sim->epoch;
            sim->head[c] = (int32_t)i;
        }
        sim->next[i] = k + 1 < start[c + 1] ? sim->sorted[k + 1] : -1;
        sim->rank[i] = (uint32_t)k;
        sim->cand_x[k] = sim->x0[i];
        sim->cand_y[k] = sim->y0[i];
        sim->cand_z[k] = sim->z0[i];
        sim->cand_r[k] = sim->rad[i];
        sim->cand_i[k] = (int32_t)i;
        sim->cand_frozen[k] = sim->state[i] == MS_P_FROZEN;
    }
    if (ms_dem_share_of_two(sim->n, t, n, &lo, &hi)) {
        uint32_t *count = share_counts(sim, t);
        for (size_t i = lo; i < hi; i++)
            count[sim->cell[i]] = 0;
    }
}

static void cells_sort(ms_sim *sim)
{
    size_t n = sim->n, col = sim->ncy * sim->ncz;
    struct sort_job job = {.sim = sim};
    unsigned nt = ms_dem_split_threads(sim), S = nt < 2 ? nt : 2;
    ms_dem_split_run(sim, sort_cells, &job);
    if (n == 0)
        return;
    size_t cxmin = sim->ncx, cxmax = 0;
    for (unsigned t = 0; t < S; t++) {
        cxmin = job.cxmin[t] < cxmin ? job.cxmin[t] : cxmin;
        cxmax = job.cxmax[t] > cxmax ? job.cxmax[t] : cxmax;
    }
    job.c0 = cxmin * col;
    job.c1 = (cxmax + 2 < sim->ncx ? cxmax + 2 : sim->ncx) * col;
    ms_dem_split_run(sim, sort_sums, &job);
    /* the blocks' starts, and the cut where the beads are halved */
    job.cut[0] = 0;
    job.cut[1] = job.cut[2] = SORT_BLOCKS;
    uint32_t sum = 0;
    for (size_t j = 0; j < SORT_BLOCKS; j++) {
        job.boff[j] = sum;
        if (S > 1 && job.cut[1] == SORT_BLOCKS && 2 * (size_t)sum >= n)
            job.cut[1] = j;
        sum += job.bsum[j];
    }
    job.boff[SORT_BLOCKS] = sum;
    sim->cell_start[job.c1] = sum;
    ms_dem_split_run(sim, sort_place, &job);
    ms_dem_split_run(sim, sort_chains, &job);
}

/* Rebuild cells and pairs from the current positions.
 *
 * The pairs of bead i (i ascending) are those with the beads after it in
 * its own cell's range (lower indices) and in the cell above it, (cx, cy,
 * cz + 1), and with the beads of the rest of the half stencil: the rows of
 * cells (cx + 1, cy - 1 .. cy + 1, cz - 1 .. cz + 1), then (cx, cy + 1,
 * cz - 1 .. cz + 1); the cells of a row are consecutive in the cell order,
 * so each row is one contiguous range of the sorted beads, and so are the
 * own cell's rest and the cell above it. */
/* Entries a scan may write past its last pair (into room the caller has). */
#define SCAN_SPARE 9

/* What the rebuild's scans read, taken from the run once per share (a
 * scan's stores may alias anything as far as the compiler knows: held in
 * locals, nothing is read from the run's record again after each). */
struct scan_view {
    const double *cx, *cy, *cz, *cr;  /* cand_* */
    const int32_t *ci;
    const uint32_t *cf;
    double ws, hw, skin;
    const uint32_t *start, *ccx, *ccy, *ccz, *cell, *rank, *gen;
    const double *x0, *y0, *z0, *rad;
    const unsigned char *state;
    size_t ncx, ny, nz, n;
};

static inline struct scan_view scan_view_of(const ms_sim *sim)
{
    double ws = sim->plan.strip_width_m;
    return (struct scan_view){
        sim->cand_x, sim->cand_y, sim->cand_z, sim->cand_r, sim->cand_i, sim->cand_frozen,
        ws, 0.5 * ws, sim->plan.skin_m, sim->cell_start, sim->ccx, sim->ccy, sim->ccz,
        sim->cell, sim->rank, sim->gen, sim->x0, sim->y0, sim->z0, sim->rad, sim->state,
        sim->ncx, sim->ncy, sim->ncz, sim->n};
}

typedef size_t scan_fn(const struct scan_view *v, size_t b, size_t e, int32_t *pb, size_t np,
                       double xi, double yi, double zi, double ri, unsigned fi);

/* The candidates of bead (xi, yi, zi, radius ri, frozen fi) among the
 * sorted beads b .. e - 1 (cand_*): pair_candidate's test, without
 * branches; each bead's index goes to pb[np] and np moves on where it
 * passes (pb has room for e - b + SCAN_SPARE more). Returns the new
 * np. */
static inline __attribute__((always_inline)) size_t
scan_plain(const struct scan_view *v, size_t b, size_t e, int32_t *pb, size_t np, double xi,
           double yi, double zi, double ri, unsigned fi)
{
    const double *restrict cx = v->cx, *restrict cy = v->cy, *restrict cz = v->cz,
                           *restrict cr = v->cr;
    const int32_t *restrict ci = v->ci;
    const uint32_t *restrict cf = v->cf;
    double ws = v->ws, skin = v->skin, hw = v->hw;
    for (; b < e; b++) {
        double ex = xi - cx[b], dy = yi - cy[b], ez = zi - cz[b];
        double ey = dy > hw ? dy - ws : dy;
        ey = dy < -hw ? dy + ws : ey; /* ms_dem_wrap_dy */
        double lim = ri + cr[b] + skin;
        unsigned hit = (ex * ex + ey * ey + ez * ez < lim * lim) & ~(fi & cf[b]);
        pb[np] = ci[b];
        np += hit & 1u;
    }
    return np;
}

#ifdef MS_CPU_X86_VECTORS
#include <immintrin.h>

/* scan_plain eight candidates at a time (AVX-512F and VL): the same
 * operations in the same order (no fused multiply-adds: -ffp-contract=off),
 * so the same pairs; those that pass are packed to the front of a register
 * and stored whole, up to 8 entries past the last pair (a compressing
 * store to memory is slow on some cores). A range of up to eight
 * candidates is one pass: no branch on its length to mispredict. */
__attribute__((target("avx512f,avx512vl"))) static inline __attribute__((always_inline)) size_t
scan_avx512(const struct scan_view *v, size_t b, size_t e, int32_t *pb, size_t np, double xi,
            double yi, double zi, double ri, unsigned fi)
{
    double ws = v->ws, hw = v->hw;
    const __m512d X = _mm512_set1_pd(xi), Y = _mm512_set1_pd(yi), Z = _mm512_set1_pd(zi);
    const __m512d R = _mm512_set1_pd(ri), S = _mm512_set1_pd(v->skin);
    const __m512d W = _mm512_set1_pd(ws), HW = _mm512_set1_pd(hw), NHW = _mm512_set1_pd(-hw);
    for (; b < e; b += 8) {
        size_t left = e - b;
        __mmask8 in = left >= 8 ? (__mmask8)0xff : (__mmask8)((1u << left) - 1u);
        __m512d ex = _mm512_sub_pd(X, _mm512_maskz_loadu_pd(in, v->cx + b));
        __m512d dy = _mm512_sub_pd(Y, _mm512_maskz_loadu_pd(in, v->cy + b));
        __m512d ez = _mm512_sub_pd(Z, _mm512_maskz_loadu_pd(in, v->cz + b));
        __m512d ey = _mm512_mask_sub_pd(dy, _mm512_cmp_pd_mask(dy, HW, _CMP_GT_OQ), dy, W);
        ey = _mm512_mask_add_pd(ey, _mm512_cmp_pd_mask(dy, NHW, _CMP_LT_OQ), dy, W);
        __m512d lim = _mm512_add_pd(_mm512_add_pd(R, _mm512_maskz_loadu_pd(in, v->cr + b)), S);
        __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(ex, ex), _mm512_mul_pd(ey, ey)),
                                   _mm512_mul_pd(ez, ez));
        __mmask8 hit = _mm512_mask_cmp_pd_mask(in, d2, _mm512_mul_pd(lim, lim), _CMP_LT_OQ);
        if (fi) { /* not two captured beads */
            __m256i f = _mm256_maskz_loadu_epi32(in, v->cf + b);
            hit &= (__mmask8)~_mm256_test_epi32_mask(f, f);
        }
        __m256i idx = _mm256_maskz_loadu_epi32(in, v->ci + b);
        _mm256_storeu_si256((__m256i *)(void *)(pb + np), _mm256_maskz_compress_epi32(hit, idx));
        np += (size_t)__builtin_popcount((unsigned)hit);
    }
    return np;
}
#endif

/* The pairs of bead i (after cells_sort) into pb[np ..] (room for n +
 * SCAN_SPARE more), and their pa, ga, gb; the new np. Made once per
 * scan (range_pairs_plain, range_pairs_avx512), the scan inlined into it. */
static inline __attribute__((always_inline)) size_t
bead_pairs_with(scan_fn *scan, const struct scan_view *v, size_t i, int32_t *restrict pa,
                int32_t *restrict pb, uint32_t *restrict ga, uint32_t *restrict gb, size_t np)
{
    const uint32_t *start = v->start;
    size_t ncx = v->ncx, ny = v->ny, nz = v->nz;
    size_t cx = v->ccx[i], cy = v->ccy[i], cz = v->ccz[i], c = v->cell[i];
    size_t zlo = cz == 0 ? 0 : cz - 1, zhi = (cz + 1 == nz ? cz : cz + 1) + 1;
    double xi = v->x0[i], yi = v->y0[i], zi = v->z0[i], ri = v->rad[i];
    unsigned fi = v->state[i] == MS_P_FROZEN;
    size_t first = np;
#define SCAN(lo, hi) np = scan(v, (lo), (hi), pb, np, xi, yi, zi, ri, fi)
    /* the own cell's beads after i and the cell above it (cx, cy, cz + 1),
     * next to each other in the cell order: one range */
    SCAN(v->rank[i] + 1, start[cz + 1 < nz ? c + 2 : c + 1]);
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
#undef SCAN
    uint32_t gi = v->gen[i];
    for (size_t p = first; p < np; p++) {
        pa[p] = (int32_t)i;
        ga[p] = gi;
        gb[p] = v->gen[pb[p]];
    }
    return np;
}

/* The pairs of beads lo .. hi - 1 (bead_pairs_with) appended to the four
 * arrays (*np pairs in them now, capacity *cap): room for each bead made
 * before it, *np + n + SCAN_SPARE (a bead has fewer than n
 * candidates, and a scan writes up to SCAN_SPARE entries past its
 * last pair). */
#define RANGE_PAIRS_BODY(scan)                                                                  \
    const struct scan_view v = scan_view_of(sim);                                               \
    size_t n_ = *np, cap_ = *cap;                                                               \
    int32_t *pa_ = *pa, *pb_ = *pb;                                                             \
    uint32_t *ga_ = *ga, *gb_ = *gb;                                                            \
    for (size_t i = lo; i < hi; i++) {                                                          \
        if (n_ + v.n + SCAN_SPARE > cap_) {                                                     \
            int rc = pairs_room(pa, pb, ga, gb, n_, cap, v.n + SCAN_SPARE);                     \
            *np = n_;                                                                           \
            if (rc)                                                                             \
                return rc;                                                                      \
            cap_ = *cap;                                                                        \
            pa_ = *pa, pb_ = *pb, ga_ = *ga, gb_ = *gb;                                         \
        }                                                                                       \
        n_ = bead_pairs_with(scan, &v, i, pa_, pb_, ga_, gb_, n_);                              \
    }                                                                                           \
    *np = n_;                                                                                   \
    return MS_OK

static int range_pairs_plain(const ms_sim *sim, size_t lo, size_t hi, int32_t **pa,
                             int32_t **pb, uint32_t **ga, uint32_t **gb, size_t *np, size_t *cap)
{
    RANGE_PAIRS_BODY(scan_plain);
}

#ifdef MS_CPU_X86_VECTORS
__attribute__((target("avx512f,avx512vl"))) static int
range_pairs_avx512(const ms_sim *sim, size_t lo, size_t hi, int32_t **pa, int32_t **pb,
                   uint32_t **ga, uint32_t **gb, size_t *np, size_t *cap)
{
    RANGE_PAIRS_BODY(scan_avx512);
}
#endif

ms_dem_pairs_fn *ms_dem_pick_pairs(int simd)
{
    return MS_CPU_PICK(simd, range_pairs_avx512, range_pairs_plain);
}

struct rebuild_job {
    ms_sim *sim;
    int rc[MS_SIM_MAX_WORKERS];
};

/* Share t of n: the pairs of beads n_beads t / n .. into the list itself
 * (share 0: the first pairs of the list) or pshare[t]. */
static void rebuild_share(void *ctx, unsigned t, unsigned n)
{
    struct rebuild_job *job = ctx;
    ms_sim *sim = job->sim;
    size_t lo = sim->n * t / n, hi = sim->n * (t + 1) / n;
    if (t == 0) {
        job->rc[t] = sim->range_pairs(sim, lo, hi, &sim->pa, &sim->pb, &sim->ga, &sim->gb,
                                 &sim->npairs, &sim->cap_pairs);
        return;
    }
    struct ms_dem_pair_share *sh = &sim->pshare[t];
    sh->np = 0;
    job->rc[t] = sim->range_pairs(sim, lo, hi, &sh->pa, &sh->pb, &sh->ga, &sh->gb, &sh->np, &sh->cap);
}

int ms_dem_pairs_rebuild(ms_sim *sim)
{
    sim->epoch++;
    cells_sort(sim);
    /* every sort_every rebuilds the bead arrays in the cell order just
     * made, and the cells anew for that order (the same cells, each
     * cell's beads renumbered) */
    unsigned every = sim->scene->sort_every;
    if (every && sim->rebuilds % every == 0 && sim->n > 1) {
        ms_dem_beads_permute(sim);
        cells_sort(sim);
    }
    sim->npairs = 0;
    sim->rebuild = 0;
    sim->rebuilds++;
    if (!sim->contacts)
        return MS_OK;
    size_t n = sim->n;
    unsigned nt = ms_dem_split_threads(sim);
    if (nt == 1)
        return sim->range_pairs(sim, 0, n, &sim->pa, &sim->pb, &sim->ga, &sim->gb, &sim->npairs,
                           &sim->cap_pairs);
    /* the shares' pairs joined in bead order: the list of one thread (the
     * first share's are in it already) */
    struct rebuild_job job = {.sim = sim};
    ms_pool_run(sim->pool, rebuild_share, &job);
    size_t total = 0;
    for (unsigned t = 0; t < nt; t++) {
        if (job.rc[t]) /* (the message was made on the share's thread) */
            return ms_error(job.rc[t], "DEM: out of memory for the contact pairs of %zu beads",
                            n);
        total += t == 0 ? sim->npairs : sim->pshare[t].np;
    }
    int rc = pairs_reserve(sim, total - sim->npairs);
    if (rc)
        return rc;
    for (unsigned t = 1; t < nt; t++) {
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
    const unsigned char *moved = sim->moved;
    size_t n = sim->n;
    for (size_t i = 0; i < n; i++) {
        /* (eight flags at a time past those none is set of: a step's
         * moved beads are a few of many) */
        uint64_t word;
        while (i + 8 <= n && (memcpy(&word, moved + i, 8), word == 0))
            i += 8;
        if (i >= n)
            break;
        if (!moved[i])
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

void ms_dem_blocks_split(ms_sim *sim)
{
    const struct ms_plan *p = &sim->plan;
    double lo = -p->gate_length_m, hi = fmin(ms_fields_front_x(sim->fields, sim->t), p->length_m);
    double xs = 0.5 * (lo + fmax(hi, lo));
    size_t cx = ms_dem_cell_axis_inv(xs, lo, sim->csx, sim->icsx, sim->ncx);
    sim->split_cell = (uint32_t)(cx * sim->ncy * sim->ncz);
}

void ms_dem_blocks_split_by_pairs(ms_sim *sim)
{
    if (sim->npairs == 0) {
        ms_dem_blocks_split(sim);
        return;
    }
    size_t col = sim->ncy * sim->ncz;
    uint32_t c = sim->cell[sim->pa[sim->npairs / 2]];
    sim->split_cell = (uint32_t)(c / col * col);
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
    ms_dem_split_run(sim, blocks_thread, &job);
}

