/// The `[output]` preset section: which products a run writes, and how its figure and PNGs
/// are laid out and compressed.
#ifndef GRANSEG_OUTPUT_H
#define GRANSEG_OUTPUT_H

#include <stddef.h>

#include "granseg/params.h"
#include "granseg/png_writer.h"

/// Bits of gs_output_def.products, in the order of `gs_output_product_names`.
enum {
    GS_PRODUCT_MOVIE = 1u << 0,
    GS_PRODUCT_FRAMES = 1u << 1,
    GS_PRODUCT_FIGURE = 1u << 2,
    GS_PRODUCT_SERIES = 1u << 3,
    GS_PRODUCT_PLOT = 1u << 4,
    GS_PRODUCT_TRAJECTORY = 1u << 5,
};

/// Products that need the renderer (and so a GL context).
#define GS_PRODUCTS_IMAGE (GS_PRODUCT_MOVIE | GS_PRODUCT_FRAMES | GS_PRODUCT_FIGURE)

typedef struct gs_output_def {
    unsigned products;           ///< GS_PRODUCT_* bits
    long png_compression;        ///< gs_png_compression of frames and figures
    long figure_columns;         ///< panels per row of the figure
    gs_double_list figure_times; ///< panel times [s]; empty: the render frame_times
} gs_output_def;

gs_output_def gs_output_def_default(void);
extern const gs_param gs_output_params[];
extern const size_t gs_output_param_count;
extern const char *const gs_output_product_names[];

#endif
