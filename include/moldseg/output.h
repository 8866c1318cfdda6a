/* moldseg — outputs, whole or not at all.
 *
 * Every file moldseg writes (result JSON and CSV, plots, the HDF5 cache,
 * checkpoints, the particles file and the XDMF sidecars) goes through one
 * writer: the data go to a temporary file in the target's folder, named
 *
 *   NAME.tmp.PID.N     (PID: this process; N: a counter of the process)
 *
 * which, once complete, is flushed to disk (fsync), renamed over the
 * target and the folder flushed too, so that the target is the old file
 * or the new one, never a part, even after a crash or a power loss. A
 * failed output removes its temporary file; so does a program's signal
 * handler that ends the process (ms_output_remove_all).
 *
 * Writers that write a buffer use ms_output_write; writers that need a
 * file name to hand to a library (HDF5, PLplot) use ms_output_begin, write
 * to ms_output_tmp_path and end with ms_output_commit or ms_output_abort.
 */
#ifndef MOLDSEG_OUTPUT_H
#define MOLDSEG_OUTPUT_H

#include "moldseg/api.h"

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Before any work, check where `path` goes: "-" is standard output (not
 * for the HDF5 files); a symlink is written through to its target; a
 * missing or regular file is (re)placed. MS_ERR_INPUT, with `what` (e.g.
 * "--json") in the message, for a directory, device, FIFO or socket (never
 * replaced), a folder that does not exist or cannot be written, and the
 * same file as one of `inputs` (n entries, NULL ones skipped). `resolved`
 * (nres bytes) gets the path to write. */
MS_API int ms_output_check(const char *what, const char *path, const char *const *inputs,
                           size_t n, char *resolved, size_t nres);

/* `len` bytes to `path` (checked first as ms_output_check, with `what` in
 * the messages), whole or not at all; "-": to standard output. */
MS_API int ms_output_write(const char *what, const char *path, const char *data, size_t len);

/* An output being written to its temporary file. */
typedef struct ms_output ms_output;

/* Start an output to `path` (a path ms_output_check resolved, not "-"):
 * the temporary file is created empty (mode 0666 less the umask) and
 * closed, for a library to open by name (ms_output_tmp_path). MS_ERR_IO
 * (with `what`) when it cannot be created, MS_ERR_NOMEM. */
MS_API int ms_output_begin(const char *what, const char *path, ms_output **out);
/* The temporary file's name: write the output there. */
MS_API const char *ms_output_tmp_path(const ms_output *o);
/* The finished temporary file to disk and renamed over the target (and
 * the folder to disk); frees o. On failure (MS_ERR_IO, with `what` and
 * the reason; errno kept for the caller's own message) the temporary file
 * is removed and the target left as it was. */
MS_API int ms_output_commit(ms_output *o);
/* The temporary file removed, the target left as it was; frees o (NULL:
 * nothing). Keeps errno. */
MS_API void ms_output_abort(ms_output *o);

/* Whether two paths (each as ms_output_check resolved it) name one file:
 * the same device and inode when both exist (hard links, symlinks, "./x"
 * and an absolute path alike), else the same folder (device and inode)
 * and the same final name. "-" names no file (0). */
MS_API int ms_output_same_file(const char *a, const char *b);
/* No two of the n outputs (resolved paths, NULL ones skipped; whats[i]
 * and paths[i] name them in the message) are one file (ms_output_same_file):
 * MS_OK, else MS_ERR_INPUT. "-" (standard output) is no file here. */
MS_API int ms_output_distinct(const char *const *whats, const char *const *paths,
                              const char *const *resolved, size_t n);

/* A set of outputs committed together: between ms_output_set_begin and
 * ms_output_set_end, ms_output_commit (and so ms_output_write) of this
 * thread only flushes the temporary file to disk and holds it; the end
 * renames every held file over its target (`status` MS_OK) or removes
 * them all (any other status), so that a command that fails after some
 * of its outputs were written leaves none of them. Sets nest: only the
 * outermost end commits. ms_output_set_end returns `status`, or MS_ERR_IO
 * (with the message) when a rename fails (the outputs not yet renamed are
 * then removed). Standard output ("-") is written at once. */
MS_API void ms_output_set_begin(void);
MS_API int ms_output_set_end(int status);
/* The temporary file holding the output to `path` (a resolved path) in
 * this thread's open set, for a writer that reads an output back before
 * the set ends (the sidecar of a cache); NULL when none is held. */
MS_API const char *ms_output_pending(const char *path);

/* `len` bytes written whole to the temporary file of `o` (replacing what it
 * holds): MS_OK, or MS_ERR_IO with `what` and the reason (o untouched: the
 * caller aborts it). For writers that build a file in memory (the HDF5
 * files, ms_h5_finish). */
MS_API int ms_output_fill(ms_output *o, const void *data, size_t len);

/* Remove the temporary file of every output still being written. Safe in
 * a signal handler (it only calls unlink, after waiting for the temporary
 * files other threads are creating at that moment): for a handler that
 * ends the process before the outputs could abort themselves. */
MS_API void ms_output_remove_all(void);
/* From now on no temporary file is created: a thread that would create
 * one waits for the end of the process. Safe in a signal handler; for one
 * that ends the process, before ms_output_remove_all (else another thread
 * could create a file after the removal, left when the process ends). */
MS_API void ms_output_block_creation(void);

#ifdef __cplusplus
}
#endif
#endif /* MOLDSEG_OUTPUT_H */
