/// Normalised histograms accumulated over frames (GSL histograms underneath), and their peaks:
/// position and full width at 3/4 of the peak's height, as the paper reports for rho.
#ifndef GRANSEG_HISTOGRAM_H
#define GRANSEG_HISTOGRAM_H

#include <stddef.h>
#include <stdio.h>

#include "granseg/status.h"

typedef struct gs_histogram gs_histogram;

/// `bins` equal bins over [lo, hi]; a value equal to hi (to 1e-9 of the range) goes in the last
/// bin, others outside are counted apart and left out of the density.
gs_status gs_histogram_create(size_t bins, double lo, double hi, gs_histogram **out);
void gs_histogram_free(gs_histogram *h);
void gs_histogram_reset(gs_histogram *h);

/// Adds values (NaN is rejected, with nothing added).
gs_status gs_histogram_add(gs_histogram *h, size_t n, const double *values);

size_t gs_histogram_bins(const gs_histogram *h);
size_t gs_histogram_total(const gs_histogram *h);   ///< values counted in range
size_t gs_histogram_outside(const gs_histogram *h); ///< values out of range
double gs_histogram_centre(const gs_histogram *h, size_t k);
/// count / (total * bin width): integrates to 1 over the range (0 when empty).
double gs_histogram_density(const gs_histogram *h, size_t k);

/// Writes the counts (bins, range, in-range and outside totals) to `out` in the host's
/// native binary layout (byte order, double format), for a checkpoint.
gs_status gs_histogram_save(const gs_histogram *h, FILE *out);

/// Replaces the counts of `h` by those written by gs_histogram_save; a histogram of other bins or
/// range is refused, and `h` is then left as it was.
gs_status gs_histogram_load(gs_histogram *h, FILE *in);

/// Writes "rho,density" (or `x_name`,density) rows to `out` (the caller makes the file whole or
/// absent: gs_atomic_open in the io area); GS_ERR_IO when a write fails.
gs_status gs_histogram_write_csv(const gs_histogram *h, const char *x_name, FILE *out);

typedef struct gs_peak {
    double position; ///< x of the peak
    double height;   ///< y at the peak
    double width;    ///< full width at 3/4 height, NaN ("none") where y does not fall to 3/4 of
                     ///< the height on both sides before rising above it or reaching an end
} gs_peak;

/// One or two peaks of a sampled curve y(x) (x increasing): the highest, and the highest other
/// local maximum of at least a tenth of it that a dip below 0.9 of its height separates from
/// the first. Peaks come in order of x. *count = 0 for an all-zero curve.
gs_status gs_peaks_find(size_t n, const double *x, const double *y, gs_peak peaks[2],
                        size_t *count);

/// gs_peaks_find on the histogram's density.
gs_status gs_histogram_peaks(const gs_histogram *h, gs_peak peaks[2], size_t *count);

#endif
