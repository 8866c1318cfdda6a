/* moldseg — the contact-throughput benchmark scene (include/moldseg/dem.h,
 * ms_bench_contact_run): the scene of tools/bench/lammps-contact.in and
 * liggghts-contact.in, run by moldseg's own periodic contact kernel.
 *
 * The kernel: beads reordered by cell (counting sort) at every rebuild, so
 * that neighbours are near in memory and the three cells of a row along x
 * are one range of beads; a half stencil (the own cell and 13 neighbours,
 * as 5 such ranges) with the periodic image of each neighbour cell as a
 * shift code stored with the pair (no minimum image in the force loop, no
 * division in binning and search, a branch-free candidate test); a Verlet
 * list with skin, rebuilt when a bead has moved half the skin since the
 * last build (the peers' `check yes`).
 * Velocity Verlet, F = k delta along the normal, no damping, no friction.
 *
 * Threads (1 or 2) give the same bytes: the pair search splits the cells
 * into one range per thread and joins the segments in cell order (the
 * list is the serial one), and the forces are always summed in two fixed
 * blocks of beads, each into its own buffer, added in block order -- one
 * thread computes both blocks one after the other.
 */
#include "moldseg/dem.h"

#include "common/clock.h"
#include "moldseg/error.h"

#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

void ms_bench_contact_default(struct ms_bench_contact_scene *s)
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

/* Force blocks: fixed, whatever the thread count (same bytes). */
#define NBLOCK 2
#define MAX_THREADS NBLOCK

struct segment {                  /* pairs found by one thread */
    uint32_t *pj;
    uint8_t *ps;
    size_t np, cap;
    size_t c_lo, c_hi, i_lo;      /* its cells, and its first bead */
    int rc;
};

struct kernel {
    size_t n, nc;                 /* beads; cells per side */
    unsigned threads;
    double box, inv_cs, cut2, c2, k, half_skin2;
    double *x, *y, *z, *vx, *vy, *vz, *x0, *y0, *z0, *tmp;
    double *f[NBLOCK][3];         /* force of each block of beads' pairs */
    size_t touching[NBLOCK];
    uint32_t *cell, *start, *count, *order;
    uint32_t *first;              /* [n + 1]: pairs of bead i are first[i] .. first[i + 1] */
    uint32_t *pj;                 /* the other bead */
    uint8_t *ps;                  /* its periodic image: shift code 0..26 */
    size_t npairs, cap_pairs;
    struct segment seg[MAX_THREADS];
    double shift[27][3];
    unsigned long rebuilds;
};

/* Run fn(K, t) for t = 0 .. threads - 1, on that many threads. */
static void parallel(struct kernel *K, void *(*fn)(void *), void *arg[MAX_THREADS])
{
    pthread_t th[MAX_THREADS];
    int started[MAX_THREADS] = {0};
    for (unsigned t = 1; t < K->threads; t++)
        started[t] = pthread_create(&th[t], NULL, fn, arg[t]) == 0;
    fn(arg[0]);
    for (unsigned t = 1; t < K->threads; t++) {
        if (started[t])
            pthread_join(th[t], NULL);
        else
            fn(arg[t]); /* no thread: do its share here */
    }
}

static void kernel_free(struct kernel *K)
{
    double *d[] = {K->x, K->y, K->z, K->vx, K->vy, K->vz, K->x0, K->y0, K->z0, K->tmp};
    for (size_t i = 0; i < sizeof d / sizeof d[0]; i++)
        free(d[i]);
    for (int b = 0; b < NBLOCK; b++)
        for (int a = 0; a < 3; a++)
            free(K->f[b][a]);
    for (int t = 0; t < MAX_THREADS; t++) {
        free(K->seg[t].pj);
        free(K->seg[t].ps);
    }
    free(K->cell);
    free(K->start);
    free(K->count);
    free(K->order);
    free(K->first);
    free(K->pj);
    free(K->ps);
}

static void permute(double *v, double *tmp, const uint32_t *order, size_t n)
{
    for (size_t i = 0; i < n; i++)
        tmp[i] = v[order[i]];
    memcpy(v, tmp, n * sizeof *v);
}

static size_t cell_axis(double v, double inv_cs, size_t nc)
{
    double c = v * inv_cs;
    size_t i = c > 0 ? (size_t)c : 0;
    return i >= nc ? nc - 1 : i;
}

/* Pair arrays of at least `cap` entries. */
static int grow_pairs(uint32_t **pj, uint8_t **ps, size_t *have, size_t cap)
{
    if (*have >= cap)
        return MS_OK;
    uint32_t *nj = realloc(*pj, cap * sizeof *nj);
    if (nj)
        *pj = nj;
    uint8_t *ns = realloc(*ps, cap);
    if (ns)
        *ps = ns;
    if (!nj || !ns)
        return MS_ERR_NOMEM;
    *have = cap;
    return MS_OK;
}

static int grow_segment(struct segment *g, size_t need)
{
    if (g->cap - g->np >= need)
        return MS_OK;
    return grow_pairs(&g->pj, &g->ps, &g->cap, 2 * g->cap + need);
}

struct search_arg {
    struct kernel *K;
    struct segment *g;
};

/* Pairs of the beads of cells c_lo .. c_hi - 1 into segment g. Beads are in
 * cell order, so the three cells of a row along x are one range of beads
 * (two where the row wraps around the box). Per cell, the half stencil is:
 * the own cell after bead i and the next cell along x; the row at dy = +1;
 * the three rows at dz = +1. first[i] is relative to the segment here. */
static void *search_cells(void *arg)
{
    struct kernel *K = ((struct search_arg *)arg)->K;
    struct segment *g = ((struct search_arg *)arg)->g;
    size_t nc = K->nc;
    const double *restrict X = K->x, *restrict Y = K->y, *restrict Z = K->z;
    double cut2 = K->cut2;
    g->np = 0;
    g->rc = MS_OK;
    for (size_t c = g->c_lo; c < g->c_hi; c++) {
        size_t cx = c % nc, cy = (c / nc) % nc, cz = c / (nc * nc);
        size_t lo[10], hi[10], nr = 0, span = 0;
        int code[10];
        for (int row = 0; row < 5; row++) {
            long dy = row == 0 ? 0 : (row == 1 ? 1 : row - 3), dz = row < 2 ? 0 : 1;
            long iy = (long)cy + dy, iz = (long)cz + dz;
            int sy = iy >= (long)nc ? 1 : (iy < 0 ? -1 : 0), sz = iz >= (long)nc ? 1 : 0;
            iy -= sy * (long)nc;
            iz -= sz * (long)nc;
            size_t base = ((size_t)iz * nc + (size_t)iy) * nc;
            long x0 = row == 0 ? (long)cx : (long)cx - 1, x1 = (long)cx + 1;
            for (long ix = x0; ix <= x1;) { /* split the x range where it wraps */
                int sx = ix >= (long)nc ? 1 : (ix < 0 ? -1 : 0);
                long jx = ix - sx * (long)nc, kx = ix;
                while (kx + 1 <= x1 && (kx + 1 >= (long)nc ? 1 : (kx + 1 < 0 ? -1 : 0)) == sx)
                    kx++;
                lo[nr] = K->start[base + (size_t)jx];
                hi[nr] = K->start[base + (size_t)(jx + (kx - ix)) + 1];
                code[nr] = (sx + 1) * 9 + (sy + 1) * 3 + (sz + 1);
                span += hi[nr] - lo[nr];
                nr++;
                ix = kx + 1;
            }
        }
        for (size_t i = K->start[c]; i < K->start[c + 1]; i++) {
            if (grow_segment(g, span)) {
                g->rc = MS_ERR_NOMEM;
                return NULL;
            }
            uint32_t *restrict pj = g->pj;
            uint8_t *restrict ps = g->ps;
            size_t np = g->np;
            K->first[i] = (uint32_t)np;
            for (size_t q = 0; q < nr; q++) {
                const double *sh = K->shift[code[q]];
                size_t j0 = (q == 0) ? i + 1 : lo[q]; /* the own cell: after bead i */
                double sx = X[i] - sh[0], sy = Y[i] - sh[1], sz = Z[i] - sh[2];
                uint8_t cq = (uint8_t)code[q];
                for (size_t j = j0; j < hi[q]; j++) {
                    double dx = sx - X[j], dy = sy - Y[j], dz = sz - Z[j];
                    /* written always, kept when within the cut-off */
                    pj[np] = (uint32_t)j;
                    ps[np] = cq;
                    np += dx * dx + dy * dy + dz * dz < cut2;
                }
            }
            g->np = np;
        }
    }
    return NULL;
}

/* Wrap into the box, sort by cell, build the half list. */
static int rebuild(struct kernel *K)
{
    size_t n = K->n, nc = K->nc, ncell = nc * nc * nc;
    double L = K->box;
    memset(K->count, 0, ncell * sizeof *K->count);
    for (size_t i = 0; i < n; i++) {
        double *p[3] = {&K->x[i], &K->y[i], &K->z[i]};
        for (int a = 0; a < 3; a++) {
            if (*p[a] >= L)
                *p[a] -= L;
            else if (*p[a] < 0.0)
                *p[a] += L;
        }
        uint32_t c = (uint32_t)((cell_axis(K->z[i], K->inv_cs, nc) * nc +
                                 cell_axis(K->y[i], K->inv_cs, nc)) * nc +
                                cell_axis(K->x[i], K->inv_cs, nc));
        K->cell[i] = c;
        K->count[c]++;
    }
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
    double *fields[] = {K->x, K->y, K->z, K->vx, K->vy, K->vz};
    for (size_t f = 0; f < 6; f++)
        permute(fields[f], K->tmp, K->order, n);
    memcpy(K->x0, K->x, n * sizeof *K->x);
    memcpy(K->y0, K->y, n * sizeof *K->y);
    memcpy(K->z0, K->z, n * sizeof *K->z);

    /* cells split by bead count, one range per thread */
    struct search_arg sa[MAX_THREADS];
    void *args[MAX_THREADS] = {0};
    size_t c = 0;
    for (unsigned t = 0; t < K->threads; t++) {
        struct segment *g = &K->seg[t];
        g->c_lo = c;
        size_t target = n * (t + 1) / K->threads;
        while (c < ncell && (t + 1 == K->threads || K->start[c] < target))
            c++;
        g->c_hi = t + 1 == K->threads ? ncell : c;
        g->i_lo = K->start[g->c_lo];
        sa[t].K = K;
        sa[t].g = g;
        args[t] = &sa[t];
    }
    parallel(K, search_cells, args);
    size_t total = 0;
    for (unsigned t = 0; t < K->threads; t++) {
        if (K->seg[t].rc)
            return ms_error(MS_ERR_NOMEM, "bench: out of memory for pairs");
        total += K->seg[t].np;
    }
    if (grow_pairs(&K->pj, &K->ps, &K->cap_pairs, total))
        return ms_error(MS_ERR_NOMEM, "bench: out of memory for pairs");
    size_t base = 0;
    for (unsigned t = 0; t < K->threads; t++) {
        struct segment *g = &K->seg[t];
        memcpy(K->pj + base, g->pj, g->np * sizeof *g->pj);
        memcpy(K->ps + base, g->ps, g->np);
        size_t i_hi = K->start[g->c_hi];
        for (size_t i = g->i_lo; i < i_hi; i++)
            K->first[i] += (uint32_t)base;
        base += g->np;
    }
    K->first[n] = (uint32_t)base;
    K->npairs = base;
    K->rebuilds++;
    return MS_OK;
}

struct block_arg {
    struct kernel *K;
    int b0, b1;                   /* blocks this thread computes */
};

/* Forces of the pairs of the beads of block b into the block's buffer. */
static void block_forces(struct kernel *K, int b)
{
    size_t n = K->n, lo = n * (size_t)b / NBLOCK, hi = n * (size_t)(b + 1) / NBLOCK, touching = 0;
    double c2 = K->c2, c = sqrt(c2), k = K->k;
    const double *restrict X = K->x, *restrict Y = K->y, *restrict Z = K->z;
    double *restrict FX = K->f[b][0], *restrict FY = K->f[b][1], *restrict FZ = K->f[b][2];
    const uint32_t *restrict first = K->first, *restrict pj = K->pj;
    const uint8_t *restrict ps = K->ps;
    memset(FX, 0, n * sizeof *FX);
    memset(FY, 0, n * sizeof *FY);
    memset(FZ, 0, n * sizeof *FZ);
    for (size_t i = lo; i < hi; i++) {
        double xi = X[i], yi = Y[i], zi = Z[i], fxi = 0.0, fyi = 0.0, fzi = 0.0;
        for (uint32_t p = first[i]; p < first[i + 1]; p++) {
            uint32_t j = pj[p];
            const double *sh = K->shift[ps[p]];
            double dx = xi - (X[j] + sh[0]), dy = yi - (Y[j] + sh[1]), dz = zi - (Z[j] + sh[2]);
            double r2 = dx * dx + dy * dy + dz * dz;
            if (r2 >= c2)
                continue;
            double r = sqrt(r2), f = k * (c - r) / r;
            fxi += f * dx;
            fyi += f * dy;
            fzi += f * dz;
            FX[j] -= f * dx;
            FY[j] -= f * dy;
            FZ[j] -= f * dz;
            touching++;
        }
        FX[i] += fxi;
        FY[i] += fyi;
        FZ[i] += fzi;
    }
    K->touching[b] = touching;
}

static void *forces_thread(void *arg)
{
    struct block_arg *a = arg;
    for (int b = a->b0; b < a->b1; b++)
        block_forces(a->K, b);
    return NULL;
}

/* Forces of the pair list; returns the pairs in contact. */
static size_t forces(struct kernel *K)
{
    struct block_arg ba[MAX_THREADS];
    void *args[MAX_THREADS] = {0};
    for (unsigned t = 0; t < K->threads; t++) {
        ba[t].K = K;
        ba[t].b0 = (int)(NBLOCK * t / K->threads);
        ba[t].b1 = (int)(NBLOCK * (t + 1) / K->threads);
        args[t] = &ba[t];
    }
    parallel(K, forces_thread, args);
    size_t touching = 0;
    for (int b = 0; b < NBLOCK; b++)
        touching += K->touching[b];
    return touching;
}

static double kinetic(const struct kernel *K, double m)
{
    double s = 0.0;
    for (size_t i = 0; i < K->n; i++)
        s += K->vx[i] * K->vx[i] + K->vy[i] * K->vy[i] + K->vz[i] * K->vz[i];
    return 0.5 * m * s;
}

struct move_arg {
    struct kernel *K;
    size_t lo, hi;
    double kick, dt, moved2;
};

/* Kick (both blocks' forces, in block order) and drift; the largest
 * displacement since the last build. */
static void *move_thread(void *arg)
{
    struct move_arg *a = arg;
    struct kernel *K = a->K;
    double kick = a->kick, dt = a->dt, moved2 = 0.0;
    double *restrict X = K->x, *restrict Y = K->y, *restrict Z = K->z;
    double *restrict VX = K->vx, *restrict VY = K->vy, *restrict VZ = K->vz;
    const double *restrict F0 = K->f[0][0], *restrict F1 = K->f[0][1], *restrict F2 = K->f[0][2];
    const double *restrict G0 = K->f[1][0], *restrict G1 = K->f[1][1], *restrict G2 = K->f[1][2];
    const double *restrict X0 = K->x0, *restrict Y0 = K->y0, *restrict Z0 = K->z0;
    for (size_t i = a->lo; i < a->hi; i++) {
        VX[i] += kick * (F0[i] + G0[i]);
        VY[i] += kick * (F1[i] + G1[i]);
        VZ[i] += kick * (F2[i] + G2[i]);
        if (dt > 0.0) {
            X[i] += dt * VX[i];
            Y[i] += dt * VY[i];
            Z[i] += dt * VZ[i];
            double ex = X[i] - X0[i], ey = Y[i] - Y0[i], ez = Z[i] - Z0[i];
            double e2 = ex * ex + ey * ey + ez * ez;
            moved2 = e2 > moved2 ? e2 : moved2;
        }
    }
    a->moved2 = moved2;
    return NULL;
}

/* Kick by `kick` and drift by dt (0: kick only); the largest displacement^2. */
static double move(struct kernel *K, double kick, double dt)
{
    struct move_arg ma[MAX_THREADS];
    void *args[MAX_THREADS] = {0};
    for (unsigned t = 0; t < K->threads; t++) {
        ma[t] = (struct move_arg){.K = K, .lo = K->n * t / K->threads,
                                  .hi = K->n * (t + 1) / K->threads, .kick = kick, .dt = dt};
        args[t] = &ma[t];
    }
    parallel(K, move_thread, args);
    double m2 = 0.0;
    for (unsigned t = 0; t < K->threads; t++)
        m2 = ma[t].moved2 > m2 ? ma[t].moved2 : m2;
    return m2;
}

int ms_bench_contact_run(const struct ms_bench_contact_scene *s, struct ms_bench_contact_result *r)
{
    memset(r, 0, sizeof *r);
    struct kernel K;
    memset(&K, 0, sizeof K);
    size_t side = (size_t)floor(s->box_m / s->lattice_m + 1e-9);
    size_t n = side * side * side;
    double cut = s->diameter_m + s->skin_m;
    if (n == 0 || s->box_m < 3.0 * cut || !(s->time_step_s > 0) || !(s->stiffness_N_m > 0) ||
        s->threads < 1 || s->threads > MAX_THREADS)
        return ms_error(MS_ERR_INPUT, "bench: the scene needs beads, a box of at least three "
                                      "cut-offs, a step, a stiffness and 1 to %d threads",
                        MAX_THREADS);
    K.n = n;
    K.threads = s->threads;
    K.nc = (size_t)floor(s->box_m / cut);
    K.box = s->box_m;
    K.inv_cs = (double)K.nc / s->box_m;
    K.cut2 = cut * cut;
    K.c2 = s->diameter_m * s->diameter_m;
    K.k = s->stiffness_N_m;
    K.half_skin2 = 0.25 * s->skin_m * s->skin_m;
    for (int c = 0; c < 27; c++) {
        K.shift[c][0] = (double)(c / 9 - 1) * s->box_m;
        K.shift[c][1] = (double)((c / 3) % 3 - 1) * s->box_m;
        K.shift[c][2] = (double)(c % 3 - 1) * s->box_m;
    }
    size_t ncell = K.nc * K.nc * K.nc;
    int ok = 1;
    double **d[] = {&K.x, &K.y, &K.z, &K.vx, &K.vy, &K.vz, &K.x0, &K.y0, &K.z0, &K.tmp};
    for (size_t i = 0; i < sizeof d / sizeof d[0]; i++)
        ok &= (*d[i] = malloc(n * sizeof **d[i])) != NULL;
    for (int b = 0; b < NBLOCK; b++)
        for (int a = 0; a < 3; a++)
            ok &= (K.f[b][a] = malloc(n * sizeof(double))) != NULL;
    ok &= (K.cell = malloc(n * sizeof *K.cell)) != NULL;
    ok &= (K.order = malloc(n * sizeof *K.order)) != NULL;
    ok &= (K.first = malloc((n + 1) * sizeof *K.first)) != NULL;
    ok &= (K.start = malloc((ncell + 1) * sizeof *K.start)) != NULL;
    ok &= (K.count = malloc(ncell * sizeof *K.count)) != NULL;
    if (!ok) {
        kernel_free(&K);
        return ms_error(MS_ERR_NOMEM, "bench: out of memory for %zu beads", n);
    }
    /* create_atoms order: x fastest, then y, then z */
    for (size_t iz = 0, i = 0; iz < side; iz++)
        for (size_t iy = 0; iy < side; iy++)
            for (size_t ix = 0; ix < side; ix++, i++) {
                K.x[i] = (double)ix * s->lattice_m;
                K.y[i] = (double)iy * s->lattice_m;
                K.z[i] = (double)iz * s->lattice_m;
            }
    struct ranmars rm;
    ranmars_init(&rm, s->seed);
    double *v[3] = {K.vx, K.vy, K.vz};
    for (int a = 0; a < 3; a++)
        for (size_t i = 0; i < n; i++)
            v[a][i] = -1.0 + 2.0 * ranmars_uniform(&rm);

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
            if (step % s->thermo_every == 0 && r->n_thermo < MS_BENCH_THERMO_MAX) {
                r->thermo_step[r->n_thermo] = step;
                r->thermo_ke_J[r->n_thermo] = kinetic(&K, m);
                r->thermo_contacts[r->n_thermo] = 2.0 * (double)touching / (double)n;
                r->n_thermo++;
            }
        }
        if (step == s->steps)
            break;
        double t0 = ms_now_s();
        double moved2 = move(&K, synced ? hdm : 2.0 * hdm, dt);
        if (moved2 > K.half_skin2)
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
    /* what the kernel holds per bead: 16 double arrays, 4 of uint32_t, the
     * pair list and the segments it was joined from */
    size_t seg = 0;
    for (int t = 0; t < MAX_THREADS; t++)
        seg += K.seg[t].cap * (sizeof(uint32_t) + 1);
    r->bytes_per_bead = (double)((10 + 3 * NBLOCK) * sizeof(double) + 4 * sizeof(uint32_t)) +
                        (double)(K.cap_pairs * (sizeof(uint32_t) + 1) + seg +
                                 (2 * ncell + 1) * sizeof(uint32_t)) /
                            (double)n;
    kernel_free(&K);
    return rc;
}
