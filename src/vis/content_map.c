/* moldseg — the content map file (moldseg run --content-map; include/
 * moldseg/vis.h, docs/outputs.md "Content map"): the (x, zeta) filler
 * content of a run's end (ms_report_content_map) in an HDF5 file, and its
 * XDMF sidecar, each written whole or not at all. */
#include "moldseg/vis.h"

#include "common/h5attr.h"
#include "moldseg/error.h"
#include "moldseg/output.h"
#include "ms_config.h"
#include "vis/xdmf.h"

#include <hdf5.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define OPT "--content-map"

/* Both targets checked and resolved into h5 and xmf (PATH_MAX each). */
static int check_targets(const char *h5_path, const char *const *inputs, size_t n, char *h5,
                         char *xmf)
{
    char side[PATH_MAX];
    int rc = ms_output_check(OPT, h5_path, inputs, n, h5, PATH_MAX);
    if (!rc && strcmp(h5, "-") == 0)
        rc = ms_error(MS_ERR_INPUT, OPT " -: the content map cannot go to standard output; "
                      "give a file");
    if (!rc)
        rc = ms_vis_sidecar_path(h5_path, side, sizeof side);
    if (!rc)
        rc = ms_output_check(OPT " (its XDMF sidecar)", side, inputs, n, xmf, PATH_MAX);
    if (!rc && strcmp(h5, xmf) == 0)
        rc = ms_error(MS_ERR_INPUT, OPT " %s: is its own XDMF sidecar's name", h5_path);
    return rc;
}

int ms_vis_content_map_check(const char *h5_path, const char *const *inputs, size_t n)
{
    char h5[PATH_MAX], xmf[PATH_MAX];
    return check_targets(h5_path, inputs, n, h5, xmf);
}

static int write_h5(const struct ms_content_map *m, hid_t file)
{
    hsize_t d1x[1] = {m->nx}, d1l[1] = {m->nl}, d2[2] = {m->nx, m->nl};
    unsigned long long seeds = m->seeds, seed = m->seed;
    int bad = ms_h5_put_dataset(file, "x_m", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, 1, d1x, d1x,
                                m->x_m, "m") ||
              ms_h5_put_dataset(file, "zeta", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, 1, d1l, d1l,
                                m->zeta, "1") ||
              ms_h5_put_dataset(file, "wt_percent", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, 2, d2, d2,
                                m->wt_percent, "wt%") ||
              ms_h5_put_dataset(file, "particles", H5T_NATIVE_ULLONG, H5T_STD_U64LE, 2, d2, d2,
                                m->particles, NULL) ||
              ms_h5_put_string_attr(file, "format", "moldseg-content-map") ||
              ms_h5_put_string_attr(file, "moldseg_version", MS_VERSION) ||
              ms_h5_put_scalar_attr(file, "nominal_wt_percent", H5T_IEEE_F64LE,
                                    H5T_NATIVE_DOUBLE, &m->nominal_wt_percent) ||
              ms_h5_put_scalar_attr(file, "time_s", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                                    &m->time_s) ||
              ms_h5_put_scalar_attr(file, "front_x_m", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                                    &m->front_x_m) ||
              ms_h5_put_scalar_attr(file, "seed", H5T_STD_U64LE, H5T_NATIVE_ULLONG, &seed) ||
              ms_h5_put_scalar_attr(file, "seeds", H5T_STD_U64LE, H5T_NATIVE_ULLONG, &seeds);
    return bad ? -1 : 0;
}

/* The sidecar: one 2-D rectilinear grid on the (zeta, x) nodes (ParaView's
 * X axis zeta, Y axis x, as the cache's sidecar), the values at the nodes. */
static int write_xdmf(FILE *fp, hid_t file, const char *ref, const struct ms_content_map *m)
{
    char dims[64];
    snprintf(dims, sizeof dims, "%zu %zu", m->nx, m->nl);
    ms_xdmf_begin(fp);
    ms_xdmf_info(fp, 4, "moldseg", "filler content over (x, zeta) at the end of a run, written "
                                   "by moldseg " MS_VERSION);
    ms_xdmf_info(fp, 4, "units", "X axis: zeta = 2z/H (-1..1); Y axis: x in m along the flow; "
                                 "wt_percent: wt%, NaN where the melt has not filled the cell; "
                                 "particles: bead centres in the cell (summed over seeds)");
    fputs("    <Grid Name=\"content map\" GridType=\"Uniform\">\n", fp);
    fprintf(fp, "      <Topology TopologyType=\"2DRectMesh\" Dimensions=\"%s\"/>\n", dims);
    fputs("      <Geometry GeometryType=\"VXVY\">\n", fp);
    int bad = ms_xdmf_h5_item(fp, 8, file, ref, "/zeta");
    bad |= ms_xdmf_h5_item(fp, 8, file, ref, "/x_m");
    fputs("      </Geometry>\n", fp);
    static const char *const attr[] = {"wt_percent", "particles"};
    for (int a = 0; a < 2; a++) {
        char path[32];
        snprintf(path, sizeof path, "/%s", attr[a]);
        fprintf(fp, "      <Attribute Name=\"%s\" AttributeType=\"Scalar\" Center=\"Node\">\n",
                attr[a]);
        bad |= ms_xdmf_h5_item(fp, 8, file, ref, path);
        fputs("      </Attribute>\n", fp);
    }
    fputs("    </Grid>\n", fp);
    ms_xdmf_end(fp);
    return bad ? -1 : 0;
}

int ms_vis_content_map_write(const struct ms_content_map *m, const char *h5_path)
{
    char h5[PATH_MAX], xmf[PATH_MAX], ref[PATH_MAX];
    int rc = check_targets(h5_path, NULL, 0, h5, xmf);
    if (!rc)
        rc = ms_xdmf_h5_ref(xmf, h5, ref, sizeof ref);
    ms_output *out = NULL;
    if (rc || (rc = ms_output_begin(OPT, h5, &out)))
        return rc;
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t file = ms_h5_create(ms_output_tmp_path(out));
    char *xml = NULL;
    size_t len = 0;
    FILE *mem = file >= 0 ? open_memstream(&xml, &len) : NULL;
    int bad = !mem || write_h5(m, file) || H5Fflush(file, H5F_SCOPE_LOCAL) < 0 ||
              write_xdmf(mem, file, ref, m);
    if (mem && fclose(mem) != 0)
        bad = 1;
    rc = ms_h5_close_written(file, bad, OPT, h5);
    if (rc) {
        ms_output_abort(out);
        free(xml);
        return rc;
    }
    /* the two together: no content map without its sidecar */
    ms_output_set_begin();
    rc = ms_output_commit(out);
    if (!rc)
        rc = ms_output_write(OPT " (its XDMF sidecar)", xmf, xml, len);
    rc = ms_output_set_end(rc);
    free(xml);
    return rc;
}
