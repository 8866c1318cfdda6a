/* moldseg — delimited text tables on top of libcsv. */
#include "common/table.h"

#include "common/fileio.h"
#include "moldseg/error.h"

#include <csv.h>
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

struct ms_table {
    char *path;           /* owned */
    char delim;
    int decimal_comma;
    size_t ncols;
    char **names;         /* [ncols], owned */
    size_t header_line;
    size_t nrows, cap_rows;
    char **cells;         /* [nrows * ncols], owned; NULL cell = "" */
    size_t *lines;        /* [nrows] */
};

/* Parser state while feeding lines to libcsv. */
struct feed {
    struct ms_table *t;
    size_t line;          /* line being fed */
    size_t rec_line;      /* line where the current record started */
    size_t nfields;       /* fields in the current record */
    size_t cap_fields;
    char **fields;        /* current record, owned until handed over */
    int in_record;
    int status;
};

static char *dup_range(const char *s, size_t n)
{
    char *p = malloc(n + 1);
    if (p) {
        memcpy(p, s, n);
        p[n] = '\0';
    }
    return p;
}

static void on_field(void *s, size_t len, void *data)
{
    struct feed *f = data;
    if (f->status)
        return;
    if (!f->in_record) {
        f->in_record = 1;
        f->rec_line = f->line;
        f->nfields = 0;
    }
    if (f->nfields == f->cap_fields) {
        size_t cap = f->cap_fields ? 2 * f->cap_fields : 16;
        char **p = realloc(f->fields, cap * sizeof *p);
        if (!p) {
            f->status = ms_error(MS_ERR_NOMEM, "%s: out of memory", f->t->path);
            return;
        }
        f->fields = p;
        f->cap_fields = cap;
    }
    char *copy = dup_range(s ? s : "", s ? len : 0);
    if (!copy) {
        f->status = ms_error(MS_ERR_NOMEM, "%s: out of memory", f->t->path);
        return;
    }
    f->fields[f->nfields++] = copy;
}

static void free_fields(struct feed *f)
{
    for (size_t i = 0; i < f->nfields; i++)
        free(f->fields[i]);
    f->nfields = 0;
}

static int take_header(struct feed *f)
{
    struct ms_table *t = f->t;
    t->ncols = f->nfields;
    t->names = calloc(t->ncols, sizeof *t->names);
    if (!t->names)
        return ms_error(MS_ERR_NOMEM, "%s: out of memory", t->path);
    for (size_t i = 0; i < t->ncols; i++) {
        t->names[i] = f->fields[i];
        f->fields[i] = NULL;
    }
    f->nfields = 0;
    t->header_line = f->rec_line;
    return MS_OK;
}

static int take_row(struct feed *f)
{
    struct ms_table *t = f->t;
    if (f->nfields != t->ncols)
        return ms_error(MS_ERR_INPUT, "%s:%zu: %zu fields, but the header (line %zu) has %zu",
                        t->path, f->rec_line, f->nfields, t->header_line, t->ncols);
    if (t->nrows == t->cap_rows) {
        size_t cap = t->cap_rows ? 2 * t->cap_rows : 256;
        char **cells = realloc(t->cells, cap * t->ncols * sizeof *cells);
        if (!cells)
            return ms_error(MS_ERR_NOMEM, "%s: out of memory", t->path);
        t->cells = cells;
        size_t *lines = realloc(t->lines, cap * sizeof *lines);
        if (!lines)
            return ms_error(MS_ERR_NOMEM, "%s: out of memory", t->path);
        t->lines = lines;
        t->cap_rows = cap;
    }
    for (size_t i = 0; i < t->ncols; i++) {
        t->cells[t->nrows * t->ncols + i] = f->fields[i];
        f->fields[i] = NULL;
    }
    f->nfields = 0;
    t->lines[t->nrows++] = f->rec_line;
    return MS_OK;
}

static void on_record(int c, void *data)
{
    (void)c;
    struct feed *f = data;
    if (f->status)
        return;
    if (!f->in_record)
        return;
    f->in_record = 0;
    /* A record of empty fields is a blank line inside the data (one field),
     * or the trailing ";;;;" rows a spreadsheet writes below a table. */
    int blank = 1;
    for (size_t i = 0; i < f->nfields && blank; i++)
        blank = f->fields[i][0] == '\0';
    if (blank && (f->nfields == 1 || f->t->names)) {
        free_fields(f);
        return;
    }
    f->status = f->t->names ? take_row(f) : take_header(f);
    if (f->status)
        free_fields(f);
}

static int is_blank_or_comment(const char *s, size_t n)
{
    size_t i = 0;
    while (i < n && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r' || s[i] == '\n'))
        i++;
    return i == n || s[i] == '#';
}

/* Delimiter from the header line: ';' when it has at least as many
 * semicolons as commas (outside quotes), else ','. */
static char detect_delimiter(const char *s, size_t n)
{
    size_t commas = 0, semis = 0;
    int quoted = 0;
    for (size_t i = 0; i < n; i++) {
        if (s[i] == '"')
            quoted = !quoted;
        else if (!quoted && s[i] == ',')
            commas++;
        else if (!quoted && s[i] == ';')
            semis++;
    }
    return (semis > 0 && semis >= commas) ? ';' : ',';
}

/* What a file given as a table is when it is no text table at all (by its
 * first bytes), or NULL. */
static const char *not_text(const char *buf, size_t len)
{
    const unsigned char *b = (const unsigned char *)buf;
    if (len >= 4 && memcmp(b, "PK\003\004", 4) == 0)
        return "a ZIP file (an Excel .xlsx or .ods workbook?)";
    if (len >= 8 && memcmp(b, "\xD0\xCF\x11\xE0\xA1\xB1\x1A\xE1", 8) == 0)
        return "an old Excel .xls workbook";
    if (len >= 2 && ((b[0] == 0xFF && b[1] == 0xFE) || (b[0] == 0xFE && b[1] == 0xFF) ||
                     (len >= 4 && (b[0] == 0 || b[1] == 0) && b[2] != 0)))
        return "UTF-16 text, not UTF-8";
    return NULL;
}

/* A line of a blank-separated table with each run of blanks made one
 * space, leading and trailing blanks dropped (the line end kept); into
 * *out (grown as needed). */
static size_t squeeze_blanks(const char *line, size_t n, char **out, size_t *cap)
{
    if (*cap < n + 1) {
        char *p = realloc(*out, n + 1);
        if (!p)
            return (size_t)-1;
        *out = p;
        *cap = n + 1;
    }
    size_t k = 0;
    int blank = 1; /* at the start: drop leading blanks */
    for (size_t i = 0; i < n; i++) {
        char c = line[i];
        if (c == ' ' || c == '\t') {
            blank = 1;
            continue;
        }
        if (c == '\r' || c == '\n') {
            (*out)[k++] = c;
            blank = 0;
            continue;
        }
        if (blank && k > 0 && (*out)[k - 1] != '\n' && (*out)[k - 1] != '\r')
            (*out)[k++] = ' ';
        blank = 0;
        (*out)[k++] = c;
    }
    return k;
}

struct ms_table *ms_table_read_buffer(const char *name, const char *buf, size_t len)
{
    return ms_table_read_buffer_opts(name, buf, len, NULL);
}

struct ms_table *ms_table_read_buffer_opts(const char *name, const char *buf, size_t len,
                                           const struct ms_table_options *opt)
{
    static const struct ms_table_options defaults = {0, -1, 0};
    if (!opt)
        opt = &defaults;
    struct ms_table *t = calloc(1, sizeof *t);
    if (!t) {
        ms_error(MS_ERR_NOMEM, "%s: out of memory", name);
        return NULL;
    }
    t->path = dup_range(name, strlen(name));
    if (!t->path) {
        free(t);
        ms_error(MS_ERR_NOMEM, "%s: out of memory", name);
        return NULL;
    }
    struct csv_parser p;
    if (csv_init(&p, CSV_STRICT | CSV_APPEND_NULL) != 0) {
        ms_error(MS_ERR_NOMEM, "%s: cannot start the CSV parser", name);
        ms_table_free(t);
        return NULL;
    }
    struct feed f = {.t = t};
    size_t pos = 0;
    const char *kind = not_text(buf, len);
    if (kind) {
        ms_error(MS_ERR_INPUT, "%s: %s, not a CSV table: save it as CSV (UTF-8)", name, kind);
        ms_table_free(t);
        csv_free(&p);
        return NULL;
    }
    if (len >= 3 && (unsigned char)buf[0] == 0xEF && (unsigned char)buf[1] == 0xBB &&
        (unsigned char)buf[2] == 0xBF)
        pos = 3;
    int delim_set = 0;
    char *squeezed = NULL;
    size_t cap_squeezed = 0;
    while (pos < len && !f.status) {
        const char *nl = memchr(buf + pos, '\n', len - pos);
        size_t n = nl ? (size_t)(nl - (buf + pos)) + 1 : len - pos;
        const char *line = buf + pos;
        f.line++;
        pos += n;
        if (memchr(line, '\0', n)) {
            f.status = ms_error(MS_ERR_INPUT, "%s:%zu: NUL byte: not a text table", name, f.line);
            break;
        }
        if (f.line <= opt->skip_lines)
            continue;
        if (!f.in_record && is_blank_or_comment(line, n))
            continue;
        if (opt->delimiter == ' ') {
            n = squeeze_blanks(line, n, &squeezed, &cap_squeezed);
            if (n == (size_t)-1) {
                f.status = ms_error(MS_ERR_NOMEM, "%s: out of memory", name);
                break;
            }
            line = squeezed;
        }
        if (!delim_set) {
            csv_set_delim(&p, (unsigned char)(opt->delimiter ? opt->delimiter
                                                             : detect_delimiter(line, n)));
            t->delim = (char)csv_get_delim(&p);
            t->decimal_comma = opt->decimal_comma >= 0 ? opt->decimal_comma : t->delim == ';';
            delim_set = 1;
        }
        if (csv_parse(&p, line, n, on_field, on_record, &f) != n && !f.status)
            f.status = ms_error(MS_ERR_INPUT, "%s:%zu: malformed CSV: %s", name, f.line,
                                csv_strerror(csv_error(&p)));
    }
    if (!f.status && csv_fini(&p, on_field, on_record, &f) != 0 && !f.status)
        f.status = ms_error(MS_ERR_INPUT, "%s:%zu: malformed CSV at end of file: %s", name, f.line,
                            csv_strerror(csv_error(&p)));
    csv_free(&p);
    free(squeezed);
    free_fields(&f);
    free(f.fields);
    if (!f.status && !t->names)
        f.status = ms_error(MS_ERR_INPUT, "%s: no header row (the file is empty or only comments)", name);
    if (f.status) {
        ms_table_free(t);
        return NULL;
    }
    return t;
}

struct ms_table *ms_table_read(const char *path) { return ms_table_read_opts(path, NULL); }

struct ms_table *ms_table_read_opts(const char *path, const struct ms_table_options *opt)
{
    size_t len;
    char *buf = ms_file_read_all(path, &len);
    if (!buf)
        return NULL;
    struct ms_table *t = ms_table_read_buffer_opts(path, buf, len, opt);
    free(buf);
    return t;
}

void ms_table_free(struct ms_table *t)
{
    if (!t)
        return;
    for (size_t i = 0; i < t->ncols && t->names; i++)
        free(t->names[i]);
    free(t->names);
    for (size_t i = 0; i < t->nrows * t->ncols; i++)
        free(t->cells[i]);
    free(t->cells);
    free(t->lines);
    free(t->path);
    free(t);
}

const char *ms_table_path(const struct ms_table *t) { return t->path; }
char ms_table_delimiter(const struct ms_table *t) { return t->delim; }
size_t ms_table_ncols(const struct ms_table *t) { return t->ncols; }
const char *ms_table_colname(const struct ms_table *t, size_t col) { return t->names[col]; }
size_t ms_table_header_line(const struct ms_table *t) { return t->header_line; }
size_t ms_table_nrows(const struct ms_table *t) { return t->nrows; }
size_t ms_table_row_line(const struct ms_table *t, size_t row) { return t->lines[row]; }

/* Compare ignoring case and surrounding blanks of `have`. */
static int name_equals(const char *have, const char *want)
{
    while (*have == ' ' || *have == '\t')
        have++;
    size_t n = strlen(have);
    while (n > 0 && (have[n - 1] == ' ' || have[n - 1] == '\t'))
        n--;
    return n == strlen(want) && strncasecmp(have, want, n) == 0;
}

int ms_table_find(const struct ms_table *t, const char *name)
{
    for (size_t i = 0; i < t->ncols; i++)
        if (name_equals(t->names[i], name))
            return (int)i;
    return -1;
}

const char *ms_table_field(const struct ms_table *t, size_t row, size_t col)
{
    const char *s = t->cells[row * t->ncols + col];
    return s ? s : "";
}

int ms_table_is_empty(const struct ms_table *t, size_t row, size_t col)
{
    const char *s = ms_table_field(t, row, col);
    while (*s == ' ' || *s == '\t' || *s == '\r')
        s++;
    return *s == '\0';
}

int ms_parse_number(const char *text, int decimal_comma, double *out)
{
    char buf[128];
    while (*text == ' ' || *text == '\t')
        text++;
    size_t n = strlen(text);
    while (n > 0 && (text[n - 1] == ' ' || text[n - 1] == '\t' || text[n - 1] == '\r'))
        n--;
    if (n == 0 || n >= sizeof buf)
        return -1;
    memcpy(buf, text, n);
    buf[n] = '\0';
    if (decimal_comma) {
        char *c = strchr(buf, ',');
        if (c) {
            if (strchr(c + 1, ',') || strchr(buf, '.'))
                return -1;
            *c = '.';
        }
    }
    return ms_parse_number_span(buf, buf + strlen(buf), out);
}

int ms_parse_number_span(const char *p, const char *q, double *out)
{
    /* strtod would accept hexadecimal floats and "nan"/"inf" spelled out */
    for (const char *s = p; s < q; s++) {
        unsigned char ch = (unsigned char)*s;
        if (isdigit(ch) || ch == '.' || ch == '-' || ch == '+' || ch == 'e' || ch == 'E')
            continue;
        const char *w = p + (*p == '-' || *p == '+');
        if (isalpha(ch) && q - w >= 3 &&
            (strncasecmp(w, "nan", 3) == 0 || strncasecmp(w, "inf", 3) == 0))
            return -2;
        return -1;
    }
    char *end;
    double v = strtod(p, &end);
    if (end == p || end != q)
        return -1;
    if (!isfinite(v))
        return -2;
    *out = v;
    return 0;
}

int ms_table_number(const struct ms_table *t, size_t row, size_t col, double *out)
{
    const char *text = ms_table_field(t, row, col);
    int rc = ms_parse_number(text, t->decimal_comma, out);
    if (rc == 0)
        return MS_OK;
    if (ms_table_is_empty(t, row, col))
        return ms_error(MS_ERR_INPUT, "%s:%zu: column '%s': empty value", t->path, t->lines[row],
                        t->names[col]);
    return ms_error(MS_ERR_INPUT, "%s:%zu: column '%s': '%s' is %s", t->path, t->lines[row],
                    t->names[col], text, rc == -2 ? "not a finite number" : "not a number");
}
