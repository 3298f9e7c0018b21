#include "granseg/preset.h"

#include <ctype.h>
#include <errno.h>
#include <ini.h>
#include <limits.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "granseg/fs_util.h"
#include "granseg/path.h"

/* Where an entry came from, formatted once for every message that names it. Overrides have
 * no line, so they print as "--set: ..." rather than a misleading "--set:0". */
#define WHERE_FMT "%s%s%.0d"
#define WHERE_ARGS(e) (e)->file, (e)->line > 0 ? ":" : "", (e)->line

struct gs_preset {
    char name[256];
    gs_preset_entry *entries;
    size_t count, capacity;
    gs_preset_entry *sections; /* every [section] header, keys or none, for unknown-name checks */
    size_t n_sections, cap_sections;
};

static gs_status push_entry(gs_preset_entry **array, size_t *count, size_t *capacity,
                            const gs_preset_entry *entry)
{
    if (*count == *capacity) {
        size_t cap = *capacity ? 2 * *capacity : 32;
        gs_preset_entry *p = realloc(*array, cap * sizeof *p);
        if (!p)
            return gs_error(GS_ERR_NOMEM, "cannot grow the preset to %zu entries", cap);
        *array = p;
        *capacity = cap;
    }
    (*array)[(*count)++] = *entry;
    return GS_OK;
}

static char *trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    size_t len = strlen(s);
    while (len && isspace((unsigned char)s[len - 1]))
        s[--len] = '\0';
    return s;
}

/* ---- one file ---------------------------------------------------------------------------- */

/* The marker a long line's value is replaced by on its way through inih (see read_line). */
#define LONG_VALUE "\x01"

typedef struct file_parse {
    FILE *fp;
    const char *path;
    int line;       /* lines handed to inih so far: inih asks once per line */
    uint64_t bytes; /* read so far: a file that grows while it is read stays bounded */
    char *raw;      /* getline buffer */
    size_t raw_size;
    char *long_value; /* the value of the current line when it was too long for inih */
    size_t long_size;
    gs_preset_entry *own; /* this file's entries, in file order */
    size_t n_own, cap_own;
    gs_preset_entry *headers; /* this file's [section] lines (value NULL) */
    size_t n_headers, cap_headers;
    char base[PATH_MAX];
    int base_line;
    gs_status status; /* first error: later lines do not overwrite it */
    int error_line;
    char message[1536];
} file_parse;

static int fail_at(file_parse *fp, gs_status status, int line, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

static int fail_at(file_parse *fp, gs_status status, int line, const char *fmt, ...)
{
    if (fp->status)
        return 0;
    char what[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    fp->status = status;
    fp->error_line = line;
    snprintf(fp->message, sizeof fp->message, "%s:%d: %s", fp->path, line, what);
    return 0;
}

/* inih's value rule, repeated for the values that bypass it: an inline comment starts at ';'
 * after whitespace, and the value is trimmed. */
static char *strip_inline_comment(char *value)
{
    for (char *s = value; *s; s++)
        if (*s == ';' && (s == value || isspace((unsigned char)s[-1]))) {
            *s = '\0';
            break;
        }
    return trim(value);
}

/* A [section] line, kept so that a section without keys is checked by name too. */
static void note_header(file_parse *fp, const char *line)
{
    const char *close = strchr(line, ']');
    if (!close)
        return; /* inih reports the syntax error */
    gs_preset_entry e = {.line = fp->line};
    char name[256];
    snprintf(name, sizeof name, "%.*s", (int)(close - line - 1), line + 1);
    char *t = trim(name);
    if (strlen(t) >= sizeof e.section || gs_path_format(e.file, sizeof e.file, "%s", fp->path))
        return; /* the section's keys report the length */
    strcpy(e.section, t);
    if (push_entry(&fp->headers, &fp->n_headers, &fp->cap_headers, &e))
        fail_at(fp, GS_ERR_NOMEM, fp->line, "out of memory");
}

/* Feeds inih one line per call, so that `line` is the line the next handler call is about.
 * Leading whitespace is dropped: inih would take an indented line for the continuation of the
 * previous value, so that "  ly = 2" after "lx = 1" would silently set lx to "ly = 2". This
 * build of inih holds lines in 200 bytes; a longer key=value line is passed as "key=\x01" with
 * its value kept here, so long lists still load. */
static char *read_line(char *str, int num, void *stream)
{
    file_parse *fp = stream;
    errno = 0;
    ssize_t len = getline(&fp->raw, &fp->raw_size, fp->fp);
    if (len < 0) {
        /* only the end of the file ends the preset: a line that could not be read (out of
           memory, say) is an error, never the quiet end of a shorter preset */
        if (!feof(fp->fp))
            fail_at(fp, errno == ENOMEM ? GS_ERR_NOMEM : GS_ERR_IO, fp->line + 1,
                    "cannot read the line: %s", strerror(errno ? errno : EIO));
        return NULL;
    }
    fp->line++;
    fp->bytes += (uint64_t)len;
    if (fp->bytes > GS_FS_INI_MAX_BYTES) {
        fail_at(fp, GS_ERR_INVALID, fp->line, "the file grew beyond %u bytes while being read",
                GS_FS_INI_MAX_BYTES);
        return NULL;
    }
    fp->long_value = NULL;
    if (memchr(fp->raw, '\0', (size_t)len)) {
        fail_at(fp, GS_ERR_PARSE, fp->line, "NUL byte in the line (a binary file?)");
        snprintf(str, (size_t)num, "\n");
        return str;
    }
    char *s = fp->raw;
    while (*s == ' ' || *s == '\t')
        s++;
    if (*s == '[')
        note_header(fp, s);
    size_t n = strlen(s);
    if ((int)n < num - 1) {
        memcpy(str, s, n + 1);
        return str;
    }
    char *sep = strpbrk(s, "=:");
    if (s[0] == ';' || s[0] == '#') {
        snprintf(str, (size_t)num, "\n");
        return str;
    }
    if (s[0] == '[' || !sep || (int)(sep - s) >= num - 8) {
        fail_at(fp, GS_ERR_PARSE, fp->line, "line longer than %d characters", num - 3);
        snprintf(str, (size_t)num, "\n");
        return str;
    }
    *sep = '\0';
    fp->long_value = strip_inline_comment(sep + 1);
    snprintf(str, (size_t)num, "%s=" LONG_VALUE "\n", s);
    return str;
}

static int copy_field(file_parse *fp, char *dst, size_t size, const char *src, const char *what)
{
    if (strlen(src) >= size)
        return fail_at(fp, GS_ERR_PARSE, fp->line, "%s '%.40s...' is longer than %zu characters",
                       what, src, size - 1);
    strcpy(dst, src);
    return 1;
}

static int on_key(void *user, const char *section, const char *name, const char *value)
{
    file_parse *fp = user;
    if (fp->long_value && strcmp(value, LONG_VALUE) == 0)
        value = fp->long_value;
    if (name[0] == '\0')
        return fail_at(fp, GS_ERR_PARSE, fp->line, "missing key before '='");
    int top = section[0] == '\0';
    if ((top || strcasecmp(section, "preset") == 0) && strcasecmp(name, "base") == 0) {
        if (fp->base_line)
            return fail_at(fp, GS_ERR_PARSE, fp->line, "base given twice (first on line %d)",
                           fp->base_line);
        if (value[0] == '\0')
            return fail_at(fp, GS_ERR_PARSE, fp->line, "empty value for base");
        if (gs_path_format(fp->base, sizeof fp->base, "%s", value))
            return fail_at(fp, GS_ERR_PARSE, fp->line, "base path too long");
        fp->base_line = fp->line;
        return 1;
    }
    if (top)
        return fail_at(fp, GS_ERR_PARSE, fp->line,
                       "key '%s' outside any section (only 'base' may stand there)", name);
    gs_preset_entry e;
    e.line = fp->line;
    e.value = NULL;
    if (!copy_field(fp, e.section, sizeof e.section, section, "section") ||
        !copy_field(fp, e.key, sizeof e.key, name, "key") ||
        !copy_field(fp, e.file, sizeof e.file, fp->path, "file name"))
        return 0;
    if (!(e.value = strdup(value)) || push_entry(&fp->own, &fp->n_own, &fp->cap_own, &e)) {
        free(e.value);
        return fail_at(fp, GS_ERR_NOMEM, fp->line, "out of memory");
    }
    return 1;
}

/* inih reports only the line of a syntax error; reading that line again says what is wrong. */
static void describe_syntax_error(const char *path, int line, char *out, size_t size)
{
    FILE *f = NULL;
    if (gs_fs_open_input(path, NULL, GS_FS_INI_MAX_BYTES, &f, NULL))
        f = NULL;
    char *text = NULL;
    size_t cap = 0;
    int at = 0;
    snprintf(out, size, "expected 'key = value' or '[section]'");
    while (f && getline(&text, &cap, f) >= 0)
        if (++at == line) {
            char *s = trim(text);
            if (s[0] == '[')
                snprintf(out, size, "section header '%.60s' lacks its ']'", s);
            else
                snprintf(out, size, "expected 'key = value' or '[section]', got '%.60s'", s);
            break;
        }
    free(text);
    if (f)
        fclose(f);
}

/* The chain of files being loaded, outermost first, for cycle detection and messages. */
typedef struct chain {
    char real[GS_PRESET_MAX_DEPTH][PATH_MAX];
    const char *shown[GS_PRESET_MAX_DEPTH];
    int depth;
} chain;

static gs_status load_file(gs_preset *preset, const char *path, const file_parse *from, chain *ch);

static gs_status load_base(gs_preset *preset, file_parse *fp, chain *ch)
{
    char resolved[PATH_MAX];
    const char *slash = strrchr(fp->path, '/');
    gs_status s = fp->base[0] == '/' || !slash
                      ? gs_path_format(resolved, sizeof resolved, "%s", fp->base)
                      : gs_path_format(resolved, sizeof resolved, "%.*s/%s",
                                       (int)(slash - fp->path), fp->path, fp->base);
    if (s)
        return gs_error(s, "%s:%d: base '%.200s': path too long", fp->path, fp->base_line,
                        fp->base);
    char real[PATH_MAX];
    if (!realpath(resolved, real))
        return gs_error(GS_ERR_IO, "%s:%d: base '%s': cannot open %s: %s", fp->path, fp->base_line,
                        fp->base, resolved, strerror(errno));
    for (int i = 0; i < ch->depth; i++)
        if (strcmp(ch->real[i], real) == 0) {
            char cycle[4096];
            size_t used = 0;
            for (int k = i; k < ch->depth && used < sizeof cycle; k++)
                used += (size_t)snprintf(cycle + used, sizeof cycle - used, "%s -> ", ch->shown[k]);
            if (used < sizeof cycle)
                snprintf(cycle + used, sizeof cycle - used, "%s", resolved);
            return gs_error(GS_ERR_INVALID, "%s:%d: base cycle: %s", fp->path, fp->base_line,
                            cycle);
        }
    if (ch->depth == GS_PRESET_MAX_DEPTH)
        return gs_error(GS_ERR_INVALID, "%s:%d: base chain deeper than %d files", fp->path,
                        fp->base_line, GS_PRESET_MAX_DEPTH);
    return load_file(preset, resolved, fp, ch);
}

/* Appends `path`'s base chain and then its own entries, so that later entries win. `from` is
   the file whose `base =` names `path` (NULL for the outermost), which a refusal names. */
static gs_status load_file(gs_preset *preset, const char *path, const file_parse *from, chain *ch)
{
    file_parse fp = {.path = path};
    /* a regular file of bounded size: a FIFO would wait for ever, /dev/zero never end */
    gs_status opened =
        gs_fs_open_input(path, from ? NULL : "preset", GS_FS_INI_MAX_BYTES, &fp.fp, NULL);
    if (!opened && !realpath(path, ch->real[ch->depth])) {
        opened = gs_error(GS_ERR_IO, "cannot open %s%s: %s", from ? "" : "preset ", path,
                          strerror(errno));
        fclose(fp.fp);
    }
    if (opened) {
        if (!from)
            return opened;
        char why[PATH_MAX + 256];
        snprintf(why, sizeof why, "%s", gs_last_error());
        return gs_error(opened, "%s:%d: base '%s': %s", from->path, from->base_line, from->base,
                        why);
    }
    ch->shown[ch->depth++] = path;
    int rc = ini_parse_stream(read_line, &fp, on_key, &fp);
    int read_error = ferror(fp.fp);
    fclose(fp.fp);
    free(fp.raw);
    gs_status s = GS_OK;
    if (read_error) {
        s = gs_error(GS_ERR_IO, "%s: read error", path);
    } else if (rc > 0 && (!fp.status || rc < fp.error_line)) {
        char why[256];
        describe_syntax_error(path, rc, why, sizeof why);
        s = gs_error(GS_ERR_PARSE, "%s:%d: %s", path, rc, why);
    } else if (rc < 0) {
        s = gs_error(GS_ERR_NOMEM, "%s: inih could not allocate its line buffer", path);
    } else if (fp.status) {
        s = gs_error(fp.status, "%s", fp.message);
    }
    if (!s && fp.base_line)
        s = load_base(preset, &fp, ch);
    size_t moved = 0;
    while (!s && moved < fp.n_own) {
        s = push_entry(&preset->entries, &preset->count, &preset->capacity, &fp.own[moved]);
        if (!s)
            moved++;
    }
    for (size_t i = moved; i < fp.n_own; i++)
        free(fp.own[i].value); /* the entries that did not move into the preset */
    for (size_t i = 0; !s && i < fp.n_headers; i++)
        s = push_entry(&preset->sections, &preset->n_sections, &preset->cap_sections,
                       &fp.headers[i]);
    free(fp.own);
    free(fp.headers);
    ch->depth--;
    return s;
}

gs_status gs_preset_create_empty(const char *name, gs_preset **out)
{
    gs_preset *p = calloc(1, sizeof *p);
    if (!p)
        return gs_error(GS_ERR_NOMEM, "cannot allocate a preset");
    snprintf(p->name, sizeof p->name, "%s", name);
    *out = p;
    return GS_OK;
}

gs_status gs_preset_load(const char *path, gs_preset **out)
{
    *out = NULL;
    gs_preset *p = calloc(1, sizeof *p);
    chain *ch = calloc(1, sizeof *ch);
    if (!p || !ch) {
        free(p);
        free(ch);
        return gs_error(GS_ERR_NOMEM, "cannot allocate a preset");
    }
    gs_preset_name_of(path, p->name, sizeof p->name);
    gs_status s = load_file(p, path, NULL, ch);
    free(ch);
    if (s) {
        gs_preset_free(p);
        return s;
    }
    *out = p;
    return GS_OK;
}

gs_status gs_preset_override(gs_preset *preset, const char *assignment)
{
    gs_preset_entry e = {.file = "--set", .line = 0};
    const char *eq = strchr(assignment, '=');
    const char *dot = eq ? memchr(assignment, '.', (size_t)(eq - assignment)) : NULL;
    if (!eq || !dot)
        return gs_error(GS_ERR_PARSE, "--set '%s': expected section.key=value", assignment);
    char section[256], key[256];
    snprintf(section, sizeof section, "%.*s", (int)(dot - assignment), assignment);
    snprintf(key, sizeof key, "%.*s", (int)(eq - dot - 1), dot + 1);
    char *sec = trim(section), *k = trim(key);
    if (!*sec || !*k)
        return gs_error(GS_ERR_PARSE, "--set '%s': expected section.key=value (empty %s)",
                        assignment, *sec ? "key" : "section");
    if (strlen(sec) >= sizeof e.section || strlen(k) >= sizeof e.key)
        return gs_error(GS_ERR_PARSE, "--set '%.60s...': section or key too long", assignment);
    char *value = strdup(eq + 1);
    if (!value)
        return gs_error(GS_ERR_NOMEM, "cannot copy --set '%.60s'", assignment);
    char *v = trim(value);
    memmove(value, v, strlen(v) + 1);
    strcpy(e.section, sec);
    strcpy(e.key, k);
    e.value = value;
    gs_status s = push_entry(&preset->entries, &preset->count, &preset->capacity, &e);
    if (s)
        free(value);
    return s;
}

void gs_preset_name_of(const char *path, char *name, size_t size)
{
    const char *slash = strrchr(path, '/');
    const char *file = slash ? slash + 1 : path;
    size_t len = strlen(file);
    if (len > 4 && strcasecmp(file + len - 4, ".ini") == 0)
        len -= 4;
    snprintf(name, size, "%.*s", (int)len, file);
}

const char *gs_preset_name(const gs_preset *preset)
{
    return preset->name;
}

size_t gs_preset_count(const gs_preset *preset)
{
    return preset->count;
}

const gs_preset_entry *gs_preset_entry_at(const gs_preset *preset, size_t index)
{
    return index < preset->count ? &preset->entries[index] : NULL;
}

const char *gs_preset_get(const gs_preset *preset, const char *section, const char *key)
{
    for (size_t i = preset->count; i-- > 0;) {
        const gs_preset_entry *e = &preset->entries[i];
        if (strcasecmp(e->section, section) == 0 && strcasecmp(e->key, key) == 0)
            return e->value;
    }
    return NULL;
}

/* ---- applying ---------------------------------------------------------------------------- */

static int section_known(const gs_param_group *groups, size_t n, const char *section)
{
    for (size_t g = 0; g < n; g++)
        for (size_t i = 0; i < groups[g].count; i++)
            if (strcasecmp(groups[g].table[i].section, section) == 0)
                return 1;
    return 0;
}

static int section_free(const gs_param_group *groups, size_t n, const char *section)
{
    for (size_t g = 0; g < n; g++)
        if (groups[g].free_section && strcasecmp(groups[g].free_section, section) == 0)
            return 1;
    return 0;
}

static gs_status apply_entry(const gs_preset_entry *e, const gs_param_group *groups, size_t n)
{
    if (section_free(groups, n, e->section))
        return GS_OK;
    for (size_t g = 0; g < n; g++) {
        const gs_param *p =
            groups[g].table ? gs_param_find(groups[g].table, groups[g].count, e->section, e->key)
                            : NULL;
        if (!p)
            continue;
        if (e->value[0] == '\0' && p->type != GS_PARAM_STRING && p->type != GS_PARAM_DOUBLE_LIST)
            return gs_error(GS_ERR_PARSE, WHERE_FMT ": [%s] %s: empty value", WHERE_ARGS(e),
                            p->section, p->key);
        char why[512];
        why[0] = '\0';
        gs_status s = gs_param_parse(p, groups[g].base, e->value, why, sizeof why);
        if (s)
            return gs_error(s, WHERE_FMT ": [%s] %s: %s", WHERE_ARGS(e), p->section, p->key, why);
        return GS_OK;
    }
    /* [preset] is always a section (it holds base), so a stray key there is an unknown key. */
    if (section_known(groups, n, e->section) || strcasecmp(e->section, "preset") == 0)
        return gs_error(GS_ERR_INVALID, WHERE_FMT ": unknown key '%s' in [%s]", WHERE_ARGS(e),
                        e->key, e->section);
    return gs_error(GS_ERR_INVALID, WHERE_FMT ": unknown section [%s]", WHERE_ARGS(e), e->section);
}

gs_status gs_preset_apply(const gs_preset *preset, const gs_param_group *groups, size_t n_groups)
{
    for (size_t i = 0; i < preset->count; i++) {
        gs_status s = apply_entry(&preset->entries[i], groups, n_groups);
        if (s)
            return s;
    }
    /* a section with no keys is checked by its header (after the keys, whose lines the
       messages name when there are any): "[smaple]" alone is a typo too */
    for (size_t i = 0; i < preset->n_sections; i++) {
        const gs_preset_entry *e = &preset->sections[i];
        if (!section_known(groups, n_groups, e->section) &&
            !section_free(groups, n_groups, e->section) && strcasecmp(e->section, "preset") != 0)
            return gs_error(GS_ERR_INVALID, WHERE_FMT ": unknown section [%s]", WHERE_ARGS(e),
                            e->section);
    }
    return GS_OK;
}

gs_status gs_preset_write_resolved(FILE *out, const gs_param_group *groups, size_t n_groups)
{
    const char *current = NULL;
    for (size_t g = 0; g < n_groups; g++)
        if (groups[g].table)
            gs_param_write_ini(out, groups[g].table, groups[g].count, groups[g].base, &current);
    if (ferror(out))
        return gs_error(GS_ERR_IO, "cannot write the resolved parameters");
    return GS_OK;
}

gs_status gs_preset_write_section(FILE *out, const gs_preset *preset, const char *section)
{
    int header = 0;
    for (size_t i = 0; i < preset->count; i++) {
        const gs_preset_entry *e = &preset->entries[i];
        if (strcasecmp(e->section, section) != 0)
            continue;
        int seen = 0;
        for (size_t k = 0; k < i && !seen; k++)
            seen = strcasecmp(preset->entries[k].section, section) == 0 &&
                   strcasecmp(preset->entries[k].key, e->key) == 0;
        if (seen)
            continue;
        if (!header)
            fprintf(out, "\n[%s]\n", e->section);
        header = 1;
        fprintf(out, "%s = %s\n", e->key, gs_preset_get(preset, section, e->key));
    }
    if (ferror(out))
        return gs_error(GS_ERR_IO, "cannot write section [%s]", section);
    return GS_OK;
}

void gs_preset_free(gs_preset *preset)
{
    if (!preset)
        return;
    for (size_t i = 0; i < preset->count; i++)
        free(preset->entries[i].value);
    free(preset->entries);
    free(preset->sections);
    free(preset);
}
