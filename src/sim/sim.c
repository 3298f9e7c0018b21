/* Creating, saving and restoring simulations. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim/engine.h"

static gs_status new_sim(const gs_sim_def *def, uint64_t seed, size_t n, gs_sim **out)
{
    /* method.skin = 0 asks gs_sim_def_resolve for the system's skin; taken as it is, a zero
       skin would make a hard-disk epoch (a few flights of half a skin) last no time, and the
       event loop would end epochs forever without reaching any later time */
    if (!(def->skin > 0))
        return gs_error(GS_ERR_INVALID,
                        "[method] skin = %g: resolve the definition first (gs_sim_def_resolve)",
                        def->skin);
    /* aligned for its per-block contexts, which keep to cache lines of their own */
    size_t bytes = gs_cache_lines(sizeof(gs_sim));
    gs_sim *sim = aligned_alloc(GS_CACHE_LINE, bytes);
    if (!sim)
        return gs_error(GS_ERR_NOMEM, "cannot allocate a simulation");
    memset(sim, 0, bytes);
    gs_status s = gs_engine_alloc(sim, def, n);
    if (s) {
        gs_sim_free(sim);
        return s;
    }
    gsl_rng_set(sim->rng, (unsigned long)seed);
    sim->species_counts_complete = 1;
    *out = sim;
    return GS_OK;
}

gs_status gs_sim_create(const gs_sim_def *def, uint64_t seed, gs_sim **out)
{
    return gs_sim_create_stoppable(def, seed, NULL, out);
}

gs_status gs_sim_create_stoppable(const gs_sim_def *def, uint64_t seed,
                                  const volatile sig_atomic_t *stop, gs_sim **out)
{
    *out = NULL;
    if (def->n_p < 0 || def->n_c < 0)
        return gs_error(GS_ERR_INVALID, "resolve the definition first (gs_sim_def_resolve)");
    gs_sim *sim = NULL;
    gs_status s = new_sim(def, seed, (size_t)(def->n_c + def->n_p), &sim);
    if (s)
        return s;
    /* before the placement: compressing and equilibrating a start may take long */
    sim->stop = stop;
    s = gs_init_positions(sim, seed);
    if (!s)
        s = gs_engine_start(sim);
    if (s) {
        gs_sim_free(sim);
        return s;
    }
    *out = sim;
    return GS_OK;
}

gs_status gs_sim_create_from(const gs_sim_def *def, uint64_t seed, const gs_snapshot *start,
                             gs_sim **out)
{
    *out = NULL;
    if (fabs(start->lx - def->lx) > 1e-12 * def->lx || fabs(start->ly - def->ly) > 1e-12 * def->ly)
        return gs_error(GS_ERR_INVALID,
                        "the starting frame's tray %.6g x %.6g m differs from [system] %.6g x "
                        "%.6g m",
                        start->lx, start->ly, def->lx, def->ly);
    gs_sim *sim = NULL;
    gs_status s = new_sim(def, seed, start->n, &sim);
    if (s)
        return s;
    for (size_t i = 0; i < start->n; i++) {
        if (start->species[i] >= GS_SPECIES_COUNT || !(start->radius[i] > 0) ||
            !(start->mass[i] > 0) || !isfinite(start->x[i]) || !isfinite(start->y[i]) ||
            !isfinite(start->vx[i]) || !isfinite(start->vy[i])) {
            gs_sim_free(sim);
            return gs_error(GS_ERR_INVALID, "starting particle %zu has an invalid state", i);
        }
        sim->p[i].x = start->x[i];
        sim->p[i].y = start->y[i];
        sim->p[i].vx = start->vx[i];
        sim->p[i].vy = start->vy[i];
        sim->p[i].radius = start->radius[i];
        sim->mass[i] = start->mass[i];
        sim->species[i] = start->species[i];
    }
    s = gs_engine_start(sim);
    if (!s)
        s = gs_sim_check(sim, 1e-6);
    if (s) {
        gs_sim_free(sim);
        return s;
    }
    *out = sim;
    return GS_OK;
}

/* Checkpoint layout: magic, particle count, scalars, the arrays, the calendar, the
   neighbour-list build positions (the list is rebuilt from them identically), then the
   generator states. Native byte order: checkpoints resume on the machine that wrote them. */
/* "GSSMCHK4": the scalars with the by-species counts and the flags */
#define CHECKPOINT_MAGIC 0x4753534d43484b34ull
/* "GSSMCHK3": the scalars without the by-species counts (stats_v3), sweep streams GS_SWEEP_RNG */
#define CHECKPOINT_MAGIC_V3 0x4753534d43484b33ull
/* "GSSMCHK2": as GSSMCHK3 with MT19937 sweep streams, which a resumed run keeps, so that it
   still ends as the run that wrote it would have */
#define CHECKPOINT_MAGIC_V2 0x4753534d43484b32ull
#define CHECKPOINT_MAGIC_V1 0x4753534d43484b31ull

/* scalars.flags */
enum {
    FLAG_MT_STREAMS = 1u << 0,    /* the sweep streams are MT19937 (a run begun as GSSMCHK2) */
    FLAG_SPECIES_COUNTS = 1u << 1 /* the by-species counts cover the whole run */
};

/* The tray's epoch clock: the first five words of every scalars layout alike, so that an older
   file's clock converts whole. */
typedef struct clock_words {
    int64_t epoch_index;
    double epoch_length, now, phase0;
    uint64_t epoch_collisions;
} clock_words;

typedef struct scalars {
    clock_words clock;
    gs_sim_stats stats;
    uint32_t heap_size;
    uint32_t flags;
} scalars;

/* The counters as GSSMCHK3 and GSSMCHK2 hold them: gs_sim_stats up to the virial. */
typedef struct stats_v3 {
    uint64_t pair_collisions, wall_collisions, events, velocity_updates, list_rebuilds;
    double virial;
} stats_v3;

typedef struct scalars_v3 {
    clock_words clock;
    stats_v3 stats;
    uint32_t heap_size;
} scalars_v3;

/* The raw layouts are the files' layouts: no padding inside them, a size that only grows. */
_Static_assert(sizeof(clock_words) == 5 * 8, "the clock is packed");
_Static_assert(sizeof(scalars) == sizeof(clock_words) + sizeof(gs_sim_stats) + 8,
               "scalars are packed");
_Static_assert(sizeof(gs_sim_stats) == 11 * 8, "gs_sim_stats is 11 words");
_Static_assert(sizeof(scalars_v3) == 12 * 8, "GSSMCHK3 scalars are 96 bytes");

/* The older scalars in the present form: the by-species counts are unknown (zero, and the
   simulation says so through gs_sim_species_counts_complete). */
static scalars scalars_from_v3(const scalars_v3 *o, int mt_streams)
{
    scalars sc;
    memset(&sc, 0, sizeof sc);
    sc.clock = o->clock;
    sc.stats.pair_collisions = o->stats.pair_collisions;
    sc.stats.wall_collisions = o->stats.wall_collisions;
    sc.stats.events = o->stats.events;
    sc.stats.velocity_updates = o->stats.velocity_updates;
    sc.stats.list_rebuilds = o->stats.list_rebuilds;
    sc.stats.virial = o->stats.virial;
    sc.heap_size = o->heap_size;
    sc.flags = mt_streams ? FLAG_MT_STREAMS : 0;
    return sc;
}

static int put(FILE *f, const void *p, size_t size)
{
    return size == 0 || fwrite(p, size, 1, f) == 1;
}

static int get(FILE *f, void *p, size_t size)
{
    return size == 0 || fread(p, size, 1, f) == 1;
}

typedef struct array_ref {
    void *data;
    size_t size;
} array_ref;

/* The per-particle arrays a checkpoint holds, in file order; returns their number. */
static size_t state_arrays(gs_sim *sim, array_ref out[14])
{
    array_ref refs[] = {{sim->p, sizeof(gs_particle)},
                        {sim->t_update, sizeof(double)},
                        {sim->t_collide, sizeof(double)},
                        {sim->drive_last, sizeof(double)},
                        {sim->drive_path, sizeof(double)},
                        {sim->mass, sizeof(double)},
                        {sim->species, 1},
                        {sim->counter, sizeof(uint32_t)},
                        {sim->id, sizeof(uint32_t)},
                        {sim->events, sizeof(gs_event)}};
    memcpy(out, refs, sizeof refs);
    return sizeof refs / sizeof refs[0];
}

/* The file's layouts of an event and a calendar slot are the structs': their fields, then
   padding, which is written as zeros (the structs' own padding holds whatever the stack or the
   heap left there, and equal states must be equal bytes). */
_Static_assert(sizeof(gs_event) == 24 && offsetof(gs_event, kind) == 16, "gs_event is 24 bytes");
_Static_assert(sizeof(gs_calendar_slot) == 16 && offsetof(gs_calendar_slot, particle) == 8,
               "gs_calendar_slot is 16 bytes");

static int put_events(FILE *f, const gs_event *ev, size_t n)
{
    int ok = 1;
    for (size_t i = 0; ok && i < n; i++) {
        unsigned char b[sizeof(gs_event)] = {0};
        memcpy(b + offsetof(gs_event, time), &ev[i].time, sizeof ev[i].time);
        memcpy(b + offsetof(gs_event, partner), &ev[i].partner, sizeof ev[i].partner);
        memcpy(b + offsetof(gs_event, partner_counter), &ev[i].partner_counter,
               sizeof ev[i].partner_counter);
        memcpy(b + offsetof(gs_event, kind), &ev[i].kind, sizeof ev[i].kind);
        ok = put(f, b, sizeof b);
    }
    return ok;
}

static int put_slots(FILE *f, const gs_calendar_slot *slot, size_t n)
{
    int ok = 1;
    for (size_t i = 0; ok && i < n; i++) {
        unsigned char b[sizeof(gs_calendar_slot)] = {0};
        memcpy(b + offsetof(gs_calendar_slot, time), &slot[i].time, sizeof slot[i].time);
        memcpy(b + offsetof(gs_calendar_slot, particle), &slot[i].particle,
               sizeof slot[i].particle);
        ok = put(f, b, sizeof b);
    }
    return ok;
}

gs_status gs_sim_save(const gs_sim *sim, FILE *out)
{
    uint64_t head[2] = {CHECKPOINT_MAGIC, sim->n};
    scalars sc;
    memset(&sc, 0, sizeof sc);
    sc.clock = (clock_words){.epoch_index = sim->epoch_index,
                             .epoch_length = sim->epoch_length,
                             .now = sim->now,
                             .phase0 = sim->phase0,
                             .epoch_collisions = sim->epoch_collisions};
    sc.stats = sim->stats;
    sc.heap_size = sim->cal.size;
    sc.flags = (sim->block_ctx[0].rng->type == gsl_rng_mt19937 ? FLAG_MT_STREAMS : 0) |
               (sim->species_counts_complete ? FLAG_SPECIES_COUNTS : 0);
    int ok = put(out, head, sizeof head) && put(out, &sc, sizeof sc);
    array_ref arrays[14];
    size_t count = state_arrays((gs_sim *)sim, arrays);
    for (size_t k = 0; ok && k < count; k++)
        ok = arrays[k].data == sim->events ? put_events(out, sim->events, sim->n)
                                           : put(out, arrays[k].data, arrays[k].size * sim->n);
    ok = ok && gs_neighbors_save(&sim->nb, sim->n, out);
    if (ok) {
        /* the calendar as the set of particles in it: their events order it uniquely */
        gs_calendar_slot *entries = malloc(sizeof *entries * (sim->n ? sim->n : 1));
        ok = entries != NULL;
        if (ok) {
            size_t count = gs_calendar_entries(&sim->cal, entries);
            ok = put_slots(out, entries, count);
        }
        free(entries);
    }
    ok = ok && gsl_rng_fwrite(out, sim->rng) == 0;
    for (int b = 0; ok && b < GS_SWEEP_BLOCKS; b++)
        ok = gsl_rng_fwrite(out, sim->block_ctx[b].rng) == 0;
    return ok ? GS_OK : gs_error(GS_ERR_IO, "cannot write the simulation state");
}

/* Tolerances of the loaded state's checks: rounding in the engine's own arithmetic, far below
   what a damaged or edited value shows. */
#define TIME_SLACK 1e-9
#define OVERLAP_TOLERANCE 1e-6

static gs_status impossible(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static gs_status impossible(const char *fmt, ...)
{
    char why[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, sizeof why, fmt, ap);
    va_end(ap);
    return gs_error(GS_ERR_PARSE, "the simulation state is impossible: %s", why);
}

/* Each slot must hold a distinct particle number below n. */
static int ids_are_a_permutation(const gs_sim *sim)
{
    uint8_t *seen = calloc(sim->n ? sim->n : 1, 1);
    int ok = seen != NULL;
    for (size_t i = 0; ok && i < sim->n; i++) {
        ok = sim->id[i] < sim->n && !seen[sim->id[i]];
        if (ok)
            seen[sim->id[i]] = 1;
    }
    free(seen);
    return ok;
}

/* What a damaged file could hold that the engine cannot take: a radius or mass <= 0 or not
   finite, an unknown species, a position or velocity that is not finite. Returns the slot of
   the first such particle, or n. */
static size_t first_insane_particle(const gs_sim *sim)
{
    for (size_t i = 0; i < sim->n; i++) {
        const gs_particle *p = &sim->p[i];
        if (!(p->radius > 0) || !isfinite(p->radius) || !(sim->mass[i] > 0) ||
            !isfinite(sim->mass[i]) || sim->species[i] >= GS_SPECIES_COUNT || !isfinite(p->x) ||
            !isfinite(p->y) || !isfinite(p->vx) || !isfinite(p->vy))
            return i;
    }
    return sim->n;
}

static int load_sweep_streams(gs_sim *sim, FILE *in, int mt_streams)
{
    for (int b = 0; b < GS_SWEEP_BLOCKS; b++) {
        if (mt_streams) {
            gsl_rng *mt = gs_sweep_rng_alloc(gsl_rng_mt19937);
            if (!mt)
                return 0;
            gs_sweep_rng_free(sim->block_ctx[b].rng);
            sim->block_ctx[b].rng = mt;
        }
        if (gsl_rng_fread(in, sim->block_ctx[b].rng) != 0)
            return 0;
    }
    return 1;
}

/* What a checkpoint whose checksum holds may still say that no run can reach: times out of order
   or not finite, counts that disagree with the definition or with each other, an event of no
   kind, and, through gs_sim_check, a particle outside the tray or two overlapping. */
static gs_status check_loaded(gs_sim *sim)
{
    double slack = TIME_SLACK * fmax(1.0, sim->epoch_length);
    if (!(isfinite(sim->epoch_length) && sim->epoch_length > 0))
        return impossible("the epoch length is %.17g s", sim->epoch_length);
    if (!(isfinite(sim->now) && sim->now >= 0 && sim->now <= sim->epoch_length + slack))
        return impossible("the time in the epoch, %.17g s, is outside [0, %.17g] s", sim->now,
                          sim->epoch_length);
    if (sim->epoch_index < 0 || !isfinite(sim->phase0) || !isfinite(sim->stats.virial))
        return impossible("epoch %lld, tray phase %.17g, virial %.17g", (long long)sim->epoch_index,
                          sim->phase0, sim->stats.virial);
    const gs_sim_stats *st = &sim->stats;
    if (st->pair_collisions + st->wall_collisions > st->events)
        return impossible("%llu collisions in %llu events",
                          (unsigned long long)(st->pair_collisions + st->wall_collisions),
                          (unsigned long long)st->events);
    uint64_t pairs = 0, walls = 0;
    for (int k = 0; k < GS_PAIR_COUNT; k++)
        pairs += st->pair_by_species[k];
    for (int k = 0; k < GS_SPECIES_COUNT; k++)
        walls += st->wall_by_species[k];
    if (sim->species_counts_complete &&
        (pairs != st->pair_collisions || walls != st->wall_collisions))
        return impossible("the collisions by species (%llu pair, %llu wall) do not sum to the "
                          "totals (%llu, %llu)",
                          (unsigned long long)pairs, (unsigned long long)walls,
                          (unsigned long long)st->pair_collisions,
                          (unsigned long long)st->wall_collisions);
    size_t count[GS_SPECIES_COUNT] = {0};
    for (size_t i = 0; i < sim->n; i++) {
        count[sim->species[i]]++;
        double t = sim->p[i].t, tu = sim->t_update[i], tc = sim->t_collide[i];
        if (!(isfinite(t) && t <= sim->now + slack && isfinite(tu) && tu <= sim->now + slack &&
              !isnan(tc) && tc <= sim->now + slack))
            return impossible("particle %u's times (position %.17g, update %.17g, collision "
                              "%.17g s) are not all at or before the simulation's %.17g s",
                              sim->id[i], t, tu, tc, sim->now);
        if (!isfinite(sim->drive_last[i]) || !isfinite(sim->drive_path[i]))
            return impossible("particle %u's drive velocity or path is not finite", sim->id[i]);
        const gs_event *ev = &sim->events[i];
        if (ev->kind > GS_EVENT_RELIST || isnan(ev->time) ||
            (ev->kind == GS_EVENT_PAIR && (ev->partner >= sim->n || ev->partner == i)) ||
            (ev->kind != GS_EVENT_NONE && ev->time < sim->now - slack))
            return impossible("particle %u's event (kind %u at %.17g s) is not one the engine "
                              "can hold at %.17g s",
                              sim->id[i], (unsigned)ev->kind, ev->time, sim->now);
    }
    if (count[GS_SPECIES_C] != (size_t)sim->def.n_c || count[GS_SPECIES_P] != (size_t)sim->def.n_p)
        return impossible("%zu c's and %zu p's, the definition has %ld and %ld",
                          count[GS_SPECIES_C], count[GS_SPECIES_P], sim->def.n_c, sim->def.n_p);
    gs_status s = gs_sim_check(sim, OVERLAP_TOLERANCE);
    if (s) {
        char why[768];
        snprintf(why, sizeof why, "%s", gs_last_error());
        return impossible("%s", why);
    }
    return GS_OK;
}

gs_status gs_sim_load(const gs_sim_def *def, FILE *in, gs_sim **out)
{
    *out = NULL;
    uint64_t head[2];
    if (!get(in, head, sizeof head))
        return gs_error(GS_ERR_PARSE, "not a granseg simulation checkpoint");
    if (head[0] == CHECKPOINT_MAGIC_V1)
        return gs_error(GS_ERR_PARSE, "the checkpoint was written by an older granseg (one random "
                                      "stream, no sweep streams): rerun without --resume");
    if (head[0] != CHECKPOINT_MAGIC && head[0] != CHECKPOINT_MAGIC_V3 &&
        head[0] != CHECKPOINT_MAGIC_V2)
        return gs_error(GS_ERR_PARSE, "not a granseg simulation checkpoint");
    if (head[1] != (uint64_t)(def->n_c + def->n_p))
        return gs_error(GS_ERR_INVALID, "checkpoint holds %llu particles but the preset has %ld",
                        (unsigned long long)head[1], def->n_c + def->n_p);
    gs_sim *sim = NULL;
    gs_status s = new_sim(def, 0, (size_t)head[1], &sim);
    if (s)
        return s;
    scalars sc;
    memset(&sc, 0, sizeof sc);
    int ok;
    if (head[0] == CHECKPOINT_MAGIC) {
        ok = get(in, &sc, sizeof sc) &&
             !(sc.flags & ~(uint32_t)(FLAG_MT_STREAMS | FLAG_SPECIES_COUNTS));
    } else {
        scalars_v3 old;
        ok = get(in, &old, sizeof old);
        if (ok)
            sc = scalars_from_v3(&old, head[0] == CHECKPOINT_MAGIC_V2);
    }
    int mt_streams = (sc.flags & FLAG_MT_STREAMS) != 0;
    /* radii are needed before the neighbour storage can be sized */
    array_ref arrays[14];
    size_t count = state_arrays(sim, arrays);
    for (size_t k = 0; ok && k < count; k++)
        ok = get(in, arrays[k].data, arrays[k].size * sim->n);
    if (ok && !ids_are_a_permutation(sim))
        s = impossible("the particles' numbers are not each of 0 to %zu once", sim->n - 1);
    size_t bad = ok && !s ? first_insane_particle(sim) : sim->n;
    if (bad < sim->n) {
        const gs_particle *p = &sim->p[bad];
        s = impossible("particle %u has radius %.17g m, mass %.17g kg, species %u, position "
                       "(%.17g, %.17g) m and velocity (%.17g, %.17g) m/s",
                       sim->id[bad], p->radius, sim->mass[bad], (unsigned)sim->species[bad], p->x,
                       p->y, p->vx, p->vy);
    }
    ok = ok && !s;
    if (ok) {
        s = gs_engine_prepare(sim);
        ok = !s;
    }
    ok = ok && gs_neighbors_load(&sim->nb, sim->n, in);
    if (ok)
        gs_engine_copy_references(sim);
    if (ok && !s) {
        sim->epoch_index = sc.clock.epoch_index;
        sim->epoch_length = sc.clock.epoch_length;
        sim->now = sc.clock.now;
        sim->phase0 = sc.clock.phase0;
        sim->epoch_sin = sin(sc.clock.phase0);
        sim->epoch_cos = cos(sc.clock.phase0);
        sim->epoch_collisions = sc.clock.epoch_collisions;
        sim->stats = sc.stats;
        sim->species_counts_complete = (sc.flags & FLAG_SPECIES_COUNTS) != 0;
        gs_calendar_slot *entries = malloc(sizeof *entries * (sim->n ? sim->n : 1));
        ok = entries != NULL && sc.heap_size <= sim->n &&
             get(in, entries, sizeof *entries * sc.heap_size) && gsl_rng_fread(in, sim->rng) == 0 &&
             load_sweep_streams(sim, in, mt_streams) &&
             gs_calendar_restore(&sim->cal, sim->events, entries, sc.heap_size, sim->epoch_length,
                                 sim->now);
        free(entries);
    }
    if (!ok || s) {
        gs_sim_free(sim);
        return s ? s : gs_error(GS_ERR_PARSE, "the checkpoint is truncated or corrupt");
    }
    s = check_loaded(sim);
    if (s) {
        gs_sim_free(sim);
        return s;
    }
    *out = sim;
    return GS_OK;
}
