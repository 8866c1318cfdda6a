/* moldseg — writing the HDF5 cache (docs/formats.md): SI values, a `units`
 * attribute on every dataset, one chunk per frame for the per-frame
 * datasets (written a frame at a time, so lazy exports convert too),
 * provenance on the root group, no time stamps (same export, same bytes). */
#include "moldseg/import.h"
#include "io/export_data.h"

#include "common/h5attr.h"
#include "io/io_private.h"
#include "io/units.h"
#include "moldseg/error.h"
#include "moldseg/output.h"
#include "ms_config.h"

#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A dataset of `rank` dims; chunked one frame (first dim) at a time when
 * `per_frame`. */
static int put_dataset(hid_t loc, const char *name, hid_t mem_type, hid_t file_type, int rank,
                       const hsize_t *dims, const void *data, const char *units, int per_frame)
{
    hsize_t chunk[3] = {per_frame ? 1 : dims[0], rank > 1 ? dims[1] : 1, rank > 2 ? dims[2] : 1};
    return ms_h5_put_dataset(loc, name, mem_type, file_type, rank, dims, chunk, data, units);
}

static int put_doubles(hid_t loc, const char *name, int rank, const hsize_t *dims,
                       const double *data, const char *units, int per_frame)
{
    return put_dataset(loc, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, rank, dims, data, units,
                       per_frame);
}

static hid_t new_group(hid_t file, const char *name)
{
    hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
    H5Pset_obj_track_times(gcpl, 0);
    hid_t g = H5Gcreate2(file, name, H5P_DEFAULT, gcpl, H5P_DEFAULT);
    H5Pclose(gcpl);
    return g;
}

/* A per-frame dataset written frame by frame (works for lazy exports). */
static int put_frame_dataset(hid_t g, const char *name, const struct ms_export *e, unsigned q,
                             int second, int rank, const hsize_t *dims, const char *units,
                             double *buf, double *other)
{
    hid_t space = H5Screate_simple(rank, dims, NULL);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_obj_track_times(dcpl, 0);
    hsize_t chunk[3] = {1, dims[1] ? dims[1] : 1, rank > 2 ? (dims[2] ? dims[2] : 1) : 1};
    if (dims[0] > 0) {
        H5Pset_chunk(dcpl, rank, chunk);
        H5Pset_fletcher32(dcpl);
    }
    hid_t d = H5Dcreate2(g, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    int rc = d < 0 ? -1 : 0;
    hsize_t count[3] = {1, dims[1], rank > 2 ? dims[2] : 1}, start[3] = {0, 0, 0};
    hid_t mem = H5Screate_simple(rank, count, NULL);
    for (hsize_t k = 0; !rc && k < dims[0]; k++) {
        if (ms_stop_signal()) { /* a stop asked for: between frames */
            rc = -1;
            break;
        }
        char what[160];
        snprintf(what, sizeof what, "writing the %s%s", ms_quantity_label(q), second ? " (w)" : "");
        ms_import_progress(what, (double)k, (double)dims[0]);
        if (ms_export_frame(e, q, (size_t)k, second ? other : buf, second ? buf : other)) {
            rc = -1;
            break;
        }
        start[0] = k;
        H5Sselect_hyperslab(space, H5S_SELECT_SET, start, NULL, count, NULL);
        if (H5Dwrite(d, H5T_NATIVE_DOUBLE, mem, space, H5P_DEFAULT, buf) < 0)
            rc = -1;
    }
    H5Sclose(mem);
    if (!rc && units && ms_h5_put_string_attr(d, "units", units))
        rc = -1;
    if (d >= 0)
        H5Dclose(d);
    H5Pclose(dcpl);
    H5Sclose(space);
    return rc;
}

static int put_frames(hid_t file, const char *group, const struct ms_export *e, unsigned q,
                      const char *a_name, const char *a_units)
{
    const struct ms_frames *f = ms_export_frames(e, q);
    int layered = q != MS_Q_FROZEN;
    hid_t g = new_group(file, group);
    if (g < 0)
        return -1;
    hsize_t nf = f->n_frames, ns = f->n_stations, nl = f->n_layers;
    hsize_t d3[3] = {nf, ns, nl}, d2[2] = {nf, ns};
    size_t n = (size_t)(ns * nl);
    double *buf = malloc((n ? n : 1) * sizeof *buf), *other = malloc((n ? n : 1) * sizeof *other);
    int rc = !buf || !other;
    rc = rc || put_doubles(g, "time", 1, &nf, f->t_s, "s", 0) ||
         put_doubles(g, "x", 1, &ns, f->x_m, "m", 0) ||
         (layered && put_doubles(g, "zeta", 1, &nl, f->zeta, "1", 0)) ||
         put_frame_dataset(g, a_name, e, q, 0, layered ? 3 : 2, layered ? d3 : d2, a_units, buf,
                           f->has_b ? other : NULL) ||
         (f->has_b && put_frame_dataset(g, "w", e, q, 1, 3, d3, "m/s", buf, other)) ||
         put_dataset(g, "valid", H5T_NATIVE_UCHAR, H5T_STD_U8LE, 2, d2, f->valid, NULL, 1);
    free(buf);
    free(other);
    H5Gclose(g);
    return rc ? -1 : 0;
}

/* Largest speed over the frames (streamed; 0 without velocity). */
static double export_max_speed(const struct ms_export *e)
{
    if (e->max_speed_m_s > 0)
        return e->max_speed_m_s;
    const struct ms_frames *v = &e->velocity;
    size_t n = v->n_stations * v->n_layers;
    double *a = malloc((n ? n : 1) * sizeof *a), *b = malloc((n ? n : 1) * sizeof *b), best = 0;
    for (size_t k = 0; a && b && k < v->n_frames; k++) {
        if (ms_export_frame(e, MS_Q_VELOCITY, k, a, v->has_b ? b : NULL))
            break;
        for (size_t i = 0; i < v->n_stations; i++) {
            if (!v->valid[k * v->n_stations + i])
                continue;
            for (size_t l = 0; l < v->n_layers; l++) {
                double u = a[i * v->n_layers + l], w = v->has_b ? b[i * v->n_layers + l] : 0;
                double s = sqrt(u * u + w * w);
                best = s > best ? s : best;
            }
        }
    }
    free(a);
    free(b);
    return best;
}

int ms_export_write_h5(const struct ms_export *e, const char *path, const char *importer,
                       const char *sources, const char *note)
{
    double max_speed = (e->have & MS_Q_VELOCITY) ? export_max_speed(e) : 0;
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    char target[4096];
    int rc0 = ms_output_check("output", path, NULL, 0, target, sizeof target);
    if (rc0)
        return rc0;
    if (strcmp(target, "-") == 0)
        return ms_error(MS_ERR_INPUT, "the HDF5 cache cannot go to standard output; give a file");
    path = target;
    ms_output *out;
    if ((rc0 = ms_output_begin("output", path, &out)))
        return rc0;
    const char *tmp = ms_output_tmp_path(out);
    /* checksummed metadata (a damaged cache is an error, not a crash
     * inside libhdf5: fuzzing, docs/reliability.md), no time stamps;
     * Fletcher32 covers the data chunks */
    hid_t file = ms_h5_create(tmp);
    if (file < 0) {
        ms_output_abort(out);
        return ms_error(MS_ERR_IO, "%s: cannot create the HDF5 file", path);
    }
    int version = MS_H5_FORMAT_VERSION;
    int rc = ms_h5_put_scalar_attr(file, "format_version", H5T_STD_I32LE, H5T_NATIVE_INT, &version);
    rc = rc || ms_h5_put_string_attr(file, "format", MS_H5_FORMAT_NAME) ||
         ms_h5_put_string_attr(file, "moldseg_version", MS_VERSION) ||
         ms_h5_put_string_attr(file, "importer", importer ? importer : "") ||
         ms_h5_put_string_attr(file, "source_files", sources ? sources : "") ||
         ms_h5_put_string_attr(file, "note", note ? note : "");
    if (!rc && (e->have & MS_Q_FILL_TIME)) {
        hid_t g = new_group(file, "fill_time");
        hsize_t nn = e->fill.n;
        rc = g < 0 || put_doubles(g, "x", 1, &nn, e->fill.x_m, "m", 0) ||
             put_doubles(g, "time", 1, &nn, e->fill.value, "s", 0);
        if (g >= 0)
            H5Gclose(g);
    }
    if (!rc && (e->have & MS_Q_VELOCITY))
        rc = put_frames(file, "velocity", e, MS_Q_VELOCITY, "u", "m/s");
    if (!rc && (e->have & MS_Q_FROZEN))
        rc = put_frames(file, "frozen", e, MS_Q_FROZEN, "fraction", "1");
    /* the optional layered quantities, in SI (docs/formats.md) */
    for (unsigned q = MS_Q_SHEAR_RATE; q <= MS_Q_TEMPERATURE; q <<= 1)
        if (!rc && (e->have & q))
            rc = put_frames(file, ms_quantity_name(q), e, q, "value",
                            ms_dimension_si(ms_quantity_dimension(q)));
    if (!rc && (e->have & MS_Q_VELOCITY) && max_speed > 0) /* v_c without reading every frame back */
        rc = ms_h5_put_scalar_attr(file, "max_speed_m_s", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &max_speed);
    int one = 1; /* the completeness mark, last: a cache without it was not finished */
    if (!rc)
        rc = ms_h5_put_scalar_attr(file, "complete", H5T_STD_I32LE, H5T_NATIVE_INT, &one);
    int stopped = ms_stop_signal();
    rc = ms_h5_close_written(file, rc, "-o", path);
    if (stopped) {
        ms_output_abort(out);
        return ms_error(MS_ERR_STOPPED, "%s: stopped (signal %d) while writing the cache; the "
                        "unfinished file was removed, nothing was written", path, stopped);
    }
    if (rc) {
        ms_output_abort(out);
        return rc;
    }
    return ms_output_commit(out);
}

