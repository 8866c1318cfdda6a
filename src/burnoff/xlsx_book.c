/* moldseg — the container of an Excel workbook (.xlsx, Office Open XML):
 * its ZIP entries streamed as XML parts, the sheets it lists and their
 * parts, and its shared strings (the sheet itself: xlsx.c).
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
 */
#include "burnoff/sheet.h"
#include "burnoff/xlsx_private.h"

#include "common/fileio.h"
#include "moldseg/error.h"

#include <libxml/xmlerror.h>
#include <libxml/xmlreader.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <zip.h>

#define REL_NS "http://schemas.openxmlformats.org/officeDocument/2006/relationships"
#define REL_NS_STRICT "http://purl.oclc.org/ooxml/officeDocument/relationships"

/* ---- growing strings ------------------------------------------------------ */

int ms_xlsx_sb_add(struct xlsx_strbuf *b, const char *v)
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

/* ---- one XML part streamed out of the ZIP ---------------------------------- */

static int on_read(void *ctx, char *buf, int len)
{
    struct xlsx_part *p = ctx;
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
    struct xlsx_part *p = arg;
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

int ms_xlsx_part_open(zip_t *za, const char *path, const char *entry, struct xlsx_part *p)
{
    memset(p, 0, sizeof *p);
    p->path = path;
    p->entry = entry;
    zip_stat_t st;
    zip_stat_init(&st);
    if (zip_stat(za, entry, 0, &st) != 0)
        return XLSX_PART_MISSING;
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
    return XLSX_PART_OK;
}

void ms_xlsx_part_close(struct xlsx_part *p)
{
    if (p->r)
        xmlFreeTextReader(p->r);
    if (p->zf)
        zip_fclose(p->zf);
    p->r = NULL;
    p->zf = NULL;
}

int ms_xlsx_part_next(struct xlsx_part *p, int *rc)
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

char *ms_xlsx_attr(const struct xlsx_part *p, const char *name)
{
    xmlChar *v = xmlTextReaderGetAttribute(p->r, (const xmlChar *)name);
    if (!v)
        return NULL;
    char *s = strdup((const char *)v);
    xmlFree(v);
    return s;
}

static char *attr_ns(const struct xlsx_part *p, const char *name, const char *ns)
{
    xmlChar *v = xmlTextReaderGetAttributeNs(p->r, (const xmlChar *)name, (const xmlChar *)ns);
    if (!v)
        return NULL;
    char *s = strdup((const char *)v);
    xmlFree(v);
    return s;
}

/* ---- the workbook --------------------------------------------------------- */

void ms_xlsx_book_clear(struct xlsx_book *b)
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

static int read_workbook(struct xlsx_book *b)
{
    struct xlsx_part p;
    int rc = ms_xlsx_part_open(b->za, b->path, "xl/workbook.xml", &p);
    if (rc == XLSX_PART_MISSING)
        return ms_error(MS_ERR_INPUT,
                        "%s: a ZIP file without xl/workbook.xml: not an Excel .xlsx workbook (an "
                        ".ods? save it as .xlsx or CSV)",
                        b->path);
    if (rc)
        return rc;
    rc = MS_OK;
    while (rc == MS_OK && ms_xlsx_part_next(&p, &rc)) {
        if (xlsx_node_type(&p) != XML_READER_TYPE_ELEMENT || !xlsx_is_element(&p, "sheet"))
            continue;
        if (b->nsheets == b->cap_sheets) {
            size_t cap = b->cap_sheets ? 2 * b->cap_sheets : 8;
            struct xlsx_sheet_entry *s = realloc(b->sheets, cap * sizeof *s);
            if (!s) {
                rc = ms_error(MS_ERR_NOMEM, "out of memory");
                break;
            }
            b->sheets = s;
            b->cap_sheets = cap;
        }
        struct xlsx_sheet_entry *e = &b->sheets[b->nsheets++];
        e->name = ms_xlsx_attr(&p, "name");
        e->rid = attr_ns(&p, "id", REL_NS);
        if (!e->rid)
            e->rid = attr_ns(&p, "id", REL_NS_STRICT);
        e->target = NULL;
        if (!e->name)
            e->name = strdup("");
        if (!e->name)
            rc = ms_error(MS_ERR_NOMEM, "out of memory");
    }
    ms_xlsx_part_close(&p);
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

static int read_rels(struct xlsx_book *b)
{
    struct xlsx_part p;
    int rc = ms_xlsx_part_open(b->za, b->path, "xl/_rels/workbook.xml.rels", &p);
    if (rc == XLSX_PART_MISSING)
        return ms_error(MS_ERR_INPUT, "%s: no xl/_rels/workbook.xml.rels in the workbook: "
                                      "cannot find its sheets",
                        b->path);
    if (rc)
        return rc;
    rc = MS_OK;
    while (rc == MS_OK && ms_xlsx_part_next(&p, &rc)) {
        if (xlsx_node_type(&p) != XML_READER_TYPE_ELEMENT || !xlsx_is_element(&p, "Relationship"))
            continue;
        char *id = ms_xlsx_attr(&p, "Id"), *target = ms_xlsx_attr(&p, "Target");
        char *type = ms_xlsx_attr(&p, "Type");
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
    ms_xlsx_part_close(&p);
    return rc;
}

static int add_sst(struct xlsx_book *b, const char *s)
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
    int rc = ms_xlsx_sb_add(&b->sst_pool, s);
    if (rc)
        return rc;
    b->sst_pool.n++; /* keep the '\0' sb_add wrote */
    b->sst[b->nsst++] = at;
    return MS_OK;
}

int ms_xlsx_read_shared_strings(struct xlsx_book *b)
{
    const char *entry = b->sst_target ? b->sst_target : "xl/sharedStrings.xml";
    struct xlsx_part p;
    int rc = ms_xlsx_part_open(b->za, b->path, entry, &p);
    if (rc == XLSX_PART_MISSING)
        return MS_OK; /* a workbook without strings; an index into them is refused */
    if (rc)
        return rc;
    rc = MS_OK;
    struct xlsx_strbuf text = {0};
    int in_si = 0, in_t = 0, in_rph = 0;
    while (rc == MS_OK && ms_xlsx_part_next(&p, &rc)) {
        int type = xlsx_node_type(&p);
        if (type == XML_READER_TYPE_ELEMENT) {
            int empty = xmlTextReaderIsEmptyElement(p.r);
            if (xlsx_is_element(&p, "si")) {
                text.n = 0;
                if (text.s)
                    text.s[0] = '\0';
                if (empty)
                    rc = add_sst(b, "");
                else
                    in_si = 1;
            } else if (in_si && xlsx_is_element(&p, "rPh") && !empty)
                in_rph = 1;
            else if (in_si && !in_rph && xlsx_is_element(&p, "t") && !empty)
                in_t = 1;
        } else if (type == XML_READER_TYPE_END_ELEMENT) {
            if (xlsx_is_element(&p, "si") && in_si) {
                rc = add_sst(b, xlsx_sb_text(&text));
                in_si = in_t = in_rph = 0;
            } else if (xlsx_is_element(&p, "rPh"))
                in_rph = 0;
            else if (xlsx_is_element(&p, "t"))
                in_t = 0;
        } else if (in_t && xlsx_is_text_node(type))
            rc = ms_xlsx_sb_add(&text, xlsx_node_value(&p));
    }
    ms_xlsx_part_close(&p);
    free(text.s);
    return rc;
}

static int open_zip(struct xlsx_book *b)
{
    int err = 0;
    b->za = zip_open(b->path, ZIP_RDONLY, &err);
    if (b->za)
        return MS_OK;
    zip_error_t ze;
    zip_error_init_with_code(&ze, err);
    int rc;
    char head[5];
    if (err == ZIP_ER_NOENT || err == ZIP_ER_OPEN)
        rc = ms_error(ms_file_status(zip_error_code_system(&ze)), "%s: cannot open: %s", b->path,
                      zip_error_strerror(&ze));
    else if (err == ZIP_ER_NOZIP && ms_file_head(b->path, head, sizeof head) == 4 &&
             memcmp(head, "PK\3\4", 4) == 0)
        /* a ZIP's directory is at its end: a file that starts as one and
         * has none was cut off (a copy or a download that stopped) */
        rc = ms_error(MS_ERR_INPUT, "%s: not a readable XLSX workbook: truncated or damaged "
                      "(it starts as a ZIP file but has no ZIP directory at its end)", b->path);
    else if (err == ZIP_ER_NOZIP)
        rc = ms_error(MS_ERR_INPUT, "%s: not an XLSX workbook: not a ZIP file", b->path);
    else
        rc = ms_error(MS_ERR_INPUT, "%s: not a readable XLSX workbook: damaged ZIP (%s)", b->path,
                      zip_error_strerror(&ze));
    zip_error_fini(&ze);
    return rc;
}

int ms_xlsx_book_open(struct xlsx_book *b)
{
    int rc = open_zip(b);
    if (!rc)
        rc = read_workbook(b);
    if (!rc)
        rc = read_rels(b);
    return rc;
}

int ms_xlsx_pick_sheet(const struct xlsx_book *b, const char *name, size_t *out)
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

int ms_xlsx_is_workbook(const char *path)
{
    size_t n = strlen(path);
    if (n >= 5 && strcasecmp(path + n - 5, ".xlsx") == 0)
        return 1;
    char m[5];
    return ms_file_head(path, m, sizeof m) == 4 && memcmp(m, "PK\003\004", 4) == 0;
}

