/// The one thing the simulation core shows the rest of the program: a const view of every
/// particle at one instant. Analysis and rendering work on snapshots only.
#ifndef GRANSEG_SNAPSHOT_H
#define GRANSEG_SNAPSHOT_H

#include <stddef.h>
#include <stdint.h>

#include "granseg/status.h"

typedef enum gs_species {
    GS_SPECIES_C = 0, ///< phosphor-bronze spheres (the heavy, large species)
    GS_SPECIES_P = 1, ///< poppy seeds (the light, small species)
    GS_SPECIES_COUNT = 2,
} gs_species;

/// Positions are in metres in the tray frame, 0 <= x <= lx, 0 <= y <= ly. The arrays belong to
/// whoever made the snapshot and stay valid until that producer moves on (for a live
/// simulation: until the sample callback returns).
typedef struct gs_snapshot {
    double time;            ///< simulated time [s]
    double lx, ly;          ///< tray size [m]
    double tray_velocity;   ///< tray velocity u(t) at `time` [m/s]
    size_t n;               ///< number of particles
    const double *x, *y;    ///< centre positions [m]
    const double *vx, *vy;  ///< velocities [m/s]
    const double *radius;   ///< [m]
    const double *mass;     ///< [kg]
    const uint8_t *species; ///< gs_species per particle
    uint64_t collisions;    ///< cumulative particle-particle and wall collisions
} gs_snapshot;

/// Owned storage behind a snapshot, for code that builds one (trajectory readers, tests).
typedef struct gs_frame {
    gs_snapshot snap; ///< view over the arrays below
    double *x, *y, *vx, *vy, *radius, *mass;
    uint8_t *species;
    size_t capacity;
} gs_frame;

/// Makes room for `n` particles (contents of existing ones kept) and sets snap.n = n.
gs_status gs_frame_resize(gs_frame *frame, size_t n);

/// Releases the arrays and zeroes the frame.
void gs_frame_free(gs_frame *frame);

/// Counts particles of one species.
size_t gs_snapshot_count(const gs_snapshot *snap, gs_species species);

#endif
