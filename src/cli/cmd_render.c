#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"
#include "granseg/fs_util.h"
#include "granseg/msw.h"
#include "granseg/preset.h"
#include "granseg/render.h"
#include "granseg/sim.h"
#include "granseg/trajectory.h"
#include "granseg/voronoi.h"

static volatile sig_atomic_t render_stop;

static void on_signal(int sig)
{
    (void)sig;
    render_stop = 1;
}

static const gs_cli_option render_options[] = {
    {"--preset", NULL, "FILE.ini",
     "the preset whose [render], [video], [output], [msw] keys and species apply\n"
     "(default: the built-in defaults)"},
    {"--force", NULL, NULL,
     "a DIR that holds another run's products (movie.mp4, frames, ...) is refused,\n"
     "naming them; --force removes them first (the trajectory read stays)"},
};

const gs_cli_command gs_cli_render_command = {
    .name = "render",
    GS_CLI_TRAJECTORY_LINE,
    .description =
        "Renders every frame of a saved trajectory with the [render] layers into the\n"
        "[output] products (a movie when the preset names no image product): DIR/movie.mp4\n"
        "(.webm, .mkv by codec), DIR/frames/frame_000000.png, DIR/figure.png. Radii and\n"
        "masses come from the preset's species; the Voronoi and domain overlays are\n"
        "computed as the run command computes them ([msw] keys).",
    GS_CLI_OPTIONS(render_options),
    .out_help = "where the images go (default output/render)",
    .quiet_help = GS_CLI_QUIET_NO_CLOSING,
    .exit_codes = GS_CLI_EXIT_OK GS_CLI_EXIT_FAILED GS_CLI_EXIT_USAGE
    " (a malformed trajectory included)" GS_CLI_EXIT_INTERRUPTED " (the movie so far is finalised)",
};

static gs_status render_all(const char *traj, const gs_scene *g, const char *out_dir, int quiet)
{
    gs_traj_reader *reader = NULL;
    gs_status s = gs_traj_reader_open(traj, &reader);
    if (s)
        return s;
    double radius[2], mass[2];
    for (int i = 0; i < 2; i++) {
        radius[i] = g->sim.species[i].radius;
        mass[i] = g->sim.species[i].mass;
    }
    gs_frame frame = {0};
    int got = 0;
    s = gs_traj_reader_next(reader, &frame, radius, mass, &got);
    if (!s && !got)
        s = gs_error(GS_ERR_PARSE, "%s has no frames", traj);
    gs_visuals *vis = NULL;
    if (!s)
        s = gs_visuals_create(&g->render, &g->video, &g->output, frame.snap.lx, frame.snap.ly,
                              out_dir, &vis);
    gs_msw_workspace *msw = NULL;
    gs_voronoi *vor = NULL;
    unsigned needs = vis ? gs_visuals_needs(vis) : 0;
    if (!s && (needs & GS_NEED_DOMAINS))
        s = gs_msw_workspace_create(&msw);
    if (!s && (needs & GS_NEED_VORONOI))
        s = gs_voronoi_create(&vor);
    size_t frames = 0;
    while (!s && got && !render_stop) {
        gs_overlays ov = {NULL, NULL};
        gs_msw_result mr;
        if (msw && !(s = gs_msw_compute(msw, &g->msw, &frame.snap, &mr)))
            ov.domains = gs_msw_field(msw);
        gs_voronoi_stats vs;
        if (!s && vor && gs_voronoi_density(vor, &frame.snap, &vs, &ov.voronoi) != GS_OK)
            ov.voronoi = NULL; /* fewer than 3 c's: nothing to draw */
        if (!s)
            s = gs_visuals_frame(vis, &frame.snap, &ov);
        frames++;
        if (!s)
            s = gs_traj_reader_next(reader, &frame, radius, mass, &got);
    }
    if (vis) {
        if (s) {
            gs_visuals_discard(vis);
        } else if (render_stop) {
            gs_visuals_abort(vis);
            if (!s)
                s = gs_error(GS_ERR_INTERRUPTED,
                             "interrupted after %zu frames; the movie was "
                             "finalised",
                             frames);
        } else {
            s = gs_visuals_finish(vis);
        }
    }
    if (!s && !quiet)
        fprintf(stderr, "granseg render: %zu frames from %s into %s\n", frames, traj, out_dir);
    gs_visuals_free(vis);
    gs_msw_workspace_free(msw);
    gs_voronoi_free(vor);
    gs_frame_free(&frame);
    gs_traj_reader_close(reader);
    return s;
}

int gs_cli_render(int argc, char **argv)
{
    static gs_cli_trajectory line;
    int code = gs_cli_trajectory_parse(&gs_cli_render_command, argc, argv, &line);
    if (code)
        return code < 0 ? GS_EXIT_OK : code;
    const char *out_dir = line.out ? line.out : "output/render";
    /* A preset written for `run` may name no image product; render is asked for images. */
    if (!(line.scene.output.products & GS_PRODUCTS_IMAGE))
        line.scene.output.products |= GS_PRODUCT_MOVIE;
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    gs_dir_lock *lock = NULL;
    gs_status s = gs_fs_mkdir_p(out_dir);
    if (!s)
        s = gs_dir_lock_take(out_dir, &lock);
    /* another run's movie is not replaced unasked, as `run` does not */
    gs_claim claim = {.dir = out_dir, .force = line.force, .keep = line.traj};
    int claimed = 0;
    if (!s)
        claimed = (s = gs_scene_claim_directory(&claim)) == GS_OK;
    if (!s)
        s = render_all(line.traj, &line.scene, out_dir, line.quiet);
    gs_dir_lock_release(lock);
    if (s) {
        fprintf(stderr, "granseg render: %s\n", gs_last_error());
        /* as analyze: a directory in use or refused fails as `run`'s does, and a trajectory
           or a setting that is refused is bad input */
        if (s == GS_ERR_INTERRUPTED)
            return GS_EXIT_INTERRUPTED;
        if (!claimed)
            return GS_EXIT_FAILED;
        return s == GS_ERR_INVALID || s == GS_ERR_PARSE ? GS_EXIT_USAGE : GS_EXIT_FAILED;
    }
    return GS_EXIT_OK;
}
