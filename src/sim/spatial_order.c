/* Keeps particles that are near in the tray near in memory. The paper's start leaves each
   replica's particles together, but as the species separate into stripes a particle's
   neighbours come from all over the arrays, and a long run slowed by a fifth as its working
   set stopped fitting the cache. Every so often the particles are renumbered in the order of
   the neighbour grid's cells (column by column, the tray's short side fastest), and `id`
   remembers each slot's original number, which is all the outside world ever sees
   (snapshots, trajectories). The order depends only on the state, so runs still repeat. */
#include <stdlib.h>
#include <string.h>

#include "sim/engine.h"

/* Moves count elements of `size` bytes so that slot k receives old slot src[k]. */
static void permute(void *data, size_t size, size_t count, const uint32_t *src, void *scratch)
{
    char *d = data, *t = scratch;
    for (size_t k = 0; k < count; k++)
        memcpy(t + k * size, d + (size_t)src[k] * size, size);
    memcpy(d, t, size * count);
}

gs_status gs_spatial_order(gs_sim *sim, double at)
{
    size_t n = sim->n;
    gs_neighbors *nb = &sim->nb;
    size_t cells = (size_t)nb->ncx * (size_t)nb->ncy;
    size_t row_bytes = sizeof(uint32_t) * nb->cap;
    size_t scratch_bytes = n * (row_bytes > sizeof(gs_particle) ? row_bytes : sizeof(gs_particle));
    uint32_t *src = malloc(sizeof *src * (n ? n : 1));
    uint32_t *inv = malloc(sizeof *inv * (n ? n : 1));
    uint32_t *start = calloc(cells + 1, sizeof *start);
    uint32_t *key = malloc(sizeof *key * (n ? n : 1));
    void *scratch = malloc(scratch_bytes ? scratch_bytes : 1);
    gs_status s = GS_OK;
    if (!src || !inv || !start || !key || !scratch) {
        s = gs_error(GS_ERR_NOMEM, "cannot reorder %zu particles", n);
        goto done;
    }
    /* counting sort by cell, stable: within a cell the present order stays */
    for (size_t i = 0; i < n; i++) {
        double x = sim->p[i].x + sim->p[i].vx * (at - sim->p[i].t);
        double y = sim->p[i].y + sim->p[i].vy * (at - sim->p[i].t);
        int cx = (int)(x / nb->cell_w), cy = (int)(y / nb->cell_h);
        cx = cx < 0 ? 0 : (cx >= nb->ncx ? nb->ncx - 1 : cx);
        cy = cy < 0 ? 0 : (cy >= nb->ncy ? nb->ncy - 1 : cy);
        key[i] = (uint32_t)(cy + nb->ncy * cx);
        start[key[i] + 1]++;
    }
    for (size_t c = 0; c < cells; c++)
        start[c + 1] += start[c];
    for (size_t i = 0; i < n; i++) {
        uint32_t k = start[key[i]]++;
        src[k] = (uint32_t)i;
        inv[i] = k;
    }
    permute(sim->p, sizeof *sim->p, n, src, scratch);
    double *doubles[] = {sim->t_update, sim->t_collide, sim->drive_last, sim->drive_path,
                         sim->mass};
    for (size_t a = 0; a < sizeof doubles / sizeof doubles[0]; a++)
        permute(doubles[a], sizeof(double), n, src, scratch);
    permute(sim->species, 1, n, src, scratch);
    permute(sim->counter, sizeof *sim->counter, n, src, scratch);
    permute(sim->id, sizeof *sim->id, n, src, scratch);
    permute(sim->events, sizeof *sim->events, n, src, scratch);
    for (size_t k = 0; k < n; k++)
        if (sim->events[k].kind == GS_EVENT_PAIR)
            sim->events[k].partner = inv[sim->events[k].partner];
    /* the lists: rows move with their particles and name their neighbours' new slots */
    permute(nb->count, sizeof *nb->count, n, src, scratch);
    permute(nb->list, row_bytes, n, src, scratch);
    for (size_t k = 0; k < n; k++)
        for (uint32_t e = 0; e < nb->count[k]; e++)
            nb->list[k * nb->cap + e] = inv[nb->list[k * nb->cap + e]];
    permute(nb->ref, sizeof *nb->ref, n, src, scratch);
    permute(nb->cell, sizeof *nb->cell, n, src, scratch);
    permute(nb->slot, sizeof *nb->slot, n, src, scratch);
    for (size_t c = 0; c < cells; c++)
        for (uint32_t m = 0; m < nb->cell_count[c]; m++)
            nb->cell_members[c * nb->cell_cap + m].index =
                inv[nb->cell_members[c * nb->cell_cap + m].index];
done:
    free(src);
    free(inv);
    free(start);
    free(key);
    free(scratch);
    return s;
}
