/* Per-particle Verlet lists over reference positions, kept in a cell grid (see engine.h). */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "granseg/array.h"
#include "sim/engine.h"

gs_status gs_neighbors_init(gs_neighbors *nb, const gs_sim *sim)
{
    size_t n = sim->n ? sim->n : 1;
    nb->skin = sim->def.skin * sim->radius_min;
    nb->half_skin = 0.5 * nb->skin;
    double reach = 2 * sim->radius_max + nb->skin;
    /* clamped before the conversion: a radius read from a damaged file may make the ratio huge */
    nb->ncx = (int)fmin(1e6, fmax(1.0, floor(sim->def.lx / reach)));
    nb->ncy = (int)fmin(1e6, fmax(1.0, floor(sim->def.ly / reach)));
    /* Guard against absurd grids for tiny particles in a huge box: memory, not correctness. */
    while ((double)nb->ncx * nb->ncy > 4.0 * (double)n + 64) {
        nb->ncx = nb->ncx > 1 ? nb->ncx / 2 : 1;
        nb->ncy = nb->ncy > 1 ? nb->ncy / 2 : 1;
    }
    nb->cell_w = sim->def.lx / nb->ncx;
    nb->cell_h = sim->def.ly / nb->ncy;
    nb->cap = 16;
    size_t cells = (size_t)nb->ncx * (size_t)nb->ncy;
    nb->cell_cap = 8;
    nb->cell_count = calloc(cells, sizeof(uint32_t));
    nb->cell_members = malloc(sizeof(gs_cell_member) * cells * nb->cell_cap);
    nb->slot = malloc(sizeof(uint32_t) * n);
    nb->cell = malloc(sizeof(int32_t) * n);
    nb->count = calloc(n, sizeof(uint32_t));
    nb->list = malloc(sizeof(uint32_t) * n * nb->cap);
    nb->ref = malloc(sizeof *nb->ref * n);
    nb->mark = calloc(n, 1);
    if (!nb->cell_count || !nb->cell_members || !nb->slot || !nb->cell || !nb->count || !nb->list ||
        !nb->ref || !nb->mark)
        return gs_error(GS_ERR_NOMEM, "cannot allocate neighbour lists for %zu particles", n);
    return GS_OK;
}

void gs_neighbors_free(gs_neighbors *nb)
{
    free(nb->cell_count);
    free(nb->cell_members);
    free(nb->slot);
    free(nb->cell);
    free(nb->count);
    free(nb->list);
    free(nb->ref);
    free(nb->mark);
    memset(nb, 0, sizeof *nb);
}

static inline int cell_index(const gs_neighbors *nb, double x, double y)
{
    int cx = (int)(x / nb->cell_w), cy = (int)(y / nb->cell_h);
    cx = cx < 0 ? 0 : (cx >= nb->ncx ? nb->ncx - 1 : cx);
    cy = cy < 0 ? 0 : (cy >= nb->ncy ? nb->ncy - 1 : cy);
    return cx + nb->ncx * cy;
}

/* Doubles every cell's capacity, keeping its members. */
static gs_status grow_cells(gs_neighbors *nb)
{
    size_t cells = (size_t)nb->ncx * (size_t)nb->ncy;
    uint32_t cap = nb->cell_cap * 2;
    gs_cell_member *m = malloc(sizeof *m * cells * cap);
    if (!m)
        return gs_error(GS_ERR_NOMEM, "cannot grow the neighbour cells");
    for (size_t c = 0; c < cells; c++)
        memcpy(m + c * cap, nb->cell_members + c * nb->cell_cap, sizeof *m * nb->cell_count[c]);
    free(nb->cell_members);
    nb->cell_members = m;
    nb->cell_cap = cap;
    return GS_OK;
}

/* A cell keeps its members' references next to their indices, so that scanning the nine
   cells around a particle reads a few contiguous lines instead of chasing a linked list
   through the particle arrays, where a re-list would spend most of its time waiting for those
   loads. */
static gs_status cell_insert(gs_neighbors *nb, uint32_t i, int c)
{
    if (nb->cell_count[c] == nb->cell_cap) {
        gs_status s = grow_cells(nb);
        if (s)
            return s;
    }
    uint32_t k = nb->cell_count[c]++;
    nb->cell_members[(size_t)c * nb->cell_cap + k] =
        (gs_cell_member){nb->ref[i].x, nb->ref[i].y, nb->ref[i].radius, i};
    nb->cell[i] = c;
    nb->slot[i] = k;
    return GS_OK;
}

static void cell_remove(gs_neighbors *nb, uint32_t i)
{
    int c = nb->cell[i];
    gs_cell_member *row = nb->cell_members + (size_t)c * nb->cell_cap;
    uint32_t last = --nb->cell_count[c], k = nb->slot[i];
    if (k != last) {
        row[k] = row[last];
        nb->slot[row[k].index] = k;
    }
}

/* Puts i, whose reference has changed, into cell c: in its own place when it stays in its cell,
   as most re-lists do. */
static gs_status cell_move(gs_neighbors *nb, uint32_t i, int c)
{
    if (c != nb->cell[i]) {
        cell_remove(nb, i);
        return cell_insert(nb, i, c);
    }
    nb->cell_members[(size_t)c * nb->cell_cap + nb->slot[i]] =
        (gs_cell_member){nb->ref[i].x, nb->ref[i].y, nb->ref[i].radius, i};
    return GS_OK;
}

/* Doubles the row capacity, keeping every row. */
static gs_status grow_rows(gs_neighbors *nb, size_t n)
{
    uint32_t cap = nb->cap * 2;
    uint32_t *list = malloc(sizeof(uint32_t) * n * cap);
    if (!list)
        return gs_error(GS_ERR_NOMEM, "cannot grow the neighbour lists");
    for (size_t i = 0; i < n; i++)
        memcpy(list + i * cap, nb->list + i * nb->cap, sizeof(uint32_t) * nb->count[i]);
    free(nb->list);
    nb->list = list;
    nb->cap = cap;
    return GS_OK;
}

/* Rows are kept in no particular order: an entry joins at the end and leaves by taking the
   last entry's place, so editing a partner's row costs its one line and no search for a place
   or shift of its tail. The sweep picks the partners above i out of the row without a branch
   (predict.c), and a row's order, which breaks exact ties between predictions, depends only on
   the run's history, so runs repeat. */
static gs_status add_entry(gs_neighbors *nb, size_t n, uint32_t i, uint32_t j)
{
    if (nb->count[i] == nb->cap) {
        gs_status s = grow_rows(nb, n);
        if (s)
            return s;
    }
    nb->list[(size_t)i * nb->cap + nb->count[i]++] = j;
    return GS_OK;
}

/* j is in i's row (the lists are symmetric). */
static void remove_entry(gs_neighbors *nb, uint32_t i, uint32_t j)
{
    uint32_t *row = nb->list + (size_t)i * nb->cap;
    uint32_t last = --nb->count[i], k = 0;
    while (k < last && row[k] != j)
        k++;
    row[k] = row[last];
}

/* Lists i and every lower-numbered reference near its own in each other's rows: the build,
   which visits every particle, so each pair once. */
static gs_status scan_around(gs_neighbors *nb, const gs_sim *sim, uint32_t i)
{
    int c = nb->cell[i], cx = c % nb->ncx, cy = c / nb->ncx;
    double xi = nb->ref[i].x, yi = nb->ref[i].y, ri = nb->ref[i].radius;
    for (int gy = cy - 1; gy <= cy + 1; gy++) {
        if (gy < 0 || gy >= nb->ncy)
            continue;
        for (int gx = cx - 1; gx <= cx + 1; gx++) {
            if (gx < 0 || gx >= nb->ncx)
                continue;
            size_t g = (size_t)(gx + nb->ncx * gy);
            const gs_cell_member *row = nb->cell_members + g * nb->cell_cap;
            for (uint32_t k = 0; k < nb->cell_count[g]; k++) {
                uint32_t j = row[k].index;
                if (j >= i)
                    continue;
                double dx = xi - row[k].x, dy = yi - row[k].y;
                double reach = ri + row[k].radius + nb->skin;
                if (dx * dx + dy * dy >= reach * reach)
                    continue;
                gs_status s = add_entry(nb, sim->n, i, j);
                if (!s)
                    s = add_entry(nb, sim->n, j, i);
                if (s)
                    return s;
            }
        }
    }
    return GS_OK;
}

/* Every particle's reference set to (xs, ys) and all lists made afresh. */
gs_status gs_neighbors_build_at(gs_neighbors *nb, const gs_sim *sim, const double *xs,
                                const double *ys)
{
    size_t n = sim->n;
    memset(nb->cell_count, 0, sizeof(uint32_t) * (size_t)nb->ncx * (size_t)nb->ncy);
    for (size_t i = 0; i < n; i++)
        nb->ref[i] = (gs_list_ref){xs[i], ys[i], sim->p[i].radius};
    memset(nb->count, 0, sizeof(uint32_t) * (n ? n : 1));
    for (size_t i = 0; i < n; i++) {
        gs_status s = cell_insert(nb, (uint32_t)i, cell_index(nb, xs[i], ys[i]));
        if (s)
            return s;
    }
    for (uint32_t i = 0; i < n; i++) {
        gs_status s = scan_around(nb, sim, i);
        if (s)
            return s;
    }
    return GS_OK;
}

/* The nine cells around i's own: the clamped ranges of their columns and rows. */
static void cells_around(const gs_neighbors *nb, uint32_t i, int *x0, int *x1, int *y0, int *y1)
{
    int c = nb->cell[i], cx = c % nb->ncx, cy = c / nb->ncx;
    *x0 = cx > 0 ? cx - 1 : 0;
    *x1 = cx + 1 < nb->ncx ? cx + 1 : cx;
    *y0 = cy > 0 ? cy - 1 : 0;
    *y1 = cy + 1 < nb->ncy ? cy + 1 : cy;
}

/* Members of the nine cells around i's, i included: the room gather_around needs. While nine
   full cells fit in `bound`, that bound is the answer, and a re-list reads each cell's count
   once, in the gather itself. */
static size_t candidates_around(const gs_neighbors *nb, uint32_t i, size_t bound)
{
    if (9 * (size_t)nb->cell_cap <= bound)
        return 9 * (size_t)nb->cell_cap;
    int x0, x1, y0, y1;
    cells_around(nb, i, &x0, &x1, &y0, &y1);
    size_t candidates = 0;
    for (int gy = y0; gy <= y1; gy++)
        for (int gx = x0; gx <= x1; gx++)
            candidates += nb->cell_count[gx + nb->ncx * gy];
    return candidates;
}

/* The references near i's own, written to out (room for candidates_around) in the cells'
   order; returns their number. Whether a candidate is in reach is a coin toss, so every
   candidate is stored and the count advanced by the test. */
static uint32_t gather_around(const gs_neighbors *nb, uint32_t i, uint32_t *out)
{
    int x0, x1, y0, y1;
    cells_around(nb, i, &x0, &x1, &y0, &y1);
    double xi = nb->ref[i].x, yi = nb->ref[i].y, reach_i = nb->ref[i].radius + nb->skin;
    uint32_t m = 0;
    for (int gy = y0; gy <= y1; gy++)
        for (int gx = x0; gx <= x1; gx++) {
            size_t g = (size_t)(gx + nb->ncx * gy);
            const gs_cell_member *row = nb->cell_members + g * nb->cell_cap;
            for (uint32_t k = 0; k < nb->cell_count[g]; k++) {
                double dx = xi - row[k].x, dy = yi - row[k].y;
                double reach = reach_i + row[k].radius;
                out[m] = row[k].index;
                m += (dx * dx + dy * dy < reach * reach) & (row[k].index != i);
            }
        }
    return m;
}

/* Tells the partners i lost (in `old`, not in `now`) and those it gained of the change. The
   old partners are marked first, so that each new one is found kept or gained by one look at
   its mark, and the marks are all cleared again on the way out. */
static gs_status update_partners(gs_neighbors *nb, size_t n, uint32_t i, const uint32_t *old,
                                 uint32_t old_count, const uint32_t *now, uint32_t count)
{
    for (uint32_t a = 0; a < old_count; a++)
        nb->mark[old[a]] = 1;
    gs_status s = GS_OK;
    for (uint32_t b = 0; b < count; b++) {
        uint32_t j = now[b];
        if (nb->mark[j])
            nb->mark[j] = 0;
        else if (!s)
            s = add_entry(nb, n, j, i);
    }
    for (uint32_t a = 0; a < old_count; a++) {
        uint32_t j = old[a];
        if (nb->mark[j]) {
            nb->mark[j] = 0;
            if (!s)
                remove_entry(nb, j, i);
        }
    }
    return s;
}

/* Re-lists i alone at (x, y). A move of half a skin keeps most neighbours, so only the rows of
   those lost and those gained are touched: each other row is a cache line of its own, and
   rewriting them all would be most of a re-list's cost. */
gs_status gs_neighbors_relist(gs_neighbors *nb, const gs_sim *sim, uint32_t i, double x, double y)
{
    /* on the stack in all but crowds far beyond what a skin holds */
    enum { ON_STACK = 512 };
    uint32_t old_count = nb->count[i];
    uint32_t old[ON_STACK], near[ON_STACK];
    uint32_t *kept = old_count <= ON_STACK ? old : malloc(sizeof(uint32_t) * old_count);
    uint32_t *found = NULL;
    gs_status s = kept ? GS_OK : gs_error(GS_ERR_NOMEM, "cannot re-list particle %u", i);
    if (!s) {
        memcpy(kept, nb->list + (size_t)i * nb->cap, sizeof(uint32_t) * old_count);
        nb->ref[i] = (gs_list_ref){x, y, sim->p[i].radius};
        s = cell_move(nb, i, cell_index(nb, x, y));
    }
    if (!s) {
        size_t room = candidates_around(nb, i, ON_STACK);
        found = room <= ON_STACK ? near : malloc(sizeof(uint32_t) * room);
        if (!found)
            s = gs_error(GS_ERR_NOMEM, "cannot re-list particle %u", i);
    }
    if (!s) {
        uint32_t count = gather_around(nb, i, found);
        while (!s && count > nb->cap)
            s = grow_rows(nb, sim->n);
        if (!s) {
            memcpy(nb->list + (size_t)i * nb->cap, found, sizeof(uint32_t) * count);
            nb->count[i] = count;
            s = update_partners(nb, sim->n, i, kept, old_count, found, count);
        }
    }
    if (found != near)
        free(found);
    if (kept && kept != old)
        free(kept);
    return s;
}

static int put(FILE *f, const void *p, size_t size)
{
    return size == 0 || fwrite(p, size, 1, f) == 1;
}

static int get(FILE *f, void *p, size_t size)
{
    return size == 0 || fread(p, size, 1, f) == 1;
}

static int put_zeros(FILE *f, size_t size)
{
    static const unsigned char zeros[4096];
    for (size_t left = size; left > 0;) {
        size_t piece = left < sizeof zeros ? left : sizeof zeros;
        if (fwrite(zeros, piece, 1, f) != 1)
            return 0;
        left -= piece;
    }
    return 1;
}

/* The file's layout of a cell member is the struct's: three doubles, the index, 4 bytes of
   padding. */
_Static_assert(sizeof(gs_cell_member) == 32 && offsetof(gs_cell_member, index) == 24,
               "gs_cell_member is 32 bytes");

/* Each row's entries, then zeros to the row's capacity: what is left beyond a row's count
   (entries of earlier lists, never initialised memory) would make equal states differ in
   bytes. */
static int put_rows(FILE *out, const gs_neighbors *nb, size_t n)
{
    int ok = 1;
    for (size_t i = 0; ok && i < n; i++)
        ok = put(out, nb->list + i * nb->cap, sizeof(uint32_t) * nb->count[i]) &&
             put_zeros(out, sizeof(uint32_t) * (nb->cap - nb->count[i]));
    return ok;
}

/* Each cell's members field by field with zero padding, then zeros to the cell's capacity. */
static int put_cells(FILE *out, const gs_neighbors *nb, size_t cells)
{
    int ok = 1;
    for (size_t c = 0; ok && c < cells; c++) {
        const gs_cell_member *row = nb->cell_members + c * nb->cell_cap;
        for (uint32_t k = 0; ok && k < nb->cell_count[c]; k++) {
            unsigned char b[sizeof(gs_cell_member)] = {0};
            memcpy(b + offsetof(gs_cell_member, x), &row[k].x, sizeof row[k].x);
            memcpy(b + offsetof(gs_cell_member, y), &row[k].y, sizeof row[k].y);
            memcpy(b + offsetof(gs_cell_member, radius), &row[k].radius, sizeof row[k].radius);
            memcpy(b + offsetof(gs_cell_member, index), &row[k].index, sizeof row[k].index);
            ok = put(out, b, sizeof b);
        }
        ok = ok && put_zeros(out, sizeof(gs_cell_member) * (nb->cell_cap - nb->cell_count[c]));
    }
    return ok;
}

/* The lists are saved whole, order included: predictions break exact ties by list order, so
   a rebuilt list could send a resumed run down another path. */
int gs_neighbors_save(const gs_neighbors *nb, size_t n, FILE *out)
{
    size_t cells = (size_t)nb->ncx * (size_t)nb->ncy;
    return put(out, &nb->cap, sizeof nb->cap) && put(out, nb->count, sizeof(uint32_t) * n) &&
           put_rows(out, nb, n) && put(out, nb->ref, sizeof *nb->ref * n) &&
           put(out, &nb->cell_cap, sizeof nb->cell_cap) &&
           put(out, nb->cell_count, sizeof(uint32_t) * cells) && put_cells(out, nb, cells) &&
           put(out, nb->slot, sizeof(uint32_t) * n) && put(out, nb->cell, sizeof(int32_t) * n);
}

/* Bytes left in a seekable stream: a size read from a damaged file is checked against it before
   anything that large is allocated. */
static uint64_t remaining(FILE *f)
{
    off_t at = ftello(f);
    if (at < 0 || fseeko(f, 0, SEEK_END) != 0)
        return UINT64_MAX;
    off_t end = ftello(f);
    if (fseeko(f, at, SEEK_SET) != 0 || end < at)
        return 0;
    return (uint64_t)(end - at);
}

int gs_neighbors_load(gs_neighbors *nb, size_t n, FILE *in)
{
    size_t cells = (size_t)nb->ncx * (size_t)nb->ncy;
    uint32_t cap, cell_cap;
    if (!get(in, &cap, sizeof cap) || cap == 0 || cap > (1u << 20) ||
        (uint64_t)sizeof(uint32_t) * n * cap > remaining(in))
        return 0;
    if (cap != nb->cap) {
        if (!gs_array_resize(&nb->list, (size_t)n * cap, sizeof *nb->list))
            return 0;
        nb->cap = cap;
    }
    int ok = get(in, nb->count, sizeof(uint32_t) * n) &&
             get(in, nb->list, sizeof(uint32_t) * n * nb->cap) &&
             get(in, nb->ref, sizeof *nb->ref * n) && get(in, &cell_cap, sizeof cell_cap) &&
             cell_cap > 0 && cell_cap <= (1u << 24) &&
             (uint64_t)sizeof *nb->cell_members * cells * cell_cap <= remaining(in);
    if (ok && cell_cap != nb->cell_cap) {
        ok = gs_array_resize(&nb->cell_members, cells * cell_cap, sizeof *nb->cell_members);
        if (ok)
            nb->cell_cap = cell_cap;
    }
    ok = ok && get(in, nb->cell_count, sizeof(uint32_t) * cells) &&
         get(in, nb->cell_members, sizeof *nb->cell_members * cells * nb->cell_cap) &&
         get(in, nb->slot, sizeof(uint32_t) * n) && get(in, nb->cell, sizeof(int32_t) * n);
    for (size_t c = 0; ok && c < cells; c++)
        ok = nb->cell_count[c] <= nb->cell_cap;
    for (size_t i = 0; ok && i < n; i++) {
        ok = nb->count[i] <= nb->cap && nb->cell[i] >= 0 && (size_t)nb->cell[i] < cells &&
             nb->slot[i] < nb->cell_count[nb->cell[i]] &&
             nb->cell_members[(size_t)nb->cell[i] * nb->cell_cap + nb->slot[i]].index == i;
        for (uint32_t k = 0; ok && k < nb->count[i]; k++)
            ok = nb->list[i * nb->cap + k] < n;
    }
    return ok;
}
