/* granseg tradeoff: knob parsing, references, paired errors, shared simulations for analysis
   knobs, failing settings, and the CSV and plot it writes. */
#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "granseg/image.h"
#include "granseg/png_writer.h"
#include "granseg/tradeoff.h"

/* LeakSanitizer: the plot test goes through PLplot's cairo driver, loaded with libltdl, which
   draws text through fontconfig; those keep caches for the life of the process. Only stacks
   through them are exempt. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void)
{
    return "leak:libfontconfig.so\nleak:libltdl.so\nleak:libplplot.so\n";
}

static char dir[64];
static char preset[128];

/* A ninth of the quarter tray (44 c's, 244 p's, C = 0.669): a 0.2 s run takes a few tenths of
   a second. Every other key keeps the code defaults, which are the paper's. */
static int make_preset(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/gs_tradeoff_XXXXXX");
    if (!mkdtemp(dir))
        return -1;
    snprintf(preset, sizeof preset, "%s/small.ini", dir);
    FILE *f = fopen(preset, "w");
    if (!f)
        return -1;
    fprintf(f, "[system]\nlx = 0.03\nly = 0.015\nn_c = 44\nn_p = 244\n[run]\nseed = 5\n");
    fclose(f);
    return 0;
}

static int remove_preset(void **state)
{
    (void)state;
    char cmd[160];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    return system(cmd) == 0 ? 0 : -1;
}

static void knob_parse_reads_values_reference_and_errors(void **state)
{
    (void)state;
    gs_tradeoff_knob k;
    assert_int_equal(gs_tradeoff_knob_parse("method.tc=1e-6,5e-5*,1e-3", &k), GS_OK);
    assert_string_equal(k.key, "method.tc");
    assert_int_equal(k.count, 3);
    assert_string_equal(k.values[1], "5e-5");
    assert_int_equal(k.reference, 1);
    assert_int_equal(gs_tradeoff_knob_parse("method.integrator+method.update_fraction="
                                            "exact+0.0025,paper+0.01",
                                            &k),
                     GS_OK);
    assert_int_equal(k.count, 2);
    assert_string_equal(k.values[1], "paper+0.01");
    assert_int_equal(k.reference, -1);
    assert_int_equal(gs_tradeoff_knob_parse("method.tc", &k), GS_ERR_INVALID);
    assert_int_equal(gs_tradeoff_knob_parse("tc=1,2", &k), GS_ERR_INVALID);
    assert_int_equal(gs_tradeoff_knob_parse("method.tc=1e-5", &k), GS_ERR_INVALID);
    assert_int_equal(gs_tradeoff_knob_parse("method.tc=1e-5,,2", &k), GS_ERR_INVALID);
    unsigned m;
    assert_int_equal(gs_tradeoff_measures_parse("temp_p,msw_late", &m), GS_OK);
    assert_int_equal(m, (1u << GS_TM_TEMP_P) | (1u << GS_TM_MSW_LATE));
    assert_int_equal(gs_tradeoff_measures_parse("temp_p,nonsense", &m), GS_ERR_INVALID);
}

static void default_ladders_cover_the_issue_knobs(void **state)
{
    (void)state;
    gs_scene scene;
    assert_int_equal(gs_scene_load(preset, NULL, 0, &scene), GS_OK);
    gs_tradeoff_def def = gs_tradeoff_def_default();
    gs_tradeoff_default_knobs(&scene, &def);
    assert_int_equal(def.knob_count, 5);
    assert_string_equal(def.knobs[0].key, "method.update_fraction");
    assert_string_equal(def.knobs[0].values[0], "0.0025");
    assert_string_equal(def.knobs[0].values[def.knobs[0].count - 1], "0.2");
    assert_string_equal(def.knobs[1].key, "method.integrator");
    assert_int_equal(def.knobs[1].count, 3);
    assert_string_equal(def.knobs[1].values[2], "sweep");
    assert_string_equal(def.knobs[2].key, "method.tc");
    assert_string_equal(def.knobs[4].key, "msw.blur");
    assert_int_equal(def.knobs[4].reference, 2);
    scene.output.products |= GS_PRODUCT_MOVIE;
    gs_tradeoff_default_knobs(&scene, &def);
    assert_int_equal(def.knob_count, 8);
    assert_string_equal(def.knobs[5].key, "render.supersample");
    assert_string_equal(def.knobs[6].key, "video.crf");
    assert_string_equal(def.knobs[6].values[0], "0");
    assert_string_equal(def.knobs[7].key, "video.preset");
    /* ffv1 is lossless: no video ladder */
    scene.video.codec = GS_CODEC_FFV1;
    gs_tradeoff_default_knobs(&scene, &def);
    assert_int_equal(def.knob_count, 6);
}

static const gs_tradeoff_row *row_of(const gs_tradeoff_result *r, const char *value)
{
    for (size_t i = 0; i < r->count; i++)
        if (strcmp(r->rows[i].value_text, value) == 0)
            return &r->rows[i];
    fail_msg("no row %s", value);
    return NULL;
}

/* An analysis-only knob shares the simulation: every dynamical error is exactly 0, and the
   MSW (whose definition the knob changes) differs. */
static void analysis_knob_shares_the_simulation(void **state)
{
    (void)state;
    gs_tradeoff_def def = gs_tradeoff_def_default();
    def.seeds = 2;
    def.duration = 0.2;
    def.progress = 0;
    assert_int_equal(gs_tradeoff_knob_parse("msw.pixel=3.75e-4,1.5e-3", &def.knobs[0]), GS_OK);
    def.knob_count = 1;
    gs_tradeoff_result res;
    assert_int_equal(gs_tradeoff_run(preset, NULL, 0, &def, &res), GS_OK);
    assert_int_equal(res.count, 2);
    const gs_tradeoff_row *ref = row_of(&res, "3.75e-4"), *coarse = row_of(&res, "1.5e-3");
    assert_true(ref->is_reference);
    assert_false(coarse->is_reference);
    printf("pixel 1.5e-3: msw_late %+.3e +- %.1e, temp_c %.4f, events %.0f\n",
           coarse->error[GS_TM_MSW_LATE], coarse->error_bar[GS_TM_MSW_LATE],
           coarse->value[GS_TM_TEMP_C], coarse->events);
    assert_true(coarse->error[GS_TM_TEMP_C] == 0);
    assert_true(coarse->error[GS_TM_COLLISIONS] == 0);
    assert_true(coarse->error[GS_TM_AREA_LATE] == 0);
    assert_true(coarse->events == ref->events);
    assert_true(fabs(coarse->error[GS_TM_MSW_LATE]) > 1e-4);
    /* the granular temperature of a dense driven layer is well below the bath's */
    assert_true(ref->value[GS_TM_TEMP_C] > 0.05 && ref->value[GS_TM_TEMP_C] < 1);
    assert_true(ref->value[GS_TM_TEMP_P] > 0.05 && ref->value[GS_TM_TEMP_P] < 1);
    assert_true(ref->worst == 0 && ref->within_tol && ref->pareto);
    /* lone-particle amplitudes of the exact integrator at the paper's interval */
    assert_true(fabs(ref->analytic[GS_TM_AMP_C]) < 1e-3);
    assert_true(fabs(ref->analytic[GS_TM_AMP_P]) < 1e-3);
    gs_tradeoff_result_free(&res);
}

/* The update interval changes the dynamics: separate simulations, nonzero paired errors with
   finite error bars; CSV rows and a PNG come out. */
static void dynamic_knob_measures_errors_and_writes_products(void **state)
{
    (void)state;
    gs_tradeoff_def def = gs_tradeoff_def_default();
    def.seeds = 2;
    def.duration = 0.2;
    def.progress = 0;
    assert_int_equal(gs_tradeoff_knob_parse("method.update_fraction=0.2,0.01", &def.knobs[0]),
                     GS_OK);
    def.knob_count = 1;
    gs_tradeoff_result res;
    assert_int_equal(gs_tradeoff_run(preset, NULL, 0, &def, &res), GS_OK);
    const gs_tradeoff_row *ref = row_of(&res, "0.01"), *coarse = row_of(&res, "0.2");
    assert_true(ref->is_reference); /* the finest interval, though listed last */
    printf("update_fraction 0.2: cpu %.3f s vs %.3f s, collision rate %+.3e +- %.1e, amp_c "
           "vs analytic %+.2e\n",
           coarse->cpu, ref->cpu, coarse->error[GS_TM_COLLISIONS],
           coarse->error_bar[GS_TM_COLLISIONS], coarse->analytic[GS_TM_AMP_C]);
    assert_true(coarse->error[GS_TM_COLLISIONS] != 0);
    assert_true(isfinite(coarse->error_bar[GS_TM_COLLISIONS]));
    assert_true(coarse->events < ref->events); /* 20 times fewer sweeps */
    assert_true(coarse->worst > 0);
    /* the worst error counts only the selected measures: the amplitude alone is much smaller
       than the collision rate's change */
    def.measures = 1u << GS_TM_AMP_C;
    gs_tradeoff_result only;
    assert_int_equal(gs_tradeoff_run(preset, NULL, 0, &def, &only), GS_OK);
    const gs_tradeoff_row *c2 = row_of(&only, "0.2");
    printf("worst over all %.3e, over amplitude_c %.3e\n", coarse->worst, c2->worst);
    assert_true(c2->worst == fabs(c2->error[GS_TM_AMP_C]));
    assert_true(c2->worst < coarse->worst);
    gs_tradeoff_result_free(&only);
    char path[160];
    snprintf(path, sizeof path, "%s/tradeoff.csv", dir);
    assert_int_equal(gs_tradeoff_write_csv(&res, path), GS_OK);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[8192];
    int lines = 0;
    assert_non_null(fgets(line, sizeof line, f));
    assert_non_null(strstr(line, "knob,value,reference"));
    assert_non_null(strstr(line, "msw_rms_error_bar"));
    while (fgets(line, sizeof line, f))
        lines++;
    fclose(f);
    assert_int_equal(lines, 2);
    snprintf(path, sizeof path, "%s/tradeoff.png", dir);
    assert_int_equal(gs_tradeoff_plot(&res, path), GS_OK);
    f = fopen(path, "rb");
    assert_non_null(f);
    unsigned char sig[8];
    assert_int_equal(fread(sig, 1, 8, f), 8);
    fclose(f);
    assert_int_equal(sig[1], 'P');
    assert_int_equal(sig[2], 'N');
    assert_int_equal(sig[3], 'G');
    gs_tradeoff_result_free(&res);
}

/* Rows, columns of the image that hold anything but the white background. */
static void drawn_extent(const gs_image *img, int *top, int *bottom, int *left, int *right)
{
    *top = img->height, *bottom = -1, *left = img->width, *right = -1;
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++) {
            const uint8_t *px = img->pixels + ((size_t)y * img->width + x) * 4;
            if (px[0] > 240 && px[1] > 240 && px[2] > 240)
                continue;
            *top = y < *top ? y : *top;
            *bottom = y > *bottom ? y : *bottom;
            *left = x < *left ? x : *left;
            *right = x > *right ? x : *right;
        }
}

/* tradeoff.png is laid out to its knobs: one knob fills one panel, three fill two rows of two,
   and the drawing reaches into every edge's last tenth of the image (no blank half). */
static void plot_fills_its_image_for_any_number_of_knobs(void **state)
{
    (void)state;
    const size_t knob_counts[2] = {1, 3};
    const int heights[2] = {420, 840}, widths[2] = {640, 1280};
    for (int t = 0; t < 2; t++) {
        gs_tradeoff_result res = {0};
        res.count = 3 * knob_counts[t];
        res.rows = calloc(res.count, sizeof *res.rows);
        assert_non_null(res.rows);
        for (size_t i = 0; i < res.count; i++) {
            gs_tradeoff_row *r = &res.rows[i];
            r->knob = i / 3;
            snprintf(r->key, sizeof r->key, "method.knob%zu", r->knob);
            snprintf(r->value_text, sizeof r->value_text, "v%zu", i % 3);
            r->cpu = 0.5 * (double)(1 + i % 3);
            r->worst = 0.1 / (double)(1 + i % 3);
            r->pareto = 1;
            for (int m = 0; m < GS_TM_COUNT; m++)
                r->error[m] = r->error_bar[m] = NAN;
        }
        char path[128];
        snprintf(path, sizeof path, "%s/layout%d.png", dir, t);
        assert_int_equal(gs_tradeoff_plot(&res, path), GS_OK);
        gs_image img = {0};
        assert_int_equal(gs_png_read(path, &img), GS_OK);
        assert_int_equal(img.height, heights[t]);
        assert_int_equal(img.width, widths[t]);
        int top, bottom, left, right;
        drawn_extent(&img, &top, &bottom, &left, &right);
        print_message("%zu knobs: %dx%d, drawn rows %d..%d, columns %d..%d\n", knob_counts[t],
                      img.width, img.height, top, bottom, left, right);
        assert_true(top < img.height / 10 && bottom > img.height * 9 / 10);
        assert_true(left < img.width / 10 && right > img.width * 9 / 10);
        gs_image_free(&img);
        gs_tradeoff_result_free(&res);
    }
}

/* A setting whose run fails (inelastic collapse without the tc model) is reported in its row;
   the others are still measured. A compound knob sets two keys per value. */
static void failing_setting_is_reported_and_others_go_on(void **state)
{
    (void)state;
    gs_tradeoff_def def = gs_tradeoff_def_default();
    def.seeds = 1;
    def.duration = 0.1;
    def.progress = 0;
    assert_int_equal(
        gs_tradeoff_knob_parse("method.tc+restitution.pp=5e-5+0.1*,0+0.1,5e-5+0.5", &def.knobs[0]),
        GS_OK);
    def.knob_count = 1;
    gs_tradeoff_result res;
    assert_int_equal(gs_tradeoff_run(preset, NULL, 0, &def, &res), GS_OK);
    const gs_tradeoff_row *bad = row_of(&res, "0+0.1"), *other = row_of(&res, "5e-5+0.5");
    printf("%s\n", bad->message);
    assert_true(bad->failed);
    assert_non_null(strstr(bad->message, "inelastic collapse"));
    assert_false(bad->pareto);
    assert_false(other->failed);
    assert_true(isfinite(other->error[GS_TM_TEMP_P]));
    assert_true(isnan(other->error_bar[GS_TM_TEMP_P])); /* one seed: no error bar */
    gs_tradeoff_result_free(&res);
    /* a value with too few parts is an error of the whole run */
    assert_int_equal(gs_tradeoff_knob_parse("method.tc+restitution.pp=5e-5,1e-5", &def.knobs[0]),
                     GS_OK);
    assert_int_equal(gs_tradeoff_run(preset, NULL, 0, &def, &res), GS_ERR_INVALID);
}

static double psnr(double rms)
{
    return -20 * log10(rms);
}

/* Video knobs encode the same drawn frames with each setting and decode them back: a lossless
   ffv1 round trip gives the drawn bytes exactly; with x264, PSNR falls and the files shrink as
   the CRF rises, CRF 0 is the reference; the dynamics are shared, so their errors are 0; the
   slowest x264 preset is the reference and an unknown one fails in its row. */
static void video_knobs_decode_and_rank_crf_and_presets(void **state)
{
    (void)state;
    gs_tradeoff_def def = gs_tradeoff_def_default();
    def.seeds = 1;
    def.duration = 0.2; /* 40 frames */
    def.progress = 0;
    assert_int_equal(gs_tradeoff_knob_parse("video.crf=35,23,0,12", &def.knobs[0]), GS_OK);
    assert_int_equal(gs_tradeoff_knob_parse("video.codec=h264,ffv1*", &def.knobs[1]), GS_OK);
    assert_int_equal(gs_tradeoff_knob_parse("video.preset=ultrafast,medium,bogus", &def.knobs[2]),
                     GS_OK);
    def.knob_count = 3;
    char *ov[] = {"output.products=movie", "render.width=160"};
    gs_tradeoff_result res;
    assert_int_equal(gs_tradeoff_run(preset, ov, 2, &def, &res), GS_OK);
    assert_int_equal(res.count, 9);
    const gs_tradeoff_row *crf[4];
    const char *crfs[4] = {"0", "12", "23", "35"};
    for (int i = 0; i < 4; i++) {
        crf[i] = &res.rows[i == 0 ? 2 : i == 1 ? 3 : i == 2 ? 1 : 0];
        assert_string_equal(crf[i]->value_text, crfs[i]);
        assert_false(crf[i]->failed);
        printf("crf %s: %.0f bytes/frame, PSNR %.2f dB against crf 0, %.2f dB against the "
               "drawn frames, encoder %.3f CPU s\n",
               crfs[i], crf[i]->bytes_per_frame, psnr(crf[i]->value[GS_TM_IMAGE]),
               psnr(crf[i]->analytic[GS_TM_IMAGE]), crf[i]->measure_cpu);
        assert_true(crf[i]->error[GS_TM_TEMP_C] == 0 && crf[i]->error[GS_TM_MSW_LATE] == 0);
        assert_true(crf[i]->measure_cpu > 0);
    }
    assert_true(crf[0]->is_reference);
    assert_true(crf[0]->value[GS_TM_IMAGE] == 0 && crf[0]->worst == 0);
    /* x264's CRF 0 is lossless in yuv420p: what is left is the 4:2:0 chroma and rounding */
    assert_true(psnr(crf[0]->analytic[GS_TM_IMAGE]) > 35);
    for (int i = 1; i < 4; i++) {
        assert_true(crf[i]->bytes_per_frame < crf[i - 1]->bytes_per_frame);
        assert_true(crf[i]->analytic[GS_TM_IMAGE] > crf[i - 1]->analytic[GS_TM_IMAGE]);
        assert_true(crf[i]->value[GS_TM_IMAGE] > crf[i - 1]->value[GS_TM_IMAGE]);
        assert_true(crf[i]->worst == crf[i]->value[GS_TM_IMAGE]);
    }
    assert_true(psnr(crf[3]->value[GS_TM_IMAGE]) > 10 && psnr(crf[3]->value[GS_TM_IMAGE]) < 30);
    const gs_tradeoff_row *ffv1 = &res.rows[5], *h264 = &res.rows[4];
    assert_string_equal(ffv1->value_text, "ffv1");
    assert_true(ffv1->is_reference);
    assert_true(ffv1->analytic[GS_TM_IMAGE] == 0);
    assert_true(fabs(h264->value[GS_TM_IMAGE] - h264->analytic[GS_TM_IMAGE]) < 1e-12);
    assert_true(ffv1->bytes_per_frame > h264->bytes_per_frame);
    const gs_tradeoff_row *fast = &res.rows[6], *medium = &res.rows[7], *bogus = &res.rows[8];
    assert_true(medium->is_reference);
    assert_false(fast->failed || medium->failed);
    assert_true(fast->value[GS_TM_IMAGE] > 0);
    assert_true(bogus->failed);
    printf("%s\n", bogus->message);
    assert_string_equal(bogus->value_text, "bogus");
    /* refused by the preset check before any encoder opens, naming the key and the names */
    assert_non_null(strstr(bogus->message, "[video] preset: 'bogus' is not an x264 preset"));
    assert_non_null(strstr(bogus->message, "veryslow"));
    gs_tradeoff_result_free(&res);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(knob_parse_reads_values_reference_and_errors),
        cmocka_unit_test(default_ladders_cover_the_issue_knobs),
        cmocka_unit_test(analysis_knob_shares_the_simulation),
        cmocka_unit_test(dynamic_knob_measures_errors_and_writes_products),
        cmocka_unit_test(plot_fills_its_image_for_any_number_of_knobs),
        cmocka_unit_test(failing_setting_is_reported_and_others_go_on),
        cmocka_unit_test(video_knobs_decode_and_rank_crf_and_presets),
    };
    return cmocka_run_group_tests(tests, make_preset, remove_preset);
}
