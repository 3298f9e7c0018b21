/* The checkpoint loader as `run --resume` uses it, for the scene of tests/fuzz/checkpoint.ini
   (measures included, so that their state is read too). Each input is tried as it is, and
   again with its CRC-32 trailer made right, so that mutations reach the sections behind the
   checksum. */
#include <stddef.h>
#include <stdint.h>
#include <zlib.h>

#include "fuzz_common.h"
#include "granseg/scene.h"

static gs_scene scene;

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_setup();
    const char *preset = getenv("GRANSEG_FUZZ_PRESET");
    if (gs_scene_load(preset ? preset : "tests/fuzz/checkpoint.ini", NULL, 0, &scene) != GS_OK) {
        fprintf(stderr, "fuzz_checkpoint: %s (run from the repository root)\n", gs_last_error());
        abort();
    }
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    gs_scene_checkpoint_check(&scene, data, size);
    if (size < 20)
        return 0;
    uint8_t *copy = malloc(size);
    memcpy(copy, data, size);
    uLong crc = crc32(crc32(0, Z_NULL, 0), copy, (uInt)(size - 4));
    for (int k = 0; k < 4; k++)
        copy[size - 4 + k] = (uint8_t)(crc >> (8 * k));
    gs_scene_checkpoint_check(&scene, copy, size);
    free(copy);
    return 0;
}
