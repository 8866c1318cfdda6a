/* moldseg — reports of the same case with different seeds combined
 * (report.h): per bin and for end - begin the mean and standard error over
 * seeds; counts summed. */
#include "moldseg/report.h"

#include "common/stats.h"
#include "moldseg/error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Mean and standard error of v[0..n) (SE 0 for one value). */
static void mean_se(const double *v, size_t n, double *mean, double *se)
{
    double ss;
    *mean = ms_mean_ss(v, n, &ss);
    *se = n > 1 ? sqrt(ss / (double)(n - 1) / (double)n) : 0.0;
}

/* Bin b of the runs' bins: quarters (kind -1), the profile (kind -2) or
 * quarter kind's thickness profile. */
static const struct ms_bin *bin_of(const struct ms_report *r, int kind, unsigned b)
{
    return kind == -1 ? &r->quarters[b] : kind == -2 ? &r->profile[b] : &r->thickness[kind][b];
}

static void combine_bins(struct ms_bin *out, const struct ms_report *runs, size_t n, int kind,
                         unsigned b, double *work)
{
    size_t particles = 0, frozen = 0, tears = 0;
    for (size_t k = 0; k < n; k++) {
        const struct ms_bin *bk = bin_of(&runs[k], kind, b);
        work[k] = bk->wt_percent;
        particles += bk->particles;
        frozen += bk->frozen;
        tears += bk->tears;
    }
    mean_se(work, n, &out->wt_percent, &out->wt_se_percent);
    if (!isfinite(out->wt_percent))
        out->wt_se_percent = NAN; /* not filled */
    out->particles = particles;
    out->frozen = frozen;
    out->tears = tears;
}

int ms_report_combine(const struct ms_report *runs, size_t n, struct ms_report *out)
{
    memset(out, 0, sizeof *out);
    if (n == 0)
        return ms_error(MS_ERR_INPUT, "report: no seeds to combine");
    *out = runs[0];
    out->profile = NULL;
    out->nprofile = 0;
    out->nthickness = 0;
    for (int q = 0; q < MS_QUARTERS; q++)
        out->thickness[q] = NULL;
    out->seeds = n;
    double *work = malloc(n * sizeof *work);
    if (!work)
        return ms_error(MS_ERR_NOMEM, "report: out of memory");
    for (int q = 0; q < MS_QUARTERS && runs[0].nthickness; q++) {
        out->thickness[q] = malloc(runs[0].nthickness * sizeof *out->thickness[q]);
        if (!out->thickness[q]) {
            free(work);
            ms_report_clear(out);
            return ms_error(MS_ERR_NOMEM, "report: out of memory");
        }
        for (unsigned b = 0; b < runs[0].nthickness; b++) {
            out->thickness[q][b] = runs[0].thickness[q][b];
            combine_bins(&out->thickness[q][b], runs, n, q, b, work);
        }
    }
    out->nthickness = runs[0].nthickness;
    /* the skin: counts and expectations summed over the seeds */
    memset(&out->skin, 0, sizeof out->skin);
    for (size_t k = 0; k < n; k++) {
        out->skin.inside += runs[k].skin.inside;
        out->skin.at_surface += runs[k].skin.at_surface;
        out->skin.expected_inside += runs[k].skin.expected_inside;
        out->skin.expected_at_surface += runs[k].skin.expected_at_surface;
        out->skin.tears += runs[k].skin.tears;
    }
    if (runs[0].nprofile) {
        out->profile = calloc(runs[0].nprofile, sizeof *out->profile);
        if (!out->profile) {
            free(work);
            ms_report_clear(out);
            return ms_error(MS_ERR_NOMEM, "report: out of memory");
        }
        out->nprofile = runs[0].nprofile;
    }
    for (unsigned b = 0; b < MS_QUARTERS; b++)
        combine_bins(&out->quarters[b], runs, n, -1, b, work);
    for (unsigned b = 0; b < out->nprofile; b++) {
        out->profile[b] = runs[0].profile[b];
        combine_bins(&out->profile[b], runs, n, -2, b, work);
    }
    /* size classes: means over seeds, beads summed */
    for (size_t c = 0; c < out->nclasses; c++) {
        struct ms_class_report *o = &out->classes[c];
        double se;
        o->inserted = 0;
        for (size_t k = 0; k < n; k++) {
            work[k] = runs[k].classes[c].realized_percent;
            o->inserted += runs[k].classes[c].inserted;
        }
        mean_se(work, n, &o->realized_percent, &se);
        for (int q = 0; q < MS_QUARTERS; q++) {
            for (size_t k = 0; k < n; k++)
                work[k] = runs[k].classes[c].quarters_wt_percent[q];
            mean_se(work, n, &o->quarters_wt_percent[q], &se);
        }
    }
    for (int q = 0; q < MS_QUARTERS && out->nclasses; q++) {
        double se;
        for (size_t k = 0; k < n; k++)
            work[k] = runs[k].mean_diameter_um[q];
        mean_se(work, n, &out->mean_diameter_um[q], &se);
    }
    for (size_t k = 0; k < n; k++)
        work[k] = runs[k].end_minus_begin_wt_percent;
    mean_se(work, n, &out->end_minus_begin_wt_percent, &out->end_minus_begin_se_percent);
    /* counts: summed over seeds, but the largest overlap is the largest */
    memset(&out->counts, 0, sizeof out->counts);
    for (size_t k = 0; k < n; k++) {
        const struct ms_sim_counts *c = &runs[k].counts;
        out->counts.inserted += c->inserted;
        out->counts.frozen += c->frozen;
        out->counts.in_melt += c->in_melt;
        out->counts.in_gate += c->in_gate;
        out->counts.fountain_moves += c->fountain_moves;
        out->counts.gate_exits += c->gate_exits;
        out->counts.deferred += c->deferred;
        out->counts.deferred_moves += c->deferred_moves;
        out->counts.exits_off_layer += c->exits_off_layer;
        out->counts.steps = c->steps;
        out->counts.pair_rebuilds += c->pair_rebuilds;
        out->counts.contacts_per_particle += c->contacts_per_particle / (double)n;
        if (k == 0 || c->max_overlap_ratio > out->counts.max_overlap_ratio) {
            out->counts.max_overlap_t_s = c->max_overlap_t_s;
            out->counts.max_overlap_x_m = c->max_overlap_x_m;
        }
        out->counts.max_overlap_ratio = fmax(out->counts.max_overlap_ratio, c->max_overlap_ratio);
        out->counts.overlap_caps += c->overlap_caps;
        out->counts.max_wall_overlap_ratio =
            fmax(out->counts.max_wall_overlap_ratio, c->max_wall_overlap_ratio);
        out->counts.bead_steps += c->bead_steps;
        out->counts.captured_skipped += c->captured_skipped;
        out->counts.sweeps += c->sweeps;
        out->counts.gate_substeps += c->gate_substeps;
        out->counts.euler_steps += c->euler_steps;
        out->counts.surface_skipped += c->surface_skipped;
        out->counts.surface_misses += c->surface_misses;
        for (int s = 0; s < MS_SIM_STAGES; s++)
            out->counts.stage_s[s] += c->stage_s[s];
    }
    free(work);
    return MS_OK;
}
