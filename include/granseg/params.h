/// Table-driven parameters: every module that a preset can configure describes its keys once,
/// in a const table, and the preset reader, `granseg info` and params.ini all use that table.
#ifndef GRANSEG_PARAMS_H
#define GRANSEG_PARAMS_H

#include <stddef.h>
#include <stdio.h>

#include "granseg/status.h"

#define GS_PARAM_LIST_MAX 64    ///< most values a list key holds
#define GS_PARAM_STRING_MAX 256 ///< longest string value, including the terminator

typedef enum gs_param_type {
    GS_PARAM_DOUBLE,      ///< double
    GS_PARAM_INT,         ///< long, written in decimal
    GS_PARAM_BOOL,        ///< int: true/false, yes/no, on/off, 1/0
    GS_PARAM_STRING,      ///< char[GS_PARAM_STRING_MAX]
    GS_PARAM_CHOICE,      ///< int: index into `choices`
    GS_PARAM_DOUBLE_LIST, ///< gs_double_list: comma-separated numbers
    GS_PARAM_NAME_LIST,   ///< unsigned bit set over `choices`: comma-separated names
} gs_param_type;

typedef struct gs_double_list {
    size_t count;
    double values[GS_PARAM_LIST_MAX];
} gs_double_list;

/// One key of a preset section. `offset` is the field's offset in the module's def struct.
typedef struct gs_param {
    const char *section;
    const char *key;
    gs_param_type type;
    size_t offset;
    double min, max;            ///< inclusive bounds for numbers (ignored when min > max)
    const char *const *choices; ///< NULL-terminated names for CHOICE and NAME_LIST
    const char *doc;            ///< one line, with units
} gs_param;

/// A table entry for `field` of the def struct `def`, keyed `section`.`key`: a module's table
/// wraps it in a short macro of its own that fixes the section and the struct.
#define GS_PARAM(section, def, key, type, field, min, max, choices, doc)                           \
    {                                                                                              \
        section, key, type, offsetof(def, field), min, max, choices, doc                           \
    }

/// Sets `base`'s field described by `param` from text. On failure writes a message without
/// file or line (the caller adds those) to `why` and returns GS_ERR_PARSE or GS_ERR_INVALID.
gs_status gs_param_parse(const gs_param *param, void *base, const char *text, char *why,
                         size_t why_size);

/// Formats the field's current value as text that gs_param_parse reads back exactly.
void gs_param_format(const gs_param *param, const void *base, char *out, size_t out_size);

/// Finds `section`.`key` in a table of `count` entries, or NULL.
const gs_param *gs_param_find(const gs_param *table, size_t count, const char *section,
                              const char *key);

/// Writes every key of the table in INI form, one section header per new section.
void gs_param_write_ini(FILE *out, const gs_param *table, size_t count, const void *base,
                        const char **current_section);

#endif
