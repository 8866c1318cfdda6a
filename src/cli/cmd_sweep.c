/* moldseg sweep / merge — a campaign of cases x seeds: on the local cores,
 * as one shard of a job array, and shards merged into one table. */
#include "cli/cli.h"

#include "moldseg/moldseg.h"

#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void ms_cli_help_sweep(FILE *out)
{
    fprintf(out,
            "usage: moldseg sweep CAMPAIGN.ini [options]\n"
            "\n"
            "Runs every case of a campaign (a matrix of scene-key values x seeds) and writes\n"
            "one results table: per case the mean and sd over seeds of each quarter's wt%%\n"
            "and of end - begin (quarter 4 - quarter 1), and the RMSE (Eq. 3) against the\n"
            "matching group of the burnoff sheet. The campaign file:\n"
            "  [campaign]  name, scene (base scene file), measured (burnoff sheet, .csv or\n"
            "              .xlsx), sheet (a workbook's sheet), seed (first seed, 1), seeds\n"
            "              (runs per case, 1), set = SECTION.KEY=VALUE (for every case;\n"
            "              repeatable; not numerics.seed, seeds or threads)\n"
            "  [axis NAME] LABEL = scene=FILE, measured=SHEET, sheet=NAME, SECTION.KEY=VALUE, ...\n"
            "              (values hold no commas; a label no '/', '=' or ':')\n"
            "The cases are every combination of one entry per axis; a job is one case with\n"
            "one seed, on one thread.\n"
            "\n"
            "  --jobs N        jobs at once (default: the cores / --job-threads)\n"
            "  --job-threads N threads inside each job (1-16, default 1: on two cores two\n"
            "                  jobs of one thread each run a campaign faster than one of\n"
            "                  two, docs/campaigns.md); the results are the same bytes\n"
            "  --shard I/N     run only jobs I-1, I-1+N, ... (1 <= I <= N) and write them with\n"
            "                  --out; `moldseg merge` makes the table of all shards. For a\n"
            "                  SLURM job array --array=1-N: --shard $SLURM_ARRAY_TASK_ID/N\n"
            "                  (tools/slurm/campaign.sbatch)\n"
            "  --out FILE      the shard's jobs (JSON), for merge (needs --shard; without it\n"
            "                  the whole campaign's jobs)\n"
            "  --csv FILE      the results table as CSV\n"
            "  --json FILE     the results table as JSON\n"
            "  --plot FILE.png|FILE.svg  end - begin against the injection rate, one line per\n"
            "                  bead size and content, mean +- sd over seeds, the sheet's too\n"
            "  --dry-run       check the campaign (every case's scene and sheet) and list\n"
            "                  its cases; no runs\n"
            "  --quiet         no line per finished job on stderr\n"
            "  --help\n");
}

void ms_cli_help_merge(FILE *out)
{
    fprintf(out,
            "usage: moldseg merge SHARD.json... [--csv FILE] [--json FILE] [--plot FILE]\n"
            "\n"
            "Combines the shard files of one campaign (moldseg sweep --shard I/N --out) into\n"
            "the results table, the same bytes as `moldseg sweep` in one process. Refused,\n"
            "naming the files: a shard missing or given twice, a shard with jobs missing,\n"
            "shards of different moldseg versions, campaigns, scenes, exports, sheets or\n"
            "seeds.\n"
            "\n"
            "  --csv FILE      the results table as CSV\n"
            "  --json FILE     the results table as JSON\n"
            "  --plot FILE.png|FILE.svg  the campaign's summary plot (as sweep --plot)\n"
            "  --help\n");
}

static void on_job(void *arg, size_t done, size_t total, const char *label, unsigned long seed)
{
    (void)arg;
    fprintf(stderr, "moldseg: sweep: %zu/%zu done (case %s, seed %lu)\n", done, total, label,
            seed);
}

/* The table outputs: checked before any work, written after. */
static int check_tables(const char *csv, const char *json, const char *shard_out,
                        const char *plot, const char *const *inputs, size_t n)
{
    static struct ms_cli_output out[4];
    out[0] = (struct ms_cli_output){.opt = "--plot", .path = plot};
    out[1] = (struct ms_cli_output){.opt = "--csv", .path = csv};
    out[2] = (struct ms_cli_output){.opt = "--json", .path = json};
    out[3] = (struct ms_cli_output){.opt = "--out", .path = shard_out};
    for (size_t k = 0; k < 4; k++) {
        int rc = ms_cli_output_check(&out[k], inputs, n);
        if (rc)
            return rc;
    }
    return ms_cli_outputs_distinct(out, 4);
}

static int write_tables(const struct ms_sweep *s, const char *csv, const char *json,
                        const char *plot)
{
    int rc = MS_OK;
    ms_output_set_begin(); /* all of them or none */
    if (csv)
        rc = ms_sweep_write_csv(s, csv);
    if (!rc && json)
        rc = ms_sweep_write_json(s, json);
    if (!rc && plot)
        rc = ms_sweep_plot(s, plot);
    return ms_output_set_end(rc);
}

/* Where the human table goes: standard output, unless --csv - or --json -
 * put machine output there (then stderr, so that the output parses). */
static FILE *human_out(const char *csv, const char *json)
{
    int machine = (csv && strcmp(csv, "-") == 0) || (json && strcmp(json, "-") == 0);
    return machine ? stderr : stdout;
}

int ms_cli_sweep(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"jobs", required_argument, NULL, 'j'}, {"shard", required_argument, NULL, 's'},
        {"out", required_argument, NULL, 'o'},  {"csv", required_argument, NULL, 'c'},
        {"json", required_argument, NULL, 'J'}, {"dry-run", no_argument, NULL, 'n'},
        {"plot", required_argument, NULL, 'P'}, {"job-threads", required_argument, NULL, 't'},
        {"quiet", no_argument, NULL, 'q'},      {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    const char *out = NULL, *csv = NULL, *json = NULL, *plot = NULL;
    unsigned jobs = 0, shard = 0, nshards = 0, job_threads = 1;
    int dry = 0, quiet = 0, c;
    optind = 1;
    while ((c = ms_cli_getopt(argc, argv, "", longopts)) != -1) {
        switch (c) {
        case 'j':
            if (!ms_cli_whole_number(optarg, 1024, &jobs))
                return ms_cli_usage("sweep", "--jobs needs a whole number 1-1024");
            break;
        case 't':
            if (!ms_cli_whole_number(optarg, MS_SIM_MAX_WORKERS, &job_threads))
                return ms_cli_usage("sweep", "--job-threads needs a whole number 1-16");
            break;
        case 's': {
            unsigned long i, n;
            char *end, *end2;
            errno = 0;
            i = strtoul(optarg, &end, 10);
            if (end == optarg || *end != '/' || optarg[0] == '-' || end[1] == '-')
                return ms_cli_usage("sweep", "--shard needs I/N");
            n = strtoul(end + 1, &end2, 10);
            if (end2 == end + 1 || *end2 || errno || n < 1 || n > 1000000 || i < 1 || i > n)
                return ms_cli_usage("sweep", "--shard I/N needs 1 <= I <= N");
            shard = (unsigned)i;
            nshards = (unsigned)n;
            break;
        }
        case 'o': out = optarg; break;
        case 'c': csv = optarg; break;
        case 'J': json = optarg; break;
        case 'P': plot = optarg; break;
        case 'n': dry = 1; break;
        case 'q': quiet = 1; break;
        case 'h': ms_cli_help_sweep(stdout); return 0;
        default: return ms_cli_bad_option("sweep", c, argv, longopts);
        }
    }
    if (optind + 1 != argc)
        return ms_cli_usage("sweep", optind >= argc ? "missing CAMPAIGN.ini"
                                                    : "one campaign at a time");
    if (nshards && !out)
        return ms_cli_usage("sweep", "--shard needs --out FILE for the shard's jobs");
    if (nshards && (csv || json || plot))
        return ms_cli_usage("sweep", "a shard has no table of its own: merge the shards "
                                     "(moldseg merge) for --csv, --json and --plot");
    const char *inputs[] = {argv[optind]};
    int rc = check_tables(csv, json, out, plot, inputs, 1);
    if (rc)
        return ms_cli_fail(rc);
    struct ms_sweep *s;
    if ((rc = ms_sweep_load(argv[optind], &s)))
        return ms_cli_fail(rc);
    if (dry) {
        printf("moldseg sweep --dry-run: %s: %zu case%s x %u seed%s = %zu jobs\n", s->name,
               s->ncases, s->ncases == 1 ? "" : "s", s->seeds, s->seeds == 1 ? "" : "s",
               s->njobs);
        for (size_t k = 0; k < s->ncases; k++)
            printf("  %-32s mixture '%s', %g cm3/s, %g um, %g wt%%%s%s\n", s->cases[k].label,
                   s->cases[k].mixture, s->cases[k].rate_cm3_s, s->cases[k].diameter_um,
                   s->cases[k].weight_percent, s->cases[k].has_measured ? ", sheet " : "",
                   s->cases[k].has_measured ? s->cases[k].measured_path : "");
        ms_sweep_free(s);
        return 0;
    }
    s->job_threads = job_threads;
    rc = ms_sweep_run(s, shard, nshards, jobs, quiet ? NULL : on_job, NULL);
    if (!rc && out)
        rc = ms_sweep_write_shard(s, out);
    if (!rc && !nshards) {
        ms_sweep_print(s, human_out(csv, json));
        rc = write_tables(s, csv, json, plot);
    } else if (!rc) {
        printf("moldseg sweep: %s: shard %u/%u done, jobs written to %s\n", s->name, shard,
               nshards, out);
    }
    ms_sweep_free(s);
    return rc ? ms_cli_fail(rc) : 0;
}

int ms_cli_merge(int argc, char **argv)
{
    static const struct option longopts[] = {{"csv", required_argument, NULL, 'c'},
                                             {"json", required_argument, NULL, 'J'},
                                             {"plot", required_argument, NULL, 'P'},
                                             {"help", no_argument, NULL, 'h'},
                                             {NULL, 0, NULL, 0}};
    const char *csv = NULL, *json = NULL, *plot = NULL;
    int c;
    optind = 1;
    while ((c = ms_cli_getopt(argc, argv, "", longopts)) != -1) {
        switch (c) {
        case 'c': csv = optarg; break;
        case 'J': json = optarg; break;
        case 'P': plot = optarg; break;
        case 'h': ms_cli_help_merge(stdout); return 0;
        default: return ms_cli_bad_option("merge", c, argv, longopts);
        }
    }
    if (optind >= argc)
        return ms_cli_usage("merge", "missing SHARD.json files");
    const char *const *paths = (const char *const *)argv + optind;
    size_t n = (size_t)(argc - optind);
    int rc = check_tables(csv, json, NULL, plot, paths, n);
    if (rc)
        return ms_cli_fail(rc);
    struct ms_sweep *s;
    if ((rc = ms_sweep_merge(paths, n, &s)))
        return ms_cli_fail(rc);
    ms_sweep_print(s, human_out(csv, json));
    rc = write_tables(s, csv, json, plot);
    ms_sweep_free(s);
    return rc ? ms_cli_fail(rc) : 0;
}
