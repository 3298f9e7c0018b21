#include <float.h>
#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "granseg/trajectory.h"

static const double radius[2] = {7.5e-4, 5.4e-4};
static const double mass[2] = {1.68e-5, 5.2e-7};

/* A reproducible stream of awkward doubles: full 53-bit mantissas over many exponents. */
static uint64_t rng_state = 0x9e3779b97f4a7c15u;
static double awkward(double scale)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    double u = (double)(rng_state >> 11) / 9007199254740992.0;
    return scale * (u - 0.5) * pow(10.0, (double)(int)(rng_state % 9) - 4);
}

static void fill(gs_frame *f, size_t n, double time)
{
    assert_int_equal(gs_frame_resize(f, n), GS_OK);
    for (size_t i = 0; i < n; i++) {
        f->species[i] = (uint8_t)(i % 3 == 0 ? GS_SPECIES_C : GS_SPECIES_P);
        f->x[i] = fabs(awkward(0.18));
        f->y[i] = fabs(awkward(0.09));
        f->vx[i] = awkward(1.0);
        f->vy[i] = awkward(1.0);
        /* positive, as the reader requires of radii and masses */
        f->radius[i] = radius[f->species[i]] * (1 + fabs(awkward(1e-2)));
        f->mass[i] = mass[f->species[i]] * (1 + fabs(awkward(1e-2)));
    }
    /* Values whose text form is easy to get wrong. */
    f->vx[0] = -0.0;
    f->vy[0] = DBL_MIN / 8; /* subnormal */
    f->x[n - 1] = 0.1 + 0.2;
    f->vx[n - 1] = DBL_MAX;
    f->snap.time = time;
    f->snap.lx = 0.18;
    f->snap.ly = 0.09 * (1 + DBL_EPSILON);
}

static void assert_same_bits(const double *a, const double *b, size_t n)
{
    assert_memory_equal(a, b, n * sizeof *a);
}

static void frames_round_trip_bit_for_bit(void **state)
{
    (void)state;
    char path[] = "/tmp/gs_traj_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *out = fdopen(fd, "w");
    gs_frame a = {0}, b = {0};
    const size_t sizes[] = {20000, 7, 1};
    const double times[] = {0, 1.0 / 3, 1e3 + 1e-9};
    for (int k = 0; k < 3; k++) {
        fill(&a, sizes[k], times[k]);
        assert_int_equal(gs_traj_write_frame(out, &a.snap), GS_OK);
    }
    assert_int_equal(fclose(out), 0);

    gs_traj_reader *r;
    assert_int_equal(gs_traj_reader_open(path, &r), GS_OK);
    rng_state = 0x9e3779b97f4a7c15u;
    for (int k = 0; k < 3; k++) {
        fill(&a, sizes[k], times[k]);
        int got = 0;
        if (gs_traj_reader_next(r, &b, NULL, NULL, &got))
            fail_msg("%s", gs_last_error());
        assert_int_equal(got, 1);
        assert_int_equal(b.snap.n, sizes[k]);
        assert_memory_equal(&b.snap.time, &a.snap.time, sizeof(double));
        assert_memory_equal(&b.snap.lx, &a.snap.lx, sizeof(double));
        assert_memory_equal(&b.snap.ly, &a.snap.ly, sizeof(double));
        assert_memory_equal(b.species, a.species, sizes[k]);
        assert_same_bits(b.x, a.x, sizes[k]);
        assert_same_bits(b.y, a.y, sizes[k]);
        assert_same_bits(b.vx, a.vx, sizes[k]);
        assert_same_bits(b.vy, a.vy, sizes[k]);
        assert_same_bits(b.radius, a.radius, sizes[k]);
        assert_same_bits(b.mass, a.mass, sizes[k]);
        assert_ptr_equal(b.snap.x, b.x);
    }
    int got = 1;
    assert_int_equal(gs_traj_reader_next(r, &b, NULL, NULL, &got), GS_OK);
    assert_int_equal(got, 0);
    gs_traj_reader_close(r);
    gs_frame_free(&a);
    gs_frame_free(&b);
    unlink(path);
}

static void written_frame_has_the_extended_xyz_header(void **state)
{
    (void)state;
    uint8_t species[2] = {GS_SPECIES_P, GS_SPECIES_C};
    double x[2] = {0.5, 0.25}, y[2] = {0.125, 1}, vx[2] = {-1, 0}, vy[2] = {2, 0};
    double r[2] = {0.1, 0.2}, m[2] = {3, 4};
    gs_snapshot s = {.time = 2.5,
                     .lx = 0.18,
                     .ly = 0.09,
                     .n = 2,
                     .x = x,
                     .y = y,
                     .vx = vx,
                     .vy = vy,
                     .radius = r,
                     .mass = m,
                     .species = species};
    char *text = NULL;
    size_t size = 0;
    FILE *f = open_memstream(&text, &size);
    assert_int_equal(gs_traj_write_frame(f, &s), GS_OK);
    fclose(f);
    assert_string_equal(text, "2\n"
                              "Lattice=\"0.17999999999999999 0 0 0 0.089999999999999997 0 0 0 "
                              "0\" Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1 "
                              "Time=2.5 pbc=\"F F F\"\n"
                              "p 0.5 0.125 0 -1 2 0 0.10000000000000001 3\n"
                              "c 0.25 1 0 0 0 0 0.20000000000000001 4\n");
    free(text);

    species[0] = 7;
    f = open_memstream(&text, &size);
    assert_int_equal(gs_traj_write_frame(f, &s), GS_ERR_INVALID);
    fclose(f);
    free(text);
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

/* Files from other tools: no radius/mass (taken per species), 2-D positions, extra columns,
 * no velocities, quoted Properties, upper-case species. */
static void foreign_files_take_per_species_radius_and_mass(void **state)
{
    (void)state;
    char path[] = "/tmp/gs_traj_foreign_XXXXXX";
    close(mkstemp(path));
    write_text(path, "3\n"
                     "Time=4 Properties=\"species:S:1:id:I:1:pos:R:2\" "
                     "Lattice=\"0.09 0 0 0 0.045 0 0 0 1\" comment\n"
                     "C 7 0.01 0.02\n"
                     "p 8 0.03 0.04\n"
                     "p 9 0.05 0.06\n"
                     "\n");
    gs_traj_reader *r;
    gs_frame f = {0};
    int got;
    assert_int_equal(gs_traj_reader_open(path, &r), GS_OK);
    if (gs_traj_reader_next(r, &f, radius, mass, &got))
        fail_msg("%s", gs_last_error());
    assert_int_equal(got, 1);
    assert_int_equal(f.snap.n, 3);
    assert_true(f.snap.time == 4 && f.snap.lx == 0.09 && f.snap.ly == 0.045);
    assert_int_equal(f.species[0], GS_SPECIES_C);
    assert_int_equal(f.species[2], GS_SPECIES_P);
    assert_true(f.x[1] == 0.03 && f.y[2] == 0.06);
    assert_true(f.vx[0] == 0 && f.vy[2] == 0);
    assert_true(f.radius[0] == radius[0] && f.radius[1] == radius[1]);
    assert_true(f.mass[0] == mass[0] && f.mass[2] == mass[1]);
    assert_int_equal(gs_traj_reader_next(r, &f, radius, mass, &got), GS_OK);
    assert_int_equal(got, 0);
    gs_traj_reader_close(r);
    gs_frame_free(&f);
    unlink(path);
}

typedef struct bad_file {
    const char *text;
    const char *message; /* after "PATH:" */
} bad_file;

#define HEADER "Lattice=\"1 0 0 0 1 0 0 0 0\" Properties=species:S:1:pos:R:3:velo:R:3 Time=0\n"
static const bad_file bad_files[] = {
    {"two\n" HEADER, "1: expected a particle count, got 'two'"},
    {"-1\n" HEADER, "1: expected a particle count, got '-1'"},
    {"1 2\n" HEADER, "1: expected a particle count, got '1 2'"},
    {"2\n" HEADER "c 0 0 0 0 0 0\n", "4: file ends after 1 of 2 particles"},
    {"1\n", "2: file ends before the comment line"},
    {"1\nProperties=species:S:1:pos:R:3\nc 0 0 0\n", "2: comment line has no Lattice"},
    {"1\nLattice=\"1 0 0\" Properties=species:S:1:pos:R:3\nc 0 0 0\n",
     "2: Lattice needs 9 numbers"},
    {"1\nLattice=\"1 0 0 0 1 0 0 0 0\" Properties=pos:R:3\n0 0 0\n",
     "2: Properties lack species:S:1 or pos:R:2/3"},
    {"1\nLattice=\"1 0 0 0 1 0 0 0 0\" Properties=species:S:1:pos:R\nc 0 0\n",
     "2: malformed Properties near 'pos'"},
    {"1\nLattice=\"1 0 0 0 1 0 0 0 0 Properties=species:S:1:pos:R:3\n",
     "2: unterminated quote in the comment line"},
    {"1\n" HEADER "c 0 0.5x 0 0 0 0\n", "3: not a finite number: '0.5x 0 0 0 0'"},
    {"1\n" HEADER "c 0 nan 0 0 0 0\n", "3: not a finite number: 'nan 0 0 0 0'"},
    {"1\n" HEADER "h 0 0 0 0 0 0\n", "3: species is not c or p: 'h 0 0 0 0 0 0'"},
    {"1\n" HEADER "c 0 0 0 0 0\n", "3: too few columns for the Properties"},
    {"1\n" HEADER "c 0 0 0 0 0 0 9\n", "3: more columns than the Properties declare: '9'"},
    {"1\n" HEADER "c 0 0 0 0 0 0\n1\n" HEADER, "6: file ends after 0 of 1 particles"},
    {"1\nLattice=\"1 0 0 0 1 0 0 0 0\" Properties=species:S:1:pos:R:2:radius:R:1\nc 0 0 0\n",
     "3: radius is not > 0: '0'"},
    {"1\nLattice=\"1 0 0 0 1 0 0 0 0\" Properties=species:S:1:pos:R:2:mass:R:1\nc 0 0 -1e-6\n",
     "3: mass is not > 0: '-1e-6'"},
    /* a column count near LONG_MAX once overflowed the column sum (found by fuzz_xyz) */
    {"1\nLattice=\"1 0 0 0 1 0 0 0 0\" Properties=species:S:1:pos:R:2:x:R:9223372036854775807\n",
     "2: malformed Properties near 'x'"},
    /* a lone vertical tab in the comment line once looped for ever (found by fuzz_xyz) */
    {"1\nLattice=\"1 0 0 0 1 0 0 0 0\" \v Properties=species:S:1:pos:R:2\nc 0 0\n1\n",
     "5: file ends before the comment line"},
};

static void malformed_frames_are_errors_naming_file_and_line(void **state)
{
    (void)state;
    char path[] = "/tmp/gs_traj_bad_XXXXXX";
    close(mkstemp(path));
    gs_frame f = {0};
    for (size_t k = 0; k < sizeof bad_files / sizeof bad_files[0]; k++) {
        write_text(path, bad_files[k].text);
        gs_traj_reader *r;
        assert_int_equal(gs_traj_reader_open(path, &r), GS_OK);
        int got = 0;
        gs_status s;
        do
            s = gs_traj_reader_next(r, &f, radius, mass, &got);
        while (!s && got);
        char expected[512];
        snprintf(expected, sizeof expected, "%s:%s", path, bad_files[k].message);
        if (s != GS_ERR_PARSE || strcmp(gs_last_error(), expected) != 0)
            fail_msg("file %zu: %s '%s', expected '%s'", k, gs_status_name(s), gs_last_error(),
                     expected);
        gs_traj_reader_close(r);
    }

    /* Without radius columns or per-species values there is no radius to give. */
    write_text(path, "1\n" HEADER "c 0 0 0 0 0 0\n");
    gs_traj_reader *r;
    int got;
    assert_int_equal(gs_traj_reader_open(path, &r), GS_OK);
    assert_int_equal(gs_traj_reader_next(r, &f, NULL, NULL, &got), GS_ERR_PARSE);
    gs_traj_reader_close(r);
    gs_frame_free(&f);
    unlink(path);

    assert_int_equal(gs_traj_reader_open("/nonexistent/traj.xyz", &r), GS_ERR_IO);
    assert_null(r);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(frames_round_trip_bit_for_bit),
        cmocka_unit_test(written_frame_has_the_extended_xyz_header),
        cmocka_unit_test(foreign_files_take_per_species_radius_and_mass),
        cmocka_unit_test(malformed_frames_are_errors_naming_file_and_line),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
