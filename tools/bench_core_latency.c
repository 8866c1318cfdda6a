/* moldseg tools — how long a cache line takes between two cores, for the
 * second thread of a flow run (docs/performance.md, "the cell sort and
 * the bead permutation on both threads"): two threads, pinned to cores A and B (default 0 and
 * 1), pass a counter back and forth in one 64-byte line, each waiting for
 * the other's increment; the round trip (two hand-overs) in ns, median of
 * five rounds of 10^6 round trips each. A flow run's passes on two
 * threads hand over data this way: each pass a thread reads lines the
 * other wrote (the counts of the cell sort, the beads the other moved).
 *
 * usage: build/tools/bench_core_latency [A B] */
#define _GNU_SOURCE
#include "common/clock.h"

#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>

#define ROUND_TRIPS 1000000L
#define ROUNDS 5

static _Alignas(64) _Atomic long ball;
static int core_b;

static int pin(int core)
{
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(core, &set);
    return pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

static void *other(void *arg)
{
    (void)arg;
    if (pin(core_b)) {
        atomic_store_explicit(&ball, -1, memory_order_release); /* (the other side stops) */
        return (void *)1;
    }
    for (long r = 0; r < ROUNDS * ROUND_TRIPS; r++) {
        while (atomic_load_explicit(&ball, memory_order_acquire) != 2 * r + 1)
            ;
        atomic_store_explicit(&ball, 2 * r + 2, memory_order_release);
    }
    return NULL;
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    int core_a = argc > 2 ? atoi(argv[1]) : 0;
    core_b = argc > 2 ? atoi(argv[2]) : 1;
    if (argc != 1 && argc != 3) {
        fprintf(stderr, "usage: bench_core_latency [A B]\n");
        return 2;
    }
    if (pin(core_a)) {
        fprintf(stderr, "bench_core_latency: cannot run on core %d\n", core_a);
        return 1;
    }
    pthread_t t;
    if (pthread_create(&t, NULL, other, NULL)) {
        fprintf(stderr, "bench_core_latency: cannot start a thread\n");
        return 1;
    }
    double ns[ROUNDS];
    long r = 0;
    for (int k = 0; k < ROUNDS; k++) {
        double t0 = ms_now_s();
        for (long e = r + ROUND_TRIPS; r < e; r++) {
            long seen = 2 * r; /* (-1: the other thread could not start) */
            if (!atomic_compare_exchange_strong(&ball, &seen, 2 * r + 1))
                break;
            while ((seen = atomic_load_explicit(&ball, memory_order_acquire)) != 2 * r + 2 &&
                   seen >= 0)
                ;
            if (seen < 0)
                break;
        }
        if (atomic_load(&ball) < 0)
            break;
        ns[k] = (ms_now_s() - t0) / (double)ROUND_TRIPS * 1e9;
    }
    void *bad;
    pthread_join(t, &bad);
    if (bad) {
        fprintf(stderr, "bench_core_latency: cannot run on core %d\n", core_b);
        return 1;
    }
    qsort(ns, ROUNDS, sizeof *ns, by_value);
    printf("cores %d and %d: a round trip of one cache line %.1f ns (median of %d rounds of "
           "%ld; %.1f to %.1f)\n",
           core_a, core_b, ns[ROUNDS / 2], ROUNDS, ROUND_TRIPS, ns[0], ns[ROUNDS - 1]);
    return 0;
}
