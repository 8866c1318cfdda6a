/* moldseg — the one unit table of the importers (CSV, HDF5, Moldflow XML). */
#include "io/units.h"

#include <string.h>

/* The union of what the formats accept. Order matters only for messages
 * that list the known units ("known: m, mm, cm, um"). */
static const struct ms_unit units[] = {
    {MS_DIM_LENGTH, "m", 1.0},    {MS_DIM_LENGTH, "mm", 1e-3},   {MS_DIM_LENGTH, "cm", 1e-2},
    {MS_DIM_LENGTH, "um", 1e-6},  {MS_DIM_TIME, "s", 1.0},       {MS_DIM_TIME, "ms", 1e-3},
    {MS_DIM_SPEED, "m/s", 1.0},   {MS_DIM_SPEED, "mm/s", 1e-3},  {MS_DIM_SPEED, "cm/s", 1e-2},
    {MS_DIM_ONE, "1", 1.0},       {MS_DIM_ONE, "", 1.0},         {MS_DIM_ONE, "-", 1.0},
};

#define N_UNITS (sizeof units / sizeof units[0])

static const struct ms_unit *from(size_t i, enum ms_dimension dim)
{
    for (; i < N_UNITS; i++)
        if (units[i].dim == dim)
            return &units[i];
    return NULL;
}

const struct ms_unit *ms_unit_first(enum ms_dimension dim)
{
    return from(0, dim);
}

const struct ms_unit *ms_unit_next(const struct ms_unit *u)
{
    return from((size_t)(u - units) + 1, u->dim);
}

const struct ms_unit *ms_unit_find(enum ms_dimension dim, const char *name)
{
    for (const struct ms_unit *u = ms_unit_first(dim); u; u = ms_unit_next(u))
        if (strcmp(u->name, name) == 0)
            return u;
    return NULL;
}
