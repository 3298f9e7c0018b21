/* Velocity updates between collisions: m dv = -gamma (v - u(t)) dt + sqrt(2) sigma dW with
   u(t) = U sin(w t) on driven species (src/sim/README.md). Positions move in straight lines between
   events; velocities change only here and in collisions. */
#include <gsl/gsl_randist.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/engine.h"

void gs_langevin_consts(gs_sim *sim)
{
    const gs_sim_def *d = &sim->def;
    sim->omega = 2 * M_PI * d->tray_frequency;
    sim->tray_speed = d->tray_amplitude * sim->omega;
    sim->wall_speed = d->end_wall_amplitude * sim->omega;
    sim->needs_update = 0;
    sim->scheme = &gs_integrator_schemes[d->integrator];
    for (int s = 0; s < GS_SPECIES_COUNT; s++) {
        const gs_species_def *sp = &d->species[s];
        gs_species_consts *c = &sim->sc[s];
        c->damped = sp->gamma > 0;
        c->noisy = sp->sigma_x > 0 || sp->sigma_y > 0;
        c->driven = sp->driven && c->damped && sim->tray_speed != 0;
        c->tau = c->damped ? sp->mass / sp->gamma : INFINITY;
        c->inv_tau = c->damped ? sp->gamma / sp->mass : 0;
        c->bath_var_x = gs_sim_def_bath_variance(d, (gs_species)s, 0);
        c->bath_var_y = gs_sim_def_bath_variance(d, (gs_species)s, 1);
        double share = gs_sim_def_noise_share(d);
        c->euler_noise_x = 2 * share * sp->sigma_x * sp->sigma_x / (sp->mass * sp->mass);
        c->euler_noise_y = 2 * share * sp->sigma_y * sp->sigma_y / (sp->mass * sp->mass);
        c->bath_sd_x = sqrt(c->bath_var_x);
        c->bath_sd_y = sqrt(c->bath_var_y);
        c->euler_sd_x = sqrt(c->euler_noise_x);
        c->euler_sd_y = sqrt(c->euler_noise_y);
        double wt = sim->omega * c->tau;
        c->drive_lag = c->driven ? wt : 0;
        c->drive_gain = c->driven ? sim->tray_speed / (1 + wt * wt) : 0;
        c->restitution_wall = s == GS_SPECIES_C ? d->r_cw : d->r_pw;
        sim->needs_update |= c->damped || c->noisy;
    }
}

/* sin and cos of the tray phase at epoch-local time t, by the angle sum from the epoch start:
   within an epoch w t is small, and short series of sin and cos are exact to the last bit
   there (the first term dropped is below 1e-20 for w t < 0.05), while libm's sin and cos cost
   far more. Pure, so that both cores may call it during a sweep. */
static void tray_trig(const gs_sim *sim, double t, double *sn, double *cs)
{
    if (t == 0) { /* a sweep: every particle at the epoch start */
        *sn = sim->epoch_sin;
        *cs = sim->epoch_cos;
        return;
    }
    double a = sim->omega * t;
    if (!(fabs(a) < 0.05)) {
        double phase = sim->phase0 + a;
        *sn = sin(phase);
        *cs = cos(phase);
        return;
    }
    double a2 = a * a;
    double sin_a = a * (1 - a2 / 6 * (1 - a2 / 20 * (1 - a2 / 42 * (1 - a2 / 72))));
    double cos_a = 1 - a2 / 2 * (1 - a2 / 12 * (1 - a2 / 30 * (1 - a2 / 56 * (1 - a2 / 90))));
    *sn = sim->epoch_sin * cos_a + sim->epoch_cos * sin_a;
    *cs = sim->epoch_cos * cos_a - sim->epoch_sin * sin_a;
}

/* v_p and X_p of a species at epoch-local time t, from one sin/cos of the tray phase; 0 for
   species the tray does not drive. */
static void drive_at(const gs_sim *sim, int species, double t, double *vp, double *xp)
{
    const gs_species_consts *c = &sim->sc[species];
    *vp = *xp = 0;
    if (!c->driven)
        return;
    double sn, cs;
    tray_trig(sim, t, &sn, &cs);
    *vp = c->drive_gain * (sn - c->drive_lag * cs);
    *xp = c->drive_gain / sim->omega * (-cs - c->drive_lag * sn);
}

/* The velocity a noiseless particle settles to on the driven tray, at epoch-local time t:
   v_p = U (sin wt - w tau cos wt) / (1 + w^2 tau^2). */
double gs_drive_velocity(const gs_sim *sim, int species, double t)
{
    double vp, xp;
    drive_at(sim, species, t, &vp, &xp);
    return vp;
}

/* X_p, the integral of v_p: the path of a noiseless particle settled on the tray. */
double gs_drive_path(const gs_sim *sim, int species, double t)
{
    double vp, xp;
    drive_at(sim, species, t, &vp, &xp);
    return xp;
}

/* drive_at through the context's memo: the same numbers, bit for bit, as drive_at gives (a
   pure function of the species, the epoch's phase and t). */
static void drive_at_memo(const gs_sim *sim, gs_langevin_ctx *ctx, int species, double t,
                          double *vp, double *xp)
{
    if (!sim->sc[species].driven) { /* nothing to remember */
        *vp = *xp = 0;
        return;
    }
    gs_drive_memo *m = &ctx->drive[species][t != 0];
    if (m->epoch != sim->epoch_index || m->t != t) {
        drive_at(sim, species, t, &m->vp, &m->xp);
        m->epoch = sim->epoch_index;
        m->t = t;
    }
    *vp = m->vp;
    *xp = m->xp;
}

static double tray_velocity(const gs_sim *sim, int species, double t)
{
    if (!sim->sc[species].driven)
        return 0;
    double sn, cs;
    tray_trig(sim, t, &sn, &cs);
    return sim->tray_speed * sn;
}

/* e^{-x} - 1 for the small x = d / tau of one update (d at most two sweep intervals, so x is
   about update_fraction at most): the series to x^9, within 1.4 ulp of expm1 for x < 0.05, in
   Estrin's form (four dependent steps instead of Horner's nine: every collision needs a fresh
   one, for its own d). */
static double expm1_neg(double x)
{
    if (!(x < 0.05))
        return expm1(-x);
    double y = -x, y2 = y * y, y4 = y2 * y2;
    double a = (1.0 + y * (1.0 / 2)) + y2 * ((1.0 / 6) + y * (1.0 / 24));
    double b = ((1.0 / 120) + y * (1.0 / 720)) + y2 * ((1.0 / 5040) + y * (1.0 / 40320));
    return y * (a + y4 * (b + y4 * (1.0 / 362880)));
}

/* The factors of an exact step over d; a sweep steps most particles of a species over the
   same d (one sweep interval), so the last ones are kept per species in the context. */
static const gs_step_factors *step_factors(gs_langevin_ctx *ctx, const gs_species_consts *c,
                                           int species, double d)
{
    gs_step_factors *f = &ctx->factors[species];
    if (f->d == d)
        return f;
    f->d = d;
    if (c->damped) {
        double em1 = expm1_neg(d * c->inv_tau);
        f->decay = 1 + em1;
        /* 1 - e^{-2x} = -(e^{-x} - 1)(e^{-x} + 1) */
        double root = sqrt(-em1 * (2 + em1)); /* one root serves both components */
        f->noise_x = c->bath_sd_x * root;
        f->noise_y = c->bath_sd_y * root;
        f->relax = c->tau * -em1;
        double x = 0.5 * d * c->inv_tau;
        f->hold = x > 0 ? sqrt(tanh(x) / x) : 1;
    } else {
        f->decay = 1;
        double root = sqrt(d);
        f->noise_x = c->euler_sd_x * root;
        f->noise_y = c->euler_sd_y * root;
        f->relax = d;
        f->hold = 1;
    }
    return f;
}

/* The exact step: v - v_p relaxes as an Ornstein-Uhlenbeck process, so over any interval d
   its mean decays by e^{-d/tau} and it gains Gaussian noise of variance
   sigma^2/(m gamma) (1 - e^{-2d/tau}). Exact for every d, so a coarse sweep loses accuracy only
   through the straight-line flights, never through the velocity statistics. */
static void exact_step(gs_sim *sim, gs_langevin_ctx *ctx, uint32_t i, double d, double t)
{
    int species = sim->species[i];
    const gs_species_consts *c = &sim->sc[species];
    const gs_step_factors *f = step_factors(ctx, c, species, d);
    double vp, xp;
    drive_at_memo(sim, ctx, species, t, &vp, &xp);
    double vx = vp + (sim->p[i].vx - sim->drive_last[i]) * f->decay;
    double vy = sim->p[i].vy * f->decay;
    if (c->noisy) {
        vx += f->noise_x * gsl_ran_gaussian_ziggurat(ctx->rng, 1.0);
        vy += f->noise_y * gsl_ran_gaussian_ziggurat(ctx->rng, 1.0);
    }
    sim->p[i].vx = vx;
    sim->p[i].vy = vy;
    sim->drive_last[i] = vp;
    sim->drive_path[i] = xp;
}

/* The paper's step: the Euler-Maruyama increment over the time since the last update, with
   the tray velocity taken at the start of the interval. drive_last holds u(t_last) here. */
static void paper_step(gs_sim *sim, gs_langevin_ctx *ctx, uint32_t i, double d, double t)
{
    const gs_species_consts *c = &sim->sc[sim->species[i]];
    double vx = sim->p[i].vx, vy = sim->p[i].vy;
    vx -= (vx - sim->drive_last[i]) * d * c->inv_tau;
    vy -= vy * d * c->inv_tau;
    if (c->noisy) {
        double root = sqrt(d);
        vx += c->euler_sd_x * root * gsl_ran_gaussian_ziggurat(ctx->rng, 1.0);
        vy += c->euler_sd_y * root * gsl_ran_gaussian_ziggurat(ctx->rng, 1.0);
    }
    sim->p[i].vx = vx;
    sim->p[i].vy = vy;
    sim->drive_last[i] = tray_velocity(sim, sim->species[i], t);
}

/* The sweep scheme's step is the exact one, over the fixed interval between two sweeps: every
   particle's velocity is stepped at every sweep instant and at no other time, so the step
   lengths do not depend on the velocities (see the scheme's doc string). */
static void sweep_step(gs_sim *sim, gs_langevin_ctx *ctx, uint32_t i, double d, double t)
{
    exact_step(sim, ctx, i, d, t);
}

/* The symmetric scheme's step at a sweep instant t fuses the second half step of the epoch
   that ends, over [t - h/2, t], with the first half step of the one that begins, over
   [t, t + h/2]. Two exact Ornstein-Uhlenbeck flows compose into the exact flow over their union
   (the decays multiply, the noise variances s^2 (1 - e^{-h/tau}) e^{-h/tau} and
   s^2 (1 - e^{-h/tau}) add up to s^2 (1 - e^{-2h/tau})), so the pair is one exact step over
   [t - h/2, t + h/2]: from v_p at the last epoch's middle, which drive_last holds, to v_p at the
   next one's, with one normal per component. drive_path keeps X_p at the sweep instant, where
   the next mean-path correction starts. */
static void strang_step(gs_sim *sim, gs_langevin_ctx *ctx, uint32_t i, double d, double t)
{
    exact_step(sim, ctx, i, d, t + 0.5 * sim->epoch_length);
    double vp, xp;
    drive_at_memo(sim, ctx, sim->species[i], t, &vp, &xp);
    sim->drive_path[i] = xp;
}

/* The schemes, indexed by gs_integrator. `at_collisions`: the velocity is stepped before each
   collision as well as at the sweeps (the paper's rule: at a sweep, only the particles not
   stepped in the last sweep interval are stepped); `mean_path`: the sweep moves positions
   onto the exact mean path of the last flight; `drive_vp`: drive_last holds v_p (else the
   tray velocity u, for the paper's Euler step). */
const gs_integrator_scheme gs_integrator_schemes[GS_INTEGRATOR_COUNT] = {
    [GS_INTEGRATOR_PAPER] = {"paper",
                             "the paper's rule: a particle is stepped at each of its collisions "
                             "and at a sweep when not stepped in the last sweep interval; the "
                             "step is Euler-Maruyama over the time since its last step, the tray "
                             "velocity taken at the start",
                             paper_step, 1, 0, 0, 0},
    [GS_INTEGRATOR_EXACT] = {"exact",
                             "the paper's rule of when to step, with the exact Ornstein-Uhlenbeck "
                             "step and periodic drive over the time since the last step, and "
                             "positions moved onto the exact mean path at sweeps",
                             exact_step, 1, 1, 1, 0},
    [GS_INTEGRATOR_SWEEP] = {"sweep",
                             "every particle stepped at every sweep instant and only then: the "
                             "exact Ornstein-Uhlenbeck step with the periodic drive over the sweep "
                             "interval, positions moved onto the exact mean path of the last "
                             "flight; collisions change velocities only by the collision rule",
                             sweep_step, 0, 1, 1, 0},
    [GS_INTEGRATOR_STRANG] = {"strang",
                              "sweep's steps centred on the sweeps (Strang's symmetric splitting): "
                              "half an exact Ornstein-Uhlenbeck step with the periodic drive at "
                              "each epoch's start and at its end around the collisional flight, "
                              "the two halves at a sweep fused into one exact step from the last "
                              "epoch's middle to the next's; positions moved onto the drive's "
                              "exact mean path, with flights that give a free particle its exact "
                              "diffusion; second order in the sweep interval",
                              strang_step, 0, 1, 1, 1},
};

const char *gs_integrator_name(gs_integrator integrator)
{
    return (unsigned)integrator < GS_INTEGRATOR_COUNT ? gs_integrator_schemes[integrator].name
                                                      : NULL;
}

const char *gs_integrator_doc(gs_integrator integrator)
{
    return (unsigned)integrator < GS_INTEGRATOR_COUNT ? gs_integrator_schemes[integrator].doc
                                                      : NULL;
}

/* Brings particle i to epoch-local time t and, when `step`, applies damping, drive and noise
   accumulated since its last update, drawing from ctx's generator. */
static void update(gs_sim *sim, gs_langevin_ctx *ctx, uint32_t i, double t, int step)
{
    sim->p[i].x += sim->p[i].vx * (t - sim->p[i].t);
    sim->p[i].y += sim->p[i].vy * (t - sim->p[i].t);
    sim->p[i].t = t;
    if (!sim->needs_update || !step)
        return;
    double d = t - sim->t_update[i];
    const gs_species_consts *c = &sim->sc[sim->species[i]];
    if (d <= 0 || (!c->damped && !c->noisy))
        return;
    double vx_held = sim->p[i].vx, vy_held = sim->p[i].vy;
    sim->scheme->step(sim, ctx, i, d, t);
    if (sim->on_step)
        sim->on_step(sim->on_step_arg, sim, i, d, vx_held, vy_held);
    sim->t_update[i] = t;
    sim->counter[i]++;
    ctx->updates++;
}

void gs_langevin_update(gs_sim *sim, uint32_t i, double t)
{
    update(sim, &sim->events_ctx, i, t, sim->scheme->at_collisions);
    sim->stats.velocity_updates += sim->events_ctx.updates;
    sim->events_ctx.updates = 0;
}

static void forget(gs_langevin_ctx *ctx)
{
    for (int s = 0; s < GS_SPECIES_COUNT; s++) {
        ctx->factors[s].d = NAN;
        ctx->drive[s][0].epoch = ctx->drive[s][1].epoch = -1;
    }
}

void gs_langevin_ctx_reset(gs_langevin_ctx *ctx)
{
    ctx->updates = 0;
    forget(ctx);
}

void gs_langevin_forget(gs_sim *sim)
{
    forget(&sim->events_ctx);
    for (int b = 0; b < GS_SWEEP_BLOCKS; b++)
        forget(&sim->block_ctx[b]);
}

/* The symmetric scheme's first half step, over [0, h/2], from the velocities of the start
   (which stand for t = 0): afterwards every velocity is the state at the first epoch's middle,
   as the fused steps leave it at every later epoch. Each block draws from its own generator in
   particle order, as the sweeps do, so the start does not depend on the thread count. */
void gs_langevin_start(gs_sim *sim)
{
    if (!sim->scheme->midpoint || !sim->needs_update)
        return;
    double half = 0.5 * sim->epoch_length;
    for (int b = 0; b < GS_SWEEP_BLOCKS; b++) {
        gs_langevin_ctx *ctx = &sim->block_ctx[b];
        uint32_t lo = (uint32_t)(sim->n * (size_t)b / GS_SWEEP_BLOCKS);
        uint32_t hi = (uint32_t)(sim->n * (size_t)(b + 1) / GS_SWEEP_BLOCKS);
        for (uint32_t i = lo; i < hi; i++) {
            const gs_species_consts *c = &sim->sc[sim->species[i]];
            if (!c->damped && !c->noisy)
                continue;
            exact_step(sim, ctx, i, half, half);
            sim->drive_path[i] = gs_drive_path(sim, sim->species[i], 0);
            ctx->updates++;
        }
        sim->stats.velocity_updates += ctx->updates;
        ctx->updates = 0;
    }
}

/* The symmetric scheme's sweep. The velocity v0 a particle holds over its last flight (from t0,
   the later of the epoch's start and its last collision) is the state at the epoch's middle m,
   changed since only by collisions. The mean path of the drive is exact,
   X_p(t) - X_p(t0) instead of v_p(m) (t - t0) (the flight at v_p(m) is the midpoint rule: O(h^3)
   over an epoch). The offset v0 - v_p(m) flies (t - t0) q with q = sqrt(tanh(x) / x),
   x = h / (2 tau): the held offsets are a chain of correlation e^{-h/tau}, and with flights of
   q h per epoch its long-time spread is 2 s^2 tau t, the exact diffusion of a free particle,
   at any interval (q = 1 - x^2/6 + ..., so a deterministic offset's path errs by O(h^3) an
   epoch, as the splitting does). A flight of the offset decaying from m instead (exact for a
   noiseless one) would spread a free particle sinh(h/tau) / (h/tau) times too far, 15 times at
   update_fraction 10. */
static int strang_sweep(gs_sim *sim, gs_langevin_ctx *ctx, uint32_t i, double t, double *dx,
                        double *dy)
{
    int species = sim->species[i];
    const gs_species_consts *c = &sim->sc[species];
    double t0 = sim->t_update[i], vp_mid = sim->drive_last[i], xp0 = sim->drive_path[i];
    if (sim->t_collide[i] > t0) {
        t0 = sim->t_collide[i];
        xp0 = gs_drive_path(sim, species, t0);
    }
    double v0x = sim->p[i].vx, v0y = sim->p[i].vy, flight = t - t0;
    update(sim, ctx, i, t, 1); /* sets drive_path to X_p(t) */
    *dx = *dy = 0;
    if (!sim->scheme->mean_path || !c->damped || !(flight > 0))
        return 0;
    double excess = (step_factors(ctx, c, species, sim->epoch_length)->hold - 1) * flight;
    *dx = sim->drive_path[i] - xp0 - vp_mid * flight + (v0x - vp_mid) * excess;
    *dy = v0y * excess;
    return 1;
}

/* A sweep update that also returns, for the schemes with `mean_path`, how far the straight
   flight since the last velocity change missed the exact mean path: starting from v0 at t0,
   the mean displacement over d is X_p(t) - X_p(t0) + (v0 - v_p(t0)) tau (1 - e^{-d/tau}), not
   v0 d. Adding it makes the mean paths (stopping distances, drive amplitudes) exact whatever
   the update interval; the spread about them is not: under `sweep` a free particle diffuses
   at tau (1 - e^{-2h/tau}) / (2h) of the exact rate (0.64 at update_fraction 1), which
   `strang`'s correction makes exact (src/sim/README.md). For `exact` the last change is the last
   step (a collision steps first); for `sweep` it is the later of the last sweep and the last
   collision, whose v_p and X_p are evaluated here. Returns 0 when there is nothing to add. */
int gs_langevin_sweep(gs_sim *sim, gs_langevin_ctx *ctx, uint32_t i, double t, double *dx,
                      double *dy)
{
    if (sim->scheme->midpoint)
        return strang_sweep(sim, ctx, i, t, dx, dy);
    int species = sim->species[i];
    const gs_species_consts *c = &sim->sc[species];
    double d = t - sim->t_update[i];
    *dx = *dy = 0;
    int exact = sim->scheme->mean_path && c->damped && d > 0;
    double v0x = sim->p[i].vx, v0y = sim->p[i].vy;
    double vp0 = sim->drive_last[i], xp0 = sim->drive_path[i];
    double relax = 0;
    if (exact && !sim->scheme->at_collisions && sim->t_collide[i] > sim->t_update[i]) {
        /* the flight since the particle's last collision, at t0 inside the interval */
        double t0 = sim->t_collide[i], flight = t - t0;
        drive_at(sim, species, t0, &vp0, &xp0);
        relax = c->tau * -expm1_neg(flight * c->inv_tau);
        d = flight;
    } else if (exact) {
        relax = step_factors(ctx, c, species, d)->relax;
    }
    update(sim, ctx, i, t, 1);
    if (exact && d > 0) {
        /* the update has set drive_path to X_p(t) */
        *dx = sim->drive_path[i] - xp0 + (v0x - vp0) * relax - v0x * d;
        *dy = v0y * relax - v0y * d;
        return 1;
    }
    return 0;
}

/* A generator in cache lines of its own: gsl_rng_alloc's two small blocks (the handle and
   taus2's 24 bytes of state) landed next to the other blocks' generators, and two cores drawing
   from neighbouring blocks then fought over one line at every normal. The handle is GSL's
   public struct, filled as gsl_rng_alloc fills it. */
gsl_rng *gs_sweep_rng_alloc(const gsl_rng_type *type)
{
    size_t head = gs_cache_lines(sizeof(gsl_rng));
    size_t bytes = gs_cache_lines(head + type->size);
    char *block = aligned_alloc(GS_CACHE_LINE, bytes);
    if (!block)
        return NULL;
    memset(block, 0, bytes);
    gsl_rng *r = (gsl_rng *)block;
    r->type = type;
    r->state = block + head;
    gsl_rng_set(r, gsl_rng_default_seed);
    return r;
}

void gs_sweep_rng_free(gsl_rng *rng)
{
    free(rng); /* handle and state are one block */
}
