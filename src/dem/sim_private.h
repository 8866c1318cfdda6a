/* moldseg — the DEM module's own state and the functions its files share
 * (private to src/dem). */
#ifndef MOLDSEG_DEM_SIM_PRIVATE_H
#define MOLDSEG_DEM_SIM_PRIVATE_H

#include "moldseg/dem.h"

#include "common/pool.h"

#include <math.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include <gsl/gsl_rng.h>

/* Workspace of the fountain mapping (fountain.c), sized for the export's
 * layers before the step loop. */
struct ms_fountain_ws {
    size_t cap;
    double *hz, *hu, *psi;            /* owned, [cap] */
};

/* The cache line of current x86 and arm64 cores (64 bytes): a record that
 * one thread writes while another reads its neighbours starts a line of
 * its own (false sharing made the two-thread pair search of the contact
 * benchmark, tools/bench/contact, up to 1.8x slower, docs/performance.md). */
#define MS_DEM_LINE 64

/* A thread's share of a pair-list rebuild (workspace): the pairs of its
 * beads, joined into the list in bead order. */
struct ms_dem_pair_share {
    _Alignas(MS_DEM_LINE) int32_t *pa, *pb;
    uint32_t *ga, *gb;
    size_t np, cap;
};

/* Samples, rebuilds and moves below this many beads run on one thread (a
 * wake-up costs more). */
#define MS_DEM_SPLIT_MIN_BEADS 2048

/* Blocks of a step's pair visits (the stokes scheme's sweeps, the method's
 * forces): the beads of the cells below sim->split_cell are block 0, the
 * others block 1 (the split: the middle of the melt's extent for the
 * sweeps, ms_dem_blocks_split; the list's middle pair for the method's
 * forces, ms_dem_blocks_split_by_pairs). A pair of one
 * block moves no bead of the other, so the two blocks' pairs are visited
 * at once, and the pairs across them (MS_DEM_ACROSS) after both. The
 * order of the visits, and so the result, is the same on any number of
 * threads. */
#define MS_DEM_BLOCKS 2

#define MS_DEM_ACROSS MS_DEM_BLOCKS

/* A chunk of the moves' advection (moves.c): how many of its beads wait
 * for the pass in bead order (listed in moves_due from the chunk's first
 * bead on), the bead it stopped at (SIZE_MAX: none) and why, and whether
 * a bead moved half the skin. */
struct ms_dem_chunk {
    size_t ndue, bad;
    const char *why;
    int rebuild;
};

/* What one block's visits found (merged in block order). */
struct ms_dem_found {
    double max_overlap, max_overlap_t, max_overlap_x; /* as ms_sim's, this step */
    int32_t bad_a, bad_b;
    int cap_due;
    size_t ncontacts;                 /* pairs met touching */
    double worst;                     /* largest overlap / contact distance of a sweep */
};

/* A pair of beads as a step's visits read it: its two beads, not its
 * index in the pair list (one load less before the positions). */
struct ms_dem_pair {
    int32_t i, j;
};

/* A block's lists (workspace, not state; grown as needed); on lines of its
 * own, since a block's thread writes its counts pair by pair. */
struct ms_dem_block {
    _Alignas(MS_DEM_LINE) struct ms_dem_pair *valid; /* the block's pairs this step visits
                                         (ms_dem_valid_lists: at the stokes scheme's
                                         MS_PROJECT_START, before the method's forces),
                                         in pair-list order */
    size_t nvalid, cap_valid;
    struct ms_dem_pair *active;       /* of those, the ones near contact */
    size_t nactive, cap_active;
    int32_t *pushed;                  /* [cap] beads of the block a sweep after the first
                                         moved (each once; blocks 0 and 1) */
    size_t npushed;
    int nomem;                        /* a list could not grow */
    struct ms_dem_found found;
};

/* Every per-bead array of a simulation, [cap] elements each, one line a
 * quantity: X(element type, field of struct ms_sim, dataset name in a
 * checkpoint (NULL: workspace, not state), units). beads.c grows and frees
 * them all and lists them for the checkpoint, which saves the named ones
 * in this order (n elements each). A new per-bead quantity is one line
 * here (and what sets it when a bead is placed). */
#define MS_DEM_BEAD_ARRAYS(X) \
    X(double, x, "x", "m")                 /* position */ \
    X(double, y, "y", "m") \
    X(double, z, "z", "m") \
    X(double, x0, "x0", "m")               /* reference position of the pair list */ \
    X(double, y0, "y0", "m") \
    X(double, z0, "z0", "m") \
    X(double, vx, "vx", "m/s")             /* velocity of the step */ \
    X(double, vy, "vy", "m/s") \
    X(double, vz, "vz", "m/s") \
    X(double, ux, "ux", "m/s")             /* fluid velocity sampled this step (stokes: \
                                              NAN, no sample on the path yet) */ \
    X(double, uz, "uz", "m/s") \
    X(double, rad, "radius", "m")          /* radius */ \
    X(double, mass, "mass", "kg") \
    X(double, s, "frozen_m", "m")          /* frozen thickness at the bead this step (NAN: \
                                              not seen; -inf: not read, clear of \
                                              the surface) */ \
    X(double, held, "held_m", NULL)        /* the capture rule's memory (its units) */ \
    X(double, tcap, "capture_time", "s")   /* the start of the step that captured it; \
                                              NAN while not captured */ \
    X(unsigned char, state, "state", NULL) /* enum ms_particle_state */ \
    X(unsigned char, moved, "moved", NULL) /* teleported this step (gate exit, fountain) */ \
    X(uint32_t, gen, "generation", NULL)   /* bumped when a bead teleports: its old \
                                              pairs die */ \
    X(uint32_t, cell, "cell", NULL)        /* cell of the reference position */ \
    X(uint32_t, tears, "tears", NULL)      /* times the flow tore it out of the skin */ \
    X(uint32_t, id, "id", NULL)            /* the bead's number, in insertion order (what \
                                              outputs and messages call it; its place in \
                                              the arrays changes when they are sorted) */ \
    X(int32_t, next, "cell_next", NULL)    /* cell list chain */ \
    X(int32_t, jumped, NULL, NULL)         /* the beads teleported this step, [njumped] \
                                              (saved by the checkpoint with its count) */ \
    X(double, fx, NULL, "N")               /* contact force of the step (method) */ \
    X(double, fy, NULL, "N") \
    X(double, fz, NULL, "N") \
    X(int32_t, sorted, NULL, NULL)         /* rebuild: bead indices in cell order */ \
    X(uint32_t, rank, NULL, NULL)          /* rebuild: bead i is sorted[rank[i]] */ \
    X(uint32_t, ccx, NULL, NULL)           /* rebuild: cell coordinates of bead i */ \
    X(uint32_t, ccy, NULL, NULL) \
    X(uint32_t, ccz, NULL, NULL) \
    X(double, cand_x, NULL, "m")           /* rebuild: what the candidate test reads, \
                                              in cell order: reference position, \
                                              radius, index, 1 when captured */ \
    X(double, cand_y, NULL, "m") \
    X(double, cand_z, NULL, "m") \
    X(double, cand_r, NULL, "m") \
    X(int32_t, cand_i, NULL, NULL) \
    X(uint32_t, cand_frozen, NULL, NULL) \
    X(double, zwall, NULL, "m")            /* stokes: |z| limit of each bead in this \
                                              step's sweeps */ \
    X(unsigned char, push_mark, NULL, NULL) /* stokes: 1 while listed in its block's \
                                              pushed */ \
    X(int32_t, gate_beads, NULL, NULL)     /* stokes: the gate beads of a substep */ \
    X(double, gate_push, NULL, "m")        /* stokes: how far the gate sweeps moved the bead \
                                              since its gate list (at most; INFINITY: not \
                                              in it) */ \
    X(double, xo, NULL, "m")               /* the moves: position before the step's \
                                              advection */ \
    X(double, yo, NULL, "m") \
    X(double, zo, NULL, "m") \
    X(int32_t, moves_due, NULL, NULL)      /* the moves: beads for the pass in bead order \
                                              (each chunk's from its first bead on) */ \
    X(int32_t, moves_due_gate, NULL, NULL) /* the same of the gate beads */ \
    X(uint32_t, at, NULL, NULL)            /* bead number k is at index at[k] (id's \
                                              inverse) */ \
    X(double, scratch, NULL, NULL)         /* the sort's gathering buffer (8 bytes a bead) */ \
    X(int32_t, gate_rank, NULL, NULL)      /* stokes: the gate beads' sort positions by \
                                              strip along y (the gate's pair search) */

/* One per-bead array of the table (beads.c). */
enum ms_dem_bead_type { MS_DEM_F64, MS_DEM_U8, MS_DEM_U32, MS_DEM_I32, MS_DEM_OTHER };
struct ms_dem_bead_array {
    const char *name;                 /* checkpoint dataset; NULL: workspace */
    const char *units;                /* NULL: none */
    size_t offset;                    /* of the array's pointer in struct ms_sim */
    size_t size;                      /* bytes per element */
    enum ms_dem_bead_type type;
};
/* The table: every per-bead array, the blocks' pushed lists last. */
size_t ms_dem_bead_arrays(const struct ms_dem_bead_array **all);
/* The array of entry `a` in sim (void ** into the struct). */
static inline void **ms_dem_bead_ptr(ms_sim *sim, const struct ms_dem_bead_array *a)
{
    return (void **)((char *)sim + a->offset);
}
/* Free every per-bead array. */
void ms_dem_beads_free(ms_sim *sim);
/* The bead arrays in the order of the rebuild's sort (after cells_sort):
 * the bead at index sorted[k] moves to index k in every array that holds
 * a bead's state from step to step (the checkpoint's, and zwall); the
 * lists of bead indices that live across it (jumped) are renumbered; id
 * and at follow. The rebuild's own workspace is made anew after. */
void ms_dem_beads_permute(ms_sim *sim);

/* A rebuild's pair search over beads lo .. hi - 1, appended to the four
 * pair arrays (*np pairs in them, capacity *cap; neighbours.c): its
 * candidate test the plain loop, or eight at a time with AVX-512 where the
 * processor has it; the same pairs in the same order. */
typedef int ms_dem_pairs_fn(const struct ms_sim *sim, size_t lo, size_t hi, int32_t **pa,
                            int32_t **pb, uint32_t **ga, uint32_t **gb, size_t *np,
                            size_t *cap);
/* The search for this processor; `simd` 0: the plain loop ([numerics] simd). */
ms_dem_pairs_fn *ms_dem_pick_pairs(int simd);

struct ms_sim {
    const struct ms_scene *scene;     /* borrowed */
    const ms_fields *fields;          /* borrowed */
    struct ms_plan plan;              /* every derived number of the run */
    const struct ms_scheme *scheme;
    void *scheme_state;               /* owned, made by scheme->create */
    const struct ms_capture_rule *capture;
    void *capture_state;              /* owned, made by capture->create */
    gsl_rng *rng;                     /* the run's only random stream, seeded from the scene */
    ms_fields_accel *acc, *acc_gate, *acc_front;
    ms_fields_slice *slice;           /* the field at t, set once per step for every bead */
    int positional;                   /* the scheme resolves overlaps in position (no forces):
                                         its step->positional */
    unsigned long long sweeps;        /* projection sweeps over the run (stokes scheme) */
    unsigned long long surface_skipped; /* bead-steps whose frozen fraction was not read (clear
                                         * of the frozen surface: sample_range) */
    unsigned long long surface_misses; /* bead-steps that met the surface right after a step
                                        * whose frozen thickness was not read (0 expected) */
    int surface_skip;                 /* 1: skip the frozen fraction far from the surface */
    unsigned long long euler_steps;   /* stokes scheme: bead-steps advected by Euler's step
                                         (no sample before on the path, or the
                                         extrapolation limited) */
    unsigned long long gate_substeps; /* gate substeps run (stokes scheme: plan.gate_substeps
                                         - 1 a step with gate beads) */
    struct ms_dem_block blk[MS_DEM_BLOCKS + 1]; /* the two blocks and the pairs across
                                         (MS_DEM_ACROSS) of this step's sweeps or forces */
    uint32_t split_cell;              /* cells from this one on are block 1 (this step) */
    struct ms_dem_valid_share {       /* ms_dem_valid_lists' second half of the pair list:
                                         its valid pairs of each block, in pair order */
        _Alignas(MS_DEM_LINE) struct ms_dem_pair *list[MS_DEM_BLOCKS + 1];
        size_t n[MS_DEM_BLOCKS + 1], cap[MS_DEM_BLOCKS + 1];
        int nomem;
    } vshare;
    ms_pool *pool;                    /* threads for the samples inside a step; NULL: one */

    double t;                         /* s */
    unsigned long step;
    int started, inserting;
    double carry;                     /* fractional beads owed to the gate */
    /* a size distribution's inflow so far, by its basis (glass volume, m^3,
     * or beads): each class's and all (ms_dem_psd_tally makes them anew
     * from the beads) */
    double psd_have[MS_SCENE_MAX_CLASSES], psd_total;

    int has_w, tracer, contacts, freezing;
    double front_viscosity;           /* Pa s, ms_dem_front_viscosity_Pa_s */

    /* particles, struct of arrays [cap]: the arrays of MS_DEM_BEAD_ARRAYS
     * below (beads.c grows, frees and lists them), and the blocks' pushed
     * lists */
    size_t n, cap;
#define MS_DEM_BEAD_FIELD(type, field, saved, units) type *field;
    MS_DEM_BEAD_ARRAYS(MS_DEM_BEAD_FIELD)
#undef MS_DEM_BEAD_FIELD
    size_t njumped;                   /* beads teleported this step, listed in jumped */
    struct ms_dem_chunk *chunks;      /* [cap_chunks] the moves' chunks, the gate beads' last */
    size_t cap_chunks;
    size_t moves_before;              /* the moves' pass in bead order is at this bead: the
                                         beads after it are where they were before the
                                         step's advection (xo, yo, zo; ms_dem_overlaps);
                                         SIZE_MAX outside that pass */

    /* cell list of the reference positions, cells >= d + skin; epoch
     * stamps instead of clearing */
    size_t ncx, ncy, ncz;
    double csx, csy, csz;
    double icsx, icsy, icsz;          /* 1 / cell size, 1/m (ms_dem_cell_axis_inv) */
    int32_t *head;
    uint32_t *stamp;
    uint32_t epoch;

    /* Workspace of a full rebuild (ms_dem_pairs_rebuild; not state: made
     * anew by each rebuild, never saved): the beads sorted by cell
     * (counting sort; cells ascending, beads of a cell in descending
     * index, the order of the cell list's chains), so that the cells of
     * a stencil row along z are one contiguous range. */
    uint32_t *cell_start;             /* [cells + 1]: cell c is sorted[cell_start[c] ..
                                         cell_start[c + 1] - 1] (the cells in reach of
                                         a bead's half stencil only) */
    uint32_t *cell_count;             /* [cells] beads per cell while sorting; 0 between */
    uint32_t *share_count[2];         /* the same for the sort's second share ([1]; [0]
                                         unused: cell_count), made with the pool */
    double *inlet_near;               /* [5 cap_inlet_near] the gate beads an insertion
                                         is tested against (gate.c): x, y, z, r, u */
    size_t cap_inlet_near, ninlet_near;
    int32_t *gate_pairs;              /* [2 cap_gate_pairs] their pairs near contact */
    size_t cap_gate_pairs, ngate_pairs;
    uint32_t *gate_bin_start;         /* [2 cap_gate_bins] the gate's pair search: where
                                         each strip along y starts, and its cursor */
    size_t cap_gate_bins;

    /* Verlet pair list: every pair closer than r_i + r_j + skin at its
     * reference positions; rebuilt when a bead has moved skin/2 (the skin
     * is plan.skin_m) */
    double rmax;                      /* largest bead radius, m */
    size_t npairs, cap_pairs;
    int32_t *pa, *pb;
    uint32_t *ga, *gb;
    struct ms_dem_pair_share pshare[MS_SIM_MAX_WORKERS];
    int rebuild;
    unsigned long rebuilds;
    unsigned long long far_refreshed; /* beads the stokes sweeps pushed past half the skin
                                         that got new pairs without a rebuild (a count
                                         for the tests; not in the outputs) */
    ms_dem_pairs_fn *range_pairs;     /* the rebuild's pair search (ms_dem_pick_pairs) */

    /* gate state of this step */
    size_t nl;
    const double *zeta;               /* owned by the field cache */
    double *gate_prof;                /* cavity inlet profile u(zeta) [nl] */
    double *front_prof;               /* profile at the front [nl] */
    struct ms_fountain_ws fountain_ws;
    double gate_ratio;                /* h0 / (Hg/2) */
    double gate_umax;                 /* largest gate velocity, m/s */
    double s0;                        /* frozen thickness at the inlet, m */
    double gate_q;                    /* flow per unit width, m^2/s */

    size_t fountain_moves, gate_exits, deferred, ncontacts;
    size_t deferred_moves;            /* gate exits and fountain moves put off: no free spot */
    unsigned long long bead_steps, captured_skipped; /* see ms_sim_counts */
    size_t exits_off_layer;           /* gate exits placed on a layer beside the mapped one */
    double stage_s[MS_SIM_STAGES];
    double max_overlap;               /* largest bead-bead overlap / contact distance so far */
    double max_overlap_t, max_overlap_x; /* when and where (s, m) */
    int cap_due;                      /* a contact this step came near the overlap cap */
    unsigned long long overlap_caps;  /* pairs moved back to the cap (method scheme) */
    double max_wall_overlap;          /* largest wall overlap / d so far (ms_sim_counts) */
    int32_t bad_a, bad_b;             /* a pair beyond MS_RUN_MAX_OVERLAP (-1: none) */
    /* published after every step for ms_sim_progress (another thread may
     * read them while this one steps) */
    _Atomic double pub_t;
    _Atomic unsigned long long pub_bead_steps;
    _Atomic size_t pub_n;
};

/* The step hooks of a scheme (struct ms_scheme's step), in the order the
 * step calls them (sim.c, ms_sim_step): pair list → gate → insert → sample
 * field and capture → forces → moves (before_moves beside the velocities
 * and advection, then integrate's gate exits and fountain) → after_moves.
 * NULL: nothing. */
struct ms_dem_step {
    /* 1: overlaps are resolved in position after the moves; a cavity
     * bead's step velocity comes from its samples (Adams-Bashforth's
     * second order, sample_range); no forces */
    int positional;
    /* the forces of the step into fx, fy, fz (before the moves) */
    int (*forces)(ms_sim *sim);
    /* before the gate beads' moves (the stokes scheme's gate substeps):
     * it moves the gate beads alone, so the other beads' moves run beside
     * it on the run's other threads */
    int (*before_moves)(ms_sim *sim, double dt);
    /* the step's velocity of free bead i into its vx, vy, vz, reading
     * bead i alone (called from the moves, on any thread) */
    void (*velocity)(ms_sim *sim, size_t i, double dt);
    /* after the moves: the pair list brought up to date for the moved
     * beads, overlaps resolved; *mark as ms_dem_lap's */
    int (*after_moves)(ms_sim *sim, double *mark);
};

/* A thread's share of a pass over the beads: beads lo .. hi - 1. Each
 * bead's work reads what the beads share (the step's slices, the plan)
 * and writes only that bead, so the shares can run at once and the
 * result does not depend on the split. */
struct ms_dem_share {
    size_t lo, hi;
    unsigned long long bead_steps, skipped, euler, surface_skipped, surface_misses;
    double worst;                 /* largest wall overlap / d (the method's walls) */
    int rc;
    char msg[1024];               /* the message of rc, from the thread that ran it */
};
struct ms_dem_bead_job {
    ms_sim *sim;
    int (*fn)(ms_sim *sim, struct ms_dem_share *sh, const void *arg);
    const void *arg;
    unsigned n;
    _Atomic uint64_t free;        /* the chunks not yet taken (ms_dem_take_chunk) */
    struct ms_dem_share share[MS_SIM_MAX_WORKERS];
};
/* Beads a thread takes at a time in the passes over the beads and the
 * moves (our choice: small enough to balance, large enough that a chunk's
 * arrays stream). */
#define MS_DEM_CHUNK 2048
/* The next chunk free for thread t (into *k; 0 when none is left) of the
 * chunks lo .. hi - 1 not yet taken, *free = lo | hi << 32 (start: 0 |
 * nchunks << 32): the even threads take them from the first bead up, the
 * odd ones from the last bead down, so that with two threads each passes
 * over the same half of the beads in every pass of a step (and reads them
 * from its own cache), and takes chunks of the other half only where it
 * is done first. (Taking the next chunk in one order moved about half the
 * beads' arrays from core to core between passes; the same bytes either
 * way.) */
int ms_dem_take_chunk(_Atomic uint64_t *free, unsigned t, size_t *k);
/* fn(sim, share, arg) over every bead, split over the run's threads (one
 * below MS_DEM_SPLIT_MIN_BEADS beads) in chunks of MS_DEM_CHUNK
 * (ms_dem_take_chunk; fn sees one chunk at a time in sh->lo .. hi - 1 and
 * adds to sh's counts, which start at 0; worst: the largest of the
 * chunks'); job->share[0 .. job->n - 1] hold each thread's counts after.
 * Returns the first bead's error, whatever the split. */
int ms_dem_over_beads(ms_sim *sim, int (*fn)(ms_sim *sim, struct ms_dem_share *sh, const void *arg),
                      const void *arg, struct ms_dem_bead_job *job);
/* fn(ctx, t, n) on the run's threads (ms_pool_run), or fn(ctx, 0, 1) on
 * this one where the run is not split (ms_dem_split_threads). */
void ms_dem_split_run(ms_sim *sim, void (*fn)(void *ctx, unsigned t, unsigned n), void *ctx);
/* Time since *mark goes to stage `st`; *mark moves on. */
void ms_dem_lap(ms_sim *sim, int st, double *mark);
/* MS_ERR_RUN: bead i `why` (went through a wall, ...) at this step. */
int ms_dem_lost(const ms_sim *sim, size_t i, const char *why);

/* The frozen thickness the walls of bead i see (m): its own frozen layer
 * when the reading makes the frozen surface a wall, else 0 (the mold
 * wall); 0 before the bead has seen one. */
static inline double ms_dem_wall_frozen_m(const ms_sim *sim, size_t i)
{
    return sim->capture->frozen_wall && isfinite(sim->s[i]) ? sim->s[i] : 0.0;
}

/* The layer interval of the export's layers zeta[0 .. n - 1] (ascending,
 * n >= 2) that holds ze: the largest l <= n - 2 with zeta[l] <= ze (0 below
 * the first). */
static inline size_t ms_dem_layer_interval(const double *zeta, size_t n, double ze)
{
    size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (zeta[mid] <= ze)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

/* Closest a bead's centre comes to a wall: its radius, 0 for tracers. */
static inline double ms_dem_margin(const ms_sim *sim, size_t i)
{
    return sim->tracer ? 0.0 : sim->rad[i];
}

/* The gate (gate.c): the film gate's velocity at layer z (m/s; the
 * cavity inlet's flowing profile stretched to the gate), its state for
 * this step, the insertion, and a bead placed by hand or by the inflow. */
double ms_dem_gate_velocity(const ms_sim *sim, double z);
int ms_dem_gate_prepare(ms_sim *sim);
int ms_dem_insert_step(ms_sim *sim, double dt);
int ms_dem_initial_fill(ms_sim *sim);
/* A stokes bead teleported: the sample Adams-Bashforth's step would take
 * as its last one is not on its path any more (none: its next step is
 * Euler's). */
void ms_dem_forget_last_sample(ms_sim *sim, size_t i);

/* The bead-skin interaction (skin.c): bead i, sampled this step (its
 * frozen thickness s[i] now, s_old the step before, NAN: none seen), asked
 * to the capture rule with the melt's shear rate and viscosity on the
 * flowing side of its frozen surface and the front's viscosity; captured,
 * or torn out and landed where the rule says (not in the final state's
 * test, `final`: no step follows to resolve the move). Writes only bead i. */
int ms_dem_skin_test(ms_sim *sim, size_t i, double s_old, int final);
/* The capture test of the depth and engulf readings: MS_CAPTURE_HELD once
 * the bead is embedded in a frozen layer to theta r (capture_depth.c). */
int ms_dem_captured_at_theta(void *state, const struct ms_capture_input *in);
/* The viscosity of the material at the freezing front (Pa s): the
 * scene's law's eta0 at its no-flow temperature (the surface of the
 * frozen layer is that isotherm). */
double ms_dem_front_viscosity_Pa_s(const struct ms_scene *scene);

/* The moves of a step of dt (moves.c): the scheme's gate substeps
 * (before_moves) and every bead's velocity and advection, on the run's
 * threads, then in bead order the gate exits and fountain jumps. */
int ms_dem_integrate(ms_sim *sim, double dt);

/* The overlap projection (project.c): the stokes scheme's resolution of
 * a step's contacts and walls in position (the pair list made current,
 * Gauss-Seidel sweeps until every overlap is below the tolerance); the
 * time of its rebuilds goes to the pairs stage, the rest to contacts
 * (*mark as ms_dem_lap's). */
int ms_dem_project(ms_sim *sim, double *mark);
/* The z limit of bead i for this step's sweeps (m): a radius inside the
 * gate walls, or inside the frozen surface (the mold wall where there is
 * none). */
double ms_dem_zwall_of(const ms_sim *sim, size_t i);
/* Bead i within the walls of the stokes scheme (its zwall set for this
 * step); a bead already within them stays as it is, bit for bit. */
void ms_dem_clamp_bead(ms_sim *sim, size_t i);
/* One Gauss-Seidel sweep over the valid pairs: each overlapping pair is
 * moved apart along its normal by MS_STOKES_OVER_RELAXATION times its
 * overlap (shared as 1 / r, all to the free bead when the other is
 * captured). MS_PROJECT_START (the first
 * sweep of a step) lists the valid pairs of each block in one pass over
 * the list (the pair list, generations and states do not change during a
 * step's sweeps), then visits them and lists those near contact;
 * MS_PROJECT_FIRST visits the valid ones listed and lists those near
 * contact anew, MS_PROJECT_ACTIVE visits only those,
 * MS_PROJECT_MEASURE visits the valid ones listed and moves none. Returns
 * the largest overlap met, as a share of the contact distance (-1: out of
 * memory for the lists); *touching counts the pairs met overlapping. */
enum { MS_PROJECT_START, MS_PROJECT_FIRST, MS_PROJECT_ACTIVE, MS_PROJECT_MEASURE };
double ms_dem_project_pairs(ms_sim *sim, int pass, size_t *touching);

/* Fountain mapping at the front (fountain.c, docs/method.md step 5), on a
 * workspace made for the export's layer count before the step loop. With
 * U the mean velocity over the half thickness on z0's side and
 * psi(z) = integral_0^z (u - U) dz', a bead at |z0| < z* (u(z*) = U) goes
 * to |z_d| > z* with psi(z_d) = psi(z0), on the same side. A bead at
 * |z0| >= z* stays. `zeta`, `u`: the profile on n layers (ascending zeta),
 * H the thickness. Returns the new z (not limited to a radius off the
 * wall). */
int ms_dem_fountain_ws_init(struct ms_fountain_ws *ws, size_t n_layers);
void ms_dem_fountain_ws_free(struct ms_fountain_ws *ws);
double ms_dem_fountain_map(struct ms_fountain_ws *ws, const double *zeta, const double *u, size_t n,
                           double H, double z0);
/* psi(z) of the same construction, for tests and diagnostics. */
double ms_dem_fountain_psi(struct ms_fountain_ws *ws, const double *zeta, const double *u, size_t n,
                           double H, double z);

/* "a, b, c": the names of the schemes (captures = 0) or capture rules. */
void ms_dem_part_names(char *buf, size_t n, int captures);

/* For tests and tools: stop inserting at the gate (and empty the gate
 * before the first step), and place a bead by hand. */
void ms_sim_set_insertion(ms_sim *sim, int on);
int ms_sim_add_particle(ms_sim *sim, double x_m, double y_m, double z_m);
/* The same with radius r (m), its mass the glass's over its volume (r at
 * most the plan's largest radius: the cells are sized by that). */
int ms_sim_add_particle_r(ms_sim *sim, double x_m, double y_m, double z_m, double r_m);
/* psd_have, psd_total from the beads there are (a resumed run). */
void ms_dem_psd_tally(ms_sim *sim);

/* Room for `need` beads in every per-bead array (they only grow,
 * doubling); MS_ERR_NOMEM naming the count. */
int ms_dem_grow(ms_sim *sim, size_t need);

/* Resize array `ptr` to n elements; on failure keep it and clear `ok`. */
#define MS_DEM_RESIZE(ptr, n, ok) \
    do { \
        void *q_ = realloc((ptr), (n) * sizeof *(ptr)); \
        if (q_) \
            (ptr) = q_; \
        else \
            (ok) = 0; \
    } while (0)

/* Cell list and Verlet pair list (neighbours.c). */
size_t ms_dem_cell_axis(double v, double lo, double cs, size_t n);
/* ms_dem_cell_axis's cell, bit for bit, with a multiplication by the
 * inverse cell size `inv` (1/m) in place of the division (the division is
 * only done for a position within rounding of a cell boundary). */
static inline size_t ms_dem_cell_axis_inv(double v, double lo, double cs, double inv, size_t n)
{
    /* v' = (v - lo) * inv is within a few ulps of the quotient q = (v -
     * lo) / cs: floor(v') is floor(q) unless v' is within rounding of an
     * integer; there (rare) the division decides. The margin, 1e-13 (n +
     * 1), is hundreds of ulps of any v' < n. v' >= n: q > n - 1, the last
     * cell either way. */
    double d = v - lo, c = d * inv;
    if (!(d > 0)) /* cs > 0: the quotient's sign (and NaN) */
        return 0;
    if (c >= (double)(int64_t)n)
        return n - 1;
    int64_t i = (int64_t)c;
    double f = c - (double)i;
    if (fabs(f - 0.5) > 0.5 - 1e-13 * (double)(int64_t)(n + 1))
        return ms_dem_cell_axis(v, lo, cs, n);
    return (size_t)i;
}
void ms_dem_cell_insert(ms_sim *sim, size_t i);
void ms_dem_set_reference(ms_sim *sim, size_t i);
/* Periodic minimum image across the strip (dy, ws in m). */
static inline double ms_dem_wrap_dy(double dy, double ws)
{
    if (dy > 0.5 * ws)
        return dy - ws;
    if (dy < -0.5 * ws)
        return dy + ws;
    return dy;
}
int ms_dem_overlaps(const ms_sim *sim, double x, double y, double z, double r, size_t skip,
                    int gate);
int ms_dem_inlet_near_collect(ms_sim *sim, double x_in, double dt);
int ms_dem_inlet_taken(const ms_sim *sim, double x_in, double y, double z, double r, double age);
int ms_dem_pairs_add_around(ms_sim *sim, size_t i);
int ms_dem_pairs_rebuild(ms_sim *sim);
int ms_dem_pairs_refresh_moved(ms_sim *sim);
/* The pair list's rebuild rule: 1 when bead i has moved more than half the
 * skin from its reference position. */
static inline int ms_dem_past_half_skin(const ms_sim *sim, size_t i)
{
    double ex = sim->x[i] - sim->x0[i], ez = sim->z[i] - sim->z0[i], skin = sim->plan.skin_m;
    double ey = ms_dem_wrap_dy(sim->y[i] - sim->y0[i], sim->plan.strip_width_m);
    return ex * ex + ey * ey + ez * ez > 0.25 * skin * skin;
}
/* The stokes scheme's gate pairs for `substeps` of its substeps, this one
 * (after its advection) and those after it: sim->gate_beads[0 .. ng - 1]
 * (the beads in the gate; those up to nall - 1 have left it) sorted in
 * place by x and their pairs listed (ms_dem_gate_pairs, into
 * sim->gate_pairs, sim->ngate_pairs of them) within a reach that grows
 * with the substeps served (1.5 contact distances for one): they move
 * past each other too fast for the step's pair list. */
int ms_dem_gate_list(ms_sim *sim, size_t ng, size_t nall, unsigned substeps);
/* The most substeps one gate list serves (ms_dem_gate_list): 1 + 0.125 /
 * plan.step_relative_motion (1 below two), so that its reach stays within
 * 2 contact distances. */
unsigned ms_dem_gate_list_life(const ms_sim *sim);
/* 1 while the gate list still holds every pair of the gate beads
 * sim->gate_beads[0 .. ng - 1] that can touch: each was in it, and the
 * sweeps since it was made moved no two of them together by more than
 * the list's allowance beyond the advection its reach covers. */
int ms_dem_gate_list_holds(const ms_sim *sim, size_t ng);
/* A substep's overlaps of the gate beads sim->gate_beads[0 .. ng - 1]
 * (already advected): Gauss-Seidel sweeps over the pairs of
 * ms_dem_gate_list whose beads are both still in the gate (x < 0), and the
 * gate walls of those ng beads, until every overlap is below the
 * tolerance. */
void ms_dem_project_gate(ms_sim *sim, size_t ng);
/* The gate pairs of order[0 .. ng - 1] (sorted by x) into sim->gate_pairs
 * (*np of them): each bead against those after it within `factor` times
 * the largest diameter along x and `factor` contact distances in space,
 * in the order of the sort (a, then b), as one scan over the whole list
 * lists them. With `strips` the beads after a are looked for in a's strip
 * along y and the two beside it only (a strip is at least the reach wide;
 * three strips at least, else one), each strip's beads in sort order,
 * merged, so that the cost per bead does not grow with the strip's
 * width; the pairs and their order are the whole scan's (strips = 0;
 * test gate_pairs_by_strips_are_the_whole_scan). 0 when out of memory. */
int ms_dem_gate_pairs(ms_sim *sim, const int32_t *order, size_t ng, double factor, size_t *np,
                      int strips);
/* The threads a pass over the beads or the pairs is split over: the run's
 * pool, one below MS_DEM_SPLIT_MIN_BEADS beads. */
static inline unsigned ms_dem_split_threads(const ms_sim *sim)
{
    return (sim->pool && sim->n >= MS_DEM_SPLIT_MIN_BEADS) ? ms_pool_size(sim->pool) : 1;
}
/* Share t of a pass split in two at most (the run's first two threads;
 * a thread beyond them has none: 0): items *lo .. *hi - 1 of count. */
static inline int ms_dem_share_of_two(size_t count, unsigned t, unsigned n, size_t *lo,
                                      size_t *hi)
{
    if (t >= 2)
        return 0;
    n = n < 2 ? n : 2;
    *lo = count * t / n;
    *hi = count * (t + 1) / n;
    return 1;
}
/* The block of bead i this step (0 or 1; a split first). */
static inline int ms_dem_bead_block(const ms_sim *sim, size_t i)
{
    return sim->cell[i] >= sim->split_cell;
}
/* The block of pair q this step: its beads' (MS_DEM_ACROSS when they
 * differ). */
static inline int ms_dem_pair_block(const ms_sim *sim, struct ms_dem_pair q)
{
    int a = ms_dem_bead_block(sim, (size_t)q.i), b = ms_dem_bead_block(sim, (size_t)q.j);
    return a == b ? a : MS_DEM_ACROSS;
}

/* Room for n entries in *list (capacity *cap, doubling from 1024); 0 when
 * out of memory. */
static inline int ms_dem_list_reserve(struct ms_dem_pair **list, size_t *cap, size_t n)
{
    if (*cap >= n)
        return 1;
    size_t c = *cap ? 2 * *cap : 1024;
    c = c > n ? c : n;
    struct ms_dem_pair *a = realloc(*list, c * sizeof *a);
    if (!a)
        return 0;
    *list = a;
    *cap = c;
    return 1;
}

/* Pair q appended to *list (n entries, capacity *cap, doubling); 0 when
 * out of memory. */
static inline int ms_dem_list_add(struct ms_dem_pair **list, size_t *n, size_t *cap,
                                  struct ms_dem_pair q)
{
    if (*n == *cap && !ms_dem_list_reserve(list, cap, *n + 1))
        return 0;
    (*list)[(*n)++] = q;
    return 1;
}

/* Set this step's blocks: the split at the middle of the melt's extent
 * along x, from the gate inlet to the front at sim->t (the end wall once
 * filled); the beads in between are about evenly shared. */
void ms_dem_blocks_split(ms_sim *sim);
/* The method's split: at the cell column of the middle pair of the list
 * (its first bead's cell; a rebuild lists the pairs bead by bead, and the
 * beads are in cell order after each sort, so the two blocks hold about
 * as many pairs: roughly, as beads inserted or teleported since the last
 * sort add theirs out of that order, and sort_every = 0 never sorts);
 * ms_dem_blocks_split where there are none. It sets the balance only, not
 * the result's independence of the thread count. Made from the
 * list and the cells alone (a checkpoint's state): the same split on
 * resume. */
void ms_dem_blocks_split_by_pairs(ms_sim *sim);
/* The pairs of the list a step visits (the generations current, not both
 * frozen, both in the gate or both in the cavity) into the valid lists of
 * their blocks (a split first), each in pair order: one pass
 * over the list, for the stokes scheme's sweeps and the method's forces
 * (on two threads, the second half of the list into sim->vshare, then
 * appended: the same lists). 0 when a list could not grow (that block's
 * nomem set). */
int ms_dem_valid_lists(ms_sim *sim);
/* fn(ctx, b) for the blocks 0 .. MS_DEM_BLOCKS - 1, at once on the run's
 * threads (in order on one). */
void ms_dem_run_blocks(ms_sim *sim, void (*fn)(ms_sim *sim, int b, void *ctx), void *ctx);

/* Method scheme: move every pair that overlaps more than cap (a share of
 * its contact distance) back to the cap, Gauss-Seidel over the pair list,
 * a few sweeps; the number of pair moves is added to sim->overlap_caps. */
void ms_dem_cap_overlaps(ms_sim *sim, double cap);

#endif /* MOLDSEG_DEM_SIM_PRIVATE_H */
