/* The run's machinery: the cores a process may use (its affinity mask),
 * the job queue the seeds and campaigns share, and the whole-or-nothing
 * writer every output goes through (a failed output leaves neither a
 * temporary file nor a part of the target). */
#define _GNU_SOURCE /* sched_setaffinity, CPU_SET */
#include "testutil.h"

#include "common/jobs.h"

#include <dirent.h>
#include <errno.h>
#include <sched.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>

/* Files in `dir` whose name starts with `prefix`. */
static int files_starting(const char *dir, const char *prefix)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    int n = 0;
    for (struct dirent *e; (e = readdir(d));)
        n += strncmp(e->d_name, prefix, strlen(prefix)) == 0;
    closedir(d);
    return n;
}

static void slurp(const char *path, char *buf, size_t n)
{
    FILE *fp = fopen(path, "rb");
    assert_non_null(fp);
    size_t k = fread(buf, 1, n - 1, fp);
    buf[k] = '\0';
    fclose(fp);
}

/* One CPU in the mask: one core available (as a SLURM task with
 * --cpus-per-task=1 sees it), two: two; the mask restored after. */
static void cores_follow_affinity(void **state)
{
    (void)state;
    cpu_set_t all, one;
    assert_int_equal(sched_getaffinity(0, sizeof all, &all), 0);
    assert_int_equal(ms_cores_available(), (unsigned)CPU_COUNT(&all));
    int first = -1, second = -1;
    for (int c = 0; c < CPU_SETSIZE && second < 0; c++)
        if (CPU_ISSET(c, &all)) {
            if (first < 0)
                first = c;
            else
                second = c;
        }
    CPU_ZERO(&one);
    CPU_SET(first, &one);
    assert_int_equal(sched_setaffinity(0, sizeof one, &one), 0);
    assert_int_equal(ms_cores_available(), 1);
    if (second >= 0) {
        CPU_SET(second, &one);
        assert_int_equal(sched_setaffinity(0, sizeof one, &one), 0);
        assert_int_equal(ms_cores_available(), 2);
    }
    assert_int_equal(sched_setaffinity(0, sizeof all, &all), 0);
    assert_int_equal(ms_cores_available(), (unsigned)CPU_COUNT(&all));
}

struct count_ctx {
    int ran[23], finished[23];
    size_t fail_at;      /* this job fails (23: none) */
    int watched;
};

static int count_run(void *ctx, size_t k)
{
    struct count_ctx *c = ctx;
    __atomic_add_fetch(&c->ran[k], 1, __ATOMIC_RELAXED);
    if (k == c->fail_at)
        return ms_error(MS_ERR_RUN, "job %zu failed on purpose", k);
    return MS_OK;
}

static void count_finished(void *ctx, size_t k) { ((struct count_ctx *)ctx)->finished[k]++; }
static void count_watch(void *ctx) { ((struct count_ctx *)ctx)->watched++; }

/* Every job once on three threads; a failure's message reaches the
 * caller's thread; with stop_at_failure no job starts after it (one
 * thread: jobs in order). */
static void job_queue(void **state)
{
    (void)state;
    struct count_ctx c = {.fail_at = 23};
    struct ms_jobs q = {.n = 23, .threads = 3, .run = count_run, .ctx = &c,
                        .finished = count_finished, .watch = count_watch, .watch_s = 0.01};
    assert_int_equal(ms_jobs_run(&q), MS_OK);
    for (int k = 0; k < 23; k++) {
        assert_int_equal(c.ran[k], 1);
        assert_int_equal(c.finished[k], 1);
    }
    assert_true(c.watched >= 1); /* at least the last one */
    memset(&c, 0, sizeof c);
    c.fail_at = 7;
    q.threads = 1;
    q.stop_at_failure = 1;
    q.watch = NULL;
    ms_error_clear();
    assert_int_equal(ms_jobs_run(&q), MS_ERR_RUN);
    assert_message_has("job 7 failed on purpose");
    for (int k = 0; k < 23; k++) {
        assert_int_equal(c.ran[k], k <= 7);
        assert_int_equal(c.finished[k], k < 7);
    }
    /* without stop_at_failure every job runs */
    memset(&c, 0, sizeof c);
    c.fail_at = 7;
    q.stop_at_failure = 0;
    q.threads = 4;
    assert_int_equal(ms_jobs_run(&q), MS_ERR_RUN);
    for (int k = 0; k < 23; k++)
        assert_int_equal(c.ran[k], 1);
}

/* A whole output: in place, the usual permissions, no temporary file; the
 * temporary file's name: NAME.tmp.PID.N in the same folder. */
static void output_whole(void **state)
{
    (void)state;
    char dir[600], path[700], text[64];
    snprintf(dir, sizeof dir, "%s/whole", tu_tmpdir());
    assert_int_equal(mkdir(dir, 0700), 0);
    snprintf(path, sizeof path, "%s/out.json", dir);
    assert_int_equal(ms_output_write("--json", path, "{\"a\": 2.385}\n", 13), MS_OK);
    slurp(path, text, sizeof text);
    assert_string_equal(text, "{\"a\": 2.385}\n");
    mode_t mask = umask(0);
    umask(mask);
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    assert_int_equal(st.st_mode & 0777, 0666 & ~mask);
    assert_int_equal(files_starting(dir, "out.json.tmp"), 0);
    ms_output *o;
    assert_int_equal(ms_output_begin("--json", path, &o), MS_OK);
    char want[800];
    snprintf(want, sizeof want, "%s.tmp.%ld.", path, (long)getpid());
    assert_int_equal(strncmp(ms_output_tmp_path(o), want, strlen(want)), 0);
    assert_int_equal(files_starting(dir, "out.json.tmp."), 1);
    FILE *fp = fopen(ms_output_tmp_path(o), "wb");
    assert_non_null(fp);
    fputs("replaced\n", fp);
    assert_int_equal(fclose(fp), 0);
    assert_int_equal(ms_output_commit(o), MS_OK);
    slurp(path, text, sizeof text);
    assert_string_equal(text, "replaced\n");
    assert_int_equal(files_starting(dir, "out.json.tmp"), 0);
}

/* A failed output leaves nothing: a write cut short (the file size limit:
 * a full disk) keeps the earlier file as it was and no temporary file; a
 * target that cannot be replaced (a folder) stays, and no temporary file;
 * an abort and the signal path remove the temporary file; a folder that
 * cannot be written gets no file at all. */
static void failed_output_leaves_nothing(void **state)
{
    (void)state;
    char dir[600], path[700], text[64];
    snprintf(dir, sizeof dir, "%s/failed", tu_tmpdir());
    assert_int_equal(mkdir(dir, 0700), 0);
    snprintf(path, sizeof path, "%s/out.csv", dir);
    assert_int_equal(ms_output_write("--csv", path, "earlier\n", 8), MS_OK);

    /* cut short: writes past 4 kB fail with EFBIG (SIGXFSZ ignored) */
    static char big[65536];
    memset(big, 'x', sizeof big);
    struct rlimit old, small = {4096, 4096};
    assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
    small.rlim_max = old.rlim_max;
    void (*old_handler)(int) = signal(SIGXFSZ, SIG_IGN);
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &small), 0);
    int rc = ms_output_write("--csv", path, big, sizeof big);
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &old), 0);
    signal(SIGXFSZ, old_handler);
    assert_int_equal(rc, MS_ERR_IO);
    assert_message_has("--csv");
    assert_message_has("cannot write");
    slurp(path, text, sizeof text);
    assert_string_equal(text, "earlier\n");
    assert_int_equal(files_starting(dir, "out.csv.tmp"), 0);

    /* a folder as the target (past the check): the rename fails */
    char sub[700];
    snprintf(sub, sizeof sub, "%s/sub", dir);
    assert_int_equal(mkdir(sub, 0700), 0);
    ms_output *o;
    assert_int_equal(ms_output_begin("--json", sub, &o), MS_OK);
    assert_int_equal(ms_output_commit(o), MS_ERR_IO);
    assert_message_has("cannot write");
    struct stat st;
    assert_int_equal(stat(sub, &st), 0);
    assert_true(S_ISDIR(st.st_mode));
    assert_int_equal(files_starting(dir, "sub."), 0);

    /* abort; and the signal handler's removal of every open one */
    ms_output *a, *b;
    assert_int_equal(ms_output_begin("--json", path, &a), MS_OK);
    assert_int_equal(ms_output_begin("--plot", path, &b), MS_OK);
    assert_string_not_equal(ms_output_tmp_path(a), ms_output_tmp_path(b));
    assert_int_equal(files_starting(dir, "out.csv.tmp."), 2);
    ms_output_remove_all();
    assert_int_equal(files_starting(dir, "out.csv.tmp"), 0);
    ms_output_abort(a);
    ms_output_abort(b);
    ms_output_abort(NULL);
    assert_int_equal(ms_output_begin("--json", path, &a), MS_OK);
    ms_output_abort(a);
    assert_int_equal(files_starting(dir, "out.csv.tmp"), 0);
    slurp(path, text, sizeof text);
    assert_string_equal(text, "earlier\n");

    /* a folder nobody may write in (as root every folder is writable) */
    char ro[700], in_ro[800];
    snprintf(ro, sizeof ro, "%s/readonly", dir);
    assert_int_equal(mkdir(ro, 0500), 0);
    snprintf(in_ro, sizeof in_ro, "%s/out.json", ro);
    if (access(ro, W_OK) != 0) {
        assert_int_equal(ms_output_write("--json", in_ro, "{}\n", 3), MS_ERR_INPUT);
        assert_message_has("is not writable");
        assert_int_equal(ms_output_begin("--json", in_ro, &o), MS_ERR_IO);
        assert_message_has("cannot create a file in its folder");
    }
    assert_int_equal(files_starting(ro, "out.json"), 0);
    chmod(ro, 0700);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(cores_follow_affinity),
        cmocka_unit_test(job_queue),
        cmocka_unit_test(output_whole),
        cmocka_unit_test(failed_output_leaves_nothing),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
