/* Private to src/render: the renderer's state, shared by its layer and annotation files. */
#ifndef GRANSEG_RENDER_RENDERER_PRIVATE_H
#define GRANSEG_RENDER_RENDERER_PRIVATE_H

#include <stdint.h>

#include "granseg/render.h"
#include "render/gl_private.h"

/* One corner of a disk's quad. */
typedef struct gs_disk_vertex {
    float x, y, r;
    uint8_t rgba[4];
    int8_t corner[2];
    uint8_t pad[2];
} gs_disk_vertex;

/* One point sprite: a whole disk. */
typedef struct gs_point_vertex {
    float x, y, r;
    uint8_t rgba[4];
} gs_point_vertex;

typedef struct gs_poly_vertex {
    float x, y;
    uint8_t rgba[4];
} gs_poly_vertex;

struct gs_renderer {
    gs_render_def def;
    gs_gl_context gl;
    int width, height; /* output size */
    int k;             /* supersampling factor */
    double lx, ly;
    double view[4];  /* x0, y0, x1, y1 [m]: what the whole frame shows */
    double px_per_m; /* output pixels per metre */
    float background[3], c_rgb[3], p_rgb[3], domain_rgb[3];

    GLuint disk_prog, poly_prog, domain_prog;
    GLint disk_view, disk_scale, poly_view, dom_view, dom_extent, dom_field, dom_threshold,
        dom_tint, dom_tint_alpha, dom_contour_alpha;
    GLuint disk_vao, disk_vbo, disk_ibo, poly_vao, poly_vbo, empty_vao, field_tex;
    GLuint point_prog, point_vao, point_vbo;
    GLint point_view, point_scale;
    float max_point_px; /* largest gl_PointSize the driver draws */
    int drew_points;    /* the last disk layer went as point sprites */
    gs_render_timing timing;

    gs_disk_vertex *inst; /* 4 per disk */
    size_t inst_cap;
    gs_point_vertex *points; /* 1 per disk */
    size_t point_cap;
    size_t indexed_disks; /* disks the index buffer covers */
    gs_poly_vertex *verts;
    size_t vert_cap;
    float *field;
    size_t field_cap;
    double *rho_of; /* per particle, NaN where no cell */
    size_t rho_cap;
    uint8_t *readback;
};

/* Layers, each one draw call (two for Voronoi fill plus edges). */
gs_status gs_layer_tray(gs_renderer *r);
gs_status gs_layer_disks(gs_renderer *r, const gs_snapshot *snap, const gs_voronoi_cells *cells);
gs_status gs_layer_voronoi(gs_renderer *r, const gs_voronoi_cells *cells);
gs_status gs_layer_domains(gs_renderer *r, const gs_scalar_field *field);

/* Time label, scale bar, legend and panel letter, drawn with cairo on the finished image. */
gs_status gs_annotate(const gs_renderer *r, double time, gs_image *image);

/* 0..1 floats to bytes. */
void gs_rgba8(const float rgb[3], float alpha, uint8_t out[4]);

#endif
