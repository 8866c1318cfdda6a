/* moldseg — filler segregation in injection-molded parts (umbrella header).
 *
 * Stages, one header each:
 *   import.h   exports (CSV ...) to SI field data
 *   fields.h   time-indexed field cache, sampling
 *   scene.h    INI scene and overrides
 *   dem.h      the DEM pass
 *   run.h      a scene's run: its fields, its seeds, checkpoints, progress
 *   report.h   per-quarter filler content, result files
 *   burnoff.h  lab burnoff sheets, Eq. (1)
 *   compare.h  RMSE, Eq. (3)
 *   plot.h     plots (PNG, SVG) of a run and of a campaign
 *   vis.h      ParaView outputs: particles file, XDMF sidecars
 *   sweep.h    campaigns: cases x seeds, shards, merge
 *   fit.h      calibration: scene constants fitted to a campaign's sheets
 *   output.h   every output written whole or not at all
 *   error.h    messages and status codes
 *   constants.h defaults and their sources
 */
#ifndef MOLDSEG_MOLDSEG_H
#define MOLDSEG_MOLDSEG_H

#include "moldseg/burnoff.h"
#include "moldseg/compare.h"
#include "moldseg/constants.h"
#include "moldseg/dem.h"
#include "moldseg/error.h"
#include "moldseg/fields.h"
#include "moldseg/fit.h"
#include "moldseg/import.h"
#include "moldseg/output.h"
#include "moldseg/plot.h"
#include "moldseg/report.h"
#include "moldseg/run.h"
#include "moldseg/scene.h"
#include "moldseg/sweep.h"
#include "moldseg/vis.h"

#endif /* MOLDSEG_MOLDSEG_H */
