/* Stability at the extremes: one table of parameter extremes, each run through the same checks
   (no NaN, no overlap beyond 1e-9 R, events per simulated second and energy bounded) or
   required to fail with a clear status. The reduced form runs in CI; GRANSEG_STRESS=full (make
   stress) runs the long and large cases too. Cases the core gets wrong today carry a
   known_issue string: they are printed, never asserted, so that CI stays green while they
   are open. */
#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "granseg/sim.h"
#include "support/sim_fixtures.h"

/* Acceptable outcomes of a case, as bits. */
enum {
    OUT_OK = 1u << 0,          /* runs to its end, every check passes */
    OUT_STALLED = 1u << 1,     /* gs_sim_advance reports GS_ERR_STALLED (inelastic collapse) */
    OUT_REFUSED = 1u << 2,     /* gs_sim_def_resolve returns GS_ERR_INVALID */
    OUT_INIT_REFUSED = 1u << 3 /* gs_sim_create fails with a message (cannot place them) */
};

typedef struct stress_case {
    const char *name;
    void (*setup)(gs_sim_def *d);
    double t_reduced, t_full; /* simulated seconds; 0: not run in that form */
    unsigned expect;          /* OUT_* bits */
    int lone;                 /* one c at the centre, made with gs_sim_create_from */
    double var_lo, var_hi;    /* var_hi > 0: <v_p^2> / bath must lie in [var_lo, var_hi] */
    const char *known_issue;  /* non-NULL: the core misbehaves here; reported, not asserted */
} stress_case;

/* A ninth of the quarter-size standard system (same C = 0.669): 44 c's and 244 p's in
   0.03 x 0.015 m, small enough that every case of the reduced form takes about a second. */
static void base(gs_sim_def *d)
{
    *d = gs_sim_def_default();
    d->lx = 0.03;
    d->ly = 0.015;
    d->n_c = 44;
    d->n_p = 244;
}

static void all_r(gs_sim_def *d, double r)
{
    d->r_cc = d->r_cp = d->r_pp = d->r_cw = d->r_pw = r;
}

static void set_standard(gs_sim_def *d)
{
    (void)d;
}
static void set_r0_tc(gs_sim_def *d)
{
    all_r(d, 0);
}
static void set_r001_tc(gs_sim_def *d)
{
    all_r(d, 0.01);
}
static void set_r01_tc(gs_sim_def *d)
{
    all_r(d, 0.1);
}
static void set_r1_tc(gs_sim_def *d)
{
    all_r(d, 1);
}
static void set_r0_notc(gs_sim_def *d)
{
    all_r(d, 0);
    d->tc = 0;
}
static void set_r001_notc(gs_sim_def *d)
{
    all_r(d, 0.01);
    d->tc = 0;
}
static void set_r01_notc(gs_sim_def *d)
{
    all_r(d, 0.1);
    d->tc = 0;
}
static void set_r1_notc(gs_sim_def *d)
{
    all_r(d, 1);
    d->tc = 0;
}
static void set_noise0(gs_sim_def *d)
{
    for (int s = 0; s < GS_SPECIES_COUNT; s++)
        d->species[s].sigma_x = d->species[s].sigma_y = 0;
}
static void set_noise40(gs_sim_def *d)
{
    for (int s = 0; s < GS_SPECIES_COUNT; s++) {
        d->species[s].sigma_x *= 40;
        d->species[s].sigma_y *= 40;
    }
}
static void set_gamma0(gs_sim_def *d)
{
    for (int s = 0; s < GS_SPECIES_COUNT; s++)
        d->species[s].gamma = 0;
}
static void set_gamma100(gs_sim_def *d)
{
    for (int s = 0; s < GS_SPECIES_COUNT; s++)
        d->species[s].gamma *= 100;
}
/* Bath check: a dilute elastic p gas, tray still, damping x 100 and the longest update
   interval the key allows (t_minupdate = 10 tau_p, so every update spans 5 to 10 tau). */
static void bath_fast(gs_sim_def *d, int integrator)
{
    d->lx = d->ly = 0.06;
    d->n_c = 0;
    d->n_p = 200;
    d->init_method = GS_INIT_RANDOM;
    d->tray_amplitude = 0;
    all_r(d, 1);
    set_gamma100(d);
    d->update_fraction = 10;
    d->integrator = integrator;
}
static void set_bath_exact(gs_sim_def *d)
{
    bath_fast(d, GS_INTEGRATOR_EXACT);
}
static void set_bath_paper(gs_sim_def *d)
{
    bath_fast(d, GS_INTEGRATOR_PAPER);
}
/* The paper scheme at d/tau between 0.5 and 1: stable, but its stationary variance is
   2 / (2 - d/tau) times the bath's. */
static void set_bath_paper_f1(gs_sim_def *d)
{
    bath_fast(d, GS_INTEGRATOR_PAPER);
    d->update_fraction = 1;
}
static void set_compacity(gs_sim_def *d, double c)
{
    d->n_p = -1;
    d->compacity = c;
}
static void set_c080(gs_sim_def *d)
{
    set_compacity(d, 0.80);
}
static void set_c085(gs_sim_def *d)
{
    set_compacity(d, 0.85);
}
static void set_c072_random(gs_sim_def *d)
{
    set_compacity(d, 0.72);
    d->init_method = GS_INIT_RANDOM;
}
static void set_c095(gs_sim_def *d)
{
    set_compacity(d, 0.95);
}
static void set_c_only_too_many(gs_sim_def *d)
{
    /* 0.95 with c's alone: the n_c route to an impossible compacity */
    d->n_p = 0;
    d->n_c = (long)ceil(0.95 * d->lx * d->ly / (M_PI * 7.5e-4 * 7.5e-4));
}
static void set_lone(gs_sim_def *d)
{
    d->n_c = 1;
    d->n_p = 0;
}
/* 100,000 particles at the quarter system's C and species ratio: 6.2 times the quarter tray's
   sides, from the paper start (a 4001-disk reduced system, about 2 CPU s to build). */
static void set_100k(gs_sim_def *d)
{
    double k = sqrt(100000.0 / 2600.0);
    d->lx = 0.09 * k;
    d->ly = 0.045 * k;
    d->n_c = 15385;
    d->n_p = 100000 - 15385;
}
/* 100,000 particles at C = 0.45 in the quarter tray's aspect, placed at random: random
   placement and a dilute layer at large N, beside the paper start of the case above. */
static void set_100k_random(gs_sim_def *d)
{
    d->n_c = 15385;
    d->n_p = 100000 - 15385;
    double rc = d->species[GS_SPECIES_C].radius, rp = d->species[GS_SPECIES_P].radius;
    double area = M_PI * ((double)d->n_c * rc * rc + (double)d->n_p * rp * rp) / 0.45;
    d->lx = sqrt(2 * area);
    d->ly = d->lx / 2;
    d->init_method = GS_INIT_RANDOM;
}
static void set_tray0(gs_sim_def *d)
{
    d->tray_amplitude = 0;
    d->end_wall_amplitude = -1;
}
static void set_tray10(gs_sim_def *d)
{
    d->tray_amplitude *= 10;
    d->end_wall_amplitude = -1;
}
/* Four c diameters square. */
static void set_narrow(gs_sim_def *d)
{
    d->lx = d->ly = 8 * 7.5e-4;
    d->n_c = 4;
    d->n_p = 8;
    d->init_method = GS_INIT_RANDOM;
}
/* One c diameter plus a hair wide: a channel the c's cannot pass each other in. */
static void set_channel(gs_sim_def *d)
{
    d->lx = 0.03;
    d->ly = 2.2 * 7.5e-4;
    d->n_c = 5;
    d->n_p = 8;
    d->init_method = GS_INIT_RANDOM;
}

#define ALL_OK OUT_OK
static const stress_case cases[] = {
    {"standard (ninth of the quarter tray)", set_standard, 1, 5, ALL_OK, 0, 0, 0, NULL},
    /* r = 0 leaves pairs at exactly zero gap; the tc model makes their next collisions elastic
       but cannot reopen the gaps, so a dense r = 0 system collapses even with it: a clear
       GS_ERR_STALLED is the correct answer there. */
    {"restitution 0, tc", set_r0_tc, 1, 5, OUT_OK | OUT_STALLED, 0, 0, 0, NULL},
    {"restitution 0.01, tc", set_r001_tc, 1, 5, ALL_OK, 0, 0, 0, NULL},
    {"restitution 0.1, tc", set_r01_tc, 1, 5, ALL_OK, 0, 0, 0, NULL},
    {"restitution 1, tc", set_r1_tc, 1, 5, ALL_OK, 0, 0, 0, NULL},
    {"restitution 0, no tc", set_r0_notc, 1, 5, OUT_STALLED, 0, 0, 0, NULL},
    {"restitution 0.01, no tc", set_r001_notc, 1, 5, OUT_OK | OUT_STALLED, 0, 0, 0, NULL},
    {"restitution 0.1, no tc", set_r01_notc, 1, 5, OUT_OK | OUT_STALLED, 0, 0, 0, NULL},
    {"restitution 1, no tc", set_r1_notc, 1, 5, ALL_OK, 0, 0, 0, NULL},
    {"noise 0", set_noise0, 1, 5, ALL_OK, 0, 0, 0, NULL},
    {"noise x 40", set_noise40, 0.2, 2, ALL_OK, 0, 0, 0, NULL},
    {"gamma 0", set_gamma0, 1, 5, ALL_OK, 0, 0, 0, NULL},
    {"gamma x 100", set_gamma100, 1, 5, ALL_OK, 0, 0, 0, NULL},
    {"gamma x 100, t_minupdate 10 tau, exact: bath", set_bath_exact, 1, 5, ALL_OK, 0, 0.97, 1.03,
     NULL},
    /* Euler at a = d/tau in [0.5, 1]: stationary variance 2 / (2 - a) of the bath's */
    {"gamma x 100, t_minupdate tau, paper", set_bath_paper_f1, 1, 5, ALL_OK, 0, 1.30, 2.0, NULL},
    /* The Euler step is unstable for d/tau > 2: such a definition is refused, naming the key */
    {"gamma x 100, t_minupdate 10 tau, paper", set_bath_paper, 1, 5, OUT_REFUSED, 0, 0, 0, NULL},
    /* The paper start refuses C >= 0.70 in this small tray for most seeds, naming the
       compacity, in about 0.2 CPU s (it took about 20 CPU s and gave a collapse message when
       these cases were written, hence full form only). */
    {"compacity 0.80 (near jamming)", set_c080, 0, 0.5, OUT_OK | OUT_INIT_REFUSED, 0, 0, 0, NULL},
    {"compacity 0.85", set_c085, 0, 0.5, OUT_OK | OUT_INIT_REFUSED, 0, 0, 0, NULL},
    {"compacity 0.72, random start", set_c072_random, 1, 1, OUT_INIT_REFUSED, 0, 0, 0, NULL},
    {"compacity 0.95 (beyond hexagonal)", set_c095, 1, 1, OUT_REFUSED, 0, 0, 0, NULL},
    {"c's alone at 0.95", set_c_only_too_many, 1, 1, OUT_REFUSED, 0, 0, 0, NULL},
    {"a single particle", set_lone, 5, 100, ALL_OK, 1, 0, 0, NULL},
    {"100,000 particles, C = 0.45, random start", set_100k_random, 0, 0.02, ALL_OK, 0, 0, 0, NULL},
    /* the reduced form checks that the start is built and sound; the full one runs it */
    {"100,000 particles, C = 0.67, paper start", set_100k, 0.001, 0.1, ALL_OK, 0, 0, 0, NULL},
    {"long run", set_standard, 50, 1000, ALL_OK, 0, 0, 0, NULL},
    {"tray amplitude 0", set_tray0, 1, 5, ALL_OK, 0, 0, 0, NULL},
    {"tray amplitude x 10", set_tray10, 0.5, 5, ALL_OK, 0, 0, 0, NULL},
    {"box 4 c diameters square", set_narrow, 5, 50, ALL_OK, 0, 0, 0, NULL},
    {"channel 2.2 c radii wide", set_channel, 5, 50, ALL_OK, 0, 0, 0, NULL},
};
#define N_CASES (sizeof cases / sizeof cases[0])

static int full_form(void)
{
    const char *v = getenv("GRANSEG_STRESS");
    return v && strcmp(v, "full") == 0;
}

/* A kinetic-energy scale the run must stay within: per particle, the bath's 2 sigma^2/(m gamma)
   (or, without damping, free velocity diffusion 4 sigma^2 t / m^2 over the run), the tray's
   U^2 and twice the start's. Collisions only remove energy, so 20 times this is generous. */
static double energy_scale(const gs_sim_def *d, const gs_snapshot *s, double duration)
{
    double U = d->tray_amplitude * 2 * M_PI * d->tray_frequency;
    double a1 = d->end_wall_amplitude * 2 * M_PI * d->tray_frequency;
    double e = 0;
    for (size_t i = 0; i < s->n; i++) {
        const gs_species_def *sp = &d->species[s->species[i]];
        double m = s->mass[i], sig2 = sp->sigma_x * sp->sigma_x + sp->sigma_y * sp->sigma_y;
        double v2 = sp->gamma > 0 ? sig2 / (m * sp->gamma) : 2 * sig2 * duration / (m * m);
        v2 += (sp->driven ? U * U : 0) + 4 * a1 * a1;
        v2 += 2 * (s->vx[i] * s->vx[i] + s->vy[i] * s->vy[i]);
        e += 0.5 * m * v2;
    }
    return e;
}

static double kinetic(const gs_snapshot *s)
{
    double e = 0;
    for (size_t i = 0; i < s->n; i++)
        e += 0.5 * s->mass[i] * (s->vx[i] * s->vx[i] + s->vy[i] * s->vy[i]);
    return e;
}

typedef struct stress_result {
    unsigned outcome;
    size_t n;
    double t_reached, events_rate, energy_ratio, variance_ratio, compacity;
    char message[200];
} stress_result;

static gs_status create(const stress_case *c, gs_sim_def *d, gs_sim **sim)
{
    if (!c->lone)
        return gs_sim_create(d, 12345, sim);
    *sim = lone_particle(d, GS_SPECIES_C, d->lx / 2, d->ly / 2, 0.01, 0.003, 12345);
    return *sim ? GS_OK : GS_ERR_INVALID;
}

/* Runs one case in 40 chunks, checking the state after each. Events per simulated second are
   bounded by 1e6 per particle: the standard system needs about 1e4, and a collapsing one
   that the stall detector missed would exceed it by orders of magnitude. */
static stress_result run_case(const stress_case *c, double duration)
{
    stress_result r = {0};
    gs_sim_def d;
    base(&d);
    c->setup(&d);
    gs_error_clear();
    gs_status st = gs_sim_def_resolve(&d);
    if (st) {
        r.outcome = st == GS_ERR_INVALID ? OUT_REFUSED : 0;
        snprintf(r.message, sizeof r.message, "%s", gs_last_error());
        return r;
    }
    r.compacity = d.compacity;
    gs_sim *sim = NULL;
    st = create(c, &d, &sim);
    if (st) {
        r.outcome = OUT_INIT_REFUSED;
        snprintf(r.message, sizeof r.message, "%s: %s", gs_status_name(st), gs_last_error());
        return r;
    }
    gs_snapshot snap;
    gs_sim_snapshot(sim, &snap);
    r.n = snap.n;
    double scale = energy_scale(&d, &snap, duration), worst = 0;
    double var_sum = 0, var_bath = 0;
    long var_count = 0;
    const gs_species_def *p = &d.species[GS_SPECIES_P];
    if (p->gamma > 0)
        var_bath = p->sigma_x * p->sigma_x / (p->mass * p->gamma);
    int chunks = 40, ok = 1;
    uint64_t events0 = 0;
    for (int k = 1; k <= chunks && ok; k++) {
        double t = duration * k / chunks;
        st = gs_sim_advance(sim, t);
        if (st) {
            r.outcome = st == GS_ERR_STALLED ? OUT_STALLED : 0;
            snprintf(r.message, sizeof r.message, "%s: %s", gs_status_name(st), gs_last_error());
            ok = 0;
            break;
        }
        r.t_reached = t;
        st = gs_sim_check(sim, 1e-9);
        if (st) {
            snprintf(r.message, sizeof r.message, "check: %s", gs_last_error());
            ok = 0;
            break;
        }
        gs_sim_snapshot(sim, &snap);
        double e = kinetic(&snap);
        if (!isfinite(e)) {
            snprintf(r.message, sizeof r.message, "kinetic energy %g", e);
            ok = 0;
            break;
        }
        worst = fmax(worst, e / scale);
        uint64_t events = gs_sim_stats_get(sim).events;
        double rate = (double)(events - events0) / (duration / chunks);
        events0 = events;
        r.events_rate = fmax(r.events_rate, rate);
        if (k > chunks / 4) /* the bath sample skips the first quarter */
            for (size_t i = 0; i < snap.n; i++)
                if (snap.species[i] == GS_SPECIES_P) {
                    var_sum += snap.vx[i] * snap.vx[i] + snap.vy[i] * snap.vy[i];
                    var_count += 2;
                }
    }
    r.energy_ratio = worst;
    r.variance_ratio = var_count && var_bath > 0 ? var_sum / (double)var_count / var_bath : NAN;
    if (ok) {
        if (worst > 20)
            snprintf(r.message, sizeof r.message, "kinetic energy %.3g x its scale", worst);
        else if (r.events_rate > 1e6 * (double)r.n)
            snprintf(r.message, sizeof r.message, "%.3g events per simulated second",
                     r.events_rate);
        else
            r.outcome = OUT_OK;
    }
    gs_sim_free(sim);
    return r;
}

static const char *outcome_name(unsigned o)
{
    switch (o) {
    case OUT_OK:
        return "ok";
    case OUT_STALLED:
        return "stalled";
    case OUT_REFUSED:
        return "refused";
    case OUT_INIT_REFUSED:
        return "init refused";
    default:
        return "FAILED";
    }
}

static void print_header(void)
{
    printf("| case | form | N | C | outcome | simulated s | max events/sim-s | max KE/scale | "
           "<v_p^2>/bath | note |\n|---|---|---|---|---|---|---|---|---|---|\n");
}

/* One cmocka test per case: prints its table row, then asserts the outcome. */
static void extreme_case_runs_clean_or_fails_clearly(void **state)
{
    const stress_case *c = *state;
    int full = full_form();
    /* GRANSEG_STRESS_ONLY=text runs only the cases whose name contains it (for reruns) */
    const char *only = getenv("GRANSEG_STRESS_ONLY");
    if (only && *only && !strstr(c->name, only))
        return;
    double duration = full ? c->t_full : c->t_reduced;
    if (c->known_issue && (!full || duration <= 0)) {
        printf("| %s | %s | | | known issue | | | | | %s |\n", c->name, full ? "full" : "reduced",
               c->known_issue);
        return;
    }
    if (duration <= 0) {
        printf("| %s | reduced | | | skipped (full form only) | | | | | |\n", c->name);
        return;
    }
    stress_result r = run_case(c, duration);
    char var[32] = "-";
    if (c->var_hi > 0)
        snprintf(var, sizeof var, "%.4f", r.variance_ratio);
    printf("| %s | %s | %zu | %.4f | %s | %.3g | %.3g | %.3g | %s | %s%s%s |\n", c->name,
           full ? "full" : "reduced", r.n, r.compacity, outcome_name(r.outcome), r.t_reached,
           r.events_rate, r.energy_ratio, var, r.message, c->known_issue ? " KNOWN ISSUE: " : "",
           c->known_issue ? c->known_issue : "");
    fflush(stdout);
    if (c->known_issue)
        return;
    assert_true(r.outcome & c->expect);
    if (c->var_hi > 0 && r.outcome == OUT_OK) {
        assert_true(r.variance_ratio >= c->var_lo);
        assert_true(r.variance_ratio <= c->var_hi);
    }
    if (r.outcome == OUT_OK) {
        assert_true(r.energy_ratio <= 20);
        assert_true(r.events_rate <= 1e6 * (double)r.n);
    }
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    struct CMUnitTest tests[N_CASES];
    for (size_t k = 0; k < N_CASES; k++) {
        struct CMUnitTest t = {cases[k].name, extreme_case_runs_clean_or_fails_clearly, NULL, NULL,
                               (void *)&cases[k]};
        tests[k] = t;
    }
    print_header();
    return cmocka_run_group_tests(tests, NULL, NULL);
}
