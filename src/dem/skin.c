/* moldseg — the bead-skin interaction (docs/method.md "The readings of the
 * frozen layer"): what a capture rule is told about a bead at its frozen
 * surface, what follows from its answer (captured, or torn out and landed
 * back in the melt), and the skin as seen at the end (beads inside the
 * frozen layer and at its surface, against what the nominal content puts
 * there).
 *
 * Units SI. The frozen surface of a bead's side is at |z| = H/2 - s. */
#include "dem/sim_private.h"

#include "dem/tearout.h"
#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <math.h>
#include <string.h>

/* |z| (m) where the melt's own shear rate and viscosity at a frozen
 * surface |z| = zs are read: the middle of the last layer interval of the
 * export wholly on the melt side. The interval that straddles the surface
 * mixes the frozen layer's u = 0 into the slope (measured 2.5-4.5 times
 * below the melt's own one layer in, 20 cm3/s at x = 20 mm). Where no
 * whole interval lies between the mid-plane and the surface, 1 nm inside
 * the surface (below any layer spacing). */
static double melt_side_z(const ms_sim *sim, double zs)
{
    const double *zeta = sim->zeta;
    size_t nl = sim->nl;
    double ze = 2.0 * zs / sim->plan.thickness_m;
    /* the largest node at or below the surface */
    size_t lo = ms_dem_layer_interval(zeta, nl, ze);
    if (zeta[lo + 1] <= ze)
        lo++;
    if (lo == 0 || !(zeta[lo] <= ze) || zeta[lo - 1] < 0.0)
        return zs - 1e-9;
    return 0.25 * (zeta[lo - 1] + zeta[lo]) * sim->plan.thickness_m;
}

/* The scene's viscosity law. */
static struct ms_cross_wlf scene_law(const struct ms_scene *sc)
{
    return (struct ms_cross_wlf){.n = sc->wlf_n, .tau_star_Pa = sc->wlf_tau_star_Pa,
                                 .D1_Pa_s = sc->wlf_D1_Pa_s, .D2_K = sc->wlf_D2_K,
                                 .D3_K_Pa = sc->wlf_D3_K_Pa, .A1 = sc->wlf_A1,
                                 .A2_K = sc->wlf_A2_K};
}

double ms_dem_front_viscosity_Pa_s(const struct ms_scene *sc)
{
    struct ms_cross_wlf law = scene_law(sc);
    return ms_dem_tearout_cross_wlf_Pa_s(&law, sc->noflow_temperature_C + 273.15, 0.0, 0.0);
}

/* The melt's viscosity on the flowing side of the surface (Pa s): the
 * export's where it has one, else the scene's law at the export's
 * temperature there (the melt temperature where it has none) and the
 * melt's shear rate gw. */
static int melt_viscosity(const ms_sim *sim, double x, double zm, double gw, double *eta)
{
    int rc;
    if (ms_fields_has(sim->fields, MS_Q_VISCOSITY))
        return ms_fields_slice_quantity(sim->slice, MS_Q_VISCOSITY, x, zm, eta);
    double T = sim->scene->melt_temperature_C + 273.15;
    if (ms_fields_has(sim->fields, MS_Q_TEMPERATURE) &&
        (rc = ms_fields_slice_quantity(sim->slice, MS_Q_TEMPERATURE, x, zm, &T)))
        return rc;
    struct ms_cross_wlf law = scene_law(sim->scene);
    *eta = ms_dem_tearout_cross_wlf_Pa_s(&law, T, 0.0, gw);
    return MS_OK;
}

int ms_dem_skin_test(ms_sim *sim, size_t i, double s_old, int final)
{
    const struct ms_plan *p = &sim->plan;
    double H = p->thickness_m, r = sim->rad[i], s = sim->s[i];
    double e = ms_embedding_depth_m(sim->z[i], r, H, s);
    /* the frozen surface motion this bead has seen over the last step
     * (none right after a jump or insertion) */
    double ds = isnan(s_old) ? 0.0 : s - s_old;
    double gw = NAN, eta = NAN;
    int rc;
    if (e > 0.0) {
        double zs = ms_frozen_surface_m(H, s);
        double zm = copysign(melt_side_z(sim, zs), sim->z[i]);
        if ((rc = ms_fields_slice_shear_rate(sim->slice, sim->x[i], zm, &gw)))
            return rc;
        if (sim->capture->viscosities)
            rc = melt_viscosity(sim, sim->x[i], zm, gw, &eta);
        else if (ms_fields_has(sim->fields, MS_Q_VISCOSITY))
            rc = ms_fields_slice_quantity(sim->slice, MS_Q_VISCOSITY, sim->x[i], zm, &eta);
        if (rc)
            return rc;
    }
    double dx = 0.0, height = NAN, roll_time = 0.0;
    struct ms_capture_input in = {
        .embed_m = e,
        .radius_m = r,
        .frozen_m = s,
        .frozen_speed_m_s = ds / p->time_step_s,
        .shear_rate_1_s = gw,
        .viscosity_Pa_s = eta,
        .front_viscosity_Pa_s = sim->front_viscosity,
        .theta = ms_theta_of_shear(sim->scene->theta, gw, sim->scene->theta_shear_rate_1_s),
        .dt_s = p->time_step_s,
        .held_m = &sim->held[i],
        .landing_dx_m = &dx,
        .landing_height_m = &height,
        .roll_time_s = &roll_time,
    };
    int outcome = sim->capture->captured(sim->capture_state, &in);
    switch (outcome) {
    case MS_CAPTURE_HELD:
        sim->state[i] = MS_P_FROZEN;
        sim->tcap[i] = sim->t;
        sim->vx[i] = sim->vy[i] = sim->vz[i] = 0.0;
        break;
    case MS_CAPTURE_TORN:
    case MS_CAPTURE_ROLLED: {
        if (final)
            break;
        /* turned about the downstream rim towards the melt: the move is the
         * bead's own (no other bead is written); the pair list sees it as
         * any move (a rebuild past half the skin) */
        double zc = ms_frozen_surface_m(H, s) - (isfinite(height) ? fmin(height, r) : r);
        sim->z[i] = copysign(fmax(0.0, zc), sim->z[i]);
        /* the roll about the rim is the bead's whole motion along the flow
         * while it touches (the flow's moment is that on a bead at rest,
         * docs/tearout.md): the melt's advection at its centre over that
         * time, which the moves give it, is taken off. The shear rate is
         * a magnitude: the roll goes the melt's way. Not upstream past a
         * radius off the gate's shoulder. */
        double moved = copysign(dx, sim->ux[i]) - sim->ux[i] * roll_time;
        double x = fmax(sim->x[i] + moved, fmin(sim->x[i], r));
        sim->x[i] = fmin(x, p->length_m - ms_dem_margin(sim, i));
        sim->tears[i] += outcome == MS_CAPTURE_TORN;
        break;
    }
    default:
        break;
    }
    return MS_OK;
}

/* Points along the filled flow path at which the expected counts are
 * summed (midpoint rule): far finer than any export's stations. */
#define SKIN_X_POINTS 2000

int ms_sim_skin(const ms_sim *sim, struct ms_sim_skin *out)
{
    const struct ms_plan *p = &sim->plan;
    double H = p->thickness_m, t = sim->t;
    memset(out, 0, sizeof *out);
    ms_fields_accel *acc = ms_fields_accel_create();
    if (!acc)
        return ms_error(MS_ERR_NOMEM, "DEM: out of memory");
    int rc = MS_OK;
    for (size_t i = 0; i < sim->n && !rc; i++) {
        out->tears += sim->tears[i];
        if (sim->state[i] == MS_P_GATE || sim->x[i] < 0.0)
            continue;
        double f = 0.0, r = sim->rad[i];
        if ((rc = ms_fields_frozen(sim->fields, acc, t, sim->x[i], &f)))
            break;
        double surface = ms_frozen_surface_m(H, ms_frozen_thickness_m(f, H));
        double z = fabs(sim->z[i]);
        if (z > surface)
            out->inside++;
        else if (fabs(z + r - surface) <= MS_SKIN_SURFACE_BAND * r)
            out->at_surface++;
    }
    /* the nominal centres per volume, over the filled length */
    double n0 = p->volume_fraction / p->mean_particle_volume_m3, r = p->radius_m;
    double xf = fmin(ms_fields_front_x(sim->fields, t), p->length_m), dx = xf / SKIN_X_POINTS;
    double band = MS_SKIN_SURFACE_BAND * r, reach = 0.5 * H - r; /* |z| a centre reaches */
    for (size_t k = 0; k < SKIN_X_POINTS && !rc && xf > 0.0; k++) {
        double f = 0.0;
        if ((rc = ms_fields_frozen(sim->fields, acc, t, (k + 0.5) * dx, &f)))
            break;
        double surface = ms_frozen_surface_m(H, ms_frozen_thickness_m(f, H));
        double in = fmax(0.0, reach - surface);
        double lo = fmax(0.0, surface - r - band), hi = fmin(reach, surface - r + band);
        /* both sides of the mid-plane, the strip's width */
        out->expected_inside += n0 * 2.0 * in * p->strip_width_m * dx;
        out->expected_at_surface += n0 * 2.0 * fmax(0.0, hi - lo) * p->strip_width_m * dx;
    }
    ms_fields_accel_free(acc);
    return rc;
}
