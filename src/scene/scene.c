/* Resolving a preset into a scene: every module's key table applied in one pass. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "granseg/atomic_file.h"
#include "granseg/plan.h"
#include "granseg/scene.h"

static size_t scene_groups(gs_scene *s, gs_param_group *g);

gs_run_def gs_run_def_default(void)
{
    gs_run_def d = {.duration = 10.0,
                    .seed = 1,
                    .sample_interval = 0.1,
                    .trajectory_interval = 0,
                    .checkpoint_interval = 5.0};
    return d;
}

#define R(field) offsetof(gs_run_def, field)
const gs_param gs_run_params[] = {
    {"run", "duration", GS_PARAM_DOUBLE, R(duration), 0, 1e9, NULL, "simulated time [s]"},
    {"run", "seed", GS_PARAM_INT, R(seed), 0, 4294967295.0, NULL, "random seed"},
    {"run", "sample_interval", GS_PARAM_DOUBLE, R(sample_interval), 1e-9, 1e9, NULL,
     "series.csv row interval [s]"},
    {"run", "trajectory_interval", GS_PARAM_DOUBLE, R(trajectory_interval), 0, 1e9, NULL,
     "traj.xyz frame interval [s] (0: none)"},
    {"run", "checkpoint_interval", GS_PARAM_DOUBLE, R(checkpoint_interval), 0, 1e9, NULL,
     "simulated time between checkpoints [s] (0: only on SIGINT/SIGTERM)"},
    {"run", "measure_start", GS_PARAM_DOUBLE, R(measure_start), 0, 1e9, NULL,
     "time from which the [sample] measures are evaluated [s] (steady state; 0: from the start)"},
};
const size_t gs_run_param_count = sizeof gs_run_params / sizeof gs_run_params[0];

void gs_scene_defaults(gs_scene *scene)
{
    memset(scene, 0, sizeof *scene);
    scene->sim = gs_sim_def_default();
    scene->run = gs_run_def_default();
    scene->sample = gs_sample_def_default();
    scene->sample.measures = 0; /* nothing is measured unless the preset names it */
    scene->msw = gs_msw_def_default();
    scene->render = gs_render_def_default();
    scene->video = gs_video_def_default();
    scene->output = gs_output_def_default();
    scene->output.products = GS_PRODUCT_SERIES;
}

size_t gs_scene_param_groups(gs_scene *s, gs_param_group *g)
{
    return scene_groups(s, g);
}

static size_t scene_groups(gs_scene *s, gs_param_group *g)
{
    size_t n = 0;
    g[n++] = (gs_param_group){gs_sim_params, gs_sim_param_count, &s->sim, NULL};
    g[n++] = (gs_param_group){gs_run_params, gs_run_param_count, &s->run, NULL};
    g[n++] = (gs_param_group){gs_sample_params, gs_sample_param_count, &s->sample, NULL};
    g[n++] = (gs_param_group){gs_msw_params, gs_msw_param_count, &s->msw, NULL};
    g[n++] = (gs_param_group){gs_render_params, gs_render_param_count, &s->render, NULL};
    g[n++] = (gs_param_group){gs_video_params, gs_video_param_count, &s->video, NULL};
    g[n++] = (gs_param_group){gs_output_params, gs_output_param_count, &s->output, NULL};
    g[n++] = (gs_param_group){NULL, 0, NULL, "sweep"};
    return n;
}

/* Which of two keys of one section the preset set last (1: a, 2: b, 0: neither). */
static int last_of(const gs_preset *p, const char *section, const char *a, const char *b)
{
    int which = 0;
    for (size_t i = 0; i < gs_preset_count(p); i++) {
        const gs_preset_entry *e = gs_preset_entry_at(p, i);
        if (strcasecmp(e->section, section) != 0)
            continue;
        if (strcasecmp(e->key, a) == 0)
            which = 1;
        else if (strcasecmp(e->key, b) == 0)
            which = 2;
    }
    return which;
}

static gs_status scene_load(const char *path, char *const *overrides, size_t n_overrides,
                            gs_scene *scene, int check)
{
    gs_scene_defaults(scene);
    gs_preset *preset = NULL;
    gs_status s =
        path ? gs_preset_load(path, &preset) : gs_preset_create_empty("defaults", &preset);
    for (size_t i = 0; !s && i < n_overrides; i++)
        s = gs_preset_override(preset, overrides[i]);
    gs_param_group groups[8];
    size_t ng = scene_groups(scene, groups);
    if (!s)
        s = gs_preset_apply(preset, groups, ng);
    if (!s) {
        snprintf(scene->name, sizeof scene->name, "%s", gs_preset_name(preset));
        /* n_p and compacity say the same thing: the one given last wins */
        int which = last_of(preset, "system", "n_p", "compacity");
        if (which == 2)
            scene->sim.n_p = -1;
        s = gs_sim_def_resolve(&scene->sim);
        if (s && !check)
            s = GS_OK;
        if (s) {
            char why[1024];
            snprintf(why, sizeof why, "%s", gs_last_error());
            s = gs_error(s, "%s: %s", path, why);
        }
    }
    if (!s && scene->run.trajectory_interval > 0)
        scene->output.products |= GS_PRODUCT_TRAJECTORY;
    if (!s && (scene->output.products & GS_PRODUCT_TRAJECTORY) &&
        !(scene->run.trajectory_interval > 0))
        scene->run.trajectory_interval = scene->run.sample_interval;
    gs_preset_free(preset);
    return s;
}

gs_status gs_scene_load(const char *path, char *const *overrides, size_t n_overrides,
                        gs_scene *scene)
{
    return scene_load(path, overrides, n_overrides, scene, 1);
}

gs_status gs_scene_load_base(const char *path, char *const *overrides, size_t n_overrides,
                             gs_scene *scene)
{
    return scene_load(path, overrides, n_overrides, scene, 0);
}

gs_status gs_scene_write_params(const gs_scene *scene, const char *path)
{
    gs_atomic_file *f;
    gs_status s = gs_atomic_open(path, &f);
    if (s)
        return s;
    gs_scene copy = *scene;
    gs_param_group groups[8];
    size_t ng = scene_groups(&copy, groups);
    FILE *out = gs_atomic_stream(f);
    fprintf(out, "; every resolved value of preset '%s' (granseg run --resume reads it)\n",
            scene->name);
    /* compacity is derived from n_p here; writing both would make n_p lose to it on reload */
    s = gs_preset_write_resolved(out, groups, ng - 1);
    if (s) {
        gs_atomic_abort(f);
        return s;
    }
    return gs_atomic_commit(f);
}

void gs_scene_print_info(const gs_scene *scene, FILE *out)
{
    const gs_sim_def *d = &scene->sim;
    double w = 2 * M_PI * d->tray_frequency;
    fprintf(out, "preset %s\n\n[derived]\n", scene->name);
    fprintf(out, "n_c = %ld\nn_p = %ld\ncompacity = %.6f\n", d->n_c, d->n_p,
            gs_sim_def_compacity(d));
    fprintf(out, "tray_velocity_amplitude = %.6g m/s\n", d->tray_amplitude * w);
    fprintf(out, "end_wall_amplitude = %.6g m\n", d->end_wall_amplitude);
    const char *names[] = {"c", "p"};
    for (int s = 0; s < GS_SPECIES_COUNT; s++) {
        const gs_species_def *sp = &d->species[s];
        double tau = gs_sim_def_tau(d, (gs_species)s);
        double amp =
            sp->driven && isfinite(tau) ? d->tray_amplitude / sqrt(1 + w * w * tau * tau) : 0;
        double rms_x = sp->gamma > 0 ? sp->sigma_x / sqrt(sp->mass * sp->gamma) : 0;
        double rms_y = sp->gamma > 0 ? sp->sigma_y / sqrt(sp->mass * sp->gamma) : 0;
        fprintf(out, "tau_%s = %.6g s\n", names[s], tau);
        fprintf(out, "lone_amplitude_%s = %.6g m\n", names[s], amp);
        fprintf(out, "lone_phase_lag_%s = %.6g rad\n", names[s], isfinite(tau) ? atan(w * tau) : 0);
        fprintf(out, "rms_velocity_%s = %.6g, %.6g m/s (x, y)\n", names[s], rms_x, rms_y);
    }
    double h = gs_sim_def_sweep_interval(d);
    fprintf(out, "t_minupdate = %.6g s\nsweep_interval = %.6g s\n", 2 * h, h);
    fprintf(out, "sweeps = %.6g over the run\n", scene->run.duration / h);
    fprintf(out, "integrator_rule = %s\n", gs_integrator_doc((gs_integrator)d->integrator));
    fprintf(out, "\n");
    gs_plan plan;
    gs_plan_make(scene, &plan);
    gs_plan_print(&plan, out);
    fprintf(out, "\n");
    gs_scene copy = *scene;
    gs_param_group groups[8];
    size_t ng = scene_groups(&copy, groups);
    gs_preset_write_resolved(out, groups, ng - 1);
}
