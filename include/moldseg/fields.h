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

#include "moldseg/api.h"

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
    /* 1: w only where exported; 0 (default): where the export has no w,
     * derive it from continuity, so that transport conserves volume */
    int exported_w_only;
    /* 1: frozen fraction linear in t between frames; 0 (default): linear
     * in sqrt(t - t_fill(x)), the conduction law behind the front */
    int frozen_linear_in_t;
};

typedef struct ms_fields ms_fields;
typedef struct ms_fields_accel ms_fields_accel;

/* Take over the contents of `data` (it is cleared, also on failure) and
 * check them, whatever the importer: at least two stations and layers,
 * finite and strictly increasing times, stations and layers (zeta within
 * -1..1), finite velocities, frozen fractions in [0, 1], fill times finite,
 * >= 0 and not decreasing along x. Frames of a lazy export are checked as
 * they are read. Messages name the export's source files. */
MS_API int ms_fields_create(struct ms_export *data, const struct ms_fields_options *opt,
                            ms_fields **out);
MS_API void ms_fields_free(ms_fields *f);

MS_API ms_fields_accel *ms_fields_accel_create(void);
MS_API void ms_fields_accel_free(ms_fields_accel *a);
/* Frames this accelerator has read from a lazy export (HDF5 cache). */
MS_API size_t ms_fields_accel_loads(const ms_fields_accel *a);

struct ms_field_sample {
    double u_m_s;            /* flow-direction velocity */
    double w_m_s;            /* thickness-direction velocity: exported, or from continuity */
    double frozen_fraction;  /* frozen share of the whole thickness (0 when not exported) */
    int filled;              /* t >= fill time at x */
};

/* Sample at time t (s), position x (m, along the flow), z (m, from the
 * mid-plane). MS_ERR_RUN with a message for a point outside the data. */
MS_API int ms_fields_sample(const ms_fields *f, ms_fields_accel *a, double t_s, double x_m, double z_m,
                            struct ms_field_sample *out);

/* A slice: what every sample at one time shares (the frames in use and
 * their time weights, blended per station; the front position), made once
 * per time so that a sample is a division-light bilinear look-up. The DEM
 * sets one per step. ms_fields_slice_sample gives ms_fields_sample's values
 * at the slice's time (equal within rounding, test `slice_equals_sample`).
 * A slice reads frames through the accelerator given to set; sampling
 * through that accelerator at other times in between makes it stale. */
typedef struct ms_fields_slice ms_fields_slice;
MS_API ms_fields_slice *ms_fields_slice_create(const ms_fields *f);   /* NULL: out of memory */
MS_API void ms_fields_slice_free(ms_fields_slice *s);
MS_API int ms_fields_slice_set(ms_fields_slice *s, ms_fields_accel *a, double t_s);
MS_API int ms_fields_slice_sample(const ms_fields_slice *s, double x_m, double z_m,
                                  struct ms_field_sample *out);
MS_API double ms_fields_slice_front_x(const ms_fields_slice *s);
/* u and w of ms_fields_slice_sample alone (the frozen fraction is not read). */
MS_API int ms_fields_slice_velocity(const ms_fields_slice *s, double x_m, double z_m, double *u_m_s,
                                    double *w_m_s);
/* An upper bound of the frozen fraction ms_fields_slice_sample gives at
 * any x' within one frozen-fraction station interval of x's (either side):
 * the largest value of the frames in use at the stations around; 0 without
 * a frozen fraction. Linear in time, a sample at a later time exceeds it
 * by no more than the layer grows over that time (the frames' blend is
 * continuous). NAN where it bounds nothing: x outside the frozen
 * fraction's stations (a sample there is an error), or interpolation
 * hold (the layer jumps at each frame). For skipping the frozen fraction
 * far from it. */
MS_API double ms_fields_slice_frozen_bound(const ms_fields_slice *s, double x_m);
/* An exported extra quantity (MS_Q_SHEAR_RATE, MS_Q_VISCOSITY,
 * MS_Q_TEMPERATURE; SI: 1/s, Pa s, K) at the slice's time, interpolated
 * like the velocity (masked in (t, x), linear in zeta) over its own
 * frames; MS_ERR_RUN when the export does not have it. */
MS_API int ms_fields_slice_quantity(const ms_fields_slice *s, unsigned q, double x_m, double z_m,
                                    double *value);
/* ms_fields_shear_rate at the slice's time (equal within rounding). */
MS_API int ms_fields_slice_shear_rate(const ms_fields_slice *s, double x_m, double z_m,
                                      double *rate_1_s);

/* Velocity u at every layer of the export at (t, x); `u` has
 * ms_fields_n_layers() entries. Zero where the point has no value. */
MS_API int ms_fields_profile(const ms_fields *f, ms_fields_accel *a, double t_s, double x_m, double *u);

/* Frozen fraction at (t, x) alone: 0 where a frame has no value (not yet
 * filled); hold: the frame's value; linear: linear in sqrt(t - t_fill(x))
 * between the frames (conduction-controlled growth behind the front), or
 * in t with frozen_linear_in_t. */
MS_API int ms_fields_frozen(const ms_fields *f, ms_fields_accel *a, double t_s, double x_m,
                            double *fraction);

/* Shear rate (1/s) at (t, x, z): the exported shear rate where the export
 * has one (ms_fields_has(f, MS_Q_SHEAR_RATE)), interpolated like the
 * velocity; otherwise derived from the velocity profile, |du/dz| between
 * the two layers around z. */
MS_API int ms_fields_shear_rate(const ms_fields *f, ms_fields_accel *a, double t_s, double x_m,
                                double z_m, double *rate_1_s);

/* ms_fields_slice_quantity at any time t (s). */
MS_API int ms_fields_quantity(const ms_fields *f, ms_fields_accel *a, unsigned q, double t_s,
                              double x_m, double z_m, double *value);
/* 1 when the cache holds quantity q (an ms_quantity bit, or several). */
MS_API int ms_fields_has(const ms_fields *f, unsigned q);

/* Fill time at x (linear between stations); MS_ERR_RUN outside. */
MS_API int ms_fields_fill_time(const ms_fields *f, double x_m, double *t_s);
/* Front position x_f(t): inverse of the fill time (first station before
 * the first fill time, last station after the last). */
MS_API double ms_fields_front_x(const ms_fields *f, double t_s);

MS_API size_t ms_fields_n_layers(const ms_fields *f);
MS_API const double *ms_fields_layers(const ms_fields *f);   /* zeta, ascending */
MS_API double ms_fields_thickness_m(const ms_fields *f);
MS_API int ms_fields_has_w(const ms_fields *f);        /* w exported (not derived) */
MS_API int ms_fields_has_frozen(const ms_fields *f);
MS_API enum ms_interp ms_fields_interp(const ms_fields *f);

/* Extent of the data. */
MS_API double ms_fields_x_min_m(const ms_fields *f);
MS_API double ms_fields_x_max_m(const ms_fields *f);
MS_API double ms_fields_t_min_s(const ms_fields *f);       /* first velocity frame */
MS_API double ms_fields_t_max_s(const ms_fields *f);       /* last velocity frame */
MS_API double ms_fields_fill_end_s(const ms_fields *f);    /* fill time at the last station */
MS_API size_t ms_fields_n_frames(const ms_fields *f);
MS_API size_t ms_fields_n_stations(const ms_fields *f);

/* Largest speed sqrt(u^2 + w^2) in the export (m/s): the characteristic
 * speed v_c of the stiffness rule. */
MS_API double ms_fields_max_speed(const ms_fields *f);

/* Flow rate per unit width q = integral of u dz (m^2/s, trapezoidal over
 * the layers) of frame `frame` at station `station` into *q_m2_s; -1 when
 * it has no value. A frame that cannot be read is an error. */
MS_API int ms_fields_station_flow(const ms_fields *f, size_t frame, size_t station, double *q_m2_s);

/* Largest relative deviation |q - q_expected| / q_expected over every
 * frame and station with a value into *worst; where it was found goes to
 * *frame, *station (may be NULL). */
MS_API int ms_fields_flow_deviation(const ms_fields *f, double q_expected_m2_s, double *worst,
                                    size_t *frame, size_t *station);

/* Time of velocity frame `frame`; x of velocity station `station`. */
MS_API double ms_fields_frame_time_s(const ms_fields *f, size_t frame);
MS_API double ms_fields_station_x_m(const ms_fields *f, size_t station);

#ifdef __cplusplus
}
#endif
#endif /* MOLDSEG_FIELDS_H */
