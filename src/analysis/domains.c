#include "granseg/domains.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

struct gs_domains_workspace {
    uint8_t *seen; /* 1 for a mask pixel already given to a domain */
    size_t *stack; /* pixels of the domain being filled whose neighbours are still to visit */
    size_t capacity;
};

gs_status gs_domains_workspace_create(gs_domains_workspace **out)
{
    if (!out)
        return gs_error(GS_ERR_INVALID, "domains: no output pointer");
    *out = calloc(1, sizeof **out);
    return *out ? GS_OK : gs_error(GS_ERR_NOMEM, "domains: cannot allocate a workspace");
}

void gs_domains_workspace_free(gs_domains_workspace *ws)
{
    if (!ws)
        return;
    free(ws->seen);
    free(ws->stack);
    free(ws);
}

static gs_status reserve(gs_domains_workspace *ws, size_t np)
{
    if (np <= ws->capacity)
        return GS_OK;
    uint8_t *seen = realloc(ws->seen, np);
    if (seen)
        ws->seen = seen;
    size_t *stack = seen ? realloc(ws->stack, np * sizeof *stack) : NULL;
    if (!stack)
        return gs_error(GS_ERR_NOMEM, "domains: cannot allocate for %zu pixels", np);
    ws->stack = stack;
    ws->capacity = np;
    return GS_OK;
}

/* A domain's pixels and the sums of their column and row indices and of their squares, about
   the pixel the fill starts from: each sum is an integer, which a double holds exactly while it
   is under 2^53 (any grid under 9000 pixels a side; the full tray's is 240 x 120), so the
   variances below lose nothing to cancellation. */
typedef struct moments {
    size_t pixels;
    double si, sj, sii, sjj;
} moments;

/* Marks the domain that holds mask pixel `start` and returns its pixels' moments. Each pixel
   enters the stack once (it is marked when pushed), so the stack never holds more than the
   grid. */
static moments fill(gs_domains_workspace *ws, const gs_scalar_field *f, size_t start)
{
    long nx = (long)f->nx, ny = (long)f->ny;
    long i0 = (long)(start % f->nx), j0 = (long)(start / f->nx);
    size_t top = 0;
    moments m = {0};
    ws->stack[top++] = start;
    ws->seen[start] = 1;
    while (top) {
        size_t p = ws->stack[--top];
        long i = (long)(p % f->nx), j = (long)(p / f->nx);
        double u = (double)(i - i0), v = (double)(j - j0);
        m.pixels++;
        m.si += u;
        m.sj += v;
        m.sii += u * u;
        m.sjj += v * v;
        for (long dj = -1; dj <= 1; dj++)
            for (long di = -1; di <= 1; di++) {
                long a = i + di, b = j + dj;
                if (a < 0 || a >= nx || b < 0 || b >= ny)
                    continue;
                size_t q = (size_t)b * f->nx + (size_t)a;
                if (f->mask[q] && !ws->seen[q]) {
                    ws->seen[q] = 1;
                    ws->stack[top++] = q;
                }
            }
    }
    return m;
}

/* The second central moment along one axis of a domain's pixel squares, per unit area, in
   pixels squared: the variance of the pixel centres plus a pixel's own 1/12, so that one pixel,
   or an a x b block, has its exact continuous moments. */
static double variance(double n, double s, double ss)
{
    double mean = s / n;
    return fmax(0, ss / n - mean * mean) + 1.0 / 12.0;
}

gs_status gs_domains_compute(gs_domains_workspace *ws, const gs_scalar_field *field,
                             gs_domains *out)
{
    if (!ws || !field || !out)
        return gs_error(GS_ERR_INVALID, "domains: no workspace, field or result");
    if (!field->mask || !field->nx || !field->ny)
        return gs_error(GS_ERR_INVALID, "domains: the field has no mask");
    if (!(isfinite(field->dx) && field->dx > 0 && isfinite(field->dy) && field->dy > 0))
        return gs_error(GS_ERR_INVALID, "domains: pixel %g x %g m", field->dx, field->dy);
    size_t np = field->nx * field->ny;
    if (np / field->nx != field->ny)
        return gs_error(GS_ERR_INVALID, "domains: grid %zu x %zu is too large", field->nx,
                        field->ny);
    gs_status s = reserve(ws, np);
    if (s)
        return s;
    memset(ws->seen, 0, np);
    size_t count = 0, total = 0, largest = 0;
    /* log_ratio: sum over domains of pixels x ln sqrt(I_yy / I_xx); ixx, iyy: sums of the
       domains' moments [pixels x m^2] */
    double log_ratio = 0, ixx = 0, iyy = 0;
    double dx2 = field->dx * field->dx, dy2 = field->dy * field->dy;
    for (size_t p = 0; p < np; p++) {
        if (!field->mask[p] || ws->seen[p])
            continue;
        moments m = fill(ws, field, p);
        size_t n = m.pixels;
        double a = (double)n;
        double vx = dx2 * variance(a, m.si, m.sii), vy = dy2 * variance(a, m.sj, m.sjj);
        log_ratio += a * 0.5 * log(vy / vx);
        ixx += a * vx;
        iyy += a * vy;
        count++;
        total += n;
        largest = n > largest ? n : largest;
    }
    double pixel_area = field->dx * field->dy;
    out->anisotropy = count ? exp(log_ratio / (double)total) : NAN;
    out->anisotropy_sum = count ? sqrt(iyy / ixx) : NAN;
    out->count = count;
    out->area_total = (double)total * pixel_area;
    out->area_largest = (double)largest * pixel_area;
    out->area_mean = count ? out->area_total / (double)count : NAN;
    out->largest_fraction = count ? (double)largest / (double)total : NAN;
    return GS_OK;
}

gs_status gs_mask_persistence(const uint8_t *previous, const uint8_t *current, size_t n,
                              double *out)
{
    if (!previous || !current || !out)
        return gs_error(GS_ERR_INVALID, "mask persistence: no mask or result");
    size_t kept = 0, now = 0;
    for (size_t p = 0; p < n; p++) {
        now += current[p] != 0;
        kept += current[p] && previous[p];
    }
    *out = now ? (double)kept / (double)now : NAN;
    return GS_OK;
}
