/* fillmodel — 2.5-D thermal filling model of the flat plaque (a tool, not
 * part of libmoldseg). GENERATES fixture exports; it is not a commercial
 * molding simulator.
 *
 * Strip along the flow x (0..L) and half the thickness z (0 mid-plane ..
 * H/2 wall), film gate at x = 0, symmetric about the mid-plane.
 *  - Hele-Shaw momentum per station: shear stress tau = G z; a generalized
 *    Newtonian fluid with the Cross-WLF viscosity; G solved so that the
 *    melt carries q = Q/W; no flow below the no-flow temperature.
 *  - Energy: rho cp (dT/dt + u dT/dx) = k d2T/dz2 + tau gammadot; upwind in
 *    x, implicit in z; wall at T_wall, melt enters at T_melt.
 *  - Front by volume balance, x_f = Q t / (W H); a station joins the melt
 *    at T_melt when the front reaches it (fountain flow brings core melt to
 *    the wall).
 * SI units inside; temperatures in kelvin.
 */
#ifndef MOLDSEG_FILLMODEL_H
#define MOLDSEG_FILLMODEL_H

#include <stddef.h>

struct fm_params {
    double L, W, H;            /* m */
    double Q;                  /* injection rate, m^3/s */
    double T_melt, T_wall, T_noflow; /* K */
    double k, cp, rho;         /* W/(m K), J/(kg K), kg/m^3 */
    /* Cross-WLF: eta0 = D1 exp(-A1 (T - T*) / (A2 + T - T*)), T* = D2 + D3 p;
     * eta = eta0 / (1 + (eta0 gammadot / tau*)^(1 - n)) */
    double n, tau_star, D1, D2, D3, A1, A2;
    size_t nx;                 /* stations over [0, L] */
    size_t nz;                 /* intervals over [0, H/2] */
    size_t frames;             /* frames: every 1/frames of the fill */
    double dt_max;             /* s; 0: fill time / 1000 */
    int isothermal;            /* 1: T stays T_melt (energy equation off) */
    int viscous_heating;       /* 1: tau gammadot source on */
};

/* The defaults of the issue: PP Cross-WLF (a public Moldflow-measured
 * grade), k 0.17, cp 2700, rho 738, melt 230 C, mold 30 C, no-flow 130 C,
 * 80 x 80 x 2 mm, 81 stations, 20 intervals, 25 frames. */
void fm_params_default(struct fm_params *p, double Q_m3_s);

/* Cross-WLF zero-shear viscosity (Pa s) at T (K), and the shear rate
 * (1/s) at which the fluid carries shear stress tau (Pa). */
double fm_eta0(const struct fm_params *p, double T);
double fm_shear_rate(const struct fm_params *p, double eta0, double tau);

/* One frame of the output. */
struct fm_frame {
    double t;                  /* s */
    size_t filled;             /* stations with x <= x_f(t) */
    double *u;                 /* [nx][2 nz + 1] velocity on zeta = -1..1, m/s */
    double *T;                 /* [nx][2 nz + 1] temperature, K */
    double *frozen;            /* [nx] frozen fraction, both walls */
    double *q;                 /* [nx] flow per unit width carried, m^2/s */
};

struct fm_result {
    size_t nx, nlayers, nframes;
    double *x;                 /* [nx] */
    double *zeta;              /* [nlayers] */
    double *fill_time;         /* [nx] */
    struct fm_frame *frames;   /* [nframes] */
    double t_fill;
    size_t steps;
};

/* Run the model. 0 ok; -1 with a message in err (short shot, bad
 * parameters). */
int fm_run(const struct fm_params *p, struct fm_result *out, char *err, size_t nerr);
void fm_result_free(struct fm_result *r);

/* Pieces, for tests. */
/* Velocity profile of one column: T[0..nz] (K) at z_j = j H/(2 nz); solves
 * G so that 2 * integral_0^{H/2} u dz = q. Writes u[0..nz], gammadot[0..nz]
 * and returns G (Pa/m), or -1 when the column cannot flow. */
double fm_column_flow(const struct fm_params *p, const double *T, double q, double G_guess,
                      double *u, double *gdot);
/* Implicit conduction step of one column (symmetry at z = 0, T_wall at
 * z = H/2) with a volumetric source S[0..nz] (W/m^3, may be NULL). */
void fm_column_conduct(const struct fm_params *p, double *T, const double *S, double dt,
                       double *work);
/* Frozen thickness per wall (m) of a column: distance from the wall to where
 * T first reaches T_noflow (linear between nodes). */
double fm_column_frozen(const struct fm_params *p, const double *T);
/* xi of the conduction (Neumann) solution: erf(xi) = (T_nf - T_w)/(T_m - T_w). */
double fm_neumann_xi(const struct fm_params *p);

#endif /* MOLDSEG_FILLMODEL_H */
