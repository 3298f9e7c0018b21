/* The plan's host calibration (granseg/calibration.h). The factor is the CPU time a standard
   system takes on this host over the cost model's estimate of it, so a host where the core runs
   as fast as the model says reads 1.00; the run is the core alone (gs_sim_advance, one thread),
   the code path the model's simulation constants were fitted for. */
#include "granseg/calibration.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "granseg/atomic_file.h"
#include "granseg/fs_util.h"
#include "granseg/plan.h"
#include "granseg/scene.h"
#include "granseg/sim.h"

/* The standard system: the paper's full tray at C = 0.45 (figure 3's), the exact update at
   the paper's interval, one thread. The first 0.1 s (the start: placement, first
   predictions) is not timed; the timed span is what the plan estimates. */
#define GS_CALIBRATION_SPAN_TEXT "0.7"
#define GS_CALIBRATION_SETTLE 0.1
static char *const calibration_keys[] = {
    "system.lx=0.18",
    "system.ly=0.09",
    "system.n_c=1600",
    "system.n_p=4800",
    "method.integrator=exact",
    "method.update_fraction=0.01",
    "method.threads=1",
    "run.seed=1",
    ("run.duration=" GS_CALIBRATION_SPAN_TEXT), /* one element: the parentheses say so */
    "output.products=series",
};

/* Factors outside these bounds are a damaged file, not a host. */
static const double factor_min = 0.01, factor_max = 100;

static const char file_format[] = "granseg-calibration 1";

void gs_calibration_cpu_model(char *model, size_t size)
{
    snprintf(model, size, "unknown");
    FILE *f = fopen("/proc/cpuinfo", "r");
    if (!f)
        return;
    char line[1024];
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, "model name", 10) != 0)
            continue;
        const char *colon = strchr(line, ':');
        if (!colon)
            continue;
        const char *v = colon + 1;
        while (*v == ' ' || *v == '\t')
            v++;
        size_t n = strcspn(v, "\r\n");
        while (n > 0 && (v[n - 1] == ' ' || v[n - 1] == '\t'))
            n--;
        if (n > 0)
            snprintf(model, size, "%.*s", (int)n, v);
        break;
    }
    fclose(f);
}

gs_status gs_calibration_path(char *path, size_t size)
{
    const char *env = getenv(GS_CALIBRATION_ENV);
    const char *xdg = getenv("XDG_CACHE_HOME"), *home = getenv("HOME");
    int n;
    if (env && *env)
        n = snprintf(path, size, "%s", env);
    else if (xdg && xdg[0] == '/')
        n = snprintf(path, size, "%s/granseg/calibration.ini", xdg);
    else if (home && home[0] == '/')
        n = snprintf(path, size, "%s/.cache/granseg/calibration.ini", home);
    else
        return gs_error(GS_ERR_UNAVAILABLE, "no cache directory (neither XDG_CACHE_HOME nor HOME "
                                            "is an absolute path)");
    if (n < 0 || (size_t)n >= size)
        return gs_error(GS_ERR_INVALID, "calibration path too long");
    return GS_OK;
}

/* A value that is printable text without control characters, as the file stores it. */
static int is_text(const char *s)
{
    if (!*s)
        return 0;
    for (; *s; s++)
        if ((unsigned char)*s < 0x20 || *s == 0x7f)
            return 0;
    return 1;
}

static int parse_number(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end || errno || !isfinite(v))
        return 0;
    *out = v;
    return 1;
}

enum { K_FORMAT, K_CPU, K_COMMIT, K_BUILD, K_FACTOR, K_MEASURED, K_PLANNED, K_AT, K_COUNT };
static const char *const key_names[K_COUNT] = {"format",        "cpu_model",  "commit",
                                               "build",         "factor",     "measured_cpu_s",
                                               "planned_cpu_s", "measured_at"};

/* One "key = value" line into its field; 0 with `why` set when it is not one of ours. */
static int take_line(char *line, gs_calibration *c, int seen[K_COUNT], char *why, size_t size)
{
    char *eq = strstr(line, " = ");
    if (!eq) {
        snprintf(why, size, "not a \"key = value\" line");
        return 0;
    }
    *eq = 0;
    const char *value = eq + 3;
    int k = 0;
    while (k < K_COUNT && strcmp(line, key_names[k]) != 0)
        k++;
    if (k == K_COUNT) {
        snprintf(why, size, "unknown key '%.40s'", line);
        return 0;
    }
    if (seen[k]++) {
        snprintf(why, size, "%s given twice", key_names[k]);
        return 0;
    }
    if (!is_text(value)) {
        snprintf(why, size, "%s: not a printable value", key_names[k]);
        return 0;
    }
    int ok = 1;
    switch (k) {
    case K_FORMAT:
        ok = strcmp(value, file_format) == 0;
        break;
    case K_CPU:
        ok = (size_t)snprintf(c->cpu_model, sizeof c->cpu_model, "%s", value) < sizeof c->cpu_model;
        break;
    case K_COMMIT:
        ok = (size_t)snprintf(c->commit, sizeof c->commit, "%s", value) < sizeof c->commit;
        break;
    case K_BUILD:
        ok = (size_t)snprintf(c->build, sizeof c->build, "%s", value) < sizeof c->build;
        break;
    case K_FACTOR:
        ok = parse_number(value, &c->factor);
        break;
    case K_MEASURED:
        ok = parse_number(value, &c->measured_cpu) && c->measured_cpu > 0;
        break;
    case K_PLANNED:
        ok = parse_number(value, &c->planned_cpu) && c->planned_cpu > 0;
        break;
    case K_AT:
        ok = (size_t)snprintf(c->measured_at, sizeof c->measured_at, "%s", value) <
             sizeof c->measured_at;
        break;
    }
    if (!ok)
        snprintf(why, size, "%s: bad value '%.60s'", key_names[k], value);
    return ok;
}

gs_status gs_calibration_read(const char *path, const char *cpu_model, const char *commit,
                              const char *build, gs_calibration *cal)
{
    memset(cal, 0, sizeof *cal);
    FILE *f = NULL;
    gs_status s = gs_fs_open_input(path, "calibration", GS_CALIBRATION_MAX_BYTES, &f, NULL);
    if (s)
        return s;
    int seen[K_COUNT] = {0};
    char line[GS_CALIBRATION_MAX_BYTES + 2], why[160] = "";
    int lineno = 0;
    while (!s && fgets(line, sizeof line, f)) {
        lineno++;
        size_t n = strlen(line);
        if (n == 0 || line[n - 1] != '\n' || memchr(line, 0, n)) {
            s = gs_error(GS_ERR_PARSE,
                         "%s:%d: not a calibration file (a line not ended or "
                         "holding a NUL byte)",
                         path, lineno);
            break;
        }
        line[n - 1] = 0;
        if (line[0] == '#')
            continue;
        if (!take_line(line, cal, seen, why, sizeof why))
            s = gs_error(GS_ERR_PARSE, "%s:%d: not a calibration file (%s)", path, lineno, why);
    }
    if (!s && ferror(f))
        s = gs_error(GS_ERR_IO, "cannot read calibration %s", path);
    fclose(f);
    for (int k = 0; !s && k < K_COUNT; k++)
        if (!seen[k])
            s = gs_error(GS_ERR_PARSE, "%s: not a calibration file (no %s)", path, key_names[k]);
    /* the factor is the ratio of the two times: a file where it is not was edited or damaged */
    if (!s && (!(cal->factor >= factor_min && cal->factor <= factor_max) ||
               fabs(cal->factor - cal->measured_cpu / cal->planned_cpu) > 1e-6 * cal->factor))
        s = gs_error(GS_ERR_PARSE,
                     "%s: not a calibration file (factor %g is not measured_cpu_s / "
                     "planned_cpu_s within %g .. %g)",
                     path, cal->factor, factor_min, factor_max);
    if (!s && strcmp(cal->cpu_model, cpu_model) != 0)
        s = gs_error(GS_ERR_INVALID, "%s was measured on CPU '%s', this host is '%s'", path,
                     cal->cpu_model, cpu_model);
    if (!s && strcmp(cal->commit, commit) != 0)
        s = gs_error(GS_ERR_INVALID, "%s was measured by commit %s, this binary is %s", path,
                     cal->commit, commit);
    if (!s && strcmp(cal->build, build) != 0)
        s = gs_error(GS_ERR_INVALID, "%s was measured by a build with '%s', this binary's is '%s'",
                     path, cal->build, build);
    if (s)
        return s;
    snprintf(cal->path, sizeof cal->path, "%s", path);
    return GS_OK;
}

gs_status gs_calibration_write(const gs_calibration *cal, const char *path)
{
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    gs_status s = GS_OK;
    if (slash && slash != dir) {
        *slash = 0;
        s = gs_fs_mkdir_p(dir);
    }
    gs_atomic_file *af = NULL;
    if (!s)
        s = gs_atomic_open(path, &af);
    if (s)
        return s;
    FILE *out = gs_atomic_stream(af);
    fprintf(out,
            "# granseg's plan calibration: CPU seconds on this host per CPU second of the cost\n"
            "# model (factor = measured_cpu_s / planned_cpu_s); measured again when the CPU\n"
            "# model, the commit or the build differs\n");
    fprintf(out, "format = %s\n", file_format);
    fprintf(out, "cpu_model = %s\n", cal->cpu_model);
    fprintf(out, "commit = %s\n", cal->commit);
    fprintf(out, "build = %s\n", cal->build);
    fprintf(out, "factor = %.17g\n", cal->factor);
    fprintf(out, "measured_cpu_s = %.17g\n", cal->measured_cpu);
    fprintf(out, "planned_cpu_s = %.17g\n", cal->planned_cpu);
    fprintf(out, "measured_at = %s\n", cal->measured_at);
    return gs_atomic_commit(af);
}

static double cpu_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

gs_status gs_calibration_measure(gs_calibration *cal)
{
    static gs_scene scene;
    gs_status s = gs_scene_load(NULL, calibration_keys,
                                sizeof calibration_keys / sizeof calibration_keys[0], &scene);
    if (s)
        return gs_error(s, "calibration system: %s", gs_last_error());
    gs_plan plan;
    gs_plan_make(&scene, &plan);
    gs_sim *sim = NULL;
    s = gs_sim_create(&scene.sim, (uint64_t)scene.run.seed, &sim);
    if (!s)
        s = gs_sim_advance(sim, GS_CALIBRATION_SETTLE);
    double t0 = cpu_seconds();
    if (!s)
        s = gs_sim_advance(sim, GS_CALIBRATION_SETTLE + scene.run.duration);
    double used = cpu_seconds() - t0;
    gs_sim_free(sim);
    if (s)
        return gs_error(s, "calibration run: %s", gs_last_error());
    if (!(used > 0) || !(plan.cost_sim > 0))
        return gs_error(GS_ERR_NUMERIC, "calibration run: no CPU time measured");
    cal->measured_cpu = used;
    cal->planned_cpu = plan.cost_sim;
    cal->factor = used / plan.cost_sim;
    gs_calibration_cpu_model(cal->cpu_model, sizeof cal->cpu_model);
    snprintf(cal->commit, sizeof cal->commit, "%s", gs_build_commit());
    snprintf(cal->build, sizeof cal->build, "%s", gs_build_flags());
    time_t now = time(NULL);
    struct tm tm;
    gmtime_r(&now, &tm);
    strftime(cal->measured_at, sizeof cal->measured_at, "%Y-%m-%dT%H:%M:%SZ", &tm);
    cal->measured_now = 1;
    return GS_OK;
}

gs_status gs_calibration_get(const char *command, FILE *messages, gs_calibration *cal)
{
    memset(cal, 0, sizeof *cal);
    const char *env = getenv(GS_CALIBRATION_ENV);
    if (env && strcmp(env, "none") == 0) {
        cal->factor = 1;
        cal->reference = 1;
        return GS_OK;
    }
    char model[256], path[4096];
    gs_calibration_cpu_model(model, sizeof model);
    gs_status where = gs_calibration_path(path, sizeof path);
    char why[512] = "";
    if (where)
        snprintf(why, sizeof why, "%s", gs_last_error());
    if (!where) {
        struct stat st;
        int missing = stat(path, &st) != 0 && errno == ENOENT;
        if (!missing &&
            gs_calibration_read(path, model, gs_build_commit(), gs_build_flags(), cal) == GS_OK)
            return GS_OK;
        if (!missing && messages)
            fprintf(messages, "granseg %s: ignoring the calibration: %s\n", command,
                    gs_last_error());
    }
    if (messages)
        fprintf(messages,
                "granseg %s: calibrating the cost model on this host (%s s of the "
                "standard system)\n",
                command, GS_CALIBRATION_SPAN_TEXT);
    gs_status s = gs_calibration_measure(cal);
    if (s)
        return s;
    if (!where && gs_calibration_write(cal, path) == GS_OK) {
        snprintf(cal->path, sizeof cal->path, "%s", path);
        return GS_OK;
    }
    if (!where)
        snprintf(why, sizeof why, "%s", gs_last_error());
    snprintf(cal->not_cached, sizeof cal->not_cached, "%s", why);
    if (messages)
        fprintf(messages, "granseg %s: the calibration is not cached: %s\n", command, why);
    return GS_OK;
}

void gs_calibration_print(const gs_calibration *cal, FILE *out)
{
    if (cal->reference) {
        fprintf(out,
                "calibration: 1.00 = reference host; this host taken as 1.00 (%s=none), "
                "not measured\n",
                GS_CALIBRATION_ENV);
        return;
    }
    fprintf(out,
            "calibration: 1.00 = reference host; this host %.2f, measured %s (%.3g CPU s "
            "against %.3g planned)%s, ",
            cal->factor, cal->measured_at, cal->measured_cpu, cal->planned_cpu,
            cal->measured_now ? " by this command" : "");
    if (cal->path[0])
        fprintf(out, "cached in %s\n", cal->path);
    else
        fprintf(out, "not cached (%s)\n", cal->not_cached);
}
