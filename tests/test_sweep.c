/* Campaigns end to end (moldseg sweep / merge): shards merged give the bytes
 * of one process, case means are those of `run` with the same seeds, and
 * bad campaigns and bad shard sets are refused by name. */
#include "testutil.h"

#include "cli_testutil.h"

#include "moldseg/moldseg.h"

#include <json-c/json.h>

static int same_file(const char *a, const char *b)
{
    static char x[1 << 18], y[1 << 18];
    slurp(a, x, sizeof x);
    slurp(b, y, sizeof y);
    return x[0] && strcmp(x, y) == 0;
}

/* The bundled small campaign: 2 rates x 2 fillers x 2 seeds. */
static void sweep_equals_merged_shards(void **state)
{
    (void)state;
    use_dir("merged");
    const char *camp = fixture("campaigns/small.ini");
    const char *whole[] = {"sweep", camp, "--jobs", "2", "--quiet", "--csv", tmp("whole.csv"),
                           "--json", tmp("whole.json"), "--out", tmp("whole_jobs.json"), NULL};
    assert_int_equal(run(whole), 0);
    assert_true(tu_contains(out_text, "20/250um-40wt"));
    for (int i = 1; i <= 3; i++) {
        char shard[16], out[32];
        snprintf(shard, sizeof shard, "%d/3", i);
        snprintf(out, sizeof out, "shard%d.json", i);
        /* shard 2 with two threads in each job: the same bytes */
        const char *a[] = {"sweep", camp, "--shard", shard, "--jobs", "1", "--out", tmp(out),
                           "--quiet", "--job-threads", i == 2 ? "2" : "1", NULL};
        assert_int_equal(run(a), 0);
    }
    /* any order of the shards */
    const char *m[] = {"merge", tmp("shard3.json"), tmp("shard1.json"), tmp("shard2.json"),
                       "--csv", tmp("merged.csv"), "--json", tmp("merged.json"), "--plot",
                       tmp("campaign.png"), NULL};
    assert_int_equal(run(m), 0);
    /* the summary plot: a PNG (its contents are test_plot's) */
    static char png[16];
    FILE *fp = fopen(tmp("campaign.png"), "rb");
    assert_non_null(fp);
    assert_int_equal(fread(png, 1, 8, fp), 8);
    fclose(fp);
    assert_memory_equal(png, "\x89PNG\r\n\x1a\n", 8);
    assert_true(same_file(tmp("whole.csv"), tmp("merged.csv")));
    assert_true(same_file(tmp("whole.json"), tmp("merged.json")));
    /* every job says how many of its bead-steps met the frozen surface
     * right after a step that read no frozen fraction: none */
    json_object *wj = json_object_from_file(tmp("whole_jobs.json")), *jobs, *sm;
    assert_non_null(wj);
    assert_true(json_object_object_get_ex(wj, "jobs", &jobs));
    assert_true(json_object_array_length(jobs) > 0);
    for (size_t k = 0; k < json_object_array_length(jobs); k++) {
        assert_true(json_object_object_get_ex(json_object_array_get_idx(jobs, k),
                                              "surface_misses", &sm));
        assert_int_equal(json_object_get_int64(sm), 0);
        /* a jobs file of an earlier version has none: it reads as 0 */
        json_object_object_del(json_object_array_get_idx(jobs, k), "surface_misses");
    }
    assert_int_equal(json_object_to_file(tmp("old_jobs.json"), wj), 0);
    json_object_put(wj);
    const char *mo[] = {"merge", tmp("old_jobs.json"), "--csv", tmp("old.csv"), NULL};
    assert_int_equal(run(mo), 0);
    assert_true(same_file(tmp("whole.csv"), tmp("old.csv")));
    /* the whole campaign's jobs are a set of one shard */
    const char *m1[] = {"merge", tmp("whole_jobs.json"), "--csv", tmp("one.csv"), NULL};
    assert_int_equal(run(m1), 0);
    assert_true(same_file(tmp("whole.csv"), tmp("one.csv")));

    /* a case's mean quarters are those of `run` with the same seeds */
    const char *r[] = {"run", fixture("scenes/plaque_20cm3s.ini"), "--quiet",
                       "--set", "numerics.scheme=stokes", "--set", "geometry.strip_width_mm=0.75",
                       "--set", "filler.diameter_um=250", "--set", "filler.weight_percent=40",
                       "--set", "numerics.seed=11", "--set", "numerics.seeds=2",
                       "--json", tmp("run.json"), NULL};
    assert_int_equal(run(r), 0);
    json_object *rj = json_object_from_file(tmp("run.json"));
    json_object *sj = json_object_from_file(tmp("whole.json"));
    assert_non_null(rj);
    assert_non_null(sj);
    json_object *cases, *c = NULL, *v, *rq, *sq;
    assert_true(json_object_object_get_ex(sj, "cases", &cases));
    for (size_t k = 0; k < json_object_array_length(cases); k++) {
        json_object *e = json_object_array_get_idx(cases, k);
        json_object_object_get_ex(e, "case", &v);
        if (strcmp(json_object_get_string(v), "20/250um-40wt") == 0)
            c = e;
    }
    assert_non_null(c);
    assert_true(json_object_object_get_ex(rj, "quarters", &rq));
    assert_true(json_object_object_get_ex(c, "quarters", &sq));
    for (size_t q = 0; q < 4; q++) {
        json_object *a, *b;
        json_object_object_get_ex(json_object_array_get_idx(rq, q), "wt_percent", &a);
        json_object_object_get_ex(json_object_array_get_idx(sq, q), "wt_percent_mean", &b);
        assert_near(json_object_get_double(a), json_object_get_double(b), 1e-9);
    }
    /* and the RMSE is that of the mean quarters against the sheet's group */
    const char *cmp[] = {"compare", tmp("run.json"), fixture("burnoff/plaque_20cm3s.csv"),
                         "--mixture", "40wt%-250um", "--rate", "20", NULL};
    assert_int_equal(run(cmp), 0);
    json_object_object_get_ex(c, "rmse_wt_percent", &v);
    char want[64];
    snprintf(want, sizeof want, "%.4f", json_object_get_double(v));
    if (!tu_contains(out_text, want))
        fail_msg("compare says '%s', the sweep's RMSE is %s", out_text, want);
    json_object_put(rj);
    json_object_put(sj);
}

/* A tiny campaign of its own: 2 cases x 1 seed (from `seed`), 20 ms of the
 * fill, and `extra` lines in [campaign]. */
static const char *tiny(const char *name, int seed, const char *extra)
{
    char text[4096];
    snprintf(text, sizeof text,
             "[campaign]\nname = tiny\nscene = %s\nseed = %d\nseeds = 1\n"
             "set = numerics.end_time_s=0.02\nset = numerics.scheme=stokes\n"
             "set = geometry.strip_width_mm=0.75\n%s\n"
             "[axis filler]\n25 = filler.diameter_um=250, filler.weight_percent=25\n"
             "40 = filler.diameter_um=250, filler.weight_percent=40\n",
             fixture("scenes/plaque_20cm3s.ini"), seed, extra);
    return write_file(name, text);
}

static int shard(const char *camp, const char *which, const char *out)
{
    const char *a[] = {"sweep", camp, "--shard", which, "--out", tmp(out), "--quiet", NULL};
    return run(a);
}

static void merge_refusals(void **state)
{
    (void)state;
    use_dir("refusals");
    const char *camp = tiny("tiny.ini", 1, "");
    assert_int_equal(shard(camp, "1/2", "a1.json"), 0);
    assert_int_equal(shard(camp, "2/2", "a2.json"), 0);
    const char *ok[] = {"merge", tmp("a1.json"), tmp("a2.json"), "--csv", tmp("t.csv"), NULL};
    assert_int_equal(run(ok), 0);

    /* incomplete */
    const char *m1[] = {"merge", tmp("a1.json"), "--csv", tmp("no.csv"), NULL};
    assert_int_equal(run(m1), 2);
    assert_err_has("incomplete: 1 of 2 shards given; missing shard 2/2");
    assert_false(exists(tmp("no.csv")));
    /* a shard twice */
    const char *m2[] = {"merge", tmp("a1.json"), tmp("a1.json"), "--csv", tmp("no.csv"), NULL};
    assert_int_equal(run(m2), 2);
    assert_err_has("both are shard 1/2");
    /* shards of another split */
    assert_int_equal(shard(camp, "1/3", "b1.json"), 0);
    const char *m3[] = {"merge", tmp("b1.json"), tmp("a2.json"), NULL};
    assert_int_equal(run(m3), 2);
    assert_err_has("shards of different splits (1/3 and 2/2)");
    /* other seeds */
    const char *seeds = tiny("seeds.ini", 5, "");
    assert_int_equal(shard(seeds, "2/2", "s2.json"), 0);
    const char *m4[] = {"merge", tmp("a1.json"), tmp("s2.json"), NULL};
    assert_int_equal(run(m4), 2);
    assert_err_has("different seeds (1 from 1, and 1 from 5)");
    /* another scene: a key set differently */
    const char *other = tiny("other.ini", 1, "set = material.glass_density_kg_m3=2500");
    assert_int_equal(shard(other, "2/2", "o2.json"), 0);
    const char *m5[] = {"merge", tmp("a1.json"), tmp("o2.json"), NULL};
    assert_int_equal(run(m5), 2);
    assert_err_has("case '25' has different scenes or exports");
    assert_err_has("glass_density_kg_m3");
    /* another moldseg version, a job missing, not a shard at all */
    static char text[1 << 18];
    slurp(tmp("a2.json"), text, sizeof text);
    char *v = strstr(text, "\"moldseg_version\":");
    assert_non_null(v);
    v = strchr(v + 18, '"');
    assert_non_null(v);
    /* the shard names the version and the commit, as --version does:
     * "0.1.0 (21ee617)" ("unknown" outside a git checkout) */
    char ver[128];
    const char *ve = strchr(v + 1, '"');
    assert_non_null(ve);
    snprintf(ver, sizeof ver, "%.*s", (int)(ve - v - 1), v + 1);
    assert_true(strncmp(ver, "0.1.0 (", 7) == 0 && ver[strlen(ver) - 1] == ')' && strlen(ver) > 9);
    const char *vq[] = {"--version", NULL};
    assert_int_equal(run(vq), 0);
    char want[200];
    snprintf(want, sizeof want, "moldseg %s\n", ver);
    assert_string_equal(out_text, want);
    v[1] = '9'; /* "0.1.0 (...)" -> "9.1.0 (...)" */
    write_file("v2.json", text);
    const char *m6[] = {"merge", tmp("a1.json"), tmp("v2.json"), NULL};
    assert_int_equal(run(m6), 2);
    /* both files and both versions, by name */
    char msg[1400];
    snprintf(msg, sizeof msg, "%s (moldseg %s) and %s (moldseg 9%s): shards from different moldseg "
             "versions", tmp("a1.json"), ver, tmp("v2.json"), ver + 1);
    assert_err_has(msg);
    /* the same campaign by the same version but another commit is refused too */
    slurp(tmp("a2.json"), text, sizeof text);
    v = strstr(text, ver);
    assert_non_null(v);
    v[7] = v[7] == 'f' ? 'e' : 'f'; /* the commit's first character */
    write_file("c2.json", text);
    const char *m9[] = {"merge", tmp("a1.json"), tmp("c2.json"), NULL};
    assert_int_equal(run(m9), 2);
    assert_err_has("shards from different moldseg versions");
    json_object *j = json_object_from_file(tmp("a2.json")), *jobs;
    assert_non_null(j);
    assert_true(json_object_object_get_ex(j, "jobs", &jobs));
    assert_int_equal(json_object_array_length(jobs), 1);
    json_object_array_del_idx(jobs, 0, 1);
    json_object_to_file(tmp("j2.json"), j);
    json_object_put(j);
    const char *m7[] = {"merge", tmp("a1.json"), tmp("j2.json"), NULL};
    assert_int_equal(run(m7), 2);
    assert_err_has("job 1 (case '40', seed 1) is missing (an unfinished shard?)");
    /* a job's surface_misses out of range, and not a count */
    const char *bad_misses[] = {"-1", "\"none\""};
    for (int k = 0; k < 2; k++) {
        slurp(tmp("a2.json"), text, sizeof text);
        char *sm = strstr(text, "\"surface_misses\":");
        assert_non_null(sm);
        char *end = sm + strlen("\"surface_misses\":");
        while (*end == ' ')
            end++;
        char edited[sizeof text];
        snprintf(edited, sizeof edited, "%.*s%s%s", (int)(end - text), text, bad_misses[k],
                 end + strspn(end, "0123456789"));
        write_file("m2.json", edited);
        const char *mm[] = {"merge", tmp("a1.json"), tmp("m2.json"), "--csv", tmp("no.csv"), NULL};
        assert_int_equal(run(mm), 2);
        assert_err_has(tmp("m2.json"));
        assert_err_has("surface_misses");
        assert_false(exists(tmp("no.csv")));
    }
    const char *r[] = {"run", fixture("scenes/demo.ini"), "--quiet", "--set",
                       "numerics.end_time_s=0.001", "--json", tmp("result.json"), NULL};
    assert_int_equal(run(r), 0);
    const char *m8[] = {"merge", tmp("a1.json"), tmp("result.json"), NULL};
    assert_int_equal(run(m8), 2);
    assert_err_has("result.json: no text 'format' (is it a moldseg sweep shard?)");
}

/* Bad campaign files: the file and line, or the case, in the message. */
static void campaign_errors(void **state)
{
    (void)state;
    use_dir("campaigns");
    struct {
        const char *text, *want;
    } bad[] = {
        {"[campaign]\nscene = x.ini\n[mesh]\na = 1\n", "bad.ini:3: unknown section [mesh]"},
        {"[axis a]\n; x = filler.diameter_um=250\n[campaign]\nscene = SCENE\n",
         "bad.ini:1: [axis a] has no entries"},
        {"[axis a]\nx = filler.diameter_um=250\n[campaign]\n[axis a]\n",
         "bad.ini:4: [axis a] is given twice (line 1)"},
        {"[campaign]\r\nscene = SCENE\r\n[axis a]\r\n\r\nx = numerics.seeds=3\r\n",
         "bad.ini:5: [axis a] x: numerics.seeds is the campaign's own"},
        {"[campaign]\nset = numerics.seed=4\n", "bad.ini:2: [campaign] set: numerics.seed is "
                                               "the campaign's own"},
        {"[campaign]\nseed = 4294967295\nseeds = 2\n", "goes past the largest seed"},
        {"[campaign]\nscenes = x.ini\n", "bad.ini:2: [campaign] has no key 'scenes'"},
        {"[campaign]\nseeds = 0\n", "bad.ini:2: [campaign] seeds = '0': a whole number 1-1000"},
        {"[campaign]\nseed = 1\nseed = 2\n", "bad.ini:3: [campaign] seed is given twice"},
        {"[campaign]\n[axis a]\nx = 1\nx = 2\n", "bad.ini:4: [axis a] label 'x' is given twice"},
        {"[campaign]\n[axis a]\n\n; c\nx = filler.diameter_um\n",
         "bad.ini:5: [axis a] x: 'filler.diameter_um' is not scene=PATH"},
        {"[axis a]\nx = filler.diameter_um=250\n", "case 'x' has no scene"},
        {"[campaign]\nscene = SCENE\nset = filler.weight_percent=25\n[axis a]\n"
         "x = filler.diameter_um=250\ny = filler.colour=red\n",
         "bad.ini:6: [axis a] y: --set 'filler.colour=red'"},
        {"[campaign]\nscene = SCENE\nset = filler.weight_percent=25\n[axis a]\n"
         "x = filler.diameter_um=250, case.mixture=nothing-like-it, measured=SHEET\n",
         "case 'x' (mixture 'nothing-like-it', 20 cm3/s)"},
        {"[campaign]\nscene = SCENE\n[axis a]\nx = filler.diameter_um=250\n",
         "case 'x': "},
        {"[campaign]\nscene = SCENE\n[axis a]\nx = filler.diameter_um=250\n",
         "weight_percent is required"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char text[2048] = "", *o = text;
        for (const char *p = bad[i].text; *p;) { /* SCENE, SHEET: the fixtures */
            if (strncmp(p, "SCENE", 5) == 0) {
                o += sprintf(o, "%s", fixture("scenes/plaque_20cm3s.ini"));
                p += 5;
            } else if (strncmp(p, "SHEET", 5) == 0) {
                o += sprintf(o, "%s", fixture("burnoff/plaque_20cm3s.csv"));
                p += 5;
            } else {
                *o++ = *p++;
            }
        }
        *o = '\0';
        const char *a[] = {"sweep", write_file("bad.ini", text), "--csv", tmp("t.csv"), NULL};
        assert_int_equal(run(a), 2);
        if (!tu_contains(err_text, bad[i].want))
            fail_msg("case %zu: stderr '%s' lacks '%s'", i, err_text, bad[i].want);
        assert_false(exists(tmp("t.csv")));
    }
    /* the dry run lists the cases and runs nothing */
    const char *d[] = {"sweep", fixture("campaigns/small.ini"), "--dry-run", NULL};
    assert_int_equal(run(d), 0);
    assert_true(tu_contains(out_text, "4 cases x 2 seeds = 8 jobs"));
    assert_true(tu_contains(out_text, "5/250um-40wt"));
}

static void usage(void **state)
{
    (void)state;
    use_dir("usage");
    const char *camp = fixture("campaigns/small.ini");
    struct {
        const char *opt, *val, *want;
    } bad[] = {
        {"--shard", "0/3", "1 <= I <= N"},   {"--shard", "4/3", "1 <= I <= N"},
        {"--shard", "a/b", "--shard needs I/N"}, {"--shard", "2", "--shard needs I/N"},
        {"--jobs", "0", "--jobs needs"},     {"--shard", "1/2", "--shard needs --out"},
        {"--job-threads", "0", "--job-threads needs"}, {"--job-threads", "17", "1-16"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        const char *a[] = {"sweep", camp, bad[i].opt, bad[i].val, NULL};
        assert_int_equal(run(a), 2);
        assert_err_has(bad[i].want);
    }
    const char *a[] = {"sweep", camp, "--shard", "1/2", "--out", tmp("s.json"), "--csv",
                       tmp("t.csv"), NULL};
    assert_int_equal(run(a), 2);
    assert_err_has("a shard has no table of its own");
    const char *p[] = {"sweep", camp, "--plot", tmp("plot.gif"), NULL};
    assert_int_equal(run(p), 2);
    assert_err_has("plot.gif");
    const char *same[] = {"sweep", camp, "--csv", tmp("t.out"), "--plot", tmp("t.png"), "--json",
                          tmp("t.out"), NULL};
    assert_int_equal(run(same), 2);
    assert_err_has("--csv");
    assert_err_has("the same file");
    assert_false(exists(tmp("t.out")));
    const char *b[] = {"sweep", camp, "--csv", camp, NULL};
    assert_int_equal(run(b), 2);
    assert_false(exists(tmp("s.json")));
    const char *c[] = {"merge", NULL};
    assert_int_equal(run(c), 2);
    assert_err_has("missing SHARD.json");
}

/* What a fit uses (sweep.h): a key set on every case, all or none; a run
 * of some cases only; the same results when a campaign runs again (the
 * field caches kept) and when a key is set back. */
static void set_and_run_cases(void **state)
{
    (void)state;
    struct ms_sweep *s;
    assert_int_equal(ms_sweep_load(fixture("campaigns/small.ini"), &s), MS_OK);
    assert_int_equal(ms_sweep_run(s, 0, 0, 2, NULL, NULL), MS_OK);
    double first[MS_QUARTERS];
    for (int q = 0; q < MS_QUARTERS; q++)
        first[q] = s->jobs[s->seeds].wt_percent[q]; /* case 1, its first seed */
    char *id = strdup(s->cases[1].identity);
    /* refused: out of range, the campaign's own key */
    assert_int_equal(ms_sweep_set(s, "numerics.theta=3"), MS_ERR_INPUT);
    assert_int_equal(ms_sweep_set(s, "numerics.seeds=2"), MS_ERR_INPUT);
    assert_true(tu_contains(ms_error_message(), "campaign's own"));
    assert_int_equal(ms_sweep_set(s, "numerics.tearout_hold_c=5"), MS_OK);
    assert_string_not_equal(s->cases[1].identity, id);
    /* case 1 alone: its jobs run, the others' not */
    unsigned char use[4] = {0, 1, 0, 0};
    assert_int_equal(s->ncases, 4);
    assert_int_equal(ms_sweep_run_cases(s, use, 2, NULL, NULL), MS_OK);
    for (size_t j = 0; j < s->njobs; j++)
        assert_int_equal(s->jobs[j].done, s->jobs[j].case_index == 1);
    int differs = 0;
    for (int q = 0; q < MS_QUARTERS; q++)
        differs |= s->jobs[s->seeds].wt_percent[q] != first[q];
    assert_true(differs); /* C_h = 5 holds more beads than 1 */
    /* set back: the identity and the results of the first run */
    assert_int_equal(ms_sweep_set(s, "numerics.tearout_hold_c=1"), MS_OK);
    assert_string_equal(s->cases[1].identity, id);
    assert_int_equal(ms_sweep_run_cases(s, use, 1, NULL, NULL), MS_OK);
    for (int q = 0; q < MS_QUARTERS; q++)
        assert_true(s->jobs[s->seeds].wt_percent[q] == first[q]);
    free(id);
    ms_sweep_free(s);
}

int main(int argc, char **argv)
{
    if (cli_test_args(argc, argv, "test_sweep"))
        return 2;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(usage),
        cmocka_unit_test(campaign_errors),
        cmocka_unit_test(merge_refusals),
        cmocka_unit_test(sweep_equals_merged_shards),
        cmocka_unit_test(set_and_run_cases),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
