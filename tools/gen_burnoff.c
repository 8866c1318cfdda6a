/* gen_burnoff — GENERATED burnoff sheets (round-trip fixtures, not lab
 * measurements), in the lab's CSV dialect: ';' and decimal commas.
 *
 * The true content of each quarter comes either from a moldseg result
 * (--from RESULT.json: its per-quarter wt%) or from an assumed profile
 * (--wt W --gradient G: w_q = W + G (2.5 - q) / 1.5). Each specimen adds a
 * scatter (normal, sd --scatter wt%), is weighed in a cup of 20-30 g as a
 * sample of 1-4 g, and every weighing is rounded to the balance's 0.1 mg.
 * Glass survives the burnoff, the polymer does not: m_ash = m_cup + m_s w.
 *
 * usage: gen_burnoff --out FILE [--append] (--from RESULT.json | --wt W [--gradient G])
 *                    [--scatter SD] [--specimens N] [--seed N] --mixture LABEL --rate CM3_S
 */
#include <errno.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "moldseg/moldseg.h"
#include "ms_config.h"

static const char *arg(int argc, char **argv, const char *name, const char *def)
{
    for (int i = 1; i + 1 < argc; i++)
        if (!strcmp(argv[i], name))
            return argv[i + 1];
    return def;
}

static int flag(int argc, char **argv, const char *name)
{
    for (int i = 1; i < argc; i++)
        if (!strcmp(argv[i], name))
            return 1;
    return 0;
}

/* Decimal comma for the ';' sheet. */
static void put_num(FILE *fp, double v, int decimals)
{
    char buf[64];
    snprintf(buf, sizeof buf, "%.*f", decimals, v);
    for (char *c = buf; *c; c++)
        if (*c == '.')
            *c = ',';
    fputs(buf, fp);
}

/* Balance resolution: 0.1 mg. */
static double weigh(double g)
{
    return round(g * 1e4) / 1e4;
}

int main(int argc, char **argv)
{
    const char *out = arg(argc, argv, "--out", NULL), *from = arg(argc, argv, "--from", NULL);
    const char *mixture = arg(argc, argv, "--mixture", NULL), *rate = arg(argc, argv, "--rate", NULL);
    if (!out || !mixture || !rate || (!from && !arg(argc, argv, "--wt", NULL))) {
        fprintf(stderr, "usage: gen_burnoff --out FILE [--append] (--from RESULT.json | --wt W "
                        "[--gradient G]) [--scatter SD] [--specimens N] [--seed N] --mixture L "
                        "--rate CM3_S\n");
        return 2;
    }
    double wq[MS_QUARTERS];
    char source[512];
    if (from) {
        if (ms_report_read_quarters(from, wq)) {
            fprintf(stderr, "gen_burnoff: %s\n", ms_error_message());
            return 2;
        }
        const char *base = strrchr(from, '/');
        snprintf(source, sizeof source, "the moldseg result %s", base ? base + 1 : from);
    } else {
        double wt = atof(arg(argc, argv, "--wt", "25")), g = atof(arg(argc, argv, "--gradient", "1"));
        for (int q = 0; q < MS_QUARTERS; q++)
            wq[q] = wt + g * (2.5 - (q + 1)) / 1.5;
        snprintf(source, sizeof source, "an assumed profile %g + %g (2.5 - q) / 1.5 wt%%", wt, g);
    }
    double scatter = atof(arg(argc, argv, "--scatter", "0.3"));
    int specimens = atoi(arg(argc, argv, "--specimens", "3"));
    unsigned long seed = strtoul(arg(argc, argv, "--seed", "7"), NULL, 10);
    int append = flag(argc, argv, "--append");
    FILE *fp = fopen(out, append ? "a" : "w");
    if (!fp) {
        fprintf(stderr, "gen_burnoff: %s: %s\n", out, strerror(errno));
        return 1;
    }
    if (!append)
        fprintf(fp,
                "# GENERATED burnoff sheet: a round-trip fixture, NOT lab measurements.\n"
                "# tool: tools/gen_burnoff (moldseg %s): true content per quarter from a moldseg\n"
                "#   run (or an assumed profile, as the rows below say), specimen scatter,\n"
                "#   cups 20-30 g, samples 1-4 g, weighings rounded to 0.1 mg\n"
                "sample;quarter;m_cup;m_sample_cup;m_ash;mixture;injection_rate_cm3_s;note\n",
                MS_PROJECT_VERSION);
    fprintf(fp, "# %s at %s cm3/s: %s, scatter sd %g wt%%, %d specimens, seed %lu\n", mixture,
            rate, source, scatter, specimens, seed);
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, seed);
    for (int s = 1; s <= specimens; s++) {
        for (int q = 1; q <= MS_QUARTERS; q++) {
            double w = fmin(99.0, fmax(0.0, wq[q - 1] + gsl_ran_gaussian(rng, scatter)));
            double cup = 20.0 + 10.0 * gsl_rng_uniform(rng);
            double sample = 1.0 + 3.0 * gsl_rng_uniform(rng);
            fprintf(fp, "%s-R%s-P%d-Q%d;%d;", mixture, rate, s, q, q);
            put_num(fp, weigh(cup), 4);
            fputc(';', fp);
            put_num(fp, weigh(cup + sample), 4);
            fputc(';', fp);
            put_num(fp, weigh(cup + sample * w / 100.0), 4);
            fprintf(fp, ";%s;%s;generated\n", mixture, rate);
        }
    }
    gsl_rng_free(rng);
    return fclose(fp) != 0;
}
