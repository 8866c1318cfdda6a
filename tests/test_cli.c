/* End-to-end tests of the moldseg program: the demo on the bundled fixture,
 * determinism, and bad input through every stage (exit code, located
 * message, nothing half-written).
 * usage: test_cli MOLDSEG_BINARY FIXTURES_DIR THERMAL_FILL_BINARY */
#include "testutil.h"
#include "cli_testutil.h"

#include <dirent.h>
#include <errno.h>
#include <json-c/json.h>
#include <limits.h>
#include <math.h>
#include <pty.h>
#include <sys/stat.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

static const char *thermal_fill;


static void demo_runs(void **state)
{
    (void)state;
    use_dir("demo_runs");
    const char *json = tmp("demo.json"), *csv = tmp("demo.csv");
    const char *args[] = {"run", fixture("scenes/demo.ini"), "--json", json, "--csv", csv,
                          "--measured", fixture("burnoff/plaque_20cm3s.csv"), "--quiet",
                          NULL};
    int rc = run(args);
    if (rc != 0)
        fail_msg("demo exited %d: %s", rc, err_text);
    assert_true(tu_contains(out_text, "RMSE (Eq. 3)"));
    json_object *root = json_object_from_file(json), *qs, *v;
    assert_non_null(root);
    assert_true(json_object_object_get_ex(root, "quarters", &qs));
    for (size_t q = 0; q < 4; q++) {
        json_object_object_get_ex(json_object_array_get_idx(qs, q), "wt_percent", &v);
        double w = json_object_get_double(v);
        if (!(w > 0 && w < 100))
            fail_msg("quarter %zu: %g wt%%", q + 1, w);
    }
    /* The demo's group of the bundled sheet is a round trip of this model
     * (another strip, other seeds, 0.3 wt% specimen scatter): the RMSE is
     * small, and the end of the flow path is richer than the gate. */
    assert_true(json_object_object_get_ex(root, "rmse_wt_percent", &v));
    double rmse = json_object_get_double(v);
    if (!(rmse >= 0 && rmse < 1.5))
        fail_msg("demo RMSE %g wt%% against its round-trip sheet", rmse);
    assert_true(json_object_object_get_ex(root, "end_minus_begin_wt_percent", &v));
    if (!(json_object_get_double(v) > 2.0))
        fail_msg("demo end - begin %g wt%%", json_object_get_double(v));
    json_object_put(root);
    assert_true(exists(csv));

    /* deterministic: the same run again gives the same bytes */
    const char *again = tmp("demo2.json");
    args[3] = again;
    args[5] = tmp("demo2.csv");
    assert_int_equal(run(args), 0);
    static char ta[1 << 15], tb[1 << 15];
    slurp(json, ta, sizeof ta);
    slurp(again, tb, sizeof tb);
    assert_string_equal(ta, tb);
}

static void deterministic_and_seeded(void **state)
{
    (void)state;
    use_dir("deterministic_and_seeded");
    const char *a = tmp("d_a.json"), *b = tmp("d_b.json"), *c = tmp("d_c.json");
    const char *base[] = {"run", fixture("scenes/demo.ini"), "--set", "filler.diameter_um=250",
                          "--set", "geometry.strip_width_mm=0.75", "--quiet", "--json", NULL, NULL,
                          NULL, NULL};
    const char **args = base;
    args[8] = a;
    assert_int_equal(run(args), 0);
    args[8] = b;
    assert_int_equal(run(args), 0);
    args[8] = c;
    args[9] = "--set";
    args[10] = "numerics.seed=2";
    assert_int_equal(run(args), 0);
    char ta[1 << 15], tb[1 << 15], tc[1 << 15];
    slurp(a, ta, sizeof ta);
    slurp(b, tb, sizeof tb);
    slurp(c, tc, sizeof tc);
    assert_true(strlen(ta) > 100);
    assert_string_equal(ta, tb);
    assert_true(strcmp(ta, tc) != 0);
}

/* A bead that leaves the gate past a front still inside the first radius
 * and finds no free spot on its fountain layer waits at its gate exit, in
 * the cavity: it used to go back to its gate position (x < 0) while
 * counted in the melt, and the next field sample failed (found by the
 * validation campaign: 75 um, 40 wt%, 20 cm3/s, seed 11, at t = 0.2 ms). */
static void early_fountain_deferral(void **state)
{
    (void)state;
    use_dir("early_fountain_deferral");
    const char *args[] = {"run", fixture("scenes/plaque_20cm3s.ini"), "--quiet",
                          "--set", "filler.weight_percent=40", "--set", "filler.diameter_um=75",
                          "--set", "geometry.strip_width_mm=0.2", "--set", "numerics.seed=11",
                          "--set", "numerics.end_time_s=0.001", NULL};
    if (run(args) != 0)
        fail_msg("stderr: %s", err_text);
    /* Fountain moves before the front is a radius past the shoulder (the
     * cavity wall at x = 0 outside the gate opening) stay out of it: a
     * layer outside the opening used to be put a few um into the cavity,
     * inside the shoulder, or held there by a deferral (up to 47 % of d
     * at 250 um, 40 wt%, seed 13, within the first 0.4 ms). */
    const char *json = tmp("early.json");
    const char *big[] = {"run", fixture("scenes/plaque_20cm3s.ini"), "--quiet",
                         "--set", "filler.weight_percent=40", "--set", "filler.diameter_um=250",
                         "--set", "geometry.strip_width_mm=0.75", "--set", "numerics.seed=13",
                         "--set", "numerics.end_time_s=0.002", "--json", json, NULL};
    if (run(big) != 0)
        fail_msg("stderr: %s", err_text);
    json_object *root = json_object_from_file(json), *pa, *v;
    assert_non_null(root);
    assert_true(json_object_object_get_ex(root, "particles", &pa));
    assert_true(json_object_object_get_ex(pa, "max_wall_overlap_ratio", &v));
    if (json_object_get_double(v) > 0.01)
        fail_msg("wall overlap %.3f of d", json_object_get_double(v));
    assert_true(json_object_object_get_ex(pa, "fountain_moves", &v));
    assert_true(json_object_get_int64(v) > 100); /* the early fountain was exercised */
    json_object_put(root);
}

/* SIGINT during a run: it stops at the next step, says where, writes
 * nothing (no JSON, no temporary file) and exits 130. The demo runs for
 * tens of seconds; the signal comes after one. */
static void interrupted_run(void **state)
{
    (void)state;
    use_dir("interrupted_run");
    char out[1200], err[1200];
    snprintf(out, sizeof out, "%s/stdout", test_dir);
    snprintf(err, sizeof err, "%s/stderr", test_dir);
    const char *json = tmp("out.json");
    pid_t pid = fork();
    if (pid == 0) {
        if (!freopen(out, "w", stdout) || !freopen(err, "w", stderr))
            _exit(127);
        execl(moldseg, moldseg, "run", fixture("scenes/demo.ini"), "--json", json, (char *)NULL);
        _exit(127);
    }
    sleep(1);
    kill(pid, SIGINT);
    int st = 0;
    waitpid(pid, &st, 0);
    slurp(err, err_text, sizeof err_text);
    assert_true(WIFEXITED(st));
    assert_int_equal(WEXITSTATUS(st), 130);
    assert_err_has("stopped (signal 2) at t = ");
    assert_err_has("nothing was written");
    DIR *dir = opendir(test_dir);
    for (struct dirent *de; dir && (de = readdir(dir));)
        if (strncmp(de->d_name, "out.json", 8) == 0)
            fail_msg("left behind: %s", de->d_name);
    if (dir)
        closedir(dir);
}

static void dry_run_burnoff_compare(void **state)
{
    (void)state;
    use_dir("dry_run_burnoff_compare");
    const char *json = tmp("plan.json");
    const char *dry[] = {"run", fixture("scenes/demo.ini"), "--dry-run", "--json", json, NULL};
    assert_int_equal(run(dry), 0);
    assert_true(tu_contains(out_text, "expected beads"));
    assert_true(tu_contains(out_text, "steps"));
    json_object *root = json_object_from_file(json), *v;
    assert_non_null(root);
    const char *keys[] = {"volume_fraction", "particle_mass_kg", "characteristic_speed_m_s",
                          "stiffness_N_m", "time_step_s", "strip_width_m", "expected_particles",
                          "steps", "planned_bead_steps"};
    /* the dry run estimates the run time from the planned bead-steps */
    assert_true(tu_contains(out_text, "bead-steps planned a seed x "));
    assert_true(tu_contains(out_text, "likely high"));
    assert_true(tu_contains(out_text, " s CPU a seed"));
    for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++)
        if (!json_object_object_get_ex(root, keys[k], &v))
            fail_msg("plan JSON lacks %s", keys[k]);
    json_object_put(root);

    const char *bo[] = {"burnoff", fixture("burnoff/plaque_20cm3s.csv"), NULL};
    assert_int_equal(run(bo), 0);
    assert_true(tu_contains(out_text, "mean wt%"));

    /* compare a result of its own (a short run: 250 um beads, 0.75 mm strip) */
    const char *res = tmp("result.json");
    const char *short_run[] = {"run", fixture("scenes/demo.ini"), "--set",
                               "filler.diameter_um=250", "--set", "geometry.strip_width_mm=0.75",
                               "--quiet", "--json", res, NULL};
    assert_int_equal(run(short_run), 0);
    /* the plan's bead-steps are those the run counts, within 2 % */
    const char *plan250 = tmp("plan250.json");
    const char *dry250[] = {"run", fixture("scenes/demo.ini"), "--set", "filler.diameter_um=250",
                            "--set", "geometry.strip_width_mm=0.75", "--dry-run", "--json",
                            plan250, NULL};
    assert_int_equal(run(dry250), 0);
    json_object *pj = json_object_from_file(plan250), *rj = json_object_from_file(res), *pv, *pf;
    assert_true(pj && rj && json_object_object_get_ex(pj, "planned_bead_steps", &pv));
    assert_true(json_object_object_get_ex(rj, "performance", &pf) &&
                json_object_object_get_ex(pf, "bead_steps", &v));
    double planned = json_object_get_double(pv), counted = (double)json_object_get_int64(v);
    if (!(fabs(planned - counted) < 0.02 * counted))
        fail_msg("planned %.4g bead-steps, the run counted %.4g", planned, counted);
    json_object_put(pj);
    json_object_put(rj);
    const char *cmp[] = {"compare", res, fixture("burnoff/plaque_20cm3s.csv"), NULL};
    assert_int_equal(run(cmp), 0);
    assert_true(tu_contains(out_text, "RMSE (Eq. 3) over 4 quarters"));
    /* the group named on the command line: the sheet has no 5 cm3/s group */
    const char *cmp5[] = {"compare", res, fixture("burnoff/plaque_20cm3s.csv"), "--rate", "5",
                          NULL};
    assert_int_equal(run(cmp5), 2);
    assert_err_has("plaque_20cm3s.csv: none of the sheet's groups match mixture '25wt%-125um' "
                   "and rate 5 cm3/s");

    const char *helps[][3] = {{"--help", NULL}, {"run", "--help"}, {"burnoff", "--help"},
                              {"compare", "--help"}, {"--version", NULL}};
    for (size_t i = 0; i < 5; i++) {
        const char *h[] = {helps[i][0], helps[i][1], NULL};
        assert_int_equal(run(h), 0);
        if (i == 1) /* the scene keys with their units and ranges */
            assert_true(tu_contains(out_text, "  [geometry] length_mm: flow length L (80); mm, > 0\n") &&
                        tu_contains(out_text, "  [numerics] seeds: runs with seeds seed, seed + 1, "
                                              "...: mean and standard error over them (1); >= 1 "
                                              "and <= 1000, whole\n"));
    }
}

/* A scene in the temp folder pointing at the bundled export, with extra
 * lines. */
static const char *scene_with(const char *name, const char *extra, const char *velocity)
{
    char text[4096];
    snprintf(text, sizeof text,
             "[export]\nfile = %s\nfile = %s\nfile = %s\n[filler]\nweight_percent = 25\n"
             "diameter_um = 250\n[geometry]\nstrip_width_mm = 0.75\n%s",
             fixture("plaque_20cm3s/fill_time.csv"),
             velocity ? velocity : fixture("plaque_20cm3s/velocity.csv"),
             fixture("plaque_20cm3s/frozen.csv"), extra);
    return write_file(name, text);
}

/* The same case from CSV, Moldflow XML + Patran, and HDF5 (bundled, and
 * converted here) gives the same report, byte for byte. */
static void formats_give_identical_reports(void **state)
{
    (void)state;
    use_dir("formats_give_identical_reports");
    char text[4096];
    const char *d = fixture("plaque_20cm3s");
    const char *common = "[filler]\nweight_percent = 25\ndiameter_um = 250\n[geometry]\n"
                         "strip_width_mm = 0.75\n[process]\ninjection_rate_cm3_s = 20\n";
    snprintf(text, sizeof text, "[export]\nfile = %s/fill_time.csv\nfile = %s/velocity.csv\n"
                                "file = %s/frozen.csv\n%s", d, d, d, common);
    const char *s_csv = write_file("f_csv.ini", text);
    snprintf(text, sizeof text, "[export]\nfile = %s/plaque.pat\nfile = %s/fill_time.xml\n"
                                "file = %s/velocity.xml\nfile = %s/frozen.xml\n"
                                "file = %s/temperature.xml\n%s", d, d, d, d, d, common);
    const char *s_xml = write_file("f_xml.ini", text);
    snprintf(text, sizeof text, "[export]\nfile = %s/plaque.h5\n%s", d, common);
    const char *s_h5 = write_file("f_h5.ini", text);
    char conv[1024];
    snprintf(conv, sizeof conv, "%s", tmp("conv.h5"));
    char pat[1024], fx[1024], vx[1024], zx[1024];
    snprintf(pat, sizeof pat, "%s/plaque.pat", d);
    snprintf(fx, sizeof fx, "%s/fill_time.xml", d);
    snprintf(vx, sizeof vx, "%s/velocity.xml", d);
    snprintf(zx, sizeof zx, "%s/frozen.xml", d);
    const char *cv[] = {"convert", pat, fx, vx, zx, "-o", conv, NULL};
    assert_int_equal(run(cv), 0);
    assert_err_has("81 stations along x (midplane mesh)");
    snprintf(text, sizeof text, "[export]\nfile = %s\n%s", conv, common);
    const char *s_conv = write_file("f_conv.ini", text);
    const char *scenes[] = {s_csv, s_xml, s_h5, s_conv};
    static char first[1 << 15], other[1 << 15];
    for (int k = 0; k < 4; k++) {
        const char *json = tmp(k ? "f_other.json" : "f_first.json");
        const char *args[] = {"run", scenes[k], "--json", json, "--quiet", NULL};
        if (run(args) != 0)
            fail_msg("%s: %s", scenes[k], err_text);
        slurp(json, k ? other : first, sizeof first);
        if (k)
            assert_string_equal(first, other);
    }
    /* inspect reads every bundled file */
    const char *files[] = {"plaque.pat", "fill_time.xml", "velocity.xml", "frozen.xml",
                           "temperature.xml", "plaque.h5", "velocity.csv", "temperature.csv"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        char p[1024];
        snprintf(p, sizeof p, "%s/%s", d, files[i]);
        const char *args[] = {"inspect", p, NULL};
        if (run(args) != 0)
            fail_msg("inspect %s: %s", files[i], err_text);
    }
    assert_true(tu_contains(out_text, "columns:"));
}

/* A JSON output's value at key path "a.b" as text ("" when absent). */
static const char *json_text(const char *path, const char *k1, const char *k2)
{
    static char buf[256];
    buf[0] = '\0';
    json_object *root = json_object_from_file(path), *a = NULL, *b = NULL;
    if (root && json_object_object_get_ex(root, k1, &a) &&
        (!k2 || json_object_object_get_ex(a, k2, &b)))
        snprintf(buf, sizeof buf, "%s", json_object_get_string(k2 ? b : a));
    json_object_put(root);
    return buf;
}

/* Exports written by the fixture tool (tools/thermal_fill, a coarse plaque
 * at 20 cm3/s) with shear rate and viscosity: the XML with its result
 * names in Chinese and German gives the English XML's report byte for
 * byte, so do the CSV tables and the converted cache (the shear rate and
 * viscosity round-trip through it); the capture's shear rate is then the
 * exported one, and without that file it is derived (and said so). */
static void localized_names_and_extra_quantities(void **state)
{
    (void)state;
    use_dir("localized_names_and_extra_quantities");
    const char *langs[] = {"en", "zh-de"};
    char dir[2][1200];
    for (int k = 0; k < 2; k++) {
        snprintf(dir[k], sizeof dir[k], "%s", tmp(langs[k]));
        const char *tf[] = {"--rate", "20", "--out", dir[k], "--extras", "--names", langs[k],
                            "--nx", "21", "--nz", "6", "--frames", "10", NULL};
        if (run_prog(thermal_fill, tf) != 0)
            fail_msg("thermal_fill: %s", err_text);
    }
    char text[1 << 13];
    slurp(tmp("zh-de/velocity.xml"), text, sizeof text);
    assert_true(tu_contains(text, "<Dataset Name=\"速度\" ID=\"1750\">"));
    slurp(tmp("zh-de/fill_time.xml"), text, sizeof text);
    assert_true(tu_contains(text, "<Dataset Name=\"Füllzeit\" ID=\"1610\">"));
    const char *common = "[filler]\nweight_percent = 25\ndiameter_um = 250\n[geometry]\n"
                         "strip_width_mm = 0.75\n[process]\ninjection_rate_cm3_s = 20\n"
                         "[numerics]\nscheme = stokes\nend_time_s = 0.4\n";
    const char *xml_files = "file = %s/plaque.pat\nfile = %s/fill_time.xml\nfile = %s/velocity.xml\n"
                            "file = %s/frozen.xml\nfile = %s/shear_rate.xml\n"
                            "file = %s/viscosity.xml\n";
    static char files[1 << 15], scene[1 << 16];
    const char *scenes[4];
    for (int k = 0; k < 2; k++) {
        snprintf(files, sizeof files, xml_files, dir[k], dir[k], dir[k], dir[k], dir[k], dir[k]);
        snprintf(scene, sizeof scene, "[export]\n%s%s", files, common);
        scenes[k] = write_file(k ? "zh.ini" : "en.ini", scene);
    }
    snprintf(scene, sizeof scene,
             "[export]\nfile = %s/fill_time.csv\nfile = %s/velocity.csv\nfile = %s/frozen.csv\n"
             "file = %s/shear_rate.csv\nfile = %s/viscosity.csv\n%s",
             dir[0], dir[0], dir[0], dir[0], dir[0], common);
    scenes[2] = write_file("csv.ini", scene);
    /* the cache of the localized XML (convert keeps every quantity) */
    char cache[1200];
    snprintf(cache, sizeof cache, "%s", tmp("zh.h5"));
    static char p[6][1300];
    const char *names[] = {"plaque.pat", "fill_time.xml", "velocity.xml", "frozen.xml",
                           "shear_rate.xml", "viscosity.xml"};
    for (int i = 0; i < 6; i++)
        snprintf(p[i], sizeof p[i], "%s/%s", dir[1], names[i]);
    const char *cv[] = {"convert", p[0], p[1], p[2], p[3], p[4], p[5], "-o", cache, NULL};
    if (run(cv) != 0)
        fail_msg("convert: %s", err_text);
    assert_true(tu_contains(out_text, "frozen fraction, shear rate, viscosity"));
    snprintf(scene, sizeof scene, "[export]\nfile = %s\n%s", cache, common);
    scenes[3] = write_file("h5.ini", scene);
    static char first[1 << 15], other[1 << 15];
    for (int k = 0; k < 4; k++) {
        const char *json = tmp(k ? "other.json" : "first.json");
        const char *args[] = {"run", scenes[k], "--json", json, "--quiet", NULL};
        if (run(args) != 0)
            fail_msg("%s: %s", scenes[k], err_text);
        assert_string_equal(json_text(json, "shear_rate_source", NULL), "exported");
        assert_string_equal(json_text(json, "viscosity_source", NULL), "exported");
        slurp(json, k ? other : first, sizeof first);
        if (k && strcmp(first, other) != 0)
            fail_msg("%s: a report other than the English XML's", scenes[k]);
    }
    /* inspect says what each localized dataset was taken as, and why */
    const char *in[] = {"inspect", p[2], p[4], NULL};
    assert_int_equal(run(in), 0);
    assert_true(tu_contains(out_text, "read as the velocity (by its ID)"));
    assert_true(tu_contains(out_text, "read as the shear rate (by its ID)"));
    /* without the shear-rate table the rate is derived from the velocity */
    snprintf(scene, sizeof scene,
             "[export]\nfile = %s/fill_time.csv\nfile = %s/velocity.csv\nfile = %s/frozen.csv\n%s",
             dir[0], dir[0], dir[0], common);
    const char *plain = write_file("plain.ini", scene), *json = tmp("plain.json");
    const char *dry[] = {"run", plain, "--dry-run", "--json", json, NULL};
    assert_int_equal(run(dry), 0);
    assert_true(tu_contains(out_text, "shear rate derived from the velocity profile"));
}

/* The bundled plaque export rewritten by tools/foreign_csv in two foreign
 * layouts (long with ';', decimal commas and a title block; wide with a
 * column per layer, tab separated) gives our own CSV's report byte for
 * byte. */
static void foreign_csv_gives_our_result(void **state)
{
    (void)state;
    use_dir("foreign_csv_gives_our_result");
    const char *scenes[] = {"scenes/plaque_20cm3s.ini", "scenes/foreign_long_semicolon.ini",
                            "scenes/foreign_wide_tab.ini"};
    static char first[1 << 15], other[1 << 15];
    for (int k = 0; k < 3; k++) {
        const char *json = tmp(k ? "other.json" : "first.json");
        const char *args[] = {"run", fixture(scenes[k]), "--json", json, "--quiet",
                              "--set", "case.name=same", "--set", "filler.weight_percent=25",
                              "--set", "filler.diameter_um=250", "--set",
                              "geometry.strip_width_mm=0.75", "--set", "numerics.scheme=stokes",
                              "--set", "numerics.end_time_s=0.3", NULL};
        if (run(args) != 0)
            fail_msg("%s: %s", scenes[k], err_text);
        slurp(json, k ? other : first, sizeof first);
        if (k && strcmp(first, other) != 0)
            fail_msg("%s: a report other than our own CSV's", scenes[k]);
    }
}

/* inspect checks each file as run would: every problem listed with
 * file:line after the description, the later files still inspected, exit
 * 2; the bundled exports have none (formats_give_identical_reports). */
static void inspect_lists_every_problem(void **state)
{
    (void)state;
    use_dir("inspect_lists_every_problem");
    const char *csv = write_file("bad_u.csv", "time_s,node,x_mm,zeta,u_m_s\n0,1,0,-1,abc\n"
                                              "0,1,0,1,2\n0.5,1,0,-1,1\n0.5,1,0,-1,1\n"
                                              "0.2,1,0,1,1\n0.5,2,10,1.5,1\n");
    const char *frz = write_file("bad_f.csv", "time_s,node,x_km,frozen_fraction\n0,1,0,2\n");
    /* a cache with damaged frames: bytes flipped inside the velocity values */
    char cache[1300];
    snprintf(cache, sizeof cache, "%s", tmp("flipped.h5"));
    static char buf[1 << 20];
    FILE *fp = fopen(fixture("plaque_20cm3s/plaque.h5"), "rb");
    size_t n = fread(buf, 1, sizeof buf, fp);
    fclose(fp);
    assert_true(n > 600001);
    buf[400000] ^= 0x5a;
    buf[600000] ^= 0x5a;
    fp = fopen(cache, "wb");
    fwrite(buf, 1, n, fp);
    fclose(fp);
    const char *args[] = {"inspect", csv, frz, fixture("plaque_20cm3s/fill_time.csv"), cache,
                          NULL};
    assert_int_equal(run(args), 2);
    const char *want[] = {
        "u_m_s                  1 .. 2",                           /* the description stays */
        "PROBLEM: ", "bad_u.csv:2: column 'u_m_s': 'abc' is not a number",
        "bad_u.csv:5: duplicate row: node 1 at the same time, x and zeta (line 4)",
        "bad_u.csv:6: time 0.2 s comes after 0.5 s (line 4)",
        "bad_u.csv:7: column 'zeta': 1.5 is outside [-1, 1]",
        "bad_f.csv:1: column 'x_km': unknown length unit 'km'",
        "fill_time.csv: CSV table",                                 /* the next files too */
        "flipped.h5: cannot read frame"};
    for (size_t i = 0; i < sizeof want / sizeof want[0]; i++)
        if (!tu_contains(out_text, want[i]))
            fail_msg("inspect output lacks '%s':\n%s", want[i], out_text);
    assert_err_has("bad_u.csv: 4 problems that run would refuse (listed above)");
    assert_err_has("flipped.h5: ");
    assert_true(!tu_contains(err_text, "fill_time.csv"));
}

/* Run moldseg with its stderr on a terminal (a pty); what the terminal
 * showed goes to out (n bytes), stdout to the test's folder. */
static int run_on_tty(const char *const *args, char *out, size_t n)
{
    int master, slave;
    if (openpty(&master, &slave, NULL, NULL, NULL) != 0)
        fail_msg("openpty failed");
    char path[1200];
    snprintf(path, sizeof path, "%s/tty_stdout", test_dir);
    pid_t pid = fork();
    if (pid == 0) {
        close(master);
        if (!freopen(path, "w", stdout) || dup2(slave, 2) < 0)
            _exit(127);
        const char *argv[64] = {moldseg};
        for (int i = 0; args[i] && i < 62; i++)
            argv[i + 1] = args[i];
        execv(moldseg, (char *const *)argv);
        _exit(127);
    }
    close(slave);
    size_t got = 0;
    for (;;) { /* until the child's side closes (EIO on Linux) */
        ssize_t r = read(master, out + got, n - 1 - got);
        if (r <= 0)
            break;
        got += (size_t)r;
        if (got == n - 1)
            got = 0; /* keep reading; only the end matters */
    }
    out[got] = '\0';
    close(master);
    int st = 0;
    waitpid(pid, &st, 0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* A progress line (simulated time / end time, beads, bead-steps/s, time
 * left; for convert what is read or written) on a terminal only: not when
 * stderr is a file, not with --quiet. */
static void progress_line_on_a_terminal_only(void **state)
{
    (void)state;
    use_dir("progress_line_on_a_terminal_only");
    const char *args[] = {"run", fixture("scenes/demo.ini"), "--set", "numerics.end_time_s=0.05",
                          "--set", "numerics.scheme=stokes", NULL};
    static char tty[1 << 16];
    assert_int_equal(run_on_tty(args, tty, sizeof tty), 0);
    if (!tu_contains(tty, "\rmoldseg: t = ") || !tu_contains(tty, " / 0.05 s (") ||
        !tu_contains(tty, " beads, ") || !tu_contains(tty, " M bead-steps/s, ") ||
        !tu_contains(tty, " left"))
        fail_msg("no progress line on the terminal: '%s'", tty);
    assert_true(tu_contains(tty, "ns CPU per bead-step")); /* the summary after it */
    const char *quiet[] = {"run", fixture("scenes/demo.ini"), "--set", "numerics.end_time_s=0.05",
                           "--set", "numerics.scheme=stokes", "--quiet", NULL};
    assert_int_equal(run_on_tty(quiet, tty, sizeof tty), 0);
    assert_true(!tu_contains(tty, "moldseg: t = "));
    assert_int_equal(run(args), 0); /* stderr a file */
    assert_true(!tu_contains(err_text, "moldseg: t = ") && !tu_contains(err_text, "\r"));
    /* convert: what it reads and writes, on a terminal only */
    char fx[1100], vx[1100], pat[1100];
    snprintf(pat, sizeof pat, "%s", fixture("plaque_20cm3s/plaque.pat"));
    snprintf(fx, sizeof fx, "%s", fixture("plaque_20cm3s/fill_time.xml"));
    snprintf(vx, sizeof vx, "%s", fixture("plaque_20cm3s/velocity.xml"));
    const char *cv[] = {"convert", pat, fx, vx, "-o", tmp("p.h5"), NULL};
    assert_int_equal(run_on_tty(cv, tty, sizeof tty), 0);
    if (!tu_contains(tty, "\rmoldseg: reading ") || !tu_contains(tty, "fill_time.xml 0 %"))
        fail_msg("no progress line from convert on the terminal: '%s'", tty);
    const char *cvq[] = {"convert", pat, fx, vx, "-o", tmp("q.h5"), "--quiet", NULL};
    assert_int_equal(run_on_tty(cvq, tty, sizeof tty), 0);
    assert_true(!tu_contains(tty, "moldseg: reading "));
    assert_int_equal(run(cv), 0);
    assert_true(!tu_contains(err_text, "moldseg: reading ") && !tu_contains(err_text, "\r"));
}

static void bad_input(void **state)
{
    (void)state;
    use_dir("bad_input");
    /* usage */
    const char *none[] = {"run", NULL};
    assert_int_equal(run(none), 2);
    const char *unk[] = {"frobnicate", NULL};
    assert_int_equal(run(unk), 2);
    const char *opt[] = {"run", fixture("scenes/demo.ini"), "--bogus", NULL};
    assert_int_equal(run(opt), 2);

    /* scene */
    const char *s1 = scene_with("bad1.ini", "[numerics]\nthetta = 1\n", NULL);
    const char *a1[] = {"run", s1, NULL};
    assert_int_equal(run(a1), 2);
    assert_err_has("bad1.ini:11: unknown key 'thetta' in [numerics]");
    const char *a2[] = {"run", fixture("scenes/demo.ini"), "--set", "filler.weight_percent=abc", NULL};
    assert_int_equal(run(a2), 2);
    assert_err_has("--set 'filler.weight_percent=abc'");
    const char *s2 = scene_with("bad_map.ini", "[export]\nmap = Skin\n", NULL);
    const char *a2m[] = {"run", s2, "--dry-run", NULL};
    assert_int_equal(run(a2m), 2);
    assert_err_has("bad_map.ini:11: [export] map = Skin: expected NAME=QUANTITY, QUANTITY one of "
                   "fill_time, velocity, frozen, shear_rate, viscosity, temperature");

    /* outputs are checked before any work: the scene's own export file
     * named as --json is refused at once and left as it was (a run would
     * otherwise step the whole demo first), and a directory is not
     * replaced */
    char export_csv[4096];
    snprintf(export_csv, sizeof export_csv, "%s", fixture("plaque_20cm3s/velocity.csv"));
    struct stat before, after;
    assert_int_equal(stat(export_csv, &before), 0);
    const char *o1[] = {"run", fixture("scenes/demo.ini"), "--json", export_csv, NULL};
    assert_int_equal(run(o1), 2);
    assert_err_has("it would be overwritten");
    assert_int_equal(stat(export_csv, &after), 0);
    assert_true(after.st_size == before.st_size && after.st_mtime == before.st_mtime);
    const char *o2[] = {"run", fixture("scenes/demo.ini"), "--csv", tmp(""), NULL};
    assert_int_equal(run(o2), 2);
    assert_err_has("is a directory");
    const char *o3[] = {"convert", export_csv, "-o", export_csv, NULL};
    assert_int_equal(run(o3), 2);
    assert_err_has("it would be overwritten");

    /* the contact benchmark is a tool of its own (tools/bench/contact), no command */
    const char *b1[] = {"bench", "contact", NULL};
    assert_int_equal(run(b1), 2);
    assert_err_has("moldseg: unknown command 'bench'");

    /* options: one parser each for --rate (run, compare) and --map */
    const char *r1[] = {"run", fixture("scenes/demo.ini"), "--rate", "fast", NULL};
    assert_int_equal(run(r1), 2);
    assert_err_has("moldseg run: --rate needs a positive number (cm3/s) (see moldseg run --help)");
    const char *r2[] = {"compare", "a.json", "b.csv", "--rate", "0", NULL};
    assert_int_equal(run(r2), 2);
    assert_err_has("moldseg compare: --rate needs a positive number (cm3/s) (see moldseg compare "
                   "--help)");
    const char *m1[] = {"convert", "in.xml", "-o", tmp("never0.h5"), "--map", "Skin=skin", NULL};
    assert_int_equal(run(m1), 2);
    assert_err_has("moldseg convert: map = Skin=skin: expected NAME=QUANTITY, QUANTITY one of "
                   "fill_time, velocity, frozen, shear_rate, viscosity, temperature (see moldseg "
                   "convert --help)");
    assert_false(exists(tmp("never0.h5")));

    /* importer: a bad number in the velocity table */
    const char *vel =
        write_file("vel_bad.csv", "time_s,node,x_mm,zeta,u_m_s\n0,1,0,-1,0\n0,1,0,1,abc\n");
    const char *s3 = scene_with("bad3.ini", "", vel);
    const char *a3[] = {"run", s3, "--json", tmp("never1.json"), NULL};
    assert_int_equal(run(a3), 2);
    assert_err_has("vel_bad.csv:3: column 'u_m_s': 'abc' is not a number");
    assert_false(exists(tmp("never1.json")));

    /* field cache / plan: the export does not carry the scene's rate */
    const char *s4 = scene_with("bad4.ini", "[process]\ninjection_rate_cm3_s = 30\n", NULL);
    const char *a4[] = {"run", s4, "--dry-run", NULL};
    assert_int_equal(run(a4), 2);
    assert_err_has("the scene's injection rate is 30 cm3/s");

    /* DEM: an unstable step is refused before stepping (it used to run
     * until a bead was lost, exit 1), no output written */
    const char *a5[] = {"run",   s4, "--set", "process.injection_rate_cm3_s=20", "--set",
                        "numerics.stiffness_N_m=1e4", "--set", "numerics.time_step_s=2e-4",
                        "--json", tmp("never2.json"), NULL};
    assert_int_equal(run(a5), 2);
    assert_err_has("is above the stable step sqrt(m/k)");
    assert_false(exists(tmp("never2.json")));

    /* burnoff */
    const char *sheet = write_file("sheet_bad.csv", "sample,quarter,m_cup,m_sample_cup,m_ash\n"
                                                    "a,1,20,22,20.5\nb,2,20,22,19\n");
    const char *a6[] = {"burnoff", sheet, NULL};
    assert_int_equal(run(a6), 2);
    assert_err_has("sheet_bad.csv:3: m_ash 19 g is below m_cup 20 g");
    const char *a7[] = {"burnoff", sheet, "--skip-bad-rows", NULL};
    assert_int_equal(run(a7), 0);
    assert_err_has("skipped");
    const char *a8[] = {"run", fixture("scenes/demo.ini"), "--measured", sheet, "--json",
                        tmp("never3.json"), NULL};
    assert_int_equal(run(a8), 2);
    assert_err_has("sheet_bad.csv:3: m_ash 19 g is below m_cup 20 g");
    assert_false(exists(tmp("never3.json")));

    /* Moldflow XML: a broken file names its line; convert leaves no file */
    const char *bad_xml = write_file("broken.xml",
                                     "<?xml version=\"1.0\"?>\n<MoldflowXMLDocument>\n"
                                     "<Dataset Name=\"Fill time\" ID=\"1\">\n");
    char pat[1024];
    snprintf(pat, sizeof pat, "%s", fixture("plaque_20cm3s/plaque.pat"));
    const char *a10[] = {"convert", pat, bad_xml, "-o", tmp("never4.h5"), NULL};
    assert_int_equal(run(a10), 2);
    assert_err_has("broken.xml:3: not well-formed XML: ");
    assert_false(exists(tmp("never4.h5")));
    const char *a11[] = {"inspect", write_file("junk.h5", "\x89HDF\r\n\x1a\nnot really"), NULL};
    assert_int_equal(run(a11), 2);
    assert_err_has("junk.h5: cannot open the HDF5 file");

    /* compare */
    const char *res = write_file("res_bad.json", "{\"quarters\": 3}");
    const char *a9[] = {"compare", res, fixture("burnoff/plaque_20cm3s.csv"), NULL};
    assert_int_equal(run(a9), 2);
    assert_err_has("res_bad.json: no 'quarters' array of 4 entries");
}

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: test_cli MOLDSEG FIXTURES THERMAL_FILL\n");
        return 2;
    }
    static char bin[4096], fix[4096], tf[4096];
    if (!realpath(argv[1], bin) || !realpath(argv[2], fix) || !realpath(argv[3], tf)) {
        fprintf(stderr, "test_cli: %s, %s or %s not found\n", argv[1], argv[2], argv[3]);
        return 2;
    }
    moldseg = bin;
    fixtures = fix;
    thermal_fill = tf;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(demo_runs),
        cmocka_unit_test(deterministic_and_seeded),
        cmocka_unit_test(early_fountain_deferral),
        cmocka_unit_test(interrupted_run),
        cmocka_unit_test(dry_run_burnoff_compare),
        cmocka_unit_test(formats_give_identical_reports),
        cmocka_unit_test(localized_names_and_extra_quantities),
        cmocka_unit_test(foreign_csv_gives_our_result),
        cmocka_unit_test(inspect_lists_every_problem),
        cmocka_unit_test(progress_line_on_a_terminal_only),
        cmocka_unit_test(bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
