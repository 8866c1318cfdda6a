/* Tests of the DEM pass: the method's rules, the fountain mapping, and the
 * physics of transport, capture and tear-out in fields built in memory. */
#include "testutil.h"

static void rules(void **state)
{
    (void)state;
    double w = 0.25, phi = (0.25 / 2600) / (0.25 / 2600 + 0.75 / 905);
    assert_near(ms_volume_fraction(w, 2600, 905), phi, 1e-15);
    for (double x = 0.05; x < 0.6; x += 0.0731)
        assert_near(ms_weight_fraction(ms_volume_fraction(x, 2600, 905), 2600, 905), x, 1e-14);
    double m = 2.385e-9, k = 1.7;
    assert_near(ms_time_step_rule(m, k), 0.3 * sqrt(m / k), 1e-20); /* Eq. (2) */
    double v = 0.2137, d = 125e-6;
    assert_near(ms_stiffness_rule(m, v, d), m * pow(v / (0.05 * d), 2), 1e-12);
    /* together: dt = 0.3 * 0.05 d / v_c, overlap 5 % of d at v_c */
    assert_near(ms_time_step_rule(m, ms_stiffness_rule(m, v, d)), 0.015 * d / v, 1e-18);
}

static void fountain_mapping(void **state)
{
    (void)state;
    double H = 2e-3, zeta[41], u[41];
    struct tu_field f = {.H = H, .q = 2.5e-4, .n = 0.2895, .f0 = 0.0};
    for (int j = 0; j < 41; j++) {
        zeta[j] = -1.0 + j / 20.0;
        u[j] = tu_power_law(&f, zeta[j]);
    }
    /* the centre line goes to the wall */
    assert_near(ms_fountain_map(zeta, u, 41, H, 0.0), 0.5 * H, 1e-12);
    /* psi is preserved, the side kept, and the bead lands beyond z* */
    for (double z0 = -0.61e-3; z0 <= 0.62e-3; z0 += 0.0973e-3) {
        double zd = ms_fountain_map(zeta, u, 41, H, z0);
        double p0 = ms_fountain_psi(zeta, u, 41, H, z0), pd = ms_fountain_psi(zeta, u, 41, H, zd);
        if (zd == z0)
            continue; /* beyond z*: stays */
        assert_true(zd * z0 >= 0);
        assert_true(fabs(zd) > fabs(z0));
        assert_near(pd, p0, 1e-12 * fabs(p0) + 1e-18);
    }
    /* a bead near the wall (slower than the front) stays */
    assert_near(ms_fountain_map(zeta, u, 41, H, 0.95e-3), 0.95e-3, 0);
    /* psi vanishes at the centre and at the wall */
    assert_near(ms_fountain_psi(zeta, u, 41, H, 0.0), 0.0, 1e-18);
    assert_near(ms_fountain_psi(zeta, u, 41, H, 0.5 * H), 0.0, 1e-15);
    /* no flow: nothing to map */
    double zero[41] = {0};
    assert_near(ms_fountain_map(zeta, zero, 41, H, 0.3e-3), 0.3e-3, 0);
}

/* A particle released at z0 in a steady Poiseuille field with contacts off
 * and no frozen layer reaches x after x / u(z0). */
static void poiseuille_travel_time(void **state)
{
    (void)state;
    struct tu_field f = {.L = 0.04, .H = 2e-3, .q = 2.5e-4, .n = 1.0, .ns = 9, .nl = 21,
                         .nf = 2, .t_end = 2.0, .filled = 1};
    ms_fields *fields = tu_make_fields(&f, MS_INTERP_LINEAR);
    struct ms_scene sc;
    tu_scene(&sc, &f);
    sc.contacts = 0;
    sc.freezing = 0;
    sc.end_time_s = 0.5;
    ms_sim *sim;
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
    ms_sim_set_insertion(sim, 0);
    double x0 = 1.0e-3, zeta0 = 0.3, z0 = zeta0 * 1e-3, X = 0.03;
    assert_int_equal(ms_sim_add_particle(sim, x0, 0.25e-3, z0), MS_OK);
    double u0 = 1.5 * (f.q / f.H) * (1.0 - zeta0 * zeta0); /* Poiseuille */
    struct ms_particle p, prev = {0};
    ms_sim_particle(sim, 0, &p);
    double t_prev = 0;
    while (p.x_m < X) {
        prev = p;
        t_prev = ms_sim_time_s(sim);
        assert_int_equal(ms_sim_step(sim), MS_OK);
        ms_sim_particle(sim, 0, &p);
        assert_near(p.z_m, z0, 0);
    }
    double t = t_prev + (X - prev.x_m) / (p.x_m - prev.x_m) * (ms_sim_time_s(sim) - t_prev);
    double expect = (X - x0) / u0;
    assert_true(fabs(t - expect) / expect < 1e-6);
    ms_sim_free(sim);
    ms_fields_free(fields);
}

static void run_scene(const struct tu_field *f, struct ms_scene *sc, struct ms_report *rep,
                      const char *json)
{
    ms_fields *fields = tu_make_fields(f, sc->interp);
    ms_sim *sim;
    if (ms_sim_create(sc, fields, &sim))
        fail_msg("%s", ms_error_message());
    if (ms_sim_run(sim))
        fail_msg("%s", ms_error_message());
    assert_int_equal(ms_report_compute(sim, rep), MS_OK);
    if (json)
        assert_int_equal(ms_report_write_json(rep, json), MS_OK);
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* Frozen layer thicker than d everywhere behind the front: the beads the
 * fountain lays on the wall freeze. */
/* Every bead embedded at least theta r is frozen, and every frozen bead is. */
static void check_capture_rule(const struct tu_field *f, const struct ms_scene *sc)
{
    ms_fields *fields = tu_make_fields(f, sc->interp);
    ms_fields_accel *a = ms_fields_accel_create();
    ms_sim *sim;
    assert_int_equal(ms_sim_create(sc, fields, &sim), MS_OK);
    assert_int_equal(ms_sim_run(sim), MS_OK);
    double r = 0.5 * sc->diameter_m, halfH = 0.5 * sc->thickness_m;
    for (size_t i = 0; i < ms_sim_count(sim); i++) {
        struct ms_particle p;
        ms_sim_particle(sim, i, &p);
        if (p.state == MS_P_GATE)
            continue;
        double frac;
        assert_int_equal(ms_fields_frozen(fields, a, ms_sim_time_s(sim), p.x_m, &frac), MS_OK);
        double e = fabs(p.z_m) + r - (halfH - frac * halfH);
        if (p.state == MS_P_FROZEN)
            assert_true(e >= sc->theta * r - 1e-12);
        else
            assert_true(e < sc->theta * r);
    }
    ms_sim_free(sim);
    ms_fields_accel_free(a);
    ms_fields_free(fields);
}

static void thick_frozen_layer_captures(void **state)
{
    (void)state;
    struct tu_field f = {.L = 0.01, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .f0 = 0.3, .ns = 11,
                         .nl = 21, .nf = 2, .with_frozen = 1};
    f.t_end = f.L / (f.q / f.H);
    struct ms_scene sc;
    tu_scene(&sc, &f);
    struct ms_report rep;
    run_scene(&f, &sc, &rep, NULL);
    assert_true(rep.counts.fountain_moves > 50);
    assert_true(rep.counts.frozen > 0);
    /* the fountain spreads core melt over [z*, H/2]: what lands in the
     * frozen layer (a share of the moves) is captured */
    assert_true((double)rep.counts.frozen >= 0.3 * (double)rep.counts.fountain_moves);
    size_t captured = 0;
    for (int q = 0; q < 4; q++)
        captured += rep.quarters[q].frozen;
    assert_int_equal(captured, rep.counts.frozen);
    assert_int_equal(rep.counts.inserted,
                     rep.counts.frozen + rep.counts.in_melt + rep.counts.in_gate);
    ms_report_clear(&rep);
    check_capture_rule(&f, &sc);

    /* no frozen layer: nothing freezes */
    f.f0 = 0.0;
    run_scene(&f, &sc, &rep, NULL);
    assert_true(rep.counts.fountain_moves > 50);
    assert_int_equal(rep.counts.frozen, 0);
    ms_report_clear(&rep);
}

/* A bead touching the frozen surface (0 < e < theta r) is pushed back. */
static void tear_out_pushes_back(void **state)
{
    (void)state;
    struct tu_field f = {.L = 0.02, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .f0 = 0.1, .ns = 11,
                         .nl = 21, .nf = 2, .t_end = 1.0, .filled = 1, .with_frozen = 1};
    ms_fields *fields = tu_make_fields(&f, MS_INTERP_LINEAR);
    struct ms_scene sc;
    tu_scene(&sc, &f);
    sc.end_time_s = 0.01;
    ms_sim *sim;
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
    ms_sim_set_insertion(sim, 0);
    double r = 62.5e-6, s = 0.1e-3, surface = 1e-3 - s;
    double z0 = surface - r + 0.5 * r; /* e = 0.5 r */
    assert_int_equal(ms_sim_add_particle(sim, 5e-3, 0.25e-3, z0), MS_OK);
    assert_int_equal(ms_sim_run(sim), MS_OK);
    struct ms_particle p;
    ms_sim_particle(sim, 0, &p);
    assert_int_equal(p.state, MS_P_MELT);
    assert_true(fabs(p.z_m) + r - surface < 0.01 * r); /* back at the surface */
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* Capture depends on how the frozen layer grows: a jump of at least theta r
 * (hold mode) captures a touching bead; smooth growth (linear) pushes it
 * along and captures nothing (DESIGN.md step 5). */
static void hold_jump_captures_linear_does_not(void **state)
{
    (void)state;
    struct tu_field f = {.L = 0.02, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .f0 = 0.2, .ns = 11,
                         .nl = 21, .nf = 3, .t_end = 0.1, .filled = 1, .with_frozen = 1,
                         .ramp = 1};
    for (int mode = 0; mode < 2; mode++) {
        enum ms_interp m = mode ? MS_INTERP_HOLD : MS_INTERP_LINEAR;
        ms_fields *fields = tu_make_fields(&f, m);
        struct ms_scene sc;
        tu_scene(&sc, &f);
        sc.interp = m;
        sc.end_time_s = 0.1;
        ms_sim *sim;
        assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
        ms_sim_set_insertion(sim, 0);
        assert_int_equal(ms_sim_add_particle(sim, 5e-3, 0.25e-3, 1e-3 - 62.5e-6), MS_OK);
        assert_int_equal(ms_sim_run(sim), MS_OK);
        struct ms_particle p;
        ms_sim_particle(sim, 0, &p);
        assert_int_equal(p.state, mode ? MS_P_FROZEN : MS_P_MELT);
        ms_sim_free(sim);
        ms_fields_free(fields);
    }
}

/* Segregation off (point tracers): every quarter at nominal content within
 * 3 standard errors (Poisson) — transport alone conserves the filler. */
static void tracers_stay_nominal(void **state)
{
    (void)state;
    struct tu_field f = {.L = 0.02, .H = 2e-3, .q = 2.5e-4, .n = 0.2895, .ns = 21, .nl = 41,
                         .nf = 2};
    f.t_end = f.L / (f.q / f.H);
    struct ms_scene sc;
    tu_scene(&sc, &f);
    sc.tracer = 1;
    sc.strip_width_m = 1e-3;
    sc.time_step_s = 2e-5;
    struct ms_report rep;
    run_scene(&f, &sc, &rep, NULL);
    double vp = 4.0 / 3.0 * M_PI * pow(62.5e-6, 3);
    for (int q = 0; q < 4; q++) {
        double expect = rep.plan.volume_fraction * rep.quarters[q].volume_m3 / vp;
        double got = (double)rep.quarters[q].particles;
        if (fabs(got - expect) > 3.0 * sqrt(expect))
            fail_msg("quarter %d: %g beads, nominal %g +- %g", q + 1, got, expect, sqrt(expect));
        assert_near(rep.quarters[q].wt_percent, 25.0, 25.0 * 3.0 / sqrt(expect) * 1.2);
    }
    ms_report_clear(&rep);
}

/* A tracer at the end wall when the cavity is full stays on the front (the
 * end of the cavity), it is not lost through the wall. */
static void tracer_at_the_end_wall(void **state)
{
    (void)state;
    struct tu_field f = {.L = 0.01, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .ns = 11, .nl = 21, .nf = 2,
                         .t_end = 1.0, .filled = 1};
    ms_fields *fields = tu_make_fields(&f, MS_INTERP_LINEAR);
    struct ms_scene sc;
    tu_scene(&sc, &f);
    sc.tracer = 1;
    sc.end_time_s = 0.001;
    ms_sim *sim;
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
    ms_sim_set_insertion(sim, 0);
    assert_int_equal(ms_sim_add_particle(sim, f.L - 1e-7, 0.25e-3, 0.0), MS_OK);
    if (ms_sim_run(sim))
        fail_msg("%s", ms_error_message());
    struct ms_particle p;
    ms_sim_particle(sim, 0, &p);
    assert_true(p.x_m <= f.L);
    assert_int_equal(p.state, MS_P_MELT);
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* Accounting balances and the inflow matches the nominal fraction. */
static void accounting_and_inflow(void **state)
{
    (void)state;
    struct tu_field f = {.L = 0.01, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .f0 = 0.15, .ns = 11,
                         .nl = 21, .nf = 2, .with_frozen = 1};
    f.t_end = f.L / (f.q / f.H);
    struct ms_scene sc;
    tu_scene(&sc, &f);
    struct ms_report rep;
    run_scene(&f, &sc, &rep, NULL);
    const struct ms_sim_counts *c = &rep.counts;
    assert_true(c->inserted > 500);
    assert_int_equal(c->inserted, c->frozen + c->in_melt + c->in_gate);
    double vp = rep.plan.particle_volume_m3;
    double cavity = rep.plan.volume_fraction * f.L * f.H * sc.strip_width_m / vp;
    assert_near((double)(c->inserted - c->in_gate), cavity, 0.03 * cavity);
    ms_report_clear(&rep);
}

static int files_equal(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    int eq = fa && fb;
    while (eq) {
        int ca = fgetc(fa), cb = fgetc(fb);
        if (ca != cb)
            eq = 0;
        if (ca == EOF || cb == EOF)
            break;
    }
    if (fa)
        fclose(fa);
    if (fb)
        fclose(fb);
    return eq;
}

static void same_seed_same_json(void **state)
{
    (void)state;
    struct tu_field f = {.L = 0.01, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .f0 = 0.15, .ns = 11,
                         .nl = 21, .nf = 2, .with_frozen = 1};
    f.t_end = f.L / (f.q / f.H);
    struct ms_scene sc;
    tu_scene(&sc, &f);
    sc.seed = 7;
    char a[600], b[600], c[600];
    snprintf(a, sizeof a, "%s/seed_a.json", tu_tmpdir());
    snprintf(b, sizeof b, "%s/seed_b.json", tu_tmpdir());
    snprintf(c, sizeof c, "%s/seed_c.json", tu_tmpdir());
    struct ms_report rep;
    run_scene(&f, &sc, &rep, a);
    ms_report_clear(&rep);
    run_scene(&f, &sc, &rep, b);
    ms_report_clear(&rep);
    sc.seed = 8;
    run_scene(&f, &sc, &rep, c);
    ms_report_clear(&rep);
    assert_true(files_equal(a, b));
    assert_false(files_equal(a, c));
}

static void unstable_step_is_a_run_error(void **state)
{
    (void)state;
    struct tu_field f = {.L = 0.01, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .ns = 11, .nl = 21,
                         .nf = 2};
    f.t_end = f.L / (f.q / f.H);
    ms_fields *fields = tu_make_fields(&f, MS_INTERP_LINEAR);
    struct ms_scene sc;
    tu_scene(&sc, &f);
    sc.stiffness_N_m = 1e4; /* far too stiff for the automatic step */
    sc.time_step_s = 1e-4;
    ms_sim *sim;
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
    int rc = ms_sim_run(sim);
    assert_int_equal(rc, MS_ERR_RUN);
    assert_message_has("DEM: particle");
    assert_message_has("unstable");
    ms_sim_free(sim);
    /* unknown scheme */
    strcpy(sc.scheme, "leapfrog");
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_ERR_INPUT);
    assert_message_has("scheme = leapfrog: unknown");
    ms_fields_free(fields);
}

static void plan_checks_the_export(void **state)
{
    (void)state;
    struct tu_field f = {.L = 0.01, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .ns = 11, .nl = 41,
                         .nf = 2};
    f.t_end = f.L / (f.q / f.H);
    ms_fields *fields = tu_make_fields(&f, MS_INTERP_LINEAR);
    struct ms_scene sc;
    tu_scene(&sc, &f);
    struct ms_plan p;
    sc.injection_rate_m3_s = 2.5e-4 * sc.width_m;
    assert_int_equal(ms_dem_plan(&sc, fields, &p), MS_OK);
    assert_true(p.flow_deviation < 0.02);
    assert_near(p.time_step_s, 0.015 * sc.diameter_m / p.characteristic_speed_m_s, 1e-18);
    assert_int_equal(p.steps, (unsigned long)ceil(f.t_end / p.time_step_s - 1e-9));
    sc.injection_rate_m3_s *= 1.2;
    assert_int_equal(ms_dem_plan(&sc, fields, &p), MS_ERR_INPUT);
    assert_message_has("the scene's injection rate is");
    sc.injection_rate_m3_s = 0;
    sc.length_m = 0.02;
    assert_int_equal(ms_dem_plan(&sc, fields, &p), MS_ERR_INPUT);
    assert_message_has("the export covers x = 0..10 mm, the scene's flow path is 0..20 mm");
    sc.length_m = 0.01;
    sc.end_time_s = 1.0;
    assert_int_equal(ms_dem_plan(&sc, fields, &p), MS_ERR_INPUT);
    assert_message_has("but the export's last frame is at");
    ms_fields_free(fields);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(rules),
        cmocka_unit_test(fountain_mapping),
        cmocka_unit_test(poiseuille_travel_time),
        cmocka_unit_test(thick_frozen_layer_captures),
        cmocka_unit_test(tear_out_pushes_back),
        cmocka_unit_test(hold_jump_captures_linear_does_not),
        cmocka_unit_test(tracers_stay_nominal),
        cmocka_unit_test(tracer_at_the_end_wall),
        cmocka_unit_test(accounting_and_inflow),
        cmocka_unit_test(same_seed_same_json),
        cmocka_unit_test(unstable_step_is_a_run_error),
        cmocka_unit_test(plan_checks_the_export),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
