/* moldseg — small file helpers (private). */
#ifndef MOLDSEG_FILEIO_H
#define MOLDSEG_FILEIO_H

#include <stddef.h>

/* The whole file in a new NUL-terminated buffer (*len without the NUL), or
 * NULL with a message naming the file. */
char *ms_file_read_all(const char *path, size_t *len);

/* Up to n - 1 first bytes of the file into buf, NUL-terminated; the count
 * (0 when the file cannot be read). */
size_t ms_file_head(const char *path, char *buf, size_t n);

#endif /* MOLDSEG_FILEIO_H */
