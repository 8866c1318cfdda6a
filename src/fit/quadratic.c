/* moldseg — the quadratic response surface of a fit (quadratic.h). */
#include "quadratic.h"

#include "moldseg/error.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_multifit.h>
#include <math.h>
#include <string.h>

#define PMAX 4 /* MS_FIT_MAX_PARAMS */

int ms_quadratic_fit(size_t p, size_t n, const double *d, const double *y, double *H, double *g,
                     double *c0)
{
    size_t ncoef = 1 + p + p * (p + 1) / 2;
    if (p == 0 || p > PMAX || n <= ncoef)
        return ms_error(MS_ERR_RUN, "fit: %zu points for a surface of %zu coefficients", n, ncoef);
    gsl_matrix *X = gsl_matrix_alloc(n, ncoef), *cov = gsl_matrix_alloc(ncoef, ncoef);
    gsl_vector *yv = gsl_vector_alloc(n), *c = gsl_vector_alloc(ncoef);
    gsl_multifit_linear_workspace *w = gsl_multifit_linear_alloc(n, ncoef);
    int rc = MS_OK;
    if (!X || !cov || !yv || !c || !w)
        rc = ms_error(MS_ERR_NOMEM, "out of memory");
    for (size_t k = 0; !rc && k < n; k++) {
        const double *dk = d + k * p;
        size_t col = 0;
        gsl_matrix_set(X, k, col++, 1.0);
        for (size_t i = 0; i < p; i++)
            gsl_matrix_set(X, k, col++, dk[i]);
        for (size_t i = 0; i < p; i++)
            for (size_t j = i; j < p; j++)
                gsl_matrix_set(X, k, col++, i == j ? 0.5 * dk[i] * dk[i] : dk[i] * dk[j]);
        gsl_vector_set(yv, k, y[k]);
    }
    double chisq;
    if (!rc && gsl_multifit_linear(X, yv, c, cov, &chisq, w) != GSL_SUCCESS)
        rc = ms_error(MS_ERR_RUN, "fit: the response surface could not be fitted");
    if (!rc) {
        size_t col = 0;
        *c0 = gsl_vector_get(c, col++);
        for (size_t i = 0; i < p; i++)
            g[i] = gsl_vector_get(c, col++);
        for (size_t i = 0; i < p; i++)
            for (size_t j = i; j < p; j++)
                H[i * p + j] = H[j * p + i] = gsl_vector_get(c, col++);
    }
    gsl_multifit_linear_free(w);
    gsl_matrix_free(X);
    gsl_matrix_free(cov);
    gsl_vector_free(yv);
    gsl_vector_free(c);
    return rc;
}

/* Cholesky of the p x p matrix a (row-major, overwritten) and the solve of
 * a x = b: 0 where a is not positive definite (GSL's error handler is off,
 * cli/main.c: the status is the answer). */
static int spd_solve(size_t p, double *a, double *b)
{
    gsl_matrix_view m = gsl_matrix_view_array(a, p, p);
    gsl_vector_view v = gsl_vector_view_array(b, p);
    return gsl_linalg_cholesky_decomp1(&m.matrix) == GSL_SUCCESS &&
           gsl_linalg_cholesky_svx(&m.matrix, &v.vector) == GSL_SUCCESS;
}

int ms_quadratic_box_min(size_t p, const double *H, const double *g, const double *lo,
                         const double *hi, double *dmin)
{
    double a[PMAX * PMAX], b[PMAX];
    if (p == 0 || p > PMAX)
        return 0;
    memcpy(a, H, p * p * sizeof *a);
    memcpy(b, g, p * sizeof *b);
    int pd = spd_solve(p, a, b), found = 0;
    double best = HUGE_VAL;
    size_t sets = 1;
    for (size_t i = 0; i < p; i++)
        sets *= 3;
    for (size_t s = 0; pd && s < sets; s++) {
        /* state of coordinate i: 0 free, 1 at lo, 2 at hi */
        int state[PMAX];
        size_t free_i[PMAX], nf = 0, code = s;
        double d[PMAX];
        for (size_t i = 0; i < p; i++, code /= 3) {
            state[i] = (int)(code % 3);
            d[i] = state[i] == 1 ? lo[i] : state[i] == 2 ? hi[i] : 0.0;
            if (!state[i])
                free_i[nf++] = i;
        }
        /* the free part: H_ff d_f = -(g_f + H_fb d_b) */
        for (size_t r = 0; r < nf; r++) {
            b[r] = -g[free_i[r]];
            for (size_t j = 0; j < p; j++)
                if (state[j])
                    b[r] -= H[free_i[r] * p + j] * d[j];
            for (size_t q = 0; q < nf; q++)
                a[r * nf + q] = H[free_i[r] * p + free_i[q]];
        }
        if (nf && !spd_solve(nf, a, b)) {
            pd = 0;
            break;
        }
        int inside = 1;
        for (size_t r = 0; r < nf; r++) {
            d[free_i[r]] = b[r];
            inside &= b[r] >= lo[free_i[r]] && b[r] <= hi[free_i[r]];
        }
        if (!inside)
            continue;
        double v = 0;
        for (size_t i = 0; i < p; i++) {
            v += g[i] * d[i];
            for (size_t j = 0; j < p; j++)
                v += 0.5 * d[i] * H[i * p + j] * d[j];
        }
        if (v < best) {
            best = v;
            memcpy(dmin, d, p * sizeof *d);
            found = 1;
        }
    }
    return pd && found;
}
