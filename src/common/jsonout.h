/* moldseg — JSON outputs (private): one layout for every JSON file the
 * program writes (results, plans, sheets, campaign tables and shards), and
 * the one reader of those it reads back. */
#ifndef MOLDSEG_JSONOUT_H
#define MOLDSEG_JSONOUT_H

#include <json-c/json.h>

/* A number, or null where it is not defined (NAN: a bin not filled).
 * json-c writes doubles with 17 significant digits: they read back to the
 * same double. */
json_object *ms_json_number_or_null(double v);

/* `root` pretty-printed with a final newline to `path` (after
 * ms_output_check; "-": standard output), whole or not at all; `root` is
 * released in any case. */
int ms_json_write(json_object *root, const char *path);

/* The one reader of JSON files (results, shards): the parsed document into
 * *root (the caller puts it), or MS_ERR_INPUT / MS_ERR_IO with a message
 * that says what is wrong where: "cannot open: REASON", "truncated (it
 * ends inside a value)", "LINE: not valid JSON: REASON", "text after the
 * JSON value". */
int ms_json_read_file(const char *path, json_object **root);

#endif /* MOLDSEG_JSONOUT_H */
