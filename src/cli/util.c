/* moldseg CLI — what every command shares: failures and usage errors
 * printed the one way, the --rate option, outputs checked before any work
 * (cli.h). It calls no command. */
#include "cli/cli.h"

#include "moldseg/error.h"
#include "moldseg/output.h"
#include "moldseg/plot.h"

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
