/* moldseg — whole-or-nothing file output. */
#include "common/atomic.h"

#include "moldseg/error.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int ms_file_write_atomic(const char *path, const char *data, size_t len)
{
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
