/* moldseg — a result JSON (ms_report_write_json) read back into a report:
 * what a plot of it needs. */
#include "common/fileio.h"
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
    return 0;
}

static int read_bin(const char *path, const char *array, size_t i, json_object *e,
                    struct ms_bin *b)
{
    double filled;
    if (!json_object_is_type(e, json_type_object) ||
        get_number(e, "x_start_m", NAN, &b->x_start_m) || get_number(e, "x_end_m", NAN, &b->x_end_m) ||
        get_number(e, "wt_percent", NAN, &b->wt_percent) ||
        get_number(e, "wt_se_percent", 0.0, &b->wt_se_percent) ||
        get_number(e, "filled", 1.0, &filled) || !isfinite(b->x_start_m) ||
        !isfinite(b->x_end_m) || !(b->x_end_m > b->x_start_m))
        return ms_error(MS_ERR_INPUT, "%s: %s[%zu] needs numbers x_start_m < x_end_m and "
                        "wt_percent (is it a moldseg result?)", path, array, i);
    b->filled = filled;
    if (!isfinite(b->wt_se_percent))
        b->wt_se_percent = 0.0;
    return MS_OK;
}

int ms_report_read_json(const char *path, struct ms_report *out)
{
    memset(out, 0, sizeof *out);
    out->resumed_at_s = -1;
    if (ms_input_check_text(path)) /* json-c reads it whole */
        return MS_ERR_INPUT;
    json_object *root = json_object_from_file(path);
    if (!root)
        return ms_error(MS_ERR_INPUT, "%s: not a readable JSON file (%s)", path,
                        json_util_get_last_err() ? json_util_get_last_err() : "parse error");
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
