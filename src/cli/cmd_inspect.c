/* moldseg inspect — what export files hold. */
#include "cli/cli.h"

#include "moldseg/moldseg.h"

#include <stdio.h>
#include <string.h>

void ms_cli_help_inspect(FILE *out)
{
    fprintf(out, "usage: moldseg inspect FILE...\n"
               "\n"
               "Lists what each file holds: for Moldflow XML every dataset (name, ID, data type,\n"
               "unit, components, independent variables, blocks, time range, value range,\n"
               "entities, \"no value\" count); for a Patran mesh nodes, elements, extent; for\n"
               "a CSV table its columns and ranges; for an HDF5 cache its datasets.\n"
               "Then checks each file as run would: every problem run would refuse (non-numbers,\n"
               "out-of-range values, unknown units, duplicate IDs or rows, times that go back,\n"
               "damaged cache frames) is listed as a PROBLEM line with FILE:LINE; the exit\n"
               "status is 2 when any file has one.\n");
}

int ms_cli_inspect(int argc, char **argv)
{
    if (argc >= 2 && !strcmp(argv[1], "--help")) {
        ms_cli_help_inspect(stdout);
        return 0;
    }
    if (argc < 2)
        return ms_cli_usage("inspect", "expected FILE...");
    int worst = 0;
    for (int i = 1; i < argc; i++) { /* every file, whatever an earlier one had */
        int rc = ms_inspect(argv[i], stdout);
        fflush(stdout);
        if (rc)
            worst = ms_cli_fail(rc);
    }
    return worst;
}
