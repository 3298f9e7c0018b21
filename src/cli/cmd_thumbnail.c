/* granseg thumbnail: a smaller copy of a PNG (a figure or frame) for galleries and READMEs,
   area-averaged so that disk pictures keep their look. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"
#include "granseg/image_scale.h"
#include "granseg/png_writer.h"

static const gs_cli_option thumbnail_options[] = {
    {"--width", NULL, "W",
     "the thumbnail's width in pixels, 1 to 16384 (default 800); the height keeps the\n"
     "aspect ratio, and an image no wider than W keeps its size"},
};

const gs_cli_command gs_cli_thumbnail_command = {
    .name = "thumbnail",
    .synopsis = "IN.png OUT.png [--width W] [--quiet]\n"
                "IN.png --out OUT.png [--width W] [--quiet]",
    .description =
        "Writes a smaller copy of a PNG (a figure or a frame) for galleries, each pixel\n"
        "the area average of the pixels it covers, so that disk pictures keep their "
        "look.",
    GS_CLI_OPTIONS(thumbnail_options),
    .set_help = NULL,
    .no_set = "refused: thumbnail reads no preset",
    .out_help = "the thumbnail's file, instead of the second argument",
    .out_value = "OUT.png",
    .quiet_help = "no note on stderr when the image keeps its size; errors are still printed",
    .min_positional = 1,
    .max_positional = 2,
    .exit_codes = GS_CLI_EXIT_OK
    "1    IN.png cannot be read or OUT.png cannot be written\n" GS_CLI_EXIT_BAD_LINE,
};

int gs_cli_thumbnail(int argc, char **argv)
{
    gs_cli_args args;
    int code = gs_cli_parse(&gs_cli_thumbnail_command, argc, argv, &args);
    long width = 800;
    for (size_t i = 0; !code && i < args.n_matches; i++)
        if (!gs_cli_parse_long("thumbnail", "--width", args.matches[i].value, 1, 16384, &width))
            code = GS_EXIT_USAGE;
    const char *in = args.n_positional > 0 ? args.positional[0] : NULL;
    const char *out = args.n_positional > 1 ? args.positional[1] : NULL;
    int quiet = args.quiet;
    if (!code && out && args.out) {
        fprintf(stderr, "granseg thumbnail: give OUT.png or --out OUT.png, not both\n");
        code = GS_EXIT_USAGE;
    } else if (!code && !out && !args.out) {
        fprintf(stderr, "granseg thumbnail: missing OUT.png\n");
        gs_cli_print_usage(&gs_cli_thumbnail_command, stderr);
        code = GS_EXIT_USAGE;
    }
    if (!out)
        out = args.out;
    gs_cli_args_free(&args);
    if (code)
        return code < 0 ? GS_EXIT_OK : code;
    gs_image src = {0}, dst = {0};
    gs_status s = gs_png_read(in, &src);
    const gs_image *written = &src;
    if (!s && src.width > width) {
        /* rounded to the nearest row, at least one */
        long height = (src.height * width + src.width / 2) / src.width;
        s = gs_image_scale(&src, (int)width, height > 0 ? (int)height : 1, &dst);
        written = &dst;
    } else if (!s && !quiet)
        fprintf(
            stderr,
            "granseg thumbnail: %s is %d px wide, not wider than %ld: written at its own size\n",
            in, src.width, width);
    if (!s)
        s = gs_png_write(out, written, GS_PNG_SMALL);
    if (s)
        fprintf(stderr, "granseg thumbnail: %s\n", gs_last_error());
    gs_image_free(&src);
    gs_image_free(&dst);
    return s ? GS_EXIT_FAILED : GS_EXIT_OK;
}
