/* One function per subcommand; each returns the process exit code. Each command's options and
   help are described by a gs_cli_command (cli/options.h). */
#ifndef GRANSEG_CLI_COMMANDS_H
#define GRANSEG_CLI_COMMANDS_H

#include "cli/options.h"
#include "granseg/execute.h"
#include "granseg/scene.h"

int gs_cli_run(int argc, char **argv);
int gs_cli_info(int argc, char **argv);
int gs_cli_analyze(int argc, char **argv);
int gs_cli_render(int argc, char **argv);
int gs_cli_plan(int argc, char **argv);
int gs_cli_batch(int argc, char **argv);
int gs_cli_tradeoff(int argc, char **argv);
int gs_cli_thumbnail(int argc, char **argv);
int gs_cli_keys(int argc, char **argv);
int gs_cli_paper(int argc, char **argv);
int gs_cli_claims(int argc, char **argv);

extern const gs_cli_command gs_cli_run_command;
extern const gs_cli_command gs_cli_info_command;
extern const gs_cli_command gs_cli_analyze_command;
extern const gs_cli_command gs_cli_render_command;
extern const gs_cli_command gs_cli_plan_command;
extern const gs_cli_command gs_cli_batch_command;
extern const gs_cli_command gs_cli_tradeoff_command;
extern const gs_cli_command gs_cli_thumbnail_command;
extern const gs_cli_command gs_cli_keys_command;
extern const gs_cli_command gs_cli_paper_command;
extern const gs_cli_command gs_cli_claims_command;

/* granseg report (cmd_report.c) */
int gs_cli_report(int argc, char **argv);
extern const gs_cli_command gs_cli_report_command;

/* Exit-code lines that several commands share. */
#define GS_CLI_EXIT_OK "0    success\n"
#define GS_CLI_EXIT_FAILED                                                                         \
    "1    the work failed (a file could not be read or written, the simulation stopped)\n"
#define GS_CLI_EXIT_USAGE                                                                          \
    "2    bad command line, or a preset or input that is refused (the message names the file, "    \
    "line and key)"
#define GS_CLI_EXIT_INTERRUPTED "\n130  interrupted by SIGINT or SIGTERM"
/* Exit code 130 of the studies (batch, paper), which stop every simulation they run. */
#define GS_CLI_EXIT_STUDY_INTERRUPTED                                                              \
    GS_CLI_EXIT_INTERRUPTED " (each running simulation saves its checkpoints)"
/* Exit code 2 of the commands that read no preset (keys, thumbnail): only the command line can
   be refused. */
#define GS_CLI_EXIT_BAD_LINE "2    bad command line"

/* Meanings of the common options that several commands share. */
#define GS_CLI_SET_AFTER_BASE "overrides one preset key after the preset and its base (repeatable)"
#define GS_CLI_QUIET_NO_CLOSING "no closing message on stderr; errors are still printed"
#define GS_CLI_QUIET_NO_PROGRESS "no progress lines and " GS_CLI_QUIET_NO_CLOSING
/* --quiet of a command that prints nothing but its result */
#define GS_CLI_QUIET_RESULT_ONLY(command)                                                          \
    "accepted for uniformity; " command " prints only its result, which --quiet keeps"

/* The positional PRESET (or NULL), its --set overrides and --seed N into a resolved scene.
   Returns 0, or an exit code after printing why. */
int gs_cli_load_preset(const char *command, const char *preset, const gs_cli_args *args,
                       const char *seed, gs_scene *scene);

/* The --seed value: an integer in the range of the run.seed key; prints why not and returns 0. */
int gs_cli_check_seed(const char *command, const char *text);

/* What the command line of a command on a saved trajectory (analyze, render) names, and the
   scene it loads; large (a whole scene), so that callers keep it static. */
typedef struct gs_cli_trajectory {
    const char *traj; /* the positional TRAJ.xyz */
    const char *out;  /* --out DIR, or NULL */
    int quiet;
    int force;      /* --force: another run's products in the directory are removed first */
    gs_scene scene; /* --preset FILE's, with the --set overrides */
} gs_cli_trajectory;

/* The parts of such a command's description that its command line fixes: the synopsis, --set
   applied after --preset, and the one TRAJ.xyz. */
#define GS_CLI_TRAJECTORY_LINE                                                                     \
    .synopsis = "TRAJ.xyz [--preset FILE.ini] [--force] [--set section.key=value]... [--out DIR] " \
                "[--quiet]",                                                                       \
    .set_help = "overrides one preset key after --preset (repeatable)", .min_positional = 1,       \
    .max_positional = 1

/* Parses such a command line and loads its scene. Returns 0, -1 after printing --help, or an
   exit code after printing why. */
int gs_cli_trajectory_parse(const gs_cli_command *cmd, int argc, char **argv,
                            gs_cli_trajectory *line);

/* Executes the request of a study command (batch, paper) unless `code`, the command line's
   outcome so far, is already an exit code (or -1 after --help). Returns the exit code, after
   printing why the study failed. */
int gs_cli_study_execute(const gs_study_request *req, int code);

#endif
