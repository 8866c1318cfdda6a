/* moldseg — checkpoints of the DEM pass (include/moldseg/dem.h,
 * docs/reliability.md "Checkpoints").
 *
 * One HDF5 file holds the whole state of the simulations of one run (the
 * seeds of [numerics] seeds, in order), at a step boundary of each: what
 * the continuation depends on, so that a resumed run gives the same bytes
 * as one that was never stopped. Layout (format CKPT_VERSION, 7):
 *
 *   /  attributes  format = "moldseg checkpoint", format_version = 7,
 *                  moldseg_version, scene (ms_scene_describe), export
 *                  (ms_export_files_identity), seeds, rng_type,
 *                  complete = 1 (written last: a file without it was not
 *                  finished)
 *   /seed_K        one group per simulation, K = 0 .. seeds - 1:
 *     counters     uint64 [], the names in its attribute `names`
 *     reals        float64 [], names in `names` (every one in SI: s, m,
 *                  m/s, m^2/s, or a ratio)
 *     per bead     [n], the named arrays of the bead table
 *                  (sim_private.h, MS_DEM_BEAD_ARRAYS) in its order:
 *                  x, y, z, x0, y0, z0 (m; x0.. the pair list's
 *                  reference positions), vx, vy, vz (m/s, the last step's
 *                  velocity), ux, uz (m/s, the flow sampled in the last
 *                  step, Adams-Bashforth's previous sample in the stokes
 *                  scheme; NaN: none on the bead's path since its
 *                  insertion or jump), radius (m), mass (kg), frozen_m (frozen
 *                  thickness the bead saw last, m; NaN: none yet; -inf:
 *                  not read, the bead clear of the surface; format 7),
 *                  held_m
 *                  (the capture rule's memory, in its units), capture_time
 *                  (s; NaN: not captured; format 2), state, moved (uint8),
 *                  generation, cell, tears (uint32; format 5: times torn
 *                  out of the skin), id (uint32; format 6: the bead's number
 *                  in insertion order; the arrays are in their order in
 *                  memory, which [numerics] sort_every changes), cell_next
 *                  (int32)
 *     jumped       int32 [njumped]: beads teleported in the last step
 *     cell_head    int32 [cells]: the cell list (-1: empty), cell_stamp
 *                  uint32 [cells] (its epoch stamps)
 *     pair_a, pair_b (int32), pair_gen_a, pair_gen_b (uint32) [npairs]:
 *                  the Verlet list in its order (the order forces are
 *                  summed in)
 *     gate_profile float64 [layers]: the cavity inlet profile (m/s)
 *     rng_state    uint8 []: gsl_rng_state's bytes of the run's stream
 *
 * Forces (fx, fy, fz) are not kept: every step starts them from zero.
 * Every dataset carries a Fletcher32 checksum and the file uses the 1.8
 * object format (checksummed metadata), so damage is found on reading.
 * Written whole or not at all (moldseg/output.h). Raw RNG bytes and native
 * integers: a checkpoint resumes on the same kind of machine (64-bit
 * Linux) and the same moldseg version.
 */
#include "dem/sim_private.h"
#include "common/fileio.h"
#include "common/h5attr.h"
#include "common/output_private.h"

#include "moldseg/error.h"
#include "moldseg/output.h"
#include "ms_config.h"

#include <errno.h>
#include <fcntl.h>
#include <hdf5.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define CKPT_FORMAT "moldseg checkpoint"
#define CKPT_VERSION 7

/* Chunks of at most this many elements (HDF5 chunks stay below 4 GB). */
#define CHUNK_MAX ((hsize_t)1 << 20)

/* The scalars of a simulation, in file order. A new one is added at the
 * end of its list (and the format version raised). */
static const char *const counter_names[] = {
    "n", "step", "plan_steps", "started", "inserting", "rebuild", "rebuilds",
    "fountain_moves", "gate_exits", "deferred", "deferred_moves", "exits_off_layer",
    "ncontacts", "bead_steps", "captured_skipped", "sweeps", "epoch", "cells", "npairs",
    "njumped", "layers", "seed", "overlap_caps", "plan_gate_substeps", "gate_substeps",
    "euler_steps", "surface_skipped", "surface_misses"};
enum {
    C_N, C_STEP, C_PLAN_STEPS, C_STARTED, C_INSERTING, C_REBUILD, C_REBUILDS, C_FOUNTAIN,
    C_GATE_EXITS, C_DEFERRED, C_DEFERRED_MOVES, C_OFF_LAYER, C_NCONTACTS, C_BEAD_STEPS,
    C_SKIPPED, C_SWEEPS, C_EPOCH, C_CELLS, C_NPAIRS, C_NJUMPED, C_LAYERS, C_SEED, C_CAPS,
    C_PLAN_GATE_SUBSTEPS, C_GATE_SUBSTEPS, C_EULER_STEPS, C_SURFACE_SKIPPED,
    C_SURFACE_MISSES, N_COUNTERS
};
static const char *const real_names[] = {
    "t_s", "carry", "rmax_m", "max_overlap", "max_wall_overlap", "gate_ratio", "gate_umax_m_s",
    "s0_m", "gate_q_m2_s", "plan_time_step_s", "plan_end_time_s", "max_overlap_t_s",
    "max_overlap_x_m", "stage_insert_s",
    "stage_sample_s", "stage_pairs_s", "stage_contacts_s", "stage_integrate_s"};
enum {
    R_T, R_CARRY, R_RMAX, R_MAX_OVERLAP, R_MAX_WALL, R_GATE_RATIO, R_GATE_UMAX, R_S0, R_GATE_Q,
    R_DT, R_END, R_MAX_OVERLAP_T, R_MAX_OVERLAP_X, R_STAGE0, N_REALS = R_STAGE0 + MS_SIM_STAGES
};
_Static_assert(sizeof counter_names / sizeof counter_names[0] == N_COUNTERS, "counter names");
_Static_assert(sizeof real_names / sizeof real_names[0] == N_REALS, "real names");

static void join_names(const char *const *names, size_t n, char *out, size_t nout)
{
    size_t used = 0;
    out[0] = '\0';
    for (size_t i = 0; i < n && used < nout; i++) {
        int w = snprintf(out + used, nout - used, "%s%s", i ? "," : "", names[i]);
        if (w < 0)
            break;
        used += (size_t)w;
    }
}

/* Integer attributes (32-bit in the file), through the one attribute
 * writer and reader of src/common/h5attr.c. */
static int put_int_attr(hid_t loc, const char *name, int value)
{
    return ms_h5_put_scalar_attr(loc, name, H5T_STD_I32LE, H5T_NATIVE_INT, &value);
}

static int get_int_attr(hid_t loc, const char *name, int *value)
{
    return ms_h5_get_scalar_attr(loc, name, H5T_NATIVE_INT, value);
}

/* ---- writing ------------------------------------------------------------ */

/* A one-dimensional dataset of `count` elements, checksummed (Fletcher32
 * needs chunks; an empty one has neither), with its units when given. */
static int put_array(hid_t loc, const char *name, hid_t mem_type, hid_t file_type, size_t count,
                     const void *data, const char *units)
{
    hsize_t dims = count, chunk = count < CHUNK_MAX ? count : CHUNK_MAX;
    return ms_h5_put_dataset(loc, name, mem_type, file_type, 1, &dims, &chunk, data, units);
}

static int put_f64(hid_t g, const char *name, size_t n, const double *v, const char *units)
{
    return put_array(g, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, n, v, units);
}
static int put_u8(hid_t g, const char *name, size_t n, const unsigned char *v)
{
    return put_array(g, name, H5T_NATIVE_UCHAR, H5T_STD_U8LE, n, v, NULL);
}
static int put_u32(hid_t g, const char *name, size_t n, const uint32_t *v)
{
    return put_array(g, name, H5T_NATIVE_UINT32, H5T_STD_U32LE, n, v, NULL);
}
static int put_i32(hid_t g, const char *name, size_t n, const int32_t *v)
{
    return put_array(g, name, H5T_NATIVE_INT32, H5T_STD_I32LE, n, v, NULL);
}

/* The memory type of a per-bead array of the table. */
static hid_t bead_mem_type(const struct ms_dem_bead_array *a)
{
    switch (a->type) {
    case MS_DEM_F64: return H5T_NATIVE_DOUBLE;
    case MS_DEM_U8: return H5T_NATIVE_UCHAR;
    case MS_DEM_U32: return H5T_NATIVE_UINT32;
    case MS_DEM_I32: return H5T_NATIVE_INT32;
    default: return H5I_INVALID_HID;
    }
}

/* A per-bead array of the table as its dataset (n elements). */
static int put_bead_array(hid_t g, const struct ms_dem_bead_array *a, size_t n, const void *v)
{
    switch (a->type) {
    case MS_DEM_F64: return put_f64(g, a->name, n, v, a->units);
    case MS_DEM_U8: return put_u8(g, a->name, n, v);
    case MS_DEM_U32: return put_u32(g, a->name, n, v);
    case MS_DEM_I32: return put_i32(g, a->name, n, v);
    default: return -1; /* a state array of a type the file has no rule for */
    }
}

static size_t sim_cells(const ms_sim *sim) { return sim->ncx * sim->ncy * sim->ncz; }

static int put_sim(hid_t file, size_t k, const ms_sim *sim)
{
    char name[32], names[1024];
    snprintf(name, sizeof name, "seed_%zu", k);
    hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
    H5Pset_obj_track_times(gcpl, 0);
    hid_t g = H5Gcreate2(file, name, H5P_DEFAULT, gcpl, H5P_DEFAULT);
    H5Pclose(gcpl);
    if (g < 0)
        return -1;
    size_t ncell = sim_cells(sim), n = sim->n;
    uint64_t c[N_COUNTERS] = {0};
    c[C_N] = n;
    c[C_STEP] = sim->step;
    c[C_PLAN_STEPS] = sim->plan.steps;
    c[C_STARTED] = (uint64_t)sim->started;
    c[C_INSERTING] = (uint64_t)sim->inserting;
    c[C_REBUILD] = (uint64_t)sim->rebuild;
    c[C_REBUILDS] = sim->rebuilds;
    c[C_FOUNTAIN] = sim->fountain_moves;
    c[C_GATE_EXITS] = sim->gate_exits;
    c[C_DEFERRED] = sim->deferred;
    c[C_DEFERRED_MOVES] = sim->deferred_moves;
    c[C_OFF_LAYER] = sim->exits_off_layer;
    c[C_NCONTACTS] = sim->ncontacts;
    c[C_BEAD_STEPS] = sim->bead_steps;
    c[C_SKIPPED] = sim->captured_skipped;
    c[C_SWEEPS] = sim->sweeps;
    c[C_CAPS] = sim->overlap_caps;
    c[C_EPOCH] = sim->epoch;
    c[C_CELLS] = ncell;
    c[C_NPAIRS] = sim->npairs;
    c[C_NJUMPED] = sim->njumped;
    c[C_LAYERS] = sim->nl;
    c[C_SEED] = sim->scene->seed;
    c[C_PLAN_GATE_SUBSTEPS] = sim->plan.gate_substeps;
    c[C_GATE_SUBSTEPS] = sim->gate_substeps;
    c[C_EULER_STEPS] = sim->euler_steps;
    c[C_SURFACE_SKIPPED] = sim->surface_skipped;
    c[C_SURFACE_MISSES] = sim->surface_misses;
    double r[N_REALS];
    r[R_T] = sim->t;
    r[R_CARRY] = sim->carry;
    r[R_RMAX] = sim->rmax;
    r[R_MAX_OVERLAP] = sim->max_overlap;
    r[R_MAX_OVERLAP_T] = sim->max_overlap_t;
    r[R_MAX_OVERLAP_X] = sim->max_overlap_x;
    r[R_MAX_WALL] = sim->max_wall_overlap;
    r[R_GATE_RATIO] = sim->gate_ratio;
    r[R_GATE_UMAX] = sim->gate_umax;
    r[R_S0] = sim->s0;
    r[R_GATE_Q] = sim->gate_q;
    r[R_DT] = sim->plan.time_step_s;
    r[R_END] = sim->plan.end_time_s;
    for (int s = 0; s < MS_SIM_STAGES; s++)
        r[R_STAGE0 + s] = sim->stage_s[s]; /* wall seconds so far: --verbose of a resumed run */

    /* the cell list with stale cells (an old epoch stamp) written as
     * empty: their head is not kept up to date */
    int32_t *head = malloc((ncell ? ncell : 1) * sizeof *head);
    if (!head) {
        H5Gclose(g);
        return -1;
    }
    for (size_t i = 0; i < ncell; i++)
        head[i] = sim->stamp[i] == sim->epoch ? sim->head[i] : -1;

    join_names(counter_names, N_COUNTERS, names, sizeof names);
    int rc = put_array(g, "counters", H5T_NATIVE_UINT64, H5T_STD_U64LE, N_COUNTERS, c, NULL);
    if (!rc) {
        hid_t d = H5Dopen2(g, "counters", H5P_DEFAULT);
        rc = d < 0 || ms_h5_put_string_attr(d, "names", names);
        if (d >= 0)
            H5Dclose(d);
    }
    join_names(real_names, N_REALS, names, sizeof names);
    rc = rc || put_f64(g, "reals", N_REALS, r, NULL);
    if (!rc) {
        hid_t d = H5Dopen2(g, "reals", H5P_DEFAULT);
        rc = d < 0 || ms_h5_put_string_attr(d, "names", names);
        if (d >= 0)
            H5Dclose(d);
    }
    /* every per-bead array that is state, in the table's order */
    const struct ms_dem_bead_array *tab;
    size_t ntab = ms_dem_bead_arrays(&tab);
    for (size_t k = 0; k < ntab && !rc; k++)
        if (tab[k].name)
            rc = put_bead_array(g, &tab[k], n, *ms_dem_bead_ptr((ms_sim *)sim, &tab[k]));
    rc = rc || put_i32(g, "jumped", sim->njumped, sim->jumped) ||
         put_i32(g, "cell_head", ncell, head) || put_u32(g, "cell_stamp", ncell, sim->stamp) ||
         put_i32(g, "pair_a", sim->npairs, sim->pa) || put_i32(g, "pair_b", sim->npairs, sim->pb) ||
         put_u32(g, "pair_gen_a", sim->npairs, sim->ga) ||
         put_u32(g, "pair_gen_b", sim->npairs, sim->gb) ||
         put_f64(g, "gate_profile", sim->nl, sim->gate_prof, "m/s") ||
         put_u8(g, "rng_state", gsl_rng_size(sim->rng), gsl_rng_state(sim->rng));
    free(head);
    H5Gclose(g);
    return rc ? -1 : 0;
}

int ms_sim_checkpoint_write(const char *path, const ms_sim *const *sims, size_t n,
                            const struct ms_run_identity *id)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    char target[PATH_MAX];
    int rc = ms_output_check("--checkpoint", path, NULL, 0, target, sizeof target);
    if (rc)
        return rc;
    if (strcmp(target, "-") == 0)
        return ms_error(MS_ERR_INPUT, "--checkpoint: a checkpoint cannot go to standard output; "
                        "give a file");
    if (n == 0)
        return ms_error(MS_ERR_INPUT, "%s: no simulation to write", path);
    ms_output *out;
    if ((rc = ms_output_begin("--checkpoint", target, &out)))
        return rc;
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_LATEST); /* checksummed metadata */
    ms_output_create_enter(); /* TRUNC recreates a removed name */
    hid_t file = H5Fcreate(ms_output_tmp_path(out), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    ms_output_create_leave();
    H5Pclose(fapl);
    if (file < 0) {
        ms_output_abort(out);
        return ms_error(MS_ERR_IO, "%s: cannot create the HDF5 file", path);
    }
    const char *rng_type = gsl_rng_name(sims[0]->rng);
    int bad = ms_h5_put_string_attr(file, "format", CKPT_FORMAT) ||
              put_int_attr(file, "format_version", CKPT_VERSION) ||
              ms_h5_put_string_attr(file, "moldseg_version", MS_VERSION) ||
              ms_h5_put_string_attr(file, "scene", id->scene ? id->scene : "") ||
              ms_h5_put_string_attr(file, "export", id->export_files ? id->export_files : "") ||
              put_int_attr(file, "seeds", (int)n) || ms_h5_put_string_attr(file, "rng_type", rng_type);
    for (size_t k = 0; !bad && k < n; k++)
        bad = put_sim(file, k, sims[k]);
    /* the completeness mark, last: a file without it was not finished */
    bad = bad || put_int_attr(file, "complete", 1);
    if (bad) {
        ms_h5_close_written(file, 1, "--checkpoint", path);
        ms_output_abort(out);
        return ms_error(MS_ERR_IO, "%s: cannot write the checkpoint (HDF5 write failed); the "
                        "earlier checkpoint, if any, is left as it was", path);
    }
    if ((rc = ms_h5_close_written(file, 0, "--checkpoint", path))) {
        ms_output_abort(out);
        return ms_error(rc, "%s; the earlier checkpoint, if any, is left as it was",
                        ms_error_message());
    }
    if (ms_output_commit(out))
        return ms_error(MS_ERR_IO, "%s: cannot write the checkpoint: %s; the earlier "
                        "checkpoint, if any, is left as it was", path, strerror(errno));
    return MS_OK;
}

/* ---- reading ------------------------------------------------------------ */

static const char *DAMAGED = "the checkpoint is damaged (checksum or structure); it cannot be "
                             "resumed";

/* Dataset `name` of exactly `count` elements into `out` (mem_type). */
static int get_array(hid_t g, const char *name, hid_t mem_type, size_t count, void *out)
{
    if (H5Lexists(g, name, H5P_DEFAULT) <= 0)
        return -1;
    hid_t d = H5Dopen2(g, name, H5P_DEFAULT);
    if (d < 0)
        return -1;
    hid_t space = H5Dget_space(d);
    hsize_t dims = 0;
    int rc = space < 0 || H5Sget_simple_extent_ndims(space) != 1 ||
             H5Sget_simple_extent_dims(space, &dims, NULL) != 1 || dims != (hsize_t)count;
    if (!rc && count > 0 && H5Dread(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
        rc = 1;
    if (space >= 0)
        H5Sclose(space);
    H5Dclose(d);
    return rc ? -1 : 0;
}

/* The length of dataset `name` (rank 1), or -1. */
static long long array_length(hid_t g, const char *name)
{
    if (H5Lexists(g, name, H5P_DEFAULT) <= 0)
        return -1;
    hid_t d = H5Dopen2(g, name, H5P_DEFAULT);
    if (d < 0)
        return -1;
    hid_t space = H5Dget_space(d);
    hsize_t dims = 0;
    long long out = -1;
    if (space >= 0 && H5Sget_simple_extent_ndims(space) == 1 &&
        H5Sget_simple_extent_dims(space, &dims, NULL) == 1)
        out = (long long)dims;
    if (space >= 0)
        H5Sclose(space);
    H5Dclose(d);
    return out;
}

/* The first line where texts a (the checkpoint's) and b (this run's)
 * differ, as "LINE_A" / "LINE_B" ("(none)" past the end of one); 0 when
 * they are the same. */
static int first_difference(const char *a, const char *b, char *la, char *lb, size_t n)
{
    while (*a || *b) {
        const char *ea = strchr(a, '\n'), *eb = strchr(b, '\n');
        size_t na = ea ? (size_t)(ea - a) : strlen(a), nb = eb ? (size_t)(eb - b) : strlen(b);
        if (na != nb || memcmp(a, b, na) != 0) {
            if (*a)
                snprintf(la, n, "%.*s", (int)na, a);
            else
                snprintf(la, n, "(none)");
            if (*b)
                snprintf(lb, n, "%.*s", (int)nb, b);
            else
                snprintf(lb, n, "(none)");
            return 1;
        }
        a += na + (ea ? 1 : 0);
        b += nb + (eb ? 1 : 0);
    }
    return 0;
}

/* Open `path` and check that it is a complete checkpoint of this run with
 * n simulations; the file id, or -1 with the message set. */
static hid_t open_checked(const char *path, size_t n, const struct ms_run_identity *id, int *rc)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    *rc = MS_ERR_INPUT;
    struct stat st;
    if (stat(path, &st) != 0) {
        *rc = ms_error(ms_file_status(errno), "--resume %s: cannot open: %s", path,
                       strerror(errno));
        return -1;
    }
    if (!S_ISREG(st.st_mode)) {
        *rc = ms_error(MS_ERR_INPUT, "--resume %s: not a regular file", path);
        return -1;
    }
    if (H5Fis_hdf5(path) <= 0) {
        *rc = ms_error(MS_ERR_INPUT, "--resume %s: not an HDF5 file (or truncated): not a "
                       "checkpoint; it cannot be resumed", path);
        return -1;
    }
    hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) {
        *rc = ms_error(MS_ERR_INPUT, "--resume %s: %s", path, DAMAGED);
        return -1;
    }
    char *format = ms_h5_get_string_attr(file, "format");
    int version = 0, complete = 0, seeds = 0;
    int ok_format = format && strcmp(format, CKPT_FORMAT) == 0;
    free(format);
    if (!ok_format) {
        H5Fclose(file);
        *rc = ms_error(MS_ERR_INPUT, "--resume %s: an HDF5 file, but not a moldseg checkpoint",
                       path);
        return -1;
    }
    if (get_int_attr(file, "complete", &complete) || complete != 1) {
        H5Fclose(file);
        *rc = ms_error(MS_ERR_INPUT, "--resume %s: the checkpoint is not complete (its writing "
                       "was interrupted); it cannot be resumed", path);
        return -1;
    }
    if (get_int_attr(file, "format_version", &version) || version != CKPT_VERSION) {
        H5Fclose(file);
        *rc = ms_error(MS_ERR_INPUT, "--resume %s: checkpoint format %d, this moldseg reads "
                       "format %d", path, version, CKPT_VERSION);
        return -1;
    }
    char *ver = ms_h5_get_string_attr(file, "moldseg_version");
    char *scene = ms_h5_get_string_attr(file, "scene");
    char *exp = ms_h5_get_string_attr(file, "export");
    char *rng = ms_h5_get_string_attr(file, "rng_type");
    char la[512], lb[512];
    if (!ver || !scene || !exp || !rng || get_int_attr(file, "seeds", &seeds)) {
        *rc = ms_error(MS_ERR_INPUT, "--resume %s: %s", path, DAMAGED);
    } else if (strcmp(ver, MS_VERSION) != 0) {
        *rc = ms_error(MS_ERR_INPUT, "--resume %s: written by moldseg %s, this is moldseg %s: "
                       "resume with that version (or start the run again)", path, ver,
                       MS_VERSION);
    } else if (first_difference(scene, id->scene ? id->scene : "", la, lb, sizeof la)) {
        *rc = ms_error(MS_ERR_INPUT, "--resume %s: written for another scene: '%s' in the "
                       "checkpoint, '%s' now; resume with the scene and --set overrides it was "
                       "written with", path, la, lb);
    } else if (first_difference(exp, id->export_files ? id->export_files : "", la, lb,
                                sizeof la)) {
        *rc = ms_error(MS_ERR_INPUT, "--resume %s: written for another export: '%s' in the "
                       "checkpoint, '%s' now; resume with the export it was written with",
                       path, la, lb);
    } else if (seeds < 1 || (size_t)seeds != n) {
        *rc = ms_error(MS_ERR_INPUT, "--resume %s: holds %d seed(s), this run has %zu", path,
                       seeds, n);
    } else {
        *rc = MS_OK;
    }
    free(ver);
    free(scene);
    free(exp);
    free(rng);
    if (*rc) {
        H5Fclose(file);
        return -1;
    }
    return file;
}

static int get_sim(hid_t file, size_t k, ms_sim *sim, const char *path);

struct vet_arg {
    const char *path;
    size_t n;
    const struct ms_run_identity *id;
    ms_sim *const *sims; /* NULL: the check only */
};

/* In the vetting child (ms_h5_vet): the reads the parent will make. */
static int read_in_child(void *arg)
{
    const struct vet_arg *v = arg;
    int rc;
    hid_t file = open_checked(v->path, v->n, v->id, &rc);
    for (size_t k = 0; file >= 0 && !rc && v->sims && k < v->n; k++)
        rc = get_sim(file, k, v->sims[k], v->path);
    return rc;
}

static int vet(const char *path, size_t n, const struct ms_run_identity *id, ms_sim *const *sims)
{
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
        return MS_OK; /* open_checked says why */
    struct vet_arg v = {path, n, id, sims};
    int rc = ms_h5_vet(path, read_in_child, &v);
    return rc ? ms_error(rc, "--resume %s", ms_error_message()) : MS_OK;
}

int ms_sim_checkpoint_check(const char *path, size_t n, const struct ms_run_identity *id)
{
    int rc = vet(path, n, id, NULL);
    if (rc)
        return rc;
    hid_t file = open_checked(path, n, id, &rc);
    if (file >= 0)
        H5Fclose(file);
    return rc;
}

/* Every index the state holds is in range (a file that passed its
 * checksums could still be made by hand): 0, else -1. */
static int indices_valid(const ms_sim *sim, size_t ncell)
{
    size_t n = sim->n;
    for (size_t i = 0; i < n; i++) {
        if (sim->state[i] > MS_P_FROZEN || sim->moved[i] > 1 || sim->cell[i] >= ncell ||
            sim->next[i] < -1 || sim->next[i] >= (int32_t)n)
            return -1;
    }
    for (size_t c = 0; c < ncell; c++)
        if (sim->head[c] < -1 || sim->head[c] >= (int32_t)n)
            return -1;
    for (size_t p = 0; p < sim->npairs; p++)
        if (sim->pa[p] < 0 || sim->pa[p] >= (int32_t)n || sim->pb[p] < 0 ||
            sim->pb[p] >= (int32_t)n)
            return -1;
    for (size_t k = 0; k < sim->njumped; k++)
        if (sim->jumped[k] < 0 || sim->jumped[k] >= (int32_t)n)
            return -1;
    return 0;
}

/* The beads' numbers are 0 .. n - 1, each once: 0, and at[] made
 * (their inverse), else -1. */
static int ids_valid(ms_sim *sim)
{
    size_t n = sim->n;
    for (size_t k = 0; k < n; k++)
        sim->at[k] = UINT32_MAX;
    for (size_t i = 0; i < n; i++) {
        if (sim->id[i] >= n || sim->at[sim->id[i]] != UINT32_MAX)
            return -1;
        sim->at[sim->id[i]] = (uint32_t)i;
    }
    return 0;
}

static int get_sim(hid_t file, size_t k, ms_sim *sim, const char *path)
{
    char name[32], names[1024];
    snprintf(name, sizeof name, "seed_%zu", k);
    if (H5Lexists(file, name, H5P_DEFAULT) <= 0)
        return ms_error(MS_ERR_INPUT, "--resume %s: %s (no %s)", path, DAMAGED, name);
    hid_t g = H5Gopen2(file, name, H5P_DEFAULT);
    if (g < 0)
        return ms_error(MS_ERR_INPUT, "--resume %s: %s", path, DAMAGED);
    uint64_t c[N_COUNTERS];
    double r[N_REALS];
    int rc = MS_OK;
    hid_t d;
    char *cn = NULL, *rn = NULL;
    if (get_array(g, "counters", H5T_NATIVE_UINT64, N_COUNTERS, c) ||
        get_array(g, "reals", H5T_NATIVE_DOUBLE, N_REALS, r) ||
        (d = H5Dopen2(g, "counters", H5P_DEFAULT)) < 0) {
        H5Gclose(g);
        return ms_error(MS_ERR_INPUT, "--resume %s: %s (%s)", path, DAMAGED, name);
    }
    cn = ms_h5_get_string_attr(d, "names");
    H5Dclose(d);
    if ((d = H5Dopen2(g, "reals", H5P_DEFAULT)) >= 0) {
        rn = ms_h5_get_string_attr(d, "names");
        H5Dclose(d);
    }
    join_names(counter_names, N_COUNTERS, names, sizeof names);
    int names_ok = cn && strcmp(cn, names) == 0;
    join_names(real_names, N_REALS, names, sizeof names);
    names_ok = names_ok && rn && strcmp(rn, names) == 0;
    free(cn);
    free(rn);
    size_t ncell = sim_cells(sim);
    if (!names_ok)
        rc = ms_error(MS_ERR_INPUT, "--resume %s: %s (%s: unknown counters)", path, DAMAGED, name);
    else if (c[C_SEED] != sim->scene->seed || c[C_PLAN_STEPS] != sim->plan.steps ||
             c[C_PLAN_GATE_SUBSTEPS] != sim->plan.gate_substeps ||
             memcmp(&r[R_DT], &sim->plan.time_step_s, sizeof(double)) != 0 ||
             memcmp(&r[R_END], &sim->plan.end_time_s, sizeof(double)) != 0 ||
             c[C_CELLS] != ncell || c[C_LAYERS] != sim->nl)
        rc = ms_error(MS_ERR_INPUT, "--resume %s: %s: its plan (seed %llu, %llu steps of %.6g "
                      "s, %llu cells) is not this run's (seed %lu, %lu steps of %.6g s, %zu "
                      "cells)", path, name, (unsigned long long)c[C_SEED],
                      (unsigned long long)c[C_PLAN_STEPS], r[R_DT], (unsigned long long)c[C_CELLS],
                      sim->scene->seed, sim->plan.steps, sim->plan.time_step_s, ncell);
    else if (c[C_N] > (uint64_t)INT32_MAX || c[C_STEP] > c[C_PLAN_STEPS] ||
             c[C_NJUMPED] > c[C_N] || c[C_NPAIRS] > (uint64_t)SIZE_MAX / 8)
        rc = ms_error(MS_ERR_INPUT, "--resume %s: %s (%s: counts out of range)", path, DAMAGED,
                      name);
    char *rng = rc ? NULL : ms_h5_get_string_attr(file, "rng_type");
    long long rng_len = rc ? -1 : array_length(g, "rng_state");
    if (!rc && (!rng || strcmp(rng, gsl_rng_name(sim->rng)) != 0 || rng_len < 0 ||
                (size_t)rng_len != gsl_rng_size(sim->rng)))
        rc = ms_error(MS_ERR_INPUT, "--resume %s: random generator %s (%lld bytes of state), "
                      "this run's is %s (%zu bytes)", path, rng ? rng : "?", rng_len,
                      gsl_rng_name(sim->rng), gsl_rng_size(sim->rng));
    free(rng);
    size_t n = rc ? 0 : (size_t)c[C_N], npairs = rc ? 0 : (size_t)c[C_NPAIRS];
    /* room for the beads (the arrays only grow) and the pairs */
    if (!rc)
        rc = ms_dem_grow(sim, n);
    if (!rc && npairs > sim->cap_pairs) {
        int ok = 1;
        MS_DEM_RESIZE(sim->pa, npairs, ok);
        MS_DEM_RESIZE(sim->pb, npairs, ok);
        MS_DEM_RESIZE(sim->ga, npairs, ok);
        MS_DEM_RESIZE(sim->gb, npairs, ok);
        if (!ok)
            rc = ms_error(MS_ERR_NOMEM, "DEM: out of memory for %zu contact pairs", npairs);
        else
            sim->cap_pairs = npairs;
    }
    if (!rc) {
        size_t nj = (size_t)c[C_NJUMPED];
        int bad = 0;
        const struct ms_dem_bead_array *tab;
        size_t ntab = ms_dem_bead_arrays(&tab);
        for (size_t k = 0; k < ntab && !bad; k++)
            if (tab[k].name)
                bad = get_array(g, tab[k].name, bead_mem_type(&tab[k]), n,
                                *ms_dem_bead_ptr(sim, &tab[k]));
        bad = bad || get_array(g, "jumped", H5T_NATIVE_INT32, nj, sim->jumped) ||
              get_array(g, "cell_head", H5T_NATIVE_INT32, ncell, sim->head) ||
              get_array(g, "cell_stamp", H5T_NATIVE_UINT32, ncell, sim->stamp) ||
              get_array(g, "pair_a", H5T_NATIVE_INT32, npairs, sim->pa) ||
              get_array(g, "pair_b", H5T_NATIVE_INT32, npairs, sim->pb) ||
              get_array(g, "pair_gen_a", H5T_NATIVE_UINT32, npairs, sim->ga) ||
              get_array(g, "pair_gen_b", H5T_NATIVE_UINT32, npairs, sim->gb) ||
              get_array(g, "gate_profile", H5T_NATIVE_DOUBLE, sim->nl, sim->gate_prof) ||
              get_array(g, "rng_state", H5T_NATIVE_UCHAR, gsl_rng_size(sim->rng),
                        gsl_rng_state(sim->rng));
        sim->n = n;
        sim->npairs = npairs;
        sim->njumped = nj;
        if (bad || indices_valid(sim, ncell) || ids_valid(sim))
            rc = ms_error(MS_ERR_INPUT, "--resume %s: %s (%s)", path, DAMAGED, name);
    }
    if (!rc) {
        sim->step = (unsigned long)c[C_STEP];
        sim->started = (int)c[C_STARTED];
        sim->inserting = (int)c[C_INSERTING];
        sim->rebuild = (int)c[C_REBUILD];
        sim->rebuilds = (unsigned long)c[C_REBUILDS];
        sim->fountain_moves = (size_t)c[C_FOUNTAIN];
        sim->gate_exits = (size_t)c[C_GATE_EXITS];
        sim->deferred = (size_t)c[C_DEFERRED];
        sim->deferred_moves = (size_t)c[C_DEFERRED_MOVES];
        sim->exits_off_layer = (size_t)c[C_OFF_LAYER];
        sim->ncontacts = (size_t)c[C_NCONTACTS];
        sim->bead_steps = c[C_BEAD_STEPS];
        sim->captured_skipped = c[C_SKIPPED];
        sim->sweeps = c[C_SWEEPS];
        sim->gate_substeps = c[C_GATE_SUBSTEPS];
        sim->euler_steps = c[C_EULER_STEPS];
        sim->surface_skipped = c[C_SURFACE_SKIPPED];
        sim->surface_misses = c[C_SURFACE_MISSES];
        sim->overlap_caps = c[C_CAPS];
        sim->epoch = (uint32_t)c[C_EPOCH];
        sim->t = r[R_T];
        atomic_store_explicit(&sim->pub_t, sim->t, memory_order_relaxed);
        sim->carry = r[R_CARRY];
        ms_dem_psd_tally(sim); /* after the beads are read back */
        sim->rmax = r[R_RMAX];
        sim->max_overlap = r[R_MAX_OVERLAP];
        sim->max_overlap_t = r[R_MAX_OVERLAP_T];
        sim->max_overlap_x = r[R_MAX_OVERLAP_X];
        sim->max_wall_overlap = r[R_MAX_WALL];
        sim->gate_ratio = r[R_GATE_RATIO];
        sim->gate_umax = r[R_GATE_UMAX];
        sim->s0 = r[R_S0];
        sim->gate_q = r[R_GATE_Q];
        for (int s = 0; s < MS_SIM_STAGES; s++)
            sim->stage_s[s] = r[R_STAGE0 + s];
    }
    H5Gclose(g);
    return rc;
}

int ms_sim_checkpoint_read(const char *path, ms_sim *const *sims, size_t n,
                           const struct ms_run_identity *id)
{
    int rc = vet(path, n, id, sims);
    if (rc)
        return rc;
    hid_t file = open_checked(path, n, id, &rc);
    if (file < 0)
        return rc;
    for (size_t k = 0; !rc && k < n; k++)
        rc = get_sim(file, k, sims[k], path);
    H5Fclose(file);
    return rc;
}
