/* moldseg — several seeds of one case: runs in parallel (one simulation per
 * seed, each with its own random stream and field accelerators; the field
 * cache is shared read-only), and the mean and standard error over seeds of
 * every bin and of end - begin. A seed's result does not depend on the
 * number of threads. */
#include "moldseg/report.h"

#include "common/clock.h"
#include "common/stats.h"
#include "moldseg/error.h"
#include "moldseg/import.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

struct seed_job {
    ms_sim *sim;
    int rc;
    char msg[1024];                  /* the worker thread's message */
};

struct pool {
    struct seed_job *jobs;
    size_t n, next;
    double until_s;                  /* this phase runs every seed to this time (s) */
    pthread_mutex_t lock;
    pthread_cond_t idle;             /* a worker has finished */
    size_t running;                  /* workers still working (under lock) */
    const struct ms_checkpoint_options *ck; /* its progress callback, if any */
};

static void *worker(void *arg)
{
    struct pool *p = arg;
    for (;;) {
        pthread_mutex_lock(&p->lock);
        size_t k = p->next++;
        if (k >= p->n) {
            p->running--;
            pthread_cond_signal(&p->idle);
            pthread_mutex_unlock(&p->lock);
            return NULL;
        }
        pthread_mutex_unlock(&p->lock);
        struct seed_job *j = &p->jobs[k];
        j->rc = ms_sim_run_until(j->sim, p->until_s);
        if (j->rc)
            snprintf(j->msg, sizeof j->msg, "%s", ms_error_message());
    }
}

/* The progress callback with every seed's state now. */
static void report_progress(const struct pool *pool)
{
    double t = INFINITY, end = 0.0;
    size_t beads = 0;
    unsigned long long steps = 0;
    for (size_t k = 0; k < pool->n; k++) {
        double tk;
        size_t nk;
        unsigned long long sk;
        ms_sim_progress(pool->jobs[k].sim, &tk, &nk, &sk);
        t = fmin(t, tk);
        end = fmax(end, ms_sim_plan(pool->jobs[k].sim)->end_time_s);
        beads += nk;
        steps += sk;
    }
    pool->ck->progress(pool->ck->progress_arg, t, end, beads, steps);
}

/* One phase: every seed to `until_s` (or its end), on `threads` threads;
 * with a progress callback this thread reports while they work. */
static int run_phase(struct pool *pool, unsigned threads, pthread_t *tid, double until_s)
{
    pool->next = 0;
    pool->until_s = until_s;
    pool->running = threads;
    size_t started = 0;
    for (; started < threads; started++)
        if (pthread_create(&tid[started], NULL, worker, pool))
            break;
    pthread_mutex_lock(&pool->lock);
    pool->running -= threads - started; /* those that never started */
    pthread_mutex_unlock(&pool->lock);
    if (started == 0) {
        pool->running = 1;
        worker(pool); /* no thread could start: run here */
    }
    int watch = pool->ck && pool->ck->progress;
    pthread_mutex_lock(&pool->lock);
    while (watch && pool->running > 0) {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        ts.tv_nsec += 250000000L; /* four reports a second */
        if (ts.tv_nsec >= 1000000000L) {
            ts.tv_sec++;
            ts.tv_nsec -= 1000000000L;
        }
        pthread_cond_timedwait(&pool->idle, &pool->lock, &ts);
        pthread_mutex_unlock(&pool->lock);
        report_progress(pool);
        pthread_mutex_lock(&pool->lock);
    }
    pthread_mutex_unlock(&pool->lock);
    for (size_t t = 0; t < started; t++)
        pthread_join(tid[t], NULL);
    if (watch)
        report_progress(pool); /* where the phase ended, however short it was */
    return MS_OK;
}

/* Mean and standard error of v[0..n) (SE 0 for one value). */
static void mean_se(const double *v, size_t n, double *mean, double *se)
{
    double ss;
    *mean = ms_mean_ss(v, n, &ss);
    *se = n > 1 ? sqrt(ss / (double)(n - 1) / (double)n) : 0.0;
}

static void combine_bins(struct ms_bin *out, const struct ms_report *runs, size_t n, int profile,
                         unsigned b, double *work)
{
    for (size_t k = 0; k < n; k++)
        work[k] = profile ? runs[k].profile[b].wt_percent : runs[k].quarters[b].wt_percent;
    size_t particles = 0, frozen = 0;
    for (size_t k = 0; k < n; k++) {
        const struct ms_bin *bk = profile ? &runs[k].profile[b] : &runs[k].quarters[b];
        particles += bk->particles;
        frozen += bk->frozen;
    }
    mean_se(work, n, &out->wt_percent, &out->wt_se_percent);
    if (!isfinite(out->wt_percent))
        out->wt_se_percent = NAN; /* not filled */
    out->particles = particles;
    out->frozen = frozen;
}

int ms_report_combine(const struct ms_report *runs, size_t n, struct ms_report *out)
{
    memset(out, 0, sizeof *out);
    if (n == 0)
        return ms_error(MS_ERR_INPUT, "report: no seeds to combine");
    *out = runs[0];
    out->profile = NULL;
    out->nprofile = 0;
    out->seeds = n;
    double *work = malloc(n * sizeof *work);
    if (!work)
        return ms_error(MS_ERR_NOMEM, "report: out of memory");
    if (runs[0].nprofile) {
        out->profile = calloc(runs[0].nprofile, sizeof *out->profile);
        if (!out->profile) {
            free(work);
            return ms_error(MS_ERR_NOMEM, "report: out of memory");
        }
        out->nprofile = runs[0].nprofile;
    }
    for (unsigned b = 0; b < MS_QUARTERS; b++)
        combine_bins(&out->quarters[b], runs, n, 0, b, work);
    for (unsigned b = 0; b < out->nprofile; b++) {
        out->profile[b] = runs[0].profile[b];
        combine_bins(&out->profile[b], runs, n, 1, b, work);
    }
    for (size_t k = 0; k < n; k++)
        work[k] = runs[k].end_minus_begin_wt_percent;
    mean_se(work, n, &out->end_minus_begin_wt_percent, &out->end_minus_begin_se_percent);
    /* counts: summed over seeds, but the largest overlap is the largest */
    memset(&out->counts, 0, sizeof out->counts);
    for (size_t k = 0; k < n; k++) {
        const struct ms_sim_counts *c = &runs[k].counts;
        out->counts.inserted += c->inserted;
        out->counts.frozen += c->frozen;
        out->counts.in_melt += c->in_melt;
        out->counts.in_gate += c->in_gate;
        out->counts.fountain_moves += c->fountain_moves;
        out->counts.gate_exits += c->gate_exits;
        out->counts.deferred += c->deferred;
        out->counts.deferred_moves += c->deferred_moves;
        out->counts.exits_off_layer += c->exits_off_layer;
        out->counts.steps = c->steps;
        out->counts.pair_rebuilds += c->pair_rebuilds;
        out->counts.contacts_per_particle += c->contacts_per_particle / (double)n;
        if (k == 0 || c->max_overlap_ratio > out->counts.max_overlap_ratio) {
            out->counts.max_overlap_t_s = c->max_overlap_t_s;
            out->counts.max_overlap_x_m = c->max_overlap_x_m;
        }
        out->counts.max_overlap_ratio = fmax(out->counts.max_overlap_ratio, c->max_overlap_ratio);
        out->counts.overlap_caps += c->overlap_caps;
        out->counts.max_wall_overlap_ratio =
            fmax(out->counts.max_wall_overlap_ratio, c->max_wall_overlap_ratio);
        out->counts.bead_steps += c->bead_steps;
        out->counts.captured_skipped += c->captured_skipped;
        out->counts.sweeps += c->sweeps;
        out->counts.gate_substeps += c->gate_substeps;
        out->counts.euler_steps += c->euler_steps;
        for (int s = 0; s < MS_SIM_STAGES; s++)
            out->counts.stage_s[s] += c->stage_s[s];
    }
    free(work);
    return MS_OK;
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

int ms_report_run_seeds(const struct ms_scene *scene, const ms_fields *fields, unsigned threads,
                        struct ms_report *out)
{
    return ms_report_run_checkpointed(scene, fields, threads, NULL, out);
}

int ms_report_run_checkpointed(const struct ms_scene *scene, const ms_fields *fields,
                               unsigned threads, const struct ms_checkpoint_options *ck,
                               struct ms_report *out)
{
    memset(out, 0, sizeof *out);
    size_t n = scene->seeds ? scene->seeds : 1;
    /* 0: the seeds at once, up to the cores, one thread each; threads
     * beyond one per seed go inside the runs only when asked for (on the
     * 2-vCPU development machine a run's second thread made it slower,
     * docs/performance.md) */
    int automatic = threads == 0;
    if (automatic) {
        long cpus = sysconf(_SC_NPROCESSORS_ONLN);
        threads = cpus > 0 ? (unsigned)cpus : 1;
    }
    unsigned inner = !automatic && threads > n ? threads / (unsigned)n : 1;
    if (inner > MS_SIM_MAX_WORKERS)
        inner = MS_SIM_MAX_WORKERS;
    if (threads > n)
        threads = (unsigned)n;
    const char *ck_path = ck && ck->path ? ck->path : NULL;
    double every = ck_path && ck->every_s > 0 ? ck->every_s : 0.0;
    struct ms_scene *scenes = calloc(n, sizeof *scenes);
    struct seed_job *jobs = calloc(n, sizeof *jobs);
    struct ms_report *runs = calloc(n, sizeof *runs);
    ms_sim **sims = calloc(n, sizeof *sims);
    pthread_t *tid = calloc(threads, sizeof *tid);
    int rc = (scenes && jobs && runs && sims && tid) ? MS_OK
                                                     : ms_error(MS_ERR_NOMEM, "out of memory");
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
    if (!rc && ck && ck->resume) {
        rc = ms_sim_checkpoint_read(ck->resume, sims, n, &ck->id);
        resumed_at = rc ? -1.0 : ms_sim_time_s(sims[0]);
        for (size_t k = 0; !rc && k < n; k++) {
            struct ms_sim_counts c;
            ms_sim_counts(sims[k], &c);
            resumed_bead_steps += c.bead_steps;
        }
    }
    struct pool pool = {.jobs = jobs, .n = n, .next = 0, .ck = ck};
    size_t written = 0;
    double write_s = 0.0; /* wall seconds in periodic checkpoint writes */
    int cond_ok = pthread_cond_init(&pool.idle, NULL) == 0;
    if (!rc && cond_ok && pthread_mutex_init(&pool.lock, NULL) == 0) {
        /* phases between checkpoints (one phase without them); a phase
         * ends at the same step boundary in every seed (one plan) */
        double start = ms_sim_plan(sims[0])->start_time_s, k_next = 0.0, k_snap = 0.0;
        double until = every > 0 ? next_checkpoint(start, every, ms_sim_time_s(sims[0]), &k_next)
                                 : INFINITY;
        /* snapshots: one now, at their own times, and at the end */
        double snap_every = 0.0, snap_at = INFINITY;
        if (ck && ck->snapshot) {
            const struct ms_plan *pl = ms_sim_plan(sims[0]);
            snap_every = ck->snapshot_every_s > 0
                             ? ck->snapshot_every_s
                             : (pl->end_time_s - pl->start_time_s) / MS_SNAPSHOT_FRAMES;
            snap_every = fmax(snap_every, pl->time_step_s); /* at most one a step */
            snap_at = next_checkpoint(start, snap_every, ms_sim_time_s(sims[0]), &k_snap);
            rc = ck->snapshot(ck->snapshot_arg, (const ms_sim *const *)sims, n);
        }
        for (; !rc;) {
            run_phase(&pool, threads, tid, fmin(until, snap_at));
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
                int wrc = ms_sim_checkpoint_write(ck_path, (const ms_sim *const *)sims, n, &ck->id);
                char why[1024];
                snprintf(why, sizeof why, "%s", ms_error_message());
                rc = stopped(sims[0], ck_path, wrc, why);
                break;
            }
            double t_now = ms_sim_time_s(sims[0]);
            if (snap_every > 0 && (done || t_now >= snap_at)) {
                if ((rc = ck->snapshot(ck->snapshot_arg, (const ms_sim *const *)sims, n)))
                    break;
                snap_at = next_checkpoint(start, snap_every, t_now, &k_snap);
            }
            if (done)
                break;
            if (!(every > 0 && t_now >= until))
                continue; /* a snapshot's phase: no checkpoint due */
            double w0 = ms_now_s();
            if ((rc = ms_sim_checkpoint_write(ck_path, (const ms_sim *const *)sims, n, &ck->id)))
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
        pthread_mutex_destroy(&pool.lock);
    } else if (!rc) {
        rc = ms_error(MS_ERR_RUN, "seeds: cannot make a lock");
    }
    if (cond_ok)
        pthread_cond_destroy(&pool.idle);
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
    free(tid);
    return rc;
}

int ms_report_load_fields(const struct ms_scene *scene, char *summary, size_t nsummary,
                          ms_fields **fields)
{
    const char *paths[MS_SCENE_MAX_FILES];
    for (size_t i = 0; i < scene->n_files; i++)
        paths[i] = scene->files[i];
    if (summary && nsummary)
        summary[0] = '\0';
    struct ms_export *ex = ms_export_new();
    if (!ex)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    /* the quantities a run uses: temperature is not read */
    int rc = ms_import_files(scene->format, paths, scene->n_files,
                             MS_Q_FILL_TIME | MS_Q_VELOCITY | MS_Q_FROZEN | MS_Q_SHEAR_RATE |
                                 MS_Q_VISCOSITY,
                             &scene->import, ex);
    if (rc) {
        ms_export_free(ex);
        return rc;
    }
    struct ms_export_info info;
    ms_export_describe(ex, &info);
    if (summary && nsummary)
        snprintf(summary, nsummary, "%s", info.summary ? info.summary : "");
    struct ms_fields_options fo = {.thickness_m = scene->thickness_m,
                                   .interp = scene->interp,
                                   .exported_w_only = !scene->continuity,
                                   .frozen_linear_in_t = !scene->frozen_sqrt_time};
    rc = ms_fields_create(ex, &fo, fields);
    ms_export_free(ex);
    return rc;
}
