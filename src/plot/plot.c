/* moldseg — plots with PLplot (cairo driver: pngcairo, svgcairo).
 *
 * PLplot calls exit() on its own errors (plexit), so everything that could
 * make it fail is checked here first: the data, the extension, the
 * destination (ms_output_check), the driver (plgDevs), and the temporary
 * file it writes to (created and opened here, in the destination's
 * folder, and handed over with plsfile). Each plot
 * gets a stream of its own (plmkstrm ... plend1), the caller's current
 * stream is restored afterwards. */
#include "moldseg/plot.h"

#include "plot/plot_private.h"

#include "moldseg/error.h"
#include "moldseg/output.h"

#include <libxml/parser.h>
#include <libxml/tree.h>
#include <plplot.h>

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

static const int palette[C_SERIES + NSERIES_COLOURS][3] = {
    {255, 255, 255}, {0, 0, 0},     {190, 190, 190}, {0, 90, 170},  {86, 160, 220},
    {213, 94, 0},    {90, 90, 90},
    /* series (Okabe-Ito, without its yellow, then a dark red and a purple:
     * the nine bead size x content series of the published study each a
     * colour of its own) */
    {0, 114, 178},   {213, 94, 0},  {0, 158, 115},   {204, 121, 167}, {230, 159, 0},
    {86, 180, 233},  {0, 0, 0},     {150, 30, 45},   {110, 60, 160}};

/* filled / open symbol pairs (UTF-8, drawn as text by cairo) */
#define NSYMBOLS 5
static const char *const sym_filled[NSYMBOLS] = {"●", "■", "▲", "◆", "▼"};
static const char *const sym_open[NSYMBOLS] = {"○", "□", "△", "◇", "▽"};

/* "pngcairo" or "svgcairo" from the extension; NULL: refused. */
static const char *device_of(const char *path)
{
    const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
    if (!dot || (slash && dot < slash))
        return NULL;
    if (strcasecmp(dot, ".png") == 0)
        return "pngcairo";
    if (strcasecmp(dot, ".svg") == 0)
        return "svgcairo";
    return NULL;
}

static int device_available(const char *device)
{
    static int known = -1; /* the driver list is read once (PLplot builds it) */
    static int have_png, have_svg;
    if (known < 0) {
        const char *menu_list[256], *name_list[256];
        const char **menus = menu_list, **names = name_list;
        int n = 256;
        plgDevs(&menus, &names, &n);
        for (int i = 0; i < n; i++) {
            have_png |= names[i] && strcmp(names[i], "pngcairo") == 0;
            have_svg |= names[i] && strcmp(names[i], "svgcairo") == 0;
        }
        known = 1;
    }
    return strcmp(device, "pngcairo") == 0 ? have_png : have_svg;
}

int ms_plot_check_path(const char *what, const char *path, const char *const *inputs, size_t n,
                       char *resolved, size_t nres)
{
    if (!path)
        return ms_error(MS_ERR_INPUT, "%s: no file name", what);
    const char *device = device_of(path);
    if (!device)
        return ms_error(MS_ERR_INPUT, "%s %s: a plot is a .png or .svg file (the extension picks "
                        "the format)", what, path);
    int rc = ms_output_check(what, path, inputs, n, resolved, nres);
    if (rc)
        return rc;
    if (strcmp(resolved, "-") == 0)
        return ms_error(MS_ERR_INPUT, "%s -: a plot cannot go to standard output; give a file",
                        what);
    if (!device_available(device))
        return ms_error(MS_ERR_IO, "%s %s: PLplot has no %s device (Debian package "
                        "plplot-driver-cairo)", what, path, device);
    return MS_OK;
}

/* Check the destination, create the temporary file, open a PLplot stream
 * on it (white page, the palette, the page size). */
int ms_plot_open(struct plot_file *pf, const char *what, const char *path)
{
    int rc = ms_plot_check_path(what, path, NULL, 0, pf->path, sizeof pf->path);
    if (rc)
        return rc;
    pf->device = device_of(path);
    pf->title[0] = '\0';
    if ((rc = ms_output_begin(what, pf->path, &pf->out)))
        return rc;
    /* the file ms_output_begin made, not created again: a second signal
     * may have removed it (ms_output_remove_all) */
    int fd = open(ms_output_tmp_path(pf->out), O_WRONLY | O_TRUNC | O_CLOEXEC);
    FILE *fp = fd >= 0 ? fdopen(fd, "wb") : NULL;
    if (!fp && fd >= 0)
        close(fd);
    if (!fp) {
        rc = ms_error(MS_ERR_IO, "%s %s: cannot create a file there: %s", what, path,
                      strerror(errno));
        ms_output_abort(pf->out);
        return rc;
    }
    plgstrm(&pf->old_stream);
    plmkstrm(&pf->stream);
    plsdev(pf->device);
    /* the open file, not its name: PLplot would read "%n" in a name as a
     * family member number (and exit when it cannot open the result); it
     * closes the file when the stream ends */
    plsfile(fp);
    plspage(0.0, 0.0, MS_PLOT_WIDTH_PX, MS_PLOT_HEIGHT_PX, 0, 0);
    plscmap0n((PLINT)(sizeof palette / sizeof palette[0]));
    for (int i = 0; i < (int)(sizeof palette / sizeof palette[0]); i++)
        plscol0(i, palette[i][0], palette[i][1], palette[i][2]);
    plinit();
    pladv(0);
    plcol0(C_FG);
    return MS_OK;
}

/* An SVG's document title: a <title> element first in the root (cairo
 * draws the text as glyph outlines, so the file has no text otherwise). */
static int svg_add_title(const char *tmp, const char *title)
{
    xmlDocPtr doc = xmlReadFile(tmp, NULL, XML_PARSE_NONET | XML_PARSE_NOWARNING |
                                               XML_PARSE_NOERROR | XML_PARSE_HUGE);
    xmlNodePtr root = doc ? xmlDocGetRootElement(doc) : NULL;
    int ok = root && xmlStrcmp(root->name, (const xmlChar *)"svg") == 0;
    if (ok) {
        xmlNodePtr t = xmlNewDocNode(doc, root->ns, (const xmlChar *)"title", NULL);
        ok = t != NULL;
        if (ok)
            xmlNodeAddContent(t, (const xmlChar *)title);
        if (ok && root->children)
            ok = xmlAddPrevSibling(root->children, t) != NULL;
        else if (ok)
            ok = xmlAddChild(root, t) != NULL;
        if (!ok && t)
            xmlFreeNode(t);
    }
    ok = ok && xmlSaveFileEnc(tmp, doc, "UTF-8") > 0;
    xmlFreeDoc(doc);
    return ok;
}

/* A PNG that ends with its IEND chunk (cairo writes it last). */
static int png_complete(const char *tmp)
{
    static const unsigned char iend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
    unsigned char tail[12];
    FILE *fp = fopen(tmp, "rb");
    int ok = fp && fseek(fp, -12, SEEK_END) == 0 && fread(tail, 1, 12, fp) == 12 &&
             memcmp(tail, iend, 12) == 0;
    if (fp)
        fclose(fp);
    return ok;
}

/* End the stream and remove its file (a plot that could not be drawn). */
void ms_plot_abort(struct plot_file *pf)
{
    plend1();
    plsstrm(pf->old_stream);
    ms_output_abort(pf->out);
}

/* End the stream and put the file in place (or remove it). */
int ms_plot_close(struct plot_file *pf, const char *what)
{
    plend1();
    plsstrm(pf->old_stream);
    const char *tmp = ms_output_tmp_path(pf->out);
    struct stat st;
    if (stat(tmp, &st) != 0 || st.st_size == 0) {
        ms_output_abort(pf->out);
        return ms_error(MS_ERR_IO, "%s %s: PLplot wrote nothing", what, pf->path);
    }
    if (strcmp(pf->device, "pngcairo") == 0 && !png_complete(tmp)) {
        ms_output_abort(pf->out);
        return ms_error(MS_ERR_IO, "%s %s: the PNG PLplot wrote is incomplete (disk full?)",
                        what, pf->path);
    }
    if (strcmp(pf->device, "svgcairo") == 0 && !svg_add_title(tmp, pf->title)) {
        ms_output_abort(pf->out);
        return ms_error(MS_ERR_IO, "%s %s: the SVG PLplot wrote could not be read back",
                        what, pf->path);
    }
    return ms_output_commit(pf->out);
}

/* Text for PLplot: its escape character '#' doubled. */
void ms_plot_text(char *out, size_t n, const char *in)
{
    size_t k = 0;
    for (; *in && k + 2 < n; in++) {
        if (*in == '#')
            out[k++] = '#';
        out[k++] = *in;
    }
    out[k] = '\0';
}

/* Title (bigger) and a second line under it (may be empty); both are the
 * SVG's <title>. */
void ms_plot_titles(struct plot_file *pf, const char *title, const char *subtitle)
{
    char buf[512];
    snprintf(pf->title, sizeof pf->title, "%s%s%s", title, subtitle && subtitle[0] ? ": " : "",
             subtitle ? subtitle : "");
    plcol0(C_FG);
    size_t len = strlen(title); /* a long title in smaller letters, to stay on the page */
    plschr(0.0, len > 64 ? 0.85 : len > 50 ? 1.05 : 1.25);
    ms_plot_text(buf, sizeof buf, title);
    plmtex("t", subtitle && subtitle[0] ? 3.2 : 1.6, 0.5, 0.5, buf);
    plschr(0.0, 1.0);
    if (subtitle && subtitle[0]) {
        ms_plot_text(buf, sizeof buf, subtitle);
        plmtex("t", 2.2, 0.5, 0.5, buf);
    }
}

/* Range [lo, hi] padded; a span of at least `min_span`. */
void ms_plot_pad_range(double *lo, double *hi, double frac, double min_span)
{
    double span = *hi - *lo;
    if (span < min_span) {
        double mid = 0.5 * (*lo + *hi);
        *lo = mid - 0.5 * min_span;
        *hi = mid + 0.5 * min_span;
        span = min_span;
    }
    *lo -= frac * span;
    *hi += frac * span;
}

void ms_plot_grow(double *lo, double *hi, double v)
{
    if (isfinite(v)) {
        if (v < *lo)
            *lo = v;
        if (v > *hi)
            *hi = v;
    }
}

/* Markers drawn as polygons (exactly centred; text glyphs are not):
 * 0 circle, 1 square, 2 triangle up, 3 diamond, 4 triangle down; `size`
 * the half-width in pixels. */
void ms_plot_marker(double x, double y, int shape, int filled, double size)
{
    PLFLT vx0, vx1, vy0, vy1, wx0, wx1, wy0, wy1;
    plgvpd(&vx0, &vx1, &vy0, &vy1);
    plgvpw(&wx0, &wx1, &wy0, &wy1);
    double sx = size * (wx1 - wx0) / ((vx1 - vx0) * MS_PLOT_WIDTH_PX);
    double sy = size * (wy1 - wy0) / ((vy1 - vy0) * MS_PLOT_HEIGHT_PX);
    PLFLT px[33], py[33];
    int n = 0;
    switch (shape % NSYMBOLS) {
    case 0:
        for (n = 0; n < 32; n++) {
            double a = 2 * M_PI * n / 32;
            px[n] = x + sx * cos(a);
            py[n] = y + sy * sin(a);
        }
        break;
    case 1: {
        static const double u[4][2] = {{-0.85, -0.85}, {0.85, -0.85}, {0.85, 0.85}, {-0.85, 0.85}};
        for (n = 0; n < 4; n++) {
            px[n] = x + sx * u[n][0];
            py[n] = y + sy * u[n][1];
        }
        break;
    }
    case 2: case 4: {
        double f = shape % NSYMBOLS == 2 ? 1 : -1;
        static const double u[3][2] = {{-1, -0.75}, {1, -0.75}, {0, 1.1}};
        for (n = 0; n < 3; n++) {
            px[n] = x + sx * u[n][0];
            py[n] = y + f * sy * u[n][1];
        }
        break;
    }
    default: {
        static const double u[4][2] = {{0, -1.2}, {1, 0}, {0, 1.2}, {-1, 0}};
        for (n = 0; n < 4; n++) {
            px[n] = x + sx * u[n][0];
            py[n] = y + sy * u[n][1];
        }
    }
    }
    if (filled) {
        plfill(n, px, py);
    } else {
        px[n] = px[0];
        py[n] = py[0];
        plwidth(1.8);
        plline(n + 1, px, py);
        plwidth(1.0);
    }
}

void ms_plot_error_bar(double x, double lo, double hi)
{
    PLFLT px = x, plo = lo, phi = hi;
    plerry(1, &px, &plo, &phi);
}

/* ---- one run ------------------------------------------------------------------ */

static int check_bin(const struct ms_bin *b, const char *kind, unsigned i)
{
    if (!isfinite(b->x_start_m) || !isfinite(b->x_end_m) || !(b->x_end_m > b->x_start_m))
        return ms_error(MS_ERR_INPUT, "plot: %s[%u]: x range is not finite or empty", kind, i);
    if (isnan(b->wt_percent)) /* not filled: not drawn */
        return MS_OK;
    if (!isfinite(b->wt_percent) || !isfinite(b->wt_se_percent) || b->wt_se_percent < 0)
        return ms_error(MS_ERR_INPUT, "plot: %s[%u]: wt%% or its standard error is not finite",
                        kind, i);
    return MS_OK;
}

int ms_plot_report(const struct ms_report *r, const char *path, const char *title)
{
    const char *what = "plot";
    if (!r)
        return ms_error(MS_ERR_INPUT, "plot: no report");
    int nfilled = 0, rc;
    for (unsigned q = 0; q < MS_QUARTERS; q++) {
        if ((rc = check_bin(&r->quarters[q], "quarters", q + 1)))
            return rc;
        nfilled += isfinite(r->quarters[q].wt_percent);
    }
    if (!nfilled)
        return ms_error(MS_ERR_INPUT, "plot: no quarter filled, nothing to plot");
    if (r->nprofile && !r->profile)
        return ms_error(MS_ERR_INPUT, "plot: the report's profile is missing");
    for (unsigned b = 0; b < r->nprofile; b++)
        if ((rc = check_bin(&r->profile[b], "profile", b + 1)))
            return rc;
    if (!isfinite(r->nominal_wt_percent))
        return ms_error(MS_ERR_INPUT, "plot: nominal_wt_percent is not finite");
    const struct ms_comparison *c = r->has_comparison ? &r->comparison : NULL;
    for (int q = 0; c && q < MS_QUARTERS; q++)
        if (c->have[q] && (!isfinite(c->measured_percent[q]) ||
                           isinf(c->measured_sd_percent[q]) || c->measured_sd_percent[q] < 0))
            return ms_error(MS_ERR_INPUT, "plot: measured quarter %d is not finite", q + 1);

    /* ranges: x over the quarters, y over everything drawn */
    double x0 = 1e3 * r->quarters[0].x_start_m, x1 = 1e3 * r->quarters[MS_QUARTERS - 1].x_end_m;
    double y0 = r->nominal_wt_percent, y1 = r->nominal_wt_percent;
    int bars = r->seeds > 1;
    for (int q = 0; q < MS_QUARTERS; q++) {
        const struct ms_bin *b = &r->quarters[q];
        ms_plot_grow(&x0, &x1, 1e3 * b->x_start_m);
        ms_plot_grow(&x0, &x1, 1e3 * b->x_end_m);
        ms_plot_grow(&y0, &y1, b->wt_percent - (bars ? b->wt_se_percent : 0));
        ms_plot_grow(&y0, &y1, b->wt_percent + (bars ? b->wt_se_percent : 0));
        if (c && c->have[q]) {
            double sd = isfinite(c->measured_sd_percent[q]) ? c->measured_sd_percent[q] : 0;
            ms_plot_grow(&y0, &y1, c->measured_percent[q] - sd);
            ms_plot_grow(&y0, &y1, c->measured_percent[q] + sd);
        }
    }
    for (unsigned b = 0; b < r->nprofile; b++)
        ms_plot_grow(&y0, &y1, r->profile[b].wt_percent);
    for (size_t k = 0; k < r->nclasses; k++)
        for (int q = 0; q < MS_QUARTERS; q++)
            ms_plot_grow(&y0, &y1, r->classes[k].quarters_wt_percent[q]);
    ms_plot_pad_range(&y0, &y1, 0.08, 1.0);
    double xpad = 0.02 * (x1 - x0);

    struct plot_file pf;
    if ((rc = ms_plot_open(&pf, what, path)))
        return rc;
    plvpor(0.09, 0.97, 0.33, 0.86);
    plwind(x0 - xpad, x1 + xpad, y0, y1);

    /* quarter boundaries (dotted) and their numbers above the frame */
    plcol0(C_GRID);
    pllsty(3);
    for (int q = 1; q < MS_QUARTERS; q++) {
        PLFLT xs[2] = {1e3 * r->quarters[q].x_start_m, 1e3 * r->quarters[q].x_start_m};
        PLFLT ys[2] = {y0, y1};
        plline(2, xs, ys);
    }
    pllsty(1);
    plcol0(C_FG);
    plschr(0.0, 0.8);
    for (int q = 0; q < MS_QUARTERS; q++) {
        const struct ms_bin *b = &r->quarters[q];
        double mid = 0.5e3 * (b->x_start_m + b->x_end_m);
        char lab[64];
        if (isfinite(b->wt_percent) && b->filled > 0 && b->filled < 1)
            snprintf(lab, sizeof lab, "quarter %d: %.0f %% filled", q + 1, 100 * b->filled);
        else
            snprintf(lab, sizeof lab, "quarter %d%s", q + 1,
                     !isfinite(b->wt_percent) ? ": not filled"
                     : q == 0                 ? " (gate)"
                     : q == MS_QUARTERS - 1   ? " (end)"
                                              : "");
        plmtex("t", 0.9, (mid - (x0 - xpad)) / (x1 - x0 + 2 * xpad), 0.5, lab);
    }
    plschr(0.0, 1.0);

    /* nominal content, dashed */
    plcol0(C_NOMINAL);
    pllsty(2);
    {
        PLFLT xs[2] = {x0 - xpad, x1 + xpad}, ys[2] = {r->nominal_wt_percent,
                                                      r->nominal_wt_percent};
        plline(2, xs, ys);
    }
    pllsty(1);

    /* the finer bins as steps (broken where a bin was not filled) */
    if (r->nprofile) {
        plcol0(C_PROFILE);
        plwidth(1.5);
        PLFLT *xs = malloc(2 * r->nprofile * sizeof *xs), *ys = malloc(2 * r->nprofile * sizeof *ys);
        if (!xs || !ys) {
            free(xs);
            free(ys);
            ms_plot_abort(&pf);
            return ms_error(MS_ERR_NOMEM, "plot: out of memory");
        }
        PLINT k = 0;
        for (unsigned b = 0; b <= r->nprofile; b++) {
            if (b == r->nprofile || !isfinite(r->profile[b].wt_percent)) {
                if (k > 1)
                    plline(k, xs, ys);
                k = 0;
                continue;
            }
            xs[k] = 1e3 * r->profile[b].x_start_m;
            ys[k++] = r->profile[b].wt_percent;
            xs[k] = 1e3 * r->profile[b].x_end_m;
            ys[k++] = r->profile[b].wt_percent;
        }
        free(xs);
        free(ys);
        plwidth(1.0);
    }

    /* quarter means: a bar over the quarter, a circle at its middle, +- SE */
    plcol0(C_SIM);
    for (int q = 0; q < MS_QUARTERS; q++) {
        const struct ms_bin *b = &r->quarters[q];
        if (!isfinite(b->wt_percent))
            continue;
        /* over the part of the quarter the melt filled */
        double f = b->filled > 0 && b->filled < 1 ? b->filled : 1.0;
        double xe = b->x_start_m + f * (b->x_end_m - b->x_start_m);
        double mid = 0.5e3 * (b->x_start_m + xe);
        plwidth(3.0);
        PLFLT xs[2] = {1e3 * b->x_start_m, 1e3 * xe}, ys[2] = {b->wt_percent, b->wt_percent};
        plline(2, xs, ys);
        plwidth(1.5);
        if (bars && b->wt_se_percent > 0)
            ms_plot_error_bar(mid, b->wt_percent - b->wt_se_percent, b->wt_percent + b->wt_se_percent);
        plwidth(1.0);
        ms_plot_marker(mid, b->wt_percent, 0, 1, 7.0);
    }

    /* a size distribution's classes: each class's content per quarter, a
     * thin dashed line through the quarters' markers, named at its right */
    plschr(0.0, 0.7);
    for (size_t k = 0; k < r->nclasses; k++) {
        PLFLT xs[MS_QUARTERS], ys[MS_QUARTERS];
        PLINT m = 0;
        for (int q = 0; q < MS_QUARTERS; q++)
            if (isfinite(r->classes[k].quarters_wt_percent[q])) {
                const struct ms_bin *b = &r->quarters[q]; /* the quarter's marker's x */
                double f = b->filled > 0 && b->filled < 1 ? b->filled : 1.0;
                xs[m] = 1e3 * (b->x_start_m + 0.5 * f * (b->x_end_m - b->x_start_m));
                ys[m++] = r->classes[k].quarters_wt_percent[q];
            }
        if (!m)
            continue;
        char lab[64];
        snprintf(lab, sizeof lab, "%g-%g um", r->classes[k].from_um, r->classes[k].to_um);
        plcol0(C_PROFILE);
        pllsty(2);
        plline(m, xs, ys);
        pllsty(1);
        for (PLINT i = 0; i < m; i++)
            ms_plot_marker(xs[i], ys[i], 2, 0, 4.0);
        plptex(xs[m - 1], ys[m - 1], 1.0, 0.0, -0.1, lab);
    }
    plschr(0.0, 1.0);

    /* measured (over the whole quarter): open squares beside its middle, +- sd */
    plcol0(C_MEAS);
    for (int q = 0; c && q < MS_QUARTERS; q++) {
        if (!c->have[q])
            continue;
        const struct ms_bin *b = &r->quarters[q];
        double mid = 1e3 * (b->x_start_m + 0.6 * (b->x_end_m - b->x_start_m));
        double m = c->measured_percent[q], sd = c->measured_sd_percent[q];
        plwidth(1.5);
        if (isfinite(sd) && sd > 0)
            ms_plot_error_bar(mid, m - sd, m + sd);
        plwidth(1.0);
        ms_plot_marker(mid, m, 1, 0, 7.0);
    }

    /* frame, axes, labels */
    plcol0(C_FG);
    plbox("bcnst", 0.0, 0, "bcnstv", 0.0, 0);
    plmtex("b", 3.2, 0.5, 0.5, "x along the flow path (mm; 0: gate)");
    plmtex("l", 3.6, 0.5, 0.5, "filler content (wt%)");
    ms_plot_titles(&pf, title ? title : "Filler content along the flow path", r->name);

    /* legend under the axis label */
    char l_sim[128], l_prof[128], l_meas[160], l_nom[64];
    if (bars)
        snprintf(l_sim, sizeof l_sim, "simulated quarter content, mean ± standard error over %zu seeds",
                 r->seeds);
    else
        snprintf(l_sim, sizeof l_sim, "simulated quarter content (one seed: no error bar)");
    snprintf(l_prof, sizeof l_prof, "simulated, %u bins%s", r->nprofile,
             bars ? " (mean over seeds)" : "");
    if (c) {
        char mix[96];
        ms_plot_text(mix, sizeof mix, c->mixture);
        snprintf(l_meas, sizeof l_meas, "measured (burnoff%s%s), mean ± sd over specimens",
                 mix[0] ? " " : "", mix);
    }
    snprintf(l_nom, sizeof l_nom, "nominal %.4g wt%%", r->nominal_wt_percent);
    const char *text[4];
    PLINT opt[4], lcol[4], lsty[4], scol[4], snum[4], tcol[4];
    PLFLT lwid[4], sscale[4];
    const char *syms[4];
    int n = 0;
    text[n] = l_sim; opt[n] = PL_LEGEND_LINE | PL_LEGEND_SYMBOL; lcol[n] = C_SIM; lsty[n] = 1;
    lwid[n] = 3.0; scol[n] = C_SIM; sscale[n] = 1.0; snum[n] = 1; syms[n++] = "●";
    if (r->nprofile) {
        text[n] = l_prof; opt[n] = PL_LEGEND_LINE; lcol[n] = C_PROFILE; lsty[n] = 1;
        lwid[n] = 1.5; scol[n] = C_PROFILE; sscale[n] = 1; snum[n] = 0; syms[n++] = "";
    }
    if (c) {
        text[n] = l_meas; opt[n] = PL_LEGEND_SYMBOL; lcol[n] = C_MEAS; lsty[n] = 1;
        lwid[n] = 1; scol[n] = C_MEAS; sscale[n] = 1.0; snum[n] = 1; syms[n++] = "□";
    }
    text[n] = l_nom; opt[n] = PL_LEGEND_LINE; lcol[n] = C_NOMINAL; lsty[n] = 2;
    lwid[n] = 1; scol[n] = C_NOMINAL; sscale[n] = 1; snum[n] = 0; syms[n++] = "";
    for (int i = 0; i < n; i++)
        tcol[i] = C_FG;
    PLFLT lw, lh;
    plschr(0.0, 0.9);
    pllegend(&lw, &lh, PL_LEGEND_BACKGROUND, PL_POSITION_BOTTOM | PL_POSITION_OUTSIDE |
             PL_POSITION_VIEWPORT, 0.0, 0.1 / (0.86 - 0.33), 0.06, C_BG, C_FG, 1, n, 1, n,
             opt, 1.0, 1.0, 1.8, 0.0, tcol, text, NULL, NULL, NULL, NULL, lcol, lsty, lwid,
             scol, sscale, snum, syms);
    plschr(0.0, 1.0);
    return ms_plot_close(&pf, what);
}

/* ---- a campaign ----------------------------------------------------------------- */

static int case_cmp(const void *a, const void *b)
{
    const struct ms_plot_case *p = a, *q = b;
    if (p->diameter_um != q->diameter_um)
        return p->diameter_um < q->diameter_um ? -1 : 1;
    if (p->content_wt_percent != q->content_wt_percent)
        return p->content_wt_percent < q->content_wt_percent ? -1 : 1;
    return p->rate_cm3_s < q->rate_cm3_s ? -1 : p->rate_cm3_s > q->rate_cm3_s;
}

static int check_case(const struct ms_plot_case *c, size_t i)
{
    struct {
        const char *name;
        double v;
        int positive; /* 1: > 0, 0: >= 0, -1: any finite */
        int used;
    } f[] = {{"diameter_um", c->diameter_um, 1, 1},
             {"content_wt_percent", c->content_wt_percent, 1, 1},
             {"rate_cm3_s", c->rate_cm3_s, 1, 1},
             {"diff_mean_wt_percent", c->diff_mean_wt_percent, -1, 1},
             {"diff_spread_wt_percent", c->diff_spread_wt_percent, 0, 1},
             {"measured_diff_wt_percent", c->measured_diff_wt_percent, -1, c->has_measured},
             {"measured_diff_sd_wt_percent", c->measured_diff_sd_wt_percent, 0, c->has_measured}};
    for (size_t k = 0; k < sizeof f / sizeof f[0]; k++) {
        if (!f[k].used)
            continue;
        if (!isfinite(f[k].v))
            return ms_error(MS_ERR_INPUT, "plot: cases[%zu].%s is not finite", i, f[k].name);
        if (f[k].positive == 1 && !(f[k].v > 0))
            return ms_error(MS_ERR_INPUT, "plot: cases[%zu].%s must be positive (%g)", i,
                            f[k].name, f[k].v);
        if (f[k].positive == 0 && f[k].v < 0)
            return ms_error(MS_ERR_INPUT, "plot: cases[%zu].%s must not be negative (%g)", i,
                            f[k].name, f[k].v);
    }
    return MS_OK;
}

int ms_plot_campaign(const char *path, const char *title, const struct ms_plot_case *cases,
                     size_t n)
{
    const char *what = "plot";
    if (n == 0 || !cases)
        return ms_error(MS_ERR_INPUT, "plot: no cases to plot (n = 0)");
    int rc;
    for (size_t i = 0; i < n; i++)
        if ((rc = check_case(&cases[i], i)))
            return rc;
    struct ms_plot_case *s = malloc(n * sizeof *s);
    size_t *start = malloc((n + 1) * sizeof *start);
    if (!s || !start) {
        free(s);
        free(start);
        return ms_error(MS_ERR_NOMEM, "plot: out of memory");
    }
    memcpy(s, cases, n * sizeof *s);
    qsort(s, n, sizeof *s, case_cmp);
    size_t nseries = 0;
    for (size_t i = 0; i < n; i++)
        if (i == 0 || s[i].diameter_um != s[i - 1].diameter_um ||
            s[i].content_wt_percent != s[i - 1].content_wt_percent)
            start[nseries++] = i;
    start[nseries] = n;

    double r0 = s[0].rate_cm3_s, r1 = s[0].rate_cm3_s, y0 = 0.0, y1 = 0.0;
    for (size_t i = 0; i < n; i++) {
        ms_plot_grow(&r0, &r1, s[i].rate_cm3_s);
        ms_plot_grow(&y0, &y1, s[i].diff_mean_wt_percent - s[i].diff_spread_wt_percent);
        ms_plot_grow(&y0, &y1, s[i].diff_mean_wt_percent + s[i].diff_spread_wt_percent);
        if (s[i].has_measured) {
            ms_plot_grow(&y0, &y1, s[i].measured_diff_wt_percent - s[i].measured_diff_sd_wt_percent);
            ms_plot_grow(&y0, &y1, s[i].measured_diff_wt_percent + s[i].measured_diff_sd_wt_percent);
        }
    }
    int logx = r1 > 5.0 * r0;
    double x0 = logx ? log10(r0) : r0, x1 = logx ? log10(r1) : r1;
    if (logx)
        ms_plot_pad_range(&x0, &x1, 0.06, 0.0);
    else
        ms_plot_pad_range(&x0, &x1, 0.06, x0 > 0 ? 0.2 * x0 : 1.0);
    if (!logx && x0 < 0 && r0 > 0)
        x0 = 0.0;
    ms_plot_pad_range(&y0, &y1, 0.08, 1.0);
    double dx = 0.012 * (x1 - x0); /* measured points beside the simulated ones */

    struct plot_file pf;
    if ((rc = ms_plot_open(&pf, what, path))) {
        free(s);
        free(start);
        return rc;
    }
    /* the legend goes under the axis: two columns, the series and what
     * filled and open symbols are */
    int any_measured = 0;
    for (size_t i = 0; i < n; i++)
        any_measured |= s[i].has_measured;
    size_t nleg = nseries + 1 + (size_t)any_measured;
    PLINT ncol = nleg > 1 ? 2 : 1, nrow = (PLINT)((nleg + (size_t)ncol - 1) / (size_t)ncol);
    double vy0 = 0.17 + 0.042 * nrow;
    vy0 = vy0 < 0.6 ? vy0 : 0.6;
    plvpor(0.09, 0.97, vy0, 0.88);
    plwind(x0, x1, y0, y1);
    /* zero difference (no segregation), dotted */
    plcol0(C_GRID);
    pllsty(3);
    {
        PLFLT xs[2] = {x0, x1}, ys[2] = {0.0, 0.0};
        plline(2, xs, ys);
    }
    pllsty(1);

    char (*labels)[64] = malloc(nleg * sizeof *labels);
    const char **text = malloc(nleg * sizeof *text), **syms = malloc(nleg * sizeof *syms);
    PLINT *ibuf = malloc(6 * nleg * sizeof *ibuf);
    PLFLT *fbuf = malloc((2 * nleg + 2 * n) * sizeof *fbuf);
    if (!labels || !text || !syms || !ibuf || !fbuf) {
        free(labels); free(text); free(syms); free(ibuf); free(fbuf); free(s); free(start);
        ms_plot_abort(&pf);
        return ms_error(MS_ERR_NOMEM, "plot: out of memory");
    }
    PLINT *opt = ibuf, *lcol = ibuf + nleg, *lsty = ibuf + 2 * nleg, *scol = ibuf + 3 * nleg,
          *snum = ibuf + 4 * nleg, *tcol = ibuf + 5 * nleg;
    PLFLT *lwid = fbuf, *sscale = fbuf + nleg, *xs = fbuf + 2 * nleg, *ys = xs + n;

    for (size_t k = 0; k < nseries; k++) {
        int col = C_SERIES + (int)(k % NSERIES_COLOURS);
        const char *fsym = sym_filled[k % NSYMBOLS];
        size_t a = start[k], m = start[k + 1] - a;
        plcol0(col);
        for (size_t i = 0; i < m; i++) {
            xs[i] = logx ? log10(s[a + i].rate_cm3_s) : s[a + i].rate_cm3_s;
            ys[i] = s[a + i].diff_mean_wt_percent;
        }
        plwidth(2.0);
        if (m > 1)
            plline((PLINT)m, xs, ys);
        plwidth(1.5);
        for (size_t i = 0; i < m; i++) {
            const struct ms_plot_case *c = &s[a + i];
            if (c->diff_spread_wt_percent > 0)
                ms_plot_error_bar(xs[i], c->diff_mean_wt_percent - c->diff_spread_wt_percent,
                          c->diff_mean_wt_percent + c->diff_spread_wt_percent);
            if (c->has_measured && c->measured_diff_sd_wt_percent > 0)
                ms_plot_error_bar(xs[i] + dx, c->measured_diff_wt_percent - c->measured_diff_sd_wt_percent,
                          c->measured_diff_wt_percent + c->measured_diff_sd_wt_percent);
        }
        plwidth(1.0);
        for (size_t i = 0; i < m; i++) {
            const struct ms_plot_case *c = &s[a + i];
            ms_plot_marker(xs[i], c->diff_mean_wt_percent, (int)k, 1, 7.0);
            if (c->has_measured)
                ms_plot_marker(xs[i] + dx, c->measured_diff_wt_percent, (int)k, 0, 7.0);
        }
        snprintf(labels[k], sizeof labels[k], "%g um, %g wt%%", s[a].diameter_um,
                 s[a].content_wt_percent);
        text[k] = labels[k];
        opt[k] = PL_LEGEND_LINE | PL_LEGEND_SYMBOL;
        lcol[k] = scol[k] = col;
        lsty[k] = 1;
        lwid[k] = 2.0;
        sscale[k] = 1.0;
        snum[k] = 1;
        syms[k] = fsym;
    }
    size_t k = nseries;
    text[k] = "filled: simulated, ± sd over seeds";
    syms[k] = sym_filled[0];
    k++;
    if (any_measured) {
        text[k] = "open: measured (burnoff), ± sd";
        syms[k] = sym_open[0];
        k++;
    }
    for (size_t i = nseries; i < k; i++) {
        opt[i] = PL_LEGEND_SYMBOL;
        lcol[i] = scol[i] = C_FG;
        lsty[i] = 1;
        lwid[i] = 1.0;
        sscale[i] = 1.0;
        snum[i] = 1;
    }
    for (size_t i = 0; i < k; i++)
        tcol[i] = C_FG;

    plcol0(C_FG);
    plbox(logx ? "bcstl" : "bcnst", 0.0, 0, "bcnstv", 0.0, 0);
    if (logx) /* labels at 1, 2, 5 x 10^k (PLplot labels only the decades) */
        for (int e = (int)floor(x0) - 1; e <= (int)ceil(x1); e++)
            for (int j = 0; j < 3; j++) {
                static const double m[3] = {1, 2, 5};
                double v = m[j] * pow(10.0, e), lv = log10(v);
                if (lv < x0 || lv > x1)
                    continue;
                char lab[32];
                snprintf(lab, sizeof lab, "%g", v);
                plmtex("b", 1.5, (lv - x0) / (x1 - x0), 0.5, lab);
            }
    plmtex("b", 3.2, 0.5, 0.5, logx ? "injection rate (cm³/s, log scale)"
                                    : "injection rate (cm³/s)");
    plmtex("l", 3.6, 0.5, 0.5, "end - begin (quarter 4 - 1, wt%)");
    ms_plot_titles(&pf, title ? title : "End - begin difference against injection rate", "");
    PLFLT lw, lh;
    plschr(0.0, 0.8);
    /* under the axis label: an offset of 0.1 of the page, in viewport units */
    pllegend(&lw, &lh, PL_LEGEND_BACKGROUND,
             PL_POSITION_BOTTOM | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT, 0.0,
             0.1 / (0.88 - vy0), 0.05,
             C_BG, C_FG, 1, nrow, ncol, (PLINT)k, opt, 0.8, 1.0, 1.8, 0.0, tcol, text, NULL,
             NULL, NULL, NULL, lcol, lsty, lwid, scol, sscale, snum, syms);
    plschr(0.0, 1.0);
    rc = ms_plot_close(&pf, what);
    free(labels); free(text); free(syms); free(ibuf); free(fbuf); free(s); free(start);
    return rc;
}

/* Steps of the colour scale of a content map (our choice: 0.5 wt% steps
 * read easily against the 1-2 wt% differences of a skin). */
#define MAP_LEGEND_STEPS 64

int ms_plot_content_map(const struct ms_content_map *m, const char *path, const char *title)
{
    const char *what = "--map-plot";
    if (!m || m->nx < 2 || m->nl < 2 || !m->x_m || !m->zeta || !m->wt_percent)
        return ms_error(MS_ERR_INPUT, "%s: no content map to plot", what);
    double lo = INFINITY, hi = -INFINITY;
    for (size_t k = 0; k < m->nx * m->nl; k++)
        if (isfinite(m->wt_percent[k])) {
            lo = fmin(lo, m->wt_percent[k]);
            hi = fmax(hi, m->wt_percent[k]);
        }
    if (!(hi >= lo))
        return ms_error(MS_ERR_INPUT, "%s: no cell of the map is filled, nothing to plot", what);
    if (!(hi > lo))
        hi = lo + 1.0;
    struct plot_file pf;
    int rc = ms_plot_open(&pf, what, path);
    if (rc)
        return rc;
    /* the colour scale: blue (low) to white (the middle) to red (high) */
    PLFLT pos[3] = {0.0, 0.5, 1.0}, red[3] = {0.0, 1.0, 0.8}, green[3] = {0.3, 1.0, 0.1},
          blue[3] = {0.8, 1.0, 0.1};
    plscmap1l(1, 3, pos, red, green, blue, NULL);
    double x0 = 1e3 * m->x_m[0], x1 = 1e3 * m->x_m[m->nx - 1];
    plvpor(0.10, 0.84, 0.14, 0.86);
    plwind(x0, x1, m->zeta[0], m->zeta[m->nl - 1]);
    /* each cell a rectangle around its station and layer, edges half-way
     * to the neighbours (the map's own cells); a cell not filled is left
     * white */
    for (size_t i = 0; i < m->nx; i++) {
        double xa = 1e3 * (i ? 0.5 * (m->x_m[i - 1] + m->x_m[i]) : m->x_m[0]);
        double xb = 1e3 * (i + 1 < m->nx ? 0.5 * (m->x_m[i] + m->x_m[i + 1]) : m->x_m[i]);
        for (size_t l = 0; l < m->nl; l++) {
            double v = m->wt_percent[i * m->nl + l];
            if (!isfinite(v))
                continue;
            double za = l ? 0.5 * (m->zeta[l - 1] + m->zeta[l]) : m->zeta[0];
            double zb = l + 1 < m->nl ? 0.5 * (m->zeta[l] + m->zeta[l + 1]) : m->zeta[l];
            PLFLT px[4] = {xa, xb, xb, xa}, pz[4] = {za, za, zb, zb};
            plcol1((v - lo) / (hi - lo));
            plfill(4, px, pz);
        }
    }
    plcol0(C_FG);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    pllab("x along the flow path (mm)", "zeta = 2z/H", "");
    char sub[256];
    snprintf(sub, sizeof sub, "filler content (wt%%) at t = %.4g s, %zu seed(s), nominal %.4g wt%%",
             m->time_s, m->seeds, m->nominal_wt_percent);
    ms_plot_titles(&pf, title && title[0] ? title : "moldseg content map", sub);
    /* the scale beside the map, its ends labelled */
    plvpor(0.88, 0.91, 0.14, 0.86);
    plwind(0.0, 1.0, lo, hi);
    for (int k = 0; k < MAP_LEGEND_STEPS; k++) {
        double a = lo + (hi - lo) * k / MAP_LEGEND_STEPS;
        double b = lo + (hi - lo) * (k + 1) / MAP_LEGEND_STEPS;
        PLFLT px[4] = {0, 1, 1, 0}, py[4] = {a, a, b, b};
        plcol1((k + 0.5) / MAP_LEGEND_STEPS);
        plfill(4, px, py);
    }
    plcol0(C_FG);
    plbox("bc", 0, 0, "bcmstv", 0, 0);
    plmtex("t", 1.0, 0.5, 0.5, "wt%");
    return ms_plot_close(&pf, what);
}
