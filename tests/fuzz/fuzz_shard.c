/* Fuzz target: campaign shard files as `moldseg merge` reads them (they come
 * back from cluster nodes): ms_sweep_merge of the input alone and of the
 * input twice (the duplicate check), then, when it merges, the per-case
 * summaries, the tables (CSV and JSON) and the printed table. */
#include "fuzz_common.h"

#include "moldseg/moldseg.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".json");
    static char out[300];
    if (!out[0])
        snprintf(out, sizeof out, "%s.out", path);
    const char *twice[] = {path, path};
    for (size_t n = 1; n <= 2; n++) {
        struct ms_sweep *s = NULL;
        if (ms_sweep_merge(twice, n, &s) != MS_OK)
            continue;
        for (size_t c = 0; c < s->ncases; c++) {
            struct ms_sweep_summary u;
            ms_sweep_summarise(s, c, &u);
        }
        ms_sweep_write_csv(s, out);
        ms_sweep_write_json(s, out);
        FILE *null = fopen("/dev/null", "w");
        if (null) {
            ms_sweep_print(s, null);
            fclose(null);
        }
        ms_sweep_free(s);
    }
    unlink(out);
    return 0;
}
