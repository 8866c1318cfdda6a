/* moldseg — the field cache of a run (run.h): the scene's export read and
 * made into fields with every scene option that shapes them, so that the
 * program and a library caller get the same fields from the same scene. */
#include "moldseg/run.h"

#include "moldseg/error.h"
#include "moldseg/import.h"

#include <stdio.h>

int ms_run_load_fields(const struct ms_scene *scene, char *summary, size_t nsummary,
                       ms_fields **fields)
{
    const char *paths[MS_SCENE_MAX_FILES];
    for (size_t i = 0; i < scene->n_files; i++)
        paths[i] = scene->files[i];
    if (summary && nsummary)
        summary[0] = '\0';
    struct ms_export *ex = ms_export_new();
    if (!ex)
        return ms_error(MS_ERR_NOMEM, "out of memory");
    /* the quantities a run uses: temperature is not read */
    int rc = ms_import_files(scene->format, paths, scene->n_files,
                             MS_Q_FILL_TIME | MS_Q_VELOCITY | MS_Q_FROZEN | MS_Q_SHEAR_RATE |
                                 MS_Q_VISCOSITY,
                             &scene->import, ex);
    if (rc) {
        ms_export_free(ex);
        return rc;
    }
    struct ms_export_info info;
    ms_export_describe(ex, &info);
    if (summary && nsummary)
        snprintf(summary, nsummary, "%s", info.summary ? info.summary : "");
    struct ms_fields_options fo = {.thickness_m = scene->thickness_m,
                                   .interp = scene->interp,
                                   .exported_w_only = !scene->continuity,
                                   .frozen_linear_in_t = !scene->frozen_sqrt_time};
    rc = ms_fields_create(ex, &fo, fields);
    ms_export_free(ex);
    return rc;
}
