/* moldseg — the DEM module's own state and the functions its files share
 * (private to src/dem). */
#ifndef MOLDSEG_DEM_SIM_PRIVATE_H
#define MOLDSEG_DEM_SIM_PRIVATE_H

#include "moldseg/dem.h"

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include <gsl/gsl_rng.h>

/* Verlet skin as a fraction of d (our choice): beads move at most
 * 0.015 d per step under Eq. (2) at v_c, so the list lasts ~10 steps or
 * more; a larger skin only adds pairs. */
#define SKIN_FRACTION 0.3

struct ms_sim {
    const struct ms_scene *scene;     /* borrowed */
    const ms_fields *fields;          /* borrowed */
    struct ms_plan plan;
    const struct ms_scheme *scheme;
    const struct ms_capture_rule *capture;
    gsl_rng *rng;                     /* the run's only random stream, seeded from the scene */
    ms_fields_accel *acc, *acc_gate, *acc_front;

    double t;                         /* s */
    unsigned long step;
    int started, inserting;
    double carry;                     /* fractional beads owed to the gate */

    /* geometry and contact constants, SI */
    double L, H, Hg, Lg, ws, r, d, k, m;
    double margin;                    /* closest a bead centre comes to a wall: r, 0 for tracers */
    int has_w, tracer, contacts, freezing;

    /* particles, struct of arrays [cap] */
    size_t n, cap;
    double *x, *y, *z, *vx, *vy, *vz, *fx, *fy, *fz;
    double *ux, *uz;                  /* fluid velocity sampled this step */
    double *s;                        /* frozen thickness at the bead this step */
    unsigned char *state;
    unsigned char *moved;             /* teleported this step (gate exit, fountain) */
    int32_t *next;                    /* cell list chain */
    uint32_t *cell;                   /* cell of the reference position */
    double *x0, *y0, *z0;             /* reference positions of the pair list */
    uint32_t *gen;                    /* bumped when a bead teleports: its old pairs die */

    /* cell list of the reference positions, cells >= d + skin; epoch
     * stamps instead of clearing */
    size_t ncx, ncy, ncz;
    double csx, csy, csz;
    int32_t *head;
    uint32_t *stamp;
    uint32_t epoch;

    /* Verlet pair list: every pair closer than d + skin at its reference
     * positions; rebuilt when a bead has moved skin/2 */
    double skin;
    size_t npairs, cap_pairs;
    int32_t *pa, *pb;
    uint32_t *ga, *gb;
    int rebuild;
    unsigned long rebuilds;

    /* gate state of this step */
    size_t nl;
    const double *zeta;               /* owned by the field cache */
    double *gate_prof;                /* cavity inlet profile u(zeta) [nl] */
    double *front_prof;               /* profile at the front [nl] */
    double gate_ratio;                /* h0 / (Hg/2) */
    double gate_umax;                 /* largest gate velocity, m/s */
    double s0;                        /* frozen thickness at the inlet, m */
    double gate_q;                    /* flow per unit width, m^2/s */

    size_t fountain_moves, gate_exits, deferred, ncontacts;
};

/* Resize array `ptr` to n elements; on failure keep it and clear `ok`. */
#define MS_DEM_RESIZE(ptr, n, ok) \
    do { \
        void *q_ = realloc((ptr), (n) * sizeof *(ptr)); \
        if (q_) \
            (ptr) = q_; \
        else \
            (ok) = 0; \
    } while (0)

/* Cell list and Verlet pair list (neighbours.c). */
size_t ms_dem_cell_axis(double v, double lo, double cs, size_t n);
void ms_dem_cell_insert(ms_sim *sim, size_t i);
void ms_dem_set_reference(ms_sim *sim, size_t i);
double ms_dem_wrap_dy(double dy, double ws);
int ms_dem_overlaps(const ms_sim *sim, double x, double y, double z);
int ms_dem_pairs_add_around(ms_sim *sim, size_t i);
int ms_dem_pairs_rebuild(ms_sim *sim);
int ms_dem_pairs_refresh_moved(ms_sim *sim);
/* Bead-bead forces of the valid pairs into fx, fy, fz. */
void ms_dem_contacts_pairs(ms_sim *sim);

#endif /* MOLDSEG_DEM_SIM_PRIVATE_H */
