/* moldseg — CSV importer for the long-format tables of FORMATS.md §3.
 *
 *   fill time: node,x_mm,y_mm,z_mm,fill_time_s
 *   velocity:  time_s,node,x_mm,zeta,u_m_s[,w_m_s]
 *   frozen:    time_s,node,x_mm,frozen_fraction
 *
 * A table's quantity is recognised from its header, never from its file
 * name. Units come from the column-name suffix and are converted to SI.
 */
#include "moldseg/import.h"
#include "io/export_data.h"

#include "common/table.h"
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
    double to_si;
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

/* A unit as a column suffix spells '/' as '_': "mm/s" is "mm_s". */
static void csv_spelling(const struct ms_unit *u, char *buf, size_t n)
{
    snprintf(buf, n, "%s", u->name);
    for (char *p = buf; *p; p++)
        if (*p == '/')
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
    if (out->index < 0)
        return ms_error(MS_ERR_INPUT, "%s:%zu: no column '%s' in the header", ms_table_path(t),
                        ms_table_header_line(t), name);
    return MS_OK;
}

static int get(const struct ms_table *t, size_t row, const struct column *c, double *v)
{
    int rc = ms_table_number(t, row, (size_t)c->index, v);
    if (rc == MS_OK && *v < MS_NO_VALUE_THRESHOLD)
        *v *= c->to_si;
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

enum table_kind { KIND_UNKNOWN, KIND_FILL, KIND_VELOCITY, KIND_FROZEN, KIND_TEMPERATURE };

static enum table_kind classify(const struct ms_table *t)
{
    const char *rest;
    int fill = 0, u = 0, temp = 0;
    for (size_t c = 0; c < ms_table_ncols(t); c++) {
        if (has_base(ms_table_colname(t, c), "fill_time", &rest))
            fill = 1;
        if (has_base(ms_table_colname(t, c), "u", &rest))
            u = 1;
        if (has_base(ms_table_colname(t, c), "temperature", &rest))
            temp = 1;
    }
    if (ms_table_find(t, "frozen_fraction") >= 0)
        return KIND_FROZEN;
    if (temp && ms_table_find(t, "zeta") >= 0)
        return KIND_TEMPERATURE;
    if (u && ms_table_find(t, "zeta") >= 0)
        return KIND_VELOCITY;
    if (fill)
        return KIND_FILL;
    return KIND_UNKNOWN;
}

struct fill_node {
    double x, t;
};

static int cmp_fill_node(const void *a, const void *b)
{
    const struct fill_node *p = a, *q = b;
    return (p->x > q->x) - (p->x < q->x);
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
    struct fill_node *nodes = malloc(n * sizeof *nodes);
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
    qsort(nodes, m, sizeof *nodes, cmp_fill_node);
    out->x_m = malloc(m * sizeof *out->x_m);
    out->value = malloc(m * sizeof *out->value);
    if (!out->x_m || !out->value) {
        rc = ms_error(MS_ERR_NOMEM, "out of memory");
        goto out;
    }
    /* Nodes at the same x (across the width or thickness) are averaged. */
    size_t k = 0;
    for (size_t i = 0; i < m;) {
        size_t j = i;
        double sum = 0;
        while (j < m && nodes[j].x - nodes[i].x <= 1e-9)
            sum += nodes[j++].t;
        out->x_m[k] = nodes[i].x;
        out->value[k] = sum / (double)(j - i);
        k++;
        i = j;
    }
    out->n = k;
    rc = MS_OK;
out:
    free(nodes);
    if (rc) {
        free(out->x_m);
        free(out->value);
        memset(out, 0, sizeof *out);
    }
    return rc;
}

static int read_frames(const struct ms_table *t, int velocity, struct ms_frames *out)
{
    struct column tc, node, x, zeta = {-1, 1.0}, a, b = {-1, 1.0};
    int rc;
    if ((rc = find_unit_column(t, "time", MS_DIM_TIME, "time", 1, &tc)) ||
        (rc = find_plain_column(t, "node", &node)) ||
        (rc = find_unit_column(t, "x", MS_DIM_LENGTH, "length", 1, &x)))
        return rc;
    if (velocity) {
        if ((rc = find_plain_column(t, "zeta", &zeta)) ||
            (rc = find_unit_column(t, "u", MS_DIM_SPEED, "speed", 1, &a)) ||
            (rc = find_unit_column(t, "w", MS_DIM_SPEED, "speed", 0, &b)))
            return rc;
    } else if ((rc = find_plain_column(t, "frozen_fraction", &a))) {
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
        if (!velocity && row->a < MS_NO_VALUE_THRESHOLD && !(row->a >= 0.0 && row->a <= 1.0)) {
            rc = ms_error(MS_ERR_INPUT,
                          "%s:%zu: column 'frozen_fraction': %s is outside [0, 1]",
                          ms_table_path(t), row->line, ms_table_field(t, r, (size_t)a.index));
            goto out;
        }
    }
    rc = ms_frames_build(ms_table_path(t), rows, n, velocity, b.index >= 0, out);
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
    (void)opt;
    /* temperature profiles are recognised, and not stored (no stage uses
     * them yet) */
    static const char *const kind_name[] = {"", "fill time", "velocity", "frozen fraction",
                                            "temperature"};
    static const unsigned kind_bit[] = {0, MS_Q_FILL_TIME, MS_Q_VELOCITY, MS_Q_FROZEN, 0};
    const char *seen[5] = {NULL};
    int rc = MS_OK;
    memset(out, 0, sizeof *out);
    for (size_t i = 0; i < n && rc == MS_OK; i++) {
        struct ms_table *t = ms_table_read(paths[i]);
        if (!t) {
            rc = MS_ERR_INPUT;
            break;
        }
        enum table_kind k = classify(t);
        if (k == KIND_UNKNOWN) {
            rc = ms_error(MS_ERR_INPUT,
                          "%s:%zu: the header names no known quantity (expected fill_time_s; "
                          "zeta with u_m_s; frozen_fraction; or zeta with temperature_C)",
                          paths[i], ms_table_header_line(t));
        } else if (seen[k]) {
            rc = ms_error(MS_ERR_INPUT, "%s: a second %s table (the first is %s)", paths[i],
                          kind_name[k], seen[k]);
        } else {
            seen[k] = paths[i];
            if (want & kind_bit[k]) {
                if (k == KIND_FILL)
                    rc = read_fill(t, &out->fill);
                else
                    rc = read_frames(t, k == KIND_VELOCITY,
                                     k == KIND_VELOCITY ? &out->velocity : &out->frozen);
                if (rc == MS_OK)
                    out->have |= kind_bit[k];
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

