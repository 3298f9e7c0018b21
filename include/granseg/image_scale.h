/// Resampling a gs_image to another size with libswscale.
#ifndef GRANSEG_IMAGE_SCALE_H
#define GRANSEG_IMAGE_SCALE_H

#include "granseg/image.h"

/// Resamples `src` to width x height into `dst` (resized; not `src` itself), each output pixel
/// the mean of the source area it covers (swscale's area filter).
gs_status gs_image_scale(const gs_image *src, int width, int height, gs_image *dst);

#endif
