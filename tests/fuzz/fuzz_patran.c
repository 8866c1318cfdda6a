/* Fuzz target: the Patran neutral mesh reader. */
#include "fuzz_common.h"

#include "io/patran.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct ms_mesh m;
    if (ms_patran_read_buffer("fuzz.pat", (const char *)data, size, &m) == 0) {
        for (size_t i = 0; i < m.nnodes; i++)
            if (ms_mesh_node(&m, m.id[i]) != (long)i)
                abort();
        ms_mesh_clear(&m);
    }
    return 0;
}
