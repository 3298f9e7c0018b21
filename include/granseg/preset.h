/// Presets: INI files read with inih. A preset may name `base = other.ini` (relative to its
/// own directory) before its sections; the base's keys come first and the preset's override
/// them. Command-line `--set section.key=value` overrides come last.
#ifndef GRANSEG_PRESET_H
#define GRANSEG_PRESET_H

#include <limits.h>
#include <stddef.h>
#include <stdio.h>

#include "granseg/params.h"

/// One assignment, with where it came from, for error messages that name file, line and key.
typedef struct gs_preset_entry {
    char section[64];
    char key[64];
    char *value;         ///< of any length, owned by the preset
    char file[PATH_MAX]; ///< the INI file, or "--set" for a command-line override
    int line;            ///< 1-based line in `file`, 0 for overrides
} gs_preset_entry;

typedef struct gs_preset gs_preset;

/// A module's keys and the def struct they fill. A group with `free_section` set (and usually
/// table == NULL) claims that whole section: its keys, which may contain dots (e.g. `[sweep]`
/// `system.n_p = 4000:9600:800`), are accepted as they are and left for gs_preset_get.
typedef struct gs_param_group {
    const gs_param *table;
    size_t count;
    void *base;
    const char *free_section; ///< a section kept verbatim, or NULL
} gs_param_group;

/// Most files in a base chain, the preset itself included.
#define GS_PRESET_MAX_DEPTH 16

/// Loads `path` and its base chain. Errors (missing file, INI syntax, base cycle) name the file
/// and line: GS_ERR_IO for a file that cannot be read, GS_ERR_PARSE for bad syntax,
/// GS_ERR_INVALID for a base cycle or a chain deeper than GS_PRESET_MAX_DEPTH.
gs_status gs_preset_load(const char *path, gs_preset **out);

/// A preset with no entries (defaults only), named `name`; overrides may follow.
gs_status gs_preset_create_empty(const char *name, gs_preset **out);

/// Adds a "section.key=value" override (the key may itself contain dots: the first dot splits);
/// a malformed one is a GS_ERR_PARSE error naming it.
gs_status gs_preset_override(gs_preset *preset, const char *assignment);

/// The preset's name: its file name without directory and ".ini".
const char *gs_preset_name(const gs_preset *preset);

/// The name a preset file gets: its file name without the directory and without ".ini".
void gs_preset_name_of(const char *path, char *name, size_t size);

/// Entries in application order (base first, overrides last).
size_t gs_preset_count(const gs_preset *preset);
const gs_preset_entry *gs_preset_entry_at(const gs_preset *preset, size_t index);

/// The last value given for section.key, or NULL.
const char *gs_preset_get(const gs_preset *preset, const char *section, const char *key);

/// Applies every entry to the groups' def structs. An entry that no table names is an error
/// ("file:line: unknown key [section] key" or "unknown section"), as is a bad value
/// ("file:line: [section] key: why").
/// Unknown section or key gives GS_ERR_INVALID; a bad value gives gs_param_parse's status.
/// Entries of a `free_section` are skipped here.
gs_status gs_preset_apply(const gs_preset *preset, const gs_param_group *groups, size_t n_groups);

/// Writes every resolved value of the groups' tables (params.ini) in INI form that
/// gs_preset_load reads back to the same values. Free-form groups are skipped: write them with
/// gs_preset_write_section. GS_ERR_IO if the stream reports an error.
gs_status gs_preset_write_resolved(FILE *out, const gs_param_group *groups, size_t n_groups);

/// Writes one section verbatim: each key once, with its last value, in first-seen order.
/// Nothing is written when the preset has no entry in that section.
gs_status gs_preset_write_section(FILE *out, const gs_preset *preset, const char *section);

/// Frees the preset (NULL is accepted).
void gs_preset_free(gs_preset *preset);

#endif
