/* moldseg CLI — the commands: one table that drives the dispatch (main.c),
 * the usage (`moldseg --help`) and the manual page (cmd_man.c). A new
 * command is its file and one line here. */
#include "cli/cli.h"

#include <stdio.h>

/* In the order of the usage and of the man page's sections. */
const struct ms_cli_command ms_cli_commands[] = {
    {"run", "run SCENE.ini      simulate a scene (or --dry-run to plan it)", ms_cli_run, ms_cli_help_run},
    {"burnoff", "burnoff SHEET      filler content of a lab burnoff sheet (.csv, .xlsx), Eq. (1)", ms_cli_burnoff, ms_cli_help_burnoff},
    {"compare", "compare RESULT.json SHEET  RMSE of a result against a sheet, Eq. (3)", ms_cli_compare, ms_cli_help_compare},
    {"convert", "convert INPUT... -o FILE.h5    an export to the HDF5 cache", ms_cli_convert, ms_cli_help_convert},
    {"inspect", "inspect FILE...    what export files hold (any format)", ms_cli_inspect, ms_cli_help_inspect},
    {"sweep", "sweep CAMPAIGN.ini a campaign of cases x seeds (or one --shard I/N of it)", ms_cli_sweep, ms_cli_help_sweep},
    {"merge", "merge SHARD.json...  the results table of a campaign's shards", ms_cli_merge, ms_cli_help_merge},
    {"fit", "fit CAMPAIGN.ini --param SECTION.KEY=LO:HI  scene constants fitted to the campaign's sheets", ms_cli_fit, ms_cli_help_fit},
};
const size_t ms_cli_n_commands = sizeof ms_cli_commands / sizeof ms_cli_commands[0];

void ms_cli_usage_text(FILE *out)
{
    fprintf(out, "usage: moldseg COMMAND [options]\n"
                 "\n"
                 "Filler segregation in injection-molded parts: a DEM pass of the filler\n"
                 "through exported filling results, per-quarter content, RMSE versus burnoff.\n"
                 "\n"
                 "commands:\n");
    for (size_t i = 0; i < ms_cli_n_commands; i++)
        fprintf(out, "  %s\n", ms_cli_commands[i].usage);
    fprintf(out, "  man                the manual page moldseg.1 (roff) on standard output\n"
                 "\n"
                 "  moldseg COMMAND --help    options of a command\n"
                 "  moldseg --version\n");
}
