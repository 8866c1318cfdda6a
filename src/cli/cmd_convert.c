/* moldseg convert — any export to the HDF5 cache format. */
#include "cli/cli.h"
#include "common/clock.h"

#include "moldseg/moldseg.h"

#include <getopt.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

void ms_cli_help_convert(FILE *out)
{
    fprintf(out, "usage: moldseg convert INPUT... -o FILE.h5 [--format auto|csv|moldflow|hdf5]\n"
                   "                       [--map NAME=QUANTITY]... [--note TEXT] [--quiet]\n"
                   "                       [--xdmf FILE.xmf]\n"
                   "       moldseg convert CACHE.h5 --xdmf FILE.xmf\n"
                   "\n"
                   "Reads an export (the CSV tables of one case, or a cache) and writes the\n"
                   "HDF5 cache (docs/formats.md). A run on the cache gives the same result\n"
                   "as on its source. --map reads a differently named Moldflow result as\n"
                   "fill_time, velocity, frozen, shear_rate, viscosity or temperature;\n"
                   "--note is kept as the cache's 'note'\n"
                   "attribute (say there that a file is generated, and how). On a terminal a\n"
                   "progress line shows what is read or written (none with --quiet).\n"
                   "--xdmf also writes an XDMF sidecar of the cache for ParaView (File > Open\n"
                   "FILE.xmf): u (and w), frozen fraction, shear rate, viscosity and\n"
                   "temperature, as the cache holds them, on the (zeta, x) stations over time;\n"
                   "it references the cache's datasets (keep the two together). Without -o,\n"
                   "the one INPUT must be a cache: only the sidecar is written.\n");
}

/* The progress line on a terminal: what is being read or written, how far
 * (stderr only, at most four updates a second). */
struct convert_progress {
    double last;
    int shown;
};

static void show_progress(void *arg, const char *what, double done, double total)
{
    struct convert_progress *cp = arg;
    double t = ms_now_s();
    if (cp->shown && t - cp->last < 0.25 && done < total)
        return;
    cp->last = t;
    cp->shown = 1;
    if (total > 0)
        fprintf(stderr, "\rmoldseg: %s %.0f %%\033[K", what, 100.0 * done / total);
    else
        fprintf(stderr, "\rmoldseg: %s\033[K", what);
    fflush(stderr);
}

int ms_cli_convert(int argc, char **argv)
{
    static const struct option longopts[] = {{"output", required_argument, NULL, 'o'},
                                             {"format", required_argument, NULL, 'f'},
                                             {"map", required_argument, NULL, 'm'},
                                             {"note", required_argument, NULL, 'n'},
                                             {"quiet", no_argument, NULL, 'q'},
                                             {"xdmf", required_argument, NULL, 'X'},
                                             {"help", no_argument, NULL, 'h'},
                                             {NULL, 0, NULL, 0}};
    const char *output = NULL, *format = "auto", *note = "", *xdmf = NULL;
    int quiet = 0;
    struct ms_import_options opt;
    memset(&opt, 0, sizeof opt);
    int c;
    optind = 1;
    while ((c = ms_cli_getopt(argc, argv, "o:", longopts)) != -1) {
        switch (c) {
        case 'o': output = optarg; break;
        case 'f': format = optarg; break;
        case 'n': note = optarg; break;
        case 'q': quiet = 1; break;
        case 'X': xdmf = optarg; break;
        case 'm': {
            char msg[256];
            if (ms_import_options_add_map(&opt, optarg, msg, sizeof msg))
                return ms_cli_usage("convert", msg); /* what is wrong, the quantities */
            break;
        }
        case 'h':
            ms_cli_help_convert(stdout);
            return 0;
        default: return ms_cli_bad_option("convert", c, argv, longopts);
        }
    }
    if (!output && !xdmf)
        return ms_cli_usage("convert", "missing -o FILE.h5");
    if (optind >= argc)
        return ms_cli_usage("convert", "missing INPUT files");
    if (!output && optind + 1 == argc) { /* --xdmf alone: the sidecar of an existing cache */
        int rc = ms_vis_cache_xdmf(argv[optind], xdmf);
        if (!rc)
            printf("moldseg convert: %s: XDMF sidecar of %s\n", xdmf, argv[optind]);
        return rc ? ms_cli_fail(rc) : 0;
    }
    if (!output)
        return ms_cli_usage("convert", "--xdmf without -o takes one cache (INPUT.h5)");
    const char *const *paths = (const char *const *)(argv + optind);
    size_t n = (size_t)(argc - optind);
    char target[4096];
    int rc = ms_output_check("-o", output, paths, n, target, sizeof target);
    if (!rc && strcmp(target, "-") == 0)
        rc = ms_error(MS_ERR_INPUT, "-o -: the HDF5 cache cannot go to standard output");
    char side[4096];
    if (!rc && xdmf && (rc = ms_output_check("--xdmf", xdmf, paths, n, side, sizeof side)) == 0 &&
        ms_output_same_file(side, target))
        rc = ms_error(MS_ERR_INPUT, "--xdmf %s: is the cache -o %s", xdmf, output);
    if (rc)
        return ms_cli_fail(rc);
    struct ms_export *ex = ms_export_new();
    if (!ex)
        return ms_cli_fail(MS_ERR_NOMEM);
    struct convert_progress cp = {0, 0};
    if (!quiet && isatty(STDERR_FILENO))
        ms_import_set_progress(show_progress, &cp);
    rc = ms_import_files(format, paths, n, MS_Q_ALL, &opt, ex);
    if (!rc && ms_stop_signal())
        rc = ms_error(MS_ERR_STOPPED, "stopped (signal %d) after reading the export; nothing "
                      "was written", ms_stop_signal());
    if (rc) {
        ms_export_free(ex);
        ms_import_set_progress(NULL, NULL);
        if (cp.shown)
            fprintf(stderr, "\r\033[K");
        return ms_cli_fail(rc);
    }
    char sources[4096] = "";
    for (size_t i = 0; i < n; i++) {
        size_t len = strlen(sources);
        snprintf(sources + len, sizeof sources - len, "%s%s", i ? "; " : "", paths[i]);
    }
    struct ms_export_info info;
    ms_export_describe(ex, &info);
    /* the cache and its sidecar together (the sidecar read from the
     * cache's temporary file): a refusal leaves the old cache */
    ms_output_set_begin();
    rc = ms_export_write_h5(ex, output, info.importer, sources, note);
    if (!rc && xdmf)
        rc = ms_vis_cache_xdmf(output, xdmf);
    rc = ms_output_set_end(rc);
    ms_import_set_progress(NULL, NULL);
    if (cp.shown) /* the line goes before anything else is said */
        fprintf(stderr, "\r\033[K");
    cp.shown = 0;
    if (!rc && info.summary[0])
        fprintf(stderr, "moldseg: import: %s\n", info.summary);
    if (!rc) {
        printf("moldseg convert: %s: %zu velocity frames x %zu stations x %zu layers, %zu fill-time "
               "stations",
               output, info.frames, info.stations, info.layers, info.fill_stations);
        for (unsigned q = MS_Q_FROZEN; q <= MS_Q_TEMPERATURE; q <<= 1)
            if (info.have & q)
                printf(", %s", ms_quantity_label(q));
        printf("\n");
    }
    if (!rc && xdmf)
        printf("moldseg convert: %s: XDMF sidecar of %s\n", xdmf, output);
    ms_export_free(ex);
    ms_import_set_progress(NULL, NULL);
    if (cp.shown)
        fprintf(stderr, "\r\033[K");
    return rc ? ms_cli_fail(rc) : 0;
}
