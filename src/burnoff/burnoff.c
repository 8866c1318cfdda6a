/* moldseg — burnoff sheets (Eq. 1) and per-quarter statistics. */
#include "common/fileio.h"
#include "moldseg/burnoff.h"

#include "burnoff/grid.h"
#include "burnoff/sheet.h"
#include "common/table.h"
#include "moldseg/error.h"

#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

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

static const char *cell(const struct ms_grid *g, size_t r, int c)
{
    const char *s = c >= 0 ? g->cells[r * g->ncols + (size_t)c] : NULL;
    return s ? s : "";
}

static int is_blank(const char *s)
{
    while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n')
        s++;
    return *s == '\0';
}

/* Compare ignoring case and surrounding blanks of `have`. */
static int name_equals(const char *have, const char *want)
{
    while (*have == ' ' || *have == '\t')
        have++;
    size_t n = strlen(have);
    while (n > 0 && (have[n - 1] == ' ' || have[n - 1] == '\t' || have[n - 1] == '\r' ||
                     have[n - 1] == '\n'))
        n--;
    return n == strlen(want) && strncasecmp(have, want, n) == 0;
}

static int grid_find(const struct ms_grid *g, const char *name)
{
    for (size_t i = 0; i < g->ncols; i++)
        if (name_equals(g->names[i], name))
            return (int)i;
    return -1;
}

/* ---- locations: FILE:LINE for CSV; FILE: Sheet1!C7 or FILE: Sheet1 row 7 */

static void loc_row(const struct ms_grid *g, size_t row, char *buf, size_t n)
{
    if (!g->sheet) {
        snprintf(buf, n, "%s:%zu", g->path, row);
        return;
    }
    char ref[300];
    ms_xlsx_sheet_ref(g->sheet, ref, sizeof ref);
    snprintf(buf, n, "%s: %s row %zu", g->path, ref, row);
}

static void loc_cell(const struct ms_grid *g, size_t r, int c, char *buf, size_t n)
{
    if (!g->sheet || c < 0) {
        loc_row(g, g->rows[r], buf, n);
        return;
    }
    char ref[300], letters[8];
    ms_xlsx_sheet_ref(g->sheet, ref, sizeof ref);
    ms_xlsx_col_letters(g->col[c], letters);
    snprintf(buf, n, "%s: %s!%s%zu", g->path, ref, letters, g->rows[r]);
}

/* The required columns: sample, quarter and the masses, these with an
 * optional "_g" unit suffix. */
static const char *const required[] = {"sample", "quarter", "m_cup", "m_sample_cup", "m_ash"};
#define NREQUIRED 5

static int header_score(const char *const *texts, size_t n)
{
    int score = 0;
    for (int i = 0; i < NREQUIRED; i++) {
        char g[64];
        snprintf(g, sizeof g, "%s_g", required[i]);
        for (size_t k = 0; k < n; k++)
            if (texts[k] &&
                (name_equals(texts[k], required[i]) || (i >= 2 && name_equals(texts[k], g)))) {
                score++;
                break;
            }
    }
    return score;
}

/* Column by name, accepting an optional "_g" unit suffix for masses; -2
 * (with a message) when both spellings are there. */
static int column(const struct ms_grid *g, const char *name, int mass)
{
    int c = grid_find(g, name);
    if (mass) {
        char buf[64];
        snprintf(buf, sizeof buf, "%s_g", name);
        int k = grid_find(g, buf);
        if (c >= 0 && k >= 0) {
            char loc[1400];
            loc_row(g, g->header_row, loc, sizeof loc);
            ms_error(MS_ERR_INPUT, "%s: columns '%s' and '%s' both give %s: keep one", loc,
                     g->names[c], g->names[k], name);
            return -2;
        }
        if (c < 0)
            c = k;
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

/* The number in cell (r, c), a `what` (mass, quarter 1-4, rate) of column
 * `c`, in `unit` (NULL: none). */
static int number(const struct ms_grid *g, size_t r, int c, const char *what, const char *unit,
                  double *out)
{
    const char *text = cell(g, r, c);
    char loc[1400], u[64] = "";
    if (unit)
        snprintf(u, sizeof u, ", %s", unit);
    int rc = ms_parse_number(text, g->decimal_comma, out);
    if (rc == 0)
        return MS_OK;
    loc_cell(g, r, c, loc, sizeof loc);
    if (is_blank(text))
        return ms_error(MS_ERR_INPUT, "%s: empty value, not a %s (column '%s'%s)", loc, what,
                        g->names[c], u);
    return ms_error(MS_ERR_INPUT, "%s: '%s' is not a %s%s (column '%s'%s)", loc, text,
                    rc == -2 ? "finite " : "", what, g->names[c], u);
}

/* The heaviest weighing a row may hold (g): an analytical balance's
 * capacity is typically 100-500 g; a crucible with its specimen, tens. */
#define MAX_MASS_G 1000.0

/* Validate one row; MS_OK or MS_ERR_INPUT with the message set. */
static int read_row(const struct ms_grid *g, size_t r, const int col[8], struct ms_burnoff_row *row)
{
    char loc[1400];
    memset(row, 0, sizeof *row);
    row->line = g->rows[r];
    copy_label(row->sample, cell(g, r, col[0]));
    double q;
    int rc = number(g, r, col[1], "quarter 1-4", NULL, &q);
    if (rc)
        return rc;
    if (q != floor(q) || q < 1 || q > MS_QUARTERS) {
        loc_cell(g, r, col[1], loc, sizeof loc);
        return ms_error(MS_ERR_INPUT, "%s: '%s' is not a quarter 1-4 (column '%s')", loc,
                        cell(g, r, col[1]), g->names[col[1]]);
    }
    row->quarter = (int)q;
    if ((rc = number(g, r, col[2], "mass", "grams", &row->m_cup_g)) ||
        (rc = number(g, r, col[3], "mass", "grams", &row->m_sample_cup_g)) ||
        (rc = number(g, r, col[4], "mass", "grams", &row->m_ash_g)))
        return rc;
    const char *mass_names[3] = {"m_cup", "m_sample_cup", "m_ash"};
    const double masses[3] = {row->m_cup_g, row->m_sample_cup_g, row->m_ash_g};
    for (int k = 0; k < 3; k++) { /* a mass is positive (a cup weighs something) */
        if (!(masses[k] > 0)) {
            loc_cell(g, r, col[2 + k], loc, sizeof loc);
            return ms_error(MS_ERR_INPUT, "%s: %s %g g is not a positive mass", loc,
                            mass_names[k], masses[k]);
        }
        /* a burnoff crucible with its specimen weighs tens of grams, on an
         * analytical balance of a few hundred grams' capacity: above
         * MAX_MASS_G it is a typing error (kg, mg) or a damaged cell */
        if (masses[k] > MAX_MASS_G) {
            loc_cell(g, r, col[2 + k], loc, sizeof loc);
            return ms_error(MS_ERR_INPUT, "%s: %s %g g is more than a burnoff crucible and its "
                            "specimen weigh (at most %g g: grams, not milligrams?)", loc,
                            mass_names[k], masses[k], MAX_MASS_G);
        }
    }
    if (!(row->m_sample_cup_g > row->m_cup_g)) {
        loc_cell(g, r, col[3], loc, sizeof loc);
        return ms_error(MS_ERR_INPUT, "%s: m_sample_cup %g g is not above m_cup %g g", loc,
                        row->m_sample_cup_g, row->m_cup_g);
    }
    if (row->m_ash_g < row->m_cup_g) {
        loc_cell(g, r, col[4], loc, sizeof loc);
        return ms_error(MS_ERR_INPUT, "%s: m_ash %g g is below m_cup %g g", loc, row->m_ash_g,
                        row->m_cup_g);
    }
    row->phi_percent = ms_burnoff_phi(row->m_cup_g, row->m_sample_cup_g, row->m_ash_g);
    if (!(row->phi_percent >= 0 && row->phi_percent <= 100)) {
        loc_row(g, row->line, loc, sizeof loc);
        return ms_error(MS_ERR_INPUT, "%s: filler content %.4g %% is outside 0-100 %%", loc,
                        row->phi_percent);
    }
    if (col[5] >= 0)
        copy_label(row->mixture, cell(g, r, col[5]));
    row->rate_cm3_s = -1;
    if (col[6] >= 0 && !is_blank(cell(g, r, col[6]))) {
        if ((rc = number(g, r, col[6], "rate", "cm3/s", &row->rate_cm3_s)))
            return rc;
        if (!(row->rate_cm3_s > 0)) {
            loc_cell(g, r, col[6], loc, sizeof loc);
            return ms_error(MS_ERR_INPUT, "%s: injection_rate_cm3_s %g is not positive", loc,
                            row->rate_cm3_s);
        }
    }
    return MS_OK;
}

/* Rows in the order of (quarter, masses, line): a duplicated row lands
 * next to its original. */
static const struct ms_burnoff_row *sort_rows;
static int by_weighing(const void *pa, const void *pb)
{
    const struct ms_burnoff_row *a = &sort_rows[*(const size_t *)pa],
                                *b = &sort_rows[*(const size_t *)pb];
    if (a->quarter != b->quarter)
        return a->quarter < b->quarter ? -1 : 1;
    const double x[3] = {a->m_cup_g, a->m_sample_cup_g, a->m_ash_g},
                 y[3] = {b->m_cup_g, b->m_sample_cup_g, b->m_ash_g};
    for (int k = 0; k < 3; k++)
        if (x[k] != y[k])
            return x[k] < y[k] ? -1 : 1;
    return a->line < b->line ? -1 : a->line > b->line;
}

/* (sample, quarter, group, line): a specimen listed twice lands next to
 * itself. */
static int by_specimen(const void *pa, const void *pb)
{
    const struct ms_burnoff_row *a = &sort_rows[*(const size_t *)pa],
                                *b = &sort_rows[*(const size_t *)pb];
    int c = strcmp(a->sample, b->sample);
    if (!c && a->quarter != b->quarter)
        c = a->quarter < b->quarter ? -1 : 1;
    if (!c)
        c = strcmp(a->mixture, b->mixture);
    if (!c && a->rate_cm3_s != b->rate_cm3_s)
        c = a->rate_cm3_s < b->rate_cm3_s ? -1 : 1;
    return c ? c : a->line < b->line ? -1 : a->line > b->line;
}

/* A specimen counted twice moves its quarter's mean towards it and
 * shrinks the sd as if it were two measurements: a row that repeats
 * another's three weighings (a copied row; two specimens weighing the same
 * to 0.1 mg in all three is not credible), or a sample label given twice
 * for one quarter of one group, is refused, naming both rows. Not skipped
 * by --skip-bad-rows: which of the two is right is not known. */
static int refuse_duplicates(const struct ms_grid *g, const struct ms_burnoff *b)
{
    if (b->nrows < 2)
        return MS_OK;
    size_t *ix = malloc(b->nrows * sizeof *ix);
    if (!ix)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    int rc = MS_OK;
    sort_rows = b->rows;
    for (int pass = 0; pass < 2 && !rc; pass++) {
        for (size_t i = 0; i < b->nrows; i++)
            ix[i] = i;
        qsort(ix, b->nrows, sizeof *ix, pass == 0 ? by_weighing : by_specimen);
        size_t first = 0, second = 0; /* the earliest repeat: a message that does not depend on sorting */
        for (size_t i = 1; i < b->nrows; i++) {
            const struct ms_burnoff_row *x = &b->rows[ix[i - 1]], *y = &b->rows[ix[i]];
            int same = pass == 0 ? x->quarter == y->quarter && x->m_cup_g == y->m_cup_g &&
                                       x->m_sample_cup_g == y->m_sample_cup_g &&
                                       x->m_ash_g == y->m_ash_g
                                 : x->sample[0] && !strcmp(x->sample, y->sample) &&
                                       x->quarter == y->quarter && !strcmp(x->mixture, y->mixture) &&
                                       x->rate_cm3_s == y->rate_cm3_s;
            if (same && (!second || y->line < second)) {
                first = x->line;
                second = y->line;
            }
        }
        if (second) {
            char loc[1400];
            loc_row(g, second, loc, sizeof loc);
            rc = ms_error(MS_ERR_INPUT, pass == 0
                          ? "%s: repeats the weighings of row %zu (the same quarter, m_cup, "
                            "m_sample_cup and m_ash): a copied row would count one specimen "
                            "twice; remove one"
                          : "%s: the same specimen as row %zu (sample label, quarter and group): "
                            "it would count twice; remove one or give each specimen its own "
                            "label", loc, first);
        }
    }
    free(ix);
    return rc;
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

/* The rows of a grid, validated and grouped. */
static int read_grid(const struct ms_grid *g, int skip_bad, struct ms_burnoff **out)
{
    int col[8];
    for (int i = 0; i < NREQUIRED; i++) {
        col[i] = column(g, required[i], i >= 2);
        if (col[i] == -2)
            return MS_ERR_INPUT;
        if (col[i] < 0) {
            char loc[1400];
            loc_row(g, g->header_row, loc, sizeof loc);
            return ms_error(MS_ERR_INPUT, "%s: no column '%s' in the header (need sample, "
                                          "quarter, m_cup, m_sample_cup, m_ash%s)",
                            loc, required[i],
                            g->sheet ? "; the header is the first row that has them all" : "");
        }
    }
    col[5] = column(g, "mixture", 0);
    col[6] = column(g, "injection_rate_cm3_s", 0);
    struct ms_burnoff *b = calloc(1, sizeof *b);
    size_t n = g->nrows;
    if (b) {
        b->rows = malloc((n ? n : 1) * sizeof *b->rows);
        b->skipped = malloc((n ? n : 1) * sizeof *b->skipped);
        if (g->sheet)
            snprintf(b->sheet, sizeof b->sheet, "%s", g->sheet);
    }
    if (!b || !b->rows || !b->skipped) {
        ms_burnoff_free(b);
        return ms_error(MS_ERR_NOMEM, "out of memory");
    }
    int rc = MS_OK;
    for (size_t r = 0; r < n && rc == MS_OK; r++) {
        rc = read_row(g, r, col, &b->rows[b->nrows]);
        if (rc == MS_OK)
            b->nrows++;
        else if (rc == MS_ERR_INPUT && skip_bad) {
            snprintf(b->skipped[b->nskipped++], sizeof b->skipped[0], "%s", ms_error_message());
            rc = MS_OK;
        }
    }
    if (rc == MS_OK && b->nrows == 0) {
        char ref[300];
        if (g->sheet)
            ms_xlsx_sheet_ref(g->sheet, ref, sizeof ref);
        rc = ms_error(MS_ERR_INPUT, "%s%s%s: no usable rows", g->path, g->sheet ? ": sheet " : "",
                      g->sheet ? ref : "");
    }
    if (rc == MS_OK)
        rc = refuse_duplicates(g, b);
    if (rc == MS_OK)
        rc = group_stats(b);
    if (rc) {
        ms_burnoff_free(b);
        return rc;
    }
    *out = b;
    return MS_OK;
}

int ms_burnoff_read_sheet(const char *path, const char *sheet, int skip_bad,
                          struct ms_burnoff **out)
{
    *out = NULL;
    struct ms_grid *g = NULL;
    int rc;
    if ((rc = ms_input_check(path))) /* a FIFO would block, a device never end */
        return rc;
    if (ms_xlsx_is_workbook(path)) {
        if ((rc = ms_xlsx_read_grid(path, sheet, header_score, NREQUIRED, &g)))
            return rc;
    } else {
        if (sheet)
            return ms_error(MS_ERR_INPUT, "%s: --sheet %s: a CSV sheet has no sheets (the option "
                                          "is for .xlsx workbooks)",
                            path, sheet);
        struct ms_table *t = ms_table_read(path);
        if (!t)
            return MS_ERR_INPUT;
        rc = ms_grid_from_table(t, &g);
        ms_table_free(t);
        if (rc)
            return rc;
    }
    rc = read_grid(g, skip_bad, out);
    ms_grid_free(g);
    return rc;
}

int ms_burnoff_read(const char *path, int skip_bad, struct ms_burnoff **out)
{
    return ms_burnoff_read_sheet(path, NULL, skip_bad, out);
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
