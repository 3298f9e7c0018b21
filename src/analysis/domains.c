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

/* Marks the domain that holds mask pixel `start` and returns its number of pixels. Each pixel
   enters the stack once (it is marked when pushed), so the stack never holds more than the
   grid. */
static size_t fill(gs_domains_workspace *ws, const gs_scalar_field *f, size_t start)
{
    long nx = (long)f->nx, ny = (long)f->ny;
    size_t top = 0, pixels = 0;
    ws->stack[top++] = start;
    ws->seen[start] = 1;
    while (top) {
        size_t p = ws->stack[--top];
        pixels++;
        long i = (long)(p % f->nx), j = (long)(p / f->nx);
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
    return pixels;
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
    for (size_t p = 0; p < np; p++) {
        if (!field->mask[p] || ws->seen[p])
            continue;
        size_t n = fill(ws, field, p);
        count++;
        total += n;
        largest = n > largest ? n : largest;
    }
    double pixel_area = field->dx * field->dy;
    out->count = count;
    out->area_total = (double)total * pixel_area;
    out->area_largest = (double)largest * pixel_area;
    out->area_mean = count ? out->area_total / (double)count : NAN;
    out->largest_fraction = count ? (double)largest / (double)total : NAN;
    return GS_OK;
}
