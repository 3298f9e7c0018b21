/// The measure set: the measures a preset's [sample] section names, evaluated on snapshots and
/// written by the runner as columns of series.csv. A measure that is not named is never computed.
#ifndef GRANSEG_MEASURES_H
#define GRANSEG_MEASURES_H

#include <stddef.h>
#include <stdio.h>

#include "granseg/fields.h"
#include "granseg/msw.h"
#include "granseg/params.h"
#include "granseg/snapshot.h"
#include "granseg/status.h"

/// Bits of gs_sample_def.measures, in the order of the names in the preset.
enum {
    GS_MEASURE_MSW = 1u << 0,              ///< "msw"
    GS_MEASURE_AVAILABLE_AREA = 1u << 1,   ///< "available_area"
    GS_MEASURE_VORONOI = 1u << 2,          ///< "voronoi"
    GS_MEASURE_TEMPERATURE = 1u << 3,      ///< "temperature"
    GS_MEASURE_WALLS = 1u << 4,            ///< "walls" (every series row: no interval key)
    GS_MEASURE_DOMAINS = 1u << 5,          ///< "domains" (at msw_interval, from the MSW mask)
    GS_MEASURE_END_WALLS = 1u << 6,        ///< "end_walls" (every series row: no interval key)
    GS_MEASURE_DOMAIN_SHAPE = 1u << 7,     ///< "domain_shape" (at msw_interval, the MSW mask)
    GS_MEASURE_MASK_PERSISTENCE = 1u << 8, ///< "mask_persistence" (at msw_interval, the MSW mask)
};

/// How many measures there are (the bits above).
enum { GS_MEASURE_COUNT = 9 };

typedef struct gs_sample_def {
    unsigned measures; ///< bit set over "msw", "available_area", "voronoi", "temperature",
                       ///< "walls", "domains", "end_walls", "domain_shape", "mask_persistence"
    double msw_interval, area_interval, voronoi_interval,
        temperature_interval; ///< [s]; 0 = every sample
    long voronoi_bins;        ///< bins of the rho histogram over [0, 1]
} gs_sample_def;

/// measures = msw, available_area; msw_interval = 0.0209 s and area_interval = 0.838 s (the
/// paper's); voronoi_interval = 0.838 s; temperature_interval = 0 (every sample); 100 bins.
gs_sample_def gs_sample_def_default(void);

/// Preset keys of section "sample": measures, msw_interval, area_interval, voronoi_interval,
/// temperature_interval, voronoi_bins.
extern const gs_param gs_sample_params[];
extern const size_t gs_sample_param_count;

typedef struct gs_measure_set gs_measure_set;

/// Makes a measure set for the measures `sample` names; `msw` (the raster that msw, domains,
/// domain_shape, mask_persistence and end_walls use) may be NULL for its defaults.
gs_status gs_measure_set_create(const gs_sample_def *sample, const gs_msw_def *msw,
                                gs_measure_set **out);

/// Columns the set fills, in order: "msw"; "available_area"; "rho_mean", "rho_std", "rho_cells";
/// "temp_c", "temp_p", "temp_c_x", "temp_c_y", "temp_p_x", "temp_p_y"; "c_x_walls", "c_y_walls";
/// "domains_c", "domain_area_c", "largest_domain_fraction"; "end_gap_left", "end_gap_right",
/// "bulk_area_fraction"; "domain_anisotropy_c", "domain_anisotropy_sum_c"; "mask_persistence_c",
/// "mask_persistence_dt" (only those of named measures). temp_s is the mean kinetic energy per
/// particle of species s's velocity fluctuations about its mass-weighted mean velocity [J];
/// temp_s_x and temp_s_y are its x and y parts (temp_s = temp_s_x + temp_s_y). c_x_walls and
/// c_y_walls are the c's first-layer enrichment at the x and y walls (gs_walls_compute). The
/// domains columns are gs_domains_compute's count, mean area [m^2] and largest share of the
/// MSW mask, due with msw (its interval, its field); the end_walls columns are
/// gs_end_walls_compute's gaps [m] and bulk fraction, due at every row. The domain_shape columns
/// are gs_domains_compute's anisotropy and anisotropy_sum, and the mask_persistence ones
/// gs_mask_persistence of the mask at the previous evaluation and this one, and the time
/// between the two [s] (NaN at the first evaluation), all due with msw.
size_t gs_measure_set_column_count(const gs_measure_set *set);
const char *gs_measure_set_column_name(const gs_measure_set *set, size_t k);

/// The next time > `after` [s] at which a measure with a positive interval is due (multiples of
/// its interval), or INFINITY if none. Measures of interval 0 add no times of their own: they
/// are due at every sample the runner takes.
double gs_measure_set_next_time(const gs_measure_set *set, double after);

/// Fills row[0 .. column_count-1]: values of the measures due at snap->time, NAN for the others.
gs_status gs_measure_set_evaluate(gs_measure_set *set, const gs_snapshot *snap, double *row);

/// The MSW field and mask last computed (by msw or a measure of its mask), or NULL.
const gs_scalar_field *gs_measure_set_msw_field(const gs_measure_set *set);

/// The Voronoi cells of the c's last computed (voronoi measure), or NULL.
const gs_voronoi_cells *gs_measure_set_voronoi(const gs_measure_set *set);

/// Writes the rho histogram accumulated over every voronoi evaluation to `out`: CSV with header
/// "rho,density" (bin centre, normalised density); see gs_histogram_write_csv.
gs_status gs_measure_set_write_histogram(const gs_measure_set *set, FILE *out);

/// Writes what the set has accumulated (when each measure is next due, the rho histogram, the
/// mask and time of mask_persistence's last evaluation) for a checkpoint, so that a set restored
/// by gs_measure_set_load continues as if never stopped.
gs_status gs_measure_set_save(const gs_measure_set *set, FILE *out);

/// Restores state written by gs_measure_set_save into a set created from the same definition;
/// a state of other measures or bins is refused with a message naming the difference.
gs_status gs_measure_set_load(gs_measure_set *set, FILE *in);

void gs_measure_set_free(gs_measure_set *set);

#endif
