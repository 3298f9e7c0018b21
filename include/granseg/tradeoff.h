/// The speed/accuracy trade of a scene: runs it at every value of each knob (a preset key) with
/// several seeds, in-process, and reports each setting's cost and its error against the most
/// accurate setting of the knob's ladder (and against analytic values where they exist), with
/// seed-to-seed error bars from paired differences.
#ifndef GRANSEG_TRADEOFF_H
#define GRANSEG_TRADEOFF_H

#include <stddef.h>
#include <stdio.h>

#include "granseg/scene.h"
#include "granseg/status.h"

#define GS_TRADEOFF_MAX_KNOBS 16
#define GS_TRADEOFF_MAX_VALUES 32
#define GS_TRADEOFF_TEXT 96

/// One knob: a preset key and the ladder of values it takes.
typedef struct gs_tradeoff_knob {
    char key[GS_TRADEOFF_TEXT]; ///< "section.key", e.g. "method.update_fraction"
    size_t count;
    char values[GS_TRADEOFF_MAX_VALUES][GS_TRADEOFF_TEXT];
    int reference; ///< index of the most accurate value; < 0: chosen by gs_tradeoff_run
} gs_tradeoff_knob;

typedef struct gs_tradeoff_def {
    gs_tradeoff_knob knobs[GS_TRADEOFF_MAX_KNOBS];
    size_t knob_count;      ///< 0: gs_tradeoff_run uses gs_tradeoff_default_knobs
    long seeds;             ///< runs per setting, seeds run.seed, run.seed + 1, ...
    double duration;        ///< simulated seconds per run
    double sample_interval; ///< seconds between samples of the series; 0: duration / 40
    double tol;             ///< relative tolerance for "within tolerance" (0.01 = 1 %)
    int progress;           ///< one line per run on stderr
    unsigned measures;      ///< bits (1 << gs_tradeoff_metric) that count in worst, the Pareto
                            ///< front and tol; 0: all
} gs_tradeoff_def;

/// seeds 3, duration 1 s, sample_interval 0, tol 0.01, no knobs, progress on.
gs_tradeoff_def gs_tradeoff_def_default(void);

/// Parses "section.key=V1,V2,..."; a value ending in '*' marks the reference.
gs_status gs_tradeoff_knob_parse(const char *text, gs_tradeoff_knob *out);

/// The default ladders for a scene: method.update_fraction 0.0025 .. 0.2, method.integrator
/// exact/paper/sweep, method.tc 1e-6 .. 1e-3, msw.pixel, msw.blur, render.supersample when the
/// scene makes images, and video.crf and video.preset when it makes a movie with a lossy codec.
void gs_tradeoff_default_knobs(const gs_scene *scene, gs_tradeoff_def *def);

/// What is measured of each setting, in the order of the CSV columns.
typedef enum gs_tradeoff_metric {
    GS_TM_TEMP_C = 0, ///< c fluctuation temperature / bath value sigma^2/gamma, second half
    GS_TM_TEMP_P,     ///< same for the p's
    GS_TM_COLLISIONS, ///< collisions (pair + wall) per simulated second
    GS_TM_MSW_LATE,   ///< late MSW [m] (exponential limit, or the last quarter's mean)
    GS_TM_AREA_LATE,  ///< late available area fraction
    GS_TM_MSW_RMS,    ///< RMS over time of the seed-mean MSW difference / reference mean
    GS_TM_AREA_RMS,   ///< same for the available area
    GS_TM_AMP_C,      ///< lone c oscillation amplitude [m] (noiseless, no collisions)
    GS_TM_AMP_P,      ///< lone p oscillation amplitude [m]
    GS_TM_IMAGE,      ///< RMS pixel difference / 255 over every sampled frame against the
                      ///< reference's frame of the same instant: drawn (render knobs) or
                      ///< decoded (video knobs); PSNR in the text. Video knobs: `analytic` is
                      ///< the same against the drawn frames (what the encoding lost)
    GS_TM_COUNT
} gs_tradeoff_metric;

/// Short names of the metrics ("temp_c", ..., "image").
extern const char *const gs_tradeoff_metric_names[GS_TM_COUNT];

/// Parses a comma-separated list of metric names ("temp_c,msw_late") into gs_tradeoff_def
/// measures bits.
gs_status gs_tradeoff_measures_parse(const char *text, unsigned *out);

/// One setting: one value of one knob, over every seed.
typedef struct gs_tradeoff_row {
    size_t knob;
    char key[GS_TRADEOFF_TEXT], value_text[GS_TRADEOFF_TEXT];
    int is_reference;
    int failed; ///< a run of this setting failed; `message` says how
    char message[160];
    double wall, cpu;              ///< mean per seed over the simulation and its measures [s]
    double measure_cpu;            ///< the part of cpu spent in the measures (and rendering) [s]
    double events;                 ///< mean calendar events per seed
    double events_per_s;           ///< events per wall second
    double bytes_per_frame;        ///< video knobs: encoded file size / frames (NaN: others)
    double value[GS_TM_COUNT];     ///< mean over seeds (NaN: not measured)
    double error[GS_TM_COUNT];     ///< relative difference from the reference (paired by seed);
                                   ///< for the RMS metrics the excess over the noise
    double error_bar[GS_TM_COUNT]; ///< standard error of `error` over seeds (NaN: one seed)
    double analytic[GS_TM_COUNT];  ///< relative difference from the analytic value (NaN: none)
    double worst;                  ///< largest |error| over the metrics measured
    int noise_limited;             ///< every |error| is within 2 of its error bars
    int pareto;                    ///< on the cost/error Pareto front of its knob
    int within_tol;                ///< worst <= tol
} gs_tradeoff_row;

typedef struct gs_tradeoff_result {
    size_t count;
    gs_tradeoff_row *rows;
    double tol;
    long seeds;
    double duration;
} gs_tradeoff_result;

/// Loads `preset` (with `overrides`, "section.key=value") once per setting, runs every seed of
/// it and fills `out` (free it with gs_tradeoff_result_free). Settings of one knob that share
/// the same dynamics (msw, render, video keys) share one simulation per seed, and their cost is
/// that simulation's plus their own measures' (or encoding). A failing run marks its row failed
/// and goes on.
gs_status gs_tradeoff_run(const char *preset, char *const *overrides, size_t n_overrides,
                          const gs_tradeoff_def *def, gs_tradeoff_result *out);

/// The table on `out`: one line per setting, then the cheapest setting within tol per knob.
void gs_tradeoff_print(const gs_tradeoff_result *res, FILE *out);

/// tradeoff.csv: one row per setting with every cost, value, error and error bar.
gs_status gs_tradeoff_write_csv(const gs_tradeoff_result *res, const char *path);

/// PNG plot (PLplot, pngcairo): one panel per knob, worst error against CPU time, error bars,
/// the Pareto front joined.
gs_status gs_tradeoff_plot(const gs_tradeoff_result *res, const char *path);

void gs_tradeoff_result_free(gs_tradeoff_result *res);

#endif
