/* The key reference (`granseg keys`), written from the very tables the preset reader applies, so
   that the documentation of a key cannot differ from what the program accepts. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "granseg/scene.h"

typedef struct section_doc {
    const char *name;
    const char *doc;
} section_doc;

/* One line per section, in the order the reference lists them. */
static const section_doc sections[] = {
    {"system", "The tray and how many disks it holds: its size, n_c, and n_p or the compacity."},
    {"c", "The c species, the larger and heavier disks: mass, radius, the bath's damping and noise "
          "(m dv = -gamma (v - u(t)) dt + sqrt(2) sigma dW), and whether the tray drags them."},
    {"p", "The p species, the smaller and lighter disks; the same keys as [c]."},
    {"restitution", "Normal coefficients of restitution of each pair of species and of each "
                    "species with the walls."},
    {"tray",
     "The tray's sinusoidal velocity u(t) = A w sin(w t) that drags the driven species, and the "
     "end walls' oscillation."},
    {"method", "How the dynamics is integrated: the velocity update between events, its "
               "interval, the tc model, neighbour lists, threads, the collapse guard."},
    {"init", "The initial condition: how the disks are placed and with which velocities."},
    {"run", "How long the run is, its seed, and how often series.csv, traj.xyz and "
            "checkpoint.bin are written."},
    {"sample", "Which measures series.csv records and how often each is evaluated."},
    {"msw", "The mean stripe width: the raster, blur and threshold of the c-domain field."},
    {"render", "Images: size, layers, colours, overlays, scale bar, and the frame times."},
    {"video", "The movie's codec, quality, encoder preset and frame rate."},
    {"output", "Which products a run writes, PNG compression, and the multi-panel figure."},
    {"sweep",
     "A preset's parameter sweep (`granseg batch`, `granseg paper`). A key with a dot is swept: "
     "`system.n_p = 4000:9600:800` (start:stop:step, stop included) or a list "
     "`system.n_p = 4000, 4800`; keys joined by '+' take the same value "
     "(`c.sigma_x+c.sigma_y = 1e-8, 1e-7`); `scale.sigma` and `scale.gamma` multiply "
     "all four sigmas or both gammas of the resolved preset, `scale.restitution` "
     "its five restitution coefficients (each at most 1) and `scale.drive` the tray's "
     "and the end walls' amplitudes (0: undriven). The keys below are the sweep's "
     "options."},
};
enum { N_SECTIONS = sizeof sections / sizeof sections[0] };

/* The shortest %g text that reads back as v. */
static void format_double(double v, char *out, size_t n)
{
    /* whole numbers below a million as they are: 240, not 2.4e+02 */
    if (v == floor(v) && fabs(v) < 1e6) {
        snprintf(out, n, "%.0f", v);
        return;
    }
    for (int digits = 1; digits <= 17; digits++) {
        snprintf(out, n, "%.*g", digits, v);
        if (strtod(out, NULL) == v)
            return;
    }
}

static void format_default(const gs_param *p, const void *base, char *out, size_t n)
{
    if (p->type == GS_PARAM_DOUBLE) {
        double v;
        memcpy(&v, (const char *)base + p->offset, sizeof v);
        format_double(v, out, n);
        return;
    }
    if (p->type == GS_PARAM_DOUBLE_LIST) {
        const gs_double_list *l = (const gs_double_list *)((const char *)base + p->offset);
        size_t used = 0;
        out[0] = '\0';
        for (size_t i = 0; i < l->count && used + 32 < n; i++) {
            char one[32];
            format_double(l->values[i], one, sizeof one);
            used += (size_t)snprintf(out + used, n - used, "%s%s", i ? ", " : "", one);
        }
        return;
    }
    gs_param_format(p, base, out, n);
}

static const char *type_name(gs_param_type t)
{
    switch (t) {
    case GS_PARAM_DOUBLE:
        return "number";
    case GS_PARAM_INT:
        return "integer";
    case GS_PARAM_BOOL:
        return "boolean";
    case GS_PARAM_STRING:
        return "string";
    case GS_PARAM_CHOICE:
        return "choice";
    case GS_PARAM_DOUBLE_LIST:
        return "number list";
    default:
        return "name list";
    }
}

static void format_bound(double v, char *out, size_t n)
{
    format_double(v, out, n);
}

/* The values a key accepts, as the parser checks them. */
static void format_range(const gs_param *p, char *out, size_t n)
{
    out[0] = '\0';
    if (p->type == GS_PARAM_CHOICE || p->type == GS_PARAM_NAME_LIST) {
        size_t used = 0;
        if (p->type == GS_PARAM_NAME_LIST)
            used += (size_t)snprintf(out, n, "any of ");
        for (int i = 0; p->choices[i] && used < n; i++)
            used += (size_t)snprintf(out + used, n - used, "%s%s", i ? ", " : "", p->choices[i]);
        return;
    }
    if (p->type == GS_PARAM_BOOL) {
        snprintf(out, n, "true, false (yes/no, on/off, 1/0)");
        return;
    }
    if (p->type == GS_PARAM_STRING) {
        snprintf(out, n, "text");
        return;
    }
    if (p->min > p->max) {
        snprintf(out, n, "any");
        return;
    }
    char lo[32], hi[32];
    if (p->type == GS_PARAM_INT) {
        snprintf(lo, sizeof lo, "%.0f", p->min);
        snprintf(hi, sizeof hi, "%.0f", p->max);
    } else {
        format_bound(p->min, lo, sizeof lo);
        format_bound(p->max, hi, sizeof hi);
    }
    const char *each = p->type == GS_PARAM_DOUBLE_LIST ? "each " : "";
    if (p->min == 1e-300 && p->max >= 1e299)
        snprintf(out, n, "%s> 0", each);
    else if (p->max >= 1e299)
        snprintf(out, n, "%s>= %s", each, lo);
    else
        snprintf(out, n, "%s%s .. %s", each, lo, hi);
}

/* Splits a doc string into its unit (the first "[...]") and the rest. */
static void split_doc(const char *doc, char *meaning, size_t mn, char *unit, size_t un)
{
    const char *open = strchr(doc, '[');
    const char *close = open ? strchr(open, ']') : NULL;
    if (!open || !close) {
        snprintf(meaning, mn, "%s", doc);
        if (un)
            unit[0] = '\0';
        return;
    }
    snprintf(unit, un, "%.*s", (int)(close - open - 1), open + 1);
    size_t head = (size_t)(open - doc);
    while (head > 0 && doc[head - 1] == ' ')
        head--;
    snprintf(meaning, mn, "%.*s%s", (int)head, doc, close + 1);
}

/* Markdown table cells: a '|' would end the cell. */
static void cell(FILE *out, const char *text, int code)
{
    fputs(code && *text ? "`" : "", out);
    for (const char *c = text; *c; c++)
        fputs(*c == '|' ? "\\|" : (char[2]){*c, 0}, out);
    fputs(code && *text ? "`" : "", out);
}

static void row(FILE *out, const char *section, const char *key, const char *type,
                const char *deflt, const char *range, const char *unit, const char *meaning)
{
    char name[160];
    snprintf(name, sizeof name, "%s.%s", section, key);
    fputs("| ", out);
    cell(out, name, 1);
    fputs(" | ", out);
    cell(out, type, 0);
    fputs(" | ", out);
    if (*deflt)
        cell(out, deflt, 1);
    else
        fputs("(empty)", out);
    fputs(" | ", out);
    cell(out, range, 0);
    fputs(" | ", out);
    cell(out, unit, 0);
    fputs(" | ", out);
    cell(out, meaning, 0);
    fputs(" |\n", out);
}

static void write_header(FILE *out)
{
    fprintf(
        out,
        "<!-- Generated by `granseg keys --markdown` (make keys); do not edit by hand. -->\n"
        "# Preset keys\n\n"
        "Every key a preset accepts, from the tables the preset reader applies. A preset is an\n"
        "INI file: `[section]` headers, `key = value` lines, `;` or `#` comments, and\n"
        "optionally `base = other.ini` (relative to the preset's directory) before the first\n"
        "section, whose keys come first and are overridden by the preset's. On the command\n"
        "line `--set section.key=value` overrides both. An unknown section or key, or a value\n"
        "outside its range, is refused with the file, line and key. The default is what a\n"
        "preset that does not name the key gets; `presets/standard.ini` sets the paper's\n"
        "values on top of these.\n");
}

gs_status gs_scene_write_keys(FILE *out, int markdown, const gs_key_doc *sweep_options,
                              size_t n_sweep_options)
{
    static gs_scene scene;
    gs_scene_defaults(&scene);
    gs_param_group groups[GS_SCENE_MAX_GROUPS];
    size_t ng = gs_scene_param_groups(&scene, groups);
    /* every table's sections must be described above, or the reference would miss keys */
    for (size_t g = 0; g < ng; g++)
        for (size_t k = 0; k < groups[g].count; k++) {
            size_t s = 0;
            while (s < N_SECTIONS && strcmp(groups[g].table[k].section, sections[s].name) != 0)
                s++;
            if (s == N_SECTIONS)
                return gs_error(GS_ERR_INVALID, "keys: section [%s] has no description",
                                groups[g].table[k].section);
        }
    if (markdown)
        write_header(out);
    for (size_t s = 0; s < N_SECTIONS; s++) {
        const char *name = sections[s].name;
        if (markdown) {
            fprintf(out, "\n## [%s]\n\n%s\n\n", name, sections[s].doc);
            fprintf(out, "| key | type | default | range or values | unit | meaning |\n"
                         "|---|---|---|---|---|---|\n");
        }
        for (size_t g = 0; g < ng; g++) {
            for (size_t k = 0; k < groups[g].count; k++) {
                const gs_param *p = &groups[g].table[k];
                if (strcmp(p->section, name) != 0)
                    continue;
                if (!markdown) {
                    fprintf(out, "%s.%s\n", p->section, p->key);
                    continue;
                }
                char deflt[GS_PARAM_LIST_MAX * 26], range[512], meaning[512], unit[64];
                format_default(p, groups[g].base, deflt, sizeof deflt);
                format_range(p, range, sizeof range);
                split_doc(p->doc, meaning, sizeof meaning, unit, sizeof unit);
                /* a number whose doc names no unit is a count or a ratio */
                if (!unit[0] && p->type != GS_PARAM_BOOL && p->type != GS_PARAM_STRING &&
                    p->type != GS_PARAM_CHOICE && p->type != GS_PARAM_NAME_LIST)
                    snprintf(unit, sizeof unit, "1");
                row(out, p->section, p->key, type_name(p->type), deflt, range, unit, meaning);
            }
        }
        if (strcmp(name, "sweep") == 0) {
            for (size_t k = 0; k < n_sweep_options; k++) {
                const gs_key_doc *o = &sweep_options[k];
                if (markdown)
                    row(out, "sweep", o->key, o->type, o->default_value, o->range, "", o->doc);
                else
                    fprintf(out, "sweep.%s\n", o->key);
            }
        }
    }
    if (fflush(out) != 0 || ferror(out))
        return gs_error(GS_ERR_IO, "cannot write the key reference: %s",
                        strerror(errno ? errno : EIO));
    return GS_OK;
}
