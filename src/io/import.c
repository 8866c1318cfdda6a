/* moldseg — the import: the importers' table, a format picked by name or
 * probed, and the checks every export passes whatever read it. Above the
 * importers: they call export.c, never this file. */
#include "common/fileio.h"
#include "moldseg/import.h"
#include "io/export_data.h"

#include "common/fileio.h"

#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <stdio.h>
#include <string.h>
#include <strings.h>

static const struct ms_importer *const importers[] = {&ms_importer_h5, &ms_importer_moldflow,
                                                      &ms_importer_csv};

const struct ms_importer *ms_importer_find(const char *name)
{
    for (size_t i = 0; i < sizeof importers / sizeof importers[0]; i++)
        if (strcasecmp(importers[i]->name, name) == 0)
            return importers[i];
    return NULL;
}

int ms_import_files(const char *format, const char *const *paths, size_t n, unsigned want,
                    const struct ms_import_options *opt, struct ms_export *out)
{
    memset(out, 0, sizeof *out);
    if (n == 0)
        return ms_error(MS_ERR_INPUT, "export: no files given");
    for (size_t i = 0; i < n; i++) { /* a FIFO would block, a device never end */
        int rc = ms_input_check(paths[i]);
        if (rc)
            return rc;
    }
    const struct ms_importer *imp = NULL;
    if (strcasecmp(format, "auto") == 0 && opt && opt->csv.n_columns) {
        imp = &ms_importer_csv; /* a described foreign table, whatever its name */
    } else if (strcasecmp(format, "auto") == 0) {
        for (size_t i = 0; i < sizeof importers / sizeof importers[0] && !imp; i++)
            if (importers[i]->probe(paths[0]))
                imp = importers[i];
        if (!imp) {
            /* a file no probe could read says why (missing, a directory) */
            char head[2];
            if (!ms_file_head(paths[0], head, sizeof head))
                return ms_file_open_error(paths[0]);
            return ms_error(MS_ERR_INPUT, "%s: format not recognised (known: csv, hdf5, moldflow)",
                            paths[0]);
        }
    } else if (!(imp = ms_importer_find(format))) {
        return ms_error(MS_ERR_INPUT,
                        "export format '%s' is unknown (known: auto, csv, hdf5, moldflow)", format);
    }
    return ms_import_with(imp, paths, n, want, opt, out);
}
