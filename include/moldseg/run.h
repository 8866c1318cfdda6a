/* moldseg — run: a scene's DEM pass from its export to its report.
 *
 * ms_run_load_fields reads the scene's export into the field cache with
 * every scene option that shapes the fields; ms_run_seeds runs the
 * scene's [numerics] seeds on it (seed, seed + 1, ...; one simulation a
 * seed, in parallel) with the run's checkpoints, progress and snapshots,
 * and combines their reports (report.h). `moldseg run` is these two calls;
 * a library caller that makes them gets the same report from the same
 * scene.
 */
#ifndef MOLDSEG_RUN_H
#define MOLDSEG_RUN_H

#include "moldseg/api.h"

#include <stddef.h>

#include "moldseg/dem.h"
#include "moldseg/fields.h"
#include "moldseg/report.h"
#include "moldseg/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The field cache of a scene's run: its export read (the quantities a run
 * uses; not temperature) and made into fields with the scene's options
 * (thickness, [numerics] interpolation, continuity, frozen_sqrt_time).
 * `summary` (n bytes; may be NULL) gets the importer's one-line summary. */
MS_API int ms_run_load_fields(const struct ms_scene *scene, char *summary, size_t n,
                              ms_fields **out);

#define MS_SNAPSHOT_FRAMES 50 /* snapshots over a run when no interval is given */

/* What a run does besides stepping (all optional; zero: nothing). */
struct ms_run_options {
    /* Checkpoints (ms_sim_checkpoint_write: one file, every seed's state). */
    const char *checkpoint;    /* write checkpoints here; NULL: none */
    double checkpoint_every_s; /* simulated seconds between checkpoints, at the first step
                                  boundary at or after start + k every; 0: only when a
                                  signal stops the run */
    const char *resume;        /* continue from this checkpoint (NULL: from the start) */
    struct ms_run_identity id; /* of this run: written, and checked on resume */
    /* Progress while the seeds run (NULL: none): called about four times a
     * second from the thread that waits for them, with the slowest seed's
     * time (s), the end time, and beads and bead-steps summed over the
     * seeds. */
    void (*progress)(void *arg, double t_s, double end_s, size_t beads,
                     unsigned long long bead_steps);
    void *progress_arg;
    /* Snapshots of the beads (NULL: none; e.g. ms_vis_particles_snapshot):
     * called from the thread that runs the seeds, with every seed's
     * simulation at the same step boundary: where the run starts (or
     * resumes), at the first step boundary at or after start + k
     * snapshot_every_s (k = 1, 2, ...; simulated seconds; <= 0: (end -
     * start) / MS_SNAPSHOT_FRAMES; at most one a step), and at the end
     * time. A non-zero return ends the run with that code (its message
     * is kept). Snapshots split the run into phases like checkpoints do:
     * the report is the same bytes with them as without. */
    double snapshot_every_s;
    int (*snapshot)(void *arg, const ms_sim *const *sims, size_t n);
    void *snapshot_arg;
};

/* The scene's [numerics] seeds runs (seed, seed + 1, ...), on `threads`
 * threads (0: the seeds at once up to the cores this process may use, one
 * thread each; more threads than seeds split each run), combined
 * (ms_report_combine). `o` may be NULL (no checkpoints, progress or
 * snapshots). With a checkpoint path, a run stopped by a signal
 * (MS_ERR_STOPPED) writes every seed's state at its step boundary there
 * before it returns, and the message says so; with `resume` the seeds
 * continue from that file, after its identity is checked (MS_ERR_INPUT
 * naming what differs). */
MS_API int ms_run_seeds(const struct ms_scene *scene, const ms_fields *fields, unsigned threads,
                        const struct ms_run_options *o, struct ms_report *out);

#ifdef __cplusplus
}
#endif
#endif /* MOLDSEG_RUN_H */
