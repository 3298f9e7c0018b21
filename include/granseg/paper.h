/// The figure set as one study (`granseg paper`, and `granseg plan` of several presets): every
/// preset is expanded into its members, members that share a simulation (the same definition
/// and seed, gs_store_definition) are merged, each distinct simulation runs once in the run
/// store with every member attached as an observer (each its own measures, intervals, images
/// and duration), and every figure is then drawn from the store into DIR/figNN/ as `granseg
/// batch` (or `run`, for a preset without [sweep]) of that preset writes into its --out.
/// `granseg batch` is the same study of one preset, drawn into its batch directory
/// (gs_paper_draw_batch).
#ifndef GRANSEG_PAPER_H
#define GRANSEG_PAPER_H

#include <stddef.h>
#include <stdio.h>

#include "granseg/batch.h"
#include "granseg/scene.h"

/// One figure: a preset and its members.
typedef struct gs_paper_figure {
    char preset[1024]; ///< the preset's path
    char name[128];    ///< the preset's name
    char dir[32];      ///< "fig07": figNN from the name, else the preset's name
    int is_run;        ///< no [sweep]: one run, drawn into DIR/figNN itself as `granseg run`
    gs_sweep sweep;
    gs_member *members;
    size_t n_members;
    size_t first_item; ///< its members' items are first_item ... first_item + n_members - 1
} gs_paper_figure;

/// One member of one figure, resolved.
typedef struct gs_paper_item {
    size_t figure, member;
    gs_scene *scene;
    char *definition;   ///< gs_store_definition
    char *observer;     ///< gs_store_observer_text
    size_t sim;         ///< index of its distinct simulation
    int first_observer; ///< the first item with its observer text (its extra cost counts once)
    double cost;        ///< gs_plan_cost of the member alone [CPU s]
    double cost_sim;    ///< the simulation's part of it
} gs_paper_item;

/// One distinct simulation and the items it serves.
typedef struct gs_paper_sim {
    size_t *items;
    size_t n_items;
    size_t n_observers; ///< distinct observer texts among them
    double cost;        ///< the longest item's simulation cost plus every observer's own part
} gs_paper_sim;

typedef struct gs_paper {
    gs_paper_figure *figures;
    size_t n_figures;
    gs_paper_item *items;
    size_t n_items;
    gs_paper_sim *sims;
    size_t n_sims;
    double cost_shared;   ///< sum of the distinct simulations' costs [CPU s of one core]
    double cost_separate; ///< sum of every member's own plan [CPU s of one core]
} gs_paper;

/// Loads every preset (with the overrides `sets`, which apply to each as to `granseg batch`)
/// and merges their members. Errors name the preset and member.
gs_status gs_paper_load(const char *const *presets, size_t n_presets, char *const *sets,
                        size_t n_sets, gs_paper *paper);

void gs_paper_free(gs_paper *paper);

/// Prints per figure its members, with the figures they share a simulation with, and the two
/// totals: `distinct simulations = S (of M members)` and
/// `estimated cost = X s shared, Y s separately` (%.1e).
void gs_paper_print(const gs_paper *paper, FILE *out);

/// The distinct simulations ordered by cost, longest first (`order` has n_sims entries).
void gs_paper_order(const gs_paper *paper, size_t *order);

/// Runs distinct simulation `k` (every observer it lacks) in the store at `store`, in this
/// process (a pool's task, or a Slurm array task). SIGINT/SIGTERM (gs_batch_request_stop)
/// make it checkpoint and return GS_ERR_INTERRUPTED.
gs_status gs_paper_run_sim(const gs_paper *paper, size_t k, const char *store, int quiet);

/// Whether distinct simulation `k` is complete in the store.
int gs_paper_sim_done(const gs_paper *paper, size_t k, const char *store);

/// Draws every figure from the store into out_dir/figNN/: each member's products, then the
/// figure's aggregate as `granseg batch` makes it. Every member must be complete in the store.
gs_status gs_paper_draw(const gs_paper *paper, const char *store, const char *out_dir,
                        char *const *sets, size_t n_sets, int quiet);

/// Draws figure `fi` as `granseg batch` of its preset writes it into opt->out_dir: each
/// member that the store (opt->store) has completed into mNNN/ with `.done` (a preset without
/// [sweep] too: its one member is m000), then the aggregate (unless `aggregate = none`). A
/// member already finished in the directory (its `.done`, e.g. a directory linked from another
/// batch) is kept as it is; one that neither has is left out, and the aggregate says how many
/// are missing. With `sim` >= 0, only the members of that distinct simulation are drawn and
/// nothing is aggregated.
gs_status gs_paper_draw_batch(const gs_paper *paper, size_t fi, const gs_batch_options *opt,
                              long sim);

/// Whether member `mi` of figure `fi` is finished in the batch directory `dir` (its `.done`).
int gs_paper_member_present(const gs_paper *paper, size_t fi, size_t mi, const char *dir);

/// The members that distinct simulation `k` serves, for messages: "m001, m003" (`short_names`,
/// one figure's members) or "fig03/m001, fig05/m001".
void gs_paper_sim_members(const gs_paper *paper, size_t k, int short_names, char *text,
                          size_t size);

/// Writes out_dir/paper.sbatch (one array task per distinct simulation, `argv --sim K`) and
/// out_dir/draw.sbatch (`argv --draw`); with `submit`, submits both, the second after the
/// whole array (afterany), and writes the ids to out_dir/slurm_jobs.txt.
gs_status gs_paper_write_slurm(const gs_paper *paper, const char *out_dir, char *const *argv,
                               size_t argc, int submit, int quiet);

#endif
