/* `granseg claims`: the records' presets as one study (run through gs_study_execute, as
   `granseg paper` runs them), drawn from the store into DIR/data/, then every record's sources
   read from there, its number and criterion evaluated, and the table written. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "granseg/atomic_file.h"
#include "granseg/claims.h"
#include "granseg/csv.h"
#include "granseg/execute.h"
#include "granseg/fs_util.h"
#include "granseg/path.h"
#include "granseg/study.h"

/* What evaluating one source gives. */
typedef struct source_result {
    double value, se;
    size_t points, min_runs, missing, members;
    double area; /* the tray's area of its members [m^2] (0: none) */
    double duration;
    char note[256];
    int coarse; /* a midpoint the grid cannot place */
} source_result;

typedef struct claim_result {
    double value, se;
    char verdict[16];
    char note[1024];
    char seeds[32];
} claim_result;

typedef struct context {
    const gs_claims *claims;
    gs_study study;
    int have_study;
    char data[PATH_MAX];
    const char *tests_dir;
    claim_result *results;
    /* each test binary's output, run once however many records read it */
    struct {
        char test[64];
        char *text;
    } runs[16];
    size_t n_runs;
} context;

static int same_file(const char *a, const char *b)
{
    char ra[PATH_MAX], rb[PATH_MAX];
    if (!realpath(a, ra) || !realpath(b, rb))
        return strcmp(a, b) == 0;
    return strcmp(ra, rb) == 0;
}

static long figure_of(const context *cx, const char *preset)
{
    for (size_t f = 0; cx->have_study && f < cx->study.n_figures; f++)
        if (same_file(cx->study.figures[f].preset, preset))
            return (long)f;
    return -1;
}

static int values_equal(const char *a, const char *b)
{
    char *ea, *eb;
    double x = strtod(a, &ea), y = strtod(b, &eb);
    if (ea != a && !*ea && eb != b && !*eb)
        return fabs(x - y) <= 1e-9 * fmax(fabs(x), fabs(y));
    return strcasecmp(a, b) == 0;
}

/* Whether member m has every "key=value" of the selection; GS_ERR_PARSE for a key that is not
   swept. */
static gs_status selected(const gs_study_figure *fig, const gs_member *m, const char *select,
                          const char *where, int *yes)
{
    *yes = 1;
    char buf[256];
    snprintf(buf, sizeof buf, "%s", select);
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok;
         tok = strtok_r(NULL, ",", &save)) {
        while (*tok == ' ')
            tok++;
        char *eq = strchr(tok, '=');
        if (!eq)
            return gs_error(GS_ERR_PARSE, "%s: '%s' is not key=value", where, tok);
        *eq = 0;
        char *key = tok, *v = eq + 1;
        for (char *e = key + strlen(key); e > key && e[-1] == ' ';)
            *--e = 0;
        while (*v == ' ')
            v++;
        size_t a = 0;
        while (a < fig->sweep.n_axes && strcasecmp(fig->sweep.axes[a].key, key) != 0)
            a++;
        if (a == fig->sweep.n_axes)
            return gs_error(GS_ERR_PARSE, "%s: '%s' is not a swept key of %s", where, key,
                            fig->preset);
        if (!values_equal(fig->sweep.axes[a].values[m->value[a]], v))
            *yes = 0;
    }
    return GS_OK;
}

static double member_x(const gs_study_figure *fig, const gs_member *m)
{
    if (strcasecmp(fig->sweep.x, "compacity") == 0)
        return m->compacity;
    for (size_t a = 0; a < fig->sweep.n_axes; a++)
        if (strcasecmp(fig->sweep.axes[a].key, fig->sweep.x) == 0)
            return strtod(fig->sweep.axes[a].values[m->value[a]], NULL) * fig->sweep.x_scale;
    return m->compacity;
}

/* One member's number of a series kind from its series.csv; NaN when it is not stored. */
static gs_status member_number(const char *dir, const gs_member *m, const char *measure,
                               const gs_claim_source *src, double *out, int *stored)
{
    char path[PATH_MAX];
    *out = NAN;
    *stored = 0;
    if (gs_path_format(path, sizeof path, "%s/%s/.done", dir, m->dir))
        return gs_error(GS_ERR_INVALID, "%s: the path is too long", dir);
    FILE *done = fopen(path, "r");
    if (!done)
        return GS_OK;
    fclose(done);
    gs_path_format(path, sizeof path, "%s/%s/series.csv", dir, m->dir);
    gs_csv_table tab;
    gs_status s = gs_csv_read(path, &tab);
    if (s)
        return s;
    *stored = 1;
    char num[64], den[64] = "";
    const char *slash = strchr(measure, '/');
    snprintf(num, sizeof num, "%.*s", slash ? (int)(slash - measure) : (int)strlen(measure),
             measure);
    if (slash)
        snprintf(den, sizeof den, "%s", slash + 1);
    const double *t = gs_csv_table_column(&tab, "t");
    const double *a = gs_csv_table_column(&tab, num);
    const double *b = slash ? gs_csv_table_column(&tab, den) : NULL;
    if (!t || !a || (slash && !b)) {
        s = gs_error(GS_ERR_INVALID, "%s has no column '%s'", path, !a ? num : den);
    } else if (!slash) {
        s = gs_claim_series_number(src->kind, t, a, tab.n_rows, src->t, out);
    } else if (strcmp(src->kind, "late") == 0) {
        double x = NAN, y = NAN;
        s = gs_claim_series_number("late", t, a, tab.n_rows, 0, &x);
        if (!s)
            s = gs_claim_series_number("late", t, b, tab.n_rows, 0, &y);
        *out = s ? NAN : x / y;
    } else {
        double *r = malloc((tab.n_rows + 1) * sizeof *r);
        if (!r) {
            s = gs_error(GS_ERR_NOMEM, "claims: cannot allocate");
        } else {
            for (size_t i = 0; i < tab.n_rows; i++)
                r[i] = b[i] != 0 ? a[i] / b[i] : NAN;
            s = gs_claim_series_number(src->kind, t, r, tab.n_rows, src->t, out);
            free(r);
        }
    }
    gs_csv_table_free(&tab);
    return s;
}

/* Whether the member's series.csv has the measure's column (each of a/b's), before any run. */
static gs_status measure_check(const gs_scene *sc, const char *measure, const char *file, int line,
                               const char *id, char source)
{
    char cols[4096], want[64];
    gs_status s = gs_scene_series_columns(sc, cols, sizeof cols);
    if (s)
        return s;
    for (const char *m = measure; *m;) {
        size_t k = strcspn(m, "/");
        snprintf(want, sizeof want, "%.*s", (int)k, m);
        int found = 0;
        for (const char *c = cols; *c && !found;) {
            size_t w = strcspn(c, ",");
            found = w == strlen(want) && strncmp(c, want, w) == 0;
            c += w + (c[w] == ',');
        }
        if (!found)
            return gs_error(GS_ERR_PARSE,
                            "%s:%d: [%s] %c.measure: '%s' is not a series.csv column of its "
                            "preset's members (their columns: %s)",
                            file, line, id, source, want, cols);
        m += k + (m[k] == '/');
    }
    return GS_OK;
}

static int is_series_kind(const char *k)
{
    return strcmp(k, "late") == 0 || strcmp(k, "first") == 0 || strcmp(k, "rise_in_time") == 0 ||
           strcmp(k, "rise_at") == 0 || strcmp(k, "slope") == 0;
}

static int by_x(const void *pa, const void *pb)
{
    const gs_claim_point *a = pa, *b = pb;
    return (a->x > b->x) - (a->x < b->x);
}

/* The test binary's verdict on its case: 1 passed, 0 failed, NaN not run. */
/* The test binary's output, run at its first record (NULL when it cannot be run). */
static const char *test_output(context *cx, const char *test)
{
    for (size_t i = 0; i < cx->n_runs; i++)
        if (strcmp(cx->runs[i].test, test) == 0)
            return cx->runs[i].text;
    char cmd[PATH_MAX + 96];
    snprintf(cmd, sizeof cmd, "'%s/%s' 2>&1", cx->tests_dir, test);
    FILE *p = popen(cmd, "r");
    char *text = NULL;
    size_t used = 0, cap = 0;
    char buf[4096];
    for (size_t got; p && (got = fread(buf, 1, sizeof buf, p)) > 0;) {
        if (used + got + 1 > cap) {
            char *more = realloc(text, cap = 2 * (used + got + 1));
            if (!more)
                break;
            text = more;
        }
        memcpy(text + used, buf, got);
        used += got;
        text[used] = 0;
    }
    if (p)
        pclose(p);
    if (cx->n_runs < sizeof cx->runs / sizeof *cx->runs) {
        snprintf(cx->runs[cx->n_runs].test, sizeof cx->runs[0].test, "%s", test);
        cx->runs[cx->n_runs++].text = text;
    }
    return text;
}

/* The test binary's verdict on its case, from the lines cmocka prints: 1 passed, 0 failed,
   NaN not run. */
static double test_result(context *cx, const gs_claim_source *src, char *note, size_t size)
{
    if (!cx->tests_dir) {
        snprintf(note, size, "not run: --tests DIR not given");
        return NAN;
    }
    const char *text = test_output(cx, src->test);
    double result = NAN;
    size_t k = strlen(src->test_case);
    for (const char *line = text; line && *line;) {
        const char *end = strchr(line, '\n');
        size_t n = end ? (size_t)(end - line) : strlen(line);
        const char *name = strstr(line, src->test_case);
        if (name && name + k <= line + n && (name[k] == '\n' || name[k] == 0 || name[k] == ' ')) {
            if (strncmp(line, "[       OK ]", 12) == 0)
                result = 1;
            else if (strncmp(line, "[  FAILED  ]", 12) == 0)
                result = 0;
        }
        line += n + (end != NULL);
    }
    if (!text)
        snprintf(note, size, "cannot run %s", src->test);
    else if (isnan(result))
        snprintf(note, size, "%s printed no result for %s", src->test, src->test_case);
    return result;
}

static gs_status eval_source(context *cx, const gs_claim_record *c, int k, source_result *r)
{
    const gs_claim_source *src = &c->src[k];
    memset(r, 0, sizeof *r);
    r->value = r->se = NAN;
    char where[PATH_MAX + 64];
    snprintf(where, sizeof where, "%s:%d: [%s] %c.select", cx->claims->file, src->line, c->id,
             'a' + k);
    if (strcmp(src->kind, "test") == 0) {
        r->value = test_result(cx, src, r->note, sizeof r->note);
        r->se = 0;
        return GS_OK;
    }
    if (strcmp(src->kind, "verdicts") == 0) {
        char buf[256];
        snprintf(buf, sizeof buf, "%s", src->of);
        r->value = 0;
        r->se = 0;
        for (char *save = NULL, *tok = strtok_r(buf, ", ", &save); tok;
             tok = strtok_r(NULL, ", ", &save)) {
            size_t i = gs_claims_find(cx->claims, tok);
            if (i == cx->claims->n)
                return gs_error(GS_ERR_PARSE, "%s:%d: [%s] %c.of: no record '%s'", cx->claims->file,
                                src->line, c->id, 'a' + k, tok);
            const char *v = cx->results[i].verdict;
            if (!v[0] || strcmp(cx->claims->items[i].src[0].kind, "verdicts") == 0)
                return gs_error(GS_ERR_PARSE, "%s:%d: [%s] %c.of: '%s' is itself a verdicts record",
                                cx->claims->file, src->line, c->id, 'a' + k, tok);
            r->value += strcmp(v, "reproduced") == 0;
            if (strcmp(v, "undecided") == 0 || strcmp(v, "not evaluated") == 0)
                r->value = NAN;
        }
        return GS_OK;
    }
    long fi = figure_of(cx, src->preset);
    if (fi < 0)
        return gs_error(GS_ERR_INVALID, "%s: the preset %s is not in the study", where,
                        src->preset);
    const gs_study_figure *fig = &cx->study.figures[fi];
    char dir[PATH_MAX];
    gs_status s = gs_path_join(dir, sizeof dir, cx->data, fig->dir);
    const char *measure = src->measure[0] ? src->measure : fig->sweep.measure;
    gs_claim_point pts[GS_CLAIM_MAX_POINTS];
    size_t np = 0;
    for (size_t mi = 0; !s && mi < fig->n_members; mi++) {
        const gs_member *m = &fig->members[mi];
        int yes;
        if ((s = selected(fig, m, src->select, where, &yes)) || !yes)
            continue;
        const gs_scene *sc = cx->study.items[fig->first_item + mi].scene;
        if (!r->members && strcmp(src->kind, "peak") != 0 && strcmp(src->kind, "count") != 0 &&
            (s = measure_check(sc, measure, cx->claims->file, src->line, c->id, 'a' + k)))
            break;
        r->area = sc->sim.lx * sc->sim.ly;
        r->duration = sc->run.duration;
        r->members++;
        double x = member_x(fig, m), v = NAN;
        int stored = 0;
        if (strcmp(src->kind, "peak") == 0 || strcmp(src->kind, "count") == 0) {
            char done[PATH_MAX];
            gs_path_format(done, sizeof done, "%s/%s/.done", dir, m->dir);
            FILE *f = fopen(done, "r");
            stored = f != NULL;
            if (f)
                fclose(f);
            v = 0;
        } else {
            const char *kind = is_series_kind(src->kind)                   ? src->kind
                               : strcmp(src->kind, "first_curve_max") == 0 ? "first"
                                                                           : "late";
            gs_claim_source one = *src;
            snprintf(one.kind, sizeof one.kind, "%s", kind);
            s = member_number(dir, m, measure, &one, &v, &stored);
            if (s) {
                char why[1200];
                snprintf(why, sizeof why, "%s", gs_last_error());
                s = gs_error(s, "%s:%d: [%s] %c: %s", cx->claims->file, src->line, c->id, 'a' + k,
                             why);
            }
        }
        /* a point for every selected abscissa, stored or not: a record's selection is checked
           on an empty store as on a full one */
        size_t p = 0;
        while (p < np && fabs(pts[p].x - x) > 1e-9 * fmax(1, fabs(x)))
            p++;
        if (p == np) {
            if (np == GS_CLAIM_MAX_POINTS)
                return gs_error(GS_ERR_INVALID, "%s: more than %d points", where,
                                GS_CLAIM_MAX_POINTS);
            pts[np++] = (gs_claim_point){.x = x};
        }
        if (!stored)
            r->missing++;
        else if (pts[p].n < GS_CLAIM_MAX_RUNS)
            pts[p].y[pts[p].n++] = v;
    }
    if (s)
        return s;
    if (r->members == 0)
        return gs_error(GS_ERR_PARSE, "%s = %s: selects no member of %s", where, src->select,
                        fig->preset);
    qsort(pts, np, sizeof *pts, by_x);
    r->points = np;
    r->min_runs = np ? pts[0].n : 0;
    for (size_t p = 0; p < np; p++)
        r->min_runs = pts[p].n < r->min_runs ? pts[p].n : r->min_runs;
    if (r->missing)
        return GS_OK;
    if (is_series_kind(src->kind)) {
        if (np != 1)
            return gs_error(GS_ERR_PARSE, "%s: %c.kind = %s needs one point, the selection has %zu",
                            where, 'a' + k, src->kind, np);
        gs_claim_point_mean(&pts[0], &r->value, &r->se);
    } else if (strcmp(src->kind, "midpoint") == 0 || strcmp(src->kind, "sqrt_onset") == 0) {
        size_t across;
        s = gs_claim_fit_number(src->kind, pts, np, GS_CLAIM_BOOTSTRAP_SEED, &r->value, &r->se,
                                &across, r->note, sizeof r->note);
        r->coarse = strcmp(src->kind, "midpoint") == 0 && across < 3;
    } else if (strcmp(src->kind, "fit_rms_ratio") == 0) {
        s = gs_claim_fit_rms_ratio(pts, np, &r->value);
    } else if (strcmp(src->kind, "peak") == 0 || strcmp(src->kind, "count") == 0) {
        char path[PATH_MAX];
        gs_csv_table tab;
        if (!(s = gs_path_join(path, sizeof path, dir, "peaks.csv")))
            s = gs_csv_read(path, &tab);
        if (s)
            return s;
        const double *xs = gs_csv_table_column(&tab, "x");
        if (strcmp(src->kind, "count") == 0) {
            r->value = 0;
            r->se = 0;
            for (size_t row = 0; !s && row < tab.n_rows; row++) {
                double vals[64];
                const char *names[64];
                size_t nc = tab.n_columns < 64 ? tab.n_columns : 64;
                for (size_t col = 0; col < nc; col++) {
                    names[col] = tab.names[col];
                    vals[col] = tab.columns[col][row];
                }
                double hit;
                char why[256];
                if (gs_claim_expr(src->where, names, vals, nc, &hit, why, sizeof why))
                    s = gs_error(GS_ERR_PARSE, "%s:%d: [%s] %c.where: %s", cx->claims->file,
                                 src->line, c->id, 'a' + k, why);
                else
                    r->value += !isnan(hit) && hit != 0;
            }
        } else {
            char col[64], err[72];
            const char *prefix = strcmp(src->peak, "left") == 0    ? "left_"
                                 : strcmp(src->peak, "right") == 0 ? "right_"
                                                                   : "";
            snprintf(col, sizeof col, "%s%s", prefix, src->field[0] ? src->field : "position");
            snprintf(err, sizeof err, "%s_err", col);
            const double *v = gs_csv_table_column(&tab, col), *e = gs_csv_table_column(&tab, err);
            if (np != 1 || !xs || !v || !e) {
                s = gs_error(GS_ERR_PARSE, "%s: a peak needs one point and %s's column %s", where,
                             path, col);
            } else {
                for (size_t row = 0; row < tab.n_rows; row++)
                    if (fabs(xs[row] - pts[0].x) <= 1e-6 * fmax(1, fabs(pts[0].x))) {
                        r->value = v[row];
                        r->se = r->min_runs >= 2 ? e[row] : NAN;
                    }
            }
        }
        gs_csv_table_free(&tab);
    } else {
        s = gs_claim_curve_number(src->kind, pts, np, &r->value, &r->se);
        if (s) {
            char why[512];
            snprintf(why, sizeof why, "%s", gs_last_error());
            s = gs_error(GS_ERR_PARSE, "%s: %s", where, why);
        }
    }
    return s;
}

static void append(char *note, size_t size, const char *text)
{
    if (!text[0])
        return;
    size_t used = strlen(note);
    snprintf(note + used, size - used, "%s%s", used ? "; " : "", text);
}

static gs_status eval_claim(context *cx, const gs_claim_record *c, claim_result *out)
{
    memset(out, 0, sizeof *out);
    out->value = out->se = NAN;
    snprintf(out->seeds, sizeof out->seeds, "%s", c->seeds[0] ? c->seeds : "-");
    if (c->not_checked[0]) {
        snprintf(out->verdict, sizeof out->verdict, "not checked");
        snprintf(out->note, sizeof out->note, "%s", c->not_checked);
        return GS_OK;
    }
    const char *names[] = {"a", "a_se", "b", "b_se", "c", "c_se", "d", "d_se", "value", "se"};
    double vals[10], errs[10];
    for (int i = 0; i < 10; i++)
        vals[i] = errs[i] = NAN;
    int missing = 0, coarse = 0;
    size_t seeds_found = (size_t)-1;
    double area = 0;
    for (int k = 0; k < GS_CLAIM_SOURCES; k++) {
        if (!c->src[k].given)
            continue;
        source_result r;
        gs_status s = eval_source(cx, c, k, &r);
        if (s)
            return s;
        vals[2 * k] = r.value;
        vals[2 * k + 1] = r.se;
        errs[2 * k] = r.se;
        errs[2 * k + 1] = 0;
        if (r.missing) {
            char m[128];
            snprintf(m, sizeof m, "%c: %zu of %zu runs not stored", 'a' + k, r.missing, r.members);
            append(out->note, sizeof out->note, m);
            missing = 1;
        }
        if (r.members && r.min_runs < seeds_found)
            seeds_found = r.min_runs;
        if (r.area > 0 && (area == 0 || r.area < area))
            area = r.area;
        coarse |= r.coarse;
        if (r.note[0]) {
            char m[300];
            snprintf(m, sizeof m, "%c: %s", 'a' + k, r.note);
            append(out->note, sizeof out->note, m);
        }
    }
    if (seeds_found != (size_t)-1 && seeds_found > 0)
        snprintf(out->seeds, sizeof out->seeds, "%zu", seeds_found);
    double paper = strcmp(c->paper_tray, "full") == 0      ? 0.18 * 0.09
                   : strcmp(c->paper_tray, "quarter") == 0 ? 0.09 * 0.045
                                                           : 0;
    if (area > 0 && paper > 0 && area < paper * (1 - 1e-6)) {
        char m[128];
        snprintf(m, sizeof m, "a smaller system than the paper's: %.3g of its tray's area",
                 area / paper);
        append(out->note, sizeof out->note, m);
    }
    if (missing) {
        snprintf(out->verdict, sizeof out->verdict, "not evaluated");
        return GS_OK;
    }
    char why[256];
    if (gs_claim_propagate(c->number, names, vals, errs, 8, &out->value, &out->se, why, sizeof why))
        return gs_error(GS_ERR_PARSE, "%s:%d: [%s] number: %s", cx->claims->file,
                        c->number_line ? c->number_line : c->line, c->id, why);
    vals[8] = out->value;
    vals[9] = out->se;
    double yes = NAN, partly = NAN;
    gs_claim_expr(c->criterion, names, vals, 10, &yes, why, sizeof why);
    if (c->partly[0])
        gs_claim_expr(c->partly, names, vals, 10, &partly, why, sizeof why);
    const char *v = !isnan(yes) && yes != 0 ? "reproduced"
                    : isnan(yes)            ? "undecided"
                    : !c->partly[0]         ? "differs"
                    : isnan(partly)         ? "undecided"
                    : partly != 0           ? "partly"
                                            : "differs";
    int undecided = isnan(yes) || (!yes && c->partly[0] && isnan(partly));
    if (coarse && !undecided) {
        v = "undecided";
        undecided = 1;
        append(out->note, sizeof out->note, "no verdict on a midpoint the grid cannot place");
    }
    if (undecided && seeds_found == 1)
        append(out->note, sizeof out->note, "one seed per point: no standard error");
    snprintf(out->verdict, sizeof out->verdict, "%s", v);
    return GS_OK;
}

static void csv_text(FILE *f, const char *s, int last)
{
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s, f);
    }
    fputs(last ? "\"\n" : "\",", f);
}

/* Text in a Markdown table cell: '|' escaped, and outside a code span '<' as an entity, so
   that "<x_c>" reads as text, not as an HTML tag (a code span shows entities literally). */
static void md_cell(FILE *f, const char *s, int code)
{
    for (; *s; s++) {
        if (*s == '|')
            fputc('\\', f);
        if (*s == '<' && !code)
            fputs("&lt;", f);
        else
            fputc(*s == '\n' ? ' ' : *s, f);
    }
}

static void md_text(FILE *f, const char *s)
{
    md_cell(f, s, 0);
}

/* The size, duration and seeds of a row, each left out where the record gives none. */
static void md_system(FILE *f, const gs_claim_record *c, const char *seeds)
{
    int any = 0;
    if (c->size[0] && strcmp(c->size, "-") != 0)
        md_text(f, c->size), any = 1;
    if (c->duration[0] && strcmp(c->duration, "-") != 0) {
        fputs(any ? ", " : "", f);
        md_text(f, c->duration);
        any = 1;
    }
    if (seeds[0] && strcmp(seeds, "-") != 0) {
        fprintf(f, "%s%s seed%s", any ? ", " : "", seeds, strcmp(seeds, "1") == 0 ? "" : "s");
        any = 1;
    }
    if (!any)
        fputc('-', f);
}

static void format_number(char *out, size_t size, double v, const char *fmt)
{
    if (isnan(v))
        snprintf(out, size, "-");
    else
        snprintf(out, size, fmt, v);
}

static gs_status write_tables(const context *cx, const char *out_dir, const gs_claims_request *req)
{
    char path[PATH_MAX];
    gs_atomic_file *f;
    gs_status s = gs_path_join(path, sizeof path, out_dir, "claims.csv");
    if (!s)
        s = gs_atomic_open(path, &f);
    if (s)
        return s;
    FILE *o = gs_atomic_stream(f);
    fprintf(o, "id,quote,place,number,uncertainty,criterion,verdict,size,duration,seeds,note\n");
    for (size_t i = 0; i < cx->claims->n; i++) {
        const gs_claim_record *c = &cx->claims->items[i];
        const claim_result *r = &cx->results[i];
        char num[32], unc[32];
        format_number(num, sizeof num, r->value, "%.4g");
        format_number(unc, sizeof unc, r->se, "%.2g");
        csv_text(o, c->id, 0);
        csv_text(o, c->quote, 0);
        csv_text(o, c->place, 0);
        fprintf(o, "%s,%s,", num, unc);
        csv_text(o, c->not_checked[0] ? "-" : c->criterion, 0);
        csv_text(o, r->verdict, 0);
        csv_text(o, c->size[0] ? c->size : "-", 0);
        csv_text(o, c->duration[0] ? c->duration : "-", 0);
        csv_text(o, r->seeds, 0);
        char note[1600];
        snprintf(note, sizeof note, "%s%s%s", c->note, c->note[0] && r->note[0] ? "; " : "",
                 r->note);
        csv_text(o, note, 1);
    }
    if ((s = gs_atomic_commit(f)))
        return s;
    if ((s = gs_path_join(path, sizeof path, out_dir, "claims.md")) ||
        (s = gs_atomic_open(path, &f)))
        return s;
    o = gs_atomic_stream(f);
    /* a table evaluated at another numerical method says so above its rows, so that it is
       never taken for the presets' own */
    if (req->n_sets) {
        fprintf(o, "Every preset evaluated with");
        for (size_t i = 0; i < req->n_sets; i++)
            fprintf(o, "%s `%s`", i ? "," : "", req->sets[i]);
        fprintf(o, ".\n\n");
    }
    static const char *const kinds[] = {"reproduced", "partly",        "differs",
                                        "undecided",  "not evaluated", "not checked"};
    fprintf(o, "| id | the paper | where | number | criterion | verdict | size, duration, seeds "
               "| note |\n|---|---|---|---|---|---|---|---|\n");
    size_t count[6] = {0};
    for (size_t i = 0; i < cx->claims->n; i++) {
        const gs_claim_record *c = &cx->claims->items[i];
        const claim_result *r = &cx->results[i];
        for (int k = 0; k < 6; k++)
            count[k] += strcmp(r->verdict, kinds[k]) == 0;
        char num[32], unc[32];
        format_number(num, sizeof num, r->value, "%.4g");
        format_number(unc, sizeof unc, r->se, "%.2g");
        fprintf(o, "| %s | ", c->id);
        md_text(o, c->quote);
        fputs(" | ", o);
        md_text(o, c->place);
        if (isnan(r->value))
            fputs(" | - | `", o);
        else if (isnan(r->se) || r->se == 0)
            fprintf(o, " | %s | `", num);
        else
            fprintf(o, " | %s +- %s | `", num, unc);
        md_cell(o, c->not_checked[0] ? "-" : c->criterion, 1);
        if (c->partly[0]) {
            fputs("` (partly: `", o);
            md_cell(o, c->partly, 1);
            fputs("`)", o);
        } else {
            fputs("`", o);
        }
        fprintf(o, " | **%s** | ", r->verdict);
        md_system(o, c, r->seeds);
        fputs(" | ", o);
        md_text(o, c->note);
        if (c->note[0] && r->note[0])
            fputs("; ", o);
        md_text(o, r->note);
        fputs(" |\n", o);
    }
    fprintf(o, "\n%zu records:", cx->claims->n);
    for (int k = 0; k < 6; k++)
        fprintf(o, "%s %zu %s", k ? "," : "", count[k], kinds[k]);
    fputs(".\n", o);
    return gs_atomic_commit(f);
}

gs_status gs_claims_execute(const gs_claims_request *req, int *bad_request)
{
    *bad_request = 0;
    gs_claims claims;
    gs_status s = gs_claims_load(req->records, &claims);
    if (!s && req->only && (s = gs_claims_select(&claims, req->only)))
        gs_claims_free(&claims);
    if (s) {
        *bad_request = s == GS_ERR_PARSE;
        return s;
    }
    context cx = {.claims = &claims, .tests_dir = req->tests_dir};
    const char *out_dir = req->out_dir ? req->out_dir : "output/claims";
    const char *store = req->store ? req->store : "output/runs";
    const char **presets = calloc(claims.n * GS_CLAIM_SOURCES + 1, sizeof *presets);
    cx.results = calloc(claims.n, sizeof *cx.results);
    size_t np = 0;
    if (!presets || !cx.results)
        s = gs_error(GS_ERR_NOMEM, "claims: cannot allocate");
    for (size_t i = 0; !s && i < claims.n; i++)
        for (int k = 0; k < GS_CLAIM_SOURCES; k++) {
            const char *p = claims.items[i].src[k].preset;
            if (!p[0] || claims.items[i].not_checked[0])
                continue;
            size_t j = 0;
            while (j < np && !same_file(presets[j], p))
                j++;
            if (j == np)
                presets[np++] = p;
        }
    if (!s && np) {
        s = gs_study_load(presets, np, req->sets, req->n_sets, &cx.study);
        cx.have_study = !s;
        *bad_request = s != GS_OK;
    }
    if (!s && req->plan) {
        if (cx.have_study)
            gs_study_print(&cx.study, stdout);
        else
            printf("the records read no stored runs\n");
        gs_study_free(&cx.study);
        free(presets);
        free(cx.results);
        gs_claims_free(&claims);
        return GS_OK;
    }
    if (!s)
        s = gs_path_join(cx.data, sizeof cx.data, out_dir, "data");
    if (!s)
        s = gs_fs_mkdir_p(cx.data);
    gs_status failed_sims = GS_OK;
    char failed_why[512] = "";
    if (!s && np && !req->collect) {
        char paper[PATH_MAX];
        gs_path_join(paper, sizeof paper, out_dir, "paper");
        gs_study_request sr = {.command = "paper", /* its workers run `granseg paper ... --sim K` */
                               .presets = presets,
                               .n_presets = np,
                               .sets = req->sets,
                               .n_sets = req->n_sets,
                               .store = store,
                               .out_dir = paper,
                               .action = GS_STUDY_RUN,
                               .jobs = req->jobs,
                               .cores = req->cores,
                               .quiet = req->quiet};
        int bad = 0;
        s = gs_study_execute(&sr, &bad);
        *bad_request = bad;
        /* a failed simulation leaves its records not evaluated and the table is still written,
           but the command fails; an interruption stops here */
        if (s && s != GS_ERR_INTERRUPTED && !bad) {
            failed_sims = s;
            snprintf(failed_why, sizeof failed_why, "%s", gs_last_error());
            s = GS_OK;
        }
    }
    for (size_t f = 0; !s && cx.have_study && f < cx.study.n_figures; f++) {
        char dir[PATH_MAX];
        s = gs_path_join(dir, sizeof dir, cx.data, cx.study.figures[f].dir);
        /* the preset's data is this evaluation's alone: what an earlier one drew there (at
           another method, or from runs since removed) must not stand in for runs not stored */
        if (!s)
            s = gs_fs_remove_tree(dir);
        if (!s)
            s = gs_fs_mkdir_p(dir);
        gs_aggregate_target t = {
            .preset = cx.study.figures[f].preset, .out_dir = dir, .store = store, .quiet = 1};
        /* a preset with nothing stored draws nothing: its records are not evaluated */
        if (!s)
            gs_study_draw_batch(&cx.study, f, &t, -1);
    }
    /* two passes: the records that combine other verdicts after the others */
    for (int pass = 0; !s && pass < 2; pass++)
        for (size_t i = 0; !s && i < claims.n; i++) {
            int combines = strcmp(claims.items[i].src[0].kind, "verdicts") == 0;
            if (combines == pass)
                s = eval_claim(&cx, &claims.items[i], &cx.results[i]);
        }
    if (s == GS_ERR_PARSE)
        *bad_request = 1;
    if (!s)
        s = write_tables(&cx, out_dir, req);
    if (!s && !req->quiet)
        fprintf(stderr, "granseg claims: wrote %s/claims.md and %s/claims.csv (%zu records)\n",
                out_dir, out_dir, claims.n);
    if (!s && failed_sims)
        s = gs_error(failed_sims, "%s: their records are not evaluated in %s/claims.md", failed_why,
                     out_dir);
    if (cx.have_study)
        gs_study_free(&cx.study);
    for (size_t i = 0; i < cx.n_runs; i++)
        free(cx.runs[i].text);
    free(presets);
    free(cx.results);
    gs_claims_free(&claims);
    return s;
}
