/* moldseg — the DEM pass (see include/moldseg/dem.h).
 *
 * One step, top to bottom:
 *   pair list → gate → insert → sample field → freeze → contacts
 *   → integrate (gate exit, fountain) → refresh moved beads
 * Neighbours (cells, pairs, bead-bead forces) are in neighbours.c, the
 * exchangeable schemes and capture rules in parts.c.
 * Hot particle data is kept as struct-of-arrays; every workspace is made
 * before the step loop and only grows (doubling) when beads outnumber the
 * planned count.
 */
#include "dem/sim_private.h"

#include "common/clock.h"
#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Attempts to find a free spot for one new bead before it is deferred to
 * the next step (our choice; at phi_v <= 0.2 almost every bead fits within
 * a few attempts). */
#define INSERT_ATTEMPTS 50

/* ---- storage ---------------------------------------------------------- */

int ms_dem_grow(ms_sim *sim, size_t need)
{
    if (need <= sim->cap)
        return MS_OK;
    size_t cap = sim->cap ? sim->cap : 1024;
    while (cap < need)
        cap *= 2;
    int ok = 1;
    MS_DEM_RESIZE(sim->x, cap, ok);
    MS_DEM_RESIZE(sim->y, cap, ok);
    MS_DEM_RESIZE(sim->z, cap, ok);
    MS_DEM_RESIZE(sim->vx, cap, ok);
    MS_DEM_RESIZE(sim->vy, cap, ok);
    MS_DEM_RESIZE(sim->vz, cap, ok);
    MS_DEM_RESIZE(sim->fx, cap, ok);
    MS_DEM_RESIZE(sim->fy, cap, ok);
    MS_DEM_RESIZE(sim->fz, cap, ok);
    MS_DEM_RESIZE(sim->rad, cap, ok);
    MS_DEM_RESIZE(sim->mass, cap, ok);
    MS_DEM_RESIZE(sim->ux, cap, ok);
    MS_DEM_RESIZE(sim->uz, cap, ok);
    MS_DEM_RESIZE(sim->s, cap, ok);
    MS_DEM_RESIZE(sim->held, cap, ok);
    MS_DEM_RESIZE(sim->tcap, cap, ok);
    MS_DEM_RESIZE(sim->x0, cap, ok);
    MS_DEM_RESIZE(sim->y0, cap, ok);
    MS_DEM_RESIZE(sim->z0, cap, ok);
    MS_DEM_RESIZE(sim->state, cap, ok);
    MS_DEM_RESIZE(sim->moved, cap, ok);
    MS_DEM_RESIZE(sim->jumped, cap, ok);
    MS_DEM_RESIZE(sim->next, cap, ok);
    MS_DEM_RESIZE(sim->cell, cap, ok);
    MS_DEM_RESIZE(sim->gen, cap, ok);
    MS_DEM_RESIZE(sim->sorted, cap, ok);
    MS_DEM_RESIZE(sim->rank, cap, ok);
    MS_DEM_RESIZE(sim->ccx, cap, ok);
    MS_DEM_RESIZE(sim->ccy, cap, ok);
    MS_DEM_RESIZE(sim->ccz, cap, ok);
    MS_DEM_RESIZE(sim->slot, cap, ok);
    MS_DEM_RESIZE(sim->zwall, cap, ok);
    for (int b = 0; b < MS_DEM_BLOCKS; b++)
        MS_DEM_RESIZE(sim->blk[b].pushed, cap, ok);
    MS_DEM_RESIZE(sim->push_mark, cap, ok);
    MS_DEM_RESIZE(sim->gate_beads, cap, ok);
    if (!ok)
        return ms_error(MS_ERR_NOMEM, "DEM: out of memory for %zu particles", cap);
    sim->cap = cap;
    return MS_OK;
}

/* ---- gate ------------------------------------------------------------- */

/* Linear interpolation of a layer profile at zeta (0 outside). */
static double profile_at(const double *zeta, const double *u, size_t n, double ze)
{
    if (ze < zeta[0] || ze > zeta[n - 1])
        return 0.0;
    size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (zeta[mid] <= ze)
            lo = mid;
        else
            hi = mid;
    }
    double a = (ze - zeta[lo]) / (zeta[hi] - zeta[lo]);
    return (1.0 - a) * u[lo] + a * u[hi];
}

/* The film gate is short and stays hot: its profile is the cavity inlet
 * profile (flowing part, between the frozen layers at x = 0) stretched to
 * the gate thickness, scaled to carry the same flow. A gate layer z then
 * carries the same share of the flow as the cavity layer z * ratio: that
 * is the equal-stream-function layer of the gate-to-cavity mapping. */
static double gate_velocity(const ms_sim *sim, double z)
{
    double zc = z * sim->gate_ratio;
    return sim->gate_ratio *
           profile_at(sim->zeta, sim->gate_prof, sim->nl, 2.0 * zc / sim->plan.thickness_m);
}

static int gate_prepare(ms_sim *sim)
{
    double x0 = 0.0;
    int rc = ms_fields_profile(sim->fields, sim->acc_gate, sim->t, x0, sim->gate_prof);
    double f0 = 0.0;
    if (!rc)
        rc = ms_fields_frozen(sim->fields, sim->acc_gate, sim->t, x0, &f0);
    if (rc)
        return rc;
    sim->s0 = ms_frozen_thickness_m(f0, sim->plan.thickness_m);
    sim->gate_ratio = ms_gate_ratio(f0, sim->plan.thickness_m, sim->plan.gate_thickness_m);
    double q = 0.0, umax = 0.0;
    for (size_t l = 0; l + 1 < sim->nl; l++)
        q += 0.5 * (sim->gate_prof[l] + sim->gate_prof[l + 1]) * (sim->zeta[l + 1] - sim->zeta[l]);
    for (size_t l = 0; l < sim->nl; l++)
        umax = fmax(umax, sim->gate_prof[l]);
    sim->gate_q = q * 0.5 * sim->plan.thickness_m;
    sim->gate_umax = umax * sim->gate_ratio;
    return MS_OK;
}

/* A stokes bead teleported: the sample Adams-Bashforth's step would take
 * as its last one (ux, uz) is not on its path any more (NAN: none; its
 * next step is Euler's, sample_range). */
static void forget_last_sample(ms_sim *sim, size_t i)
{
    if (sim->positional)
        sim->ux[i] = sim->uz[i] = NAN;
}

/* A new bead of the plan's size. */
static int place(ms_sim *sim, double x, double y, double z, enum ms_particle_state st)
{
    int rc = ms_dem_grow(sim, sim->n + 1);
    if (rc)
        return rc;
    size_t i = sim->n++;
    sim->x[i] = x;
    sim->y[i] = y;
    sim->z[i] = z;
    sim->rad[i] = sim->plan.radius_m;
    sim->mass[i] = sim->plan.particle_mass_kg;
    sim->vx[i] = sim->vy[i] = sim->vz[i] = 0.0;
    sim->ux[i] = sim->uz[i] = sim->positional ? NAN : 0.0; /* (no sample on its path yet) */
    sim->held[i] = 0.0;
    sim->s[i] = NAN; /* no frozen surface seen yet */
    sim->tcap[i] = NAN; /* not captured */
    sim->state[i] = (unsigned char)st;
    sim->moved[i] = 0;
    sim->gen[i] = 0;
    ms_dem_set_reference(sim, i);
    if (!sim->contacts)
        return MS_OK; /* no cells, no pairs: nothing looks for neighbours */
    ms_dem_cell_insert(sim, i);
    return ms_dem_pairs_add_around(sim, i);
}

/* Try to place `count` beads; `inlet`: in the melt that entered the gate
 * during this step (z weighted by the gate velocity, x within u dt of the
 * inlet), else uniformly in the whole gate. Returns beads not placed. */
static int insert_beads(ms_sim *sim, size_t count, int inlet, double dt, size_t *missed)
{
    const struct ms_plan *p = &sim->plan;
    double zmax = 0.5 * p->gate_thickness_m - p->wall_margin_m;
    double x_in = -p->gate_length_m + p->wall_margin_m; /* a radius off the inlet wall */
    *missed = 0;
    for (size_t b = 0; b < count; b++) {
        int done = 0;
        for (int a = 0; a < INSERT_ATTEMPTS && !done; a++) {
            double z = (2.0 * gsl_rng_uniform(sim->rng) - 1.0) * zmax;
            double y = gsl_rng_uniform(sim->rng) * p->strip_width_m;
            double x;
            if (inlet) {
                double u = gate_velocity(sim, z);
                if (gsl_rng_uniform(sim->rng) * sim->gate_umax >= u)
                    continue; /* flux weighting: rejection on u(z) */
                x = x_in + gsl_rng_uniform(sim->rng) * u * dt;
            } else {
                x = x_in + gsl_rng_uniform(sim->rng) * (p->gate_length_m - p->wall_margin_m);
            }
            if (sim->contacts && ms_dem_overlaps(sim, x, y, z, p->radius_m, SIZE_MAX, 1))
                continue;
            int rc = place(sim, x, y, z, MS_P_GATE);
            if (rc)
                return rc;
            done = 1;
        }
        if (!done)
            (*missed)++;
    }
    return MS_OK;
}

static int insert_step(ms_sim *sim, double dt)
{
    if (!(sim->gate_umax > 0.0))
        return MS_OK;
    const struct ms_plan *p = &sim->plan;
    double owed = sim->carry +
                  p->volume_fraction * sim->gate_q * p->strip_width_m * dt / p->particle_volume_m3;
    size_t count = (size_t)owed, missed;
    sim->carry = owed - (double)count;
    int rc = insert_beads(sim, count, 1, dt, &missed);
    sim->deferred += missed;
    sim->carry += (double)missed;
    return rc;
}

static int initial_fill(ms_sim *sim)
{
    const struct ms_plan *p = &sim->plan;
    double owed = p->volume_fraction * p->gate_length_m * p->gate_thickness_m * p->strip_width_m /
                  p->particle_volume_m3;
    size_t count = (size_t)owed, missed;
    sim->carry = owed - (double)count;
    int rc = insert_beads(sim, count, 0, 0.0, &missed);
    sim->deferred += missed;
    sim->carry += (double)missed;
    return rc;
}

/* ---- life cycle -------------------------------------------------------- */

int ms_sim_create(const struct ms_scene *scene, const ms_fields *fields, ms_sim **out)
{
    *out = NULL;
    /* GSL's default error handler aborts; the library never does. */
    gsl_set_error_handler_off();
    const char *where = scene->path[0] ? scene->path : "scene";
    char known[256];
    const struct ms_scheme *scheme = ms_scheme_find(scene->scheme);
    if (!scheme) {
        ms_dem_part_names(known, sizeof known, 0);
        return ms_error(MS_ERR_INPUT, "%s: [numerics] scheme = %s: unknown (known: %s)", where,
                        scene->scheme, known);
    }
    const struct ms_capture_rule *capture = ms_capture_find(scene->capture);
    if (!capture) {
        ms_dem_part_names(known, sizeof known, 1);
        return ms_error(MS_ERR_INPUT, "%s: [numerics] capture = %s: unknown (known: %s)", where,
                        scene->capture, known);
    }
    int rc = ms_scene_validate(scene);
    if (rc)
        return rc;
    /* aligned as its blocks ask (sizeof is a multiple of the alignment, as
     * aligned_alloc needs) */
    ms_sim *sim = aligned_alloc(_Alignof(ms_sim), sizeof *sim);
    if (!sim)
        return ms_error(MS_ERR_NOMEM, "DEM: out of memory");
    memset(sim, 0, sizeof *sim);
    sim->scene = scene;
    sim->fields = fields;
    sim->scheme = scheme;
    sim->capture = capture;
    if ((rc = ms_dem_plan(scene, fields, &sim->plan))) {
        free(sim);
        return rc;
    }
    const struct ms_plan *p = &sim->plan;
    if ((scheme->create && (rc = scheme->create(p, scene, &sim->scheme_state))) ||
        (capture->create && (rc = capture->create(p, scene, &sim->capture_state)))) {
        ms_sim_free(sim);
        return rc;
    }
    sim->tracer = scene->tracer;
    sim->contacts = scene->contacts && !scene->tracer;
    sim->freezing = scene->freezing && !scene->tracer;
    sim->has_w = ms_fields_has_w(fields);
    sim->t = p->start_time_s;
    atomic_store_explicit(&sim->pub_t, sim->t, memory_order_relaxed);
    sim->inserting = 1;
    sim->rebuild = 1;
    sim->epoch = 1; /* stamps start at 0: every cell empty */
    sim->nl = ms_fields_n_layers(fields);
    sim->zeta = ms_fields_layers(fields);
    sim->rmax = p->radius_m;
    sim->bad_a = sim->bad_b = -1;

    /* Cells of at least 2 r_max + skin: the pair list needs no more than
     * one cell of neighbours. Three cells across the periodic strip never
     * count a pair twice; where the strip is too narrow for three, one
     * cell spans it (the plan keeps 2 (d + skin) <= w_s for the minimum
     * image). */
    double cmin = 2.0 * sim->rmax + p->skin_m, span = p->length_m + p->gate_length_m;
    sim->ncx = (size_t)fmax(1.0, floor(span / cmin));
    sim->ncy = (size_t)floor(p->strip_width_m / cmin);
    if (sim->ncy < 3)
        sim->ncy = 1;
    sim->ncz = (size_t)fmax(1.0, floor(p->thickness_m / cmin));
    sim->csx = span / (double)sim->ncx;
    sim->csy = p->strip_width_m / (double)sim->ncy;
    sim->csz = p->thickness_m / (double)sim->ncz;
    sim->icsx = 1.0 / sim->csx;
    sim->icsy = 1.0 / sim->csy;
    sim->icsz = 1.0 / sim->csz;
    size_t ncell = sim->ncx * sim->ncy * sim->ncz;

    sim->rng = gsl_rng_alloc(gsl_rng_mt19937);
    sim->acc = ms_fields_accel_create();
    sim->acc_gate = ms_fields_accel_create();
    sim->acc_front = ms_fields_accel_create();
    sim->slice = ms_fields_slice_create(fields);
    sim->positional = scheme->mobility == NULL;
    sim->head = malloc(ncell * sizeof *sim->head);
    sim->stamp = calloc(ncell, sizeof *sim->stamp);
    sim->cell_start = calloc(ncell + 1, sizeof *sim->cell_start);
    sim->cell_count = calloc(ncell, sizeof *sim->cell_count);
    sim->gate_prof = calloc(sim->nl, sizeof *sim->gate_prof);
    sim->front_prof = calloc(sim->nl, sizeof *sim->front_prof);
    if (!sim->rng || !sim->acc || !sim->acc_gate || !sim->acc_front || !sim->slice || !sim->head ||
        !sim->stamp || !sim->cell_start || !sim->cell_count || !sim->gate_prof || !sim->front_prof) {
        ms_sim_free(sim);
        return ms_error(MS_ERR_NOMEM, "DEM: out of memory");
    }
    if ((rc = ms_dem_fountain_ws_init(&sim->fountain_ws, sim->nl))) {
        ms_sim_free(sim);
        return rc;
    }
    /* the state's bytes go into checkpoints: no uninitialised padding */
    memset(gsl_rng_state(sim->rng), 0, gsl_rng_size(sim->rng));
    gsl_rng_set(sim->rng, scene->seed);
    rc = ms_dem_grow(sim, (size_t)(1.25 * p->expected_particles) + 1024);
    if (rc) {
        ms_sim_free(sim);
        return rc;
    }
    *out = sim;
    return MS_OK;
}

void ms_sim_free(ms_sim *sim)
{
    if (!sim)
        return;
    double *d[] = {sim->x,  sim->y,  sim->z,  sim->vx,  sim->vy,   sim->vz, sim->fx, sim->fy,
                   sim->fz, sim->ux, sim->uz, sim->s,   sim->x0,   sim->y0, sim->z0, sim->rad,
                   sim->mass, sim->held, sim->tcap, sim->zwall};
    for (size_t i = 0; i < sizeof d / sizeof d[0]; i++)
        free(d[i]);
    free(sim->state);
    for (int b = 0; b <= MS_DEM_ACROSS; b++) {
        free(sim->blk[b].pushed);
        free(sim->blk[b].valid);
        free(sim->blk[b].active);
    }
    free(sim->gate_beads);
    free(sim->gate_pairs);
    free(sim->push_mark);
    free(sim->moved);
    free(sim->jumped);
    free(sim->next);
    free(sim->cell);
    free(sim->gen);
    free(sim->sorted);
    free(sim->rank);
    free(sim->ccx);
    free(sim->ccy);
    free(sim->ccz);
    free(sim->slot);
    free(sim->cell_start);
    free(sim->cell_count);
    free(sim->pa);
    free(sim->pb);
    free(sim->ga);
    free(sim->gb);
    for (int t = 0; t < MS_SIM_MAX_WORKERS; t++) {
        free(sim->pshare[t].pa);
        free(sim->pshare[t].pb);
        free(sim->pshare[t].ga);
        free(sim->pshare[t].gb);
    }
    free(sim->head);
    free(sim->stamp);
    free(sim->gate_prof);
    free(sim->front_prof);
    ms_dem_fountain_ws_free(&sim->fountain_ws);
    ms_fields_accel_free(sim->acc);
    ms_fields_accel_free(sim->acc_gate);
    ms_fields_accel_free(sim->acc_front);
    ms_fields_slice_free(sim->slice);
    ms_pool_free(sim->pool);
    if (sim->rng)
        gsl_rng_free(sim->rng);
    if (sim->scheme->free)
        sim->scheme->free(sim->scheme_state);
    if (sim->capture->free)
        sim->capture->free(sim->capture_state);
    free(sim);
}

void ms_sim_set_insertion(ms_sim *sim, int on) { sim->inserting = on; }

int ms_sim_set_workers(ms_sim *sim, unsigned n)
{
    if (n < 1 || n > MS_SIM_MAX_WORKERS)
        return ms_error(MS_ERR_INPUT, "DEM: %u threads in a run (1 to %d)", n, MS_SIM_MAX_WORKERS);
    ms_pool_free(sim->pool);
    sim->pool = NULL;
    return n > 1 ? ms_pool_create(n, &sim->pool) : MS_OK;
}

int ms_sim_add_particle(ms_sim *sim, double x, double y, double z)
{
    const struct ms_plan *p = &sim->plan;
    int in_gate = x < 0.0;
    double zlim = 0.5 * (in_gate ? p->gate_thickness_m : p->thickness_m);
    if (!(x >= -p->gate_length_m && x <= p->length_m && y >= 0.0 && y < p->strip_width_m &&
          fabs(z) <= zlim))
        return ms_error(MS_ERR_INPUT, "DEM: particle at (%g, %g, %g) mm is outside the domain",
                        x * 1e3, y * 1e3, z * 1e3);
    return place(sim, x, y, z, in_gate ? MS_P_GATE : MS_P_MELT);
}

/* ---- the step ----------------------------------------------------------- */

const char *ms_sim_stage_name(int stage)
{
    static const char *const names[MS_SIM_STAGES] = {"insert", "sample", "pairs", "contacts",
                                                      "integrate"};
    return stage >= 0 && stage < MS_SIM_STAGES ? names[stage] : "?";
}

/* Time since *mark goes to stage `st`; *mark moves on. */
static void lap(ms_sim *sim, int st, double *mark)
{
    double t = ms_now_s();
    sim->stage_s[st] += t - *mark;
    *mark = t;
}

/* How far into the melt the shear rate at the frozen surface is read: 1 nm,
 * below any layer spacing of an export (our choice). */
#define MELT_SIDE_M 1e-9

static int lost(const ms_sim *sim, size_t i, const char *why)
{
    return ms_error(MS_ERR_RUN,
                    "DEM: particle %zu %s at t = %.9g s (x = %.6g mm, z = %.6g mm); the step "
                    "(%.3g s) or the stiffness (%.3g N/m) is unstable for this scene",
                    i, why, sim->t, sim->x[i] * 1e3, sim->z[i] * 1e3, sim->plan.time_step_s,
                    sim->plan.stiffness_N_m);
}

/* A thread's share of a pass over the beads: beads lo .. hi - 1. Each
 * bead's work reads what the beads share (the step's slices, the plan)
 * and writes only that bead, so the shares can run at once and the
 * result does not depend on the split. */
struct bead_share {
    size_t lo, hi;
    unsigned long long bead_steps, skipped, euler;
    double worst;                 /* largest wall overlap / d (contacts_walls) */
    int rc;
    char msg[1024];               /* the message of rc, from the thread that ran it */
};

struct bead_job {
    ms_sim *sim;
    int (*fn)(ms_sim *sim, struct bead_share *sh, const void *arg);
    const void *arg;
    unsigned n;
    struct bead_share share[MS_SIM_MAX_WORKERS];
};

static void bead_thread(void *ctx, unsigned t, unsigned n)
{
    struct bead_job *job = ctx;
    (void)n;
    struct bead_share *sh = &job->share[t];
    sh->rc = job->fn(job->sim, sh, job->arg);
    if (sh->rc)
        snprintf(sh->msg, sizeof sh->msg, "%s", ms_error_message());
}

/* fn(sim, share, arg) over every bead, split over the run's threads (one below
 * MS_DEM_SPLIT_MIN_BEADS beads); job->share[0 .. job->n - 1] hold the
 * shares' counts after. Returns the first bead's error, whatever the
 * split. */
static int over_beads(ms_sim *sim, int (*fn)(ms_sim *sim, struct bead_share *sh, const void *arg),
                      const void *arg, struct bead_job *job)
{
    job->sim = sim;
    job->fn = fn;
    job->arg = arg;
    unsigned n = ms_dem_split_threads(sim);
    job->n = n;
    for (unsigned t = 0; t < n; t++) {
        struct bead_share *sh = &job->share[t];
        sh->lo = sim->n * t / n;
        sh->hi = sim->n * (t + 1) / n;
        sh->bead_steps = sh->skipped = sh->euler = 0;
        sh->worst = 0.0;
        sh->rc = MS_OK;
    }
    if (n > 1)
        ms_pool_run(sim->pool, bead_thread, job);
    else
        bead_thread(job, 0, 1);
    for (unsigned t = 0; t < n; t++)
        if (job->share[t].rc)
            return ms_error(job->share[t].rc, "%s", job->share[t].msg);
    return MS_OK;
}

/* The stokes scheme's step ratio for Adams-Bashforth's weights: this
 * step's dt over the one before (every step but the last is the plan's);
 * NAN: no step follows (the final state's capture test). */
struct sample_arg {
    double ratio;
    double dt;                    /* s */
};

/* Adams-Bashforth's extrapolation is taken where it moves a bead by at
 * most this share of the pair-list skin in a step, Euler's step beyond
 * (our choice): where the field jumps in time at a point (a station the
 * front passes) the extrapolation would overshoot by half the jump, and a
 * bead moved by more than the skin within a step's projection could meet
 * a bead the list does not hold. */
#define AB2_MAX_SKIN_SHARE 0.1

static int sample_range(ms_sim *sim, struct bead_share *sh, const void *arg)
{
    const struct sample_arg *a = arg;
    double H = sim->plan.thickness_m;
    int rc;
    for (size_t i = sh->lo; i < sh->hi; i++) {
        if (sim->state[i] == MS_P_FROZEN) {
            sh->skipped++;
            continue;
        }
        sh->bead_steps++;
        if (sim->state[i] == MS_P_GATE) {
            sim->ux[i] = gate_velocity(sim, sim->z[i]);
            sim->uz[i] = 0.0;
            continue;
        }
        struct ms_field_sample fs;
        rc = ms_fields_slice_sample(sim->slice, sim->x[i], sim->z[i], &fs);
        if (rc) {
            char msg[1024];
            snprintf(msg, sizeof msg, "%s", ms_error_message());
            return ms_error(rc, "DEM: particle %zu: %s", i, msg);
        }
        double u_prev = sim->ux[i], w_prev = sim->uz[i];
        sim->ux[i] = fs.u_m_s;
        sim->uz[i] = fs.w_m_s;
        if (sim->positional && !isnan(a->ratio)) {
            /* the stokes scheme's step velocity, Adams-Bashforth's second
             * order from this sample and the last one on the bead's path;
             * Euler's right after an insertion or a jump (no last one) */
            double cu = 0.5 * a->ratio * (fs.u_m_s - u_prev);
            double cw = 0.5 * a->ratio * (fs.w_m_s - w_prev);
            int euler = isnan(u_prev) ||
                        !(sqrt(cu * cu + cw * cw) * a->dt <= AB2_MAX_SKIN_SHARE * sim->plan.skin_m);
            sh->euler += (unsigned long long)euler;
            sim->vx[i] = euler ? fs.u_m_s : fs.u_m_s + cu;
            sim->vz[i] = euler ? fs.w_m_s : fs.w_m_s + cw;
        }
        /* with freezing off the frozen layer is transparent to the beads:
         * neither capture nor a wall (tracer runs) */
        double s_old = sim->s[i];
        sim->s[i] = sim->freezing ? ms_frozen_thickness_m(fs.frozen_fraction, H) : 0.0;
        if (sim->freezing) {
            double e = ms_embedding_depth_m(sim->z[i], sim->rad[i], H, sim->s[i]);
            /* the frozen surface motion this bead has seen over the last
             * step (none right after a jump or insertion) */
            double ds = isnan(s_old) ? 0.0 : sim->s[i] - s_old;
            double gw = NAN, eta = NAN;
            if (e > 0.0) {
                /* the slope on the melt side of the frozen surface: a
                 * surface on a layer node would otherwise read the
                 * frozen interval beyond it (u = 0, no shear) */
                double zs = copysign(ms_frozen_surface_m(H, sim->s[i]) - MELT_SIDE_M, sim->z[i]);
                if ((rc = ms_fields_slice_shear_rate(sim->slice, sim->x[i], zs, &gw)))
                    return rc;
                if (ms_fields_has(sim->fields, MS_Q_VISCOSITY) &&
                    (rc = ms_fields_slice_quantity(sim->slice, MS_Q_VISCOSITY, sim->x[i], zs, &eta)))
                    return rc;
            }
            struct ms_capture_input in = {
                .embed_m = e,
                .radius_m = sim->rad[i],
                .frozen_m = sim->s[i],
                .frozen_speed_m_s = ds / sim->plan.time_step_s,
                .shear_rate_1_s = gw,
                .viscosity_Pa_s = eta,
                .theta = ms_theta_of_shear(sim->scene->theta, gw,
                                           sim->scene->theta_shear_rate_1_s),
                .dt_s = sim->plan.time_step_s,
                .held_m = &sim->held[i],
            };
            if (sim->capture->captured(sim->capture_state, &in)) {
                sim->state[i] = MS_P_FROZEN;
                sim->tcap[i] = sim->t;
                sim->vx[i] = sim->vy[i] = sim->vz[i] = 0.0;
            }
        }
    }
    return MS_OK;
}

/* The samples and capture tests of a step of dt (NAN: of the final state). */
static int sample_and_freeze(ms_sim *sim, double dt)
{
    /* what every bead's sample shares, once per step */
    int rc = ms_fields_slice_set(sim->slice, sim->acc, sim->t);
    if (rc)
        return rc;
    struct bead_job job;
    struct sample_arg sa = {.ratio = dt / sim->plan.time_step_s, .dt = dt};
    rc = over_beads(sim, sample_range, &sa, &job);
    for (unsigned t = 0; t < job.n; t++) {
        sim->bead_steps += job.share[t].bead_steps;
        sim->captured_skipped += job.share[t].skipped;
        sim->euler_steps += job.share[t].euler;
    }
    return rc;
}

/* Walls: gate walls and inlet, mold walls or frozen surfaces (tear-out),
 * the shoulder at the gate exit, the end wall. F = k delta. */
static int walls_range(ms_sim *sim, struct bead_share *sh, const void *arg)
{
    (void)arg;
    const struct ms_plan *p = &sim->plan;
    double H = p->thickness_m, halfG = 0.5 * p->gate_thickness_m, k = p->stiffness_N_m;
    double worst = 0.0; /* largest wall overlap / d this step */
    for (size_t i = sh->lo; i < sh->hi; i++) {
        double z = sim->z[i], sgn = z < 0 ? -1.0 : 1.0, r = sim->rad[i], d = 2.0 * r;
        if (sim->state[i] == MS_P_FROZEN)
            continue;
        if (sim->state[i] == MS_P_GATE) {
            double dz = fabs(z) + r - halfG;
            if (dz > 0) {
                sim->fz[i] -= sgn * k * dz;
                worst = fmax(worst, dz / d);
            }
            double dx = -p->gate_length_m - (sim->x[i] - r);
            if (dx > 0) {
                sim->fx[i] += k * dx;
                worst = fmax(worst, dx / d);
            }
            continue;
        }
        /* a bead not captured and touching the frozen surface (or the mold
         * wall where there is none) is pushed back into the melt */
        double e = ms_embedding_depth_m(z, r, H, sim->s[i]);
        if (e > 0) {
            sim->fz[i] -= sgn * k * e;
            if (!sim->freezing) /* else the capture rule's embedding */
                worst = fmax(worst, e / d);
        }
        if (sim->x[i] < r && fabs(z) > halfG) {
            sim->fx[i] += k * (r - sim->x[i]);
            worst = fmax(worst, (r - sim->x[i]) / d);
        }
        double de = sim->x[i] + r - p->length_m;
        if (de > 0) {
            sim->fx[i] -= k * de;
            worst = fmax(worst, de / d);
        }
    }
    sh->worst = worst;
    return MS_OK;
}

static void contacts_walls(ms_sim *sim)
{
    struct bead_job job;
    over_beads(sim, walls_range, NULL, &job);
    for (unsigned t = 0; t < job.n; t++)
        sim->max_wall_overlap = fmax(sim->max_wall_overlap, job.share[t].worst);
}

/* Closest a bead's centre comes to a wall: its radius, 0 for tracers. */
static double margin(const ms_sim *sim, size_t i)
{
    return sim->tracer ? 0.0 : sim->rad[i];
}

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
        forget_last_sample(sim, i);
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

static double zwall_of(const ms_sim *sim, size_t i);

/* The stokes scheme's gate beads, whose shear is the inlet's times ratio^2:
 * the first m - 1 of their plan.gate_substeps steps of dt / m (advection
 * on the gate profile at the bead's layer, then overlaps and walls
 * projected out among the gate beads still in the gate); the last is
 * integrate's and project's, with every bead. A bead past the gate exit
 * (x >= 0) goes on on its layer and leaves the gate in integrate, as a
 * bead that crossed within one step always did. A gate bead moved by
 * skin/2 asks for a rebuild, as integrate's beads do. */
static int gate_substeps(ms_sim *sim, double dt)
{
    unsigned m = sim->plan.gate_substeps;
    if (m < 2 || sim->tracer)
        return MS_OK;
    size_t ng = 0;
    for (size_t i = 0; i < sim->n; i++)
        if (sim->state[i] == MS_P_GATE)
            sim->gate_beads[ng++] = (int32_t)i;
    if (ng == 0)
        return MS_OK;
    double h = dt / (double)m;
    for (size_t k = 0; k < ng; k++)
        sim->zwall[sim->gate_beads[k]] = zwall_of(sim, (size_t)sim->gate_beads[k]);
    for (unsigned q = 1; q < m; q++) {
        size_t in = 0; /* the beads still in the gate, first */
        for (size_t k = 0; k < ng; k++) {
            int32_t i = sim->gate_beads[k];
            sim->x[i] += gate_velocity(sim, sim->z[i]) * h;
            if (sim->x[i] < 0.0) {
                sim->gate_beads[k] = sim->gate_beads[in];
                sim->gate_beads[in++] = i;
            }
        }
        int rc = sim->contacts ? ms_dem_project_gate(sim, sim->gate_beads, in) : MS_OK;
        if (rc)
            return rc;
        sim->gate_substeps++;
    }
    for (size_t k = 0; k < ng && sim->contacts && !sim->rebuild; k++)
        sim->rebuild = ms_dem_past_half_skin(sim, (size_t)sim->gate_beads[k]);
    return MS_OK;
}

/* What the velocities of a step read besides the beads. */
struct velocity_arg {
    double dt;                    /* s */
};

/* The step's velocity of beads lo .. hi - 1 into vx, vy, vz: the stokes
 * scheme's sampled flow (Adams-Bashforth's in the cavity, from
 * sample_range; the gate profile at the layer for a gate bead's last
 * substep), the method's flow plus mobility times force. Each reads only
 * its own bead, so they are computed before the moves, at once. */
static int velocity_range(ms_sim *sim, struct bead_share *sh, const void *arg)
{
    const struct velocity_arg *a = arg;
    for (size_t i = sh->lo; i < sh->hi; i++) {
        if (sim->state[i] == MS_P_FROZEN)
            continue;
        double v[3];
        if (sim->positional) {
            /* a cavity bead's from its samples (sample_range) */
            v[0] = sim->state[i] == MS_P_MELT ? sim->vx[i] : sim->ux[i];
            v[1] = 0.0;
            v[2] = sim->state[i] == MS_P_MELT ? sim->vz[i] : sim->uz[i];
            if (sim->state[i] == MS_P_GATE && sim->plan.gate_substeps > 1)
                v[0] = gate_velocity(sim, sim->z[i]); /* on the layer the substeps left it at */
        } else {
            struct ms_scheme_input in = {.dt_s = a->dt, .mass_kg = sim->mass[i],
                                         .radius_m = sim->rad[i], .viscosity_Pa_s = NAN,
                                         .shear_rate_1_s = NAN};
            double mob = sim->scheme->mobility(sim->scheme_state, &in);
            v[0] = sim->ux[i] + mob * sim->fx[i];
            v[1] = mob * sim->fy[i];
            v[2] = sim->uz[i] + mob * sim->fz[i];
        }
        sim->vx[i] = v[0];
        sim->vy[i] = v[1];
        sim->vz[i] = v[2];
    }
    return MS_OK;
}

static int integrate(ms_sim *sim, double dt)
{
    const struct ms_plan *p = &sim->plan;
    double t1 = sim->t + dt, ws = p->strip_width_m;
    double H = p->thickness_m, halfH = 0.5 * H, halfG = 0.5 * p->gate_thickness_m;
    double xf = ms_fields_front_x(sim->fields, t1);
    int front_ready = 0, rc;
    double front_surface = halfH;
    struct velocity_arg va = {.dt = dt};
    struct bead_job job;
    if ((rc = over_beads(sim, velocity_range, &va, &job)))
        return rc;
    /* the moves, in bead order: a jump looks for a free spot among the
     * beads moved before it */
    sim->njumped = 0;
    for (size_t i = 0; i < sim->n; i++) {
        if (sim->state[i] == MS_P_FROZEN)
            continue;
        double x_old = sim->x[i], z_old = sim->z[i];
        double v[3] = {sim->vx[i], sim->vy[i], sim->vz[i]};
        double h = dt; /* this bead's step: a gate bead's last substep in the stokes scheme */
        if (sim->positional && sim->state[i] == MS_P_GATE && sim->plan.gate_substeps > 1)
            h = dt / (double)sim->plan.gate_substeps;
        sim->x[i] += v[0] * h;
        double y = sim->y[i] + v[1] * h;
        if (y >= ws)
            y -= ws;
        else if (y < 0.0)
            y += ws;
        sim->y[i] = y;
        sim->z[i] += v[2] * h;
        if (!isfinite(sim->x[i]) || !isfinite(sim->y[i]) || !isfinite(sim->z[i]))
            return lost(sim, i, "reached a non-finite position");

        if (sim->state[i] == MS_P_GATE) {
            if (sim->x[i] < -p->gate_length_m - 2.0 * sim->rad[i])
                return lost(sim, i, "left the gate backwards");
            if (fabs(sim->z[i]) > halfG)
                return lost(sim, i, "went through a gate wall");
            if (sim->x[i] < 0.0)
                continue;
            /* gate exit: equal-stream-function layer, a radius off the
             * wall or frozen surface */
            double lim = ms_frozen_surface_m(H, sim->s0) - margin(sim, i);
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
                double xc = fabs(zk) > halfG ? fmax(sim->x[i], margin(sim, i)) : sim->x[i];
                placed = place_jump(sim, i, xc, zk, 0);
                if (placed && k > 0)
                    sim->exits_off_layer++;
            }
            if (!placed) {
                sim->x[i] = DEFER_X_M;
                sim->deferred_moves++;
                continue;
            }
            sim->state[i] = MS_P_MELT;
            sim->s[i] = NAN;
            sim->gate_exits++;
            /* a fountain move put off below goes back here, not into the gate */
            x_old = sim->x[i];
            z_old = sim->z[i];
        }
        else if (sim->x[i] < 0.0) {
            /* pushed back through the gate exit by a contact: back into
             * the gate, on the same stream function */
            double zg = sim->z[i] / sim->gate_ratio, lim = halfG - margin(sim, i);
            if (!place_jump(sim, i, sim->x[i], fmax(-lim, fmin(lim, zg)), 1)) {
                sim->x[i] = 0.0; /* stays at the gate exit, in the cavity */
                sim->deferred_moves++;
            } else {
                sim->state[i] = MS_P_GATE;
                sim->gate_exits--;
                continue;
            }
        }
        /* the front a bead meets: the export's, or the end wall a radius
         * ahead once the front is within a radius of it (the melt there
         * turns towards the mold walls, it does not press beads into the
         * end wall) */
        double x_meet = fmin(xf, p->length_m - margin(sim, i));
        if (sim->x[i] > x_meet) {
            if (sim->scene->fountain && !sim->has_w) {
                if (!front_ready) {
                    double f_front;
                    rc = ms_fields_profile(sim->fields, sim->acc_front, t1, xf, sim->front_prof);
                    if (!rc)
                        rc = ms_fields_frozen(sim->fields, sim->acc_front, t1, xf, &f_front);
                    if (rc)
                        return rc;
                    /* deposited beads start outside the frozen surface */
                    front_surface = sim->freezing
                                        ? ms_frozen_surface_m(H, ms_frozen_thickness_m(f_front, H))
                                        : halfH;
                    front_ready = 1;
                }
                double zd = ms_dem_fountain_map(&sim->fountain_ws, sim->zeta, sim->front_prof,
                                                sim->nl, H, sim->z[i]);
                double lim = front_surface - margin(sim, i);
                double xn = x_meet;
                if (xn < margin(sim, i)) /* a front not yet a radius past the shoulder */
                    lim = fmin(lim, halfG - margin(sim, i));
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
                    if (fabs(z_old) > halfG - margin(sim, i))
                        x_hold = fmax(x_hold, fmin(x_old, margin(sim, i)));
                    sim->x[i] = x_hold;
                    sim->z[i] = z_old;
                    sim->deferred_moves++;
                }
            } else {
                sim->x[i] = x_meet;
                forget_last_sample(sim, i);
                if (!sim->moved[i])
                    sim->jumped[sim->njumped++] = (int32_t)i;
                sim->moved[i] = 1;
            }
        }
        /* a bead ahead of the front was put back on it above */
        if (fabs(sim->z[i]) > halfH)
            return lost(sim, i, "went through a mold wall");
        if (sim->x[i] > p->length_m)
            return lost(sim, i, "went through the end wall");
        if (sim->contacts && !sim->moved[i] && ms_dem_past_half_skin(sim, i))
            sim->rebuild = 1;
    }
    return MS_OK;
}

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
static double zwall_of(const ms_sim *sim, size_t i)
{
    const struct ms_plan *p = &sim->plan;
    double r = margin(sim, i);
    if (sim->state[i] == MS_P_GATE)
        return 0.5 * p->gate_thickness_m - r;
    double s = isnan(sim->s[i]) ? 0.0 : sim->s[i];
    return max2(0.0, ms_frozen_surface_m(p->thickness_m, s) - r);
}

/* zwall_of of beads lo .. hi - 1. */
static int zwall_range(ms_sim *sim, struct bead_share *sh, const void *arg)
{
    (void)arg;
    for (size_t i = sh->lo; i < sh->hi; i++)
        sim->zwall[i] = zwall_of(sim, i);
    return MS_OK;
}

/* zwall_of of every bead, once a step. */
static void clamp_walls_prepare(ms_sim *sim)
{
    struct bead_job job;
    over_beads(sim, zwall_range, NULL, &job);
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
static int clamp_range(ms_sim *sim, struct bead_share *sh, const void *arg)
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
    struct bead_job job;
    over_beads(sim, clamp_range, NULL, &job);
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

/* The stokes scheme's contacts: the pair list made current for the
 * advected positions (a step may move beads by more than the skin allows
 * between rebuilds: the rebuild is done here, before the overlaps are
 * looked for), then Gauss-Seidel sweeps of pair and wall projections until
 * every overlap is below MS_STOKES_OVERLAP_TOL of the contact distance or
 * MS_STOKES_SWEEPS have run; the overlap left is measured over every pair
 * of the list. A bead the sweeps move by skin/2 asks for a rebuild at the
 * start of the next step. */
static int project(ms_sim *sim)
{
    int rc;
    if (sim->contacts && sim->rebuild && (rc = ms_dem_pairs_rebuild(sim)))
        return rc;
    if (sim->contacts && (rc = ms_dem_pairs_refresh_moved(sim)))
        return rc;
    if (!sim->contacts)
        for (size_t k = 0; k < sim->njumped; k++)
            sim->moved[sim->jumped[k]] = 0;
    if (sim->tracer)
        return MS_OK; /* no walls, no contacts */
    size_t touching = 0;
    /* a full sweep (every pair, the near ones listed) first and every
     * MS_STOKES_FULL_EVERY sweeps, the listed ones in between; done when a
     * full sweep finds every overlap below the tolerance (a sweep over the
     * listed pairs alone can miss a pair the sweeps pushed together) */
    int full = 1;
    clamp_walls_prepare(sim);
    for (int b = 0; b < MS_DEM_BLOCKS; b++)
        sim->blk[b].npushed = 0;
    memset(sim->push_mark, 0, sim->n);
    for (int k = 0; k < MS_STOKES_SWEEPS; k++) {
        double worst = 0.0;
        if (sim->contacts) {
            worst = ms_dem_project_pairs(
                sim, k == 0 ? MS_PROJECT_START : full ? MS_PROJECT_FIRST : MS_PROJECT_ACTIVE,
                &touching);
            if (worst < 0.0)
                return ms_error(MS_ERR_NOMEM, "DEM: out of memory for %zu contact pairs",
                                sim->npairs);
        }
        if (k == 0) {
            sim->ncontacts = touching;
            clamp_walls(sim);
        } else {
            clamp_pushed(sim);
        }
        sim->sweeps++;
        if (worst < MS_STOKES_OVERLAP_TOL) {
            if (full)
                break;
            full = 1;
        } else {
            full = (k + 1) % MS_STOKES_FULL_EVERY == 0;
        }
    }
    if (sim->contacts) {
        sim->max_overlap =
            fmax(sim->max_overlap, ms_dem_project_pairs(sim, MS_PROJECT_MEASURE, &touching));
        for (size_t i = 0; i < sim->n && !sim->rebuild; i++)
            sim->rebuild = ms_dem_past_half_skin(sim, i);
    }
    return MS_OK;
}

/* A guard that stays on: two beads more than MS_RUN_MAX_OVERLAP of d into
 * each other mean the step or the stiffness cannot hold this scene. */
static int overlap_guard(const ms_sim *sim)
{
    size_t i = (size_t)sim->bad_a, j = (size_t)sim->bad_b;
    const struct ms_plan *p = &sim->plan;
    return ms_error(MS_ERR_RUN,
                    "DEM: beads %zu and %zu overlap %.0f %% of d (limit %.0f %%) at t = %.9g s, "
                    "x = %.6g mm, z = %.6g mm; dt = %.3g s, stable step sqrt(m/k) = %.3g s (k = "
                    "%.3g N/m): lower [numerics] time_step_s or raise the stiffness (0 = the rule)",
                    i, j, 100 * sim->max_overlap, 100 * MS_RUN_MAX_OVERLAP, sim->t, sim->x[i] * 1e3,
                    sim->z[i] * 1e3, p->time_step_s, sqrt(p->particle_mass_kg / p->stiffness_N_m),
                    p->stiffness_N_m);
}

int ms_sim_done(const ms_sim *sim)
{
    return sim->step >= sim->plan.steps;
}

int ms_sim_step(ms_sim *sim)
{
    if (ms_sim_done(sim))
        return MS_OK;
    if (ms_stop_signal())
        return ms_error(MS_ERR_STOPPED,
                        "stopped (signal %d) at t = %.6g s of %.6g s, after %lu of %lu steps, "
                        "%zu beads inserted; nothing was written",
                        ms_stop_signal(), sim->t, sim->plan.end_time_s, sim->step, sim->plan.steps,
                        sim->n);
    /* the last step ends exactly at the end time */
    double t1 = sim->plan.start_time_s + (double)(sim->step + 1) * sim->plan.time_step_s;
    if (sim->step + 1 == sim->plan.steps || t1 > sim->plan.end_time_s)
        t1 = sim->plan.end_time_s;
    double dt = t1 - sim->t, mark = ms_now_s();
    int rc;

    if (sim->contacts && sim->rebuild && (rc = ms_dem_pairs_rebuild(sim)))
        return rc;
    lap(sim, MS_STAGE_PAIRS, &mark);
    if ((rc = gate_prepare(sim)))
        return rc;
    if (!sim->started) {
        sim->started = 1;
        if (sim->inserting && (rc = initial_fill(sim)))
            return rc;
    }
    if (sim->inserting && (rc = insert_step(sim, dt)))
        return rc;
    lap(sim, MS_STAGE_INSERT, &mark);
    if ((rc = sample_and_freeze(sim, dt)))
        return rc;
    lap(sim, MS_STAGE_SAMPLE, &mark);
    memset(sim->fx, 0, sim->n * sizeof *sim->fx);
    memset(sim->fy, 0, sim->n * sizeof *sim->fy);
    memset(sim->fz, 0, sim->n * sizeof *sim->fz);
    sim->ncontacts = 0;
    if (sim->contacts && !sim->positional && (rc = ms_dem_contacts_pairs(sim)))
        return rc;
    if (!sim->tracer && !sim->positional)
        contacts_walls(sim);
    lap(sim, MS_STAGE_CONTACTS, &mark);
    if (sim->bad_a >= 0)
        return overlap_guard(sim);
    if (sim->positional && (rc = gate_substeps(sim, dt)))
        return rc;
    if ((rc = integrate(sim, dt)))
        return rc;
    lap(sim, MS_STAGE_INTEGRATE, &mark);
    if (sim->positional) {
        rc = project(sim);
        lap(sim, MS_STAGE_CONTACTS, &mark);
        if (rc)
            return rc;
    } else if (!sim->contacts) {
        for (size_t k = 0; k < sim->njumped; k++)
            sim->moved[sim->jumped[k]] = 0;
    } else if (!sim->rebuild && (rc = ms_dem_pairs_refresh_moved(sim))) {
        return rc;
    }
    lap(sim, MS_STAGE_PAIRS, &mark);
    if (!sim->positional && sim->contacts && sim->cap_due && sim->scene->overlap_cap > 0) {
        /* the method's springs let beads held against the flow sink into
         * each other (docs/method.md): overlaps beyond the cap go back to it */
        unsigned long long before = sim->overlap_caps;
        ms_dem_cap_overlaps(sim, sim->scene->overlap_cap);
        for (size_t i = 0; i < sim->n && sim->overlap_caps > before && !sim->rebuild; i++)
            sim->rebuild = ms_dem_past_half_skin(sim, i);
        lap(sim, MS_STAGE_CONTACTS, &mark);
    }
    sim->cap_due = 0;
    sim->t = t1;
    sim->step++;
    /* the final state obeys the capture rule too */
    if (ms_sim_done(sim) && (rc = sample_and_freeze(sim, NAN)))
        return rc;
    atomic_store_explicit(&sim->pub_t, sim->t, memory_order_relaxed);
    atomic_store_explicit(&sim->pub_bead_steps, sim->bead_steps, memory_order_relaxed);
    atomic_store_explicit(&sim->pub_n, sim->n, memory_order_relaxed);
    return MS_OK;
}

int ms_sim_measure_cost(const struct ms_scene *scene, const ms_fields *fields, double wall_s,
                        double *ns, unsigned long long *bead_steps, unsigned long *steps)
{
    ms_sim *sim;
    *ns = NAN;
    *bead_steps = 0;
    *steps = 0;
    int rc = ms_sim_create(scene, fields, &sim);
    if (rc)
        return rc;
    clock_t c0 = clock();
    double w0 = ms_now_s();
    while (!rc && !ms_sim_done(sim) && (ms_now_s() - w0 < wall_s || sim->bead_steps == 0))
        rc = ms_sim_step(sim);
    double cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
    if (!rc && sim->bead_steps > 0)
        *ns = 1e9 * cpu / (double)sim->bead_steps;
    *bead_steps = sim->bead_steps;
    *steps = sim->step;
    ms_sim_free(sim);
    return rc;
}

void ms_sim_progress(const ms_sim *sim, double *t_s, size_t *beads,
                     unsigned long long *bead_steps)
{
    /* (the atomics are only read: a const object is fine) */
    ms_sim *s = (ms_sim *)sim;
    *t_s = atomic_load_explicit(&s->pub_t, memory_order_relaxed);
    *beads = atomic_load_explicit(&s->pub_n, memory_order_relaxed);
    *bead_steps = atomic_load_explicit(&s->pub_bead_steps, memory_order_relaxed);
}

int ms_sim_run(ms_sim *sim)
{
    while (!ms_sim_done(sim)) {
        int rc = ms_sim_step(sim);
        if (rc)
            return rc;
    }
    return MS_OK;
}

int ms_sim_run_until(ms_sim *sim, double t_s)
{
    while (!ms_sim_done(sim) && sim->t < t_s) {
        int rc = ms_sim_step(sim);
        if (rc)
            return rc;
    }
    return MS_OK;
}

/* ---- read-out ------------------------------------------------------------ */

double ms_sim_time_s(const ms_sim *sim) { return sim->t; }
double ms_sim_front_x_m(const ms_sim *sim) { return ms_fields_front_x(sim->fields, sim->t); }
const struct ms_plan *ms_sim_plan(const ms_sim *sim) { return &sim->plan; }
const struct ms_scene *ms_sim_scene(const ms_sim *sim) { return sim->scene; }
size_t ms_sim_count(const ms_sim *sim) { return sim->n; }

void ms_sim_particle(const ms_sim *sim, size_t i, struct ms_particle *p)
{
    p->x_m = sim->x[i];
    p->y_m = sim->y[i];
    p->z_m = sim->z[i];
    p->vx_m_s = sim->vx[i];
    p->vy_m_s = sim->vy[i];
    p->vz_m_s = sim->vz[i];
    p->radius_m = sim->rad[i];
    p->state = (enum ms_particle_state)sim->state[i];
    p->capture_time_s = sim->tcap[i];
}

int ms_sim_counts(const ms_sim *sim, struct ms_sim_counts *c)
{
    memset(c, 0, sizeof *c);
    c->inserted = sim->n;
    for (size_t i = 0; i < sim->n; i++) {
        switch (sim->state[i]) {
        case MS_P_GATE: c->in_gate++; break;
        case MS_P_MELT: c->in_melt++; break;
        case MS_P_FROZEN: c->frozen++; break;
        default: break;
        }
    }
    c->fountain_moves = sim->fountain_moves;
    c->gate_exits = sim->gate_exits;
    c->deferred = sim->deferred;
    c->deferred_moves = sim->deferred_moves;
    c->exits_off_layer = sim->exits_off_layer;
    c->max_overlap_ratio = sim->max_overlap;
    c->max_overlap_t_s = sim->max_overlap_t;
    c->max_overlap_x_m = sim->max_overlap_x;
    c->overlap_caps = sim->overlap_caps;
    c->max_wall_overlap_ratio = sim->max_wall_overlap;
    c->steps = sim->step;
    c->pair_rebuilds = sim->rebuilds;
    c->contacts_per_particle = sim->n ? 2.0 * (double)sim->ncontacts / (double)sim->n : 0.0;
    c->bead_steps = sim->bead_steps;
    c->captured_skipped = sim->captured_skipped;
    c->sweeps = sim->sweeps;
    c->gate_substeps = sim->gate_substeps;
    c->euler_steps = sim->euler_steps;
    memcpy(c->stage_s, sim->stage_s, sizeof c->stage_s);
    return MS_OK;
}
