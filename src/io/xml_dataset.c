/* moldseg — the accumulation of a Moldflow XML dataset: values per block,
 * layer and node, reduced to the 2.5-D stations while they stream in, then
 * turned into export data when the dataset ends.
 *
 * Layered results come as a block per (time, layer) with two IndpVar
 * values, or as a block per time with one value per layer
 * (NumberOfComponents = layers, uniform layers from -1 to 1, positions
 * rounded to 1e-6 like the Value attributes); a 3-D mesh gives the layer of
 * a node from its z. Element data is averaged to the nodes of each element.
 */
#include "io/xml_private.h"
#include "io/export_data.h"

#include "common/table.h"
#include "io/frames_build.h"
#include "io/units.h"
#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* ---- dataset life cycle -------------------------------------------------- */

int ms_xml_accum_init(struct xml_accum *a, const struct ms_mesh *mesh)
{
    size_t nent = mesh->nnodes > mesh->nelems ? mesh->nnodes : mesh->nelems;
    a->stamp = calloc(nent ? nent : 1, sizeof *a->stamp);
    a->nsum = calloc(mesh->nnodes, sizeof *a->nsum);
    a->ncnt = calloc(mesh->nnodes, sizeof *a->ncnt);
    if (!a->stamp || !a->nsum || !a->ncnt)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    return MS_OK;
}

void ms_xml_slices_clear(struct xml_accum *a)
{
    for (size_t i = 0; i < a->nslices; i++) {
        free(a->slices[i].sum);
        free(a->slices[i].cnt);
    }
    a->nslices = 0;
}

void ms_xml_accum_clear(struct xml_accum *a)
{
    ms_xml_slices_clear(a);
    free(a->slices);
    free(a->stamp);
    free(a->nsum);
    free(a->ncnt);
    a->slices = NULL;
    a->capslices = 0;
    a->stamp = NULL;
    a->nsum = NULL;
    a->ncnt = NULL;
}

void ms_xml_note_skipped(struct xml_ctx *c, const char *why)
{
    char *skipped = c->acc.skipped;
    size_t len = strlen(skipped);
    snprintf(skipped + len, sizeof c->acc.skipped - len, "%s'%s' (ID %ld%s%s)", len ? ", " : "",
             c->ds.name, c->ds.id, why ? ": " : "", why ? why : "");
}

static int layered_target(unsigned t) { return t == MS_Q_VELOCITY || (t & MS_Q_EXTRAS); }

int ms_xml_finish_dataset(struct xml_ctx *c)
{
    const struct xml_dataset *d = &c->ds;
    const struct xml_accum *a = &c->acc;
    if (!d->target)
        return MS_OK;
    if (c->out->have & d->target)
        return ms_error(MS_ERR_INPUT, "%s:%zu: a second dataset for the quantity of '%s' (ID %ld)",
                        c->rd.path, d->line, d->name, d->id);
    if (a->nslices == 0)
        return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s' (ID %ld) has no Blocks", c->rd.path,
                        d->line, d->name, d->id);
    const struct reduction *red = c->red;
    if (d->target == MS_Q_FILL_TIME) {
        struct ms_station_series *f = &c->out->fill;
        f->x_m = malloc(red->nst * sizeof *f->x_m);
        f->value = malloc(red->nst * sizeof *f->value);
        if (!f->x_m || !f->value)
            return ms_error(MS_ERR_NOMEM, "%s: out of memory", c->rd.path);
        const struct xml_slice *s = &a->slices[0];
        size_t k = 0;
        for (size_t i = 0; i < red->nst; i++) {
            if (!s->cnt[i])
                continue; /* never filled */
            f->x_m[k] = red->x[i];
            f->value[k] = s->sum[i] / s->cnt[i];
            k++;
        }
        f->n = k;
        c->out->have |= MS_Q_FILL_TIME;
        c->read_id[ms_quantity_slot(MS_Q_FILL_TIME)] = d->id;
        return MS_OK;
    }
    /* frames: rows of (t, x, zeta, value) from the slices */
    size_t nrows = 0, cap = 0;
    struct ms_frame_row *rows = NULL;
    for (size_t k = 0; k < a->nslices; k++) {
        const struct xml_slice *s = &a->slices[k];
        if (!s->has_t) {
            free(rows);
            return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s': block without a Time IndpVar",
                            c->rd.path, s->line, d->name);
        }
        for (size_t i = 0; i < red->nst; i++) {
            if (nrows == cap) {
                cap = cap ? 2 * cap : 1024;
                struct ms_frame_row *p = realloc(rows, cap * sizeof *p);
                if (!p) {
                    free(rows);
                    return ms_error(MS_ERR_NOMEM, "%s: out of memory", c->rd.path);
                }
                rows = p;
            }
            struct ms_frame_row *row = &rows[nrows++];
            memset(row, 0, sizeof *row);
            row->t_s = s->t;
            row->x_m = red->x[i];
            row->zeta = s->zeta;
            row->a = s->cnt[i] ? s->sum[i] / s->cnt[i] : 2 * MS_NO_VALUE_THRESHOLD;
            row->node = (long)(k * red->nst + i); /* one row per slice and station */
            row->line = s->line;
        }
    }
    struct ms_frames *fr = ms_export_frames_rw(c->out, d->target);
    int rc = ms_frames_build(c->rd.path, rows, nrows, layered_target(d->target), 0, fr);
    free(rows);
    if (rc == MS_OK) {
        c->out->have |= d->target;
        c->read_id[ms_quantity_slot(d->target)] = d->id;
    }
    return rc;
}

static struct xml_slice *new_slice(struct xml_ctx *c, double t, int has_t, double zeta,
                                   int has_zeta)
{
    struct xml_accum *a = &c->acc;
    if (a->nslices == a->capslices) {
        size_t cap = a->capslices ? 2 * a->capslices : 64;
        struct xml_slice *p = realloc(a->slices, cap * sizeof *p);
        if (!p)
            return NULL;
        a->slices = p;
        a->capslices = cap;
    }
    struct xml_slice *s = &a->slices[a->nslices];
    s->t = t;
    s->has_t = has_t;
    s->zeta = zeta;
    s->has_zeta = has_zeta;
    s->line = c->blk.line;
    s->block = c->blk.no;
    s->sum = calloc(c->red->nst ? c->red->nst : 1, sizeof *s->sum);
    s->cnt = calloc(c->red->nst ? c->red->nst : 1, sizeof *s->cnt);
    if (!s->sum || !s->cnt) {
        free(s->sum);
        free(s->cnt);
        return NULL;
    }
    a->nslices++;
    return s;
}

/* The slices a block writes to: one, or one per layer (encoding with one
 * value per layer), or one per node layer (3-D). Found by (t, zeta); a
 * (time, layer) that an earlier block filled is an error (*dup set). */
static struct xml_slice *slice_for(struct xml_ctx *c, double t, int has_t, double zeta,
                                   int has_zeta, int *dup)
{
    *dup = 0;
    for (size_t k = c->acc.nslices; k-- > 0;) {
        struct xml_slice *s = &c->acc.slices[k];
        if (s->has_t == has_t && (!has_t || s->t == t) && s->has_zeta == has_zeta &&
            (!has_zeta || fabs(s->zeta - zeta) < 1e-9)) {
            *dup = s->block != c->blk.no;
            return s;
        }
        if (has_t && s->has_t && s->t != t)
            break; /* slices of earlier times are complete */
    }
    return new_slice(c, t, has_t, zeta, has_zeta);
}

static int slice_error(struct xml_ctx *c, int dup, double t)
{
    if (dup)
        return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s': a second block at time %.9g s%s: "
                                      "times must increase from block to block",
                        c->rd.path, c->blk.line, c->ds.name, t,
                        layered_target(c->ds.target) ? " and the same layer" : "");
    return ms_error(MS_ERR_NOMEM, "%s: out of memory", c->rd.path);
}

/* ---- values -------------------------------------------------------------- */

static int block_time_decode(struct xml_ctx *c, double *t, int *has_t, double *zeta,
                             int *has_zeta)
{
    const struct xml_block *b = &c->blk;
    *has_t = *has_zeta = 0;
    for (int i = 0; i < b->n; i++) {
        if (!strcasecmp(b->name[i], "Time")) {
            const struct ms_unit *u = ms_unit_find(MS_DIM_TIME, b->unit[i]);
            if (!u)
                return ms_error(MS_ERR_INPUT, "%s:%zu: IndpVar Time: unknown unit '%s'",
                                c->rd.path, b->line, b->unit[i]);
            *t = b->val[i] * u->to_si;
            *has_t = 1;
        } else if (!strcasecmp(b->name[i], "Normalized thickness")) {
            *zeta = b->val[i];
            *has_zeta = 1;
            if (!(*zeta >= -1.0 - 1e-9 && *zeta <= 1.0 + 1e-9))
                return ms_error(MS_ERR_INPUT, "%s:%zu: Normalized thickness %g is outside [-1, 1]",
                                c->rd.path, b->line, *zeta);
        }
    }
    return MS_OK;
}

static int block_time(struct xml_ctx *c, double *t, int *has_t, double *zeta, int *has_zeta)
{
    struct xml_block *b = &c->blk;
    if (!b->time_ready) {
        int rc = block_time_decode(c, &b->t, &b->has_t, &b->zeta, &b->has_zeta);
        if (rc)
            return rc;
        b->time_ready = 1;
    }
    *t = b->t;
    *has_t = b->has_t;
    *zeta = b->zeta;
    *has_zeta = b->has_zeta;
    return MS_OK;
}

static void add_to_station(struct xml_ctx *c, struct xml_slice *s, size_t node, double v)
{
    long st = c->red->station[node];
    if (st < 0)
        return;
    s->sum[st] += v;
    s->cnt[st]++;
}

int ms_xml_take_values(struct xml_ctx *c, const char *text)
{
    const struct xml_dataset *d = &c->ds;
    struct xml_accum *a = &c->acc;
    const char *path = c->rd.path;
    double v[512];
    long n = 0;
    const char *p = text;
    while (*p) {
        while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')
            p++;
        if (!*p)
            break;
        const char *q = p;
        while (*q && *q != ' ' && *q != '\t' && *q != '\r' && *q != '\n')
            q++;
        double x;
        int rc = ms_parse_number_span(p, q, &x);
        if (rc) {
            char tok[64];
            size_t len = (size_t)(q - p) < sizeof tok - 1 ? (size_t)(q - p) : sizeof tok - 1;
            memcpy(tok, p, len);
            tok[len] = '\0';
            rc = ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s', ID %ld: value '%s' is %s", path,
                          ms_xml_line(&c->rd), d->name, c->blk.entity, tok,
                          rc == -2 ? "not finite" : "not a number");
            if (!c->insp.out)
                return rc;
            ms_problem_from_error(c->insp.problems); /* inspect: listed, the entity left out */
            return MS_OK;
        }
        if (n < (long)(sizeof v / sizeof v[0]))
            v[n] = x;
        n++;
        p = q;
    }
    if (n < d->ncomp) {
        int rc = ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s', ID %ld: %ld values, "
                                        "NumberOfComponents is %ld",
                          path, ms_xml_line(&c->rd), d->name, c->blk.entity, n, d->ncomp);
        if (!c->insp.out)
            return rc;
        ms_problem_from_error(c->insp.problems);
        return MS_OK;
    }
    a->values += (size_t)n;
    if (c->insp.out) {
        ms_xml_inspect_values(c, v, n, (long)(sizeof v / sizeof v[0]));
        return MS_OK;
    }
    if (!d->target)
        return MS_OK;
    if (d->type == DT_NONMESH)
        return MS_OK;
    double t = 0, zeta = 0, scale;
    int has_t, has_zeta, rc;
    if ((rc = block_time(c, &t, &has_t, &zeta, &has_zeta)))
        return rc;
    if (!a->scale_ready) {
        struct xml_target tg;
        ms_xml_target(c, d->name, d->id, &tg);
        const struct ms_unit *u = ms_unit_find(ms_quantity_dimension(d->target), ms_xml_unit_of(d, &tg));
        if (!u)
            return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s': unknown unit '%s'", path,
                            d->line, d->name, d->unit);
        a->scale = u->to_si;
        a->offset = u->offset;
        a->scale_ready = 1;
    }
    scale = a->scale;
    /* entity -> nodes */
    long entity = c->blk.entity;
    long idx = d->type == DT_ELEM ? ms_mesh_element(c->mesh, entity)
                                  : ms_mesh_node(c->mesh, entity);
    if (idx < 0)
        return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s': %s ID %ld is not in the mesh", path,
                        ms_xml_line(&c->rd), d->name, d->type == DT_ELEM ? "element" : "node",
                        entity);
    if (a->stamp[idx] == c->blk.no)
        return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s': ID %ld appears twice in the block",
                        path, ms_xml_line(&c->rd), d->name, entity);
    a->stamp[idx] = c->blk.no;
    /* the values of this entity, per layer */
    int per_layer = layered_target(d->target) && !has_zeta && !c->red->three_d && d->ncomp > 1;
    if (per_layer && d->type == DT_ELEM)
        return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s': element data with one value per "
                                      "layer is not supported (give node data, or a block per "
                                      "layer)",
                        path, ms_xml_line(&c->rd), d->name);
    long nvals = per_layer ? d->ncomp : 1;
    for (long k = 0; k < nvals; k++) {
        double x = v[per_layer ? k : 0];
        if (x >= MS_NO_VALUE_THRESHOLD) {
            a->novalue++;
            continue;
        }
        x = x * scale + a->offset;
        if (d->target == MS_Q_FILL_TIME && x < 0)
            return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s', ID %ld: fill time %g is negative",
                            path, ms_xml_line(&c->rd), d->name, entity, x);
        if (d->target == MS_Q_FROZEN && !(x >= 0 && x <= 1))
            return ms_error(MS_ERR_INPUT,
                            "%s:%zu: dataset '%s', ID %ld: frozen fraction %g is outside [0, 1]",
                            path, ms_xml_line(&c->rd), d->name, entity, x);
        if ((d->target & MS_Q_EXTRAS) && !ms_extra_value_ok(d->target, x))
            return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s', ID %ld: %s %g %s is impossible",
                            path, ms_xml_line(&c->rd), d->name, entity,
                            ms_quantity_label(d->target), x, ms_dimension_si(ms_quantity_dimension(d->target)));
        if (d->type == DT_ELEM) {
            for (size_t e = c->mesh->eoff[idx]; e < c->mesh->eoff[idx + 1]; e++) {
                a->nsum[c->mesh->enode[e]] += x;
                a->ncnt[c->mesh->enode[e]]++;
            }
            continue;
        }
        /* the layer-per-component layout gives no positions: uniform layers,
         * at the 1e-6 precision of the Value attributes */
        double lz = per_layer ? (double)lround(1e6 * (-1.0 + 2.0 * (double)k / (double)(nvals - 1))) / 1e6
                              : zeta;
        int lhas = per_layer || has_zeta;
        if (c->red->three_d && layered_target(d->target)) {
            lz = c->red->zeta[idx];
            lhas = 1;
        }
        int dup;
        struct xml_slice *s = slice_for(c, t, has_t, lz, lhas, &dup);
        if (!s || dup)
            return slice_error(c, dup, t);
        add_to_station(c, s, (size_t)idx, x);
    }
    return MS_OK;
}

int ms_xml_flush_element_block(struct xml_ctx *c)
{
    if (c->ds.type != DT_ELEM || !c->ds.target)
        return MS_OK;
    struct xml_accum *a = &c->acc;
    double t = 0, zeta = 0;
    int has_t, has_zeta, rc;
    if ((rc = block_time(c, &t, &has_t, &zeta, &has_zeta)))
        return rc;
    for (size_t i = 0; i < c->mesh->nnodes; i++) {
        if (!a->ncnt[i])
            continue;
        double lz = zeta;
        int lhas = has_zeta;
        if (c->red->three_d && layered_target(c->ds.target)) {
            lz = c->red->zeta[i];
            lhas = 1;
        }
        int dup;
        struct xml_slice *s = slice_for(c, t, has_t, lz, lhas, &dup);
        if (!s || dup)
            return slice_error(c, dup, t);
        add_to_station(c, s, i, a->nsum[i] / a->ncnt[i]);
        a->nsum[i] = 0;
        a->ncnt[i] = 0;
    }
    return MS_OK;
}
