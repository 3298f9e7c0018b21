/* Checked path building (granseg/path.h). */
#include "granseg/path.h"

#include <stdarg.h>
#include <stdio.h>

/* The message names the start of the shortened text; `out` is then emptied, so that a caller
   that goes on regardless opens nothing rather than another file. */
static gs_status too_long(char *out, size_t size)
{
    if (size == 0)
        return gs_error(GS_ERR_INVALID, "path too long (no room at all)");
    gs_status s =
        gs_error(GS_ERR_INVALID, "path too long (over %zu bytes): %.200s...", size - 1, out);
    out[0] = '\0';
    return s;
}

gs_status gs_path_join(char *out, size_t size, const char *dir, const char *name)
{
    int n = dir[0] ? snprintf(out, size, "%s/%s", dir, name) : snprintf(out, size, "%s", name);
    if (n < 0 || (size_t)n >= size)
        return too_long(out, size);
    return GS_OK;
}

gs_status gs_path_format(char *out, size_t size, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(out, size, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= size)
        return too_long(out, size);
    return GS_OK;
}
