/* moldseg — mesh nodes to the 2.5-D stations of the field cache: the flow
 * axis is the mesh's x (0 at the smallest x), nodes in a mid-width band of
 * y are used, nodes at the same x share a station; a mesh with thickness
 * (3-D) gives each node its layer from z. */
#include "io/io_private.h"

#include "io/frames_build.h"
#include "moldseg/error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>


int ms_reduce_mesh(const struct ms_mesh *m, double band_fraction, struct reduction *red,
                   const char *mesh_path)
{
    memset(red, 0, sizeof *red);
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (size_t i = 0; i < m->nnodes; i++)
        for (int a = 0; a < 3; a++) {
            lo[a] = fmin(lo[a], m->xyz[3 * i + a]);
            hi[a] = fmax(hi[a], m->xyz[3 * i + a]);
        }
    if (!(hi[0] > lo[0]))
        return ms_error(MS_ERR_INPUT, "%s: the mesh has no extent along x (the flow direction)",
                        mesh_path);
    double ymid = 0.5 * (lo[1] + hi[1]);
    red->band_m = (band_fraction > 0 ? band_fraction : 0.05) * (hi[1] - lo[1]);
    red->three_d = hi[2] - lo[2] > 1e-9;
    red->station = malloc(m->nnodes * sizeof *red->station);
    red->zeta = malloc(m->nnodes * sizeof *red->zeta);
    double *xs = malloc(m->nnodes * sizeof *xs);
    int rc = MS_OK;
    if (!red->station || !red->zeta || !xs) {
        rc = ms_error(MS_ERR_NOMEM, "out of memory");
        goto end;
    }
    size_t k = 0;
    for (size_t i = 0; i < m->nnodes; i++) {
        double dy = fabs(m->xyz[3 * i + 1] - ymid);
        red->zeta[i] = red->three_d ? 2.0 * (m->xyz[3 * i + 2] - 0.5 * (lo[2] + hi[2])) /
                                          (hi[2] - lo[2])
                                    : 0.0;
        if (dy <= red->band_m + 1e-12) {
            xs[k++] = m->xyz[3 * i] - lo[0];
            red->spread_m = fmax(red->spread_m, dy);
        }
    }
    red->used = k;
    if (k == 0) {
        rc = ms_error(MS_ERR_INPUT,
                      "%s: no mesh node lies in the mid-width band |y - %.6g mm| <= %.6g mm; "
                      "widen it with [export] band_percent",
                      mesh_path, ymid * 1e3, red->band_m * 1e3);
        goto end;
    }
    if ((rc = ms_unique_sorted(xs, k, 1e-9, &red->x, &red->nst)))
        goto end;
    for (size_t i = 0; i < m->nnodes; i++) {
        double dy = fabs(m->xyz[3 * i + 1] - ymid);
        red->station[i] =
            dy <= red->band_m + 1e-12 ? ms_grid_find(red->x, red->nst, m->xyz[3 * i] - lo[0], 1e-9)
                                      : -1;
    }
end:
    free(xs);
    if (rc)
        ms_reduction_clear(red); /* nothing half-made is left to the caller */
    return rc;
}

void ms_reduction_clear(struct reduction *r)
{
    free(r->x);
    free(r->station);
    free(r->zeta);
    memset(r, 0, sizeof *r);
}

