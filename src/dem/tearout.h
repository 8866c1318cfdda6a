/* moldseg — tear-out of a bead partly embedded in the frozen layer, from
 * the moment balance about its downstream rim (docs/tearout.md).
 *
 * Pure functions of one bead's local state; no simulation state. The
 * balance reading (capture_balance.c) evaluates the rollout speed, moment
 * and resistance per touching bead and step; ms_dem_tearout_decide finds
 * where that integration settles (docs/tearout.md, tests, the table).
 *
 * Frame: the frozen surface is the plane n = 0, n the distance from it
 * into the melt; the melt's velocity along the surface is G n (G the
 * melt-side shear rate, signed: > 0 when the melt moves in +x). A bead of
 * radius r is embedded a depth e: its centre lies at n = r - e.
 */
#ifndef MOLDSEG_DEM_TEAROUT_H
#define MOLDSEG_DEM_TEAROUT_H

/* One bead at the frozen surface. SI units. */
struct ms_tearout_input {
    double radius_m;            /* r > 0 */
    double embed_m;             /* e: depth below the frozen surface of its lowest point */
    double theta;               /* capture depth in radii, 0 < theta <= 2 ([numerics] theta) */
    double front_speed_m_s;     /* ds/dt >= 0: the frozen surface's advance into the melt */
    double shear_rate_1_s;      /* G, signed, melt side of the frozen surface */
    double melt_viscosity_Pa_s; /* mu > 0, melt at the frozen surface */
    double front_viscosity_Pa_s; /* mu_f >= 0, material at the freezing front */
    double hold_c;              /* C_h > 0: front-side resistance / its anchor (1) */
    double melt_c;              /* C_m > 0: melt-side resistance / its anchor (1) */
};

/* What the balance gives for it. */
struct ms_tearout_result {
    double contact_radius_m;    /* a = sqrt(e (2r - e)), the rim's radius */
    double flow_moment_N_m;     /* M(e): the flow's moment about the downstream rim */
    double hold_N_m_s;          /* R(e): resisting moment per rate of rotation about the rim */
    double roll_rate_1_s;       /* Omega = M / R, signed as G */
    double rollout_speed_m_s;   /* a |Omega|: how fast the roll alone lifts the bead out */
    double peak_rollout_speed_m_s; /* the largest a |Omega| over 0 < e < 2r */
    double t_out_s;             /* time the roll takes from e to e = 0, front held still */
    double t_emb_s;             /* time the front takes from e to theta r, flow off */
    double critical_embed_m;    /* e_c: held (captured) from e_c on; in [0, theta r] */
    double ride_embed_m;        /* e_1: where an uncaptured bead settles, the smallest e with
                                   roll-out speed = ds/dt (0 when ds/dt = 0) */
    int touching;               /* e > 0 */
    int captured;               /* 1: the front wins, the bead stays in the skin */
    /* A bead not captured rolls about the downstream rim back onto the
     * surface: its centre moves by dx along the flow (sign of G) and ends
     * height above the frozen surface (r - e_1). A captured bead, or one
     * not touching: dx = 0, height = r - e. */
    double landing_dx_m;
    double landing_height_m;
};

/* Cross-WLF viscosity law (Moldflow's form). */
struct ms_cross_wlf {
    double n, tau_star_Pa, D1_Pa_s, D2_K, D3_K_Pa, A1, A2_K;
};
/* The fixtures' law (tools/fillmodel, docs/fillmodel.md). */
extern const struct ms_cross_wlf ms_dem_tearout_fixture_wlf;

/* eta(T, p, gamma) in Pa s: eta0 = D1 exp(-A1 (T - T*) / (A2 + T - T*)),
 * T* = D2 + D3 p, eta = eta0 / (1 + (eta0 gamma / tau*)^(1 - n)); gamma = 0
 * gives eta0. INFINITY at or below T* - A2 (the law has no flow there). */
double ms_dem_tearout_cross_wlf_Pa_s(const struct ms_cross_wlf *law, double temperature_K,
                                     double pressure_Pa, double shear_rate_1_s);

/* The flow's moment about the downstream rim of a bead embedded e (N m,
 * signed as G): the touching sphere's F r + T (O'Neill 1968) scaled with
 * the exposed cap's height, ((2r - e) / 2r)^3. */
double ms_dem_tearout_flow_moment_N_m(double melt_viscosity_Pa_s, double shear_rate_1_s,
                                      double radius_m, double embed_m);
/* Resistance to rotation about the rim (N m s):
 * 14 pi r^3 (C_m mu (1 - g) + C_h mu_f g), g the embedded share of the
 * bead's volume. */
double ms_dem_tearout_hold_N_m_s(const struct ms_tearout_input *in, double embed_m);
/* How fast the roll alone lifts the bead out at embedding e (m/s, >= 0). */
double ms_dem_tearout_rollout_speed_m_s(const struct ms_tearout_input *in, double embed_m);
/* The depth at the end of tau seconds of contact (m, in [0, e]), the
 * front's advance over them already in in->embed_m = e: the roll of
 * de/dt = ds/dt - v_out(e) in one implicit (backward Euler) step,
 * y + tau v_out(y) = e, its largest root (the one reached from e as tau
 * grows from 0; the iteration falls to it from e). Where the roll is far
 * faster than the step (most beads at the surface) it gives the depth e_1
 * where it balances the front (v_out(e_1) = ds/dt) instead of the explicit
 * step's swing between e and 0, so that what the roll does over a time
 * does not depend on how that time is cut into steps (test
 * roll_does_not_depend_on_the_step). The root is the only one while
 * tau max(-v_out') < 1 on the falling side of v_out (max(-v_out') =
 * 0.84 G at mu_f / mu = 20, 3.4 G at 10^4, 10.7 G at 10^6, C_h = C_m = 1:
 * the stokes default step, tau G <= 0.2 at the cavity's largest shear
 * rate, keeps within it up to mu_f / mu of about 10^4; the scenes' front
 * is 20-100 times the melt). */
double ms_dem_tearout_roll_end_m(const struct ms_tearout_input *in, double tau_s);
/* The roll's time from e to 0 with the front held still (s; closed form). */
double ms_dem_tearout_time_s(const struct ms_tearout_input *in);

/* The whole balance. 0, or MS_ERR_INPUT when an input is out of its range
 * (no message: this runs per bead and step; the caller checks its inputs
 * once, where they come from); out is then all NAN. */
int ms_dem_tearout_decide(const struct ms_tearout_input *in, struct ms_tearout_result *out);

#endif /* MOLDSEG_DEM_TEAROUT_H */
