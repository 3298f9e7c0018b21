/* The preset reader as a user's files reach it: a preset that may name a base, and --set
   overrides. The input is split at the first two NUL bytes into the preset's text, its base's
   text (the preset reaches it as `base = base.ini`) and the overrides, one a line. A preset
   that loads must survive its own params.ini: writing the resolved definition, loading that
   and writing it again gives the same text (a resume compares exactly these bytes). */
#include <stddef.h>
#include <stdint.h>

#include "fuzz_common.h"
#include "granseg/scene.h"

enum { MAX_SETS = 8 };

static char *definition(const gs_scene *scene, size_t *len)
{
    char *text = NULL;
    FILE *m = open_memstream(&text, len);
    if (!m || gs_scene_write_definition(scene, m) != GS_OK)
        abort();
    fclose(m);
    return text;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_setup();
    const uint8_t *end = data + size;
    const uint8_t *z1 = memchr(data, 0, size);
    const uint8_t *base = z1 ? z1 + 1 : end;
    const uint8_t *z2 = z1 ? memchr(base, 0, (size_t)(end - base)) : NULL;
    const uint8_t *sets = z2 ? z2 + 1 : end;
    char preset_path[512], base_path[512], params_path[512];
    fuzz_path(preset_path, sizeof preset_path, "preset.ini");
    fuzz_path(base_path, sizeof base_path, "base.ini");
    fuzz_path(params_path, sizeof params_path, "params.ini");
    fuzz_write(preset_path, data, (size_t)((z1 ? z1 : end) - data));
    fuzz_write(base_path, base, (size_t)((z2 ? z2 : end) - base));

    char *set_text = strndup((const char *)sets, (size_t)(end - sets));
    char *overrides[MAX_SETS];
    size_t n_sets = 0;
    for (char *save = NULL, *line = strtok_r(set_text, "\n", &save); line && n_sets < MAX_SETS;
         line = strtok_r(NULL, "\n", &save))
        overrides[n_sets++] = line;

    static gs_scene scene, again;
    if (gs_scene_load(preset_path, overrides, n_sets, &scene) == GS_OK) {
        size_t len1, len2;
        char *text1 = definition(&scene, &len1);
        if (gs_scene_write_params(&scene, params_path) != GS_OK)
            abort();
        if (gs_scene_load(params_path, NULL, 0, &again) != GS_OK) {
            fprintf(stderr, "params.ini does not load again: %s\n", gs_last_error());
            abort();
        }
        char *text2 = definition(&again, &len2);
        char diff[1024];
        if (gs_scene_definition_diff(text1, len1, "first", text2, len2, "reloaded", diff,
                                     sizeof diff) != 0) {
            fprintf(stderr, "params.ini does not reload to itself: %s\n", diff);
            abort();
        }
        free(text1);
        free(text2);
    }
    free(set_text);
    return 0;
}
