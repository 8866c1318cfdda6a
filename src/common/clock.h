/* moldseg — wall clock for stage times and benchmarks (private). */
#ifndef MOLDSEG_COMMON_CLOCK_H
#define MOLDSEG_COMMON_CLOCK_H

#include <time.h>

/* Seconds of a monotonic clock (CLOCK_MONOTONIC: not set back, fast to read). */
static inline double ms_now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#endif /* MOLDSEG_COMMON_CLOCK_H */
