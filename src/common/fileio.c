/* moldseg — small file helpers. */
#include "common/fileio.h"

#include "moldseg/error.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char *kind_of(mode_t m)
{
    return S_ISDIR(m) ? "a directory" : S_ISCHR(m) || S_ISBLK(m) ? "a device"
           : S_ISFIFO(m)                                          ? "a FIFO"
           : S_ISSOCK(m)                                          ? "a socket"
                                                                  : "not a regular file";
}

int ms_input_check(const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0 || S_ISREG(st.st_mode))
        return MS_OK;
    return ms_error(MS_ERR_INPUT, "%s: is %s; an input must be a regular file", path,
                    kind_of(st.st_mode));
}

int ms_input_check_text(const char *path)
{
    struct stat st;
    int rc = ms_input_check(path);
    if (!rc && stat(path, &st) == 0 && (unsigned long long)st.st_size > MS_FILE_READ_MAX)
        rc = ms_error(MS_ERR_INPUT, "%s: %.1f GB, larger than the %zu MiB a text file may have "
                      "here", path, (double)st.st_size / 1e9, MS_FILE_READ_MAX >> 20);
    return rc;
}

char *ms_file_read_all(const char *path, size_t *len)
{
    /* errno says the status of every failure (ms_file_status): ENXIO an
     * input that is not a regular file or too large, EINTR stopped */
    if (ms_input_check(path)) {
        errno = ENXIO;
        return NULL;
    }
    /* O_NONBLOCK: a FIFO put in place after the check must not block the
     * open; the fstat below refuses it */
    int fd = open(path, O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) {
        int e = errno;
        ms_error(ms_file_status(e), "%s: cannot open: %s", path, strerror(e));
        errno = e;
        return NULL;
    }
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        ms_error(MS_ERR_INPUT, "%s: is %s; an input must be a regular file", path,
                 kind_of(st.st_mode));
        close(fd);
        errno = ENXIO;
        return NULL;
    }
    if ((unsigned long long)st.st_size > MS_FILE_READ_MAX) {
        ms_error(MS_ERR_INPUT, "%s: %.1f GB, larger than the %zu MiB a text file may have here "
                 "(a CSV table, scene or campaign); convert a large export from its XML",
                 path, (double)st.st_size / 1e9, MS_FILE_READ_MAX >> 20);
        close(fd);
        errno = ENXIO;
        return NULL;
    }
    fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    size_t chunk = (size_t)1 << 16, cap = chunk + 1, n = 0;
    char *buf = malloc(cap);
    int err = 0, stopped = 0, too_big = 0;
    while (buf) {
        if (ms_stop_signal()) {
            stopped = 1;
            break;
        }
        if (n + chunk + 1 > cap) {
            if (n + chunk > MS_FILE_READ_MAX) { /* it grew while read */
                too_big = 1;
                break;
            }
            char *nb = realloc(buf, cap * 2);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2;
        }
        ssize_t got = read(fd, buf + n, chunk);
        if (got < 0 && errno == EINTR)
            continue;
        if (got < 0) {
            err = errno;
            break;
        }
        if (got == 0)
            break;
        int binary = memchr(buf + n, '\0', (size_t)got) != NULL;
        n += (size_t)got;
        if (binary)
            break; /* the caller refuses it; no need to read the rest */
    }
    close(fd);
    if (!buf) {
        ms_error(MS_ERR_NOMEM, "%s: out of memory", path);
        errno = ENOMEM;
        return NULL;
    }
    if (err || stopped || too_big) {
        free(buf);
        if (stopped)
            ms_error(MS_ERR_STOPPED, "%s: stopped (signal %d) while reading", path,
                     ms_stop_signal());
        else if (too_big)
            ms_error(MS_ERR_INPUT, "%s: larger than %zu MiB", path, MS_FILE_READ_MAX >> 20);
        else
            ms_file_read_error(path, err);
        errno = stopped ? EINTR : too_big ? ENXIO : err;
        return NULL;
    }
    buf[n] = '\0';
    *len = n;
    return buf;
}

int ms_file_status(int err)
{
    switch (err) {
    case ENOENT: case ENOTDIR: case EISDIR: case EACCES: case EPERM: case ELOOP:
    case ENAMETOOLONG: case ENXIO: case ENODEV:
        return MS_ERR_INPUT; /* the name given is wrong or not readable */
    case ENOMEM:
        return MS_ERR_NOMEM;
    case EINTR:
        return MS_ERR_STOPPED; /* a signal asked the read to stop */
    default:
        return MS_ERR_IO; /* EIO, EMFILE, ...: the machine, not the name */
    }
}

int ms_file_read_error(const char *path, int err)
{
    if (err == EISDIR)
        return ms_error(MS_ERR_INPUT, "%s: a directory, not a file", path);
    return ms_error(ms_file_status(err), "%s: cannot read: %s", path,
                    err ? strerror(err) : "read failed");
}

int ms_file_open_error(const char *path)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        int e = errno;
        return ms_error(ms_file_status(e), "%s: cannot open: %s", path, strerror(e));
    }
    errno = 0;
    int c = fgetc(fp), e = errno, bad = ferror(fp);
    fclose(fp);
    if (bad)
        return ms_file_read_error(path, e);
    if (c == EOF)
        return ms_error(MS_ERR_INPUT, "%s: an empty file", path);
    return ms_error(MS_ERR_INPUT, "%s: cannot open (the library gave no reason)", path);
}

size_t ms_file_head(const char *path, char *buf, size_t n)
{
    buf[0] = '\0';
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
        return 0;
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return 0;
    size_t got = fread(buf, 1, n - 1, fp);
    fclose(fp);
    buf[got] = '\0';
    return got;
}

void ms_path_folder(const char *path, char *dir, size_t n)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(dir, n, ".");
    else if (slash == path)
        snprintf(dir, n, "/");
    else
        snprintf(dir, n, "%.*s", (int)(slash - path), path);
}

int ms_path_beside(const char *file, const char *rel, char *out, size_t n)
{
    const char *slash = strrchr(file, '/');
    int w = rel[0] == '/' || !slash ? snprintf(out, n, "%s", rel)
                                    : snprintf(out, n, "%.*s/%s", (int)(slash - file), file, rel);
    if (w < 0 || (size_t)w >= n) {
        if (n)
            out[0] = '\0';
        return -1;
    }
    return 0;
}
