/* moldseg — the `balance` reading, the default (docs/method.md "The
 * readings of the frozen layer", docs/tearout.md): the frozen surface is
 * no wall; a free bead moves with the melt around it and the front embeds
 * it as it passes. The flow's moment about the downstream rim of its
 * contact disc (that on a bead at rest), resisted by the viscous front
 * around the embedded cap and the melt around the rest, turns it about the
 * rim at Omega = M / R and lifts it back out at v_out(e) = a Omega
 * (src/dem/tearout.c), so that while it touches its embedding obeys
 *
 *   de/dt = ds/dt - v_out(e):
 *
 * the front's advance is in the bead's own frozen thickness (the field),
 * the roll is this rule's, over the time the bead touched in the last step
 * in one implicit step (ms_dem_tearout_roll_end_m: the roll settles far
 * faster than a step); the turn about the rim is the bead's whole motion
 * while it touches, its centre moved Omega (r - y) tau along the flow
 * (skin.c takes the melt's advection over that time off). Where the front
 * outruns the roll at every depth the bead sinks to theta r and is
 * captured; else it rides at the surface, at the depth e_1 where the two
 * rates are equal; the crossings ms_dem_tearout_decide finds are where
 * this settles. */
#include "dem/sim_private.h"

#include "dem/tearout.h"
#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <math.h>
#include <stdlib.h>

struct balance_state {
    double hold_c, melt_c;           /* the resistances over their anchor */
};

static int balance_create(const struct ms_plan *plan, const struct ms_scene *scene, void **state)
{
    (void)plan;
    struct balance_state *st = malloc(sizeof *st);
    if (!st)
        return ms_error(MS_ERR_NOMEM, "DEM: out of memory");
    st->hold_c = scene->tearout_hold_c;
    st->melt_c = scene->tearout_melt_c;
    *state = st;
    return MS_OK;
}

static void balance_free(void *state) { free(state); }

/* held_m: 1 while the bead is rolled out from deeper than the surface
 * band (MS_SKIN_SURFACE_BAND r), 0 otherwise: a tear-out is counted once
 * when the roll starts to lift it from there. */
static int balance_captured(void *state, const struct ms_capture_input *in)
{
    const struct balance_state *st = state;
    double r = in->radius_m, e = in->embed_m;
    if (!(e > 0.0) || !(in->frozen_m > 0.0)) {
        *in->held_m = 0.0;
        return MS_CAPTURE_FREE;
    }
    if (e >= in->theta * r)
        return MS_CAPTURE_HELD;
    struct ms_tearout_input ti = {
        .radius_m = r,
        .embed_m = e,
        .theta = in->theta,
        .front_speed_m_s = fmax(0.0, isfinite(in->frozen_speed_m_s) ? in->frozen_speed_m_s : 0.0),
        /* |du/dz| on the melt side: the melt moves in +x during the fill,
         * so the roll turns downstream in +x */
        .shear_rate_1_s = isfinite(in->shear_rate_1_s) ? in->shear_rate_1_s : 0.0,
        .melt_viscosity_Pa_s = in->viscosity_Pa_s,
        .front_viscosity_Pa_s = in->front_viscosity_Pa_s,
        .hold_c = st->hold_c,
        .melt_c = st->melt_c,
    };
    double s = ti.front_speed_m_s, tau = in->dt_s;
    if (s * tau > e)
        tau = e / s; /* the front reached it within the step */
    *in->roll_time_s = tau;
    double v = ms_dem_tearout_rollout_speed_m_s(&ti, e);
    if (!(v > 0.0)) {
        /* nothing turns it (a front held rigid, no shear): it stays where
         * the front holds it, as a bead that rolls ever so slowly does */
        *in->landing_dx_m = 0.0;
        *in->landing_height_m = r - e;
        return MS_CAPTURE_ROLLED;
    }
    int deep = e > MS_SKIN_SURFACE_BAND * r;
    int torn = deep && v > ti.front_speed_m_s && *in->held_m == 0.0;
    if (!deep)
        *in->held_m = 0.0;
    else if (torn)
        *in->held_m = 1.0;
    /* the roll over the time the bead touched in the last step (all of it,
     * or since the front reached it), in one implicit step: where it ends,
     * and its turn about the rim, the centre's height over the surface
     * r - y and its x moved by Omega(y) (r - y) tau, the rim's lever
     * (rolling) */
    double y = ms_dem_tearout_roll_end_m(&ti, tau);
    double omega = ms_dem_tearout_flow_moment_N_m(ti.melt_viscosity_Pa_s, ti.shear_rate_1_s, r,
                                                  y) /
                   ms_dem_tearout_hold_N_m_s(&ti, y); /* 1/s, signed as the flow */
    *in->landing_dx_m = omega * (r - y) * tau;
    *in->landing_height_m = r - y;
    return torn ? MS_CAPTURE_TORN : MS_CAPTURE_ROLLED;
}

const struct ms_capture_rule ms_capture_balance = {
    .name = "balance",
    .help = "the front embeds a bead as it passes (no wall); the flow's moment about the "
            "downstream rim rolls it back at v_out(e) (de/dt = ds/dt - v_out); captured at "
            "theta r (moment balance, docs/tearout.md)",
    .create = balance_create,
    .free = balance_free,
    .frozen_wall = 0,
    .viscosities = 1,
    .captured = balance_captured,
};
