/* granseg tradeoff: cost and error of each setting of each knob, on the user's own scene. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"
#include "granseg/fs_util.h"
#include "granseg/tradeoff.h"

static void usage(FILE *out)
{
    fprintf(out,
            "usage: granseg tradeoff PRESET [--knob section.key=V1,V2,...]... [--seeds N]\n"
            "                        [--duration T] [--tol 1%%] [--measures M1,M2,...]\n"
            "                        [--sample-interval S]\n"
            "                        [--set section.key=value]... [--out DIR] [--quiet]\n\n"
            "Runs the scene at every value of each knob (a value ending in '*' is the\n"
            "reference; otherwise the most accurate one: finest update_fraction, tc and pixel,\n"
            "the exact integrator, the most supersampling, the lowest video.crf, the slowest\n"
            "video.preset) with N seeds (default 3) of T\n"
            "simulated seconds (default 1), and prints cost (wall and CPU s, events/s) and\n"
            "error against the reference with seed-to-seed error bars: temperatures / bath,\n"
            "collision rate, late MSW and available area, their series (RMS), lone-particle\n"
            "amplitudes (also against A/sqrt(1+w^2 tau^2)). Without --knob: update_fraction\n"
            "0.0025..0.2, integrator (exact, paper, sweep), tc 1e-6..1e-3, msw.pixel,\n"
            "msw.blur,\n"
            "render.supersample for image scenes, and video.crf and video.preset for movies\n"
            "(frames encoded, decoded back and compared: PSNR, bytes per frame).\n"
            "Writes DIR/tradeoff.csv and\n"
            "DIR/tradeoff.png (default output/<preset>-tradeoff) and prints the cheapest\n"
            "setting of each knob whose every error is within --tol. --measures picks the\n"
            "measures that count for the worst error, the Pareto front and --tol (default all:\n"
            "temp_c, temp_p, collision_rate, msw_late, area_late, msw_rms, area_rms,\n"
            "amplitude_c, amplitude_p, image). A compound knob sets several keys per value\n"
            "against one reference, e.g. --knob \"method.integrator+method.update_fraction=\n"
            "exact+0.0025*,paper+0.01,sweep+0.05\".\n");
}

static int parse_number(const char *text, double *out, int percent_ok)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text || errno)
        return 0;
    if (percent_ok && *end == '%') {
        v /= 100;
        end++;
    }
    if (*end)
        return 0;
    *out = v;
    return 1;
}

int gs_cli_tradeoff(int argc, char **argv)
{
    gs_tradeoff_def def = gs_tradeoff_def_default();
    const char *preset = NULL, *out = NULL;
    char **overrides = calloc((size_t)argc, sizeof *overrides);
    size_t n_ov = 0;
    int rc = 2;
    if (!overrides)
        return 1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *next = i + 1 < argc ? argv[i + 1] : NULL;
        double v;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            rc = 0;
            goto done;
        } else if (strcmp(a, "--knob") == 0 && next) {
            if (def.knob_count == GS_TRADEOFF_MAX_KNOBS) {
                fprintf(stderr, "granseg tradeoff: at most %d knobs\n", GS_TRADEOFF_MAX_KNOBS);
                goto done;
            }
            if (gs_tradeoff_knob_parse(next, &def.knobs[def.knob_count]) != GS_OK) {
                fprintf(stderr, "granseg tradeoff: %s\n", gs_last_error());
                goto done;
            }
            def.knob_count++;
            i++;
        } else if (strcmp(a, "--seeds") == 0 && next && parse_number(next, &v, 0) && v >= 1 &&
                   v <= 1000) {
            def.seeds = (long)v;
            i++;
        } else if (strcmp(a, "--duration") == 0 && next && parse_number(next, &v, 0) && v > 0) {
            def.duration = v;
            i++;
        } else if (strcmp(a, "--sample-interval") == 0 && next && parse_number(next, &v, 0) &&
                   v > 0) {
            def.sample_interval = v;
            i++;
        } else if (strcmp(a, "--tol") == 0 && next && parse_number(next, &v, 1) && v >= 0) {
            def.tol = v;
            i++;
        } else if (strcmp(a, "--measures") == 0 && next) {
            if (gs_tradeoff_measures_parse(next, &def.measures) != GS_OK) {
                fprintf(stderr, "granseg tradeoff: %s\n", gs_last_error());
                goto done;
            }
            i++;
        } else if (strcmp(a, "--set") == 0 && next) {
            overrides[n_ov++] = argv[++i];
        } else if (strcmp(a, "--out") == 0 && next) {
            out = argv[++i];
        } else if (strcmp(a, "--quiet") == 0) {
            def.progress = 0;
        } else if (a[0] != '-' && !preset) {
            preset = a;
        } else {
            fprintf(stderr, "granseg tradeoff: unexpected or invalid argument '%s'\n", a);
            usage(stderr);
            goto done;
        }
    }
    if (!preset) {
        usage(stderr);
        goto done;
    }
    char dir[4096], path[4200];
    if (!out) {
        const char *base = strrchr(preset, '/');
        base = base ? base + 1 : preset;
        size_t len = strlen(base);
        if (len > 4 && strcmp(base + len - 4, ".ini") == 0)
            len -= 4;
        snprintf(dir, sizeof dir, "output/%.*s-tradeoff", (int)len, base);
        out = dir;
    }
    gs_tradeoff_result res;
    gs_status s = gs_tradeoff_run(preset, overrides, n_ov, &def, &res);
    if (s) {
        fprintf(stderr, "granseg tradeoff: %s: %s\n", gs_status_name(s), gs_last_error());
        rc = s == GS_ERR_INVALID || s == GS_ERR_PARSE ? 2 : 1;
        goto done;
    }
    gs_tradeoff_print(&res, stdout);
    s = gs_fs_mkdir_p(out);
    if (!s) {
        snprintf(path, sizeof path, "%s/tradeoff.csv", out);
        s = gs_tradeoff_write_csv(&res, path);
    }
    if (!s) {
        snprintf(path, sizeof path, "%s/tradeoff.png", out);
        s = gs_tradeoff_plot(&res, path);
    }
    gs_tradeoff_result_free(&res);
    if (s) {
        fprintf(stderr, "granseg tradeoff: %s: %s\n", gs_status_name(s), gs_last_error());
        rc = 1;
        goto done;
    }
    fprintf(stderr, "granseg tradeoff: wrote %s/tradeoff.csv and %s/tradeoff.png\n", out, out);
    rc = 0;
done:
    free(overrides);
    return rc;
}
