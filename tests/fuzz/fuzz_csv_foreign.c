/* Fuzz target: a CSV table of another simulator, read through a layout
 * ([export] columns, separator, decimal, skip_lines) that the input itself
 * gives: its first line is the columns value, its second line three
 * characters (separator: 0 auto, 1 comma, 2 semicolon, 3 tab, 4 space;
 * decimal: 0 auto, 1 point, 2 comma; skip_lines 0-9), the rest the table.
 * Then the field cache from what was read. */
#include "fuzz_common.h"

#include "moldseg/moldseg.h"
#include "io/export_data.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const uint8_t *nl1 = memchr(data, '\n', size);
    if (!nl1 || nl1 - data > 1500)
        return 0;
    const uint8_t *rest = nl1 + 1, *nl2 = memchr(rest, '\n', size - (size_t)(rest - data));
    if (!nl2 || nl2 - rest < 3)
        return 0;
    char columns[1600];
    memcpy(columns, data, (size_t)(nl1 - data));
    columns[nl1 - data] = '\0';
    struct ms_import_options o;
    memset(&o, 0, sizeof o);
    char msg[512];
    static const char *const seps[] = {"auto", "comma", "semicolon", "tab", "space"};
    static const char *const decs[] = {"auto", "point", "comma"};
    char skip[2] = {(char)('0' + rest[2] % 10), '\0'};
    if (ms_import_options_set_csv(&o, "columns", columns, msg, sizeof msg) ||
        ms_import_options_set_csv(&o, "separator", seps[rest[0] % 5], msg, sizeof msg) ||
        ms_import_options_set_csv(&o, "decimal", decs[rest[1] % 3], msg, sizeof msg) ||
        ms_import_options_set_csv(&o, "skip_lines", skip, msg, sizeof msg))
        return 0;
    const uint8_t *table = nl2 + 1;
    const char *path = fuzz_file(table, size - (size_t)(table - data), ".txt");
    const char *paths[] = {path};
    struct ms_export e;
    if (ms_import_files("csv", paths, 1, MS_Q_ALL, &o, &e))
        return 0;
    struct ms_fields_options fo = {.thickness_m = 2e-3, .interp = MS_INTERP_LINEAR};
    ms_fields *f = NULL;
    if (ms_fields_create(&e, &fo, &f) == MS_OK)
        ms_fields_free(f);
    return 0;
}
