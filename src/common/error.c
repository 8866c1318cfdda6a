/* moldseg — per-thread error message. */
#include "moldseg/error.h"

#include <stdarg.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

static _Thread_local char ms_error_buf[2048];

/* Formatted into a buffer of its own first, so that a message may wrap the
 * last one: ms_error(rc, "case %s: %s", label, ms_error_message()). */
int ms_error(int code, const char *fmt, ...)
{
    char buf[sizeof ms_error_buf];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    memcpy(ms_error_buf, buf, sizeof buf);
    return code;
}

const char *ms_error_message(void)
{
    return ms_error_buf;
}

void ms_error_clear(void)
{
    ms_error_buf[0] = '\0';
}

static volatile sig_atomic_t stop_signal;

void ms_stop_request(int signal_number) { stop_signal = signal_number > 0 ? signal_number : 1; }

int ms_stop_signal(void) { return (int)stop_signal; }

void ms_stop_clear(void) { stop_signal = 0; }

int ms_status_exit_code(int status)
{
    if (status == MS_OK)
        return 0;
    if (status == MS_ERR_STOPPED)
        return 128 + (stop_signal > 0 && stop_signal < 64 ? (int)stop_signal : 2);
    if (status == MS_ERR_RUN)
        return 1;
    /* the environment, not the input: a full disk, standard output that
     * cannot be written, no memory, an I/O error (sysexits.h's EX_IOERR) */
    if (status == MS_ERR_IO || status == MS_ERR_NOMEM)
        return 74;
    return 2;
}
