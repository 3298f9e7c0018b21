#include "granseg/atomic_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

struct gs_atomic_file {
    FILE *fp;
    char *path;
    char *tmp;
};

static void release(gs_atomic_file *f)
{
    free(f->path);
    free(f->tmp);
    free(f);
}

gs_status gs_atomic_temp_name(const char *path, char *out, size_t size)
{
    int n = snprintf(out, size, "%s.tmp.%ld", path, (long)getpid());
    if (n < 0 || (size_t)n >= size)
        return gs_error(GS_ERR_INVALID, "path too long: %s", path);
    return GS_OK;
}

gs_status gs_atomic_open(const char *path, gs_atomic_file **out)
{
    *out = NULL;
    gs_atomic_file *f = calloc(1, sizeof *f);
    if (f) {
        f->path = strdup(path);
        if (asprintf(&f->tmp, "%s.tmp.%ld", path, (long)getpid()) < 0)
            f->tmp = NULL;
    }
    if (!f || !f->path || !f->tmp) {
        if (f)
            release(f);
        return gs_error(GS_ERR_NOMEM, "cannot allocate an atomic file for %s", path);
    }
    int fd = open(f->tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0 || !(f->fp = fdopen(fd, "w"))) {
        gs_status s = gs_error(GS_ERR_IO, "cannot create %s: %s", f->tmp, strerror(errno));
        if (fd >= 0) {
            close(fd);
            unlink(f->tmp);
        }
        release(f);
        return s;
    }
    *out = f;
    return GS_OK;
}

FILE *gs_atomic_stream(gs_atomic_file *f)
{
    return f->fp;
}

/* Without this a crash soon after the rename may lose the new directory entry. */
static int sync_parent(const char *path)
{
    const char *slash = strrchr(path, '/');
    char *dir = slash ? strndup(path, slash == path ? 1 : (size_t)(slash - path)) : strdup(".");
    if (!dir)
        return -1;
    int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    free(dir);
    if (fd < 0)
        return -1;
    int rc = fsync(fd);
    close(fd);
    return rc;
}

gs_status gs_atomic_commit(gs_atomic_file *f)
{
    const char *step = "write";
    int ok = !ferror(f->fp);
    if (ok && !(ok = fflush(f->fp) == 0))
        step = "flush";
    if (ok && !(ok = fsync(fileno(f->fp)) == 0))
        step = "fsync";
    int err = errno;
    if (fclose(f->fp) != 0 && ok) {
        ok = 0;
        step = "close";
        err = errno;
    }
    if (ok && !(ok = rename(f->tmp, f->path) == 0)) {
        step = "rename";
        err = errno;
    }
    gs_status s = GS_OK;
    if (!ok) {
        s = gs_error(GS_ERR_IO, "cannot %s %s: %s", step, f->tmp, strerror(err ? err : EIO));
        unlink(f->tmp);
    } else if (sync_parent(f->path) != 0) {
        s = gs_error(GS_ERR_IO, "cannot fsync the directory of %s: %s", f->path, strerror(errno));
    }
    release(f);
    return s;
}

gs_status gs_atomic_adopt(const char *tmp, const char *path)
{
    const char *step = "open";
    int fd = open(tmp, O_RDONLY | O_CLOEXEC);
    int ok = fd >= 0;
    if (ok && !(ok = fsync(fd) == 0))
        step = "fsync";
    int err = errno;
    if (fd >= 0 && close(fd) != 0 && ok) {
        ok = 0;
        step = "close";
        err = errno;
    }
    if (ok && !(ok = rename(tmp, path) == 0)) {
        step = "rename";
        err = errno;
    }
    if (!ok) {
        unlink(tmp);
        return gs_error(GS_ERR_IO, "cannot %s %s: %s", step, tmp, strerror(err ? err : EIO));
    }
    if (sync_parent(path) != 0)
        return gs_error(GS_ERR_IO, "cannot fsync the directory of %s: %s", path, strerror(errno));
    return GS_OK;
}

void gs_atomic_abort(gs_atomic_file *f)
{
    if (!f)
        return;
    fclose(f->fp);
    unlink(f->tmp);
    release(f);
}

gs_status gs_write_file_atomic(const char *path, const void *data, size_t size)
{
    gs_atomic_file *f;
    gs_status s = gs_atomic_open(path, &f);
    if (s)
        return s;
    if (size && fwrite(data, 1, size, f->fp) != size) {
        s = gs_error(GS_ERR_IO, "cannot write %s: %s", f->tmp, strerror(errno));
        gs_atomic_abort(f);
        return s;
    }
    return gs_atomic_commit(f);
}
