#include <math.h>
#include <stddef.h>
#include <stdio.h>

#include "granseg/sim.h"

static const char *const integrators[] = {"paper", "exact", "sweep", "strang", NULL};
static const char *const init_methods[] = {"paper", "random", "lattice", "file", NULL};
static const char *const mass_scalings[] = {"constant", "area", "volume", NULL};
static const char *const noise_readings[] = {"component", "vector", NULL};

const char *gs_noise_reading_name(gs_noise_reading reading)
{
    return reading >= GS_NOISE_COMPONENT && reading <= GS_NOISE_VECTOR ? noise_readings[reading]
                                                                       : "?";
}

gs_sim_def gs_sim_def_default(void)
{
    gs_sim_def d = {
        .lx = 0.18,
        .ly = 0.09,
        .n_c = 1600,
        .n_p = 4800,
        .compacity = 0.0,
        .species =
            {
                [GS_SPECIES_C] = {.mass = 1.68e-5,
                                  .radius = 7.5e-4,
                                  .gamma = 4.3636e-6,
                                  .sigma_x = 8.1819e-8,
                                  .sigma_y = 8.1819e-8,
                                  .driven = 1,
                                  .poly_mass = GS_MASS_VOLUME},
                [GS_SPECIES_P] = {.mass = 5.2e-7,
                                  .radius = 5.4e-4,
                                  .gamma = 1.0e-5,
                                  .sigma_x = 1.0e-7,
                                  .sigma_y = 1.0e-7,
                                  .driven = 1,
                                  .poly_mass = GS_MASS_VOLUME},
            },
        .r_cc = 0.9,
        .r_cp = 0.2,
        .r_pp = 0.1,
        .r_cw = 0.9,
        .r_pw = 0.2,
        .tray_amplitude = 1.74e-3,
        .tray_frequency = 12.0,
        .end_wall_amplitude = -1.0,
        .integrator = GS_INTEGRATOR_EXACT,
        .update_fraction = 0.01,
        .tc = 5e-5,
        .skin = 0.8,
        .threads = 1,
        .init_method = GS_INIT_PAPER,
        .velocity_rms = -1.0,
        .init_equilibrate = 50,
        .stall_collisions = 1e4,
        .noise_reading = GS_NOISE_COMPONENT,
    };
    return d;
}

#define SP(sp, field)                                                                              \
    (offsetof(gs_sim_def, species) + (sp) * sizeof(gs_species_def) +                               \
     offsetof(gs_species_def, field))
/* clang-format off */
#define SPECIES_KEYS(name, sp)                                                                     \
    {name, "mass", GS_PARAM_DOUBLE, SP(sp, mass), 1e-300, 1e300, NULL, "mass [kg]"},               \
        {name, "radius", GS_PARAM_DOUBLE, SP(sp, radius), 1e-300, 1e300, NULL, "radius [m]"},      \
        {name, "gamma", GS_PARAM_DOUBLE, SP(sp, gamma), 0, 1e300, NULL, "damping [kg/s]"},         \
        {name, "sigma_x", GS_PARAM_DOUBLE, SP(sp, sigma_x), 0, 1e300, NULL,                        \
         "noise amplitude x [kg m s^-3/2]"},                                                       \
        {name, "sigma_y", GS_PARAM_DOUBLE, SP(sp, sigma_y), 0, 1e300, NULL,                        \
         "noise amplitude y [kg m s^-3/2]"},                                                       \
        {name, "driven", GS_PARAM_BOOL, SP(sp, driven), 1, 0, NULL, "dragged by the tray"},        \
        {name, "polydispersity",           GS_PARAM_DOUBLE, SP(sp, poly_width), 0, 0.3,            \
         NULL, "relative sd of the radius"},                                                       \
    {                                                                                              \
        name, "poly_mass", GS_PARAM_CHOICE, SP(sp, poly_mass), 1, 0, mass_scalings,                \
            "how mass scales with a polydisperse radius"                                           \
    }
/* clang-format on */

#define F(field) offsetof(gs_sim_def, field)
const gs_param gs_sim_params[] = {
    {"system", "lx", GS_PARAM_DOUBLE, F(lx), 1e-300, 1e300, NULL, "tray length [m]"},
    {"system", "ly", GS_PARAM_DOUBLE, F(ly), 1e-300, 1e300, NULL, "tray width [m]"},
    {"system", "n_c", GS_PARAM_INT, F(n_c), 0, 1e8, NULL, "number of c particles"},
    {"system", "n_p", GS_PARAM_INT, F(n_p), -1, 1e8, NULL, "number of p particles (-1: from C)"},
    {"system", "compacity", GS_PARAM_DOUBLE, F(compacity), 0, 1, NULL,
     "area fraction C, sets n_p when n_p is not given"},
    SPECIES_KEYS("c", GS_SPECIES_C),
    SPECIES_KEYS("p", GS_SPECIES_P),
    {"restitution", "cc", GS_PARAM_DOUBLE, F(r_cc), 0, 1, NULL, "c-c restitution"},
    {"restitution", "cp", GS_PARAM_DOUBLE, F(r_cp), 0, 1, NULL, "c-p restitution"},
    {"restitution", "pp", GS_PARAM_DOUBLE, F(r_pp), 0, 1, NULL, "p-p restitution"},
    {"restitution", "cw", GS_PARAM_DOUBLE, F(r_cw), 0, 1, NULL, "c-wall restitution"},
    {"restitution", "pw", GS_PARAM_DOUBLE, F(r_pw), 0, 1, NULL, "p-wall restitution"},
    {"tray", "amplitude", GS_PARAM_DOUBLE, F(tray_amplitude), 0, 1e300, NULL,
     "displacement amplitude A [m]"},
    {"tray", "frequency", GS_PARAM_DOUBLE, F(tray_frequency), 0, 1e300, NULL, "frequency [Hz]"},
    {"tray", "end_wall_amplitude", GS_PARAM_DOUBLE, F(end_wall_amplitude), -1, 1e300, NULL,
     "end-wall amplitude A1 [m] (-1: A/10)"},
    {"method", "integrator", GS_PARAM_CHOICE, F(integrator), 1, 0, integrators,
     "velocity update: paper (Euler step at collisions and sweeps), exact (exact step, same "
     "times), sweep (exact step at every sweep only: no drift at coarse intervals), strang "
     "(sweep's "
     "steps centred on the sweeps: half steps around each epoch's flight, second order)"},
    {"method", "update_fraction", GS_PARAM_DOUBLE, F(update_fraction), 1e-6, 10, NULL,
     "t_minupdate / min(tau)"},
    {"method", "noise_reading", GS_PARAM_CHOICE, F(noise_reading), 1, 0, noise_readings,
     "how sigma is read: component (sqrt(2) sigma dW per component, bath variance "
     "sigma^2/(m gamma) per component) or vector (the paper's <eta . eta'> = 2 sigma^2 delta as a "
     "dot product: sigma dW per component, bath variance sigma^2/(2 m gamma))"},
    {"method", "tc", GS_PARAM_DOUBLE, F(tc), 0, 1, NULL, "tc-model time [s] (0: off)"},
    {"method", "skin", GS_PARAM_DOUBLE, F(skin), 0, 10, NULL,
     "neighbour-list skin / smallest radius (0: from the density and the mean free path)"},
    {"method", "threads", GS_PARAM_INT, F(threads), 0, 64, NULL,
     "threads for the update sweep and predictions (0: one per core the process may run on; "
     "in granseg batch and paper, the process's share of --cores); the results are the same "
     "for any count"},
    {"method", "stall_collisions", GS_PARAM_DOUBLE, F(stall_collisions), 1, 1e12, NULL,
     "collisions per particle per sweep that count as inelastic collapse"},
    {"init", "method", GS_PARAM_CHOICE, F(init_method), 1, 0, init_methods, "initial condition"},
    {"init", "file", GS_PARAM_STRING, F(init_file), 1, 0, NULL, "trajectory for method = file"},
    {"init", "velocity_rms", GS_PARAM_DOUBLE, F(velocity_rms), -1, 1e300, NULL,
     "initial rms velocity per component [m/s] (-1: bath value)"},
    {"init", "equilibrate", GS_PARAM_INT, F(init_equilibrate), 0, 1e6, NULL,
     "collisions per particle equilibrating the reduced system"},
};
const size_t gs_sim_param_count = sizeof gs_sim_params / sizeof gs_sim_params[0];

double gs_sim_def_compacity(const gs_sim_def *d)
{
    double rc = d->species[GS_SPECIES_C].radius, rp = d->species[GS_SPECIES_P].radius;
    return ((double)d->n_c * M_PI * rc * rc + (double)d->n_p * M_PI * rp * rp) / (d->lx * d->ly);
}

double gs_sim_def_tau(const gs_sim_def *d, gs_species s)
{
    const gs_species_def *sp = &d->species[s];
    return sp->gamma > 0 ? sp->mass / sp->gamma : INFINITY;
}

double gs_sim_def_noise_share(const gs_sim_def *d)
{
    return d->noise_reading == GS_NOISE_VECTOR ? 0.5 : 1.0;
}

double gs_sim_def_bath_variance(const gs_sim_def *d, gs_species s, int axis)
{
    const gs_species_def *sp = &d->species[s];
    double sigma = axis ? sp->sigma_y : sp->sigma_x;
    /* the share is 1 or 1/2, so the product is exact and the component reading's variance has
       the bits it had before the key existed */
    return sp->gamma > 0 ? gs_sim_def_noise_share(d) * sigma * sigma / (sp->mass * sp->gamma) : 0;
}

double gs_sim_def_sweep_interval(const gs_sim_def *d)
{
    double tau = fmin(d->n_c ? gs_sim_def_tau(d, GS_SPECIES_C) : INFINITY,
                      d->n_p ? gs_sim_def_tau(d, GS_SPECIES_P) : INFINITY);
    /* The drive period is a time scale too: with only the slow c's present, min(tau) alone
       would give a few updates per period. With both species the paper's value (0.01 tau_p)
       is unchanged, since tau_p < 1/f. Without damping the update only feeds noise in, and the
       period (or 0.1 s without a drive) sets how finely it is sampled. */
    int drive = d->tray_amplitude > 0 && d->tray_frequency > 0 &&
                ((d->n_c && d->species[GS_SPECIES_C].driven) ||
                 (d->n_p && d->species[GS_SPECIES_P].driven));
    if (drive)
        tau = fmin(tau, 1.0 / d->tray_frequency);
    if (isinf(tau))
        tau = 0.1;
    return 0.5 * d->update_fraction * tau;
}

double gs_sim_placement_site_limit(size_t n)
{
    return 134217728.0 + 4.0 * (double)n;
}

/* What the start needs of the sizes, checked before anything runs: a start that cannot be
   placed would otherwise try for ever. The radii span what polydisperse draws reach (they are
   cut at two standard deviations). */
static gs_status check_placement(const gs_sim_def *d, const char *const names[2])
{
    double rmax = 0, rmin = INFINITY;
    int smax = 0, smin = 0, mono = 1;
    size_t n = (size_t)d->n_c + (size_t)d->n_p;
    for (int s = 0; s < GS_SPECIES_COUNT; s++) {
        const gs_species_def *sp = &d->species[s];
        if ((s == GS_SPECIES_C ? d->n_c : d->n_p) <= 0)
            continue;
        double hi = sp->radius * (1 + 2 * sp->poly_width),
               lo = sp->radius * (1 - 2 * sp->poly_width);
        if (hi > rmax) {
            rmax = hi;
            smax = s;
        }
        if (lo < rmin) {
            rmin = lo;
            smin = s;
        }
        mono &= sp->poly_width == 0;
    }
    /* The neighbour lists reach method.skin times the smallest radius beyond each disk: past
       this ratio a large disk would rebuild its list after moving a vanishing part of its own
       size, and a start would not end in any time. */
    if (rmax > GS_SIM_MAX_RADIUS_RATIO * rmin)
        return gs_error(GS_ERR_INVALID,
                        "[%s] radius = %g m and [%s] radius = %g m make disks that differ by a "
                        "factor of %.4g, more than the %g one simulation takes",
                        names[smax], d->species[smax].radius, names[smin], d->species[smin].radius,
                        rmax / rmin, GS_SIM_MAX_RADIUS_RATIO);
    double sites = floor(d->lx / (2 * rmax)) * floor(d->ly / (2 * rmax));
    if (sites > gs_sim_placement_site_limit(n))
        return gs_error(GS_ERR_INVALID,
                        "[system] lx = %g m and ly = %g m hold %.4g squares as wide as a %s "
                        "disk ([%s] radius = %g m): the initial placement's lattice would need "
                        "more sites than the %.4g that fit in memory; use a smaller tray or "
                        "larger disks",
                        d->lx, d->ly, sites, names[smax], names[smax], d->species[smax].radius,
                        gs_sim_placement_site_limit(n));
    /* the lattice start's own test (src/sim/init.c), exact for monodisperse disks */
    double spacing = 2 * rmax * 1.0001;
    if (d->init_method == GS_INIT_LATTICE && mono &&
        floor(d->lx / spacing) * floor(d->ly / spacing) < (double)n)
        return gs_error(GS_ERR_INVALID,
                        "[init] method = lattice: %zu disks do not fit on a square lattice in "
                        "the tray (compacity %.4g); use [init] method = paper",
                        n, gs_sim_def_compacity(d));
    return GS_OK;
}

/* Auto skins stay within what the key itself takes. */
#define SKIN_MIN 1e-3
#define SKIN_MAX 10.0

/* The neighbour-list skin of [method] skin = 0, in units of the smallest radius, from the
   mean contact distance sigma = 2 <R> and the Enskog mean free path of hard disks,
   lambda = 1 / (2 sqrt 2 rho sigma g(sigma)), with Henderson's contact value
   g = (1 - 7 C / 16) / (1 - C)^2: skin = sigma min(1.5, 1.5 (lambda / sigma)^(1/4)).
   A wider skin trades re-lists (one per flight of half a skin) for neighbours (each one timed
   at every prediction, growing as (sigma + skin)^2). In a gas a disk flies lambda between
   collisions and the best skin reaches its ceiling of 1.5 sigma, where the growing rows cost
   more than the re-lists saved; in a dense fluid a caged disk travels a small part of its
   flight path, re-lists far less often than its flights would suggest, and the best skin
   shrinks only slowly with lambda (tests/bench/README.md gives the scan the rule follows). */
static double skin_from_system(const gs_sim_def *d, double rmin)
{
    double n = (double)(d->n_c + d->n_p);
    double rmean = ((double)d->n_c * d->species[GS_SPECIES_C].radius +
                    (double)d->n_p * d->species[GS_SPECIES_P].radius) /
                   n;
    double sigma = 2 * rmean, rho = n / (d->lx * d->ly), c = d->compacity;
    double g = (1 - 7 * c / 16) / ((1 - c) * (1 - c));
    double lambda = 1 / (2 * M_SQRT2 * rho * sigma * g);
    double skin = sigma * fmin(1.5, 1.5 * pow(lambda / sigma, 0.25)) / rmin;
    return fmin(SKIN_MAX, fmax(SKIN_MIN, skin));
}

/* Densest packing of the disks, a generous bound: a compacity beyond it cannot be placed. */
#define GS_MAX_COMPACITY 0.9069

gs_status gs_sim_def_resolve(gs_sim_def *d)
{
    const char *names[] = {"c", "p"};
    for (int s = 0; s < GS_SPECIES_COUNT; s++) {
        const gs_species_def *sp = &d->species[s];
        if (!(sp->mass > 0))
            return gs_error(GS_ERR_INVALID, "[%s] mass must be > 0 (got %g)", names[s], sp->mass);
        if (!(sp->radius > 0))
            return gs_error(GS_ERR_INVALID, "[%s] radius must be > 0 (got %g)", names[s],
                            sp->radius);
        if (sp->gamma < 0 || sp->sigma_x < 0 || sp->sigma_y < 0)
            return gs_error(GS_ERR_INVALID, "[%s] gamma and sigma must be >= 0", names[s]);
    }
    if (!(d->lx > 0 && d->ly > 0))
        return gs_error(GS_ERR_INVALID, "[system] lx and ly must be > 0");
    if (d->n_p < 0) {
        if (!(d->compacity > 0))
            return gs_error(GS_ERR_INVALID, "[system] give n_p or compacity");
        double rc = d->species[GS_SPECIES_C].radius, rp = d->species[GS_SPECIES_P].radius;
        double free_area = d->compacity * d->lx * d->ly - (double)d->n_c * M_PI * rc * rc;
        if (free_area < 0)
            return gs_error(
                GS_ERR_INVALID, "[system] compacity %g is below that of the %ld c's alone (%g)",
                d->compacity, d->n_c, (double)d->n_c * M_PI * rc * rc / (d->lx * d->ly));
        d->n_p = lround(free_area / (M_PI * rp * rp));
    }
    if (d->n_c + d->n_p == 0)
        return gs_error(GS_ERR_INVALID, "[system] n_c + n_p is 0: nothing to simulate");
    double c = gs_sim_def_compacity(d);
    d->compacity = c;
    if (c > GS_MAX_COMPACITY)
        return gs_error(GS_ERR_INVALID,
                        "[system] compacity %.4g is beyond what fits in the tray (hexagonal "
                        "packing %.4g)",
                        c, GS_MAX_COMPACITY);
    for (int s = 0; s < GS_SPECIES_COUNT; s++) {
        double diameter = 2 * d->species[s].radius * (1 + 3 * d->species[s].poly_width);
        long n = s == GS_SPECIES_C ? d->n_c : d->n_p;
        if (n > 0 && (diameter >= d->lx || diameter >= d->ly))
            return gs_error(GS_ERR_INVALID, "[system] the tray is narrower than a %s disk",
                            names[s]);
    }
    gs_status s = check_placement(d, names);
    if (s)
        return s;
    /* The Euler factor 1 - d/tau of the paper's step changes sign beyond d = tau and grows
       without bound past 2 tau; every update interval d is at most t_minupdate =
       update_fraction * min(tau), so refuse before that. */
    if (d->integrator == GS_INTEGRATOR_PAPER && d->update_fraction > 1)
        return gs_error(GS_ERR_INVALID,
                        "[method] update_fraction %g > 1 with integrator = paper: its Euler step "
                        "is unstable when the update interval exceeds tau; use integrator = "
                        "exact, sweep or strang, or update_fraction <= 1",
                        d->update_fraction);
    if (d->end_wall_amplitude < 0)
        d->end_wall_amplitude = d->tray_amplitude / 10.0;
    if (d->skin > 0 && d->skin < SKIN_MIN)
        return gs_error(GS_ERR_INVALID,
                        "[method] skin = %g: give 0 (from the system) or at least %g of the "
                        "smallest radius",
                        d->skin, SKIN_MIN);
    if (d->skin == 0) {
        double rmin = INFINITY;
        for (int k = 0; k < GS_SPECIES_COUNT; k++)
            if ((k == GS_SPECIES_C ? d->n_c : d->n_p) > 0)
                rmin = fmin(rmin, d->species[k].radius);
        d->skin = skin_from_system(d, rmin);
    }
    if (d->init_method == GS_INIT_FILE && d->init_file[0] == '\0')
        return gs_error(GS_ERR_INVALID, "[init] method = file needs [init] file");
    return GS_OK;
}
