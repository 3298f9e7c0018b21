/// An 8-bit BGRA image in memory: what the renderer produces and every image sink consumes.
#ifndef GRANSEG_IMAGE_H
#define GRANSEG_IMAGE_H

#include <stddef.h>
#include <stdint.h>

#include "granseg/status.h"

/// Row 0 is the top row; 4 bytes per pixel (B, G, R, A: OpenGL's and libavcodec's BGRA); rows
/// packed (stride = 4 * width).
typedef struct gs_image {
    int width, height;
    uint8_t *pixels;
    size_t capacity; ///< bytes allocated
} gs_image;

/// Sets the size, growing the storage if needed (contents undefined afterwards).
gs_status gs_image_resize(gs_image *img, int width, int height);

/// Deep copy into `dst` (resized).
gs_status gs_image_copy(gs_image *dst, const gs_image *src);

/// Releases the pixels and zeroes the image.
void gs_image_free(gs_image *img);

#endif
