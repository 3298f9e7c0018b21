/// A study: the members of one or more presets run as one set of simulations (`granseg batch`
/// of one preset, `granseg paper` of the figure set, `granseg plan` of any). Every
/// preset is expanded into its members, members that share a simulation (the same definition
/// and seed, gs_store_definition) are merged, each distinct simulation runs once in the run
/// store with every member attached as an observer (each its own measures, intervals, images
/// and duration), and every figure is then drawn from the store into DIR/figNN/ as `granseg
/// batch` (or `run`, for a preset without [sweep]) of that preset writes into its --out.
/// `granseg batch` is the study of one preset, drawn into its batch directory
/// (gs_study_draw_batch). gs_study_execute (granseg/execute.h) runs either end to end.
#ifndef GRANSEG_STUDY_H
#define GRANSEG_STUDY_H

#include <limits.h>
#include <stddef.h>
#include <stdio.h>

#include "granseg/aggregate.h"
#include "granseg/scene.h"
#include "granseg/sweep.h"

/// One figure: a preset and its members.
typedef struct gs_study_figure {
    char preset[PATH_MAX]; ///< the preset's path
    char name[128];        ///< the preset's name
    char dir[32];          ///< "fig07": figNN from the name, else the preset's name
    int is_run;            ///< no [sweep]: one run, drawn into DIR/figNN itself as `granseg run`
    gs_sweep sweep;
    gs_member *members;
    size_t n_members;
    size_t first_item; ///< its members' items are first_item ... first_item + n_members - 1
} gs_study_figure;

/// One member of one figure, resolved.
typedef struct gs_study_item {
    size_t figure, member;
    gs_scene *scene;
    char *definition;   ///< gs_store_definition
    char *observer;     ///< gs_store_observer_text
    size_t sim;         ///< index of its distinct simulation
    int first_observer; ///< the first item with its observer text (its extra cost counts once)
    double cost;        ///< gs_plan_cost of the member alone [CPU s]
    double cost_sim;    ///< the simulation's part of it
} gs_study_item;

/// One distinct simulation and the items it serves.
typedef struct gs_study_sim {
    size_t *items;
    size_t n_items;
    size_t n_observers; ///< distinct observer texts among them
    double cost;        ///< the longest item's simulation cost plus every observer's own part
} gs_study_sim;

typedef struct gs_study {
    gs_study_figure *figures;
    size_t n_figures;
    gs_study_item *items;
    size_t n_items;
    gs_study_sim *sims;
    size_t n_sims;
    double cost_shared;   ///< sum of the distinct simulations' costs [CPU s of one core]
    double cost_separate; ///< sum of every member's own plan [CPU s of one core]
} gs_study;

/// Loads every preset (with the overrides `sets`, which apply to each as to `granseg batch`)
/// and merges their members. Errors name the preset and member.
gs_status gs_study_load(const char *const *presets, size_t n_presets, char *const *sets,
                        size_t n_sets, gs_study *study);

void gs_study_free(gs_study *study);

/// Prints per figure its members, with the figures they share a simulation with, and the two
/// totals: `distinct simulations = S (of M members)` and
/// `estimated cost = X s shared, Y s separately` (%.1e).
void gs_study_print(const gs_study *study, FILE *out);

/// Prints, under `[measured]`, each distinct simulation that `store` holds finished with the
/// pool's CPU records (gs_study_sim_cpu): "sim K: took X s, est. Y s (+E %)", E the
/// estimate's error; each one stopped at its checkpoints with its share done
/// (gs_study_sim_progress): "sim K: stopped at P % of its run, est. Z s left"; and the line
/// `measured = N of S simulations finished in STORE with their CPU: X s, est. Y s (+E %)`.
void gs_study_print_measured(const gs_study *study, const char *store, FILE *out);

/// Multiplies every cost of `study` by `factor` (a host's calibration, granseg/calibration.h).
void gs_study_scale(gs_study *study, double factor);

/// The distinct simulations ordered by cost, longest first (`order` has n_sims entries).
void gs_study_order(const gs_study *study, size_t *order);

/// Runs distinct simulation `k` (every observer it lacks) in the store at `store`, in this
/// process (a pool's task, or a Slurm array task). SIGINT/SIGTERM (gs_pool_request_stop)
/// make it checkpoint and return GS_ERR_INTERRUPTED. `cores`: the threads of a member with
/// `method.threads = 0` (0: one per core this process may run on).
gs_status gs_study_run_sim(const gs_study *study, size_t k, const char *store, int quiet,
                           long cores);

/// The share of distinct simulation `k`'s run already done in the store: 1 less its rest over
/// its longest duration. The rest adds up, over the groups of unfinished observers stopped at
/// one time (the fresh ones one group at time 0; a damaged one counts as unfinished), each
/// group's longest duration less that time, as the store runs them (gs_store_run). 1 when
/// every observer is complete; 0 for a duration of 0. `complete` (may be NULL) receives whether
/// every observer is complete in the store, from the same reading of the manifests.
double gs_study_sim_progress(const gs_study *study, size_t k, const char *store, int *complete);

/// Whether a process runs an observer of distinct simulation `k` now (gs_store_running).
int gs_study_sim_running(const gs_study *study, size_t k, const char *store);

/// The start of the line a pool appends to a run's log.txt for each of its processes that
/// ends (finished, or stopped at a checkpoint): "<this> X s of CPU (user + system) in W s,
/// exit E".
#define GS_STUDY_CPU_RECORD "granseg: this process took"

/// The CPU seconds the pool's processes of distinct simulation `k` took, summed over its
/// log's records, into *cpu; returns how many records there are (0: none, *cpu = 0).
size_t gs_study_sim_cpu(const gs_study *study, size_t k, const char *store, double *cpu);

/// Draws every figure from the store into out_dir/figNN/: each member's products, then the
/// figure's aggregate as `granseg batch` makes it. Every member must be complete in the store.
gs_status gs_study_draw(const gs_study *study, const char *store, const char *out_dir, int quiet);

/// Draws figure `fi` as `granseg batch` of its preset writes it into opt->out_dir: each
/// member that the store (opt->store) has completed into mNNN/ with `.done` (a preset without
/// [sweep] too: its one member is m000), then the aggregate (unless `aggregate = none`). A
/// member already finished in the directory (its `.done`, e.g. a directory linked from another
/// batch) is kept as it is; one that neither has is left out, and the aggregate says how many
/// are missing. With `sim` >= 0, only the members of that distinct simulation are drawn and
/// nothing is aggregated.
gs_status gs_study_draw_batch(const gs_study *study, size_t fi, const gs_aggregate_target *opt,
                              long sim);

/// Whether member `mi` of figure `fi` is finished in the batch directory `dir` (its `.done`).
int gs_study_member_present(const gs_study *study, size_t fi, size_t mi, const char *dir);

/// The members that distinct simulation `k` serves, for messages: "m001, m003" (`short_names`,
/// one figure's members) or "fig03/m001, fig05/m001".
void gs_study_sim_members(const gs_study *study, size_t k, int short_names, char *text,
                          size_t size);

#endif
