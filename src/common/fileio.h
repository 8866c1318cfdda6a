/* moldseg — small file helpers (private). */
#ifndef MOLDSEG_FILEIO_H
#define MOLDSEG_FILEIO_H

#include <stddef.h>

/* The whole file in a new NUL-terminated buffer (*len without the NUL), or
 * NULL with a message naming the file and the reason, errno its cause
 * (ms_file_status(errno) the status). */
char *ms_file_read_all(const char *path, size_t *len);

/* The status of a file that cannot be opened or read, by its errno: a
 * wrong or unreadable name (missing, a directory, no permission) is bad
 * input, MS_ERR_INPUT; no memory MS_ERR_NOMEM; anything else (EIO, no
 * file descriptors left) the environment, MS_ERR_IO. */
int ms_file_status(int err);
/* Why `path` could not be opened by a library (libxml2, ...), found by
 * opening and reading it here: the message ("cannot open: REASON", "a
 * directory, not a file", "an empty file") and its status. */
int ms_file_open_error(const char *path);
/* The message of a read of `path` that failed with errno err ("a
 * directory, not a file" for EISDIR), and its status. */
int ms_file_read_error(const char *path, int err);

/* Up to n - 1 first bytes of the file into buf, NUL-terminated; the count
 * (0 when the file cannot be read). */
size_t ms_file_head(const char *path, char *buf, size_t n);

/* The folder of `path` into dir: "." when it has none, "/" for a file in
 * the root. */
void ms_path_folder(const char *path, char *dir, size_t n);

/* `rel` as seen from the folder of `file` (a scene's export, a campaign's
 * scene) into out; an absolute `rel`, or a `file` without folder, as it
 * is. 0, or -1 (out empty) when it does not fit. */
int ms_path_beside(const char *file, const char *rel, char *out, size_t n);

#endif /* MOLDSEG_FILEIO_H */
