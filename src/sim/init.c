/* Initial conditions. The paper's: a reduced system of N/25 particles per species is placed
   at random on a square lattice, compressed by pistons into Lx/5 x Ly/5, equilibrated there as
   elastic disks identical but for radius, and 25 copies, each mirrored at random in x and y,
   tile the tray. */
#include <gsl/gsl_randist.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/engine.h"

static double draw_radius(gsl_rng *rng, const gs_species_def *sp)
{
    if (sp->poly_width <= 0)
        return sp->radius;
    /* Gaussian, cut at two standard deviations so that no disk is absurdly large or small. */
    double z;
    do
        z = gsl_ran_gaussian_ziggurat(rng, 1.0);
    while (fabs(z) > 2);
    return sp->radius * (1 + sp->poly_width * z);
}

static double scaled_mass(const gs_species_def *sp, double radius)
{
    double ratio = radius / sp->radius;
    switch (sp->poly_mass) {
    case GS_MASS_AREA:
        return sp->mass * ratio * ratio;
    case GS_MASS_VOLUME:
        return sp->mass * ratio * ratio * ratio;
    default:
        return sp->mass;
    }
}

/* Species, radius and mass for nc c's followed by np p's. */
static void assign_particles(gs_sim *sim, size_t nc, size_t np)
{
    for (size_t i = 0; i < nc + np; i++) {
        int s = i < nc ? GS_SPECIES_C : GS_SPECIES_P;
        const gs_species_def *sp = &sim->def.species[s];
        sim->species[i] = (uint8_t)s;
        sim->p[i].radius = draw_radius(sim->rng, sp);
        sim->mass[i] = scaled_mass(sp, sim->p[i].radius);
    }
}

/* Whether the caller asked the start to stop (gs_sim_create_stoppable). */
static int stop_asked(const volatile sig_atomic_t *stop)
{
    return stop && *stop;
}

static gs_status interrupted(void)
{
    return gs_error(GS_ERR_INTERRUPTED,
                    "interrupted while the initial condition was being built (before t = 0)");
}

/* Fisher-Yates; 0 when `stop` cut it short. The flag is read every 2^20 swaps, a few
   milliseconds, so that the lattice of a large tray stops as soon as the run is asked to. */
static int shuffle(gsl_rng *rng, size_t *a, size_t n, const volatile sig_atomic_t *stop)
{
    for (size_t i = n; i > 1; i--) {
        if ((i & 0xfffff) == 0 && stop_asked(stop))
            return 0;
        size_t j = gsl_rng_uniform_int(rng, i);
        size_t t = a[i - 1];
        a[i - 1] = a[j];
        a[j] = t;
    }
    return 1;
}

typedef enum lattice_result {
    LATTICE_PLACED,
    LATTICE_NO_FIT,    /* fewer sites than disks */
    LATTICE_TOO_LARGE, /* more sites than gs_sim_placement_site_limit */
    LATTICE_NOMEM,
    LATTICE_STOPPED,
} lattice_result;

/* Square lattice of at least n sites in lx x ly with spacing >= spacing_min, sites shuffled;
   fills x, y. The sites are counted in floating point first: a huge tray or a vanishing spacing
   would overflow a size_t, and a lattice beyond the limit is refused rather than allocated. */
static lattice_result place_on_lattice(gsl_rng *rng, double lx, double ly, size_t n,
                                       double spacing_min, const volatile sig_atomic_t *stop,
                                       double *x, double *y)
{
    if (n == 0)
        return LATTICE_PLACED;
    double fc = floor(lx / spacing_min), fr = floor(ly / spacing_min);
    if (!(fc * fr >= (double)n))
        return LATTICE_NO_FIT;
    if (fc * fr > gs_sim_placement_site_limit(n))
        return LATTICE_TOO_LARGE;
    size_t cols = (size_t)fc, rows = (size_t)fr;
    if (cols * rows < n)
        return LATTICE_NO_FIT;
    double ax = lx / (double)cols, ay = ly / (double)rows;
    size_t sites = cols * rows;
    size_t *order = malloc(sizeof *order * sites);
    if (!order)
        return LATTICE_NOMEM;
    for (size_t k = 0; k < sites; k++)
        order[k] = k;
    if (!shuffle(rng, order, sites, stop)) {
        free(order);
        return LATTICE_STOPPED;
    }
    for (size_t i = 0; i < n; i++) {
        size_t k = order[i];
        x[i] = ((double)(k % cols) + 0.5) * ax;
        y[i] = ((double)(k / cols) + 0.5) * ay;
    }
    free(order);
    return LATTICE_PLACED;
}

/* The refusal of a lattice that was not placed (`what` names the start). */
static gs_status lattice_refusal(lattice_result r, const gs_sim *sim, size_t n, const char *what)
{
    switch (r) {
    case LATTICE_STOPPED:
        return interrupted();
    case LATTICE_NOMEM:
        return gs_error(GS_ERR_NOMEM, "%s: cannot allocate the lattice", what);
    case LATTICE_TOO_LARGE:
        return gs_error(GS_ERR_INVALID,
                        "%s: the lattice of %zu disks in [system] lx x ly = %.4g x %.4g m would "
                        "need more than the %.4g sites that fit in memory; use a smaller tray or "
                        "larger disks",
                        what, n, sim->def.lx, sim->def.ly, gs_sim_placement_site_limit(n));
    default:
        return gs_error(GS_ERR_INVALID,
                        "%s: %zu disks do not fit on a square lattice in the tray (compacity "
                        "%.4g); use [init] method = paper",
                        what, n, gs_sim_def_compacity(&sim->def));
    }
}

/* A uniform grid over the reduced box whose cells are at least `reach` wide, so that any two
   disks closer than `reach` lie in the same or adjacent cells; members of a cell are stored in
   index order, which keeps every scan over the grid in one fixed order. */
typedef struct disk_grid {
    int nx, ny;
    double cw, ch;
    size_t *start; /* nx * ny + 1 offsets into item */
    size_t *item;
    size_t cap_cells, cap_items;
} disk_grid;

static void grid_free(disk_grid *g)
{
    free(g->start);
    free(g->item);
}

static int grid_cell(double v, double width, int count)
{
    int c = (int)(v / width);
    return c < 0 ? 0 : c >= count ? count - 1 : c;
}

static size_t grid_index(const disk_grid *g, double x, double y)
{
    return (size_t)grid_cell(x, g->cw, g->nx) + (size_t)g->nx * (size_t)grid_cell(y, g->ch, g->ny);
}

/* Fills the grid with the n disks; 0 when out of memory. */
static int grid_build(disk_grid *g, size_t n, const double *x, const double *y, double w, double h,
                      double reach)
{
    /* Cells no smaller than reach, and no more than about 4 per disk, so that a sparse
       system in a large box does not pay for empty cells. */
    double cell = fmax(reach, sqrt(w * h / (4.0 * (double)n + 16)));
    g->nx = (int)fmax(1, fmin(floor(w / cell), 1 << 15));
    g->ny = (int)fmax(1, fmin(floor(h / cell), 1 << 15));
    g->cw = w / g->nx;
    g->ch = h / g->ny;
    size_t cells = (size_t)g->nx * (size_t)g->ny;
    if (cells + 1 > g->cap_cells) {
        free(g->start);
        g->start = malloc(sizeof(size_t) * (cells + 1));
        g->cap_cells = g->start ? cells + 1 : 0;
    }
    if (n > g->cap_items) {
        free(g->item);
        g->item = malloc(sizeof(size_t) * n);
        g->cap_items = g->item ? n : 0;
    }
    if (!g->start || !g->item)
        return 0;
    memset(g->start, 0, sizeof(size_t) * (cells + 1));
    for (size_t i = 0; i < n; i++)
        g->start[grid_index(g, x[i], y[i]) + 1]++;
    for (size_t c = 0; c < cells; c++)
        g->start[c + 1] += g->start[c];
    /* Filling in index order with a moving cursor per cell; the cursors end where the next
       cell starts, so one pass back restores the offsets. */
    for (size_t i = 0; i < n; i++)
        g->item[g->start[grid_index(g, x[i], y[i])]++] = i;
    for (size_t c = cells; c > 0; c--)
        g->start[c] = g->start[c - 1];
    g->start[0] = 0;
    return 1;
}

/* What a walk over the grid's pairs reads and gathers. */
typedef struct pair_walk {
    double *x, *y;
    const double *r;
    int overlaps; ///< push_pair found an overlapping pair
    double room;  ///< pair_room's smallest distance / contact distance
} pair_walk;

/* Calls visit(w, i, j) for every j > i in the cells around i's, in the grid's order. */
static void visit_later_pairs(const disk_grid *g, pair_walk *w, size_t i,
                              void (*visit)(pair_walk *, size_t, size_t))
{
    int cx = grid_cell(w->x[i], g->cw, g->nx), cy = grid_cell(w->y[i], g->ch, g->ny);
    for (int gy = cy > 0 ? cy - 1 : 0; gy <= cy + 1 && gy < g->ny; gy++)
        for (int gx = cx > 0 ? cx - 1 : 0; gx <= cx + 1 && gx < g->nx; gx++) {
            size_t c = (size_t)gx + (size_t)g->nx * (size_t)gy;
            for (size_t k = g->start[c]; k < g->start[c + 1]; k++)
                if (g->item[k] > i)
                    visit(w, i, g->item[k]);
        }
}

static void push_pair(pair_walk *w, size_t i, size_t j)
{
    double *x = w->x, *y = w->y;
    double dx = x[i] - x[j], dy = y[i] - y[j];
    double sigma = w->r[i] + w->r[j];
    double d2 = dx * dx + dy * dy;
    if (d2 >= sigma * sigma)
        return;
    w->overlaps = 1;
    double d = sqrt(d2);
    if (d == 0) {
        dx = 1e-9 * sigma;
        dy = 0;
        d = dx;
    }
    double push = (0.5 * (sigma - d) + 1e-9 * sigma) / d;
    x[i] += dx * push;
    y[i] += dy * push;
    x[j] -= dx * push;
    y[j] -= dy * push;
}

static void pair_room(pair_walk *w, size_t i, size_t j)
{
    double dx = w->x[i] - w->x[j], dy = w->y[i] - w->y[j];
    w->room = fmin(w->room, sqrt(dx * dx + dy * dy) / (w->r[i] + w->r[j]));
}

/* Pushes overlapping pairs apart (each by half the overlap, a little more so that contacts
   open) and disks back inside the box, until no overlap remains; 0 if that fails. Pairs are
   taken from a grid built at the start of each sweep: a disk that a push moves across a cell
   edge is seen from its new cell in the next sweep, and a sweep that finds no overlap moves
   nothing, so its grid is exact and its verdict is the true one. -1 when `stop` was read set. */
static int push_apart(size_t n, double *x, double *y, const double *r, double w, double h,
                      disk_grid *g, const volatile sig_atomic_t *stop)
{
    double rmax = 0;
    for (size_t i = 0; i < n; i++)
        rmax = fmax(rmax, r[i]);
    for (int sweep = 0; sweep < 20000; sweep++) {
        if (stop_asked(stop))
            return -1;
        for (size_t i = 0; i < n; i++) {
            x[i] = fmin(fmax(x[i], r[i] * (1 + 1e-12)), w - r[i] * (1 + 1e-12));
            y[i] = fmin(fmax(y[i], r[i] * (1 + 1e-12)), h - r[i] * (1 + 1e-12));
        }
        if (!grid_build(g, n, x, y, w, h, 2.02 * rmax))
            return 0;
        pair_walk walk = {x, y, r, 0, INFINITY};
        for (size_t i = 0; i < n; i++)
            visit_later_pairs(g, &walk, i, push_pair);
        if (!walk.overlaps) {
            int inside = 1;
            for (size_t i = 0; i < n && inside; i++)
                inside = x[i] >= r[i] && x[i] <= w - r[i] && y[i] >= r[i] && y[i] <= h - r[i];
            if (inside)
                return 1;
        }
    }
    return 0;
}

/* The largest factor by which every radius can grow without an overlap (walls included),
   where that is below 1.25, and otherwise 1.25 or more: disks in cells that are not adjacent
   are over 2.5 largest radii apart, so only the pairs of adjacent cells can set a smaller
   factor. A minimum does not depend on the order of the pairs. Negative when out of
   memory. */
static double growth_room(size_t n, const double *x, const double *y, const double *r, double w,
                          double h, disk_grid *g)
{
    double rmax = 0;
    for (size_t i = 0; i < n; i++)
        rmax = fmax(rmax, r[i]);
    if (!grid_build(g, n, x, y, w, h, 2.5 * rmax))
        return -1;
    double room = fmin(g->cw, g->ch) / (2 * rmax);
    pair_walk walk = {(double *)x, (double *)y, r, 0, room};
    for (size_t i = 0; i < n; i++) {
        walk.room = fmin(walk.room, fmin(fmin(x[i], w - x[i]), fmin(y[i], h - y[i])) / r[i]);
        visit_later_pairs(g, &walk, i, pair_room);
    }
    return walk.room;
}

/* Runs until `goal` pair collisions have happened. Each step is sized from the collision rate
   so far to land near the goal: a fixed step of ten epochs would overshoot it 10 to 40 times
   in the compression rounds, and that overshoot would be most of the paper start's cost. The steps
   depend only on the simulation's own counts, so the stopping times, like the trajectory, are the
   same on every run. */
static gs_status run_collisions(gs_sim *sub, double goal)
{
    double t = 0, step = sub->epoch_length / 4;
    for (;;) {
        double done = (double)sub->stats.pair_collisions;
        if (done >= goal)
            return GS_OK;
        if (done > 0)
            step = 1.05 * (goal - done) * t / done;
        else if (t > 0)
            step *= 2;
        /* a floor, so that the last few collisions do not take many tiny steps */
        step = fmin(fmax(step, sub->epoch_length / 64), 10 * sub->epoch_length);
        t += step;
        gs_status s = gs_sim_advance(sub, t);
        if (s == GS_ERR_INTERRUPTED)
            return interrupted();
        if (s)
            return s;
    }
}

/* Compression and equilibration of the reduced system as elastic hard disks of one mass (no
   damping, noise, tray or tc model: only the geometry of the packing matters). Compressing
   the box by 1/s at fixed radii is the same as growing the radii by s in the fixed box, which
   is how it is done: between short elastic runs that spread the free space around, every
   radius grows by half of what the tightest contact allows, until the true radii are reached.
   Then the system runs `init.equilibrate` collisions per particle at full size. */
static gs_status compress_and_equilibrate(const gs_sim *full, size_t n, double *x, double *y,
                                          const double *r, const uint8_t *species, double scale,
                                          uint64_t seed)
{
    gs_sim_def d = full->def;
    d.lx /= 5;
    d.ly /= 5;
    for (int s = 0; s < GS_SPECIES_COUNT; s++) {
        d.species[s].mass = 1.0;
        d.species[s].gamma = d.species[s].sigma_x = d.species[s].sigma_y = 0;
        d.species[s].driven = 0;
    }
    d.r_cc = d.r_cp = d.r_pp = d.r_cw = d.r_pw = 1;
    d.tray_amplitude = d.end_wall_amplitude = 0;
    d.tc = 0;
    d.stall_collisions = 1e12; /* elastic: nothing can collapse, however dense */
    gs_frame state = {0};
    gs_status s = gs_frame_resize(&state, n);
    if (s)
        return s;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    if (!rng) {
        gs_frame_free(&state);
        return gs_error(GS_ERR_NOMEM, "cannot allocate a generator");
    }
    gsl_rng_set(rng, (unsigned long)(seed ^ 0x9e3779b97f4a7c15ull));
    for (size_t i = 0; i < n; i++) {
        state.x[i] = x[i];
        state.y[i] = y[i];
        state.vx[i] = gsl_ran_gaussian_ziggurat(rng, 1.0);
        state.vy[i] = gsl_ran_gaussian_ziggurat(rng, 1.0);
        state.mass[i] = 1.0;
        state.species[i] = species[i];
    }
    gsl_rng_free(rng);
    state.snap.lx = d.lx;
    state.snap.ly = d.ly;
    double lambda = scale;
    disk_grid grid = {0};
    /* A round whose overlaps cannot be pushed apart has met a jam: disks caged in a
       configuration that cannot reach the target density, common in small reduced systems
       (the ninth tray's is 12 disks in a box 4 by 2 c diameters). Longer runs at that
       density free too few of them, even 25 times longer; so the radii shrink by a factor
       1.3, which opens every contact, and the compression goes on from there with runs twice
       as long, at most four times before the start is refused. With this, seeds 1 to 200 of
       the ninth tray all start. */
    int jams = 0;
    double patience = 1;
    double *saved = malloc(sizeof(double) * 2 * n);
    if (!saved)
        s = gs_error(GS_ERR_NOMEM, "cannot allocate the reduced system");
    for (int round = 0; !s; round++) {
        if (stop_asked(full->stop)) {
            s = interrupted();
            break;
        }
        if (round > 5000) {
            s = gs_error(GS_ERR_INVALID,
                         "[init] method = paper: compacity %.4g is too high to compress the "
                         "reduced system; use [init] method = lattice",
                         gs_sim_def_compacity(&full->def));
            break;
        }
        for (size_t i = 0; i < n; i++)
            state.radius[i] = r[i] * lambda;
        gs_sim *sub = NULL;
        s = gs_sim_create_from(&d, seed + (uint64_t)round, &state.snap, &sub);
        if (!s)
            gs_sim_set_stop_flag(sub, full->stop);
        double goal =
            lambda >= 1 ? (double)full->def.init_equilibrate * (double)n / 2 : 2.0 * n * patience;
        if (!s)
            s = run_collisions(sub, goal);
        gs_snapshot snap;
        if (!s)
            s = gs_sim_snapshot(sub, &snap);
        if (!s) {
            memcpy(state.x, snap.x, sizeof(double) * n);
            memcpy(state.y, snap.y, sizeof(double) * n);
            memcpy(state.vx, snap.vx, sizeof(double) * n);
            memcpy(state.vy, snap.vy, sizeof(double) * n);
        }
        gs_sim_free(sub);
        if (s || lambda >= 1)
            break;
        double room = growth_room(n, state.x, state.y, state.radius, d.lx, d.ly, &grid);
        if (room < 0) {
            s = gs_error(GS_ERR_NOMEM, "cannot allocate the compression grid");
            break;
        }
        /* Dense packings always have some pair nearly touching, so the room alone would
           grow by crumbs; a minimum step of 0.3% is taken instead and the few small
           overlaps it makes are pushed apart before the next elastic run. */
        double next = fmin(1.0, lambda * fmax(1 + 0.5 * (room - 1), 1.003));
        if (next > 1 - 1e-12)
            next = 1;
        if (next > lambda * room) {
            memcpy(saved, state.x, sizeof(double) * n);
            memcpy(saved + n, state.y, sizeof(double) * n);
            for (size_t i = 0; i < n; i++)
                state.radius[i] = r[i] * next;
            int pushed =
                push_apart(n, state.x, state.y, state.radius, d.lx, d.ly, &grid, full->stop);
            if (pushed < 0) {
                s = interrupted();
                break;
            }
            if (!pushed) {
                if (++jams > 4) {
                    s = gs_error(GS_ERR_INVALID,
                                 "[init] method = paper: compacity %.4g is too high to compress "
                                 "the reduced system; use [init] method = lattice",
                                 gs_sim_def_compacity(&full->def));
                    break;
                }
                memcpy(state.x, saved, sizeof(double) * n);
                memcpy(state.y, saved + n, sizeof(double) * n);
                patience *= 2;
                lambda /= 1.3;
                continue;
            }
        }
        lambda = next;
    }
    free(saved);
    if (!s) {
        memcpy(x, state.x, sizeof(double) * n);
        memcpy(y, state.y, sizeof(double) * n);
    }
    grid_free(&grid);
    gs_frame_free(&state);
    return s;
}

static gs_status paper_positions(gs_sim *sim, uint64_t seed)
{
    const gs_sim_def *d = &sim->def;
    size_t nc = (size_t)(d->n_c + 24) / 25, np = (size_t)(d->n_p + 24) / 25, n = nc + np;
    double w = d->lx / 5, h = d->ly / 5;
    if (2 * sim->radius_max >= fmin(w, h) || (d->n_c > 0 && d->n_c < 25) ||
        (d->n_p > 0 && d->n_p < 25))
        return gs_error(GS_ERR_INVALID,
                        "[init] method = paper needs at least 25 particles of each species "
                        "present and a tray five disks wide (here n_c = %ld, n_p = %ld): use "
                        "[init] method = random",
                        d->n_c, d->n_p);
    double *x = malloc(sizeof(double) * n), *y = malloc(sizeof(double) * n);
    double *r = malloc(sizeof(double) * n);
    uint8_t *sp = malloc(n);
    gs_status s = GS_OK;
    if (!x || !y || !r || !sp) {
        s = gs_error(GS_ERR_NOMEM, "cannot allocate the reduced system");
        goto done;
    }
    for (size_t i = 0; i < n; i++) {
        int k = i < nc ? GS_SPECIES_C : GS_SPECIES_P;
        sp[i] = (uint8_t)k;
        r[i] = draw_radius(sim->rng, &d->species[k]);
    }
    double rmax = 0;
    for (size_t i = 0; i < n; i++)
        rmax = fmax(rmax, r[i]);
    /* A lattice of disks shrunk until it fits the reduced box; then compression. The shrinking
       ends: the sites grow until they hold the disks or pass the limit. */
    double scale = 1;
    lattice_result placed;
    while ((placed = place_on_lattice(sim->rng, w, h, n, 2.02 * rmax * scale, sim->stop, x, y)) ==
           LATTICE_NO_FIT)
        scale /= 1.05;
    if (placed != LATTICE_PLACED) {
        s = lattice_refusal(placed, sim, n, "[init] method = paper (the reduced system)");
        goto done;
    }
    s = compress_and_equilibrate(sim, n, x, y, r, sp, scale, seed);
    if (s)
        goto done;
    /* Tile 5 x 5, each replica mirrored at random, then drop the surplus when N is not a
       multiple of 25 (at random, so that no tile is favoured). */
    size_t total = 25 * n;
    size_t *keep_c = malloc(sizeof(size_t) * 25 * nc + 1),
           *keep_p = malloc(sizeof(size_t) * 25 * np + 1);
    double *tx = malloc(sizeof(double) * total), *ty = malloc(sizeof(double) * total);
    uint8_t *kept = calloc(total, 1);
    if (!keep_c || !keep_p || !tx || !ty || !kept) {
        free(keep_c);
        free(keep_p);
        free(tx);
        free(ty);
        free(kept);
        s = gs_error(GS_ERR_NOMEM, "cannot allocate the tiled system");
        goto done;
    }
    size_t ic = 0, ip = 0;
    for (int b = 0; b < 5; b++)
        for (int a = 0; a < 5; a++) {
            int mx = (int)gsl_rng_uniform_int(sim->rng, 2),
                my = (int)gsl_rng_uniform_int(sim->rng, 2);
            for (size_t i = 0; i < n; i++) {
                size_t k = (size_t)(b * 5 + a) * n + i;
                tx[k] = a * w + (mx ? w - x[i] : x[i]);
                ty[k] = b * h + (my ? h - y[i] : y[i]);
                if (i < nc)
                    keep_c[ic++] = k;
                else
                    keep_p[ip++] = k;
            }
        }
    if (!shuffle(sim->rng, keep_c, ic, sim->stop) || !shuffle(sim->rng, keep_p, ip, sim->stop)) {
        free(keep_c);
        free(keep_p);
        free(tx);
        free(ty);
        free(kept);
        s = interrupted();
        goto done;
    }
    /* Keep the first n_c (n_p) of each shuffled list, written out in tile order so that the
       layout is tidy: marking the kept tiled indices and reading them back in order sorts
       them in linear time (an insertion sort is quadratic in the 85,000 p's of 100,000). */
    for (size_t u = 0; u < (size_t)d->n_c; u++)
        kept[keep_c[u]] = 1;
    for (size_t u = 0; u < (size_t)d->n_p; u++)
        kept[keep_p[u]] = 1;
    size_t out = 0;
    for (int l = 0; l < 2; l++)
        for (size_t k = 0; k < total; k++) {
            size_t i = k % n;
            if (!kept[k] || (i < nc) != (l == 0))
                continue;
            sim->p[out].x = tx[k];
            sim->p[out].y = ty[k];
            sim->species[out] = sp[i];
            sim->p[out].radius = r[i];
            sim->mass[out] = scaled_mass(&d->species[sp[i]], r[i]);
            out++;
        }
    free(kept);
    free(keep_c);
    free(keep_p);
    free(tx);
    free(ty);
done:
    free(x);
    free(y);
    free(r);
    free(sp);
    return s;
}

static gs_status lattice_positions(gs_sim *sim)
{
    size_t n = sim->n;
    size_t *order = malloc(sizeof *order * (n ? n : 1));
    if (!order)
        return gs_error(GS_ERR_NOMEM, "cannot allocate the lattice");
    for (size_t i = 0; i < n; i++)
        order[i] = i;
    lattice_result placed = LATTICE_STOPPED;
    double *x = NULL, *y = NULL;
    if (shuffle(sim->rng, order, n, sim->stop)) {
        x = malloc(sizeof(double) * (n ? n : 1));
        y = malloc(sizeof(double) * (n ? n : 1));
        placed = !x || !y ? LATTICE_NOMEM
                          : place_on_lattice(sim->rng, sim->def.lx, sim->def.ly, n,
                                             2 * sim->radius_max * 1.0001, sim->stop, x, y);
    }
    if (placed == LATTICE_PLACED)
        for (size_t k = 0; k < n; k++) {
            sim->p[order[k]].x = x[k];
            sim->p[order[k]].y = y[k];
        }
    free(x);
    free(y);
    free(order);
    if (placed != LATTICE_PLACED)
        return lattice_refusal(placed, sim, n, "[init] method = lattice");
    return GS_OK;
}

/* Random sequential placement with a cell grid; big disks first, since they are hardest to
   fit. Fails cleanly above the jamming limit of such placement (about 0.55). */
static gs_status random_positions(gs_sim *sim)
{
    size_t n = sim->n;
    double cell = 2 * sim->radius_max;
    double fx = fmax(1, floor(sim->def.lx / cell)), fy = fmax(1, floor(sim->def.ly / cell));
    /* counted in floating point first: the cells of a huge tray overflow an int */
    if (fx * fy > gs_sim_placement_site_limit(n))
        return gs_error(GS_ERR_INVALID,
                        "[init] method = random: the placement grid of [system] lx x ly = %.4g x "
                        "%.4g m would need more than the %.4g cells that fit in memory; use a "
                        "smaller tray or larger disks",
                        sim->def.lx, sim->def.ly, gs_sim_placement_site_limit(n));
    int ncx = (int)fx, ncy = (int)fy;
    double cw = sim->def.lx / ncx, ch = sim->def.ly / ncy;
    int32_t *head = malloc(sizeof(int32_t) * (size_t)ncx * (size_t)ncy);
    int32_t *next = malloc(sizeof(int32_t) * (n ? n : 1));
    if (!head || !next) {
        free(head);
        free(next);
        return gs_error(GS_ERR_NOMEM, "cannot allocate the placement grid");
    }
    for (size_t c = 0; c < (size_t)ncx * (size_t)ncy; c++)
        head[c] = -1;
    gs_status s = GS_OK;
    for (size_t i = 0; i < n && !s; i++) {
        if (stop_asked(sim->stop)) {
            s = interrupted();
            break;
        }
        double ri = sim->p[i].radius;
        int placed = 0;
        for (int attempt = 0; attempt < 100000 && !placed; attempt++) {
            double xi = ri + gsl_rng_uniform(sim->rng) * (sim->def.lx - 2 * ri);
            double yi = ri + gsl_rng_uniform(sim->rng) * (sim->def.ly - 2 * ri);
            int cx = (int)(xi / cw), cy = (int)(yi / ch);
            cx = cx >= ncx ? ncx - 1 : cx;
            cy = cy >= ncy ? ncy - 1 : cy;
            int clear = 1;
            for (int gy = cy - 1; gy <= cy + 1 && clear; gy++)
                for (int gx = cx - 1; gx <= cx + 1 && clear; gx++) {
                    if (gx < 0 || gy < 0 || gx >= ncx || gy >= ncy)
                        continue;
                    for (int32_t j = head[gx + ncx * gy]; j >= 0 && clear; j = next[j]) {
                        double dx = xi - sim->p[j].x, dy = yi - sim->p[j].y;
                        double sigma = ri + sim->p[j].radius;
                        clear = dx * dx + dy * dy > sigma * sigma * (1 + 1e-12);
                    }
                }
            if (clear) {
                sim->p[i].x = xi;
                sim->p[i].y = yi;
                next[i] = head[cx + ncx * cy];
                head[cx + ncx * cy] = (int32_t)i;
                placed = 1;
            }
        }
        if (!placed)
            s = gs_error(GS_ERR_INVALID,
                         "[init] method = random cannot place disk %zu of %zu (compacity %.4g "
                         "is too high for random placement); use [init] method = paper",
                         i + 1, n, gs_sim_def_compacity(&sim->def));
    }
    free(head);
    free(next);
    return s;
}

static void draw_velocities(gs_sim *sim)
{
    for (size_t i = 0; i < sim->n; i++) {
        const gs_species_def *sp = &sim->def.species[sim->species[i]];
        double sx, sy;
        if (sim->def.velocity_rms >= 0) {
            sx = sy = sim->def.velocity_rms;
        } else {
            /* sqrt of the share is 1 or 1/sqrt(2): the component reading keeps its bits */
            double root = sqrt(gs_sim_def_noise_share(&sim->def));
            sx = sp->gamma > 0 ? root * sp->sigma_x / sqrt(sp->mass * sp->gamma) : 0;
            sy = sp->gamma > 0 ? root * sp->sigma_y / sqrt(sp->mass * sp->gamma) : 0;
        }
        sim->p[i].vx = sx > 0 ? sx * gsl_ran_gaussian_ziggurat(sim->rng, 1.0) : 0;
        sim->p[i].vy = sy > 0 ? sy * gsl_ran_gaussian_ziggurat(sim->rng, 1.0) : 0;
    }
}

gs_status gs_init_positions(gs_sim *sim, uint64_t seed)
{
    const gs_sim_def *d = &sim->def;
    assign_particles(sim, (size_t)d->n_c, (size_t)d->n_p);
    sim->radius_max = 0;
    sim->radius_min = INFINITY;
    for (size_t i = 0; i < sim->n; i++) {
        sim->radius_max = fmax(sim->radius_max, sim->p[i].radius);
        sim->radius_min = fmin(sim->radius_min, sim->p[i].radius);
    }
    gs_status s;
    switch (d->init_method) {
    case GS_INIT_PAPER:
        s = paper_positions(sim, seed);
        break;
    case GS_INIT_LATTICE:
        s = lattice_positions(sim);
        break;
    case GS_INIT_RANDOM:
        s = random_positions(sim);
        break;
    default:
        s = gs_error(GS_ERR_INVALID, "[init] method = file: the caller reads the file");
    }
    if (!s)
        draw_velocities(sim);
    return s;
}
