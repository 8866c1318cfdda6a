/* moldseg — the (x, zeta) content map of a run's end on the export's own
 * stations and layers (include/moldseg/report.h; written by src/vis). */
#include "moldseg/report.h"

#include "moldseg/error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void ms_report_content_map_clear(struct ms_content_map *m)
{
    if (!m)
        return;
    free(m->x_m);
    free(m->zeta);
    free(m->wt_percent);
    free(m->glass_volume_m3);
    free(m->volume_m3);
    free(m->particles);
    memset(m, 0, sizeof *m);
}

/* Cell edges of n centres c: half-way between neighbours, lo and hi at the
 * ends, every edge clipped to [lo, hi] (a centre outside gives a cell of
 * no width). */
static void cell_edges(const double *c, size_t n, double lo, double hi, double *e)
{
    e[0] = lo;
    e[n] = hi;
    for (size_t i = 1; i < n; i++)
        e[i] = fmin(hi, fmax(lo, 0.5 * (c[i - 1] + c[i])));
}

/* The cell of v among n cells of edges e (the nearest end cell outside). */
static size_t cell_of(const double *e, size_t n, double v)
{
    size_t a = 0, b = n; /* e[a] <= v < e[b], in cell terms: the cell in [a, b) */
    while (b - a > 1) {
        size_t m = a + (b - a) / 2;
        if (v >= e[m])
            a = m;
        else
            b = m;
    }
    return a;
}

int ms_report_content_map(const ms_sim *const *sims, size_t n, const ms_fields *f,
                          struct ms_content_map *m)
{
    memset(m, 0, sizeof *m);
    if (n == 0)
        return ms_error(MS_ERR_INPUT, "content map: no simulation");
    size_t nx = ms_fields_n_stations(f), nl = ms_fields_n_layers(f), nc = nx * nl;
    const double *zeta = ms_fields_layers(f);
    double *ex = malloc((nx + 1) * sizeof *ex), *ez = malloc((nl + 1) * sizeof *ez);
    m->x_m = malloc(nx * sizeof *m->x_m);
    m->zeta = malloc(nl * sizeof *m->zeta);
    m->wt_percent = malloc(nc * sizeof *m->wt_percent);
    m->glass_volume_m3 = calloc(nc, sizeof *m->glass_volume_m3);
    m->volume_m3 = calloc(nc, sizeof *m->volume_m3);
    m->particles = calloc(nc, sizeof *m->particles);
    if (!ex || !ez || !m->x_m || !m->zeta || !m->wt_percent || !m->glass_volume_m3 ||
        !m->volume_m3 || !m->particles) {
        free(ex);
        free(ez);
        ms_report_content_map_clear(m);
        return ms_error(MS_ERR_NOMEM, "content map: out of memory");
    }
    m->nx = nx;
    m->nl = nl;
    for (size_t i = 0; i < nx; i++)
        m->x_m[i] = ms_fields_station_x_m(f, i);
    memcpy(m->zeta, zeta, nl * sizeof *zeta);
    const struct ms_plan *p = ms_sim_plan(sims[0]);
    cell_edges(m->x_m, nx, 0.0, p->length_m, ex);
    cell_edges(m->zeta, nl, -1.0, 1.0, ez);
    for (size_t s = 0; s < n; s++) {
        /* every seed's filled volume: the front is the fields', one for all
         * seeds at one time, but each is taken as its own */
        double xf = ms_sim_front_x_m(sims[s]);
        for (size_t i = 0; i < nx; i++) {
            double dx = ex[i + 1] - ex[i];
            double filled = dx > 0 ? fmin(1.0, fmax(0.0, (xf - ex[i]) / dx)) : 0.0;
            for (size_t j = 0; j < nl; j++)
                m->volume_m3[i * nl + j] += filled * dx * 0.5 * p->thickness_m *
                                            (ez[j + 1] - ez[j]) * p->strip_width_m;
        }
        for (size_t k = 0; k < ms_sim_count(sims[s]); k++) {
            struct ms_particle q;
            ms_sim_particle(sims[s], k, &q);
            if (q.state == MS_P_GATE)
                continue;
            size_t i = cell_of(ex, nx, q.x_m);
            size_t j = cell_of(ez, nl, 2.0 * q.z_m / p->thickness_m);
            m->particles[i * nl + j]++;
            m->glass_volume_m3[i * nl + j] += ms_sphere_volume_m3(q.radius_m);
        }
    }
    for (size_t c = 0; c < nc; c++)
        m->wt_percent[c] = m->volume_m3[c] > 0
                               ? ms_report_bin_wt_percent(m->glass_volume_m3[c], m->volume_m3[c],
                                                          p->glass_density_kg_m3,
                                                          p->polymer_density_kg_m3)
                               : NAN;
    free(ex);
    free(ez);
    const struct ms_scene *sc = ms_sim_scene(sims[0]);
    m->nominal_wt_percent = 100.0 * sc->weight_fraction;
    m->time_s = ms_sim_time_s(sims[0]);
    m->front_x_m = ms_sim_front_x_m(sims[0]);
    m->seed = sc->seed;
    m->seeds = n;
    return MS_OK;
}
