/* thermal_fill — GENERATED fixture exports of the plaque from the 2.5-D
 * thermal filling model (tools/fillmodel), as CSV tables:
 *   fill_time.csv, velocity.csv, frozen.csv, temperature.csv
 * Not a commercial simulator's output and not measured.
 *
 * usage: thermal_fill --rate CM3_S --out DIR [--summary] [--extras]
 *                     [--names en|zh-de] [--PARAM VALUE]...
 *   parameters (defaults in fillmodel.c): --L-mm --W-mm --H-mm --melt-C
 *   --wall-C --noflow-C --k --cp --rho --n --tau-star --D1 --D2 --D3 --A1
 *   --A2 --nx --nz --frames --dt-max-s --heating 0|1
 * --summary prints, at the end of fill, frozen thickness and centre-line
 * velocity along the flow (docs/fillmodel.md).
 * --extras also writes shear_rate.{csv,xml} (Moldflow ID 1584, 1/s) and
 * viscosity.{csv,xml} (ID 1595, Pa-s): the model's shear rate |du/dz| by
 * differences of the written velocity profile, and its Cross-WLF viscosity
 * at that rate and the layer's temperature (capped at 1e12 Pa s where the
 * melt is near the no-flow temperature, where the WLF law runs away).
 * --names zh-de writes the XML result names as a Moldflow installed in
 * Chinese or German would (IDs unchanged; UTF-8): fill time, frozen layer
 * fraction and shear rate in German, velocity, temperature and viscosity in
 * Chinese.
 */
#include "fillmodel/fillmodel.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "ms_config.h"

struct opt {
    const char *name;
    double *d;
    size_t *z;
    int *i;
    double scale, offset; /* stored = value * scale + offset */
};

static FILE *open_out(const char *dir, const char *name)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *fp = fopen(path, "w");
    if (!fp)
        fprintf(stderr, "thermal_fill: %s: %s\n", path, strerror(errno));
    return fp;
}

static void header(FILE *fp, const struct fm_params *p, const char *what)
{
    fprintf(fp,
            "# GENERATED fixture (%s), not a simulator export, not measured.\n"
            "# tool: tools/thermal_fill (moldseg %s), 2.5-D thermal filling model (tools/fillmodel)\n"
            "# parameters: Q = %g cm3/s, L = %g mm, W = %g mm, H = %g mm, T_melt = %g C, "
            "T_wall = %g C, T_noflow = %g C,\n"
            "#   k = %g W/(m K), cp = %g J/(kg K), rho = %g kg/m3, Cross-WLF n = %g, tau* = %g Pa,\n"
            "#   D1 = %g Pa s, D2 = %g K, D3 = %g K/Pa, A1 = %g, A2 = %g K, viscous heating %s,\n"
            "#   %zu stations, %zu half-thickness intervals, %zu frames (every %g %% of the fill)\n",
            what, MS_PROJECT_VERSION, p->Q * 1e6, p->L * 1e3, p->W * 1e3, p->H * 1e3,
            p->T_melt - 273.15,
            p->T_wall - 273.15, p->T_noflow - 273.15, p->k, p->cp, p->rho, p->n, p->tau_star,
            p->D1, p->D2, p->D3, p->A1, p->A2, p->viscous_heating ? "on" : "off", p->nx, p->nz,
            p->frames, 100.0 / (double)p->frames);
}

/* Midplane mesh: 3 rows of nodes across the width (y = 0, W/2, W); IDs
 * not contiguous, as in real meshes. */
#define ROWS 3

static int localized;    /* --names zh-de */
static int extras;       /* --extras */

/* A result's name as the XML carries it. */
static const char *result_name(long id, const char *english)
{
    static const struct {
        long id;
        const char *name;
    } zh_de[] = {{1610, "Füllzeit"}, {1491, "Anteil erstarrte Schicht"},
                 {1584, "Schergeschwindigkeit"}, {1750, "速度"}, {1540, "温度"}, {1595, "粘度"}};
    for (size_t i = 0; localized && i < sizeof zh_de / sizeof zh_de[0]; i++)
        if (zh_de[i].id == id)
            return zh_de[i].name;
    return english;
}
static long node_id(const struct fm_result *r, size_t i, size_t row)
{
    return 7 + 10 * (long)(row * r->nx + i);
}

static int write_patran(const struct fm_params *p, const struct fm_result *r, const char *dir)
{
    FILE *fp = open_out(dir, "plaque.pat");
    if (!fp)
        return 1;
    size_t nx = r->nx;
    fprintf(fp, "25       0       0       1       0       0       0       0       0\r\n");
    fprintf(fp, "GENERATED plaque midplane mesh, tools/thermal_fill (moldseg %s)\r\n",
            MS_PROJECT_VERSION);
    fprintf(fp, "26       0       0       1%8zu%8zu       0       0       0\r\n", ROWS * nx,
            2 * (nx - 1) * (ROWS - 1));
    fprintf(fp, "GENERATED\r\n");
    for (size_t row = 0; row < ROWS; row++)
        for (size_t i = 0; i < nx; i++) {
            fprintf(fp, " 1%8ld       0       2       0       0       0       0       0\r\n",
                    node_id(r, i, row));
            /* E16.9 fields; negative values would run together, as in real files */
            fprintf(fp, "%16.9E%16.9E%16.9E\r\n", r->x[i], p->W * (double)row / (ROWS - 1), 0.0);
            fprintf(fp, "1G       6       0       0  000000\r\n");
        }
    long eid = 5001;
    for (size_t row = 0; row + 1 < ROWS; row++)
        for (size_t i = 0; i + 1 < nx; i++) {
            long a = node_id(r, i, row), b = node_id(r, i + 1, row), c = node_id(r, i + 1, row + 1),
                 d = node_id(r, i, row + 1);
            long tri[2][3] = {{a, b, c}, {a, c, d}};
            for (int t = 0; t < 2; t++) {
                fprintf(fp, " 2%8ld       3       2       0       0       0       0       0\r\n",
                        eid++);
                fprintf(fp, "       3       0       1       0 0.000000000E+00 0.000000000E+00 "
                            "0.000000000E+00\r\n");
                fprintf(fp, "%8ld%8ld%8ld\r\n", tri[t][0], tri[t][1], tri[t][2]);
            }
        }
    fprintf(fp, "99       0       0       1       0       0       0       0       0\r\n");
    return fclose(fp) != 0;
}

/* Moldflow-style XML (docs/formats.md, Moldflow XML) with the quirks of real exports:
 * windows-1252 declaration, CRLF, a comment before HEADER, padded text, a
 * stray "/>" line after each block's IndpVar, %f Values, %.4e DeptValues,
 * 1e30 for "no value". */
static FILE *xml_open(const char *dir, const char *file, const struct fm_params *p,
                      const char *name, long id, const char *unit, int ncomp, int nindep,
                      int layered)
{
    FILE *fp = open_out(dir, file);
    if (!fp)
        return NULL;
    /* localized names need UTF-8; the English files keep the windows-1252
     * declaration of real exports */
    const char *deg = localized ? "\xc2\xb0" : "\xb0";
    name = result_name(id, name);
    fprintf(fp, "<?xml version=\"1.0\" encoding=\"%s\"?>\r\n", localized ? "UTF-8" : "windows-1252");
    fprintf(fp, "<!-- GENERATED by tools/thermal_fill (moldseg %s), not a Moldflow export: "
                "Q = %g cm3/s, T_melt = %g %sC, T_wall = %g %sC%s -->\r\n",
            MS_PROJECT_VERSION, p->Q * 1e6, p->T_melt - 273.15, deg, p->T_wall - 273.15, deg,
            localized ? "; result names localized (names zh-de)" : "");
    fprintf(fp, "<MoldflowXMLDocument>\r\n<HEADER><NAME> Moldflow Simulation Results XML "
                "Writer</NAME><Version> 1.00</Version></HEADER>\r\n");
    fprintf(fp, "<Dataset Name=\"%s\" ID=\"%ld\">\r\n", name, id);
    fprintf(fp, "<DataType> NDDT(Node data)</DataType>\r\n");
    fprintf(fp, "<DeptVar Name=\"%s\" Unit=\"%s\"/>\r\n", name, unit);
    fprintf(fp, "<NumberOfComponents>%4d</NumberOfComponents>\r\n", ncomp);
    fprintf(fp, "<NumberOfIndpVariables>%4d</NumberOfIndpVariables>\r\n", nindep);
    if (nindep >= 1)
        fprintf(fp, "<IndpVar Name=\"Time\" Unit=\"s\"/>\r\n");
    if (layered)
        fprintf(fp, "<IndpVar Name=\"Normalized thickness\" Unit=\"\"/>\r\n");
    return fp;
}

static void xml_blocks_begin(FILE *fp, size_t nblocks)
{
    fprintf(fp, "<Blocks>\r\n<NumberOfBlocks>%4zu</NumberOfBlocks>\r\n", nblocks);
}

static void xml_block_begin(FILE *fp, size_t index, const double *t, const double *zeta)
{
    fprintf(fp, "<Block Index=\"%zu\">\r\n", index);
    if (t)
        fprintf(fp, "<IndpVar Name=\"Time\" Value=\"%f\" Unit=\"s\"/>\r\n/>\r\n", *t);
    if (zeta)
        fprintf(fp, "<IndpVar Name=\"Normalized thickness\" Value=\"%f\" Unit=\"\"/>\r\n/>\r\n",
                *zeta);
    fprintf(fp, "<NumberOfDependentVariables>   1</NumberOfDependentVariables>\r\n<Data>\r\n");
}

static void xml_block_end(FILE *fp) { fprintf(fp, "</Data>\r\n</Block>\r\n"); }

static int xml_close(FILE *fp)
{
    fprintf(fp, "</Blocks>\r\n</Dataset>\r\n</MoldflowXMLDocument>\r\n");
    return fclose(fp) != 0;
}

/* The layered quantities, in the unit they are written in. */
enum layered { L_VELOCITY, L_TEMPERATURE, L_SHEAR_RATE, L_VISCOSITY };

/* |du/dz| (1/s) of layer l at station i: differences of the profile over z
 * (centred inside, one-sided at the walls). */
static double shear_rate(const struct fm_params *p, const struct fm_result *r,
                         const struct fm_frame *f, size_t i, size_t l)
{
    size_t nl = r->nlayers, a = l > 0 ? l - 1 : l, b = l + 1 < nl ? l + 1 : l;
    double dz = (r->zeta[b] - r->zeta[a]) * 0.5 * p->H;
    return fabs(f->u[i * nl + b] - f->u[i * nl + a]) / dz;
}

static double layered_value(const struct fm_params *p, const struct fm_result *r,
                            const struct fm_frame *f, enum layered what, size_t i, size_t l)
{
    size_t nl = r->nlayers;
    switch (what) {
    case L_VELOCITY: return f->u[i * nl + l];
    case L_TEMPERATURE: return f->T[i * nl + l] - 273.15; /* C */
    case L_SHEAR_RATE: return shear_rate(p, r, f, i, l);
    case L_VISCOSITY: {
        /* Cross-WLF at the layer's temperature and shear rate (fillmodel.h) */
        double eta0 = fm_eta0(p, f->T[i * nl + l]), g = shear_rate(p, r, f, i, l);
        double eta = eta0 / (1.0 + pow(eta0 * g / p->tau_star, 1.0 - p->n));
        return isfinite(eta) && eta < 1e12 ? eta : 1e12;
    }
    }
    return 0.0;
}

/* A layered result, one value per layer and node, a block per frame. */
static int write_layered(const char *dir, const char *file, const struct fm_params *p,
                         const struct fm_result *r, const char *name, long id, const char *unit,
                         enum layered what)
{
    size_t nx = r->nx, nl = r->nlayers;
    FILE *fp = xml_open(dir, file, p, name, id, unit, (int)nl, 2, 1);
    if (!fp)
        return 1;
    xml_blocks_begin(fp, r->nframes);
    for (size_t k = 0; k < r->nframes; k++) {
        const struct fm_frame *f = &r->frames[k];
        xml_block_begin(fp, k + 1, &f->t, NULL);
        for (size_t row = 0; row < ROWS; row++)
            for (size_t i = 0; i < nx; i++) {
                fprintf(fp, "<NodeData ID=\"%ld\"><DeptValues>", node_id(r, i, row));
                for (size_t l = 0; l < nl; l++)
                    fprintf(fp, " %.4e", i < f->filled ? layered_value(p, r, f, what, i, l) : 1e30);
                fprintf(fp, " </DeptValues></NodeData>\r\n");
            }
        xml_block_end(fp);
    }
    return xml_close(fp);
}

static int write_xml(const struct fm_params *p, const struct fm_result *r, const char *dir)
{
    size_t nx = r->nx;
    int bad = 0;
    /* fill time: one block, no time */
    FILE *fp = xml_open(dir, "fill_time.xml", p, "Fill time", 1610, "s", 1, 0, 0);
    if (!fp)
        return 1;
    xml_blocks_begin(fp, 1);
    xml_block_begin(fp, 1, NULL, NULL);
    for (size_t row = 0; row < ROWS; row++)
        for (size_t i = 0; i < nx; i++)
            fprintf(fp, "<NodeData ID=\"%ld\"><DeptValues> %.4e </DeptValues></NodeData>\r\n",
                    node_id(r, i, row), r->fill_time[i]);
    xml_block_end(fp);
    bad |= xml_close(fp);
    /* frozen layer fraction: a block per frame */
    fp = xml_open(dir, "frozen.xml", p, "Frozen layer fraction", 1491, "", 1, 1, 0);
    if (!fp)
        return 1;
    xml_blocks_begin(fp, r->nframes);
    for (size_t k = 0; k < r->nframes; k++) {
        const struct fm_frame *f = &r->frames[k];
        xml_block_begin(fp, k + 1, &f->t, NULL);
        for (size_t row = 0; row < ROWS; row++)
            for (size_t i = 0; i < nx; i++) {
                if (i < f->filled)
                    fprintf(fp, "<NodeData ID=\"%ld\"><DeptValues> %.4e </DeptValues></NodeData>\r\n",
                            node_id(r, i, row), f->frozen[i]);
                else
                    fprintf(fp, "<NodeData ID=\"%ld\"><DeptValues> 1.0000e+30 </DeptValues></NodeData>\r\n",
                            node_id(r, i, row));
            }
        xml_block_end(fp);
    }
    bad |= xml_close(fp);
    /* velocity and temperature: a block per time, one value per layer
     * (NumberOfComponents = layers, uniform from -1 to 1) — the compact one
     * of the two layouts */
    bad |= write_layered(dir, "velocity.xml", p, r, "Velocity", 1750, "m/s", L_VELOCITY);
    bad |= write_layered(dir, "temperature.xml", p, r, "Temperature", 1540, "C", L_TEMPERATURE);
    if (extras) {
        bad |= write_layered(dir, "shear_rate.xml", p, r, "Shear rate", 1584, "1/s", L_SHEAR_RATE);
        bad |= write_layered(dir, "viscosity.xml", p, r, "Viscosity", 1595, "Pa-s", L_VISCOSITY);
    }
    return bad;
}

static int write_csv(const struct fm_params *p, const struct fm_result *r, const char *dir)
{
    mkdir(dir, 0777);
    FILE *ft = open_out(dir, "fill_time.csv"), *ve = open_out(dir, "velocity.csv"),
         *fr = open_out(dir, "frozen.csv"), *te = open_out(dir, "temperature.csv");
    if (!ft || !ve || !fr || !te)
        return 1;
    header(ft, p, "fill time");
    header(ve, p, "velocity");
    header(fr, p, "frozen layer fraction");
    header(te, p, "temperature");
    /* the numbers are printed as the XML and Patran files print them, so
     * that every format decodes to the same doubles */
    fprintf(ft, "node,x_m,y_m,z_m,fill_time_s\n");
    fprintf(ve, "time_s,node,x_m,zeta,u_m_s\n");
    fprintf(fr, "time_s,node,x_m,frozen_fraction\n");
    fprintf(te, "time_s,node,x_m,zeta,temperature_C\n");
    for (size_t i = 0; i < r->nx; i++)
        fprintf(ft, "%ld,%.9E,%.9E,%.9E,%.4e\n", node_id(r, i, 1), r->x[i], 0.5 * p->W, 0.0,
                r->fill_time[i]);
    for (size_t k = 0; k < r->nframes; k++) {
        const struct fm_frame *f = &r->frames[k];
        for (size_t i = 0; i < f->filled; i++) {
            fprintf(fr, "%.6f,%ld,%.9E,%.4e\n", f->t, node_id(r, i, 1), r->x[i], f->frozen[i]);
            for (size_t l = 0; l < r->nlayers; l++) {
                fprintf(ve, "%.6f,%ld,%.9E,%.6f,%.4e\n", f->t, node_id(r, i, 1), r->x[i],
                        r->zeta[l], f->u[i * r->nlayers + l]);
                fprintf(te, "%.6f,%ld,%.9E,%.6f,%.4e\n", f->t, node_id(r, i, 1), r->x[i],
                        r->zeta[l], f->T[i * r->nlayers + l] - 273.15);
            }
        }
    }
    int bad = ferror(ft) || ferror(ve) || ferror(fr) || ferror(te);
    bad |= fclose(ft) | fclose(ve) | fclose(fr) | fclose(te);
    static const struct {
        const char *file, *what, *column;
        enum layered q;
    } more[] = {{"shear_rate.csv", "shear rate", "shear_rate_1_s", L_SHEAR_RATE},
                {"viscosity.csv", "viscosity", "viscosity_Pa_s", L_VISCOSITY}};
    for (size_t m = 0; extras && m < 2; m++) {
        FILE *fp = open_out(dir, more[m].file);
        if (!fp)
            return 1;
        header(fp, p, more[m].what);
        fprintf(fp, "time_s,node,x_m,zeta,%s\n", more[m].column);
        for (size_t k = 0; k < r->nframes; k++) {
            const struct fm_frame *f = &r->frames[k];
            for (size_t i = 0; i < f->filled; i++)
                for (size_t l = 0; l < r->nlayers; l++)
                    fprintf(fp, "%.6f,%ld,%.9E,%.6f,%.4e\n", f->t, node_id(r, i, 1), r->x[i],
                            r->zeta[l], layered_value(p, r, f, more[m].q, i, l));
        }
        bad |= ferror(fp) | fclose(fp);
    }
    return bad;
}

static void summary(const struct fm_params *p, const struct fm_result *r)
{
    const struct fm_frame *f = &r->frames[r->nframes - 1];
    printf("# end of fill t = %.4f s, Q = %g cm3/s, %zu steps\n", f->t, p->Q * 1e6, r->steps);
    printf("x_mm,frozen_per_wall_mm,centre_velocity_m_s\n");
    size_t stride = r->nx > 9 ? (r->nx - 1) / 8 : 1;
    for (size_t i = 0; i < r->nx; i += stride)
        printf("%.1f,%.4f,%.4f\n", r->x[i] * 1e3, 0.5 * f->frozen[i] * p->H * 1e3,
               f->u[i * r->nlayers + r->nlayers / 2]);
}

int main(int argc, char **argv)
{
    struct fm_params p;
    fm_params_default(&p, 20e-6);
    const char *out = NULL;
    int want_summary = 0;
    double rate = 20;
    const struct opt opts[] = {
        {"--rate", &rate, NULL, NULL, 1, 0},
        {"--L-mm", &p.L, NULL, NULL, 1e-3, 0},
        {"--W-mm", &p.W, NULL, NULL, 1e-3, 0},
        {"--H-mm", &p.H, NULL, NULL, 1e-3, 0},
        {"--melt-C", &p.T_melt, NULL, NULL, 1, 273.15},
        {"--wall-C", &p.T_wall, NULL, NULL, 1, 273.15},
        {"--noflow-C", &p.T_noflow, NULL, NULL, 1, 273.15},
        {"--k", &p.k, NULL, NULL, 1, 0},
        {"--cp", &p.cp, NULL, NULL, 1, 0},
        {"--rho", &p.rho, NULL, NULL, 1, 0},
        {"--n", &p.n, NULL, NULL, 1, 0},
        {"--tau-star", &p.tau_star, NULL, NULL, 1, 0},
        {"--D1", &p.D1, NULL, NULL, 1, 0},
        {"--D2", &p.D2, NULL, NULL, 1, 0},
        {"--D3", &p.D3, NULL, NULL, 1, 0},
        {"--A1", &p.A1, NULL, NULL, 1, 0},
        {"--A2", &p.A2, NULL, NULL, 1, 0},
        {"--dt-max-s", &p.dt_max, NULL, NULL, 1, 0},
        {"--nx", NULL, &p.nx, NULL, 1, 0},
        {"--nz", NULL, &p.nz, NULL, 1, 0},
        {"--frames", NULL, &p.frames, NULL, 1, 0},
        {"--heating", NULL, NULL, &p.viscous_heating, 1, 0},
    };
    for (int a = 1; a < argc; a++) {
        if (!strcmp(argv[a], "--summary")) {
            want_summary = 1;
            continue;
        }
        if (!strcmp(argv[a], "--extras")) {
            extras = 1;
            continue;
        }
        if (!strcmp(argv[a], "--names") && a + 1 < argc &&
            (!strcmp(argv[a + 1], "en") || !strcmp(argv[a + 1], "zh-de"))) {
            localized = !strcmp(argv[++a], "zh-de");
            continue;
        }
        if (!strcmp(argv[a], "--out") && a + 1 < argc) {
            out = argv[++a];
            continue;
        }
        size_t o = 0;
        while (o < sizeof opts / sizeof opts[0] && strcmp(opts[o].name, argv[a]))
            o++;
        char *end = NULL;
        double v = a + 1 < argc ? strtod(argv[a + 1], &end) : 0;
        if (o == sizeof opts / sizeof opts[0] || a + 1 >= argc || *end || !isfinite(v)) {
            fprintf(stderr, "thermal_fill: bad option '%s' (see the source header)\n", argv[a]);
            return 2;
        }
        a++;
        if (opts[o].d)
            *opts[o].d = v * opts[o].scale + opts[o].offset;
        else if (opts[o].z)
            *opts[o].z = (size_t)v;
        else
            *opts[o].i = (int)v;
    }
    p.Q = rate * 1e-6;
    if (!out && !want_summary) {
        fprintf(stderr, "usage: thermal_fill --rate CM3_S --out DIR [--summary] [--PARAM V]...\n");
        return 2;
    }
    struct fm_result r;
    char err[256];
    if (fm_run(&p, &r, err, sizeof err)) {
        fprintf(stderr, "thermal_fill: %s\n", err);
        return 1;
    }
    int rc = out ? write_csv(&p, &r, out) || write_patran(&p, &r, out) || write_xml(&p, &r, out)
                 : 0;
    if (want_summary)
        summary(&p, &r);
    fm_result_free(&r);
    return rc;
}
