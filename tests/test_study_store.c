/* The run store: what names a simulation (its definition and seed, nothing it measures), the
   digest, the refusal of a recorded definition that differs, and one simulation shared by
   scenes that sample at other times writing each scene's bytes as it writes them alone. */
#include <glob.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "granseg/store.h"
#include "granseg/study.h"

static char dir[64];

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/granseg-store-XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : -1;
}

static gs_scene a, b;

static void load(gs_scene *sc, const char *preset, char **sets, size_t n)
{
    if (gs_scene_load(preset, sets, n, sc))
        fail_msg("%s: %s", preset, gs_last_error());
}

static int same_definition(void)
{
    char *da, *db;
    assert_int_equal(gs_store_definition(&a, &da), GS_OK);
    assert_int_equal(gs_store_definition(&b, &db), GS_OK);
    int same = strcmp(da, db) == 0;
    free(da);
    free(db);
    return same;
}

static int same_observer(void)
{
    char *oa, *ob;
    assert_int_equal(gs_store_observer_text(&a, &oa), GS_OK);
    assert_int_equal(gs_store_observer_text(&b, &ob), GS_OK);
    int same = strcmp(oa, ob) == 0;
    free(oa);
    free(ob);
    return same;
}

static void digest_is_sha256(void **state)
{
    (void)state;
    char hex[65];
    gs_store_digest("abc", hex); /* FIPS 180-2's first example */
    assert_string_equal(hex, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    gs_store_digest("", hex);
    assert_string_equal(hex, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

static void definition_is_the_simulation_and_seed_only(void **state)
{
    (void)state;
    /* figures 3 and 4 at one N_p: other measures, intervals, duration; one simulation */
    char *s3[] = {"system.n_p=7200"};
    char *s4[] = {"system.n_p=7200", "run.duration=50", "method.threads=4",
                  "output.products=series,movie", "render.width=320"};
    load(&a, "presets/fig03_msw_time.ini", s3, 1);
    load(&b, "presets/fig04_area_time.ini", s4, 5);
    assert_true(same_definition());
    assert_false(same_observer());
    char *def;
    assert_int_equal(gs_store_definition(&a, &def), GS_OK);
    assert_non_null(strstr(def, "[run]\nseed = 1\n"));
    assert_null(strstr(def, "threads"));
    assert_null(strstr(def, "duration"));
    assert_null(strstr(def, "[sample]"));
    assert_non_null(strstr(def, "\nn_p = 7200\n"));
    free(def);
    /* the seed, a mass, the tc model, the initial condition: other simulations */
    const char *other[] = {"run.seed=2", "c.mass=1.7e-5", "method.tc=0", "init.velocity_rms=0.01"};
    for (size_t i = 0; i < 4; i++) {
        char *s[] = {"system.n_p=7200", (char *)other[i]};
        load(&b, "presets/fig03_msw_time.ini", s, 2);
        assert_false(same_definition());
    }
    /* compacity 0.582 resolves to N_p = 7206: not figure 3's N_p = 7200 run */
    char *sc[] = {"system.compacity=0.582"};
    load(&b, "presets/fig07_voronoi_hist.ini", sc, 1);
    assert_int_equal(b.sim.n_p, 7206);
    assert_false(same_definition());
    char *sn[] = {"system.n_p=7200"};
    load(&b, "presets/fig07_voronoi_hist.ini", sn, 1);
    assert_true(same_definition());
}

static void observer_text_names_the_preset_only_where_a_plot_shows_it(void **state)
{
    (void)state;
    /* figures 3 and 5 (seed 1): the same measures at the same times, no plot: one observer */
    load(&a, "presets/fig03_msw_time.ini", NULL, 0);
    load(&b, "presets/fig05_msw_vs_c.ini", NULL, 0);
    assert_true(same_definition());
    assert_true(same_observer());
    char *plot[] = {"output.products=series,plot"};
    load(&a, "presets/fig03_msw_time.ini", plot, 1);
    load(&b, "presets/fig05_msw_vs_c.ini", plot, 1);
    assert_false(same_observer());
}

/* A key added with a default that draws what its absence drew is left out of the observer
   text at that default, so that a store written before the key existed keeps its keys. */
static void a_silent_default_keeps_the_observer_key(void **state)
{
    (void)state;
    char *text;
    load(&a, "presets/fig02_snapshots.ini", NULL, 0);
    assert_int_equal(gs_store_observer_text(&a, &text), GS_OK);
    assert_null(strstr(text, "disk_primitive"));
    assert_non_null(strstr(text, "\n[render]\n"));
    free(text);
    char *quads[] = {"render.disk_primitive=quads"};
    load(&b, "presets/fig02_snapshots.ini", quads, 1);
    assert_int_equal(gs_store_observer_text(&b, &text), GS_OK);
    assert_non_null(strstr(text, "\n[render]\n"));
    assert_non_null(strstr(text, "\ndisk_primitive = quads\n"));
    free(text);
    assert_false(same_observer());
    assert_true(same_definition());
}

static void a_differing_recorded_definition_is_refused_with_its_key(void **state)
{
    (void)state;
    char root[128];
    snprintf(root, sizeof root, "%s/runs", dir);
    load(&a, "presets/fig03_msw_time.ini", NULL, 0);
    char *def;
    assert_int_equal(gs_store_definition(&a, &def), GS_OK);
    assert_int_equal(gs_store_claim(root, def), GS_OK);
    assert_int_equal(gs_store_claim(root, def), GS_OK); /* found again */
    char run[2048], path[2100];
    assert_int_equal(gs_store_run_dir(root, def, run, sizeof run), GS_OK);
    assert_int_equal(strlen(run), strlen(root) + 1 + GS_STORE_KEY_HEX);
    snprintf(path, sizeof path, "%s/params.ini", run);
    /* the recorded file, edited: the request is refused, naming the key */
    FILE *f = fopen(path, "r+");
    assert_non_null(f);
    char text[8192];
    size_t n = fread(text, 1, sizeof text - 1, f);
    text[n] = 0;
    char *at = strstr(text, "\nseed = 1\n");
    assert_non_null(at);
    at[8] = '3';
    rewind(f);
    fwrite(text, 1, n, f);
    fclose(f);
    assert_int_equal(gs_store_claim(root, def), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "params.ini"));
    assert_non_null(strstr(gs_last_error(), "[run] seed = 3, the request has 1"));
    free(def);
}

static void a_shared_run_writes_each_scenes_bytes(void **state)
{
    (void)state;
    char *small[] = {"system.lx=0.045",
                     "system.ly=0.0225",
                     "system.n_c=100",
                     "system.n_p=250",
                     "run.duration=0.6",
                     "run.checkpoint_interval=0.25",
                     "sample.area_interval=0.0838",
                     "run.sample_interval=0.0838"};
    load(&a, "presets/fig03_msw_time.ini", small, 5);
    load(&b, "presets/fig04_area_time.ini", small, 8);
    b.run.duration = 0.4; /* a shorter observer ends inside the shared run */
    assert_true(same_definition());
    char alone_a[128], alone_b[128], shared_a[128], shared_b[128];
    snprintf(alone_a, sizeof alone_a, "%s/alone_a", dir);
    snprintf(alone_b, sizeof alone_b, "%s/alone_b", dir);
    snprintf(shared_a, sizeof shared_a, "%s/shared_a", dir);
    snprintf(shared_b, sizeof shared_b, "%s/shared_b", dir);
    gs_run_options oa = {.out_dir = alone_a, .quiet = 1}, ob = {.out_dir = alone_b, .quiet = 1};
    assert_int_equal(gs_scene_run(&a, &oa), GS_OK);
    assert_int_equal(gs_scene_run(&b, &ob), GS_OK);
    const gs_scene *both[2] = {&a, &b};
    gs_run_options opts[2] = {{.out_dir = shared_a, .quiet = 1}, {.out_dir = shared_b, .quiet = 1}};
    assert_int_equal(gs_scene_run_shared(both, opts, 2, 1), GS_OK);
    const char *pairs[2][2] = {{alone_a, shared_a}, {alone_b, shared_b}};
    for (int k = 0; k < 2; k++) {
        char cmd[512];
        snprintf(cmd, sizeof cmd, "cmp -s '%s/series.csv' '%s/series.csv'", pairs[k][0],
                 pairs[k][1]);
        assert_int_equal(system(cmd), 0);
        snprintf(cmd, sizeof cmd, "test $(wc -l < '%s/series.csv') -gt 4", pairs[k][1]);
        assert_int_equal(system(cmd), 0);
        snprintf(cmd, sizeof cmd, "test -f '%s/final.bin' && test -f '%s/.done'", pairs[k][1],
                 pairs[k][1]);
        assert_int_equal(system(cmd), 0);
    }
}

static void the_figure_set_shares_its_runs(void **state)
{
    (void)state;
    glob_t g;
    assert_int_equal(glob("presets/fig*.ini", 0, NULL, &g), 0);
    assert_int_equal(g.gl_pathc, 15);
    static gs_study p;
    if (gs_study_load((const char *const *)g.gl_pathv, g.gl_pathc, NULL, 0, &p))
        fail_msg("%s", gs_last_error());
    /* figures 2-8 on the N_p grid of 3-6 (two seeds), figure 9's standard point at figure 1's
       N_p: 146 members in 96 simulations */
    assert_int_equal(p.n_items, 146);
    assert_int_equal(p.n_sims, 96);
    for (size_t f = 0; f < p.n_figures; f++) {
        int grid = strncmp(p.figures[f].name, "fig0", 4) == 0 && p.figures[f].name[4] >= '2' &&
                   p.figures[f].name[4] <= '8';
        for (size_t m = 0; grid && m < p.figures[f].n_members; m++) {
            const gs_study_item *it = &p.items[p.figures[f].first_item + m];
            if (p.sims[it->sim].n_items < 2)
                fail_msg("%s member %zu is not shared", p.figures[f].name, m);
        }
    }
    /* each simulation counts once: at most 55 % of the separate plans */
    assert_true(p.cost_shared < 0.55 * p.cost_separate);
    assert_true(p.cost_shared > 0.3 * p.cost_separate);
    /* -j takes the longest first */
    size_t *order = calloc(p.n_sims, sizeof *order);
    assert_non_null(order);
    gs_study_order(&p, order);
    for (size_t k = 1; k < p.n_sims; k++)
        assert_true(p.sims[order[k - 1]].cost >= p.sims[order[k]].cost);
    assert_true(p.sims[order[0]].cost > 2 * p.sims[order[p.n_sims - 1]].cost);
    free(order);
    gs_study_free(&p);
    globfree(&g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(digest_is_sha256),
        cmocka_unit_test(definition_is_the_simulation_and_seed_only),
        cmocka_unit_test(observer_text_names_the_preset_only_where_a_plot_shows_it),
        cmocka_unit_test(a_silent_default_keeps_the_observer_key),
        cmocka_unit_test(a_differing_recorded_definition_is_refused_with_its_key),
        cmocka_unit_test(a_shared_run_writes_each_scenes_bytes),
        cmocka_unit_test(the_figure_set_shares_its_runs),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
