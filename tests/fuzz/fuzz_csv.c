/* Fuzz target: the CSV importer (and inspect's check of the table) and the
 * field cache built from its output. */
#include "fuzz_common.h"

#include "moldseg/moldseg.h"
#include "io/export_data.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".csv");
    const char *paths[] = {path};
    /* inspect checks the table as the importer would, every row */
    FILE *sink = fopen("/dev/null", "w");
    if (sink) {
        ms_inspect(path, sink);
        fclose(sink);
    }
    struct ms_export e;
    if (ms_import_files("csv", paths, 1, MS_Q_ALL, NULL, &e))
        return 0;
    /* a table alone has one quantity: the cache refuses it cleanly */
    struct ms_fields_options o = {.thickness_m = 2e-3, .interp = MS_INTERP_LINEAR};
    ms_fields *f = NULL;
    if (ms_fields_create(&e, &o, &f) == MS_OK)
        ms_fields_free(f);
    return 0;
}
