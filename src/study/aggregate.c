/* Aggregation of a batch: the late-time value of each member (an exponential fit of its series,
   via the fits module), the mean and error bar of each swept value over its runs (the paper's
   two runs per compacity: the bar is half their difference, i.e. each run lies at the ends of
   the bar), and the figure; or the members' series as curves; or their rho histograms and the
   histograms' peaks. */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "granseg/aggregate.h"
#include "granseg/atomic_file.h"
#include "granseg/csv.h"
#include "granseg/fits.h"
#include "granseg/histogram.h"
#include "granseg/path.h"
#include "granseg/plot.h"
#include "granseg/preset.h"
#include "granseg/report.h"

typedef struct member_data {
    int finished;
    double x;
    double late;      /* late-time value */
    int fitted;       /* 1: exponential limit, 0: mean of the last quarter */
    double tau;       /* the fit's time constant [s] */
    gs_csv_table tab; /* series.csv, or voronoi_hist.csv */
} member_data;

static int is_done(const gs_aggregate_target *opt, const gs_member *m)
{
    char p[PATH_MAX];
    struct stat st;
    /* the caller has built a longer path in the same directory: this one fits */
    return gs_path_format(p, sizeof p, "%s/%s/.done", opt->out_dir, m->dir) == GS_OK &&
           stat(p, &st) == 0;
}

/* Which axis is the x axis: the one named by `x`, or for x = compacity the one that sets the
   particle number (n_p or compacity); -1 when none. */
static int x_axis(const gs_sweep *sw)
{
    for (size_t a = 0; a < sw->n_axes; a++) {
        const char *k = sw->axes[a].key;
        if (strcasecmp(k, sw->x) == 0)
            return (int)a;
        if (strcasecmp(sw->x, "compacity") == 0 &&
            (strcasecmp(k, "system.n_p") == 0 || strcasecmp(k, "system.compacity") == 0))
            return (int)a;
    }
    return -1;
}

static gs_status member_x(const gs_aggregate_target *opt, const gs_sweep *sw, const gs_member *m,
                          double *x)
{
    if (strcasecmp(sw->x, "compacity") == 0) {
        static gs_scene sc;
        char p[PATH_MAX];
        gs_status s = gs_path_format(p, sizeof p, "%s/%s/params.ini", opt->out_dir, m->dir);
        if (!s)
            s = gs_scene_load(p, NULL, 0, &sc);
        if (s)
            return s;
        *x = gs_sim_def_compacity(&sc.sim);
        return GS_OK;
    }
    int a = x_axis(sw);
    if (a < 0)
        return gs_error(GS_ERR_INVALID, "[sweep] x = %s names no swept key", sw->x);
    *x = strtod(sw->axes[a].values[m->value[a]], NULL) * sw->x_scale;
    return GS_OK;
}

/* Late-time value of one series: the limit of an exponential fit over the measured points when
   the fit converges to a limit near the data, else the mean of the last quarter of them. */
void gs_aggregate_late(const double *t, const double *y, size_t n, double *late, int *fitted,
                       double *tau)
{
    double *tt = malloc(n * sizeof *tt), *yy = malloc(n * sizeof *yy);
    size_t k = 0;
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; tt && yy && i < n; i++)
        if (isfinite(t[i]) && isfinite(y[i])) {
            tt[k] = t[i];
            yy[k++] = y[i];
            lo = fmin(lo, y[i]);
            hi = fmax(hi, y[i]);
        }
    *late = NAN;
    *fitted = 0;
    *tau = NAN;
    gs_fit_exp fit;
    if (k >= 4 && gs_fit_exponential(k, tt, yy, &fit) == GS_OK && fit.converged &&
        fit.y_inf >= lo - (hi - lo) && fit.y_inf <= hi + (hi - lo)) {
        *late = fit.y_inf;
        *tau = fit.tau;
        *fitted = 1;
    } else if (k > 0) {
        size_t from = k - (k + 3) / 4;
        double sum = 0;
        for (size_t i = from; i < k; i++)
            sum += yy[i];
        *late = sum / (double)(k - from);
    }
    free(tt);
    free(yy);
}

static void late_value(const double *t, const double *y, size_t n, member_data *d)
{
    gs_aggregate_late(t, y, n, &d->late, &d->fitted, &d->tau);
}

/* The label of a member's curve: the swept values other than x. */
static void curve_label(const gs_sweep *sw, const gs_member *m, int xa, char *out, size_t size)
{
    out[0] = 0;
    size_t used = 0;
    for (size_t a = 0; a < sw->n_axes; a++) {
        if ((int)a == xa)
            continue;
        int w = snprintf(out + used, size - used, "%s%s = %s", used ? ", " : "", sw->axes[a].key,
                         sw->axes[a].values[m->value[a]]);
        if (w < 0 || (size_t)w >= size - used)
            break;
        used += (size_t)w;
    }
}

static size_t curve_of(const gs_sweep *sw, const gs_member *m, int xa)
{
    size_t id = 0;
    for (size_t a = 0; a < sw->n_axes; a++)
        if ((int)a != xa)
            id = id * sw->axes[a].n + m->value[a];
    return id;
}

/* `a/b` into its two column names; 0 (and `num` the whole measure) when it is one column. */
static int split_ratio(const char *measure, char num[64], char den[64])
{
    const char *slash = strchr(measure, '/');
    snprintf(num, 64, "%.*s", slash ? (int)(slash - measure) : (int)strlen(measure), measure);
    snprintf(den, 64, "%s", slash ? slash + 1 : "");
    return slash != NULL;
}

/* A member's late value of `measure`; of `a/b`, the ratio of the two columns' late values (the
   ratio of two noisy temperatures' means, which a mean of their row-by-row ratio is not:
   fluctuations of the denominator bias that upward). Fitted when both are. */
static gs_status member_late(member_data *d, const char *measure, const char *path)
{
    const double *t = gs_csv_table_column(&d->tab, "t");
    char num[64], den[64];
    int slash = split_ratio(measure, num, den);
    const double *a = gs_csv_table_column(&d->tab, num);
    const double *b = slash ? gs_csv_table_column(&d->tab, den) : NULL;
    if (!t || !a || (slash && !b))
        return gs_error(GS_ERR_INVALID, "aggregate: %s has no column '%s' ([sweep] measure %s)",
                        path, !a ? num : den, measure);
    late_value(t, a, d->tab.n_rows, d);
    if (slash) {
        member_data lower = *d;
        late_value(t, b, d->tab.n_rows, &lower);
        d->late = lower.late != 0 ? d->late / lower.late : NAN;
        d->fitted = d->fitted && lower.fitted;
        d->tau = NAN;
    }
    return GS_OK;
}

/* A series aggregate of `measure = a/b` draws the ratio of two columns row by row: it is
   added to the member's table under that name, NaN where either is missing or b is 0. */
static gs_status add_ratio_column(gs_csv_table *tab, const char *measure, const char *path)
{
    char num[64], den[64];
    if (!split_ratio(measure, num, den) || gs_csv_table_column(tab, measure))
        return GS_OK;
    const double *a = gs_csv_table_column(tab, num), *b = gs_csv_table_column(tab, den);
    if (!a || !b)
        return gs_error(GS_ERR_INVALID, "aggregate: %s has no column '%s' ([sweep] measure %s)",
                        path, a ? den : num, measure);
    char **names = realloc(tab->names, (tab->n_columns + 1) * sizeof *names);
    if (names)
        tab->names = names;
    double **cols = realloc(tab->columns, (tab->n_columns + 1) * sizeof *cols);
    if (cols)
        tab->columns = cols;
    double *ratio = malloc((tab->n_rows + 1) * sizeof *ratio);
    char *name = strdup(measure);
    if (!names || !cols || !ratio || !name) {
        free(ratio);
        free(name);
        return gs_error(GS_ERR_NOMEM, "aggregate: cannot allocate");
    }
    for (size_t r = 0; r < tab->n_rows; r++)
        ratio[r] = isfinite(a[r]) && isfinite(b[r]) && b[r] != 0 ? a[r] / b[r] : NAN;
    tab->names[tab->n_columns] = name;
    tab->columns[tab->n_columns++] = ratio;
    return GS_OK;
}

/* The figure's file stem for a measure: a ratio's '/' becomes "_over_". */
static gs_status figure_stem(const char *out_dir, const char *measure, char *path, size_t size)
{
    char num[64], den[64];
    if (split_ratio(measure, num, den))
        return gs_path_format(path, size, "%s/figure_%s_over_%s", out_dir, num, den);
    return gs_path_format(path, size, "%s/figure_%s", out_dir, measure);
}

static const char *default_y_label(const char *measure)
{
    if (strcmp(measure, "msw") == 0)
        return "late-time mean stripe width [m]"; /* drawn in mm (reader_units) */
    if (strcmp(measure, "available_area") == 0)
        return "late-time area available to p's [fraction]";
    return measure;
}

/* A length in metres is drawn in millimetres, the unit a reader of the paper thinks in: the
   axis label's "[m]" becomes "[mm]" (into `out`) and the plot scales its drawn values by 1e3;
   the CSVs keep metres. Other labels are kept as they are. */
static const char *reader_units(const char *label, gs_plot_def *def, char *out, size_t size)
{
    size_t n = strlen(label);
    if (n < 4 || strcmp(label + n - 4, " [m]") != 0)
        return label;
    snprintf(out, size, "%.*s [mm]", (int)(n - 4), label);
    def->y_scale = 1e3;
    return out;
}

enum { FIT_POINTS = 200, FIT_MODELS = 2 };

/* A fitted curve over FIT_POINTS from the curve's smallest x to its largest. */
static void fit_curve(const gs_plot_curve *data, int model, const gs_fit_sigmoid *sg,
                      const gs_fit_sqrt *sq, double *x, double *y)
{
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < data->n; i++) {
        lo = fmin(lo, data->x[i]);
        hi = fmax(hi, data->x[i]);
    }
    for (int i = 0; i < FIT_POINTS; i++) {
        x[i] = lo + (hi - lo) * i / (FIT_POINTS - 1.0);
        y[i] = model == 0
                   ? sg->low + (sg->high - sg->low) / (1 + exp(-(x[i] - sg->c_mid) / sg->width))
                   : sq->b + (x[i] > sq->c_t ? sq->d * sqrt(x[i] - sq->c_t) : 0);
    }
}

/* `fit = sigmoid, sqrt`: each curve's means fitted with low + (high - low) / (1 + e^{-(x -
   x_mid) / width}), the paper's description of the late MSW against C ("a rapid rise", no
   kink), and with Reis and Mullin's b, then b + d sqrt(x - x_t), which the paper argues
   against; their rms tells the two apart. Fits go to fit_sigmoid.csv and fit_sqrt.csv, and
   those that converge into `fits` (FIT_POINTS each, from xy) to be drawn over the points. A
   curve with too few points (five, three), or a fit that does not converge, is a row with
   converged = 0 and nothing drawn. */
static gs_status model_fits(const gs_aggregate_target *opt, const gs_sweep *sw,
                            const gs_plot_curve *cv, size_t n_curves, gs_plot_curve *fits,
                            double *xy, char (*labels)[96], size_t *n_fits)
{
    *n_fits = 0;
    for (int model = 0; model < FIT_MODELS; model++) {
        if (!(model == 0 ? sw->fit_sigmoid : sw->fit_sqrt))
            continue;
        char path[PATH_MAX];
        gs_status s = gs_path_format(path, sizeof path, "%s/fit_%s.csv", opt->out_dir,
                                     model == 0 ? "sigmoid" : "sqrt");
        gs_atomic_file *f;
        if (!s)
            s = gs_atomic_open(path, &f);
        if (s)
            return s;
        FILE *out = gs_atomic_stream(f);
        fprintf(out, model == 0 ? "curve,low,high,x_mid,width,low_err,high_err,x_mid_err,"
                                  "width_err,rms,points,converged\n"
                                : "curve,b,d,x_t,rms,points,converged\n");
        for (size_t c = 0; c < n_curves; c++) {
            gs_fit_sigmoid sg = {0};
            gs_fit_sqrt sq = {0};
            int ok;
            if (model == 0) {
                ok = gs_fit_sigmoid_compute(cv[c].n, cv[c].x, cv[c].y, &sg) == GS_OK;
                fprintf(out, "%zu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%zu,%d\n",
                        c, sg.low, sg.high, sg.c_mid, sg.width, sg.low_err, sg.high_err,
                        sg.c_mid_err, sg.width_err, sg.rms, cv[c].n, ok);
            } else {
                ok = gs_fit_reis_mullin(cv[c].n, cv[c].x, cv[c].y, &sq) == GS_OK;
                fprintf(out, "%zu,%.17g,%.17g,%.17g,%.17g,%zu,%d\n", c, sq.b, sq.d, sq.c_t, sq.rms,
                        cv[c].n, ok);
            }
            if (!ok)
                continue;
            double *x = xy + 2 * FIT_POINTS * *n_fits, *y = x + FIT_POINTS;
            fit_curve(&cv[c], model, &sg, &sq, x, y);
            /* each fit's parameter named as a reader says it: the compacity, on the default
               x axis, is C */
            const char *xn = sw->x_label[0] ? "x" : "C";
            /* the rms in the axis's unit: a stripe width in mm (reader_units) */
            int mm = strcmp(sw->measure, "msw") == 0;
            double rms = (model == 0 ? sg.rms : sq.rms) * (mm ? 1e3 : 1);
            /* an uncertainty wider than the grid (a step between two points fits any
               midpoint between them) is no placement: said so, the uncertainty left to
               fit_sigmoid.csv */
            double span = x[FIT_POINTS - 1] - x[0];
            if (model == 0 && sg.c_mid_err <= span)
                snprintf(labels[*n_fits], sizeof labels[0],
                         "sigmoid midpoint %s = %.3f +- %.3f (rms %.2g%s)", xn, sg.c_mid,
                         sg.c_mid_err, rms, mm ? " mm" : "");
            else if (model == 0)
                snprintf(labels[*n_fits], sizeof labels[0],
                         "sigmoid midpoint %s = %.3f: not placed (rms %.2g%s)", xn, sg.c_mid, rms,
                         mm ? " mm" : "");
            else
                snprintf(labels[*n_fits], sizeof labels[0],
                         "square root from %s = %.3f (rms %.2g%s)", xn, sq.c_t, rms,
                         mm ? " mm" : "");
            fits[*n_fits] = (gs_plot_curve){
                .label = labels[*n_fits], .n = FIT_POINTS, .x = x, .y = y, .line = 1};
            (*n_fits)++;
        }
        if ((s = gs_atomic_commit(f)))
            return s;
    }
    return GS_OK;
}

static gs_status aggregate_late(const gs_aggregate_target *opt, const gs_sweep *sw,
                                const gs_member *members, size_t n, member_data *d,
                                const char *title)
{
    int xa = x_axis(sw);
    size_t n_groups = members[n - 1].group + 1;
    double *gx = calloc(n_groups, sizeof *gx), *gy = calloc(n_groups, sizeof *gy);
    double *ge = calloc(n_groups, sizeof *ge);
    size_t *gn = calloc(n_groups, sizeof *gn), *gcurve = calloc(n_groups, sizeof *gcurve);
    if (!gx || !gy || !ge || !gn || !gcurve) {
        free(gx), free(gy), free(ge), free(gn), free(gcurve);
        return gs_error(GS_ERR_NOMEM, "aggregate: cannot allocate");
    }
    char path[PATH_MAX];
    gs_atomic_file *f;
    gs_status s = gs_path_join(path, sizeof path, opt->out_dir, "members.csv");
    if (!s)
        s = gs_atomic_open(path, &f);
    FILE *out = s ? NULL : gs_atomic_stream(f);
    if (out)
        fprintf(out, "member,group,run,x,late,fitted,tau\n");
    for (size_t g = 0; g < n_groups; g++) {
        double lo = INFINITY, hi = -INFINITY, sum = 0, xs = 0;
        for (size_t i = 0; i < n; i++) {
            if (members[i].group != g)
                continue;
            gcurve[g] = curve_of(sw, &members[i], xa);
            if (!d[i].finished || !isfinite(d[i].late))
                continue;
            sum += d[i].late;
            xs += d[i].x;
            lo = fmin(lo, d[i].late);
            hi = fmax(hi, d[i].late);
            gn[g]++;
            if (out)
                fprintf(out, "%zu,%zu,%zu,%.17g,%.17g,%d,%.17g\n", members[i].index, g,
                        members[i].run, d[i].x, d[i].late, d[i].fitted, d[i].tau);
        }
        gx[g] = gn[g] ? xs / (double)gn[g] : NAN;
        gy[g] = gn[g] ? sum / (double)gn[g] : NAN;
        ge[g] = gn[g] ? 0.5 * (hi - lo) : NAN;
    }
    if (out)
        s = gs_atomic_commit(f);
    /* one curve per combination of the other swept values */
    size_t n_curves = 1;
    for (size_t a = 0; a < sw->n_axes; a++)
        if ((int)a != xa)
            n_curves *= sw->axes[a].n;
    /* room for each model's fitted curve per curve after the curves themselves */
    gs_plot_curve *cv = calloc((1 + FIT_MODELS) * n_curves, sizeof *cv);
    double *px = calloc(n_groups, sizeof *px), *py = calloc(n_groups, sizeof *py);
    double *pe = calloc(n_groups, sizeof *pe);
    char(*labels)[256] = calloc(n_curves, sizeof *labels);
    if (!s && (!cv || !px || !py || !pe || !labels))
        s = gs_error(GS_ERR_NOMEM, "aggregate: cannot allocate");
    size_t used = 0;
    if (!s) {
        s = gs_path_join(path, sizeof path, opt->out_dir, "aggregate.csv");
        if (!s)
            s = gs_atomic_open(path, &f);
        out = s ? NULL : gs_atomic_stream(f);
    }
    if (out)
        fprintf(out, "curve,x,mean,err,runs\n");
    for (size_t c = 0; !s && c < n_curves; c++) {
        cv[c] = (gs_plot_curve){.label = labels[c],
                                .x = px + used,
                                .y = py + used,
                                .err = pe + used,
                                .points = 1,
                                .line = 1};
        for (size_t g = 0; g < n_groups; g++) {
            if (gcurve[g] != c || !gn[g])
                continue;
            if (!labels[c][0]) {
                for (size_t i = 0; i < n; i++)
                    if (members[i].group == g)
                        curve_label(sw, &members[i], xa, labels[c], sizeof labels[c]);
            }
            px[used] = gx[g];
            py[used] = gy[g];
            pe[used] = ge[g];
            fprintf(out, "%zu,%.17g,%.17g,%.17g,%zu\n", c, gx[g], gy[g], ge[g], gn[g]);
            used++;
            cv[c].n++;
        }
    }
    if (out)
        s = s ? s : gs_atomic_commit(f);
    /* aggregate.csv stays numeric (gs_csv_read reads it); the curves' names go beside it */
    if (!s)
        s = gs_path_join(path, sizeof path, opt->out_dir, "curves.txt");
    if (!s) {
        gs_atomic_file *names;
        s = gs_atomic_open(path, &names);
        int bad = 0;
        for (size_t c = 0; !s && !bad && c < n_curves; c++)
            bad = fprintf(gs_atomic_stream(names), "%zu %s\n", c,
                          labels[c][0] ? labels[c] : "all") < 0;
        if (!s && bad) {
            s = gs_error(GS_ERR_IO, "aggregate: cannot write %s: %s", path, strerror(errno));
            gs_atomic_abort(names);
        } else if (!s) {
            s = gs_atomic_commit(names);
        }
    }
    size_t n_fits = 0;
    double *fit_xy = NULL;
    char(*fit_labels)[96] = NULL;
    if (!s && (sw->fit_sigmoid || sw->fit_sqrt)) {
        fit_xy = calloc(2 * FIT_POINTS * FIT_MODELS * n_curves, sizeof *fit_xy);
        fit_labels = calloc(FIT_MODELS * n_curves, sizeof *fit_labels);
        s = fit_xy && fit_labels
                ? model_fits(opt, sw, cv, n_curves, cv + n_curves, fit_xy, fit_labels, &n_fits)
                : gs_error(GS_ERR_NOMEM, "aggregate: cannot allocate the fits");
    }
    if (!s) {
        gs_plot_def def = gs_plot_def_default();
        def.title = title;
        def.log_x = sw->log_x;
        def.log_y = sw->log_y;
        def.x_label = sw->x_label[0]
                          ? sw->x_label
                          : (strcasecmp(sw->x, "compacity") == 0 ? "compacity C [1]" : sw->x);
        char y_mm[320];
        def.y_label = reader_units(sw->y_label[0] ? sw->y_label : default_y_label(sw->measure),
                                   &def, y_mm, sizeof y_mm);
        s = figure_stem(opt->out_dir, sw->measure, path, sizeof path);
        if (!s)
            s = gs_plot_write(&def, cv, n_curves + n_fits, path);
    }
    free(gx), free(gy), free(ge), free(gn), free(gcurve);
    free(cv), free(px), free(py), free(pe), free(labels), free(fit_xy), free(fit_labels);
    return s;
}

static gs_status aggregate_series(const gs_aggregate_target *opt, const gs_sweep *sw,
                                  const gs_member *members, size_t n, member_data *d,
                                  const char *title)
{
    gs_plot_curve *cv = calloc(n, sizeof *cv);
    char(*labels)[256] = calloc(n, sizeof *labels);
    double **points = calloc(2 * n, sizeof *points);
    if (!cv || !labels || !points) {
        free(cv), free(labels), free(points);
        return gs_error(GS_ERR_NOMEM, "aggregate: cannot allocate");
    }
    size_t k = 0;
    gs_status s = GS_OK;
    for (size_t i = 0; !s && i < n; i++) {
        const double *t = gs_csv_table_column(&d[i].tab, "t");
        const double *y = gs_csv_table_column(&d[i].tab, sw->measure);
        if (!d[i].finished || !t || !y)
            continue;
        /* Only the rows where the measure was evaluated: one sampled less often than the
           series (figure 4's area every 0.838 s in figure 3's rows every 0.0209 s) is NaN in
           the others, and a NaN breaks a plotted line, which left isolated points. */
        double *xs = malloc(sizeof *xs * (d[i].tab.n_rows + 1));
        double *ys = malloc(sizeof *ys * (d[i].tab.n_rows + 1));
        points[2 * k] = xs;
        points[2 * k + 1] = ys;
        if (!xs || !ys) {
            s = gs_error(GS_ERR_NOMEM, "aggregate: cannot allocate");
            break;
        }
        size_t m = 0;
        for (size_t r = 0; r < d[i].tab.n_rows; r++)
            if (isfinite(t[r]) && isfinite(y[r])) {
                xs[m] = t[r];
                ys[m++] = y[r];
            }
        if (sw->runs > 1)
            snprintf(labels[k], sizeof labels[k], "C = %.4g, run %zu", d[i].x, members[i].run + 1);
        else
            snprintf(labels[k], sizeof labels[k], "C = %.4g", d[i].x);
        cv[k] = (gs_plot_curve){.label = labels[k], .n = m, .x = xs, .y = ys, .line = 1};
        k++;
    }
    gs_plot_def def = gs_plot_def_default();
    def.title = title;
    def.log_x = sw->log_x;
    def.log_y = sw->log_y;
    def.x_label = "t [s]";
    char y_mm[320];
    def.y_label = reader_units(sw->y_label[0] ? sw->y_label : sw->measure, &def, y_mm, sizeof y_mm);
    char path[PATH_MAX];
    if (!s)
        s = figure_stem(opt->out_dir, sw->measure, path, sizeof path);
    if (!s)
        s = gs_plot_write(&def, cv, k, path);
    for (size_t c = 0; c < 2 * n; c++)
        free(points[c]);
    free(cv), free(labels), free(points);
    return s;
}

/* The peaks a histogram aggregate follows, per value: the highest, and the paper's two curves
   (figure 8), the leftmost and the rightmost peak, which are one peak where there is only one. */
enum { PEAK_HIGHEST, PEAK_LEFT, PEAK_RIGHT, PEAK_KINDS };

/* Runs' peak positions and widths (those that have one) of one value: mean and half range. */
typedef struct peak_stats {
    double sum, lo, hi, wsum, wlo, whi;
    size_t n, wn;
} peak_stats;

static void peak_add(peak_stats *a, const gs_peak *p)
{
    if (!a->n) /* the first run: zeroed stats have no range yet */
        a->lo = a->wlo = INFINITY, a->hi = a->whi = -INFINITY;
    a->sum += p->position;
    a->lo = fmin(a->lo, p->position);
    a->hi = fmax(a->hi, p->position);
    a->n++;
    if (isfinite(p->width)) {
        a->wsum += p->width;
        a->wlo = fmin(a->wlo, p->width);
        a->whi = fmax(a->whi, p->width);
        a->wn++;
    }
}

/* Writes mean, error, width, width error at [k] of the four arrays. */
static void peak_mean(const peak_stats *a, size_t k, double *pos, double *pos_e, double *wid,
                      double *wid_e)
{
    pos[k] = a->n ? a->sum / (double)a->n : NAN;
    pos_e[k] = a->n ? 0.5 * (a->hi - a->lo) : NAN;
    wid[k] = a->wn ? a->wsum / (double)a->wn : NAN;
    wid_e[k] = a->wn ? 0.5 * (a->whi - a->wlo) : NAN;
}

static gs_status aggregate_histogram(const gs_aggregate_target *opt, const gs_sweep *sw,
                                     const gs_member *members, size_t n, member_data *d,
                                     const char *title)
{
    size_t n_groups = members[n - 1].group + 1;
    size_t bins = 0;
    for (size_t i = 0; i < n; i++)
        if (d[i].finished && gs_csv_table_column(&d[i].tab, "density"))
            bins = d[i].tab.n_rows;
    if (!bins)
        return gs_error(GS_ERR_INVALID, "aggregate: no finished member has voronoi_hist.csv");
    double *mean = calloc(n_groups * bins, sizeof *mean), *rho = calloc(bins, sizeof *rho);
    /* per kind of peak (PEAK_*), one value per compacity */
    double *gx = calloc(n_groups, sizeof *gx), *pos = calloc(PEAK_KINDS * n_groups, sizeof *pos);
    double *pos_e = calloc(PEAK_KINDS * n_groups, sizeof *pos_e);
    double *wid = calloc(PEAK_KINDS * n_groups, sizeof *wid);
    double *wid_e = calloc(PEAK_KINDS * n_groups, sizeof *wid_e);
    gs_plot_curve *cv = calloc(n_groups, sizeof *cv);
    char(*labels)[64] = calloc(n_groups, sizeof *labels);
    gs_status s = GS_OK;
    if (!mean || !rho || !gx || !pos || !pos_e || !wid || !wid_e || !cv || !labels)
        s = gs_error(GS_ERR_NOMEM, "aggregate: cannot allocate");
    size_t nc = 0, np = 0;
    char path[PATH_MAX];
    gs_atomic_file *f = NULL;
    FILE *out = NULL;
    if (!s) {
        s = gs_path_join(path, sizeof path, opt->out_dir, "peaks.csv");
        if (!s)
            s = gs_atomic_open(path, &f);
        out = s ? NULL : gs_atomic_stream(f);
    }
    if (out)
        fprintf(out, "x,position,position_err,width,width_err,runs,left_position,"
                     "left_position_err,left_width,left_width_err,right_position,"
                     "right_position_err,right_width,right_width_err\n");
    for (size_t g = 0; !s && g < n_groups; g++) {
        size_t runs = 0;
        double xs = 0;
        peak_stats ps[PEAK_KINDS] = {0};
        for (size_t i = 0; i < n; i++) {
            if (members[i].group != g || !d[i].finished)
                continue;
            const double *r = gs_csv_table_column(&d[i].tab, "rho");
            const double *y = gs_csv_table_column(&d[i].tab, "density");
            if (!r || !y || d[i].tab.n_rows != bins)
                continue;
            for (size_t b = 0; b < bins; b++) {
                rho[b] = r[b];
                mean[g * bins + b] += y[b];
            }
            gs_peak pk[2];
            size_t count = 0;
            if (gs_peaks_find(bins, r, y, pk, &count) == GS_OK && count > 0) {
                peak_add(&ps[PEAK_HIGHEST],
                         count == 2 && pk[1].height > pk[0].height ? &pk[1] : &pk[0]);
                peak_add(&ps[PEAK_LEFT], &pk[0]);
                peak_add(&ps[PEAK_RIGHT], &pk[count - 1]);
            }
            xs += d[i].x;
            runs++;
        }
        if (!runs)
            continue;
        for (size_t b = 0; b < bins; b++)
            mean[g * bins + b] /= (double)runs;
        gx[np] = xs / (double)runs;
        fprintf(out, "%.17g", gx[np]);
        for (int k = 0; k < PEAK_KINDS; k++) {
            size_t at = (size_t)k * n_groups + np;
            peak_mean(&ps[k], at, pos, pos_e, wid, wid_e);
            fprintf(out, ",%.17g,%.17g,%.17g,%.17g", pos[at], pos_e[at], wid[at], wid_e[at]);
            if (k == PEAK_HIGHEST)
                fprintf(out, ",%zu", runs);
        }
        fprintf(out, "\n");
        snprintf(labels[nc], sizeof labels[nc], "C = %.4g", gx[np]);
        cv[nc] = (gs_plot_curve){
            .label = labels[nc], .n = bins, .x = rho, .y = mean + g * bins, .line = 1};
        nc++;
        np++;
    }
    if (out)
        s = s ? s : gs_atomic_commit(f);
    if (!s) {
        gs_plot_def def = gs_plot_def_default();
        def.title = title;
        def.log_x = sw->log_x;
        def.log_y = sw->log_y;
        def.x_label = "local density rho [1]";
        def.legend_right = 1; /* the peaks sit on the left */
        def.y_label = "probability density [1]";
        s = gs_path_join(path, sizeof path, opt->out_dir, "figure_histogram");
        if (!s)
            s = gs_plot_write(&def, cv, nc, path);
    }
    if (!s) {
        /* the paper's figure 8: the leftmost and rightmost peaks' positions and widths */
        const size_t l = PEAK_LEFT * n_groups, r = PEAK_RIGHT * n_groups;
        gs_plot_curve pc[4] = {
            {.label = "left peak", .n = np, .x = gx, .y = pos + l, .err = pos_e + l, .points = 1},
            {.label = "right peak", .n = np, .x = gx, .y = pos + r, .err = pos_e + r, .points = 1},
            {.label = "left peak: width at 3/4 maximum",
             .n = np,
             .x = gx,
             .y = wid + l,
             .err = wid_e + l,
             .points = 1},
            {.label = "right peak: width at 3/4 maximum",
             .n = np,
             .x = gx,
             .y = wid + r,
             .err = wid_e + r,
             .points = 1},
        };
        gs_plot_def def = gs_plot_def_default();
        def.title = title;
        def.log_x = sw->log_x;
        def.log_y = sw->log_y;
        def.x_label = sw->x_label[0] ? sw->x_label : "compacity C [1]";
        def.y_label = "rho [1]";
        s = gs_path_join(path, sizeof path, opt->out_dir, "figure_peaks");
        if (!s)
            s = gs_plot_write(&def, pc, 4, path);
    }
    free(mean), free(rho), free(gx), free(pos), free(pos_e), free(wid), free(wid_e);
    free(cv), free(labels);
    return s;
}

gs_status gs_aggregate_write(const gs_aggregate_target *opt, const gs_sweep *sw,
                             const gs_member *members, size_t n)
{
    if (n == 0)
        return gs_error(GS_ERR_INVALID, "aggregate: no members");
    member_data *d = calloc(n, sizeof *d);
    if (!d)
        return gs_error(GS_ERR_NOMEM, "aggregate: cannot allocate");
    gs_status s = GS_OK;
    size_t finished = 0;
    const char *file = sw->aggregate == GS_AGGREGATE_HISTOGRAM ? "voronoi_hist.csv" : "series.csv";
    for (size_t i = 0; !s && i < n; i++) {
        char p[PATH_MAX];
        if ((s = gs_path_format(p, sizeof p, "%s/%s/%s", opt->out_dir, members[i].dir, file)))
            break;
        if (!is_done(opt, &members[i]))
            continue;
        s = gs_csv_read(p, &d[i].tab);
        if (!s && sw->aggregate == GS_AGGREGATE_SERIES)
            s = add_ratio_column(&d[i].tab, sw->measure, p);
        if (!s)
            s = member_x(opt, sw, &members[i], &d[i].x);
        if (s)
            break;
        d[i].finished = 1;
        finished++;
        if (!s && sw->aggregate == GS_AGGREGATE_LATE)
            s = member_late(&d[i], sw->measure, p);
    }
    /* the preset's name (its file name without .ini), not the directory's: `granseg paper`'s
       fig05/ and a batch's fig05_msw_vs_c/ are the same figure */
    char title[256];
    gs_preset_name_of(opt->preset ? opt->preset : opt->out_dir, title, sizeof title);
    /* a figure of the paper (figNN_*) is titled in words, with its number */
    if (strncmp(title, "fig", 3) == 0 && title[3] >= '0' && title[3] <= '9' && title[4] >= '0' &&
        title[4] <= '9' && (title[5] == '_' || title[5] == 0)) {
        const char *words = gs_report_figure_title(10 * (title[3] - '0') + (title[4] - '0'));
        if (words)
            snprintf(title, sizeof title, "%s", words);
    }
    if (!s && finished == 0)
        s = gs_error(GS_ERR_INVALID, "aggregate: none of the %zu members in %s has finished", n,
                     opt->out_dir);
    if (!s && sw->aggregate == GS_AGGREGATE_LATE)
        s = aggregate_late(opt, sw, members, n, d, title);
    else if (!s && sw->aggregate == GS_AGGREGATE_SERIES)
        s = aggregate_series(opt, sw, members, n, d, title);
    else if (!s && sw->aggregate == GS_AGGREGATE_HISTOGRAM)
        s = aggregate_histogram(opt, sw, members, n, d, title);
    if (!s && finished < n && !opt->quiet)
        fprintf(stderr,
                "granseg batch: aggregated %zu of %zu members (the others have not "
                "finished)\n",
                finished, n);
    for (size_t i = 0; i < n; i++)
        gs_csv_table_free(&d[i].tab);
    free(d);
    return s;
}
