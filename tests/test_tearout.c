/* Tests of the tear-out balance on single beads (src/dem/tearout.c,
 * docs/tearout.md): captured when the front's viscosity or speed is high,
 * torn out when not, landing downstream as the moment turns the bead, the
 * limits that reproduce the `engulf` and `wall` readings, monotonicity, and
 * a case worked out by hand. */
#include "testutil.h"

#include "dem/tearout.h"
#include "moldseg/dem.h"
#include "moldseg/error.h"
#include "moldseg/scene.h"

/* The hand-computed case: a 125 um bead (r = 62.5 um) at the melt-side
 * shear rate 187.3 1/s, melt 537 Pa s, front 1.13e4 Pa s, front speed
 * 0.43 mm/s, theta = 1, C_h = C_m = 1. */
static struct ms_tearout_input hand_case(double embed_m)
{
    return (struct ms_tearout_input){
        .radius_m = 62.5e-6,
        .embed_m = embed_m,
        .theta = 1.0,
        .front_speed_m_s = 0.43e-3,
        .shear_rate_1_s = 187.3,
        .melt_viscosity_Pa_s = 537.0,
        .front_viscosity_Pa_s = 1.13e4,
        .hold_c = 1.0,
        .melt_c = 1.0,
    };
}

static struct ms_tearout_result decide(const struct ms_tearout_input *in)
{
    struct ms_tearout_result o;
    assert_int_equal(ms_dem_tearout_decide(in, &o), MS_OK);
    return o;
}

/* Worked out independently (Python, double precision, from the formulas
 * of docs/tearout.md, not from this code; t_out by a 200,000-point
 * midpoint quadrature of dpsi / Omega(psi), the roots by bisection on a
 * 100,000-point grid):
 *   e = 23.7 um: x = e/r = 0.3792, a = sqrt(e (2r - e)) = 48.998061 um.
 *   Touching sphere: F r + T = 6 pi mu r^2 G 1.7005 r + 4 pi mu r^3 G 0.9440
 *     = 2 pi 537 187.3 (62.5e-6)^3 (3 1.7005 + 2 0.9440) = 1.0783956e-6 N m;
 *   exposed (1 - x/2)^3 = 0.5322309: M = 5.7395308e-7 N m.
 *   g = x^2 (3 - x) / 4 = 0.094213: R = 14 pi r^3 (537 (1 - g) + 1.13e4 g)
 *     = 1.6654578e-8 N m s; Omega = M / R = 34.462181 1/s;
 *     v_out = a Omega = 1.6885800 mm/s.
 *   t_out = 0.0091196090 s (closed form 14 / (G 6.9895) (K + (mu_f/mu - 1) J),
 *     T = sqrt(e / (2r - e)) = 0.48369261, K = 0.56443042, J = 0.014386186:
 *     the same to 1e-11); t_emb = (r - e) / ds/dt = 0.090232558 s.
 *   v_out peaks at 8.9003 ds/dt; it equals ds/dt at e_1 = 0.042392829 um
 *     (rising side) and e_c = 44.816613 um (falling side).
 *   e < e_c: torn out, landing a(e) - a(e_1) = 46.696473 um downstream,
 *     centre r - e_1 = 62.457607 um off the frozen surface.
 *   e = 50 um > e_c: captured; t_out = 0.050235804 s. */
static void hand_computed_case(void **state)
{
    (void)state;
    struct ms_tearout_input in = hand_case(23.7e-6);
    struct ms_tearout_result o = decide(&in);
    assert_true(o.touching);
    assert_near(o.contact_radius_m, 4.8998061186132665e-05, 1e-15);
    assert_near(ms_dem_tearout_flow_moment_N_m(537.0, 187.3, 62.5e-6, 0.0),
                1.0783955639243582e-06, 1e-17);
    assert_near(o.flow_moment_N_m, 5.739530786321263e-07, 1e-17);
    assert_near(o.hold_N_m_s, 1.6654578120266248e-08, 1e-19);
    assert_near(o.roll_rate_1_s, 34.46218057806623, 1e-9);
    assert_near(o.rollout_speed_m_s, 1.6885800325716419e-3, 1e-13);
    assert_near(o.t_out_s, 0.009119608998173347, 1e-12);
    assert_near(o.t_emb_s, 0.09023255813953489, 1e-15);
    assert_near(o.peak_rollout_speed_m_s / in.front_speed_m_s, 8.900318551273458, 1e-6);
    assert_near(o.ride_embed_m, 4.239282906027167e-08, 1e-15);
    assert_near(o.critical_embed_m, 4.4816613463500714e-05, 1e-12);
    assert_false(o.captured);
    assert_near(o.landing_dx_m, 4.669647336886863e-05, 1e-12);
    assert_near(o.landing_height_m, 6.245760717093973e-05, 1e-15);

    in.embed_m = 50e-6;
    o = decide(&in);
    assert_true(o.captured);
    assert_near(o.t_out_s, 0.05023580402293664, 1e-12);
    assert_near(o.landing_dx_m, 0.0, 0);
    assert_near(o.landing_height_m, 62.5e-6 - 50e-6, 1e-20);
}

/* The closed-form t_out against a quadrature of de / v_out in the test. */
static void time_is_the_integral_of_the_roll(void **state)
{
    (void)state;
    const double cs[][2] = {{1.0, 1.0}, {0.37, 2.9}, {4.1, 0.23}};
    for (size_t c = 0; c < sizeof cs / sizeof cs[0]; c++)
        for (double e = 3.1e-6; e < 120e-6; e += 17.3e-6) {
            struct ms_tearout_input in = hand_case(e);
            in.hold_c = cs[c][0];
            in.melt_c = cs[c][1];
            /* e = r (1 - cos psi): de / v_out = dpsi / Omega, midpoint rule */
            double psi0 = acos(1.0 - e / in.radius_m), t = 0.0;
            int n = 20000;
            for (int i = 0; i < n; i++) {
                double psi = (i + 0.5) * psi0 / n;
                double ei = in.radius_m * (1.0 - cos(psi));
                t += psi0 / n * ms_dem_tearout_hold_N_m_s(&in, ei) /
                     ms_dem_tearout_flow_moment_N_m(in.melt_viscosity_Pa_s, in.shear_rate_1_s,
                                                    in.radius_m, ei);
            }
            assert_near(ms_dem_tearout_time_s(&in), t, 1e-7 * t);
        }
}

/* The searches assume one maximum of v_out over 0 < e < 2r; checked over
 * six decades of mu_f / mu and both constants. */
static void speed_has_one_peak(void **state)
{
    (void)state;
    const double ratios[] = {0.0, 0.013, 1.0, 21.04, 387.0, 1.9e4, 2.3e6};
    for (size_t k = 0; k < sizeof ratios / sizeof ratios[0]; k++)
        for (double cm = 0.3; cm < 4.0; cm *= 3.1) {
            struct ms_tearout_input in = hand_case(0.0);
            in.front_viscosity_Pa_s = ratios[k] * in.melt_viscosity_Pa_s;
            in.melt_c = cm;
            int n = 4000, falling = 0;
            double prev = 0.0;
            for (int i = 1; i < n; i++) {
                double v = ms_dem_tearout_rollout_speed_m_s(&in, 2.0 * in.radius_m * i / n);
                assert_true(v > 0.0);
                if (v < prev)
                    falling = 1;
                else
                    assert_false(falling); /* no second rise */
                prev = v;
            }
            assert_true(falling);
        }
}

static void captured_when_front_viscous_or_fast(void **state)
{
    (void)state;
    struct ms_tearout_input in = hand_case(23.7e-6);
    assert_false(decide(&in).captured);
    in.front_viscosity_Pa_s = 1.13e4 * 1e4; /* a front 2e5 times the melt */
    assert_true(decide(&in).captured);
    in = hand_case(23.7e-6);
    in.front_speed_m_s = 9.1 * 0.43e-3; /* above the peak roll-out speed */
    struct ms_tearout_result o = decide(&in);
    assert_true(o.captured);
    assert_near(o.critical_embed_m, 0.0, 0);
    assert_true(isnan(o.ride_embed_m));
    /* a slower front or a less viscous one: torn out */
    in = hand_case(23.7e-6);
    in.front_speed_m_s = 0.0371e-3;
    assert_false(decide(&in).captured);
    in = hand_case(23.7e-6);
    in.front_viscosity_Pa_s = 1.13e3;
    assert_false(decide(&in).captured);
}

/* mu_f or ds/dt -> infinity: every touching bead is captured at once, the
 * `engulf` reading (embedded with the front, nothing tears it out). */
static void limit_engulf(void **state)
{
    (void)state;
    for (double e = 1.3e-9; e < 62.5e-6; e *= 3.7) {
        struct ms_tearout_input in = hand_case(e);
        in.front_viscosity_Pa_s = INFINITY;
        struct ms_tearout_result o = decide(&in);
        assert_true(o.captured);
        assert_true(isinf(o.t_out_s));
        assert_near(o.rollout_speed_m_s, 0.0, 0);
        assert_near(o.landing_dx_m, 0.0, 0);
        in = hand_case(e);
        in.front_speed_m_s = INFINITY;
        o = decide(&in);
        assert_true(o.captured);
        assert_near(o.t_emb_s, 0.0, 0);
    }
    /* not touching: nothing to capture, nothing moves */
    struct ms_tearout_input in = hand_case(-4.7e-6);
    in.front_viscosity_Pa_s = INFINITY;
    struct ms_tearout_result o = decide(&in);
    assert_false(o.touching);
    assert_false(o.captured);
    assert_near(o.landing_dx_m, 0.0, 0);
    assert_near(o.landing_height_m, 62.5e-6 + 4.7e-6, 1e-20);
    /* at theta r and beyond: captured by depth whatever the flow */
    in = hand_case(62.5e-6);
    in.front_speed_m_s = 0.0;
    assert_true(decide(&in).captured);
}

/* ds/dt -> 0 (any mu_f), or mu_f -> 0 with the front slower than the melt's
 * own roll-out: torn out at every depth below theta r, put back on the
 * surface with its centre r off it (ds/dt = 0: exactly the `wall`
 * reading), a(e) downstream. */
static void limit_wall(void **state)
{
    (void)state;
    for (double e = 1.3e-9; e < 62.5e-6; e *= 2.9) {
        struct ms_tearout_input in = hand_case(e);
        in.front_speed_m_s = 0.0;
        struct ms_tearout_result o = decide(&in);
        assert_false(o.captured);
        assert_near(o.critical_embed_m, 62.5e-6, 1e-20);
        assert_true(isinf(o.t_emb_s));
        assert_near(o.ride_embed_m, 0.0, 0);
        assert_near(o.landing_height_m, 62.5e-6, 0);
        assert_near(o.landing_dx_m, o.contact_radius_m, 1e-20);
        in = hand_case(e);
        in.front_viscosity_Pa_s = 0.0;
        o = decide(&in);
        assert_false(o.captured);
        assert_true(o.landing_height_m <= 62.5e-6 && o.landing_height_m > 0.99 * 62.5e-6);
    }
}

/* The moment's sense sets the landing: the same bead under the reversed
 * flow lands upstream by the same amount, everything else equal. */
static void lands_downstream(void **state)
{
    (void)state;
    struct ms_tearout_input in = hand_case(31.9e-6);
    struct ms_tearout_result p = decide(&in);
    in.shear_rate_1_s = -in.shear_rate_1_s;
    struct ms_tearout_result m = decide(&in);
    assert_false(p.captured);
    assert_false(m.captured);
    assert_true(p.landing_dx_m > 0.0);
    assert_near(m.landing_dx_m, -p.landing_dx_m, 0);
    assert_true(p.flow_moment_N_m > 0.0 && m.flow_moment_N_m < 0.0);
    assert_true(p.roll_rate_1_s > 0.0 && m.roll_rate_1_s < 0.0);
    assert_near(m.critical_embed_m, p.critical_embed_m, 0);
    assert_near(m.t_out_s, p.t_out_s, 0);
    /* of the order of the rim: between the rim radius less e_1's and a */
    assert_true(p.landing_dx_m <= p.contact_radius_m && p.landing_dx_m > 0.9 * p.contact_radius_m);
}

static void monotone(void **state)
{
    (void)state;
    /* more shear: a deeper embedding needed, a quicker roll */
    double prev_c = 0.0, prev_t = INFINITY;
    for (double g = 11.3; g < 2000.0; g *= 1.7) {
        struct ms_tearout_input in = hand_case(23.7e-6);
        in.shear_rate_1_s = g;
        struct ms_tearout_result o = decide(&in);
        assert_true(o.critical_embed_m >= prev_c);
        assert_true(o.t_out_s < prev_t);
        prev_c = o.critical_embed_m;
        prev_t = o.t_out_s;
    }
    assert_true(prev_c > 0.99 * 62.5e-6);
    /* larger beads: deeper in radii (v_out grows with r, ds/dt does not);
     * the roll's time does not depend on r (both moments ~ r^3) */
    double prev_x = 0.0, t_ref = NAN;
    for (double r = 11.7e-6; r < 400e-6; r *= 1.6) {
        struct ms_tearout_input in = hand_case(0.3791 * r);
        in.radius_m = r;
        struct ms_tearout_result o = decide(&in);
        assert_true(o.critical_embed_m / r >= prev_x);
        prev_x = o.critical_embed_m / r;
        if (isnan(t_ref))
            t_ref = o.t_out_s;
        assert_near(o.t_out_s, t_ref, 1e-12 * t_ref);
    }
    /* deeper: less moment, more hold, a longer roll, a shorter engulfment */
    double pm = INFINITY, ph = 0.0, pt = 0.0, pe = INFINITY;
    for (double e = 0.71e-6; e < 125e-6; e += 4.3e-6) {
        struct ms_tearout_input in = hand_case(e);
        in.theta = 2.0;
        struct ms_tearout_result o = decide(&in);
        assert_true(o.flow_moment_N_m < pm);
        assert_true(o.hold_N_m_s > ph);
        assert_true(o.t_out_s > pt);
        assert_true(o.t_emb_s < pe);
        pm = o.flow_moment_N_m;
        ph = o.hold_N_m_s;
        pt = o.t_out_s;
        pe = o.t_emb_s;
    }
}

/* The roll of a touching bead over T, cut into steps of dt, by the
 * balance reading itself (ms_capture_balance, src/dem/capture_balance.c):
 * each step the front embeds it by ds/dt dt, then the rule rolls it back
 * and moves it along the flow; x sums those moves. The depth at the end. */
static double roll_over(struct ms_tearout_input in, double T, double dt, double *x)
{
    struct ms_scene sc = {.tearout_hold_c = in.hold_c, .tearout_melt_c = in.melt_c};
    void *rule;
    assert_int_equal(ms_capture_balance.create(NULL, &sc, &rule), MS_OK);
    double r = in.radius_m, e = 0.0, held = 0.0;
    long n = lround(T / dt);
    *x = 0.0;
    for (long k = 0; k < n; k++) {
        e += in.front_speed_m_s * dt;
        double dx = NAN, height = NAN, tau = NAN;
        struct ms_capture_input ci = {
            .embed_m = e,
            .radius_m = r,
            .frozen_m = 1e-3,
            .frozen_speed_m_s = in.front_speed_m_s,
            .shear_rate_1_s = in.shear_rate_1_s,
            .viscosity_Pa_s = in.melt_viscosity_Pa_s,
            .front_viscosity_Pa_s = in.front_viscosity_Pa_s,
            .theta = in.theta,
            .dt_s = dt,
            .held_m = &held,
            .landing_dx_m = &dx,
            .landing_height_m = &height,
            .roll_time_s = &tau,
        };
        int outcome = ms_capture_balance.captured(rule, &ci);
        assert_true(outcome == MS_CAPTURE_ROLLED || outcome == MS_CAPTURE_TORN);
        assert_near(tau, dt, 1e-12 * dt); /* it touches for the whole step */
        double y = r - height;
        assert_true(y >= 0.0 && y <= e);
        *x += dx;
        e = y;
    }
    ms_capture_balance.free(rule);
    return e;
}

/* What the roll does over a time does not depend on how the time is cut
 * into steps. The hand-computed case's bead at the surface rides at e_1
 * (v_out(e_1) = ds/dt, 0.0424 um) and rolls downstream at Omega(e_1)
 * (r - e_1) = 11.669 mm/s (Omega = G (6.9895 / 7) (1 - x/2)^3 / (1 + g
 * (mu_f / mu - 1)) = 186.83 1/s at x = e_1 / r = 6.8e-4, times 62.458 um),
 * the same for steps from 1 ms (five times the time in which it settles
 * there, 1 / v_out'(e_1) = 0.2 ms; an explicit step swings between e and
 * 0) down to 1 us; and from half a radius deep with the front held still
 * it reaches the surface in the closed form's time. */
static void roll_does_not_depend_on_the_step(void **state)
{
    (void)state;
    struct ms_tearout_input in = hand_case(0.0);
    double r = in.radius_m, e1 = decide(&in).ride_embed_m, T = 0.02;
    in.embed_m = e1;
    double omega1 = ms_dem_tearout_flow_moment_N_m(537.0, 187.3, r, e1) /
                    ms_dem_tearout_hold_N_m_s(&in, e1);
    double x_ride = omega1 * (r - e1) * T;
    assert_near(x_ride, 11.669e-3 * T, 0.001e-3 * T);
    for (double dt = 1e-3; dt > 0.9e-6; dt /= 10) {
        double x, e = roll_over(in, T, dt, &x);
        assert_near(e, e1, 1e-3 * e1);
        assert_near(x, x_ride, 0.01 * x_ride);
    }
    /* torn out from half a radius deep, no front: at e <= 0.01 r after the
     * closed form's time from 0.5 r to 0.01 r, within 1 % */
    in.front_speed_m_s = 0.0;
    in.embed_m = 0.5 * r;
    double t_half = ms_dem_tearout_time_s(&in);
    in.embed_m = 0.01 * r;
    double t_out = t_half - ms_dem_tearout_time_s(&in), dt = t_out / 2000, t = 0.0, e = 0.5 * r;
    while (e > 0.01 * r) {
        in.embed_m = e;
        e = ms_dem_tearout_roll_end_m(&in, dt);
        t += dt;
    }
    assert_near(t, t_out, 0.01 * t_out);
    /* nothing turns it: it stays */
    in.shear_rate_1_s = 0.0;
    in.embed_m = 0.3 * r;
    assert_near(ms_dem_tearout_roll_end_m(&in, 1.0), 0.3 * r, 0);
}

/* The roll's implicit step ends within 2e-6 of its roll e - y (or 1e-11 r)
 * of the largest root of y + tau v_out(y) = e (found here by scanning
 * down from e in steps of e / 2000 to the first sign change, then
 * bisection to 1e-15 r), for
 * depths from 0.001 r to 0.99 r (the roll's range: a bead at theta r is
 * held, theta = 1 in the method) and tau G from 1e-6 to 1 (G the shear
 * rate; the stokes step's tau G is at most its relative_step, 0.2, the
 * method's about 1e-3). */
static void roll_end_is_the_root(void **state)
{
    (void)state;
    struct ms_tearout_input in = hand_case(0.0);
    double r = in.radius_m, worst = 0.0;
    const double depth[] = {0.001, 0.003, 0.01, 0.03, 0.1, 0.2, 0.3, 0.4, 0.5,
                            0.6, 0.7, 0.8, 0.9, 0.95, 0.99};
    for (size_t k = 0; k < sizeof depth / sizeof depth[0]; k++)
        for (double tg = 1e-6; tg < 1.0001; tg *= 1.25) {
            double e = depth[k] * r, tau = tg / in.shear_rate_1_s;
            in.embed_m = e;
            double y = ms_dem_tearout_roll_end_m(&in, tau), hi = e, lo = e;
            /* h(y) = y + tau v_out(y) - e: h(e) >= 0, h(0) = -e < 0 */
            while (lo > 0.0 &&
                   lo + tau * ms_dem_tearout_rollout_speed_m_s(&in, lo) - e >= 0.0) {
                hi = lo;
                lo = fmax(0.0, lo - e / 2000.0);
            }
            while (hi - lo > 1e-15 * r) {
                double mid = 0.5 * (lo + hi);
                if (mid + tau * ms_dem_tearout_rollout_speed_m_s(&in, mid) - e >= 0.0)
                    hi = mid;
                else
                    lo = mid;
            }
            double root = 0.5 * (lo + hi);
            double roll = e - root, err = fabs(y - root);
            worst = fmax(worst, err / fmax(roll, 1e-300));
            if (!(err <= 2e-6 * roll + 1e-11 * r))
                fail_msg("e = %g r, tau G = %g: %.15g r, the root %.15g r", depth[k], tg, y / r,
                         root / r);
        }
    print_message("roll_end_is_the_root: largest error %.3g of the roll\n", worst);
}

static void cross_wlf(void **state)
{
    (void)state;
    const struct ms_cross_wlf *law = &ms_dem_tearout_fixture_wlf;
    /* eta0 = 2.17218e14 exp(-32.463 dT / (51.6 + dT)), dT = T - 263.15 */
    assert_near(ms_dem_tearout_cross_wlf_Pa_s(law, 403.15, 0.0, 0.0), 10846.173971532962, 1e-8);
    assert_near(ms_dem_tearout_cross_wlf_Pa_s(law, 503.15, 0.0, 0.0), 540.9917639423886, 1e-9);
    /* shear thinning: eta0 / (1 + (eta0 gamma / 37623.5)^0.7105) */
    assert_near(ms_dem_tearout_cross_wlf_Pa_s(law, 403.15, 0.0, 187.3), 602.0551471950711, 1e-9);
    assert_near(ms_dem_tearout_cross_wlf_Pa_s(law, 503.15, 0.0, 187.3), 179.03843766209746, 1e-9);
    assert_near(ms_dem_tearout_cross_wlf_Pa_s(law, 503.15, 0.0, NAN), 540.9917639423886, 1e-9);
    /* at or below T* - A2 the law has no flow */
    assert_true(isinf(ms_dem_tearout_cross_wlf_Pa_s(law, 263.15 - 51.6, 0.0, 0.0)));
    assert_true(isinf(ms_dem_tearout_cross_wlf_Pa_s(law, 100.0, 0.0, 0.0)));
}

static void refuses_bad_inputs(void **state)
{
    (void)state;
    struct ms_tearout_input bad[10];
    for (int i = 0; i < 10; i++)
        bad[i] = hand_case(23.7e-6);
    bad[0].radius_m = 0.0;
    bad[1].embed_m = NAN;
    bad[2].theta = 0.0;
    bad[3].theta = 2.01;
    bad[4].front_speed_m_s = -1e-6;
    bad[5].shear_rate_1_s = INFINITY;
    bad[6].melt_viscosity_Pa_s = 0.0;
    bad[7].front_viscosity_Pa_s = NAN;
    bad[8].hold_c = 0.0;
    bad[9].melt_c = -1.0;
    for (int i = 0; i < 10; i++) {
        struct ms_tearout_result o;
        assert_int_equal(ms_dem_tearout_decide(&bad[i], &o), MS_ERR_INPUT);
        assert_true(isnan(o.t_out_s) && isnan(o.critical_embed_m) && isnan(o.landing_dx_m));
        assert_false(o.captured);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(hand_computed_case),
        cmocka_unit_test(time_is_the_integral_of_the_roll),
        cmocka_unit_test(speed_has_one_peak),
        cmocka_unit_test(captured_when_front_viscous_or_fast),
        cmocka_unit_test(limit_engulf),
        cmocka_unit_test(limit_wall),
        cmocka_unit_test(lands_downstream),
        cmocka_unit_test(monotone),
        cmocka_unit_test(roll_does_not_depend_on_the_step),
        cmocka_unit_test(roll_end_is_the_root),
        cmocka_unit_test(cross_wlf),
        cmocka_unit_test(refuses_bad_inputs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
