/* Fuzz target: INI scene files and their validation. */
#include "fuzz_common.h"

#include "moldseg/moldseg.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".ini");
    struct ms_scene s;
    ms_scene_init(&s);
    if (ms_scene_load(&s, path) == MS_OK)
        ms_scene_validate(&s);
    return 0;
}
