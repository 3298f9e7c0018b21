/// The paper's claims as records that the program evaluates (`granseg claims`): each record
/// (presets/claims/claims.ini) quotes a statement, names the stored runs it reads (up to four
/// sources a, b, c, d, each a preset, a selection of its members, a measure and a kind of
/// number), the number it reports (an expression of the sources) and the criterion that
/// decides its verdict, written before any run is read. Uncertainties come from independent
/// seeds; a fitted midpoint's from a bootstrap over seeds and points with a fixed seed, so
/// that the table is byte-reproducible.
#ifndef GRANSEG_CLAIMS_H
#define GRANSEG_CLAIMS_H

#include <limits.h>
#include <stddef.h>

#include "granseg/status.h"

#define GS_CLAIM_SOURCES 4   ///< a, b, c, d
#define GS_CLAIM_MAX_RUNS 16 ///< seeds per point
#define GS_CLAIM_MAX_POINTS 64
#define GS_CLAIM_BOOTSTRAP 400 ///< bootstrap replicates of a fitted midpoint or onset
#define GS_CLAIM_BOOTSTRAP_SEED 24UL

/// One source of a record's number: the `a.` ... `d.` keys.
typedef struct gs_claim_source {
    int given;             ///< any key of this source appears
    char preset[PATH_MAX]; ///< resolved against the records file's directory
    char select[256];      ///< "key=value, key=value": swept values the members must have
    char measure[64];      ///< a series.csv column, or a/b (default: the preset's measure)
    char kind[32];         ///< late, first, rise_in_time, rise_at, slope, first_curve_max,
                           ///< rise, min_step, max_step, max_rel_se, midpoint, sqrt_onset,
                           ///< fit_rms_ratio, peak, count, test, verdicts
    double t;              ///< rise_at: the time [s]
    char peak[16];         ///< peak: highest, left or right
    char field[16];        ///< peak: position or width
    char where[256];       ///< count: an expression of peaks.csv's columns
    char test[64];         ///< test: the test binary
    char test_case[160];   ///< test: the case whose line the binary prints
    char of[256];          ///< verdicts: the records' ids
    int line;              ///< the line of its first key
} gs_claim_source;

/// One record.
typedef struct gs_claim_record {
    char id[16];
    char quote[1024], place[160];
    gs_claim_source src[GS_CLAIM_SOURCES];
    char number[256];    ///< an expression of a, b, c, d (default "a")
    char criterion[256]; ///< an expression of value, se, a, a_se, ...: true is "reproduced"
    char partly[256];    ///< optional: true (when the criterion is not) is "partly"
    char size[256], duration[128], seeds[32], note[512];
    char paper_tray[16];   ///< full, quarter or none: the system the paper's statement uses
    char not_checked[512]; ///< the reason no criterion decides it
    int line;              ///< the section's line
    int number_line, criterion_line, partly_line;
} gs_claim_record;

typedef struct gs_claims {
    char file[PATH_MAX];
    gs_claim_record *items;
    size_t n;
} gs_claims;

/// Reads a records file. Every key is checked: an unknown key or kind, a missing criterion,
/// an expression that does not parse or names an unknown variable, a source without a preset:
/// a message naming the file, line and key.
gs_status gs_claims_load(const char *path, gs_claims *out);
void gs_claims_free(gs_claims *claims);

/// The index of the record named `id`, or claims->n when `claims` holds none by that name.
size_t gs_claims_find(const gs_claims *claims, const char *id);

/// Keeps the records `ids` names (separated by commas or spaces) and those that a kept
/// `verdicts` record counts, in the file's order; GS_ERR_PARSE naming the file and an id it
/// lacks, and the records unchanged.
gs_status gs_claims_select(gs_claims *claims, const char *ids);

/// Evaluates an expression: numbers, the named variables, + - * / ^, unary -, parentheses,
/// < <= > >= == !=, and, or, not, and the functions abs, sqrt, min, max, log10 and missing
/// (1 for a NaN argument, else 0). A comparison with a NaN operand is NaN (undecided); `and`
/// with a false operand is false, `or` with a true one true. GS_ERR_PARSE with `why` on a
/// syntax error or an unknown name (with values NULL: only checks).
gs_status gs_claim_expr(const char *text, const char *const *names, const double *values, size_t n,
                        double *out, char *why, size_t why_size);

/// The value of `text` and its standard error by linear propagation of the variables'
/// errors (`errors[i]` of `values[i]`; a NaN error where the value is finite leaves the
/// result's error NaN), from central differences of step errors[i] / 100.
gs_status gs_claim_propagate(const char *text, const char *const *names, const double *values,
                             const double *errors, size_t n, double *value, double *error,
                             char *why, size_t why_size);

/// One point of a curve: its abscissa and each seed's number.
typedef struct gs_claim_point {
    double x;
    size_t n;
    double y[GS_CLAIM_MAX_RUNS];
} gs_claim_point;

/// The mean of a point's runs and its standard error (sample deviation over sqrt(n); NaN for
/// one run).
void gs_claim_point_mean(const gs_claim_point *p, double *mean, double *se);

/// Numbers of a curve (points in increasing x): `rise` (the last point's mean minus the
/// first's), `min_step` and `max_step` (of adjacent points' means), `max_rel_se` (the largest
/// se / |mean|), `first_curve_max` (the largest mean), each with its standard error.
gs_status gs_claim_curve_number(const char *kind, const gs_claim_point *pts, size_t n,
                                double *value, double *se);

/// A fitted midpoint (`midpoint`: the sigmoid's x_mid) or onset (`sqrt_onset`: Reis and
/// Mullin's C_t) of the points' means, with a bootstrap error over seeds (each point's runs
/// redrawn) and points (the points redrawn), GS_CLAIM_BOOTSTRAP replicates from `seed`.
/// `*across` is the number of points within two widths of a sigmoid's midpoint (fewer than 3:
/// the grid is too coarse to place it); `note` says why a fit fails.
gs_status gs_claim_fit_number(const char *kind, const gs_claim_point *pts, size_t n,
                              unsigned long seed, double *value, double *se, size_t *across,
                              char *note, size_t note_size);

/// The rms of Reis and Mullin's square root over the sigmoid's, fitted to the points' means.
gs_status gs_claim_fit_rms_ratio(const gs_claim_point *pts, size_t n, double *value);

/// A per-run number from one series: `late` (granseg's late value, gs_aggregate_late),
/// `first` (the first finite sample), `rise_in_time` (late minus first), `rise_at` (the sample
/// nearest `t_at` minus the first) and `slope` (least squares over the last quarter) [y/s].
gs_status gs_claim_series_number(const char *kind, const double *t, const double *y, size_t n,
                                 double t_at, double *out);

/// What `granseg claims` does.
typedef struct gs_claims_request {
    const char *records;   ///< the records file
    const char *store;     ///< the run store (NULL: output/runs)
    const char *out_dir;   ///< claims.md, claims.csv and data/ (NULL: output/claims)
    const char *tests_dir; ///< where the test binaries are (NULL: test records are not run)
    int collect;           ///< run nothing: evaluate what the store holds
    int plan; ///< print the plan of the presets the records read (gs_study_print), nothing else
    long jobs, cores;
    int quiet;
    char *const *sets; ///< overrides applied to every preset (the CLI allows only the
                       ///< numerical method and the noise's reading)
    size_t n_sets;
    const char *only; ///< the records to evaluate (gs_claims_select; NULL: every one)
} gs_claims_request;

/// Loads the records, runs the missing simulations of every preset they read through
/// gs_study_execute (unless `collect`), draws every preset from the store into
/// out_dir/data/<name>/, evaluates each record and writes out_dir/claims.csv and claims.md.
gs_status gs_claims_execute(const gs_claims_request *req, int *bad_request);

#endif
