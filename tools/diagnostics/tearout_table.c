/* tearout_table — the tear-out balance (src/dem/tearout.c) at the fixture
 * conditions, as the Markdown table of docs/tearout.md. A diagnostic, not
 * part of libmoldseg.
 *
 * Beads 75 / 125 / 250 um; melt-side shear rates 64 and 190 1/s (issue 24:
 * the layer interval straddling the frozen surface and one layer into the
 * melt, x = 20 mm, 20 cm3/s); front speeds 0.1 / 0.43 / 0.9 mm/s (the
 * plaques' range); melt and front viscosities the fixtures' Cross-WLF eta0
 * at 230 C and at the no-flow temperature 130 C; theta = 1, C_h = C_m = 1.
 * "on arrival": a bead the front has just reached (e -> 0+) is captured
 * when e_c = 0, else it rides at e_1; "at e = r/2": one already half a
 * radius deep (a frame's jump, a fountain deposit).
 * Usage: tearout_table (no arguments).
 */
#include "dem/tearout.h"

#include "moldseg/constants.h"

#include <math.h>
#include <stdio.h>

int main(void)
{
    const double diam_um[] = {75.0, 125.0, 250.0};
    const double shear[] = {64.0, 190.0};
    const double speed_mm_s[] = {0.1, 0.43, 0.9};
    const struct ms_cross_wlf *law = &ms_dem_tearout_fixture_wlf;
    double mu = ms_dem_tearout_cross_wlf_Pa_s(law, MS_FIXTURE_MELT_TEMPERATURE_K, 0.0, 0.0);
    double mu_f = ms_dem_tearout_cross_wlf_Pa_s(law, MS_FIXTURE_NOFLOW_TEMPERATURE_K, 0.0, 0.0);
    printf("melt %.4g Pa s (eta0 at 230 C), front %.4g Pa s (eta0 at 130 C), mu_f / mu = %.4g\n\n",
           mu, mu_f, mu_f / mu);
    printf("| d (um) | G (1/s) | ds/dt (mm/s) | peak v_out (mm/s) | e_c / r | e_1 / r | "
           "t_out(r/2) (s) | t_emb(r/2) (s) | on arrival | at e = r/2 | landing dx (um) |\n");
    printf("|---:|---:|---:|---:|---:|---:|---:|---:|---|---|---:|\n");
    for (size_t i = 0; i < sizeof diam_um / sizeof diam_um[0]; i++)
        for (size_t j = 0; j < sizeof shear / sizeof shear[0]; j++)
            for (size_t k = 0; k < sizeof speed_mm_s / sizeof speed_mm_s[0]; k++) {
                double r = 0.5e-6 * diam_um[i];
                struct ms_tearout_input in = {
                    .radius_m = r,
                    .embed_m = 0.5 * r,
                    .theta = MS_DEFAULT_THETA,
                    .front_speed_m_s = 1e-3 * speed_mm_s[k],
                    .shear_rate_1_s = shear[j],
                    .melt_viscosity_Pa_s = mu,
                    .front_viscosity_Pa_s = mu_f,
                    .hold_c = MS_DEFAULT_TEAROUT_HOLD_C,
                    .melt_c = MS_DEFAULT_TEAROUT_MELT_C,
                };
                struct ms_tearout_result o;
                if (ms_dem_tearout_decide(&in, &o) != 0) {
                    fprintf(stderr, "tearout_table: inputs refused\n");
                    return 1;
                }
                char ride[32];
                if (isnan(o.ride_embed_m))
                    snprintf(ride, sizeof ride, "-");
                else
                    snprintf(ride, sizeof ride, "%.2g", o.ride_embed_m / r);
                printf("| %.0f | %.0f | %.2f | %.3g | %.3f | %s | %.3g | %.3g | %s | %s | %.3g |\n",
                       diam_um[i], shear[j], speed_mm_s[k], 1e3 * o.peak_rollout_speed_m_s,
                       o.critical_embed_m / r, ride, o.t_out_s, o.t_emb_s,
                       o.critical_embed_m == 0.0 ? "captured" : "rides",
                       o.captured ? "captured" : "torn out", 1e6 * o.landing_dx_m);
            }
    return 0;
}
