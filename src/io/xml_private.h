/* moldseg — the pieces of the Moldflow XML importer (private):
 *
 *   xml_reader.c   the libxml2 streaming reader (xmlTextReader, error
 *                  handlers): element and text events, lines, attributes
 *   xml_target.c   what a dataset is taken as: known results, the map,
 *                  units
 *   xml_inspect.c  `inspect` of an XML file: statistics and printing
 *   xml_dataset.c  the accumulation of a dataset: values per block, layer
 *                  and node, reduced to stations, then export data
 *   xml_import.c   the importer: the document's elements, the mesh,
 *                  ms_importer_moldflow
 *
 * Each file calls only those above it in this list (the dispatcher
 * io/inspect.c starts an inspect-mode parse through ms_xml_parse).
 */
#ifndef MOLDSEG_IO_XML_PRIVATE_H
#define MOLDSEG_IO_XML_PRIVATE_H

#include "io/io_private.h"
#include "io/export_data.h"
#include "io/units.h"

#include <libxml/xmlreader.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/* ---- the streaming reader (xml_reader.c) ---------------------------------- */

struct xml_reader {
    const char *path;       /* the file being read, for messages */
    xmlTextReaderPtr r;     /* NULL outside ms_xml_read */
    char errmsg[512];       /* libxml2's first error, kept for ours */
    char stack[32][64];     /* names of the open elements */
    int depth;              /* open elements, the current one included */
    char *text;             /* character data of the text element being read */
    size_t ntext, captext;
    int collecting;         /* the current element is a text element */
};

/* What the reader calls back with; each returns MS_OK or an ms_status
 * (message set), which ends the reading. */
struct xml_events {
    /* 1 when the text of element `name` is wanted */
    int (*is_text)(const char *name);
    /* element `name` opened (counted in depth) */
    int (*start)(void *arg, const char *name);
    /* text element `name` closed, with its text (untrimmed, writable) */
    int (*text)(void *arg, const char *name, char *text);
    /* element `name` closed (still counted in depth) */
    int (*end)(void *arg, const char *name);
};

/* Stream `path` through `ev`. Truncated or not well-formed XML, a file
 * without elements and a file that cannot be opened are errors naming the
 * file (and line). libxml2's handlers point at `rd` only during the call. */
int ms_xml_read(struct xml_reader *rd, const char *path, const struct xml_events *ev, void *arg);
/* Free the reader's buffer (the reader itself is freed by ms_xml_read). */
void ms_xml_reader_clear(struct xml_reader *rd);

/* Line of the node being read (the parser itself may be ahead). */
size_t ms_xml_line(const struct xml_reader *rd);
/* Attribute `name` of the current element, trimmed ("" when absent). */
void ms_xml_attr(const struct xml_reader *rd, const char *name, char *out, size_t n);
int ms_xml_has_attr(const struct xml_reader *rd, const char *name);
/* Blanks (space, tab, CR, LF) off both ends, in place. */
void ms_xml_trim(char *s);

/* ---- the import context ---------------------------------------------------- */

enum xml_dtype { DT_UNKNOWN, DT_NODE, DT_ELEM, DT_NONMESH };

/* The Dataset being read. */
struct xml_dataset {
    char name[256];
    long id;
    enum xml_dtype type;
    char unit[64];
    long ncomp, nindep;
    char indep[4][64];
    char indep_unit[4][64];
    size_t nindep_seen;
    unsigned target;       /* ms_quantity, 0: skipped */
    size_t line;
    size_t nblocks;
};

/* The Block being read. */
struct xml_block {
    int open, in_data;
    double val[4];                     /* IndpVar values, names, units */
    char name[4][64], unit[4][64];
    int n;
    int time_ready, has_t, has_zeta;   /* time and layer, decoded once per block */
    double t, zeta;
    size_t line;
    uint32_t no;                       /* counts the blocks of all datasets */
    int values;                        /* DeptValues in the block */
    long entity;                       /* the node or element being read */
    int entity_open, entity_depth, entity_values;
};

/* One block's values reduced to stations (and, for 3-D, node layers). */
struct xml_slice {
    double t, zeta;
    int has_t, has_zeta;
    double *sum;           /* [nst] */
    unsigned *cnt;         /* [nst] */
    size_t line;
    uint32_t block;        /* the one block that fills it */
};

/* The accumulation of the current dataset (xml_dataset.c). */
struct xml_accum {
    struct xml_slice *slices;
    size_t nslices, capslices;
    uint32_t *stamp;       /* [nnodes or nelems]: block that last set it */
    double *nsum;          /* [nnodes] element data averaged to nodes */
    unsigned *ncnt;
    int scale_ready;       /* dataset unit, decoded once */
    double scale, offset;  /* SI = value * scale + offset */
    size_t values;         /* numbers read */
    size_t novalue;
    char skipped[512];     /* datasets not stored, for the summary */
};

/* inspect mode: every dataset described, none stored (xml_inspect.c); what
 * run would refuse is listed and the reading goes on. */
struct xml_inspect {
    FILE *out;             /* NULL: importing */
    struct ms_problems *problems;
    double vmin, vmax, tmin, tmax;
    size_t values, novalue, entities;
    double last_t;         /* the dataset's last block time (NAN: none) */
    size_t last_t_line;
    long *ids;             /* entity IDs of the block, for duplicates */
    size_t *id_lines;
    size_t nids, capids;
};

struct xml_ctx {
    struct xml_reader rd;
    const struct ms_mesh *mesh;
    const struct reduction *red;
    const struct ms_import_options *opt;
    unsigned want;
    struct ms_export *out;
    struct xml_dataset ds;
    int in_dataset;
    struct xml_block blk;
    struct xml_accum acc;
    struct xml_inspect insp;
    long read_id[8];       /* result ID each quantity was read from, by bit */
};

/* The bit number of a single quantity bit (an index into read_id). */
static inline int ms_quantity_slot(unsigned q) { return q ? __builtin_ctz(q) & 7 : 0; }

/* ---- the importer (xml_import.c) -------------------------------------------- */

/* Read one results file into c (its datasets accumulated, or described
 * when c->insp.out is set). */
int ms_xml_parse(struct xml_ctx *c, const char *path);

/* ---- the targets (xml_target.c) --------------------------------------------- */

/* What a dataset is taken as: the scene's map by name first, then the
 * Moldflow result ID, then the name (English or a known localized one). */
struct xml_target {
    unsigned quantity;         /* ms_quantity read into, 0: not used */
    int known;                 /* a known result (or mapped): its unit is checked */
    enum ms_dimension dim;     /* of its values */
    const char *label;         /* the result's English name, or the quantity's */
    const char *why;           /* "by its ID", "by its name", "by --map / [export] map" */
    const char *default_unit;  /* for an empty Unit attribute ("" = dimensionless) */
};
void ms_xml_target(const struct xml_ctx *c, const char *name, long id, struct xml_target *out);
/* The quantity alone (0: not used). */
unsigned ms_xml_target_of(const struct xml_ctx *c, const char *name, long id);
/* The dataset's unit: its own, or the result's default when empty. */
const char *ms_xml_unit_of(const struct xml_dataset *d, const struct xml_target *t);
/* Check the dataset's unit (its DeptVar Unit) against what it is taken as:
 * a known result in an impossible unit is an error naming file:line. */
int ms_xml_check_unit(struct xml_ctx *c);

/* ---- the accumulation (xml_dataset.c) --------------------------------------- */

/* Add the current dataset to the skipped list (`why` may be NULL). */
void ms_xml_note_skipped(struct xml_ctx *c, const char *why);
/* The per-entity arrays for `mesh`: MS_OK or MS_ERR_NOMEM (message set). */
int ms_xml_accum_init(struct xml_accum *a, const struct ms_mesh *mesh);
/* Forget the slices of the current dataset. */
void ms_xml_slices_clear(struct xml_accum *a);
/* Free everything the accumulation holds. */
void ms_xml_accum_clear(struct xml_accum *a);
/* One entity's DeptValues text. */
int ms_xml_take_values(struct xml_ctx *c, const char *text);
/* Element data of a finished block: node averages into the slices. */
int ms_xml_flush_element_block(struct xml_ctx *c);
/* Turn the slices of a finished dataset into export data. */
int ms_xml_finish_dataset(struct xml_ctx *c);

/* ---- inspect (xml_inspect.c) ------------------------------------------------ */

/* Statistics of one entity's values v[0 .. min(n, nv)) (n read). */
void ms_xml_inspect_values(struct xml_ctx *c, const double *v, long n, long nv);
/* Statistics of a finished block (its time). */
void ms_xml_inspect_block(struct xml_ctx *c);
/* Print the description of a finished dataset. */
void ms_xml_inspect_dataset(const struct xml_ctx *c);

#endif /* MOLDSEG_IO_XML_PRIVATE_H */
