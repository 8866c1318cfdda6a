/* moldseg — small file helpers. */
#include "common/fileio.h"

#include "moldseg/error.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

char *ms_file_read_all(const char *path, size_t *len)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        int e = errno;
        ms_error(ms_file_status(e), "%s: cannot open: %s", path, strerror(e));
        errno = e;
        return NULL;
    }
    size_t cap = 1 << 16, n = 0, got;
    char *buf = malloc(cap);
    while (buf && (got = fread(buf + n, 1, cap - n - 1, fp)) > 0) {
        n += got;
        if (n + 1 == cap) {
            char *nb = realloc(buf, cap * 2);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2;
        }
    }
    int e = errno, err = ferror(fp);
    fclose(fp);
    if (!buf) {
        ms_error(MS_ERR_NOMEM, "%s: out of memory", path);
        errno = ENOMEM;
        return NULL;
    }
    if (err) {
        free(buf);
        ms_file_read_error(path, e);
        errno = e;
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
