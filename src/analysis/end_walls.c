#include "granseg/end_walls.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/check.h"
#include "analysis/raster.h"

struct gs_end_walls_workspace {
    double *raw;     /* exact coverage per column */
    double *blurred; /* the profile the crossings are read from */
    size_t capacity;
    double *kernel;
    size_t kernel_capacity;
    int valid;
};

gs_status gs_end_walls_workspace_create(gs_end_walls_workspace **out)
{
    if (!out)
        return gs_error(GS_ERR_INVALID, "end_walls: no output pointer");
    *out = calloc(1, sizeof **out);
    return *out ? GS_OK : gs_error(GS_ERR_NOMEM, "end_walls: cannot allocate a workspace");
}

void gs_end_walls_workspace_free(gs_end_walls_workspace *ws)
{
    if (!ws)
        return;
    free(ws->raw);
    free(ws->blurred);
    free(ws->kernel);
    free(ws);
}

const double *gs_end_walls_profile(const gs_end_walls_workspace *ws)
{
    return ws && ws->valid ? ws->blurred : NULL;
}

static gs_status reserve(gs_end_walls_workspace *ws, size_t n)
{
    if (n <= ws->capacity)
        return GS_OK;
    double *raw = realloc(ws->raw, n * sizeof *raw);
    if (raw)
        ws->raw = raw;
    double *blurred = raw ? realloc(ws->blurred, n * sizeof *blurred) : NULL;
    if (!blurred)
        return gs_error(GS_ERR_NOMEM, "end_walls: cannot allocate %zu columns", n);
    ws->blurred = blurred;
    ws->capacity = n;
    return GS_OK;
}

/* Area of the disk (centre cx, radius r) between x = a and x = b, a <= b. */
static double strip_area(double cx, double r, double a, double b)
{
    double lo = fmax(-r, fmin(r, a - cx)), hi = fmax(-r, fmin(r, b - cx));
    return 2 * (gs_raster_half_disk_primitive(hi, r) - gs_raster_half_disk_primitive(lo, r));
}

/* Adds the disk's area in each column it reaches, as a fraction of the column's area; the
   part beyond x = 0 or lx is not in the box and not counted. */
static void add_disk(double *raw, size_t n, double dx, double ly, double cx, double r)
{
    long last = (long)n - 1;
    long i0 = (long)floor((cx - r) / dx), i1 = (long)floor((cx + r) / dx);
    i0 = i0 < 0 ? 0 : i0;
    i1 = i1 > last ? last : i1;
    double inv = 1.0 / (dx * ly);
    for (long i = i0; i <= i1; i++)
        raw[i] += strip_area(cx, r, (double)i * dx, (double)(i + 1) * dx) * inv;
}

/* Distance from the wall (x = 0, or x = lx with from_right) to where the profile, read away
   from that wall, first reaches `level`: linear between column centres, (k + 1/2) dx from the
   wall, and from the wall's own coverage, 0 (a disk in the box touches the wall at a point at
   most), to the first centre. NaN when the profile never reaches it. */
static double crossing(const double *v, size_t n, int from_right, double dx, double level)
{
    double x_prev = 0, v_prev = 0;
    for (size_t k = 0; k < n; k++) {
        double vk = v[from_right ? n - 1 - k : k], xk = ((double)k + 0.5) * dx;
        if (vk >= level)
            return x_prev + (level - v_prev) / (vk - v_prev) * (xk - x_prev);
        x_prev = xk;
        v_prev = vk;
    }
    return NAN;
}

gs_status gs_end_walls_compute(gs_end_walls_workspace *ws, const gs_msw_def *def,
                               const gs_snapshot *snap, gs_end_walls *out)
{
    if (!ws || !out)
        return gs_error(GS_ERR_INVALID, "end_walls: no workspace or result");
    gs_status s = gs_msw_def_check(def);
    if (!s)
        s = gs_analysis_check_snapshot(snap, -1, "end_walls");
    if (s)
        return s;
    ws->valid = 0;
    size_t n = gs_raster_cells_along(snap->lx, def->pixel);
    double dx = snap->lx / (double)n;
    if ((s = reserve(ws, n)))
        return s;
    memset(ws->raw, 0, n * sizeof *ws->raw);
    double q0 = 0.25 * snap->lx, q1 = 0.75 * snap->lx, bulk_area = 0;
    for (size_t i = 0; i < snap->n; i++) {
        add_disk(ws->raw, n, dx, snap->ly, snap->x[i], snap->radius[i]);
        bulk_area += strip_area(snap->x[i], snap->radius[i], q0, q1);
    }
    long h;
    if ((s = gs_raster_kernel(def->blur / dx, &ws->kernel, &ws->kernel_capacity, &h, "end_walls")))
        return s;
    for (long i = 0; i < (long)n; i++) {
        double v = 0;
        for (long k = -h; k <= h; k++)
            v += ws->kernel[k + h] * ws->raw[gs_raster_reflect(i + k, (long)n)];
        ws->blurred[i] = v;
    }
    out->columns = n;
    out->bulk = bulk_area / ((q1 - q0) * snap->ly);
    double level = 0.5 * out->bulk;
    out->gap_left = out->bulk > 0 ? crossing(ws->blurred, n, 0, dx, level) : NAN;
    out->gap_right = out->bulk > 0 ? crossing(ws->blurred, n, 1, dx, level) : NAN;
    ws->valid = 1;
    return GS_OK;
}
