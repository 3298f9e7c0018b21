/// Wall congregation of the c's: how much more often a c's centre lies in the first layer next
/// to the end walls (x = 0, lx) or to the side walls (y = 0, ly) than uniform placement would
/// put it there (src/analysis/README.md, Walls).
#ifndef GRANSEG_WALLS_H
#define GRANSEG_WALLS_H

#include <stddef.h>

#include "granseg/snapshot.h"
#include "granseg/status.h"

typedef struct gs_walls {
    size_t n_c;        ///< c's in the snapshot
    size_t n_x, n_y;   ///< c's whose centre lies within 2 R of an x wall, of a y wall
    double expected_x; ///< the number uniform placement gives: sum over c's of 2R / (lx - 2R)
    double expected_y; ///< sum over c's of 2R / (ly - 2R)
    double x_walls;    ///< n_x / expected_x: 1 without preference; NaN without c's
    double y_walls;    ///< n_y / expected_y
} gs_walls;

/// The c's first-layer counts at the x and y walls and their enrichment over uniform placement
/// in the region each centre can reach, R <= x <= lx - R (and likewise in y): a c of radius R
/// is in the x layer when x <= 2R or x >= lx - 2R, a strip of width R at each wall against the
/// accessible length lx - 2R. Radii are each particle's own. Rejects the snapshots the other
/// measures reject (gs_analysis_check_snapshot).
gs_status gs_walls_compute(const gs_snapshot *snap, gs_walls *out);

#endif
