/* Conserved transport (issue 8, DESIGN.md field cache: mass conservation):
 * point tracers on the three generated plaque exports (non-isothermal:
 * frozen layers thicken along x, so u alone is not divergence-free) keep
 * the nominal content within 3 standard errors in every quarter and every
 * one of 8 bins, with w derived from continuity. Without it (the
 * exported-w-only reading) the same tracers drift off by more, which the
 * test shows on one export so that it can fail. */
#include "testutil.h"

#include <gsl/gsl_rng.h>

struct drift {
    double worst_sigma;      /* largest |count - expected| / sqrt(expected) over the bins */
    double q1_wt, q4_wt;
};

/* The bundled generated plaque export of one rate. */
static void load_plaque(const char *rate, struct ms_export *e)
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
    assert_int_equal(ms_import_files("csv", paths, 3, MS_Q_FILL_TIME | MS_Q_VELOCITY | MS_Q_FROZEN,
                                     NULL, e),
                     MS_OK);
}

/* A scene of 125 um point tracers at 25 wt% on a strip (m) of an in-memory
 * export, at the flow's step (tracers have no contacts to resolve). */
static void tracer_scene(struct ms_scene *sc, double strip_m)
{
    ms_scene_init(sc);
    sc->n_files = 1;
    strcpy(sc->files[0], "in-memory");
    sc->weight_fraction = 0.25;
    sc->diameter_m = 125e-6;
    sc->strip_width_m = strip_m;
    sc->tracer = 1;
    sc->time_step_s = 1e-4;
}

static void run_tracers(const char *rate, int continuity, unsigned bins, struct drift *out)
{
    struct ms_export e;
    load_plaque(rate, &e);
    struct ms_scene sc;
    tracer_scene(&sc, 0.5e-3);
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

/* The sampled velocity is divergence-free (docs/method.md, conserved
 * transport): du/dx + dw/dz by central differences at random points of
 * the last 3 mm behind the front, at random times, on the three generated
 * exports, w from continuity. Points within 1 um of a station or a layer
 * (where u and w have kinks) are left out. What is left is the share of
 * a flow rate not exactly constant along x that is taken out linearly in
 * zeta (below 0.003 1/s on these exports); the previous sampler gave +-4
 * to +-10 1/s there. */
static void sampled_field_is_divergence_free(void **state)
{
    (void)state;
    const char *rates[] = {"5", "20", "80"};
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    double worst = 0.0, h = 1e-8;
    size_t points = 0;
    for (int r = 0; r < 3; r++) {
        struct ms_export e;
        load_plaque(rates[r], &e);
        struct ms_fields_options o = {.thickness_m = 2e-3, .interp = MS_INTERP_LINEAR};
        ms_fields *f;
        assert_int_equal(ms_fields_create(&e, &o, &f), MS_OK);
        ms_fields_accel *a = ms_fields_accel_create();
        ms_fields_slice *sl = ms_fields_slice_create(f);
        size_t ns = ms_fields_n_stations(f), nl = ms_fields_n_layers(f);
        const double *zeta = ms_fields_layers(f);
        double H = ms_fields_thickness_m(f), t0 = ms_fields_t_min_s(f);
        double t1 = ms_fields_fill_end_s(f);
        for (int it = 0; it < 60; it++) {
            double t = t0 + (0.05 + 0.9 * gsl_rng_uniform(rng)) * (t1 - t0);
            assert_int_equal(ms_fields_slice_set(sl, a, t), MS_OK);
            double xf = ms_fields_slice_front_x(sl);
            for (int ip = 0; ip < 100; ip++) {
                double x = xf - 3e-3 * gsl_rng_uniform(rng);
                double z = (2.0 * gsl_rng_uniform(rng) - 1.0) * 0.49 * H;
                int near = x - h < 0.0;
                for (size_t i = 0; i < ns && !near; i++)
                    near = fabs(x - ms_fields_station_x_m(f, i)) < 1e-6;
                for (size_t l = 0; l < nl && !near; l++)
                    near = fabs(z - 0.5 * H * zeta[l]) < 1e-6;
                if (near)
                    continue;
                double up, um, wp, wm, d;
                assert_int_equal(ms_fields_slice_velocity(sl, x + h, z, &up, &d), MS_OK);
                assert_int_equal(ms_fields_slice_velocity(sl, x - h, z, &um, &d), MS_OK);
                assert_int_equal(ms_fields_slice_velocity(sl, x, z + h, &d, &wp), MS_OK);
                assert_int_equal(ms_fields_slice_velocity(sl, x, z - h, &d, &wm), MS_OK);
                double div = (up - um) / (2.0 * h) + (wp - wm) / (2.0 * h);
                worst = fmax(worst, fabs(div));
                points++;
            }
        }
        ms_fields_slice_free(sl);
        ms_fields_accel_free(a);
        ms_fields_free(f);
    }
    gsl_rng_free(rng);
    printf("# divergence of the sampled field behind the front: largest %.3g 1/s at %zu points\n",
           worst, points);
    assert_true(points > 10000);
    assert_true(worst < 1e-2);
}

/* No bias along the flow path (issue 24): point tracers, pooled over 16
 * seeds on a 2 mm strip of the 20 cm3/s export, give end - begin within 3
 * standard errors of zero and below 0.2 wt%. Before w was derived per cell
 * from the profiles the sampler blends (docs/method.md, conserved
 * transport), the sampled field was not divergence-free in the cells next
 * to the front (+-4 to +-10 1/s where the renormalised blend of a station
 * valid in one frame only met w from each frame) and the same runs gave
 * -0.29 +- 0.05 wt%, the deficit in the last ~1 mm behind the front. The
 * tracers' step (1e-4 s) is the flow's, not the contacts' (they have none):
 * a tracer moves 18 um a step against stations 1 mm apart. */
static void tracers_pooled_have_no_end_bias(void **state)
{
    (void)state;
    struct ms_export e;
    load_plaque("20", &e);
    struct ms_scene sc;
    tracer_scene(&sc, 2e-3);
    sc.seeds = 16;
    struct ms_fields_options o = {.thickness_m = sc.thickness_m, .interp = MS_INTERP_LINEAR};
    ms_fields *fields;
    assert_int_equal(ms_fields_create(&e, &o, &fields), MS_OK);
    struct ms_report r;
    if (ms_run_seeds(&sc, fields, 0, NULL, &r))
        fail_msg("%s", ms_error_message());
    double d = r.end_minus_begin_wt_percent, se = r.end_minus_begin_se_percent;
    printf("# tracers, 16 seeds, 2 mm strip, 20 cm3/s: quarters %.3f %.3f %.3f %.3f wt%%, "
           "end - begin %+.3f +- %.3f wt%%\n",
           r.quarters[0].wt_percent, r.quarters[1].wt_percent, r.quarters[2].wt_percent,
           r.quarters[3].wt_percent, d, se);
    assert_true(r.seeds == 16 && se > 0.0);
    assert_true(fabs(d) < 3.0 * se && fabs(d) < 0.2);
    ms_report_clear(&r);
    ms_fields_free(fields);
}

/* A slice (what the DEM sets once per step) gives the samples of
 * ms_fields_sample within rounding, on the generated exports with their
 * moving fronts and unfilled stations: linear and hold, w derived or not,
 * frozen fraction in sqrt(t - t_fill) or in t, and the shear rate; also
 * the same domain errors. */
static void slice_equals_sample(void **state)
{
    (void)state;
    const char *rates[] = {"5", "80"};
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    size_t compared = 0, unfilled = 0, errors = 0, bounded = 0;
    for (int r = 0; r < 2; r++)
        for (int mode = 0; mode < 4; mode++) {
            struct ms_export e;
            load_plaque(rates[r], &e);
            struct ms_fields_options o = {.thickness_m = 2e-3,
                                          .interp = (mode & 1) ? MS_INTERP_HOLD : MS_INTERP_LINEAR,
                                          .exported_w_only = (mode & 2) != 0,
                                          .frozen_linear_in_t = (mode & 2) != 0};
            ms_fields *f;
            assert_int_equal(ms_fields_create(&e, &o, &f), MS_OK);
            ms_fields_accel *a = ms_fields_accel_create(), *b = ms_fields_accel_create();
            ms_fields_slice *sl = ms_fields_slice_create(f);
            assert_non_null(sl);
            double t0 = ms_fields_t_min_s(f), t1 = ms_fields_t_max_s(f);
            double x1 = ms_fields_x_max_m(f);
            for (int it = 0; it < 120; it++) {
                /* frame times exactly, then anywhere between */
                double t = it < 10 ? ms_fields_frame_time_s(f, (size_t)it % ms_fields_n_frames(f))
                                   : t0 + gsl_rng_uniform(rng) * (t1 - t0);
                assert_int_equal(ms_fields_slice_set(sl, a, t), MS_OK);
                double xf = ms_fields_slice_front_x(sl);
                assert_near(xf, ms_fields_front_x(f, t), 0);
                for (int ip = 0; ip < 200; ip++) {
                    /* half the points within 2 mm of the front */
                    double x = ip % 2 ? gsl_rng_uniform(rng) * x1
                                      : fmin(x1, fmax(0.0, xf + (gsl_rng_uniform(rng) - 0.7) * 2e-3));
                    double z = (2.0 * gsl_rng_uniform(rng) - 1.0) * (ip % 17 ? 1e-3 : 1.05e-3);
                    if (ip == 199)
                        x = -1e-3; /* outside */
                    struct ms_field_sample p, q;
                    int rp = ms_fields_sample(f, b, t, x, z, &p);
                    int rq = ms_fields_slice_sample(sl, x, z, &q);
                    assert_int_equal(rp, rq);
                    if (rp) {
                        errors++;
                        continue;
                    }
                    assert_int_equal(p.filled, q.filled);
                    unfilled += !p.filled;
                    double tol = 1e-12 * (1.0 + fabs(p.u_m_s));
                    assert_true(fabs(p.u_m_s - q.u_m_s) <= tol);
                    assert_true(fabs(p.w_m_s - q.w_m_s) <= 1e-12 * (1.0 + fabs(p.w_m_s)));
                    assert_true(fabs(p.frozen_fraction - q.frozen_fraction) <= 1e-12);
                    /* the frozen fraction's bound, at x and half a station
                     * (1 mm apart) either side: at least the sample's;
                     * none with hold (its layer jumps at the frames) */
                    for (int side = -1; side <= 1; side++) {
                        double xb = x + 0.5e-3 * side;
                        if (!(xb >= 0.0 && xb <= x1))
                            continue;
                        double fb = ms_fields_slice_frozen_bound(sl, xb);
                        if (o.interp == MS_INTERP_HOLD)
                            assert_true(isnan(fb));
                        else
                            assert_true(fb >= q.frozen_fraction);
                        bounded += o.interp != MS_INTERP_HOLD;
                    }
                    double uv, wv; /* the velocity alone: the same numbers */
                    assert_int_equal(ms_fields_slice_velocity(sl, x, z, &uv, &wv), MS_OK);
                    assert_true(uv == q.u_m_s && wv == q.w_m_s);
                    double g0, g1;
                    assert_int_equal(ms_fields_shear_rate(f, b, t, x, z, &g0), MS_OK);
                    assert_int_equal(ms_fields_slice_shear_rate(sl, x, z, &g1), MS_OK);
                    assert_true(fabs(g0 - g1) <= 1e-9 * (1.0 + g0));
                    compared++;
                }
            }
            ms_fields_slice_free(sl);
            ms_fields_accel_free(a);
            ms_fields_accel_free(b);
            ms_fields_free(f);
        }
    gsl_rng_free(rng);
    printf("# slice vs sample: %zu points equal, %zu of them unfilled, %zu domain errors alike; "
           "the frozen fraction within its bound at %zu\n",
           compared, unfilled, errors, bounded);
    assert_true(compared > 50000 && unfilled > 1000 && errors > 1000 && bounded > 50000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(tracers_conserve_on_generated_exports),
        cmocka_unit_test(without_continuity_tracers_drift),
        cmocka_unit_test(sampled_field_is_divergence_free),
        cmocka_unit_test(tracers_pooled_have_no_end_bias),
        cmocka_unit_test(slice_equals_sample),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
