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

int ms_compare_quarters(const double sim[MS_QUARTERS], const double sim_se[MS_QUARTERS],
                        const struct ms_burnoff_group *g, struct ms_comparison *out)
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
    /* Error propagation of RMSE = sqrt(mean d_i^2), d_i = s_i - m_i:
     * sigma_RMSE = sqrt(sum d_i^2 (se_s,i^2 + se_m,i^2)) / (n RMSE), with
     * se_s,i the simulated standard error over seeds and se_m,i = sd_i /
     * sqrt(samples_i). The one place it is computed: `run --measured`,
     * `compare` on a saved result and a campaign's cases all come here. */
    double var = 0.0;
    for (int q = 0; q < MS_QUARTERS; q++) {
        if (!out->have[q] || !isfinite(sim[q]))
            continue;
        double d = sim[q] - out->measured_percent[q];
        double se_s = sim_se && isfinite(sim_se[q]) ? sim_se[q] : 0.0;
        /* one specimen has no spread to go by: its error is left out */
        double sd = out->measured_sd_percent[q];
        double se_m = out->samples[q] > 0 && isfinite(sd) ? sd / sqrt((double)out->samples[q]) : 0.0;
        var += d * d * (se_s * se_s + se_m * se_m);
    }
    out->rmse_se_percent = out->rmse_percent > 0
                               ? sqrt(var) / ((double)out->n_compared * out->rmse_percent)
                               : 0.0;
    return MS_OK;
}
