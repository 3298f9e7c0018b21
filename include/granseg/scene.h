/// A scene: everything one preset resolves to (dynamics, run, measures, images), and the
/// runner that carries it out.
#ifndef GRANSEG_SCENE_H
#define GRANSEG_SCENE_H

#include "granseg/measures.h"
#include "granseg/msw.h"
#include "granseg/preset.h"
#include "granseg/render.h"
#include "granseg/sim.h"

/// [run]: how long, which seed, what is recorded how often.
typedef struct gs_run_def {
    double duration;            ///< simulated time [s]
    long seed;                  ///< random seed
    double sample_interval;     ///< series.csv rows [s]
    double trajectory_interval; ///< traj.xyz frames [s] (0: no trajectory unless products say)
    double checkpoint_interval; ///< simulated seconds between checkpoints (0: only on signals)
    double measure_start;       ///< [s] measures are evaluated from this time on (steady state)
} gs_run_def;

gs_run_def gs_run_def_default(void);
extern const gs_param gs_run_params[];
extern const size_t gs_run_param_count;

typedef struct gs_scene {
    char name[128]; ///< the preset's name (its file name without .ini)
    gs_sim_def sim;
    gs_run_def run;
    gs_sample_def sample;
    gs_msw_def msw;
    gs_render_def render;
    gs_video_def video;
    gs_output_def output;
} gs_scene;

/// The values a preset that sets nothing resolves from, before the system is resolved (n_p,
/// end-wall amplitude): the modules' defaults, with no [sample] measures and series.csv as the
/// only product.
void gs_scene_defaults(gs_scene *scene);

/// Fills `groups` (room for GS_SCENE_MAX_GROUPS) with every key table a preset reaches and the
/// fields of `scene` they fill, the free-form [sweep] last; returns their number.
#define GS_SCENE_MAX_GROUPS 8
size_t gs_scene_param_groups(gs_scene *scene, gs_param_group *groups);

/// A key documented outside the parameter tables (an option of `[sweep]`, which the study
/// layer reads): what the key reference shows of it.
typedef struct gs_key_doc {
    const char *key;
    const char *type;
    const char *default_value;
    const char *range;
    const char *doc;
} gs_key_doc;

/// Every key a preset accepts: one `section.key` a line, or (markdown != 0) a Markdown
/// reference of every section and key with its type, default, range or values, unit and
/// meaning. GS_ERR_IO if the stream reports an error.
gs_status gs_scene_write_keys(FILE *out, int markdown, const gs_key_doc *sweep_options,
                              size_t n_sweep_options);

/// Loads a preset (NULL: the built-in defaults, the paper's standard system) and its
/// overrides ("section.key=value") into a resolved scene. Errors name
/// the file, line and key.
gs_status gs_scene_load(const char *path, char *const *overrides, size_t n_overrides,
                        gs_scene *scene);

/// As gs_scene_load, but a system that does not resolve (a compacity that does not fit, say) is
/// not an error: the base of a sweep, whose members each replace the swept keys and are checked
/// one by one. Unknown keys and malformed values are errors as in gs_scene_load.
gs_status gs_scene_load_base(const char *path, char *const *overrides, size_t n_overrides,
                             gs_scene *scene);

/// Writes every resolved value as INI (params.ini), readable again by gs_scene_load; its first
/// line, a comment, names the preset.
gs_status gs_scene_write_params(const gs_scene *scene, const char *path);

/// The preset's name that params.ini's first line records, into `name` (a resumed run's plots
/// carry the preset's name, not "params"). Returns 0, `name` untouched, when the file has no such
/// line.
int gs_scene_params_name(const char *path, char *name, size_t size);

/// Writes the resolved definition (params.ini without its comment line); a checkpoint holds
/// these very bytes, so that a resume can tell whether params.ini still describes its run.
gs_status gs_scene_write_definition(const gs_scene *scene, FILE *out);

/// Compares two resolved definitions (gs_scene_write_definition's text) key by key and
/// describes each differing key in `out` as "[section] key = A (a_what) vs B (b_what)" or
/// "[section] key only in a_what", joined by "; ". Returns the number of differing keys.
size_t gs_scene_definition_diff(const char *a, size_t a_len, const char *a_what, const char *b,
                                size_t b_len, const char *b_what, char *out, size_t size);

/// As gs_scene_definition_diff for a stored definition (a checkpoint's) against the present
/// one, except that a key the stored text lacks is no difference where the present one holds
/// the key's default: a definition without a key describes a run that behaves as its default
/// does.
size_t gs_scene_stored_definition_diff(const char *stored, size_t stored_len,
                                       const char *stored_what, const char *now, size_t now_len,
                                       const char *now_what, char *out, size_t size);

/// Prints the resolved parameters and the derived numbers (`granseg info`).
void gs_scene_print_info(const gs_scene *scene, FILE *out);

/// Options of one run.
typedef struct gs_run_options {
    const char *out_dir; ///< where the products go
    int resume;          ///< continue from out_dir/checkpoint.bin
    int quiet;           ///< no progress line
    int force;           ///< a new run removes the products of an earlier run in out_dir first
    long cores; ///< threads that `method.threads = 0` runs (0: one per core this process may
                ///< run on); a process of a study's pool is given its share
} gs_run_options;

/// Runs a scene to its end (or to a signal, after which it saves a checkpoint and returns
/// GS_ERR_INTERRUPTED). The run holds out_dir's lock (gs_dir_lock_take) throughout; a new run
/// claims the directory (gs_scene_claim_directory: another run's products are refused unless
/// options->force). A start that fails, or is interrupted, before its first step removes what
/// it wrote, so that the corrected run finds the directory as it was.
gs_status gs_scene_run(const gs_scene *scene, const gs_run_options *options);

/// Whether `name`, an entry of a run directory, is one granseg writes there: params.ini,
/// series.csv (and analyze's series.csv.part), traj.xyz, checkpoint.bin, final.bin, .done,
/// voronoi_hist.csv, figure.png, the folders frames/ and figure_panels/, movie.EXT,
/// movie.EXT.part and movie_N.EXT (EXT mp4, webm or mkv), plot_COLUMN.png, .pdf and .csv, and
/// a temporary NAME.tmp.<pid> of any of these. The lock .granseg.lock is the directory's, not
/// a product.
int gs_scene_is_product(const char *name);

/// How a command takes a directory for its products.
typedef struct gs_claim {
    const char *dir;  ///< the directory (which exists, its lock held)
    int force;        ///< remove the products found there first
    const char *keep; ///< an input the command reads from `dir` (NULL: none): never removed
    int run;          ///< the refusal is `granseg run`'s, which names --resume where it applies
    int silent;       ///< no notice of the files that are not products
} gs_claim;

/// Claims `dir` for a new run's (or analyze's, or render's) products. The products of another
/// run there (gs_scene_is_product; in frames/ the images frame_NNNNNN.png, in figure_panels/
/// panel_NNN.png) are refused, GS_ERR_INVALID naming them and the ways on, unless `force`,
/// which removes exactly those. Anything else (a file of the user's, even in frames/) is left
/// alone and named in a notice on stderr.
gs_status gs_scene_claim_directory(const gs_claim *claim);

/// Runs one simulation for several scenes at once (observers): every scene must have the same
/// simulation definition and seed (the caller checks: the run store compares their
/// gs_store_definition texts); each has its own options (output directory, resume), measures,
/// sinks and duration, and writes the bytes it writes when run alone by gs_scene_run. The
/// simulation runs to the longest duration. Either every observer resumes from its checkpoint.bin
/// or none does. On a signal every unfinished observer saves its checkpoint (all at the same
/// simulated time). With `keep_final` each finished observer also keeps its state at its end in
/// final.bin, from which a longer run of the same observer continues, and is marked complete by a
/// `.done` file written after its last product: the manifest of its files (granseg/manifest.h).
gs_status gs_scene_run_shared(const gs_scene *const *scenes, const gs_run_options *opts, size_t n,
                              int keep_final);

/// The most bytes a checkpoint of `scene`'s run may hold, from its particle count and far above
/// what any checkpoint of it holds: a larger file is refused before it is read.
uint64_t gs_scene_checkpoint_max_bytes(const gs_scene *scene);

/// The simulated time of the state in a checkpoint file that gs_scene_run wrote for `scene`.
gs_status gs_scene_checkpoint_time(const gs_scene *scene, const char *path, double *time);
/// The simulated time a run stopped at, read from the checkpoint's marks alone (the file is read
/// and its checksum checked; no simulation is rebuilt): what a progress estimate needs of a
/// stopped run. GS_ERR_PARSE when the marks are missing, of another size than the runner
/// writes, or hold a negative or non-finite time.
gs_status gs_scene_checkpoint_stop_time(const gs_scene *scene, const char *path, double *time);
/// Verifies a checkpoint's bytes as `run --resume` does (checksum, sections, the definition
/// against `scene`'s, the simulation and measure state) without running anything.
gs_status gs_scene_checkpoint_check(const gs_scene *scene, const void *data, size_t size);

/// Writes the normalised rho histogram of a measure set's `voronoi` measure (voronoi_hist.csv:
/// `rho,density`) to `path`, whole or not at all; what `granseg run` and `granseg analyze`
/// write.
gs_status gs_scene_write_histogram(const gs_measure_set *set, const char *path);

/// The header of the series.csv that a run of `scene` writes, its column names joined by ','
/// (the base columns, the by-species collision counts with the temperature measure, then the
/// measures' columns), into `names`; empty when the scene writes no series.csv. GS_ERR_INVALID
/// when it does not fit in `size` bytes.
gs_status gs_scene_series_columns(const gs_scene *scene, char *names, size_t size);

/// Set from a signal handler: the runner saves a checkpoint and stops at its next step.
void gs_scene_request_stop(void);

/// Whether gs_scene_request_stop was called: what reads long inputs before a run (a trajectory
/// to start from) stops on it with GS_ERR_INTERRUPTED.
int gs_scene_stop_requested(void);

#endif
