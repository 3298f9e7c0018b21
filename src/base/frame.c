#include <stdlib.h>
#include <string.h>

#include "granseg/array.h"
#include "granseg/snapshot.h"

static gs_status grow(void *array, size_t size, size_t n)
{
    if (!gs_array_resize(array, n, size))
        return gs_error(GS_ERR_NOMEM, "cannot allocate a frame of %zu particles", n);
    return GS_OK;
}

gs_status gs_frame_resize(gs_frame *f, size_t n)
{
    if (n > f->capacity) {
        void *doubles[] = {&f->x, &f->y, &f->vx, &f->vy, &f->radius, &f->mass};
        for (size_t k = 0; k < sizeof doubles / sizeof doubles[0]; k++) {
            gs_status s = grow(doubles[k], sizeof(double), n);
            if (s)
                return s;
        }
        gs_status s = grow(&f->species, 1, n);
        if (s)
            return s;
        f->capacity = n;
    }
    f->snap.n = n;
    f->snap.x = f->x;
    f->snap.y = f->y;
    f->snap.vx = f->vx;
    f->snap.vy = f->vy;
    f->snap.radius = f->radius;
    f->snap.mass = f->mass;
    f->snap.species = f->species;
    return GS_OK;
}

void gs_frame_free(gs_frame *f)
{
    free(f->x);
    free(f->y);
    free(f->vx);
    free(f->vy);
    free(f->radius);
    free(f->mass);
    free(f->species);
    memset(f, 0, sizeof *f);
}

size_t gs_snapshot_count(const gs_snapshot *snap, gs_species species)
{
    size_t count = 0;
    for (size_t i = 0; i < snap->n; i++)
        count += snap->species[i] == species;
    return count;
}
