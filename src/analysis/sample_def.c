#include <stddef.h>

#include "granseg/measures.h"

static const char *const measure_names[] = {
    "msw",     "available_area", "voronoi",      "temperature",      "walls",
    "domains", "end_walls",      "domain_shape", "mask_persistence", NULL};

gs_sample_def gs_sample_def_default(void)
{
    return (gs_sample_def){
        .measures = GS_MEASURE_MSW | GS_MEASURE_AVAILABLE_AREA,
        .msw_interval = 0.0209,
        .area_interval = 0.838,
        .voronoi_interval = 0.838,
        .temperature_interval = 0.0,
        .voronoi_bins = 100,
    };
}

const gs_param gs_sample_params[] = {
    {"sample", "measures", GS_PARAM_NAME_LIST, offsetof(gs_sample_def, measures), 1, 0,
     measure_names, "measures recorded in series.csv"},
    {"sample", "msw_interval", GS_PARAM_DOUBLE, offsetof(gs_sample_def, msw_interval), 0, 1e9, NULL,
     "time between stripe-width and domain samples [s]; 0 = every sample"},
    {"sample", "area_interval", GS_PARAM_DOUBLE, offsetof(gs_sample_def, area_interval), 0, 1e9,
     NULL, "time between available-area samples [s]; 0 = every sample"},
    {"sample", "voronoi_interval", GS_PARAM_DOUBLE, offsetof(gs_sample_def, voronoi_interval), 0,
     1e9, NULL, "time between Voronoi-density samples [s]; 0 = every sample"},
    {"sample", "temperature_interval", GS_PARAM_DOUBLE,
     offsetof(gs_sample_def, temperature_interval), 0, 1e9, NULL,
     "time between granular-temperature samples [s]; 0 = every sample"},
    {"sample", "voronoi_bins", GS_PARAM_INT, offsetof(gs_sample_def, voronoi_bins), 1, 100000, NULL,
     "bins of the rho histogram over [0, 1]"},
};
const size_t gs_sample_param_count = sizeof gs_sample_params / sizeof gs_sample_params[0];
