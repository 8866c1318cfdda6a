/* Writes HDF5 files that moldseg's writer never makes, as regression inputs
 * of fuzz_h5 (tests/fuzz/corpus/h5/regress-*.h5; GENERATED, not exports):
 * shapes and attributes that a damaged or hostile file can declare.
 *   cc tests/fuzz/make_h5_crafted.c $(pkg-config --cflags --libs hdf5) -o /tmp/crafted
 *   /tmp/crafted tests/fuzz/corpus/h5
 * Each one was an out-of-bounds write or an unbounded allocation in
 * src/io/h5_format.c before it checked the shapes (docs/reliability.md). */
#include <hdf5.h>
#include <stdio.h>
#include <string.h>

static hid_t create(const char *dir, const char *name)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_libver_bounds(fapl, H5F_LIBVER_LATEST, H5F_LIBVER_LATEST); /* small files */
    hid_t f = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    H5Pclose(fapl);
    return f;
}

static void string_attr(hid_t loc, const char *name, const char *value, hsize_t n)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, strlen(value) + 1);
    hid_t sp = n ? H5Screate_simple(1, &n, NULL) : H5Screate(H5S_SCALAR);
    char buf[64][64];
    for (hsize_t i = 0; i < (n ? n : 1) && i < 64; i++)
        snprintf(buf[i], sizeof buf[i], "%s", value);
    hid_t a = H5Acreate2(loc, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
    /* the rows of buf are 64 bytes apart: write from a packed copy */
    char packed[64 * 64];
    size_t sz = strlen(value) + 1;
    for (hsize_t i = 0; i < (n ? n : 1); i++)
        memcpy(packed + i * sz, buf[i], sz);
    H5Awrite(a, t, packed);
    H5Aclose(a);
    H5Sclose(sp);
    H5Tclose(t);
}

static void int_attr(hid_t loc, const char *name, hsize_t n)
{
    int v[64];
    for (int i = 0; i < 64; i++)
        v[i] = 2;
    hid_t sp = n ? H5Screate_simple(1, &n, NULL) : H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(loc, name, H5T_STD_I32LE, sp, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT, v);
    H5Aclose(a);
    H5Sclose(sp);
}

static void root(hid_t f, hsize_t version_n)
{
    string_attr(f, "format", "moldseg-fields", 0);
    int_attr(f, "format_version", version_n);
    int_attr(f, "complete", 0);
}

/* A float dataset of `rank` dims; data written unless NULL (then chunked
 * and unallocated: only the shape is in the file). */
static hid_t dataset(hid_t loc, const char *name, int rank, const hsize_t *dims,
                     const double *data, const char *units)
{
    hid_t sp = H5Screate_simple(rank, dims, NULL);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    if (!data) {
        hsize_t chunk[H5S_MAX_RANK];
        for (int i = 0; i < rank; i++)
            chunk[i] = 1;
        H5Pset_chunk(dcpl, rank, chunk);
    }
    hid_t d = H5Dcreate2(loc, name, H5T_IEEE_F64LE, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (data)
        H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    if (units)
        string_attr(d, "units", units, 0);
    H5Pclose(dcpl);
    H5Sclose(sp);
    return d;
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : ".";
    static const double x[3] = {0, 0.01, 0.02}, t[3] = {0, 0.05, 0.15};
    hsize_t three = 3;

    /* format_version an array of 64 ints: read into one int */
    hid_t f = create(dir, "regress-version-array.h5");
    root(f, 64);
    H5Fclose(f);

    /* a units attribute holding 40 strings of 40 characters: read into 64 bytes */
    f = create(dir, "regress-units-array.h5");
    root(f, 0);
    hid_t g = H5Gcreate2(f, "fill_time", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hid_t d = dataset(g, "x", 1, &three, x, NULL);
    string_attr(d, "units", "mmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmm", 40);
    H5Dclose(d);
    H5Dclose(dataset(g, "time", 1, &three, t, "s"));
    H5Gclose(g);
    H5Fclose(f);

    /* /velocity/time declaring 2^40 frames that are not in the file */
    f = create(dir, "regress-huge-shape.h5");
    root(f, 0);
    g = H5Gcreate2(f, "velocity", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hsize_t huge = (hsize_t)1 << 40;
    H5Dclose(dataset(g, "time", 1, &huge, NULL, "s"));
    H5Gclose(g);
    H5Fclose(f);

    /* /velocity/u of rank 9 (inspect kept 8 dims), and 2^62 values in all */
    f = create(dir, "regress-rank9.h5");
    root(f, 0);
    g = H5Gcreate2(f, "velocity", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hsize_t d9[9] = {2, 2, 2, 2, 2, 2, 2, 2, 2};
    H5Dclose(dataset(g, "u", 9, d9, NULL, "m/s"));
    hsize_t big[2] = {(hsize_t)1 << 31, ((hsize_t)1 << 31) + 1}; /* the product wraps in size_t*8 */
    H5Dclose(dataset(g, "valid", 2, big, NULL, NULL));
    H5Gclose(g);
    H5Fclose(f);
    return 0;
}
