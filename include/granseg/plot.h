/// Plots with PLplot's cairo drivers: lines, points with error bars, legends, axis labels, as
/// PNG (pngcairo) and PDF (pdfcairo), and the data behind each plot as CSV beside them; and
/// pages of such plots side by side, as one PNG.
#ifndef GRANSEG_PLOT_H
#define GRANSEG_PLOT_H

#include <stddef.h>

#include "granseg/status.h"

/// A colour of a curve or of its error bars: GS_PLOT_RGB(r, g, b), each 0 .. 255.
#define GS_PLOT_RGB(r, g, b)                                                                       \
    (0x1000000u | ((unsigned)(r) << 16) | ((unsigned)(g) << 8) | (unsigned)(b))

/// The symbol at each point of a curve drawn with `points`.
typedef enum gs_plot_symbol { GS_SYMBOL_DOT = 0, GS_SYMBOL_CIRCLE } gs_plot_symbol;

/// One curve: n points (x, y), optional symmetric error bars `err` (NULL: none). The fields
/// after `line` are styles that a zero (or NULL) leaves at their default.
typedef struct gs_plot_curve {
    const char *label; ///< legend entry ("" or NULL: none)
    size_t n;
    const double *x, *y, *err;
    int points;              ///< nonzero: draw symbols (and error bars) instead of, or with, a line
    int line;                ///< nonzero: join the points
    const double *lo, *hi;   ///< error bars from lo to hi instead of y -+ err (both, or NULL)
    unsigned colour;         ///< GS_PLOT_RGB; 0: the palette's colour for the curve's place
    unsigned bar_colour;     ///< GS_PLOT_RGB of the error bars; 0: the curve's colour
    int bars_under;          ///< nonzero: the error bars first, under the line and the symbols
    int symbol;              ///< gs_plot_symbol
    double width;            ///< pen width of the line, symbols and error bars; 0: 1
    const char *const *text; ///< NULL, or a text per point, drawn over every curve, centred
                             ///< text_raise above its point
} gs_plot_curve;

typedef struct gs_plot_def {
    const char *title;
    const char *x_label; ///< with units, e.g. "t [s]"
    const char *y_label;
    int width, height; ///< PNG size [px] (the PDF gets the same aspect)
    int legend_right;  ///< nonzero: try the top right corner for the legend first
    int log_x, log_y;  ///< nonzero: a logarithmic axis (points at or below 0 are left out)
    /// An axis's range [low, high] where low < high, in decades (log10 of the values) on a
    /// logarithmic axis; otherwise the data's range with a margin.
    double x_range[2], y_range[2];
    double char_scale; ///< height of the axes' and the legend's characters (PLplot's scale)
    double text_scale; ///< height of the curves' point texts (PLplot's scale)
    double text_raise; ///< a point text's height above its point, in y axis units (decades
                       ///< on a logarithmic axis)
    double y_scale;    ///< the drawn y values are the curves' times this (0 or 1: as they are),
                       ///< so that an axis reads in a reader's unit (1e3: m drawn in mm); the
                       ///< CSV keeps the curves' own values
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

/// 800 x 560 px, no labels, ranges from the data, characters at scale 0.9, point texts at 0.7
/// and 0.12 above their points.
gs_plot_def gs_plot_def_default(void);

/// Writes `stem`.png, `stem`.pdf and `stem`.csv (columns curve,x,y,err in long form, and lo,hi
/// when a curve has explicit error-bar ends). Non-finite points are left out of the drawing
/// (kept, empty, in the CSV).
gs_status gs_plot_write(const gs_plot_def *def, const gs_plot_curve *curves, size_t n_curves,
                        const char *stem);

/// One panel of a page of plots.
typedef struct gs_plot_panel {
    gs_plot_def def; ///< the panel's labels, axes and styles (width and height: the page's)
    const gs_plot_curve *curves;
    size_t n_curves;
    const char *message; ///< without curves: this text in the middle instead of axes (NULL:
                         ///< empty axes)
} gs_plot_panel;

/// Writes `n` panels of panel_width x panel_height px, `columns` per row (fewer when there are
/// fewer panels), as one PNG at `path`, atomically: for plots side by side, such as one per
/// knob. Unlike gs_plot_write it writes neither a PDF nor a CSV: the data are the caller's.
gs_status gs_plot_write_panels(const gs_plot_panel *panels, size_t n, int columns, int panel_width,
                               int panel_height, const char *path);

/// Plots every measure column of a series.csv against t: `dir`/plot_<column>.{png,pdf,csv}.
/// Columns of the series contract (collisions, energies, pressure) are plotted only when no
/// measure column exists, as plot_ke_mean_c and plot_ke_mean_p.
gs_status gs_plot_series_file(const char *series_csv, const char *dir, const char *title);

#endif
