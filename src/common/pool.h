/* moldseg — a small persistent thread pool for work split inside one
 * simulation step (private). ms_pool_run calls fn(ctx, t, n) for t = 0 ..
 * n - 1, t = 0 on the calling thread, and returns when all are done. */
#ifndef MOLDSEG_COMMON_POOL_H
#define MOLDSEG_COMMON_POOL_H

typedef struct ms_pool ms_pool;

/* n threads in all (n - 1 helpers). MS_ERR_NOMEM / MS_ERR_RUN on failure. */
int ms_pool_create(unsigned n, ms_pool **out);
void ms_pool_free(ms_pool *p);
unsigned ms_pool_size(const ms_pool *p);
void ms_pool_run(ms_pool *p, void (*fn)(void *ctx, unsigned t, unsigned n), void *ctx);

#endif /* MOLDSEG_COMMON_POOL_H */
