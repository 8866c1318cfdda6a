/* Fuzz target: burnoff sheets as the CLI reads them (`burnoff`, `compare`,
 * `run --measured`): ms_burnoff_read -> ms_table_read (the file's first
 * bytes: old .xls, UTF-16 with or without BOM, UTF-8 BOM — a ZIP goes to
 * the .xlsx reader, fuzzed by fuzz_xlsx;
 * delimiter and decimal comma; libcsv), strict and with --skip-bad-rows;
 * then the group selection as `compare` and `run` make it (no mixture or
 * rate given, each group's own, one that may match none) and Eq. (3). */
#include "fuzz_common.h"

#include "moldseg/moldseg.h"

static void compare(const struct ms_burnoff *b, const char *path, const char *mixture,
                    double rate)
{
    const struct ms_burnoff_group *g;
    if (ms_burnoff_select(b, path, mixture, rate, &g) == MS_OK) {
        double sim[MS_QUARTERS] = {25, 25, 25, 25};
        struct ms_comparison c;
        ms_compare_quarters(sim, NULL, g, &c);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".csv");
    for (int skip = 0; skip < 2; skip++) {
        struct ms_burnoff *b = NULL;
        if (ms_burnoff_read(path, skip, &b) != MS_OK)
            continue;
        compare(b, path, NULL, 0);
        compare(b, path, "x", 20);
        for (size_t g = 0; g < b->ngroups && g < 8; g++)
            compare(b, path, b->groups[g].mixture, b->groups[g].rate_cm3_s);
        ms_burnoff_free(b);
    }
    return 0;
}
