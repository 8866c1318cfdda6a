/* Tests of size distributions (docs/mixtures.md): the psd_file reader and
 * its refusals, two unequal beads in contact (the overlap and the rules
 * of the smallest bead), the inflow's class shares at a bundled scene, the
 * classes' contents adding up to each quarter's, and one size as the
 * limit of a one-class file of zero width. */
#include "testutil.h"

#include "dem/sim_private.h"
#include "moldseg/run.h"

/* A scene file beside a psd file of `rows`, read: MS_OK or the refusal. */
static int load_psd(const char *rows)
{
    tu_write("psd.csv", rows);
    const char *p = tu_write("psd.ini", "[export]\nfile = a.csv\n[filler]\nweight_percent = 25\n"
                                        "psd_file = psd.csv\n");
    struct ms_scene s;
    ms_scene_init(&s);
    return ms_scene_load(&s, p);
}

#define REFUSED(rows, text) \
    do { \
        assert_int_equal(load_psd(rows), MS_ERR_INPUT); \
        assert_message_has(text); \
    } while (0)

static void reader(void **state)
{
    (void)state;
    /* a sieve analysis with its header, a comment and a blank line */
    tu_write("good.csv", "from_um,to_um,percent\n# retained on 75, 125, 250 um\n75,125,30\n\n"
                         "125,250,49.8\n250,355,20\n");
    const char *p = tu_write("good.ini", "[export]\nfile = a.csv\n[filler]\nweight_percent = 25\n"
                                         "psd_file = good.csv\npsd_basis = number\n"
                                         "psd_draw = log_uniform\n");
    struct ms_scene s;
    ms_scene_init(&s);
    assert_int_equal(ms_scene_load(&s, p), MS_OK);
    assert_int_equal(ms_scene_validate(&s), MS_OK);
    assert_int_equal(s.n_classes, 3);
    assert_near(s.classes[1].from_m, 125e-6, 1e-18);
    assert_near(s.classes[1].to_m, 250e-6, 1e-18);
    /* 99.8 % within the tolerance: scaled to add up to 1 */
    assert_near(s.classes[0].share, 30 / 99.8, 1e-15);
    assert_near(s.classes[0].share + s.classes[1].share + s.classes[2].share, 1.0, 1e-15);
    assert_int_equal(s.psd_basis, MS_PSD_NUMBER);
    assert_int_equal(s.psd_draw, MS_PSD_LOG_UNIFORM);
    /* the effective scene names the classes (a checkpoint's identity) */
    static char text[32768];
    assert_int_equal(ms_scene_describe(&s, text, sizeof text), MS_OK);
    assert_true(tu_contains(text, "[filler] psd_classes = 75-125:"));
    assert_true(tu_contains(text, "[filler] psd_basis = number\n"));
    /* the shorthand and the inline rows */
    ms_scene_init(&s);
    assert_int_equal(ms_scene_set(&s, "filler.diameter_range_um=125-250"), MS_OK);
    assert_int_equal(s.n_classes, 1);
    assert_near(s.classes[0].share, 1.0, 0);
    assert_int_equal(ms_scene_set(&s, "filler.psd_classes=75-125:40, 125-125:60"), MS_OK);
    assert_int_equal(s.n_classes, 2);
    assert_near(s.classes[1].to_m, 125e-6, 1e-18);

    /* every refusal names the file, the line and the value */
    REFUSED("from_um,to_um,percent\n75,abc,30\n", "psd.csv:2: to_um = 'abc': not a number");
    REFUSED("75,125,x\n", "psd.csv:1: percent = 'x': not a number");
    REFUSED("-75,125,100\n", "psd.csv:1: from_um = -75: a diameter cannot be negative");
    REFUSED("75,-125,100\n", "psd.csv:1: to_um = -125: a diameter cannot be negative");
    REFUSED("0,125,100\n", "psd.csv:1: from_um = 0");
    REFUSED("125,75,100\n", "psd.csv:1: to_um = 75 is below from_um = 125: the bounds cross");
    REFUSED("75,125,110\n125,250,-10\n", "psd.csv:2: percent = -10: cannot be negative");
    REFUSED("75,125,50\n100,250,50\n", "psd.csv:2: 100-250 um overlaps the class 75-125 um of row 1");
    REFUSED("75,125,30\n125,250,69.4\n", "the percents add up to 99.4, not 100 (within 0.5)");
    REFUSED("75,125,60\n125,250,40.6\n", "the percents add up to 100.6, not 100 (within 0.5)");
    REFUSED("from_um,to_um,percent\n# nothing\n\n", "no size classes");
    REFUSED("", "no size classes");
    REFUSED("75,125\n", "psd.csv:1: '75,125': expected 3 fields");
    REFUSED("75,125,50,1\n", "psd.csv:1: '75,125,50,1': expected 3 fields");
    /* the refusal is located in the scene too, at the key's line */
    REFUSED("75,x,100\n", "psd.ini:5: [filler] psd_file: ");
    assert_int_equal(load_psd("75,125,100\n"), MS_OK);
    /* a missing file */
    p = tu_write("miss.ini", "[filler]\npsd_file = nowhere.csv\n");
    ms_scene_init(&s);
    assert_int_equal(ms_scene_load(&s, p), MS_ERR_INPUT);
    assert_message_has("nowhere.csv: cannot read the size distribution file");
    /* the shorthand's and the inline rows' refusals */
    ms_scene_init(&s);
    assert_int_equal(ms_scene_set(&s, "filler.diameter_range_um=125"), MS_ERR_INPUT);
    assert_message_has("expected FROM-TO");
    assert_int_equal(ms_scene_set(&s, "filler.diameter_range_um=250-125"), MS_ERR_INPUT);
    assert_message_has("the bounds cross");
    assert_int_equal(ms_scene_set(&s, "filler.psd_classes=75-125:40,125-250"), MS_ERR_INPUT);
    assert_message_has("class 2: '125-250': expected FROM-TO:PERCENT");
    assert_int_equal(ms_scene_set(&s, "filler.psd_basis=volume"), MS_ERR_INPUT);
    assert_message_has("expected mass or number");
    /* one size and a distribution: refused, as are two distributions in a file */
    p = tu_write("both.ini", "[export]\nfile = a.csv\n[filler]\nweight_percent = 25\n"
                             "diameter_um = 125\ndiameter_range_um = 75-125\n");
    ms_scene_init(&s);
    assert_int_equal(ms_scene_load(&s, p), MS_OK);
    assert_int_equal(ms_scene_validate(&s), MS_ERR_INPUT);
    assert_message_has("diameter_um = 125 and a size distribution are both given");
    p = tu_write("two.ini", "[filler]\npsd_file = psd.csv\ndiameter_range_um = 75-125\n");
    ms_scene_init(&s);
    assert_int_equal(ms_scene_load(&s, p), MS_ERR_INPUT);
    assert_message_has("two.ini:3: [filler] psd_file and diameter_range_um both give");
    /* the largest bead must fit the gate (1 mm) */
    ms_scene_init(&s);
    s.n_files = 1;
    s.weight_fraction = 0.25;
    assert_int_equal(ms_scene_set(&s, "filler.diameter_range_um=500-1200"), MS_OK);
    assert_int_equal(ms_scene_validate(&s), MS_ERR_INPUT);
    assert_message_has("largest diameter 1200 um does not fit the gate");
}

/* The class draw: a mass basis uniform in d gives each half of a class
 * (in d) the same mass, a number basis the same count; the class of a
 * drawn diameter is its own. */
static void class_draw(void **state)
{
    (void)state;
    struct ms_plan p = {.n_classes = 2, .psd_basis = MS_PSD_MASS, .psd_draw = MS_PSD_UNIFORM};
    p.classes[0] = (struct ms_plan_class){.from_m = 125e-6, .to_m = 250e-6};
    p.classes[1] = (struct ms_plan_class){.from_m = 250e-6, .to_m = 250e-6};
    double a = 125e-6, b = 250e-6, mid = 187.5e-6;
    /* n(d) ~ d^-3: the count below mid is (a^-2 - mid^-2) / (a^-2 - b^-2) */
    double u = (1 / (a * a) - 1 / (mid * mid)) / (1 / (a * a) - 1 / (b * b));
    assert_near(ms_plan_class_diameter_m(&p, 0, u), mid, 1e-15);
    assert_near(ms_plan_class_diameter_m(&p, 0, 0.0), a, 0);
    assert_int_equal(ms_plan_class_of(&p, ms_plan_class_diameter_m(&p, 0, 0.999999)), 0);
    assert_int_equal(ms_plan_class_of(&p, 250e-6), 1); /* the zero-width class holds its d */
    assert_int_equal(ms_plan_class_of(&p, 100e-6), 2); /* none */
    p.psd_basis = MS_PSD_NUMBER;
    assert_near(ms_plan_class_diameter_m(&p, 0, 0.5), mid, 1e-18);
    p.psd_draw = MS_PSD_LOG_UNIFORM;
    assert_near(ms_plan_class_diameter_m(&p, 0, 0.5), sqrt(a * b), 1e-18);
}

/* Two unequal beads (100 and 200 um) touching on the mid-plane of a full
 * cavity (both carried at its centre-line speed) with the method's springs: the plan's stiffness and step are the smallest
 * bead's rules, the overlap is r_i + r_j - d over the contact distance,
 * and one step changes each bead's velocity by k delta dt / m_i, its own
 * mass (the pair's relative one by k delta dt / m*, m* the reduced mass,
 * within the stable step). */
static void unequal_pair(void **state)
{
    (void)state;
    struct tu_field f = {.L = 0.02, .H = 2e-3, .q = 2.5e-4, .n = 1.0, .ns = 5, .nl = 11, .nf = 2,
                         .t_end = 1.0, .filled = 1};
    ms_fields *fields = tu_make_fields(&f, MS_INTERP_LINEAR);
    struct ms_scene sc;
    tu_scene(&sc, &f);
    sc.diameter_m = 0;
    assert_int_equal(ms_scene_set(&sc, "filler.psd_classes=100-100:50,200-200:50"), MS_OK);
    sc.strip_width_m = 1e-3;
    sc.freezing = 0;
    sc.fountain = 0;
    sc.characteristic_speed_m_s = 0.2;
    sc.overlap_cap = 0; /* the springs alone */
    sc.end_time_s = 0.5;
    ms_sim *sim;
    if (ms_sim_create(&sc, fields, &sim))
        fail_msg("%s", ms_error_message());
    ms_sim_set_insertion(sim, 0);
    double u0 = tu_power_law(&f, 0.0); /* the beads' flow speed */
    const struct ms_plan *p = ms_sim_plan(sim);
    double r1 = 50e-6, r2 = 100e-6, rho = sc.glass_density_kg_m3;
    double m1 = rho * 4.0 / 3.0 * M_PI * r1 * r1 * r1, m2 = 8.0 * m1;
    assert_near(p->diameter_m, 100e-6, 1e-18);
    assert_near(p->diameter_max_m, 200e-6, 1e-18);
    assert_near(p->particle_mass_kg, m1, 1e-9 * m1);
    /* k = m_min (v_c / (0.05 d_min))^2, dt = 0.3 sqrt(m_min / k) */
    double k = m1 * pow(0.2 / (0.05 * 100e-6), 2);
    assert_near(p->stiffness_N_m, k, 1e-9 * k);
    assert_near(p->time_step_s, 0.3 * sqrt(m1 / k), 1e-12 * p->time_step_s);
    double mr = m1 * m2 / (m1 + m2), dt = p->time_step_s;
    assert_true(k * dt * dt / mr < 1.0); /* the pair's step is stable */
    /* the beads 3 um into each other along x, at the mid-plane */
    double delta = 3e-6, x1 = 5e-3, x2 = x1 + r1 + r2 - delta;
    assert_int_equal(ms_sim_add_particle_r(sim, x1, 0.5e-3, 0.0, r1), MS_OK);
    assert_int_equal(ms_sim_add_particle_r(sim, x2, 0.5e-3, 0.0, r2), MS_OK);
    assert_int_equal(ms_sim_step(sim), MS_OK);
    struct ms_sim_counts c;
    assert_int_equal(ms_sim_counts(sim, &c), MS_OK);
    assert_near(c.max_overlap_ratio, delta / (r1 + r2), 1e-9);
    struct ms_particle a, b;
    ms_sim_particle(sim, 0, &a);
    ms_sim_particle(sim, 1, &b);
    double F = k * delta;
    assert_near(a.vx_m_s - u0, -F * dt / m1, 1e-9 * F * dt / m1);
    assert_near(b.vx_m_s - u0, F * dt / m2, 1e-9 * F * dt / m2);
    assert_near(b.vx_m_s - a.vx_m_s, F * dt / mr, 1e-9 * F * dt / mr);
    /* and its own radius at the wall: the big bead 1 mm - 100 um off */
    assert_near(b.radius_m, r2, 0);
    ms_sim_free(sim);

    /* the stokes scheme's projection: the move shared as 1 / r, the small
     * bead taking r2 / (r1 + r2) of it, to touching and past it by the
     * over-relaxation's share of the overlap */
    strcpy(sc.scheme, "stokes");
    sc.time_step_s = 1e-4;
    if (ms_sim_create(&sc, fields, &sim))
        fail_msg("%s", ms_error_message());
    ms_sim_set_insertion(sim, 0);
    assert_int_equal(ms_sim_add_particle_r(sim, x1, 0.5e-3, 0.0, r1), MS_OK);
    assert_int_equal(ms_sim_add_particle_r(sim, x2, 0.5e-3, 0.0, r2), MS_OK);
    assert_int_equal(ms_sim_step(sim), MS_OK);
    ms_sim_particle(sim, 0, &a);
    ms_sim_particle(sim, 1, &b);
    double moved = MS_STOKES_OVER_RELAXATION * delta;
    assert_near(b.x_m - a.x_m, r1 + r2 - delta + moved, 1e-3 * delta);
    double adv = u0 * sc.time_step_s; /* the first step: Euler's */
    assert_near(x1 + adv - a.x_m, moved * r2 / (r1 + r2), 1e-3 * delta);
    assert_near(b.x_m - x2 - adv, moved * r1 / (r1 + r2), 1e-3 * delta);
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* The bundled 20 cm3/s scene with `set` overrides, run to t_end (s). */
static void run_bundled(const char *const *set, size_t nset, double t_end, struct ms_report *r)
{
    const char *root = getenv("MOLDSEG_FIXTURES");
    if (!root)
        fail_msg("MOLDSEG_FIXTURES not set");
    char path[4096];
    snprintf(path, sizeof path, "%s/scenes/plaque_20cm3s.ini", root);
    struct ms_scene sc;
    ms_scene_init(&sc);
    assert_int_equal(ms_scene_load(&sc, path), MS_OK);
    for (size_t i = 0; i < nset; i++)
        if (ms_scene_set(&sc, set[i]))
            fail_msg("%s", ms_error_message());
    sc.weight_fraction = 0.25;
    sc.strip_width_m = 1e-3;
    strcpy(sc.scheme, "stokes");
    sc.end_time_s = t_end;
    assert_int_equal(ms_scene_validate(&sc), MS_OK);
    ms_fields *fields;
    if (ms_run_load_fields(&sc, NULL, 0, &fields))
        fail_msg("%s", ms_error_message());
    ms_sim *sim;
    if (ms_sim_create(&sc, fields, &sim) || ms_sim_run(sim) || ms_report_compute(sim, r))
        fail_msg("%s", ms_error_message());
    ms_sim_free(sim);
    ms_fields_free(fields);
}

/* A 3-class sieve analysis at the bundled 20 cm3/s scene: the inserted
 * filler holds each class's share within 2 percentage points (by mass,
 * then by number), and the classes' contents add up to each quarter's. */
static void shares_and_quarters(void **state)
{
    (void)state;
    const char *root = getenv("MOLDSEG_FIXTURES");
    if (!root)
        fail_msg("MOLDSEG_FIXTURES not set");
    char psd[4200];
    snprintf(psd, sizeof psd, "filler.psd_file=%s/psd/three_sieves.csv", root);
    for (int basis = 0; basis < 2; basis++) {
        const char *set[] = {psd, basis ? "filler.psd_basis=number" : "filler.psd_basis=mass"};
        struct ms_report r;
        run_bundled(set, 2, 0.3, &r);
        assert_int_equal(r.nclasses, 3);
        size_t beads = 0;
        for (size_t c = 0; c < 3; c++) {
            const struct ms_class_report *k = &r.classes[c];
            printf("# %s: %g-%g um: target %.2f %%, inserted %.3f %% (%zu beads)\n",
                   basis ? "number" : "mass", k->from_um, k->to_um, k->target_percent,
                   k->realized_percent, k->inserted);
            assert_true(fabs(k->realized_percent - k->target_percent) < 2.0);
            beads += k->inserted;
        }
        assert_int_equal(beads, r.counts.inserted);
        assert_near(r.classes[0].target_percent, 30.0, 1e-12);
        int filled = 0;
        for (int q = 0; q < MS_QUARTERS; q++) {
            if (!isfinite(r.quarters[q].wt_percent))
                continue;
            filled++;
            double sum = 0.0;
            for (size_t c = 0; c < 3; c++)
                sum += r.classes[c].quarters_wt_percent[q];
            assert_near(sum, r.quarters[q].wt_percent, 1e-9 * r.quarters[q].wt_percent);
            /* the mean diameter lies within the distribution */
            assert_true(r.mean_diameter_um[q] > 75.0 && r.mean_diameter_um[q] < 355.0);
        }
        assert_true(filled >= 2);
        ms_report_clear(&r);
    }
}

/* One size is the limit: a one-class file of zero width at 125 um gives
 * the quarters of diameter_um = 125, bit for bit. */
static void mono_limit(void **state)
{
    (void)state;
    tu_write("mono.csv", "from_um,to_um,percent\n125,125,100\n");
    char psd[600];
    snprintf(psd, sizeof psd, "filler.psd_file=%s/mono.csv", tu_tmpdir());
    const char *one[] = {"filler.diameter_um=125"}, *dist[] = {psd};
    struct ms_report a, b;
    run_bundled(one, 1, 0.35, &a);
    run_bundled(dist, 1, 0.35, &b);
    assert_int_equal(a.nclasses, 0);
    assert_int_equal(b.nclasses, 1);
    assert_int_equal(a.counts.inserted, b.counts.inserted);
    for (int q = 0; q < MS_QUARTERS; q++) {
        assert_int_equal(a.quarters[q].particles, b.quarters[q].particles);
        assert_memory_equal(&a.quarters[q].wt_percent, &b.quarters[q].wt_percent, sizeof(double));
        if (isfinite(b.quarters[q].wt_percent))
            assert_near(b.classes[0].quarters_wt_percent[q], b.quarters[q].wt_percent, 1e-12);
    }
    assert_near(b.classes[0].realized_percent, 100.0, 0);
    assert_true(isfinite(a.quarters[1].wt_percent));
    ms_report_clear(&a);
    ms_report_clear(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(reader),
        cmocka_unit_test(class_draw),
        cmocka_unit_test(unequal_pair),
        cmocka_unit_test(shares_and_quarters),
        cmocka_unit_test(mono_limit),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
