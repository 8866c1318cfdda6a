/* Tests of scene files: defaults, units, overrides, errors with lines. */
#include "testutil.h"

static void defaults_and_units(void **state)
{
    (void)state;
    const char *p = tu_write("s1.ini", "; a case\n[case]\nname = demo\n[export]\nfile = a.csv\n"
                                       "file = /abs/b.csv\n[geometry]\nlength_mm = 60\n"
                                       "strip_width_mm = 0.75\n[filler]\nweight_percent = 12.5\n"
                                       "diameter_um = 75\n[process]\ninjection_rate_cm3_s = 5\n"
                                       "[numerics]\ninterpolation = hold\ncontacts = off\n"
                                       "seed = 4242\ntheta = 0.5\n");
    struct ms_scene s;
    ms_scene_init(&s);
    assert_int_equal(ms_scene_load(&s, p), MS_OK);
    assert_int_equal(ms_scene_validate(&s), MS_OK);
    assert_string_equal(s.name, "demo");
    assert_int_equal(s.n_files, 2);
    char want[600];
    snprintf(want, sizeof want, "%s/a.csv", tu_tmpdir());
    assert_string_equal(s.files[0], want); /* relative to the scene */
    assert_string_equal(s.files[1], "/abs/b.csv");
    assert_near(s.length_m, 0.060, 1e-15);
    assert_near(s.width_m, MS_DEFAULT_WIDTH_M, 0);
    assert_near(s.strip_width_m, 0.75e-3, 1e-18);
    assert_near(s.weight_fraction, 0.125, 1e-15);
    assert_near(s.diameter_m, 75e-6, 1e-18);
    assert_near(s.injection_rate_m3_s, 5e-6, 1e-18);
    assert_near(s.glass_density_kg_m3, 2600, 0);
    assert_near(s.polymer_density_kg_m3, 738, 0);
    assert_int_equal(s.interp, MS_INTERP_HOLD);
    assert_int_equal(s.contacts, 0);
    assert_int_equal(s.freezing, 1);
    assert_int_equal(s.seed, 4242);
    assert_near(s.theta, 0.5, 0);
    assert_int_equal(s.bins, 4);
    assert_string_equal(s.scheme, "method");
}

static void overrides(void **state)
{
    (void)state;
    struct ms_scene s;
    ms_scene_init(&s);
    assert_int_equal(ms_scene_set(&s, "filler.diameter_um=250"), MS_OK);
    assert_near(s.diameter_m, 250e-6, 1e-18);
    assert_int_equal(ms_scene_set(&s, "numerics.time_step_s=2.5e-6"), MS_OK);
    assert_near(s.time_step_s, 2.5e-6, 0);
    assert_int_equal(ms_scene_set(&s, "numerics.thetaa=1"), MS_ERR_INPUT);
    assert_message_has("--set 'numerics.thetaa=1': unknown key 'thetaa' in [numerics]");
    assert_int_equal(ms_scene_set(&s, "numerics.theta=abc"), MS_ERR_INPUT);
    assert_message_has("[numerics] theta = 'abc': not a number");
    assert_int_equal(ms_scene_set(&s, "theta=1"), MS_ERR_INPUT);
    assert_message_has("expected section.key=value");
    assert_int_equal(ms_scene_set(&s, "numerics.seed=1.5"), MS_ERR_INPUT);
    assert_message_has("must be a whole number");
}

static void expect_scene_error(const char *name, const char *text, const char *message)
{
    struct ms_scene s;
    ms_scene_init(&s);
    const char *p = tu_write(name, text);
    int rc = ms_scene_load(&s, p);
    if (rc == MS_OK)
        rc = ms_scene_validate(&s);
    assert_int_equal(rc, MS_ERR_INPUT);
    assert_message_has(message);
}

static const char *base = "[export]\nfile = a.csv\n[filler]\nweight_percent = 25\ndiameter_um = 125\n";

static void errors_name_line_and_value(void **state)
{
    (void)state;
    char buf[1024];
    expect_scene_error("e1.ini", "[geometry]\nlength_mm = 80\nlenght_mm = 80\n",
                       "e1.ini:3: unknown key 'lenght_mm' in [geometry]");
    expect_scene_error("e2.ini", "[geometri]\nlength_mm = 80\n", "e2.ini:2: unknown section [geometri]");
    expect_scene_error("e3.ini", "[filler]\nweight_percent = 140\n",
                       "e3.ini:2: [filler] weight_percent = 140: out of range, must be > 0 and <= 100");
    expect_scene_error("e4.ini", "[geometry]\nthickness_mm = -2\n",
                       "e4.ini:2: [geometry] thickness_mm = -2: out of range, must be > 0");
    expect_scene_error("e5.ini", "[numerics]\ninterpolation = cubic\n",
                       "e5.ini:2: [numerics] interpolation = cubic: expected linear or hold");
    expect_scene_error("e6.ini", "[numerics]\nthis line has no equals sign\n",
                       "e6.ini:2: not an INI line");
    expect_scene_error("e7.ini", "[numerics]\ncontacts = maybe\n", "expected on or off");
    expect_scene_error("e8.ini", "[filler]\nweight_percent = 25\n",
                       "[export] needs at least one 'file = ...'");
    snprintf(buf, sizeof buf, "%s[geometry]\ngate_thickness_mm = 2.5\n", base);
    expect_scene_error("e9.ini", buf, "gate_thickness_mm = 2.5 is thicker than thickness_mm = 2");
    snprintf(buf, sizeof buf, "%s[geometry]\nstrip_width_mm = 90\n", base);
    expect_scene_error("e10.ini", buf, "strip_width_mm = 90 is wider than the part");
    expect_scene_error("e11.ini", "[export]\nfile = a.csv\n[filler]\nweight_percent = 25\n"
                                  "diameter_um = 1000\n", "does not fit the gate");
    expect_scene_error("e12.ini", "[export]\nfile = a.csv\n[filler]\ndiameter_um = 125\n",
                       "[filler] weight_percent is required");
    /* the keys of seeds, rate capture, continuity and the melt density */
    expect_scene_error("e13.ini", "[numerics]\nseeds = 0\n",
                       "e13.ini:2: [numerics] seeds = 0: out of range, must be >= 1 and <= 1000");
    expect_scene_error("e14.ini", "[numerics]\nrollout_c = -1\n",
                       "e14.ini:2: [numerics] rollout_c = -1: out of range, must be > 0");
    expect_scene_error("e18.ini", "[numerics]\ntheta_shear_rate_1_s = -5\n",
                       "e18.ini:2: [numerics] theta_shear_rate_1_s = -5: out of range, must be >= 0");
    expect_scene_error("e15.ini", "[material]\nmelt_density_kg_m3 = 0\n",
                       "e15.ini:2: [material] melt_density_kg_m3 = 0: out of range, must be > 0");
    expect_scene_error("e16.ini", "[numerics]\ncontinuity = sometimes\n", "expected on or off");
    expect_scene_error("e22.ini", "[numerics]\nsimd = avx\n",
                       "e22.ini:2: [numerics] simd = avx: expected on or off");
    expect_scene_error("e17.ini", "[material]\npolymer_density_kg_m3 = 905\n",
                       "polymer_density_kg_m3");
    /* a key given twice (the second used to win silently); file and map
     * repeat */
    expect_scene_error("e19.ini", "[filler]\nweight_percent = 25\n[numerics]\nseed = 3\n"
                                  "[filler]\nweight_percent = 40\n",
                       "e19.ini:6: [filler] weight_percent is given twice");
    expect_scene_error("e20.ini", "[numerics]\nrelative_step = 0\n",
                       "e20.ini:2: [numerics] relative_step = 0: out of range, must be > 0 and <= 1");
    expect_scene_error("e21.ini", "[numerics]\ncollisions_per_step = -0.01\n",
                       "e21.ini:2: [numerics] collisions_per_step = -0.01: out of range, must be "
                       ">= 0 and <= 1");
    expect_scene_error("e21m.ini", "[numerics]\nmeetings_per_step = 1.5\n",
                       "e21m.ini:2: [numerics] meetings_per_step = 1.5: out of range, must be "
                       ">= 0 and <= 1");
    struct ms_scene s;
    ms_scene_init(&s);
    assert_int_equal(ms_scene_load(&s, tu_write("two_files.ini", "[export]\nfile = a.csv\n"
                                                                  "file = b.csv\n")),
                     MS_OK);
    assert_int_equal(s.n_files, 2);
    /* lines of any length: a 600-character path stays one path (the INI
     * library used before cut lines at 200 characters: "not an INI line") */
    char longline[1024], dir[700];
    memset(dir, 'd', 600);
    dir[600] = '\0';
    snprintf(longline, sizeof longline,
             "[case]\nname = plaque #2 ; a comment\n[export]\nfile = /%s/velocity.csv ; a comment\n",
             dir);
    ms_scene_init(&s);
    assert_int_equal(ms_scene_load(&s, tu_write("long.ini", longline)), MS_OK);
    assert_int_equal(s.n_files, 1);
    assert_int_equal(strlen(s.files[0]), 600 + 14);
    assert_string_equal(s.name, "plaque #2"); /* '#' inside a value stays, as with inih */
    ms_scene_init(&s);
    assert_int_equal(ms_scene_load(&s, "/nonexistent/scene.ini"), MS_ERR_INPUT);
    assert_message_has("the scene file /nonexistent/scene.ini: cannot open: No such file");
}

static const struct ms_scene_key_info *key_info(const char *section, const char *key)
{
    const struct ms_scene_key_info *k;
    size_t n = ms_scene_keys(&k);
    for (size_t i = 0; i < n; i++)
        if (strcmp(k[i].section, section) == 0 && strcmp(k[i].key, key) == 0)
            return &k[i];
    fail_msg("no key [%s] %s", section, key);
    return NULL;
}

/* Set [section] key = v on a fresh scene: MS_OK or the refusal. */
static int try_value(const struct ms_scene_key_info *k, double v)
{
    struct ms_scene s;
    ms_scene_init(&s);
    char a[256];
    snprintf(a, sizeof a, "%s.%s=%.17g", k->section, k->key, v);
    return ms_scene_set(&s, a);
}

/* Every key's help names its unit and the values it takes, and what it
 * says holds: the units are written down here by hand for a sample of the
 * keys and follow from every key's name; each number's stated range is
 * tried at and beyond its ends, and the scene accepts exactly that. */
static void key_table_is_documented(void **state)
{
    (void)state;
    static const char *const want[][4] = {
        {"geometry", "length_mm", "mm", "> 0"},
        {"geometry", "strip_width_mm", "mm", "> 0"},
        {"filler", "weight_percent", "%", "> 0 and <= 100"},
        {"filler", "diameter_um", "um", "> 0"},
        {"material", "melt_density_kg_m3", "kg/m3", "> 0"},
        {"process", "injection_rate_cm3_s", "cm3/s", "> 0"},
        {"export", "band_percent", "%", "> 0 and <= 50"},
        {"numerics", "seeds", "", ">= 1 and <= 1000, whole"},
        {"numerics", "seed", "", ">= 0 and <= 4294967295, whole"},
        {"numerics", "theta", "", "> 0 and <= 2"},
        {"numerics", "relative_step", "", "> 0 and <= 1"},
        {"numerics", "overlap_cap_percent", "%", ">= 0 and <= 50"},
        {"numerics", "theta_shear_rate_1_s", "1/s", ">= 0"},
        {"numerics", "stiffness_N_m", "N/m", ">= 0"},
        {"numerics", "characteristic_speed_m_s", "m/s", ">= 0"},
        {"numerics", "time_step_s", "s", ">= 0"},
        {"numerics", "contacts", "", "on or off"},
        {"numerics", "interpolation", "", "linear or hold"},
        {"case", "name", "", ""},
    };
    for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
        const struct ms_scene_key_info *k = key_info(want[i][0], want[i][1]);
        assert_string_equal(k->unit, want[i][2]);
        assert_string_equal(k->range, want[i][3]);
    }
    const struct ms_scene_key_info *k;
    size_t n = ms_scene_keys(&k);
    assert_true(n > 20);
    int ranges = 0;
    for (size_t i = 0; i < n; i++) {
        assert_true(k[i].help && k[i].help[0]);
        /* the unit is the end of the name, written as a name writes it */
        char tail[64] = "_";
        size_t t = 1;
        for (const char *u = k[i].unit; *u && t < sizeof tail - 8; u++) {
            if (*u == '/' || *u == ' ') /* m/s, Pa s: m_s, Pa_s */
                tail[t++] = '_';
            else if (*u == '%')
                t += (size_t)snprintf(tail + t, sizeof tail - t, "percent");
            else
                tail[t++] = *u;
        }
        tail[t] = '\0';
        size_t lk = strlen(k[i].key);
        if (k[i].unit[0] && !(lk > t && strcmp(k[i].key + lk - t, tail) == 0))
            fail_msg("[%s] %s: unit '%s' is not its name's", k[i].section, k[i].key, k[i].unit);
        for (const char *const *u = (const char *const[]){"_mm", "_um", "_percent", "_s", NULL}; *u;
             u++)
            if (lk > strlen(*u) && strcmp(k[i].key + lk - strlen(*u), *u) == 0 && !k[i].unit[0])
                fail_msg("[%s] %s: no unit", k[i].section, k[i].key);
        /* a number's range: "> A" or ">= A", then " and <= B", ", whole" */
        char op[3];
        double lo, hi = INFINITY;
        int used = 0;
        if (sscanf(k[i].range, "%2[>=] %lf%n", op, &lo, &used) != 2)
            continue;
        ranges++;
        const char *rest = k[i].range + used;
        int got = 0;
        if (sscanf(rest, " and <= %lf%n", &hi, &got) == 1)
            rest += got;
        int whole = strcmp(rest, ", whole") == 0;
        assert_true(whole || rest[0] == '\0');
        int open = strcmp(op, ">") == 0;
        const char *what = k[i].key;
        if ((try_value(&k[i], lo) == MS_OK) == open)
            fail_msg("%s = %g: %s by the scene, its help says %s", what, lo,
                     open ? "accepted" : "refused", k[i].range);
        assert_int_equal(try_value(&k[i], lo - 1.0 - 0.01 * fabs(lo)), MS_ERR_INPUT);
        double mid = isfinite(hi) ? (whole ? floor(0.5 * (lo + hi)) : 0.5 * (lo + hi)) : lo + 7.0;
        if (mid == lo)
            mid = hi;
        assert_int_equal(try_value(&k[i], mid), MS_OK);
        if (isfinite(hi)) {
            assert_int_equal(try_value(&k[i], hi), MS_OK);
            assert_int_equal(try_value(&k[i], hi + 0.01 * fabs(hi) + 0.5), MS_ERR_INPUT);
        }
        if (whole)
            assert_int_equal(try_value(&k[i], mid + 0.5 <= hi ? mid + 0.5 : mid - 0.5), MS_ERR_INPUT);
    }
    assert_true(ranges >= 25);
}

/* The effective scene as text (the identity of a checkpoint): every key in
 * its written units, overrides included; every line applied back as an
 * override gives the same scene; no export paths, no threads, no simd
 * (both give the same bytes whatever their value). */
static void describe_round_trips(void **state)
{
    (void)state;
    const char *p = tu_write("d1.ini", "[export]\nfile = a.csv\nmap = Skin=frozen\n"
                                       "[filler]\nweight_percent = 12.5\ndiameter_um = 75\n"
                                       "[geometry]\nstrip_width_mm = 0.3\n");
    struct ms_scene s, t;
    ms_scene_init(&s);
    assert_int_equal(ms_scene_load(&s, p), MS_OK);
    assert_int_equal(ms_scene_set(&s, "numerics.end_time_s=0.1"), MS_OK);
    assert_int_equal(ms_scene_set(&s, "numerics.threads=3"), MS_OK);
    assert_int_equal(ms_scene_set(&s, "numerics.simd=off"), MS_OK);
    static char text[32768], again[32768];
    assert_int_equal(ms_scene_describe(&s, text, sizeof text), MS_OK);
    assert_true(tu_contains(text, "[numerics] end_time_s = 0.1\n"));
    assert_true(tu_contains(text, "[geometry] strip_width_mm = 0.3\n"));
    assert_true(tu_contains(text, "[filler] weight_percent = 12.5\n"));
    assert_true(tu_contains(text, "[export] map = Skin=frozen\n"));
    assert_false(tu_contains(text, "threads"));
    assert_false(tu_contains(text, "simd"));
    assert_false(tu_contains(text, "a.csv"));
    /* the lines that differ from the defaults, read back as overrides of a
     * fresh scene: the same text (the defaults' own lines can hold values
     * no scene may give, such as band_percent = 0 for "not given") */
    ms_scene_init(&t);
    static char defaults[32768];
    assert_int_equal(ms_scene_describe(&t, defaults, sizeof defaults), MS_OK);
    char line[512];
    for (const char *q = text; *q;) {
        const char *nl = strchr(q, '\n');
        size_t n = (size_t)(nl - q);
        char sec[64], key[64];
        snprintf(line, sizeof line, "%.*s\n", (int)n, q);
        q = nl + 1;
        if (tu_contains(defaults, line))
            continue;
        line[n] = '\0';
        if (sscanf(line, "[%63[^]]] %63s =", sec, key) != 2 || !strstr(line, " = "))
            fail_msg("line '%s'", line);
        char a[600];
        snprintf(a, sizeof a, "%s.%s=%s", sec, key, strstr(line, " = ") + 3);
        assert_int_equal(ms_scene_set(&t, a), MS_OK);
    }
    assert_int_equal(ms_scene_describe(&t, again, sizeof again), MS_OK);
    assert_string_equal(text, again);
    assert_near(t.strip_width_m, s.strip_width_m, 0);
    assert_near(t.weight_fraction, s.weight_fraction, 0);
    char tiny[16];
    assert_int_equal(ms_scene_describe(&s, tiny, sizeof tiny), MS_ERR_INPUT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(defaults_and_units),
        cmocka_unit_test(overrides),
        cmocka_unit_test(errors_name_line_and_value),
        cmocka_unit_test(key_table_is_documented),
        cmocka_unit_test(describe_round_trips),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
