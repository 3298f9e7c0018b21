/* What the plan saves: the same small scene (fig 3's MSW series on a 100 + 300 particle tray,
   2 s) run once with everything on (all four measures every row, trajectory, a movie with the
   domain and Voronoi overlays) and once with what its products need (the MSW series only). */
#include <gsl/gsl_errno.h>
#include <stdio.h>
#include <stdlib.h>

#include "granseg/clock.h"
#include "granseg/plan.h"

static double run(const char *label, char **sets, size_t n, const char *dir)
{
    static gs_scene sc;
    if (gs_scene_load("presets/fig03_msw_time.ini", sets, n, &sc)) {
        fprintf(stderr, "bench_plan: %s\n", gs_last_error());
        exit(1);
    }
    gs_plan plan;
    gs_plan_make(&sc, &plan);
    gs_run_options opt = {.out_dir = dir, .quiet = 1};
    double t0 = gs_wall_seconds();
    if (gs_scene_run(&sc, &opt)) {
        fprintf(stderr, "bench_plan: %s\n", gs_last_error());
        exit(1);
    }
    double dt = gs_wall_seconds() - t0;
    printf("%-13s %7.3f s wall (plan estimate %.3g s; measures 0x%x, gl %d, qhull %d, "
           "trajectory %d)\n",
           label, dt, gs_plan_cost(&plan), plan.measures, plan.gl, plan.qhull, plan.trajectory);
    return dt;
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    char dir[] = "/tmp/granseg-bench-plan-XXXXXX";
    if (!mkdtemp(dir))
        return 1;
    char a[64], b[64];
    snprintf(a, sizeof a, "%s/all", dir);
    snprintf(b, sizeof b, "%s/needed", dir);
#define SMALL                                                                                      \
    "system.lx=0.045", "system.ly=0.0225", "system.n_c=100", "system.n_p=300", "run.duration=2",   \
        "run.checkpoint_interval=0"
    char *all[] = {SMALL,
                   "output.products=series,trajectory,movie",
                   "sample.measures=msw,available_area,voronoi,temperature",
                   "sample.area_interval=0.0209",
                   "sample.voronoi_interval=0.0209",
                   "run.trajectory_interval=0.0209",
                   "render.width=480",
                   "render.layers=disks,voronoi,domains,labels",
                   "render.frame_interval=0.0418"};
    char *needed[] = {SMALL};
    double t_all = run("everything on", all, sizeof all / sizeof all[0], a);
    double t_need = run("plan only", needed, sizeof needed / sizeof needed[0], b);
    printf("the plan saves %.3f s of %.3f s (%.0f%%, %.1fx faster)\n", t_all - t_need, t_all,
           100 * (t_all - t_need) / t_all, t_all / t_need);
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : 1;
}
