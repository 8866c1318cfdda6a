/* moldseg — the INI dialect of scene and campaign files (private).
 *
 * [section]; name = value or name: value; full-line comments with ';' or
 * '#'; an inline comment is ';' after a space or tab (a '#' inside a value,
 * "plaque #2", stays); a UTF-8 BOM is skipped; lines of any length. */
#ifndef MOLDSEG_INI_H
#define MOLDSEG_INI_H

#include <stddef.h>

/* Called for each name = value in order, with its line (1-based), and for
 * each [section] line with name NULL and value NULL; returns 0 to stop at
 * that line. */
typedef int (*ms_ini_handler)(void *user, size_t line, const char *section, const char *name,
                              const char *value);

/* Parse `text` (modified in place). Returns 0, or the line of the first
 * error: where the handler returned 0 (*handler_failed = 1; its message is
 * its own), or a line that is not INI (*handler_failed = 0). */
size_t ms_ini_parse(char *text, ms_ini_handler fn, void *user, int *handler_failed);

#endif /* MOLDSEG_INI_H */
