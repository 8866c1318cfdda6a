/* moldseg — kinematic fountain mapping at the flow front.
 *
 * In the frame of the front, core melt (u > U) flows towards the front and
 * turns outwards onto the walls (u < U). Volume is conserved along the way,
 * so a bead keeps its stream function psi(z) = integral_0^z (u - U) dz'
 * (docs/method.md, step 5). The profile is taken as linear between the layers of
 * the export, so psi is exact and piecewise quadratic; u = 0 is assumed at
 * the wall when the layers stop short of it.
 */
#include "dem/sim_private.h"

#include "moldseg/error.h"

#include <math.h>
#include <stddef.h>

/* The half profile on `side` (+1: z >= 0, -1: z <= 0) as (z >= 0, u)
 * pairs from the mid-plane to the wall. Returns the count. */
static size_t half_profile(const double *zeta, const double *u, size_t n, double H, int side,
                           double *hz, double *hu)
{
    size_t m = 0;
    /* value at the mid-plane, by linear interpolation between the layers */
    double u0 = 0.0;
    if (zeta[0] >= 0.0)
        u0 = u[0];
    else if (zeta[n - 1] <= 0.0)
        u0 = u[n - 1];
    else {
        for (size_t j = 0; j + 1 < n; j++) {
            if (zeta[j] <= 0.0 && zeta[j + 1] >= 0.0) {
                double a = (0.0 - zeta[j]) / (zeta[j + 1] - zeta[j]);
                u0 = (1.0 - a) * u[j] + a * u[j + 1];
                break;
            }
        }
    }
    hz[m] = 0.0;
    hu[m] = u0;
    m++;
    for (size_t q = 0; q < n; q++) {
        size_t j = side > 0 ? q : n - 1 - q;
        double zj = side * zeta[j];
        if (zj <= 0.0 || zj > 1.0)
            continue;
        hz[m] = zj * 0.5 * H;
        hu[m] = u[j];
        m++;
    }
    if (hz[m - 1] < 0.5 * H) {
        hz[m] = 0.5 * H;
        hu[m] = 0.0;
        m++;
    }
    return m;
}

static double mean_velocity(const double *hz, const double *hu, size_t m)
{
    double q = 0.0;
    for (size_t j = 0; j + 1 < m; j++)
        q += 0.5 * (hu[j] + hu[j + 1]) * (hz[j + 1] - hz[j]);
    return q / hz[m - 1];
}

/* psi at z (0 <= z <= H/2), with psi_j at the nodes given. */
static double psi_at(const double *hz, const double *hu, const double *psi, size_t m, double U,
                     double z)
{
    size_t j = 0;
    while (j + 2 < m && z > hz[j + 1])
        j++;
    double dz = z - hz[j], h = hz[j + 1] - hz[j];
    double slope = h > 0 ? (hu[j + 1] - hu[j]) / h : 0.0;
    return psi[j] + (hu[j] - U) * dz + 0.5 * slope * dz * dz;
}

static void psi_nodes(const double *hz, const double *hu, size_t m, double U, double *psi)
{
    psi[0] = 0.0;
    for (size_t j = 0; j + 1 < m; j++)
        psi[j + 1] = psi[j] + (0.5 * (hu[j] + hu[j + 1]) - U) * (hz[j + 1] - hz[j]);
}

/* The half profile holds the mid-plane, at most n layers and the wall. */
int ms_dem_fountain_ws_init(struct ms_fountain_ws *ws, size_t n_layers)
{
    ws->cap = n_layers + 2;
    ws->hz = malloc(ws->cap * sizeof *ws->hz);
    ws->hu = malloc(ws->cap * sizeof *ws->hu);
    ws->psi = malloc(ws->cap * sizeof *ws->psi);
    if (!ws->hz || !ws->hu || !ws->psi) {
        ms_dem_fountain_ws_free(ws);
        return ms_error(MS_ERR_NOMEM, "DEM: out of memory for the fountain mapping");
    }
    return MS_OK;
}

void ms_dem_fountain_ws_free(struct ms_fountain_ws *ws)
{
    free(ws->hz);
    free(ws->hu);
    free(ws->psi);
    ws->hz = ws->hu = ws->psi = NULL;
    ws->cap = 0;
}

double ms_dem_fountain_psi(struct ms_fountain_ws *ws, const double *zeta, const double *u, size_t n,
                           double H, double z)
{
    double *hz = ws->hz, *hu = ws->hu, *psi = ws->psi;
    int side = z < 0 ? -1 : 1;
    size_t m = half_profile(zeta, u, n, H, side, hz, hu);
    double U = mean_velocity(hz, hu, m);
    psi_nodes(hz, hu, m, U, psi);
    return psi_at(hz, hu, psi, m, U, fmin(fabs(z), 0.5 * H));
}

double ms_dem_fountain_map(struct ms_fountain_ws *ws, const double *zeta, const double *u, size_t n,
                           double H, double z0)
{
    double *hz = ws->hz, *hu = ws->hu, *psi = ws->psi;
    int side = z0 < 0 ? -1 : 1;
    size_t m = half_profile(zeta, u, n, H, side, hz, hu);
    double U = mean_velocity(hz, hu, m);
    if (!(U > 0.0))
        return z0;
    psi_nodes(hz, hu, m, U, psi);
    /* z*: the outermost point where u comes down through U. */
    size_t j = m - 1;
    while (j > 0 && hu[j] < U)
        j--;
    if (hu[j] < U)
        return z0; /* nowhere faster than the front */
    double zstar = hz[j];
    if (j + 1 < m && hu[j] > U) {
        double a = (hu[j] - U) / (hu[j] - hu[j + 1]);
        zstar = hz[j] + a * (hz[j + 1] - hz[j]);
    }
    double a0 = fabs(z0);
    if (a0 >= zstar)
        return z0;
    double target = psi_at(hz, hu, psi, m, U, a0);
    /* psi falls from its maximum at z* to 0 at the wall: bisect there. */
    double lo = zstar, hi = 0.5 * H;
    if (target >= psi_at(hz, hu, psi, m, U, lo))
        return side * lo;
    for (int it = 0; it < 60; it++) {
        double mid = 0.5 * (lo + hi);
        if (psi_at(hz, hu, psi, m, U, mid) > target)
            lo = mid;
        else
            hi = mid;
    }
    return side * 0.5 * (lo + hi);
}
