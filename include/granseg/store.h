/// The run store: every simulation that `granseg batch` or `granseg paper` runs lives in
/// ROOT/<key>/ (ROOT is output/runs by default), where <key> is the hash of its resolved
/// simulation definition: [system], [c], [p], [restitution], [tray], [method] without
/// `threads`, [init] and the seed; not the measures, sampling, images or duration.
/// ROOT/<key>/params.ini records that definition. Each scene that took its products from the
/// simulation (an observer: its measures, sampling, images and duration) has ROOT/<key>/o-<okey>/,
/// with what `granseg run` of that scene writes into its --out, and `.done` once it is complete.
///
/// A request finds its observer done (reused as it is), or interrupted (resumed from its
/// checkpoint), or serves itself from a stored observer that differs only in its duration: a
/// longer one gives the series rows up to the request's duration, a shorter one is continued
/// from its final state (final.bin) to the longer duration. What a store cannot serve is run:
/// every observer still missing shares one pass of the simulation.
///
/// The store verifies what it serves: an observer's `.done` is the manifest of its files (each
/// one's size and SHA-256 digest, granseg/manifest.h), written as the observer completes, and
/// every stored file is checked against it before it is served, continued or copied out. An
/// observer whose files differ (cut, edited, removed) or whose `.done` is not a whole manifest
/// is not done: a run of its simulation (gs_store_serve, gs_store_run) removes its `.done` and
/// the files that differ and runs it again; drawing from it (gs_store_copy_out) is refused,
/// naming the file. A `.done` without a manifest (an older granseg's) is trusted as it is and
/// its manifest recorded on first use.
#ifndef GRANSEG_STORE_H
#define GRANSEG_STORE_H

#include <stddef.h>

#include "granseg/scene.h"

/// Hexadecimal digits of the SHA-256 digest that name a store directory (64 bits of it:
/// collisions are caught by comparing the recorded definition key for key).
#define GS_STORE_KEY_HEX 16

/// The simulation definition of a resolved scene as INI text (malloc'ed into *text): every
/// key of the simulation's sections at full precision, `threads` left out (results do not
/// depend on it), and `[run] seed`. Two scenes share a simulation when these texts are equal.
gs_status gs_store_definition(const gs_scene *scene, char **text);

/// The observer text of a resolved scene (malloc'ed): every resolved key as params.ini has it,
/// without its comment line and `threads`, plus the preset name where a product shows it (the
/// plots' title). Two scenes write the same bytes when these texts are equal.
gs_status gs_store_observer_text(const gs_scene *scene, char **text);

/// The SHA-256 digest of `text` in lower-case hexadecimal (65 bytes with the terminator).
void gs_store_digest(const char *text, char hex[65]);

/// ROOT/<key> of a definition text, and ROOT/<key>/o-<okey> of an observer text, into `dir`
/// (`size` bytes); GS_ERR_INVALID, naming the path, when it does not fit.
gs_status gs_store_run_dir(const char *root, const char *definition, char *dir, size_t size);
gs_status gs_store_observer_dir(const char *root, const char *definition, const char *observer,
                                char *dir, size_t size);

/// Creates ROOT/<key>/ with its params.ini, or checks the one there: a recorded definition
/// that differs from `definition` in any key (an edited params.ini, or a hash collision) is
/// refused with GS_ERR_INVALID naming the file, the section and key and both values.
gs_status gs_store_claim(const char *root, const char *definition);

/// What gs_store_serve found for one observer.
typedef enum gs_store_state {
    GS_STORE_DONE = 0, ///< complete in the store (found, or served from a longer one)
    GS_STORE_RESUME,   ///< has a checkpoint: continues from it (interrupted, or extended)
    GS_STORE_FRESH,    ///< must be run from t = 0
} gs_store_state;

/// Looks up one observer (a scene of the claimed definition): done, interrupted, or servable
/// from a stored observer that differs only in duration (see the file comment), which it then
/// prepares (a truncated copy, done; or a copy with final.bin as its checkpoint, to resume).
/// A done observer whose files differ from its manifest is made not done, to run again, as is a
/// sibling it would serve from. An observer directory whose params.ini does not match the scene
/// (and is the one its manifest records) is refused (GS_ERR_INVALID).
gs_status gs_store_serve(const char *root, const gs_scene *scene, gs_store_state *state);

/// Runs every observer of one simulation that is not done: those with a checkpoint at the
/// same time resume together, the others share one fresh pass from t = 0. `scenes` must share
/// their definition (GS_ERR_INVALID otherwise); duplicates (equal observer texts) are run once.
/// Interrupted (GS_ERR_INTERRUPTED): every unfinished observer has saved its checkpoint.
/// `cores`: the threads of a definition with `method.threads = 0` (gs_run_options.cores).
gs_status gs_store_run(const char *root, const gs_scene *const *scenes, size_t n, int quiet,
                       long cores);

/// Whether every observer of `scenes` is done in the store, its files matching its manifest.
int gs_store_complete(const char *root, const gs_scene *const *scenes, size_t n);

/// Whether the store has marked the observer of `scene` done (its `.done`), its files not
/// checked: gs_store_copy_out checks them.
int gs_store_finished(const char *root, const gs_scene *scene);

/// The simulated time that the checkpoint of the observer of `scene` in the store holds (its
/// `marks` section: no simulation is rebuilt to read it), within [0, duration]; 0 when it has
/// none, or one that does not read (the run that resumes it reports why).
double gs_store_checkpoint_time(const char *root, const gs_scene *scene);

/// Whether a process holds the observer of `scene`'s directory (its lock, fs_util.h): a run
/// of it is going on, whose checkpoint is only its latest.
int gs_store_running(const char *root, const gs_scene *scene);

/// Copies an observer's products (every file its manifest records but the final state and
/// params.ini) into `dest` (created), each checked as it is copied, and writes `scene`'s own
/// params.ini there: `dest` then holds what `granseg run` of `scene` writes into its --out. A
/// stored file that differs from the manifest is refused (GS_ERR_INVALID naming it).
gs_status gs_store_copy_out(const char *root, const gs_scene *scene, const char *dest);

#endif
