/* moldseg fuzz targets — shared parts. Each target defines
 * LLVMFuzzerTestOneInput; built with -Dfuzz=true (clang) it links libFuzzer,
 * otherwise replay.c turns it into a program that replays a corpus. */
#ifndef MOLDSEG_FUZZ_COMMON_H
#define MOLDSEG_FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* The input as a file (the readers take paths); one per process. */
static inline const char *fuzz_file(const uint8_t *data, size_t size, const char *suffix)
{
    static char path[256];
    if (!path[0]) { /* in memory where there is a tmpfs: millions of inputs, no disk */
        const char *dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
        snprintf(path, sizeof path, "%s/moldseg-fuzz-%ld%s", dir, (long)getpid(), suffix);
    }
    FILE *fp = fopen(path, "wb");
    if (!fp)
        abort();
    if (size)
        fwrite(data, 1, size, fp);
    fclose(fp);
    return path;
}

#endif /* MOLDSEG_FUZZ_COMMON_H */
