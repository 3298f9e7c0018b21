/* granseg analyze: the measure set of `run`, evaluated on the frames of a saved trajectory. */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/commands.h"
#include "granseg/atomic_file.h"
#include "granseg/csv.h"
#include "granseg/fs_util.h"
#include "granseg/measures.h"
#include "granseg/msw.h"
#include "granseg/params.h"
#include "granseg/path.h"
#include "granseg/preset.h"
#include "granseg/scene.h"
#include "granseg/sim.h"
#include "granseg/trajectory.h"

static const gs_cli_option analyze_options[] = {
    {"--preset", NULL, "FILE.ini",
     "the preset whose [sample] measures, [msw] keys and species radii and masses apply\n"
     "(default: the built-in defaults)"},
    {"--force", NULL, NULL,
     "a DIR that holds another run's products (series.csv, params.ini, ...) is refused,\n"
     "naming them; --force removes them first (the trajectory read stays)"},
};

const gs_cli_command gs_cli_analyze_command = {
    .name = "analyze",
    GS_CLI_TRAJECTORY_LINE,
    .description =
        "Computes the measures named by [sample] measures (msw, available_area, voronoi,\n"
        "temperature, walls; msw and available_area when the preset names none) on the frames of "
        "a\n"
        "saved trajectory, at the [sample] intervals, and writes DIR/series.csv (t and one\n"
        "column per value) and, with voronoi, DIR/voronoi_hist.csv. Radii and masses come\n"
        "from the preset's species [c], [p] where the file does not give them.",
    GS_CLI_OPTIONS(analyze_options),
    .out_help = "where series.csv goes (default: the trajectory's directory)",
    .quiet_help = GS_CLI_QUIET_NO_CLOSING,
    .exit_codes =
        GS_CLI_EXIT_OK GS_CLI_EXIT_FAILED GS_CLI_EXIT_USAGE " (a malformed trajectory included)",
};

/* The rho histogram into `path`, whole or not at all. */
static gs_status analyze(const char *traj, const gs_scene *g, const char *dir, size_t *frames)
{
    gs_measure_set *set = NULL;
    gs_traj_reader *reader = NULL;
    gs_csv *csv = NULL;
    gs_csv_column *cols = NULL;
    double *row = NULL;
    gs_frame frame = {0};
    char path[PATH_MAX];
    gs_status s = gs_measure_set_create(&g->sample, &g->msw, &set);
    if (!s)
        s = gs_fs_mkdir_p(dir);
    if (!s)
        s = gs_traj_reader_open(traj, &reader);
    size_t nc = set ? gs_measure_set_column_count(set) : 0;
    if (!s) {
        cols = calloc(nc + 1, sizeof *cols);
        row = calloc(nc + 1, sizeof *row);
        if (!cols || !row)
            s = gs_error(GS_ERR_NOMEM, "analyze: cannot allocate a row");
    }
    if (!s) {
        cols[0].name = "t";
        for (size_t k = 0; k < nc; k++)
            cols[k + 1].name = gs_measure_set_column_name(set, k);
        /* written as series.csv.part, renamed once every frame is in */
        if (gs_path_join(path, sizeof path, dir, "series.csv.part"))
            s = gs_error(GS_ERR_INVALID, "analyze: output path too long: %.200s...", dir);
        else
            s = gs_csv_open(path, cols, nc + 1, &csv);
    }
    double radius[2] = {g->sim.species[0].radius, g->sim.species[1].radius};
    double mass[2] = {g->sim.species[0].mass, g->sim.species[1].mass};
    *frames = 0;
    for (int got = 1; !s;) {
        s = gs_traj_reader_next(reader, &frame, radius, mass, &got);
        if (s || !got)
            break;
        row[0] = frame.snap.time;
        s = gs_measure_set_evaluate(set, &frame.snap, row + 1);
        int any = 0;
        for (size_t k = 0; k < nc && !s; k++)
            any |= !isnan(row[k + 1]);
        /* Frames at which nothing was due add no row. */
        if (!s && (any || nc == 0))
            s = gs_csv_row(csv, row);
        (*frames)++;
    }
    gs_status sc = gs_csv_close(csv);
    if (!s)
        s = sc;
    if (!s && *frames == 0)
        s = gs_error(GS_ERR_PARSE, "%s holds no frame", traj);
    if (csv) {
        char final[PATH_MAX];
        if (!s)
            s = gs_path_join(final, sizeof final, dir, "series.csv");
        if (s)
            unlink(path);
        else if (rename(path, final) != 0)
            s = gs_error(GS_ERR_IO, "cannot rename %s to %s: %s", path, final, strerror(errno));
    }
    if (!s && (g->sample.measures & GS_MEASURE_VORONOI)) {
        s = gs_path_join(path, sizeof path, dir, "voronoi_hist.csv");
        if (!s)
            s = gs_scene_write_histogram(set, path);
    }
    gs_traj_reader_close(reader);
    gs_frame_free(&frame);
    gs_measure_set_free(set);
    free(cols);
    free(row);
    return s;
}

int gs_cli_analyze(int argc, char **argv)
{
    static gs_cli_trajectory line;
    int code = gs_cli_trajectory_parse(&gs_cli_analyze_command, argc, argv, &line);
    if (code)
        return code < 0 ? GS_EXIT_OK : code;
    const char *traj = line.traj, *out = line.out;
    /* a preset that names no measure (one written for images, say) gets the paper's two */
    if (!line.scene.sample.measures)
        line.scene.sample.measures = GS_MEASURE_MSW | GS_MEASURE_AVAILABLE_AREA;
    char dir[PATH_MAX];
    gs_status s = GS_OK;
    if (!out) {
        const char *slash = strrchr(traj, '/');
        s = gs_path_format(dir, sizeof dir, "%.*s", slash ? (int)(slash - traj) : 1,
                           slash ? traj : ".");
        out = dir;
    }
    size_t frames = 0;
    gs_dir_lock *lock = NULL;
    if (!s)
        s = gs_fs_mkdir_p(out);
    if (!s)
        s = gs_dir_lock_take(out, &lock);
    /* another run's series.csv is not replaced unasked, as `run` does not */
    gs_claim claim = {.dir = out, .force = line.force, .keep = traj};
    int claimed = 0;
    if (!s)
        claimed = (s = gs_scene_claim_directory(&claim)) == GS_OK;
    if (!s)
        s = analyze(traj, &line.scene, out, &frames);
    gs_dir_lock_release(lock);
    if (s) {
        fprintf(stderr, "granseg analyze: %s: %s\n", gs_status_name(s), gs_last_error());
        /* a directory in use or refused fails as `run`'s does; a bad input is a usage error */
        if (!claimed)
            return GS_EXIT_FAILED;
        return s == GS_ERR_INVALID || s == GS_ERR_PARSE ? GS_EXIT_USAGE : GS_EXIT_FAILED;
    }
    if (!line.quiet)
        fprintf(stderr, "granseg analyze: %zu frames of %s into %s/series.csv\n", frames, traj,
                out);
    return GS_EXIT_OK;
}
