/// The low-density region beside the end walls: the width, at x = 0 and at x = lx, of the
/// region where the area fraction of all disks (c's and p's), profiled along x, is below half
/// the bulk's, the bulk being the middle half of the tray (src/analysis/README.md, End walls).
#ifndef GRANSEG_END_WALLS_H
#define GRANSEG_END_WALLS_H

#include <stddef.h>

#include "granseg/msw.h"
#include "granseg/snapshot.h"
#include "granseg/status.h"

typedef struct gs_end_walls {
    double bulk;      ///< area fraction of all disks in lx/4 <= x <= 3 lx/4 [1]
    double gap_left;  ///< width of the region at x = 0 below bulk / 2 [m]; NaN when bulk = 0
    double gap_right; ///< the same at x = lx [m]
    size_t columns;   ///< columns of the profile (round(lx / pixel))
} gs_end_walls;

/// Reusable buffers: after the first call at a given column count, gs_end_walls_compute
/// allocates nothing.
typedef struct gs_end_walls_workspace gs_end_walls_workspace;

gs_status gs_end_walls_workspace_create(gs_end_walls_workspace **out);
void gs_end_walls_workspace_free(gs_end_walls_workspace *ws);

/// Profiles the exact coverage of every disk over columns of width def->pixel (resized to fit
/// lx), blurs it along x with def->blur (mirrored at the walls, as the MSW field), and finds
/// from each end wall the first crossing of half the bulk fraction, linearly interpolated
/// between column centres and from coverage 0 at the wall itself. Rejects the snapshots and
/// definitions gs_msw_compute rejects.
gs_status gs_end_walls_compute(gs_end_walls_workspace *ws, const gs_msw_def *def,
                               const gs_snapshot *snap, gs_end_walls *out);

/// The blurred area-fraction profile of the last successful compute (`columns` values, column
/// k centred at (k + 1/2) lx / columns), or NULL before one.
const double *gs_end_walls_profile(const gs_end_walls_workspace *ws);

#endif
