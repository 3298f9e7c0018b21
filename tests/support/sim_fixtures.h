/* Small builders shared by the simulation tests. */
#ifndef GRANSEG_TEST_SIM_FIXTURES_H
#define GRANSEG_TEST_SIM_FIXTURES_H

#include <math.h>
#include <stdlib.h>

#include "granseg/sim.h"

/* One particle of species s at (x, y) with velocity (vx, vy), in the standard tray. */
static inline gs_sim *lone_particle(gs_sim_def *def, int s, double x, double y, double vx,
                                    double vy, uint64_t seed)
{
    def->n_c = s == GS_SPECIES_C;
    def->n_p = s == GS_SPECIES_P;
    if (gs_sim_def_resolve(def))
        return NULL;
    gs_frame f = {0};
    gs_frame_resize(&f, 1);
    f.x[0] = x;
    f.y[0] = y;
    f.vx[0] = vx;
    f.vy[0] = vy;
    f.radius[0] = def->species[s].radius;
    f.mass[0] = def->species[s].mass;
    f.species[0] = (uint8_t)s;
    f.snap.lx = def->lx;
    f.snap.ly = def->ly;
    gs_sim *sim = NULL;
    gs_sim_create_from(def, seed, &f.snap, &sim);
    gs_frame_free(&f);
    return sim;
}

/* The standard parameters in an lx by ly tray [m] holding n_c c's and n_p p's. */
static inline gs_sim_def standard_box(double lx, double ly, long n_c, long n_p)
{
    gs_sim_def d = gs_sim_def_default();
    d.lx = lx;
    d.ly = ly;
    d.n_c = n_c;
    d.n_p = n_p;
    return d;
}

/* A definition with no damping, noise, tray or tc: plain hard disks with restitution r. */
static inline gs_sim_def hard_disks(double lx, double ly, double r)
{
    gs_sim_def d = gs_sim_def_default();
    d.lx = lx;
    d.ly = ly;
    for (int s = 0; s < GS_SPECIES_COUNT; s++) {
        d.species[s].gamma = d.species[s].sigma_x = d.species[s].sigma_y = 0;
        d.species[s].driven = 0;
    }
    d.r_cc = d.r_cp = d.r_pp = d.r_cw = d.r_pw = r;
    d.tray_amplitude = 0;
    d.end_wall_amplitude = 0;
    d.tc = 0;
    return d;
}

#endif
