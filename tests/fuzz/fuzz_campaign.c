/* Fuzz target: campaign files as `moldseg sweep` reads them: the INI
 * dialect, [campaign] keys, axes and their entries, and the cases they make
 * (scene and sheet paths resolve next to the input, where there are none:
 * the loader must refuse them by name). */
#include "fuzz_common.h"

#include "moldseg/moldseg.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".ini");
    struct ms_sweep *s = NULL;
    if (ms_sweep_load(path, &s) == MS_OK)
        ms_sweep_free(s);
    return 0;
}
