/* moldseg — burnoff sheets as grids of text cells (private to the module).
 *
 * Both readers, the CSV table (burnoff.c) and the XLSX workbook (xlsx.c),
 * produce a grid: the header's column names and, per data row, one text
 * per column ("" empty). The row validation, the messages and the grouping
 * (burnoff.c) read only the grid, so a bad value is refused the same way
 * whatever the sheet was saved as; only the location differs:
 * "FILE:LINE" for CSV, "FILE: Sheet1!C7" (or "FILE: Sheet1 row 7") for
 * XLSX.
 */
#ifndef MOLDSEG_BURNOFF_SHEET_H
#define MOLDSEG_BURNOFF_SHEET_H

#include <stddef.h>

/* Caps of the XLSX reader: the uncompressed size of one ZIP entry read, and
 * Excel's own sheet size (XFD1048576). */
#define MS_XLSX_MAX_ENTRY_BYTES (256u << 20)
#define MS_XLSX_MAX_COLS 16384u
#define MS_XLSX_MAX_ROWS 1048576u
/* Caps on what a sheet may make us hold: data cells (rows x the header's
 * columns) of a grid, and shared strings of a workbook. */
#define MS_GRID_MAX_CELLS (1u << 24)
#define MS_XLSX_MAX_SHARED_STRINGS (1u << 24)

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

/* How well a row of texts (ntexts of them, NULL = empty cell) serves as the
 * header: the number of required columns it holds; `full` of them make it
 * the header. */
typedef int (*ms_grid_header_score)(const char *const *texts, size_t ntexts);

/* Read sheet `sheet` (NULL: the first) of workbook `path` into a grid:
 * the header is the first row of the sheet with a `full` score (else, for
 * the caller's message, the best-scoring row, without data rows); the rows
 * below it are the data rows (rows without any text in the header's
 * columns left out). MS_OK, or the status with the message set, naming
 * the file, part and line or cell. */
int ms_xlsx_read_grid(const char *path, const char *sheet, ms_grid_header_score score, int full,
                      struct ms_grid **out);

/* 1 when `path` is to be read as an XLSX workbook: it starts with the ZIP
 * magic "PK\3\4", or it ends in ".xlsx" (any case). */
int ms_xlsx_is_workbook(const char *path);

/* The sheet name as a reference writes it: quoted when it has more than
 * letters, digits, '_' and '.' (Excel's 'My sheet'!C7). */
void ms_xlsx_sheet_ref(const char *sheet, char *out, size_t n);
/* Column letters of column `col` (0 = A) into out (at least 4 bytes). */
void ms_xlsx_col_letters(unsigned col, char *out);

#endif /* MOLDSEG_BURNOFF_SHEET_H */
