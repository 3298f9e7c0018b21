/* Invariants and statistical mechanics of the core: energy conservation, bath temperature,
   cooling, pressure, the tc model, determinism and checkpoints. */
#include <gsl/gsl_errno.h>
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "granseg/sim.h"
#include "sim/engine.h"
#include "support/sim_fixtures.h"

static double kinetic(gs_sim *sim)
{
    gs_snapshot s;
    gs_sim_snapshot(sim, &s);
    double ke = 0;
    for (size_t i = 0; i < s.n; i++)
        ke += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]);
    return ke;
}

/* n equal disks of radius 1, mass 1, at area fraction phi, in a square box, n_c of them
   labelled c and the others p. */
static gs_sim *equal_disks_split(long n, long n_c, double phi, double r, uint64_t seed)
{
    gs_sim_def d = hard_disks(1, 1, r);
    for (int s = 0; s < GS_SPECIES_COUNT; s++) {
        d.species[s].radius = 1;
        d.species[s].mass = 1;
    }
    double side = sqrt((double)n * M_PI / phi);
    d.lx = d.ly = side;
    d.n_c = n_c;
    d.n_p = n - n_c;
    d.velocity_rms = 1;
    d.init_method = phi < 0.3 ? GS_INIT_RANDOM : GS_INIT_PAPER;
    d.r_cw = d.r_pw = 1;
    assert_int_equal(gs_sim_def_resolve(&d), GS_OK);
    gs_sim *sim = NULL;
    gs_status st = gs_sim_create(&d, seed, &sim);
    if (st)
        fprintf(stderr, "%s\n", gs_last_error());
    assert_int_equal(st, GS_OK);
    return sim;
}

static gs_sim *equal_disks(long n, double phi, double r, uint64_t seed)
{
    return equal_disks_split(n, n / 2, phi, r, seed);
}

/* The by-species counters add up to the totals: c-c + c-p + p-p pair collisions are all of
   them, c-wall + p-wall all the wall collisions. */
static void assert_species_counts_sum(const gs_sim_stats *st)
{
    assert_true(st->pair_by_species[GS_PAIR_CC] + st->pair_by_species[GS_PAIR_CP] +
                    st->pair_by_species[GS_PAIR_PP] ==
                st->pair_collisions);
    assert_true(st->wall_by_species[GS_SPECIES_C] + st->wall_by_species[GS_SPECIES_P] ==
                st->wall_collisions);
}

/* Labels that do not change the dynamics (equal disks, elastic, no bath) are exchangeable, so
   the expected share of c-c collisions is the share of c-c pairs, N_c (N_c - 1) / (N (N - 1)),
   that of c-p pairs 2 N_c N_p / (N (N - 1)), and a wall meets a c with probability N_c / N;
   Enskog's rates n_a n_b sigma g(sigma) sqrt(T) give the same to O(1/N). With N_c = N / 4 the
   three pair shares are 0.0624, 0.3752, 0.5624 and the c's wall share 0.25: a split by one
   partner's species only, or the c-p count taken twice, misses them by far more than the
   tolerances. Those are 5 standard deviations of the shares' relative errors over 16 seeds of
   this run (0.7 %, 0.23 %, 0.11 %; walls 3 %), 1.3 to 3.5 times the binomial error of independent
   collisions: recollisions, and a disk near a wall striking it again and again, correlate them. */
static void equal_disks_collide_by_species_in_proportion_to_their_pairs(void **state)
{
    (void)state;
    const long n = 2000, n_c = 500;
    gs_sim *sim = equal_disks_split(n, n_c, 0.25, 1.0, 13);
    double t = 0;
    while (gs_sim_stats_get(sim).pair_collisions < 1000000)
        assert_int_equal(gs_sim_advance(sim, (t += 1)), GS_OK);
    gs_sim_stats st = gs_sim_stats_get(sim);
    assert_species_counts_sum(&st);
    double pairs = (double)n * (double)(n - 1), np = (double)(n - n_c);
    double want[GS_PAIR_COUNT] = {(double)n_c * (double)(n_c - 1) / pairs,
                                  2.0 * (double)n_c * np / pairs, np * (np - 1) / pairs};
    double tol[GS_PAIR_COUNT] = {0.035, 0.012, 0.006};
    for (int k = 0; k < GS_PAIR_COUNT; k++) {
        double got = (double)st.pair_by_species[k] / (double)st.pair_collisions;
        printf("pair kind %d: share %.5f, pairs' share %.5f (%+.2f %%)\n", k, got, want[k],
               100 * (got / want[k] - 1));
        assert_true(fabs(got / want[k] - 1) < tol[k]);
    }
    double wall_c = (double)st.wall_by_species[GS_SPECIES_C] / (double)st.wall_collisions;
    printf("walls: c share %.5f of %llu, N_c / N %.5f\n", wall_c,
           (unsigned long long)st.wall_collisions, (double)n_c / (double)n);
    assert_true(st.wall_collisions > 30000);
    assert_true(fabs(wall_c / ((double)n_c / (double)n) - 1) < 0.15);
    gs_sim_free(sim);
}

/* A run of one species has only that species' pairs and walls; in a driven mixture of the
   standard parameters the counters still add up to the totals at every stop. */
static void one_species_runs_count_only_their_own_pairs(void **state)
{
    (void)state;
    for (int only = 0; only < GS_SPECIES_COUNT; only++) {
        gs_sim_def d = standard_box(0.045, 0.0225, only == GS_SPECIES_C ? 300 : 0,
                                    only == GS_SPECIES_P ? 500 : 0);
        d.init_method = GS_INIT_LATTICE;
        assert_int_equal(gs_sim_def_resolve(&d), GS_OK);
        gs_sim *sim;
        assert_int_equal(gs_sim_create(&d, 3, &sim), GS_OK);
        assert_int_equal(gs_sim_advance(sim, 0.2), GS_OK);
        gs_sim_stats st = gs_sim_stats_get(sim);
        int own = only == GS_SPECIES_C ? GS_PAIR_CC : GS_PAIR_PP;
        assert_true(st.pair_collisions > 1000 && st.wall_collisions > 10);
        assert_true(st.pair_by_species[own] == st.pair_collisions);
        assert_true(st.pair_by_species[GS_PAIR_CP] == 0);
        assert_true(st.wall_by_species[only] == st.wall_collisions);
        assert_int_equal(gs_sim_species_counts_complete(sim), 1);
        gs_sim_free(sim);
    }
    gs_sim_def d = standard_box(0.045, 0.0225, 100, 400);
    assert_int_equal(gs_sim_def_resolve(&d), GS_OK);
    gs_sim *sim;
    assert_int_equal(gs_sim_create(&d, 5, &sim), GS_OK);
    for (int k = 1; k <= 10; k++) {
        assert_int_equal(gs_sim_advance(sim, 0.02 * k), GS_OK);
        gs_sim_stats st = gs_sim_stats_get(sim);
        assert_species_counts_sum(&st);
        for (int p = 0; p < GS_PAIR_COUNT; p++)
            assert_true(st.pair_by_species[p] > 0);
    }
    gs_sim_free(sim);
}

static void elastic_disks_conserve_energy_over_a_million_collisions(void **state)
{
    (void)state;
    gs_sim *sim = equal_disks(2000, 0.6, 1.0, 5);
    double e0 = kinetic(sim), t = 0;
    while (gs_sim_stats_get(sim).pair_collisions < 1000000) {
        t += 1;
        assert_int_equal(gs_sim_advance(sim, t), GS_OK);
    }
    double e1 = kinetic(sim);
    printf("energy drift %.3e over %llu collisions\n", fabs(e1 / e0 - 1),
           (unsigned long long)gs_sim_stats_get(sim).pair_collisions);
    assert_true(fabs(e1 / e0 - 1) < 1e-10);
    assert_int_equal(gs_sim_check(sim, 1e-9), GS_OK);
    gs_sim_free(sim);
}

static void homogeneous_cooling_follows_haffs_law(void **state)
{
    (void)state;
    gs_sim *sim = equal_disks(4000, 0.05, 0.95, 9);
    double e0 = kinetic(sim), t = 0, worst = 0;
    double n = 4000;
    while (gs_sim_stats_get(sim).pair_collisions * 2.0 / n < 20) {
        t += 0.5;
        assert_int_equal(gs_sim_advance(sim, t), GS_OK);
        double per = gs_sim_stats_get(sim).pair_collisions * 2.0 / n;
        double expected = exp(-(1 - 0.95 * 0.95) * per / 2);
        worst = fmax(worst, fabs(kinetic(sim) / e0 / expected - 1));
    }
    printf("Haff: worst relative deviation %.4f up to 20 collisions per particle\n", worst);
    assert_true(worst < 0.02);
    gs_sim_free(sim);
}

static void elastic_pressure_matches_henderson_at_half_packing(void **state)
{
    (void)state;
    gs_sim *sim = equal_disks(4000, 0.5, 1.0, 11);
    double t = 0;
    while (gs_sim_stats_get(sim).pair_collisions < 200000) /* equilibrate */
        assert_int_equal(gs_sim_advance(sim, (t += 1)), GS_OK);
    gs_sim_stats s0 = gs_sim_stats_get(sim);
    double t0 = t, ke = kinetic(sim);
    while (gs_sim_stats_get(sim).pair_collisions - s0.pair_collisions < 2000000)
        assert_int_equal(gs_sim_advance(sim, (t += 1)), GS_OK);
    double virial = gs_sim_stats_get(sim).virial - s0.virial;
    double z = 1 + virial / (2 * (t - t0) * ke);
    double eta = 0.5, henderson = (1 + eta * eta / 8) / ((1 - eta) * (1 - eta));
    printf("Z = %.4f, Henderson %.4f\n", z, henderson);
    assert_true(fabs(z / henderson - 1) < 0.03);
    gs_sim_free(sim);
}

/* The velocity variance per component and the correlation at lag tau of a dilute elastic gas
   of p's with the tray still, sampled every tau over 600 tau. */
static void dilute_bath(int reading, int integrator, double *variance, double *correlation)
{
    gs_sim_def d = gs_sim_def_default();
    /* dilute, so that collisions barely shorten the correlation time */
    d.lx = d.ly = 0.4;
    d.n_c = 0;
    d.n_p = 100;
    d.tray_amplitude = 0;
    d.r_pp = d.r_pw = 1;
    d.init_method = GS_INIT_RANDOM;
    d.noise_reading = reading;
    d.integrator = integrator;
    assert_int_equal(gs_sim_def_resolve(&d), GS_OK);
    gs_sim *sim;
    assert_int_equal(gs_sim_create(&d, 21, &sim), GS_OK);
    const gs_species_def *p = &d.species[GS_SPECIES_P];
    double tau = p->mass / p->gamma;
    double sum2 = 0, corr = 0, norm = 0;
    long count = 0;
    double *prev = malloc(sizeof(double) * 100);
    gs_snapshot snap;
    for (int k = 0; k <= 600; k++) {
        assert_int_equal(gs_sim_advance(sim, k * tau), GS_OK);
        gs_sim_snapshot(sim, &snap);
        for (size_t i = 0; i < snap.n; i++) {
            if (k > 0) {
                sum2 += snap.vx[i] * snap.vx[i] + snap.vy[i] * snap.vy[i];
                corr += snap.vx[i] * prev[i];
                norm += prev[i] * prev[i];
                count += 2;
            }
            prev[i] = snap.vx[i];
        }
    }
    free(prev);
    gs_sim_free(sim);
    *variance = sum2 / (double)count;
    *correlation = corr / norm;
}

static void bath_sets_velocity_variance_and_correlation_time(void **state)
{
    (void)state;
    const gs_species_def *p = &gs_sim_def_default().species[GS_SPECIES_P];
    double var = p->sigma_x * p->sigma_x / (p->mass * p->gamma);
    double measured, corr;
    dilute_bath(GS_NOISE_COMPONENT, GS_INTEGRATOR_EXACT, &measured, &corr);
    printf("variance %.4e (bath %.4e), C(tau) %.4f (e^-1 = %.4f)\n", measured, var, corr, exp(-1));
    assert_true(fabs(measured / var - 1) < 0.02);
    assert_true(fabs(corr - exp(-1)) < 0.03);
}

/* The vector reading of the noise halves every component's bath variance, to
   sigma^2 / (2 m gamma), and leaves the correlation time m / gamma; the Euler step of `paper`
   and the exact step agree on it, and the definition reports it. */
static void vector_noise_reading_halves_the_bath_variance(void **state)
{
    (void)state;
    gs_sim_def d = gs_sim_def_default();
    const gs_species_def *p = &d.species[GS_SPECIES_P];
    double var = p->sigma_x * p->sigma_x / (2 * p->mass * p->gamma);
    d.noise_reading = GS_NOISE_VECTOR;
    assert_true(gs_sim_def_bath_variance(&d, GS_SPECIES_P, 0) == var);
    gs_sim_def component = gs_sim_def_default();
    assert_true(gs_sim_def_bath_variance(&d, GS_SPECIES_C, 1) ==
                0.5 * gs_sim_def_bath_variance(&component, GS_SPECIES_C, 1));
    const int integrators[] = {GS_INTEGRATOR_EXACT, GS_INTEGRATOR_PAPER, GS_INTEGRATOR_SWEEP};
    for (size_t k = 0; k < sizeof integrators / sizeof integrators[0]; k++) {
        double measured, corr;
        dilute_bath(GS_NOISE_VECTOR, integrators[k], &measured, &corr);
        printf("%s: variance %.4e (sigma^2/(2 m gamma) %.4e), C(tau) %.4f\n",
               gs_integrator_name(integrators[k]), measured, var, corr);
        assert_true(fabs(measured / var - 1) < 0.02);
        assert_true(fabs(corr - exp(-1)) < 0.03);
    }
}

static void tc_model_keeps_dense_inelastic_systems_moving(void **state)
{
    (void)state;
    gs_sim_def d = standard_box(0.045, 0.045, 100, 900);
    d.r_cc = d.r_cp = d.r_pp = 0.1;
    assert_int_equal(gs_sim_def_resolve(&d), GS_OK);
    gs_sim *sim;
    assert_int_equal(gs_sim_create(&d, 3, &sim), GS_OK);
    double t = 0;
    while (gs_sim_stats_get(sim).pair_collisions < 1000000) {
        t += 0.05;
        assert_int_equal(gs_sim_advance(sim, t), GS_OK);
        assert_int_equal(gs_sim_check(sim, 1e-9), GS_OK);
    }
    double rate = (double)gs_sim_stats_get(sim).events / t;
    printf("C = %.3f: %.3g events per simulated second over %.2f s\n", d.compacity, rate, t);
    assert_true(rate < 1e9);
    gs_sim_free(sim);
}

static void without_tc_inelastic_collapse_is_reported(void **state)
{
    (void)state;
    gs_sim *sim = equal_disks(400, 0.6, 0.0, 4);
    double t = 0;
    gs_status s = GS_OK;
    for (int k = 0; k < 2000 && !s; k++)
        s = gs_sim_advance(sim, (t += 0.5));
    printf("%s\n", gs_last_error());
    assert_int_equal(s, GS_ERR_STALLED);
    gs_sim_free(sim);
}

/* Two simulations of the small standard tray from one seed, for the checkpoint tests. */
static gs_sim_def twin_sims_with(gs_sim **a, gs_sim **b, int integrator)
{
    gs_sim_def d = standard_box(0.09, 0.045, 100, 550);
    d.integrator = integrator;
    assert_int_equal(gs_sim_def_resolve(&d), GS_OK);
    assert_int_equal(gs_sim_create(&d, 8, a), GS_OK);
    assert_int_equal(gs_sim_create(&d, 8, b), GS_OK);
    return d;
}

static gs_sim_def twin_sims(gs_sim **a, gs_sim **b)
{
    return twin_sims_with(a, b, GS_INTEGRATOR_EXACT);
}

/* sim's checkpoint, loaded again; its first byte of magic (the format's digit) in *version. */
static gs_sim *reloaded(const gs_sim_def *d, const gs_sim *sim, char *version)
{
    FILE *f = tmpfile();
    assert_non_null(f);
    assert_int_equal(gs_sim_save(sim, f), GS_OK);
    rewind(f);
    char magic[8];
    assert_int_equal(fread(magic, 1, 8, f), 8);
    *version = magic[0]; /* "GSSMCHKn", little-endian */
    rewind(f);
    gs_sim *out;
    assert_int_equal(gs_sim_load(d, f, &out), GS_OK);
    fclose(f);
    return out;
}

static void resumes_bit_for_bit(int integrator)
{
    gs_sim *a, *b;
    gs_sim_def d = twin_sims_with(&a, &b, integrator);
    assert_int_equal(gs_sim_advance(a, 0.123456), GS_OK);
    char version;
    gs_sim *c = reloaded(&d, a, &version);
    assert_int_equal(version, '4');
    /* a: straight on; b: same seed, stopping at other times; c: restored */
    assert_int_equal(gs_sim_advance(a, 0.5), GS_OK);
    for (int k = 1; k <= 37; k++)
        assert_int_equal(gs_sim_advance(b, 0.5 * k / 37), GS_OK);
    assert_int_equal(gs_sim_advance(c, 0.5), GS_OK);
    gs_snapshot sa, sb, sc;
    gs_sim_snapshot(a, &sa);
    gs_sim_snapshot(b, &sb);
    gs_sim_snapshot(c, &sc);
    assert_memory_equal(sa.x, sb.x, sizeof(double) * sa.n);
    assert_memory_equal(sa.vy, sb.vy, sizeof(double) * sa.n);
    assert_memory_equal(sa.x, sc.x, sizeof(double) * sa.n);
    assert_memory_equal(sa.vx, sc.vx, sizeof(double) * sa.n);
    assert_true(sa.collisions == sc.collisions && sa.collisions > 0);
    gs_sim_stats st_a = gs_sim_stats_get(a), st_c = gs_sim_stats_get(c);
    assert_memory_equal(&st_a, &st_c, sizeof st_a);
    assert_species_counts_sum(&st_c);
    assert_int_equal(gs_sim_species_counts_complete(c), 1);
    gs_sim_free(a);
    gs_sim_free(b);
    gs_sim_free(c);
}

static void checkpoint_resumes_bit_for_bit(void **state)
{
    (void)state;
    resumes_bit_for_bit(GS_INTEGRATOR_EXACT);
}

/* The sweep scheme's state is the exact scheme's arrays (the last step, the last collision,
   v_p and X_p at the last step): a checkpoint mid-interval resumes it bit for bit as well. */
static void sweep_checkpoint_resumes_bit_for_bit(void **state)
{
    (void)state;
    resumes_bit_for_bit(GS_INTEGRATOR_SWEEP);
}

/* The symmetric scheme's state between sweeps is the same arrays, read differently: the held
   velocity is the state at the epoch's middle, drive_last v_p there, drive_path X_p at the
   epoch's start; the half step still due at the epoch's end is computed from them at the sweep,
   so a checkpoint mid-epoch holds all it needs and resumes bit for bit. */
static void strang_checkpoint_resumes_bit_for_bit(void **state)
{
    (void)state;
    resumes_bit_for_bit(GS_INTEGRATOR_STRANG);
    /* and the state saved is strang's own: v_p of the epoch's middle, not of its start */
    gs_sim *a, *b;
    twin_sims_with(&a, &b, GS_INTEGRATOR_STRANG);
    assert_int_equal(gs_sim_advance(a, 0.123456), GS_OK);
    double mid = 0.5 * a->epoch_length;
    for (uint32_t i = 0; i < 20; i++) {
        assert_true(a->drive_last[i] == gs_drive_velocity(a, a->species[i], mid));
        assert_true(a->drive_path[i] == gs_drive_path(a, a->species[i], 0));
    }
    gs_sim_free(a);
    gs_sim_free(b);
}

/* A checkpoint cut anywhere near its end (the generator states come last) is an error with a
   message, never GSL's abort. */
static void a_cut_checkpoint_is_an_error_not_an_abort(void **state)
{
    (void)state;
    gs_sim *a, *b;
    gs_sim_def d = twin_sims(&a, &b);
    assert_int_equal(gs_sim_advance(a, 0.05), GS_OK);
    FILE *f = tmpfile();
    assert_non_null(f);
    assert_int_equal(gs_sim_save(a, f), GS_OK);
    assert_int_equal(fflush(f), 0);
    long size = ftell(f);
    const long cuts[] = {1, 8, 100, 2500, size / 2};
    for (size_t k = 0; k < sizeof cuts / sizeof cuts[0]; k++) {
        assert_int_equal(ftruncate(fileno(f), size - cuts[k]), 0);
        rewind(f);
        gs_sim *out = NULL;
        assert_int_equal(gs_sim_load(&d, f, &out), GS_ERR_PARSE);
        assert_null(out);
        assert_non_null(strstr(gs_last_error(), "truncated or corrupt"));
    }
    fclose(f);
    gs_sim_free(a);
    gs_sim_free(b);
}

/* A state no run can reach, saved whole (so that every byte of the checkpoint is well formed),
   is refused on load with a message saying what is impossible. */
typedef struct impossible_case {
    const char *what; /* in the message */
    void (*edit)(gs_sim *sim);
} impossible_case;

static void outside_the_tray(gs_sim *sim)
{
    sim->p[0].x = -0.01;
}

static void overlapping(gs_sim *sim)
{
    sim->p[1].x = sim->p[0].x;
    sim->p[1].y = sim->p[0].y;
    sim->p[1].vx = sim->p[0].vx;
    sim->p[1].vy = sim->p[0].vy;
    sim->p[1].t = sim->p[0].t;
}

static void velocity_not_finite(gs_sim *sim)
{
    sim->p[2].vx = NAN;
}

static void drive_not_finite(gs_sim *sim)
{
    sim->drive_path[3] = INFINITY;
}

static void time_past_the_epoch(gs_sim *sim)
{
    sim->now = 2 * sim->epoch_length;
}

static void particle_ahead_of_the_simulation(gs_sim *sim)
{
    sim->p[4].t = sim->now + 1;
}

static void collision_after_now(gs_sim *sim)
{
    sim->t_collide[5] = sim->now + 1e-3;
}

static void event_in_the_past(gs_sim *sim)
{
    for (size_t i = 0; i < sim->n; i++)
        if (sim->events[i].kind != GS_EVENT_NONE) {
            sim->events[i].time = sim->now - 1;
            return;
        }
}

static void unknown_event(gs_sim *sim)
{
    sim->events[6].kind = 42;
}

static void species_swapped(gs_sim *sim)
{
    for (size_t i = 0; i < sim->n; i++)
        if (sim->species[i] == GS_SPECIES_C) {
            sim->species[i] = GS_SPECIES_P;
            return;
        }
}

static void counts_that_do_not_sum(gs_sim *sim)
{
    sim->stats.pair_by_species[0]++;
}

static void more_collisions_than_events(gs_sim *sim)
{
    sim->stats.events = 0;
}

static void negative_epoch(gs_sim *sim)
{
    sim->epoch_length = -1;
}

static void impossible_checkpoints_are_refused(void **state)
{
    (void)state;
    static const impossible_case cases[] = {
        {"outside the tray", outside_the_tray},
        {"overlap", overlapping},
        {"velocity (nan", velocity_not_finite},
        {"drive velocity or path is not finite", drive_not_finite},
        {"the time in the epoch", time_past_the_epoch},
        {"times (position", particle_ahead_of_the_simulation},
        {"times (position", collision_after_now},
        {"event (kind", event_in_the_past},
        {"event (kind 42", unknown_event},
        {"the definition has 100 and 550", species_swapped},
        {"do not sum to the totals", counts_that_do_not_sum},
        {"collisions in 0 events", more_collisions_than_events},
        {"the epoch length is -1", negative_epoch},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        gs_sim *a, *b;
        gs_sim_def d = twin_sims(&a, &b);
        assert_int_equal(gs_sim_advance(a, 0.05), GS_OK);
        cases[k].edit(a);
        FILE *f = tmpfile();
        assert_non_null(f);
        assert_int_equal(gs_sim_save(a, f), GS_OK);
        rewind(f);
        gs_sim *out = NULL;
        gs_status s = gs_sim_load(&d, f, &out);
        print_message("%s: %s\n", cases[k].what, gs_last_error());
        assert_int_equal(s, GS_ERR_PARSE);
        assert_null(out);
        assert_non_null(strstr(gs_last_error(), "the simulation state is impossible"));
        assert_non_null(strstr(gs_last_error(), cases[k].what));
        fclose(f);
        gs_sim_free(a);
        gs_sim_free(b);
    }
}

typedef struct stopper {
    volatile sig_atomic_t *flag;
    int delay_us;
} stopper;

static void *stop_later(void *arg)
{
    stopper *s = arg;
    usleep((useconds_t)s->delay_us);
    *s->flag = 1;
    return NULL;
}

/* The stop flag is read between events: a set flag ends gs_sim_advance early with a whole
   state, and advancing on from there gives the bits of the run that never stopped. */
static void a_stop_between_events_changes_nothing(void **state)
{
    (void)state;
    gs_sim *a, *b;
    gs_sim_def d = twin_sims(&a, &b);
    static volatile sig_atomic_t flag;
    flag = 1;
    gs_sim_set_stop_flag(b, &flag);
    assert_int_equal(gs_sim_advance(b, 0.5), GS_ERR_INTERRUPTED);
    assert_true(gs_sim_time(b) == 0);
    int stopped_inside = 0;
    for (int delay = 200; delay <= 3200; delay *= 2) {
        flag = 0;
        stopper st = {&flag, delay};
        pthread_t th;
        assert_int_equal(pthread_create(&th, NULL, stop_later, &st), 0);
        double before = gs_sim_time(b);
        gs_status s = gs_sim_advance(b, 0.5);
        pthread_join(th, NULL);
        assert_true(s == GS_OK || s == GS_ERR_INTERRUPTED);
        if (s == GS_ERR_INTERRUPTED && gs_sim_time(b) > before && gs_sim_time(b) < 0.5)
            stopped_inside++;
        assert_int_equal(gs_sim_check(b, 1e-6), GS_OK);
    }
    flag = 0;
    assert_int_equal(gs_sim_advance(b, 0.5), GS_OK);
    assert_int_equal(gs_sim_advance(a, 0.5), GS_OK);
    gs_snapshot sa, sb;
    gs_sim_snapshot(a, &sa);
    gs_sim_snapshot(b, &sb);
    assert_memory_equal(sa.x, sb.x, sizeof(double) * sa.n);
    assert_memory_equal(sa.vx, sb.vx, sizeof(double) * sa.n);
    assert_true(sa.collisions == sb.collisions);
    print_message("stopped inside an advance %d of 5 times\n", stopped_inside);
    (void)d;
    gs_sim_free(a);
    gs_sim_free(b);
}

/* Gives a fresh simulation the MT19937 sweep streams of granseg before taus2, seeded alike. */
static void use_mt_sweep_streams(gs_sim *sim)
{
    for (int b = 0; b < GS_SWEEP_BLOCKS; b++) {
        gs_sweep_rng_free(sim->block_ctx[b].rng);
        sim->block_ctx[b].rng = gs_sweep_rng_alloc(gsl_rng_mt19937);
        assert_non_null(sim->block_ctx[b].rng);
        gsl_rng_set(sim->block_ctx[b].rng, 1000 + (unsigned long)b);
    }
}

/* A checkpoint written while the sweep drew from MT19937 resumes with those streams, so a run
   begun before the change of generator still ends as it would have; a new checkpoint resumes
   with taus2. */
static void checkpoints_keep_their_sweep_generator(void **state)
{
    (void)state;
    gs_sim *old_run, *fresh;
    gs_sim_def d = twin_sims(&old_run, &fresh);
    use_mt_sweep_streams(old_run);
    assert_int_equal(gs_sim_advance(old_run, 0.05), GS_OK);
    assert_int_equal(gs_sim_advance(fresh, 0.05), GS_OK);
    gs_sim *resumed[2];
    gs_sim *writers[2] = {old_run, fresh};
    const gsl_rng_type *expected[2] = {gsl_rng_mt19937, GS_SWEEP_RNG};
    for (int k = 0; k < 2; k++) {
        char version;
        resumed[k] = reloaded(&d, writers[k], &version);
        assert_int_equal(version, '4');
        for (int b = 0; b < GS_SWEEP_BLOCKS; b++)
            assert_ptr_equal(resumed[k]->block_ctx[b].rng->type, expected[k]);
    }
    for (int k = 0; k < 2; k++) {
        assert_int_equal(gs_sim_advance(writers[k], 0.15), GS_OK);
        assert_int_equal(gs_sim_advance(resumed[k], 0.15), GS_OK);
        gs_snapshot sw, sr;
        gs_sim_snapshot(writers[k], &sw);
        gs_sim_snapshot(resumed[k], &sr);
        assert_true(sw.collisions == sr.collisions && sw.collisions > 1000);
        assert_memory_equal(sw.x, sr.x, sizeof(double) * sw.n);
        assert_memory_equal(sw.vx, sr.vx, sizeof(double) * sw.n);
    }
    /* the two generators do give different runs: the streams are really in use */
    gs_snapshot so, sf;
    gs_sim_snapshot(old_run, &so);
    double x0 = so.vx[0];
    gs_sim_snapshot(fresh, &sf);
    assert_true(x0 != sf.vx[0]);
    for (int k = 0; k < 2; k++) {
        gs_sim_free(writers[k]);
        gs_sim_free(resumed[k]);
    }
}

/* A GSSMCHK4 checkpoint (in `f`) rewritten in the older layout (magic digit '3', or '2' for
   MT19937 sweep streams): 16 bytes of magic and particle count, then the scalars, whose
   counters stop at the virial (96 bytes with the calendar's size and padding, against 136),
   then everything else unchanged (src/sim/README.md, Checkpoints). */
static FILE *in_older_layout(FILE *f, char digit)
{
    enum { HEAD = 16, FIRST = 40, STATS_V3 = 48, SCALARS = 136 };
    assert_int_equal(fseek(f, 0, SEEK_END), 0);
    long size = ftell(f);
    unsigned char *b = malloc((size_t)size);
    rewind(f);
    assert_int_equal(fread(b, 1, (size_t)size, f), (size_t)size);
    assert_memory_equal(b, "4KHCMSSG", 8);
    FILE *out = tmpfile();
    assert_non_null(out);
    b[0] = (unsigned char)digit;
    const unsigned char pad[4] = {0};
    fwrite(b, 1, HEAD + FIRST + STATS_V3, out);
    fwrite(b + HEAD + SCALARS - 8, 1, 4, out); /* the calendar's size */
    fwrite(pad, 1, 4, out);
    fwrite(b + HEAD + SCALARS, 1, (size_t)size - HEAD - SCALARS, out);
    free(b);
    rewind(out);
    return out;
}

/* Checkpoints of the layouts without the by-species counts (GSSMCHK3, and GSSMCHK2 with its
   MT19937 sweep streams) still load and continue the run bit for bit, totals included; the
   split counts start from zero there, and the simulation says that they do not cover the
   run, also after it has been saved again in the present layout. */
static void older_checkpoints_resume_without_the_species_counts(void **state)
{
    (void)state;
    for (int k = 0; k < 2; k++) {
        gs_sim *a, *b;
        gs_sim_def d = twin_sims(&a, &b);
        if (k == 1)
            use_mt_sweep_streams(a);
        assert_int_equal(gs_sim_advance(a, 0.05), GS_OK);
        gs_sim_stats at_save = gs_sim_stats_get(a);
        FILE *f = tmpfile();
        assert_int_equal(gs_sim_save(a, f), GS_OK);
        FILE *old = in_older_layout(f, k == 0 ? '3' : '2');
        fclose(f);
        gs_sim *c = NULL;
        gs_status s = gs_sim_load(&d, old, &c);
        if (s)
            fprintf(stderr, "%s\n", gs_last_error());
        assert_int_equal(s, GS_OK);
        fclose(old);
        assert_int_equal(gs_sim_species_counts_complete(c), 0);
        gs_sim_stats st = gs_sim_stats_get(c);
        assert_true(st.pair_collisions == at_save.pair_collisions &&
                    st.wall_collisions == at_save.wall_collisions && st.virial == at_save.virial);
        for (int p = 0; p < GS_PAIR_COUNT; p++)
            assert_true(st.pair_by_species[p] == 0);
        assert_int_equal(gs_sim_advance(a, 0.1), GS_OK);
        assert_int_equal(gs_sim_advance(c, 0.1), GS_OK);
        gs_snapshot sa, sc;
        gs_sim_snapshot(a, &sa);
        gs_sim_snapshot(c, &sc);
        assert_memory_equal(sa.x, sc.x, sizeof(double) * sa.n);
        assert_memory_equal(sa.vy, sc.vy, sizeof(double) * sa.n);
        assert_true(sa.collisions == sc.collisions && sc.collisions > at_save.pair_collisions);
        st = gs_sim_stats_get(c);
        gs_sim_stats full = gs_sim_stats_get(a);
        /* the split counts hold what happened since the resume */
        for (int p = 0; p < GS_PAIR_COUNT; p++)
            assert_true(st.pair_by_species[p] ==
                        full.pair_by_species[p] - at_save.pair_by_species[p]);
        char version;
        gs_sim *e = reloaded(&d, c, &version);
        assert_int_equal(version, '4');
        assert_int_equal(gs_sim_species_counts_complete(e), 0);
        if (k == 1)
            for (int bl = 0; bl < GS_SWEEP_BLOCKS; bl++)
                assert_ptr_equal(e->block_ctx[bl].rng->type, gsl_rng_mt19937);
        gs_sim_free(a);
        gs_sim_free(b);
        gs_sim_free(c);
        gs_sim_free(e);
    }
}

/* The end of each epoch runs on several threads in fixed blocks: any thread count, and a
   checkpoint taken under one count and resumed under another, gives the same bits. */
static void same_bits_for_any_thread_count(int integrator)
{
    /* N_p above the size at which the end of an epoch is threaded */
    gs_sim_def d = standard_box(0.09, 0.045, 400, 1400);
    d.integrator = integrator;
    gs_sim *sims[3];
    long threads[3] = {1, 2, 5};
    for (int k = 0; k < 3; k++) {
        d.threads = threads[k];
        assert_int_equal(gs_sim_def_resolve(&d), GS_OK);
        assert_int_equal(gs_sim_create(&d, 21, &sims[k]), GS_OK);
        assert_int_equal(gs_sim_advance(sims[k], 0.05), GS_OK);
    }
    FILE *f = tmpfile();
    assert_int_equal(gs_sim_save(sims[2], f), GS_OK);
    rewind(f);
    d.threads = 1;
    gs_sim *resumed;
    assert_int_equal(gs_sim_load(&d, f, &resumed), GS_OK);
    fclose(f);
    gs_snapshot s0, sk;
    assert_int_equal(gs_sim_advance(resumed, 0.1), GS_OK);
    for (int k = 0; k < 3; k++)
        assert_int_equal(gs_sim_advance(sims[k], 0.1), GS_OK);
    gs_sim_snapshot(sims[0], &s0);
    assert_true(s0.collisions > 10000);
    gs_sim *others[3] = {sims[1], sims[2], resumed};
    for (int k = 0; k < 3; k++) {
        gs_sim_snapshot(others[k], &sk);
        assert_int_equal(sk.collisions, s0.collisions);
        assert_memory_equal(s0.x, sk.x, sizeof(double) * s0.n);
        assert_memory_equal(s0.y, sk.y, sizeof(double) * s0.n);
        assert_memory_equal(s0.vx, sk.vx, sizeof(double) * s0.n);
        assert_memory_equal(s0.vy, sk.vy, sizeof(double) * s0.n);
        assert_int_equal(gs_sim_stats_get(others[k]).velocity_updates,
                         gs_sim_stats_get(sims[0]).velocity_updates);
    }
    assert_int_equal(gs_sim_check(sims[0], 1e-9), GS_OK);
    for (int k = 0; k < 3; k++)
        gs_sim_free(sims[k]);
    gs_sim_free(resumed);
}

static void thread_count_does_not_change_results(void **state)
{
    (void)state;
    same_bits_for_any_thread_count(GS_INTEGRATOR_EXACT);
}

static void sweep_results_do_not_depend_on_the_thread_count(void **state)
{
    (void)state;
    same_bits_for_any_thread_count(GS_INTEGRATOR_SWEEP);
}

/* The symmetric scheme's first half step at the start and its fused steps draw from the
   blocks' generators in particle order: any thread count gives the same bits. */
static void strang_results_do_not_depend_on_the_thread_count(void **state)
{
    (void)state;
    same_bits_for_any_thread_count(GS_INTEGRATOR_STRANG);
}

/* threads = 0 runs one thread per core of the process's affinity mask: narrowed to one core
   (as taskset or a Slurm allocation narrows it), the end of an epoch stays on this thread. */
static void zero_threads_run_one_per_core_the_process_may_run_on(void **state)
{
    (void)state;
    cpu_set_t all, one;
    assert_int_equal(sched_getaffinity(0, sizeof all, &all), 0);
    assert_int_equal(gs_sim_cores_available(), CPU_COUNT(&all));
    CPU_ZERO(&one);
    for (int c = 0; c < CPU_SETSIZE; c++)
        if (CPU_ISSET(c, &all)) {
            CPU_SET(c, &one);
            break;
        }
    gs_sim_def d = standard_box(0.09, 0.045, 400, 1400);
    d.threads = 0;
    assert_int_equal(gs_sim_def_resolve(&d), GS_OK);
    assert_int_equal(sched_setaffinity(0, sizeof one, &one), 0);
    assert_int_equal(gs_sim_cores_available(), 1);
    gs_sim *sim;
    assert_int_equal(gs_sim_create(&d, 21, &sim), GS_OK);
    assert_null(sim->workers);
    gs_sim_free(sim);
    assert_int_equal(sched_setaffinity(0, sizeof all, &all), 0);
    assert_int_equal(gs_sim_create(&d, 21, &sim), GS_OK);
    if (CPU_COUNT(&all) > 1)
        assert_non_null(sim->workers);
    gs_sim_free(sim);
}

/* The dilute elastic p gas with the tray still (the standard preset with n_c = 0, n_p = 400,
   r_pp = r_pw = 1, tray amplitude 0, the end walls' A1 kept at 1.74e-4 m) must sit at the bath
   variance sigma^2/(m gamma) per component. Returns <v^2>/bath - 1 over both components of
   samples every 0.13 s from 5 s to `duration`, and the standard error of that mean. */
static double dilute_gas_bias(int integrator, double update_fraction, double duration,
                              double *error)
{
    gs_sim_def d = gs_sim_def_default();
    d.n_c = 0;
    d.n_p = 400;
    d.r_pp = d.r_pw = 1;
    d.tray_amplitude = 0;
    d.end_wall_amplitude = 1.74e-4;
    d.init_method = GS_INIT_RANDOM;
    d.integrator = integrator;
    d.update_fraction = update_fraction;
    assert_int_equal(gs_sim_def_resolve(&d), GS_OK);
    gs_sim *sim;
    assert_int_equal(gs_sim_create(&d, 1, &sim), GS_OK);
    double bath = gs_sim_def_bath_variance(&d, GS_SPECIES_P, 0);
    /* one mean per sweep interval: the values of one interval are correlated, those of two
       are not (they are e^{-h/tau} = e^{-5} apart at update_fraction 10) */
    double h = gs_sim_def_sweep_interval(&d), sum = 0, sq = 0, block = 0;
    long blocks = 0, in_block = 0;
    long first = (long)ceil(5.0 / h), last = (long)floor(duration / h);
    for (long e = first; e < last; e++) {
        for (int k = 0; k < 2; k++) {
            /* two instants inside each interval, at fixed fractions of it */
            assert_int_equal(gs_sim_advance(sim, ((double)e + 0.25 + 0.5 * k) * h), GS_OK);
            gs_snapshot snap;
            gs_sim_snapshot(sim, &snap);
            double m = 0;
            for (size_t i = 0; i < snap.n; i++)
                m += snap.vx[i] * snap.vx[i] + snap.vy[i] * snap.vy[i];
            block += m / (2.0 * (double)snap.n);
            in_block++;
        }
        sum += block / (double)in_block;
        sq += (block / (double)in_block) * (block / (double)in_block);
        block = 0;
        in_block = 0;
        blocks++;
    }
    double mean = sum / (double)blocks;
    *error = sqrt((sq / (double)blocks - mean * mean) / (double)(blocks - 1)) / bath;
    gs_sim_free(sim);
    return mean / bath - 1;
}

/* Stepped only at the sweep instants, over the fixed interval, the gas cannot drift whatever the
   interval: between sweeps elastic collisions keep the kinetic energy, and the exact step maps
   a mean <v^2> = s^2 onto itself. */
static void sweep_keeps_a_dilute_elastic_gas_at_the_bath_at_update_fraction_10(void **state)
{
    (void)state;
    double error, bias = dilute_gas_bias(GS_INTEGRATOR_SWEEP, 10, 150, &error);
    printf("sweep, update_fraction 10: <v^2>/bath - 1 = %+.2f %% +- %.2f %%\n", 100 * bias,
           100 * error);
    assert_true(error < 0.005);
    assert_true(fabs(bias) < 0.02);
}

/* The symmetric scheme keeps sweep's guarantee: its fused steps have the one fixed length h
   (from one epoch's middle to the next's), so the exact step still maps <v^2> = s^2 onto itself
   and elastic collisions keep it between sweeps, at a fine interval as at a coarse one. */
static void strang_keeps_a_dilute_elastic_gas_at_the_bath_at_update_fractions_1_and_10(void **state)
{
    (void)state;
    double e10, b10 = dilute_gas_bias(GS_INTEGRATOR_STRANG, 10, 150, &e10);
    double e1, b1 = dilute_gas_bias(GS_INTEGRATOR_STRANG, 1, 40, &e1);
    printf("strang: <v^2>/bath - 1 = %+.2f %% +- %.2f %% at 10, %+.2f %% +- %.2f %% at 1\n",
           100 * b10, 100 * e10, 100 * b1, 100 * e1);
    assert_true(e10 < 0.005 && e1 < 0.005);
    assert_true(fabs(b10) < 0.02);
    assert_true(fabs(b1) < 0.015);
}

/* The paper's rule of when to step (at collisions, else every sweep interval) holds a fast
   particle's velocity for a shorter time than a slow one's, so time averages weight slow
   velocities more: with the exact step the gas sits about 11 % below the bath at
   update_fraction 10 and at it within 1 % at 1. A property of the rule that `exact` keeps. */
static void exact_keeps_the_paper_rule_bias_of_a_dilute_gas(void **state)
{
    (void)state;
    double e10, b10 = dilute_gas_bias(GS_INTEGRATOR_EXACT, 10, 150, &e10);
    double e1, b1 = dilute_gas_bias(GS_INTEGRATOR_EXACT, 1, 40, &e1);
    printf("exact: <v^2>/bath - 1 = %+.2f %% +- %.2f %% at 10, %+.2f %% +- %.2f %% at 1\n",
           100 * b10, 100 * e10, 100 * b1, 100 * e1);
    assert_true(e10 < 0.005 && e1 < 0.005);
    assert_true(b10 > -0.16 && b10 < -0.07);
    assert_true(fabs(b1) < 0.015);
}

/* The engine renumbers particles in space as the run goes; snapshots keep the particles' own
   numbers: the c's first, each species with its radius and mass, and the positions continuous
   across a renumbering (no particle jumps between two snapshots one update apart). */
static void snapshots_keep_particle_numbers_across_reordering(void **state)
{
    (void)state;
    gs_sim_def d = standard_box(0.09, 0.045, 200, 1100);
    assert_int_equal(gs_sim_def_resolve(&d), GS_OK);
    gs_sim *sim;
    assert_int_equal(gs_sim_create(&d, 4, &sim), GS_OK);
    size_t n = (size_t)(d.n_c + d.n_p);
    double *x0 = malloc(sizeof(double) * n), *y0 = malloc(sizeof(double) * n);
    double step = 2.6e-4; /* one update interval: epochs 255 -> 256 renumber */
    for (int k = 0; k < 4; k++) {
        double t = (256.0 * (k + 1) - 0.5) * step;
        assert_int_equal(gs_sim_advance(sim, t), GS_OK);
        gs_snapshot s;
        assert_int_equal(gs_sim_snapshot(sim, &s), GS_OK);
        memcpy(x0, s.x, sizeof(double) * n);
        memcpy(y0, s.y, sizeof(double) * n);
        assert_int_equal(gs_sim_advance(sim, t + step), GS_OK);
        assert_int_equal(gs_sim_snapshot(sim, &s), GS_OK);
        double worst = 0;
        for (size_t i = 0; i < n; i++) {
            int c = i < (size_t)d.n_c;
            assert_int_equal(s.species[i], c ? GS_SPECIES_C : GS_SPECIES_P);
            assert_true(s.radius[i] == d.species[c ? GS_SPECIES_C : GS_SPECIES_P].radius);
            worst = fmax(worst, hypot(s.x[i] - x0[i], s.y[i] - y0[i]));
        }
        /* a step of 2.6e-4 s at well under 1 m/s moves nobody by a radius */
        assert_true(worst < 1e-4);
        assert_int_equal(gs_sim_check(sim, 1e-9), GS_OK);
    }
    free(x0);
    free(y0);
    gs_sim_free(sim);
}

static void impossible_definitions_are_refused(void **state)
{
    (void)state;
    gs_sim_def d = gs_sim_def_default();
    d.species[GS_SPECIES_C].mass = -1;
    assert_int_equal(gs_sim_def_resolve(&d), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "[c] mass"));
    d = gs_sim_def_default();
    d.n_p = -1;
    d.compacity = 0.95;
    assert_int_equal(gs_sim_def_resolve(&d), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "beyond what fits"));
    d = gs_sim_def_default();
    d.n_c = 10;
    d.n_p = 10;
    assert_int_equal(gs_sim_def_resolve(&d), GS_OK);
    gs_sim *sim;
    assert_int_equal(gs_sim_create(&d, 1, &sim), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "method = random"));
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(a_cut_checkpoint_is_an_error_not_an_abort),
        cmocka_unit_test(impossible_checkpoints_are_refused),
        cmocka_unit_test(a_stop_between_events_changes_nothing),
        cmocka_unit_test(elastic_disks_conserve_energy_over_a_million_collisions),
        cmocka_unit_test(homogeneous_cooling_follows_haffs_law),
        cmocka_unit_test(elastic_pressure_matches_henderson_at_half_packing),
        cmocka_unit_test(bath_sets_velocity_variance_and_correlation_time),
        cmocka_unit_test(vector_noise_reading_halves_the_bath_variance),
        cmocka_unit_test(tc_model_keeps_dense_inelastic_systems_moving),
        cmocka_unit_test(without_tc_inelastic_collapse_is_reported),
        cmocka_unit_test(checkpoint_resumes_bit_for_bit),
        cmocka_unit_test(checkpoints_keep_their_sweep_generator),
        cmocka_unit_test(older_checkpoints_resume_without_the_species_counts),
        cmocka_unit_test(equal_disks_collide_by_species_in_proportion_to_their_pairs),
        cmocka_unit_test(one_species_runs_count_only_their_own_pairs),
        cmocka_unit_test(thread_count_does_not_change_results),
        cmocka_unit_test(sweep_checkpoint_resumes_bit_for_bit),
        cmocka_unit_test(sweep_results_do_not_depend_on_the_thread_count),
        cmocka_unit_test(sweep_keeps_a_dilute_elastic_gas_at_the_bath_at_update_fraction_10),
        cmocka_unit_test(strang_checkpoint_resumes_bit_for_bit),
        cmocka_unit_test(strang_results_do_not_depend_on_the_thread_count),
        cmocka_unit_test(
            strang_keeps_a_dilute_elastic_gas_at_the_bath_at_update_fractions_1_and_10),
        cmocka_unit_test(exact_keeps_the_paper_rule_bias_of_a_dilute_gas),
        cmocka_unit_test(snapshots_keep_particle_numbers_across_reordering),
        cmocka_unit_test(impossible_definitions_are_refused),
        cmocka_unit_test(zero_threads_run_one_per_core_the_process_may_run_on),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
