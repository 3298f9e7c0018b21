/* Snapshots for the analysis tests: lattices, random mixtures and stripes built in a gs_frame. */
#ifndef GRANSEG_TEST_ANALYSIS_FIXTURES_H
#define GRANSEG_TEST_ANALYSIS_FIXTURES_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "granseg/snapshot.h"

#define FX_RC 7.5e-4
#define FX_RP 5.4e-4
#define FX_MC 1.68e-5
#define FX_MP 5.2e-7

/* `f` must be zeroed or a frame used before (its storage is released). */
static inline void fx_begin(gs_frame *f, double lx, double ly)
{
    gs_frame_free(f);
    gs_frame_resize(f, 0);
    f->snap.lx = lx;
    f->snap.ly = ly;
}

static inline void fx_add(gs_frame *f, double x, double y, int species)
{
    size_t n = f->snap.n;
    gs_frame_resize(f, n + 1);
    f->x[n] = x;
    f->y[n] = y;
    f->vx[n] = f->vy[n] = 0;
    f->radius[n] = species == GS_SPECIES_C ? FX_RC : FX_RP;
    f->mass[n] = species == GS_SPECIES_C ? FX_MC : FX_MP;
    f->species[n] = (uint8_t)species;
}

/* Hexagonal crystal of touching c's (spacing 2 R_c), rows along x, filling a box of nx by ny
 * cells exactly: lx = 2 R nx, ly = sqrt(3) R ny. Cells then tile the box. */
static inline void fx_hex_box(gs_frame *f, int nx, int ny)
{
    double r = FX_RC, h = sqrt(3.0) * r;
    fx_begin(f, 2 * r * nx, h * ny);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            double x = 2 * r * (i + 0.25 + 0.5 * (j & 1));
            fx_add(f, x, h * (j + 0.5), GS_SPECIES_C);
        }
}

/* A k by k hexagonal cluster of touching c's centred in a box lx by ly. */
static inline void fx_hex_cluster(gs_frame *f, int k, double lx, double ly)
{
    double r = FX_RC, h = sqrt(3.0) * r;
    fx_begin(f, lx, ly);
    double x0 = 0.5 * lx - r * k, y0 = 0.5 * ly - 0.5 * h * (k - 1);
    for (int j = 0; j < k; j++)
        for (int i = 0; i < k; i++)
            fx_add(f, x0 + 2 * r * (i + 0.5 * (j & 1)), y0 + h * j, GS_SPECIES_C);
}

/* A patch of `rows` rows of `per_row` touching c's (rows along x, sqrt(3) R_c apart, every
 * other one shifted by R_c), its first centre at (x0, y0). A c whose disk would cross a wall
 * is left out: the patch is cut by that wall. Returns the c's placed. */
static inline int fx_hex_patch(gs_frame *f, double x0, double y0, int per_row, int rows)
{
    double r = FX_RC;
    int n = 0;
    for (int j = 0; j < rows; j++)
        for (int i = 0; i < per_row; i++) {
            double x = x0 + 2 * r * (i + 0.5 * (j & 1)), y = y0 + sqrt(3.0) * r * j;
            if (x < r || y < r || x > f->snap.lx - r || y > f->snap.ly - r)
                continue;
            fx_add(f, x, y, GS_SPECIES_C);
            n++;
        }
    return n;
}

static inline uint64_t fx_rng(uint64_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return *s;
}

static inline double fx_uniform(uint64_t *s)
{
    return (double)(fx_rng(s) >> 11) * 0x1.0p-53;
}

/* Random sequential addition of nc c's and np p's without overlap (a uniform mixture), by
 * rejection on a cell grid. */
static inline void fx_random_mix(gs_frame *f, double lx, double ly, size_t nc, size_t np,
                                 uint64_t seed)
{
    fx_begin(f, lx, ly);
    uint64_t s = seed * 2654435761u + 1;
    double cell = 2 * FX_RC;
    size_t gx = (size_t)(lx / cell) + 1, gy = (size_t)(ly / cell) + 1;
    size_t *head = malloc(gx * gy * sizeof *head), *next = malloc((nc + np) * sizeof *next);
    for (size_t k = 0; k < gx * gy; k++)
        head[k] = SIZE_MAX;
    for (size_t placed = 0; placed < nc + np;) {
        int sp = placed < nc ? GS_SPECIES_C : GS_SPECIES_P;
        double r = sp == GS_SPECIES_C ? FX_RC : FX_RP;
        double x = r + (lx - 2 * r) * fx_uniform(&s), y = r + (ly - 2 * r) * fx_uniform(&s);
        long ci = (long)(x / cell), cj = (long)(y / cell);
        int ok = 1;
        for (long dj = -1; dj <= 1 && ok; dj++)
            for (long di = -1; di <= 1 && ok; di++) {
                long a = ci + di, b = cj + dj;
                if (a < 0 || b < 0 || a >= (long)gx || b >= (long)gy)
                    continue;
                for (size_t q = head[(size_t)b * gx + (size_t)a]; q != SIZE_MAX && ok;
                     q = next[q]) {
                    double dx = f->x[q] - x, dy = f->y[q] - y, d = f->radius[q] + r;
                    ok = dx * dx + dy * dy >= d * d;
                }
            }
        if (!ok)
            continue;
        fx_add(f, x, y, sp);
        size_t g = (size_t)cj * gx + (size_t)ci;
        next[placed] = head[g];
        head[g] = placed++;
    }
    free(head);
    free(next);
}

#endif
