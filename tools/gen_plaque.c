/* gen_plaque — GENERATED fixture exports of the reference plaque, as CSV.
 *
 * Not a molding simulator and not measured data: an analytic model of the
 * 80 x 80 x 2 mm plaque filled through a film gate, good enough to exercise
 * every stage of moldseg. (A thermal filling model replaces it later.)
 *
 *   fill time        volume balance through the full thickness:
 *                    t_f(x) = x W H / Q
 *   frozen layer     per wall s = 2 xi sqrt(alpha (t - t_f)) (Neumann
 *                    conduction solution, erf(xi) = (T_nf - T_w)/(T_m - T_w)),
 *                    capped by a flow balance: conduction through the frozen
 *                    layer, k (T_nf - T_w)/s, equals the heat the melt brings,
 *                    k (T_m - T_nf)/delta, with delta = (alpha x H / U)^(1/3)
 *                    the Leveque thermal boundary layer (U = Q/(W H)).
 *   velocity         power-law (index n) profile between the frozen layers
 *                    carrying q = Q/W per unit width.
 *
 * usage: gen_plaque export --rate CM3_S --out DIR [--stations N] [--layers N]
 *                          [--frames N] [--frozen on|off]
 *        gen_plaque burnoff --out FILE --wt PERCENT [--gradient WT] [--scatter WT]
 *                           [--specimens N] [--seed N] [--mixture LABEL] [--rate CM3_S]
 */
#include <errno.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "ms_config.h"

/* Reference plaque (DESIGN.md) and process. */
static const double L = 80e-3, W = 80e-3, H = 2e-3; /* m */
static const double T_MELT = 230.0, T_WALL = 30.0;  /* degC, process settings */
/* Representative PP (the values issue 4 lists): no-flow temperature 130 degC,
 * k = 0.17 W/(m K), cp = 2700 J/(kg K), melt density 738 kg/m^3, power-law
 * index n = 0.2895 (Cross-WLF n of a public Moldflow PP grade). */
static const double T_NOFLOW = 130.0;
static const double K_MELT = 0.17, CP = 2700.0, RHO_MELT = 738.0;
static const double N_INDEX = 0.2895;

struct gen {
    double Q, q, U, alpha, xi;
    int stations, layers, frames;
    int frozen;     /* 0: no frozen layer (isothermal reference case) */
};

static double solve_xi(double target)
{
    double lo = 0.0, hi = 5.0;
    for (int i = 0; i < 200; i++) {
        double mid = 0.5 * (lo + hi);
        if (erf(mid) < target)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

static double fill_time(const struct gen *g, double x) { return x / g->U; }

static double frozen_per_wall(const struct gen *g, double x, double t)
{
    double tf = fill_time(g, x);
    if (t <= tf || !g->frozen)
        return 0.0;
    double s = 2.0 * g->xi * sqrt(g->alpha * (t - tf));
    double delta = cbrt(g->alpha * x * H / g->U);
    double cap = delta * (T_NOFLOW - T_WALL) / (T_MELT - T_NOFLOW);
    s = fmin(s, cap);
    return fmin(s, 0.45 * H);
}

static double velocity(const struct gen *g, double s, double z)
{
    double h = 0.5 * H - s;
    if (fabs(z) >= h)
        return 0.0;
    double n = N_INDEX;
    double uc = g->q * (2 * n + 1) / (2 * h * (n + 1));
    return uc * (1.0 - pow(fabs(z) / h, 1.0 + 1.0 / n));
}

static void header(FILE *fp, const struct gen *g, const char *what)
{
    fprintf(fp,
            "# GENERATED fixture (%s), not a simulator export, not measured.\n"
            "# tool: tools/gen_plaque (moldseg %s), analytic plaque model (see the tool's source)\n"
            "# parameters: Q = %g cm3/s, L = %g mm, W = %g mm, H = %g mm, power-law n = %g,\n"
            "#   alpha = %.5g m2/s (k %g, cp %g, rho %g), T_melt %g C, T_wall %g C, T_noflow %g C,\n"
            "#   xi = %.6f, %d stations, %d layers, %d frames (every %g %% of the fill), frozen layer %s\n",
            what, MS_VERSION, g->Q * 1e6, L * 1e3, W * 1e3, H * 1e3, N_INDEX, g->alpha, K_MELT, CP,
            RHO_MELT, T_MELT, T_WALL, T_NOFLOW, g->xi, g->stations, g->layers, g->frames,
            100.0 / g->frames, g->frozen ? "on" : "off");
}

static FILE *open_out(const char *dir, const char *name)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *fp = fopen(path, "w");
    if (!fp)
        fprintf(stderr, "gen_plaque: %s: %s\n", path, strerror(errno));
    return fp;
}

static int write_export(const struct gen *g, const char *dir)
{
    mkdir(dir, 0777);
    FILE *ft = open_out(dir, "fill_time.csv"), *ve = open_out(dir, "velocity.csv"),
         *fr = open_out(dir, "frozen.csv");
    if (!ft || !ve || !fr)
        return 1;
    header(ft, g, "fill time");
    header(ve, g, "velocity");
    header(fr, g, "frozen layer fraction");
    fprintf(ft, "node,x_mm,y_mm,z_mm,fill_time_s\n");
    fprintf(ve, "time_s,node,x_mm,zeta,u_m_s\n");
    fprintf(fr, "time_s,node,x_mm,frozen_fraction\n");
    double t_end = fill_time(g, L);
    for (int i = 0; i < g->stations; i++) {
        double x = L * i / (g->stations - 1);
        fprintf(ft, "%d,%.6f,%.6f,%.6f,%.9e\n", i + 1, x * 1e3, 0.5 * W * 1e3, 0.0,
                fill_time(g, x));
    }
    for (int k = 0; k <= g->frames; k++) {
        double t = t_end * k / g->frames;
        for (int i = 0; i < g->stations; i++) {
            double x = L * i / (g->stations - 1);
            /* a station the front has not reached has no value: no rows */
            if (fill_time(g, x) > t * (1 + 1e-12))
                continue;
            double s = frozen_per_wall(g, x, t);
            fprintf(fr, "%.9e,%d,%.6f,%.9e\n", t, i + 1, x * 1e3, 2.0 * s / H);
            for (int j = 0; j < g->layers; j++) {
                double zeta = -1.0 + 2.0 * j / (g->layers - 1);
                fprintf(ve, "%.9e,%d,%.6f,%.6f,%.9e\n", t, i + 1, x * 1e3, zeta,
                        velocity(g, s, 0.5 * zeta * H));
            }
        }
    }
    int bad = ferror(ft) || ferror(ve) || ferror(fr);
    bad |= fclose(ft) | fclose(ve) | fclose(fr);
    return bad;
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

static int write_burnoff(const char *path, double wt, double gradient, double scatter,
                         int specimens, unsigned long seed, const char *mixture, double rate)
{
    FILE *fp = fopen(path, "w");
    if (!fp) {
        fprintf(stderr, "gen_plaque: %s: %s\n", path, strerror(errno));
        return 1;
    }
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, seed);
    fprintf(fp,
            "# GENERATED burnoff sheet: a round-trip fixture, NOT lab measurements.\n"
            "# tool: tools/gen_plaque burnoff (moldseg %s); assumed content per quarter\n"
            "#   w_q = %g + %g * (2.5 - q) / 1.5 wt%% (q = 1..4), specimen scatter sd %g wt%%,\n"
            "#   %d specimens per quarter, cups 20-30 g, samples 1-4 g, weighings rounded\n"
            "#   to 0.1 mg, seed %lu\n",
            MS_VERSION, wt, gradient, scatter, specimens, seed);
    fprintf(fp, "sample;quarter;m_cup;m_sample_cup;m_ash;mixture;injection_rate_cm3_s;note\n");
    for (int s = 1; s <= specimens; s++) {
        for (int q = 1; q <= 4; q++) {
            double w = wt + gradient * (2.5 - q) / 1.5 + gsl_ran_gaussian(rng, scatter);
            double cup = 20.0 + 10.0 * gsl_rng_uniform(rng);
            double sample = 1.0 + 3.0 * gsl_rng_uniform(rng);
            double m_cup = round(cup * 1e4) / 1e4;
            double m_sc = round((cup + sample) * 1e4) / 1e4;
            double m_ash = round((cup + sample * w / 100.0) * 1e4) / 1e4;
            fprintf(fp, "P%d-Q%d;%d;", s, q, q);
            put_num(fp, m_cup, 4);
            fputc(';', fp);
            put_num(fp, m_sc, 4);
            fputc(';', fp);
            put_num(fp, m_ash, 4);
            fprintf(fp, ";%s;", mixture);
            put_num(fp, rate, 0);
            fprintf(fp, ";generated\n");
        }
    }
    gsl_rng_free(rng);
    return fclose(fp) != 0;
}

static const char *arg(int argc, char **argv, const char *name, const char *def)
{
    for (int i = 2; i + 1 < argc; i++)
        if (!strcmp(argv[i], name))
            return argv[i + 1];
    return def;
}

int main(int argc, char **argv)
{
    if (argc < 2 || (strcmp(argv[1], "export") && strcmp(argv[1], "burnoff"))) {
        fprintf(stderr, "usage: gen_plaque export --rate CM3_S --out DIR [--stations N] "
                        "[--layers N] [--frames N] [--frozen on|off]\n"
                        "       gen_plaque burnoff --out FILE --wt PERCENT [--gradient WT] "
                        "[--scatter WT] [--specimens N] [--seed N] [--mixture L] [--rate R]\n");
        return 2;
    }
    const char *out = arg(argc, argv, "--out", NULL);
    if (!out) {
        fprintf(stderr, "gen_plaque: --out is required\n");
        return 2;
    }
    if (!strcmp(argv[1], "burnoff"))
        return write_burnoff(out, atof(arg(argc, argv, "--wt", "25")),
                             atof(arg(argc, argv, "--gradient", "1")),
                             atof(arg(argc, argv, "--scatter", "0.3")),
                             atoi(arg(argc, argv, "--specimens", "3")),
                             strtoul(arg(argc, argv, "--seed", "7"), NULL, 10),
                             arg(argc, argv, "--mixture", "25wt%-125um"),
                             atof(arg(argc, argv, "--rate", "20")));
    struct gen g;
    g.Q = atof(arg(argc, argv, "--rate", "20")) * 1e-6;
    g.stations = atoi(arg(argc, argv, "--stations", "81"));
    g.layers = atoi(arg(argc, argv, "--layers", "41"));
    g.frames = atoi(arg(argc, argv, "--frames", "25"));
    g.frozen = strcmp(arg(argc, argv, "--frozen", "on"), "off") != 0;
    if (!(g.Q > 0) || g.stations < 2 || g.layers < 3 || g.frames < 1) {
        fprintf(stderr, "gen_plaque: bad --rate, --stations, --layers or --frames\n");
        return 2;
    }
    g.q = g.Q / W;
    g.U = g.q / H;
    g.alpha = K_MELT / (RHO_MELT * CP);
    g.xi = solve_xi((T_NOFLOW - T_WALL) / (T_MELT - T_WALL));
    return write_export(&g, out);
}
