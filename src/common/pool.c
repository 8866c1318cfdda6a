/* moldseg — persistent thread pool (see pool.h): helpers wait on a
 * condition variable for the next generation of work, so that a step's
 * split costs a wake-up, not a thread start. */
#include "common/pool.h"

#include "moldseg/error.h"

#include <pthread.h>
#include <stdlib.h>

struct ms_pool {
    unsigned n, started;
    pthread_t *tid;
    pthread_mutex_t lock;
    pthread_cond_t go, done;
    unsigned long gen;            /* work generation; helpers run each once */
    unsigned pending;             /* helpers still busy with this generation */
    int quit;
    void (*fn)(void *ctx, unsigned t, unsigned n);
    void *ctx;
};

struct helper {
    ms_pool *p;
    unsigned t;
};

static void *helper_main(void *arg)
{
    struct helper h = *(struct helper *)arg;
    free(arg);
    ms_pool *p = h.p;
    unsigned long seen = 0;
    pthread_mutex_lock(&p->lock);
    for (;;) {
        while (!p->quit && p->gen == seen)
            pthread_cond_wait(&p->go, &p->lock);
        if (p->quit)
            break;
        seen = p->gen;
        void (*fn)(void *, unsigned, unsigned) = p->fn;
        void *ctx = p->ctx;
        pthread_mutex_unlock(&p->lock);
        fn(ctx, h.t, p->n);
        pthread_mutex_lock(&p->lock);
        if (--p->pending == 0)
            pthread_cond_signal(&p->done);
    }
    pthread_mutex_unlock(&p->lock);
    return NULL;
}

int ms_pool_create(unsigned n, ms_pool **out)
{
    *out = NULL;
    ms_pool *p = calloc(1, sizeof *p);
    if (!p || !(p->tid = calloc(n > 1 ? n - 1 : 1, sizeof *p->tid))) {
        free(p);
        return ms_error(MS_ERR_NOMEM, "threads: out of memory");
    }
    p->n = n < 1 ? 1 : n;
    if (pthread_mutex_init(&p->lock, NULL) || pthread_cond_init(&p->go, NULL) ||
        pthread_cond_init(&p->done, NULL)) {
        free(p->tid);
        free(p);
        return ms_error(MS_ERR_RUN, "threads: cannot make a lock");
    }
    for (unsigned t = 1; t < p->n; t++) {
        struct helper *h = malloc(sizeof *h);
        if (!h)
            break;
        h->p = p;
        h->t = t;
        if (pthread_create(&p->tid[t - 1], NULL, helper_main, h)) {
            free(h);
            break;
        }
        p->started++;
    }
    /* fewer helpers than asked: the shares of the missing ones run on the
     * calling thread (ms_pool_run), so the split and the results stay */
    *out = p;
    return MS_OK;
}

unsigned ms_pool_size(const ms_pool *p) { return p->n; }

void ms_pool_run(ms_pool *p, void (*fn)(void *ctx, unsigned t, unsigned n), void *ctx)
{
    if (p->started > 0) {
        pthread_mutex_lock(&p->lock);
        p->fn = fn;
        p->ctx = ctx;
        p->pending = p->started;
        p->gen++;
        pthread_cond_broadcast(&p->go);
        pthread_mutex_unlock(&p->lock);
    }
    fn(ctx, 0, p->n);
    for (unsigned t = p->started + 1; t < p->n; t++)
        fn(ctx, t, p->n); /* helpers that could not start */
    if (p->started > 0) {
        pthread_mutex_lock(&p->lock);
        while (p->pending > 0)
            pthread_cond_wait(&p->done, &p->lock);
        pthread_mutex_unlock(&p->lock);
    }
}

void ms_pool_free(ms_pool *p)
{
    if (!p)
        return;
    pthread_mutex_lock(&p->lock);
    p->quit = 1;
    pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->lock);
    for (unsigned t = 0; t < p->started; t++)
        pthread_join(p->tid[t], NULL);
    pthread_cond_destroy(&p->go);
    pthread_cond_destroy(&p->done);
    pthread_mutex_destroy(&p->lock);
    free(p->tid);
    free(p);
}
