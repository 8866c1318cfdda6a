/* moldseg — persistent thread pool (see pool.h). Between two pieces of
 * work a helper spins a while on the work generation, then sleeps on a
 * condition variable; the caller waits for the helpers the same way. A
 * step splits its work many times (a stokes step: two or three times per
 * projection sweep), and a wake-up from sleep costs tens of microseconds
 * on a virtual machine: the spin keeps that off a step that splits again
 * soon. */
#include "common/pool.h"

#include "moldseg/error.h"

#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdlib.h>

/* Polls of the generation before a helper sleeps, and of the helpers'
 * count before the caller sleeps (our choice: with the pause between
 * polls, a few hundred microseconds on a current x86 core; a yield every
 * SPIN_YIELD polls lets another thread have a core that is shared). */
#define SPIN_POLLS 20000
#define SPIN_YIELD 1000

struct ms_pool {
    unsigned n, started;
    pthread_t *tid;
    pthread_mutex_t lock;
    pthread_cond_t go, done;
    _Atomic unsigned long gen;    /* work generation; helpers run each once */
    _Atomic unsigned pending;     /* helpers still busy with this generation */
    unsigned sleepers;            /* helpers asleep on go (under lock) */
    int caller_asleep;            /* the caller asleep on done (under lock) */
    _Atomic int quit;
    void (*fn)(void *ctx, unsigned t, unsigned n); /* written before gen moves on */
    void *ctx;
};

struct helper {
    ms_pool *p;
    unsigned t;
};

static inline void relax(unsigned k)
{
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
    if (k % SPIN_YIELD == SPIN_YIELD - 1)
        sched_yield();
}

static void *helper_main(void *arg)
{
    struct helper h = *(struct helper *)arg;
    free(arg);
    ms_pool *p = h.p;
    unsigned long seen = 0;
    for (;;) {
        unsigned long g = atomic_load_explicit(&p->gen, memory_order_acquire);
        for (unsigned k = 0; g == seen && k < SPIN_POLLS && !atomic_load(&p->quit); k++) {
            relax(k);
            g = atomic_load_explicit(&p->gen, memory_order_acquire);
        }
        if (g == seen) {
            pthread_mutex_lock(&p->lock);
            p->sleepers++;
            while (!atomic_load(&p->quit) &&
                   (g = atomic_load_explicit(&p->gen, memory_order_acquire)) == seen)
                pthread_cond_wait(&p->go, &p->lock);
            p->sleepers--;
            pthread_mutex_unlock(&p->lock);
        }
        if (atomic_load(&p->quit))
            break;
        seen = g;
        p->fn(p->ctx, h.t, p->n);
        if (atomic_fetch_sub_explicit(&p->pending, 1, memory_order_acq_rel) == 1) {
            pthread_mutex_lock(&p->lock);
            if (p->caller_asleep)
                pthread_cond_signal(&p->done);
            pthread_mutex_unlock(&p->lock);
        }
    }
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
        p->fn = fn;
        p->ctx = ctx;
        atomic_store_explicit(&p->pending, p->started, memory_order_relaxed);
        pthread_mutex_lock(&p->lock);
        atomic_fetch_add_explicit(&p->gen, 1, memory_order_release);
        if (p->sleepers)
            pthread_cond_broadcast(&p->go);
        pthread_mutex_unlock(&p->lock);
    }
    fn(ctx, 0, p->n);
    for (unsigned t = p->started + 1; t < p->n; t++)
        fn(ctx, t, p->n); /* helpers that could not start */
    if (p->started > 0) {
        for (unsigned k = 0; k < SPIN_POLLS &&
                             atomic_load_explicit(&p->pending, memory_order_acquire) > 0;
             k++)
            relax(k);
        if (atomic_load_explicit(&p->pending, memory_order_acquire) > 0) {
            pthread_mutex_lock(&p->lock);
            p->caller_asleep = 1;
            while (atomic_load_explicit(&p->pending, memory_order_acquire) > 0)
                pthread_cond_wait(&p->done, &p->lock);
            p->caller_asleep = 0;
            pthread_mutex_unlock(&p->lock);
        }
    }
}

void ms_pool_free(ms_pool *p)
{
    if (!p)
        return;
    pthread_mutex_lock(&p->lock);
    atomic_store(&p->quit, 1);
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
