/* moldseg — HDF5 attributes (see h5attr.h). */
#include "common/h5attr.h"

#include "common/output_private.h"
#include "moldseg/error.h"

#include <errno.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
/* A little-endian unsigned of `n` bytes (the superblock's offsets). */
static uint64_t le(const unsigned char *p, int n)
{
    uint64_t v = 0;
    for (int i = n - 1; i >= 0; i--)
        v = v << 8 | p[i];
    return v;
}

int ms_h5_open_error(const char *path, const char *what)
{
    /* The superblock at the start of the file (moldseg's files have no
     * user block) names the end-of-file address: a file shorter than that
     * was cut off (a copy or a download that stopped). The layout, by
     * superblock version (HDF5 File Format Specification, section II.A):
     * v0/v1: version at byte 8, size of offsets at 13, base address at 24
     * (v0) or 28 (v1), then free-space, end-of-file and driver addresses;
     * v2/v3: version at 8, size of offsets at 9, base address at 12, then
     * the extension, end-of-file and root-object addresses. */
    unsigned char sb[128];
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return ms_error(MS_ERR_INPUT, "%s: cannot open %s: %s", path, what, strerror(errno));
    size_t got = fread(sb, 1, sizeof sb, fp);
    fclose(fp);
    struct stat st;
    if (got < 16 || memcmp(sb, "\x89HDF\r\n\x1a\n", 8) != 0 || stat(path, &st) != 0)
        return ms_error(MS_ERR_INPUT, "%s: cannot open %s (damaged: no HDF5 superblock at its "
                        "start)", path, what);
    int version = sb[8], o = version < 2 ? sb[13] : sb[9];
    size_t base = version == 0 ? 24 : version == 1 ? 28 : 12;
    size_t eof_at = base + 2 * (size_t)o; /* after the base and one other address */
    if ((o == 4 || o == 8) && version <= 3 && eof_at + (size_t)o <= got) {
        uint64_t eof = le(sb + base, o) + le(sb + eof_at, o);
        if ((uint64_t)st.st_size < eof)
            return ms_error(MS_ERR_INPUT, "%s: cannot open %s: truncated (%lld bytes of the "
                            "%llu its superblock names)", path, what, (long long)st.st_size,
                            (unsigned long long)eof);
    }
    return ms_error(MS_ERR_INPUT, "%s: cannot open %s (damaged: the HDF5 library cannot read "
                    "its metadata)", path, what);
}

int ms_h5_put_string_attr(hid_t loc, const char *name, const char *value)
{
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, strlen(value) + 1);
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    herr_t st = a < 0 ? -1 : H5Awrite(a, type, value);
    if (a >= 0)
        H5Aclose(a);
    H5Sclose(space);
    H5Tclose(type);
    return st < 0 ? -1 : 0;
}

int ms_h5_put_scalar_attr(hid_t loc, const char *name, hid_t file_type, hid_t mem_type,
                          const void *value)
{
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(loc, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT);
    int rc = a < 0 || H5Awrite(a, mem_type, value) < 0;
    if (a >= 0)
        H5Aclose(a);
    H5Sclose(space);
    return rc ? -1 : 0;
}

int ms_h5_put_dataset(hid_t loc, const char *name, hid_t mem_type, hid_t file_type, int rank,
                      const hsize_t *dims, const hsize_t *chunk, const void *data,
                      const char *units)
{
    hid_t space = H5Screate_simple(rank, dims, NULL);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_obj_track_times(dcpl, 0);
    int empty = 0;
    for (int k = 0; k < rank; k++)
        empty |= dims[k] == 0;
    if (!empty) { /* a filter needs chunks */
        H5Pset_chunk(dcpl, rank, chunk);
        H5Pset_fletcher32(dcpl);
    }
    hid_t d = H5Dcreate2(loc, name, file_type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    int rc = d < 0 ? -1 : 0;
    if (!rc && !empty && H5Dwrite(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
        rc = -1;
    if (!rc && units && ms_h5_put_string_attr(d, "units", units))
        rc = -1;
    if (d >= 0)
        H5Dclose(d);
    H5Pclose(dcpl);
    H5Sclose(space);
    return rc;
}

/* 1 when attribute `a` holds one value (scalar, or one element): what
 * H5Aread may write into one variable. */
static int one_value(hid_t a)
{
    hid_t space = H5Aget_space(a);
    hssize_t n = space < 0 ? -1 : H5Sget_simple_extent_npoints(space);
    if (space >= 0)
        H5Sclose(space);
    return n == 1;
}

int ms_h5_get_scalar_attr(hid_t loc, const char *name, hid_t mem_type, void *value)
{
    if (H5Aexists(loc, name) <= 0)
        return -1;
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    int bad = a < 0 || !one_value(a) || H5Aread(a, mem_type, value) < 0;
    if (a >= 0)
        H5Aclose(a);
    return bad ? -1 : 0;
}

char *ms_h5_get_string_attr(hid_t loc, const char *name)
{
    if (H5Aexists(loc, name) <= 0)
        return NULL;
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    if (a < 0)
        return NULL;
    hid_t ft = H5Aget_type(a);
    char *out = NULL;
    if (ft >= 0 && one_value(a) && H5Tget_class(ft) == H5T_STRING && !H5Tis_variable_str(ft)) {
        size_t sz = H5Tget_size(ft);
        hid_t mt = H5Tcopy(H5T_C_S1);
        H5Tset_size(mt, sz + 1);
        out = calloc(sz + 2, 1);
        if (out && H5Aread(a, mt, out) < 0) {
            free(out);
            out = NULL;
        }
        H5Tclose(mt);
    }
    if (ft >= 0)
        H5Tclose(ft);
    H5Aclose(a);
    return out;
}

hid_t ms_h5_create(const char *path)
{
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_LATEST);
    hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
    H5Pset_obj_track_times(fcpl, 0); /* the root group too: same data, same bytes */
    ms_output_create_enter(); /* TRUNC recreates a removed name */
    hid_t file = H5Fcreate(path, H5F_ACC_TRUNC, fcpl, fapl);
    ms_output_create_leave();
    H5Pclose(fcpl);
    H5Pclose(fapl);
    return file;
}

/* 1 once a write or close of an HDF5 file failed (h5attr.h) */
static _Atomic int h5_write_failed;

static void h5_end(void)
{
    if (!atomic_load(&h5_write_failed))
        H5close();
}

/* Before main and before any HDF5 call: the library's own exit handler
 * replaced by h5_end (H5dont_atexit works only before the library starts). */
__attribute__((constructor)) static void h5_begin(void)
{
    if (H5dont_atexit() >= 0)
        atexit(h5_end);
}

int ms_h5_close_written(hid_t file, int bad, const char *what, const char *path)
{
    int err = errno;
    if (file >= 0 && H5Fclose(file) < 0) {
        /* the half-closed file that crashes the library's cleanup */
        atomic_store(&h5_write_failed, 1);
        bad = 1;
        err = errno ? errno : err;
    }
    if (!bad)
        return MS_OK;
    if (!what) /* a file given up: the caller's message stays */
        return MS_ERR_IO;
    if (err == EFBIG || err == ENOSPC || err == EDQUOT || err == EIO)
        return ms_error(MS_ERR_IO, "%s %s: cannot write the HDF5 file: %s", what, path,
                        strerror(err));
    return ms_error(MS_ERR_IO, "%s %s: cannot write the HDF5 file (is the disk full?)", what,
                    path);
}

/* 1 in the child of ms_h5_vet (no second child from there) */
static int in_vet_child;

int ms_h5_vet(const char *path, int (*read)(void *arg), void *arg)
{
    if (in_vet_child)
        return MS_OK;
    pid_t pid = fork();
    if (pid < 0)
        return MS_OK;
    if (pid == 0) {
        /* a signal ends the child at once (the parent stops on its own) */
        signal(SIGINT, SIG_DFL);
        signal(SIGTERM, SIG_DFL);
        in_vet_child = 1;
        read(arg);
        _exit(0); /* no exit handlers: the parent's files and streams are its own */
    }
    int st = 0;
    while (waitpid(pid, &st, 0) < 0) {
        if (errno != EINTR)
            return MS_OK;
        if (ms_stop_signal()) {
            kill(pid, SIGKILL);
            while (waitpid(pid, &st, 0) < 0 && errno == EINTR)
                ;
            return ms_error(MS_ERR_STOPPED, "%s: stopped (signal %d) while reading", path,
                            ms_stop_signal());
        }
    }
    if (WIFEXITED(st) && WEXITSTATUS(st) == 0)
        return MS_OK;
    if (ms_stop_signal())
        return ms_error(MS_ERR_STOPPED, "%s: stopped (signal %d) while reading", path,
                        ms_stop_signal());
    if (WIFSIGNALED(st))
        return ms_error(MS_ERR_INPUT, "%s: the HDF5 library failed reading this file (damaged "
                        "or crafted; signal %d inside libhdf5)", path, WTERMSIG(st));
    return ms_error(MS_ERR_INPUT, "%s: the HDF5 library failed reading this file (damaged or "
                    "crafted; its reader ended with status %d)", path, WEXITSTATUS(st));
}
