/* moldseg — field cache: time-indexed frames of the exported flow.
 *
 * Read-only after creation and shareable between threads; every thread
 * samples through its own accelerator (`ms_fields_accel`, like
 * gsl_interp_accel), which only caches the last bracket found.
 *
 * sample(t, x, z) is bilinear in (x, zeta = 2z/H) and linear in t
 * (MS_INTERP_LINEAR), or holds each frame constant until the next one
 * (MS_INTERP_HOLD, what the published method assumed). A station without a
 * value in a frame (unfilled) is left out and the weights of the others are
 * renormalised. Points outside the data are domain errors, never clamped.
 * Points not yet filled (t < fill time) have no velocity.
 */
#ifndef MOLDSEG_FIELDS_H
#define MOLDSEG_FIELDS_H

#include <stddef.h>

#include "moldseg/import.h"

#ifdef __cplusplus
extern "C" {
#endif

enum ms_interp {
    MS_INTERP_LINEAR = 0,
    MS_INTERP_HOLD = 1,
};

struct ms_fields_options {
    double thickness_m;      /* cavity thickness H, to convert z to zeta */
    enum ms_interp interp;
};

typedef struct ms_fields ms_fields;
typedef struct ms_fields_accel ms_fields_accel;

/* Take over the contents of `data` (it is cleared, also on failure) and
 * check them: strictly increasing times, stations and layers, at least two
 * stations and layers, fill time not decreasing along x. */
int ms_fields_create(struct ms_export *data, const struct ms_fields_options *opt,
                     ms_fields **out);
void ms_fields_free(ms_fields *f);

ms_fields_accel *ms_fields_accel_create(void);
void ms_fields_accel_free(ms_fields_accel *a);
/* Frames this accelerator has read from a lazy export (HDF5 cache). */
size_t ms_fields_accel_loads(const ms_fields_accel *a);

struct ms_field_sample {
    double u_m_s;            /* flow-direction velocity */
    double w_m_s;            /* thickness-direction velocity (0 when not exported) */
    double frozen_fraction;  /* frozen share of the whole thickness (0 when not exported) */
    int filled;              /* t >= fill time at x */
};

/* Sample at time t (s), position x (m, along the flow), z (m, from the
 * mid-plane). MS_ERR_RUN with a message for a point outside the data. */
int ms_fields_sample(const ms_fields *f, ms_fields_accel *a, double t_s, double x_m, double z_m,
                     struct ms_field_sample *out);

/* Velocity u at every layer of the export at (t, x); `u` has
 * ms_fields_n_layers() entries. Zero where the point has no value. */
int ms_fields_profile(const ms_fields *f, ms_fields_accel *a, double t_s, double x_m, double *u);

/* Frozen fraction at (t, x) alone. */
int ms_fields_frozen(const ms_fields *f, ms_fields_accel *a, double t_s, double x_m,
                     double *fraction);

/* Fill time at x (linear between stations); MS_ERR_RUN outside. */
int ms_fields_fill_time(const ms_fields *f, double x_m, double *t_s);
/* Front position x_f(t): inverse of the fill time (first station before
 * the first fill time, last station after the last). */
double ms_fields_front_x(const ms_fields *f, double t_s);

size_t ms_fields_n_layers(const ms_fields *f);
const double *ms_fields_layers(const ms_fields *f);   /* zeta, ascending */
double ms_fields_thickness_m(const ms_fields *f);
int ms_fields_has_w(const ms_fields *f);
int ms_fields_has_frozen(const ms_fields *f);
enum ms_interp ms_fields_interp(const ms_fields *f);

/* Extent of the data. */
double ms_fields_x_min_m(const ms_fields *f);
double ms_fields_x_max_m(const ms_fields *f);
double ms_fields_t_min_s(const ms_fields *f);       /* first velocity frame */
double ms_fields_t_max_s(const ms_fields *f);       /* last velocity frame */
double ms_fields_fill_end_s(const ms_fields *f);    /* fill time at the last station */
size_t ms_fields_n_frames(const ms_fields *f);
size_t ms_fields_n_stations(const ms_fields *f);

/* Largest speed sqrt(u^2 + w^2) in the export (m/s): the characteristic
 * speed v_c of the stiffness rule. */
double ms_fields_max_speed(const ms_fields *f);

/* Flow rate per unit width q = integral of u dz (m^2/s, trapezoidal over
 * the layers) of frame `frame` at station `station`; -1 when it has no value. */
double ms_fields_station_flow(const ms_fields *f, size_t frame, size_t station);

/* Largest relative deviation |q - q_expected| / q_expected over every
 * frame and station with a value; where it was found goes to *frame,
 * *station (may be NULL). */
double ms_fields_flow_deviation(const ms_fields *f, double q_expected_m2_s, size_t *frame,
                                size_t *station);

/* Time of velocity frame `frame`; x of velocity station `station`. */
double ms_fields_frame_time_s(const ms_fields *f, size_t frame);
double ms_fields_station_x_m(const ms_fields *f, size_t station);

#ifdef __cplusplus
}
#endif
#endif /* MOLDSEG_FIELDS_H */
