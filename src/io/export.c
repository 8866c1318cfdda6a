/* moldseg — export data: ownership and the frame builder shared by
 * importers (the importers' table and the import itself: import.c). */
#include "common/fileio.h"
#include "io/frames_build.h"
#include "io/export_data.h"

#include "common/fileio.h"
#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* Positions closer than this are the same station or layer: 1 nm (x, in
 * metres) and 1e-9 (zeta, dimensionless) — far below any mesh spacing, far
 * above the rounding of a printed coordinate converted to SI. */
#define X_TOL_M  1e-9
#define ZETA_TOL 1e-9

void ms_frames_clear(struct ms_frames *f)
{
    if (!f)
        return;
    free(f->t_s);
    free(f->x_m);
    free(f->zeta);
    free(f->a);
    free(f->b);
    free(f->valid);
    memset(f, 0, sizeof *f);
}

int ms_export_frame(const struct ms_export *e, unsigned q, size_t k, double *a, double *b)
{
    const struct ms_frames *f = ms_export_frames(e, q);
    if (!f)
        return ms_error(MS_ERR_RUN, "export: quantity %#x has no frames", q);
    size_t n = f->n_stations * f->n_layers;
    if (k >= f->n_frames)
        return ms_error(MS_ERR_RUN, "export: frame %zu of %zu", k, f->n_frames);
    if (f->a) {
        memcpy(a, f->a + k * n, n * sizeof *a);
        if (b && f->b)
            memcpy(b, f->b + k * n, n * sizeof *b);
        return MS_OK;
    }
    if (!e->lazy.read)
        return ms_error(MS_ERR_RUN, "export: no data for frame %zu", k);
    return e->lazy.read(e->lazy.state, q, k, a, b);
}

static ms_import_progress_fn progress_fn;
static void *progress_arg;

void ms_import_set_progress(ms_import_progress_fn fn, void *arg)
{
    progress_fn = fn;
    progress_arg = arg;
}

void ms_import_progress(const char *what, double done, double total)
{
    if (progress_fn)
        progress_fn(progress_arg, what, done, total);
}

struct ms_export *ms_export_new(void)
{
    struct ms_export *e = calloc(1, sizeof *e);
    if (!e)
        ms_error(MS_ERR_NOMEM, "out of memory");
    return e;
}

void ms_export_free(struct ms_export *e)
{
    ms_export_clear(e);
    free(e);
}

void ms_export_describe(const struct ms_export *e, struct ms_export_info *out)
{
    out->have = e->have;
    out->frames = e->velocity.n_frames;
    out->stations = e->velocity.n_stations;
    out->layers = e->velocity.n_layers;
    out->fill_stations = e->fill.n;
    out->has_w = e->velocity.has_b;
    out->importer = e->importer;
    out->summary = e->summary;
    out->source = e->source;
}

void ms_export_clear(struct ms_export *e)
{
    if (!e)
        return;
    if (e->lazy.close)
        e->lazy.close(e->lazy.state);
    free(e->fill.x_m);
    free(e->fill.value);
    ms_frames_clear(&e->velocity);
    ms_frames_clear(&e->frozen);
    for (int i = 0; i < 3; i++)
        ms_frames_clear(&e->extra[i]);
    memset(e, 0, sizeof *e);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int ms_unique_sorted(const double *v, size_t n, double tol, double **out, size_t *nout)
{
    double *s = malloc((n ? n : 1) * sizeof *s);
    if (!s)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    memcpy(s, v, n * sizeof *s);
    qsort(s, n, sizeof *s, cmp_double);
    size_t m = 0;
    for (size_t i = 0; i < n; i++)
        if (m == 0 || s[i] - s[m - 1] > tol)
            s[m++] = s[i];
    *out = s;
    *nout = m;
    return MS_OK;
}

long ms_grid_find(const double *grid, size_t n, double v, double tol)
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (grid[mid] < v - tol)
            lo = mid + 1;
        else
            hi = mid;
    }
    if (lo < n && grid[lo] <= v + tol)
        return (long)lo;
    return -1;
}

int ms_frames_build(const char *file, const struct ms_frame_row *rows, size_t n, int layered,
                    int has_b, struct ms_frames *out)
{
    memset(out, 0, sizeof *out);
    if (n == 0)
        return ms_error(MS_ERR_INPUT, "%s: no data rows", file);

    /* Frames from the row order: time may only stay or grow. */
    size_t nf = 1;
    for (size_t i = 1; i < n; i++) {
        if (rows[i].t_s < rows[i - 1].t_s)
            return ms_error(MS_ERR_INPUT,
                            "%s:%zu: time %.9g s comes after %.9g s (line %zu): rows must be in "
                            "increasing time, frame after frame",
                            file, rows[i].line, rows[i].t_s, rows[i - 1].t_s, rows[i - 1].line);
        if (rows[i].t_s > rows[i - 1].t_s)
            nf++;
    }
    int rc = MS_ERR_NOMEM;
    double *xs = malloc(n * sizeof *xs), *zs = malloc(n * sizeof *zs);
    size_t *frame_of = malloc(n * sizeof *frame_of);
    double *sum_a = NULL, *sum_b = NULL;
    unsigned *count = NULL;
    long *first_node = NULL;
    size_t *first_line = NULL;
    if (!xs || !zs || !frame_of)
        goto fail_nomem;
    out->t_s = malloc(nf * sizeof *out->t_s);
    if (!out->t_s)
        goto fail_nomem;
    size_t f = 0;
    for (size_t i = 0; i < n; i++) {
        if (i > 0 && rows[i].t_s > rows[i - 1].t_s)
            f++;
        frame_of[i] = f;
        out->t_s[f] = rows[i].t_s;
        xs[i] = rows[i].x_m;
        zs[i] = layered ? rows[i].zeta : 0.0;
        if (layered && !(rows[i].zeta >= -1.0 - ZETA_TOL && rows[i].zeta <= 1.0 + ZETA_TOL)) {
            rc = ms_error(MS_ERR_INPUT, "%s:%zu: zeta %.9g is outside [-1, 1]", file, rows[i].line,
                          rows[i].zeta);
            goto fail;
        }
    }
    out->n_frames = nf;
    if (ms_unique_sorted(xs, n, X_TOL_M, &out->x_m, &out->n_stations) ||
        ms_unique_sorted(zs, n, ZETA_TOL, &out->zeta, &out->n_layers))
        goto fail_nomem;
    size_t ns = out->n_stations, nl = out->n_layers;
    size_t ncell = nf * ns * nl, nfs = nf * ns;
    out->a = calloc(ncell, sizeof *out->a);
    if (has_b)
        out->b = calloc(ncell, sizeof *out->b);
    out->has_b = has_b;
    out->valid = calloc(nfs, 1);
    sum_a = out->a;
    sum_b = out->b;
    count = calloc(ncell, sizeof *count);
    first_node = malloc(ncell * sizeof *first_node);
    first_line = calloc(nfs, sizeof *first_line);
    if (!out->a || (has_b && !out->b) || !out->valid || !count || !first_node || !first_line)
        goto fail_nomem;

    for (size_t i = 0; i < n; i++) {
        long s = ms_grid_find(out->x_m, ns, rows[i].x_m, X_TOL_M);
        long l = ms_grid_find(out->zeta, nl, zs[i], ZETA_TOL);
        size_t fs = frame_of[i] * ns + (size_t)s;
        size_t c = fs * nl + (size_t)l;
        if (!first_line[fs])
            first_line[fs] = rows[i].line;
        if (rows[i].a >= MS_NO_VALUE_THRESHOLD)
            continue;
        if (count[c] > 0 && first_node[c] == rows[i].node && rows[i].node == LONG_MIN) {
            /* a table without node IDs: one row per time, x (and layer) */
            rc = ms_error(MS_ERR_INPUT, "%s:%zu: duplicate row: time %.9g s, x = %.9g mm%s given "
                                        "before",
                          file, rows[i].line, rows[i].t_s, rows[i].x_m * 1e3,
                          layered ? " and the same zeta" : "");
            goto fail;
        }
        if (count[c] > 0 && first_node[c] == rows[i].node) {
            rc = ms_error(MS_ERR_INPUT, "%s:%zu: duplicate row: node %ld at time %.9g s%s", file,
                          rows[i].line, rows[i].node, rows[i].t_s,
                          layered ? " and the same zeta" : "");
            goto fail;
        }
        if (count[c] == 0)
            first_node[c] = rows[i].node;
        count[c]++;
        sum_a[c] += rows[i].a;
        if (has_b)
            sum_b[c] += rows[i].b;
    }
    for (size_t fs = 0; fs < nfs; fs++) {
        size_t with = 0;
        for (size_t l = 0; l < nl; l++)
            with += count[fs * nl + l] > 0;
        if (with == 0)
            continue;
        if (with != nl) {
            rc = ms_error(MS_ERR_INPUT,
                          "%s:%zu: time %.9g s, x = %.9g mm: values for %zu of %zu layers (a "
                          "station must have all layers or none)",
                          file, first_line[fs], out->t_s[fs / ns], out->x_m[fs % ns] * 1e3, with, nl);
            goto fail;
        }
        out->valid[fs] = 1;
        for (size_t l = 0; l < nl; l++) {
            size_t c = fs * nl + l;
            sum_a[c] /= count[c];
            if (has_b)
                sum_b[c] /= count[c];
        }
    }
    rc = MS_OK;
    goto done;

fail_nomem:
    rc = ms_error(MS_ERR_NOMEM, "%s: out of memory", file);
fail:
done:
    free(xs);
    free(zs);
    free(frame_of);
    free(count);
    free(first_node);
    free(first_line);
    if (rc)
        ms_frames_clear(out);
    return rc;
}

static const struct {
    unsigned q;
    const char *name, *label;
} quantities[] = {
    {MS_Q_FILL_TIME, "fill_time", "fill time"},       {MS_Q_VELOCITY, "velocity", "velocity"},
    {MS_Q_FROZEN, "frozen", "frozen fraction"},        {MS_Q_SHEAR_RATE, "shear_rate", "shear rate"},
    {MS_Q_VISCOSITY, "viscosity", "viscosity"},       {MS_Q_TEMPERATURE, "temperature", "temperature"},
};
#define N_QUANTITIES (sizeof quantities / sizeof quantities[0])

unsigned ms_quantity_from_name(const char *name)
{
    for (size_t i = 0; i < N_QUANTITIES; i++)
        if (!strcasecmp(name, quantities[i].name))
            return quantities[i].q;
    return 0;
}

const char *ms_quantity_name(unsigned q)
{
    for (size_t i = 0; i < N_QUANTITIES; i++)
        if (quantities[i].q == q)
            return quantities[i].name;
    return "";
}

const char *ms_quantity_label(unsigned q)
{
    for (size_t i = 0; i < N_QUANTITIES; i++)
        if (quantities[i].q == q)
            return quantities[i].label;
    return "";
}

int ms_import_options_add_map(struct ms_import_options *o, const char *assignment, char *msg,
                              size_t nmsg)
{
    char m[1024];
    const char *eq = strrchr(assignment, '=');
    unsigned q = eq ? ms_quantity_from_name(eq + 1) : 0;
    size_t len = eq ? (size_t)(eq - assignment) : 0;
    if (!eq || eq == assignment || !q)
        snprintf(m, sizeof m, "map = %s: expected NAME=QUANTITY, QUANTITY one of fill_time, "
                              "velocity, frozen, shear_rate, viscosity, temperature",
                 assignment);
    else if (o->n_map == MS_IMPORT_MAX_MAP || len >= sizeof o->map_name[0])
        snprintf(m, sizeof m, "map: at most %d names of up to %zu characters", MS_IMPORT_MAX_MAP,
                 sizeof o->map_name[0] - 1);
    else {
        memcpy(o->map_name[o->n_map], assignment, len);
        o->map_name[o->n_map][len] = '\0';
        o->map_quantity[o->n_map++] = q;
        return MS_OK;
    }
    if (msg && nmsg)
        snprintf(msg, nmsg, "%s", m);
    return ms_error(MS_ERR_INPUT, "%s", m);
}

int ms_import_with(const struct ms_importer *imp, const char *const *paths, size_t n,
                   unsigned want, const struct ms_import_options *opt, struct ms_export *out)
{
    memset(out, 0, sizeof *out);
    struct ms_import_options none;
    memset(&none, 0, sizeof none);
    int rc = imp->read(paths, n, want, opt ? opt : &none, out);
    if (rc)
        return rc;
    snprintf(out->importer, sizeof out->importer, "%s", imp->name);
    /* the files, for the field cache's messages */
    size_t used = 0;
    for (size_t i = 0; i < n && used + 1 < sizeof out->source; i++) {
        int w = snprintf(out->source + used, sizeof out->source - used, "%s%s", i ? ", " : "",
                         paths[i]);
        if (w < 0)
            break;
        used += (size_t)w;
    }
    static const struct {
        unsigned bit;
        const char *name;
    } need[] = {{MS_Q_FILL_TIME, "fill time"}, {MS_Q_VELOCITY, "velocity"}};
    for (size_t i = 0; i < sizeof need / sizeof need[0]; i++) {
        if ((want & need[i].bit) && !(out->have & need[i].bit)) {
            ms_export_clear(out);
            return ms_error(MS_ERR_INPUT, "%s%s: no %s table among the %zu export file(s)",
                            paths[0], n > 1 ? " ..." : "", need[i].name, n);
        }
    }
    return MS_OK;
}

/* 64-bit FNV-1a of a file's content and its size. */
static int file_fnv1a64(const char *path, unsigned long long *size, unsigned long long *hash)
{
    int rc = ms_input_check(path);
    if (rc)
        return rc;
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return ms_error(ms_file_status(errno), "%s: cannot open: %s", path, strerror(errno));
    unsigned long long h = 1469598103934665603ULL, len = 0;
    unsigned char buf[1 << 16];
    size_t got;
    while ((got = fread(buf, 1, sizeof buf, fp)) > 0) {
        for (size_t i = 0; i < got; i++) {
            h ^= buf[i];
            h *= 1099511628211ULL;
        }
        len += got;
    }
    int e = errno, err = ferror(fp);
    fclose(fp);
    if (err)
        return ms_file_read_error(path, e);
    *size = len;
    *hash = h;
    return MS_OK;
}

int ms_export_files_identity(const char *const *paths, size_t n_files, char *buf, size_t n)
{
    size_t used = 0;
    buf[0] = '\0';
    for (size_t k = 0; k < n_files; k++) {
        unsigned long long size, hash;
        int rc = file_fnv1a64(paths[k], &size, &hash);
        if (rc)
            return rc;
        const char *slash = strrchr(paths[k], '/'), *name = slash ? slash + 1 : paths[k];
        int w = snprintf(buf + used, n - used, "export file %zu: %s, %llu bytes, fnv1a64 %016llx\n",
                         k + 1, name, size, hash);
        if (w < 0 || (size_t)w >= n - used)
            return ms_error(MS_ERR_INPUT, "export: identity longer than %zu bytes", n);
        used += (size_t)w;
    }
    return MS_OK;
}
