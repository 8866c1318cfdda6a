/* moldseg compare — a result JSON against a burnoff sheet, Eq. (3). */
#include "cli/cli.h"

#include "moldseg/moldseg.h"

#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>

void ms_cli_help_compare(FILE *out)
{
    fprintf(out, "usage: moldseg compare RESULT.json SHEET.csv|SHEET.xlsx [--sheet NAME]\n"
                   "                       [--mixture LABEL] [--rate CM3_S] [--skip-bad-rows]\n"
                   "                       [--plot FILE.png|FILE.svg]\n"
                   "\n"
                   "The sheet's group is the one of the run's mixture and injection rate (kept\n"
                   "in the result), unless --mixture / --rate say otherwise; --sheet NAME\n"
                   "picks a workbook's sheet (default: the first).\n"
                   "RMSE = sqrt(1/n sum (simulated - measured)^2) over the quarters the sheet has.\n"
                   "--plot FILE plots the result along the flow path (as run --plot) with the\n"
                   "sheet's mean +- sd per quarter; the extension (.png, .svg) picks the format.\n");
}

int ms_cli_compare(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"mixture", required_argument, NULL, 'x'}, {"rate", required_argument, NULL, 'r'},
        {"skip-bad-rows", no_argument, NULL, 'k'}, {"help", no_argument, NULL, 'h'},
        {"plot", required_argument, NULL, 'P'},     {"sheet", required_argument, NULL, 's'},
        {NULL, 0, NULL, 0}};
    const char *mixture = NULL, *plot = NULL, *sheet_name = NULL;
    double rate = 0;
    int skip = 0, c;
    optind = 1;
    while ((c = ms_cli_getopt(argc, argv, "", longopts)) != -1) {
        switch (c) {
        case 'x': mixture = optarg; break;
        case 'r': {
            int usage = ms_cli_parse_rate("compare", optarg, &rate);
            if (usage)
                return usage;
            break;
        }
        case 'k': skip = 1; break;
        case 'P': plot = optarg; break;
        case 's': sheet_name = optarg; break;
        case 'h':
            ms_cli_help_compare(stdout);
            return 0;
        default: return ms_cli_bad_option("compare", c, argv, longopts);
        }
    }
    if (optind + 2 != argc)
        return ms_cli_usage("compare", "expected RESULT.json SHEET.csv|SHEET.xlsx");
    char plot_path[4096];
    const char *inputs[2] = {argv[optind], argv[optind + 1]};
    int rc = plot ? ms_plot_check_path("--plot", plot, inputs, 2, plot_path, sizeof plot_path) : 0;
    /* the whole result: its quarters' standard errors over seeds go into
     * the RMSE's, as in `run --measured` (ms_report_compare) */
    struct ms_report rep;
    if (!rc)
        rc = ms_report_read_json(argv[optind], &rep);
    if (rc)
        return ms_cli_fail(rc);
    /* the run's own mixture and rate pick the group unless told otherwise */
    if (!mixture)
        mixture = rep.mixture;
    if (!(rate > 0))
        rate = rep.injection_rate_cm3_s;
    struct ms_burnoff *b;
    if ((rc = ms_burnoff_read_sheet(argv[optind + 1], sheet_name, skip, &b))) {
        ms_report_clear(&rep);
        return ms_cli_fail(rc);
    }
    for (size_t i = 0; i < b->nskipped; i++)
        fprintf(stderr, "moldseg: skipped %s\n", b->skipped[i]);
    const struct ms_burnoff_group *g;
    rc = ms_burnoff_select(b, argv[optind + 1], mixture, rate, &g);
    if (!rc)
        rc = ms_report_compare(&rep, g);
    if (!rc)
        ms_comparison_print(&rep.comparison, stdout);
    if (!rc && plot) /* the result as the run has it, with this comparison */
        rc = ms_plot_report(&rep, plot, NULL);
    ms_report_clear(&rep);
    ms_burnoff_free(b);
    return rc ? ms_cli_fail(rc) : 0;
}
