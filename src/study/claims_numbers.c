/* The numbers a record computes from its runs: per-run numbers of one series, numbers of a
   curve of points with their seeds' standard errors, and fitted midpoints and onsets whose
   errors come from a bootstrap over seeds and points (GSL's mt19937 from a fixed seed, so that
   the same runs give the same bytes). */
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "granseg/aggregate.h"
#include "granseg/claims.h"
#include "granseg/fits.h"

void gs_claim_point_mean(const gs_claim_point *p, double *mean, double *se)
{
    double sum = 0, sq = 0;
    for (size_t i = 0; i < p->n; i++)
        sum += p->y[i];
    *mean = p->n ? sum / (double)p->n : NAN;
    for (size_t i = 0; i < p->n; i++)
        sq += (p->y[i] - *mean) * (p->y[i] - *mean);
    *se = p->n >= 2 ? sqrt(sq / (double)(p->n - 1) / (double)p->n) : NAN;
}

gs_status gs_claim_curve_number(const char *kind, const gs_claim_point *pts, size_t n,
                                double *value, double *se)
{
    *value = *se = NAN;
    if (n == 0)
        return gs_error(GS_ERR_INVALID, "no points");
    double m[GS_CLAIM_MAX_POINTS], e[GS_CLAIM_MAX_POINTS];
    if (n > GS_CLAIM_MAX_POINTS)
        return gs_error(GS_ERR_INVALID, "more than %d points", GS_CLAIM_MAX_POINTS);
    for (size_t i = 0; i < n; i++)
        gs_claim_point_mean(&pts[i], &m[i], &e[i]);
    if (strcmp(kind, "rise") == 0) {
        if (n < 2)
            return gs_error(GS_ERR_INVALID, "a rise needs two points, the selection has one");
        *value = m[n - 1] - m[0];
        *se = sqrt(e[n - 1] * e[n - 1] + e[0] * e[0]);
    } else if (strcmp(kind, "min_step") == 0 || strcmp(kind, "max_step") == 0) {
        if (n < 2)
            return gs_error(GS_ERR_INVALID, "a step needs two points, the selection has one");
        int lowest = strcmp(kind, "min_step") == 0;
        for (size_t i = 0; i + 1 < n; i++) {
            double step = m[i + 1] - m[i];
            if (i == 0 || (lowest ? step < *value : step > *value)) {
                *value = step;
                *se = sqrt(e[i + 1] * e[i + 1] + e[i] * e[i]);
            }
        }
    } else if (strcmp(kind, "max_rel_se") == 0) {
        for (size_t i = 0; i < n; i++) {
            double r = e[i] / fabs(m[i]);
            if (isnan(r)) {
                *value = NAN;
                break;
            }
            if (i == 0 || r > *value)
                *value = r;
        }
    } else if (strcmp(kind, "first_curve_max") == 0) {
        for (size_t i = 0; i < n; i++)
            if (i == 0 || m[i] > *value) {
                *value = m[i];
                *se = e[i];
            }
    } else {
        return gs_error(GS_ERR_INVALID, "'%s' is not a curve number", kind);
    }
    return GS_OK;
}

/* The fitted number of means (x[i], y[i]): the sigmoid's midpoint (and width) or the square
   root's onset; NaN where the fit fails. */
static double fit_of(int sigmoid, size_t n, const double *x, const double *y, double *width)
{
    if (sigmoid) {
        gs_fit_sigmoid f;
        if (gs_fit_sigmoid_compute(n, x, y, &f) != GS_OK || !f.converged)
            return NAN;
        if (width)
            *width = fabs(f.width);
        return f.c_mid;
    }
    gs_fit_sqrt f;
    return gs_fit_reis_mullin(n, x, y, &f) == GS_OK ? f.c_t : NAN;
}

gs_status gs_claim_fit_number(const char *kind, const gs_claim_point *pts, size_t n,
                              unsigned long seed, double *value, double *se, size_t *across,
                              char *note, size_t note_size)
{
    *value = *se = NAN;
    *across = 0;
    note[0] = 0;
    int sigmoid = strcmp(kind, "midpoint") == 0;
    if (!sigmoid && strcmp(kind, "sqrt_onset") != 0)
        return gs_error(GS_ERR_INVALID, "'%s' is not a fitted number", kind);
    size_t need = sigmoid ? 5 : 3;
    if (n < need || n > GS_CLAIM_MAX_POINTS) {
        snprintf(note, note_size, "%zu points: the fit needs %zu", n, need);
        return GS_OK;
    }
    double x[GS_CLAIM_MAX_POINTS], y[GS_CLAIM_MAX_POINTS], e;
    for (size_t i = 0; i < n; i++) {
        x[i] = pts[i].x;
        gs_claim_point_mean(&pts[i], &y[i], &e);
    }
    double width = NAN;
    *value = fit_of(sigmoid, n, x, y, &width);
    if (isnan(*value)) {
        snprintf(note, note_size, "the fit to the means does not converge");
        return GS_OK;
    }
    if (sigmoid) {
        for (size_t i = 0; i < n; i++)
            *across += fabs(x[i] - *value) <= 2 * width;
        if (*across < 3)
            snprintf(note, note_size,
                     "the grid is too coarse to place the midpoint: %zu point%s within two "
                     "widths (%.3g) of it",
                     *across, *across == 1 ? "" : "s", width);
    }
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    if (!rng)
        return gs_error(GS_ERR_NOMEM, "claims: cannot allocate the bootstrap's generator");
    gsl_rng_set(rng, seed);
    double sum = 0, sq = 0;
    size_t good = 0;
    for (int b = 0; b < GS_CLAIM_BOOTSTRAP; b++) {
        double bx[GS_CLAIM_MAX_POINTS], by[GS_CLAIM_MAX_POINTS];
        for (size_t i = 0; i < n; i++) {
            const gs_claim_point *p = &pts[gsl_rng_uniform_int(rng, n)];
            double s = 0;
            for (size_t r = 0; r < p->n; r++)
                s += p->y[gsl_rng_uniform_int(rng, p->n)];
            bx[i] = p->x;
            by[i] = s / (double)p->n;
        }
        double v = fit_of(sigmoid, n, bx, by, NULL);
        if (isfinite(v)) {
            sum += v;
            sq += v * v;
            good++;
        }
    }
    gsl_rng_free(rng);
    if (good >= 2) {
        double mean = sum / (double)good;
        *se = sqrt(fmax(0, (sq - good * mean * mean) / (double)(good - 1)));
    }
    if (good < GS_CLAIM_BOOTSTRAP && !note[0])
        snprintf(note, note_size, "%zu of %d bootstrap fits converged", good, GS_CLAIM_BOOTSTRAP);
    return GS_OK;
}

gs_status gs_claim_fit_rms_ratio(const gs_claim_point *pts, size_t n, double *value)
{
    *value = NAN;
    double x[GS_CLAIM_MAX_POINTS], y[GS_CLAIM_MAX_POINTS], e;
    if (n < 5 || n > GS_CLAIM_MAX_POINTS)
        return GS_OK;
    for (size_t i = 0; i < n; i++) {
        x[i] = pts[i].x;
        gs_claim_point_mean(&pts[i], &y[i], &e);
    }
    gs_fit_sigmoid sg;
    gs_fit_sqrt sq;
    if (gs_fit_sigmoid_compute(n, x, y, &sg) == GS_OK && sg.converged &&
        gs_fit_reis_mullin(n, x, y, &sq) == GS_OK)
        *value = sq.rms / sg.rms;
    return GS_OK;
}

gs_status gs_claim_series_number(const char *kind, const double *t, const double *y, size_t n,
                                 double t_at, double *out)
{
    *out = NAN;
    size_t first = 0;
    while (first < n && !(isfinite(t[first]) && isfinite(y[first])))
        first++;
    if (first == n)
        return GS_OK;
    double late;
    int fitted;
    double tau;
    if (strcmp(kind, "first") == 0) {
        *out = y[first];
    } else if (strcmp(kind, "late") == 0 || strcmp(kind, "rise_in_time") == 0) {
        gs_aggregate_late(t, y, n, &late, &fitted, &tau);
        *out = strcmp(kind, "late") == 0 ? late : late - y[first];
    } else if (strcmp(kind, "rise_at") == 0) {
        size_t best = first;
        for (size_t i = first; i < n; i++)
            if (isfinite(t[i]) && isfinite(y[i]) && fabs(t[i] - t_at) < fabs(t[best] - t_at))
                best = i;
        *out = y[best] - y[first];
    } else if (strcmp(kind, "slope") == 0) {
        size_t k = 0;
        for (size_t i = 0; i < n; i++)
            k += isfinite(t[i]) && isfinite(y[i]);
        size_t from = k - (k + 3) / 4, seen = 0;
        double st = 0, sy = 0, stt = 0, sty = 0, m = 0;
        for (size_t i = 0; i < n; i++) {
            if (!(isfinite(t[i]) && isfinite(y[i])) || seen++ < from)
                continue;
            st += t[i], sy += y[i], stt += t[i] * t[i], sty += t[i] * y[i], m++;
        }
        double den = m * stt - st * st;
        *out = m >= 2 && den > 0 ? (m * sty - st * sy) / den : NAN;
    } else {
        return gs_error(GS_ERR_INVALID, "'%s' is not a series number", kind);
    }
    return GS_OK;
}
