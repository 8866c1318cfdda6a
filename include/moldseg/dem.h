/* moldseg — the DEM pass of the filler particles through the exported flow.
 *
 * The published method (docs/method.md "Step pipeline"): insertion in the
 * film gate at the nominal volume fraction, drag that brings a bead to the
 * local flow velocity every step (or the stokes scheme's inertialess beads),
 * contacts between beads and with walls, kinematic fountain deposition at
 * the front, and a reading of the frozen layer that decides capture and
 * tear-out (docs/method.md "The readings of the frozen layer": by default
 * the moment balance about the rim, the frozen surface no wall), stop at
 * the end of fill.
 *
 * Coordinates: x along the flow (0 at the gate exit, gate at -L_g..0),
 * y across the periodic strip [0, w_s), z through the thickness from the
 * mid-plane. SI units.
 */
#ifndef MOLDSEG_DEM_H
#define MOLDSEG_DEM_H

#include "moldseg/api.h"

#include <math.h>
#include <stddef.h>

#include "moldseg/fields.h"
#include "moldseg/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Derived numbers of a run, computed without stepping (dry run). This is
 * the one owner of every derived quantity: the simulator, the report and
 * the outputs read them from here, never from the scene again. */
struct ms_plan {
    /* beads: one size, or with a size distribution the smallest bead
     * (the one the stiffness and time-step rules and the overlap checks
     * take, docs/method.md "Unequal beads"); each bead keeps its own
     * radius and mass */
    double diameter_m, radius_m;
    double particle_volume_m3, particle_mass_kg;
    double diameter_max_m;           /* the largest bead: cells, the strip width */
    double mean_particle_volume_m3;  /* a bead's volume on average over the inflow (by
                                        number): the insertion's count */
    /* the size classes (n_classes 0: one size): the scene's, with each
     * class's share of the beads by number and its beads' mean volume
     * (by number, over the draw within the class) */
    size_t n_classes;
    struct ms_plan_class {
        double from_m, to_m;
        double share;                /* of the filler by the basis (the scene's) */
        double number_share;         /* of the beads by number */
        double mean_volume_m3;
    } classes[MS_SCENE_MAX_CLASSES];
    int psd_basis, psd_draw;         /* enum ms_psd_basis, enum ms_psd_draw */
    double glass_density_kg_m3;
    double polymer_density_kg_m3;    /* of the simulated (molten) volume: inserting and reporting */
    double volume_fraction;          /* phi_v of the inflowing melt */
    /* geometry, m */
    double length_m, thickness_m;    /* flow path L, cavity thickness H */
    double gate_length_m, gate_thickness_m;
    double strip_width_m;            /* periodic strip w_s of the 2.5-D model */
    double wall_margin_m;            /* closest a bead centre comes to a wall: r, 0 for tracers */
    /* neighbour list (DEM's own rule): Verlet skin, never 0 */
    double skin_m;
    /* contacts and step */
    double characteristic_speed_m_s; /* v_c */
    double stiffness_N_m;            /* k */
    double time_step_s;              /* dt */
    double start_time_s, end_time_s;
    unsigned long steps;
    double expected_particles;       /* cavity + gate at nominal phi_v */
    double flow_rate_m3_s;           /* injection rate the export carries (part width) */
    double max_shear_rate_1_s;       /* largest |du/dz| of the export, cavity and gate */
    double cavity_shear_rate_1_s;    /* largest |du/dz| in the cavity alone */
    double gate_shear_rate_1_s;      /* largest |du/dz| in the gate (the inlet's, stretched) */
    double step_relative_motion;     /* how far neighbours a diameter apart across the flow
                                        move past each other a step at the cavity's largest
                                        shear rate, in d: dt gamma_max (any scheme) */
    double step_collisions;          /* new neighbours a bead meets a step there,
                                        Smoluchowski's (8/pi) phi_v dt gamma_max */
    double step_meetings;            /* ... while it touches another: (8/pi) phi_v^2 dt
                                        gamma_max (the stokes scheme's bound) */
    unsigned gate_substeps;          /* stokes scheme: steps of dt / this for the gate beads,
                                        whose shear is the larger (1: none) */
    double planned_bead_steps;       /* sum over the steps of the beads expected by then (the
                                        gate's from the start, the cavity's as the front fills
                                        it), for the run-time estimate */
    /* where the capture rule's shear rate and viscosity come from: 1 the
     * export's own (in the cache), 0 the shear rate derived from the
     * velocity profile / no viscosity */
    int shear_rate_exported, viscosity_exported;
    const char *time_step_rule;      /* how dt was set: "Eq. 2", the scheme's rule, "scene" */
    double flow_deviation;           /* vs the scene's injection rate; -1 when not given */
    int stiffness_auto, time_step_auto, speed_auto;
};

/* phi_v = (w / rho_g) / (w / rho_g + (1 - w) / rho_p). */
MS_API double ms_volume_fraction(double weight_fraction, double rho_glass, double rho_polymer);
/* Inverse: w = rho_g phi / (rho_g phi + rho_p (1 - phi)). */
MS_API double ms_weight_fraction(double volume_fraction, double rho_glass, double rho_polymer);
/* Volume of a sphere of radius r, 4/3 pi r^3 (m^3): a bead's volume. */
MS_API double ms_sphere_volume_m3(double radius_m);
/* Stiffness rule k = m (v_c / (0.05 d))^2. */
MS_API double ms_stiffness_rule(double mass_kg, double speed_m_s, double diameter_m);
/* Eq. (2): dt = 0.3 sqrt(m / k). */
MS_API double ms_time_step_rule(double mass_kg, double stiffness_N_m);

/* A diameter of size class c of the plan (m) from u in [0, 1): the
 * inverse of the class's cumulative number distribution (the draw and
 * basis of the plan), within [from, to]; a class of zero width gives its
 * diameter for any u. */
MS_API double ms_plan_class_diameter_m(const struct ms_plan *p, size_t c, double u);
/* The size class of a bead of diameter d (m): a zero-width class at d,
 * else the class with from <= d < to, else one with d = to (of two
 * classes that touch at d, the upper holds it); p->n_classes when none
 * does (a bead placed by hand). */
MS_API size_t ms_plan_class_of(const struct ms_plan *p, double diameter_m);

/* Check the scene against the export and derive the numbers of the run. */
MS_API int ms_dem_plan(const struct ms_scene *scene, const ms_fields *fields, struct ms_plan *out);

/* Frozen layer geometry (docs/method.md, step 6), the one definition of each.
 * f: frozen share of the whole thickness (both walls together), H the
 * cavity thickness. */
/* Frozen thickness per wall s = f H / 2 (m). */
static inline double ms_frozen_thickness_m(double fraction, double thickness_m)
{
    return 0.5 * thickness_m * fraction;
}
/* |z| of the frozen surface (melt side) on either side: H/2 - s (m). */
static inline double ms_frozen_surface_m(double thickness_m, double frozen_m)
{
    return 0.5 * thickness_m - frozen_m;
}
/* The film gate's profile is the cavity inlet's flowing part stretched to
 * the gate: ratio (H/2 - s0) / (Hg/2), s0 the frozen thickness at x = 0
 * from its frozen fraction (src/dem/gate.c, ms_dem_gate_velocity). */
static inline double ms_gate_ratio(double inlet_fraction, double thickness_m,
                                   double gate_thickness_m)
{
    return ms_frozen_surface_m(thickness_m, ms_frozen_thickness_m(inlet_fraction, thickness_m)) /
           (0.5 * gate_thickness_m);
}
/* Embedding depth of a bead of radius r at z: e = |z| + r - (H/2 - s) (m);
 * > 0 when it reaches past the frozen surface. */
static inline double ms_embedding_depth_m(double z_m, double radius_m, double thickness_m,
                                          double frozen_m)
{
    return fabs(z_m) + radius_m - ms_frozen_surface_m(thickness_m, frozen_m);
}

/* Capture depth at a shear rate gamma_w of the frozen surface, from the
 * moment balance on a bead embedded h = theta r in the skin (docs/method.md
 * "theta(gamma_w)"): the flow's moment about the rim ~ mu gamma_w r^3 is
 * held by the skin over the contact disc of radius a = r sqrt(theta (2 -
 * theta)) with lever a, so the bead holds once (a / r)^3 >= gamma_w /
 * gamma_theta: theta(gamma_w) = theta_max (1 - sqrt(1 - (gamma_w /
 * gamma_theta)^(2/3))), theta_max from gamma_theta on (1/s). gamma_theta
 * <= 0 (or gamma_w unknown): theta_max. */
static inline double ms_theta_of_shear(double theta_max, double shear_rate_1_s,
                                       double theta_shear_rate_1_s)
{
    if (!(theta_shear_rate_1_s > 0) || !isfinite(shear_rate_1_s))
        return theta_max;
    double g = fabs(shear_rate_1_s) / theta_shear_rate_1_s;
    if (g >= 1.0)
        return theta_max;
    return theta_max * (1.0 - sqrt(1.0 - cbrt(g * g)));
}

/* Exchangeable parts: const tables with a state made for one simulation.
 * A new scheme or capture rule is one new file with its table plus one
 * entry in the list in src/dem/parts.c (docs/architecture.md). `create`
 * and `free` may be NULL (no state). */

/* Local inputs of the time-step scheme at one bead (NAN: not known). */
struct ms_scheme_input {
    double dt_s;
    double mass_kg, radius_m;
    double viscosity_Pa_s;           /* melt viscosity at the bead */
    double shear_rate_1_s;           /* local shear rate |du/dz| */
};
/* The hooks a scheme gives the step (src/dem/sim_private.h). */
struct ms_dem_step;
/* A time-step scheme: what the planner and the step need of it. */
struct ms_scheme {
    const char *name, *help;
    int (*create)(const struct ms_plan *plan, const struct ms_scene *scene, void **state);
    void (*free)(void *state);
    /* A bead moves at v = u_f + mobility * F; the mobility in m/(N s);
     * NULL for a scheme that resolves overlaps in position. Called from
     * the run's threads at once: it must not write the state. */
    double (*mobility)(void *state, const struct ms_scheme_input *in);
    /* The planner's: the Verlet skin as a share of d; the scheme's
     * automatic step (s; not > 0: none for this export) and its rule in
     * words; the gate
     * beads' substeps (NULL: none); the scheme's own refusals of settings
     * that would run but mean nothing (NULL: none; not asked for tracers),
     * a message naming `where` and what to change. */
    double skin_fraction;
    double (*time_step)(const struct ms_plan *plan, const struct ms_scene *scene);
    const char *time_step_rule;
    unsigned (*gate_substeps)(const struct ms_plan *plan, const struct ms_scene *scene);
    int (*check)(const struct ms_plan *plan, const struct ms_scene *scene, const char *where);
    /* The step's: forces, moves and overlap resolution. */
    const struct ms_dem_step *step;
};
MS_API extern const struct ms_scheme ms_scheme_method;
MS_API extern const struct ms_scheme ms_scheme_stokes;

/* Local inputs of a capture rule at one bead touching the frozen layer
 * (NAN: not known here). */
struct ms_capture_input {
    double embed_m;                  /* e, ms_embedding_depth_m */
    double radius_m;
    double frozen_m;                 /* s, frozen thickness on the bead's side */
    double frozen_speed_m_s;         /* ds/dt the bead sees (Lagrangian, over the last step) */
    double shear_rate_1_s;           /* the melt's shear rate at the frozen surface, read on
                                        its flowing side */
    double viscosity_Pa_s;           /* melt viscosity there */
    double front_viscosity_Pa_s;     /* viscosity of the material at the freezing front */
    double theta;                    /* capture depth in radii */
    double dt_s;
    double *held_m;                  /* the bead's own memory of the rule (its units), in/out */
    /* out, with MS_CAPTURE_TORN or _ROLLED: where the bead lands, its
     * centre moved by dx along the flow (m, signed; the bead's own move
     * in the mold's frame) and ending `height` above the frozen surface on
     * the melt side (m), after rolling for roll_time (s, at most dt_s):
     * for that time the roll, not the melt, moves it along the flow */
    double *landing_dx_m, *landing_height_m, *roll_time_s;
};
/* What a capture rule decides for a bead this step. */
enum ms_capture_outcome {
    MS_CAPTURE_FREE = 0,             /* moves on (with the melt, or held at a wall) */
    MS_CAPTURE_HELD = 1,             /* captured now: a static obstacle from here on */
    MS_CAPTURE_TORN = 2,             /* torn out now: the flow's moment starts to roll it over
                                        the downstream rim of its contact disc back into the
                                        melt (counted); moved as MS_CAPTURE_ROLLED */
    MS_CAPTURE_ROLLED = 3,           /* turned about the rim this step: moved by the landing
                                        (not counted) */
};
struct ms_capture_rule {
    const char *name, *help;
    int (*create)(const struct ms_plan *plan, const struct ms_scene *scene, void **state);
    void (*free)(void *state);
    /* 1: the frozen surface keeps the free beads out, a moving wall (the
     * readings kept for comparison); 0: a bead moves with the melt around
     * it and the front embeds it as it passes (the mold walls stay walls) */
    int frozen_wall;
    /* 1: the rule reads the viscosities (the melt's from the export or the
     * scene's law, per touching bead and step); 0: the melt's only where
     * the export has one (no law evaluated) */
    int viscosities;
    /* enum ms_capture_outcome; called from the run's threads at once: it
     * must not write the state (only *in->held_m) */
    int (*captured)(void *state, const struct ms_capture_input *in);
};
MS_API extern const struct ms_capture_rule ms_capture_depth;  /* the method's reading */
MS_API extern const struct ms_capture_rule ms_capture_wall;   /* race of rates at a wall */
MS_API extern const struct ms_capture_rule ms_capture_engulf; /* embedded with the front */
MS_API extern const struct ms_capture_rule ms_capture_balance; /* moment balance (default) */

/* Look-up by name, NULL when unknown; the lists, for messages and --help.
 * ms_dem_plan refuses an unknown name, with the known ones. */
MS_API const struct ms_scheme *ms_scheme_find(const char *name);
MS_API const struct ms_capture_rule *ms_capture_find(const char *name);
MS_API size_t ms_schemes(const struct ms_scheme *const **all);
MS_API size_t ms_capture_rules(const struct ms_capture_rule *const **all);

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
    double capture_time_s;  /* when the frozen layer captured it (s: the start of that step);
                               NAN while not captured */
    unsigned tears;         /* times the flow tore it out of the skin (balance reading) */
};

/* Where the beads sit against the frozen layer at the simulation's time
 * (ms_sim_skin), in the filled cavity (the gate's beads not counted), and
 * what the nominal content puts there: n0 = phi_v / V_bead centres per
 * volume of melt, in the volumes a centre can reach (a radius off the mold
 * walls). */
struct ms_sim_skin {
    size_t inside;              /* centres inside the frozen layer, |z| > H/2 - s */
    size_t at_surface;          /* centres outside it, the bead's surface within
                                   MS_SKIN_SURFACE_BAND r of the frozen surface */
    double expected_inside;     /* n0 x the volume of |z| in (H/2 - s, H/2 - r) */
    double expected_at_surface; /* n0 x the volume of the band's centres, |z| within
                                   MS_SKIN_SURFACE_BAND r of H/2 - s - r */
    size_t tears;               /* tear-outs over the run, summed over the beads */
};


/* Stages of a step, timed (wall clock of the thread that runs the
 * simulation): insertion, field sample with the capture test, pair list
 * (rebuilds and teleported beads), contacts (bead-bead and walls), and
 * integration with gate exit and fountain. */
enum ms_sim_stage {
    MS_STAGE_INSERT,
    MS_STAGE_SAMPLE,
    MS_STAGE_PAIRS,
    MS_STAGE_CONTACTS,
    MS_STAGE_INTEGRATE,
    MS_SIM_STAGES
};
MS_API const char *ms_sim_stage_name(int stage);

struct ms_sim_counts {
    size_t inserted, frozen, in_melt, in_gate;
    size_t fountain_moves;     /* beads moved by the fountain mapping */
    size_t gate_exits;         /* beads that left the gate */
    size_t deferred;           /* insertions postponed (no free spot found) */
    size_t deferred_moves;     /* gate exits and fountain moves put off (no free spot) */
    size_t exits_off_layer;    /* gate exits placed up to d beside the mapped layer (it was full) */
    double max_overlap_ratio;  /* largest bead-bead overlap over the run / d */
    double max_overlap_t_s, max_overlap_x_m; /* where and when it was seen (x of one bead) */
    unsigned long long overlap_caps; /* pairs moved back to the overlap cap (method scheme) */
    double max_wall_overlap_ratio; /* largest overlap with the gate walls, inlet, shoulder and
                                    * end wall (and the mold walls with freezing off) / d; the
                                    * frozen surface is the capture rule's, not counted */
    unsigned long steps;
    unsigned long pair_rebuilds;  /* Verlet list rebuilds */
    double contacts_per_particle; /* mean over the last step */
    unsigned long long bead_steps;      /* beads sampled and moved, summed over the steps */
    unsigned long long captured_skipped; /* bead-steps of captured beads, skipped */
    unsigned long long sweeps;       /* overlap projection sweeps (stokes scheme), 0 otherwise */
    unsigned long long gate_substeps; /* gate substeps run before a step's own (stokes) */
    unsigned long long surface_skipped; /* bead-steps of free beads whose frozen fraction was
                                      * not read: surely clear of the frozen surface */
    unsigned long long surface_misses; /* bead-steps that reached the surface just after such a
                                      * step (their frozen speed taken as 0; 0 expected) */
    unsigned long long euler_steps;  /* bead-steps advected by Euler's step, not Adams-
                                      * Bashforth's (stokes): right after an insertion or a
                                      * jump, or where the extrapolation was limited */
    double stage_s[MS_SIM_STAGES];      /* seconds per stage (not deterministic) */
};

typedef struct ms_sim ms_sim;

/* A simulation of `scene` in `fields` (borrowed: both must outlive it). */
MS_API int ms_sim_create(const struct ms_scene *scene, const ms_fields *fields, ms_sim **out);
MS_API void ms_sim_free(ms_sim *sim);

/* Threads inside one run (1 to MS_SIM_MAX_WORKERS; 1 by default): the
 * field samples and capture tests, the walls, the velocities and the
 * advection of a step (the stokes gate substeps beside it), and the cell
 * sort and pair search of a pair-list rebuild are split over them by
 * bead; the pair visits (the stokes scheme's sweeps, the method's forces)
 * over two blocks of cell columns, then the pairs across. The result is
 * the same bytes for any number (two or more use two for the pairs). */
#define MS_SIM_MAX_WORKERS 16
MS_API int ms_sim_set_workers(ms_sim *sim, unsigned n);

/* Advance one step; run until the end time. */
MS_API int ms_sim_step(ms_sim *sim);
MS_API int ms_sim_run(ms_sim *sim);
/* Step while the simulation's time is below t_s (simulated seconds) and
 * the end time is not reached: the same steps as ms_sim_run, so a run
 * advanced in pieces gives the same bytes. */
MS_API int ms_sim_run_until(ms_sim *sim, double t_s);
/* Where a simulation another thread is stepping has got to (time in s,
 * beads, bead-steps so far), as of its last finished step; safe to call
 * while it runs. */
MS_API void ms_sim_progress(const ms_sim *sim, double *t_s, size_t *beads,
                            unsigned long long *bead_steps);
/* The cost of this scene's steps on this machine: a simulation of it from
 * the start for about `wall_s` seconds (or to its end), its CPU time per
 * bead-step into *ns (rough for the whole run: the first steps carry fewer
 * beads and contacts than the later ones), the bead-steps and steps it
 * took into *bead_steps and *steps. */
MS_API int ms_sim_measure_cost(const struct ms_scene *scene, const ms_fields *fields,
                               double wall_s, double *ns, unsigned long long *bead_steps,
                               unsigned long *steps);
/* 1 once the end time is reached. */
MS_API int ms_sim_done(const ms_sim *sim);

MS_API double ms_sim_time_s(const ms_sim *sim);
/* The front position x_f at the simulation's time (m): the melt has reached
 * x <= x_f. */
MS_API double ms_sim_front_x_m(const ms_sim *sim);
MS_API const struct ms_plan *ms_sim_plan(const ms_sim *sim);
MS_API const struct ms_scene *ms_sim_scene(const ms_sim *sim);
/* Beads inserted so far. */
MS_API size_t ms_sim_count(const ms_sim *sim);
/* Bead number i (0 .. ms_sim_count - 1, in insertion order, whatever its
 * place in memory: [numerics] sort_every reorders the arrays). */
MS_API void ms_sim_particle(const ms_sim *sim, size_t i, struct ms_particle *out);
/* Counts of the beads by state and of the events of the run. */
MS_API int ms_sim_counts(const ms_sim *sim, struct ms_sim_counts *out);
/* Where the beads sit against the frozen layer now (struct ms_sim_skin). */
MS_API int ms_sim_skin(const ms_sim *sim, struct ms_sim_skin *out);

/* Checkpoints (src/dem/checkpoint.c; docs/reliability.md "Checkpoints"):
 * the whole state of the n simulations of one run (the seeds, in order),
 * each at a step boundary, in one HDF5 file: every bead array (positions,
 * the pair list's reference positions, velocities, sampled flow, radius,
 * mass, frozen thickness seen, capture memory, capture time, state,
 * generation, cell),
 * the cell and Verlet pair lists in their order, the random stream's state
 * (gsl_rng_state bytes, generator name checked), time, step, insertion
 * carry and every counter of ms_sim_counts. Loaded into simulations made
 * by ms_sim_create from the same scene and export, the run continues to
 * the same bytes as one never stopped. */

/* What a run's checkpoint must match to be resumed; texts, compared line by
 * line (the first differing line is named). */
struct ms_run_identity {
    const char *scene;         /* ms_scene_describe: the effective scene */
    const char *export_files;  /* ms_export_files_identity: the export's content */
};
/* Write the checkpoint (after ms_output_check of `path`) whole or not at
 * all: a temporary file in the same folder, flushed to disk, renamed over
 * `path`; a `complete` mark is written last and every dataset carries a
 * Fletcher32 checksum. MS_ERR_IO when it cannot be written. */
MS_API int ms_sim_checkpoint_write(const char *path, const ms_sim *const *sims, size_t n,
                                   const struct ms_run_identity *id);
/* Check that `path` is a complete checkpoint of n simulations written by
 * this moldseg version for this identity, without reading the state:
 * MS_ERR_INPUT naming what differs (version, the first scene or export
 * line, the seed count) or that the file is not a checkpoint, is
 * incomplete or damaged; MS_ERR_IO when it cannot be opened. */
MS_API int ms_sim_checkpoint_check(const char *path, size_t n, const struct ms_run_identity *id);
/* ms_sim_checkpoint_check, then the state of simulation k into sims[k]
 * (each fresh from ms_sim_create with this run's scene, seed + k, and
 * fields; its plan must match the checkpoint's). On failure the
 * simulations are left unusable (free them). */
MS_API int ms_sim_checkpoint_read(const char *path, ms_sim *const *sims, size_t n,
                                  const struct ms_run_identity *id);

#ifdef __cplusplus
}
#endif
#endif /* MOLDSEG_DEM_H */
