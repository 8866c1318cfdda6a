/* moldseg — the stokes scheme (docs/method.md "The stokes scheme"): beads
 * without inertia (Stokes number ~1e-6) move with the melt; the advection
 * is Adams-Bashforth's second order in time; contacts and walls are
 * resolved in position after each step by the overlap projection
 * (project.c); the gate beads, in the gate's larger shear, take substeps.
 * Its step is set by the flow's shear, not by a spring. */
#include "dem/sim_private.h"

#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <math.h>
#include <stdint.h>

/* Inertialess beads (docs/method.md "The stokes scheme"): Stokes number
 * ~1e-6, so a bead moves with the melt; contacts and walls are resolved in
 * position after each step. The step is set by how far neighbours move
 * past each other, relative_step d, by how many new neighbours a bead
 * meets while it touches another, meetings_per_step ((8/pi) phi_v^2 gamma
 * dt), and (off by default) by how many new neighbours it meets,
 * collisions_per_step (Smoluchowski's (8/pi) phi_v gamma dt), at the
 * cavity's largest shear rate (the gate beads take substeps,
 * plan.gate_substeps, to keep to relative_step there). */
static double stokes_time_step(const struct ms_plan *plan, const struct ms_scene *scene)
{
    double g = plan->cavity_shear_rate_1_s > 0 ? plan->cavity_shear_rate_1_s
                                               : plan->max_shear_rate_1_s;
    double f = scene->relative_step, phi = plan->volume_fraction;
    if (scene->collisions_per_step > 0 && phi > 0)
        f = fmin(f, scene->collisions_per_step * M_PI / (8.0 * phi));
    if (scene->meetings_per_step > 0 && phi > 0)
        f = fmin(f, scene->meetings_per_step * M_PI / (8.0 * phi * phi));
    return g > 0 ? f / g : NAN; /* no shear: no step (the plan refuses) */
}

/* The gate beads step dt / m so that neighbours there move past each
 * other no farther a step than in the cavity (the gate's shear is the
 * inlet's times ratio^2). */
static unsigned stokes_gate_substep_count(const struct ms_plan *p, const struct ms_scene *s)
{
    (void)s;
    if (!(p->cavity_shear_rate_1_s > 0))
        return 1;
    double m = ceil(p->gate_shear_rate_1_s / p->cavity_shear_rate_1_s - 1e-9);
    return m > 1 ? (m < MS_STOKES_MAX_GATE_SUBSTEPS ? (unsigned)m : MS_STOKES_MAX_GATE_SUBSTEPS)
                 : 1;
}

/* Settings that would run but give numbers that mean nothing. */
static int stokes_check(const struct ms_plan *p, const struct ms_scene *s, const char *where)
{
    (void)s;
    /* the gate's substeps take its share below the cavity's */
    double f = p->step_relative_motion;
    if (f > MS_STOKES_MAX_RELATIVE_STEP)
        return ms_error(MS_ERR_INPUT,
                        "%s: dt = %.3g s lets neighbours move %.2f d past each other per step "
                        "at the cavity's largest shear rate (%.4g 1/s); the stokes scheme's "
                        "overlap projection holds up to %.2f d: use dt <= %.3g s",
                        where, p->time_step_s, f, p->cavity_shear_rate_1_s,
                        MS_STOKES_MAX_RELATIVE_STEP,
                        MS_STOKES_MAX_RELATIVE_STEP / p->cavity_shear_rate_1_s);
    double ratio = p->gate_shear_rate_1_s / p->cavity_shear_rate_1_s;
    if (ratio > MS_STOKES_MAX_GATE_SUBSTEPS)
        return ms_error(MS_ERR_INPUT,
                        "%s: the gate's largest shear rate (%.4g 1/s) is %.0f times the "
                        "cavity's (%.4g 1/s), more than the stokes scheme's %d gate substeps "
                        "cover: check the export's gate and inlet (or [geometry] "
                        "gate_thickness_mm), or use scheme = method",
                        where, p->gate_shear_rate_1_s, ratio, p->cavity_shear_rate_1_s,
                        MS_STOKES_MAX_GATE_SUBSTEPS);
    return MS_OK;
}

/* The stokes scheme's gate beads, whose shear is the inlet's times ratio^2:
 * the first m - 1 of their plan.gate_substeps steps of dt / m (advection
 * on the gate profile at the bead's layer, then overlaps and walls
 * projected out among the gate beads still in the gate, their pairs listed
 * once for up to ms_dem_gate_list_life substeps); the last is
 * integrate's and project's, with every bead. A bead past the gate exit
 * (x >= 0) goes on on its layer and leaves the gate in integrate, as a
 * bead that crossed within one step always did. A gate bead moved by
 * skin/2 asks for a rebuild, as integrate's beads do. */
static int stokes_gate_substeps(ms_sim *sim, double dt)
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
    unsigned life = ms_dem_gate_list_life(sim), left = 0;
    for (size_t k = 0; k < ng; k++)
        sim->zwall[sim->gate_beads[k]] = ms_dem_zwall_of(sim, (size_t)sim->gate_beads[k]);
    for (unsigned q = 1; q < m; q++) {
        size_t in = 0; /* the beads still in the gate, first */
        for (size_t k = 0; k < ng; k++) {
            int32_t i = sim->gate_beads[k];
            sim->x[i] += ms_dem_gate_velocity(sim, sim->z[i]) * h;
            if (sim->x[i] < 0.0) {
                sim->gate_beads[k] = sim->gate_beads[in];
                sim->gate_beads[in++] = i;
            }
        }
        if (sim->contacts) {
            /* a gate list serves up to `life` substeps, this one first,
             * while it holds every pair that can touch */
            if (left == 0 || !ms_dem_gate_list_holds(sim, in)) {
                left = life < m - q ? life : m - q;
                int rc = ms_dem_gate_list(sim, in, ng, left);
                if (rc)
                    return rc;
            }
            left--;
            ms_dem_project_gate(sim, in);
        }
        sim->gate_substeps++;
    }
    for (size_t k = 0; k < ng && sim->contacts && !sim->rebuild; k++)
        sim->rebuild = ms_dem_past_half_skin(sim, (size_t)sim->gate_beads[k]);
    return MS_OK;
}

/* The step's velocity of free bead i: a cavity bead's from its samples
 * (Adams-Bashforth's, sample_range), a gate bead's the gate profile at its
 * layer (on the layer the substeps left it at). */
static void stokes_velocity(ms_sim *sim, size_t i, double dt)
{
    (void)dt;
    int melt = sim->state[i] == MS_P_MELT;
    sim->vx[i] = melt ? sim->vx[i] : sim->ux[i];
    sim->vy[i] = 0.0;
    sim->vz[i] = melt ? sim->vz[i] : sim->uz[i];
    if (sim->state[i] == MS_P_GATE && sim->plan.gate_substeps > 1)
        sim->vx[i] = ms_dem_gate_velocity(sim, sim->z[i]);
}

/* After the moves: the overlap projection (its pair-list work timed as
 * the pairs stage). */
static int stokes_after_moves(ms_sim *sim, double *mark)
{
    int rc = ms_dem_project(sim, mark);
    ms_dem_lap(sim, MS_STAGE_CONTACTS, mark);
    return rc;
}

static const struct ms_dem_step stokes_step = {
    .positional = 1,
    .before_moves = stokes_gate_substeps,
    .velocity = stokes_velocity,
    .after_moves = stokes_after_moves,
};

const struct ms_scheme ms_scheme_stokes = {
    .name = "stokes",
    .help = "inertialess beads: second-order advection, overlaps projected out, dt = "
            "min(relative_step, meetings_per_step pi / (8 phi_v^2)) / gamma_max of the cavity "
            "(gate beads in substeps)",
    .time_step = stokes_time_step,
    .time_step_rule = "min(relative_step, meetings_per_step pi / (8 phi_v^2), collisions_per_step "
                      "pi / (8 phi_v)) / gamma_max (cavity)",
    .skin_fraction = MS_STOKES_SKIN_FRACTION,
    .gate_substeps = stokes_gate_substep_count,
    .check = stokes_check,
    .step = &stokes_step,
};
