/* moldseg — the method's reading (docs/method.md): the frozen surface a
 * wall for the free beads, a bead embedded deeper than theta r (the
 * frozen layer growing in jumps at held frames) captured. */
#include "dem/sim_private.h"

/* (sim_private.h) embedded in a frozen layer to theta r. */
int ms_dem_captured_at_theta(void *state, const struct ms_capture_input *in)
{
    (void)state;
    return in->frozen_m > 0.0 && in->embed_m >= in->theta * in->radius_m ? MS_CAPTURE_HELD
                                                                        : MS_CAPTURE_FREE;
}

const struct ms_capture_rule ms_capture_depth = {
    .name = "depth",
    .help = "the frozen surface a moving wall; captured when embedded to theta r (e >= theta r; "
            "with interpolation = hold, the layer's jumps at the frames)",
    .frozen_wall = 1, /* the method's springs push a bead off the frozen surface */
    .captured = ms_dem_captured_at_theta,
};
