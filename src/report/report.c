/* moldseg — per-quarter (and finer) filler content of a simulation. */
#include "moldseg/report.h"

#include "moldseg/error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

double ms_report_bin_wt_percent(double vg, double v, double rho_g, double rho_p)
{
    double mg = rho_g * vg, mp = rho_p * (v - vg);
    return 100.0 * mg / (mg + mp);
}

static int fill_bins(const ms_sim *sim, struct ms_bin *bins, unsigned n)
{
    size_t *plan_size = calloc(n, sizeof *plan_size);
    if (!plan_size)
        return ms_error(MS_ERR_NOMEM, "report: out of memory");
    const struct ms_plan *p = ms_sim_plan(sim);
    double len = p->length_m / n, xf = ms_sim_front_x_m(sim);
    for (unsigned b = 0; b < n; b++) {
        memset(&bins[b], 0, sizeof bins[b]);
        bins[b].x_start_m = b * len;
        bins[b].x_end_m = b + 1 == n ? p->length_m : (b + 1) * len;
        bins[b].zeta_to = 1.0;
        /* a short shot fills only part of the path: the content of a bin
         * is of its filled part; a bin the melt has not reached has none */
        double w = bins[b].x_end_m - bins[b].x_start_m;
        bins[b].filled = fmin(1.0, fmax(0.0, (xf - bins[b].x_start_m) / w));
        if (bins[b].filled > 1.0 - 1e-9)
            bins[b].filled = 1.0;
        bins[b].volume_m3 = bins[b].filled * w * p->thickness_m * p->strip_width_m;
    }
    for (size_t i = 0; i < ms_sim_count(sim); i++) {
        struct ms_particle q;
        ms_sim_particle(sim, i, &q);
        if (q.state == MS_P_GATE)
            continue;
        long b = (long)(q.x_m / len);
        if (b < 0)
            b = 0;
        if (b >= (long)n)
            b = (long)n - 1;
        bins[b].particles++;
        bins[b].frozen += q.state == MS_P_FROZEN;
        bins[b].tears += q.tears;
        /* beads of the plan's size are counted, others summed one by one */
        if (q.radius_m == p->radius_m)
            plan_size[b]++;
        else
            bins[b].glass_volume_m3 += ms_sphere_volume_m3(q.radius_m);
    }
    for (unsigned b = 0; b < n; b++) {
        bins[b].glass_volume_m3 += (double)plan_size[b] * p->particle_volume_m3;
        bins[b].wt_percent = bins[b].filled > 0
                                 ? ms_report_bin_wt_percent(bins[b].glass_volume_m3,
                                                            bins[b].volume_m3,
                                                            p->glass_density_kg_m3,
                                                            p->polymer_density_kg_m3)
                                 : NAN;
    }
    free(plan_size);
    return MS_OK;
}

/* Each quarter's through-thickness profile: nt bins of |zeta| = 2 |z| / H,
 * each 1/nt of the quarter's filled volume (|zeta| is uniform over the
 * thickness), the beads by their centre. */
static int fill_thickness(const ms_sim *sim, struct ms_report *r, unsigned nt)
{
    const struct ms_plan *p = ms_sim_plan(sim);
    for (int q = 0; q < MS_QUARTERS; q++) {
        r->thickness[q] = calloc(nt, sizeof *r->thickness[q]);
        if (!r->thickness[q])
            return ms_error(MS_ERR_NOMEM, "report: out of memory");
        for (unsigned k = 0; k < nt; k++) {
            struct ms_bin *b = &r->thickness[q][k];
            b->x_start_m = r->quarters[q].x_start_m;
            b->x_end_m = r->quarters[q].x_end_m;
            b->zeta_from = (double)k / nt;
            b->zeta_to = (double)(k + 1) / nt;
            b->filled = r->quarters[q].filled;
            b->volume_m3 = r->quarters[q].volume_m3 / nt;
        }
    }
    r->nthickness = nt;
    double len = p->length_m / MS_QUARTERS;
    for (size_t i = 0; i < ms_sim_count(sim); i++) {
        struct ms_particle b;
        ms_sim_particle(sim, i, &b);
        if (b.state == MS_P_GATE)
            continue;
        long q = (long)(b.x_m / len), k = (long)(2.0 * fabs(b.z_m) / p->thickness_m * nt);
        q = q < 0 ? 0 : q >= MS_QUARTERS ? MS_QUARTERS - 1 : q;
        k = k < 0 ? 0 : k >= (long)nt ? (long)nt - 1 : k;
        struct ms_bin *t = &r->thickness[q][k];
        t->particles++;
        t->frozen += b.state == MS_P_FROZEN;
        t->tears += b.tears;
        t->glass_volume_m3 += ms_sphere_volume_m3(b.radius_m);
    }
    for (int q = 0; q < MS_QUARTERS; q++)
        for (unsigned k = 0; k < nt; k++) {
            struct ms_bin *t = &r->thickness[q][k];
            t->wt_percent = t->filled > 0 ? ms_report_bin_wt_percent(t->glass_volume_m3,
                                                                     t->volume_m3,
                                                                     p->glass_density_kg_m3,
                                                                     p->polymer_density_kg_m3)
                                          : NAN;
        }
    return MS_OK;
}

/* The size classes of a size distribution: the inserted share of each by
 * the basis, its content per quarter, and each quarter's mean diameter. */
static void fill_classes(const ms_sim *sim, struct ms_report *r)
{
    const struct ms_plan *p = ms_sim_plan(sim);
    size_t nc = p->n_classes;
    r->nclasses = nc;
    r->psd_basis = p->psd_basis;
    if (!nc)
        return;
    double have[MS_SCENE_MAX_CLASSES] = {0}, total = 0.0;
    double glass[MS_SCENE_MAX_CLASSES][MS_QUARTERS] = {{0}};
    double dsum[MS_QUARTERS] = {0}, len = p->length_m / MS_QUARTERS;
    size_t nq[MS_QUARTERS] = {0};
    for (size_t i = 0; i < ms_sim_count(sim); i++) {
        struct ms_particle b;
        ms_sim_particle(sim, i, &b);
        size_t c = ms_plan_class_of(p, 2.0 * b.radius_m);
        double v = ms_sphere_volume_m3(b.radius_m), w = p->psd_basis == MS_PSD_MASS ? v : 1.0;
        total += w;
        if (c < nc) {
            have[c] += w;
            r->classes[c].inserted++;
        }
        if (b.state == MS_P_GATE)
            continue;
        long q = (long)(b.x_m / len);
        q = q < 0 ? 0 : q >= MS_QUARTERS ? MS_QUARTERS - 1 : q;
        if (c < nc)
            glass[c][q] += v;
        dsum[q] += 2.0 * b.radius_m;
        nq[q]++;
    }
    for (size_t c = 0; c < nc; c++) {
        struct ms_class_report *k = &r->classes[c];
        k->from_um = p->classes[c].from_m * 1e6;
        k->to_um = p->classes[c].to_m * 1e6;
        k->target_percent = 100.0 * p->classes[c].share;
        k->realized_percent = total > 0 ? 100.0 * have[c] / total : NAN;
        for (int q = 0; q < MS_QUARTERS; q++) {
            const struct ms_bin *b = &r->quarters[q];
            /* the quarter's wt% formula with this class's glass on top */
            double mg = p->glass_density_kg_m3 * b->glass_volume_m3;
            double mp = p->polymer_density_kg_m3 * (b->volume_m3 - b->glass_volume_m3);
            k->quarters_wt_percent[q] =
                b->filled > 0 ? 100.0 * p->glass_density_kg_m3 * glass[c][q] / (mg + mp) : NAN;
        }
    }
    for (int q = 0; q < MS_QUARTERS; q++)
        r->mean_diameter_um[q] = nq[q] ? 1e6 * dsum[q] / (double)nq[q] : NAN;
}

int ms_report_compute(const ms_sim *sim, struct ms_report *r)
{
    memset(r, 0, sizeof *r);
    const struct ms_scene *s = ms_sim_scene(sim);
    int rc = ms_sim_counts(sim, &r->counts);
    if (rc)
        return rc;
    if ((rc = fill_bins(sim, r->quarters, MS_QUARTERS)))
        return rc;
    if (s->bins != MS_QUARTERS) {
        r->profile = calloc(s->bins, sizeof *r->profile);
        if (!r->profile)
            return ms_error(MS_ERR_NOMEM, "report: out of memory");
        r->nprofile = s->bins;
        if ((rc = fill_bins(sim, r->profile, s->bins)))
            return rc;
    }
    if ((rc = fill_thickness(sim, r, s->thickness_bins)) || (rc = ms_sim_skin(sim, &r->skin))) {
        ms_report_clear(r);
        return rc;
    }
    fill_classes(sim, r);
    r->end_minus_begin_wt_percent = r->quarters[3].wt_percent - r->quarters[0].wt_percent;
    r->nominal_wt_percent = 100.0 * s->weight_fraction;
    r->seeds = 1;
    r->plan = *ms_sim_plan(sim);
    r->seed = s->seed;
    r->time_s = ms_sim_time_s(sim);
    strcpy(r->name, s->name);
    strcpy(r->mixture, s->mixture);
    r->injection_rate_cm3_s = s->injection_rate_m3_s * 1e6;
    strcpy(r->interpolation, s->interp == MS_INTERP_HOLD ? "hold" : "linear");
    snprintf(r->scheme, sizeof r->scheme, "%s", s->scheme);
    snprintf(r->capture, sizeof r->capture, "%s", s->capture);
    return MS_OK;
}

void ms_report_clear(struct ms_report *r)
{
    if (!r)
        return;
    free(r->profile);
    r->profile = NULL;
    r->nprofile = 0;
    for (int q = 0; q < MS_QUARTERS; q++) {
        free(r->thickness[q]);
        r->thickness[q] = NULL;
    }
    r->nthickness = 0;
}

int ms_report_compare(struct ms_report *r, const struct ms_burnoff_group *g)
{
    double sim[MS_QUARTERS], se[MS_QUARTERS];
    for (int q = 0; q < MS_QUARTERS; q++) {
        sim[q] = r->quarters[q].wt_percent; /* NAN (not filled): left out */
        se[q] = r->quarters[q].wt_se_percent;
    }
    int rc = ms_compare_quarters(sim, se, g, &r->comparison);
    r->has_comparison = rc == MS_OK;
    return rc;
}
