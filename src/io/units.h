/* moldseg — the one unit table of the importers (private): every unit any
 * format accepts, with its factor to SI. Each format keeps its own way of
 * spelling a unit (CSV: the column suffix, "u_mm_s"; HDF5: the `units`
 * attribute; Moldflow XML: the `Unit` attribute) and looks it up here. */
#ifndef MOLDSEG_IO_UNITS_H
#define MOLDSEG_IO_UNITS_H

#include <stddef.h>

enum ms_dimension {
    MS_DIM_LENGTH,   /* m */
    MS_DIM_TIME,     /* s */
    MS_DIM_SPEED,    /* m/s */
    MS_DIM_ONE,      /* dimensionless (fractions, normalized thickness); "%" is 0.01 */
    MS_DIM_RATE,     /* 1/s (shear rate) */
    MS_DIM_VISCOSITY,/* Pa s */
    MS_DIM_PRESSURE, /* Pa (pressure, shear stress) */
    MS_DIM_TEMPERATURE, /* K; the only unit with an offset (C) */
};

struct ms_unit {
    enum ms_dimension dim;
    const char *name;   /* canonical spelling: "mm", "mm/s", "" */
    double to_si;
    double offset;      /* SI = value * to_si + offset (K from C: 273.15; else 0) */
};

/* A value in unit u, in SI. */
static inline double ms_unit_si(const struct ms_unit *u, double v) { return v * u->to_si + u->offset; }

/* The dimension of a quantity's values (an ms_quantity bit of import.h;
 * the fill time a time, fractions dimensionless). */
enum ms_dimension ms_quantity_dimension(unsigned q);

/* The dimension's SI unit, for messages and the cache's `units` ("1/s"). */
const char *ms_dimension_si(enum ms_dimension dim);

/* The spellings of `dim`'s units, comma-separated, into buf (messages). */
void ms_unit_list(enum ms_dimension dim, char *buf, size_t n);

/* The units of `dim` in table order: for (u = ms_unit_first(d); u; u =
 * ms_unit_next(u)). */
const struct ms_unit *ms_unit_first(enum ms_dimension dim);
const struct ms_unit *ms_unit_next(const struct ms_unit *u);

/* The unit of `dim` spelled exactly `name` (case-sensitive), or NULL. */
const struct ms_unit *ms_unit_find(enum ms_dimension dim, const char *name);

#endif /* MOLDSEG_IO_UNITS_H */
