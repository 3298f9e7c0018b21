/* A study (granseg/study.h). Members merge by their simulation definition
   text, not by its digest, so that two members share a run only when every key of the
   simulation is equal. A distinct simulation costs its longest member's simulation part once
   plus each distinct observer's own measures, images and output (the observers read the one
   trajectory); run separately, every member pays its whole plan. */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "granseg/atomic_file.h"
#include "granseg/caption.h"
#include "granseg/fs_util.h"
#include "granseg/path.h"
#include "granseg/plan.h"
#include "granseg/png_writer.h"
#include "granseg/store.h"
#include "granseg/study.h"

/* "fig07" from "fig07_voronoi_hist", else the whole name. */
static void figure_dir(const char *name, char *dir, size_t size)
{
    if (strncmp(name, "fig", 3) == 0 && name[3] >= '0' && name[3] <= '9' && name[4] >= '0' &&
        name[4] <= '9')
        snprintf(dir, size, "%.5s", name);
    else
        snprintf(dir, size, "%.31s", name);
}

void gs_study_free(gs_study *p)
{
    for (size_t i = 0; p->figures && i < p->n_figures; i++)
        free(p->figures[i].members);
    for (size_t i = 0; p->items && i < p->n_items; i++) {
        free(p->items[i].scene);
        free(p->items[i].definition);
        free(p->items[i].observer);
    }
    for (size_t i = 0; p->sims && i < p->n_sims; i++)
        free(p->sims[i].items);
    free(p->figures);
    free(p->items);
    free(p->sims);
    memset(p, 0, sizeof *p);
}

/* A member's scene: the preset with the command line's overrides (the sweep's own excepted, as
   a batch member has them) and then the member's. */
static gs_status member_scene(const gs_study_figure *f, const gs_member *m, char *const *sets,
                              size_t n_sets, gs_scene *scene)
{
    char **all = calloc(n_sets + GS_SWEEP_MAX_SETS + 1, sizeof *all);
    if (!all)
        return gs_error(GS_ERR_NOMEM, "study: cannot allocate");
    size_t k = 0;
    for (size_t i = 0; i < n_sets; i++)
        if (strncmp(sets[i], "sweep.", 6) != 0)
            all[k++] = sets[i];
    for (size_t i = 0; i < m->n_sets; i++)
        all[k++] = (char *)m->sets[i];
    gs_status s = gs_scene_load(f->preset, all, k, scene);
    free(all);
    return s;
}

gs_status gs_study_load(const char *const *presets, size_t n_presets, char *const *sets,
                        size_t n_sets, gs_study *p)
{
    memset(p, 0, sizeof *p);
    p->figures = calloc(n_presets ? n_presets : 1, sizeof *p->figures);
    if (!p->figures)
        return gs_error(GS_ERR_NOMEM, "study: cannot allocate %zu figures", n_presets);
    gs_status s = GS_OK;
    size_t total = 0;
    for (size_t i = 0; !s && i < n_presets; i++) {
        gs_study_figure *f = &p->figures[i];
        s = gs_path_format(f->preset, sizeof f->preset, "%s", presets[i]);
        if (!s)
            s = gs_sweep_load(presets[i], sets, n_sets, &f->sweep);
        if (!s)
            s = gs_sweep_expand(&f->sweep, presets[i], sets, n_sets, &f->members, &f->n_members);
        if (s) {
            /* a message that starts with the preset's own file:line names it already */
            char why[1500];
            snprintf(why, sizeof why, "%s", gs_last_error());
            size_t len = strlen(presets[i]);
            if (strncmp(why, presets[i], len) != 0 || why[len] != ':')
                s = gs_error(s, "%s: %s", presets[i], why);
            break;
        }
        p->n_figures = i + 1;
        const char *base = strrchr(presets[i], '/');
        base = base ? base + 1 : presets[i];
        snprintf(f->name, sizeof f->name, "%.*s", (int)strcspn(base, "."), base);
        figure_dir(f->name, f->dir, sizeof f->dir);
        /* two figures in one directory would overwrite each other's members */
        for (size_t j = 0; !s && j < i; j++)
            if (strcmp(p->figures[j].dir, f->dir) == 0)
                s = gs_error(GS_ERR_INVALID, "%s and %s both draw into %s/: name one otherwise",
                             p->figures[j].preset, f->preset, f->dir);
        f->is_run = f->sweep.n_axes == 0 && f->sweep.runs == 1;
        f->first_item = total;
        total += f->n_members;
    }
    if (!s) {
        p->items = calloc(total ? total : 1, sizeof *p->items);
        p->sims = calloc(total ? total : 1, sizeof *p->sims);
        if (!p->items || !p->sims)
            s = gs_error(GS_ERR_NOMEM, "study: cannot allocate %zu members", total);
    }
    for (size_t fi = 0; !s && fi < p->n_figures; fi++) {
        gs_study_figure *f = &p->figures[fi];
        for (size_t mi = 0; !s && mi < f->n_members; mi++) {
            gs_study_item *it = &p->items[p->n_items];
            it->figure = fi;
            it->member = mi;
            it->scene = malloc(sizeof *it->scene);
            if (!it->scene) {
                s = gs_error(GS_ERR_NOMEM, "study: cannot allocate a scene");
                break;
            }
            p->n_items++;
            s = member_scene(f, &f->members[mi], sets, n_sets, it->scene);
            if (!s)
                s = gs_store_definition(it->scene, &it->definition);
            if (!s)
                s = gs_store_observer_text(it->scene, &it->observer);
            if (s) {
                char why[1500];
                snprintf(why, sizeof why, "%s", gs_last_error());
                s = gs_error(s, "%s member %s: %s", f->preset, f->members[mi].dir, why);
                break;
            }
            gs_plan plan;
            gs_plan_make(it->scene, &plan);
            it->cost = gs_plan_cost(&plan);
            it->cost_sim = plan.cost_sim;
        }
    }
    /* merge by definition; within a simulation, observers by their text */
    for (size_t i = 0; !s && i < p->n_items; i++) {
        gs_study_item *it = &p->items[i];
        size_t k = 0;
        while (k < p->n_sims && strcmp(p->items[p->sims[k].items[0]].definition, it->definition))
            k++;
        if (k == p->n_sims) {
            p->sims[k].items = calloc(p->n_items, sizeof(size_t));
            if (!p->sims[k].items) {
                s = gs_error(GS_ERR_NOMEM, "study: cannot allocate");
                break;
            }
            p->n_sims++;
        }
        gs_study_sim *sim = &p->sims[k];
        it->sim = k;
        it->first_observer = 1;
        for (size_t j = 0; j < sim->n_items; j++)
            if (strcmp(p->items[sim->items[j]].observer, it->observer) == 0)
                it->first_observer = 0;
        sim->items[sim->n_items++] = i;
        sim->n_observers += (size_t)it->first_observer;
    }
    for (size_t k = 0; !s && k < p->n_sims; k++) {
        gs_study_sim *sim = &p->sims[k];
        double longest = 0, extra = 0;
        for (size_t j = 0; j < sim->n_items; j++) {
            const gs_study_item *it = &p->items[sim->items[j]];
            longest = it->cost_sim > longest ? it->cost_sim : longest;
            if (it->first_observer)
                extra += it->cost - it->cost_sim;
        }
        sim->cost = longest + extra;
        p->cost_shared += sim->cost;
    }
    for (size_t i = 0; !s && i < p->n_items; i++)
        p->cost_separate += p->items[i].cost;
    if (s)
        gs_study_free(p);
    return s;
}

void gs_study_print(const gs_study *p, FILE *out)
{
    fprintf(out, "[study]\n");
    for (size_t fi = 0; fi < p->n_figures; fi++) {
        const gs_study_figure *f = &p->figures[fi];
        size_t shared = 0;
        double cost = 0;
        for (size_t mi = 0; mi < f->n_members; mi++) {
            const gs_study_item *it = &p->items[f->first_item + mi];
            shared += p->sims[it->sim].n_items > 1;
            cost += it->cost;
        }
        fprintf(out, "%s (%s): %zu member%s, %zu shared, est. %.3g s alone\n", f->dir, f->preset,
                f->n_members, f->n_members == 1 ? "" : "s", shared, cost);
        for (size_t mi = 0; mi < f->n_members; mi++) {
            const gs_study_item *it = &p->items[f->first_item + mi];
            const gs_study_sim *sim = &p->sims[it->sim];
            fprintf(out, "  %s: C = %.4f, sim %zu", f->is_run ? "run" : f->members[mi].dir,
                    f->members[mi].compacity, it->sim);
            if (sim->n_items > 1) {
                fprintf(out, ", shared with");
                for (size_t j = 0; j < sim->n_items; j++) {
                    const gs_study_item *o = &p->items[sim->items[j]];
                    if (o == it)
                        continue;
                    const gs_study_figure *of = &p->figures[o->figure];
                    fprintf(out, " %s%s%s", of->dir, of->is_run ? "" : "/",
                            of->is_run ? "" : of->members[o->member].dir);
                }
            }
            fprintf(out, "\n");
        }
    }
    fprintf(out, "\n[simulations]\n");
    for (size_t k = 0; k < p->n_sims; k++) {
        const gs_study_sim *sim = &p->sims[k];
        char hex[65]; /* the run's directory name in the store */
        gs_store_digest(p->items[sim->items[0]].definition, hex);
        fprintf(out, "sim %zu: %.*s, %zu member%s, %zu observer%s, est. %.3g s\n", k,
                GS_STORE_KEY_HEX, hex, sim->n_items, sim->n_items == 1 ? "" : "s", sim->n_observers,
                sim->n_observers == 1 ? "" : "s", sim->cost);
    }
    fprintf(out, "\ndistinct simulations = %zu (of %zu members)\n", p->n_sims, p->n_items);
    fprintf(out, "estimated cost = %.1e s shared, %.1e s separately\n", p->cost_shared,
            p->cost_separate);
}

void gs_study_print_measured(const gs_study *p, const char *store, FILE *out)
{
    size_t n = 0;
    double took = 0, planned = 0;
    fprintf(out, "\n[measured]\n");
    for (size_t k = 0; k < p->n_sims; k++) {
        double cpu;
        /* a simulation still running or stopped at a checkpoint has not yet taken its whole
           cost: only finished ones compare with their estimate */
        int complete;
        double done = gs_study_sim_progress(p, k, store, &complete);
        if (!complete) {
            /* one stopped at its checkpoints: how far it got, and the estimate of the rest (a
               running one's checkpoints are only its latest) */
            if (done > 0 && !gs_study_sim_running(p, k, store))
                fprintf(out, "sim %zu: stopped at %.0f %% of its run, est. %.3g s left\n", k,
                        100 * done, p->sims[k].cost * (1 - done));
            continue;
        }
        if (!gs_study_sim_cpu(p, k, store, &cpu))
            continue;
        fprintf(out, "sim %zu: took %.3g s, est. %.3g s (%+.0f %%)\n", k, cpu, p->sims[k].cost,
                p->sims[k].cost > 0 ? 100 * (p->sims[k].cost / cpu - 1) : 0.0);
        n++;
        took += cpu;
        planned += p->sims[k].cost;
    }
    fprintf(out,
            "measured = %zu of %zu simulations finished in %s with their CPU: %.3g s, "
            "est. %.3g s",
            n, p->n_sims, store, took, planned);
    if (took > 0)
        fprintf(out, " (%+.0f %%)", 100 * (planned / took - 1));
    fprintf(out, "\n");
}

void gs_study_scale(gs_study *p, double factor)
{
    for (size_t i = 0; i < p->n_items; i++) {
        p->items[i].cost *= factor;
        p->items[i].cost_sim *= factor;
    }
    for (size_t k = 0; k < p->n_sims; k++)
        p->sims[k].cost *= factor;
    p->cost_shared *= factor;
    p->cost_separate *= factor;
}

void gs_study_order(const gs_study *p, size_t *order)
{
    for (size_t k = 0; k < p->n_sims; k++)
        order[k] = k;
    /* insertion sort, stable: equal costs keep their plan order */
    for (size_t i = 1; i < p->n_sims; i++) {
        size_t v = order[i], j = i;
        while (j > 0 && p->sims[order[j - 1]].cost < p->sims[v].cost) {
            order[j] = order[j - 1];
            j--;
        }
        order[j] = v;
    }
}

static gs_status sim_scenes(const gs_study *p, size_t k, const gs_scene ***out)
{
    const gs_study_sim *sim = &p->sims[k];
    const gs_scene **scenes = calloc(sim->n_items ? sim->n_items : 1, sizeof *scenes);
    if (!scenes)
        return gs_error(GS_ERR_NOMEM, "study: cannot allocate");
    for (size_t j = 0; j < sim->n_items; j++)
        scenes[j] = p->items[sim->items[j]].scene;
    *out = scenes;
    return GS_OK;
}

gs_status gs_study_run_sim(const gs_study *p, size_t k, const char *store, int quiet, long cores)
{
    if (k >= p->n_sims)
        return gs_error(GS_ERR_INVALID, "study: --sim %zu: there are %zu distinct simulations", k,
                        p->n_sims);
    const gs_scene **scenes = NULL;
    gs_status s = sim_scenes(p, k, &scenes);
    if (!s)
        s = gs_store_run(store, scenes, p->sims[k].n_items, quiet, cores);
    free(scenes);
    return s;
}

double gs_study_sim_progress(const gs_study *p, size_t k, const char *store, int *complete)
{
    /* the store runs the observers stopped at one time together, each such group to the end
       of its longest, then the fresh ones together: the rest is the sum of the groups' */
    enum { GROUPS = 16 };
    double at[GROUPS], rest[GROUPS], longest = 0;
    size_t groups = 0;
    int all_complete = 1, too_many_stops = 0;
    const gs_study_sim *sim = &p->sims[k];
    for (size_t j = 0; j < sim->n_items; j++) {
        const gs_scene *sc = p->items[sim->items[j]].scene;
        double d = sc->run.duration;
        longest = fmax(longest, d);
        if (gs_store_complete(store, &sc, 1))
            continue;
        all_complete = 0;
        double t = gs_store_checkpoint_time(store, sc);
        size_t g = 0;
        while (g < groups && at[g] != t)
            g++;
        if (g == GROUPS) {
            too_many_stops = 1; /* more stops than kept apart: as if all were fresh */
            break;              /* and not complete: nothing more to read */
        }
        if (g == groups) {
            at[groups] = t;
            rest[groups++] = 0;
        }
        rest[g] = fmax(rest[g], d - t);
    }
    if (complete)
        *complete = all_complete;
    if (!(longest > 0) || too_many_stops)
        return 0;
    double left = 0;
    for (size_t g = 0; g < groups; g++)
        left += rest[g];
    return fmax(0, 1 - left / longest);
}

int gs_study_sim_running(const gs_study *p, size_t k, const char *store)
{
    const gs_study_sim *sim = &p->sims[k];
    for (size_t j = 0; j < sim->n_items; j++)
        if (gs_store_running(store, p->items[sim->items[j]].scene))
            return 1;
    return 0;
}

size_t gs_study_sim_cpu(const gs_study *p, size_t k, const char *store, double *cpu)
{
    char dir[PATH_MAX], log[PATH_MAX];
    *cpu = 0;
    if (gs_store_run_dir(store, p->items[p->sims[k].items[0]].definition, dir, sizeof dir) ||
        gs_path_join(log, sizeof log, dir, "log.txt"))
        return 0;
    FILE *f = fopen(log, "rb");
    if (!f)
        return 0;
    size_t n = 0, prefix = strlen(GS_STUDY_CPU_RECORD);
    char line[512];
    while (fgets(line, sizeof line, f)) {
        double x;
        if (strncmp(line, GS_STUDY_CPU_RECORD " ", prefix + 1) == 0 &&
            sscanf(line + prefix, " %lf s of CPU", &x) == 1 && x >= 0) {
            *cpu += x;
            n++;
        }
    }
    fclose(f);
    return n;
}

void gs_study_sim_members(const gs_study *p, size_t k, int short_names, char *text, size_t size)
{
    size_t used = 0;
    text[0] = 0;
    const gs_study_sim *sim = &p->sims[k];
    for (size_t j = 0; j < sim->n_items && used < size; j++) {
        const gs_study_item *it = &p->items[sim->items[j]];
        const gs_study_figure *f = &p->figures[it->figure];
        const char *m = f->members[it->member].dir;
        int n;
        if (short_names)
            n = snprintf(text + used, size - used, "%s%s", j ? ", " : "", m);
        else
            n = snprintf(text + used, size - used, "%s%s%s%s", j ? ", " : "", f->dir,
                         f->is_run ? "" : "/", f->is_run ? "" : m);
        used += n > 0 ? (size_t)n : 0;
    }
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

int gs_study_member_present(const gs_study *p, size_t fi, size_t mi, const char *dir)
{
    char path[PATH_MAX];
    /* a path too long is not present: drawing the member reports it */
    return gs_path_format(path, sizeof path, "%s/%s/.done", dir, p->figures[fi].members[mi].dir) ==
               GS_OK &&
           exists(path);
}

/* One member's products from the store into `dest`, with the batch's `.done` marker. */
static gs_status draw_member(const gs_study_item *it, const char *store, const char *dest)
{
    gs_status s = gs_store_copy_out(store, it->scene, dest);
    if (!s) {
        char done[PATH_MAX];
        s = gs_path_join(done, sizeof done, dest, ".done");
        if (!s)
            s = gs_write_file_atomic(done, "finished\n", 9);
    }
    return s;
}

/* A sweep that aggregates nothing but whose members draw figures (figure 2: snapshots at three
   compacities) gets them as one image at the top of its directory, figure.png: the members'
   figures one under the other, in member order, so that the figure reads as the paper draws
   it, each row named by its member's compacity at its right end. Members without a figure, or
   of another size than the first, leave it out. */
/* "C = 0.446" on a plate at the lower right of each of the n rows of `all`, row_height px
   each: the figure's rows differ by their compacity, which the members' own figures do not
   say. Black on white reads the same in either byte order of the pixels. */
static gs_status label_rows(gs_image *all, const gs_study_figure *f, size_t n, int row_height)
{
    cairo_surface_t *surf = cairo_image_surface_create_for_data(
        all->pixels, CAIRO_FORMAT_ARGB32, all->width, all->height, all->width * 4);
    cairo_t *cr = cairo_create(surf);
    double size = row_height / 12.0 + 4;
    for (size_t i = 0; i < n; i++) {
        char text[48];
        snprintf(text, sizeof text, "C = %.3f", f->members[i].compacity);
        cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
        cairo_set_font_size(cr, size);
        cairo_text_extents_t e;
        cairo_text_extents(cr, text, &e);
        gs_caption_show(cr, all->width - e.x_advance - 0.6 * size,
                        (double)(i + 1) * row_height - 0.4 * size, text, size, GS_CAPTION_BOLD);
    }
    return gs_caption_finish(cr, surf);
}

static gs_status stack_member_figures(const gs_study_figure *f, const char *dir)
{
    gs_image *rows = calloc(f->n_members ? f->n_members : 1, sizeof *rows);
    if (!rows)
        return gs_error(GS_ERR_NOMEM, "%s: cannot allocate the figure", dir);
    size_t n = 0;
    gs_status s = GS_OK;
    for (size_t mi = 0; !s && mi < f->n_members; mi++) {
        char path[PATH_MAX];
        s = gs_path_format(path, sizeof path, "%s/%s/figure.png", dir, f->members[mi].dir);
        if (s || !exists(path)) {
            n = 0;
            break;
        }
        s = gs_png_read(path, &rows[n]);
        if (!s && (rows[n].width != rows[0].width || rows[n].height != rows[0].height))
            s = gs_error(GS_ERR_INVALID, "%s: %d x %d px, the first member's figure %d x %d", path,
                         rows[n].width, rows[n].height, rows[0].width, rows[0].height);
        n += !s;
    }
    if (!s && n > 1) {
        gs_image all = {0};
        size_t row_bytes = 4 * (size_t)rows[0].width * (size_t)rows[0].height;
        s = gs_image_resize(&all, rows[0].width, rows[0].height * (int)n);
        for (size_t i = 0; !s && i < n; i++)
            memcpy(all.pixels + i * row_bytes, rows[i].pixels, row_bytes);
        if (!s)
            s = label_rows(&all, f, n, rows[0].height);
        char path[PATH_MAX];
        if (!s)
            s = gs_path_join(path, sizeof path, dir, "figure.png");
        if (!s)
            s = gs_png_write(path, &all, GS_PNG_SMALL);
        gs_image_free(&all);
    }
    for (size_t i = 0; i < f->n_members; i++)
        gs_image_free(&rows[i]);
    free(rows);
    return s;
}

gs_status gs_study_draw_batch(const gs_study *p, size_t fi, const gs_aggregate_target *opt,
                              long sim)
{
    const gs_study_figure *f = &p->figures[fi];
    gs_status s = gs_fs_mkdir_p(opt->out_dir);
    for (size_t mi = 0; !s && mi < f->n_members; mi++) {
        const gs_study_item *it = &p->items[f->first_item + mi];
        if (sim >= 0 && it->sim != (size_t)sim)
            continue;
        if (gs_study_member_present(p, fi, mi, opt->out_dir))
            continue;
        /* a finished observer whose files differ from its manifest is drawn to be refused,
           naming the file, rather than left out of the figure unsaid */
        if (!gs_store_finished(opt->store, it->scene))
            continue;
        char dest[PATH_MAX];
        s = gs_path_join(dest, sizeof dest, opt->out_dir, f->members[mi].dir);
        if (!s)
            s = draw_member(it, opt->store, dest);
        if (s) {
            char why[1500];
            snprintf(why, sizeof why, "%s", gs_last_error());
            s = gs_error(s, "member %s: %s", f->members[mi].dir, why);
        }
    }
    if (!s && sim < 0 && f->sweep.aggregate != GS_AGGREGATE_NONE)
        s = gs_aggregate_write(opt, &f->sweep, f->members, f->n_members);
    else if (!s && sim < 0)
        s = stack_member_figures(f, opt->out_dir);
    return s;
}

gs_status gs_study_draw(const gs_study *p, const char *store, const char *out_dir, int quiet)
{
    gs_status s = GS_OK;
    for (size_t fi = 0; !s && fi < p->n_figures; fi++) {
        const gs_study_figure *f = &p->figures[fi];
        char dir[PATH_MAX];
        s = gs_path_join(dir, sizeof dir, out_dir, f->dir);
        for (size_t mi = 0; !s && mi < f->n_members; mi++) {
            const gs_study_item *it = &p->items[f->first_item + mi];
            char dest[PATH_MAX];
            s = f->is_run ? gs_path_format(dest, sizeof dest, "%s", dir)
                          : gs_path_join(dest, sizeof dest, dir, f->members[mi].dir);
            if (!s)
                s = f->is_run ? gs_store_copy_out(store, it->scene, dest)
                              : draw_member(it, store, dest);
        }
        if (!s && !f->is_run && f->sweep.aggregate != GS_AGGREGATE_NONE) {
            gs_aggregate_target opt = {.preset = f->preset, .out_dir = dir, .quiet = quiet};
            s = gs_aggregate_write(&opt, &f->sweep, f->members, f->n_members);
        } else if (!s && !f->is_run) {
            s = stack_member_figures(f, dir);
        }
        if (s) {
            char why[1500];
            snprintf(why, sizeof why, "%s", gs_last_error());
            s = gs_error(s, "%s: %s", f->dir, why);
        }
    }
    return s;
}
