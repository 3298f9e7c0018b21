/* granseg tradeoff, the reporting part: the table, tradeoff.csv and the error/cost plot, a
   panel per knob drawn through io's plots (plot.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "granseg/atomic_file.h"
#include "granseg/plot.h"
#include "granseg/tradeoff.h"

/* "+1.2e-03 ± 4e-04", "n/a", or "0" for the reference; '~' marks a difference within two
   error bars (not resolved from the noise). */
static void format_error(char *buf, size_t size, double e, double bar)
{
    if (!isfinite(e)) {
        snprintf(buf, size, "n/a");
        return;
    }
    int noise = isfinite(bar) && fabs(e) <= 2 * bar && e != 0;
    if (isfinite(bar) && bar > 0)
        snprintf(buf, size, "%s%+.1e±%.0e", noise ? "~" : "", e, bar);
    else
        snprintf(buf, size, "%+.1e", e);
}

/* PSNR of an RMS difference given as a fraction of full scale; identical frames read as
   infinite. */
static double psnr_db(double rms)
{
    return isnan(rms) ? NAN : rms > 0 ? -20 * log10(rms) : INFINITY;
}

void gs_tradeoff_print(const gs_tradeoff_result *res, FILE *out)
{
    static const int shown[] = {GS_TM_TEMP_C,   GS_TM_TEMP_P,    GS_TM_COLLISIONS,
                                GS_TM_MSW_LATE, GS_TM_AREA_LATE, GS_TM_MSW_RMS,
                                GS_TM_AREA_RMS, GS_TM_AMP_C,     GS_TM_AMP_P};
    fprintf(out,
            "tradeoff: %ld seed(s) of %g simulated s per setting; errors relative to the "
            "reference (R), paired by seed, ± one standard error; ~: within 2 errors of 0 "
            "(noise); rms: excess over the noise floor\n",
            res->seeds, res->duration);
    size_t prev_knob = (size_t)-1;
    for (size_t i = 0; i < res->count; i++) {
        const gs_tradeoff_row *r = &res->rows[i];
        if (r->knob != prev_knob) {
            prev_knob = r->knob;
            fprintf(out, "\n%s\n%-14s %8s %8s %8s %8s %9s %7s %7s", r->key, "value", "wall_s",
                    "cpu_s", "meas_s", "speedup", "events/s", "T_c/b", "T_p/b");
            for (size_t m = 0; m < sizeof shown / sizeof shown[0]; m++)
                fprintf(out, " %17s", gs_tradeoff_metric_names[shown[m]]);
            fprintf(out, " %9s %9s %s\n", "amp_c/an", "amp_p/an", "flags");
        }
        double ref_cpu = NAN;
        for (size_t j = 0; j < res->count; j++)
            if (res->rows[j].knob == r->knob && res->rows[j].is_reference)
                ref_cpu = res->rows[j].cpu;
        fprintf(out, "%-14s %8.3f %8.3f %8.3f %8.2f %9.3g %7.4f %7.4f", r->value_text, r->wall,
                r->cpu, r->measure_cpu, r->cpu > 0 ? ref_cpu / r->cpu : NAN, r->events_per_s,
                r->value[GS_TM_TEMP_C], r->value[GS_TM_TEMP_P]);
        for (size_t m = 0; m < sizeof shown / sizeof shown[0]; m++) {
            char buf[48];
            format_error(buf, sizeof buf, r->error[shown[m]], r->error_bar[shown[m]]);
            fprintf(out, " %17s", buf);
        }
        fprintf(out, " %+9.1e %+9.1e %s%s%s%s%s%s\n", r->analytic[GS_TM_AMP_C],
                r->analytic[GS_TM_AMP_P], r->is_reference ? "R" : "", r->pareto ? " pareto" : "",
                r->within_tol ? " tol" : "", r->noise_limited && !r->is_reference ? " noise" : "",
                r->failed ? " FAILED: " : "", r->failed ? r->message : "");
        if (isfinite(r->bytes_per_frame) && !r->failed) {
            /* video: decoded frames against the reference's decoded ones, and against what
               was drawn */
            char vs_ref[48];
            if (r->is_reference)
                snprintf(vs_ref, sizeof vs_ref, "the reference");
            else
                snprintf(vs_ref, sizeof vs_ref, "PSNR %.1f dB against the reference",
                         psnr_db(r->value[GS_TM_IMAGE]));
            fprintf(out, "%-14s video: %s, %.1f dB against the drawn frames, %.0f bytes/frame\n",
                    "", vs_ref, psnr_db(r->analytic[GS_TM_IMAGE]), r->bytes_per_frame);
        } else if (isfinite(r->value[GS_TM_IMAGE]) && r->is_reference)
            fprintf(out, "%-14s frames: the reference\n", "");
        else if (isfinite(r->value[GS_TM_IMAGE]))
            fprintf(out, "%-14s frames: rms difference %.2e of full scale (PSNR %.1f dB)\n", "",
                    r->value[GS_TM_IMAGE], -20 * log10(r->value[GS_TM_IMAGE]));
    }
    fprintf(out, "\ncheapest settings within tol %g%% (every counted error <= tol):\n",
            100 * res->tol);
    prev_knob = (size_t)-1;
    for (size_t i = 0; i < res->count; i++) {
        if (res->rows[i].knob == prev_knob)
            continue;
        prev_knob = res->rows[i].knob;
        const gs_tradeoff_row *best = NULL, *ref = NULL;
        for (size_t j = i; j < res->count && res->rows[j].knob == prev_knob; j++) {
            const gs_tradeoff_row *r = &res->rows[j];
            if (r->is_reference)
                ref = r;
            if (r->within_tol && (!best || r->cpu < best->cpu))
                best = r;
        }
        if (best)
            fprintf(out,
                    "  %s = %s: %.3f CPU s per run (%.2fx the reference's speed), worst "
                    "error %.2e\n",
                    best->key, best->value_text, best->cpu, ref ? ref->cpu / best->cpu : NAN,
                    best->worst);
        else
            fprintf(out, "  %s: none (the reference failed)\n", res->rows[i].key);
        /* measure by measure, since one sensitive measure (often the collision rate) decides
           the line above: the cheapest setting whose error in that measure is within tol, '?'
           where its error bar is wider than tol */
        fprintf(out, "    per measure:");
        for (int m = 0; m < GS_TM_COUNT; m++) {
            const gs_tradeoff_row *bm = NULL;
            int any = 0;
            for (size_t j = i; j < res->count && res->rows[j].knob == prev_knob; j++) {
                const gs_tradeoff_row *r = &res->rows[j];
                if (r->failed || !isfinite(r->error[m]))
                    continue;
                any = 1;
                if (fabs(r->error[m]) <= res->tol && (!bm || r->cpu < bm->cpu))
                    bm = r;
            }
            if (!any || !bm)
                continue;
            int unsure = isfinite(bm->error_bar[m]) && bm->error_bar[m] > res->tol;
            fprintf(out, " %s %s%s (%.2fx)", gs_tradeoff_metric_names[m], bm->value_text,
                    unsure ? "?" : "", ref ? ref->cpu / bm->cpu : NAN);
        }
        fprintf(out, "\n");
        /* settings that the noise cannot tell from the reference but whose error bars are wider
           than tol: the run cannot certify them either way */
        const gs_tradeoff_row *cheap = NULL;
        for (size_t j = i; j < res->count && res->rows[j].knob == prev_knob; j++) {
            const gs_tradeoff_row *r = &res->rows[j];
            if (!r->failed && !r->within_tol && r->noise_limited && (!cheap || r->cpu < cheap->cpu))
                cheap = r;
        }
        if (cheap && (!best || cheap->cpu < best->cpu))
            fprintf(out,
                    "    (%s = %s, %.2fx faster, differs by less than its noise, which is "
                    "wider than tol: more seeds or a longer run would decide)\n",
                    cheap->key, cheap->value_text, ref ? ref->cpu / cheap->cpu : NAN);
    }
}

gs_status gs_tradeoff_write_csv(const gs_tradeoff_result *res, const char *path)
{
    gs_atomic_file *af = NULL;
    gs_status s = gs_atomic_open(path, &af);
    if (s)
        return s;
    FILE *f = gs_atomic_stream(af);
    fprintf(f, "knob,value,reference,failed,seeds,duration,wall_s,cpu_s,measure_cpu_s,events,"
               "events_per_s");
    for (int m = 0; m < GS_TM_COUNT; m++)
        fprintf(f, ",%s,%s_error,%s_error_bar,%s_analytic", gs_tradeoff_metric_names[m],
                gs_tradeoff_metric_names[m], gs_tradeoff_metric_names[m],
                gs_tradeoff_metric_names[m]);
    fprintf(f, ",worst_error,noise_limited,pareto,within_tol,bytes_per_frame,psnr_db,"
               "psnr_drawn_db\n");
    for (size_t i = 0; i < res->count; i++) {
        const gs_tradeoff_row *r = &res->rows[i];
        fprintf(f, "%s,%s,%d,%d,%ld,%.17g,%.6g,%.6g,%.6g,%.17g,%.6g", r->key, r->value_text,
                r->is_reference, r->failed, res->seeds, res->duration, r->wall, r->cpu,
                r->measure_cpu, r->events, r->events_per_s);
        for (int m = 0; m < GS_TM_COUNT; m++)
            fprintf(f, ",%.9g,%.6g,%.6g,%.6g", r->value[m], r->error[m], r->error_bar[m],
                    r->analytic[m]);
        fprintf(f, ",%.6g,%d,%d,%d,%.6g,%.4g,%.4g\n", r->worst, r->noise_limited, r->pareto,
                r->within_tol, r->bytes_per_frame, psnr_db(r->value[GS_TM_IMAGE]),
                psnr_db(r->analytic[GS_TM_IMAGE]));
    }
    return gs_atomic_commit(af);
}

/* The error axis is logarithmic: a zero error (the reference) is drawn at the floor. */
#define ERROR_FLOOR 1e-5

/* One knob's panel: every successful setting's cost and worst error with its error bar, and
   the Pareto front joined in order of cost. */
typedef struct knob_plot {
    double cpu[GS_TRADEOFF_MAX_VALUES], err[GS_TRADEOFF_MAX_VALUES];
    double lo[GS_TRADEOFF_MAX_VALUES], hi[GS_TRADEOFF_MAX_VALUES];
    double front_cpu[GS_TRADEOFF_MAX_VALUES], front_err[GS_TRADEOFF_MAX_VALUES];
    const char *labels[GS_TRADEOFF_MAX_VALUES];
    gs_plot_curve curves[2];
} knob_plot;

/* Fills `kp` and `panel` with knob k's settings. */
static void knob_panel(const gs_tradeoff_result *res, size_t k, knob_plot *kp, gs_plot_panel *panel)
{
    const char *key = "";
    int pareto[GS_TRADEOFF_MAX_VALUES];
    double front_key[GS_TRADEOFF_MAX_VALUES];
    int n = 0, np = 0;
    for (size_t i = 0; i < res->count && n < GS_TRADEOFF_MAX_VALUES; i++) {
        const gs_tradeoff_row *r = &res->rows[i];
        if (r->knob != k || r->failed || !(r->cpu > 0))
            continue;
        key = r->key;
        double bar = 0;
        for (int m = 0; m < GS_TM_COUNT; m++)
            if (isfinite(r->error[m]) && fabs(r->error[m]) == r->worst && isfinite(r->error_bar[m]))
                bar = r->error_bar[m];
        kp->cpu[n] = r->cpu;
        kp->err[n] = fmax(r->worst, ERROR_FLOOR);
        kp->lo[n] = fmax(r->worst - bar, ERROR_FLOOR);
        kp->hi[n] = fmax(r->worst + bar, ERROR_FLOOR);
        pareto[n] = r->pareto;
        kp->labels[n] = r->value_text;
        n++;
    }
    /* the Pareto front in order of cost, as the axis places it (log10) */
    for (int i = 0; i < n; i++)
        if (pareto[i]) {
            double at_key = log10(kp->cpu[i]);
            int at = np++;
            while (at > 0 && front_key[at - 1] > at_key) {
                front_key[at] = front_key[at - 1];
                kp->front_cpu[at] = kp->front_cpu[at - 1];
                kp->front_err[at] = kp->front_err[at - 1];
                at--;
            }
            front_key[at] = at_key;
            kp->front_cpu[at] = kp->cpu[i];
            kp->front_err[at] = kp->err[i];
        }
    kp->curves[0] = (gs_plot_curve){.n = (size_t)n,
                                    .x = kp->cpu,
                                    .y = kp->err,
                                    .lo = kp->lo,
                                    .hi = kp->hi,
                                    .points = 1,
                                    .colour = GS_PLOT_RGB(31, 119, 180),
                                    .bar_colour = GS_PLOT_RGB(140, 140, 140),
                                    .bars_under = 1,
                                    .text = kp->labels};
    kp->curves[1] = (gs_plot_curve){.n = (size_t)np,
                                    .x = kp->front_cpu,
                                    .y = kp->front_err,
                                    .points = 1,
                                    .line = np > 1,
                                    .symbol = GS_SYMBOL_CIRCLE,
                                    .colour = GS_PLOT_RGB(230, 120, 20),
                                    .width = 2};
    gs_plot_def def = gs_plot_def_default();
    def.title = key;
    def.x_label = "CPU s per run";
    def.y_label = "worst |relative error|";
    def.log_x = def.log_y = 1;
    def.char_scale = 1;
    def.text_scale = 0.7;
    def.text_raise = 0.12; /* decades */
    *panel = (gs_plot_panel){.def = def, .message = "no successful setting"};
    if (n == 0)
        return;
    panel->curves = kp->curves;
    panel->n_curves = 2;
    /* whole decades of cost, so that the logarithmic axis always carries a labelled tick; the
       error axis from below the floor to above the highest bar */
    double x0 = log10(kp->cpu[0]), x1 = x0, y1 = log10(kp->err[0]);
    for (int i = 0; i < n; i++) {
        x0 = fmin(x0, log10(kp->cpu[i]));
        x1 = fmax(x1, log10(kp->cpu[i]));
        y1 = fmax(y1, log10(kp->hi[i]));
    }
    panel->def.x_range[0] = floor(x0 - 0.05);
    panel->def.x_range[1] = ceil(x1 + 0.05);
    panel->def.y_range[0] = log10(ERROR_FLOOR) - 0.2;
    panel->def.y_range[1] = y1 + 0.3;
}

gs_status gs_tradeoff_plot(const gs_tradeoff_result *res, const char *path)
{
    size_t knobs = 0;
    for (size_t i = 0; i < res->count; i++)
        if (res->rows[i].knob + 1 > knobs)
            knobs = res->rows[i].knob + 1;
    if (knobs == 0)
        return gs_error(GS_ERR_INVALID, "tradeoff plot: no settings");
    knob_plot *kp = calloc(knobs, sizeof *kp);
    gs_plot_panel *panels = calloc(knobs, sizeof *panels);
    gs_status s = GS_OK;
    if (!kp || !panels)
        s = gs_error(GS_ERR_NOMEM, "tradeoff plot: %zu knobs", knobs);
    for (size_t k = 0; !s && k < knobs; k++)
        knob_panel(res, k, &kp[k], &panels[k]);
    /* one panel for one knob, else two columns of as many rows as the knobs fill */
    if (!s)
        s = gs_plot_write_panels(panels, knobs, 2, 640, 420, path);
    free(panels);
    free(kp);
    return s;
}
