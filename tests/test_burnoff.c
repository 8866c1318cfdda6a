/* Tests of burnoff sheets: Eq. (1), statistics, bad rows, group choice. */
#include "testutil.h"

#include <zip.h>

/* ---- XLSX workbooks built in the test (libzip) ----------------------------- */

#define WS_HEAD                                                                          \
    "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"yes\"?>\n"                    \
    "<worksheet xmlns=\"http://schemas.openxmlformats.org/spreadsheetml/2006/main\" "   \
    "xmlns:r=\"http://schemas.openxmlformats.org/officeDocument/2006/relationships\">" \
    "<sheetData>"
#define WS_TAIL "</sheetData></worksheet>"
#define IS(ref, text) "<c r=\"" ref "\" t=\"inlineStr\"><is><t>" text "</t></is></c>"
#define NUM(ref, v) "<c r=\"" ref "\"><v>" v "</v></c>"
/* the usual header in row 1 */
#define HEADER1                                                                            \
    "<row r=\"1\">" IS("A1", "sample") IS("B1", "quarter") IS("C1", "m_cup")                \
        IS("D1", "m_sample_cup") IS("E1", "m_ash") "</row>"

struct entry {
    const char *name, *data; /* data NULL: left out */
    size_t len;              /* 0: strlen(data) */
};

static int zip_store; /* 1: entries stored, not deflated */

/* Write a ZIP of the entries into the test folder; returns its path. */
static const char *write_zip(const char *name, const struct entry *e, size_t n)
{
    static char paths[8][512];
    static int next;
    char *p = paths[next++ % 8];
    snprintf(p, 512, "%s/%s", tu_tmpdir(), name);
    int err = 0;
    zip_t *za = zip_open(p, ZIP_CREATE | ZIP_TRUNCATE, &err);
    if (!za)
        fail_msg("zip_open %s: %d", p, err);
    for (size_t i = 0; i < n; i++) {
        if (!e[i].data)
            continue;
        zip_source_t *src =
            zip_source_buffer(za, e[i].data, e[i].len ? e[i].len : strlen(e[i].data), 0);
        zip_int64_t k = src ? zip_file_add(za, e[i].name, src, ZIP_FL_OVERWRITE) : -1;
        if (k < 0)
            fail_msg("zip_file_add %s: %s", e[i].name, zip_strerror(za));
        zip_set_file_compression(za, (zip_uint64_t)k, zip_store ? ZIP_CM_STORE : ZIP_CM_DEFLATE,
                                 zip_store ? 0 : 1);
    }
    if (zip_close(za) != 0)
        fail_msg("zip_close %s: %s", p, zip_strerror(za));
    return p;
}

static const char *const workbook_one =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<workbook xmlns=\"http://schemas.openxmlformats.org/spreadsheetml/2006/main\" "
    "xmlns:r=\"http://schemas.openxmlformats.org/officeDocument/2006/relationships\">"
    "<sheets><sheet name=\"Sheet1\" sheetId=\"1\" r:id=\"rId7\"/></sheets></workbook>";
/* the sheet's part is not sheet1.xml: found through the relationships */
static const char *const rels_one =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">"
    "<Relationship Id=\"rId3\" "
    "Type=\"http://schemas.openxmlformats.org/officeDocument/2006/relationships/sharedStrings\" "
    "Target=\"strings.xml\"/>"
    "<Relationship Id=\"rId7\" "
    "Type=\"http://schemas.openxmlformats.org/officeDocument/2006/relationships/worksheet\" "
    "Target=\"worksheets/data.xml\"/></Relationships>";

/* A workbook of one sheet "Sheet1" (part xl/worksheets/data.xml) with
 * optional shared strings (part xl/strings.xml). */
static const char *book1(const char *name, const char *sheet_xml, const char *sst_xml)
{
    const struct entry e[] = {{"xl/workbook.xml", workbook_one, 0},
                              {"xl/_rels/workbook.xml.rels", rels_one, 0},
                              {"xl/worksheets/data.xml", sheet_xml, 0},
                              {"xl/strings.xml", sst_xml, 0}};
    return write_zip(name, e, 4);
}

/* Shared strings, a rich-text run and a phonetic run among them, and a
 * sheet with title rows above its header (row 3), rows that skip, cells
 * without references, inline strings, a formula's text result, decimal
 * commas in text cells and empty cells. */
static void xlsx_cells(void **state)
{
    (void)state;
    const char *sst = "<sst xmlns=\"http://schemas.openxmlformats.org/spreadsheetml/2006/main\">"
                      "<si><t>sample</t></si><si><t>quarter</t></si>"
                      "<si><r><t>m_</t></r><r><rPr><b/></rPr><t>cup</t></r></si>"
                      "<si><t>m_sample_cup</t></si><si><t xml:space=\"preserve\"> m_ash </t></si>"
                      "<si><t>Lab sheet &amp; notes</t><rPh sb=\"0\" eb=\"1\"><t>XX</t></rPh></si>"
                      "<si/><si><t>s1</t><rPh sb=\"0\" eb=\"2\"><t>SU</t></rPh></si></sst>";
    const char *sheet =
        WS_HEAD "<row r=\"1\"><c r=\"A1\" t=\"s\"><v>5</v></c></row>"
        "<row r=\"2\">" IS("B2", "quarter m_cup m_ash") "</row>" /* a title, not the header */
        "<row r=\"3\"><c r=\"A3\" t=\"s\"><v>0</v></c><c r=\"B3\" t=\"s\"><v>1</v></c>"
        "<c r=\"C3\" t=\"s\"><v>2</v></c><c r=\"D3\" t=\"s\"><v>3</v></c>"
        "<c r=\"E3\" t=\"s\"><v>4</v></c>" IS("F3", "note") IS("G3", "mixture") "</row>"
        "<row r=\"4\"><c r=\"A4\" t=\"s\"><v>6</v></c></row>" /* an empty shared string */
        "<row r=\"5\"><c r=\"A5\" t=\"s\"><v>7</v></c>" NUM("B5", "1") NUM("C5", "20") NUM("D5", "22")
        "<c r=\"E5\" t=\"str\"><f>20+0.5</f><v>20.5</v></c>" IS("G5", "mix A") "</row>"
        "<row r=\"9\"><c t=\"inlineStr\"><is><t>s2</t></is></c><c><v>4</v></c>"
        "<c t=\"inlineStr\"><is><t>20,0000</t></is></c><c><v>21</v></c>"
        "<c t=\"inlineStr\"><is><r><t>20,</t></r><r><t>25</t></r></is></c>"
        "<c/><c t=\"inlineStr\"><is><t>mix A</t></is></c></row>"
        "<row r=\"10\">" IS("A10", "s3") NUM("B10", "4") NUM("C10", "20") "<c r=\"D10\"/>"
        NUM("E10", "20.3") IS("F10", "D10 was not weighed") "</row>"
        "<row r=\"11\">" IS("A11", "# a comment row, as in CSV") NUM("B11", "7") "</row>"
        "<row r=\"12\"/>" WS_TAIL;
    const char *p = book1("cells.xlsx", sheet, sst);
    struct ms_burnoff *b;
    assert_int_equal(ms_burnoff_read(p, 0, &b), MS_ERR_INPUT);
    assert_message_has("cells.xlsx: Sheet1!D10: empty value, not a mass (column 'm_sample_cup', "
                       "grams)");
    assert_int_equal(ms_burnoff_read(p, 1, &b), MS_OK);
    assert_string_equal(b->sheet, "Sheet1");
    assert_int_equal(b->nrows, 2);
    assert_int_equal(b->nskipped, 1);
    assert_true(tu_contains(b->skipped[0], "Sheet1!D10: empty value"));
    assert_int_equal(b->rows[0].line, 5);
    assert_string_equal(b->rows[0].sample, "s1"); /* its phonetic run left out */
    assert_int_equal(b->rows[0].quarter, 1);
    assert_near(b->rows[0].m_ash_g, 20.5, 0); /* the formula's cached text result */
    assert_near(b->rows[0].phi_percent, 25.0, 1e-12);
    assert_string_equal(b->rows[0].mixture, "mix A");
    assert_int_equal(b->rows[1].line, 9);
    assert_string_equal(b->rows[1].sample, "s2");
    assert_int_equal(b->rows[1].quarter, 4);
    assert_near(b->rows[1].m_cup_g, 20.0, 0);  /* "20,0000": a decimal comma in text */
    assert_near(b->rows[1].m_ash_g, 20.25, 0); /* two rich-text runs "20," "25" */
    assert_near(b->rows[1].phi_percent, 25.0, 1e-12);
    assert_string_equal(b->rows[1].mixture, "mix A"); /* after an empty <c/> */
    assert_int_equal(b->ngroups, 1);
    assert_int_equal(b->groups[0].count[0], 1);
    assert_int_equal(b->groups[0].count[3], 1);
    ms_burnoff_free(b);
}

/* A sheet of one good row and one bad: refused with `message`, and with
 * --skip-bad-rows read with the bad row skipped and listed. */
static void refused_then_skipped(const char *p, const char *message)
{
    struct ms_burnoff *b;
    assert_int_equal(ms_burnoff_read(p, 0, &b), MS_ERR_INPUT);
    assert_message_has(message);
    assert_int_equal(ms_burnoff_read(p, 1, &b), MS_OK);
    assert_int_equal(b->nrows, 1);
    assert_int_equal(b->nskipped, 1);
    assert_true(tu_contains(b->skipped[0], message));
    ms_burnoff_free(b);
}

/* One bad data row 7 below the header: the message names sheet and cell. */
static void expect_bad_xlsx(const char *name, const char *row7, const char *sst,
                            const char *message)
{
    char sheet[4096];
    snprintf(sheet, sizeof sheet,
             "%s" HEADER1 "<row r=\"2\">" IS("A2", "ok") NUM("B2", "2") NUM("C2", "20")
             NUM("D2", "22") NUM("E2", "20.5") "</row><row r=\"7\">%s</row>%s",
             WS_HEAD, row7, WS_TAIL);
    refused_then_skipped(book1(name, sheet, sst), message);
}

static void xlsx_bad_cells(void **state)
{
    (void)state;
    expect_bad_xlsx("c1.xlsx", IS("A7", "s") NUM("B7", "1") IS("C7", "abc") NUM("D7", "22")
                    NUM("E7", "20.5"), NULL,
                    "c1.xlsx: Sheet1!C7: 'abc' is not a mass (column 'm_cup', grams)");
    expect_bad_xlsx("c2.xlsx", IS("A7", "s") NUM("B7", "5") NUM("C7", "20") NUM("D7", "22")
                    NUM("E7", "20.5"), NULL,
                    "c2.xlsx: Sheet1!B7: '5' is not a quarter 1-4 (column 'quarter')");
    expect_bad_xlsx("c3.xlsx", IS("A7", "s") NUM("B7", "1") NUM("C7", "20") NUM("D7", "22")
                    NUM("E7", "19.5"), NULL,
                    "c3.xlsx: Sheet1!E7: m_ash 19.5 g is below m_cup 20 g");
    expect_bad_xlsx("c4.xlsx", IS("A7", "s") NUM("B7", "1") "<c r=\"C7\" t=\"b\"><v>1</v></c>"
                    NUM("D7", "22") NUM("E7", "20.5"), NULL,
                    "c4.xlsx: Sheet1!C7: 'TRUE' is not a mass (column 'm_cup', grams)");
    expect_bad_xlsx("c5.xlsx", IS("A7", "s") NUM("B7", "1") NUM("C7", "20")
                    "<c r=\"D7\" t=\"e\"><f>1/0</f><v>#DIV/0!</v></c>" NUM("E7", "20.5"), NULL,
                    "c5.xlsx: Sheet1!D7: '#DIV/0!' is not a mass (column 'm_sample_cup', grams)");
    expect_bad_xlsx("c6.xlsx", IS("A7", "s") NUM("B7", "1") NUM("C7", "20") NUM("D7", "22")
                    NUM("E7", "22.5"), NULL,
                    "c6.xlsx: Sheet1 row 7: filler content 125 % is outside 0-100 %");
    /* a decimal comma in a text cell is a number, two marks are not */
    expect_bad_xlsx("c7.xlsx", IS("A7", "s") NUM("B7", "1") IS("C7", "20,000.5") NUM("D7", "22")
                    NUM("E7", "20.5"), NULL,
                    "c7.xlsx: Sheet1!C7: '20,000.5' is not a mass (column 'm_cup', grams)");
    /* a shared-string index beyond the strings */
    const char *sst = "<sst xmlns=\"http://schemas.openxmlformats.org/spreadsheetml/2006/main\">"
                      "<si><t>s</t></si><si><t>x</t></si></sst>";
    const char *sheet = WS_HEAD HEADER1 "<row r=\"7\"><c r=\"A7\" t=\"s\"><v>0</v></c>"
                        NUM("B7", "1") NUM("C7", "20") NUM("D7", "22")
                        "<c r=\"E7\" t=\"s\"><v>99</v></c></row>" WS_TAIL;
    struct ms_burnoff *b;
    assert_int_equal(ms_burnoff_read(book1("c8.xlsx", sheet, sst), 1, &b), MS_ERR_INPUT);
    assert_message_has("c8.xlsx: Sheet1!E7: shared string 99 out of range (the workbook has 2)");
    /* no shared strings at all */
    assert_int_equal(ms_burnoff_read(book1("c9.xlsx", sheet, NULL), 1, &b), MS_ERR_INPUT);
    assert_message_has("c9.xlsx: Sheet1!A7: shared string 0 out of range (the workbook has 0)");
}

static const char *const workbook_two =
    "<?xml version=\"1.0\"?>"
    "<x:workbook xmlns:x=\"http://schemas.openxmlformats.org/spreadsheetml/2006/main\" "
    "xmlns:rel=\"http://schemas.openxmlformats.org/officeDocument/2006/relationships\">"
    "<x:sheets><x:sheet name=\"Notes\" sheetId=\"1\" rel:id=\"rId1\"/>"
    "<x:sheet name=\"Lab 2\" sheetId=\"2\" rel:id=\"rId5\"/></x:sheets></x:workbook>";
static const char *const rels_two =
    "<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">"
    "<Relationship Id=\"rId5\" Type=\"x/worksheet\" Target=\"/xl/worksheets/lab.xml\"/>"
    "<Relationship Id=\"rId1\" Type=\"x/worksheet\" Target=\"worksheets/sheet1.xml\"/>"
    "</Relationships>";

static void xlsx_sheets(void **state)
{
    (void)state;
    const char *notes = WS_HEAD "<row r=\"1\">" IS("A1", "the data are on sheet Lab 2")
        "</row>" WS_TAIL;
    const char *lab = WS_HEAD HEADER1 "<row r=\"2\">" IS("A2", "s") NUM("B2", "3")
        NUM("C2", "20") NUM("D2", "22") NUM("E2", "20.6") "</row>"
        "<row r=\"3\">" IS("A3", "t") NUM("B3", "3") NUM("C3", "20") NUM("D3", "22")
        "<c r=\"E3\"><v>abc</v></c></row>" WS_TAIL;
    const struct entry e[] = {{"xl/workbook.xml", workbook_two, 0},
                              {"xl/_rels/workbook.xml.rels", rels_two, 0},
                              {"xl/worksheets/sheet1.xml", notes, 0},
                              {"xl/worksheets/lab.xml", lab, 0}};
    const char *p = write_zip("two.xlsx", e, 4);
    struct ms_burnoff *b;
    /* the first sheet by default: it has no header */
    assert_int_equal(ms_burnoff_read(p, 0, &b), MS_ERR_INPUT);
    assert_message_has("two.xlsx: Notes row 1: no column 'sample' in the header");
    assert_int_equal(ms_burnoff_read_sheet(p, "lab 2", 1, &b), MS_OK); /* case ignored */
    assert_string_equal(b->sheet, "Lab 2");
    assert_int_equal(b->nrows, 1);
    assert_near(b->rows[0].phi_percent, 30.0, 1e-12);
    assert_int_equal(b->nskipped, 1); /* a quoted sheet name in the location */
    assert_true(tu_contains(b->skipped[0], "two.xlsx: 'Lab 2'!E3: 'abc' is not a mass"));
    ms_burnoff_free(b);
    assert_int_equal(ms_burnoff_read_sheet(p, "Sheet1", 0, &b), MS_ERR_INPUT);
    assert_message_has("two.xlsx: no sheet 'Sheet1' in the workbook (its sheets: 'Notes', "
                       "'Lab 2')");
    assert_null(b);
    /* a sheet name for a CSV file */
    assert_int_equal(ms_burnoff_read_sheet(tu_write("plain.csv", "sample,quarter,m_cup,"
                                                                 "m_sample_cup,m_ash\n"
                                                                 "s,1,20,22,20.5\n"),
                                           "Sheet1", 0, &b),
                     MS_ERR_INPUT);
    assert_message_has("plain.csv: --sheet Sheet1: a CSV sheet has no sheets");
}

static void xlsx_refused(void **state)
{
    (void)state;
    struct ms_burnoff *b = NULL;
    /* not a ZIP */
    assert_int_equal(ms_burnoff_read(tu_write("text.xlsx", "sample,quarter\n"), 0, &b),
                     MS_ERR_INPUT);
    assert_message_has("text.xlsx: not an XLSX workbook: not a ZIP file");
    assert_null(b);
    /* a ZIP that is no workbook (an .ods, a .docx) */
    const struct entry ods[] = {{"content.xml", "<office:document-content/>", 0}};
    assert_int_equal(ms_burnoff_read(write_zip("sheet.ods.xlsx", ods, 1), 0, &b), MS_ERR_INPUT);
    assert_message_has("sheet.ods.xlsx: a ZIP file without xl/workbook.xml: not an Excel .xlsx "
                       "workbook");
    /* damaged XML: the sheet breaks off; the workbook's XML is broken */
    assert_int_equal(ms_burnoff_read(book1("cut.xlsx", WS_HEAD HEADER1 "<row r=\"2\"><c r=\"A2\" "
                                                       "t=\"inlineStr\"><is><t>s",
                                           NULL),
                                     0, &b),
                     MS_ERR_INPUT);
    assert_message_has("cut.xlsx: xl/worksheets/data.xml: damaged XML: line 2: ");
    const struct entry wb_bad[] = {{"xl/workbook.xml", "<workbook><sheets><sheet name=\"a\"></wb>",
                                    0},
                                   {"xl/_rels/workbook.xml.rels", rels_one, 0}};
    assert_int_equal(ms_burnoff_read(write_zip("wb.xlsx", wb_bad, 2), 0, &b), MS_ERR_INPUT);
    assert_message_has("wb.xlsx: xl/workbook.xml: damaged XML: line 1: ");
    /* a byte changed inside a stored entry: its CRC does not match */
    zip_store = 1;
    const char *pc = book1("crc.xlsx", WS_HEAD HEADER1 "<row r=\"2\">" IS("A2", "s") NUM("B2", "1")
                           NUM("C2", "20") NUM("D2", "22") NUM("E2", "20.5") "</row>" WS_TAIL,
                           NULL);
    zip_store = 0;
    {
        FILE *fp = fopen(pc, "r+b");
        char buf[4096];
        size_t n = fread(buf, 1, sizeof buf, fp);
        long at = -1;
        for (size_t i = 0; i + 4 <= n && at < 0; i++)
            if (memcmp(buf + i, "20.5", 4) == 0)
                at = (long)i;
        assert_true(at >= 0);
        fseek(fp, at, SEEK_SET);
        fputc('3', fp); /* 30.5: still well-formed XML */
        fclose(fp);
    }
    assert_int_equal(ms_burnoff_read(pc, 0, &b), MS_ERR_INPUT);
    assert_message_has("crc.xlsx: xl/worksheets/data.xml: damaged ZIP entry: CRC error");
    /* a required column missing: the row with most of them is named */
    assert_int_equal(ms_burnoff_read(book1("nocol.xlsx",
                                           WS_HEAD "<row r=\"1\">" IS("A1", "Lab sheet") "</row>"
                                           "<row r=\"2\">" IS("A2", "sample") IS("B2", "quarter")
                                           IS("C2", "m_cup") IS("D2", "m_sample_cup") "</row>"
                                           "<row r=\"3\">" IS("A3", "s") NUM("B3", "1") "</row>"
                                           WS_TAIL,
                                           NULL),
                                     0, &b),
                     MS_ERR_INPUT);
    assert_message_has("nocol.xlsx: Sheet1 row 2: no column 'm_ash' in the header");
    assert_int_equal(ms_burnoff_read(book1("empty.xlsx", WS_HEAD WS_TAIL, NULL), 0, &b),
                     MS_ERR_INPUT);
    assert_message_has("empty.xlsx: sheet Sheet1 is empty: no header row");
    /* the sheet's part missing */
    const struct entry nopart[] = {{"xl/workbook.xml", workbook_one, 0},
                                   {"xl/_rels/workbook.xml.rels", rels_one, 0}};
    assert_int_equal(ms_burnoff_read(write_zip("nopart.xlsx", nopart, 2), 0, &b), MS_ERR_INPUT);
    assert_message_has("nopart.xlsx: sheet Sheet1: its part xl/worksheets/data.xml is not in the "
                       "workbook");
    /* more data cells than a grid holds: a header of 16,384 columns (A to
     * XFD) and rows below it */
    {
        size_t cap = 16384 * 64 + 1100 * 64 + 4096, len = 0;
        char *xml = malloc(cap);
        assert_non_null(xml);
        len += (size_t)snprintf(xml + len, cap - len, "%s<row r=\"1\">" IS("A1", "sample")
                                IS("B1", "quarter") IS("C1", "m_cup") IS("D1", "m_sample_cup")
                                IS("E1", "m_ash"), WS_HEAD);
        for (unsigned c = 5; c < 16384; c++) {
            char letters[4] = {0};
            unsigned k = c + 1;
            int n = k > 702 ? 3 : k > 26 ? 2 : 1;
            for (int i = n - 1; i >= 0; i--, k = (k - 1) / 26)
                letters[i] = (char)('A' + (k - 1) % 26);
            len += (size_t)snprintf(xml + len, cap - len,
                                    "<c r=\"%s1\" t=\"inlineStr\"><is><t>c%u</t></is></c>",
                                    letters, c);
        }
        len += (size_t)snprintf(xml + len, cap - len, "</row>");
        for (int r = 2; r < 1100; r++)
            len += (size_t)snprintf(xml + len, cap - len,
                                    "<row r=\"%d\"><c r=\"A%d\"><v>1</v></c></row>", r, r);
        snprintf(xml + len, cap - len, "%s", WS_TAIL);
        assert_int_equal(ms_burnoff_read(book1("wide.xlsx", xml, NULL), 0, &b), MS_ERR_INPUT);
        free(xml);
        assert_message_has("wide.xlsx: more than 16777216 cells (1025 rows of 16384 columns)");
    }
    /* a part absurdly large uncompressed (a ZIP bomb): refused by its size */
    size_t big = ((size_t)256 << 20) + 4096;
    char *spaces = malloc(big);
    assert_non_null(spaces);
    memset(spaces, ' ', big);
    memcpy(spaces, WS_HEAD, strlen(WS_HEAD));
    const struct entry bomb[] = {{"xl/workbook.xml", workbook_one, 0},
                                 {"xl/_rels/workbook.xml.rels", rels_one, 0},
                                 {"xl/worksheets/data.xml", spaces, big}};
    const char *pb = write_zip("bomb.xlsx", bomb, 3);
    free(spaces);
    assert_int_equal(ms_burnoff_read(pb, 0, &b), MS_ERR_INPUT);
    assert_message_has("bomb.xlsx: xl/worksheets/data.xml is 256 MiB uncompressed; moldseg reads "
                       "workbook parts up to 256 MiB");
    assert_null(b);
}

/* The bundled .xlsx fixtures (fixtures/README.md) give the rows and groups
 * of the CSV sheets they were made from. */
static void xlsx_fixtures_match_csv(void **state)
{
    (void)state;
    const char *fix = getenv("MOLDSEG_FIXTURES");
    assert_non_null(fix);
    static const char *const pairs[][2] = {
        {"burnoff/plaque_20cm3s_xlsxwriter.xlsx", "burnoff/plaque_20cm3s.csv"},
        {"burnoff/plaque_5cm3s_libreoffice.xlsx", "burnoff/plaque_5cm3s.csv"}};
    for (int k = 0; k < 2; k++) {
        char px[1024], pc[1024];
        snprintf(px, sizeof px, "%s/%s", fix, pairs[k][0]);
        snprintf(pc, sizeof pc, "%s/%s", fix, pairs[k][1]);
        struct ms_burnoff *x, *c;
        if (ms_burnoff_read(px, 0, &x) != MS_OK)
            fail_msg("%s: %s", px, ms_error_message());
        assert_int_equal(ms_burnoff_read(pc, 0, &c), MS_OK);
        assert_int_equal(x->nrows, c->nrows);
        assert_true(x->nrows >= 100);
        assert_int_equal(x->nskipped, 0);
        for (size_t i = 0; i < c->nrows; i++) {
            const struct ms_burnoff_row *a = &x->rows[i], *r = &c->rows[i];
            assert_string_equal(a->sample, r->sample);
            assert_int_equal(a->quarter, r->quarter);
            assert_near(a->m_cup_g, r->m_cup_g, 1e-12);
            assert_near(a->m_sample_cup_g, r->m_sample_cup_g, 1e-12);
            assert_near(a->m_ash_g, r->m_ash_g, 1e-12);
            assert_near(a->phi_percent, r->phi_percent, 1e-12);
            assert_string_equal(a->mixture, r->mixture);
            assert_near(a->rate_cm3_s, r->rate_cm3_s, 0);
        }
        assert_int_equal(x->ngroups, c->ngroups);
        for (size_t g = 0; g < c->ngroups; g++) {
            assert_string_equal(x->groups[g].mixture, c->groups[g].mixture);
            assert_near(x->groups[g].rate_cm3_s, c->groups[g].rate_cm3_s, 0);
            for (int q = 0; q < MS_QUARTERS; q++) {
                assert_int_equal(x->groups[g].count[q], c->groups[g].count[q]);
                assert_near(x->groups[g].mean_percent[q], c->groups[g].mean_percent[q], 1e-12);
                assert_near(x->groups[g].sd_percent[q], c->groups[g].sd_percent[q], 1e-12);
            }
        }
        if (k == 0) {
            /* tools/xlsx_sheet: title rows 1-2, header row 4, first data row 5 with its
             * m_ash a text cell "22,8814" and its note an empty cell */
            assert_int_equal(x->rows[0].line, 5);
            assert_near(x->rows[0].m_ash_g, 22.8814, 0);
            assert_string_equal(x->sheet, "Burnoff");
            /* its second sheet: the demo's group only */
            struct ms_burnoff *d;
            assert_int_equal(ms_burnoff_read_sheet(px, "Demo", 0, &d), MS_OK);
            assert_int_equal(d->ngroups, 1);
            assert_string_equal(d->groups[0].mixture, "25wt%-125um");
            const struct ms_burnoff_group *cg;
            assert_int_equal(ms_burnoff_select(c, pc, "25wt%-125um", 20, &cg), MS_OK);
            for (int q = 0; q < MS_QUARTERS; q++)
                assert_near(d->groups[0].mean_percent[q], cg->mean_percent[q], 1e-12);
            ms_burnoff_free(d);
        } else {
            /* LibreOffice: one row per CSV line, the comment lines as '#' rows */
            for (size_t i = 0; i < c->nrows; i++)
                assert_int_equal(x->rows[i].line, c->rows[i].line);
        }
        ms_burnoff_free(x);
        ms_burnoff_free(c);
    }
}

static void eq1(void **state)
{
    (void)state;
    /* cup 31.4159 g, cup + sample 33.7236 g, cup + ash 32.0007 g: 0.5848 g of
     * ash in 2.3077 g of sample, 25.341248862504 % (worked out by hand) */
    assert_near(ms_burnoff_phi(31.4159, 33.7236, 32.0007), 25.341248862503792, 1e-10);
    assert_near(ms_burnoff_phi(20, 22, 20.5), 25.0, 1e-12);
    /* no ash: 0 %; all ash (nothing burnt off): 100 % */
    assert_near(ms_burnoff_phi(18.2718, 21.0044, 18.2718), 0.0, 1e-12);
    assert_near(ms_burnoff_phi(18.2718, 21.0044, 21.0044), 100.0, 1e-12);
}

static void sheet_with_decimal_commas(void **state)
{
    (void)state;
    const char *p = tu_write("b1.csv", "# lab sheet\nSample;Quarter;M_Cup;m_sample_cup;m_ash;note\n"
                                       "A1;1;20,0000;22,0000;20,5000;ok\n"
                                       "A2;1;21,0000;23,0000;21,5200;\n"
                                       "A3;1;22,0000;24,0000;22,4800;\n"
                                       "B1;4;20,0000;21,0000;20,2385;\n");
    struct ms_burnoff *b;
    assert_int_equal(ms_burnoff_read(p, 0, &b), MS_OK);
    assert_int_equal(b->nrows, 4);
    assert_int_equal(b->ngroups, 1);
    const struct ms_burnoff_group *g = &b->groups[0];
    assert_int_equal(g->count[0], 3);
    assert_int_equal(g->count[1], 0);
    assert_int_equal(g->count[3], 1);
    assert_near(g->mean_percent[0], 25.0, 1e-9);
    assert_near(g->sd_percent[0], 1.0, 1e-9); /* 25, 26, 24: sd (n-1) = 1 */
    assert_near(g->mean_percent[3], 23.85, 1e-9);
    assert_true(isnan(g->sd_percent[3])); /* one specimen: no sd (it used to read 0.000) */
    assert_int_equal(b->rows[0].line, 3);
    assert_string_equal(b->rows[0].sample, "A1");
    const struct ms_burnoff_group *sel;
    assert_int_equal(ms_burnoff_select(b, p, "anything", 20, &sel), MS_OK); /* the only group */
    ms_burnoff_free(b);
}

static void expect_bad(const char *name, const char *row, const char *message)
{
    char text[1024];
    snprintf(text, sizeof text, "sample,quarter,m_cup,m_sample_cup,m_ash\nok,2,20,22,20.5\n%s\n", row);
    refused_then_skipped(tu_write(name, text), message);
}

static void bad_rows(void **state)
{
    (void)state;
    expect_bad("x1.csv", "s,1,20,,20.5",
               "x1.csv:3: empty value, not a mass (column 'm_sample_cup', grams)");
    expect_bad("x2.csv", "s,1,20,22,19.5", "x2.csv:3: m_ash 19.5 g is below m_cup 20 g");
    expect_bad("x3.csv", "s,1,20,20,20", "x3.csv:3: m_sample_cup 20 g is not above m_cup 20 g");
    /* a negative cup mass used to pass every other check (93.98 wt%) */
    expect_bad("x3n.csv", "s,1,-22.5,22,20.5", "x3n.csv:3: m_cup -22.5 g is not a positive mass");
    expect_bad("x3z.csv", "s,1,0,22,20.5", "x3z.csv:3: m_cup 0 g is not a positive mass");
    expect_bad("x4.csv", "s,1,20,22,22.5", "x4.csv:3: filler content 125 % is outside 0-100 %");
    expect_bad("x5.csv", "s,5,20,22,20.5", "x5.csv:3: '5' is not a quarter 1-4 (column 'quarter')");
    expect_bad("x6.csv", "s,1,20,2x2,20.5",
               "x6.csv:3: '2x2' is not a mass (column 'm_sample_cup', grams)");
    expect_bad("x6i.csv", "s,1,20,inf,20.5",
               "x6i.csv:3: 'inf' is not a finite mass (column 'm_sample_cup', grams)");
    struct ms_burnoff *b;
    assert_int_equal(ms_burnoff_read(tu_write("x7.csv", "sample,quarter,m_cup,m_ash\n"), 0, &b),
                     MS_ERR_INPUT);
    assert_message_has("x7.csv:1: no column 'm_sample_cup' in the header");
    /* conflicting spellings of one column */
    assert_int_equal(ms_burnoff_read(tu_write("x9.csv", "sample,quarter,m_cup,m_cup_g,"
                                                        "m_sample_cup,m_ash\ns,1,20,21,22,20.5\n"),
                                     0, &b),
                     MS_ERR_INPUT);
    assert_message_has("x9.csv:1: columns 'm_cup' and 'm_cup_g' both give m_cup: keep one");
    /* what a file is when it is not a CSV table: a ZIP is read as a
     * workbook (this one is none) */
    assert_int_equal(ms_burnoff_read(tu_write("book.csv", "PK\003\004xl/workbook.xml"), 0, &b),
                     MS_ERR_INPUT);
    assert_message_has("book.csv: not a");
    {
        const char *p16 = tu_write("u16.csv", "");
        FILE *fp = fopen(p16, "wb");
        const unsigned char bom16[] = {0xFF, 0xFE, 's', 0, ',', 0, 'q', 0, '\n', 0};
        fwrite(bom16, 1, sizeof bom16, fp);
        fclose(fp);
        assert_int_equal(ms_burnoff_read(p16, 0, &b), MS_ERR_INPUT);
        assert_message_has("u16.csv: UTF-16 text, not UTF-8");
    }
    /* a spreadsheet's trailing ";;;;" rows are ignored */
    assert_int_equal(ms_burnoff_read(tu_write("xl.csv", "sample;quarter;m_cup;m_sample_cup;m_ash\n"
                                                        "a;1;20;22;20,5\n;;;;\n;;;;\n"),
                                     0, &b),
                     MS_OK);
    assert_int_equal(b->nrows, 1);
    ms_burnoff_free(b);
    assert_int_equal(ms_burnoff_read(tu_write("x8.csv", "sample,quarter,m_cup,m_sample_cup,m_ash\n"
                                                        "s,1,20,20,20\n"),
                                     1, &b),
                     MS_ERR_INPUT);
    assert_message_has("x8.csv: no usable rows");
}

static void groups_and_selection(void **state)
{
    (void)state;
    const char *p = tu_write("g.csv", "sample,quarter,m_cup_g,m_sample_cup_g,m_ash_g,mixture,"
                                      "injection_rate_cm3_s\n"
                                      "a,1,20,22,20.5,10wt%-75um,5\n"
                                      "b,1,20,22,20.6,10wt%-75um,20\n"
                                      "c,1,20,22,20.7,25wt%-125um,20\n");
    struct ms_burnoff *b;
    assert_int_equal(ms_burnoff_read(p, 0, &b), MS_OK);
    assert_int_equal(b->ngroups, 3);
    const struct ms_burnoff_group *g;
    assert_int_equal(ms_burnoff_select(b, p, "10wt%-75um", 20, &g), MS_OK);
    assert_near(g->mean_percent[0], 30.0, 1e-9);
    assert_int_equal(ms_burnoff_select(b, p, "25wt%-125um", 0, &g), MS_OK);
    assert_near(g->mean_percent[0], 35.0, 1e-9);
    assert_int_equal(ms_burnoff_select(b, p, "10wt%-75um", 0, &g), MS_ERR_INPUT);
    assert_message_has("several of the sheet's groups match");
    assert_int_equal(ms_burnoff_select(b, p, "40wt%-250um", 0, &g), MS_ERR_INPUT);
    assert_message_has("none of the sheet's groups match");
    ms_burnoff_free(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(eq1),
        cmocka_unit_test(sheet_with_decimal_commas),
        cmocka_unit_test(bad_rows),
        cmocka_unit_test(groups_and_selection),
        cmocka_unit_test(xlsx_cells),
        cmocka_unit_test(xlsx_bad_cells),
        cmocka_unit_test(xlsx_sheets),
        cmocka_unit_test(xlsx_refused),
        cmocka_unit_test(xlsx_fixtures_match_csv),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
