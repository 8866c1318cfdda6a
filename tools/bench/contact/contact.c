/* bench_contact — the contact-throughput benchmark scene (contact.h,
 * bench_contact_run): the scene of tools/bench/lammps-contact.in and
 * liggghts-contact.in, run by a periodic contact kernel of its own (not
 * the simulator's: libmoldseg never runs this code).
 *
 * The kernel:
 * - positions, velocities and forces as {x, y, z} records (one cache line
 *   for a bead's three components);
 * - beads reordered by cell (counting sort) at every build, so that
 *   neighbours are near in memory and the three cells of a row along x are
 *   one range of beads;
 * - a half stencil (the own cell and 13 neighbours, as 5 such ranges,
 *   more where a row wraps around the box) scanned in place in the
 *   build's positions as three arrays, each range's periodic image taken
 *   off bead i; the image is a shift code stored in the high bits of the
 *   pair entry (no minimum image in the force loop, no division in
 *   binning and search, a branch-free candidate test, eight candidates at
 *   a time with AVX-512 where the processor has it: scan_avx512);
 * - forces in chunks of pairs: the pairs in contact are listed without
 *   branches, then only those get a root and a division;
 * - a Verlet list with skin, rebuilt when the two largest displacements
 *   since the last build add up to more than the skin (no pair's distance
 *   can have changed by more than that; the peers' `check yes` rebuilds
 *   at half the skin for one bead).
 * Velocity Verlet, F = k delta along the normal, no damping, no friction.
 *
 * Threads (1 or 2) give the same bytes: the beads are in two fixed blocks
 * of whole cells; each block has its own pair list, found and summed in
 * pair order, its forces on its own beads go straight to them and those
 * on the other block's beads into the block's halo buffer, added after
 * both blocks in block order. One thread does both blocks one after the
 * other, two do one each; the binning, the reordering and the moves are
 * split by bead and write only their own beads.
 */
#include "contact.h"

#include "moldseg/dem.h"
#include "moldseg/error.h"

#include "common/clock.h"
#include "common/cpu.h"
#include "common/pool.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

void bench_contact_default(struct bench_contact_scene *s)
{
    /* tools/bench/lammps-contact.in */
    s->lattice_m = 0.000105;
    s->box_m = 0.00504;
    s->diameter_m = 0.000075;
    s->density_kg_m3 = 2600.0;
    s->stiffness_N_m = 11.0;
    s->time_step_s = 2.16e-6;
    s->skin_m = 0.0000375;
    s->steps = 2000;
    s->thermo_every = 500;
    s->seed = 15485863;
    s->threads = 1;
    s->simd = 1;
}

/* Marsaglia's generator as LAMMPS has it (RanMars): the peers draw the
 * velocities with it, `variable rx atom random(-1, 1, seed)`; the first
 * atom-style random() creates one stream that the later ones share, and
 * `velocity set` evaluates vx of every atom, then vy, then vz. */
struct ranmars {
    double u[98], c, cd, cm;
    int i97, j97;
};

static double ranmars_uniform(struct ranmars *r)
{
    double uni = r->u[r->i97] - r->u[r->j97];
    if (uni < 0.0)
        uni += 1.0;
    r->u[r->i97] = uni;
    if (--r->i97 == 0)
        r->i97 = 97;
    if (--r->j97 == 0)
        r->j97 = 97;
    r->c -= r->cd;
    if (r->c < 0.0)
        r->c += r->cm;
    uni -= r->c;
    if (uni < 0.0)
        uni += 1.0;
    return uni;
}

static void ranmars_init(struct ranmars *r, int seed)
{
    int ij = (seed - 1) / 30082, kl = (seed - 1) - 30082 * ij;
    int i = (ij / 177) % 177 + 2, j = ij % 177 + 2, k = (kl / 169) % 178 + 1, l = kl % 169;
    for (int ii = 1; ii <= 97; ii++) {
        double s = 0.0, t = 0.5;
        for (int jj = 1; jj <= 24; jj++) {
            int m = ((i * j) % 179) * k % 179;
            i = j;
            j = k;
            k = m;
            l = (53 * l + 1) % 169;
            if ((l * m) % 64 >= 32)
                s += t;
            t *= 0.5;
        }
        r->u[ii] = s;
    }
    r->c = 362436.0 / 16777216.0;
    r->cd = 7654321.0 / 16777216.0;
    r->cm = 16777213.0 / 16777216.0;
    r->i97 = 97;
    r->j97 = 33;
    ranmars_uniform(r);
}

/* Blocks of beads: fixed, whatever the thread count (same bytes). The
 * pair search and the forces are done per block: block b holds the beads
 * of a range of whole cells (split near n b / NBLOCK) and its pairs; one
 * thread does both blocks one after the other, two do one each. */
#define NBLOCK 2
#define MAX_THREADS NBLOCK

/* A pair entry: the other bead's index in the low bits, the periodic image
 * of its cell (shift code 0..26) above them. */
#define CODE_SHIFT 27
#define INDEX_MASK ((UINT32_C(1) << CODE_SHIFT) - 1)

struct vec3 {
    double x, y, z;
};

/* A range of beads of the half stencil (cells next to each other along
 * x) and its periodic image. */
struct range {
    size_t lo, hi;
    uint32_t code;                /* shift code, in the entry's high bits */
    const struct vec3 *sh;
};

/* A block's record is written on its own thread (the pair count, the
 * halo) while the kernel's record is read on both: each block on cache
 * lines of its own (our choice of 64 bytes, the line of current x86 and
 * arm64 cores). Sharing a line made the pair search of two threads up to
 * 1.8x slower, depending on where the stack put the kernel (measured
 * 2026-12-21: 2.6 s against 4.6 s for the same 544 searches). */
#define LINE 64

struct block {
    _Alignas(LINE) uint32_t *pi, *pj; /* the pairs of the block's beads: bead, other entry */
    size_t np, cap;
    size_t c_lo, c_hi, i_lo, i_hi; /* its cells, and its beads */
    /* forces on beads outside the block: beads h_lo .. h_hi - 1, added to
     * the forces after both blocks are done (block order) */
    struct vec3 *h;
    size_t h_lo, h_hi, h_cap;
    size_t touching;
    int rc;
};

struct kernel;
struct range;
typedef size_t scan_fn(const struct kernel *K, const struct range *rg, size_t nr, uint32_t i,
                       uint32_t *restrict pi, uint32_t *restrict pj, size_t np);

struct kernel {
    size_t n, nc;                 /* beads; cells per side */
    scan_fn *scan;                /* the candidate scan (pick_scan) */
    unsigned threads;
    ms_pool *pool;                /* NULL: one thread */
    double box, inv_cs, cut2, c2, k, skin;
    struct vec3 *p, *v;           /* positions, velocities */
    struct vec3 *tmp;             /* the next p, sorted at a build */
    double *x, *y, *z;            /* the positions of the build, as arrays (the search's) */
    struct vec3 *f;               /* forces; zero between a kick and the next forces */
    uint32_t *cell, *start, *count, *order;
    struct block blk[NBLOCK];
    struct vec3 shift[27];
    unsigned long rebuilds;
};

struct parallel_call {
    void *(*fn)(void *);
    void **arg;
};

static void parallel_one(void *ctx, unsigned t, unsigned n)
{
    struct parallel_call *pc = ctx;
    (void)n;
    pc->fn(pc->arg[t]);
}

/* Run fn(arg[t]) for t = 0 .. threads - 1, on the kernel's threads. */
static void parallel(struct kernel *K, void *(*fn)(void *), void *arg[MAX_THREADS])
{
    struct parallel_call pc = {fn, arg};
    if (K->pool)
        ms_pool_run(K->pool, parallel_one, &pc);
    else
        for (unsigned t = 0; t < K->threads; t++)
            fn(arg[t]);
}

/* fn(args[b]) for every block: one after the other on one thread, one
 * block a thread on NBLOCK threads. */
static void run_blocks(struct kernel *K, void *(*fn)(void *), void *args[NBLOCK][2])
{
    if (K->threads == 1) {
        for (int b = 0; b < NBLOCK; b++)
            fn(args[b]);
        return;
    }
    void *pa[MAX_THREADS];
    for (int b = 0; b < NBLOCK; b++)
        pa[b] = args[b];
    parallel(K, fn, pa);
}

static void kernel_free(struct kernel *K)
{
    if (K->pool)
        ms_pool_free(K->pool);
    free(K->p);
    free(K->v);
    free(K->tmp);
    free(K->x);
    free(K->y);
    free(K->z);
    free(K->f);
    for (int b = 0; b < NBLOCK; b++) {
        free(K->blk[b].pi);
        free(K->blk[b].pj);
        free(K->blk[b].h);
    }
    free(K->cell);
    free(K->start);
    free(K->count);
    free(K->order);
}

static size_t cell_axis(double v, double inv_cs, size_t nc)
{
    double c = v * inv_cs;
    size_t i = c > 0 ? (size_t)c : 0;
    return i >= nc ? nc - 1 : i;
}

/* Room for `need` more pairs in block g, which holds np. */
static int grow_block(struct block *g, size_t np, size_t need)
{
    if (g->cap - np >= need)
        return MS_OK;
    size_t cap = 2 * g->cap + need;
    uint32_t *ni = realloc(g->pi, cap * sizeof *ni);
    if (ni)
        g->pi = ni;
    uint32_t *nj = realloc(g->pj, cap * sizeof *nj);
    if (nj)
        g->pj = nj;
    if (!ni || !nj)
        return MS_ERR_NOMEM;
    g->cap = cap;
    return MS_OK;
}

/* The pairs of bead i at (xi, yi, zi) of cell c with the beads of c's
 * half stencil, the ranges rg[0 .. nr - 1] (rg[0] starts with the own
 * cell: its beads after i), within the squared cut-off cut2 of the
 * beads' positions x, y, z (the sorted order, as arrays), appended at np
 * (room for every candidate and SCAN_SPARE more: a candidate is written
 * before it is counted); the new np. A range's image is taken off bead i
 * (xi - shift - x_j; no image: xi - x_j). Both versions give the same
 * pairs in the same order: the same squared distance, (dx dx + dy dy) +
 * dz dz without fused multiply-adds, compared with the same <. */
#define SCAN_SPARE 8

static size_t scan_plain(const struct kernel *K, const struct range *rg, size_t nr, uint32_t i,
                         uint32_t *restrict pi, uint32_t *restrict pj, size_t np)
{
    const double *restrict px = K->x, *restrict py = K->y, *restrict pz = K->z;
    double cut2 = K->cut2;
    for (size_t r = 0; r < nr; r++) {
        double xi = px[i] - rg[r].sh->x, yi = py[i] - rg[r].sh->y, zi = pz[i] - rg[r].sh->z;
        uint32_t code = rg[r].code;
        for (size_t j = r == 0 ? i + 1 : rg[r].lo; j < rg[r].hi; j++) {
            double dx = xi - px[j], dy = yi - py[j], dz = zi - pz[j];
            pi[np] = i; /* written always, kept when within the cut-off */
            pj[np] = (uint32_t)j | code;
            np += dx * dx + dy * dy + dz * dz < cut2;
        }
    }
    return np;
}

#ifdef MS_CPU_X86_VECTORS
#include <immintrin.h>

/* scan_plain eight candidates at a time (AVX-512F and VL): the eight
 * squared distances in one vector, the mask of those within the cut-off,
 * their entries packed to the front of a register and stored whole (up to
 * 8 entries past the last pair: SCAN_SPARE). The packing is in a register
 * (not a compressing store to memory, which some cores run slowly). */
__attribute__((target("avx512f,avx512vl"))) static size_t
scan_avx512(const struct kernel *K, const struct range *rg, size_t nr, uint32_t i,
            uint32_t *restrict pi, uint32_t *restrict pj, size_t np)
{
    const double *px = K->x, *py = K->y, *pz = K->z;
    const __m512d C = _mm512_set1_pd(K->cut2);
    const __m256i I = _mm256_set1_epi32((int)i);
    const __m256i step = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    for (size_t r = 0; r < nr; r++) {
        const __m512d X = _mm512_set1_pd(px[i] - rg[r].sh->x);
        const __m512d Y = _mm512_set1_pd(py[i] - rg[r].sh->y);
        const __m512d Z = _mm512_set1_pd(pz[i] - rg[r].sh->z);
        size_t hi = rg[r].hi;
        for (size_t j = r == 0 ? i + 1 : rg[r].lo; j < hi; j += 8) {
            size_t left = hi - j;
            __mmask8 in = left >= 8 ? (__mmask8)0xff : (__mmask8)((1u << left) - 1u);
            __m512d dx = _mm512_sub_pd(X, _mm512_maskz_loadu_pd(in, px + j));
            __m512d dy = _mm512_sub_pd(Y, _mm512_maskz_loadu_pd(in, py + j));
            __m512d dz = _mm512_sub_pd(Z, _mm512_maskz_loadu_pd(in, pz + j));
            __m512d d2 = _mm512_add_pd(
                _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
            __mmask8 hit = _mm512_mask_cmp_pd_mask(in, d2, C, _CMP_LT_OQ);
            __m256i w = _mm256_add_epi32(_mm256_set1_epi32((int)((uint32_t)j | rg[r].code)), step);
            _mm256_storeu_si256((__m256i *)(void *)(pj + np), _mm256_maskz_compress_epi32(hit, w));
            _mm256_storeu_si256((__m256i *)(void *)(pi + np), I);
            np += (size_t)__builtin_popcount((unsigned)hit);
        }
    }
    return np;
}
#endif

/* The candidate scan this machine runs: scan_avx512 where the processor
 * has AVX-512F and VL and the scene allows it, else scan_plain. */
static scan_fn *pick_scan(int simd)
{
    return MS_CPU_PICK(simd, scan_avx512, scan_plain);
}

/* Pairs of the beads of block g's cells. Beads are in cell order, so the
 * three cells of a row along x are one range of beads (two where the row
 * wraps around the box). Per cell, the half stencil is: the own cell
 * after bead i and the next cell along x; the row at dy = +1; the three
 * rows at dz = +1. The cell coordinates are carried along (no division). */
static void *search_block(void *arg)
{
    struct block *g = ((void **)arg)[1];
    struct kernel *K = ((void **)arg)[0];
    size_t nc = K->nc;
    const uint32_t *start = K->start;
    size_t np = 0; /* g->np when done */
    g->rc = MS_OK;
    size_t cx = g->c_lo % nc, cy = (g->c_lo / nc) % nc, cz = g->c_lo / (nc * nc);
    for (size_t c = g->c_lo; c < g->c_hi; c++) {
        size_t i0 = start[c], i1 = start[c + 1];
        if (i0 == i1)
            goto next; /* an empty cell */
        struct range rg[10];
        size_t nr = 0, span = 0;
        for (int row = 0; row < 5; row++) {
            long dy = row == 0 ? 0 : (row == 1 ? 1 : row - 3), dz = row < 2 ? 0 : 1;
            long iy = (long)cy + dy, iz = (long)cz + dz;
            int sy = iy >= (long)nc ? 1 : (iy < 0 ? -1 : 0), sz = iz >= (long)nc ? 1 : 0;
            iy -= sy * (long)nc;
            iz -= sz * (long)nc;
            size_t base = ((size_t)iz * nc + (size_t)iy) * nc;
            long x0 = row == 0 ? (long)cx : (long)cx - 1, x1 = (long)cx + 1;
            if (x0 >= 0 && x1 < (long)nc) { /* the row does not wrap along x */
                int code = 9 + (sy + 1) * 3 + (sz + 1);
                rg[nr].lo = start[base + (size_t)x0];
                rg[nr].hi = start[base + (size_t)x1 + 1];
                rg[nr].code = (uint32_t)code << CODE_SHIFT;
                rg[nr].sh = &K->shift[code];
                span += rg[nr].hi - rg[nr].lo;
                nr++;
                continue;
            }
            for (long ix = x0; ix <= x1;) { /* split the x range where it wraps */
                int sx = ix >= (long)nc ? 1 : (ix < 0 ? -1 : 0);
                long jx = ix - sx * (long)nc, kx = ix;
                while (kx + 1 <= x1 && (kx + 1 >= (long)nc ? 1 : (kx + 1 < 0 ? -1 : 0)) == sx)
                    kx++;
                int code = (sx + 1) * 9 + (sy + 1) * 3 + (sz + 1);
                rg[nr].lo = start[base + (size_t)jx];
                rg[nr].hi = start[base + (size_t)(jx + (kx - ix)) + 1];
                rg[nr].code = (uint32_t)code << CODE_SHIFT;
                rg[nr].sh = &K->shift[code];
                span += rg[nr].hi - rg[nr].lo;
                nr++;
                ix = kx + 1;
            }
        }
        if (grow_block(g, np, span * (i1 - i0) + SCAN_SPARE)) {
            g->np = np;
            g->rc = MS_ERR_NOMEM;
            return NULL;
        }
        for (size_t i = i0; i < i1; i++)
            np = K->scan(K, rg, nr, (uint32_t)i, g->pi, g->pj, np);
    next:
        if (++cx == nc) {
            cx = 0;
            if (++cy == nc) {
                cy = 0;
                cz++;
            }
        }
    }
    g->np = np;
    /* the beads outside the block that its pairs reach */
    size_t lo = SIZE_MAX, hi = 0;
    for (size_t q = 0; q < g->np; q++) {
        size_t j = g->pj[q] & INDEX_MASK;
        if (j < g->i_lo || j >= g->i_hi) {
            lo = j < lo ? j : lo;
            hi = j + 1 > hi ? j + 1 : hi;
        }
    }
    g->h_lo = lo == SIZE_MAX ? 0 : lo;
    g->h_hi = lo == SIZE_MAX ? 0 : hi;
    if (g->h_hi - g->h_lo > g->h_cap) {
        struct vec3 *h = realloc(g->h, (g->h_hi - g->h_lo) * sizeof *h);
        if (!h) {
            g->rc = MS_ERR_NOMEM;
            return NULL;
        }
        g->h = h;
        g->h_cap = g->h_hi - g->h_lo;
    }
    return NULL;
}

struct bead_share {
    struct kernel *K;
    size_t lo, hi;
};

/* Beads lo .. hi - 1 wrapped into the box, and their cells. */
static void *bin_share(void *arg)
{
    struct bead_share *a = arg;
    struct kernel *K = a->K;
    size_t nc = K->nc;
    double L = K->box;
    for (size_t i = a->lo; i < a->hi; i++) {
        double *p[3] = {&K->p[i].x, &K->p[i].y, &K->p[i].z};
        for (int q = 0; q < 3; q++) {
            if (*p[q] >= L)
                *p[q] -= L;
            else if (*p[q] < 0.0)
                *p[q] += L;
        }
        K->cell[i] = (uint32_t)((cell_axis(K->p[i].z, K->inv_cs, nc) * nc +
                                 cell_axis(K->p[i].y, K->inv_cs, nc)) * nc +
                                cell_axis(K->p[i].x, K->inv_cs, nc));
    }
    return NULL;
}

/* Sorted beads lo .. hi - 1: positions into tmp, velocities into f (the
 * forces are zero at a build: the kick took them). */
static void *permute_share(void *arg)
{
    struct bead_share *a = arg;
    struct kernel *K = a->K;
    const uint32_t *order = K->order;
    for (size_t k = a->lo; k < a->hi; k++) {
        K->tmp[k] = K->p[order[k]];
        K->f[k] = K->v[order[k]];
    }
    return NULL;
}

/* The positions of this build as three arrays (the search's, and the
 * reference of the displacements), and the forces zero, for beads lo ..
 * hi - 1. */
static void *reference_share(void *arg)
{
    struct bead_share *a = arg;
    struct kernel *K = a->K;
    memset(K->f + a->lo, 0, (a->hi - a->lo) * sizeof *K->f);
    for (size_t i = a->lo; i < a->hi; i++) {
        K->x[i] = K->p[i].x;
        K->y[i] = K->p[i].y;
        K->z[i] = K->p[i].z;
    }
    return NULL;
}

/* fn over the beads, split evenly over the threads. */
static void over_beads(struct kernel *K, void *(*fn)(void *))
{
    struct bead_share sh[MAX_THREADS];
    void *args[MAX_THREADS];
    for (unsigned t = 0; t < K->threads; t++) {
        sh[t] = (struct bead_share){K, K->n * t / K->threads, K->n * (t + 1) / K->threads};
        args[t] = &sh[t];
    }
    parallel(K, fn, args);
}

/* Wrap into the box, sort by cell, build the half list of each block. */
static int rebuild(struct kernel *K)
{
    size_t n = K->n, ncell = K->nc * K->nc * K->nc;
    over_beads(K, bin_share);
    memset(K->count, 0, ncell * sizeof *K->count);
    for (size_t i = 0; i < n; i++)
        K->count[K->cell[i]]++;
    uint32_t acc = 0;
    for (size_t c = 0; c < ncell; c++) {
        K->start[c] = acc;
        acc += K->count[c];
    }
    K->start[ncell] = acc;
    for (size_t c = 0; c < ncell; c++)
        K->count[c] = K->start[c];
    for (size_t i = 0; i < n; i++)
        K->order[K->count[K->cell[i]]++] = (uint32_t)i;
    over_beads(K, permute_share);
    struct vec3 *t = K->p; /* p <- tmp <- (old p), v <- f <- (old v), zeroed */
    K->p = K->tmp;
    K->tmp = t;
    t = K->v;
    K->v = K->f;
    K->f = t;
    over_beads(K, reference_share);

    /* blocks of whole cells, split by bead count */
    void *args[NBLOCK][2];
    size_t c = 0;
    for (int b = 0; b < NBLOCK; b++) {
        struct block *g = &K->blk[b];
        g->c_lo = c;
        size_t target = n * (size_t)(b + 1) / NBLOCK;
        while (c < ncell && (b + 1 == NBLOCK || K->start[c] < target))
            c++;
        g->c_hi = b + 1 == NBLOCK ? ncell : c;
        g->i_lo = K->start[g->c_lo];
        g->i_hi = K->start[g->c_hi];
        args[b][0] = K;
        args[b][1] = g;
    }
    run_blocks(K, search_block, args);
    for (int b = 0; b < NBLOCK; b++)
        if (K->blk[b].rc)
            return ms_error(MS_ERR_NOMEM, "out of memory for pairs");
    K->rebuilds++;
    return MS_OK;
}

/* Pairs looked at together: those in contact among them are listed
 * (without branches), then their forces are added (our choice: 4 KiB of
 * stack). */
#define CHUNK 1024

/* Forces of the pairs of block g, in pair order: on its own beads into f,
 * on the others into its h. */
static void *block_forces(void *arg)
{
    struct block *g = ((void **)arg)[1];
    struct kernel *K = ((void **)arg)[0];
    size_t lo = g->i_lo, own = g->i_hi - g->i_lo, hlo = g->h_lo, touching = 0;
    double c2 = K->c2, c = sqrt(c2), k = K->k;
    const struct vec3 *restrict P = K->p, *restrict S = K->shift;
    struct vec3 *restrict F = K->f, *restrict H = g->h;
    const uint32_t *restrict pi = g->pi, *restrict pj = g->pj;
    if (g->h_hi > hlo)
        memset(H, 0, (g->h_hi - hlo) * sizeof *H);
    uint32_t hit[CHUNK];
    for (size_t q0 = 0; q0 < g->np; q0 += CHUNK) {
        size_t q1 = q0 + CHUNK < g->np ? q0 + CHUNK : g->np, nh = 0;
        for (size_t q = q0; q < q1; q++) {
            size_t i = pi[q], j = pj[q] & INDEX_MASK;
            const struct vec3 *sh = &S[pj[q] >> CODE_SHIFT];
            double dx = P[i].x - (P[j].x + sh->x), dy = P[i].y - (P[j].y + sh->y),
                   dz = P[i].z - (P[j].z + sh->z);
            hit[nh] = (uint32_t)q;
            nh += dx * dx + dy * dy + dz * dz < c2;
        }
        for (size_t h = 0; h < nh; h++) {
            size_t q = hit[h], i = pi[q], j = pj[q] & INDEX_MASK;
            const struct vec3 *sh = &S[pj[q] >> CODE_SHIFT];
            double dx = P[i].x - (P[j].x + sh->x), dy = P[i].y - (P[j].y + sh->y),
                   dz = P[i].z - (P[j].z + sh->z);
            double r = sqrt(dx * dx + dy * dy + dz * dz), f = k * (c - r) / r;
            F[i].x += f * dx;
            F[i].y += f * dy;
            F[i].z += f * dz;
            struct vec3 *fj = j - lo < own ? &F[j] : &H[j - hlo];
            fj->x -= f * dx;
            fj->y -= f * dy;
            fj->z -= f * dz;
        }
        touching += nh;
    }
    g->touching = touching;
    return NULL;
}

/* Forces of the pair list; returns the pairs in contact. */
static size_t forces(struct kernel *K)
{
    void *args[NBLOCK][2];
    for (int b = 0; b < NBLOCK; b++) {
        args[b][0] = K;
        args[b][1] = &K->blk[b];
    }
    run_blocks(K, block_forces, args);
    size_t touching = 0;
    for (int b = 0; b < NBLOCK; b++) { /* block order */
        struct block *g = &K->blk[b];
        for (size_t j = g->h_lo; j < g->h_hi; j++) {
            K->f[j].x += g->h[j - g->h_lo].x;
            K->f[j].y += g->h[j - g->h_lo].y;
            K->f[j].z += g->h[j - g->h_lo].z;
        }
        touching += g->touching;
    }
    return touching;
}

static double kinetic(const struct kernel *K, double m)
{
    double s = 0.0;
    for (size_t i = 0; i < K->n; i++)
        s += K->v[i].x * K->v[i].x + K->v[i].y * K->v[i].y + K->v[i].z * K->v[i].z;
    return 0.5 * m * s;
}

struct move_arg {
    struct kernel *K;
    size_t lo, hi;
    double kick, dt;
    double m1, m2;                /* the two largest squared displacements */
};

/* Kick; with dt > 0 also drift, zero the forces for the next step and find
 * the two largest displacements since the last build. */
static void *move_thread(void *arg)
{
    struct move_arg *a = arg;
    struct kernel *K = a->K;
    double kick = a->kick, dt = a->dt, m1 = 0.0, m2 = 0.0;
    struct vec3 *restrict P = K->p, *restrict V = K->v, *restrict F = K->f;
    const double *restrict X0 = K->x, *restrict Y0 = K->y, *restrict Z0 = K->z;
    if (dt == 0.0) {
        for (size_t i = a->lo; i < a->hi; i++) {
            V[i].x += kick * F[i].x;
            V[i].y += kick * F[i].y;
            V[i].z += kick * F[i].z;
        }
    } else {
        for (size_t i = a->lo; i < a->hi; i++) {
            V[i].x += kick * F[i].x;
            V[i].y += kick * F[i].y;
            V[i].z += kick * F[i].z;
            F[i].x = F[i].y = F[i].z = 0.0;
            P[i].x += dt * V[i].x;
            P[i].y += dt * V[i].y;
            P[i].z += dt * V[i].z;
            double ex = P[i].x - X0[i], ey = P[i].y - Y0[i], ez = P[i].z - Z0[i];
            double e2 = ex * ex + ey * ey + ez * ez;
            if (e2 > m2) {
                m2 = e2 > m1 ? m1 : e2;
                m1 = e2 > m1 ? e2 : m1;
            }
        }
    }
    a->m1 = m1;
    a->m2 = m2;
    return NULL;
}

/* Kick by `kick` and drift by dt (0: kick only); 1 when two beads may have
 * come closer by the skin since the last build: the sum of the two largest
 * displacements above it (any pair's distance changed by at most that). */
static int move(struct kernel *K, double kick, double dt)
{
    struct move_arg ma[MAX_THREADS];
    void *args[MAX_THREADS] = {0};
    for (unsigned t = 0; t < K->threads; t++) {
        ma[t] = (struct move_arg){.K = K, .lo = K->n * t / K->threads,
                                  .hi = K->n * (t + 1) / K->threads, .kick = kick, .dt = dt};
        args[t] = &ma[t];
    }
    parallel(K, move_thread, args);
    double m1 = 0.0, m2 = 0.0;
    for (unsigned t = 0; t < K->threads; t++) {
        double e[2] = {ma[t].m1, ma[t].m2};
        for (int q = 0; q < 2; q++) {
            if (e[q] > m2) {
                m2 = e[q] > m1 ? m1 : e[q];
                m1 = e[q] > m1 ? e[q] : m1;
            }
        }
    }
    return sqrt(m1) + sqrt(m2) > K->skin;
}

int bench_contact_run(const struct bench_contact_scene *s, struct bench_contact_result *r)
{
    memset(r, 0, sizeof *r);
    struct kernel K;
    memset(&K, 0, sizeof K);
    size_t side = (size_t)floor(s->box_m / s->lattice_m + 1e-9);
    size_t n = side * side * side;
    double cut = s->diameter_m + s->skin_m;
    if (n == 0 || n > INDEX_MASK || s->box_m < 3.0 * cut || !(s->time_step_s > 0) ||
        !(s->stiffness_N_m > 0) || !(s->skin_m > 0) || s->threads < 1 ||
        s->threads > MAX_THREADS)
        return ms_error(MS_ERR_INPUT, "the scene needs beads (at most %lu), a box of at "
                                      "least three cut-offs, a step, a stiffness, a skin and 1 "
                                      "to %d threads",
                        (unsigned long)INDEX_MASK, MAX_THREADS);
    K.n = n;
    K.threads = s->threads;
    K.nc = (size_t)floor(s->box_m / cut);
    K.box = s->box_m;
    K.inv_cs = (double)K.nc / s->box_m;
    K.cut2 = cut * cut;
    K.c2 = s->diameter_m * s->diameter_m;
    K.k = s->stiffness_N_m;
    K.skin = s->skin_m;
    K.scan = pick_scan(s->simd);
    r->simd = K.scan != scan_plain;
    for (int c = 0; c < 27; c++) {
        K.shift[c].x = (double)(c / 9 - 1) * s->box_m;
        K.shift[c].y = (double)((c / 3) % 3 - 1) * s->box_m;
        K.shift[c].z = (double)(c % 3 - 1) * s->box_m;
    }
    size_t ncell = K.nc * K.nc * K.nc;
    int ok = 1;
    struct vec3 **d[] = {&K.p, &K.v, &K.tmp};
    for (size_t i = 0; i < sizeof d / sizeof d[0]; i++)
        ok &= (*d[i] = malloc(n * sizeof **d[i])) != NULL;
    ok &= (K.f = calloc(n, sizeof *K.f)) != NULL;
    double **xyz[] = {&K.x, &K.y, &K.z};
    for (size_t i = 0; i < 3; i++)
        ok &= (*xyz[i] = malloc(n * sizeof **xyz[i])) != NULL;
    ok &= (K.cell = malloc(n * sizeof *K.cell)) != NULL;
    ok &= (K.order = malloc(n * sizeof *K.order)) != NULL;
    ok &= (K.start = malloc((ncell + 1) * sizeof *K.start)) != NULL;
    ok &= (K.count = malloc(ncell * sizeof *K.count)) != NULL;
    if (!ok) {
        kernel_free(&K);
        return ms_error(MS_ERR_NOMEM, "out of memory for %zu beads", n);
    }
    if (K.threads > 1) {
        int prc = ms_pool_create(K.threads, &K.pool);
        if (prc) {
            kernel_free(&K);
            return prc;
        }
    }
    /* create_atoms order: x fastest, then y, then z */
    for (size_t iz = 0, i = 0; iz < side; iz++)
        for (size_t iy = 0; iy < side; iy++)
            for (size_t ix = 0; ix < side; ix++, i++) {
                K.p[i].x = (double)ix * s->lattice_m;
                K.p[i].y = (double)iy * s->lattice_m;
                K.p[i].z = (double)iz * s->lattice_m;
            }
    struct ranmars rm;
    ranmars_init(&rm, s->seed);
    for (size_t i = 0; i < n; i++)
        K.v[i].x = -1.0 + 2.0 * ranmars_uniform(&rm);
    for (size_t i = 0; i < n; i++)
        K.v[i].y = -1.0 + 2.0 * ranmars_uniform(&rm);
    for (size_t i = 0; i < n; i++)
        K.v[i].z = -1.0 + 2.0 * ranmars_uniform(&rm);

    double m = s->density_kg_m3 * ms_sphere_volume_m3(0.5 * s->diameter_m);
    double dt = s->time_step_s, hdm = 0.5 * dt / m;
    int rc = rebuild(&K);
    size_t touching = rc ? 0 : forces(&K);
    /* Velocity Verlet; the second half-kick of a step and the first of the
     * next are one kick, except where the thermo output needs the
     * velocities at the full step. */
    int synced = 1; /* v is at the full step */
    for (unsigned long step = 0; !rc && step <= s->steps; step++) {
        if (step % s->thermo_every == 0 || step == s->steps) {
            if (!synced)
                (void)move(&K, hdm, 0.0);
            synced = 1;
            if (step % s->thermo_every == 0 && r->n_thermo < BENCH_CONTACT_THERMO_MAX) {
                r->thermo_step[r->n_thermo] = step;
                r->thermo_ke_J[r->n_thermo] = kinetic(&K, m);
                r->thermo_contacts[r->n_thermo] = 2.0 * (double)touching / (double)n;
                r->n_thermo++;
            }
        }
        if (step == s->steps)
            break;
        double t0 = ms_now_s();
        if (move(&K, synced ? hdm : 2.0 * hdm, dt))
            rc = rebuild(&K);
        if (!rc)
            touching = forces(&K);
        synced = 0;
        r->seconds += ms_now_s() - t0;
    }
    r->n = n;
    r->steps = s->steps;
    r->threads = s->threads;
    r->rebuilds = K.rebuilds;
    r->particle_steps_per_s = r->seconds > 0 ? (double)n * (double)s->steps / r->seconds : 0.0;
    /* what the kernel holds per bead: 4 vector arrays, 3 of double, 2 of
     * uint32_t, the blocks' pairs and halos, and two uint32_t per cell */
    size_t blocks = 0;
    for (int b = 0; b < NBLOCK; b++)
        blocks += K.blk[b].cap * 2 * sizeof(uint32_t) + K.blk[b].h_cap * sizeof(struct vec3);
    r->bytes_per_bead =
        (double)(4 * sizeof(struct vec3) + 3 * sizeof(double) + 2 * sizeof(uint32_t)) +
                        (double)(blocks + (2 * ncell + 1) * sizeof(uint32_t)) / (double)n;
    kernel_free(&K);
    return rc;
}
