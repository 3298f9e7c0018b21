/* The Voronoi workspace, shared by the modules built on it (internal). */
#ifndef GRANSEG_ANALYSIS_VORONOI_INTERNAL_H
#define GRANSEG_ANALYSIS_VORONOI_INTERNAL_H

#include <libqhull_r/libqhull_r.h>
#include <pthread.h>
#include <stdint.h>

#include "granseg/voronoi.h"

#define GS_VOR_SENTINELS 8

/* One qhull run over a subset of the sites (all of them, or one side of the split with its
 * halo) and the cells of the sites it owns. */
typedef struct gs_vor_part {
    qhT qh;
    int *ids; /* global site of each qhull point; sentinels are n .. n + 7 */
    size_t n_ids, ids_cap;
    size_t *core; /* the sites whose cells this part computes, ascending */
    size_t n_core, core_cap;
    coordT *lifted; /* 3 per point: scaled x, y and x^2 + y^2 - w */
    size_t lifted_cap;
    double *cx, *cy; /* power centre of each lower facet [scaled] */
    int *tri;        /* 3 global site ids per lower facet, ascending */
    double *tangle;  /* scratch: angle of each incidence */
    size_t *inc;     /* incidences (facet ids) of core site c: inc[first[c] .. first[c+1]) */
    size_t *first;
    size_t facet_cap, inc_cap;
    double *fanx, *fany; /* one cell before clipping */
    size_t fan_cap;
    size_t *off;     /* cell vertex offsets, n_core + 1 */
    double *vx, *vy; /* cell vertices [m] */
    double *area;    /* cell areas [m^2] */
    size_t vert_cap;
    gs_status status;
} gs_vor_part;

struct gs_voronoi {
    int threads;        /* 1: one qhull run; 2: two halves on two threads when worth it */
    int n_parts;        /* parts of the last diagram */
    double per_site[2]; /* recent wall time per site [s] in one piece, in halves; 0: none */
    unsigned calls;     /* diagrams of GS_VOR_SPLIT_MIN sites or more */
    size_t n;           /* sites */
    double lx, ly;      /* box of the last diagram */
    double *sx, *sy;    /* sites [m] (compared by gs_voronoi_is_plain_of_c) */
    double *sw;         /* weights [m^2] */
    int plain;          /* all weights equal */
    size_t *particle;   /* snapshot index of each site, for gs_voronoi_of_c */
    size_t site_cap;
    double *px, *py, *pw; /* scaled sites and weights, the sentinels after the n sites */
    uint8_t *owner;       /* part that computes each site's cell */
    size_t *where;        /* index of each site in its owner's core list */
    /* the split (along x when lx >= ly, else y) [m] */
    int axis;
    double split, halo, wmax;
    double left_out[2][4]; /* box of the sites each part leaves out: a min, max, b min, max */
    gs_vor_part part[2];
    /* the helper thread that may build part 1; `pending`: part 1 is offered, `running`: the
     * helper is building it (both under `lock`) */
    pthread_t thread;
    int helper; /* 0: not started, 1: running, -1: could not be started */
    pthread_mutex_t lock;
    pthread_cond_t wake, done;
    int pending, running, quit;
    size_t *off;     /* cell vertex offsets, n + 1 */
    double *vx, *vy; /* cell vertices [m] */
    double *area;    /* cell areas [m^2] */
    size_t vert_cap;
    /* density output */
    gs_voronoi_cells cells;
    size_t cells_cap, cells_vert_cap;
    uint8_t *on_hull;
    size_t *order;
    /* inputs gathered from a snapshot by gs_voronoi_of_c */
    double *in_x, *in_y, *in_w;
    size_t in_cap;
};

/* Resizes *pp (a pointer to an array pointer) to n elements of `size` bytes. */
gs_status gs_voronoi_grow(void *pp, size_t n, size_t size);

#endif
