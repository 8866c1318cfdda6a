/* Tests of burnoff sheets: Eq. (1), statistics, bad rows, group choice. */
#include "testutil.h"

static void eq1(void **state)
{
    (void)state;
    /* cup 24.1234 g, cup + sample 26.5081 g, cup + ash 24.7190 g */
    assert_near(ms_burnoff_phi(24.1234, 26.5081, 24.7190),
                (24.7190 - 24.1234) / (26.5081 - 24.1234) * 100, 1e-12);
    assert_near(ms_burnoff_phi(20, 22, 20.5), 25.0, 1e-12);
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
    const char *p = tu_write(name, text);
    struct ms_burnoff *b;
    assert_int_equal(ms_burnoff_read(p, 0, &b), MS_ERR_INPUT);
    assert_message_has(message);
    /* skipped on request, and listed */
    assert_int_equal(ms_burnoff_read(p, 1, &b), MS_OK);
    assert_int_equal(b->nrows, 1);
    assert_int_equal(b->nskipped, 1);
    assert_true(tu_contains(b->skipped[0], message));
    ms_burnoff_free(b);
}

static void bad_rows(void **state)
{
    (void)state;
    expect_bad("x1.csv", "s,1,20,,20.5", "x1.csv:3: column 'm_sample_cup': empty value");
    expect_bad("x2.csv", "s,1,20,22,19.5", "x2.csv:3: m_ash 19.5 g is below m_cup 20 g");
    expect_bad("x3.csv", "s,1,20,20,20", "x3.csv:3: m_sample_cup 20 g is not above m_cup 20 g");
    /* a negative cup mass used to pass every other check (93.98 wt%) */
    expect_bad("x3n.csv", "s,1,-22.5,22,20.5", "x3n.csv:3: m_cup -22.5 g is not a positive mass");
    expect_bad("x3z.csv", "s,1,0,22,20.5", "x3z.csv:3: m_cup 0 g is not a positive mass");
    expect_bad("x4.csv", "s,1,20,22,22.5", "x4.csv:3: filler content 125 % is outside 0-100 %");
    expect_bad("x5.csv", "s,5,20,22,20.5", "x5.csv:3: column 'quarter': '5' is not a quarter 1-4");
    expect_bad("x6.csv", "s,1,20,2x2,20.5", "x6.csv:3: column 'm_sample_cup': '2x2' is not a number");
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
    /* what a file is when it is not a CSV table */
    assert_int_equal(ms_burnoff_read(tu_write("book.csv", "PK\003\004xl/workbook.xml"), 0, &b),
                     MS_ERR_INPUT);
    assert_message_has("book.csv: a ZIP file (an Excel .xlsx or .ods workbook?)");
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
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
