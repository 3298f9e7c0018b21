/* One command-line parser for every subcommand (see options.h), and the exit codes the
   commands share. */
#include "cli/options.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"

static const char help_text[] = "print this help and exit";

enum { HELP_WIDTH = 92 };

/* Prints `text` from column `col`, breaking lines between words before HELP_WIDTH, every
   continuation line starting at column `indent`. A '\n' is a space: help is written in source
   lines of another width, and breaking there as well as at the width left ragged lines. */
static void print_wrapped(FILE *out, const char *text, int col, int indent)
{
    const char *p = text;
    int at_start = 1;
    while (*p) {
        if (*p == '\n') {
            p++;
            continue;
        }
        size_t word = strcspn(p, " \n");
        if (!at_start && col + 1 + (int)word > HELP_WIDTH) {
            fprintf(out, "\n%*s", indent, "");
            col = indent;
            at_start = 1;
        }
        if (!at_start) {
            fputc(' ', out);
            col++;
        }
        fwrite(p, 1, word, out);
        col += (int)word;
        at_start = 0;
        p += word;
        while (*p == ' ' || *p == '\n')
            p++;
    }
}

static void print_option(FILE *out, const char *alias, const char *name, const char *value,
                         const char *help)
{
    char head[96];
    snprintf(head, sizeof head, "%s%s%s%s%s", alias ? alias : "", alias ? ", " : "", name,
             value ? " " : "", value ? value : "");
    enum { COLUMN = 28 };
    if (strlen(head) + 2 < COLUMN)
        fprintf(out, "  %-*s", COLUMN - 2, head);
    else
        fprintf(out, "  %s\n%*s", head, COLUMN, "");
    print_wrapped(out, help, COLUMN, COLUMN);
    fputc('\n', out);
}

static void print_synopsis(const gs_cli_command *cmd, FILE *out)
{
    fprintf(out, "usage: ");
    for (const char *p = cmd->synopsis; *p;) {
        const char *e = strchr(p, '\n');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        fprintf(out, "%sgranseg %s %.*s\n", p == cmd->synopsis ? "" : "       ", cmd->name,
                (int)len, p);
        p += len + (e != NULL);
    }
}

void gs_cli_print_usage(const gs_cli_command *cmd, FILE *out)
{
    print_synopsis(cmd, out);
    fprintf(out, "'granseg %s --help' describes every option.\n", cmd->name);
}

void gs_cli_print_help(const gs_cli_command *cmd, FILE *out)
{
    print_synopsis(cmd, out);
    fprintf(out, "\n%s\n\noptions:\n", cmd->description);
    for (size_t i = 0; i < cmd->n_options; i++) {
        const gs_cli_option *o = &cmd->options[i];
        print_option(out, o->alias, o->name, o->value, o->help);
    }
    print_option(out, NULL, "--set", "section.key=value",
                 cmd->set_help ? cmd->set_help : cmd->no_set);
    print_option(out, NULL, "--out", cmd->out_value ? cmd->out_value : "DIR",
                 cmd->out_help ? cmd->out_help : cmd->no_out);
    print_option(out, NULL, "--quiet", NULL, cmd->quiet_help);
    print_option(out, "-h", "--help", NULL, help_text);
    fprintf(out, "\nAn option's value follows it as the next argument or after '=' "
                 "(--out=DIR).\n\nexit codes:\n");
    /* one code a line, its meaning wrapped under itself */
    for (const char *p = cmd->exit_codes; *p;) {
        size_t len = strcspn(p, "\n");
        char line[512];
        snprintf(line, sizeof line, "%.*s", (int)len, p);
        size_t code = strcspn(line, " ");
        size_t gap = code + strspn(line + code, " ");
        fprintf(out, "  %.*s", (int)gap, line);
        print_wrapped(out, line + gap, 2 + (int)gap, 2 + (int)gap);
        fputc('\n', out);
        p += len + (p[len] == '\n');
    }
}

/* The value of an option named `name` at argv[*i]: after '=', glued to a two-letter alias, or
   the next argument. Returns 1 when `arg` names the option (then *value is its value, or NULL
   when it has none), 0 when it does not. */
static int match(const char *arg, const char *name, const char *alias, int takes_value, int argc,
                 char **argv, int *i, const char **value, int *missing)
{
    const char *names[2] = {name, alias};
    *missing = 0;
    for (int k = 0; k < 2; k++) {
        const char *n = names[k];
        if (!n)
            continue;
        size_t len = strlen(n);
        if (strncmp(arg, n, len) != 0)
            continue;
        if (arg[len] == '\0') {
            if (!takes_value) {
                *value = NULL;
                return 1;
            }
            /* "--out --quiet": the next option is not this one's value */
            if (*i + 1 < argc && strncmp(argv[*i + 1], "--", 2) != 0) {
                *value = argv[++*i];
                return 1;
            }
            *missing = 1;
            return 1;
        }
        if (takes_value && arg[len] == '=') {
            *value = arg + len + 1;
            return 1;
        }
        /* -j4: a value glued to a two-letter alias */
        if (takes_value && k == 1 && len == 2) {
            *value = arg + len;
            return 1;
        }
    }
    return 0;
}

static int usage_error(const gs_cli_command *cmd)
{
    gs_cli_print_usage(cmd, stderr);
    return GS_EXIT_USAGE;
}

int gs_cli_parse(const gs_cli_command *cmd, int argc, char **argv, gs_cli_args *args)
{
    memset(args, 0, sizeof *args);
    size_t room = argc > 0 ? (size_t)argc : 1;
    args->sets = calloc(room, sizeof *args->sets);
    args->positional = calloc(room, sizeof *args->positional);
    args->matches = calloc(room, sizeof *args->matches);
    if (!args->sets || !args->positional || !args->matches) {
        fprintf(stderr, "granseg %s: out of memory\n", cmd->name);
        return GS_EXIT_FAILED;
    }
    int options_end = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *value = NULL;
        int missing = 0;
        if (options_end || a[0] != '-' || a[1] == '\0') {
            if (args->n_positional == cmd->max_positional) {
                fprintf(stderr, "granseg %s: unexpected argument '%s'\n", cmd->name, a);
                return usage_error(cmd);
            }
            args->positional[args->n_positional++] = a;
            continue;
        }
        if (strcmp(a, "--") == 0) {
            options_end = 1;
            continue;
        }
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            gs_cli_print_help(cmd, stdout);
            return -1;
        }
        size_t k = 0;
        for (; k < cmd->n_options; k++) {
            const gs_cli_option *o = &cmd->options[k];
            if (match(a, o->name, o->alias, o->value != NULL, argc, argv, &i, &value, &missing))
                break;
        }
        const char *common = NULL;
        if (k == cmd->n_options) {
            static const char *const names[] = {"--set", "--out", "--quiet"};
            for (int c = 0; c < 3 && !common; c++)
                if (match(a, names[c], NULL, c < 2, argc, argv, &i, &value, &missing))
                    common = names[c];
            if (!common) {
                fprintf(stderr, "granseg %s: unknown option '%s'\n", cmd->name, a);
                return usage_error(cmd);
            }
        }
        if (missing) {
            const char *v =
                common ? (strcmp(common, "--set") == 0 ? "section.key=value"
                                                       : (cmd->out_value ? cmd->out_value : "DIR"))
                       : cmd->options[k].value;
            /* as typed: -j or --jobs */
            fprintf(stderr, "granseg %s: %s needs a value (%s %s)\n", cmd->name, a, a, v);
            return usage_error(cmd);
        }
        if (!common) {
            args->matches[args->n_matches++] = (gs_cli_match){k, value};
        } else if (strcmp(common, "--set") == 0) {
            if (!cmd->set_help) {
                fprintf(stderr, "granseg %s: --set is not accepted here: %s\n", cmd->name,
                        cmd->no_set);
                return usage_error(cmd);
            }
            args->sets[args->n_sets++] = (char *)value;
        } else if (strcmp(common, "--out") == 0) {
            if (!cmd->out_help) {
                fprintf(stderr, "granseg %s: --out is not accepted here: %s\n", cmd->name,
                        cmd->no_out);
                return usage_error(cmd);
            }
            args->out = value;
        } else {
            args->quiet = 1;
        }
    }
    if (args->n_positional < cmd->min_positional) {
        fprintf(stderr, "granseg %s: missing argument\n", cmd->name);
        return usage_error(cmd);
    }
    return 0;
}

void gs_cli_args_free(gs_cli_args *args)
{
    free(args->sets);
    free(args->positional);
    free(args->matches);
    memset(args, 0, sizeof *args);
}

int gs_cli_parse_long(const char *cmd, const char *option, const char *text, long min, long max,
                      long *out)
{
    char *end = NULL;
    errno = 0;
    long v = text ? strtol(text, &end, 10) : 0;
    if (!text || end == text || *end != '\0' || errno == ERANGE || v < min || v > max) {
        fprintf(stderr, "granseg %s: %s %s: not an integer from %ld to %ld\n", cmd, option,
                text ? text : "", min, max);
        return 0;
    }
    *out = v;
    return 1;
}

int gs_cli_parse_double(const char *cmd, const char *option, const char *text, double min,
                        double max, int percent, double *out)
{
    char *end = NULL;
    errno = 0;
    double v = text ? strtod(text, &end) : NAN;
    int ok = text && end != text && errno != ERANGE;
    if (ok && percent && *end == '%') {
        v /= 100;
        end++;
    }
    ok = ok && *end == '\0' && isfinite(v) && v >= min && v <= max;
    if (!ok) {
        fprintf(stderr, "granseg %s: %s %s: not a number from %g to %g%s\n", cmd, option,
                text ? text : "", min, max, percent ? " (or a percentage)" : "");
        return 0;
    }
    *out = v;
    return 1;
}

static void (*stop_request)(void);

static void on_stop_signal(int sig)
{
    (void)sig;
    stop_request();
}

void gs_cli_catch_stop_signals(void (*request_stop)(void))
{
    stop_request = request_stop;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

int gs_cli_exit_code(gs_status status)
{
    return status == GS_OK                ? GS_EXIT_OK
           : status == GS_ERR_INTERRUPTED ? GS_EXIT_INTERRUPTED
                                          : GS_EXIT_FAILED;
}

/* A study command's end: its error printed once, a request error as a usage error. */
int gs_cli_study_execute(const gs_study_request *req, int code)
{
    int bad_request = 0;
    gs_status s = code ? GS_OK : gs_study_execute(req, &bad_request);
    if (s) {
        fprintf(stderr, "granseg %s: %s\n", req->command, gs_last_error());
        code = bad_request ? GS_EXIT_USAGE : gs_cli_exit_code(s);
    }
    return code;
}
