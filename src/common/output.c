/* moldseg — the one whole-or-nothing writer of every output (output.h).
 *
 * The temporary files being written are kept in a fixed table (no
 * allocation), so that a signal handler can remove them
 * (ms_output_remove_all): a slot is claimed, its name written, and only
 * then marked as a file to remove. */
#include "moldseg/output.h"

#include "common/fileio.h"
#include "common/output_private.h"
#include "moldseg/error.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Outputs being written at once (a run writes at most three: the particles
 * file, its sidecar, a checkpoint; our choice, with room for a caller of
 * the library that writes from several threads). */
#define MAX_OPEN 32
/* A temporary file's name: the target's and ".tmp.PID.N" */
#define TMP_NAME_MAX (PATH_MAX + 48)
/* Names tried when one is taken (a file left by an earlier process of the
 * same id) */
#define NAME_TRIES 100

enum { SLOT_FREE, SLOT_CLAIMED, SLOT_FILE };
static _Atomic int slot_state[MAX_OPEN];
static char slot_tmp[MAX_OPEN][TMP_NAME_MAX];
static _Atomic unsigned long tmp_counter;

struct ms_output {
    int slot;
    char what[128];      /* the option or role, for the messages */
    char target[];       /* the resolved path it replaces */
};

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


static int slot_claim(void)
{
    for (int i = 0; i < MAX_OPEN; i++) {
        int free_state = SLOT_FREE;
        if (atomic_compare_exchange_strong(&slot_state[i], &free_state, SLOT_CLAIMED))
            return i;
    }
    return -1;
}

static void slot_release(int i) { atomic_store(&slot_state[i], SLOT_FREE); }

int ms_output_begin(const char *what, const char *path, ms_output **out)
{
    *out = NULL;
    size_t len = strlen(path);
    ms_output *o = malloc(sizeof *o + len + 1);
    if (!o)
        return ms_error(MS_ERR_NOMEM, "%s %s: out of memory", what, path);
    snprintf(o->what, sizeof o->what, "%s", what);
    memcpy(o->target, path, len + 1);
    o->slot = slot_claim();
    if (o->slot < 0) {
        free(o);
        return ms_error(MS_ERR_IO, "%s %s: more than %d outputs written at once", what, path,
                        MAX_OPEN);
    }
    char *tmp = slot_tmp[o->slot];
    for (int k = 0;; k++) {
        unsigned long n = atomic_fetch_add(&tmp_counter, 1);
        if ((size_t)snprintf(tmp, TMP_NAME_MAX, "%s.tmp.%ld.%lu", path, (long)getpid(), n) >=
            TMP_NAME_MAX) {
            slot_release(o->slot);
            free(o);
            return ms_error(MS_ERR_INPUT, "%s %s: path too long", what, path);
        }
        /* marked before it exists: a signal between the two removes a
         * file of this name, which only this process makes */
        atomic_store(&slot_state[o->slot], SLOT_FILE);
        ms_output_create_enter();
        int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        ms_output_create_leave();
        if (fd >= 0) {
            close(fd);
            break;
        }
        int err = errno;
        atomic_store(&slot_state[o->slot], SLOT_CLAIMED);
        if (err != EEXIST || k + 1 == NAME_TRIES) {
            slot_release(o->slot);
            free(o);
            errno = err;
            return ms_error(MS_ERR_IO, "%s %s: cannot create a file in its folder: %s", what,
                            path, strerror(err));
        }
    }
    *out = o;
    return MS_OK;
}

const char *ms_output_tmp_path(const ms_output *o) { return slot_tmp[o->slot]; }

void ms_output_abort(ms_output *o)
{
    if (!o)
        return;
    int err = errno;
    unlink(slot_tmp[o->slot]);
    slot_release(o->slot);
    free(o);
    errno = err;
}

/* The data of `path` on disk. A file system that cannot (EINVAL, ENOTSUP:
 * some network and FUSE ones) is no reason to fail the output. */
static int sync_path(const char *path, int flags)
{
    int fd = open(path, O_RDONLY | O_CLOEXEC | flags);
    if (fd < 0)
        return -1;
    int rc = fsync(fd) == 0 || errno == EINVAL || errno == ENOTSUP ? 0 : -1;
    int err = errno;
    close(fd);
    errno = err;
    return rc;
}

/* This thread's open set (ms_output_set_begin): how deep, and the outputs
 * it holds, flushed to disk, to rename at its end. */
static _Thread_local int set_depth;
static _Thread_local ms_output *set_held[MAX_OPEN];
static _Thread_local size_t set_n;

/* A commit that failed (errno its reason): the message, the output
 * given up. */
static int commit_failed(ms_output *o)
{
    int err = errno;
    int rc = ms_error(MS_ERR_IO, "%s %s: cannot write: %s", o->what, o->target, strerror(err));
    ms_output_abort(o);
    errno = err;
    return rc;
}

int ms_output_commit(ms_output *o)
{
    const char *tmp = slot_tmp[o->slot];
    if (set_depth > 0) { /* held: renamed with the rest of the set */
        if (sync_path(tmp, 0) != 0)
            return commit_failed(o);
        set_held[set_n++] = o; /* at most MAX_OPEN outputs exist at once */
        return MS_OK;
    }
    if (sync_path(tmp, 0) != 0 || rename(tmp, o->target) != 0)
        return commit_failed(o);
    slot_release(o->slot);
    /* the rename on disk too; the target is whole either way, so a folder
     * that cannot be flushed is not an error */
    char dir[PATH_MAX];
    ms_path_folder(o->target, dir, sizeof dir);
    int err = errno;
    sync_path(dir, O_DIRECTORY);
    errno = err;
    free(o);
    return MS_OK;
}

void ms_output_set_begin(void) { set_depth++; }

int ms_output_set_end(int status)
{
    if (set_depth <= 0 || --set_depth > 0)
        return status; /* the outermost end decides */
    size_t i = 0;
    for (; status == MS_OK && i < set_n; i++) {
        ms_output *o = set_held[i];
        if (rename(slot_tmp[o->slot], o->target) != 0) {
            /* the temporary files are complete and in the targets' folders:
             * a rename fails only on a failing file system; those renamed
             * stay (each whole), the others go */
            status = ms_error(MS_ERR_IO, "%s %s: cannot write: %s", o->what, o->target,
                              strerror(errno));
            break;
        }
        slot_release(o->slot);
        char dir[PATH_MAX];
        ms_path_folder(o->target, dir, sizeof dir);
        sync_path(dir, O_DIRECTORY);
        free(o);
        set_held[i] = NULL;
    }
    for (; i < set_n; i++)
        ms_output_abort(set_held[i]);
    set_n = 0;
    return status;
}

const char *ms_output_pending(const char *path)
{
    for (size_t i = 0; i < set_n; i++)
        if (set_held[i] && ms_output_same_file(set_held[i]->target, path))
            return slot_tmp[set_held[i]->slot];
    return NULL;
}

int ms_output_fill(ms_output *o, const void *data, size_t len)
{
    int fd = open(slot_tmp[o->slot], O_WRONLY | O_TRUNC | O_CLOEXEC);
    const char *p = data;
    size_t done = 0;
    while (fd >= 0 && done < len) {
        ssize_t k = write(fd, p + done, len - done);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0) {
            if (k == 0)
                errno = ENOSPC;
            break;
        }
        done += (size_t)k;
    }
    int err = errno;
    if (fd >= 0 && close(fd) != 0 && done == len) {
        err = errno;
        done = 0;
    }
    if (fd < 0 || done != len)
        return ms_error(MS_ERR_IO, "%s %s: cannot write: %s", o->what, o->target,
                        strerror(err));
    return MS_OK;
}

/* The folder of `path` and its final name. */
static int folder_of(const char *path, struct stat *ds, const char **name)
{
    char dir[PATH_MAX];
    ms_path_folder(path, dir, sizeof dir);
    const char *slash = strrchr(path, '/');
    *name = slash ? slash + 1 : path;
    return stat(dir, ds);
}

int ms_output_same_file(const char *a, const char *b)
{
    if (!a || !b || strcmp(a, "-") == 0 || strcmp(b, "-") == 0)
        return 0;
    struct stat sa, sb;
    int ea = stat(a, &sa) == 0, eb = stat(b, &sb) == 0;
    if (ea && eb)
        return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
    if (ea != eb)
        return 0; /* one name exists, the other not: two files */
    const char *na, *nb;
    if (folder_of(a, &sa, &na) != 0 || folder_of(b, &sb, &nb) != 0)
        return strcmp(a, b) == 0;
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino && strcmp(na, nb) == 0;
}

int ms_output_distinct(const char *const *whats, const char *const *paths,
                       const char *const *resolved, size_t n)
{
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; resolved[i] && j < n; j++) {
            if (!resolved[j])
                continue;
            if (ms_output_same_file(resolved[i], resolved[j]))
                return ms_error(MS_ERR_INPUT, "%s %s and %s %s: the same file; give each "
                                "output its own file", whats[i], paths[i], whats[j], paths[j]);
        }
    return MS_OK;
}

/* The removal under way (a second signal), and the calls creating a
 * temporary file now (all threads; this thread's). */
static _Atomic int removing;
static _Atomic int creating;
static _Thread_local int creating_here;

void ms_output_create_enter(void)
{
    creating_here++;
    atomic_fetch_add(&creating, 1);
    if (atomic_load(&removing)) { /* the process is ending: create nothing */
        atomic_fetch_sub(&creating, 1);
        creating_here--;
        for (;;)
            pause();
    }
}

void ms_output_create_leave(void)
{
    atomic_fetch_sub(&creating, 1);
    creating_here--;
}

void ms_output_block_creation(void) { atomic_store(&removing, 1); }

void ms_output_remove_all(void)
{
    /* every creation on another thread done first (a few system calls:
     * the wait is short); one interrupted on this thread cannot finish */
    while (atomic_load(&creating) - creating_here > 0)
        ;
    for (int i = 0; i < MAX_OPEN; i++)
        if (atomic_load(&slot_state[i]) == SLOT_FILE)
            unlink(slot_tmp[i]);
}

int ms_output_write(const char *what, const char *path, const char *data, size_t len)
{
    char target[PATH_MAX];
    int rc = ms_output_check(what, path, NULL, 0, target, sizeof target);
    if (rc)
        return rc;
    if (strcmp(target, "-") == 0) {
        if (fwrite(data, 1, len, stdout) != len || fflush(stdout) != 0)
            return ms_error(MS_ERR_IO, "standard output: cannot write: %s", strerror(errno));
        return MS_OK;
    }
    ms_output *o;
    if ((rc = ms_output_begin(what, target, &o)))
        return rc;
    if ((rc = ms_output_fill(o, data, len))) {
        ms_output_abort(o);
        return rc;
    }
    return ms_output_commit(o);
}
