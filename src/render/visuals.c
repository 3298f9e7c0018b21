#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "granseg/figure.h"
#include "granseg/path.h"
#include "granseg/png_writer.h"
#include "granseg/render.h"
#include "granseg/video.h"

struct gs_visuals {
    gs_render_def rdef;
    gs_video_def vdef;
    gs_output_def odef;
    char out_dir[3800];
    gs_renderer *renderer; /* NULL when no image product is asked for */
    gs_image image;
    gs_png_sequence *frames;
    gs_video *movie;
    gs_figure *figure;
    gs_double_list figure_times;
    int sequence;              /* movie or frames: the regular schedule matters */
    double last_sequence_time; /* of the last frame to the movie and frames; NAN: none yet */
    int closed;
};

/* Times from a preset are compared with the times the runner hands back, which it got from
 * gs_visuals_next_time: equal up to rounding in the runner's own arithmetic. */
static int same_time(double a, double b)
{
    return fabs(a - b) <= 1e-9 * fmax(1.0, fabs(b));
}

static gs_status make_dir(const char *dir)
{
    char buf[4096];
    gs_status s = gs_path_format(buf, sizeof buf, "%s", dir);
    if (s)
        return s;
    for (char *p = buf + 1; *p; p++) {
        if (*p != '/')
            continue;
        *p = '\0';
        if (mkdir(buf, 0777) != 0 && errno != EEXIST)
            return gs_error(GS_ERR_IO, "cannot create %s: %s", buf, strerror(errno));
        *p = '/';
    }
    if (mkdir(buf, 0777) != 0 && errno != EEXIST)
        return gs_error(GS_ERR_IO, "cannot create %s: %s", buf, strerror(errno));
    return GS_OK;
}

/* A video needs even sizes (4:2:0 chroma): round up and say so. */
static gs_status open_renderer(gs_visuals *vis, double lx, double ly)
{
    gs_status s = gs_renderer_create(&vis->rdef, lx, ly, &vis->renderer);
    if (s || !(vis->odef.products & GS_PRODUCT_MOVIE))
        return s;
    int w, h;
    gs_renderer_size(vis->renderer, &w, &h);
    if (!((w | h) & 1))
        return GS_OK;
    fprintf(stderr, "granseg: [render] size %dx%d rounded to %dx%d for the video\n", w, h,
            w + (w & 1), h + (h & 1));
    vis->rdef.width = w + (w & 1);
    vis->rdef.height = h + (h & 1);
    gs_renderer_free(vis->renderer);
    vis->renderer = NULL;
    return gs_renderer_create(&vis->rdef, lx, ly, &vis->renderer);
}

static gs_status open_sinks(gs_visuals *vis)
{
    int w, h;
    gs_renderer_size(vis->renderer, &w, &h);
    char path[4096];
    gs_status s = make_dir(vis->out_dir);
    unsigned p = vis->odef.products;
    if (!s && (p & GS_PRODUCT_FRAMES)) {
        s = gs_path_join(path, sizeof path, vis->out_dir, "frames");
        if (!s)
            s = gs_png_sequence_open(path, vis->odef.png_compression, 4, &vis->frames);
    }
    if (!s && (p & GS_PRODUCT_MOVIE)) {
        s = gs_path_format(path, sizeof path, "%s/movie.%s", vis->out_dir,
                           gs_video_extension(vis->vdef.codec));
        if (!s)
            s = gs_video_open(path, &vis->vdef, w, h, &vis->movie);
    }
    if (!s && (p & GS_PRODUCT_FIGURE))
        s = gs_figure_create(vis->figure_times.count, (int)vis->odef.figure_columns, w, h,
                             &vis->figure);
    return s;
}

/* The file of the first image product, for messages. */
static void product_file(const gs_visuals *vis, char *out, size_t size)
{
    unsigned p = vis->odef.products;
    if (p & GS_PRODUCT_MOVIE)
        snprintf(out, size, "%s/movie.%s", vis->out_dir, gs_video_extension(vis->vdef.codec));
    else if (p & GS_PRODUCT_FIGURE)
        snprintf(out, size, "%s/figure.png", vis->out_dir);
    else
        snprintf(out, size, "%s/frames", vis->out_dir);
}

/* Out of memory at the size the preset chose: the message names the file being made, the
   frame size and the key that sets it (`file` NULL: the first image product). Other errors
   pass as they are. */
static gs_status memory_error(const gs_visuals *vis, const char *file, gs_status s)
{
    if (s != GS_ERR_NOMEM)
        return s;
    char why[1024], path[4200], size[64] = "";
    snprintf(why, sizeof why, "%s", gs_last_error());
    if (file)
        snprintf(path, sizeof path, "%s/%s", vis->out_dir, file);
    else
        product_file(vis, path, sizeof path);
    if (vis->renderer) {
        int w, h;
        gs_renderer_size(vis->renderer, &w, &h);
        snprintf(size, sizeof size, " (%d x %d px)", w, h);
    }
    return gs_error(s,
                    "%s: out of memory (%s); [render] width = %ld sets the frames' size%s: a "
                    "smaller width needs less",
                    path, why, vis->rdef.width, size);
}

/* The frame size layout() (renderer.c) gives a region of w x h metres. */
static gs_status check_size(const gs_render_def *r, double w, double h, const char **key)
{
    *key = "render.width";
    double height = r->height ? (double)r->height : fmax(1, round((double)r->width * h / w));
    double k = r->supersample > 0 ? (double)r->supersample : 1;
    if (!(height <= 16384) || (double)r->width * k > 16384 || height * k > 16384)
        return gs_error(GS_ERR_INVALID,
                        "[render] width = %ld gives frames of %ld x %.0f px for the region of %g "
                        "x %g m, which at supersample = %.0f exceed 16384 px a side",
                        r->width, r->width, height, w, h, k);
    return GS_OK;
}

gs_status gs_visuals_check(const gs_render_def *r, const gs_output_def *o, double lx, double ly,
                           const char **key)
{
    static const char *const colour_keys[] = {"background", "c_colour", "p_colour",
                                              "domain_colour"};
    const char *const colours[] = {r->background, r->c_colour, r->p_colour, r->domain_colour};
    static char named[64];
    for (size_t i = 0; i < sizeof colour_keys / sizeof colour_keys[0]; i++) {
        float rgb[3];
        if (gs_colour_parse(colours[i], rgb) != GS_OK) {
            snprintf(named, sizeof named, "render.%s", colour_keys[i]);
            *key = named;
            return gs_error(GS_ERR_INVALID, "[render] %s: '%s' is not a colour #rrggbb",
                            colour_keys[i], colours[i]);
        }
    }
    *key = "render.crop";
    double w = lx, h = ly;
    if (r->crop.count == 4) {
        const double *c = r->crop.values;
        if (!(c[2] > c[0] && c[3] > c[1]))
            return gs_error(GS_ERR_INVALID,
                            "[render] crop %g, %g, %g, %g is empty (x1 > x0 and y1 > y0 are "
                            "needed)",
                            c[0], c[1], c[2], c[3]);
        w = c[2] - c[0];
        h = c[3] - c[1];
    } else if (r->crop.count != 0) {
        return gs_error(GS_ERR_INVALID, "[render] crop needs 4 numbers (x0, y0, x1, y1), got %zu",
                        r->crop.count);
    }
    gs_status s = check_size(r, w, h, key);
    if (s)
        return s;
    const gs_double_list *t = &r->frame_times;
    *key = "render.frame_times";
    for (size_t i = 1; i < t->count; i++)
        if (!(t->values[i] > t->values[i - 1]))
            return gs_error(GS_ERR_INVALID, "[render] frame_times must increase");
    *key = "render.frame_interval";
    if ((o->products & (GS_PRODUCT_MOVIE | GS_PRODUCT_FRAMES)) && !(r->frame_interval > 0) &&
        t->count == 0)
        return gs_error(GS_ERR_INVALID,
                        "movie/frames need [render] frame_interval > 0 or frame_times");
    *key = "output.figure_times";
    if ((o->products & GS_PRODUCT_FIGURE) && o->figure_times.count == 0 && t->count == 0)
        return gs_error(GS_ERR_INVALID,
                        "the figure needs [output] figure_times or [render] frame_times");
    *key = NULL;
    return GS_OK;
}

static gs_status check_schedule(const gs_visuals *vis, double lx, double ly)
{
    const char *key;
    return gs_visuals_check(&vis->rdef, &vis->odef, lx, ly, &key);
}

gs_status gs_visuals_create(const gs_render_def *r, const gs_video_def *v, const gs_output_def *o,
                            double lx, double ly, const char *out_dir, gs_visuals **out)
{
    *out = NULL;
    gs_visuals *vis = calloc(1, sizeof *vis);
    if (!vis)
        return gs_error(GS_ERR_NOMEM, "visuals");
    vis->rdef = *r;
    vis->vdef = *v;
    vis->odef = *o;
    gs_status s = gs_path_format(vis->out_dir, sizeof vis->out_dir, "%s", out_dir ? out_dir : ".");
    if (s) {
        free(vis);
        return s;
    }
    vis->sequence = (o->products & (GS_PRODUCT_MOVIE | GS_PRODUCT_FRAMES)) != 0;
    vis->last_sequence_time = NAN;
    vis->figure_times = o->figure_times.count ? o->figure_times : r->frame_times;
    /* No image product, no GL context: a run that writes only series never touches OSMesa. */
    if (o->products & GS_PRODUCTS_IMAGE) {
        s = check_schedule(vis, lx, ly);
        if (!s)
            s = open_renderer(vis, lx, ly);
        if (!s)
            s = open_sinks(vis);
    }
    if (s) {
        s = memory_error(vis, NULL, s);
        gs_visuals_abort(vis);
        gs_visuals_free(vis);
        return s;
    }
    *out = vis;
    return GS_OK;
}

static double first_after(const gs_double_list *t, double after)
{
    for (size_t i = 0; i < t->count; i++)
        if (t->values[i] > after)
            return t->values[i];
    return INFINITY;
}

/* The next time of the movie's and frames' schedule strictly after `after`. */
static double next_sequence_time(const gs_visuals *vis, double after)
{
    double best = INFINITY;
    if (vis->sequence) {
        double dt = vis->rdef.frame_interval;
        if (dt > 0) {
            /* k dt, computed the same way every time, so the runner gets exact repeats. */
            double k = after < 0 ? 0 : floor(after / dt);
            while (k > 0 && (k - 1) * dt > after)
                k--;
            while (k * dt <= after)
                k++;
            best = k * dt;
        }
        best = fmin(best, first_after(&vis->rdef.frame_times, after));
    }
    return best;
}

double gs_visuals_next_time(const gs_visuals *vis, double after)
{
    if (!vis->renderer || vis->closed)
        return INFINITY;
    double best = next_sequence_time(vis, after);
    if (vis->figure)
        best = fmin(best, first_after(&vis->figure_times, after));
    return best;
}

unsigned gs_visuals_needs(const gs_visuals *vis)
{
    if (!vis->renderer)
        return 0;
    unsigned need = 0;
    if (vis->rdef.layers & GS_LAYER_DOMAINS)
        need |= GS_NEED_DOMAINS;
    if ((vis->rdef.layers & GS_LAYER_VORONOI) ||
        ((vis->rdef.layers & GS_LAYER_DISKS) && vis->rdef.colour_by == GS_COLOUR_RHO))
        need |= GS_NEED_VORONOI;
    return need;
}

static int on_sequence_schedule(const gs_visuals *vis, double t)
{
    double dt = vis->rdef.frame_interval;
    if (dt > 0 && t >= 0 && same_time(round(t / dt) * dt, t))
        return 1;
    for (size_t i = 0; i < vis->rdef.frame_times.count; i++)
        if (same_time(vis->rdef.frame_times.values[i], t))
            return 1;
    return 0;
}

/* A schedule time already reached at t: before it, or t itself up to rounding. */
static int at_or_before(double when, double t)
{
    return when <= t || same_time(when, t);
}

/* Panels are also kept as files until the figure is written, so that a run resumed from a
 * checkpoint still composes the panels it drew before the interruption. */
static gs_status panel_path(const gs_visuals *vis, size_t index, char *out, size_t size)
{
    return gs_path_format(out, size, "%s/figure_panels/panel_%03zu.png", vis->out_dir, index);
}

static gs_status keep_panel(gs_visuals *vis, size_t index)
{
    char path[4096];
    gs_status s = gs_path_join(path, sizeof path, vis->out_dir, "figure_panels");
    if (!s)
        s = make_dir(path);
    if (!s)
        s = panel_path(vis, index, path, sizeof path);
    /* fast compression: the file lives only until the figure is written */
    return s ? s : gs_png_write(path, &vis->image, GS_PNG_FAST);
}

/* Once the figure is written its panels' files have served. */
static void drop_kept_panels(const gs_visuals *vis)
{
    char path[4096];
    for (size_t i = 0; i < vis->figure_times.count; i++) {
        if (!panel_path(vis, i, path, sizeof path))
            remove(path);
    }
    if (!gs_path_join(path, sizeof path, vis->out_dir, "figure_panels"))
        rmdir(path);
}

gs_status gs_visuals_resume(gs_visuals *vis, double t)
{
    if (!vis->renderer)
        return GS_OK;
    gs_status s = GS_OK;
    for (size_t i = 0; !s && vis->figure && i < vis->figure_times.count; i++) {
        double when = vis->figure_times.values[i];
        char path[4096];
        if ((s = panel_path(vis, i, path, sizeof path)))
            break;
        if (!at_or_before(when, t) || access(path, R_OK) != 0)
            continue;
        gs_image img = {0};
        s = gs_png_read(path, &img);
        if (!s)
            s = gs_figure_set_panel(vis->figure, i, &img, when);
        gs_image_free(&img);
    }
    /* The frames continue their numbering after those of the sequence times up to t, and the
     * last of those counts as drawn (a sample time just before a frame time drew it). */
    if (!s && vis->sequence) {
        size_t drawn = 0;
        for (double when = next_sequence_time(vis, -1.0); at_or_before(when, t);
             when = next_sequence_time(vis, when)) {
            drawn++;
            vis->last_sequence_time = when;
        }
        if (vis->frames)
            gs_png_sequence_skip(vis->frames, drawn);
    }
    /* The movie is written anew from the resume on; the part before it stays, renamed. */
    char old[4096], kept[4096];
    const char *ext = gs_video_extension(vis->vdef.codec);
    if (!s && vis->movie)
        s = gs_path_format(old, sizeof old, "%s/movie.%s", vis->out_dir, ext);
    if (!s && vis->movie && access(old, F_OK) == 0) {
        int k = 1;
        do
            s = gs_path_format(kept, sizeof kept, "%s/movie_%d.%s", vis->out_dir, k++, ext);
        while (!s && access(kept, F_OK) == 0);
        if (s)
            return s;
        if (rename(old, kept) != 0)
            s = gs_error(GS_ERR_IO, "cannot keep %s as %s: %s", old, kept, strerror(errno));
        else
            fprintf(stderr, "granseg: the movie before t = %.6g s is kept as %s\n", t, kept);
    }
    return s;
}

gs_status gs_visuals_frame(gs_visuals *vis, const gs_snapshot *snap, const gs_overlays *ov)
{
    if (!vis->renderer || vis->closed)
        return GS_OK;
    long panel = -1;
    for (size_t i = 0; vis->figure && i < vis->figure_times.count; i++)
        if (same_time(vis->figure_times.values[i], snap->time))
            panel = (long)i;
    /* A snapshot on no schedule at all (a trajectory rendered frame by frame) still goes to
     * the movie and the frames; one that only the figure asked for goes to the figure only. */
    int to_sequence = vis->sequence && (on_sequence_schedule(vis, snap->time) || panel < 0);
    /* One frame per schedule time: the runner visits a sample time that equals a frame time up
     * to rounding (15 x 0.02 against 3 x 0.1) and then that frame time itself, and both
     * drew a frame, 12 extra frames in 6 s of a 0.1 s movie. */
    if (to_sequence && same_time(snap->time, vis->last_sequence_time))
        to_sequence = 0;
    if (to_sequence)
        vis->last_sequence_time = snap->time;
    if (!to_sequence && panel < 0)
        return GS_OK;
    gs_status s = memory_error(vis, NULL, gs_renderer_draw(vis->renderer, snap, ov, &vis->image));
    if (!s && to_sequence && vis->frames)
        s = memory_error(vis, "frames", gs_png_sequence_push(vis->frames, &vis->image));
    if (!s && panel >= 0)
        s = memory_error(vis, "figure.png",
                         gs_figure_set_panel(vis->figure, (size_t)panel, &vis->image, snap->time));
    if (!s && panel >= 0)
        s = keep_panel(vis, (size_t)panel);
    /* The movie is served last and takes the frame itself: a full-frame copy less (1 CPU ms
     * at 1920x960), on a machine where x264 already keeps every core busy. The renderer draws
     * the next frame into the storage it gets back. */
    if (!s && to_sequence && vis->movie)
        s = gs_video_push_swap(vis->movie, &vis->image);
    return s;
}

gs_status gs_visuals_finish(gs_visuals *vis)
{
    if (vis->closed)
        return GS_OK;
    vis->closed = 1;
    gs_status s = gs_video_close(vis->movie);
    vis->movie = NULL;
    gs_status t = gs_png_sequence_close(vis->frames);
    vis->frames = NULL;
    if (!s)
        s = t;
    if (vis->figure) {
        size_t got = gs_figure_filled(vis->figure);
        if (got < vis->figure_times.count)
            fprintf(stderr, "granseg: figure: %zu of %zu panel times were reached\n", got,
                    vis->figure_times.count);
        char path[4096];
        t = got ? gs_path_join(path, sizeof path, vis->out_dir, "figure.png") : GS_OK;
        if (!t && got)
            t = memory_error(vis, "figure.png",
                             gs_figure_write(vis->figure, path, vis->odef.png_compression));
        if (!s)
            s = t;
        if (!t)
            drop_kept_panels(vis);
    }
    return s;
}

void gs_visuals_abort(gs_visuals *vis)
{
    if (!vis || vis->closed)
        return;
    vis->closed = 1;
    gs_video_abort(vis->movie);
    vis->movie = NULL;
    gs_png_sequence_close(vis->frames);
    vis->frames = NULL;
}

gs_status gs_visuals_checkpoint(gs_visuals *vis, int stopping, uint64_t *movie_bytes)
{
    *movie_bytes = 0;
    if (!vis->movie || vis->closed)
        return GS_OK;
    return stopping ? gs_video_stop(vis->movie, movie_bytes)
                    : gs_video_checkpoint(vis->movie, movie_bytes);
}

gs_status gs_visuals_keep_killed_movie(const gs_video_def *v, const char *out_dir,
                                       uint64_t movie_bytes, double t)
{
    const char *ext = gs_video_extension(v->codec);
    char part[4200], kept[4200];
    gs_status s = gs_path_format(part, sizeof part, "%s/movie.%s.part", out_dir, ext);
    if (s)
        return s;
    struct stat st;
    if (stat(part, &st) != 0)
        return GS_OK;
    if (movie_bytes == 0 || (uint64_t)st.st_size < movie_bytes) {
        /* nothing of it is vouched for by the checkpoint */
        unlink(part);
        return GS_OK;
    }
    if (truncate(part, (off_t)movie_bytes) != 0)
        return gs_error(GS_ERR_IO, "cannot cut %s to the checkpoint: %s", part, strerror(errno));
    int k = 1;
    do
        s = gs_path_format(kept, sizeof kept, "%s/movie_%d.%s", out_dir, k++, ext);
    while (!s && access(kept, F_OK) == 0);
    if (s)
        return s;
    if (rename(part, kept) != 0)
        return gs_error(GS_ERR_IO, "cannot keep %s as %s: %s", part, kept, strerror(errno));
    fprintf(stderr, "granseg: the movie before t = %.6g s (of a killed run) is kept as %s\n", t,
            kept);
    return GS_OK;
}

void gs_visuals_discard(gs_visuals *vis)
{
    if (!vis || vis->closed)
        return;
    vis->closed = 1;
    gs_video_discard(vis->movie);
    vis->movie = NULL;
    gs_png_sequence_close(vis->frames);
    vis->frames = NULL;
}

void gs_visuals_free(gs_visuals *vis)
{
    if (!vis)
        return;
    gs_visuals_abort(vis);
    gs_figure_free(vis->figure);
    gs_renderer_free(vis->renderer);
    gs_image_free(&vis->image);
    free(vis);
}
