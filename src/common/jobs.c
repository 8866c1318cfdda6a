/* moldseg — the cores available and the job queue (jobs.h). */
#define _GNU_SOURCE /* sched_getaffinity, CPU_COUNT */
#include "common/jobs.h"

#include "moldseg/error.h"

#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

unsigned ms_cores_available(void)
{
    cpu_set_t set;
    long cpus = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set)
                                                             : sysconf(_SC_NPROCESSORS_ONLN);
    return cpus > 0 ? (unsigned)cpus : 1;
}

struct queue {
    const struct ms_jobs *q;
    size_t next;              /* the next job to start (under lock) */
    size_t running;           /* workers still working (under lock) */
    pthread_mutex_t lock;
    pthread_cond_t idle;      /* a worker has ended */
    int rc;                   /* the first failure (under lock) */
    char msg[2048];           /* its message, from the worker's thread */
};

static void *worker(void *arg)
{
    struct queue *w = arg;
    const struct ms_jobs *q = w->q;
    for (;;) {
        pthread_mutex_lock(&w->lock);
        if ((q->stop_at_failure && w->rc) || w->next >= q->n) {
            w->running--;
            pthread_cond_signal(&w->idle);
            pthread_mutex_unlock(&w->lock);
            return NULL;
        }
        size_t k = w->next++;
        pthread_mutex_unlock(&w->lock);
        int rc = q->run(q->ctx, k);
        pthread_mutex_lock(&w->lock);
        if (rc && !w->rc) {
            w->rc = rc;
            snprintf(w->msg, sizeof w->msg, "%s", ms_error_message());
        }
        if (!rc && q->finished)
            q->finished(q->ctx, k);
        pthread_mutex_unlock(&w->lock);
    }
}

int ms_jobs_run(const struct ms_jobs *q)
{
    struct queue w = {.q = q};
    if (q->n == 0)
        return MS_OK;
    size_t threads = q->threads < 1 ? 1 : q->threads < q->n ? q->threads : q->n;
    pthread_t *tid = calloc(threads, sizeof *tid);
    if (!tid)
        return ms_error(MS_ERR_NOMEM, "threads: out of memory");
    if (pthread_mutex_init(&w.lock, NULL) != 0) {
        free(tid);
        return ms_error(MS_ERR_RUN, "jobs: cannot make a lock");
    }
    if (pthread_cond_init(&w.idle, NULL) != 0) {
        pthread_mutex_destroy(&w.lock);
        free(tid);
        return ms_error(MS_ERR_RUN, "jobs: cannot make a lock");
    }
    w.running = threads;
    size_t started = 0;
    for (; started < threads; started++)
        if (pthread_create(&tid[started], NULL, worker, &w))
            break;
    pthread_mutex_lock(&w.lock);
    w.running -= threads - started; /* those that never started */
    pthread_mutex_unlock(&w.lock);
    if (started == 0) {
        w.running = 1;
        worker(&w); /* no thread could start: run them here */
    }
    double wait_s = fmax(q->watch_s, 1e-3);
    time_t wait_whole = (time_t)floor(wait_s);
    long wait_ns = (long)((wait_s - floor(wait_s)) * 1e9);
    pthread_mutex_lock(&w.lock);
    while (q->watch && w.running > 0) {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        ts.tv_sec += wait_whole;
        ts.tv_nsec += wait_ns;
        while (ts.tv_nsec >= 1000000000L) {
            ts.tv_sec++;
            ts.tv_nsec -= 1000000000L;
        }
        pthread_cond_timedwait(&w.idle, &w.lock, &ts);
        pthread_mutex_unlock(&w.lock);
        q->watch(q->ctx);
        pthread_mutex_lock(&w.lock);
    }
    pthread_mutex_unlock(&w.lock);
    for (size_t t = 0; t < started; t++)
        pthread_join(tid[t], NULL);
    if (q->watch)
        q->watch(q->ctx); /* where the jobs ended, however short they took */
    pthread_cond_destroy(&w.idle);
    pthread_mutex_destroy(&w.lock);
    free(tid);
    return w.rc ? ms_error(w.rc, "%s", w.msg) : MS_OK;
}
