/* moldseg — the DEM pass (see include/moldseg/dem.h): a simulation's life
 * cycle, its step pipeline and its read-out.
 *
 * One step, top to bottom (ms_sim_step):
 *   pair list → gate → insert → sample field and capture → the scheme's
 *   forces → its moves (gate substeps beside the velocities and advection;
 *   gate exit, fountain) → its overlap
 *   resolution and pair-list refresh → stats
 * Files: gate.c (gate profile, insertion), skin.c (the bead-skin
 * interaction: what a reading of the frozen layer is told, what follows),
 * moves.c (advection, gate exit, fountain), passes.c (the passes over the
 * beads on the run's threads), neighbours.c (cells, pairs, blocks),
 * project.c (the overlap projection), scheme_*.c and capture_*.c (the
 * exchangeable parts, listed in parts.c; tearout.c the balance), beads.c
 * (the table of per-bead arrays), plan.c (derived numbers), checkpoint.c.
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


/* ---- life cycle -------------------------------------------------------- */

int ms_sim_create(const struct ms_scene *scene, const ms_fields *fields, ms_sim **out)
{
    *out = NULL;
    /* GSL's default error handler aborts; the library never does. */
    gsl_set_error_handler_off();
    int rc = ms_scene_validate(scene);
    if (rc)
        return rc;
    /* aligned as its blocks ask (sizeof is a multiple of the alignment, as
     * aligned_alloc needs) */
    ms_sim *sim = aligned_alloc(_Alignof(ms_sim), sizeof *sim);
    if (!sim)
        return ms_error(MS_ERR_NOMEM, "DEM: out of memory");
    memset(sim, 0, sizeof *sim);
    sim->moves_before = SIZE_MAX;
    sim->scene = scene;
    sim->fields = fields;
    /* the plan refuses unknown parts */
    if ((rc = ms_dem_plan(scene, fields, &sim->plan))) {
        free(sim);
        return rc;
    }
    const struct ms_scheme *scheme = sim->scheme = ms_scheme_find(scene->scheme);
    const struct ms_capture_rule *capture = sim->capture = ms_capture_find(scene->capture);
    const struct ms_plan *p = &sim->plan;
    if ((scheme->create && (rc = scheme->create(p, scene, &sim->scheme_state))) ||
        (capture->create && (rc = capture->create(p, scene, &sim->capture_state)))) {
        ms_sim_free(sim);
        return rc;
    }
    sim->tracer = scene->tracer;
    sim->contacts = scene->contacts && !scene->tracer;
    sim->freezing = scene->freezing && !scene->tracer;
    /* a frozen wall reads every bead's frozen thickness (its walls) */
    sim->surface_skip = sim->freezing && !sim->capture->frozen_wall;
    sim->has_w = ms_fields_has_w(fields);
    sim->front_viscosity = ms_dem_front_viscosity_Pa_s(scene);
    sim->t = p->start_time_s;
    atomic_store_explicit(&sim->pub_t, sim->t, memory_order_relaxed);
    sim->inserting = 1;
    sim->rebuild = 1;
    sim->epoch = 1; /* stamps start at 0: every cell empty */
    sim->nl = ms_fields_n_layers(fields);
    sim->zeta = ms_fields_layers(fields);
    sim->rmax = 0.5 * p->diameter_max_m;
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
    sim->positional = scheme->step->positional;
    sim->range_pairs = ms_dem_pick_pairs(scene->simd);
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

static void share_counts_free(ms_sim *sim)
{
    for (unsigned t = 0; t < 2; t++) {
        free(sim->share_count[t]);
        sim->share_count[t] = NULL;
    }
}

void ms_sim_free(ms_sim *sim)
{
    if (!sim)
        return;
    ms_dem_beads_free(sim);
    for (int b = 0; b <= MS_DEM_ACROSS; b++) {
        free(sim->blk[b].valid);
        free(sim->vshare.list[b]);
        free(sim->blk[b].active);
    }
    free(sim->inlet_near);
    free(sim->gate_pairs);
    free(sim->gate_bin_start);
    free(sim->chunks);
    free(sim->cell_start);
    free(sim->cell_count);
    share_counts_free(sim);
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
    share_counts_free(sim);
    if (n < 2)
        return MS_OK;
    /* the cell sort's counts of its second share (zero between rebuilds;
     * the sort takes two shares at most) */
    size_t ncell = sim->ncx * sim->ncy * sim->ncz;
    if (!(sim->share_count[1] = calloc(ncell, sizeof *sim->share_count[1])))
        return ms_error(MS_ERR_NOMEM, "DEM: out of memory for the cells of %u threads", n);
    return ms_pool_create(n, &sim->pool);
}

/* ---- the step ----------------------------------------------------------- */

const char *ms_sim_stage_name(int stage)
{
    static const char *const names[MS_SIM_STAGES] = {"insert", "sample", "pairs", "contacts",
                                                      "integrate"};
    return stage >= 0 && stage < MS_SIM_STAGES ? names[stage] : "?";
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

static int sample_range(ms_sim *sim, struct ms_dem_share *sh, const void *arg)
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
            sim->ux[i] = ms_dem_gate_velocity(sim, sim->z[i]);
            sim->uz[i] = 0.0;
            continue;
        }
        struct ms_field_sample fs;
        /* a bead surely clear of the frozen surface by more than the
         * margin (with the largest frozen fraction around its x) needs
         * neither its frozen thickness nor a capture test: every rule
         * answers free for e <= 0 and keeps no memory (held 0). Its s is
         * marked unread (-inf); should it meet the surface at the next
         * step (a miss, counted), its frozen speed there is taken as
         * after a jump (0). */
        double r = sim->rad[i], fb = sim->surface_skip
                                         ? ms_fields_slice_frozen_bound(sim->slice, sim->x[i])
                                         : NAN;
        int far = fabs(sim->z[i]) + r + MS_SURFACE_SKIP_MARGIN * 2.0 * r <
                  ms_frozen_surface_m(H, ms_frozen_thickness_m(fb, H));
        rc = far ? ms_fields_slice_velocity(sim->slice, sim->x[i], sim->z[i], &fs.u_m_s,
                                            &fs.w_m_s)
                 : ms_fields_slice_sample(sim->slice, sim->x[i], sim->z[i], &fs);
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
        if (far) {
            sim->s[i] = -INFINITY;
            sim->held[i] = 0.0;
            sh->surface_skipped++;
            continue;
        }
        /* with freezing off the frozen layer is transparent to the beads:
         * neither capture nor a wall (tracer runs) */
        double s_old = sim->s[i];
        sim->s[i] = sim->freezing ? ms_frozen_thickness_m(fs.frozen_fraction, H) : 0.0;
        if (s_old == -INFINITY) {
            sh->surface_misses += ms_embedding_depth_m(sim->z[i], r, H, sim->s[i]) > 0.0;
            s_old = NAN;
        }
        if (sim->freezing && (rc = ms_dem_skin_test(sim, i, s_old, isnan(a->ratio))))
            return rc;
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
    struct ms_dem_bead_job job;
    struct sample_arg sa = {.ratio = dt / sim->plan.time_step_s, .dt = dt};
    rc = ms_dem_over_beads(sim, sample_range, &sa, &job);
    for (unsigned t = 0; t < job.n; t++) {
        sim->bead_steps += job.share[t].bead_steps;
        sim->captured_skipped += job.share[t].skipped;
        sim->euler_steps += job.share[t].euler;
        sim->surface_skipped += job.share[t].surface_skipped;
        sim->surface_misses += job.share[t].surface_misses;
    }
    return rc;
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
                    (size_t)sim->id[i], (size_t)sim->id[j], 100 * sim->max_overlap,
                    100 * MS_RUN_MAX_OVERLAP, sim->t, sim->x[i] * 1e3, sim->z[i] * 1e3,
                    p->time_step_s, sqrt(p->particle_mass_kg / p->stiffness_N_m),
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

    const struct ms_dem_step *st = sim->scheme->step;
    if (sim->contacts && sim->rebuild && (rc = ms_dem_pairs_rebuild(sim)))
        return rc;
    ms_dem_lap(sim, MS_STAGE_PAIRS, &mark);
    if ((rc = ms_dem_gate_prepare(sim)))
        return rc;
    if (!sim->started) {
        sim->started = 1;
        if (sim->inserting && (rc = ms_dem_initial_fill(sim)))
            return rc;
    }
    if (sim->inserting && (rc = ms_dem_insert_step(sim, dt)))
        return rc;
    ms_dem_lap(sim, MS_STAGE_INSERT, &mark);
    if ((rc = sample_and_freeze(sim, dt)))
        return rc;
    ms_dem_lap(sim, MS_STAGE_SAMPLE, &mark);
    sim->ncontacts = 0;
    if (st->forces && (rc = st->forces(sim)))
        return rc;
    ms_dem_lap(sim, MS_STAGE_CONTACTS, &mark);
    if (sim->bad_a >= 0)
        return overlap_guard(sim);
    if ((rc = ms_dem_integrate(sim, dt)))
        return rc;
    ms_dem_lap(sim, MS_STAGE_INTEGRATE, &mark);
    if ((rc = st->after_moves(sim, &mark)))
        return rc;
    ms_dem_lap(sim, MS_STAGE_PAIRS, &mark);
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

void ms_sim_particle(const ms_sim *sim, size_t k, struct ms_particle *p)
{
    size_t i = sim->at[k];
    p->x_m = sim->x[i];
    p->y_m = sim->y[i];
    p->z_m = sim->z[i];
    p->vx_m_s = sim->vx[i];
    p->vy_m_s = sim->vy[i];
    p->vz_m_s = sim->vz[i];
    p->radius_m = sim->rad[i];
    p->state = (enum ms_particle_state)sim->state[i];
    p->capture_time_s = sim->tcap[i];
    p->tears = sim->tears[i];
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
    c->surface_skipped = sim->surface_skipped;
    c->surface_misses = sim->surface_misses;
    memcpy(c->stage_s, sim->stage_s, sizeof c->stage_s);
    return MS_OK;
}
