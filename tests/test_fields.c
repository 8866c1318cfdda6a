/* Tests of the field cache: interpolation, hold mode, domain errors, front. */
#include "testutil.h"

/* u = a + b x + c zeta + d t on 5 stations x 4 layers x 3 frames; fill time
 * 0 everywhere unless `front`. */
static ms_fields *linear_field(enum ms_interp mode, int front)
{
    struct ms_export e;
    memset(&e, 0, sizeof e);
    e.have = MS_Q_FILL_TIME | MS_Q_VELOCITY | MS_Q_FROZEN;
    size_t ns = 5, nl = 4, nf = 3;
    double xs[] = {0.0, 0.01, 0.025, 0.03, 0.08}, zs[] = {-1.0, -0.3, 0.45, 1.0},
           ts[] = {0.0, 0.1, 0.35};
    e.fill.n = ns;
    e.fill.x_m = malloc(ns * sizeof(double));
    e.fill.value = malloc(ns * sizeof(double));
    for (size_t i = 0; i < ns; i++) {
        e.fill.x_m[i] = xs[i];
        e.fill.value[i] = front ? xs[i] * 4.375 : 0.0; /* front speed 1/4.375 m/s */
    }
    struct ms_frames *v = &e.velocity;
    v->n_frames = nf;
    v->n_stations = ns;
    v->n_layers = nl;
    v->t_s = malloc(sizeof ts);
    memcpy(v->t_s, ts, sizeof ts);
    v->x_m = malloc(sizeof xs);
    memcpy(v->x_m, xs, sizeof xs);
    v->zeta = malloc(sizeof zs);
    memcpy(v->zeta, zs, sizeof zs);
    v->a = malloc(nf * ns * nl * sizeof(double));
    v->b = malloc(nf * ns * nl * sizeof(double));
    v->has_b = 1;
    v->valid = malloc(nf * ns);
    for (size_t k = 0; k < nf; k++)
        for (size_t i = 0; i < ns; i++) {
            v->valid[k * ns + i] = 1;
            for (size_t j = 0; j < nl; j++) {
                v->a[(k * ns + i) * nl + j] = 0.385 + 2.5 * xs[i] - 0.125 * zs[j] + 1.75 * ts[k];
                v->b[(k * ns + i) * nl + j] = -0.01 * zs[j];
            }
        }
    struct ms_frames *f = &e.frozen;
    f->n_frames = nf;
    f->n_stations = ns;
    f->n_layers = 1;
    f->t_s = malloc(sizeof ts);
    memcpy(f->t_s, ts, sizeof ts);
    f->x_m = malloc(sizeof xs);
    memcpy(f->x_m, xs, sizeof xs);
    f->zeta = calloc(1, sizeof(double));
    f->a = malloc(nf * ns * sizeof(double));
    f->valid = malloc(nf * ns);
    for (size_t k = 0; k < nf; k++)
        for (size_t i = 0; i < ns; i++) {
            f->a[k * ns + i] = 0.1 + 0.5 * ts[k] + 1.5 * xs[i];
            f->valid[k * ns + i] = 1;
        }
    struct ms_fields_options o = {.thickness_m = 2e-3, .interp = mode, .frozen_linear_in_t = 1};
    ms_fields *out = NULL;
    if (ms_fields_create(&e, &o, &out))
        fail_msg("%s", ms_error_message());
    return out;
}

static void linear_field_is_exact(void **state)
{
    (void)state;
    ms_fields *f = linear_field(MS_INTERP_LINEAR, 0);
    ms_fields_accel *a = ms_fields_accel_create();
    double pts[][3] = {{0.0, 0.0, -1e-3}, {0.0123, 0.0317, 0.2e-3}, {0.35, 0.08, 1e-3},
                       {0.2718, 0.0555, -0.77e-3}, {0.05, 0.029, 0.0}};
    for (size_t p = 0; p < sizeof pts / sizeof pts[0]; p++) {
        double t = pts[p][0], x = pts[p][1], z = pts[p][2], zeta = z / 1e-3;
        struct ms_field_sample s;
        assert_int_equal(ms_fields_sample(f, a, t, x, z, &s), MS_OK);
        assert_true(s.filled);
        assert_near(s.u_m_s, 0.385 + 2.5 * x - 0.125 * zeta + 1.75 * t, 1e-13);
        assert_near(s.w_m_s, -0.01 * zeta, 1e-15);
        assert_near(s.frozen_fraction, 0.1 + 0.5 * t + 1.5 * x, 1e-14);
    }
    assert_near(ms_fields_max_speed(f), hypot(0.385 + 2.5 * 0.08 + 0.125 + 1.75 * 0.35, 0.01),
                1e-14);
    ms_fields_accel_free(a);
    ms_fields_free(f);
}

static void hold_keeps_each_frame(void **state)
{
    (void)state;
    ms_fields *f = linear_field(MS_INTERP_HOLD, 0);
    ms_fields_accel *a = ms_fields_accel_create();
    struct ms_field_sample s;
    /* between frames 0.1 and 0.35 s: frame 0.1 s holds */
    assert_int_equal(ms_fields_sample(f, a, 0.3, 0.03, 0.0, &s), MS_OK);
    assert_near(s.u_m_s, 0.385 + 2.5 * 0.03 + 1.75 * 0.1, 1e-14);
    assert_near(s.frozen_fraction, 0.1 + 0.5 * 0.1 + 1.5 * 0.03, 1e-14);
    /* at a frame time, that frame */
    assert_int_equal(ms_fields_sample(f, a, 0.35, 0.03, 0.0, &s), MS_OK);
    assert_near(s.u_m_s, 0.385 + 2.5 * 0.03 + 1.75 * 0.35, 1e-14);
    assert_int_equal(ms_fields_interp(f), MS_INTERP_HOLD);
    ms_fields_accel_free(a);
    ms_fields_free(f);
    f = linear_field(MS_INTERP_LINEAR, 0);
    a = ms_fields_accel_create();
    assert_int_equal(ms_fields_sample(f, a, 0.3, 0.03, 0.0, &s), MS_OK);
    assert_near(s.u_m_s, 0.385 + 2.5 * 0.03 + 1.75 * 0.3, 1e-14);
    ms_fields_accel_free(a);
    ms_fields_free(f);
}

static void domain_errors(void **state)
{
    (void)state;
    ms_fields *f = linear_field(MS_INTERP_LINEAR, 0);
    ms_fields_accel *a = ms_fields_accel_create();
    struct ms_field_sample s;
    assert_int_equal(ms_fields_sample(f, a, -0.001, 0.01, 0, &s), MS_ERR_RUN);
    assert_message_has("time outside the export at t = -0.001 s");
    assert_int_equal(ms_fields_sample(f, a, 0.36, 0.01, 0, &s), MS_ERR_RUN);
    assert_int_equal(ms_fields_sample(f, a, 0.1, -1e-6, 0, &s), MS_ERR_RUN);
    assert_message_has("position x outside the export");
    assert_int_equal(ms_fields_sample(f, a, 0.1, 0.0801, 0, &s), MS_ERR_RUN);
    assert_int_equal(ms_fields_sample(f, a, 0.1, 0.01, 1.0001e-3, &s), MS_ERR_RUN);
    assert_message_has("position z outside the export");
    assert_int_equal(ms_fields_sample(f, a, 0.1, 0.01, NAN, &s), MS_ERR_RUN);
    double t;
    assert_int_equal(ms_fields_fill_time(f, 0.09, &t), MS_ERR_RUN);
    ms_fields_accel_free(a);
    ms_fields_free(f);
}

static void unfilled_has_no_velocity_and_front(void **state)
{
    (void)state;
    ms_fields *f = linear_field(MS_INTERP_LINEAR, 1);
    ms_fields_accel *a = ms_fields_accel_create();
    struct ms_field_sample s;
    /* fill time at 0.02 m is 0.0875 s */
    assert_int_equal(ms_fields_sample(f, a, 0.08, 0.02, 0, &s), MS_OK);
    assert_false(s.filled);
    assert_true(s.u_m_s == 0.0);
    assert_int_equal(ms_fields_sample(f, a, 0.09, 0.02, 0, &s), MS_OK);
    assert_true(s.filled);
    assert_true(s.u_m_s > 0.0);
    /* the front is the inverse of the fill time */
    for (double x = 0.0; x <= 0.08; x += 0.0037) {
        double tf;
        assert_int_equal(ms_fields_fill_time(f, x, &tf), MS_OK);
        assert_near(ms_fields_front_x(f, tf), x, 1e-15);
    }
    assert_near(ms_fields_front_x(f, -1.0), 0.0, 0);
    assert_near(ms_fields_front_x(f, 10.0), 0.08, 0);
    assert_near(ms_fields_fill_end_s(f), 0.35, 1e-15);
    ms_fields_accel_free(a);
    ms_fields_free(f);
}

/* A station without a value in a frame is left out of the interpolation. */
static void masked_interpolation(void **state)
{
    (void)state;
    ms_fields_accel *a = ms_fields_accel_create();
    struct ms_export e;
    memset(&e, 0, sizeof e);
    const char *paths[2];
    paths[0] = tu_write("m_fill.csv", "node,x_mm,y_mm,z_mm,fill_time_s\n1,0,0,0,0\n2,80,0,0,0\n");
    paths[1] = tu_write("m_vel.csv", "time_s,node,x_mm,zeta,u_m_s\n"
                                     "0,1,0,-1,0\n0,1,0,1,0\n"
                                     "1,1,0,-1,2\n1,1,0,1,2\n1,2,80,-1,4\n1,2,80,1,4\n");
    assert_int_equal(ms_import_files("csv", paths, 2, MS_Q_FILL_TIME | MS_Q_VELOCITY, NULL, &e), MS_OK);
    struct ms_fields_options o = {.thickness_m = 2e-3, .interp = MS_INTERP_LINEAR};
    ms_fields *f;
    assert_int_equal(ms_fields_create(&e, &o, &f), MS_OK);
    struct ms_field_sample s;
    /* at x = 80 mm, t = 0.5 s: frame 0 has no value there, frame 1 alone */
    assert_int_equal(ms_fields_sample(f, a, 0.5, 0.08, 0.0, &s), MS_OK);
    assert_near(s.u_m_s, 4.0, 1e-15);
    /* at x = 40 mm, t = 0.5: in time per station first (station 0: 0 and 2
     * at weights 0.5, 1; station 1: frame 1 alone, 4), then linear in x
     * (the previous rule renormalised over the three corners with a value,
     * (0.25 * 0 + 0.25 * 2 + 0.25 * 4) / 0.75 = 2, which is not linear in x
     * and made the sampled field diverge next to the front) */
    assert_int_equal(ms_fields_sample(f, a, 0.5, 0.04, 0.0, &s), MS_OK);
    assert_near(s.u_m_s, 0.5 * 1.0 + 0.5 * 4.0, 1e-14);
    ms_fields_accel_free(a);
    ms_fields_free(f);
}

static void flow_rate_check(void **state)
{
    (void)state;
    struct tu_field spec = {.L = 0.08, .H = 2e-3, .q = 2.5e-4, .n = 0.2895, .ns = 9, .nl = 41,
                            .nf = 2, .t_end = 1.0, .filled = 1};
    ms_fields *f = tu_make_fields(&spec, MS_INTERP_LINEAR);
    double dev = -1, dev2 = -1, q = -1;
    assert_int_equal(ms_fields_flow_deviation(f, 2.5e-4, &dev, NULL, NULL), MS_OK);
    assert_true(dev >= 0 && dev < 0.01); /* trapezoid over 41 layers of a power-law profile */
    size_t k = 9, i = 9;
    assert_int_equal(ms_fields_flow_deviation(f, 2.5e-4 * 1.1, &dev2, &k, &i), MS_OK);
    assert_near(dev2, 1.0 - (1.0 - dev) / 1.1, 0.011);
    assert_true(k < 2 && i < 9);
    assert_int_equal(ms_fields_station_flow(f, 0, 0, &q), MS_OK);
    assert_near(q, 2.5e-4, 0.01 * 2.5e-4);
    ms_fields_free(f);
}

static void create_errors(void **state)
{
    (void)state;
    struct ms_export e;
    struct ms_fields_options o = {.thickness_m = 2e-3, .interp = MS_INTERP_LINEAR};
    ms_fields *f;
    const char *paths[2];
    paths[0] = tu_write("c_fill.csv", "node,x_mm,y_mm,z_mm,fill_time_s\n1,0,0,0,0.3\n2,80,0,0,0.2\n");
    paths[1] = tu_write("c_vel.csv", "time_s,node,x_mm,zeta,u_m_s\n0,1,0,-1,1\n0,1,0,1,1\n"
                                     "0,2,80,-1,1\n0,2,80,1,1\n");
    assert_int_equal(ms_import_files("csv", paths, 2, MS_Q_FILL_TIME | MS_Q_VELOCITY, NULL, &e), MS_OK);
    assert_int_equal(ms_fields_create(&e, &o, &f), MS_ERR_INPUT);
    assert_message_has("fill time: decreases along the flow path (0.3 s at x = 0 mm, then 0.2 s");
    assert_null(e.velocity.a); /* taken over and freed */
    paths[0] = tu_write("c_fill2.csv", "node,x_mm,y_mm,z_mm,fill_time_s\n1,0,0,0,0\n2,80,0,0,0.2\n");
    paths[1] = tu_write("c_vel2.csv", "time_s,node,x_mm,zeta,u_m_s\n0,1,0,-1,1\n0,1,0,1,1\n");
    assert_int_equal(ms_import_files("csv", paths, 2, MS_Q_FILL_TIME | MS_Q_VELOCITY, NULL, &e), MS_OK);
    assert_int_equal(ms_fields_create(&e, &o, &f), MS_ERR_INPUT);
    assert_message_has("velocity: needs at least two stations");
    memset(&e, 0, sizeof e);
    assert_int_equal(ms_fields_create(&e, &o, &f), MS_ERR_INPUT);
    o.thickness_m = 0;
    assert_int_equal(ms_fields_create(&e, &o, &f), MS_ERR_INPUT);
    assert_message_has("thickness 0 m must be positive");
}

/* The cache checks what it is given, whatever the importer, and names the
 * export's files: finite values, frozen fraction in [0, 1], fill time >= 0,
 * increasing times. */
static void cache_validates_values(void **state)
{
    (void)state;
    struct tu_field spec = {.L = 0.08, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .ns = 9, .nl = 11,
                            .nf = 3, .t_end = 1.0, .f0 = 0.1, .with_frozen = 1};
    struct ms_fields_options o = {.thickness_m = 2e-3};
    struct {
        int what;
        const char *msg;
    } cases[] = {
        {0, "a.csv: velocity at t = 0.5 s, x = 20 mm, zeta = -0.8: nan m/s is not a finite speed"},
        {1, "a.csv: frozen fraction at t = 1 s, x = 80 mm: 1.3 is not a fraction in [0, 1]"},
        {2, "a.csv: fill time at x = 10 mm: -0.25 s is not a time >= 0"},
        {3, "a.csv: velocity: frame times are not finite and strictly increasing"},
        {4, "a.csv: frozen fraction at t = 0 s, x = 0 mm: -0.01 is not a fraction in [0, 1]"},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        struct ms_export e;
        tu_make_export(&spec, &e);
        snprintf(e.source, sizeof e.source, "a.csv");
        size_t ns = spec.ns, nl = spec.nl;
        switch (cases[c].what) {
        case 0: e.velocity.a[(1 * ns + 2) * nl + 1] = NAN; break;
        case 1: e.frozen.a[2 * ns + 8] = 1.3; break;
        case 2: e.fill.value[1] = -0.25; break;
        case 3: e.velocity.t_s[2] = e.velocity.t_s[1]; break;
        case 4: e.frozen.a[0] = -0.01; break;
        }
        ms_fields *f = NULL;
        assert_int_equal(ms_fields_create(&e, &o, &f), MS_ERR_INPUT);
        assert_null(f);
        assert_message_has(cases[c].msg);
    }
}

/* Behind the front the frozen layer starts from 0 and grows like
 * sqrt(t - t_fill): a point the front has just reached has none (not the
 * next frame's value), and between frames the fraction is linear in
 * sqrt(t - t_fill). */
static void frozen_grows_from_the_front(void **state)
{
    (void)state;
    struct tu_field spec = {.L = 0.08, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .ns = 9, .nl = 11,
                            .nf = 5, .t_end = 0.64, .f0 = 0.2, .with_frozen = 1};
    struct ms_export e;
    tu_make_export(&spec, &e);
    /* unfilled stations have no value, as in a real export */
    for (size_t k = 0; k < spec.nf; k++)
        for (size_t i = 0; i < spec.ns; i++)
            if (e.frozen.t_s[k] < e.fill.value[i])
                e.frozen.valid[k * spec.ns + i] = e.velocity.valid[k * spec.ns + i] = 0;
    struct ms_fields_options o = {.thickness_m = 2e-3};
    ms_fields *f;
    assert_int_equal(ms_fields_create(&e, &o, &f), MS_OK);
    ms_fields_accel *a = ms_fields_accel_create();
    double x = 0.0237, tf, fr;
    assert_int_equal(ms_fields_fill_time(f, x, &tf), MS_OK);
    /* frames at 0, 0.16, 0.32 ...; tf = 0.0237 / 0.125 = 0.1896 s */
    assert_int_equal(ms_fields_frozen(f, a, tf, x, &fr), MS_OK);
    assert_near(fr, 0.0, 0);
    double t1 = 0.32, t = tf + 0.25 * (t1 - tf);
    assert_int_equal(ms_fields_frozen(f, a, t, x, &fr), MS_OK);
    assert_near(fr, 0.2 * sqrt(0.25), 1e-12); /* linear in sqrt(t - tf) */
    assert_int_equal(ms_fields_frozen(f, a, t1, x, &fr), MS_OK);
    assert_near(fr, 0.2, 1e-12);
    ms_fields_accel_free(a);
    ms_fields_free(f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(linear_field_is_exact),
        cmocka_unit_test(hold_keeps_each_frame),
        cmocka_unit_test(domain_errors),
        cmocka_unit_test(unfilled_has_no_velocity_and_front),
        cmocka_unit_test(masked_interpolation),
        cmocka_unit_test(flow_rate_check),
        cmocka_unit_test(cache_validates_values),
        cmocka_unit_test(frozen_grows_from_the_front),
        cmocka_unit_test(create_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
