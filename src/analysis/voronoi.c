#include "granseg/voronoi.h"

#include <libqhull_r/libqhull_r.h>
#include <math.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/check.h"
#include "analysis/geometry.h"
#include "analysis/voronoi_internal.h"
#include "granseg/array.h"
#include "granseg/clock.h"

/* One diagram in this many is built the way that has been slower, to follow the machine's
 * load (see choose_halves). */
#define GS_VOR_PROBE 16

gs_status gs_voronoi_create(gs_voronoi **out)
{
    if (!out)
        return gs_error(GS_ERR_INVALID, "voronoi: no output pointer");
    *out = calloc(1, sizeof **out);
    if (!*out)
        return gs_error(GS_ERR_NOMEM, "voronoi: cannot allocate a workspace");
    /* Once per workspace: qhull's short memory lives from one diagram to the next. */
    for (int p = 0; p < 2; p++)
        qh_zero(&(*out)->part[p].qh, stderr);
    (*out)->threads = 2;
    pthread_mutex_init(&(*out)->lock, NULL);
    pthread_cond_init(&(*out)->wake, NULL);
    pthread_cond_init(&(*out)->done, NULL);
    return GS_OK;
}

void gs_voronoi_free(gs_voronoi *v)
{
    if (!v)
        return;
    if (v->helper > 0) {
        pthread_mutex_lock(&v->lock);
        v->quit = 1;
        pthread_cond_signal(&v->wake);
        pthread_mutex_unlock(&v->lock);
        pthread_join(v->thread, NULL);
    }
    pthread_mutex_destroy(&v->lock);
    pthread_cond_destroy(&v->wake);
    pthread_cond_destroy(&v->done);
    for (int p = 0; p < 2; p++) {
        gs_vor_part *pt = &v->part[p];
        int curlong, totlong;
        qh_memfreeshort(&pt->qh, &curlong, &totlong);
        void *arrays[] = {pt->ids,  pt->core,   pt->lifted, pt->cx,    pt->cy,
                          pt->tri,  pt->tangle, pt->inc,    pt->first, pt->fanx,
                          pt->fany, pt->off,    pt->vx,     pt->vy,    pt->area};
        for (size_t k = 0; k < sizeof arrays / sizeof arrays[0]; k++)
            free(arrays[k]);
    }
    void *arrays[] = {v->sx,
                      v->sy,
                      v->sw,
                      v->particle,
                      v->px,
                      v->py,
                      v->pw,
                      v->owner,
                      v->where,
                      v->off,
                      v->vx,
                      v->vy,
                      v->area,
                      v->on_hull,
                      v->order,
                      v->cells.offsets,
                      v->cells.vx,
                      v->cells.vy,
                      v->cells.particle,
                      v->cells.rho,
                      v->in_x,
                      v->in_y,
                      v->in_w};
    for (size_t k = 0; k < sizeof arrays / sizeof arrays[0]; k++)
        free(arrays[k]);
    free(v);
}

void gs_voronoi_set_threads(gs_voronoi *v, int threads)
{
    if (v) {
        v->threads = threads > 1 ? 2 : 1;
        v->per_site[0] = v->per_site[1] = 0;
    }
}

gs_status gs_voronoi_grow(void *pp, size_t n, size_t size)
{
    if (!gs_array_resize(pp, n, size))
        return gs_error(GS_ERR_NOMEM, "voronoi: cannot allocate %zu elements", n);
    return GS_OK;
}

static gs_status reserve_sites(gs_voronoi *v, size_t n)
{
    if (n <= v->site_cap)
        return GS_OK;
    gs_status s = GS_OK;
    size_t t = n + GS_VOR_SENTINELS;
    void *arrays[] = {&v->sx,    &v->sy, &v->sw, &v->particle, &v->off,   &v->area, &v->on_hull,
                      &v->order, &v->px, &v->py, &v->pw,       &v->owner, &v->where};
    size_t counts[] = {n, n, n, n, n + 1, n, n, n, t, t, t, n, n};
    size_t sizes[] = {sizeof(double),
                      sizeof(double),
                      sizeof(double),
                      sizeof(size_t),
                      sizeof(size_t),
                      sizeof(double),
                      1,
                      sizeof(size_t),
                      sizeof(double),
                      sizeof(double),
                      sizeof(double),
                      1,
                      sizeof(size_t)};
    for (size_t k = 0; k < sizeof sizes / sizeof sizes[0] && !s; k++)
        s = gs_voronoi_grow(arrays[k], counts[k], sizes[k]);
    if (s)
        return s;
    v->site_cap = n;
    return GS_OK;
}

/* Grows the arrays of one part for its point and core counts. */
static gs_status reserve_part(gs_vor_part *pt, size_t n_ids, size_t n_core)
{
    gs_status s = GS_OK;
    if (n_ids > pt->ids_cap) {
        s = gs_voronoi_grow(&pt->ids, n_ids, sizeof(int));
        if (!s)
            s = gs_voronoi_grow(&pt->lifted, 3 * n_ids, sizeof(coordT));
        if (s)
            return s;
        pt->ids_cap = n_ids;
    }
    if (n_core > pt->core_cap) {
        s = gs_voronoi_grow(&pt->core, n_core, sizeof(size_t));
        if (!s)
            s = gs_voronoi_grow(&pt->first, n_core + 1, sizeof(size_t));
        if (!s)
            s = gs_voronoi_grow(&pt->off, n_core + 1, sizeof(size_t));
        if (!s)
            s = gs_voronoi_grow(&pt->area, n_core, sizeof(double));
        if (s)
            return s;
        pt->core_cap = n_core;
    }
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

/* Lower facets of the part's hull, as triangles of global site ids with their power centres. */
static gs_status part_triangles(const gs_voronoi *v, gs_vor_part *pt, size_t *n_facets)
{
    const double *px = v->px, *py = v->py, *pw = v->pw;
    for (size_t k = 0; k < pt->n_ids; k++) {
        int g = pt->ids[k];
        pt->lifted[3 * k] = px[g];
        pt->lifted[3 * k + 1] = py[g];
        pt->lifted[3 * k + 2] = px[g] * px[g] + py[g] * py[g] - pw[g];
    }
    qhT *qh = &pt->qh;
    int exitcode = build_hull(qh, (int)pt->n_ids, pt->lifted);
    if (exitcode) {
        /* After an error the short memory may be inconsistent: give it all back, so that the
         * next call sets qhull's allocator up afresh. */
        qh_freeqhull(qh, !qh_ALL);
        int curlong, totlong;
        qh_memfreeshort(qh, &curlong, &totlong);
        return gs_error(GS_ERR_NUMERIC, "voronoi: qhull failed (code %d) on %zu sites", exitcode,
                        pt->n_ids - GS_VOR_SENTINELS);
    }
    size_t nf = 0;
    facetT *facet;
    FORALLfacets
    {
        if (facet->normal[2] < 0)
            nf++;
    }
    gs_status s = GS_OK;
    if (nf > pt->facet_cap) {
        s = gs_voronoi_grow(&pt->cx, nf, sizeof(double));
        if (!s)
            s = gs_voronoi_grow(&pt->cy, nf, sizeof(double));
        if (!s)
            s = gs_voronoi_grow(&pt->tri, 3 * nf, sizeof(int));
        if (!s)
            pt->facet_cap = nf;
    }
    if (!s && 3 * nf > pt->inc_cap) {
        s = gs_voronoi_grow(&pt->inc, 3 * nf, sizeof(size_t));
        if (!s)
            s = gs_voronoi_grow(&pt->tangle, 3 * nf, sizeof(double));
        if (!s)
            pt->inc_cap = 3 * nf;
    }
    size_t f = 0;
    for (facet = qh->facet_list; !s && facet && facet->next; facet = facet->next) {
        if (!(facet->normal[2] < 0))
            continue;
        /* by index, not FOREACHvertex_: that macro reads the set's void * slots through a
           vertexT **, an access C's aliasing rules leave undefined */
        int k = qh_setsize(qh, facet->vertices), g[3] = {0, 0, 0};
        for (int i = 0; i < k && i < 3; i++) {
            vertexT *vertex = SETelemt_(facet->vertices, i, vertexT);
            g[i] = pt->ids[qh_pointid(qh, vertex->point)];
        }
        if (k != 3) {
            s = gs_error(GS_ERR_NUMERIC, "voronoi: qhull gave a facet of %d vertices", k);
            break;
        }
        /* Ascending ids: a centre is computed from the same vertex whichever part (and qhull
         * vertex order) produced its triangle, so the halves agree to the bit. */
        int t;
        if (g[0] > g[1])
            t = g[0], g[0] = g[1], g[1] = t;
        if (g[1] > g[2])
            t = g[1], g[1] = g[2], g[2] = t;
        if (g[0] > g[1])
            t = g[0], g[0] = g[1], g[1] = t;
        memcpy(pt->tri + 3 * f, g, sizeof g);
        if (!power_centre(px, py, pw, g[0], g[1], g[2], &pt->cx[f], &pt->cy[f])) {
            /* Sliver: the facet's plane z = ax + by + c has its centre at -(a, b)/2. */
            pt->cx[f] = -0.5 * facet->normal[0] / facet->normal[2];
            pt->cy[f] = -0.5 * facet->normal[1] / facet->normal[2];
        }
        f++;
    }
    /* qh_ALL returns every facet and set to qhull's free lists and keeps its buffers for the
     * next call (qh_init_B sets the allocator up only once); freeing the buffers instead
     * would make each call fault in ~150 fresh pages, a third of qhull's time. */
    qh_freeqhull(qh, qh_ALL);
    *n_facets = nf;
    return s;
}

/* The cells of the part's core sites: the fan of triangles around each, in angular order,
 * clipped to the box. */
static gs_status part_cells(const gs_voronoi *v, gs_vor_part *pt, int p, size_t nf)
{
    const double *px = v->px, *py = v->py;
    size_t n = v->n, nc = pt->n_core;
    memset(pt->first, 0, (nc + 1) * sizeof(size_t));
    for (size_t k = 0; k < 3 * nf; k++) {
        size_t i = (size_t)pt->tri[k];
        if (i < n && v->owner[i] == p)
            pt->first[v->where[i] + 1]++;
    }
    size_t max_fan = 0;
    for (size_t c = 0; c < nc; c++) {
        if (pt->first[c + 1] > max_fan)
            max_fan = pt->first[c + 1];
        pt->first[c + 1] += pt->first[c];
    }
    size_t n_inc = pt->first[nc];
    /* `off` is used as a fill cursor, then rebuilt as vertex offsets. */
    memcpy(pt->off, pt->first, (nc + 1) * sizeof(size_t));
    for (size_t t = 0; t < nf; t++) {
        const int *g = pt->tri + 3 * t;
        double gx = (px[g[0]] + px[g[1]] + px[g[2]]) / 3;
        double gy = (py[g[0]] + py[g[1]] + py[g[2]]) / 3;
        for (int k = 0; k < 3; k++) {
            size_t i = (size_t)g[k];
            if (i >= n || v->owner[i] != p)
                continue;
            size_t slot = pt->off[v->where[i]]++;
            pt->inc[slot] = t;
            pt->tangle[slot] = pseudo_angle(gx - px[i], gy - py[i]);
        }
    }
    gs_status s = GS_OK;
    if (n_inc + 4 * nc > pt->vert_cap) {
        s = gs_voronoi_grow(&pt->vx, n_inc + 4 * nc, sizeof(double));
        if (!s)
            s = gs_voronoi_grow(&pt->vy, n_inc + 4 * nc, sizeof(double));
        if (s)
            return s;
        pt->vert_cap = n_inc + 4 * nc;
    }
    if (max_fan > pt->fan_cap) {
        s = gs_voronoi_grow(&pt->fanx, max_fan, sizeof(double));
        if (!s)
            s = gs_voronoi_grow(&pt->fany, max_fan, sizeof(double));
        if (s)
            return s;
        pt->fan_cap = max_fan;
    }
    double scale = 1.0 / fmax(v->lx, v->ly), ox = 0.5 * v->lx, oy = 0.5 * v->ly;
    double x1 = (v->lx - ox) * scale, y1 = (v->ly - oy) * scale;
    size_t used = 0;
    for (size_t c = 0; c < nc; c++) {
        size_t b = pt->first[c], m = pt->first[c + 1] - b;
        sort_fan(pt->inc + b, pt->tangle + b, m);
        for (size_t k = 0; k < m; k++) {
            pt->fanx[k] = pt->cx[pt->inc[b + k]];
            pt->fany[k] = pt->cy[pt->inc[b + k]];
        }
        pt->off[c] = used;
        double *cvx = pt->vx + used, *cvy = pt->vy + used;
        size_t q =
            m >= 3 ? gs_geom_clip_rect(m, pt->fanx, pt->fany, -x1, -y1, x1, y1, cvx, cvy) : 0;
        for (size_t k = 0; k < q; k++) {
            cvx[k] = cvx[k] / scale + ox;
            cvy[k] = cvy[k] / scale + oy;
        }
        double a = q ? gs_geom_polygon_area(q, cvx, cvy) : 0;
        pt->area[c] = a > 0 ? a : 0;
        used += q;
    }
    pt->off[nc] = used;
    return GS_OK;
}

/* Whether the sites left out of part p (those beyond its halo) leave its cells as they are.
 * A cell of the part contains the true cell (fewer sites, larger cells), and equals it when
 * no left-out site j is nearer in power than the owner i to any of its vertices q: the cell
 * is convex and |q - s_j|^2 - w_j >= |q - s_i|^2 - w_i is a half-plane. The left-out sites
 * lie in a known rectangle, so a vertex farther from it than from its owner passes at once;
 * the few others (cells reaching into a hole) are compared with every left-out site. A
 * vertex beyond a bisector by rounding only (cocircular sites) is let through: it moves the
 * area by the square of a rounding error. */
static int part_is_exact(const gs_voronoi *v, const gs_vor_part *pt, int p)
{
    const double *box = v->left_out[p];
    if (box[0] > box[1])
        return 1;
    const double *qa = v->axis ? pt->vy : pt->vx, *qb = v->axis ? pt->vx : pt->vy;
    const double *sa = v->axis ? v->sy : v->sx;
    double tol = 1e-12 * (v->lx * v->lx + v->ly * v->ly);
    for (size_t c = 0; c < pt->n_core; c++) {
        size_t i = pt->core[c];
        for (size_t k = pt->off[c]; k < pt->off[c + 1]; k++) {
            double dx = pt->vx[k] - v->sx[i], dy = pt->vy[k] - v->sy[i];
            double own = dx * dx + dy * dy - v->sw[i];
            double da = fmax(fmax(box[0] - qa[k], qa[k] - box[1]), 0);
            double db = fmax(fmax(box[2] - qb[k], qb[k] - box[3]), 0);
            if (da * da + db * db - v->wmax >= own)
                continue;
            for (size_t j = 0; j < v->n; j++) {
                if (p == 0 ? sa[j] < v->split + v->halo : sa[j] >= v->split - v->halo)
                    continue;
                double ex = pt->vx[k] - v->sx[j], ey = pt->vy[k] - v->sy[j];
                if (ex * ex + ey * ey - v->sw[j] < own - tol)
                    return 0;
            }
        }
    }
    return 1;
}

static gs_status part_run(gs_voronoi *v, int p, int check)
{
    gs_vor_part *pt = &v->part[p];
    size_t nf = 0;
    gs_status s = part_triangles(v, pt, &nf);
    if (!s)
        s = part_cells(v, pt, p, nf);
    if (!s && check && !part_is_exact(v, pt, p))
        s = GS_ERR_NUMERIC; /* not an error to report: the caller redoes it in one piece */
    return s;
}

/* The helper thread: it builds part 1 when it claims it before the caller does. A caller that
 * finds part 1 still unclaimed after part 0 builds it itself, so a helper that a busy machine
 * leaves waiting for a core costs nothing but the halo. */
static void *helper_main(void *arg)
{
    gs_voronoi *v = arg;
    pthread_mutex_lock(&v->lock);
    while (!v->quit) {
        if (v->pending) {
            v->pending = 0;
            v->running = 1;
            pthread_mutex_unlock(&v->lock);
            gs_status s = part_run(v, 1, 1);
            pthread_mutex_lock(&v->lock);
            v->part[1].status = s;
            v->running = 0;
            pthread_cond_signal(&v->done);
        } else {
            pthread_cond_wait(&v->wake, &v->lock);
        }
    }
    pthread_mutex_unlock(&v->lock);
    return NULL;
}

/* Parts 0 and 1, the second offered to the helper thread (started on first use). */
static gs_status run_halves(gs_voronoi *v)
{
    if (!v->helper)
        v->helper = pthread_create(&v->thread, NULL, helper_main, v) == 0 ? 1 : -1;
    int offered = v->helper > 0;
    if (offered) {
        pthread_mutex_lock(&v->lock);
        v->pending = 1;
        pthread_cond_signal(&v->wake);
        pthread_mutex_unlock(&v->lock);
    }
    gs_status s0 = part_run(v, 0, 1);
    int mine = 1;
    if (offered) {
        pthread_mutex_lock(&v->lock);
        mine = v->pending;
        v->pending = 0;
        while (!mine && v->running)
            pthread_cond_wait(&v->done, &v->lock);
        pthread_mutex_unlock(&v->lock);
    }
    if (mine)
        v->part[1].status = part_run(v, 1, 1);
    return s0 ? s0 : v->part[1].status;
}

/* All sites in part 0. */
static gs_status plan_whole(gs_voronoi *v)
{
    size_t n = v->n;
    gs_vor_part *pt = &v->part[0];
    gs_status s = reserve_part(pt, n + GS_VOR_SENTINELS, n);
    if (s)
        return s;
    for (size_t i = 0; i < n; i++) {
        v->owner[i] = 0;
        v->where[i] = i;
        pt->core[i] = i;
        pt->ids[i] = (int)i;
    }
    for (size_t k = 0; k < GS_VOR_SENTINELS; k++)
        pt->ids[n + k] = (int)(n + k);
    pt->n_core = n;
    pt->n_ids = n + GS_VOR_SENTINELS;
    return GS_OK;
}

/* Two parts on either side of a split across the box's long axis, each with the sites within
 * `halo` beyond the split (and all the sentinels). The split is put in the densest of the
 * bins holding the median (46 % to 54 % of the sites on either side: a cut through a crowd has
 * short Delaunay edges), the halo is 2.5 site spacings of that bin, which holds every neighbour of
 * a cell near the split unless a hole reaches it; part_is_exact tells. Returns 0 when the sites are
 * too lopsided for halves. */
static int plan_halves(gs_voronoi *v)
{
    enum { bins = 64 };
    size_t n = v->n, hist[bins] = {0};
    v->axis = v->lx >= v->ly ? 0 : 1;
    const double *a = v->axis ? v->sy : v->sx, *b = v->axis ? v->sx : v->sy;
    double lo = a[0], hi = a[0];
    for (size_t i = 1; i < n; i++) {
        lo = fmin(lo, a[i]);
        hi = fmax(hi, a[i]);
    }
    double width = (hi - lo) / bins;
    if (!(width > 0))
        return 0;
    for (size_t i = 0; i < n; i++) {
        size_t k = (size_t)((a[i] - lo) / width);
        hist[k < bins ? k : bins - 1]++;
    }
    size_t below = 0, best = 0, best_count = 0;
    for (size_t k = 0; k < bins; below += hist[k++])
        if (below >= 23 * n / 50 && below + hist[k] <= 27 * n / 50 && hist[k] > best_count) {
            best = k;
            best_count = hist[k];
        }
    if (!best_count)
        return 0;
    v->split = lo + ((double)best + 0.5) * width;
    double across = v->axis ? v->lx : v->ly;
    v->halo = 2.5 * sqrt(width * across / (double)best_count);
    size_t count[2] = {0, 0}, core[2] = {0, 0};
    for (size_t i = 0; i < n; i++) {
        count[0] += a[i] < v->split + v->halo;
        count[1] += a[i] >= v->split - v->halo;
        core[a[i] >= v->split]++;
    }
    if (core[0] < n / 4 || core[1] < n / 4)
        return 0;
    for (int p = 0; p < 2; p++)
        if (reserve_part(&v->part[p], count[p] + GS_VOR_SENTINELS, core[p]))
            return 0;
    gs_vor_part *l = &v->part[0], *r = &v->part[1];
    l->n_ids = r->n_ids = l->n_core = r->n_core = 0;
    for (int p = 0; p < 2; p++) {
        v->left_out[p][0] = v->left_out[p][2] = INFINITY;
        v->left_out[p][1] = v->left_out[p][3] = -INFINITY;
    }
    for (size_t i = 0; i < n; i++) {
        int p = a[i] >= v->split;
        gs_vor_part *own = &v->part[p];
        v->owner[i] = (uint8_t)p;
        v->where[i] = own->n_core;
        own->core[own->n_core++] = i;
        int in_l = a[i] < v->split + v->halo, in_r = a[i] >= v->split - v->halo;
        if (in_l)
            l->ids[l->n_ids++] = (int)i;
        if (in_r)
            r->ids[r->n_ids++] = (int)i;
        for (int q = 0; q < 2; q++) {
            if (q ? in_r : in_l)
                continue;
            double *box = v->left_out[q];
            box[0] = fmin(box[0], a[i]);
            box[1] = fmax(box[1], a[i]);
            box[2] = fmin(box[2], b[i]);
            box[3] = fmax(box[3], b[i]);
        }
    }
    for (size_t k = 0; k < GS_VOR_SENTINELS; k++) {
        l->ids[l->n_ids++] = (int)(n + k);
        r->ids[r->n_ids++] = (int)(n + k);
    }
    return 1;
}

/* Gathers the parts' cells in site order. */
static gs_status merge_parts(gs_voronoi *v)
{
    size_t n = v->n, total = 0;
    for (int p = 0; p < v->n_parts; p++)
        total += v->part[p].off[v->part[p].n_core];
    if (total > v->vert_cap) {
        gs_status s = gs_voronoi_grow(&v->vx, total, sizeof(double));
        if (!s)
            s = gs_voronoi_grow(&v->vy, total, sizeof(double));
        if (s)
            return s;
        v->vert_cap = total;
    }
    size_t used = 0;
    for (size_t i = 0; i < n; i++) {
        const gs_vor_part *pt = &v->part[v->owner[i]];
        size_t c = v->where[i], b = pt->off[c], m = pt->off[c + 1] - b;
        v->off[i] = used;
        memcpy(v->vx + used, pt->vx + b, m * sizeof(double));
        memcpy(v->vy + used, pt->vy + b, m * sizeof(double));
        v->area[i] = pt->area[c];
        used += m;
    }
    v->off[n] = used;
    return GS_OK;
}

/* Diagrams of at least this many sites are cut in two (below it a thread costs more than it
 * saves). */
#define GS_VOR_SPLIT_MIN 1000

/* Whether to build this diagram in halves. Both ways give the same cells, so the faster one
 * is taken, judged by the wall time per site of the recent diagrams built each way: on an
 * idle machine the halves take ~0.6 of one piece, on one whose cores are busy with other
 * work the helper thread waits for a core and one piece wins. Each way is tried first, and
 * then the slower one again every GS_VOR_PROBE diagrams. */
static int choose_halves(gs_voronoi *v)
{
    if (v->threads < 2 || v->n < GS_VOR_SPLIT_MIN)
        return 0;
    if (!(v->per_site[1] > 0))
        return 1;
    if (!(v->per_site[0] > 0))
        return 0;
    int faster = v->per_site[1] < v->per_site[0];
    return ++v->calls % GS_VOR_PROBE == 0 ? !faster : faster;
}

/* Folds the wall time t [s] of a diagram built in halves (or not) into its running mean. */
static void record_time(gs_voronoi *v, int halves, double t)
{
    double x = t / (double)v->n, *m = &v->per_site[halves];
    *m = *m > 0 ? 0.75 * *m + 0.25 * x : x;
}

/*
 * The diagram comes from the lower convex hull of the sites lifted to z = x^2 + y^2 - w (the
 * regular triangulation; with equal weights, Delaunay). Coordinates are centred on the box and
 * scaled by 1/max(lx, ly) for qhull. Eight sentinel sites on a circle of radius 4 (scaled)
 * make every real cell bounded; they change nothing inside the box, because the bisector of a
 * site in the box and a sentinel lies at least (4 - 0.71)/2 - 0.15 > 1.12 (the box diagonal)
 * from the site. Each cell is the fan of lower facets around its site, clipped to the box.
 * Large diagrams may be built as two halves with a halo, one per thread and qhull instance
 * (qhull is ~80 % of the time), and checked to be the diagram of all the sites; when a check
 * fails the diagram is built again in one piece.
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
    int plain = 1;
    double wmax = 0, w0 = w ? w[0] : 0.0;
    double scale = 1.0 / fmax(lx, ly), ox = 0.5 * lx, oy = 0.5 * ly;
    for (size_t i = 0; i < n; i++) {
        double wi = w ? w[i] : 0.0;
        v->sx[i] = x[i];
        v->sy[i] = y[i];
        v->sw[i] = wi;
        if (wi != w0)
            plain = 0;
        wmax = fmax(wmax, wi);
        v->px[i] = (x[i] - ox) * scale;
        v->py[i] = (y[i] - oy) * scale;
        v->pw[i] = wi * scale * scale;
    }
    v->plain = plain;
    v->wmax = wmax;
    for (size_t k = 0; k < GS_VOR_SENTINELS; k++) {
        double a = 2.0 * M_PI * ((double)k + 0.5) / GS_VOR_SENTINELS;
        v->px[n + k] = 4.0 * cos(a);
        v->py[n + k] = 4.0 * sin(a);
        v->pw[n + k] = 0.0;
    }
    int halves = choose_halves(v);
    double t0 = gs_wall_seconds();
    if (halves && plan_halves(v)) {
        v->n_parts = 2;
        if (!run_halves(v)) {
            s = merge_parts(v);
            record_time(v, 1, gs_wall_seconds() - t0);
            return s;
        }
        /* A hole at the split (or a qhull error, which the whole diagram reports again): the
         * time of both attempts is charged to the halves. */
    }
    v->n_parts = 1;
    s = plan_whole(v);
    if (!s)
        s = part_run(v, 0, 0);
    if (!s)
        s = merge_parts(v);
    if (!s && n >= GS_VOR_SPLIT_MIN)
        record_time(v, halves, gs_wall_seconds() - t0);
    return s;
}

int gs_voronoi_part_count(const gs_voronoi *v)
{
    return v ? v->n_parts : 0;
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
