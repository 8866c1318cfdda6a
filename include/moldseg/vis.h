/* moldseg — visualisation outputs for ParaView: XDMF sidecars (the one
 * owner of XDMF writing; docs/formats.md "Particles file" and "XDMF
 * sidecar of the cache", docs/outputs.md, ParaView).
 *
 * An XDMF file (Xdmf 2 XML, read by ParaView's "Xdmf Reader" and "Xdmf3
 * Reader") describes datasets of an HDF5 file: a "Temporal" collection of
 * one grid per frame, each with its time, whose arrays are HyperSlabs of
 * datasets that hold every frame. Both outputs are written whole or not at
 * all (temporary files renamed over the targets at the end). SI units.
 */
#ifndef MOLDSEG_VIS_H
#define MOLDSEG_VIS_H

#include "moldseg/api.h"

#include <stddef.h>

#include "moldseg/dem.h"
#include "moldseg/report.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The XDMF sidecar's name for an HDF5 file: its name with a final ".h5",
 * ".hdf5" or ".hdf" replaced by ".xmf" (beads.h5 -> beads.xmf), else with
 * ".xmf" appended. MS_ERR_INPUT when it does not fit in n bytes. */
MS_API int ms_vis_sidecar_path(const char *h5_path, char *out, size_t n);

/* Bead states over time (moldseg run --particles): an HDF5 file and its
 * XDMF sidecar (ms_vis_sidecar_path). Per frame (the first seed's
 * simulation, at a step boundary) every bead inserted so far: position
 * (x, y, z in m: x along the flow from the gate exit, y across the strip,
 * z through the thickness from the mid-plane; the gate's beads have x <
 * 0), diameter (m), state (enum ms_particle_state: 0 gate, 1 melt, 2
 * frozen), capture time (s; NaN while not captured) and id (the bead's
 * insertion index, the same in every frame). Frames without any bead are
 * left out. The HDF5 file is written frame by frame into a temporary file
 * in the target's folder. */
typedef struct ms_vis_particles ms_vis_particles;

/* Check before any work where the particles file and its sidecar go
 * (ms_output_check rules, `inputs`: n files neither may be; "-" refused). */
MS_API int ms_vis_particles_check(const char *h5_path, const char *const *inputs, size_t n);
/* Start a particles file (ms_vis_particles_check, then its temporary
 * files). `seeds`: the run's seed count (written as an attribute; only
 * the first seed's beads are written). */
MS_API int ms_vis_particles_open(const char *h5_path, unsigned long seed, size_t seeds,
                                 ms_vis_particles **out);
/* Append a frame: every bead of `sim` now. */
MS_API int ms_vis_particles_frame(ms_vis_particles *w, const ms_sim *sim);
/* For ms_run_options.snapshot (arg: the ms_vis_particles): a frame
 * of sims[0]. */
MS_API int ms_vis_particles_snapshot(void *arg, const ms_sim *const *sims, size_t n);
/* End: with status MS_OK, finish both files and rename them over their
 * targets; otherwise (or when that fails) remove the temporary files.
 * Frees w (NULL: a no-op returning status). Returns status, or the
 * writing's error. */
MS_API int ms_vis_particles_close(ms_vis_particles *w, int status);
/* Frames written so far and the wall seconds their writing took (the
 * close's not counted). */
MS_API void ms_vis_particles_stats(const ms_vis_particles *w, size_t *frames, double *write_s);

/* The (x, zeta) content map of a run's end (moldseg run --content-map;
 * ms_report_content_map): an HDF5 file with /x_m [nx] (m), /zeta [nl],
 * /wt_percent [nx][nl] (wt%, NaN where the melt has not filled the cell)
 * and /particles [nx][nl] (bead centres, summed over seeds), attributes
 * moldseg_version, nominal_wt_percent, time_s, front_x_m, seed and seeds;
 * and its XDMF sidecar (ms_vis_sidecar_path): one 2-D rectilinear grid on
 * the (zeta, x) nodes (ParaView's X axis zeta, Y axis x, as the cache's
 * sidecar), the values node-centred. Both written whole or not at all. */
MS_API int ms_vis_content_map_check(const char *h5_path, const char *const *inputs, size_t n);
MS_API int ms_vis_content_map_write(const struct ms_content_map *m, const char *h5_path);

/* The XDMF sidecar of an HDF5 field cache (moldseg convert --xdmf): one
 * Temporal collection per quantity the cache holds (velocity: u and w
 * when stored; frozen: the frozen fraction; shear_rate, viscosity,
 * temperature: their values), one 2-D rectilinear grid per frame on the
 * (zeta, x) stations (ParaView's X axis: zeta = 2z/H, -1..1; Y axis: x in
 * m; the frozen fraction on the line zeta = 0), each array a HyperSlab of
 * the cache's dataset; also each station's `valid` mask. `cache` must be a
 * complete moldseg cache (checked by the hdf5 importer). The sidecar
 * names the cache by its file name when both are in one folder, else by
 * its absolute path. */
MS_API int ms_vis_cache_xdmf(const char *cache, const char *xmf_path);

#ifdef __cplusplus
}
#endif
#endif /* MOLDSEG_VIS_H */
