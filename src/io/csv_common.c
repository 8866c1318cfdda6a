/* moldseg — what both CSV readers share (csv_private.h): our own tables
 * (csv_import.c) and the foreign ones (csv_foreign.c) give their fill
 * times as node points, made into stations here. It calls neither.
 */
#include "io/csv_private.h"

#include "moldseg/error.h"

#include <stdlib.h>
#include <string.h>

static int cmp_fill_point(const void *a, const void *b)
{
    const struct ms_fill_point *p = a, *q = b;
    return (p->x > q->x) - (p->x < q->x);
}

int ms_fill_from_points(struct ms_fill_point *nodes, size_t m, struct ms_station_series *out)
{
    qsort(nodes, m, sizeof *nodes, cmp_fill_point);
    out->x_m = malloc(m * sizeof *out->x_m);
    out->value = malloc(m * sizeof *out->value);
    if (!out->x_m || !out->value) {
        free(out->x_m);
        free(out->value);
        memset(out, 0, sizeof *out);
        return ms_error(MS_ERR_NOMEM, "out of memory");
    }
    /* Nodes at the same x (across the width or thickness) are averaged. */
    size_t k = 0;
    for (size_t i = 0; i < m;) {
        size_t j = i;
        double sum = 0;
        while (j < m && nodes[j].x - nodes[i].x <= 1e-9)
            sum += nodes[j++].t;
        out->x_m[k] = nodes[i].x;
        out->value[k] = sum / (double)(j - i);
        k++;
        i = j;
    }
    out->n = k;
    return MS_OK;
}
