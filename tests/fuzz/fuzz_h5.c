/* Fuzz target: the HDF5 cache reader (importer "hdf5"), the field cache
 * built from it with every frame read (the lazy per-frame reads and their
 * Fletcher32 checks), and `inspect` on the same input. */
#include "fuzz_common.h"

#include "moldseg/moldseg.h"
#include "io/export_data.h"

/* Work per input stays bounded whatever dims the file claims: every frame
 * is read, but at most this many stations of each are sampled (a frame is
 * read whole on its first sample). */
#define MAX_STATIONS_SAMPLED 64

static double *copy(const double *v, size_t n)
{
    double *c = malloc((n ? n : 1) * sizeof *c);
    if (!c)
        abort();
    if (n)
        memcpy(c, v, n * sizeof *c);
    return c;
}

static size_t stride(size_t n)
{
    return n > MAX_STATIONS_SAMPLED ? n / MAX_STATIONS_SAMPLED : 1;
}

static void read_every_frame(const ms_fields *f, const double *tf, size_t nf_frozen,
                             const double *xf, size_t ns_frozen)
{
    ms_fields_accel *acc = ms_fields_accel_create();
    if (!acc)
        return;
    size_t nf = ms_fields_n_frames(f), ns = ms_fields_n_stations(f);
    double z_mid = 0.0, z_wall = 0.5 * ms_fields_thickness_m(f);
    for (size_t k = 0; k < nf; k++) {
        double t = ms_fields_frame_time_s(f, k);
        for (size_t i = 0; i < ns; i += stride(ns)) {
            double q, x = ms_fields_station_x_m(f, i), rate;
            struct ms_field_sample s;
            if (ms_fields_sample(f, acc, t, x, z_mid, &s) == MS_ERR_INPUT)
                break; /* a damaged frame: the error is the result */
            ms_fields_sample(f, acc, t, x, z_wall, &s);
            ms_fields_shear_rate(f, acc, t, x, 0.25 * z_wall, &rate);
            if (i == 0 && ms_fields_station_flow(f, k, i, &q) == MS_ERR_INPUT)
                break;
        }
    }
    /* the frozen fraction has its own frames (and grid) */
    for (size_t k = 0; k < nf_frozen; k++)
        for (size_t i = 0; i < ns_frozen; i += stride(ns_frozen)) {
            double fr;
            if (ms_fields_frozen(f, acc, tf[k], xf[i], &fr) == MS_ERR_INPUT)
                break;
        }
    double worst;
    ms_fields_flow_deviation(f, 1e-4, &worst, NULL, NULL);
    ms_fields_accel_free(acc);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".h5");
    const char *paths[] = {path};
    struct ms_export e;
    if (ms_import_files("hdf5", paths, 1, MS_Q_FILL_TIME | MS_Q_VELOCITY | MS_Q_FROZEN, NULL, &e) ==
        MS_OK) {
        /* the frozen grid, before the cache takes the export over */
        size_t nff = 0, nsf = 0;
        double *tf = NULL, *xf = NULL;
        if ((e.have & MS_Q_FROZEN) && e.frozen.t_s && e.frozen.x_m) {
            nff = e.frozen.n_frames;
            nsf = e.frozen.n_stations;
            tf = copy(e.frozen.t_s, nff);
            xf = copy(e.frozen.x_m, nsf);
        }
        /* both interpolations, chosen by the input's length (one import each) */
        struct ms_fields_options o = {.thickness_m = 2e-3,
                                      .interp = (size & 1) ? MS_INTERP_HOLD : MS_INTERP_LINEAR};
        ms_fields *f = NULL;
        if (ms_fields_create(&e, &o, &f) == MS_OK) { /* clears e, also on failure */
            read_every_frame(f, tf, nff, xf, nsf);
            ms_fields_free(f);
        }
        free(tf);
        free(xf);
    }
    FILE *out = fopen("/dev/null", "w");
    if (out) {
        ms_inspect(path, out);
        fclose(out);
    }
    return 0;
}
