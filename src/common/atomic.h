/* moldseg — whole-or-nothing file output (private). */
#ifndef MOLDSEG_ATOMIC_H
#define MOLDSEG_ATOMIC_H

#include <stddef.h>

/* Write `len` bytes to `path` (after ms_output_check) through a temporary
 * file in the same folder, renamed over it only when everything was
 * written; "-": to standard output. */
int ms_file_write_atomic(const char *path, const char *data, size_t len);

#endif /* MOLDSEG_ATOMIC_H */
