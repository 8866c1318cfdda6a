/* moldseg — the table of per-bead arrays (sim_private.h,
 * MS_DEM_BEAD_ARRAYS): growth, free and the checkpoint's list go through
 * it, so that a new per-bead quantity is one line of that list. */
#include "dem/sim_private.h"

#include "moldseg/error.h"

#include <stddef.h>
#include <stdlib.h>
#include <string.h>

/* The element type of a field, for the checkpoint's datasets. */
#define BEAD_TYPE(T) \
    _Generic((T *)0, double *: MS_DEM_F64, unsigned char *: MS_DEM_U8, \
             uint32_t *: MS_DEM_U32, int32_t *: MS_DEM_I32, default: MS_DEM_OTHER)

#define BEAD_ENTRY(T, field, saved, units_) \
    {.name = saved, .units = units_, .offset = offsetof(struct ms_sim, field), \
     .size = sizeof(T), .type = BEAD_TYPE(T)},

static const struct ms_dem_bead_array table[] = {
    MS_DEM_BEAD_ARRAYS(BEAD_ENTRY)
    /* the blocks' lists of the beads a sweep moved (stokes; workspace) */
    {.offset = offsetof(struct ms_sim, blk[0].pushed), .size = sizeof(int32_t),
     .type = MS_DEM_I32},
    {.offset = offsetof(struct ms_sim, blk[1].pushed), .size = sizeof(int32_t),
     .type = MS_DEM_I32},
};
_Static_assert(MS_DEM_BLOCKS == 2, "one pushed list a block in the table");

size_t ms_dem_bead_arrays(const struct ms_dem_bead_array **all)
{
    *all = table;
    return sizeof table / sizeof table[0];
}

int ms_dem_grow(ms_sim *sim, size_t need)
{
    if (need <= sim->cap)
        return MS_OK;
    size_t cap = sim->cap ? sim->cap : 1024;
    while (cap < need)
        cap *= 2;
    int ok = 1;
    for (size_t k = 0; k < sizeof table / sizeof table[0]; k++) {
        void **a = ms_dem_bead_ptr(sim, &table[k]);
        void *q = realloc(*a, cap * table[k].size);
        if (q)
            *a = q;
        else
            ok = 0; /* keep the old one: the simulation stays consistent */
    }
    if (!ok)
        return ms_error(MS_ERR_NOMEM, "DEM: out of memory for %zu particles", cap);
    sim->cap = cap;
    return MS_OK;
}

void ms_dem_beads_free(ms_sim *sim)
{
    for (size_t k = 0; k < sizeof table / sizeof table[0]; k++) {
        void **a = ms_dem_bead_ptr(sim, &table[k]);
        free(*a);
        *a = NULL;
    }
}

/* The permutation of one array (job.a, elements of job.sz bytes) on the
 * run's threads, each a share of the new indices: the gather into the
 * scratch (permute_gather), then the copy back (permute_back), so that
 * no share writes what the other's gather may still read. */
struct permute_job {
    ms_sim *sim;
    char *a;
    size_t sz;
};

static void permute_gather(void *ctx, unsigned t, unsigned n)
{
    const struct permute_job *job = ctx;
    ms_sim *sim = job->sim;
    size_t lo, hi, sz = job->sz;
    if (!ms_dem_share_of_two(sim->n, t, n, &lo, &hi))
        return;
    const int32_t *order = sim->sorted;
    const char *a = job->a;
    char *buf = (char *)sim->scratch;
    switch (sz) { /* the gather with the element size known */
    case 8:
        for (size_t i = lo; i < hi; i++)
            memcpy(buf + 8 * i, a + 8 * (size_t)order[i], 8);
        break;
    case 4:
        for (size_t i = lo; i < hi; i++)
            memcpy(buf + 4 * i, a + 4 * (size_t)order[i], 4);
        break;
    default:
        for (size_t i = lo; i < hi; i++)
            memcpy(buf + sz * i, a + sz * (size_t)order[i], sz);
        break;
    }
}

static void permute_back(void *ctx, unsigned t, unsigned n)
{
    const struct permute_job *job = ctx;
    ms_sim *sim = job->sim;
    size_t lo, hi, sz = job->sz;
    if (ms_dem_share_of_two(sim->n, t, n, &lo, &hi) && hi > lo)
        memcpy(job->a + sz * lo, (char *)sim->scratch + sz * lo, sz * (hi - lo));
}

/* at[id[i]] = i for a share of the beads. */
static void permute_numbers(void *ctx, unsigned t, unsigned n)
{
    const struct permute_job *job = ctx;
    ms_sim *sim = job->sim;
    size_t lo, hi;
    if (ms_dem_share_of_two(sim->n, t, n, &lo, &hi))
        for (size_t i = lo; i < hi; i++)
            sim->at[sim->id[i]] = (uint32_t)i;
}

void ms_dem_beads_permute(ms_sim *sim)
{
    struct permute_job job = {.sim = sim};
    for (size_t k = 0; k < sizeof table / sizeof table[0]; k++) {
        if (!table[k].name && table[k].offset != offsetof(struct ms_sim, zwall))
            continue;
        job.a = *ms_dem_bead_ptr(sim, &table[k]);
        job.sz = table[k].size; /* at most 8: scratch holds 8 bytes a bead (test bead_table) */
        ms_dem_split_run(sim, permute_gather, &job);
        ms_dem_split_run(sim, permute_back, &job);
    }
    /* rank[i]: the new index of the bead at old index i */
    for (size_t k = 0; k < sim->njumped; k++)
        sim->jumped[k] = (int32_t)sim->rank[sim->jumped[k]];
    if (sim->bad_a >= 0) {
        sim->bad_a = (int32_t)sim->rank[sim->bad_a];
        sim->bad_b = (int32_t)sim->rank[sim->bad_b];
    }
    ms_dem_split_run(sim, permute_numbers, &job);
}
