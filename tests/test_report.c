/* Tests of the report (wt% per bin, outputs) and the comparison, Eq. (3). */
#include "testutil.h"

#include <json-c/json.h>
#include <sys/stat.h>
#include <unistd.h>

static void wt_percent_formula(void **state)
{
    (void)state;
    /* w = rho_g Vg / (rho_g Vg + rho_p (V - Vg)) */
    double vg = 2.385e-10, v = 1.0e-9;
    double w = 2600 * vg / (2600 * vg + 905 * (v - vg)) * 100;
    assert_near(ms_report_bin_wt_percent(vg, v, 2600, 905), w, 1e-12);
    /* nominal in, nominal out: the bin at phi_v reports the weight fraction */
    double phi = ms_volume_fraction(0.40, 2600, 905);
    assert_near(ms_report_bin_wt_percent(phi * v, v, 2600, 905), 40.0, 1e-12);
    assert_near(ms_report_bin_wt_percent(0, v, 2600, 905), 0.0, 0);
}

static void rmse_eq3(void **state)
{
    (void)state;
    double s[4] = {24.5, 25.25, 26.0, 23.0}, m[4] = {25.0, 25.0, 24.0, 99.0};
    int have[4] = {1, 1, 1, 0};
    size_t n;
    double r = ms_compare_rmse(s, m, have, 4, &n);
    assert_int_equal(n, 3);
    assert_near(r, sqrt((0.25 + 0.0625 + 4.0) / 3.0), 1e-14);
    int none[4] = {0};
    assert_true(isnan(ms_compare_rmse(s, m, none, 4, &n)));
    assert_int_equal(n, 0);

    struct ms_burnoff_group g;
    memset(&g, 0, sizeof g);
    for (int q = 0; q < 4; q++) {
        g.count[q] = q == 2 ? 0 : 3;
        g.mean_percent[q] = m[q];
        g.sd_percent[q] = 0.1 * q;
    }
    struct ms_comparison c;
    assert_int_equal(ms_compare_quarters(s, NULL, &g, &c), MS_OK);
    assert_int_equal(c.n_compared, 3);
    assert_near(c.rmse_percent, sqrt((0.25 + 0.0625 + 76.0 * 76.0) / 3.0), 1e-12);
    /* its standard error: the measured ones alone, then with the simulated
     * ones (a result of several seeds, run --measured or compare alike) */
    double d[4] = {-0.5, 0.25, 0.0, -76.0}, var_m = 0.0, var_s = 0.0;
    for (int q = 0; q < 4; q++) {
        double se_m = 0.1 * q / sqrt(3.0);
        var_m += d[q] * d[q] * se_m * se_m;
        var_s += d[q] * d[q] * (se_m * se_m + 0.2 * 0.2);
    }
    assert_near(c.rmse_se_percent, sqrt(var_m) / (3.0 * c.rmse_percent), 1e-12);
    const double se[4] = {0.2, 0.2, 0.2, 0.2};
    assert_int_equal(ms_compare_quarters(s, se, &g, &c), MS_OK);
    assert_near(c.rmse_se_percent, sqrt(var_s) / (3.0 * c.rmse_percent), 1e-12);
    assert_true(c.rmse_se_percent > sqrt(var_m) / (3.0 * c.rmse_percent));
    memset(&g, 0, sizeof g);
    assert_int_equal(ms_compare_quarters(s, NULL, &g, &c), MS_ERR_INPUT);
}

/* Beads of a finished simulation counted by position, bin by bin: an
 * independent check of the report's binning. */
static void check_bins_by_position(const ms_sim *sim, const struct ms_report *rep)
{
    const struct ms_plan *p = ms_sim_plan(sim);
    for (int kind = 0; kind < 2; kind++) {
        unsigned nb = kind ? rep->nprofile : 4;
        const struct ms_bin *bins = kind ? rep->profile : rep->quarters;
        for (unsigned b = 0; b < nb; b++) {
            double lo = p->length_m * b / nb, hi = p->length_m * (b + 1) / nb;
            size_t n = 0;
            for (size_t i = 0; i < ms_sim_count(sim); i++) {
                struct ms_particle q;
                ms_sim_particle(sim, i, &q);
                n += q.x_m >= 0.0 && q.x_m >= lo && (q.x_m < hi || (b + 1 == nb && q.x_m <= hi));
            }
            assert_int_equal(bins[b].particles, n);
        }
    }
}

static void run_small(struct ms_report *rep, const struct tu_field *f, struct ms_scene *sc)
{
    ms_fields *fields = tu_make_fields(f, MS_INTERP_LINEAR);
    ms_sim *sim;
    assert_int_equal(ms_sim_create(sc, fields, &sim), MS_OK);
    assert_int_equal(ms_sim_run(sim), MS_OK);
    assert_int_equal(ms_report_compute(sim, rep), MS_OK);
    check_bins_by_position(sim, rep);
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* A 10 mm plaque with a frozen layer, filled once: the case of the output
 * and seed tests. */
static struct tu_field small_case(void)
{
    struct tu_field f = {.L = 0.01, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .f0 = 0.2, .ns = 11,
                         .nl = 21, .nf = 2, .with_frozen = 1};
    f.t_end = f.L / (f.q / f.H);
    return f;
}

static void outputs(void **state)
{
    (void)state;
    struct tu_field f = small_case();
    struct ms_scene sc;
    tu_scene(&sc, &f);
    sc.bins = 10;
    struct ms_report rep;
    run_small(&rep, &f, &sc);
    /* run_small counted every bin by position; here the bins exist */
    assert_int_equal(rep.nprofile, 10);
    assert_true(rep.quarters[0].particles > 50);
    assert_near(rep.end_minus_begin_wt_percent,
                rep.quarters[3].wt_percent - rep.quarters[0].wt_percent, 0);

    struct ms_burnoff_group g;
    memset(&g, 0, sizeof g);
    for (int q = 0; q < 4; q++) {
        g.count[q] = 2;
        g.mean_percent[q] = 25.0 + q;
    }
    strcpy(g.mixture, "25wt%-125um");
    assert_int_equal(ms_report_compare(&rep, &g), MS_OK);

    char path[600], csv[600];
    snprintf(path, sizeof path, "%s/r.json", tu_tmpdir());
    snprintf(csv, sizeof csv, "%s/r.csv", tu_tmpdir());
    assert_int_equal(ms_report_write_json(&rep, path), MS_OK);
    assert_int_equal(ms_report_write_csv(&rep, csv), MS_OK);
    json_object *root = json_object_from_file(path), *v, *e;
    assert_non_null(root);
    const char *keys[] = {"quarters", "end_minus_begin_wt_percent", "time_step_s",
                          "stiffness_N_m", "characteristic_speed_m_s", "particles", "seed",
                          "rmse_wt_percent", "profile", "measured"};
    for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++)
        if (!json_object_object_get_ex(root, keys[k], &v))
            fail_msg("JSON lacks '%s'", keys[k]);
    json_object_object_get_ex(root, "quarters", &v);
    assert_int_equal(json_object_array_length(v), 4);
    const char *qkeys[] = {"index", "x_start_m", "x_end_m", "wt_percent"};
    for (size_t q = 0; q < 4; q++) {
        json_object *o = json_object_array_get_idx(v, q);
        for (size_t k = 0; k < 4; k++)
            assert_true(json_object_object_get_ex(o, qkeys[k], &e));
        json_object_object_get_ex(o, "wt_percent", &e);
        assert_near(json_object_get_double(e), rep.quarters[q].wt_percent, 0);
    }
    json_object_object_get_ex(root, "particles", &v);
    const char *pkeys[] = {"inserted", "frozen", "in_melt", "in_gate"};
    for (size_t k = 0; k < 4; k++)
        assert_true(json_object_object_get_ex(v, pkeys[k], &e));
    json_object_put(root);

    /* read back */
    double wt[4];
    assert_int_equal(ms_report_read_quarters(path, wt), MS_OK);
    for (int q = 0; q < 4; q++)
        assert_near(wt[q], rep.quarters[q].wt_percent, 0);
    ms_report_clear(&rep);

    /* nothing half-written: a folder that does not exist */
    assert_int_equal(ms_report_write_json(&rep, "/nonexistent-dir/r.json"), MS_ERR_INPUT);
    assert_message_has("/nonexistent-dir/r.json: folder /nonexistent-dir does not exist");
}

/* A short shot (the run ends before the end of fill): a quarter the melt
 * has not reached is "not filled" (NAN, JSON null), not 0 wt%; a quarter
 * partly reached is the content of its filled part; the RMSE uses the
 * filled quarters only and says so. Before, empty quarters counted as
 * 0 wt% in the table and in the RMSE. */
static void short_shot_quarters(void **state)
{
    (void)state;
    struct tu_field f = small_case();
    struct ms_scene sc;
    tu_scene(&sc, &f);
    sc.end_time_s = 0.45 * f.t_end; /* the front at 0.45 L: quarters 1 and 2 */
    struct ms_report rep;
    run_small(&rep, &f, &sc);
    assert_near(rep.quarters[0].filled, 1.0, 0);
    assert_true(rep.quarters[1].filled > 0.7 && rep.quarters[1].filled < 0.9);
    assert_near(rep.quarters[2].filled, 0.0, 0);
    assert_true(isnan(rep.quarters[2].wt_percent) && isnan(rep.quarters[3].wt_percent));
    assert_true(isnan(rep.end_minus_begin_wt_percent));
    /* the partly filled quarter is about as rich as the full one, not
     * diluted by the empty part (uniform inflow, no segregation to speak
     * of in 4.5 mm) */
    assert_true(rep.quarters[1].wt_percent > 0.6 * rep.quarters[0].wt_percent);
    struct ms_burnoff_group g;
    memset(&g, 0, sizeof g);
    for (int q = 0; q < 4; q++) {
        g.count[q] = 2;
        g.mean_percent[q] = 25.0;
        g.sd_percent[q] = 0.5;
    }
    assert_int_equal(ms_report_compare(&rep, &g), MS_OK);
    assert_int_equal(rep.comparison.n_compared, 2);
    const char *path = tu_write("short.json", "");
    assert_int_equal(ms_report_write_json(&rep, path), MS_OK);
    double wt[4];
    assert_int_equal(ms_report_read_quarters(path, wt), MS_OK);
    assert_true(isnan(wt[2]) && isnan(wt[3]));
    assert_near(wt[0], rep.quarters[0].wt_percent, 0);
    ms_report_clear(&rep);
}

/* Outputs never destroy anything: a device, FIFO or directory is refused
 * and stays what it was (as root, --json /dev/full used to replace the
 * device by a regular file), an input is not overwritten, a symlink is
 * written through to its target and stays a link. */
static void outputs_never_destroy(void **state)
{
    (void)state;
    char out[4096], path[4096], link[4096], fifo[4096];
    const char *in = tu_write("input.csv", "x\n1\n");
    const char *inputs[] = {NULL, in};
    assert_int_equal(ms_output_check("--json", "/dev/full", NULL, 0, out, sizeof out),
                     MS_ERR_INPUT);
    assert_message_has("/dev/full: is a device");
    struct stat st;
    assert_int_equal(stat("/dev/full", &st), 0);
    assert_true(S_ISCHR(st.st_mode));
    assert_int_equal(ms_output_check("--csv", tu_tmpdir(), NULL, 0, out, sizeof out), MS_ERR_INPUT);
    assert_message_has("is a directory");
    snprintf(fifo, sizeof fifo, "%s/fifo", tu_tmpdir());
    unlink(fifo);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    assert_int_equal(ms_output_check("-o", fifo, NULL, 0, out, sizeof out), MS_ERR_INPUT);
    assert_message_has("is a FIFO");
    assert_int_equal(lstat(fifo, &st), 0);
    assert_true(S_ISFIFO(st.st_mode));
    assert_int_equal(ms_output_check("--json", in, inputs, 2, out, sizeof out), MS_ERR_INPUT);
    assert_message_has("it would be overwritten");
    assert_int_equal(ms_output_check("--json", "-", inputs, 2, out, sizeof out), MS_OK);
    assert_string_equal(out, "-");
    /* a symlink (dangling at first) is written through */
    snprintf(path, sizeof path, "%s/target.csv", tu_tmpdir());
    snprintf(link, sizeof link, "%s/link.csv", tu_tmpdir());
    unlink(path);
    unlink(link);
    assert_int_equal(symlink("target.csv", link), 0);
    struct ms_report rep;
    memset(&rep, 0, sizeof rep);
    assert_int_equal(ms_report_write_csv(&rep, link), MS_OK);
    assert_int_equal(lstat(link, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    assert_int_equal(stat(path, &st), 0);
    assert_true(S_ISREG(st.st_mode) && st.st_size > 0);
    unlink(link);
    unlink(path);
    unlink(fifo);
}

static void read_bad_result(void **state)
{
    (void)state;
    double wt[4];
    assert_int_equal(ms_report_read_quarters(tu_write("bad1.json", "{ not json"), wt), MS_ERR_INPUT);
    assert_message_has("bad1.json:1: not valid JSON");
    assert_int_equal(ms_report_read_quarters(tu_write("bad2.json", "{\"quarters\": [1, 2]}"), wt),
                     MS_ERR_INPUT);
    assert_message_has("bad2.json: no 'quarters' array of 4 entries");
    assert_int_equal(ms_report_read_quarters(
                         tu_write("bad3.json", "{\"quarters\": [{}, {}, {}, {}]}"), wt),
                     MS_ERR_INPUT);
    assert_message_has("bad3.json: quarters[0] has no number 'wt_percent'");
    /* impossible numbers of an edited result: refused by name and value */
    assert_int_equal(ms_report_read_quarters(
                         tu_write("bad4.json", "{\"quarters\": [{\"wt_percent\": 20}, "
                                               "{\"wt_percent\": -5}, {\"wt_percent\": 25}, "
                                               "{\"wt_percent\": null}]}"), wt),
                     MS_ERR_INPUT);
    assert_message_has("bad4.json: quarters[1]: 'wt_percent' = -5 is not a filler content");
    static const char q4[] = "\"quarters\": ["
                             "{\"x_start_m\": 0, \"x_end_m\": 0.02, \"wt_percent\": 22},"
                             "{\"x_start_m\": 0.02, \"x_end_m\": 0.04, \"wt_percent\": 23},"
                             "{\"x_start_m\": 0.04, \"x_end_m\": 0.06, \"wt_percent\": 26},"
                             "{\"x_start_m\": 0.06, \"x_end_m\": 0.08, \"wt_percent\": %s}]";
    char text[1024], quarters[600];
    struct ms_report rep;
    snprintf(quarters, sizeof quarters, q4, "28");
    snprintf(text, sizeof text, "{\"nominal_wt_percent\": 25, %s, "
             "\"end_minus_begin_wt_percent\": 6}", quarters);
    assert_int_equal(ms_report_read_json(tu_write("ok5.json", text), &rep), MS_OK);
    ms_report_clear(&rep);
    snprintf(text, sizeof text, "{\"nominal_wt_percent\": 25, %s, "
             "\"end_minus_begin_wt_percent\": 9}", quarters);
    assert_int_equal(ms_report_read_json(tu_write("bad5.json", text), &rep), MS_ERR_INPUT);
    assert_message_has("bad5.json: 'end_minus_begin_wt_percent' = 9 is not quarter 4 - quarter 1");
    snprintf(quarters, sizeof quarters, q4, "1e308");
    snprintf(text, sizeof text, "{\"nominal_wt_percent\": 25, %s}", quarters);
    assert_int_equal(ms_report_read_json(tu_write("bad6.json", text), &rep), MS_ERR_INPUT);
    assert_message_has("bad6.json: quarters[3]: 'wt_percent' = 1e+308 is not a filler content");
    snprintf(quarters, sizeof quarters, q4, "NaN");
    snprintf(text, sizeof text, "{\"nominal_wt_percent\": 25, %s}", quarters);
    assert_int_equal(ms_report_read_json(tu_write("bad7.json", text), &rep), MS_ERR_INPUT);
    assert_message_has("bad7.json: quarters[3]: 'wt_percent' = nan is not a number");
    /* truncated: said so, not json-c's state name */
    assert_int_equal(ms_report_read_json(tu_write("bad8.json", "{\"quarters\": [{"), &rep),
                     MS_ERR_INPUT);
    assert_message_has("bad8.json: not a whole JSON file: truncated");
}

/* Seeds: the combined report is the mean of the seeds run one by one, its
 * standard error their spread / sqrt(n), and the result does not depend on
 * the number of threads. */
static void seeds_mean_and_error(void **state)
{
    (void)state;
    struct tu_field f = small_case();
    struct ms_scene sc;
    tu_scene(&sc, &f);
    sc.seed = 7;
    double wt[3][4], eb[3];
    for (int k = 0; k < 3; k++) {
        struct ms_report one;
        sc.seed = 7 + (unsigned long)k;
        run_small(&one, &f, &sc);
        for (int q = 0; q < 4; q++)
            wt[k][q] = one.quarters[q].wt_percent;
        eb[k] = one.end_minus_begin_wt_percent;
        ms_report_clear(&one);
    }
    sc.seed = 7;
    sc.seeds = 3;
    ms_fields *fields = tu_make_fields(&f, MS_INTERP_LINEAR);
    struct ms_report r1, r2;
    assert_int_equal(ms_run_seeds(&sc, fields, 1, NULL, &r1), MS_OK);
    assert_int_equal(ms_run_seeds(&sc, fields, 2, NULL, &r2), MS_OK);
    assert_int_equal(r1.seeds, 3);
    for (int q = 0; q < 4; q++) {
        double m = (wt[0][q] + wt[1][q] + wt[2][q]) / 3, ss = 0;
        for (int k = 0; k < 3; k++)
            ss += (wt[k][q] - m) * (wt[k][q] - m);
        assert_near(r1.quarters[q].wt_percent, m, 1e-12);
        assert_near(r1.quarters[q].wt_se_percent, sqrt(ss / 2 / 3), 1e-12);
        assert_true(r1.quarters[q].wt_se_percent > 0);
        assert_near(r2.quarters[q].wt_percent, r1.quarters[q].wt_percent, 0);
        assert_near(r2.quarters[q].wt_se_percent, r1.quarters[q].wt_se_percent, 0);
    }
    assert_near(r1.end_minus_begin_wt_percent, (eb[0] + eb[1] + eb[2]) / 3, 1e-12);
    ms_report_clear(&r1);
    ms_report_clear(&r2);
    ms_fields_free(fields);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(wt_percent_formula),
        cmocka_unit_test(rmse_eq3),
        cmocka_unit_test(outputs),
        cmocka_unit_test(outputs_never_destroy),
        cmocka_unit_test(short_shot_quarters),
        cmocka_unit_test(seeds_mean_and_error),
        cmocka_unit_test(read_bad_result),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
