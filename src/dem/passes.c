/* moldseg — the passes of a step over the beads, split over the run's
 * threads, the stage clock and the message of a lost bead: what the step
 * pipeline (sim.c), the moves and the schemes share. */
#include "dem/sim_private.h"

#include "common/clock.h"
#include "moldseg/error.h"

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

static void bead_thread(void *ctx, unsigned t, unsigned n)
{
    struct ms_dem_bead_job *job = ctx;
    (void)n;
    struct ms_dem_share *sh = &job->share[t];
    sh->rc = job->fn(job->sim, sh, job->arg);
    if (sh->rc)
        snprintf(sh->msg, sizeof sh->msg, "%s", ms_error_message());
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
        sh->lo = sim->n * t / n;
        sh->hi = sim->n * (t + 1) / n;
        sh->bead_steps = sh->skipped = sh->euler = 0;
        sh->worst = 0.0;
        sh->rc = MS_OK;
    }
    if (n > 1)
        ms_pool_run(sim->pool, bead_thread, job);
    else
        bead_thread(job, 0, 1);
    for (unsigned t = 0; t < n; t++)
        if (job->share[t].rc)
            return ms_error(job->share[t].rc, "%s", job->share[t].msg);
    return MS_OK;
}

