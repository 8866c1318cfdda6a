/* moldseg — the whole-or-nothing writer's part for the library's own
 * writers (private; output.h is the public part). */
#ifndef MOLDSEG_COMMON_OUTPUT_PRIVATE_H
#define MOLDSEG_COMMON_OUTPUT_PRIVATE_H

/* Around a call that (re)creates a temporary file by its name (H5Fcreate
 * with H5F_ACC_TRUNC): ms_output_remove_all, run by a second signal on
 * another thread, waits until every such call has returned before it
 * removes the files, so that none is made again after the removal and
 * left behind when the process ends. A thread that enters after
 * ms_output_block_creation waits for the end of the process. */
void ms_output_create_enter(void);
void ms_output_create_leave(void);

#endif /* MOLDSEG_COMMON_OUTPUT_PRIVATE_H */
