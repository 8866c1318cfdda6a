/* moldseg — Patran neutral mesh (private to the importers): node
 * coordinates (packet 1) and element connectivity (packet 2), packet 99
 * ends the file. Fixed-width fields (I2, I8 ...; E16.9), read by column, so
 * fields that run together are read right. Other packets are skipped by
 * their card count. */
#ifndef MOLDSEG_PATRAN_H
#define MOLDSEG_PATRAN_H

#include <stddef.h>

struct ms_mesh {
    size_t nnodes;
    long *id;          /* [nnodes], ascending */
    double *xyz;       /* [nnodes][3], m */
    size_t nelems;
    size_t *eoff;      /* [nelems + 1] offsets into enode */
    size_t *enode;     /* node indices (into id/xyz) */
    long *eid;         /* [nelems], ascending */
};

int ms_patran_read(const char *path, struct ms_mesh *m);
int ms_patran_read_buffer(const char *name, const char *buf, size_t len, struct ms_mesh *m);
void ms_mesh_clear(struct ms_mesh *m);
/* Index of node `id`, or -1. */
long ms_mesh_node(const struct ms_mesh *m, long id);
/* Index of element `id`, or -1. */
long ms_mesh_element(const struct ms_mesh *m, long id);
/* 1 when the file starts like a Patran neutral file. */
int ms_patran_probe(const char *path);

#endif /* MOLDSEG_PATRAN_H */
