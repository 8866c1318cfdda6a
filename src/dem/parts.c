/* moldseg — the exchangeable parts of the DEM pass: time-step schemes and
 * capture rules, as const tables. */
#include "moldseg/dem.h"

#include <string.h>


/* The method's drag: the bead takes the local flow velocity every step,
 * plus what the contact force adds over the step: v = u_f + F dt / m. */
static double method_mobility(double dt, double m, double d)
{
    (void)d;
    return dt / m;
}

const struct ms_scheme ms_scheme_method = {
    .name = "method",
    .mobility = method_mobility,
};

const struct ms_scheme *ms_scheme_find(const char *name)
{
    static const struct ms_scheme *const all[] = {&ms_scheme_method};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
        if (strcmp(all[i]->name, name) == 0)
            return all[i];
    return NULL;
}

/* The method's capture: embedded in a frozen layer deeper than theta r. */
static int depth_captured(const struct ms_capture_input *in)
{
    return in->frozen_m > 0.0 && in->embed_m >= in->theta * in->radius_m;
}

const struct ms_capture_rule ms_capture_depth = {
    .name = "depth",
    .captured = depth_captured,
};

const struct ms_capture_rule *ms_capture_find(const char *name)
{
    static const struct ms_capture_rule *const all[] = {&ms_capture_depth};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
        if (strcmp(all[i]->name, name) == 0)
            return all[i];
    return NULL;
}

