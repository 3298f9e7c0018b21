/// Voronoi (and power) diagrams clipped to the box, with qhull's reentrant API, and the local
/// density of the c's rho_i = 2 sqrt(3) R_i^2 / area of c_i's cell among the c's.
///
/// Treatment of the box: cells are clipped to the box, which is what the mirror images of the
/// c's in the walls would give (the wall is the bisector of a c and its image): the area a wall
/// denies a c is not counted as its free area. The cells the paper calls unbounded, those of
/// c's on the convex hull of the c's, are left out of the density, as in the paper; the
/// clipped cells of the other c's by the walls are kept.
#ifndef GRANSEG_VORONOI_H
#define GRANSEG_VORONOI_H

#include <stddef.h>

#include "granseg/fields.h"
#include "granseg/snapshot.h"
#include "granseg/status.h"

/// Workspace holding one diagram and the buffers that are reused from call to call.
typedef struct gs_voronoi gs_voronoi;

gs_status gs_voronoi_create(gs_voronoi **out);
void gs_voronoi_free(gs_voronoi *vor);

/// Power diagram of `n` sites (x, y) [m] with weights w [m^2] (the cell of site i is where
/// |p - s_i|^2 - w_i is least; equal weights give the Voronoi diagram), clipped to the box
/// [0,lx] x [0,ly]. w may be NULL (all zero). A site whose cell is empty has no vertices.
/// Rejects n = 0, non-finite values and sites outside the box widened by its size.
gs_status gs_voronoi_power(gs_voronoi *vor, size_t n, const double *x, const double *y,
                           const double *w, double lx, double ly);

/// Threads a diagram may use: with 2 (the default) a diagram of 1000 sites or more may be cut
/// in two halves with a halo, built at once by the caller and a helper thread, each with its
/// own qhull, and checked to be the whole diagram (else it is built again in one piece); the
/// workspace takes halves or one piece, whichever has been faster on its recent diagrams (so a
/// machine whose cores are busy gets one piece). 1 builds every diagram in one piece. The cells
/// are the same either way (to rounding where sites are cocircular). Setting the count also
/// forgets the timings.
void gs_voronoi_set_threads(gs_voronoi *vor, int threads);

/// Pieces the last diagram was built from: 2 when built as halves, 1 when in one piece.
int gs_voronoi_part_count(const gs_voronoi *vor);

/// Number of sites of the last diagram.
size_t gs_voronoi_site_count(const gs_voronoi *vor);

/// Cell of site i: counter-clockwise vertices [m]; returns the vertex count (0 when empty).
size_t gs_voronoi_cell(const gs_voronoi *vor, size_t i, const double **px, const double **py);

/// Area of the cell of site i [m^2].
double gs_voronoi_cell_area(const gs_voronoi *vor, size_t i);

/// Summary of one frame's local densities.
typedef struct gs_voronoi_stats {
    size_t cells;    ///< cells counted (c's not on the convex hull of the c's)
    double rho_mean; ///< mean of rho over those cells [1]
    double rho_std;  ///< their standard deviation [1]
} gs_voronoi_stats;

/// Voronoi diagram of the c's of `snap` and their local densities. `cells` (may be NULL) gets
/// the polygons and rho of the counted cells, owned by `vor` until its next call. Rejects a
/// snapshot with fewer than 3 c's, NaN positions or radius <= 0.
gs_status gs_voronoi_density(gs_voronoi *vor, const gs_snapshot *snap, gs_voronoi_stats *stats,
                             const gs_voronoi_cells **cells);

/// As gs_voronoi_density, reusing the diagram already in `vor`, which must be that of the c's
/// of `snap` with equal weights (e.g. left by gs_available_area_compute when all c's have one
/// radius). Returns GS_ERR_INVALID when it is not.
gs_status gs_voronoi_density_reuse(gs_voronoi *vor, const gs_snapshot *snap,
                                   gs_voronoi_stats *stats, const gs_voronoi_cells **cells);

/// Internal bookkeeping shared with available_area.c: the diagram of the c's of `snap` with
/// weights (R_i + extra)^2, or plain Voronoi when every c has the same radius.
gs_status gs_voronoi_of_c(gs_voronoi *vor, const gs_snapshot *snap, double extra);

/// Whether the diagram in `vor` is the equal-weight one of the c's of `snap` (same sites).
int gs_voronoi_is_plain_of_c(const gs_voronoi *vor, const gs_snapshot *snap);

/// Index in the snapshot of site i of the last gs_voronoi_of_c diagram.
size_t gs_voronoi_site_particle(const gs_voronoi *vor, size_t i);

#endif
