/* Collision prediction for straight-line flights, within the current epoch only: every
   particle is re-predicted at the next sweep, so nothing later is worth finding.
   Following Bannerman, Strobl, Formella and Poeschel (2014), pairs that overlap by round-off
   collide at once if approaching and are ignored if receding; that keeps the simulation from
   losing collisions or locking up when contacts are resolved to the last bit. */
#include <math.h>
#include <stdlib.h>

#include "sim/engine.h"

/* Time until two disks at relative position (dx, dy) [m], relative velocity (dvx, dvy) and
   contact distance sigma touch, or INFINITY; also INFINITY when the contact cannot come
   before `limit` (a delay), found without the square root: the smaller root
   c / (-b + sqrt(disc)) is at least c / (-2 b), so pairs whose gap closes too slowly to beat
   the particle's best event so far cost a few multiplications. */
static inline double contact_delay(double dx, double dy, double dvx, double dvy, double sigma,
                                   double limit)
{
    double b = dx * dvx + dy * dvy;
    double c = dx * dx + dy * dy - sigma * sigma;
    /* Receding pairs (b >= 0, even if overlapping by round-off) and those too slow for `limit`
       fail one test: approaching or not is a coin toss per neighbour, which as a branch of
       its own mispredicted half the time, while almost every neighbour fails the pair. An
       approaching pair that touches (c <= 0) always passes, since limit > 0. */
    if (!((b < 0) & (c < -2 * b * limit)))
        return INFINITY;
    if (c <= 0)
        return 0; /* approaching while touching: collide now */
    double v2 = dvx * dvx + dvy * dvy;
    double disc = b * b - v2 * c;
    if (disc <= 0)
        return INFINITY;
    /* c / (-b + sqrt(disc)) is the smaller root without cancellation */
    return c / (-b + sqrt(disc));
}

/* Time from `now` until i and j touch (see contact_delay). */
static inline double pair_delay(const gs_sim *sim, uint32_t i, uint32_t j, double now, double limit)
{
    const gs_particle *a = &sim->p[i], *b = &sim->p[j];
    double dx = (a->x + a->vx * (now - a->t)) - (b->x + b->vx * (now - b->t));
    double dy = (a->y + a->vy * (now - a->t)) - (b->y + b->vy * (now - b->t));
    return contact_delay(dx, dy, a->vx - b->vx, a->vy - b->vy, a->radius + b->radius, limit);
}

/* pair_delay for two particles whose positions are both given at the current time, as at a
   sweep: the same arithmetic without bringing them forward, so the same result bit for bit
   (x + v * 0 is x). */
static inline double synced_pair_delay(const gs_particle *a, const gs_particle *b, double limit)
{
    return contact_delay(a->x - b->x, a->y - b->y, a->vx - b->vx, a->vy - b->vy,
                         a->radius + b->radius, limit);
}

double gs_predict_pair(const gs_sim *sim, uint32_t i, uint32_t j, double now)
{
    return now + pair_delay(sim, i, j, now, INFINITY);
}

/* Time to reach the wall ahead, or INFINITY when it cannot be reached within `horizon`. */
static inline double wall_delay(double pos, double v, double lo, double hi, double horizon,
                                int *which)
{
    double gap = v < 0 ? pos - lo : hi - pos;
    double speed = fabs(v);
    *which = v > 0;
    if (gap <= 0)
        return v != 0 ? 0 : INFINITY;
    if (gap >= speed * horizon)
        return INFINITY;
    return gap / speed;
}

/* The earliest wall event of i from `now`, written into ev if earlier than ev->time. */
static void predict_walls(const gs_sim *sim, uint32_t i, double now, gs_event *ev)
{
    double r = sim->p[i].radius;
    double x = sim->p[i].x + sim->p[i].vx * (now - sim->p[i].t);
    double y = sim->p[i].y + sim->p[i].vy * (now - sim->p[i].t);
    int which = 0;
    double horizon = ev->time - now;
    /* most particles are farther from every wall than they can fly before their best event:
       one test without the branches on the direction of flight */
    double room_x = gs_min(x - r, sim->def.lx - r - x), room_y = gs_min(y - r, sim->def.ly - r - y);
    if (room_x > fabs(sim->p[i].vx) * horizon && room_y > fabs(sim->p[i].vy) * horizon)
        return;
    double dt = wall_delay(x, sim->p[i].vx, r, sim->def.lx - r, horizon, &which);
    if (now + dt < ev->time) {
        ev->time = now + dt;
        ev->kind = which ? GS_EVENT_WALL_X1 : GS_EVENT_WALL_X0;
    }
    horizon = ev->time - now;
    dt = wall_delay(y, sim->p[i].vy, r, sim->def.ly - r, horizon, &which);
    if (now + dt < ev->time) {
        ev->time = now + dt;
        ev->kind = which ? GS_EVENT_WALL_Y1 : GS_EVENT_WALL_Y0;
    }
}

/* When i will have moved (almost) half a skin from its list reference at its present
   velocity: it must re-list then, before it could meet a particle not on its list. */
static void predict_relist(const gs_sim *sim, uint32_t i, double now, gs_event *ev)
{
    const gs_particle *p = &sim->p[i];
    double dx = p->x + p->vx * (now - p->t) - p->bx;
    double dy = p->y + p->vy * (now - p->t) - p->by;
    double d2 = dx * dx + dy * dy;
    double reach = 0.99 * sim->nb.half_skin, limit = ev->time - now;
    /* |v| <= |vx| + |vy|: when even that speed cannot carry the particle out of reach before
       the best event so far, no re-list is due, and no square root is needed */
    double travel = (fabs(p->vx) + fabs(p->vy)) * limit;
    if (travel < reach && d2 <= (reach - travel) * (reach - travel))
        return;
    double v2 = p->vx * p->vx + p->vy * p->vy;
    double room = reach - sqrt(d2);
    double speed = sqrt(v2);
    double t = room <= 0 ? now : (speed > 0 ? now + room / speed : INFINITY);
    if (t < ev->time) {
        ev->time = t;
        ev->kind = GS_EVENT_RELIST;
    }
}

/* Asks for the lines of i's neighbours and of their events at once: in a large system they come
   from beyond the core's own cache, and fetched one by one as a prediction reaches them each would
   stall it in turn. */
void gs_predict_prefetch(const gs_sim *sim, uint32_t i)
{
    uint32_t count;
    const uint32_t *nbr = gs_neighbors_of(&sim->nb, i, &count);
    for (uint32_t k = 0; k < count; k++) {
        __builtin_prefetch(&sim->p[nbr[k]]);
        __builtin_prefetch(&sim->events[nbr[k]]);
    }
}

/* The earliest event of i from `now` within the epoch that comes before its partner's own
   event (after Smallenburg): a contact with j later than j's event would be made stale by it,
   and j, predicted again at its event, finds the contact itself if it still comes. The re-list
   and wall times come first: they bound the pair search, which then rejects most neighbours
   early. */
static gs_event earliest_event(const gs_sim *sim, uint32_t i, double now)
{
    gs_event best = {.time = sim->epoch_length, .kind = GS_EVENT_NONE};
    uint32_t count;
    const uint32_t *nbr = gs_neighbors_of(&sim->nb, i, &count);
    gs_predict_prefetch(sim, i);
    predict_relist(sim, i, now, &best);
    predict_walls(sim, i, now, &best);
    if (best.kind != GS_EVENT_NONE)
        gs_calendar_prefetch(&sim->cal, best.time);
    for (uint32_t k = 0; k < count; k++) {
        uint32_t j = nbr[k];
        /* j's event bounds the search as well: a neighbour busy sooner costs no square root,
           and i's event is not one that goes stale unprocessed */
        double until = gs_min(best.time, sim->events[j].time);
        double t = now + pair_delay(sim, i, j, now, until - now);
        if (t < until) {
            best.time = t;
            best.kind = GS_EVENT_PAIR;
            best.partner = j;
            /* the partner's event is read next, to hand it the pair: asked for while the search
               goes on, it has mostly arrived at the end */
            __builtin_prefetch(&sim->events[j]);
            gs_calendar_prefetch(&sim->cal, t);
        }
    }
    if (best.kind == GS_EVENT_PAIR)
        best.partner_counter = sim->counter[best.partner];
    return best;
}

/* Re-predicts particle i from `now` and, where i's new event with j comes before j's own,
   hands it to j as well (each particle keeps only its earliest event). */
void gs_predict_particle(gs_sim *sim, uint32_t i, double now)
{
    gs_event best = earliest_event(sim, i, now);
    if (best.kind == GS_EVENT_PAIR) {
        uint32_t j = best.partner;
        gs_event *ej = &sim->events[j];
        if (best.time < ej->time || ej->kind == GS_EVENT_NONE) {
            ej->time = best.time;
            ej->kind = GS_EVENT_PAIR;
            ej->partner = i;
            ej->partner_counter = sim->counter[i];
            gs_calendar_set(&sim->cal, sim->events, j);
        }
    }
    sim->events[i] = best;
    gs_calendar_set(&sim->cal, sim->events, i);
}

static void offer(gs_offers *o, double time, uint32_t i, uint32_t j)
{
    if (o->count == o->cap) {
        size_t cap = o->cap ? 2 * o->cap : 256;
        gs_pair_offer *items = realloc(o->items, sizeof *items * cap);
        if (!items) {
            o->failed = 1;
            return;
        }
        o->items = items;
        o->cap = cap;
    }
    o->items[o->count++] = (gs_pair_offer){time, i, j};
}

/* The sweep's prediction of particles lo..hi-1 (all at `now`, so their positions need no
   bringing forward), each pair timed once: own
   re-list and wall events go straight into the particles' slots, while the few pairs that
   touch within the epoch are collected as offers, to be handed to both particles by
   gs_predict_merge once every block is done (a pair may span two blocks on two cores). */
void gs_predict_block(gs_sim *sim, gs_offers *offers, uint32_t lo, uint32_t hi, double now)
{
    double horizon = sim->epoch_length;
    offers->count = 0;
    offers->failed = 0;
    for (uint32_t i = lo; i < hi; i++) {
        gs_event own = {.time = horizon, .kind = GS_EVENT_NONE};
        predict_relist(sim, i, now, &own);
        predict_walls(sim, i, now, &own);
        sim->events[i] = own;
        uint32_t count;
        const uint32_t *nbr = gs_neighbors_of(&sim->nb, i, &count);
        const gs_particle *pi = &sim->p[i];
        /* the partners above i, picked out of the row without a branch (whether a partner
           lies above i is a coin toss, which as a branch mispredicted every other entry) */
        enum { PIECE = 64 };
        uint32_t above[PIECE];
        for (uint32_t start = 0; start < count; start += PIECE) {
            uint32_t end = count - start > PIECE ? start + PIECE : count, m = 0;
            for (uint32_t k = start; k < end; k++) {
                above[m] = nbr[k];
                m += nbr[k] > i;
            }
            for (uint32_t k = 0; k < m; k++) {
                uint32_t j = above[k];
                double t = now + synced_pair_delay(pi, &sim->p[j], horizon - now);
                if (t < horizon)
                    offer(offers, t, i, j);
            }
        }
    }
}

static void take_if_earlier(gs_sim *sim, uint32_t a, uint32_t partner, double t)
{
    gs_event *e = &sim->events[a];
    if (t < e->time) {
        e->time = t;
        e->kind = GS_EVENT_PAIR;
        e->partner = partner;
        e->partner_counter = sim->counter[partner];
    }
}

/* Hands the blocks' offers to both particles of each pair, block by block in order, so that
   the outcome is the same whichever core found them. */
gs_status gs_predict_merge(gs_sim *sim, gs_offers *offers, int blocks)
{
    for (int b = 0; b < blocks; b++) {
        if (offers[b].failed)
            return gs_error(GS_ERR_NOMEM, "cannot store the sweep's pair events");
        for (size_t k = 0; k < offers[b].count; k++) {
            const gs_pair_offer *o = &offers[b].items[k];
            take_if_earlier(sim, o->i, o->j, o->time);
            take_if_earlier(sim, o->j, o->i, o->time);
        }
    }
    return GS_OK;
}

/* Predicts every particle from `now` (all at that time) and refills the calendar: the
   sweep's prediction as one block. */
gs_status gs_predict_all(gs_sim *sim, double now)
{
    gs_predict_block(sim, &sim->offers[0], 0, (uint32_t)sim->n, now);
    gs_status s = gs_predict_merge(sim, &sim->offers[0], 1);
    if (!s)
        gs_calendar_rebuild(&sim->cal, sim->events, sim->n, sim->epoch_length);
    return s;
}
