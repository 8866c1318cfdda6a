/* moldseg — the size distribution of the filler: a sieve analysis as a
 * CSV file (from_um,to_um,percent per class), the same rows written
 * inline, and the one-class shorthand "from-to". Each row is checked
 * where it is read: the refusal names the file, line and value. */
#include "scene/psd.h"

#include "common/fileio.h"
#include "common/table.h"
#include "moldseg/error.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The percents of a distribution must add up to 100 within this (percent
 * points): a sieve analysis rounds each fraction to a tenth or so, and
 * losses on the sieves are a few tenths of a percent. */
#define PSD_SUM_TOLERANCE_PERCENT 0.5

/* [p, q) with blanks trimmed. */
static void trim(const char **p, const char **q)
{
    while (*p < *q && (**p == ' ' || **p == '\t' || **p == '\r'))
        (*p)++;
    while (*q > *p && ((*q)[-1] == ' ' || (*q)[-1] == '\t' || (*q)[-1] == '\r'))
        (*q)--;
}

/* The number [p, q) as `what` of `where`; 0 or -1 with the message. */
static int number(const char *p, const char *q, const char *what, const char *where, double *out,
                  char *msg, size_t n)
{
    trim(&p, &q);
    if (ms_parse_number_span(p, q, out) != 0) {
        snprintf(msg, n, "%s: %s = '%.*s': not a number", where, what, (int)(q - p), p);
        return -1;
    }
    return 0;
}

/* Class k (from, to in um, percent) checked and stored in s (percent as
 * it is; psd_finish makes the shares). */
static int add_class(struct ms_scene *s, double from, double to, double pc, const char *where,
                     char *msg, size_t n)
{
    if (from < 0 || to < 0) {
        snprintf(msg, n, "%s: %s_um = %g: a diameter cannot be negative", where,
                 from < 0 ? "from" : "to", from < 0 ? from : to);
        return -1;
    }
    if (!(from > 0)) {
        snprintf(msg, n, "%s: from_um = 0: a class needs its smallest diameter (for the pan, "
                         "the finest beads it holds)", where);
        return -1;
    }
    if (to < from) {
        snprintf(msg, n, "%s: to_um = %g is below from_um = %g: the bounds cross", where, to, from);
        return -1;
    }
    if (pc < 0) {
        snprintf(msg, n, "%s: percent = %g: cannot be negative", where, pc);
        return -1;
    }
    for (size_t k = 0; k < s->n_classes; k++) {
        const struct ms_size_class *c = &s->classes[k];
        double a = c->from_m * 1e6, b = c->to_m * 1e6;
        /* classes may touch (a sieve's mesh bounds both); an overlap would
         * put a bead in two */
        int overlap = (from < b && to > a) || (from == to && from == a && a == b);
        if (overlap) {
            snprintf(msg, n, "%s: %g-%g um overlaps the class %g-%g um of row %zu", where, from, to,
                     a, b, k + 1);
            return -1;
        }
    }
    if (s->n_classes == MS_SCENE_MAX_CLASSES) {
        snprintf(msg, n, "%s: more than %d size classes", where, MS_SCENE_MAX_CLASSES);
        return -1;
    }
    struct ms_size_class *c = &s->classes[s->n_classes++];
    c->from_m = from * 1e-6;
    c->to_m = to * 1e-6;
    c->share = pc; /* percent until psd_finish */
    return 0;
}

/* Percents to shares: they must add up to 100 within the tolerance, and
 * are then scaled to add up to 1. */
static int psd_finish(struct ms_scene *s, const char *where, char *msg, size_t n)
{
    if (s->n_classes == 0) {
        snprintf(msg, n, "%s: no size classes (expected rows from_um,to_um,percent)", where);
        return -1;
    }
    double sum = 0.0;
    for (size_t k = 0; k < s->n_classes; k++)
        sum += s->classes[k].share;
    if (!(fabs(sum - 100.0) <= PSD_SUM_TOLERANCE_PERCENT)) {
        snprintf(msg, n, "%s: the percents add up to %g, not 100 (within %g)", where, sum,
                 PSD_SUM_TOLERANCE_PERCENT);
        return -1;
    }
    for (size_t k = 0; k < s->n_classes; k++)
        s->classes[k].share /= sum;
    return 0;
}

/* One row "from,to,percent" (fields split at sep); `header`: the row may
 * be the header (its first field not a number): *skip set, nothing read. */
static int psd_row(struct ms_scene *s, const char *p, const char *q, char sep, const char *where,
                   int header, int *skip, char *msg, size_t n)
{
    const char *f[4];
    size_t nf = 0;
    f[nf++] = p;
    for (const char *c = p; c < q; c++)
        if (*c == sep) {
            if (nf == 3) {
                snprintf(msg, n, "%s: '%.*s': expected 3 fields from_um,to_um,percent", where,
                         (int)(q - p), p);
                return -1;
            }
            f[nf++] = c + 1;
        }
    if (nf != 3) {
        snprintf(msg, n, "%s: '%.*s': expected 3 fields from_um,to_um,percent", where, (int)(q - p),
                 p);
        return -1;
    }
    double v[3];
    const char *ends[3] = {f[1] - 1, f[2] - 1, q};
    static const char *const what[3] = {"from_um", "to_um", "percent"};
    *skip = 0;
    if (header) {
        const char *a = f[0], *b = ends[0];
        trim(&a, &b);
        if (ms_parse_number_span(a, b, &v[0]) != 0 && b - a == 7 && strncmp(a, "from_um", 7) == 0) {
            *skip = 1;
            return 0;
        }
    }
    for (int k = 0; k < 3; k++)
        if (number(f[k], ends[k], what[k], where, &v[k], msg, n))
            return -1;
    return add_class(s, v[0], v[1], v[2], where, msg, n);
}

int ms_psd_read_file(struct ms_scene *s, const char *path, char *msg, size_t n)
{
    size_t len;
    char *text = ms_file_read_all(path, &len);
    if (!text) {
        snprintf(msg, n, "%s: cannot read the size distribution file", path);
        return MS_ERR_IO;
    }
    s->n_classes = 0;
    int header = 1, rc = 0;
    size_t line = 0;
    char where[4200];
    for (const char *p = text; *p && !rc;) {
        const char *e = strchr(p, '\n');
        const char *q = e ? e : p + strlen(p);
        line++;
        snprintf(where, sizeof where, "%s:%zu", path, line);
        const char *a = p, *b = q;
        trim(&a, &b);
        if (a < b && *a != '#') {
            int skip = 0;
            rc = psd_row(s, a, b, ',', where, header, &skip, msg, n);
            header = 0;
        }
        p = e ? e + 1 : q;
    }
    free(text);
    if (!rc)
        rc = psd_finish(s, path, msg, n);
    if (rc)
        s->n_classes = 0;
    return rc ? MS_ERR_INPUT : MS_OK;
}

int ms_psd_read_inline(struct ms_scene *s, const char *value, char *msg, size_t n)
{
    /* "from-to:percent, ...": the file's rows with '-' and ':' */
    s->n_classes = 0;
    const char *p = value;
    char where[96];
    int rc = 0;
    for (size_t k = 1; *p && !rc; k++) {
        const char *e = strchr(p, ',');
        const char *q = e ? e : p + strlen(p), *dash = NULL, *colon = NULL;
        for (const char *c = p; c < q; c++) {
            if (*c == '-' && !dash && c > p)
                dash = c;
            if (*c == ':')
                colon = c;
        }
        snprintf(where, sizeof where, "[filler] psd_classes, class %zu", k);
        double from, to, pc;
        if (!dash || !colon || colon < dash) {
            snprintf(msg, n, "%s: '%.*s': expected FROM-TO:PERCENT (um, %%)", where, (int)(q - p), p);
            rc = -1;
        } else {
            rc = number(p, dash, "from_um", where, &from, msg, n) ||
                 number(dash + 1, colon, "to_um", where, &to, msg, n) ||
                 number(colon + 1, q, "percent", where, &pc, msg, n) ||
                 add_class(s, from, to, pc, where, msg, n);
        }
        p = e ? e + 1 : q;
    }
    if (!rc)
        rc = psd_finish(s, "[filler] psd_classes", msg, n);
    if (rc)
        s->n_classes = 0;
    return rc ? MS_ERR_INPUT : MS_OK;
}

int ms_psd_read_range(struct ms_scene *s, const char *value, char *msg, size_t n)
{
    const char *dash = strchr(value + (value[0] == '-'), '-');
    const char *end = value + strlen(value);
    const char *where = "[filler] diameter_range_um";
    double from, to;
    s->n_classes = 0;
    if (!dash) {
        snprintf(msg, n, "%s = '%s': expected FROM-TO (um), e.g. 125-250", where, value);
        return MS_ERR_INPUT;
    }
    if (number(value, dash, "from_um", where, &from, msg, n) ||
        number(dash + 1, end, "to_um", where, &to, msg, n) ||
        add_class(s, from, to, 100.0, where, msg, n) || psd_finish(s, where, msg, n)) {
        s->n_classes = 0;
        return MS_ERR_INPUT;
    }
    return MS_OK;
}

int ms_scene_read_psd(struct ms_scene *s, const char *path)
{
    char msg[4600];
    int rc = ms_psd_read_file(s, path, msg, sizeof msg);
    return rc ? ms_error(rc, "%s", msg) : MS_OK;
}
