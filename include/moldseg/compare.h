/* moldseg — simulated versus measured filler content, Eq. (3):
 *   RMSE = sqrt(1/n sum_i (m_s,i - m_m,i)^2)
 * over the quarters that have measurements. */
#ifndef MOLDSEG_COMPARE_H
#define MOLDSEG_COMPARE_H

#include "moldseg/api.h"

#include <stddef.h>

#include "moldseg/burnoff.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Eq. (3) over the entries where have[i] is non-zero; n_used gets their
 * count (RMSE is NaN when none). */
MS_API double ms_compare_rmse(const double *simulated, const double *measured, const int *have, size_t n,
                              size_t *n_used);

struct ms_comparison {
    double simulated_percent[MS_QUARTERS];
    double measured_percent[MS_QUARTERS];   /* mean over specimens */
    double measured_sd_percent[MS_QUARTERS];
    size_t samples[MS_QUARTERS];
    int have[MS_QUARTERS];
    size_t n_compared;
    double rmse_percent;
    double rmse_se_percent;  /* its standard error, from the simulated and measured errors */
    char mixture[MS_BURNOFF_LABEL_MAX];
    double rate_cm3_s;
};

/* Compare simulated quarter contents (wt%) with a burnoff group: Eq. (3)
 * and its standard error from the simulated standard errors (sim_se, the
 * standard error of each quarter's mean over seeds; NULL or 0: none) and
 * the measured ones (sd / sqrt(samples)). MS_ERR_INPUT when the group has
 * no quarter in common. */
MS_API int ms_compare_quarters(const double simulated_percent[MS_QUARTERS],
                               const double simulated_se_percent[MS_QUARTERS],
                               const struct ms_burnoff_group *g, struct ms_comparison *out);

#ifdef __cplusplus
}
#endif
#endif /* MOLDSEG_COMPARE_H */
