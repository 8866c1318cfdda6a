/* moldseg — the passes of a step over the beads, split over the run's
 * threads, the stage clock and the message of a lost bead: what the step
 * pipeline (sim.c), the moves and the schemes share. */
#include "dem/sim_private.h"

#include "common/clock.h"
#include "moldseg/error.h"

#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>

void ms_dem_lap(ms_sim *sim, int st, double *mark)
{
    double t = ms_now_s();
    sim->stage_s[st] += t - *mark;
    *mark = t;
}

int ms_dem_lost(const ms_sim *sim, size_t i, const char *why)
{
    return ms_error(MS_ERR_RUN,
                    "DEM: particle %zu %s at t = %.9g s (x = %.6g mm, z = %.6g mm); the step "
                    "(%.3g s) or the stiffness (%.3g N/m) is unstable for this scene",
                    (size_t)sim->id[i], why, sim->t, sim->x[i] * 1e3, sim->z[i] * 1e3,
                    sim->plan.time_step_s, sim->plan.stiffness_N_m);
}

int ms_dem_take_chunk(_Atomic uint64_t *free, unsigned t, size_t *k)
{
    uint64_t cur = atomic_load_explicit(free, memory_order_relaxed);
    for (;;) {
        uint64_t lo = cur & 0xffffffffu, hi = cur >> 32;
        if (lo >= hi)
            return 0;
        uint64_t next = t % 2 == 0 ? (hi << 32) | (lo + 1) : ((hi - 1) << 32) | lo;
        if (atomic_compare_exchange_weak_explicit(free, &cur, next, memory_order_relaxed,
                                                  memory_order_relaxed)) {
            *k = (size_t)(t % 2 == 0 ? lo : hi - 1);
            return 1;
        }
    }
}

/* A share's counts and result zeroed (its beads and message untouched). */
static void share_clear(struct ms_dem_share *s)
{
    s->bead_steps = s->skipped = s->euler = s->surface_skipped = s->surface_misses = 0;
    s->worst = 0.0;
    s->rc = MS_OK;
}

/* Chunk c's counts added into share s. */
static void share_add(struct ms_dem_share *s, const struct ms_dem_share *c)
{
    s->bead_steps += c->bead_steps;
    s->skipped += c->skipped;
    s->euler += c->euler;
    s->surface_skipped += c->surface_skipped;
    s->surface_misses += c->surface_misses;
    s->worst = c->worst > s->worst ? c->worst : s->worst;
}

/* Thread t's chunks, their counts added into its share; at its first
 * error it stops, with that chunk's first bead in sh->lo. The error of the
 * lowest such chunk is the first bead's: thread 0 takes chunks from the
 * bottom up and stops only at an error of its own, so every chunk below
 * the lowest error is taken by some thread and run whole. */
static void bead_thread(void *ctx, unsigned t, unsigned n)
{
    struct ms_dem_bead_job *job = ctx;
    (void)n;
    struct ms_dem_share *sh = &job->share[t];
    size_t k, nb = job->sim->n;
    while (ms_dem_take_chunk(&job->free, t, &k)) {
        struct ms_dem_share c; /* (its msg is not touched: the thread's share holds it) */
        share_clear(&c);
        c.lo = k * MS_DEM_CHUNK;
        c.hi = c.lo + MS_DEM_CHUNK < nb ? c.lo + MS_DEM_CHUNK : nb;
        c.rc = job->fn(job->sim, &c, job->arg);
        share_add(sh, &c);
        if (c.rc) {
            sh->rc = c.rc;
            sh->lo = c.lo;
            snprintf(sh->msg, sizeof sh->msg, "%s", ms_error_message());
            return;
        }
    }
}

void ms_dem_split_run(ms_sim *sim, void (*fn)(void *ctx, unsigned t, unsigned n), void *ctx)
{
    if (ms_dem_split_threads(sim) > 1)
        ms_pool_run(sim->pool, fn, ctx);
    else
        fn(ctx, 0, 1);
}

int ms_dem_over_beads(ms_sim *sim, int (*fn)(ms_sim *sim, struct ms_dem_share *sh, const void *arg),
                      const void *arg, struct ms_dem_bead_job *job)
{
    job->sim = sim;
    job->fn = fn;
    job->arg = arg;
    unsigned n = ms_dem_split_threads(sim);
    job->n = n;
    for (unsigned t = 0; t < n; t++) {
        struct ms_dem_share *sh = &job->share[t];
        share_clear(sh);
        sh->lo = SIZE_MAX;
    }
    size_t nchunks = (sim->n + MS_DEM_CHUNK - 1) / MS_DEM_CHUNK;
    atomic_init(&job->free, (uint64_t)nchunks << 32);
    if (n > 1)
        ms_pool_run(sim->pool, bead_thread, job);
    else
        bead_thread(job, 0, 1);
    const struct ms_dem_share *first = NULL;
    for (unsigned t = 0; t < n; t++)
        if (job->share[t].rc && (!first || job->share[t].lo < first->lo))
            first = &job->share[t];
    return first ? ms_error(first->rc, "%s", first->msg) : MS_OK;
}
