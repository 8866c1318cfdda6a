/* moldseg — campaign outputs: shard files, merging them, the results table
 * (sweep.h). Numbers in shard files are written with 17 significant digits
 * (json-c's default), which read back to the same doubles: a merged
 * campaign's table is the same bytes as one run in one process. */
#include "common/fileio.h"
#include "moldseg/sweep.h"

#include "sweep/sweep_private.h"

#include "common/jsonout.h"
#include "moldseg/error.h"
#include "moldseg/output.h"
#include "moldseg/plot.h"

#include <json-c/json.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SHARD_FORMAT "moldseg sweep shard"
#define SHARD_FORMAT_VERSION 1

static json_object *num_array(const double *v, size_t n)
{
    json_object *a = json_object_new_array();
    for (size_t i = 0; i < n; i++)
        json_object_array_add(a, ms_json_number_or_null(v[i]));
    return a;
}

static json_object *count_array(const size_t *v, size_t n)
{
    json_object *a = json_object_new_array();
    for (size_t i = 0; i < n; i++)
        json_object_array_add(a, json_object_new_int64((int64_t)v[i]));
    return a;
}

static json_object *group_json(const struct ms_sweep_case *c)
{
    if (!c->has_measured)
        return NULL;
    const struct ms_burnoff_group *g = &c->measured;
    json_object *o = json_object_new_object();
    json_object_object_add(o, "sheet", json_object_new_string(c->measured_path));
    json_object_object_add(o, "mixture", json_object_new_string(g->mixture));
    json_object_object_add(o, "injection_rate_cm3_s", json_object_new_double(g->rate_cm3_s));
    json_object_object_add(o, "count", count_array(g->count, MS_QUARTERS));
    json_object_object_add(o, "mean_wt_percent", num_array(g->mean_percent, MS_QUARTERS));
    json_object_object_add(o, "sd_wt_percent", num_array(g->sd_percent, MS_QUARTERS));
    return o;
}

int ms_sweep_write_shard(const struct ms_sweep *s, const char *path)
{
    json_object *root = json_object_new_object();
    json_object_object_add(root, "format", json_object_new_string(SHARD_FORMAT));
    json_object_object_add(root, "format_version", json_object_new_int(SHARD_FORMAT_VERSION));
    json_object_object_add(root, "moldseg_version", json_object_new_string(s->version));
    json_object_object_add(root, "campaign", json_object_new_string(s->name));
    json_object *axes = json_object_new_array();
    for (size_t i = 0; i < s->naxes; i++)
        json_object_array_add(axes, json_object_new_string(s->axes[i]));
    json_object_object_add(root, "axes", axes);
    json_object_object_add(root, "first_seed", json_object_new_int64((int64_t)s->first_seed));
    json_object_object_add(root, "seeds", json_object_new_int64((int64_t)s->seeds));
    json_object_object_add(root, "shard", json_object_new_int64(s->nshards ? s->shard : 1));
    json_object_object_add(root, "shards", json_object_new_int64(s->nshards ? s->nshards : 1));
    json_object *cases = json_object_new_array();
    for (size_t c = 0; c < s->ncases; c++) {
        const struct ms_sweep_case *cs = &s->cases[c];
        json_object *o = json_object_new_object();
        json_object_object_add(o, "label", json_object_new_string(cs->label));
        json_object *al = json_object_new_array();
        for (size_t i = 0; i < s->naxes; i++)
            json_object_array_add(al, json_object_new_string(s->case_axes[c][i]));
        json_object_object_add(o, "axes", al);
        json_object_object_add(o, "mixture", json_object_new_string(cs->mixture));
        json_object_object_add(o, "injection_rate_cm3_s", json_object_new_double(cs->rate_cm3_s));
        json_object_object_add(o, "diameter_um", json_object_new_double(cs->diameter_um));
        json_object_object_add(o, "weight_percent", json_object_new_double(cs->weight_percent));
        json_object_object_add(o, "identity", json_object_new_string(cs->identity));
        json_object_object_add(o, "measured", group_json(cs));
        json_object_array_add(cases, o);
    }
    json_object_object_add(root, "cases", cases);
    json_object *jobs = json_object_new_array();
    for (size_t j = 0; j < s->njobs; j++) {
        const struct ms_sweep_job *jb = &s->jobs[j];
        if (!jb->done)
            continue;
        json_object *o = json_object_new_object();
        json_object_object_add(o, "job", json_object_new_int64((int64_t)j));
        json_object_object_add(o, "case", json_object_new_int64((int64_t)jb->case_index));
        json_object_object_add(o, "seed", json_object_new_int64((int64_t)jb->seed));
        json_object_object_add(o, "wt_percent", num_array(jb->wt_percent, MS_QUARTERS));
        json_object_object_add(o, "beads", count_array(jb->beads, MS_QUARTERS));
        json_object_object_add(o, "captured", count_array(jb->captured, MS_QUARTERS));
        json_object_object_add(o, "end_minus_begin_wt_percent",
                               ms_json_number_or_null(jb->end_minus_begin_wt_percent));
        json_object_object_add(o, "bead_steps", json_object_new_int64((int64_t)jb->bead_steps));
        json_object_object_add(o, "surface_misses",
                               json_object_new_int64((int64_t)jb->surface_misses));
        json_object_array_add(jobs, o);
    }
    json_object_object_add(root, "jobs", jobs);
    return ms_json_write(root, path);
}

/* ----------------------------------------------------------------- merge */

/* Readers of one shard file; each failure names the file and the field. */
struct rd {
    const char *path;
    const char *where; /* "job N (case 'L', seed S)" while a job is read; else NULL */
    int rc;
};

static json_object *get(struct rd *r, json_object *o, const char *key, json_type t)
{
    json_object *v = NULL;
    if (r->rc)
        return NULL;
    if (!o || !json_object_object_get_ex(o, key, &v) ||
        !(json_object_is_type(v, t) ||
          (t == json_type_double && json_object_is_type(v, json_type_int)))) {
        r->rc = ms_error(MS_ERR_INPUT, "%s: no %s '%s' (is it a moldseg sweep shard?)", r->path,
                         t == json_type_string ? "text" : t == json_type_array ? "list" : "number",
                         key);
        return NULL;
    }
    return v;
}

static long long get_int(struct rd *r, json_object *o, const char *key, long long lo, long long hi)
{
    json_object *v = get(r, o, key, json_type_int);
    long long x = v ? (long long)json_object_get_int64(v) : 0;
    if (v && (x < lo || x > hi))
        r->rc = ms_error(MS_ERR_INPUT, "%s: '%s' = %lld is out of range", r->path, key, x);
    return x;
}

static void get_str(struct rd *r, json_object *o, const char *key, char *out, size_t n)
{
    json_object *v = get(r, o, key, json_type_string);
    if (v && (size_t)json_object_get_string_len(v) >= n)
        r->rc = ms_error(MS_ERR_INPUT, "%s: '%s' is too long", r->path, key);
    snprintf(out, n, "%s", v && !r->rc ? json_object_get_string(v) : "");
}

/* A list of MS_QUARTERS numbers (null: NAN) or counts. */
static void get_quarters(struct rd *r, json_object *o, const char *key, double *d, size_t *z)
{
    json_object *a = get(r, o, key, json_type_array);
    if (a && json_object_array_length(a) != MS_QUARTERS) {
        r->rc = ms_error(MS_ERR_INPUT, "%s: '%s' has not %d entries", r->path, key, MS_QUARTERS);
        return;
    }
    for (size_t q = 0; a && !r->rc && q < MS_QUARTERS; q++) {
        json_object *v = json_object_array_get_idx(a, q);
        if (d && v && json_object_is_type(v, json_type_double) &&
            !isfinite(json_object_get_double(v)))
            /* NaN and Infinity are no JSON numbers (json-c reads them): not
             * taken for null, a quarter not filled */
            r->rc = ms_error(MS_ERR_INPUT, "%s: %s%s'%s'[%zu] = %g is not a number", r->path,
                             r->where ? r->where : "", r->where ? ": " : "", key, q,
                             json_object_get_double(v));
        else if (d && (v == NULL || json_object_is_type(v, json_type_double) ||
                       json_object_is_type(v, json_type_int)))
            d[q] = v ? json_object_get_double(v) : NAN;
        else if (z && json_object_is_type(v, json_type_int) && json_object_get_int64(v) >= 0)
            z[q] = (size_t)json_object_get_int64(v);
        else
            r->rc = ms_error(MS_ERR_INPUT, "%s: '%s'[%zu] is not a %s", r->path, key, q,
                             d ? "number" : "count");
    }
}

/* Every number of d (NAN, a quarter not filled, aside when may_be_null)
 * within lo .. hi: an edited or damaged shard is refused, naming the file,
 * the case or job (`where`), the field and the value. */
static void check_quarters(struct rd *r, const char *where, const char *key, const double *d,
                           double lo, double hi, int may_be_null, const char *what)
{
    for (size_t q = 0; !r->rc && q < MS_QUARTERS; q++)
        if (isnan(d[q]) ? !may_be_null : !(d[q] >= lo && d[q] <= hi))
            r->rc = ms_error(MS_ERR_INPUT, "%s: %s: '%s'[%zu] = %g is not %s (%g to %g)", r->path,
                             where, key, q, d[q], what, lo, hi);
}

/* One shard file into a campaign (its cases and its jobs). */
static int read_shard(const char *path, struct ms_sweep **out)
{
    *out = NULL;
    json_object *root;
    int read_rc = ms_json_read_file(path, &root);
    if (read_rc)
        return read_rc;
    struct rd r = {.path = path};
    char fmt[64];
    get_str(&r, root, "format", fmt, sizeof fmt);
    if (!r.rc && strcmp(fmt, SHARD_FORMAT) != 0)
        r.rc = ms_error(MS_ERR_INPUT, "%s: format '%s' is not '%s'", path, fmt, SHARD_FORMAT);
    if (!r.rc && get_int(&r, root, "format_version", 0, 1000) != SHARD_FORMAT_VERSION && !r.rc)
        r.rc = ms_error(MS_ERR_INPUT, "%s: shard format version is not %d", path,
                        SHARD_FORMAT_VERSION);
    struct ms_sweep *s = calloc(1, sizeof *s);
    if (!s)
        r.rc = ms_error(MS_ERR_NOMEM, "out of memory");
    get_str(&r, root, "moldseg_version", s ? s->version : fmt, s ? sizeof s->version : 1);
    get_str(&r, root, "campaign", s ? s->name : fmt, s ? sizeof s->name : 1);
    json_object *axes = get(&r, root, "axes", json_type_array);
    if (axes && json_object_array_length(axes) > MS_SWEEP_MAX_AXES)
        r.rc = ms_error(MS_ERR_INPUT, "%s: more than %d axes", path, MS_SWEEP_MAX_AXES);
    for (size_t i = 0; axes && !r.rc && i < json_object_array_length(axes); i++) {
        json_object *v = json_object_array_get_idx(axes, i);
        if (!json_object_is_type(v, json_type_string) ||
            json_object_get_string_len(v) >= (int)sizeof s->axes[0])
            r.rc = ms_error(MS_ERR_INPUT, "%s: axes[%zu] is not a name", path, i);
        else
            snprintf(s->axes[s->naxes++], sizeof s->axes[0], "%s", json_object_get_string(v));
    }
    if (!r.rc) {
        s->first_seed = (unsigned long)get_int(&r, root, "first_seed", 0, 4294967295ll);
        s->seeds = (unsigned)get_int(&r, root, "seeds", 1, MS_SWEEP_MAX_SEEDS);
        s->shard = (unsigned)get_int(&r, root, "shard", 1, 1000000);
        s->nshards = (unsigned)get_int(&r, root, "shards", 1, 1000000);
    }
    if (!r.rc && s->shard > s->nshards)
        r.rc = ms_error(MS_ERR_INPUT, "%s: shard %u of %u", path, s->shard, s->nshards);
    json_object *cases = get(&r, root, "cases", json_type_array);
    if (cases && !r.rc && json_object_array_length(cases) > MS_SWEEP_MAX_CASES)
        r.rc = ms_error(MS_ERR_INPUT, "%s: more than %d cases", path, MS_SWEEP_MAX_CASES);
    if (cases && !r.rc) {
        s->ncases = json_object_array_length(cases);
        s->cases = calloc(s->ncases ? s->ncases : 1, sizeof *s->cases);
        s->case_axes = calloc(s->ncases ? s->ncases : 1, sizeof *s->case_axes);
        if (!s->cases || !s->case_axes)
            r.rc = ms_error(MS_ERR_NOMEM, "out of memory");
    }
    for (size_t c = 0; cases && !r.rc && c < s->ncases; c++) {
        json_object *o = json_object_array_get_idx(cases, c);
        struct ms_sweep_case *cs = &s->cases[c];
        get_str(&r, o, "label", cs->label, sizeof cs->label);
        json_object *al = get(&r, o, "axes", json_type_array);
        if (al && json_object_array_length(al) != s->naxes)
            r.rc = ms_error(MS_ERR_INPUT, "%s: case %zu has not %zu axis labels", path, c,
                            s->naxes);
        for (size_t i = 0; al && !r.rc && i < s->naxes; i++) {
            json_object *v = json_object_array_get_idx(al, i);
            if (!json_object_is_type(v, json_type_string) ||
                json_object_get_string_len(v) >= (int)sizeof s->case_axes[c][i])
                r.rc = ms_error(MS_ERR_INPUT, "%s: case %zu: axis label %zu is not a label", path,
                                c, i);
            else
                snprintf(s->case_axes[c][i], sizeof s->case_axes[c][i], "%s",
                         json_object_get_string(v));
        }
        get_str(&r, o, "mixture", cs->mixture, sizeof cs->mixture);
        json_object *v;
        if ((v = get(&r, o, "injection_rate_cm3_s", json_type_double)))
            cs->rate_cm3_s = json_object_get_double(v);
        if ((v = get(&r, o, "diameter_um", json_type_double)))
            cs->diameter_um = json_object_get_double(v);
        if ((v = get(&r, o, "weight_percent", json_type_double)))
            cs->weight_percent = json_object_get_double(v);
        if ((v = get(&r, o, "identity", json_type_string)) && !(cs->identity = strdup(json_object_get_string(v))))
            r.rc = ms_error(MS_ERR_NOMEM, "out of memory");
        json_object *m = NULL;
        if (!r.rc && json_object_object_get_ex(o, "measured", &m) && m) {
            cs->has_measured = 1;
            get_str(&r, m, "sheet", cs->measured_path, sizeof cs->measured_path);
            get_str(&r, m, "mixture", cs->measured.mixture, sizeof cs->measured.mixture);
            if ((v = get(&r, m, "injection_rate_cm3_s", json_type_double)))
                cs->measured.rate_cm3_s = json_object_get_double(v);
            get_quarters(&r, m, "count", NULL, cs->measured.count);
            get_quarters(&r, m, "mean_wt_percent", cs->measured.mean_percent, NULL);
            get_quarters(&r, m, "sd_wt_percent", cs->measured.sd_percent, NULL);
            char where[MS_SWEEP_LABEL_MAX + 32];
            snprintf(where, sizeof where, "case '%s' measured", cs->label);
            /* a content is a fraction of the mass; its spread no larger */
            check_quarters(&r, where, "mean_wt_percent", cs->measured.mean_percent, 0, 100,
                           1, "a filler content");
            check_quarters(&r, where, "sd_wt_percent", cs->measured.sd_percent, 0, 100, 1,
                           "a spread of contents");
        }
        if (!r.rc && !(cs->weight_percent > 0 && cs->weight_percent < 100))
            r.rc = ms_error(MS_ERR_INPUT, "%s: case '%s': 'weight_percent' = %g is not a filler "
                            "content (above 0, below 100)", path, cs->label, cs->weight_percent);
        if (!r.rc && !(cs->rate_cm3_s > 0 && cs->rate_cm3_s < 1e9))
            r.rc = ms_error(MS_ERR_INPUT, "%s: case '%s': 'injection_rate_cm3_s' = %g is not an "
                            "injection rate", path, cs->label, cs->rate_cm3_s);
        if (!r.rc && !(cs->diameter_um > 0 && cs->diameter_um < 1e6))
            r.rc = ms_error(MS_ERR_INPUT, "%s: case '%s': 'diameter_um' = %g is not a bead "
                            "diameter", path, cs->label, cs->diameter_um);
    }
    if (!r.rc)
        r.rc = ms_sweep_alloc_jobs(s);
    json_object *jobs = get(&r, root, "jobs", json_type_array);
    for (size_t k = 0; jobs && !r.rc && k < json_object_array_length(jobs); k++) {
        json_object *o = json_object_array_get_idx(jobs, k);
        long long j = get_int(&r, o, "job", 0, (long long)s->njobs - 1);
        if (r.rc)
            break;
        struct ms_sweep_job *jb = &s->jobs[j];
        if (jb->done) {
            r.rc = ms_error(MS_ERR_INPUT, "%s: job %lld is listed twice", path, j);
            break;
        }
        if (get_int(&r, o, "case", 0, (long long)s->ncases) != (long long)jb->case_index ||
            get_int(&r, o, "seed", 0, 4294967295ll) != (long long)jb->seed) {
            if (!r.rc)
                r.rc = ms_error(MS_ERR_INPUT, "%s: job %lld is not case %zu with seed %lu", path,
                                j, jb->case_index, jb->seed);
            break;
        }
        char where[MS_SWEEP_LABEL_MAX + 64];
        snprintf(where, sizeof where, "job %lld (case '%s', seed %lu)", j,
                 s->cases[jb->case_index].label, jb->seed);
        r.where = where;
        get_quarters(&r, o, "wt_percent", jb->wt_percent, NULL);
        get_quarters(&r, o, "beads", NULL, jb->beads);
        get_quarters(&r, o, "captured", NULL, jb->captured);
        json_object *v = NULL;
        if (!r.rc && json_object_object_get_ex(o, "end_minus_begin_wt_percent", &v) &&
            (v == NULL || json_object_is_type(v, json_type_int) ||
             (json_object_is_type(v, json_type_double) && isfinite(json_object_get_double(v)))))
            jb->end_minus_begin_wt_percent = v ? json_object_get_double(v) : NAN;
        else if (!r.rc)
            r.rc = ms_error(MS_ERR_INPUT, "%s: job %lld has no 'end_minus_begin_wt_percent'",
                            path, j);
        jb->bead_steps = (unsigned long long)get_int(&r, o, "bead_steps", 0, INT64_MAX);
        /* (absent from the files of versions before it) */
        json_object *sm = NULL;
        jb->surface_misses = json_object_object_get_ex(o, "surface_misses", &sm)
                                 ? (unsigned long long)get_int(&r, o, "surface_misses", 0,
                                                               INT64_MAX)
                                 : 0;
        r.where = NULL;
        check_quarters(&r, where, "wt_percent", jb->wt_percent, 0, 100, 1, "a filler content");
        /* end - begin is quarter 4 - quarter 1 of the same job, as written
         * (17 digits: exact but for the last bit of the subtraction) */
        double q1 = jb->wt_percent[0], q4 = jb->wt_percent[MS_QUARTERS - 1];
        double want = q4 - q1, got = jb->end_minus_begin_wt_percent;
        if (!r.rc && (isnan(want) != isnan(got) ||
                      (!isnan(want) && !(fabs(got - want) <= 1e-9 * (1.0 + fabs(want))))))
            r.rc = ms_error(MS_ERR_INPUT, "%s: %s: 'end_minus_begin_wt_percent' = %g is not "
                            "quarter 4 - quarter 1 (%g - %g = %g)", path, where, got, q4, q1,
                            want);
        jb->done = !r.rc;
    }
    json_object_put(root);
    if (r.rc) {
        ms_sweep_free(s);
        return r.rc;
    }
    *out = s;
    return MS_OK;
}

/* The first line where two identities differ, for the message. */
static void first_difference(const char *a, const char *b, char *out, size_t n)
{
    while (*a && *a == *b) {
        const char *na = strchr(a, '\n'), *nb = strchr(b, '\n');
        size_t la = na ? (size_t)(na - a) : strlen(a), lb = nb ? (size_t)(nb - b) : strlen(b);
        if (la != lb || memcmp(a, b, la) != 0)
            break;
        a += la + (na ? 1 : 0);
        b += lb + (nb ? 1 : 0);
    }
    const char *ea = strchr(a, '\n'), *eb = strchr(b, '\n');
    snprintf(out, n, "'%.*s' against '%.*s'", (int)(ea ? ea - a : (long)strlen(a)), a,
             (int)(eb ? eb - b : (long)strlen(b)), b);
}

/* Is shard b the same campaign as shard a? MS_ERR_INPUT naming what differs. */
static int same_campaign(const struct ms_sweep *a, const char *pa, const struct ms_sweep *b,
                         const char *pb)
{
    if (strcmp(a->version, b->version))
        return ms_error(MS_ERR_INPUT, "%s (moldseg %s) and %s (moldseg %s): shards from different "
                        "moldseg versions", pa, a->version, pb, b->version);
    if (strcmp(a->name, b->name))
        return ms_error(MS_ERR_INPUT, "%s and %s: different campaigns ('%s' and '%s')", pa, pb,
                        a->name, b->name);
    if (a->first_seed != b->first_seed || a->seeds != b->seeds)
        return ms_error(MS_ERR_INPUT, "%s and %s: different seeds (%u from %lu, and %u from %lu)",
                        pa, pb, a->seeds, a->first_seed, b->seeds, b->first_seed);
    if (a->nshards != b->nshards)
        return ms_error(MS_ERR_INPUT, "%s and %s: shards of different splits (%u/%u and %u/%u)",
                        pa, pb, a->shard, a->nshards, b->shard, b->nshards);
    int axes_differ = a->naxes != b->naxes;
    for (size_t i = 0; !axes_differ && i < a->naxes; i++)
        axes_differ = strcmp(a->axes[i], b->axes[i]) != 0;
    if (axes_differ || a->ncases != b->ncases)
        return ms_error(MS_ERR_INPUT, "%s and %s: different cases (%zu and %zu, or other axes)",
                        pa, pb, a->ncases, b->ncases);
    for (size_t c = 0; c < a->ncases; c++) {
        const struct ms_sweep_case *x = &a->cases[c], *y = &b->cases[c];
        if (strcmp(x->label, y->label))
            return ms_error(MS_ERR_INPUT, "%s and %s: case %zu is '%s' and '%s'", pa, pb, c + 1,
                            x->label, y->label);
        /* what the merged table prints of a case: the same in every shard,
         * or the result would depend on the order of the files */
        if (strcmp(x->mixture, y->mixture) || x->rate_cm3_s != y->rate_cm3_s ||
            x->diameter_um != y->diameter_um || x->weight_percent != y->weight_percent)
            return ms_error(MS_ERR_INPUT, "%s and %s: case '%s' differs: mixture '%s' and '%s', "
                            "%g and %g cm3/s, %g and %g um, %g and %g wt%%", pa, pb, x->label,
                            x->mixture, y->mixture, x->rate_cm3_s, y->rate_cm3_s, x->diameter_um,
                            y->diameter_um, x->weight_percent, y->weight_percent);
        if (x->has_measured && y->has_measured && strcmp(x->measured_path, y->measured_path))
            return ms_error(MS_ERR_INPUT, "%s and %s: case '%s' is compared with different sheets "
                            "('%s' and '%s')", pa, pb, x->label, x->measured_path,
                            y->measured_path);
        if (strcmp(x->identity, y->identity)) {
            char d[1024];
            first_difference(x->identity, y->identity, d, sizeof d);
            return ms_error(MS_ERR_INPUT, "%s and %s: case '%s' has different scenes or exports: %s",
                            pa, pb, x->label, d);
        }
        const struct ms_burnoff_group *gx = &x->measured, *gy = &y->measured;
        if (x->has_measured != y->has_measured ||
            (x->has_measured &&
             (strcmp(gx->mixture, gy->mixture) || gx->rate_cm3_s != gy->rate_cm3_s ||
              memcmp(gx->count, gy->count, sizeof gx->count) ||
              memcmp(gx->mean_percent, gy->mean_percent, sizeof gx->mean_percent) ||
              memcmp(gx->sd_percent, gy->sd_percent, sizeof gx->sd_percent))))
            return ms_error(MS_ERR_INPUT, "%s and %s: case '%s' is compared with different sheets",
                            pa, pb, x->label);
    }
    return MS_OK;
}

int ms_sweep_merge(const char *const *paths, size_t n, struct ms_sweep **out)
{
    *out = NULL;
    if (n == 0)
        return ms_error(MS_ERR_INPUT, "merge: no shard files");
    struct ms_sweep **sh = calloc(n, sizeof *sh);
    if (!sh)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    int rc = MS_OK;
    for (size_t i = 0; !rc && i < n; i++)
        rc = read_shard(paths[i], &sh[i]);
    for (size_t i = 1; !rc && i < n; i++)
        rc = same_campaign(sh[0], paths[0], sh[i], paths[i]);
    /* each shard once, every shard there */
    unsigned N = rc ? 0 : sh[0]->nshards;
    size_t *who = rc ? NULL : calloc(N + 1, sizeof *who); /* shard -> file + 1 */
    if (!rc && !who)
        rc = ms_error(MS_ERR_NOMEM, "out of memory");
    for (size_t i = 0; !rc && i < n; i++) {
        unsigned k = sh[i]->shard;
        if (who[k])
            rc = ms_error(MS_ERR_INPUT, "%s and %s: both are shard %u/%u", paths[who[k] - 1],
                          paths[i], k, N);
        who[k] = i + 1;
    }
    if (!rc && n < N) {
        char missing[512] = "";
        size_t used = 0, listed = 0;
        for (unsigned k = 1; k <= N && used < sizeof missing - 32; k++)
            if (!who[k] && listed++ < 20)
                used += (size_t)snprintf(missing + used, sizeof missing - used, "%s%u/%u",
                                         listed > 1 ? ", " : "", k, N);
        rc = ms_error(MS_ERR_INPUT, "incomplete: %zu of %u shards given; missing shard%s %s%s", n,
                      N, N - n > 1 ? "s" : "", missing, N - n > 20 ? ", ..." : "");
    }
    /* each shard holds exactly its jobs */
    for (size_t i = 0; !rc && i < n; i++)
        for (size_t j = 0; !rc && j < sh[i]->njobs; j++) {
            int mine = j % N == sh[i]->shard - 1;
            if (mine != sh[i]->jobs[j].done)
                rc = ms_error(MS_ERR_INPUT, "%s (shard %u/%u): job %zu (case '%s', seed %lu) is %s",
                              paths[i], sh[i]->shard, N, j,
                              sh[i]->cases[sh[i]->jobs[j].case_index].label, sh[i]->jobs[j].seed,
                              mine ? "missing (an unfinished shard?)" : "not of this shard");
        }
    if (!rc) {
        struct ms_sweep *m = sh[0];
        sh[0] = NULL;
        for (size_t i = 1; i < n; i++)
            for (size_t j = 0; j < m->njobs; j++)
                if (sh[i]->jobs[j].done)
                    m->jobs[j] = sh[i]->jobs[j];
        m->shard = m->nshards = 0;
        *out = m;
    }
    for (size_t i = 0; i < n; i++)
        ms_sweep_free(sh[i]);
    free(sh);
    free(who);
    return rc;
}

/* ----------------------------------------------------------- the table */

/* Measured end - begin and its spread: quarter 4 - quarter 1 of the sheet's
 * means, sd sqrt(sd1^2 + sd4^2) (of one specimen's difference). */
static int measured_diff(const struct ms_sweep_case *c, double *mean, double *sd)
{
    const struct ms_burnoff_group *g = &c->measured;
    if (!c->has_measured || !g->count[0] || !g->count[MS_QUARTERS - 1])
        return 0;
    *mean = g->mean_percent[MS_QUARTERS - 1] - g->mean_percent[0];
    *sd = sqrt(g->sd_percent[0] * g->sd_percent[0] +
               g->sd_percent[MS_QUARTERS - 1] * g->sd_percent[MS_QUARTERS - 1]);
    return 1;
}

static int summaries(const struct ms_sweep *s, struct ms_sweep_summary **out)
{
    *out = calloc(s->ncases ? s->ncases : 1, sizeof **out);
    if (!*out)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    for (size_t c = 0; c < s->ncases; c++) {
        int rc = ms_sweep_summarise(s, c, &(*out)[c]);
        if (rc) {
            free(*out);
            *out = NULL;
            return rc;
        }
    }
    return MS_OK;
}

int ms_sweep_write_json(const struct ms_sweep *s, const char *path)
{
    struct ms_sweep_summary *sum;
    int rc = summaries(s, &sum);
    if (rc)
        return rc;
    json_object *root = json_object_new_object();
    json_object_object_add(root, "campaign", json_object_new_string(s->name));
    json_object_object_add(root, "moldseg_version", json_object_new_string(s->version));
    json_object_object_add(root, "first_seed", json_object_new_int64((int64_t)s->first_seed));
    json_object_object_add(root, "seeds", json_object_new_int64((int64_t)s->seeds));
    json_object *axes = json_object_new_array();
    for (size_t i = 0; i < s->naxes; i++)
        json_object_array_add(axes, json_object_new_string(s->axes[i]));
    json_object_object_add(root, "axes", axes);
    json_object *cases = json_object_new_array();
    for (size_t c = 0; c < s->ncases; c++) {
        const struct ms_sweep_case *cs = &s->cases[c];
        const struct ms_sweep_summary *u = &sum[c];
        json_object *o = json_object_new_object();
        json_object_object_add(o, "case", json_object_new_string(cs->label));
        json_object *al = json_object_new_object();
        for (size_t i = 0; i < s->naxes; i++)
            json_object_object_add(al, s->axes[i], json_object_new_string(s->case_axes[c][i]));
        json_object_object_add(o, "axes", al);
        json_object_object_add(o, "mixture", json_object_new_string(cs->mixture));
        json_object_object_add(o, "injection_rate_cm3_s", json_object_new_double(cs->rate_cm3_s));
        json_object_object_add(o, "diameter_um", json_object_new_double(cs->diameter_um));
        json_object_object_add(o, "weight_percent", json_object_new_double(cs->weight_percent));
        json_object_object_add(o, "seeds", json_object_new_int64((int64_t)u->seeds));
        json_object *qs = json_object_new_array();
        for (int q = 0; q < MS_QUARTERS; q++) {
            json_object *e = json_object_new_object();
            json_object_object_add(e, "quarter", json_object_new_int(q + 1));
            json_object_object_add(e, "wt_percent_mean", ms_json_number_or_null(u->wt_mean[q]));
            json_object_object_add(e, "wt_percent_sd", ms_json_number_or_null(u->wt_sd[q]));
            json_object_object_add(e, "beads", json_object_new_int64((int64_t)u->beads[q]));
            json_object_object_add(e, "captured", json_object_new_int64((int64_t)u->captured[q]));
            if (cs->has_measured && cs->measured.count[q]) {
                json_object_object_add(e, "measured_wt_percent", ms_json_number_or_null(cs->measured.mean_percent[q]));
                json_object_object_add(e, "measured_sd_wt_percent", ms_json_number_or_null(cs->measured.sd_percent[q]));
                json_object_object_add(e, "measured_samples",
                                       json_object_new_int64((int64_t)cs->measured.count[q]));
            }
            json_object_array_add(qs, e);
        }
        json_object_object_add(o, "quarters", qs);
        json_object_object_add(o, "end_minus_begin_wt_percent_mean", ms_json_number_or_null(u->diff_mean));
        json_object_object_add(o, "end_minus_begin_wt_percent_sd", ms_json_number_or_null(u->diff_sd));
        double md, msd;
        if (measured_diff(cs, &md, &msd)) {
            json_object_object_add(o, "measured_end_minus_begin_wt_percent", ms_json_number_or_null(md));
            json_object_object_add(o, "measured_end_minus_begin_sd_wt_percent", ms_json_number_or_null(msd));
        }
        if (u->has_comparison) {
            json_object_object_add(o, "rmse_wt_percent", ms_json_number_or_null(u->comparison.rmse_percent));
            json_object_object_add(o, "rmse_quarters",
                                   json_object_new_int64((int64_t)u->comparison.n_compared));
            json_object_object_add(o, "sheet", json_object_new_string(cs->measured_path));
        }
        json_object_array_add(cases, o);
    }
    json_object_object_add(root, "cases", cases);
    free(sum);
    return ms_json_write(root, path);
}

/* A number for the CSV table, empty where it is not defined. */
static void cell(char *buf, size_t n, const char *fmt, double v)
{
    if (isfinite(v))
        snprintf(buf, n, fmt, v);
    else
        buf[0] = '\0';
}

/* A CSV field, quoted where it holds a separator or a quote. */
static size_t csv_field(char *out, size_t n, const char *s)
{
    if (!strpbrk(s, ",\"\r\n"))
        return (size_t)snprintf(out, n, "%s", s);
    size_t k = 0;
    if (k < n)
        out[k] = '"';
    k++;
    for (; *s; s++) {
        if (*s == '"') {
            if (k < n)
                out[k] = '"';
            k++;
        }
        if (k < n)
            out[k] = *s;
        k++;
    }
    if (k < n)
        out[k] = '"';
    k++;
    if (k < n)
        out[k] = '\0';
    else if (n)
        out[n - 1] = '\0';
    return k;
}

int ms_sweep_write_csv(const struct ms_sweep *s, const char *path)
{
    struct ms_sweep_summary *sum;
    int rc = summaries(s, &sum);
    if (rc)
        return rc;
    size_t cap = 4096 + s->ncases * (2048 + s->naxes * 2 * MS_SWEEP_LABEL_MAX), used = 0;
    char *buf = malloc(cap);
    if (!buf) {
        free(sum);
        return ms_error(MS_ERR_NOMEM, "out of memory");
    }
#define PUT(...) (used += (size_t)snprintf(buf + used, used < cap ? cap - used : 0, __VA_ARGS__))
    PUT("case");
    for (size_t i = 0; i < s->naxes; i++) {
        char f[2 * 64 + 3];
        csv_field(f, sizeof f, s->axes[i]);
        PUT(",%s", f);
    }
    PUT(",mixture,injection_rate_cm3_s,diameter_um,weight_percent,seeds");
    for (int q = 1; q <= MS_QUARTERS; q++)
        PUT(",q%d_wt_percent,q%d_sd", q, q);
    PUT(",end_minus_begin_wt_percent,end_minus_begin_sd");
    for (int q = 1; q <= MS_QUARTERS; q++)
        PUT(",q%d_measured_wt_percent", q);
    PUT(",measured_end_minus_begin,rmse_wt_percent");
    for (int q = 1; q <= MS_QUARTERS; q++)
        PUT(",q%d_beads", q);
    PUT(",captured\n");
    for (size_t c = 0; c < s->ncases && used < cap; c++) {
        const struct ms_sweep_case *cs = &s->cases[c];
        const struct ms_sweep_summary *u = &sum[c];
        char f[2 * MS_SWEEP_LABEL_MAX + 3], a[64], b[64];
        csv_field(f, sizeof f, cs->label);
        PUT("%s", f);
        for (size_t i = 0; i < s->naxes; i++) {
            csv_field(f, sizeof f, s->case_axes[c][i]);
            PUT(",%s", f);
        }
        csv_field(f, sizeof f, cs->mixture);
        PUT(",%s,%g,%g,%g,%zu", f, cs->rate_cm3_s, cs->diameter_um, cs->weight_percent, u->seeds);
        for (int q = 0; q < MS_QUARTERS; q++) {
            cell(a, sizeof a, "%.4f", u->wt_mean[q]);
            cell(b, sizeof b, "%.4f", u->wt_sd[q]);
            PUT(",%s,%s", a, b);
        }
        cell(a, sizeof a, "%.4f", u->diff_mean);
        cell(b, sizeof b, "%.4f", u->diff_sd);
        PUT(",%s,%s", a, b);
        for (int q = 0; q < MS_QUARTERS; q++) {
            cell(a, sizeof a, "%.4f",
                 cs->has_measured && cs->measured.count[q] ? cs->measured.mean_percent[q] : NAN);
            PUT(",%s", a);
        }
        double md = NAN, msd;
        measured_diff(cs, &md, &msd);
        cell(a, sizeof a, "%.4f", md);
        cell(b, sizeof b, "%.4f", u->has_comparison ? u->comparison.rmse_percent : NAN);
        PUT(",%s,%s", a, b);
        size_t captured = 0;
        for (int q = 0; q < MS_QUARTERS; q++) {
            PUT(",%zu", u->beads[q]);
            captured += u->captured[q];
        }
        PUT(",%zu\n", captured);
    }
#undef PUT
    if (used >= cap)
        rc = ms_error(MS_ERR_RUN, "%s: results table too long", path);
    else
        rc = ms_output_write("output", path, buf, used);
    free(buf);
    free(sum);
    return rc;
}

void ms_sweep_print(const struct ms_sweep *s, FILE *out)
{
    fprintf(out, "campaign: %s (%zu cases x %u seed%s from %lu)\n", s->name, s->ncases, s->seeds,
            s->seeds == 1 ? "" : "s", s->first_seed);
    fprintf(out, "%-28s %9s %9s %9s %9s %14s %8s\n", "case", "q1 wt%", "q2 wt%", "q3 wt%",
            "q4 wt%", "end-begin", "RMSE");
    for (size_t c = 0; c < s->ncases; c++) {
        struct ms_sweep_summary u;
        if (ms_sweep_summarise(s, c, &u)) {
            fprintf(out, "%-28s %s\n", s->cases[c].label, "not run");
            continue;
        }
        fprintf(out, "%-28s", s->cases[c].label);
        for (int q = 0; q < MS_QUARTERS; q++) /* "-": a quarter the melt did not reach */
            if (isfinite(u.wt_mean[q]))
                fprintf(out, " %9.3f", u.wt_mean[q]);
            else
                fprintf(out, " %9s", "-");
        if (isfinite(u.diff_mean))
            fprintf(out, " %7.3f+-%5.3f", u.diff_mean, u.diff_sd);
        else
            fprintf(out, " %14s", "-");
        if (u.has_comparison)
            fprintf(out, " %8.4f\n", u.comparison.rmse_percent);
        else
            fprintf(out, " %8s\n", "-");
    }
    fprintf(out, "(wt%%: mean over seeds, '-' where the melt did not reach; end-begin: quarter "
                 "4 - quarter 1, mean +- sd over seeds; RMSE, Eq. 3: of the mean quarters "
                 "against the sheet)\n");
}

int ms_sweep_plot(const struct ms_sweep *s, const char *path)
{
    struct ms_sweep_summary *sum;
    int rc = summaries(s, &sum);
    if (rc)
        return rc;
    struct ms_plot_case *pc = calloc(s->ncases ? s->ncases : 1, sizeof *pc);
    if (!pc) {
        free(sum);
        return ms_error(MS_ERR_NOMEM, "out of memory");
    }
    size_t n = 0;
    for (size_t c = 0; c < s->ncases; c++) {
        if (!isfinite(sum[c].diff_mean))
            continue; /* a short shot: no end - begin to draw */
        struct ms_plot_case *p = &pc[n++];
        p->diameter_um = s->cases[c].diameter_um;
        p->content_wt_percent = s->cases[c].weight_percent;
        p->rate_cm3_s = s->cases[c].rate_cm3_s;
        p->diff_mean_wt_percent = sum[c].diff_mean;
        p->diff_spread_wt_percent = sum[c].diff_sd;
        p->has_measured = measured_diff(&s->cases[c], &p->measured_diff_wt_percent,
                                        &p->measured_diff_sd_wt_percent);
    }
    char title[MS_SWEEP_LABEL_MAX + 64];
    snprintf(title, sizeof title, "%s, %u seed%s", s->name, s->seeds, s->seeds == 1 ? "" : "s");
    rc = n ? ms_plot_campaign(path, title, pc, n)
           : ms_error(MS_ERR_INPUT, "%s: no case has an end - begin to plot (every run a short "
                                    "shot?)", path);
    free(pc);
    free(sum);
    return rc;
}
