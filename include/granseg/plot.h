/// Plots with PLplot's cairo drivers: lines, points with error bars, legends, axis labels, as
/// PNG (pngcairo) and PDF (pdfcairo), and the data behind each plot as CSV beside them.
#ifndef GRANSEG_PLOT_H
#define GRANSEG_PLOT_H

#include <stddef.h>

#include "granseg/status.h"

/// One curve: n points (x, y), optional symmetric error bars `err` (NULL: none).
typedef struct gs_plot_curve {
    const char *label; ///< legend entry ("" or NULL: none)
    size_t n;
    const double *x, *y, *err;
    int points; ///< nonzero: draw symbols (and error bars) instead of, or with, a line
    int line;   ///< nonzero: join the points
} gs_plot_curve;

typedef struct gs_plot_def {
    const char *title;
    const char *x_label; ///< with units, e.g. "t [s]"
    const char *y_label;
    int width, height; ///< PNG size [px] (the PDF gets the same aspect)
    int legend_right;  ///< nonzero: try the top right corner for the legend first
    int log_x, log_y;  ///< nonzero: a logarithmic axis (points at or below 0 are left out)
} gs_plot_def;

/// Where the legend goes: an inside corner that no curve passes through, else outside the
/// plot box on the right (the box narrows to make room).
typedef enum gs_legend_place {
    GS_LEGEND_TOP_LEFT,
    GS_LEGEND_TOP_RIGHT,
    GS_LEGEND_BOTTOM_LEFT,
    GS_LEGEND_BOTTOM_RIGHT,
    GS_LEGEND_OUTSIDE
} gs_legend_place;

/// The place gs_plot_write gives a legend of `entries` labels, the longest `label_chars`
/// long, over axes x0..x1, y0..y1: the first free corner of top left, top right, bottom left,
/// bottom right (top right first with `legend_right`), judged from the points, the lines
/// between them and the error bars.
gs_legend_place gs_plot_legend_place(const gs_plot_def *def, const gs_plot_curve *curves,
                                     size_t n_curves, size_t entries, size_t label_chars,
                                     const double axes[4]);

/// 800 x 560 px, no labels.
gs_plot_def gs_plot_def_default(void);

/// Writes `stem`.png, `stem`.pdf and `stem`.csv (columns curve,x,y,err in long form).
/// Non-finite points are left out of the drawing (kept, empty, in the CSV).
gs_status gs_plot_write(const gs_plot_def *def, const gs_plot_curve *curves, size_t n_curves,
                        const char *stem);

/// Plots every measure column of a series.csv against t: `dir`/plot_<column>.{png,pdf,csv}.
/// Columns of the series contract (collisions, energies, pressure) are plotted only when no
/// measure column exists, as plot_ke_mean_c and plot_ke_mean_p.
gs_status gs_plot_series_file(const char *series_csv, const char *dir, const char *title);

#endif
