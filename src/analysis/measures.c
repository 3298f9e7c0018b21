#include "granseg/measures.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "granseg/available_area.h"
#include "granseg/domains.h"
#include "granseg/end_walls.h"
#include "granseg/histogram.h"
#include "granseg/temperature.h"
#include "granseg/voronoi.h"
#include "granseg/walls.h"

/* M_TIMED: the measures with an interval key of their own, whose schedules a checkpoint saves;
   the ones after it have no schedule of their own: walls and end_walls are due at every row
   (they cost O(N) a sample), domains, domain_shape and mask_persistence at msw's times (they
   read msw's mask), on msw's schedule, which runs when any of them is named. So the saved
   schedules keep their layout whatever measures there are. */
enum {
    M_MSW,
    M_AREA,
    M_VORONOI,
    M_TEMP,
    M_TIMED,
    M_WALLS = M_TIMED,
    M_DOMAINS,
    M_END_WALLS,
    M_DOMAIN_SHAPE,
    M_PERSISTENCE,
    M_COUNT
};
/* the measures that read the MSW mask, and those of them that label it */
static const unsigned mask_users =
    GS_MEASURE_MSW | GS_MEASURE_DOMAINS | GS_MEASURE_DOMAIN_SHAPE | GS_MEASURE_MASK_PERSISTENCE;
static const unsigned labellers = GS_MEASURE_DOMAINS | GS_MEASURE_DOMAIN_SHAPE;
_Static_assert((int)M_COUNT == (int)GS_MEASURE_COUNT, "one bit per measure");

static const char *const msw_cols[] = {"msw"};
static const char *const area_cols[] = {"available_area"};
static const char *const vor_cols[] = {"rho_mean", "rho_std", "rho_cells"};
/* temp_*: mean kinetic energy of the fluctuations about the species' mass-weighted mean
   velocity, per particle [J]; the runner's base columns carry the total and mean kinetic
   energies, so a column name means the same with or without this measure. */
static const char *const temp_cols[] = {"temp_c",   "temp_p",   "temp_c_x",
                                        "temp_c_y", "temp_p_x", "temp_p_y"};
/* c_x_walls, c_y_walls: first-layer enrichment of the c's at the end and side walls */
static const char *const walls_cols[] = {"c_x_walls", "c_y_walls"};
/* the number of c domains in the MSW mask, their mean area [m^2], the largest one's share */
static const char *const domains_cols[] = {"domains_c", "domain_area_c", "largest_domain_fraction"};
/* the widths of the regions at x = 0 and x = lx below half the bulk's area fraction [m], and
   that bulk fraction */
static const char *const end_walls_cols[] = {"end_gap_left", "end_gap_right", "bulk_area_fraction"};
/* the area-weighted geometric mean over the c domains of sqrt(I_yy / I_xx), and the ratio of
   the summed moments */
static const char *const shape_cols[] = {"domain_anisotropy_c", "domain_anisotropy_sum_c"};
/* the share of the mask's pixels that were mask pixels at the previous evaluation, and the time
   since it [s] */
static const char *const persistence_cols[] = {"mask_persistence_c", "mask_persistence_dt"};
static const char *const *const cols_of[M_COUNT] = {msw_cols,       area_cols,  vor_cols,
                                                    temp_cols,      walls_cols, domains_cols,
                                                    end_walls_cols, shape_cols, persistence_cols};
static const size_t ncols_of[M_COUNT] = {1, 1, 3, 6, 2, 3, 3, 2, 2};

struct gs_measure_set {
    unsigned measures;
    double interval[M_COUNT];
    double next_due[M_COUNT];
    size_t first_col[M_COUNT];
    size_t ncols;
    const char *names[32];
    gs_msw_def msw_def;
    gs_msw_workspace *msw;
    gs_domains_workspace *domains;
    gs_end_walls_workspace *end_walls;
    gs_voronoi *vor;
    gs_histogram *hist;
    const gs_voronoi_cells *cells;
    int msw_valid;
    /* mask_persistence's state: the mask at its last evaluation (nx x ny pixels, 0 or 1) and
       that evaluation's time; has_previous = 0 before the first */
    uint8_t *previous;
    size_t previous_nx, previous_ny;
    double previous_time;
    int has_previous;
};

void gs_measure_set_free(gs_measure_set *set)
{
    if (!set)
        return;
    gs_msw_workspace_free(set->msw);
    gs_domains_workspace_free(set->domains);
    gs_end_walls_workspace_free(set->end_walls);
    gs_voronoi_free(set->vor);
    gs_histogram_free(set->hist);
    free(set->previous);
    free(set);
}

gs_status gs_measure_set_create(const gs_sample_def *sample, const gs_msw_def *msw,
                                gs_measure_set **out)
{
    if (!sample || !out)
        return gs_error(GS_ERR_INVALID, "measures: no sample definition or output");
    *out = NULL;
    if (sample->measures & ~((1u << M_COUNT) - 1))
        return gs_error(GS_ERR_INVALID, "measures: unknown measure bits 0x%x", sample->measures);
    const double iv[M_COUNT] = {sample->msw_interval,
                                sample->area_interval,
                                sample->voronoi_interval,
                                sample->temperature_interval,
                                0.0,
                                0.0,
                                0.0,
                                0.0,
                                0.0}; /* the mask's measures keep msw's schedule */
    for (int k = 0; k < M_COUNT; k++)
        if (!(isfinite(iv[k]) && iv[k] >= 0))
            return gs_error(GS_ERR_INVALID, "measures: interval %g must be >= 0", iv[k]);
    gs_msw_def def = msw ? *msw : gs_msw_def_default();
    const unsigned raster = mask_users | GS_MEASURE_END_WALLS;
    gs_status s = (sample->measures & raster) ? gs_msw_def_check(&def) : GS_OK;
    if (s)
        return s;
    if ((sample->measures & GS_MEASURE_VORONOI) && sample->voronoi_bins < 1)
        return gs_error(GS_ERR_INVALID, "measures: voronoi_bins %ld must be >= 1",
                        sample->voronoi_bins);
    gs_measure_set *set = calloc(1, sizeof *set);
    if (!set)
        return gs_error(GS_ERR_NOMEM, "measures: cannot allocate");
    set->measures = sample->measures;
    set->msw_def = def;
    for (int k = 0; k < M_COUNT; k++) {
        set->interval[k] = iv[k];
        set->first_col[k] = set->ncols;
        if (!(set->measures & (1u << k)))
            continue;
        for (size_t c = 0; c < ncols_of[k]; c++)
            set->names[set->ncols++] = cols_of[k][c];
    }
    if (set->measures & mask_users)
        s = gs_msw_workspace_create(&set->msw);
    if (!s && (set->measures & labellers))
        s = gs_domains_workspace_create(&set->domains);
    if (!s && (set->measures & GS_MEASURE_END_WALLS))
        s = gs_end_walls_workspace_create(&set->end_walls);
    if (!s && (set->measures & (GS_MEASURE_VORONOI | GS_MEASURE_AVAILABLE_AREA)))
        s = gs_voronoi_create(&set->vor);
    if (!s && (set->measures & GS_MEASURE_VORONOI))
        s = gs_histogram_create((size_t)sample->voronoi_bins, 0.0, 1.0, &set->hist);
    if (s) {
        gs_measure_set_free(set);
        return s;
    }
    *out = set;
    return GS_OK;
}

size_t gs_measure_set_column_count(const gs_measure_set *set)
{
    return set ? set->ncols : 0;
}

const char *gs_measure_set_column_name(const gs_measure_set *set, size_t k)
{
    return set && k < set->ncols ? set->names[k] : NULL;
}

/* The first multiple of dt clearly after `after` (a time equal to a multiple up to rounding
 * counts as that multiple, so that feeding back the previous answer moves on). */
static double next_multiple(double dt, double after)
{
    double k = floor(after / dt + 1e-9) + 1;
    if (k < 0)
        k = 0;
    double t = k * dt;
    while (t <= after + 1e-9 * dt)
        t = ++k * dt;
    return t;
}

/* Whether schedule k runs: its measure is named, or, for msw's, a measure of its mask is. */
static int scheduled(const gs_measure_set *set, int k)
{
    unsigned users = 1u << k;
    if (k == M_MSW)
        users |= mask_users;
    return (set->measures & users) != 0;
}

double gs_measure_set_next_time(const gs_measure_set *set, double after)
{
    double t = INFINITY;
    if (!set)
        return t;
    for (int k = 0; k < M_TIMED; k++)
        if (scheduled(set, k) && set->interval[k] > 0)
            t = fmin(t, next_multiple(set->interval[k], after));
    return t;
}

/* Whether schedule k is due at t (advancing it); the untimed measures are due at every row. */
static int due(gs_measure_set *set, int k, double t)
{
    if (!scheduled(set, k))
        return 0;
    if (k >= M_TIMED)
        return 1;
    double dt = set->interval[k];
    if (dt == 0)
        return 1;
    if (t < set->next_due[k] - 1e-9 * dt)
        return 0;
    set->next_due[k] = next_multiple(dt, t);
    return 1;
}

static gs_status eval_area_voronoi(gs_measure_set *set, const gs_snapshot *snap, int do_area,
                                   int do_vor, double *row)
{
    gs_status s = GS_OK;
    if (do_area) {
        double *out = row + set->first_col[M_AREA];
        size_t np = gs_snapshot_count(snap, GS_SPECIES_P);
        *out = NAN;
        /* Without p's the radius of the excluded disks is unknown: no value, not an error. */
        if (np > 0 && (s = gs_available_area_compute(set->vor, snap, -1, out)))
            return s;
    }
    if (do_vor) {
        double *out = row + set->first_col[M_VORONOI];
        out[0] = out[1] = NAN;
        out[2] = 0;
        if (gs_snapshot_count(snap, GS_SPECIES_C) < 3)
            return GS_OK;
        gs_voronoi_stats st;
        /* After the available area of equal c's the Voronoi diagram is already there. */
        s = gs_voronoi_is_plain_of_c(set->vor, snap)
                ? gs_voronoi_density_reuse(set->vor, snap, &st, &set->cells)
                : gs_voronoi_density(set->vor, snap, &st, &set->cells);
        if (s)
            return s;
        out[0] = st.rho_mean;
        out[1] = st.rho_std;
        out[2] = (double)st.cells;
        s = gs_histogram_add(set->hist, set->cells->n_cells, set->cells->rho);
    }
    return s;
}

/* The mask's persistence since mask_persistence's last evaluation, into o[0] and the time since
   it into o[1] (both NaN at the first); then this mask becomes the previous one. */
static gs_status eval_persistence(gs_measure_set *set, double t, double *o)
{
    const gs_scalar_field *f = gs_msw_field(set->msw);
    size_t np = f->nx * f->ny;
    if (set->has_previous) {
        if (set->previous_nx != f->nx || set->previous_ny != f->ny)
            return gs_error(GS_ERR_INVALID,
                            "mask persistence: the previous mask is %zu x %zu pixels, this one "
                            "%zu x %zu",
                            set->previous_nx, set->previous_ny, f->nx, f->ny);
        gs_status s = gs_mask_persistence(set->previous, f->mask, np, &o[0]);
        if (s)
            return s;
        o[1] = t - set->previous_time;
    } else {
        uint8_t *m = realloc(set->previous, np ? np : 1);
        if (!m)
            return gs_error(GS_ERR_NOMEM, "mask persistence: cannot allocate %zu pixels", np);
        set->previous = m;
        set->previous_nx = f->nx;
        set->previous_ny = f->ny;
    }
    memcpy(set->previous, f->mask, np);
    set->previous_time = t;
    set->has_previous = 1;
    return GS_OK;
}

gs_status gs_measure_set_evaluate(gs_measure_set *set, const gs_snapshot *snap, double *row)
{
    if (!set || !snap || !row)
        return gs_error(GS_ERR_INVALID, "measures: no set, snapshot or row");
    for (size_t c = 0; c < set->ncols; c++)
        row[c] = NAN;
    double t = snap->time;
    if (!isfinite(t))
        return gs_error(GS_ERR_INVALID, "measures: snapshot time %g", t);
    int d[M_COUNT];
    for (int k = 0; k < M_COUNT; k++)
        d[k] = k == M_DOMAINS || k == M_DOMAIN_SHAPE || k == M_PERSISTENCE ? 0 : due(set, k, t);
    /* one schedule, one field: the mask's measures read the mask msw has just measured */
    int mask_due = d[M_MSW];
    d[M_MSW] = mask_due && (set->measures & GS_MEASURE_MSW);
    d[M_DOMAINS] = mask_due && (set->measures & GS_MEASURE_DOMAINS);
    d[M_DOMAIN_SHAPE] = mask_due && (set->measures & GS_MEASURE_DOMAIN_SHAPE);
    d[M_PERSISTENCE] = mask_due && (set->measures & GS_MEASURE_MASK_PERSISTENCE);
    gs_status s = GS_OK;
    if (mask_due) {
        gs_msw_result r;
        if ((s = gs_msw_compute(set->msw, &set->msw_def, snap, &r)))
            return s;
        if (d[M_MSW])
            row[set->first_col[M_MSW]] = r.msw;
        set->msw_valid = 1;
    }
    if (d[M_DOMAINS] || d[M_DOMAIN_SHAPE]) {
        gs_domains dm;
        if ((s = gs_domains_compute(set->domains, gs_msw_field(set->msw), &dm)))
            return s;
        if (d[M_DOMAINS]) {
            double *o = row + set->first_col[M_DOMAINS];
            o[0] = (double)dm.count;
            o[1] = dm.area_mean;
            o[2] = dm.largest_fraction;
        }
        if (d[M_DOMAIN_SHAPE]) {
            double *o = row + set->first_col[M_DOMAIN_SHAPE];
            o[0] = dm.anisotropy;
            o[1] = dm.anisotropy_sum;
        }
    }
    if (d[M_PERSISTENCE] && (s = eval_persistence(set, t, row + set->first_col[M_PERSISTENCE])))
        return s;
    if (d[M_AREA] || d[M_VORONOI])
        if ((s = eval_area_voronoi(set, snap, d[M_AREA], d[M_VORONOI], row)))
            return s;
    if (d[M_TEMP]) {
        gs_temperature tp[GS_SPECIES_COUNT];
        if ((s = gs_temperature_compute(snap, tp)))
            return s;
        double *o = row + set->first_col[M_TEMP];
        const gs_temperature *c = &tp[GS_SPECIES_C], *p = &tp[GS_SPECIES_P];
        const double v[6] = {c->fluct, p->fluct, c->fluct_x, c->fluct_y, p->fluct_x, p->fluct_y};
        for (int k = 0; k < 6; k++)
            o[k] = v[k];
    }
    if (d[M_WALLS]) {
        gs_walls w;
        if ((s = gs_walls_compute(snap, &w)))
            return s;
        double *o = row + set->first_col[M_WALLS];
        o[0] = w.x_walls;
        o[1] = w.y_walls;
    }
    if (d[M_END_WALLS]) {
        gs_end_walls e;
        if ((s = gs_end_walls_compute(set->end_walls, &set->msw_def, snap, &e)))
            return s;
        double *o = row + set->first_col[M_END_WALLS];
        o[0] = e.gap_left;
        o[1] = e.gap_right;
        o[2] = e.bulk;
    }
    return GS_OK;
}

const gs_scalar_field *gs_measure_set_msw_field(const gs_measure_set *set)
{
    return set && set->msw_valid ? gs_msw_field(set->msw) : NULL;
}

const gs_voronoi_cells *gs_measure_set_voronoi(const gs_measure_set *set)
{
    return set ? set->cells : NULL;
}

/* "GSMSET1": a block of its own after the simulation's state, so that a reader can tell a
   checkpoint without it from a damaged one. */
#define MEASURE_STATE_MAGIC 0x315445534d5347ull

/* mask_persistence's previous mask, after the histogram and only with that measure, so that the
   state of every other measure set keeps its bytes: whether there is one, its grid, its time,
   then its nx x ny bytes */
static gs_status save_previous(const gs_measure_set *set, FILE *out)
{
    if (!(set->measures & GS_MEASURE_MASK_PERSISTENCE))
        return GS_OK;
    uint64_t head[3] = {(uint64_t)set->has_previous, set->previous_nx, set->previous_ny};
    size_t np = set->has_previous ? set->previous_nx * set->previous_ny : 0;
    if (fwrite(head, sizeof head, 1, out) != 1 ||
        fwrite(&set->previous_time, sizeof set->previous_time, 1, out) != 1 ||
        (np && fwrite(set->previous, np, 1, out) != 1))
        return gs_error(GS_ERR_IO, "measures: cannot write the previous mask");
    return GS_OK;
}

static gs_status load_previous(gs_measure_set *set, FILE *in)
{
    if (!(set->measures & GS_MEASURE_MASK_PERSISTENCE))
        return GS_OK;
    uint64_t head[3];
    double time;
    if (fread(head, sizeof head, 1, in) != 1 || fread(&time, sizeof time, 1, in) != 1)
        return gs_error(GS_ERR_PARSE, "measures: no saved previous mask (truncated or damaged)");
    /* a grid of at most 2^15 pixels a side: no product overflows, no size is absurd */
    const uint64_t side = (uint64_t)1 << 15;
    if (head[0] > 1 || (head[0] && (head[1] < 1 || head[1] > side || head[2] < 1 ||
                                    head[2] > side || !isfinite(time) || time < 0)))
        return gs_error(GS_ERR_PARSE, "measures: the previous mask's grid %llu x %llu at %g s",
                        (unsigned long long)head[1], (unsigned long long)head[2], time);
    if (!head[0]) {
        set->has_previous = 0;
        return GS_OK;
    }
    size_t nx = (size_t)head[1], ny = (size_t)head[2], np = nx * ny;
    uint8_t *m = malloc(np);
    if (!m)
        return gs_error(GS_ERR_NOMEM, "measures: cannot allocate the previous mask");
    if (fread(m, np, 1, in) != 1) {
        free(m);
        return gs_error(GS_ERR_PARSE, "measures: the previous mask is truncated");
    }
    for (size_t p = 0; p < np; p++)
        if (m[p] > 1) {
            unsigned bad = m[p];
            free(m);
            return gs_error(GS_ERR_PARSE, "measures: the previous mask holds %u at pixel %zu", bad,
                            p);
        }
    free(set->previous);
    set->previous = m;
    set->previous_nx = nx;
    set->previous_ny = ny;
    set->previous_time = time;
    set->has_previous = 1;
    return GS_OK;
}

gs_status gs_measure_set_save(const gs_measure_set *set, FILE *out)
{
    if (!set || !out)
        return gs_error(GS_ERR_INVALID, "measures: no set or stream");
    uint64_t head[3] = {MEASURE_STATE_MAGIC, set->measures, set->hist != NULL};
    if (fwrite(head, sizeof head, 1, out) != 1 ||
        fwrite(set->next_due, sizeof(double) * M_TIMED, 1, out) != 1)
        return gs_error(GS_ERR_IO, "measures: cannot write the state");
    gs_status s = set->hist ? gs_histogram_save(set->hist, out) : GS_OK;
    return s ? s : save_previous(set, out);
}

gs_status gs_measure_set_load(gs_measure_set *set, FILE *in)
{
    if (!set || !in)
        return gs_error(GS_ERR_INVALID, "measures: no set or stream");
    uint64_t head[3];
    double next_due[M_TIMED];
    if (fread(head, sizeof head, 1, in) != 1 || head[0] != MEASURE_STATE_MAGIC ||
        fread(next_due, sizeof next_due, 1, in) != 1)
        return gs_error(GS_ERR_PARSE, "measures: no saved measure state (truncated or damaged)");
    for (int k = 0; k < M_TIMED; k++)
        if (isnan(next_due[k]) || next_due[k] < 0)
            return gs_error(GS_ERR_PARSE, "measures: a measure's next time is %g s", next_due[k]);
    if (head[1] != set->measures || head[2] != (set->hist != NULL))
        return gs_error(GS_ERR_PARSE,
                        "measures: saved for measures 0x%llx, this run has 0x%x (the preset's "
                        "[sample] measures changed since the checkpoint)",
                        (unsigned long long)head[1], set->measures);
    gs_status s = set->hist ? gs_histogram_load(set->hist, in) : GS_OK;
    if (!s)
        s = load_previous(set, in);
    if (!s)
        memcpy(set->next_due, next_due, sizeof next_due); /* the others have no schedule */
    return s;
}

gs_status gs_measure_set_write_histogram(const gs_measure_set *set, FILE *out)
{
    if (!set || !set->hist)
        return gs_error(GS_ERR_INVALID, "measures: the voronoi measure is not in this set");
    return gs_histogram_write_csv(set->hist, "rho", out);
}
