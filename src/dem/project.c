/* moldseg — the overlap projection of the stokes scheme (docs/method.md
 * "The stokes scheme"), and the method scheme's overlap cap, which moves
 * pairs with the same arithmetic (project_in, its one owner): after a
 * step's advection, Gauss-Seidel sweeps move overlapping pairs apart along
 * their normals and every free bead within its walls, the blocks of cell
 * columns at once on the run's threads and the pairs across after both, in
 * an order that does not depend on the thread count; the gate beads'
 * substeps find their own pairs. */
#include "dem/sim_private.h"

#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>


/* The stokes scheme's walls, in position: every free bead a radius (its
 * margin) inside the gate walls and inlet, the frozen surface (the mold
 * wall where there is none), the shoulder and the end wall, and a cavity
 * bead not back through the gate opening; y wrapped into the strip. */
/* fmax and fmin, inline, with the C library's results bit for bit (the
 * larger / smaller; of two equal values, ±0 included, the second; a NaN
 * argument gives the other argument). */
static inline double max2(double x, double y) { return x > y ? x : (y == y ? y : x); }
static inline double min2(double x, double y) { return x < y ? x : (y == y ? y : x); }

/* The z limit of bead i (m) for this step's sweeps: a radius inside the
 * gate walls, or inside the frozen surface (the mold wall where there is
 * none); neither changes during a step's sweeps. */
double ms_dem_zwall_of(const ms_sim *sim, size_t i)
{
    const struct ms_plan *p = &sim->plan;
    double r = ms_dem_margin(sim, i);
    if (sim->state[i] == MS_P_GATE)
        return 0.5 * p->gate_thickness_m - r;
    return max2(0.0, ms_frozen_surface_m(p->thickness_m, ms_dem_wall_frozen_m(sim, i)) - r);
}

/* zwall_of of beads lo .. hi - 1. */
static int zwall_range(ms_sim *sim, struct ms_dem_share *sh, const void *arg)
{
    (void)arg;
    for (size_t i = sh->lo; i < sh->hi; i++)
        sim->zwall[i] = ms_dem_zwall_of(sim, i);
    return MS_OK;
}

/* zwall_of of every bead, once a step. */
static void clamp_walls_prepare(ms_sim *sim)
{
    struct ms_dem_bead_job job;
    ms_dem_over_beads(sim, zwall_range, NULL, &job);
}

/* (sim_private.h; after clamp_walls_prepare for this step) */
void ms_dem_clamp_bead(ms_sim *sim, size_t i)
{
    const struct ms_plan *p = &sim->plan;
    double halfG = 0.5 * p->gate_thickness_m, ws = p->strip_width_m;
    double *x = sim->x, *y = sim->y, *zz = sim->z;
    if (sim->state[i] == MS_P_FROZEN)
        return;
    double r = sim->rad[i], z = zz[i], sgn = z < 0 ? -1.0 : 1.0, lim = sim->zwall[i];
    /* inside the strip (0 < y < ws: floor(y / ws) = 0) y stays */
    if (!(y[i] > 0.0 && y[i] < ws)) {
        y[i] -= ws * floor(y[i] / ws);
        if (y[i] >= ws)
            y[i] = 0.0;
    }
    if (fabs(z) > lim)
        zz[i] = sgn * lim;
    if (sim->state[i] == MS_P_GATE) {
        x[i] = max2(x[i], -p->gate_length_m + r);
        return;
    }
    if (x[i] < r && fabs(zz[i]) > halfG)
        x[i] = r;
    x[i] = min2(max2(x[i], 0.0), p->length_m - r);
}

/* Beads lo .. hi - 1 within the walls. */
static int clamp_range(ms_sim *sim, struct ms_dem_share *sh, const void *arg)
{
    (void)arg;
    for (size_t i = sh->lo; i < sh->hi; i++)
        ms_dem_clamp_bead(sim, i);
    return MS_OK;
}

/* Every bead within the walls (the first sweep of a step: the advection
 * moved them all). */
static void clamp_walls(ms_sim *sim)
{
    struct ms_dem_bead_job job;
    ms_dem_over_beads(sim, clamp_range, NULL, &job);
}

/* The beads of block b the last sweep moved within the walls: the others
 * are within them since the sweep before (ms_dem_clamp_bead leaves them as
 * they are). */
static void clamp_block(ms_sim *sim, int b, void *ctx)
{
    (void)ctx;
    struct ms_dem_block *B = &sim->blk[b];
    for (size_t k = 0; k < B->npushed; k++) {
        size_t i = (size_t)B->pushed[k];
        sim->push_mark[i] = 0;
        ms_dem_clamp_bead(sim, i);
    }
    B->npushed = 0;
}

static void clamp_pushed(ms_sim *sim)
{
    ms_dem_run_blocks(sim, clamp_block, NULL);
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
 * 0: touching), the move times `relax` (1: to that distance exactly;
 * MS_STOKES_OVER_RELAXATION in the stokes sweeps: past it by relax - 1
 * times the overlap); returns the overlap / contact distance before the move
 * (> 0: touching); for a pair apart that share (<= 0) only with `gap` and
 * when it is above -ACTIVE_GAP, else some value <= -ACTIVE_GAP (gap) or 0
 * (no gap); *moved (may be NULL) whether it moved. */
static inline __attribute__((always_inline)) double
project_in(const struct proj_arrays *a, size_t i, size_t j, int move, double allowed,
           double relax, int gap, int *moved)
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
        /* unequal beads share the move as their Stokes mobilities, 1 / r:
         * bead i takes r_j / (r_i + r_j) of it (equal beads half, the same
         * number as always) */
        int fi = a->state[i] == MS_P_FROZEN, fj = a->state[j] == MS_P_FROZEN;
        double ri = a->rad[i], rj = a->rad[j];
        double wi = fi ? 0.0 : (fj ? 1.0 : (ri == rj ? 0.5 : rj / (ri + rj)));
        double wj = 1.0 - wi, g = relax * (lim - dist) / dist;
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
                                   double relax, int gap, int *moved)
{
    struct proj_arrays a = proj_arrays_of(sim);
    return project_in(&a, i, j, move, allowed, relax, gap, moved);
}

/* project_beads for pair p of the list, to the distance exactly (the cap). */
static inline double project_pair(ms_sim *sim, size_t p, int move, double allowed, int gap,
                                  int *moved)
{
    return project_beads(sim, (size_t)sim->pa[p], (size_t)sim->pb[p], move, allowed, 1.0, gap,
                         moved);
}

static int projectable(const ms_sim *sim, size_t p);

/* Sweeps of the cap: a chain of beads held against the flow needs a few
 * (our choice; what is left over shows in the next step's overlap). */
#define CAP_SWEEPS 4

/* 1 when project_in would move beads i and j to the cap `allowed`: its
 * own test, in its own arithmetic (touching, and the centres closer than
 * (1 - allowed) c). */
static inline int over_cap(const struct proj_arrays *a, size_t i, size_t j, double allowed)
{
    double ex = a->x[i] - a->x[j];
    double ey = ms_dem_wrap_dy(a->y[i] - a->y[j], a->ws);
    double ez = a->z[i] - a->z[j];
    double r2 = ex * ex + ey * ey + ez * ez, c = a->rad[i] + a->rad[j];
    return r2 < c * c && r2 != 0.0 && sqrt(r2) < (1.0 - allowed) * c;
}

struct cap_check {
    ms_sim *sim;
    double cap;
    int found[2];                 /* share t holds a pair over the cap */
};

/* Share t (of two at most) of the pair list: is any valid pair over the
 * cap? (Reads only.) */
static void cap_check_share(void *ctx, unsigned t, unsigned n)
{
    struct cap_check *c = ctx;
    ms_sim *sim = c->sim;
    size_t lo, hi;
    if (!ms_dem_share_of_two(sim->npairs, t, n, &lo, &hi))
        return;
    const struct proj_arrays a = proj_arrays_of(sim);
    int found = 0;
    for (size_t p = lo; p < hi && !found; p++)
        found = projectable(sim, p) && over_cap(&a, (size_t)sim->pa[p], (size_t)sim->pb[p], c->cap);
    c->found[t] = found;
}

/* The cap's sweeps are Gauss-Seidel over the list, in list order, on one
 * thread. Most steps that call it find no pair over the cap, and a sweep
 * that moves nothing leaves every bead as it is: the threads look for one
 * first (reading only), and the sweeps run only where there is one. The
 * same bytes as the sweeps alone. */
void ms_dem_cap_overlaps(ms_sim *sim, double cap)
{
    struct cap_check chk = {.sim = sim, .cap = cap};
    ms_dem_split_run(sim, cap_check_share, &chk);
    if (!chk.found[0] && !chk.found[1])
        return;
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

/* A Gauss-Seidel pass over list[0 .. n - 1] (their beads): project_in
 * of each pair (allowed 0), the arrays held in locals (the hot loop of the
 * stokes scheme); `move` moves the pairs overlapping, `gap` gives the
 * shares of pairs near contact, `listed` lists the beads moved (push),
 * `relist` lists the pairs above -ACTIVE_GAP into B->active (room for n
 * reserved). *worst and *touching as sweep_block's. Called with constant
 * flags: one loop per kind of pass. */
static inline __attribute__((always_inline)) void
sweep_list(ms_sim *sim, struct ms_dem_block *B, const struct ms_dem_pair *restrict list, size_t n,
           int move, int gap, int listed, int relist, double *worst_out, size_t *touching_out)
{
    const struct proj_arrays a = proj_arrays_of(sim);
    struct ms_dem_pair *restrict act = relist ? B->active : NULL;
    size_t nact = 0, touching = 0;
    double worst = 0.0;
    for (size_t k = 0; k < n; k++) {
        size_t i = (size_t)list[k].i, j = (size_t)list[k].j;
        int did;
        double ov = project_in(&a, i, j, move, 0.0, MS_STOKES_OVER_RELAXATION, gap, &did);
        if (listed && did) {
            push(sim, i);
            push(sim, j);
        }
        if (relist && ov > -ACTIVE_GAP)
            act[nact++] = list[k];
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
    } else if (!ms_dem_list_reserve(&B->active, &B->cap_active, B->nvalid)) {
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

/* Share t of the valid lists: pairs lo .. hi - 1 (share 0: the first half,
 * into the blocks' lists; share 1: the second, into sim->vshare). */
static void valid_share(void *ctx, unsigned t, unsigned n)
{
    ms_sim *sim = ctx;
    size_t lo, hi;
    if (!ms_dem_share_of_two(sim->npairs, t, n, &lo, &hi))
        return;
    struct ms_dem_valid_share *v = &sim->vshare;
    struct ms_dem_pair **list[MS_DEM_ACROSS + 1];
    size_t *cnt[MS_DEM_ACROSS + 1], *cap[MS_DEM_ACROSS + 1];
    for (int b = 0; b <= MS_DEM_ACROSS; b++) {
        struct ms_dem_block *B = &sim->blk[b];
        list[b] = t ? &v->list[b] : &B->valid;
        cnt[b] = t ? &v->n[b] : &B->nvalid;
        cap[b] = t ? &v->cap[b] : &B->cap_valid;
        *cnt[b] = 0;
    }
    int nomem = 0;
    for (size_t p = lo; p < hi; p++) {
        if (!projectable(sim, p))
            continue;
        struct ms_dem_pair q = {sim->pa[p], sim->pb[p]};
        int b = ms_dem_pair_block(sim, q);
        if (!ms_dem_list_add(list[b], cnt[b], cap[b], q))
            nomem = 1;
    }
    if (t)
        v->nomem = nomem;
    else
        for (int b = 0; b <= MS_DEM_ACROSS; b++)
            sim->blk[b].nomem |= nomem;
}

int ms_dem_valid_lists(ms_sim *sim)
{
    for (int b = 0; b <= MS_DEM_ACROSS; b++)
        sim->blk[b].nomem = 0;
    sim->vshare.nomem = 0;
    unsigned nt = ms_dem_split_threads(sim);
    if (nt < 2) {
        valid_share(sim, 0, 1);
    } else {
        ms_pool_run(sim->pool, valid_share, sim);
        struct ms_dem_valid_share *v = &sim->vshare;
        for (int b = 0; b <= MS_DEM_ACROSS; b++) {
            struct ms_dem_block *B = &sim->blk[b];
            if (v->nomem ||
                !ms_dem_list_reserve(&B->valid, &B->cap_valid, B->nvalid + v->n[b])) {
                B->nomem = 1;
                continue;
            }
            if (v->n[b]) /* (no list yet where it was always empty) */
                memcpy(B->valid + B->nvalid, v->list[b], v->n[b] * sizeof *v->list[b]);
            B->nvalid += v->n[b];
        }
    }
    for (int b = 0; b <= MS_DEM_ACROSS; b++)
        if (sim->blk[b].nomem)
            return 0;
    return 1;
}

/* When and where the run's largest overlap left after a step is (the
 * report's "at t = .., x = .."): a second look at the valid pairs, only in
 * a step that sets a new largest (few, after the first steps), so that the
 * sweeps' loop stays as it is: the pair of the largest overlap, the first
 * in list order of equal ones. The step's start time, and bead i's x, as
 * the method scheme has them. */
static void place_of_largest(ms_sim *sim)
{
    const struct proj_arrays a = proj_arrays_of(sim);
    double best = 0.0;
    for (int b = 0; b <= MS_DEM_ACROSS; b++) {
        const struct ms_dem_block *B = &sim->blk[b];
        for (size_t k = 0; k < B->nvalid; k++) {
            size_t i = (size_t)B->valid[k].i, j = (size_t)B->valid[k].j;
            double ov = project_in(&a, i, j, 0, 0.0, 1.0, 0, NULL);
            if (ov > best) {
                best = ov;
                sim->max_overlap_t = sim->t;
                sim->max_overlap_x = sim->x[i];
            }
        }
    }
}

double ms_dem_project_pairs(ms_sim *sim, int pass, size_t *touching)
{
    for (int b = 0; b <= MS_DEM_ACROSS; b++)
        sim->blk[b].nomem = 0;
    if (pass == MS_PROJECT_START) {
        ms_dem_blocks_split(sim);
        (void)ms_dem_valid_lists(sim); /* (nomem: below) */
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

/* Gate pairs are listed within this many contact distances after a
 * substep's advection for its sweeps (our choice: the sweeps move a bead by
 * a share of its overlaps times MS_STOKES_OVER_RELAXATION, which a substep
 * keeps below MS_STOKES_MAX_RELATIVE_STEP d). */
#define GATE_PAIR_REACH 1.5
/* The most contact distances a gate list made for several substeps
 * reaches (our choice: the pairs to sweep grow as its cube). */
#define GATE_PAIR_REACH_MAX 2.0
/* What the sweeps of the substeps a gate list serves may move two of its
 * beads together, beyond the advection its reach covers, in diameters of
 * the smallest bead (our choice): a list whose beads moved more is made
 * again (ms_dem_gate_list_holds). */
#define GATE_PUSH_ALLOWANCE 0.25

/* The reach (contact distances) of a gate list made after a substep's
 * advection and used through e substeps: neighbours move past each other
 * by at most rel of their distance a substep (plan.step_relative_motion:
 * the substeps keep the gate's shear to the cavity's), so a pair beyond it
 * is still beyond GATE_PAIR_REACH at the last of them unless the sweeps
 * moved its beads together by more than GATE_PUSH_ALLOWANCE. A list for
 * one substep is that substep's alone: GATE_PAIR_REACH. */
static double gate_list_reach(unsigned e, double rel)
{
    if (e < 2)
        return GATE_PAIR_REACH;
    return (GATE_PAIR_REACH + GATE_PUSH_ALLOWANCE) / (1.0 - (double)(e - 1) * rel);
}

unsigned ms_dem_gate_list_life(const ms_sim *sim)
{
    double rel = sim->plan.step_relative_motion;
    if (!(rel > 0.0))
        return 1;
    double e = 1.0 + floor((1.0 - (GATE_PAIR_REACH + GATE_PUSH_ALLOWANCE) / GATE_PAIR_REACH_MAX) /
                           rel);
    if (e < 2.0)
        return 1;
    return e < (double)MS_STOKES_MAX_GATE_SUBSTEPS ? (unsigned)e : MS_STOKES_MAX_GATE_SUBSTEPS;
}

int ms_dem_gate_list_holds(const ms_sim *sim, size_t ng)
{
    double worst = 0.0;
    for (size_t k = 0; k < ng; k++) {
        double d = sim->gate_push[sim->gate_beads[k]];
        worst = d > worst ? d : worst;
    }
    return 2.0 * worst <= GATE_PUSH_ALLOWANCE * sim->plan.diameter_m;
}

static _Thread_local const ms_sim *gate_sort_sim; /* (qsort has no context argument; runs
                                                     of a campaign share the process) */

/* Gate beads by x, then by index. */
static int gate_by_x(const void *a, const void *b)
{
    int32_t i = *(const int32_t *)a, j = *(const int32_t *)b;
    double xi = gate_sort_sim->x[i], xj = gate_sort_sim->x[j];
    return xi < xj ? -1 : xi > xj ? 1 : (i > j) - (i < j);
}

/* Gate pair (order[a], order[b]), b > a, appended when closer than
 * `factor` contact distances; 0 when out of memory. */
static int gate_pair_add(ms_sim *sim, const int32_t *order, size_t a, size_t b, double factor,
                         size_t *np)
{
    size_t i = (size_t)order[a], j = (size_t)order[b];
    double ex = sim->x[i] - sim->x[j], ez = sim->z[i] - sim->z[j];
    double ey = ms_dem_wrap_dy(sim->y[i] - sim->y[j], sim->plan.strip_width_m);
    double lim = factor * (sim->rad[i] + sim->rad[j]);
    if (ex * ex + ey * ey + ez * ez >= lim * lim)
        return 1;
    if (*np + 1 > sim->cap_gate_pairs) {
        size_t cap = sim->cap_gate_pairs ? 2 * sim->cap_gate_pairs : 1024;
        int32_t *g = realloc(sim->gate_pairs, 2 * cap * sizeof *g);
        if (!g)
            return 0;
        sim->gate_pairs = g;
        sim->cap_gate_pairs = cap;
    }
    sim->gate_pairs[2 * *np] = (int32_t)i;
    sim->gate_pairs[2 * *np + 1] = (int32_t)j;
    (*np)++;
    return 1;
}

/* The gate's strips along y for the pair search: as many as the strip
 * holds at least `reach` wide; below three, one (every bead a neighbour
 * across y). */
static size_t gate_bins(double ws, double reach)
{
    double nb = floor(ws / (reach * (1.0 + 1e-9))); /* strips a little wider than the reach:
                                                        rounding never puts a pair two apart */
    return nb >= 3.0 ? (nb < 4096.0 ? (size_t)nb : 4096) : 1;
}

/* The strip along y of bead i (nb strips over the width ws). */
static size_t gate_bin_of(const ms_sim *sim, size_t i, size_t nb, double ws)
{
    double y = sim->y[i] - ws * floor(sim->y[i] / ws);
    size_t b = (size_t)(y / ws * (double)nb);
    return b < nb ? b : nb - 1;
}

/* (sim_private.h) */
int ms_dem_gate_pairs(ms_sim *sim, const int32_t *order, size_t ng, double factor, size_t *np,
                      int strips)
{
    double ws = sim->plan.strip_width_m, reach = factor * 2.0 * sim->rmax;
    size_t nb = strips ? gate_bins(ws, reach) : 1;
    *np = 0;
    if (nb == 1) {
        for (size_t a = 0; a < ng; a++)
            for (size_t b = a + 1; b < ng && sim->x[order[b]] - sim->x[order[a]] < reach; b++)
                if (!gate_pair_add(sim, order, a, b, factor, np))
                    return 0;
        return 1;
    }
    if (sim->cap_gate_bins < nb + 1) {
        uint32_t *q = realloc(sim->gate_bin_start, 2 * (nb + 1) * sizeof *q);
        if (!q)
            return 0;
        sim->gate_bin_start = q;
        sim->cap_gate_bins = nb + 1;
    }
    /* counting sort of the sort positions by strip (each strip's in sort
     * order), in gate_rank; gate_bin_start[s] .. [s + 1] - 1 is strip s,
     * gate_bin_start[nb + 1 + s] its cursor: the first position > a */
    uint32_t *start = sim->gate_bin_start, *cur = start + nb + 1;
    int32_t *pos = sim->gate_rank;
    memset(start, 0, (nb + 1) * sizeof *start);
    for (size_t a = 0; a < ng; a++)
        start[gate_bin_of(sim, (size_t)order[a], nb, ws) + 1]++;
    for (size_t s = 0; s < nb; s++)
        start[s + 1] += start[s];
    memcpy(cur, start, nb * sizeof *cur);
    for (size_t a = 0; a < ng; a++)
        pos[cur[gate_bin_of(sim, (size_t)order[a], nb, ws)]++] = (int32_t)a;
    memcpy(cur, start, nb * sizeof *cur);
    for (size_t a = 0; a < ng; a++) {
        size_t s = gate_bin_of(sim, (size_t)order[a], nb, ws);
        cur[s]++; /* past a itself: a is the next of its strip */
        size_t bins[3] = {(s + nb - 1) % nb, s, (s + 1) % nb}, k[3], end[3];
        double xa = sim->x[order[a]];
        for (int q = 0; q < 3; q++) {
            k[q] = cur[bins[q]];
            end[q] = start[bins[q] + 1];
            /* the strip's beads within the reach along x: its positions
             * after a are in sort order, so x ascends */
            size_t e = k[q];
            while (e < end[q] && sim->x[order[pos[e]]] - xa < reach)
                e++;
            end[q] = e;
        }
        /* merge the three runs in sort order */
        for (;;) {
            int best = -1;
            for (int q = 0; q < 3; q++)
                if (k[q] < end[q] && (best < 0 || pos[k[q]] < pos[k[best]]))
                    best = q;
            if (best < 0)
                break;
            if (!gate_pair_add(sim, order, a, (size_t)pos[k[best]++], factor, np))
                return 0;
        }
    }
    return 1;
}

int ms_dem_gate_list(ms_sim *sim, size_t ng, size_t nall, unsigned substeps)
{
    double factor = gate_list_reach(substeps, sim->plan.step_relative_motion);
    /* the pairs: beads sorted by x, each against those after it within
     * the reach along x */
    int32_t *order = sim->gate_beads;
    for (size_t k = 0; k < nall; k++)
        sim->gate_push[order[k]] = k < ng ? 0.0 : INFINITY;
    gate_sort_sim = sim;
    qsort(order, ng, sizeof *order, gate_by_x);
    if (!ms_dem_gate_pairs(sim, order, ng, factor, &sim->ngate_pairs, 1))
        return ms_error(MS_ERR_NOMEM, "DEM: out of memory for %zu gate pairs",
                        sim->cap_gate_pairs);
    return MS_OK;
}

void ms_dem_project_gate(ms_sim *sim, size_t ng)
{
    const int32_t *order = sim->gate_beads;
    /* Gauss-Seidel sweeps, as the step's (gate beads are free: shared as
     * 1 / r, over-relaxed), over the listed pairs of beads still in the
     * gate */
    for (int k = 0; k < MS_STOKES_SWEEPS; k++) {
        double worst = 0.0;
        for (size_t p = 0; p < sim->ngate_pairs; p++) {
            size_t i = (size_t)sim->gate_pairs[2 * p], j = (size_t)sim->gate_pairs[2 * p + 1];
            if (!(sim->x[i] < 0.0 && sim->x[j] < 0.0))
                continue;
            int moved;
            double ov = project_beads(sim, i, j, 1, 0.0, MS_STOKES_OVER_RELAXATION, 0, &moved);
            if (ov > 0.0)
                worst = larger(worst, ov);
            if (moved) { /* each moved by its share (< 1) of the relaxed overlap */
                double by = MS_STOKES_OVER_RELAXATION * ov * (sim->rad[i] + sim->rad[j]);
                sim->gate_push[i] += by;
                sim->gate_push[j] += by;
            }
        }
        for (size_t a = 0; a < ng; a++)
            ms_dem_clamp_bead(sim, (size_t)order[a]);
        if (worst < MS_STOKES_OVERLAP_TOL)
            break;
    }
}

/* The stokes scheme's contacts: the pair list made current for the
 * advected positions (a step may move beads by more than the skin allows
 * between rebuilds: the rebuild is done here, before the overlaps are
 * looked for), then Gauss-Seidel sweeps of pair and wall projections until
 * every overlap is below MS_STOKES_OVERLAP_TOL of the contact distance or
 * MS_STOKES_SWEEPS have run; the beads the sweeps moved by skin/2 then
 * get new pairs (or the list a rebuild), the sweeps go on over those (in
 * the sweeps left) while one overlaps by the tolerance or more, and the
 * overlap left is measured over every pair of the list. */

/* The share of the beads pushed past half the skin by a step's sweeps
 * beyond which the pair list is rebuilt rather than those beads given new
 * pairs one by one (ms_dem_pairs_refresh_moved). Our choice: an eighth, a
 * thirtieth and a half gave the same time within 1 % (docs/performance.md,
 * "The sweeps' far-pushed beads": such beads are fewer than a thirtieth
 * of them in nearly every step). */
#define FAR_PUSHED_SHARE 0.125

/* The beads past half their skin marked moved, on the run's threads (a
 * share of the beads each); their count. */
struct far_job {
    ms_sim *sim;
    size_t far[2];
};

static void far_share(void *ctx, unsigned t, unsigned n)
{
    struct far_job *job = ctx;
    ms_sim *sim = job->sim;
    size_t lo, hi, far = 0;
    if (!ms_dem_share_of_two(sim->n, t, n, &lo, &hi))
        return;
    for (size_t i = lo; i < hi; i++)
        if (ms_dem_past_half_skin(sim, i)) {
            sim->moved[i] = 1;
            far++;
        }
    job->far[t] = far;
}

static size_t far_pushed(ms_sim *sim)
{
    struct far_job job = {.sim = sim};
    ms_dem_split_run(sim, far_share, &job);
    return job.far[0] + job.far[1];
}

/* The message of a sweep, a measure or the valid lists out of memory. */
static int pairs_nomem(const ms_sim *sim)
{
    return ms_error(MS_ERR_NOMEM, "DEM: out of memory for %zu contact pairs", sim->npairs);
}

int ms_dem_project(ms_sim *sim, double *mark)
{
    int rc;
    ms_dem_lap(sim, MS_STAGE_CONTACTS, mark);
    if (sim->contacts && sim->rebuild && (rc = ms_dem_pairs_rebuild(sim)))
        return rc;
    if (sim->contacts && (rc = ms_dem_pairs_refresh_moved(sim)))
        return rc;
    ms_dem_lap(sim, MS_STAGE_PAIRS, mark);
    if (!sim->contacts)
        for (size_t k = 0; k < sim->njumped; k++)
            sim->moved[sim->jumped[k]] = 0;
    if (sim->tracer)
        return MS_OK; /* no walls, no contacts */
    size_t touching = 0;
    /* a full sweep (every pair, the near ones listed) first and every
     * MS_STOKES_FULL_EVERY sweeps, the listed ones in between. Done when a
     * full sweep finds every overlap below the tolerance, or when a sweep
     * over the listed pairs does and a look at every pair that moves
     * nothing (the measure below) finds the same: a sweep over the listed
     * pairs alone can miss a pair the sweeps pushed together, and the look
     * costs less than a full sweep (it moves no bead and lists nothing) */
    int full = 1, measured = 0;
    double measure = 0.0;
    clamp_walls_prepare(sim);
    for (int b = 0; b < MS_DEM_BLOCKS; b++)
        sim->blk[b].npushed = 0;
    memset(sim->push_mark, 0, sim->n);
    int k = 0;
    for (;;) {
        for (; k < MS_STOKES_SWEEPS; k++) {
            double worst = 0.0;
            if (sim->contacts) {
                worst = ms_dem_project_pairs(
                    sim, k == 0 ? MS_PROJECT_START : full ? MS_PROJECT_FIRST : MS_PROJECT_ACTIVE,
                    &touching);
                if (worst < 0.0)
                    return pairs_nomem(sim);
            }
            if (k == 0) {
                sim->ncontacts = touching;
                clamp_walls(sim);
            } else {
                clamp_pushed(sim);
            }
            sim->sweeps++;
            if (worst < MS_STOKES_OVERLAP_TOL) {
                if (full) {
                    k++;
                    break;
                }
                measure = ms_dem_project_pairs(sim, MS_PROJECT_MEASURE, &touching);
                if (measure < 0.0)
                    return pairs_nomem(sim);
                if (measure < MS_STOKES_OVERLAP_TOL) {
                    measured = 1;
                    k++;
                    break;
                }
                full = 1;
            } else {
                full = (k + 1) % MS_STOKES_FULL_EVERY == 0;
            }
        }
        if (!sim->contacts)
            break;
        /* beads the sweeps moved by half the skin: the list is made good
         * now, not at the next step's start (the same list: nothing moves
         * in between), so that the overlap left is measured over every
         * pair that can touch. A few such beads get new pairs and cells,
         * as a teleported bead does (a pair with neither of them was
         * beyond the skin and is still apart); more than
         * FAR_PUSHED_SHARE of the beads, a rebuild. A new pair that
         * overlaps by the tolerance or more is swept with the rest, in the
         * sweeps left (a bead pushed far by a crowd, such as the one
         * behind a bead held at the front, meets beads it had no pair
         * with: test stokes_list_holds_every_overlap). */
        size_t far = far_pushed(sim);
        if (far > 0 || sim->rebuild) {
            ms_dem_lap(sim, MS_STAGE_CONTACTS, mark);
            if (sim->rebuild || far > (size_t)(FAR_PUSHED_SHARE * (double)sim->n)) {
                rc = ms_dem_pairs_rebuild(sim); /* (its sort clears moved) */
            } else {
                rc = ms_dem_pairs_refresh_moved(sim);
                sim->far_refreshed += far;
            }
            if (rc)
                return rc;
            ms_dem_lap(sim, MS_STAGE_PAIRS, mark);
            ms_dem_blocks_split(sim);
            if (!ms_dem_valid_lists(sim))
                return pairs_nomem(sim);
            measure = ms_dem_project_pairs(sim, MS_PROJECT_MEASURE, &touching);
            if (measure < 0.0)
                return pairs_nomem(sim);
            measured = 1;
            if (measure >= MS_STOKES_OVERLAP_TOL && k < MS_STOKES_SWEEPS) {
                full = 1;
                continue;
            }
        }
        double worst =
            measured ? measure : ms_dem_project_pairs(sim, MS_PROJECT_MEASURE, &touching);
        if (worst > sim->max_overlap) {
            sim->max_overlap = worst;
            place_of_largest(sim);
        }
        break;
    }
    return MS_OK;
}

