/* Simulation-core benchmarks (make bench): collisions per CPU-second for elastic hard disks and
   simulated seconds per wall second for the paper's systems. */
#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "granseg/clock.h"
#include "granseg/sim.h"

/* A knob of the environment (the table in tests/bench/README.md): its number, or `dflt` when
   unset; a value that is not a number within [lo, hi] ends the run with a message. */
static double knob(const char *name, double dflt, double lo, double hi)
{
    const char *text = getenv(name);
    if (!text)
        return dflt;
    char *end = NULL;
    double v = strtod(text, &end);
    if (end == text || *end || !(v >= lo && v <= hi)) {
        fprintf(stderr, "bench_sim: %s=%s: not a number in [%g, %g]\n", name, text, lo, hi);
        exit(2);
    }
    return v;
}

static void elastic(double phi, long n, double target_collisions, double skin)
{
    gs_sim_def d = gs_sim_def_default();
    double rs = 1.0, rl = 1.4;
    double area = (double)n / 2 * M_PI * (rs * rs + rl * rl) / phi;
    d.lx = sqrt(area);
    d.ly = sqrt(area);
    d.n_c = n / 2;
    d.n_p = n / 2;
    for (int s = 0; s < GS_SPECIES_COUNT; s++) {
        d.species[s].mass = 1;
        d.species[s].gamma = d.species[s].sigma_x = d.species[s].sigma_y = 0;
        d.species[s].driven = 0;
    }
    d.species[GS_SPECIES_C].radius = rl;
    d.species[GS_SPECIES_P].radius = rs;
    d.r_cc = d.r_cp = d.r_pp = d.r_cw = d.r_pw = 1;
    d.tray_amplitude = 0;
    d.tc = 0;
    d.velocity_rms = 1;
    d.skin = skin; /* 0: the rule of [method] skin = 0 */
    d.init_method = GS_INIT_PAPER;
    if (gs_sim_def_resolve(&d)) {
        fprintf(stderr, "%s\n", gs_last_error());
        exit(1);
    }
    gs_sim *sim;
    if (gs_sim_create(&d, 7, &sim)) {
        fprintf(stderr, "%s\n", gs_last_error());
        exit(1);
    }
    /* warm up, then measure */
    double t = 0;
    while (gs_sim_stats_get(sim).pair_collisions < (uint64_t)(n * 20)) {
        t += 0.1;
        gs_sim_advance(sim, t);
    }
    gs_sim_stats s0 = gs_sim_stats_get(sim);
    double c0 = gs_cpu_seconds();
    while (gs_sim_stats_get(sim).pair_collisions - s0.pair_collisions < target_collisions) {
        t += 0.1;
        gs_sim_advance(sim, t);
    }
    double cpu = gs_cpu_seconds() - c0;
    gs_sim_stats s1 = gs_sim_stats_get(sim);
    double coll = (double)(s1.pair_collisions - s0.pair_collisions);
    printf("| elastic disks N=%ld, 50:50, ratio 1.4, phi=%.2f | %.3g collisions | %.2f M "
           "collisions/CPU-s | %.2f events/collision, %.3g rebuilds/collision, %.2g wall "
           "collisions/collision, skin %.3g R_min |\n",
           n, phi, coll, coll / cpu / 1e6, (double)(s1.events - s0.events) / coll,
           (double)(s1.list_rebuilds - s0.list_rebuilds) / coll,
           (double)(s1.wall_collisions - s0.wall_collisions) / coll, d.skin);
    gs_sim_free(sim);
}

static void standard(const char *name, double lx, double ly, long nc, long np, int integrator,
                     double duration)
{
    gs_sim_def d = gs_sim_def_default();
    d.lx = lx;
    d.ly = ly;
    d.n_c = nc;
    d.n_p = np;
    d.integrator = integrator;
    d.tray_amplitude = knob("GRANSEG_BENCH_TRAY_AMPLITUDE", d.tray_amplitude, 0, 1);
    d.threads = (long)knob("GRANSEG_BENCH_THREADS", (double)d.threads, 0, 64);
    if (gs_sim_def_resolve(&d)) {
        fprintf(stderr, "%s\n", gs_last_error());
        exit(1);
    }
    gs_sim *sim;
    if (gs_sim_create(&d, 3, &sim)) {
        fprintf(stderr, "%s\n", gs_last_error());
        exit(1);
    }
    gs_sim_advance(sim, 0.2);
    gs_sim_stats s0 = gs_sim_stats_get(sim);
    double w0 = gs_wall_seconds(), c0 = gs_cpu_seconds();
    gs_status st = gs_sim_advance(sim, 0.2 + duration);
    double wall = gs_wall_seconds() - w0, cpu = gs_cpu_seconds() - c0;
    gs_sim_stats s1 = gs_sim_stats_get(sim);
    if (st)
        fprintf(stderr, "%s\n", gs_last_error());
    printf("| %s C=%.4f, %s | %.3f sim-s/wall-s | %.3f sim-s/CPU-s | %.3g collisions/sim-s | "
           "%.3g updates/sim-s | %.3g events/sim-s, %.3g re-lists/sim-s |\n",
           name, d.compacity, integrator ? "exact" : "paper", duration / wall, duration / cpu,
           (double)(s1.pair_collisions + s1.wall_collisions - s0.pair_collisions -
                    s0.wall_collisions) /
               duration,
           (double)(s1.velocity_updates - s0.velocity_updates) / duration,
           (double)(s1.events - s0.events) / duration,
           (double)(s1.list_rebuilds - s0.list_rebuilds) / duration);
    gs_sim_free(sim);
}

/* Reads the value after option argv[*a] as a number within [lo, hi], or exits with a message. */
static double number_arg(int argc, char **argv, int *a, double lo, double hi)
{
    const char *name = argv[*a];
    char *end = NULL;
    double v = *a + 1 < argc ? strtod(argv[++*a], &end) : NAN;
    if (!end || *end || !(v >= lo && v <= hi)) {
        fprintf(stderr, "bench_sim: %s takes a number in [%g, %g]\n", name, lo, hi);
        exit(2);
    }
    return v;
}

/* --quick: shorter runs; --case NAME (elastic, quarter, full): one case only, for profiling.
   --phi F, --n N and --collisions C set the elastic case's packing fraction, disk count and
   measured collisions (default 0.70, 10000, 1e7), so that it can be run beside a peer code on
   the same system; --skin S its neighbour-list skin in units of the smallest radius (default
   0: the skin the system's density gives, as for any preset). */
int main(int argc, char **argv)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    int quick = 0;
    const char *only = NULL;
    double phi = 0.70, n = 10000, collisions = 0, skin = 0;
    for (int a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--quick") == 0)
            quick = 1;
        else if (strcmp(argv[a], "--elastic") == 0)
            only = "elastic";
        else if (strcmp(argv[a], "--case") == 0 && a + 1 < argc)
            only = argv[++a];
        else if (strcmp(argv[a], "--phi") == 0)
            phi = number_arg(argc, argv, &a, 0.01, 0.80);
        else if (strcmp(argv[a], "--n") == 0)
            n = number_arg(argc, argv, &a, 2, 1e7);
        else if (strcmp(argv[a], "--collisions") == 0)
            collisions = number_arg(argc, argv, &a, 1, 1e12);
        else if (strcmp(argv[a], "--skin") == 0)
            skin = number_arg(argc, argv, &a, 0, 10);
        else {
            fprintf(stderr, "usage: bench_sim [--quick] [--case elastic|quarter|full] [--phi F] "
                            "[--n N] [--collisions C] [--skin S]\n");
            return 2;
        }
    }
    if (collisions == 0)
        collisions = quick ? 1e6 : 1e7;
    printf("| case | work | speed | |\n|---|---|---|---|\n");
    if (!only || strcmp(only, "elastic") == 0)
        elastic(phi, 2 * (long)(n / 2), collisions, skin);
    for (int integrator = 0; integrator < 2; integrator++) {
        if (!only || strcmp(only, "quarter") == 0)
            standard("quarter", 0.09, 0.045, 400, 2200, integrator, quick ? 0.2 : 1.0);
        if (!only || strcmp(only, "full") == 0)
            standard("full", 0.18, 0.09, 1600, 9600, integrator, quick ? 0.1 : 0.5);
    }
    return 0;
}
