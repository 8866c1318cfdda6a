/* moldseg — the moves of a step: each free bead advanced at the velocity
 * its scheme gives, then, in bead order, the film gate's exit onto the
 * equal-stream-function layer of the cavity and the fountain at the front
 * (a jump looks for a free spot among the beads moved before it). */
#include "dem/sim_private.h"

#include "moldseg/error.h"

#include <math.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>

/* Bead i jumps to (x, z) in the cavity (gate = 0) or the gate: it goes to
 * the first free spot along that layer, its own y first, then steps of r/2
 * to either side across the strip. 0 when there is none (the move is put
 * off). Teleported beads are listed in sim->jumped for the next checks. */
static int place_jump(ms_sim *sim, size_t i, double x, double z, int gate)
{
    double ws = sim->plan.strip_width_m, step = 0.5 * sim->rad[i], y = sim->y[i];
    size_t tries = sim->contacts ? (size_t)(ws / step) + 1 : 1;
    for (size_t k = 0; k < tries; k++) {
        double yk = y + (k % 2 ? 1.0 : -1.0) * (double)((k + 1) / 2) * step;
        yk -= ws * floor(yk / ws);
        if (yk >= ws)
            yk = 0.0;
        if (sim->contacts && ms_dem_overlaps(sim, x, yk, z, sim->rad[i], i, gate))
            continue;
        sim->x[i] = x;
        sim->y[i] = yk;
        sim->z[i] = z;
        ms_dem_forget_last_sample(sim, i);
        if (!sim->moved[i]) /* once, even when it jumps twice (gate exit, then fountain) */
            sim->jumped[sim->njumped++] = (int32_t)i;
        sim->moved[i] = 1;
        return 1;
    }
    return 0;
}

/* Layers tried on either side of a gate exit's mapped layer, in steps of
 * r/2: 4, up to a diameter off (our choice: the exit's layer is the bead's
 * stream function within its own size). */
#define EXIT_LAYER_STEPS 4

/* A gate exit put off stays just inside the gate and tries again next step. */
#define DEFER_X_M (-1e-9)

/* What a step's moves share: the step's numbers, and the front's
 * profile, looked up once, by the first bead that meets the front. */
struct moves {
    double dt, t1, ws, H, halfH, halfG, xf;
    int front_ready;
    double front_surface;
};

/* The lost-bead errors of the advection (ms_dem_lost's `why`). */
static const char *const LOST_NONFINITE = "reached a non-finite position",
                         *const LOST_BACKWARDS = "left the gate backwards",
                         *const LOST_GATE_WALL = "went through a gate wall",
                         *const LOST_MOLD_WALL = "went through a mold wall",
                         *const LOST_END_WALL = "went through the end wall";

/* The advection of bead i at the velocity its scheme gave it this step
 * (its old position kept in xo, yo, zo) and the checks on its new place. Returns 1 when the bead
 * needs a jump or a check on the front (the pass in bead order,
 * jump_bead), 0 when its move is done; *why set (the rest undone) when it
 * is lost. Reads and writes bead i only. */
static int advect_bead(ms_sim *sim, const struct moves *m, size_t i, int *rebuild,
                       const char **why)
{
    const struct ms_plan *p = &sim->plan;
    sim->xo[i] = sim->x[i];
    sim->yo[i] = sim->y[i];
    sim->zo[i] = sim->z[i];
    if (sim->state[i] == MS_P_FROZEN)
        return 0;
    double v[3] = {sim->vx[i], sim->vy[i], sim->vz[i]};
    double h = m->dt; /* this bead's step: a gate bead's last substep in the stokes scheme */
    if (sim->state[i] == MS_P_GATE && sim->plan.gate_substeps > 1)
        h = m->dt / (double)sim->plan.gate_substeps;
    sim->x[i] += v[0] * h;
    double y = sim->y[i] + v[1] * h;
    if (y >= m->ws)
        y -= m->ws;
    else if (y < 0.0)
        y += m->ws;
    sim->y[i] = y;
    sim->z[i] += v[2] * h;
    if (!isfinite(sim->x[i]) || !isfinite(sim->y[i]) || !isfinite(sim->z[i]))
        return *why = LOST_NONFINITE, 0;
    if (sim->state[i] == MS_P_GATE) {
        if (sim->x[i] < -p->gate_length_m - 2.0 * sim->rad[i])
            return *why = LOST_BACKWARDS, 0;
        if (fabs(sim->z[i]) > m->halfG)
            return *why = LOST_GATE_WALL, 0;
        return sim->x[i] >= 0.0; /* in the gate: done; out of it: the gate exit */
    }
    if (sim->x[i] < 0.0 || sim->x[i] > fmin(m->xf, p->length_m - ms_dem_margin(sim, i)))
        return 1; /* back through the gate exit, or at the front */
    if (fabs(sim->z[i]) > m->halfH)
        return *why = LOST_MOLD_WALL, 0;
    if (sim->x[i] > p->length_m)
        return *why = LOST_END_WALL, 0;
    if (sim->contacts && !sim->moved[i] && ms_dem_past_half_skin(sim, i))
        *rebuild = 1;
    return 0;
}

/* Beads advected in chunks of this many (MS_DEM_CHUNK: the threads take
 * the next chunk as they come free, so that the one that runs the gate's
 * substeps takes fewer). */
#define MOVES_CHUNK MS_DEM_CHUNK

/* Which beads a pass of the advection takes. */
enum moves_beads { MOVES_ALL, MOVES_NOT_GATE, MOVES_GATE };

static int moves_takes(const ms_sim *sim, size_t i, enum moves_beads which)
{
    return which == MOVES_ALL || (sim->state[i] == MS_P_GATE) == (which == MOVES_GATE);
}

/* The advection of those of beads lo .. hi - 1 that `which` takes: the
 * ones for the pass in bead order listed in due[0 ..], in bead order; it
 * stops at a lost bead (c->bad, c->why). */
static void advect_chunk(ms_sim *sim, const struct moves *m, size_t lo, size_t hi,
                         enum moves_beads which, int32_t *due, struct ms_dem_chunk *c)
{
    int rebuild = 0;
    size_t k = 0;
    c->bad = SIZE_MAX;
    /* the chunk's velocities first, then its advection: two short loops
     * over a few arrays each stream better than one over all of them */
    for (size_t i = lo; i < hi; i++)
        if (sim->state[i] != MS_P_FROZEN && moves_takes(sim, i, which))
            sim->scheme->step->velocity(sim, i, m->dt);
    for (size_t i = lo; i < hi; i++) {
        if (!moves_takes(sim, i, which))
            continue;
        const char *why = NULL;
        int r = advect_bead(sim, m, i, &rebuild, &why);
        if (why) {
            c->bad = i;
            c->why = why;
            break;
        }
        if (r)
            due[k++] = (int32_t)i;
    }
    c->ndue = k;
    c->rebuild = rebuild;
}

/* The step's moves before the pass in bead order, as one parallel region:
 * the thread that called runs the scheme's gate substeps (before_moves)
 * first and then advects the gate beads (their list, moves_due_gate, and
 * chunk nchunks of the records), while every thread advects the other
 * beads chunk by chunk, each taking the next chunk free from its end of
 * the beads (ms_dem_take_chunk). The substeps
 * move the gate beads alone and the advection of a bead reads that bead
 * alone, so the result does not depend on who ran what. */
struct moves_job {
    ms_sim *sim;
    const struct moves *m;
    double dt;
    int gate_apart;                  /* the gate beads wait for the substeps */
    size_t nchunks;
    _Atomic uint64_t free;           /* the chunks not yet taken: lo (low 32 bits) ..
                                        hi - 1 (high 32 bits) */
    int rc;                          /* before_moves' (its message on the calling thread) */
};

static void moves_thread(void *ctx, unsigned t, unsigned n)
{
    (void)n;
    struct moves_job *job = ctx;
    ms_sim *sim = job->sim;
    if (t == 0 && job->gate_apart) {
        /* the gate substeps, then the gate beads (chunk record nchunks) */
        job->rc = sim->scheme->step->before_moves(sim, job->dt);
        if (!job->rc)
            advect_chunk(sim, job->m, 0, sim->n, MOVES_GATE, sim->moves_due_gate,
                         &sim->chunks[job->nchunks]);
    }
    size_t k;
    while (ms_dem_take_chunk(&job->free, t, &k)) {
        size_t lo = k * MOVES_CHUNK, hi = lo + MOVES_CHUNK < sim->n ? lo + MOVES_CHUNK : sim->n;
        advect_chunk(sim, job->m, lo, hi, job->gate_apart ? MOVES_NOT_GATE : MOVES_ALL,
                     sim->moves_due + lo, &sim->chunks[k]);
    }
}

static int jump_bead(ms_sim *sim, struct moves *m, size_t i);

int ms_dem_integrate(ms_sim *sim, double dt)
{
    const struct ms_plan *p = &sim->plan;
    const struct ms_dem_step *st = sim->scheme->step;
    struct moves m = {.dt = dt, .t1 = sim->t + dt, .ws = p->strip_width_m, .H = p->thickness_m,
                      .halfH = 0.5 * p->thickness_m, .halfG = 0.5 * p->gate_thickness_m};
    m.xf = ms_fields_front_x(sim->fields, m.t1);
    m.front_surface = m.halfH;
    size_t nchunks = (sim->n + MOVES_CHUNK - 1) / MOVES_CHUNK;
    if (sim->cap_chunks < nchunks + 1) {
        struct ms_dem_chunk *c = realloc(sim->chunks, (nchunks + 1) * sizeof *c);
        if (!c)
            return ms_error(MS_ERR_NOMEM, "DEM: out of memory for the moves of %zu beads",
                            sim->n);
        sim->chunks = c;
        sim->cap_chunks = nchunks + 1;
    }
    struct moves_job job = {.sim = sim, .m = &m, .dt = dt, .gate_apart = st->before_moves != NULL,
                            .nchunks = nchunks};
    atomic_init(&job.free, (uint64_t)nchunks << 32);
    sim->chunks[nchunks].ndue = 0; /* the gate beads' (none unless gate_apart) */
    sim->chunks[nchunks].bad = SIZE_MAX;
    sim->chunks[nchunks].rebuild = 0;
    ms_dem_split_run(sim, moves_thread, &job);
    if (job.rc)
        return job.rc;
    /* the jumps in bead order: a jump looks for a free spot among the
     * beads moved before it, and sees the beads after it where they were
     * before the step's advection (xo, yo, zo: moves_before), as one pass
     * in bead order does; up to the first lost bead */
    const struct ms_dem_chunk *g = &sim->chunks[nchunks];
    size_t bad = g->bad;
    const char *why = g->why;
    for (size_t k = 0; k < nchunks; k++) {
        if (sim->chunks[k].rebuild)
            sim->rebuild = 1;
        if (sim->chunks[k].bad < bad) {
            bad = sim->chunks[k].bad;
            why = sim->chunks[k].why;
        }
    }
    if (g->rebuild)
        sim->rebuild = 1;
    sim->njumped = 0;
    size_t kg = 0;
    int rc = MS_OK, stop = 0;
    for (size_t k = 0; k <= nchunks && !rc && !stop; k++) {
        /* chunk k's beads, the gate beads before and among them merged in */
        const struct ms_dem_chunk *c = &sim->chunks[k];
        const int32_t *due = k < nchunks ? sim->moves_due + k * MOVES_CHUNK : NULL;
        size_t nd = k < nchunks ? c->ndue : 0, hi = k < nchunks ? (k + 1) * MOVES_CHUNK : SIZE_MAX;
        for (size_t q = 0; !rc;) {
            size_t i;
            if (kg < g->ndue && (size_t)sim->moves_due_gate[kg] < hi &&
                (q >= nd || sim->moves_due_gate[kg] < due[q]))
                i = (size_t)sim->moves_due_gate[kg++];
            else if (q < nd)
                i = (size_t)due[q++];
            else
                break;
            if (i > bad) {
                stop = 1;
                break;
            }
            sim->moves_before = i;
            rc = jump_bead(sim, &m, i);
            sim->moves_before = SIZE_MAX;
        }
    }
    if (rc)
        return rc;
    return bad != SIZE_MAX ? ms_dem_lost(sim, bad, why) : MS_OK;
}

/* The serial part of free bead i's move (advect_bead returned 1): the
 * gate exit, the way back into the gate, the front. */
static int jump_bead(ms_sim *sim, struct moves *m, size_t i)
{
    const struct ms_plan *p = &sim->plan;
    double H = m->H, halfH = m->halfH, halfG = m->halfG, xf = m->xf;
    double x_old = sim->xo[i], z_old = sim->zo[i];
    int rc;
    if (sim->state[i] == MS_P_GATE) {
        /* gate exit: equal-stream-function layer, a radius off the
         * wall or frozen surface */
        double lim = ms_frozen_surface_m(H, sim->s0) - ms_dem_margin(sim, i);
        double zc = fmax(-lim, fmin(lim, sim->z[i] * sim->gate_ratio));
        int placed = 0;
        /* the mapped layer first, then layers up to a diameter off it
         * (steps of r/2, alternately up and down) before the exit is
         * put off: a held bead is run into by the gate beads behind.
         * A layer outside the gate opening lands in front of the
         * shoulder (the cavity wall at x = 0), a radius off it. */
        for (int k = 0; k <= 2 * EXIT_LAYER_STEPS && !placed; k++) {
            double dz = (k % 2 ? 1.0 : -1.0) * (double)((k + 1) / 2) * 0.5 * sim->rad[i];
            double zk = zc + dz;
            if (k > 0 && fabs(zk) > lim)
                continue;
            double xc = fabs(zk) > halfG ? fmax(sim->x[i], ms_dem_margin(sim, i)) : sim->x[i];
            placed = place_jump(sim, i, xc, zk, 0);
            if (placed && k > 0)
                sim->exits_off_layer++;
        }
        if (!placed) {
            sim->x[i] = DEFER_X_M;
            sim->deferred_moves++;
            return MS_OK;
        }
        sim->state[i] = MS_P_MELT;
        sim->s[i] = NAN;
        sim->gate_exits++;
        /* a fountain move put off below goes back here, not into the gate */
        x_old = sim->x[i];
        z_old = sim->z[i];
    } else if (sim->x[i] < 0.0) {
        /* pushed back through the gate exit by a contact: back into
         * the gate, on the same stream function */
        double zg = sim->z[i] / sim->gate_ratio, lim = halfG - ms_dem_margin(sim, i);
        if (!place_jump(sim, i, sim->x[i], fmax(-lim, fmin(lim, zg)), 1)) {
            sim->x[i] = 0.0; /* stays at the gate exit, in the cavity */
            sim->deferred_moves++;
        } else {
            sim->state[i] = MS_P_GATE;
            sim->gate_exits--;
            return MS_OK;
        }
    }
    /* the front a bead meets: the export's, or the end wall a radius
     * ahead once the front is within a radius of it (the melt there
     * turns towards the mold walls, it does not press beads into the
     * end wall) */
    double x_meet = fmin(xf, p->length_m - ms_dem_margin(sim, i));
    if (sim->x[i] > x_meet) {
        if (sim->scene->fountain && !sim->has_w) {
            if (!m->front_ready) {
                double f_front;
                rc = ms_fields_profile(sim->fields, sim->acc_front, m->t1, xf, sim->front_prof);
                if (!rc)
                    rc = ms_fields_frozen(sim->fields, sim->acc_front, m->t1, xf, &f_front);
                if (rc)
                    return rc;
                /* deposited beads start outside the frozen surface */
                m->front_surface = sim->freezing
                                    ? ms_frozen_surface_m(H, ms_frozen_thickness_m(f_front, H))
                                    : halfH;
                m->front_ready = 1;
            }
            double zd = ms_dem_fountain_map(&sim->fountain_ws, sim->zeta, sim->front_prof,
                                            sim->nl, H, sim->z[i]);
            double lim = m->front_surface - ms_dem_margin(sim, i);
            double xn = x_meet;
            if (xn < ms_dem_margin(sim, i)) /* a front not yet a radius past the shoulder */
                lim = fmin(lim, halfG - ms_dem_margin(sim, i));
            if (place_jump(sim, i, xn, fmax(-lim, fmin(lim, zd)), 0)) {
                if (zd != z_old)
                    sim->fountain_moves++;
                sim->s[i] = NAN;
            } else if (x_meet < xf) {
                /* no free spot, and the front is at the end wall: the
                 * wall stops the bead a radius off; its neighbours
                 * still move it along the wall */
                sim->x[i] = xn;
                sim->deferred_moves++;
            } else {
                /* no free spot on the mapped layer: stay behind the
                 * front, but not inside the shoulder (a layer outside
                 * the gate opening keeps a radius off it, a little
                 * ahead of a front that has not yet passed a radius) */
                double x_hold = fmin(x_old, xn);
                if (fabs(z_old) > halfG - ms_dem_margin(sim, i))
                    x_hold = fmax(x_hold, fmin(x_old, ms_dem_margin(sim, i)));
                sim->x[i] = x_hold;
                sim->z[i] = z_old;
                sim->deferred_moves++;
            }
        } else {
            sim->x[i] = x_meet;
            ms_dem_forget_last_sample(sim, i);
            if (!sim->moved[i])
                sim->jumped[sim->njumped++] = (int32_t)i;
            sim->moved[i] = 1;
        }
    }
    /* a bead ahead of the front was put back on it above */
    if (fabs(sim->z[i]) > halfH)
        return ms_dem_lost(sim, i, "went through a mold wall");
    if (sim->x[i] > p->length_m)
        return ms_dem_lost(sim, i, "went through the end wall");
    if (sim->contacts && !sim->moved[i] && ms_dem_past_half_skin(sim, i))
        sim->rebuild = 1;
    return MS_OK;
}

