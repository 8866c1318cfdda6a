/* moldseg — burnoff sheets from Excel workbooks (.xlsx, Office Open XML):
 * the sheet's rows and cells into a grid (the container, the workbook's
 * parts and its shared strings: xlsx_book.c).
 *
 *   the sheet's part             <row r=""><c r="" t=""><v>/<is> cells
 *
 * Cell values as text: numbers as written in <v> (so they convert to the
 * same doubles as the same digits in a CSV sheet), shared strings, inline
 * strings, formula results (t="str", cached <v>), booleans TRUE/FALSE,
 * error values as written (#DIV/0!), which no number check accepts.
 * A row whose first non-blank cell starts with '#' is a comment row, like
 * a '#' line of a CSV sheet, and is skipped.
 */
#include "burnoff/sheet.h"
#include "burnoff/xlsx_private.h"

#include "burnoff/grid.h"
#include "moldseg/error.h"

#include <libxml/xmlerror.h>
#include <libxml/xmlreader.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int blank(const char *s)
{
    if (!s)
        return 1;
    while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n')
        s++;
    return *s == '\0';
}

/* ---- names and references ------------------------------------------------- */

void ms_xlsx_col_letters(unsigned col, char *out)
{
    char tmp[8];
    int k = 0;
    unsigned c = col + 1;
    while (c > 0 && k < 7) {
        tmp[k++] = (char)('A' + (c - 1) % 26);
        c = (c - 1) / 26;
    }
    for (int i = 0; i < k; i++)
        out[i] = tmp[k - 1 - i];
    out[k] = '\0';
}

void ms_xlsx_sheet_ref(const char *sheet, char *out, size_t n)
{
    int plain = sheet[0] != '\0';
    for (const char *s = sheet; *s && plain; s++)
        plain = (*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9') ||
                *s == '_' || *s == '.';
    if (plain) {
        snprintf(out, n, "%s", sheet);
        return;
    }
    /* quoted, a quote doubled */
    size_t k = 0;
    if (n < 3) {
        if (n)
            out[0] = '\0';
        return;
    }
    out[k++] = '\'';
    for (const char *s = sheet; *s && k + 3 < n; s++) {
        if (*s == '\'')
            out[k++] = '\'';
        out[k++] = *s;
    }
    out[k++] = '\'';
    out[k] = '\0';
}

/* "C7" -> column 2 (0 = A), row 7. 0 ok, -1 not a reference. */
static int parse_ref(const char *ref, unsigned *col, unsigned long *row)
{
    const char *s = ref;
    unsigned c = 0;
    int letters = 0;
    while ((*s >= 'A' && *s <= 'Z') || (*s >= 'a' && *s <= 'z')) {
        if (++letters > 3)
            return -1;
        c = c * 26 + (unsigned)((*s | 0x20) - 'a' + 1);
        s++;
    }
    if (letters == 0 || c > MS_XLSX_MAX_COLS)
        return -1;
    unsigned long r = 0;
    int digits = 0;
    while (*s >= '0' && *s <= '9') {
        if (++digits > 7)
            return -1;
        r = r * 10 + (unsigned long)(*s - '0');
        s++;
    }
    if (*s || digits == 0 || r == 0 || r > MS_XLSX_MAX_ROWS)
        return -1;
    *col = c - 1;
    *row = r;
    return 0;
}

/* A row number "7"; 0 when not a number, MS_XLSX_MAX_ROWS + 1 past the
 * last row a sheet may have. */
static unsigned long parse_row(const char *s)
{
    unsigned long r = 0;
    int digits = 0;
    while (*s >= '0' && *s <= '9') {
        if (++digits <= 7)
            r = r * 10 + (unsigned long)(*s - '0');
        s++;
    }
    if (*s || digits == 0)
        return 0; /* not a number */
    return digits > 7 || r > MS_XLSX_MAX_ROWS ? MS_XLSX_MAX_ROWS + 1ul : r;
}

/* ---- the sheet ------------------------------------------------------------ */

struct cell {
    unsigned col;
    char *text;
};

struct sheet_state {
    const struct xlsx_book *b;
    const char *sheet_ref;      /* for locations */
    struct ms_grid *g;
    ms_grid_header_score score;
    int full;
    int header_found, best_score;
    size_t best_row;
    size_t nbest;               /* best-scoring row so far (texts and columns) */
    char **best_texts;
    unsigned *best_cols;
    int *colmap;                /* sheet column -> grid column, -1; [map_len] */
    size_t map_len;
    struct cell *cells;         /* the row being read */
    size_t ncells, cap_cells;
};

static void free_row(struct sheet_state *s)
{
    for (size_t i = 0; i < s->ncells; i++)
        free(s->cells[i].text);
    s->ncells = 0;
}

static void free_best(struct sheet_state *s)
{
    for (size_t i = 0; i < s->nbest; i++)
        free(s->best_texts[i]);
    free(s->best_texts);
    free(s->best_cols);
    s->best_texts = NULL;
    s->best_cols = NULL;
    s->nbest = 0;
}

static int add_cell(struct sheet_state *s, unsigned col, char *text)
{
    for (size_t i = 0; i < s->ncells; i++)
        if (s->cells[i].col == col) { /* the same cell twice: the later one */
            free(s->cells[i].text);
            s->cells[i].text = text;
            return MS_OK;
        }
    if (s->ncells == s->cap_cells) {
        size_t cap = s->cap_cells ? 2 * s->cap_cells : 32;
        struct cell *c = realloc(s->cells, cap * sizeof *c);
        if (!c) {
            free(text);
            return ms_error(MS_ERR_NOMEM, "out of memory");
        }
        s->cells = c;
        s->cap_cells = cap;
    }
    s->cells[s->ncells].col = col;
    s->cells[s->ncells].text = text;
    s->ncells++;
    return MS_OK;
}

static int cmp_cell(const void *a, const void *b)
{
    unsigned x = ((const struct cell *)a)->col, y = ((const struct cell *)b)->col;
    return (x > y) - (x < y);
}

/* Make the row's non-blank cells (sorted by column) the header. */
static int take_header(struct sheet_state *s, size_t row, char **texts, const unsigned *cols,
                       size_t n)
{
    struct ms_grid *g = s->g;
    g->names = calloc(n ? n : 1, sizeof *g->names);
    g->col = calloc(n ? n : 1, sizeof *g->col);
    if (!g->names || !g->col)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    unsigned maxcol = 0;
    for (size_t i = 0; i < n; i++) {
        g->names[i] = texts[i];
        texts[i] = NULL;
        g->col[i] = cols[i];
        if (cols[i] > maxcol)
            maxcol = cols[i];
    }
    g->ncols = n;
    g->header_row = row;
    s->map_len = (size_t)maxcol + 1;
    s->colmap = malloc(s->map_len * sizeof *s->colmap);
    if (!s->colmap)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    for (size_t i = 0; i < s->map_len; i++)
        s->colmap[i] = -1;
    for (size_t i = 0; i < n; i++)
        s->colmap[cols[i]] = (int)i;
    return MS_OK;
}

static int end_row(struct sheet_state *s, size_t row)
{
    int rc = MS_OK;
    /* the row's texts, blanks dropped, in column order */
    size_t k = 0;
    for (size_t i = 0; i < s->ncells; i++) {
        if (blank(s->cells[i].text)) {
            free(s->cells[i].text);
            continue;
        }
        s->cells[k++] = s->cells[i];
    }
    s->ncells = k;
    if (k == 0)
        return MS_OK;
    qsort(s->cells, k, sizeof *s->cells, cmp_cell);
    /* a comment row, as a '#' line of a CSV sheet (a CSV sheet with
     * comments opened in a spreadsheet has them as such rows) */
    const char *first = s->cells[0].text;
    while (*first == ' ' || *first == '\t')
        first++;
    if (*first == '#') {
        free_row(s);
        return MS_OK;
    }
    if (!s->header_found) {
        const char **texts = malloc(k * sizeof *texts);
        if (!texts)
            return ms_error(MS_ERR_NOMEM, "out of memory");
        for (size_t i = 0; i < k; i++)
            texts[i] = s->cells[i].text;
        int sc = s->score(texts, k);
        free(texts);
        if (sc >= s->full || sc > s->best_score) {
            free_best(s);
            s->best_texts = calloc(k, sizeof *s->best_texts);
            s->best_cols = calloc(k, sizeof *s->best_cols);
            if (!s->best_texts || !s->best_cols)
                return ms_error(MS_ERR_NOMEM, "out of memory");
            for (size_t i = 0; i < k; i++) {
                s->best_texts[i] = s->cells[i].text;
                s->best_cols[i] = s->cells[i].col;
                s->cells[i].text = NULL;
            }
            s->nbest = k;
            s->best_score = sc;
            s->best_row = row;
        }
        if (sc >= s->full) {
            s->header_found = 1;
            rc = take_header(s, row, s->best_texts, s->best_cols, s->nbest);
            free_best(s);
        }
        free_row(s);
        return rc;
    }
    /* a data row: the cells of the header's columns */
    size_t r = (size_t)-1;
    for (size_t i = 0; i < k && rc == MS_OK; i++) {
        unsigned c = s->cells[i].col;
        if (c >= s->map_len || s->colmap[c] < 0)
            continue;
        if (r == (size_t)-1 && (rc = ms_grid_add_row(s->g, row, &r)) != MS_OK)
            break;
        else {
            s->g->cells[r * s->g->ncols + (size_t)s->colmap[c]] = s->cells[i].text;
            s->cells[i].text = NULL;
        }
    }
    free_row(s);
    return rc;
}

/* The value of a finished cell as text (malloc'd; NULL and MS_OK when it
 * has none). */
static int cell_value(struct sheet_state *s, const char *type, const char *v, int has_v,
                      const char *is_text, int has_is, unsigned col, size_t row, char **out)
{
    *out = NULL;
    const char *val = NULL;
    char loc[400], letters[8];
    ms_xlsx_col_letters(col, letters);
    snprintf(loc, sizeof loc, "%s: %s!%s%zu", s->b->path, s->sheet_ref, letters, row);
    if (type && strcmp(type, "s") == 0) {
        if (!has_v)
            return MS_OK;
        const char *q = v;
        while (*q == ' ')
            q++;
        unsigned long idx = 0;
        int digits = 0;
        while (*q >= '0' && *q <= '9' && digits < 10) {
            idx = idx * 10 + (unsigned long)(*q++ - '0');
            digits++;
        }
        while (*q == ' ')
            q++;
        if (!digits || *q)
            return ms_error(MS_ERR_INPUT, "%s: shared string index '%s' is not a number", loc, v);
        if (idx >= s->b->nsst)
            return ms_error(MS_ERR_INPUT,
                            "%s: shared string %lu out of range (the workbook has %zu)", loc, idx,
                            s->b->nsst);
        val = s->b->sst_pool.s + s->b->sst[idx];
    } else if (type && strcmp(type, "inlineStr") == 0) {
        val = has_is ? is_text : has_v ? v : NULL;
    } else if (type && strcmp(type, "b") == 0) {
        if (!has_v)
            return MS_OK;
        val = strcmp(v, "1") == 0 ? "TRUE" : strcmp(v, "0") == 0 ? "FALSE" : v;
    } else {
        val = has_v ? v : NULL; /* n (number), str (formula text), e (error), d (date) */
    }
    if (!val)
        return MS_OK;
    if (!(*out = strdup(val)))
        return ms_error(MS_ERR_NOMEM, "out of memory");
    return MS_OK;
}

static int read_sheet(struct sheet_state *s, const char *entry)
{
    const char *path = s->b->path;
    struct xlsx_part p;
    int rc = ms_xlsx_part_open(s->b->za, path, entry, &p);
    if (rc == XLSX_PART_MISSING)
        return ms_error(MS_ERR_INPUT, "%s: sheet %s: its part %s is not in the workbook", path,
                        s->sheet_ref, entry);
    if (rc)
        return rc;
    rc = MS_OK;
    struct xlsx_strbuf v = {0}, is = {0};
    char *type = NULL;
    int in_data = 0, in_row = 0, in_c = 0, in_v = 0, in_is = 0, in_t = 0, in_rph = 0;
    int has_v = 0, has_is = 0;
    size_t row = 0, last_row = 0;
    unsigned col = 0;
    long last_col = -1;
    while (rc == MS_OK && ms_xlsx_part_next(&p, &rc)) {
        int nt = xlsx_node_type(&p);
        if (nt == XML_READER_TYPE_ELEMENT) {
            int empty = xmlTextReaderIsEmptyElement(p.r);
            if (xlsx_is_element(&p, "sheetData")) {
                in_data = !empty;
            } else if (in_data && !in_row && xlsx_is_element(&p, "row")) {
                char *r = ms_xlsx_attr(&p, "r");
                unsigned long n = r ? parse_row(r) : last_row + 1;
                if (n > MS_XLSX_MAX_ROWS)
                    rc = ms_error(MS_ERR_INPUT, "%s: %s (sheet %s): row number '%s' is past the "
                                  "last row a sheet may have (%u)", path, entry, s->sheet_ref, r,
                                  (unsigned)MS_XLSX_MAX_ROWS);
                else if (n == 0)
                    rc = ms_error(MS_ERR_INPUT, "%s: %s (sheet %s): row number '%s' is not a "
                                  "row number (1, 2, ...)", path, entry, s->sheet_ref,
                                  r ? r : "");
                free(r);
                row = last_row = (size_t)n;
                last_col = -1;
                free_row(s);
                if (rc == MS_OK && empty)
                    rc = end_row(s, row);
                else
                    in_row = 1;
            } else if (in_row && !in_c && xlsx_is_element(&p, "c")) {
                char *r = ms_xlsx_attr(&p, "r");
                unsigned long rrow = row;
                if (r && parse_ref(r, &col, &rrow) != 0) {
                    rc = ms_error(MS_ERR_INPUT, "%s: %s row %zu: cell reference '%s' is not one",
                                  path, s->sheet_ref, row, r);
                } else if (!r) {
                    if (last_col + 1 >= (long)MS_XLSX_MAX_COLS)
                        rc = ms_error(MS_ERR_INPUT, "%s: %s row %zu: more than %u columns", path,
                                      s->sheet_ref, row, MS_XLSX_MAX_COLS);
                    col = (unsigned)(last_col + 1);
                }
                free(r);
                last_col = col;
                free(type);
                type = ms_xlsx_attr(&p, "t");
                v.n = is.n = 0;
                has_v = has_is = 0;
                if (!empty)
                    in_c = 1;
            } else if (in_c && !in_is && xlsx_is_element(&p, "v")) {
                has_v = 1;
                in_v = !empty;
            } else if (in_c && xlsx_is_element(&p, "is")) {
                has_is = 1;
                in_is = !empty;
            } else if (in_is && xlsx_is_element(&p, "rPh")) {
                in_rph = !empty;
            } else if (in_is && !in_rph && xlsx_is_element(&p, "t")) {
                in_t = !empty;
            }
        } else if (nt == XML_READER_TYPE_END_ELEMENT) {
            if (xlsx_is_element(&p, "sheetData")) {
                in_data = 0;
            } else if (in_row && !in_c && xlsx_is_element(&p, "row")) {
                in_row = 0;
                rc = end_row(s, row);
            } else if (in_c && !in_is && xlsx_is_element(&p, "c")) {
                in_c = in_v = 0;
                if (v.s)
                    v.s[v.n] = '\0';
                if (is.s)
                    is.s[is.n] = '\0';
                char *text;
                rc = cell_value(s, type, xlsx_sb_text(&v), has_v, xlsx_sb_text(&is), has_is, col,
                                row, &text);
                if (rc == MS_OK && text)
                    rc = add_cell(s, col, text);
            } else if (in_v && xlsx_is_element(&p, "v")) {
                in_v = 0;
            } else if (in_is && xlsx_is_element(&p, "is")) {
                in_is = in_t = in_rph = 0;
            } else if (in_rph && xlsx_is_element(&p, "rPh")) {
                in_rph = 0;
            } else if (in_t && xlsx_is_element(&p, "t")) {
                in_t = 0;
            }
        } else if (xlsx_is_text_node(nt)) {
            if (in_v)
                rc = ms_xlsx_sb_add(&v, xlsx_node_value(&p));
            else if (in_t)
                rc = ms_xlsx_sb_add(&is, xlsx_node_value(&p));
        }
    }
    ms_xlsx_part_close(&p);
    free(v.s);
    free(is.s);
    free(type);
    free_row(s);
    return rc;
}

/* libxml2's generic messages: never printed (ours say it). */
static void on_generic_error(void *arg, const char *fmt, ...)
{
    (void)arg;
    (void)fmt;
}

/* ---- the reader ----------------------------------------------------------- */

int ms_xlsx_read_grid(const char *path, const char *sheet, ms_grid_header_score score, int full,
                      struct ms_grid **out)
{
    *out = NULL;
    struct xlsx_book b = {.path = path};
    struct ms_grid *g = NULL;
    struct sheet_state s = {.b = &b, .score = score, .full = full, .best_score = -1};
    char ref[300];
    /* libxml2 reports through our handlers only; its generic messages are
     * silenced for the time of the call */
    xmlSetGenericErrorFunc(NULL, on_generic_error);
    int rc = ms_xlsx_book_open(&b);
    size_t k = 0;
    if (!rc)
        rc = ms_xlsx_pick_sheet(&b, sheet, &k);
    if (!rc && !b.sheets[k].target)
        rc = ms_error(MS_ERR_INPUT,
                      "%s: sheet '%s': xl/_rels/workbook.xml.rels has no part for its r:id '%s'",
                      path, b.sheets[k].name, b.sheets[k].rid ? b.sheets[k].rid : "");
    if (!rc)
        rc = ms_xlsx_read_shared_strings(&b);
    if (!rc) {
        g = calloc(1, sizeof *g);
        if (g) {
            g->path = strdup(path);
            g->sheet = strdup(b.sheets[k].name);
        }
        if (!g || !g->path || !g->sheet)
            rc = ms_error(MS_ERR_NOMEM, "out of memory");
    }
    if (!rc) {
        g->decimal_comma = 1; /* numbers in <v> have points; a text cell may hold "12,345" */
        ms_xlsx_sheet_ref(g->sheet, ref, sizeof ref);
        s.sheet_ref = ref;
        s.g = g;
        rc = read_sheet(&s, b.sheets[k].target);
    }
    if (!rc && !s.header_found) {
        if (s.nbest == 0)
            rc = ms_error(MS_ERR_INPUT, "%s: sheet %s is empty: no header row", path, ref);
        else /* the best candidate, for the caller's message on what is missing */
            rc = take_header(&s, s.best_row, s.best_texts, s.best_cols, s.nbest);
    }
    free_best(&s);
    free(s.colmap);
    free(s.cells);
    ms_xlsx_book_clear(&b);
    xmlSetGenericErrorFunc(NULL, NULL);
    if (rc) {
        ms_grid_free(g);
        return rc;
    }
    *out = g;
    return MS_OK;
}
