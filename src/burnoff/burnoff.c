/* moldseg — burnoff sheets (Eq. 1) and per-quarter statistics. */
#include "moldseg/burnoff.h"

#include "common/table.h"
#include "moldseg/error.h"

#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

double ms_burnoff_phi(double m_cup, double m_sample_cup, double m_ash)
{
    return (m_ash - m_cup) / (m_sample_cup - m_cup) * 100.0;
}

void ms_burnoff_free(struct ms_burnoff *b)
{
    if (!b)
        return;
    free(b->rows);
    free(b->groups);
    free(b->skipped);
    free(b);
}

/* Column by name, accepting an optional "_g" unit suffix for masses; -2
 * (with a message) when both spellings are there. */
static int column(const struct ms_table *t, const char *name, int mass)
{
    int c = ms_table_find(t, name);
    if (mass) {
        char buf[64];
        snprintf(buf, sizeof buf, "%s_g", name);
        int g = ms_table_find(t, buf);
        if (c >= 0 && g >= 0) {
            ms_error(MS_ERR_INPUT, "%s:%zu: columns '%s' and '%s' both give %s: keep one",
                     ms_table_path(t), ms_table_header_line(t), ms_table_colname(t, (size_t)c),
                     ms_table_colname(t, (size_t)g), name);
            return -2;
        }
        if (c < 0)
            c = g;
    }
    return c;
}

static void copy_label(char *dst, const char *src)
{
    while (*src == ' ')
        src++;
    snprintf(dst, MS_BURNOFF_LABEL_MAX, "%s", src);
    size_t n = strlen(dst);
    while (n > 0 && (dst[n - 1] == ' ' || dst[n - 1] == '\r'))
        dst[--n] = '\0';
}

/* Validate one row; MS_OK or MS_ERR_INPUT with the message set. */
static int read_row(const struct ms_table *t, size_t r, const int col[8], struct ms_burnoff_row *row)
{
    const char *path = ms_table_path(t);
    memset(row, 0, sizeof *row);
    row->line = ms_table_row_line(t, r);
    copy_label(row->sample, ms_table_field(t, r, (size_t)col[0]));
    double q;
    int rc = ms_table_number(t, r, (size_t)col[1], &q);
    if (rc)
        return rc;
    if (q != floor(q) || q < 1 || q > MS_QUARTERS)
        return ms_error(MS_ERR_INPUT, "%s:%zu: column 'quarter': '%s' is not a quarter 1-4", path,
                        row->line, ms_table_field(t, r, (size_t)col[1]));
    row->quarter = (int)q;
    if ((rc = ms_table_number(t, r, (size_t)col[2], &row->m_cup_g)) ||
        (rc = ms_table_number(t, r, (size_t)col[3], &row->m_sample_cup_g)) ||
        (rc = ms_table_number(t, r, (size_t)col[4], &row->m_ash_g)))
        return rc;
    const char *mass_names[3] = {"m_cup", "m_sample_cup", "m_ash"};
    const double masses[3] = {row->m_cup_g, row->m_sample_cup_g, row->m_ash_g};
    for (int k = 0; k < 3; k++) /* a mass is positive (a cup weighs something) */
        if (!(masses[k] > 0))
            return ms_error(MS_ERR_INPUT, "%s:%zu: %s %g g is not a positive mass", path, row->line,
                            mass_names[k], masses[k]);
    if (!(row->m_sample_cup_g > row->m_cup_g))
        return ms_error(MS_ERR_INPUT, "%s:%zu: m_sample_cup %g g is not above m_cup %g g", path,
                        row->line, row->m_sample_cup_g, row->m_cup_g);
    if (row->m_ash_g < row->m_cup_g)
        return ms_error(MS_ERR_INPUT, "%s:%zu: m_ash %g g is below m_cup %g g", path, row->line,
                        row->m_ash_g, row->m_cup_g);
    row->phi_percent = ms_burnoff_phi(row->m_cup_g, row->m_sample_cup_g, row->m_ash_g);
    if (!(row->phi_percent >= 0 && row->phi_percent <= 100))
        return ms_error(MS_ERR_INPUT, "%s:%zu: filler content %.4g %% is outside 0-100 %%", path,
                        row->line, row->phi_percent);
    if (col[5] >= 0)
        copy_label(row->mixture, ms_table_field(t, r, (size_t)col[5]));
    row->rate_cm3_s = -1;
    if (col[6] >= 0 && !ms_table_is_empty(t, r, (size_t)col[6])) {
        if ((rc = ms_table_number(t, r, (size_t)col[6], &row->rate_cm3_s)))
            return rc;
        if (!(row->rate_cm3_s > 0))
            return ms_error(MS_ERR_INPUT, "%s:%zu: injection_rate_cm3_s %g is not positive", path,
                            row->line, row->rate_cm3_s);
    }
    return MS_OK;
}

static int group_stats(struct ms_burnoff *b)
{
    b->groups = calloc(b->nrows ? b->nrows : 1, sizeof *b->groups);
    double *vals = malloc((b->nrows ? b->nrows : 1) * sizeof *vals);
    if (!b->groups || !vals) {
        free(vals);
        return ms_error(MS_ERR_NOMEM, "out of memory");
    }
    for (size_t r = 0; r < b->nrows; r++) {
        const struct ms_burnoff_row *row = &b->rows[r];
        size_t g = 0;
        while (g < b->ngroups && !(strcmp(b->groups[g].mixture, row->mixture) == 0 &&
                                   b->groups[g].rate_cm3_s == row->rate_cm3_s))
            g++;
        if (g == b->ngroups) {
            strcpy(b->groups[g].mixture, row->mixture);
            b->groups[g].rate_cm3_s = row->rate_cm3_s;
            b->ngroups++;
        }
    }
    for (size_t g = 0; g < b->ngroups; g++) {
        struct ms_burnoff_group *gr = &b->groups[g];
        for (int q = 0; q < MS_QUARTERS; q++) {
            size_t n = 0;
            for (size_t r = 0; r < b->nrows; r++)
                if (b->rows[r].quarter == q + 1 && strcmp(b->rows[r].mixture, gr->mixture) == 0 &&
                    b->rows[r].rate_cm3_s == gr->rate_cm3_s)
                    vals[n++] = b->rows[r].phi_percent;
            gr->count[q] = n;
            gr->mean_percent[q] = n ? gsl_stats_mean(vals, 1, n) : NAN;
            gr->sd_percent[q] = n > 1 ? gsl_stats_sd(vals, 1, n) : NAN; /* one specimen */
        }
    }
    free(vals);
    return MS_OK;
}

int ms_burnoff_read(const char *path, int skip_bad, struct ms_burnoff **out)
{
    *out = NULL;
    struct ms_table *t = ms_table_read(path);
    if (!t)
        return MS_ERR_INPUT;
    static const char *const names[] = {"sample", "quarter", "m_cup", "m_sample_cup", "m_ash"};
    int col[8];
    for (int i = 0; i < 5; i++) {
        col[i] = column(t, names[i], i >= 2);
        if (col[i] == -2) {
            ms_table_free(t);
            return MS_ERR_INPUT;
        }
        if (col[i] < 0) {
            int rc = ms_error(MS_ERR_INPUT, "%s:%zu: no column '%s' in the header (need sample, "
                                            "quarter, m_cup, m_sample_cup, m_ash)",
                              path, ms_table_header_line(t), names[i]);
            ms_table_free(t);
            return rc;
        }
    }
    col[5] = column(t, "mixture", 0);
    col[6] = column(t, "injection_rate_cm3_s", 0);
    struct ms_burnoff *b = calloc(1, sizeof *b);
    size_t n = ms_table_nrows(t);
    if (b) {
        b->rows = malloc((n ? n : 1) * sizeof *b->rows);
        b->skipped = malloc((n ? n : 1) * sizeof *b->skipped);
    }
    if (!b || !b->rows || !b->skipped) {
        ms_burnoff_free(b);
        ms_table_free(t);
        return ms_error(MS_ERR_NOMEM, "out of memory");
    }
    int rc = MS_OK;
    for (size_t r = 0; r < n && rc == MS_OK; r++) {
        rc = read_row(t, r, col, &b->rows[b->nrows]);
        if (rc == MS_OK)
            b->nrows++;
        else if (rc == MS_ERR_INPUT && skip_bad) {
            snprintf(b->skipped[b->nskipped++], sizeof b->skipped[0], "%s", ms_error_message());
            rc = MS_OK;
        }
    }
    ms_table_free(t);
    if (rc == MS_OK && b->nrows == 0)
        rc = ms_error(MS_ERR_INPUT, "%s: no usable rows", path);
    if (rc == MS_OK)
        rc = group_stats(b);
    if (rc) {
        ms_burnoff_free(b);
        return rc;
    }
    *out = b;
    return MS_OK;
}

int ms_burnoff_select(const struct ms_burnoff *b, const char *path, const char *mixture,
                      double rate, const struct ms_burnoff_group **out)
{
    *out = NULL;
    if (b->ngroups == 1) {
        *out = &b->groups[0];
        return MS_OK;
    }
    size_t hits = 0;
    for (size_t g = 0; g < b->ngroups; g++) {
        const struct ms_burnoff_group *gr = &b->groups[g];
        if (mixture && mixture[0] && strcmp(gr->mixture, mixture) != 0)
            continue;
        if (rate > 0 && fabs(gr->rate_cm3_s - rate) > 1e-9 * rate)
            continue;
        *out = gr;
        hits++;
    }
    if (hits == 1)
        return MS_OK;
    *out = NULL;
    char list[1024] = "";
    for (size_t g = 0; g < b->ngroups && strlen(list) < sizeof list - 200; g++) {
        size_t len = strlen(list);
        snprintf(list + len, sizeof list - len, "%s'%s' at %g cm3/s", g ? ", " : "",
                 b->groups[g].mixture, b->groups[g].rate_cm3_s);
    }
    return ms_error(MS_ERR_INPUT,
                    "%s: %s of the sheet's groups match mixture '%s' and rate %g cm3/s (groups: "
                    "%s); set [case] mixture and [process] injection_rate_cm3_s, or --mixture/--rate",
                    path, hits ? "several" : "none", mixture ? mixture : "", rate, list);
}
