/* Rendering throughput for 11,200 disks at 1920x960 (the full tray at the paper's N):
 * drawing, the PNG sequence, and the video pipeline against the encoder alone.
 * `bench_render presets` also sweeps x264 presets (encoder alone) for the README table;
 * `bench_render video [X264_PRESET]` runs only the video pair, at veryfast or the preset given;
 * `--quads` anywhere draws the disks with render.disk_primitive = quads. */
#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "granseg/clock.h"
#include "granseg/render.h"
#include "granseg/video.h"

#define LX 0.18
#define LY 0.09
#define N_C 1600
#define N_P 9600

/* CPU ms per frame of the last bench_draw, bench_visuals or bench_encoder call. */
static double last_cpu_ms;

/* c's in a band (a stripe, as after segregation), p's everywhere else, jittered per frame. */
static void scene(gs_frame *f, int k)
{
    unsigned s = 12345u + (unsigned)k * 7919u;
    for (size_t i = 0; i < N_C + N_P; i++) {
        s = s * 1103515245u + 12345u;
        double jx = ((s >> 8) & 1023) / 1023.0 - 0.5;
        s = s * 1103515245u + 12345u;
        double jy = ((s >> 8) & 1023) / 1023.0 - 0.5;
        double x, y, r;
        uint8_t sp;
        if (i < N_C) {
            x = 0.07 + 0.0016 * (double)(i % 25) + 2e-4 * jx;
            y = 0.0008 + 0.0014 * (double)(i / 25) + 2e-4 * jy;
            r = 7.5e-4;
            sp = GS_SPECIES_C;
        } else {
            size_t j = i - N_C;
            x = 0.0006 + 0.00162 * (double)(j % 120) + 2e-4 * jx;
            y = 0.0006 + 0.00112 * (double)(j / 120) + 2e-4 * jy;
            if (x > 0.069 && x < 0.111)
                x += 0.042;
            r = 5.4e-4;
            sp = GS_SPECIES_P;
        }
        f->x[i] = fmin(fmax(x, 0), LX);
        f->y[i] = fmin(fmax(y, 0), LY);
        f->vx[i] = 0.05 * jx;
        f->vy[i] = 0.05 * jy;
        f->radius[i] = r;
        f->mass[i] = 1;
        f->species[i] = sp;
    }
    f->snap.time = 0.04 * k;
}

static int check(gs_status s)
{
    if (s) {
        fprintf(stderr, "bench_render: %s\n", gs_last_error());
        exit(1);
    }
    return 0;
}

/* Where a frame's time goes, per frame, for the last bench_draw. */
static gs_render_timing last_timing;
static int last_points;

static double bench_draw(const gs_render_def *r, gs_frame *f, int n)
{
    gs_renderer *ren = NULL;
    check(gs_renderer_create(r, LX, LY, &ren));
    gs_image img = {0};
    scene(f, 0);
    check(gs_renderer_draw(ren, &f->snap, NULL, &img)); /* warm-up: shader JIT */
    double t0 = gs_wall_seconds(), c0 = gs_cpu_seconds();
    for (int k = 0; k < n; k++) {
        scene(f, k);
        check(gs_renderer_draw(ren, &f->snap, NULL, &img));
    }
    double fps = n / (gs_wall_seconds() - t0);
    last_cpu_ms = 1e3 * (gs_cpu_seconds() - c0) / n;
    gs_renderer_timing(ren, &last_timing);
    last_points = gs_renderer_disks_as_points(ren);
    gs_image_free(&img);
    gs_renderer_free(ren);
    return fps;
}

static double bench_scene_only(gs_frame *f, int n)
{
    double t0 = gs_wall_seconds();
    for (int k = 0; k < n; k++)
        scene(f, k);
    return (gs_wall_seconds() - t0) / n;
}

static double bench_visuals(const gs_render_def *r, const gs_video_def *v, unsigned products,
                            int compression, gs_frame *f, int n, const char *dir)
{
    gs_output_def o = gs_output_def_default();
    o.products = products;
    o.png_compression = compression;
    gs_render_def rr = *r;
    rr.frame_interval = 0.04;
    gs_visuals *vis = NULL;
    check(gs_visuals_create(&rr, v, &o, LX, LY, dir, &vis));
    double t0 = gs_wall_seconds(), c0 = gs_cpu_seconds();
    for (int k = 0; k < n; k++) {
        scene(f, k);
        check(gs_visuals_frame(vis, &f->snap, NULL));
    }
    check(gs_visuals_finish(vis));
    double fps = n / (gs_wall_seconds() - t0);
    last_cpu_ms = 1e3 * (gs_cpu_seconds() - c0) / n;
    gs_visuals_free(vis);
    return fps;
}

static double bench_encoder(const gs_video_def *v, gs_image *frames, int n, const char *path,
                            long *bytes)
{
    gs_video_encoder *enc = NULL;
    double t0 = gs_wall_seconds(), c0 = gs_cpu_seconds();
    check(gs_video_encoder_open(path, v, frames[0].width, frames[0].height, &enc));
    for (int k = 0; k < n; k++)
        check(gs_video_encoder_write(enc, &frames[k]));
    check(gs_video_encoder_close(enc));
    double fps = n / (gs_wall_seconds() - t0);
    last_cpu_ms = 1e3 * (gs_cpu_seconds() - c0) / n;
    struct stat st;
    *bytes = stat(path, &st) == 0 ? (long)st.st_size : -1;
    return fps;
}

int main(int argc, char **argv)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    /* `--quads`: the disks as quads, to set the two disk paths side by side */
    int quads = 0;
    for (int a = 1; a < argc; a++)
        if (strcmp(argv[a], "--quads") == 0) {
            quads = 1;
            memmove(&argv[a], &argv[a + 1], (size_t)(argc - a) * sizeof *argv);
            argc--;
            a--;
        }
    int sweep = argc > 1 && strcmp(argv[1], "presets") == 0;
    /* `bench_render draw`: the draw stages only, for quick comparisons (LP_NUM_THREADS...) */
    int draw_only = argc > 1 && strcmp(argv[1], "draw") == 0;
    /* `bench_render video`: the encoder alone and the pipeline only, in more rounds */
    int video_only = argc > 1 && strcmp(argv[1], "video") == 0;
    const int rounds = video_only ? 5 : 3;
    char dir[] = "/tmp/gs_bench_render_XXXXXX";
    if (!mkdtemp(dir))
        return 1;
    gs_frame f = {0};
    check(gs_frame_resize(&f, N_C + N_P));
    f.snap.lx = LX;
    f.snap.ly = LY;
    gs_render_def r = gs_render_def_default(); /* 1920x960, disks + labels, paper look */
    r.disk_primitive = quads ? GS_DISK_QUADS : GS_DISK_AUTO;
    gs_video_def v = gs_video_def_default();
    if (video_only && argc > 2) {
        /* the reference figure for x264 was taken at medium: the same pair there */
        if (strlen(argv[2]) >= sizeof v.preset) {
            fprintf(stderr, "bench_render: x264 preset name too long: %s\n", argv[2]);
            return 2;
        }
        strcpy(v.preset, argv[2]);
    }
    /* The video pair runs on 100 frames (4 s of movie): on 40, the one-off costs of either
     * side (x264's open and final flush, llvmpipe compiling the shaders at the first draw)
     * were several percent of the time. */
    const int n = 60, nv = 40, nm = 100;

    double scene_s = bench_scene_only(&f, n);
    double draw_fps = bench_draw(&r, &f, n);
    double draw_cpu = last_cpu_ms;
    gs_render_def nolabel = r;
    nolabel.layers = GS_LAYER_DISKS;
    gs_render_timing tl = last_timing; /* with labels; includes the warm-up frame */
    int points = last_points;
    double draw_nolabel = bench_draw(&nolabel, &f, n);
    double nolabel_cpu = last_cpu_ms;
    double per = 1e3 / (double)(tl.frames > 1 ? tl.frames : 1);
    if (draw_only) {
        printf("draw (disks + labels) %.1f frames/s (%.1f CPU ms/frame), disks only %.1f "
               "frames/s (%.1f CPU ms/frame)\n",
               1.0 / (1.0 / draw_fps - scene_s), draw_cpu, 1.0 / (1.0 / draw_nolabel - scene_s),
               nolabel_cpu);
        printf("  per frame (%s): setup+upload %.1f ms, GL (glFinish) %.1f ms, copy out %.1f ms, "
               "labels %.1f ms\n",
               points ? "point sprites" : "quads", tl.setup_s * per, tl.gl_s * per, tl.copy_s * per,
               tl.labels_s * per);
        gs_frame_free(&f);
        rmdir(dir);
        return 0;
    }
    double png_fast = 0, png_fast_cpu = 0, png_small = 0, png_small_cpu = 0;
    if (!video_only) {
        png_fast = bench_visuals(&r, &v, GS_PRODUCT_FRAMES, GS_PNG_FAST, &f, nv, dir);
        png_fast_cpu = last_cpu_ms;
        png_small = bench_visuals(&r, &v, GS_PRODUCT_FRAMES, GS_PNG_SMALL, &f, nv / 2, dir);
        png_small_cpu = last_cpu_ms;
    }

    /* The encoder alone gets the very frames the pipeline draws. */
    gs_image *frames = calloc((size_t)nm, sizeof *frames);
    gs_renderer *ren = NULL;
    check(gs_renderer_create(&r, LX, LY, &ren));
    for (int k = 0; k < nm; k++) {
        scene(&f, k);
        check(gs_renderer_draw(ren, &f.snap, NULL, &frames[k]));
    }
    gs_renderer_free(ren);
    char path[256];
    snprintf(path, sizeof path, "%s/alone.mp4", dir);
    long bytes = 0;
    /* The encoder alone and the pipeline take turns for several rounds: on a machine shared
     * with other CPU-bound processes the load drifts over seconds, and taking turns lets both
     * see the same load. The ratio is of the summed times; the range is per round. */
    double enc_s = 0, pipe_s = 0, enc_cpu = 0, pipe_cpu = 0, lo = INFINITY, hi = 0;
    /* The least CPU time of the rounds is the one least inflated by neighbours sharing the
     * cores; the ratio of the two bounds the pipeline's speed on a machine that x264 alone
     * keeps busy. */
    double enc_best = INFINITY, pipe_best = INFINITY;
    for (int i = 0; i < rounds; i++) {
        double e = bench_encoder(&v, frames, nm, path, &bytes);
        enc_cpu += last_cpu_ms / rounds;
        enc_best = fmin(enc_best, last_cpu_ms);
        double p = bench_visuals(&r, &v, GS_PRODUCT_MOVIE, 0, &f, nm, dir);
        pipe_cpu += last_cpu_ms / rounds;
        pipe_best = fmin(pipe_best, last_cpu_ms);
        enc_s += nm / e;
        pipe_s += nm / p;
        lo = fmin(lo, p / e);
        hi = fmax(hi, p / e);
    }
    double enc_fps = rounds * nm / enc_s, pipe_fps = rounds * nm / pipe_s;
    if (video_only) {
        printf("%d rounds of %d frames, 11,200 disks at %dx%d\n", rounds, nm, frames[0].width,
               frames[0].height);
        printf("x264 encoder alone (crf %ld, %s) %.1f frames/s, %.1f CPU ms/frame\n", v.crf,
               v.preset[0] ? v.preset : "veryfast", enc_fps, enc_cpu);
        printf("video pipeline (draw + queue + encoder) %.1f frames/s, %.1f CPU ms/frame\n",
               pipe_fps, pipe_cpu);
        printf("pipeline / encoder alone %.3f (rounds %.3f-%.3f), CPU alone / pipeline %.3f\n",
               pipe_fps / enc_fps, lo, hi, enc_cpu / pipe_cpu);
        printf("least CPU ms/frame of the rounds: alone %.1f, pipeline %.1f, ratio %.3f\n",
               enc_best, pipe_best, enc_best / pipe_best);
        goto done;
    }

    printf("11,200 disks at %dx%d, %d frames (scene generation %.1f ms/frame, excluded "
           "from draw)\n",
           frames[0].width, frames[0].height, n, 1e3 * scene_s);
    printf("%-44s %10s %8s %12s\n", "stage", "frames/s", "goal", "CPU ms/frame");
    printf("%-44s %10.1f %8s %12.1f\n", "draw (disks + labels, read back)",
           1.0 / (1.0 / draw_fps - scene_s), ">= 60", draw_cpu);
    printf("%-44s %10.1f %8s %12.1f\n", "draw (disks only, read back)",
           1.0 / (1.0 / draw_nolabel - scene_s), "", nolabel_cpu);
    printf("  per frame (disks + labels, %s): setup+upload %.1f ms, GL (glFinish) %.1f ms, "
           "copy out %.1f ms, labels %.1f ms\n",
           points ? "point sprites" : "quads", tl.setup_s * per, tl.gl_s * per, tl.copy_s * per,
           tl.labels_s * per);
    printf("%-44s %10.1f %8s %12.1f\n", "PNG sequence, png_compression = fast", png_fast, ">= 25",
           png_fast_cpu);
    printf("%-44s %10.1f %8s %12.1f\n", "PNG sequence, png_compression = small", png_small, "",
           png_small_cpu);
    printf("%-44s %10.1f %8s %12.1f\n", "x264 encoder alone (crf 23, veryfast)", enc_fps, "",
           enc_cpu);
    printf("%-44s %10.1f %8s %12.1f\n", "video pipeline (draw + queue + encoder)", pipe_fps, "",
           pipe_cpu);
    printf("%-44s %10.2f %8s   (%d rounds: %.2f-%.2f)\n", "pipeline / encoder alone",
           pipe_fps / enc_fps, ">= 0.9", rounds, lo, hi);
    printf("%-44s %10.2f %8s   (%.1f / %.1f)\n", "least CPU ms/frame, alone / pipeline",
           enc_best / pipe_best, "", enc_best, pipe_best);
    printf("%-44s %10.1f\n", "movie kB per frame", bytes / 1024.0 / nm);

    if (sweep) {
        const char *presets[] = {"ultrafast", "superfast", "veryfast", "faster", "medium"};
        printf("\nx264 preset sweep, encoder alone, crf %ld\n%-12s %10s %12s\n", v.crf, "preset",
               "frames/s", "kB/frame");
        for (int i = 0; i < 5; i++) {
            gs_video_def p = v;
            strcpy(p.preset, presets[i]);
            double fps = bench_encoder(&p, frames, nm, path, &bytes);
            printf("%-12s %10.1f %12.1f\n", presets[i], fps, bytes / 1024.0 / nm);
        }
        const long crfs[] = {18, 23, 28};
        printf("\nx264 crf sweep, veryfast\n%-12s %10s %12s\n", "crf", "frames/s", "kB/frame");
        for (int i = 0; i < 3; i++) {
            gs_video_def p = v;
            p.crf = crfs[i];
            double fps = bench_encoder(&p, frames, nm, path, &bytes);
            printf("%-12ld %10.1f %12.1f\n", crfs[i], fps, bytes / 1024.0 / nm);
        }
    }
done:
    for (int k = 0; k < nm; k++)
        gs_image_free(&frames[k]);
    free(frames);
    gs_frame_free(&f);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : 1;
}
