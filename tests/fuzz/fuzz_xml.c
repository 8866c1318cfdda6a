/* Fuzz target: the Moldflow XML importer (with a fixed small mesh) and
 * `inspect` on the same input. */
#include "fuzz_common.h"

#include "moldseg/moldseg.h"
#include "io/export_data.h"

static const char *mesh =
    " 1      11       0       2       0       0       0       0       0\n"
    " 0.000000000E+00 0.000000000E+00 0.000000000E+00\n1G       6       0       0  000000\n"
    " 1      22       0       2       0       0       0       0       0\n"
    " 1.000000000E-02 0.000000000E+00 0.000000000E+00\n1G       6       0       0  000000\n"
    " 2     901       2       2       0       0       0       0       0\n"
    "       2       0       1       0\n      11      22\n"
    "99       0       0       1       0       0       0       0       0\n";

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char mesh_path[256];
    if (!mesh_path[0]) {
        snprintf(mesh_path, sizeof mesh_path, "/tmp/moldseg-fuzz-mesh-%ld.pat", (long)getpid());
        FILE *fp = fopen(mesh_path, "w");
        if (!fp)
            abort();
        fputs(mesh, fp);
        fclose(fp);
    }
    const char *path = fuzz_file(data, size, ".xml");
    const char *paths[] = {mesh_path, path};
    struct ms_export e;
    if (ms_import_files("moldflow", paths, 2, MS_Q_ALL, NULL,
                        &e) == MS_OK)
        ms_export_clear(&e);
    FILE *out = fopen("/dev/null", "w");
    if (out) {
        ms_inspect(path, out);
        fclose(out);
    }
    return 0;
}
