/* moldseg — burnoff grids (see burnoff/grid.h): their memory, their rows,
 * and a CSV table as one. The XLSX reader (xlsx.c) fills a grid through
 * ms_grid_add_row; neither it nor burnoff.c is called from here. */
#include "burnoff/grid.h"

#include "common/table.h"
#include "moldseg/error.h"

#include <stdlib.h>
#include <string.h>

void ms_grid_free(struct ms_grid *g)
{
    if (!g)
        return;
    for (size_t i = 0; i < g->ncols && g->names; i++)
        free(g->names[i]);
    free(g->names);
    free(g->col);
    for (size_t i = 0; i < g->nrows * g->ncols; i++)
        free(g->cells[i]);
    free(g->cells);
    free(g->rows);
    free(g->path);
    free(g->sheet);
    free(g);
}

int ms_grid_add_row(struct ms_grid *g, size_t row, size_t *index)
{
    size_t ncols1 = g->ncols ? g->ncols : 1;
    if ((g->nrows + 1) > MS_GRID_MAX_CELLS / ncols1)
        return ms_error(MS_ERR_INPUT, "%s: more than %u cells (%zu rows of %zu columns): not a "
                                      "burnoff sheet moldseg reads",
                        g->path, MS_GRID_MAX_CELLS, g->nrows + 1, g->ncols);
    if (g->nrows == g->cap_rows) {
        size_t cap = g->cap_rows ? 2 * g->cap_rows : 64;
        if (cap > MS_GRID_MAX_CELLS / ncols1)
            cap = MS_GRID_MAX_CELLS / ncols1; /* > nrows: checked above */
        size_t ncols = ncols1;
        char **cells = realloc(g->cells, cap * ncols * sizeof *cells);
        if (!cells)
            return ms_error(MS_ERR_NOMEM, "%s: out of memory", g->path);
        g->cells = cells;
        size_t *rows = realloc(g->rows, cap * sizeof *rows);
        if (!rows)
            return ms_error(MS_ERR_NOMEM, "%s: out of memory", g->path);
        g->rows = rows;
        g->cap_rows = cap;
    }
    size_t r = g->nrows++;
    for (size_t c = 0; c < g->ncols; c++)
        g->cells[r * g->ncols + c] = NULL;
    g->rows[r] = row;
    *index = r;
    return MS_OK;
}

int ms_grid_from_table(const struct ms_table *t, struct ms_grid **out)
{
    *out = NULL;
    int rc = MS_OK;
    struct ms_grid *g = calloc(1, sizeof *g);
    if (!g || !(g->path = strdup(ms_table_path(t))))
        goto nomem;
    g->decimal_comma = ms_table_delimiter(t) == ';';
    g->header_row = ms_table_header_line(t);
    g->ncols = ms_table_ncols(t);
    if (!(g->names = calloc(g->ncols ? g->ncols : 1, sizeof *g->names)))
        goto nomem;
    for (size_t c = 0; c < g->ncols; c++)
        if (!(g->names[c] = strdup(ms_table_colname(t, c))))
            goto nomem;
    for (size_t r = 0; r < ms_table_nrows(t); r++) {
        size_t k;
        if ((rc = ms_grid_add_row(g, ms_table_row_line(t, r), &k))) {
            ms_grid_free(g);
            return rc;
        }
        for (size_t c = 0; c < g->ncols; c++)
            if (!ms_table_is_empty(t, r, c) &&
                !(g->cells[k * g->ncols + c] = strdup(ms_table_field(t, r, c))))
                goto nomem;
    }
    *out = g;
    return MS_OK;
nomem:
    ms_grid_free(g);
    return ms_error(MS_ERR_NOMEM, "%s: out of memory", ms_table_path(t));
}
