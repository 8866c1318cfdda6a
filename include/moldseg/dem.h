/* moldseg — the DEM pass of the filler particles through the exported flow.
 *
 * The published method (DESIGN.md "The DEM pass"): insertion in the film
 * gate at the nominal volume fraction, drag that brings a bead to the local
 * flow velocity every step, linear-spring contacts between beads and with
 * walls, kinematic fountain deposition at the front, capture in the frozen
 * layer (embedded >= theta r) or tear-out (frozen surface acts as a wall),
 * stop at the end of fill.
 *
 * Coordinates: x along the flow (0 at the gate exit, gate at -L_g..0),
 * y across the periodic strip [0, w_s), z through the thickness from the
 * mid-plane. SI units.
 */
#ifndef MOLDSEG_DEM_H
#define MOLDSEG_DEM_H

#include <stddef.h>

#include "moldseg/fields.h"
#include "moldseg/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Derived numbers of a run, computed without stepping (dry run). */
struct ms_plan {
    double volume_fraction;          /* phi_v of the inflowing melt */
    double radius_m, particle_volume_m3, particle_mass_kg;
    double characteristic_speed_m_s; /* v_c */
    double stiffness_N_m;            /* k */
    double time_step_s;              /* dt */
    double strip_width_m;
    double start_time_s, end_time_s;
    unsigned long steps;
    double expected_particles;       /* cavity + gate at nominal phi_v */
    double flow_rate_m3_s;           /* injection rate the export carries (part width) */
    double flow_deviation;           /* vs the scene's injection rate; -1 when not given */
    int stiffness_auto, time_step_auto, speed_auto;
};

/* phi_v = (w / rho_g) / (w / rho_g + (1 - w) / rho_p). */
double ms_volume_fraction(double weight_fraction, double rho_glass, double rho_polymer);
/* Inverse: w = rho_g phi / (rho_g phi + rho_p (1 - phi)). */
double ms_weight_fraction(double volume_fraction, double rho_glass, double rho_polymer);
/* Stiffness rule k = m (v_c / (0.05 d))^2. */
double ms_stiffness_rule(double mass_kg, double speed_m_s, double diameter_m);
/* Eq. (2): dt = 0.3 sqrt(m / k). */
double ms_time_step_rule(double mass_kg, double stiffness_N_m);

/* Check the scene against the export and derive the numbers of the run. */
int ms_dem_plan(const struct ms_scene *scene, const ms_fields *fields, struct ms_plan *out);

/* Fountain mapping at the front (DESIGN.md step 4). `zeta`, `u`: the
 * velocity profile at the front on n layers (ascending zeta); H the
 * thickness. With U the mean velocity over the half thickness on z0's side
 * and psi(z) = integral_0^z (u - U) dz', a bead at |z0| < z* (u(z*) = U) goes
 * to |z_d| > z* with psi(z_d) = psi(z0), on the same side. A bead at
 * |z0| >= z* stays. Returns the new z (not yet limited to a radius from the
 * wall). */
double ms_fountain_map(const double *zeta, const double *u, size_t n, double H, double z0);
/* psi(z) of the same construction, for tests and diagnostics. */
double ms_fountain_psi(const double *zeta, const double *u, size_t n, double H, double z);

/* Exchangeable parts. */
struct ms_scheme {
    const char *name;
    /* Both schemes move a bead at v = u_f + mobility * F; this gives the
     * mobility (m/(N s)) for the step dt of a bead of mass m, diameter d. */
    double (*mobility)(double dt_s, double mass_kg, double diameter_m);
};
extern const struct ms_scheme ms_scheme_method;
const struct ms_scheme *ms_scheme_find(const char *name);

struct ms_capture_input {
    double embed_m;     /* e = |z| + r - (H/2 - s) */
    double radius_m;
    double frozen_m;    /* s, frozen thickness on the bead's side */
    double theta;
};
struct ms_capture_rule {
    const char *name;
    int (*captured)(const struct ms_capture_input *in);
};
extern const struct ms_capture_rule ms_capture_depth;
const struct ms_capture_rule *ms_capture_find(const char *name);

enum ms_particle_state {
    MS_P_GATE = 0,    /* in the film gate */
    MS_P_MELT = 1,    /* moving with the melt in the cavity */
    MS_P_FROZEN = 2,  /* captured by the frozen layer: static obstacle */
};

struct ms_particle {
    double x_m, y_m, z_m;
    double vx_m_s, vy_m_s, vz_m_s;
    double radius_m;
    enum ms_particle_state state;
};

struct ms_sim_counts {
    size_t inserted, frozen, in_melt, in_gate;
    size_t fountain_moves;     /* beads moved by the fountain mapping */
    size_t gate_exits;         /* beads that left the gate */
    size_t deferred;           /* insertions postponed (no free spot found) */
    unsigned long steps;
    unsigned long pair_rebuilds;  /* Verlet list rebuilds */
    double contacts_per_particle; /* mean over the last step */
};

typedef struct ms_sim ms_sim;

/* A simulation of `scene` in `fields` (borrowed: both must outlive it). */
int ms_sim_create(const struct ms_scene *scene, const ms_fields *fields, ms_sim **out);
void ms_sim_free(ms_sim *sim);

/* Advance one step; run until the end time. */
int ms_sim_step(ms_sim *sim);
int ms_sim_run(ms_sim *sim);
/* 1 once the end time is reached. */
int ms_sim_done(const ms_sim *sim);

double ms_sim_time_s(const ms_sim *sim);
const struct ms_plan *ms_sim_plan(const ms_sim *sim);
const struct ms_scene *ms_sim_scene(const ms_sim *sim);
size_t ms_sim_count(const ms_sim *sim);
void ms_sim_particle(const ms_sim *sim, size_t i, struct ms_particle *out);
/* Counts, with the check inserted == frozen + in melt + in gate
 * (MS_ERR_RUN on a mismatch). */
int ms_sim_counts(const ms_sim *sim, struct ms_sim_counts *out);

/* For tests and tools: stop inserting at the gate (and empty the gate
 * before the first step), and place a bead by hand. */
void ms_sim_set_insertion(ms_sim *sim, int on);
int ms_sim_add_particle(ms_sim *sim, double x_m, double y_m, double z_m);

#ifdef __cplusplus
}
#endif
#endif /* MOLDSEG_DEM_H */
