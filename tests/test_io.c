/* Tests of the table reader and the CSV importer (docs/formats.md, CSV). */
#include "testutil.h"

#include "common/table.h"
#include "io/frames_build.h"

static void table_comma_bom_comments(void **state)
{
    (void)state;
    const char *p = tu_write("t1.csv", "\xEF\xBB\xBF# generated\n\nA, b ,c\r\n1,2.5,\"x,y\"\r\n# mid\n"
                                       "  \n3,-4e-3,z\n");
    struct ms_table *t = ms_table_read(p);
    assert_non_null(t);
    assert_int_equal(ms_table_delimiter(t), ',');
    assert_int_equal(ms_table_ncols(t), 3);
    assert_int_equal(ms_table_find(t, "b"), 1);
    assert_int_equal(ms_table_find(t, "a"), 0);
    assert_int_equal(ms_table_nrows(t), 2);
    assert_int_equal(ms_table_row_line(t, 0), 4);
    assert_int_equal(ms_table_row_line(t, 1), 7);
    assert_string_equal(ms_table_field(t, 0, 2), "x,y");
    double v;
    assert_int_equal(ms_table_number(t, 1, 1, &v), MS_OK);
    assert_true(v == -4e-3);
    ms_table_free(t);
}

static void table_semicolon_decimal_comma(void **state)
{
    (void)state;
    const char *p = tu_write("t2.csv", "a;b\n2,385;7\n");
    struct ms_table *t = ms_table_read(p);
    assert_non_null(t);
    assert_int_equal(ms_table_delimiter(t), ';');
    double v;
    assert_int_equal(ms_table_number(t, 0, 0, &v), MS_OK);
    assert_true(v == 2.385);
    ms_table_free(t);
}

static void table_errors(void **state)
{
    (void)state;
    const char *p = tu_write("t3.csv", "x_mm,y\n1,abc\n2,nan\n3\n");
    struct ms_table *t = ms_table_read(p);
    assert_null(t); /* the short row on line 4 */
    assert_message_has("t3.csv:4: 1 fields, but the header (line 1) has 2");
    p = tu_write("t4.csv", "x_mm,y\n1,abc\n2,nan\n");
    t = ms_table_read(p);
    assert_non_null(t);
    double v;
    assert_int_equal(ms_table_number(t, 0, 1, &v), MS_ERR_INPUT);
    assert_message_has("t4.csv:2: column 'y': 'abc' is not a number");
    assert_int_equal(ms_table_number(t, 1, 1, &v), MS_ERR_INPUT);
    assert_message_has("t4.csv:3: column 'y': 'nan' is not a finite number");
    ms_table_free(t);
    assert_null(ms_table_read(tu_write("t5.csv", "# only a comment\n")));
    assert_message_has("t5.csv: no header row (the file is empty or only comments)");
    assert_null(ms_table_read("/nonexistent/dir/x.csv"));
    assert_message_has("/nonexistent/dir/x.csv: cannot open");
    assert_null(ms_table_read(tu_write("t6.csv", "a,b\n\"1,2\n")));
    /* the quote left open takes the rest of the file into one field */
    assert_message_has("t6.csv:2: 1 fields, but the header (line 1) has 2");
}

static void parse_number_rules(void **state)
{
    (void)state;
    double v;
    assert_int_equal(ms_parse_number(" 1.5e3 ", 0, &v), 0);
    assert_true(v == 1500.0);
    assert_int_equal(ms_parse_number("1,5", 0, &v), -1);
    assert_int_equal(ms_parse_number("1,5", 1, &v), 0);
    assert_true(v == 1.5);
    assert_int_equal(ms_parse_number("0x10", 0, &v), -1);
    assert_int_equal(ms_parse_number("inf", 0, &v), -2);
    assert_int_equal(ms_parse_number("", 0, &v), -1);
    assert_int_equal(ms_parse_number("1.2.3", 0, &v), -1);
}

static const char *fill_csv = "node,x_mm,y_mm,z_mm,fill_time_s\n"
                              "1,0,40,0,0\n2,10,40,0,0.125\n3,10,41,0,0.135\n4,20,40,0,0.25\n";

static void import_units_and_recognition(void **state)
{
    (void)state;
    /* names do not say what the tables are: the headers do */
    const char *a = tu_write("a.csv", fill_csv);
    const char *b = tu_write("b.csv", "time_s;node;x_cm;zeta;u_cm_s;w_mm_s\n"
                                      "0;1;0;-1;0;0\n0;1;0;1;0;0\n"
                                      "0,5;1;0;-1;0;0\n0,5;1;0;1;2,5;1\n"
                                      "0,5;2;1;-1;1e30;0\n0,5;2;1;1;1e30;0\n"
                                      "0,5;3;2;-1;0;0\n0,5;3;2;1;4;0\n");
    const char *c = tu_write("c.csv", "time_ms,node,x_m,frozen_fraction\n0,1,0,0\n500,1,0,0.25\n"
                                      "500,2,0.02,0.5\n");
    const char *paths[] = {c, a, b};
    struct ms_export e;
    assert_int_equal(ms_import_files("csv", paths, 3, MS_Q_FILL_TIME | MS_Q_VELOCITY | MS_Q_FROZEN, NULL, &e),
                     MS_OK);
    assert_int_equal(e.have, MS_Q_FILL_TIME | MS_Q_VELOCITY | MS_Q_FROZEN);
    /* fill: nodes 2 and 3 share x = 10 mm and are averaged */
    assert_int_equal(e.fill.n, 3);
    assert_near(e.fill.x_m[1], 0.010, 1e-15);
    assert_near(e.fill.value[1], 0.130, 1e-15);
    /* velocity: cm -> m, cm/s -> m/s, mm/s -> m/s; 1e30 = no value */
    struct ms_frames *v = &e.velocity;
    assert_int_equal(v->n_frames, 2);
    assert_int_equal(v->n_stations, 3);
    assert_int_equal(v->n_layers, 2);
    assert_near(v->x_m[2], 0.02, 1e-15);
    assert_near(v->t_s[1], 0.5, 1e-15);
    assert_near(v->a[(1 * 3 + 0) * 2 + 1], 0.025, 1e-15);
    assert_near(v->b[(1 * 3 + 0) * 2 + 1], 0.001, 1e-15);
    assert_int_equal(v->valid[0 * 3 + 0], 1);
    assert_int_equal(v->valid[0 * 3 + 1], 0); /* no rows */
    assert_int_equal(v->valid[1 * 3 + 1], 0); /* rows, but all "no value" */
    assert_int_equal(v->valid[1 * 3 + 2], 1);
    /* frozen: ms -> s */
    assert_near(e.frozen.t_s[1], 0.5, 1e-15);
    assert_near(e.frozen.a[1 * 2 + 1], 0.5, 1e-15);
    ms_export_clear(&e);

    /* a temperature table is recognised and not stored */
    const char *te = tu_write("t.csv", "time_s,node,x_mm,zeta,temperature_C\n0,1,0,0,230\n");
    const char *with_t[] = {a, b, te};
    assert_int_equal(ms_import_files("csv", with_t, 3, MS_Q_FILL_TIME | MS_Q_VELOCITY, NULL, &e), MS_OK);
    assert_int_equal(e.have, MS_Q_FILL_TIME | MS_Q_VELOCITY);
    ms_export_clear(&e);

    /* only what is wanted is kept */
    assert_int_equal(ms_import_files("csv", paths, 3, MS_Q_FILL_TIME | MS_Q_VELOCITY, NULL, &e), MS_OK);
    assert_int_equal(e.have, MS_Q_FILL_TIME | MS_Q_VELOCITY);
    ms_export_clear(&e);

    /* suffixes are case-insensitive: um and ms from the one unit table */
    const char *um[] = {tu_write("um.csv", "node,X_UM,y_mm,z_mm,Fill_Time_MS\n1,0,0,0,0\n"
                                           "2,2500,0,0,125\n")};
    assert_int_equal(ms_import_files("csv", um, 1, MS_Q_FILL_TIME, NULL, &e), MS_OK);
    assert_int_equal(e.fill.n, 2);
    assert_near(e.fill.x_m[1], 2.5e-3, 1e-15);
    assert_near(e.fill.value[1], 0.125, 1e-15);
    ms_export_clear(&e);
}

static void expect_import_error(const char *name, const char *text, const char *message)
{
    const char *p = tu_write(name, text);
    const char *paths[] = {p};
    struct ms_export e;
    int rc = ms_import_files("csv", paths, 1, MS_Q_FILL_TIME | MS_Q_VELOCITY | MS_Q_FROZEN, NULL, &e);
    if (rc == MS_OK) {
        ms_export_clear(&e);
        fail_msg("%s: imported, expected '%s'", name, message);
    }
    assert_int_equal(rc, MS_ERR_INPUT);
    assert_message_has(message);
}

static void import_bad_input(void **state)
{
    (void)state;
    expect_import_error("e1.csv", "node,x_mm,y_mm,z_mm,fill_time_s\n1,abc,0,0,0\n",
                        "e1.csv:2: column 'x_mm': 'abc' is not a number");
    expect_import_error("e2.csv", "node,x_in,y_mm,z_mm,fill_time_s\n1,0,0,0,0\n",
                        "e2.csv:1: column 'x_in': unknown length unit 'in' (known: m, mm, cm, um)");
    /* the one unit table, spelled as column suffixes ('/' as '_') */
    expect_import_error("e2s.csv", "time_s,node,x_mm,zeta,u_in_s\n0,1,0,0,1\n",
                        "e2s.csv:1: column 'u_in_s': unknown speed unit 'in_s' "
                        "(known: m_s, mm_s, cm_s)");
    expect_import_error("e2t.csv", "time_h,node,x_mm,frozen_fraction\n0,1,0,0\n",
                        "e2t.csv:1: column 'time_h': unknown time unit 'h' (known: s, ms)");
    expect_import_error("e2u.csv", "time_s,node,x_mm,zeta,u_m/s\n0,1,0,0,1\n",
                        "e2u.csv:1: column 'u_m/s': unknown speed unit 'm/s' "
                        "(known: m_s, mm_s, cm_s)");
    /* two columns for one quantity: which one holds is not ours to guess */
    expect_import_error("e2d.csv", "node,x_m,x_mm,y_mm,z_mm,fill_time_s\n1,0,0,0,0,0\n",
                        "e2d.csv:1: columns 'x_m' and 'x_mm' both give x: keep one");
    expect_import_error("e3.csv", "node,x_mm,y_mm,fill_time_s\n1,0,0,0\n",
                        "e3.csv:1: no column 'z_<unit>' (a length) in the header");
    expect_import_error("e4.csv", "node,x_mm,y_mm,z_mm,fill_time_s\n1,0,0,0,-0.5\n",
                        "e4.csv:2: column 'fill_time_s': fill time -0.5 is negative");
    expect_import_error("e5.csv", "time_s,node,x_mm,frozen_fraction\n0,1,0,1.5\n",
                        "e5.csv:2: column 'frozen_fraction': 1.5 is outside [0, 1]");
    expect_import_error("e6.csv", "time_s,node,x_mm,zeta,u_m_s\n0.2,1,0,0,1\n0.1,1,0,0,1\n",
                        "e6.csv:3: time 0.1 s comes after 0.2 s (line 2)");
    expect_import_error("e7.csv", "time_s,node,x_mm,zeta,u_m_s\n0,1,0,-1,1\n0,1,0,1,1\n0,2,1,1,1\n",
                        "e7.csv:4: time 0 s, x = 1 mm: values for 1 of 2 layers");
    expect_import_error("e8.csv", "time_s,node,x_mm,zeta,u_m_s\n0,1,0,0,1\n0,1,0,0,2\n",
                        "e8.csv:3: duplicate row: node 1 at time 0 s");
    expect_import_error("e9.csv", "time_s,node,x_mm,zeta,u_m_s\n0,1,0,1.5,1\n",
                        "e9.csv:2: zeta 1.5 is outside [-1, 1]");
    expect_import_error("e10.csv", "a,b\n1,2\n", "e10.csv:1: the header names no known quantity");
    expect_import_error("e11.csv", "time_s,node,x_mm,frozen_fraction\n0,1,0,0.1\n",
                        "e11.csv: no fill time table among the 1 export file(s)");
    expect_import_error("e12.csv", "node,x_mm,y_mm,z_mm,fill_time_s\n1.5,0,0,0,0\n",
                        "e12.csv:2: column 'node': '1.5' is not a node number");
    const char *a = tu_write("d1.csv", fill_csv), *b = tu_write("d2.csv", fill_csv);
    const char *paths[] = {a, b};
    struct ms_export e;
    assert_int_equal(ms_import_files("csv", paths, 2, MS_Q_FILL_TIME, NULL, &e), MS_ERR_INPUT);
    char second[1200];
    snprintf(second, sizeof second, "%s: a second fill time table (the first is %s)", b, a);
    assert_message_has(second);
    assert_int_equal(ms_import_files("xlsx", paths, 2, MS_Q_FILL_TIME, NULL, &e), MS_ERR_INPUT);
    assert_message_has("export format 'xlsx' is unknown (known: auto, csv, hdf5, moldflow)");
}

/* A foreign layout from scene-style lines. */
static void layout(struct ms_import_options *o, const char *columns, const char *sep,
                   const char *dec, const char *skip)
{
    memset(o, 0, sizeof *o);
    char msg[512];
    if (ms_import_options_set_csv(o, "columns", columns, msg, sizeof msg))
        fail_msg("%s", msg);
    if (sep && ms_import_options_set_csv(o, "separator", sep, msg, sizeof msg))
        fail_msg("%s", msg);
    if (dec && ms_import_options_set_csv(o, "decimal", dec, msg, sizeof msg))
        fail_msg("%s", msg);
    if (skip && ms_import_options_set_csv(o, "skip_lines", skip, msg, sizeof msg))
        fail_msg("%s", msg);
}

/* Tables of other simulators described by [export] columns: long and
 * wide (a column per layer, a column per time) layouts, units from the
 * headers, separators, decimal commas, a title block, empty cells as "no
 * value", and the refusals, each naming file:line or the key. */
static void foreign_csv_layouts(void **state)
{
    (void)state;
    struct ms_import_options o;
    struct ms_export e;
    /* long, ';' with decimal commas, a title block, mm and cm/s */
    layout(&o, "time=Time [s], x=X (mm), zeta=Normalized thickness, u=Velocity [cm/s], "
               "fill_time=Filling time [s], frozen=Frozen layer [%]",
           "semicolon", "comma", "2");
    const char *la[] = {
        tu_write("fa_fill.csv", "Title: a result export\nProject: x\nX (mm);Filling time [s]\n"
                                "0;0\n10;0,5\n"),
        tu_write("fa_vel.csv", "Title\n\nTime [s];X (mm);Normalized thickness;Velocity [cm/s]\n"
                               "0,5;0;-1;0\n0,5;0;1;10\n0,5;10;-1;0\n0,5;10;1;20\n"
                               "1;0;-1;0\n1;0;1;30\n1;10;-1;\n1;10;1;\n"),
        tu_write("fa_froz.csv", "a\nb\nTime [s];X (mm);Frozen layer [%]\n0,5;0;10\n0,5;10;20\n")};
    if (ms_import_files("auto", la, 3, MS_Q_ALL, &o, &e))
        fail_msg("%s", ms_error_message());
    assert_true((e.have & (MS_Q_FILL_TIME | MS_Q_VELOCITY | MS_Q_FROZEN)) ==
                (MS_Q_FILL_TIME | MS_Q_VELOCITY | MS_Q_FROZEN));
    assert_int_equal(e.velocity.n_frames, 2);
    assert_int_equal(e.velocity.n_stations, 2);
    assert_near(e.velocity.x_m[1], 0.010, 1e-15);
    assert_near(e.velocity.a[3], 0.20, 1e-15);   /* frame 0, station 1, layer 1: 20 cm/s */
    assert_int_equal(e.velocity.valid[3], 0);    /* frame 1, station 1: empty cells */
    assert_near(e.frozen.a[1], 0.20, 1e-15);     /* percent */
    assert_near(e.fill.value[1], 0.5, 1e-15);
    ms_export_clear(&e);
    /* wide in layers, blank separated; and wide in time, a temperature in C */
    layout(&o, "time=t (s), x=x (m), u=u(zeta={zeta}) (m/s), temperature=T@{time} [C], "
               "zeta=zeta, fill_time=tf (s)",
           "space", NULL, NULL);
    const char *lb[] = {
        tu_write("fb_fill.txt", "x(m) tf(s)\n0 0\n0.01 0.5\n"),
        tu_write("fb_vel.txt", "  t(s)   x(m)  u(zeta=-1)(m/s)  u(zeta=1)(m/s)\n"
                               "0.5 0 0 0.1\n0.5 0.01 0 0.2\n"),
        tu_write("fb_t.txt", "x(m) zeta T@0.5[C] T@1[C]\n0 -1 200 190\n0 1 210 200\n"
                             "0.01 -1 220 180\n0.01 1 230 170\n")};
    /* blanks in a header name cannot survive a blank separator */
    assert_int_equal(ms_import_files("auto", lb, 3, MS_Q_ALL, &o, &e), MS_ERR_INPUT);
    assert_message_has("fb_fill.txt:1: none of the [export] columns' quantities is in the header");
    layout(&o, "time=t(s), x=x(m), u=u(zeta={zeta})(m/s), temperature=T@{time}[C], "
               "zeta=zeta, fill_time=tf(s)",
           "space", NULL, NULL);
    if (ms_import_files("auto", lb, 3, MS_Q_ALL, &o, &e))
        fail_msg("%s", ms_error_message());
    assert_near(e.velocity.a[3], 0.2, 1e-15);
    assert_near(e.velocity.zeta[0], -1.0, 0);
    const struct ms_frames *T = ms_export_frames(&e, MS_Q_TEMPERATURE);
    assert_int_equal(T->n_frames, 2);
    assert_near(T->t_s[1], 1.0, 0);
    assert_near(T->a[1 * 4 + 1 * 2 + 1], 170 + 273.15, 1e-9); /* t = 1 s, x = 0.01, zeta = 1 */
    ms_export_clear(&e);

    /* refusals: the key's own message (for the scene's file:line) */
    char msg[512];
    memset(&o, 0, sizeof o);
    assert_int_equal(ms_import_options_set_csv(&o, "columns", "t=Time [s], x=X [m]", msg,
                                               sizeof msg), MS_ERR_INPUT);
    assert_true(tu_contains(msg, "columns = t=Time [s], x=X [m]: unknown role 't'"));
    assert_int_equal(ms_import_options_set_csv(&o, "columns", "time=Time, x=X [m]", msg,
                                               sizeof msg), MS_ERR_INPUT);
    assert_true(tu_contains(msg, "time = Time: no unit '' (known: 's', 'ms'; write it as [unit] "
                                 "or (unit) at the end of the name)"));
    assert_int_equal(ms_import_options_set_csv(&o, "columns", "time=T [h], x=X [m]", msg,
                                               sizeof msg), MS_ERR_INPUT);
    assert_true(tu_contains(msg, "unknown unit 'h'"));
    assert_int_equal(ms_import_options_set_csv(&o, "columns", "time=T [s]", msg, sizeof msg),
                     MS_ERR_INPUT);
    assert_true(tu_contains(msg, "x is missing"));
    assert_int_equal(ms_import_options_set_csv(&o, "columns", "x=X [m], x=Y [m]", msg, sizeof msg),
                     MS_ERR_INPUT);
    assert_true(tu_contains(msg, "x is given twice"));
    assert_int_equal(ms_import_options_set_csv(&o, "columns", "x=X{zeta} [m]", msg, sizeof msg),
                     MS_ERR_INPUT);
    assert_true(tu_contains(msg, "{zeta} belongs in a layered quantity's name"));
    assert_int_equal(ms_import_options_set_csv(&o, "separator", "pipe", msg, sizeof msg),
                     MS_ERR_INPUT);
    assert_true(tu_contains(msg, "separator = pipe: expected auto, comma, semicolon, tab or space"));
    assert_int_equal(ms_import_options_set_csv(&o, "skip_lines", "-1", msg, sizeof msg),
                     MS_ERR_INPUT);
    /* refusals while reading: file:line */
    layout(&o, "time=Time [s], x=X [m], zeta=z, u=U [m/s]", NULL, NULL, NULL);
    const char *d1[] = {tu_write("fd1.csv", "Time [s],X [m],z,U [m/s]\n0,0,-1,1\n0,0,-1,2\n")};
    assert_int_equal(ms_import_files("auto", d1, 1, MS_Q_VELOCITY, &o, &e), MS_ERR_INPUT);
    assert_message_has("fd1.csv:3: duplicate row: time 0 s, x = 0 mm and the same zeta given "
                       "before");
    const char *d2[] = {tu_write("fd2.csv", "Time [s],X [m],U [m/s]\n0,0,1\n")};
    assert_int_equal(ms_import_files("auto", d2, 1, MS_Q_VELOCITY, &o, &e), MS_ERR_INPUT);
    assert_message_has("fd2.csv:1: column 'U [m/s]' has no layer: give a zeta column or {zeta} in "
                       "its name");
    const char *d3[] = {tu_write("fd3.csv", "Time [s],X [m],z,U [m/s]\n0,0,-1,abc\n")};
    assert_int_equal(ms_import_files("auto", d3, 1, MS_Q_VELOCITY, &o, &e), MS_ERR_INPUT);
    assert_message_has("fd3.csv:2: column 'U [m/s]': 'abc' is not a number");
    const char *d4[] = {tu_write("fd4.csv", "Zeit,Ort\n0,0\n")};
    assert_int_equal(ms_import_files("auto", d4, 1, MS_Q_VELOCITY, &o, &e), MS_ERR_INPUT);
    assert_message_has("fd4.csv:1: none of the [export] columns' quantities is in the header (its "
                       "first column: 'Zeit')");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(table_comma_bom_comments),
        cmocka_unit_test(table_semicolon_decimal_comma),
        cmocka_unit_test(table_errors),
        cmocka_unit_test(parse_number_rules),
        cmocka_unit_test(import_units_and_recognition),
        cmocka_unit_test(import_bad_input),
        cmocka_unit_test(foreign_csv_layouts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
