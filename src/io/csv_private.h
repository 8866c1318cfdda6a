/* moldseg — the pieces of the CSV importer (private):
 *
 *   csv_import.c   our own long tables (docs/formats.md), ms_importer_csv
 *   csv_foreign.c  tables of other simulators described by the scene
 *                  ([export] columns, separator, decimal, skip_lines)
 *   csv_common.c   what both share: fill-time stations from node points
 *
 * csv_import.c hands a described table to csv_foreign.c; neither calls
 * back, and both call csv_common.c.
 */
#ifndef MOLDSEG_IO_CSV_PRIVATE_H
#define MOLDSEG_IO_CSV_PRIVATE_H

#include "io/export_data.h"

/* A fill time at a node: its x (m) and time (s). */
struct ms_fill_point {
    double x, t;
};

/* Fill-time stations from nodes (sorted here by x; nodes at the same x,
 * across the width or thickness, are averaged). `m` > 0. csv_common.c. */
int ms_fill_from_points(struct ms_fill_point *pts, size_t m, struct ms_station_series *out);

/* Read `n` foreign tables described by `L` (L->n_columns > 0): each table
 * gives the quantities (of `want`) whose columns it has. csv_foreign.c. */
int ms_csv_foreign_read(const char *const *paths, size_t n, unsigned want,
                        const struct ms_csv_layout *L, struct ms_export *out);

#endif /* MOLDSEG_IO_CSV_PRIVATE_H */
