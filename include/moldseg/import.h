/* moldseg — importers: exported filling results to SI field data.
 *
 * An importer reads what a molding simulator (or our fixture generator)
 * exported and fills a `struct ms_export`: fill time per station, velocity
 * profiles per (frame, station, layer), frozen-layer fraction per (frame,
 * station). Everything is converted to SI; nodes are reduced to 2.5-D
 * stations along the flow path x (nodes at the same x are averaged: the
 * 2.5-D model assumes the flow is the same across the width).
 */
#ifndef MOLDSEG_IMPORT_H
#define MOLDSEG_IMPORT_H

#include "moldseg/api.h"

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Quantities an importer can be asked for (a run loads only what it needs). */
enum ms_quantity {
    MS_Q_FILL_TIME = 1u << 0,
    MS_Q_VELOCITY = 1u << 1,
    MS_Q_FROZEN = 1u << 2,
    /* optional, layered like the velocity (on its stations and layers),
     * used where exported: */
    MS_Q_SHEAR_RATE = 1u << 3,   /* |du/dz|, 1/s */
    MS_Q_VISCOSITY = 1u << 4,    /* melt viscosity, Pa s */
    MS_Q_TEMPERATURE = 1u << 5,  /* melt temperature, K */
};
/* Every quantity bit. */
#define MS_Q_ALL 0x3fu
#define MS_Q_EXTRAS (MS_Q_SHEAR_RATE | MS_Q_VISCOSITY | MS_Q_TEMPERATURE)

/* An export read into memory (or with frames left on disk): what the
 * importers fill and the field cache takes over. Its layout is private to
 * the library (src/io/export_data.h); users make one with ms_export_new. */
struct ms_export;

MS_API struct ms_export *ms_export_new(void);
/* Free an export and what it holds; NULL is a no-op. */
MS_API void ms_export_free(struct ms_export *e);

/* What an export holds, for messages and listings. */
struct ms_export_info {
    unsigned have;               /* ms_quantity bits read */
    size_t frames, stations, layers; /* of the velocity */
    size_t fill_stations;
    int has_w;                   /* w exported */
    const char *importer;        /* owned by the export */
    const char *summary;         /* what the importer did; owned by the export */
    const char *source;          /* the files read; owned by the export */
};
MS_API void ms_export_describe(const struct ms_export *e, struct ms_export_info *out);

/* A CSV table of another simulator, described instead of our own layout
 * ([export] columns, separator, decimal, skip_lines; docs/formats.md). */
#define MS_CSV_MAX_COLUMNS 12
enum ms_csv_role {
    MS_CSV_TIME = 1, MS_CSV_X, MS_CSV_ZETA, MS_CSV_U, MS_CSV_W, MS_CSV_FILL_TIME, MS_CSV_FROZEN,
    MS_CSV_SHEAR_RATE, MS_CSV_VISCOSITY, MS_CSV_TEMPERATURE,
};
struct ms_csv_column {
    enum ms_csv_role role;
    char header[128];       /* the column's name in the table, unit included */
    /* a wide table: the header holds "{zeta}" or "{time}" where each
     * column's layer (normalized thickness) or time (in the header's unit,
     * for time the unit of the time column) is written; 0: none */
    char placeholder;       /* 'z', 't' or 0 */
    double to_si, offset;   /* of the unit in the header ([unit] or (unit) at its end) */
};
struct ms_csv_layout {
    size_t n_columns;       /* 0: our own layout */
    struct ms_csv_column column[MS_CSV_MAX_COLUMNS];
    char separator;         /* 0: ',' or ';' from the header; ',', ';', '\t', ' ' (blanks) */
    int decimal;            /* 0: a comma only with ';'; 1: point; 2: comma */
    unsigned skip_lines;    /* lines before the header row */
};

/* Options of the importers that need them (Moldflow XML, foreign CSV). */
#define MS_IMPORT_MAX_MAP 8
struct ms_import_options {
    /* result name -> quantity (a name of ms_quantity_from_name), before
     * the result IDs and the standard names ("Fill time", "Velocity", ...) */
    size_t n_map;
    char map_name[MS_IMPORT_MAX_MAP][128];
    unsigned map_quantity[MS_IMPORT_MAX_MAP];
    /* half width of the mid-width band of nodes used, as a fraction of the
     * part's width (0: 0.05) */
    double band_fraction;
    struct ms_csv_layout csv;
};

/* Set one key of a foreign CSV layout: "columns" (ROLE=Header [unit], ...,
 * ROLE one of time, x, zeta, u, w, fill_time, frozen, shear_rate,
 * viscosity, temperature), "separator" (auto, comma, semicolon, tab,
 * space), "decimal" (auto, point, comma), "skip_lines" (a count). MS_OK,
 * or MS_ERR_INPUT with a message without location in msg (also set as the
 * error message): "columns = ...: ...". */
MS_API int ms_import_options_set_csv(struct ms_import_options *o, const char *key,
                                     const char *value, char *msg, size_t nmsg);
/* The value of one of those keys as a scene would write it ("" for
 * columns when none are set). */
MS_API void ms_import_options_get_csv(const struct ms_import_options *o, const char *key,
                                      char *buf, size_t n);

struct ms_importer {
    const char *name;
    /* 1 when the file looks like this importer's format. */
    int (*probe)(const char *path);
    /* Read `n` files; each is recognised from its content. Of what the
     * files hold, only the quantities in `want` are read and stored
     * (out->have says which). 0 or a negative ms_status (message set). */
    int (*read)(const char *const *paths, size_t n, unsigned want,
                const struct ms_import_options *opt, struct ms_export *out);
};

MS_API extern const struct ms_importer ms_importer_csv;
MS_API extern const struct ms_importer ms_importer_h5;   /* the project's cache, docs/formats.md */
MS_API extern const struct ms_importer ms_importer_moldflow; /* Moldflow XML results + Patran mesh */

/* The importer for a format name ("csv"), or NULL. */
MS_API const struct ms_importer *ms_importer_find(const char *name);

/* Read with the importer of `format` ("auto": the first importer whose
 * probe accepts the first file); fill time and velocity, when in `want`,
 * must be among the files (the frozen fraction is optional). */
MS_API int ms_import_files(const char *format, const char *const *paths, size_t n, unsigned want,
                           const struct ms_import_options *opt, struct ms_export *out);

/* Describe what a file holds (any format: CSV, Moldflow XML of any result,
 * Patran mesh, HDF5 cache) on `out`, then check it as run would: every
 * problem run would refuse (non-numbers, out-of-range values, unknown
 * units, duplicate IDs or rows, times that go back, damaged frames) is
 * listed as a "  PROBLEM: FILE:LINE: ..." line, and MS_ERR_INPUT is
 * returned when there is one. A file whose structure cannot be read at all
 * is an error at once. */
MS_API int ms_inspect(const char *path, FILE *out);

/* "fill_time", "velocity", "frozen", "shear_rate", "viscosity",
 * "temperature" -> ms_quantity bit, or 0. */
MS_API unsigned ms_quantity_from_name(const char *name);
/* The other way ("" for no single bit); and the words for messages
 * ("shear rate"). */
MS_API const char *ms_quantity_name(unsigned q);
MS_API const char *ms_quantity_label(unsigned q);

/* Add one `NAME=quantity` assignment (the --map option, the scene's
 * [export] map key) to o's map: the last '=' separates the result name from
 * the quantity (a name of ms_quantity_from_name). MS_OK, or MS_ERR_INPUT
 * with a message without location (also set as the error message) in msg:
 * "map = VALUE: expected ..." or "map: at most ...". */
MS_API int ms_import_options_add_map(struct ms_import_options *o, const char *assignment, char *msg,
                                     size_t nmsg);

/* The identity of an export's files, for checkpoints: one line per file in
 * the given order, "export file K: NAME, SIZE bytes, fnv1a64 HASH" (NAME
 * without its folder, HASH the 64-bit FNV-1a of the whole content, in
 * hex), so that the same content under another folder is the same export
 * and a file changed in place is not. MS_ERR_IO naming a file that cannot
 * be read, MS_ERR_INPUT when the text does not fit in n bytes. */
MS_API int ms_export_files_identity(const char *const *paths, size_t n_files, char *buf, size_t n);

/* Progress of long imports and cache writes (`convert` shows it): fn(arg,
 * what, done, total) is called from the working thread at the start of each
 * XML file and about every 256 KB read ("reading FILE", bytes), and for
 * each frame written ("writing GROUP", frames). NULL: none. One setting
 * for the process, not for threads of their own. */
typedef void (*ms_import_progress_fn)(void *arg, const char *what, double done, double total);
MS_API void ms_import_set_progress(ms_import_progress_fn fn, void *arg);

/* Write an export as the HDF5 cache (whole or not at all). `importer`,
 * `sources` and `note` (may be NULL) are kept as provenance attributes. */
MS_API int ms_export_write_h5(const struct ms_export *e, const char *path, const char *importer,
                              const char *sources, const char *note);

#ifdef __cplusplus
}
#endif
#endif /* MOLDSEG_IMPORT_H */
