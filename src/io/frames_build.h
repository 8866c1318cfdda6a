/* moldseg — building station/layer frames from long-format rows (private).
 * Shared by the importers: every format ends up as rows of
 * (time, x, zeta, value[, second value]) before they become a grid. */
#ifndef MOLDSEG_FRAMES_BUILD_H
#define MOLDSEG_FRAMES_BUILD_H

#include "io/export_data.h"

struct ms_frame_row {
    double t_s, x_m, zeta;
    double a, b;         /* values; a >= MS_NO_VALUE_THRESHOLD: no value */
    long node;           /* node or element ID, for messages and duplicates */
    size_t line;         /* source line, for messages */
};

/* Build `out` from `n` rows given in non-decreasing time order. `layered`:
 * rows carry zeta (else one layer at zeta 0); `has_b`: the second value is
 * used. `file` names the source in messages. */
int ms_frames_build(const char *file, const struct ms_frame_row *rows, size_t n, int layered,
                    int has_b, struct ms_frames *out);

void ms_frames_clear(struct ms_frames *f);

/* Sorted distinct values of v[0..n) (merged within `tol`), written to a new
 * array (*out, *nout). 0 or MS_ERR_NOMEM. */
int ms_unique_sorted(const double *v, size_t n, double tol, double **out, size_t *nout);

/* Index of the entry of sorted `grid` within `tol` of `v`, or -1. */
long ms_grid_find(const double *grid, size_t n, double v, double tol);

#endif /* MOLDSEG_FRAMES_BUILD_H */
