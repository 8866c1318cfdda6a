/* moldseg — functions shared between the importer files (private). */
#ifndef MOLDSEG_IO_PRIVATE_H
#define MOLDSEG_IO_PRIVATE_H

#include <stdio.h>

/* 1 when the file starts like XML. */
int ms_xml_probe(const char *path);
/* Describe every dataset of a Moldflow XML file (no mesh needed). */
int ms_xml_inspect(const char *path, FILE *out);
/* Describe an HDF5 cache. */
int ms_h5_inspect(const char *path, FILE *out);

#endif /* MOLDSEG_IO_PRIVATE_H */
