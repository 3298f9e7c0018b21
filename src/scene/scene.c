/* Resolving a preset into a scene: every module's key table applied in one pass. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "granseg/atomic_file.h"
#include "granseg/plan.h"
#include "granseg/scene.h"
#include "granseg/trajectory.h"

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

/* The last entry of section.key in application order, or -1. */
static long last_entry(const gs_preset *p, const char *section, const char *key)
{
    long at = -1;
    for (size_t i = 0; i < gs_preset_count(p); i++) {
        const gs_preset_entry *e = gs_preset_entry_at(p, i);
        if (strcasecmp(e->section, section) == 0 && strcasecmp(e->key, key) == 0)
            at = (long)i;
    }
    return at;
}

/* Where an entry came from, for messages: "file:line" or "--set". */
static void entry_where(const gs_preset_entry *e, char *out, size_t size)
{
    if (e->line > 0)
        snprintf(out, size, "%s:%d", e->file, e->line);
    else
        snprintf(out, size, "%s", e->file);
}

/* The particles' numbers as the file holds them: counts, and the mean radius and mass of each
   species (exact when a species is monodisperse). */
typedef struct file_particles {
    long count[2];
    double radius[2], mass[2];
} file_particles;

static gs_status read_file_particles(const gs_sim_def *d, file_particles *fp)
{
    gs_traj_reader *reader;
    gs_status s = gs_traj_reader_open(d->init_file, &reader);
    if (s)
        return s;
    double radius[2] = {d->species[0].radius, d->species[1].radius};
    double mass[2] = {d->species[0].mass, d->species[1].mass};
    gs_frame frame = {0};
    int got = 0, any = 0;
    memset(fp, 0, sizeof *fp);
    while (!s) {
        /* a long trajectory is read frame by frame: a stop request ends the reading */
        if (gs_scene_stop_requested()) {
            s = gs_error(GS_ERR_INTERRUPTED, "interrupted while init.file %s was read",
                         d->init_file);
            break;
        }
        s = gs_traj_reader_next(reader, &frame, radius, mass, &got);
        if (s || !got)
            break;
        any = 1;
        memset(fp, 0, sizeof *fp);
        for (size_t i = 0; i < frame.snap.n; i++) {
            int k = frame.snap.species[i];
            fp->count[k]++;
            fp->radius[k] += frame.snap.radius[i];
            fp->mass[k] += frame.snap.mass[i];
        }
    }
    gs_traj_reader_close(reader);
    gs_frame_free(&frame);
    if (!s && !any)
        s = gs_error(GS_ERR_PARSE, "init.file %s holds no frame to start from", d->init_file);
    if (!s && fp->count[0] + fp->count[1] == 0)
        s = gs_error(GS_ERR_PARSE, "init.file %s: its last frame holds no particles", d->init_file);
    for (int k = 0; k < 2; k++)
        if (fp->count[k]) {
            fp->radius[k] /= (double)fp->count[k];
            fp->mass[k] /= (double)fp->count[k];
        } else {
            fp->radius[k] = d->species[k].radius;
            fp->mass[k] = d->species[k].mass;
        }
    return s;
}

static int differs(double a, double b)
{
    return fabs(a - b) > 1e-9 * fmax(fabs(a), fabs(b));
}

/* init.method = file: the file decides the particles, so that params.ini records what runs.
   A value given after the method was chosen (later in the chain, or by --set) is a statement
   about this run and must agree with the file; values before it (a base written for another
   start) give way to the file's. */
static gs_status take_particles_from_file(const gs_preset *p, gs_scene *scene)
{
    gs_sim_def *d = &scene->sim;
    file_particles fp;
    gs_status s = read_file_particles(d, &fp);
    if (s)
        return s;
    long chosen = last_entry(p, "init", "method");
    static const char *const species[2] = {"c", "p"};
    static const char *const counts[2] = {"n_c", "n_p"};
    long *count_field[2] = {&d->n_c, &d->n_p};
    char where[PATH_MAX + 16]; /* "file:line" */
    for (int k = 0; k < 2; k++) {
        long at = last_entry(p, "system", counts[k]);
        if (at > chosen && *count_field[k] != fp.count[k]) {
            entry_where(gs_preset_entry_at(p, (size_t)at), where, sizeof where);
            return gs_error(GS_ERR_INVALID,
                            "%s: [system] %s = %ld, but init.file %s holds %ld %s particles "
                            "(with init.method = file the file decides them)",
                            where, counts[k], *count_field[k], d->init_file, fp.count[k],
                            species[k]);
        }
        *count_field[k] = fp.count[k];
        const char *keys[2] = {"radius", "mass"};
        double *fields[2] = {&d->species[k].radius, &d->species[k].mass};
        double file_values[2] = {fp.radius[k], fp.mass[k]};
        for (int q = 0; q < 2; q++) {
            at = last_entry(p, species[k], keys[q]);
            if (fp.count[k] && at > chosen && differs(*fields[q], file_values[q])) {
                entry_where(gs_preset_entry_at(p, (size_t)at), where, sizeof where);
                return gs_error(GS_ERR_INVALID,
                                "%s: [%s] %s = %.17g, but the %s particles of init.file %s have "
                                "%s %.17g",
                                where, species[k], keys[q], *fields[q], species[k], d->init_file,
                                keys[q], file_values[q]);
            }
            *fields[q] = file_values[q];
        }
    }
    long at = last_entry(p, "system", "compacity");
    if (at > chosen) {
        entry_where(gs_preset_entry_at(p, (size_t)at), where, sizeof where);
        return gs_error(GS_ERR_INVALID,
                        "%s: [system] compacity is set by init.file %s (init.method = file)", where,
                        d->init_file);
    }
    return GS_OK;
}

/* A check of a whole definition names the key at fault ("render.background"): its message is
   prefixed with where the preset set that key, "FILE:LINE" or "--set", or with the preset's
   path when the key kept its default. */
static gs_status at_key(const gs_preset *p, const char *path, const char *key, gs_status s)
{
    char why[1024], section[64] = "", name[128] = "", where[PATH_MAX + 16];
    snprintf(why, sizeof why, "%s", gs_last_error());
    const char *dot = key ? strchr(key, '.') : NULL;
    if (dot) {
        snprintf(section, sizeof section, "%.*s", (int)(dot - key), key);
        snprintf(name, sizeof name, "%s", dot + 1);
    }
    long at = dot ? last_entry(p, section, name) : -1;
    if (at >= 0)
        entry_where(gs_preset_entry_at(p, (size_t)at), where, sizeof where);
    else
        snprintf(where, sizeof where, "%s", path ? path : "the defaults");
    return gs_error(s, "%s: %s", where, why);
}

/* What the runner would refuse at its start, refused before anything is written: the images'
   colours, crop, size and schedule, and the movie's preset. */
static gs_status check_outputs(const gs_preset *p, const char *path, const gs_scene *scene)
{
    const char *key = NULL;
    gs_status s =
        gs_visuals_check(&scene->render, &scene->output, scene->sim.lx, scene->sim.ly, &key);
    if (s)
        return at_key(p, path, key, s);
    s = gs_video_def_check(&scene->video);
    return s ? at_key(p, path, "video.preset", s) : GS_OK;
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
        if (scene->sim.init_method == GS_INIT_FILE && scene->sim.init_file[0])
            s = take_particles_from_file(preset, scene);
        if (!s)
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
    if (!s && check)
        s = check_outputs(preset, path, scene);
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

gs_status gs_scene_write_definition(const gs_scene *scene, FILE *out)
{
    gs_scene copy = *scene;
    gs_param_group groups[8];
    size_t ng = scene_groups(&copy, groups);
    /* compacity is derived from n_p here; writing both would make n_p lose to it on reload */
    return gs_preset_write_resolved(out, groups, ng - 1);
}

/* params.ini's first line: PARAMS_HEAD, the preset's name, PARAMS_TAIL. */
#define PARAMS_HEAD "; every resolved value of preset '"
#define PARAMS_TAIL "' (granseg run --resume reads it)"

gs_status gs_scene_write_params(const gs_scene *scene, const char *path)
{
    gs_atomic_file *f;
    gs_status s = gs_atomic_open(path, &f);
    if (s)
        return s;
    FILE *out = gs_atomic_stream(f);
    fprintf(out, PARAMS_HEAD "%s" PARAMS_TAIL "\n", scene->name);
    s = gs_scene_write_definition(scene, out);
    if (s) {
        gs_atomic_abort(f);
        return s;
    }
    return gs_atomic_commit(f);
}

int gs_scene_params_name(const char *path, char *name, size_t size)
{
    FILE *in = fopen(path, "r");
    if (!in)
        return 0;
    char line[sizeof PARAMS_HEAD + sizeof((gs_scene *)0)->name + sizeof PARAMS_TAIL + 2];
    int got = fgets(line, sizeof line, in) != NULL;
    fclose(in);
    size_t len = got ? strcspn(line, "\n") : 0;
    size_t head = sizeof PARAMS_HEAD - 1, tail = sizeof PARAMS_TAIL - 1;
    if (len <= head + tail || strncmp(line, PARAMS_HEAD, head) != 0 ||
        strncmp(line + len - tail, PARAMS_TAIL, tail) != 0 || len - head - tail >= size)
        return 0;
    snprintf(name, size, "%.*s", (int)(len - head - tail), line + head);
    return 1;
}

/* One "[section] key" -> value table of a resolved definition's text. */
typedef struct def_line {
    char name[160];
    const char *value;
    size_t value_len;
} def_line;

static size_t def_lines(const char *text, size_t len, def_line *out, size_t cap)
{
    size_t n = 0;
    char section[64] = "";
    const char *end = text + len;
    for (const char *s = text; s < end && n < cap;) {
        const char *nl = memchr(s, '\n', (size_t)(end - s));
        const char *le = nl ? nl : end;
        if (*s == '[') {
            const char *close = memchr(s, ']', (size_t)(le - s));
            if (close)
                snprintf(section, sizeof section, "%.*s", (int)(close - s - 1), s + 1);
        } else if (*s != ';' && le > s) {
            const char *eq = memchr(s, '=', (size_t)(le - s));
            if (eq) {
                const char *k = eq;
                while (k > s && k[-1] == ' ')
                    k--;
                const char *v = eq + 1;
                while (v < le && *v == ' ')
                    v++;
                snprintf(out[n].name, sizeof out[n].name, "[%s] %.*s", section, (int)(k - s), s);
                out[n].value = v;
                out[n].value_len = (size_t)(le - v);
                n++;
            }
        }
        s = le + 1;
    }
    return n;
}

static const def_line *def_find(const def_line *lines, size_t n, const char *name)
{
    for (size_t i = 0; i < n; i++)
        if (strcmp(lines[i].name, name) == 0)
            return &lines[i];
    return NULL;
}

static int same_value(const def_line *x, const def_line *y)
{
    return x->value_len == y->value_len && memcmp(x->value, y->value, x->value_len) == 0;
}

/* Appends "name: A (a_what) vs B (b_what)" for each key of `a` that `b` lacks or holds
   otherwise; with `only_missing`, only the keys `b` lacks, less those that hold the value the
   `dflt` lines give them. */
static size_t diff_into(const def_line *a, size_t na, const def_line *b, size_t nb,
                        const def_line *dflt, size_t nd, const char *a_what, const char *b_what,
                        int only_missing, char *out, size_t size, size_t used, size_t *count)
{
    for (size_t i = 0; i < na; i++) {
        const def_line *o = def_find(b, nb, a[i].name);
        if (o && (only_missing || same_value(o, &a[i])))
            continue;
        const def_line *d = o ? NULL : def_find(dflt, nd, a[i].name);
        if (d && same_value(d, &a[i]))
            continue;
        (*count)++;
        if (used >= size)
            continue;
        if (o)
            used += (size_t)snprintf(out + used, size - used, "%s%s = %.*s (%s) vs %.*s (%s)",
                                     *count > 1 ? "; " : "", a[i].name, (int)a[i].value_len,
                                     a[i].value, a_what, (int)o->value_len, o->value, b_what);
        else
            used += (size_t)snprintf(out + used, size - used, "%s%s only in %s",
                                     *count > 1 ? "; " : "", a[i].name, a_what);
    }
    return used;
}

/* The comparison of both functions below: `dflt` (NULL: none) is the default definition's
   text, whose values a key only `b` has may hold. */
static size_t definition_diff(const char *a, size_t a_len, const char *a_what, const char *b,
                              size_t b_len, const char *b_what, const char *dflt, size_t dflt_len,
                              char *out, size_t size)
{
    enum { CAP = 512 };
    def_line *la = malloc(CAP * sizeof *la), *lb = malloc(CAP * sizeof *lb);
    def_line *ld = dflt ? malloc(CAP * sizeof *ld) : NULL;
    if (!la || !lb || (dflt && !ld)) {
        free(la);
        free(lb);
        free(ld);
        snprintf(out, size, "(out of memory comparing definitions)");
        return 1;
    }
    size_t na = def_lines(a, a_len, la, CAP), nb = def_lines(b, b_len, lb, CAP);
    size_t nd = dflt ? def_lines(dflt, dflt_len, ld, CAP) : 0;
    size_t count = 0;
    if (size)
        out[0] = '\0';
    size_t used = diff_into(la, na, lb, nb, NULL, 0, a_what, b_what, 0, out, size, 0, &count);
    diff_into(lb, nb, la, na, ld, nd, b_what, a_what, 1, out, size, used, &count);
    free(la);
    free(lb);
    free(ld);
    return count;
}

size_t gs_scene_definition_diff(const char *a, size_t a_len, const char *a_what, const char *b,
                                size_t b_len, const char *b_what, char *out, size_t size)
{
    return definition_diff(a, a_len, a_what, b, b_len, b_what, NULL, 0, out, size);
}

size_t gs_scene_stored_definition_diff(const char *stored, size_t stored_len,
                                       const char *stored_what, const char *now, size_t now_len,
                                       const char *now_what, char *out, size_t size)
{
    gs_scene *d = malloc(sizeof *d);
    char *text = NULL;
    size_t len = 0;
    FILE *f = d ? open_memstream(&text, &len) : NULL;
    int ok = f != NULL;
    if (ok) {
        gs_scene_defaults(d);
        ok = gs_scene_write_definition(d, f) == GS_OK;
    }
    if (f && fclose(f) != 0)
        ok = 0;
    free(d);
    if (!ok) {
        free(text);
        snprintf(out, size, "(out of memory comparing definitions)");
        return 1;
    }
    size_t n = definition_diff(stored, stored_len, stored_what, now, now_len, now_what, text, len,
                               out, size);
    free(text);
    return n;
}

void gs_scene_print_info(const gs_scene *scene, FILE *out)
{
    const gs_sim_def *d = &scene->sim;
    double w = 2 * M_PI * d->tray_frequency;
    fprintf(out, "preset %s\n\n[derived]\n", scene->name);
    fprintf(out, "trajectory_generation = %d (the core's: same definition and seed, same bytes)\n",
            GS_SIM_TRAJECTORY_GENERATION);
    fprintf(out, "n_c = %ld\nn_p = %ld\ncompacity = %.6f\n", d->n_c, d->n_p,
            gs_sim_def_compacity(d));
    fprintf(out, "tray_velocity_amplitude = %.6g m/s\n", d->tray_amplitude * w);
    fprintf(out, "noise_reading = %s (bath variance per component sigma^2/(%sm gamma))\n",
            gs_noise_reading_name((gs_noise_reading)d->noise_reading),
            d->noise_reading == GS_NOISE_VECTOR ? "2 " : "");
    fprintf(out, "end_wall_amplitude = %.6g m\n", d->end_wall_amplitude);
    const char *names[] = {"c", "p"};
    for (int s = 0; s < GS_SPECIES_COUNT; s++) {
        const gs_species_def *sp = &d->species[s];
        double tau = gs_sim_def_tau(d, (gs_species)s);
        double amp =
            sp->driven && isfinite(tau) ? d->tray_amplitude / sqrt(1 + w * w * tau * tau) : 0;
        double var_x = gs_sim_def_bath_variance(d, (gs_species)s, 0);
        double var_y = gs_sim_def_bath_variance(d, (gs_species)s, 1);
        double rms_x = sqrt(var_x), rms_y = sqrt(var_y), rms = sqrt(var_x + var_y);
        double drive = d->tray_amplitude * w;
        fprintf(out, "tau_%s = %.6g s\n", names[s], tau);
        fprintf(out, "lone_amplitude_%s = %.6g m\n", names[s], amp);
        fprintf(out, "lone_phase_lag_%s = %.6g rad\n", names[s], isfinite(tau) ? atan(w * tau) : 0);
        fprintf(out, "rms_velocity_%s = %.6g, %.6g m/s (x, y)\n", names[s], rms_x, rms_y);
        /* the paper's F: the bath's rms velocity is A w / F; which velocity it means is what
           the two noise readings disagree on, so both are printed */
        fprintf(out, "bath_rms_speed_%s = %.6g m/s (the vector, sqrt(<v_x^2> + <v_y^2>))\n",
                names[s], rms);
        fprintf(out,
                "F_%s = %.4g per component (A w / rms v_x), %.4g for the vector (A w / rms |v|)\n",
                names[s], rms_x > 0 ? drive / rms_x : INFINITY, rms > 0 ? drive / rms : INFINITY);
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
