/* moldseg — `inspect` of a Moldflow XML file: the statistics of every
 * dataset, the checks of `run` listed as problems (io/problems.h) rather
 * than refused, and the description printed. Called by the importer's
 * parse in inspect mode (xml_import.c, xml_dataset.c); it calls only the
 * reader, the targets (xml_target.c) and the problem list.
 */
#include "io/xml_private.h"

#include "io/problems.h"
#include "io/units.h"
#include "moldseg/constants.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* The SI scale of the current dataset's values when it is a known result
 * in a known unit (0: not checked). */
static int value_scale(const struct xml_ctx *c, struct xml_target *t, double *scale,
                       double *offset)
{
    ms_xml_target(c, c->ds.name, c->ds.id, t);
    if (!t->quantity)
        return 0;
    const char *unit = ms_xml_unit_of(&c->ds, t);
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
