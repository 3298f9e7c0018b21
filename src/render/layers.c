#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "granseg/array.h"
#include "render/colormap.h"
#include "render/renderer_private.h"

static gs_status grow(void *p, size_t *cap, size_t need, size_t size)
{
    if (need <= *cap)
        return GS_OK;
    size_t n = *cap ? *cap : 1024;
    while (n < need)
        n *= 2;
    if (!gs_array_resize(p, n, size))
        return gs_error(GS_ERR_NOMEM, "render scratch of %zu items", n);
    *cap = n;
    return GS_OK;
}

static void set_view(const gs_renderer *r, GLint loc)
{
    glUniform4f(loc, (float)r->view[0], (float)r->view[1], (float)(1.0 / (r->view[2] - r->view[0])),
                (float)(1.0 / (r->view[3] - r->view[1])));
}

static void draw_polys(gs_renderer *r, GLenum mode, size_t count)
{
    glUseProgram(r->poly_prog);
    set_view(r, r->poly_view);
    glBindVertexArray(r->poly_vao);
    glBindBuffer(GL_ARRAY_BUFFER, r->poly_vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(count * sizeof(gs_poly_vertex)), r->verts,
                 GL_STREAM_DRAW);
    glDrawArrays(mode, 0, (GLsizei)count);
}

gs_status gs_layer_tray(gs_renderer *r)
{
    gs_status s = grow(&r->verts, &r->vert_cap, 4, sizeof(gs_poly_vertex));
    if (s)
        return s;
    const float xs[4] = {0, (float)r->lx, 0, (float)r->lx},
                ys[4] = {0, 0, (float)r->ly, (float)r->ly};
    for (int i = 0; i < 4; i++) {
        r->verts[i].x = xs[i];
        r->verts[i].y = ys[i];
        gs_rgba8(r->background, 1.0f, r->verts[i].rgba);
    }
    draw_polys(r, GL_TRIANGLE_STRIP, 4);
    return gs_gl_check("tray layer");
}

/* rho_i per particle from the cells, for colouring disks by local density. */
static gs_status map_rho(gs_renderer *r, size_t n, const gs_voronoi_cells *cells)
{
    gs_status s = grow(&r->rho_of, &r->rho_cap, n, sizeof(double));
    if (s)
        return s;
    for (size_t i = 0; i < n; i++)
        r->rho_of[i] = NAN;
    for (size_t k = 0; cells && k < cells->n_cells; k++)
        if (cells->particle[k] < n)
            r->rho_of[cells->particle[k]] = cells->rho[k];
    return GS_OK;
}

/* A disk's colour when it depends on the species alone: colour_by paper or species, and the
 * paper colours otherwise. */
static void species_rgb(const gs_renderer *r, int is_p, float rgb[3])
{
    if (r->def.colour_by == GS_COLOUR_SPECIES)
        gs_colormap_eval(r->def.colormap, is_p ? 0.1 : 0.8, rgb);
    else
        memcpy(rgb, is_p ? r->p_rgb : r->c_rgb, 3 * sizeof(float));
}

static int colour_is_per_species(const gs_renderer *r)
{
    return r->def.colour_by == GS_COLOUR_PAPER || r->def.colour_by == GS_COLOUR_SPECIES;
}

static void disk_colour(const gs_renderer *r, const gs_snapshot *snap, size_t i, uint8_t out[4])
{
    const gs_render_def *d = &r->def;
    int is_p = snap->species[i] == GS_SPECIES_P;
    float rgb[3];
    if (d->colour_by == GS_COLOUR_SPEED) {
        double v = hypot(snap->vx[i], snap->vy[i]);
        gs_colormap_eval(d->colormap, (v - d->colour_min) / (d->colour_max - d->colour_min), rgb);
    } else if (d->colour_by == GS_COLOUR_RHO && !is_p && !isnan(r->rho_of[i])) {
        /* p's, and c's without a cell, keep the paper colours */
        gs_colormap_eval(d->colormap, (r->rho_of[i] - d->rho_min) / (d->rho_max - d->rho_min), rgb);
    } else {
        species_rgb(r, is_p, rgb);
    }
    gs_rgba8(rgb, 1.0f, out);
}

/* Two triangles per disk over its four corners; the indices only change when n grows. */
static gs_status disk_indices(gs_renderer *r, size_t n)
{
    if (n <= r->indexed_disks)
        return GS_OK;
    if (n > UINT32_MAX / 4)
        return gs_error(GS_ERR_INVALID, "%zu disks", n);
    uint32_t *idx = malloc(n * 6 * sizeof *idx);
    if (!idx)
        return gs_error(GS_ERR_NOMEM, "index buffer for %zu disks", n);
    const uint32_t quad[6] = {0, 1, 2, 2, 1, 3};
    for (size_t i = 0; i < n; i++)
        for (int j = 0; j < 6; j++)
            idx[6 * i + (size_t)j] = (uint32_t)(4 * i) + quad[j];
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, r->disk_ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(n * 6 * sizeof *idx), idx, GL_STATIC_DRAW);
    free(idx);
    r->indexed_disks = n;
    return GS_OK;
}

/* The quad path: four corners per disk, for disks wider than the largest point sprite. */
static gs_status disks_as_quads(gs_renderer *r, const gs_snapshot *snap)
{
    size_t n = snap->n;
    gs_status s = grow(&r->inst, &r->inst_cap, 4 * n, sizeof(gs_disk_vertex));
    if (s)
        return s;
    static const int8_t corners[4][2] = {{-1, -1}, {1, -1}, {-1, 1}, {1, 1}};
    for (size_t i = 0; i < n; i++) {
        gs_disk_vertex v;
        memset(&v, 0, sizeof v);
        v.x = (float)snap->x[i];
        v.y = (float)snap->y[i];
        v.r = (float)snap->radius[i];
        disk_colour(r, snap, i, v.rgba);
        for (int c = 0; c < 4; c++) {
            v.corner[0] = corners[c][0];
            v.corner[1] = corners[c][1];
            r->inst[4 * i + (size_t)c] = v;
        }
    }
    glUseProgram(r->disk_prog);
    set_view(r, r->disk_view);
    glUniform1f(r->disk_scale, (float)(r->px_per_m * r->k));
    glBindVertexArray(r->disk_vao);
    if ((s = disk_indices(r, n)))
        return s;
    glBindBuffer(GL_ARRAY_BUFFER, r->disk_vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(4 * n * sizeof(gs_disk_vertex)), r->inst,
                 GL_STREAM_DRAW);
    glDrawElements(GL_TRIANGLES, (GLsizei)(6 * n), GL_UNSIGNED_INT, NULL);
    return GS_OK;
}

/* One point sprite per disk: a quarter of the vertices and no triangle setup, which is where
 * llvmpipe spent most of a frame with quads. */
static gs_status disks_as_points(gs_renderer *r, const gs_snapshot *snap)
{
    size_t n = snap->n;
    gs_status s = grow(&r->points, &r->point_cap, n, sizeof(gs_point_vertex));
    if (s)
        return s;
    /* Coloured by species (the paper look included), a disk takes one of two values: converted
     * once per frame instead of once per disk, so that the conversion does not dominate this
     * loop. */
    int per_species = colour_is_per_species(r);
    uint8_t species_rgba[2][4];
    for (int p = 0; p < 2; p++) {
        float rgb[3];
        species_rgb(r, p, rgb);
        gs_rgba8(rgb, 1.0f, species_rgba[p]);
    }
    for (size_t i = 0; i < n; i++) {
        gs_point_vertex *v = &r->points[i];
        v->x = (float)snap->x[i];
        v->y = (float)snap->y[i];
        v->r = (float)snap->radius[i];
        if (per_species)
            memcpy(v->rgba, species_rgba[snap->species[i] == GS_SPECIES_P], 4);
        else
            disk_colour(r, snap, i, v->rgba);
    }
    glUseProgram(r->point_prog);
    set_view(r, r->point_view);
    glUniform1f(r->point_scale, (float)(r->px_per_m * r->k));
    glBindVertexArray(r->point_vao);
    glBindBuffer(GL_ARRAY_BUFFER, r->point_vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(n * sizeof(gs_point_vertex)), r->points,
                 GL_STREAM_DRAW);
    glDrawArrays(GL_POINTS, 0, (GLsizei)n);
    return GS_OK;
}

gs_status gs_layer_disks(gs_renderer *r, const gs_snapshot *snap, const gs_voronoi_cells *cells)
{
    size_t n = snap->n;
    if (n == 0)
        return GS_OK;
    if (r->def.colour_by == GS_COLOUR_RHO) {
        gs_status s = map_rho(r, n, cells);
        if (s)
            return s;
    }
    /* The whole layer goes one way, so it stays one draw call: points unless one disk (with
     * its half-pixel ramp margin, as in disk_point.vert) is wider than the driver's largest
     * point; render.disk_primitive = quads asks for quads always. */
    double r_max = 0;
    for (size_t i = 0; i < n; i++)
        r_max = fmax(r_max, snap->radius[i]);
    double size_px = 2.0 * r_max * r->px_per_m * r->k + 1.0;
    r->drew_points = size_px <= r->max_point_px && r->def.disk_primitive != GS_DISK_QUADS;
    gs_status s = r->drew_points ? disks_as_points(r, snap) : disks_as_quads(r, snap);
    return s ? s : gs_gl_check("disk layer");
}

gs_status gs_layer_voronoi(gs_renderer *r, const gs_voronoi_cells *cells)
{
    const gs_render_def *d = &r->def;
    size_t nv = cells->offsets[cells->n_cells];
    /* A convex cell of m vertices is a fan of m-2 triangles; its edges are m lines. */
    gs_status s = grow(&r->verts, &r->vert_cap, 3 * nv + 2 * nv, sizeof(gs_poly_vertex));
    if (s)
        return s;
    if (d->voronoi_style & GS_STYLE_FILL) {
        size_t m = 0;
        for (size_t k = 0; k < cells->n_cells; k++) {
            size_t a = cells->offsets[k], b = cells->offsets[k + 1];
            float rgb[3];
            gs_colormap_eval(d->colormap, (cells->rho[k] - d->rho_min) / (d->rho_max - d->rho_min),
                             rgb);
            uint8_t c[4];
            gs_rgba8(rgb, (float)d->voronoi_alpha, c);
            for (size_t j = a + 1; j + 1 < b; j++) {
                size_t tri[3] = {a, j, j + 1};
                for (int t = 0; t < 3; t++) {
                    r->verts[m].x = (float)cells->vx[tri[t]];
                    r->verts[m].y = (float)cells->vy[tri[t]];
                    memcpy(r->verts[m].rgba, c, 4);
                    m++;
                }
            }
        }
        draw_polys(r, GL_TRIANGLES, m);
    }
    if (d->voronoi_style & GS_STYLE_EDGES) {
        const float edge[3] = {0.12f, 0.12f, 0.12f};
        uint8_t c[4];
        gs_rgba8(edge, 0.8f, c);
        size_t m = 0;
        for (size_t k = 0; k < cells->n_cells; k++) {
            size_t a = cells->offsets[k], b = cells->offsets[k + 1];
            for (size_t j = a; j < b; j++) {
                size_t e[2] = {j, j + 1 < b ? j + 1 : a};
                for (int t = 0; t < 2; t++) {
                    r->verts[m].x = (float)cells->vx[e[t]];
                    r->verts[m].y = (float)cells->vy[e[t]];
                    memcpy(r->verts[m].rgba, c, 4);
                    m++;
                }
            }
        }
        draw_polys(r, GL_LINES, m);
    }
    return gs_gl_check("Voronoi layer");
}

gs_status gs_layer_domains(gs_renderer *r, const gs_scalar_field *f)
{
    size_t n = f->nx * f->ny;
    if (n == 0 || (!f->values && !f->mask))
        return GS_OK;
    gs_status s = grow(&r->field, &r->field_cap, n, sizeof(float));
    if (s)
        return s;
    /* The field itself when there is one (a smooth contour), else the mask as 0/1 at 1/2. */
    float threshold = f->values ? (float)f->threshold : 0.5f;
    for (size_t i = 0; i < n; i++)
        r->field[i] = f->values ? (float)f->values[i] : (float)f->mask[i];
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, r->field_tex);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R32F, (GLsizei)f->nx, (GLsizei)f->ny, 0, GL_RED, GL_FLOAT,
                 r->field);
    glUseProgram(r->domain_prog);
    set_view(r, r->dom_view);
    glUniform4f(r->dom_extent, (float)f->x0, (float)f->y0, (float)(f->x0 + f->nx * f->dx),
                (float)(f->y0 + f->ny * f->dy));
    glUniform1i(r->dom_field, 0);
    glUniform1f(r->dom_threshold, threshold);
    glUniform3f(r->dom_tint, r->domain_rgb[0], r->domain_rgb[1], r->domain_rgb[2]);
    glUniform1f(r->dom_tint_alpha,
                (r->def.domain_style & GS_STYLE_FILL) ? (float)r->def.domain_alpha : 0.0f);
    glUniform1f(r->dom_contour_alpha, (r->def.domain_style & GS_STYLE_EDGES) ? 1.0f : 0.0f);
    glBindVertexArray(r->empty_vao);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    return gs_gl_check("domain layer");
}
