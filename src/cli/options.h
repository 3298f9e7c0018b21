/* The command line of every subcommand, read by one parser: each command describes its own
   options in a table, the common options (--set, --out, --quiet, --help) are added by the parser
   with the meaning the command gives them, and --help is printed from the same description, so
   that every option a command parses is in its help. */
#ifndef GRANSEG_CLI_OPTIONS_H
#define GRANSEG_CLI_OPTIONS_H

#include <stddef.h>
#include <stdio.h>

#include "granseg/status.h"

/* One option of a command. A NULL `value` makes it a flag; otherwise it takes a value, given as
   the next argument or after '=' (`--seed=3`), or glued to a two-letter alias (`-j4`). */
typedef struct gs_cli_option {
    const char *name;  /* "--seed" */
    const char *alias; /* "-j", or NULL */
    const char *value; /* the value's placeholder in the help ("N"), NULL for a flag */
    const char *help;  /* what it does, wrapped to the help's width ('\n' is a space) */
} gs_cli_option;

/* A command: what its help says and which options it parses. For each common option the
   command gives its meaning; a NULL meaning refuses the option, with `no_out`/`no_set` as the
   reason (printed in the help and in the error). */
typedef struct gs_cli_command {
    const char *name;        /* "run" */
    const char *synopsis;    /* usage lines after "granseg NAME ", separated by '\n' */
    const char *description; /* a paragraph, '\n'-separated lines */
    const gs_cli_option *options;
    size_t n_options;
    const char *set_help;   /* meaning of --set section.key=value, or NULL */
    const char *no_set;     /* why --set is refused, when set_help is NULL */
    const char *out_help;   /* meaning of --out, or NULL */
    const char *out_value;  /* --out's placeholder ("DIR" when NULL) */
    const char *no_out;     /* why --out is refused, when out_help is NULL */
    const char *quiet_help; /* meaning of --quiet */
    size_t min_positional, max_positional;
    const char *exit_codes; /* lines "CODE  meaning", '\n'-separated */
} gs_cli_command;

/* A command's own options in a gs_cli_command initializer: the table and its length, counted
   from the table itself. */
#define GS_CLI_OPTIONS(table) .options = (table), .n_options = sizeof(table) / sizeof(table)[0]

/* One occurrence of a command's own option, in command-line order. */
typedef struct gs_cli_match {
    size_t option;     /* index into the command's options */
    const char *value; /* NULL for a flag */
} gs_cli_match;

typedef struct gs_cli_args {
    int quiet;
    const char *out;
    char **sets; /* the --set assignments, in order */
    size_t n_sets;
    const char **positional;
    size_t n_positional;
    gs_cli_match *matches;
    size_t n_matches;
} gs_cli_args;

/* The exit codes every command shares. */
enum { GS_EXIT_OK = 0, GS_EXIT_FAILED = 1, GS_EXIT_USAGE = 2, GS_EXIT_INTERRUPTED = 130 };

/* Parses argv[1..argc-1] (argv[0] is the command's name). Returns 0 when the arguments are
   read, -1 after printing --help to stdout, or GS_EXIT_USAGE after printing what is wrong (an
   unknown option, an option without its value, a refused common option, a missing or extra
   argument) and the synopsis to stderr. Free `args` with gs_cli_args_free in every case. */
int gs_cli_parse(const gs_cli_command *cmd, int argc, char **argv, gs_cli_args *args);

void gs_cli_args_free(gs_cli_args *args);

/* The whole help of a command: synopsis, description, every option with its meaning, the exit
   codes. */
void gs_cli_print_help(const gs_cli_command *cmd, FILE *out);

/* The synopsis alone, with a pointer to --help (after a usage error). */
void gs_cli_print_usage(const gs_cli_command *cmd, FILE *out);

/* Reads `text`, the value of option `option` of command `cmd`, as a whole decimal integer in
   [min, max]. On failure prints "granseg CMD: OPTION TEXT: not an integer from MIN to MAX" and
   returns 0. */
int gs_cli_parse_long(const char *cmd, const char *option, const char *text, long min, long max,
                      long *out);

/* The same for a number (strtod syntax) in [min, max]; a trailing '%' divides by 100 when
   `percent` is nonzero. */
int gs_cli_parse_double(const char *cmd, const char *option, const char *text, double min,
                        double max, int percent, double *out);

/* The exit code of a library error after the request was accepted: GS_EXIT_INTERRUPTED for a
   stop by signal, GS_EXIT_FAILED for any other. */
int gs_cli_exit_code(gs_status status);

/* Sends SIGINT and SIGTERM to `request_stop` (the library's stop request, which only sets a
   flag). Installed without SA_RESTART, so that a signal also interrupts a wait for a child
   process, which can then pass the stop on. */
void gs_cli_catch_stop_signals(void (*request_stop)(void));

/* Every command: its name, a one-line summary, its description and its entry point. */
typedef struct gs_cli_entry {
    const gs_cli_command *cmd;
    const char *summary;
    int (*run)(int argc, char **argv);
} gs_cli_entry;

extern const gs_cli_entry gs_cli_commands[];
extern const size_t gs_cli_command_count;

#endif
