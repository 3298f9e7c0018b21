/// Paths built into fixed buffers, checked: a path that does not fit is an error that names
/// it, never a silently shortened path that names another file.
#ifndef GRANSEG_PATH_H
#define GRANSEG_PATH_H

#include <stddef.h>

#include "granseg/status.h"

/// `dir` + "/" + `name` into `out` (`size` bytes; "" dir gives `name`). GS_ERR_INVALID, naming
/// the start of the path and the limit, when it does not fit; `out` is then "".
gs_status gs_path_join(char *out, size_t size, const char *dir, const char *name);

/// A path from a printf format into `out`, with the same check as gs_path_join.
gs_status gs_path_format(char *out, size_t size, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif
