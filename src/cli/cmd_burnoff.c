/* moldseg burnoff — Eq. (1) per row, mean and sd per quarter. */
#include "cli/cli.h"

#include "moldseg/moldseg.h"

#include <getopt.h>
#include <stdio.h>

void ms_cli_help_burnoff(FILE *out)
{
    fprintf(out, "usage: moldseg burnoff SHEET.csv [--skip-bad-rows]\n"
                   "\n"
                   "Columns (any order, case-insensitive, grams): sample, quarter, m_cup,\n"
                   "m_sample_cup, m_ash; optional mixture, injection_rate_cm3_s, note.\n"
                   "phi = (m_ash - m_cup) / (m_sample_cup - m_cup) * 100 %% (Eq. 1).\n");
}

int ms_cli_burnoff(int argc, char **argv)
{
    static const struct option longopts[] = {{"skip-bad-rows", no_argument, NULL, 'k'},
                                             {"help", no_argument, NULL, 'h'},
                                             {NULL, 0, NULL, 0}};
    int skip = 0, c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "", longopts, NULL)) != -1) {
        if (c == 'k')
            skip = 1;
        else if (c == 'h') {
            ms_cli_help_burnoff(stdout);
            return 0;
        } else
            return ms_cli_usage("burnoff", "unknown option");
    }
    if (optind + 1 != argc)
        return ms_cli_usage("burnoff", "expected one SHEET.csv");
    struct ms_burnoff *b;
    int rc = ms_burnoff_read(argv[optind], skip, &b);
    if (rc)
        return ms_cli_fail(rc);
    for (size_t i = 0; i < b->nskipped; i++)
        fprintf(stderr, "moldseg: skipped %s\n", b->skipped[i]);
    printf("row  sample            quarter  phi (wt%%)\n");
    for (size_t i = 0; i < b->nrows; i++)
        printf("%4zu  %-16s  %7d  %9.3f\n", b->rows[i].line, b->rows[i].sample, b->rows[i].quarter,
               b->rows[i].phi_percent);
    for (size_t g = 0; g < b->ngroups; g++) {
        const struct ms_burnoff_group *gr = &b->groups[g];
        printf("\nmixture '%s'", gr->mixture);
        if (gr->rate_cm3_s > 0)
            printf(", %g cm3/s", gr->rate_cm3_s);
        printf("\nquarter  mean wt%%   sd wt%%   n\n");
        for (int q = 0; q < MS_QUARTERS; q++)
            if (gr->count[q] > 1)
                printf("%7d  %8.3f  %7.3f  %zu\n", q + 1, gr->mean_percent[q], gr->sd_percent[q],
                       gr->count[q]);
            else if (gr->count[q]) /* one specimen: no standard deviation */
                printf("%7d  %8.3f  %7s  %zu\n", q + 1, gr->mean_percent[q], "-", gr->count[q]);
    }
    ms_burnoff_free(b);
    return 0;
}
