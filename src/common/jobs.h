/* moldseg — the cores this process may use, and one queue of independent
 * jobs run on worker threads (private): the seeds of a run (src/run) and
 * the jobs of a campaign (src/sweep) go through it. */
#ifndef MOLDSEG_COMMON_JOBS_H
#define MOLDSEG_COMMON_JOBS_H

#include <stddef.h>

/* The cores this process may run on: its affinity mask (a SLURM task's
 * allocation, taskset's), else the online count; at least 1. */
unsigned ms_cores_available(void);

struct ms_jobs {
    size_t n;                 /* jobs 0 .. n - 1, started in this order */
    unsigned threads;         /* worker threads (at most n start; when none can
                                 start, the jobs run on the calling thread) */
    /* One job, on a worker thread; non-zero: it failed, with its message
     * (ms_error) in that thread. */
    int (*run)(void *ctx, size_t k);
    void *ctx;
    int stop_at_failure;      /* 1: no job starts once one has failed */
    /* After each job that did not fail, serialised (NULL: none). */
    void (*finished)(void *ctx, size_t k);
    /* From the calling thread while the jobs run: about every watch_s
     * seconds and when a worker ends, and once when all have ended (NULL:
     * none). */
    void (*watch)(void *ctx);
    double watch_s;
};

/* Run the queue's jobs; returns when every worker has ended. The code and
 * message (in the calling thread) of the first job that failed, MS_OK
 * when none did; MS_ERR_RUN when the queue's lock cannot be made. */
int ms_jobs_run(const struct ms_jobs *q);

#endif /* MOLDSEG_COMMON_JOBS_H */
