/* moldseg — a burnoff sheet's rows and groups as JSON and CSV
 * (`moldseg burnoff --json/--csv`), written whole or not at all. */
#include "moldseg/burnoff.h"

#include "common/jsonout.h"
#include "moldseg/error.h"
#include "moldseg/output.h"

#include <json-c/json.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int ms_burnoff_write_json(const struct ms_burnoff *b, const char *source, const char *path)
{
    json_object *root = json_object_new_object();
    if (!root)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    json_object_object_add(root, "sheet_file", json_object_new_string(source ? source : ""));
    if (b->sheet[0])
        json_object_object_add(root, "sheet", json_object_new_string(b->sheet));
    json_object_object_add(root, "phi",
                           json_object_new_string("(m_ash - m_cup) / (m_sample_cup - m_cup) * "
                                                  "100 %, Eq. 1"));
    json_object *rows = json_object_new_array();
    for (size_t i = 0; i < b->nrows; i++) {
        const struct ms_burnoff_row *r = &b->rows[i];
        json_object *o = json_object_new_object();
        json_object_object_add(o, "row", json_object_new_int64((int64_t)r->line));
        json_object_object_add(o, "sample", json_object_new_string(r->sample));
        json_object_object_add(o, "quarter", json_object_new_int(r->quarter));
        json_object_object_add(o, "m_cup_g", json_object_new_double(r->m_cup_g));
        json_object_object_add(o, "m_sample_cup_g", json_object_new_double(r->m_sample_cup_g));
        json_object_object_add(o, "m_ash_g", json_object_new_double(r->m_ash_g));
        json_object_object_add(o, "phi_wt_percent", json_object_new_double(r->phi_percent));
        json_object_object_add(o, "mixture", json_object_new_string(r->mixture));
        json_object_object_add(o, "injection_rate_cm3_s",
                               r->rate_cm3_s > 0 ? json_object_new_double(r->rate_cm3_s) : NULL);
        json_object_array_add(rows, o);
    }
    json_object_object_add(root, "rows", rows);
    json_object *groups = json_object_new_array();
    for (size_t g = 0; g < b->ngroups; g++) {
        const struct ms_burnoff_group *gr = &b->groups[g];
        json_object *o = json_object_new_object();
        json_object_object_add(o, "mixture", json_object_new_string(gr->mixture));
        json_object_object_add(o, "injection_rate_cm3_s",
                               gr->rate_cm3_s > 0 ? json_object_new_double(gr->rate_cm3_s) : NULL);
        json_object *qs = json_object_new_array();
        for (int q = 0; q < MS_QUARTERS; q++) {
            json_object *qo = json_object_new_object();
            json_object_object_add(qo, "quarter", json_object_new_int(q + 1));
            json_object_object_add(qo, "mean_wt_percent",
                                   ms_json_number_or_null(gr->mean_percent[q]));
            json_object_object_add(qo, "sd_wt_percent", ms_json_number_or_null(gr->sd_percent[q]));
            json_object_object_add(qo, "n", json_object_new_int64((int64_t)gr->count[q]));
            json_object_array_add(qs, qo);
        }
        json_object_object_add(o, "quarters", qs);
        json_object_array_add(groups, o);
    }
    json_object_object_add(root, "groups", groups);
    json_object *skipped = json_object_new_array();
    for (size_t i = 0; i < b->nskipped; i++)
        json_object_array_add(skipped, json_object_new_string(b->skipped[i]));
    json_object_object_add(root, "skipped", skipped);
    return ms_json_write(root, path);
}

/* A CSV field: quoted when it holds the delimiter, a quote or a line end. */
static void csv_field(FILE *fp, const char *s)
{
    if (!strpbrk(s, ",\"\r\n")) {
        fputs(s, fp);
        return;
    }
    fputc('"', fp);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', fp);
        fputc(*s, fp);
    }
    fputc('"', fp);
}

int ms_burnoff_write_csv(const struct ms_burnoff *b, const char *path)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *fp = open_memstream(&buf, &len);
    if (!fp)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    fprintf(fp, "mixture,injection_rate_cm3_s,quarter,mean_wt_percent,sd_wt_percent,n\n");
    for (size_t g = 0; g < b->ngroups; g++) {
        const struct ms_burnoff_group *gr = &b->groups[g];
        for (int q = 0; q < MS_QUARTERS; q++) {
            if (!gr->count[q]) /* no specimen of this quarter */
                continue;
            csv_field(fp, gr->mixture);
            fputc(',', fp);
            if (gr->rate_cm3_s > 0)
                fprintf(fp, "%.17g", gr->rate_cm3_s);
            fprintf(fp, ",%d,%.17g,", q + 1, gr->mean_percent[q]);
            if (isfinite(gr->sd_percent[q])) /* empty: one specimen */
                fprintf(fp, "%.17g", gr->sd_percent[q]);
            fprintf(fp, ",%zu\n", gr->count[q]);
        }
    }
    if (fclose(fp) != 0 || !buf) {
        free(buf);
        return ms_error(MS_ERR_NOMEM, "out of memory");
    }
    int rc = ms_output_write("output", path, buf, len);
    free(buf);
    return rc;
}
