/* The runner: one simulation, its sample, trajectory, frame and checkpoint times merged into a
   single schedule. The simulation stops at each scheduled time exactly (stopping does not
   change its trajectory), the plan's measures and sinks see the snapshot, and nothing that no
   product asked for is computed.

   One simulation may carry several observers (gs_scene_run_shared): scenes with the same
   simulation definition and seed, each with its own measures, sinks, output directory and
   duration. Each observer keeps the schedule it has alone (its own cursor, its own stop times
   computed by the same arithmetic) and is visited only at its own stops, so that its files are
   the bytes its scene writes when it runs alone; the stops of the others only interrupt the
   simulation, which does not change the trajectory. */
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "granseg/atomic_file.h"
#include "granseg/checkpoint.h"
#include "granseg/clock.h"
#include "granseg/csv.h"
#include "granseg/fs_util.h"
#include "granseg/manifest.h"
#include "granseg/path.h"
#include "granseg/plan.h"
#include "granseg/plot.h"
#include "granseg/scene.h"
#include "granseg/trajectory.h"
#include "granseg/voronoi.h"

static volatile sig_atomic_t stop_requested;

void gs_scene_request_stop(void)
{
    stop_requested = 1;
}

int gs_scene_stop_requested(void)
{
    return stop_requested != 0;
}

enum { BASE_COLUMNS = 7 };
/* Written by every run, whatever the measures: time [s], cumulative collisions, total kinetic
   energy of each species [J], mean kinetic energy per particle of each species [J], pressure
   [N/m]. */
static const char *const base_names[BASE_COLUMNS] = {"t",         "collisions", "ke_c",    "ke_p",
                                                     "ke_mean_c", "ke_mean_p",  "pressure"};
enum { PAIR_COLUMNS = 5 };
/* Written after the base columns when the temperature measure is on (the runs that study how
   the species exchange energy), and only then, so that every other run's series keeps its
   columns: cumulative collisions c-c, c-p, p-p, c-wall, p-wall, which sum to `collisions`. */
static const char *const pair_names[PAIR_COLUMNS] = {
    "collisions_cc", "collisions_cp", "collisions_pp", "collisions_cw", "collisions_pw"};

/* What the runner saves next to the simulation state so that a resumed run writes exactly the
   bytes the uninterrupted one would (the checkpoint's "marks" section). */
typedef struct run_marks {
    double time;
    uint64_t series_offset;
    uint64_t traj_offset;
    double last_sample_time;
    double last_sample_virial;
    uint64_t movie_bytes; /* of movie.<ext>.part, whose frames all precede the checkpoint */
} run_marks;

/* The checkpoint's marks, the one reading of their section that resuming and the store's
   progress share. */
static gs_status read_marks(const gs_checkpoint *ck, const char *what, run_marks *out)
{
    const gs_checkpoint_section *marks = gs_checkpoint_find(ck, "marks");
    if (!marks || marks->size != sizeof *out)
        return gs_error(GS_ERR_PARSE, "%s: the 'marks' section is missing or of the wrong size",
                        what);
    memcpy(out, marks->data, sizeof *out);
    return GS_OK;
}
typedef struct runner {
    const gs_scene *scene;
    const gs_run_options *opt;
    gs_plan plan;
    char path[PATH_MAX]; /* the last path_in */
    gs_sim *sim;
    gs_measure_set *measures;
    long msw_col, rho_col;    /* measure-set columns that show a field was computed now, or -1 */
    gs_msw_workspace *ov_msw; /* overlays at frame times when no measure computed them */
    gs_voronoi *ov_vor;
    gs_visuals *visuals;
    gs_csv *series;
    gs_traj_writer *traj;
    size_t n_columns;
    gs_csv_column columns[64];
    int pair_columns; /* the by-species collision columns follow the base columns */
    double *row;
    run_marks marks;
    double t_end;
    double t;          /* this observer's cursor: its last stop */
    double next;       /* its next stop */
    int active;        /* started and not yet finished */
    int closed;        /* its sinks are closed */
    gs_dir_lock *lock; /* held on the output directory from start to finish */
    int claimed;       /* a fresh start took the directory */
    int start_failed;  /* then failed before its first step: its files go with the lock */
    int keep_final;    /* a run of the run store: it keeps final.bin, continued to longer runs */
} runner;

/* `name` in the run directory, into r->path. */
static gs_status path_in(runner *r, const char *name)
{
    return gs_path_join(r->path, sizeof r->path, r->opt->out_dir, name);
}

/* The definition the simulation runs: `method.threads = 0` takes the run's share of the cores
   where it has one (opt->cores). The scene keeps 0, as params.ini and the checkpoints record
   it: the results do not depend on the count. */
static gs_sim_def sim_def_of(const runner *r)
{
    gs_sim_def d = r->scene->sim;
    if (d.threads == 0 && r->opt->cores > 0)
        d.threads = r->opt->cores;
    return d;
}

/* Through the atomic module: a histogram cut by a full disk never looks whole. */
gs_status gs_scene_write_histogram(const gs_measure_set *set, const char *path)
{
    gs_atomic_file *f;
    gs_status s = gs_atomic_open(path, &f);
    if (s)
        return s;
    s = gs_measure_set_write_histogram(set, gs_atomic_stream(f));
    if (s) {
        char why[512];
        snprintf(why, sizeof why, "%s", gs_last_error());
        gs_atomic_abort(f);
        return gs_error(s, "%s: %s", path, why);
    }
    return gs_atomic_commit(f);
}

static double next_multiple(double interval, double after)
{
    if (!(interval > 0))
        return INFINITY;
    double k = floor(after / interval + 1e-9) + 1;
    return k * interval;
}

static int due(double interval, double t)
{
    if (!(interval > 0))
        return 0;
    double k = round(t / interval);
    return fabs(k * interval - t) <= 1e-9 * fmax(interval, fabs(t));
}

static gs_status write_series_row(runner *r, const gs_snapshot *snap)
{
    double ke[2] = {0, 0};
    size_t count[2] = {0, 0};
    for (size_t i = 0; i < snap->n; i++) {
        int s = snap->species[i];
        ke[s] += 0.5 * snap->mass[i] * (snap->vx[i] * snap->vx[i] + snap->vy[i] * snap->vy[i]);
        count[s]++;
    }
    gs_sim_stats st = gs_sim_stats_get(r->sim);
    double dt = snap->time - r->marks.last_sample_time;
    /* 2-D virial pressure: P A = sum of kinetic energies + (1/(2 dt)) sum r_ij . dp_i */
    double pressure = dt > 0
                          ? (ke[0] + ke[1] + (st.virial - r->marks.last_sample_virial) / (2 * dt)) /
                                (snap->lx * snap->ly)
                          : NAN;
    r->marks.last_sample_time = snap->time;
    r->marks.last_sample_virial = st.virial;
    double *row = r->row;
    size_t k = 0;
    row[k++] = snap->time;
    row[k++] = (double)snap->collisions;
    row[k++] = ke[0];
    row[k++] = ke[1];
    row[k++] = count[0] ? ke[0] / (double)count[0] : NAN;
    row[k++] = count[1] ? ke[1] / (double)count[1] : NAN;
    row[k++] = pressure;
    if (r->pair_columns) {
        for (int p = 0; p < GS_PAIR_COUNT; p++)
            row[k++] = (double)st.pair_by_species[p];
        for (int sp = 0; sp < GS_SPECIES_COUNT; sp++)
            row[k++] = (double)st.wall_by_species[sp];
    }
    if (r->measures) {
        for (size_t c = 0; c < gs_measure_set_column_count(r->measures); c++)
            row[k + c] = NAN;
    }
    return GS_OK;
}

/* Before the checkpoint is read: the set's accumulated state is restored from it. */
static gs_status create_measures(runner *r)
{
    if (!r->plan.measures)
        return GS_OK;
    gs_sample_def sample = r->scene->sample;
    sample.measures = r->plan.measures;
    return gs_measure_set_create(&sample, &r->scene->msw, &r->measures);
}

/* The bytes a writer left in a memory stream, as one checkpoint section. */
typedef struct mem_section {
    char *data;
    size_t size;
    FILE *fp;
} mem_section;

static gs_status definition_text(const gs_scene *scene, mem_section *m)
{
    m->fp = open_memstream(&m->data, &m->size);
    if (!m->fp)
        return gs_error(GS_ERR_NOMEM, "cannot allocate the checkpoint's definition");
    gs_status s = gs_scene_write_definition(scene, m->fp);
    if (fclose(m->fp) != 0 && !s)
        s = gs_error(GS_ERR_NOMEM, "cannot allocate the checkpoint's definition");
    m->fp = NULL;
    return s;
}

/* `stopping`: the checkpoint of a stop request, which bounds the work left to the movie. */
static gs_status save_checkpoint(runner *r, const char *name, int stopping)
{
    gs_status s = GS_OK;
    if (r->series)
        s = gs_csv_sync(r->series);
    if (!s && r->traj)
        s = gs_traj_writer_sync(r->traj);
    if (!s && r->visuals)
        s = gs_visuals_checkpoint(r->visuals, stopping, &r->marks.movie_bytes);
    if (s)
        return s;
    /* the cursor, not the simulation's time: an observer of a shared run may have had its last
       stop before the time another observer's checkpoint is due, and a stop between two events
       leaves the simulation past the last stop */
    r->marks.time = r->t;
    r->marks.series_offset = r->series ? gs_csv_offset(r->series) : 0;
    r->marks.traj_offset = r->traj ? gs_traj_writer_offset(r->traj) : 0;
    mem_section def = {0}, sim = {0}, meas = {0};
    s = definition_text(r->scene, &def);
    if (!s && !(sim.fp = open_memstream(&sim.data, &sim.size)))
        s = gs_error(GS_ERR_NOMEM, "cannot allocate the checkpoint");
    if (!s)
        s = gs_sim_save(r->sim, sim.fp);
    if (sim.fp && fclose(sim.fp) != 0 && !s)
        s = gs_error(GS_ERR_NOMEM, "cannot allocate the checkpoint");
    if (!s && r->measures) {
        if (!(meas.fp = open_memstream(&meas.data, &meas.size)))
            s = gs_error(GS_ERR_NOMEM, "cannot allocate the checkpoint");
        if (!s)
            s = gs_measure_set_save(r->measures, meas.fp);
        if (meas.fp && fclose(meas.fp) != 0 && !s)
            s = gs_error(GS_ERR_NOMEM, "cannot allocate the checkpoint");
    }
    if (!s) {
        gs_checkpoint_section sec[4] = {
            {"definition", (const unsigned char *)def.data, def.size},
            {"marks", (const unsigned char *)&r->marks, sizeof r->marks},
            {"sim", (const unsigned char *)sim.data, sim.size},
            {"measures", (const unsigned char *)meas.data, meas.size},
        };
        s = path_in(r, name);
        if (!s)
            s = gs_checkpoint_write(r->path, sec, r->measures ? 4 : 3);
    }
    free(def.data);
    free(sim.data);
    free(meas.data);
    return s;
}

/* A section read through a stream must be used up exactly: a size that disagrees with what its
   reader took means the section belongs to another layout. */
static gs_status section_stream(const gs_checkpoint *ck, const char *name, const char *what,
                                FILE **out)
{
    *out = NULL;
    const gs_checkpoint_section *sec = gs_checkpoint_find(ck, name);
    if (!sec)
        return gs_error(GS_ERR_PARSE, "%s has no '%s' section", what, name);
    if (sec->size == 0)
        return gs_error(GS_ERR_PARSE, "%s: the '%s' section is empty", what, name);
    *out = fmemopen((void *)sec->data, sec->size, "rb");
    if (!*out)
        return gs_error(GS_ERR_NOMEM, "cannot read the '%s' section of %s", name, what);
    return GS_OK;
}

static gs_status close_section(FILE *in, gs_status s, const char *what, const char *name)
{
    if (!s && fgetc(in) != EOF)
        s = gs_error(GS_ERR_PARSE, "%s: the '%s' section is longer than its contents", what, name);
    if (in)
        fclose(in);
    return s;
}

/* A definition's text without its [run] duration: the run store continues a finished run from
   its final state to a longer duration, so there the checkpoint's duration may differ from
   params.ini's; every other key must agree (and for `run --resume` the duration too). */
static void drop_duration(char *text, size_t *size)
{
    for (char *line = text; line < text + *size;) {
        char *end = memchr(line, '\n', (size_t)(text + *size - line));
        end = end ? end + 1 : text + *size;
        if (strncmp(line, "duration = ", 11) == 0) {
            memmove(line, end, (size_t)(text + *size - end));
            *size -= (size_t)(end - line);
            continue;
        }
        line = end;
    }
}

/* Everything a checkpoint holds, checked against the run's definition and restored into `r`
   (r->measures, when the plan has measures, must exist already). The simulation read is kept
   as r->sim when `keep`; the other observers of a shared run only check theirs. */
static gs_status restore(runner *r, const gs_checkpoint *ck, const char *what, int keep)
{
    const gs_checkpoint_section *def = gs_checkpoint_find(ck, "definition");
    if (!def)
        return gs_error(GS_ERR_PARSE, "%s has no 'definition' section", what);
    mem_section now = {0};
    char *then = malloc(def->size + 1);
    size_t then_size = def->size;
    gs_status s = then ? definition_text(r->scene, &now)
                       : gs_error(GS_ERR_NOMEM, "cannot compare the checkpoint's definition");
    if (!s) {
        memcpy(then, def->data, def->size);
        if (r->keep_final) {
            drop_duration(then, &then_size);
            drop_duration(now.data, &now.size);
        }
        char diff[1536];
        size_t n = gs_scene_stored_definition_diff(then, then_size, "checkpoint", now.data,
                                                   now.size, "params.ini", diff, sizeof diff);
        if (n)
            s = gs_error(GS_ERR_INVALID,
                         "%s belongs to another definition than the run's params.ini "
                         "(%zu %s: %s); restore params.ini, or start again with "
                         "granseg run PRESET --force",
                         what, n, n == 1 ? "key differs" : "keys differ", diff);
    }
    free(now.data);
    free(then);
    if (!s)
        s = read_marks(ck, what, &r->marks);
    FILE *in = NULL;
    if (!s)
        s = section_stream(ck, "sim", what, &in);
    gs_sim *sim = NULL;
    if (!s) {
        gs_sim_def def = sim_def_of(r);
        s = gs_sim_load(&def, in, &sim);
        s = close_section(in, s, what, "sim");
    }
    /* a simulation state without the by-species counts would continue collisions_cc, ... from
       zero while `collisions` goes on from its total: no column may be wrong silently */
    if (!s && (r->plan.measures & GS_MEASURE_TEMPERATURE) && !gs_sim_species_counts_complete(sim))
        s = gs_error(GS_ERR_INVALID,
                     "%s holds a simulation state without collision counts by species pair (a "
                     "GSSMCHK3 or GSSMCHK2 layout, written by an older granseg), so the "
                     "temperature measure's columns "
                     "collisions_cc, collisions_cp, collisions_pp, collisions_cw, collisions_pw "
                     "cannot be continued from it; start the run again with granseg run PRESET "
                     "--force",
                     what);
    if (!s && !r->measures && gs_checkpoint_find(ck, "measures"))
        s = gs_error(GS_ERR_PARSE, "%s holds measures that the run does not have", what);
    if (!s && r->measures) {
        s = section_stream(ck, "measures", what, &in);
        if (!s) {
            s = gs_measure_set_load(r->measures, in);
            s = close_section(in, s, what, "measures");
        }
    }
    /* the marks hold the observer's last stop, at or before the simulation's time, and the
       last sample at or before that stop */
    if (!s && !(isfinite(r->marks.time) && r->marks.time >= 0 &&
                r->marks.time <= gs_sim_time(sim) + 1e-9 * fmax(1, fabs(r->marks.time))))
        s = gs_error(GS_ERR_PARSE,
                     "%s: the marks' time, %.17g s, is not at or before the simulation's, "
                     "%.17g s",
                     what, r->marks.time, gs_sim_time(sim));
    if (!s && !(isfinite(r->marks.last_sample_time) && r->marks.last_sample_time >= 0 &&
                r->marks.last_sample_time <= r->marks.time + 1e-9 * fmax(1, r->marks.time) &&
                isfinite(r->marks.last_sample_virial)))
        s = gs_error(GS_ERR_PARSE,
                     "%s: the last sample's time, %.17g s, is not at or before the marks' %.17g "
                     "s, or its virial (%.17g) is not finite",
                     what, r->marks.last_sample_time, r->marks.time, r->marks.last_sample_virial);
    if (!s)
        r->t = r->marks.time;
    if (!s && keep)
        r->sim = sim;
    else
        gs_sim_free(sim);
    /* every message names the file */
    if (s) {
        char why[1024];
        snprintf(why, sizeof why, "%s", gs_last_error());
        if (!strstr(why, what))
            s = gs_error(s, "%s: %s", what, why);
    }
    return s;
}

uint64_t gs_scene_checkpoint_max_bytes(const gs_scene *scene)
{
    /* a state holds some 200 bytes a particle (its arrays, its neighbour list's references,
       its calendar slot) and the measures a histogram: 64 KiB a particle and 1 GiB besides are
       far beyond any checkpoint of the run, yet a file of terabytes is refused unallocated */
    uint64_t n = (uint64_t)(scene->sim.n_c > 0 ? scene->sim.n_c : 0) +
                 (uint64_t)(scene->sim.n_p > 0 ? scene->sim.n_p : 0);
    return (UINT64_C(1) << 30) + n * (UINT64_C(64) << 10);
}

/* Every observer's checkpoint holds the simulation's state; the first one read gives the
   shared simulation (`keep`), the others are read past. */
static gs_status load_checkpoint(runner *r, int keep)
{
    char path[PATH_MAX];
    gs_status s = gs_path_join(path, sizeof path, r->opt->out_dir, "checkpoint.bin");
    if (s)
        return s;
    gs_checkpoint ck;
    s = gs_checkpoint_read(path, gs_scene_checkpoint_max_bytes(r->scene), &ck);
    if (s == GS_ERR_IO && access(path, F_OK) != 0)
        return gs_error(GS_ERR_IO, "%s: %s (nothing to resume)", path, strerror(ENOENT));
    if (!s)
        s = restore(r, &ck, path, keep);
    gs_checkpoint_free(&ck);
    return s;
}

gs_status gs_scene_checkpoint_check(const gs_scene *scene, const void *data, size_t size)
{
    gs_run_options opt = {.out_dir = "."};
    runner r = {.scene = scene, .opt = &opt};
    gs_plan_make(scene, &r.plan);
    gs_checkpoint ck;
    gs_status s = gs_checkpoint_parse("checkpoint", data, size, &ck);
    if (!s)
        s = create_measures(&r);
    if (!s)
        s = restore(&r, &ck, "checkpoint", 1);
    gs_measure_set_free(r.measures);
    gs_sim_free(r.sim);
    return s;
}

static gs_status open_trajectory(runner *r)
{
    gs_status s = path_in(r, "traj.xyz");
    return s ? s
             : gs_traj_writer_open(r->path, r->opt->resume ? r->marks.traj_offset : UINT64_MAX,
                                   &r->traj);
}

static gs_status start_sim(runner *r)
{
    const gs_scene *sc = r->scene;
    gs_sim_def def = sim_def_of(r);
    /* the stop flag from the start: compressing and equilibrating may take long */
    if (sc->sim.init_method != GS_INIT_FILE)
        return gs_sim_create_stoppable(&def, (uint64_t)sc->run.seed, &stop_requested, &r->sim);
    /* start from the last frame of a trajectory */
    gs_traj_reader *reader;
    gs_status s = gs_traj_reader_open(sc->sim.init_file, &reader);
    if (s)
        return s;
    gs_frame frame = {0}, last = {0};
    double radius[2] = {sc->sim.species[0].radius, sc->sim.species[1].radius};
    double mass[2] = {sc->sim.species[0].mass, sc->sim.species[1].mass};
    int got = 0, any = 0;
    while (!s) {
        /* a long trajectory is read frame by frame: a stop request ends the reading */
        if (stop_requested) {
            s = gs_error(GS_ERR_INTERRUPTED, "interrupted while %s was read (before t = 0)",
                         sc->sim.init_file);
            break;
        }
        s = gs_traj_reader_next(reader, &frame, radius, mass, &got);
        if (s || !got)
            break;
        any = 1;
        gs_frame tmp = last;
        last = frame;
        frame = tmp;
    }
    gs_traj_reader_close(reader);
    if (!s && !any)
        s = gs_error(GS_ERR_PARSE, "%s: no frame to start from", sc->sim.init_file);
    if (!s) {
        last.snap.lx = sc->sim.lx;
        last.snap.ly = sc->sim.ly;
        s = gs_sim_create_from(&def, (uint64_t)sc->run.seed, &last.snap, &r->sim);
    }
    gs_frame_free(&frame);
    gs_frame_free(&last);
    return s;
}

/* series.csv's columns in order: the base columns, the by-species collisions (`pairs`, with
   the temperature measure), then the measure set's; at most `max`. */
static size_t series_columns(int pairs, const gs_measure_set *set, gs_csv_column *out, size_t max)
{
    size_t k = 0;
    for (size_t c = 0; c < BASE_COLUMNS && k < max; c++)
        out[k++] = (gs_csv_column){base_names[c], c == 1};
    for (size_t c = 0; pairs && c < PAIR_COLUMNS && k < max; c++)
        out[k++] = (gs_csv_column){pair_names[c], 1};
    for (size_t c = 0; set && c < gs_measure_set_column_count(set) && k < max; c++)
        out[k++] = (gs_csv_column){gs_measure_set_column_name(set, c), 0};
    return k;
}

gs_status gs_scene_series_columns(const gs_scene *scene, char *names, size_t size)
{
    gs_plan plan;
    gs_plan_make(scene, &plan);
    if (size)
        names[0] = 0;
    if (!plan.series)
        return GS_OK;
    gs_measure_set *set = NULL;
    gs_status s = GS_OK;
    if (plan.measures) {
        gs_sample_def sample = scene->sample;
        sample.measures = plan.measures;
        s = gs_measure_set_create(&sample, &scene->msw, &set);
    }
    gs_csv_column cols[64];
    size_t n = s ? 0
                 : series_columns((plan.measures & GS_MEASURE_TEMPERATURE) != 0, set, cols,
                                  sizeof cols / sizeof cols[0]);
    for (size_t c = 0, used = 0; !s && c < n; c++) {
        int w = snprintf(names + used, size - used, "%s%s", c ? "," : "", cols[c].name);
        if (w < 0 || (size_t)w >= size - used)
            s = gs_error(GS_ERR_INVALID,
                         "the %zu series.csv columns' names do not fit in %zu bytes", n, size);
        else
            used += (size_t)w;
    }
    gs_measure_set_free(set);
    return s;
}

static gs_status open_outputs(runner *r)
{
    const gs_scene *sc = r->scene;
    gs_status s = GS_OK;
    if (r->plan.overlays & GS_NEED_DOMAINS)
        s = gs_msw_workspace_create(&r->ov_msw);
    if (!s && (r->plan.overlays & GS_NEED_VORONOI))
        s = gs_voronoi_create(&r->ov_vor);
    if (s)
        return s;
    r->msw_col = r->rho_col = -1;
    r->pair_columns = (r->plan.measures & GS_MEASURE_TEMPERATURE) != 0;
    size_t k = series_columns(r->pair_columns, r->measures, r->columns,
                              sizeof r->columns / sizeof r->columns[0]);
    size_t base = k - (r->measures ? gs_measure_set_column_count(r->measures) : 0);
    for (size_t c = base; c < k; c++) {
        if (strcmp(r->columns[c].name, "msw") == 0)
            r->msw_col = (long)c;
        else if (strcmp(r->columns[c].name, "rho_mean") == 0)
            r->rho_col = (long)c;
    }
    r->n_columns = k;
    r->row = calloc(k, sizeof(double));
    if (!r->row)
        return gs_error(GS_ERR_NOMEM, "cannot allocate a series row");
    if (r->plan.series) {
        s = path_in(r, "series.csv");
        const char *p = r->path;
        if (!s)
            s = r->opt->resume
                    ? gs_csv_reopen_at(p, r->columns, k, r->marks.series_offset, &r->series)
                    : gs_csv_open(p, r->columns, k, &r->series);
    }
    if (!s && r->plan.trajectory)
        s = open_trajectory(r);
    if (!s && r->plan.gl && r->opt->resume && (sc->output.products & GS_PRODUCT_MOVIE))
        s = gs_visuals_keep_killed_movie(&sc->video, r->opt->out_dir, r->marks.movie_bytes,
                                         gs_sim_time(r->sim));
    if (!s && r->plan.gl)
        s = gs_visuals_create(&sc->render, &sc->video, &sc->output, sc->sim.lx, sc->sim.ly,
                              r->opt->out_dir, &r->visuals);
    if (!s && r->plan.gl && r->opt->resume)
        s = gs_visuals_resume(r->visuals, r->t);
    return s;
}

static double next_time(runner *r, double t)
{
    const gs_scene *sc = r->scene;
    double next = r->t_end;
    if (r->series)
        next = fmin(next, next_multiple(sc->run.sample_interval, t));
    if (r->traj)
        next = fmin(next, next_multiple(sc->run.trajectory_interval, t));
    if (r->measures && r->series)
        next = fmin(next, gs_measure_set_next_time(r->measures, t));
    if (r->visuals)
        next = fmin(next, gs_visuals_next_time(r->visuals, t));
    next = fmin(next, next_multiple(sc->run.checkpoint_interval, t));
    return next;
}

/* The overlays a frame shows are the fields of that very snapshot: taken from the measure set
   when it computed them at this time, computed here otherwise (a frame between samples, or a
   movie without the measure). */
static gs_status frame_overlays(runner *r, const gs_snapshot *snap, int evaluated, gs_overlays *ov)
{
    unsigned need = r->plan.overlays;
    gs_status s = GS_OK;
    if (need & GS_NEED_DOMAINS) {
        if (evaluated && r->msw_col >= 0 && isfinite(r->row[r->msw_col])) {
            ov->domains = gs_measure_set_msw_field(r->measures);
        } else {
            gs_msw_result res;
            s = gs_msw_compute(r->ov_msw, &r->scene->msw, snap, &res);
            ov->domains = s ? NULL : gs_msw_field(r->ov_msw);
        }
    }
    if (!s && (need & GS_NEED_VORONOI)) {
        if (evaluated && r->rho_col >= 0 && isfinite(r->row[r->rho_col])) {
            ov->voronoi = gs_measure_set_voronoi(r->measures);
        } else if (gs_snapshot_count(snap, GS_SPECIES_C) >= 3) {
            gs_voronoi_stats st;
            s = gs_voronoi_density(r->ov_vor, snap, &st, &ov->voronoi);
        }
    }
    return s;
}

/* Everything scheduled at the snapshot's time. */
static gs_status visit(runner *r, const gs_snapshot *snap, int first)
{
    const gs_scene *sc = r->scene;
    double t = snap->time;
    gs_status s = GS_OK;
    int sample = r->series && (due(sc->run.sample_interval, t) || first);
    int measuring = r->measures && t >= sc->run.measure_start - 1e-9;
    int measure_due =
        measuring && (sample || gs_measure_set_next_time(r->measures, t - 1e-12) <= t + 1e-12);
    int frame_due = r->visuals && gs_visuals_next_time(r->visuals, t - 1e-12) <= t + 1e-12;
    int evaluated = 0;
    if (measure_due || sample) {
        write_series_row(r, snap);
        size_t base = r->n_columns - (r->measures ? gs_measure_set_column_count(r->measures) : 0);
        if (measure_due) {
            s = gs_measure_set_evaluate(r->measures, snap, r->row + base);
            evaluated = 1;
        }
        if (!s)
            s = gs_csv_row(r->series, r->row);
    }
    if (!s && r->traj && (due(sc->run.trajectory_interval, t) || first))
        s = gs_traj_writer_frame(r->traj, snap);
    if (!s && frame_due) {
        gs_overlays ov = {0};
        s = frame_overlays(r, snap, evaluated, &ov);
        if (!s)
            s = gs_visuals_frame(r->visuals, snap, &ov);
    }
    return s;
}

static void progress(runner *r, double t, double t_end, double w0, uint64_t e0, int final)
{
    if (r->opt->quiet)
        return;
    double elapsed = gs_wall_seconds() - w0;
    gs_sim_stats st = gs_sim_stats_get(r->sim);
    double rate = elapsed > 0 ? (double)(st.events - e0) / elapsed : 0;
    double done = t_end > 0 ? t / t_end : 1;
    double eta = done > 0 && elapsed > 0 ? elapsed * (1 - done) / done : 0;
    fprintf(stderr, "\rgranseg: t = %.4g / %.4g s (%5.1f%%)  %.3g events/s  ETA %.0f s   %s", t,
            t_end, 100 * done, rate, eta, final ? "\n" : "");
}

/* Opens an observer: its plan, params.ini, measures and sinks. The simulation is created (or
   read from the checkpoint) by the first observer, `sim` non-NULL for the others. */
static gs_status claim_directory(runner *r);
static int is_product_file(const char *name);

static gs_status observer_start(runner *r, gs_sim *sim)
{
    gs_plan_make(r->scene, &r->plan);
    /* the lock is the first file: a directory in which it cannot be named is refused before
       anything is created */
    gs_status s = path_in(r, ".granseg.lock");
    if (!s)
        s = gs_fs_mkdir_p(r->opt->out_dir);
    /* one writer per run directory, for the whole run */
    if (!s)
        s = gs_dir_lock_take(r->opt->out_dir, &r->lock);
    if (!s)
        gs_fs_remove_stale(r->opt->out_dir, is_product_file);
    if (!s && !r->opt->resume)
        s = claim_directory(r);
    if (!s && !r->opt->resume)
        s = path_in(r, "params.ini");
    if (!s && !r->opt->resume)
        s = gs_scene_write_params(r->scene, r->path);
    if (!s)
        s = create_measures(r);
    if (!s && r->opt->resume)
        s = load_checkpoint(r, sim == NULL);
    else if (!s && !sim)
        s = start_sim(r);
    if (!s && sim)
        r->sim = sim;
    if (!s)
        gs_sim_set_stop_flag(r->sim, &stop_requested);
    if (!s)
        s = open_outputs(r);
    return s;
}

/* Closes an observer's sinks; after success (`run_status` GS_OK) writes its end-of-run
   products and, when `keep_final`, its state at the end as final.bin (what a longer run of it
   continues from). An interrupted movie keeps its frames (movie_1 on resume); one that failed
   otherwise is removed, so that nothing unfinished looks complete. */
static void remove_failed_start(runner *r);

static gs_status observer_finish(runner *r, gs_status run_status, int keep_final)
{
    const gs_scene *scene = r->scene;
    int ok = run_status == GS_OK;
    gs_status close_s = GS_OK;
    if (ok && keep_final)
        close_s = save_checkpoint(r, "final.bin", 0);
    if (r->series) {
        gs_status c = gs_csv_close(r->series);
        close_s = close_s ? close_s : c;
        r->series = NULL;
    }
    if (r->traj) {
        gs_status c = gs_traj_writer_close(r->traj);
        close_s = close_s ? close_s : c;
        r->traj = NULL;
    }
    if (r->visuals) {
        if (run_status == GS_ERR_INTERRUPTED)
            gs_visuals_abort(r->visuals);
        else if (!ok || close_s)
            gs_visuals_discard(r->visuals);
        else
            close_s = gs_visuals_finish(r->visuals);
        gs_visuals_free(r->visuals);
        r->visuals = NULL;
    }
    if (ok && !close_s && r->measures && (r->plan.measures & GS_MEASURE_VORONOI)) {
        close_s = path_in(r, "voronoi_hist.csv");
        if (!close_s)
            close_s = gs_scene_write_histogram(r->measures, r->path);
    }
    if (ok && !close_s && r->plan.plot) {
        close_s = path_in(r, "series.csv");
        if (!close_s)
            close_s = gs_plot_series_file(r->path, r->opt->out_dir, scene->name);
    }
    if (ok && !close_s) {
        /* a finished run needs no checkpoint: its products are complete */
        close_s = path_in(r, "checkpoint.bin");
        if (!close_s)
            remove(r->path);
    }
    /* the run store's marker, last: an observer that finishes while the others go on is
       complete even if the shared run is interrupted later; it is the manifest of what the
       directory holds, against which the store checks every file before it uses one */
    if (ok && !close_s && keep_final)
        close_s = gs_manifest_write(r->opt->out_dir, ".done");
    if (r->start_failed)
        remove_failed_start(r);
    gs_measure_set_free(r->measures);
    gs_msw_workspace_free(r->ov_msw);
    gs_voronoi_free(r->ov_vor);
    free(r->row);
    r->measures = NULL;
    r->ov_msw = NULL;
    r->ov_vor = NULL;
    r->row = NULL;
    r->active = 0;
    r->closed = 1;
    gs_dir_lock_release(r->lock);
    r->lock = NULL;
    return close_s;
}

gs_status gs_scene_run_shared(const gs_scene *const *scenes, const gs_run_options *opts, size_t n,
                              int keep_final)
{
    if (n == 0)
        return GS_OK;
    runner *obs = calloc(n, sizeof *obs);
    if (!obs)
        return gs_error(GS_ERR_NOMEM, "cannot allocate %zu observers", n);
    gs_status s = GS_OK;
    for (size_t i = 1; !s && i < n; i++)
        if (opts[i].resume != opts[0].resume)
            s = gs_error(GS_ERR_INVALID, "a shared run resumes every observer or none");
    /* stop_requested is not cleared: a signal during start-up must still stop the run */
    gs_sim *sim = NULL;
    size_t started = 0;
    for (size_t i = 0; !s && i < n; i++) {
        obs[i] = (runner){.scene = scenes[i],
                          .opt = &opts[i],
                          .t_end = scenes[i]->run.duration,
                          .keep_final = keep_final};
        s = observer_start(&obs[i], sim);
        started = i + 1;
        /* the first observer's simulation is the shared one, freed below even if its own
           start failed after creating it */
        if (obs[i].sim)
            sim = obs[i].sim;
        if (!s)
            obs[i].active = 1;
    }
    for (size_t i = 1; !s && i < n; i++)
        if (opts[0].resume && obs[i].marks.time > gs_sim_time(sim) + 1e-9 * fmax(1, obs[i].t))
            s = gs_error(GS_ERR_INVALID,
                         "%s/checkpoint.bin is at t = %.9g s, after the shared run's %.9g s",
                         opts[i].out_dir, obs[i].marks.time, gs_sim_time(sim));
    double t_end = 0;
    for (size_t i = 0; i < n; i++)
        t_end = fmax(t_end, obs[i].t_end);
    double t = s ? 0 : gs_sim_time(sim);
    double w0 = gs_wall_seconds(), last_progress = w0;
    uint64_t e0 = s ? 0 : gs_sim_stats_get(sim).events;
    if (!s && !opts[0].resume) {
        gs_snapshot snap;
        s = gs_sim_snapshot(sim, &snap);
        for (size_t i = 0; !s && i < n; i++)
            s = visit(&obs[i], &snap, 1);
    }
    for (size_t i = 0; !s && i < n; i++)
        obs[i].next = next_time(&obs[i], obs[i].t);
    /* from here on a failure leaves what the run wrote (its checkpoints resume it) */
    int running = !s;
    size_t active = s ? 0 : n;
    for (size_t i = 0; !s && i < n; i++)
        if (!(obs[i].t < scenes[i]->run.duration)) {
            s = observer_finish(&obs[i], GS_OK, keep_final);
            active--;
        }
    while (!s && active > 0) {
        if (stop_requested) {
            for (size_t i = 0; !s && i < n; i++)
                if (obs[i].active)
                    s = save_checkpoint(&obs[i], "checkpoint.bin", 1);
            if (!s)
                s = gs_error(GS_ERR_INTERRUPTED,
                             "interrupted at t = %.6g s; continue with: granseg run --resume %s", t,
                             opts[0].out_dir);
            break;
        }
        double next = INFINITY;
        for (size_t i = 0; i < n; i++)
            if (obs[i].active)
                next = fmin(next, obs[i].next);
        s = gs_sim_advance(sim, next);
        if (s == GS_ERR_INTERRUPTED) {
            /* stopped between two events: the loop's head saves this very state, each
               observer's marks at its last stop */
            s = GS_OK;
            continue;
        }
        gs_snapshot snap;
        if (!s)
            s = gs_sim_snapshot(sim, &snap);
        int checkpoint = 0;
        for (size_t i = 0; !s && i < n; i++) {
            runner *r = &obs[i];
            if (!r->active || r->next != next)
                continue;
            s = visit(r, &snap, 0);
            r->t = next;
            if (!s && due(scenes[i]->run.checkpoint_interval, r->t) && r->t < r->t_end)
                checkpoint = 1;
            if (!s && !(r->t < r->t_end)) {
                s = observer_finish(r, GS_OK, keep_final);
                active--;
            } else if (!s) {
                r->next = next_time(r, r->t);
            }
        }
        t = next;
        /* every observer's checkpoint at the same simulated time, so that they resume together */
        for (size_t i = 0; !s && checkpoint && i < n; i++)
            if (obs[i].active)
                s = save_checkpoint(&obs[i], "checkpoint.bin", 0);
        if (gs_wall_seconds() - last_progress > 1.0) {
            last_progress = gs_wall_seconds();
            progress(&obs[0], t, t_end, w0, e0, 0);
        }
    }
    if (!s)
        progress(&obs[0], t, t_end, w0, e0, 1);
    if (s == GS_ERR_INTERRUPTED && !running) {
        char why[1024];
        snprintf(why, sizeof why, "%s", gs_last_error());
        gs_error(s, "%s; nothing of the run was kept: run the same command again", why);
    }
    gs_status close_s = GS_OK;
    for (size_t i = 0; i < started; i++) {
        if (obs[i].closed)
            continue;
        obs[i].start_failed = !running;
        gs_status c = observer_finish(&obs[i], s ? s : GS_ERR_INVALID, 0);
        close_s = close_s ? close_s : c;
    }
    gs_sim_free(sim);
    free(obs);
    return s ? s : close_s;
}

/* Whether `s` is `min` or more decimal digits and nothing else. */
static int all_digits(const char *s, size_t min)
{
    size_t n = strspn(s, "0123456789");
    return n >= min && s[n] == '\0';
}

/* "movie.EXT", "movie.EXT.part" (a movie being written) or "movie_N.EXT" (the part of an
   interrupted movie kept on resume), EXT a codec's extension (gs_video_extension). */
static int is_movie(const char *name)
{
    static const char *const ext[] = {"mp4", "webm", "mkv"};
    for (size_t k = 0; k < sizeof ext / sizeof ext[0]; k++) {
        char whole[16], part[24];
        snprintf(whole, sizeof whole, "movie.%s", ext[k]);
        snprintf(part, sizeof part, "movie.%s.part", ext[k]);
        if (strcmp(name, whole) == 0 || strcmp(name, part) == 0)
            return 1;
        size_t len = strlen(name), el = strlen(ext[k]);
        if (strncmp(name, "movie_", 6) == 0 && len > 6 + el + 1 &&
            strcmp(name + len - el, ext[k]) == 0 && name[len - el - 1] == '.') {
            char digits[32];
            snprintf(digits, sizeof digits, "%.*s", (int)(len - el - 1 - 6), name + 6);
            if (all_digits(digits, 1))
                return 1;
        }
    }
    return 0;
}

/* "plot_COLUMN.png", ".pdf", ".svg" or ".csv": the plots of a series' columns
   (gs_plot_series_file), whose names are lower-case words. */
static int is_plot(const char *name)
{
    if (strncmp(name, "plot_", 5) != 0)
        return 0;
    const char *dot = strrchr(name, '.');
    if (!dot || dot == name + 5 ||
        (strcmp(dot, ".png") != 0 && strcmp(dot, ".pdf") != 0 && strcmp(dot, ".svg") != 0 &&
         strcmp(dot, ".csv") != 0))
        return 0;
    for (const char *c = name + 5; c < dot; c++)
        if (!((*c >= 'a' && *c <= 'z') || (*c >= '0' && *c <= '9') || *c == '_'))
            return 0;
    return 1;
}

/* `name` of the form PREFIX DIGITS SUFFIX, or a temporary of one (NAME.tmp.<pid>). */
static int is_numbered(const char *name, const char *prefix, const char *suffix, size_t min)
{
    char base[256];
    if (gs_fs_is_temporary(name, base, sizeof base))
        name = base;
    size_t len = strlen(name), pl = strlen(prefix), sl = strlen(suffix);
    if (len < pl + sl || strncmp(name, prefix, pl) != 0 || strcmp(name + len - sl, suffix) != 0)
        return 0;
    char digits[64];
    snprintf(digits, sizeof digits, "%.*s", (int)(len - pl - sl), name + pl);
    return all_digits(digits, min);
}

/* A file a run, analyze or render writes at the top of its directory. */
static int is_product_file(const char *name)
{
    static const char *const names[] = {
        "params.ini", "series.csv", "series.csv.part",  "traj.xyz",   "checkpoint.bin", "final.bin",
        ".done",      "figure.png", "voronoi_hist.csv", "index.html", "provenance.ini",
    };
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (strcmp(name, names[i]) == 0)
            return 1;
    if (is_movie(name) || is_plot(name))
        return 1;
    char base[256];
    return gs_fs_is_temporary(name, base, sizeof base) && is_product_file(base);
}

int gs_scene_is_product(const char *name)
{
    return is_product_file(name) || strcmp(name, "frames") == 0 ||
           strcmp(name, "figure_panels") == 0;
}

/* What a directory holds: the products of a run, named for a refusal, and the files of
   someone else's, named in a notice. */
typedef struct dir_survey {
    const char *dir;
    int force;        /* remove the products */
    struct stat keep; /* the input (keep_set): neither a product nor another's file */
    int keep_set;
    char products[512], others[512];
    size_t used_products, used_others, n_products, n_others;
} dir_survey;

static void note_name(char *list, size_t size, size_t *used, size_t *count, const char *name)
{
    (*count)++;
    if (*used < size)
        *used += (size_t)snprintf(list + *used, size - *used, "%s%s", *count > 1 ? ", " : "", name);
}

static int is_keep(const dir_survey *v, const struct stat *st)
{
    return v->keep_set && st->st_dev == v->keep.st_dev && st->st_ino == v->keep.st_ino;
}

/* frames/ or figure_panels/: their numbered images are products (removed with `force`, and
   the folder with them when nothing else is left in it), anything else another's file. */
static gs_status survey_folder(dir_survey *v, const char *folder, const char *prefix,
                               const char *suffix, size_t digits)
{
    char path[PATH_MAX], item[PATH_MAX];
    gs_status s = gs_path_join(path, sizeof path, v->dir, folder);
    DIR *d = s ? NULL : opendir(path);
    if (!d)
        return s ? s : gs_error(GS_ERR_IO, "cannot read %s: %s", path, strerror(errno));
    int products = 0;
    for (struct dirent *e; !s && (e = readdir(d));) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        s = gs_path_join(item, sizeof item, path, e->d_name);
        struct stat st;
        int file = !s && lstat(item, &st) == 0 && !S_ISDIR(st.st_mode);
        if (!s && file && is_numbered(e->d_name, prefix, suffix, digits) && !is_keep(v, &st)) {
            products = 1;
            if (v->force && unlink(item) != 0)
                s = gs_error(GS_ERR_IO, "cannot remove %s: %s", item, strerror(errno));
        } else if (!s) {
            char shown[600];
            snprintf(shown, sizeof shown, "%s/%s", folder, e->d_name);
            note_name(v->others, sizeof v->others, &v->used_others, &v->n_others, shown);
        }
    }
    closedir(d);
    if (!s && products)
        note_name(v->products, sizeof v->products, &v->used_products, &v->n_products, folder);
    if (!s && v->force)
        rmdir(path); /* only when empty: another's files stay, and their folder */
    return s;
}

/* Surveys `v->dir` (and removes its products with v->force). */
static gs_status survey(dir_survey *v)
{
    DIR *d = opendir(v->dir);
    if (!d)
        return gs_error(GS_ERR_IO, "cannot read %s: %s", v->dir, strerror(errno));
    gs_status s = GS_OK;
    char path[PATH_MAX];
    for (struct dirent *e; !s && (e = readdir(d));) {
        const char *name = e->d_name;
        if (strcmp(name, ".") == 0 || strcmp(name, "..") == 0 || strcmp(name, ".granseg.lock") == 0)
            continue;
        s = gs_path_join(path, sizeof path, v->dir, name);
        struct stat st;
        if (s || lstat(path, &st) != 0 || is_keep(v, &st))
            continue;
        int folder = S_ISDIR(st.st_mode);
        if (folder && strcmp(name, "frames") == 0)
            s = survey_folder(v, name, "frame_", ".png", 6);
        else if (folder && strcmp(name, "figure_panels") == 0)
            s = survey_folder(v, name, "panel_", ".png", 3);
        else if (!folder && is_product_file(name)) {
            note_name(v->products, sizeof v->products, &v->used_products, &v->n_products, name);
            if (v->force && unlink(path) != 0)
                s = gs_error(GS_ERR_IO, "cannot remove %s: %s", path, strerror(errno));
        } else
            note_name(v->others, sizeof v->others, &v->used_others, &v->n_others, name);
    }
    closedir(d);
    return s;
}

gs_status gs_scene_claim_directory(const gs_claim *c)
{
    dir_survey v = {.dir = c->dir, .force = c->force};
    v.keep_set = c->keep && c->keep[0] && stat(c->keep, &v.keep) == 0;
    gs_status s = survey(&v);
    if (s)
        return s;
    if (v.n_others && !c->silent)
        fprintf(stderr,
                "granseg: %s also holds files that granseg did not write, left as they are: "
                "%s\n",
                c->dir, v.others);
    if (!v.n_products || c->force)
        return GS_OK;
    if (!c->run)
        return gs_error(GS_ERR_INVALID,
                        "%s holds the products of another run (%s): choose another --out, or add "
                        "--force, which removes them first",
                        c->dir, v.products);
    char checkpoint[PATH_MAX];
    s = gs_path_join(checkpoint, sizeof checkpoint, c->dir, "checkpoint.bin");
    if (s)
        return s;
    int resumable = access(checkpoint, F_OK) == 0;
    return gs_error(GS_ERR_INVALID,
                    "%s holds the products of another run (%s): %s, or start again with --force, "
                    "which removes them first",
                    c->dir, v.products,
                    resumable ? "continue it with granseg run --resume DIR"
                              : "it has no checkpoint.bin, so granseg run --resume DIR cannot "
                                "continue it; choose another --out");
}

/* The input a fresh run reads from its own directory, which --force and the removal of a
   failed start leave alone: a trajectory to start from. */
static const char *run_input(const runner *r)
{
    return r->scene->sim.init_method == GS_INIT_FILE ? r->scene->sim.init_file : NULL;
}

/* A fresh run into a directory of another run's products would leave a mixture of both. */
static gs_status claim_directory(runner *r)
{
    gs_claim c = {.dir = r->opt->out_dir, .force = r->opt->force, .keep = run_input(r), .run = 1};
    gs_status s = gs_scene_claim_directory(&c);
    if (!s)
        r->claimed = 1;
    return s;
}

/* A start that failed (or was interrupted before t = 0) leaves nothing behind: its params.ini
   and first rows would make the corrected run refuse the directory as another run's. */
static void remove_failed_start(runner *r)
{
    if (!r->claimed)
        return;
    gs_claim c = {.dir = r->opt->out_dir, .force = 1, .keep = run_input(r), .silent = 1};
    char why[1024];
    snprintf(why, sizeof why, "%s", gs_last_error());
    gs_scene_claim_directory(&c);
    gs_error(GS_ERR_INVALID, "%s", why); /* the start's reason stays the message */
}

gs_status gs_scene_run(const gs_scene *scene, const gs_run_options *opt)
{
    const gs_scene *one[1] = {scene};
    return gs_scene_run_shared(one, opt, 1, 0);
}

gs_status gs_scene_checkpoint_stop_time(const gs_scene *scene, const char *path, double *time)
{
    gs_checkpoint ck;
    gs_status s = gs_checkpoint_read(path, gs_scene_checkpoint_max_bytes(scene), &ck);
    run_marks m;
    if (!s)
        s = read_marks(&ck, path, &m);
    if (!s && (!isfinite(m.time) || m.time < 0))
        s = gs_error(GS_ERR_PARSE, "%s: the 'marks' section's time is not a time", path);
    if (!s)
        *time = m.time;
    gs_checkpoint_free(&ck);
    return s;
}

gs_status gs_scene_checkpoint_time(const gs_scene *scene, const char *path, double *time)
{
    gs_checkpoint ck;
    gs_status s = gs_checkpoint_read(path, gs_scene_checkpoint_max_bytes(scene), &ck);
    FILE *in = NULL;
    if (!s)
        s = section_stream(&ck, "sim", path, &in);
    gs_sim *sim = NULL;
    if (!s) {
        s = gs_sim_load(&scene->sim, in, &sim);
        s = close_section(in, s, path, "sim");
    }
    if (!s)
        *time = gs_sim_time(sim);
    gs_sim_free(sim);
    gs_checkpoint_free(&ck);
    return s;
}
