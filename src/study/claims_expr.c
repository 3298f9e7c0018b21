/* The records' expressions: a recursive-descent evaluator over numbers and named variables,
   with comparisons that stay undecided (NaN) when an operand is NaN, so that a criterion over
   a missing standard error gives no verdict instead of a false one. */
#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "granseg/claims.h"

typedef struct parser {
    const char *s, *p;
    const char *const *names;
    const double *values; /* NULL: check only */
    size_t n;
    char *why;
    size_t why_size;
    int failed;
} parser;

static double fail(parser *ps, const char *fmt, ...)
{
    if (!ps->failed) {
        va_list ap;
        va_start(ap, fmt);
        int used = vsnprintf(ps->why, ps->why_size, fmt, ap);
        va_end(ap);
        if (used >= 0 && (size_t)used < ps->why_size)
            snprintf(ps->why + used, ps->why_size - (size_t)used, " at '%s'", ps->p);
    }
    ps->failed = 1;
    return NAN;
}

static void skip(parser *ps)
{
    while (isspace((unsigned char)*ps->p))
        ps->p++;
}

/* Whether the next token is the word `w` (not a prefix of a longer name); consumes it. */
static int word(parser *ps, const char *w)
{
    skip(ps);
    size_t k = strlen(w);
    if (strncmp(ps->p, w, k) != 0 || isalnum((unsigned char)ps->p[k]) || ps->p[k] == '_')
        return 0;
    ps->p += k;
    return 1;
}

static int symbol(parser *ps, const char *sym)
{
    skip(ps);
    size_t k = strlen(sym);
    if (strncmp(ps->p, sym, k) != 0)
        return 0;
    ps->p += k;
    return 1;
}

static double expr_or(parser *ps);

static double call(parser *ps, const char *name)
{
    double arg[2] = {0, 0};
    size_t k = 0;
    if (!symbol(ps, "("))
        return fail(ps, "'(' expected after %s", name);
    do {
        if (k == 2)
            return fail(ps, "%s takes at most two arguments", name);
        arg[k++] = expr_or(ps);
    } while (symbol(ps, ","));
    if (!symbol(ps, ")"))
        return fail(ps, "')' expected");
    size_t want = strcmp(name, "min") == 0 || strcmp(name, "max") == 0 ? 2 : 1;
    if (k != want)
        return fail(ps, "%s takes %zu argument%s", name, want, want == 1 ? "" : "s");
    if (strcmp(name, "abs") == 0)
        return fabs(arg[0]);
    if (strcmp(name, "sqrt") == 0)
        return sqrt(arg[0]);
    if (strcmp(name, "log10") == 0)
        return log10(arg[0]);
    if (strcmp(name, "missing") == 0)
        return isnan(arg[0]) ? 1.0 : 0.0;
    /* min and max of a NaN are NaN: an undecided operand leaves the result undecided */
    if (isnan(arg[0]) || isnan(arg[1]))
        return NAN;
    return strcmp(name, "min") == 0 ? fmin(arg[0], arg[1]) : fmax(arg[0], arg[1]);
}

static double primary(parser *ps)
{
    skip(ps);
    if (symbol(ps, "(")) {
        double v = expr_or(ps);
        if (!symbol(ps, ")"))
            return fail(ps, "')' expected");
        return v;
    }
    if (isdigit((unsigned char)*ps->p) || *ps->p == '.') {
        char *end;
        double v = strtod(ps->p, &end);
        if (end == ps->p)
            return fail(ps, "a number expected");
        ps->p = end;
        return v;
    }
    if (isalpha((unsigned char)*ps->p) || *ps->p == '_') {
        const char *start = ps->p;
        while (isalnum((unsigned char)*ps->p) || *ps->p == '_')
            ps->p++;
        char name[64];
        snprintf(name, sizeof name, "%.*s", (int)(ps->p - start), start);
        static const char *const functions[] = {"abs", "sqrt", "min", "max", "log10", "missing"};
        for (size_t f = 0; f < sizeof functions / sizeof *functions; f++)
            if (strcmp(name, functions[f]) == 0)
                return call(ps, functions[f]);
        for (size_t i = 0; i < ps->n; i++)
            if (strcmp(name, ps->names[i]) == 0)
                return ps->values ? ps->values[i] : 1.0;
        ps->p = start;
        return fail(ps, "unknown name '%s'", name);
    }
    return fail(ps, "a number, a name or '(' expected");
}

static double unary(parser *ps)
{
    if (symbol(ps, "-"))
        return -unary(ps);
    if (word(ps, "not")) {
        double v = unary(ps);
        return isnan(v) ? NAN : (v == 0 ? 1.0 : 0.0);
    }
    return primary(ps);
}

static double power(parser *ps)
{
    double v = unary(ps);
    if (symbol(ps, "^"))
        v = pow(v, power(ps));
    return v;
}

static double product(parser *ps)
{
    double v = power(ps);
    for (;;) {
        if (symbol(ps, "*"))
            v *= power(ps);
        else if (symbol(ps, "/"))
            v /= power(ps);
        else
            return v;
    }
}

static double sum(parser *ps)
{
    double v = product(ps);
    for (;;) {
        if (symbol(ps, "+"))
            v += product(ps);
        else if (symbol(ps, "-"))
            v -= product(ps);
        else
            return v;
    }
}

static double compare(parser *ps)
{
    double v = sum(ps);
    static const char *const ops[] = {"<=", ">=", "==", "!=", "<", ">"};
    for (size_t o = 0; o < sizeof ops / sizeof *ops; o++) {
        if (!symbol(ps, ops[o]))
            continue;
        double r = sum(ps);
        if (isnan(v) || isnan(r))
            return NAN;
        switch (o) {
        case 0:
            return v <= r;
        case 1:
            return v >= r;
        case 2:
            return v == r;
        case 3:
            return v != r;
        case 4:
            return v < r;
        default:
            return v > r;
        }
    }
    return v;
}

/* Three-valued logic: false and anything is false, true or anything is true. */
static double expr_and(parser *ps)
{
    double v = compare(ps);
    while (word(ps, "and")) {
        double r = compare(ps);
        v = (v == 0 || r == 0) ? 0.0 : (isnan(v) || isnan(r)) ? NAN : 1.0;
    }
    return v;
}

static double expr_or(parser *ps)
{
    double v = expr_and(ps);
    while (word(ps, "or")) {
        double r = expr_and(ps);
        v = ((!isnan(v) && v != 0) || (!isnan(r) && r != 0)) ? 1.0
            : (isnan(v) || isnan(r))                         ? NAN
                                                             : 0.0;
    }
    return v;
}

gs_status gs_claim_expr(const char *text, const char *const *names, const double *values, size_t n,
                        double *out, char *why, size_t why_size)
{
    parser ps = {.s = text,
                 .p = text,
                 .names = names,
                 .values = values,
                 .n = n,
                 .why = why,
                 .why_size = why_size};
    double v = expr_or(&ps);
    skip(&ps);
    if (!ps.failed && *ps.p)
        fail(&ps, "an operator expected");
    if (!ps.failed && ps.s == ps.p)
        fail(&ps, "an empty expression");
    if (ps.failed)
        return GS_ERR_PARSE;
    if (out)
        *out = v;
    return GS_OK;
}

gs_status gs_claim_propagate(const char *text, const char *const *names, const double *values,
                             const double *errors, size_t n, double *value, double *error,
                             char *why, size_t why_size)
{
    gs_status s = gs_claim_expr(text, names, values, n, value, why, why_size);
    double var = 0;
    double shifted[2 * GS_CLAIM_SOURCES + 8];
    if (s || n > sizeof shifted / sizeof *shifted)
        return s ? s : GS_ERR_INVALID;
    for (size_t i = 0; i < n; i++) {
        /* only variables the expression depends on count: a NaN error of an unused one does
           not make the result's error unknown */
        memcpy(shifted, values, n * sizeof *shifted);
        double h =
            isfinite(errors[i]) && errors[i] > 0 ? errors[i] / 100 : 1e-6 * (fabs(values[i]) + 1);
        double up, down;
        shifted[i] = values[i] + h;
        gs_claim_expr(text, names, shifted, n, &up, why, why_size);
        shifted[i] = values[i] - h;
        gs_claim_expr(text, names, shifted, n, &down, why, why_size);
        double slope = (up - down) / (2 * h);
        if (isnan(values[i]) || slope == 0)
            continue;
        if (!isfinite(errors[i])) {
            var = NAN;
            continue;
        }
        var += slope * slope * errors[i] * errors[i];
    }
    *error = isnan(*value) ? NAN : sqrt(var);
    return GS_OK;
}
