/// Mean stripe width (MSW) of the c's: exact-coverage raster, Gaussian blur, threshold, and the
/// widths in x of the c domains along every pixel row. The blurred field and its mask are kept
/// for the renderer's domain-threshold overlay, so the overlay shows exactly what was measured.
#ifndef GRANSEG_MSW_H
#define GRANSEG_MSW_H

#include <stddef.h>

#include "granseg/fields.h"
#include "granseg/params.h"
#include "granseg/snapshot.h"
#include "granseg/status.h"

typedef struct gs_msw_def {
    double pixel;     ///< pixel side [m]; the grid is round(L/pixel) pixels, resized to fit L
    double blur;      ///< standard deviation of the Gaussian blur [m]; 0 = no blur
    double threshold; ///< blurred coverage above which a pixel is in a c domain, in (0,1)
} gs_msw_def;

/// pixel = R_c = 7.5e-4 m, blur = R_c = 7.5e-4 m, threshold = 0.45 (half the hexagonal
/// packing fraction pi/(2 sqrt 3)); see src/analysis/README.md for why.
gs_msw_def gs_msw_def_default(void);

/// Preset keys of section "msw": pixel, blur, threshold.
extern const gs_param gs_msw_params[];
extern const size_t gs_msw_param_count;

/// Checks a def (finite, pixel > 0, blur >= 0, 0 < threshold < 1).
gs_status gs_msw_def_check(const gs_msw_def *def);

/// Reusable buffers: after the first call at a given grid size, gs_msw_compute allocates nothing.
typedef struct gs_msw_workspace gs_msw_workspace;

gs_status gs_msw_workspace_create(gs_msw_workspace **out);
void gs_msw_workspace_free(gs_msw_workspace *ws);

/// Domain statistics of the last computation.
typedef struct gs_msw_result {
    double msw;       ///< total domain width / number of domains [m]; 0 when there is no domain
    size_t domains;   ///< number of runs of mask pixels over all rows
    double width_sum; ///< total width of those runs [m]
} gs_msw_result;

/// Rasterises the c's of `snap` (exact disk/pixel overlap area), blurs, thresholds and measures
/// the domains. A box without c's is valid and gives msw = 0. Rejects NaN or out-of-box-by-more-
/// than-a-radius positions, radius <= 0 and bad box sizes.
gs_status gs_msw_compute(gs_msw_workspace *ws, const gs_msw_def *def, const gs_snapshot *snap,
                         gs_msw_result *out);

/// The field and mask of the last successful gs_msw_compute (NULL before one). Valid until the
/// next compute or free.
const gs_scalar_field *gs_msw_field(const gs_msw_workspace *ws);

#endif
