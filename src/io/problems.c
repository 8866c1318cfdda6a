/* moldseg — the problem list of `inspect` (see io/problems.h). */
#include "io/problems.h"

#include "moldseg/error.h"

#include <stdarg.h>
#include <stdio.h>

void ms_problem(struct ms_problems *P, const char *fmt, ...)
{
    if (!P)
        return;
    if (P->n++ < MS_PROBLEMS_LISTED && P->out) {
        va_list ap;
        va_start(ap, fmt);
        fprintf(P->out, "  PROBLEM: ");
        vfprintf(P->out, fmt, ap);
        fprintf(P->out, "\n");
        va_end(ap);
    }
}

void ms_problem_from_error(struct ms_problems *P) { ms_problem(P, "%s", ms_error_message()); }
