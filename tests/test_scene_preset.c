#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "granseg/preset.h"
#include "granseg/scene.h"

/* Stand-ins for the real module tables: the loader must not depend on which keys exist. */
typedef struct system_def {
    double lx, ly;
    long n_c;
} system_def;

typedef struct method_def {
    int integrator;
    int quiet;
    gs_double_list times;
    char file[GS_PARAM_STRING_MAX];
} method_def;

static const char *const integrators[] = {"paper", "exact", NULL};
static const gs_param system_table[] = {
    {"system", "lx", GS_PARAM_DOUBLE, offsetof(system_def, lx), 1e-3, 10, NULL, "[m]"},
    {"system", "ly", GS_PARAM_DOUBLE, offsetof(system_def, ly), 1e-3, 10, NULL, "[m]"},
    {"system", "n_c", GS_PARAM_INT, offsetof(system_def, n_c), 0, 1e6, NULL, ""},
};
static const gs_param method_table[] = {
    {"method", "integrator", GS_PARAM_CHOICE, offsetof(method_def, integrator), 1, 0, integrators,
     ""},
    {"method", "quiet", GS_PARAM_BOOL, offsetof(method_def, quiet), 1, 0, NULL, ""},
    {"run", "times", GS_PARAM_DOUBLE_LIST, offsetof(method_def, times), 0, 1e9, NULL, "[s]"},
    {"init", "file", GS_PARAM_STRING, offsetof(method_def, file), 1, 0, NULL, ""},
};

typedef struct defs {
    system_def system;
    method_def method;
    gs_param_group groups[3];
} defs;

static void defs_init(defs *d)
{
    memset(d, 0, sizeof *d);
    d->groups[0] = (gs_param_group){system_table, 3, &d->system, NULL};
    d->groups[1] = (gs_param_group){method_table, 4, &d->method, NULL};
    d->groups[2] = (gs_param_group){NULL, 0, NULL, "sweep"};
}

static char data_dir[512];

static void find_data_dir(void)
{
    const char *slash = strrchr(__FILE__, '/');
    snprintf(data_dir, sizeof data_dir, "%.*s/data/presets", slash ? (int)(slash - __FILE__) : 1,
             slash ? __FILE__ : ".");
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

/* Replaces each '@' in `pattern` with `dir`. */
static void expand(const char *pattern, const char *dir, char *out, size_t size)
{
    size_t used = 0;
    for (const char *p = pattern; *p && used + 1 < size; p++) {
        if (*p == '@')
            used += (size_t)snprintf(out + used, size - used, "%s", dir);
        else
            out[used++] = *p;
    }
    out[used < size ? used : size - 1] = '\0';
}

typedef enum stage { AT_LOAD, AT_OVERRIDE, AT_APPLY } stage;

typedef struct bad_case {
    const char *what;
    const char *text;     /* bad.ini */
    const char *aux_name; /* a second file beside it, or NULL */
    const char *aux_text;
    const char *override; /* a --set assignment, or NULL */
    stage where;
    gs_status status;
    const char *message; /* '@' stands for the directory */
} bad_case;

static const bad_case bad_cases[] = {
    {"unknown section", "[system]\nlx = 0.1\n[sytem]\nly = 1\n", NULL, NULL, NULL, AT_APPLY,
     GS_ERR_INVALID, "@/bad.ini:4: unknown section [sytem]"},
    {"empty unknown section", "[system]\nlx = 0.1\n[smaple]\n; nothing here\n", NULL, NULL, NULL,
     AT_APPLY, GS_ERR_INVALID, "@/bad.ini:3: unknown section [smaple]"},
    {"base that is a directory", "base = sub\n[system]\nlx = 0.1\n", "sub/keep", "", NULL, AT_LOAD,
     GS_ERR_IO, "@/bad.ini:1: base 'sub': cannot open @/sub: Is a directory"},
    {"unknown key", "[system]\nlx = 0.1\nlz = 1\n", NULL, NULL, NULL, AT_APPLY, GS_ERR_INVALID,
     "@/bad.ini:3: unknown key 'lz' in [system]"},
    {"bad number", "[system]\nlx = 0.1m\n", NULL, NULL, NULL, AT_APPLY, GS_ERR_PARSE,
     "@/bad.ini:2: [system] lx: '0.1m' is not a finite number"},
    {"out of range", "[system]\n\nly = -1\n", NULL, NULL, NULL, AT_APPLY, GS_ERR_INVALID,
     "@/bad.ini:3: [system] ly: value -1 is outside [0.001, 10]"},
    {"not a whole number", "[system]\nn_c = 16.5\n", NULL, NULL, NULL, AT_APPLY, GS_ERR_PARSE,
     "@/bad.ini:2: [system] n_c: '16.5' is not a whole number"},
    {"bad choice", "[method]\nintegrator = euler\n", NULL, NULL, NULL, AT_APPLY, GS_ERR_INVALID,
     "@/bad.ini:2: [method] integrator: unknown value 'euler'; expected one of: paper exact"},
    {"bad bool", "[method]\nquiet = perhaps\n", NULL, NULL, NULL, AT_APPLY, GS_ERR_PARSE,
     "@/bad.ini:2: [method] quiet: 'perhaps' is not true or false"},
    {"empty value", "[system]\nlx = 0.1\nn_c =\n", NULL, NULL, NULL, AT_APPLY, GS_ERR_PARSE,
     "@/bad.ini:3: [system] n_c: empty value"},
    {"missing base file", "base = nowhere.ini\n[system]\nlx = 0.1\n", NULL, NULL, NULL, AT_LOAD,
     GS_ERR_IO,
     "@/bad.ini:1: base 'nowhere.ini': cannot open @/nowhere.ini: No such file or directory"},
    {"base cycle", "base = other.ini\n", "other.ini", "[preset]\nbase = bad.ini\n", NULL, AT_LOAD,
     GS_ERR_INVALID, "@/other.ini:2: base cycle: @/bad.ini -> @/other.ini -> @/bad.ini"},
    {"base naming itself", "[preset]\n\nbase = bad.ini\n", NULL, NULL, NULL, AT_LOAD,
     GS_ERR_INVALID, "@/bad.ini:3: base cycle: @/bad.ini -> @/bad.ini"},
    {"base given twice", "base = a.ini\n[preset]\nbase = b.ini\n", NULL, NULL, NULL, AT_LOAD,
     GS_ERR_PARSE, "@/bad.ini:3: base given twice (first on line 1)"},
    {"unterminated section", "[system]\nlx = 0.1\n[method\nintegrator = exact\n", NULL, NULL, NULL,
     AT_LOAD, GS_ERR_PARSE, "@/bad.ini:3: section header '[method' lacks its ']'"},
    {"line without =", "[system]\nlx = 0.1\n\nly 0.2\n", NULL, NULL, NULL, AT_LOAD, GS_ERR_PARSE,
     "@/bad.ini:4: expected 'key = value' or '[section]', got 'ly 0.2'"},
    {"key outside any section", "; comment\nlx = 0.1\n", NULL, NULL, NULL, AT_LOAD, GS_ERR_PARSE,
     "@/bad.ini:2: key 'lx' outside any section (only 'base' may stand there)"},
    {"missing key", "[system]\n= 0.1\n", NULL, NULL, NULL, AT_LOAD, GS_ERR_PARSE,
     "@/bad.ini:2: missing key before '='"},
    {"stray key in [preset]", "[preset]\nbsae = standard.ini\n", NULL, NULL, NULL, AT_APPLY,
     GS_ERR_INVALID, "@/bad.ini:2: unknown key 'bsae' in [preset]"},
    {"error in a base names the base", "base = other.ini\n[system]\nlx = 0.1\n", "other.ini",
     "[system]\nly = 0.1\nly = big\n", NULL, AT_APPLY, GS_ERR_PARSE,
     "@/other.ini:3: [system] ly: 'big' is not a finite number"},
    {"malformed --set without dot", "[system]\nlx = 0.1\n", NULL, NULL, "systemlx=0.2", AT_OVERRIDE,
     GS_ERR_PARSE, "--set 'systemlx=0.2': expected section.key=value"},
    {"malformed --set without =", "[system]\nlx = 0.1\n", NULL, NULL, "system.lx", AT_OVERRIDE,
     GS_ERR_PARSE, "--set 'system.lx': expected section.key=value"},
    {"malformed --set empty key", "[system]\nlx = 0.1\n", NULL, NULL, "system. =1", AT_OVERRIDE,
     GS_ERR_PARSE, "--set 'system. =1': expected section.key=value (empty key)"},
    {"bad --set value", "[system]\nlx = 0.1\n", NULL, NULL, "system.n_c=-3", AT_APPLY,
     GS_ERR_INVALID, "--set: [system] n_c: value -3 is outside [0, 1e+06]"},
    {"unknown --set key", "[system]\nlx = 0.1\n", NULL, NULL, "system.nc=3", AT_APPLY,
     GS_ERR_INVALID, "--set: unknown key 'nc' in [system]"},
};

static void each_bad_preset_gives_its_own_message(void **state)
{
    (void)state;
    char dir[] = "/tmp/gs_preset_test_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char bad[256], aux[256], expected[1024];
    snprintf(bad, sizeof bad, "%s/bad.ini", dir);
    for (size_t i = 0; i < sizeof bad_cases / sizeof bad_cases[0]; i++) {
        const bad_case *c = &bad_cases[i];
        write_text(bad, c->text);
        if (c->aux_name) {
            snprintf(aux, sizeof aux, "%s/%s", dir, c->aux_name);
            char *slash = strrchr(aux, '/');
            if (strchr(c->aux_name, '/')) { /* a file in a directory of its own */
                *slash = '\0';
                mkdir(aux, 0777);
                *slash = '/';
            }
            write_text(aux, c->aux_text);
        }
        defs d;
        defs_init(&d);
        gs_preset *p = NULL;
        gs_error_clear();
        gs_status s = gs_preset_load(bad, &p);
        stage where = AT_LOAD;
        if (!s && c->override) {
            where = AT_OVERRIDE;
            s = gs_preset_override(p, c->override);
        }
        if (!s) {
            where = AT_APPLY;
            s = gs_preset_apply(p, d.groups, 3);
        }
        expand(c->message, dir, expected, sizeof expected);
        if (s != c->status || where != c->where || strcmp(gs_last_error(), expected) != 0)
            fail_msg("case '%s': status %s at stage %d, message\n  '%s'\nexpected %s at %d,\n  "
                     "'%s'",
                     c->what, gs_status_name(s), (int)where, gs_last_error(),
                     gs_status_name(c->status), (int)c->where, expected);
        gs_preset_free(p);
        if (c->aux_name)
            unlink(aux);
    }
    unlink(bad);
    rmdir(dir);
}

/* A NUL byte would silently cut the value inih sees: the line is refused instead. */
static void nul_byte_in_a_preset_is_an_error(void **state)
{
    (void)state;
    char path[] = "/tmp/gs_preset_nul_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    static const char text[] = "[system]\nlx = 0.1\nly = 0.2\0garbage\n";
    assert_int_equal(write(fd, text, sizeof text - 1), (ssize_t)(sizeof text - 1));
    close(fd);
    gs_preset *p = NULL;
    assert_int_equal(gs_preset_load(path, &p), GS_ERR_PARSE);
    char expected[256];
    snprintf(expected, sizeof expected, "%s:3: NUL byte in the line (a binary file?)", path);
    assert_string_equal(gs_last_error(), expected);
    unlink(path);
}

static void a_preset_that_is_a_directory_says_so(void **state)
{
    (void)state;
    char dir[] = "/tmp/gs_preset_dir_XXXXXX";
    assert_non_null(mkdtemp(dir));
    gs_preset *p = NULL;
    assert_int_equal(gs_preset_load(dir, &p), GS_ERR_IO);
    char expected[256];
    snprintf(expected, sizeof expected, "cannot open preset %s: Is a directory", dir);
    assert_string_equal(gs_last_error(), expected);
    rmdir(dir);
}

/* Values have no length limit: 60 numbers of 32 digits (2,040 characters) in a file and in a
   --set, where a fixed 1,664-byte field refused them. */
static void values_of_any_length_load(void **state)
{
    (void)state;
    char value[4096];
    size_t used = 0;
    for (int i = 0; i < 60; i++)
        used += (size_t)snprintf(value + used, sizeof value - used,
                                 "%s%d.0000000000000000000000000000001", i ? ", " : "", i + 1);
    assert_true(used > 2000);
    char path[] = "/tmp/gs_preset_long_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    fprintf(f, "[render]\nframe_times = %s\n", value);
    fclose(f);
    static gs_scene scene;
    assert_int_equal(gs_scene_load(path, NULL, 0, &scene), GS_OK);
    assert_int_equal(scene.render.frame_times.count, 60);
    assert_true(scene.render.frame_times.values[59] == 60.0);
    char set[4200];
    snprintf(set, sizeof set, "output.figure_times=%s", value);
    char *sets[] = {set};
    assert_int_equal(gs_scene_load(path, sets, 1, &scene), GS_OK);
    assert_int_equal(scene.output.figure_times.count, 60);
    assert_true(scene.output.figure_times.values[0] == 1.0);
    unlink(path);
}

static void missing_preset_is_an_io_error(void **state)
{
    (void)state;
    gs_preset *p = (gs_preset *)&p;
    assert_int_equal(gs_preset_load("/nonexistent/dir/x.ini", &p), GS_ERR_IO);
    assert_null(p);
    assert_string_equal(gs_last_error(),
                        "cannot open preset /nonexistent/dir/x.ini: No such file or directory");
}

static void base_chain_applies_in_order_and_later_values_win(void **state)
{
    (void)state;
    char path[600];
    snprintf(path, sizeof path, "%s/chain_top.ini", data_dir);
    gs_preset *p;
    assert_int_equal(gs_preset_load(path, &p), GS_OK);
    assert_string_equal(gs_preset_name(p), "chain_top");

    defs d;
    defs_init(&d);
    assert_int_equal(gs_preset_apply(p, d.groups, 3), GS_OK);
    assert_true(d.system.lx == 0.09);     /* middle overrides base, with key case ignored */
    assert_true(d.system.ly == 0.04);     /* top's second ly beats its first and the middle's */
    assert_int_equal(d.system.n_c, 1600); /* only the root sets it */
    assert_int_equal(d.method.integrator, 1);

    /* Base entries come first and keep their own file and line. */
    const gs_preset_entry *first = gs_preset_entry_at(p, 0);
    assert_non_null(strstr(first->file, "chain_base.ini"));
    assert_string_equal(first->key, "lx");
    assert_int_equal(first->line, 3);
    const gs_preset_entry *last = gs_preset_entry_at(p, gs_preset_count(p) - 1);
    assert_non_null(strstr(last->file, "chain_top.ini"));
    assert_int_equal(last->line, 12);
    assert_null(gs_preset_entry_at(p, gs_preset_count(p)));

    /* The free-form section keeps its dotted key and value verbatim. */
    assert_string_equal(gs_preset_get(p, "sweep", "system.n_p"), "4000:9600:800");
    assert_string_equal(gs_preset_get(p, "SYSTEM", "Lx"), "0.09");
    assert_null(gs_preset_get(p, "system", "n_p"));

    /* Without a group claiming [sweep], it is an unknown section at its own line. */
    char expected[700];
    snprintf(expected, sizeof expected, "%s:12: unknown section [sweep]", path);
    assert_int_equal(gs_preset_apply(p, d.groups, 2), GS_ERR_INVALID);
    assert_string_equal(gs_last_error(), expected);
    gs_preset_free(p);
}

static void set_overrides_beat_every_file(void **state)
{
    (void)state;
    char path[600];
    snprintf(path, sizeof path, "%s/chain_top.ini", data_dir);
    gs_preset *p;
    assert_int_equal(gs_preset_load(path, &p), GS_OK);
    assert_int_equal(gs_preset_override(p, "system.lx = 0.25"), GS_OK);
    assert_int_equal(gs_preset_override(p, "Method.Integrator=paper"), GS_OK);
    assert_int_equal(gs_preset_override(p, "sweep.system.n_p=1:3:1"), GS_OK);
    assert_int_equal(gs_preset_override(p, "init.file=a=b.xyz"), GS_OK);
    const gs_preset_entry *e = gs_preset_entry_at(p, gs_preset_count(p) - 2);
    assert_string_equal(e->file, "--set");
    assert_int_equal(e->line, 0);
    assert_string_equal(e->section, "sweep");
    assert_string_equal(e->key, "system.n_p");

    defs d;
    defs_init(&d);
    assert_int_equal(gs_preset_apply(p, d.groups, 3), GS_OK);
    assert_true(d.system.lx == 0.25);
    assert_true(d.system.ly == 0.04);
    assert_int_equal(d.method.integrator, 0);
    assert_string_equal(d.method.file, "a=b.xyz"); /* only the first '=' splits */
    assert_string_equal(gs_preset_get(p, "sweep", "system.n_p"), "1:3:1");
    gs_preset_free(p);
}

/* inih would read an indented line as the continuation of the previous value; a long line
 * would be cut at 200 bytes. Neither may change what a preset means. */
static void indented_and_long_lines_load_as_written(void **state)
{
    (void)state;
    char path[] = "/tmp/gs_preset_long_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    fprintf(f, "[system]\n    lx = 0.125\n\tly = 0.0625 ; comment\n[run]\n  times = ");
    for (int i = 0; i < GS_PARAM_LIST_MAX; i++)
        fprintf(f, "%s%.17g", i ? ", " : "", 1.0 / (i + 3));
    fprintf(f, " ; a comment after a long value\n");
    fclose(f);

    gs_preset *p;
    if (gs_preset_load(path, &p))
        fail_msg("%s", gs_last_error());
    defs d;
    defs_init(&d);
    assert_int_equal(gs_preset_apply(p, d.groups, 3), GS_OK);
    assert_true(d.system.lx == 0.125);
    assert_true(d.system.ly == 0.0625);
    assert_int_equal(d.method.times.count, GS_PARAM_LIST_MAX);
    for (int i = 0; i < GS_PARAM_LIST_MAX; i++)
        assert_true(d.method.times.values[i] == 1.0 / (i + 3));
    assert_int_equal(gs_preset_entry_at(p, 2)->line, 5);
    gs_preset_free(p);
    unlink(path);
}

static void resolved_parameters_read_back_identically(void **state)
{
    (void)state;
    defs d;
    defs_init(&d);
    d.system.lx = 0.1 / 3;
    d.system.ly = 2.0 / 3;
    d.system.n_c = 400;
    d.method.integrator = 1;
    d.method.quiet = 1;
    d.method.times.count = GS_PARAM_LIST_MAX;
    for (int i = 0; i < GS_PARAM_LIST_MAX; i++)
        d.method.times.values[i] = exp(-0.37 * i);
    strcpy(d.method.file, "runs/start.xyz");

    char path[] = "/tmp/gs_params_XXXXXX";
    int fd = mkstemp(path);
    FILE *f = fdopen(fd, "w");
    assert_int_equal(gs_preset_write_resolved(f, d.groups, 3), GS_OK);
    fclose(f);

    defs back;
    defs_init(&back);
    gs_preset *p;
    if (gs_preset_load(path, &p))
        fail_msg("%s", gs_last_error());
    assert_int_equal(gs_preset_apply(p, back.groups, 3), GS_OK);
    assert_memory_equal(&back.system, &d.system, sizeof d.system);
    assert_memory_equal(&back.method, &d.method, sizeof d.method);
    gs_preset_free(p);
    unlink(path);
}

static void free_section_is_written_verbatim(void **state)
{
    (void)state;
    char path[600];
    snprintf(path, sizeof path, "%s/chain_top.ini", data_dir);
    gs_preset *p;
    assert_int_equal(gs_preset_load(path, &p), GS_OK);
    assert_int_equal(gs_preset_override(p, "sweep.system.n_p=1:3:1"), GS_OK);
    assert_int_equal(gs_preset_override(p, "sweep.repeats=2"), GS_OK);
    char *text = NULL;
    size_t size = 0;
    FILE *f = open_memstream(&text, &size);
    assert_int_equal(gs_preset_write_section(f, p, "sweep"), GS_OK);
    assert_int_equal(gs_preset_write_section(f, p, "absent"), GS_OK);
    fclose(f);
    assert_string_equal(text, "\n[sweep]\nsystem.n_p = 1:3:1\nrepeats = 2\n");
    free(text);
    gs_preset_free(p);
}

/* The resolved definition of `scene`, malloc'ed. */
/* not inlined: GCC 12 at -O3 takes the returned buffer for the local pointer that
   open_memstream fills and warns of a dangling pointer where the callers edit it */
__attribute__((noinline)) static char *definition_of(const gs_scene *scene, size_t *len)
{
    char *text = NULL;
    FILE *f = open_memstream(&text, len);
    assert_non_null(f);
    assert_int_equal(gs_scene_write_definition(scene, f), GS_OK);
    assert_int_equal(fclose(f), 0);
    return text;
}

/* A checkpoint's definition written without a key (by a granseg that lacks it) describes the
   run the key's default gives: it is no difference there, and one at any other value. */
static void a_stored_definition_without_a_key_stands_for_its_default(void **state)
{
    (void)state;
    static gs_scene scene;
    gs_scene_defaults(&scene);
    size_t now_len, stored_len;
    char *now = definition_of(&scene, &now_len);
    char *stored = definition_of(&scene, &stored_len);
    const char *line = "disk_primitive = auto\n";
    char *at = strstr(stored, line);
    assert_non_null(at);
    memmove(at, at + strlen(line), strlen(at + strlen(line)) + 1);
    stored_len = strlen(stored);
    char diff[512];
    assert_int_equal(gs_scene_stored_definition_diff(stored, stored_len, "checkpoint", now, now_len,
                                                     "params.ini", diff, sizeof diff),
                     0);
    assert_int_equal(gs_scene_definition_diff(stored, stored_len, "checkpoint", now, now_len,
                                              "params.ini", diff, sizeof diff),
                     1);
    scene.render.disk_primitive = GS_DISK_QUADS;
    free(now);
    now = definition_of(&scene, &now_len);
    assert_int_equal(gs_scene_stored_definition_diff(stored, stored_len, "checkpoint", now, now_len,
                                                     "params.ini", diff, sizeof diff),
                     1);
    assert_string_equal(diff, "[render] disk_primitive only in params.ini");
    /* a key the stored text holds still has to agree */
    scene.render.disk_primitive = GS_DISK_AUTO;
    scene.render.width = 640;
    free(now);
    now = definition_of(&scene, &now_len);
    assert_int_equal(gs_scene_stored_definition_diff(stored, stored_len, "checkpoint", now, now_len,
                                                     "params.ini", diff, sizeof diff),
                     1);
    free(now);
    free(stored);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    find_data_dir();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(each_bad_preset_gives_its_own_message),
        cmocka_unit_test(missing_preset_is_an_io_error),
        cmocka_unit_test(nul_byte_in_a_preset_is_an_error),
        cmocka_unit_test(a_preset_that_is_a_directory_says_so),
        cmocka_unit_test(values_of_any_length_load),
        cmocka_unit_test(base_chain_applies_in_order_and_later_values_win),
        cmocka_unit_test(set_overrides_beat_every_file),
        cmocka_unit_test(indented_and_long_lines_load_as_written),
        cmocka_unit_test(resolved_parameters_read_back_identically),
        cmocka_unit_test(free_section_is_written_verbatim),
        cmocka_unit_test(a_stored_definition_without_a_key_stands_for_its_default),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
