#include <stddef.h>

#include "granseg/output.h"

static const char *const png_names[] = {"fast", "small", NULL};
const char *const gs_output_product_names[] = {"movie", "frames",     "figure", "series",
                                               "plot",  "trajectory", NULL};

gs_output_def gs_output_def_default(void)
{
    gs_output_def d = {0};
    d.products = GS_PRODUCT_SERIES;
    /* fast: the cheapest PNGs to write, for frame sequences (src/render/README.md, "Defaults
       and why"). */
    d.png_compression = GS_PNG_FAST;
    d.figure_columns = 3;
    return d;
}

#define O(...) GS_PARAM("output", gs_output_def, __VA_ARGS__)
const gs_param gs_output_params[] = {
    O("products", GS_PARAM_NAME_LIST, products, 1, 0, gs_output_product_names,
      "what is written: movie, frames, figure, series, plot, trajectory"),
    O("png_compression", GS_PARAM_CHOICE, png_compression, 1, 0, png_names,
      "PNG compression, no row filter: fast (zlib level 1) or small (zlib level 9)"),
    O("figure_columns", GS_PARAM_INT, figure_columns, 1, 16, NULL, "panels per figure row"),
    O("figure_times", GS_PARAM_DOUBLE_LIST, figure_times, 0, 1e9, NULL,
      "figure panel times [s]; empty: [render] frame_times"),
};
#undef O
const size_t gs_output_param_count = sizeof gs_output_params / sizeof gs_output_params[0];
