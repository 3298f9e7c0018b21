/* Pixel-grid helpers shared by the measures that raster disk coverage (internal): the
 * half-circle primitive of exact disk/strip areas, the grid size, and the mirrored Gaussian
 * kernel of the blur. */
#ifndef GRANSEG_ANALYSIS_RASTER_H
#define GRANSEG_ANALYSIS_RASTER_H

#include <stddef.h>

#include "granseg/status.h"

/* F(t) = integral_0^t sqrt(R^2 - u^2) du, for |t| <= R: the area under the upper half circle,
 * so that the disk's area between X = a and X = b (|a|, |b| <= R) is 2 (F(b) - F(a)). */
double gs_raster_half_disk_primitive(double t, double r);

/* round(length / pixel) cells, at least one: the grid that fits the length exactly. */
size_t gs_raster_cells_along(double length, double pixel);

/* Index into 0..n-1 mirrored about the ends (the wall is the pixel edge), so that a domain
 * against a wall is not eroded by the empty space a zero padding would put beyond it. */
size_t gs_raster_reflect(long i, long n);

/* Normalised Gaussian weights of standard deviation sigma_px pixels, truncated at 4 sigma, into
 * *kernel (2 * half + 1 of them; grown as needed, *capacity counting the weights allocated);
 * sigma_px = 0 gives the single weight 1. `what` names the caller in a message. */
gs_status gs_raster_kernel(double sigma_px, double **kernel, size_t *capacity, long *half,
                           const char *what);

#endif
