/* Shared by the fuzz targets: a private scratch directory and whole-file writes into it. */
#ifndef GRANSEG_FUZZ_COMMON_H
#define GRANSEG_FUZZ_COMMON_H

#include <gsl/gsl_errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char fuzz_dir[256];

/* Once per process: GSL must report, never abort, and files go to a directory of our own. */
static inline void fuzz_setup(void)
{
    if (fuzz_dir[0])
        return;
    gsl_set_error_handler_off();
    const char *tmp = getenv("TMPDIR");
    snprintf(fuzz_dir, sizeof fuzz_dir, "%s/granseg-fuzz-XXXXXX", tmp && *tmp ? tmp : "/tmp");
    if (!mkdtemp(fuzz_dir))
        abort();
}

static inline void fuzz_path(char *out, size_t size, const char *name)
{
    snprintf(out, size, "%s/%s", fuzz_dir, name);
}

static inline void fuzz_write(const char *path, const void *data, size_t size)
{
    FILE *f = fopen(path, "wb");
    if (!f || (size && fwrite(data, 1, size, f) != size) || fclose(f) != 0)
        abort();
}

#endif
