/* moldseg — the exchangeable parts of the DEM pass: the lists of time-step
 * schemes and capture rules. A new part is a file with its const table
 * (designated initializers, a state made per simulation) and one entry in
 * a list here. */
#include "dem/sim_private.h"

#include <stdio.h>
#include <string.h>

/* The method's drag: the bead takes the local flow velocity every step,
 * plus what the contact force adds over the step: v = u_f + F dt / m. */
static double method_mobility(void *state, const struct ms_scheme_input *in)
{
    (void)state;
    return in->dt_s / in->mass_kg;
}

const struct ms_scheme ms_scheme_method = {
    .name = "method",
    .help = "the method's drag: the flow velocity plus F dt / m each step",
    .mobility = method_mobility,
};

/* The method's capture: embedded in a frozen layer deeper than theta r. */
static int depth_captured(void *state, const struct ms_capture_input *in)
{
    (void)state;
    return in->frozen_m > 0.0 && in->embed_m >= in->theta * in->radius_m;
}

const struct ms_capture_rule ms_capture_depth = {
    .name = "depth",
    .help = "embedded deeper than theta r in the frozen layer (e >= theta r)",
    .captured = depth_captured,
};

/* Inertialess beads (docs/method.md "The stokes scheme"): Stokes number
 * ~1e-6, so a bead moves with the melt; contacts and walls are resolved in
 * position after each step. The step is set by how far neighbours move
 * past each other, relative_step d, and by how many new neighbours a bead
 * meets, collisions_per_step (Smoluchowski's (8/pi) phi_v gamma dt), at
 * the cavity's largest shear rate (the gate beads take substeps,
 * plan.gate_substeps, to keep to both there). */
static double stokes_time_step(const struct ms_plan *plan, const struct ms_scene *scene)
{
    double g = plan->cavity_shear_rate_1_s > 0 ? plan->cavity_shear_rate_1_s
                                               : plan->max_shear_rate_1_s;
    double f = scene->relative_step, phi = plan->volume_fraction;
    if (scene->collisions_per_step > 0 && phi > 0)
        f = fmin(f, scene->collisions_per_step * M_PI / (8.0 * phi));
    return f / g;
}

const struct ms_scheme ms_scheme_stokes = {
    .name = "stokes",
    .help = "inertialess beads: second-order advection, overlaps projected out, dt = "
            "min(relative_step, collisions_per_step pi / (8 phi_v)) / gamma_max of the cavity "
            "(gate beads in substeps)",
    .time_step = stokes_time_step,
    .time_step_rule = "min(relative_step, collisions_per_step pi / (8 phi_v)) / gamma_max (cavity)",
};

static const struct ms_scheme *const all_schemes[] = {&ms_scheme_method, &ms_scheme_stokes};
static const struct ms_capture_rule *const all_captures[] = {&ms_capture_rate, &ms_capture_depth};

#define COUNT(a) (sizeof(a) / sizeof((a)[0]))

size_t ms_schemes(const struct ms_scheme *const **all)
{
    *all = all_schemes;
    return COUNT(all_schemes);
}

size_t ms_capture_rules(const struct ms_capture_rule *const **all)
{
    *all = all_captures;
    return COUNT(all_captures);
}

const struct ms_scheme *ms_scheme_find(const char *name)
{
    for (size_t i = 0; i < COUNT(all_schemes); i++)
        if (strcmp(all_schemes[i]->name, name) == 0)
            return all_schemes[i];
    return NULL;
}

const struct ms_capture_rule *ms_capture_find(const char *name)
{
    for (size_t i = 0; i < COUNT(all_captures); i++)
        if (strcmp(all_captures[i]->name, name) == 0)
            return all_captures[i];
    return NULL;
}

void ms_dem_part_names(char *buf, size_t n, int captures)
{
    size_t used = 0, count = captures ? COUNT(all_captures) : COUNT(all_schemes);
    buf[0] = '\0';
    for (size_t i = 0; i < count && used < n; i++) {
        const char *name = captures ? all_captures[i]->name : all_schemes[i]->name;
        int w = snprintf(buf + used, n - used, "%s%s", i ? ", " : "", name);
        if (w < 0)
            break;
        used += (size_t)w;
    }
}
