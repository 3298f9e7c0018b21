/* The pages of a finished directory (granseg/report.h). Every page is composed from the files
   the directory holds, read in sorted order, so that writing it twice gives the same bytes; no
   page names the time it was written, only the provenance the command recorded. */
#include <ctype.h>
#include <dirent.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "granseg/csv.h"
#include "granseg/fs_util.h"
#include "granseg/html.h"
#include "granseg/path.h"
#include "granseg/report.h"

/* The paper's figures in words (the numbers are the paper's). */
static const char *const figure_titles[] = {
    NULL,
    "Figure 1: c stripes form and coarsen",
    "Figure 2: the tray at three compacities",
    "Figure 3: mean stripe width against time",
    "Figure 4: area available to the p's against time",
    "Figure 5: late mean stripe width against compacity",
    "Figure 6: late available area against compacity",
    "Figure 7: Voronoi density histograms of the c's",
    "Figure 8: Voronoi density peaks against compacity",
    "Figure 9: low noise, available area against compacity",
    "Figure 10: the driving difference alone, available area against compacity",
    "Figure 11: available area against the noise strength",
    "Figure 12: inelastic p's (r = 0.1), available area against compacity",
    "Figure 13: no drive, cold c's coagulate",
    "Figure 14: no drive, moving end walls",
    "Figure 15: the temperatures T_p and T_c; the c's coagulate",
};

const char *gs_report_figure_title(int n)
{
    return n >= 1 && n <= 15 ? figure_titles[n] : NULL;
}

/* The limit of a text file a page reads whole (params.ini, members.csv, claims.csv). */
#define TEXT_MAX (16u << 20)

typedef enum kind { KIND_NONE, KIND_RUN, KIND_BATCH, KIND_PAPER, KIND_TRADEOFF } kind;

/* ---- files ---- */

static int is_file(const char *dir, const char *name)
{
    char path[PATH_MAX];
    struct stat st;
    return gs_path_join(path, sizeof path, dir, name) == GS_OK && stat(path, &st) == 0 &&
           S_ISREG(st.st_mode);
}

static int is_dir(const char *dir, const char *name)
{
    char path[PATH_MAX];
    struct stat st;
    return gs_path_join(path, sizeof path, dir, name) == GS_OK && stat(path, &st) == 0 &&
           S_ISDIR(st.st_mode);
}

static long long file_size(const char *dir, const char *name)
{
    char path[PATH_MAX];
    struct stat st;
    if (gs_path_join(path, sizeof path, dir, name) || stat(path, &st) != 0)
        return -1;
    return (long long)st.st_size;
}

/* A directory's entries, sorted, without dot files and temporaries; NULL-terminated. */
typedef struct names {
    char **v;
    size_t n;
} names;

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static void names_free(names *l)
{
    for (size_t i = 0; i < l->n; i++)
        free(l->v[i]);
    free(l->v);
    *l = (names){0};
}

static gs_status list_dir(const char *dir, names *out)
{
    *out = (names){0};
    DIR *d = opendir(dir);
    if (!d)
        return gs_error(GS_ERR_IO, "cannot read the directory %s", dir);
    size_t cap = 0;
    gs_status s = GS_OK;
    for (struct dirent *e; !s && (e = readdir(d));) {
        char base[256];
        if (e->d_name[0] == '.' || gs_fs_is_temporary(e->d_name, base, sizeof base))
            continue;
        if (out->n == cap) {
            cap = cap ? 2 * cap : 32;
            char **v = realloc(out->v, cap * sizeof *v);
            if (!v) {
                s = gs_error(GS_ERR_NOMEM, "cannot list %s", dir);
                break;
            }
            out->v = v;
        }
        out->v[out->n] = strdup(e->d_name);
        if (!out->v[out->n])
            s = gs_error(GS_ERR_NOMEM, "cannot list %s", dir);
        else
            out->n++;
    }
    closedir(d);
    if (s)
        names_free(out);
    else if (out->n)
        qsort(out->v, out->n, sizeof *out->v, by_name);
    return s;
}

static int has_suffix(const char *s, const char *suffix)
{
    size_t a = strlen(s), b = strlen(suffix);
    return a >= b && strcmp(s + a - b, suffix) == 0;
}

static int has_prefix(const char *s, const char *prefix)
{
    return strncmp(s, prefix, strlen(prefix)) == 0;
}

/* dir/name whole (NULL-terminated, malloc'ed), or NULL when it cannot be read. */
static char *read_text(const char *dir, const char *name)
{
    char path[PATH_MAX];
    FILE *in = NULL;
    uint64_t size = 0;
    if (gs_path_join(path, sizeof path, dir, name) ||
        gs_fs_open_input(path, NULL, TEXT_MAX, &in, &size))
        return NULL;
    char *text = malloc((size_t)size + 1);
    size_t got = text ? fread(text, 1, (size_t)size, in) : 0;
    fclose(in);
    if (text)
        text[got] = 0;
    return text;
}

/* ---- CSV with quoted cells (claims.csv, tradeoff.csv, members.csv) ---- */

typedef struct table {
    char ***rows; /* rows[r][c]; row 0 is the header */
    size_t *n_cells;
    size_t n_rows;
} table;

static void table_free(table *t)
{
    for (size_t r = 0; r < t->n_rows; r++) {
        for (size_t c = 0; c < t->n_cells[r]; c++)
            free(t->rows[r][c]);
        free(t->rows[r]);
    }
    free(t->rows);
    free(t->n_cells);
    *t = (table){0};
}

/* Parses RFC 4180 text: cells split by commas, a quoted cell may hold commas, line breaks and
   doubled quotes. Returns 0 when memory runs out. */
static int table_parse(const char *text, table *t)
{
    *t = (table){0};
    size_t cap_rows = 0, cap_cells = 0, len = 0, cap = 64;
    char *cell = malloc(cap);
    char **row = NULL;
    size_t n_cells = 0;
    int ok = cell != NULL;
    const char *c = text;
    while (ok && *c) {
        int quoted = *c == '"';
        len = 0;
        if (quoted)
            c++;
        for (; *c; c++) {
            if (quoted && *c == '"' && c[1] == '"')
                c++;
            else if (quoted && *c == '"') {
                quoted = 0;
                continue;
            } else if (!quoted && (*c == ',' || *c == '\n' || *c == '\r'))
                break;
            if (len + 2 > cap) {
                char *grown = realloc(cell, cap *= 2);
                if (!grown) {
                    ok = 0;
                    break;
                }
                cell = grown;
            }
            cell[len++] = *c;
        }
        if (!ok)
            break;
        cell[len] = 0;
        if (n_cells == cap_cells) {
            cap_cells = cap_cells ? 2 * cap_cells : 8;
            char **grown = realloc(row, cap_cells * sizeof *row);
            ok = grown != NULL;
            if (ok)
                row = grown;
        }
        if (ok && !(row[n_cells] = strdup(cell)))
            ok = 0;
        if (!ok)
            break;
        n_cells++;
        if (*c == ',') {
            c++;
            continue;
        }
        /* the end of a row */
        if (*c == '\r')
            c++;
        if (*c == '\n')
            c++;
        if (t->n_rows == cap_rows) {
            cap_rows = cap_rows ? 2 * cap_rows : 16;
            char ***gr = realloc(t->rows, cap_rows * sizeof *gr);
            size_t *gn = gr ? realloc(t->n_cells, cap_rows * sizeof *gn) : NULL;
            if (gr)
                t->rows = gr;
            if (gn)
                t->n_cells = gn;
            ok = gr && gn;
        }
        if (!ok)
            break;
        t->rows[t->n_rows] = row;
        t->n_cells[t->n_rows++] = n_cells;
        row = NULL;
        n_cells = cap_cells = 0;
    }
    for (size_t i = 0; i < n_cells; i++)
        free(row[i]);
    free(row);
    free(cell);
    if (!ok)
        table_free(t);
    return ok;
}

/* The index of header `name`, or -1. */
static int table_column(const table *t, const char *name)
{
    for (size_t c = 0; t->n_rows && c < t->n_cells[0]; c++)
        if (strcmp(t->rows[0][c], name) == 0)
            return (int)c;
    return -1;
}

static const char *table_cell(const table *t, size_t r, int c)
{
    return c >= 0 && (size_t)c < t->n_cells[r] ? t->rows[r][c] : "";
}

static int read_table(const char *dir, const char *name, table *t)
{
    char *text = read_text(dir, name);
    int ok = text && table_parse(text, t) && t->n_rows > 0;
    free(text);
    if (!ok && text)
        table_free(t);
    return ok;
}

/* ---- params.ini ---- */

/* The value of [section] key in INI text, into `out`; 0 when absent. */
static int ini_value(const char *text, const char *section, const char *key, char *out, size_t size)
{
    char head[128];
    snprintf(head, sizeof head, "[%s]", section);
    int in = 0;
    for (const char *line = text; line && *line;) {
        const char *end = strchr(line, '\n');
        size_t len = end ? (size_t)(end - line) : strlen(line);
        if (line[0] == '[')
            in = len == strlen(head) && strncmp(line, head, len) == 0;
        else if (in && strncmp(line, key, strlen(key)) == 0 &&
                 strncmp(line + strlen(key), " = ", 3) == 0) {
            size_t skip = strlen(key) + 3;
            snprintf(out, size, "%.*s", (int)(len - skip), line + skip);
            return 1;
        }
        line = end ? end + 1 : NULL;
    }
    return 0;
}

static double ini_number(const char *text, const char *section, const char *key)
{
    char v[128];
    return ini_value(text, section, key, v, sizeof v) ? strtod(v, NULL) : NAN;
}

/* The preset's name from params.ini's first line ("... of preset 'demo' ..."), or `fallback`. */
static void preset_name(const char *params, const char *fallback, char *out, size_t size)
{
    const char *a = params ? strstr(params, "preset '") : NULL;
    const char *nl = params ? strchr(params, '\n') : NULL;
    const char *b = a ? strchr(a + 8, '\'') : NULL;
    if (a && b && (!nl || b < nl))
        snprintf(out, size, "%.*s", (int)(b - a - 8), a + 8);
    else
        snprintf(out, size, "%s", fallback);
}

/* ---- what a directory is ---- */

static int figure_number_of(const char *name)
{
    if (!has_prefix(name, "fig") || strlen(name) != 5 || name[3] < '0' || name[3] > '9' ||
        name[4] < '0' || name[4] > '9')
        return 0;
    return atoi(name + 3);
}

static kind kind_of(const char *dir)
{
    if (is_file(dir, "tradeoff.csv"))
        return KIND_TRADEOFF;
    if (is_file(dir, "members.csv") || is_dir(dir, "m000"))
        return KIND_BATCH;
    if (is_file(dir, "params.ini"))
        return KIND_RUN;
    /* a figure set: its command's provenance says so, or it holds figure directories figNN */
    gs_provenance p;
    if (is_file(dir, "provenance.ini") && gs_provenance_read(dir, &p) == GS_OK &&
        strcmp(p.kind, "paper") == 0)
        return KIND_PAPER;
    names l;
    if (list_dir(dir, &l))
        return KIND_NONE;
    kind k = KIND_NONE;
    for (size_t i = 0; i < l.n && !k; i++) {
        char sub[PATH_MAX];
        if (figure_number_of(l.v[i]) && is_dir(dir, l.v[i]) &&
            !gs_path_join(sub, sizeof sub, dir, l.v[i]) &&
            (is_file(sub, "params.ini") || is_file(sub, "members.csv") || is_dir(sub, "m000")))
            k = KIND_PAPER;
    }
    names_free(&l);
    return k;
}

/* The title of a page: a figure's words, else the preset's name or the directory's. */
/* A run's or batch's title from its preset's name: a figure preset ("fig05_msw_vs_c") by the
   figure's title in words, any other as "Run NAME" or "Batch NAME". */
static void named_title(const char *name, const char *what, char *out, size_t size)
{
    char num[6];
    snprintf(num, sizeof num, "%.5s", name);
    const char *words =
        strlen(name) > 5 && name[5] == '_' ? gs_report_figure_title(figure_number_of(num)) : NULL;
    if (words)
        snprintf(out, size, "%s", words);
    else
        snprintf(out, size, "%s %s", what, name);
}

static void page_title(const char *dir_given, kind k, char *out, size_t size)
{
    /* "dir/.." is named by the directory it is */
    char dir[PATH_MAX];
    if (!realpath(dir_given, dir))
        snprintf(dir, sizeof dir, "%s", dir_given);
    const char *base = strrchr(dir, '/');
    base = base && base[1] ? base + 1 : dir;
    char trimmed[256];
    snprintf(trimmed, sizeof trimmed, "%.255s", base);
    const char *fig = gs_report_figure_title(figure_number_of(trimmed));
    if (fig) {
        snprintf(out, size, "%s", fig);
        return;
    }
    char up[PATH_MAX];
    if (k == KIND_RUN && gs_path_join(up, sizeof up, dir, "..") == GS_OK &&
        kind_of(up) == KIND_BATCH) {
        /* a member: named by its batch */
        char batch[400];
        page_title(up, KIND_BATCH, batch, sizeof batch);
        snprintf(out, size, "%.300s, member %.60s", batch, trimmed);
        return;
    }
    if (k == KIND_RUN) {
        char *params = read_text(dir, "params.ini");
        char name[256];
        preset_name(params, trimmed, name, sizeof name);
        free(params);
        named_title(name, "Run", out, size);
    } else if (k == KIND_BATCH) {
        /* the preset's name, as its members record it */
        char first[PATH_MAX], name[256];
        char *params = gs_path_join(first, sizeof first, dir, "m000") == GS_OK
                           ? read_text(first, "params.ini")
                           : NULL;
        preset_name(params, trimmed, name, sizeof name);
        free(params);
        named_title(name, "Batch", out, size);
    } else if (k == KIND_PAPER) {
        snprintf(out, size, "The figure set %s", trimmed);
    } else {
        snprintf(out, size, "Trade-off %s", trimmed);
    }
}

/* ---- pieces every page has ---- */

static void format_seconds(double s, char *out, size_t size)
{
    if (!isfinite(s))
        snprintf(out, size, "not recorded");
    else if (s < 120)
        snprintf(out, size, "%.1f s", s);
    else if (s < 7200)
        snprintf(out, size, "%.1f s (%.1f min)", s, s / 60);
    else
        snprintf(out, size, "%.0f s (%.1f h)", s, s / 3600);
}

/* The provenance of `dir`, or of the directory above it that holds one (a member of a batch,
   a figure of a set): `from` says which ("" for its own). */
static int find_provenance(const char *dir, gs_provenance *p, const char **from)
{
    static const char *const ups[] = {"", "..", "../.."};
    for (size_t i = 0; i < sizeof ups / sizeof ups[0]; i++) {
        char d[PATH_MAX];
        if ((i == 0 ? gs_path_format(d, sizeof d, "%s", dir)
                    : gs_path_join(d, sizeof d, dir, ups[i])) != GS_OK)
            return 0;
        if (is_file(d, "provenance.ini") && gs_provenance_read(d, p) == GS_OK) {
            *from = ups[i];
            return 1;
        }
    }
    return 0;
}

static void provenance_section(gs_html *h, const char *dir)
{
    gs_html_heading(h, 2, "provenance", "Provenance");
    gs_provenance p;
    const char *from = "";
    if (!find_provenance(dir, &p, &from)) {
        gs_html_paragraph(h, "No provenance.ini: the command that made this directory recorded "
                             "no commit, date or CPU time.");
        return;
    }
    if (from[0]) {
        /* the set's page holds it: a member's page stays the same bytes when the set's command
           runs again */
        char up[PATH_MAX];
        snprintf(up, sizeof up, "%s/index.html#provenance", from);
        gs_html_raw(h, "<p>This directory is part of ");
        gs_html_link(h, up, strcmp(p.kind, "paper") == 0 ? "a figure set" : "a batch");
        gs_html_raw(h, ", whose page gives the command that made it, its commit, date and CPU "
                       "time.</p>\n");
        return;
    }
    char cpu[64], wall[64], est[64], ratio[64] = "";
    format_seconds(p.cpu_s, cpu, sizeof cpu);
    format_seconds(p.wall_s, wall, sizeof wall);
    format_seconds(p.estimate_s >= 0 ? p.estimate_s : NAN, est, sizeof est);
    if (p.estimate_s > 0 && isfinite(p.cpu_s))
        snprintf(ratio, sizeof ratio, "%.2f", p.cpu_s / p.estimate_s);
    const char *head[] = {"what", "value"};
    gs_html_table_open(h, NULL, head, 2);
    const char *rows[][2] = {
        {"command", p.command},
        {"commit", p.commit},
        {"finished (UTC)", p.date},
        {"machine", p.cpu},
        {"CPU time, measured", cpu},
        {"CPU time, the plan's estimate",
         p.estimate_s >= 0 ? est : "none (no plan estimates this)"},
        {"measured / estimated", ratio[0] ? ratio : "-"},
        {"wall-clock time", wall},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++)
        gs_html_table_row(h, rows[i], NULL, 2);
    gs_html_table_close(h);
}

/* A subdirectory that has a page of its own. */
static int has_page(const char *dir, const char *name)
{
    char sub[PATH_MAX];
    if (!is_dir(dir, name) || gs_path_join(sub, sizeof sub, dir, name))
        return 0;
    kind k = kind_of(sub);
    return k == KIND_RUN || k == KIND_BATCH || k == KIND_TRADEOFF;
}

/* Every file of the directory, linked, with its size; a folder with a page links to it, any
   other folder to its first file. */
static void files_section(gs_html *h, const char *dir)
{
    names l;
    if (list_dir(dir, &l))
        return;
    gs_html_heading(h, 2, "files", "Files");
    const char *head[] = {"file", "size"};
    gs_html_table_open(h, NULL, head, 2);
    for (size_t i = 0; i < l.n; i++) {
        const char *name = l.v[i];
        char href[PATH_MAX], label[PATH_MAX], size[64];
        if (strcmp(name, "index.html") == 0)
            continue;
        if (is_file(dir, name)) {
            long long b = file_size(dir, name);
            if (b >= 1 << 20)
                snprintf(size, sizeof size, "%.1f MB", (double)b / (1 << 20));
            else if (b >= 1 << 10)
                snprintf(size, sizeof size, "%.1f kB", (double)b / (1 << 10));
            else
                snprintf(size, sizeof size, "%lld bytes", b);
            const char *cells[] = {name, size}, *links[] = {name, NULL};
            gs_html_table_row(h, cells, links, 2);
            continue;
        }
        if (!is_dir(dir, name))
            continue;
        char sub[PATH_MAX];
        names inner = {0};
        if (gs_path_join(sub, sizeof sub, dir, name) || list_dir(sub, &inner))
            continue;
        if (has_page(dir, name)) {
            snprintf(href, sizeof href, "%s/index.html", name);
            snprintf(label, sizeof label, "%s/", name);
            snprintf(size, sizeof size, "its page");
        } else if (inner.n && is_file(sub, inner.v[0])) {
            snprintf(href, sizeof href, "%s/%s", name, inner.v[0]);
            snprintf(label, sizeof label, "%s/ (%s, ...)", name, inner.v[0]);
            snprintf(size, sizeof size, "%zu files", inner.n);
        } else {
            names_free(&inner);
            continue;
        }
        names_free(&inner);
        const char *cells[] = {label, size}, *links[] = {href, NULL};
        gs_html_table_row(h, cells, links, 2);
    }
    gs_html_table_close(h);
    names_free(&l);
}

/* The link up, where the directory above is a batch or a figure set. */
static void nav_up(gs_html *h, const char *dir)
{
    char up[PATH_MAX];
    if (gs_path_join(up, sizeof up, dir, ".."))
        return;
    kind k = kind_of(up);
    if (k != KIND_BATCH && k != KIND_PAPER)
        return;
    char title[512];
    page_title(up, k, title, sizeof title);
    gs_html_raw(h, "<nav>&uarr; ");
    gs_html_link(h, "../index.html", title);
    gs_html_raw(h, "</nav>\n");
}

/* An image with its PDF, SVG and CSV beside it linked under it. */
static void image_with_sources(gs_html *h, const char *dir, const char *png, const char *alt)
{
    char stem[PATH_MAX];
    snprintf(stem, sizeof stem, "%.*s", (int)(strlen(png) - 4), png);
    char svg[PATH_MAX + 8];
    snprintf(svg, sizeof svg, "%s.svg", stem);
    gs_html_image(h, is_file(dir, svg) ? svg : png, alt, 0, NULL, NULL);
    static const char *const ext[] = {".png", ".svg", ".pdf", ".csv"};
    int first = 1;
    for (size_t i = 0; i < sizeof ext / sizeof ext[0]; i++) {
        char f[PATH_MAX + 8];
        snprintf(f, sizeof f, "%s%s", stem, ext[i]);
        if (!is_file(dir, f))
            continue;
        gs_html_raw(h, first ? "<p>" : " &middot; ");
        gs_html_link(h, f, f);
        first = 0;
    }
    if (!first)
        gs_html_raw(h, "</p>\n");
}

/* The words for a measure column of a series. */
static const char *measure_words(const char *column)
{
    static const char *const words[][2] = {
        {"msw", "mean stripe width"},
        {"available_area", "area available to the p's"},
        {"temp_c", "temperature of the c's"},
        {"temp_p", "temperature of the p's"},
        {"histogram", "Voronoi density histograms"},
        {"peaks", "Voronoi density peaks"},
        {"voronoi", "Voronoi density"},
    };
    for (size_t i = 0; i < sizeof words / sizeof words[0]; i++)
        if (strcmp(column, words[i][0]) == 0)
            return words[i][1];
    return column;
}

/* ---- a run ---- */

/* The unit of a series column (src/scene/README.md lists them), or "" when unknown. */
static const char *column_unit(const char *name)
{
    static const char *const units[][2] = {
        {"collisions", "count"}, {"ke_", "J"},       {"pressure", "N/m"},    {"msw", "m"},
        {"available_area", "1"}, {"temp_", "J"},     {"rho_cells", "count"}, {"rho_", "1"},
        {"c_x_walls", "1"},      {"c_y_walls", "1"},
    };
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++)
        if (strncmp(name, units[i][0], strlen(units[i][0])) == 0)
            return units[i][1];
    return "";
}

static void run_summary(gs_html *h, const char *params)
{
    if (!params)
        return;
    double n_c = ini_number(params, "system", "n_c"), n_p = ini_number(params, "system", "n_p");
    double lx = ini_number(params, "system", "lx"), ly = ini_number(params, "system", "ly");
    double c = ini_number(params, "system", "compacity");
    double t = ini_number(params, "run", "duration"), seed = ini_number(params, "run", "seed");
    gs_html_raw(h, "<p>");
    gs_html_textf(h,
                  "%.0f c's and %.0f p's on a %.4g mm x %.4g mm tray (compacity C = %.4f), %.4g s "
                  "simulated, seed %.0f.",
                  n_c, n_p, lx * 1e3, ly * 1e3, c, t, seed);
    gs_html_raw(h, "</p>\n");
}

static void series_section(gs_html *h, const char *dir)
{
    char path[PATH_MAX];
    gs_csv_table t = {0};
    if (gs_path_join(path, sizeof path, dir, "series.csv") || gs_csv_read(path, &t))
        return;
    const double *time = gs_csv_table_column(&t, "t");
    if (time && t.n_rows > 0) {
        gs_html_heading(h, 2, "series", "The series");
        char caption[256];
        snprintf(caption, sizeof caption,
                 "series.csv: %zu rows from t = %.4g s to %.4g s; the late mean is over the second "
                 "half of the rows",
                 t.n_rows, time[0], time[t.n_rows - 1]);
        const char *head[] = {"column", "unit", "first", "last", "late mean", "min", "max"};
        gs_html_table_open(h, caption, head, 7);
        for (size_t c = 0; c < t.n_columns; c++) {
            if (strcmp(t.names[c], "t") == 0)
                continue;
            const double *v = t.columns[c];
            double lo = INFINITY, hi = -INFINITY, sum = 0, first = NAN, last = NAN;
            size_t n = 0;
            for (size_t r = 0; r < t.n_rows; r++) {
                if (!isfinite(v[r]))
                    continue;
                if (isnan(first))
                    first = v[r];
                last = v[r];
                lo = fmin(lo, v[r]);
                hi = fmax(hi, v[r]);
                if (r >= t.n_rows / 2) {
                    sum += v[r];
                    n++;
                }
            }
            char cells[5][32];
            double vals[5] = {first, last, n ? sum / (double)n : NAN, lo, hi};
            for (int k = 0; k < 5; k++) {
                if (isfinite(vals[k]))
                    snprintf(cells[k], sizeof cells[k], "%.4g", vals[k]);
                else
                    snprintf(cells[k], sizeof cells[k], "-");
            }
            const char *row[] = {
                t.names[c], column_unit(t.names[c]), cells[0], cells[1], cells[2], cells[3],
                cells[4]};
            gs_html_table_row(h, row, NULL, 7);
        }
        gs_html_table_close(h);
    }
    gs_csv_table_free(&t);
}

static void params_section(gs_html *h, const char *params)
{
    if (!params)
        return;
    gs_html_heading(h, 2, "parameters", "Parameters");
    gs_html_raw(h, "<details><summary>every resolved value (params.ini, itself a preset)"
                   "</summary>\n");
    char section[128] = "";
    int open = 0;
    for (const char *line = params; line && *line;) {
        const char *end = strchr(line, '\n');
        size_t len = end ? (size_t)(end - line) : strlen(line);
        char text[1024];
        snprintf(text, sizeof text, "%.*s", (int)len, line);
        line = end ? end + 1 : NULL;
        if (text[0] == '[') {
            if (open)
                gs_html_table_close(h);
            snprintf(section, sizeof section, "%.*s", (int)strcspn(text + 1, "]"), text + 1);
            char caption[160];
            snprintf(caption, sizeof caption, "[%s]", section);
            const char *head[] = {"key", "value"};
            gs_html_table_open(h, caption, head, 2);
            open = 1;
            continue;
        }
        char *eq = strstr(text, " = ");
        if (!open || !eq)
            continue;
        *eq = 0;
        char shown[1024];
        char *endp;
        double v = strtod(eq + 3, &endp);
        if (eq[3] && *endp == 0 && endp != eq + 3)
            snprintf(shown, sizeof shown, "%.6g", v);
        else
            snprintf(shown, sizeof shown, "%s", eq + 3);
        const char *row[] = {text, shown};
        gs_html_table_row(h, row, NULL, 2);
    }
    if (open)
        gs_html_table_close(h);
    gs_html_raw(h, "</details>\n");
}

static void movies(gs_html *h, const char *dir, const names *l)
{
    for (size_t i = 0; i < l->n; i++) {
        const char *n = l->v[i];
        if (!has_prefix(n, "movie"))
            continue;
        const char *type = has_suffix(n, ".mp4")    ? "video/mp4"
                           : has_suffix(n, ".webm") ? "video/webm"
                                                    : NULL;
        if (!type || !is_file(dir, n))
            continue;
        gs_html_video(h, n, type, "The whole run as a movie");
    }
}

static gs_status run_page(const char *dir, const char *page_path)
{
    char title[512];
    page_title(dir, KIND_RUN, title, sizeof title);
    names l;
    gs_status s = list_dir(dir, &l);
    gs_html *h = NULL;
    if (!s)
        s = gs_html_open(page_path, title, &h);
    if (s) {
        names_free(&l);
        return s;
    }
    char *params = read_text(dir, "params.ini");
    nav_up(h, dir);
    gs_html_heading(h, 1, NULL, title);
    run_summary(h, params);
    if (is_file(dir, "figure.png"))
        gs_html_image(h, "figure.png", "The tray at the figure's times, one panel per time", 0,
                      NULL, NULL);
    for (size_t i = 0; i < l.n; i++)
        if (has_prefix(l.v[i], "figure_") && has_suffix(l.v[i], ".png"))
            image_with_sources(h, dir, l.v[i], "A figure of the run");
    movies(h, dir, &l);
    int plots = 0;
    for (size_t i = 0; i < l.n; i++) {
        const char *n = l.v[i];
        if (!has_prefix(n, "plot_") || !has_suffix(n, ".png"))
            continue;
        if (!plots++)
            gs_html_heading(h, 2, "plots", "Plots");
        char column[256], alt[400];
        snprintf(column, sizeof column, "%.*s", (int)(strlen(n) - 9), n + 5);
        snprintf(alt, sizeof alt, "The %s against time", measure_words(column));
        image_with_sources(h, dir, n, alt);
    }
    series_section(h, dir);
    provenance_section(h, dir);
    params_section(h, params);
    files_section(h, dir);
    free(params);
    names_free(&l);
    return gs_html_close(h);
}

/* ---- a batch ---- */

static void members_section(gs_html *h, const char *dir, const names *l)
{
    table t = {0};
    int have = read_table(dir, "members.csv", &t);
    int c_member = have ? table_column(&t, "member") : -1, c_x = table_column(&t, "x"),
        c_late = table_column(&t, "late"), c_fit = table_column(&t, "fitted"),
        c_tau = table_column(&t, "tau");
    gs_html_heading(h, 2, "members", "Members");
    const char *head[] = {"member",  "compacity C", "N_p",    "seed",
                          "swept x", "late value",  "fitted", "tau [s]"};
    gs_html_table_open(h,
                       "One row per member; late values from members.csv (a member without "
                       "one did not finish or is not aggregated)",
                       head, 8);
    for (size_t i = 0; i < l->n; i++) {
        const char *m = l->v[i];
        char sub[PATH_MAX];
        if (!is_dir(dir, m) || gs_path_join(sub, sizeof sub, dir, m) || !is_file(sub, "params.ini"))
            continue;
        char *params = read_text(sub, "params.ini");
        char comp[32] = "-", np[32] = "-", seed[32] = "-", x[32] = "-", late[32] = "-",
             fit[32] = "-", tau[32] = "-";
        if (params) {
            snprintf(comp, sizeof comp, "%.4f", ini_number(params, "system", "compacity"));
            snprintf(np, sizeof np, "%.0f", ini_number(params, "system", "n_p"));
            snprintf(seed, sizeof seed, "%.0f", ini_number(params, "run", "seed"));
        }
        free(params);
        long index = has_prefix(m, "m") ? strtol(m + 1, NULL, 10) : -1;
        for (size_t r = 1; have && r < t.n_rows; r++) {
            if (strtol(table_cell(&t, r, c_member), NULL, 10) != index)
                continue;
            snprintf(x, sizeof x, "%.4g", strtod(table_cell(&t, r, c_x), NULL));
            snprintf(late, sizeof late, "%.4g", strtod(table_cell(&t, r, c_late), NULL));
            snprintf(fit, sizeof fit, "%s",
                     strcmp(table_cell(&t, r, c_fit), "1") == 0 ? "yes" : "no");
            double tv = strtod(table_cell(&t, r, c_tau), NULL);
            if (isfinite(tv))
                snprintf(tau, sizeof tau, "%.4g", tv);
        }
        char href[PATH_MAX];
        snprintf(href, sizeof href, "%s/index.html", m);
        const char *row[] = {m, comp, np, seed, x, late, fit, tau};
        const char *links[] = {href, NULL, NULL, NULL, NULL, NULL, NULL, NULL};
        gs_html_table_row(h, row, links, 8);
    }
    gs_html_table_close(h);
    if (have)
        table_free(&t);
}

/* The members' figures side by side, when the batch draws no aggregate (figure 2). */
static void member_figures(gs_html *h, const char *dir, const names *l)
{
    gs_html_raw(h, "<div class=\"cards\">\n");
    for (size_t i = 0; i < l->n; i++) {
        char sub[PATH_MAX];
        if (!is_dir(dir, l->v[i]) || gs_path_join(sub, sizeof sub, dir, l->v[i]) ||
            !is_file(sub, "figure.png"))
            continue;
        char *params = read_text(sub, "params.ini");
        char src[PATH_MAX], href[PATH_MAX], caption[256];
        snprintf(src, sizeof src, "%s/figure.png", l->v[i]);
        snprintf(href, sizeof href, "%s/index.html", l->v[i]);
        snprintf(caption, sizeof caption, "%s: compacity C = %.4f", l->v[i],
                 params ? ini_number(params, "system", "compacity") : NAN);
        free(params);
        gs_html_raw(h, "<div class=\"card\">");
        gs_html_image(h, src, caption, 0, href, caption);
        gs_html_raw(h, "</div>\n");
    }
    gs_html_raw(h, "</div>\n");
}

static gs_status write_dir(const char *dir);

/* The pages of a directory's members or figures, written before its own page links them. */
static gs_status write_subpages(const char *dir, const names *l)
{
    gs_status s = GS_OK;
    for (size_t i = 0; !s && i < l->n; i++)
        if (has_page(dir, l->v[i])) {
            char sub[PATH_MAX];
            s = gs_path_join(sub, sizeof sub, dir, l->v[i]);
            if (!s)
                s = write_dir(sub);
        }
    return s;
}

static gs_status batch_page(const char *dir, const char *page_path)
{
    names l;
    gs_status s = list_dir(dir, &l);
    if (!s)
        s = write_subpages(dir, &l);
    char title[512];
    page_title(dir, KIND_BATCH, title, sizeof title);
    gs_html *h = NULL;
    if (!s)
        s = gs_html_open(page_path, title, &h);
    if (s) {
        names_free(&l);
        return s;
    }
    nav_up(h, dir);
    gs_html_heading(h, 1, NULL, title);
    int figures = 0;
    for (size_t i = 0; i < l.n; i++) {
        const char *n = l.v[i];
        if (!has_prefix(n, "figure") || !has_suffix(n, ".png") || !is_file(dir, n))
            continue;
        char column[256], alt[400];
        size_t len = strlen(n);
        snprintf(column, sizeof column, "%.*s", len > 11 ? (int)(len - 11) : 0,
                 len > 11 ? n + 7 : "");
        if (column[0])
            snprintf(alt, sizeof alt, "The batch's figure: %s", measure_words(column));
        else
            snprintf(alt, sizeof alt,
                     "The members' figures, one row per member (the table below "
                     "gives each member's compacity)");
        image_with_sources(h, dir, n, alt);
        figures++;
    }
    if (!figures)
        member_figures(h, dir, &l);
    members_section(h, dir, &l);
    provenance_section(h, dir);
    files_section(h, dir);
    names_free(&l);
    return gs_html_close(h);
}

/* ---- a figure set ---- */

/* The picture that stands for a figure: its figure*.png at the top, else its first member's. */
static int thumbnail_of(const char *dir, const char *fig, char *out, size_t size)
{
    char sub[PATH_MAX];
    names l;
    if (gs_path_join(sub, sizeof sub, dir, fig) || list_dir(sub, &l))
        return 0;
    int found = 0;
    /* a directory of several figures (a histogram batch: figure_histogram.png and
       figure_peaks.png) shows the one its name or its figure's title echoes (figure 8, "Voronoi
       density peaks", the peaks), by the first four letters of the word after "figure_" */
    for (size_t i = 0; i < l.n && !found; i++) {
        const char *v = l.v[i];
        if (has_prefix(v, "figure_") && has_suffix(v, ".png") && strlen(v) >= 7 + 4 + 4 &&
            is_file(sub, v)) {
            char word[5];
            memcpy(word, v + 7, 4);
            word[4] = '\0';
            const char *title = gs_report_figure_title(figure_number_of(fig));
            if (strstr(fig, word) || (title && strstr(title, word)))
                found = snprintf(out, size, "%s/%s", fig, v) > 0;
        }
    }
    for (size_t i = 0; i < l.n && !found; i++)
        if (has_prefix(l.v[i], "figure") && has_suffix(l.v[i], ".png") && is_file(sub, l.v[i]))
            found = snprintf(out, size, "%s/%s", fig, l.v[i]) > 0;
    for (size_t i = 0; i < l.n && !found; i++) {
        char member[PATH_MAX];
        if (is_dir(sub, l.v[i]) && !gs_path_join(member, sizeof member, sub, l.v[i]) &&
            is_file(member, "figure.png"))
            found = snprintf(out, size, "%s/%s/figure.png", fig, l.v[i]) > 0;
    }
    names_free(&l);
    return found;
}

static void claims_section(gs_html *h, const char *dir)
{
    table t;
    if (!is_file(dir, "claims.csv") || !read_table(dir, "claims.csv", &t))
        return;
    int c_id = table_column(&t, "id"), c_quote = table_column(&t, "quote"),
        c_num = table_column(&t, "number"), c_unc = table_column(&t, "uncertainty"),
        c_crit = table_column(&t, "criterion"), c_verdict = table_column(&t, "verdict");
    gs_html_heading(h, 2, "claims", "The paper's statements and granseg's numbers");
    const char *head[] = {"claim", "the paper says", "granseg", "criterion", "verdict"};
    gs_html_table_open(h, "From claims.csv", head, 5);
    for (size_t r = 1; r < t.n_rows; r++) {
        char number[128];
        const char *unc = table_cell(&t, r, c_unc);
        snprintf(number, sizeof number, "%s%s%s", table_cell(&t, r, c_num), unc[0] ? " ± " : "",
                 unc);
        const char *row[] = {table_cell(&t, r, c_id), table_cell(&t, r, c_quote), number,
                             table_cell(&t, r, c_crit), table_cell(&t, r, c_verdict)};
        gs_html_table_row(h, row, NULL, 5);
    }
    gs_html_table_close(h);
    table_free(&t);
}

/* Whether a claim's place names figure n ("Sec. IV, Fig. 5"; "Figs. 10 and 12" does not
   count, each record names one figure). */
static int place_names_figure(const char *place, int n)
{
    for (const char *p = strstr(place, "Fig. "); p; p = strstr(p + 1, "Fig. ")) {
        const char *d = p + 5;
        if (atoi(d) == n && isdigit((unsigned char)*d)) {
            while (isdigit((unsigned char)*d))
                d++;
            if (!isdigit((unsigned char)*d))
                return 1;
        }
    }
    return 0;
}

/* Under a figure's card, the verdict of each claim about that figure, with granseg's number:
   what a reader looks for first, beside the picture. */
static void card_claims(gs_html *h, const table *t, int figure)
{
    if (!t || !figure)
        return;
    int c_id = table_column(t, "id"), c_place = table_column(t, "place"),
        c_num = table_column(t, "number"), c_unc = table_column(t, "uncertainty"),
        c_verdict = table_column(t, "verdict"), c_quote = table_column(t, "quote");
    int open = 0;
    for (size_t r = 1; r < t->n_rows; r++) {
        if (!place_names_figure(table_cell(t, r, c_place), figure))
            continue;
        if (!open)
            gs_html_raw(h, "<ul class=\"claims\">");
        open = 1;
        const char *unc = table_cell(t, r, c_unc), *num = table_cell(t, r, c_num);
        gs_html_raw(h, "<li><b>");
        gs_html_text(h, table_cell(t, r, c_verdict));
        gs_html_raw(h, "</b> ");
        gs_html_textf(h, "(%s", table_cell(t, r, c_id));
        if (num[0] && strcmp(num, "-") != 0)
            gs_html_textf(h, ": %s%s%s", num, unc[0] && strcmp(unc, "-") != 0 ? " ± " : "",
                          unc[0] && strcmp(unc, "-") != 0 ? unc : "");
        gs_html_text(h, ") ");
        gs_html_text(h, table_cell(t, r, c_quote));
        gs_html_raw(h, "</li>");
    }
    if (open)
        gs_html_raw(h, "</ul>");
}

static gs_status paper_page(const char *dir, const char *page_path)
{
    names l;
    gs_status s = list_dir(dir, &l);
    if (!s)
        s = write_subpages(dir, &l);
    char title[512];
    page_title(dir, KIND_PAPER, title, sizeof title);
    gs_provenance p;
    const char *from;
    int have_prov = find_provenance(dir, &p, &from) && !from[0];
    gs_html *h = NULL;
    if (!s)
        s = gs_html_open(page_path, "granseg: the paper's figures", &h);
    if (s) {
        names_free(&l);
        return s;
    }
    table claims;
    int have_claims = is_file(dir, "claims.csv") && read_table(dir, "claims.csv", &claims);
    gs_html_heading(h, 1, NULL, "The paper's figures, reproduced by granseg");
    gs_html_raw(h, "<p>");
    gs_html_text(h, "Ehrhardt, Stephenson and Reis, \"Segregation mechanisms in a numerical model "
                    "of a binary granular mixture\", Phys. Rev. E 71, 041301 (2005). ");
    if (have_prov)
        gs_html_textf(h, "Made by `%s` at commit %s, finished %s. ", p.command, p.commit, p.date);
    gs_html_text(h, "Each picture opens its figure's page.");
    gs_html_raw(h, "</p>\n<div class=\"cards\">\n");
    for (size_t i = 0; i < l.n; i++) {
        if (!has_page(dir, l.v[i]))
            continue;
        char sub[PATH_MAX], ftitle[512], thumb[PATH_MAX], href[PATH_MAX];
        if (gs_path_join(sub, sizeof sub, dir, l.v[i]))
            continue;
        page_title(sub, kind_of(sub), ftitle, sizeof ftitle);
        snprintf(href, sizeof href, "%s/index.html", l.v[i]);
        gs_html_raw(h, "<div class=\"card\">");
        if (thumbnail_of(dir, l.v[i], thumb, sizeof thumb))
            gs_html_image(h, thumb, ftitle, 0, href, NULL);
        gs_html_raw(h, "<p>");
        gs_html_link(h, href, ftitle);
        gs_html_raw(h, "</p>");
        card_claims(h, have_claims ? &claims : NULL, figure_number_of(l.v[i]));
        gs_html_raw(h, "</div>\n");
    }
    gs_html_raw(h, "</div>\n");
    if (have_claims)
        table_free(&claims);
    claims_section(h, dir);
    provenance_section(h, dir);
    files_section(h, dir);
    names_free(&l);
    return gs_html_close(h);
}

/* ---- a trade-off ---- */

static gs_status tradeoff_page(const char *dir, const char *page_path)
{
    char title[512];
    page_title(dir, KIND_TRADEOFF, title, sizeof title);
    gs_html *h = NULL;
    gs_status s = gs_html_open(page_path, title, &h);
    if (s)
        return s;
    nav_up(h, dir);
    gs_html_heading(h, 1, NULL, title);
    gs_html_paragraph(h, "The error of each measure against the reference setting, and the CPU "
                         "time each setting took, one panel per knob.");
    if (is_file(dir, "tradeoff.png"))
        image_with_sources(h, dir, "tradeoff.png", "Error against CPU cost, one panel per knob");
    table t;
    if (read_table(dir, "tradeoff.csv", &t)) {
        gs_html_heading(h, 2, "table", "Error against cost");
        gs_html_table_open(h, "tradeoff.csv", (const char *const *)t.rows[0], t.n_cells[0]);
        /* numbers to four figures (the CSV keeps every digit), NaN as "-" */
        for (size_t r = 1; r < t.n_rows; r++) {
            size_t n = t.n_cells[r] < t.n_cells[0] ? t.n_cells[r] : t.n_cells[0];
            char(*shown)[48] = calloc(n ? n : 1, sizeof *shown);
            const char **cells = calloc(n ? n : 1, sizeof *cells);
            for (size_t c = 0; shown && cells && c < n; c++) {
                char *end;
                const char *v = t.rows[r][c];
                double x = strtod(v, &end);
                if (*v && *end == 0 && isnan(x))
                    cells[c] = "-";
                else if (*v && *end == 0 && snprintf(shown[c], sizeof shown[c], "%.4g", x) > 0)
                    cells[c] = shown[c];
                else
                    cells[c] = v;
            }
            if (shown && cells)
                gs_html_table_row(h, cells, NULL, n);
            free(shown);
            free(cells);
        }
        gs_html_table_close(h);
        table_free(&t);
    }
    provenance_section(h, dir);
    files_section(h, dir);
    return gs_html_close(h);
}

static gs_status write_dir(const char *dir)
{
    char page[PATH_MAX];
    gs_status s = gs_path_join(page, sizeof page, dir, "index.html");
    if (s)
        return s;
    switch (kind_of(dir)) {
    case KIND_RUN:
        return run_page(dir, page);
    case KIND_BATCH:
        return batch_page(dir, page);
    case KIND_PAPER:
        return paper_page(dir, page);
    case KIND_TRADEOFF:
        return tradeoff_page(dir, page);
    default:
        return gs_error(GS_ERR_INVALID,
                        "%s holds no run (params.ini), batch (members.csv, m000/), figure set "
                        "(figNN/) or trade-off (tradeoff.csv)",
                        dir);
    }
}

gs_status gs_report_write(const char *dir)
{
    return write_dir(dir);
}
