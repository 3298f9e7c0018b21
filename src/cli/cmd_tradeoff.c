/* granseg tradeoff: cost and error of each setting of each knob, on the user's own scene. */
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"
#include "granseg/clock.h"
#include "granseg/fs_util.h"
#include "granseg/path.h"
#include "granseg/report.h"
#include "granseg/tradeoff.h"

enum { T_KNOB, T_SEEDS, T_DURATION, T_TOL, T_MEASURES, T_SAMPLE_INTERVAL };
static const gs_cli_option tradeoff_options[] = {
    {"--knob", NULL, "section.key=V1,V2,...",
     "a knob and its values (repeatable); a value ending in '*' is the reference, otherwise\n"
     "the most accurate one is. Keys joined by '+' move together:\n"
     "method.integrator+method.update_fraction=exact+0.0025*,paper+0.01,sweep+0.05"},
    {"--seeds", NULL, "N", "seeds per setting, 1 to 1000 (default 3): the error bars"},
    {"--duration", NULL, "T", "simulated seconds per run (default 1)"},
    {"--tol", NULL, "X",
     "the error within which a setting counts as good enough, a fraction or\n"
     "a percentage (default 1%)"},
    {"--measures", NULL, "M1,M2,...",
     "the measures that count for the worst error, the Pareto front and --tol (default all:\n"
     "temp_c, temp_p, collision_rate, msw_late, area_late, msw_rms, area_rms,\n"
     "amplitude_c, amplitude_p, image)"},
    {"--sample-interval", NULL, "S",
     "simulated seconds between the samples compared (default: T / 40)"},
};

const gs_cli_command gs_cli_tradeoff_command = {
    .name = "tradeoff",
    .synopsis = "PRESET [--knob section.key=V1,V2,...]... [--seeds N] [--duration T] [--tol X]\n"
                "PRESET ... [--measures M1,M2,...] [--sample-interval S]\n"
                "PRESET ... [--set section.key=value]... [--out DIR] [--quiet]",
    .description =
        "Runs the scene at every value of each knob with N seeds of T simulated seconds, and\n"
        "prints the cost (wall and CPU s, events/s) and the error against the reference with\n"
        "seed-to-seed error bars: temperatures / bath (temp_c, temp_p: fluctuation kinetic\n"
        "energy per particle over the bath's), collision rate, late MSW and available area,\n"
        "their series (RMS), lone-particle amplitudes (also against A/sqrt(1+w^2 tau^2)).\n"
        "Without --knob: update_fraction 0.0025..0.2, integrator (exact, paper, sweep),\n"
        "tc 1e-6..1e-3, msw.pixel,\n"
        "msw.blur, render.supersample for image scenes, and video.crf and video.preset for\n"
        "movies (frames encoded, decoded back and compared: PSNR, bytes per frame). Writes\n"
        "DIR/tradeoff.csv and DIR/tradeoff.png and prints the cheapest setting of each knob\n"
        "whose every error is within --tol.",
    GS_CLI_OPTIONS(tradeoff_options),
    .set_help = "overrides one preset key in every run (repeatable)",
    .out_help = "where tradeoff.csv and tradeoff.png go (default output/<preset name>-tradeoff)",
    .quiet_help = "no progress lines on stderr; the table on stdout and errors are still printed",
    .min_positional = 1,
    .max_positional = 1,
    .exit_codes =
        GS_CLI_EXIT_OK GS_CLI_EXIT_FAILED GS_CLI_EXIT_USAGE " (a bad --knob or --measures "
                                                            "included)",
};

int gs_cli_tradeoff(int argc, char **argv)
{
    double wall0 = gs_wall_seconds();
    gs_tradeoff_def def = gs_tradeoff_def_default();
    gs_cli_args args;
    int rc = gs_cli_parse(&gs_cli_tradeoff_command, argc, argv, &args);
    const char *preset = rc ? NULL : args.positional[0], *out = args.out;
    double v;
    for (size_t i = 0; !rc && i < args.n_matches; i++) {
        const gs_cli_match *m = &args.matches[i];
        const char *name = gs_cli_tradeoff_command.options[m->option].name;
        rc = GS_EXIT_USAGE;
        switch (m->option) {
        case T_KNOB:
            if (def.knob_count == GS_TRADEOFF_MAX_KNOBS) {
                fprintf(stderr, "granseg tradeoff: at most %d knobs\n", GS_TRADEOFF_MAX_KNOBS);
                break;
            }
            if (gs_tradeoff_knob_parse(m->value, &def.knobs[def.knob_count]) != GS_OK) {
                fprintf(stderr, "granseg tradeoff: %s\n", gs_last_error());
                break;
            }
            def.knob_count++;
            rc = 0;
            break;
        case T_SEEDS: {
            long seeds;
            if (gs_cli_parse_long("tradeoff", name, m->value, 1, 1000, &seeds)) {
                def.seeds = seeds;
                rc = 0;
            }
            break;
        }
        case T_DURATION:
            if (gs_cli_parse_double("tradeoff", name, m->value, 1e-9, 1e9, 0, &v)) {
                def.duration = v;
                rc = 0;
            }
            break;
        case T_TOL:
            if (gs_cli_parse_double("tradeoff", name, m->value, 0, 1e9, 1, &v)) {
                def.tol = v;
                rc = 0;
            }
            break;
        case T_MEASURES:
            if (gs_tradeoff_measures_parse(m->value, &def.measures) != GS_OK)
                fprintf(stderr, "granseg tradeoff: %s\n", gs_last_error());
            else
                rc = 0;
            break;
        default:
            if (gs_cli_parse_double("tradeoff", name, m->value, 1e-9, 1e9, 0, &v)) {
                def.sample_interval = v;
                rc = 0;
            }
        }
    }
    if (args.quiet)
        def.progress = 0;
    if (rc)
        goto done;
    char dir[PATH_MAX], path[PATH_MAX];
    if (!out) {
        const char *base = strrchr(preset, '/');
        base = base ? base + 1 : preset;
        size_t len = strlen(base);
        if (len > 4 && strcmp(base + len - 4, ".ini") == 0)
            len -= 4;
        if (gs_path_format(dir, sizeof dir, "output/%.*s-tradeoff", (int)len, base)) {
            fprintf(stderr, "granseg tradeoff: %s\n", gs_last_error());
            rc = GS_EXIT_USAGE;
            goto done;
        }
        out = dir;
    }
    gs_tradeoff_result res;
    gs_status s = gs_tradeoff_run(preset, args.sets, args.n_sets, &def, &res);
    if (s) {
        fprintf(stderr, "granseg tradeoff: %s: %s\n", gs_status_name(s), gs_last_error());
        rc = s == GS_ERR_INVALID || s == GS_ERR_PARSE ? GS_EXIT_USAGE : GS_EXIT_FAILED;
        goto done;
    }
    gs_tradeoff_print(&res, stdout);
    s = gs_fs_mkdir_p(out);
    if (!s)
        s = gs_path_join(path, sizeof path, out, "tradeoff.csv");
    if (!s)
        s = gs_tradeoff_write_csv(&res, path);
    if (!s)
        s = gs_path_join(path, sizeof path, out, "tradeoff.png");
    if (!s)
        s = gs_tradeoff_plot(&res, path);
    gs_tradeoff_result_free(&res);
    gs_provenance prov;
    gs_provenance_measure("tradeoff", gs_wall_seconds() - wall0, &prov);
    if (!s)
        s = gs_provenance_write(out, &prov);
    if (!s)
        s = gs_report_write(out);
    if (s) {
        fprintf(stderr, "granseg tradeoff: %s: %s\n", gs_status_name(s), gs_last_error());
        rc = GS_EXIT_FAILED;
        goto done;
    }
    if (!args.quiet)
        fprintf(stderr, "granseg tradeoff: wrote %s/tradeoff.csv and %s/tradeoff.png\n", out, out);
    rc = GS_EXIT_OK;
done:
    gs_cli_args_free(&args);
    return rc < 0 ? GS_EXIT_OK : rc;
}
