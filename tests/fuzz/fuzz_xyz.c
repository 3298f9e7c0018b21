/* The extended-XYZ reader (render, analyze, init.method = file): every frame of the input is
   read with per-species radii and masses given, then again with none (the file must carry
   them). A frame that loads holds only finite numbers and known species. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "fuzz_common.h"
#include "granseg/trajectory.h"

static void read_all(const char *path, const double *radius, const double *mass)
{
    gs_traj_reader *r;
    if (gs_traj_reader_open(path, &r) != GS_OK)
        abort();
    gs_frame frame = {0};
    for (int k = 0; k < 64; k++) {
        int got = 0;
        if (gs_traj_reader_next(r, &frame, radius, mass, &got) != GS_OK || !got)
            break;
        for (size_t i = 0; i < frame.snap.n; i++)
            if (frame.snap.species[i] >= GS_SPECIES_COUNT || !isfinite(frame.snap.x[i]) ||
                !isfinite(frame.snap.y[i]) || !isfinite(frame.snap.radius[i]) ||
                !isfinite(frame.snap.mass[i]))
                abort();
    }
    gs_frame_free(&frame);
    gs_traj_reader_close(r);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_setup();
    char path[512];
    fuzz_path(path, sizeof path, "traj.xyz");
    fuzz_write(path, data, size);
    const double radius[2] = {5e-4, 3e-4}, mass[2] = {1e-6, 4e-7};
    read_all(path, radius, mass);
    read_all(path, NULL, NULL);
    return 0;
}
