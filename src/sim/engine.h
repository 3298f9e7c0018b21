/* Private state of the simulation core, shared by its modules. */
#ifndef GRANSEG_SIM_ENGINE_H
#define GRANSEG_SIM_ENGINE_H

#include <gsl/gsl_rng.h>
#include <stdint.h>
#include <stdio.h>

#include "granseg/sim.h"

typedef enum gs_event_kind {
    GS_EVENT_NONE = 0, ///< nothing before the end of the epoch
    GS_EVENT_PAIR,     ///< disk-disk collision with `partner`
    GS_EVENT_WALL_X0,  ///< left end wall (x = 0), moving in collisions
    GS_EVENT_WALL_X1,  ///< right end wall (x = lx), moving in collisions
    GS_EVENT_WALL_Y0,  ///< side wall y = 0, at rest
    GS_EVENT_WALL_Y1,  ///< side wall y = ly, at rest
    GS_EVENT_RELIST,   ///< the particle reaches half a skin from its list reference
} gs_event_kind;

/* Each particle holds exactly one event, its earliest; a pair event is valid while the
   partner's counter still equals the one seen when it was predicted. */
typedef struct gs_event {
    double time; ///< epoch-local [s]
    uint32_t partner;
    uint32_t partner_counter;
    uint8_t kind; ///< gs_event_kind
} gs_event;

/* Bucketed queue of particle indices keyed by their event time (calendar.c). */
typedef struct gs_calendar_slot {
    double time;
    uint32_t particle;
} gs_calendar_slot;

/* A particle's place in the calendar, in one 16-byte record: an insertion, a removal and a
   move into the heap each touch one line of it per particle, where four arrays cost four. */
typedef struct gs_calendar_link {
    int32_t next, prev; ///< list links within the bucket
    int32_t bucket;     ///< its bucket, -2 in the heap, -1 absent
    int32_t pos;        ///< heap slot while in the heap
} gs_calendar_link;

typedef struct gs_calendar {
    size_t n;               ///< particles
    uint32_t buckets;       ///< buckets over the epoch, in use
    uint32_t buckets_max;   ///< buckets allocated
    uint32_t current;       ///< the bucket whose events are in the heap
    double inv_width;       ///< buckets per second of epoch
    int32_t *head;          ///< first particle of each bucket's list, -1 when empty
    gs_calendar_link *link; ///< per particle
    gs_calendar_slot *heap; ///< binary min-heap of the current bucket
    uint32_t heap_size;
    uint32_t size; ///< events in the calendar
} gs_calendar;

/* The bucket of time t; never one already passed, so a late rounding cannot lose an event
   (it joins the current heap, which orders it correctly among the earliest). */
static inline uint32_t gs_calendar_bucket(const gs_calendar *cal, double t)
{
    double k = t * cal->inv_width;
    if (!(k < (double)cal->buckets))
        return cal->buckets - 1;
    uint32_t b = k > 0 ? (uint32_t)k : 0;
    return b < cal->current ? cal->current : b;
}

/* Asks for the line of the bucket head that an event at time t will be pushed on: in a large
   system the heads leave the cache, and an insertion that reads one cold waits for it. */
static inline void gs_calendar_prefetch(const gs_calendar *cal, double t)
{
    __builtin_prefetch(&cal->head[gs_calendar_bucket(cal, t)]);
}

/* Verlet lists kept per particle. Each particle has a reference position; a pair is listed
   while the references are closer than the contact distance plus the skin, which stays a
   superset of the pairs that can touch as long as every particle is within half a skin of its
   reference. A particle that reaches that distance re-lists itself alone (an event like any
   other), so no global rebuild is ever needed after the start. */
typedef struct gs_list_ref {
    double x, y, radius;
} gs_list_ref;

typedef struct gs_cell_member {
    double x, y, radius; ///< the member's reference and radius
    uint32_t index;
} gs_cell_member;

typedef struct gs_neighbors {
    uint32_t *list;  ///< n rows of `cap` entries, each in no particular order
    uint32_t *count; ///< entries used per row
    uint32_t cap;
    gs_list_ref *ref; ///< reference positions, with the radius: one read per candidate
    double half_skin, skin;
    /* cell grid over the references; each cell an array of its members */
    int ncx, ncy;
    double cell_w, cell_h;
    uint32_t cell_cap;            ///< members room per cell
    uint32_t *cell_count;         ///< members per cell
    gs_cell_member *cell_members; ///< ncx * ncy rows of `cell_cap`
    uint32_t *slot;               ///< particle's place in its cell's row
    int32_t *cell;                ///< particle's cell
    uint8_t *mark;                ///< a re-list's scratch per particle, all 0 between re-lists
} gs_neighbors;

/* fmin and fmax are calls into libm at -O2 (they must order NaNs); the hot loops' operands
   are never NaN, so plain comparisons (minsd, maxsd) do. */
static inline double gs_min(double a, double b)
{
    return a < b ? a : b;
}

static inline double gs_max(double a, double b)
{
    return a > b ? a : b;
}

/* What prediction reads of a particle, together in one aligned cache line. */
typedef struct gs_particle {
    double x, y;   ///< position at time t [m]
    double vx, vy; ///< velocity [m/s]
    double t;      ///< epoch-local time of the position [s]
    double radius; ///< [m]
    double bx, by; ///< neighbour-list reference (a copy of the list's own, for re-list times)
} gs_particle;

/* Factors of an exact velocity step over an interval d, kept for the last d per species. */
typedef struct gs_step_factors {
    double d;                ///< interval [s] (NAN: none yet)
    double decay;            ///< e^{-d/tau}
    double noise_x, noise_y; ///< standard deviations of the noise added over d
    double relax;            ///< tau (1 - e^{-d/tau}): mean path of a velocity offset
    double hold;             ///< sqrt(tanh(x) / x), x = d / (2 tau): strang's flight factor
} gs_step_factors;

/* One cache line, or a few, of its own for each context and each block's offers: the blocks
   run on different cores, and a line shared by two of them bounced between the cores at every
   draw and every count. */
#define GS_CACHE_LINE 64

/* bytes rounded up to whole cache lines (the size aligned_alloc wants) */
static inline size_t gs_cache_lines(size_t bytes)
{
    return (bytes + GS_CACHE_LINE - 1) / GS_CACHE_LINE * GS_CACHE_LINE;
}

/* A species' v_p and X_p at one epoch-local time of one epoch: at a sweep every particle of a
   species steps to the same times (the sweep instant, and strang's epoch middle), so the
   drive, with its series of the tray phase, is found once per context and species instead of
   once per particle. One memo for the sweep instant t = 0, one for any other time; the
   collisions' context (the `exact` and `paper` steps at each collision) rewrites the second
   at almost every step, for the cost of one comparison. */
typedef struct gs_drive_memo {
    int64_t epoch; ///< sim->epoch_index it holds (-1: none)
    double t;      ///< epoch-local time [s]
    double vp, xp;
} gs_drive_memo;

/* What velocity updates draw from and count into. Collisions use one context; the sweep uses
   one per block of particles, so that the blocks may run on any core in any order and still
   draw the same numbers. The step factors and drives a context remembers hold for one set of
   species constants and one epoch length: gs_engine_prepare, which sets those, forgets them
   (gs_langevin_forget). */
struct gs_langevin_ctx {
    _Alignas(GS_CACHE_LINE) gsl_rng *rng; ///< a sweep context's: from gs_sweep_rng_alloc
    uint64_t updates;
    gs_step_factors factors[GS_SPECIES_COUNT];
    gs_drive_memo drive[GS_SPECIES_COUNT][2];
};

/* The sweep's generators draw four of every five normals of a driven run. L'Ecuyer's
   maximally equidistributed Tausworthe generator gives GSL's ziggurat a normal in 9 ns where
   MT19937 takes 14.5 (with MT19937 a quarter of a quarter-tray run's time goes to them). The
   collisions' generator stays MT19937: it also builds the initial condition. */
#define GS_SWEEP_RNG gsl_rng_taus2

/* The sweep's particles are cut into this many fixed blocks, whatever the thread count. */
#define GS_SWEEP_BLOCKS 8

typedef struct gs_workers gs_workers;

/* A pair contact inside the epoch found by one block of the sweep's prediction. */
typedef struct gs_pair_offer {
    double time;
    uint32_t i, j;
} gs_pair_offer;

typedef struct gs_offers {
    _Alignas(GS_CACHE_LINE) gs_pair_offer *items;
    size_t count, cap;
    int failed; ///< an allocation failed
} gs_offers;

/* Per-species constants derived once from the definition. */
typedef struct gs_species_consts {
    double tau, inv_tau; ///< m/gamma (INFINITY, 0 without damping)
    double bath_var_x;   ///< sigma_x^2/(m gamma): stationary variance of v_x
    double bath_var_y;
    double bath_sd_x, bath_sd_y;   ///< their square roots
    double euler_sd_x, euler_sd_y; ///< sqrt(2) sigma / m: noise per sqrt(second) undamped
    double euler_noise_x;          ///< 2 sigma_x^2 / m^2: variance rate of the Euler increment
    double euler_noise_y;
    double drive_gain; ///< U/(1+w^2 tau^2) (0 when not driven)
    double drive_lag;  ///< w tau
    double restitution_wall;
    int noisy, damped, driven;
} gs_species_consts;

typedef void (*gs_step_observer)(void *arg, const struct gs_sim *sim, uint32_t i, double d,
                                 double vx_held, double vy_held);

/* One velocity-update scheme (langevin.c): REBOUND's pattern of interchangeable integrators as
   a const table of function pointers, each with its documentation. */
typedef struct gs_langevin_ctx gs_langevin_ctx;
typedef struct gs_integrator_scheme {
    const char *name; ///< the preset's value of method.integrator
    const char *doc;
    /// steps particle i's velocity over d = t - t_update[i] to epoch-local time t
    void (*step)(gs_sim *sim, gs_langevin_ctx *ctx, uint32_t i, double d, double t);
    int at_collisions; ///< also steps a particle before each of its collisions
    int mean_path;     ///< a sweep moves positions onto the exact mean path
    int drive_vp;      ///< drive_last holds v_p (else the tray velocity u)
    int midpoint;      ///< steps centred on the sweeps: drive_last holds v_p at an epoch's middle
} gs_integrator_scheme;
extern const gs_integrator_scheme gs_integrator_schemes[GS_INTEGRATOR_COUNT];

struct gs_sim {
    gs_sim_def def;
    const gs_integrator_scheme *scheme; ///< gs_integrator_schemes[def.integrator]
    size_t n;
    const volatile sig_atomic_t *stop; ///< read by gs_sim_advance; set by the caller's handler
    /* particle state; positions are valid at epoch-local time p[i].t */
    gs_particle *p;
    double *t_update;   ///< epoch-local time of the last velocity update
    double *t_collide;  ///< epoch-local time of the last collision (tc model)
    double *drive_last; ///< drive velocity v_p at the last update (x only)
    double *drive_path; ///< X_p = integral of v_p, at the last update (exact integrator)
    double *mass;
    uint8_t *species;
    uint32_t *counter;
    uint32_t *id; ///< the particle's number outside (snapshots), which reordering keeps
    gs_event *events;
    gs_calendar cal;
    gs_neighbors nb;

    gs_species_consts sc[GS_SPECIES_COUNT];
    double restitution[GS_SPECIES_COUNT][GS_SPECIES_COUNT];
    double omega, tray_speed, wall_speed; ///< w, U = A w, A1 w
    double radius_max, radius_min;

    /* time: global t = epoch_index * epoch_length + now */
    int64_t epoch_index;
    double epoch_length;
    double now;
    double phase0;               ///< w * (epoch start time), reduced to [0, 2 pi)
    double epoch_sin, epoch_cos; ///< sin and cos of phase0
    int needs_update;            ///< damping, noise or drive present: sweep velocities each epoch
    uint64_t epoch_collisions;

    gsl_rng *rng;
    gs_langevin_ctx events_ctx;                 ///< collisions' velocity updates (rng)
    gs_langevin_ctx block_ctx[GS_SWEEP_BLOCKS]; ///< the sweep's, one per block
    double *shift_x, *shift_y;                  ///< a sweep's mean-path corrections
    uint8_t *shift_wanted, *shift_clear;
    double shift_reach[GS_SWEEP_BLOCKS]; ///< each block's largest shift, |dx| + |dy|
    gs_workers *workers; ///< threads for the end of an epoch (NULL: this thread alone)
    gs_offers offers[GS_SWEEP_BLOCKS]; ///< the sweep's pair events, per block
    gs_sim_stats stats;
    int species_counts_complete; ///< stats' by-species counters cover the whole run
    /* Diagnostics: when set, called after every velocity step with the velocity held before it
       and the time d it was held; the stepped velocity is in p[i]. Never saved; the engine
       runs on one thread while it is set. */
    gs_step_observer on_step;
    void *on_step_arg;

    /* snapshot buffers */
    gs_frame view;
};

/* calendar.c */
gs_status gs_calendar_init(gs_calendar *cal, size_t n);
void gs_calendar_free(gs_calendar *cal);
void gs_calendar_set(gs_calendar *cal, const gs_event *events, uint32_t i);
void gs_calendar_remove(gs_calendar *cal, const gs_event *events, uint32_t i);
void gs_calendar_rebuild(gs_calendar *cal, const gs_event *events, size_t n, double horizon);
uint32_t gs_calendar_first(gs_calendar *cal, const gs_event *events);
uint32_t gs_calendar_next_guess(const gs_calendar *cal, uint32_t out[2]);
size_t gs_calendar_entries(const gs_calendar *cal, gs_calendar_slot *out);
int gs_calendar_restore(gs_calendar *cal, const gs_event *events, const gs_calendar_slot *entries,
                        size_t count, double horizon, double now);

/* neighbors.c */
gs_status gs_neighbors_init(gs_neighbors *nb, const gs_sim *sim);
void gs_neighbors_free(gs_neighbors *nb);
gs_status gs_neighbors_build_at(gs_neighbors *nb, const gs_sim *sim, const double *xs,
                                const double *ys);
int gs_neighbors_save(const gs_neighbors *nb, size_t n, FILE *out);
int gs_neighbors_load(gs_neighbors *nb, size_t n, FILE *in);
gs_status gs_neighbors_relist(gs_neighbors *nb, const gs_sim *sim, uint32_t i, double x, double y);
static inline const uint32_t *gs_neighbors_of(const gs_neighbors *nb, uint32_t i, uint32_t *count)
{
    *count = nb->count[i];
    return nb->list + (size_t)i * nb->cap;
}

/* langevin.c */
void gs_langevin_consts(gs_sim *sim);
double gs_drive_velocity(const gs_sim *sim, int species, double local_time);
void gs_langevin_update(gs_sim *sim, uint32_t i, double local_time);
int gs_langevin_sweep(gs_sim *sim, gs_langevin_ctx *ctx, uint32_t i, double local_time, double *dx,
                      double *dy);
void gs_langevin_ctx_reset(gs_langevin_ctx *ctx);
/* Forgets what every context remembers (step factors, drives), keeping its generator and
   counts. */
void gs_langevin_forget(gs_sim *sim);
void gs_langevin_start(gs_sim *sim);
gsl_rng *gs_sweep_rng_alloc(const gsl_rng_type *type);
void gs_sweep_rng_free(gsl_rng *rng);
double gs_drive_path(const gs_sim *sim, int species, double local_time);

/* predict.c */
double gs_predict_pair(const gs_sim *sim, uint32_t i, uint32_t j, double now);
void gs_predict_prefetch(const gs_sim *sim, uint32_t i);
void gs_predict_particle(gs_sim *sim, uint32_t i, double now);
void gs_predict_block(gs_sim *sim, gs_offers *offers, uint32_t lo, uint32_t hi, double now);
gs_status gs_predict_merge(gs_sim *sim, gs_offers *offers, int blocks);
gs_status gs_predict_all(gs_sim *sim, double now);

/* workers.c: helper threads that share a job's blocks with the caller. */
typedef void (*gs_block_fn)(void *arg, int stage, int block);
gs_status gs_workers_create(int threads, gs_workers **out);
void gs_workers_free(gs_workers *w);
void gs_workers_run(gs_workers *w, int stages, int blocks, gs_block_fn fn, void *arg);

/* spatial_order.c */
gs_status gs_spatial_order(gs_sim *sim, double at);

/* init.c */
gs_status gs_init_positions(gs_sim *sim, uint64_t seed);

/* engine.c */
void gs_engine_observe_steps(gs_sim *sim, gs_step_observer fn, void *arg);
gs_status gs_engine_alloc(gs_sim *sim, const gs_sim_def *def, size_t n);
gs_status gs_engine_prepare(gs_sim *sim);
gs_status gs_engine_start(gs_sim *sim);
double gs_engine_phase(const gs_sim *sim, double local_time);
void gs_engine_copy_references(gs_sim *sim);

#endif
