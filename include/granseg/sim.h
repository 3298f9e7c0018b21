/// The event-driven simulation core: inelastic hard disks of two species on a sinusoidally
/// driven tray with Langevin friction and noise between collisions (src/sim/README.md). It includes
/// no file-format or graphics header; the rest of the program sees it through gs_snapshot.
#ifndef GRANSEG_SIM_H
#define GRANSEG_SIM_H

#include <signal.h>
#include <stdint.h>
#include <stdio.h>

#include "granseg/params.h"
#include "granseg/snapshot.h"

/// The core's trajectory generation. Within one generation the same definition and seed give
/// the same trajectory bit for bit, on every build. A change to the core that moves any
/// particle differently (another event order, another rounding of an event time) starts the
/// next generation: the run store names a run by its definition and this generation
/// (gs_store_definition), so that it never serves, repairs or extends a run that another
/// core made. `tests/e2e/trajectory_generation.sh` holds each generation's reference digest
/// and fails when the trajectories change within one.
#define GS_SIM_TRAJECTORY_GENERATION 2

/// How and when velocities get their damping, drive and noise (`method.integrator`).
typedef enum gs_integrator {
    GS_INTEGRATOR_PAPER = 0,  ///< Euler-Maruyama increment since the last update (the paper's)
    GS_INTEGRATOR_EXACT = 1,  ///< exact Ornstein-Uhlenbeck step with the periodic drive
    GS_INTEGRATOR_SWEEP = 2,  ///< the exact step at the sweep instants only, none at collisions
    GS_INTEGRATOR_STRANG = 3, ///< sweep's steps centred on the sweeps: a symmetric splitting
    GS_INTEGRATOR_COUNT
} gs_integrator;

/// The preset name of an integrator ("paper", "exact", "sweep", "strang") and its one-paragraph
/// description: when velocities are stepped and by which rule. NULL for an unknown value.
const char *gs_integrator_name(gs_integrator integrator);
const char *gs_integrator_doc(gs_integrator integrator);

typedef enum gs_init_method {
    GS_INIT_PAPER = 0,   ///< reduced N/25 system compressed, equilibrated, tiled 5x5 mirrored
    GS_INIT_RANDOM = 1,  ///< random sequential placement in the whole tray
    GS_INIT_LATTICE = 2, ///< square lattice over the whole tray, species at random sites
    GS_INIT_FILE = 3,    ///< the last frame of an extended-XYZ trajectory
} gs_init_method;

typedef enum gs_mass_scaling {
    GS_MASS_CONSTANT = 0, ///< polydisperse radii, equal masses
    GS_MASS_AREA = 1,     ///< m ~ R^2 (flat disks)
    GS_MASS_VOLUME = 2,   ///< m ~ R^3 (spheres)
} gs_mass_scaling;

/// How the paper's noise strength sigma is read (`method.noise_reading`, src/sim/README.md):
/// `component` gives each velocity component the force noise sqrt(2) sigma dW, so the bath
/// variance per component is sigma^2 / (m gamma); `vector` reads the paper's
/// <eta(t) . eta(t')> = 2 sigma^2 delta(t - t') as a dot product over both components, so
/// each component carries half of it, sigma dW, and the bath variance per component is
/// sigma^2 / (2 m gamma).
typedef enum gs_noise_reading {
    GS_NOISE_COMPONENT,
    GS_NOISE_VECTOR,
} gs_noise_reading;

/// The preset name of a noise reading ("component", "vector").
const char *gs_noise_reading_name(gs_noise_reading reading);

/// One species' parameters (the table in src/sim/README.md).
typedef struct gs_species_def {
    double mass;       ///< [kg]
    double radius;     ///< [m]
    double gamma;      ///< linear damping [kg/s]
    double sigma_x;    ///< noise strength, x [kg m / s^1.5]
    double sigma_y;    ///< noise strength, y
    int driven;        ///< whether the tray drags this species
    double poly_width; ///< relative standard deviation of the radius (0: monodisperse)
    int poly_mass;     ///< gs_mass_scaling for polydisperse radii
} gs_species_def;

/// Everything that fixes the dynamics and the initial condition.
typedef struct gs_sim_def {
    double lx, ly;    ///< tray size [m]
    long n_c, n_p;    ///< particle numbers; n_p < 0 means "from compacity"
    double compacity; ///< used when n_p < 0
    gs_species_def species[GS_SPECIES_COUNT];
    double r_cc, r_cp, r_pp, r_cw, r_pw; ///< restitution coefficients
    double tray_amplitude;               ///< displacement amplitude A [m]
    double tray_frequency;               ///< f [Hz]; w = 2 pi f
    double end_wall_amplitude;           ///< A1 [m]; < 0 means A/10
    int integrator;                      ///< gs_integrator
    double update_fraction;              ///< t_minupdate / min(tau)
    double tc;                           ///< tc-model time t_tcolmin [s]; 0 disables the tc model
    double skin;     ///< neighbour-list skin / smallest radius; 0: from the system (resolve)
    long threads;    ///< threads for the end of each update interval (0: one per core this
                     ///< process may run on, gs_sim_cores_available); results do not depend
                     ///< on it
    int init_method; ///< gs_init_method
    char init_file[GS_PARAM_STRING_MAX];
    double velocity_rms;     ///< initial rms per component [m/s]; < 0: each species' bath
    long init_equilibrate;   ///< collisions per particle to equilibrate the reduced system
    double stall_collisions; ///< collisions per particle within one update interval that
                             ///< count as inelastic collapse
    int noise_reading;       ///< gs_noise_reading
} gs_sim_def;

/// The paper's standard full-size system (src/sim/README.md) with N_p = 4800 (C = 0.446).
gs_sim_def gs_sim_def_default(void);

/// Preset keys of [system], [c], [p], [restitution], [tray], [method], [init].
extern const gs_param gs_sim_params[];
extern const size_t gs_sim_param_count;

/// Fills derived values (n_p from compacity, A1 = A/10) and checks the definition: positive
/// masses and radii, restitutions in [0,1], a compacity that fits, radii within
/// GS_SIM_MAX_RADIUS_RATIO of each other, a tray whose placement lattice fits in memory, and
/// for `init.method = lattice` with monodisperse species a lattice that holds every disk.
/// Messages name the keys.
gs_status gs_sim_def_resolve(gs_sim_def *def);

/// The most sites (cells) the initial placement's lattice or grid of `n` disks may have:
/// 2^27 (1 GiB of site indices) and 4 a disk besides. gs_sim_def_resolve refuses a tray that
/// holds more largest-disk diameters squared than that; the placement checks it again.
double gs_sim_placement_site_limit(size_t n);

/// The largest ratio of two radii in one system: a definition whose largest and smallest
/// disks differ by more is refused (gs_sim_def_resolve).
#define GS_SIM_MAX_RADIUS_RATIO 100.0

/// Compacity C = (N_c pi R_c^2 + N_p pi R_p^2) / (Lx Ly) of a resolved definition.
double gs_sim_def_compacity(const gs_sim_def *def);

/// tau = m / gamma of a species [s] (INFINITY when gamma = 0).
double gs_sim_def_tau(const gs_sim_def *def, gs_species s);

/// The share of sigma^2 each velocity component's noise force carries in the definition's
/// noise reading, relative to sqrt(2) sigma dW: 1 (`component`) or 1/2 (`vector`).
double gs_sim_def_noise_share(const gs_sim_def *def);

/// The bath's stationary velocity variance per component [m^2/s^2] of a species with the tray
/// still: sigma^2 / (m gamma) in the `component` noise reading, sigma^2 / (2 m gamma) in the
/// `vector` one (src/sim/README.md); 0 when gamma = 0. axis 0 is x, 1 is y.
double gs_sim_def_bath_variance(const gs_sim_def *def, gs_species s, int axis);

/// The interval between update sweeps, t_minupdate / 2 [s].
double gs_sim_def_sweep_interval(const gs_sim_def *def);

/// Indices of gs_sim_stats.pair_by_species: the sum of the two partners' gs_species.
typedef enum gs_species_pair {
    GS_PAIR_CC = 0, ///< c-c
    GS_PAIR_CP = 1, ///< c-p
    GS_PAIR_PP = 2, ///< p-p
    GS_PAIR_COUNT = 3
} gs_species_pair;

/// Counters since the start of the run.
typedef struct gs_sim_stats {
    uint64_t pair_collisions;
    uint64_t wall_collisions;
    uint64_t events; ///< every processed calendar entry, stale ones included
    uint64_t velocity_updates;
    uint64_t list_rebuilds;
    double virial; ///< sum over pair collisions of r_ij . dp_i [J]
    /// pair_collisions split by gs_species_pair; they sum to pair_collisions when
    /// gs_sim_species_counts_complete says so
    uint64_t pair_by_species[GS_PAIR_COUNT];
    /// wall_collisions split by the species of the disk (GS_SPECIES_C, GS_SPECIES_P)
    uint64_t wall_by_species[GS_SPECIES_COUNT];
} gs_sim_stats;

typedef struct gs_sim gs_sim;

/// The cores this process may run on (its CPU affinity mask, at least 1): the thread count of
/// a definition with `threads = 0`.
long gs_sim_cores_available(void);

/// Builds the initial condition of a resolved definition and returns a simulation at t = 0.
gs_status gs_sim_create(const gs_sim_def *def, uint64_t seed, gs_sim **out);

/// As gs_sim_create, with the stop flag (gs_sim_set_stop_flag) set before the initial condition
/// is built: the placement, the compression and the equilibration read it too, at least every
/// few milliseconds of wall time, and return GS_ERR_INTERRUPTED (no simulation) soon after it
/// reads non-zero. The simulation returned keeps the flag.
gs_status gs_sim_create_stoppable(const gs_sim_def *def, uint64_t seed,
                                  const volatile sig_atomic_t *stop, gs_sim **out);

/// Builds a simulation from given positions and velocities (species, radius and mass per
/// particle are taken from `start`); used for `init.method = file` and by tests.
gs_status gs_sim_create_from(const gs_sim_def *def, uint64_t seed, const gs_snapshot *start,
                             gs_sim **out);

/// Advances to simulated time `t_end` (>= the current time) exactly: every event before it is
/// processed, and the state then is what gs_sim_snapshot reads. Where the sim stops does not
/// change its trajectory.
/// Returns GS_ERR_INTERRUPTED, with the state whole at the time of the last event processed, as
/// soon as the stop flag (gs_sim_set_stop_flag) reads non-zero: it is read before every event and
/// every epoch, so that a stop takes effect within microseconds of wall time whatever the
/// physics does.
gs_status gs_sim_advance(gs_sim *sim, double t_end);

/// A flag that a signal handler sets to stop gs_sim_advance early (NULL: none). The simulation
/// only reads it.
void gs_sim_set_stop_flag(gs_sim *sim, const volatile sig_atomic_t *flag);

/// Fills `snap` with a view of the state at the current time (arrays owned by the sim, valid
/// until the next call into it). Particles keep their order from creation.
gs_status gs_sim_snapshot(gs_sim *sim, gs_snapshot *snap);

/// The current simulated time [s].
double gs_sim_time(const gs_sim *sim);

/// Counters since t = 0.
gs_sim_stats gs_sim_stats_get(const gs_sim *sim);

/// Whether the by-species counters of gs_sim_stats cover the whole run since t = 0: 1 for a
/// simulation created here or restored from a checkpoint that holds them, 0 for one restored
/// from a checkpoint layout without them (GSSMCHK3, GSSMCHK2), whose split counts start at 0
/// at the resume while pair_collisions and wall_collisions go on from the saved totals.
int gs_sim_species_counts_complete(const gs_sim *sim);

/// Verifies the state: finite numbers, every particle inside the tray, and no pair
/// overlapping by more than `tolerance` times the smaller radius.
gs_status gs_sim_check(gs_sim *sim, double tolerance);

/// Writes the complete state, random-number generator included, so that gs_sim_load continues
/// bit for bit.
gs_status gs_sim_save(const gs_sim *sim, FILE *out);

/// Restores a state written by gs_sim_save for the same definition.
gs_status gs_sim_load(const gs_sim_def *def, FILE *in, gs_sim **out);

void gs_sim_free(gs_sim *sim);

#endif
