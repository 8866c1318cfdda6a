/* moldseg — `inspect`: what an export file holds, for any of the formats.
 * The dispatcher: it picks the format, calls that importer's own reading
 * in inspect mode and counts the problems listed (io/problems.h); no
 * importer calls back into it. */
#include "common/fileio.h"
#include "moldseg/import.h"
#include "io/export_data.h"

#include "common/table.h"
#include "io/io_private.h"
#include "io/patran.h"
#include "io/xml_private.h"
#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- Moldflow XML: every dataset described, none stored --------------------- */

/* Describe every dataset of a Moldflow XML file (no mesh needed). */
static int inspect_xml(const char *path, FILE *out, struct ms_problems *P)
{
    struct ms_mesh none;
    memset(&none, 0, sizeof none);
    struct reduction red;
    memset(&red, 0, sizeof red);
    struct ms_import_options opt;
    memset(&opt, 0, sizeof opt);
    struct ms_export ex;
    memset(&ex, 0, sizeof ex);
    struct xml_ctx c;
    memset(&c, 0, sizeof c);
    c.mesh = &none;
    c.red = &red;
    c.opt = &opt;
    c.out = &ex;
    c.insp.out = out;
    c.insp.problems = P;
    fprintf(out, "%s: Moldflow XML results\n", path);
    int rc = ms_xml_parse(&c, path);
    free(c.insp.ids);
    free(c.insp.id_lines);
    ms_xml_accum_clear(&c.acc);
    ms_xml_reader_clear(&c.rd);
    return rc;
}

/* ---- the other formats ------------------------------------------------------- */

static int inspect_patran(const char *path, FILE *out)
{
    struct ms_mesh m;
    int rc = ms_patran_read(path, &m);
    if (rc)
        return rc;
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (size_t i = 0; i < m.nnodes; i++)
        for (int a = 0; a < 3; a++) {
            lo[a] = fmin(lo[a], m.xyz[3 * i + a]);
            hi[a] = fmax(hi[a], m.xyz[3 * i + a]);
        }
    size_t by_count[65] = {0};
    for (size_t e = 0; e < m.nelems; e++) {
        size_t k = m.eoff[e + 1] - m.eoff[e];
        by_count[k < 64 ? k : 64]++;
    }
    fprintf(out, "%s: Patran neutral mesh\n  %zu nodes (IDs %ld .. %ld), %zu elements", path,
            m.nnodes, m.id[0], m.id[m.nnodes - 1], m.nelems);
    for (size_t k = 1; k <= 64; k++)
        if (by_count[k])
            fprintf(out, ", %zu with %zu nodes", by_count[k], k);
    fprintf(out, "\n  x %g .. %g m, y %g .. %g m, z %g .. %g m (%s)\n", lo[0], hi[0], lo[1], hi[1],
            lo[2], hi[2], hi[2] - lo[2] > 1e-9 ? "3-D" : "midplane");
    ms_mesh_clear(&m);
    return MS_OK;
}

static int inspect_csv(const char *path, FILE *out, struct ms_problems *P)
{
    struct ms_table *t = ms_table_read(path);
    if (!t)
        return MS_ERR_INPUT;
    fprintf(out, "%s: CSV table, '%c' separated, %zu rows (header on line %zu)\n  columns:", path,
            ms_table_delimiter(t), ms_table_nrows(t), ms_table_header_line(t));
    for (size_t c = 0; c < ms_table_ncols(t); c++)
        fprintf(out, " %s", ms_table_colname(t, c));
    fprintf(out, "\n");
    for (size_t c = 0; c < ms_table_ncols(t); c++) {
        double lo = HUGE_VAL, hi = -HUGE_VAL, v;
        size_t numbers = 0, novalue = 0;
        for (size_t r = 0; r < ms_table_nrows(t); r++) {
            if (ms_parse_number(ms_table_field(t, r, c), ms_table_delimiter(t) == ';', &v))
                continue;
            if (v >= MS_NO_VALUE_THRESHOLD) {
                novalue++;
                continue;
            }
            numbers++;
            lo = fmin(lo, v);
            hi = fmax(hi, v);
        }
        if (numbers)
            fprintf(out, "  %-22s %g .. %g (%zu numbers, %zu \"no value\")\n",
                    ms_table_colname(t, c), lo, hi, numbers, novalue);
        else
            fprintf(out, "  %-22s text\n", ms_table_colname(t, c));
    }
    ms_table_free(t);
    ms_csv_check(path, P);
    return MS_OK;
}

int ms_inspect(const char *path, FILE *out)
{
    int rc0 = ms_input_check(path); /* a FIFO would block, /dev/zero never end */
    if (rc0)
        return rc0;
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return ms_file_open_error(path);
    fclose(fp);
    struct ms_problems P = {out, 0};
    int rc;
    if (ms_importer_h5.probe(path))
        rc = ms_h5_inspect(path, out, &P);
    else if (ms_xml_probe(path))
        rc = inspect_xml(path, out, &P);
    else if (ms_patran_probe(path))
        rc = inspect_patran(path, out);
    else
        rc = inspect_csv(path, out, &P);
    if (rc || !P.n)
        return rc;
    if (P.n > MS_PROBLEMS_LISTED)
        fprintf(out, "  ... and %zu more\n", P.n - MS_PROBLEMS_LISTED);
    return ms_error(MS_ERR_INPUT, "%s: %zu problem%s that run would refuse (listed above)", path,
                    P.n, P.n == 1 ? "" : "s");
}
