/* moldseg — the method's capture rule (docs/method.md): a bead embedded
 * in the frozen layer deeper than theta r is captured. */
#include "dem/sim_private.h"

/* The method's capture: embedded in a frozen layer deeper than theta r. */
static int depth_captured(void *state, const struct ms_capture_input *in)
{
    (void)state;
    return in->frozen_m > 0.0 && in->embed_m >= in->theta * in->radius_m;
}

const struct ms_capture_rule ms_capture_depth = {
    .name = "depth",
    .help = "embedded deeper than theta r in the frozen layer (e >= theta r)",
    .captured = depth_captured,
};
