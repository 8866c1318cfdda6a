/* moldseg — HDF5 attributes and datasets (private): the one writer and
 * reader of the string and scalar attributes, and the one dataset writer,
 * of the field cache and the checkpoints, and the message of a file that
 * cannot be opened (truncated, damaged).
 * Readers refuse what would not fit: an attribute must hold one value (an
 * array attribute read into one variable would write past it). */
#ifndef MOLDSEG_COMMON_H5ATTR_H
#define MOLDSEG_COMMON_H5ATTR_H

#include <hdf5.h>

/* 0, or -1 when it cannot be written. */
int ms_h5_put_string_attr(hid_t loc, const char *name, const char *value);
int ms_h5_put_scalar_attr(hid_t loc, const char *name, hid_t file_type, hid_t mem_type,
                          const void *value);
/* A dataset of `rank` dims in chunks of `chunk` (no time stamps, so that
 * the same data give the same bytes), each chunk checksummed (Fletcher32:
 * a flipped byte is found on reading; an empty dataset has neither), with
 * its `units` attribute when given; `data` written whole when not empty.
 * 0, or -1 when it cannot be written. */
int ms_h5_put_dataset(hid_t loc, const char *name, hid_t mem_type, hid_t file_type, int rank,
                      const hsize_t *dims, const hsize_t *chunk, const void *data,
                      const char *units);

/* A scalar attribute into *value (of `mem_type`); -1 when it is missing,
 * holds more than one value or cannot be read. */
int ms_h5_get_scalar_attr(hid_t loc, const char *name, hid_t mem_type, void *value);
/* A fixed-length string attribute in a new buffer (NULL: missing, not one
 * fixed-length string, or unreadable). */
char *ms_h5_get_string_attr(hid_t loc, const char *name);
/* A new HDF5 file at path (truncated) as every writer of moldseg makes one:
 * the 1.8 file format and later (object headers, B-trees and heaps carry
 * checksums the library verifies before decoding them: a damaged file is
 * an error, not a crash inside libhdf5), no time stamps (the same data
 * give the same bytes). Negative when it cannot be created. */
hid_t ms_h5_create(const char *path);

/* The message of an HDF5 file that H5Fopen refused, as precise as the
 * file lets it be: truncated (shorter than the end-of-file address its
 * superblock names), damaged, or the system's reason; `what` names the
 * file's role ("the HDF5 file", "the cache"). MS_ERR_INPUT. */
int ms_h5_open_error(const char *path, const char *what);

/* Close a file being written (every object in it closed); `bad` non-zero:
 * an earlier write failed. MS_OK, else MS_ERR_IO with `what`, `path` and
 * the reason in the message (`what` NULL: no message, for a file given
 * up after another failure). After a failed H5Fclose (a full disk: the
 * close flushes) libhdf5 1.10 crashes in its exit-time cleanup
 * (H5F__close_cb on the half-closed file: exit 139), so the library is
 * ended by our own exit handler, which leaves it alone once a close
 * failed: the process is ending, and no HDF5 call follows a failed write
 * in moldseg (each command ends on it). */
int ms_h5_close_written(hid_t file, int bad, const char *what, const char *path);

/* An untrusted HDF5 file read first in a child process: `read(arg)` runs
 * there (its result and output are thrown away) before the caller reads
 * the file itself. libhdf5 1.10 decodes a file's metadata unchecked (the
 * crashes in tests/fuzz/findings/): a crash there ends the child only.
 * MS_OK when the child ended its read (whether the read succeeded or
 * not: the caller's own read then says why); MS_ERR_INPUT "PATH: the HDF5
 * library failed reading this file (damaged or crafted)" when it did not
 * (a signal, an abort, a sanitizer's report); MS_ERR_STOPPED when a
 * signal stopped the wait (ms_stop_signal). Without a child (fork fails;
 * already in one) MS_OK: the file is read unvetted. The price: the file
 * is read twice. */
int ms_h5_vet(const char *path, int (*read)(void *arg), void *arg);

#endif /* MOLDSEG_COMMON_H5ATTR_H */
