#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "granseg/clock.h"
#include "render/renderer_private.h"

#if __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "gs_image holds cairo's native ARGB32, assumed to be B,G,R,A bytes (little-endian)"
#endif

void gs_rgba8(const float rgb[3], float alpha, uint8_t out[4])
{
    for (int i = 0; i < 3; i++)
        out[i] = (uint8_t)lrintf(fminf(fmaxf(rgb[i], 0.0f), 1.0f) * 255.0f);
    out[3] = (uint8_t)lrintf(fminf(fmaxf(alpha, 0.0f), 1.0f) * 255.0f);
}

/* The frame keeps square pixels: the region (tray or crop) is centred and the other axis
 * widened, so with the tray's own aspect the tray fills the frame exactly. */
static gs_status layout(gs_renderer *r, const gs_render_def *def, double lx, double ly)
{
    double x0 = 0, y0 = 0, x1 = lx, y1 = ly;
    if (def->crop.count == 4) {
        x0 = def->crop.values[0];
        y0 = def->crop.values[1];
        x1 = def->crop.values[2];
        y1 = def->crop.values[3];
        if (!(x1 > x0 && y1 > y0))
            return gs_error(GS_ERR_INVALID, "[render] crop %g, %g, %g, %g is empty", x0, y0, x1,
                            y1);
    } else if (def->crop.count != 0) {
        return gs_error(GS_ERR_INVALID, "[render] crop needs 4 numbers (x0, y0, x1, y1), got %zu",
                        def->crop.count);
    }
    double w = x1 - x0, h = y1 - y0;
    if (def->width < 16 || def->width > 16384 || def->height < 0 || def->height > 16384)
        return gs_error(GS_ERR_INVALID, "[render] size %ldx%ld", def->width, def->height);
    r->width = (int)def->width;
    r->height = def->height ? (int)def->height : (int)lround(def->width * h / w);
    if (r->height < 1)
        r->height = 1;
    r->px_per_m = fmin(r->width / w, r->height / h);
    double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
    double hw = 0.5 * r->width / r->px_per_m, hh = 0.5 * r->height / r->px_per_m;
    r->view[0] = cx - hw;
    r->view[1] = cy - hh;
    r->view[2] = cx + hw;
    r->view[3] = cy + hh;
    r->k = (int)def->supersample;
    if (r->k < 1 || r->k > 4)
        return gs_error(GS_ERR_INVALID, "[render] supersample %ld is not 1..4", def->supersample);
    if ((long)r->width * r->k > 16384 || (long)r->height * r->k > 16384)
        return gs_error(GS_ERR_INVALID, "[render] %dx%d at supersample %d exceeds 16384 px",
                        r->width, r->height, r->k);
    return GS_OK;
}

static gs_status colours(gs_renderer *r)
{
    gs_status s = gs_colour_parse(r->def.background, r->background);
    if (!s)
        s = gs_colour_parse(r->def.c_colour, r->c_rgb);
    if (!s)
        s = gs_colour_parse(r->def.p_colour, r->p_rgb);
    if (!s)
        s = gs_colour_parse(r->def.domain_colour, r->domain_rgb);
    return s;
}

static gs_status programs(gs_renderer *r)
{
    gs_status s = gs_gl_program("disk.vert", "disk.frag", &r->disk_prog);
    if (!s)
        s = gs_gl_program("poly.vert", "poly.frag", &r->poly_prog);
    if (!s)
        s = gs_gl_program("domain.vert", "domain.frag", &r->domain_prog);
    if (!s)
        s = gs_gl_program("disk_point.vert", "disk_point.frag", &r->point_prog);
    if (s)
        return s;
    r->point_view = glGetUniformLocation(r->point_prog, "view");
    r->point_scale = glGetUniformLocation(r->point_prog, "px_per_m");
    /* The vertex shader sets each sprite's size; the driver's limit decides when the disk
     * layer needs quads instead. */
    glEnable(GL_PROGRAM_POINT_SIZE);
    GLfloat range[2] = {1, 1};
    glGetFloatv(GL_POINT_SIZE_RANGE, range);
    r->max_point_px = range[1];
    r->disk_view = glGetUniformLocation(r->disk_prog, "view");
    r->disk_scale = glGetUniformLocation(r->disk_prog, "px_per_m");
    r->poly_view = glGetUniformLocation(r->poly_prog, "view");
    r->dom_view = glGetUniformLocation(r->domain_prog, "view");
    r->dom_extent = glGetUniformLocation(r->domain_prog, "extent");
    r->dom_field = glGetUniformLocation(r->domain_prog, "field");
    r->dom_threshold = glGetUniformLocation(r->domain_prog, "threshold");
    r->dom_tint = glGetUniformLocation(r->domain_prog, "tint");
    r->dom_tint_alpha = glGetUniformLocation(r->domain_prog, "tint_alpha");
    r->dom_contour_alpha = glGetUniformLocation(r->domain_prog, "contour_alpha");

    glGenVertexArrays(1, &r->disk_vao);
    glGenBuffers(1, &r->disk_vbo);
    glGenBuffers(1, &r->disk_ibo);
    glBindVertexArray(r->disk_vao);
    glBindBuffer(GL_ARRAY_BUFFER, r->disk_vbo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, r->disk_ibo);
    GLsizei st = sizeof(gs_disk_vertex);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, st, (void *)offsetof(gs_disk_vertex, x));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, st, (void *)offsetof(gs_disk_vertex, r));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, st,
                          (void *)offsetof(gs_disk_vertex, rgba));
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 2, GL_BYTE, GL_FALSE, st, (void *)offsetof(gs_disk_vertex, corner));

    glGenVertexArrays(1, &r->point_vao);
    glGenBuffers(1, &r->point_vbo);
    glBindVertexArray(r->point_vao);
    glBindBuffer(GL_ARRAY_BUFFER, r->point_vbo);
    st = sizeof(gs_point_vertex);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, st, (void *)offsetof(gs_point_vertex, x));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, st, (void *)offsetof(gs_point_vertex, r));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, st,
                          (void *)offsetof(gs_point_vertex, rgba));

    glGenVertexArrays(1, &r->poly_vao);
    glGenBuffers(1, &r->poly_vbo);
    glBindVertexArray(r->poly_vao);
    glBindBuffer(GL_ARRAY_BUFFER, r->poly_vbo);
    st = sizeof(gs_poly_vertex);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, st, (void *)offsetof(gs_poly_vertex, x));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, st,
                          (void *)offsetof(gs_poly_vertex, rgba));

    glGenVertexArrays(1, &r->empty_vao);
    glGenTextures(1, &r->field_tex);
    glBindTexture(GL_TEXTURE_2D, r->field_tex);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glBindVertexArray(0);
    return gs_gl_check("renderer setup");
}

gs_status gs_renderer_create(const gs_render_def *def, double lx, double ly, gs_renderer **out)
{
    *out = NULL;
    if (!(lx > 0 && ly > 0))
        return gs_error(GS_ERR_INVALID, "tray %g x %g m", lx, ly);
    gs_renderer *r = calloc(1, sizeof *r);
    if (!r)
        return gs_error(GS_ERR_NOMEM, "cannot allocate a renderer");
    r->def = *def;
    r->lx = lx;
    r->ly = ly;
    gs_status s = layout(r, def, lx, ly);
    if (!s)
        s = colours(r);
    if (!s)
        s = gs_gl_context_create(&r->gl, r->width * r->k, r->height * r->k);
    if (!s) {
        r->readback = malloc((size_t)r->gl.width * (size_t)r->gl.height * 4);
        if (!r->readback)
            s = gs_error(GS_ERR_NOMEM, "cannot allocate the read-back buffer of %d x %d px",
                         r->gl.width, r->gl.height);
    }
    if (!s)
        s = programs(r);
    if (s) {
        gs_renderer_free(r);
        return s;
    }
    *out = r;
    return GS_OK;
}

void gs_renderer_size(const gs_renderer *r, int *width, int *height)
{
    *width = r->width;
    *height = r->height;
}

/* GL's rows run bottom-up, gs_image's top-down; supersampled frames are box-filtered, with
 * rounding, so that equal input gives equal bytes. */
/* gs_image's rows run top-down. At supersample 1 OSMesa draws straight into the image
 * (OSMESA_Y_UP 0 makes its row 0 the top one), so there is nothing to copy: glReadPixels
 * plus a flip cost two full-frame copies per frame. Supersampled frames are read back and
 * box-filtered, with rounding, so that equal input gives equal bytes. */
static void read_back(gs_renderer *r, gs_image *img)
{
    int k = r->k, gw = r->gl.width, gh = r->gl.height;
    if (k == 1)
        return;
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glReadPixels(0, 0, gw, gh, GL_BGRA, GL_UNSIGNED_BYTE, r->readback);
    size_t row = (size_t)gw * 4;
    unsigned kk = (unsigned)(k * k);
    for (int y = 0; y < r->height; y++) {
        uint8_t *dst = img->pixels + (size_t)y * r->width * 4;
        for (int x = 0; x < r->width; x++) {
            unsigned sum[4] = {0, 0, 0, 0};
            for (int j = 0; j < k; j++) {
                const uint8_t *src =
                    r->readback + (size_t)(gh - 1 - (y * k + j)) * row + (size_t)x * k * 4;
                for (int i = 0; i < k; i++)
                    for (int c = 0; c < 4; c++)
                        sum[c] += src[i * 4 + c];
            }
            for (int c = 0; c < 4; c++)
                dst[x * 4 + c] = (uint8_t)((sum[c] + kk / 2) / kk);
        }
    }
}

gs_status gs_renderer_draw(gs_renderer *r, const gs_snapshot *snap, const gs_overlays *ov,
                           gs_image *image)
{
    gs_status s = gs_image_resize(image, r->width, r->height);
    if (!s)
        s = r->k == 1 ? gs_gl_context_bind(&r->gl, image->pixels)
                      : gs_gl_context_make_current(&r->gl);
    if (s)
        return s;
    const gs_voronoi_cells *cells = ov ? ov->voronoi : NULL;
    const gs_scalar_field *field = ov ? ov->domains : NULL;
    unsigned layers = r->def.layers;

    double t0 = gs_wall_seconds();
    glViewport(0, 0, r->gl.width, r->gl.height);
    /* Outside the tray (only when the frame's aspect or crop shows more than the tray): the
     * tray colour darkened, so the walls read as walls. When the tray covers the frame the
     * clear colour is the tray's, saving a full-frame blended quad (a third of a frame's
     * fill work on llvmpipe). */
    const double eps = 1e-9 * (r->lx + r->ly);
    int tray_covers = r->view[0] >= -eps && r->view[1] >= -eps && r->view[2] <= r->lx + eps &&
                      r->view[3] <= r->ly + eps;
    float dim = tray_covers ? 1.0f : 0.55f;
    glClearColor(r->background[0] * dim, r->background[1] * dim, r->background[2] * dim, 1.0f);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glClear(GL_COLOR_BUFFER_BIT);
    glEnable(GL_BLEND);
    /* Destination alpha stays the clear's 1: every image is opaque. Masking the alpha channel
     * instead of blending it with (ZERO, ONE) lets llvmpipe's blend skip that channel. */
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_FALSE);

    s = tray_covers ? GS_OK : gs_layer_tray(r);
    if (!s && (layers & GS_LAYER_DISKS))
        s = gs_layer_disks(r, snap, cells);
    if (!s && (layers & GS_LAYER_VORONOI) && cells)
        s = gs_layer_voronoi(r, cells);
    if (!s && (layers & GS_LAYER_DOMAINS) && field)
        s = gs_layer_domains(r, field);
    if (s)
        return s;
    double t1 = gs_wall_seconds();
    glFinish();
    double t2 = gs_wall_seconds();
    read_back(r, image);
    double t3 = gs_wall_seconds();
    if ((s = gs_gl_check("frame")))
        return s;
    if (layers & GS_LAYER_LABELS)
        s = gs_annotate(r, snap->time, image);
    double t4 = gs_wall_seconds();
    r->timing.frames++;
    r->timing.setup_s += t1 - t0;
    r->timing.gl_s += t2 - t1;
    r->timing.copy_s += t3 - t2;
    r->timing.labels_s += t4 - t3;
    return s;
}

void gs_renderer_timing(const gs_renderer *r, gs_render_timing *out)
{
    *out = r->timing;
}

int gs_renderer_disks_as_points(const gs_renderer *r)
{
    return r->drew_points;
}

void gs_renderer_free(gs_renderer *r)
{
    if (!r)
        return;
    if (r->gl.ctx && !gs_gl_context_make_current(&r->gl)) {
        glDeleteProgram(r->disk_prog);
        glDeleteProgram(r->poly_prog);
        glDeleteProgram(r->domain_prog);
        glDeleteProgram(r->point_prog);
        glDeleteBuffers(1, &r->point_vbo);
        glDeleteVertexArrays(1, &r->point_vao);
        glDeleteBuffers(1, &r->disk_vbo);
        glDeleteBuffers(1, &r->disk_ibo);
        glDeleteBuffers(1, &r->poly_vbo);
        glDeleteVertexArrays(1, &r->disk_vao);
        glDeleteVertexArrays(1, &r->poly_vao);
        glDeleteVertexArrays(1, &r->empty_vao);
        glDeleteTextures(1, &r->field_tex);
    }
    gs_gl_context_destroy(&r->gl);
    free(r->inst);
    free(r->points);
    free(r->verts);
    free(r->field);
    free(r->rho_of);
    free(r->readback);
    free(r);
}
