/* Tests of the Moldflow XML importer, the Patran mesh reader and the HDF5
 * cache: both layered encodings, element data, skipped datasets, the
 * reduction to stations, round trips, and every kind of bad input. */
#include "testutil.h"

#include <dirent.h>

#include "io/io_private.h"
#include "io/patran.h"

#include <hdf5.h>
#include <libxml/globals.h>

/* Four nodes on a line along x (mm): IDs 11, 22, 33, 44 at 0, 10, 20, 30;
 * three line elements between them. */
static const char *mesh_text =
    "25       0       0       1       0       0       0       0       0\n"
    "test mesh\n"
    " 1      11       0       2       0       0       0       0       0\n"
    " 0.000000000E+00 0.000000000E+00 0.000000000E+00\n"
    "1G       6       0       0  000000\n"
    " 1      22       0       2       0       0       0       0       0\n"
    " 1.000000000E-02 0.000000000E+00 0.000000000E+00\n"
    "1G       6       0       0  000000\n"
    " 1      33       0       2       0       0       0       0       0\n"
    " 2.000000000E-02 0.000000000E+00 0.000000000E+00\n"
    "1G       6       0       0  000000\n"
    " 1      44       0       2       0       0       0       0       0\n"
    " 3.000000000E-02 0.000000000E+00 0.000000000E+00\n"
    "1G       6       0       0  000000\n"
    " 2     901       2       2       0       0       0       0       0\n"
    "       2       0       1       0 0.000000000E+00 0.000000000E+00 0.000000000E+00\n"
    "      11      22\n"
    " 2     902       2       2       0       0       0       0       0\n"
    "       2       0       1       0 0.000000000E+00 0.000000000E+00 0.000000000E+00\n"
    "      22      33\n"
    " 2     903       2       2       0       0       0       0       0\n"
    "       2       0       1       0 0.000000000E+00 0.000000000E+00 0.000000000E+00\n"
    "      33      44\n"
    "99       0       0       1       0       0       0       0       0\n";

static const char *head(const char *name, long id, const char *type, const char *unit, int ncomp,
                        const char *indep)
{
    static char buf[2048];
    snprintf(buf, sizeof buf,
             "<?xml version=\"1.0\" encoding=\"windows-1252\"?>\r\n<!-- a comment \xb0 -->\r\n"
             "<MoldflowXMLDocument>\r\n<HEADER><NAME> Writer</NAME><Version> 1.00</Version></HEADER>\r\n"
             "<Dataset Name=\"%s\" ID=\"%ld\">\r\n<DataType> %s</DataType>\r\n"
             "<DeptVar Name=\"%s\" Unit=\"%s\"/>\r\n<NumberOfComponents>%4d</NumberOfComponents>\r\n"
             "%s<Blocks>\r\n<NumberOfBlocks>   9</NumberOfBlocks>\r\n",
             name, id, type, name, unit, ncomp, indep);
    return buf;
}

static const char *tail = "</Blocks>\r\n</Dataset>\r\n</MoldflowXMLDocument>\r\n";

static const char *block(int index, const char *t, const char *zeta, const char *data)
{
    static char ring[4][4096];
    static int next;
    char *buf = ring[next++ % 4];
    char iv[256] = "";
    if (t)
        snprintf(iv, sizeof iv, "<IndpVar Name=\"Time\" Value=\"%s\" Unit=\"s\"/>\r\n/>\r\n", t);
    if (zeta)
        snprintf(iv + strlen(iv), sizeof iv - strlen(iv),
                 "<IndpVar Name=\"Normalized thickness\" Value=\"%s\" Unit=\"\"/>\r\n/>\r\n", zeta);
    snprintf(buf, sizeof ring[0],
             "<Block Index=\"%d\">\r\n%s<NumberOfDependentVariables>   1</NumberOfDependentVariables>\r\n"
             "<Data>\r\n%s</Data>\r\n</Block>\r\n",
             index, iv, data);
    return buf;
}

static const char *nodes4(const char *a, const char *b, const char *c, const char *d)
{
    static char ring[4][2048];
    static int next;
    char *buf = ring[next++ % 4];
    snprintf(buf, sizeof ring[0],
             "<NodeData ID=\"11\"><DeptValues> %s </DeptValues></NodeData>\r\n"
             "<NodeData ID=\"22\"><DeptValues> %s </DeptValues></NodeData>\r\n"
             "<NodeData ID=\"33\"><DeptValues> %s </DeptValues></NodeData>\r\n"
             "<NodeData ID=\"44\"><DeptValues> %s </DeptValues></NodeData>\r\n",
             a, b, c, d);
    return buf;
}

static char *join(const char *a, const char *b)
{
    size_t n = strlen(a) + strlen(b) + 1;
    char *s = malloc(n);
    snprintf(s, n, "%s%s", a, b);
    return s;
}

/* Builders of the three standard datasets. */
static const char *fill_xml(const char *name, const char *values4)
{
    char *x = join(head("Fill time", 1610, "NDDT(Node data)", "s", 1, ""), "");
    char *y = join(x, block(1, NULL, NULL, values4));
    char *z = join(y, tail);
    const char *p = tu_write(name, z);
    free(x);
    free(y);
    free(z);
    return p;
}

static const char *velocity_a_xml(const char *name)
{
    /* a block per (time, layer); vectors, mm/s */
    const char *ind = "<NumberOfIndpVariables>   2</NumberOfIndpVariables>\r\n"
                      "<IndpVar Name=\"Time\" Unit=\"s\"/>\r\n"
                      "<IndpVar Name=\"Normalized thickness\" Unit=\"\"/>\r\n";
    char *s = join(head("Velocity", 1900, "NDDT(Node data)", "mm/s", 3, ind), "");
    const char *t[] = {"0.000000", "0.500000"}, *z[] = {"-1.000000", "1.000000"};
    int k = 1;
    for (int f = 0; f < 2; f++)
        for (int l = 0; l < 2; l++) {
            char v[4][64];
            for (int i = 0; i < 4; i++)
                snprintf(v[i], sizeof v[i], "%s 0 0",
                         (f == 0 && i > 0) ? "1.0e+30" : (l == 0 ? "0" : "250"));
            char *n = join(s, block(k++, t[f], z[l], nodes4(v[0], v[1], v[2], v[3])));
            free(s);
            s = n;
        }
    char *full = join(s, tail);
    const char *p = tu_write(name, full);
    free(s);
    free(full);
    return p;
}

static const char *frozen_xml(const char *name, const char *type, const char *data0,
                              const char *data1)
{
    const char *ind = "<NumberOfIndpVariables>   1</NumberOfIndpVariables>\r\n"
                      "<IndpVar Name=\"Time\" Unit=\"s\"/>\r\n";
    char *a = join(head("Frozen layer fraction", 1700, type, "", 1, ind), "");
    char *b = join(a, block(1, "0.000000", NULL, data0));
    char *c = join(b, block(2, "0.500000", NULL, data1));
    char *d = join(c, tail);
    const char *p = tu_write(name, d);
    free(a);
    free(b);
    free(c);
    free(d);
    return p;
}

static int import(const char **paths, size_t n, struct ms_export *e)
{
    return ms_import_files("auto", paths, n, MS_Q_FILL_TIME | MS_Q_VELOCITY | MS_Q_FROZEN, NULL, e);
}

static void xml_encoding_a_and_reduction(void **state)
{
    (void)state;
    const char *paths[] = {tu_write("m.pat", mesh_text),
                           fill_xml("f.xml", nodes4("0", "0.125", "0.25", "0.375")),
                           velocity_a_xml("v.xml"),
                           frozen_xml("z.xml", "NDDT(Node data)", nodes4("0", "1e30", "1e30", "1e30"),
                                      nodes4("0.5", "0.25", "0.125", "0"))};
    struct ms_export e;
    if (import(paths, 4, &e))
        fail_msg("%s", ms_error_message());
    assert_string_equal(e.importer, "moldflow");
    assert_true(tu_contains(e.summary, "4 nodes; 4 in the mid-width band"));
    assert_int_equal(e.fill.n, 4);
    assert_near(e.fill.x_m[3], 0.03, 1e-15);
    assert_near(e.fill.value[2], 0.25, 0);
    struct ms_frames *v = &e.velocity;
    assert_int_equal(v->n_frames, 2);
    assert_int_equal(v->n_stations, 4);
    assert_int_equal(v->n_layers, 2);
    assert_int_equal(v->valid[0 * 4 + 1], 0);           /* 1e30 at t = 0 */
    assert_near(v->a[(1 * 4 + 2) * 2 + 1], 0.25, 1e-15); /* mm/s -> m/s */
    assert_near(e.frozen.a[1 * 4 + 0], 0.5, 0);
    assert_int_equal(e.frozen.valid[0 * 4 + 3], 0);
    ms_export_clear(&e);
}

static void xml_encoding_b_element_data_and_skips(void **state)
{
    (void)state;
    /* velocity with one value per layer (3 layers) */
    const char *ind = "<NumberOfIndpVariables>   2</NumberOfIndpVariables>\r\n"
                      "<IndpVar Name=\"Time\" Unit=\"s\"/>\r\n"
                      "<IndpVar Name=\"Normalized thickness\" Unit=\"\"/>\r\n";
    char *a = join(head("Velocity", 1900, "NDDT(Node data)", "m/s", 3, ind),
                   block(1, "0.000000", NULL, nodes4("0 1 0", "0 2 0", "0 3 0", "0 4 0")));
    char *b = join(a, tail);
    /* frozen as element data: averaged to the nodes */
    const char *el = "<ElementData ID=\"901\"><DeptValues> 0.2 </DeptValues></ElementData>\r\n"
                     "<ElementData ID=\"902\"><DeptValues> 0.4 </DeptValues></ElementData>\r\n"
                     "<ElementData ID=\"903\"><DeptValues> 0.6 </DeptValues></ElementData>\r\n";
    /* a tensor result and non-mesh data: described, skipped */
    char *t = join(head("Stress tensor", 4000, "NDDT(Node data)", "MPa", 6, ""),
                   block(1, NULL, NULL, nodes4("1 2 3 4 5 6", "1 2 3 4 5 6", "1 2 3 4 5 6",
                                               "1 2 3 4 5 6")));
    char *t2 = join(t, tail);
    char *nm = join(head("Pressure at injection", 5000, "NMDT(Non-mesh data)", "MPa", 1,
                         "<NumberOfIndpVariables>   1</NumberOfIndpVariables>\r\n"
                         "<IndpVar Name=\"Time\" Unit=\"s\"/>\r\n"),
                    "<Block Index=\"1\">\r\n<IndpVar Name=\"Time\" Value=\"0.1\" Unit=\"s\"/>\r\n"
                    "<DeptValues> 12.5 </DeptValues>\r\n</Block>\r\n");
    char *nm2 = join(nm, tail);
    const char *paths[] = {tu_write("m2.pat", mesh_text),
                           fill_xml("f2.xml", nodes4("0", "0.125", "0.25", "0.375")),
                           tu_write("vb.xml", b),
                           frozen_xml("ze.xml", "ELDT(Element data)", el, el),
                           tu_write("t.xml", t2), tu_write("nm.xml", nm2)};
    struct ms_export e;
    if (import(paths, 6, &e))
        fail_msg("%s", ms_error_message());
    assert_int_equal(e.velocity.n_layers, 3);
    assert_near(e.velocity.zeta[1], 0.0, 0);
    assert_near(e.velocity.a[(0 * 4 + 3) * 3 + 1], 4.0, 0);
    /* node 22 touches elements 901 and 902: (0.2 + 0.4) / 2 */
    assert_near(e.frozen.a[0 * 4 + 1], 0.3, 1e-15);
    assert_near(e.frozen.a[0 * 4 + 0], 0.2, 1e-15);
    assert_true(tu_contains(e.summary, "skipped datasets: 'Stress tensor' (ID 4000)"));
    assert_true(tu_contains(e.summary, "'Pressure at injection' (ID 5000"));
    ms_export_clear(&e);

    /* inspect describes every dataset, tensor and non-mesh included */
    char out[600];
    snprintf(out, sizeof out, "%s/inspect.txt", tu_tmpdir());
    FILE *fp = fopen(out, "w");
    assert_int_equal(ms_inspect(paths[4], fp), MS_OK);
    assert_int_equal(ms_inspect(paths[5], fp), MS_OK);
    assert_int_equal(ms_inspect(paths[0], fp), MS_OK);
    fclose(fp);
    char text[4096];
    fp = fopen(out, "r");
    size_t n = fread(text, 1, sizeof text - 1, fp);
    text[n] = '\0';
    fclose(fp);
    assert_true(tu_contains(text, "dataset 'Stress tensor' ID 4000: NDDT (node data), unit 'MPa', 6 components"));
    assert_true(tu_contains(text, "NMDT (non-mesh data)"));
    assert_true(tu_contains(text, "4 nodes (IDs 11 .. 44), 3 elements"));
    free(a);
    free(b);
    free(t);
    free(t2);
    free(nm);
    free(nm2);
}

/* A name mapped by the user. */
static void xml_name_mapping(void **state)
{
    (void)state;
    char *a = join(head("Frozen skin", 1777, "NDDT(Node data)", "", 1,
                        "<NumberOfIndpVariables>   1</NumberOfIndpVariables>\r\n"),
                   block(1, "0.000000", NULL, nodes4("0.1", "0.1", "0.1", "0.1")));
    char *b = join(a, tail);
    const char *paths[] = {tu_write("m3.pat", mesh_text), tu_write("skin.xml", b)};
    struct ms_import_options opt;
    memset(&opt, 0, sizeof opt);
    opt.n_map = 1;
    strcpy(opt.map_name[0], "Frozen skin");
    opt.map_quantity[0] = MS_Q_FROZEN;
    struct ms_export e;
    assert_int_equal(ms_import_files("moldflow", paths, 2, MS_Q_FROZEN, &opt, &e), MS_OK);
    assert_true(e.have & MS_Q_FROZEN);
    ms_export_clear(&e);
    free(a);
    free(b);
    /* a Moldflow in another language: the result ID decides (a Chinese
     * name with ID 1491), a known localized name without a known ID too */
    const char *names[2] = {"冻结层因子", "Anteil erstarrte Schicht"};
    const long ids[2] = {1491, 99999};
    for (int k = 0; k < 2; k++) {
        a = join(head(names[k], ids[k], "NDDT(Node data)", "", 1,
                      "<NumberOfIndpVariables>   1</NumberOfIndpVariables>\r\n"),
                 block(1, "0.000000", NULL, nodes4("0.1", "0.1", "0.1", "0.1")));
        b = join(a, tail);
        /* as a UTF-8 file (the name is not in windows-1252) */
        char *enc = strstr(b, "windows-1252"), *deg;
        assert_non_null(enc);
        memcpy(enc, "UTF-8", 5);
        memmove(enc + 5, enc + 12, strlen(enc + 12) + 1);
        deg = strstr(b, "\xb0");
        if (deg)
            *deg = 'o';
        const char *p2[] = {tu_write("m3.pat", mesh_text), tu_write("local.xml", b)};
        if (ms_import_files("moldflow", p2, 2, MS_Q_FROZEN, NULL, &e))
            fail_msg("%s: %s", names[k], ms_error_message());
        assert_true(e.have & MS_Q_FROZEN);
        ms_export_clear(&e);
        free(a);
        free(b);
    }
}

static void expect_xml_error(const char *name, const char *xml, const char *message)
{
    const char *paths[] = {tu_write("bad.pat", mesh_text), tu_write(name, xml)};
    struct ms_export e;
    int rc = ms_import_files("moldflow", paths, 2, MS_Q_FILL_TIME | MS_Q_VELOCITY | MS_Q_FROZEN,
                             NULL, &e);
    if (rc == MS_OK) {
        ms_export_clear(&e);
        fail_msg("%s: imported, expected '%s'", name, message);
    }
    assert_int_equal(rc, MS_ERR_INPUT);
    assert_message_has(message);
    /* libxml2 is not left calling back into the importer's context */
    assert_null(xmlGenericErrorContext);
}

static void xml_bad_input(void **state)
{
    (void)state;
    static char buf[16384];
    static char h[2048];
    snprintf(h, sizeof h, "%s", head("Fill time", 1610, "NDDT(Node data)", "s", 1, ""));
    snprintf(buf, sizeof buf, "%s%s", h, block(1, NULL, NULL, nodes4("0", "1", "2", "3")));
    /* truncated: reported at the line where the text breaks off (the last
     * one), not at the open <Blocks> far above it */
    size_t lines = 1;
    for (const char *q = buf; *q; q++)
        lines += *q == '\n'; /* the end of the text: after its last newline */
    char want[64];
    snprintf(want, sizeof want, "trunc.xml:%zu: not well-formed XML: ", lines);
    expect_xml_error("trunc.xml", buf, want);
    expect_xml_error("notxml.xml", "<?xml version=\"1.0\"?>\nthis is not xml",
                     "notxml.xml:2: not well-formed XML: ");
    expect_xml_error("root.xml", "<?xml version=\"1.0\"?>\n<Results></Results>\n",
                     "root.xml:2: root element <Results>, expected <MoldflowXMLDocument>");
    snprintf(buf, sizeof buf, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<MoldflowXMLDocument>"
                              "<!-- \xb0\xb0 --></MoldflowXMLDocument>\n");
    expect_xml_error("enc.xml", buf, "enc.xml:2: not well-formed XML: ");
    assert_message_has("0xB0"); /* the byte that is not UTF-8 */
    snprintf(buf, sizeof buf, "<?xml version=\"1.0\"?>\n<MoldflowXMLDocument><Dataset Name=\"Fill "
                              "time\" ID=\"1\"><DataType>NDDT</DataType></Dataset></MoldflowXMLDocument>\n");
    expect_xml_error("noblocks.xml", buf,
                     "noblocks.xml:2: dataset 'Fill time' (ID 1) has no Blocks");
    snprintf(buf, sizeof buf, "%s%s%s", h,
             block(1, NULL, NULL, "<NodeData ID=\"11\"></NodeData>\r\n"), tail);
    expect_xml_error("nodv.xml", buf, "nodv.xml:14: dataset 'Fill time': ID 11 has no DeptValues");
    snprintf(buf, sizeof buf, "%s%s%s", h, block(1, NULL, NULL, nodes4("0", "abc", "2", "3")), tail);
    expect_xml_error("nan1.xml", buf,
                     "nan1.xml:15: dataset 'Fill time', ID 22: value 'abc' is not a number");
    snprintf(buf, sizeof buf, "%s%s%s", h, block(1, NULL, NULL, nodes4("0", "1", "NaN", "3")), tail);
    expect_xml_error("nan2.xml", buf,
                     "nan2.xml:16: dataset 'Fill time', ID 33: value 'NaN' is not finite");
    snprintf(buf, sizeof buf, "%s%s%s", head("Velocity", 9, "NDDT", "m/s", 3, ""),
             block(1, "0.0", "0.0", nodes4("1 0 0", "1 0", "1 0 0", "1 0 0")), tail);
    expect_xml_error("few.xml", buf,
                     "few.xml:19: dataset 'Velocity', ID 22: 2 values, NumberOfComponents is 3");
    snprintf(buf, sizeof buf, "%s%s%s%s", head("Frozen layer fraction", 9, "NDDT", "", 1, ""),
             block(1, "0.5", NULL, nodes4("0", "0", "0", "0")),
             block(2, "0.25", NULL, nodes4("0", "0", "0", "0")), tail);
    expect_xml_error("time.xml", buf, "time.xml:22: time 0.25 s comes after 0.5 s (line 11)");
    snprintf(buf, sizeof buf, "%s%s%s%s", head("Frozen layer fraction", 9, "NDDT", "", 1, ""),
             block(1, "0.5", NULL, nodes4("0", "0", "0", "0")),
             block(2, "0.5", NULL, nodes4("0", "0", "0", "0")), tail);
    expect_xml_error("time2.xml", buf,
                     "time2.xml:22: dataset 'Frozen layer fraction': a second block at time 0.5 s: "
                     "times must increase from block to block");
    snprintf(buf, sizeof buf, "%s%s%s", h,
             block(1, NULL, NULL, "<NodeData ID=\"11\"><DeptValues>0</DeptValues></NodeData>"
                                  "<NodeData ID=\"11\"><DeptValues>0</DeptValues></NodeData>"),
             tail);
    expect_xml_error("dup.xml", buf,
                     "dup.xml:14: dataset 'Fill time': ID 11 appears twice in the block");
    snprintf(buf, sizeof buf, "%s%s%s", h,
             block(1, NULL, NULL, "<NodeData ID=\"12345\"><DeptValues>0</DeptValues></NodeData>"),
             tail);
    expect_xml_error("absent.xml", buf,
                     "absent.xml:14: dataset 'Fill time': node ID 12345 is not in the mesh");
    snprintf(buf, sizeof buf, "%s%s%s", h, block(1, NULL, NULL, nodes4("0", "-1", "2", "3")), tail);
    expect_xml_error("neg.xml", buf,
                     "neg.xml:15: dataset 'Fill time', ID 22: fill time -1 is negative");
    snprintf(buf, sizeof buf, "%s%s%s", head("Frozen layer fraction", 9, "NDDT", "", 1, ""),
             block(1, "0.5", NULL, nodes4("0", "1.5", "0", "0")), tail);
    expect_xml_error("frac.xml", buf,
                     "frac.xml:17: dataset 'Frozen layer fraction', ID 22: frozen fraction 1.5 "
                     "is outside [0, 1]");
    snprintf(buf, sizeof buf, "%s%s%s", head("Fill time", 9, "NDDT", "fortnights", 1, ""),
             block(1, NULL, NULL, nodes4("0", "1", "2", "3")), tail);
    expect_xml_error("unit.xml", buf,
                     "unit.xml:7: dataset 'Fill time' (ID 9, taken as Fill time by its name): unit "
                     "'fortnights' is not a unit of fill time (known: 's', 'ms')");
    snprintf(buf, sizeof buf, "%s%s%s", head("Frozen layer fraction", 9, "NDDT", "", 1, ""),
             block(1, NULL, NULL, nodes4("0", "0", "0", "0")), tail);
    expect_xml_error("notime.xml", buf,
                     "notime.xml:11: dataset 'Frozen layer fraction': block without a Time "
                     "IndpVar");
    snprintf(buf, sizeof buf, "%s%s%s", head("Fill time", 9, "NDDT", "s", 1, ""),
             "<Block Index=\"1\"><Data></Data></Block>", tail);
    expect_xml_error("emptyblock.xml", buf,
                     "emptyblock.xml:11: dataset 'Fill time': block 1 has no DeptValues");
    /* no mesh given */
    const char *only[] = {fill_xml("nomesh.xml", nodes4("0", "1", "2", "3"))};
    struct ms_export e;
    assert_int_equal(ms_import_files("moldflow", only, 1, MS_Q_FILL_TIME, NULL, &e), MS_ERR_INPUT);
    assert_message_has("nomesh.xml: Moldflow XML results carry node IDs only: give the Patran mesh "
                       "(.pat) too");
    /* element data without elements */
    const char *nodes_only = " 1      11       0       2       0       0       0       0       0\n"
                             " 0.000000000E+00 0.000000000E+00 0.000000000E+00\n"
                             "1G       6       0       0  000000\n"
                             " 1      22       0       2       0       0       0       0       0\n"
                             " 1.000000000E-02 0.000000000E+00 0.000000000E+00\n"
                             "1G       6       0       0  000000\n"
                             "99       0       0       1       0       0       0       0       0\n";
    const char *pe[] = {tu_write("nodes.pat", nodes_only),
                        frozen_xml("el.xml", "ELDT(Element data)",
                                   "<ElementData ID=\"1\"><DeptValues>0</DeptValues></ElementData>",
                                   "<ElementData ID=\"1\"><DeptValues>0</DeptValues></ElementData>")};
    assert_int_equal(ms_import_files("moldflow", pe, 2, MS_Q_FROZEN, NULL, &e), MS_ERR_INPUT);
    assert_message_has("el.xml:6: dataset 'Frozen layer fraction' is element data (ELDT): the mesh "
                       "must have elements to average it to nodes");
}

static void patran_fields_and_errors(void **state)
{
    (void)state;
    /* fields that run together (negative coordinates, 8-digit IDs) */
    const char *run = " 112345678       0       2       0       0       0       0       0\n"
                      "-1.000000000E-02-2.000000000E-02 3.500000000E-03\n"
                      "1G       6       0       0  000000\n"
                      "99       0       0       1       0       0       0       0       0\n";
    struct ms_mesh m;
    assert_int_equal(ms_patran_read_buffer("run.pat", run, strlen(run), &m), MS_OK);
    assert_int_equal(m.nnodes, 1);
    assert_int_equal(m.id[0], 12345678);
    assert_near(m.xyz[0], -0.01, 0);
    assert_near(m.xyz[1], -0.02, 0);
    assert_near(m.xyz[2], 0.0035, 0);
    ms_mesh_clear(&m);
    const char *trunc = " 1       1       0       2       0       0       0       0       0\n"
                        " 0.000000000E+00 0.000000000E+00 0.000000000E+00\n";
    assert_int_equal(ms_patran_read_buffer("t.pat", trunc, strlen(trunc), &m), MS_ERR_INPUT);
    assert_message_has("t.pat:2: node 1: file ends inside the packet");
    const char *twice = " 1       1       0       2       0       0       0       0       0\n"
                        " 0.000000000E+00 0.000000000E+00 0.000000000E+00\n1G\n"
                        " 1       1       0       2       0       0       0       0       0\n"
                        " 0.000000000E+00 0.000000000E+00 0.000000000E+00\n1G\n"
                        "99       0       0       1       0       0       0       0       0\n";
    assert_int_equal(ms_patran_read_buffer("d.pat", twice, strlen(twice), &m), MS_ERR_INPUT);
    assert_message_has("d.pat:4: node 1 defined twice (first on line 1)");
    const char *badnum = " 1       1       0       2       0       0       0       0       0\n"
                         " 0.00000000xE+00 0.000000000E+00 0.000000000E+00\n1G\n"
                         "99       0       0       1       0       0       0       0       0\n";
    assert_int_equal(ms_patran_read_buffer("n.pat", badnum, strlen(badnum), &m), MS_ERR_INPUT);
    assert_message_has("n.pat:2: x '0.00000000xE+00' (columns 1-16) is not a number");
    const char *badel = " 1       1       0       2       0       0       0       0       0\n"
                        " 0.000000000E+00 0.000000000E+00 0.000000000E+00\n1G\n"
                        " 2       5       2       2       0       0       0       0       0\n"
                        "       2       0       1       0\n       1       9\n"
                        "99       0       0       1       0       0       0       0       0\n";
    assert_int_equal(ms_patran_read_buffer("e.pat", badel, strlen(badel), &m), MS_ERR_INPUT);
    assert_message_has("e.pat:4: element 5 uses node 9, which is not in the mesh");
}

/* The cache's integrity: a flipped byte in a frame's values is found by its
 * Fletcher32 checksum when the frame is read (it used to give a run with
 * other numbers and exit 0), and a cache without the completeness mark
 * (writing interrupted) is refused when opened. `good`: a cache whose
 * first velocity frame holds u = 0.2385 m/s. */
static void h5_damage_is_refused(const char *good)
{
    size_t len;
    FILE *fp = fopen(good, "rb");
    assert_non_null(fp);
    fseek(fp, 0, SEEK_END);
    len = (size_t)ftell(fp);
    rewind(fp);
    unsigned char *bytes = malloc(len);
    assert_true(fread(bytes, 1, len, fp) == len);
    fclose(fp);
    double u = 0.2385;
    unsigned char pat[8];
    memcpy(pat, &u, 8);
    size_t at = len;
    for (size_t i = 0; i + 8 <= len && at == len; i++)
        if (memcmp(bytes + i, pat, 8) == 0)
            at = i;
    assert_true(at < len);
    bytes[at + 3] ^= 0x10; /* 0.2385 becomes another plausible number */
    char flip[600], unfinished[600];
    snprintf(flip, sizeof flip, "%s/flip.h5", tu_tmpdir());
    fp = fopen(flip, "wb");
    assert_true(fwrite(bytes, 1, len, fp) == len);
    fclose(fp);
    struct ms_export e;
    const char *p1[] = {flip};
    assert_int_equal(import(p1, 1, &e), MS_OK); /* the grids are intact */
    double ua[64], wa[64];
    assert_int_equal(ms_export_frame(&e, MS_Q_VELOCITY, 0, ua, wa), MS_ERR_INPUT);
    assert_message_has("flip.h5: cannot read frame 0 of the velocity: the file is damaged");
    ms_export_clear(&e);
    /* no completeness mark */
    snprintf(unfinished, sizeof unfinished, "%s/unfinished.h5", tu_tmpdir());
    memcpy(bytes + at + 3, pat + 3, 1);
    fp = fopen(unfinished, "wb");
    assert_true(fwrite(bytes, 1, len, fp) == len);
    fclose(fp);
    free(bytes);
    hid_t f = H5Fopen(unfinished, H5F_ACC_RDWR, H5P_DEFAULT);
    assert_true(f >= 0);
    assert_true(H5Adelete(f, "complete") >= 0);
    H5Fclose(f);
    const char *p2[] = {unfinished};
    assert_int_equal(import(p2, 1, &e), MS_ERR_INPUT);
    assert_message_has("unfinished.h5: an unfinished cache (no 'complete' mark");
}

static void h5_round_trip_and_errors(void **state)
{
    (void)state;
    const char *csv[] = {tu_write("rt_fill.csv", "node,x_mm,y_mm,z_mm,fill_time_s\n1,0,0,0,0\n2,80,0,0,0.64\n"),
                         tu_write("rt_vel.csv", "time_s,node,x_mm,zeta,u_m_s,w_m_s\n"
                                                "0,1,0,-1,0,0\n0,1,0,1,0.2385,0.01\n"
                                                "0.64,1,0,-1,0,0\n0.64,1,0,1,0.2,0\n"
                                                "0.64,2,80,-1,0,0\n0.64,2,80,1,0.3,0\n"),
                         tu_write("rt_frz.csv", "time_s,node,x_mm,frozen_fraction\n0,1,0,0\n0.64,1,0,0.1\n0.64,2,80,0.05\n")};
    struct ms_export a, b;
    assert_int_equal(import(csv, 3, &a), MS_OK);
    char path[600];
    snprintf(path, sizeof path, "%s/rt.h5", tu_tmpdir());
    /* a stop asked for while the cache is written: the unfinished file is
     * removed, nothing is left (convert used to leave OUT.h5.tmpPID) */
    ms_stop_request(15);
    assert_int_equal(ms_export_write_h5(&a, path, "csv", "rt_*.csv", NULL), MS_ERR_STOPPED);
    assert_message_has("stopped (signal 15) while writing the cache");
    assert_int_equal(ms_status_exit_code(MS_ERR_STOPPED), 143);
    ms_stop_clear();
    DIR *dir = opendir(tu_tmpdir());
    for (struct dirent *de; dir && (de = readdir(dir));)
        if (strncmp(de->d_name, "rt.h5", 5) == 0)
            fail_msg("left behind: %s", de->d_name);
    if (dir)
        closedir(dir);
    assert_int_equal(ms_export_write_h5(&a, path, "csv", "rt_*.csv", NULL), MS_OK);
    const char *h5[] = {path};
    assert_int_equal(import(h5, 1, &b), MS_OK);
    assert_string_equal(b.importer, "hdf5");
    assert_int_equal(b.have, a.have);
    /* the cache reads frames on demand; every frame matches its source */
    assert_null(b.velocity.a);
    assert_true(b.velocity.has_b);
    assert_int_equal(b.velocity.n_frames, a.velocity.n_frames);
    size_t n = a.velocity.n_stations * a.velocity.n_layers;
    double ua[64], wa[64], ub[64], wb[64];
    assert_true(n <= 64);
    for (size_t k = 0; k < a.velocity.n_frames; k++) {
        assert_int_equal(ms_export_frame(&a, MS_Q_VELOCITY, k, ua, wa), MS_OK);
        assert_int_equal(ms_export_frame(&b, MS_Q_VELOCITY, k, ub, wb), MS_OK);
        assert_memory_equal(ua, ub, n * sizeof(double));
        assert_memory_equal(wa, wb, n * sizeof(double));
        assert_int_equal(ms_export_frame(&a, MS_Q_FROZEN, k, ua, NULL), MS_OK);
        assert_int_equal(ms_export_frame(&b, MS_Q_FROZEN, k, ub, NULL), MS_OK);
        assert_memory_equal(ua, ub, a.frozen.n_stations * sizeof(double));
    }
    assert_memory_equal(a.velocity.valid, b.velocity.valid, a.velocity.n_frames * a.velocity.n_stations);
    assert_memory_equal(a.fill.value, b.fill.value, a.fill.n * sizeof(double));
    assert_near(b.max_speed_m_s, 0.3, 0); /* stored with the cache */
    h5_damage_is_refused(path);
    ms_export_clear(&a);
    ms_export_clear(&b);

    /* broken caches */
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    struct {
        const char *name, *message;
        int kind;
    } cases[] = {{"missing.h5", "missing.h5: dataset /velocity/u is missing", 0},
                 {"rank.h5", "rank.h5: dataset /velocity/u has rank 2, expected 3", 1},
                 {"shape.h5",
                  "shape.h5: dataset /velocity/u has 3 entries along dimension 1, expected 2", 2},
                 {"dtype.h5", "dtype.h5: dataset /velocity/u is not floating point", 3},
                 {"units.h5", "units.h5: dataset /velocity/x: unknown unit 'furlong'", 4},
                 {"noformat.h5", "noformat.h5: no 'format' attribute: not a moldseg cache", 5}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        char p[600];
        snprintf(p, sizeof p, "%s/%s", tu_tmpdir(), cases[c].name);
        hid_t f = H5Fcreate(p, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
        if (cases[c].kind != 5) {
            hid_t sp = H5Screate(H5S_SCALAR), ty = H5Tcopy(H5T_C_S1);
            H5Tset_size(ty, 15);
            hid_t at = H5Acreate2(f, "format", ty, sp, H5P_DEFAULT, H5P_DEFAULT);
            H5Awrite(at, ty, "moldseg-fields");
            H5Aclose(at);
            H5Tclose(ty);
            H5Sclose(sp);
        }
        hid_t g = H5Gcreate2(f, "velocity", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        double t[2] = {0, 1}, x[2] = {0, 0.08}, z[2] = {-1, 1}, u[12] = {0};
        hsize_t d1 = 2;
        const char *xunit = cases[c].kind == 4 ? "furlong" : "m";
        const char *names[] = {"time", "x", "zeta"};
        const char *units[] = {"s", xunit, "1"};
        double *vals[] = {t, x, z};
        for (int k = 0; k < 3; k++) {
            hid_t sp = H5Screate_simple(1, &d1, NULL);
            hid_t d = H5Dcreate2(g, names[k], H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
            H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, vals[k]);
            hid_t ssp = H5Screate(H5S_SCALAR), ty = H5Tcopy(H5T_C_S1);
            H5Tset_size(ty, strlen(units[k]) + 1);
            hid_t at = H5Acreate2(d, "units", ty, ssp, H5P_DEFAULT, H5P_DEFAULT);
            H5Awrite(at, ty, units[k]);
            H5Aclose(at);
            H5Tclose(ty);
            H5Sclose(ssp);
            H5Dclose(d);
            H5Sclose(sp);
        }
        if (cases[c].kind >= 1 && cases[c].kind <= 3) {
            hsize_t d3[3] = {2, cases[c].kind == 2 ? 3 : 2, 2};
            int rank = cases[c].kind == 1 ? 2 : 3;
            hid_t sp = H5Screate_simple(rank, d3, NULL);
            hid_t ty = cases[c].kind == 3 ? H5T_STD_I32LE : H5T_IEEE_F64LE;
            hid_t d = H5Dcreate2(g, "u", ty, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
            H5Dwrite(d, cases[c].kind == 3 ? H5T_NATIVE_INT : H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL,
                     H5P_DEFAULT, u);
            H5Dclose(d);
            H5Sclose(sp);
        }
        H5Gclose(g);
        H5Fclose(f);
        const char *one[] = {p};
        struct ms_export e;
        int rc = ms_import_files("hdf5", one, 1, MS_Q_VELOCITY, NULL, &e);
        if (rc == MS_OK) {
            ms_export_clear(&e);
            fail_msg("%s: imported", cases[c].name);
        }
        assert_int_equal(rc, MS_ERR_INPUT);
        assert_message_has(cases[c].message);
    }
    const char *noth5[] = {tu_write("text.h5", "just text\n")};
    struct ms_export e;
    assert_int_equal(ms_import_files("hdf5", noth5, 1, MS_Q_VELOCITY, NULL, &e), MS_ERR_INPUT);
    assert_message_has("text.h5: not an HDF5 file");
}

/* A run on the cache reads only the frames it needs. */
static void h5_reads_only_needed_frames(void **state)
{
    (void)state;
    struct tu_field f = {.L = 0.01, .H = 2e-3, .q = 2.5e-4, .n = 0.5, .f0 = 0.1, .ns = 11,
                         .nl = 21, .nf = 26, .with_frozen = 1};
    f.t_end = f.L / (f.q / f.H);
    /* a 26-frame export, written as a cache */
    struct ms_export e;
    memset(&e, 0, sizeof e);
    char csvf[4096], csvv[1 << 16];
    size_t len = (size_t)snprintf(csvf, sizeof csvf, "node,x_m,y_m,z_m,fill_time_s\n");
    for (size_t i = 0; i < f.ns; i++)
        len += (size_t)snprintf(csvf + len, sizeof csvf - len, "%zu,%.6e,0,0,%.9e\n", i + 1,
                                f.L * (double)i / 10, f.L * (double)i / 10 / (f.q / f.H));
    len = (size_t)snprintf(csvv, sizeof csvv, "time_s,node,x_m,zeta,u_m_s\n");
    for (size_t k = 0; k < f.nf; k++)
        for (size_t i = 0; i < f.ns; i++)
            for (int l = 0; l < 3; l++)
                len += (size_t)snprintf(csvv + len, sizeof csvv - len, "%.9e,%zu,%.6e,%d,%g\n",
                                        f.t_end * (double)k / 25, i + 1, f.L * (double)i / 10,
                                        l - 1, l == 1 ? 0.19 : 0.0);
    const char *paths[] = {tu_write("lz_fill.csv", csvf), tu_write("lz_vel.csv", csvv)};
    assert_int_equal(import(paths, 2, &e), MS_OK);
    char h5[600];
    snprintf(h5, sizeof h5, "%s/lazy.h5", tu_tmpdir());
    assert_int_equal(ms_export_write_h5(&e, h5, "csv", "lz_*.csv", "test"), MS_OK);
    ms_export_clear(&e);
    const char *one[] = {h5};
    assert_int_equal(import(one, 1, &e), MS_OK);
    struct ms_fields_options o = {.thickness_m = 2e-3, .interp = MS_INTERP_LINEAR};
    ms_fields *fields;
    assert_int_equal(ms_fields_create(&e, &o, &fields), MS_OK);
    ms_fields_accel *acc = ms_fields_accel_create();
    struct ms_field_sample s;
    /* sample through the first 10 % of the fill */
    for (double t = 0; t <= 0.1 * f.t_end; t += f.t_end / 1000)
        for (double x = 0; x <= 0.1 * f.L; x += f.L / 100)
            assert_int_equal(ms_fields_sample(fields, acc, t, x, 0.0, &s), MS_OK);
    assert_true(ms_fields_accel_loads(acc) > 0);
    assert_true(ms_fields_accel_loads(acc) <= 4); /* frames 0..3 of 26 */
    ms_fields_accel_free(acc);
    /* several seeds on two threads read the cache's frames concurrently
     * (one read at a time inside): the same results as on one thread */
    struct ms_scene sc;
    tu_scene(&sc, &f);
    sc.seeds = 3;
    sc.end_time_s = 0.2 * f.t_end;
    struct ms_report r1, r2;
    if (ms_run_seeds(&sc, fields, 1, NULL, &r1) || ms_run_seeds(&sc, fields, 2, NULL, &r2))
        fail_msg("%s", ms_error_message());
    assert_true(r1.counts.inserted > 100);
    for (int q = 0; q < 4; q++) { /* quarters 2-4 are not filled yet (NAN) */
        double a = r1.quarters[q].wt_percent, b = r2.quarters[q].wt_percent;
        assert_true(isnan(a) ? isnan(b) : a == b);
    }
    assert_true(isnan(r1.quarters[3].wt_percent));
    assert_int_equal(r2.counts.inserted, r1.counts.inserted);
    ms_report_clear(&r1);
    ms_report_clear(&r2);
    ms_fields_free(fields);
}

/* The user's map of result names: one parser for --map and [export] map. */
static void import_map_option(void **state)
{
    (void)state;
    struct ms_import_options o;
    memset(&o, 0, sizeof o);
    char msg[256];
    assert_int_equal(ms_import_options_add_map(&o, "Frozen skin=frozen", msg, sizeof msg), MS_OK);
    assert_int_equal(ms_import_options_add_map(&o, "a=b=velocity", msg, sizeof msg), MS_OK);
    assert_int_equal(o.n_map, 2);
    assert_string_equal(o.map_name[0], "Frozen skin");
    assert_int_equal(o.map_quantity[0], MS_Q_FROZEN);
    assert_string_equal(o.map_name[1], "a=b"); /* the last '=' separates */
    assert_int_equal(o.map_quantity[1], MS_Q_VELOCITY);
    const char *bad[] = {"novalue", "=velocity", "Name=pressure", "Name="};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char want[256];
        snprintf(want, sizeof want,
                 "map = %s: expected NAME=QUANTITY, QUANTITY one of fill_time, velocity, frozen, "
                 "shear_rate, viscosity, temperature",
                 bad[i]);
        msg[0] = '\0';
        assert_int_equal(ms_import_options_add_map(&o, bad[i], msg, sizeof msg), MS_ERR_INPUT);
        assert_string_equal(msg, want);
        assert_message_has(want);
    }
    char longname[200];
    memset(longname, 'x', 128);
    snprintf(longname + 128, sizeof longname - 128, "=fill_time");
    assert_int_equal(ms_import_options_add_map(&o, longname, msg, sizeof msg), MS_ERR_INPUT);
    assert_string_equal(msg, "map: at most 8 names of up to 127 characters");
    assert_int_equal(o.n_map, 2);
    while (o.n_map < MS_IMPORT_MAX_MAP)
        assert_int_equal(ms_import_options_add_map(&o, "n=fill_time", msg, sizeof msg), MS_OK);
    assert_int_equal(ms_import_options_add_map(&o, "one more=fill_time", msg, sizeof msg),
                     MS_ERR_INPUT);
    assert_string_equal(msg, "map: at most 8 names of up to 127 characters");
    assert_message_has("map: at most 8 names of up to 127 characters");
    assert_int_equal(o.n_map, MS_IMPORT_MAX_MAP);
}

/* A Patran node card pair for node `id` at (x, y, 0) mm. */
static void pat_node(char *buf, size_t n, long id, double x_mm, double y_mm)
{
    size_t len = strlen(buf);
    snprintf(buf + len, n - len,
             " 1%8ld       0       2       0       0       0       0       0\n"
             "%16.9E%16.9E%16.9E\n1G       6       0       0  000000\n",
             id, x_mm * 1e-3, y_mm * 1e-3, 0.0);
}

/* The reduction to stations refuses a mesh it cannot use, naming it, and
 * leaves nothing allocated (the ASan build checks). */
static void mesh_reduction_errors(void **state)
{
    (void)state;
    /* nodes on the two long edges only: none in the mid-width band */
    char edges[4096] = "";
    pat_node(edges, sizeof edges, 11, 0, 0);
    pat_node(edges, sizeof edges, 22, 0, 10);
    pat_node(edges, sizeof edges, 33, 10, 0);
    pat_node(edges, sizeof edges, 44, 10, 10);
    strcat(edges, "99       0       0       1       0       0       0       0       0\n");
    struct ms_mesh m;
    assert_int_equal(ms_patran_read_buffer("edges.pat", edges, strlen(edges), &m), MS_OK);
    struct reduction red;
    memset(&red, 0xff, sizeof red);
    assert_int_equal(ms_reduce_mesh(&m, 0, &red, "edges.pat"), MS_ERR_INPUT);
    assert_message_has("edges.pat: no mesh node lies in the mid-width band |y - 5 mm| <= 0.5 mm; "
                       "widen it with [export] band_percent");
    assert_null(red.station);
    assert_null(red.zeta);
    assert_null(red.x);
    ms_reduction_clear(&red); /* a no-op after a failure */
    /* a wider band takes them */
    assert_int_equal(ms_reduce_mesh(&m, 0.5, &red, "edges.pat"), MS_OK);
    assert_int_equal(red.used, 4);
    assert_int_equal(red.nst, 2);
    ms_reduction_clear(&red);
    ms_mesh_clear(&m);

    /* no extent along the flow direction */
    char line[4096] = "";
    pat_node(line, sizeof line, 1, 5, 0);
    pat_node(line, sizeof line, 2, 5, 10);
    strcat(line, "99       0       0       1       0       0       0       0       0\n");
    assert_int_equal(ms_patran_read_buffer("x0.pat", line, strlen(line), &m), MS_OK);
    assert_int_equal(ms_reduce_mesh(&m, 0, &red, "x0.pat"), MS_ERR_INPUT);
    assert_message_has("x0.pat: the mesh has no extent along x (the flow direction)");
    assert_null(red.station);
    ms_mesh_clear(&m);

    /* through the importer */
    const char *paths[] = {tu_write("edges.pat", edges),
                           fill_xml("edges_fill.xml", nodes4("0", "0.125", "0.25", "0.375"))};
    struct ms_export e;
    assert_int_equal(ms_import_files("moldflow", paths, 2, MS_Q_FILL_TIME, NULL, &e),
                     MS_ERR_INPUT);
    assert_message_has("edges.pat: no mesh node lies in the mid-width band |y - 5 mm| <= 0.5 mm");
    assert_int_equal(e.have, 0);
    assert_null(e.fill.x_m);
}

/* Units: one table for every format (m, mm, cm, um; s, ms; m/s, mm/s,
 * cm/s; "1", "", "-"), each format spelling them its own way. */
static void h5_put(hid_t loc, const char *name, hid_t type, int rank, const hsize_t *dims,
                   const void *data, hid_t memtype, const char *units)
{
    hid_t sp = H5Screate_simple(rank, dims, NULL);
    hid_t d = H5Dcreate2(loc, name, type, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    if (units) {
        hid_t ssp = H5Screate(H5S_SCALAR), ty = H5Tcopy(H5T_C_S1);
        H5Tset_size(ty, strlen(units) + 1);
        hid_t at = H5Acreate2(d, "units", ty, ssp, H5P_DEFAULT, H5P_DEFAULT);
        H5Awrite(at, ty, units);
        H5Aclose(at);
        H5Tclose(ty);
        H5Sclose(ssp);
    }
    H5Dclose(d);
    H5Sclose(sp);
}

static const char *h5_units_cache(const char *name, const char *x_unit, const char *u_unit,
                                  const char *zeta_unit)
{
    static char p[600];
    snprintf(p, sizeof p, "%s/%s", tu_tmpdir(), name);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t f = H5Fcreate(p, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    hid_t sp = H5Screate(H5S_SCALAR), ty = H5Tcopy(H5T_C_S1);
    H5Tset_size(ty, 15);
    hid_t at = H5Acreate2(f, "format", ty, sp, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(at, ty, "moldseg-fields");
    H5Aclose(at);
    H5Tclose(ty);
    H5Sclose(sp);
    hid_t g = H5Gcreate2(f, "velocity", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    double t[2] = {0, 1}, x[2] = {0, 8}, z[2] = {-1, 1}, u[8] = {0, 10, 0, 20, 0, 30, 0, 40};
    unsigned char valid[4] = {1, 1, 1, 1};
    hsize_t d1 = 2, d2[2] = {2, 2}, d3[3] = {2, 2, 2};
    h5_put(g, "time", H5T_IEEE_F64LE, 1, &d1, t, H5T_NATIVE_DOUBLE, "ms");
    h5_put(g, "x", H5T_IEEE_F64LE, 1, &d1, x, H5T_NATIVE_DOUBLE, x_unit);
    h5_put(g, "zeta", H5T_IEEE_F64LE, 1, &d1, z, H5T_NATIVE_DOUBLE, zeta_unit);
    h5_put(g, "u", H5T_IEEE_F64LE, 3, d3, u, H5T_NATIVE_DOUBLE, u_unit);
    h5_put(g, "valid", H5T_STD_U8LE, 2, d2, valid, H5T_NATIVE_UCHAR, NULL);
    H5Gclose(g);
    H5Fclose(f);
    return p;
}

static void units_one_table(void **state)
{
    (void)state;
    /* HDF5: cm, cm/s and "-" (from the union), ms */
    const char *one[] = {h5_units_cache("units_cm.h5", "cm", "cm/s", "-")};
    struct ms_export e;
    if (ms_import_files("hdf5", one, 1, MS_Q_VELOCITY, NULL, &e))
        fail_msg("%s", ms_error_message());
    assert_near(e.velocity.x_m[1], 0.08, 1e-15);
    assert_near(e.velocity.t_s[1], 1e-3, 1e-18);
    double a[4];
    assert_int_equal(ms_export_frame(&e, MS_Q_VELOCITY, 1, a, NULL), MS_OK);
    assert_near(a[3], 0.40, 1e-15);
    ms_export_clear(&e);
    one[0] = h5_units_cache("units_um.h5", "um", "mm/s", "1");
    assert_int_equal(ms_import_files("hdf5", one, 1, MS_Q_VELOCITY, NULL, &e), MS_OK);
    assert_near(e.velocity.x_m[1], 8e-6, 1e-18);
    ms_export_clear(&e);
    /* unknown units are refused, naming the file and the unit */
    one[0] = h5_units_cache("units_bad.h5", "m", "km/h", "1");
    assert_int_equal(ms_import_files("hdf5", one, 1, MS_Q_VELOCITY, NULL, &e), MS_ERR_INPUT);
    assert_message_has("units_bad.h5: dataset /velocity/u: unknown unit 'km/h'");
    one[0] = h5_units_cache("units_case.h5", "MM", "m/s", "1"); /* spelled exactly */
    assert_int_equal(ms_import_files("hdf5", one, 1, MS_Q_VELOCITY, NULL, &e), MS_ERR_INPUT);
    assert_message_has("units_case.h5: dataset /velocity/x: unknown unit 'MM'");

    /* Moldflow XML: cm/s values, times in ms */
    static char buf[8192];
    const char *ind = "<NumberOfIndpVariables>   2</NumberOfIndpVariables>\r\n"
                      "<IndpVar Name=\"Time\" Unit=\"ms\"/>\r\n"
                      "<IndpVar Name=\"Normalized thickness\" Unit=\"\"/>\r\n";
    const char *blk = "<Block Index=\"1\">\r\n"
                      "<IndpVar Name=\"Time\" Value=\"250\" Unit=\"ms\"/>\r\n"
                      "<IndpVar Name=\"Normalized thickness\" Value=\"0.0\" Unit=\"\"/>\r\n"
                      "<Data>\r\n%s</Data>\r\n</Block>\r\n";
    char data[2048];
    snprintf(data, sizeof data, blk, nodes4("10 0 0", "20 0 0", "30 0 0", "40 0 0"));
    snprintf(buf, sizeof buf, "%s%s%s", head("Velocity", 1900, "NDDT", "cm/s", 3, ind), data,
             tail);
    const char *paths[] = {tu_write("u_mesh.pat", mesh_text),
                           fill_xml("u_fill.xml", nodes4("0", "0.125", "0.25", "0.375")),
                           tu_write("u_cm.xml", buf)};
    if (ms_import_files("moldflow", paths, 3, MS_Q_FILL_TIME | MS_Q_VELOCITY, NULL, &e))
        fail_msg("%s", ms_error_message());
    assert_near(e.velocity.t_s[0], 0.25, 1e-15);
    assert_near(e.velocity.a[3], 0.40, 1e-15);
    ms_export_clear(&e);
    /* an IndpVar time in an unknown unit */
    const char *hours = "<Block Index=\"1\">\r\n"
                        "<IndpVar Name=\"Time\" Value=\"1\" Unit=\"h\"/>\r\n"
                        "<Data>\r\n%s</Data>\r\n</Block>\r\n";
    snprintf(data, sizeof data, hours, nodes4("0", "0", "0", "0"));
    snprintf(buf, sizeof buf, "%s%s%s", head("Frozen layer fraction", 9, "NDDT", "-", 1, ""),
             data, tail);
    expect_xml_error("hours.xml", buf, "hours.xml:11: IndpVar Time: unknown unit 'h'");
    snprintf(data, sizeof data, blk, nodes4("1 0 0", "1 0 0", "1 0 0", "1 0 0"));
    snprintf(buf, sizeof buf, "%s%s%s", head("Velocity", 9, "NDDT", "km/h", 3, ind), data, tail);
    expect_xml_error("kmh.xml", buf,
                     "kmh.xml:7: dataset 'Velocity' (ID 9, taken as Velocity by its name): unit "
                     "'km/h' is not a unit of velocity (known: 'm/s', 'mm/s', 'cm/s')");
}

/* A layered result in the one-value-per-layer encoding: two layers (zeta
 * -1 and 1), two frames (t = 0 and 0.5 s), the four nodes; value
 * base + 10 frame + layer at every node. */
static const char *layered_xml(const char *file, const char *name, long id, const char *unit,
                               double base)
{
    static char buf[16384];
    const char *ind = "<NumberOfIndpVariables>   1</NumberOfIndpVariables>\r\n"
                      "<IndpVar Name=\"Time\" Unit=\"s\"/>\r\n";
    size_t len = (size_t)snprintf(buf, sizeof buf, "%s", head(name, id, "NDDT(Node data)", unit, 2, ind));
    const char *t[] = {"0.000000", "0.500000"};
    for (int f = 0; f < 2; f++) {
        char v[64];
        snprintf(v, sizeof v, "%g %g", base + 10 * f, base + 10 * f + 1);
        len += (size_t)snprintf(buf + len, sizeof buf - len, "%s",
                                block(f + 1, t[f], NULL, nodes4(v, v, v, v)));
    }
    snprintf(buf + len, sizeof buf - len, "%s", tail);
    return tu_write(file, buf);
}

/* Every listed Moldflow result by its ID, whatever its name: units
 * converted (percent, C and degree C, Pa-s and Pa·s, 1/s), the optional
 * layered quantities read, checked and round-tripped through the HDF5
 * cache and the field cache; a known ID in an impossible unit refused at
 * its file:line; recognised results no stage uses skipped and listed. */
static void result_ids_units_and_extras(void **state)
{
    (void)state;
    struct ms_export e;
    /* 5620 Percentage frozen layer, in %, by its ID under a German name */
    const char *ind1 = "<NumberOfIndpVariables>   1</NumberOfIndpVariables>\r\n";
    char *a = join(head("Prozent erstarrt", 5620, "NDDT(Node data)", "%", 1, ind1),
                   block(1, "0.000000", NULL, nodes4("10", "20", "30", "40")));
    char *b = join(a, tail);
    const char *pf[] = {tu_write("x.pat", mesh_text), tu_write("pct.xml", b)};
    if (ms_import_files("moldflow", pf, 2, MS_Q_FROZEN, NULL, &e))
        fail_msg("%s", ms_error_message());
    assert_near(e.frozen.a[0], 0.10, 1e-15);
    assert_near(e.frozen.a[3], 0.40, 1e-15);
    ms_export_clear(&e);
    free(a);
    free(b);
    /* a known ID in an impossible unit: the dataset, the unit, file:line */
    const char *bad[] = {tu_write("x.pat", mesh_text),
                         layered_xml("p_bad.xml", "Druck", 1180, "m/s", 1)};
    assert_int_equal(ms_import_files("moldflow", bad, 2, MS_Q_ALL, NULL, &e), MS_ERR_INPUT);
    assert_message_has("p_bad.xml:7: dataset 'Druck' (ID 1180, taken as Pressure by its ID): "
                       "unit 'm/s' is not a unit of Pressure (known: 'MPa', 'kPa', 'Pa', 'bar')");
    bad[1] = layered_xml("g_bad.xml", "Shear rate", 1584, "m/s", 1);
    assert_int_equal(ms_import_files("moldflow", bad, 2, MS_Q_ALL, NULL, &e), MS_ERR_INPUT);
    assert_message_has("g_bad.xml:7: dataset 'Shear rate' (ID 1584, taken as Shear rate by its "
                       "ID): unit 'm/s' is not a unit of shear rate (known: '1/s', 's^-1')");
    bad[1] = layered_xml("t_bad.xml", "Temperature", 1540, "F", 1);
    assert_int_equal(ms_import_files("moldflow", bad, 2, MS_Q_ALL, NULL, &e), MS_ERR_INPUT);
    assert_message_has("t_bad.xml:7: dataset 'Temperature' (ID 1540, taken as Temperature by its "
                       "ID): unit 'F' is not a unit of temperature");
    bad[1] = layered_xml("eta_neg.xml", "Viscosity", 1595, "Pa-s", -5);
    assert_int_equal(ms_import_files("moldflow", bad, 2, MS_Q_ALL, NULL, &e), MS_ERR_INPUT);
    assert_message_has("eta_neg.xml:18: dataset 'Viscosity', ID 11: viscosity -5 Pa s is "
                       "impossible");
    /* velocity, fill time, shear rate, viscosity, temperature; pressure
     * and wall shear stress recognised and skipped */
    const char *paths[] = {tu_write("x.pat", mesh_text),
                           fill_xml("x_fill.xml", nodes4("0", "0.125", "0.25", "0.375")),
                           velocity_a_xml("x_vel.xml"),
                           layered_xml("x_gam.xml", "剪切速率", 1584, "1/s", 100),
                           layered_xml("x_eta.xml", "Viskosität", 1595, "Pa\xc2\xb7s", 200),
                           layered_xml("x_t.xml", "温度", 1540, "\xc2\xb0" "C", 220),
                           layered_xml("x_p.xml", "Druck", 1180, "MPa", 30),
                           layered_xml("x_tau.xml", "Schubspannung", 7050, "MPa", 0.1)};
    /* as UTF-8 files (the names are not in windows-1252) */
    for (int i = 3; i < 8; i++) {
        static char text[16384];
        FILE *fp = fopen(paths[i], "rb");
        size_t n = fread(text, 1, sizeof text - 1, fp);
        fclose(fp);
        text[n] = '\0';
        char *enc = strstr(text, "windows-1252"), *deg = strstr(text, "<!-- a comment \xb0");
        memcpy(enc, "UTF-8", 5);
        memmove(enc + 5, enc + 12, strlen(enc + 12) + 1);
        deg = strstr(text, "<!-- a comment \xb0");
        if (deg)
            deg[15] = 'o';
        fp = fopen(paths[i], "wb");
        fputs(text, fp);
        fclose(fp);
    }
    if (ms_import_files("moldflow", paths, 8, MS_Q_ALL, NULL, &e))
        fail_msg("%s", ms_error_message());
    assert_true((e.have & MS_Q_EXTRAS) == MS_Q_EXTRAS);
    assert_true(tu_contains(e.summary, "'Druck' (ID 1180)"));
    assert_true(tu_contains(e.summary, "'Schubspannung' (ID 7050)"));
    const struct ms_frames *g = ms_export_frames(&e, MS_Q_SHEAR_RATE),
                           *eta = ms_export_frames(&e, MS_Q_VISCOSITY),
                           *T = ms_export_frames(&e, MS_Q_TEMPERATURE);
    assert_int_equal(g->n_layers, 2);
    assert_near(g->a[1], 101.0, 1e-12);                /* frame 0, station 0, layer 1 */
    assert_near(eta->a[2 * 4 + 0], 210.0, 1e-12);      /* frame 1 */
    assert_near(T->a[0], 220.0 + 273.15, 1e-9);        /* C -> K */
    /* round trip through the HDF5 cache */
    static char h5[600], h5b[600];
    snprintf(h5, sizeof h5, "%s/x_extras.h5", tu_tmpdir());
    snprintf(h5b, sizeof h5b, "%s/x_extras_again.h5", tu_tmpdir());
    assert_int_equal(ms_export_write_h5(&e, h5, "moldflow", "x_*.xml", NULL), MS_OK);
    /* the same export, the same bytes: no time stamps anywhere (the 1.8
     * format's object headers keep them unless told not to; they count
     * seconds, hence the pause) */
    sleep(1);
    assert_int_equal(ms_export_write_h5(&e, h5b, "moldflow", "x_*.xml", NULL), MS_OK);
    {
        static char ba[1 << 16], bb[1 << 16];
        FILE *fa = fopen(h5, "rb"), *fb = fopen(h5b, "rb");
        size_t na = fread(ba, 1, sizeof ba, fa), nb = fread(bb, 1, sizeof bb, fb);
        fclose(fa);
        fclose(fb);
        assert_int_equal(na, nb);
        assert_memory_equal(ba, bb, na);
    }
    struct ms_export back;
    const char *one[] = {h5};
    if (ms_import_files("hdf5", one, 1, MS_Q_ALL, NULL, &back))
        fail_msg("%s", ms_error_message());
    for (unsigned q = MS_Q_SHEAR_RATE; q <= MS_Q_TEMPERATURE; q <<= 1) {
        const struct ms_frames *x = ms_export_frames(&e, q), *y = ms_export_frames(&back, q);
        assert_int_equal(y->n_frames, x->n_frames);
        assert_int_equal(y->n_stations, x->n_stations);
        assert_int_equal(y->n_layers, x->n_layers);
        size_t n = x->n_frames * x->n_stations * x->n_layers;
        assert_memory_equal(y->a, x->a, n * sizeof *x->a);
        assert_memory_equal(y->valid, x->valid, x->n_frames * x->n_stations);
    }
    /* the field cache samples them like the velocity; the shear rate it
     * gives is the exported one */
    struct ms_fields_options fo = {.thickness_m = 2e-3};
    ms_fields *f;
    if (ms_fields_create(&back, &fo, &f))
        fail_msg("%s", ms_error_message());
    ms_fields_accel *acc = ms_fields_accel_create();
    double v, rate;
    assert_true(ms_fields_has(f, MS_Q_VISCOSITY));
    /* t = 0.5 s, x = 15 mm, z = 0 (mid-layer): 200 + 10 + 0.5 */
    assert_int_equal(ms_fields_quantity(f, acc, MS_Q_VISCOSITY, 0.5, 15e-3, 0.0, &v), MS_OK);
    assert_near(v, 210.5, 1e-9);
    assert_int_equal(ms_fields_shear_rate(f, acc, 0.25, 15e-3, 0.5e-3, &rate), MS_OK);
    assert_near(rate, 100.0 + 5.0 + 0.75, 1e-9);
    ms_fields_slice *sl = ms_fields_slice_create(f);
    assert_int_equal(ms_fields_slice_set(sl, acc, 0.25), MS_OK);
    assert_int_equal(ms_fields_slice_shear_rate(sl, 15e-3, 0.5e-3, &v), MS_OK);
    assert_near(v, rate, 1e-12);
    assert_int_equal(ms_fields_slice_quantity(sl, MS_Q_TEMPERATURE, 15e-3, 0.0, &v), MS_OK);
    assert_near(v, 220.5 + 5.0 + 273.15, 1e-9);
    ms_fields_slice_free(sl);
    ms_fields_accel_free(acc);
    ms_fields_free(f);
    ms_export_clear(&e);
}

/* inspect lists every problem of an XML file that run would refuse, with
 * file:line, goes on reading, and fails at the end; the description stays. */
static void inspect_lists_xml_problems(void **state)
{
    (void)state;
    const char *ind = "<NumberOfIndpVariables>   1</NumberOfIndpVariables>\r\n";
    char *a = join(head("Frozen layer fraction", 1491, "NDDT", "", 1, ind),
                   block(1, "0.5", NULL, nodes4("0.1", "abc", "1.5", "0.2")));
    char *b = join(a, block(2, "0.25", NULL,
                            "<NodeData ID=\"11\"><DeptValues>0</DeptValues></NodeData>\r\n"
                            "<NodeData ID=\"11\"><DeptValues>0</DeptValues></NodeData>\r\n"));
    char *c = join(b, tail);
    char *d = join(head("Druck", 1180, "NDDT", "m/s", 1, ind), block(1, "0.5", NULL,
                                                                   nodes4("1", "1", "1", "1")));
    char *e = join(d, tail);
    const char *path = tu_write("probs.xml", c), *p2 = tu_write("probs2.xml", e);
    static char out_path[600], text[16384];
    snprintf(out_path, sizeof out_path, "%s/inspect.txt", tu_tmpdir());
    FILE *fp = fopen(out_path, "w");
    assert_int_equal(ms_inspect(path, fp), MS_ERR_INPUT);
    assert_message_has("probs.xml: 4 problems that run would refuse (listed above)");
    assert_int_equal(ms_inspect(p2, fp), MS_ERR_INPUT);
    fclose(fp);
    fp = fopen(out_path, "r");
    size_t n = fread(text, 1, sizeof text - 1, fp);
    text[n] = '\0';
    fclose(fp);
    assert_true(tu_contains(text, "dataset 'Frozen layer fraction' ID 1491")); /* described */
    assert_true(tu_contains(text, "PROBLEM: ") && tu_contains(text, "probs.xml:18: dataset 'Frozen "
                                                                     "layer fraction', ID 22: value "
                                                                     "'abc' is not a number"));
    assert_true(tu_contains(text, "probs.xml:19: dataset 'Frozen layer fraction', ID 33: frozen "
                                  "fraction 1.5 is out of range"));
    assert_true(tu_contains(text, "probs.xml:23: dataset 'Frozen layer fraction': time 0.25 s "
                                  "comes after 0.5 s (line 12)"));
    assert_true(tu_contains(text, "probs.xml:29: dataset 'Frozen layer fraction': ID 11 appears "
                                  "twice in the block (line 28)"));
    assert_true(tu_contains(text, "probs2.xml:7: dataset 'Druck' (ID 1180, taken as Pressure by its "
                                  "ID): unit 'm/s' is not a unit of Pressure"));
    free(a);
    free(b);
    free(c);
    free(d);
    free(e);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(xml_encoding_a_and_reduction),
        cmocka_unit_test(result_ids_units_and_extras),
        cmocka_unit_test(inspect_lists_xml_problems),
        cmocka_unit_test(xml_encoding_b_element_data_and_skips),
        cmocka_unit_test(xml_name_mapping),
        cmocka_unit_test(xml_bad_input),
        cmocka_unit_test(patran_fields_and_errors),
        cmocka_unit_test(h5_round_trip_and_errors),
        cmocka_unit_test(h5_reads_only_needed_frames),
        cmocka_unit_test(import_map_option),
        cmocka_unit_test(mesh_reduction_errors),
        cmocka_unit_test(units_one_table),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
