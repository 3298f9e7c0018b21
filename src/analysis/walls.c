#include "granseg/walls.h"

#include <math.h>

#include "analysis/check.h"

/* The share of the accessible length l - 2r that the two first-layer strips of width r take
   (all of it when the strips meet or overlap). */
static double strip_share(double l, double r)
{
    double free_length = l - 2 * r;
    return free_length > 2 * r ? 2 * r / free_length : 1.0;
}

gs_status gs_walls_compute(const gs_snapshot *snap, gs_walls *out)
{
    if (!out)
        return gs_error(GS_ERR_INVALID, "walls: no result");
    gs_status s = gs_analysis_check_snapshot(snap, GS_SPECIES_C, "walls");
    if (s)
        return s;
    *out = (gs_walls){0};
    for (size_t i = 0; i < snap->n; i++) {
        if (snap->species[i] != GS_SPECIES_C)
            continue;
        double r = snap->radius[i], x = snap->x[i], y = snap->y[i];
        if (2 * r >= snap->lx || 2 * r >= snap->ly)
            return gs_error(GS_ERR_INVALID,
                            "walls: c %zu of radius %g does not fit the %g x %g box", i, r,
                            snap->lx, snap->ly);
        out->n_c++;
        /* a centre exactly one diameter from the wall touches a disk that touches the wall:
           still the first layer */
        out->n_x += x <= 2 * r || x >= snap->lx - 2 * r;
        out->n_y += y <= 2 * r || y >= snap->ly - 2 * r;
        out->expected_x += strip_share(snap->lx, r);
        out->expected_y += strip_share(snap->ly, r);
    }
    out->x_walls = out->n_c ? (double)out->n_x / out->expected_x : NAN;
    out->y_walls = out->n_c ? (double)out->n_y / out->expected_y : NAN;
    return GS_OK;
}
