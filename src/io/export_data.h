/* moldseg — the layout of an export (private to the library: the
 * importers fill it, the field cache takes it over; tests and tools of the
 * repository may build one by hand). */
#ifndef MOLDSEG_IO_EXPORT_DATA_H
#define MOLDSEG_IO_EXPORT_DATA_H

#include <stddef.h>

#include "moldseg/import.h"

/* Fill time per station (time-independent). */
struct ms_station_series {
    size_t n;
    double *x_m;      /* [n], strictly increasing; owned */
    double *value;    /* [n]; owned */
};

/* A time-dependent quantity on stations x layers. A station that has no
 * value in a frame (not yet filled; Moldflow's >= 1e29) has valid = 0. */
struct ms_frames {
    size_t n_frames, n_stations, n_layers;
    double *t_s;            /* [n_frames], strictly increasing; owned */
    double *x_m;            /* [n_stations], strictly increasing; owned */
    double *zeta;           /* [n_layers], normalized thickness 2z/H in [-1, 1]; owned */
    double *a;              /* [frame][station][layer]: u (m/s) or frozen fraction; owned */
    double *b;              /* same shape: w (m/s), or NULL when not exported; owned */
    unsigned char *valid;   /* [frame][station]; owned */
    int has_b;              /* w exported (in b, or in the lazy source) */
};

/* Frames that stay on disk until asked for (the HDF5 cache): a and b of
 * the velocity and a of the frozen fraction are NULL, this reads them. */
struct ms_frame_source {
    void *state;            /* owned by the export */
    /* Frame `frame` of MS_Q_VELOCITY (u into a, w into b when exported) or
     * MS_Q_FROZEN (into a): n_stations * n_layers values each. */
    int (*read)(void *state, unsigned quantity, size_t frame, double *a, double *b);
    void (*close)(void *state);
};

struct ms_export {
    unsigned have;                   /* ms_quantity bits actually read */
    char summary[1024];              /* what the importer did (reduction, skipped datasets) */
    char importer[16];               /* name of the importer that read it */
    char source[1024];               /* the files read, for messages ("" when made in memory) */
    struct ms_station_series fill;   /* fill time, s */
    struct ms_frames velocity;       /* u (and w), m/s; layered */
    struct ms_frames frozen;         /* frozen-layer fraction 0..1; n_layers = 1 */
    /* shear rate (1/s), viscosity (Pa s), temperature (K): optional, on the
     * velocity's stations and layers (frame times of their own), always in
     * memory (a lazy source reads them whole); index ms_extra_index */
    struct ms_frames extra[3];
    struct ms_frame_source lazy;     /* read != NULL: frames come from here */
    double max_speed_m_s;            /* > 0 when known without reading the frames */
};

/* Index into ms_export.extra of MS_Q_SHEAR_RATE, _VISCOSITY or
 * _TEMPERATURE; -1 for any other bit. */
static inline int ms_extra_index(unsigned q)
{
    return q == MS_Q_SHEAR_RATE ? 0 : q == MS_Q_VISCOSITY ? 1 : q == MS_Q_TEMPERATURE ? 2 : -1;
}

/* A value (SI) an extra quantity can take: shear rate >= 0, viscosity and
 * absolute temperature > 0; finite. */
static inline int ms_extra_value_ok(unsigned q, double v)
{
    if (!(v - v == 0.0))
        return 0; /* not finite */
    return q == MS_Q_SHEAR_RATE ? v >= 0.0 : v > 0.0;
}

/* The frames of a time-dependent quantity (velocity, frozen or an extra);
 * NULL for the fill time or an unknown bit. */
static inline const struct ms_frames *ms_export_frames(const struct ms_export *e, unsigned q)
{
    int x = ms_extra_index(q);
    return q == MS_Q_VELOCITY ? &e->velocity
           : q == MS_Q_FROZEN ? &e->frozen
           : x >= 0          ? &e->extra[x]
                             : NULL;
}
static inline struct ms_frames *ms_export_frames_rw(struct ms_export *e, unsigned q)
{
    return (struct ms_frames *)ms_export_frames(e, q);
}

/* Frame k of a quantity (MS_Q_VELOCITY, MS_Q_FROZEN or an extra) into a (and b, when
 * not NULL and w is exported): n_stations * n_layers values; in-memory and
 * lazy exports alike. */
int ms_export_frame(const struct ms_export *e, unsigned quantity, size_t k, double *a, double *b);

/* Free what an export holds (not the struct itself); NULL is a no-op. */
void ms_export_clear(struct ms_export *e);

/* Read `n` files with importer `imp` (opt NULL: none), then what every
 * export passes whatever read it: the importer's name and the files kept
 * for messages, and the fill time and velocity of `want` present. The
 * second half of ms_import_files, for an importer that reads its own
 * format back (the HDF5 inspect) without the importers' table. */
int ms_import_with(const struct ms_importer *imp, const char *const *paths, size_t n,
                   unsigned want, const struct ms_import_options *opt, struct ms_export *out);

#endif /* MOLDSEG_IO_EXPORT_DATA_H */
