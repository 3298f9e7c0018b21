/// The report of a finished directory: DIR/index.html, one static page that puts the pictures,
/// the movie, the numbers and the provenance side by side (`granseg report DIR`, and the end of
/// `run`, `batch`, `paper` and `tradeoff`). A page is composed from the directory's files and
/// nothing else, so that writing it again gives the same bytes; the provenance the files do not
/// hold otherwise (commit, date, command line, CPU time, the plan's estimate) is in
/// DIR/provenance.ini, written by the command that made the directory.
///
/// Kinds, by what the directory holds:
/// - a run: params.ini at the top (figure, movie, plots, the series' summary, the parameters);
/// - a batch: members.csv or member directories m000, m001, ... (the aggregate figures, a table
///   of the members with their late values, a page per member);
/// - a figure set (paper): directories figNN (a page per figure and a front page with every
///   figure's thumbnail and, where DIR/claims.csv exists, the paper's statements, granseg's
///   numbers and the verdicts);
/// - a trade-off: tradeoff.csv (its table and plot).
#ifndef GRANSEG_REPORT_H
#define GRANSEG_REPORT_H

#include "granseg/status.h"

/// What a page says of how its directory was made.
typedef struct gs_provenance {
    char kind[16];      ///< "run", "batch", "paper" or "tradeoff"
    char command[4096]; ///< the command line as typed, "granseg run presets/demo.ini"
    char commit[64];    ///< the source's `git describe --always --dirty` at build, or "unknown"
    char date[32];      ///< UTC, ISO 8601, when the command finished
    char cpu[160];      ///< the machine's CPU model and the cores it had (/proc/cpuinfo)
    double cpu_s;       ///< [s] CPU time of the command, its workers included
    double wall_s;      ///< [s] wall-clock time of the command
    double estimate_s;  ///< [s] the plan's estimated CPU time (gs_plan_cost); < 0: none
} gs_provenance;

/// Fills what the process knows of itself: the command line (/proc/self/cmdline, the program
/// named "granseg"), the commit, the date, the CPU model, and the CPU time so far of this
/// process and its waited-for children. `wall_s` is the caller's; `estimate_s` is set to -1.
void gs_provenance_measure(const char *kind, double wall_s, gs_provenance *p);

/// Writes `p` as dir/provenance.ini, atomically.
gs_status gs_provenance_write(const char *dir, const gs_provenance *p);

/// Reads dir/provenance.ini; GS_ERR_IO when there is none, GS_ERR_PARSE naming the line of one
/// that is not this module's.
gs_status gs_provenance_read(const char *dir, gs_provenance *p);

/// Writes dir/index.html (and the pages of its members or figures) from what `dir` holds.
/// GS_ERR_INVALID when `dir` is none of the kinds above.
gs_status gs_report_write(const char *dir);

/// "Figure 5: late mean stripe width against compacity" for figure `n` of the paper (1 to
/// 15), or NULL.
const char *gs_report_figure_title(int n);

#endif
