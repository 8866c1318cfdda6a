/* The library example of docs/library.md, built against the INSTALLED library
 * through pkg-config by tests/install/install_test.sh:
 *
 *   cc library_example.c $(pkg-config --cflags --libs moldseg) -o example
 *   ./example SCENE.ini [SECTION.KEY=VALUE ...]
 *
 * Loads a scene with its overrides (as `moldseg run --set`), reads its
 * export into the field cache, runs the DEM pass (the scene's seeds) and
 * prints the per-quarter report: what `moldseg run` prints after its
 * first line. */
#include <moldseg/moldseg.h>

#include <stdio.h>

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: %s SCENE.ini [SECTION.KEY=VALUE ...]\n", argv[0]);
        return 2;
    }
    struct ms_scene sc;
    ms_scene_init(&sc);
    int rc = ms_scene_load(&sc, argv[1]);
    for (int i = 2; !rc && i < argc; i++)
        rc = ms_scene_set(&sc, argv[i]); /* e.g. numerics.end_time_s=0.05 */
    if (!rc)
        rc = ms_scene_validate(&sc);
    ms_fields *f = NULL;
    if (!rc) /* the export, made into fields with the scene's options */
        rc = ms_run_load_fields(&sc, NULL, 0, &f);
    struct ms_report r;
    if (!rc) /* [numerics] seeds on [numerics] threads (0: up to the cores) */
        rc = ms_run_seeds(&sc, f, sc.threads, NULL, &r);
    if (!rc) {
        ms_report_print(&r, stdout);
        ms_report_clear(&r);
    }
    ms_fields_free(f);
    if (rc) {
        fprintf(stderr, "example: %s\n", ms_error_message());
        return 1;
    }
    return 0;
}
