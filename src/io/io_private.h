/* moldseg — functions shared between the importer files (private). */
#ifndef MOLDSEG_IO_PRIVATE_H
#define MOLDSEG_IO_PRIVATE_H

#include <stdio.h>

#include "io/patran.h"
#include "io/problems.h"

/* Report progress to the callback of ms_import_set_progress, if any. */
void ms_import_progress(const char *what, double done, double total);

/* 1 when the file starts like XML. */
int ms_xml_probe(const char *path);
/* Describe an HDF5 cache; then read every frame back (checksums, values). */
int ms_h5_inspect(const char *path, FILE *out, struct ms_problems *P);
/* Check one of our own CSV tables as the importer would, every row. */
void ms_csv_check(const char *path, struct ms_problems *P);

/* Node -> station/layer map of the 2.5-D reduction. */
struct reduction {
    size_t nst;            /* stations */
    double *x;             /* [nst], m from the smallest x */
    long *station;         /* [nnodes]: station of the node, -1 outside the band */
    double *zeta;          /* [nnodes]: layer of the node (3-D meshes) */
    int three_d;
    size_t used;
    double spread_m;       /* largest |y - y_mid| used */
    double band_m;
};

/* The reduction of mesh `m` (band_fraction 0: 0.05). On failure (message
 * naming mesh_path) *red holds nothing; ms_reduction_clear is a no-op. */
int ms_reduce_mesh(const struct ms_mesh *m, double band_fraction, struct reduction *red,
                   const char *mesh_path);
void ms_reduction_clear(struct reduction *r);

/* The HDF5 cache (h5_format.c reads, h5_write.c writes). */
#define MS_H5_FORMAT_NAME "moldseg-fields"
/* 2: every dataset carries a Fletcher32 checksum and the file a
 * 'complete' attribute written last (1: neither; still read). */
#define MS_H5_FORMAT_VERSION 2

/* Register the windows-1252 decoder with libxml2 (once). */
void ms_xml_register_cp1252(void);

#endif /* MOLDSEG_IO_PRIVATE_H */
