/* moldseg — Moldflow XML results ("Export result as XML") with the Patran
 * mesh for node coordinates (FORMATS.md §1, §2).
 *
 * Streamed with xmlTextReader (no DOM): the declared encoding (windows-1252)
 * is honoured, text is trimmed, stray character data (the "/>" lines) and
 * comments are ignored. Values >= 1e29 are "no value". Nodes are reduced to
 * the 2.5-D stations while the values stream in: the mesh's flow axis is x
 * (0 at the smallest x), only nodes in a mid-width band of y are used, nodes
 * at the same x are averaged; a mesh with thickness (3-D) gives the layer of
 * a node from its z. Layered results come as a block per (time, layer) with
 * two IndpVar values, or as a block per time with one value per layer
 * (NumberOfComponents = layers, uniform layers from -1 to 1, positions
 * rounded to 1e-6 like the Value attributes).
 */
#include "moldseg/import.h"

#include "common/fileio.h"
#include "common/table.h"
#include "io/frames_build.h"
#include "io/patran.h"
#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <libxml/xmlerror.h>
#include <libxml/xmlreader.h>
#include <stdarg.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "io/io_private.h"

enum dtype { DT_UNKNOWN, DT_NODE, DT_ELEM, DT_NONMESH };

/* One block's values reduced to stations (and, for 3-D, node layers). */
struct slice {
    double t, zeta;
    int has_t, has_zeta;
    double *sum;           /* [nst] */
    unsigned *cnt;         /* [nst] */
    size_t line;
    uint32_t block;        /* the one block that fills it */
};

struct dataset {
    char name[256];
    long id;
    enum dtype type;
    char unit[64];
    long ncomp, nindep;
    char indep[4][64];
    char indep_unit[4][64];
    size_t nindep_seen;
    unsigned target;       /* ms_quantity, 0: skipped */
    size_t line;
    size_t nblocks;
};

struct ctx {
    const char *path;
    xmlTextReaderPtr r;
    const struct ms_mesh *mesh;
    const struct reduction *red;
    const struct ms_import_options *opt;
    unsigned want;
    struct ms_export *out;
    char errmsg[512];
    /* parse state */
    char stack[32][64];
    int depth;
    char *text;
    size_t ntext, captext;
    int collecting;
    struct dataset ds;
    int in_dataset, in_block, in_data;
    double bval[4];
    char bname[4][64], bunit[4][64];
    int nbv;
    int btime_ready, b_has_t, b_has_zeta;  /* block time, decoded once per block */
    double b_t, b_zeta;
    int scale_ready;                       /* dataset unit, decoded once */
    double scale;
    size_t block_line;
    long entity;
    int entity_open, entity_depth, entity_values;
    int block_values;
    /* accumulation of the current dataset */
    struct slice *slices;
    size_t nslices, capslices;
    uint32_t *stamp;       /* [nnodes or nelems]: block that last set it */
    uint32_t block_no;
    double *nsum;          /* [nnodes] element data averaged to nodes */
    unsigned *ncnt;
    size_t values;         /* numbers read */
    size_t novalue;
    char skipped[512];
    /* inspect mode: every dataset described, none stored */
    FILE *inspect;
    double vmin, vmax, tmin, tmax;
    size_t ds_values, ds_novalue, ds_entities;
};

static void on_xml_error(void *arg, const char *msg, xmlParserSeverities sev,
                         xmlTextReaderLocatorPtr loc)
{
    struct ctx *c = arg;
    if (sev != XML_PARSER_SEVERITY_ERROR && sev != XML_PARSER_SEVERITY_VALIDITY_ERROR)
        return;
    if (c->errmsg[0])
        return;
    char m[400];
    snprintf(m, sizeof m, "%s", msg);
    size_t n = strlen(m);
    while (n && (m[n - 1] == '\n' || m[n - 1] == ' '))
        m[--n] = '\0';
    for (char *q = m; *q; q++)
        if (*q == '\n')
            *q = ' ';
    snprintf(c->errmsg, sizeof c->errmsg, "%s:%d: not well-formed XML: %s", c->path,
             xmlTextReaderLocatorLineNumber(loc), m);
}

/* Line of the node being read (the parser itself may be ahead). */
/* libxml2's own messages (encoding errors come this way): kept for ours,
 * never printed. */
static void on_generic_error(void *arg, const char *fmt, ...)
{
    struct ctx *c = arg;
    if (c->errmsg[0])
        return;
    char m[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(m, sizeof m, fmt, ap);
    va_end(ap);
    size_t n = strlen(m);
    while (n && (m[n - 1] == '\n' || m[n - 1] == ' '))
        m[--n] = '\0';
    snprintf(c->errmsg, sizeof c->errmsg, "%s: not readable XML: %s", c->path, m);
}

static size_t line_of(const struct ctx *c)
{
    xmlNodePtr n = xmlTextReaderCurrentNode(c->r);
    long l = n ? xmlGetLineNo(n) : -1;
    if (l <= 0)
        l = xmlTextReaderGetParserLineNumber(c->r);
    return l > 0 ? (size_t)l : 0;
}

static void trim(char *s)
{
    size_t a = 0, n = strlen(s);
    while (a < n && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r' || s[a] == '\n'))
        a++;
    while (n > a && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r' || s[n - 1] == '\n'))
        n--;
    memmove(s, s + a, n - a);
    s[n - a] = '\0';
}

static void get_attr(struct ctx *c, const char *name, char *out, size_t n)
{
    xmlChar *v = xmlTextReaderGetAttribute(c->r, (const xmlChar *)name);
    snprintf(out, n, "%s", v ? (const char *)v : "");
    if (v)
        xmlFree(v);
    trim(out);
}

static int has_attr(struct ctx *c, const char *name)
{
    xmlChar *v = xmlTextReaderGetAttribute(c->r, (const xmlChar *)name);
    if (v)
        xmlFree(v);
    return v != NULL;
}

static int parse_long(const char *s, long *v)
{
    double d;
    if (ms_parse_number(s, 0, &d) != 0 || d != floor(d) || fabs(d) > 1e15)
        return -1;
    *v = (long)d;
    return 0;
}

/* ---- units ------------------------------------------------------------- */

static int unit_scale(unsigned target, const char *unit, double *scale)
{
    static const struct {
        unsigned q;
        const char *u;
        double s;
    } table[] = {
        {MS_Q_FILL_TIME, "s", 1},    {MS_Q_FILL_TIME, "ms", 1e-3}, {MS_Q_VELOCITY, "m/s", 1},
        {MS_Q_VELOCITY, "mm/s", 1e-3}, {MS_Q_VELOCITY, "cm/s", 1e-2}, {MS_Q_FROZEN, "", 1},
        {MS_Q_FROZEN, "1", 1},       {MS_Q_FROZEN, "-", 1},
    };
    for (size_t i = 0; i < sizeof table / sizeof table[0]; i++)
        if (table[i].q == target && strcmp(table[i].u, unit) == 0) {
            *scale = table[i].s;
            return 0;
        }
    return -1;
}

static int time_scale(const char *unit, double *s)
{
    if (!strcmp(unit, "s")) {
        *s = 1;
        return 0;
    }
    if (!strcmp(unit, "ms")) {
        *s = 1e-3;
        return 0;
    }
    return -1;
}

/* ---- dataset life cycle -------------------------------------------------- */

static unsigned target_of(const struct ctx *c, const char *name)
{
    for (size_t i = 0; i < c->opt->n_map; i++)
        if (strcasecmp(c->opt->map_name[i], name) == 0)
            return c->opt->map_quantity[i];
    if (!strcasecmp(name, "Fill time"))
        return MS_Q_FILL_TIME;
    if (!strcasecmp(name, "Velocity"))
        return MS_Q_VELOCITY;
    if (!strcasecmp(name, "Frozen layer fraction"))
        return MS_Q_FROZEN;
    return 0;
}

static void slices_clear(struct ctx *c)
{
    for (size_t i = 0; i < c->nslices; i++) {
        free(c->slices[i].sum);
        free(c->slices[i].cnt);
    }
    c->nslices = 0;
}

static void note_skipped(struct ctx *c, const char *why)
{
    size_t len = strlen(c->skipped);
    snprintf(c->skipped + len, sizeof c->skipped - len, "%s'%s' (ID %ld%s%s)", len ? ", " : "",
             c->ds.name, c->ds.id, why ? ": " : "", why ? why : "");
}

static int layered_target(unsigned t) { return t == MS_Q_VELOCITY; }

/* Turn the slices of a finished dataset into export data. */
static int finish_dataset(struct ctx *c)
{
    const struct dataset *d = &c->ds;
    if (!d->target)
        return MS_OK;
    if (c->out->have & d->target)
        return ms_error(MS_ERR_INPUT, "%s:%zu: a second dataset for the quantity of '%s' (ID %ld)",
                        c->path, d->line, d->name, d->id);
    if (c->nslices == 0)
        return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s' (ID %ld) has no Blocks", c->path,
                        d->line, d->name, d->id);
    const struct reduction *red = c->red;
    if (d->target == MS_Q_FILL_TIME) {
        struct ms_station_series *f = &c->out->fill;
        f->x_m = malloc(red->nst * sizeof *f->x_m);
        f->value = malloc(red->nst * sizeof *f->value);
        if (!f->x_m || !f->value)
            return ms_error(MS_ERR_NOMEM, "%s: out of memory", c->path);
        const struct slice *s = &c->slices[0];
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
        return MS_OK;
    }
    /* frames: rows of (t, x, zeta, value) from the slices */
    size_t nrows = 0, cap = 0;
    struct ms_frame_row *rows = NULL;
    for (size_t k = 0; k < c->nslices; k++) {
        const struct slice *s = &c->slices[k];
        if (!s->has_t) {
            free(rows);
            return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s': block without a Time IndpVar",
                            c->path, s->line, d->name);
        }
        for (size_t i = 0; i < red->nst; i++) {
            if (nrows == cap) {
                cap = cap ? 2 * cap : 1024;
                struct ms_frame_row *p = realloc(rows, cap * sizeof *p);
                if (!p) {
                    free(rows);
                    return ms_error(MS_ERR_NOMEM, "%s: out of memory", c->path);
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
    struct ms_frames *fr = d->target == MS_Q_VELOCITY ? &c->out->velocity : &c->out->frozen;
    int rc = ms_frames_build(c->path, rows, nrows, layered_target(d->target), 0, fr);
    free(rows);
    if (rc == MS_OK)
        c->out->have |= d->target;
    return rc;
}

static struct slice *new_slice(struct ctx *c, double t, int has_t, double zeta, int has_zeta)
{
    if (c->nslices == c->capslices) {
        size_t cap = c->capslices ? 2 * c->capslices : 64;
        struct slice *p = realloc(c->slices, cap * sizeof *p);
        if (!p)
            return NULL;
        c->slices = p;
        c->capslices = cap;
    }
    struct slice *s = &c->slices[c->nslices];
    s->t = t;
    s->has_t = has_t;
    s->zeta = zeta;
    s->has_zeta = has_zeta;
    s->line = c->block_line;
    s->block = c->block_no;
    s->sum = calloc(c->red->nst ? c->red->nst : 1, sizeof *s->sum);
    s->cnt = calloc(c->red->nst ? c->red->nst : 1, sizeof *s->cnt);
    if (!s->sum || !s->cnt) {
        free(s->sum);
        free(s->cnt);
        return NULL;
    }
    c->nslices++;
    return s;
}

/* The slices a block writes to: one, or one per layer (encoding with one
 * value per layer), or one per node layer (3-D). Found by (t, zeta); a
 * (time, layer) that an earlier block filled is an error (*dup set). */
static struct slice *slice_for(struct ctx *c, double t, int has_t, double zeta, int has_zeta,
                               int *dup)
{
    *dup = 0;
    for (size_t k = c->nslices; k-- > 0;) {
        struct slice *s = &c->slices[k];
        if (s->has_t == has_t && (!has_t || s->t == t) && s->has_zeta == has_zeta &&
            (!has_zeta || fabs(s->zeta - zeta) < 1e-9)) {
            *dup = s->block != c->block_no;
            return s;
        }
        if (has_t && s->has_t && s->t != t)
            break; /* slices of earlier times are complete */
    }
    return new_slice(c, t, has_t, zeta, has_zeta);
}

static int slice_error(struct ctx *c, int dup, double t)
{
    if (dup)
        return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s': a second block at time %.9g s%s: "
                                      "times must increase from block to block",
                        c->path, c->block_line, c->ds.name, t,
                        layered_target(c->ds.target) ? " and the same layer" : "");
    return ms_error(MS_ERR_NOMEM, "%s: out of memory", c->path);
}

/* ---- values -------------------------------------------------------------- */

static int block_time_decode(struct ctx *c, double *t, int *has_t, double *zeta, int *has_zeta)
{
    *has_t = *has_zeta = 0;
    for (int i = 0; i < c->nbv; i++) {
        if (!strcasecmp(c->bname[i], "Time")) {
            double s;
            if (time_scale(c->bunit[i], &s))
                return ms_error(MS_ERR_INPUT, "%s:%zu: IndpVar Time: unknown unit '%s'", c->path,
                                c->block_line, c->bunit[i]);
            *t = c->bval[i] * s;
            *has_t = 1;
        } else if (!strcasecmp(c->bname[i], "Normalized thickness")) {
            *zeta = c->bval[i];
            *has_zeta = 1;
            if (!(*zeta >= -1.0 - 1e-9 && *zeta <= 1.0 + 1e-9))
                return ms_error(MS_ERR_INPUT, "%s:%zu: Normalized thickness %g is outside [-1, 1]",
                                c->path, c->block_line, *zeta);
        }
    }
    return MS_OK;
}

static int block_time(struct ctx *c, double *t, int *has_t, double *zeta, int *has_zeta)
{
    if (!c->btime_ready) {
        int rc = block_time_decode(c, &c->b_t, &c->b_has_t, &c->b_zeta, &c->b_has_zeta);
        if (rc)
            return rc;
        c->btime_ready = 1;
    }
    *t = c->b_t;
    *has_t = c->b_has_t;
    *zeta = c->b_zeta;
    *has_zeta = c->b_has_zeta;
    return MS_OK;
}

static void add_to_station(struct ctx *c, struct slice *s, size_t node, double v)
{
    long st = c->red->station[node];
    if (st < 0)
        return;
    s->sum[st] += v;
    s->cnt[st]++;
}

/* One entity's DeptValues. */
static int take_values(struct ctx *c, const char *text)
{
    const struct dataset *d = &c->ds;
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
            return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s', ID %ld: value '%s' is %s",
                            c->path, line_of(c), d->name, c->entity, tok,
                            rc == -2 ? "not finite" : "not a number");
        }        if (n < (long)(sizeof v / sizeof v[0]))
            v[n] = x;
        n++;
        p = q;
    }
    if (n < d->ncomp)
        return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s', ID %ld: %ld values, NumberOfComponents "
                                      "is %ld",
                        c->path, line_of(c), d->name, c->entity, n, d->ncomp);
    c->values += (size_t)n;
    if (c->inspect) {
        for (long k = 0; k < n && k < (long)(sizeof v / sizeof v[0]); k++) {
            if (v[k] >= MS_NO_VALUE_THRESHOLD) {
                c->ds_novalue++;
                continue;
            }
            c->vmin = fmin(c->vmin, v[k]);
            c->vmax = fmax(c->vmax, v[k]);
        }
        c->ds_values += (size_t)n;
        if (d->nblocks == 1 && c->in_data)
            c->ds_entities++;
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
    if (!c->scale_ready) {
        if (unit_scale(d->target, d->unit, &c->scale))
            return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s': unknown unit '%s'", c->path,
                            d->line, d->name, d->unit);
        c->scale_ready = 1;
    }
    scale = c->scale;
    /* entity -> nodes */
    long idx = d->type == DT_ELEM ? ms_mesh_element(c->mesh, c->entity)
                                  : ms_mesh_node(c->mesh, c->entity);
    if (idx < 0)
        return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s': %s ID %ld is not in the mesh",
                        c->path, line_of(c), d->name, d->type == DT_ELEM ? "element" : "node",
                        c->entity);
    if (c->stamp[idx] == c->block_no)
        return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s': ID %ld appears twice in the block",
                        c->path, line_of(c), d->name, c->entity);
    c->stamp[idx] = c->block_no;
    /* the values of this entity, per layer */
    int per_layer = layered_target(d->target) && !has_zeta && !c->red->three_d && d->ncomp > 1;
    if (per_layer && d->type == DT_ELEM)
        return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s': element data with one value per "
                                      "layer is not supported (give node data, or a block per "
                                      "layer)",
                        c->path, line_of(c), d->name);
    long nvals = per_layer ? d->ncomp : 1;
    for (long k = 0; k < nvals; k++) {
        double x = v[per_layer ? k : 0];
        if (x >= MS_NO_VALUE_THRESHOLD) {
            c->novalue++;
            continue;
        }
        x *= scale;
        if (d->target == MS_Q_FILL_TIME && x < 0)
            return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s', ID %ld: fill time %g is negative",
                            c->path, line_of(c), d->name, c->entity, x);
        if (d->target == MS_Q_FROZEN && !(x >= 0 && x <= 1))
            return ms_error(MS_ERR_INPUT,
                            "%s:%zu: dataset '%s', ID %ld: frozen fraction %g is outside [0, 1]",
                            c->path, line_of(c), d->name, c->entity, x);
        if (d->type == DT_ELEM) {
            for (size_t e = c->mesh->eoff[idx]; e < c->mesh->eoff[idx + 1]; e++) {
                c->nsum[c->mesh->enode[e]] += x;
                c->ncnt[c->mesh->enode[e]]++;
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
        struct slice *s = slice_for(c, t, has_t, lz, lhas, &dup);
        if (!s || dup)
            return slice_error(c, dup, t);
        add_to_station(c, s, (size_t)idx, x);
    }
    return MS_OK;
}

/* Element data of a finished block: node averages into the slices. */
static int flush_element_block(struct ctx *c)
{
    if (c->ds.type != DT_ELEM || !c->ds.target)
        return MS_OK;
    double t = 0, zeta = 0;
    int has_t, has_zeta, rc;
    if ((rc = block_time(c, &t, &has_t, &zeta, &has_zeta)))
        return rc;
    for (size_t i = 0; i < c->mesh->nnodes; i++) {
        if (!c->ncnt[i])
            continue;
        double lz = zeta;
        int lhas = has_zeta;
        if (c->red->three_d && layered_target(c->ds.target)) {
            lz = c->red->zeta[i];
            lhas = 1;
        }
        int dup;
        struct slice *s = slice_for(c, t, has_t, lz, lhas, &dup);
        if (!s || dup)
            return slice_error(c, dup, t);
        add_to_station(c, s, i, c->nsum[i] / c->ncnt[i]);
        c->nsum[i] = 0;
        c->ncnt[i] = 0;
    }
    return MS_OK;
}

/* ---- element events ------------------------------------------------------- */

static int is_text_element(const char *name)
{
    static const char *const t[] = {"DataType", "NumberOfComponents", "NumberOfIndpVariables",
                                    "NumberOfBlocks", "NumberOfDependentVariables", "DeptValues",
                                    "NAME", "Version"};
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++)
        if (!strcmp(name, t[i]))
            return 1;
    return 0;
}

static int on_start(struct ctx *c, const char *name)
{
    if (c->depth == 1 && strcmp(name, "MoldflowXMLDocument") != 0)
        return ms_error(MS_ERR_INPUT, "%s:%zu: root element <%s>, expected <MoldflowXMLDocument>",
                        c->path, line_of(c), name);
    if (!strcmp(name, "Dataset")) {
        if (c->in_dataset)
            return ms_error(MS_ERR_INPUT, "%s:%zu: a Dataset inside the Dataset '%s'", c->path,
                            line_of(c), c->ds.name);
        c->in_dataset = 1;
        memset(&c->ds, 0, sizeof c->ds);
        get_attr(c, "Name", c->ds.name, sizeof c->ds.name);
        char id[64];
        get_attr(c, "ID", id, sizeof id);
        if (parse_long(id, &c->ds.id))
            c->ds.id = -1;
        c->ds.line = line_of(c);
        c->ds.ncomp = 1;
        c->scale_ready = 0;
        c->ds.target = c->inspect ? 0 : target_of(c, c->ds.name) & c->want;
        if (c->ds.target && (c->out->have & c->ds.target))
            return ms_error(MS_ERR_INPUT, "%s:%zu: a second dataset for the quantity of '%s' "
                                          "(ID %ld)",
                            c->path, c->ds.line, c->ds.name, c->ds.id);
        c->vmin = c->tmin = HUGE_VAL;
        c->vmax = c->tmax = -HUGE_VAL;
        c->ds_values = c->ds_novalue = c->ds_entities = 0;
        slices_clear(c);
        return MS_OK;
    }
    if (!strcmp(name, "DeptVar")) {
        get_attr(c, "Unit", c->ds.unit, sizeof c->ds.unit);
        return MS_OK;
    }
    if (!strcmp(name, "IndpVar")) {
        if (c->in_block) {
            if (c->nbv == 4)
                return ms_error(MS_ERR_INPUT, "%s:%zu: more than 4 IndpVar in a block", c->path,
                                line_of(c));
            char val[64];
            get_attr(c, "Name", c->bname[c->nbv], sizeof c->bname[0]);
            get_attr(c, "Unit", c->bunit[c->nbv], sizeof c->bunit[0]);
            get_attr(c, "Value", val, sizeof val);
            int rc = ms_parse_number(val, 0, &c->bval[c->nbv]);
            if (rc)
                return ms_error(MS_ERR_INPUT, "%s:%zu: IndpVar '%s': Value '%s' is %s", c->path,
                                line_of(c), c->bname[c->nbv], val,
                                rc == -2 ? "not finite" : "not a number");
            c->nbv++;
        } else if (c->ds.nindep_seen < 4) {
            get_attr(c, "Name", c->ds.indep[c->ds.nindep_seen], sizeof c->ds.indep[0]);
            get_attr(c, "Unit", c->ds.indep_unit[c->ds.nindep_seen], sizeof c->ds.indep_unit[0]);
            c->ds.nindep_seen++;
        }
        return MS_OK;
    }
    if (!strcmp(name, "Block")) {
        c->in_block = 1;
        c->nbv = 0;
        c->block_line = line_of(c);
        c->block_no++;
        c->ds.nblocks++;
        c->block_values = 0;
        c->btime_ready = 0;
        return MS_OK;
    }
    if (!strcmp(name, "Data")) {
        c->in_data = 1;
        return MS_OK;
    }
    if (c->in_data && has_attr(c, "ID")) {
        char id[64];
        get_attr(c, "ID", id, sizeof id);
        if (parse_long(id, &c->entity))
            return ms_error(MS_ERR_INPUT, "%s:%zu: ID '%s' is not a number", c->path, line_of(c),
                            id);
        c->entity_open = 1;
        c->entity_depth = c->depth;
        c->entity_values = 0;
        return MS_OK;
    }
    return MS_OK;
}

static int on_text_end(struct ctx *c, const char *name, char *text)
{
    trim(text);
    struct dataset *d = &c->ds;
    if (!strcmp(name, "DataType")) {
        if (!strncmp(text, "NDDT", 4))
            d->type = DT_NODE;
        else if (!strncmp(text, "ELDT", 4))
            d->type = DT_ELEM;
        else if (!strncmp(text, "NMDT", 4))
            d->type = DT_NONMESH;
        else
            return ms_error(MS_ERR_INPUT, "%s:%zu: DataType '%s' (expected NDDT, ELDT or NMDT)",
                            c->path, line_of(c), text);
        if (d->target && d->type == DT_NONMESH) {
            note_skipped(c, "non-mesh data");
            d->target = 0;
        }
        if (d->target && !c->inspect && d->type == DT_ELEM && !c->mesh->nelems)
            return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s' is element data (ELDT): the mesh "
                                          "must have elements to average it to nodes",
                            c->path, line_of(c), d->name);
        return MS_OK;
    }
    long v;
    if (!strcmp(name, "NumberOfComponents") || !strcmp(name, "NumberOfIndpVariables")) {
        if (parse_long(text, &v) || v < 0 || v > 512)
            return ms_error(MS_ERR_INPUT, "%s:%zu: %s '%s' is not a count", c->path, line_of(c),
                            name, text);
        if (!strcmp(name, "NumberOfComponents")) {
            if (v < 1)
                return ms_error(MS_ERR_INPUT, "%s:%zu: NumberOfComponents is 0", c->path,
                                line_of(c));
            d->ncomp = v;
        } else
            d->nindep = v;
        return MS_OK;
    }
    if (!strcmp(name, "DeptValues")) {
        if (!c->in_block)
            return ms_error(MS_ERR_INPUT, "%s:%zu: DeptValues outside a Block", c->path,
                            line_of(c));
        if (c->in_data && !c->entity_open)
            return ms_error(MS_ERR_INPUT, "%s:%zu: DeptValues without an entity ID", c->path,
                            line_of(c));
        if (!c->in_data && d->type != DT_NONMESH)
            return ms_error(MS_ERR_INPUT, "%s:%zu: DeptValues outside <Data> in mesh data",
                            c->path, line_of(c));
        c->entity_values++;
        c->block_values++;
        return take_values(c, text);
    }
    return MS_OK;
}

static int on_end(struct ctx *c, const char *name)
{
    if (!strcmp(name, "Block")) {
        if (!c->block_values)
            return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s': block %zu has no DeptValues",
                            c->path, c->block_line, c->ds.name, c->ds.nblocks);
        for (int i = 0; i < c->nbv; i++)
            if (!strcasecmp(c->bname[i], "Time")) {
                c->tmin = fmin(c->tmin, c->bval[i]);
                c->tmax = fmax(c->tmax, c->bval[i]);
            }
        int rc = flush_element_block(c);
        c->in_block = 0;
        return rc;
    }
    if (!strcmp(name, "Data")) {
        c->in_data = 0;
        return MS_OK;
    }
    if (c->entity_open && c->depth == c->entity_depth) {
        c->entity_open = 0;
        if (!c->entity_values)
            return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s': ID %ld has no DeptValues", c->path,
                            line_of(c), c->ds.name, c->entity);
    }
    if (!strcmp(name, "Dataset")) {
        if (c->ds.nblocks == 0)
            return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s' (ID %ld) has no Blocks", c->path,
                            c->ds.line, c->ds.name, c->ds.id);
        if (c->inspect) {
            static const char *const types[] = {"?", "NDDT (node data)", "ELDT (element data)",
                                                "NMDT (non-mesh data)"};
            const struct dataset *d = &c->ds;
            fprintf(c->inspect, "  dataset '%s' ID %ld: %s, unit '%s', %ld component%s", d->name,
                    d->id, types[d->type], d->unit, d->ncomp, d->ncomp == 1 ? "" : "s");
            fprintf(c->inspect, ", independent variables:");
            for (size_t i = 0; i < d->nindep_seen; i++)
                fprintf(c->inspect, " %s%s'%s' [%s]", i ? ", " : "", "", d->indep[i],
                        d->indep_unit[i]);
            if (!d->nindep_seen)
                fprintf(c->inspect, " none (time-independent)");
            fprintf(c->inspect, "\n    %zu blocks", d->nblocks);
            if (c->tmax >= c->tmin)
                fprintf(c->inspect, ", time %g .. %g", c->tmin, c->tmax);
            fprintf(c->inspect, ", %zu entities in the first block, %zu values", c->ds_entities,
                    c->ds_values);
            if (c->vmax >= c->vmin)
                fprintf(c->inspect, " in %g .. %g", c->vmin, c->vmax);
            fprintf(c->inspect, ", %zu \"no value\" (>= 1e29)\n", c->ds_novalue);
        }
        if (!c->inspect && !c->ds.target && !target_of(c, c->ds.name))
            note_skipped(c, NULL);
        c->in_dataset = 0;
        int rc = finish_dataset(c);
        slices_clear(c);
        return rc;
    }
    return MS_OK;
}

static int parse_file(struct ctx *c)
{
    ms_xml_register_cp1252();
    xmlSetGenericErrorFunc(c, on_generic_error);
    c->r = xmlReaderForFile(c->path, NULL, XML_PARSE_NONET | XML_PARSE_HUGE | XML_PARSE_COMPACT);
    if (!c->r)
        return ms_error(MS_ERR_IO, "%s: cannot open", c->path);
    xmlTextReaderSetErrorHandler(c->r, on_xml_error, c);
    int ret, rc = MS_OK, root_seen = 0;
    while (rc == MS_OK && (ret = xmlTextReaderRead(c->r)) == 1) {
        int type = xmlTextReaderNodeType(c->r);
        const char *name = (const char *)xmlTextReaderConstName(c->r);
        if (type == XML_READER_TYPE_ELEMENT) {
            int empty = xmlTextReaderIsEmptyElement(c->r);
            if (c->depth < 32)
                snprintf(c->stack[c->depth], sizeof c->stack[0], "%s", name);
            c->depth++;
            root_seen = 1;
            rc = on_start(c, name);
            c->collecting = is_text_element(name);
            c->ntext = 0;
            if (empty && rc == MS_OK) {
                if (c->collecting) {
                    char nothing[1] = "";
                    rc = on_text_end(c, name, nothing);
                }
                c->collecting = 0;
                if (rc == MS_OK)
                    rc = on_end(c, name);
                c->depth--;
            }
        } else if (type == XML_READER_TYPE_TEXT || type == XML_READER_TYPE_CDATA ||
                   type == XML_READER_TYPE_SIGNIFICANT_WHITESPACE) {
            if (!c->collecting)
                continue; /* stray character data such as the "/>" lines */
            const char *v = (const char *)xmlTextReaderConstValue(c->r);
            size_t n = v ? strlen(v) : 0;
            if (c->ntext + n + 1 > c->captext) {
                size_t cap = (c->ntext + n + 1) * 2;
                char *p = realloc(c->text, cap);
                if (!p)
                    return ms_error(MS_ERR_NOMEM, "%s: out of memory", c->path);
                c->text = p;
                c->captext = cap;
            }
            memcpy(c->text + c->ntext, v, n);
            c->ntext += n;
            c->text[c->ntext] = '\0';
        } else if (type == XML_READER_TYPE_END_ELEMENT) {
            if (c->collecting) {
                if (!c->text) {
                    c->text = calloc(1, 16);
                    c->captext = 16;
                }
                if (!c->text)
                    return ms_error(MS_ERR_NOMEM, "%s: out of memory", c->path);
                c->text[c->ntext] = '\0';
                rc = on_text_end(c, name, c->text);
                c->collecting = 0;
            }
            if (rc == MS_OK)
                rc = on_end(c, name);
            c->depth--;
        }
    }
    if (rc == MS_OK && ret != 0)
        rc = ms_error(MS_ERR_INPUT, "%s", c->errmsg[0] ? c->errmsg : "not well-formed XML");
    if (rc == MS_OK && !root_seen)
        rc = ms_error(MS_ERR_INPUT, "%s: no XML element: not a Moldflow XML file", c->path);
    if (rc == MS_OK && c->depth != 0)
        rc = ms_error(MS_ERR_INPUT, "%s:%zu: the file ends inside <%s>: truncated", c->path,
                      line_of(c), c->stack[c->depth > 0 ? c->depth - 1 : 0]);
    xmlFreeTextReader(c->r);
    c->r = NULL;
    xmlSetGenericErrorFunc(NULL, NULL);
    return rc;
}

int ms_xml_probe(const char *path)
{
    char head[256];
    ms_file_head(path, head, sizeof head);
    return strstr(head, "<?xml") != NULL || strstr(head, "<MoldflowXMLDocument") != NULL;
}

static int mf_probe(const char *path)
{
    return ms_xml_probe(path) || ms_patran_probe(path);
}

static int mf_read(const char *const *paths, size_t n, unsigned want,
                   const struct ms_import_options *opt, struct ms_export *out)
{
    memset(out, 0, sizeof *out);
    const char *mesh_path = NULL;
    for (size_t i = 0; i < n; i++)
        if (!ms_xml_probe(paths[i]) && ms_patran_probe(paths[i])) {
            if (mesh_path)
                return ms_error(MS_ERR_INPUT, "%s: a second mesh (the first is %s)", paths[i],
                                mesh_path);
            mesh_path = paths[i];
        }
    if (!mesh_path)
        return ms_error(MS_ERR_INPUT, "%s: Moldflow XML results carry node IDs only: give the "
                                      "Patran mesh (.pat) too",
                        paths[0]);
    struct ms_mesh mesh;
    int rc = ms_patran_read(mesh_path, &mesh);
    if (rc)
        return rc;
    struct reduction red;
    if ((rc = ms_reduce_mesh(&mesh, opt->band_fraction, &red, mesh_path))) {
        ms_mesh_clear(&mesh);
        return rc;
    }
    struct ctx c;
    memset(&c, 0, sizeof c);
    c.mesh = &mesh;
    c.red = &red;
    c.opt = opt;
    c.want = want;
    c.out = out;
    size_t nent = mesh.nnodes > mesh.nelems ? mesh.nnodes : mesh.nelems;
    c.stamp = calloc(nent ? nent : 1, sizeof *c.stamp);
    c.nsum = calloc(mesh.nnodes, sizeof *c.nsum);
    c.ncnt = calloc(mesh.nnodes, sizeof *c.ncnt);
    if (!c.stamp || !c.nsum || !c.ncnt)
        rc = ms_error(MS_ERR_NOMEM, "out of memory");
    for (size_t i = 0; rc == MS_OK && i < n; i++) {
        if (paths[i] == mesh_path)
            continue;
        if (!ms_xml_probe(paths[i])) {
            rc = ms_error(MS_ERR_INPUT, "%s: neither Moldflow XML nor a Patran mesh", paths[i]);
            break;
        }
        c.path = paths[i];
        c.errmsg[0] = '\0';
        rc = parse_file(&c);
    }
    if (rc == MS_OK)
        snprintf(out->summary, sizeof out->summary,
                 "%s: %zu nodes; %zu in the mid-width band (|y - y_mid| <= %.4g mm, spread %.4g "
                 "mm) -> %zu stations along x%s; %zu values read, %zu without value%s%s",
                 mesh_path, mesh.nnodes, red.used, red.band_m * 1e3, red.spread_m * 1e3, red.nst,
                 red.three_d ? " (3-D mesh: layers from node z)" : " (midplane mesh)", c.values,
                 c.novalue, c.skipped[0] ? "; skipped datasets: " : "", c.skipped);
    slices_clear(&c);
    free(c.slices);
    free(c.text);
    free(c.stamp);
    free(c.nsum);
    free(c.ncnt);
    if (c.r)
        xmlFreeTextReader(c.r);
    ms_reduction_clear(&red);
    ms_mesh_clear(&mesh);
    if (rc)
        ms_export_clear(out);
    return rc;
}

int ms_xml_inspect(const char *path, FILE *out)
{
    struct ms_mesh none;
    memset(&none, 0, sizeof none);
    struct reduction red;
    memset(&red, 0, sizeof red);
    struct ms_import_options opt;
    memset(&opt, 0, sizeof opt);
    struct ms_export ex;
    memset(&ex, 0, sizeof ex);
    struct ctx c;
    memset(&c, 0, sizeof c);
    c.mesh = &none;
    c.red = &red;
    c.opt = &opt;
    c.out = &ex;
    c.path = path;
    c.inspect = out;
    fprintf(out, "%s: Moldflow XML results\n", path);
    int rc = parse_file(&c);
    slices_clear(&c);
    free(c.slices);
    free(c.text);
    return rc;
}

const struct ms_importer ms_importer_moldflow = {
    .name = "moldflow",
    .probe = mf_probe,
    .read = mf_read,
};
