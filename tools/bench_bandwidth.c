/* moldseg tools — the machine's memory bandwidth, for the floors of
 * docs/performance.md ("The floor of the pairs stage"): a read-and-scale
 * loop over two arrays of 2^26 doubles (512 MB each, far beyond any
 * cache), best of five, in GB/s counting 16 bytes an element (one read,
 * one write); and a read-only sum, 8 bytes an element. One thread.
 *
 * usage: build/tools/bench_bandwidth */
#include "common/clock.h"

#include <stdio.h>
#include <stdlib.h>

int main(void)
{
    size_t n = (size_t)1 << 26;
    double *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b);
    if (!a || !b) {
        fprintf(stderr, "bench_bandwidth: out of memory for 2 x %zu MB\n", n * 8 >> 20);
        return 1;
    }
    for (size_t i = 0; i < n; i++) {
        a[i] = (double)i;
        b[i] = 0.0;
    }
    double copy = 1e300, read = 1e300, sum = 0.0;
    for (int r = 0; r < 5; r++) {
        double t = ms_now_s();
        for (size_t i = 0; i < n; i++)
            b[i] = a[i] * 1.0000001;
        t = ms_now_s() - t;
        copy = t < copy ? t : copy;
    }
    for (int r = 0; r < 5; r++) {
        double t = ms_now_s();
        for (size_t i = 0; i < n; i++)
            sum += b[i];
        t = ms_now_s() - t;
        read = t < read ? t : read;
    }
    printf("read and scale: %.1f GB/s (16 B an element); read: %.1f GB/s (8 B an element; "
           "sum %g)\n",
           16.0 * (double)n / copy / 1e9, 8.0 * (double)n / read / 1e9, sum);
    free(a);
    free(b);
    return 0;
}
