/* moldseg — the quadratic response surface of a fit (private; fit.c):
 * its least-squares coefficients and its least value on a box. */
#ifndef MOLDSEG_FIT_QUADRATIC_H
#define MOLDSEG_FIT_QUADRATIC_H

#include <stddef.h>

/* S(d) = c0 + g.d + d.H.d / 2 fitted by least squares (gsl_multifit_linear)
 * to n points d[k * p + i] (k < n, i < p) with values y[k]; n must exceed
 * the 1 + p + p (p + 1) / 2 coefficients. H is p x p, row-major, symmetric.
 * MS_OK, MS_ERR_NOMEM or MS_ERR_RUN (with the message set). */
int ms_quadratic_fit(size_t p, size_t n, const double *d, const double *y, double *H, double *g,
                     double *c0);

/* The d in lo <= d <= hi where S is least (c0 aside), H positive definite:
 * 1 and *dmin; 0 where H, or the part of it on a face of the box, is not
 * positive definite. p <= 4: every face of the box is tried (3^p sets of
 * coordinates held at a bound), the surface's least on each face found
 * with the others free (a Cholesky solve), and the least that lies in the
 * box kept (S is convex: its least on the box is one of them). */
int ms_quadratic_box_min(size_t p, const double *H, const double *g, const double *lo,
                         const double *hi, double *dmin);

#endif /* MOLDSEG_FIT_QUADRATIC_H */
