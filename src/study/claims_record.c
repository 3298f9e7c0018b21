/* The records file of `granseg claims`: INI sections, one per claim, read line by line so that
   every message names the file, line and key; each expression is parsed here, before any run
   is read, so that a bad record stops the command before it costs anything. */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "granseg/claims.h"
#include "granseg/path.h"

static const char *const source_kinds[] = {
    "late",          "first",    "rise_in_time", "rise_at",    "slope",    "first_curve_max",
    "rise",          "min_step", "max_step",     "max_rel_se", "midpoint", "sqrt_onset",
    "fit_rms_ratio", "peak",     "count",        "test",       "verdicts", NULL};

/* The columns of peaks.csv that a count's `where` may name. */
static const char *const peak_columns[] = {
    "x",           "position",       "position_err",   "width",
    "width_err",   "runs",           "left_position",  "left_position_err",
    "left_width",  "left_width_err", "right_position", "right_position_err",
    "right_width", "right_width_err"};
enum { N_PEAK_COLUMNS = sizeof peak_columns / sizeof *peak_columns };

static const char *const number_names[] = {"a", "a_se", "b", "b_se", "c", "c_se", "d", "d_se"};
static const char *const criterion_names[] = {"value", "se", "a",    "a_se", "b",
                                              "b_se",  "c",  "c_se", "d",    "d_se"};

static int in_list(const char *v, const char *const *list)
{
    for (size_t i = 0; list[i]; i++)
        if (strcmp(v, list[i]) == 0)
            return 1;
    return 0;
}

static char *trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    size_t k = strlen(s);
    while (k && isspace((unsigned char)s[k - 1]))
        s[--k] = 0;
    return s;
}

#define BAD(...) (gs_error(GS_ERR_PARSE, __VA_ARGS__))

static gs_status copy(char *dst, size_t size, const char *v, const char *file, int line,
                      const char *id, const char *key)
{
    if (strlen(v) >= size)
        return BAD("%s:%d: [%s] %s: longer than %zu characters", file, line, id, key, size - 1);
    memcpy(dst, v, strlen(v) + 1);
    return GS_OK;
}

static gs_status source_key(gs_claim_record *c, const char *dir, const char *file, int line,
                            const char *key, const char *v)
{
    gs_claim_source *s = &c->src[key[0] - 'a'];
    const char *k = key + 2;
    if (!s->given)
        s->line = line;
    s->given = 1;
    if (strcmp(k, "preset") == 0) {
        if (v[0] == '/')
            return copy(s->preset, sizeof s->preset, v, file, line, c->id, key);
        if (gs_path_join(s->preset, sizeof s->preset, dir, v))
            return BAD("%s:%d: [%s] %s: the path is too long", file, line, c->id, key);
        return GS_OK;
    }
    if (strcmp(k, "select") == 0)
        return copy(s->select, sizeof s->select, v, file, line, c->id, key);
    if (strcmp(k, "measure") == 0)
        return copy(s->measure, sizeof s->measure, v, file, line, c->id, key);
    if (strcmp(k, "kind") == 0) {
        if (!in_list(v, source_kinds))
            return BAD("%s:%d: [%s] %s = %s: not a kind (late, first, rise_in_time, rise_at, "
                       "slope, first_curve_max, rise, min_step, max_step, max_rel_se, midpoint, "
                       "sqrt_onset, fit_rms_ratio, peak, count, test, verdicts)",
                       file, line, c->id, key, v);
        return copy(s->kind, sizeof s->kind, v, file, line, c->id, key);
    }
    if (strcmp(k, "t") == 0) {
        char *end;
        s->t = strtod(v, &end);
        if (end == v || *end || !(s->t >= 0))
            return BAD("%s:%d: [%s] %s = %s: not a time >= 0 [s]", file, line, c->id, key, v);
        return GS_OK;
    }
    if (strcmp(k, "peak") == 0) {
        static const char *const peaks[] = {"highest", "left", "right", NULL};
        if (!in_list(v, peaks))
            return BAD("%s:%d: [%s] %s = %s: not highest, left or right", file, line, c->id, key,
                       v);
        return copy(s->peak, sizeof s->peak, v, file, line, c->id, key);
    }
    if (strcmp(k, "field") == 0) {
        static const char *const fields[] = {"position", "width", NULL};
        if (!in_list(v, fields))
            return BAD("%s:%d: [%s] %s = %s: not position or width", file, line, c->id, key, v);
        return copy(s->field, sizeof s->field, v, file, line, c->id, key);
    }
    if (strcmp(k, "where") == 0) {
        char why[256];
        if (gs_claim_expr(v, peak_columns, NULL, N_PEAK_COLUMNS, NULL, why, sizeof why))
            return BAD("%s:%d: [%s] %s = %s: %s (its names: the columns of peaks.csv)", file, line,
                       c->id, key, v, why);
        return copy(s->where, sizeof s->where, v, file, line, c->id, key);
    }
    if (strcmp(k, "test") == 0)
        return copy(s->test, sizeof s->test, v, file, line, c->id, key);
    if (strcmp(k, "case") == 0)
        return copy(s->test_case, sizeof s->test_case, v, file, line, c->id, key);
    if (strcmp(k, "of") == 0)
        return copy(s->of, sizeof s->of, v, file, line, c->id, key);
    return BAD("%s:%d: [%s] %s: unknown key", file, line, c->id, key);
}

static gs_status expression(char *dst, size_t size, int *dline, const char *v, int number,
                            const char *file, int line, const char *id, const char *key)
{
    char why[256];
    const char *const *names = number ? number_names : criterion_names;
    size_t n = number ? sizeof number_names / sizeof *number_names
                      : sizeof criterion_names / sizeof *criterion_names;
    if (gs_claim_expr(v, names, NULL, n, NULL, why, sizeof why))
        return BAD("%s:%d: [%s] %s = %s: %s", file, line, id, key, v, why);
    *dline = line;
    return copy(dst, size, v, file, line, id, key);
}

static gs_status record_key(gs_claim_record *c, const char *dir, const char *file, int line,
                            const char *key, const char *v)
{
    if (key[0] >= 'a' && key[0] < 'a' + GS_CLAIM_SOURCES && key[1] == '.')
        return source_key(c, dir, file, line, key, v);
    struct {
        const char *name;
        char *dst;
        size_t size;
    } text[] = {{"quote", c->quote, sizeof c->quote},
                {"place", c->place, sizeof c->place},
                {"size", c->size, sizeof c->size},
                {"duration", c->duration, sizeof c->duration},
                {"seeds", c->seeds, sizeof c->seeds},
                {"note", c->note, sizeof c->note},
                {"not_checked", c->not_checked, sizeof c->not_checked}};
    for (size_t i = 0; i < sizeof text / sizeof *text; i++)
        if (strcmp(key, text[i].name) == 0)
            return copy(text[i].dst, text[i].size, v, file, line, c->id, key);
    if (strcmp(key, "paper_tray") == 0) {
        static const char *const trays[] = {"full", "quarter", "none", NULL};
        if (!in_list(v, trays))
            return BAD("%s:%d: [%s] paper_tray = %s: not full, quarter or none", file, line, c->id,
                       v);
        return copy(c->paper_tray, sizeof c->paper_tray, v, file, line, c->id, key);
    }
    if (strcmp(key, "number") == 0)
        return expression(c->number, sizeof c->number, &c->number_line, v, 1, file, line, c->id,
                          key);
    if (strcmp(key, "criterion") == 0)
        return expression(c->criterion, sizeof c->criterion, &c->criterion_line, v, 0, file, line,
                          c->id, key);
    if (strcmp(key, "partly") == 0)
        return expression(c->partly, sizeof c->partly, &c->partly_line, v, 0, file, line, c->id,
                          key);
    return BAD("%s:%d: [%s] %s: unknown key", file, line, c->id, key);
}

/* What a complete record needs, checked at its end. */
static gs_status record_check(const gs_claim_record *c, const char *file)
{
    if (!c->quote[0])
        return BAD("%s:%d: [%s] quote: missing", file, c->line, c->id);
    if (!c->place[0])
        return BAD("%s:%d: [%s] place: missing", file, c->line, c->id);
    if (c->not_checked[0])
        return GS_OK;
    if (!c->criterion[0])
        return BAD("%s:%d: [%s] criterion: missing (or not_checked with the reason)", file, c->line,
                   c->id);
    if (!c->src[0].given)
        return BAD("%s:%d: [%s] a.kind: missing: the record reads no source", file, c->line, c->id);
    for (int k = 0; k < GS_CLAIM_SOURCES; k++) {
        const gs_claim_source *s = &c->src[k];
        if (!s->given)
            continue;
        char key = (char)('a' + k);
        if (!s->kind[0])
            return BAD("%s:%d: [%s] %c.kind: missing", file, s->line, c->id, key);
        int data = strcmp(s->kind, "test") != 0 && strcmp(s->kind, "verdicts") != 0;
        if (data && !s->preset[0])
            return BAD("%s:%d: [%s] %c.preset: missing for %c.kind = %s", file, s->line, c->id, key,
                       key, s->kind);
        if (strcmp(s->kind, "test") == 0 && (!s->test[0] || !s->test_case[0]))
            return BAD("%s:%d: [%s] %c.test and %c.case: both needed for %c.kind = test", file,
                       s->line, c->id, key, key, key);
        if (strcmp(s->kind, "verdicts") == 0 && !s->of[0])
            return BAD("%s:%d: [%s] %c.of: missing for %c.kind = verdicts", file, s->line, c->id,
                       key, key);
        if (strcmp(s->kind, "count") == 0 && !s->where[0])
            return BAD("%s:%d: [%s] %c.where: missing for %c.kind = count", file, s->line, c->id,
                       key, key);
    }
    return GS_OK;
}

gs_status gs_claims_load(const char *path, gs_claims *out)
{
    memset(out, 0, sizeof *out);
    snprintf(out->file, sizeof out->file, "%s", path);
    FILE *f = fopen(path, "r");
    if (!f)
        return gs_error(GS_ERR_IO, "%s: cannot open the records", path);
    char dir[PATH_MAX];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash)
        *slash = 0;
    else
        snprintf(dir, sizeof dir, ".");
    char buf[4096];
    int line = 0;
    gs_status s = GS_OK;
    gs_claim_record *c = NULL;
    while (!s && fgets(buf, sizeof buf, f)) {
        line++;
        if (!strchr(buf, '\n') && !feof(f)) {
            s = BAD("%s:%d: a line longer than %zu characters", path, line, sizeof buf - 2);
            break;
        }
        char *l = trim(buf);
        if (!l[0] || l[0] == ';' || l[0] == '#')
            continue;
        if (l[0] == '[') {
            char *end = strchr(l, ']');
            if (!end || end[1] || end == l + 1 || end - l - 1 >= (long)sizeof c->id) {
                s = BAD("%s:%d: %s: not a section [ID] of at most %zu characters", path, line, l,
                        sizeof c->id - 1);
                break;
            }
            *end = 0;
            size_t used = gs_claims_find(out, l + 1);
            if (used < out->n)
                s = BAD("%s:%d: [%s]: the id is used by the record at line %d", path, line, l + 1,
                        out->items[used].line);
            if (!s && c)
                s = record_check(c, path);
            if (s)
                break;
            gs_claim_record *items = realloc(out->items, (out->n + 1) * sizeof *items);
            if (!items) {
                s = gs_error(GS_ERR_NOMEM, "claims: cannot allocate the records");
                break;
            }
            out->items = items;
            c = &out->items[out->n++];
            memset(c, 0, sizeof *c);
            snprintf(c->id, sizeof c->id, "%s", l + 1);
            snprintf(c->number, sizeof c->number, "a");
            c->line = line;
            continue;
        }
        char *eq = strchr(l, '=');
        if (!eq) {
            s = BAD("%s:%d: %s: not key = value", path, line, l);
            break;
        }
        *eq = 0;
        char *key = trim(l), *v = trim(eq + 1);
        if (!c) {
            s = BAD("%s:%d: %s: a key before the first [ID] section", path, line, key);
            break;
        }
        s = record_key(c, dir, path, line, key, v);
    }
    if (!s && ferror(f))
        s = gs_error(GS_ERR_IO, "%s: cannot read the records", path);
    fclose(f);
    if (!s && c)
        s = record_check(c, path);
    if (!s && out->n == 0)
        s = BAD("%s: no records", path);
    if (s)
        gs_claims_free(out);
    return s;
}

size_t gs_claims_find(const gs_claims *claims, const char *id)
{
    size_t i = 0;
    while (i < claims->n && strcmp(claims->items[i].id, id) != 0)
        i++;
    return i;
}

/* Marks every record the comma- or space-separated list names; GS_ERR_PARSE for one the file
   lacks, with `what` saying where the list came from. */
static gs_status mark_listed(const gs_claims *claims, const char *list, const char *what,
                             unsigned char *keep)
{
    char buf[1024];
    if (strlen(list) >= sizeof buf)
        return BAD("%s: %s: a list longer than %zu characters", claims->file, what, sizeof buf - 1);
    snprintf(buf, sizeof buf, "%s", list);
    for (char *save = NULL, *tok = strtok_r(buf, ", ", &save); tok;
         tok = strtok_r(NULL, ", ", &save)) {
        size_t i = gs_claims_find(claims, tok);
        if (i == claims->n)
            return BAD("%s: %s: no record '%s'", claims->file, what, tok);
        keep[i] = 1;
    }
    return GS_OK;
}

gs_status gs_claims_select(gs_claims *claims, const char *ids)
{
    unsigned char *keep = calloc(claims->n ? claims->n : 1, 1);
    if (!keep)
        return gs_error(GS_ERR_NOMEM, "claims: cannot allocate");
    gs_status s = mark_listed(claims, ids, "--only", keep);
    size_t kept = 0;
    for (size_t i = 0; i < claims->n; i++)
        kept += keep[i];
    if (!s && !kept)
        s = BAD("%s: --only: no record named", claims->file);
    /* a verdicts record counts the verdicts of others, so those are evaluated with it (a
       verdicts record may not read another, so one pass reaches every record it needs) */
    for (size_t i = 0; !s && i < claims->n; i++)
        for (int k = 0; !s && keep[i] && k < GS_CLAIM_SOURCES; k++)
            if (strcmp(claims->items[i].src[k].kind, "verdicts") == 0) {
                char what[64];
                snprintf(what, sizeof what, "[%s] %c.of", claims->items[i].id, 'a' + k);
                s = mark_listed(claims, claims->items[i].src[k].of, what, keep);
            }
    if (!s) {
        size_t n = 0;
        for (size_t i = 0; i < claims->n; i++)
            if (keep[i])
                claims->items[n++] = claims->items[i];
        claims->n = n;
    }
    free(keep);
    return s;
}

void gs_claims_free(gs_claims *claims)
{
    free(claims->items);
    claims->items = NULL;
    claims->n = 0;
}
