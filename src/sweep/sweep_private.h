/* moldseg — what the campaign module's files share (private). */
#ifndef MOLDSEG_SWEEP_PRIVATE_H
#define MOLDSEG_SWEEP_PRIVATE_H

#include "moldseg/sweep.h"

/* The job table of s->ncases cases x s->seeds seeds from s->first_seed
 * (none run yet): job j is case j / seeds with seed first + j % seeds. */
int ms_sweep_alloc_jobs(struct ms_sweep *s);

#endif /* MOLDSEG_SWEEP_PRIVATE_H */
