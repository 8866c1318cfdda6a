/* fillmodel — 2.5-D thermal filling model (see fillmodel.h). */
#include "fillmodel.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void fm_params_default(struct fm_params *p, double Q)
{
    memset(p, 0, sizeof *p);
    p->L = 80e-3;
    p->W = 80e-3;
    p->H = 2e-3;
    p->Q = Q;
    p->T_melt = 230.0 + 273.15;
    p->T_wall = 30.0 + 273.15;
    p->T_noflow = 130.0 + 273.15;
    /* representative PP (issue 4): k, cp, and the Tait melt density at
     * 230 C and 0.1 MPa */
    p->k = 0.17;
    p->cp = 2700.0;
    p->rho = 738.0;
    /* Cross-WLF of a public Moldflow-measured PP grade */
    p->n = 0.2895;
    p->tau_star = 37623.5;
    p->D1 = 2.17218e14;
    p->D2 = 263.15;
    p->D3 = 0.0;
    p->A1 = 32.463;
    p->A2 = 51.6;
    p->nx = 81;
    p->nz = 20;
    p->frames = 25;
    p->viscous_heating = 1;
}

double fm_eta0(const struct fm_params *p, double T)
{
    double dT = T - p->D2; /* T* = D2 + D3 p, pressure dependence D3 = 0 here */
    return p->D1 * exp(-p->A1 * dT / (p->A2 + dT));
}

/* Cross model: eta gammadot = tau with eta = eta0 / (1 + (eta0 gd / tau*)^(1-n)).
 * In s = eta0 gd / tau*, t = tau / tau*: s / (1 + s^(1-n)) = t, monotone in
 * ln s (slope between n and 1): Newton on ln s. */
double fm_shear_rate(const struct fm_params *p, double eta0, double tau)
{
    if (!(tau > 0))
        return 0.0;
    double n = p->n, lt = log(tau / p->tau_star);
    double u = lt < 0 ? lt : lt / n;
    for (int it = 0; it < 100; it++) {
        double a = (1.0 - n) * u;
        double l1 = a > 40 ? a : log1p(exp(a));
        double sig = a > 40 ? 1.0 : exp(a) / (1.0 + exp(a));
        double phi = u - l1 - lt;
        double du = phi / (1.0 - (1.0 - n) * sig);
        u -= du;
        if (fabs(du) < 1e-14 * (1.0 + fabs(u)))
            break;
    }
    return exp(u) * p->tau_star / eta0;
}

/* Half-thickness flow (m^2/s) for a given G; fills u and gdot. */
static double column_q_half(const struct fm_params *p, const double *T, double G, double *u,
                            double *gdot)
{
    size_t nz = p->nz;
    double dz = 0.5 * p->H / (double)nz;
    for (size_t j = 0; j <= nz; j++) {
        if (T[j] < p->T_noflow)
            gdot[j] = 0.0;
        else
            gdot[j] = fm_shear_rate(p, fm_eta0(p, T[j]), G * (double)j * dz);
    }
    u[nz] = 0.0;
    for (size_t j = nz; j-- > 0;)
        u[j] = u[j + 1] + 0.5 * (gdot[j] + gdot[j + 1]) * dz;
    double q = 0.0;
    for (size_t j = 0; j < nz; j++)
        q += 0.5 * (u[j] + u[j + 1]) * dz;
    return q;
}

double fm_column_flow(const struct fm_params *p, const double *T, double q, double G, double *u,
                      double *gdot)
{
    double target = 0.5 * q;
    if (T[0] < p->T_noflow || T[1] < p->T_noflow)
        return -1.0;
    if (!(G > 0))
        G = 1e6;
    /* secant on ln q(ln G); q grows like G^(1/n) for a power-law fluid */
    double lg0 = log(G), lq0 = log(column_q_half(p, T, G, u, gdot));
    double lt = log(target);
    double lg1 = lg0 + p->n * (lt - lq0);
    for (int it = 0; it < 200; it++) {
        double q1 = column_q_half(p, T, exp(lg1), u, gdot);
        if (!(q1 > 0))
            return -1.0;
        double lq1 = log(q1);
        if (fabs(lq1 - lt) < 1e-12)
            return exp(lg1);
        double slope = (lq1 - lq0) / (lg1 - lg0);
        if (!(slope > 0.5) || !isfinite(slope))
            slope = 1.0 / p->n;
        lg0 = lg1;
        lq0 = lq1;
        lg1 += (lt - lq1) / slope;
    }
    return -1.0;
}

void fm_column_conduct(const struct fm_params *p, double *T, const double *S, double dt,
                       double *work)
{
    size_t nz = p->nz, m = nz; /* unknowns j = 0..nz-1; T[nz] = T_wall */
    double dz = 0.5 * p->H / (double)nz;
    double alpha = p->k / (p->rho * p->cp);
    double r = alpha * dt / (dz * dz);
    double *c = work, *d = work + m;
    T[nz] = p->T_wall;
    /* Thomas algorithm: row j: a_j T_{j-1} + b T_j + c_j T_{j+1} = d_j */
    for (size_t j = 0; j < m; j++) {
        double rhs = T[j] + (S ? S[j] * dt / (p->rho * p->cp) : 0.0);
        double a = j == 0 ? 0.0 : -r;
        double cc = j == 0 ? -2.0 * r : (j + 1 == m ? 0.0 : -r);
        if (j + 1 == m)
            rhs += r * p->T_wall;
        double b = 1.0 + 2.0 * r;
        if (j == 0) {
            c[j] = cc / b;
            d[j] = rhs / b;
        } else {
            double den = b - a * c[j - 1];
            c[j] = cc / den;
            d[j] = (rhs - a * d[j - 1]) / den;
        }
    }
    for (size_t j = m; j-- > 0;)
        T[j] = d[j] - (j + 1 < m ? c[j] * T[j + 1] : 0.0);
}

double fm_column_frozen(const struct fm_params *p, const double *T)
{
    size_t nz = p->nz;
    double dz = 0.5 * p->H / (double)nz;
    if (T[nz] >= p->T_noflow)
        return 0.0; /* the melt has not touched the wall yet */
    for (size_t j = nz; j-- > 0;) {
        if (T[j] >= p->T_noflow) {
            double a = (T[j] - p->T_noflow) / (T[j] - T[j + 1]);
            double zstar = ((double)j + a) * dz;
            return 0.5 * p->H - zstar;
        }
    }
    return 0.5 * p->H;
}

double fm_neumann_xi(const struct fm_params *p)
{
    double target = (p->T_noflow - p->T_wall) / (p->T_melt - p->T_wall);
    double lo = 0.0, hi = 6.0;
    for (int i = 0; i < 200; i++) {
        double mid = 0.5 * (lo + hi);
        if (erf(mid) < target)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

void fm_result_free(struct fm_result *r)
{
    if (!r)
        return;
    for (size_t k = 0; r->frames && k < r->nframes; k++) {
        free(r->frames[k].u);
        free(r->frames[k].T);
        free(r->frames[k].frozen);
        free(r->frames[k].q);
    }
    free(r->frames);
    free(r->x);
    free(r->zeta);
    free(r->fill_time);
    memset(r, 0, sizeof *r);
}

struct state {
    const struct fm_params *p;
    size_t nx, nz, filled;
    double *T;      /* [nx][nz+1] */
    double *u;      /* [nx][nz+1] */
    double *gd;     /* [nx][nz+1] */
    double *G;      /* [nx] */
    double *Tnew, *work, *S;
    double umax;
};

static int solve_flow(struct state *s, double q, char *err, size_t nerr, double t)
{
    size_t m = s->nz + 1;
    s->umax = 0.0;
    for (size_t i = 0; i < s->filled; i++) {
        double *T = s->T + i * m;
        if (s->p->isothermal)
            for (size_t j = 0; j < m; j++)
                T[j] = s->p->T_melt;
        double G = fm_column_flow(s->p, T, q, s->G[i], s->u + i * m, s->gd + i * m);
        if (G < 0) {
            snprintf(err, nerr,
                     "short shot: station x = %.4g mm is frozen through at t = %.4g s",
                     s->p->L * (double)i / (double)(s->nx - 1) * 1e3, t);
            return -1;
        }
        s->G[i] = G;
        if (s->u[i * m] > s->umax)
            s->umax = s->u[i * m];
    }
    return 0;
}

static int record(struct state *s, struct fm_frame *f, double t, double q)
{
    size_t m = s->nz + 1, nl = 2 * s->nz + 1, nx = s->nx;
    f->t = t;
    f->filled = s->filled;
    f->u = calloc(nx * nl, sizeof *f->u);
    f->T = calloc(nx * nl, sizeof *f->T);
    f->frozen = calloc(nx, sizeof *f->frozen);
    f->q = calloc(nx, sizeof *f->q);
    if (!f->u || !f->T || !f->frozen || !f->q)
        return -1;
    double dz = 0.5 * s->p->H / (double)s->nz;
    for (size_t i = 0; i < s->filled; i++) {
        for (size_t l = 0; l < nl; l++) {
            size_t j = l >= s->nz ? l - s->nz : s->nz - l;
            f->u[i * nl + l] = s->u[i * m + j];
            f->T[i * nl + l] = s->T[i * m + j];
        }
        f->frozen[i] = 2.0 * fm_column_frozen(s->p, s->T + i * m) / s->p->H;
        double qh = 0.0;
        for (size_t j = 0; j < s->nz; j++)
            qh += 0.5 * (s->u[i * m + j] + s->u[i * m + j + 1]) * dz;
        f->q[i] = 2.0 * qh;
    }
    (void)q;
    return 0;
}

int fm_run(const struct fm_params *p, struct fm_result *out, char *err, size_t nerr)
{
    memset(out, 0, sizeof *out);
    if (p->nx < 2 || p->nz < 2 || p->frames < 1 || !(p->Q > 0) || !(p->H > 0) || !(p->L > 0)) {
        snprintf(err, nerr, "bad parameters (nx, nz >= 2, frames >= 1, Q, H, L > 0)");
        return -1;
    }
    size_t nx = p->nx, nz = p->nz, m = nz + 1;
    double q = p->Q / p->W;                    /* per unit width */
    double U = q / p->H;                       /* front speed */
    double t_fill = p->L / U;
    double dx = p->L / (double)(nx - 1);
    struct state s = {.p = p, .nx = nx, .nz = nz};
    s.T = malloc(nx * m * sizeof *s.T);
    s.u = calloc(nx * m, sizeof *s.u);
    s.gd = calloc(nx * m, sizeof *s.gd);
    s.G = calloc(nx, sizeof *s.G);
    s.Tnew = malloc(nx * m * sizeof *s.Tnew);
    s.work = malloc(2 * m * sizeof *s.work);
    s.S = calloc(m, sizeof *s.S);
    out->nx = nx;
    out->nlayers = 2 * nz + 1;
    out->nframes = p->frames + 1;
    out->x = malloc(nx * sizeof *out->x);
    out->zeta = malloc(out->nlayers * sizeof *out->zeta);
    out->fill_time = malloc(nx * sizeof *out->fill_time);
    out->frames = calloc(out->nframes, sizeof *out->frames);
    int rc = 0;
    if (!s.T || !s.u || !s.gd || !s.G || !s.Tnew || !s.work || !s.S || !out->x || !out->zeta ||
        !out->fill_time || !out->frames) {
        snprintf(err, nerr, "out of memory");
        rc = -1;
        goto done;
    }
    for (size_t i = 0; i < nx; i++) {
        out->x[i] = dx * (double)i;
        out->fill_time[i] = out->x[i] / U;
    }
    for (size_t l = 0; l < out->nlayers; l++)
        out->zeta[l] = ((double)l - (double)nz) / (double)nz;
    out->t_fill = t_fill;
    for (size_t c = 0; c < nx * m; c++)
        s.T[c] = p->T_melt;

    double dt_base = p->dt_max > 0 ? p->dt_max : t_fill / 1000.0;
    double t = 0.0;
    size_t next_frame = 0;
    s.filled = 1;
    for (size_t i = 0; i < nx; i++)
        s.G[i] = 0;
    while (1) {
        /* stations the front has reached join at T_melt; the wall takes
         * T_wall from their first conduction step on */
        while (s.filled < nx && out->fill_time[s.filled] <= t * (1 + 1e-12))
            s.filled++;
        if ((rc = solve_flow(&s, q, err, nerr, t)))
            goto done;
        double t_frame = t_fill * (double)next_frame / (double)p->frames;
        if (t >= t_frame * (1 - 1e-12)) {
            if (record(&s, &out->frames[next_frame], t, q)) {
                snprintf(err, nerr, "out of memory");
                rc = -1;
                goto done;
            }
            next_frame++;
            if (next_frame > p->frames)
                break;
            t_frame = t_fill * (double)next_frame / (double)p->frames;
        }
        /* step: CFL of the upwind advection, and land on the next frame */
        double dt = dt_base;
        if (s.umax > 0)
            dt = fmin(dt, 0.9 * dx / s.umax);
        if (t + dt > t_frame)
            dt = t_frame - t;
        if (!p->isothermal) {
            /* advection, upwind (the gate feeds T_melt at x = 0) */
            memcpy(s.Tnew, s.T, nx * m * sizeof *s.T);
            for (size_t i = 0; i < s.filled; i++) {
                for (size_t j = 0; j < nz; j++) {
                    double up = i == 0 ? p->T_melt : s.T[(i - 1) * m + j];
                    double c = s.u[i * m + j] * dt / dx;
                    s.Tnew[i * m + j] = s.T[i * m + j] - c * (s.T[i * m + j] - up);
                }
            }
            memcpy(s.T, s.Tnew, nx * m * sizeof *s.T);
            /* conduction and viscous heating tau gammadot = G z gammadot */
            double dz = 0.5 * p->H / (double)nz;
            for (size_t i = 0; i < s.filled; i++) {
                for (size_t j = 0; j < m; j++)
                    s.S[j] = p->viscous_heating ? s.G[i] * (double)j * dz * s.gd[i * m + j] : 0.0;
                fm_column_conduct(p, s.T + i * m, s.S, dt, s.work);
            }
        }
        t += dt;
        out->steps++;
    }
done:
    free(s.T);
    free(s.u);
    free(s.gd);
    free(s.G);
    free(s.Tnew);
    free(s.work);
    free(s.S);
    if (rc)
        fm_result_free(out);
    return rc;
}
