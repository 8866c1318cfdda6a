/* moldseg — XDMF elements (see xdmf.h). Xdmf 2 XML as ParaView's "Xdmf
 * Reader" and "Xdmf3 Reader" read it: DataItem Dimensions slowest first,
 * NumberType Float/Int/UInt/Char/UChar with Precision in bytes, HDF
 * references FILE:/PATH, HyperSlab selections of three rows (start,
 * stride, count). */
#include "vis/xdmf.h"

#include "common/fileio.h"
#include "moldseg/error.h"

#include <limits.h>
#include <stdlib.h>
#include <string.h>


int ms_xdmf_h5_ref(const char *xmf, const char *h5, char *out, size_t n)
{
    char dx[PATH_MAX], dh[PATH_MAX], rx[PATH_MAX], rh[PATH_MAX];
    ms_path_folder(xmf, dx, sizeof dx);
    ms_path_folder(h5, dh, sizeof dh);
    const char *slash = strrchr(h5, '/');
    const char *base = slash ? slash + 1 : h5;
    if (!realpath(dx, rx) || !realpath(dh, rh))
        return ms_error(MS_ERR_INPUT, "%s: cannot resolve its folder", h5);
    int k = strcmp(rx, rh) == 0 ? snprintf(out, n, "%s", base)
                                : snprintf(out, n, "%s%s%s", rh, strcmp(rh, "/") ? "/" : "", base);
    if (k < 0 || (size_t)k >= n)
        return ms_error(MS_ERR_INPUT, "%s: path too long for the XDMF sidecar", h5);
    return MS_OK;
}

/* `s` as XML attribute value or text. */
static void put_escaped(FILE *fp, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&': fputs("&amp;", fp); break;
        case '<': fputs("&lt;", fp); break;
        case '>': fputs("&gt;", fp); break;
        case '"': fputs("&quot;", fp); break;
        case '\'': fputs("&apos;", fp); break;
        default: fputc(*s, fp);
        }
    }
}

void ms_xdmf_begin(FILE *fp)
{
    fputs("<?xml version=\"1.0\" ?>\n"
          "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
          "<Xdmf Version=\"2.0\">\n"
          "  <Domain>\n",
          fp);
}

void ms_xdmf_end(FILE *fp)
{
    fputs("  </Domain>\n</Xdmf>\n", fp);
}

void ms_xdmf_info(FILE *fp, int indent, const char *name, const char *value)
{
    fprintf(fp, "%*s<Information Name=\"", indent, "");
    put_escaped(fp, name);
    fputs("\" Value=\"", fp);
    put_escaped(fp, value);
    fputs("\"/>\n", fp);
}

int ms_xdmf_h5_shape(hid_t file, const char *dset, hsize_t dims[3])
{
    if (H5Lexists(file, dset, H5P_DEFAULT) <= 0)
        return -1;
    hid_t d = H5Dopen2(file, dset, H5P_DEFAULT);
    if (d < 0)
        return -1;
    hid_t sp = H5Dget_space(d);
    int rank = sp < 0 ? -1 : H5Sget_simple_extent_ndims(sp);
    if (rank > 3 || rank < 1)
        rank = -1;
    else
        H5Sget_simple_extent_dims(sp, dims, NULL);
    if (sp >= 0)
        H5Sclose(sp);
    H5Dclose(d);
    return rank;
}

/* XDMF's NumberType and Precision of a dataset's type (0: no name). */
static int number_type(hid_t file, const char *dset, const char **name, int *precision)
{
    hid_t d = H5Dopen2(file, dset, H5P_DEFAULT);
    if (d < 0)
        return 0;
    hid_t t = H5Dget_type(d);
    H5T_class_t cls = t < 0 ? H5T_NO_CLASS : H5Tget_class(t);
    size_t size = t < 0 ? 0 : H5Tget_size(t);
    int ok = 1;
    if (cls == H5T_FLOAT && (size == 4 || size == 8))
        *name = "Float";
    else if (cls == H5T_INTEGER && (size == 1 || size == 4 || size == 8)) {
        int sign = H5Tget_sign(t) == H5T_SGN_2;
        *name = size == 1 ? (sign ? "Char" : "UChar") : (sign ? "Int" : "UInt");
    } else
        ok = 0;
    *precision = (int)size;
    if (t >= 0)
        H5Tclose(t);
    H5Dclose(d);
    return ok;
}

static void put_dims(FILE *fp, int rank, const hsize_t *dims)
{
    for (int k = 0; k < rank; k++)
        fprintf(fp, "%s%llu", k ? " " : "", (unsigned long long)dims[k]);
}

int ms_xdmf_h5_item(FILE *fp, int indent, hid_t file, const char *ref, const char *dset)
{
    hsize_t dims[3];
    int rank = ms_xdmf_h5_shape(file, dset, dims);
    const char *nt;
    int prec;
    if (rank < 0 || !number_type(file, dset, &nt, &prec))
        return -1;
    fprintf(fp, "%*s<DataItem Dimensions=\"", indent, "");
    put_dims(fp, rank, dims);
    fprintf(fp, "\" NumberType=\"%s\" Precision=\"%d\" Format=\"HDF\">", nt, prec);
    put_escaped(fp, ref);
    fputs(":", fp);
    put_escaped(fp, dset);
    fputs("</DataItem>\n", fp);
    return 0;
}

int ms_xdmf_h5_slab(FILE *fp, int indent, hid_t file, const char *ref, const char *dset,
                    int rank, const hsize_t *start, const hsize_t *count, const char *outer)
{
    hsize_t dims[3];
    if (ms_xdmf_h5_shape(file, dset, dims) != rank)
        return -1;
    fprintf(fp, "%*s<DataItem ItemType=\"HyperSlab\" Dimensions=\"%s\" Type=\"HyperSlab\">\n",
            indent, "", outer);
    fprintf(fp, "%*s<DataItem Dimensions=\"3 %d\" Format=\"XML\">", indent + 2, "", rank);
    put_dims(fp, rank, start);
    fputs("  ", fp);
    for (int k = 0; k < rank; k++)
        fprintf(fp, "%s1", k ? " " : "");
    fputs("  ", fp);
    put_dims(fp, rank, count);
    fputs("</DataItem>\n", fp);
    if (ms_xdmf_h5_item(fp, indent + 2, file, ref, dset))
        return -1;
    fprintf(fp, "%*s</DataItem>\n", indent, "");
    return 0;
}
