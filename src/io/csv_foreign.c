/* moldseg — CSV tables of other simulators (Moldex3D, Cadmould, SIGMASOFT
 * and the like), described by the scene instead of our own layout:
 *
 *   [export] columns = time=Time [s], x=X (mm), zeta=Normalized thickness,
 *                      u=Velocity [cm/s]
 *            separator = semicolon      decimal = comma      skip_lines = 3
 *
 * Each column is named as the table's header writes it; its unit is the
 * [unit] or (unit) at the end of that name. A wide table has one column per
 * layer or per time: its header holds {zeta} or {time} where the column's
 * layer or time is written ("u(zeta={zeta}) [m/s]"). Each table gives the
 * quantities whose columns it has: a layered table (a zeta column or
 * {zeta}) u (with w), shear rate, viscosity and temperature; a table with
 * time and no layers the frozen fraction; a table with x and fill time
 * alone the fill time. An empty cell is "no value" (not filled yet), as
 * is a value >= 1e29. There are no node IDs: a second row at the same
 * time, x (and layer) is an error.
 */
#include "moldseg/import.h"
#include "io/csv_private.h"

#include "common/table.h"
#include "io/frames_build.h"
#include "io/units.h"
#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <ctype.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* ---- the layout (scene keys) ------------------------------------------------ */

static const struct {
    enum ms_csv_role role;
    const char *name;
    enum ms_dimension dim;
    unsigned quantity;       /* the value columns; 0 for coordinates */
} roles[] = {
    {MS_CSV_TIME, "time", MS_DIM_TIME, 0},
    {MS_CSV_X, "x", MS_DIM_LENGTH, 0},
    {MS_CSV_ZETA, "zeta", MS_DIM_ONE, 0},
    {MS_CSV_U, "u", MS_DIM_SPEED, MS_Q_VELOCITY},
    {MS_CSV_W, "w", MS_DIM_SPEED, 0},
    {MS_CSV_FILL_TIME, "fill_time", MS_DIM_TIME, MS_Q_FILL_TIME},
    {MS_CSV_FROZEN, "frozen", MS_DIM_ONE, MS_Q_FROZEN},
    {MS_CSV_SHEAR_RATE, "shear_rate", MS_DIM_RATE, MS_Q_SHEAR_RATE},
    {MS_CSV_VISCOSITY, "viscosity", MS_DIM_VISCOSITY, MS_Q_VISCOSITY},
    {MS_CSV_TEMPERATURE, "temperature", MS_DIM_TEMPERATURE, MS_Q_TEMPERATURE},
};
#define N_ROLES (sizeof roles / sizeof roles[0])

static size_t role_index(enum ms_csv_role r)
{
    for (size_t i = 0; i < N_ROLES; i++)
        if (roles[i].role == r)
            return i;
    return 0;
}

static void trim_span(const char **p, const char **q)
{
    while (*p < *q && isspace((unsigned char)**p))
        (*p)++;
    while (*q > *p && isspace((unsigned char)(*q)[-1]))
        (*q)--;
}

/* The unit at the end of a header, "[cm/s]" or "(mm)", into unit ("" when
 * none). */
static void header_unit(const char *h, char *unit, size_t n)
{
    size_t len = strlen(h);
    unit[0] = '\0';
    if (len < 2 || (h[len - 1] != ']' && h[len - 1] != ')'))
        return;
    char open = h[len - 1] == ']' ? '[' : '(';
    const char *o = NULL;
    for (const char *p = h + len - 2; p >= h; p--)
        if (*p == open) {
            o = p;
            break;
        }
    if (!o)
        return;
    const char *a = o + 1, *b = h + len - 1;
    trim_span(&a, &b);
    snprintf(unit, n, "%.*s", (int)(b - a), a);
}

/* One "role=Header [unit]" item into c; a message into m on error. */
static int parse_column(const char *p, const char *q, struct ms_csv_column *c, char *m, size_t nm)
{
    const char *eq = memchr(p, '=', (size_t)(q - p));
    if (!eq) {
        snprintf(m, nm, "'%.*s' is not ROLE=Header", (int)(q - p), p);
        return -1;
    }
    const char *r0 = p, *r1 = eq, *h0 = eq + 1, *h1 = q;
    trim_span(&r0, &r1);
    trim_span(&h0, &h1);
    size_t k = N_ROLES;
    for (size_t i = 0; i < N_ROLES; i++)
        if ((size_t)(r1 - r0) == strlen(roles[i].name) &&
            strncasecmp(r0, roles[i].name, (size_t)(r1 - r0)) == 0)
            k = i;
    if (k == N_ROLES) {
        snprintf(m, nm, "unknown role '%.*s' (known: time, x, zeta, u, w, fill_time, frozen, "
                        "shear_rate, viscosity, temperature)",
                 (int)(r1 - r0), r0);
        return -1;
    }
    if (h1 == h0 || (size_t)(h1 - h0) >= sizeof c->header) {
        snprintf(m, nm, "%s: the header name is empty or longer than %zu characters",
                 roles[k].name, sizeof c->header - 1);
        return -1;
    }
    memset(c, 0, sizeof *c);
    c->role = roles[k].role;
    snprintf(c->header, sizeof c->header, "%.*s", (int)(h1 - h0), h0);
    int layered = c->role == MS_CSV_U || c->role == MS_CSV_W ||
                  (roles[k].quantity & MS_Q_EXTRAS);
    if (strstr(c->header, "{zeta}"))
        c->placeholder = 'z';
    if (strstr(c->header, "{time}"))
        c->placeholder = c->placeholder ? '?' : 't';
    if (c->placeholder == '?' || (c->placeholder == 'z' && !layered) ||
        (c->placeholder == 't' && !layered && c->role != MS_CSV_FROZEN)) {
        snprintf(m, nm, "%s = %s: {zeta} belongs in a layered quantity's name, {time} in a "
                        "layered quantity's or the frozen fraction's, one of them at most",
                 roles[k].name, c->header);
        return -1;
    }
    char unit[64];
    header_unit(c->header, unit, sizeof unit);
    const struct ms_unit *u = ms_unit_find(roles[k].dim, unit);
    if (!u) {
        char known[256];
        ms_unit_list(roles[k].dim, known, sizeof known);
        snprintf(m, nm, "%s = %s: %s unit '%s' (known: %s; write it as [unit] or (unit) at the "
                        "end of the name)",
                 roles[k].name, c->header, unit[0] ? "unknown" : "no", unit, known);
        return -1;
    }
    c->to_si = u->to_si;
    c->offset = u->offset;
    return 0;
}

static int set_columns(struct ms_csv_layout *L, const char *spec, char *m, size_t nm)
{
    struct ms_csv_layout tmp = *L;
    tmp.n_columns = 0;
    const char *p = spec;
    while (*p) {
        const char *q = strchr(p, ',');
        if (!q)
            q = p + strlen(p);
        if (tmp.n_columns == MS_CSV_MAX_COLUMNS) {
            snprintf(m, nm, "at most %d columns", MS_CSV_MAX_COLUMNS);
            return -1;
        }
        struct ms_csv_column *c = &tmp.column[tmp.n_columns];
        if (parse_column(p, q, c, m, nm))
            return -1;
        for (size_t i = 0; i < tmp.n_columns; i++)
            if (tmp.column[i].role == c->role) {
                snprintf(m, nm, "%s is given twice", roles[role_index(c->role)].name);
                return -1;
            }
        tmp.n_columns++;
        p = *q ? q + 1 : q;
    }
    int has[N_ROLES + 1] = {0};
    for (size_t i = 0; i < tmp.n_columns; i++)
        has[role_index(tmp.column[i].role)] = 1;
    if (!has[role_index(MS_CSV_X)]) {
        snprintf(m, nm, "x is missing (every table needs the position along the flow)");
        return -1;
    }
    if (has[role_index(MS_CSV_W)] && !has[role_index(MS_CSV_U)]) {
        snprintf(m, nm, "w without u");
        return -1;
    }
    *L = tmp;
    return 0;
}

int ms_import_options_set_csv(struct ms_import_options *o, const char *key, const char *value,
                              char *msg, size_t nmsg)
{
    char m[1024] = "";
    struct ms_csv_layout *L = &o->csv;
    int bad = 0;
    if (!strcmp(key, "columns")) {
        bad = set_columns(L, value, m, sizeof m);
    } else if (!strcmp(key, "separator")) {
        static const struct {
            const char *name;
            char c;
        } seps[] = {{"auto", 0},      {"comma", ','}, {",", ','}, {"semicolon", ';'},
                    {";", ';'},       {"tab", '\t'},  {"space", ' '}};
        bad = 1;
        for (size_t i = 0; i < sizeof seps / sizeof seps[0]; i++)
            if (!strcasecmp(value, seps[i].name)) {
                L->separator = seps[i].c;
                bad = 0;
            }
        if (bad)
            snprintf(m, sizeof m, "expected auto, comma, semicolon, tab or space");
    } else if (!strcmp(key, "decimal")) {
        static const char *const dec[] = {"auto", "point", "comma"};
        bad = 1;
        for (int i = 0; i < 3; i++)
            if (!strcasecmp(value, dec[i])) {
                L->decimal = i;
                bad = 0;
            }
        if (bad)
            snprintf(m, sizeof m, "expected auto, point or comma");
    } else if (!strcmp(key, "skip_lines")) {
        char *end;
        unsigned long v = strtoul(value, &end, 10);
        bad = !value[0] || *end || value[0] == '-' || v > 100000;
        if (bad)
            snprintf(m, sizeof m, "expected a count of lines (0 .. 100000)");
        else
            L->skip_lines = (unsigned)v;
    } else {
        bad = 1;
        snprintf(m, sizeof m, "not a CSV layout key");
    }
    if (!bad)
        return MS_OK;
    char full[1400];
    snprintf(full, sizeof full, "%s = %s: %s", key, value, m);
    if (msg && nmsg)
        snprintf(msg, nmsg, "%s", full);
    return ms_error(MS_ERR_INPUT, "%s", full);
}

void ms_import_options_get_csv(const struct ms_import_options *o, const char *key, char *buf,
                               size_t n)
{
    const struct ms_csv_layout *L = &o->csv;
    buf[0] = '\0';
    if (!strcmp(key, "columns")) {
        size_t used = 0;
        for (size_t i = 0; i < L->n_columns && used < n; i++) {
            int w = snprintf(buf + used, n - used, "%s%s=%s", i ? ", " : "",
                             roles[role_index(L->column[i].role)].name, L->column[i].header);
            used += w > 0 ? (size_t)w : 0;
        }
    } else if (!strcmp(key, "separator")) {
        snprintf(buf, n, "%s", L->separator == ',' ? "comma" : L->separator == ';' ? "semicolon"
                               : L->separator == '\t' ? "tab" : L->separator == ' ' ? "space"
                                                                                  : "auto");
    } else if (!strcmp(key, "decimal")) {
        snprintf(buf, n, "%s", L->decimal == 1 ? "point" : L->decimal == 2 ? "comma" : "auto");
    } else if (!strcmp(key, "skip_lines")) {
        snprintf(buf, n, "%u", L->skip_lines);
    }
}

/* ---- reading ------------------------------------------------------------------ */

/* Where a layout column is in one table: a column, or (wide) the columns
 * matching its pattern with the number each carries. */
struct found {
    int col;                 /* fixed: the column, -1 absent */
    size_t n;                /* wide: columns matched */
    size_t *cols;
    double *key;             /* their zeta, or time in s */
};

/* Does table header h match pattern p ("u(zeta={zeta}) [m/s]")? Then the
 * number in place of the placeholder into *key. Case-insensitive, blanks
 * around the header ignored. */
static int match_wide(const char *p, char placeholder, const char *h, int decimal_comma,
                      double *key)
{
    const char *ph = strstr(p, placeholder == 'z' ? "{zeta}" : "{time}"), *pe = ph + 6;
    size_t pre = (size_t)(ph - p), post = strlen(pe);
    const char *h0 = h, *h1 = h + strlen(h);
    trim_span(&h0, &h1);
    if ((size_t)(h1 - h0) <= pre + post || strncasecmp(h0, p, pre) != 0 ||
        strncasecmp(h1 - post, pe, post) != 0)
        return 0;
    char num[64];
    size_t len = (size_t)(h1 - post - (h0 + pre));
    if (len >= sizeof num)
        return 0;
    memcpy(num, h0 + pre, len);
    num[len] = '\0';
    return ms_parse_number(num, decimal_comma, key) == 0;
}

static void found_clear(struct found *f)
{
    free(f->cols);
    free(f->key);
    memset(f, 0, sizeof *f);
    f->col = -1;
}

static int locate(const struct ms_table *t, const struct ms_csv_column *c,
                  const struct ms_csv_column *time_col, int decimal_comma, struct found *f)
{
    found_clear(f);
    if (!c->placeholder) {
        f->col = ms_table_find(t, c->header);
        return MS_OK;
    }
    size_t nc = ms_table_ncols(t);
    f->cols = malloc(nc * sizeof *f->cols);
    f->key = malloc(nc * sizeof *f->key);
    if (!f->cols || !f->key)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    for (size_t k = 0; k < nc; k++) {
        double v;
        if (!match_wide(c->header, c->placeholder, ms_table_colname(t, k), decimal_comma, &v))
            continue;
        if (c->placeholder == 't') /* a time in the time column's unit */
            v = time_col ? v * time_col->to_si + time_col->offset : v;
        else if (!(v >= -1.0 - 1e-9 && v <= 1.0 + 1e-9))
            return ms_error(MS_ERR_INPUT, "%s:%zu: column '%s': zeta %g is outside [-1, 1]",
                            ms_table_path(t), ms_table_header_line(t), ms_table_colname(t, k), v);
        f->cols[f->n] = k;
        f->key[f->n++] = v;
    }
    return MS_OK;
}

static int present(const struct found *f) { return f->col >= 0 || f->n > 0; }

/* A cell in SI; *empty when blank (no value). */
static int cell(const struct ms_table *t, size_t row, size_t col, const struct ms_csv_column *c,
                double *v, int *empty)
{
    *empty = ms_table_is_empty(t, row, col);
    if (*empty)
        return MS_OK;
    int rc = ms_table_number(t, row, col, v);
    if (rc == MS_OK && *v < MS_NO_VALUE_THRESHOLD)
        *v = *v * c->to_si + c->offset;
    return rc;
}

struct rows {
    struct ms_frame_row *r;
    size_t n, cap;
};

static struct ms_frame_row *rows_add(struct rows *R)
{
    if (R->n == R->cap) {
        size_t cap = R->cap ? 2 * R->cap : 1024;
        struct ms_frame_row *p = realloc(R->r, cap * sizeof *p);
        if (!p)
            return NULL;
        R->r = p;
        R->cap = cap;
    }
    struct ms_frame_row *row = &R->r[R->n++];
    memset(row, 0, sizeof *row);
    row->node = LONG_MIN; /* no node IDs in a foreign table */
    return row;
}

/* Rows in time order, ties in file order (wide-in-time tables). */
static int cmp_row_time(const void *a, const void *b)
{
    const struct ms_frame_row *p = a, *q = b;
    if (p->t_s != q->t_s)
        return (p->t_s > q->t_s) - (p->t_s < q->t_s);
    if (p->line != q->line)
        return (p->line > q->line) - (p->line < q->line);
    return (p->zeta > q->zeta) - (p->zeta < q->zeta);
}

/* The table's context: the layout's coordinate columns found in it. */
struct tctx {
    const struct ms_table *t;
    const struct ms_csv_layout *L;
    const struct ms_csv_column *col[N_ROLES];   /* by role_index; NULL not in the layout */
    struct found at[N_ROLES];
    int decimal_comma;
};

/* The rows of value role `vr` (with w as b when `with_w`): long, wide in
 * zeta or wide in time. */
static int value_rows(struct tctx *c, size_t vr, int layered, int with_w, struct rows *R)
{
    const struct ms_table *t = c->t;
    size_t iT = role_index(MS_CSV_TIME), iX = role_index(MS_CSV_X), iZ = role_index(MS_CSV_ZETA),
           iW = role_index(MS_CSV_W);
    const struct found *v = &c->at[vr], *w = with_w ? &c->at[iW] : NULL;
    const char *path = ms_table_path(t);
    size_t nw = v->n ? v->n : 1;
    if (w && ((v->n != w->n) || (v->n && memcmp(v->key, w->key, v->n * sizeof *v->key) != 0)))
        return ms_error(MS_ERR_INPUT, "%s:%zu: the w columns are not the u columns' layers or "
                                      "times",
                        path, ms_table_header_line(t));
    for (size_t r = 0; r < ms_table_nrows(t); r++) {
        double tt = 0, x = 0, z = 0;
        int e1 = 0, e2 = 0, e3 = 0, rc;
        if ((rc = cell(t, r, (size_t)c->at[iX].col, c->col[iX], &x, &e1)))
            return rc;
        if (c->at[iT].col >= 0 && (rc = cell(t, r, (size_t)c->at[iT].col, c->col[iT], &tt, &e2)))
            return rc;
        if (layered && c->at[iZ].col >= 0 &&
            (rc = cell(t, r, (size_t)c->at[iZ].col, c->col[iZ], &z, &e3)))
            return rc;
        if (e1 || e2 || e3)
            return ms_error(MS_ERR_INPUT, "%s:%zu: an empty %s", path, ms_table_row_line(t, r),
                            e1 ? "x" : e2 ? "time" : "zeta");
        for (size_t k = 0; k < nw; k++) {
            size_t col = v->n ? v->cols[k] : (size_t)v->col;
            double a, b = 0;
            int empty, emptyb = 0;
            if ((rc = cell(t, r, col, c->col[vr], &a, &empty)))
                return rc;
            if (w && (rc = cell(t, r, w->n ? w->cols[k] : (size_t)w->col, c->col[iW], &b,
                                &emptyb)))
                return rc;
            if (empty)
                continue; /* no value: not filled */
            struct ms_frame_row *row = rows_add(R);
            if (!row)
                return ms_error(MS_ERR_NOMEM, "%s: out of memory", path);
            row->t_s = c->col[vr]->placeholder == 't' ? v->key[k] : tt;
            row->x_m = x;
            row->zeta = c->col[vr]->placeholder == 'z' ? v->key[k] : z;
            row->a = a;
            row->b = emptyb ? 0.0 : b;
            row->line = ms_table_row_line(t, r);
            if ((roles[vr].quantity & MS_Q_EXTRAS) && a < MS_NO_VALUE_THRESHOLD &&
                !ms_extra_value_ok(roles[vr].quantity, a))
                return ms_error(MS_ERR_INPUT, "%s:%zu: column '%s': %s is not a possible %s", path,
                                row->line, ms_table_colname(t, col), ms_table_field(t, r, col),
                                ms_quantity_label(roles[vr].quantity));
            if (roles[vr].quantity == MS_Q_FROZEN && a < MS_NO_VALUE_THRESHOLD &&
                !(a >= 0.0 && a <= 1.0))
                return ms_error(MS_ERR_INPUT, "%s:%zu: column '%s': %s is outside [0, 1]", path,
                                row->line, ms_table_colname(t, col), ms_table_field(t, r, col));
        }
    }
    if (c->col[vr]->placeholder == 't')
        qsort(R->r, R->n, sizeof *R->r, cmp_row_time);
    return MS_OK;
}

static int read_fill_table(struct tctx *c, struct ms_station_series *out)
{
    const struct ms_table *t = c->t;
    size_t iX = role_index(MS_CSV_X), iF = role_index(MS_CSV_FILL_TIME), n = ms_table_nrows(t);
    struct ms_fill_point *pts = malloc((n ? n : 1) * sizeof *pts);
    if (!pts)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    size_t m = 0;
    int rc = MS_OK;
    for (size_t r = 0; r < n && !rc; r++) {
        double x, ft;
        int ex, ef;
        if ((rc = cell(t, r, (size_t)c->at[iX].col, c->col[iX], &x, &ex)) ||
            (rc = cell(t, r, (size_t)c->at[iF].col, c->col[iF], &ft, &ef)))
            break;
        if (ex)
            rc = ms_error(MS_ERR_INPUT, "%s:%zu: an empty x", ms_table_path(t),
                          ms_table_row_line(t, r));
        else if (!ef && ft < 0)
            rc = ms_error(MS_ERR_INPUT, "%s:%zu: column '%s': fill time %s is negative",
                          ms_table_path(t), ms_table_row_line(t, r), c->col[iF]->header,
                          ms_table_field(t, r, (size_t)c->at[iF].col));
        else if (!ef && ft < MS_NO_VALUE_THRESHOLD)
            pts[m++] = (struct ms_fill_point){x, ft};
    }
    if (!rc && m == 0)
        rc = ms_error(MS_ERR_INPUT, "%s: no row has a fill time", ms_table_path(t));
    if (!rc)
        rc = ms_fill_from_points(pts, m, out);
    free(pts);
    return rc;
}

/* One table: what it holds, read into `out` (what `want` asks for). */
static int read_table(const struct ms_table *t, const struct ms_csv_layout *L, unsigned want,
                      struct ms_export *out, unsigned *seen)
{
    struct tctx c = {.t = t, .L = L};
    c.decimal_comma = L->decimal == 2 || (L->decimal == 0 && ms_table_delimiter(t) == ';');
    for (size_t i = 0; i < N_ROLES; i++)
        c.at[i].col = -1;
    for (size_t i = 0; i < L->n_columns; i++)
        c.col[role_index(L->column[i].role)] = &L->column[i];
    int rc = MS_OK;
    size_t iT = role_index(MS_CSV_TIME), iX = role_index(MS_CSV_X), iZ = role_index(MS_CSV_ZETA);
    for (size_t i = 0; i < N_ROLES && !rc; i++)
        if (c.col[i])
            rc = locate(t, c.col[i], c.col[iT], c.decimal_comma, &c.at[i]);
    const char *path = ms_table_path(t);
    size_t hl = ms_table_header_line(t);
    unsigned here = 0;
    for (size_t i = 0; i < N_ROLES; i++)
        if (roles[i].quantity && present(&c.at[i]))
            here |= roles[i].quantity;
    int layered = present(&c.at[iZ]);
    for (size_t i = 0; i < N_ROLES; i++)
        layered |= c.col[i] && c.col[i]->placeholder == 'z' && present(&c.at[i]);
    if (!rc && !here)
        rc = ms_error(MS_ERR_INPUT, "%s:%zu: none of the [export] columns' quantities is in the "
                                    "header (its first column: '%s')",
                      path, hl, ms_table_ncols(t) ? ms_table_colname(t, 0) : "");
    if (!rc && !present(&c.at[iX]))
        rc = ms_error(MS_ERR_INPUT, "%s:%zu: no column '%s' (x) in the header", path, hl,
                      c.col[iX]->header);
    if (!rc && (here & MS_Q_FILL_TIME) && here != MS_Q_FILL_TIME)
        rc = ms_error(MS_ERR_INPUT, "%s:%zu: the fill time goes in a table of its own (x and fill "
                                    "time)",
                      path, hl);
    if (!rc && (here & MS_Q_FROZEN) && layered)
        rc = ms_error(MS_ERR_INPUT, "%s:%zu: the frozen fraction goes in a table without layers",
                      path, hl);
    if (!rc && layered && (here & ~(MS_Q_VELOCITY | MS_Q_EXTRAS)))
        rc = ms_error(MS_ERR_INPUT, "%s:%zu: a layered table holds u, w, shear rate, viscosity "
                                    "and temperature only",
                      path, hl);
    if (!rc && !(here & MS_Q_FILL_TIME)) {
        int wide_t = 0;
        for (size_t i = 0; i < N_ROLES; i++)
            wide_t |= c.col[i] && c.col[i]->placeholder == 't' && present(&c.at[i]);
        if (!wide_t && !present(&c.at[iT]))
            rc = ms_error(MS_ERR_INPUT, "%s:%zu: no column '%s' (time) in the header", path, hl,
                          c.col[iT] ? c.col[iT]->header : "time");
        if (!rc && !present(&c.at[iZ])) { /* layered quantities need their layers */
            for (size_t i = 0; i < N_ROLES && !rc; i++)
                if ((roles[i].quantity & (MS_Q_VELOCITY | MS_Q_EXTRAS)) && present(&c.at[i]) &&
                    c.col[i]->placeholder != 'z')
                    rc = ms_error(MS_ERR_INPUT, "%s:%zu: column '%s' has no layer: give a zeta "
                                                "column or {zeta} in its name",
                                  path, hl, c.col[i]->header);
        }
        if (!rc && wide_t && present(&c.at[iT]))
            rc = ms_error(MS_ERR_INPUT, "%s:%zu: a table with a column per time has no time "
                                        "column",
                          path, hl);
    }
    for (size_t i = 0; i < N_ROLES && !rc; i++) {
        unsigned q = roles[i].quantity;
        if (!q || !present(&c.at[i]))
            continue;
        if (*seen & q) {
            rc = ms_error(MS_ERR_INPUT, "%s: a second table with the %s", path,
                          ms_quantity_label(q));
            break;
        }
        *seen |= q;
        if (!(want & q))
            continue;
        if (q == MS_Q_FILL_TIME) {
            rc = read_fill_table(&c, &out->fill);
        } else {
            int with_w = q == MS_Q_VELOCITY && present(&c.at[role_index(MS_CSV_W)]);
            struct rows R = {0};
            rc = value_rows(&c, i, layered, with_w, &R);
            if (!rc)
                rc = ms_frames_build(path, R.r, R.n, layered, with_w, ms_export_frames_rw(out, q));
            free(R.r);
        }
        if (!rc)
            out->have |= q;
    }
    for (size_t i = 0; i < N_ROLES; i++)
        found_clear(&c.at[i]);
    return rc;
}

int ms_csv_foreign_read(const char *const *paths, size_t n, unsigned want,
                        const struct ms_csv_layout *L, struct ms_export *out)
{
    struct ms_table_options to = {.delimiter = L->separator,
                                  .decimal_comma = L->decimal == 0 ? -1 : L->decimal == 2,
                                  .skip_lines = L->skip_lines};
    unsigned seen = 0;
    int rc = MS_OK;
    memset(out, 0, sizeof *out);
    for (size_t i = 0; i < n && !rc; i++) {
        struct ms_table *t = ms_table_read_opts(paths[i], &to);
        if (!t)
            rc = MS_ERR_INPUT;
        else
            rc = read_table(t, L, want, out, &seen);
        ms_table_free(t);
    }
    if (!rc)
        snprintf(out->summary, sizeof out->summary, "%zu table%s in the scene's [export] columns "
                 "layout", n, n == 1 ? "" : "s");
    if (rc)
        ms_export_clear(out);
    return rc;
}
