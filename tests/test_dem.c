/* Tests of the DEM pass: the method's rules, the fountain mapping, and the
 * physics of transport, capture and tear-out in fields built in memory. */
#include "testutil.h"

#include "dem/sim_private.h"

static void rules(void **state)
{
    (void)state;
    /* 31.37 wt% glass (2540 kg/m3) in a 738 kg/m3 melt: 0.3137/2540 m3 of
     * glass per 0.6863/738 m3 of melt, 11.7238 vol% (worked out exactly) */
    assert_near(ms_volume_fraction(0.3137, 2540, 738), 0.11723761726136755, 1e-15);
    /* equal densities: the fractions are the same; glass alone: 1 */
    assert_near(ms_volume_fraction(0.4217, 1000, 1000), 0.4217, 1e-15);
    assert_near(ms_volume_fraction(1.0, 2600, 905), 1.0, 1e-15);
    for (double x = 0.05; x < 0.6; x += 0.0731)
        assert_near(ms_weight_fraction(ms_volume_fraction(x, 2600, 905), 2600, 905), x, 1e-14);
    /* Eq. (2): m = 2.385e-9 kg, k = 1.7 N/m: 0.3 sqrt(m/k) = 11.2368 us
     * (worked out to 40 digits) */
    double m = 2.385e-9, k = 1.7;
    assert_near(ms_time_step_rule(m, k), 1.1236756911242360e-05, 1e-19);
    /* ... which is 0.3 sqrt(2) / pi of the contact time pi sqrt(m / (2k))
     * of two such beads (reduced mass m/2): about 7.4 steps a contact */
    assert_near(ms_time_step_rule(m, k) / (M_PI * sqrt(m / (2 * k))), 0.13504744742356592, 1e-15);
    /* the stiffness rule: v_c = 0.2137 m/s, d = 125 um: k = 2.78828648064 N/m
     * (worked out exactly) */
    double v = 0.2137, d = 125e-6;
    assert_near(ms_stiffness_rule(m, v, d), 2.788286480640, 1e-11);
    /* ... at which a bead arriving at v_c on a wall stops at an overlap of
     * 5 % of d (energy: m v^2 / 2 = k delta^2 / 2) */
    assert_near(v * sqrt(m / ms_stiffness_rule(m, v, d)), 0.05 * d, 1e-18);
    /* together: dt = 0.3 * 0.05 d / v_c */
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
    struct ms_fountain_ws ws;
    assert_int_equal(ms_dem_fountain_ws_init(&ws, 41), MS_OK);
    /* the centre line goes to the wall */
    assert_near(ms_dem_fountain_map(&ws, zeta, u, 41, H, 0.0), 0.5 * H, 1e-12);
    /* psi is preserved, the side kept, and the bead lands beyond z* */
    int mapped = 0;
    for (double z0 = -0.61e-3; z0 <= 0.62e-3; z0 += 0.0973e-3) {
        double zd = ms_dem_fountain_map(&ws, zeta, u, 41, H, z0);
        double p0 = ms_dem_fountain_psi(&ws, zeta, u, 41, H, z0);
        double pd = ms_dem_fountain_psi(&ws, zeta, u, 41, H, zd);
        if (zd == z0)
            continue; /* beyond z*: stays */
        mapped++;
        assert_true(zd * z0 >= 0);
        assert_true(fabs(zd) > fabs(z0));
        assert_near(pd, p0, 1e-12 * fabs(p0) + 1e-18);
    }
    assert_true(mapped >= 10);
    /* a bead near the wall (slower than the front) stays */
    assert_near(ms_dem_fountain_map(&ws, zeta, u, 41, H, 0.95e-3), 0.95e-3, 0);
    /* psi vanishes at the centre and at the wall */
    assert_near(ms_dem_fountain_psi(&ws, zeta, u, 41, H, 0.0), 0.0, 1e-18);
    assert_near(ms_dem_fountain_psi(&ws, zeta, u, 41, H, 0.5 * H), 0.0, 1e-15);
    /* no flow: nothing to map */
    double zero[41] = {0};
    assert_near(ms_dem_fountain_map(&ws, zeta, zero, 41, H, 0.3e-3), 0.3e-3, 0);
    ms_dem_fountain_ws_free(&ws);
}

/* A profile on far more layers than an export usually has (1201) maps
 * the centre line to the wall and keeps psi: no layer is dropped (the
 * mapping once truncated profiles over 510 layers). */
static void fountain_many_layers(void **state)
{
    (void)state;
    enum { N = 1201 };
    double H = 2e-3, *zeta = malloc(N * sizeof *zeta), *u = malloc(N * sizeof *u);
    struct tu_field f = {.H = H, .q = 2.5e-4, .n = 0.2895, .f0 = 0.0};
    for (int j = 0; j < N; j++) {
        zeta[j] = -1.0 + 2.0 * j / (N - 1);
        u[j] = tu_power_law(&f, zeta[j]);
    }
    struct ms_fountain_ws ws;
    assert_int_equal(ms_dem_fountain_ws_init(&ws, N), MS_OK);
    assert_near(ms_dem_fountain_map(&ws, zeta, u, N, H, 0.0), 0.5 * H, 1e-9);
    double z0 = 0.2137e-3, zd = ms_dem_fountain_map(&ws, zeta, u, N, H, z0);
    assert_true(zd > 0.8e-3);
    assert_near(ms_dem_fountain_psi(&ws, zeta, u, N, H, zd),
                ms_dem_fountain_psi(&ws, zeta, u, N, H, z0), 1e-15);
    ms_dem_fountain_ws_free(&ws);
    free(zeta);
    free(u);
}

/* A particle released at z0 in a steady Poiseuille field with contacts off
 * and no frozen layer reaches x after x / u(z0), without a pair list. */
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
    /* contacts off: no pair list is ever built (the bead moved 29 mm, the
     * list's trigger is skin / 2 = 19 um) */
    struct ms_sim_counts c;
    assert_int_equal(ms_sim_counts(sim, &c), MS_OK);
    assert_int_equal(c.pair_rebuilds, 0);
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* The report's bins and counts against our own count of the beads by
 * position and state. */
static void check_report_by_position(const ms_sim *sim, const struct ms_report *rep)
{
    const struct ms_plan *p = ms_sim_plan(sim);
    size_t gate = 0, melt = 0, frozen = 0, inq[4] = {0}, frq[4] = {0};
    for (size_t i = 0; i < ms_sim_count(sim); i++) {
        struct ms_particle b;
        ms_sim_particle(sim, i, &b);
        assert_true(b.x_m >= -p->gate_length_m && b.x_m <= p->length_m);
        if (b.x_m < 0.0) {
            assert_int_equal(b.state, MS_P_GATE);
            gate++;
            continue;
        }
        assert_true(b.state != MS_P_GATE);
        melt += b.state == MS_P_MELT;
        frozen += b.state == MS_P_FROZEN;
        for (int q = 0; q < 4; q++) {
            double lo = q * 0.25 * p->length_m, hi = (q + 1) * 0.25 * p->length_m;
            if (b.x_m >= lo && (b.x_m < hi || q == 3)) {
                inq[q]++;
                frq[q] += b.state == MS_P_FROZEN;
                break;
            }
        }
    }
    assert_int_equal(rep->counts.in_gate, gate);
    assert_int_equal(rep->counts.in_melt, melt);
    assert_int_equal(rep->counts.frozen, frozen);
    for (int q = 0; q < 4; q++) {
        assert_int_equal(rep->quarters[q].particles, inq[q]);
        assert_int_equal(rep->quarters[q].frozen, frq[q]);
    }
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
    check_report_by_position(sim, rep);
    if (json)
        assert_int_equal(ms_report_write_json(rep, json), MS_OK);
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* The fountain lays core beads on the walls outside the frozen surface:
 * with a frozen layer that does not grow, even the method's depth rule
 * captures nothing (once, beads were laid inside it and captured at the
 * next step, an artefact). */
static void fountain_lays_beads_outside_the_frozen_layer(void **state)
{
    (void)state;
    struct tu_field f = {.L = 0.01, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .f0 = 0.3, .ns = 11,
                         .nl = 21, .nf = 2, .with_frozen = 1};
    f.t_end = f.L / (f.q / f.H);
    struct ms_scene sc;
    tu_scene(&sc, &f);
    strcpy(sc.capture, "depth");
    struct ms_report rep;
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
    strcpy(sc.capture, "wall"); /* the frozen surface a wall */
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
 * along and captures nothing (docs/method.md, the depth reading). */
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
        strcpy(sc.capture, "depth"); /* the method's reading */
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
    /* moves that teleport do not overlap: the largest bead-bead overlap
     * stays near the method's 5 % design (flow-driven beads pressed
     * together reach a few times that, docs/method.md) */
    assert_true(c->max_overlap_ratio > 0.0 && c->max_overlap_ratio < 0.15);
    assert_true(c->gate_exits > 500);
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

/* A 10 mm channel, 2 mm thick, shear-thinning (n = 0.5), filled in 2
 * frames (between frozen layers of fraction 0.15 when `frozen`), and the
 * test scene on it. */
static ms_fields *channel_case(struct tu_field *f, struct ms_scene *sc, int frozen)
{
    *f = (struct tu_field){.L = 0.01, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .ns = 11, .nl = 21,
                           .nf = 2};
    if (frozen) {
        f->f0 = 0.15;
        f->with_frozen = 1;
    }
    f->t_end = f->L / (f->q / f->H);
    ms_fields *fields = tu_make_fields(f, MS_INTERP_LINEAR);
    tu_scene(sc, f);
    return fields;
}

/* Two threads inside a run give the same beads, bit for bit, as one: the
 * samples and capture tests of a step and the pair search of a rebuild are
 * split, each share into its own buffers joined in bead order. The strip
 * is wide enough for more beads than the split's threshold. So does the
 * pair search's plain loop ([numerics] simd = off) against its AVX-512
 * test (where this processor has one; else both runs had the plain loop). */
static void same_bytes_on_two_threads(void **state)
{
    (void)state;
    struct tu_field f;
    struct ms_scene sc;
    ms_fields *fields = channel_case(&f, &sc, 1);
    sc.strip_width_m = 3e-3;
    /* both schemes: samples, capture tests, walls, velocities and pair
     * searches split by bead, the pair visits by block; the stokes scheme
     * also with its gate substeps */
    const char *schemes[] = {"method", "stokes"};
    for (int s = 0; s < 2; s++) {
        strcpy(sc.scheme, schemes[s]);
        struct ms_plan plan;
        assert_int_equal(ms_dem_plan(&sc, fields, &plan), MS_OK);
        assert_true(s == 0 ? plan.gate_substeps == 1 : plan.gate_substeps >= 2);
        struct ms_particle *p[3] = {NULL, NULL, NULL};
        size_t n[3];
        unsigned long rebuilds[3];
        for (int k = 0; k < 3; k++) {
            ms_sim *sim;
            sc.simd = k < 2; /* run 2: the plain loop */
            assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
            assert_true(k < 2 || sim->range_pairs == ms_dem_pick_pairs(0));
            if (k == 0 && sim->range_pairs == ms_dem_pick_pairs(0))
                print_message("same_bytes_on_two_threads: no AVX-512 here, the plain loop "
                              "was not compared with it\n");
            assert_int_equal(ms_sim_set_workers(sim, 0), MS_ERR_INPUT);
            assert_message_has("threads in a run");
            assert_int_equal(ms_sim_set_workers(sim, k == 1 ? 2 : 1), MS_OK);
            assert_int_equal(ms_sim_run(sim), MS_OK);
            n[k] = ms_sim_count(sim);
            p[k] = calloc(n[k], sizeof *p[k]);
            for (size_t i = 0; i < n[k]; i++)
                ms_sim_particle(sim, i, &p[k][i]);
            struct ms_sim_counts c;
            assert_int_equal(ms_sim_counts(sim, &c), MS_OK);
            rebuilds[k] = c.pair_rebuilds;
            /* the stokes sweeps' far-pushed beads given new pairs without a
             * rebuild (src/dem/project.c) on both thread counts too */
            if (s == 1)
                assert_true(sim->far_refreshed > 0);
            /* the last step's pair visits were shared by both blocks, with
             * few pairs across: the split is at work (the method's at the
             * list's middle pair: halved within 10 %; the stokes scheme's
             * at the middle of the melt's extent in x, whose halves hold
             * unequal pairs, more by the front: 24 % and 76 % here with
             * this version's insertion, above a quarter with the one
             * before; half way through the fill 18 % and 82 % with
             * either) */
            size_t across = sim->blk[MS_DEM_ACROSS].nvalid;
            assert_true(across > 0 && across < sim->npairs / 10);
            size_t b0 = sim->blk[0].nvalid, b1 = sim->blk[1].nvalid;
            assert_true(b0 > (b0 + b1) / 5 && b1 > (b0 + b1) / 5);
            if (s == 0)
                assert_true(b0 > (b0 + b1) * 2 / 5 && b1 > (b0 + b1) * 2 / 5);
            ms_sim_free(sim);
        }
        assert_true(n[0] > 4000); /* split from 2048 beads on */
        assert_true(rebuilds[0] > 10);
        for (int k = 1; k < 3; k++) {
            assert_int_equal(rebuilds[0], rebuilds[k]);
            assert_int_equal(n[0], n[k]);
            assert_memory_equal(p[0], p[k], n[0] * sizeof *p[0]);
        }
        for (int k = 0; k < 3; k++)
            free(p[k]);
    }
    sc.simd = 1;
    ms_fields_free(fields);
}

/* Beads surely clear of the frozen surface read no frozen fraction and
 * take no capture test (sample_range, MS_SURFACE_SKIP_MARGIN): the beads
 * come out the same bytes as with every bead read, for both schemes and
 * the readings without a frozen wall, on a layer of constant thickness
 * and on one that grows from nothing (linear in the root of the time
 * since the fill), and no bead met the surface right after a step it
 * skipped (surface_misses 0). The readings with a frozen wall (`wall`,
 * `depth`) read every bead, and so does interpolation hold (its layer
 * jumps at the frames: no bound). */
static void surface_skip_same_bytes(void **state)
{
    (void)state;
    struct tu_field f;
    struct ms_scene sc;
    const char *cases[][2] = {{"stokes", "balance"}, {"method", "balance"},
                              {"stokes", "engulf"}, {"stokes", "wall"}};
    for (int var = 0; var < 3; var++) {
        ms_fields *fields = channel_case(&f, &sc, 1);
        if (var > 0) { /* the layer grows from 0 at the first frame */
            ms_fields_free(fields);
            f.ramp = 1;
            fields = tu_make_fields(&f, var == 2 ? MS_INTERP_HOLD : MS_INTERP_LINEAR);
        }
        size_t ncases = var == 0 ? sizeof cases / sizeof cases[0] : 1;
        for (size_t c = 0; c < ncases; c++) {
            strcpy(sc.scheme, cases[c][0]);
            strcpy(sc.capture, cases[c][1]);
            struct ms_particle *p[2];
            double *held[2];
            size_t n[2];
            struct ms_sim_counts cnt[2];
            for (int k = 0; k < 2; k++) {
                ms_sim *sim;
                assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
                if (k == 0)
                    assert_int_equal(sim->surface_skip, !sim->capture->frozen_wall);
                sim->surface_skip = k == 0 && sim->surface_skip;
                assert_int_equal(ms_sim_run(sim), MS_OK);
                n[k] = ms_sim_count(sim);
                p[k] = calloc(n[k], sizeof *p[k]);
                held[k] = calloc(n[k], sizeof *held[k]);
                for (size_t i = 0; i < n[k]; i++) {
                    ms_sim_particle(sim, i, &p[k][i]);
                    held[k][i] = sim->held[sim->at[i]];
                }
                assert_int_equal(ms_sim_counts(sim, &cnt[k]), MS_OK);
                ms_sim_free(sim);
            }
            int skips = !ms_capture_find(cases[c][1])->frozen_wall && var < 2;
            /* most free bead-steps are clear of a layer of 0.15 of 2 mm */
            if (skips)
                assert_true(cnt[0].surface_skipped > cnt[0].bead_steps / 4);
            else
                assert_int_equal(cnt[0].surface_skipped, 0);
            assert_int_equal(cnt[0].surface_misses, 0);
            assert_int_equal(cnt[1].surface_skipped, 0);
            assert_int_equal(cnt[0].bead_steps, cnt[1].bead_steps);
            assert_int_equal(n[0], n[1]);
            size_t captured = 0;
            for (size_t i = 0; i < n[0]; i++)
                captured += p[0][i].state == MS_P_FROZEN;
            assert_true(!skips || captured > 0); /* the capture tests were at work */
            assert_memory_equal(p[0], p[1], n[0] * sizeof *p[0]);
            assert_memory_equal(held[0], held[1], n[0] * sizeof *held[0]);
            for (int k = 0; k < 2; k++) {
                free(p[k]);
                free(held[k]);
            }
        }
        ms_fields_free(fields);
    }
}

/* The stokes scheme's pair list, with its skin of MS_STOKES_SKIN_FRACTION
 * d, holds every overlap: after each step of a dense fill (40 wt%, gate
 * substeps, the front, the end wall) the largest overlap over every pair
 * of beads (brute force: same region, not both captured) is the one the
 * list's measuring pass finds. At the default step the sweeps rarely push
 * a bead past half the skin; at relative_step 0.2 with the bounds off
 * they do in most steps, and those beads get new pairs one by one rather
 * than a rebuild (far_refreshed counts them): the list holds every
 * overlap there too. At both steps the overlap left after every step is
 * under twice the tolerance: a bead pushed far by a crowd (the one behind
 * a bead the front holds back) meets beads it had no pair with, and those
 * new pairs are swept in the sweeps left (before they were only measured:
 * up to 8.5 % of d at the default step of meetings_per_step 0.01).
 * Returns the largest overlap of the run. */
static double list_holds_every_overlap(double relative_step, int bounds_off,
                                       unsigned long long *far_refreshed)
{
    struct tu_field f;
    struct ms_scene sc;
    ms_fields *fields = channel_case(&f, &sc, 1);
    strcpy(sc.scheme, "stokes");
    sc.weight_fraction = 0.4;
    sc.strip_width_m = 0.6e-3;
    sc.relative_step = relative_step;
    if (bounds_off)
        sc.meetings_per_step = sc.collisions_per_step = 0.0;
    ms_sim *sim;
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
    assert_near(sim->plan.skin_m, MS_STOKES_SKIN_FRACTION * sc.diameter_m, 1e-18);
    double worst = 0.0;
    size_t steps = 0, touching_steps = 0;
    while (!ms_sim_done(sim)) {
        if (ms_sim_step(sim))
            fail_msg("%s", ms_error_message());
        steps++;
        double all = 0.0;
        for (size_t i = 0; i < sim->n; i++)
            for (size_t j = i + 1; j < sim->n; j++) {
                if ((sim->state[i] == MS_P_GATE) != (sim->state[j] == MS_P_GATE) ||
                    (sim->state[i] == MS_P_FROZEN && sim->state[j] == MS_P_FROZEN))
                    continue;
                double ex = sim->x[i] - sim->x[j], ez = sim->z[i] - sim->z[j];
                double ey = ms_dem_wrap_dy(sim->y[i] - sim->y[j], sim->plan.strip_width_m);
                double c = sim->rad[i] + sim->rad[j], ov = (c - sqrt(ex * ex + ey * ey + ez * ez)) / c;
                all = ov > all ? ov : all;
            }
        /* every bead within half the skin of its place in the cells (as
         * the placing of insertions and jumps needs), after a rebuild or
         * the far-pushed beads' new pairs alike */
        for (size_t i = 0; i < sim->n; i++)
            if (ms_dem_past_half_skin(sim, i))
                fail_msg("step %zu: bead %zu is past half the skin of its reference", steps, i);
        size_t touching;
        double listed = ms_dem_project_pairs(sim, MS_PROJECT_MEASURE, &touching);
        if (all > 0.0)
            touching_steps++;
        if (all > listed)
            fail_msg("step %zu: an overlap of %.4f d the pair list does not hold (its largest %.4f)",
                     steps, all, listed);
        worst = all > worst ? all : worst;
    }
    assert_true(steps > 50 && sim->n > 1000);
    assert_true(touching_steps * 2 > steps); /* beads in contact in most steps */
    *far_refreshed = sim->far_refreshed;
    ms_sim_free(sim);
    ms_fields_free(fields);
    return worst;
}

static void stokes_list_holds_every_overlap(void **state)
{
    (void)state;
    unsigned long long far_default, far_large;
    double worst = list_holds_every_overlap(MS_DEFAULT_RELATIVE_STEP, 0, &far_default);
    assert_true(worst > 0.0 && worst < 2.0 * MS_STOKES_OVERLAP_TOL);
    double worst_large = list_holds_every_overlap(0.2, 1, &far_large);
    assert_true(worst_large > 0.0 && worst_large < 2.0 * MS_STOKES_OVERLAP_TOL);
    assert_true(far_large > 100); /* the path without a rebuild was taken */
    print_message("largest overlap left after a step: %.4f d (default step), %.4f d (0.2)\n",
                  worst, worst_large);
    print_message("far-pushed beads given new pairs: %llu (default step), %llu (0.2)\n",
                  far_default, far_large);
}

/* A simulation's beads and counts (stage times cleared: wall clock). */
struct sim_result {
    size_t n;
    struct ms_particle *p;
    struct ms_sim_counts c;
};

static void sim_result(const ms_sim *sim, struct sim_result *r)
{
    r->n = ms_sim_count(sim);
    r->p = calloc(r->n ? r->n : 1, sizeof *r->p);
    for (size_t i = 0; i < r->n; i++)
        ms_sim_particle(sim, i, &r->p[i]);
    ms_sim_counts(sim, &r->c);
    memset(r->c.stage_s, 0, sizeof r->c.stage_s);
}

/* A checkpoint written part way (ms_sim_run_until, ms_sim_checkpoint_write)
 * and read into a fresh simulation continues to the same beads and counts,
 * bit for bit, as the run that was never stopped, in both schemes (with
 * capture and contacts on); a checkpoint of another seed or identity is
 * refused. */
static void checkpoint_continues_bit_for_bit(void **state)
{
    (void)state;
    struct tu_field f = {.L = 0.01, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .f0 = 0.15, .ns = 11,
                         .nl = 21, .nf = 2, .with_frozen = 1};
    f.t_end = f.L / (f.q / f.H);
    ms_fields *fields = tu_make_fields(&f, MS_INTERP_LINEAR);
    const char *schemes[] = {"method", "stokes"};
    struct ms_run_identity id = {.scene = "scene line\n", .export_files = "export line\n"};
    char path[600];
    snprintf(path, sizeof path, "%s/dem_ckpt.h5", tu_tmpdir());
    for (int k = 0; k < 2; k++) {
        struct ms_scene sc;
        tu_scene(&sc, &f);
        sc.seed = 7;
        strcpy(sc.scheme, schemes[k]);
        ms_sim *ref, *a, *b;
        struct sim_result r_ref, r_a, r_b;
        assert_int_equal(ms_sim_create(&sc, fields, &ref), MS_OK);
        assert_int_equal(ms_sim_run(ref), MS_OK);
        sim_result(ref, &r_ref);
        ms_sim_free(ref);

        assert_int_equal(ms_sim_create(&sc, fields, &a), MS_OK);
        assert_int_equal(ms_sim_run_until(a, 0.4 * f.t_end), MS_OK);
        assert_false(ms_sim_done(a));
        assert_true(ms_sim_time_s(a) >= 0.4 * f.t_end);
        assert_true(ms_sim_count(a) > 100);
        assert_int_equal(ms_sim_checkpoint_write(path, (const ms_sim *const *)&a, 1, &id), MS_OK);
        assert_int_equal(ms_sim_run(a), MS_OK);
        sim_result(a, &r_a);
        ms_sim_free(a);

        assert_int_equal(ms_sim_checkpoint_check(path, 1, &id), MS_OK);
        assert_int_equal(ms_sim_create(&sc, fields, &b), MS_OK);
        assert_int_equal(ms_sim_checkpoint_read(path, &b, 1, &id), MS_OK);
        assert_int_equal(ms_sim_run(b), MS_OK);
        sim_result(b, &r_b);
        ms_sim_free(b);

        assert_int_equal(r_ref.n, r_a.n);
        assert_int_equal(r_ref.n, r_b.n);
        /* the counts first: a pair list rebuilt on loading (instead of
         * restored) shows there (pair_rebuilds) before it shows in the
         * beads */
        assert_memory_equal(&r_ref.c, &r_a.c, sizeof r_ref.c);
        assert_memory_equal(&r_ref.c, &r_b.c, sizeof r_ref.c);
        assert_memory_equal(r_ref.p, r_a.p, r_ref.n * sizeof *r_ref.p);
        assert_memory_equal(r_ref.p, r_b.p, r_ref.n * sizeof *r_ref.p);
        assert_true(r_ref.c.pair_rebuilds > 1);
        free(r_ref.p);
        free(r_a.p);
        free(r_b.p);

        /* another seed: the plan check; another identity: named */
        sc.seed = 8;
        ms_sim *c;
        assert_int_equal(ms_sim_create(&sc, fields, &c), MS_OK);
        assert_int_equal(ms_sim_checkpoint_read(path, &c, 1, &id), MS_ERR_INPUT);
        assert_message_has("its plan (seed 7");
        ms_sim_free(c);
        struct ms_run_identity other = {.scene = "scene line\n", .export_files = "other\n"};
        assert_int_equal(ms_sim_checkpoint_check(path, 1, &other), MS_ERR_INPUT);
        assert_message_has("written for another export: 'export line' in the checkpoint, "
                           "'other' now");
        assert_int_equal(ms_sim_checkpoint_check(path, 2, &id), MS_ERR_INPUT);
        assert_message_has("holds 1 seed(s), this run has 2");
    }
    ms_fields_free(fields);
}

static void absurd_numerics_are_refused(void **state)
{
    (void)state;
    struct tu_field f = {.L = 0.01, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .ns = 11, .nl = 21,
                         .nf = 2};
    f.t_end = f.L / (f.q / f.H);
    ms_fields *fields = tu_make_fields(&f, MS_INTERP_LINEAR);
    struct ms_scene sc;
    tu_scene(&sc, &f);
    sc.stiffness_N_m = 1e4; /* far too stiff for the step */
    sc.time_step_s = 1e-4;
    ms_sim *sim;
    /* above sqrt(m/k): refused by the plan, before any step (it used to
     * run until a bead was lost) */
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_ERR_INPUT);
    assert_message_has("is above the stable step sqrt(m/k)");
    assert_message_has("Eq. 2 gives");
    /* the stokes scheme's own bound: neighbours at most d/2 past each
     * other a step */
    strcpy(sc.scheme, "stokes");
    sc.time_step_s = 1e-2;
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_ERR_INPUT);
    assert_message_has("the stokes scheme's overlap projection holds up to 0.50 d");
    /* absurd settings that used to give 0 steps and 0 wt% everywhere */
    strcpy(sc.scheme, "method");
    sc.time_step_s = 1e-300;
    sc.stiffness_N_m = 0.0;
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_ERR_INPUT);
    assert_message_has("the run would not end");
    sc.time_step_s = 0.0;
    sc.stiffness_N_m = 1e-30;
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_ERR_INPUT);
    assert_message_has("nothing would be simulated");
    sc.stiffness_N_m = 0.0;
    sc.characteristic_speed_m_s = 1e30;
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_ERR_INPUT);
    assert_message_has("the run would not end");
    sc.characteristic_speed_m_s = 0.0;
    sc.weight_fraction = 0.9;
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_ERR_INPUT);
    assert_message_has("above random close packing (0.64)");
    sc.weight_fraction = 0.25;
    /* unknown parts: refused by the plan (a dry run), with the known ones */
    struct ms_plan plan;
    strcpy(sc.scheme, "leapfrog");
    assert_int_equal(ms_dem_plan(&sc, fields, &plan), MS_ERR_INPUT);
    assert_message_has("[numerics] scheme = leapfrog: unknown (known: method, stokes)");
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_ERR_INPUT);
    assert_message_has("scheme = leapfrog: unknown");
    strcpy(sc.scheme, "stokes");
    strcpy(sc.capture, "glue");
    assert_int_equal(ms_dem_plan(&sc, fields, &plan), MS_ERR_INPUT);
    assert_message_has("[numerics] capture = glue: unknown (known: balance, wall, depth, engulf)");
    /* the planner takes the skin and the gate substeps from the scheme's
     * table: each scheme's own */
    strcpy(sc.capture, "wall");
    sc.time_step_s = 0.0;
    const struct ms_scheme *const *all;
    size_t nall = ms_schemes(&all);
    assert_int_equal(nall, 2);
    for (size_t k = 0; k < nall; k++) {
        strcpy(sc.scheme, all[k]->name);
        assert_int_equal(ms_dem_plan(&sc, fields, &plan), MS_OK);
        assert_true(plan.skin_m == all[k]->skin_fraction * plan.diameter_m);
        unsigned m = all[k]->gate_substeps ? all[k]->gate_substeps(&plan, &sc) : 1;
        assert_int_equal(plan.gate_substeps, m);
        assert_string_equal(plan.time_step_rule,
                            all[k]->time_step_rule ? all[k]->time_step_rule : "Eq. 2");
    }
    assert_true(ms_scheme_stokes.skin_fraction != ms_scheme_method.skin_fraction);
    ms_fields_free(fields);
}

/* The table of per-bead arrays (beads.c): every array of it grows with
 * the beads and keeps what it held; the checkpoint's state arrays are the
 * named ones, each name once. */
static void bead_table(void **state)
{
    (void)state;
    struct tu_field f = {.L = 0.01, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .ns = 11, .nl = 41,
                         .nf = 2};
    f.t_end = f.L / (f.q / f.H);
    ms_fields *fields = tu_make_fields(&f, MS_INTERP_LINEAR);
    struct ms_scene sc;
    tu_scene(&sc, &f);
    ms_sim *sim;
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
    const struct ms_dem_bead_array *tab;
    size_t ntab = ms_dem_bead_arrays(&tab), named = 0;
    assert_true(ntab >= 30);
    size_t cap = sim->cap;
    for (size_t k = 0; k < ntab; k++) {
        unsigned char *a = *ms_dem_bead_ptr(sim, &tab[k]);
        assert_non_null(a);
        memset(a, (int)(k + 1), cap * tab[k].size); /* a mark per array */
        if (tab[k].name) {
            named++;
            assert_true(tab[k].type != MS_DEM_OTHER);
            assert_true(tab[k].size <= sizeof(double)); /* the sort's scratch holds it */
            for (size_t j = 0; j < k; j++)
                assert_true(!tab[j].name || strcmp(tab[j].name, tab[k].name) != 0);
        }
    }
    assert_int_equal(named, 23);
    assert_int_equal(ms_dem_grow(sim, 3 * cap + 7), MS_OK);
    assert_true(sim->cap >= 3 * cap + 7);
    for (size_t k = 0; k < ntab; k++) {
        const unsigned char *a = *ms_dem_bead_ptr(sim, &tab[k]);
        size_t bad = 0;
        for (size_t b = 0; b < cap * tab[k].size; b++)
            bad += a[b] != (unsigned char)(k + 1);
        assert_int_equal(bad, 0);
    }
    /* named in the struct where the simulation reads them */
    assert_ptr_equal(*ms_dem_bead_ptr(sim, &tab[0]), sim->x);
    ms_sim_free(sim);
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

/* A 10 mm plaque filled from the start, steady power-law flow: the field
 * and scene of the tests of single moves. */
static const struct tu_field steady_filled = {.L = 0.01, .H = 2e-3, .q = 2.5e-4, .n = 0.5,
                                              .ns = 11, .nl = 21, .nf = 2, .t_end = 1.0,
                                              .filled = 1};

static ms_fields *steady_case(const struct tu_field *f, struct ms_scene *sc)
{
    tu_scene(sc, f);
    return tu_make_fields(f, MS_INTERP_LINEAR);
}

/* One bead and no insertion in the steady case, contacts off. */
static ms_sim *one_gate_bead(struct tu_field *f, struct ms_scene *sc, ms_fields **fields,
                             double x, double z)
{
    *fields = steady_case(f, sc);
    sc->contacts = 0;
    sc->end_time_s = 0.05;
    ms_sim *sim;
    assert_int_equal(ms_sim_create(sc, *fields, &sim), MS_OK);
    ms_sim_set_insertion(sim, 0);
    assert_int_equal(ms_sim_add_particle(sim, x, 0.25e-3, z), MS_OK);
    return sim;
}

/* An inlet spot is free when the new bead met no gate bead where that
 * bead was when the new one entered (src/dem/gate.c, insert_beads): a bead
 * of a slow layer by the wall that entered with the new one, `age` before
 * the step, is beside it then (taken) although the fast layer has carried
 * the new one's spot far past it by the step's start (where the beads are
 * now, the test before this rule, it is free); on the slow bead's own
 * layer, a new bead that entered 3 d of that layer's travel before it
 * was 3 d from it (free), one that entered with it where it was (taken). */
static void inlet_spot_is_tested_at_entry(void **state)
{
    (void)state;
    struct tu_field f = steady_filled;
    struct ms_scene sc;
    ms_fields *fields = steady_case(&f, &sc);
    strcpy(sc.scheme, "stokes");
    sc.end_time_s = 0.05;
    ms_sim *sim;
    if (ms_sim_create(&sc, fields, &sim))
        fail_msg("%s", ms_error_message());
    ms_sim_set_insertion(sim, 0);
    assert_int_equal(ms_dem_gate_prepare(sim), MS_OK);
    double r = sim->plan.radius_m, d = 2.0 * r, y = 0.25e-3;
    double x_in = -sim->plan.gate_length_m + sim->plan.wall_margin_m;
    double zmax = 0.5 * sim->plan.gate_thickness_m - sim->plan.wall_margin_m;
    double zs = zmax, zf = zmax - 0.9 * d; /* beside each other across the flow */
    double us = ms_dem_gate_velocity(sim, zs), uf = ms_dem_gate_velocity(sim, zf);
    assert_true(uf > us && us > 0.0);
    double age = 3.0 * d / (uf - us); /* the fast layer 3 d ahead by now */
    assert_true(x_in + uf * age < 0.0); /* still in the gate */
    assert_int_equal(ms_sim_add_particle(sim, x_in + us * age, y, zs), MS_OK);
    assert_int_equal(ms_dem_inlet_near_collect(sim, x_in, age), MS_OK);
    assert_int_equal(ms_dem_inlet_taken(sim, x_in, y, zf, r, age), 1);
    assert_int_equal(ms_dem_overlaps(sim, x_in + uf * age, y, zf, r, SIZE_MAX, 1), 0);
    /* the slow bead's own layer: entered 3 d of travel before it, or with it */
    assert_int_equal(ms_dem_inlet_taken(sim, x_in, y, zs, r, age + 3.0 * d / us), 0);
    assert_int_equal(ms_dem_inlet_taken(sim, x_in, y, zs, r, age), 1);
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* A bead leaving the gate goes to the cavity layer that carries the same
 * share of the flow: z_c = z_g (H/2 - s_0) / (H_g / 2); here, without a
 * frozen layer and with H = 2 H_g, z_c = 2 z_g. */
static void gate_exit_layer(void **state)
{
    (void)state;
    struct tu_field f = steady_filled;
    struct ms_scene sc;
    ms_fields *fields;
    double zg = 0.1837e-3;
    ms_sim *sim = one_gate_bead(&f, &sc, &fields, -0.2e-3, zg);
    struct ms_particle p;
    ms_sim_particle(sim, 0, &p);
    while (p.state == MS_P_GATE && !ms_sim_done(sim)) {
        assert_near(p.z_m, zg, 0); /* the gate flow is along x */
        assert_int_equal(ms_sim_step(sim), MS_OK);
        ms_sim_particle(sim, 0, &p);
    }
    assert_int_equal(p.state, MS_P_MELT);
    assert_true(p.x_m >= 0.0 && p.x_m < 0.1e-3);
    assert_near(p.z_m, 2.0 * zg, 1e-15);
    p.state = MS_P_GATE;
    struct ms_sim_counts c;
    assert_int_equal(ms_sim_counts(sim, &c), MS_OK);
    assert_int_equal(c.gate_exits, 1);
    ms_sim_free(sim);
    ms_fields_free(fields);
    /* with a frozen layer s_0 = 0.2 mm at the inlet: z_c = 1.6 z_g */
    f.f0 = 0.2;
    f.with_frozen = 1;
    fields = tu_make_fields(&f, MS_INTERP_LINEAR);
    sc.freezing = 0; /* the layer maps the gate exit, nothing else here */
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
    ms_sim_set_insertion(sim, 0);
    assert_int_equal(ms_sim_add_particle(sim, -1e-6, 0.25e-3, -0.3e-3), MS_OK);
    for (int k = 0; k < 100000 && p.state != MS_P_MELT; k++) {
        assert_int_equal(ms_sim_step(sim), MS_OK);
        ms_sim_particle(sim, 0, &p);
    }
    assert_int_equal(p.state, MS_P_MELT);
    assert_near(p.z_m, -0.3e-3 * 1.6, 1e-15);
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* A gate layer that maps outside the gate opening (|z_c| > H_g / 2) lands
 * a radius in front of the shoulder, the cavity wall at x = 0 around the
 * gate: before, it landed at x ~ 0, a full radius into that wall, and the
 * wall's kick gave the demo its largest overlap (12.8 % of d; 9.1 % with
 * this rule). */
static void gate_exit_clears_the_shoulder(void **state)
{
    (void)state;
    struct tu_field f = steady_filled;
    struct ms_scene sc;
    ms_fields *fields;
    double zg = 0.4e-3;
    ms_sim *sim = one_gate_bead(&f, &sc, &fields, -1e-6, zg);
    double r = 0.5 * sc.diameter_m;
    assert_true(2.0 * zg > 0.5 * sc.gate_thickness_m); /* outside the opening */
    struct ms_particle p;
    ms_sim_particle(sim, 0, &p);
    for (int k = 0; k < 1000 && p.state == MS_P_GATE; k++) {
        assert_int_equal(ms_sim_step(sim), MS_OK);
        ms_sim_particle(sim, 0, &p);
    }
    assert_int_equal(p.state, MS_P_MELT);
    assert_near(p.z_m, 2.0 * zg, 1e-15);
    assert_true(p.x_m >= r);
    assert_true(p.x_m < r + 0.1e-3);
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* A bead carried against the end wall of a full cavity stops a radius off
 * it (the front it meets is the wall, and the fountain moves it there):
 * before, the flow pressed it into the wall spring, and a bead behind it
 * could sink up to 17 % of d into the wall at the end of fill (250 um,
 * 40 wt%, 20 cm3/s). Two beads, one behind the other on the mid-plane. */
static void bead_stops_a_radius_off_the_end_wall(void **state)
{
    (void)state;
    struct tu_field f = steady_filled;
    struct ms_scene sc;
    ms_fields *fields = steady_case(&f, &sc);
    sc.end_time_s = 0.02;
    ms_sim *sim;
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
    ms_sim_set_insertion(sim, 0);
    double r = 0.5 * sc.diameter_m;
    assert_int_equal(ms_sim_add_particle(sim, f.L - r - 1e-6, 0.25e-3, 0.0), MS_OK);
    assert_int_equal(ms_sim_add_particle(sim, f.L - 3.0 * r - 1e-6, 0.25e-3, 0.0), MS_OK);
    while (!ms_sim_done(sim)) {
        if (ms_sim_step(sim))
            fail_msg("%s", ms_error_message());
        for (size_t b = 0; b < 2; b++) {
            struct ms_particle p;
            ms_sim_particle(sim, b, &p);
            if (p.x_m > f.L - r + 1e-12)
                fail_msg("bead %zu at x = L - %g r", b, (f.L - p.x_m) / r);
        }
    }
    struct ms_sim_counts c;
    assert_int_equal(ms_sim_counts(sim, &c), MS_OK);
    assert_true(c.max_wall_overlap_ratio == 0.0);
    assert_true(c.max_overlap_ratio < 0.05);
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* The method scheme's overlap cap moves a pair to the cap exactly (not
 * over-relaxed as the stokes sweeps are): two beads placed 30 % of d into
 * each other on the mid-plane are 0.95 d apart after the first step (cap
 * 5 %, the springs' push within a step far short of it). */
static void method_cap_moves_a_pair_to_the_cap(void **state)
{
    (void)state;
    struct tu_field f = steady_filled;
    struct ms_scene sc;
    ms_fields *fields = steady_case(&f, &sc);
    sc.overlap_cap = 0.05;
    sc.end_time_s = 0.02;
    ms_sim *sim;
    if (ms_sim_create(&sc, fields, &sim))
        fail_msg("%s", ms_error_message());
    assert_string_equal(sc.scheme, "method");
    ms_sim_set_insertion(sim, 0);
    double d = sc.diameter_m;
    assert_int_equal(ms_sim_add_particle(sim, 4e-3, 0.25e-3, 0.0), MS_OK);
    assert_int_equal(ms_sim_add_particle(sim, 4e-3 + 0.7 * d, 0.25e-3, 0.0), MS_OK);
    if (ms_sim_step(sim))
        fail_msg("%s", ms_error_message());
    struct ms_particle a, b;
    ms_sim_particle(sim, 0, &a);
    ms_sim_particle(sim, 1, &b);
    double dist = sqrt(pow(a.x_m - b.x_m, 2) + pow(a.y_m - b.y_m, 2) + pow(a.z_m - b.z_m, 2));
    assert_true(fabs(dist - 0.95 * d) < 1e-9 * d);
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* The stokes scheme's advection is second order: in a filled cavity whose
 * flow speeds up linearly in time (the second frame carries 3x the
 * first), a bead on the mid-plane is advected over T in 10 and in 20
 * steps. Adams-Bashforth's step is exact for a velocity linear in t after
 * its first (Euler's: no sample before it), so the error is that step's,
 * u' dt^2 / 2, a quarter when dt halves; the method's drag (Euler at every
 * step) is off by u' T dt / 2, a half when dt halves, and at the coarser
 * step by ten times the stokes scheme's error. */
static void stokes_advection_is_second_order(void **state)
{
    (void)state;
    struct tu_field f = steady_filled;
    struct ms_export e;
    tu_make_export(&f, &e);
    size_t one = f.ns * f.nl;
    for (size_t c = 0; c < one; c++)
        e.velocity.a[one + c] = 3.0 * e.velocity.a[c]; /* frame 1 (t = 1 s) */
    struct ms_fields_options o = {.thickness_m = f.H, .interp = MS_INTERP_LINEAR,
                                  .frozen_linear_in_t = 1};
    ms_fields *fields;
    assert_int_equal(ms_fields_create(&e, &o, &fields), MS_OK);
    double u0 = tu_power_law(&f, 0.0), T = 0.01, x0 = 1e-3; /* u = u0 (1 + 2 t) */
    double exact = x0 + u0 * (T + T * T);
    double err[2][2]; /* [scheme][dt, dt / 2] */
    const char *schemes[2] = {"stokes", "method"};
    for (int s = 0; s < 2; s++)
        for (int h = 0; h < 2; h++) {
            struct ms_scene sc;
            tu_scene(&sc, &f);
            strcpy(sc.scheme, schemes[s]);
            sc.tracer = 1; /* advection alone (and no spring to keep stable) */
            sc.end_time_s = T;
            sc.time_step_s = h ? 5e-4 : 1e-3; /* 10 or 20 steps */
            ms_sim *sim;
            assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
            ms_sim_set_insertion(sim, 0);
            assert_int_equal(ms_sim_add_particle(sim, x0, 0.25e-3, 0.0), MS_OK);
            if (ms_sim_run(sim))
                fail_msg("%s", ms_error_message());
            struct ms_particle p;
            ms_sim_particle(sim, 0, &p);
            err[s][h] = fabs(p.x_m - exact);
            ms_sim_free(sim);
        }
    double dt = 1e-3;
    assert_near(err[1][0], u0 * T * dt, 0.01 * u0 * T * dt); /* u' = 2 u0 */
    assert_near(err[0][0], u0 * dt * dt, 0.01 * u0 * dt * dt);
    assert_near(err[0][0] / err[0][1], 4.0, 0.05);
    assert_near(err[1][0] / err[1][1], 2.0, 0.05);
    assert_true(err[0][0] < 0.11 * err[1][0]);
    ms_fields_free(fields);
}

/* The stokes scheme resolves overlaps in position: two beads placed 30 %
 * of d into each other on the mid-plane, and one pressed 40 % of d into the
 * end wall, are apart (below the 1 % tolerance) after the first step, and
 * the run reports that as its largest overlap. The sweeps over-relax: the
 * pair (on one layer, so the advection keeps its distance) is moved apart
 * by MS_STOKES_OVER_RELAXATION times its overlap in one sweep, to
 * d + (omega - 1) 0.3 d, and stays there. */
static void stokes_projects_overlaps_out(void **state)
{
    (void)state;
    struct tu_field f = steady_filled;
    struct ms_scene sc;
    ms_fields *fields = steady_case(&f, &sc);
    strcpy(sc.scheme, "stokes");
    sc.time_step_s = 1e-5;
    sc.end_time_s = 2e-5;
    ms_sim *sim;
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
    ms_sim_set_insertion(sim, 0);
    double d = sc.diameter_m, r = 0.5 * d;
    assert_int_equal(ms_sim_add_particle(sim, 4e-3, 0.25e-3, 0.0), MS_OK);
    assert_int_equal(ms_sim_add_particle(sim, 4e-3 + 0.7 * d, 0.25e-3, 0.0), MS_OK);
    assert_int_equal(ms_sim_add_particle(sim, f.L - r + 0.8 * r, 0.25e-3, 0.5e-3), MS_OK);
    if (ms_sim_run(sim))
        fail_msg("%s", ms_error_message());
    assert_int_equal(ms_sim_plan(sim)->steps, 2);
    struct ms_particle a, b, c;
    ms_sim_particle(sim, 0, &a);
    ms_sim_particle(sim, 1, &b);
    ms_sim_particle(sim, 2, &c);
    double dist = sqrt(pow(a.x_m - b.x_m, 2) + pow(a.y_m - b.y_m, 2) + pow(a.z_m - b.z_m, 2));
    assert_true(dist > d * (1.0 - MS_STOKES_OVERLAP_TOL));
    assert_true(MS_STOKES_OVER_RELAXATION > 1.0);
    assert_true(fabs(dist - d * (1.0 + (MS_STOKES_OVER_RELAXATION - 1.0) * 0.3)) < 1e-9 * d);
    assert_true(c.x_m <= f.L - r + 1e-15);
    struct ms_sim_counts n;
    assert_int_equal(ms_sim_counts(sim, &n), MS_OK);
    assert_true(n.max_overlap_ratio < MS_STOKES_OVERLAP_TOL);
    assert_true(n.max_wall_overlap_ratio == 0.0);
    assert_true(n.sweeps >= 2);
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* The overlap guard stays on in every run: two beads more than half a
 * diameter into each other stop the run, naming them, the time, the
 * position, the step and the stable step. */
static void overlap_guard_stops_the_run(void **state)
{
    (void)state;
    struct tu_field f = steady_filled;
    struct ms_scene sc;
    ms_fields *fields = steady_case(&f, &sc);
    sc.end_time_s = 0.001;
    ms_sim *sim;
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
    ms_sim_set_insertion(sim, 0);
    double d = sc.diameter_m;
    assert_int_equal(ms_sim_add_particle(sim, 4e-3, 0.25e-3, 0.0), MS_OK);
    assert_int_equal(ms_sim_add_particle(sim, 4e-3 + 0.4 * d, 0.25e-3, 0.0), MS_OK);
    assert_int_equal(ms_sim_run(sim), MS_ERR_RUN);
    assert_message_has("overlap 60 % of d (limit 50 %) at t = 0 s");
    assert_message_has("stable step sqrt(m/k)");
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* A gate exit whose mapped layer is full (four cavity beads a diameter
 * apart across the 0.5 mm strip leave no free spot on it) goes to the
 * nearest free layer within a diameter, without an overlap, instead of
 * waiting at x = 0 (where the beads behind it ran into it: 16-20 % of d at
 * 40 wt% in the validation campaign). */
static void gate_exit_beside_a_full_layer(void **state)
{
    (void)state;
    struct tu_field f = steady_filled;
    struct ms_scene sc;
    ms_fields *fields = steady_case(&f, &sc);
    sc.end_time_s = 0.05;
    ms_sim *sim;
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
    ms_sim_set_insertion(sim, 0);
    double zg = 0.1e-3, zc = 2.0 * zg, d = sc.diameter_m;
    assert_int_equal(ms_sim_add_particle(sim, -1e-7, 0.2e-3, zg), MS_OK);
    for (int b = 0; b < 4; b++)
        assert_int_equal(ms_sim_add_particle(sim, 1e-7, b * d, zc), MS_OK);
    assert_int_equal(ms_sim_step(sim), MS_OK);
    struct ms_particle p, q;
    ms_sim_particle(sim, 0, &p);
    assert_int_equal(p.state, MS_P_MELT);
    assert_true(fabs(p.z_m - zc) > 0.5 * d && fabs(p.z_m - zc) <= d + 1e-12);
    for (size_t b = 1; b < 5; b++) {
        ms_sim_particle(sim, b, &q);
        double dy = fabs(p.y_m - q.y_m);
        dy = fmin(dy, sc.strip_width_m - dy);
        double r2 = pow(p.x_m - q.x_m, 2) + dy * dy + pow(p.z_m - q.z_m, 2);
        assert_true(r2 >= d * d * (1.0 - 1e-9));
    }
    struct ms_sim_counts c;
    assert_int_equal(ms_sim_counts(sim, &c), MS_OK);
    assert_int_equal(c.exits_off_layer, 1);
    assert_int_equal(c.deferred_moves, 0);
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* The skin is the DEM's own: 0.3 d however narrow the strip, so a 250 um
 * bead in a 0.75 mm (3 d) strip does not rebuild its pair list every step;
 * a strip below 2 (d + skin) is refused by the plan. */
static void narrow_strip_keeps_skin(void **state)
{
    (void)state;
    struct tu_field f = steady_filled;
    struct ms_scene sc;
    ms_fields *fields = steady_case(&f, &sc);
    sc.diameter_m = 250e-6;
    sc.strip_width_m = 0.75e-3;
    sc.end_time_s = 0.02;
    struct ms_plan p;
    assert_int_equal(ms_dem_plan(&sc, fields, &p), MS_OK);
    assert_near(p.skin_m, 0.3 * 250e-6, 1e-18);
    ms_sim *sim;
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
    assert_int_equal(ms_sim_run(sim), MS_OK);
    struct ms_sim_counts c;
    assert_int_equal(ms_sim_counts(sim, &c), MS_OK);
    assert_true(c.steps > 50 && c.inserted > 20);
    assert_true(c.pair_rebuilds * 4 < c.steps);
    ms_sim_free(sim);
    sc.strip_width_m = 0.6e-3;
    assert_int_equal(ms_dem_plan(&sc, fields, &p), MS_ERR_INPUT);
    assert_message_has("strip_width_mm = 0.6 must be at least 2 (d + skin) = 0.65 mm");
    ms_fields_free(fields);
}

/* In a strip too narrow for three cells across (one cell spans it), a pair
 * is found once, not through both periodic neighbours. */
/* The cell of ms_dem_cell_axis_inv (a multiplication) is ms_dem_cell_axis's
 * (a division), also a few ulps either side of every cell boundary. */
static void cell_axis_inv_is_the_division(void **state)
{
    (void)state;
    const double lo = -1.7e-3, cs = 0.2137e-3, inv = 1.0 / cs;
    const size_t n = 57;
    for (size_t k = 0; k <= n + 1; k++) {
        double v = lo + (double)k * cs;
        for (int u = 0; u < 8; u++) {
            assert_int_equal(ms_dem_cell_axis_inv(v, lo, cs, inv, n), ms_dem_cell_axis(v, lo, cs, n));
            double w = -v;
            for (int s = 0; s < u; s++)
                w = nextafter(w, -INFINITY);
            assert_int_equal(ms_dem_cell_axis_inv(-w, lo, cs, inv, n),
                             ms_dem_cell_axis(-w, lo, cs, n));
            v = nextafter(v, INFINITY);
        }
    }
    uint64_t r = 88172645463325252u;
    for (int t = 0; t < 100000; t++) {
        r ^= r << 13, r ^= r >> 7, r ^= r << 17;
        double v = lo + ((double)(r >> 11) / 9007199254740992.0 * 1.2 - 0.1) * (double)n * cs;
        assert_int_equal(ms_dem_cell_axis_inv(v, lo, cs, inv, n), ms_dem_cell_axis(v, lo, cs, n));
    }
    assert_int_equal(ms_dem_cell_axis_inv(NAN, lo, cs, inv, n), 0);
    assert_int_equal(ms_dem_cell_axis_inv(INFINITY, lo, cs, inv, n), n - 1);
    assert_int_equal(ms_dem_cell_axis_inv(-INFINITY, lo, cs, inv, n), 0);
}

/* The rebuilt pair list holds exactly the pairs a brute-force O(n^2) search
 * finds (reference distance below r_i + r_j + skin, minimum image across
 * the strip, not both captured), each once, bead i's pairs in rising i;
 * the cell list is the one inserting beads 0 .. n - 1 one by one gives:
 * every bead in the cell of ms_dem_cell_axis, each cell's chain in
 * descending index. On a strip of one cell and of several. */
/* xorshift64's next number in [0, 1) (the tests' own dice). */
static double next_u01(uint64_t *r)
{
    *r ^= *r << 13;
    *r ^= *r >> 7;
    *r ^= *r << 17;
    return (double)(*r >> 11) / 9007199254740992.0;
}

/* A simulation of the steady filled channel on a strip `width` (m) wide,
 * its insertion off, for beads placed by hand (sort_every: [numerics]
 * sort_every); the scene *sc is the caller's, as the simulation borrows it. */
static ms_sim *hand_placed(struct ms_scene *sc, double width, unsigned sort_every,
                           ms_fields **fields)
{
    struct tu_field f = steady_filled;
    *fields = steady_case(&f, sc);
    sc->strip_width_m = width;
    sc->end_time_s = 0.01;
    sc->sort_every = sort_every;
    ms_sim *sim;
    if (ms_sim_create(sc, *fields, &sim))
        fail_msg("%s", ms_error_message());
    ms_sim_set_insertion(sim, 0);
    return sim;
}

/* [numerics] sort_every: a rebuild that sorts puts the bead arrays in the
 * order of the cell list (cells ascending), every bead's state moving with
 * it, its number (id) kept: ms_sim_particle(k) is bead k before and after,
 * the list of teleported beads follows; sort_every = 0 keeps the
 * insertion order, sort_every = 3 sorts at rebuilds 0, 3, 6, ... only. */
static void sorted_beads_keep_their_numbers(void **state)
{
    (void)state;
    const unsigned every[] = {1, 0, 3};
    for (size_t e = 0; e < sizeof every / sizeof every[0]; e++) {
        struct ms_scene sc;
        ms_fields *fields;
        ms_sim *sim = hand_placed(&sc, 1.0e-3, every[e], &fields);
        const struct ms_plan *p = ms_sim_plan(sim);
        uint64_t r = 0xD1B54A32D192ED03u + e;
        size_t nb = 800;
        double *want = malloc(3 * nb * sizeof *want);
        assert_non_null(want);
        for (size_t b = 0; b < nb; b++) {
            double x = 1.4e-3 - next_u01(&r) * 1.6e-3;
            double half = 0.5 * (x < 0 ? p->gate_thickness_m : p->thickness_m);
            double y = next_u01(&r) * sc.strip_width_m;
            double z = (2.0 * next_u01(&r) - 1.0) * half;
            assert_int_equal(ms_sim_add_particle(sim, x, y, z), MS_OK);
            sim->tears[b] = (uint32_t)(3 * b + 1);
            sim->held[b] = 0.5 * (double)b;
            want[3 * b] = x;
            want[3 * b + 1] = y;
            want[3 * b + 2] = z;
        }
        const int32_t jumped[] = {5, 100, 799};
        sim->njumped = 3;
        memcpy(sim->jumped, jumped, sizeof jumped);
        for (unsigned reb = 0; reb < 4; reb++) {
            assert_int_equal(ms_dem_pairs_rebuild(sim), MS_OK);
            int sorted = every[e] && reb % every[e] == 0;
            size_t in_order = 0, ascending = 0;
            for (size_t k = 0; k < nb; k++) {
                struct ms_particle q;
                ms_sim_particle(sim, k, &q);
                assert_true(q.x_m == want[3 * k] && q.y_m == want[3 * k + 1] &&
                            q.z_m == want[3 * k + 2]);
                assert_int_equal(q.tears, 3 * k + 1);
                size_t i = sim->at[k];
                assert_int_equal(sim->id[i], k);
                assert_true(sim->held[i] == 0.5 * (double)k);
                in_order += (size_t)(sim->id[k] == k);
                ascending += (size_t)(k == 0 || sim->cell[k - 1] <= sim->cell[k]);
            }
            if (every[e] == 0) { /* never sorted: the insertion order, not the cells' */
                assert_int_equal(in_order, nb);
                assert_true(ascending < nb);
            }
            if (sorted) {
                assert_int_equal(ascending, nb); /* the arrays in cell order */
                assert_true(in_order < nb);
            }
            for (size_t t = 0; t < 3; t++)
                assert_int_equal(sim->id[sim->jumped[t]], jumped[t]);
            /* between sorts (sort_every 3, rebuilds 1 and 2) the order is
             * the last sort's: still ascending in cells where nothing moved */
            if (every[e] == 3 && reb > 0)
                assert_int_equal(ascending, nb);
            /* the pairs are those of the arrays' order, as ever */
            for (size_t q = 0; q < sim->npairs; q++)
                assert_true(sim->pa[q] >= 0 && (size_t)sim->pa[q] < nb && sim->pb[q] >= 0 &&
                            (size_t)sim->pb[q] < nb);
        }
        free(want);
        ms_sim_free(sim);
        ms_fields_free(fields);
    }
}

/* nb beads at random places in the gate of sim (its scene *sc). */
static void add_gate_beads(ms_sim *sim, const struct ms_scene *sc, size_t nb, uint64_t *r)
{
    const struct ms_plan *p = ms_sim_plan(sim);
    for (size_t b = 0; b < nb; b++) {
        double x = -p->gate_length_m * next_u01(r);
        double y = next_u01(r) * sc->strip_width_m;
        double z = (2.0 * next_u01(r) - 1.0) * (0.5 * p->gate_thickness_m - p->radius_m);
        assert_int_equal(ms_sim_add_particle(sim, x, y, z), MS_OK);
    }
}

/* The gate's pair search by strips along y lists the pairs of the scan
 * over the whole sorted list, in its order (ms_dem_gate_pairs), on strips
 * of one, three and many strips' width, beads across the periodic edge. */
static void gate_pairs_by_strips_are_the_whole_scan(void **state)
{
    (void)state;
    const double widths[] = {0.5e-3, 1.2e-3, 6.0e-3};
    for (size_t w = 0; w < sizeof widths / sizeof widths[0]; w++) {
        struct ms_scene sc;
        ms_fields *fields;
        ms_sim *sim = hand_placed(&sc, widths[w], MS_DEFAULT_SORT_EVERY, &fields);
        uint64_t r = 0xA0761D6478BD642Fu + w;
        size_t nb = (size_t)(2500.0 * widths[w] / 1e-3) + 100;
        add_gate_beads(sim, &sc, nb, &r);
        /* sorted by x (then index), as ms_dem_gate_list sorts them */
        int32_t *order = malloc(nb * sizeof *order);
        assert_non_null(order);
        for (size_t b = 0; b < nb; b++)
            order[b] = (int32_t)b;
        for (size_t a = 1; a < nb; a++) /* insertion sort: the test's own */
            for (size_t b = a; b > 0 && (sim->x[order[b - 1]] > sim->x[order[b]] ||
                                         (sim->x[order[b - 1]] == sim->x[order[b]] &&
                                          order[b - 1] > order[b]));
                 b--) {
                int32_t t = order[b];
                order[b] = order[b - 1];
                order[b - 1] = t;
            }
        double factor = 1.5; /* the reach, in contact distances */
        size_t n_whole = 0, n_strips = 0;
        assert_true(ms_dem_gate_pairs(sim, order, nb, factor, &n_whole, 0));
        int32_t *whole = malloc(2 * n_whole * sizeof *whole + 1);
        assert_non_null(whole);
        memcpy(whole, sim->gate_pairs, 2 * n_whole * sizeof *whole);
        assert_true(ms_dem_gate_pairs(sim, order, nb, factor, &n_strips, 1));
        assert_true(n_whole > nb / 2); /* pairs to compare */
        assert_int_equal(n_strips, n_whole);
        assert_memory_equal(sim->gate_pairs, whole, 2 * n_whole * sizeof *whole);
        free(whole);
        free(order);
        ms_sim_free(sim);
        ms_fields_free(fields);
    }
}

/* A gate list made for e substeps (ms_dem_gate_list) holds every pair the
 * list of a later one of them would: gate beads sheared past each other by
 * plan.step_relative_motion of their distance a substep (the most the
 * substeps allow) for e - 1 substeps, every pair within 1.5 contact
 * distances then is in it; a list for one substep misses some. It is made
 * again (ms_dem_gate_list_holds) when the sweeps moved two beads together
 * by more than its allowance, or a bead it does not hold is back in the
 * gate. */
static void gate_list_holds_its_substeps_pairs(void **state)
{
    (void)state;
    struct ms_scene sc;
    ms_fields *fields;
    ms_sim *sim = hand_placed(&sc, 1.2e-3, MS_DEFAULT_SORT_EVERY, &fields);
    sim->plan.step_relative_motion = 0.0625; /* 40 wt%'s collision bound; life 3 */
    unsigned e = ms_dem_gate_list_life(sim);
    assert_int_equal(e, 3);
    uint64_t r = 0x9E3779B97F4A7C15u;
    size_t nb = 3000;
    add_gate_beads(sim, &sc, nb, &r);
    double *x0 = malloc(nb * sizeof *x0);
    assert_non_null(x0);
    for (size_t b = 0; b < nb; b++)
        x0[b] = sim->x[b];
    const unsigned made_for[2] = {e, 1};
    for (int m = 0; m < 2; m++) {
        for (size_t b = 0; b < nb; b++) {
            sim->x[b] = x0[b];
            sim->gate_beads[b] = (int32_t)b;
        }
        assert_int_equal(ms_dem_gate_list(sim, nb, nb, made_for[m]), MS_OK);
        assert_true(ms_dem_gate_list_holds(sim, nb));
        size_t np = sim->ngate_pairs;
        int32_t *pairs = malloc(2 * np * sizeof *pairs + 1);
        assert_non_null(pairs);
        memcpy(pairs, sim->gate_pairs, 2 * np * sizeof *pairs);
        /* e - 1 substeps of shear: x moved by (e - 1) rel z */
        double shear = (double)(e - 1) * sim->plan.step_relative_motion;
        for (size_t b = 0; b < nb; b++)
            sim->x[b] = x0[b] + shear * sim->z[b];
        size_t missed = 0, near = 0;
        for (size_t i = 0; i < nb; i++)
            for (size_t j = i + 1; j < nb; j++) {
                double ex = sim->x[i] - sim->x[j], ez = sim->z[i] - sim->z[j];
                double ey = ms_dem_wrap_dy(sim->y[i] - sim->y[j], sim->plan.strip_width_m);
                double lim = 1.5 * (sim->rad[i] + sim->rad[j]);
                if (ex * ex + ey * ey + ez * ez >= lim * lim)
                    continue;
                near++;
                int found = 0;
                for (size_t k = 0; k < np && !found; k++)
                    found = (pairs[2 * k] == (int32_t)i && pairs[2 * k + 1] == (int32_t)j) ||
                            (pairs[2 * k] == (int32_t)j && pairs[2 * k + 1] == (int32_t)i);
                missed += !found;
            }
        assert_true(near > nb / 2); /* pairs to look for */
        if (made_for[m] == e)
            assert_int_equal(missed, 0);
        else
            assert_true(missed > 0);
        free(pairs);
    }
    /* pushed together by more than the allowance: made again */
    double d = sim->plan.diameter_m;
    sim->gate_push[sim->gate_beads[7]] = 0.1 * d;
    assert_true(ms_dem_gate_list_holds(sim, nb));
    sim->gate_push[sim->gate_beads[7]] = 0.2 * d;
    assert_false(ms_dem_gate_list_holds(sim, nb));
    /* a bead the list does not hold (out of the gate when it was made) */
    assert_int_equal(ms_dem_gate_list(sim, nb - 1, nb, e), MS_OK);
    assert_true(ms_dem_gate_list_holds(sim, nb - 1));
    assert_false(ms_dem_gate_list_holds(sim, nb));
    /* the sweeps count what they move: bead 1 put half a diameter from
     * bead 0, the two alone in the list, pushed apart over-relaxed, to
     * d + (omega - 1) 0.5 d, and each counted by at least its own move;
     * the list then no longer holds */
    sim->x[0] = -0.5 * ms_sim_plan(sim)->gate_length_m;
    sim->x[1] = sim->x[0] - 0.5 * d;
    sim->y[1] = sim->y[0];
    sim->z[1] = sim->z[0];
    double xb[2] = {sim->x[0], sim->x[1]};
    sim->gate_beads[0] = 0;
    sim->gate_beads[1] = 1;
    assert_int_equal(ms_dem_gate_list(sim, 2, 2, 1), MS_OK);
    assert_int_equal(sim->ngate_pairs, 1);
    ms_dem_project_gate(sim, 2);
    double gap = fabs(sim->x[0] - sim->x[1]);
    assert_true(fabs(gap - d * (1.0 + (MS_STOKES_OVER_RELAXATION - 1.0) * 0.5)) < 1e-9 * d);
    assert_true(sim->gate_push[0] >= fabs(sim->x[0] - xb[0]));
    assert_true(sim->gate_push[1] >= fabs(sim->x[1] - xb[1]));
    assert_false(ms_dem_gate_list_holds(sim, 2));
    free(x0);
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* The rebuild against the brute-force search (the comment above
 * next_u01), on one thread and on two (beads above
 * MS_DEM_SPLIT_MIN_BEADS, so that the cell sort's passes split: each
 * share's counts, starts, placing and chains); the sort's counts zero
 * again after it. */
static void rebuild_finds_the_brute_force_pairs(void **state)
{
    (void)state;
    const double widths[] = {0.35e-3, 1.0e-3, 1.3e-3};
    for (size_t run = 0; run < 2 * sizeof widths / sizeof widths[0]; run++) {
        size_t w = run % 3;
        unsigned threads = run < 3 ? 1 : 2;
        struct ms_scene sc;
        ms_fields *fields;
        ms_sim *sim = hand_placed(&sc, widths[w], threads == 1 ? MS_DEFAULT_SORT_EVERY : 1,
                                  &fields);
        assert_int_equal(ms_sim_set_workers(sim, threads), MS_OK);
        assert_true(w == 0 ? sim->ncy == 1 : sim->ncy >= 3);
        const struct ms_plan *p = ms_sim_plan(sim);
        uint64_t r = 0x9E3779B97F4A7C15u + w;
        size_t nb = threads == 1 ? 1500 : 2 * MS_DEM_SPLIT_MIN_BEADS;
        for (size_t b = 0; b < nb; b++) {
            /* dense, across the gate exit and both periodic edges */
            double x = -0.3e-3 + next_u01(&r) * 1.6e-3;
            double half = 0.5 * (x < 0 ? p->gate_thickness_m : p->thickness_m);
            double y = next_u01(&r) * sc.strip_width_m;
            double z = (2.0 * next_u01(&r) - 1.0) * half;
            assert_int_equal(ms_sim_add_particle(sim, x, y, z), MS_OK);
            if (next_u01(&r) < 0.3)
                sim->state[b] = MS_P_FROZEN;
        }
        /* positions off the references, as after a step */
        for (size_t i = 0; i < nb; i += 7)
            sim->x[i] += 0.01e-3;
        assert_int_equal(ms_dem_pairs_rebuild(sim), MS_OK);
        size_t n = sim->n, found = 0;
        unsigned char *seen = calloc(n * n, 1);
        assert_non_null(seen);
        for (size_t p2 = 0; p2 < sim->npairs; p2++) {
            size_t i = (size_t)sim->pa[p2], j = (size_t)sim->pb[p2];
            assert_true(i < n && j < n && i != j);
            if (p2 > 0)
                assert_true((size_t)sim->pa[p2 - 1] <= i);
            assert_int_equal(sim->ga[p2], sim->gen[i]);
            assert_int_equal(sim->gb[p2], sim->gen[j]);
            size_t a = i < j ? i : j, b = i < j ? j : i;
            assert_int_equal(seen[a * n + b], 0); /* once */
            seen[a * n + b] = 1;
        }
        for (size_t i = 0; i < n; i++) {
            assert_true(sim->x0[i] == sim->x[i] && sim->moved[i] == 0);
            for (size_t j = i + 1; j < n; j++) {
                double ex = sim->x0[i] - sim->x0[j], ez = sim->z0[i] - sim->z0[j];
                double ey = ms_dem_wrap_dy(sim->y0[i] - sim->y0[j], sim->plan.strip_width_m);
                double lim = sim->rad[i] + sim->rad[j] + sim->plan.skin_m;
                int want = ex * ex + ey * ey + ez * ez < lim * lim &&
                           !(sim->state[i] == MS_P_FROZEN && sim->state[j] == MS_P_FROZEN);
                assert_int_equal(seen[i * n + j], want);
                found += (size_t)want;
            }
        }
        assert_int_equal(found, sim->npairs);
        assert_true(found > 2 * n); /* a dense test */
        /* the cell list */
        double xlo = -p->gate_length_m, zlo = -0.5 * p->thickness_m;
        size_t ncell = sim->ncx * sim->ncy * sim->ncz, listed = 0;
        for (size_t i = 0; i < n; i++) {
            size_t cx = ms_dem_cell_axis(sim->x0[i], xlo, sim->csx, sim->ncx);
            size_t cy = ms_dem_cell_axis(sim->y0[i], 0.0, sim->csy, sim->ncy);
            size_t cz = ms_dem_cell_axis(sim->z0[i], zlo, sim->csz, sim->ncz);
            assert_int_equal(sim->cell[i], (cx * sim->ncy + cy) * sim->ncz + cz);
        }
        for (size_t c = 0; c < ncell; c++) {
            if (sim->stamp[c] != sim->epoch)
                continue;
            int32_t prev = INT32_MAX;
            for (int32_t j = sim->head[c]; j >= 0; j = sim->next[j]) {
                assert_true(j < prev);
                assert_int_equal(sim->cell[j], c);
                prev = j;
                listed++;
            }
        }
        assert_int_equal(listed, n);
        assert_true(threads == 1 || ms_dem_split_threads(sim) == 2);
        for (size_t c = 0; c < ncell; c++) /* zero between rebuilds */
            assert_true(sim->cell_count[c] == 0 &&
                        (threads == 1 || sim->share_count[1][c] == 0));
        free(seen);
        ms_sim_free(sim);
        ms_fields_free(fields);
    }
}

static void one_cell_strip_counts_pairs_once(void **state)
{
    (void)state;
    struct tu_field f = steady_filled;
    struct ms_scene sc;
    ms_fields *fields = steady_case(&f, &sc);
    sc.strip_width_m = 0.35e-3; /* 2.15 (d + skin): one cell across */
    sc.end_time_s = 0.01;
    sc.freezing = 0;
    ms_sim *sim;
    if (ms_sim_create(&sc, fields, &sim))
        fail_msg("%s", ms_error_message());
    ms_sim_set_insertion(sim, 0);
    /* overlapping by 10 % of d across the periodic boundary */
    assert_int_equal(ms_sim_add_particle(sim, 5e-3, 0.01e-3, 0.1e-3), MS_OK);
    assert_int_equal(ms_sim_add_particle(sim, 5e-3, 0.35e-3 - 0.1025e-3, 0.1e-3), MS_OK);
    assert_int_equal(ms_sim_step(sim), MS_OK);
    struct ms_sim_counts c;
    assert_int_equal(ms_sim_counts(sim, &c), MS_OK);
    assert_near(c.contacts_per_particle, 1.0, 0);
    struct ms_particle a, b;
    ms_sim_particle(sim, 0, &a);
    ms_sim_particle(sim, 1, &b);
    /* pushed apart across the boundary: a to +y, b to -y (F = k delta) */
    assert_true(a.vy_m_s > 0 && b.vy_m_s < 0);
    assert_near(a.vy_m_s, -b.vy_m_s, 1e-12 * fabs(a.vy_m_s));
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* Rate capture: a bead touching the frozen surface is captured when the
 * front advances faster than the flow rolls it out (ds/dt > c gamma_w r),
 * after the front has gained theta r on it, and not when it is slower;
 * the capture time converges as the step is halved. Under the stokes
 * scheme: the steps here (up to 1e-4 s) are far above the method's
 * stable step for this bead, and the rule is the same under both. */
static double rate_capture_time(double t_ramp, double dt, double *roll_m_s)
{
    /* melt over the whole gap, a frozen layer growing from 0 to 0.2 */
    struct tu_field f = {.L = 0.02, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .f0 = 0.0, .ff = 0.2,
                         .ns = 11, .nl = 41, .nf = 2, .t_end = t_ramp, .filled = 1,
                         .with_frozen = 1, .ramp = 1};
    ms_fields *fields = tu_make_fields(&f, MS_INTERP_LINEAR);
    struct ms_scene sc;
    tu_scene(&sc, &f);
    sc.end_time_s = t_ramp;
    sc.time_step_s = dt;
    strcpy(sc.scheme, "stokes");
    strcpy(sc.capture, "wall"); /* the race of rates */
    ms_sim *sim;
    if (ms_sim_create(&sc, fields, &sim))
        fail_msg("%s", ms_error_message());
    ms_sim_set_insertion(sim, 0);
    double r = 62.5e-6;
    assert_int_equal(ms_sim_add_particle(sim, 5e-3, 0.25e-3, 1e-3 - r), MS_OK);
    /* the roll-out speed at mid-ramp, from the field itself */
    ms_fields_accel *a = ms_fields_accel_create();
    double g;
    assert_int_equal(ms_fields_shear_rate(fields, a, 0.5 * t_ramp, 5e-3, 1e-3 - 0.1e-3, &g),
                     MS_OK);
    *roll_m_s = sc.rollout_c * g * r;
    ms_fields_accel_free(a);
    struct ms_particle p;
    double t_cap = -1;
    while (!ms_sim_done(sim) && t_cap < 0) {
        assert_int_equal(ms_sim_step(sim), MS_OK);
        ms_sim_particle(sim, 0, &p);
        if (p.state == MS_P_FROZEN)
            t_cap = ms_sim_time_s(sim);
    }
    ms_sim_free(sim);
    ms_fields_free(fields);
    return t_cap;
}

/* One bead at the mold wall under a frozen layer growing from 0 to 0.2 of
 * the thickness over t_ramp (stokes), under `capture` with the balance's
 * front resistance hold_c: the capture time (-1: never), and the bead at
 * the end. */
static double skin_single_bead(const char *capture, double hold_c, double t_ramp, int steps,
                               struct ms_particle *end)
{
    struct tu_field f = {.L = 0.02, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .f0 = 0.0, .ff = 0.2,
                         .ns = 11, .nl = 41, .nf = 2, .t_end = t_ramp, .filled = 1,
                         .with_frozen = 1, .ramp = 1};
    ms_fields *fields = tu_make_fields(&f, MS_INTERP_LINEAR);
    struct ms_scene sc;
    tu_scene(&sc, &f);
    sc.end_time_s = t_ramp;
    sc.time_step_s = t_ramp / steps;
    strcpy(sc.scheme, "stokes");
    strcpy(sc.capture, capture);
    sc.tearout_hold_c = hold_c;
    ms_sim *sim;
    if (ms_sim_create(&sc, fields, &sim))
        fail_msg("%s", ms_error_message());
    ms_sim_set_insertion(sim, 0);
    assert_int_equal(ms_sim_add_particle(sim, 5e-3, 0.25e-3, 1e-3 - 62.5e-6), MS_OK);
    double t_cap = -1;
    while (!ms_sim_done(sim)) {
        assert_int_equal(ms_sim_step(sim), MS_OK);
        ms_sim_particle(sim, 0, end);
        if (end->state == MS_P_FROZEN && t_cap < 0)
            t_cap = ms_sim_time_s(sim);
    }
    ms_sim_free(sim);
    ms_fields_free(fields);
    return t_cap;
}

/* The frozen surface is no wall: under engulf and balance a bead at the
 * mold wall is embedded as the layer grows past it. The balance's limits:
 * a front far more viscous than the melt (C_h = 1e6) holds it as engulf
 * does, at the same time within a step; a front as fluid as nothing
 * (C_h = 1e-6) lets the flow roll it out, and it rides at the surface
 * (within the surface band) where the wall reading's bead is held, moved
 * along the flow by the roll, the same for a step 4 times finer. The wall
 * reading never embeds it. The front's
 * speed decides too: the same fluid front 40 times faster outruns the
 * roll and captures. */
static void balance_single_bead(void **state)
{
    (void)state;
    double r = 62.5e-6, t_ramp = 0.5; /* s grows 0.2 mm in 0.5 s: 0.4 mm/s */
    struct ms_particle pe, pb, pw, pf;
    double t_engulf = skin_single_bead("engulf", 1.0, t_ramp, 800, &pe);
    /* engulf: captured once e = s >= theta r: at s = r, t = r / (ds/dt) */
    assert_true(t_engulf > 0);
    assert_near(t_engulf, r / (0.2e-3 / t_ramp), 2 * t_ramp / 800 + 1e-12);
    double t_stiff = skin_single_bead("balance", 1e6, t_ramp, 800, &pb);
    assert_near(t_stiff, t_engulf, 1.5 * t_ramp / 800);
    /* a fluid front: rolled out, riding at the surface at the end */
    assert_true(skin_single_bead("balance", 1e-6, t_ramp, 800, &pf) < 0);
    assert_int_equal(pf.state, MS_P_MELT);
    double surface = 1e-3 - 0.2e-3;
    assert_true(fabs(pf.z_m) + r > surface);                         /* touching */
    assert_true(fabs(pf.z_m) + r - surface < MS_SKIN_SURFACE_BAND * r); /* at the surface */
    /* the wall reading: never inside, the same place across */
    assert_true(skin_single_bead("wall", 1.0, t_ramp, 800, &pw) < 0);
    assert_true(fabs(pw.z_m) + r - surface < 1e-3 * r);
    /* the fluid front's limit is the wall's: the same place across */
    assert_near(pf.z_m, pw.z_m, 0.02 * r);
    /* the roll, not the melt, carries it along the flow while it touches,
     * and how far does not depend on the step: 4 times finer moves it by
     * 0.2 % of its travel (the explicit roll's move grew as dt^-1/2) */
    struct ms_particle fine;
    assert_true(skin_single_bead("balance", 1e-6, t_ramp, 3200, &fine) < 0);
    assert_near(fine.x_m, pf.x_m, 0.005 * (pf.x_m - 5e-3));
    assert_near(fine.z_m, pf.z_m, 0.02 * r);
    /* the fluid front 40 times faster outruns the roll: captured */
    assert_true(skin_single_bead("balance", 1e-6, t_ramp / 40, 800, &pf) > 0);
}

/* A bead half a radius into a steady frozen layer (no front speed): the
 * balance's roll returns it to the surface, counted as one tear-out, and
 * moves it along the flow (+x) beyond the engulfed bead, which the melt at
 * its centre alone carries; the engulf reading keeps its embedding (nothing
 * moves it). */
static void balance_tears_out_a_standing_bead(void **state)
{
    (void)state;
    struct tu_field f = {.L = 0.02, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .f0 = 0.1, .ns = 11,
                         .nl = 21, .nf = 2, .t_end = 1.0, .filled = 1, .with_frozen = 1};
    ms_fields *fields = tu_make_fields(&f, MS_INTERP_LINEAR);
    double r = 62.5e-6, s = 0.1e-3, surface = 1e-3 - s, x_rolled = 0.0;
    for (int k = 0; k < 2; k++) {
        struct ms_scene sc;
        tu_scene(&sc, &f);
        sc.end_time_s = 0.2;
        strcpy(sc.scheme, "stokes");
        strcpy(sc.capture, k ? "engulf" : "balance");
        ms_sim *sim;
        assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
        ms_sim_set_insertion(sim, 0);
        assert_int_equal(ms_sim_add_particle(sim, 5e-3, 0.25e-3, surface - 0.5 * r), MS_OK);
        assert_int_equal(ms_sim_run(sim), MS_OK);
        struct ms_particle p;
        ms_sim_particle(sim, 0, &p);
        struct ms_sim_skin sk;
        assert_int_equal(ms_sim_skin(sim, &sk), MS_OK);
        assert_int_equal(p.state, MS_P_MELT);
        if (k == 0) {
            assert_true(fabs(p.z_m) + r - surface < 0.01 * r); /* back at the surface */
            assert_int_equal(p.tears, 1);
            assert_int_equal(sk.tears, 1);
            assert_int_equal(sk.at_surface, 1);
            x_rolled = p.x_m;
        } else {
            assert_near(fabs(p.z_m) + r - surface, 0.5 * r, 1e-12);
            assert_true(x_rolled > p.x_m + 10 * r);
            assert_int_equal(p.tears, 0);
            assert_int_equal(sk.at_surface, 0);
        }
        assert_int_equal(sk.inside, 0);
        /* the nominal content's beads in the surface band: n0 x 2 sides x
         * 0.2 r x strip x length */
        struct ms_plan pl = *ms_sim_plan(sim);
        double n0 = pl.volume_fraction / pl.particle_volume_m3;
        assert_near(sk.expected_at_surface,
                    n0 * 2 * 0.2 * r * pl.strip_width_m * pl.length_m, 1e-9 * sk.expected_at_surface);
        assert_near(sk.expected_inside, n0 * 2 * (s - r) * pl.strip_width_m * pl.length_m,
                    1e-9 * sk.expected_inside);
        ms_sim_free(sim);
    }
    ms_fields_free(fields);
}

/* theta(gamma_w) from the moment balance: theta_max at and above the
 * reference shear rate, falling below it; a bead embedded half a radius in
 * a steady frozen layer is held (depth rule) only where the shear rate at
 * the frozen surface is well below the reference. */
static void theta_falls_at_low_shear(void **state)
{
    (void)state;
    assert_near(ms_theta_of_shear(1.0, 50.0, 0.0), 1.0, 0); /* off: fixed */
    assert_near(ms_theta_of_shear(1.0, 50.0, 50.0), 1.0, 1e-15);
    assert_near(ms_theta_of_shear(1.0, 500.0, 50.0), 1.0, 0);
    assert_near(ms_theta_of_shear(1.0, 0.0, 50.0), 0.0, 1e-15);
    /* (a / r)^3 = (theta (2 - theta))^(3/2) equals gamma_w / gamma_theta */
    double th = ms_theta_of_shear(1.0, 5.0, 50.0);
    assert_near(pow(th * (2.0 - th), 1.5), 0.1, 1e-12);
    for (double g = 1.0; g < 50.0; g *= 1.5)
        assert_true(ms_theta_of_shear(1.0, g, 50.0) < ms_theta_of_shear(1.0, 1.5 * g, 50.0));

    struct tu_field f = steady_filled;
    f.f0 = 0.2;
    f.with_frozen = 1;
    double r = 62.5e-6, s = 0.2e-3, zs = 1e-3 - s;
    ms_fields *fields = tu_make_fields(&f, MS_INTERP_LINEAR);
    ms_fields_accel *a = ms_fields_accel_create();
    double gw;
    /* on the melt side, as the DEM reads it (zs is a layer node here) */
    assert_int_equal(ms_fields_shear_rate(fields, a, 0.01, 5e-3, zs - 1e-9, &gw), MS_OK);
    ms_fields_accel_free(a);
    assert_true(gw > 0);
    /* gamma_theta: off; 10 gamma_w (theta = 0.11: held); gamma_w / 2 (theta = 1) */
    const double ref[3] = {0.0, 10.0 * gw, 0.5 * gw};
    const int held[3] = {0, 1, 0};
    for (int c = 0; c < 3; c++) {
        struct ms_scene sc;
        tu_scene(&sc, &f);
        strcpy(sc.capture, "depth");
        sc.theta_shear_rate_1_s = ref[c];
        sc.end_time_s = 0.01;
        ms_sim *sim;
        assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
        ms_sim_set_insertion(sim, 0);
        assert_int_equal(ms_sim_add_particle(sim, 5e-3, 0.25e-3, zs - 0.5 * r), MS_OK);
        for (int k = 0; k < 20; k++)
            assert_int_equal(ms_sim_step(sim), MS_OK);
        struct ms_particle p;
        ms_sim_particle(sim, 0, &p);
        assert_int_equal(p.state, held[c] ? MS_P_FROZEN : MS_P_MELT);
        ms_sim_free(sim);
    }
    ms_fields_free(fields);
}

static void rate_capture_race(void **state)
{
    (void)state;
    double roll, s_final = 0.2 * 1e-3; /* f0 H / 2 at the end of the ramp */
    (void)rate_capture_time(1.0, 1e-4, &roll);
    assert_true(roll > 0);
    /* front 5x faster than the roll-out: captured, after about
     * theta r / (ds/dt - roll) */
    double t_fast = s_final / (5.0 * roll);
    double t1 = rate_capture_time(t_fast, t_fast / 400, &roll);
    double t2 = rate_capture_time(t_fast, t_fast / 800, &roll);
    assert_true(t1 > 0 && t2 > 0);
    double sdot = s_final / t_fast;
    double expect = 62.5e-6 / (sdot - roll);
    assert_true(fabs(t1 - expect) < 0.25 * expect);
    assert_true(fabs(t1 - t2) < 0.02 * t2); /* halved step, same capture */
    /* front 5x slower: torn out, never captured */
    double t_slow = s_final / (0.2 * roll);
    assert_true(rate_capture_time(t_slow, t_slow / 400, &roll) < 0);
}

/* The stokes scheme's step is the smallest of its bounds at the cavity's
 * largest shear rate: neighbours move relative_step d past each other, a
 * bead meets meetings_per_step new neighbours while it touches another,
 * (8/pi) phi_v^2 gamma, and (off by default) collisions_per_step new
 * neighbours, Smoluchowski's (8/pi) phi_v gamma. Dilute and at 25 wt% the
 * first sets it; at 40 wt% the second; the third where it is set; with
 * the bounds off, the first alone. The plan reports the three numbers of
 * the step it took. */
static void stokes_step_bounds_new_neighbours(void **state)
{
    (void)state;
    struct tu_field f;
    struct ms_scene sc;
    ms_fields *fields = channel_case(&f, &sc, 0);
    strcpy(sc.scheme, "stokes");
    const double c3 = MS_DEFAULT_MEETINGS_PER_STEP;
    assert_true(c3 == 0.01);
    assert_true(sc.relative_step == 0.2 && sc.collisions_per_step == 0.0 &&
                sc.meetings_per_step == c3);
    struct ms_plan p;
    /* 5 wt%: phi_v ~ 0.015, (8/pi) phi 0.2 ~ 0.008 new neighbours */
    sc.weight_fraction = 0.05;
    assert_int_equal(ms_dem_plan(&sc, fields, &p), MS_OK);
    double g = p.cavity_shear_rate_1_s;
    assert_true(fabs(p.time_step_s * g - 0.2) < 1e-12);
    assert_true(fabs(p.step_relative_motion - 0.2) < 1e-12);
    assert_true(fabs(p.step_collisions - 8.0 / M_PI * p.volume_fraction * 0.2) < 1e-12);
    assert_true(fabs(p.step_meetings - p.step_collisions * p.volume_fraction) < 1e-15);
    assert_true(p.step_meetings < c3);
    /* 25 wt%: meetings of three still below the bound at 0.2 (phi_v 0.086
     * with the bundled densities), though new neighbours are past the old
     * bound's 0.025 */
    sc.weight_fraction = 0.25;
    assert_int_equal(ms_dem_plan(&sc, fields, &p), MS_OK);
    assert_true(fabs(p.time_step_s * g - 0.2) < 1e-12);
    assert_true(p.step_meetings < c3 && p.step_collisions > 0.025);
    /* 40 wt%: the bound on meetings of three, f = c3 pi / (8 phi_v^2),
     * 0.155 */
    sc.weight_fraction = 0.40;
    assert_int_equal(ms_dem_plan(&sc, fields, &p), MS_OK);
    double phi = p.volume_fraction, fm = c3 * M_PI / (8.0 * phi * phi);
    assert_true(fm > 0.15 && fm < 0.16);
    assert_true(fabs(p.time_step_s - fm / g) < 1e-12 * p.time_step_s);
    assert_true(fabs(p.step_meetings - c3) < 1e-12);
    unsigned long steps_bound = p.steps;
    /* the collision bound where it is the smaller, f = c pi / (8 phi_v) */
    sc.collisions_per_step = 0.02;
    assert_int_equal(ms_dem_plan(&sc, fields, &p), MS_OK);
    double fc = 0.02 * M_PI / (8.0 * phi);
    assert_true(fc < fm);
    assert_true(fabs(p.time_step_s - fc / g) < 1e-12 * p.time_step_s);
    assert_true(fabs(p.step_collisions - 0.02) < 1e-12);
    /* ... both off: relative_step alone, about 1.3x fewer steps */
    sc.collisions_per_step = 0.0;
    sc.meetings_per_step = 0.0;
    assert_int_equal(ms_dem_plan(&sc, fields, &p), MS_OK);
    assert_true(fabs(p.time_step_s * g - 0.2) < 1e-12);
    assert_true(steps_bound * 10 > 12 * p.steps);
    /* the method's step is its own (Eq. 2); the plan still says what it is */
    strcpy(sc.scheme, "method");
    sc.meetings_per_step = c3;
    assert_int_equal(ms_dem_plan(&sc, fields, &p), MS_OK);
    assert_true(fabs(p.time_step_s - ms_time_step_rule(p.particle_mass_kg, p.stiffness_N_m)) <
                1e-12 * p.time_step_s);
    assert_true(fabs(p.step_relative_motion - p.time_step_s * g) < 1e-12);
    ms_fields_free(fields);
}

/* The stokes scheme's step comes from the cavity's largest shear rate; the
 * gate, whose profile is the inlet's stretched by the gate ratio (slope
 * ratio^2 times the inlet's), takes ceil(gate / cavity) substeps, so that
 * its beads too move past each other by at most relative_step d per
 * substep. After steps with a full gate, no two gate beads overlap by more
 * than the sweeps leave, and a bead that no other touches has moved by its
 * layer's velocity times the whole step. */
static void stokes_gate_takes_substeps(void **state)
{
    (void)state;
    struct tu_field f;
    struct ms_scene sc;
    ms_fields *fields = channel_case(&f, &sc, 0);
    strcpy(sc.scheme, "stokes");
    struct ms_plan p;
    assert_int_equal(ms_dem_plan(&sc, fields, &p), MS_OK);
    assert_true(p.gate_shear_rate_1_s > 1.5 * p.cavity_shear_rate_1_s);
    assert_true(p.max_shear_rate_1_s == p.gate_shear_rate_1_s);
    assert_true(fabs(p.time_step_s - p.step_relative_motion / p.cavity_shear_rate_1_s) <
                1e-12 * p.time_step_s);
    assert_true(p.step_relative_motion <= sc.relative_step * (1 + 1e-12));
    unsigned m = p.gate_substeps;
    assert_int_equal(m, (unsigned)ceil(p.gate_shear_rate_1_s / p.cavity_shear_rate_1_s - 1e-9));
    assert_true(m >= 2);
    assert_true(p.time_step_s * p.gate_shear_rate_1_s / m <= sc.relative_step * (1 + 1e-12));
    /* the method's scheme has none */
    strcpy(sc.scheme, "method");
    struct ms_plan pm;
    assert_int_equal(ms_dem_plan(&sc, fields, &pm), MS_OK);
    assert_int_equal(pm.gate_substeps, 1);
    /* a gate so thin that its shear is beyond the substeps' bound: refused
     * by the plan, with the numbers */
    strcpy(sc.scheme, "stokes");
    double hg = sc.gate_thickness_m;
    sc.gate_thickness_m = 0.1 * f.H;
    assert_int_equal(ms_dem_plan(&sc, fields, &pm), MS_ERR_INPUT);
    assert_message_has("more than the stokes scheme's 64 gate substeps cover");
    sc.gate_thickness_m = hg;

    strcpy(sc.scheme, "stokes");
    ms_sim *sim;
    assert_int_equal(ms_sim_create(&sc, fields, &sim), MS_OK);
    for (int k = 0; k < 20; k++)
        assert_int_equal(ms_sim_step(sim), MS_OK);
    /* m - 1 substeps before each step's own (the gate is full from the
     * start) */
    struct ms_sim_counts c;
    assert_int_equal(ms_sim_counts(sim, &c), MS_OK);
    assert_true(c.gate_substeps == 20ULL * (m - 1));
    size_t n = ms_sim_count(sim), ng = 0, free_movers = 0;
    struct ms_particle *before = malloc(n * sizeof *before);
    for (size_t i = 0; i < n; i++)
        ms_sim_particle(sim, i, &before[i]);
    assert_int_equal(ms_sim_step(sim), MS_OK);
    double worst = 0.0, dt = p.time_step_s;
    for (size_t i = 0; i < n; i++) {
        struct ms_particle a;
        ms_sim_particle(sim, i, &a);
        if (a.state != MS_P_GATE || before[i].state != MS_P_GATE)
            continue;
        ng++;
        int touched = 0;
        for (size_t j = 0; j < n; j++) {
            struct ms_particle b;
            ms_sim_particle(sim, j, &b);
            if (j == i || b.state != MS_P_GATE)
                continue;
            double dy = fabs(a.y_m - b.y_m);
            dy = fmin(dy, sc.strip_width_m - dy);
            double r = sqrt(pow(a.x_m - b.x_m, 2) + dy * dy + pow(a.z_m - b.z_m, 2));
            double c = a.radius_m + b.radius_m;
            worst = fmax(worst, (c - r) / c);
            touched |= r < 1.5 * c; /* near enough to have been pushed */
        }
        /* a bead alone on its layer: x by u(z) dt (its stored velocity is
         * the last substep's, on the same layer), z unchanged */
        if (!touched && a.x_m < -2 * a.radius_m && fabs(a.z_m - before[i].z_m) == 0.0) {
            free_movers++;
            assert_true(fabs((a.x_m - before[i].x_m) - a.vx_m_s * dt) < 1e-9 * a.radius_m);
        }
    }
    assert_true(ng > 10);
    assert_true(free_movers > 0);
    /* the sweeps after the first clamp only the beads they moved: after
     * the step every bead is within the walls already, so clamping them all
     * again changes no bit */
    size_t changed = 0;
    for (size_t i = 0; i < n; i++) {
        double x = sim->x[i], y = sim->y[i], z = sim->z[i];
        ms_dem_clamp_bead(sim, i);
        changed += memcmp(&x, &sim->x[i], sizeof x) || memcmp(&y, &sim->y[i], sizeof y) ||
                   memcmp(&z, &sim->z[i], sizeof z);
    }
    assert_int_equal(changed, 0);
    assert_true(worst < 0.05); /* the sweeps' tolerance is 1 %; 5 %: far from a missed pair */
    free(before);
    ms_sim_free(sim);
    ms_fields_free(fields);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(rules),
        cmocka_unit_test(bead_table),
        cmocka_unit_test(fountain_mapping),
        cmocka_unit_test(fountain_many_layers),
        cmocka_unit_test(inlet_spot_is_tested_at_entry),
        cmocka_unit_test(gate_exit_layer),
        cmocka_unit_test(gate_exit_clears_the_shoulder),
        cmocka_unit_test(gate_exit_beside_a_full_layer),
        cmocka_unit_test(bead_stops_a_radius_off_the_end_wall),
        cmocka_unit_test(stokes_advection_is_second_order),
        cmocka_unit_test(stokes_gate_takes_substeps),
        cmocka_unit_test(method_cap_moves_a_pair_to_the_cap),
        cmocka_unit_test(stokes_projects_overlaps_out),
        cmocka_unit_test(overlap_guard_stops_the_run),
        cmocka_unit_test(narrow_strip_keeps_skin),
        cmocka_unit_test(one_cell_strip_counts_pairs_once),
        cmocka_unit_test(cell_axis_inv_is_the_division),
        cmocka_unit_test(rebuild_finds_the_brute_force_pairs),
        cmocka_unit_test(sorted_beads_keep_their_numbers),
        cmocka_unit_test(gate_pairs_by_strips_are_the_whole_scan),
        cmocka_unit_test(gate_list_holds_its_substeps_pairs),
        cmocka_unit_test(rate_capture_race),
        cmocka_unit_test(balance_single_bead),
        cmocka_unit_test(balance_tears_out_a_standing_bead),
        cmocka_unit_test(theta_falls_at_low_shear),
        cmocka_unit_test(poiseuille_travel_time),
        cmocka_unit_test(fountain_lays_beads_outside_the_frozen_layer),
        cmocka_unit_test(tear_out_pushes_back),
        cmocka_unit_test(hold_jump_captures_linear_does_not),
        cmocka_unit_test(tracers_stay_nominal),
        cmocka_unit_test(tracer_at_the_end_wall),
        cmocka_unit_test(accounting_and_inflow),
        cmocka_unit_test(same_seed_same_json),
        cmocka_unit_test(same_bytes_on_two_threads),
        cmocka_unit_test(surface_skip_same_bytes),
        cmocka_unit_test(stokes_list_holds_every_overlap),
        cmocka_unit_test(stokes_step_bounds_new_neighbours),
        cmocka_unit_test(checkpoint_continues_bit_for_bit),
        cmocka_unit_test(absurd_numerics_are_refused),
        cmocka_unit_test(plan_checks_the_export),
    };
    /* MS_TEST_FILTER=NAME runs the tests matching NAME alone (e.g. one test
     * in a ThreadSanitizer build) */
    if (getenv("MS_TEST_FILTER"))
        cmocka_set_test_filter(getenv("MS_TEST_FILTER"));
    return cmocka_run_group_tests(tests, NULL, NULL);
}
