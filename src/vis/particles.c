/* moldseg — the particles file (moldseg run --particles; include/moldseg/
 * vis.h, docs/formats.md "Particles file"): bead states over time in one
 * HDF5 file, every frame's beads appended to datasets that hold all
 * frames, and its XDMF sidecar. Written into temporary files in the
 * targets' folders and renamed over the targets when the run has ended
 * well; removed otherwise. */
#include "moldseg/vis.h"

#include "common/clock.h"
#include "common/h5attr.h"
#include "moldseg/error.h"
#include "moldseg/output.h"
#include "ms_config.h"
#include "vis/xdmf.h"

#include <hdf5.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define CHUNK_ROWS 4096 /* beads per chunk of the per-bead datasets */
#define FORMAT_NAME "moldseg-particles"
#define FORMAT_VERSION 1
#define STATE_MEANING "0 gate (in the film gate), 1 melt (moving with the melt in the cavity), " \
                      "2 frozen (captured by the frozen layer)"

enum { D_POINTS, D_DIAMETER, D_STATE, D_CAPTURE, D_ID, N_DSETS };
static const char *const dset_name[N_DSETS] = {"points", "diameter", "state", "capture_time",
                                                "id"};

struct ms_vis_particles {
    char h5[PATH_MAX], xmf[PATH_MAX];           /* the targets (resolved) */
    ms_output *out;                             /* the HDF5 file while it is written */
    char ref[PATH_MAX];                         /* how the sidecar names the HDF5 file */
    hid_t file, d[N_DSETS];
    hsize_t rows;                               /* beads in all frames so far */
    size_t frames, cap_frames;
    double *t;                                  /* frame times, s */
    uint64_t *offset, *count;                   /* first row and beads of each frame */
    void *buf;                                  /* a frame's values, one array at a time */
    size_t cap_buf;
    unsigned long seed;
    size_t seeds;
    double write_s;                             /* wall seconds in frame writes */
};

int ms_vis_sidecar_path(const char *h5_path, char *out, size_t n)
{
    size_t len = strlen(h5_path);
    static const char *const ext[] = {".h5", ".hdf5", ".hdf"};
    for (size_t k = 0; k < sizeof ext / sizeof ext[0]; k++) {
        size_t e = strlen(ext[k]);
        const char *slash = strrchr(h5_path, '/');
        size_t base = slash ? (size_t)(slash + 1 - h5_path) : 0;
        if (len > base + e && strcmp(h5_path + len - e, ext[k]) == 0) {
            len -= e;
            break;
        }
    }
    int k = snprintf(out, n, "%.*s.xmf", (int)len, h5_path);
    if (k < 0 || (size_t)k >= n)
        return ms_error(MS_ERR_INPUT, "%s: path too long", h5_path);
    return MS_OK;
}

/* Both targets checked and resolved into h5 and xmf (PATH_MAX each). */
static int check_targets(const char *h5_path, const char *const *inputs, size_t n, char *h5,
                         char *xmf)
{
    char side[PATH_MAX];
    int rc = ms_output_check("--particles", h5_path, inputs, n, h5, PATH_MAX);
    if (!rc && strcmp(h5, "-") == 0)
        rc = ms_error(MS_ERR_INPUT, "--particles -: the particles file cannot go to standard "
                      "output; give a file");
    if (!rc)
        rc = ms_vis_sidecar_path(h5_path, side, sizeof side);
    if (!rc)
        rc = ms_output_check("--particles (its XDMF sidecar)", side, inputs, n, xmf, PATH_MAX);
    if (!rc && strcmp(h5, xmf) == 0)
        rc = ms_error(MS_ERR_INPUT, "--particles %s: is its own XDMF sidecar's name", h5_path);
    return rc;
}

int ms_vis_particles_check(const char *h5_path, const char *const *inputs, size_t n)
{
    char h5[PATH_MAX], xmf[PATH_MAX];
    return check_targets(h5_path, inputs, n, h5, xmf);
}

/* An extendible dataset of `cols` values a row (1: a vector), no rows yet. */
static hid_t new_rows(hid_t file, const char *name, hid_t type, hsize_t cols, const char *units)
{
    int rank = cols > 1 ? 2 : 1;
    hsize_t dims[2] = {0, cols}, max[2] = {H5S_UNLIMITED, cols}, chunk[2] = {CHUNK_ROWS, cols};
    hid_t space = H5Screate_simple(rank, dims, max);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_obj_track_times(dcpl, 0);
    H5Pset_chunk(dcpl, rank, chunk);
    H5Pset_fletcher32(dcpl);
    hid_t d = H5Dcreate2(file, name, type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    H5Pclose(dcpl);
    H5Sclose(space);
    if (d >= 0 && units && ms_h5_put_string_attr(d, "units", units)) {
        H5Dclose(d);
        return -1;
    }
    return d;
}

static void discard(ms_vis_particles *w)
{
    for (int k = 0; k < N_DSETS; k++)
        if (w->d[k] >= 0)
            H5Dclose(w->d[k]);
    if (w->file >= 0) /* a file given up (a failed close noted: h5attr.h) */
        ms_h5_close_written(w->file, 0, NULL, NULL);
    ms_output_abort(w->out);
    free(w->t);
    free(w->offset);
    free(w->count);
    free(w->buf);
    free(w);
}

int ms_vis_particles_open(const char *h5_path, unsigned long seed, size_t seeds,
                          ms_vis_particles **out)
{
    *out = NULL;
    ms_vis_particles *w = calloc(1, sizeof *w);
    if (!w)
        return ms_error(MS_ERR_NOMEM, "--particles: out of memory");
    w->file = -1;
    for (int k = 0; k < N_DSETS; k++)
        w->d[k] = -1;
    w->seed = seed;
    w->seeds = seeds;
    int rc = check_targets(h5_path, NULL, 0, w->h5, w->xmf);
    if (!rc)
        rc = ms_xdmf_h5_ref(w->xmf, w->h5, w->ref, sizeof w->ref);
    if (rc) {
        discard(w);
        return rc;
    }
    if ((rc = ms_output_begin("--particles", w->h5, &w->out))) {
        discard(w);
        return rc;
    }
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    w->file = ms_h5_create(ms_output_tmp_path(w->out));
    if (w->file < 0) {
        rc = ms_error(MS_ERR_IO, "--particles %s: cannot create the HDF5 file", w->h5);
        discard(w);
        return rc;
    }
    w->d[D_POINTS] = new_rows(w->file, "points", H5T_IEEE_F64LE, 3, "m");
    w->d[D_DIAMETER] = new_rows(w->file, "diameter", H5T_IEEE_F64LE, 1, "m");
    w->d[D_STATE] = new_rows(w->file, "state", H5T_STD_U8LE, 1, NULL);
    w->d[D_CAPTURE] = new_rows(w->file, "capture_time", H5T_IEEE_F64LE, 1, "s");
    w->d[D_ID] = new_rows(w->file, "id", H5T_STD_I32LE, 1, NULL);
    for (int k = 0; k < N_DSETS; k++)
        if (w->d[k] < 0) {
            rc = ms_error(MS_ERR_IO, "--particles %s: cannot create dataset %s", w->h5,
                          dset_name[k]);
            discard(w);
            return rc;
        }
    *out = w;
    return MS_OK;
}

/* Append n rows of `data` (memory type mt, cols values a row) to dataset k. */
static int append(ms_vis_particles *w, int k, hid_t mt, hsize_t cols, hsize_t n, const void *data)
{
    int rank = cols > 1 ? 2 : 1;
    hsize_t size[2] = {w->rows + n, cols}, start[2] = {w->rows, 0}, count[2] = {n, cols};
    if (H5Dset_extent(w->d[k], size) < 0)
        return -1;
    hid_t fs = H5Dget_space(w->d[k]);
    hid_t ms = H5Screate_simple(rank, count, NULL);
    int bad = fs < 0 || ms < 0 ||
              H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL) < 0 ||
              H5Dwrite(w->d[k], mt, ms, fs, H5P_DEFAULT, data) < 0;
    if (ms >= 0)
        H5Sclose(ms);
    if (fs >= 0)
        H5Sclose(fs);
    return bad ? -1 : 0;
}

static int frame(ms_vis_particles *w, const ms_sim *sim);

int ms_vis_particles_frame(ms_vis_particles *w, const ms_sim *sim)
{
    double t0 = ms_now_s();
    int rc = frame(w, sim);
    w->write_s += ms_now_s() - t0;
    return rc;
}

static int frame(ms_vis_particles *w, const ms_sim *sim)
{
    size_t n = ms_sim_count(sim);
    if (n == 0)
        return MS_OK; /* no bead yet: no frame */
    if (n > (size_t)INT32_MAX)
        return ms_error(MS_ERR_INPUT, "--particles: %zu beads do not fit the int32 ids", n);
    if (w->frames == w->cap_frames) {
        size_t cap = w->cap_frames ? 2 * w->cap_frames : 64;
        double *t = realloc(w->t, cap * sizeof *t);
        if (t)
            w->t = t;
        uint64_t *o = realloc(w->offset, cap * sizeof *o);
        if (o)
            w->offset = o;
        uint64_t *c = realloc(w->count, cap * sizeof *c);
        if (c)
            w->count = c;
        if (!t || !o || !c)
            return ms_error(MS_ERR_NOMEM, "--particles: out of memory");
        w->cap_frames = cap;
    }
    size_t need = 3 * n * sizeof(double);
    if (need > w->cap_buf) {
        void *b = realloc(w->buf, need);
        if (!b)
            return ms_error(MS_ERR_NOMEM, "--particles: out of memory for %zu beads", n);
        w->buf = b;
        w->cap_buf = need;
    }
    double *v = w->buf;
    unsigned char *u8 = w->buf;
    int32_t *i32 = w->buf;
    struct ms_particle p;
    /* one array at a time through the buffer (3 doubles a bead at most) */
    for (size_t i = 0; i < n; i++) {
        ms_sim_particle(sim, i, &p);
        v[3 * i] = p.x_m;
        v[3 * i + 1] = p.y_m;
        v[3 * i + 2] = p.z_m;
    }
    int bad = append(w, D_POINTS, H5T_NATIVE_DOUBLE, 3, n, v);
    for (size_t i = 0; i < n; i++) {
        ms_sim_particle(sim, i, &p);
        v[i] = 2.0 * p.radius_m;
    }
    bad = bad || append(w, D_DIAMETER, H5T_NATIVE_DOUBLE, 1, n, v);
    for (size_t i = 0; i < n; i++) {
        ms_sim_particle(sim, i, &p);
        v[i] = p.capture_time_s;
    }
    bad = bad || append(w, D_CAPTURE, H5T_NATIVE_DOUBLE, 1, n, v);
    for (size_t i = 0; i < n; i++) {
        ms_sim_particle(sim, i, &p);
        u8[i] = (unsigned char)p.state;
    }
    bad = bad || append(w, D_STATE, H5T_NATIVE_UCHAR, 1, n, u8);
    for (size_t i = 0; i < n; i++)
        i32[i] = (int32_t)i;
    bad = bad || append(w, D_ID, H5T_NATIVE_INT32, 1, n, i32);
    if (bad)
        return ms_error(MS_ERR_IO, "--particles %s: cannot write the frame at t = %.6g s", w->h5,
                        ms_sim_time_s(sim));
    w->t[w->frames] = ms_sim_time_s(sim);
    w->offset[w->frames] = w->rows;
    w->count[w->frames] = n;
    w->frames++;
    w->rows += n;
    return MS_OK;
}

int ms_vis_particles_snapshot(void *arg, const ms_sim *const *sims, size_t n)
{
    return n ? ms_vis_particles_frame(arg, sims[0]) : MS_OK;
}

void ms_vis_particles_stats(const ms_vis_particles *w, size_t *frames, double *write_s)
{
    *frames = w->frames;
    *write_s = w->write_s;
}

/* The sidecar: one Polyvertex grid a frame, its arrays HyperSlabs of the
 * datasets of every frame. */
static int write_xdmf(const ms_vis_particles *w, FILE *fp)
{
    ms_xdmf_begin(fp);
    ms_xdmf_info(fp, 4, "moldseg", "bead states over time, written by moldseg " MS_VERSION);
    ms_xdmf_info(fp, 4, "state", STATE_MEANING);
    ms_xdmf_info(fp, 4, "units",
                 "points: x, y, z in m (x along the flow from the gate exit, the gate at x < 0; "
                 "y across the strip; z through the thickness from the mid-plane); diameter: m; "
                 "capture_time: s, NaN while not captured; id: the bead's insertion index");
    char seeds[160];
    snprintf(seeds, sizeof seeds, "seed %lu, the first of %zu", w->seed, w->seeds);
    ms_xdmf_info(fp, 4, "seed", seeds);
    fputs("    <Grid Name=\"beads\" GridType=\"Collection\" CollectionType=\"Temporal\">\n", fp);
    int bad = 0;
    for (size_t f = 0; !bad && f < w->frames; f++) {
        hsize_t s1[1] = {w->offset[f]}, c1[1] = {w->count[f]};
        hsize_t s2[2] = {w->offset[f], 0}, c2[2] = {w->count[f], 3};
        char one[32], three[48];
        snprintf(one, sizeof one, "%llu", (unsigned long long)w->count[f]);
        snprintf(three, sizeof three, "%llu 3", (unsigned long long)w->count[f]);
        fprintf(fp, "      <Grid Name=\"frame %zu\" GridType=\"Uniform\">\n", f);
        fprintf(fp, "        <Time Value=\"%.17g\"/>\n", w->t[f]);
        fprintf(fp, "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%s\" "
                    "NodesPerElement=\"1\">\n", one);
        bad |= ms_xdmf_h5_slab(fp, 10, w->file, w->ref, "/id", 1, s1, c1, one);
        fputs("        </Topology>\n        <Geometry GeometryType=\"XYZ\">\n", fp);
        bad |= ms_xdmf_h5_slab(fp, 10, w->file, w->ref, "/points", 2, s2, c2, three);
        fputs("        </Geometry>\n", fp);
        for (int k = D_DIAMETER; k < N_DSETS; k++) {
            fprintf(fp, "        <Attribute Name=\"%s\" AttributeType=\"Scalar\" "
                        "Center=\"Node\">\n", dset_name[k]);
            char path[32];
            snprintf(path, sizeof path, "/%s", dset_name[k]);
            bad |= ms_xdmf_h5_slab(fp, 10, w->file, w->ref, path, 1, s1, c1, one);
            fputs("        </Attribute>\n", fp);
        }
        fputs("      </Grid>\n", fp);
    }
    fputs("    </Grid>\n", fp);
    ms_xdmf_end(fp);
    return bad ? -1 : 0;
}

/* The frame index, the root attributes and the completeness mark. */
static int finish_h5(ms_vis_particles *w)
{
    hsize_t nf = w->frames, ch = nf ? nf : 1;
    int version = FORMAT_VERSION, one = 1;
    unsigned long long seeds = w->seeds, seed = w->seed;
    int rc = ms_h5_put_dataset(w->file, "time", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, 1, &nf, &ch,
                               w->t, "s") ||
             ms_h5_put_dataset(w->file, "offset", H5T_NATIVE_UINT64, H5T_STD_U64LE, 1, &nf, &ch,
                               w->offset, NULL) ||
             ms_h5_put_dataset(w->file, "count", H5T_NATIVE_UINT64, H5T_STD_U64LE, 1, &nf, &ch,
                               w->count, NULL) ||
             ms_h5_put_string_attr(w->file, "format", FORMAT_NAME) ||
             ms_h5_put_scalar_attr(w->file, "format_version", H5T_STD_I32LE, H5T_NATIVE_INT,
                                   &version) ||
             ms_h5_put_string_attr(w->file, "moldseg_version", MS_VERSION) ||
             ms_h5_put_string_attr(w->file, "state_meaning", STATE_MEANING) ||
             ms_h5_put_scalar_attr(w->file, "seed", H5T_STD_U64LE, H5T_NATIVE_ULLONG, &seed) ||
             ms_h5_put_scalar_attr(w->file, "seeds", H5T_STD_U64LE, H5T_NATIVE_ULLONG, &seeds) ||
             ms_h5_put_scalar_attr(w->file, "complete", H5T_STD_I32LE, H5T_NATIVE_INT, &one);
    return rc ? -1 : 0;
}

int ms_vis_particles_close(ms_vis_particles *w, int status)
{
    if (!w)
        return status;
    if (status) {
        discard(w);
        return status;
    }
    char *xml = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&xml, &len);
    int bad = !mem || finish_h5(w);
    bad = bad || write_xdmf(w, mem);
    if (mem && fclose(mem) != 0)
        bad = 1;
    for (int k = 0; k < N_DSETS; k++) {
        if (H5Dclose(w->d[k]) < 0)
            bad = 1;
        w->d[k] = -1;
    }
    int rc = ms_h5_close_written(w->file, bad, "--particles", w->h5);
    w->file = -1;
    if (!rc) {
        ms_output *h5 = w->out;
        w->out = NULL; /* committed or removed below */
        /* the two together: no particles file without its sidecar */
        ms_output_set_begin();
        rc = ms_output_commit(h5);
        if (!rc)
            rc = ms_output_write("--particles (its XDMF sidecar)", w->xmf, xml, len);
        rc = ms_output_set_end(rc);
    }
    free(xml);
    discard(w);
    return rc;
}
