/* Conserved transport (issue 8, DESIGN.md field cache: mass conservation):
 * point tracers on the three generated plaque exports (non-isothermal:
 * frozen layers thicken along x, so u alone is not divergence-free) keep
 * the nominal content within 3 standard errors in every quarter and every
 * one of 8 bins, with w derived from continuity. Without it (the
 * exported-w-only reading) the same tracers drift off by more, which the
 * test shows on one export so that it can fail. */
#include "testutil.h"

struct drift {
    double worst_sigma;      /* largest |count - expected| / sqrt(expected) over the bins */
    double q1_wt, q4_wt;
};

static void run_tracers(const char *rate, int continuity, unsigned bins, struct drift *out)
{
    const char *root = getenv("MOLDSEG_FIXTURES");
    if (!root)
        fail_msg("MOLDSEG_FIXTURES not set");
    char p[3][4096];
    const char *names[3] = {"fill_time.csv", "velocity.csv", "frozen.csv"};
    const char *paths[3];
    for (int i = 0; i < 3; i++) {
        snprintf(p[i], sizeof p[i], "%s/plaque_%scm3s/%s", root, rate, names[i]);
        paths[i] = p[i];
    }
    struct ms_export e;
    assert_int_equal(ms_import_files("csv", paths, 3, MS_Q_FILL_TIME | MS_Q_VELOCITY | MS_Q_FROZEN,
                                     NULL, &e),
                     MS_OK);
    struct ms_scene sc;
    ms_scene_init(&sc);
    sc.n_files = 1;
    strcpy(sc.files[0], "in-memory");
    sc.weight_fraction = 0.25;
    sc.diameter_m = 125e-6;
    sc.strip_width_m = 0.5e-3;
    sc.tracer = 1;
    sc.bins = bins;
    sc.continuity = continuity;
    struct ms_fields_options o = {.thickness_m = sc.thickness_m, .interp = MS_INTERP_LINEAR,
                                  .exported_w_only = !continuity};
    ms_fields *fields;
    assert_int_equal(ms_fields_create(&e, &o, &fields), MS_OK);
    ms_sim *sim;
    if (ms_sim_create(&sc, fields, &sim) || ms_sim_run(sim))
        fail_msg("%s", ms_error_message());
    struct ms_report rep;
    assert_int_equal(ms_report_compute(sim, &rep), MS_OK);
    const struct ms_plan *pl = ms_sim_plan(sim);
    out->worst_sigma = 0;
    for (unsigned b = 0; b < 4 + bins; b++) {
        const struct ms_bin *bin = b < 4 ? &rep.quarters[b] : &rep.profile[b - 4];
        double expect = pl->volume_fraction * bin->volume_m3 / pl->particle_volume_m3;
        double sigma = fabs((double)bin->particles - expect) / sqrt(expect);
        if (sigma > out->worst_sigma)
            out->worst_sigma = sigma;
    }
    out->q1_wt = rep.quarters[0].wt_percent;
    out->q4_wt = rep.quarters[3].wt_percent;
    printf("# %s cm3/s, continuity %s: quarters %.3f %.3f %.3f %.3f wt%%, worst bin %.2f sigma\n",
           rate, continuity ? "on" : "off", rep.quarters[0].wt_percent, rep.quarters[1].wt_percent,
           rep.quarters[2].wt_percent, rep.quarters[3].wt_percent, out->worst_sigma);
    ms_report_clear(&rep);
    ms_sim_free(sim);
    ms_fields_free(fields);
}

static void tracers_conserve_on_generated_exports(void **state)
{
    (void)state;
    const char *rates[] = {"5", "20", "80"};
    for (int r = 0; r < 3; r++) {
        struct drift d;
        run_tracers(rates[r], 1, 8, &d);
        assert_true(d.worst_sigma < 3.0);
    }
}

/* The same tracers without w drift off: the check above can fail. */
static void without_continuity_tracers_drift(void **state)
{
    (void)state;
    struct drift d;
    run_tracers("20", 0, 8, &d);
    assert_true(d.worst_sigma > 3.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(tracers_conserve_on_generated_exports),
        cmocka_unit_test(without_continuity_tracers_drift),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
