/* moldseg — the project's HDF5 cache format (docs/formats.md): importer
 * (grids at once, frame values on demand) and inspect. The writer is in
 * h5_write.c. */
#include "moldseg/import.h"
#include "io/export_data.h"

#include "common/h5attr.h"
#include "io/io_private.h"
#include "io/units.h"
#include "common/fileio.h"
#include "moldseg/error.h"

#include <hdf5.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


/* ---- reading ----------------------------------------------------------- */

static void read_string_attr(hid_t loc, const char *name, char *buf, size_t n);

/* What a dataset or frame that cannot be read means (format 2 checksums
 * every dataset). */
#define DAMAGED "the file is damaged (checksum or structure); convert the export again"

/* The number of values of `dims` into *n; 0 when it overflows. */
static int count_checked(const hsize_t *dims, int rank, hsize_t *n)
{
    *n = 1;
    for (int i = 0; i < rank; i++) {
        if (dims[i] && *n > (hsize_t)SIZE_MAX / 8 / dims[i])
            return 0;
        *n *= dims[i];
    }
    return 1;
}

/* 1 when the values the dataset declares are all in the file: the cache
 * stores them uncompressed (chunks with a checksum), so a dataset whose
 * shape claims more than its storage (a damaged dataspace) is refused
 * before anything is allocated for it. */
static int fits_storage(hid_t d, hid_t type, const hsize_t *dims, int rank)
{
    hsize_t n;
    size_t elem = H5Tget_size(type);
    if (!count_checked(dims, rank, &n) || elem == 0 || (n && n > (hsize_t)SIZE_MAX / elem))
        return 0;
    return n == 0 || H5Dget_storage_size(d) >= n * elem;
}

/* Open dataset `name`, checking rank, the dims expected (0: any, then
 * set) and the type class. */
static int open_checked(hid_t file, const char *path, const char *name, int rank, hsize_t *dims,
                        H5T_class_t klass, hid_t *out)
{
    *out = -1;
    if (H5Lexists(file, name, H5P_DEFAULT) <= 0)
        return ms_error(MS_ERR_INPUT, "%s: dataset %s is missing", path, name);
    hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
    if (d < 0)
        return ms_error(MS_ERR_INPUT, "%s: %s is not a dataset", path, name);
    hid_t space = H5Dget_space(d), type = H5Dget_type(d);
    hsize_t got[8] = {0};
    int r = H5Sget_simple_extent_ndims(space), rc = MS_OK;
    if (r != rank)
        rc = ms_error(MS_ERR_INPUT, "%s: dataset %s has rank %d, expected %d", path, name, r, rank);
    if (!rc) {
        H5Sget_simple_extent_dims(space, got, NULL);
        for (int i = 0; i < rank && !rc; i++) {
            if (dims[i] && got[i] != dims[i])
                rc = ms_error(MS_ERR_INPUT,
                              "%s: dataset %s has %llu entries along dimension %d, expected %llu",
                              path, name, (unsigned long long)got[i], i,
                              (unsigned long long)dims[i]);
            dims[i] = got[i];
        }
    }
    if (!rc && H5Tget_class(type) != klass)
        rc = ms_error(MS_ERR_INPUT, "%s: dataset %s is not %s", path, name,
                      klass == H5T_FLOAT ? "floating point" : "an integer mask");
    if (!rc && !fits_storage(d, type, dims, rank))
        rc = ms_error(MS_ERR_INPUT, "%s: dataset %s declares more values than it stores: " DAMAGED,
                      path, name);
    H5Tclose(type);
    H5Sclose(space);
    if (rc)
        H5Dclose(d);
    else
        *out = d;
    return rc;
}

/* SI factor of a dataset's `units` attribute, a unit of `dim` (absent:
 * dimensionless). */
static int units_of(hid_t d, const char *path, const char *name, enum ms_dimension dim,
                    double *scale, double *offset)
{
    char u[64] = "";
    if (H5Aexists(d, "units") > 0)
        read_string_attr(d, "units", u, sizeof u);
    else if (dim != MS_DIM_ONE)
        return ms_error(MS_ERR_INPUT, "%s: dataset %s has no 'units' attribute", path, name);
    const struct ms_unit *c = ms_unit_find(dim, u);
    if (!c)
        return ms_error(MS_ERR_INPUT, "%s: dataset %s: unknown unit '%s'", path, name, u);
    *scale = c->to_si;
    if (offset)
        *offset = c->offset;
    else if (c->offset != 0)
        return ms_error(MS_ERR_INPUT, "%s: dataset %s: unit '%s' is not read here", path, name, u);
    return MS_OK;
}

static size_t count_of(const hsize_t *dims, int rank)
{
    size_t n = 1;
    for (int i = 0; i < rank; i++)
        n *= (size_t)dims[i];
    return n;
}

/* Read a whole float dataset, converted to SI. */

static int get_doubles(hid_t file, const char *path, const char *name, int rank, hsize_t *dims,
                       enum ms_dimension dim, double **out)
{
    *out = NULL;
    hid_t d;
    double scale = 1, offset = 0;
    int rc = open_checked(file, path, name, rank, dims, H5T_FLOAT, &d);
    if (rc)
        return rc;
    size_t count = count_of(dims, rank);
    if (!(rc = units_of(d, path, name, dim, &scale, &offset)) &&
        !(*out = malloc((count ? count : 1) * sizeof **out)))
        rc = ms_error(MS_ERR_NOMEM, "%s: out of memory for %s", path, name);
    if (!rc && count && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, *out) < 0)
        rc = ms_error(MS_ERR_INPUT, "%s: cannot read dataset %s: " DAMAGED, path, name);
    for (size_t i = 0; !rc && (scale != 1 || offset != 0) && i < count; i++)
        (*out)[i] = (*out)[i] * scale + offset;
    H5Dclose(d);
    if (rc) {
        free(*out);
        *out = NULL;
    }
    return rc;
}

static int get_valid(hid_t file, const char *path, const char *name, hsize_t nf, hsize_t ns,
                     unsigned char **out)
{
    *out = NULL;
    hsize_t dims[2] = {nf, ns};
    hid_t d;
    int rc = open_checked(file, path, name, 2, dims, H5T_INTEGER, &d);
    if (rc)
        return rc;
    if (!(*out = malloc(nf * ns > 0 ? nf * ns : 1)))
        rc = ms_error(MS_ERR_NOMEM, "%s: out of memory", path);
    else if (nf * ns > 0 && H5Dread(d, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, *out) < 0)
        rc = ms_error(MS_ERR_INPUT, "%s: cannot read dataset %s: " DAMAGED, path, name);
    H5Dclose(d);
    if (rc) {
        free(*out);
        *out = NULL;
    }
    return rc;
}

/* The open datasets of a lazy cache. */
struct h5_lazy {
    hid_t file;
    hid_t u, w, frac;              /* -1 when absent */
    double u_scale, w_scale;
    size_t ns, nl, nsf;
    char path[1024];
};

static int open_frame_dataset(hid_t file, const char *path, const char *name, int rank,
                              const hsize_t *dims, enum ms_dimension dim, hid_t *out,
                              double *scale)
{
    hsize_t want[3] = {dims[0], dims[1], rank > 2 ? dims[2] : 0};
    int rc = open_checked(file, path, name, rank, want, H5T_FLOAT, out);
    if (!rc && (rc = units_of(*out, path, name, dim, scale, NULL))) {
        H5Dclose(*out);
        *out = -1;
    }
    return rc;
}

static int read_slab(hid_t d, size_t frame, hsize_t n1, hsize_t n2, int rank, double scale,
                     double *out)
{
    hid_t space = H5Dget_space(d);
    hsize_t start[3] = {frame, 0, 0}, count[3] = {1, n1, n2};
    hid_t mem = H5Screate_simple(rank, count, NULL);
    int bad = H5Sselect_hyperslab(space, H5S_SELECT_SET, start, NULL, count, NULL) < 0 ||
              H5Dread(d, H5T_NATIVE_DOUBLE, mem, space, H5P_DEFAULT, out) < 0;
    H5Sclose(mem);
    H5Sclose(space);
    size_t n = (size_t)(n1 * n2);
    for (size_t i = 0; !bad && scale != 1 && i < n; i++)
        out[i] *= scale;
    return bad;
}

static int lazy_read(void *state, unsigned q, size_t frame, double *a, double *b)
{
    struct h5_lazy *z = state;
    int bad;
    if (q == MS_Q_VELOCITY) {
        bad = read_slab(z->u, frame, z->ns, z->nl, 3, z->u_scale, a);
        if (!bad && b && z->w >= 0)
            bad = read_slab(z->w, frame, z->ns, z->nl, 3, z->w_scale, b);
    } else {
        bad = z->frac < 0 || read_slab(z->frac, frame, z->nsf, 1, 2, 1.0, a);
    }
    if (bad)
        return ms_error(MS_ERR_INPUT, "%s: cannot read frame %zu of the %s: " DAMAGED, z->path,
                        frame, q == MS_Q_VELOCITY ? "velocity" : "frozen fraction");
    return MS_OK;
}

static void lazy_close(void *state)
{
    struct h5_lazy *z = state;
    if (!z)
        return;
    if (z->u >= 0)
        H5Dclose(z->u);
    if (z->w >= 0)
        H5Dclose(z->w);
    if (z->frac >= 0)
        H5Dclose(z->frac);
    if (z->file >= 0)
        H5Fclose(z->file);
    free(z);
}

/* The grids of a group: frame times, stations and (layered) layers into f. */
static int get_grids(hid_t file, const char *path, const char *group, int layered,
                     struct ms_frames *f)
{
    char name[128];
    hsize_t nf = 0, ns = 0, nl = 1;
    int rc;
    snprintf(name, sizeof name, "/%s/time", group);
    if ((rc = get_doubles(file, path, name, 1, &nf, MS_DIM_TIME, &f->t_s)))
        return rc;
    snprintf(name, sizeof name, "/%s/x", group);
    if ((rc = get_doubles(file, path, name, 1, &ns, MS_DIM_LENGTH, &f->x_m)))
        return rc;
    if (layered) {
        nl = 0;
        snprintf(name, sizeof name, "/%s/zeta", group);
        if ((rc = get_doubles(file, path, name, 1, &nl, MS_DIM_ONE, &f->zeta)))
            return rc;
    } else if (!(f->zeta = calloc(1, sizeof *f->zeta))) {
        return ms_error(MS_ERR_NOMEM, "%s: out of memory", path);
    }
    f->n_frames = nf;
    f->n_stations = ns;
    f->n_layers = nl;
    return MS_OK;
}

/* Grids and masks now; values per frame later (lazy). */
static int get_frames(hid_t file, const char *path, const char *group, int layered,
                      const char *a_name, enum ms_dimension a_dim, struct ms_frames *f,
                      struct h5_lazy *z)
{
    char name[128];
    int rc = get_grids(file, path, group, layered, f);
    if (rc)
        return rc;
    hsize_t nf = f->n_frames, ns = f->n_stations, nl = f->n_layers;
    hsize_t d3[3] = {nf, ns, nl};
    snprintf(name, sizeof name, "/%s/%s", group, a_name);
    double scale = 1;
    hid_t d;
    if ((rc = open_frame_dataset(file, path, name, layered ? 3 : 2, d3, a_dim, &d, &scale)))
        return rc;
    if (layered) {
        z->u = d;
        z->u_scale = scale;
        z->ns = ns;
        z->nl = nl;
        snprintf(name, sizeof name, "/%s/w", group);
        if (H5Lexists(file, name, H5P_DEFAULT) > 0) {
            if ((rc = open_frame_dataset(file, path, name, 3, d3, MS_DIM_SPEED, &z->w,
                                         &z->w_scale)))
                return rc;
            f->has_b = 1;
        }
    } else {
        z->frac = d;
        z->nsf = ns;
    }
    snprintf(name, sizeof name, "/%s/valid", group);
    return get_valid(file, path, name, nf, ns, &f->valid);
}

/* An optional layered quantity (docs/formats.md), read whole into memory. */
static int get_extra(hid_t file, const char *path, unsigned q, enum ms_dimension dim,
                     struct ms_frames *f)
{
    const char *group = ms_quantity_name(q);
    char name[128];
    int rc = get_grids(file, path, group, 1, f);
    if (rc)
        return rc;
    hsize_t nf = f->n_frames, ns = f->n_stations, nl = f->n_layers;
    hsize_t d3[3] = {nf, ns, nl};
    snprintf(name, sizeof name, "/%s/value", group);
    if ((rc = get_doubles(file, path, name, 3, d3, dim, &f->a)))
        return rc;
    snprintf(name, sizeof name, "/%s/valid", group);
    return get_valid(file, path, name, nf, ns, &f->valid);
}

static int h5_probe(const char *path)
{
    char sig[9];
    return ms_file_head(path, sig, sizeof sig) == 8 && memcmp(sig, "\x89HDF\r\n\x1a\n", 8) == 0;
}

static int h5_read_direct(const char *const *paths, size_t n, unsigned want,
                          const struct ms_import_options *opt, struct ms_export *out);

/* In the vetting child (ms_h5_vet): the file read as a run reads it, every
 * frame included. */
static int h5_read_everything(void *arg)
{
    const char *path = arg;
    struct ms_export e;
    int rc = h5_read_direct(&path, 1, MS_Q_ALL, NULL, &e);
    size_t nv = e.velocity.n_stations * e.velocity.n_layers, nf = e.frozen.n_stations;
    double *a = rc ? NULL : malloc((nv > nf ? nv : nf) * sizeof *a + 1);
    double *b = rc ? NULL : malloc(nv * sizeof *b + 1);
    for (size_t k = 0; a && b && (e.have & MS_Q_VELOCITY) && k < e.velocity.n_frames; k++)
        if (e.lazy.read(e.lazy.state, MS_Q_VELOCITY, k, a, b))
            break;
    for (size_t k = 0; a && (e.have & MS_Q_FROZEN) && k < e.frozen.n_frames; k++)
        if (e.lazy.read(e.lazy.state, MS_Q_FROZEN, k, a, NULL))
            break;
    free(a);
    free(b);
    if (!rc)
        ms_export_clear(&e);
    return rc;
}

static int h5_read(const char *const *paths, size_t n, unsigned want,
                   const struct ms_import_options *opt, struct ms_export *out)
{
    memset(out, 0, sizeof *out);
    if (n != 1)
        return ms_error(MS_ERR_INPUT, "hdf5: one cache file holds the whole export (%zu given)", n);
    if (!h5_probe(paths[0]))
        return ms_error(MS_ERR_INPUT, "%s: not an HDF5 file", paths[0]);
    int rc = ms_h5_vet(paths[0], h5_read_everything, (void *)paths[0]);
    return rc ? rc : h5_read_direct(paths, n, want, opt, out);
}

static int h5_read_direct(const char *const *paths, size_t n, unsigned want,
                          const struct ms_import_options *opt, struct ms_export *out)
{
    (void)opt;
    memset(out, 0, sizeof *out);
    if (n != 1)
        return ms_error(MS_ERR_INPUT, "hdf5: one cache file holds the whole export (%zu given)", n);
    const char *path = paths[0];
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    if (!h5_probe(path))
        return ms_error(MS_ERR_INPUT, "%s: not an HDF5 file", path);
    hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0)
        return ms_h5_open_error(path, "the HDF5 file");
    struct h5_lazy *z = calloc(1, sizeof *z);
    if (!z) {
        H5Fclose(file);
        return ms_error(MS_ERR_NOMEM, "%s: out of memory", path);
    }
    z->file = file;
    z->u = z->w = z->frac = -1;
    snprintf(z->path, sizeof z->path, "%s", path);
    out->lazy.state = z;
    out->lazy.read = lazy_read;
    out->lazy.close = lazy_close;
    int rc = MS_OK;
    if (H5Aexists(file, "format") <= 0) {
        rc = ms_error(MS_ERR_INPUT, "%s: no 'format' attribute: not a moldseg cache (see "
                                    "docs/formats.md)",
                      path);
        goto out;
    }
    int version = 1; /* caches before the attribute: 1 */
    if (H5Aexists(file, "format_version") > 0 &&
        ms_h5_get_scalar_attr(file, "format_version", H5T_NATIVE_INT, &version))
        version = 0;
    if (version >= 2 && H5Aexists(file, "complete") <= 0) {
        rc = ms_error(MS_ERR_INPUT, "%s: an unfinished cache (no 'complete' mark: its writing was "
                                    "interrupted); convert the export again",
                      path);
        goto out;
    }
    double v = 0;
    if (H5Aexists(file, "max_speed_m_s") > 0 &&
        !ms_h5_get_scalar_attr(file, "max_speed_m_s", H5T_NATIVE_DOUBLE, &v) && v > 0 && isfinite(v))
        out->max_speed_m_s = v;
    if ((want & MS_Q_FILL_TIME) && H5Lexists(file, "/fill_time", H5P_DEFAULT) > 0) {
        hsize_t nn = 0;
        if ((rc = get_doubles(file, path, "/fill_time/x", 1, &nn, MS_DIM_LENGTH, &out->fill.x_m)) ||
            (rc = get_doubles(file, path, "/fill_time/time", 1, &nn, MS_DIM_TIME,
                              &out->fill.value)))
            goto out;
        out->fill.n = nn;
        out->have |= MS_Q_FILL_TIME;
    }
    if ((want & MS_Q_VELOCITY) && H5Lexists(file, "/velocity", H5P_DEFAULT) > 0) {
        if ((rc = get_frames(file, path, "velocity", 1, "u", MS_DIM_SPEED, &out->velocity, z)))
            goto out;
        out->have |= MS_Q_VELOCITY;
    }
    if ((want & MS_Q_FROZEN) && H5Lexists(file, "/frozen", H5P_DEFAULT) > 0) {
        if ((rc = get_frames(file, path, "frozen", 0, "fraction", MS_DIM_ONE, &out->frozen, z)))
            goto out;
        out->have |= MS_Q_FROZEN;
    }
    for (unsigned q = MS_Q_SHEAR_RATE; q <= MS_Q_TEMPERATURE; q <<= 1) {
        char group[64];
        snprintf(group, sizeof group, "/%s", ms_quantity_name(q));
        if (!(want & q) || H5Lexists(file, group, H5P_DEFAULT) <= 0)
            continue;
        if ((rc = get_extra(file, path, q, ms_quantity_dimension(q), ms_export_frames_rw(out, q))))
            goto out;
        out->have |= q;
    }
out:
    if (rc)
        ms_export_clear(out); /* closes the file */
    return rc;
}

const struct ms_importer ms_importer_h5 = {
    .name = "hdf5",
    .probe = h5_probe,
    .read = h5_read,
};

/* ---- inspect --------------------------------------------------------------- */

/* A fixed-length string attribute into buf ("" when absent, unreadable or
 * longer than n - 1). */
static void read_string_attr(hid_t loc, const char *name, char *buf, size_t n)
{
    buf[0] = '\0';
    char *v = ms_h5_get_string_attr(loc, name);
    if (v && strlen(v) < n)
        memcpy(buf, v, strlen(v) + 1);
    free(v);
}

static void print_string_attr(hid_t loc, const char *name, FILE *out)
{
    char buf[4096];
    read_string_attr(loc, name, buf, sizeof buf);
    if (buf[0])
        fprintf(out, "  %s: %s\n", name, buf);
}

/* Read every frame back as a run would (checksums, values). */
static void h5_check(const char *path, struct ms_problems *P)
{
    struct ms_export e;
    const char *one[] = {path};
    if (ms_import_with(&ms_importer_h5, one, 1, MS_Q_ALL, NULL, &e)) {
        ms_problem_from_error(P);
        return;
    }
    for (unsigned q = MS_Q_VELOCITY; q <= MS_Q_TEMPERATURE; q <<= 1) {
        const struct ms_frames *f = ms_export_frames(&e, q);
        if (!(e.have & q))
            continue;
        size_t ns = f->n_stations, n = ns * f->n_layers;
        double *a = malloc((n ? n : 1) * sizeof *a), *b = malloc((n ? n : 1) * sizeof *b);
        for (size_t k = 0; a && b && k < f->n_frames; k++) {
            if (ms_export_frame(&e, q, k, a, f->has_b ? b : NULL)) {
                ms_problem_from_error(P);
                continue;
            }
            for (size_t i = 0; i < ns; i++) {
                if (!f->valid[k * ns + i])
                    continue;
                size_t l, bad = n;
                for (l = 0; l < f->n_layers && bad == n; l++) {
                    double v = a[i * f->n_layers + l], w = f->has_b ? b[i * f->n_layers + l] : 0;
                    if (!isfinite(v) || !isfinite(w) || (q == MS_Q_FROZEN && !(v >= 0 && v <= 1)) ||
                        ((q & MS_Q_EXTRAS) && !ms_extra_value_ok(q, v)))
                        bad = l;
                }
                if (bad < n) {
                    ms_problem(P, "%s: %s frame %zu (t = %g s), x = %g mm, layer %zu: %g is not "
                                  "possible",
                               path, ms_quantity_label(q), k, f->t_s[k], f->x_m[i] * 1e3, bad,
                               a[i * f->n_layers + bad]);
                    break; /* one per frame */
                }
            }
        }
        free(a);
        free(b);
    }
    ms_export_clear(&e);
}

static int h5_inspect_direct(const char *path, FILE *out, struct ms_problems *P);

struct inspect_arg {
    const char *path;
};

/* In the vetting child: the whole inspection, said to /dev/null. */
static int h5_inspect_quietly(void *arg)
{
    const struct inspect_arg *ia = arg;
    FILE *null = fopen("/dev/null", "w");
    if (!null)
        return MS_ERR_IO;
    struct ms_problems P = {null, 0};
    int rc = h5_inspect_direct(ia->path, null, &P);
    fclose(null);
    return rc;
}

int ms_h5_inspect(const char *path, FILE *out, struct ms_problems *P)
{
    struct inspect_arg ia = {path};
    int rc = ms_h5_vet(path, h5_inspect_quietly, &ia);
    return rc ? rc : h5_inspect_direct(path, out, P);
}

static int h5_inspect_direct(const char *path, FILE *out, struct ms_problems *P)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0)
        return ms_h5_open_error(path, "the HDF5 file");
    fprintf(out, "%s: HDF5\n", path);
    print_string_attr(file, "format", out);
    print_string_attr(file, "moldseg_version", out);
    print_string_attr(file, "importer", out);
    print_string_attr(file, "source_files", out);
    print_string_attr(file, "note", out);
    static const char *const names[] = {
        "/fill_time/x", "/fill_time/time", "/velocity/time", "/velocity/x", "/velocity/zeta",
        "/velocity/u", "/velocity/w", "/velocity/valid", "/frozen/time", "/frozen/x",
        "/frozen/fraction", "/frozen/valid", "/shear_rate/value", "/viscosity/value",
        "/temperature/value"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        char group[64];
        snprintf(group, sizeof group, "%s", names[i]);
        *strchr(group + 1, '/') = '\0';
        if (H5Lexists(file, group, H5P_DEFAULT) <= 0 || H5Lexists(file, names[i], H5P_DEFAULT) <= 0)
            continue;
        hid_t d = H5Dopen2(file, names[i], H5P_DEFAULT);
        if (d < 0)
            continue;
        hid_t sp = H5Dget_space(d), type = H5Dget_type(d);
        hsize_t dims[H5S_MAX_RANK] = {0};
        int rank = H5Sget_simple_extent_ndims(sp);
        int shaped = rank >= 0 && rank <= H5S_MAX_RANK &&
                     H5Sget_simple_extent_dims(sp, dims, NULL) >= 0;
        if (!shaped)
            rank = 0;
        fprintf(out, "  %-18s [", names[i]);
        for (int k = 0; k < rank; k++)
            fprintf(out, "%s%llu", k ? "][" : "", (unsigned long long)dims[k]);
        fprintf(out, "]");
        /* the value range only of what the file stores (a damaged shape
         * may claim more than memory holds) */
        hsize_t n = 0;
        size_t count = shaped && type >= 0 && fits_storage(d, type, dims, rank) &&
                               count_checked(dims, rank, &n)
                           ? (size_t)n
                           : 0;
        if (type >= 0)
            H5Tclose(type);
        double *v = count ? malloc(count * sizeof *v) : NULL;
        if (v && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) >= 0) {
            double lo = HUGE_VAL, hi = -HUGE_VAL;
            for (size_t k = 0; k < count; k++) {
                lo = lo < v[k] ? lo : v[k];
                hi = hi > v[k] ? hi : v[k];
            }
            fprintf(out, " values %g .. %g", lo, hi);
        }
        free(v);
        char units[64];
        read_string_attr(d, "units", units, sizeof units);
        fprintf(out, units[0] ? ", units %s\n" : "\n", units);
        H5Sclose(sp);
        H5Dclose(d);
    }
    H5Fclose(file);
    h5_check(path, P);
    return MS_OK;
}
