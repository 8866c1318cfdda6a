/* Fuzz target: .xlsx burnoff sheets (ms_burnoff_read_sheet ->
 * src/burnoff/xlsx_book.c and xlsx.c: libzip, libxml2's xmlTextReader over
 * the ZIP entries, workbook.xml and its rels, shared strings, the sheet's
 * cells; then the row checks and groups of burnoff.c). Two kinds of input:
 *
 *   a whole file starting "PK": read as it is (ZIP damage: directory,
 *     sizes, CRCs, compression), first sheet and sheet "Demo", strict and
 *     with --skip-bad-rows;
 *   anything else: the XML parts themselves, "\n----\n" between them, in
 *     the order sheet, shared strings, workbook.xml, workbook.xml.rels
 *     (missing ones: a plain workbook of sheet "Sheet1" at
 *     xl/worksheets/sheet1.xml), stored uncompressed in a ZIP built here,
 *     so that mutations reach the XML readers and the cell logic.
 */
#include "fuzz_common.h"

#include "moldseg/moldseg.h"

#include <zip.h>

static const char *const default_workbook =
    "<workbook xmlns:r=\"http://schemas.openxmlformats.org/officeDocument/2006/relationships\">"
    "<sheets><sheet name=\"Sheet1\" r:id=\"rId1\"/><sheet name=\"Demo\" r:id=\"rId2\"/></sheets>"
    "</workbook>";
static const char *const default_rels =
    "<Relationships><Relationship Id=\"rId1\" Target=\"worksheets/sheet1.xml\"/>"
    "<Relationship Id=\"rId2\" Target=\"/xl/worksheets/sheet1.xml\"/>"
    "<Relationship Id=\"rId3\" Type=\"x/sharedStrings\" Target=\"sharedStrings.xml\"/>"
    "</Relationships>";

static void read_all(const char *path)
{
    static const char *const sheets[] = {NULL, "Demo"};
    for (int s = 0; s < 2; s++)
        for (int skip = 0; skip < 2; skip++) {
            struct ms_burnoff *b = NULL;
            if (ms_burnoff_read_sheet(path, sheets[s], skip, &b) != MS_OK)
                continue;
            const struct ms_burnoff_group *g;
            ms_burnoff_select(b, path, NULL, 0, &g);
            ms_burnoff_free(b);
        }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size >= 2 && data[0] == 'P' && data[1] == 'K') {
        read_all(fuzz_file(data, size, ".xlsx"));
        return 0;
    }
    /* the parts, split at "\n----\n" */
    const char *parts[4] = {NULL, NULL, default_workbook, default_rels};
    size_t lens[4] = {0, 0, strlen(default_workbook), strlen(default_rels)};
    const char *p = (const char *)data, *end = p + size;
    for (int k = 0; k < 4 && p <= end; k++) {
        const char *q = p;
        while (q + 6 <= end && memcmp(q, "\n----\n", 6) != 0)
            q++;
        if (q + 6 > end)
            q = end;
        parts[k] = p;
        lens[k] = (size_t)(q - p);
        p = q + 6;
    }
    static char path[256];
    if (!path[0]) {
        const char *dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
        snprintf(path, sizeof path, "%s/moldseg-fuzz-parts-%ld.xlsx", dir, (long)getpid());
    }
    int err = 0;
    zip_t *za = zip_open(path, ZIP_CREATE | ZIP_TRUNCATE, &err);
    if (!za)
        abort();
    static const char *const names[4] = {"xl/worksheets/sheet1.xml", "xl/sharedStrings.xml",
                                         "xl/workbook.xml", "xl/_rels/workbook.xml.rels"};
    for (int k = 0; k < 4; k++) {
        if (!parts[k])
            continue;
        zip_source_t *src = zip_source_buffer(za, parts[k], lens[k], 0);
        zip_int64_t i = src ? zip_file_add(za, names[k], src, ZIP_FL_OVERWRITE) : -1;
        if (i < 0)
            abort();
        zip_set_file_compression(za, (zip_uint64_t)i, ZIP_CM_STORE, 0);
    }
    if (zip_close(za) != 0)
        abort();
    read_all(path);
    return 0;
}
