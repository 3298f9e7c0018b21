/* [sweep]: parsing the section into axes and options, and expanding it into members. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "granseg/path.h"
#include "granseg/plan.h"
#include "granseg/preset.h"
#include "granseg/sweep.h"

static const char *const aggregate_names[] = {"late", "series", "histogram", "none", NULL};

/* The options of [sweep] (keys without a dot). Their defaults are applied by parsing these very
   texts, so that the reference `granseg keys` prints cannot differ from what a sweep gets. */
const gs_key_doc gs_sweep_options[] = {
    {"runs", "integer", "1", "1 .. 1000", "runs per swept value, with seeds seed, seed+1, ..."},
    {"aggregate", "choice", "late", "late, series, histogram, none",
     "what the batch makes of its members: the late-time value of `measure` against x, the "
     "series against t, the Voronoi histogram and its peaks, or nothing"},
    {"measure", "string", "msw", "a series.csv column, or a/b",
     "the series.csv column aggregated; a/b: the ratio of two columns (late: of their late "
     "values; series: row by row)"},
    {"x", "string", "compacity", "compacity, or a swept key",
     "the abscissa of a late or histogram aggregate"},
    {"x_scale", "number", "1", "non-zero", "factor applied to x in the figure and the table"},
    {"x_label", "string", "", "", "the figure's x label (empty: from x)"},
    {"y_label", "string", "", "", "the figure's y label (empty: from measure)"},
    {"log_axes", "choice", "none", "none, x, y, xy",
     "logarithmic axes of the figure (a scan over decades, such as a gamma multiplier)"},
    {"fit", "name list", "none", "none, sigmoid, sqrt",
     "fits of a late aggregate: low + (high - low) / (1 + exp(-(x - x_mid) / width)), or b "
     "below x_t and b + d sqrt(x - x_t) above; written to fit_sigmoid.csv, fit_sqrt.csv"},
};
const size_t gs_sweep_option_count = sizeof gs_sweep_options / sizeof gs_sweep_options[0];

static char *trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1]))
        *--e = 0;
    return s;
}

/* Copies a value that fits; 0 when it does not. */
static int copy_text(char *dst, size_t size, const char *src)
{
    size_t n = strlen(src);
    if (n >= size)
        return 0;
    memcpy(dst, src, n + 1);
    return 1;
}

/* "file:line" of an entry, or its file alone where it has no line (an override: "--set"). */
static void where_of(const gs_preset_entry *e, gs_sweep_where where)
{
    snprintf(where, sizeof(gs_sweep_where), "%s%s%.0d", e->file, e->line > 0 ? ":" : "", e->line);
}

static int parse_number(const char *text, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text || *trim(end) != 0 || errno == ERANGE || !isfinite(v))
        return 0;
    *out = v;
    return 1;
}

static gs_status split_values(const gs_preset_entry *e, gs_sweep_axis *ax, char *buf);

/* "start:stop:step" (stop included) or "a, b, c" into the axis' value strings. */
static gs_status parse_values(const gs_preset_entry *e, gs_sweep_axis *ax)
{
    char *buf = strdup(e->value);
    if (!buf)
        return gs_error(GS_ERR_NOMEM, "cannot copy [sweep] %s", e->key);
    gs_status s = split_values(e, ax, buf);
    free(buf);
    return s;
}

static gs_status split_values(const gs_preset_entry *e, gs_sweep_axis *ax, char *buf)
{
    char *colon = strchr(buf, ':');
    ax->n = 0;
    if (colon) {
        char *second = strchr(colon + 1, ':');
        double a, b, step;
        if (!second)
            return gs_error(GS_ERR_PARSE, "%s:%d: [sweep] %s: '%s' is not start:stop:step", e->file,
                            e->line, e->key, e->value);
        *colon = *second = 0;
        if (!parse_number(trim(buf), &a) || !parse_number(trim(colon + 1), &b) ||
            !parse_number(trim(second + 1), &step))
            return gs_error(GS_ERR_PARSE, "%s:%d: [sweep] %s: '%s' is not start:stop:step", e->file,
                            e->line, e->key, e->value);
        if (!(step > 0) || b < a)
            return gs_error(GS_ERR_INVALID,
                            "%s:%d: [sweep] %s: '%s' needs step > 0 and stop >= start", e->file,
                            e->line, e->key, e->value);
        /* the stop is included when it is start + k step up to rounding */
        double count = floor((b - a) / step + 1e-9) + 1;
        if (count > GS_SWEEP_MAX_VALUES)
            return gs_error(GS_ERR_INVALID, "%s:%d: [sweep] %s: %.0f values (at most %d)", e->file,
                            e->line, e->key, count, GS_SWEEP_MAX_VALUES);
        for (size_t i = 0; i < (size_t)count; i++)
            snprintf(ax->values[ax->n++], sizeof ax->values[0], "%.12g", a + (double)i * step);
        return GS_OK;
    }
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        tok = trim(tok);
        if (!*tok)
            continue;
        if (ax->n == GS_SWEEP_MAX_VALUES)
            return gs_error(GS_ERR_INVALID, "%s:%d: [sweep] %s: more than %d values", e->file,
                            e->line, e->key, GS_SWEEP_MAX_VALUES);
        if (strlen(tok) >= sizeof ax->values[0])
            return gs_error(GS_ERR_INVALID, "%s:%d: [sweep] %s: value '%s' is too long", e->file,
                            e->line, e->key, tok);
        copy_text(ax->values[ax->n++], sizeof ax->values[0], tok);
    }
    if (ax->n == 0)
        return gs_error(GS_ERR_PARSE, "%s:%d: [sweep] %s: no values", e->file, e->line, e->key);
    return GS_OK;
}

static gs_status too_long(const gs_preset_entry *e)
{
    return gs_error(GS_ERR_INVALID, "%s:%d: [sweep] %s: value too long", e->file, e->line, e->key);
}

static gs_status parse_option(const gs_preset_entry *e, gs_sweep *sw)
{
    const char *k = e->key, *v = e->value;
    double num;
    if (strcasecmp(k, "runs") == 0) {
        if (!parse_number(v, &num) || num < 1 || num > 1000 || num != floor(num))
            return gs_error(GS_ERR_INVALID,
                            "%s:%d: [sweep] runs: '%s' is not an integer in 1..1000", e->file,
                            e->line, v);
        sw->runs = (long)num;
    } else if (strcasecmp(k, "aggregate") == 0) {
        int found = -1;
        for (int i = 0; aggregate_names[i]; i++)
            if (strcasecmp(v, aggregate_names[i]) == 0)
                found = i;
        if (found < 0)
            return gs_error(GS_ERR_INVALID,
                            "%s:%d: [sweep] aggregate: '%s' is not one of late, series, "
                            "histogram, none",
                            e->file, e->line, v);
        sw->aggregate = found;
    } else if (strcasecmp(k, "measure") == 0) {
        if (!copy_text(sw->measure, sizeof sw->measure, v))
            return too_long(e);
        where_of(e, sw->measure_where);
    } else if (strcasecmp(k, "x") == 0) {
        if (!copy_text(sw->x, sizeof sw->x, v))
            return too_long(e);
        where_of(e, sw->x_where);
    } else if (strcasecmp(k, "x_scale") == 0) {
        if (!parse_number(v, &num) || num == 0)
            return gs_error(GS_ERR_INVALID, "%s:%d: [sweep] x_scale: '%s' is not a non-zero number",
                            e->file, e->line, v);
        sw->x_scale = num;
    } else if (strcasecmp(k, "x_label") == 0) {
        if (!copy_text(sw->x_label, sizeof sw->x_label, v))
            return too_long(e);
    } else if (strcasecmp(k, "y_label") == 0) {
        if (!copy_text(sw->y_label, sizeof sw->y_label, v))
            return too_long(e);
    } else if (strcasecmp(k, "log_axes") == 0) {
        int x = strcasecmp(v, "x") == 0 || strcasecmp(v, "xy") == 0;
        int y = strcasecmp(v, "y") == 0 || strcasecmp(v, "xy") == 0;
        if (!x && !y && strcasecmp(v, "none") != 0)
            return gs_error(GS_ERR_INVALID,
                            "%s:%d: [sweep] log_axes: '%s' is not one of none, x, y, xy", e->file,
                            e->line, v);
        sw->log_x = x;
        sw->log_y = y;
    } else if (strcasecmp(k, "fit") == 0) {
        sw->fit_sigmoid = sw->fit_sqrt = 0;
        char list[256];
        if (!copy_text(list, sizeof list, v))
            return too_long(e);
        for (char *save = NULL, *w = strtok_r(list, ", \t", &save); w;
             w = strtok_r(NULL, ", \t", &save)) {
            if (strcasecmp(w, "sigmoid") == 0)
                sw->fit_sigmoid = 1;
            else if (strcasecmp(w, "sqrt") == 0)
                sw->fit_sqrt = 1;
            else if (strcasecmp(w, "none") != 0)
                return gs_error(GS_ERR_INVALID,
                                "%s:%d: [sweep] fit: '%s' is not one of none, sigmoid, sqrt",
                                e->file, e->line, w);
        }
    } else {
        char names[256] = "";
        for (size_t i = 0; i < gs_sweep_option_count; i++)
            snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s", i ? ", " : "",
                     gs_sweep_options[i].key);
        return gs_error(GS_ERR_INVALID,
                        "%s:%d: unknown [sweep] option '%s' (options: %s; a swept key names its "
                        "section, e.g. system.n_p)",
                        e->file, e->line, k, names);
    }
    return GS_OK;
}

/* The keys that set the number of p's. */
static int same_count(const char *key)
{
    return strcasecmp(key, "system.n_p") == 0 || strcasecmp(key, "system.compacity") == 0;
}

gs_status gs_sweep_load(const char *path, char *const *sets, size_t n_sets, gs_sweep *sw)
{
    memset(sw, 0, sizeof *sw);
    gs_status s = GS_OK;
    for (size_t i = 0; !s && i < gs_sweep_option_count; i++) {
        gs_preset_entry e = {.section = "sweep", .file = "(default)"};
        snprintf(e.key, sizeof e.key, "%s", gs_sweep_options[i].key);
        /* parse_option only reads the value */
        e.value = (char *)gs_sweep_options[i].default_value;
        s = parse_option(&e, sw);
    }
    gs_preset *p = NULL;
    if (!s)
        s = gs_preset_load(path, &p);
    for (size_t i = 0; !s && i < n_sets; i++)
        s = gs_preset_override(p, sets[i]);
    for (size_t i = 0; !s && i < gs_preset_count(p); i++) {
        const gs_preset_entry *e = gs_preset_entry_at(p, i);
        if (strcasecmp(e->section, "sweep") != 0)
            continue;
        if (!strchr(e->key, '.')) {
            s = parse_option(e, sw);
            continue;
        }
        /* a later entry for the same key replaces the earlier one (--set overrides); n_p and
           compacity say the same thing, so a swept one replaces the other (a preset that
           sweeps n_p, swept by compacity from the command line) */
        size_t a = 0;
        while (a < sw->n_axes && strcasecmp(sw->axes[a].key, e->key) != 0 &&
               !(same_count(sw->axes[a].key) && same_count(e->key)))
            a++;
        if (a == sw->n_axes) {
            if (sw->n_axes == GS_SWEEP_MAX_AXES) {
                s = gs_error(GS_ERR_INVALID, "%s:%d: [sweep] more than %d swept keys", e->file,
                             e->line, GS_SWEEP_MAX_AXES);
                break;
            }
            if (strlen(e->key) >= sizeof sw->axes[0].key) {
                s = gs_error(GS_ERR_INVALID, "%s:%d: [sweep] key '%s' is too long", e->file,
                             e->line, e->key);
                break;
            }
            sw->n_axes++;
        }
        copy_text(sw->axes[a].key, sizeof sw->axes[a].key, e->key);
        where_of(e, sw->axes[a].where);
        s = parse_values(e, &sw->axes[a]);
    }
    gs_preset_free(p);
    /* the abscissa is read from every member by the aggregate: a name that is neither stops
       the batch here, before anything runs */
    int x_ok = sw->aggregate == GS_AGGREGATE_NONE || strcasecmp(sw->x, "compacity") == 0;
    for (size_t a = 0; !x_ok && a < sw->n_axes; a++)
        x_ok = strcasecmp(sw->axes[a].key, sw->x) == 0;
    if (!s && !x_ok) {
        char keys[512] = "";
        for (size_t a = 0; a < sw->n_axes; a++)
            snprintf(keys + strlen(keys), sizeof keys - strlen(keys), "%s%s", a ? ", " : "",
                     sw->axes[a].key);
        s = gs_error(GS_ERR_INVALID,
                     "%s: [sweep] x = %s is neither compacity nor a swept key (swept: %s)",
                     sw->x_where, sw->x, sw->n_axes ? keys : "none");
    }
    return s;
}

typedef struct scaled {
    const char *key;
    double v;
} scaled;

/* The --set assignments of one axis value: linked keys each get it, scale keys multiply the
   resolved base values. */
static gs_status axis_sets(const gs_sweep_axis *ax, const char *value, const gs_scene *base,
                           gs_member *m)
{
    char keys[sizeof ax->key];
    copy_text(keys, sizeof keys, ax->key);
    if (strncasecmp(keys, "scale.", 6) == 0) {
        double f;
        if (!parse_number(value, &f))
            return gs_error(GS_ERR_INVALID, "%s: [sweep] %s: '%s' is not a number", ax->where,
                            ax->key, value);
        const gs_species_def *c = &base->sim.species[GS_SPECIES_C];
        const gs_species_def *p = &base->sim.species[GS_SPECIES_P];
        const char *what = keys + 6;
        const gs_sim_def *d = &base->sim;
        scaled list[5];
        size_t n = 0;
        double cap = INFINITY;
        if (strcasecmp(what, "sigma") == 0) {
            list[n++] = (scaled){"c.sigma_x", c->sigma_x};
            list[n++] = (scaled){"c.sigma_y", c->sigma_y};
            list[n++] = (scaled){"p.sigma_x", p->sigma_x};
            list[n++] = (scaled){"p.sigma_y", p->sigma_y};
        } else if (strcasecmp(what, "gamma") == 0) {
            list[n++] = (scaled){"c.gamma", c->gamma};
            list[n++] = (scaled){"p.gamma", p->gamma};
        } else if (strcasecmp(what, "restitution") == 0) {
            /* a coefficient of restitution above 1 would create energy: raised ones stop at 1 */
            list[n++] = (scaled){"restitution.cc", d->r_cc};
            list[n++] = (scaled){"restitution.cp", d->r_cp};
            list[n++] = (scaled){"restitution.pp", d->r_pp};
            list[n++] = (scaled){"restitution.cw", d->r_cw};
            list[n++] = (scaled){"restitution.pw", d->r_pw};
            cap = 1;
        } else if (strcasecmp(what, "drive") == 0) {
            /* the tray and the end walls together: scale.drive = 0 is the undriven system */
            double a1 = d->end_wall_amplitude < 0 ? d->tray_amplitude / 10 : d->end_wall_amplitude;
            list[n++] = (scaled){"tray.amplitude", d->tray_amplitude};
            list[n++] = (scaled){"tray.end_wall_amplitude", a1};
        } else {
            return gs_error(GS_ERR_INVALID,
                            "%s: [sweep] %s: unknown scale (scale.sigma, scale.gamma, "
                            "scale.restitution, scale.drive)",
                            ax->where, ax->key);
        }
        if (f < 0)
            return gs_error(GS_ERR_INVALID, "%s: [sweep] %s: the factor %s is negative", ax->where,
                            ax->key, value);
        for (size_t i = 0; i < n; i++) {
            if (m->n_sets == GS_SWEEP_MAX_SETS)
                return gs_error(GS_ERR_INVALID, "[sweep]: too many keys per member");
            snprintf(m->sets[m->n_sets++], sizeof m->sets[0], "%s=%.12g", list[i].key,
                     fmin(list[i].v * f, cap));
        }
        return GS_OK;
    }
    char *save = NULL;
    for (char *k = strtok_r(keys, "+", &save); k; k = strtok_r(NULL, "+", &save)) {
        k = trim(k);
        if (m->n_sets == GS_SWEEP_MAX_SETS)
            return gs_error(GS_ERR_INVALID, "[sweep]: too many keys per member");
        int w = snprintf(m->sets[m->n_sets++], sizeof m->sets[0], "%s=%s", k, value);
        if (w < 0 || (size_t)w >= sizeof m->sets[0])
            return gs_error(GS_ERR_INVALID, "%s: [sweep] %s: assignment too long", ax->where, k);
    }
    return GS_OK;
}

/* A member that does not load, reported where its cause was given: the first swept key whose
   value alone (with the command line's overrides) does not load names its [sweep] line, key
   and value; a member whose keys each load but not together is named as a member. */
static gs_status member_error(const gs_sweep *sw, const char *preset, char *const *sets,
                              size_t n_sets, const gs_scene *base, const gs_member *mi,
                              gs_status status)
{
    char why[1024];
    snprintf(why, sizeof why, "%s", gs_last_error());
    static gs_scene alone;
    static gs_member one;
    char **all = calloc(n_sets + GS_SWEEP_MAX_SETS, sizeof *all);
    if (!all)
        return gs_error(GS_ERR_NOMEM, "[sweep]: cannot allocate");
    gs_status s = GS_OK;
    for (size_t a = 0; !s && a < sw->n_axes; a++) {
        const char *value = sw->axes[a].values[mi->value[a]];
        memset(&one, 0, sizeof one);
        if (axis_sets(&sw->axes[a], value, base, &one))
            continue;
        size_t k = 0;
        for (size_t j = 0; j < n_sets; j++)
            all[k++] = sets[j];
        for (size_t j = 0; j < one.n_sets; j++)
            all[k++] = one.sets[j];
        s = gs_scene_load_base(preset, all, k, &alone);
        if (!s)
            continue;
        /* the value came through the overrides: its message names "--set", not the line */
        char own[1024];
        const char *text = gs_last_error();
        snprintf(own, sizeof own, "%s", strncmp(text, "--set: ", 7) == 0 ? text + 7 : text);
        s = gs_error(s, "%s: [sweep] %s = %s: %s", sw->axes[a].where, sw->axes[a].key, value, own);
    }
    free(all);
    return s ? s : gs_error(status, "[sweep] member %s: %s", mi->dir, why);
}

/* A late or series aggregate reads `measure` (both columns of a/b) from every member's
   series.csv: a name that the member does not write stops the batch before anything runs. */
static gs_status check_measure(const gs_sweep *sw, const gs_scene *member, const gs_member *mi)
{
    if (sw->aggregate != GS_AGGREGATE_LATE && sw->aggregate != GS_AGGREGATE_SERIES)
        return GS_OK;
    /* a preset without swept keys or runs is one run in a paper, which aggregates nothing:
       the default measure is checked where there is a sweep, a measure the preset names
       always */
    if (sw->n_axes == 0 && sw->runs == 1 && strcmp(sw->measure_where, "(default)") == 0)
        return GS_OK;
    char columns[2048], want[2][64];
    gs_status s = gs_scene_series_columns(member, columns, sizeof columns);
    if (s)
        return s;
    const char *slash = strchr(sw->measure, '/');
    size_t n = slash ? 2 : 1;
    snprintf(want[0], sizeof want[0], "%.*s",
             slash ? (int)(slash - sw->measure) : (int)strlen(sw->measure), sw->measure);
    snprintf(want[1], sizeof want[1], "%s", slash ? slash + 1 : "");
    for (size_t w = 0; w < n; w++) {
        int found = 0;
        for (const char *c = columns; *c && !found;) {
            size_t len = strcspn(c, ",");
            found = len == strlen(want[w]) && strncmp(c, want[w], len) == 0;
            c += len + (c[len] == ',');
        }
        if (found)
            continue;
        if (!columns[0])
            return gs_error(GS_ERR_INVALID,
                            "%s: [sweep] measure = %s: member %s writes no series.csv (its "
                            "[output] products)",
                            sw->measure_where, sw->measure, mi->dir);
        return gs_error(GS_ERR_INVALID,
                        "%s: [sweep] measure = %s: '%s' is not a series.csv column of member %s "
                        "(its columns: %s; [sample] measures adds columns)",
                        sw->measure_where, sw->measure, want[w], mi->dir, columns);
    }
    return GS_OK;
}

gs_status gs_sweep_expand(const gs_sweep *sw, const char *preset, char *const *sets, size_t n_sets,
                          gs_member **out, size_t *n_out)
{
    *out = NULL;
    *n_out = 0;
    static gs_scene base, check;
    /* The swept keys replace the base's own values in every member, so it is the members that
       must be valid scenes, each checked below; the unswept base need not be one. */
    gs_status s = sw->n_axes ? gs_scene_load_base(preset, sets, n_sets, &base)
                             : gs_scene_load(preset, sets, n_sets, &base);
    if (s)
        return s;
    size_t groups = 1;
    for (size_t a = 0; a < sw->n_axes; a++)
        groups *= sw->axes[a].n;
    size_t n = groups * (size_t)sw->runs;
    if (n > 100000)
        return gs_error(GS_ERR_INVALID, "[sweep]: %zu members is too many", n);
    gs_member *m = calloc(n, sizeof *m);
    if (!m)
        return gs_error(GS_ERR_NOMEM, "[sweep]: cannot allocate %zu members", n);
    char **all = calloc(n_sets + GS_SWEEP_MAX_SETS, sizeof *all);
    if (!all) {
        free(m);
        return gs_error(GS_ERR_NOMEM, "[sweep]: cannot allocate");
    }
    for (size_t i = 0; !s && i < n; i++) {
        gs_member *mi = &m[i];
        mi->index = i;
        mi->group = i / (size_t)sw->runs;
        mi->run = i % (size_t)sw->runs;
        s = gs_path_format(mi->dir, sizeof mi->dir, "m%03zu", i); /* at most m99999 */
        /* the first axis varies slowest */
        size_t rest = mi->group;
        for (size_t a = sw->n_axes; a-- > 0;) {
            mi->value[a] = rest % sw->axes[a].n;
            rest /= sw->axes[a].n;
        }
        for (size_t a = 0; !s && a < sw->n_axes; a++)
            s = axis_sets(&sw->axes[a], sw->axes[a].values[mi->value[a]], &base, mi);
        if (!s && sw->runs > 1) {
            if (mi->n_sets == GS_SWEEP_MAX_SETS)
                s = gs_error(GS_ERR_INVALID, "[sweep]: too many keys per member");
            else
                snprintf(mi->sets[mi->n_sets++], sizeof mi->sets[0], "run.seed=%ld",
                         base.run.seed + (long)mi->run);
        }
        /* every member must be a valid scene: a bad swept value stops the batch before any run */
        size_t k = 0;
        for (size_t j = 0; j < n_sets; j++)
            all[k++] = sets[j];
        for (size_t j = 0; j < mi->n_sets; j++)
            all[k++] = mi->sets[j];
        if (!s && (s = gs_scene_load(preset, all, k, &check)))
            s = member_error(sw, preset, sets, n_sets, &base, mi, s);
        if (!s)
            s = check_measure(sw, &check, mi);
        if (!s) {
            gs_plan plan;
            gs_plan_make(&check, &plan);
            mi->cost = gs_plan_cost(&plan);
            mi->compacity = gs_sim_def_compacity(&check.sim);
        }
    }
    free(all);
    if (s) {
        free(m);
        return s;
    }
    *out = m;
    *n_out = n;
    return GS_OK;
}
