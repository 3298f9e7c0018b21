/// The scene plan: what a scene's products need computed, how often, and roughly what it
/// costs. The runner builds its measures, overlays and sinks from the plan and from nothing
/// else, so a product nobody asked for costs nothing.
#ifndef GRANSEG_PLAN_H
#define GRANSEG_PLAN_H

#include <stddef.h>
#include <stdio.h>

#include "granseg/scene.h"

/// Everything the runner will compute for one scene.
typedef struct gs_plan {
    unsigned products;    ///< GS_PRODUCT_* bits as requested
    unsigned measures;    ///< GS_MEASURE_* bits computed for the series (0 without series)
    unsigned overlays;    ///< GS_NEED_* bits computed at frame times for the renderer
    int gl;               ///< whether a GL context is made (an image product)
    int qhull;            ///< whether Voronoi diagrams are computed (measure or overlay)
    int drive[2];         ///< per species: whether the tray drive terms are evaluated
    int noise[2];         ///< per species: whether noise is drawn (sigma_x or sigma_y > 0)
    int trajectory;       ///< whether traj.xyz is written
    int series;           ///< whether series.csv is written
    int plot;             ///< whether plots of the series are drawn at the end
    double measure_start; ///< [s] measures start here (steady state)
    double interval[GS_MEASURE_COUNT]; ///< [s] per GS_MEASURE_* bit (0: every series row)
    size_t n_rows;                     ///< series rows
    size_t n_eval[GS_MEASURE_COUNT];   ///< evaluations per measure
    size_t n_frames;                   ///< rendered frames (movie/frames/figure panels together)
    size_t n_traj;                     ///< trajectory frames
    double n_sweeps;                   ///< update sweeps of the core
    double n_collisions;               ///< estimated collisions (Enskog-like rate, see plan.c)
    double cost_sim;                   ///< estimated CPU seconds (one core) of the simulation
    double cost_measures; ///< estimated CPU seconds (one core) of the measures and overlays
    double cost_images;   ///< estimated CPU seconds (one core) of rendering and encoding
    double cost_io;       ///< estimated CPU seconds (one core) of trajectory output
} gs_plan;

/// Derives the plan of a resolved scene.
void gs_plan_make(const gs_scene *scene, gs_plan *plan);

/// Total estimated CPU time [s] of one core (constants fitted to full-size runs, see plan.c).
double gs_plan_cost(const gs_plan *plan);

/// Multiplies every cost of `plan` by `factor` (a host's calibration, granseg/calibration.h).
void gs_plan_scale(gs_plan *plan, double factor);

/// Prints the plan (`granseg plan`, and the [plan] part of `granseg info`).
void gs_plan_print(const gs_plan *plan, FILE *out);

#endif
