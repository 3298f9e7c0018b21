/* A study command end to end (granseg/execute.h). The workers and Slurm tasks may start in
   another directory, so every path on their command line is absolute: the directories are
   created first, so that realpath can resolve them. */
#include "granseg/execute.h"

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "granseg/calibration.h"
#include "granseg/clock.h"
#include "granseg/fs_util.h"
#include "granseg/path.h"
#include "granseg/pool.h"
#include "granseg/report.h"
#include "granseg/sim.h"
#include "granseg/slurm.h"
#include "granseg/study.h"

/* Everything a command holds while it runs, freed by context_free. */
typedef struct context {
    const gs_study_request *req;
    int batch;
    gs_study study;
    gs_scene base;  /* a batch's base: its name is the default directory's */
    char **presets; /* the presets as loaded (paper: absolute) */
    size_t n_presets;
    char store[PATH_MAX], out[PATH_MAX], presets_dir[PATH_MAX], preset[PATH_MAX], exe[PATH_MAX];
    char out_given[PATH_MAX]; /* the directory as the user named it: messages, titles */
    double cost_started;      /* the plan's cost of the simulations the pool started [CPU s] */
    char **argv;              /* the workers' command line */
    size_t argc;
} context;

static void context_free(context *c)
{
    for (size_t i = 0; i < c->n_presets; i++)
        free(c->presets[i]);
    free(c->presets);
    free(c->argv);
    gs_study_free(&c->study);
}

/* Reads "1,3-6" into wanted[1..99]. */
static int parse_figures(const char *text, int *wanted)
{
    const char *c = text;
    while (*c) {
        char *end;
        long a = strtol(c, &end, 10), b = a;
        if (end == c)
            return 0;
        c = end;
        if (*c == '-') {
            b = strtol(c + 1, &end, 10);
            if (end == c + 1)
                return 0;
            c = end;
        }
        if (a < 1 || b > 99 || a > b)
            return 0;
        for (long k = a; k <= b; k++)
            wanted[k] = 1;
        if (*c == ',')
            c++;
        else if (*c)
            return 0;
    }
    return 1;
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* "figNN_*.ini": its NN, else 0. */
static int figure_number(const char *name)
{
    size_t len = strlen(name);
    if (strncmp(name, "fig", 3) != 0 || len < 10 || name[3] < '0' || name[3] > '9' ||
        name[4] < '0' || name[4] > '9' || name[5] != '_' || strcmp(name + len - 4, ".ini") != 0)
        return 0;
    return (name[3] - '0') * 10 + (name[4] - '0');
}

static gs_status add_preset(context *c, const char *path)
{
    char **l = realloc(c->presets, (c->n_presets + 1) * sizeof *l);
    if (!l)
        return gs_error(GS_ERR_NOMEM, "%s: cannot allocate", c->req->command);
    c->presets = l;
    c->presets[c->n_presets] = strdup(path);
    if (!c->presets[c->n_presets])
        return gs_error(GS_ERR_NOMEM, "%s: cannot allocate", c->req->command);
    c->n_presets++;
    return GS_OK;
}

/* The figNN_*.ini files of the presets directory that --figures names (every one without it),
   sorted by name. */
static gs_status find_presets(context *c)
{
    const char *dir = c->req->presets_dir ? c->req->presets_dir : "presets";
    int wanted[100] = {0}, found[100] = {0};
    const char *figures = c->req->figures;
    if (figures && !parse_figures(figures, wanted))
        return gs_error(GS_ERR_INVALID,
                        "--figures %s: not a list of figure numbers 1 to 99 (1,3-6)", figures);
    DIR *d = opendir(dir);
    if (!d)
        return gs_error(GS_ERR_INVALID, "--presets %s: cannot open the directory", dir);
    gs_status s = GS_OK;
    struct dirent *e;
    while (!s && (e = readdir(d)) != NULL) {
        int num = figure_number(e->d_name);
        if (num == 0 || (figures && !wanted[num]))
            continue;
        found[num] = 1;
        char path[PATH_MAX];
        s = gs_path_join(path, sizeof path, dir, e->d_name);
        if (!s)
            s = add_preset(c, path);
    }
    closedir(d);
    if (s)
        return s;
    qsort(c->presets, c->n_presets, sizeof *c->presets, by_name);
    for (int num = 1; figures && num < 100; num++)
        if (wanted[num] && !found[num])
            return gs_error(GS_ERR_INVALID, "--figures: no fig%02d_*.ini in %s", num, dir);
    if (c->n_presets == 0)
        return gs_error(GS_ERR_INVALID, "no figNN_*.ini presets in %s", dir);
    if (!realpath(dir, c->presets_dir))
        return gs_error(GS_ERR_IO, "%s: %s", dir, strerror(errno));
    return GS_OK;
}

/* The presets named on the command line: a batch's as given, a paper's made absolute. */
static gs_status named_presets(context *c)
{
    const gs_study_request *r = c->req;
    if (r->presets_dir || r->figures)
        return gs_error(GS_ERR_INVALID, "preset files and --figures or --presets exclude each "
                                        "other: name the presets, or pick figures");
    for (size_t i = 0; i < r->n_presets; i++) {
        char abs[PATH_MAX];
        if (!c->batch && !realpath(r->presets[i], abs))
            return gs_error(GS_ERR_INVALID, "%s: %s", r->presets[i], strerror(errno));
        gs_status s = add_preset(c, c->batch ? r->presets[i] : abs);
        if (s)
            return s;
    }
    return GS_OK;
}

/* Loads the presets and merges their members: every error here is the request's. */
static gs_status load(context *c)
{
    const gs_study_request *r = c->req;
    gs_status s = r->presets ? named_presets(c) : find_presets(c);
    if (!s && c->batch)
        s = gs_scene_load_base(c->presets[0], r->sets, r->n_sets, &c->base);
    if (!s)
        s = gs_study_load((const char *const *)c->presets, c->n_presets, r->sets, r->n_sets,
                          &c->study);
    if (s)
        return s;
    const char *out = r->out_dir;
    char dflt[PATH_MAX];
    if (!out && c->batch) {
        s = gs_path_join(dflt, sizeof dflt, "output", c->base.name);
        if (s)
            return s;
        out = dflt;
    }
    return gs_path_format(c->out_given, sizeof c->out_given, "%s", out ? out : "output/paper");
}

static gs_status absolute_dir(const char *dir, char *abs)
{
    if (gs_fs_mkdir_p(dir) || !realpath(dir, abs))
        return gs_error(GS_ERR_IO, "%s: cannot create or resolve the directory", dir);
    return GS_OK;
}

/* The absolute directories and preset, the binary, and the command line each worker (and
   Slurm task) runs before its own `--sim K --quiet`. */
static gs_status prepare(context *c)
{
    const gs_study_request *r = c->req;
    gs_status s = absolute_dir(r->store ? r->store : "output/runs", c->store);
    if (!s)
        s = absolute_dir(c->out_given, c->out);
    if (s)
        return s;
    if (c->batch && !realpath(c->presets[0], c->preset))
        return gs_error(GS_ERR_IO, "%s: cannot resolve the path", c->presets[0]);
    ssize_t len = readlink("/proc/self/exe", c->exe, sizeof c->exe - 1);
    if (len <= 0)
        return gs_error(GS_ERR_IO, "cannot read /proc/self/exe");
    c->exe[len] = 0;
    c->argv = calloc(2 * r->n_sets + c->n_presets + 16, sizeof *c->argv);
    if (!c->argv)
        return gs_error(GS_ERR_NOMEM, "%s: cannot allocate", r->command);
    size_t n = 0;
    c->argv[n++] = c->exe;
    c->argv[n++] = (char *)r->command;
    if (c->batch) {
        c->argv[n++] = c->preset;
    } else if (r->presets) {
        for (size_t i = 0; i < c->n_presets; i++)
            c->argv[n++] = c->presets[i];
    } else {
        c->argv[n++] = (char *)"--presets";
        c->argv[n++] = c->presets_dir;
    }
    c->argv[n++] = (char *)"--store";
    c->argv[n++] = c->store;
    c->argv[n++] = (char *)"--out";
    c->argv[n++] = c->out;
    if (r->figures) {
        c->argv[n++] = (char *)"--figures";
        c->argv[n++] = (char *)r->figures;
    }
    for (size_t i = 0; i < r->n_sets; i++) {
        c->argv[n++] = (char *)"--set";
        c->argv[n++] = r->sets[i];
    }
    c->argc = n;
    return GS_OK;
}

static gs_aggregate_target batch_target(const context *c)
{
    /* the batch directory as given: messages name it so, and the members are drawn into it */
    return (gs_aggregate_target){.preset = c->presets[0],
                                 .out_dir = c->out_given,
                                 .store = c->store,
                                 .quiet = c->req->quiet};
}

/* Whether every member of a batch that distinct simulation `k` serves is finished in DIR. */
static int members_present(const context *c, size_t k)
{
    const gs_study_figure *fig = &c->study.figures[0];
    for (size_t i = 0; i < fig->n_members; i++)
        if (c->study.items[fig->first_item + i].sim == k &&
            !gs_study_member_present(&c->study, 0, i, c->out_given))
            return 0;
    return 1;
}

/* --sim K or --member K: one simulation in this process. A member's task draws what it ran; a
   worker's leaves that to its pool. A member whose simulation's members are all finished in
   DIR runs nothing. */
static gs_status run_one(context *c, int *bad_request)
{
    const gs_study_request *r = c->req;
    int member = r->action == GS_STUDY_MEMBER;
    const gs_study_figure *fig = &c->study.figures[0];
    size_t n = member ? fig->n_members : c->study.n_sims;
    if (r->index < 0 || (size_t)r->index >= n) {
        *bad_request = 1;
        return gs_error(GS_ERR_INVALID, "%s %ld: the %s has %zu %s", member ? "--member" : "--sim",
                        r->index, c->batch ? "sweep" : "study", n,
                        member ? "members" : "distinct simulations");
    }
    size_t k = member ? c->study.items[fig->first_item + (size_t)r->index].sim : (size_t)r->index;
    gs_status s = GS_OK;
    if (!member || !members_present(c, k))
        s = gs_study_run_sim(&c->study, k, c->store, r->quiet, r->cores);
    if (s == GS_ERR_INTERRUPTED)
        return gs_error(s,
                        "simulation %zu interrupted: its observers saved their checkpoints in %s; "
                        "run the same command again to resume",
                        k, c->store);
    if (!s && member) {
        gs_aggregate_target t = batch_target(c);
        s = gs_study_draw_batch(&c->study, 0, &t, (long)k);
    }
    return s;
}

static gs_status write_slurm(const context *c)
{
    const gs_study_request *r = c->req;
    gs_slurm_job job = {.command = r->command,
                        .dir = c->out,
                        .array_script = c->batch ? "batch.sbatch" : "paper.sbatch",
                        .after_script = c->batch ? "aggregate.sbatch" : "draw.sbatch",
                        .after_name = c->batch ? "collect" : "draw",
                        .after_option = c->batch ? "--collect" : "--draw",
                        .argv = c->argv,
                        .argc = c->argc,
                        .n_tasks = c->study.n_sims,
                        .submit = r->submit,
                        .quiet = r->quiet};
    gs_status s = gs_slurm_write(&job);
    if (!s && !r->submit && !r->quiet)
        fprintf(stderr, "granseg %s: wrote %s/%s (%zu tasks) and %s/%s\n", r->command, c->out_given,
                job.array_script, job.n_tasks, c->out_given, job.after_script);
    return s;
}

static gs_status draw(const context *c)
{
    if (!c->batch)
        return gs_study_draw(&c->study, c->store, c->out, c->req->quiet);
    gs_aggregate_target t = batch_target(c);
    return gs_study_draw_batch(&c->study, 0, &t, -1);
}

/* The pool, then the figures. A batch skips the simulations whose members are all finished in
   DIR, and draws its figure from whatever finished, failed simulations or not. */
static gs_status run_all(context *c)
{
    const gs_study_request *r = c->req;
    const gs_study *st = &c->study;
    /* the ETA's estimates in this host's CPU seconds; only this process calibrates, never a
       worker, and a calibration that cannot run leaves the reference host's estimates */
    gs_calibration cal;
    if (gs_calibration_get(r->command, r->quiet ? NULL : stderr, &cal)) {
        if (!r->quiet)
            fprintf(stderr, "granseg %s: %s; the ETA uses the reference host's estimates\n",
                    r->command, gs_last_error());
        memset(&cal, 0, sizeof cal);
        cal.factor = 1;
        cal.reference = 1;
    } else if (!r->quiet && !cal.reference) {
        fprintf(stderr, "granseg %s: ", r->command);
        gs_calibration_print(&cal, stderr);
    }
    if (!c->batch && !r->quiet)
        fprintf(stderr,
                "granseg paper: %zu figures, distinct simulations = %zu (of %zu members), "
                "estimated cost = %.1e s shared, %.1e s separately\n",
                st->n_figures, st->n_sims, st->n_items, st->cost_shared * cal.factor,
                st->cost_separate * cal.factor);
    unsigned char *skip = NULL;
    if (c->batch) {
        skip = malloc(st->n_sims ? st->n_sims : 1);
        if (!skip)
            return gs_error(GS_ERR_NOMEM, "batch: cannot allocate");
        for (size_t k = 0; k < st->n_sims; k++)
            skip[k] = (unsigned char)members_present(c, k);
    }
    long jobs = r->jobs > 0 ? r->jobs : gs_sim_cores_available();
    gs_pool pool = {.command = r->command,
                    .store = c->store,
                    .exe = c->exe,
                    .argv = c->argv,
                    .argc = c->argc,
                    .skip = skip,
                    .jobs = (int)jobs,
                    .cores = r->cores,
                    .quiet = r->quiet,
                    .host_factor = cal.factor};
    gs_pool_report rep;
    gs_status ran = gs_pool_run(st, &pool, &rep);
    c->cost_started = rep.cost_started;
    free(skip);
    if (ran == GS_ERR_INTERRUPTED || (ran && !c->batch))
        return ran;
    char why[1500] = "";
    if (ran)
        snprintf(why, sizeof why, "%s", gs_last_error());
    gs_status s = draw(c);
    if (!s && !r->quiet)
        fprintf(stderr, "granseg %s: wrote %s/\n", r->command, c->out_given);
    return s ? s : ran ? gs_error(ran, "%s", why) : GS_OK;
}

/* The directory's provenance and its pages, after its figures are drawn: the cost of the
   whole command (the workers' too) beside the plan's estimate of the simulations it started
   (those the store already held cost it nothing); a draw runs none, so it has no estimate. */
static gs_status write_report(const context *c, double wall0)
{
    gs_provenance p;
    gs_provenance_measure(c->batch ? "batch" : "paper", gs_wall_seconds() - wall0, &p);
    if (c->req->action != GS_STUDY_DRAW)
        p.estimate_s = c->cost_started;
    gs_status s = gs_provenance_write(c->out_given, &p);
    if (!s)
        s = gs_report_write(c->out_given);
    if (!s && !c->req->quiet)
        fprintf(stderr, "granseg %s: the page: %s/index.html\n", c->req->command, c->out_given);
    return s;
}

static void list_members(const context *c)
{
    const gs_study_figure *fig = &c->study.figures[0];
    for (size_t i = 0; i < fig->n_members; i++) {
        printf("%s", fig->members[i].dir);
        for (size_t j = 0; j < fig->members[i].n_sets; j++)
            printf(" %s", fig->members[i].sets[j]);
        printf("\n");
    }
}

gs_status gs_study_execute(const gs_study_request *req, int *bad_request)
{
    double wall0 = gs_wall_seconds();
    *bad_request = 0;
    /* static: a study with its scenes is large */
    static context c;
    memset(&c, 0, sizeof c);
    c.req = req;
    c.batch = strcmp(req->command, "batch") == 0;
    if (c.batch && (!req->presets || req->n_presets != 1))
        return gs_error(GS_ERR_INVALID, "batch: one preset");
    gs_status s = load(&c);
    if (s) {
        *bad_request = 1;
    } else if (req->action == GS_STUDY_LIST) {
        list_members(&c);
    } else if (!(s = prepare(&c))) {
        switch (req->action) {
        case GS_STUDY_SIM:
        case GS_STUDY_MEMBER:
            s = run_one(&c, bad_request);
            break;
        case GS_STUDY_SLURM:
            s = write_slurm(&c);
            break;
        case GS_STUDY_DRAW:
            s = draw(&c);
            if (!s)
                s = write_report(&c, wall0);
            break;
        default:
            s = run_all(&c);
            if (!s)
                s = write_report(&c, wall0);
        }
    }
    context_free(&c);
    return s;
}
