#include "granseg/fs_util.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "granseg/path.h"

gs_status gs_fs_mkdir_p(const char *path)
{
    if (!path[0])
        return gs_error(GS_ERR_INVALID, "empty directory name");
    char *dir = strdup(path);
    if (!dir)
        return gs_error(GS_ERR_NOMEM, "cannot copy path %s", path);
    gs_status s = GS_OK;
    /* Each prefix ending at a '/' is created in turn, then the whole path. EEXIST from a
     * concurrent creator (batch workers share output/) is success if it is a directory. */
    for (char *p = dir + 1;; p++) {
        if (*p != '/' && *p != '\0')
            continue;
        char saved = *p;
        *p = '\0';
        struct stat st;
        if (mkdir(dir, 0777) != 0 &&
            (errno != EEXIST || stat(dir, &st) != 0 || !S_ISDIR(st.st_mode))) {
            s = gs_error(GS_ERR_IO, "cannot create directory %s: %s", dir,
                         errno == EEXIST ? "exists and is not a directory" : strerror(errno));
            break;
        }
        *p = saved;
        if (!saved)
            break;
        while (p[1] == '/')
            p++;
    }
    free(dir);
    return s;
}

/* nftw's callback, children before their directory (FTW_DEPTH); the first failure's path is
   kept for the message, in one buffer of the process since nftw passes its callback no
   context: one tree is removed at a time */
static char remove_failed[4096];
static int remove_entry(const char *path, const struct stat *st, int type, struct FTW *ftw)
{
    (void)st;
    (void)ftw;
    if ((type == FTW_DP ? rmdir(path) : unlink(path)) == 0 || errno == ENOENT)
        return 0;
    snprintf(remove_failed, sizeof remove_failed, "%s", path);
    return errno ? errno : EIO;
}

gs_status gs_fs_remove_tree(const char *path)
{
    struct stat st;
    if (lstat(path, &st) != 0)
        return errno == ENOENT ? GS_OK
                               : gs_error(GS_ERR_IO, "cannot read %s: %s", path, strerror(errno));
    int rc = nftw(path, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
    if (rc != 0)
        return gs_error(GS_ERR_IO, "cannot remove %s: %s", rc > 0 ? remove_failed : path,
                        strerror(rc > 0 ? rc : errno));
    return GS_OK;
}

/* The kind of a file that is not a regular one, for messages. */
static const char *file_kind(mode_t mode)
{
    if (S_ISFIFO(mode))
        return "a FIFO";
    if (S_ISCHR(mode))
        return "a character device";
    if (S_ISBLK(mode))
        return "a block device";
    if (S_ISSOCK(mode))
        return "a socket";
    return "not a plain file";
}

gs_status gs_fs_open_input(const char *path, const char *what, uint64_t max_bytes, FILE **out,
                           uint64_t *size)
{
    *out = NULL;
    const char *sp = what ? " " : "";
    what = what ? what : "";
    /* O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd < 0)
        return gs_error(GS_ERR_IO, "cannot open %s%s%s: %s", what, sp, path, strerror(errno));
    struct stat st;
    if (fstat(fd, &st) != 0) {
        gs_status s =
            gs_error(GS_ERR_IO, "cannot open %s%s%s: %s", what, sp, path, strerror(errno));
        close(fd);
        return s;
    }
    if (S_ISDIR(st.st_mode)) {
        /* what reading it would report: a directory cannot be read as a file */
        close(fd);
        return gs_error(GS_ERR_IO, "cannot open %s%s%s: %s", what, sp, path, strerror(EISDIR));
    }
    if (!S_ISREG(st.st_mode)) {
        close(fd);
        return gs_error(GS_ERR_INVALID, "cannot open %s%s%s: %s, not a regular file", what, sp,
                        path, file_kind(st.st_mode));
    }
    if (max_bytes && (uint64_t)st.st_size > max_bytes) {
        close(fd);
        return gs_error(GS_ERR_INVALID,
                        "cannot open %s%s%s: %llu bytes, more than the %llu a%s%s may hold", what,
                        sp, path, (unsigned long long)st.st_size, (unsigned long long)max_bytes, sp,
                        what[0] ? what : " file");
    }
    int flags = fcntl(fd, F_GETFL);
    FILE *f = NULL;
    if (flags < 0 || fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0 || !(f = fdopen(fd, "rb"))) {
        gs_status s =
            gs_error(GS_ERR_IO, "cannot open %s%s%s: %s", what, sp, path, strerror(errno));
        close(fd);
        return s;
    }
    if (size)
        *size = (uint64_t)st.st_size;
    *out = f;
    return GS_OK;
}

struct gs_dir_lock {
    int fd;
};

gs_status gs_dir_lock_take(const char *dir, gs_dir_lock **out)
{
    *out = NULL;
    char path[4200];
    if (gs_path_join(path, sizeof path, dir, ".granseg.lock"))
        return gs_error(GS_ERR_INVALID, "directory name too long: %.60s...", dir);
    int fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0)
        return gs_error(GS_ERR_IO, "cannot create %s: %s", path, strerror(errno));
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        int err = errno;
        char text[32] = "";
        ssize_t n = pread(fd, text, sizeof text - 1, 0);
        text[n > 0 ? n : 0] = '\0';
        long pid = strtol(text, NULL, 10);
        close(fd);
        if (err == EWOULDBLOCK) {
            if (pid > 0)
                return gs_error(GS_ERR_UNAVAILABLE, "%s is in use by process %ld", dir, pid);
            return gs_error(GS_ERR_UNAVAILABLE, "%s is in use by another process", dir);
        }
        return gs_error(GS_ERR_IO, "cannot lock %s: %s", path, strerror(err));
    }
    char text[32];
    int len = snprintf(text, sizeof text, "%ld\n", (long)getpid());
    if (ftruncate(fd, 0) != 0 || pwrite(fd, text, (size_t)len, 0) != len) {
        gs_status s = gs_error(GS_ERR_IO, "cannot write %s: %s", path, strerror(errno));
        close(fd);
        return s;
    }
    gs_dir_lock *lock = malloc(sizeof *lock);
    if (!lock) {
        close(fd);
        return gs_error(GS_ERR_NOMEM, "cannot allocate a directory lock");
    }
    lock->fd = fd;
    *out = lock;
    return GS_OK;
}

void gs_dir_lock_release(gs_dir_lock *lock)
{
    if (!lock)
        return;
    close(lock->fd); /* closing the last descriptor releases the flock */
    free(lock);
}

/* NAME.tmp.<digits>: what gs_atomic_open creates. */
int gs_fs_is_temporary(const char *name, char *base, size_t size)
{
    const char *t = strstr(name, ".tmp.");
    if (!t || t == name)
        return 0;
    /* the last ".tmp.": NAME itself may hold one */
    for (const char *u; (u = strstr(t + 1, ".tmp."));)
        t = u;
    const char *d = t + 5;
    if (!*d)
        return 0;
    for (; *d; d++)
        if (!isdigit((unsigned char)*d))
            return 0;
    if (base && size)
        snprintf(base, size, "%.*s", (int)(t - name), name);
    return 1;
}

void gs_fs_remove_stale(const char *dir, int (*owned)(const char *name))
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    for (struct dirent *e; (e = readdir(d));) {
        char base[256];
        if (!gs_fs_is_temporary(e->d_name, base, sizeof base) || (owned && !owned(base)))
            continue;
        char path[4400];
        if (!gs_path_join(path, sizeof path, dir, e->d_name))
            unlink(path);
    }
    closedir(d);
}
