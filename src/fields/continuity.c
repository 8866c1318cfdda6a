/* moldseg — the field cache's w from continuity (fields_private.h). */
#include "fields/fields_private.h"

#include <string.h>

/* Thickness-direction velocity from continuity, for exports of u alone
 * (docs/method.md, conserved transport): du/dx + dw/dz = 0 with
 * w = 0 on the mid-plane, w(z) = -integral_0^z du/dx dz'. du/dx by
 * differences between stations that have a value (central inside, one-
 * sided next to an unfilled station or the ends), the integral by the
 * trapezoid rule over the layers (exact for the linear-in-zeta profile the
 * sampler uses), from the mid-plane out to both walls. Where the flow rate
 * q = integral u dz does not change along x, w vanishes at both walls. */
void ms_fields_derive_w(const struct ms_frames *fr, size_t k, const double *a, double *w, double H)
{
    size_t ns = fr->n_stations, nl = fr->n_layers;
    const unsigned char *valid = fr->valid + k * ns;
    const double *zeta = fr->zeta;
    double half = 0.5 * H; /* dz = (H/2) dzeta */
    for (size_t i = 0; i < ns; i++) {
        double *wi = w + i * nl;
        if (!valid[i]) {
            memset(wi, 0, nl * sizeof *wi);
            continue;
        }
        size_t lo = (i > 0 && valid[i - 1]) ? i - 1 : i;
        size_t hi = (i + 1 < ns && valid[i + 1]) ? i + 1 : i;
        if (lo == hi) {
            memset(wi, 0, nl * sizeof *wi);
            continue;
        }
        double inv_dx = 1.0 / (fr->x_m[hi] - fr->x_m[lo]);
        const double *ua = a + lo * nl, *ub = a + hi * nl;
        /* g = du/dx per layer; F = integral of g from the first layer */
        double F = 0.0, g_prev = (ub[0] - ua[0]) * inv_dx, F0 = 0.0;
        wi[0] = 0.0;
        for (size_t l = 1; l < nl; l++) {
            double g = (ub[l] - ua[l]) * inv_dx, dz = (zeta[l] - zeta[l - 1]) * half;
            if (zeta[l - 1] <= 0.0 && zeta[l] > 0.0) {
                /* F at the mid-plane, on the linear g between the layers */
                double t = (0.0 - zeta[l - 1]) / (zeta[l] - zeta[l - 1]);
                double g0 = g_prev + t * (g - g_prev);
                F0 = F + 0.5 * (g_prev + g0) * t * dz;
            }
            F += 0.5 * (g_prev + g) * dz;
            wi[l] = F;
            g_prev = g;
        }
        /* the mid-plane outside the layers: g held constant beyond them */
        if (zeta[0] > 0.0)
            F0 = -((ub[0] - ua[0]) * inv_dx) * zeta[0] * half;
        else if (zeta[nl - 1] <= 0.0)
            F0 = F - g_prev * zeta[nl - 1] * half;
        for (size_t l = 0; l < nl; l++)
            wi[l] = -(wi[l] - F0);
        /* The export's flow rate is not exactly constant along x (the
         * differences of a discrete profile), which leaves w(wall) =
         * -dq/dx / 2 instead of 0; take that share out linearly in zeta so
         * that no melt crosses a wall. */
        double wlo = wi[0], whi = wi[nl - 1], z0 = zeta[0], z1 = zeta[nl - 1];
        for (size_t l = 0; l < nl; l++) {
            double a = (zeta[l] - z0) / (z1 - z0);
            wi[l] -= (1.0 - a) * wlo + a * whi;
        }
    }
}
