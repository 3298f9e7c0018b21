/// Results that analysis produces and the renderer draws: one computation, two uses.
#ifndef GRANSEG_FIELDS_H
#define GRANSEG_FIELDS_H

#include <stddef.h>
#include <stdint.h>

/// A scalar field on a regular pixel grid over the tray, e.g. the blurred c coverage that the
/// stripe width thresholds. Row-major; row 0 is the row of smallest y (y up).
typedef struct gs_scalar_field {
    size_t nx, ny;    ///< pixels in x and y
    double x0, y0;    ///< lower-left corner of pixel (0,0) [m]
    double dx, dy;    ///< pixel size [m]
    double *values;   ///< nx*ny values (coverage fraction in [0,1] for the c field)
    uint8_t *mask;    ///< nx*ny: 1 where values > threshold (a c domain), or NULL
    double threshold; ///< the threshold that made `mask`
} gs_scalar_field;

/// Bounded Voronoi cells of some particles, as polygons with a value per cell.
typedef struct gs_voronoi_cells {
    size_t n_cells;
    size_t *offsets;  ///< n_cells+1: cell k has vertices offsets[k] .. offsets[k+1]-1
    double *vx, *vy;  ///< polygon vertices, counter-clockwise [m]
    size_t *particle; ///< index into the snapshot of the particle owning cell k
    double *rho;      ///< local density of cell k (2 sqrt(3) R_c^2 / area)
} gs_voronoi_cells;

#endif
