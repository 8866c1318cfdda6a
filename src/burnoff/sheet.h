/* moldseg — the XLSX reader of burnoff sheets (private to the module):
 * a workbook's sheet into a grid (burnoff/grid.h). xlsx_book.c reads the
 * ZIP container, the workbook's parts and its shared strings; xlsx.c the
 * sheet's rows and cells.
 */
#ifndef MOLDSEG_BURNOFF_SHEET_H
#define MOLDSEG_BURNOFF_SHEET_H

#include "burnoff/grid.h"

#include <stddef.h>

/* Caps of the XLSX reader: the uncompressed size of one ZIP entry read, and
 * Excel's own sheet size (XFD1048576). */
#define MS_XLSX_MAX_ENTRY_BYTES (256u << 20)
#define MS_XLSX_MAX_COLS 16384u
#define MS_XLSX_MAX_ROWS 1048576u
/* A cap on what a sheet may make us hold: the shared strings of a
 * workbook (the grid's own cap: MS_GRID_MAX_CELLS). */
#define MS_XLSX_MAX_SHARED_STRINGS (1u << 24)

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
