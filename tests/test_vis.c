/* ParaView outputs end to end (src/vis): `run --particles` and `convert
 * --xdmf`. The XDMF is parsed with libxml2 and every HDF5 DataItem it
 * references is looked up in its file: the dataset exists with the stated
 * dimensions and number type, HyperSlabs lie inside it and give as many
 * values as the grid has nodes, times increase; the last particle frame
 * agrees with the run's report. Refusals, and no file left by a failed run.
 *
 * usage: test_vis MOLDSEG FIXTURES */
#include "testutil.h"
#include "cli_testutil.h"

#include "moldseg/run.h"
#include "moldseg/vis.h"

#include <dirent.h>
#include <signal.h>
#include <hdf5.h>
#include <json-c/json.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>

/* ---- the XDMF checker ------------------------------------------------- */

#define MAX_FRAMES 512
#define MAX_COLL 8

/* What a frame (a Uniform grid) says. */
struct frame {
    double t;
    unsigned long long nodes;          /* from the topology */
    char state_file[PATH_MAX];         /* particles: the state HyperSlab's file and dataset */
    char state_dset[128];
    unsigned long long state_start, state_count;
    char attrs[256];                   /* names of its attributes, " "-separated */
};
struct collection {
    char name[64];
    size_t n;
    struct frame f[MAX_FRAMES];
};
struct xdmf {
    size_t n;
    struct collection c[MAX_COLL];
    size_t items;                      /* HDF DataItems checked */
    char dir[PATH_MAX];                /* the sidecar's folder */
};

static char *prop(xmlNode *n, const char *name)
{
    return (char *)xmlGetProp(n, (const xmlChar *)name);
}

static int is(xmlNode *n, const char *tag)
{
    return n && n->type == XML_ELEMENT_NODE && strcmp((const char *)n->name, tag) == 0;
}

/* Numbers of a space-separated list into v (at most max); their count. */
static int numbers(const char *s, unsigned long long *v, int max)
{
    int k = 0;
    char *end;
    while (s && *s && k < max) {
        while (*s == ' ' || *s == '\n' || *s == '\t')
            s++;
        if (!*s)
            break;
        v[k++] = strtoull(s, &end, 10);
        if (end == s)
            fail_msg("XDMF: '%s' is not a list of integers", s);
        s = end;
    }
    return k;
}

static unsigned long long product(const unsigned long long *v, int k)
{
    unsigned long long p = 1;
    for (int i = 0; i < k; i++)
        p *= v[i];
    return p;
}

/* Check one Format="HDF" DataItem against its file; its dims into dims
 * (rank returned), file and dataset into file/dset. */
static int check_hdf_item(struct xdmf *x, xmlNode *item, unsigned long long *dims, char *file,
                          char *dset)
{
    char *text = (char *)xmlNodeGetContent(item);
    char *colon = text ? strstr(text, ":/") : NULL;
    if (!colon)
        fail_msg("XDMF: HDF DataItem '%s' is not FILE:/PATH", text ? text : "");
    *colon = '\0';
    int k = text[0] == '/' ? snprintf(file, PATH_MAX, "%s", text)
                           : snprintf(file, PATH_MAX, "%.*s/%s", PATH_MAX / 2, x->dir, text);
    if (k < 0 || k >= PATH_MAX)
        fail_msg("XDMF: path %s too long", text);
    snprintf(dset, 128, "%s", colon + 1);
    xmlFree(text);
    char *d = prop(item, "Dimensions"), *nt = prop(item, "NumberType"), *pr = prop(item, "Precision");
    assert_non_null(d);
    assert_non_null(nt);
    assert_non_null(pr);
    int rank = numbers(d, dims, 3);
    hid_t f = H5Fopen(file, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0)
        fail_msg("XDMF references %s, which does not open", file);
    if (H5Lexists(f, dset, H5P_DEFAULT) <= 0)
        fail_msg("XDMF references %s:%s, which does not exist", file, dset);
    hid_t ds = H5Dopen2(f, dset, H5P_DEFAULT);
    hid_t sp = H5Dget_space(ds);
    hsize_t hd[8];
    int hr = H5Sget_simple_extent_dims(sp, hd, NULL);
    if (hr != rank)
        fail_msg("%s:%s has rank %d, the XDMF says %d (%s)", file, dset, hr, rank, d);
    for (int k = 0; k < rank; k++)
        if (hd[k] != dims[k])
            fail_msg("%s:%s dim %d is %llu, the XDMF says %llu", file, dset, k,
                     (unsigned long long)hd[k], dims[k]);
    hid_t t = H5Dget_type(ds);
    H5T_class_t cls = H5Tget_class(t);
    size_t size = H5Tget_size(t);
    const char *want = cls == H5T_FLOAT                         ? "Float"
                       : cls != H5T_INTEGER                     ? "?"
                       : H5Tget_sign(t) == H5T_SGN_2            ? (size == 1 ? "Char" : "Int")
                                                                : (size == 1 ? "UChar" : "UInt");
    if (strcmp(want, nt) != 0 || (size_t)atoi(pr) != size)
        fail_msg("%s:%s is %s of %zu bytes, the XDMF says %s %s", file, dset, want, size, nt, pr);
    H5Tclose(t);
    H5Sclose(sp);
    H5Dclose(ds);
    H5Fclose(f);
    xmlFree(d);
    xmlFree(nt);
    xmlFree(pr);
    x->items++;
    return rank;
}

/* A DataItem as an array: an HDF item, an inline XML item, or a HyperSlab
 * of an HDF item (start and count per dim checked against it). The number
 * of values it gives; a HyperSlab's file, dataset, start and count of its
 * first dim into the last arguments. */
static unsigned long long check_item(struct xdmf *x, xmlNode *item, char *file, char *dset,
                                     unsigned long long *start0, unsigned long long *count0)
{
    assert_true(is(item, "DataItem"));
    char *type = prop(item, "ItemType"), *fmt = prop(item, "Format"), *d = prop(item, "Dimensions");
    assert_non_null(d);
    unsigned long long outer[3];
    int orank = numbers(d, outer, 3);
    unsigned long long n = product(outer, orank);
    char f[PATH_MAX], ds[128];
    unsigned long long dims[3];
    if (type && strcmp(type, "HyperSlab") == 0) {
        xmlNode *sel = item->children, *src;
        while (sel && !is(sel, "DataItem"))
            sel = sel->next;
        assert_non_null(sel);
        src = sel->next;
        while (src && !is(src, "DataItem"))
            src = src->next;
        assert_non_null(src);
        char *sf = prop(src, "Format");
        assert_string_equal(sf, "HDF");
        xmlFree(sf);
        int rank = check_hdf_item(x, src, dims, f, ds);
        char *st = (char *)xmlNodeGetContent(sel);
        unsigned long long v[9];
        if (numbers(st, v, 9) != 3 * rank)
            fail_msg("HyperSlab selection '%s' is not 3 x %d", st, rank);
        xmlFree(st);
        for (int k = 0; k < rank; k++) {
            if (v[rank + k] != 1)
                fail_msg("HyperSlab of %s: stride %llu", ds, v[rank + k]);
            if (v[k] + v[2 * rank + k] > dims[k])
                fail_msg("HyperSlab of %s: %llu + %llu beyond %llu", ds, v[k], v[2 * rank + k],
                         dims[k]);
        }
        if (product(v + 2 * rank, rank) != n)
            fail_msg("HyperSlab of %s selects %llu values, shown as %s", ds,
                     product(v + 2 * rank, rank), d);
        if (file) {
            snprintf(file, PATH_MAX, "%s", f);
            snprintf(dset, 128, "%s", ds);
            *start0 = v[0];
            *count0 = v[2 * rank];
        }
    } else if (fmt && strcmp(fmt, "HDF") == 0) {
        check_hdf_item(x, item, dims, f, ds);
    } else {
        assert_string_equal(fmt, "XML");
        char *text = (char *)xmlNodeGetContent(item);
        int k = 0;
        char *s = text, *end;
        while (s && *s) {
            strtod(s, &end);
            if (end == s)
                break;
            k++;
            s = end;
        }
        if ((unsigned long long)k != n)
            fail_msg("inline DataItem '%s': %d values, Dimensions %s", text, k, d);
        xmlFree(text);
    }
    xmlFree(type);
    xmlFree(fmt);
    xmlFree(d);
    return n;
}

static xmlNode *child(xmlNode *n, const char *tag)
{
    for (xmlNode *c = n ? n->children : NULL; c; c = c->next)
        if (is(c, tag))
            return c;
    return NULL;
}

static void check_grid(struct xdmf *x, xmlNode *g, struct frame *fr)
{
    memset(fr, 0, sizeof *fr);
    xmlNode *time = child(g, "Time"), *topo = child(g, "Topology"), *geo = child(g, "Geometry");
    assert_non_null(time);
    assert_non_null(topo);
    assert_non_null(geo);
    char *tv = prop(time, "Value");
    assert_non_null(tv);
    fr->t = strtod(tv, NULL);
    xmlFree(tv);
    char *tt = prop(topo, "TopologyType"), *gt = prop(geo, "GeometryType");
    unsigned long long dims[3];
    int rank = 0;
    if (strcmp(tt, "Polyvertex") == 0) {
        char *ne = prop(topo, "NumberOfElements");
        fr->nodes = strtoull(ne, NULL, 10);
        xmlFree(ne);
        xmlNode *conn = child(topo, "DataItem");
        if (conn) /* the connectivity: one node an element */
            assert_int_equal(check_item(x, conn, NULL, NULL, NULL, NULL), fr->nodes);
        assert_string_equal(gt, "XYZ");
        assert_int_equal(check_item(x, child(geo, "DataItem"), NULL, NULL, NULL, NULL),
                         3 * fr->nodes);
    } else {
        assert_string_equal(tt, "2DRectMesh");
        char *d = prop(topo, "Dimensions");
        rank = numbers(d, dims, 3);
        xmlFree(d);
        assert_int_equal(rank, 2);
        fr->nodes = dims[0] * dims[1];
        assert_string_equal(gt, "VXVY");
        xmlNode *vx = child(geo, "DataItem"), *vy = vx ? vx->next : NULL;
        while (vy && !is(vy, "DataItem"))
            vy = vy->next;
        assert_int_equal(check_item(x, vx, NULL, NULL, NULL, NULL), dims[1]); /* fastest */
        assert_int_equal(check_item(x, vy, NULL, NULL, NULL, NULL), dims[0]);
    }
    xmlFree(tt);
    xmlFree(gt);
    for (xmlNode *a = g->children; a; a = a->next) {
        if (!is(a, "Attribute"))
            continue;
        char *name = prop(a, "Name"), *center = prop(a, "Center");
        assert_string_equal(center, "Node");
        size_t len = strlen(fr->attrs);
        snprintf(fr->attrs + len, sizeof fr->attrs - len, "%s%s", len ? " " : "", name);
        int state = strcmp(name, "state") == 0;
        unsigned long long n = check_item(x, child(a, "DataItem"), state ? fr->state_file : NULL,
                                          state ? fr->state_dset : NULL, &fr->state_start,
                                          &fr->state_count);
        if (n != fr->nodes)
            fail_msg("attribute %s: %llu values on %llu nodes", name, n, fr->nodes);
        xmlFree(name);
        xmlFree(center);
    }
}

/* Parse and check a sidecar: every temporal collection of the Domain. */
static void check_xdmf(const char *path, struct xdmf *x)
{
    memset(x, 0, sizeof *x);
    char real[PATH_MAX];
    assert_non_null(realpath(path, real));
    snprintf(x->dir, sizeof x->dir, "%s", real);
    *strrchr(x->dir, '/') = '\0';
    xmlDoc *doc = xmlReadFile(path, NULL, XML_PARSE_NONET);
    if (!doc)
        fail_msg("%s: not well-formed XML", path);
    xmlNode *root = xmlDocGetRootElement(doc);
    assert_true(is(root, "Xdmf"));
    xmlNode *dom = child(root, "Domain");
    assert_non_null(dom);
    for (xmlNode *c = dom->children; c; c = c->next) {
        if (!is(c, "Grid"))
            continue;
        char *gt = prop(c, "GridType"), *ct = prop(c, "CollectionType"), *name = prop(c, "Name");
        assert_string_equal(gt, "Collection");
        assert_string_equal(ct, "Temporal");
        assert_true(x->n < MAX_COLL);
        struct collection *col = &x->c[x->n++];
        snprintf(col->name, sizeof col->name, "%s", name);
        for (xmlNode *g = c->children; g; g = g->next) {
            if (!is(g, "Grid"))
                continue;
            assert_true(col->n < MAX_FRAMES);
            check_grid(x, g, &col->f[col->n]);
            if (col->n > 0 && !(col->f[col->n].t > col->f[col->n - 1].t))
                fail_msg("%s: collection %s: time %.17g after %.17g", path, name,
                         col->f[col->n].t, col->f[col->n - 1].t);
            col->n++;
        }
        xmlFree(gt);
        xmlFree(ct);
        xmlFree(name);
    }
    xmlFreeDoc(doc);
}

static const struct collection *find_collection(const struct xdmf *x, const char *name)
{
    for (size_t k = 0; k < x->n; k++)
        if (strcmp(x->c[k].name, name) == 0)
            return &x->c[k];
    fail_msg("no collection %s in the sidecar", name);
    return NULL;
}

/* n values [start, start + n) of a 1-D dataset (memory type mt). */
static void read_rows(const char *file, const char *dset, hid_t mt, unsigned long long start,
                      unsigned long long n, void *out)
{
    hid_t f = H5Fopen(file, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    hid_t d = H5Dopen2(f, dset, H5P_DEFAULT);
    assert_true(d >= 0);
    hid_t fs = H5Dget_space(d);
    hsize_t s[1] = {start}, c[1] = {n};
    H5Sselect_hyperslab(fs, H5S_SELECT_SET, s, NULL, c, NULL);
    hid_t ms = H5Screate_simple(1, c, NULL);
    assert_true(H5Dread(d, mt, ms, fs, H5P_DEFAULT, out) >= 0);
    H5Sclose(ms);
    H5Sclose(fs);
    H5Dclose(d);
    H5Fclose(f);
}

static long long json_count(json_object *root, const char *key)
{
    json_object *pa, *v;
    assert_true(json_object_object_get_ex(root, "particles", &pa));
    assert_true(json_object_object_get_ex(pa, key, &v));
    return json_object_get_int64(v);
}

/* Files in the test's folder whose name starts with `prefix`. */
static int files_starting(const char *prefix)
{
    DIR *d = opendir(test_dir);
    assert_non_null(d);
    int n = 0;
    for (struct dirent *e; (e = readdir(d));)
        n += strncmp(e->d_name, prefix, strlen(prefix)) == 0;
    closedir(d);
    return n;
}

/* ---- the tests -------------------------------------------------------- */

/* A short demo (250 um beads, 0.75 mm strip, 0.3 s; the depth rule with a
 * shallow theta, so that all three states occur by the end). */
#define SHORT_RUN "--set", "filler.diameter_um=250", "--set", "geometry.strip_width_mm=0.75", \
                  "--set", "numerics.end_time_s=0.3", "--set", "numerics.capture=depth", \
                  "--set", "numerics.theta=0.05"

static void particles_match_the_report(void **state)
{
    (void)state;
    use_dir("particles_match_the_report");
    const char *with[] = {"run", fixture("scenes/demo.ini"), SHORT_RUN, "--json", tmp("a.json"),
                          "--particles", tmp("beads.h5"), NULL};
    assert_int_equal(run(with), 0);
    assert_err_has("particle frame(s) written to");
    const char *without[] = {"run", fixture("scenes/demo.ini"), SHORT_RUN, "--quiet", "--json",
                             tmp("b.json"), NULL};
    assert_int_equal(run(without), 0);
    /* the report is the same bytes with --particles as without */
    static char ta[1 << 15], tb[1 << 15];
    slurp(tmp("a.json"), ta, sizeof ta);
    slurp(tmp("b.json"), tb, sizeof tb);
    assert_true(strlen(ta) > 100);
    assert_string_equal(ta, tb);

    assert_true(exists(tmp("beads.xmf"))); /* the sidecar: beads.h5 -> beads.xmf */
    static struct xdmf x;
    check_xdmf(tmp("beads.xmf"), &x);
    assert_int_equal(x.n, 1);
    const struct collection *c = find_collection(&x, "beads");
    /* the default: 50 frames over the run (the start has no bead yet) */
    assert_int_equal(c->n, 50);
    assert_true(x.items >= 6 * c->n);
    json_object *rj = json_object_from_file(tmp("a.json"));
    assert_non_null(rj);
    const struct frame *last = &c->f[c->n - 1];
    assert_near(last->t, 0.3, 1e-4);
    assert_string_equal(last->attrs, "diameter state capture_time id");
    long long inserted = json_count(rj, "inserted");
    assert_int_equal(last->nodes, inserted);
    /* frames grow: beads are never removed */
    for (size_t k = 1; k < c->n; k++)
        assert_true(c->f[k].nodes >= c->f[k - 1].nodes);
    /* the last frame's states are the report's counts */
    size_t n = (size_t)last->nodes;
    unsigned char *st = malloc(n);
    double *cap = malloc(n * sizeof *cap), *dia = malloc(n * sizeof *dia);
    int32_t *id = malloc(n * sizeof *id);
    assert_true(st && cap && dia && id);
    assert_int_equal(last->state_count, n);
    read_rows(last->state_file, last->state_dset, H5T_NATIVE_UCHAR, last->state_start, n, st);
    read_rows(last->state_file, "/capture_time", H5T_NATIVE_DOUBLE, last->state_start, n, cap);
    read_rows(last->state_file, "/diameter", H5T_NATIVE_DOUBLE, last->state_start, n, dia);
    read_rows(last->state_file, "/id", H5T_NATIVE_INT32, last->state_start, n, id);
    long long count[3] = {0, 0, 0};
    for (size_t i = 0; i < n; i++) {
        assert_true(st[i] <= 2);
        count[st[i]]++;
        assert_int_equal(id[i], (int32_t)i);
        assert_near(dia[i], 250e-6, 1e-12);
        /* a capture time exactly for the frozen beads, within the run */
        if (st[i] == MS_P_FROZEN)
            assert_true(cap[i] >= 0.0 && cap[i] <= last->t);
        else
            assert_true(isnan(cap[i]));
    }
    assert_int_equal(count[MS_P_GATE], json_count(rj, "in_gate"));
    assert_int_equal(count[MS_P_MELT], json_count(rj, "in_melt"));
    assert_int_equal(count[MS_P_FROZEN], json_count(rj, "frozen"));
    assert_true(count[MS_P_FROZEN] > 0 && count[MS_P_MELT] > 0 && count[MS_P_GATE] > 0);
    free(st);
    free(cap);
    free(dia);
    free(id);
    json_object_put(rj);

    /* the file's own frame index and attributes */
    hid_t f = H5Fopen(tmp("beads.h5"), H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    int complete = 0;
    hid_t a = H5Aopen(f, "complete", H5P_DEFAULT);
    assert_true(a >= 0 && H5Aread(a, H5T_NATIVE_INT, &complete) >= 0);
    H5Aclose(a);
    assert_int_equal(complete, 1);
    H5Fclose(f);
    double t[50];
    uint64_t off[50], cnt[50];
    read_rows(tmp("beads.h5"), "/time", H5T_NATIVE_DOUBLE, 0, 50, t);
    read_rows(tmp("beads.h5"), "/offset", H5T_NATIVE_UINT64, 0, 50, off);
    read_rows(tmp("beads.h5"), "/count", H5T_NATIVE_UINT64, 0, 50, cnt);
    for (size_t k = 0; k < 50; k++) {
        assert_true(t[k] == c->f[k].t); /* %.17g: the same double */
        assert_int_equal(cnt[k], c->f[k].nodes);
        if (k)
            assert_int_equal(off[k], off[k - 1] + cnt[k - 1]);
    }
}

static void particles_every(void **state)
{
    (void)state;
    use_dir("particles_every");
    /* frames at the first step boundary at or after each 0.01 s (dt is
     * about 1e-5 s here), the last at the end time */
    const char *args[] = {"run", fixture("scenes/demo.ini"), "--set", "filler.diameter_um=250",
                          "--set", "geometry.strip_width_mm=0.75", "--set",
                          "numerics.end_time_s=0.05", "--quiet", "--particles",
                          tmp("p.hdf5"), "--every", "0.01", NULL};
    assert_int_equal(run(args), 0);
    assert_false(exists(tmp("p.hdf5.xmf")));
    static struct xdmf x;
    check_xdmf(tmp("p.xmf"), &x);
    const struct collection *c = find_collection(&x, "beads");
    assert_int_equal(c->n, 5);
    for (size_t k = 0; k < c->n; k++) {
        assert_true(c->f[k].t >= 0.01 * (double)(k + 1) - 1e-12);
        assert_true(c->f[k].t < 0.01 * (double)(k + 1) + 1e-4);
    }
}

static void sidecar_names(void **state)
{
    (void)state;
    const char *cases[][2] = {{"beads.h5", "beads.xmf"},     {"a/b.hdf5", "a/b.xmf"},
                              {"c.hdf", "c.xmf"},            {"beads", "beads.xmf"},
                              {"d.h5/e", "d.h5/e.xmf"},      {"dir/.h5", "dir/.h5.xmf"},
                              {"f.H5", "f.H5.xmf"}};
    char out[64];
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        assert_int_equal(ms_vis_sidecar_path(cases[k][0], out, sizeof out), MS_OK);
        assert_string_equal(out, cases[k][1]);
    }
    assert_int_equal(ms_vis_sidecar_path("a-long-name.h5", out, 8), MS_ERR_INPUT);
}

static void particles_refused(void **state)
{
    (void)state;
    use_dir("particles_refused");
    const char *every_alone[] = {"run", fixture("scenes/demo.ini"), "--every", "0.01", NULL};
    assert_int_equal(run(every_alone), 2);
    assert_err_has("--every needs --particles");
    const char *bad_every[] = {"0", "-1", "abc", "inf"};
    for (size_t k = 0; k < 4; k++) {
        const char *args[] = {"run", fixture("scenes/demo.ini"), "--particles", tmp("x.h5"),
                              "--every", bad_every[k], NULL};
        assert_int_equal(run(args), 2);
        assert_err_has("--every needs a positive number");
    }
    const char *to_dir[] = {"run", fixture("scenes/demo.ini"), "--particles", test_dir, NULL};
    assert_int_equal(run(to_dir), 2);
    assert_err_has("is a directory");
    /* the sidecar's name a directory */
    assert_int_equal(mkdir(tmp("d.xmf"), 0700), 0);
    const char *side_dir[] = {"run", fixture("scenes/demo.ini"), "--particles", tmp("d.h5"),
                              NULL};
    assert_int_equal(run(side_dir), 2);
    assert_err_has("XDMF sidecar");
    const char *to_stdout[] = {"run", fixture("scenes/demo.ini"), "--particles", "-", NULL};
    assert_int_equal(run(to_stdout), 2);
    const char *dry[] = {"run", fixture("scenes/demo.ini"), "--dry-run", "--particles",
                         tmp("y.h5"), NULL};
    assert_int_equal(run(dry), 2);
    /* the particles file is not another output, even before either exists */
    const char *same[] = {"run", fixture("scenes/demo.ini"), "--particles", tmp("x.h5"),
                          "--json", tmp("x.h5"), NULL};
    assert_int_equal(run(same), 2);
    assert_err_has("--particles");
    assert_err_has("the same file");
    assert_int_equal(files_starting("x."), 0);
    assert_int_equal(files_starting("y."), 0);
    assert_int_equal(files_starting("d.h5"), 0);
}

/* A run stopped after its particles file was started (SIGINT once the
 * temporary file exists: the run is then past the open and, the full demo
 * taking minutes, stepping) leaves no particles file, no sidecar and no
 * temporary file. */
static void failed_run_leaves_no_file(void **state)
{
    (void)state;
    use_dir("failed_run_leaves_no_file");
    const char *args[] = {"run", fixture("scenes/demo.ini"), "--particles", tmp("beads.h5"),
                          "--every", "0.001", "--json", tmp("out.json"), NULL};
    pid_t pid = start(args);
    /* wait for the temporary file (not for a time): at most a minute */
    for (int k = 0; k < 6000 && files_starting("beads.h5.tmp") == 0; k++)
        usleep(10000);
    assert_int_equal(files_starting("beads.h5.tmp"), 1);
    kill(pid, SIGINT);
    assert_int_equal(finish(pid), 130);
    assert_err_has("stopped (signal 2) at t = ");
    assert_int_equal(files_starting("beads"), 0);
    assert_int_equal(files_starting("out.json"), 0);
}

static void cache_sidecar(void **state)
{
    (void)state;
    use_dir("cache_sidecar");
    const char *cache = tmp("c5.h5"), *xmf = tmp("c5.xmf");
    const char *conv[] = {"convert", fixture("plaque_5cm3s/fill_time.csv"),
                          fixture("plaque_5cm3s/velocity.csv"), fixture("plaque_5cm3s/frozen.csv"),
                          fixture("plaque_5cm3s/temperature.csv"), "-o", cache, "--xdmf", xmf,
                          "--quiet", NULL};
    assert_int_equal(run(conv), 0);
    static struct xdmf x;
    check_xdmf(xmf, &x);
    assert_int_equal(x.n, 3);
    const struct collection *v = find_collection(&x, "velocity");
    const struct collection *fr = find_collection(&x, "frozen");
    const struct collection *te = find_collection(&x, "temperature");
    /* one grid a frame of the cache (26 frames, 81 stations x 41 layers) */
    assert_int_equal(v->n, 26);
    assert_int_equal(fr->n, 26);
    assert_int_equal(te->n, 26);
    assert_int_equal(v->f[0].nodes, 81 * 41);
    assert_int_equal(fr->f[0].nodes, 81);
    assert_string_equal(v->f[0].attrs, "u");
    assert_string_equal(fr->f[0].attrs, "frozen_fraction valid");
    assert_string_equal(te->f[0].attrs, "temperature");
    assert_near(v->f[25].t, 2.56, 1e-9);
    /* every grid references the cache by its name (same folder) */
    static char text[1 << 20];
    slurp(xmf, text, sizeof text);
    assert_true(tu_contains(text, ">c5.h5:/velocity/u<"));

    /* the sidecar of an existing cache, in another folder: the cache by
     * its absolute path */
    const char *only[] = {"convert", fixture("plaque_5cm3s/plaque.h5"), "--xdmf", tmp("p.xmf"),
                          NULL};
    assert_int_equal(run(only), 0);
    check_xdmf(tmp("p.xmf"), &x);
    assert_true(find_collection(&x, "velocity")->n > 1);
    slurp(tmp("p.xmf"), text, sizeof text);
    char abs[PATH_MAX + 32];
    snprintf(abs, sizeof abs, ">%s:/velocity/u<", fixture("plaque_5cm3s/plaque.h5"));
    assert_true(tu_contains(text, abs));

    /* an export with w: both velocity components */
    write_file("wf.csv", "node,x_mm,y_mm,z_mm,fill_time_s\n1,0,0,0,0\n2,10,0,0,0.5\n"
                         "3,20,0,0,1.0\n");
    static char rows[4096];
    size_t len = (size_t)snprintf(rows, sizeof rows, "time_s,node,x_mm,zeta,u_m_s,w_m_s\n");
    for (int t = 0; t < 2; t++)
        for (int n = 1; n <= 3; n++)
            for (int z = -1; z <= 1; z++)
                len += (size_t)snprintf(rows + len, sizeof rows - len, "%d,%d,%d,%d,0.1,0.01\n", t,
                                        n, 10 * (n - 1), z);
    write_file("wv.csv", rows);
    const char *with_w[] = {"convert", tmp("wf.csv"), tmp("wv.csv"), "-o", tmp("w.h5"), "--xdmf",
                            tmp("w.xmf"), "--quiet", NULL};
    assert_int_equal(run(with_w), 0);
    check_xdmf(tmp("w.xmf"), &x);
    assert_int_equal(x.n, 1);
    v = find_collection(&x, "velocity");
    assert_int_equal(v->n, 2);
    assert_int_equal(v->f[1].nodes, 9);
    assert_string_equal(v->f[1].attrs, "u w");

    /* refusals: no -o and not one cache; a sidecar that is a directory (before any
     * work: no cache written); not a cache */
    const char *no_o[] = {"convert", fixture("plaque_5cm3s/velocity.csv"),
                          fixture("plaque_5cm3s/fill_time.csv"), "--xdmf", tmp("n.xmf"), NULL};
    assert_int_equal(run(no_o), 2);
    assert_int_equal(mkdir(tmp("dir.xmf"), 0700), 0);
    const char *to_dir[] = {"convert", fixture("plaque_5cm3s/fill_time.csv"),
                            fixture("plaque_5cm3s/velocity.csv"), "-o", tmp("n.h5"), "--xdmf",
                            tmp("dir.xmf"), NULL};
    assert_int_equal(run(to_dir), 2);
    assert_err_has("is a directory");
    assert_false(exists(tmp("n.h5")));
    const char *not_cache[] = {"convert", fixture("plaque_5cm3s/velocity.csv"), "--xdmf",
                               tmp("n.xmf"), NULL};
    assert_int_equal(run(not_cache), 2);
    assert_false(exists(tmp("n.xmf")));
    const char *same[] = {"convert", fixture("plaque_5cm3s/fill_time.csv"),
                          fixture("plaque_5cm3s/velocity.csv"), "-o", tmp("s.h5"), "--xdmf",
                          tmp("s.h5"), NULL};
    assert_int_equal(run(same), 2);
    assert_false(exists(tmp("s.h5")));
}


/* n values of a dataset of `rank` dims read whole (memory type mt); its
 * dims into dims. */
static void read_all(hid_t f, const char *dset, hid_t mt, int rank, hsize_t *dims, void *out,
                     size_t cap)
{
    hid_t d = H5Dopen2(f, dset, H5P_DEFAULT);
    assert_true(d >= 0);
    hid_t fs = H5Dget_space(d);
    assert_int_equal(H5Sget_simple_extent_ndims(fs), rank);
    H5Sget_simple_extent_dims(fs, dims, NULL);
    hsize_t n = 1;
    for (int k = 0; k < rank; k++)
        n *= dims[k];
    assert_true(n <= cap);
    assert_true(H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) >= 0);
    H5Sclose(fs);
    H5Dclose(d);
}

static int attr_double(hid_t f, const char *name, double *v)
{
    hid_t a = H5Aopen(f, name, H5P_DEFAULT);
    int bad = a < 0 || H5Aread(a, H5T_NATIVE_DOUBLE, v) < 0;
    if (a >= 0)
        H5Aclose(a);
    return bad ? -1 : 0;
}

/* --content-map: on the export's stations and layers, the seeds pooled;
 * every cell's content recomputed here from its beads and its filled
 * volume; NaN exactly beyond the front; the report the same bytes. */
#define MAP_RUN "--set", "filler.diameter_um=250", "--set", "geometry.strip_width_mm=0.75", \
                "--set", "numerics.end_time_s=0.05", "--set", "numerics.seeds=2"

static void content_map(void **state)
{
    (void)state;
    use_dir("content_map");
    const char *with[] = {"run", fixture("scenes/demo.ini"), MAP_RUN, "--json", tmp("a.json"),
                          "--content-map", tmp("map.h5"), NULL};
    assert_int_equal(run(with), 0);
    assert_err_has("content map (");
    const char *without[] = {"run", fixture("scenes/demo.ini"), MAP_RUN, "--quiet", "--json",
                             tmp("b.json"), NULL};
    assert_int_equal(run(without), 0);
    static char ta[1 << 15], tb[1 << 15];
    slurp(tmp("a.json"), ta, sizeof ta);
    slurp(tmp("b.json"), tb, sizeof tb);
    assert_string_equal(ta, tb);

    /* the export's stations and layers, the plan's geometry */
    struct ms_scene sc;
    ms_scene_init(&sc);
    assert_int_equal(ms_scene_load(&sc, fixture("scenes/demo.ini")), MS_OK);
    const char *sets[] = {"filler.diameter_um=250", "geometry.strip_width_mm=0.75",
                          "numerics.end_time_s=0.05", "numerics.seeds=2"};
    for (size_t k = 0; k < 4; k++)
        assert_int_equal(ms_scene_set(&sc, sets[k]), MS_OK);
    assert_int_equal(ms_scene_validate(&sc), MS_OK);
    ms_fields *fl = NULL;
    assert_int_equal(ms_run_load_fields(&sc, NULL, 0, &fl), MS_OK);
    struct ms_plan pl;
    assert_int_equal(ms_dem_plan(&sc, fl, &pl), MS_OK);
    size_t nx = ms_fields_n_stations(fl), nl = ms_fields_n_layers(fl);

    hid_t f = H5Fopen(tmp("map.h5"), H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    static double x[4096], z[4096], wt[1 << 18];
    static unsigned long long cnt[1 << 18];
    hsize_t d1[1], d2[2];
    read_all(f, "/x_m", H5T_NATIVE_DOUBLE, 1, d1, x, 4096);
    assert_int_equal(d1[0], nx);
    read_all(f, "/zeta", H5T_NATIVE_DOUBLE, 1, d1, z, 4096);
    assert_int_equal(d1[0], nl);
    read_all(f, "/wt_percent", H5T_NATIVE_DOUBLE, 2, d2, wt, 1 << 18);
    assert_true(d2[0] == nx && d2[1] == nl);
    read_all(f, "/particles", H5T_NATIVE_ULLONG, 2, d2, cnt, 1 << 18);
    assert_true(d2[0] == nx && d2[1] == nl);
    for (size_t i = 0; i < nx; i++)
        assert_true(x[i] == ms_fields_station_x_m(fl, i));
    for (size_t j = 0; j < nl; j++)
        assert_true(z[j] == ms_fields_layers(fl)[j]);
    double nominal = 0, front = 0;
    unsigned long long seeds = 0;
    assert_int_equal(attr_double(f, "nominal_wt_percent", &nominal), 0);
    assert_int_equal(attr_double(f, "front_x_m", &front), 0);
    hid_t a = H5Aopen(f, "seeds", H5P_DEFAULT);
    assert_true(a >= 0 && H5Aread(a, H5T_NATIVE_ULLONG, &seeds) >= 0);
    H5Aclose(a);
    assert_true(H5Aexists(f, "moldseg_version") > 0);
    H5Fclose(f);
    assert_int_equal(seeds, 2);
    assert_near(nominal, 100.0 * sc.weight_fraction, 1e-12);
    assert_near(front, ms_fields_front_x(fl, 0.05), 1e-4);
    assert_true(front > 0.05 * pl.length_m && front < 0.5 * pl.length_m); /* a short shot */

    /* the beads: the cavity's of both seeds */
    json_object *rj = json_object_from_file(tmp("a.json"));
    assert_non_null(rj);
    unsigned long long sum = 0;
    for (size_t c = 0; c < nx * nl; c++)
        sum += cnt[c];
    assert_int_equal(sum, json_count(rj, "inserted") - json_count(rj, "in_gate"));
    assert_true(sum > 0);
    json_object_put(rj);

    /* every cell: its edges half-way between stations and layers, its
     * filled part behind the front, one bead size */
    double vb = 4.0 / 3.0 * M_PI * pow(125e-6, 3.0);
    size_t nan_cells = 0;
    for (size_t i = 0; i < nx; i++) {
        double lo = i ? 0.5 * (x[i - 1] + x[i]) : 0.0;
        double hi = i + 1 < nx ? 0.5 * (x[i] + x[i + 1]) : pl.length_m;
        lo = fmin(pl.length_m, fmax(0.0, lo));
        hi = fmin(pl.length_m, fmax(0.0, hi));
        double filled = hi > lo ? fmin(1.0, fmax(0.0, (front - lo) / (hi - lo))) : 0.0;
        for (size_t j = 0; j < nl; j++) {
            double zl = j ? 0.5 * (z[j - 1] + z[j]) : -1.0;
            double zh = j + 1 < nl ? 0.5 * (z[j] + z[j + 1]) : 1.0;
            double w = wt[i * nl + j];
            if (lo >= front) {
                assert_true(isnan(w));
                assert_int_equal(cnt[i * nl + j], 0);
                nan_cells++;
                continue;
            }
            double v = 2.0 * filled * (hi - lo) * 0.5 * pl.thickness_m * (zh - zl) *
                       pl.strip_width_m;
            double want = ms_report_bin_wt_percent((double)cnt[i * nl + j] * vb, v,
                                                   pl.glass_density_kg_m3,
                                                   pl.polymer_density_kg_m3);
            assert_near(w, want, 1e-9 * fmax(1.0, fabs(want)));
        }
    }
    assert_true(nan_cells >= nl);
    ms_fields_free(fl);
}

static void content_map_refused(void **state)
{
    (void)state;
    use_dir("content_map_refused");
    const char *to_dir[] = {"run", fixture("scenes/demo.ini"), "--content-map", test_dir, NULL};
    assert_int_equal(run(to_dir), 2);
    assert_err_has("--content-map");
    assert_err_has("is a directory");
    const char *to_stdout[] = {"run", fixture("scenes/demo.ini"), "--content-map", "-", NULL};
    assert_int_equal(run(to_stdout), 2);
    assert_err_has("--content-map");
    const char *no_dir[] = {"run", fixture("scenes/demo.ini"), "--content-map",
                            tmp("none/m.h5"), NULL};
    assert_int_equal(run(no_dir), 2);
    assert_err_has("--content-map");
    const char *same[] = {"run", fixture("scenes/demo.ini"), "--content-map", tmp("m.h5"),
                          "--csv", tmp("m.h5"), NULL};
    assert_int_equal(run(same), 2);
    assert_err_has("--content-map");
    assert_err_has("the same file");
    const char *sides[] = {"run", fixture("scenes/demo.ini"), "--content-map", tmp("m.h5"),
                           "--particles", tmp("m.hdf5"), NULL};
    assert_int_equal(run(sides), 2);
    assert_err_has("XDMF sidecar");
    const char *input[] = {"run", fixture("scenes/demo.ini"), "--content-map",
                           fixture("scenes/demo.ini"), NULL};
    assert_int_equal(run(input), 2);
    assert_err_has("--content-map");
    const char *dry[] = {"run", fixture("scenes/demo.ini"), "--dry-run", "--content-map",
                         tmp("m.h5"), NULL};
    assert_int_equal(run(dry), 2);
    assert_int_equal(files_starting("m."), 0);
}

int main(int argc, char **argv)
{
    if (cli_test_args(argc, argv, "test_vis"))
        return 2;
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(particles_match_the_report),
        cmocka_unit_test(particles_every),
        cmocka_unit_test(sidecar_names),
        cmocka_unit_test(particles_refused),
        cmocka_unit_test(failed_run_leaves_no_file),
        cmocka_unit_test(cache_sidecar),
        cmocka_unit_test(content_map),
        cmocka_unit_test(content_map_refused),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    xmlCleanupParser();
    return rc;
}
