/* The run store (granseg/store.h): a simulation is named by the SHA-256 digest of its
   definition text, and each scene that read it (an observer) by the digest of its own resolved
   keys. SHA-256 (nettle) rather than a 64-bit checksum: the key of a store that outlives many
   program versions and many presets must not collide by accident, and the directory name keeps
   only 64 bits of it because the recorded params.ini is compared key for key anyway.

   Products a stored observer lacks are made by running the simulation again with the missing
   observers attached (the same definition and seed give the same trajectory), not by a second
   pass over saved state: the only state a run keeps is its checkpoint at one time, and the
   state at every sample time (a trajectory at the series' rate) would cost more disk than the
   simulation costs CPU. `granseg paper` plans the union of every figure's needs up front, so
   that it never has to.

   An observer's manifest is its `.done` itself: one atomic file is both the mark that the
   observer is complete and the record of what it wrote, so that no crash can leave one
   without the other. A damaged observer is run again rather than patched: its simulation's
   definition and seed give the same bytes, and nothing else restores them. */
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <nettle/sha2.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "granseg/atomic_file.h"
#include "granseg/checkpoint.h"
#include "granseg/fs_util.h"
#include "granseg/manifest.h"
#include "granseg/path.h"
#include "granseg/plan.h"
#include "granseg/plot.h"
#include "granseg/sim.h"
#include "granseg/store.h"

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* Keys left out of the texts at their default: the default draws what a text without the key
   stands for, so that the texts of stored runs without the key keep their digests. */
static const struct {
    const char *section, *line;
} silent_defaults[] = {
    {"[render]", "disk_primitive = auto"},
};

static int silent_default(const char *section, const char *line, size_t len)
{
    for (size_t k = 0; k < sizeof silent_defaults / sizeof silent_defaults[0]; k++) {
        size_t n = strlen(silent_defaults[k].line);
        if (strcmp(section, silent_defaults[k].section) == 0 &&
            strncmp(line, silent_defaults[k].line, n) == 0 &&
            (len == n || (len == n + 1 && line[n] == '\n')))
            return 1;
    }
    return 0;
}

/* Drops comment lines, the `threads` key of [method] and keys at a silent default: none changes
   a result. */
static void normalize(char *text)
{
    char *w = text, *line = text;
    char section[64] = "";
    while (*line) {
        char *end = strchr(line, '\n');
        size_t len = end ? (size_t)(end - line) + 1 : strlen(line);
        int keep = 1;
        if (line[0] == '[') {
            size_t n = strcspn(line, "\n");
            snprintf(section, sizeof section, "%.*s", (int)(n < sizeof section ? n : 0), line);
        }
        if (line[0] == ';' || line[0] == '#')
            keep = 0;
        else if (strcmp(section, "[method]") == 0 && strncmp(line, "threads", 7) == 0 &&
                 (line[7] == ' ' || line[7] == '='))
            keep = 0;
        else if (silent_default(section, line, len))
            keep = 0;
        if (keep) {
            memmove(w, line, len);
            w += len;
        }
        line += len;
    }
    *w = 0;
}

static gs_status read_text(const char *path, char **text);

/* An observer's params.ini as its observer text: normalized, with the plots' title from the
   comment line that names the preset when the request's text has one (`titled`). */
static gs_status read_observer(const char *path, int titled, char **text)
{
    char *raw;
    gs_status s = read_text(path, &raw);
    if (s)
        return s;
    char name[256] = "";
    const char *q = strchr(raw, '\'');
    const char *e = q ? strchr(q + 1, '\'') : NULL;
    if (q && e && raw[0] == ';' && (size_t)(e - q - 1) < sizeof name &&
        memchr(raw, '\n', (size_t)(e - raw)) == NULL)
        snprintf(name, sizeof name, "%.*s", (int)(e - q - 1), q + 1);
    normalize(raw);
    if (!titled) {
        *text = raw;
        return GS_OK;
    }
    size_t len = strlen(raw) + strlen(name) + 32;
    char *all = malloc(len);
    if (!all) {
        free(raw);
        return gs_error(GS_ERR_NOMEM, "%s: cannot allocate", path);
    }
    snprintf(all, len, "%s[plot]\ntitle = %s\n", raw, name);
    free(raw);
    *text = all;
    return GS_OK;
}

static int has_title(const char *observer)
{
    return strstr(observer, "\n[plot]\ntitle = ") != NULL || strncmp(observer, "[plot]\n", 7) == 0;
}

static gs_status groups_text(const gs_scene *scene, size_t first, size_t count, char **text)
{
    static gs_scene copy;
    copy = *scene;
    gs_param_group groups[GS_SCENE_MAX_GROUPS];
    size_t ng = gs_scene_param_groups(&copy, groups);
    if (count > ng - 1 - first)
        count = ng - 1 - first; /* never the free-form [sweep] */
    char *buf = NULL;
    size_t size = 0;
    FILE *out = open_memstream(&buf, &size);
    if (!out)
        return gs_error(GS_ERR_NOMEM, "store: cannot allocate a definition text");
    gs_status s = gs_preset_write_resolved(out, groups + first, count);
    if (fclose(out) != 0 && !s)
        s = gs_error(GS_ERR_NOMEM, "store: cannot write a definition text");
    if (s) {
        free(buf);
        return s;
    }
    normalize(buf);
    *text = buf;
    return GS_OK;
}

gs_status gs_store_definition(const gs_scene *scene, char **text)
{
    char *sim;
    gs_status s = groups_text(scene, 0, 1, &sim);
    if (s)
        return s;
    size_t len = strlen(sim) + 64;
    char *all = malloc(len);
    if (!all) {
        free(sim);
        return gs_error(GS_ERR_NOMEM, "store: cannot allocate a definition text");
    }
    /* the first generation's runs are named without the line, as every store names them */
    if (GS_SIM_TRAJECTORY_GENERATION > 1)
        snprintf(all, len, "%s[run]\nseed = %ld\n[core]\ntrajectory_generation = %d\n", sim,
                 scene->run.seed, GS_SIM_TRAJECTORY_GENERATION);
    else
        snprintf(all, len, "%s[run]\nseed = %ld\n", sim, scene->run.seed);
    free(sim);
    *text = all;
    return GS_OK;
}

gs_status gs_store_observer_text(const gs_scene *scene, char **text)
{
    char *keys;
    gs_status s = groups_text(scene, 0, GS_SCENE_MAX_GROUPS, &keys);
    if (s)
        return s;
    gs_plan plan;
    gs_plan_make(scene, &plan);
    size_t len = strlen(keys) + sizeof scene->name + 32;
    char *all = malloc(len);
    if (!all) {
        free(keys);
        return gs_error(GS_ERR_NOMEM, "store: cannot allocate an observer text");
    }
    /* the plots carry the preset's name as their title; nothing else shows it */
    if (plan.plot)
        snprintf(all, len, "%s[plot]\ntitle = %s\n", keys, scene->name);
    else
        snprintf(all, len, "%s", keys);
    free(keys);
    *text = all;
    return GS_OK;
}

void gs_store_digest(const char *text, char hex[65])
{
    struct sha256_ctx ctx;
    uint8_t digest[SHA256_DIGEST_SIZE];
    sha256_init(&ctx);
    sha256_update(&ctx, strlen(text), (const uint8_t *)text);
    sha256_digest(&ctx, sizeof digest, digest);
    for (size_t i = 0; i < sizeof digest; i++)
        snprintf(hex + 2 * i, 3, "%02x", digest[i]);
}

gs_status gs_store_run_dir(const char *root, const char *definition, char *dir, size_t size)
{
    char hex[65];
    gs_store_digest(definition, hex);
    return gs_path_format(dir, size, "%s/%.*s", root, GS_STORE_KEY_HEX, hex);
}

gs_status gs_store_observer_dir(const char *root, const char *definition, const char *observer,
                                char *dir, size_t size)
{
    char run[PATH_MAX], hex[65];
    gs_status s = gs_store_run_dir(root, definition, run, sizeof run);
    if (s)
        return s;
    gs_store_digest(observer, hex);
    return gs_path_format(dir, size, "%s/o-%.*s", run, GS_STORE_KEY_HEX, hex);
}

static gs_status read_text(const char *path, char **text)
{
    FILE *f;
    gs_status opened = gs_fs_open_input(path, NULL, GS_FS_INI_MAX_BYTES, &f, NULL);
    if (opened)
        return opened;
    char *buf = NULL;
    size_t size = 0, cap = 0;
    for (;;) {
        if (size + 4096 + 1 > cap) {
            cap = 2 * (size + 4096 + 1);
            char *b = realloc(buf, cap);
            if (!b) {
                free(buf);
                fclose(f);
                return gs_error(GS_ERR_NOMEM, "%s: cannot allocate", path);
            }
            buf = b;
        }
        size_t got = fread(buf + size, 1, 4096, f);
        size += got;
        if (got < 4096)
            break;
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        free(buf);
        return gs_error(GS_ERR_IO, "%s: read error", path);
    }
    buf[size] = 0;
    *text = buf;
    return GS_OK;
}

/* The value of [section] key in an INI text as written by gs_preset_write_resolved, or NULL;
   copied into `value`. */
static const char *ini_value(const char *text, const char *section, const char *key, char *value,
                             size_t size)
{
    const char *line = text;
    int in = 0;
    size_t klen = strlen(key);
    while (*line) {
        const char *end = strchr(line, '\n');
        size_t len = end ? (size_t)(end - line) : strlen(line);
        if (line[0] == '[') {
            in = len == strlen(section) + 2 && strncmp(line + 1, section, strlen(section)) == 0;
        } else if (in && len > klen + 2 && strncmp(line, key, klen) == 0 &&
                   strncmp(line + klen, " = ", 3) == 0) {
            size_t vlen = len - klen - 3;
            snprintf(value, size, "%.*s", (int)vlen, line + klen + 3);
            return value;
        }
        line += len + (end ? 1 : 0);
    }
    return NULL;
}

/* The first key where two INI texts differ: "[section] key = A, the request has B". */
static int first_difference(const char *stored, const char *request, char *why, size_t size)
{
    const char *line = request;
    char section[128] = "";
    while (*line) {
        const char *end = strchr(line, '\n');
        size_t len = end ? (size_t)(end - line) : strlen(line);
        if (line[0] == '[' && len > 2) {
            snprintf(section, sizeof section, "%.*s", (int)(len - 2), line + 1);
        } else {
            const char *eq = memchr(line, '=', len);
            if (eq && eq > line) {
                char key[128], want[1024], have[1024];
                size_t kl = (size_t)(eq - line);
                while (kl > 0 && line[kl - 1] == ' ')
                    kl--;
                snprintf(key, sizeof key, "%.*s", (int)kl, line);
                ini_value(request, section, key, want, sizeof want);
                if (!ini_value(stored, section, key, have, sizeof have)) {
                    snprintf(why, size, "[%s] %s is missing, the request has %s", section, key,
                             want);
                    return 1;
                }
                if (strcmp(have, want) != 0) {
                    snprintf(why, size, "[%s] %s = %s, the request has %s", section, key, have,
                             want);
                    return 1;
                }
            }
        }
        line += len + (end ? 1 : 0);
    }
    if (strcmp(stored, request) != 0) {
        snprintf(why, size, "it has keys the request does not have");
        return 1;
    }
    return 0;
}

/* A recorded text (a params.ini in the store) against the request's: GS_ERR_INVALID naming the
   file, the first differing key and both values, when they differ. */
static gs_status compare_recorded(const char *path, const char *stored, const char *request,
                                  const char *what, const char *sharers, const char *dir)
{
    char why[2300];
    if (!first_difference(stored, request, why, sizeof why))
        return GS_OK;
    return gs_error(GS_ERR_INVALID,
                    "%s: %s (%s): the file was edited, or %s share the digest's first %d "
                    "hexadecimal digits; move %s away to run this one",
                    path, what, why, sharers, GS_STORE_KEY_HEX, dir);
}

gs_status gs_store_claim(const char *root, const char *definition)
{
    char dir[PATH_MAX], path[PATH_MAX];
    gs_status s = gs_store_run_dir(root, definition, dir, sizeof dir);
    if (!s)
        s = gs_path_join(path, sizeof path, dir, "params.ini");
    if (!s)
        s = gs_fs_mkdir_p(dir);
    if (s)
        return s;
    if (!exists(path)) {
        gs_atomic_file *f;
        s = gs_atomic_open(path, &f);
        if (s)
            return s;
        FILE *out = gs_atomic_stream(f);
        fprintf(out,
                "; the simulation definition of this stored run: the directory's name is the "
                "start of the SHA-256 digest of these keys\n%s",
                definition);
        return gs_atomic_commit(f);
    }
    char *stored;
    s = read_text(path, &stored);
    if (s)
        return s;
    normalize(stored);
    s = compare_recorded(path, stored, definition, "the stored run has another definition",
                         "two definitions", dir);
    free(stored);
    return s;
}

/* Whether anything of the scene's schedule falls on time `t` (a stop there writes a row or a
   frame): then a run cut at t, or continued from t, would not write the bytes of a run that
   passes t. */
static int due_at(double interval, double t)
{
    if (!(interval > 0))
        return 0;
    double k = round(t / interval);
    return fabs(k * interval - t) <= 1e-9 * fmax(interval, fabs(t));
}

static int schedule_at(const gs_scene *scene, double t)
{
    const gs_run_def *r = &scene->run;
    if (due_at(r->sample_interval, t) || due_at(r->trajectory_interval, t))
        return 1;
    const double iv[4] = {scene->sample.msw_interval, scene->sample.area_interval,
                          scene->sample.voronoi_interval, scene->sample.temperature_interval};
    for (int k = 0; k < 4; k++)
        if ((scene->sample.measures & (1u << k)) && due_at(iv[k], t))
            return 1;
    return 0;
}

static gs_status copy_file(const char *from, const char *to)
{
    FILE *in = fopen(from, "rb");
    if (!in)
        return gs_error(GS_ERR_IO, "%s: %s", from, strerror(errno));
    gs_atomic_file *f;
    gs_status s = gs_atomic_open(to, &f);
    if (s) {
        fclose(in);
        return s;
    }
    FILE *out = gs_atomic_stream(f);
    char buf[65536];
    size_t got;
    while (!s && (got = fread(buf, 1, sizeof buf, in)) > 0)
        if (fwrite(buf, 1, got, out) != got)
            s = gs_error(GS_ERR_IO, "%s: write error", to);
    if (!s && ferror(in))
        s = gs_error(GS_ERR_IO, "%s: read error", from);
    fclose(in);
    if (s) {
        gs_atomic_abort(f);
        return s;
    }
    return gs_atomic_commit(f);
}

/* Files of an observer directory that are the store's, not the scene's products; the lock
   belongs to the directory it is in (it holds the id of the process that ran there). */
static int store_file(const char *name)
{
    return strcmp(name, "checkpoint.bin") == 0 || strcmp(name, "final.bin") == 0 ||
           strcmp(name, ".done") == 0 || strcmp(name, "params.ini") == 0 ||
           strcmp(name, "log.txt") == 0 || strcmp(name, ".granseg.lock") == 0 ||
           strstr(name, ".tmp.") != NULL;
}

/* Copies every product (recursively: frames/, figure_panels/) of `from` into `to`; with
   `state`, the checkpoints too: what an observer with the older marker holds, which no
   manifest describes. */
static gs_status copy_tree(const char *from, const char *to, int state)
{
    gs_status s = gs_fs_mkdir_p(to);
    DIR *d = s ? NULL : opendir(from);
    if (!s && !d)
        return gs_error(GS_ERR_IO, "%s: %s", from, strerror(errno));
    struct dirent *e;
    while (!s && (e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        int is_state =
            strcmp(e->d_name, "checkpoint.bin") == 0 || strcmp(e->d_name, "final.bin") == 0;
        if (store_file(e->d_name) && !(state && is_state))
            continue;
        char a[PATH_MAX], b[PATH_MAX];
        s = gs_path_join(a, sizeof a, from, e->d_name);
        if (!s)
            s = gs_path_join(b, sizeof b, to, e->d_name);
        struct stat st;
        if (s)
            break;
        if (stat(a, &st) != 0)
            s = gs_error(GS_ERR_IO, "%s: %s", a, strerror(errno));
        else if (S_ISDIR(st.st_mode))
            s = copy_tree(a, b, 0);
        else if (S_ISREG(st.st_mode))
            s = copy_file(a, b);
    }
    if (d)
        closedir(d);
    return s;
}

/* An observer's products copied into `to`, each checked against its manifest as it is copied
   (a file changed since the run is refused, naming it); with `state`, final.bin too. An
   observer whose marker holds no manifest (an older granseg's, in a store this process cannot
   write) is copied as it is. */
static gs_status copy_products(const char *from, const gs_manifest *m, const char *to, int state)
{
    if (m->kind != GS_MANIFEST_FOUND)
        return copy_tree(from, to, state);
    gs_status s = gs_fs_mkdir_p(to);
    for (size_t i = 0; !s && i < m->n; i++) {
        const gs_manifest_entry *e = &m->entries[i];
        if (store_file(e->name) && !(state && strcmp(e->name, "final.bin") == 0))
            continue;
        char b[PATH_MAX];
        s = gs_path_join(b, sizeof b, to, e->name);
        const char *slash = strrchr(e->name, '/');
        if (!s && slash) {
            char sub[PATH_MAX];
            s = gs_path_format(sub, sizeof sub, "%s/%.*s", to, (int)(slash - e->name), e->name);
            if (!s)
                s = gs_fs_mkdir_p(sub);
        }
        if (!s)
            s = gs_manifest_copy(from, m, e, b);
    }
    return s;
}

static gs_status mark_done(const char *dir)
{
    return gs_manifest_write(dir, ".done");
}

/* Removes dir/name; a file already gone counts as removed. */
static gs_status remove_in(const char *dir, const char *name)
{
    char p[PATH_MAX];
    gs_status s = gs_path_join(p, sizeof p, dir, name);
    if (!s && remove(p) != 0 && errno != ENOENT)
        s = gs_error(GS_ERR_IO, "cannot remove %s: %s", p, strerror(errno));
    return s;
}

/* Whether an observer that has its marker is done: every file its manifest records is there
   with its size and digest. One that differs, or whose marker is not a whole manifest, is with
   `repair` made not done (the marker and each file that differs removed), so that the store
   runs it again, and without `repair` it is the error, naming the file. A marker without a
   manifest (an older granseg's) is trusted: `*bare` says so, and its manifest is recorded once
   the observer's keys are checked. */
static gs_status check_observer(const char *dir, int repair, int *done, int *bare)
{
    *done = *bare = 0;
    gs_manifest m;
    gs_status s = gs_manifest_read(dir, ".done", &m);
    unsigned char *bad = NULL;
    if (!s && m.kind == GS_MANIFEST_BARE)
        *done = *bare = 1;
    if (!s && m.kind == GS_MANIFEST_FOUND) {
        bad = calloc(m.n ? m.n : 1, 1);
        s = bad ? gs_manifest_check(dir, &m, repair ? bad : NULL)
                : gs_error(GS_ERR_NOMEM, "%s: cannot allocate", dir);
        *done = s == GS_OK;
    }
    if ((s == GS_ERR_INVALID || s == GS_ERR_PARSE) && repair) {
        /* said where the worker's log shows it: the observer runs again */
        fprintf(stderr, "granseg: %s; it runs again\n", gs_last_error());
        s = GS_OK;
        for (size_t i = 0; bad && !s && i < m.n; i++)
            if (bad[i])
                s = remove_in(dir, m.entries[i].name);
        if (!s)
            s = remove_in(dir, ".done");
    }
    free(bad);
    gs_manifest_free(&m);
    return s;
}

/* The manifest of a trusted observer with the older marker; a store this process cannot write
   keeps that marker, and the observer's files are used as they are. */
static void record_bare(const char *dir)
{
    (void)gs_manifest_write(dir, ".done");
}

/* The rows of the stored series.csv of `dir` before time `t`, with the header, into `to`: what a
   run of duration t wrote, when nothing of its schedule falls on t. */
static gs_status truncate_series(const char *dir, const gs_manifest *m, const char *to, double t)
{
    char *text = NULL, from[PATH_MAX];
    size_t size;
    gs_status s = gs_path_join(from, sizeof from, dir, "series.csv");
    if (!s && m->kind == GS_MANIFEST_FOUND) {
        const gs_manifest_entry *e = gs_manifest_find(m, "series.csv");
        s = e ? gs_manifest_load(dir, m, e, &text, &size)
              : gs_error(GS_ERR_INVALID, "%s: not in its manifest %s", from, m->path);
    } else if (!s) {
        s = read_text(from, &text);
    }
    if (s)
        return s;
    char *line = strchr(text, '\n');
    line = line ? line + 1 : text + strlen(text);
    while (*line) {
        char *end;
        double row_t = strtod(line, &end);
        if (!(row_t < t))
            break;
        char *nl = strchr(line, '\n');
        line = nl ? nl + 1 : line + strlen(line);
    }
    s = gs_write_file_atomic(to, text, (size_t)(line - text));
    free(text);
    return s;
}

/* The observer text without its duration, to find observers that differ only in that. */
static void drop_duration(char *text)
{
    char *p = strstr(text, "\n[run]\n");
    p = p ? strstr(p, "\nduration = ") : NULL;
    if (!p)
        return;
    char *end = strchr(p + 1, '\n');
    memmove(p, end ? end : p + strlen(p), strlen(end ? end : p + strlen(p)) + 1);
}

/* A done observer of the same simulation that differs from `want` (without duration) only in
   its duration, the longest one below `d` (longer = 0) or the shortest above (longer = 1),
   whose files match its manifest (one that does not is, with `repair`, made not done). */
static gs_status find_sibling(const char *run_dir, const char *want, double d, int longer,
                              int repair, char *found, size_t size, double *found_d)
{
    found[0] = 0;
    DIR *dir = opendir(run_dir);
    if (!dir)
        return GS_OK;
    struct dirent *e;
    gs_status s = GS_OK;
    while (!s && (e = readdir(dir)) != NULL) {
        if (strncmp(e->d_name, "o-", 2) != 0)
            continue;
        char p[PATH_MAX], q[PATH_MAX];
        s = gs_path_join(p, sizeof p, run_dir, e->d_name);
        if (!s)
            s = gs_path_join(q, sizeof q, p, ".done");
        if (s)
            break;
        if (!exists(q))
            continue;
        if ((s = gs_path_join(q, sizeof q, p, "params.ini")))
            break;
        char *text;
        if (read_observer(q, has_title(want), &text) != GS_OK)
            continue;
        char dur[64];
        double dd = ini_value(text, "run", "duration", dur, sizeof dur) ? strtod(dur, NULL) : NAN;
        drop_duration(text);
        int same = strcmp(text, want) == 0;
        free(text);
        if (!same || !isfinite(dd))
            continue;
        int better = longer ? dd > d && (!found[0] || dd < *found_d)
                            : dd < d && (!found[0] || dd > *found_d);
        if (!better)
            continue;
        if (!longer) {
            if ((s = gs_path_join(q, sizeof q, p, "final.bin")))
                break;
            if (!exists(q))
                continue;
        }
        /* what is served from it must be what its run wrote */
        int done, bare;
        gs_status c = check_observer(p, repair, &done, &bare);
        if (c && c != GS_ERR_INVALID && c != GS_ERR_PARSE) {
            s = c;
            break;
        }
        if (c || !done)
            continue;
        if (bare)
            record_bare(p);
        if ((s = gs_path_format(found, size, "%s", p)))
            break;
        *found_d = dd;
    }
    closedir(dir);
    return s;
}

/* gs_store_serve; with `repair` an observer whose files differ from its manifest is made not
   done (to be run again), without it that is the error, naming the file. */
static gs_status serve(const char *root, const gs_scene *scene, int repair, gs_store_state *state)
{
    char *def = NULL, *obs = NULL;
    gs_status s = gs_store_definition(scene, &def);
    if (!s)
        s = gs_store_observer_text(scene, &obs);
    char dir[PATH_MAX], run_dir[PATH_MAX], p[PATH_MAX];
    if (!s)
        s = gs_store_observer_dir(root, def, obs, dir, sizeof dir);
    if (!s)
        s = gs_store_run_dir(root, def, run_dir, sizeof run_dir);
    *state = GS_STORE_FRESH;
    /* the files first: a params.ini changed since the run is the observer's damage, to be
       repaired, while one that its manifest records is another scene's keys */
    int done = 0, bare = 0;
    if (!s)
        s = gs_path_join(p, sizeof p, dir, ".done");
    if (!s && exists(p))
        s = check_observer(dir, repair, &done, &bare);
    if (!s)
        s = gs_path_join(p, sizeof p, dir, "params.ini");
    if (!s && exists(p)) {
        char *stored;
        s = read_observer(p, has_title(obs), &stored);
        if (!s) {
            s = compare_recorded(p, stored, obs, "the stored products belong to other keys",
                                 "two scenes", dir);
            free(stored);
        }
        if (!s && done) {
            *state = GS_STORE_DONE;
            if (bare)
                record_bare(dir);
        } else if (!s) {
            s = gs_path_join(p, sizeof p, dir, "checkpoint.bin");
            if (!s && exists(p))
                *state = GS_STORE_RESUME;
        }
    }
    if (!s && *state == GS_STORE_FRESH) {
        gs_plan plan;
        gs_plan_make(scene, &plan);
        double d = scene->run.duration;
        drop_duration(obs);
        char longer[PATH_MAX] = "", shorter[PATH_MAX] = "";
        double longer_d = 0, shorter_d = 0;
        /* a longer one: its series rows up to d, when the products are rows and nothing of the
           schedule falls on d (the histogram sums over the whole run, images end with it) */
        int rows_only =
            !(scene->output.products & ~(unsigned)(GS_PRODUCT_SERIES | GS_PRODUCT_PLOT)) &&
            !(plan.measures & GS_MEASURE_VORONOI) && !plan.trajectory;
        if (rows_only && plan.series && !schedule_at(scene, d))
            s = find_sibling(run_dir, obs, d, 1, repair, longer, sizeof longer, &longer_d);
        if (!s && longer[0]) {
            gs_manifest m;
            char b[PATH_MAX];
            s = gs_manifest_read(longer, ".done", &m);
            if (!s)
                s = gs_fs_mkdir_p(dir);
            if (!s)
                s = gs_path_join(b, sizeof b, dir, "series.csv");
            if (!s)
                s = truncate_series(longer, &m, b, d);
            gs_manifest_free(&m);
            if (!s)
                s = gs_path_join(b, sizeof b, dir, "params.ini");
            if (!s)
                s = gs_scene_write_params(scene, b);
            if (!s)
                s = gs_path_join(b, sizeof b, dir, "series.csv");
            if (!s && plan.plot)
                s = gs_plot_series_file(b, dir, scene->name);
            if (!s)
                s = mark_done(dir);
            if (!s)
                *state = GS_STORE_DONE;
        } else if (!s && !(scene->output.products & GS_PRODUCTS_IMAGE)) {
            /* a shorter one: continued from its final state, when nothing fell on its end */
            s = find_sibling(run_dir, obs, d, 0, repair, shorter, sizeof shorter, &shorter_d);
            if (!s && shorter[0] && !schedule_at(scene, shorter_d)) {
                gs_manifest m;
                char a[PATH_MAX], b[PATH_MAX];
                s = gs_manifest_read(shorter, ".done", &m);
                if (!s)
                    s = copy_products(shorter, &m, dir, 1);
                gs_manifest_free(&m);
                if (!s)
                    s = gs_path_join(a, sizeof a, dir, "final.bin");
                if (!s)
                    s = gs_path_join(b, sizeof b, dir, "checkpoint.bin");
                if (!s && rename(a, b) != 0)
                    s = gs_error(GS_ERR_IO, "%s: %s", b, strerror(errno));
                if (!s)
                    s = gs_path_join(b, sizeof b, dir, "params.ini");
                if (!s)
                    s = gs_scene_write_params(scene, b);
                if (!s)
                    *state = GS_STORE_RESUME;
            }
        }
    }
    free(def);
    free(obs);
    return s;
}

gs_status gs_store_serve(const char *root, const gs_scene *scene, gs_store_state *state)
{
    return serve(root, scene, 1, state);
}

/* The observer directory of a scene, into `dir`; 0 when its path does not fit (running it
   reports the path). */
static int observer_dir_of(const char *root, const gs_scene *scene, char *dir, size_t size)
{
    char *def = NULL, *obs = NULL;
    int ok = gs_store_definition(scene, &def) == GS_OK &&
             gs_store_observer_text(scene, &obs) == GS_OK &&
             gs_store_observer_dir(root, def, obs, dir, size) == GS_OK;
    free(def);
    free(obs);
    return ok;
}

int gs_store_finished(const char *root, const gs_scene *scene)
{
    char dir[PATH_MAX], p[PATH_MAX];
    return observer_dir_of(root, scene, dir, sizeof dir) &&
           gs_path_join(p, sizeof p, dir, ".done") == GS_OK && exists(p);
}

int gs_store_complete(const char *root, const gs_scene *const *scenes, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        char dir[PATH_MAX];
        if (!gs_store_finished(root, scenes[i]) ||
            !observer_dir_of(root, scenes[i], dir, sizeof dir))
            return 0;
        gs_manifest m;
        int ok = gs_manifest_read(dir, ".done", &m) == GS_OK;
        /* the older marker is trusted; a manifest is checked against the files */
        if (ok && m.kind == GS_MANIFEST_FOUND)
            ok = gs_manifest_check(dir, &m, NULL) == GS_OK;
        gs_manifest_free(&m);
        if (!ok)
            return 0;
    }
    return 1;
}

gs_status gs_store_run(const char *root, const gs_scene *const *scenes, size_t n, int quiet,
                       long cores)
{
    if (n == 0)
        return GS_OK;
    char *def0 = NULL;
    gs_status s = gs_store_definition(scenes[0], &def0);
    if (!s)
        s = gs_store_claim(root, def0);
    const gs_scene **todo = calloc(n, sizeof *todo);
    gs_run_options *opts = calloc(n, sizeof *opts);
    char(*dirs)[PATH_MAX] = calloc(n, sizeof *dirs);
    char **texts = calloc(n, sizeof *texts);
    double *times = calloc(n, sizeof *times);
    int *state = calloc(n, sizeof *state);
    if (!s && (!todo || !opts || !dirs || !texts || !times || !state))
        s = gs_error(GS_ERR_NOMEM, "store: cannot allocate %zu observers", n);
    size_t m = 0;
    for (size_t i = 0; !s && i < n; i++) {
        char *def = NULL;
        s = gs_store_definition(scenes[i], &def);
        if (!s && strcmp(def, def0) != 0)
            s = gs_error(GS_ERR_INVALID, "store: scene %s is another simulation than %s",
                         scenes[i]->name, scenes[0]->name);
        free(def);
        char *obs = NULL;
        if (!s)
            s = gs_store_observer_text(scenes[i], &obs);
        int dup = 0;
        for (size_t j = 0; !s && j < m; j++)
            dup |= strcmp(texts[j], obs) == 0;
        if (s || dup) {
            free(obs);
            continue;
        }
        gs_store_state st;
        s = gs_store_serve(root, scenes[i], &st);
        if (!s && st != GS_STORE_DONE) {
            texts[m] = obs;
            obs = NULL;
            todo[m] = scenes[i];
            s = gs_store_observer_dir(root, def0, texts[m], dirs[m], sizeof dirs[m]);
            state[m] = (int)st;
            opts[m] = (gs_run_options){
                .out_dir = dirs[m],
                .resume = st == GS_STORE_RESUME,
                .quiet = quiet,
                .cores = cores,
                /* the store reruns this observer: what its directory holds is stale */
                .force = st != GS_STORE_RESUME};
            if (!s && st == GS_STORE_RESUME) {
                char p[PATH_MAX];
                s = gs_path_join(p, sizeof p, dirs[m], "checkpoint.bin");
                if (!s)
                    s = gs_scene_checkpoint_time(scenes[i], p, &times[m]);
            }
            m++;
        }
        free(obs);
    }
    /* groups: the checkpoints at one time resume together; then the fresh ones together */
    int *ran = calloc(m ? m : 1, sizeof *ran);
    const gs_scene **group = calloc(m ? m : 1, sizeof *group);
    gs_run_options *gopts = calloc(m ? m : 1, sizeof *gopts);
    size_t *gidx = calloc(m ? m : 1, sizeof *gidx);
    if (!s && (!ran || !group || !gopts || !gidx))
        s = gs_error(GS_ERR_NOMEM, "store: cannot allocate %zu observers", m);
    for (int pass = 0; !s && pass < 2; pass++) {
        for (size_t i = 0; !s && i < m; i++) {
            if (ran[i] || (pass == 0) != (state[i] == GS_STORE_RESUME))
                continue;
            size_t k = 0;
            for (size_t j = i; j < m; j++) {
                if (ran[j] || state[j] != state[i] ||
                    (state[i] == GS_STORE_RESUME && times[j] != times[i]))
                    continue;
                group[k] = todo[j];
                gopts[k] = opts[j];
                gidx[k++] = j;
                ran[j] = 1;
            }
            /* each observer's marker, its manifest, is written by the run as it finishes */
            s = gs_scene_run_shared(group, gopts, k, 1);
        }
    }
    for (size_t i = 0; texts && i < m; i++)
        free(texts[i]);
    free(def0);
    free(todo);
    free(opts);
    free(dirs);
    free(texts);
    free(times);
    free(state);
    free(ran);
    free(group);
    free(gopts);
    free(gidx);
    return s;
}

double gs_store_checkpoint_time(const char *root, const gs_scene *scene)
{
    char dir[PATH_MAX], p[PATH_MAX];
    double t = 0;
    if (!observer_dir_of(root, scene, dir, sizeof dir) ||
        gs_path_join(p, sizeof p, dir, "checkpoint.bin") || !exists(p) ||
        gs_scene_checkpoint_stop_time(scene, p, &t))
        return 0;
    return fmin(t, fmax(scene->run.duration, 0));
}

int gs_store_running(const char *root, const gs_scene *scene)
{
    char dir[PATH_MAX];
    gs_dir_lock *lock = NULL;
    if (!observer_dir_of(root, scene, dir, sizeof dir) || !exists(dir))
        return 0;
    gs_status s = gs_dir_lock_take(dir, &lock);
    gs_dir_lock_release(lock);
    return s == GS_ERR_UNAVAILABLE;
}

gs_status gs_store_copy_out(const char *root, const gs_scene *scene, const char *dest)
{
    char *def = NULL, *obs = NULL, dir[PATH_MAX], p[PATH_MAX];
    gs_status s = gs_store_definition(scene, &def);
    if (!s)
        s = gs_store_observer_text(scene, &obs);
    /* the recorded keys are checked again: a file edited since the run is not drawn from */
    if (!s)
        s = gs_store_claim(root, def);
    /* what is drawn must be what the run wrote: a stored file changed since is refused here,
       naming it, and repaired by the run that the next batch makes of the observer */
    gs_store_state state = GS_STORE_FRESH;
    if (!s)
        s = serve(root, scene, 0, &state);
    if (!s)
        s = gs_store_observer_dir(root, def, obs, dir, sizeof dir);
    if (!s && state != GS_STORE_DONE)
        s = gs_error(GS_ERR_INVALID, "store: %s has not finished (%s)", scene->name, dir);
    gs_manifest m = {0};
    if (!s)
        s = gs_manifest_read(dir, ".done", &m);
    if (!s)
        s = copy_products(dir, &m, dest, 0);
    gs_manifest_free(&m);
    if (!s)
        s = gs_path_join(p, sizeof p, dest, "params.ini");
    if (!s)
        s = gs_scene_write_params(scene, p);
    free(def);
    free(obs);
    return s;
}
