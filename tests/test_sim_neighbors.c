/* The neighbour lists after a driven run with thousands of single-particle re-lists and
   several renumberings in space: every row without repeats (the sweep times each pair once),
   symmetric, and exactly the pairs whose references are closer than contact plus the skin
   (checked against all pairs), with every particle still within half a skin of its
   reference. */
#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "sim/engine.h"
#include "support/sim_fixtures.h"

static gs_sim *quarter_tray(void)
{
    gs_sim_def d = standard_box(0.09, 0.045, 400, 2200);
    assert_int_equal(gs_sim_def_resolve(&d), GS_OK);
    gs_sim *sim = NULL;
    assert_int_equal(gs_sim_create(&d, 11, &sim), GS_OK);
    return sim;
}

static int listed(const gs_neighbors *nb, uint32_t i, uint32_t j)
{
    const uint32_t *row = nb->list + (size_t)i * nb->cap;
    for (uint32_t k = 0; k < nb->count[i]; k++)
        if (row[k] == j)
            return 1;
    return 0;
}

static void lists_stay_distinct_symmetric_and_exact(void **state)
{
    (void)state;
    gs_sim *sim = quarter_tray();
    /* 0.2 s: 770 epochs, three renumberings, about 8e4 re-lists */
    assert_int_equal(gs_sim_advance(sim, 0.2), GS_OK);
    const gs_neighbors *nb = &sim->nb;
    uint32_t n = (uint32_t)sim->n;
    assert_true(gs_sim_stats_get(sim).list_rebuilds > 10000);
    size_t entries = 0;
    for (uint32_t i = 0; i < n; i++) {
        const uint32_t *row = nb->list + (size_t)i * nb->cap;
        for (uint32_t k = 0; k < nb->count[i]; k++) {
            assert_true(row[k] < n);
            assert_true(row[k] != i);
            for (uint32_t e = 0; e < k; e++)
                assert_true(row[e] != row[k]);
            assert_true(listed(nb, row[k], i));
        }
        entries += nb->count[i];
        /* within half a skin of its reference, and the particle's own copy of it agrees */
        const gs_particle *p = &sim->p[i];
        double x = p->x + p->vx * (sim->now - p->t), y = p->y + p->vy * (sim->now - p->t);
        assert_true(hypot(x - nb->ref[i].x, y - nb->ref[i].y) < nb->half_skin);
        assert_true(p->bx == nb->ref[i].x && p->by == nb->ref[i].y);
    }
    size_t pairs = 0;
    for (uint32_t i = 0; i < n; i++)
        for (uint32_t j = i + 1; j < n; j++) {
            double dx = nb->ref[i].x - nb->ref[j].x, dy = nb->ref[i].y - nb->ref[j].y;
            double reach = nb->ref[i].radius + nb->ref[j].radius + nb->skin;
            int near = dx * dx + dy * dy < reach * reach;
            pairs += near;
            if (near != listed(nb, i, j))
                fail_msg("pair %u-%u at %.17g m (reach %.17g m) is %s", i, j, hypot(dx, dy), reach,
                         near ? "missing" : "listed though too far");
        }
    assert_int_equal(entries, 2 * pairs);
    print_message("%zu listed pairs, %.2f per particle, %llu re-lists\n", pairs,
                  2.0 * (double)pairs / n, (unsigned long long)gs_sim_stats_get(sim).list_rebuilds);
    gs_sim_free(sim);
}

/* [method] skin = 0 resolves to the rule of src/sim/README.md: in a gas of one species the
   ceiling 1.5 contact distances, 3 radii exactly; a smaller skin the denser the tray, as the
   mean free path falls; an explicit skin kept, one below 1e-3 refused; and the lists built
   with the resolved skin in units of the smallest radius. */
static void skin_follows_the_mean_free_path(void **state)
{
    (void)state;
    gs_sim_def gas = standard_box(0.09, 0.045, 0, 10);
    gas.skin = 0;
    assert_int_equal(gs_sim_def_resolve(&gas), GS_OK);
    assert_true(fabs(gas.skin - 3.0) < 1e-12);
    double previous = INFINITY;
    for (long np = 300; np <= 2700; np += 800) {
        gs_sim_def d = standard_box(0.09, 0.045, 400, np);
        d.skin = 0;
        assert_int_equal(gs_sim_def_resolve(&d), GS_OK);
        assert_true(d.skin < previous);
        assert_true(d.skin > 1.0 && d.skin < 3.6);
        previous = d.skin;
        gs_sim_def again = d;
        assert_int_equal(gs_sim_def_resolve(&again), GS_OK);
        assert_true(again.skin == d.skin);
    }
    gs_sim_def fixed = standard_box(0.09, 0.045, 400, 2200);
    fixed.skin = 0.8;
    assert_int_equal(gs_sim_def_resolve(&fixed), GS_OK);
    assert_true(fixed.skin == 0.8);
    fixed.skin = 5e-4;
    assert_int_equal(gs_sim_def_resolve(&fixed), GS_ERR_INVALID);
    gs_sim *sim = quarter_tray();
    assert_true(sim->nb.skin == sim->def.skin * sim->radius_min);
    assert_true(sim->def.skin > 0);
    gs_sim_free(sim);
}

/* The trade-off test's tray, 0.03 x 0.015 m with 44 c's and 244 p's, whose reduced system
   for the paper's start is 12 disks in 6 x 3 mm: with the system's skin (the default), with
   the largest skin the key takes (10 smallest radii, wider than the reduced box's height), and
   with 0.8, the start ends and the run goes on. A definition whose skin of 0 was never
   resolved is refused with a message: taken as a skin of zero it made every hard-disk epoch of
   the compression last no time, and the start never ended. */
static void a_tiny_tray_starts_with_any_skin(void **state)
{
    (void)state;
    const double skins[] = {0, 10, 0.8};
    for (size_t k = 0; k < sizeof skins / sizeof skins[0]; k++)
        for (uint64_t seed = 1; seed <= 3; seed++) {
            gs_sim_def d = standard_box(0.03, 0.015, 44, 244);
            d.skin = skins[k];
            assert_int_equal(gs_sim_def_resolve(&d), GS_OK);
            assert_true(d.skin > 0 && d.skin <= 10);
            if (skins[k] > 0)
                assert_true(d.skin == skins[k]);
            gs_sim *sim = NULL;
            assert_int_equal(gs_sim_create(&d, seed, &sim), GS_OK);
            assert_true(sim->nb.skin == d.skin * sim->radius_min);
            assert_int_equal(gs_sim_advance(sim, 0.01), GS_OK);
            assert_true(gs_sim_stats_get(sim).pair_collisions > 0);
            assert_int_equal(gs_sim_check(sim, 1e-6), GS_OK);
            gs_sim_free(sim);
        }
    gs_sim_def raw = standard_box(0.03, 0.015, 44, 244);
    assert_int_equal(gs_sim_def_resolve(&raw), GS_OK);
    raw.skin = 0;
    gs_sim *sim = NULL;
    assert_int_equal(gs_sim_create(&raw, 1, &sim), GS_ERR_INVALID);
    assert_null(sim);
    assert_non_null(strstr(gs_last_error(), "gs_sim_def_resolve"));
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(lists_stay_distinct_symmetric_and_exact),
        cmocka_unit_test(skin_follows_the_mean_free_path),
        cmocka_unit_test(a_tiny_tray_starts_with_any_skin),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
