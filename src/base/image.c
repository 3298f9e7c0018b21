#include <stdlib.h>
#include <string.h>

#include "granseg/image.h"

gs_status gs_image_resize(gs_image *img, int width, int height)
{
    if (width <= 0 || height <= 0)
        return gs_error(GS_ERR_INVALID, "image size %dx%d", width, height);
    size_t need = (size_t)width * (size_t)height * 4;
    if (need > img->capacity) {
        uint8_t *p = realloc(img->pixels, need);
        if (!p)
            return gs_error(GS_ERR_NOMEM, "image %dx%d", width, height);
        img->pixels = p;
        img->capacity = need;
    }
    img->width = width;
    img->height = height;
    return GS_OK;
}

gs_status gs_image_copy(gs_image *dst, const gs_image *src)
{
    gs_status s = gs_image_resize(dst, src->width, src->height);
    if (!s)
        memcpy(dst->pixels, src->pixels, (size_t)src->width * (size_t)src->height * 4);
    return s;
}

void gs_image_free(gs_image *img)
{
    free(img->pixels);
    memset(img, 0, sizeof *img);
}
