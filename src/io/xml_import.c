/* moldseg — Moldflow XML results ("Export result as XML") with the Patran
 * mesh for node coordinates (docs/formats.md): the importer.
 *
 * The files are streamed (xml_reader.c); this file gives the meaning of
 * the document's elements (Dataset, DataType, IndpVar, Block, the entities'
 * DeptValues) and hands the values to the accumulation (xml_dataset.c),
 * which reduces the nodes to the 2.5-D stations while the values stream in:
 * the mesh's flow axis is x (0 at the smallest x), only nodes in a
 * mid-width band of y are used, nodes at the same x are averaged. Values
 * >= 1e29 are "no value".
 */
#include "io/xml_private.h"
#include "io/export_data.h"

#include "common/fileio.h"
#include "common/table.h"
#include "io/patran.h"
#include "moldseg/error.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static int parse_long(const char *s, long *v)
{
    double d;
    if (ms_parse_number(s, 0, &d) != 0 || d != floor(d) || fabs(d) > 1e15)
        return -1;
    *v = (long)d;
    return 0;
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

static int start_dataset(struct xml_ctx *c)
{
    const char *path = c->rd.path;
    struct xml_dataset *d = &c->ds;
    if (c->in_dataset)
        return ms_error(MS_ERR_INPUT, "%s:%zu: a Dataset inside the Dataset '%s'", path,
                        ms_xml_line(&c->rd), d->name);
    c->in_dataset = 1;
    memset(d, 0, sizeof *d);
    ms_xml_attr(&c->rd, "Name", d->name, sizeof d->name);
    char id[64];
    ms_xml_attr(&c->rd, "ID", id, sizeof id);
    if (parse_long(id, &d->id))
        d->id = -1;
    d->line = ms_xml_line(&c->rd);
    d->ncomp = 1;
    c->acc.scale_ready = 0;
    d->target = c->insp.out ? 0 : ms_xml_target_of(c, d->name, d->id) & c->want;
    if (d->target && (c->out->have & d->target)) {
        if (d->id == c->read_id[ms_quantity_slot(d->target)] || d->id < 0)
            return ms_error(MS_ERR_INPUT, "%s:%zu: a second dataset for the quantity of '%s' "
                                          "(ID %ld)",
                            path, d->line, d->name, d->id);
        /* another result for the same quantity (5620 after 1491): the first
         * one read is kept */
        ms_xml_note_skipped(c, "the quantity was read from an earlier dataset");
        d->target = 0;
    }
    c->insp.vmin = c->insp.tmin = HUGE_VAL;
    c->insp.vmax = c->insp.tmax = -HUGE_VAL;
    c->insp.values = c->insp.novalue = c->insp.entities = 0;
    c->insp.last_t = NAN;
    ms_xml_slices_clear(&c->acc);
    return MS_OK;
}

static int on_indpvar(struct xml_ctx *c)
{
    struct xml_block *b = &c->blk;
    struct xml_dataset *d = &c->ds;
    if (b->open) {
        if (b->n == 4)
            return ms_error(MS_ERR_INPUT, "%s:%zu: more than 4 IndpVar in a block", c->rd.path,
                            ms_xml_line(&c->rd));
        char val[64];
        ms_xml_attr(&c->rd, "Name", b->name[b->n], sizeof b->name[0]);
        ms_xml_attr(&c->rd, "Unit", b->unit[b->n], sizeof b->unit[0]);
        ms_xml_attr(&c->rd, "Value", val, sizeof val);
        int rc = ms_parse_number(val, 0, &b->val[b->n]);
        if (rc)
            return ms_error(MS_ERR_INPUT, "%s:%zu: IndpVar '%s': Value '%s' is %s", c->rd.path,
                            ms_xml_line(&c->rd), b->name[b->n], val,
                            rc == -2 ? "not finite" : "not a number");
        b->n++;
    } else if (d->nindep_seen < 4) {
        ms_xml_attr(&c->rd, "Name", d->indep[d->nindep_seen], sizeof d->indep[0]);
        ms_xml_attr(&c->rd, "Unit", d->indep_unit[d->nindep_seen], sizeof d->indep_unit[0]);
        d->nindep_seen++;
    }
    return MS_OK;
}

static int on_start(void *arg, const char *name)
{
    struct xml_ctx *c = arg;
    struct xml_block *b = &c->blk;
    if (c->rd.depth == 1 && strcmp(name, "MoldflowXMLDocument") != 0)
        return ms_error(MS_ERR_INPUT, "%s:%zu: root element <%s>, expected <MoldflowXMLDocument>",
                        c->rd.path, ms_xml_line(&c->rd), name);
    if (!strcmp(name, "Dataset"))
        return start_dataset(c);
    if (!strcmp(name, "DeptVar")) {
        ms_xml_attr(&c->rd, "Unit", c->ds.unit, sizeof c->ds.unit);
        int rc = c->in_dataset ? ms_xml_check_unit(c) : MS_OK;
        if (rc && c->insp.out) { /* listed; inspect goes on */
            ms_problem_from_error(c->insp.problems);
            rc = MS_OK;
        }
        return rc;
    }
    if (!strcmp(name, "IndpVar"))
        return on_indpvar(c);
    if (!strcmp(name, "Block")) {
        b->open = 1;
        b->n = 0;
        b->line = ms_xml_line(&c->rd);
        b->no++;
        c->ds.nblocks++;
        b->values = 0;
        b->time_ready = 0;
        return MS_OK;
    }
    if (!strcmp(name, "Data")) {
        b->in_data = 1;
        return MS_OK;
    }
    if (b->in_data && ms_xml_has_attr(&c->rd, "ID")) {
        char id[64];
        ms_xml_attr(&c->rd, "ID", id, sizeof id);
        if (parse_long(id, &b->entity))
            return ms_error(MS_ERR_INPUT, "%s:%zu: ID '%s' is not a number", c->rd.path,
                            ms_xml_line(&c->rd), id);
        b->entity_open = 1;
        b->entity_depth = c->rd.depth;
        b->entity_values = 0;
        return MS_OK;
    }
    return MS_OK;
}

static int on_text(void *arg, const char *name, char *text)
{
    struct xml_ctx *c = arg;
    const char *path = c->rd.path;
    ms_xml_trim(text);
    struct xml_dataset *d = &c->ds;
    if (!strcmp(name, "DataType")) {
        if (!strncmp(text, "NDDT", 4))
            d->type = DT_NODE;
        else if (!strncmp(text, "ELDT", 4))
            d->type = DT_ELEM;
        else if (!strncmp(text, "NMDT", 4))
            d->type = DT_NONMESH;
        else
            return ms_error(MS_ERR_INPUT, "%s:%zu: DataType '%s' (expected NDDT, ELDT or NMDT)",
                            path, ms_xml_line(&c->rd), text);
        if (d->target && d->type == DT_NONMESH) {
            ms_xml_note_skipped(c, "non-mesh data");
            d->target = 0;
        }
        if (d->target && !c->insp.out && d->type == DT_ELEM && !c->mesh->nelems)
            return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s' is element data (ELDT): the mesh "
                                          "must have elements to average it to nodes",
                            path, ms_xml_line(&c->rd), d->name);
        return MS_OK;
    }
    long v;
    if (!strcmp(name, "NumberOfComponents") || !strcmp(name, "NumberOfIndpVariables")) {
        if (parse_long(text, &v) || v < 0 || v > 512)
            return ms_error(MS_ERR_INPUT, "%s:%zu: %s '%s' is not a count", path,
                            ms_xml_line(&c->rd), name, text);
        if (!strcmp(name, "NumberOfComponents")) {
            if (v < 1)
                return ms_error(MS_ERR_INPUT, "%s:%zu: NumberOfComponents is 0", path,
                                ms_xml_line(&c->rd));
            d->ncomp = v;
        } else
            d->nindep = v;
        return MS_OK;
    }
    if (!strcmp(name, "DeptValues")) {
        struct xml_block *b = &c->blk;
        if (!b->open)
            return ms_error(MS_ERR_INPUT, "%s:%zu: DeptValues outside a Block", path,
                            ms_xml_line(&c->rd));
        if (b->in_data && !b->entity_open)
            return ms_error(MS_ERR_INPUT, "%s:%zu: DeptValues without an entity ID", path,
                            ms_xml_line(&c->rd));
        if (!b->in_data && d->type != DT_NONMESH)
            return ms_error(MS_ERR_INPUT, "%s:%zu: DeptValues outside <Data> in mesh data", path,
                            ms_xml_line(&c->rd));
        b->entity_values++;
        b->values++;
        return ms_xml_take_values(c, text);
    }
    return MS_OK;
}

static int on_end(void *arg, const char *name)
{
    struct xml_ctx *c = arg;
    struct xml_block *b = &c->blk;
    if (!strcmp(name, "Block")) {
        if (!b->values)
            return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s': block %zu has no DeptValues",
                            c->rd.path, b->line, c->ds.name, c->ds.nblocks);
        if (c->insp.out)
            ms_xml_inspect_block(c);
        int rc = ms_xml_flush_element_block(c);
        b->open = 0;
        return rc;
    }
    if (!strcmp(name, "Data")) {
        b->in_data = 0;
        return MS_OK;
    }
    if (b->entity_open && c->rd.depth == b->entity_depth) {
        b->entity_open = 0;
        if (!b->entity_values)
            return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s': ID %ld has no DeptValues",
                            c->rd.path, ms_xml_line(&c->rd), c->ds.name, b->entity);
    }
    if (!strcmp(name, "Dataset")) {
        if (c->ds.nblocks == 0)
            return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s' (ID %ld) has no Blocks",
                            c->rd.path, c->ds.line, c->ds.name, c->ds.id);
        if (c->insp.out)
            ms_xml_inspect_dataset(c);
        if (!c->insp.out && !c->ds.target && !ms_xml_target_of(c, c->ds.name, c->ds.id))
            ms_xml_note_skipped(c, NULL);
        c->in_dataset = 0;
        int rc = ms_xml_finish_dataset(c);
        ms_xml_slices_clear(&c->acc);
        return rc;
    }
    return MS_OK;
}

static const struct xml_events moldflow_events = {
    .is_text = is_text_element,
    .start = on_start,
    .text = on_text,
    .end = on_end,
};

int ms_xml_parse(struct xml_ctx *c, const char *path)
{
    return ms_xml_read(&c->rd, path, &moldflow_events, c);
}

/* ---- the importer ----------------------------------------------------------- */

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

/* Read the results files into `out` with the mesh reduced by `red`. */
static int read_results(const char *const *paths, size_t n, const char *mesh_path,
                        const struct ms_mesh *mesh, const struct reduction *red, unsigned want,
                        const struct ms_import_options *opt, struct ms_export *out)
{
    struct xml_ctx c;
    memset(&c, 0, sizeof c);
    c.mesh = mesh;
    c.red = red;
    c.opt = opt;
    c.want = want;
    c.out = out;
    int rc = ms_xml_accum_init(&c.acc, mesh);
    for (size_t i = 0; rc == MS_OK && i < n; i++) {
        if (paths[i] == mesh_path)
            continue;
        if (!ms_xml_probe(paths[i])) {
            rc = ms_error(MS_ERR_INPUT, "%s: neither Moldflow XML nor a Patran mesh", paths[i]);
            break;
        }
        rc = ms_xml_parse(&c, paths[i]);
    }
    if (rc == MS_OK)
        snprintf(out->summary, sizeof out->summary,
                 "%s: %zu nodes; %zu in the mid-width band (|y - y_mid| <= %.4g mm, spread %.4g "
                 "mm) -> %zu stations along x%s; %zu values read, %zu without value%s%s",
                 mesh_path, mesh->nnodes, red->used, red->band_m * 1e3, red->spread_m * 1e3,
                 red->nst, red->three_d ? " (3-D mesh: layers from node z)" : " (midplane mesh)",
                 c.acc.values, c.acc.novalue, c.acc.skipped[0] ? "; skipped datasets: " : "",
                 c.acc.skipped);
    ms_xml_accum_clear(&c.acc);
    ms_xml_reader_clear(&c.rd);
    return rc;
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
    rc = ms_reduce_mesh(&mesh, opt->band_fraction, &red, mesh_path);
    if (rc == MS_OK)
        rc = read_results(paths, n, mesh_path, &mesh, &red, want, opt, out);
    ms_reduction_clear(&red);
    ms_mesh_clear(&mesh);
    if (rc)
        ms_export_clear(out);
    return rc;
}

const struct ms_importer ms_importer_moldflow = {
    .name = "moldflow",
    .probe = mf_probe,
    .read = mf_read,
};
