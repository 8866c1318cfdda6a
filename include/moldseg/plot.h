/* moldseg — plots (PLplot, cairo driver): PNG or SVG, picked by the file's
 * extension (.png, .svg; any other is refused by name).
 *
 * Every plot is written whole or not at all: PLplot draws into a temporary
 * file in the destination's folder, renamed over the destination only when
 * the plot is complete. The destination is checked as ms_output_check
 * does (a directory, device or missing folder is refused; standard output
 * "-" too: a plot goes to a file).
 *
 * PNG plots are MS_PLOT_WIDTH_PX x MS_PLOT_HEIGHT_PX pixels; SVG plots
 * have the same size in points.
 *
 * NOT THREAD-SAFE: PLplot keeps global state. Each call opens its own
 * PLplot stream and ends it before it returns (so several plots in one
 * process work, one after the other), but two threads must not plot at
 * the same time, nor may the caller use PLplot itself during a call.
 */
#ifndef MOLDSEG_PLOT_H
#define MOLDSEG_PLOT_H

#include "moldseg/api.h"

#include <stddef.h>

#include "moldseg/report.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MS_PLOT_WIDTH_PX 1000
#define MS_PLOT_HEIGHT_PX 700

/* Filler content along the flow path of one run: x in mm (0: the gate),
 * wt% vertical. The quarter means (a bar over each quarter, a filled
 * circle at its middle) with +- their standard error over seeds as error
 * bars (none with one seed; the legend says which), the finer bins of
 * [numerics] bins as steps (when r->nprofile > 0), the measured burnoff
 * mean +- sd per quarter as open squares (when r->has_comparison; no bar
 * for a single specimen) and the nominal content as a dashed line.
 * Quarters the melt did not reach (wt% NAN) are left out.
 * Title: `title` (NULL: "Filler content along the flow path") over the
 * case's name r->name. MS_ERR_INPUT for a bad path or extension, no
 * filled quarter, or an infinite value; MS_ERR_IO when PLplot has no
 * cairo driver or the file cannot be written. */
MS_API int ms_plot_report(const struct ms_report *r, const char *path, const char *title);

/* The (x, zeta) content map (ms_report_content_map) as a shaded map:
 * each cell of the export's stations and layers coloured by its wt%
 * (blue low, white the middle, red high between the map's own lowest and
 * highest content), the cells not filled left white, the scale beside it.
 * .png or .svg by the extension; written whole or not at all. */
MS_API int ms_plot_content_map(const struct ms_content_map *m, const char *path,
                               const char *title);
/* Check a plot's destination before any work (what ms_plot_report and
 * ms_plot_campaign check again when they write): a .png or .svg name,
 * then as ms_output_check (`what` in the messages, not one of the n
 * `inputs`, `resolved` gets the path to write), not standard output, and
 * PLplot has the device. MS_ERR_INPUT (MS_ERR_IO: no device). */
MS_API int ms_plot_check_path(const char *what, const char *path, const char *const *inputs,
                              size_t n, char *resolved, size_t nres);

/* One case of a campaign (moldseg sweep). */
struct ms_plot_case {
    double diameter_um, content_wt_percent, rate_cm3_s;
    double diff_mean_wt_percent;   /* simulated end - begin (quarter 4 - 1) */
    double diff_spread_wt_percent; /* its spread over seeds (sd; 0: one seed) */
    int has_measured;
    double measured_diff_wt_percent, measured_diff_sd_wt_percent;
};

/* Begin-end difference (wt%) against injection rate (cm3/s; a log axis
 * when the rates span more than a factor 5, else linear): one line with
 * filled symbols and +- spread error bars per (bead size, content) pair,
 * in a colour and symbol of its own (legend "125 um, 25 wt%"); measured
 * differences (has_measured) as open symbols of the pair with +- sd bars
 * (none for sd 0). Cases come in any order; within a pair they are joined
 * in order of rate. Title: `title` (NULL: "End - begin difference against
 * injection rate"). MS_ERR_INPUT for n == 0, a non-finite value (named:
 * "cases[3].rate_cm3_s"), a rate, diameter or content that is not
 * positive, a negative spread or sd, or a bad path or extension. */
MS_API int ms_plot_campaign(const char *path, const char *title,
                            const struct ms_plot_case *cases, size_t n);

/* The objective of a fit along one parameter (moldseg fit): the points
 * (x, RMSE wt%) in order of x, the fitted value and its interval, the
 * RMSE there and at the interval's edge. */
struct ms_plot_fit_curve {
    const char *label;             /* the key */
    size_t n;
    const double *xy;              /* n pairs x, RMSE */
    int log_x;                     /* a log axis */
    double value, low, high, rmse, rmse_edge;
};

/* A fit's plot: one panel per parameter (its curve, the value as a line,
 * the interval and the edge RMSE dashed) and one of the simulated against
 * the measured quarters at the fitted values (`points`: n triples measured,
 * simulated, measured sd; the line of equality). MS_ERR_INPUT for no
 * curve, no point, a non-finite value, or a bad path. */
MS_API int ms_plot_fit(const char *path, const char *title, const struct ms_plot_fit_curve *curves, size_t ncurves, const double *points, size_t npoints);

#ifdef __cplusplus
}
#endif
#endif /* MOLDSEG_PLOT_H */
