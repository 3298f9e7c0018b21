/// The aggregate of a sweep: the finished members of a batch directory combined into the figure
/// and table the sweep is for (late values against x with their error bars and fits, the
/// members' series as curves, or their histograms and the histograms' peaks).
#ifndef GRANSEG_AGGREGATE_H
#define GRANSEG_AGGREGATE_H

#include <stddef.h>

#include "granseg/sweep.h"

/// Where a sweep's members are and how the figure is drawn.
typedef struct gs_aggregate_target {
    const char *preset;  ///< the preset path
    const char *out_dir; ///< the batch directory; members in out_dir/mNNN (the figures' title
                         ///< is the preset's name)
    const char *store;   ///< the run store the members' simulations live in
    int quiet;
} gs_aggregate_target;

/// Aggregates the finished members in target->out_dir: members.csv, aggregate.csv and the
/// figure (figure_<measure>.png/.pdf/.csv, for histograms also peaks_*). Members not finished
/// are left out and counted in the message. GS_ERR_INVALID when nothing is finished.
gs_status gs_aggregate_write(const gs_aggregate_target *target, const gs_sweep *sweep,
                             const gs_member *members, size_t n);

/// A series' late value, as members.csv gives it: the limit of an exponential fitted to the
/// finite points when the fit converges to a limit within the data's range widened by that
/// range on either side (`*fitted` = 1, `*tau` its time constant), else the mean of the last
/// quarter of them (`*fitted` = 0, `*tau` NaN); NaN without finite points.
void gs_aggregate_late(const double *t, const double *y, size_t n, double *late, int *fitted,
                       double *tau);

#endif
