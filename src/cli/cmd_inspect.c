/* moldseg inspect — what export files hold. */
#include "cli/cli.h"

#include "moldseg/moldseg.h"

#include <stdio.h>
#include <string.h>

int ms_cli_inspect(int argc, char **argv)
{
    if (argc >= 2 && !strcmp(argv[1], "--help")) {
        printf("usage: moldseg inspect FILE...\n"
               "\n"
               "Lists what each file holds: for Moldflow XML every dataset (name, ID, data type,\n"
               "unit, components, independent variables, blocks, time range, value range,\n"
               "entities, \"no value\" count); for a Patran mesh nodes, elements, extent; for\n"
               "a CSV table its columns and ranges; for an HDF5 cache its datasets.\n");
        return 0;
    }
    if (argc < 2)
        return ms_cli_usage("inspect", "expected FILE...");
    for (int i = 1; i < argc; i++) {
        int rc = ms_inspect(argv[i], stdout);
        if (rc)
            return ms_cli_fail(rc);
    }
    return 0;
}
