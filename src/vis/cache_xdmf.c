/* moldseg — the XDMF sidecar of an HDF5 field cache (moldseg convert
 * --xdmf; include/moldseg/vis.h, docs/formats.md "XDMF sidecar of the
 * cache"). The cache's layout is docs/formats.md "HDF5 cache": per quantity a group
 * with `time` [frames], `x` [stations], `zeta` [layers] (layered ones) and
 * per-frame datasets [frames][stations]([layers]); the sidecar references
 * them, one HyperSlab a frame, and copies nothing. */
#include "moldseg/vis.h"

#include "common/h5attr.h"

#include "moldseg/error.h"
#include "moldseg/import.h"
#include "moldseg/output.h"
#include "ms_config.h"
#include "vis/xdmf.h"

#include <hdf5.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>

/* A quantity's group: its arrays (dataset name, array name in ParaView). */
struct group_spec {
    unsigned q;
    int layered;
    const char *dset[2], *array[2];
};

static const struct group_spec groups[] = {
    {MS_Q_VELOCITY, 1, {"u", "w"}, {"u", "w"}},
    {MS_Q_FROZEN, 0, {"fraction", NULL}, {"frozen_fraction", NULL}},
    {MS_Q_SHEAR_RATE, 1, {"value", NULL}, {"shear_rate", NULL}},
    {MS_Q_VISCOSITY, 1, {"value", NULL}, {"viscosity", NULL}},
    {MS_Q_TEMPERATURE, 1, {"value", NULL}, {"temperature", NULL}},
};

/* The frame times of a group (nf values, malloc'd into *t). */
static int read_times(hid_t file, const char *path, hsize_t nf, double **t)
{
    *t = malloc((nf ? nf : 1) * sizeof **t);
    if (!*t)
        return -1;
    hid_t d = H5Dopen2(file, path, H5P_DEFAULT);
    int bad = d < 0 || (nf && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, *t) < 0);
    if (d >= 0)
        H5Dclose(d);
    return bad ? -1 : 0;
}

/* One Temporal collection for group g. */
static int write_group(FILE *fp, hid_t file, const char *ref, const struct group_spec *g,
                       const char *cache)
{
    const char *name = ms_quantity_name(g->q);
    char p_time[64], p_x[64], p_zeta[64], p_valid[64], p_val[2][64];
    snprintf(p_time, sizeof p_time, "/%s/time", name);
    snprintf(p_x, sizeof p_x, "/%s/x", name);
    snprintf(p_zeta, sizeof p_zeta, "/%s/zeta", name);
    snprintf(p_valid, sizeof p_valid, "/%s/valid", name);
    hsize_t dt[3], dx[3], dz[3] = {1, 0, 0}, dv[3], dm[3];
    int has[2] = {0, 0};
    if (ms_xdmf_h5_shape(file, p_time, dt) != 1 || ms_xdmf_h5_shape(file, p_x, dx) != 1 ||
        (g->layered && ms_xdmf_h5_shape(file, p_zeta, dz) != 1))
        return ms_error(MS_ERR_INPUT, "%s: group /%s lacks its time, x or zeta", cache, name);
    hsize_t nf = dt[0], ns = dx[0], nl = g->layered ? dz[0] : 1;
    int rank = g->layered ? 3 : 2;
    for (int a = 0; a < 2 && g->dset[a]; a++) {
        snprintf(p_val[a], sizeof p_val[a], "/%s/%s", name, g->dset[a]);
        int r = ms_xdmf_h5_shape(file, p_val[a], dv);
        if (r < 0 && a > 0)
            continue; /* w is optional */
        if (r != rank || dv[0] != nf || dv[1] != ns || (g->layered && dv[2] != nl))
            return ms_error(MS_ERR_INPUT, "%s: %s is not [%llu][%llu]%s as the cache's grid "
                            "says", cache, p_val[a], (unsigned long long)nf,
                            (unsigned long long)ns, g->layered ? "[layers]" : "");
        has[a] = 1;
    }
    int has_valid = ms_xdmf_h5_shape(file, p_valid, dm) == 2 && dm[0] == nf && dm[1] == ns;
    double *t = NULL;
    if (read_times(file, p_time, nf, &t)) {
        free(t);
        return ms_error(MS_ERR_INPUT, "%s: cannot read %s", cache, p_time);
    }
    fprintf(fp, "    <Grid Name=\"%s\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
            name);
    char outer[64];
    snprintf(outer, sizeof outer, "%llu %llu", (unsigned long long)ns, (unsigned long long)nl);
    int bad = 0;
    for (hsize_t k = 0; !bad && k < nf; k++) {
        fprintf(fp, "      <Grid Name=\"%s %llu\" GridType=\"Uniform\">\n", name,
                (unsigned long long)k);
        fprintf(fp, "        <Time Value=\"%.17g\"/>\n", t[k]);
        fprintf(fp, "        <Topology TopologyType=\"2DRectMesh\" Dimensions=\"%s\"/>\n", outer);
        fputs("        <Geometry GeometryType=\"VXVY\">\n", fp);
        if (g->layered)
            bad |= ms_xdmf_h5_item(fp, 10, file, ref, p_zeta);
        else /* the stations' line at zeta = 0 */
            fputs("          <DataItem Dimensions=\"1\" NumberType=\"Float\" Precision=\"8\" "
                  "Format=\"XML\">0</DataItem>\n", fp);
        bad |= ms_xdmf_h5_item(fp, 10, file, ref, p_x);
        fputs("        </Geometry>\n", fp);
        hsize_t start[3] = {k, 0, 0}, count[3] = {1, ns, nl};
        for (int a = 0; a < 2; a++) {
            if (!has[a])
                continue;
            fprintf(fp, "        <Attribute Name=\"%s\" AttributeType=\"Scalar\" "
                        "Center=\"Node\">\n", g->array[a]);
            bad |= ms_xdmf_h5_slab(fp, 10, file, ref, p_val[a], rank, start, count, outer);
            fputs("        </Attribute>\n", fp);
        }
        if (has_valid && !g->layered) { /* a value a station: on the stations' line */
            fputs("        <Attribute Name=\"valid\" AttributeType=\"Scalar\" "
                  "Center=\"Node\">\n", fp);
            bad |= ms_xdmf_h5_slab(fp, 10, file, ref, p_valid, 2, start, count, outer);
            fputs("        </Attribute>\n", fp);
        }
        fputs("      </Grid>\n", fp);
    }
    fputs("    </Grid>\n", fp);
    free(t);
    if (bad)
        return ms_error(MS_ERR_INPUT, "%s: group /%s has a dataset XDMF cannot describe", cache,
                        name);
    return MS_OK;
}

int ms_vis_cache_xdmf(const char *cache, const char *xmf_path)
{
    char xmf[PATH_MAX], h5[PATH_MAX], ref[PATH_MAX];
    const char *inputs[1] = {cache};
    int rc = ms_output_check("--xdmf", xmf_path, inputs, 1, xmf, sizeof xmf);
    if (!rc && strcmp(xmf, "-") == 0)
        rc = ms_error(MS_ERR_INPUT, "--xdmf -: the sidecar names the cache's folder; give a "
                      "file");
    if (rc)
        return rc;
    /* a cache written in this set of outputs (convert -o --xdmf) is read
     * from its temporary file, and named by the path it will have */
    const char *pending = ms_output_pending(cache);
    if (pending) {
        char dir[PATH_MAX], real[PATH_MAX];
        const char *slash = strrchr(cache, '/');
        snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - cache) : 1,
                 slash ? (slash == cache ? "/" : cache) : ".");
        if (!realpath(dir, real) ||
            (size_t)snprintf(h5, sizeof h5, "%s/%s", real, slash ? slash + 1 : cache) >=
                sizeof h5)
            return ms_error(MS_ERR_INPUT, "%s: cannot resolve the cache's folder", cache);
    } else if (!realpath(cache, h5)) {
        return ms_error(MS_ERR_INPUT, "%s: cannot open the cache", cache);
    }
    const char *read_path = pending ? pending : cache;
    /* a complete moldseg cache, as a run would read it (the hdf5 importer
     * checks format, completeness and the grids) */
    struct ms_export *ex = ms_export_new();
    if (!ex)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    rc = ms_import_files("hdf5", &read_path, 1, MS_Q_VELOCITY, NULL, ex);
    ms_export_free(ex);
    if (rc)
        return rc;
    if ((rc = ms_xdmf_h5_ref(xmf, h5, ref, sizeof ref)))
        return rc;
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t file = H5Fopen(read_path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0)
        return ms_h5_open_error(h5, "the cache");
    char *xml = NULL;
    size_t len = 0;
    FILE *fp = open_memstream(&xml, &len);
    if (!fp) {
        H5Fclose(file);
        return ms_error(MS_ERR_NOMEM, "out of memory");
    }
    ms_xdmf_begin(fp);
    ms_xdmf_info(fp, 4, "moldseg", "the field cache on its (zeta, x) stations over time, "
                                   "written by moldseg " MS_VERSION);
    ms_xdmf_info(fp, 4, "axes",
                 "X: zeta = 2z/H, the normalized thickness (-1..1, dimensionless); Y: x along "
                 "the flow (m); one grid a frame, the frozen fraction on the line zeta = 0");
    ms_xdmf_info(fp, 4, "units",
                 "u, w: m/s; frozen_fraction: frozen share of the thickness, both walls (0..1); "
                 "shear_rate: 1/s; viscosity: Pa s; temperature: K; valid: 1 where the station "
                 "has a value in that frame");
    for (size_t i = 0; !rc && i < sizeof groups / sizeof groups[0]; i++) {
        char path[64];
        snprintf(path, sizeof path, "/%s", ms_quantity_name(groups[i].q));
        if (H5Lexists(file, path, H5P_DEFAULT) > 0)
            rc = write_group(fp, file, ref, &groups[i], cache);
    }
    ms_xdmf_end(fp);
    int bad = fclose(fp) != 0;
    H5Fclose(file);
    if (!rc && bad)
        rc = ms_error(MS_ERR_NOMEM, "out of memory");
    if (!rc)
        rc = ms_output_write("output", xmf, xml, len);
    free(xml);
    return rc;
}
