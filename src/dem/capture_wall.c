/* moldseg — the `wall` reading: the frozen surface a moving wall, and
 * capture as a race of rates (docs/method.md "The readings of the frozen
 * layer"). Kept for comparison; not the default.
 *
 * A bead touching the frozen surface (e > 0) is embedded further as the
 * front advances past it, by the frozen-surface motion ds that the bead
 * sees over a step, and is rolled back out by the flow at c gamma_w r
 * (gamma_w the shear rate at the frozen surface, c of order one from the
 * moment balance on a partly embedded sphere, [numerics] rollout_c). The
 * bead's embedding h obeys dh/dt = ds/dt - c gamma_w r while it touches,
 * h >= 0; it is captured when h reaches theta r, and h is forgotten once it
 * no longer touches (torn out). Behind the front s ~ sqrt(t - t_fill), so
 * ds/dt is large at first and falls: small beads laid on the wall by the
 * fountain are caught in the skin, large ones roll out first.
 */
#include "dem/sim_private.h"

#include "moldseg/error.h"

#include <math.h>
#include <stdlib.h>

struct rate_state {
    double c;                        /* roll-out speed / (gamma_w r) */
};

static int rate_create(const struct ms_plan *plan, const struct ms_scene *scene, void **state)
{
    (void)plan;
    struct rate_state *st = malloc(sizeof *st);
    if (!st)
        return ms_error(MS_ERR_NOMEM, "DEM: out of memory");
    st->c = scene->rollout_c;
    *state = st;
    return MS_OK;
}

static void rate_free(void *state) { free(state); }

static int rate_captured(void *state, const struct ms_capture_input *in)
{
    const struct rate_state *st = state;
    if (!(in->embed_m > 0.0) || !(in->frozen_m > 0.0)) {
        *in->held_m = 0.0; /* free, or torn out: the race starts again */
        return 0;
    }
    double ds = isfinite(in->frozen_speed_m_s) ? in->frozen_speed_m_s * in->dt_s : 0.0;
    double roll = st->c * (isfinite(in->shear_rate_1_s) ? in->shear_rate_1_s : 0.0) *
                  in->radius_m * in->dt_s;
    *in->held_m = fmax(0.0, *in->held_m + ds - roll);
    return *in->held_m >= in->theta * in->radius_m ? MS_CAPTURE_HELD : MS_CAPTURE_FREE;
}

const struct ms_capture_rule ms_capture_wall = {
    .name = "wall",
    .help = "the frozen surface a moving wall; race of rates: the front embeds a touching bead "
            "at ds/dt, the flow rolls it out at c gamma_w r; captured at theta r",
    .frozen_wall = 1,
    .create = rate_create,
    .free = rate_free,
    .captured = rate_captured,
};
