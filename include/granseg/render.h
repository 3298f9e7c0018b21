/// Rendering and image products: the `[render]` preset section, the off-screen renderer, and
/// the frame sink (`gs_visuals`) that the runner feeds snapshots to; the sink's `[video]` and
/// `[output]` sections are in video.h and output.h.
#ifndef GRANSEG_RENDER_H
#define GRANSEG_RENDER_H

#include <stddef.h>
#include <stdint.h>

#include "granseg/fields.h"
#include "granseg/image.h"
#include "granseg/output.h"
#include "granseg/params.h"
#include "granseg/snapshot.h"
#include "granseg/status.h"
#include "granseg/video.h"

/// Bits of gs_render_def.layers, in the order of `gs_render_layer_names`.
enum {
    GS_LAYER_DISKS = 1u << 0,
    GS_LAYER_VORONOI = 1u << 1,
    GS_LAYER_DOMAINS = 1u << 2,
    GS_LAYER_LABELS = 1u << 3,
};

/// What sets a disk's colour.
typedef enum gs_colour_by {
    GS_COLOUR_PAPER = 0, ///< p black, c light grey: the paper's photographs
    GS_COLOUR_SPECIES,   ///< each species its own colour from the colour map
    GS_COLOUR_SPEED,     ///< |v| through the colour map, 0 .. colour_max [m/s]
    GS_COLOUR_RHO,       ///< the c's Voronoi rho_i through the colour map (p's stay black)
} gs_colour_by;

typedef enum gs_colormap { GS_CMAP_VIRIDIS = 0, GS_CMAP_CIVIDIS } gs_colormap;

/// How the disk layer draws its disks.
typedef enum gs_disk_primitive {
    GS_DISK_AUTO = 0, ///< point sprites, or quads where a disk is wider than the largest point
    GS_DISK_QUADS,    ///< quads of four vertices always (benchmarks, comparisons)
} gs_disk_primitive;

/// Bits of gs_render_def.voronoi_style and .domain_style.
enum { GS_STYLE_FILL = 1u << 0, GS_STYLE_EDGES = 1u << 1 };

typedef struct gs_render_def {
    long width, height;  ///< output image size [px]; 0 height: from the tray's aspect
    long supersample;    ///< draw at k times the size and average down (1 = off)
    int disk_primitive;  ///< gs_disk_primitive
    unsigned layers;     ///< GS_LAYER_* bits
    gs_double_list crop; ///< empty, or x0, y0, x1, y1 [m]: the region that fills the frame
    char background[GS_PARAM_STRING_MAX]; ///< tray colour, "#rrggbb"
    char c_colour[GS_PARAM_STRING_MAX];   ///< c colour in the paper look, "#rrggbb"
    char p_colour[GS_PARAM_STRING_MAX];   ///< p colour in the paper look, "#rrggbb"
    int colour_by;                        ///< gs_colour_by
    int colormap;                         ///< gs_colormap
    double colour_min, colour_max;        ///< colour map range (speed [m/s] or rho [1])
    unsigned voronoi_style;               ///< GS_STYLE_FILL and/or GS_STYLE_EDGES
    double voronoi_alpha;                 ///< opacity of the filled Voronoi cells
    double rho_min, rho_max;              ///< rho range of the Voronoi fill colours
    unsigned domain_style;                ///< GS_STYLE_FILL (tint) and/or GS_STYLE_EDGES (contour)
    double domain_alpha;                  ///< opacity of the domain tint
    char domain_colour[GS_PARAM_STRING_MAX]; ///< tint and contour colour, "#rrggbb"
    double scale_bar_mm;                     ///< scale bar length [mm]; 0 hides it
    char panel_letter[GS_PARAM_STRING_MAX];  ///< e.g. "a"; empty hides it
    double frame_interval;                   ///< seconds between frames; 0: only frame_times
    gs_double_list frame_times;              ///< explicit frame times [s], ascending
} gs_render_def;

/// Paper look at 1920 px wide, height from the aspect (1920x960 for the full tray at 10.7 px/mm,
/// R_c = 8 px), disks and labels.
gs_render_def gs_render_def_default(void);
extern const gs_param gs_render_params[];
extern const size_t gs_render_param_count;
extern const char *const gs_render_layer_names[];

/// Parses "#rrggbb" (or "rrggbb") into 0..1 components.
gs_status gs_colour_parse(const char *text, float rgb[3]);

/* ---- The renderer: one OSMesa context, drawing snapshots into RGBA images. ---- */

typedef struct gs_renderer gs_renderer;

/// What analysis hands over for the overlays; either may be NULL when not asked for.
typedef struct gs_overlays {
    const gs_scalar_field *domains;
    const gs_voronoi_cells *voronoi;
} gs_overlays;

/// Creates an OSMesa GL 4.5 core context and the shader programs for a tray of lx x ly metres.
/// Fails with GS_ERR_UNAVAILABLE naming the cause (and the Debian package) when no context can
/// be had, or with a message naming shader file and line when a shader does not compile.
gs_status gs_renderer_create(const gs_render_def *def, double lx, double ly, gs_renderer **out);

/// Output size in pixels (after any rounding the def asked for).
void gs_renderer_size(const gs_renderer *r, int *width, int *height);

/// Draws one frame into `image` (resized to the output size): top row is y = Ly (or the crop's
/// top), RGBA8, straight alpha 255 everywhere.
gs_status gs_renderer_draw(gs_renderer *r, const gs_snapshot *snap, const gs_overlays *ov,
                           gs_image *image);

/// Seconds spent in each part of gs_renderer_draw since the renderer was created, for
/// benchmarks: what to speed up is only known once it is measured.
typedef struct gs_render_timing {
    long frames;
    double setup_s;  /* vertex data on the CPU and its upload */
    double gl_s;     /* glFinish: llvmpipe's rasterisation of every layer */
    double copy_s;   /* GL buffer into the image (read back, flip or box filter) */
    double labels_s; /* cairo annotations */
} gs_render_timing;
void gs_renderer_timing(const gs_renderer *r, gs_render_timing *out);

/// Whether the disk layer drew its last frame as point sprites (1) or quads (0).
int gs_renderer_disks_as_points(const gs_renderer *r);

void gs_renderer_free(gs_renderer *r);

/* ---- The frame sink the runner calls. ---- */

/// Bits of gs_visuals_needs.
enum { GS_NEED_DOMAINS = 1u << 0, GS_NEED_VORONOI = 1u << 1 };

typedef struct gs_visuals gs_visuals;

/// Checks, before anything is drawn or written, what the images of a tray of lx x ly metres
/// need: the colours (render.background, c_colour, p_colour, domain_colour: #rrggbb), the crop
/// (four numbers, not empty), the frame size (at most 16384 px a side, supersampling
/// included), frame_times that increase, and for the products named a schedule (movie and
/// frames: frame_interval > 0 or frame_times; figure: figure_times or frame_times). On failure
/// `key` names the key at fault ("render.background") and the message says why;
/// gs_visuals_create makes the same checks.
gs_status gs_visuals_check(const gs_render_def *r, const gs_output_def *o, double lx, double ly,
                           const char **key);

/// Sets up what the products need: a renderer only when an image product is named, a PNG
/// sequence in out_dir/frames, a movie out_dir/movie.<ext>, a figure out_dir/figure.png.
/// With no image product it succeeds and every frame call does nothing.
gs_status gs_visuals_create(const gs_render_def *r, const gs_video_def *v, const gs_output_def *o,
                            double lx, double ly, const char *out_dir, gs_visuals **out);

/// The next frame time strictly after `after` [s], INFINITY when there is none.
double gs_visuals_next_time(const gs_visuals *vis, double after);

/// Which overlays (GS_NEED_* bits) gs_visuals_frame wants, so analysis runs only when needed.
unsigned gs_visuals_needs(const gs_visuals *vis);

/// Draws a snapshot taken at a frame time and hands it to the sinks (PNG worker, encoder
/// thread, figure panels). Returns an error a sink thread met earlier, if any.
gs_status gs_visuals_frame(gs_visuals *vis, const gs_snapshot *snap, const gs_overlays *ov);

/// For a run resumed at simulated time t: takes back the figure panels drawn before t (kept in
/// out_dir/figure_panels/ until the figure is written), and keeps the movie written before t as
/// movie_1.<ext> (movie_2, ... after later resumes), since movie.<ext> starts again at t.
gs_status gs_visuals_resume(gs_visuals *vis, double t);

/// At a checkpoint: the movie so far is made durable (gs_video_checkpoint); `*movie_bytes` is
/// its length then (0 without a movie), which the checkpoint records. `stopping`: the checkpoint
/// of a stop request, whose work is bounded (gs_video_stop: the frames not yet encoded are
/// dropped); the movie takes no more frames.
gs_status gs_visuals_checkpoint(gs_visuals *vis, int stopping, uint64_t *movie_bytes);

/// Before a resume opens its movie: a `movie.<ext>.part` that a killed run left is cut to the
/// `movie_bytes` its checkpoint recorded (the frames before the checkpoint) and kept as
/// movie_N.<ext>, as the movie of an interrupted run is by gs_visuals_resume.
gs_status gs_visuals_keep_killed_movie(const gs_video_def *v, const char *out_dir,
                                       uint64_t movie_bytes, double t);

/// Flushes and closes the movie, waits for PNGs, writes the figure (and then removes the kept
/// panels).
gs_status gs_visuals_finish(gs_visuals *vis);

/// Error or signal path: stops taking frames, closes the movie so that it plays, drops the
/// figure. Safe to call after gs_visuals_finish or twice.
void gs_visuals_abort(gs_visuals *vis);

/// After an error: like gs_visuals_abort, but the unfinished movie is removed rather than
/// finalised, so that nothing looks whole that is not.
void gs_visuals_discard(gs_visuals *vis);

/// Frees everything (calls gs_visuals_abort first if neither finish nor abort was called).
void gs_visuals_free(gs_visuals *vis);

#endif
