/* Checkpoints of `moldseg run` (--checkpoint, --checkpoint-every, --resume),
 * end to end through the program: a resumed run gives the same bytes as an
 * uninterrupted one, for both schemes and for several seeds, including a
 * run interrupted on purpose by SIGINT; changed scenes, overrides and
 * exports and damaged checkpoints are refused by name with exit 2 and no
 * output written.
 *
 * What is compared: the --json and --csv files and the printed report
 * (stdout), byte for byte. None of them carries wall times: the per-stage
 * times are only in the output with --verbose, which these runs do not use.
 *
 * No test depends on wall time: a run is interrupted once its first
 * periodic checkpoint exists (polled), and a run that finished before the
 * signal came is tried again with a longer scene.
 * usage: test_checkpoint MOLDSEG_BINARY FIXTURES_DIR */
#include "testutil.h"
#include "cli_testutil.h"

#include <dirent.h>
#include <errno.h>
#include <hdf5.h>
#include <limits.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* A command line: the test scene (the demo's export, 250 um beads at
 * 40 wt% on a 0.75 mm strip: a dense gate and many contacts, a few
 * seconds a run), its extra --set overrides, then more arguments. */
struct cmd {
    const char *a[64];
    int n;
};

static void cmd_init(struct cmd *c, const char *end_time, const char *const *sets)
{
    static char end_set[8][64];
    static int k;
    char *e = end_set[k++ % 8];
    snprintf(e, 64, "numerics.end_time_s=%s", end_time);
    c->n = 0;
    const char *base[] = {"run", fixture("scenes/demo.ini"), "--quiet", "--set",
                          "filler.diameter_um=250", "--set", "filler.weight_percent=40", "--set",
                          "geometry.strip_width_mm=0.75", "--set", e};
    for (size_t i = 0; i < sizeof base / sizeof base[0]; i++)
        c->a[c->n++] = base[i];
    for (int i = 0; sets && sets[i]; i++) {
        c->a[c->n++] = "--set";
        c->a[c->n++] = sets[i];
    }
    c->a[c->n] = NULL;
}

static void cmd_add(struct cmd *c, const char *a, const char *b)
{
    c->a[c->n++] = a;
    if (b)
        c->a[c->n++] = b;
    c->a[c->n] = NULL;
}

/* The outputs of one run, to compare. */
struct outputs {
    char json[1 << 15], csv[4096], report[1 << 16];
};

/* Run `c` with --json DIR/NAME.json --csv DIR/NAME.csv; exit 0 expected. */
static void run_outputs(const struct cmd *c0, const char *name, struct outputs *o)
{
    struct cmd c = *c0;
    char json[64], csv[64];
    snprintf(json, sizeof json, "%.40s.json", name);
    snprintf(csv, sizeof csv, "%.40s.csv", name);
    const char *pj = tmp(json), *pc = tmp(csv);
    cmd_add(&c, "--json", pj);
    cmd_add(&c, "--csv", pc);
    int rc = run(c.a);
    if (rc != 0)
        fail_msg("%s: exit %d: %s", name, rc, err_text);
    slurp(pj, o->json, sizeof o->json);
    slurp(pc, o->csv, sizeof o->csv);
    snprintf(o->report, sizeof o->report, "%s", out_text);
    if (strlen(o->json) < 100 || strlen(o->csv) < 20)
        fail_msg("%s: outputs too short", name);
}

static void assert_same_outputs(const struct outputs *a, const struct outputs *b, const char *what)
{
    if (strcmp(a->json, b->json) != 0)
        fail_msg("%s: the JSON differs:\n%s\n---\n%s", what, a->json, b->json);
    if (strcmp(a->csv, b->csv) != 0)
        fail_msg("%s: the CSV differs:\n%s\n---\n%s", what, a->csv, b->csv);
    if (strcmp(a->report, b->report) != 0)
        fail_msg("%s: the printed report differs:\n%s\n---\n%s", what, a->report, b->report);
}

/* "resumed from FILE at t = X s" of the last run's stderr: X. */
static double resumed_at(void)
{
    const char *p = strstr(err_text, " at t = ");
    if (!strstr(err_text, "resumed from ") || !p)
        fail_msg("no 'resumed from' line: %s", err_text);
    return strtod(p + 8, NULL);
}

/* No temporary files (NAME.tmp...) and none of `never` in the folder. */
static void assert_no_leftovers(const char *const *never)
{
    DIR *dir = opendir(test_dir);
    for (struct dirent *de; dir && (de = readdir(dir));) {
        if (strstr(de->d_name, ".tmp"))
            fail_msg("left behind: %s", de->d_name);
        for (int i = 0; never && never[i]; i++)
            if (strcmp(de->d_name, never[i]) == 0)
                fail_msg("written although refused: %s", de->d_name);
    }
    if (dir)
        closedir(dir);
}

static void sleep_ms(long ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

/* The periodic checkpoints of a run that is not stopped: the run gives the
 * same outputs as without them, and resuming from its last checkpoint (the
 * state at a step boundary some way before the end) gives them again. */
static void periodic_resume(const char *dir, const char *const *sets)
{
    use_dir(dir);
    struct cmd c;
    static struct outputs ref, with, resumed;
    cmd_init(&c, "0.08", sets);
    run_outputs(&c, "ref", &ref);
    static char ck[1200]; /* tmp's ring is reused */
    snprintf(ck, sizeof ck, "%s", tmp("ck.h5"));
    struct cmd w = c;
    cmd_add(&w, "--checkpoint", ck);
    cmd_add(&w, "--checkpoint-every", "0.03");
    run_outputs(&w, "with", &with);
    assert_same_outputs(&ref, &with, "with checkpoints");
    assert_true(exists(ck));
    struct cmd r = c;
    cmd_add(&r, "--resume", ck);
    r.a[2] = "--verbose"; /* instead of --quiet: the "resumed from" line on stderr */
    run_outputs(&r, "resumed", &resumed);
    double t = resumed_at();
    if (!(t >= 0.06 && t < 0.08))
        fail_msg("resumed at t = %g s, expected the last checkpoint (at or after 0.06 s)", t);
    /* --verbose adds the stage times to the print and the JSON: compare a
     * resumed run without it */
    r.a[2] = "--quiet";
    run_outputs(&r, "resumed_quiet", &resumed);
    assert_same_outputs(&ref, &resumed, "resumed from the last periodic checkpoint");
    assert_no_leftovers(NULL);
}

static void periodic_resume_method(void **state)
{
    (void)state;
    periodic_resume("periodic_method", NULL);
}

static void periodic_resume_stokes(void **state)
{
    (void)state;
    const char *sets[] = {"numerics.scheme=stokes", NULL};
    periodic_resume("periodic_stokes", sets);
}

/* SIGINT once the first periodic checkpoint exists: the run stops at its
 * next step, writes the checkpoint there (the resume starts where the stop
 * message says, not at the periodic checkpoint), writes no report and
 * exits 130; the resumed run gives the uninterrupted outputs. A run that
 * finished before the signal (exit 0) is tried again with a longer end;
 * when none was stopped the test fails (it never skips). */
static void interrupt_and_resume(const char *dir, const char *const *sets)
{
    use_dir(dir);
    const char *ends[] = {"0.3", "0.64"};
    static char ck[1200], json[1200]; /* tmp's ring is reused */
    snprintf(ck, sizeof ck, "%s", tmp("ck.h5"));
    snprintf(json, sizeof json, "%s", tmp("stopped.json"));
    static struct outputs ref, resumed;
    for (size_t attempt = 0; attempt < sizeof ends / sizeof ends[0]; attempt++) {
        remove(ck);
        struct cmd c;
        cmd_init(&c, ends[attempt], sets);
        struct cmd w = c;
        cmd_add(&w, "--checkpoint", ck);
        cmd_add(&w, "--checkpoint-every", "0.01");
        cmd_add(&w, "--json", json);
        pid_t pid = start(w.a);
        int st = 0, gone = 0;
        /* poll for the first checkpoint (10 ms); the cap only guards a hang */
        for (long waited = 0; !exists(ck); waited += 10) {
            if (waitpid(pid, &st, WNOHANG) == pid) {
                gone = 1;
                break;
            }
            if (waited > 600000)
                fail_msg("no checkpoint after 10 min");
            sleep_ms(10);
        }
        if (gone) {
            slurp(tmp("stderr"), err_text, sizeof err_text);
            fail_msg("the run ended before its first checkpoint (status %d): %s", st, err_text);
        }
        kill(pid, SIGINT);
        int rc = finish(pid);
        if (rc == 0) {
            fprintf(stderr, "(%s: the %s s run finished before the signal; trying longer)\n",
                    dir, ends[attempt]);
            remove(json);
            continue;
        }
        if (rc != 130)
            fail_msg("exit %d, expected 130: %s", rc, err_text);
        assert_err_has("stopped (signal 2) at t = ");
        assert_err_has("checkpoint written to ");
        assert_err_has("no report was written");
        const char *never[] = {"stopped.json", NULL};
        assert_no_leftovers(never);
        double t_stop = strtod(strstr(err_text, "at t = ") + 7, NULL);

        run_outputs(&c, "ref", &ref);
        struct cmd r = c;
        cmd_add(&r, "--resume", ck);
        r.a[2] = "--verbose"; /* for the resumed line; compared without it below */
        run_outputs(&r, "resumed_verbose", &resumed);
        double t_resume = resumed_at();
        char a[32], b[32];
        snprintf(a, sizeof a, "%.6g", t_stop);
        snprintf(b, sizeof b, "%.6g", t_resume);
        assert_string_equal(a, b); /* the checkpoint of the stop, not a periodic one */
        /* resume again, checkpointing into the file resumed from */
        r.a[2] = "--quiet";
        cmd_add(&r, "--checkpoint", ck);
        run_outputs(&r, "resumed", &resumed);
        assert_same_outputs(&ref, &resumed, "resumed after SIGINT");
        assert_no_leftovers(NULL);
        return;
    }
    /* Never interrupted: every attempt ran to its end within the 10 ms
     * between the first checkpoint and the signal. That is a failure, not
     * a skip: the case would otherwise pass having checked nothing. */
    fail_msg("%s: no attempt was stopped by SIGINT (each run finished first): the "
             "interrupted resume was not tested", dir);
}

static void interrupted_method(void **state)
{
    (void)state;
    interrupt_and_resume("interrupted_method", NULL);
}

static void interrupted_stokes(void **state)
{
    (void)state;
    const char *sets[] = {"numerics.scheme=stokes", NULL};
    interrupt_and_resume("interrupted_stokes", sets);
}

/* Several seeds: one checkpoint holds every seed's state (each at a step
 * boundary of its own when a signal stops them), all resume. */
static void interrupted_two_seeds(void **state)
{
    (void)state;
    const char *sets[] = {"numerics.seeds=2", NULL};
    interrupt_and_resume("interrupted_two_seeds", sets);
}

static void periodic_two_seeds(void **state)
{
    (void)state;
    const char *sets[] = {"numerics.seeds=2", "numerics.scheme=stokes", NULL};
    periodic_resume("periodic_two_seeds", sets);
}

/* Copy src to dst (bytes), appending `tail` when not NULL. */
static void copy_file(const char *src, const char *dst, const char *tail)
{
    FILE *in = fopen(src, "rb"), *out = fopen(dst, "wb");
    if (!in || !out)
        fail_msg("cannot copy %s to %s", src, dst);
    char buf[1 << 16];
    size_t got;
    while ((got = fread(buf, 1, sizeof buf, in)) > 0)
        fwrite(buf, 1, got, out);
    if (tail)
        fputs(tail, out);
    fclose(in);
    fclose(out);
}

/* A resume that must be refused: exit 2, the message, no output. */
static void assert_refused(struct cmd c, const char *message)
{
    cmd_add(&c, "--json", tmp("never.json"));
    cmd_add(&c, "--csv", tmp("never.csv"));
    int rc = run(c.a);
    if (rc != 2)
        fail_msg("exit %d, expected 2 ('%s'): %s", rc, message, err_text);
    assert_err_has(message);
    const char *never[] = {"never.json", "never.csv", NULL};
    assert_no_leftovers(never);
}

static void refusals(void **state)
{
    (void)state;
    use_dir("refusals");
    /* a scene of its own on a copy of the export, so that the copy can be
     * changed */
    char scene[4096];
    /* paths used all through the test: buffers of their own (tmp's ring is
     * reused) */
    static char vel[1200], ini[1200], ck[1200];
    snprintf(vel, sizeof vel, "%s", tmp("velocity.csv"));
    snprintf(ini, sizeof ini, "%s", tmp("scene.ini"));
    snprintf(ck, sizeof ck, "%s", tmp("ck.h5"));
    copy_file(fixture("plaque_20cm3s/velocity.csv"), vel, NULL);
    snprintf(scene, sizeof scene,
             "[export]\nfile = %s\nfile = %s\nfile = %s\n[filler]\nweight_percent = 40\n"
             "diameter_um = 250\n[geometry]\nstrip_width_mm = 0.75\n[numerics]\n"
             "end_time_s = 0.02\n",
             fixture("plaque_20cm3s/fill_time.csv"), vel, fixture("plaque_20cm3s/frozen.csv"));
    FILE *fp = fopen(ini, "wb");
    fputs(scene, fp);
    fclose(fp);
    struct cmd c = {.a = {"run", ini, "--quiet"}, .n = 3};
    struct cmd w = c;
    cmd_add(&w, "--checkpoint", ck);
    cmd_add(&w, "--checkpoint-every", "0.01");
    assert_int_equal(run(w.a), 0);
    assert_true(exists(ck));
    struct cmd r = c;
    cmd_add(&r, "--resume", ck);
    assert_int_equal(run(r.a), 0); /* resumable as it is */

    /* a changed key (an override), another seed count */
    struct cmd r1 = r;
    cmd_add(&r1, "--set", "filler.weight_percent=30");
    assert_refused(r1, "written for another scene: '[filler] weight_percent = 40' in the "
                       "checkpoint, '[filler] weight_percent = 30' now");
    struct cmd r2 = r;
    cmd_add(&r2, "--set", "numerics.seeds=2");
    assert_refused(r2, "'[numerics] seeds = 1' in the checkpoint, '[numerics] seeds = 2' now");
    /* threads do not change the bytes: not part of the identity */
    struct cmd r3 = r;
    cmd_add(&r3, "--set", "numerics.threads=1");
    assert_int_equal(run(r3.a), 0);

    /* a truncated checkpoint, one without its completeness mark, a file
     * that is not a checkpoint */
    struct stat st;
    assert_int_equal(stat(ck, &st), 0);
    const char *cut = tmp("cut.h5");
    {
        FILE *in = fopen(ck, "rb"), *out = fopen(cut, "wb");
        char *buf = malloc((size_t)st.st_size);
        size_t got = fread(buf, 1, (size_t)st.st_size, in);
        fwrite(buf, 1, got / 2, out);
        free(buf);
        fclose(in);
        fclose(out);
    }
    struct cmd r4 = c;
    cmd_add(&r4, "--resume", cut);
    assert_refused(r4, "cut.h5: the checkpoint is damaged (checksum or structure); it cannot be "
                       "resumed");
    const char *unmarked = tmp("unmarked.h5");
    copy_file(ck, unmarked, NULL);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t f = H5Fopen(unmarked, H5F_ACC_RDWR, H5P_DEFAULT);
    assert_true(f >= 0);
    assert_true(H5Adelete(f, "complete") >= 0);
    H5Fclose(f);
    struct cmd r5 = c;
    cmd_add(&r5, "--resume", unmarked);
    assert_refused(r5, "unmarked.h5: the checkpoint is not complete (its writing was "
                       "interrupted)");
    /* flipped bytes inside the bead positions: found by the checksums */
    const char *flipped = tmp("flipped.h5");
    copy_file(ck, flipped, NULL);
    {
        hid_t fx = H5Fopen(flipped, H5F_ACC_RDONLY, H5P_DEFAULT);
        hid_t d = H5Dopen2(fx, "seed_0/x", H5P_DEFAULT);
        hid_t space = H5Dget_space(d);
        haddr_t addr = 0;
        hsize_t size = 0;
        assert_true(H5Dget_chunk_info(d, space, 0, NULL, NULL, &addr, &size) >= 0);
        H5Sclose(space);
        H5Dclose(d);
        H5Fclose(fx);
        assert_true(size > 16);
        FILE *io = fopen(flipped, "r+b");
        long at = (long)addr + (long)size / 2;
        fseek(io, at, SEEK_SET);
        unsigned char b[8];
        size_t got = fread(b, 1, sizeof b, io);
        for (size_t i = 0; i < got; i++)
            b[i] ^= 0xA5;
        fseek(io, at, SEEK_SET);
        fwrite(b, 1, got, io);
        fclose(io);
    }
    struct cmd r6 = c;
    cmd_add(&r6, "--resume", flipped);
    assert_refused(r6, "flipped.h5: the checkpoint is damaged (checksum or structure)");
    struct cmd r7 = c;
    cmd_add(&r7, "--resume", fixture("plaque_20cm3s/plaque.h5"));
    assert_refused(r7, "plaque.h5: an HDF5 file, but not a moldseg checkpoint");
    struct cmd r8 = c;
    cmd_add(&r8, "--resume", ini);
    assert_refused(r8, "scene.ini: not an HDF5 file (or truncated): not a checkpoint");

    /* the export changed in place (a comment line more: the same numbers,
     * other bytes) */
    copy_file(fixture("plaque_20cm3s/velocity.csv"), vel, "# edited\n");
    assert_refused(r, "written for another export: 'export file 2: velocity.csv, ");

    /* options and outputs, before any work */
    struct cmd u1 = c;
    cmd_add(&u1, "--checkpoint-every", "0.01");
    assert_int_equal(run(u1.a), 2);
    assert_err_has("--checkpoint-every needs --checkpoint FILE");
    struct cmd u2 = c;
    cmd_add(&u2, "--checkpoint", tmp("x.h5"));
    cmd_add(&u2, "--checkpoint-every", "-1");
    assert_int_equal(run(u2.a), 2);
    assert_err_has("--checkpoint-every needs a positive number of simulated seconds");
    struct cmd u3 = c;
    cmd_add(&u3, "--checkpoint", vel);
    assert_int_equal(run(u3.a), 2);
    assert_err_has("it would be overwritten");
    struct cmd u4 = c;
    cmd_add(&u4, "--checkpoint", "-");
    assert_int_equal(run(u4.a), 2);
    assert_err_has("a checkpoint cannot go to standard output");
    struct cmd u5 = c;
    cmd_add(&u5, "--resume", ck);
    cmd_add(&u5, "--json", ck);
    assert_int_equal(run(u5.a), 2);
    assert_err_has("it would be overwritten");
    struct cmd u6 = c;
    cmd_add(&u6, "--dry-run", NULL);
    cmd_add(&u6, "--resume", ck);
    assert_int_equal(run(u6.a), 2);
    assert_err_has("--dry-run does not step");
    struct cmd u7 = c;
    cmd_add(&u7, "--checkpoint", tmp("nofolder/ck.h5"));
    assert_int_equal(run(u7.a), 2);
    assert_err_has("does not exist");
}

int main(int argc, char **argv)
{
    if (cli_test_args(argc, argv, "test_checkpoint"))
        return 2;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(refusals),
        cmocka_unit_test(periodic_resume_method),
        cmocka_unit_test(periodic_resume_stokes),
        cmocka_unit_test(periodic_two_seeds),
        cmocka_unit_test(interrupted_method),
        cmocka_unit_test(interrupted_stokes),
        cmocka_unit_test(interrupted_two_seeds),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
