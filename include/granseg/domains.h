/// The c domains of the MSW mask: the connected regions of the very thresholded field the mean
/// stripe width measures, counted with 8-connectivity, with their mean area, the largest one's
/// share and their elongation along y against x; and the persistence of the mask from one sample
/// to the next (src/analysis/README.md, Domains, Domain shape, Mask persistence).
#ifndef GRANSEG_DOMAINS_H
#define GRANSEG_DOMAINS_H

#include <stddef.h>
#include <stdint.h>

#include "granseg/fields.h"
#include "granseg/status.h"

typedef struct gs_domains {
    size_t count;            ///< connected regions of mask pixels (8-connected)
    double area_total;       ///< their area together [m^2]
    double area_mean;        ///< area_total / count [m^2]; NaN when count = 0
    double area_largest;     ///< the largest one's area [m^2]; 0 when count = 0
    double largest_fraction; ///< area_largest / area_total; NaN when count = 0
    /// exp(sum_d A_d ln sqrt(I_yy,d / I_xx,d) / sum_d A_d): the area-weighted geometric mean
    /// over the domains d of the rms extent along y over that along x, with I_xx,d and I_yy,d
    /// the second central moments of domain d's pixel squares; 1 for isotropic domains, > 1 for
    /// domains elongated along y; NaN when count = 0
    double anisotropy;
    /// sqrt(sum_d I_yy,d / sum_d I_xx,d), the moments about each domain's own centroid; NaN
    /// when count = 0
    double anisotropy_sum;
} gs_domains;

/// Reusable buffers: after the first call at a given grid size, gs_domains_compute allocates
/// nothing.
typedef struct gs_domains_workspace gs_domains_workspace;

gs_status gs_domains_workspace_create(gs_domains_workspace **out);
void gs_domains_workspace_free(gs_domains_workspace *ws);

/// Labels the mask of `field` (a gs_msw_compute field, mask != NULL): two mask pixels are in one
/// domain when a chain of mask pixels joins them, each next to the previous by a side or a
/// corner. The grid does not wrap: a domain against a wall is one domain. Rejects a field
/// without a mask or with pixel sizes that are not positive.
gs_status gs_domains_compute(gs_domains_workspace *ws, const gs_scalar_field *field,
                             gs_domains *out);

/// The share of the `n` pixels of mask `current` that are also set in mask `previous` (two masks
/// of one grid, 0 or 1 each): |previous AND current| / |current| into *out; NaN when `current`
/// is empty. Rejects NULL masks.
gs_status gs_mask_persistence(const uint8_t *previous, const uint8_t *current, size_t n,
                              double *out);

#endif
