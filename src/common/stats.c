/* moldseg — statistics over seeds (stats.h). */
#include "common/stats.h"

double ms_mean_ss(const double *v, size_t n, double *ss)
{
    double m = 0.0, s = 0.0;
    for (size_t i = 0; i < n; i++)
        m += v[i];
    m /= (double)n;
    for (size_t i = 0; i < n; i++)
        s += (v[i] - m) * (v[i] - m);
    *ss = s;
    return m;
}
