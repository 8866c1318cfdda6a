/* moldseg — burnoff sheets as grids of text cells (private to the module).
 *
 * Both readers, the CSV table (grid.c) and the XLSX workbook (xlsx.c),
 * produce a grid: the header's column names and, per data row, one text
 * per column ("" empty). The row validation, the messages and the grouping
 * (burnoff.c) read only the grid, so a bad value is refused the same way
 * whatever the sheet was saved as; only the location differs:
 * "FILE:LINE" for CSV, "FILE: Sheet1!C7" (or "FILE: Sheet1 row 7") for
 * XLSX. grid.c calls neither reader nor burnoff.c.
 */
#ifndef MOLDSEG_BURNOFF_GRID_H
#define MOLDSEG_BURNOFF_GRID_H

#include <stddef.h>

struct ms_table;

/* A cap on what a sheet may make us hold: data cells (rows x the header's
 * columns) of a grid. */
#define MS_GRID_MAX_CELLS (1u << 24)

struct ms_grid {
    char *path;            /* owned */
    char *sheet;           /* owned; NULL: a CSV table (locations FILE:LINE) */
    int decimal_comma;     /* ',' accepted as the decimal mark in a number */
    size_t header_row;     /* line (CSV) or sheet row (XLSX) of the header */
    size_t ncols;
    char **names;          /* [ncols] header texts, owned */
    unsigned *col;         /* [ncols] sheet column, 0 = A (XLSX only) */
    size_t nrows, cap_rows;
    char **cells;          /* [nrows * ncols], owned; NULL = empty */
    size_t *rows;          /* [nrows] line or sheet row */
};

void ms_grid_free(struct ms_grid *g);
/* Append an empty data row numbered `row`, its index into *index; MS_OK,
 * MS_ERR_INPUT beyond MS_GRID_MAX_CELLS or MS_ERR_NOMEM (message set). */
int ms_grid_add_row(struct ms_grid *g, size_t row, size_t *index);

/* A CSV table as a grid (its texts copied): MS_OK, or MS_ERR_INPUT /
 * MS_ERR_NOMEM with the message set. */
int ms_grid_from_table(const struct ms_table *t, struct ms_grid **out);

/* How well a row of texts (ntexts of them, NULL = empty cell) serves as the
 * header: the number of required columns it holds; `full` of them make it
 * the header. */
typedef int (*ms_grid_header_score)(const char *const *texts, size_t ntexts);

#endif /* MOLDSEG_BURNOFF_GRID_H */
