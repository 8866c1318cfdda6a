/* moldseg — the scene's size distribution readers (private to src/scene):
 * each fills s->classes (shares adding up to 1) or writes a located
 * message into msg and returns MS_ERR_INPUT (MS_ERR_IO: the file cannot
 * be read), leaving no classes. */
#ifndef MOLDSEG_SCENE_PSD_H
#define MOLDSEG_SCENE_PSD_H

#include "moldseg/scene.h"

#include <stddef.h>

/* A CSV file: from_um,to_um,percent rows (psd_file). */
int ms_psd_read_file(struct ms_scene *s, const char *path, char *msg, size_t n);
/* "FROM-TO:PERCENT, ..." (psd_classes). */
int ms_psd_read_inline(struct ms_scene *s, const char *value, char *msg, size_t n);
/* "FROM-TO": one class of 100 % (diameter_range_um). */
int ms_psd_read_range(struct ms_scene *s, const char *value, char *msg, size_t n);

#endif /* MOLDSEG_SCENE_PSD_H */
