/* moldseg — XDMF writing shared by the particles file and the cache
 * sidecar (private to src/vis). */
#ifndef MOLDSEG_VIS_XDMF_H
#define MOLDSEG_VIS_XDMF_H

#include <hdf5.h>
#include <stddef.h>
#include <stdio.h>

/* How the sidecar at `xmf` (a resolved path) names the HDF5 file at `h5`
 * (resolved): its file name when both are in one folder, else its
 * absolute path. MS_ERR_INPUT when it does not fit. */
int ms_xdmf_h5_ref(const char *xmf, const char *h5, char *out, size_t n);
/* The document's head (Xdmf 2.0, Domain opened) and tail. */
void ms_xdmf_begin(FILE *fp);
void ms_xdmf_end(FILE *fp);
/* An <Information Name="..." Value="..."/> element (escaped). */
void ms_xdmf_info(FILE *fp, int indent, const char *name, const char *value);
/* <DataItem ... Format="HDF">REF:/DSET</DataItem> with the dataset's own
 * dimensions and number type, read from the open file; -1 when the
 * dataset is missing or of a type XDMF has no name for. */
int ms_xdmf_h5_item(FILE *fp, int indent, hid_t file, const char *ref, const char *dset);
/* A HyperSlab of dataset `dset` (rank dims): `start` and `count` per dim,
 * stride 1, shown as `outer` (the dimensions the grid expects, e.g.
 * "120 20"). -1 as above. */
int ms_xdmf_h5_slab(FILE *fp, int indent, hid_t file, const char *ref, const char *dset,
                    int rank, const hsize_t *start, const hsize_t *count, const char *outer);
/* The shape of a dataset: its rank (-1: missing, or above 3) and dims. */
int ms_xdmf_h5_shape(hid_t file, const char *dset, hsize_t dims[3]);

#endif /* MOLDSEG_VIS_XDMF_H */
