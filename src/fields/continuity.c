/* moldseg — the field cache's w from continuity (fields_private.h). */
#include "fields/fields_private.h"

/* Thickness-direction velocity from continuity, for exports of u alone
 * (docs/method.md, conserved transport): du/dx + dw/dz = 0 with w = 0 on
 * the mid-plane, w(z) = -integral_0^z du/dx dz'. It is derived per cell
 * between two stations from the cell's own du/dx = (ub - ua)/dx, the
 * profiles the sampler interpolates linearly in x, so that the sampled
 * field is divergence-free inside every cell (w does not depend on x
 * within a cell and may jump at a station, where u is continuous: no
 * melt is made or lost there). The integral is exact for the linear-in-
 * zeta profile: g is linear between the layers, w quadratic
 * (ms_fields_cell_w_at). Where the flow rate q = integral u dz does not
 * change along x, w vanishes at both walls. */
void ms_fields_cell_w(const double *ua, const double *ub, double inv_dx, const double *zeta,
                      size_t nl, double H, double *g, double *w)
{
    double half = 0.5 * H; /* dz = (H/2) dzeta */
    /* F = integral of g from the first layer */
    double F = 0.0, F0 = 0.0;
    for (size_t l = 0; l < nl; l++)
        g[l] = (ub[l] - ua[l]) * inv_dx;
    w[0] = 0.0;
    for (size_t l = 1; l < nl; l++) {
        double dz = (zeta[l] - zeta[l - 1]) * half;
        if (zeta[l - 1] <= 0.0 && zeta[l] > 0.0) {
            /* F at the mid-plane, on the linear g between the layers */
            double t = (0.0 - zeta[l - 1]) / (zeta[l] - zeta[l - 1]);
            double g0 = g[l - 1] + t * (g[l] - g[l - 1]);
            F0 = F + 0.5 * (g[l - 1] + g0) * t * dz;
        }
        F += 0.5 * (g[l - 1] + g[l]) * dz;
        w[l] = F;
    }
    /* the mid-plane outside the layers: g held constant beyond them */
    if (zeta[0] > 0.0)
        F0 = -g[0] * zeta[0] * half;
    else if (zeta[nl - 1] <= 0.0)
        F0 = F - g[nl - 1] * zeta[nl - 1] * half;
    for (size_t l = 0; l < nl; l++)
        w[l] = -(w[l] - F0);
    /* The export's flow rate is not exactly constant along x (the
     * differences of a discrete profile, two frames blended), which leaves
     * w(wall) = -dq/dx / 2 instead of 0; take that share out linearly in
     * zeta so that no melt crosses a wall. */
    double wlo = w[0], whi = w[nl - 1], z0 = zeta[0], z1 = zeta[nl - 1];
    for (size_t l = 0; l < nl; l++) {
        double a = (zeta[l] - z0) / (z1 - z0);
        w[l] -= (1.0 - a) * wlo + a * whi;
    }
}
