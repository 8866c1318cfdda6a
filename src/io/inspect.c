/* moldseg — `inspect`: what an export file holds, for any of the formats. */
#include "moldseg/import.h"
#include "io/export_data.h"

#include "common/table.h"
#include "io/io_private.h"
#include "io/patran.h"
#include "io/units.h"
#include "io/xml_private.h"
#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* ---- Moldflow XML: every dataset described, none stored --------------------- */

/* ---- problems ------------------------------------------------------------------ */

void ms_problem(struct ms_problems *P, const char *fmt, ...)
{
    if (!P)
        return;
    if (P->n++ < MS_PROBLEMS_LISTED && P->out) {
        va_list ap;
        va_start(ap, fmt);
        fprintf(P->out, "  PROBLEM: ");
        vfprintf(P->out, fmt, ap);
        fprintf(P->out, "\n");
        va_end(ap);
    }
}

void ms_problem_from_error(struct ms_problems *P) { ms_problem(P, "%s", ms_error_message()); }

/* ---- Moldflow XML: every dataset described, none stored --------------------- */

/* The SI scale of the current dataset's values when it is a known result
 * in a known unit (0: not checked). */
static int value_scale(const struct xml_ctx *c, struct xml_target *t, double *scale,
                       double *offset)
{
    ms_xml_target(c, c->ds.name, c->ds.id, t);
    if (!t->quantity)
        return 0;
    const char *unit = c->ds.unit[0] || !t->default_unit ? c->ds.unit : t->default_unit;
    const struct ms_unit *u = ms_unit_find(t->dim, unit);
    if (!u)
        return 0;
    *scale = u->to_si;
    *offset = u->offset;
    return 1;
}

void ms_xml_inspect_values(struct xml_ctx *c, const double *v, long n, long nv)
{
    struct xml_inspect *s = &c->insp;
    struct xml_target t;
    double scale = 1, offset = 0;
    int check = value_scale(c, &t, &scale, &offset) && c->ds.type != DT_NONMESH;
    for (long k = 0; k < n && k < nv; k++) {
        if (v[k] >= MS_NO_VALUE_THRESHOLD) {
            s->novalue++;
            continue;
        }
        s->vmin = fmin(s->vmin, v[k]);
        s->vmax = fmax(s->vmax, v[k]);
        double x = v[k] * scale + offset;
        if (!check)
            continue;
        /* the range checks of the importer (xml_dataset.c), listed */
        int bad = (t.quantity == MS_Q_FILL_TIME && x < 0) ||
                  (t.quantity == MS_Q_FROZEN && !(x >= 0 && x <= 1)) ||
                  ((t.quantity & MS_Q_EXTRAS) && !ms_extra_value_ok(t.quantity, x));
        if (bad) {
            ms_problem(s->problems, "%s:%zu: dataset '%s', ID %ld: %s %g is out of range",
                       c->rd.path, ms_xml_line(&c->rd), c->ds.name, c->blk.entity,
                       ms_quantity_label(t.quantity), v[k]);
            break; /* one per entity */
        }
    }
    s->values += (size_t)n;
    if (c->ds.nblocks == 1 && c->blk.in_data)
        s->entities++;
    if (c->blk.in_data && c->blk.entity_values == 1) { /* an entity of the block, once */
        if (s->nids == s->capids) {
            size_t cap = s->capids ? 2 * s->capids : 256;
            long *ids = realloc(s->ids, cap * sizeof *ids);
            size_t *lines = ids ? realloc(s->id_lines, cap * sizeof *lines) : NULL;
            if (ids)
                s->ids = ids;
            if (lines)
                s->id_lines = lines;
            if (!ids || !lines)
                return; /* out of memory: duplicates go unchecked */
            s->capids = cap;
        }
        s->ids[s->nids] = c->blk.entity;
        s->id_lines[s->nids++] = ms_xml_line(&c->rd);
    }
}

struct id_line {
    long id;
    size_t line;
};

static int cmp_id_line(const void *a, const void *b)
{
    const struct id_line *p = a, *q = b;
    if (p->id != q->id)
        return (p->id > q->id) - (p->id < q->id);
    return (p->line > q->line) - (p->line < q->line);
}

void ms_xml_inspect_block(struct xml_ctx *c)
{
    struct xml_inspect *s = &c->insp;
    for (int i = 0; i < c->blk.n; i++)
        if (!strcasecmp(c->blk.name[i], "Time")) {
            c->insp.tmin = fmin(c->insp.tmin, c->blk.val[i]);
            c->insp.tmax = fmax(c->insp.tmax, c->blk.val[i]);
            const struct ms_unit *u = ms_unit_find(MS_DIM_TIME, c->blk.unit[i]);
            if (!u) {
                ms_problem(s->problems, "%s:%zu: IndpVar Time: unknown unit '%s'", c->rd.path,
                           c->blk.line, c->blk.unit[i]);
                continue;
            }
            double t = c->blk.val[i] * u->to_si;
            if (t < s->last_t)
                ms_problem(s->problems, "%s:%zu: dataset '%s': time %g s comes after %g s (line "
                                        "%zu): blocks must be in increasing time",
                           c->rd.path, c->blk.line, c->ds.name, t, s->last_t, s->last_t_line);
            if (!(t <= s->last_t)) {
                s->last_t = t;
                s->last_t_line = c->blk.line;
            }
        }
    /* an entity twice in the block */
    struct id_line *v = s->nids ? malloc(s->nids * sizeof *v) : NULL;
    for (size_t i = 0; v && i < s->nids; i++)
        v[i] = (struct id_line){s->ids[i], s->id_lines[i]};
    if (v)
        qsort(v, s->nids, sizeof *v, cmp_id_line);
    for (size_t i = 1; v && i < s->nids; i++)
        if (v[i].id == v[i - 1].id)
            ms_problem(s->problems, "%s:%zu: dataset '%s': ID %ld appears twice in the block "
                                    "(line %zu)",
                       c->rd.path, v[i].line, c->ds.name, v[i].id, v[i - 1].line);
    free(v);
    s->nids = 0;
}

void ms_xml_inspect_dataset(const struct xml_ctx *c)
{
    static const char *const types[] = {"?", "NDDT (node data)", "ELDT (element data)",
                                        "NMDT (non-mesh data)"};
    const struct xml_dataset *d = &c->ds;
    const struct xml_inspect *s = &c->insp;
    FILE *out = s->out;
    fprintf(out, "  dataset '%s' ID %ld: %s, unit '%s', %ld component%s", d->name, d->id,
            types[d->type], d->unit, d->ncomp, d->ncomp == 1 ? "" : "s");
    fprintf(out, ", independent variables:");
    for (size_t i = 0; i < d->nindep_seen; i++)
        fprintf(out, " %s%s'%s' [%s]", i ? ", " : "", "", d->indep[i], d->indep_unit[i]);
    if (!d->nindep_seen)
        fprintf(out, " none (time-independent)");
    fprintf(out, "\n    %zu blocks", d->nblocks);
    if (s->tmax >= s->tmin)
        fprintf(out, ", time %g .. %g", s->tmin, s->tmax);
    fprintf(out, ", %zu entities in the first block, %zu values", s->entities, s->values);
    if (s->vmax >= s->vmin)
        fprintf(out, " in %g .. %g", s->vmin, s->vmax);
    fprintf(out, ", %zu \"no value\" (>= 1e29)\n", s->novalue);
    struct xml_target t;
    ms_xml_target(c, d->name, d->id, &t);
    if (t.quantity == MS_Q_TEMPERATURE)
        fprintf(out, "    read as the %s (%s): kept in the cache by convert, not used by run\n",
                ms_quantity_label(t.quantity), t.why);
    else if (t.quantity)
        fprintf(out, "    read as the %s (%s)\n", ms_quantity_label(t.quantity), t.why);
    else if (t.known)
        fprintf(out, "    recognised as '%s' (%s): no stage uses it\n", t.label, t.why);
    else
        fprintf(out, "    not read by run (neither its ID nor its name is known; [export] map "
                     "can name it)\n");
}

/* Describe every dataset of a Moldflow XML file (no mesh needed). */
static int inspect_xml(const char *path, FILE *out, struct ms_problems *P)
{
    struct ms_mesh none;
    memset(&none, 0, sizeof none);
    struct reduction red;
    memset(&red, 0, sizeof red);
    struct ms_import_options opt;
    memset(&opt, 0, sizeof opt);
    struct ms_export ex;
    memset(&ex, 0, sizeof ex);
    struct xml_ctx c;
    memset(&c, 0, sizeof c);
    c.mesh = &none;
    c.red = &red;
    c.opt = &opt;
    c.out = &ex;
    c.insp.out = out;
    c.insp.problems = P;
    fprintf(out, "%s: Moldflow XML results\n", path);
    int rc = ms_xml_parse(&c, path);
    free(c.insp.ids);
    free(c.insp.id_lines);
    ms_xml_accum_clear(&c.acc);
    ms_xml_reader_clear(&c.rd);
    return rc;
}

/* ---- the other formats ------------------------------------------------------- */

static int inspect_patran(const char *path, FILE *out)
{
    struct ms_mesh m;
    int rc = ms_patran_read(path, &m);
    if (rc)
        return rc;
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (size_t i = 0; i < m.nnodes; i++)
        for (int a = 0; a < 3; a++) {
            lo[a] = fmin(lo[a], m.xyz[3 * i + a]);
            hi[a] = fmax(hi[a], m.xyz[3 * i + a]);
        }
    size_t by_count[65] = {0};
    for (size_t e = 0; e < m.nelems; e++) {
        size_t k = m.eoff[e + 1] - m.eoff[e];
        by_count[k < 64 ? k : 64]++;
    }
    fprintf(out, "%s: Patran neutral mesh\n  %zu nodes (IDs %ld .. %ld), %zu elements", path,
            m.nnodes, m.id[0], m.id[m.nnodes - 1], m.nelems);
    for (size_t k = 1; k <= 64; k++)
        if (by_count[k])
            fprintf(out, ", %zu with %zu nodes", by_count[k], k);
    fprintf(out, "\n  x %g .. %g m, y %g .. %g m, z %g .. %g m (%s)\n", lo[0], hi[0], lo[1], hi[1],
            lo[2], hi[2], hi[2] - lo[2] > 1e-9 ? "3-D" : "midplane");
    ms_mesh_clear(&m);
    return MS_OK;
}

static int inspect_csv(const char *path, FILE *out, struct ms_problems *P)
{
    struct ms_table *t = ms_table_read(path);
    if (!t)
        return MS_ERR_INPUT;
    fprintf(out, "%s: CSV table, '%c' separated, %zu rows (header on line %zu)\n  columns:", path,
            ms_table_delimiter(t), ms_table_nrows(t), ms_table_header_line(t));
    for (size_t c = 0; c < ms_table_ncols(t); c++)
        fprintf(out, " %s", ms_table_colname(t, c));
    fprintf(out, "\n");
    for (size_t c = 0; c < ms_table_ncols(t); c++) {
        double lo = HUGE_VAL, hi = -HUGE_VAL, v;
        size_t numbers = 0, novalue = 0;
        for (size_t r = 0; r < ms_table_nrows(t); r++) {
            if (ms_parse_number(ms_table_field(t, r, c), ms_table_delimiter(t) == ';', &v))
                continue;
            if (v >= MS_NO_VALUE_THRESHOLD) {
                novalue++;
                continue;
            }
            numbers++;
            lo = fmin(lo, v);
            hi = fmax(hi, v);
        }
        if (numbers)
            fprintf(out, "  %-22s %g .. %g (%zu numbers, %zu \"no value\")\n",
                    ms_table_colname(t, c), lo, hi, numbers, novalue);
        else
            fprintf(out, "  %-22s text\n", ms_table_colname(t, c));
    }
    ms_table_free(t);
    ms_csv_check(path, P);
    return MS_OK;
}

int ms_inspect(const char *path, FILE *out)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return ms_error(MS_ERR_IO, "%s: cannot open", path);
    fclose(fp);
    struct ms_problems P = {out, 0};
    int rc;
    if (ms_importer_h5.probe(path))
        rc = ms_h5_inspect(path, out, &P);
    else if (ms_xml_probe(path))
        rc = inspect_xml(path, out, &P);
    else if (ms_patran_probe(path))
        rc = inspect_patran(path, out);
    else
        rc = inspect_csv(path, out, &P);
    if (rc || !P.n)
        return rc;
    if (P.n > MS_PROBLEMS_LISTED)
        fprintf(out, "  ... and %zu more\n", P.n - MS_PROBLEMS_LISTED);
    return ms_error(MS_ERR_INPUT, "%s: %zu problem%s that run would refuse (listed above)", path,
                    P.n, P.n == 1 ? "" : "s");
}
