/* moldseg — what the plot module's files share (private): the palette's
 * indices, a plot's file and stream, and the drawing helpers of plot.c. */
#ifndef MOLDSEG_PLOT_PRIVATE_H
#define MOLDSEG_PLOT_PRIVATE_H

#include "moldseg/output.h"

#include <limits.h>
#include <plplot.h>
#include <stddef.h>

/* cmap0 indices */
enum { C_BG = 0, C_FG = 1, C_GRID = 2, C_SIM = 3, C_PROFILE = 4, C_MEAS = 5, C_NOMINAL = 6,
       C_SERIES = 7 };
#define NSERIES_COLOURS 9

struct plot_file {
    char path[PATH_MAX];   /* the destination (resolved) */
    ms_output *out;        /* the temporary file PLplot writes */
    const char *device;    /* pngcairo, svgcairo */
    char title[1024];      /* an SVG's <title> (cairo draws text as glyph outlines) */
    PLINT old_stream, stream;
};

/* Check the destination, create the temporary file, open a PLplot stream
 * on it (white page, the palette, the page size). */
int ms_plot_open(struct plot_file *pf, const char *what, const char *path);
/* End the stream and put the file in place (or remove it). */
int ms_plot_close(struct plot_file *pf, const char *what);
/* End the stream and remove its file (a plot that could not be drawn). */
void ms_plot_abort(struct plot_file *pf);
/* Text for PLplot: its escape character '#' doubled. */
void ms_plot_text(char *out, size_t n, const char *in);
/* Title (bigger) and a second line under it (may be empty). */
void ms_plot_titles(struct plot_file *pf, const char *title, const char *subtitle);
/* Range [lo, hi] padded by frac of its span; a span of at least min_span. */
void ms_plot_pad_range(double *lo, double *hi, double frac, double min_span);
/* [lo, hi] grown to hold v (a finite one). */
void ms_plot_grow(double *lo, double *hi, double v);
/* A marker (0 circle, 1 square, 2 triangle up, 3 diamond, 4 triangle
 * down), half-width `size` pixels. */
void ms_plot_marker(double x, double y, int shape, int filled, double size);
void ms_plot_error_bar(double x, double lo, double hi);

#endif /* MOLDSEG_PLOT_PRIVATE_H */
