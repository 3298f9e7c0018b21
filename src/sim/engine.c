/* The event loop. Time is cut into epochs of one sweep interval (t_minupdate/2): within an
   epoch, events are processed from the calendar; at its end every particle is brought to the
   common time, the paper's update sweep is applied, the neighbour list is checked, and all
   events are predicted afresh. All particle times are local to the epoch, so a run of 1000 s
   keeps the precision of a run of 1 s; the epoch start is epoch_index * epoch_length. */
#include <gsl/gsl_randist.h>
#include <math.h>
#include <sched.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sim/engine.h"

static void *alloc_array(size_t n, size_t size, int *failed)
{
    void *p = calloc(n ? n : 1, size);
    if (!p)
        *failed = 1;
    return p;
}

/* Below this many particles an epoch's end is over before a second thread would wake. */
#define THREADED_MIN_PARTICLES 1024

long gs_sim_cores_available(void)
{
    /* the affinity mask, not the machine: taskset, cgroups and Slurm allocations narrow it */
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0)
        return CPU_COUNT(&set);
    long online = sysconf(_SC_NPROCESSORS_ONLN);
    return online > 0 ? online : 1;
}

static gs_status start_workers(gs_sim *sim)
{
    long members = sim->def.threads > 0 ? sim->def.threads : gs_sim_cores_available();
    if (members > GS_SWEEP_BLOCKS)
        members = GS_SWEEP_BLOCKS;
    if (members <= 1 || sim->n < THREADED_MIN_PARTICLES)
        return GS_OK;
    return gs_workers_create((int)members, &sim->workers);
}

gs_status gs_engine_alloc(gs_sim *sim, const gs_sim_def *def, size_t n)
{
    sim->def = *def;
    sim->n = n;
    int failed = 0;
    sim->p = aligned_alloc(64, sizeof(gs_particle) * (n ? n : 1));
    if (sim->p)
        memset(sim->p, 0, sizeof(gs_particle) * (n ? n : 1));
    else
        failed = 1;
    double **doubles[] = {&sim->t_update, &sim->t_collide, &sim->drive_last, &sim->drive_path,
                          &sim->mass};
    for (size_t k = 0; k < sizeof doubles / sizeof doubles[0]; k++)
        *doubles[k] = alloc_array(n, sizeof(double), &failed);
    sim->shift_x = alloc_array(n, sizeof(double), &failed);
    sim->shift_y = alloc_array(n, sizeof(double), &failed);
    sim->shift_wanted = alloc_array(n, 1, &failed);
    sim->shift_clear = alloc_array(n, 1, &failed);
    sim->species = alloc_array(n, 1, &failed);
    sim->counter = alloc_array(n, sizeof(uint32_t), &failed);
    sim->id = alloc_array(n, sizeof(uint32_t), &failed);
    for (size_t i = 0; !failed && i < n; i++)
        sim->id[i] = (uint32_t)i;
    sim->events = alloc_array(n, sizeof(gs_event), &failed);
    if (failed)
        return gs_error(GS_ERR_NOMEM, "cannot allocate %zu particles", n);
    sim->rng = gsl_rng_alloc(gsl_rng_mt19937);
    if (!sim->rng)
        return gs_error(GS_ERR_NOMEM, "cannot allocate the random number generator");
    sim->events_ctx.rng = sim->rng;
    gs_langevin_ctx_reset(&sim->events_ctx);
    for (int b = 0; b < GS_SWEEP_BLOCKS; b++) {
        sim->block_ctx[b].rng = gs_sweep_rng_alloc(GS_SWEEP_RNG);
        if (!sim->block_ctx[b].rng)
            return gs_error(GS_ERR_NOMEM, "cannot allocate the random number generators");
        gs_langevin_ctx_reset(&sim->block_ctx[b]);
    }
    gs_status s = start_workers(sim);
    return s ? s : gs_calendar_init(&sim->cal, n);
}

double gs_engine_phase(const gs_sim *sim, double local_time)
{
    return sim->phase0 + sim->omega * local_time;
}

/* w * epoch start, reduced exactly enough: the number of periods is formed in long double
   and only its fraction is kept, so the phase stays accurate after millions of periods. */
static void set_epoch_phase(gs_sim *sim)
{
    long double cycles =
        (long double)sim->epoch_index * (long double)sim->epoch_length * sim->def.tray_frequency;
    long double frac = cycles - floorl(cycles);
    sim->phase0 = (double)(2.0L * (long double)M_PI * frac);
    sim->epoch_sin = sin(sim->phase0);
    sim->epoch_cos = cos(sim->phase0);
}

static double speed_rms(const gs_sim *sim)
{
    double sum = 0;
    for (size_t i = 0; i < sim->n; i++)
        sum += sim->p[i].vx * sim->p[i].vx + sim->p[i].vy * sim->p[i].vy;
    return sim->n ? sqrt(sum / (double)sim->n) : 0;
}

static void bring_all_to(gs_sim *sim, double now)
{
    for (size_t i = 0; i < sim->n; i++) {
        sim->p[i].x += sim->p[i].vx * (now - sim->p[i].t);
        sim->p[i].y += sim->p[i].vy * (now - sim->p[i].t);
        sim->p[i].t = now;
    }
}

void gs_engine_copy_references(gs_sim *sim)
{
    for (size_t i = 0; i < sim->n; i++) {
        sim->p[i].bx = sim->nb.ref[i].x;
        sim->p[i].by = sim->nb.ref[i].y;
    }
}

static gs_status rebuild_and_predict(gs_sim *sim, double now)
{
    bring_all_to(sim, now);
    gs_status s = gs_frame_resize(&sim->view, sim->n);
    for (size_t i = 0; !s && i < sim->n; i++) {
        sim->view.x[i] = sim->p[i].x;
        sim->view.y[i] = sim->p[i].y;
    }
    if (!s)
        s = gs_neighbors_build_at(&sim->nb, sim, sim->view.x, sim->view.y);
    if (s)
        return s;
    gs_engine_copy_references(sim);
    sim->stats.list_rebuilds++;
    return gs_predict_all(sim, now);
}

/* Constants, neighbour-list storage and epoch length; touches no particle state. */
gs_status gs_engine_prepare(gs_sim *sim)
{
    gs_langevin_consts(sim);
    sim->radius_max = 0;
    sim->radius_min = INFINITY;
    for (size_t i = 0; i < sim->n; i++) {
        sim->radius_max = fmax(sim->radius_max, sim->p[i].radius);
        sim->radius_min = fmin(sim->radius_min, sim->p[i].radius);
    }
    for (int a = 0; a < GS_SPECIES_COUNT; a++)
        for (int b = 0; b < GS_SPECIES_COUNT; b++) {
            int mixed = a != b, pp = a == GS_SPECIES_P && b == GS_SPECIES_P;
            sim->restitution[a][b] = mixed ? sim->def.r_cp : (pp ? sim->def.r_pp : sim->def.r_cc);
        }
    gs_status s = gs_neighbors_init(&sim->nb, sim);
    if (s)
        return s;
    if (sim->needs_update) {
        sim->epoch_length = gs_sim_def_sweep_interval(&sim->def);
    } else {
        /* Pure hard disks: nothing happens at a sweep but re-prediction; an epoch of a few
           list lifetimes keeps that rare while events stay near in time. */
        double v = speed_rms(sim);
        sim->epoch_length = v > 0 ? 10 * sim->nb.half_skin / v : 1.0;
    }
    gs_langevin_forget(sim);
    return GS_OK;
}

/* Prepares a freshly placed system: as gs_engine_prepare, then the events of t = 0. */
gs_status gs_engine_start(gs_sim *sim)
{
    gs_status s = gs_engine_prepare(sim);
    if (s)
        return s;
    set_epoch_phase(sim); /* the drive below is taken at the phase of t = 0 */
    for (size_t i = 0; i < sim->n; i++) {
        sim->t_collide[i] = -INFINITY;
        sim->drive_last[i] = sim->scheme->drive_vp ? gs_drive_velocity(sim, sim->species[i], 0) : 0;
        sim->drive_path[i] = gs_drive_path(sim, sim->species[i], 0);
    }
    /* the sweep's generators are seeded from the main one, so one seed fixes them all */
    for (int b = 0; b < GS_SWEEP_BLOCKS; b++)
        gsl_rng_set(sim->block_ctx[b].rng, gsl_rng_get(sim->rng));
    gs_langevin_start(sim);
    return rebuild_and_predict(sim, 0);
}

static double restitution_now(const gs_sim *sim, double r, uint32_t i, double now)
{
    return (sim->def.tc > 0 && now - sim->t_collide[i] < sim->def.tc) ? 1.0 : r;
}

static gs_status after_change(gs_sim *sim, uint32_t i, double now)
{
    gs_predict_particle(sim, i, now);
    return GS_OK;
}

static gs_status collide_pair(gs_sim *sim, uint32_t i, uint32_t j, double now)
{
    gs_predict_prefetch(sim, j); /* j's prediction comes last, its neighbours' lines first */
    gs_langevin_update(sim, i, now);
    gs_langevin_update(sim, j, now);
    double dx = sim->p[i].x - sim->p[j].x, dy = sim->p[i].y - sim->p[j].y;
    double dist = sqrt(dx * dx + dy * dy);
    double nx = dx / dist, ny = dy / dist;
    double dvx = sim->p[i].vx - sim->p[j].vx, dvy = sim->p[i].vy - sim->p[j].vy;
    double vn = dvx * nx + dvy * ny;
    /* Approaching by the very test the prediction uses (dr . dv < 0, same operands, same
       rounding): a pair the prediction saw approaching always gets its impulse here, and one
       that recedes here is never predicted again at this instant, so no event can repeat
       without a collision being counted. */
    if (dx * dvx + dy * dvy < 0) {
        double r = sim->restitution[sim->species[i]][sim->species[j]];
        if (sim->def.tc > 0 &&
            (now - sim->t_collide[i] < sim->def.tc || now - sim->t_collide[j] < sim->def.tc))
            r = 1.0;
        double mi = sim->mass[i], mj = sim->mass[j];
        double jn = (1 + r) * vn / (mi + mj); /* impulse per unit mass product */
        sim->p[i].vx -= jn * mj * nx;
        sim->p[i].vy -= jn * mj * ny;
        sim->p[j].vx += jn * mi * nx;
        sim->p[j].vy += jn * mi * ny;
        sim->stats.virial += -jn * mi * mj * dist;
        sim->t_collide[i] = sim->t_collide[j] = now;
        sim->counter[i]++;
        sim->counter[j]++;
        sim->stats.pair_collisions++;
        sim->stats.pair_by_species[sim->species[i] + sim->species[j]]++;
        sim->epoch_collisions++;
    }
    /* Re-predict both even when the velocity update made them recede: their flights changed. */
    gs_predict_particle(sim, i, now);
    gs_predict_particle(sim, j, now);
    return GS_OK;
}

static gs_status collide_wall(gs_sim *sim, uint32_t i, int kind, double now)
{
    gs_langevin_update(sim, i, now);
    double r = restitution_now(sim, sim->sc[sim->species[i]].restitution_wall, i, now);
    double *v =
        (kind == GS_EVENT_WALL_X0 || kind == GS_EVENT_WALL_X1) ? &sim->p[i].vx : &sim->p[i].vy;
    double u = 0;
    if (kind == GS_EVENT_WALL_X0 || kind == GS_EVENT_WALL_X1) {
        double w = sim->wall_speed * sin(gs_engine_phase(sim, now));
        u = kind == GS_EVENT_WALL_X0 ? fmax(w, 0) : fmin(w, 0);
    }
    int approaching = (kind == GS_EVENT_WALL_X0 || kind == GS_EVENT_WALL_Y0) ? *v < u : *v > u;
    if (approaching) {
        /* the normal velocity relative to the wall is reversed with the wall's restitution */
        *v = u - r * (*v - u);
        sim->t_collide[i] = now;
        sim->counter[i]++;
        sim->stats.wall_collisions++;
        sim->stats.wall_by_species[sim->species[i]]++;
        sim->epoch_collisions++;
    }
    return after_change(sim, i, now);
}

/* Asks for the lines that the events likely to follow this one read first (the event, the
   particle, its row): an event takes long enough to hide their latency, and fetched when their
   event begins each would stall it, the row before the neighbours it names. */
static void prefetch_following(const gs_sim *sim)
{
    uint32_t guess[2];
    uint32_t m = gs_calendar_next_guess(&sim->cal, guess);
    for (uint32_t k = 0; k < m; k++) {
        __builtin_prefetch(&sim->events[guess[k]]);
        __builtin_prefetch(&sim->p[guess[k]]);
        __builtin_prefetch(sim->nb.list + (size_t)guess[k] * sim->nb.cap);
    }
}

static gs_status process_next(gs_sim *sim, uint32_t i)
{
    gs_event ev = sim->events[i];
    double now = ev.time;
    sim->now = now;
    sim->stats.events++;
    if (ev.kind == GS_EVENT_RELIST) {
        double x = sim->p[i].x + sim->p[i].vx * (now - sim->p[i].t);
        double y = sim->p[i].y + sim->p[i].vy * (now - sim->p[i].t);
        gs_status s = gs_neighbors_relist(&sim->nb, sim, i, x, y);
        if (s)
            return s;
        sim->p[i].bx = x;
        sim->p[i].by = y;
        sim->stats.list_rebuilds++;
        gs_predict_particle(sim, i, now);
        return GS_OK;
    }
    if (ev.kind == GS_EVENT_PAIR) {
        if (sim->counter[ev.partner] != ev.partner_counter) {
            gs_predict_particle(sim, i, now); /* stale: the partner's flight changed */
            return GS_OK;
        }
        return collide_pair(sim, i, ev.partner, now);
    }
    return collide_wall(sim, i, ev.kind, now);
}

static int clear_of(double x, double y, double sigma, double ox, double oy)
{
    double ex = x - ox, ey = y - oy;
    return ex * ex + ey * ey > sigma * sigma;
}

/* Whether i's mean-path shift keeps it clear of the walls and of every neighbour, where the
   neighbour is now and where its own shift would take it: whichever shifts are kept, no pair
   is brought into contact, and no shift depends on another's fate, so blocks can decide on
   different cores. */
static int shift_is_clear(const gs_sim *sim, uint32_t i, double reach)
{
    double x = sim->p[i].x + sim->shift_x[i], y = sim->p[i].y + sim->shift_y[i];
    double r = sim->p[i].radius;
    if (x < r || y < r || x > sim->def.lx - r || y > sim->def.ly - r)
        return 0;
    uint32_t count;
    const uint32_t *row = gs_neighbors_of(&sim->nb, i, &count);
    for (uint32_t k = 0; k < count; k++) {
        uint32_t j = row[k];
        double sigma = r + sim->p[j].radius;
        /* farther than any shift from j: clear of j wherever j ends up (the same decision as
           the two tests below, without reading j's shift) */
        if (clear_of(x, y, sigma + reach, sim->p[j].x, sim->p[j].y))
            continue;
        if (!clear_of(x, y, sigma, sim->p[j].x, sim->p[j].y))
            return 0;
        if (sim->shift_wanted[j] &&
            !clear_of(x, y, sigma, sim->p[j].x + sim->shift_x[j], sim->p[j].y + sim->shift_y[j]))
            return 0;
    }
    return 1;
}

static void block_range(const gs_sim *sim, int b, uint32_t *lo, uint32_t *hi)
{
    *lo = (uint32_t)(sim->n * (size_t)b / GS_SWEEP_BLOCKS);
    *hi = (uint32_t)(sim->n * (size_t)(b + 1) / GS_SWEEP_BLOCKS);
}

enum { STAGE_SWEEP, STAGE_DECIDE_SHIFTS, STAGE_SHIFT, STAGE_PREDICT, STAGES };

/* One block of one stage of the end of an epoch. The stages, each seeing the previous one
   complete on every block: bring to the epoch end and sweep; decide the shifts; apply them;
   predict. The calendar is refilled afterwards by the caller. */
static void end_epoch_block(void *arg, int stage, int b)
{
    gs_sim *sim = arg;
    double h = sim->epoch_length;
    uint32_t lo, hi;
    block_range(sim, b, &lo, &hi);
    double reach = 0; /* the largest shift, |dx| + |dy|, of the block or of all */
    switch (stage) {
    case STAGE_SWEEP:
        for (uint32_t i = lo; i < hi; i++) {
            gs_particle *p = &sim->p[i];
            p->x += p->vx * (h - p->t);
            p->y += p->vy * (h - p->t);
            p->t = 0;
            sim->t_update[i] -= h;
            sim->t_collide[i] -= h;
            sim->shift_wanted[i] = 0;
            if (sim->needs_update && sim->t_update[i] <= -h) {
                sim->shift_wanted[i] = (uint8_t)gs_langevin_sweep(
                    sim, &sim->block_ctx[b], i, 0, &sim->shift_x[i], &sim->shift_y[i]);
                if (sim->shift_wanted[i])
                    reach = gs_max(reach, fabs(sim->shift_x[i]) + fabs(sim->shift_y[i]));
            }
        }
        sim->shift_reach[b] = reach;
        break;
    case STAGE_DECIDE_SHIFTS:
        for (int k = 0; k < GS_SWEEP_BLOCKS; k++)
            reach = fmax(reach, sim->shift_reach[k]);
        for (uint32_t i = lo; i < hi; i++)
            sim->shift_clear[i] = sim->shift_wanted[i] && shift_is_clear(sim, i, reach);
        break;
    case STAGE_SHIFT:
        for (uint32_t i = lo; i < hi; i++)
            if (sim->shift_clear[i]) {
                sim->p[i].x += sim->shift_x[i];
                sim->p[i].y += sim->shift_y[i];
            }
        break;
    default:
        gs_predict_block(sim, &sim->offers[b], lo, hi, 0);
    }
}

/* The paper's sweep: every particle not updated in the last epoch gets its damping, drive and
   noise; then all events are predicted for the new epoch. */
/* Epochs between renumberings in space (spatial_order.c): often enough to follow the
   separating species, rare enough to cost nothing (a pass over the arrays). */
#define REORDER_EPOCHS 256

static gs_status end_epoch(gs_sim *sim)
{
    if ((sim->epoch_index + 1) % REORDER_EPOCHS == 0) {
        gs_status s = gs_spatial_order(sim, sim->epoch_length);
        if (s)
            return s;
    }
    sim->epoch_index++;
    sim->now = 0;
    sim->epoch_collisions = 0;
    set_epoch_phase(sim);
    /* an observer sees the steps in order, on this thread */
    gs_workers_run(sim->on_step ? NULL : sim->workers, STAGES, GS_SWEEP_BLOCKS, end_epoch_block,
                   sim);
    for (int b = 0; b < GS_SWEEP_BLOCKS; b++) {
        sim->stats.velocity_updates += sim->block_ctx[b].updates;
        sim->block_ctx[b].updates = 0;
    }
    gs_status s = gs_predict_merge(sim, sim->offers, GS_SWEEP_BLOCKS);
    if (s)
        return s;
    gs_calendar_rebuild(&sim->cal, sim->events, sim->n, sim->epoch_length);
    return GS_OK;
}

void gs_engine_observe_steps(gs_sim *sim, gs_step_observer fn, void *arg)
{
    sim->on_step = fn;
    sim->on_step_arg = arg;
}

double gs_sim_time(const gs_sim *sim)
{
    return (double)sim->epoch_index * sim->epoch_length + sim->now;
}

gs_status gs_sim_advance(gs_sim *sim, double t_end)
{
    if (!isfinite(t_end) || t_end < gs_sim_time(sim) - 1e-12 * fmax(1.0, fabs(t_end)))
        return gs_error(GS_ERR_INVALID, "cannot advance from t = %.17g s back to %.17g s",
                        gs_sim_time(sim), t_end);
    double stall = sim->def.stall_collisions * (double)(sim->n ? sim->n : 1);
    for (;;) {
        double local_end = t_end - (double)sim->epoch_index * sim->epoch_length;
        double target = fmin(local_end, sim->epoch_length);
        for (;;) {
            uint32_t first = gs_calendar_first(&sim->cal, sim->events);
            if (first == UINT32_MAX || sim->events[first].time > target)
                break;
            /* Stopping between two events leaves the state that advancing to the time of the
               last one would: the resumed run goes on exactly as the uninterrupted one. */
            if (sim->stop && *sim->stop)
                return gs_error(GS_ERR_INTERRUPTED, "stopped at t = %.9g s", gs_sim_time(sim));
            prefetch_following(sim);
            gs_status s = process_next(sim, first);
            if (s)
                return s;
            if ((double)sim->epoch_collisions > stall)
                return gs_error(GS_ERR_STALLED,
                                "inelastic collapse at t = %.9g s: %.3g collisions in one "
                                "update interval (%s)",
                                gs_sim_time(sim), (double)sim->epoch_collisions,
                                sim->def.tc > 0
                                    ? "the tc model is on, but restitution 0 leaves contacts "
                                      "closed: use restitutions > 0"
                                    : "enable the tc model: [method] tc > 0");
        }
        if (local_end < sim->epoch_length) {
            if (local_end > sim->now)
                sim->now = local_end;
            return GS_OK;
        }
        if (sim->stop && *sim->stop)
            return gs_error(GS_ERR_INTERRUPTED, "stopped at t = %.9g s", gs_sim_time(sim));
        gs_status s = end_epoch(sim);
        if (s)
            return s;
    }
}

void gs_sim_set_stop_flag(gs_sim *sim, const volatile sig_atomic_t *flag)
{
    sim->stop = flag;
}

gs_status gs_sim_snapshot(gs_sim *sim, gs_snapshot *snap)
{
    gs_frame *f = &sim->view;
    gs_status s = gs_frame_resize(f, sim->n);
    if (s)
        return s;
    double now = sim->now;
    /* in the particles' own numbering, whatever slots they occupy now */
    for (size_t i = 0; i < sim->n; i++) {
        uint32_t k = sim->id[i];
        f->x[k] = sim->p[i].x + sim->p[i].vx * (now - sim->p[i].t);
        f->y[k] = sim->p[i].y + sim->p[i].vy * (now - sim->p[i].t);
        f->vx[k] = sim->p[i].vx;
        f->vy[k] = sim->p[i].vy;
        f->radius[k] = sim->p[i].radius;
        f->mass[k] = sim->mass[i];
        f->species[k] = sim->species[i];
    }
    f->snap.time = gs_sim_time(sim);
    f->snap.lx = sim->def.lx;
    f->snap.ly = sim->def.ly;
    f->snap.tray_velocity = sim->tray_speed * sin(gs_engine_phase(sim, now));
    f->snap.collisions = sim->stats.pair_collisions + sim->stats.wall_collisions;
    *snap = f->snap;
    return GS_OK;
}

gs_sim_stats gs_sim_stats_get(const gs_sim *sim)
{
    return sim->stats;
}

int gs_sim_species_counts_complete(const gs_sim *sim)
{
    return sim->species_counts_complete;
}

gs_status gs_sim_check(gs_sim *sim, double tolerance)
{
    size_t n = sim->n;
    double now = sim->now, time = gs_sim_time(sim);
    /* in the engine's slots, reported by the particles' own numbers */
    double *xs = malloc(sizeof(double) * (n ? n : 1)), *ys = malloc(sizeof(double) * (n ? n : 1));
    gs_status s = xs && ys ? GS_OK : gs_error(GS_ERR_NOMEM, "cannot check %zu particles", n);
    for (size_t i = 0; !s && i < n; i++) {
        const gs_particle *p = &sim->p[i];
        xs[i] = p->x + p->vx * (now - p->t);
        ys[i] = p->y + p->vy * (now - p->t);
        double r = p->radius * (1 - tolerance);
        if (!isfinite(xs[i]) || !isfinite(ys[i]) || !isfinite(p->vx) || !isfinite(p->vy))
            s = gs_error(GS_ERR_NUMERIC, "particle %u has a non-finite state", sim->id[i]);
        else if (xs[i] < r || xs[i] > sim->def.lx - r || ys[i] < r || ys[i] > sim->def.ly - r)
            s = gs_error(GS_ERR_NUMERIC, "particle %u at (%.17g, %.17g) is outside the tray",
                         sim->id[i], xs[i], ys[i]);
    }
    /* A fresh list at the current positions finds every touching pair, whatever the engine's
       own list believes. */
    gs_neighbors check;
    memset(&check, 0, sizeof check);
    if (!s)
        s = gs_neighbors_init(&check, sim);
    if (!s)
        s = gs_neighbors_build_at(&check, sim, xs, ys);
    for (uint32_t i = 0; !s && i < n; i++) {
        uint32_t count;
        const uint32_t *row = gs_neighbors_of(&check, i, &count);
        for (uint32_t k = 0; k < count; k++) {
            uint32_t j = row[k];
            double dx = xs[i] - xs[j], dy = ys[i] - ys[j];
            double ri = sim->p[i].radius, rj = sim->p[j].radius;
            double gap = sqrt(dx * dx + dy * dy) - (ri + rj);
            if (gap < -tolerance * fmin(ri, rj)) {
                s = gs_error(GS_ERR_NUMERIC,
                             "particles %u and %u overlap by %.3g of the smaller radius at t = "
                             "%.17g s",
                             sim->id[i], sim->id[j], -gap / fmin(ri, rj), time);
                break;
            }
        }
    }
    gs_neighbors_free(&check);
    free(xs);
    free(ys);
    return s;
}

void gs_sim_free(gs_sim *sim)
{
    if (!sim)
        return;
    free(sim->p);
    double *doubles[] = {sim->t_update, sim->t_collide, sim->drive_last, sim->drive_path,
                         sim->mass};
    for (size_t k = 0; k < sizeof doubles / sizeof doubles[0]; k++)
        free(doubles[k]);
    free(sim->shift_x);
    free(sim->shift_y);
    free(sim->shift_wanted);
    free(sim->shift_clear);
    free(sim->species);
    free(sim->counter);
    free(sim->id);
    free(sim->events);
    gs_calendar_free(&sim->cal);
    gs_neighbors_free(&sim->nb);
    gs_workers_free(sim->workers);
    if (sim->rng)
        gsl_rng_free(sim->rng);
    for (int b = 0; b < GS_SWEEP_BLOCKS; b++) {
        gs_sweep_rng_free(sim->block_ctx[b].rng);
        free(sim->offers[b].items);
    }
    gs_frame_free(&sim->view);
    free(sim);
}
