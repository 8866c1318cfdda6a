/* Helpers of the end-to-end tests that run the moldseg program (test_cli,
 * test_checkpoint): a folder per test, files in it, the program run with
 * its stdout and stderr caught. Include after testutil.h; set `moldseg`
 * and `fixtures` in main. */
#ifndef MOLDSEG_CLI_TESTUTIL_H
#define MOLDSEG_CLI_TESTUTIL_H

#include <errno.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

static const char *moldseg, *fixtures;
static char out_text[1 << 16], err_text[1 << 16];

/* Each test works in a folder of its own (made by use_dir) and reads no
 * file another test wrote. */
static char test_dir[1024];

static inline void use_dir(const char *name)
{
    snprintf(test_dir, sizeof test_dir, "%s/%s", tu_tmpdir(), name);
    if (mkdir(test_dir, 0700) != 0 && errno != EEXIST)
        fail_msg("cannot make %s", test_dir);
}

/* A path in the test's folder (a ring of 16 buffers). */
static inline const char *tmp(const char *name)
{
    static char buf[16][1200];
    static int k;
    if (!test_dir[0])
        fail_msg("tmp(%s) before use_dir", name);
    char *p = buf[k++ % 16];
    snprintf(p, 1200, "%s/%s", test_dir, name);
    return p;
}

/* Write `text` to the test's folder; returns the path. */
static inline const char *write_file(const char *name, const char *text)
{
    const char *p = tmp(name);
    FILE *fp = fopen(p, "wb");
    if (!fp)
        fail_msg("cannot write %s", p);
    fputs(text, fp);
    fclose(fp);
    return p;
}

static inline void slurp(const char *path, char *buf, size_t n)
{
    FILE *fp = fopen(path, "rb");
    size_t got = fp ? fread(buf, 1, n - 1, fp) : 0;
    buf[got] = '\0';
    if (fp)
        fclose(fp);
}

static inline int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static inline const char *fixture(const char *rel)
{
    static char buf[8][1024];
    static int k;
    char *p = buf[k++ % 8];
    snprintf(p, 1024, "%s/%s", fixtures, rel);
    return p;
}

/* Start program `prog` with NULL-terminated args (stdout and stderr to the
 * test's folder); returns the child's pid. */
static inline pid_t start_prog(const char *prog, const char *const *args)
{
    char out[1200], err[1200];
    if (!test_dir[0])
        fail_msg("a run before use_dir");
    snprintf(out, sizeof out, "%s/stdout", test_dir);
    snprintf(err, sizeof err, "%s/stderr", test_dir);
    pid_t pid = fork();
    if (pid == 0) {
        if (!freopen(out, "w", stdout) || !freopen(err, "w", stderr))
            _exit(127);
        const char *argv[64] = {prog};
        for (int i = 0; args[i] && i < 62; i++)
            argv[i + 1] = args[i];
        execv(prog, (char *const *)argv);
        _exit(127);
    }
    if (pid < 0)
        fail_msg("fork: %s", strerror(errno));
    return pid;
}

static inline pid_t start(const char *const *args) { return start_prog(moldseg, args); }

/* Wait for the child; its exit code, stdout and stderr into the buffers. */
static inline int finish(pid_t pid)
{
    char out[1200], err[1200];
    int st = 0;
    waitpid(pid, &st, 0);
    snprintf(out, sizeof out, "%s/stdout", test_dir);
    snprintf(err, sizeof err, "%s/stderr", test_dir);
    slurp(out, out_text, sizeof out_text);
    slurp(err, err_text, sizeof err_text);
    if (WIFSIGNALED(st))
        fail_msg("the program died with signal %d; stderr: %s", WTERMSIG(st), err_text);
    return WEXITSTATUS(st);
}

static inline int run_prog(const char *prog, const char *const *args)
{
    return finish(start_prog(prog, args));
}

/* Run moldseg. */
static inline int run(const char *const *args) { return finish(start(args)); }

#define assert_err_has(s) \
    do { \
        if (!tu_contains(err_text, (s))) \
            fail_msg("stderr '%s' lacks '%s'", err_text, (s)); \
    } while (0)

/* The arguments of a test program run as `NAME MOLDSEG FIXTURES`: sets
 * `moldseg` and `fixtures` to their real paths; 0, or 2 with a message. */
static inline int cli_test_args(int argc, char **argv, const char *name)
{
    if (argc != 3) {
        fprintf(stderr, "usage: %s MOLDSEG FIXTURES\n", name);
        return 2;
    }
    static char bin[4096], fix[4096];
    if (!realpath(argv[1], bin) || !realpath(argv[2], fix)) {
        fprintf(stderr, "%s: %s or %s not found\n", name, argv[1], argv[2]);
        return 2;
    }
    moldseg = bin;
    fixtures = fix;
    return 0;
}

#endif /* MOLDSEG_CLI_TESTUTIL_H */
