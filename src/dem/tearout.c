/* moldseg — tear-out of a partly embedded bead from the moment balance
 * about its downstream rim (docs/tearout.md derives every step).
 *
 * The frozen surface is an isotherm moving through a liquid, not a socket:
 * the bead moves with the material around it, and the front embeds it at
 * ds/dt. The melt's shear flow turns it about the downstream rim of its
 * contact circle against the viscous resistance of what surrounds it (the
 * very viscous material at the front around the embedded cap, the melt
 * around the rest). In Stokes flow rates add, so the embedding obeys
 *
 *   de/dt = ds/dt - v_out(e),  v_out = a(e) |M(e)| / R(e),
 *
 * a the rim's radius, M the flow's moment about the rim, R the resistance
 * to rotation about it. v_out vanishes at e = 0 (rotation about the
 * contact point does not lift the centre) and at e = 2r, with one maximum
 * between. The bead is captured when the front outruns the roll at every
 * depth from e to theta r; otherwise it rolls back to the surface and rides
 * there at the smallest e where the two rates are equal.
 */
#include "dem/tearout.h"

#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <math.h>

const struct ms_cross_wlf ms_dem_tearout_fixture_wlf = {
    .n = MS_FIXTURE_CROSS_WLF_N,
    .tau_star_Pa = MS_FIXTURE_CROSS_WLF_TAU_STAR_PA,
    .D1_Pa_s = MS_FIXTURE_CROSS_WLF_D1_PA_S,
    .D2_K = MS_FIXTURE_CROSS_WLF_D2_K,
    .D3_K_Pa = MS_FIXTURE_CROSS_WLF_D3_K_PA,
    .A1 = MS_FIXTURE_CROSS_WLF_A1,
    .A2_K = MS_FIXTURE_CROSS_WLF_A2_K,
};

double ms_dem_tearout_cross_wlf_Pa_s(const struct ms_cross_wlf *law, double temperature_K,
                                     double pressure_Pa, double shear_rate_1_s)
{
    double dT = temperature_K - (law->D2_K + law->D3_K_Pa * pressure_Pa);
    if (!(law->A2_K + dT > 0.0))
        return INFINITY; /* the WLF form diverges at T* - A2: no flow below */
    double eta0 = law->D1_Pa_s * exp(-law->A1 * dT / (law->A2_K + dT));
    if (!(shear_rate_1_s > 0.0) || !isfinite(shear_rate_1_s))
        return eta0;
    return eta0 / (1.0 + pow(eta0 * shear_rate_1_s / law->tau_star_Pa, 1.0 - law->n));
}

/* F r + T of the touching sphere in units of 2 pi mu G r^3:
 * (6 f* r^2 r + 4 t* r^3) / 2 = 3 f* + 2 t* (6.9895). */
static double touching_moment_coeff(void)
{
    return 3.0 * MS_TOUCHING_SPHERE_FORCE_COEFF + 2.0 * MS_TOUCHING_SPHERE_TORQUE_COEFF;
}

/* e / r within [0, 2] (NaN: 0). Comparisons, not fmax / fmin: this is in
 * every step of the roll's iteration, and the C library's are calls; the
 * same values (a -0 that fmax might keep gives the same moment and
 * resistance as 0). */
static double depth_ratio(double radius_m, double embed_m)
{
    double x = embed_m / radius_m;
    x = x > 0.0 ? x : 0.0;
    return x < 2.0 ? x : 2.0;
}

/* The embedded share of the bead's volume: the cap of height e,
 * pi e^2 (3r - e) / 3, over 4/3 pi r^3. */
static double embedded_share(double x)
{
    return x * x * (3.0 - x) / 4.0;
}

double ms_dem_tearout_flow_moment_N_m(double melt_viscosity_Pa_s, double shear_rate_1_s,
                                      double radius_m, double embed_m)
{
    double x = depth_ratio(radius_m, embed_m), k = 1.0 - 0.5 * x; /* exposed height / 2r */
    return 2.0 * M_PI * melt_viscosity_Pa_s * shear_rate_1_s * radius_m * radius_m * radius_m *
           touching_moment_coeff() * k * k * k;
}

double ms_dem_tearout_hold_N_m_s(const struct ms_tearout_input *in, double embed_m)
{
    double r = in->radius_m, g = embedded_share(depth_ratio(r, embed_m));
    /* g = 0: no front-side term, also when mu_f is infinite */
    double front = g > 0.0 ? in->hold_c * in->front_viscosity_Pa_s * g : 0.0;
    double melt = g < 1.0 ? in->melt_c * in->melt_viscosity_Pa_s * (1.0 - g) : 0.0;
    return MS_ROTATION_ABOUT_SURFACE_POINT * M_PI * r * r * r * (melt + front);
}

double ms_dem_tearout_rollout_speed_m_s(const struct ms_tearout_input *in, double embed_m)
{
    double r = in->radius_m;
    if (!(embed_m > 0.0) || !(embed_m < 2.0 * r))
        return 0.0;
    double hold = ms_dem_tearout_hold_N_m_s(in, embed_m);
    if (isinf(hold))
        return 0.0;
    double a = sqrt(embed_m * (2.0 * r - embed_m));
    double m = ms_dem_tearout_flow_moment_N_m(in->melt_viscosity_Pa_s, in->shear_rate_1_s, r,
                                              embed_m);
    return a * fabs(m) / hold;
}

/* |Omega| = |M| / R at depth y (1/s; 0 where the front holds it rigidly). */
static double roll_rate(const struct ms_tearout_input *in, double y)
{
    double hold = ms_dem_tearout_hold_N_m_s(in, y);
    if (isinf(hold))
        return 0.0;
    return fabs(ms_dem_tearout_flow_moment_N_m(in->melt_viscosity_Pa_s, in->shear_rate_1_s,
                                               in->radius_m, y)) / hold;
}

/* The roll's iteration stops when the depth it has left to go, as its
 * shrinking steps tell (a step s after one of s / rho leaves about
 * s rho / (1 - rho)), is below this share of the step's roll e - y (or
 * 1e-12 r, the stop of before, where that is larger): our choice. The
 * share is relative, not of r: the method scheme's short step rolls a
 * bead by little a step, and a stop at 1e-6 r, one-sided as the
 * iteration comes from e, shifted end - begin of the demo by
 * +0.085 +- 0.026 wt% over seven seeds. Measured (docs/performance.md,
 * "The roll's stop"): 2.95 iterations a call against 5.41 at 250 um /
 * 25 wt% (stokes), 2.15 against 3.57 in the demo (method); the depth
 * within 1e-6 of the roll of the root (test roll_end_is_the_root:
 * 9.9e-7 at most). */
#define ROLL_TOL 1e-6
#define ROLL_TOL_R 1e-12

double ms_dem_tearout_roll_end_m(const struct ms_tearout_input *in, double tau_s)
{
    double r = in->radius_m, e = fmin(in->embed_m, 2.0 * r);
    if (!(e > 0.0))
        return 0.0;
    if (!(tau_s > 0.0))
        return e;
    /* y + tau sqrt(y) w(y) = e, w = sqrt(2r - y) |Omega(y)| (v_out = sqrt(y) w):
     * with w held, a quadratic in sqrt(y); w changes slowly with y, so a few
     * of these steps converge, each kept inside the bracket [lo, hi] where
     * h(y) = y + tau v_out(y) - e changes sign (bisection where one leaves
     * it; h(0) = -e < 0 <= h(e)) */
    double lo = 0.0, hi = e, y = e, last = 0.0; /* last: the step before (0: none) */
    double tol_r = ROLL_TOL_R * r;
    for (int it = 0; it < 100; it++) {
        double w = sqrt(2.0 * r - y) * roll_rate(in, y);
        double h = y + tau_s * sqrt(y) * w - e;
        if (h == 0.0)
            return y; /* also where nothing turns it at e */
        if (h > 0.0)
            hi = y;
        else
            lo = y;
        double b = tau_s * w, q = 2.0 * e / (b + sqrt(b * b + 4.0 * e)); /* no cancellation */
        double next = q * q;
        int bisect = !(next > lo && next < hi);
        if (bisect)
            next = 0.5 * (lo + hi);
        /* two steps of the iteration shrinking by rho leave about
         * step rho / (1 - rho) to go: done when that is within the
         * tolerance (the step itself after a bisection or the first step) */
        double step = fabs(next - y), rho = !bisect && step < last ? step / last : -1.0;
        double tol = ROLL_TOL * fabs(e - next);
        tol = tol > tol_r ? tol : tol_r; /* a comparison, not fmax (a call, every step) */
        int done = rho >= 0.0 ? step * rho <= tol * (1.0 - rho) : step <= tol;
        if (done || hi - lo <= tol)
            return next;
        last = bisect ? 0.0 : step;
        y = next;
    }
    return y;
}

/* The two integrals of the roll's time over the rotation angle, in
 * t = tan(psi / 2) (docs/tearout.md): K for the melt-side resistance,
 * J for the front side's, J = t^5/5 + 2t^3/3 - 2t + 2 atan t, summed as
 * its series where the closed form cancels (J ~ 3t^5/5). */
static double integral_K(double t)
{
    double t2 = t * t;
    return t * (1.0 + t2 * (2.0 / 3.0 + t2 / 5.0));
}

static double integral_J(double t)
{
    double t2 = t * t;
    if (t > 0.5)
        return t * t2 * t2 / 5.0 + 2.0 * t * t2 / 3.0 - 2.0 * t + 2.0 * atan(t);
    /* 3t^5/5 + 2 sum_{k >= 3} (-1)^k t^(2k+1) / (2k+1); t^2 <= 1/4 */
    double p = t * t2 * t2, sum = 0.6 * p;
    for (int k = 3; k < 40; k++) {
        p *= -t2;
        sum += 2.0 * p / (2 * k + 1);
    }
    return sum;
}

double ms_dem_tearout_time_s(const struct ms_tearout_input *in)
{
    double r = in->radius_m, e = in->embed_m;
    if (!(e > 0.0))
        return 0.0;
    if (!(e < 2.0 * r) || in->shear_rate_1_s == 0.0)
        return INFINITY;
    if (isinf(in->front_viscosity_Pa_s))
        return INFINITY;
    double t = sqrt(e / (2.0 * r - e));
    double mu = in->melt_viscosity_Pa_s;
    double cm = in->melt_c, ch = in->hold_c * in->front_viscosity_Pa_s / mu;
    /* dt = R / |M| dpsi, R = 14 pi r^3 mu (C_m + (C_h mu_f / mu - C_m) g) */
    return MS_ROTATION_ABOUT_SURFACE_POINT /
           (fabs(in->shear_rate_1_s) * touching_moment_coeff()) *
           (cm * integral_K(t) + (ch - cm) * integral_J(t));
}

/* Speed of the roll at x = e / r, for the searches. */
static double speed_at(const struct ms_tearout_input *in, double x)
{
    return ms_dem_tearout_rollout_speed_m_s(in, x * in->radius_m);
}

/* Where v_out peaks over 0 < x < 2: golden section (v_out has one maximum,
 * test tearout_speed_has_one_peak). */
static double peak_ratio(const struct ms_tearout_input *in)
{
    const double phi = 0.5 * (sqrt(5.0) - 1.0);
    double lo = 0.0, hi = 2.0;
    double x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo);
    double f1 = speed_at(in, x1), f2 = speed_at(in, x2);
    for (int it = 0; it < 80; it++) {
        if (f1 < f2) {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + phi * (hi - lo);
            f2 = speed_at(in, x2);
        } else {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - phi * (hi - lo);
            f1 = speed_at(in, x1);
        }
    }
    return 0.5 * (lo + hi);
}

/* The x in [lo, hi] where v_out crosses ds/dt, v_out - ds/dt changing sign
 * over the interval (bisection). */
static double crossing(const struct ms_tearout_input *in, double lo, double hi)
{
    double s = in->front_speed_m_s;
    int lo_above = speed_at(in, lo) > s;
    for (int it = 0; it < 80; it++) {
        double mid = 0.5 * (lo + hi);
        if ((speed_at(in, mid) > s) == lo_above)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

static int valid(const struct ms_tearout_input *in)
{
    return in->radius_m > 0.0 && isfinite(in->radius_m) && isfinite(in->embed_m) &&
           in->theta > 0.0 && in->theta <= 2.0 && in->front_speed_m_s >= 0.0 &&
           isfinite(in->shear_rate_1_s) && in->melt_viscosity_Pa_s > 0.0 &&
           isfinite(in->melt_viscosity_Pa_s) && in->front_viscosity_Pa_s >= 0.0 &&
           in->hold_c > 0.0 && isfinite(in->hold_c) && in->melt_c > 0.0 &&
           isfinite(in->melt_c);
}

int ms_dem_tearout_decide(const struct ms_tearout_input *in, struct ms_tearout_result *out)
{
    if (!valid(in)) {
        *out = (struct ms_tearout_result){
            NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN, 0, 0, NAN, NAN};
        return MS_ERR_INPUT;
    }
    double r = in->radius_m, e = in->embed_m, s = in->front_speed_m_s;
    double x = depth_ratio(r, e);
    struct ms_tearout_result o = {0};
    o.touching = e > 0.0;
    o.contact_radius_m = o.touching ? r * sqrt(x * (2.0 - x)) : 0.0;
    o.flow_moment_N_m = ms_dem_tearout_flow_moment_N_m(in->melt_viscosity_Pa_s,
                                                       in->shear_rate_1_s, r, e);
    o.hold_N_m_s = ms_dem_tearout_hold_N_m_s(in, e);
    o.roll_rate_1_s = isinf(o.hold_N_m_s) ? 0.0 : o.flow_moment_N_m / o.hold_N_m_s;
    o.rollout_speed_m_s = ms_dem_tearout_rollout_speed_m_s(in, e);
    o.t_out_s = ms_dem_tearout_time_s(in);
    double theta_r = in->theta * r;
    o.t_emb_s = e >= theta_r ? 0.0 : s > 0.0 ? (theta_r - e) / s : INFINITY;

    /* e_c: the front outruns the roll at every depth from e_c to theta r */
    double xp = peak_ratio(in), vp = speed_at(in, xp);
    o.peak_rollout_speed_m_s = vp;
    if (!(vp > s))
        o.critical_embed_m = 0.0; /* the front wins at every depth */
    else if (speed_at(in, in->theta) > s)
        o.critical_embed_m = theta_r; /* the roll wins up to theta r */
    else if (xp >= in->theta)
        o.critical_embed_m = 0.0; /* rising up to theta r and below ds/dt there */
    else
        o.critical_embed_m = crossing(in, xp, in->theta) * r; /* on the falling side */
    /* e_1: the rising side's crossing, where an uncaptured bead settles */
    o.ride_embed_m = vp > s ? (s > 0.0 ? crossing(in, 0.0, xp) * r : 0.0) : NAN;

    o.captured = o.touching && (e >= theta_r || e >= o.critical_embed_m);
    if (o.touching && !o.captured) {
        /* rotation about the rim P from depth e to e_1: the centre goes
         * from a(e) upstream of P to a(e_1) upstream of it, downstream of
         * the flow (the moment's sense), and ends r - e_1 off the surface */
        double x1 = depth_ratio(r, o.ride_embed_m);
        double a1 = r * sqrt(x1 * (2.0 - x1));
        double dx = fmax(0.0, o.contact_radius_m - a1);
        o.landing_dx_m = in->shear_rate_1_s < 0.0 ? -dx : dx;
        o.landing_height_m = r - o.ride_embed_m;
    } else {
        o.landing_dx_m = 0.0;
        o.landing_height_m = r - e;
    }
    *out = o;
    return MS_OK;
}
