/* moldseg — error reporting.
 *
 * A library function that fails writes one message, where the problem is
 * detected, and returns a negative code (or NULL); callers only pass the code
 * up. The message names the file, line/row/element and the value, in the form
 * "FILE:LINE: what is wrong". It is kept per thread.
 */
#ifndef MOLDSEG_ERROR_H
#define MOLDSEG_ERROR_H

#include "moldseg/api.h"

#ifdef __cplusplus
extern "C" {
#endif

enum ms_status {
    MS_OK = 0,
    MS_ERR_RUN = -1,    /* a run failed (domain error, lost particle, ...) */
    MS_ERR_INPUT = -2,  /* bad input: file, scene, option */
    MS_ERR_NOMEM = -3,  /* out of memory */
    MS_ERR_IO = -4,     /* cannot read or write a file (disk full, I/O error) */
    MS_ERR_STOPPED = -5, /* stopped on request (a signal): nothing was written */
};

/* Record a message (printf-style) and return `code`, so that a caller can
 * write `return ms_error(MS_ERR_INPUT, "%s:%zu: ...", ...)`. */
MS_API int ms_error(int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* The last message recorded in this thread ("" when none). */
MS_API const char *ms_error_message(void);

/* Forget the last message. */
MS_API void ms_error_clear(void);

/* Map a status to the CLI exit code (the one mapping; the man page's EXIT
 * STATUS): 0 ok, 1 failed run (MS_ERR_RUN), 2 bad input or usage
 * (MS_ERR_INPUT), 74 the environment (MS_ERR_IO, MS_ERR_NOMEM: a full disk,
 * standard output that cannot be written, an I/O error, no memory;
 * sysexits.h's EX_IOERR), 128 + the signal for a stop (130 for SIGINT, 143
 * for SIGTERM). */
MS_API int ms_status_exit_code(int status);

/* Ask every run of this process to stop at its next step boundary (and a
 * cache being written to stop between datasets), returning MS_ERR_STOPPED
 * with where it stopped. Safe to call from a signal handler: it only
 * stores the signal number. */
MS_API void ms_stop_request(int signal_number);
/* The signal a stop was asked for with, 0 when none. */
MS_API int ms_stop_signal(void);
/* Forget a stop request (before the next run of a long-lived caller). */
MS_API void ms_stop_clear(void);

#ifdef __cplusplus
}
#endif
#endif /* MOLDSEG_ERROR_H */
