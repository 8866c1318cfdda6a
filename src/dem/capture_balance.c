/* moldseg — the `balance` reading, the default (docs/method.md "The
 * readings of the frozen layer", docs/tearout.md): the frozen surface is
 * no wall; a bead moves with the melt around it and the front embeds it
 * as it passes; whether it stays is the moment balance about the
 * downstream rim of its contact disc (src/dem/tearout.c): the front's
 * advance ds/dt against the speed v_out(e) at which the flow's moment,
 * resisted by the viscous front around the embedded cap and the melt
 * around the rest, rolls it out. Captured when the front outruns the roll
 * at every depth up to theta r; else the roll returns it to the surface,
 * where it rides at the depth e_1 at which the two are equal. */
#include "dem/sim_private.h"

#include "dem/tearout.h"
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

static int balance_captured(void *state, const struct ms_capture_input *in)
{
    const struct balance_state *st = state;
    if (!(in->embed_m > 0.0) || !(in->frozen_m > 0.0))
        return MS_CAPTURE_FREE;
    struct ms_tearout_input ti = {
        .radius_m = in->radius_m,
        .embed_m = in->embed_m,
        .theta = in->theta,
        .front_speed_m_s = fmax(0.0, isfinite(in->frozen_speed_m_s) ? in->frozen_speed_m_s : 0.0),
        .shear_rate_1_s = isfinite(in->shear_rate_1_s) ? in->shear_rate_1_s : 0.0,
        .melt_viscosity_Pa_s = in->viscosity_Pa_s,
        .front_viscosity_Pa_s = in->front_viscosity_Pa_s,
        .hold_c = st->hold_c,
        .melt_c = st->melt_c,
    };
    struct ms_tearout_result r;
    if (ms_dem_tearout_decide(&ti, &r))
        return MS_CAPTURE_FREE; /* (inputs checked where they come from: not reached) */
    if (r.captured)
        return MS_CAPTURE_HELD;
    /* a bead above its riding depth rolls back to it; one below it sinks
     * to it with the front, moving with the melt (no jump) */
    if (!(in->embed_m > r.ride_embed_m))
        return MS_CAPTURE_FREE;
    *in->landing_dx_m = r.landing_dx_m;
    *in->landing_height_m = r.landing_height_m;
    return MS_CAPTURE_TORN;
}

const struct ms_capture_rule ms_capture_balance = {
    .name = "balance",
    .help = "the front embeds a bead as it passes (no wall); captured when the front outruns the "
            "flow's roll about the downstream rim up to theta r, else rolled back to the surface "
            "(moment balance, docs/tearout.md)",
    .create = balance_create,
    .free = balance_free,
    .frozen_wall = 0,
    .captured = balance_captured,
};
