/* moldseg tests — shared helpers (header-only; every test program links
 * the library and cmocka). */
#ifndef MOLDSEG_TESTUTIL_H
#define MOLDSEG_TESTUTIL_H

#define _XOPEN_SOURCE 700 /* nftw */

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
/* cmocka needs the four headers above first */
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <ftw.h>
#include <unistd.h>

#include "moldseg/moldseg.h"

#include "io/export_data.h" /* tests build exports by hand */

/* |a - b| <= tol (cmocka 1.1 has no double assertion). */
#define assert_near(a, b, tol) \
    do { \
        double a_ = (a), b_ = (b), t_ = (tol); \
        if (!(fabs(a_ - b_) <= t_)) \
            fail_msg("%s = %.17g, expected %.17g within %g", #a, a_, b_, t_); \
    } while (0)

static char tu_dir[256];

static inline int tu_unlink_cb(const char *path, const struct stat *sb, int flag, struct FTW *ftw)
{
    (void)sb;
    (void)flag;
    (void)ftw;
    return remove(path);
}

static inline void tu_cleanup(void)
{
    if (tu_dir[0])
        nftw(tu_dir, tu_unlink_cb, 16, FTW_DEPTH | FTW_PHYS);
}

/* A fresh temporary folder per test program, removed at exit. */
static inline const char *tu_tmpdir(void)
{
    if (!tu_dir[0]) {
        snprintf(tu_dir, sizeof tu_dir, "/tmp/moldseg-test-XXXXXX");
        if (!mkdtemp(tu_dir))
            abort();
        atexit(tu_cleanup);
    }
    return tu_dir;
}

/* Write `text` to DIR/name; returns the path (static buffer ring). */
static inline const char *tu_write(const char *name, const char *text)
{
    static char paths[8][512];
    static int next;
    char *p = paths[next++ % 8];
    snprintf(p, 512, "%s/%s", tu_tmpdir(), name);
    FILE *fp = fopen(p, "wb");
    if (!fp)
        abort();
    fputs(text, fp);
    fclose(fp);
    return p;
}

static inline int tu_contains(const char *hay, const char *needle)
{
    return strstr(hay, needle) != NULL;
}

#define assert_message_has(s) \
    do { \
        if (!tu_contains(ms_error_message(), (s))) \
            fail_msg("message '%s' lacks '%s'", ms_error_message(), (s)); \
    } while (0)

/* A synthetic export on the plaque's strip, built in memory:
 * `ns` stations over [0, L], `nl` layers over zeta [-1, 1], frames at t_s[];
 * velocity u = profile(zeta) between frozen layers of fraction f0 (a
 * power-law profile of index n carrying q per unit width); fill time x/U
 * with U = q/H (a front moving with the volume balance), or 0 everywhere
 * (`filled` = 1: the cavity is full from the start). */
struct tu_field {
    double L, H, q, n, f0;
    size_t ns, nl, nf;
    double t_end;
    int filled, with_frozen;
    int ramp;      /* frozen fraction 0 in frame 0, f0 from frame 1 on */
    double ff;     /* > 0: the frozen frames' fraction instead of f0 (flow keeps f0) */
};

static inline double tu_power_law(const struct tu_field *s, double zeta)
{
    double hz = 1.0 - s->f0; /* flowing half gap in zeta */
    if (fabs(zeta) >= hz)
        return 0.0;
    double h = hz * 0.5 * s->H, n = s->n;
    double uc = s->q * (2 * n + 1) / (2 * h * (n + 1));
    return uc * (1.0 - pow(fabs(zeta) / hz, 1.0 + 1.0 / n));
}

/* The export of a tu_field, in memory (for ms_fields_create). */
static inline void tu_make_export(const struct tu_field *s, struct ms_export *out)
{
    struct ms_export e;
    memset(&e, 0, sizeof e);
    e.have = MS_Q_FILL_TIME | MS_Q_VELOCITY | (s->with_frozen ? MS_Q_FROZEN : 0);
    e.fill.n = s->ns;
    e.fill.x_m = calloc(s->ns, sizeof(double));
    e.fill.value = calloc(s->ns, sizeof(double));
    double U = s->q / s->H;
    for (size_t i = 0; i < s->ns; i++) {
        e.fill.x_m[i] = s->L * (double)i / (double)(s->ns - 1);
        e.fill.value[i] = s->filled ? 0.0 : e.fill.x_m[i] / U;
    }
    struct ms_frames *v = &e.velocity;
    v->n_frames = s->nf;
    v->n_stations = s->ns;
    v->n_layers = s->nl;
    v->t_s = calloc(s->nf, sizeof(double));
    v->x_m = calloc(s->ns, sizeof(double));
    v->zeta = calloc(s->nl, sizeof(double));
    v->a = calloc(s->nf * s->ns * s->nl, sizeof(double));
    v->valid = calloc(s->nf * s->ns, 1);
    for (size_t k = 0; k < s->nf; k++)
        v->t_s[k] = s->t_end * (double)k / (double)(s->nf - 1);
    for (size_t i = 0; i < s->ns; i++)
        v->x_m[i] = e.fill.x_m[i];
    for (size_t j = 0; j < s->nl; j++)
        v->zeta[j] = -1.0 + 2.0 * (double)j / (double)(s->nl - 1);
    for (size_t k = 0; k < s->nf; k++)
        for (size_t i = 0; i < s->ns; i++) {
            v->valid[k * s->ns + i] = 1;
            for (size_t j = 0; j < s->nl; j++)
                v->a[(k * s->ns + i) * s->nl + j] = tu_power_law(s, v->zeta[j]);
        }
    if (s->with_frozen) {
        struct ms_frames *f = &e.frozen;
        f->n_frames = s->nf;
        f->n_stations = s->ns;
        f->n_layers = 1;
        f->t_s = calloc(s->nf, sizeof(double));
        f->x_m = calloc(s->ns, sizeof(double));
        f->zeta = calloc(1, sizeof(double));
        f->a = calloc(s->nf * s->ns, sizeof(double));
        f->valid = calloc(s->nf * s->ns, 1);
        memcpy(f->t_s, v->t_s, s->nf * sizeof(double));
        memcpy(f->x_m, v->x_m, s->ns * sizeof(double));
        for (size_t c = 0; c < s->nf * s->ns; c++) {
            f->a[c] = (s->ramp && c < s->ns) ? 0.0 : (s->ff > 0 ? s->ff : s->f0);
            f->valid[c] = 1;
        }
    }
    *out = e;
}

static inline ms_fields *tu_make_fields(const struct tu_field *s, enum ms_interp mode)
{
    struct ms_export e;
    tu_make_export(s, &e);
    /* the synthetic frozen layers are there from t = 0 (not grown behind a
     * front): linear in t */
    struct ms_fields_options o = {.thickness_m = s->H, .interp = mode, .frozen_linear_in_t = 1};
    ms_fields *fields = NULL;
    if (ms_fields_create(&e, &o, &fields) != MS_OK)
        fail_msg("tu_make_fields: %s", ms_error_message());
    return fields;
}

/* A scene matching a tu_field: strip 0.5 mm, 25 wt%, 125 um. */
static inline void tu_scene(struct ms_scene *sc, const struct tu_field *f)
{
    ms_scene_init(sc);
    sc->n_files = 1; /* validated, not read: the fields are built in memory */
    strcpy(sc->files[0], "in-memory");
    sc->length_m = f->L;
    sc->thickness_m = f->H;
    sc->strip_width_m = 0.5e-3;
    sc->weight_fraction = 0.25;
    sc->diameter_m = 125e-6;
}

#endif /* MOLDSEG_TESTUTIL_H */
