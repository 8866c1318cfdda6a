/* moldseg — the problem list of `inspect` (private to the importers).
 *
 * Every importer checks its input as `run` would; under `inspect` a check
 * that fails is listed here and the reading goes on, so that one pass
 * names every problem of a file. problems.c is a leaf: it calls no
 * importer, and the dispatcher (inspect.c) is the only file that reads
 * the count at the end.
 */
#ifndef MOLDSEG_IO_PROBLEMS_H
#define MOLDSEG_IO_PROBLEMS_H

#include <stddef.h>
#include <stdio.h>

/* What `inspect` found that `run` would refuse: every problem is counted,
 * the first MS_PROBLEMS_LISTED are printed on `out` as they are found. */
#define MS_PROBLEMS_LISTED 100
struct ms_problems {
    FILE *out;
    size_t n;
};
/* A problem, its message already located ("FILE:LINE: ..."). */
void ms_problem(struct ms_problems *P, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
/* The message of the last failed call (ms_error_message()). */
void ms_problem_from_error(struct ms_problems *P);

#endif /* MOLDSEG_IO_PROBLEMS_H */
