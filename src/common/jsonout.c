/* moldseg — JSON outputs (jsonout.h). */
#include "common/jsonout.h"

#include "common/fileio.h"
#include "moldseg/error.h"
#include "moldseg/output.h"

#include <errno.h>
#include <limits.h>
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

int ms_json_read_file(const char *path, json_object **root)
{
    *root = NULL;
    size_t len;
    char *text = ms_file_read_all(path, &len);
    if (!text)
        return ms_file_status(errno);
    if (len > INT_MAX - 1) {
        free(text);
        return ms_error(MS_ERR_INPUT, "%s: not a JSON file moldseg wrote (%zu bytes)", path, len);
    }
    json_tokener *tok = json_tokener_new();
    if (!tok) {
        free(text);
        return ms_error(MS_ERR_NOMEM, "%s: out of memory", path);
    }
    json_object *doc = json_tokener_parse_ex(tok, text, (int)len);
    enum json_tokener_error e = json_tokener_get_error(tok);
    size_t end = json_tokener_get_parse_end(tok), line = 1;
    for (size_t i = 0; i < end && i < len; i++)
        line += text[i] == '\n';
    int rc = MS_OK;
    if (len == 0)
        rc = ms_error(MS_ERR_INPUT, "%s: an empty file, not a JSON result", path);
    else if (e == json_tokener_continue || (!doc && e == json_tokener_success))
        rc = ms_error(MS_ERR_INPUT, "%s: not a whole JSON file: truncated (it ends inside a "
                      "value, line %zu)", path, line);
    else if (e != json_tokener_success)
        rc = ms_error(MS_ERR_INPUT, "%s:%zu: not valid JSON: %s", path, line,
                      json_tokener_error_desc(e));
    else {
        size_t i = end;
        while (i < len && (text[i] == ' ' || text[i] == '\n' || text[i] == '\t' || text[i] == '\r'))
            i++;
        if (i < len)
            rc = ms_error(MS_ERR_INPUT, "%s:%zu: not valid JSON: text after the JSON value", path,
                          line);
    }
    json_tokener_free(tok);
    free(text);
    if (rc)
        json_object_put(doc);
    else
        *root = doc;
    return rc;
}
