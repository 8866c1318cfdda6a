/* moldseg — the one unit table of the importers (CSV, HDF5, Moldflow XML). */
#include "io/units.h"

#include "moldseg/import.h"

#include <stdio.h>
#include <string.h>

/* The union of what the formats accept. Order matters only for messages
 * that list the known units ("known: m, mm, cm, um"). */
static const struct ms_unit units[] = {
    {MS_DIM_LENGTH, "m", 1.0, 0},    {MS_DIM_LENGTH, "mm", 1e-3, 0},   {MS_DIM_LENGTH, "cm", 1e-2, 0},
    {MS_DIM_LENGTH, "um", 1e-6, 0},  {MS_DIM_TIME, "s", 1.0, 0},       {MS_DIM_TIME, "ms", 1e-3, 0},
    {MS_DIM_SPEED, "m/s", 1.0, 0},   {MS_DIM_SPEED, "mm/s", 1e-3, 0},  {MS_DIM_SPEED, "cm/s", 1e-2, 0},
    {MS_DIM_ONE, "1", 1.0, 0},       {MS_DIM_ONE, "", 1.0, 0},         {MS_DIM_ONE, "-", 1.0, 0},
    {MS_DIM_ONE, "%", 0.01, 0},
    /* Moldflow writes 1/s; s^-1 is the SI spelling */
    {MS_DIM_RATE, "1/s", 1.0, 0},    {MS_DIM_RATE, "s^-1", 1.0, 0},
    /* Moldflow writes Pa-s; the others are the usual spellings of Pa s
     * (UTF-8 middle dot U+00B7) */
    {MS_DIM_VISCOSITY, "Pa-s", 1.0, 0}, {MS_DIM_VISCOSITY, "Pa\xc2\xb7s", 1.0, 0},
    {MS_DIM_VISCOSITY, "Pa.s", 1.0, 0}, {MS_DIM_VISCOSITY, "Pa s", 1.0, 0},
    {MS_DIM_VISCOSITY, "mPa-s", 1e-3, 0},
    {MS_DIM_PRESSURE, "MPa", 1e6, 0}, {MS_DIM_PRESSURE, "kPa", 1e3, 0},
    {MS_DIM_PRESSURE, "Pa", 1.0, 0},  {MS_DIM_PRESSURE, "bar", 1e5, 0},
    /* 0 C = 273.15 K (the definition of the Celsius scale); UTF-8 degree
     * sign U+00B0 */
    {MS_DIM_TEMPERATURE, "K", 1.0, 0}, {MS_DIM_TEMPERATURE, "C", 1.0, 273.15},
    {MS_DIM_TEMPERATURE, "\xc2\xb0" "C", 1.0, 273.15}, {MS_DIM_TEMPERATURE, "degC", 1.0, 273.15},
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

enum ms_dimension ms_quantity_dimension(unsigned q)
{
    switch (q) {
    case MS_Q_FILL_TIME: return MS_DIM_TIME;
    case MS_Q_VELOCITY: return MS_DIM_SPEED;
    case MS_Q_SHEAR_RATE: return MS_DIM_RATE;
    case MS_Q_VISCOSITY: return MS_DIM_VISCOSITY;
    case MS_Q_TEMPERATURE: return MS_DIM_TEMPERATURE;
    default: return MS_DIM_ONE;
    }
}

const char *ms_dimension_si(enum ms_dimension dim)
{
    static const char *const si[] = {"m", "s", "m/s", "1", "1/s", "Pa s", "Pa", "K"};
    return si[dim];
}

void ms_unit_list(enum ms_dimension dim, char *buf, size_t n)
{
    buf[0] = '\0';
    for (const struct ms_unit *u = ms_unit_first(dim); u; u = ms_unit_next(u)) {
        size_t len = strlen(buf);
        snprintf(buf + len, n - len, "%s'%s'", len ? ", " : "", u->name);
    }
}
