/* moldseg CLI — what every command shares: failures and usage errors
 * printed the one way, the --rate option, outputs checked before any work
 * (cli.h). It calls no command. */
#include "cli/cli.h"

#include "moldseg/error.h"
#include "moldseg/output.h"
#include "moldseg/plot.h"

#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int ms_cli_fail(int status)
{
    fprintf(stderr, "moldseg: %s\n", ms_error_message());
    return ms_status_exit_code(status);
}

int ms_cli_usage(const char *cmd, const char *what)
{
    fprintf(stderr, "moldseg %s: %s (see moldseg %s --help)\n", cmd, what, cmd);
    return 2;
}

int ms_cli_output_check(struct ms_cli_output *o, const char *const *inputs, size_t n)
{
    if (!o->path)
        return MS_OK;
    return strcmp(o->opt, "--plot") == 0 || strcmp(o->opt, "--map-plot") == 0
               ? ms_plot_check_path(o->opt, o->path, inputs, n, o->resolved, sizeof o->resolved)
               : ms_output_check(o->opt, o->path, inputs, n, o->resolved, sizeof o->resolved);
}

int ms_cli_outputs_distinct(const struct ms_cli_output *out, size_t n)
{
    const char *whats[16], *paths[16], *resolved[16];
    if (n > 16)
        return ms_error(MS_ERR_INPUT, "more than 16 outputs");
    for (size_t i = 0; i < n; i++) {
        whats[i] = out[i].opt;
        paths[i] = out[i].path;
        resolved[i] = out[i].path ? out[i].resolved : NULL;
    }
    return ms_output_distinct(whats, paths, resolved, n);
}

int ms_cli_parse_rate(const char *cmd, const char *arg, double *rate)
{
    char *end;
    *rate = strtod(arg, &end);
    if (*end || !(*rate > 0))
        return ms_cli_usage(cmd, "--rate needs a positive number (cm3/s)");
    return 0;
}

int ms_cli_getopt(int argc, char **argv, const char *shortopts, const struct option *longopts)
{
    /* getopt's own messages off: ms_cli_bad_option says it once, our way
     * (a leading ':' tells a missing argument from an unknown option) */
    char spec[32];
    snprintf(spec, sizeof spec, ":%s", shortopts);
    opterr = 0;
    return getopt_long(argc, argv, spec, longopts, NULL);
}

int ms_cli_bad_option(const char *cmd, int c, char **argv, const struct option *longopts)
{
    char what[512];
    const char *arg = optind > 0 ? argv[optind - 1] : "";
    if (c == ':' && optopt && optopt < 128 && strncmp(arg, "--", 2) != 0)
        snprintf(what, sizeof what, "option -%c needs an argument", optopt);
    else if (c == ':')
        snprintf(what, sizeof what, "option %.400s needs an argument", arg);
    else if (optopt && optopt < 128 && strncmp(arg, "--", 2) != 0)
        snprintf(what, sizeof what, "unknown option '-%c'", optopt);
    else {
        /* --name=VALUE of an option that takes none, or a name it lacks */
        size_t n = strcspn(arg + 2, "=");
        for (const struct option *o = longopts; o->name; o++)
            if (arg[0] == '-' && arg[1] == '-' && arg[2 + n] == '=' && strlen(o->name) == n &&
                strncmp(o->name, arg + 2, n) == 0) {
                snprintf(what, sizeof what, "option --%s takes no argument", o->name);
                return ms_cli_usage(cmd, what);
            }
        snprintf(what, sizeof what, "unknown option '%.400s'", arg);
    }
    return ms_cli_usage(cmd, what);
}

int ms_cli_exit(int rc)
{
    /* Everything printed on standard output reached it, or the command
     * fails: a full disk or a closed pipe under `> FILE` is no success. */
    errno = 0;
    int flushed = fflush(stdout) == 0;
    int err = errno;
    if (flushed && !ferror(stdout))
        return rc;
    if (err)
        fprintf(stderr, "moldseg: standard output: cannot write: %s\n", strerror(err));
    else
        fprintf(stderr, "moldseg: standard output: cannot write (a write failed)\n");
    return rc ? rc : ms_status_exit_code(MS_ERR_IO);
}

int ms_cli_whole_number(const char *arg, unsigned long hi, unsigned *v)
{
    char *end;
    errno = 0;
    unsigned long x = strtoul(arg, &end, 10);
    if (end == arg || *end || errno || x < 1 || x > hi || arg[0] == '-')
        return 0;
    *v = (unsigned)x;
    return 1;
}
