/* The c-site diagrams behind the local density and the available area. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "analysis/check.h"
#include "analysis/geometry.h"
#include "analysis/voronoi_internal.h"
#include "granseg/voronoi.h"

/* Room for the c's coordinates and weights handed to the diagram. */
static gs_status reserve_inputs(gs_voronoi *v, size_t nc)
{
    if (nc <= v->in_cap)
        return GS_OK;
    gs_status s = gs_voronoi_grow(&v->in_x, nc, sizeof(double));
    if (!s)
        s = gs_voronoi_grow(&v->in_y, nc, sizeof(double));
    if (!s)
        s = gs_voronoi_grow(&v->in_w, nc, sizeof(double));
    if (!s)
        v->in_cap = nc;
    return s;
}

/* The diagram of the c's, with which particle each site is: the power diagram of weights
 * (radius + extra)^2 when `weighted`, otherwise the Voronoi diagram. Equal weights give the
 * Voronoi diagram too, so that one diagram serves both the density and the available area. */
static gs_status diagram_of_c(gs_voronoi *v, const gs_snapshot *snap, double extra, int weighted)
{
    size_t nc = gs_snapshot_count(snap, GS_SPECIES_C);
    gs_status s = reserve_inputs(v, nc);
    if (s)
        return s;
    size_t k = 0;
    int equal = 1;
    for (size_t i = 0; i < snap->n; i++) {
        if (snap->species[i] != GS_SPECIES_C)
            continue;
        v->in_x[k] = snap->x[i];
        v->in_y[k] = snap->y[i];
        if (weighted) {
            double a = snap->radius[i] + extra;
            v->in_w[k] = a * a;
            equal &= v->in_w[k] == v->in_w[0];
        }
        k++;
    }
    s = gs_voronoi_power(v, nc, v->in_x, v->in_y, weighted && !equal ? v->in_w : NULL, snap->lx,
                         snap->ly);
    if (s)
        return s;
    k = 0;
    for (size_t i = 0; i < snap->n; i++)
        if (snap->species[i] == GS_SPECIES_C)
            v->particle[k++] = i;
    return GS_OK;
}

gs_status gs_voronoi_of_c(gs_voronoi *v, const gs_snapshot *snap, double extra)
{
    if (!v)
        return gs_error(GS_ERR_INVALID, "voronoi: no workspace");
    gs_status s = gs_analysis_check_snapshot(snap, GS_SPECIES_C, "voronoi");
    if (s)
        return s;
    if (!(isfinite(extra) && extra >= 0))
        return gs_error(GS_ERR_INVALID, "voronoi: extra radius %g", extra);
    if (gs_snapshot_count(snap, GS_SPECIES_C) == 0)
        return gs_error(GS_ERR_INVALID, "voronoi: the snapshot has no c's");
    return diagram_of_c(v, snap, extra, 1);
}

int gs_voronoi_is_plain_of_c(const gs_voronoi *v, const gs_snapshot *snap)
{
    if (!v || !snap || !v->plain || v->n == 0 || v->lx != snap->lx || v->ly != snap->ly)
        return 0;
    size_t k = 0;
    for (size_t i = 0; i < snap->n; i++) {
        if (snap->species[i] != GS_SPECIES_C)
            continue;
        if (k >= v->n || v->particle[k] != i || v->sx[k] != snap->x[i] || v->sy[k] != snap->y[i])
            return 0;
        k++;
    }
    return k == v->n;
}

static gs_status density_of_diagram(gs_voronoi *v, const gs_snapshot *snap, gs_voronoi_stats *stats,
                                    const gs_voronoi_cells **cells)
{
    size_t n = v->n;
    if (n < 3)
        return gs_error(GS_ERR_INVALID, "voronoi: %zu c's; the density needs at least 3", n);
    gs_geom_hull_flags(n, v->sx, v->sy, v->order, v->on_hull);
    gs_voronoi_cells *c = &v->cells;
    if (n > v->cells_cap) {
        gs_status s = gs_voronoi_grow(&c->offsets, n + 1, sizeof(size_t));
        if (!s)
            s = gs_voronoi_grow(&c->particle, n, sizeof(size_t));
        if (!s)
            s = gs_voronoi_grow(&c->rho, n, sizeof(double));
        if (s)
            return s;
        v->cells_cap = n;
    }
    size_t nv = v->off[n];
    if (nv > v->cells_vert_cap) {
        gs_status s = gs_voronoi_grow(&c->vx, nv, sizeof(double));
        if (!s)
            s = gs_voronoi_grow(&c->vy, nv, sizeof(double));
        if (s)
            return s;
        v->cells_vert_cap = nv;
    }
    size_t kept = 0, used = 0;
    double sum = 0, sum2 = 0;
    for (size_t i = 0; i < n; i++) {
        if (v->on_hull[i] || !(v->area[i] > 0))
            continue;
        double r = snap->radius[v->particle[i]];
        double rho = 2.0 * sqrt(3.0) * r * r / v->area[i];
        c->offsets[kept] = used;
        for (size_t k = v->off[i]; k < v->off[i + 1]; k++, used++) {
            c->vx[used] = v->vx[k];
            c->vy[used] = v->vy[k];
        }
        c->particle[kept] = v->particle[i];
        c->rho[kept++] = rho;
        sum += rho;
        sum2 += rho * rho;
    }
    c->offsets[kept] = used;
    c->n_cells = kept;
    if (stats) {
        stats->cells = kept;
        stats->rho_mean = kept ? sum / (double)kept : NAN;
        double var = kept > 1 ? (sum2 - sum * sum / (double)kept) / (double)(kept - 1) : NAN;
        stats->rho_std = kept > 1 ? sqrt(fmax(var, 0)) : NAN;
    }
    if (cells)
        *cells = c;
    return GS_OK;
}

gs_status gs_voronoi_density(gs_voronoi *v, const gs_snapshot *snap, gs_voronoi_stats *stats,
                             const gs_voronoi_cells **cells)
{
    if (!v)
        return gs_error(GS_ERR_INVALID, "voronoi: no workspace");
    gs_status s = gs_analysis_check_snapshot(snap, GS_SPECIES_C, "voronoi");
    if (s)
        return s;
    if (gs_snapshot_count(snap, GS_SPECIES_C) < 3)
        return gs_error(GS_ERR_INVALID, "voronoi: the density needs at least 3 c's");
    /* The c radii do not enter the Voronoi diagram of the density. */
    if (!gs_voronoi_is_plain_of_c(v, snap)) {
        s = diagram_of_c(v, snap, 0, 0);
        if (s)
            return s;
    }
    return density_of_diagram(v, snap, stats, cells);
}

gs_status gs_voronoi_density_reuse(gs_voronoi *v, const gs_snapshot *snap, gs_voronoi_stats *stats,
                                   const gs_voronoi_cells **cells)
{
    if (!gs_voronoi_is_plain_of_c(v, snap))
        return gs_error(GS_ERR_INVALID, "voronoi: the diagram is not that of this snapshot's c's");
    return density_of_diagram(v, snap, stats, cells);
}
