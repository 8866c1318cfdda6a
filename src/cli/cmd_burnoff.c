/* moldseg burnoff — Eq. (1) per row, mean and sd per quarter. */
#include "cli/cli.h"

#include "moldseg/moldseg.h"

#include <getopt.h>
#include <stdio.h>
#include <string.h>

void ms_cli_help_burnoff(FILE *out)
{
    fprintf(out, "usage: moldseg burnoff SHEET.csv|SHEET.xlsx [--sheet NAME] [--skip-bad-rows]\n"
                   "                       [--json FILE] [--csv FILE]\n"
                   "\n"
                   "Columns (any order, case-insensitive, grams): sample, quarter, m_cup,\n"
                   "m_sample_cup, m_ash; optional mixture, injection_rate_cm3_s, note.\n"
                   "phi = (m_ash - m_cup) / (m_sample_cup - m_cup) * 100 %% (Eq. 1).\n"
                   "An Excel workbook (.xlsx) is read from its first sheet, or the one --sheet\n"
                   "names; its header is the first row holding the required columns (title\n"
                   "rows above it are skipped), text cells may hold decimal commas.\n"
                   "\n"
                   "  --sheet NAME      the workbook's sheet to read (.xlsx only)\n"
                   "  --skip-bad-rows   skip unusable rows (listed) instead of failing\n"
                   "  --json FILE       write the rows (row, sample, quarter, masses, phi,\n"
                   "                    mixture, rate) and the groups (per quarter mean, sd,\n"
                   "                    n) as JSON\n"
                   "  --csv FILE        write the per-group, per-quarter table as CSV (mixture,\n"
                   "                    injection_rate_cm3_s, quarter, mean_wt_percent,\n"
                   "                    sd_wt_percent, n)\n"
                   "Outputs are written whole or not at all; FILE - is standard output (the\n"
                   "table on the terminal is then left out).\n");
}

int ms_cli_burnoff(int argc, char **argv)
{
    static const struct option longopts[] = {{"skip-bad-rows", no_argument, NULL, 'k'},
                                             {"sheet", required_argument, NULL, 's'},
                                             {"json", required_argument, NULL, 'j'},
                                             {"csv", required_argument, NULL, 'c'},
                                             {"help", no_argument, NULL, 'h'},
                                             {NULL, 0, NULL, 0}};
    int skip = 0, c;
    const char *sheet_name = NULL, *json = NULL, *csv = NULL;
    optind = 1;
    while ((c = ms_cli_getopt(argc, argv, "", longopts)) != -1) {
        if (c == 'k')
            skip = 1;
        else if (c == 's')
            sheet_name = optarg;
        else if (c == 'j')
            json = optarg;
        else if (c == 'c')
            csv = optarg;
        else if (c == 'h') {
            ms_cli_help_burnoff(stdout);
            return 0;
        } else
            return ms_cli_bad_option("burnoff", c, argv, longopts);
    }
    if (optind + 1 != argc)
        return ms_cli_usage("burnoff", "expected one SHEET.csv or SHEET.xlsx");
    const char *path = argv[optind];
    /* the outputs, before reading: writable, not the sheet, not each other */
    char a[4096], bpath[4096];
    int rc = MS_OK;
    if (json && (rc = ms_output_check("--json", json, &path, 1, a, sizeof a)))
        return ms_cli_fail(rc);
    if (csv && (rc = ms_output_check("--csv", csv, &path, 1, bpath, sizeof bpath)))
        return ms_cli_fail(rc);
    if (json && csv && (ms_output_same_file(a, bpath) || (!strcmp(a, "-") && !strcmp(bpath, "-"))))
        return ms_cli_fail(ms_error(MS_ERR_INPUT, "--json %s and --csv %s: the same %s", json,
                                    csv, strcmp(a, "-") == 0 ? "standard output" : "file"));
    struct ms_burnoff *b;
    rc = ms_burnoff_read_sheet(path, sheet_name, skip, &b);
    if (rc)
        return ms_cli_fail(rc);
    for (size_t i = 0; i < b->nskipped; i++)
        fprintf(stderr, "moldseg: skipped %s\n", b->skipped[i]);
    ms_output_set_begin(); /* both or neither */
    if (json)
        rc = ms_burnoff_write_json(b, path, json);
    if (!rc && csv)
        rc = ms_burnoff_write_csv(b, csv);
    rc = ms_output_set_end(rc);
    int to_stdout = (json && strcmp(json, "-") == 0) || (csv && strcmp(csv, "-") == 0);
    if (rc || to_stdout) {
        ms_burnoff_free(b);
        return rc ? ms_cli_fail(rc) : 0;
    }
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
