#include <errno.h>
#include <limits.h>
#include <png.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "granseg/atomic_file.h"
#include "granseg/fs_util.h"
#include "granseg/png_writer.h"

/* libpng reports errors by longjmp; the message is kept for gs_error. */
typedef struct png_failure {
    jmp_buf jump;
    char message[256];
    FILE *file;
} png_failure;

/* libpng's own writer reports a failed fwrite as "Write Error"; this one says why. */
static void on_png_write(png_structp png, png_bytep data, size_t size)
{
    png_failure *f = png_get_error_ptr(png);
    if (fwrite(data, 1, size, f->file) != size)
        png_error(png, strerror(errno));
}

static void on_png_flush(png_structp png)
{
    png_failure *f = png_get_error_ptr(png);
    if (fflush(f->file) != 0)
        png_error(png, strerror(errno));
}

static void on_png_error(png_structp png, png_const_charp msg)
{
    png_failure *f = png_get_error_ptr(png);
    snprintf(f->message, sizeof f->message, "%s", msg);
    longjmp(f->jump, 1);
}

static void on_png_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

/* The regular libpng API rather than the simplified one: it takes gs_image's BGRA rows as they
 * are (png_set_bgr, png_set_filler strips the alpha byte), where the simplified API needs a
 * BGR copy of the frame, and it lets "fast" choose zlib level 1 (the simplified API's fast
 * flag means level 3). On a 1920x960 frame of 11,200 disks no filter at level 1 takes 43 ms
 * and 956 kB, level 3 52 ms and 883 kB; SUB or UP filters, with or without Z_RLE, are both
 * slower and larger, as the antialiased rims defeat them. So does the adaptive choice of
 * filters: on the demo's six-panel figure (2960x1104) adaptive filters at level 6 give
 * 3.25 MB, no filter 2.13 MB at level 1, 2.05 MB at level 6 and 1.97 MB at level 9, and an
 * MSW plot 33.7, 37.9, 31.3 and 29.5 kB; so "small" is no filter at level 9. Every setting is
 * fixed, so equal input gives equal bytes. */
static int write_rows(FILE *f, const gs_image *img, int compression, png_failure *fail)
{
    png_structp png =
        png_create_write_struct(PNG_LIBPNG_VER_STRING, fail, on_png_error, on_png_warning);
    if (!png) {
        snprintf(fail->message, sizeof fail->message, "out of memory");
        return 0;
    }
    png_infop info = png_create_info_struct(png);
    /* volatile: read after a longjmp back into this frame */
    png_bytep *volatile rows = NULL;
    if (!info || setjmp(fail->jump)) {
        if (!info)
            snprintf(fail->message, sizeof fail->message, "out of memory");
        free(rows);
        png_destroy_write_struct(&png, &info);
        return 0;
    }
    fail->file = f;
    png_set_write_fn(png, fail, on_png_write, on_png_flush);
    png_set_IHDR(png, info, (png_uint_32)img->width, (png_uint_32)img->height, 8,
                 PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    if (compression == GS_PNG_SMALL) {
        png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
        png_set_compression_level(png, 9);
    } else {
        png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
        png_set_compression_level(png, 1);
    }
    png_write_info(png, info);
    png_set_bgr(png);
    png_set_filler(png, 0, PNG_FILLER_AFTER);
    rows = malloc((size_t)img->height * sizeof *rows);
    if (!rows)
        png_error(png, "out of memory");
    for (int y = 0; y < img->height; y++)
        rows[y] = img->pixels + (size_t)y * (size_t)img->width * 4;
    png_write_image(png, rows);
    png_write_end(png, NULL);
    free(rows);
    png_destroy_write_struct(&png, &info);
    return 1;
}

gs_status gs_png_write(const char *path, const gs_image *img, int compression)
{
    /* renamed over `path` when whole; named as gs_atomic_open names its temporaries, which a
       later run's gs_fs_remove_stale and the run store recognise, but not fsynced: frames
       come at video rates */
    char tmp[PATH_MAX];
    gs_status named = gs_atomic_temp_name(path, tmp, sizeof tmp);
    if (named)
        return named;
    FILE *f = fopen(tmp, "wb");
    if (!f)
        return gs_error(GS_ERR_IO, "cannot create %s: %s", tmp, strerror(errno));
    /* A frame is ~4 MB of output; a large stdio buffer saves write calls. */
    setvbuf(f, NULL, _IOFBF, 1 << 20);
    png_failure fail;
    memset(&fail, 0, sizeof fail);
    int ok = write_rows(f, img, compression, &fail);
    if (ok && fflush(f) != 0) {
        ok = 0;
        snprintf(fail.message, sizeof fail.message, "%s", strerror(errno));
    }
    if (fclose(f) != 0 && ok) {
        ok = 0;
        snprintf(fail.message, sizeof fail.message, "%s", strerror(errno));
    }
    if (!ok) {
        unlink(tmp);
        return gs_error(GS_ERR_IO, "cannot write %s: %s", path, fail.message);
    }
    if (rename(tmp, path) != 0) {
        gs_status s = gs_error(GS_ERR_IO, "cannot rename %s to %s: %s", tmp, path, strerror(errno));
        unlink(tmp);
        return s;
    }
    return GS_OK;
}

gs_status gs_png_read(const char *path, gs_image *img)
{
    /* a regular file only: libpng would wait on a FIFO for ever */
    FILE *f;
    gs_status s = gs_fs_open_input(path, "image", 0, &f, NULL);
    if (s)
        return s;
    png_image pi;
    memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    int begun = png_image_begin_read_from_stdio(&pi, f);
    if (!begun) {
        fclose(f);
        return gs_error(GS_ERR_IO, "reading %s: %s", path, pi.message);
    }
    pi.format = PNG_FORMAT_BGRA;
    size_t need = PNG_IMAGE_SIZE(pi);
    if (need > img->capacity) {
        uint8_t *p = realloc(img->pixels, need);
        if (!p) {
            png_image_free(&pi);
            fclose(f);
            return gs_error(GS_ERR_NOMEM, "image for %s", path);
        }
        img->pixels = p;
        img->capacity = need;
    }
    img->width = (int)pi.width;
    img->height = (int)pi.height;
    int done = png_image_finish_read(&pi, NULL, img->pixels, 0, NULL);
    fclose(f);
    if (!done)
        return gs_error(GS_ERR_PARSE, "decoding %s: %s", path, pi.message);
    return GS_OK;
}
