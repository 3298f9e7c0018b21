/* The scene plan: from the products a preset asks for, which measures, overlays and sinks run
   and how often. The runner consults only this, so the plan printed by `granseg plan` is what
   a run does. The cost constants are rough per-item wall times measured on the development
   machine (2 cores); they give an order of magnitude, which is what choosing a duration or a
   batch size needs. */
#include "granseg/plan.h"

#include <math.h>
#include <string.h>

/* Wall seconds per item, measured here with build/bench and `granseg run`: */
static const double cost_particle_second = 2.5e-4; /* core: collisions, per particle per
                                                      simulated second (quarter tray, C = 0.67,
                                                      with the sweeps: 0.85 s/s) */
static const double cost_particle_update = 5.3e-8; /* core: one particle's update at a sweep
                                                      (figure 15, where sweeps are all) */
static const double cost_msw_pixel = 6e-8;         /* raster + blur + runs, per MSW pixel */
static const double cost_voronoi_c = 2.5e-6;       /* qhull diagram + clipping, per c */
static const double cost_frame_pixel = 2.5e-8;     /* draw + read back + encode, per pixel */
static const double cost_traj_particle = 1.2e-6;   /* one %.17g XYZ line */

static size_t count_multiples(double interval, double duration)
{
    if (!(interval > 0) || !(duration >= 0))
        return 0;
    return (size_t)floor(duration / interval + 1e-9) + 1;
}

static size_t count_list_in(const gs_double_list *l, double duration)
{
    size_t n = 0;
    for (size_t i = 0; i < l->count; i++)
        if (l->values[i] <= duration * (1 + 1e-12))
            n++;
    return n;
}

void gs_plan_make(const gs_scene *sc, gs_plan *p)
{
    memset(p, 0, sizeof *p);
    const gs_sim_def *d = &sc->sim;
    double T = sc->run.duration;
    p->products = sc->output.products;
    /* a plot is drawn from the series, so asking for one implies the series */
    p->plot = (p->products & GS_PRODUCT_PLOT) != 0;
    p->series = (p->products & (GS_PRODUCT_SERIES | GS_PRODUCT_PLOT)) != 0;
    p->trajectory = (p->products & GS_PRODUCT_TRAJECTORY) != 0;
    p->gl = (p->products & GS_PRODUCTS_IMAGE) != 0;
    p->measures = p->series ? sc->sample.measures : 0;
    p->measure_start = sc->run.measure_start;
    if (p->gl) {
        const gs_render_def *r = &sc->render;
        if (r->layers & GS_LAYER_DOMAINS)
            p->overlays |= GS_NEED_DOMAINS;
        if ((r->layers & GS_LAYER_VORONOI) ||
            ((r->layers & GS_LAYER_DISKS) && r->colour_by == GS_COLOUR_RHO))
            p->overlays |= GS_NEED_VORONOI;
    }
    p->qhull = (p->measures & (GS_MEASURE_VORONOI | GS_MEASURE_AVAILABLE_AREA)) ||
               (p->overlays & GS_NEED_VORONOI);
    double w = 2 * M_PI * d->tray_frequency;
    for (int s = 0; s < GS_SPECIES_COUNT; s++) {
        const gs_species_def *sp = &d->species[s];
        /* the same rule as the core's Langevin set-up: no drag, no drive */
        p->drive[s] = sp->driven && sp->gamma > 0 && d->tray_amplitude * w != 0;
        p->noise[s] = sp->sigma_x > 0 || sp->sigma_y > 0;
    }
    if (p->series)
        p->n_rows = count_multiples(sc->run.sample_interval, T);
    const double iv[4] = {sc->sample.msw_interval, sc->sample.area_interval,
                          sc->sample.voronoi_interval, sc->sample.temperature_interval};
    double measured = fmax(0, T - fmax(0, p->measure_start));
    for (int k = 0; k < 4; k++) {
        if (!(p->measures & (1u << k)))
            continue;
        p->interval[k] = iv[k];
        double dt = iv[k] > 0 ? iv[k] : sc->run.sample_interval;
        p->n_eval[k] = count_multiples(dt, measured);
    }
    if (p->gl) {
        if (p->products & (GS_PRODUCT_MOVIE | GS_PRODUCT_FRAMES))
            p->n_frames = count_multiples(sc->render.frame_interval, T) +
                          count_list_in(&sc->render.frame_times, T);
        if (p->products & GS_PRODUCT_FIGURE)
            p->n_frames += count_list_in(sc->output.figure_times.count ? &sc->output.figure_times
                                                                       : &sc->render.frame_times,
                                         T);
    }
    if (p->trajectory)
        p->n_traj = count_multiples(sc->run.trajectory_interval, T);
    double h = gs_sim_def_sweep_interval(d);
    p->n_sweeps = h > 0 ? T / h : 0;

    double n = (double)(d->n_c + d->n_p);
    /* the sweeps dominate when tau is short (fig 15: gamma x 100 makes h 100 times smaller) */
    p->cost_sim = cost_particle_second * n * T + cost_particle_update * n * p->n_sweeps;
    double px = sc->msw.pixel > 0 ? (d->lx / sc->msw.pixel) * (d->ly / sc->msw.pixel) : 0;
    double n_msw = (double)p->n_eval[0] + ((p->overlays & GS_NEED_DOMAINS) ? p->n_frames : 0);
    double n_vor = (double)(p->n_eval[1] + p->n_eval[2]) +
                   ((p->overlays & GS_NEED_VORONOI) ? (double)p->n_frames : 0);
    p->cost_measures = n_msw * px * cost_msw_pixel + n_vor * (double)d->n_c * cost_voronoi_c;
    double w_px = (double)sc->render.width;
    double h_px = sc->render.height > 0 ? (double)sc->render.height
                                        : (d->lx > 0 ? w_px * d->ly / d->lx : w_px);
    double ss = (double)(sc->render.supersample > 1 ? sc->render.supersample : 1);
    p->cost_images = (double)p->n_frames * w_px * h_px * ss * ss * cost_frame_pixel;
    p->cost_io = (double)p->n_traj * n * cost_traj_particle;
}

double gs_plan_cost(const gs_plan *p)
{
    return p->cost_sim + p->cost_measures + p->cost_images + p->cost_io;
}

static const char *yes(int b)
{
    return b ? "yes" : "no";
}

void gs_plan_print(const gs_plan *p, FILE *out)
{
    static const char *const mnames[4] = {"msw", "available_area", "voronoi", "temperature"};
    fprintf(out, "[plan]\n");
    fprintf(out, "products =");
    int any = 0;
    for (size_t k = 0; gs_output_product_names[k]; k++)
        if (p->products & (1u << k))
            fprintf(out, "%s %s", any++ ? "," : "", gs_output_product_names[k]);
    fprintf(out, "%s\n", any ? "" : " none");
    fprintf(out, "series = %s (%zu rows)\n", yes(p->series), p->n_rows);
    for (int k = 0; k < 4; k++) {
        if (!(p->measures & (1u << k)))
            fprintf(out, "measure %s = no\n", mnames[k]);
        else if (p->interval[k] > 0)
            fprintf(out, "measure %s = every %.6g s (%zu evaluations)\n", mnames[k], p->interval[k],
                    p->n_eval[k]);
        else
            fprintf(out, "measure %s = every series row (%zu evaluations)\n", mnames[k],
                    p->n_eval[k]);
    }
    if (p->measures && p->measure_start > 0)
        fprintf(out, "measures from = %.6g s\n", p->measure_start);
    fprintf(out, "gl context = %s (%zu frames)\n", yes(p->gl), p->n_frames);
    fprintf(out, "overlay domains = %s\n", yes(p->overlays & GS_NEED_DOMAINS));
    fprintf(out, "overlay voronoi = %s\n", yes(p->overlays & GS_NEED_VORONOI));
    fprintf(out, "qhull = %s\n", yes(p->qhull));
    fprintf(out, "drive terms = c %s, p %s\n", yes(p->drive[0]), yes(p->drive[1]));
    fprintf(out, "noise draws = c %s, p %s\n", yes(p->noise[0]), yes(p->noise[1]));
    fprintf(out, "trajectory = %s (%zu frames)\n", yes(p->trajectory), p->n_traj);
    fprintf(out, "plot = %s\n", yes(p->plot));
    fprintf(out, "sweeps = %.6g\n", p->n_sweeps);
    fprintf(out,
            "estimated cost = %.3g s (simulation %.3g s, measures %.3g s, images %.3g s, "
            "trajectory %.3g s)\n",
            gs_plan_cost(p), p->cost_sim, p->cost_measures, p->cost_images, p->cost_io);
}
