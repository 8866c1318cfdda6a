/* moldseg — the seeds of one run (run.h): in parallel, one simulation per
 * seed, each with its own random stream and field accelerators (the field
 * cache is shared read-only), in phases between checkpoints and snapshots;
 * their reports combined (ms_report_combine). A seed's result does not
 * depend on the number of threads. */
#include "moldseg/run.h"

#include "common/clock.h"
#include "common/jobs.h"
#include "moldseg/error.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct seed_job {
    ms_sim *sim;
    int rc;
    char msg[1024];                  /* the worker thread's message */
};

struct phase {
    struct seed_job *jobs;
    size_t n;
    double until_s;                  /* this phase runs every seed to this time (s) */
    const struct ms_run_options *o;  /* its progress callback, if any */
};

/* One seed to the phase's end, on a worker thread; its failure is kept
 * with the seed (the first seed's message is the run's), not the queue's. */
static int run_seed(void *ctx, size_t k)
{
    struct phase *ph = ctx;
    struct seed_job *j = &ph->jobs[k];
    j->rc = ms_sim_run_until(j->sim, ph->until_s);
    if (j->rc)
        snprintf(j->msg, sizeof j->msg, "%s", ms_error_message());
    return MS_OK;
}

/* The progress callback with every seed's state now. */
static void report_progress(void *ctx)
{
    const struct phase *ph = ctx;
    double t = INFINITY, end = 0.0;
    size_t beads = 0;
    unsigned long long steps = 0;
    for (size_t k = 0; k < ph->n; k++) {
        double tk;
        size_t nk;
        unsigned long long sk;
        ms_sim_progress(ph->jobs[k].sim, &tk, &nk, &sk);
        t = fmin(t, tk);
        end = fmax(end, ms_sim_plan(ph->jobs[k].sim)->end_time_s);
        beads += nk;
        steps += sk;
    }
    ph->o->progress(ph->o->progress_arg, t, end, beads, steps);
}

/* One phase: every seed to `until_s` (or its end), on `threads` threads;
 * with a progress callback this thread reports while they work (four
 * reports a second). */
static int run_phase(struct phase *ph, unsigned threads, double until_s)
{
    ph->until_s = until_s;
    int watch = ph->o && ph->o->progress;
    struct ms_jobs q = {.n = ph->n,
                        .threads = threads,
                        .run = run_seed,
                        .ctx = ph,
                        .watch = watch ? report_progress : NULL,
                        .watch_s = 0.25};
    return ms_jobs_run(&q);
}

/* The first checkpoint time after t: start + k every, k = 1, 2, ... (s). */
static double next_checkpoint(double start, double every, double t, double *k)
{
    *k = floor((t - start) / every) + 1.0;
    if (!(*k >= 1.0))
        *k = 1.0;
    while (start + *k * every <= t)
        *k += 1.0;
    return start + *k * every;
}

/* The message of a run stopped by a signal whose checkpoint was (rc = 0)
 * or could not be written. */
static int stopped(const ms_sim *sim, const char *path, int rc, const char *why)
{
    struct ms_sim_counts c;
    ms_sim_counts(sim, &c);
    const struct ms_plan *p = ms_sim_plan(sim);
    if (rc)
        return ms_error(MS_ERR_STOPPED,
                        "stopped (signal %d) at t = %.6g s of %.6g s, after %lu of %lu steps, "
                        "%zu beads inserted; the checkpoint could not be written (%s); no "
                        "report was written", ms_stop_signal(), ms_sim_time_s(sim),
                        p->end_time_s, c.steps, p->steps, c.inserted, why);
    return ms_error(MS_ERR_STOPPED,
                    "stopped (signal %d) at t = %.6g s of %.6g s, after %lu of %lu steps, %zu "
                    "beads inserted; checkpoint written to %s (continue with the same scene, "
                    "--set overrides and --resume %s); no report was written",
                    ms_stop_signal(), ms_sim_time_s(sim), p->end_time_s, c.steps, p->steps,
                    c.inserted, path, path);
}

int ms_run_seeds(const struct ms_scene *scene, const ms_fields *fields, unsigned threads,
                 const struct ms_run_options *o, struct ms_report *out)
{
    memset(out, 0, sizeof *out);
    size_t n = scene->seeds ? scene->seeds : 1;
    /* 0: the seeds at once, up to the cores this process may use (its
     * affinity mask: a SLURM allocation, as `sweep`), one thread each; threads
     * beyond one per seed go inside the runs only when asked for (on the
     * 2-vCPU development machine a run's second thread made it slower,
     * docs/performance.md) */
    int automatic = threads == 0;
    if (automatic)
        threads = ms_cores_available();
    unsigned inner = !automatic && threads > n ? threads / (unsigned)n : 1;
    if (inner > MS_SIM_MAX_WORKERS)
        inner = MS_SIM_MAX_WORKERS;
    if (threads > n)
        threads = (unsigned)n;
    const char *ck_path = o && o->checkpoint ? o->checkpoint : NULL;
    double every = ck_path && o->checkpoint_every_s > 0 ? o->checkpoint_every_s : 0.0;
    struct ms_scene *scenes = calloc(n, sizeof *scenes);
    struct seed_job *jobs = calloc(n, sizeof *jobs);
    struct ms_report *runs = calloc(n, sizeof *runs);
    ms_sim **sims = calloc(n, sizeof *sims);
    int rc = (scenes && jobs && runs && sims) ? MS_OK : ms_error(MS_ERR_NOMEM, "out of memory");
    /* made here, run in the workers: each seed k runs seed + k */
    for (size_t k = 0; !rc && k < n; k++) {
        scenes[k] = *scene;
        scenes[k].seed = scene->seed + k;
        rc = ms_sim_create(&scenes[k], fields, &jobs[k].sim);
        sims[k] = jobs[k].sim;
        if (!rc && inner > 1)
            rc = ms_sim_set_workers(jobs[k].sim, inner);
    }
    double resumed_at = -1.0;
    unsigned long long resumed_bead_steps = 0;
    if (!rc && o && o->resume) {
        rc = ms_sim_checkpoint_read(o->resume, sims, n, &o->id);
        resumed_at = rc ? -1.0 : ms_sim_time_s(sims[0]);
        for (size_t k = 0; !rc && k < n; k++) {
            struct ms_sim_counts c;
            ms_sim_counts(sims[k], &c);
            resumed_bead_steps += c.bead_steps;
        }
    }
    struct phase phase = {.jobs = jobs, .n = n, .o = o};
    size_t written = 0;
    double write_s = 0.0; /* wall seconds in periodic checkpoint writes */
    if (!rc) {
        /* phases between checkpoints (one phase without them); a phase
         * ends at the same step boundary in every seed (one plan) */
        double start = ms_sim_plan(sims[0])->start_time_s, k_next = 0.0, k_snap = 0.0;
        double until = every > 0 ? next_checkpoint(start, every, ms_sim_time_s(sims[0]), &k_next)
                                 : INFINITY;
        /* snapshots: one now, at their own times, and at the end */
        double snap_every = 0.0, snap_at = INFINITY;
        if (o && o->snapshot) {
            const struct ms_plan *pl = ms_sim_plan(sims[0]);
            snap_every = o->snapshot_every_s > 0
                             ? o->snapshot_every_s
                             : (pl->end_time_s - pl->start_time_s) / MS_SNAPSHOT_FRAMES;
            snap_every = fmax(snap_every, pl->time_step_s); /* at most one a step */
            snap_at = next_checkpoint(start, snap_every, ms_sim_time_s(sims[0]), &k_snap);
            rc = o->snapshot(o->snapshot_arg, (const ms_sim *const *)sims, n);
        }
        for (; !rc;) {
            if ((rc = run_phase(&phase, threads, fmin(until, snap_at))))
                break;
            int failed = 0, stop = 0, done = 1;
            for (size_t k = 0; k < n; k++) {
                failed |= jobs[k].rc && jobs[k].rc != MS_ERR_STOPPED;
                stop |= jobs[k].rc == MS_ERR_STOPPED;
                done &= ms_sim_done(sims[k]);
            }
            if (failed || (stop && !ck_path))
                break; /* the seed's message below */
            if (stop) {
                /* every seed is at a step boundary of its own: keep them */
                int wrc = ms_sim_checkpoint_write(ck_path, (const ms_sim *const *)sims, n, &o->id);
                char why[1024];
                snprintf(why, sizeof why, "%s", ms_error_message());
                rc = stopped(sims[0], ck_path, wrc, why);
                break;
            }
            double t_now = ms_sim_time_s(sims[0]);
            if (snap_every > 0 && (done || t_now >= snap_at)) {
                if ((rc = o->snapshot(o->snapshot_arg, (const ms_sim *const *)sims, n)))
                    break;
                snap_at = next_checkpoint(start, snap_every, t_now, &k_snap);
            }
            if (done)
                break;
            if (!(every > 0 && t_now >= until))
                continue; /* a snapshot's phase: no checkpoint due */
            double w0 = ms_now_s();
            if ((rc = ms_sim_checkpoint_write(ck_path, (const ms_sim *const *)sims, n, &o->id)))
                break;
            write_s += ms_now_s() - w0;
            written++;
            if (ms_stop_signal()) { /* asked while the checkpoint was written */
                rc = stopped(sims[0], ck_path, MS_OK, "");
                break;
            }
            k_next += 1.0;
            until = start + k_next * every;
        }
    }
    for (size_t k = 0; !rc && k < n; k++) {
        if (jobs[k].rc)
            rc = ms_error(jobs[k].rc, "seed %lu: %s", scenes[k].seed, jobs[k].msg);
        else
            rc = ms_report_compute(jobs[k].sim, &runs[k]);
    }
    if (!rc)
        rc = ms_report_combine(runs, n, out);
    if (!rc) {
        out->resumed_at_s = resumed_at;
        out->resumed_bead_steps = resumed_bead_steps;
        out->checkpoints = written;
        out->checkpoint_write_s = write_s;
    }
    for (size_t k = 0; k < n; k++) {
        if (runs)
            ms_report_clear(&runs[k]);
        if (jobs)
            ms_sim_free(jobs[k].sim);
    }
    free(scenes);
    free(jobs);
    free(runs);
    free(sims);
    return rc;
}
