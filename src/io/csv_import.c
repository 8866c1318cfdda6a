/* moldseg — CSV importer for our own long-format tables (docs/formats.md).
 *
 *   fill time: node,x_mm,y_mm,z_mm,fill_time_s
 *   velocity:  time_s,node,x_mm,zeta,u_m_s[,w_m_s]
 *   frozen:    time_s,node,x_mm,frozen_fraction
 *   optional:  time_s,node,x_mm,zeta,shear_rate_1_s | viscosity_Pa_s |
 *              temperature_C (or _K)
 *
 * A table's quantity is recognised from its header, never from its file
 * name. Units come from the column-name suffix and are converted to SI.
 */
#include "moldseg/import.h"
#include "io/export_data.h"

#include "common/table.h"
#include "io/csv_private.h"
#include "io/io_private.h"
#include "io/frames_build.h"
#include "io/units.h"
#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

struct column {
    int index;      /* -1: absent */
    double to_si, offset;
};

/* Trimmed, case-insensitive: does `name` begin with `base` + '_'? Then
 * *rest points at the unit suffix. */
static int has_base(const char *name, const char *base, const char **rest)
{
    while (*name == ' ' || *name == '\t')
        name++;
    size_t n = strlen(base);
    if (strncasecmp(name, base, n) == 0 && name[n] == '_') {
        *rest = name + n + 1;
        return 1;
    }
    return 0;
}

static int unit_equals(const char *have, const char *want)
{
    size_t n = strlen(have);
    while (n > 0 && (have[n - 1] == ' ' || have[n - 1] == '\t'))
        n--;
    return n == strlen(want) && strncasecmp(have, want, n) == 0;
}

/* A unit as a column suffix spells '/' and ' ' as '_': "mm/s" is "mm_s",
 * "Pa s" is "Pa_s". */
static void csv_spelling(const struct ms_unit *u, char *buf, size_t n)
{
    snprintf(buf, n, "%s", u->name);
    for (char *p = buf; *p; p++)
        if (*p == '/' || *p == ' ')
            *p = '_';
}

/* Find column `base`_UNIT, UNIT a unit of `dim`. Absent: index -1 (and an
 * error when `required`). A known base with an unknown unit is always an
 * error. */
static int find_unit_column(const struct ms_table *t, const char *base, enum ms_dimension dim,
                            const char *kind, int required, struct column *out)
{
    out->index = -1;
    for (size_t c = 0; c < ms_table_ncols(t); c++) {
        const char *rest;
        if (!has_base(ms_table_colname(t, c), base, &rest))
            continue;
        char spelled[32];
        for (const struct ms_unit *u = ms_unit_first(dim); u; u = ms_unit_next(u)) {
            csv_spelling(u, spelled, sizeof spelled);
            if (unit_equals(rest, spelled)) {
                if (out->index >= 0) /* x_m and x_mm: which one holds? */
                    return ms_error(MS_ERR_INPUT, "%s:%zu: columns '%s' and '%s' both give %s: "
                                    "keep one",
                                    ms_table_path(t), ms_table_header_line(t),
                                    ms_table_colname(t, (size_t)out->index),
                                    ms_table_colname(t, c), base);
                out->index = (int)c;
                out->to_si = u->to_si;
                out->offset = u->offset;
                break;
            }
        }
        if (out->index == (int)c)
            continue;
        char known[128] = "";
        for (const struct ms_unit *u = ms_unit_first(dim); u; u = ms_unit_next(u)) {
            size_t len = strlen(known);
            csv_spelling(u, spelled, sizeof spelled);
            snprintf(known + len, sizeof known - len, "%s%s", len ? ", " : "", spelled);
        }
        return ms_error(MS_ERR_INPUT, "%s:%zu: column '%s': unknown %s unit '%s' (known: %s)",
                        ms_table_path(t), ms_table_header_line(t), ms_table_colname(t, c), kind,
                        rest, known);
    }
    if (out->index >= 0)
        return MS_OK;
    if (required)
        return ms_error(MS_ERR_INPUT, "%s:%zu: no column '%s_<unit>' (a %s) in the header",
                        ms_table_path(t), ms_table_header_line(t), base, kind);
    return MS_OK;
}

static int find_plain_column(const struct ms_table *t, const char *name, struct column *out)
{
    out->index = ms_table_find(t, name);
    out->to_si = 1.0;
    out->offset = 0.0;
    if (out->index < 0)
        return ms_error(MS_ERR_INPUT, "%s:%zu: no column '%s' in the header", ms_table_path(t),
                        ms_table_header_line(t), name);
    return MS_OK;
}

static int get(const struct ms_table *t, size_t row, const struct column *c, double *v)
{
    int rc = ms_table_number(t, row, (size_t)c->index, v);
    if (rc == MS_OK && *v < MS_NO_VALUE_THRESHOLD)
        *v = *v * c->to_si + c->offset;
    return rc;
}

static int get_node(const struct ms_table *t, size_t row, const struct column *c, long *node)
{
    double v;
    int rc = ms_table_number(t, row, (size_t)c->index, &v);
    if (rc)
        return rc;
    if (v != floor(v) || fabs(v) > 1e15)
        return ms_error(MS_ERR_INPUT, "%s:%zu: column '%s': '%s' is not a node number",
                        ms_table_path(t), ms_table_row_line(t, row),
                        ms_table_colname(t, (size_t)c->index),
                        ms_table_field(t, row, (size_t)c->index));
    *node = (long)v;
    return MS_OK;
}

/* The tables: their quantity, the value column's base name and dimension
 * (layered tables have a zeta column). */
static const struct table_kind {
    unsigned q;
    const char *base;
    enum ms_dimension dim;
    const char *kind;
} kinds[] = {
    {MS_Q_FROZEN, "frozen_fraction", MS_DIM_ONE, "fraction"},
    {MS_Q_SHEAR_RATE, "shear_rate", MS_DIM_RATE, "shear rate"},
    {MS_Q_VISCOSITY, "viscosity", MS_DIM_VISCOSITY, "viscosity"},
    {MS_Q_TEMPERATURE, "temperature", MS_DIM_TEMPERATURE, "temperature"},
    {MS_Q_VELOCITY, "u", MS_DIM_SPEED, "speed"},
    {MS_Q_FILL_TIME, "fill_time", MS_DIM_TIME, "time"},
};
#define N_KINDS (sizeof kinds / sizeof kinds[0])

/* The kind of a table from its header (NULL: none), in the order above. */
static const struct table_kind *classify(const struct ms_table *t)
{
    const char *rest;
    int layered = ms_table_find(t, "zeta") >= 0;
    if (ms_table_find(t, "frozen_fraction") >= 0)
        return &kinds[0];
    for (size_t k = 1; k < N_KINDS; k++) {
        if (kinds[k].q != MS_Q_FILL_TIME && !layered)
            continue;
        for (size_t c = 0; c < ms_table_ncols(t); c++)
            if (has_base(ms_table_colname(t, c), kinds[k].base, &rest))
                return &kinds[k];
    }
    return NULL;
}

static int read_fill(const struct ms_table *t, struct ms_station_series *out)
{
    struct column node, x, y, z, ft;
    int rc;
    if ((rc = find_plain_column(t, "node", &node)) ||
        (rc = find_unit_column(t, "x", MS_DIM_LENGTH, "length", 1, &x)) ||
        (rc = find_unit_column(t, "y", MS_DIM_LENGTH, "length", 1, &y)) ||
        (rc = find_unit_column(t, "z", MS_DIM_LENGTH, "length", 1, &z)) ||
        (rc = find_unit_column(t, "fill_time", MS_DIM_TIME, "time", 1, &ft)))
        return rc;
    size_t n = ms_table_nrows(t);
    if (n == 0)
        return ms_error(MS_ERR_INPUT, "%s: no data rows", ms_table_path(t));
    struct ms_fill_point *nodes = malloc(n * sizeof *nodes);
    if (!nodes)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    size_t m = 0;
    for (size_t r = 0; r < n; r++) {
        long id;
        double xv, yv, zv, tv;
        if ((rc = get_node(t, r, &node, &id)) || (rc = get(t, r, &x, &xv)) ||
            (rc = get(t, r, &y, &yv)) || (rc = get(t, r, &z, &zv)) || (rc = get(t, r, &ft, &tv)))
            goto out;
        if (tv >= MS_NO_VALUE_THRESHOLD)
            continue; /* never filled (short shot) */
        if (tv < 0) {
            rc = ms_error(MS_ERR_INPUT, "%s:%zu: column '%s': fill time %s is negative",
                          ms_table_path(t), ms_table_row_line(t, r),
                          ms_table_colname(t, (size_t)ft.index),
                          ms_table_field(t, r, (size_t)ft.index));
            goto out;
        }
        nodes[m].x = xv;
        nodes[m].t = tv;
        m++;
    }
    if (m == 0) {
        rc = ms_error(MS_ERR_INPUT, "%s: no node has a fill time", ms_table_path(t));
        goto out;
    }
    rc = ms_fill_from_points(nodes, m, out);
out:
    free(nodes);
    if (rc) {
        free(out->x_m);
        free(out->value);
        memset(out, 0, sizeof *out);
    }
    return rc;
}

static int read_frames(const struct ms_table *t, const struct table_kind *kind,
                       struct ms_frames *out)
{
    struct column tc, node, x, zeta = {-1, 1.0, 0.0}, a, b = {-1, 1.0, 0.0};
    int rc, layered = kind->q != MS_Q_FROZEN;
    if ((rc = find_unit_column(t, "time", MS_DIM_TIME, "time", 1, &tc)) ||
        (rc = find_plain_column(t, "node", &node)) ||
        (rc = find_unit_column(t, "x", MS_DIM_LENGTH, "length", 1, &x)))
        return rc;
    if (!layered) {
        if ((rc = find_plain_column(t, "frozen_fraction", &a)))
            return rc;
    } else if ((rc = find_plain_column(t, "zeta", &zeta)) ||
               (rc = find_unit_column(t, kind->base, kind->dim, kind->kind, 1, &a)) ||
               (kind->q == MS_Q_VELOCITY &&
                (rc = find_unit_column(t, "w", MS_DIM_SPEED, "speed", 0, &b)))) {
        return rc;
    }
    size_t n = ms_table_nrows(t);
    struct ms_frame_row *rows = malloc((n ? n : 1) * sizeof *rows);
    if (!rows)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    for (size_t r = 0; r < n; r++) {
        struct ms_frame_row *row = &rows[r];
        memset(row, 0, sizeof *row);
        row->line = ms_table_row_line(t, r);
        if ((rc = get(t, r, &tc, &row->t_s)) || (rc = get_node(t, r, &node, &row->node)) ||
            (rc = get(t, r, &x, &row->x_m)) || (rc = get(t, r, &a, &row->a)))
            goto out;
        if (zeta.index >= 0 && (rc = get(t, r, &zeta, &row->zeta)))
            goto out;
        if (b.index >= 0 && (rc = get(t, r, &b, &row->b)))
            goto out;
        if (!layered && row->a < MS_NO_VALUE_THRESHOLD && !(row->a >= 0.0 && row->a <= 1.0)) {
            rc = ms_error(MS_ERR_INPUT,
                          "%s:%zu: column 'frozen_fraction': %s is outside [0, 1]",
                          ms_table_path(t), row->line, ms_table_field(t, r, (size_t)a.index));
            goto out;
        }
        if ((kind->q & MS_Q_EXTRAS) && row->a < MS_NO_VALUE_THRESHOLD &&
            !ms_extra_value_ok(kind->q, row->a)) {
            rc = ms_error(MS_ERR_INPUT, "%s:%zu: column '%s': %s is not a possible %s",
                          ms_table_path(t), row->line, ms_table_colname(t, (size_t)a.index),
                          ms_table_field(t, r, (size_t)a.index), ms_quantity_label(kind->q));
            goto out;
        }
    }
    rc = ms_frames_build(ms_table_path(t), rows, n, layered, b.index >= 0, out);
out:
    free(rows);
    return rc;
}

static int csv_probe(const char *path)
{
    size_t n = strlen(path);
    return n >= 4 && strcasecmp(path + n - 4, ".csv") == 0;
}

static int csv_read(const char *const *paths, size_t n, unsigned want,
                    const struct ms_import_options *opt, struct ms_export *out)
{
    if (opt && opt->csv.n_columns)
        return ms_csv_foreign_read(paths, n, want, &opt->csv, out);
    const char *seen[N_KINDS] = {NULL};
    int rc = MS_OK;
    memset(out, 0, sizeof *out);
    for (size_t i = 0; i < n && rc == MS_OK; i++) {
        struct ms_table *t = ms_table_read(paths[i]);
        if (!t) {
            rc = MS_ERR_INPUT;
            break;
        }
        const struct table_kind *k = classify(t);
        size_t ki = k ? (size_t)(k - kinds) : 0;
        if (!k) {
            rc = ms_error(MS_ERR_INPUT,
                          "%s:%zu: the header names no known quantity (expected fill_time_s; "
                          "zeta with u_m_s; frozen_fraction; or zeta with shear_rate_1_s, "
                          "viscosity_Pa_s or temperature_C)",
                          paths[i], ms_table_header_line(t));
        } else if (seen[ki]) {
            rc = ms_error(MS_ERR_INPUT, "%s: a second %s table (the first is %s)", paths[i],
                          ms_quantity_label(k->q), seen[ki]);
        } else {
            seen[ki] = paths[i];
            if (want & k->q) {
                if (k->q == MS_Q_FILL_TIME)
                    rc = read_fill(t, &out->fill);
                else
                    rc = read_frames(t, k, ms_export_frames_rw(out, k->q));
                if (rc == MS_OK)
                    out->have |= k->q;
            }
        }
        ms_table_free(t);
    }
    if (rc)
        ms_export_clear(out);
    return rc;
}

const struct ms_importer ms_importer_csv = {
    .name = "csv",
    .probe = csv_probe,
    .read = csv_read,
};


/* ---- inspect: every problem the importer would refuse ----------------------- */

struct row_key {
    double t, x, zeta;
    long node;
    size_t line;
};

static int cmp_row_key(const void *a, const void *b)
{
    const struct row_key *p = a, *q = b;
    if (p->t != q->t)
        return (p->t > q->t) - (p->t < q->t);
    if (p->node != q->node)
        return (p->node > q->node) - (p->node < q->node);
    if (p->x != q->x)
        return (p->x > q->x) - (p->x < q->x);
    if (p->zeta != q->zeta)
        return (p->zeta > q->zeta) - (p->zeta < q->zeta);
    return (p->line > q->line) - (p->line < q->line);
}

/* A column of the check: found (or its problem listed). */
static int check_column(const struct ms_table *t, const char *base, enum ms_dimension dim,
                        const char *kind, int plain, struct column *c, struct ms_problems *P)
{
    int rc = plain ? find_plain_column(t, base, c) : find_unit_column(t, base, dim, kind, 1, c);
    if (rc)
        ms_problem_from_error(P);
    return rc == MS_OK;
}

void ms_csv_check(const char *path, struct ms_problems *P)
{
    struct ms_table *t = ms_table_read(path);
    if (!t) {
        ms_problem_from_error(P);
        return;
    }
    const struct table_kind *k = classify(t);
    if (!k) {
        if (P->out)
            fprintf(P->out, "  not one of our export tables (no known quantity in the header; a "
                            "foreign table is read through [export] columns)\n");
        ms_table_free(t);
        return;
    }
    size_t before = P->n;
    int fill = k->q == MS_Q_FILL_TIME, layered = !fill && k->q != MS_Q_FROZEN;
    struct column tc = {-1, 1, 0}, node = {-1, 1, 0}, x = {-1, 1, 0}, z = {-1, 1, 0},
                  a = {-1, 1, 0}, w = {-1, 1, 0}, y = {-1, 1, 0}, zz = {-1, 1, 0};
    int ok = check_column(t, "node", MS_DIM_ONE, "", 1, &node, P);
    ok &= check_column(t, "x", MS_DIM_LENGTH, "length", 0, &x, P);
    if (fill) {
        ok &= check_column(t, "y", MS_DIM_LENGTH, "length", 0, &y, P);
        ok &= check_column(t, "z", MS_DIM_LENGTH, "length", 0, &zz, P);
        ok &= check_column(t, "fill_time", MS_DIM_TIME, "time", 0, &a, P);
    } else {
        ok &= check_column(t, "time", MS_DIM_TIME, "time", 0, &tc, P);
        if (layered)
            ok &= check_column(t, "zeta", MS_DIM_ONE, "", 1, &z, P);
        ok &= check_column(t, k->base, k->dim, k->kind, k->q == MS_Q_FROZEN, &a, P);
        if (k->q == MS_Q_VELOCITY && find_unit_column(t, "w", MS_DIM_SPEED, "speed", 0, &w))
            ms_problem_from_error(P);
    }
    size_t n = ms_table_nrows(t), nk = 0;
    struct row_key *keys = malloc((n ? n : 1) * sizeof *keys);
    double prev_t = -HUGE_VAL;
    size_t prev_line = 0;
    for (size_t r = 0; ok && keys && r < n; r++) {
        double tv = 0, xv, zv = 0, av, v;
        long id;
        const struct column *cols[] = {&x, &y, &zz, &w};
        int rc = get_node(t, r, &node, &id);
        for (size_t i = 0; !rc && i < 4; i++)
            if (cols[i]->index >= 0)
                rc = get(t, r, cols[i], i == 0 ? &xv : &v);
        if (!rc && tc.index >= 0)
            rc = get(t, r, &tc, &tv);
        if (!rc && z.index >= 0)
            rc = get(t, r, &z, &zv);
        if (!rc)
            rc = get(t, r, &a, &av);
        if (rc) {
            ms_problem_from_error(P);
            continue;
        }
        size_t line = ms_table_row_line(t, r);
        const char *col = ms_table_colname(t, (size_t)a.index);
        const char *text = ms_table_field(t, r, (size_t)a.index);
        if (av < MS_NO_VALUE_THRESHOLD &&
            ((fill && av < 0) || (k->q == MS_Q_FROZEN && !(av >= 0 && av <= 1)) ||
             ((k->q & MS_Q_EXTRAS) && !ms_extra_value_ok(k->q, av))))
            ms_problem(P, "%s:%zu: column '%s': %s is out of range for the %s", path, line, col,
                       text, ms_quantity_label(k->q));
        if (layered && !(zv >= -1.0 && zv <= 1.0))
            ms_problem(P, "%s:%zu: column 'zeta': %s is outside [-1, 1]", path, line,
                       ms_table_field(t, r, (size_t)z.index));
        if (!fill && tv < prev_t)
            ms_problem(P, "%s:%zu: time %.9g s comes after %.9g s (line %zu): rows must be in "
                          "increasing time, frame after frame",
                       path, line, tv, prev_t, prev_line);
        if (!fill && tv > prev_t) {
            prev_t = tv;
            prev_line = line;
        }
        if (!fill) /* (the fill-time reader averages repeated nodes) */
            keys[nk++] = (struct row_key){tv, xv, zv, id, line};
    }
    if (keys && nk > 1) {
        qsort(keys, nk, sizeof *keys, cmp_row_key);
        for (size_t i = 1; i < nk; i++)
            if (keys[i].t == keys[i - 1].t && keys[i].node == keys[i - 1].node &&
                keys[i].x == keys[i - 1].x && keys[i].zeta == keys[i - 1].zeta)
                ms_problem(P, "%s:%zu: duplicate row: node %ld at the same time, x and zeta "
                              "(line %zu)",
                           path, keys[i].line, keys[i].node, keys[i - 1].line);
    }
    free(keys);
    if (P->n == before) { /* nothing found row by row: the importer's own reading */
        struct ms_export e;
        memset(&e, 0, sizeof e);
        int rc = fill ? read_fill(t, &e.fill) : read_frames(t, k, ms_export_frames_rw(&e, k->q));
        if (rc)
            ms_problem_from_error(P);
        ms_export_clear(&e);
    }
    ms_table_free(t);
}
