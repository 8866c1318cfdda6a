/* moldseg bench — benchmarks that measure and print. */
#include "cli/cli.h"

#include "moldseg/moldseg.h"

#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void ms_cli_help_bench(FILE *out)
{
    struct ms_bench_contact_scene sc;
    ms_bench_contact_default(&sc);
    fprintf(out, "usage: moldseg bench contact [--steps N] [--threads 1|2] [--skin-um S]\n"
                   "\n"
                   "The contact-throughput scene of tools/bench/lammps-contact.in (and\n"
                   "liggghts-contact.in): %.0f um beads on a %.0f um simple cubic lattice in a\n"
                   "periodic %.2f mm cube, velocities uniform in [-1, 1] m/s drawn as LAMMPS draws\n"
                   "them, k = %g N/m, dt = %g s, skin %.1f um, %lu steps, one thread (or two:\n"
                   "the same bytes).\n"
                   "--skin-um sets the pair list's skin (um); the peers' inputs use %.1f.\n"
                   "Prints particle-steps per second (steps only, setup not counted), and the\n"
                   "kinetic energy and contacts per particle at the peers' thermo steps.\n",
                   sc.diameter_m * 1e6, sc.lattice_m * 1e6, sc.box_m * 1e3, sc.stiffness_N_m,
                   sc.time_step_s, sc.skin_m * 1e6, sc.steps, sc.skin_m * 1e6);
}

static int bench_contact(int argc, char **argv)
{
    static const struct option longopts[] = {{"steps", required_argument, NULL, 's'},
                                             {"threads", required_argument, NULL, 't'},
                                             {"skin-um", required_argument, NULL, 'k'},
                                             {"help", no_argument, NULL, 'h'},
                                             {NULL, 0, NULL, 0}};
    struct ms_bench_contact_scene sc;
    ms_bench_contact_default(&sc);
    int c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "", longopts, NULL)) != -1) {
        switch (c) {
        case 's': {
            char *end;
            long v = strtol(optarg, &end, 10);
            if (*end || v < 1)
                return ms_cli_usage("bench", "--steps needs a positive whole number");
            sc.steps = (unsigned long)v;
            break;
        }
        case 't': {
            char *end;
            long v = strtol(optarg, &end, 10);
            if (*end || v < 1 || v > 2)
                return ms_cli_usage("bench", "--threads needs 1 or 2");
            sc.threads = (unsigned)v;
            break;
        }
        case 'k': {
            char *end;
            double v = strtod(optarg, &end);
            if (*end || !(v > 0.0 && v < 1e4))
                return ms_cli_usage("bench", "--skin-um needs a length in um, above 0");
            sc.skin_m = v * 1e-6;
            break;
        }
        case 'h':
            ms_cli_help_bench(stdout);
            return 0;
        default: return ms_cli_usage("bench", "unknown option");
        }
    }
    if (optind != argc)
        return ms_cli_usage("bench", "contact takes no arguments");
    struct ms_bench_contact_result r;
    int rc = ms_bench_contact_run(&sc, &r);
    if (rc)
        return ms_cli_fail(rc);
    printf("moldseg bench contact: %zu beads, %lu steps, %u thread(s), skin %.1f um, %lu pair-list builds\n", r.n,
           r.steps, r.threads, sc.skin_m * 1e6, r.rebuilds);
    printf("%8s %14s %12s\n", "step", "ke_J", "contacts");
    for (size_t i = 0; i < r.n_thermo; i++)
        printf("%8lu %14.6e %12.6f\n", r.thermo_step[i], r.thermo_ke_J[i], r.thermo_contacts[i]);
    printf("loop time %.3f s, %.4g particle-steps/s, %.1f ns per particle-step, %.0f bytes per "
           "bead\n",
           r.seconds, r.particle_steps_per_s, 1e9 / r.particle_steps_per_s, r.bytes_per_bead);
    return 0;
}

int ms_cli_bench(int argc, char **argv)
{
    if (argc >= 2 && !strcmp(argv[1], "contact"))
        return bench_contact(argc - 1, argv + 1);
    if (argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
        ms_cli_help_bench(stdout);
        return 0;
    }
    return ms_cli_usage("bench", "expected a benchmark: contact");
}
