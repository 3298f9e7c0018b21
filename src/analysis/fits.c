#include "granseg/fits.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <math.h>
#include <stdlib.h>

typedef struct series {
    size_t n;
    double *x, *y;
} series;

/* Checks that there is a result to fill and copies the finite points: the runner's series holds
 * NaN where a measure was not due. */
static gs_status gather(const void *out, size_t n, const double *x, const double *y, size_t need,
                        series *s, const char *what)
{
    if (!out)
        return gs_error(GS_ERR_INVALID, "%s: no result", what);
    if (!x || !y)
        return gs_error(GS_ERR_INVALID, "%s: no data", what);
    s->x = malloc(2 * (n ? n : 1) * sizeof(double));
    if (!s->x)
        return gs_error(GS_ERR_NOMEM, "%s: cannot allocate", what);
    s->y = s->x + n;
    s->n = 0;
    for (size_t i = 0; i < n; i++)
        if (isfinite(x[i]) && isfinite(y[i])) {
            s->x[s->n] = x[i];
            s->y[s->n++] = y[i];
        }
    if (s->n < need) {
        free(s->x);
        return gs_error(GS_ERR_INVALID, "%s: %zu finite points, need %zu", what, s->n, need);
    }
    return GS_OK;
}

/* A model y(x; p): its value at x and, where `grad` is not NULL, its derivative in each
 * parameter there. One function serves the residuals and the Jacobian, so that they cannot
 * describe different curves. */
typedef double (*model)(const double *p, double x, double *grad);

enum { MAX_PARAMS = 4 };

typedef struct problem {
    const series *s;
    model at;
    size_t np;
} problem;

static void params_of(const gsl_vector *v, size_t np, double *p)
{
    for (size_t k = 0; k < np; k++)
        p[k] = gsl_vector_get(v, k);
}

static int residuals(const gsl_vector *v, void *data, gsl_vector *f)
{
    const problem *q = data;
    double p[MAX_PARAMS];
    params_of(v, q->np, p);
    for (size_t i = 0; i < q->s->n; i++)
        gsl_vector_set(f, i, q->at(p, q->s->x[i], NULL) - q->s->y[i]);
    return GSL_SUCCESS;
}

static int jacobian(const gsl_vector *v, void *data, gsl_matrix *J)
{
    const problem *q = data;
    double p[MAX_PARAMS], grad[MAX_PARAMS];
    params_of(v, q->np, p);
    for (size_t i = 0; i < q->s->n; i++) {
        q->at(p, q->s->x[i], grad);
        for (size_t k = 0; k < q->np; k++)
            gsl_matrix_set(J, i, k, grad[k]);
    }
    return GSL_SUCCESS;
}

typedef struct fit_out {
    double p[MAX_PARAMS], err[MAX_PARAMS], rss, rms;
    size_t points, iterations;
    int converged;
} fit_out;

/* One nonlinear least-squares fit; GSL's own error handler is switched off around it so that
 * a singular Jacobian comes back as a status rather than an abort. */
static gs_status nlinear(const series *s, size_t np, const double *p0, model at, fit_out *o)
{
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    gsl_multifit_nlinear_parameters par = gsl_multifit_nlinear_default_parameters();
    gsl_multifit_nlinear_workspace *w =
        gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &par, s->n, np);
    if (!w) {
        gsl_set_error_handler(old);
        return gs_error(GS_ERR_NOMEM, "fit: cannot allocate a workspace");
    }
    problem q = {.s = s, .at = at, .np = np};
    gsl_multifit_nlinear_fdf fdf = {
        .f = residuals, .df = jacobian, .n = s->n, .p = np, .params = &q};
    gsl_vector_const_view x0 = gsl_vector_const_view_array(p0, np);
    int info = 0;
    int status = gsl_multifit_nlinear_init(&x0.vector, &fdf, w);
    if (status == GSL_SUCCESS)
        status = gsl_multifit_nlinear_driver(500, 1e-12, 1e-12, 0.0, NULL, NULL, &info, w);
    gsl_vector *p = gsl_multifit_nlinear_position(w);
    gsl_vector *r = gsl_multifit_nlinear_residual(w);
    double chi2 = NAN;
    if (gsl_blas_ddot(r, r, &chi2) != GSL_SUCCESS)
        chi2 = NAN;
    gsl_matrix *cov = gsl_matrix_alloc(np, np);
    int cstatus = cov ? gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w), 0.0, cov) : 1;
    double dof = (double)(s->n - np);
    for (size_t k = 0; k < np; k++) {
        o->p[k] = gsl_vector_get(p, k);
        o->err[k] = cstatus ? NAN : sqrt(fmax(gsl_matrix_get(cov, k, k), 0) * chi2 / dof);
    }
    o->rss = chi2;
    o->rms = sqrt(chi2 / (double)s->n);
    o->points = s->n;
    o->iterations = gsl_multifit_nlinear_niter(w);
    o->converged = status == GSL_SUCCESS && isfinite(chi2);
    gsl_matrix_free(cov);
    gsl_multifit_nlinear_free(w);
    gsl_set_error_handler(old);
    return GS_OK;
}

/* y_inf + (y0 - y_inf) exp(-x / tau) */
static double exponential(const double *p, double x, double *grad)
{
    double yi = p[0], y0 = p[1], tau = p[2];
    double e = exp(-x / tau);
    if (grad) {
        grad[0] = 1 - e;
        grad[1] = e;
        grad[2] = (y0 - yi) * e * x / (tau * tau);
    }
    return yi + (y0 - yi) * e;
}

gs_status gs_fit_exponential(size_t n, const double *t, const double *y, gs_fit_exp *out)
{
    series s;
    gs_status st = gather(out, n, t, y, 4, &s, "exponential fit");
    if (st)
        return st;
    /* Start: the first value, the mean of the last tenth, and the time at which the distance
     * to that mean first falls below 1/e of its start. */
    size_t tail = s.n / 10 ? s.n / 10 : 1;
    double late = 0, span = s.x[s.n - 1] - s.x[0];
    for (size_t i = s.n - tail; i < s.n; i++)
        late += s.y[i] / (double)tail;
    double tau = span / 3;
    for (size_t i = 0; i < s.n; i++)
        if (fabs(s.y[i] - late) < fabs(s.y[0] - late) / M_E) {
            tau = fmax(s.x[i] - s.x[0], span / (double)s.n);
            break;
        }
    double p0[3] = {late, s.y[0], tau > 0 ? tau : 1.0};
    fit_out o = {0};
    st = nlinear(&s, 3, p0, exponential, &o);
    if (!st) {
        *out = (gs_fit_exp){.y_inf = o.p[0],
                            .y0 = o.p[1],
                            .tau = o.p[2],
                            .y_inf_err = o.err[0],
                            .y0_err = o.err[1],
                            .tau_err = o.err[2],
                            .rss = o.rss,
                            .rms = o.rms,
                            .points = o.points,
                            .iterations = o.iterations,
                            .converged = o.converged};
        /* A time constant far beyond the data means the series has no visible limit. */
        if (!(o.p[2] > 0 && o.p[2] < 100 * (span > 0 ? span : 1)))
            out->converged = 0;
        if (!out->converged)
            st = gs_error(GS_ERR_NUMERIC, "exponential fit: no convergence (tau %g, %zu iter)",
                          o.p[2], o.iterations);
    }
    free(s.x);
    return st;
}

/* low + (high - low) / (1 + exp(-(x - c_mid) / width)) */
static double sigmoid(const double *p, double x, double *grad)
{
    double lo = p[0], hi = p[1], c0 = p[2], w = p[3];
    if (grad) {
        double u = (x - c0) / w, g = 1 / (1 + exp(-u));
        double dg = g * (1 - g); /* dg/du */
        grad[0] = 1 - g;
        grad[1] = g;
        grad[2] = -(hi - lo) * dg / w;
        grad[3] = -(hi - lo) * dg * u / w;
    }
    return lo + (hi - lo) / (1 + exp(-(x - c0) / w));
}

gs_status gs_fit_sigmoid_compute(size_t n, const double *c, const double *y, gs_fit_sigmoid *out)
{
    series s;
    gs_status st = gather(out, n, c, y, 5, &s, "sigmoid fit");
    if (st)
        return st;
    double lo = INFINITY, hi = -INFINITY, cmin = INFINITY, cmax = -INFINITY;
    for (size_t i = 0; i < s.n; i++) {
        lo = fmin(lo, s.y[i]);
        hi = fmax(hi, s.y[i]);
        cmin = fmin(cmin, s.x[i]);
        cmax = fmax(cmax, s.x[i]);
    }
    /* Start at the point nearest half height. */
    double mid = 0.5 * (lo + hi), c0 = 0.5 * (cmin + cmax), best = INFINITY;
    for (size_t i = 0; i < s.n; i++)
        if (fabs(s.y[i] - mid) < best) {
            best = fabs(s.y[i] - mid);
            c0 = s.x[i];
        }
    double range = cmax - cmin > 0 ? cmax - cmin : 1;
    double p0[4] = {lo, hi, c0, range / 10};
    fit_out o = {0};
    st = nlinear(&s, 4, p0, sigmoid, &o);
    if (!st) {
        *out = (gs_fit_sigmoid){.low = o.p[0],
                                .high = o.p[1],
                                .c_mid = o.p[2],
                                .width = o.p[3],
                                .low_err = o.err[0],
                                .high_err = o.err[1],
                                .c_mid_err = o.err[2],
                                .width_err = o.err[3],
                                .rss = o.rss,
                                .rms = o.rms,
                                .points = o.points,
                                .iterations = o.iterations,
                                .converged = o.converged};
        if (!out->converged)
            st = gs_error(GS_ERR_NUMERIC, "sigmoid fit: no convergence after %zu iterations",
                          o.iterations);
    }
    free(s.x);
    return st;
}

/* Linear least squares of y = b + d sqrt(max(C - ct, 0)) for fixed ct; returns the rss. */
static double sqrt_rss(const series *s, double ct, double *b, double *d)
{
    double s1 = 0, sx = 0, sxx = 0, sy = 0, sxy = 0;
    for (size_t i = 0; i < s->n; i++) {
        double q = s->x[i] > ct ? sqrt(s->x[i] - ct) : 0.0;
        s1 += 1;
        sx += q;
        sxx += q * q;
        sy += s->y[i];
        sxy += q * s->y[i];
    }
    double det = s1 * sxx - sx * sx;
    if (det > 1e-300) {
        *d = (s1 * sxy - sx * sy) / det;
        *b = (sy - *d * sx) / s1;
    } else { /* every point at or below ct: a constant */
        *d = 0;
        *b = sy / s1;
    }
    double rss = 0;
    for (size_t i = 0; i < s->n; i++) {
        double q = s->x[i] > ct ? sqrt(s->x[i] - ct) : 0.0;
        double r = *b + *d * q - s->y[i];
        rss += r * r;
    }
    return rss;
}

gs_status gs_fit_reis_mullin(size_t n, const double *c, const double *y, gs_fit_sqrt *out)
{
    series s;
    gs_status st = gather(out, n, c, y, 3, &s, "Reis-Mullin fit");
    if (st)
        return st;
    double cmin = INFINITY, cmax = -INFINITY;
    for (size_t i = 0; i < s.n; i++) {
        cmin = fmin(cmin, s.x[i]);
        cmax = fmax(cmax, s.x[i]);
    }
    const int steps = 400;
    double h = (cmax - cmin) / steps, best_ct = cmin, best = INFINITY, b, d;
    for (int k = 0; k < steps; k++) {
        double ct = cmin + h * k;
        double r = sqrt_rss(&s, ct, &b, &d);
        if (r < best) {
            best = r;
            best_ct = ct;
        }
    }
    /* Golden section on [best - h, best + h]. */
    double lo = fmax(cmin - h, best_ct - h), hi = fmin(cmax, best_ct + h);
    const double g = 0.5 * (sqrt(5.0) - 1);
    double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    double f1 = sqrt_rss(&s, x1, &b, &d), f2 = sqrt_rss(&s, x2, &b, &d);
    for (int it = 0; it < 80 && hi - lo > 1e-14 * (fabs(cmax) + 1); it++) {
        if (f1 < f2) {
            hi = x2, x2 = x1, f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = sqrt_rss(&s, x1, &b, &d);
        } else {
            lo = x1, x1 = x2, f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = sqrt_rss(&s, x2, &b, &d);
        }
    }
    double ct = f1 < f2 ? x1 : x2;
    if (fmin(f1, f2) > best)
        ct = best_ct;
    double rss = sqrt_rss(&s, ct, &b, &d);
    *out = (gs_fit_sqrt){
        .b = b, .d = d, .c_t = ct, .rss = rss, .rms = sqrt(rss / (double)s.n), .points = s.n};
    free(s.x);
    return GS_OK;
}
