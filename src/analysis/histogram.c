#include "granseg/histogram.h"

#include <errno.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_histogram.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct gs_histogram {
    gsl_histogram *h;
    size_t total, outside;
};

gs_status gs_histogram_create(size_t bins, double lo, double hi, gs_histogram **out)
{
    if (!out || bins == 0 || !(isfinite(lo) && isfinite(hi) && hi > lo))
        return gs_error(GS_ERR_INVALID, "histogram: %zu bins over [%g, %g]", bins, lo, hi);
    gs_histogram *h = calloc(1, sizeof *h);
    if (!h)
        return gs_error(GS_ERR_NOMEM, "histogram: cannot allocate");
    /* GSL calls its error handler (abort by default) on failure; check the size first. */
    h->h = bins < (1u << 26) ? gsl_histogram_alloc(bins) : NULL;
    if (!h->h) {
        free(h);
        return gs_error(GS_ERR_NOMEM, "histogram: cannot allocate %zu bins", bins);
    }
    if (gsl_histogram_set_ranges_uniform(h->h, lo, hi) != GSL_SUCCESS) {
        gsl_histogram_free(h->h);
        free(h);
        return gs_error(GS_ERR_INVALID, "histogram: invalid range [%g, %g)", lo, hi);
    }
    *out = h;
    return GS_OK;
}

void gs_histogram_free(gs_histogram *h)
{
    if (!h)
        return;
    gsl_histogram_free(h->h);
    free(h);
}

void gs_histogram_reset(gs_histogram *h)
{
    gsl_histogram_reset(h->h);
    h->total = h->outside = 0;
}

gs_status gs_histogram_add(gs_histogram *h, size_t n, const double *v)
{
    if (!h || (n && !v))
        return gs_error(GS_ERR_INVALID, "histogram: no histogram or values");
    for (size_t i = 0; i < n; i++)
        if (isnan(v[i]))
            return gs_error(GS_ERR_INVALID, "histogram: value %zu is NaN", i);
    double lo = gsl_histogram_min(h->h), hi = gsl_histogram_max(h->h);
    double slack = 1e-9 * (hi - lo);
    for (size_t i = 0; i < n; i++) {
        double x = v[i];
        if (x >= hi && x <= hi + slack) {
            h->h->bin[h->h->n - 1] += 1; /* the range's closed end */
            h->total++;
        } else if (x < lo || x >= hi) {
            h->outside++;
        } else {
            if (gsl_histogram_increment(h->h, x) == GSL_SUCCESS)
                h->total++;
            else
                h->outside++;
        }
    }
    return GS_OK;
}

size_t gs_histogram_bins(const gs_histogram *h)
{
    return h->h->n;
}

size_t gs_histogram_total(const gs_histogram *h)
{
    return h->total;
}

size_t gs_histogram_outside(const gs_histogram *h)
{
    return h->outside;
}

double gs_histogram_centre(const gs_histogram *h, size_t k)
{
    return 0.5 * (h->h->range[k] + h->h->range[k + 1]);
}

double gs_histogram_density(const gs_histogram *h, size_t k)
{
    if (!h->total)
        return 0.0;
    return h->h->bin[k] / ((double)h->total * (h->h->range[k + 1] - h->h->range[k]));
}

/* Raw doubles and counts, as the simulation's own checkpoint is written: a checkpoint resumes on
   the machine (and build) that wrote it, and the doubles must come back bit for bit. */
gs_status gs_histogram_save(const gs_histogram *h, FILE *out)
{
    if (!h || !out)
        return gs_error(GS_ERR_INVALID, "histogram: no histogram or stream");
    uint64_t head[3] = {h->h->n, h->total, h->outside};
    double range[2] = {gsl_histogram_min(h->h), gsl_histogram_max(h->h)};
    if (fwrite(head, sizeof head, 1, out) != 1 || fwrite(range, sizeof range, 1, out) != 1 ||
        fwrite(h->h->bin, sizeof(double), h->h->n, out) != h->h->n)
        return gs_error(GS_ERR_IO, "histogram: cannot write the counts");
    return GS_OK;
}

gs_status gs_histogram_load(gs_histogram *h, FILE *in)
{
    if (!h || !in)
        return gs_error(GS_ERR_INVALID, "histogram: no histogram or stream");
    uint64_t head[3];
    double range[2];
    if (fread(head, sizeof head, 1, in) != 1 || fread(range, sizeof range, 1, in) != 1)
        return gs_error(GS_ERR_PARSE, "histogram: the saved counts are truncated");
    if (head[0] != h->h->n || range[0] != gsl_histogram_min(h->h) ||
        range[1] != gsl_histogram_max(h->h))
        return gs_error(GS_ERR_PARSE,
                        "histogram: saved with %llu bins over [%g, %g], this one has %zu over "
                        "[%g, %g]",
                        (unsigned long long)head[0], range[0], range[1], h->h->n,
                        gsl_histogram_min(h->h), gsl_histogram_max(h->h));
    double *bin = malloc(h->h->n * sizeof *bin);
    if (!bin)
        return gs_error(GS_ERR_NOMEM, "histogram: cannot allocate");
    if (fread(bin, sizeof *bin, h->h->n, in) != h->h->n) {
        free(bin);
        return gs_error(GS_ERR_PARSE, "histogram: the saved counts are truncated");
    }
    /* the bins count the values inside the range, one by one */
    double sum = 0;
    for (size_t k = 0; k < h->h->n; k++) {
        if (!(bin[k] >= 0 && bin[k] <= 0x1p53 && bin[k] == floor(bin[k]))) {
            gs_status s = gs_error(GS_ERR_PARSE, "histogram: bin %zu holds %g values", k, bin[k]);
            free(bin);
            return s;
        }
        sum += bin[k];
    }
    if (sum != (double)head[1]) {
        free(bin);
        return gs_error(GS_ERR_PARSE, "histogram: the bins hold %.17g values, the total says %llu",
                        sum, (unsigned long long)head[1]);
    }
    memcpy(h->h->bin, bin, h->h->n * sizeof *bin);
    free(bin);
    h->total = (size_t)head[1];
    h->outside = (size_t)head[2];
    return GS_OK;
}

gs_status gs_histogram_write_csv(const gs_histogram *h, const char *x_name, FILE *out)
{
    if (!h || !out)
        return gs_error(GS_ERR_INVALID, "histogram: no histogram or stream");
    int bad = fprintf(out, "%s,density\n", x_name ? x_name : "rho") < 0;
    for (size_t k = 0; k < h->h->n && !bad; k++)
        bad = fprintf(out, "%.17g,%.17g\n", gs_histogram_centre(h, k), gs_histogram_density(h, k)) <
              0;
    if (bad)
        return gs_error(GS_ERR_IO, "histogram: write error: %s", strerror(errno ? errno : EIO));
    return GS_OK;
}

/* Where y crosses `level` going from index p in direction `dir`, linearly interpolated; NaN if
 * y rises above `top` or the end comes first. */
static double crossing(size_t n, const double *x, const double *y, size_t p, int dir, double level,
                       double top)
{
    for (size_t i = p;;) {
        if (dir < 0 && i == 0)
            return NAN;
        if (dir > 0 && i + 1 == n)
            return NAN;
        size_t j = dir > 0 ? i + 1 : i - 1;
        if (y[j] > top)
            return NAN;
        if (y[j] < level)
            return x[i] + (level - y[i]) / (y[j] - y[i]) * (x[j] - x[i]);
        i = j;
    }
}

static gs_peak make_peak(size_t n, const double *x, const double *y, size_t p)
{
    double h = y[p], l = 0.75 * h;
    double a = crossing(n, x, y, p, -1, l, h), b = crossing(n, x, y, p, 1, l, h);
    return (gs_peak){.position = x[p], .height = h, .width = b - a};
}

gs_status gs_peaks_find(size_t n, const double *x, const double *y, gs_peak peaks[2], size_t *count)
{
    if (!x || !y || !peaks || !count || n == 0)
        return gs_error(GS_ERR_INVALID, "peaks: no data");
    for (size_t i = 0; i < n; i++)
        if (!(isfinite(x[i]) && isfinite(y[i])) || (i && !(x[i] > x[i - 1])))
            return gs_error(GS_ERR_INVALID, "peaks: point %zu is not finite or not increasing", i);
    size_t top = 0;
    for (size_t i = 1; i < n; i++)
        if (y[i] > y[top])
            top = i;
    *count = 0;
    if (!(y[top] > 0))
        return GS_OK;
    /* The second peak: a local maximum >= y_top / 10 with a dip below 0.9 of its own height
     * between it and the first; the highest such. */
    size_t second = n;
    for (size_t i = 0; i < n; i++) {
        if (i == top || y[i] < 0.1 * y[top])
            continue;
        if ((i > 0 && y[i - 1] >= y[i]) || (i + 1 < n && y[i + 1] > y[i]))
            continue;
        size_t a = i < top ? i : top, b = i < top ? top : i;
        double dip = y[a];
        for (size_t k = a; k <= b; k++)
            dip = fmin(dip, y[k]);
        if (dip < 0.9 * y[i] && (second == n || y[i] > y[second]))
            second = i;
    }
    if (second == n) {
        peaks[0] = make_peak(n, x, y, top);
        *count = 1;
        return GS_OK;
    }
    size_t a = second < top ? second : top, b = second < top ? top : second;
    peaks[0] = make_peak(n, x, y, a);
    peaks[1] = make_peak(n, x, y, b);
    *count = 2;
    return GS_OK;
}

gs_status gs_histogram_peaks(const gs_histogram *h, gs_peak peaks[2], size_t *count)
{
    if (!h)
        return gs_error(GS_ERR_INVALID, "peaks: no histogram");
    size_t n = h->h->n;
    double *xy = malloc(2 * n * sizeof *xy);
    if (!xy)
        return gs_error(GS_ERR_NOMEM, "peaks: cannot allocate");
    for (size_t k = 0; k < n; k++) {
        xy[k] = gs_histogram_centre(h, k);
        xy[n + k] = gs_histogram_density(h, k);
    }
    gs_status s = gs_peaks_find(n, xy, xy + n, peaks, count);
    free(xy);
    return s;
}
