#include <stdio.h>
#include <string.h>

#include "granseg/render.h"

const char *const gs_render_layer_names[] = {"disks", "voronoi", "domains", "labels", NULL};
static const char *const colour_by_names[] = {"paper", "species", "speed", "rho", NULL};
static const char *const colormap_names[] = {"viridis", "cividis", NULL};
static const char *const disk_primitive_names[] = {"auto", "quads", NULL};
static const char *const style_names[] = {"fill", "edges", NULL};

gs_render_def gs_render_def_default(void)
{
    gs_render_def d = {0};
    d.width = 1920;
    d.height = 0; /* from the tray (or crop) aspect: 960 for the full tray */
    /* The disk shader antialiases analytically, so supersampling buys nothing at R >= 3 px. */
    d.supersample = 1;
    d.disk_primitive = GS_DISK_AUTO;
    d.layers = GS_LAYER_DISKS | GS_LAYER_LABELS;
    /* The paper's photographs: a light tray, bronze spheres, black poppy seeds. The bronze is a
       muted mid tone, so that the c's stand out from the tray as clearly as the p's from the c's,
       and little chroma, which h264's 4:2:0 sampling would blur at every rim
       (luma 226, 132 and 20 of 255; tests/test_render_disks.c holds each pair 80 apart). */
    strcpy(d.background, "#e6e2d8");
    strcpy(d.c_colour, "#a08060");
    strcpy(d.p_colour, "#141414");
    d.colour_by = GS_COLOUR_PAPER;
    d.colormap = GS_CMAP_VIRIDIS;
    d.colour_min = 0.0;
    d.colour_max = 0.1;
    d.voronoi_style = GS_STYLE_FILL | GS_STYLE_EDGES;
    d.voronoi_alpha = 0.6;
    /* rho = 1 is hexagonal close packing; loose c gas sits near 0.3. */
    d.rho_min = 0.3;
    d.rho_max = 1.0;
    d.domain_style = GS_STYLE_FILL | GS_STYLE_EDGES;
    d.domain_alpha = 0.35;
    strcpy(d.domain_colour, "#d0402a");
    d.scale_bar_mm = 10.0;
    d.frame_interval = 0.1;
    return d;
}

#define R(...) GS_PARAM("render", gs_render_def, __VA_ARGS__)
const gs_param gs_render_params[] = {
    R("width", GS_PARAM_INT, width, 16, 16384, NULL, "image width [px]"),
    R("height", GS_PARAM_INT, height, 0, 16384, NULL, "image height [px]; 0: from the aspect"),
    R("supersample", GS_PARAM_INT, supersample, 1, 4, NULL, "draw k times larger, average down"),
    R("disk_primitive", GS_PARAM_CHOICE, disk_primitive, 1, 0, disk_primitive_names,
      "how disks are drawn: auto (point sprites, quads where a disk is wider than the driver's "
      "largest point) or quads (always: for benchmarks and comparisons; pixels within 2 of 255 "
      "of auto's)"),
    R("layers", GS_PARAM_NAME_LIST, layers, 1, 0, gs_render_layer_names,
      "drawn layers: disks, voronoi, domains, labels"),
    R("crop", GS_PARAM_DOUBLE_LIST, crop, -10, 10, NULL,
      "region of interest x0, y0, x1, y1 [m]; empty: the whole tray"),
    R("background", GS_PARAM_STRING, background, 1, 0, NULL, "tray colour #rrggbb"),
    R("c_colour", GS_PARAM_STRING, c_colour, 1, 0, NULL, "c colour in the paper look #rrggbb"),
    R("p_colour", GS_PARAM_STRING, p_colour, 1, 0, NULL, "p colour in the paper look #rrggbb"),
    R("colour_by", GS_PARAM_CHOICE, colour_by, 1, 0, colour_by_names,
      "disk colour: paper, species, speed, rho"),
    R("colormap", GS_PARAM_CHOICE, colormap, 1, 0, colormap_names, "viridis or cividis"),
    R("colour_min", GS_PARAM_DOUBLE, colour_min, 1, 0, NULL, "colour map low end [m/s or 1]"),
    R("colour_max", GS_PARAM_DOUBLE, colour_max, 1, 0, NULL, "colour map high end [m/s or 1]"),
    R("voronoi_style", GS_PARAM_NAME_LIST, voronoi_style, 1, 0, style_names,
      "Voronoi overlay: fill (by rho), edges"),
    R("voronoi_alpha", GS_PARAM_DOUBLE, voronoi_alpha, 0, 1, NULL, "Voronoi fill opacity"),
    R("rho_min", GS_PARAM_DOUBLE, rho_min, 0, 10, NULL, "rho at the low end of the fill map"),
    R("rho_max", GS_PARAM_DOUBLE, rho_max, 0, 10, NULL, "rho at the high end of the fill map"),
    R("domain_style", GS_PARAM_NAME_LIST, domain_style, 1, 0, style_names,
      "domain overlay: fill (tint), edges (contour)"),
    R("domain_alpha", GS_PARAM_DOUBLE, domain_alpha, 0, 1, NULL, "domain tint opacity"),
    R("domain_colour", GS_PARAM_STRING, domain_colour, 1, 0, NULL, "domain tint #rrggbb"),
    R("scale_bar_mm", GS_PARAM_DOUBLE, scale_bar_mm, 0, 1000, NULL, "scale bar [mm]; 0 hides"),
    R("panel_letter", GS_PARAM_STRING, panel_letter, 1, 0, NULL, "panel letter; empty hides"),
    R("frame_interval", GS_PARAM_DOUBLE, frame_interval, 0, 1e9, NULL,
      "simulated time between frames [s]; 0: frame_times only"),
    R("frame_times", GS_PARAM_DOUBLE_LIST, frame_times, 0, 1e9, NULL,
      "explicit frame times [s], e.g. 0.04, 4.18, 8.37, 16.75, 33.51, 62.83"),
};
#undef R
const size_t gs_render_param_count = sizeof gs_render_params / sizeof gs_render_params[0];

static int hex_digit(char c)
{
    if (c >= '0' && c <= '9')
        return c - '0';
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    if (c >= 'A' && c <= 'F')
        return c - 'A' + 10;
    return -1;
}

gs_status gs_colour_parse(const char *text, float rgb[3])
{
    const char *s = text[0] == '#' ? text + 1 : text;
    if (strlen(s) != 6)
        return gs_error(GS_ERR_INVALID, "colour '%s' is not #rrggbb", text);
    for (int i = 0; i < 3; i++) {
        int hi = hex_digit(s[2 * i]), lo = hex_digit(s[2 * i + 1]);
        if (hi < 0 || lo < 0)
            return gs_error(GS_ERR_INVALID, "colour '%s' is not #rrggbb", text);
        rgb[i] = (float)(hi * 16 + lo) / 255.0f;
    }
    return GS_OK;
}
