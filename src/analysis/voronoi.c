#include "granseg/voronoi.h"

#include <libqhull_r/libqhull_r.h>
#include <math.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/check.h"
#include "analysis/geometry.h"
#include "analysis/voronoi_internal.h"

gs_status gs_voronoi_create(gs_voronoi **out)
{
    if (!out)
        return gs_error(GS_ERR_INVALID, "voronoi: no output pointer");
    *out = calloc(1, sizeof **out);
    if (!*out)
        return gs_error(GS_ERR_NOMEM, "voronoi: cannot allocate a workspace");
    /* Once per workspace: qhull's short memory lives from one diagram to the next. */
    qh_zero(&(*out)->qh, stderr);
    return GS_OK;
}

void gs_voronoi_free(gs_voronoi *v)
{
    if (!v)
        return;
    int curlong, totlong;
    qh_memfreeshort(&v->qh, &curlong, &totlong);
    void *arrays[] = {v->sx,        v->sy,       v->sw,
                      v->particle,  v->lifted,   v->cx,
                      v->cy,        v->tri,      v->tangle,
                      v->inc,       v->first,    v->off,
                      v->vx,        v->vy,       v->area,
                      v->on_hull,   v->order,    v->cells.offsets,
                      v->cells.vx,  v->cells.vy, v->cells.particle,
                      v->cells.rho, v->in_x,     v->in_y,
                      v->in_w};
    for (size_t k = 0; k < sizeof arrays / sizeof arrays[0]; k++)
        free(arrays[k]);
    free(v);
}

gs_status gs_voronoi_grow(void *pp, size_t n, size_t size)
{
    void **p = pp;
    void *q = realloc(*p, (n ? n : 1) * size);
    if (!q)
        return gs_error(GS_ERR_NOMEM, "voronoi: cannot allocate %zu elements", n);
    *p = q;
    return GS_OK;
}

static gs_status reserve_sites(gs_voronoi *v, size_t n)
{
    if (n <= v->site_cap)
        return GS_OK;
    gs_status s = GS_OK;
    void *arrays[] = {&v->sx,  &v->sy,   &v->sw,      &v->particle, &v->first,
                      &v->off, &v->area, &v->on_hull, &v->order};
    size_t sizes[] = {sizeof(double), sizeof(double), sizeof(double), sizeof(size_t),
                      sizeof(size_t), sizeof(size_t), sizeof(double), 1,
                      sizeof(size_t)};
    for (size_t k = 0; k < sizeof sizes / sizeof sizes[0] && !s; k++)
        s = gs_voronoi_grow(arrays[k], n + 1, sizes[k]);
    if (s)
        return s;
    s = gs_voronoi_grow(&v->lifted, 3 * (n + GS_VOR_SENTINELS), sizeof(coordT));
    if (s)
        return s;
    v->site_cap = n;
    return GS_OK;
}

/* Power centre of sites a, b, c: the point of equal power |p - s|^2 - w to all three, solved
 * relative to a so that nearby sites far from the origin keep their digits. */
static int power_centre(const double *x, const double *y, const double *w, int a, int b, int c,
                        double *px, double *py)
{
    double bx = x[b] - x[a], by = y[b] - y[a], cx = x[c] - x[a], cy = y[c] - y[a];
    double rb = 0.5 * (bx * bx + by * by - (w[b] - w[a]));
    double rc = 0.5 * (cx * cx + cy * cy - (w[c] - w[a]));
    double det = bx * cy - by * cx;
    double scale = (bx * bx + by * by) * (cx * cx + cy * cy);
    if (!(fabs(det) * fabs(det) > 1e-24 * scale))
        return 0;
    *px = x[a] + (rb * cy - rc * by) / det;
    *py = y[a] + (bx * rc - cx * rb) / det;
    return 1;
}

/* A monotone function of atan2(dy, dx) in [0, 4) that needs no trigonometry. */
static double pseudo_angle(double dx, double dy)
{
    double p = dx / (fabs(dx) + fabs(dy));
    return dy < 0 ? 3 + p : 1 - p;
}

/* Sorts incidences of one site by the angle of their triangle's centroid about the site; the
 * triangles of a fan occupy disjoint angular sectors, so this is the order of the cell's
 * vertices. Fans are short (about 6), so insertion sort. */
static void sort_fan(size_t *idx, double *key, size_t m)
{
    for (size_t i = 1; i < m; i++) {
        size_t id = idx[i];
        double k = key[i];
        size_t j = i;
        for (; j > 0 && key[j - 1] > k; j--) {
            idx[j] = idx[j - 1];
            key[j] = key[j - 1];
        }
        idx[j] = id;
        key[j] = k;
    }
}

static gs_status check_sites(size_t n, const double *x, const double *y, const double *w, double lx,
                             double ly)
{
    if (n == 0)
        return gs_error(GS_ERR_INVALID, "voronoi: no sites");
    if (!x || !y)
        return gs_error(GS_ERR_INVALID, "voronoi: no positions");
    if (!(isfinite(lx) && isfinite(ly) && lx > 0 && ly > 0))
        return gs_error(GS_ERR_INVALID, "voronoi: box %g x %g is not positive and finite", lx, ly);
    double size = fmax(lx, ly);
    for (size_t i = 0; i < n; i++) {
        if (!(isfinite(x[i]) && isfinite(y[i])))
            return gs_error(GS_ERR_INVALID, "voronoi: site %zu at (%g, %g)", i, x[i], y[i]);
        if (w && !(isfinite(w[i]) && w[i] >= 0 && w[i] <= size * size))
            return gs_error(GS_ERR_INVALID, "voronoi: site %zu has weight %g", i, w[i]);
        if (x[i] < -size || x[i] > lx + size || y[i] < -size || y[i] > ly + size)
            return gs_error(GS_ERR_INVALID, "voronoi: site %zu at (%g, %g) is far outside the box",
                            i, x[i], y[i]);
    }
    return GS_OK;
}

/* The steps of qh_new_qhull (user_r.c) without two: qh_memcheck, which walks qhull's free lists
 * (every facet of the previous diagram, kept for reuse: ~4 % of the whole measure), and
 * qh_prepare_output, which only marks the "good" facets of qhull's own output. qhull reports
 * errors by longjmp to qh->errexit, hence the setjmp here. */
static int build_hull(qhT *qh, int n, coordT *points)
{
    /* QJ (joggled input) instead of Qt (merged, then triangulated facets): no facet merging, a
     * third faster here. The joggle only chooses among equivalent triangulations of cocircular
     * sites; cell vertices are computed from the unjoggled sites, so lattices stay exact. */
    char flags[] = "qhull QJ";
    qh_initqhull_start(qh, NULL, NULL, stderr);
    int code = setjmp(qh->errexit);
    if (!code) {
        qh->NOerrexit = False;
        qh_initflags(qh, flags);
        qh_init_B(qh, points, n, 3, False);
        qh_qhull(qh);
        qh_check_output(qh);
    }
    qh->NOerrexit = True;
    return code;
}

/*
 * The diagram comes from the lower convex hull of the sites lifted to z = x^2 + y^2 - w (the
 * regular triangulation; with equal weights, Delaunay). Coordinates are centred on the box and
 * scaled by 1/max(lx, ly) for qhull. Eight sentinel sites on a circle of radius 4 (scaled)
 * make every real cell bounded; they change nothing inside the box, because the bisector of a
 * site in the box and a sentinel lies at least (4 - 0.71)/2 - 0.15 > 1.12 (the box diagonal)
 * from the site. Each cell is the fan of lower facets around its site, clipped to the box.
 */
gs_status gs_voronoi_power(gs_voronoi *v, size_t n, const double *x, const double *y,
                           const double *w, double lx, double ly)
{
    if (!v)
        return gs_error(GS_ERR_INVALID, "voronoi: no workspace");
    gs_status s = check_sites(n, x, y, w, lx, ly);
    if (!s)
        s = reserve_sites(v, n);
    if (s)
        return s;
    if (n > (size_t)INT32_MAX - GS_VOR_SENTINELS)
        return gs_error(GS_ERR_INVALID, "voronoi: %zu sites are too many", n);
    v->n = n;
    v->lx = lx;
    v->ly = ly;
    v->plain = 1;
    double scale = 1.0 / fmax(lx, ly), ox = 0.5 * lx, oy = 0.5 * ly;
    size_t total = n + GS_VOR_SENTINELS;
    /* Scaled sites (and weights) are kept in the lifted buffer's neighbours below. */
    double *px = malloc(3 * total * sizeof(double));
    if (!px)
        return gs_error(GS_ERR_NOMEM, "voronoi: cannot allocate %zu sites", total);
    double *py = px + total, *pw = py + total;
    for (size_t i = 0; i < n; i++) {
        v->sx[i] = x[i];
        v->sy[i] = y[i];
        v->sw[i] = w ? w[i] : 0.0;
        if (v->sw[i] != v->sw[0])
            v->plain = 0;
        px[i] = (x[i] - ox) * scale;
        py[i] = (y[i] - oy) * scale;
        pw[i] = v->sw[i] * scale * scale;
    }
    for (size_t k = 0; k < GS_VOR_SENTINELS; k++) {
        double a = 2.0 * M_PI * ((double)k + 0.5) / GS_VOR_SENTINELS;
        px[n + k] = 4.0 * cos(a);
        py[n + k] = 4.0 * sin(a);
        pw[n + k] = 0.0;
    }
    for (size_t i = 0; i < total; i++) {
        v->lifted[3 * i] = px[i];
        v->lifted[3 * i + 1] = py[i];
        v->lifted[3 * i + 2] = px[i] * px[i] + py[i] * py[i] - pw[i];
    }

    qhT *qh = &v->qh;
    int exitcode = build_hull(qh, (int)total, v->lifted);
    if (exitcode) {
        /* After an error the short memory may be inconsistent: give it all back, so that the
         * next call sets qhull's allocator up afresh. */
        qh_freeqhull(qh, !qh_ALL);
        int curlong, totlong;
        qh_memfreeshort(qh, &curlong, &totlong);
        free(px);
        return gs_error(GS_ERR_NUMERIC, "voronoi: qhull failed (code %d) on %zu sites", exitcode,
                        n);
    }
    /* Lower facets: triangles of the regular triangulation. */
    size_t nf = 0;
    facetT *facet;
    vertexT *vertex, **vertexp;
    FORALLfacets
    {
        if (facet->normal[2] < 0)
            nf++;
    }
    if (nf > v->facet_cap) {
        s = gs_voronoi_grow(&v->cx, nf, sizeof(double));
        if (!s)
            s = gs_voronoi_grow(&v->cy, nf, sizeof(double));
        if (!s)
            s = gs_voronoi_grow(&v->tri, 3 * nf, sizeof(int));
        if (!s)
            v->facet_cap = nf;
    }
    if (!s && 3 * nf > v->inc_cap) {
        s = gs_voronoi_grow(&v->inc, 3 * nf, sizeof(size_t));
        if (!s)
            s = gs_voronoi_grow(&v->tangle, 3 * nf, sizeof(double));
        if (!s)
            v->inc_cap = 3 * nf;
    }
    size_t f = 0;
    for (facet = qh->facet_list; !s && facet && facet->next; facet = facet->next) {
        if (!(facet->normal[2] < 0))
            continue;
        int k = 0;
        FOREACHvertex_(facet->vertices)
        {
            if (k < 3)
                v->tri[3 * f + (size_t)k] = qh_pointid(qh, vertex->point);
            k++;
        }
        if (k != 3) {
            s = gs_error(GS_ERR_NUMERIC, "voronoi: qhull gave a facet of %d vertices", k);
            break;
        }
        int a = v->tri[3 * f], b = v->tri[3 * f + 1], c = v->tri[3 * f + 2];
        if (!power_centre(px, py, pw, a, b, c, &v->cx[f], &v->cy[f])) {
            /* Sliver: the facet's plane z = ax + by + c has its centre at -(a, b)/2. */
            v->cx[f] = -0.5 * facet->normal[0] / facet->normal[2];
            v->cy[f] = -0.5 * facet->normal[1] / facet->normal[2];
        }
        f++;
    }
    /* qh_ALL returns every facet and set to qhull's free lists and keeps its buffers for the
     * next call (qh_init_B sets the allocator up only once); freeing the buffers instead made
     * each call fault in ~150 fresh pages, a third of qhull's time on this VM. */
    qh_freeqhull(qh, qh_ALL);
    if (s) {
        free(px);
        return s;
    }

    /* Incidences per real site, in CSR form. */
    memset(v->first, 0, (n + 1) * sizeof(size_t));
    for (size_t k = 0; k < 3 * nf; k++)
        if ((size_t)v->tri[k] < n)
            v->first[v->tri[k] + 1]++;
    for (size_t i = 0; i < n; i++)
        v->first[i + 1] += v->first[i];
    size_t max_fan = 0, n_inc = v->first[n];
    for (size_t i = 0; i < n; i++)
        if (v->first[i + 1] - v->first[i] > max_fan)
            max_fan = v->first[i + 1] - v->first[i];
    /* `off` is used as a fill cursor, then rebuilt as vertex offsets. */
    memcpy(v->off, v->first, (n + 1) * sizeof(size_t));
    for (size_t t = 0; t < nf; t++)
        for (int k = 0; k < 3; k++) {
            size_t i = (size_t)v->tri[3 * t + (size_t)k];
            if (i >= n)
                continue;
            size_t slot = v->off[i]++;
            v->inc[slot] = t;
            double gx = (px[v->tri[3 * t]] + px[v->tri[3 * t + 1]] + px[v->tri[3 * t + 2]]) / 3;
            double gy = (py[v->tri[3 * t]] + py[v->tri[3 * t + 1]] + py[v->tri[3 * t + 2]]) / 3;
            v->tangle[slot] = pseudo_angle(gx - px[i], gy - py[i]);
        }
    if (n_inc + 4 * n > v->vert_cap) {
        s = gs_voronoi_grow(&v->vx, n_inc + 4 * n, sizeof(double));
        if (!s)
            s = gs_voronoi_grow(&v->vy, n_inc + 4 * n, sizeof(double));
        if (s) {
            free(px);
            return s;
        }
        v->vert_cap = n_inc + 4 * n;
    }
    double *fanx = malloc(2 * (max_fan + 1) * sizeof(double));
    if (!fanx) {
        free(px);
        return gs_error(GS_ERR_NOMEM, "voronoi: cannot allocate a fan of %zu", max_fan);
    }
    double *fany = fanx + max_fan + 1;
    double x1 = (lx - ox) * scale, y1 = (ly - oy) * scale;
    size_t used = 0;
    for (size_t i = 0; i < n; i++) {
        size_t b = v->first[i], m = v->first[i + 1] - b;
        sort_fan(v->inc + b, v->tangle + b, m);
        for (size_t k = 0; k < m; k++) {
            fanx[k] = v->cx[v->inc[b + k]];
            fany[k] = v->cy[v->inc[b + k]];
        }
        v->off[i] = used;
        size_t c =
            m >= 3 ? gs_geom_clip_rect(m, fanx, fany, -x1, -y1, x1, y1, v->vx + used, v->vy + used)
                   : 0;
        double a = 0;
        for (size_t k = 0; k < c; k++) {
            v->vx[used + k] = v->vx[used + k] / scale + ox;
            v->vy[used + k] = v->vy[used + k] / scale + oy;
        }
        if (c)
            a = gs_geom_polygon_area(c, v->vx + used, v->vy + used);
        v->area[i] = a > 0 ? a : 0;
        used += c;
    }
    v->off[n] = used;
    free(fanx);
    free(px);
    return GS_OK;
}

size_t gs_voronoi_site_count(const gs_voronoi *v)
{
    return v ? v->n : 0;
}

size_t gs_voronoi_cell(const gs_voronoi *v, size_t i, const double **px, const double **py)
{
    if (!v || i >= v->n)
        return 0;
    if (px)
        *px = v->vx + v->off[i];
    if (py)
        *py = v->vy + v->off[i];
    return v->off[i + 1] - v->off[i];
}

double gs_voronoi_cell_area(const gs_voronoi *v, size_t i)
{
    return v && i < v->n ? v->area[i] : 0.0;
}

size_t gs_voronoi_site_particle(const gs_voronoi *v, size_t i)
{
    return v->particle[i];
}
