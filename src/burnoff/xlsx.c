/* moldseg — burnoff sheets from Excel workbooks (.xlsx, Office Open XML).
 *
 * The ZIP container is read with libzip, every XML part streamed through
 * libxml2's xmlTextReader straight out of the ZIP entry (never a DOM, never
 * the whole part in memory); each entry is capped at
 * MS_XLSX_MAX_ENTRY_BYTES uncompressed, counted as it is read (a ZIP's
 * stated sizes can lie).
 *
 *   xl/workbook.xml              the sheets, in order, with their r:id
 *   xl/_rels/workbook.xml.rels   r:id -> the sheet's part; the shared strings
 *   xl/sharedStrings.xml         <si> strings: <t>, or rich-text runs <r><t>
 *                                (phonetic runs <rPh> left out)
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

#include "common/fileio.h"
#include "moldseg/error.h"

#include <libxml/xmlerror.h>
#include <libxml/xmlreader.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <zip.h>

#define REL_NS "http://schemas.openxmlformats.org/officeDocument/2006/relationships"
#define REL_NS_STRICT "http://purl.oclc.org/ooxml/officeDocument/relationships"

/* ---- growing strings ------------------------------------------------------ */

struct strbuf {
    char *s;
    size_t n, cap;
};

static int sb_add(struct strbuf *b, const char *v)
{
    size_t k = strlen(v);
    if (b->n + k + 1 > b->cap) {
        size_t cap = (b->n + k + 1) * 2;
        char *p = realloc(b->s, cap);
        if (!p)
            return ms_error(MS_ERR_NOMEM, "out of memory");
        b->s = p;
        b->cap = cap;
    }
    memcpy(b->s + b->n, v, k);
    b->n += k;
    b->s[b->n] = '\0';
    return MS_OK;
}

static const char *sb_text(const struct strbuf *b) { return b->s ? b->s : ""; }

static int blank(const char *s)
{
    if (!s)
        return 1;
    while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n')
        s++;
    return *s == '\0';
}

/* ---- one XML part streamed out of the ZIP ---------------------------------- */

struct part {
    const char *path;     /* the workbook, for messages */
    const char *entry;    /* the ZIP entry */
    zip_file_t *zf;
    xmlTextReaderPtr r;
    size_t done;          /* uncompressed bytes read so far */
    int over, zip_failed;
    char zip_msg[200];
    char xml_msg[400];    /* libxml2's first error */
};

static int on_read(void *ctx, char *buf, int len)
{
    struct part *p = ctx;
    zip_int64_t n = zip_fread(p->zf, buf, (zip_uint64_t)len);
    if (n < 0) {
        p->zip_failed = 1;
        snprintf(p->zip_msg, sizeof p->zip_msg, "%s", zip_file_strerror(p->zf));
        return -1;
    }
    p->done += (size_t)n;
    if (p->done > MS_XLSX_MAX_ENTRY_BYTES) {
        p->over = 1;
        return -1;
    }
    return (int)n;
}

static int on_close(void *ctx)
{
    (void)ctx;
    return 0;
}

static void on_xml_error(void *arg, xmlErrorPtr e)
{
    struct part *p = arg;
    if (!e || e->level < XML_ERR_ERROR || p->xml_msg[0])
        return;
    char m[300];
    snprintf(m, sizeof m, "%s", e->message ? e->message : "error");
    size_t n = strlen(m);
    while (n && (m[n - 1] == '\n' || m[n - 1] == ' '))
        m[--n] = '\0';
    for (char *q = m; *q; q++)
        if (*q == '\n')
            *q = ' ';
    snprintf(p->xml_msg, sizeof p->xml_msg, "line %d: %s", e->line, m);
}

/* libxml2's generic messages: never printed (ours say it). */
static void on_generic_error(void *arg, const char *fmt, ...)
{
    (void)arg;
    (void)fmt;
}

enum { PART_OK = 0, PART_MISSING = 1 };

/* Open `entry` of the ZIP for streaming. PART_MISSING (no message) when the
 * ZIP has no such entry; MS_ERR_* with the message set. */
static int part_open(zip_t *za, const char *path, const char *entry, struct part *p)
{
    memset(p, 0, sizeof *p);
    p->path = path;
    p->entry = entry;
    zip_stat_t st;
    zip_stat_init(&st);
    if (zip_stat(za, entry, 0, &st) != 0)
        return PART_MISSING;
    if ((st.valid & ZIP_STAT_SIZE) && st.size > MS_XLSX_MAX_ENTRY_BYTES)
        return ms_error(MS_ERR_INPUT,
                        "%s: %s is %.0f MiB uncompressed; moldseg reads workbook parts up to "
                        "%u MiB",
                        path, entry, (double)st.size / (1024.0 * 1024.0),
                        MS_XLSX_MAX_ENTRY_BYTES >> 20);
    p->zf = zip_fopen(za, entry, 0);
    if (!p->zf)
        return ms_error(MS_ERR_INPUT, "%s: %s: cannot open it in the ZIP: %s", path, entry,
                        zip_strerror(za));
    p->r = xmlReaderForIO(on_read, on_close, p, entry, NULL, XML_PARSE_NONET | XML_PARSE_NOCDATA);
    if (!p->r) {
        zip_fclose(p->zf);
        p->zf = NULL;
        return ms_error(MS_ERR_NOMEM, "%s: %s: cannot start the XML reader", path, entry);
    }
    xmlTextReaderSetStructuredErrorHandler(p->r, on_xml_error, p);
    return PART_OK;
}

static void part_close(struct part *p)
{
    if (p->r)
        xmlFreeTextReader(p->r);
    if (p->zf)
        zip_fclose(p->zf);
    p->r = NULL;
    p->zf = NULL;
}

/* Advance to the next node: 1; 0 at the end of the part, or on an error
 * with its status in *rc (message set: the cap, the ZIP, the XML). */
static int part_next(struct part *p, int *rc)
{
    int ret = xmlTextReaderRead(p->r);
    if (ret == 1)
        return 1;
    if (ret == 0 && !p->xml_msg[0])
        return 0;
    if (p->over)
        *rc = ms_error(MS_ERR_INPUT,
                       "%s: %s is more than %u MiB uncompressed; moldseg reads workbook parts "
                       "up to %u MiB",
                       p->path, p->entry, MS_XLSX_MAX_ENTRY_BYTES >> 20,
                       MS_XLSX_MAX_ENTRY_BYTES >> 20);
    else if (p->zip_failed)
        *rc = ms_error(MS_ERR_INPUT, "%s: %s: damaged ZIP entry: %s", p->path, p->entry,
                       p->zip_msg);
    else
        *rc = ms_error(MS_ERR_INPUT, "%s: %s: damaged XML: %s", p->path, p->entry,
                       p->xml_msg[0] ? p->xml_msg : "not well-formed");
    return 0;
}

static int node_type(const struct part *p) { return xmlTextReaderNodeType(p->r); }

static int is_element(const struct part *p, const char *local)
{
    const char *n = (const char *)xmlTextReaderConstLocalName(p->r);
    return n && strcmp(n, local) == 0;
}

static int is_text_node(int type)
{
    return type == XML_READER_TYPE_TEXT || type == XML_READER_TYPE_CDATA ||
           type == XML_READER_TYPE_WHITESPACE || type == XML_READER_TYPE_SIGNIFICANT_WHITESPACE;
}

static const char *node_value(const struct part *p)
{
    const char *v = (const char *)xmlTextReaderConstValue(p->r);
    return v ? v : "";
}

/* Attribute `name` (no namespace), malloc'd, or NULL. */
static char *attr(const struct part *p, const char *name)
{
    xmlChar *v = xmlTextReaderGetAttribute(p->r, (const xmlChar *)name);
    if (!v)
        return NULL;
    char *s = strdup((const char *)v);
    xmlFree(v);
    return s;
}

static char *attr_ns(const struct part *p, const char *name, const char *ns)
{
    xmlChar *v = xmlTextReaderGetAttributeNs(p->r, (const xmlChar *)name, (const xmlChar *)ns);
    if (!v)
        return NULL;
    char *s = strdup((const char *)v);
    xmlFree(v);
    return s;
}

/* ---- the workbook --------------------------------------------------------- */

struct sheet_entry {
    char *name, *rid, *target;
};

struct book {
    const char *path;
    zip_t *za;
    size_t nsheets, cap_sheets;
    struct sheet_entry *sheets;
    char *sst_target;
    size_t nsst, cap_sst;
    size_t *sst;               /* [nsst] offsets into sst_pool */
    struct strbuf sst_pool;    /* the strings, each ended by '\0' */
};

static void book_clear(struct book *b)
{
    for (size_t i = 0; i < b->nsheets; i++) {
        free(b->sheets[i].name);
        free(b->sheets[i].rid);
        free(b->sheets[i].target);
    }
    free(b->sheets);
    free(b->sst);
    free(b->sst_pool.s);
    free(b->sst_target);
    if (b->za)
        zip_discard(b->za);
}

static int read_workbook(struct book *b)
{
    struct part p;
    int rc = part_open(b->za, b->path, "xl/workbook.xml", &p);
    if (rc == PART_MISSING)
        return ms_error(MS_ERR_INPUT,
                        "%s: a ZIP file without xl/workbook.xml: not an Excel .xlsx workbook (an "
                        ".ods? save it as .xlsx or CSV)",
                        b->path);
    if (rc)
        return rc;
    rc = MS_OK;
    while (rc == MS_OK && part_next(&p, &rc)) {
        if (node_type(&p) != XML_READER_TYPE_ELEMENT || !is_element(&p, "sheet"))
            continue;
        if (b->nsheets == b->cap_sheets) {
            size_t cap = b->cap_sheets ? 2 * b->cap_sheets : 8;
            struct sheet_entry *s = realloc(b->sheets, cap * sizeof *s);
            if (!s) {
                rc = ms_error(MS_ERR_NOMEM, "out of memory");
                break;
            }
            b->sheets = s;
            b->cap_sheets = cap;
        }
        struct sheet_entry *e = &b->sheets[b->nsheets++];
        e->name = attr(&p, "name");
        e->rid = attr_ns(&p, "id", REL_NS);
        if (!e->rid)
            e->rid = attr_ns(&p, "id", REL_NS_STRICT);
        e->target = NULL;
        if (!e->name)
            e->name = strdup("");
        if (!e->name)
            rc = ms_error(MS_ERR_NOMEM, "out of memory");
    }
    part_close(&p);
    if (rc == MS_OK && b->nsheets == 0)
        rc = ms_error(MS_ERR_INPUT, "%s: xl/workbook.xml lists no sheets", b->path);
    return rc;
}

/* Target of a relationship of xl/workbook.xml as a ZIP entry name. */
static char *resolve_target(const char *target)
{
    if (target[0] == '/')
        return strdup(target + 1);
    while (strncmp(target, "./", 2) == 0)
        target += 2;
    size_t n = strlen(target);
    char *s = malloc(n + 4);
    if (s) {
        memcpy(s, "xl/", 3);
        memcpy(s + 3, target, n + 1);
    }
    return s;
}

static int ends_with(const char *s, const char *tail)
{
    size_t n = strlen(s), k = strlen(tail);
    return n >= k && strcmp(s + n - k, tail) == 0;
}

static int read_rels(struct book *b)
{
    struct part p;
    int rc = part_open(b->za, b->path, "xl/_rels/workbook.xml.rels", &p);
    if (rc == PART_MISSING)
        return ms_error(MS_ERR_INPUT, "%s: no xl/_rels/workbook.xml.rels in the workbook: "
                                      "cannot find its sheets",
                        b->path);
    if (rc)
        return rc;
    rc = MS_OK;
    while (rc == MS_OK && part_next(&p, &rc)) {
        if (node_type(&p) != XML_READER_TYPE_ELEMENT || !is_element(&p, "Relationship"))
            continue;
        char *id = attr(&p, "Id"), *target = attr(&p, "Target"), *type = attr(&p, "Type");
        if (id && target) {
            for (size_t i = 0; i < b->nsheets && rc == MS_OK; i++)
                if (b->sheets[i].rid && !b->sheets[i].target && strcmp(b->sheets[i].rid, id) == 0 &&
                    !(b->sheets[i].target = resolve_target(target)))
                    rc = ms_error(MS_ERR_NOMEM, "out of memory");
            if (rc == MS_OK && type && ends_with(type, "/sharedStrings") && !b->sst_target &&
                !(b->sst_target = resolve_target(target)))
                rc = ms_error(MS_ERR_NOMEM, "out of memory");
        }
        free(id);
        free(target);
        free(type);
    }
    part_close(&p);
    return rc;
}

static int add_sst(struct book *b, const char *s)
{
    if (b->nsst == MS_XLSX_MAX_SHARED_STRINGS)
        return ms_error(MS_ERR_INPUT, "%s: more than %u shared strings: not a workbook moldseg "
                                      "reads",
                        b->path, MS_XLSX_MAX_SHARED_STRINGS);
    if (b->nsst == b->cap_sst) {
        size_t cap = b->cap_sst ? 2 * b->cap_sst : 64;
        size_t *v = realloc(b->sst, cap * sizeof *v);
        if (!v)
            return ms_error(MS_ERR_NOMEM, "out of memory");
        b->sst = v;
        b->cap_sst = cap;
    }
    /* into one pool: a string costs its bytes, not an allocation */
    size_t at = b->sst_pool.n;
    int rc = sb_add(&b->sst_pool, s);
    if (rc)
        return rc;
    b->sst_pool.n++; /* keep the '\0' sb_add wrote */
    b->sst[b->nsst++] = at;
    return MS_OK;
}

/* The shared strings: each <si>'s <t> texts (plain, or the runs' <t>),
 * without the phonetic runs <rPh>. */
static int read_shared_strings(struct book *b)
{
    const char *entry = b->sst_target ? b->sst_target : "xl/sharedStrings.xml";
    struct part p;
    int rc = part_open(b->za, b->path, entry, &p);
    if (rc == PART_MISSING)
        return MS_OK; /* a workbook without strings; an index into them is refused */
    if (rc)
        return rc;
    rc = MS_OK;
    struct strbuf text = {0};
    int in_si = 0, in_t = 0, in_rph = 0;
    while (rc == MS_OK && part_next(&p, &rc)) {
        int type = node_type(&p);
        if (type == XML_READER_TYPE_ELEMENT) {
            int empty = xmlTextReaderIsEmptyElement(p.r);
            if (is_element(&p, "si")) {
                text.n = 0;
                if (text.s)
                    text.s[0] = '\0';
                if (empty)
                    rc = add_sst(b, "");
                else
                    in_si = 1;
            } else if (in_si && is_element(&p, "rPh") && !empty)
                in_rph = 1;
            else if (in_si && !in_rph && is_element(&p, "t") && !empty)
                in_t = 1;
        } else if (type == XML_READER_TYPE_END_ELEMENT) {
            if (is_element(&p, "si") && in_si) {
                rc = add_sst(b, sb_text(&text));
                in_si = in_t = in_rph = 0;
            } else if (is_element(&p, "rPh"))
                in_rph = 0;
            else if (is_element(&p, "t"))
                in_t = 0;
        } else if (in_t && is_text_node(type))
            rc = sb_add(&text, node_value(&p));
    }
    part_close(&p);
    free(text.s);
    return rc;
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

/* A row number "7"; 0 when not one. */
static unsigned long parse_row(const char *s)
{
    unsigned long r = 0;
    int digits = 0;
    while (*s >= '0' && *s <= '9') {
        if (++digits > 7)
            return 0;
        r = r * 10 + (unsigned long)(*s - '0');
        s++;
    }
    return (*s || r > MS_XLSX_MAX_ROWS) ? 0 : r;
}

/* ---- the sheet ------------------------------------------------------------ */

struct cell {
    unsigned col;
    char *text;
};

struct sheet_state {
    const struct book *b;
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
    struct part p;
    int rc = part_open(s->b->za, path, entry, &p);
    if (rc == PART_MISSING)
        return ms_error(MS_ERR_INPUT, "%s: sheet %s: its part %s is not in the workbook", path,
                        s->sheet_ref, entry);
    if (rc)
        return rc;
    rc = MS_OK;
    struct strbuf v = {0}, is = {0};
    char *type = NULL;
    int in_data = 0, in_row = 0, in_c = 0, in_v = 0, in_is = 0, in_t = 0, in_rph = 0;
    int has_v = 0, has_is = 0;
    size_t row = 0, last_row = 0;
    unsigned col = 0;
    long last_col = -1;
    while (rc == MS_OK && part_next(&p, &rc)) {
        int nt = node_type(&p);
        if (nt == XML_READER_TYPE_ELEMENT) {
            int empty = xmlTextReaderIsEmptyElement(p.r);
            if (is_element(&p, "sheetData")) {
                in_data = !empty;
            } else if (in_data && !in_row && is_element(&p, "row")) {
                char *r = attr(&p, "r");
                unsigned long n = r ? parse_row(r) : last_row + 1;
                if (n == 0 || n > MS_XLSX_MAX_ROWS)
                    rc = ms_error(MS_ERR_INPUT, "%s: %s (sheet %s): row number '%s' is not one",
                                  path, entry, s->sheet_ref, r ? r : "");
                free(r);
                row = last_row = (size_t)n;
                last_col = -1;
                free_row(s);
                if (rc == MS_OK && empty)
                    rc = end_row(s, row);
                else
                    in_row = 1;
            } else if (in_row && !in_c && is_element(&p, "c")) {
                char *r = attr(&p, "r");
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
                type = attr(&p, "t");
                v.n = is.n = 0;
                has_v = has_is = 0;
                if (!empty)
                    in_c = 1;
            } else if (in_c && !in_is && is_element(&p, "v")) {
                has_v = 1;
                in_v = !empty;
            } else if (in_c && is_element(&p, "is")) {
                has_is = 1;
                in_is = !empty;
            } else if (in_is && is_element(&p, "rPh")) {
                in_rph = !empty;
            } else if (in_is && !in_rph && is_element(&p, "t")) {
                in_t = !empty;
            }
        } else if (nt == XML_READER_TYPE_END_ELEMENT) {
            if (is_element(&p, "sheetData")) {
                in_data = 0;
            } else if (in_row && !in_c && is_element(&p, "row")) {
                in_row = 0;
                rc = end_row(s, row);
            } else if (in_c && !in_is && is_element(&p, "c")) {
                in_c = in_v = 0;
                if (v.s)
                    v.s[v.n] = '\0';
                if (is.s)
                    is.s[is.n] = '\0';
                char *text;
                rc = cell_value(s, type, sb_text(&v), has_v, sb_text(&is), has_is, col, row,
                                &text);
                if (rc == MS_OK && text)
                    rc = add_cell(s, col, text);
            } else if (in_v && is_element(&p, "v")) {
                in_v = 0;
            } else if (in_is && is_element(&p, "is")) {
                in_is = in_t = in_rph = 0;
            } else if (in_rph && is_element(&p, "rPh")) {
                in_rph = 0;
            } else if (in_t && is_element(&p, "t")) {
                in_t = 0;
            }
        } else if (is_text_node(nt)) {
            if (in_v)
                rc = sb_add(&v, node_value(&p));
            else if (in_t)
                rc = sb_add(&is, node_value(&p));
        }
    }
    part_close(&p);
    free(v.s);
    free(is.s);
    free(type);
    free_row(s);
    return rc;
}

/* ---- the reader ----------------------------------------------------------- */

int ms_xlsx_is_workbook(const char *path)
{
    size_t n = strlen(path);
    if (n >= 5 && strcasecmp(path + n - 5, ".xlsx") == 0)
        return 1;
    char m[5];
    return ms_file_head(path, m, sizeof m) == 4 && memcmp(m, "PK\003\004", 4) == 0;
}

static int open_zip(struct book *b)
{
    int err = 0;
    b->za = zip_open(b->path, ZIP_RDONLY, &err);
    if (b->za)
        return MS_OK;
    zip_error_t ze;
    zip_error_init_with_code(&ze, err);
    int rc;
    if (err == ZIP_ER_NOENT || err == ZIP_ER_OPEN)
        rc = ms_error(MS_ERR_IO, "%s: cannot open: %s", b->path, zip_error_strerror(&ze));
    else if (err == ZIP_ER_NOZIP)
        rc = ms_error(MS_ERR_INPUT, "%s: not an XLSX workbook: not a ZIP file", b->path);
    else
        rc = ms_error(MS_ERR_INPUT, "%s: not a readable XLSX workbook: damaged ZIP (%s)", b->path,
                      zip_error_strerror(&ze));
    zip_error_fini(&ze);
    return rc;
}

static int pick_sheet(const struct book *b, const char *name, size_t *out)
{
    if (!name) {
        *out = 0;
        return MS_OK;
    }
    for (size_t i = 0; i < b->nsheets; i++)
        if (strcasecmp(b->sheets[i].name, name) == 0) { /* Excel's names ignore case */
            *out = i;
            return MS_OK;
        }
    char list[1024] = "";
    size_t len = 0;
    for (size_t i = 0; i < b->nsheets && len < sizeof list - 100; i++) {
        snprintf(list + len, sizeof list - len, "%s'%.*s'", i ? ", " : "", 60, b->sheets[i].name);
        len = strlen(list);
    }
    if (len >= sizeof list - 100)
        snprintf(list + len, sizeof list - len, ", ...");
    return ms_error(MS_ERR_INPUT, "%s: no sheet '%s' in the workbook (its sheets: %s)", b->path,
                    name, list);
}

int ms_xlsx_read_grid(const char *path, const char *sheet, ms_grid_header_score score, int full,
                      struct ms_grid **out)
{
    *out = NULL;
    struct book b = {.path = path};
    struct ms_grid *g = NULL;
    struct sheet_state s = {.b = &b, .score = score, .full = full, .best_score = -1};
    char ref[300];
    /* libxml2 reports through our handlers only; its generic messages are
     * silenced for the time of the call */
    xmlSetGenericErrorFunc(NULL, on_generic_error);
    int rc = open_zip(&b);
    if (!rc)
        rc = read_workbook(&b);
    if (!rc)
        rc = read_rels(&b);
    size_t k = 0;
    if (!rc)
        rc = pick_sheet(&b, sheet, &k);
    if (!rc && !b.sheets[k].target)
        rc = ms_error(MS_ERR_INPUT,
                      "%s: sheet '%s': xl/_rels/workbook.xml.rels has no part for its r:id '%s'",
                      path, b.sheets[k].name, b.sheets[k].rid ? b.sheets[k].rid : "");
    if (!rc)
        rc = read_shared_strings(&b);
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
    book_clear(&b);
    xmlSetGenericErrorFunc(NULL, NULL);
    if (rc) {
        ms_grid_free(g);
        return rc;
    }
    *out = g;
    return MS_OK;
}
