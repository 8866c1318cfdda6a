/* moldseg — derived numbers of a DEM run (dry run): the one owner of each;
 * what depends on the scheme comes from its table. */
#include "moldseg/dem.h"

#include "dem/sim_private.h"

#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

double ms_volume_fraction(double w, double rho_g, double rho_p)
{
    double vg = w / rho_g, vp = (1.0 - w) / rho_p;
    return vg / (vg + vp);
}

double ms_weight_fraction(double phi, double rho_g, double rho_p)
{
    double mg = rho_g * phi, mp = rho_p * (1.0 - phi);
    return mg + mp > 0 ? mg / (mg + mp) : 0.0;
}

double ms_sphere_volume_m3(double r)
{
    return 4.0 / 3.0 * M_PI * pow(r, 3);
}

double ms_stiffness_rule(double mass, double speed, double diameter)
{
    double v = speed / (MS_STIFFNESS_OVERLAP_FRACTION * diameter);
    return mass * v * v;
}

double ms_time_step_rule(double mass, double k)
{
    return MS_TIME_STEP_FACTOR * sqrt(mass / k);
}

/* The exponent q of a class's number density n(d) ~ d^q (within
 * [from, to]): uniform by number q = 0, by mass q = -3 (a bead's mass
 * ~ d^3, so the same mass per d-interval needs d^-3 the beads); uniform
 * in ln d one less (dN/d ln d ~ d^(q+1)). */
static double class_exponent(int basis, int draw)
{
    return (basis == MS_PSD_MASS ? -3.0 : 0.0) - (draw == MS_PSD_LOG_UNIFORM ? 1.0 : 0.0);
}

/* integral_a^b d^q dd (a, b > 0). */
static double power_integral(double a, double b, double q)
{
    if (q == -1.0)
        return log(b / a);
    return (pow(b, q + 1.0) - pow(a, q + 1.0)) / (q + 1.0);
}

double ms_plan_class_diameter_m(const struct ms_plan *p, size_t c, double u)
{
    double a = p->classes[c].from_m, b = p->classes[c].to_m;
    if (!(b > a))
        return a;
    double q = class_exponent(p->psd_basis, p->psd_draw), d;
    if (q == -1.0)
        d = a * pow(b / a, u);
    else {
        double a1 = pow(a, q + 1.0), b1 = pow(b, q + 1.0);
        d = pow(a1 + u * (b1 - a1), 1.0 / (q + 1.0));
    }
    return fmin(fmax(d, a), b); /* rounding stays within the class */
}

size_t ms_plan_class_of(const struct ms_plan *p, double d)
{
    for (size_t c = 0; c < p->n_classes; c++)
        if (p->classes[c].from_m == d && p->classes[c].to_m == d)
            return c;
    for (size_t c = 0; c < p->n_classes; c++)
        if (p->classes[c].from_m <= d && d < p->classes[c].to_m)
            return c;
    for (size_t c = 0; c < p->n_classes; c++)
        if (p->classes[c].to_m == d)
            return c;
    return p->n_classes;
}

/* The size classes of the scene into the plan: each class's mean bead
 * volume by number (a zero-width class: its sphere's, as one size), its
 * share of the beads by number, and the smallest and largest bead and the
 * mean volume over the inflow. */
static void plan_classes(struct ms_plan *p, const struct ms_scene *s)
{
    p->n_classes = s->n_classes;
    p->psd_basis = (int)s->psd_basis;
    p->psd_draw = (int)s->psd_draw;
    double q = class_exponent(p->psd_basis, p->psd_draw), dmin = INFINITY, dmax = 0.0, sum = 0.0;
    for (size_t c = 0; c < s->n_classes; c++) {
        struct ms_plan_class *k = &p->classes[c];
        k->from_m = s->classes[c].from_m;
        k->to_m = s->classes[c].to_m;
        k->share = s->classes[c].share;
        double a = k->from_m, b = k->to_m;
        /* mean d^3 by number: integral d^(q+3) / integral d^q */
        k->mean_volume_m3 = b > a ? M_PI / 6.0 * power_integral(a, b, q + 3.0) /
                                        power_integral(a, b, q)
                                  : ms_sphere_volume_m3(0.5 * a);
        /* beads per unit of the basis: 1 / mean volume (mass) or 1 (number) */
        k->number_share = p->psd_basis == MS_PSD_MASS ? k->share / k->mean_volume_m3 : k->share;
        sum += k->number_share;
        if (k->share > 0) {
            dmin = fmin(dmin, a);
            dmax = fmax(dmax, b);
        }
    }
    double mean = 0.0;
    for (size_t c = 0; c < s->n_classes; c++) {
        p->classes[c].number_share /= sum;
        mean += p->classes[c].number_share * p->classes[c].mean_volume_m3;
    }
    p->diameter_m = dmin;
    p->diameter_max_m = dmax;
    p->mean_particle_volume_m3 = mean;
}

/* Largest speed in the film gate (m/s): the gate carries the cavity's
 * inlet flow through the thinner gap, its profile is the inlet profile
 * stretched by (H/2 - s_0) / (H_g / 2) (src/dem/gate.c, ms_dem_gate_velocity), so
 * it runs faster than the cavity by that ratio. Over every frame. */
static int gate_max_speed(const ms_fields *f, double H, double Hg, double *out)
{
    size_t nl = ms_fields_n_layers(f);
    double *u = malloc(nl * sizeof *u);
    ms_fields_accel *acc = ms_fields_accel_create();
    int rc = (u && acc) ? MS_OK : ms_error(MS_ERR_NOMEM, "plan: out of memory");
    *out = 0.0;
    for (size_t k = 0; !rc && k < ms_fields_n_frames(f); k++) {
        double t = ms_fields_frame_time_s(f, k), frac = 0.0;
        rc = ms_fields_profile(f, acc, t, 0.0, u);
        if (!rc)
            rc = ms_fields_frozen(f, acc, t, 0.0, &frac);
        double ratio = ms_gate_ratio(frac, H, Hg);
        for (size_t l = 0; !rc && l < nl; l++)
            *out = fmax(*out, ratio * u[l]);
    }
    ms_fields_accel_free(acc);
    free(u);
    return rc;
}

/* Largest shear rate |du/dz| (1/s) over every frame and station of the
 * export in the cavity (*cavity), and in the gate (*gate: its profile is
 * the inlet's stretched by the ratio, so its slope is ratio^2 times the
 * inlet's). Slopes of the velocity profile between adjacent layers -- what
 * moves the beads apart, also where the export has a shear rate of its
 * own. */
static int max_shear_rate(const ms_fields *f, double H, double Hg, double *cavity, double *gate)
{
    size_t nl = ms_fields_n_layers(f), ns = ms_fields_n_stations(f);
    const double *zeta = ms_fields_layers(f);
    double *u = malloc(nl * sizeof *u);
    ms_fields_accel *acc = ms_fields_accel_create();
    int rc = (u && acc) ? MS_OK : ms_error(MS_ERR_NOMEM, "plan: out of memory");
    *cavity = *gate = 0.0;
    for (size_t k = 0; !rc && k < ms_fields_n_frames(f); k++) {
        double t = ms_fields_frame_time_s(f, k);
        for (size_t i = 0; !rc && i < ns; i++) {
            double x = ms_fields_station_x_m(f, i), gain = 1.0;
            if (x < ms_fields_x_min_m(f) || x > ms_fields_x_max_m(f))
                continue;
            rc = ms_fields_profile(f, acc, t, x, u);
            if (!rc && i == 0) {
                double frac = 0.0;
                rc = ms_fields_frozen(f, acc, t, x, &frac);
                double ratio = ms_gate_ratio(frac, H, Hg);
                gain = fmax(1.0, ratio * ratio);
            }
            for (size_t l = 0; !rc && l + 1 < nl; l++) {
                double g = fabs(u[l + 1] - u[l]) / ((zeta[l + 1] - zeta[l]) * 0.5 * H);
                *cavity = fmax(*cavity, g);
                if (i == 0)
                    *gate = fmax(*gate, gain * g);
            }
        }
    }
    ms_fields_accel_free(acc);
    free(u);
    return rc;
}

/* Settings that would run but give numbers that mean nothing are refused
 * here, before any stepping, with the numbers and what to change (the dry
 * run shows the same). */
static int plan_refuse_absurd(const struct ms_plan *p, const struct ms_scene *s,
                              const struct ms_scheme *scheme, const char *where, double nsteps)
{
    if (!(nsteps >= 2))
        return ms_error(MS_ERR_INPUT,
                        "%s: dt = %.3g s gives %.0f step(s) for t = %.6g .. %.6g s: nothing would be "
                        "simulated; lower [numerics] time_step_s (0 = automatic) or raise the "
                        "stiffness",
                        where, p->time_step_s, nsteps, p->start_time_s, p->end_time_s);
    if (nsteps > (double)MS_PLAN_MAX_STEPS)
        return ms_error(MS_ERR_INPUT,
                        "%s: dt = %.3g s gives %.3g steps (more than %.0e): the run would not end; "
                        "raise [numerics] time_step_s (0 = automatic) or lower the stiffness or "
                        "characteristic_speed_m_s",
                        where, p->time_step_s, nsteps, (double)MS_PLAN_MAX_STEPS);
    if (p->volume_fraction > MS_RANDOM_CLOSE_PACKING)
        return ms_error(MS_ERR_INPUT,
                        "%s: %.4g wt%% gives a bead volume fraction of %.3f in the melt, above "
                        "random close packing (%.2f): the beads cannot fit; lower [filler] "
                        "weight_percent",
                        where, 100 * s->weight_fraction, p->volume_fraction,
                        MS_RANDOM_CLOSE_PACKING);
    /* point tracers: no contacts, no walls, nothing to keep stable */
    int rc;
    if (!s->tracer && scheme->check && (rc = scheme->check(p, s, where)))
        return rc;
    /* the per-bead arrays and about 8 pairs a bead (sim.c, neighbours.c) */
    double need = 1.25 * p->expected_particles * MS_BYTES_PER_BEAD;
    long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    double have = pages > 0 && page > 0 ? (double)pages * (double)page : INFINITY;
    if (need > have)
        return ms_error(MS_ERR_INPUT,
                        "%s: %.3g expected beads need about %.3g GB, this machine has %.3g GB: "
                        "narrow [geometry] strip_width_mm (now %.4g mm)",
                        where, p->expected_particles, need / 1e9, have / 1e9,
                        p->strip_width_m * 1e3);
    return MS_OK;
}

/* Positions closer than this to the scene's ends count as covering them:
 * 1 um, below any station spacing of an export. */
#define COVER_TOL_M 1e-6

int ms_dem_plan(const struct ms_scene *s, const ms_fields *f, struct ms_plan *p)
{
    memset(p, 0, sizeof *p);
    const char *where = s->path[0] ? s->path : "scene";
    /* the parts are named where the DEM reads the scene: here */
    char known[256];
    const struct ms_scheme *scheme = ms_scheme_find(s->scheme);
    if (!scheme) {
        ms_dem_part_names(known, sizeof known, 0);
        return ms_error(MS_ERR_INPUT, "%s: [numerics] scheme = %s: unknown (known: %s)", where,
                        s->scheme, known);
    }
    if (!ms_capture_find(s->capture)) {
        ms_dem_part_names(known, sizeof known, 1);
        return ms_error(MS_ERR_INPUT, "%s: [numerics] capture = %s: unknown (known: %s)", where,
                        s->capture, known);
    }
    if (fabs(ms_fields_thickness_m(f) - s->thickness_m) > 1e-12)
        return ms_error(MS_ERR_INPUT, "%s: the field cache was made for H = %g mm, the scene says %g mm",
                        where, ms_fields_thickness_m(f) * 1e3, s->thickness_m * 1e3);
    if (ms_fields_x_min_m(f) > COVER_TOL_M || ms_fields_x_max_m(f) < s->length_m - COVER_TOL_M)
        return ms_error(MS_ERR_INPUT,
                        "%s: the export covers x = %.6g..%.6g mm, the scene's flow path is 0..%.6g mm",
                        where, ms_fields_x_min_m(f) * 1e3, ms_fields_x_max_m(f) * 1e3,
                        s->length_m * 1e3);
    p->diameter_m = p->diameter_max_m = s->diameter_m;
    if (s->n_classes)
        plan_classes(p, s);
    p->radius_m = 0.5 * p->diameter_m;
    p->particle_volume_m3 = ms_sphere_volume_m3(p->radius_m);
    if (!s->n_classes)
        p->mean_particle_volume_m3 = p->particle_volume_m3;
    p->glass_density_kg_m3 = s->glass_density_kg_m3;
    p->polymer_density_kg_m3 = s->polymer_density_kg_m3;
    p->particle_mass_kg = p->glass_density_kg_m3 * p->particle_volume_m3;
    p->volume_fraction =
        ms_volume_fraction(s->weight_fraction, p->glass_density_kg_m3, p->polymer_density_kg_m3);
    p->length_m = s->length_m;
    p->thickness_m = s->thickness_m;
    p->gate_length_m = s->gate_length_m;
    p->gate_thickness_m = s->gate_thickness_m;
    p->strip_width_m = s->strip_width_m;
    p->wall_margin_m = s->tracer ? 0.0 : p->radius_m;
    /* The neighbour list's own rule: the skin is the scheme's fixed share
     * of d, and the pair cut-off d + skin must stay below half the
     * periodic strip (minimum image). */
    double skin = scheme->skin_fraction;
    p->skin_m = skin * p->diameter_m;
    if (!(p->strip_width_m >= 2.0 * (p->diameter_max_m + p->skin_m)))
        return ms_error(MS_ERR_INPUT,
                        "%s: [geometry] strip_width_mm = %g must be at least 2 (d + skin) = %g mm "
                        "(%g bead diameters) for the periodic neighbour list",
                        where, p->strip_width_m * 1e3, 2e3 * (p->diameter_max_m + p->skin_m),
                        2.0 * (p->diameter_max_m + p->skin_m) / p->diameter_m);
    p->speed_auto = !(s->characteristic_speed_m_s > 0);
    p->characteristic_speed_m_s = s->characteristic_speed_m_s;
    if (p->speed_auto) {
        double gate = 0.0;
        int rc = gate_max_speed(f, p->thickness_m, p->gate_thickness_m, &gate);
        if (rc)
            return rc;
        p->characteristic_speed_m_s = fmax(ms_fields_max_speed(f), gate);
    }
    if (!(p->characteristic_speed_m_s > 0))
        return ms_error(MS_ERR_INPUT, "%s: the export has no flow (largest speed 0 m/s)", where);
    p->stiffness_auto = !(s->stiffness_N_m > 0);
    p->stiffness_N_m = p->stiffness_auto ? ms_stiffness_rule(p->particle_mass_kg,
                                                             p->characteristic_speed_m_s,
                                                             p->diameter_m)
                                         : s->stiffness_N_m;
    int rc = max_shear_rate(f, p->thickness_m, p->gate_thickness_m, &p->cavity_shear_rate_1_s,
                            &p->gate_shear_rate_1_s);
    if (rc)
        return rc;
    p->max_shear_rate_1_s = fmax(p->cavity_shear_rate_1_s, p->gate_shear_rate_1_s);
    p->shear_rate_exported = ms_fields_has(f, MS_Q_SHEAR_RATE);
    p->viscosity_exported = ms_fields_has(f, MS_Q_VISCOSITY);
    p->time_step_auto = !(s->time_step_s > 0);
    p->time_step_rule = "scene";
    if (!p->time_step_auto)
        p->time_step_s = s->time_step_s;
    else {
        p->time_step_rule = scheme->time_step_rule;
        p->time_step_s = scheme->time_step(p, s);
        if (!(p->time_step_s > 0))
            return ms_error(MS_ERR_INPUT, "%s: the export has no shear (largest du/dz %.3g 1/s): "
                            "the %s scheme's step (%s) needs one; give [numerics] time_step_s",
                            where, p->max_shear_rate_1_s, s->scheme, p->time_step_rule);
    }
    p->step_relative_motion = p->time_step_s * p->cavity_shear_rate_1_s;
    p->step_collisions = 8.0 / M_PI * p->volume_fraction * p->step_relative_motion;
    p->step_meetings = p->step_collisions * p->volume_fraction;
    p->gate_substeps = !s->tracer && scheme->gate_substeps ? scheme->gate_substeps(p, s) : 1;
    p->start_time_s = ms_fields_t_min_s(f);
    p->end_time_s = s->end_time_s > 0 ? s->end_time_s : ms_fields_fill_end_s(f);
    if (p->end_time_s > ms_fields_t_max_s(f) + 1e-12)
        return ms_error(MS_ERR_INPUT,
                        "%s: the run would end at %.6g s (%s), but the export's last frame is at "
                        "%.6g s",
                        where, p->end_time_s, s->end_time_s > 0 ? "end_time_s" : "end of fill",
                        ms_fields_t_max_s(f));
    if (!(p->end_time_s > p->start_time_s))
        return ms_error(MS_ERR_INPUT, "%s: end time %.6g s is not after the first frame (%.6g s)",
                        where, p->end_time_s, p->start_time_s);
    double nsteps = fmax(0.0, ceil((p->end_time_s - p->start_time_s) / p->time_step_s - 1e-9));
    p->steps = nsteps < (double)MS_PLAN_MAX_STEPS ? (unsigned long)nsteps : MS_PLAN_MAX_STEPS;
    double volume = (p->length_m * p->thickness_m + p->gate_length_m * p->gate_thickness_m) *
                    p->strip_width_m;
    p->expected_particles = p->volume_fraction * volume / p->mean_particle_volume_m3;
    /* bead-steps planned: the gate holds its beads from the start, the
     * cavity as much of its share as the front has filled (the fill time
     * gives x_f(t)); sampled at up to 10,000 of the steps */
    {
        double gate = p->gate_length_m * p->gate_thickness_m / (volume / p->strip_width_m);
        double x0 = ms_fields_x_min_m(f), x1 = ms_fields_x_max_m(f), sum = 0.0;
        unsigned long every = p->steps > 10000 ? p->steps / 10000 : 1, n = 0;
        for (unsigned long k = 0; k < p->steps; k += every, n++) {
            double t = p->start_time_s + (double)(k + 1) * p->time_step_s;
            double filled = (ms_fields_front_x(f, fmin(t, p->end_time_s)) - x0) / (x1 - x0);
            sum += gate + (1.0 - gate) * fmin(1.0, fmax(0.0, filled));
        }
        p->planned_bead_steps = n ? p->expected_particles * sum / (double)n * (double)p->steps : 0;
    }
    rc = plan_refuse_absurd(p, s, scheme, where, nsteps);
    if (rc)
        return rc;
    /* melt must be able to enter: the inlet not frozen through during the
     * run (at a frame time) */
    if (ms_fields_has_frozen(f)) {
        ms_fields_accel *acc = ms_fields_accel_create();
        if (!acc)
            return ms_error(MS_ERR_NOMEM, "plan: out of memory");
        for (size_t k = 0; !rc && k < ms_fields_n_frames(f); k++) {
            double t = ms_fields_frame_time_s(f, k), f0 = 0.0;
            if (t > p->end_time_s)
                break;
            rc = ms_fields_frozen(f, acc, t, 0.0, &f0);
            if (!rc && !(f0 < 1.0))
                rc = ms_error(MS_ERR_INPUT,
                              "%s: the export's frozen fraction at the inlet (x = 0) is %g at "
                              "t = %.6g s, before the run ends: the whole thickness is frozen and "
                              "no melt can enter; check the export's frozen-layer result",
                              where, f0, t);
        }
        ms_fields_accel_free(acc);
        if (rc)
            return rc;
    }

    /* Flow the export carries through the first station, over the part
     * width, at the first frame where it has a value. */
    p->flow_rate_m3_s = -1;
    for (size_t k = 0; k < ms_fields_n_frames(f) && p->flow_rate_m3_s < 0; k++) {
        double q;
        int rc = ms_fields_station_flow(f, k, 0, &q);
        if (rc)
            return rc;
        if (q >= 0)
            p->flow_rate_m3_s = q * s->width_m;
    }
    p->flow_deviation = -1;
    if (s->injection_rate_m3_s > 0) {
        size_t k = 0, i = 0;
        double q_exp = s->injection_rate_m3_s / s->width_m, q = 0;
        int rc = ms_fields_flow_deviation(f, q_exp, &p->flow_deviation, &k, &i);
        if (!rc && p->flow_deviation > s->flow_tolerance && !(rc = ms_fields_station_flow(f, k, i, &q)))
            return ms_error(MS_ERR_INPUT,
                            "%s: the export carries %.4g cm3/s at t = %.6g s, x = %.6g mm, the "
                            "scene's injection rate is %.4g cm3/s (%.1f %% off, tolerance %.1f %%)",
                            where, q * s->width_m * 1e6, ms_fields_frame_time_s(f, k),
                            ms_fields_station_x_m(f, i) * 1e3, s->injection_rate_m3_s * 1e6,
                            100 * p->flow_deviation, 100 * s->flow_tolerance);
        if (rc)
            return rc;
    }
    return MS_OK;
}
