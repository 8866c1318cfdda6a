/* Tests of the thermal filling model behind the fixture exports
 * (tools/fillmodel): its limits, balances, grid convergence and trends. */
#include "testutil.h"

#include "fillmodel/fillmodel.h"

/* Isothermal limit: the power-law profile between parallel plates. A huge
 * zero-shear viscosity puts the Cross model on its power-law branch. */
static void isothermal_power_law(void **state)
{
    (void)state;
    struct fm_params p;
    fm_params_default(&p, 20e-6);
    p.D1 = 1e30;
    p.nz = 400;
    double T[401], u[401], gd[401];
    for (size_t j = 0; j <= p.nz; j++)
        T[j] = p.T_melt;
    double q = p.Q / p.W, h = 0.5 * p.H, n = p.n;
    double G = fm_column_flow(&p, T, q, 0, u, gd);
    assert_true(G > 0);
    double uc = q * (2 * n + 1) / (2 * h * (n + 1));
    double worst = 0;
    for (size_t j = 0; j <= p.nz; j++) {
        double z = h * (double)j / (double)p.nz;
        double exact = uc * (1.0 - pow(z / h, 1.0 + 1.0 / n));
        worst = fmax(worst, fabs(u[j] - exact) / uc);
    }
    if (!(worst < 1e-3))
        fail_msg("power-law profile off by %g (relative to the centre-line speed)", worst);
}

/* The Cross model inverted: eta(gammadot) gammadot = tau. */
static void cross_wlf_inverse(void **state)
{
    (void)state;
    struct fm_params p;
    fm_params_default(&p, 20e-6);
    double eta0 = fm_eta0(&p, 503.15);
    /* eta0 at 230 C from the WLF form */
    assert_near(eta0, 2.17218e14 * exp(-32.463 * 240.0 / (51.6 + 240.0)), 1e-9 * eta0);
    for (double tau = 1.0; tau < 1e7; tau *= 3.7) {
        double gd = fm_shear_rate(&p, eta0, tau);
        double eta = eta0 / (1.0 + pow(eta0 * gd / p.tau_star, 1.0 - p.n));
        assert_near(eta * gd, tau, 1e-10 * tau);
    }
    assert_near(fm_shear_rate(&p, eta0, 0.0), 0.0, 0);
}

/* No-flow limit: the frozen layer grows like the conduction (Neumann)
 * solution s = 2 xi sqrt(alpha t), erf(xi) = (T_nf - T_w)/(T_m - T_w). */
static void neumann_limit(void **state)
{
    (void)state;
    struct fm_params p;
    fm_params_default(&p, 20e-6);
    p.nz = 400;
    double T[401], work[802];
    for (size_t j = 0; j <= p.nz; j++)
        T[j] = p.T_melt;
    T[p.nz] = p.T_wall;
    double alpha = p.k / (p.rho * p.cp), xi = fm_neumann_xi(&p);
    assert_near(erf(xi), 0.5, 1e-12);
    double t = 0.0, dt = 1e-4;
    for (int check = 1; check <= 3; check++) {
        double until = 0.1 * check;
        while (t < until - 1e-12) {
            fm_column_conduct(&p, T, NULL, dt, work);
            t += dt;
        }
        double s = fm_column_frozen(&p, T), exact = 2.0 * xi * sqrt(alpha * t);
        if (fabs(s - exact) > 0.03 * exact)
            fail_msg("t = %g s: frozen %g m, Neumann %g m", t, s, exact);
    }
}

static struct fm_result run(double Q, size_t nx, size_t nz, double dt)
{
    struct fm_params p;
    fm_params_default(&p, Q);
    p.nx = nx;
    p.nz = nz;
    p.dt_max = dt;
    struct fm_result r;
    char err[256];
    if (fm_run(&p, &r, err, sizeof err))
        fail_msg("fm_run: %s", err);
    return r;
}

/* The velocity integral equals Q/W at every station and frame. */
static void flow_balance(void **state)
{
    (void)state;
    struct fm_result r = run(20e-6, 81, 20, 0);
    double q = 20e-6 / 80e-3;
    size_t checked = 0;
    for (size_t k = 0; k < r.nframes; k++) {
        for (size_t i = 0; i < r.frames[k].filled; i++) {
            double got = r.frames[k].q[i];
            if (fabs(got - q) > 0.005 * q)
                fail_msg("frame %zu station %zu: q = %g, Q/W = %g", k, i, got, q);
            checked++;
        }
    }
    assert_true(checked > 1000);
    assert_int_equal(r.nframes, 26);
    assert_near(r.frames[25].t, r.t_fill, 1e-12);
    assert_int_equal(r.frames[25].filled, 81);
    fm_result_free(&r);
}

static double mean_frozen(const struct fm_result *r)
{
    const struct fm_frame *f = &r->frames[r->nframes - 1];
    double s = 0;
    for (size_t i = 0; i < r->nx; i++)
        s += f->frozen[i];
    return s / (double)r->nx;
}

/* Halving dx, dz and dt changes the end-of-fill frozen layer by < 2 %. */
static void grid_convergence(void **state)
{
    (void)state;
    double t_fill = 80e-3 * 80e-3 * 2e-3 / 20e-6;
    struct fm_result a = run(20e-6, 81, 20, t_fill / 1000), b = run(20e-6, 161, 40, t_fill / 2000);
    double ma = mean_frozen(&a), mb = mean_frozen(&b);
    if (fabs(ma - mb) > 0.02 * mb)
        fail_msg("mean frozen fraction %g (coarse) vs %g (fine)", ma, mb);
    /* station by station within 5 %, between the gate station (the inlet
     * boundary layer starts there: it is resolved only as well as dx) and
     * the last 4 mm (layers younger than a few steps: resolved only as well
     * as dz) — see docs/fillmodel.md */
    for (size_t i = 4; i + 4 < a.nx; i++) {
        double fa = a.frames[25].frozen[i], fb = b.frames[25].frozen[2 * i];
        if (fabs(fa - fb) > 0.05 * fb)
            fail_msg("x = %g mm: frozen fraction %g vs %g", a.x[i] * 1e3, fa, fb);
    }
    fm_result_free(&a);
    fm_result_free(&b);
}

/* Thinner frozen layer at higher rates; not thickest at the gate. */
static void rate_trends(void **state)
{
    (void)state;
    struct fm_result r5 = run(5e-6, 81, 20, 0), r20 = run(20e-6, 81, 20, 0),
                     r80 = run(80e-6, 81, 20, 0);
    double m5 = mean_frozen(&r5), m20 = mean_frozen(&r20), m80 = mean_frozen(&r80);
    assert_true(m80 < m20);
    assert_true(m20 < m5);
    const struct fm_result *all[] = {&r5, &r20, &r80};
    for (int c = 0; c < 3; c++) {
        const struct fm_frame *f = &all[c]->frames[all[c]->nframes - 1];
        double top = 0;
        for (size_t i = 0; i < all[c]->nx; i++)
            top = fmax(top, f->frozen[i]);
        assert_true(f->frozen[0] < top);
    }
    fm_result_free(&r5);
    fm_result_free(&r20);
    fm_result_free(&r80);
}

static void short_shot_and_bad_parameters(void **state)
{
    (void)state;
    struct fm_params p;
    fm_params_default(&p, 0.05e-6); /* a trickle: freezes through */
    struct fm_result r;
    char err[256];
    assert_int_equal(fm_run(&p, &r, err, sizeof err), -1);
    assert_true(tu_contains(err, "short shot"));
    fm_params_default(&p, 20e-6);
    p.nz = 1;
    assert_int_equal(fm_run(&p, &r, err, sizeof err), -1);
    assert_true(tu_contains(err, "bad parameters"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(isothermal_power_law),
        cmocka_unit_test(cross_wlf_inverse),
        cmocka_unit_test(neumann_limit),
        cmocka_unit_test(flow_balance),
        cmocka_unit_test(grid_convergence),
        cmocka_unit_test(rate_trends),
        cmocka_unit_test(short_shot_and_bad_parameters),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
