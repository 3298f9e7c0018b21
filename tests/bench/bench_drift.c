/* The temperature drift of the velocity-update schemes against the update interval, and its
   cause (make bench runs a short version; --full gives the table and the plots).

   Two systems: the dilute elastic p gas with the tray still (presets/standard.ini with
   init.method=random, system.n_c=0, system.n_p=400, restitution.pp=1, restitution.pw=1,
   tray.amplitude=0; 60 s, velocities sampled every 0.37 s after 5 s), whose exact answer is
   the bath variance sigma^2/(m gamma) per component, and the standard quarter tray (0.09 x
   0.045 m, n_c 400, n_p 2200), measured on <v_y^2> (the tray drives x only) against its value
   at update_fraction 0.0025.

   The split. Under the paper's rule (paper, exact) a particle's velocity is stepped at each of
   its collisions and at a sweep when not stepped for a sweep interval, and is held between
   steps, so a step observer sees every held velocity v_k with the time d_k it was held:
     H = sum v_k^2 d_k / sum d_k   the time average of the held values (what samples at fixed
                                   instants see),
     S = sum v_k^2 / K             the average over holds, each counted once.
   H / S - 1 is the time-weighting of held velocities: a fast particle collides sooner and
   holds its velocity for a shorter time. S against the bath (gas) or the reference (tray) is
   everything else. F, the mean of v^2 just after the steps, shows where S comes from: the
   step over a hold of d relaxes by e^{-2 d/tau}, and d is shorter for fast particles, so the
   steps themselves return hotter values than the bath, F - s^2 = <(v_k^2 - s^2) e^{-2 d_k/tau}>
   over holds (E below is that prediction from the observed holds). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "granseg/clock.h"
#include "granseg/fs_util.h"
#include "granseg/plot.h"
#include "granseg/scene.h"
#include "granseg/sim.h"
#include "sim/engine.h"

typedef struct hold_sums {
    double time, v2_time, v2, fresh2, count, predicted;
} hold_sums;

typedef struct observer {
    int active;
    int axes;       ///< 1: y only; 2: x and y
    double s2[2];   ///< bath variance per species (the gas) for E
    double tau[2];  ///< per species
    hold_sums h[2]; ///< per species
} observer;

static void on_step(void *arg, const gs_sim *sim, uint32_t i, double d, double vx, double vy)
{
    observer *o = arg;
    if (!o->active)
        return;
    int s = sim->species[i];
    hold_sums *h = &o->h[s];
    double held = vy * vy, fresh = sim->p[i].vy * sim->p[i].vy;
    if (o->axes == 2) {
        held = (held + vx * vx) / 2;
        fresh = (fresh + sim->p[i].vx * sim->p[i].vx) / 2;
    }
    h->time += d;
    h->v2_time += held * d;
    h->v2 += held;
    h->fresh2 += fresh;
    h->count += 1;
    h->predicted += (held - o->s2[s]) * exp(-2 * d / o->tau[s]);
}

typedef struct result {
    double vx2[2], vy2[2], err_x[2], err_y[2]; ///< sample means of <v^2> per species, errors
    double cpu;
    hold_sums h[2];
    int has_holds;
} result;

/* Runs one setting; samples <v_x^2>, <v_y^2> per species at fixed instants from t0 to t1. */
static int run_one(const char *preset, char **ov, size_t n_ov, double t0, double t1, double dt,
                   int axes, result *r)
{
    gs_scene scene;
    if (gs_scene_load(preset, ov, n_ov, &scene)) {
        fprintf(stderr, "bench_drift: %s\n", gs_last_error());
        return 0;
    }
    gs_sim *sim;
    if (gs_sim_create(&scene.sim, (uint64_t)scene.run.seed, &sim)) {
        fprintf(stderr, "bench_drift: %s\n", gs_last_error());
        return 0;
    }
    observer o = {.axes = axes};
    for (int s = 0; s < 2; s++) {
        o.s2[s] = gs_sim_def_bath_variance(&scene.sim, (gs_species)s, 1);
        o.tau[s] = gs_sim_def_tau(&scene.sim, (gs_species)s);
    }
    gs_engine_observe_steps(sim, on_step, &o);
    memset(r, 0, sizeof *r);
    double sum[2][2] = {{0}}, sq[2][2] = {{0}};
    long samples = 0;
    double c0 = gs_cpu_seconds();
    int ok = gs_sim_advance(sim, t0) == GS_OK;
    o.active = 1;
    for (long k = 0; ok; k++) {
        double t = t0 + (double)k * dt;
        if (t > t1)
            break;
        if (gs_sim_advance(sim, t)) {
            fprintf(stderr, "bench_drift: %s\n", gs_last_error());
            ok = 0;
            break;
        }
        gs_snapshot snap;
        gs_sim_snapshot(sim, &snap);
        double m[2][2] = {{0}}, n[2] = {0};
        for (size_t i = 0; i < snap.n; i++) {
            int s = snap.species[i];
            m[s][0] += snap.vx[i] * snap.vx[i];
            m[s][1] += snap.vy[i] * snap.vy[i];
            n[s]++;
        }
        for (int s = 0; s < 2; s++)
            for (int a = 0; a < 2; a++) {
                double v = n[s] > 0 ? m[s][a] / n[s] : 0;
                sum[s][a] += v;
                sq[s][a] += v * v;
            }
        samples++;
    }
    r->cpu = gs_cpu_seconds() - c0;
    for (int s = 0; s < 2 && samples > 1; s++) {
        double mean[2], err[2];
        for (int a = 0; a < 2; a++) {
            mean[a] = sum[s][a] / (double)samples;
            double var = (sq[s][a] - sum[s][a] * mean[a]) / (double)(samples - 1);
            err[a] = sqrt(fmax(var, 0) / (double)samples);
        }
        r->vx2[s] = mean[0];
        r->vy2[s] = mean[1];
        r->err_x[s] = err[0];
        r->err_y[s] = err[1];
        r->h[s] = o.h[s];
    }
    r->has_holds = scene.sim.integrator != GS_INTEGRATOR_SWEEP;
    gs_sim_free(sim);
    return ok;
}

static const char *const schemes[] = {"paper", "exact", "sweep"};

#define MAX_FRACTIONS 16

typedef struct series {
    size_t n;
    double x[MAX_FRACTIONS], y[MAX_FRACTIONS], e[MAX_FRACTIONS];
} series;

static void push(series *s, double x, double y, double e)
{
    if (s->n < MAX_FRACTIONS) {
        s->x[s->n] = x;
        s->y[s->n] = y;
        s->e[s->n] = e;
        s->n++;
    }
}

static int plot(const char *stem, const char *title, const char *y_label, series *total,
                series *weight, series *rest)
{
    gs_plot_curve curves[5];
    size_t n = 0;
    const char *names[3] = {"paper: total", "exact: total", "sweep: total"};
    for (int k = 0; k < 3; k++)
        if (total[k].n)
            curves[n++] = (gs_plot_curve){.label = names[k],
                                          .n = total[k].n,
                                          .x = total[k].x,
                                          .y = total[k].y,
                                          .err = total[k].e,
                                          .points = 1,
                                          .line = 1};
    if (weight->n)
        curves[n++] = (gs_plot_curve){.label = "exact: time-weighting H/S-1",
                                      .n = weight->n,
                                      .x = weight->x,
                                      .y = weight->y,
                                      .points = 1,
                                      .line = 1};
    if (rest->n)
        curves[n++] = (gs_plot_curve){.label = "exact: the rest (per hold)",
                                      .n = rest->n,
                                      .x = rest->x,
                                      .y = rest->y,
                                      .points = 1,
                                      .line = 1};
    gs_plot_def def = gs_plot_def_default();
    def.title = title;
    def.x_label = "log10 update_fraction";
    def.y_label = y_label;
    if (gs_plot_write(&def, curves, n, stem)) {
        fprintf(stderr, "bench_drift: %s\n", gs_last_error());
        return 0;
    }
    return 1;
}

/* The gas: every scheme at every interval, biases against the bath. */
static int gas(const char *preset, const double *fr, size_t nf, double duration, const char *dir,
               FILE *csv)
{
    series total[3] = {{0}}, weight = {0}, rest = {0};
    printf("\n| system | integrator | update_fraction | <vx^2>/bath-1 | <vy^2>/bath-1 | +- | "
           "H/S-1 (time-weighting) | S/bath-1 (rest) | F/bath-1 | E/bath (predicted F) | "
           "CPU s |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int k = 0; k < 3; k++)
        for (size_t f = 0; f < nf; f++) {
            if (k == GS_INTEGRATOR_PAPER && fr[f] > 1)
                continue; /* its Euler step is refused there */
            char o[8][96];
            char *ov[8];
            snprintf(o[0], 96, "init.method=random");
            snprintf(o[1], 96, "system.n_c=0");
            snprintf(o[2], 96, "system.n_p=400");
            snprintf(o[3], 96, "restitution.pp=1");
            snprintf(o[4], 96, "restitution.pw=1");
            snprintf(o[5], 96, "tray.amplitude=0");
            snprintf(o[6], 96, "method.integrator=%s", schemes[k]);
            snprintf(o[7], 96, "method.update_fraction=%g", fr[f]);
            for (int j = 0; j < 8; j++)
                ov[j] = o[j];
            result r;
            if (!run_one(preset, ov, 8, 5.0, duration, 0.37, 2, &r))
                return 0;
            gs_scene scene;
            gs_scene_load(preset, ov, 8, &scene);
            double b = gs_sim_def_bath_variance(&scene.sim, GS_SPECIES_P, 0);
            const hold_sums *h = &r.h[GS_SPECIES_P];
            double bx = r.vx2[1] / b - 1, by = r.vy2[1] / b - 1, err = r.err_x[1] / b;
            double H = h->v2_time / h->time, S = h->v2 / h->count, F = h->fresh2 / h->count;
            double E = 1 + h->predicted / h->count / b;
            if (r.has_holds)
                printf("| gas | %s | %g | %+.2f %% | %+.2f %% | %.2f %% | %+.2f %% | %+.2f %% | "
                       "%+.2f %% | %+.2f %% | %.1f |\n",
                       schemes[k], fr[f], 100 * bx, 100 * by, 100 * err, 100 * (H / S - 1),
                       100 * (S / b - 1), 100 * (F / b - 1),
                       /* the prediction holds for the exact step only */
                       k == GS_INTEGRATOR_EXACT ? 100 * (E - 1) : NAN, r.cpu);
            else
                printf("| gas | %s | %g | %+.2f %% | %+.2f %% | %.2f %% | - | - | - | - | %.1f "
                       "|\n",
                       schemes[k], fr[f], 100 * bx, 100 * by, 100 * err, r.cpu);
            fprintf(csv, "gas,%s,%g,p,%.6g,%.6g,%.3g,%.6g,%.6g,%.6g,%.3f\n", schemes[k], fr[f], bx,
                    by, err, r.has_holds ? H / S - 1 : NAN, r.has_holds ? S / b - 1 : NAN,
                    r.has_holds ? F / b - 1 : NAN, r.cpu);
            fflush(stdout);
            double lx = log10(fr[f]);
            /* the paper's Euler step at update_fraction 1 (+38 %) would flatten the rest */
            if (k != GS_INTEGRATOR_PAPER || fr[f] <= 0.2)
                push(&total[k], lx, 100 * ((bx + by) / 2), 100 * err / sqrt(2));
            if (k == GS_INTEGRATOR_EXACT) {
                push(&weight, lx, 100 * (H / S - 1), 0);
                push(&rest, lx, 100 * (S / b - 1), 0);
            }
        }
    char stem[1024];
    snprintf(stem, sizeof stem, "%s/drift_gas", dir);
    return plot(stem, "dilute elastic p gas, tray still: <v^2> / bath - 1 (paper to 0.2)",
                "bias of <v^2> [%] (x, y mean)", total, &weight, &rest);
}

/* The quarter tray: <v_y^2> per species against each scheme's own value at the reference
   interval fr[0]; the split of the paper's rule as differences of H/S and of S. */
static int tray(const char *preset, const double *fr, size_t nf, double t0, double t1,
                const char *dir, FILE *csv)
{
    series total[2][3] = {{{0}}}, weight[2] = {{0}}, rest[2] = {{0}};
    printf(
        "\n| system | integrator | update_fraction | species | <vy^2>/ref-1 | +- | H/S-1 "
        "(time-weighting) | S/S_ref-1 (rest) | CPU s |\n|---|---|---|---|---|---|---|---|---|\n");
    for (int k = 0; k < 3; k++) {
        result ref = {0};
        for (size_t f = 0; f < nf; f++) {
            char o[6][96];
            char *ov[6];
            snprintf(o[0], 96, "system.lx=0.09");
            snprintf(o[1], 96, "system.ly=0.045");
            snprintf(o[2], 96, "system.n_c=400");
            snprintf(o[3], 96, "system.n_p=2200");
            snprintf(o[4], 96, "method.integrator=%s", schemes[k]);
            snprintf(o[5], 96, "method.update_fraction=%g", fr[f]);
            for (int j = 0; j < 6; j++)
                ov[j] = o[j];
            result r;
            if (!run_one(preset, ov, 6, t0, t1, 0.0137, 1, &r))
                return 0;
            if (f == 0)
                ref = r;
            for (int s = 0; s < 2; s++) {
                const hold_sums *h = &r.h[s], *hr = &ref.h[s];
                double bias = r.vy2[s] / ref.vy2[s] - 1;
                double err =
                    f == 0 ? r.err_y[s] / r.vy2[s] : hypot(r.err_y[s], ref.err_y[s]) / ref.vy2[s];
                double w = h->v2_time / h->time / (h->v2 / h->count) - 1;
                double rs = (h->v2 / h->count) / (hr->v2 / hr->count) - 1;
                printf("| tray | %s | %g | %c | %+.2f %% | %.2f %% | ", schemes[k], fr[f],
                       s ? 'p' : 'c', 100 * bias, 100 * err);
                if (r.has_holds)
                    printf("%+.2f %% | %+.2f %% | %.1f |\n", 100 * w, 100 * rs, r.cpu);
                else
                    printf("- | - | %.1f |\n", r.cpu);
                fprintf(csv, "tray,%s,%g,%c,,%.6g,%.3g,%.6g,%.6g,,%.3f\n", schemes[k], fr[f],
                        s ? 'p' : 'c', bias, err, r.has_holds ? w : NAN, r.has_holds ? rs : NAN,
                        r.cpu);
                double lx = log10(fr[f]);
                push(&total[s][k], lx, 100 * bias, 100 * err);
                if (k == GS_INTEGRATOR_EXACT) {
                    push(&weight[s], lx, 100 * w, 0);
                    push(&rest[s], lx, 100 * rs, 0);
                }
            }
            fflush(stdout);
        }
    }
    for (int s = 0; s < 2; s++) {
        char stem[1024], title[128];
        snprintf(stem, sizeof stem, "%s/drift_tray_%c", dir, s ? 'p' : 'c');
        snprintf(title, sizeof title, "quarter tray, %c's: <v_y^2> against update_fraction %g",
                 s ? 'p' : 'c', fr[0]);
        if (!plot(stem, title, "bias of <v_y^2> [%]", total[s], &weight[s], &rest[s]))
            return 0;
    }
    return 1;
}

/* Cost on the standard quarter tray: each setting runs `span` simulated seconds after 0.3 s,
   the settings interleaved and repeated `rounds` times, so that a machine shared with other
   work slows them alike; the least CPU time of each counts. Speed is relative to the paper's
   setting (`paper` at 0.01). */
static int speed(const char *preset, double span, int rounds)
{
    static const char *const settings[][2] = {
        {"paper", "0.01"}, {"exact", "0.01"}, {"exact", "0.02"},  {"sweep", "0.01"},
        {"sweep", "0.02"}, {"sweep", "0.05"}, {"sweep", "0.1"},   {"sweep", "0.2"},
        {"sweep", "1"},    {"exact", "1"},    {"strang", "0.05"}, {"strang", "0.1"}};
    enum { N = sizeof settings / sizeof settings[0] };
    double best[N], collisions[N], updates[N];
    for (int k = 0; k < N; k++)
        best[k] = INFINITY;
    for (int round = 0; round < rounds; round++)
        for (int k = 0; k < N; k++) {
            char o[6][96];
            char *ov[6];
            snprintf(o[0], 96, "system.lx=0.09");
            snprintf(o[1], 96, "system.ly=0.045");
            snprintf(o[2], 96, "system.n_c=400");
            snprintf(o[3], 96, "system.n_p=2200");
            snprintf(o[4], 96, "method.integrator=%s", settings[k][0]);
            snprintf(o[5], 96, "method.update_fraction=%s", settings[k][1]);
            for (int j = 0; j < 6; j++)
                ov[j] = o[j];
            gs_scene scene;
            gs_sim *sim;
            if (gs_scene_load(preset, ov, 6, &scene) ||
                gs_sim_create(&scene.sim, (uint64_t)scene.run.seed, &sim)) {
                fprintf(stderr, "bench_drift: %s\n", gs_last_error());
                return 0;
            }
            int ok = gs_sim_advance(sim, 0.3) == GS_OK;
            gs_sim_stats s0 = gs_sim_stats_get(sim);
            double c0 = gs_cpu_seconds();
            ok = ok && gs_sim_advance(sim, 0.3 + span) == GS_OK;
            double cpu = gs_cpu_seconds() - c0;
            gs_sim_stats s1 = gs_sim_stats_get(sim);
            gs_sim_free(sim);
            if (!ok) {
                fprintf(stderr, "bench_drift: %s\n", gs_last_error());
                return 0;
            }
            best[k] = fmin(best[k], cpu);
            collisions[k] = (double)(s1.pair_collisions + s1.wall_collisions - s0.pair_collisions -
                                     s0.wall_collisions) /
                            span;
            updates[k] = (double)(s1.velocity_updates - s0.velocity_updates) / span;
        }
    printf(
        "\n| integrator | update_fraction | CPU s per simulated s (least of %d) | speed vs paper "
        "0.01 | collisions / s | velocity steps / s |\n|---|---|---|---|---|---|\n",
        rounds);
    for (int k = 0; k < N; k++)
        printf("| %s | %s | %.3f | %.2fx | %.3g | %.3g |\n", settings[k][0], settings[k][1],
               best[k] / span, best[0] / best[k], collisions[k], updates[k]);
    return 1;
}

int main(int argc, char **argv)
{
    int full = 0;
    const char *only = NULL, *dir = "output/bench-drift", *preset = "presets/standard.ini";
    double tray_end = 3.0;
    for (int a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--full") == 0)
            full = 1;
        else if (strcmp(argv[a], "--case") == 0 && a + 1 < argc)
            only = argv[++a];
        else if (strcmp(argv[a], "--out") == 0 && a + 1 < argc)
            dir = argv[++a];
        else if (strcmp(argv[a], "--tray-duration") == 0 && a + 1 < argc)
            tray_end = atof(argv[++a]);
        else {
            fprintf(stderr,
                    "usage: bench_drift [--full] [--case gas|tray|speed] [--tray-duration T] "
                    "[--out DIR]\n");
            return 2;
        }
    }
    if (gs_fs_mkdir_p(dir)) {
        fprintf(stderr, "bench_drift: %s\n", gs_last_error());
        return 1;
    }
    char path[1024];
    snprintf(path, sizeof path, "%s/drift.csv", dir);
    FILE *csv = fopen(path, "w");
    if (!csv) {
        fprintf(stderr, "bench_drift: cannot write %s\n", path);
        return 1;
    }
    fprintf(csv, "system,integrator,update_fraction,species,bias_x,bias_y,err,time_weighting,"
                 "rest,fresh,cpu_s\n");
    static const double gas_full[] = {0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 1, 2, 5, 10};
    static const double gas_quick[] = {1, 10};
    static const double tray_full[] = {0.0025, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2};
    static const double tray_quick[] = {0.01, 0.1};
    int ok = 1;
    if (!only || strcmp(only, "gas") == 0)
        ok = full ? gas(preset, gas_full, 10, 60, dir, csv)
                  : gas(preset, gas_quick, 2, 15, dir, csv);
    if (ok && only && strcmp(only, "speed") == 0)
        ok = speed(preset, full ? 1.0 : 0.05, full ? 5 : 1);
    if (ok && (!only || strcmp(only, "tray") == 0))
        ok = full ? tray(preset, tray_full, 7, 0.5, 0.5 + tray_end, dir, csv)
                  : tray(preset, tray_quick, 2, 0.1, 0.2, dir, csv);
    fclose(csv);
    return ok ? 0 : 1;
}
