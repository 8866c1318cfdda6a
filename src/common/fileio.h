/* moldseg — small file helpers (private). */
#ifndef MOLDSEG_FILEIO_H
#define MOLDSEG_FILEIO_H

#include <stddef.h>

/* The largest file read whole into memory (a CSV table, a scene, a
 * campaign, a Patran mesh): 1 GiB, our choice (the CSV tables of the
 * largest exports seen are a few hundred MB; bigger ones go through the
 * streamed XML reader or the HDF5 cache). */
#define MS_FILE_READ_MAX ((size_t)1 << 30)

/* An input before it is opened: MS_OK for a regular file or one that does
 * not exist (its reader says so); MS_ERR_INPUT with the message for a
 * directory, device, FIFO or socket (a FIFO would block the open, a
 * device such as /dev/zero never end). */
int ms_input_check(const char *path);
/* ms_input_check, and a file a library reads whole (a JSON result or shard)
 * refused when it is larger than MS_FILE_READ_MAX. */
int ms_input_check_text(const char *path);

/* The whole file in a new NUL-terminated buffer (*len without the NUL), or
 * NULL with a message naming the file and the reason: not a regular file
 * (ms_input_check), larger than MS_FILE_READ_MAX, stopped by a signal
 * (ms_stop_signal) while reading, or a failed open or read, errno its
 * cause (ms_file_status(errno) the status). Binary data end the read
 * early: a NUL byte in a 64 KiB chunk returns the file up to that chunk's
 * end (every caller refuses NUL bytes, with its own message). */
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
 * (0 when the file cannot be read or is not a regular file). */
size_t ms_file_head(const char *path, char *buf, size_t n);

/* The folder of `path` into dir: "." when it has none, "/" for a file in
 * the root. */
void ms_path_folder(const char *path, char *dir, size_t n);

/* `rel` as seen from the folder of `file` (a scene's export, a campaign's
 * scene) into out; an absolute `rel`, or a `file` without folder, as it
 * is. 0, or -1 (out empty) when it does not fit. */
int ms_path_beside(const char *file, const char *rel, char *out, size_t n);

#endif /* MOLDSEG_FILEIO_H */
