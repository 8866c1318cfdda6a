/* moldseg — the plot of a fit (plot.h, ms_plot_fit): the objective along
 * each parameter, and the fitted against the measured quarters. */
#include "moldseg/plot.h"

#include "plot/plot_private.h"

#include "moldseg/error.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static int check_fit(const struct ms_plot_fit_curve *c, size_t nc, const double *pts, size_t np)
{
    if (nc == 0 || np == 0 || !c || !pts)
        return ms_error(MS_ERR_INPUT, "plot: a fit's plot needs a curve and a point");
    for (size_t i = 0; i < nc; i++) {
        if (!(isfinite(c[i].value) && isfinite(c[i].low) && isfinite(c[i].high) &&
              isfinite(c[i].rmse) && isfinite(c[i].rmse_edge)))
            return ms_error(MS_ERR_INPUT, "plot: curves[%zu] (%s): a value that is not finite", i,
                            c[i].label);
        for (size_t k = 0; k < 2 * c[i].n; k++)
            if (!isfinite(c[i].xy[k]) || (c[i].log_x && k % 2 == 0 && !(c[i].xy[k] > 0)))
                return ms_error(MS_ERR_INPUT, "plot: curves[%zu] (%s): point %zu is not finite%s",
                                i, c[i].label, k / 2, c[i].log_x ? " and positive" : "");
    }
    for (size_t k = 0; k < 3 * np; k++)
        if (!isfinite(pts[k]))
            return ms_error(MS_ERR_INPUT, "plot: points[%zu] is not finite", k / 3);
    return MS_OK;
}

static double ax(const struct ms_plot_fit_curve *c, double x)
{
    return c->log_x ? log10(x) : x;
}

static void vline(double x, double y0, double y1, int style)
{
    PLFLT px[2] = {x, x}, py[2] = {y0, y1};
    pllsty(style);
    plline(2, px, py);
    pllsty(1);
}

static void hline(double x0, double x1, double y, int style)
{
    PLFLT px[2] = {x0, x1}, py[2] = {y, y};
    pllsty(style);
    plline(2, px, py);
    pllsty(1);
}

/* Panel k of n: its viewport (one row up to three panels, else two). */
static void panel(size_t k, size_t n)
{
    size_t cols = n <= 3 ? n : (n + 1) / 2, rows = n <= 3 ? 1 : 2;
    size_t col = k % cols, row = k / cols;
    double w = 0.96 / (double)cols, h = (rows == 1 ? 0.70 : 0.34);
    double x0 = 0.02 + (double)col * w, y1 = 0.86 - (double)row * (h + 0.10);
    plvpor(x0 + 0.10, x0 + w - 0.02, y1 - h, y1);
}

int ms_plot_fit(const char *path, const char *title, const struct ms_plot_fit_curve *curves,
                size_t ncurves, const double *points, size_t npoints)
{
    const char *what = "--plot";
    int rc = check_fit(curves, ncurves, points, npoints);
    if (rc)
        return rc;
    struct plot_file pf;
    if ((rc = ms_plot_open(&pf, what, path)))
        return rc;
    char buf[256];
    size_t npanels = ncurves + 1;
    for (size_t i = 0; i < ncurves; i++) {
        const struct ms_plot_fit_curve *c = &curves[i];
        double x0 = ax(c, c->low), x1 = ax(c, c->high), y0 = c->rmse, y1 = c->rmse_edge;
        ms_plot_grow(&x0, &x1, ax(c, c->value));
        for (size_t k = 0; k < c->n; k++) {
            ms_plot_grow(&x0, &x1, ax(c, c->xy[2 * k]));
            ms_plot_grow(&y0, &y1, c->xy[2 * k + 1]);
        }
        ms_plot_pad_range(&x0, &x1, 0.05, 1e-9 + 1e-6 * fabs(x0));
        ms_plot_pad_range(&y0, &y1, 0.08, 1e-3);
        panel(i, npanels);
        plwind(x0, x1, y0, y1);
        plcol0(C_GRID);
        plbox("g", 0, 0, "g", 0, 0);
        plcol0(C_FG);
        plbox(c->log_x ? "bclnst" : "bcnst", 0, 0, "bcnstv", 0, 0);
        ms_plot_text(buf, sizeof buf, c->label);
        pllab(buf, "RMSE (wt%)", "");
        plcol0(C_SIM);
        PLFLT px[2], py[2];
        for (size_t k = 0; k < c->n; k++) {
            if (k) {
                px[0] = ax(c, c->xy[2 * k - 2]);
                py[0] = c->xy[2 * k - 1];
                px[1] = ax(c, c->xy[2 * k]);
                py[1] = c->xy[2 * k + 1];
                plline(2, px, py);
            }
            ms_plot_marker(ax(c, c->xy[2 * k]), c->xy[2 * k + 1], 0, 1, 3.5);
        }
        plcol0(C_MEAS);
        vline(ax(c, c->value), y0, y1, 1);
        vline(ax(c, c->low), y0, y1, 2);
        vline(ax(c, c->high), y0, y1, 2);
        plcol0(C_NOMINAL);
        hline(x0, x1, c->rmse_edge, 2);
        plcol0(C_FG);
    }
    /* the fitted against the measured quarters */
    double lo = points[0], hi = points[0];
    for (size_t k = 0; k < npoints; k++) {
        ms_plot_grow(&lo, &hi, points[3 * k] - points[3 * k + 2]);
        ms_plot_grow(&lo, &hi, points[3 * k] + points[3 * k + 2]);
        ms_plot_grow(&lo, &hi, points[3 * k + 1]);
    }
    ms_plot_pad_range(&lo, &hi, 0.05, 1.0);
    panel(ncurves, npanels);
    plwind(lo, hi, lo, hi);
    plcol0(C_GRID);
    plbox("g", 0, 0, "g", 0, 0);
    plcol0(C_FG);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    pllab("measured quarter (wt%)", "simulated at the fit (wt%)", "");
    plcol0(C_NOMINAL);
    PLFLT dx[2] = {lo, hi}, dy[2] = {lo, hi};
    pllsty(2);
    plline(2, dx, dy);
    pllsty(1);
    plcol0(C_MEAS);
    for (size_t k = 0; k < npoints; k++) {
        PLFLT y = points[3 * k + 1], xl = points[3 * k] - points[3 * k + 2],
              xh = points[3 * k] + points[3 * k + 2];
        if (points[3 * k + 2] > 0)
            plerrx(1, &xl, &xh, &y);
        ms_plot_marker(points[3 * k], y, 1, 0, 4.0);
    }
    plcol0(C_FG);
    snprintf(buf, sizeof buf, "RMSE %.4g wt%% at the fit; dashed: the interval and its edge RMSE",
             curves[0].rmse);
    plvpor(0.08, 0.94, 0.16, 0.86); /* the titles over the whole page */
    plwind(0, 1, 0, 1);
    ms_plot_titles(&pf, title && title[0] ? title : "moldseg fit", buf);
    return ms_plot_close(&pf, what);
}
