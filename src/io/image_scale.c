/* Resampling an image to another size: swscale's area filter (each output pixel the mean of
   the source pixels it covers), which keeps the look of a disk picture when it shrinks to a
   thumbnail, where nearest or bilinear sampling would alias the rims into noise. */
#include <libswscale/swscale.h>

#include "granseg/image_scale.h"

gs_status gs_image_scale(const gs_image *src, int width, int height, gs_image *dst)
{
    if (src == dst)
        return gs_error(GS_ERR_INVALID, "image scale: source and destination are one image");
    if (src->width <= 0 || src->height <= 0 || !src->pixels)
        return gs_error(GS_ERR_INVALID, "image scale: empty source image");
    gs_status s = gs_image_resize(dst, width, height);
    if (s)
        return s;
    struct SwsContext *sws = sws_getContext(src->width, src->height, AV_PIX_FMT_RGBA, width, height,
                                            AV_PIX_FMT_RGBA, SWS_AREA, NULL, NULL, NULL);
    if (!sws)
        return gs_error(GS_ERR_NOMEM, "image scale: no swscale context for %dx%d -> %dx%d",
                        src->width, src->height, width, height);
    const uint8_t *in[4] = {src->pixels, NULL, NULL, NULL};
    uint8_t *out[4] = {dst->pixels, NULL, NULL, NULL};
    int in_stride[4] = {4 * src->width, 0, 0, 0}, out_stride[4] = {4 * width, 0, 0, 0};
    int rows = sws_scale(sws, in, in_stride, 0, src->height, out, out_stride);
    sws_freeContext(sws);
    if (rows != height)
        return gs_error(GS_ERR_IO, "image scale: swscale wrote %d of %d rows", rows, height);
    return GS_OK;
}
