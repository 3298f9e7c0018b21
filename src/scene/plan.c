/* The scene plan: from the products a preset asks for, which measures, overlays and sinks run
   and how often. The runner consults only this, so the plan printed by `granseg plan` is what
   a run does. The cost constants are per-item CPU times fitted to full-size runs (below) on
   the reference host; `granseg plan` and the pool's ETA scale them to the running host
   (granseg/calibration.h). The simulation's estimate follows the collision rate, which grows
   much faster than the particle count with density, so that dense members are not
   underestimated. */
#include "granseg/plan.h"

#include <math.h>
#include <string.h>

/* CPU seconds per item. The core's are a least-squares fit (relative errors, the counted
   collisions) to fourteen runs of five members that span the figure set (figure 5 at C = 0.40
   and 0.67 on the full tray, 9's low noise at C = 0.72, 11's weakest noise, 15's short tau;
   1.2 to 50 simulated s, one at a time, each at `exact` 0.01 and `strang` 0.05, two members
   twice): within 19 % of each run but one, whose repeat differs from it by 23 % on shared
   cores (src/scene/README.md, "The integrator's cost"). The integrator sets two of them. `paper`
   and `exact` step both partners of every collision (an Ornstein-Uhlenbeck or Euler step: the
   decay, the drive and two normals each) before resolving it, which `sweep` and `strang` never do,
   so their collision costs more. At every sweep each particle is advanced, its mean-path shift
   tested and its events predicted anew whatever the scheme; `sweep` and `strang` also step every
   particle there (the paper's rule skips those a collision stepped in the epoch), so their
   particle update costs more. `paper` shares `exact`'s constants: its Euler step is cheaper,
   so its estimate is high by up to a quarter. */
typedef struct {
    double collision;       /* one collision: (steps), resolve, re-predict */
    double particle_update; /* one particle at a sweep: advance, (step), shift, re-predict */
} core_costs;
static const core_costs cost_stepped_at_collisions = {6.7e-7, 7.4e-8}; /* paper, exact */
static const core_costs cost_stepped_at_sweeps = {3.8e-7, 9.4e-8};     /* sweep, strang */
static const double cost_particle_second = 4.7e-5; /* per particle per simulated second:
                                                      cell crossings, calendar, samples */
/* Collisions per particle per simulated second over C g(C) v / d (see collision_rate): 1.9 to
   2.5 in the 41 standard full-size runs of figures 2, 3, 5, 7 and 9, denser ones lower. */
static const double collision_rate_constant = 2.1;
static const double cost_msw_pixel = 6e-8;       /* raster + blur + runs, per MSW pixel */
static const double cost_voronoi_c = 2.5e-6;     /* qhull diagram + clipping, per c */
static const double cost_frame_pixel = 2.5e-8;   /* draw + read back + encode, per pixel */
static const double cost_traj_particle = 1.2e-6; /* one %.17g XYZ line */

static const core_costs *core_costs_of(int integrator)
{
    return integrator == GS_INTEGRATOR_SWEEP || integrator == GS_INTEGRATOR_STRANG
               ? &cost_stepped_at_sweeps
               : &cost_stepped_at_collisions;
}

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

/* Collisions per particle per simulated second, in Enskog's form: proportional to the
   compacity, to the contact value of the pair correlation (Henderson's for hard disks,
   (1 - 7C/16) / (1 - C)^2, which is what makes a dense tray cost more per particle), and to a
   velocity over the mean diameter. The velocity is the baths': each species' stationary
   variance sigma^2/(m gamma) per component, plus its lag behind the tray, (A w)^2 / 2 /
   (1 + (w tau)^2). Collective states scatter the constant: over figures 10-15 it runs from
   0.65 (figure 11's weakest noise, whose drive-only estimate ignores the clusters' cooling) to
   2.7 (figure 12's r = 0.1 clusters), which bounds how far this estimate can be off. */
static double collision_rate(const gs_sim_def *d, const int drive[GS_SPECIES_COUNT])
{
    const long counts[GS_SPECIES_COUNT] = {d->n_c, d->n_p};
    double n = (double)(d->n_c + d->n_p);
    if (!(n > 0))
        return 0;
    double w = 2 * M_PI * d->tray_frequency, aw = d->tray_amplitude * w, v2 = 0, diameter = 0;
    for (int s = 0; s < GS_SPECIES_COUNT; s++) {
        const gs_species_def *sp = &d->species[s];
        double var = 0;
        if (sp->gamma > 0) {
            var = gs_sim_def_bath_variance(d, (gs_species)s, 0) +
                  gs_sim_def_bath_variance(d, (gs_species)s, 1);
            double lag = w * gs_sim_def_tau(d, (gs_species)s);
            if (drive[s])
                var += aw * aw / (2 * (1 + lag * lag));
        } else if (d->velocity_rms > 0) {
            /* undamped: the initial velocities persist */
            var = 2 * d->velocity_rms * d->velocity_rms;
        }
        v2 += (double)counts[s] * var / n;
        diameter += (double)counts[s] * 2 * sp->radius / n;
    }
    double c = gs_sim_def_compacity(d);
    if (!(diameter > 0) || !(c > 0) || c >= 1)
        return 0;
    double contact = (1 - 7 * c / 16) / ((1 - c) * (1 - c));
    return collision_rate_constant * c * contact * sqrt(v2) / diameter;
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
    /* walls and end_walls have no interval key: they are due at every series row; domains,
       domain_shape and mask_persistence read the MSW mask at msw's interval */
    const double iv[GS_MEASURE_COUNT] = {sc->sample.msw_interval,
                                         sc->sample.area_interval,
                                         sc->sample.voronoi_interval,
                                         sc->sample.temperature_interval,
                                         0.0,
                                         sc->sample.msw_interval,
                                         0.0,
                                         sc->sample.msw_interval,
                                         sc->sample.msw_interval};
    double measured = fmax(0, T - fmax(0, p->measure_start));
    for (int k = 0; k < GS_MEASURE_COUNT; k++) {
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
    p->n_collisions = collision_rate(d, p->drive) * n * T;
    /* the sweeps dominate when tau is short (fig 15: gamma x 100 makes h 100 times smaller) */
    const core_costs *core = core_costs_of(d->integrator);
    p->cost_sim = core->collision * p->n_collisions + cost_particle_second * n * T +
                  core->particle_update * n * p->n_sweeps;
    double px = sc->msw.pixel > 0 ? (d->lx / sc->msw.pixel) * (d->ly / sc->msw.pixel) : 0;
    /* msw and the measures of its mask share one field a sample; labelling it (domains and
       domain_shape together) costs about one more pass */
    size_t n_field = 0, n_label = p->n_eval[5] > p->n_eval[7] ? p->n_eval[5] : p->n_eval[7];
    for (int k = 0; k < GS_MEASURE_COUNT; k++)
        if ((k == 0 || k == 5 || k == 7 || k == 8) && p->n_eval[k] > n_field)
            n_field = p->n_eval[k];
    double n_msw =
        (double)(n_field + n_label) + ((p->overlays & GS_NEED_DOMAINS) ? p->n_frames : 0);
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

void gs_plan_scale(gs_plan *p, double factor)
{
    p->cost_sim *= factor;
    p->cost_measures *= factor;
    p->cost_images *= factor;
    p->cost_io *= factor;
}

static const char *yes(int b)
{
    return b ? "yes" : "no";
}

void gs_plan_print(const gs_plan *p, FILE *out)
{
    static const char *const mnames[GS_MEASURE_COUNT] = {
        "msw",     "available_area", "voronoi",      "temperature",     "walls",
        "domains", "end_walls",      "domain_shape", "mask_persistence"};
    fprintf(out, "[plan]\n");
    fprintf(out, "products =");
    int any = 0;
    for (size_t k = 0; gs_output_product_names[k]; k++)
        if (p->products & (1u << k))
            fprintf(out, "%s %s", any++ ? "," : "", gs_output_product_names[k]);
    fprintf(out, "%s\n", any ? "" : " none");
    fprintf(out, "series = %s (%zu rows)\n", yes(p->series), p->n_rows);
    for (int k = 0; k < GS_MEASURE_COUNT; k++) {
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
    fprintf(out, "collisions = %.3g (estimated)\n", p->n_collisions);
    fprintf(out,
            "estimated cost = %.3g s (simulation %.3g s, measures %.3g s, images %.3g s, "
            "trajectory %.3g s)\n",
            gs_plan_cost(p), p->cost_sim, p->cost_measures, p->cost_images, p->cost_io);
}
