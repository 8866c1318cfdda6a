/* moldseg — whole-or-nothing file output. */
#include "common/atomic.h"

#include "common/fileio.h"
#include "moldseg/error.h"
#include "moldseg/report.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <limits.h>


static const char *kind_of(mode_t m)
{
    return S_ISDIR(m) ? "a directory" : S_ISCHR(m) || S_ISBLK(m) ? "a device"
           : S_ISFIFO(m)                                          ? "a FIFO"
           : S_ISSOCK(m)                                          ? "a socket"
                                                                  : "not a regular file";
}

int ms_output_check(const char *what, const char *path, const char *const *inputs, size_t n,
                    char *resolved, size_t nres)
{
    if (strcmp(path, "-") == 0) {
        snprintf(resolved, nres, "-");
        return MS_OK;
    }
    if (!path[0])
        return ms_error(MS_ERR_INPUT, "%s: empty file name", what);
    struct stat st;
    char target[PATH_MAX];
    snprintf(target, sizeof target, "%s", path);
    if (lstat(path, &st) == 0 && S_ISLNK(st.st_mode)) {
        /* written through to what the link names (the link stays) */
        if (!realpath(path, target)) {
            if (errno != ENOENT)
                return ms_error(MS_ERR_INPUT, "%s %s: cannot follow the link: %s", what, path,
                                strerror(errno));
            ssize_t k = readlink(path, target, sizeof target - 1);
            if (k < 0)
                return ms_error(MS_ERR_INPUT, "%s %s: cannot follow the link: %s", what, path,
                                strerror(errno));
            target[k] = '\0';
            if (target[0] != '/') { /* relative to the link's folder */
                char dir[PATH_MAX], rel[PATH_MAX];
                ms_path_folder(path, dir, sizeof dir);
                snprintf(rel, sizeof rel, "%s", target);
                if ((size_t)snprintf(target, sizeof target, "%s/%s", dir, rel) >= sizeof target)
                    return ms_error(MS_ERR_INPUT, "%s %s: path too long", what, path);
            }
        }
    }
    int exists = stat(target, &st) == 0;
    if (exists && !S_ISREG(st.st_mode))
        return ms_error(MS_ERR_INPUT, "%s %s: is %s; an output is written only to a regular file "
                        "(not replaced)", what, path, kind_of(st.st_mode));
    char dir[PATH_MAX];
    ms_path_folder(target, dir, sizeof dir);
    struct stat ds;
    if (stat(dir, &ds) != 0 || !S_ISDIR(ds.st_mode))
        return ms_error(MS_ERR_INPUT, "%s %s: folder %s does not exist", what, path, dir);
    if (access(dir, W_OK | X_OK) != 0)
        return ms_error(MS_ERR_INPUT, "%s %s: folder %s is not writable: %s", what, path, dir,
                        strerror(errno));
    for (size_t i = 0; exists && i < n; i++) {
        struct stat is;
        if (inputs[i] && stat(inputs[i], &is) == 0 && is.st_dev == st.st_dev &&
            is.st_ino == st.st_ino)
            return ms_error(MS_ERR_INPUT, "%s %s: is the input %s; it would be overwritten", what,
                            path, inputs[i]);
    }
    if ((size_t)snprintf(resolved, nres, "%s", target) >= nres)
        return ms_error(MS_ERR_INPUT, "%s %s: path too long", what, path);
    return MS_OK;
}

int ms_file_write_atomic(const char *out, const char *data, size_t len)
{
    char path[PATH_MAX];
    int rc0 = ms_output_check("output", out, NULL, 0, path, sizeof path);
    if (rc0)
        return rc0;
    if (strcmp(path, "-") == 0) {
        if (fwrite(data, 1, len, stdout) != len || fflush(stdout) != 0)
            return ms_error(MS_ERR_IO, "standard output: cannot write: %s", strerror(errno));
        return MS_OK;
    }
    size_t n = strlen(path) + 16;
    char *tmp = malloc(n);
    if (!tmp)
        return ms_error(MS_ERR_NOMEM, "%s: out of memory", path);
    snprintf(tmp, n, "%s.tmpXXXXXX", path);
    int fd = mkstemp(tmp);
    if (fd < 0) {
        int rc = ms_error(MS_ERR_IO, "%s: cannot create: %s", path, strerror(errno));
        free(tmp);
        return rc;
    }
    /* mkstemp makes the file private; give it the usual permissions */
    mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, 0666 & ~mask);
    FILE *fp = fdopen(fd, "wb");
    int ok = fp && fwrite(data, 1, len, fp) == len;
    ok = (fp ? fclose(fp) == 0 : (close(fd), 0)) && ok;
    if (!ok || rename(tmp, path) != 0) {
        int rc = ms_error(MS_ERR_IO, "%s: cannot write: %s", path, strerror(errno));
        unlink(tmp);
        free(tmp);
        return rc;
    }
    free(tmp);
    return MS_OK;
}
