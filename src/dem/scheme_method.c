/* moldseg — the method's scheme (the published study, "Development of
 * injection molding simulation algorithms that take into account
 * segregation"; docs/method.md): a bead takes the local flow velocity
 * every step plus what the contact force adds over the step, v = u_f +
 * F dt / m; linear springs F = k delta between beads and with the walls;
 * the step of Eq. (2), dt = 0.3 sqrt(m / k); overlaps beyond the cap moved
 * back to it after the moves. */
#include "dem/sim_private.h"

#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <math.h>
#include <string.h>

/* The method's drag: the bead takes the local flow velocity every step,
 * plus what the contact force adds over the step: v = u_f + F dt / m. */
static double method_mobility(void *state, const struct ms_scheme_input *in)
{
    (void)state;
    return in->dt_s / in->mass_kg;
}

/* Eq. (2) of the study: dt = 0.3 sqrt(m / k). */
static double method_time_step(const struct ms_plan *p, const struct ms_scene *s)
{
    (void)s;
    return ms_time_step_rule(p->particle_mass_kg, p->stiffness_N_m);
}

/* Settings that would run but give numbers that mean nothing. */
static int method_check(const struct ms_plan *p, const struct ms_scene *s, const char *where)
{
    const char *scheme = s->scheme;
    /* explicit spring and drag: a contact between two free beads
     * changes by a factor 1 - 2 k dt^2 / m per step; stable below
     * sqrt(m / k) */
    double stable = sqrt(p->particle_mass_kg / p->stiffness_N_m);
    if (p->time_step_s > stable)
        return ms_error(MS_ERR_INPUT,
                        "%s: dt = %.3g s is above the stable step sqrt(m/k) = %.3g s of the "
                        "%s scheme (k = %.3g N/m, m = %.3g kg); Eq. 2 gives %.3g s: use "
                        "time_step_s = 0 or below %.3g s",
                        where, p->time_step_s, stable, scheme, p->stiffness_N_m,
                        p->particle_mass_kg, MS_TIME_STEP_FACTOR * stable, stable);
    /* a collision at v_c sinks v_c sqrt(m / k) into a contact */
    double ov = p->characteristic_speed_m_s * stable / p->diameter_m;
    if (ov > MS_MAX_OVERLAP_AT_VC)
        return ms_error(MS_ERR_INPUT,
                        "%s: k = %.3g N/m lets a collision at v_c = %.3g m/s overlap %.2g d "
                        "(above %.2f d): beads would pass through each other; use "
                        "stiffness_N_m = 0 (the rule gives %.3g N/m) or at least %.3g N/m",
                        where, p->stiffness_N_m, p->characteristic_speed_m_s, ov,
                        MS_MAX_OVERLAP_AT_VC,
                        ms_stiffness_rule(p->particle_mass_kg, p->characteristic_speed_m_s,
                                          p->diameter_m),
                        p->particle_mass_kg * pow(p->characteristic_speed_m_s /
                                                      (MS_MAX_OVERLAP_AT_VC * p->diameter_m),
                                                  2));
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

/* Block b's forces (MS_DEM_ACROSS: the pairs across), from its valid
 * list in pair order. pair_force leaves a pair of the gate and the cavity
 * alone, which the list does not hold: the same forces as every pair of
 * the list in order. */
static void force_block(ms_sim *sim, int b, void *ctx)
{
    (void)ctx;
    struct ms_dem_block *B = &sim->blk[b];
    B->found = (struct ms_dem_found){.max_overlap = sim->max_overlap, .bad_a = -1, .bad_b = -1};
    for (size_t k = 0; k < B->nvalid; k++)
        pair_force(sim, &B->found, (size_t)B->valid[k].i, (size_t)B->valid[k].j);
}

/* Bead-bead forces of the valid pairs into fx, fy, fz (the valid lists in
 * one pass, the blocks at once on the run's threads, then the pairs
 * across). */
static int contacts_pairs(ms_sim *sim)
{
    ms_dem_blocks_split_by_pairs(sim);
    if (!ms_dem_valid_lists(sim))
        return ms_error(MS_ERR_NOMEM, "DEM: out of memory for the contact pairs of a block");
    ms_dem_run_blocks(sim, force_block, NULL);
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

/* Walls: gate walls and inlet, mold walls or frozen surfaces (tear-out),
 * the shoulder at the gate exit, the end wall. F = k delta. */
static int walls_range(ms_sim *sim, struct ms_dem_share *sh, const void *arg)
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
        /* a bead not captured and touching its wall (the frozen surface
         * when the reading makes it one, else the mold wall) is pushed
         * back into the melt */
        double e = ms_embedding_depth_m(z, r, H, ms_dem_wall_frozen_m(sim, i));
        if (e > 0) {
            sim->fz[i] -= sgn * k * e;
            if (!sim->freezing || !sim->capture->frozen_wall) /* else the rule's embedding */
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
    struct ms_dem_bead_job job;
    ms_dem_over_beads(sim, walls_range, NULL, &job);
    for (unsigned t = 0; t < job.n; t++)
        sim->max_wall_overlap = fmax(sim->max_wall_overlap, job.share[t].worst);
}

/* The forces of beads lo .. hi - 1 to zero. */
static int zero_range(ms_sim *sim, struct ms_dem_share *sh, const void *arg)
{
    (void)arg;
    size_t n = sh->hi - sh->lo;
    memset(sim->fx + sh->lo, 0, n * sizeof *sim->fx);
    memset(sim->fy + sh->lo, 0, n * sizeof *sim->fy);
    memset(sim->fz + sh->lo, 0, n * sizeof *sim->fz);
    return MS_OK;
}

/* The method's forces: bead-bead springs and the walls (the forces zeroed
 * first on the run's threads, each its chunks). */
static int method_forces(ms_sim *sim)
{
    struct ms_dem_bead_job job;
    (void)ms_dem_over_beads(sim, zero_range, NULL, &job);
    int rc;
    if (sim->contacts && (rc = contacts_pairs(sim)))
        return rc;
    if (!sim->tracer)
        contacts_walls(sim);
    return MS_OK;
}

/* The step's velocity of free bead i: the flow plus mobility times force
 * (reads bead i alone). */
static void method_velocity(ms_sim *sim, size_t i, double dt)
{
    struct ms_scheme_input in = {.dt_s = dt, .mass_kg = sim->mass[i], .radius_m = sim->rad[i],
                                 .viscosity_Pa_s = NAN, .shear_rate_1_s = NAN};
    double mob = sim->scheme->mobility(sim->scheme_state, &in);
    sim->vx[i] = sim->ux[i] + mob * sim->fx[i];
    sim->vy[i] = mob * sim->fy[i];
    sim->vz[i] = sim->uz[i] + mob * sim->fz[i];
}

/* After the moves: the moved beads' pairs, then the overlap cap. */
static int method_after_moves(ms_sim *sim, double *mark)
{
    int rc;
    if (!sim->contacts) {
        for (size_t k = 0; k < sim->njumped; k++)
            sim->moved[sim->jumped[k]] = 0;
    } else if (!sim->rebuild && (rc = ms_dem_pairs_refresh_moved(sim))) {
        return rc;
    }
    ms_dem_lap(sim, MS_STAGE_PAIRS, mark);
    if (sim->contacts && sim->cap_due && sim->scene->overlap_cap > 0) {
        /* the method's springs let beads held against the flow sink into
         * each other (docs/method.md): overlaps beyond the cap go back to it */
        unsigned long long before = sim->overlap_caps;
        ms_dem_cap_overlaps(sim, sim->scene->overlap_cap);
        for (size_t i = 0; i < sim->n && sim->overlap_caps > before && !sim->rebuild; i++)
            sim->rebuild = ms_dem_past_half_skin(sim, i);
        ms_dem_lap(sim, MS_STAGE_CONTACTS, mark);
    }
    return MS_OK;
}

static const struct ms_dem_step method_step = {
    .positional = 0,
    .forces = method_forces,
    .velocity = method_velocity,
    .after_moves = method_after_moves,
};

const struct ms_scheme ms_scheme_method = {
    .name = "method",
    .help = "the method's drag: the flow velocity plus F dt / m each step",
    .mobility = method_mobility,
    .skin_fraction = MS_DEM_SKIN_FRACTION,
    .time_step = method_time_step,
    .time_step_rule = "Eq. 2",
    .check = method_check,
    .step = &method_step,
};
