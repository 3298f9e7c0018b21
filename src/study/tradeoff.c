/* granseg tradeoff, the measuring part: settings, runs, paired statistics.

   Every run is done in-process through the library (gs_sim_* and the measure set) rather than
   through gs_scene_run into temporary directories: the cost is then the simulation's and the
   measures' own time, not the runner's file output, and settings that only change the analysis
   or the images (msw.*, render.*, video.*) can be evaluated on the very same snapshots, so that
   their errors are the measure's alone and the simulation is paid once. */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gsl/gsl_multifit.h>

#include "granseg/clock.h"
#include "granseg/fits.h"
#include "granseg/measures.h"
#include "granseg/path.h"
#include "granseg/render.h"
#include "granseg/sim.h"
#include "granseg/tradeoff.h"
#include "granseg/video.h"
#include "granseg/video_reader.h"

const char *const gs_tradeoff_metric_names[GS_TM_COUNT] = {
    "temp_c",  "temp_p",   "collision_rate", "msw_late",    "area_late",
    "msw_rms", "area_rms", "amplitude_c",    "amplitude_p", "image"};

gs_tradeoff_def gs_tradeoff_def_default(void)
{
    gs_tradeoff_def d;
    memset(&d, 0, sizeof d);
    d.seeds = 3;
    d.duration = 1.0;
    d.tol = 0.01;
    d.progress = 1;
    return d;
}

gs_status gs_tradeoff_knob_parse(const char *text, gs_tradeoff_knob *out)
{
    memset(out, 0, sizeof *out);
    out->reference = -1;
    const char *eq = strchr(text, '=');
    const char *dot = strchr(text, '.');
    if (!eq || !dot || dot > eq || eq - text >= GS_TRADEOFF_TEXT)
        return gs_error(GS_ERR_INVALID, "--knob %s: expected section.key=V1,V2,...", text);
    snprintf(out->key, sizeof out->key, "%.*s", (int)(eq - text), text);
    const char *v = eq + 1;
    while (*v) {
        const char *end = strchr(v, ',');
        size_t len = end ? (size_t)(end - v) : strlen(v);
        if (out->count == GS_TRADEOFF_MAX_VALUES)
            return gs_error(GS_ERR_INVALID, "--knob %s: more than %d values", out->key,
                            GS_TRADEOFF_MAX_VALUES);
        if (len == 0 || len >= GS_TRADEOFF_TEXT)
            return gs_error(GS_ERR_INVALID, "--knob %s: empty or overlong value", out->key);
        char *dst = out->values[out->count];
        memcpy(dst, v, len);
        dst[len] = '\0';
        if (dst[len - 1] == '*') {
            dst[len - 1] = '\0';
            out->reference = (int)out->count;
        }
        out->count++;
        v = end ? end + 1 : v + len;
    }
    if (out->count < 2)
        return gs_error(GS_ERR_INVALID, "--knob %s: give at least two values", out->key);
    return GS_OK;
}

gs_status gs_tradeoff_measures_parse(const char *text, unsigned *out)
{
    *out = 0;
    while (*text) {
        const char *end = strchr(text, ',');
        size_t len = end ? (size_t)(end - text) : strlen(text);
        int found = 0;
        for (int m = 0; m < GS_TM_COUNT; m++)
            if (strlen(gs_tradeoff_metric_names[m]) == len &&
                strncmp(gs_tradeoff_metric_names[m], text, len) == 0) {
                *out |= 1u << m;
                found = 1;
            }
        if (!found)
            return gs_error(GS_ERR_INVALID,
                            "--measures: unknown measure '%.*s' (temp_c, temp_p, "
                            "collision_rate, msw_late, area_late, msw_rms, area_rms, "
                            "amplitude_c, amplitude_p, image)",
                            (int)len, text);
        text = end ? end + 1 : text + len;
    }
    return GS_OK;
}

static void add_knob(gs_tradeoff_def *def, const char *text)
{
    if (def->knob_count < GS_TRADEOFF_MAX_KNOBS &&
        gs_tradeoff_knob_parse(text, &def->knobs[def->knob_count]) == GS_OK)
        def->knob_count++;
}

void gs_tradeoff_default_knobs(const gs_scene *scene, gs_tradeoff_def *def)
{
    def->knob_count = 0;
    add_knob(def, "method.update_fraction=0.0025,0.005,0.01,0.02,0.05,0.1,0.2");
    add_knob(def, "method.integrator=exact,paper,sweep");
    add_knob(def, "method.tc=1e-6,1e-5,5e-5,1e-4,1e-3");
    add_knob(def, "msw.pixel=2.5e-4,5e-4,7.5e-4,1.5e-3");
    /* blur is part of the measure's definition, not a discretisation: the preset's default
       R_c is the reference */
    add_knob(def, "msw.blur=0,3.75e-4,7.5e-4*,1.5e-3");
    if (scene->output.products & GS_PRODUCTS_IMAGE)
        add_knob(def, "render.supersample=1,2,4");
    if (!(scene->output.products & GS_PRODUCT_MOVIE))
        return;
    /* ffv1 is lossless: nothing to trade. CRF 0 is x264's lossless mode (of the yuv420p
       frames); vp9 and svt-av1 have no lossless CRF, so their lowest CRF is the reference. */
    switch (scene->video.codec) {
    case GS_CODEC_H264:
        add_knob(def, "video.crf=0,12,18,23,28,35");
        add_knob(def, "video.preset=ultrafast,veryfast,medium");
        break;
    case GS_CODEC_VP9:
        add_knob(def, "video.crf=10,20,31,40,50");
        add_knob(def, "video.preset=8,5,2");
        break;
    case GS_CODEC_AV1:
        add_knob(def, "video.crf=10,20,35,50");
        add_knob(def, "video.preset=12,10,6");
        break;
    default:
        break;
    }
}

/* x264's presets from fastest to slowest; at one CRF the slower ones spend more search on the
   same quality target, so the slowest is the reference. */
static int x264_preset_rank(const char *name)
{
    static const char *const order[] = {"ultrafast", "superfast", "veryfast", "faster",
                                        "fast",      "medium",    "slow",     "slower",
                                        "veryslow",  "placebo"};
    for (int i = 0; i < (int)(sizeof order / sizeof order[0]); i++)
        if (strcmp(name, order[i]) == 0)
            return i;
    return -1;
}

/* The most accurate value of a ladder when the user marked none: the finest interval, the
   shortest tc, the smallest pixel, the exact integrator, the most supersampling. */
static int reference_of(const gs_tradeoff_knob *k)
{
    if (k->reference >= 0)
        return k->reference;
    int finest_small = strcmp(k->key, "method.update_fraction") == 0 ||
                       strcmp(k->key, "method.tc") == 0 || strcmp(k->key, "msw.pixel") == 0 ||
                       strcmp(k->key, "video.crf") == 0;
    int finest_large = strcmp(k->key, "render.supersample") == 0;
    int best = 0;
    if (strcmp(k->key, "video.preset") == 0) {
        /* x264 names: the slowest; numbers (libvpx cpu-used, svt-av1 preset): the smallest */
        for (size_t i = 1; i < k->count; i++) {
            int a = x264_preset_rank(k->values[i]), b = x264_preset_rank(k->values[best]);
            if (a >= 0 ? a > b : (b < 0 && atof(k->values[i]) < atof(k->values[best])))
                best = (int)i;
        }
        return best;
    }
    for (size_t i = 0; i < k->count; i++) {
        if (strcmp(k->key, "method.integrator") == 0 && strcmp(k->values[i], "exact") == 0)
            return (int)i;
        double v = atof(k->values[i]), b = atof(k->values[best]);
        if ((finest_small && v < b) || (finest_large && v > b))
            best = (int)i;
    }
    return best;
}

/* The dynamics of a scene as text: two settings with the same text run the same simulation. */
static char *sim_signature(const gs_scene *scene)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f)
        return NULL;
    const char *section = NULL;
    gs_param_write_ini(f, gs_sim_params, gs_sim_param_count, &scene->sim, &section);
    fclose(f);
    return buf;
}

/* Noiseless lone particle of species s started on its settled velocity v_p(0), fitted over
   four periods with x = c0 + c1 t + a cos wt + b sin wt; returns sqrt(a^2 + b^2), or NaN when
   the scene has no drive for that species. */
static double lone_amplitude(const gs_sim_def *scene_def, int s)
{
    gs_sim_def d = *scene_def;
    const gs_species_def *sp = &d.species[s];
    if (!(d.tray_amplitude > 0 && d.tray_frequency > 0 && sp->driven && sp->gamma > 0))
        return NAN;
    for (int k = 0; k < GS_SPECIES_COUNT; k++)
        d.species[k].sigma_x = d.species[k].sigma_y = 0;
    d.n_c = s == GS_SPECIES_C;
    d.n_p = s == GS_SPECIES_P;
    d.init_method = GS_INIT_RANDOM;
    if (gs_sim_def_resolve(&d))
        return NAN;
    double w = 2 * M_PI * d.tray_frequency, tau = sp->mass / sp->gamma;
    double U = d.tray_amplitude * w;
    gs_frame f = {0};
    if (gs_frame_resize(&f, 1))
        return NAN;
    f.x[0] = d.lx / 2;
    f.y[0] = d.ly / 2;
    f.vx[0] = -U * w * tau / (1 + w * w * tau * tau);
    f.vy[0] = 0;
    f.radius[0] = sp->radius;
    f.mass[0] = sp->mass;
    f.species[0] = (uint8_t)s;
    f.snap.lx = d.lx;
    f.snap.ly = d.ly;
    gs_sim *sim = NULL;
    gs_status st = gs_sim_create_from(&d, 1, &f.snap, &sim);
    gs_frame_free(&f);
    if (st)
        return NAN;
    const int periods = 4, per = 50, m = periods * per;
    gsl_matrix *X = gsl_matrix_alloc((size_t)m, 4), *cov = gsl_matrix_alloc(4, 4);
    gsl_vector *y = gsl_vector_alloc((size_t)m), *coef = gsl_vector_alloc(4);
    gsl_multifit_linear_workspace *ws = gsl_multifit_linear_alloc((size_t)m, 4);
    double amp = NAN;
    if (X && cov && y && coef && ws) {
        int ok = 1;
        for (int k = 0; k < m && ok; k++) {
            double t = (k + 0.5) / (per * d.tray_frequency);
            gs_snapshot snap;
            ok = gs_sim_advance(sim, t) == GS_OK && gs_sim_snapshot(sim, &snap) == GS_OK;
            gsl_matrix_set(X, (size_t)k, 0, 1);
            gsl_matrix_set(X, (size_t)k, 1, t);
            gsl_matrix_set(X, (size_t)k, 2, cos(w * t));
            gsl_matrix_set(X, (size_t)k, 3, sin(w * t));
            gsl_vector_set(y, (size_t)k, ok ? snap.x[0] - d.lx / 2 : 0);
        }
        double chisq;
        if (ok && gsl_multifit_linear(X, y, coef, cov, &chisq, ws) == 0)
            amp = hypot(gsl_vector_get(coef, 2), gsl_vector_get(coef, 3));
    }
    gsl_multifit_linear_free(ws);
    gsl_matrix_free(X);
    gsl_matrix_free(cov);
    gsl_vector_free(y);
    gsl_vector_free(coef);
    gs_sim_free(sim);
    return amp;
}

/* Analytic lone amplitude A / sqrt(1 + w^2 tau^2) (src/sim/README.md). */
static double lone_amplitude_exact(const gs_sim_def *d, int s)
{
    const gs_species_def *sp = &d->species[s];
    if (!(sp->gamma > 0))
        return NAN;
    double w = 2 * M_PI * d->tray_frequency, tau = sp->mass / sp->gamma;
    return d->tray_amplitude / sqrt(1 + w * w * tau * tau);
}

/* Late value: the limit of an exponential fit when it converges with a time constant inside
   the span, else the mean of the last quarter (short runs rarely show the approach). */
static double late_value(size_t n, const double *t, const double *y)
{
    gs_fit_exp fit;
    if (n >= 8 && gs_fit_exponential(n, t, y, &fit) == GS_OK && fit.converged && fit.tau > 0 &&
        fit.tau < t[n - 1] - t[0] && isfinite(fit.y_inf))
        return fit.y_inf;
    gs_error_clear();
    double sum = 0;
    size_t count = 0;
    for (size_t k = n - n / 4 - 1; k < n; k++)
        if (isfinite(y[k])) {
            sum += y[k];
            count++;
        }
    return count ? sum / (double)count : NAN;
}

/* What one setting produced over all seeds. */
typedef struct setting {
    gs_scene scene;
    int group; /* index of the setting whose simulation this one shares */
    gs_measure_set *set;
    int col_msw, col_area, col_tc, col_tp;
    double *msw, *area; /* [seed][sample] */
    double *scalar;     /* [seed][metric] */
    double *wall, *cpu, *mcpu, *events;
    gs_renderer *renderer;
    gs_image image; /* final frame of the current seed */
    int video;      /* a video.* knob: frames are drawn once, by the setting holding a renderer */
    gs_video_encoder *enc;
    char video_path[PATH_MAX];
    double *bytes;    /* [seed] encoded bytes per frame */
    double source_ms; /* mean square difference from the drawn frames / 255^2, over all frames */
    int failed;
    char message[160];
} setting;

static int column(const gs_measure_set *set, const char *name)
{
    for (size_t k = 0; k < gs_measure_set_column_count(set); k++)
        if (strcmp(gs_measure_set_column_name(set, k), name) == 0)
            return (int)k;
    return -1;
}

static double bath_fluct(const gs_sim_def *d, gs_species s)
{
    /* per particle, 1/2 m (var_x + var_y) with var = share sigma^2 / (m gamma), the share of
       the noise reading (1 or 1/2, an exact factor) */
    const gs_species_def *sp = &d->species[s];
    return sp->gamma > 0 ? 0.5 * gs_sim_def_noise_share(d) *
                               (sp->sigma_x * sp->sigma_x + sp->sigma_y * sp->sigma_y) / sp->gamma
                         : NAN;
}

/* RMS pixel difference of two images of one size, over R, G and B, as a fraction of 255. */
static double image_difference(const gs_image *a, const gs_image *b)
{
    if (a->width != b->width || a->height != b->height || !a->pixels || !b->pixels)
        return NAN;
    double sum = 0;
    size_t n = (size_t)a->width * (size_t)a->height;
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++) {
            double d = (double)a->pixels[4 * i + c] - (double)b->pixels[4 * i + c];
            sum += d * d;
        }
    return sqrt(sum / (3.0 * (double)n)) / 255.0;
}

/* Video knobs. The frames are drawn once per sample (by the setting that holds the renderer;
   not counted: every setting would pay the same), each setting encodes them with its own
   [video] keys, and a lossless ffv1 copy keeps what was drawn. After the seed every file is
   decoded in step: each setting's frames against the reference setting's decoded frames (the
   error, as for the other knobs) and against the drawn ones (what the encoding lost). */
static void video_fail(setting *x, const char *what)
{
    if (x->failed)
        return;
    x->failed = 1;
    /* the row names the value; the message says what failed and libav's reason */
    snprintf(x->message, sizeof x->message, "video: %.40s: %.100s", what, gs_last_error());
}

static setting *video_drawer(setting *st, size_t n_set, size_t g)
{
    for (size_t m = 0; m < n_set; m++)
        if (st[m].group == (int)g && st[m].video && st[m].renderer)
            return &st[m];
    return NULL;
}

typedef struct video_seed {
    setting *drawer;
    gs_video_encoder *source;
    char source_path[PATH_MAX];
} video_seed;

static gs_status video_open(setting *st, size_t n_set, size_t g, const char *dir, video_seed *v)
{
    int w, h;
    gs_renderer_size(v->drawer->renderer, &w, &h);
    gs_video_def lossless = gs_video_def_default();
    lossless.codec = GS_CODEC_FFV1;
    gs_status s = gs_path_format(v->source_path, sizeof v->source_path, "%s/drawn.%s", dir,
                                 gs_video_extension(GS_CODEC_FFV1));
    if (!s)
        s = gs_video_encoder_open(v->source_path, &lossless, w, h, &v->source);
    for (size_t m = 0; m < n_set && !s; m++) {
        setting *x = &st[m];
        if (x->group != (int)g || !x->video || x->failed)
            continue;
        if (gs_path_format(x->video_path, sizeof x->video_path, "%s/setting%zu.%s", dir, m,
                           gs_video_extension(x->scene.video.codec)) ||
            gs_video_encoder_open(x->video_path, &x->scene.video, w, h, &x->enc))
            video_fail(x, "cannot open the encoder");
    }
    return s;
}

static gs_status video_frame(setting *st, size_t n_set, size_t g, long k, video_seed *v,
                             const gs_snapshot *snap)
{
    gs_status s = gs_renderer_draw(v->drawer->renderer, snap, NULL, &v->drawer->image);
    if (!s)
        s = gs_video_encoder_write(v->source, &v->drawer->image);
    for (size_t m = 0; m < n_set && !s; m++) {
        setting *x = &st[m];
        if (x->group != (int)g || !x->enc || x->failed)
            continue;
        double w0 = gs_wall_seconds(), c0 = gs_cpu_seconds();
        gs_status es = gs_video_encoder_write(x->enc, &v->drawer->image);
        double dw = gs_wall_seconds() - w0, dc = gs_cpu_seconds() - c0;
        x->wall[k] += dw;
        x->cpu[k] += dc;
        x->mcpu[k] += dc;
        if (es)
            video_fail(x, "encoding");
    }
    return s;
}

/* Adds a / (samples * seeds) to a slot that starts as NaN (nothing measured). */
static void add_mean(double *slot, double a, size_t count)
{
    *slot = (isnan(*slot) ? 0 : *slot) + a / (double)count;
}

static void video_compare(setting *st, size_t n_set, size_t g, size_t ref, size_t samples,
                          long seeds, const char *source_path)
{
    gs_video_reader *src = NULL;
    gs_video_reader **rd = calloc(n_set, sizeof *rd);
    gs_image drawn = {0}, *dec = calloc(n_set, sizeof *dec);
    gs_status s = rd && dec ? gs_video_reader_open(source_path, &src)
                            : gs_error(GS_ERR_NOMEM, "cannot allocate the decoders");
    for (size_t m = 0; m < n_set && !s; m++)
        if (st[m].group == (int)g && st[m].video && !st[m].failed &&
            gs_video_reader_open(st[m].video_path, &rd[m]))
            video_fail(&st[m], "cannot read the encoded file back");
    size_t count = samples * (size_t)seeds;
    int ref_ok = st[ref].group == (int)g && rd && rd[ref];
    for (size_t j = 0; j < samples && !s; j++) {
        int got = 0;
        s = gs_video_reader_next(src, &drawn, &got);
        if (!s && !got)
            s = gs_error(GS_ERR_IO, "the lossless copy has %zu of %zu frames", j, samples);
        for (size_t m = 0; m < n_set && !s; m++) {
            setting *x = &st[m];
            if (!rd[m] || x->failed)
                continue;
            gs_status rs = gs_video_reader_next(rd[m], &dec[m], &got);
            if (rs || !got) {
                if (!rs)
                    gs_error(GS_ERR_IO, "decoded %zu of %zu frames", j, samples);
                video_fail(x, "decoding");
                continue;
            }
            add_mean(&x->source_ms, gs_video_frame_mse(&dec[m], &drawn) / (255.0 * 255.0), count);
        }
        for (size_t m = 0; m < n_set && !s && ref_ok && !st[ref].failed; m++)
            if (rd[m] && !st[m].failed)
                add_mean(&st[m].scalar[(size_t)seeds * GS_TM_COUNT + GS_TM_IMAGE],
                         gs_video_frame_mse(&dec[m], &dec[ref]) / (255.0 * 255.0), count);
    }
    for (size_t m = 0; m < n_set; m++) {
        if (s && st[m].group == (int)g && st[m].video)
            video_fail(&st[m], "comparing with the drawn frames");
        if (rd)
            gs_video_reader_close(rd[m]);
        if (dec)
            gs_image_free(&dec[m]);
    }
    gs_video_reader_close(src);
    gs_image_free(&drawn);
    free(rd);
    free(dec);
}

/* Flushes every encoder (the flush is encoding work, so it is counted), measures the files and
   compares them; the files are removed whatever happened. */
static void video_finish(setting *st, size_t n_set, size_t g, size_t ref, long k, size_t samples,
                         long seeds, video_seed *v, int ok)
{
    gs_status s = gs_video_encoder_close(v->source);
    v->source = NULL;
    for (size_t m = 0; m < n_set; m++) {
        setting *x = &st[m];
        if (x->group != (int)g || !x->video)
            continue;
        if (x->enc) {
            double w0 = gs_wall_seconds(), c0 = gs_cpu_seconds();
            gs_status es = gs_video_encoder_close(x->enc);
            double dc = gs_cpu_seconds() - c0;
            x->enc = NULL;
            x->wall[k] += gs_wall_seconds() - w0;
            x->cpu[k] += dc;
            x->mcpu[k] += dc;
            if (es)
                video_fail(x, "finishing the file");
        }
        struct stat sb;
        if (!x->failed && stat(x->video_path, &sb) == 0)
            x->bytes[k] = (double)sb.st_size / (double)samples;
    }
    if (!s && ok)
        video_compare(st, n_set, g, ref, samples, seeds, v->source_path);
    remove(v->source_path);
    for (size_t m = 0; m < n_set; m++)
        if (st[m].group == (int)g && st[m].video && st[m].video_path[0])
            remove(st[m].video_path);
}

/* Runs one seed of the simulation shared by the settings of group g, evaluating every
   member's measures at every sample. */
static void run_group_seed(setting *st, size_t n_set, size_t g, size_t ref, long k, size_t samples,
                           double dt, const gs_tradeoff_def *def, const char *video_dir)
{
    setting *lead = &st[g];
    gs_sim *sim = NULL;
    long seed = lead->scene.run.seed + k;
    gs_status s = gs_sim_create(&lead->scene.sim, (uint64_t)seed, &sim);
    double sim_wall = 0, sim_cpu = 0;
    double *tm = calloc(samples, sizeof *tm);
    double *tcs = calloc(samples * n_set, sizeof *tcs), *tps = calloc(samples * n_set, sizeof *tps);
    double *row = NULL;
    if (!tm || !tcs || !tps)
        s = gs_error(GS_ERR_NOMEM, "tradeoff: cannot allocate the series");
    video_seed vs = {.drawer = video_drawer(st, n_set, g)};
    if (!s && vs.drawer)
        s = video_open(st, n_set, g, video_dir, &vs);
    for (size_t j = 0; j < samples && !s; j++) {
        tm[j] = dt * (double)(j + 1);
        double w0 = gs_wall_seconds(), c0 = gs_cpu_seconds();
        s = gs_sim_advance(sim, tm[j]);
        sim_wall += gs_wall_seconds() - w0;
        sim_cpu += gs_cpu_seconds() - c0;
        gs_snapshot snap;
        if (!s)
            s = gs_sim_snapshot(sim, &snap);
        for (size_t m = 0; m < n_set && !s; m++) {
            setting *x = &st[m];
            if (x->group != (int)g || x->failed)
                continue;
            double *r = realloc(row, sizeof *row * (gs_measure_set_column_count(x->set) + 1));
            if (!r) {
                s = gs_error(GS_ERR_NOMEM, "tradeoff: cannot allocate a row");
                break;
            }
            row = r;
            double mw = gs_wall_seconds(), mc = gs_cpu_seconds();
            gs_status ms = gs_measure_set_evaluate(x->set, &snap, row);
            if (!ms && x->renderer && !x->video)
                ms = gs_renderer_draw(x->renderer, &snap, NULL, &x->image);
            double dw = gs_wall_seconds() - mw, dc = gs_cpu_seconds() - mc;
            x->wall[k] += dw;
            x->cpu[k] += dc;
            x->mcpu[k] += dc;
            if (ms) {
                x->failed = 1;
                snprintf(x->message, sizeof x->message, "measures: %s", gs_last_error());
                continue;
            }
            x->msw[(size_t)k * samples + j] = row[x->col_msw];
            x->area[(size_t)k * samples + j] = row[x->col_area];
            tcs[m * samples + j] = row[x->col_tc] / bath_fluct(&x->scene.sim, GS_SPECIES_C);
            tps[m * samples + j] = row[x->col_tp] / bath_fluct(&x->scene.sim, GS_SPECIES_P);
        }
        /* render knobs: every frame against the reference setting's frame of the same instant;
           the mean square difference over frames and seeds is kept in the extra scalar row */
        for (size_t m = 0;
             m < n_set && !s && st[ref].group == (int)g && st[ref].renderer && !st[ref].video;
             m++) {
            setting *x = &st[m];
            if (x->group != (int)g || !x->renderer || x->failed)
                continue;
            double diff = image_difference(&x->image, &st[ref].image);
            double *slot = &x->scalar[(size_t)def->seeds * GS_TM_COUNT + GS_TM_IMAGE];
            double add = diff * diff / (double)(samples * (size_t)def->seeds);
            *slot = isnan(*slot) ? add : *slot + add;
        }
        if (!s && vs.drawer)
            s = video_frame(st, n_set, g, k, &vs, &snap);
    }
    if (vs.drawer)
        video_finish(st, n_set, g, ref, k, samples, def->seeds, &vs, !s);
    gs_sim_stats stats = sim ? gs_sim_stats_get(sim) : (gs_sim_stats){0};
    for (size_t m = 0; m < n_set; m++) {
        setting *x = &st[m];
        if (x->group != (int)g)
            continue;
        if (s && !x->failed) {
            x->failed = 1;
            snprintf(x->message, sizeof x->message, "seed %ld: %s: %s", seed, gs_status_name(s),
                     gs_last_error());
        }
        if (x->failed)
            continue;
        x->wall[k] += sim_wall;
        x->cpu[k] += sim_cpu;
        x->events[k] = (double)stats.events;
        double *sc = x->scalar + (size_t)k * GS_TM_COUNT;
        double sum_c = 0, sum_p = 0;
        size_t cnt = 0;
        for (size_t j = samples / 2; j < samples; j++) {
            sum_c += tcs[m * samples + j];
            sum_p += tps[m * samples + j];
            cnt++;
        }
        sc[GS_TM_TEMP_C] = cnt ? sum_c / (double)cnt : NAN;
        sc[GS_TM_TEMP_P] = cnt ? sum_p / (double)cnt : NAN;
        sc[GS_TM_COLLISIONS] =
            (double)(stats.pair_collisions + stats.wall_collisions) / (dt * (double)samples);
        sc[GS_TM_MSW_LATE] = late_value(samples, tm, x->msw + (size_t)k * samples);
        sc[GS_TM_AREA_LATE] = late_value(samples, tm, x->area + (size_t)k * samples);
    }
    free(row);
    free(tm);
    free(tcs);
    free(tps);
    gs_sim_free(sim);
}

/* Mean and standard error of n values (NaN entries skipped). */
static void mean_se(size_t n, const double *v, size_t stride, double *mean, double *se)
{
    double s = 0, s2 = 0;
    size_t c = 0;
    for (size_t i = 0; i < n; i++) {
        double x = v[i * stride];
        if (isfinite(x)) {
            s += x;
            s2 += x * x;
            c++;
        }
    }
    *mean = c ? s / (double)c : NAN;
    *se = c > 1 ? sqrt(fmax(s2 / (double)c - *mean * *mean, 0) * (double)c / (double)(c - 1) /
                       (double)c)
                : NAN;
}

/* Paired statistics of a setting against its reference: relative errors of the scalars, the
   excess RMS of the seed-mean series difference over its noise. */
static void fill_row(gs_tradeoff_row *r, const setting *x, const setting *ref, long seeds,
                     size_t samples, unsigned measures)
{
    for (int m = 0; m < GS_TM_COUNT; m++)
        r->value[m] = r->error[m] = r->error_bar[m] = r->analytic[m] = NAN;
    double tmp;
    mean_se((size_t)seeds, x->wall, 1, &r->wall, &tmp);
    mean_se((size_t)seeds, x->cpu, 1, &r->cpu, &tmp);
    mean_se((size_t)seeds, x->mcpu, 1, &r->measure_cpu, &tmp);
    mean_se((size_t)seeds, x->events, 1, &r->events, &tmp);
    r->events_per_s = r->wall > 0 ? r->events / r->wall : NAN;
    r->bytes_per_frame = NAN;
    if (x->video)
        mean_se((size_t)seeds, x->bytes, 1, &r->bytes_per_frame, &tmp);
    if (x->failed || ref->failed)
        return;
    double *d = malloc(sizeof *d * (size_t)seeds);
    if (!d)
        return;
    for (int m = GS_TM_TEMP_C; m <= GS_TM_AREA_LATE; m++) {
        mean_se((size_t)seeds, x->scalar + m, GS_TM_COUNT, &r->value[m], &tmp);
        double ref_mean;
        mean_se((size_t)seeds, ref->scalar + m, GS_TM_COUNT, &ref_mean, &tmp);
        for (long k = 0; k < seeds; k++)
            d[k] =
                x->scalar[(size_t)k * GS_TM_COUNT + m] - ref->scalar[(size_t)k * GS_TM_COUNT + m];
        double dm, dse;
        mean_se((size_t)seeds, d, 1, &dm, &dse);
        r->error[m] = dm / fabs(ref_mean);
        r->error_bar[m] = dse / fabs(ref_mean);
    }
    /* series: D(t) = mean over seeds of x - ref; rms of D against the rms of its standard
       error (the noise floor); the error is the part of the rms above the floor */
    for (int which = 0; which < 2; which++) {
        const double *a = which ? x->area : x->msw, *b = which ? ref->area : ref->msw;
        double sum_d2 = 0, sum_n2 = 0, level = 0;
        size_t cnt = 0;
        for (size_t j = 0; j < samples; j++) {
            for (long k = 0; k < seeds; k++)
                d[k] = a[(size_t)k * samples + j] - b[(size_t)k * samples + j];
            double dm, dse, bm;
            mean_se((size_t)seeds, d, 1, &dm, &dse);
            mean_se((size_t)seeds, b + j, samples, &bm, &tmp);
            if (!isfinite(dm))
                continue;
            sum_d2 += dm * dm;
            sum_n2 += isfinite(dse) ? dse * dse : 0;
            level += bm;
            cnt++;
        }
        int m = which ? GS_TM_AREA_RMS : GS_TM_MSW_RMS;
        if (cnt && level != 0) {
            level = fabs(level / (double)cnt);
            double rms = sqrt(sum_d2 / (double)cnt), noise = sqrt(sum_n2 / (double)cnt);
            r->value[m] = rms / level;
            r->error[m] = sqrt(fmax(rms * rms - noise * noise, 0)) / level;
            r->error_bar[m] = seeds > 1 ? noise / level : NAN;
        }
    }
    free(d);
    for (int s = 0; s < GS_SPECIES_COUNT; s++) {
        int m = s ? GS_TM_AMP_P : GS_TM_AMP_C;
        r->value[m] = x->scalar[(size_t)seeds * GS_TM_COUNT + m];
        double rv = ref->scalar[(size_t)seeds * GS_TM_COUNT + m];
        r->error[m] = (r->value[m] - rv) / rv;
        r->error_bar[m] = 0; /* noiseless and seed-independent */
        r->analytic[m] = r->value[m] / lone_amplitude_exact(&x->scene.sim, s) - 1;
    }
    r->value[GS_TM_IMAGE] = sqrt(x->scalar[(size_t)seeds * GS_TM_COUNT + GS_TM_IMAGE]);
    r->error[GS_TM_IMAGE] = r->value[GS_TM_IMAGE];
    if (x->video)
        r->analytic[GS_TM_IMAGE] = sqrt(x->source_ms);
    r->worst = 0;
    r->noise_limited = 1;
    for (int m = 0; m < GS_TM_COUNT; m++) {
        if (!isfinite(r->error[m]) || (measures && !(measures & (1u << m))))
            continue;
        r->worst = fmax(r->worst, fabs(r->error[m]));
        if (!(isfinite(r->error_bar[m]) && fabs(r->error[m]) <= 2 * r->error_bar[m]) &&
            r->error[m] != 0)
            r->noise_limited = 0;
    }
}

static void free_setting(setting *x)
{
    gs_measure_set_free(x->set);
    gs_renderer_free(x->renderer);
    gs_image_free(&x->image);
    gs_video_encoder_close(x->enc);
    free(x->bytes);
    free(x->msw);
    free(x->area);
    free(x->scalar);
    free(x->wall);
    free(x->cpu);
    free(x->mcpu);
    free(x->events);
}

/* A value the scene refuses (paper at update_fraction 10, say) fails its own row, and the
   study goes on with the others: the row carries the refusal, and the per-seed arrays exist
   so that the row is filled like any failed one. */
static gs_status refuse_setting(setting *x, long seeds)
{
    x->failed = 1;
    snprintf(x->message, sizeof x->message, "%.150s", gs_last_error());
    size_t n = (size_t)seeds;
    x->scalar = calloc((n + 1) * GS_TM_COUNT, sizeof(double));
    x->wall = calloc(n, sizeof(double));
    x->cpu = calloc(n, sizeof(double));
    x->mcpu = calloc(n, sizeof(double));
    x->events = calloc(n, sizeof(double));
    if (!x->scalar || !x->wall || !x->cpu || !x->mcpu || !x->events)
        return gs_error(GS_ERR_NOMEM, "tradeoff: cannot allocate the series");
    for (size_t i = 0; i < (n + 1) * GS_TM_COUNT; i++)
        x->scalar[i] = NAN;
    return GS_OK;
}

/* Loads and prepares one setting: the preset, the overrides, then knob = value. */
static gs_status prepare(setting *x, const char *preset, char *const *overrides, size_t n_ov,
                         const gs_tradeoff_knob *knob, size_t v, const gs_tradeoff_def *def,
                         size_t samples)
{
    memset(x, 0, sizeof *x);
    /* A compound knob "a.k+b.l" with values "v+w" sets several keys at once, so that e.g. the
       integrator and the update interval can be varied together against one reference. */
    enum { MAX_PARTS = 8 };
    char *all[64 + MAX_PARTS];
    char texts[MAX_PARTS][2 * GS_TRADEOFF_TEXT + 2];
    if (n_ov > 64)
        return gs_error(GS_ERR_INVALID, "tradeoff: more than 64 overrides");
    for (size_t i = 0; i < n_ov; i++)
        all[i] = overrides[i];
    size_t parts = 0;
    const char *k = knob->key, *val = knob->values[v];
    while (*k && parts < MAX_PARTS) {
        const char *ke = strchr(k, '+'), *ve = strchr(val, '+');
        int kl = ke ? (int)(ke - k) : (int)strlen(k), vl = ve ? (int)(ve - val) : (int)strlen(val);
        if (!*val)
            return gs_error(GS_ERR_INVALID, "tradeoff: knob %s: value '%s' has too few parts",
                            knob->key, knob->values[v]);
        snprintf(texts[parts], sizeof texts[parts], "%.*s=%.*s", kl, k, vl, val);
        all[n_ov + parts] = texts[parts];
        parts++;
        k = ke ? ke + 1 : k + kl;
        val = ve ? ve + 1 : val + vl;
    }
    if (*val)
        return gs_error(GS_ERR_INVALID, "tradeoff: knob %s: value '%s' has too many parts",
                        knob->key, knob->values[v]);
    gs_status s = gs_scene_load(preset, all, n_ov + parts, &x->scene);
    if (s)
        return refuse_setting(x, def->seeds);
    gs_sample_def sample = gs_sample_def_default();
    sample.measures = GS_MEASURE_MSW | GS_MEASURE_AVAILABLE_AREA | GS_MEASURE_TEMPERATURE;
    sample.msw_interval = sample.area_interval = sample.temperature_interval = 0;
    s = gs_measure_set_create(&sample, &x->scene.msw, &x->set);
    if (s)
        return s;
    x->col_msw = column(x->set, "msw");
    x->col_area = column(x->set, "available_area");
    x->col_tc = column(x->set, "temp_c");
    x->col_tp = column(x->set, "temp_p");
    size_t n = (size_t)def->seeds;
    x->msw = calloc(n * samples, sizeof(double));
    x->area = calloc(n * samples, sizeof(double));
    /* one extra row after the seeds holds the seed-independent metrics */
    x->scalar = calloc((n + 1) * GS_TM_COUNT, sizeof(double));
    x->wall = calloc(n, sizeof(double));
    x->cpu = calloc(n, sizeof(double));
    x->mcpu = calloc(n, sizeof(double));
    x->events = calloc(n, sizeof(double));
    if (!x->msw || !x->area || !x->scalar || !x->wall || !x->cpu || !x->mcpu || !x->events)
        return gs_error(GS_ERR_NOMEM, "tradeoff: cannot allocate the series");
    for (size_t i = 0; i < (n + 1) * GS_TM_COUNT; i++)
        x->scalar[i] = NAN;
    if (strncmp(knob->key, "render.", 7) == 0) {
        s = gs_renderer_create(&x->scene.render, x->scene.sim.lx, x->scene.sim.ly, &x->renderer);
        if (s)
            return s;
    }
    x->video = strncmp(knob->key, "video.", 6) == 0;
    x->source_ms = NAN;
    if (x->video) {
        x->bytes = malloc(n * sizeof *x->bytes);
        if (!x->bytes)
            return gs_error(GS_ERR_NOMEM, "tradeoff: cannot allocate the series");
        for (size_t i = 0; i < n; i++)
            x->bytes[i] = NAN;
    }
    if (x->video && v == 0) {
        /* the first setting draws for all; a video needs even sizes (4:2:0), as in the runner */
        gs_render_def *rd = &x->scene.render;
        s = gs_renderer_create(rd, x->scene.sim.lx, x->scene.sim.ly, &x->renderer);
        int w = 0, h = 0;
        if (!s)
            gs_renderer_size(x->renderer, &w, &h);
        if (!s && ((w | h) & 1)) {
            gs_renderer_free(x->renderer);
            x->renderer = NULL;
            rd->width = w + (w & 1);
            rd->height = h + (h & 1);
            s = gs_renderer_create(rd, x->scene.sim.lx, x->scene.sim.ly, &x->renderer);
        }
        if (s)
            return s;
    }
    return GS_OK;
}

static void mark_pareto(gs_tradeoff_row *rows, size_t n, double tol)
{
    for (size_t i = 0; i < n; i++) {
        gs_tradeoff_row *a = &rows[i];
        a->within_tol = !a->failed && a->worst <= tol;
        a->pareto = !a->failed;
        for (size_t j = 0; j < n && a->pareto; j++) {
            const gs_tradeoff_row *b = &rows[j];
            if (j == i || b->failed)
                continue;
            if (b->cpu <= a->cpu && b->worst <= a->worst &&
                (b->cpu < a->cpu || b->worst < a->worst))
                a->pareto = 0;
        }
    }
}

static gs_status run_knob(const char *preset, char *const *overrides, size_t n_ov,
                          const gs_tradeoff_knob *knob, const gs_tradeoff_def *def,
                          gs_tradeoff_row *rows)
{
    size_t n = knob->count;
    double dt = def->sample_interval > 0 ? def->sample_interval : def->duration / 40;
    size_t samples = (size_t)floor(def->duration / dt + 1e-9);
    if (samples < 4)
        return gs_error(GS_ERR_INVALID,
                        "tradeoff: fewer than 4 samples (duration %g s, "
                        "interval %g s)",
                        def->duration, dt);
    setting *st = calloc(n, sizeof *st);
    char **sig = calloc(n, sizeof *sig);
    if (!st || !sig) {
        free(st);
        free(sig);
        return gs_error(GS_ERR_NOMEM, "tradeoff: cannot allocate settings");
    }
    gs_status s = GS_OK;
    /* encoded files live only until they are decoded and compared, seed by seed */
    char video_dir[PATH_MAX] = "";
    if (strncmp(knob->key, "video.", 6) == 0) {
        const char *t = getenv("TMPDIR");
        s = gs_path_format(video_dir, sizeof video_dir, "%s/granseg-tradeoff-XXXXXX",
                           t && *t ? t : "/tmp");
        if (!s && !mkdtemp(video_dir)) {
            s = gs_error(GS_ERR_IO, "tradeoff: cannot create %s for the encoded files", video_dir);
            video_dir[0] = '\0';
        }
    }
    for (size_t v = 0; v < n && !s; v++) {
        s = prepare(&st[v], preset, overrides, n_ov, knob, v, def, samples);
        if (s)
            break;
        if (st[v].failed) {
            st[v].group = (int)v;
            continue;
        }
        sig[v] = sim_signature(&st[v].scene);
        st[v].group = (int)v;
        for (size_t u = 0; u < v; u++)
            if (sig[u] && sig[v] && strcmp(sig[u], sig[v]) == 0) {
                st[v].group = st[u].group;
                break;
            }
    }
    size_t n_refused = 0;
    for (size_t v = 0; v < n && !s; v++)
        n_refused += st[v].failed;
    if (!s && n_refused == n)
        s = gs_error(GS_ERR_INVALID, "tradeoff: knob %s: every value is refused (%s)", knob->key,
                     st[0].message);
    int ref = reference_of(knob);
    for (size_t g = 0; g < n && !s; g++) {
        /* a refused setting's definition is not resolved: it has nothing to run */
        if (st[g].group != (int)g || st[g].failed)
            continue;
        for (long k = 0; k < def->seeds; k++) {
            if (def->progress)
                fprintf(stderr, "tradeoff: %s = %s%s, seed %ld of %ld\n", knob->key,
                        knob->values[g], st[g].group == (int)g ? "" : " (shared)", k + 1,
                        def->seeds);
            run_group_seed(st, n, g, (size_t)ref, k, samples, dt, def, video_dir);
        }
        if (st[g].failed)
            continue;
        double amp[2] = {lone_amplitude(&st[g].scene.sim, 0), lone_amplitude(&st[g].scene.sim, 1)};
        for (size_t m = 0; m < n; m++)
            if (st[m].group == (int)g) {
                st[m].scalar[(size_t)def->seeds * GS_TM_COUNT + GS_TM_AMP_C] = amp[0];
                st[m].scalar[(size_t)def->seeds * GS_TM_COUNT + GS_TM_AMP_P] = amp[1];
            }
    }
    if (!s) {
        for (size_t v = 0; v < n; v++) {
            gs_tradeoff_row *r = &rows[v];
            memset(r, 0, sizeof *r);
            snprintf(r->key, sizeof r->key, "%s", knob->key);
            snprintf(r->value_text, sizeof r->value_text, "%s", knob->values[v]);
            r->is_reference = (int)v == ref;
            r->failed = st[v].failed;
            snprintf(r->message, sizeof r->message, "%s", st[v].message);
            fill_row(r, &st[v], &st[ref], def->seeds, samples, def->measures);
            if (st[ref].failed && !r->failed) {
                r->failed = 1;
                snprintf(r->message, sizeof r->message, "the reference setting failed");
            }
        }
        mark_pareto(rows, n, def->tol);
    }
    for (size_t v = 0; v < n; v++) {
        free_setting(&st[v]);
        free(sig[v]);
    }
    free(st);
    free(sig);
    if (video_dir[0])
        rmdir(video_dir);
    return s;
}

gs_status gs_tradeoff_run(const char *preset, char *const *overrides, size_t n_overrides,
                          const gs_tradeoff_def *def_in, gs_tradeoff_result *out)
{
    memset(out, 0, sizeof *out);
    gs_tradeoff_def def = *def_in;
    if (def.seeds < 1 || !(def.duration > 0) || !(def.tol >= 0))
        return gs_error(GS_ERR_INVALID, "tradeoff: seeds >= 1, duration > 0 and tol >= 0");
    if (def.knob_count == 0) {
        gs_scene scene;
        gs_status s = gs_scene_load(preset, overrides, n_overrides, &scene);
        if (s)
            return s;
        gs_tradeoff_default_knobs(&scene, &def);
    }
    size_t total = 0;
    for (size_t k = 0; k < def.knob_count; k++)
        total += def.knobs[k].count;
    out->rows = calloc(total, sizeof *out->rows);
    if (!out->rows)
        return gs_error(GS_ERR_NOMEM, "tradeoff: cannot allocate the result");
    out->tol = def.tol;
    out->seeds = def.seeds;
    out->duration = def.duration;
    for (size_t k = 0; k < def.knob_count; k++) {
        gs_status s =
            run_knob(preset, overrides, n_overrides, &def.knobs[k], &def, out->rows + out->count);
        if (s) {
            gs_tradeoff_result_free(out);
            return s;
        }
        for (size_t v = 0; v < def.knobs[k].count; v++)
            out->rows[out->count + v].knob = k;
        out->count += def.knobs[k].count;
    }
    return GS_OK;
}

void gs_tradeoff_result_free(gs_tradeoff_result *res)
{
    free(res->rows);
    memset(res, 0, sizeof *res);
}
