/* moldseg — JSON outputs (jsonout.h). */
#include "common/jsonout.h"

#include "moldseg/error.h"
#include "moldseg/output.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

json_object *ms_json_number_or_null(double v)
{
    return isfinite(v) ? json_object_new_double(v) : NULL;
}

int ms_json_write(json_object *root, const char *path)
{
    const char *text = json_object_to_json_string_ext(root, JSON_C_TO_STRING_PRETTY |
                                                                JSON_C_TO_STRING_NOSLASHESCAPE);
    size_t len = text ? strlen(text) : 0;
    char *buf = text ? malloc(len + 2) : NULL;
    if (!buf) {
        json_object_put(root);
        return ms_error(MS_ERR_NOMEM, "out of memory");
    }
    memcpy(buf, text, len);
    buf[len] = '\n';
    json_object_put(root);
    int rc = ms_output_write("output", path, buf, len + 1);
    free(buf);
    return rc;
}
