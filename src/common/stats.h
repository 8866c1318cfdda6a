/* moldseg — statistics over seeds (private). */
#ifndef MOLDSEG_STATS_H
#define MOLDSEG_STATS_H

#include <stddef.h>

/* The mean of v[0..n) (n >= 1), summed in order, and into *ss the sum of
 * squared deviations from it: the sample sd is sqrt(ss / (n - 1)), the
 * standard error of the mean sqrt(ss / (n - 1) / n). */
double ms_mean_ss(const double *v, size_t n, double *ss);

#endif /* MOLDSEG_STATS_H */
