/* moldseg — the film gate of the DEM pass: its velocity profile (the
 * cavity inlet's flowing part stretched to the gate), the insertion of new
 * beads at the nominal volume fraction, and placing a bead. */
#include "dem/sim_private.h"

#include "moldseg/error.h"

#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* Attempts to find a free spot for one new bead before it is deferred to
 * the next step (our choice; at phi_v <= 0.2 almost every bead fits within
 * a few attempts). */
#define INSERT_ATTEMPTS 50

/* Linear interpolation of a layer profile at zeta (0 outside). */
static double profile_at(const double *zeta, const double *u, size_t n, double ze)
{
    if (ze < zeta[0] || ze > zeta[n - 1])
        return 0.0;
    size_t lo = ms_dem_layer_interval(zeta, n, ze), hi = lo + 1;
    double a = (ze - zeta[lo]) / (zeta[hi] - zeta[lo]);
    return (1.0 - a) * u[lo] + a * u[hi];
}

/* The film gate is short and stays hot: its profile is the cavity inlet
 * profile (flowing part, between the frozen layers at x = 0) stretched to
 * the gate thickness, scaled to carry the same flow. A gate layer z then
 * carries the same share of the flow as the cavity layer z * ratio: that
 * is the equal-stream-function layer of the gate-to-cavity mapping. */
double ms_dem_gate_velocity(const ms_sim *sim, double z)
{
    double zc = z * sim->gate_ratio;
    return sim->gate_ratio *
           profile_at(sim->zeta, sim->gate_prof, sim->nl, 2.0 * zc / sim->plan.thickness_m);
}

int ms_dem_gate_prepare(ms_sim *sim)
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

/* (sim_private.h) ux, uz NAN: no sample on the path (sample_range). */
void ms_dem_forget_last_sample(ms_sim *sim, size_t i)
{
    if (sim->positional)
        sim->ux[i] = sim->uz[i] = NAN;
}

/* A new bead of radius r (m): its mass the plan's for the plan's size
 * (the same number as always), else the glass's over its own volume. */
static int place(ms_sim *sim, double x, double y, double z, double r, enum ms_particle_state st)
{
    int rc = ms_dem_grow(sim, sim->n + 1);
    if (rc)
        return rc;
    size_t i = sim->n++;
    sim->x[i] = x;
    sim->y[i] = y;
    sim->z[i] = z;
    sim->rad[i] = r;
    sim->mass[i] = r == sim->plan.radius_m
                       ? sim->plan.particle_mass_kg
                       : sim->plan.glass_density_kg_m3 * ms_sphere_volume_m3(r);
    sim->vx[i] = sim->vy[i] = sim->vz[i] = 0.0;
    sim->ux[i] = sim->uz[i] = sim->positional ? NAN : 0.0; /* (no sample on its path yet) */
    sim->held[i] = 0.0;
    sim->s[i] = NAN; /* no frozen surface seen yet */
    sim->tcap[i] = NAN; /* not captured */
    sim->state[i] = (unsigned char)st;
    sim->moved[i] = 0;
    sim->gen[i] = 0;
    sim->tears[i] = 0;
    sim->id[i] = (uint32_t)i; /* the next number: beads are only ever added */
    sim->at[i] = (uint32_t)i;
    ms_dem_set_reference(sim, i);
    if (!sim->contacts)
        return MS_OK; /* no cells, no pairs: nothing looks for neighbours */
    ms_dem_cell_insert(sim, i);
    return ms_dem_pairs_add_around(sim, i);
}

/* The size class of the next bead of a size distribution: the one
 * furthest below its share of what was inserted so far, by the basis
 * (mass: glass volume; number: beads), so that the inflow holds every
 * class's share to within a bead at any time (a random class would let
 * the few coarse beads of a mass basis stray by several percent). */
static size_t next_class(const ms_sim *sim)
{
    const struct ms_plan *p = &sim->plan;
    size_t best = 0;
    double most = -INFINITY;
    for (size_t c = 0; c < p->n_classes; c++) {
        if (!(p->classes[c].share > 0))
            continue;
        double owed = p->classes[c].share * sim->psd_total - sim->psd_have[c];
        if (owed > most) {
            most = owed;
            best = c;
        }
    }
    return best;
}

/* The inserted filler of bead i counted to class c (its basis). */
static void count_class(ms_sim *sim, size_t c, size_t i)
{
    double w = sim->plan.psd_basis == MS_PSD_MASS ? ms_sphere_volume_m3(sim->rad[i]) : 1.0;
    sim->psd_have[c] += w;
    sim->psd_total += w;
}

void ms_dem_psd_tally(ms_sim *sim)
{
    const struct ms_plan *p = &sim->plan;
    memset(sim->psd_have, 0, sizeof sim->psd_have);
    sim->psd_total = 0.0;
    for (size_t i = 0; i < sim->n && p->n_classes; i++) {
        size_t c = ms_plan_class_of(p, 2.0 * sim->rad[i]);
        if (c < p->n_classes)
            count_class(sim, c, i);
    }
}

/* One more gate bead for the inlet's test (x, y, z, r, u). */
static int inlet_near_add(ms_sim *sim, double x, double y, double z, double r, double u)
{
    if (sim->ninlet_near == sim->cap_inlet_near) {
        size_t cap = sim->cap_inlet_near ? 2 * sim->cap_inlet_near : 256;
        double *t = realloc(sim->inlet_near, cap * 5 * sizeof *t);
        if (!t)
            return ms_error(MS_ERR_NOMEM, "DEM: out of memory for the beads at the inlet");
        sim->inlet_near = t;
        sim->cap_inlet_near = cap;
    }
    double *q = sim->inlet_near + 5 * sim->ninlet_near++;
    q[0] = x;
    q[1] = y;
    q[2] = z;
    q[3] = r;
    q[4] = u;
    return MS_OK;
}

/* (sim_private.h) The gate beads a bead inserted this step of dt could
 * have met when it entered: those within 2 r_max + u_max dt of the inlet's
 * first spot x_in. */
int ms_dem_inlet_near_collect(ms_sim *sim, double x_in, double dt)
{
    sim->ninlet_near = 0;
    double reach = x_in + 2.0 * sim->rmax + sim->gate_umax * dt;
    for (size_t i = 0; i < sim->n; i++) {
        if (sim->state[i] != MS_P_GATE || !(sim->x[i] < reach))
            continue;
        int rc = inlet_near_add(sim, sim->x[i], sim->y[i], sim->z[i], sim->rad[i],
                                ms_dem_gate_velocity(sim, sim->z[i]));
        if (rc)
            return rc;
    }
    return MS_OK;
}

/* 1 when a bead of radius r entering at the inlet (x_in, y, z) `age`
 * seconds before the step's start meets a gate bead where that bead was
 * then: each gate bead taken back along its layer by u age (the gate
 * moves beads along x only; a push since is not undone). */
int ms_dem_inlet_taken(const ms_sim *sim, double x_in, double y, double z, double r, double age)
{
    double ws = sim->plan.strip_width_m;
    for (size_t k = 0; k < sim->ninlet_near; k++) {
        const double *q = sim->inlet_near + 5 * k;
        double ex = x_in - (q[0] - q[4] * age), ez = z - q[2];
        double ey = ms_dem_wrap_dy(y - q[1], ws), c = r + q[3];
        if (ex * ex + ey * ey + ez * ez < c * c)
            return 1;
    }
    return 0;
}

/* Try to place `count` beads; `inlet`: in the melt that entered the gate
 * during the last dt, else uniformly in the whole gate. At the inlet the
 * beads enter one after another, bead b at a time of its own within the
 * interval (stratified: (b + U) / count of it, so that each is `age` old
 * at the step's start), z weighted by the gate velocity, and go to where
 * their layer has taken them since, x_in + u(z) age: a spot is free when
 * the bead met no gate bead *as they were when it entered*
 * (ms_dem_inlet_taken), the beads placed before it in this step
 * included. Testing the spots where the beads are at the step's start
 * instead (as this did before) made the outcome depend on the step: a
 * long step's beads of the fast layers, spread over u dt, met one another
 * as if they had all entered at once, and the layers took beads in
 * proportions that moved with dt (docs/accuracy.md, "The step error was
 * the inlet's"). A taken spot draws the layer and spot again; a bead that
 * finds none in INSERT_ATTEMPTS is deferred to the next step. In the
 * whole gate (the first fill) the spot is tested where the beads are. A
 * bead of a size distribution takes its class (next_class) and diameter
 * before its attempts, and its margins off the walls and its spacing from
 * the others are its own radius's. Returns beads not placed. */
static int insert_beads(ms_sim *sim, size_t count, int inlet, double dt, size_t *missed)
{
    const struct ms_plan *p = &sim->plan;
    *missed = 0;
    int entry = inlet && sim->contacts;
    if (entry) { /* (the inlet's first spot for the largest bead) */
        int rc = ms_dem_inlet_near_collect(sim, -p->gate_length_m + sim->rmax, dt);
        if (rc)
            return rc;
    }
    for (size_t b = 0; b < count; b++) {
        int done = 0;
        size_t cls = 0;
        double r = p->radius_m, margin = p->wall_margin_m;
        if (p->n_classes) {
            cls = next_class(sim);
            double a = p->classes[cls].from_m, u = p->classes[cls].to_m > a
                                                    ? gsl_rng_uniform(sim->rng)
                                                    : 0.0;
            r = 0.5 * ms_plan_class_diameter_m(p, cls, u);
            margin = sim->tracer ? 0.0 : r;
        }
        double zmax = 0.5 * p->gate_thickness_m - margin;
        double x_in = -p->gate_length_m + margin; /* a radius off the inlet wall */
        double age = inlet ? (1.0 - ((double)b + gsl_rng_uniform(sim->rng)) / (double)count) * dt
                           : 0.0;
        for (int a = 0; a < INSERT_ATTEMPTS && !done; a++) {
            double z = (2.0 * gsl_rng_uniform(sim->rng) - 1.0) * zmax;
            double y = gsl_rng_uniform(sim->rng) * p->strip_width_m;
            double x, u = 0.0;
            if (inlet) {
                u = ms_dem_gate_velocity(sim, z);
                if (gsl_rng_uniform(sim->rng) * sim->gate_umax >= u)
                    continue; /* flux weighting: rejection on u(z) */
                x = x_in + u * age;
                if (entry && ms_dem_inlet_taken(sim, x_in, y, z, r, age))
                    continue;
            } else {
                x = x_in + gsl_rng_uniform(sim->rng) * (p->gate_length_m - margin);
                if (sim->contacts && ms_dem_overlaps(sim, x, y, z, r, SIZE_MAX, 1))
                    continue;
            }
            int rc = place(sim, x, y, z, r, MS_P_GATE);
            if (!rc && entry)
                rc = inlet_near_add(sim, x, y, z, r, u);
            if (rc)
                return rc;
            if (p->n_classes)
                count_class(sim, cls, sim->n - 1);
            done = 1;
        }
        if (!done)
            (*missed)++;
    }
    return MS_OK;
}

int ms_dem_insert_step(ms_sim *sim, double dt)
{
    if (!(sim->gate_umax > 0.0))
        return MS_OK;
    const struct ms_plan *p = &sim->plan;
    double owed = sim->carry +
                  p->volume_fraction * sim->gate_q * p->strip_width_m * dt / p->mean_particle_volume_m3;
    size_t count = (size_t)owed, missed;
    sim->carry = owed - (double)count;
    int rc = insert_beads(sim, count, 1, dt, &missed);
    sim->deferred += missed;
    sim->carry += (double)missed;
    return rc;
}

int ms_dem_initial_fill(ms_sim *sim)
{
    const struct ms_plan *p = &sim->plan;
    double owed = p->volume_fraction * p->gate_length_m * p->gate_thickness_m * p->strip_width_m /
                  p->mean_particle_volume_m3;
    size_t count = (size_t)owed, missed;
    sim->carry = owed - (double)count;
    int rc = insert_beads(sim, count, 0, 0.0, &missed);
    sim->deferred += missed;
    sim->carry += (double)missed;
    return rc;
}

int ms_sim_add_particle(ms_sim *sim, double x, double y, double z)
{
    return ms_sim_add_particle_r(sim, x, y, z, sim->plan.radius_m);
}

int ms_sim_add_particle_r(ms_sim *sim, double x, double y, double z, double r)
{
    const struct ms_plan *p = &sim->plan;
    int in_gate = x < 0.0;
    double zlim = 0.5 * (in_gate ? p->gate_thickness_m : p->thickness_m);
    if (!(x >= -p->gate_length_m && x <= p->length_m && y >= 0.0 && y < p->strip_width_m &&
          fabs(z) <= zlim))
        return ms_error(MS_ERR_INPUT, "DEM: particle at (%g, %g, %g) mm is outside the domain",
                        x * 1e3, y * 1e3, z * 1e3);
    return place(sim, x, y, z, r, in_gate ? MS_P_GATE : MS_P_MELT);
}
