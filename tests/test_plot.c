/* moldseg tests — plots (PLplot, cairo): PNG and SVG files that are what
 * they claim, written whole or not at all, twice in one process; refusals
 * by name; `run --plot` and `compare --plot` end to end, the report bytes
 * the same with and without --plot.
 *
 * The reports and campaign here are made-up test data, not results.
 * Arguments: the moldseg program and the fixtures folder. With
 * MOLDSEG_PLOT_KEEP=DIR set, the plots of the unit tests are also copied
 * to DIR to look at. */
#include "testutil.h"

#include "cli_testutil.h"

#include <dirent.h>
#include <libxml/parser.h>
#include <libxml/tree.h>

/* A made-up report: 4 quarters over 80 mm, `seeds` seeds, `bins` finer
 * bins (0: none), a comparison when `measured`. */
static void fake_report(struct ms_report *r, size_t seeds, unsigned bins, int measured)
{
    memset(r, 0, sizeof *r);
    static const double wt[4] = {21.9, 23.3, 26.1, 28.6}, se[4] = {0.3, 0.25, 0.35, 0.3};
    for (int q = 0; q < 4; q++) {
        r->quarters[q].x_start_m = 0.02 * q;
        r->quarters[q].x_end_m = 0.02 * (q + 1);
        r->quarters[q].wt_percent = wt[q];
        r->quarters[q].wt_se_percent = seeds > 1 ? se[q] : 0.0;
        r->quarters[q].filled = 1;
    }
    r->nprofile = bins;
    r->profile = bins ? calloc(bins, sizeof *r->profile) : NULL;
    for (unsigned b = 0; b < bins; b++) {
        r->profile[b].x_start_m = 0.08 * b / bins;
        r->profile[b].x_end_m = 0.08 * (b + 1) / bins;
        r->profile[b].wt_percent = 21.0 + 7.5 * b / bins;
        r->profile[b].filled = 1;
    }
    r->seeds = seeds;
    r->nominal_wt_percent = 25.0;
    snprintf(r->name, sizeof r->name, "made-up test case #1");
    if (measured) {
        r->has_comparison = 1;
        static const double m[4] = {21.7, 23.34, 26.08, 28.72}, sd[4] = {0.25, 0.32, 0.35, NAN};
        for (int q = 0; q < 4; q++) {
            r->comparison.have[q] = 1;
            r->comparison.measured_percent[q] = m[q];
            r->comparison.measured_sd_percent[q] = sd[q];
            r->comparison.samples[q] = q == 3 ? 1 : 3;
        }
        snprintf(r->comparison.mixture, sizeof r->comparison.mixture, "GB125-25");
    }
}

static const char *path_in(const char *name)
{
    static char buf[8][1024];
    static int k;
    char *p = buf[k++ % 8];
    snprintf(p, 1024, "%s/%s", tu_tmpdir(), name);
    return p;
}

static size_t read_all(const char *path, unsigned char *buf, size_t n)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return 0;
    size_t got = fread(buf, 1, n, fp);
    fclose(fp);
    return got;
}

static void keep(const char *path)
{
    const char *dir = getenv("MOLDSEG_PLOT_KEEP");
    if (!dir || !dir[0])
        return;
    static unsigned char buf[1 << 22];
    size_t n = read_all(path, buf, sizeof buf);
    const char *base = strrchr(path, '/');
    char out[1200];
    snprintf(out, sizeof out, "%s/%s", dir, base ? base + 1 : path);
    FILE *fp = fopen(out, "wb");
    if (fp) {
        fwrite(buf, 1, n, fp);
        fclose(fp);
    }
}

static uint32_t be32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

/* A PNG: the signature, then an IHDR chunk of 13 bytes with this size and
 * a CRC that matches (zlib's CRC-32, computed here), and an IEND at the
 * end. */
static void assert_png(const char *path, uint32_t width, uint32_t height)
{
    static unsigned char buf[1 << 22];
    size_t n = read_all(path, buf, sizeof buf);
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (n < 8 + 25 + 12 || memcmp(buf, sig, 8) != 0)
        fail_msg("%s: no PNG signature (%zu bytes)", path, n);
    assert_int_equal(be32(buf + 8), 13);
    assert_memory_equal(buf + 12, "IHDR", 4);
    if (be32(buf + 16) != width || be32(buf + 20) != height)
        fail_msg("%s: %u x %u pixels, expected %u x %u", path, be32(buf + 16), be32(buf + 20),
                 width, height);
    assert_true(buf[24] == 8 || buf[24] == 16); /* bit depth */
    uint32_t crc = 0xffffffffu;
    for (size_t i = 12; i < 12 + 4 + 13; i++) {
        crc ^= buf[i];
        for (int k = 0; k < 8; k++)
            crc = crc & 1 ? (crc >> 1) ^ 0xedb88320u : crc >> 1;
    }
    assert_int_equal(crc ^ 0xffffffffu, be32(buf + 29));
    assert_memory_equal(buf + n - 8, "IEND", 4);
}

/* An SVG: well-formed XML (libxml2), an <svg> root of the stated size, and
 * a <title> that holds `text`. */
static void assert_svg(const char *path, const char *text)
{
    xmlDocPtr doc = xmlReadFile(path, NULL, XML_PARSE_NONET | XML_PARSE_HUGE);
    if (!doc)
        fail_msg("%s: not well-formed XML", path);
    xmlNodePtr root = xmlDocGetRootElement(doc);
    assert_non_null(root);
    assert_string_equal((const char *)root->name, "svg");
    xmlChar *w = xmlGetProp(root, (const xmlChar *)"width");
    assert_non_null(w);
    assert_string_equal((const char *)w, "1000pt");
    xmlFree(w);
    int found = 0;
    for (xmlNodePtr c = root->children; c; c = c->next)
        if (c->type == XML_ELEMENT_NODE && xmlStrcmp(c->name, (const xmlChar *)"title") == 0) {
            xmlChar *t = xmlNodeGetContent(c);
            found = t && strstr((const char *)t, text);
            xmlFree(t);
        }
    xmlFreeDoc(doc);
    if (!found)
        fail_msg("%s: no <title> with '%s'", path, text);
}

/* The marks of one colour in an SVG that PLplot's cairo driver wrote: its
 * paths are in page points (1000 x 700, y up: each carries the flip
 * matrix(1,0,0,-1,0,700)), coloured by their style. For every path whose
 * style holds `style` (a fill or stroke colour), the centre of its bounding
 * box, its height, and its number of points. */
struct svg_mark {
    double x, y, h;
    int npoints;
};

static void svg_marks_in(const char *path, xmlNodePtr e, const char *style, struct svg_mark *out,
                         size_t max, size_t *n)
{
    for (xmlNodePtr c = e->children; c; c = c->next)
        if (c->type == XML_ELEMENT_NODE && xmlStrcmp(c->name, (const xmlChar *)"defs") != 0)
            svg_marks_in(path, c, style, out, max, n); /* the marks sit in <g> groups */
    if (xmlStrcmp(e->name, (const xmlChar *)"path") != 0)
        return;
    xmlChar *st = xmlGetProp(e, (const xmlChar *)"style");
    xmlChar *d = xmlGetProp(e, (const xmlChar *)"d");
    xmlChar *tr = xmlGetProp(e, (const xmlChar *)"transform");
    if (st && d && strstr((const char *)st, style)) {
        if (!tr || strcmp((const char *)tr, "matrix(1,0,0,-1,0,700)") != 0)
            fail_msg("%s: a path of %s not in flipped page points (%s)", path, style,
                     tr ? (const char *)tr : "no transform");
        double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
        int k = 0;
        for (const char *q = (const char *)d; *q;) {
            if (!strchr("0123456789.-", *q)) {
                q++;
                continue;
            }
            char *end;
            double v = strtod(q, &end);
            lo[k % 2] = fmin(lo[k % 2], v);
            hi[k % 2] = fmax(hi[k % 2], v);
            k++;
            q = end;
        }
        assert_true(k % 2 == 0 && k >= 4);
        assert_true(*n < max);
        out[*n].x = 0.5 * (lo[0] + hi[0]);
        out[*n].y = 0.5 * (lo[1] + hi[1]);
        out[*n].h = hi[1] - lo[1];
        out[*n].npoints = k / 2;
        (*n)++;
    }
    xmlFree(st);
    xmlFree(d);
    xmlFree(tr);
}

static size_t svg_marks(const char *path, const char *style, struct svg_mark *out, size_t max)
{
    xmlDocPtr doc = xmlReadFile(path, NULL, XML_PARSE_NONET | XML_PARSE_HUGE);
    if (!doc)
        fail_msg("%s: not well-formed XML", path);
    size_t n = 0;
    svg_marks_in(path, xmlDocGetRootElement(doc), style, out, max, &n);
    xmlFreeDoc(doc);
    return n;
}

/* The report's data as drawn, read back from the SVG: a filled circle per
 * quarter at its middle and its content, an open square per measured
 * quarter at 0.6 of its length and its measured content, error bars of the
 * standard errors' length. x is the viewport's (0.09 to 0.97 of 1000 pt)
 * over 0 to 80 mm padded by 2 % each side; y an affine map of wt %, fixed
 * here by the first and last quarter and checked on the six other marks. */
static void assert_report_drawn(const char *svg)
{
    /* fake_report(r, 4, 16, 1) */
    static const double wt[4] = {21.9, 23.3, 26.1, 28.6}, se[4] = {0.3, 0.25, 0.35, 0.3};
    static const double meas[4] = {21.7, 23.34, 26.08, 28.72};
    const char *sim_fill = "fill:rgb(0%,35.294118%,66.666667%)"; /* palette C_SIM: 0 90 170 */
    const char *sim_line = "stroke:rgb(0%,35.294118%,66.666667%)";
    const char *meas_line = "stroke:rgb(83.529412%,36.862745%,0%)"; /* C_MEAS: 213 94 0 */
    struct svg_mark m[64];
    /* filled circles (32 points and the closing one), nothing else filled so */
    size_t n = svg_marks(svg, sim_fill, m, 64);
    assert_int_equal(n, 4);
    double xpt[4], ypt[4];
    for (size_t i = 0; i < n; i++) {
        assert_int_equal(m[i].npoints, 33);
        xpt[i] = m[i].x;
        ypt[i] = m[i].y;
    }
    double wx0 = -1.6, wx1 = 81.6; /* mm */
#define X_PT(mm) (1000.0 * (0.09 + 0.88 * ((mm) - wx0) / (wx1 - wx0)))
    double b = (ypt[3] - ypt[0]) / (wt[3] - wt[0]), a = ypt[0] - b * wt[0];
    assert_true(b > 10.0); /* points per wt %: higher content drawn higher */
    for (int q = 0; q < 4; q++) {
        assert_near(xpt[q], X_PT(10.0 + 20.0 * q), 0.3);
        assert_near(ypt[q], a + b * wt[q], 0.3);
        assert_true(ypt[q] > 0.33 * 700 && ypt[q] < 0.86 * 700); /* inside the viewport */
    }
    /* the standard errors: a vertical line of 2 se at each circle (among
     * the quarter bars and the bars' end ticks of the same colour) */
    n = svg_marks(svg, sim_line, m, 64);
    int bars = 0;
    for (size_t i = 0; i < n; i++)
        for (int q = 0; q < 4; q++)
            if (m[i].npoints == 2 && fabs(m[i].x - xpt[q]) < 0.3 && m[i].h > 1.0) {
                assert_near(m[i].h, 2 * se[q] * b, 0.3);
                assert_near(m[i].y, ypt[q], 0.3);
                bars++;
            }
    assert_int_equal(bars, 4);
    /* measured: closed squares (five points), one per quarter */
    n = svg_marks(svg, meas_line, m, 64);
    int squares = 0;
    for (size_t i = 0; i < n; i++) {
        if (m[i].npoints != 5)
            continue;
        int q = squares++;
        assert_true(q < 4);
        assert_near(m[i].x, X_PT(20.0 * q + 12.0), 0.3);
        assert_near(m[i].y, a + b * meas[q], 0.3);
    }
    assert_int_equal(squares, 4);
#undef X_PT
}

/* Nothing left in the folder but `allowed` (NULL-terminated names): no
 * temporary file. */
static void assert_no_stray(const char *dir, const char *const *allowed)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    struct dirent *e;
    while ((e = readdir(d))) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        int ok = 0;
        for (size_t i = 0; allowed[i]; i++)
            ok |= strcmp(e->d_name, allowed[i]) == 0;
        if (!ok) {
            closedir(d);
            fail_msg("%s: unexpected file %s", dir, e->d_name);
        }
    }
    closedir(d);
}

static void report_png_and_svg(void **state)
{
    (void)state;
    struct ms_report r;
    fake_report(&r, 4, 16, 1);
    const char *png = path_in("report.png"), *svg = path_in("report.svg");
    assert_int_equal(ms_plot_report(&r, png, NULL), MS_OK);
    assert_png(png, MS_PLOT_WIDTH_PX, MS_PLOT_HEIGHT_PX);
    /* a second plot in the same process (a fresh PLplot stream), SVG */
    assert_int_equal(ms_plot_report(&r, svg, "Title of the test"), MS_OK);
    assert_svg(svg, "Title of the test");
    assert_svg(svg, "made-up test case #1"); /* the case, '#' as itself */
    assert_report_drawn(svg); /* what it draws: the data, where they belong */
    /* and again over the first one: replaced whole */
    assert_int_equal(ms_plot_report(&r, png, "again"), MS_OK);
    assert_png(png, MS_PLOT_WIDTH_PX, MS_PLOT_HEIGHT_PX);
    keep(png);
    keep(svg);
    /* a folder with "%n" in its name (PLplot reads it in a file name as a
     * family number: the file is handed over open) */
    char odd[1100];
    snprintf(odd, sizeof odd, "%s/with%%n%%d", tu_tmpdir());
    assert_int_equal(mkdir(odd, 0700), 0);
    char oddpng[1200];
    snprintf(oddpng, sizeof oddpng, "%s/plot%%n.png", odd);
    assert_int_equal(ms_plot_report(&r, oddpng, NULL), MS_OK);
    assert_png(oddpng, MS_PLOT_WIDTH_PX, MS_PLOT_HEIGHT_PX);
    assert_no_stray(odd, (const char *const[]){"plot%n.png", NULL});
    ms_report_clear(&r);
    /* one seed, no profile, no comparison, a quarter not filled */
    fake_report(&r, 1, 0, 0);
    r.quarters[3].wt_percent = NAN;
    r.quarters[3].wt_se_percent = NAN;
    const char *one = path_in("one_seed.PNG");
    assert_int_equal(ms_plot_report(&r, one, NULL), MS_OK);
    assert_png(one, MS_PLOT_WIDTH_PX, MS_PLOT_HEIGHT_PX);
    keep(one);
    ms_report_clear(&r);
}

/* The content map drawn: one filled rectangle per filled cell inside the
 * map's viewport (0.10 to 0.84 of the page's 1000 pt) and none for the
 * cells not filled, the scale's steps beside it (0.88 to 0.91), and the
 * lowest and highest cells in the scale's two end colours; a map with no
 * filled cell is refused and writes nothing. */
static void content_map_drawn(void **state)
{
    (void)state;
    enum { NX = 5, NL = 4 };
    double x[NX] = {0.0, 0.0113, 0.0237, 0.0391, 0.08}, z[NL] = {-1.0, -0.317, 0.421, 1.0};
    double w[NX * NL];
    unsigned long long np[NX * NL] = {0};
    for (int k = 0; k < NX * NL; k++)
        w[k] = 12.5 + 1.37 * k;
    w[NL * 4 + 2] = w[NL * 4 + 3] = NAN; /* the last station's top two: not filled */
    struct ms_content_map m = {.nx = NX, .nl = NL, .x_m = x, .zeta = z, .wt_percent = w,
                               .particles = np, .nominal_wt_percent = 25.0, .time_s = 0.3,
                               .seeds = 1};
    const char *svg = path_in("map.svg"), *png = path_in("map.png");
    assert_int_equal(ms_plot_content_map(&m, svg, "map test"), MS_OK);
    assert_svg(svg, "map test");
    assert_int_equal(ms_plot_content_map(&m, png, NULL), MS_OK);
    assert_png(png, MS_PLOT_WIDTH_PX, MS_PLOT_HEIGHT_PX);
    static struct svg_mark marks[4096];
    size_t n = svg_marks(svg, "fill:", marks, 4096), cells = 0, steps = 0;
    for (size_t k = 0; k < n; k++) {
        if (marks[k].npoints < 4 || marks[k].npoints > 5) /* a rectangle (cairo may close
                                                             it on its first corner) */
            continue;
        cells += marks[k].x > 100.0 && marks[k].x < 840.0;
        steps += marks[k].x > 880.0 && marks[k].x < 910.0;
    }
    assert_int_equal(cells, NX * NL - 2);
    assert_int_equal(steps, 64);
    keep(svg);
    keep(png);
    /* nothing filled: refused, no file */
    for (int k = 0; k < NX * NL; k++)
        w[k] = NAN;
    const char *none = path_in("none.svg");
    assert_int_equal(ms_plot_content_map(&m, none, NULL), MS_ERR_INPUT);
    assert_message_has("no cell of the map is filled");
    assert_int_equal(access(none, F_OK), -1);
}

static void report_refusals(void **state)
{
    (void)state;
    char dir[1100];
    snprintf(dir, sizeof dir, "%s/refusals", tu_tmpdir());
    assert_int_equal(mkdir(dir, 0700), 0);
    char p[1200];
    struct ms_report r;
    fake_report(&r, 2, 8, 1);
    /* the extension picks the format; another is refused by name */
    snprintf(p, sizeof p, "%s/plot.pdf", dir);
    assert_int_equal(ms_plot_report(&r, p, NULL), MS_ERR_INPUT);
    assert_true(tu_contains(ms_error_message(), "plot.pdf"));
    assert_true(tu_contains(ms_error_message(), ".png or .svg"));
    snprintf(p, sizeof p, "%s/plot", dir);
    assert_int_equal(ms_plot_report(&r, p, NULL), MS_ERR_INPUT);
    /* a directory named like a plot is not replaced */
    snprintf(p, sizeof p, "%s/folder.png", dir);
    assert_int_equal(mkdir(p, 0700), 0);
    assert_int_equal(ms_plot_report(&r, p, NULL), MS_ERR_INPUT);
    assert_true(tu_contains(ms_error_message(), "a directory"));
    /* a folder that does not exist, standard output */
    snprintf(p, sizeof p, "%s/missing/plot.png", dir);
    assert_int_equal(ms_plot_report(&r, p, NULL), MS_ERR_INPUT);
    assert_true(tu_contains(ms_error_message(), "does not exist"));
    assert_int_equal(ms_plot_report(&r, "-", NULL), MS_ERR_INPUT);
    /* non-finite data, by name */
    snprintf(p, sizeof p, "%s/bad.png", dir);
    r.quarters[2].wt_percent = INFINITY;
    assert_int_equal(ms_plot_report(&r, p, NULL), MS_ERR_INPUT);
    assert_true(tu_contains(ms_error_message(), "quarters[3]"));
    r.quarters[2].wt_percent = 26.0;
    r.profile[5].wt_se_percent = NAN;
    assert_int_equal(ms_plot_report(&r, p, NULL), MS_ERR_INPUT);
    assert_true(tu_contains(ms_error_message(), "profile[6]"));
    r.profile[5].wt_se_percent = 0.1;
    r.nominal_wt_percent = NAN;
    assert_int_equal(ms_plot_report(&r, p, NULL), MS_ERR_INPUT);
    assert_true(tu_contains(ms_error_message(), "nominal"));
    r.nominal_wt_percent = 25;
    r.comparison.measured_percent[1] = NAN;
    assert_int_equal(ms_plot_report(&r, p, NULL), MS_ERR_INPUT);
    assert_true(tu_contains(ms_error_message(), "measured quarter 2"));
    r.comparison.measured_percent[1] = 23;
    for (int q = 0; q < 4; q++)
        r.quarters[q].wt_percent = NAN;
    assert_int_equal(ms_plot_report(&r, p, NULL), MS_ERR_INPUT);
    assert_true(tu_contains(ms_error_message(), "no quarter filled"));
    ms_report_clear(&r);
    assert_int_equal(ms_plot_report(NULL, p, NULL), MS_ERR_INPUT);
    /* nothing written, no temporary file left */
    assert_no_stray(dir, (const char *const[]){"folder.png", NULL});
}

/* A made-up campaign: two bead sizes x two contents x three rates, given
 * out of order, some with measurements. */
static size_t fake_campaign(struct ms_plot_case *c, double rate_scale)
{
    static const double rates[3] = {80, 5, 20};
    size_t k = 0;
    for (int i = 0; i < 3; i++)
        for (int d = 0; d < 2; d++)
            for (int w = 0; w < 2; w++) {
                double r = rates[i] * rate_scale;
                c[k] = (struct ms_plot_case){
                    .diameter_um = d ? 250 : 125,
                    .content_wt_percent = w ? 40 : 25,
                    .rate_cm3_s = r,
                    .diff_mean_wt_percent = 1.0 + 2.0 * d + w + 0.02 * r,
                    .diff_spread_wt_percent = i == 1 ? 0.0 : 0.3,
                    .has_measured = i != 0,
                    .measured_diff_wt_percent = 1.4 + 2.0 * d + w + 0.02 * r,
                    .measured_diff_sd_wt_percent = i == 2 ? 0.4 : 0.0};
                k++;
            }
    return k;
}

static void campaign_plots(void **state)
{
    (void)state;
    struct ms_plot_case c[12];
    size_t n = fake_campaign(c, 1.0); /* 5 .. 80 cm3/s: a log axis */
    const char *png = path_in("campaign.png"), *svg = path_in("campaign.svg");
    assert_int_equal(ms_plot_campaign(png, "Made-up campaign (test data)", c, n), MS_OK);
    assert_png(png, MS_PLOT_WIDTH_PX, MS_PLOT_HEIGHT_PX);
    keep(png);
    n = fake_campaign(c, 0.05); /* 0.25 .. 4 cm3/s, a factor 16: log */
    assert_int_equal(ms_plot_campaign(svg, NULL, c, n), MS_OK);
    assert_svg(svg, "End - begin difference");
    /* a factor 4 (linear axis), one case alone */
    struct ms_plot_case lin[3] = {c[0], c[4], c[8]};
    lin[0].rate_cm3_s = 10;
    lin[1].rate_cm3_s = 40;
    lin[2].rate_cm3_s = 20;
    const char *lpng = path_in("campaign_linear.png");
    assert_int_equal(ms_plot_campaign(lpng, "Made-up, linear", lin, 3), MS_OK);
    assert_png(lpng, MS_PLOT_WIDTH_PX, MS_PLOT_HEIGHT_PX);
    keep(lpng);
    const char *single = path_in("campaign_one.svg");
    assert_int_equal(ms_plot_campaign(single, "One case", lin, 1), MS_OK);
    assert_svg(single, "One case");
}

static void campaign_refusals(void **state)
{
    (void)state;
    char dir[1100], p[1200];
    snprintf(dir, sizeof dir, "%s/campaign_refusals", tu_tmpdir());
    assert_int_equal(mkdir(dir, 0700), 0);
    snprintf(p, sizeof p, "%s/c.png", dir);
    struct ms_plot_case c[12];
    size_t n = fake_campaign(c, 1.0);
    assert_int_equal(ms_plot_campaign(p, NULL, c, 0), MS_ERR_INPUT);
    assert_true(tu_contains(ms_error_message(), "n = 0"));
    assert_int_equal(ms_plot_campaign(p, NULL, NULL, 3), MS_ERR_INPUT);
    c[3].rate_cm3_s = NAN;
    assert_int_equal(ms_plot_campaign(p, NULL, c, n), MS_ERR_INPUT);
    assert_true(tu_contains(ms_error_message(), "cases[3].rate_cm3_s is not finite"));
    c[3].rate_cm3_s = 0;
    assert_int_equal(ms_plot_campaign(p, NULL, c, n), MS_ERR_INPUT);
    assert_true(tu_contains(ms_error_message(), "cases[3].rate_cm3_s must be positive"));
    c[3].rate_cm3_s = 5;
    c[7].diff_mean_wt_percent = INFINITY;
    assert_int_equal(ms_plot_campaign(p, NULL, c, n), MS_ERR_INPUT);
    assert_true(tu_contains(ms_error_message(), "cases[7].diff_mean_wt_percent"));
    c[7].diff_mean_wt_percent = 1;
    c[5].diff_spread_wt_percent = -0.1;
    assert_int_equal(ms_plot_campaign(p, NULL, c, n), MS_ERR_INPUT);
    assert_true(tu_contains(ms_error_message(), "cases[5].diff_spread_wt_percent"));
    c[5].diff_spread_wt_percent = 0.1;
    /* measured values count only where has_measured says so */
    c[0].has_measured = 0;
    c[0].measured_diff_wt_percent = NAN;
    c[4].has_measured = 1;
    c[4].measured_diff_sd_wt_percent = NAN;
    assert_int_equal(ms_plot_campaign(p, NULL, c, n), MS_ERR_INPUT);
    assert_true(tu_contains(ms_error_message(), "cases[4].measured_diff_sd_wt_percent"));
    c[4].measured_diff_sd_wt_percent = 0.2;
    snprintf(p, sizeof p, "%s/c.jpg", dir);
    assert_int_equal(ms_plot_campaign(p, NULL, c, n), MS_ERR_INPUT);
    assert_true(tu_contains(ms_error_message(), "c.jpg"));
    assert_int_equal(ms_plot_campaign(dir, NULL, c, n), MS_ERR_INPUT);
    assert_no_stray(dir, (const char *const[]){NULL});
    /* the same cases, fixed, are plotted */
    snprintf(p, sizeof p, "%s/c.png", dir);
    assert_int_equal(ms_plot_campaign(p, NULL, c, n), MS_OK);
    assert_png(p, MS_PLOT_WIDTH_PX, MS_PLOT_HEIGHT_PX);
    assert_no_stray(dir, (const char *const[]){"c.png", NULL});
}

/* A result JSON read back (what compare --plot draws from): the quarters,
 * the profile, seeds, nominal and the name as written. */
static void result_json_read_back(void **state)
{
    (void)state;
    struct ms_report r, back;
    fake_report(&r, 3, 8, 0);
    r.quarters[3].wt_percent = NAN; /* not filled: null in the JSON */
    r.quarters[3].filled = 0;
    r.quarters[2].filled = 0.5;
    snprintf(r.mixture, sizeof r.mixture, "GB125-25");
    r.injection_rate_cm3_s = 20;
    const char *json = path_in("result.json");
    assert_int_equal(ms_report_write_json(&r, json), MS_OK);
    assert_int_equal(ms_report_read_json(json, &back), MS_OK);
    assert_string_equal(back.name, r.name);
    assert_string_equal(back.mixture, "GB125-25");
    assert_near(back.injection_rate_cm3_s, 20, 0);
    assert_near(back.nominal_wt_percent, 25, 0);
    assert_int_equal(back.seeds, 3);
    for (int q = 0; q < 3; q++) {
        assert_near(back.quarters[q].wt_percent, r.quarters[q].wt_percent, 1e-12);
        assert_near(back.quarters[q].wt_se_percent, r.quarters[q].wt_se_percent, 1e-12);
        assert_near(back.quarters[q].x_end_m, r.quarters[q].x_end_m, 1e-15);
    }
    assert_true(isnan(back.quarters[3].wt_percent));
    assert_near(back.quarters[2].filled, 0.5, 0);
    assert_int_equal(back.nprofile, 8);
    assert_near(back.profile[7].wt_percent, r.profile[7].wt_percent, 1e-12);
    assert_false(back.has_comparison);
    ms_report_clear(&back);
    ms_report_clear(&r);
    /* not a result */
    const char *other = path_in("other.json");
    FILE *fp = fopen(other, "w");
    assert_non_null(fp);
    fputs("{\"quarters\": [1, 2, 3, 4], \"nominal_wt_percent\": 25}\n", fp);
    fclose(fp);
    assert_int_equal(ms_report_read_json(other, &back), MS_ERR_INPUT);
    assert_true(tu_contains(ms_error_message(), "quarters[0]"));
    assert_null(back.profile);
}

static size_t slurp_bytes(const char *path, char *buf, size_t n)
{
    return read_all(path, (unsigned char *)buf, n);
}

/* run --plot and compare --plot on a short run (two seeds, 16 bins, the
 * front past quarter 2); the JSON the same bytes with and without. */
static void cli_plots(void **state)
{
    (void)state;
    use_dir("cli_plots");
    const char *j1 = tmp("plain.json"), *j2 = tmp("plotted.json"), *png = tmp("run.png"),
               *svg = tmp("compare.svg"), *sheet = fixture("burnoff/plaque_20cm3s.csv");
    const char *plain[] = {"run", fixture("scenes/demo.ini"), "--quiet",
                           "--set", "numerics.end_time_s=0.05", "--set", "numerics.seeds=2",
                           "--set", "numerics.bins=16", "--measured", sheet, "--json", j1, NULL};
    if (run(plain) != 0)
        fail_msg("stderr: %s", err_text);
    const char *plotted[] = {"run", fixture("scenes/demo.ini"), "--quiet",
                             "--set", "numerics.end_time_s=0.05", "--set", "numerics.seeds=2",
                             "--set", "numerics.bins=16", "--measured", sheet, "--json", j2,
                             "--plot", png, NULL};
    if (run(plotted) != 0)
        fail_msg("stderr: %s", err_text);
    assert_png(png, MS_PLOT_WIDTH_PX, MS_PLOT_HEIGHT_PX);
    static char a[1 << 20], b[1 << 20];
    size_t na = slurp_bytes(j1, a, sizeof a), nb = slurp_bytes(j2, b, sizeof b);
    assert_true(na > 100);
    assert_int_equal(na, nb);
    assert_memory_equal(a, b, na);
    const char *cmp[] = {"compare", j1, sheet, "--plot", svg, NULL};
    if (run(cmp) != 0)
        fail_msg("stderr: %s", err_text);
    assert_true(tu_contains(out_text, "RMSE"));
    assert_svg(svg, "plaque 20 cm3/s");
    /* compare prints the same with and without --plot */
    static char with_plot[1 << 16];
    snprintf(with_plot, sizeof with_plot, "%s", out_text);
    const char *cmp_plain[] = {"compare", j1, sheet, NULL};
    assert_int_equal(run(cmp_plain), 0);
    assert_string_equal(out_text, with_plot);
    keep(png);
}

/* Bad --plot paths fail before any work, exit 2, and leave no file. */
static void cli_plot_refusals(void **state)
{
    (void)state;
    use_dir("cli_plot_refusals");
    const char *json = tmp("r.json");
    const char *bad_ext[] = {"run", fixture("scenes/demo.ini"), "--quiet", "--json", json,
                             "--plot", tmp("r.pdf"), NULL};
    assert_int_equal(run(bad_ext), 2);
    assert_err_has("--plot");
    assert_err_has(".png or .svg");
    assert_false(exists(json)); /* refused before the run */
    assert_int_equal(mkdir(tmp("dir.svg"), 0700), 0);
    const char *dir[] = {"run", fixture("scenes/demo.ini"), "--quiet", "--plot", tmp("dir.svg"),
                         NULL};
    assert_int_equal(run(dir), 2);
    assert_err_has("a directory");
    const char *same[] = {"run", fixture("scenes/demo.ini"), "--quiet", "--csv", tmp("x.png"),
                          "--plot", tmp("x.png"), NULL};
    assert_int_equal(run(same), 2);
    assert_err_has("the same file");
    const char *dry[] = {"run", fixture("scenes/demo.ini"), "--dry-run", "--plot", tmp("d.png"),
                         NULL};
    assert_int_equal(run(dry), 2);
    const char *cmp[] = {"compare", fixture("burnoff/plaque_20cm3s.csv"),
                         fixture("burnoff/plaque_20cm3s.csv"), "--plot", tmp("c.gif"), NULL};
    assert_int_equal(run(cmp), 2);
    assert_err_has("c.gif");
    const char *cmp_missing[] = {"compare", "/nonexistent/r.json",
                                 fixture("burnoff/plaque_20cm3s.csv"), "--plot",
                                 tmp("nope/c.png"), NULL};
    assert_int_equal(run(cmp_missing), 2);
    assert_err_has("does not exist");
    assert_false(exists(tmp("r.pdf")));
    assert_false(exists(tmp("d.png")));
    assert_false(exists(tmp("c.gif")));
    assert_false(exists(tmp("x.png")));
    /* compare on a result JSON with a profile the plot cannot use */
    const char *broken = write_file("broken.json",
                                    "{\"name\": \"x\", \"nominal_wt_percent\": 25, \"quarters\": ["
                                    "{\"x_start_m\": 0, \"x_end_m\": 0.02, \"wt_percent\": 22},"
                                    "{\"x_start_m\": 0.02, \"x_end_m\": 0.04, \"wt_percent\": 23},"
                                    "{\"x_start_m\": 0.04, \"x_end_m\": 0.06, \"wt_percent\": 26},"
                                    "{\"x_start_m\": 0.06, \"x_end_m\": 0.08, \"wt_percent\": 28}],"
                                    "\"profile\": [{\"x_start_m\": 0}]}\n");
    const char *cmp_broken[] = {"compare", broken, fixture("burnoff/plaque_20cm3s.csv"),
                                "--mixture", "25wt%-125um", "--rate", "20", "--plot",
                                tmp("b.png"), NULL};
    assert_int_equal(run(cmp_broken), 2);
    assert_err_has("profile[0]");
    assert_false(exists(tmp("b.png")));
}

int main(int argc, char **argv)
{
    if (cli_test_args(argc, argv, "test_plot"))
        return 2;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(report_png_and_svg), cmocka_unit_test(report_refusals),
        cmocka_unit_test(content_map_drawn),
        cmocka_unit_test(campaign_plots),     cmocka_unit_test(campaign_refusals),
        cmocka_unit_test(result_json_read_back),
        cmocka_unit_test(cli_plots),          cmocka_unit_test(cli_plot_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
