/* moldseg — a fit's outputs (fit.h): the JSON, the CSV of every
 * evaluation, the printed table, the plot's data. */
#include "moldseg/fit.h"

#include "common/jsonout.h"
#include "moldseg/error.h"
#include "moldseg/output.h"
#include "moldseg/plot.h"

#include <json-c/json.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static json_object *quarters_json(const struct ms_comparison *c, const double *se)
{
    json_object *a = json_object_new_array();
    for (int q = 0; q < MS_QUARTERS; q++) {
        json_object *e = json_object_new_object();
        json_object_object_add(e, "quarter", json_object_new_int(q + 1));
        json_object_object_add(e, "simulated_wt_percent",
                               ms_json_number_or_null(c->have[q] ? c->simulated_percent[q] : NAN));
        if (se)
            json_object_object_add(e, "simulated_se_wt_percent",
                                   ms_json_number_or_null(c->have[q] ? se[q] : NAN));
        json_object_object_add(e, "measured_wt_percent",
                               ms_json_number_or_null(c->have[q] ? c->measured_percent[q] : NAN));
        json_object_object_add(e, "measured_sd_wt_percent",
                               ms_json_number_or_null(c->have[q] ? c->measured_sd_percent[q] : NAN));
        json_object_object_add(e, "measured_samples", json_object_new_int64((int64_t)c->samples[q]));
        json_object_array_add(a, e);
    }
    return a;
}

int ms_fit_write_json(const struct ms_fit_result *r, const struct ms_sweep *s, const char *path)
{
    json_object *root = json_object_new_object();
    json_object_object_add(root, "campaign", json_object_new_string(s->name));
    json_object_object_add(root, "moldseg_version", json_object_new_string(s->version));
    json_object_object_add(root, "first_seed", json_object_new_int64((int64_t)s->first_seed));
    json_object_object_add(root, "seeds", json_object_new_int64((int64_t)s->seeds));
    json_object *ps = json_object_new_array();
    for (size_t i = 0; i < r->nparams; i++) {
        json_object *o = json_object_new_object();
        json_object_object_add(o, "key", json_object_new_string(r->params[i].key));
        json_object_object_add(o, "value", ms_json_number_or_null(r->value[i]));
        json_object_object_add(o, "low", ms_json_number_or_null(r->low[i]));
        json_object_object_add(o, "high", ms_json_number_or_null(r->high[i]));
        json_object_object_add(o, "bound_low", json_object_new_double(r->params[i].lo));
        json_object_object_add(o, "bound_high", json_object_new_double(r->params[i].hi));
        if (r->nparams > 1) {
            json_object *c = json_object_new_array();
            for (size_t j = 0; j < r->nparams; j++)
                json_object_array_add(c, ms_json_number_or_null(r->correlation[i][j]));
            json_object_object_add(o, "correlation", c);
        }
        json_object_array_add(ps, o);
    }
    json_object_object_add(root, "parameters", ps);
    json_object_object_add(root, "identified", json_object_new_boolean(r->identified));
    json_object_object_add(root, "not_identified_because",
                           r->not_identified_because
                               ? json_object_new_string(r->not_identified_because)
                               : NULL);
    json_object_object_add(root, "interval_method", json_object_new_string(r->interval_method));
    json_object_object_add(root, "interval_level", json_object_new_double(0.95));
    json_object_object_add(root, "interval_sigma_wt_percent", ms_json_number_or_null(r->sigma_wt_percent));
    json_object_object_add(root, "interval_sigma_from", json_object_new_string(r->sigma_from));
    json_object_object_add(root, "interval_quantile", ms_json_number_or_null(r->interval_z));
    json_object_object_add(root, "interval_edge_rmse_wt_percent",
                           ms_json_number_or_null(r->rmse_edge_wt_percent));
    json_object_object_add(root, "rmse_wt_percent", ms_json_number_or_null(r->rmse_wt_percent));
    json_object_object_add(root, "rmse_quarters", json_object_new_int64((int64_t)r->quarters));
    if (r->holdout_loo) {
        json_object_object_add(root, "holdout", json_object_new_string(ms_fit_loo_name(r->holdout_loo)));
        json_object_object_add(root, "holdout_refits", json_object_new_int64((int64_t)r->holdout_refits));
        json_object_object_add(root, "held_out_rmse_wt_percent",
                               ms_json_number_or_null(r->held_out_rmse_wt_percent));
        json_object_object_add(root, "held_out_quarters",
                               json_object_new_int64((int64_t)r->held_out_quarters));
    }
    json_object_object_add(root, "evaluations", json_object_new_int64((int64_t)r->nevals));
    json_object_object_add(root, "converged", json_object_new_boolean(r->converged));
    json_object_object_add(root, "stopped", json_object_new_boolean(r->stopped));
    json_object *cases = json_object_new_array();
    for (size_t c = 0; c < r->ncases; c++) {
        const struct ms_fit_case *fc = &r->cases[c];
        json_object *o = json_object_new_object();
        json_object_object_add(o, "case", json_object_new_string(fc->label));
        json_object_object_add(o, "rmse_wt_percent", ms_json_number_or_null(fc->at_fit.rmse_percent));
        json_object_object_add(o, "quarters", quarters_json(&fc->at_fit, fc->simulated_se_percent));
        if (fc->has_loo) {
            json_object *v = json_object_new_array();
            for (size_t i = 0; i < r->nparams; i++)
                json_object_array_add(v, ms_json_number_or_null(fc->loo_value[i]));
            json_object_object_add(o, "held_out_values", v);
            json_object_object_add(o, "held_out_from",
                                   json_object_new_string(fc->loo_refit ? "refit" : "surface"));
            json_object_object_add(o, "held_out_rmse_wt_percent",
                                   ms_json_number_or_null(fc->predicted.rmse_percent));
            json_object_object_add(o, "held_out_quarters", quarters_json(&fc->predicted, NULL));
        }
        json_object_array_add(cases, o);
    }
    json_object_object_add(root, "cases", cases);
    return ms_json_write(root, path);
}

int ms_fit_write_csv(const struct ms_fit_result *r, const char *path)
{
    size_t cap = 256 + (r->nevals + 1) * (160 + 32 * r->nparams + MS_FIT_KEY_MAX * r->nparams);
    size_t used = 0;
    char *buf = malloc(cap);
    if (!buf)
        return ms_error(MS_ERR_NOMEM, "out of memory");
#define PUT(...) (used += (size_t)snprintf(buf + used, used < cap ? cap - used : 0, __VA_ARGS__))
    PUT("evaluation,phase,left_out_case");
    for (size_t i = 0; i < r->nparams; i++)
        PUT(",%s", r->params[i].key);
    PUT(",rmse_wt_percent,quarters,wall_s,cpu_s\n");
    for (size_t k = 0; k < r->nevals; k++) {
        const struct ms_fit_evaluation *e = &r->evals[k];
        PUT("%zu,%s,", e->index, ms_fit_phase_name(e->phase));
        if (e->left_out >= 0)
            PUT("%ld", e->left_out + 1);
        for (size_t i = 0; i < r->nparams; i++)
            PUT(",%.10g", e->x[i]);
        if (isfinite(e->rmse_wt_percent))
            PUT(",%.6f", e->rmse_wt_percent);
        else
            PUT(",");
        PUT(",%zu,%.3f,%.3f\n", e->quarters, e->wall_s, e->cpu_s);
    }
#undef PUT
    int rc = used >= cap ? ms_error(MS_ERR_RUN, "%s: evaluations table too long", path)
                         : ms_output_write("--csv", path, buf, used);
    free(buf);
    return rc;
}

void ms_fit_print(const struct ms_fit_result *r, FILE *out)
{
    fprintf(out, "%-32s %12s %12s %12s   %s\n", "parameter", "value", "low", "high", "bounds");
    for (size_t i = 0; i < r->nparams; i++)
        fprintf(out, "%-32s %12.5g %12.5g %12.5g   %g:%g\n", r->params[i].key, r->value[i],
                r->low[i], r->high[i], r->params[i].lo, r->params[i].hi);
    if (r->identified)
        fprintf(out, "interval (95 %%): %s, identified, at RMSE %.4f wt%% (a quarter's error %.4f "
                     "wt%%, from the %s)\n",
                r->interval_method, r->rmse_edge_wt_percent, r->sigma_wt_percent, r->sigma_from);
    else
        fprintf(out, "interval (95 %%): %s, NOT identified (%s): the bounds, the search's best "
                     "point\n",
                r->interval_method,
                r->not_identified_because ? r->not_identified_because : "no surface");
    if (r->nparams > 1 && r->identified)
        for (size_t i = 0; i < r->nparams; i++)
            for (size_t j = i + 1; j < r->nparams; j++)
                fprintf(out, "correlation %s, %s: %.3f\n", r->params[i].key, r->params[j].key,
                        r->correlation[i][j]);
    fprintf(out, "%-28s %8s", "case", "RMSE");
    for (int q = 1; q <= MS_QUARTERS; q++)
        fprintf(out, "   q%d sim/meas  ", q);
    fprintf(out, "%s\n", r->holdout_loo ? "  held-out RMSE" : "");
    for (size_t c = 0; c < r->ncases; c++) {
        const struct ms_fit_case *fc = &r->cases[c];
        fprintf(out, "%-28s %8.4f", fc->label, fc->at_fit.rmse_percent);
        for (int q = 0; q < MS_QUARTERS; q++)
            if (fc->at_fit.have[q])
                fprintf(out, " %7.3f/%-7.3f", fc->at_fit.simulated_percent[q],
                        fc->at_fit.measured_percent[q]);
            else
                fprintf(out, " %15s", "-");
        if (fc->has_loo)
            fprintf(out, "  %8.4f", fc->predicted.rmse_percent);
        fprintf(out, "\n");
    }
    fprintf(out, "RMSE (Eq. 3) over %zu quarters of %zu cases: %.4f wt%%", r->quarters, r->ncases,
            r->rmse_wt_percent);
    if (r->holdout_loo)
        fprintf(out, "; held out (%s, %zu of %zu cases refitted): %.4f wt%% over %zu quarters",
                ms_fit_loo_name(r->holdout_loo), r->holdout_refits, r->ncases,
                r->held_out_rmse_wt_percent, r->held_out_quarters);
    fprintf(out, "\n%zu evaluations, %.1f s wall, %.1f s CPU%s%s\n", r->nevals, r->wall_s,
            r->cpu_s, r->converged ? "" : "; the search did not meet its tolerance",
            r->stopped ? "; STOPPED: the best point so far" : "");
}

static int cmp_xy(const void *a, const void *b)
{
    const double *x = a, *y = b;
    return (x[0] > y[0]) - (x[0] < y[0]);
}

int ms_fit_plot(const struct ms_fit_result *r, const char *path, const char *title)
{
    /* the curve of parameter i: the full campaign's evaluations with every
     * other parameter at its fitted value */
    struct ms_plot_fit_curve cv[MS_FIT_MAX_PARAMS];
    double *xy[MS_FIT_MAX_PARAMS] = {0};
    double *pts = malloc((r->ncases * MS_QUARTERS + 1) * 3 * sizeof *pts);
    int rc = pts ? MS_OK : ms_error(MS_ERR_NOMEM, "out of memory");
    for (size_t i = 0; !rc && i < r->nparams; i++) {
        xy[i] = malloc((r->nevals + 1) * 2 * sizeof *xy[i]);
        if (!xy[i]) {
            rc = ms_error(MS_ERR_NOMEM, "out of memory");
            break;
        }
        size_t n = 0;
        for (size_t k = 0; k < r->nevals; k++) {
            const struct ms_fit_evaluation *e = &r->evals[k];
            int on = e->left_out < 0 && e->phase != MS_FIT_PREDICT && isfinite(e->rmse_wt_percent);
            for (size_t j = 0; on && j < r->nparams; j++)
                on = j == i || e->x[j] == r->value[j];
            if (on) {
                xy[i][2 * n] = e->x[i];
                xy[i][2 * n + 1] = e->rmse_wt_percent;
                n++;
            }
        }
        qsort(xy[i], n, 2 * sizeof *xy[i], cmp_xy);
        cv[i] = (struct ms_plot_fit_curve){.label = r->params[i].key, .n = n, .xy = xy[i],
                                           .log_x = r->params[i].lo > 0 &&
                                                    r->params[i].hi >= 10 * r->params[i].lo,
                                           .value = r->value[i], .low = r->low[i],
                                           .high = r->high[i], .rmse = r->rmse_wt_percent,
                                           .rmse_edge = r->rmse_edge_wt_percent};
    }
    size_t np = 0;
    for (size_t c = 0; !rc && c < r->ncases; c++)
        for (int q = 0; q < MS_QUARTERS; q++)
            if (r->cases[c].at_fit.have[q]) {
                pts[3 * np] = r->cases[c].at_fit.measured_percent[q];
                pts[3 * np + 1] = r->cases[c].at_fit.simulated_percent[q];
                pts[3 * np + 2] = r->cases[c].at_fit.measured_sd_percent[q];
                np++;
            }
    if (!rc)
        rc = ms_plot_fit(path, title, cv, r->nparams, pts, np);
    for (size_t i = 0; i < r->nparams; i++)
        free(xy[i]);
    free(pts);
    return rc;
}
