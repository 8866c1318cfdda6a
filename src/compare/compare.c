/* moldseg — RMSE of simulated versus measured quarter contents, Eq. (3). */
#include "moldseg/compare.h"

#include "moldseg/error.h"

#include <math.h>
#include <string.h>

double ms_compare_rmse(const double *sim, const double *meas, const int *have, size_t n,
                       size_t *n_used)
{
    double sum = 0.0;
    size_t m = 0;
    for (size_t i = 0; i < n; i++) {
        if (!have[i] || !isfinite(sim[i]))
            continue; /* not measured, or not filled (a short shot) */
        double d = sim[i] - meas[i];
        sum += d * d;
        m++;
    }
    if (n_used)
        *n_used = m;
    return m ? sqrt(sum / (double)m) : NAN;
}

int ms_compare_quarters(const double sim[MS_QUARTERS], const struct ms_burnoff_group *g,
                        struct ms_comparison *out)
{
    memset(out, 0, sizeof *out);
    for (int q = 0; q < MS_QUARTERS; q++) {
        out->simulated_percent[q] = sim[q];
        out->have[q] = g->count[q] > 0;
        out->samples[q] = g->count[q];
        out->measured_percent[q] = g->mean_percent[q];
        out->measured_sd_percent[q] = g->sd_percent[q];
    }
    strcpy(out->mixture, g->mixture);
    out->rate_cm3_s = g->rate_cm3_s;
    out->rmse_percent =
        ms_compare_rmse(out->simulated_percent, out->measured_percent, out->have, MS_QUARTERS,
                        &out->n_compared);
    if (out->n_compared == 0)
        return ms_error(MS_ERR_INPUT, "compare: no quarter is both measured and filled");
    return MS_OK;
}
