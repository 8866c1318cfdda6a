/* End-to-end tests of .xlsx burnoff sheets through the moldseg program:
 * `burnoff --json/--csv` (parsed back), refusals without output, and
 * `run --measured` / `compare` giving the same RMSE from the workbook as
 * from the CSV sheet it was made from. A program of its own (not test_cli,
 * which takes minutes): its runs are short.
 * usage: test_burnoff_cli MOLDSEG_BINARY FIXTURES_DIR */
#include "testutil.h"
#include "cli_testutil.h"

#include "common/table.h"

#include <json-c/json.h>
#include <limits.h>
#include <math.h>
#include <zip.h>

/* A workbook whose sheet's XML breaks off in row 3. */
static const char *broken_workbook(const char *name)
{
    static const char *const parts[][2] = {
        {"xl/workbook.xml",
         "<workbook xmlns:r=\"http://schemas.openxmlformats.org/officeDocument/2006/"
         "relationships\"><sheets><sheet name=\"Sheet1\" r:id=\"rId1\"/></sheets></workbook>"},
        {"xl/_rels/workbook.xml.rels",
         "<Relationships><Relationship Id=\"rId1\" Target=\"worksheets/sheet1.xml\"/>"
         "</Relationships>"},
        {"xl/worksheets/sheet1.xml",
         "<worksheet><sheetData>\n<row r=\"1\"><c r=\"A1\" t=\"inlineStr\"><is><t>sample</t>"
         "</is></c></row>\n<row r=\"3\"><c r=\"A3\"><v>1</"}};
    const char *p = tmp(name);
    int err;
    zip_t *za = zip_open(p, ZIP_CREATE | ZIP_TRUNCATE, &err);
    assert_non_null(za);
    for (int i = 0; i < 3; i++) {
        zip_source_t *src = zip_source_buffer(za, parts[i][1], strlen(parts[i][1]), 0);
        assert_true(src && zip_file_add(za, parts[i][0], src, 0) >= 0);
    }
    assert_int_equal(zip_close(za), 0);
    return p;
}

#define XLSX "burnoff/plaque_20cm3s_xlsxwriter.xlsx"
#define CSV "burnoff/plaque_20cm3s.csv"


static double get_double(json_object *o, const char *key)
{
    json_object *v;
    if (!json_object_object_get_ex(o, key, &v))
        fail_msg("no '%s' in the JSON", key);
    return json_object_get_double(v);
}

static void burnoff_outputs(void **state)
{
    (void)state;
    use_dir("burnoff_outputs");
    struct ms_burnoff *ref;
    assert_int_equal(ms_burnoff_read(fixture(CSV), 0, &ref), MS_OK);
    const char *json = tmp("b.json"), *csv = tmp("b.csv");
    const char *a[] = {"burnoff", fixture(XLSX), "--json", json, "--csv", csv, NULL};
    if (run(a) != 0)
        fail_msg("burnoff: %s", err_text);
    assert_true(tu_contains(out_text, "mixture '25wt%-125um', 20 cm3/s"));

    json_object *root = json_object_from_file(json), *rows, *groups, *v;
    assert_non_null(root);
    assert_true(json_object_object_get_ex(root, "sheet", &v));
    assert_string_equal(json_object_get_string(v), "Burnoff");
    assert_true(json_object_object_get_ex(root, "rows", &rows));
    assert_int_equal(json_object_array_length(rows), ref->nrows);
    for (size_t i = 0; i < ref->nrows; i++) {
        json_object *r = json_object_array_get_idx(rows, i);
        assert_true(json_object_object_get_ex(r, "sample", &v));
        assert_string_equal(json_object_get_string(v), ref->rows[i].sample);
        assert_true(json_object_object_get_ex(r, "mixture", &v));
        assert_string_equal(json_object_get_string(v), ref->rows[i].mixture);
        assert_near(get_double(r, "quarter"), ref->rows[i].quarter, 0);
        assert_near(get_double(r, "m_cup_g"), ref->rows[i].m_cup_g, 0);
        assert_near(get_double(r, "m_sample_cup_g"), ref->rows[i].m_sample_cup_g, 0);
        assert_near(get_double(r, "m_ash_g"), ref->rows[i].m_ash_g, 0);
        assert_near(get_double(r, "phi_wt_percent"), ref->rows[i].phi_percent, 1e-12);
        assert_near(get_double(r, "injection_rate_cm3_s"), ref->rows[i].rate_cm3_s, 0);
        /* the sheet row: title rows 1-2, header in row 4 */
        assert_near(get_double(r, "row"), (double)(i + 5), 0);
    }
    assert_true(json_object_object_get_ex(root, "groups", &groups));
    assert_int_equal(json_object_array_length(groups), ref->ngroups);
    for (size_t g = 0; g < ref->ngroups; g++) {
        json_object *go = json_object_array_get_idx(groups, g), *qs;
        assert_true(json_object_object_get_ex(go, "mixture", &v));
        assert_string_equal(json_object_get_string(v), ref->groups[g].mixture);
        assert_near(get_double(go, "injection_rate_cm3_s"), ref->groups[g].rate_cm3_s, 0);
        assert_true(json_object_object_get_ex(go, "quarters", &qs));
        assert_int_equal(json_object_array_length(qs), MS_QUARTERS);
        for (int q = 0; q < MS_QUARTERS; q++) {
            json_object *qo = json_object_array_get_idx(qs, (size_t)q);
            assert_near(get_double(qo, "n"), (double)ref->groups[g].count[q], 0);
            assert_near(get_double(qo, "mean_wt_percent"), ref->groups[g].mean_percent[q], 1e-12);
            assert_near(get_double(qo, "sd_wt_percent"), ref->groups[g].sd_percent[q], 1e-12);
        }
    }
    json_object_put(root);

    /* the CSV table: one row per group and quarter */
    struct ms_table *t = ms_table_read(csv);
    assert_non_null(t);
    assert_int_equal(ms_table_delimiter(t), ',');
    assert_int_equal(ms_table_nrows(t), ref->ngroups * MS_QUARTERS);
    int cm = ms_table_find(t, "mixture"), cr = ms_table_find(t, "injection_rate_cm3_s"),
        cq = ms_table_find(t, "quarter"), cmean = ms_table_find(t, "mean_wt_percent"),
        csd = ms_table_find(t, "sd_wt_percent"), cn = ms_table_find(t, "n");
    assert_true(cm >= 0 && cr >= 0 && cq >= 0 && cmean >= 0 && csd >= 0 && cn >= 0);
    for (size_t k = 0; k < ms_table_nrows(t); k++) {
        const struct ms_burnoff_group *g = &ref->groups[k / MS_QUARTERS];
        int q = (int)(k % MS_QUARTERS);
        double x;
        assert_string_equal(ms_table_field(t, k, (size_t)cm), g->mixture);
        assert_int_equal(ms_table_number(t, k, (size_t)cr, &x), MS_OK);
        assert_near(x, g->rate_cm3_s, 0);
        assert_int_equal(ms_table_number(t, k, (size_t)cq, &x), MS_OK);
        assert_near(x, q + 1, 0);
        assert_int_equal(ms_table_number(t, k, (size_t)cmean, &x), MS_OK);
        assert_near(x, g->mean_percent[q], 1e-12);
        assert_int_equal(ms_table_number(t, k, (size_t)csd, &x), MS_OK);
        assert_near(x, g->sd_percent[q], 1e-12);
        assert_int_equal(ms_table_number(t, k, (size_t)cn, &x), MS_OK);
        assert_near(x, (double)g->count[q], 0);
    }
    ms_table_free(t);

    /* to standard output: the JSON alone */
    const char *a2[] = {"burnoff", fixture(XLSX), "--sheet", "Demo", "--json", "-", NULL};
    assert_int_equal(run(a2), 0);
    root = json_tokener_parse(out_text);
    assert_non_null(root);
    assert_true(json_object_object_get_ex(root, "groups", &groups));
    assert_int_equal(json_object_array_length(groups), 1);
    json_object_put(root);
    ms_burnoff_free(ref);
}

static void refused_without_output(void **state)
{
    (void)state;
    use_dir("refused_without_output");
    const char *json = tmp("never.json"), *csv = tmp("never.csv");
    /* not a ZIP */
    const char *text = write_file("text.xlsx", "sample;quarter;m_cup;m_sample_cup;m_ash\n");
    const char *a1[] = {"burnoff", text, "--json", json, "--csv", csv, NULL};
    assert_int_equal(run(a1), 2);
    assert_err_has("text.xlsx: not an XLSX workbook: not a ZIP file");
    /* a workbook cut short (a failed copy) */
    static char buf[1 << 16];
    FILE *fp = fopen(fixture(XLSX), "rb");
    assert_non_null(fp);
    size_t n = fread(buf, 1, sizeof buf, fp);
    fclose(fp);
    const char *cut = tmp("cut.xlsx");
    fp = fopen(cut, "wb");
    fwrite(buf, 1, n / 2, fp);
    fclose(fp);
    const char *a2[] = {"burnoff", cut, "--json", json, "--csv", csv, NULL};
    assert_int_equal(run(a2), 2);
    assert_err_has("cut.xlsx: not a");
    /* damaged XML */
    const char *a2x[] = {"burnoff", broken_workbook("broken.xlsx"), "--json", json, "--csv", csv,
                         NULL};
    assert_int_equal(run(a2x), 2);
    assert_err_has("broken.xlsx: xl/worksheets/sheet1.xml: damaged XML: line 3: ");
    assert_false(exists(json));
    assert_false(exists(csv));
    /* no such sheet: the sheets listed */
    const char *a3[] = {"burnoff", fixture(XLSX), "--sheet", "Nope", "--json", json, NULL};
    assert_int_equal(run(a3), 2);
    assert_err_has("no sheet 'Nope' in the workbook (its sheets: 'Burnoff', 'Demo')");
    assert_false(exists(json));
    assert_false(exists(csv));
    /* an output that is the sheet itself, or both the same */
    char copy[1200];
    snprintf(copy, sizeof copy, "%s", tmp("copy.xlsx"));
    fp = fopen(fixture(XLSX), "rb");
    FILE *out = fopen(copy, "wb");
    while ((n = fread(buf, 1, sizeof buf, fp)) > 0)
        fwrite(buf, 1, n, out);
    fclose(fp);
    fclose(out);
    const char *a4[] = {"burnoff", copy, "--csv", copy, NULL};
    assert_int_equal(run(a4), 2);
    struct ms_burnoff *b;
    assert_int_equal(ms_burnoff_read(copy, 0, &b), MS_OK); /* untouched */
    ms_burnoff_free(b);
    const char *a5[] = {"burnoff", copy, "--csv", json, "--json", json, NULL};
    assert_int_equal(run(a5), 2);
    assert_err_has("the same file");
    assert_false(exists(json));
    /* --sheet for run needs --measured; an unknown sheet stops run and compare */
    const char *a6[] = {"run", fixture("scenes/demo.ini"), "--sheet", "Demo", NULL};
    assert_int_equal(run(a6), 2);
    assert_err_has("--sheet names a sheet of --measured");
    const char *a7[] = {"run", fixture("scenes/demo.ini"), "--measured", fixture(XLSX),
                        "--sheet", "Nope", "--json", json, NULL};
    assert_int_equal(run(a7), 2);
    assert_err_has("no sheet 'Nope'");
    assert_false(exists(json));
}

/* A short run (0.12 s of the fill: quarter 1 filled) compared with the CSV
 * sheet and with the workbook made from it: the same RMSE, to the bit. */
static void run_measured_xlsx(void **state)
{
    (void)state;
    use_dir("run_measured_xlsx");
    const char *jc = tmp("csv.json"), *jx = tmp("xlsx.json"), *jd = tmp("demo.json");
    const char *a1[] = {"run", fixture("scenes/demo.ini"), "--set", "numerics.end_time_s=0.12",
                        "--measured", fixture(CSV), "--json", jc, "--quiet", NULL};
    if (run(a1) != 0)
        fail_msg("run: %s", err_text);
    char csv_out[1 << 14];
    snprintf(csv_out, sizeof csv_out, "%s", out_text);
    const char *a2[] = {"run", fixture("scenes/demo.ini"), "--set", "numerics.end_time_s=0.12",
                        "--measured", fixture(XLSX), "--json", jx, "--quiet", NULL};
    if (run(a2) != 0)
        fail_msg("run: %s", err_text);
    const char *a3[] = {"run", fixture("scenes/demo.ini"), "--set", "numerics.end_time_s=0.12",
                        "--measured", fixture(XLSX), "--sheet", "Demo", "--json", jd, "--quiet",
                        NULL};
    if (run(a3) != 0)
        fail_msg("run: %s", err_text);
    const char *line = strstr(csv_out, "RMSE (Eq. 3)");
    assert_non_null(line);
    assert_true(tu_contains(out_text, line)); /* the same RMSE line, sheet Demo */
    json_object *c = json_object_from_file(jc), *x = json_object_from_file(jx),
                *d = json_object_from_file(jd);
    assert_non_null(c);
    assert_non_null(x);
    assert_non_null(d);
    double rc = get_double(c, "rmse_wt_percent");
    assert_true(isfinite(rc) && rc > 0);
    assert_true(get_double(x, "rmse_wt_percent") == rc);
    assert_true(get_double(d, "rmse_wt_percent") == rc);
    json_object_put(c);
    json_object_put(x);
    json_object_put(d);
    /* compare: the result against the workbook's sheets */
    const char *a4[] = {"compare", jc, fixture(CSV), NULL};
    assert_int_equal(run(a4), 0);
    snprintf(csv_out, sizeof csv_out, "%s", out_text);
    const char *a5[] = {"compare", jc, fixture(XLSX), "--sheet", "Demo", NULL};
    assert_int_equal(run(a5), 0);
    assert_string_equal(out_text, csv_out);
    const char *a6[] = {"compare", jc, fixture(XLSX), NULL};
    assert_int_equal(run(a6), 0);
    assert_string_equal(out_text, csv_out);
    const char *a7[] = {"compare", jc, fixture(XLSX), "--sheet", "Nope", NULL};
    assert_int_equal(run(a7), 2);
    assert_err_has("its sheets: 'Burnoff', 'Demo'");
}

int main(int argc, char **argv)
{
    if (cli_test_args(argc, argv, "test_burnoff_cli"))
        return 2;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(burnoff_outputs),
        cmocka_unit_test(refused_without_output),
        cmocka_unit_test(run_measured_xlsx),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
