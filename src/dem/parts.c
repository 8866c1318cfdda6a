/* moldseg — the exchangeable parts of the DEM pass: the lists of time-step
 * schemes and capture rules. A new part is a file with its const table
 * (designated initializers, a state made per simulation) and one entry in
 * a list here. */
#include "dem/sim_private.h"

#include <stdio.h>
#include <string.h>

static const struct ms_scheme *const all_schemes[] = {&ms_scheme_method, &ms_scheme_stokes};
static const struct ms_capture_rule *const all_captures[] = {
    &ms_capture_balance, &ms_capture_wall, &ms_capture_depth, &ms_capture_engulf};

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
