/* moldseg — command line: wires the library's stages, nothing more. */
#include "cli/cli.h"

#include "moldseg/error.h"
#include "moldseg/output.h"
#include "moldseg/plot.h"
#include "ms_config.h"

#include <gsl/gsl_errno.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

void ms_cli_usage_text(FILE *out)
{
    fprintf(out,
            "usage: moldseg COMMAND [options]\n"
            "\n"
            "Filler segregation in injection-molded parts: a DEM pass of the filler\n"
            "through exported filling results, per-quarter content, RMSE versus burnoff.\n"
            "\n"
            "commands:\n"
            "  run SCENE.ini      simulate a scene (or --dry-run to plan it)\n"
            "  burnoff SHEET      filler content of a lab burnoff sheet (.csv, .xlsx), Eq. (1)\n"
            "  compare RESULT.json SHEET  RMSE of a result against a sheet, Eq. (3)\n"
            "  convert INPUT... -o FILE.h5    an export to the HDF5 cache\n"
            "  inspect FILE...    what export files hold (any format)\n"
            "  sweep CAMPAIGN.ini a campaign of cases x seeds (or one --shard I/N of it)\n"
            "  merge SHARD.json...  the results table of a campaign's shards\n"
            "\n"
            "  moldseg COMMAND --help    options of a command\n"
            "  moldseg --version\n");
}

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
    return strcmp(o->opt, "--plot") == 0
               ? ms_plot_check_path(o->opt, o->path, inputs, n, o->resolved, sizeof o->resolved)
               : ms_output_check(o->opt, o->path, inputs, n, o->resolved, sizeof o->resolved);
}

int ms_cli_outputs_distinct(const struct ms_cli_output *out, size_t n)
{
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; out[i].path && j < n; j++)
            if (out[j].path && strcmp(out[i].resolved, "-") != 0 &&
                strcmp(out[i].resolved, out[j].resolved) == 0)
                return ms_error(MS_ERR_INPUT, "%s %s and %s %s: the same file", out[i].opt,
                                out[i].path, out[j].opt, out[j].path);
    return MS_OK;
}

/* SIGINT / SIGTERM: the first asks the run (or the cache being written) to
 * stop at its next step, which removes its temporary files and says where
 * it stopped; a second one ends the process at once, after removing the
 * temporary files of the outputs still being written. */
static void on_signal(int sig)
{
    if (ms_stop_signal()) {
        ms_output_remove_all();
        signal(sig, SIG_DFL);
        raise(sig);
        return;
    }
    ms_stop_request(sig);
}

int main(int argc, char **argv)
{
    gsl_set_error_handler_off();
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    if (argc < 2) {
        ms_cli_usage_text(stderr);
        return 2;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
        ms_cli_usage_text(stdout);
        return 0;
    }
    if (!strcmp(cmd, "--version")) {
        printf("moldseg %s\n", MS_VERSION);
        return 0;
    }
    if (!strcmp(cmd, "run"))
        return ms_cli_run(argc - 1, argv + 1);
    if (!strcmp(cmd, "burnoff"))
        return ms_cli_burnoff(argc - 1, argv + 1);
    if (!strcmp(cmd, "compare"))
        return ms_cli_compare(argc - 1, argv + 1);
    if (!strcmp(cmd, "convert"))
        return ms_cli_convert(argc - 1, argv + 1);
    if (!strcmp(cmd, "inspect"))
        return ms_cli_inspect(argc - 1, argv + 1);
    if (!strcmp(cmd, "sweep"))
        return ms_cli_sweep(argc - 1, argv + 1);
    if (!strcmp(cmd, "merge"))
        return ms_cli_merge(argc - 1, argv + 1);
    if (!strcmp(cmd, "man")) /* the manual page, from the help texts (the build writes it) */
        return ms_cli_man(stdout);
    fprintf(stderr, "moldseg: unknown command '%s'\n", cmd);
    ms_cli_usage_text(stderr);
    return 2;
}
