/* moldseg — command line: wires the library's stages, nothing more. The
 * commands come from the one table (commands.c). */
#include "cli/cli.h"

#include "moldseg/error.h"
#include "moldseg/output.h"
#include "ms_config.h"

#include <gsl/gsl_errno.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

/* SIGINT / SIGTERM: the first asks the run (or the cache being written) to
 * stop at its next step, which removes its temporary files and says where
 * it stopped; a second one ends the process at once, after removing the
 * temporary files of the outputs still being written. */
static void on_signal(int sig)
{
    if (ms_stop_signal()) {
        ms_output_block_creation(); /* none made on another thread after the removal */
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
        return ms_cli_exit(0);
    }
    if (!strcmp(cmd, "--version")) {
        printf("moldseg %s\n", MS_VERSION);
        return ms_cli_exit(0);
    }
    /* every command's exit goes through ms_cli_exit: what it printed on
     * standard output reached it, or the exit says it did not */
    for (size_t i = 0; i < ms_cli_n_commands; i++)
        if (!strcmp(cmd, ms_cli_commands[i].name))
            return ms_cli_exit(ms_cli_commands[i].run(argc - 1, argv + 1));
    if (!strcmp(cmd, "man"))
        return ms_cli_exit(ms_cli_man_command(argc - 1, argv + 1));
    fprintf(stderr, "moldseg: unknown command '%s'\n", cmd);
    ms_cli_usage_text(stderr);
    return 2;
}
