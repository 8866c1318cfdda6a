/* moldseg — the moves of a step: each free bead advanced at the velocity
 * its scheme gives, then, in bead order, the film gate's exit onto the
 * equal-stream-function layer of the cavity and the fountain at the front
 * (a jump looks for a free spot among the beads moved before it). */
#include "dem/sim_private.h"

#include "moldseg/error.h"

#include <math.h>
#include <stdint.h>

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

int ms_dem_integrate(ms_sim *sim, double dt)
{
    const struct ms_plan *p = &sim->plan;
    double t1 = sim->t + dt, ws = p->strip_width_m;
    double H = p->thickness_m, halfH = 0.5 * H, halfG = 0.5 * p->gate_thickness_m;
    double xf = ms_fields_front_x(sim->fields, t1);
    int front_ready = 0, rc;
    double front_surface = halfH;
    if ((rc = sim->scheme->step->velocities(sim, dt)))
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
        if (sim->state[i] == MS_P_GATE && sim->plan.gate_substeps > 1)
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
            return ms_dem_lost(sim, i, "reached a non-finite position");

        if (sim->state[i] == MS_P_GATE) {
            if (sim->x[i] < -p->gate_length_m - 2.0 * sim->rad[i])
                return ms_dem_lost(sim, i, "left the gate backwards");
            if (fabs(sim->z[i]) > halfG)
                return ms_dem_lost(sim, i, "went through a gate wall");
            if (sim->x[i] < 0.0)
                continue;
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
            double zg = sim->z[i] / sim->gate_ratio, lim = halfG - ms_dem_margin(sim, i);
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
        double x_meet = fmin(xf, p->length_m - ms_dem_margin(sim, i));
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
                double lim = front_surface - ms_dem_margin(sim, i);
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
    }
    return MS_OK;
}

