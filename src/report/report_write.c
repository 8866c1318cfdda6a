/* moldseg — report outputs: table, JSON (json-c), CSV; result JSON input. */
#include "common/fileio.h"
#include "moldseg/report.h"

#include "moldseg/constants.h"

#include "common/jsonout.h"
#include "moldseg/error.h"
#include "moldseg/output.h"
#include "ms_config.h"

#include <json-c/json.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *basis_name(int basis)
{
    return basis == MS_PSD_NUMBER ? "number" : "mass";
}

static const char *interp_name(enum ms_interp m)
{
    return m == MS_INTERP_HOLD ? "hold" : "linear";
}

void ms_plan_print(const struct ms_plan *p, const struct ms_scene *s, FILE *out)
{
    if (p->n_classes)
        fprintf(out, "beads          d = %.4g .. %.4g um (%zu size class%s by %s), %.4g wt%% "
                     "nominal, phi_v = %.5f, m = %.5g kg (the smallest), mean volume %.5g m3\n",
                p->diameter_m * 1e6, p->diameter_max_m * 1e6, p->n_classes, p->n_classes == 1 ? "" : "es",
                basis_name(p->psd_basis), 100 * s->weight_fraction, p->volume_fraction,
                p->particle_mass_kg, p->mean_particle_volume_m3);
    else
        fprintf(out, "beads          d = %.4g um, %.4g wt%% nominal, phi_v = %.5f, m = %.5g kg\n",
                s->diameter_m * 1e6, 100 * s->weight_fraction, p->volume_fraction,
                p->particle_mass_kg);
    fprintf(out, "flow           v_c = %.5g m/s (%s), export carries %.5g cm3/s", p->characteristic_speed_m_s,
            p->speed_auto ? "largest speed in the export" : "scene", p->flow_rate_m3_s * 1e6);
    if (p->flow_deviation >= 0)
        fprintf(out, " (%.2f %% from the scene's %.5g cm3/s)", 100 * p->flow_deviation,
                s->injection_rate_m3_s * 1e6);
    fprintf(out, "\n");
    fprintf(out, "contacts       k = %.5g N/m (%s), dt = %.5g s (%s, scheme %s), largest shear "
                 "rate %.5g 1/s (cavity %.5g, gate %.5g)",
            p->stiffness_N_m, p->stiffness_auto ? "k = m (v_c/(0.05 d))^2" : "scene",
            p->time_step_s, p->time_step_rule ? p->time_step_rule : "?", s->scheme,
            p->max_shear_rate_1_s, p->cavity_shear_rate_1_s, p->gate_shear_rate_1_s);
    if (p->gate_substeps > 1)
        fprintf(out, ", gate beads in %u substeps", p->gate_substeps);
    fprintf(out, "\n");
    fprintf(out, "step           neighbours move %.4g d past each other a step at the cavity's "
                 "largest shear rate, a bead meets %.4g new ones ((8/pi) phi_v dt gamma_max), "
                 "%.4g while it touches another ((8/pi) phi_v^2 dt gamma_max)\n",
            p->step_relative_motion, p->step_collisions, p->step_meetings);
    fprintf(out, "capture        shear rate %s, viscosity %s\n",
            p->shear_rate_exported ? "exported" : "derived from the velocity profile",
            p->viscosity_exported ? "exported" : "not exported");
    fprintf(out, "run            t = %.5g .. %.5g s, %lu steps, %s interpolation, seed %lu\n",
            p->start_time_s, p->end_time_s, p->steps, interp_name(s->interp), s->seed);
    fprintf(out, "strip          w_s = %.4g mm, expected beads %.0f\n", p->strip_width_m * 1e3,
            p->expected_particles);
}

void ms_comparison_print(const struct ms_comparison *c, FILE *out)
{
    fprintf(out, "quarter  simulated wt%%  measured wt%%  sd     n\n");
    for (int q = 0; q < MS_QUARTERS; q++) {
        char simulated[32];
        if (isfinite(c->simulated_percent[q]))
            snprintf(simulated, sizeof simulated, "%13.3f", c->simulated_percent[q]);
        else
            snprintf(simulated, sizeof simulated, "%13s", "not filled");
        if (c->have[q] && c->samples[q] > 1)
            fprintf(out, "%7d  %s  %12.3f  %5.3f  %zu\n", q + 1, simulated, c->measured_percent[q],
                    c->measured_sd_percent[q], c->samples[q]);
        else if (c->have[q]) /* one specimen: no standard deviation */
            fprintf(out, "%7d  %s  %12.3f  %5s  %zu\n", q + 1, simulated, c->measured_percent[q],
                    "-", c->samples[q]);
        else
            fprintf(out, "%7d  %s  %12s\n", q + 1, simulated, "-");
    }
    fprintf(out, "RMSE (Eq. 3) over %zu quarters (", c->n_compared);
    int first = 1;
    for (int q = 0; q < MS_QUARTERS; q++)
        if (c->have[q] && isfinite(c->simulated_percent[q])) {
            fprintf(out, "%s%d", first ? "" : ", ", q + 1);
            first = 0;
        }
    for (int q = 0; q < MS_QUARTERS; q++)
        if (c->have[q] && !isfinite(c->simulated_percent[q]))
            fprintf(out, "; %d not filled", q + 1);
    fprintf(out, "): %.4f +- %.4f wt%%\n", c->rmse_percent, c->rmse_se_percent);
}

/* How far the melt reached, from the quarters' filled shares (m from x = 0). */
static double front_reach_m(const struct ms_report *r)
{
    double x = 0.0;
    for (int q = 0; q < MS_QUARTERS; q++)
        x += r->quarters[q].filled * (r->quarters[q].x_end_m - r->quarters[q].x_start_m);
    return x;
}


/* A size distribution's classes: shares asked and inserted, content per
 * quarter, and each quarter's mean diameter. Nothing for one size. */
static void print_classes(const struct ms_report *r, FILE *out)
{
    if (!r->nclasses)
        return;
    fprintf(out, "size class (um)   target %%  inserted %% (by %s)  wt%% in quarter 1 .. 4\n",
            basis_name(r->psd_basis));
    for (size_t c = 0; c < r->nclasses; c++) {
        const struct ms_class_report *k = &r->classes[c];
        char range[48];
        snprintf(range, sizeof range, "%g - %g", k->from_um, k->to_um);
        fprintf(out, "%-15s  %8.2f  %10.2f          ", range, k->target_percent,
                k->realized_percent);
        for (int q = 0; q < MS_QUARTERS; q++)
            if (isfinite(k->quarters_wt_percent[q]))
                fprintf(out, " %7.3f", k->quarters_wt_percent[q]);
            else
                fprintf(out, " %7s", "-");
        fputc('\n', out);
    }
    fprintf(out, "mean diameter (um, by number) in quarter 1 .. 4:");
    for (int q = 0; q < MS_QUARTERS; q++)
        if (isfinite(r->mean_diameter_um[q]))
            fprintf(out, " %.2f", r->mean_diameter_um[q]);
        else
            fprintf(out, " -");
    fputc('\n', out);
}

/* The JSON of the size classes (only with a size distribution). */
static void classes_json(json_object *root, const struct ms_report *r)
{
    if (!r->nclasses)
        return;
    json_object_object_add(root, "psd_basis", json_object_new_string(basis_name(r->psd_basis)));
    json_object *a = json_object_new_array();
    for (size_t c = 0; c < r->nclasses; c++) {
        const struct ms_class_report *k = &r->classes[c];
        json_object *o = json_object_new_object(), *qs = json_object_new_array();
        json_object_object_add(o, "from_um", json_object_new_double(k->from_um));
        json_object_object_add(o, "to_um", json_object_new_double(k->to_um));
        json_object_object_add(o, "target_percent", json_object_new_double(k->target_percent));
        json_object_object_add(o, "realized_percent", ms_json_number_or_null(k->realized_percent));
        json_object_object_add(o, "inserted", json_object_new_int64((int64_t)k->inserted));
        for (int q = 0; q < MS_QUARTERS; q++)
            json_object_array_add(qs, ms_json_number_or_null(k->quarters_wt_percent[q]));
        json_object_object_add(o, "quarters_wt_percent", qs);
        json_object_array_add(a, o);
    }
    json_object_object_add(root, "size_classes", a);
    json_object *md = json_object_new_array();
    for (int q = 0; q < MS_QUARTERS; q++)
        json_object_array_add(md, ms_json_number_or_null(r->mean_diameter_um[q]));
    json_object_object_add(root, "mean_diameter_um", md);
}

/* The CSV's table of the size classes, after a blank line. */
static void classes_csv(FILE *fp, const struct ms_report *r)
{
    if (!r->nclasses)
        return;
    fprintf(fp, "\nfrom_um,to_um,target_percent,realized_percent,q1_wt_percent,q2_wt_percent,"
                "q3_wt_percent,q4_wt_percent\n");
    for (size_t c = 0; c < r->nclasses; c++) {
        const struct ms_class_report *k = &r->classes[c];
        fprintf(fp, "%.6g,%.6g,%.6f,%.6f", k->from_um, k->to_um, k->target_percent,
                k->realized_percent);
        for (int q = 0; q < MS_QUARTERS; q++) {
            fputc(',', fp);
            if (isfinite(k->quarters_wt_percent[q]))
                fprintf(fp, "%.6f", k->quarters_wt_percent[q]);
        }
        fputc('\n', fp);
    }
    fprintf(fp, "\nquarter,mean_diameter_um\n");
    for (int q = 0; q < MS_QUARTERS; q++) {
        fprintf(fp, "%d,", q + 1);
        if (isfinite(r->mean_diameter_um[q]))
            fprintf(fp, "%.6f", r->mean_diameter_um[q]);
        fputc('\n', fp);
    }
}

void ms_report_print(const struct ms_report *r, FILE *out)
{
    fprintf(out, "quarter  x (mm)         wt%%     beads  captured\n");
    for (int q = 0; q < MS_QUARTERS; q++) {
        const struct ms_bin *b = &r->quarters[q];
        if (!(b->filled > 0)) {
            fprintf(out, "%7d  %5.1f - %5.1f  not filled (short shot: the melt reached %.1f mm)\n",
                    q + 1, b->x_start_m * 1e3, b->x_end_m * 1e3,
                    1e3 * (r->quarters[0].x_start_m + front_reach_m(r)));
            continue;
        }
        fprintf(out, "%7d  %5.1f - %5.1f  %7.3f  %8zu  %8zu", q + 1, b->x_start_m * 1e3,
                b->x_end_m * 1e3, b->wt_percent, b->particles, b->frozen);
        if (r->seeds > 1)
            fprintf(out, "  +- %.3f", b->wt_se_percent);
        if (b->filled < 1.0)
            fprintf(out, "  (%.0f %% filled)", 100 * b->filled);
        fputc('\n', out);
    }
    if (r->seeds > 1)
        fprintf(out, "(%zu seeds: mean +- standard error; beads and captured summed over seeds)\n",
                r->seeds);
    if (isfinite(r->end_minus_begin_wt_percent)) {
        fprintf(out,
                "end - begin (quarter 4 - quarter 1, positive: end richer): %.3f wt%% (nominal "
                "%.3g wt%%)",
                r->end_minus_begin_wt_percent, r->nominal_wt_percent);
        if (r->seeds > 1)
            fprintf(out, " +- %.3f", r->end_minus_begin_se_percent);
        fputc('\n', out);
    } else {
        fprintf(out, "end - begin: none (quarter 4 not filled)\n");
    }
    print_classes(r, out);
    fprintf(out, "particles: %zu inserted = %zu frozen + %zu in melt + %zu in gate\n",
            r->counts.inserted, r->counts.frozen, r->counts.in_melt, r->counts.in_gate);
    fprintf(out, "skin (%s): %zu bead centres inside the frozen layer (nominal content: %.0f), "
                 "%zu at its surface (within %.1f r; nominal: %.0f), %zu tear-outs\n",
            r->capture, r->skin.inside, r->skin.expected_inside, r->skin.at_surface,
            MS_SKIN_SURFACE_BAND, r->skin.expected_at_surface, r->skin.tears);
    fprintf(out, "moves: %zu fountain, %zu gate exits (%zu beside a full layer), %zu put off (no "
                 "free spot); largest overlap %.1f %% of d at t = %.4g s, x = %.4g mm (walls "
                 "%.1f %%)",
            r->counts.fountain_moves, r->counts.gate_exits, r->counts.exits_off_layer,
            r->counts.deferred_moves, 100 * r->counts.max_overlap_ratio,
            r->counts.max_overlap_t_s, 1e3 * r->counts.max_overlap_x_m,
            100 * r->counts.max_wall_overlap_ratio);
    if (r->counts.overlap_caps)
        fprintf(out, "; %llu pair moves back to the overlap cap", r->counts.overlap_caps);
    fputc('\n', out);
    fprintf(out, "k = %.5g N/m, dt = %.5g s, v_c = %.5g m/s, %lu steps, t_end = %.5g s\n",
            r->plan.stiffness_N_m, r->plan.time_step_s, r->plan.characteristic_speed_m_s,
            r->counts.steps, r->time_s);
    unsigned long long all = r->counts.bead_steps + r->counts.captured_skipped;
    fprintf(out, "work: %llu bead-steps, %llu of captured beads skipped (%.1f %%)\n",
            r->counts.bead_steps, r->counts.captured_skipped,
            all ? 100.0 * (double)r->counts.captured_skipped / (double)all : 0.0);
    if (r->counts.surface_skipped || r->counts.surface_misses)
        fprintf(out,
                "surface: %llu bead-steps clear of the frozen surface read no frozen fraction "
                "(%.1f %% of the bead-steps); %llu met it the step after (frozen speed taken as "
                "0)\n",
                r->counts.surface_skipped,
                r->counts.bead_steps
                    ? 100.0 * (double)r->counts.surface_skipped / (double)r->counts.bead_steps
                    : 0.0,
                r->counts.surface_misses);
    if (r->counts.sweeps)
        fprintf(out,
                "projection: %.2f sweeps per step (the stokes scheme's overlaps); advection: "
                "%.2f %% of the bead-steps by Euler's step (after an insertion or a jump, or "
                "limited)\n",
                (double)r->counts.sweeps / ((double)r->counts.steps * (double)r->seeds),
                r->counts.bead_steps ? 100.0 * (double)r->counts.euler_steps /
                                           (double)r->counts.bead_steps
                                     : 0.0);
    if (r->timings) {
        double total = 0.0;
        for (int s = 0; s < MS_SIM_STAGES; s++)
            total += r->counts.stage_s[s];
        fprintf(out, "time: %.3g s in the steps (summed over seeds), %.1f ns per bead-step;",
                total, r->counts.bead_steps ? 1e9 * total / (double)r->counts.bead_steps : 0.0);
        for (int s = 0; s < MS_SIM_STAGES; s++)
            fprintf(out, " %s %.0f %%", ms_sim_stage_name(s),
                    total > 0 ? 100.0 * r->counts.stage_s[s] / total : 0.0);
        fputc('\n', out);
    }
    if (r->has_comparison)
        ms_comparison_print(&r->comparison, out);
}

static json_object *bin_json(const struct ms_bin *b, int index, size_t seeds)
{
    json_object *o = json_object_new_object();
    json_object_object_add(o, "index", json_object_new_int(index));
    json_object_object_add(o, "x_start_m", json_object_new_double(b->x_start_m));
    json_object_object_add(o, "x_end_m", json_object_new_double(b->x_end_m));
    json_object_object_add(o, "wt_percent", ms_json_number_or_null(b->wt_percent));
    json_object_object_add(o, "filled", json_object_new_double(b->filled));
    if (seeds > 1)
        json_object_object_add(o, "wt_se_percent", ms_json_number_or_null(b->wt_se_percent));
    json_object_object_add(o, "particles", json_object_new_int64((int64_t)b->particles));
    json_object_object_add(o, "captured", json_object_new_int64((int64_t)b->frozen));
    json_object_object_add(o, "tear_outs", json_object_new_int64((int64_t)b->tears));
    return o;
}

/* A thickness bin of a quarter's profile. */
static json_object *thickness_json(const struct ms_bin *b, size_t seeds)
{
    json_object *o = json_object_new_object();
    json_object_object_add(o, "zeta_from", json_object_new_double(b->zeta_from));
    json_object_object_add(o, "zeta_to", json_object_new_double(b->zeta_to));
    json_object_object_add(o, "wt_percent", ms_json_number_or_null(b->wt_percent));
    if (seeds > 1)
        json_object_object_add(o, "wt_se_percent", ms_json_number_or_null(b->wt_se_percent));
    json_object_object_add(o, "particles", json_object_new_int64((int64_t)b->particles));
    json_object_object_add(o, "captured", json_object_new_int64((int64_t)b->frozen));
    return o;
}

static void plan_json(json_object *o, const struct ms_plan *p)
{
    json_object_object_add(o, "volume_fraction", json_object_new_double(p->volume_fraction));
    json_object_object_add(o, "particle_mass_kg", json_object_new_double(p->particle_mass_kg));
    if (p->n_classes) { /* a size distribution: particle_mass_kg is its smallest bead's */
        json_object_object_add(o, "diameter_min_m", json_object_new_double(p->diameter_m));
        json_object_object_add(o, "diameter_max_m", json_object_new_double(p->diameter_max_m));
        json_object_object_add(o, "mean_particle_volume_m3",
                               json_object_new_double(p->mean_particle_volume_m3));
    }
    json_object_object_add(o, "characteristic_speed_m_s",
                           json_object_new_double(p->characteristic_speed_m_s));
    json_object_object_add(o, "stiffness_N_m", json_object_new_double(p->stiffness_N_m));
    json_object_object_add(o, "time_step_s", json_object_new_double(p->time_step_s));
    json_object_object_add(o, "time_step_rule",
                           json_object_new_string(p->time_step_rule ? p->time_step_rule : ""));
    json_object_object_add(o, "max_shear_rate_1_s", json_object_new_double(p->max_shear_rate_1_s));
    json_object_object_add(o, "cavity_shear_rate_1_s",
                           json_object_new_double(p->cavity_shear_rate_1_s));
    json_object_object_add(o, "gate_shear_rate_1_s", json_object_new_double(p->gate_shear_rate_1_s));
    json_object_object_add(o, "gate_substeps", json_object_new_int64((int64_t)p->gate_substeps));
    json_object_object_add(o, "step_relative_motion_d",
                           json_object_new_double(p->step_relative_motion));
    json_object_object_add(o, "step_collisions", json_object_new_double(p->step_collisions));
    json_object_object_add(o, "step_meetings", json_object_new_double(p->step_meetings));
    json_object_object_add(o, "shear_rate_source",
                           json_object_new_string(p->shear_rate_exported ? "exported" : "derived"));
    json_object_object_add(o, "viscosity_source",
                           json_object_new_string(p->viscosity_exported ? "exported" : "none"));
    json_object_object_add(o, "strip_width_m", json_object_new_double(p->strip_width_m));
    json_object_object_add(o, "start_time_s", json_object_new_double(p->start_time_s));
    json_object_object_add(o, "end_time_s", json_object_new_double(p->end_time_s));
    json_object_object_add(o, "steps", json_object_new_int64((int64_t)p->steps));
    json_object_object_add(o, "expected_particles", json_object_new_double(p->expected_particles));
    json_object_object_add(o, "planned_bead_steps", json_object_new_double(p->planned_bead_steps));
    json_object_object_add(o, "export_flow_rate_m3_s", json_object_new_double(p->flow_rate_m3_s));
    if (p->flow_deviation >= 0)
        json_object_object_add(o, "flow_deviation", json_object_new_double(p->flow_deviation));
}

int ms_plan_write_json(const struct ms_plan *p, const struct ms_scene *s, const char *path)
{
    json_object *root = json_object_new_object();
    json_object_object_add(root, "moldseg_version", json_object_new_string(MS_VERSION));
    json_object_object_add(root, "dry_run", json_object_new_boolean(1));
    json_object_object_add(root, "name", json_object_new_string(s->name));
    json_object_object_add(root, "seed", json_object_new_int64((int64_t)s->seed));
    plan_json(root, p);
    return ms_json_write(root, path);
}

int ms_report_write_json(const struct ms_report *r, const char *path)
{
    json_object *root = json_object_new_object();
    json_object_object_add(root, "moldseg_version", json_object_new_string(MS_VERSION));
    json_object_object_add(root, "name", json_object_new_string(r->name));
    json_object_object_add(root, "mixture", json_object_new_string(r->mixture));
    if (r->injection_rate_cm3_s > 0)
        json_object_object_add(root, "injection_rate_cm3_s",
                               json_object_new_double(r->injection_rate_cm3_s));
    json_object_object_add(root, "seed", json_object_new_int64((int64_t)r->seed));
    json_object_object_add(root, "interpolation", json_object_new_string(r->interpolation));
    json_object_object_add(root, "scheme", json_object_new_string(r->scheme));
    json_object_object_add(root, "capture", json_object_new_string(r->capture));
    json_object_object_add(root, "nominal_wt_percent", json_object_new_double(r->nominal_wt_percent));
    json_object *qs = json_object_new_array();
    for (int q = 0; q < MS_QUARTERS; q++) {
        json_object *o = bin_json(&r->quarters[q], q + 1, r->seeds);
        if (r->nthickness) {
            json_object *tp = json_object_new_array();
            for (unsigned k = 0; k < r->nthickness; k++)
                json_object_array_add(tp, thickness_json(&r->thickness[q][k], r->seeds));
            json_object_object_add(o, "thickness_profile", tp);
        }
        json_object_array_add(qs, o);
    }
    json_object_object_add(root, "quarters", qs);
    json_object *sk = json_object_new_object();
    json_object_object_add(sk, "beads_inside", json_object_new_int64((int64_t)r->skin.inside));
    json_object_object_add(sk, "beads_at_surface",
                           json_object_new_int64((int64_t)r->skin.at_surface));
    json_object_object_add(sk, "expected_inside", json_object_new_double(r->skin.expected_inside));
    json_object_object_add(sk, "expected_at_surface",
                           json_object_new_double(r->skin.expected_at_surface));
    json_object_object_add(sk, "tear_outs", json_object_new_int64((int64_t)r->skin.tears));
    json_object_object_add(root, "skin", sk);
    if (r->nprofile) {
        json_object *pr = json_object_new_array();
        for (unsigned b = 0; b < r->nprofile; b++)
            json_object_array_add(pr, bin_json(&r->profile[b], (int)b + 1, r->seeds));
        json_object_object_add(root, "profile", pr);
    }
    classes_json(root, r);
    json_object_object_add(root, "end_minus_begin_wt_percent",
                           ms_json_number_or_null(r->end_minus_begin_wt_percent));
    json_object_object_add(root, "seeds", json_object_new_int64((int64_t)r->seeds));
    if (r->seeds > 1)
        json_object_object_add(root, "end_minus_begin_se_percent",
                               ms_json_number_or_null(r->end_minus_begin_se_percent));
    plan_json(root, &r->plan);
    json_object *pa = json_object_new_object();
    json_object_object_add(pa, "inserted", json_object_new_int64((int64_t)r->counts.inserted));
    json_object_object_add(pa, "frozen", json_object_new_int64((int64_t)r->counts.frozen));
    json_object_object_add(pa, "in_melt", json_object_new_int64((int64_t)r->counts.in_melt));
    json_object_object_add(pa, "in_gate", json_object_new_int64((int64_t)r->counts.in_gate));
    json_object_object_add(pa, "fountain_moves",
                           json_object_new_int64((int64_t)r->counts.fountain_moves));
    json_object_object_add(pa, "gate_exits", json_object_new_int64((int64_t)r->counts.gate_exits));
    json_object_object_add(pa, "deferred_insertions",
                           json_object_new_int64((int64_t)r->counts.deferred));
    json_object_object_add(pa, "deferred_moves",
                           json_object_new_int64((int64_t)r->counts.deferred_moves));
    json_object_object_add(pa, "gate_exits_off_layer",
                           json_object_new_int64((int64_t)r->counts.exits_off_layer));
    json_object_object_add(pa, "max_overlap_ratio",
                           json_object_new_double(r->counts.max_overlap_ratio));
    json_object_object_add(pa, "max_overlap_t_s", json_object_new_double(r->counts.max_overlap_t_s));
    json_object_object_add(pa, "max_overlap_x_m", json_object_new_double(r->counts.max_overlap_x_m));
    json_object_object_add(pa, "overlap_caps", json_object_new_int64((int64_t)r->counts.overlap_caps));
    json_object_object_add(pa, "max_wall_overlap_ratio",
                           json_object_new_double(r->counts.max_wall_overlap_ratio));
    json_object_object_add(pa, "contacts_per_particle",
                           json_object_new_double(r->counts.contacts_per_particle));
    json_object_object_add(root, "particles", pa);
    json_object *pf = json_object_new_object();
    json_object_object_add(pf, "bead_steps", json_object_new_int64((int64_t)r->counts.bead_steps));
    json_object_object_add(pf, "captured_bead_steps_skipped",
                           json_object_new_int64((int64_t)r->counts.captured_skipped));
    json_object_object_add(pf, "projection_sweeps", json_object_new_int64((int64_t)r->counts.sweeps));
    json_object_object_add(pf, "gate_substeps",
                           json_object_new_int64((int64_t)r->counts.gate_substeps));
    json_object_object_add(pf, "euler_bead_steps",
                           json_object_new_int64((int64_t)r->counts.euler_steps));
    json_object_object_add(pf, "surface_bead_steps_skipped",
                           json_object_new_int64((int64_t)r->counts.surface_skipped));
    json_object_object_add(pf, "surface_misses",
                           json_object_new_int64((int64_t)r->counts.surface_misses));
    if (r->timings) {
        double total = 0.0;
        json_object *st = json_object_new_object();
        for (int s = 0; s < MS_SIM_STAGES; s++) {
            total += r->counts.stage_s[s];
            json_object_object_add(st, ms_sim_stage_name(s),
                                   json_object_new_double(r->counts.stage_s[s]));
        }
        json_object_object_add(pf, "stage_seconds", st);
        json_object_object_add(pf, "ns_per_bead_step",
                               json_object_new_double(r->counts.bead_steps
                                                          ? 1e9 * total / (double)r->counts.bead_steps
                                                          : 0.0));
    }
    json_object_object_add(root, "performance", pf);
    if (r->has_comparison) {
        const struct ms_comparison *c = &r->comparison;
        json_object_object_add(root, "rmse_wt_percent", json_object_new_double(c->rmse_percent));
        json_object_object_add(root, "rmse_se_wt_percent",
                               json_object_new_double(c->rmse_se_percent));
        json_object *m = json_object_new_object();
        json_object_object_add(m, "mixture", json_object_new_string(c->mixture));
        if (c->rate_cm3_s > 0)
            json_object_object_add(m, "injection_rate_cm3_s", json_object_new_double(c->rate_cm3_s));
        json_object_object_add(m, "quarters_compared", json_object_new_int64((int64_t)c->n_compared));
        json_object *mq = json_object_new_array();
        for (int q = 0; q < MS_QUARTERS; q++) {
            if (!c->have[q])
                continue;
            json_object *o = json_object_new_object();
            json_object_object_add(o, "index", json_object_new_int(q + 1));
            json_object_object_add(o, "wt_percent", json_object_new_double(c->measured_percent[q]));
            json_object_object_add(o, "sd_wt_percent", ms_json_number_or_null(c->measured_sd_percent[q]));
            json_object_object_add(o, "samples", json_object_new_int64((int64_t)c->samples[q]));
            json_object_array_add(mq, o);
        }
        json_object_object_add(m, "quarters", mq);
        json_object_object_add(root, "measured", m);
    }
    return ms_json_write(root, path);
}

int ms_report_write_csv(const struct ms_report *r, const char *path)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *fp = open_memstream(&buf, &len);
    if (!fp)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    /* with several seeds each content has its standard error over them
     * (as the profile below and the JSON); one seed keeps the columns it
     * always had */
    fprintf(fp, "bin,x_start_mm,x_end_mm,wt_percent%s,particles,captured%s\n",
            r->seeds > 1 ? ",wt_se_percent" : "",
            r->has_comparison ? ",measured_wt_percent,measured_sd_wt_percent,samples" : "");
    for (int q = 0; q < MS_QUARTERS; q++) {
        const struct ms_bin *b = &r->quarters[q];
        fprintf(fp, "%d,%.6g,%.6g,", q + 1, b->x_start_m * 1e3, b->x_end_m * 1e3);
        if (isfinite(b->wt_percent)) /* empty: not filled */
            fprintf(fp, "%.6f", b->wt_percent);
        if (r->seeds > 1) {
            fputc(',', fp);
            if (isfinite(b->wt_percent) && isfinite(b->wt_se_percent))
                fprintf(fp, "%.6f", b->wt_se_percent);
        }
        fprintf(fp, ",%zu,%zu", b->particles, b->frozen);
        if (r->has_comparison) {
            const struct ms_comparison *c = &r->comparison;
            if (c->have[q]) {
                fprintf(fp, ",%.6f,", c->measured_percent[q]);
                if (isfinite(c->measured_sd_percent[q])) /* empty: one specimen */
                    fprintf(fp, "%.6f", c->measured_sd_percent[q]);
                fprintf(fp, ",%zu", c->samples[q]);
            } else {
                fprintf(fp, ",,,0");
            }
        }
        fprintf(fp, "\n");
    }
    /* the quarters' through-thickness profiles: a second table after a
     * blank line */
    if (r->nthickness) {
        fprintf(fp, "\nquarter,zeta_from,zeta_to,wt_percent%s,particles,captured\n",
                r->seeds > 1 ? ",wt_se_percent" : "");
        for (int q = 0; q < MS_QUARTERS; q++)
            for (unsigned k = 0; k < r->nthickness; k++) {
                const struct ms_bin *b = &r->thickness[q][k];
                fprintf(fp, "%d,%.6g,%.6g,", q + 1, b->zeta_from, b->zeta_to);
                if (isfinite(b->wt_percent))
                    fprintf(fp, "%.6f", b->wt_percent);
                if (r->seeds > 1) {
                    fputc(',', fp);
                    if (isfinite(b->wt_se_percent))
                        fprintf(fp, "%.6f", b->wt_se_percent);
                }
                fprintf(fp, ",%zu,%zu\n", b->particles, b->frozen);
            }
    }
    classes_csv(fp, r);
    fclose(fp);
    int rc = ms_output_write("output", path, buf, len);
    free(buf);
    return rc;
}

int ms_report_read_quarters(const char *path, double wt[MS_QUARTERS])
{
    return ms_report_read_result(path, wt, NULL, 0, NULL);
}

int ms_report_read_result(const char *path, double wt[MS_QUARTERS], char *mixture,
                          size_t nmixture, double *rate)
{
    json_object *root;
    int read_rc = ms_json_read_file(path, &root);
    if (read_rc)
        return read_rc;
    json_object *qs;
    int rc = MS_OK;
    if (!json_object_object_get_ex(root, "quarters", &qs) ||
        !json_object_is_type(qs, json_type_array) || json_object_array_length(qs) != MS_QUARTERS) {
        rc = ms_error(MS_ERR_INPUT, "%s: no 'quarters' array of 4 entries (is it a moldseg result?)",
                      path);
    }
    for (size_t q = 0; rc == MS_OK && q < MS_QUARTERS; q++) {
        json_object *e = json_object_array_get_idx(qs, q), *v;
        if (!json_object_object_get_ex(e, "wt_percent", &v) ||
            !(json_object_is_type(v, json_type_double) || json_object_is_type(v, json_type_int) ||
              json_object_is_type(v, json_type_null)))
            rc = ms_error(MS_ERR_INPUT, "%s: quarters[%zu] has no number 'wt_percent'", path, q);
        else /* null: a quarter the melt did not reach */
            wt[q] = json_object_is_type(v, json_type_null) ? NAN : json_object_get_double(v);
        /* as ms_report_read_json: a content, or null (NaN is no JSON number) */
        if (rc == MS_OK && !json_object_is_type(v, json_type_null) &&
            !(wt[q] >= 0 && wt[q] <= 100))
            rc = ms_error(MS_ERR_INPUT, "%s: quarters[%zu]: 'wt_percent' = %g is not a filler "
                          "content (0 to 100 wt%%)", path, q, wt[q]);
    }
    json_object *m;
    if (mixture && nmixture)
        snprintf(mixture, nmixture, "%s",
                 json_object_object_get_ex(root, "mixture", &m) && json_object_is_type(m, json_type_string)
                     ? json_object_get_string(m)
                     : "");
    if (rate)
        *rate = json_object_object_get_ex(root, "injection_rate_cm3_s", &m) ? json_object_get_double(m)
                                                                           : 0.0;
    json_object_put(root);
    return rc;
}
