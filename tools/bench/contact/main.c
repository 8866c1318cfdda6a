/* bench_contact — the contact-kernel throughput on the peers' benchmark
 * scene (contact.h); tools/bench/contact-vs-peers runs it against LAMMPS
 * and LIGGGHTS. It measures the contact kernel alone, not a flow run. */
#include "contact.h"

#include "moldseg/error.h"

#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void help(FILE *out)
{
    struct bench_contact_scene sc;
    bench_contact_default(&sc);
    fprintf(out, "usage: bench_contact [--steps N] [--threads 1|2] [--skin-um S] [--no-simd]\n"
                   "\n"
                   "The contact-throughput scene of tools/bench/lammps-contact.in (and\n"
                   "liggghts-contact.in): %.0f um beads on a %.0f um simple cubic lattice in a\n"
                   "periodic %.2f mm cube, velocities uniform in [-1, 1] m/s drawn as LAMMPS draws\n"
                   "them, k = %g N/m, dt = %g s, skin %.1f um, %lu steps, one thread (or two:\n"
                   "the same bytes). This is the contact kernel alone, not a flow run.\n"
                   "--skin-um sets the pair list's skin (um); the peers' inputs use %.1f.\n"
                   "--no-simd: the pair search's plain loop instead of its AVX-512 scan (used\n"
                   "where the processor has AVX-512F and VL; the same bytes either way).\n"
                   "Prints particle-steps per second (steps only, setup not counted), and the\n"
                   "kinetic energy and contacts per particle at the peers' thermo steps.\n",
                   sc.diameter_m * 1e6, sc.lattice_m * 1e6, sc.box_m * 1e3, sc.stiffness_N_m,
                   sc.time_step_s, sc.skin_m * 1e6, sc.steps, sc.skin_m * 1e6);
}

static int usage(const char *what)
{
    fprintf(stderr, "bench_contact: %s (see bench_contact --help)\n", what);
    return 2;
}

int main(int argc, char **argv)
{
    static const struct option longopts[] = {{"steps", required_argument, NULL, 's'},
                                             {"threads", required_argument, NULL, 't'},
                                             {"skin-um", required_argument, NULL, 'k'},
                                             {"no-simd", no_argument, NULL, 'n'},
                                             {"help", no_argument, NULL, 'h'},
                                             {NULL, 0, NULL, 0}};
    struct bench_contact_scene sc;
    bench_contact_default(&sc);
    int c;
    while ((c = getopt_long(argc, argv, "", longopts, NULL)) != -1) {
        switch (c) {
        case 's': {
            char *end;
            long v = strtol(optarg, &end, 10);
            if (*end || v < 1)
                return usage("--steps needs a positive whole number");
            sc.steps = (unsigned long)v;
            break;
        }
        case 't': {
            char *end;
            long v = strtol(optarg, &end, 10);
            if (*end || v < 1 || v > 2)
                return usage("--threads needs 1 or 2");
            sc.threads = (unsigned)v;
            break;
        }
        case 'k': {
            char *end;
            double v = strtod(optarg, &end);
            if (*end || !(v > 0.0 && v < 1e4))
                return usage("--skin-um needs a length in um, above 0");
            sc.skin_m = v * 1e-6;
            break;
        }
        case 'n': sc.simd = 0; break;
        case 'h':
            help(stdout);
            return 0;
        default: return usage("unknown option");
        }
    }
    if (optind != argc)
        return usage("takes no arguments");
    struct bench_contact_result r;
    int rc = bench_contact_run(&sc, &r);
    if (rc) {
        fprintf(stderr, "bench_contact: %s\n", ms_error_message());
        return ms_status_exit_code(rc);
    }
    printf("bench_contact: %zu beads, %lu steps, %u thread(s), skin %.1f um, %lu pair-list builds, "
           "pair search %s\n",
           r.n, r.steps, r.threads, sc.skin_m * 1e6, r.rebuilds, r.simd ? "avx512" : "plain");
    printf("%8s %14s %12s\n", "step", "ke_J", "contacts");
    for (size_t i = 0; i < r.n_thermo; i++)
        printf("%8lu %14.6e %12.6f\n", r.thermo_step[i], r.thermo_ke_J[i], r.thermo_contacts[i]);
    printf("loop time %.3f s, %.4g particle-steps/s, %.1f ns per particle-step, %.0f bytes per "
           "bead\n",
           r.seconds, r.particle_steps_per_s, 1e9 / r.particle_steps_per_s, r.bytes_per_bead);
    return 0;
}
