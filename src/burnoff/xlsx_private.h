/* moldseg — the pieces of the XLSX reader (private to it): xlsx_book.c
 * streams the workbook's parts out of the ZIP and reads the sheets' list
 * and the shared strings; xlsx.c reads one sheet with them. xlsx.c calls
 * xlsx_book.c, never the other way.
 */
#ifndef MOLDSEG_BURNOFF_XLSX_PRIVATE_H
#define MOLDSEG_BURNOFF_XLSX_PRIVATE_H

#include <libxml/xmlreader.h>
#include <stddef.h>
#include <string.h>
#include <zip.h>

/* ---- growing strings ------------------------------------------------------ */

struct xlsx_strbuf {
    char *s;
    size_t n, cap;
};

static inline const char *xlsx_sb_text(const struct xlsx_strbuf *b) { return b->s ? b->s : ""; }

/* MS_OK, or MS_ERR_NOMEM (message set). */
int ms_xlsx_sb_add(struct xlsx_strbuf *b, const char *v);

/* ---- one XML part streamed out of the ZIP ---------------------------------- */

struct xlsx_part {
    const char *path;     /* the workbook, for messages */
    const char *entry;    /* the ZIP entry */
    zip_file_t *zf;
    xmlTextReaderPtr r;
    size_t done;          /* uncompressed bytes read so far */
    int over, zip_failed;
    char zip_msg[200];
    char xml_msg[400];    /* libxml2's first error */
};

enum { XLSX_PART_OK = 0, XLSX_PART_MISSING = 1 };

/* Open `entry` of the ZIP for streaming. XLSX_PART_MISSING (no message) when
 * the ZIP has no such entry; MS_ERR_* with the message set. */
int ms_xlsx_part_open(zip_t *za, const char *path, const char *entry, struct xlsx_part *p);
void ms_xlsx_part_close(struct xlsx_part *p);
/* Advance to the next node: 1; 0 at the end of the part, or on an error
 * with its status in *rc (message set: the cap, the ZIP, the XML). */
int ms_xlsx_part_next(struct xlsx_part *p, int *rc);
/* Attribute `name` (no namespace), malloc'd, or NULL. */
char *ms_xlsx_attr(const struct xlsx_part *p, const char *name);

static inline int xlsx_node_type(const struct xlsx_part *p)
{
    return xmlTextReaderNodeType(p->r);
}

static inline int xlsx_is_element(const struct xlsx_part *p, const char *local)
{
    const char *n = (const char *)xmlTextReaderConstLocalName(p->r);
    return n && strcmp(n, local) == 0;
}

static inline int xlsx_is_text_node(int type)
{
    return type == XML_READER_TYPE_TEXT || type == XML_READER_TYPE_CDATA ||
           type == XML_READER_TYPE_WHITESPACE || type == XML_READER_TYPE_SIGNIFICANT_WHITESPACE;
}

static inline const char *xlsx_node_value(const struct xlsx_part *p)
{
    const char *v = (const char *)xmlTextReaderConstValue(p->r);
    return v ? v : "";
}

/* ---- the workbook --------------------------------------------------------- */

struct xlsx_sheet_entry {
    char *name, *rid, *target;
};

struct xlsx_book {
    const char *path;
    zip_t *za;
    size_t nsheets, cap_sheets;
    struct xlsx_sheet_entry *sheets;
    char *sst_target;
    size_t nsst, cap_sst;
    size_t *sst;               /* [nsst] offsets into sst_pool */
    struct xlsx_strbuf sst_pool; /* the strings, each ended by '\0' */
};

/* Open the ZIP of b->path and read its sheets and their parts (workbook
 * and its rels). MS_OK, or the status with the message set; b is cleared
 * by ms_xlsx_book_clear either way. */
int ms_xlsx_book_open(struct xlsx_book *b);
/* The sheet named `name` (any case; NULL: the first) into *out, or an
 * error listing the sheets. */
int ms_xlsx_pick_sheet(const struct xlsx_book *b, const char *name, size_t *out);
/* The shared strings: each <si>'s <t> texts (plain, or the runs' <t>),
 * without the phonetic runs <rPh>. */
int ms_xlsx_read_shared_strings(struct xlsx_book *b);
void ms_xlsx_book_clear(struct xlsx_book *b);

#endif /* MOLDSEG_BURNOFF_XLSX_PRIVATE_H */
