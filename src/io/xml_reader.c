/* moldseg — the streaming XML reader of the Moldflow importer: libxml2's
 * xmlTextReader (no DOM), its error handlers, element and text events.
 *
 * The declared encoding (windows-1252) is honoured; stray character data
 * (the "/>" lines) and comments are ignored; libxml2's messages are kept for
 * ours and never printed.
 */
#include "common/fileio.h"
#include "io/xml_private.h"

#include "common/fileio.h"
#include "moldseg/error.h"

#include <libxml/xmlerror.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static void on_xml_error(void *arg, const char *msg, xmlParserSeverities sev,
                         xmlTextReaderLocatorPtr loc)
{
    struct xml_reader *rd = arg;
    if (sev != XML_PARSER_SEVERITY_ERROR && sev != XML_PARSER_SEVERITY_VALIDITY_ERROR)
        return;
    if (rd->errmsg[0])
        return;
    char m[400];
    snprintf(m, sizeof m, "%s", msg);
    size_t n = strlen(m);
    while (n && (m[n - 1] == '\n' || m[n - 1] == ' '))
        m[--n] = '\0';
    for (char *q = m; *q; q++)
        if (*q == '\n')
            *q = ' ';
    /* the parser's line (where the text breaks off), not the line of the
     * node being read, which can be far above it */
    int line = rd->r ? xmlTextReaderGetParserLineNumber(rd->r) : 0;
    if (line <= 0)
        line = xmlTextReaderLocatorLineNumber(loc);
    snprintf(rd->errmsg, sizeof rd->errmsg, "%s:%d: not well-formed XML: %s", rd->path, line, m);
}

/* libxml2's own messages (encoding errors come this way): kept for ours,
 * never printed. */
static void on_generic_error(void *arg, const char *fmt, ...)
{
    struct xml_reader *rd = arg;
    if (rd->errmsg[0])
        return;
    char m[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(m, sizeof m, fmt, ap);
    va_end(ap);
    size_t n = strlen(m);
    while (n && (m[n - 1] == '\n' || m[n - 1] == ' '))
        m[--n] = '\0';
    snprintf(rd->errmsg, sizeof rd->errmsg, "%s: not readable XML: %s", rd->path, m);
}

size_t ms_xml_line(const struct xml_reader *rd)
{
    xmlNodePtr n = xmlTextReaderCurrentNode(rd->r);
    long l = n ? xmlGetLineNo(n) : -1;
    if (l <= 0)
        l = xmlTextReaderGetParserLineNumber(rd->r);
    return l > 0 ? (size_t)l : 0;
}

void ms_xml_trim(char *s)
{
    size_t a = 0, n = strlen(s);
    while (a < n && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r' || s[a] == '\n'))
        a++;
    while (n > a && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r' || s[n - 1] == '\n'))
        n--;
    memmove(s, s + a, n - a);
    s[n - a] = '\0';
}

void ms_xml_attr(const struct xml_reader *rd, const char *name, char *out, size_t n)
{
    xmlChar *v = xmlTextReaderGetAttribute(rd->r, (const xmlChar *)name);
    snprintf(out, n, "%s", v ? (const char *)v : "");
    if (v)
        xmlFree(v);
    ms_xml_trim(out);
}

int ms_xml_has_attr(const struct xml_reader *rd, const char *name)
{
    xmlChar *v = xmlTextReaderGetAttribute(rd->r, (const xmlChar *)name);
    if (v)
        xmlFree(v);
    return v != NULL;
}

/* Append character data to the text being collected. */
static int append_text(struct xml_reader *rd, const char *v)
{
    size_t n = v ? strlen(v) : 0;
    if (rd->ntext + n + 1 > rd->captext) {
        size_t cap = (rd->ntext + n + 1) * 2;
        char *p = realloc(rd->text, cap);
        if (!p)
            return ms_error(MS_ERR_NOMEM, "%s: out of memory", rd->path);
        rd->text = p;
        rd->captext = cap;
    }
    memcpy(rd->text + rd->ntext, v, n);
    rd->ntext += n;
    rd->text[rd->ntext] = '\0';
    return MS_OK;
}

/* The events of one node of the stream. */
static int on_node(struct xml_reader *rd, const struct xml_events *ev, void *arg,
                   int *root_seen)
{
    int type = xmlTextReaderNodeType(rd->r);
    const char *name = (const char *)xmlTextReaderConstName(rd->r);
    int rc = MS_OK;
    if (type == XML_READER_TYPE_ELEMENT) {
        int empty = xmlTextReaderIsEmptyElement(rd->r);
        if (rd->depth < 32)
            snprintf(rd->stack[rd->depth], sizeof rd->stack[0], "%s", name);
        rd->depth++;
        *root_seen = 1;
        rc = ev->start(arg, name);
        rd->collecting = ev->is_text(name);
        rd->ntext = 0;
        if (empty && rc == MS_OK) {
            if (rd->collecting) {
                char nothing[1] = "";
                rc = ev->text(arg, name, nothing);
            }
            rd->collecting = 0;
            if (rc == MS_OK)
                rc = ev->end(arg, name);
            rd->depth--;
        }
    } else if (type == XML_READER_TYPE_TEXT || type == XML_READER_TYPE_CDATA ||
               type == XML_READER_TYPE_SIGNIFICANT_WHITESPACE) {
        if (rd->collecting) /* else stray character data such as the "/>" lines */
            rc = append_text(rd, (const char *)xmlTextReaderConstValue(rd->r));
    } else if (type == XML_READER_TYPE_END_ELEMENT) {
        if (rd->collecting) {
            if (!rd->text) {
                rd->text = calloc(1, 16);
                rd->captext = 16;
            }
            if (!rd->text)
                return ms_error(MS_ERR_NOMEM, "%s: out of memory", rd->path);
            rd->text[rd->ntext] = '\0';
            rc = ev->text(arg, name, rd->text);
            rd->collecting = 0;
        }
        if (rc == MS_OK)
            rc = ev->end(arg, name);
        rd->depth--;
    }
    return rc;
}

int ms_xml_read(struct xml_reader *rd, const char *path, const struct xml_events *ev, void *arg)
{
    rd->path = path;
    rd->errmsg[0] = '\0';
    rd->depth = 0;
    rd->collecting = 0;
    ms_xml_register_cp1252();
    /* from here on, every return goes through the end: libxml2 must not be
     * left calling back into rd */
    xmlSetGenericErrorFunc(rd, on_generic_error);
    int ret = 0, rc = MS_OK, root_seen = 0;
    if (ms_input_check(path)) {
        rc = MS_ERR_INPUT;
        goto end;
    }
    rd->r = xmlReaderForFile(path, NULL, XML_PARSE_NONET | XML_PARSE_HUGE | XML_PARSE_COMPACT);
    if (!rd->r) {
        rc = ms_file_open_error(path);
        goto end;
    }
    xmlTextReaderSetErrorHandler(rd->r, on_xml_error, rd);
    struct stat st;
    double size = stat(path, &st) == 0 ? (double)st.st_size : 0.0;
    char what[1100];
    snprintf(what, sizeof what, "reading %s", path);
    ms_import_progress(what, 0.0, size);
    long reported = 0, nodes = 0;
    while (rc == MS_OK && (ret = xmlTextReaderRead(rd->r)) == 1) {
        rc = on_node(rd, ev, arg, &root_seen);
        if (++nodes % 4096 == 0) { /* now and then: what the parser has consumed */
            if (rc == MS_OK && ms_stop_signal()) /* Ctrl-C honoured during the read */
                rc = ms_error(MS_ERR_STOPPED, "%s: stopped (signal %d) while reading", path,
                              ms_stop_signal());
            long done = xmlTextReaderByteConsumed(rd->r);
            if (done - reported >= 256 * 1024) {
                ms_import_progress(what, (double)done, size);
                reported = done;
            }
        }
    }
    if (rc == MS_OK && ret != 0)
        rc = ms_error(MS_ERR_INPUT, "%s", rd->errmsg[0] ? rd->errmsg : "not well-formed XML");
    if (rc == MS_OK && !root_seen)
        rc = ms_error(MS_ERR_INPUT, "%s: no XML element: not a Moldflow XML file", path);
    if (rc == MS_OK && rd->depth != 0) {
        /* the innermost element recorded (only the first 32 levels are) */
        int open = rd->depth < 1 ? 0 : rd->depth > 32 ? 31 : rd->depth - 1;
        rc = ms_error(MS_ERR_INPUT, "%s:%zu: the file ends inside <%s>: truncated", path,
                      ms_xml_line(rd), rd->stack[open]);
    }
end:
    if (rd->r)
        xmlFreeTextReader(rd->r);
    rd->r = NULL;
    xmlSetGenericErrorFunc(NULL, NULL);
    return rc;
}

void ms_xml_reader_clear(struct xml_reader *rd)
{
    free(rd->text);
    rd->text = NULL;
    rd->ntext = rd->captext = 0;
}
