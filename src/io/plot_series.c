/* Time-series plots of a series.csv: one plot per measure column, so that a run's `plot`
   product shows what its measures did over time. */
#include <limits.h>
#include <stdio.h>
#include <string.h>

#include "granseg/csv.h"
#include "granseg/path.h"
#include "granseg/plot.h"

/* Axis label with units for the known columns; NULL for others (the name is used). */
static const char *column_label(const char *name)
{
    static const struct {
        const char *name, *label;
    } known[] = {
        {"msw", "mean stripe width [m]"},
        {"available_area", "area available to p's [fraction]"},
        {"rho_mean", "mean local density of c's [1]"},
        {"rho_std", "sd of local density of c's [1]"},
        {"ke_mean_c", "mean kinetic energy per c [J]"},
        {"ke_mean_p", "mean kinetic energy per p [J]"},
        {"temp_c", "fluctuation kinetic energy per c [J]"},
        {"temp_p", "fluctuation kinetic energy per p [J]"},
        {"temp_c_x", "fluctuation kinetic energy per c, x part [J]"},
        {"temp_c_y", "fluctuation kinetic energy per c, y part [J]"},
        {"temp_p_x", "fluctuation kinetic energy per p, x part [J]"},
        {"temp_p_y", "fluctuation kinetic energy per p, y part [J]"},
        {"pressure", "pressure [N/m]"},
        {"c_x_walls", "c's at the end walls / uniform [1]"},
        {"c_y_walls", "c's at the side walls / uniform [1]"},
    };
    for (size_t i = 0; i < sizeof known / sizeof known[0]; i++)
        if (strcmp(known[i].name, name) == 0)
            return known[i].label;
    return NULL;
}

/* The runner's own columns, not a measure's: the base columns, and the cumulative collision
   counts by species pair that runs with the temperature measure add. */
static int is_contract(const char *name)
{
    static const char *const base[] = {"t",
                                       "collisions",
                                       "ke_c",
                                       "ke_p",
                                       "ke_mean_c",
                                       "ke_mean_p",
                                       "pressure",
                                       "collisions_cc",
                                       "collisions_cp",
                                       "collisions_pp",
                                       "collisions_cw",
                                       "collisions_pw"};
    for (size_t i = 0; i < sizeof base / sizeof base[0]; i++)
        if (strcmp(base[i], name) == 0)
            return 1;
    return 0;
}

gs_status gs_plot_series_file(const char *series_csv, const char *dir, const char *title)
{
    gs_csv_table tab = {0};
    gs_status s = gs_csv_read(series_csv, &tab);
    if (s)
        return s;
    const double *t = gs_csv_table_column(&tab, "t");
    if (!t) {
        gs_csv_table_free(&tab);
        return gs_error(GS_ERR_PARSE, "%s: no column t", series_csv);
    }
    int measures = 0;
    for (size_t c = 0; c < tab.n_columns; c++)
        measures += !is_contract(tab.names[c]) && strcmp(tab.names[c], "rho_cells") != 0;
    for (size_t c = 0; !s && c < tab.n_columns; c++) {
        const char *name = tab.names[c];
        int want = measures ? !is_contract(name) && strcmp(name, "rho_cells") != 0
                            : strcmp(name, "ke_mean_c") == 0 || strcmp(name, "ke_mean_p") == 0;
        if (!want)
            continue;
        gs_plot_def def = gs_plot_def_default();
        /* the title in words: the axis's quantity without its unit, against time, and the
           run's name ("Mean stripe width against time: demo") */
        const char *label = column_label(name) ? column_label(name) : name;
        const char *unit = strstr(label, " [");
        char words[320];
        int len = unit ? (int)(unit - label) : (int)strlen(label);
        snprintf(words, sizeof words, "%c%.*s against time: %s",
                 label[0] >= 'a' && label[0] <= 'z' ? label[0] - 'a' + 'A' : label[0], len - 1,
                 label + 1, title);
        def.title = words;
        def.x_label = "t [s]";
        def.y_label = label;
        /* the stripe width is drawn in mm, the unit a reader thinks in; the CSV keeps metres */
        if (strcmp(name, "msw") == 0) {
            def.y_label = "mean stripe width [mm]";
            def.y_scale = 1e3;
        }
        gs_plot_curve cv = {.label = name, .n = tab.n_rows, .x = t, .y = tab.columns[c], .line = 1};
        char stem[PATH_MAX];
        s = gs_path_format(stem, sizeof stem, "%s/plot_%s", dir, name);
        if (!s)
            s = gs_plot_write(&def, &cv, 1, stem);
    }
    gs_csv_table_free(&tab);
    return s;
}
