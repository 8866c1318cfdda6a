/* The README's library example, built against the INSTALLED library
 * through pkg-config by tests/install/install_test.sh:
 *
 *   cc library_example.c $(pkg-config --cflags --libs moldseg) -o example
 *   ./example SCENE.ini [END_TIME_S]
 *
 * Loads a scene, reads its export into the field cache, runs the DEM pass
 * (the scene's seeds) and prints the per-quarter report. */
#include <moldseg/moldseg.h>

#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: %s SCENE.ini [END_TIME_S]\n", argv[0]);
        return 2;
    }
    struct ms_scene sc;
    ms_scene_init(&sc);
    if (ms_scene_load(&sc, argv[1]))
        goto fail;
    if (argc > 2)
        sc.end_time_s = atof(argv[2]); /* a shorter run: stop here (s) */
    const char *paths[MS_SCENE_MAX_FILES];
    for (size_t i = 0; i < sc.n_files; i++)
        paths[i] = sc.files[i];
    struct ms_export *ex = ms_export_new();
    if (!ex || ms_import_files(sc.format, paths, sc.n_files,
                               MS_Q_FILL_TIME | MS_Q_VELOCITY | MS_Q_FROZEN | MS_Q_SHEAR_RATE,
                               &sc.import, ex)) {
        ms_export_free(ex);
        goto fail;
    }
    ms_fields *f;
    struct ms_fields_options o = {.thickness_m = sc.thickness_m, .interp = sc.interp};
    int rc = ms_fields_create(ex, &o, &f); /* the cache takes the data over */
    ms_export_free(ex);
    if (rc)
        goto fail;
    struct ms_report r;
    rc = ms_report_run_seeds(&sc, f, 0, &r); /* [numerics] seeds, at once up to the cores */
    if (!rc) {
        ms_report_print(&r, stdout);
        ms_report_clear(&r);
    }
    ms_fields_free(f);
    if (rc)
        goto fail;
    return 0;
fail:
    fprintf(stderr, "example: %s\n", ms_error_message());
    return 1;
}
