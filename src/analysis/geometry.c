#include "analysis/geometry.h"

#include <math.h>
#include <stdlib.h>

double gs_geom_polygon_area(size_t n, const double *x, const double *y)
{
    double a = 0;
    for (size_t i = 0, j = n - 1; i < n; j = i++)
        a += x[j] * y[i] - x[i] * y[j];
    return 0.5 * a;
}

/* The circular sectors of a polygon's pieces outside the disk, summed with few atan2 calls:
 * consecutive pieces turning counter-clockwise by less than pi each are chained as complex
 * rotations (dot, cross) and one atan2 gives their total while it stays below pi. atan2 was
 * the largest part of the available area's time. */
typedef struct sector_sum {
    double re, im; /* the chained rotation; im == 0: none */
    double angle;  /* closed chains */
} sector_sum;

static void sector_close(sector_sum *s)
{
    if (s->im != 0)
        s->angle += atan2(s->im, s->re);
    s->re = 1;
    s->im = 0;
}

static void sector_add(sector_sum *s, double dot, double cross)
{
    if (!(cross > 0)) {
        /* Clockwise or straight (a polygon around a point outside it): on its own. */
        s->angle += atan2(cross, dot);
        return;
    }
    if (s->im != 0) {
        double re = s->re * dot - s->im * cross, im = s->re * cross + s->im * dot;
        double size = re * re + im * im;
        if (im > 0 && size < 1e200 && size > 1e-200) {
            s->re = re;
            s->im = im;
            return;
        }
        sector_close(s);
    }
    s->re = dot;
    s->im = cross;
}

/* Area of (disk of radius r at the origin) inside the triangle (origin, p, q), signed: the
 * triangle parts of the pieces of pq inside the circle; the pieces outside go to `sectors`.
 * The edge is cut where it crosses the circle. Summed over the edges of a polygon this is the
 * exact disk/polygon overlap (the triangles and sectors telescope). */
static double disk_triangle(double px, double py, double qx, double qy, double r,
                            sector_sum *sectors)
{
    double rr = r * r, pp = px * px + py * py, qq = qx * qx + qy * qy;
    /* Both ends inside: so is the whole edge (the disk is convex). */
    if (pp <= rr && qq <= rr)
        return 0.5 * (px * qy - py * qx);
    double dx = qx - px, dy = qy - py;
    double a = dx * dx + dy * dy, b = px * dx + py * dy, c = pp - rr;
    double t[4] = {0, 0, 0, 1};
    size_t nt = 1;
    double disc = b * b - a * c;
    if (a > 0 && disc > 0) {
        double s = sqrt(disc);
        double t1 = (-b - s) / a, t2 = (-b + s) / a;
        if (t1 > 0 && t1 < 1)
            t[nt++] = t1;
        if (t2 > 0 && t2 < 1)
            t[nt++] = t2;
    }
    t[nt++] = 1;
    double area = 0;
    for (size_t k = 0; k + 1 < nt; k++) {
        double ux = px + t[k] * dx, uy = py + t[k] * dy;
        double vx = px + t[k + 1] * dx, vy = py + t[k + 1] * dy;
        double tm = 0.5 * (t[k] + t[k + 1]);
        double mx = px + tm * dx, my = py + tm * dy;
        double cross = ux * vy - uy * vx;
        if (mx * mx + my * my <= rr)
            area += 0.5 * cross;
        else
            sector_add(sectors, ux * vx + uy * vy, cross);
    }
    return area;
}

double gs_geom_disk_polygon_area(double cx, double cy, double r, size_t n, const double *x,
                                 const double *y)
{
    double a = 0;
    sector_sum sectors = {1, 0, 0};
    for (size_t i = 0, j = n - 1; i < n; j = i++)
        a += disk_triangle(x[j] - cx, y[j] - cy, x[i] - cx, y[i] - cy, r, &sectors);
    sector_close(&sectors);
    return a + 0.5 * r * r * sectors.angle;
}

/* One Sutherland-Hodgman pass against the half-plane s * (coord - c) <= 0 along axis `ax`. */
static size_t clip_half(size_t n, const double *x, const double *y, int ax, double c, double s,
                        double *ox, double *oy)
{
    size_t m = 0;
    for (size_t i = 0; i < n; i++) {
        size_t j = (i + 1) % n;
        double di = s * ((ax ? y[i] : x[i]) - c), dj = s * ((ax ? y[j] : x[j]) - c);
        if (di <= 0) {
            ox[m] = x[i];
            oy[m++] = y[i];
        }
        if ((di < 0 && dj > 0) || (di > 0 && dj < 0)) {
            double t = di / (di - dj);
            ox[m] = x[i] + t * (x[j] - x[i]);
            oy[m] = y[i] + t * (y[j] - y[i]);
            /* Put the new vertex exactly on the wall, so cells tile the box without gaps. */
            if (ax)
                oy[m] = c;
            else
                ox[m] = c;
            m++;
        }
    }
    return m;
}

size_t gs_geom_clip_rect(size_t n, const double *x, const double *y, double x0, double y0,
                         double x1, double y1, double *ox, double *oy)
{
    int inside = 1;
    for (size_t i = 0; i < n && inside; i++)
        inside = x[i] >= x0 && x[i] <= x1 && y[i] >= y0 && y[i] <= y1;
    if (inside) {
        for (size_t i = 0; i < n; i++) {
            ox[i] = x[i];
            oy[i] = y[i];
        }
        return n;
    }
    /* Ping-pong between the output and a scratch copy on the stack for small cells. */
    double bx[2][64], by[2][64];
    double *hx[2], *hy[2];
    double *heap = NULL;
    if (n + 4 > 64) {
        heap = malloc(4 * (n + 4) * sizeof(double));
        if (!heap)
            return 0;
        hx[0] = heap, hy[0] = heap + (n + 4), hx[1] = heap + 2 * (n + 4),
        hy[1] = heap + 3 * (n + 4);
    } else {
        hx[0] = bx[0], hy[0] = by[0], hx[1] = bx[1], hy[1] = by[1];
    }
    size_t m = clip_half(n, x, y, 0, x0, -1, hx[0], hy[0]);
    m = clip_half(m, hx[0], hy[0], 0, x1, 1, hx[1], hy[1]);
    m = clip_half(m, hx[1], hy[1], 1, y0, -1, hx[0], hy[0]);
    m = clip_half(m, hx[0], hy[0], 1, y1, 1, ox, oy);
    free(heap);
    return m < 3 ? 0 : m;
}

typedef struct hull_point {
    double x, y;
    size_t id;
} hull_point;

static int before(const hull_point *a, const hull_point *b)
{
    if (a->x != b->x)
        return a->x < b->x;
    if (a->y != b->y)
        return a->y < b->y;
    return a->id < b->id;
}

/* Bottom-up merge sort by (x, y, index), a total order, so the result is qsort's; the points
 * are sorted by value with the comparison inline, ~4x faster than qsort on indices with a
 * comparator reading through them (the sort was most of the hull's time). */
static hull_point *sort_points(hull_point *a, hull_point *tmp, size_t n)
{
    for (size_t w = 1; w < n; w *= 2) {
        for (size_t lo = 0; lo < n; lo += 2 * w) {
            size_t mid = lo + w < n ? lo + w : n, hi = lo + 2 * w < n ? lo + 2 * w : n;
            size_t i = lo, j = mid, k = lo;
            while (i < mid && j < hi)
                tmp[k++] = before(&a[j], &a[i]) ? a[j++] : a[i++];
            while (i < mid)
                tmp[k++] = a[i++];
            while (j < hi)
                tmp[k++] = a[j++];
        }
        hull_point *t = a;
        a = tmp;
        tmp = t;
    }
    return a;
}

static double cross3(const double *x, const double *y, size_t o, size_t a, size_t b)
{
    return (x[a] - x[o]) * (y[b] - y[o]) - (y[a] - y[o]) * (x[b] - x[o]);
}

/* Andrew's monotone chain, keeping collinear boundary points: their Voronoi cells are
 * unbounded too. A point is popped only when it is clearly inside (relative tolerance). */
void gs_geom_hull_flags(size_t n, const double *x, const double *y, size_t *order, uint8_t *on_hull)
{
    for (size_t k = 0; k < n; k++) {
        order[k] = k;
        on_hull[k] = 0;
    }
    if (n < 3) {
        for (size_t k = 0; k < n; k++)
            on_hull[k] = 1;
        return;
    }
    /* The points sorted, twice n of them for the merge, then the chain's stack. */
    hull_point *pts = malloc(2 * n * sizeof *pts);
    size_t *stack = malloc(2 * n * sizeof *stack);
    if (!pts || !stack) {
        free(pts);
        free(stack);
        for (size_t k = 0; k < n; k++)
            on_hull[k] = 1; /* conservative: discard rather than mis-measure */
        return;
    }
    for (size_t k = 0; k < n; k++)
        pts[k] = (hull_point){x[k], y[k], k};
    hull_point *sorted = sort_points(pts, pts + n, n);
    for (size_t k = 0; k < n; k++)
        order[k] = sorted[k].id;
    free(pts);
    double span = fmax(x[order[n - 1]] - x[order[0]], 0);
    for (size_t k = 0; k < n; k++)
        span = fmax(span, fabs(y[k] - y[order[0]]));
    double tol = 1e-12 * span * span;
    /* Lower then upper chain. */
    for (int pass = 0; pass < 2; pass++) {
        size_t top = 0;
        for (size_t q = 0; q < n; q++) {
            size_t k = pass ? order[n - 1 - q] : order[q];
            while (top >= 2 && cross3(x, y, stack[top - 2], stack[top - 1], k) < -tol)
                top--;
            stack[top++] = k;
        }
        for (size_t q = 0; q < top; q++)
            on_hull[stack[q]] = 1;
    }
    free(stack);
}
