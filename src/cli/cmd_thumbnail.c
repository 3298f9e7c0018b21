/* granseg thumbnail: a smaller copy of a PNG (a figure or frame) for galleries and READMEs,
   area-averaged so that disk pictures keep their look. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"
#include "granseg/image.h"
#include "granseg/png_writer.h"
#include "granseg/render.h"

static void thumbnail_usage(FILE *out)
{
    fprintf(out, "usage: granseg thumbnail IN.png OUT.png [--width W]\n"
                 "  W: the thumbnail's width in pixels (default 800); the height keeps the\n"
                 "  aspect ratio. An image no wider than W is written unchanged.\n");
}

static int parse_width(const char *text, long *w)
{
    char *end;
    *w = strtol(text, &end, 10);
    return *end == '\0' && end != text && *w >= 1 && *w <= 16384;
}

int gs_cli_thumbnail(int argc, char **argv)
{
    const char *in = NULL, *out = NULL;
    long width = 800;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            thumbnail_usage(stdout);
            return 0;
        } else if (strcmp(argv[i], "--width") == 0 && i + 1 < argc) {
            if (!parse_width(argv[++i], &width)) {
                fprintf(stderr, "granseg thumbnail: --width %s: not a width from 1 to 16384\n",
                        argv[i]);
                return 2;
            }
        } else if (argv[i][0] != '-' && !in)
            in = argv[i];
        else if (argv[i][0] != '-' && !out)
            out = argv[i];
        else {
            fprintf(stderr, "granseg thumbnail: unexpected argument '%s'\n", argv[i]);
            thumbnail_usage(stderr);
            return 2;
        }
    }
    if (!in || !out) {
        thumbnail_usage(stderr);
        return 2;
    }
    gs_image src = {0}, dst = {0};
    gs_status s = gs_png_read(in, &src);
    const gs_image *written = &src;
    if (!s && src.width > width) {
        /* rounded to the nearest row, at least one */
        long height = (src.height * width + src.width / 2) / src.width;
        s = gs_image_scale(&src, (int)width, height > 0 ? (int)height : 1, &dst);
        written = &dst;
    } else if (!s)
        fprintf(stderr,
                "granseg thumbnail: %s is %d px wide, not wider than %ld: copied as it is\n", in,
                src.width, width);
    if (!s)
        s = gs_png_write(out, written, GS_PNG_SMALL);
    if (s)
        fprintf(stderr, "granseg thumbnail: %s\n", gs_last_error());
    gs_image_free(&src);
    gs_image_free(&dst);
    return s ? 1 : 0;
}
