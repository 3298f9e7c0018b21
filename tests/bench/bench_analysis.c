/* Analysis speed on the full tray (0.18 x 0.09 m, 1600 c's): the stripe width at the default
 * resolution, and Voronoi + rho + available area together (qhull included), the diagram built
 * in two halves on two threads (the default) and in one piece. Each figure is the median over
 * the repetitions, with the fastest in brackets: on a shared machine the mean mostly measures
 * the neighbours. */
#include <gsl/gsl_errno.h>
#include <stdio.h>
#include <stdlib.h>

#include "../test_analysis_fixtures.h"
#include "granseg/available_area.h"
#include "granseg/clock.h"
#include "granseg/msw.h"
#include "granseg/voronoi.h"

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Median and minimum of t[0..n) [ms]; sorts t. */
static void summary(double *t, int n, double *median, double *best)
{
    qsort(t, (size_t)n, sizeof *t, by_value);
    *median = 1e3 * t[n / 2];
    *best = 1e3 * t[0];
}

/* Voronoi + rho + available area (one diagram, shared) `reps` times with `threads`. */
static int time_voronoi(gs_voronoi *v, const gs_snapshot *snap, int threads, int reps, double *t,
                        double *frac, gs_voronoi_stats *st)
{
    gs_voronoi_set_threads(v, threads);
    for (int k = 0; k < reps; k++) {
        double t0 = gs_wall_seconds();
        if (gs_available_area_compute(v, snap, -1, frac) ||
            gs_voronoi_density_reuse(v, snap, st, NULL))
            return 1;
        t[k] = gs_wall_seconds() - t0;
    }
    return 0;
}

static int run(const char *label, const gs_snapshot *snap)
{
    gs_msw_workspace *ws;
    gs_voronoi *v;
    if (gs_msw_workspace_create(&ws) || gs_voronoi_create(&v))
        return 1;
    gs_msw_def def = gs_msw_def_default();
    gs_msw_result r;
    double frac = 0;
    gs_voronoi_stats st = {0};
    /* Warm-up: the workspaces reach their size, the helper thread starts. */
    if (gs_msw_compute(ws, &def, snap, &r) ||
        time_voronoi(v, snap, 2, 2, (double[2]){0}, &frac, &st))
        return 1;
    enum { reps_msw = 400, reps_vor = 200 };
    static double t[reps_msw];
    double msw_med, msw_best, two_med, two_best, one_med, one_best;
    for (int k = 0; k < reps_msw; k++) {
        double t0 = gs_wall_seconds();
        gs_msw_compute(ws, &def, snap, &r);
        t[k] = gs_wall_seconds() - t0;
    }
    summary(t, reps_msw, &msw_med, &msw_best);
    if (time_voronoi(v, snap, 2, reps_vor, t, &frac, &st))
        return 1;
    summary(t, reps_vor, &two_med, &two_best);
    int parts = gs_voronoi_part_count(v);
    if (time_voronoi(v, snap, 1, reps_vor, t, &frac, &st))
        return 1;
    summary(t, reps_vor, &one_med, &one_best);
    const gs_scalar_field *f = gs_msw_field(ws);
    printf(
        "%-22s %4zu x %-4zu %5.2f (%4.2f) %6.2f (%4.2f) %d %6.2f (%4.2f)   msw %.3g mm, area %.4f, "
        "rho %.3f\n",
        label, f->nx, f->ny, msw_med, msw_best, two_med, two_best, parts, one_med, one_best,
        1e3 * r.msw, frac, st.rho_mean);
    gs_msw_workspace_free(ws);
    gs_voronoi_free(v);
    return 0;
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    printf("%-22s %-11s %-12s %-16s %-13s\n", "configuration (1600 c)", "MSW grid", "MSW [ms]",
           "vor+area [ms]", "one piece [ms]");
    printf("%-22s %-11s %-12s %-16s %-13s\n", "", "", "goal < 2", "goal < 5, parts", "");
    gs_frame f = {0};
    fx_random_mix(&f, 0.18, 0.09, 1600, 4000, 1);
    int bad = run("mixed, 4000 p (C=0.40)", &f.snap);
    /* A segregated state: the c's in one hexagonal block, the p's around it. */
    gs_frame g = {0};
    fx_hex_cluster(&g, 40, 0.18, 0.09);
    for (int k = 0; k < 2000; k++)
        fx_add(&g, 0.002 + 0.176 * (k % 100) / 99.0,
               k < 1000 ? 0.004 + 0.00005 * (k / 100) : 0.085 - 0.00005 * (k / 100 - 10),
               GS_SPECIES_P);
    bad |= run("one hexagonal block", &g.snap);
    gs_frame_free(&f);
    gs_frame_free(&g);
    return bad;
}
