/* Fuzz target: burnoff sheets, strict and with --skip-bad-rows. */
#include "fuzz_common.h"

#include "moldseg/moldseg.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".csv");
    for (int skip = 0; skip < 2; skip++) {
        struct ms_burnoff *b = NULL;
        if (ms_burnoff_read(path, skip, &b) == MS_OK) {
            const struct ms_burnoff_group *g;
            if (ms_burnoff_select(b, path, "x", 20, &g) == MS_OK) {
                double sim[4] = {25, 25, 25, 25};
                struct ms_comparison c;
                ms_compare_quarters(sim, g, &c);
            }
            ms_burnoff_free(b);
        }
    }
    return 0;
}
