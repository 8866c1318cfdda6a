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
    MS_ERR_IO = -4,     /* cannot open, read or write a file */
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

/* Map a status to the CLI exit code: 0 ok, 1 failed run, 2 bad input. */
MS_API int ms_status_exit_code(int status);

#ifdef __cplusplus
}
#endif
#endif /* MOLDSEG_ERROR_H */
