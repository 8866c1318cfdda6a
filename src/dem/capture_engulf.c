/* moldseg — the `engulf` reading (docs/method.md "The readings of the
 * frozen layer"): the frozen surface is no wall; a bead moves with the
 * melt around it, the front embeds it as it passes, and it stays once
 * embedded to theta r. Nothing tears it out: the limit of the moment
 * balance for a front far more viscous than the flow can turn. */
#include "dem/sim_private.h"

const struct ms_capture_rule ms_capture_engulf = {
    .name = "engulf",
    .help = "the front embeds a bead as it passes (no wall); captured once e >= theta r, never "
            "torn out",
    .frozen_wall = 0,
    .captured = ms_dem_captured_at_theta, /* the depth reading's test, without its wall */
};
