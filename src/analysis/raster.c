#include "analysis/raster.h"

#include <math.h>
#include <stdlib.h>

#define GS_RASTER_TRUNCATE 4.0 /* kernel half-width in standard deviations */

double gs_raster_half_disk_primitive(double t, double r)
{
    return 0.5 * (t * sqrt(fmax(r * r - t * t, 0.0)) + r * r * asin(fmax(-1.0, fmin(1.0, t / r))));
}

size_t gs_raster_cells_along(double length, double pixel)
{
    double n = round(length / pixel);
    return n < 1 ? 1 : (size_t)n;
}

size_t gs_raster_reflect(long i, long n)
{
    long period = 2 * n;
    long m = i % period;
    if (m < 0)
        m += period;
    return (size_t)(m < n ? m : period - 1 - m);
}

gs_status gs_raster_kernel(double sigma_px, double **kernel, size_t *capacity, long *half,
                           const char *what)
{
    long h = sigma_px > 0 ? (long)ceil(GS_RASTER_TRUNCATE * sigma_px) : 0;
    size_t n = (size_t)(2 * h + 1);
    if (n > *capacity) {
        double *k = realloc(*kernel, n * sizeof *k);
        if (!k)
            return gs_error(GS_ERR_NOMEM, "%s: cannot allocate a kernel of %zu weights", what, n);
        *kernel = k;
        *capacity = n;
    }
    double sum = 0;
    for (long k = -h; k <= h; k++) {
        double g = h ? exp(-0.5 * (double)(k * k) / (sigma_px * sigma_px)) : 1.0;
        (*kernel)[k + h] = g;
        sum += g;
    }
    for (long k = 0; k <= 2 * h; k++)
        (*kernel)[k] /= sum;
    *half = h;
    return GS_OK;
}
