/* moldseg fit — scene constants fitted to a campaign's burnoff sheets
 * (fit.h): options, the checks before any run, progress, the outputs. */
#include "cli/cli.h"

#include "moldseg/moldseg.h"

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void ms_cli_help_fit(FILE *out)
{
    fprintf(out,
            "usage: moldseg fit CAMPAIGN.ini --param SECTION.KEY=LO:HI [--param ...] [options]\n"
            "\n"
            "Fits real-valued scene keys (up to %d) so that the campaign's RMSE (Eq. 3 over\n"
            "every case's measured quarters) is least. Each evaluation runs the whole\n"
            "campaign (as moldseg sweep) at the trial values with the campaign's own seeds.\n"
            "One key: a grid of %d points, then Brent's minimiser (GSL); two or more:\n"
            "Nelder-Mead (GSL nmsimplex2) inside the bounds (a logistic transform; a log\n"
            "one for LO > 0 and HI >= 10 LO). The 95 %% interval of each key (and the\n"
            "correlations): from a quadratic response surface of the sum of squares fitted\n"
            "to a design of runs around the best point (one run's RMSE jitters: the DEM is\n"
            "chaotic), where it stays within 1.96^2 s^2 of its least; s a quarter's\n"
            "standard error (the sheets' sd/sqrt(n) and the seeds'), or the misfit where\n"
            "that is larger. The fitted values: the surface's minimum.\n"
            "Refused before any run (exit 2): a key that is not a real number, bounds\n"
            "reversed or outside the key's range, a case without a measurement, fewer\n"
            "measured quarters than keys. Ctrl-C writes the best point so far (exit 130).\n"
            "docs/calibration.md: which constants are worth fitting.\n"
            "\n"
            "  --param SECTION.KEY=LO:HI  a key to fit and its bounds, in the key's unit\n"
            "                  (repeatable), e.g. numerics.tearout_hold_c=0.1:10\n"
            "  --holdout loo|loo-refit|none  leave each case out, refit without it and report\n"
            "                  the RMSE of the left-out cases' prediction at the refits\n"
            "                  (held_out_rmse_wt_percent: what to quote) beside the\n"
            "                  in-sample RMSE. loo: each refit is the least of the other\n"
            "                  cases' response surface (from the fit's own runs), then\n"
            "                  one run of the left-out case (a case whose surface is not\n"
            "                  positive definite is refitted exactly); loo-refit: a\n"
            "                  search without each case (exact, about 15 runs a case);\n"
            "                  none (the default)\n"
            "  --jobs N        jobs at once in each evaluation (default: the cores)\n"
            "  --max-evaluations N  of one search (default %d)\n"
            "  --json FILE     parameters[] (key, value, low, high, correlation), rmse,\n"
            "                  held-out rmse, evaluations and the per-case table\n"
            "  --csv FILE      every evaluation: phase, values, RMSE, cost\n"
            "  --plot FILE.png|FILE.svg  the RMSE along each key through the fit, and the\n"
            "                  fitted against the measured quarters\n"
            "  --quiet         no line per evaluation on stderr\n"
            "  --help\n",
            MS_FIT_MAX_PARAMS, MS_FIT_GRID, MS_FIT_MAX_EVALUATIONS);
}

struct progress {
    size_t nparams;
    const struct ms_fit_param *params;
};

static void on_evaluation(void *arg, const struct ms_fit_evaluation *e, double best,
                          double seconds_left)
{
    const struct progress *p = arg;
    fprintf(stderr, "moldseg: fit: evaluation %zu (%s", e->index, ms_fit_phase_name(e->phase));
    if (e->left_out >= 0)
        fprintf(stderr, ", case %ld left out", e->left_out + 1);
    fprintf(stderr, "):");
    for (size_t i = 0; i < p->nparams; i++)
        fprintf(stderr, " %s=%.6g", p->params[i].key, e->x[i]);
    fprintf(stderr, ", RMSE %.4f wt%%, best %.4f, %.1f s; about %.0f s left\n",
            e->rmse_wt_percent, best, e->wall_s, seconds_left);
}

int ms_cli_fit(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"param", required_argument, NULL, 'p'}, {"holdout", required_argument, NULL, 'H'},
        {"jobs", required_argument, NULL, 'j'},  {"max-evaluations", required_argument, NULL, 'm'},
        {"csv", required_argument, NULL, 'c'},   {"json", required_argument, NULL, 'J'},
        {"plot", required_argument, NULL, 'P'},  {"quiet", no_argument, NULL, 'q'},
        {"help", no_argument, NULL, 'h'},        {NULL, 0, NULL, 0}};
    struct ms_fit_options o = {0};
    const char *csv = NULL, *json = NULL, *plot = NULL;
    int quiet = 0, c, rc;
    unsigned v;
    optind = 1;
    while ((c = getopt_long(argc, argv, "", longopts, NULL)) != -1) {
        switch (c) {
        case 'p':
            if (o.nparams == MS_FIT_MAX_PARAMS)
                return ms_cli_usage("fit", "at most 4 --param");
            if ((rc = ms_fit_parse_param(optarg, &o.params[o.nparams++])))
                return ms_cli_fail(rc);
            break;
        case 'H':
            if (strcmp(optarg, "loo") == 0)
                o.holdout_loo = MS_FIT_LOO_SURFACE;
            else if (strcmp(optarg, "loo-refit") == 0)
                o.holdout_loo = MS_FIT_LOO_REFIT;
            else if (strcmp(optarg, "none") == 0)
                o.holdout_loo = MS_FIT_LOO_NONE;
            else
                return ms_cli_usage("fit", "--holdout takes loo, loo-refit or none");
            break;
        case 'j':
            if (!ms_cli_whole_number(optarg, 1024, &v))
                return ms_cli_usage("fit", "--jobs needs a whole number 1-1024");
            o.jobs = v;
            break;
        case 'm':
            if (!ms_cli_whole_number(optarg, 100000, &v))
                return ms_cli_usage("fit", "--max-evaluations needs a whole number 1-100000");
            o.max_evaluations = v;
            break;
        case 'c': csv = optarg; break;
        case 'J': json = optarg; break;
        case 'P': plot = optarg; break;
        case 'q': quiet = 1; break;
        case 'h': ms_cli_help_fit(stdout); return 0;
        default: return ms_cli_usage("fit", "unknown option");
        }
    }
    if (optind + 1 != argc)
        return ms_cli_usage("fit", optind >= argc ? "missing CAMPAIGN.ini"
                                                  : "one campaign at a time");
    if (o.nparams == 0)
        return ms_cli_usage("fit", "no --param SECTION.KEY=LO:HI");
    const char *inputs[] = {argv[optind]};
    struct ms_cli_output out[3] = {{.opt = "--plot", .path = plot},
                                   {.opt = "--csv", .path = csv},
                                   {.opt = "--json", .path = json}};
    for (size_t k = 0; k < 3; k++)
        if ((rc = ms_cli_output_check(&out[k], inputs, 1)))
            return ms_cli_fail(rc);
    if ((rc = ms_cli_outputs_distinct(out, 3)))
        return ms_cli_fail(rc);
    struct ms_sweep *s;
    if ((rc = ms_sweep_load(argv[optind], &s)))
        return ms_cli_fail(rc);
    if ((rc = ms_fit_check(s, &o))) {
        ms_sweep_free(s);
        return ms_cli_fail(rc);
    }
    o.curves = plot != NULL;
    struct progress pg = {.nparams = o.nparams, .params = o.params};
    o.progress = quiet ? NULL : on_evaluation;
    o.arg = &pg;
    struct ms_fit_result *r = NULL;
    rc = ms_fit_run(s, &o, &r);
    /* a stop writes the best point so far; a failed run writes nothing */
    if (r && (!rc || rc == MS_ERR_STOPPED)) {
        ms_fit_print(r, stdout);
        int wrc = MS_OK;
        if (json)
            wrc = ms_fit_write_json(r, s, json);
        if (!wrc && csv)
            wrc = ms_fit_write_csv(r, csv);
        if (!wrc && plot)
            wrc = ms_fit_plot(r, plot, s->name);
        if (wrc)
            rc = wrc;
        else if (rc) /* the run's own words say nothing was written: the fit wrote */
            ms_error(rc, "fit: stopped (signal %d) after %zu evaluations; the best point so far "
                     "is written", ms_stop_signal(), r->nevals);
    }
    ms_fit_result_free(r);
    ms_sweep_free(s);
    return rc ? ms_cli_fail(rc) : 0;
}
