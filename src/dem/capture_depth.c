/* moldseg — the method's reading (docs/method.md): the frozen surface a
 * wall for the free beads, a bead embedded deeper than theta r (the
 * frozen layer growing in jumps at held frames) captured. */
#include "dem/sim_private.h"

/* The method's capture: embedded in a frozen layer deeper than theta r. */
static int depth_captured(void *state, const struct ms_capture_input *in)
{
    (void)state;
    return in->frozen_m > 0.0 && in->embed_m >= in->theta * in->radius_m ? MS_CAPTURE_HELD
                                                                        : MS_CAPTURE_FREE;
}

const struct ms_capture_rule ms_capture_depth = {
    .name = "depth",
    .help = "embedded deeper than theta r in the frozen layer (e >= theta r)",
    .frozen_wall = 1, /* the method's springs push a bead off the frozen surface */
    .captured = depth_captured,
};
