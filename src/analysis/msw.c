#include "granseg/msw.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/check.h"
#include "analysis/raster.h"
#include "granseg/array.h"

struct gs_msw_workspace {
    gs_scalar_field field;
    size_t capacity; /* pixels allocated in values, mask and tmp */
    double *tmp;     /* the horizontally blurred field */
    double *kernel;  /* 2*half+1 weights, reused while sigma and pixel stay the same */
    size_t kernel_capacity;
    double *fx;   /* per-disk column-boundary primitives, see rasterise_disk */
    double *rowp; /* per-disk row-boundary values */
    size_t disk_capacity;
    int valid;
};

gs_msw_def gs_msw_def_default(void)
{
    return (gs_msw_def){.pixel = 7.5e-4, .blur = 7.5e-4, .threshold = 0.45};
}

const gs_param gs_msw_params[] = {
    {"msw", "pixel", GS_PARAM_DOUBLE, offsetof(gs_msw_def, pixel), 1e-6, 1.0, NULL,
     "pixel side of the raster of msw, domains and end_walls [m]"},
    {"msw", "blur", GS_PARAM_DOUBLE, offsetof(gs_msw_def, blur), 0.0, 1.0, NULL,
     "standard deviation of the Gaussian blur [m]; 0 = none"},
    {"msw", "threshold", GS_PARAM_DOUBLE, offsetof(gs_msw_def, threshold), 1e-6, 0.999999, NULL,
     "blurred c coverage above which a pixel is in a c domain [1]"},
};
const size_t gs_msw_param_count = sizeof gs_msw_params / sizeof gs_msw_params[0];

gs_status gs_msw_def_check(const gs_msw_def *def)
{
    if (!def)
        return gs_error(GS_ERR_INVALID, "msw: no definition");
    if (!(isfinite(def->pixel) && def->pixel > 0))
        return gs_error(GS_ERR_INVALID, "msw: pixel %g must be > 0", def->pixel);
    if (!(isfinite(def->blur) && def->blur >= 0))
        return gs_error(GS_ERR_INVALID, "msw: blur %g must be >= 0", def->blur);
    if (!(def->threshold > 0 && def->threshold < 1))
        return gs_error(GS_ERR_INVALID, "msw: threshold %g must be in (0, 1)", def->threshold);
    return GS_OK;
}

gs_status gs_msw_workspace_create(gs_msw_workspace **out)
{
    if (!out)
        return gs_error(GS_ERR_INVALID, "msw: no output pointer");
    *out = calloc(1, sizeof **out);
    return *out ? GS_OK : gs_error(GS_ERR_NOMEM, "msw: cannot allocate a workspace");
}

void gs_msw_workspace_free(gs_msw_workspace *ws)
{
    if (!ws)
        return;
    free(ws->field.values);
    free(ws->field.mask);
    free(ws->tmp);
    free(ws->kernel);
    free(ws->fx);
    free(ws->rowp);
    free(ws);
}

const gs_scalar_field *gs_msw_field(const gs_msw_workspace *ws)
{
    return ws && ws->valid ? &ws->field : NULL;
}

static gs_status grow(void *p, size_t *cap, size_t n, size_t size)
{
    if (n <= *cap)
        return GS_OK;
    if (!gs_array_resize(p, n, size))
        return gs_error(GS_ERR_NOMEM, "msw: cannot allocate %zu elements", n);
    *cap = n;
    return GS_OK;
}

/*
 * Exact area of the disk (centre origin, radius r) inside the column a <= X <= b (a, b already
 * clamped to [-r, r], F(a) = fa, F(b) = fb) and 0 <= Y <= h, for h >= 0. Above |X| = w =
 * sqrt(r^2 - h^2) the chord lies below h, so the integrand is min(h, sqrt(r^2 - X^2)): h on
 * [-w, w] and the circle outside it; w and F(w) depend on h only, which lets one disk share them
 * between all its columns.
 */
static double column_area(double a, double b, double fa, double fb, double h, double w, double fw)
{
    if (w <= 0) /* h >= r: the whole half column */
        return fb - fa;
    double area = h * fmax(0.0, fmin(b, w) - fmax(a, -w));
    if (b > w) /* right part [max(a,w), b] */
        area += fb - (a > w ? fa : fw);
    if (a < -w) /* left part [a, min(b,-w)] */
        area += (b < -w ? fb : -fw) - fa;
    return area;
}

static gs_status rasterise_disk(gs_msw_workspace *ws, double cx, double cy, double r)
{
    gs_scalar_field *f = &ws->field;
    long nx = (long)f->nx, ny = (long)f->ny;
    long i0 = (long)floor((cx - r) / f->dx), i1 = (long)floor((cx + r) / f->dx);
    long j0 = (long)floor((cy - r) / f->dy), j1 = (long)floor((cy + r) / f->dy);
    i0 = i0 < 0 ? 0 : i0;
    j0 = j0 < 0 ? 0 : j0;
    i1 = i1 >= nx ? nx - 1 : i1;
    j1 = j1 >= ny ? ny - 1 : j1;
    if (i0 > i1 || j0 > j1)
        return GS_OK;
    size_t ncol = (size_t)(i1 - i0 + 1), nrow = (size_t)(j1 - j0 + 1);
    gs_status s =
        grow(&ws->fx, &ws->disk_capacity, 2 * (ncol + 1) + 3 * (nrow + 1), sizeof(double));
    if (s)
        return s;
    double *xb = ws->fx, *fxb = xb + ncol + 1;
    double *yb = fxb + ncol + 1, *wb = yb + nrow + 1, *fwb = wb + nrow + 1;
    for (size_t k = 0; k <= ncol; k++) {
        xb[k] = fmax(-r, fmin(r, (double)(i0 + (long)k) * f->dx - cx));
        fxb[k] = gs_raster_half_disk_primitive(xb[k], r);
    }
    for (size_t m = 0; m <= nrow; m++) {
        yb[m] = (double)(j0 + (long)m) * f->dy - cy;
        double h = fabs(yb[m]);
        wb[m] = h < r ? sqrt(r * r - h * h) : 0.0;
        /* F(w) with asin(w/r) = acos(h/r) for h >= 0. */
        fwb[m] = wb[m] > 0 ? 0.5 * (wb[m] * h + r * r * acos(h / r)) : 0.0;
    }
    double inv = 1.0 / (f->dx * f->dy);
    for (size_t k = 0; k < ncol; k++) {
        double a = xb[k], b = xb[k + 1], fa = fxb[k], fb = fxb[k + 1];
        if (b <= a)
            continue;
        double *col = f->values + (size_t)j0 * f->nx + (size_t)(i0 + (long)k);
        double below = 0;
        for (size_t m = 0; m <= nrow; m++) {
            double p = column_area(a, b, fa, fb, fabs(yb[m]), wb[m], fwb[m]);
            p = yb[m] < 0 ? -p : p;
            if (m > 0)
                col[(m - 1) * f->nx] += (p - below) * inv;
            below = p;
        }
    }
    return GS_OK;
}

/* Rows: in -> out. The interior loop has no index arithmetic; the ends reflect. */
static void blur_rows(const double *in, double *out, size_t nx, size_t ny, const double *g, long h)
{
    long n = (long)nx;
    for (size_t j = 0; j < ny; j++) {
        const double *a = in + j * nx;
        double *o = out + j * nx;
        for (long i = 0; i < n; i++) {
            double v = 0;
            if (i >= h && i + h < n) {
                const double *p = a + i - h;
                for (long k = 0; k <= 2 * h; k++)
                    v += g[k] * p[k];
            } else {
                for (long k = -h; k <= h; k++)
                    v += g[k + h] * a[gs_raster_reflect(i + k, n)];
            }
            o[i] = v;
        }
    }
}

/* Columns: in -> out, a whole row at a time so the inner loop runs along memory. */
static void blur_columns(const double *in, double *out, size_t nx, size_t ny, const double *g,
                         long h)
{
    long n = (long)ny;
    for (long j = 0; j < n; j++) {
        double *o = out + (size_t)j * nx;
        memset(o, 0, nx * sizeof *o);
        for (long k = -h; k <= h; k++) {
            const double *a = in + gs_raster_reflect(j + k, n) * nx;
            double w = g[k + h];
            for (size_t i = 0; i < nx; i++)
                o[i] += w * a[i];
        }
    }
}

gs_status gs_msw_compute(gs_msw_workspace *ws, const gs_msw_def *def, const gs_snapshot *snap,
                         gs_msw_result *out)
{
    if (!ws || !out)
        return gs_error(GS_ERR_INVALID, "msw: no workspace or result");
    gs_status s = gs_msw_def_check(def);
    if (!s)
        s = gs_analysis_check_snapshot(snap, GS_SPECIES_C, "msw");
    if (s)
        return s;
    ws->valid = 0;
    gs_scalar_field *f = &ws->field;
    f->nx = gs_raster_cells_along(snap->lx, def->pixel);
    f->ny = gs_raster_cells_along(snap->ly, def->pixel);
    f->dx = snap->lx / (double)f->nx;
    f->dy = snap->ly / (double)f->ny;
    f->x0 = f->y0 = 0;
    f->threshold = def->threshold;
    size_t np = f->nx * f->ny, cap = ws->capacity;
    if (np / f->nx != f->ny)
        return gs_error(GS_ERR_INVALID, "msw: grid %zu x %zu is too large", f->nx, f->ny);
    if (np > cap) {
        size_t c = cap;
        s = grow(&f->values, &c, np, sizeof(double));
        c = cap;
        if (!s)
            s = grow(&ws->tmp, &c, np, sizeof(double));
        c = cap;
        if (!s)
            s = grow(&f->mask, &c, np, sizeof(uint8_t));
        if (s)
            return s;
        ws->capacity = np;
    }
    memset(ws->tmp, 0, np * sizeof(double));
    /* Rasterise into tmp (as `values` for rasterise_disk), then blur tmp -> values. */
    double *values = f->values;
    f->values = ws->tmp;
    for (size_t i = 0; i < snap->n && !s; i++)
        if (snap->species[i] == GS_SPECIES_C)
            s = rasterise_disk(ws, snap->x[i], snap->y[i], snap->radius[i]);
    f->values = values;
    if (s)
        return s;
    /* Overlapping input disks can sum above 1; coverage is a fraction. */
    for (size_t p = 0; p < np; p++)
        ws->tmp[p] = fmin(ws->tmp[p], 1.0);
    long hx, hy;
    if ((s = gs_raster_kernel(def->blur / f->dx, &ws->kernel, &ws->kernel_capacity, &hx, "msw")))
        return s;
    blur_rows(ws->tmp, f->values, f->nx, f->ny, ws->kernel, hx);
    if ((s = gs_raster_kernel(def->blur / f->dy, &ws->kernel, &ws->kernel_capacity, &hy, "msw")))
        return s;
    memcpy(ws->tmp, f->values, np * sizeof(double));
    blur_columns(ws->tmp, f->values, f->nx, f->ny, ws->kernel, hy);

    size_t runs = 0, width = 0;
    for (size_t j = 0; j < f->ny; j++) {
        int inside = 0;
        for (size_t i = 0; i < f->nx; i++) {
            size_t p = j * f->nx + i;
            uint8_t m = f->values[p] > def->threshold;
            f->mask[p] = m;
            width += m;
            runs += m && !inside;
            inside = m;
        }
    }
    out->domains = runs;
    out->width_sum = (double)width * f->dx;
    out->msw = runs ? out->width_sum / (double)runs : 0.0;
    ws->valid = 1;
    return GS_OK;
}
