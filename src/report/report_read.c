/* moldseg — a result JSON (ms_report_write_json) read back into a report:
 * what a plot of it needs. */
#include "common/jsonout.h"
#include "moldseg/report.h"

#include "moldseg/error.h"

#include <json-c/json.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A number member (NAN for null; `dflt` when absent); -1 when it is there
 * but not a number. */
static int get_number(json_object *o, const char *key, double dflt, double *v)
{
    json_object *m;
    if (!json_object_object_get_ex(o, key, &m)) {
        *v = dflt;
        return 0;
    }
    if (json_object_is_type(m, json_type_null)) {
        *v = NAN;
        return 0;
    }
    if (!json_object_is_type(m, json_type_double) && !json_object_is_type(m, json_type_int))
        return -1;
    *v = json_object_get_double(m);
    /* NaN and Infinity are no JSON numbers (json-c reads them): refused,
     * not taken for null */
    return isfinite(*v) ? 0 : -2;
}

static int read_bin(const char *path, const char *array, size_t i, json_object *e,
                    struct ms_bin *b)
{
    double filled;
    static const char *const keys[] = {"x_start_m", "x_end_m", "wt_percent", "wt_se_percent",
                                       "filled"};
    for (size_t k = 0; json_object_is_type(e, json_type_object) && k < 5; k++)
        if (get_number(e, keys[k], 0.0, &filled) == -2)
            return ms_error(MS_ERR_INPUT, "%s: %s[%zu]: '%s' = %g is not a number", path, array,
                            i, keys[k], filled);
    if (!json_object_is_type(e, json_type_object) ||
        get_number(e, "x_start_m", NAN, &b->x_start_m) || get_number(e, "x_end_m", NAN, &b->x_end_m) ||
        get_number(e, "wt_percent", NAN, &b->wt_percent) ||
        get_number(e, "wt_se_percent", 0.0, &b->wt_se_percent) ||
        get_number(e, "filled", 1.0, &filled) || !isfinite(b->x_start_m) ||
        !isfinite(b->x_end_m) || !(b->x_end_m > b->x_start_m))
        return ms_error(MS_ERR_INPUT, "%s: %s[%zu] needs numbers x_start_m < x_end_m and "
                        "wt_percent (is it a moldseg result?)", path, array, i);
    b->filled = filled;
    /* a content is a fraction of the mass, its standard error no larger:
     * an edited or damaged result is refused, not averaged in (null, a bin
     * the melt did not reach, reads as NAN) */
    if (!isnan(b->wt_percent) && !(b->wt_percent >= 0 && b->wt_percent <= 100))
        return ms_error(MS_ERR_INPUT, "%s: %s[%zu]: 'wt_percent' = %g is not a filler content "
                        "(0 to 100 wt%%)", path, array, i, b->wt_percent);
    if (!isnan(b->wt_se_percent) && !(b->wt_se_percent >= 0 && b->wt_se_percent <= 100))
        return ms_error(MS_ERR_INPUT, "%s: %s[%zu]: 'wt_se_percent' = %g is not a standard "
                        "error of a content (0 to 100 wt%%)", path, array, i, b->wt_se_percent);
    if (!isfinite(b->wt_se_percent))
        b->wt_se_percent = 0.0;
    return MS_OK;
}

/* The size classes of a result with a size distribution: bounds, shares
 * and their contents per quarter. */
static int read_classes(const char *path, json_object *a, struct ms_report *out)
{
    size_t n = json_object_is_type(a, json_type_array) ? json_object_array_length(a) : 0;
    if (n == 0 || n > MS_SCENE_MAX_CLASSES)
        return ms_error(MS_ERR_INPUT, "%s: 'size_classes' is not an array of 1 to %d classes",
                        path, MS_SCENE_MAX_CLASSES);
    for (size_t c = 0; c < n; c++) {
        json_object *e = json_object_array_get_idx(a, c), *qs;
        struct ms_class_report *k = &out->classes[c];
        int bad = !json_object_is_type(e, json_type_object) ||
                  get_number(e, "from_um", NAN, &k->from_um) ||
                  get_number(e, "to_um", NAN, &k->to_um) ||
                  get_number(e, "target_percent", NAN, &k->target_percent) ||
                  get_number(e, "realized_percent", NAN, &k->realized_percent) ||
                  !json_object_object_get_ex(e, "quarters_wt_percent", &qs) ||
                  !json_object_is_type(qs, json_type_array) ||
                  json_object_array_length(qs) != MS_QUARTERS;
        for (size_t q = 0; !bad && q < MS_QUARTERS; q++) {
            json_object *v = json_object_array_get_idx(qs, q);
            if (json_object_is_type(v, json_type_null))
                k->quarters_wt_percent[q] = NAN;
            else if (json_object_is_type(v, json_type_double) || json_object_is_type(v, json_type_int))
                k->quarters_wt_percent[q] = json_object_get_double(v);
            else
                bad = 1;
        }
        if (bad || !isfinite(k->from_um) || !isfinite(k->to_um))
            return ms_error(MS_ERR_INPUT, "%s: size_classes[%zu] needs numbers from_um, to_um, "
                            "target_percent, realized_percent and 4 quarters_wt_percent", path, c);
    }
    out->nclasses = n;
    return MS_OK;
}

int ms_report_read_json(const char *path, struct ms_report *out)
{
    memset(out, 0, sizeof *out);
    out->resumed_at_s = -1;
    json_object *root;
    int read_rc = ms_json_read_file(path, &root);
    if (read_rc)
        return read_rc;
    int rc = MS_OK;
    json_object *qs, *pr, *m;
    if (!json_object_is_type(root, json_type_object) ||
        !json_object_object_get_ex(root, "quarters", &qs) ||
        !json_object_is_type(qs, json_type_array) || json_object_array_length(qs) != MS_QUARTERS)
        rc = ms_error(MS_ERR_INPUT, "%s: no 'quarters' array of 4 entries (is it a moldseg "
                      "result?)", path);
    for (size_t q = 0; !rc && q < MS_QUARTERS; q++)
        rc = read_bin(path, "quarters", q, json_object_array_get_idx(qs, q), &out->quarters[q]);
    double seeds = 1, rate = 0;
    if (!rc && (get_number(root, "nominal_wt_percent", NAN, &out->nominal_wt_percent) ||
                !isfinite(out->nominal_wt_percent)))
        rc = ms_error(MS_ERR_INPUT, "%s: no number 'nominal_wt_percent'", path);
    if (!rc && (get_number(root, "seeds", 1, &seeds) || !(seeds >= 1) || seeds > 1e9))
        rc = ms_error(MS_ERR_INPUT, "%s: 'seeds' is not a positive count", path);
    if (!rc && get_number(root, "end_minus_begin_wt_percent", NAN,
                          &out->end_minus_begin_wt_percent))
        rc = ms_error(MS_ERR_INPUT, "%s: 'end_minus_begin_wt_percent' is not a number", path);
    if (!rc && get_number(root, "end_minus_begin_se_percent", 0.0,
                          &out->end_minus_begin_se_percent))
        rc = ms_error(MS_ERR_INPUT, "%s: 'end_minus_begin_se_percent' is not a number", path);
    if (!rc && (get_number(root, "injection_rate_cm3_s", 0.0, &rate) || !isfinite(rate)))
        rc = ms_error(MS_ERR_INPUT, "%s: 'injection_rate_cm3_s' is not a number", path);
    /* end - begin is quarter 4 - quarter 1 (of each seed, then averaged:
     * the same but for rounding) */
    double q1 = out->quarters[0].wt_percent, q4 = out->quarters[MS_QUARTERS - 1].wt_percent;
    double emb = out->end_minus_begin_wt_percent;
    if (!rc && isfinite(q1) && isfinite(q4) && !isnan(emb) &&
        !(fabs(emb - (q4 - q1)) <= 1e-9 * (1.0 + fabs(q4 - q1))))
        rc = ms_error(MS_ERR_INPUT, "%s: 'end_minus_begin_wt_percent' = %g is not quarter 4 - "
                      "quarter 1 (%g - %g = %g)", path, emb, q4, q1, q4 - q1);
    if (!rc && !isnan(out->end_minus_begin_se_percent) &&
        !(out->end_minus_begin_se_percent >= 0 && out->end_minus_begin_se_percent <= 200))
        rc = ms_error(MS_ERR_INPUT, "%s: 'end_minus_begin_se_percent' = %g is not a standard "
                      "error of a difference of contents", path, out->end_minus_begin_se_percent);
    if (!rc && !(out->nominal_wt_percent > 0 && out->nominal_wt_percent < 100))
        rc = ms_error(MS_ERR_INPUT, "%s: 'nominal_wt_percent' = %g is not a filler content", path,
                      out->nominal_wt_percent);
    if (!rc && !(rate >= 0 && rate < 1e9))
        rc = ms_error(MS_ERR_INPUT, "%s: 'injection_rate_cm3_s' = %g is not an injection rate",
                      path, rate);
    out->seeds = (size_t)seeds;
    out->injection_rate_cm3_s = rate;
    if (!rc && json_object_object_get_ex(root, "profile", &pr)) {
        size_t n = json_object_is_type(pr, json_type_array) ? json_object_array_length(pr) : 0;
        if (n == 0 || n > 100000)
            rc = ms_error(MS_ERR_INPUT, "%s: 'profile' is not an array of bins", path);
        else if (!(out->profile = calloc(n, sizeof *out->profile)))
            rc = ms_error(MS_ERR_NOMEM, "%s: out of memory", path);
        else
            out->nprofile = (unsigned)n;
        for (size_t b = 0; !rc && b < n; b++)
            rc = read_bin(path, "profile", b, json_object_array_get_idx(pr, b), &out->profile[b]);
    }
    if (!rc && json_object_object_get_ex(root, "size_classes", &pr))
        rc = read_classes(path, pr, out);
    if (!rc && json_object_object_get_ex(root, "name", &m) && json_object_is_type(m, json_type_string))
        snprintf(out->name, sizeof out->name, "%s", json_object_get_string(m));
    if (!rc && json_object_object_get_ex(root, "mixture", &m) &&
        json_object_is_type(m, json_type_string))
        snprintf(out->mixture, sizeof out->mixture, "%s", json_object_get_string(m));
    json_object_put(root);
    if (rc)
        ms_report_clear(out);
    return rc;
}
