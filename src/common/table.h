/* moldseg — delimited text tables (private to the library).
 *
 * One reader serves every CSV input (flow exports, burnoff sheets): header row
 * required, comma or semicolon separated (detected from the header), decimal
 * point or — with ';' — decimal comma, UTF-8 with or without BOM, CRLF or LF,
 * blank lines and '#' comment lines skipped. Quoting is handled by libcsv.
 * Every row remembers the line it started on, so errors can name it.
 */
#ifndef MOLDSEG_TABLE_H
#define MOLDSEG_TABLE_H

#include <stddef.h>

struct ms_table;

/* How to read a table that is not in our own dialect (a foreign
 * simulator's export); zeroed options with decimal_comma = -1 are the
 * defaults above. */
struct ms_table_options {
    char delimiter;      /* 0: detect ',' or ';' from the header; ',', ';', '\t'; ' ': runs
                          * of blanks (leading and trailing blanks ignored) */
    int decimal_comma;   /* -1: with ';' only (the default); 0: point; 1: comma */
    size_t skip_lines;   /* lines skipped unread before the header (a title block) */
};

/* Read and parse `path`. NULL on failure (message set). */
struct ms_table *ms_table_read(const char *path);
struct ms_table *ms_table_read_opts(const char *path, const struct ms_table_options *opt);
/* Same from a memory buffer; `name` is used in messages. */
struct ms_table *ms_table_read_buffer(const char *name, const char *buf, size_t len);
struct ms_table *ms_table_read_buffer_opts(const char *name, const char *buf, size_t len,
                                           const struct ms_table_options *opt);
void ms_table_free(struct ms_table *t);

const char *ms_table_path(const struct ms_table *t);
char ms_table_delimiter(const struct ms_table *t);
size_t ms_table_ncols(const struct ms_table *t);
const char *ms_table_colname(const struct ms_table *t, size_t col);
/* Column whose name equals `name` (case-insensitive, surrounding blanks
 * ignored), or -1. */
int ms_table_find(const struct ms_table *t, const char *name);
size_t ms_table_header_line(const struct ms_table *t);

size_t ms_table_nrows(const struct ms_table *t);
size_t ms_table_row_line(const struct ms_table *t, size_t row);
/* Field text (never NULL; "" for an empty field). */
const char *ms_table_field(const struct ms_table *t, size_t row, size_t col);
/* Parse a field as a finite number. On failure: MS_ERR_INPUT and a message
 * "FILE:LINE: column 'NAME': 'TEXT' is not a number". */
int ms_table_number(const struct ms_table *t, size_t row, size_t col, double *out);
/* 1 when the field is empty or blank. */
int ms_table_is_empty(const struct ms_table *t, size_t row, size_t col);

/* Parse the number spelled by [p, q) in place: digits, sign, point and
 * exponent only (no hex, no nan/inf words), converted by strtod — one
 * conversion for every format, so they all give the same doubles.
 * 0 ok, -1 not a number, -2 not finite. */
int ms_parse_number_span(const char *p, const char *q, double *out);

/* Parse a number the way tables do (blanks trimmed; `decimal_comma` allows
 * ',' as the decimal mark). 0 ok, -1 not a number, -2 not finite. */
int ms_parse_number(const char *text, int decimal_comma, double *out);

#endif /* MOLDSEG_TABLE_H */
