#include "granseg/trajectory.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "granseg/fs_util.h"

/* A frame count beyond this is taken for garbage rather than allocated. */
#define MAX_PARTICLES 100000000ul
#define MAX_COLUMNS 64

static const char species_letter[GS_SPECIES_COUNT] = {'c', 'p'};

gs_status gs_traj_write_frame(FILE *out, const gs_snapshot *s)
{
    /* The cell's third vector is zero: the system is 2-D, and OVITO and ASE take the
     * Lattice as given. pbc is off because the tray has walls. */
    if (fprintf(out,
                "%zu\nLattice=\"%.17g 0 0 0 %.17g 0 0 0 0\" "
                "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1 Time=%.17g "
                "pbc=\"F F F\"\n",
                s->n, s->lx, s->ly, s->time) < 0)
        return gs_error(GS_ERR_IO, "cannot write a trajectory frame: %s", strerror(errno));
    for (size_t i = 0; i < s->n; i++) {
        if (s->species[i] >= GS_SPECIES_COUNT)
            return gs_error(GS_ERR_INVALID, "particle %zu has species %u", i, s->species[i]);
        if (fprintf(out, "%c %.17g %.17g 0 %.17g %.17g 0 %.17g %.17g\n",
                    species_letter[s->species[i]], s->x[i], s->y[i], s->vx[i], s->vy[i],
                    s->radius[i], s->mass[i]) < 0)
            return gs_error(GS_ERR_IO, "cannot write a trajectory frame: %s", strerror(errno));
    }
    return GS_OK;
}

/* What one whitespace-separated column of a particle line feeds. */
typedef enum column_use {
    USE_SKIP,
    USE_SPECIES,
    USE_X,
    USE_Y,
    USE_VX,
    USE_VY,
    USE_RADIUS,
    USE_MASS,
} column_use;

struct gs_traj_reader {
    FILE *fp;
    char *path;
    char *line; /* one buffer for every line of the file: no allocation per particle */
    size_t capacity;
    long lineno;
};

gs_status gs_traj_reader_open(const char *path, gs_traj_reader **out)
{
    *out = NULL;
    gs_traj_reader *r = calloc(1, sizeof *r);
    if (!r || !(r->path = strdup(path))) {
        free(r);
        return gs_error(GS_ERR_NOMEM, "cannot allocate a trajectory reader");
    }
    /* a regular file, of any length: a FIFO or a device is refused rather than waited on */
    gs_status s = gs_fs_open_input(path, "trajectory", 0, &r->fp, NULL);
    if (s) {
        gs_traj_reader_close(r);
        return s;
    }
    *out = r;
    return GS_OK;
}

void gs_traj_reader_close(gs_traj_reader *r)
{
    if (!r)
        return;
    if (r->fp)
        fclose(r->fp);
    free(r->line);
    free(r->path);
    free(r);
}

static int next_line(gs_traj_reader *r)
{
    if (getline(&r->line, &r->capacity, r->fp) < 0)
        return 0;
    r->lineno++;
    return 1;
}

/* `detail` points into the line: it is quoted up to the line's end, and at most 60 bytes. */
static gs_status bad(const gs_traj_reader *r, const char *what, const char *detail)
{
    int len = detail ? (int)strcspn(detail, "\r\n") : 0;
    return gs_error(GS_ERR_PARSE, "%s:%ld: %s%s%.*s%s", r->path, r->lineno, what,
                    detail ? " '" : "", len < 60 ? len : 60, detail ? detail : "",
                    detail ? "'" : "");
}

static const char *skip_space(const char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    return s;
}

static int at_token_end(const char *s)
{
    return *s == '\0' || isspace((unsigned char)*s);
}

/* The comment line's key=value pairs that a frame needs. */
typedef struct frame_header {
    double time, lx, ly;
    int have_lattice;
    column_use use[MAX_COLUMNS];
    int n_columns;
    int have_velo, have_radius, have_mass;
} frame_header;

/* Properties=name:type:count:...; each named column that we know becomes a column_use, the
 * rest are skipped, so files with extra per-atom data still load. */
static gs_status parse_properties(const gs_traj_reader *r, const char *v, size_t len,
                                  frame_header *h)
{
    char spec[1024];
    if (len >= sizeof spec)
        return bad(r, "Properties too long", NULL);
    memcpy(spec, v, len);
    spec[len] = '\0';
    int have_species = 0, have_pos = 0;
    h->n_columns = 0;
    char *save = NULL;
    for (char *name = strtok_r(spec, ":", &save); name; name = strtok_r(NULL, ":", &save)) {
        char *type = strtok_r(NULL, ":", &save), *count = strtok_r(NULL, ":", &save);
        char *end;
        long n = count ? strtol(count, &end, 10) : 0;
        if (!type || !count || *end || n < 1 || n > MAX_COLUMNS - h->n_columns)
            return bad(r, "malformed Properties near", name);
        column_use first = USE_SKIP;
        int want = 1, numeric = strcmp(type, "R") == 0;
        if (strcasecmp(name, "species") == 0 && strcmp(type, "S") == 0 && n == 1)
            first = USE_SPECIES, have_species = 1;
        else if (strcasecmp(name, "pos") == 0 && numeric && n >= 2)
            first = USE_X, want = 2, have_pos = 1;
        else if (strcasecmp(name, "velo") == 0 && numeric && n >= 2)
            first = USE_VX, want = 2, h->have_velo = 1;
        else if (strcasecmp(name, "radius") == 0 && numeric && n == 1)
            first = USE_RADIUS, h->have_radius = 1;
        else if (strcasecmp(name, "mass") == 0 && numeric && n == 1)
            first = USE_MASS, h->have_mass = 1;
        for (long k = 0; k < n; k++)
            h->use[h->n_columns++] = first != USE_SKIP && k < want ? first + k : USE_SKIP;
    }
    if (!have_species || !have_pos)
        return bad(r, "Properties lack species:S:1 or pos:R:2/3", NULL);
    return GS_OK;
}

static gs_status parse_header(const gs_traj_reader *r, frame_header *h)
{
    static const char default_properties[] = "species:S:1:pos:R:3";
    memset(h, 0, sizeof *h);
    int have_properties = 0;
    const char *s = r->line;
    while (*(s = skip_space(s)) && *s != '\n' && *s != '\r') {
        const char *key = s;
        while (*s && *s != '=' && !isspace((unsigned char)*s))
            s++;
        size_t key_len = (size_t)(s - key);
        if (*s != '=') {
            /* a bare flag: nothing we use; a lone control character (\v, \f) ends it too */
            if (s == key)
                s++;
            continue;
        }
        const char *v = ++s;
        size_t len;
        if (*v == '"') {
            const char *close = strchr(++v, '"');
            if (!close)
                return bad(r, "unterminated quote in the comment line", NULL);
            len = (size_t)(close - v);
            s = close + 1;
        } else {
            while (!at_token_end(s))
                s++;
            len = (size_t)(s - v);
        }
        char *end;
        if (key_len == 7 && strncasecmp(key, "Lattice", 7) == 0) {
            double cell[9];
            const char *p = v;
            for (int k = 0; k < 9; k++) {
                cell[k] = strtod(p, &end);
                if (end == p || end > v + len)
                    return bad(r, "Lattice needs 9 numbers", NULL);
                p = end;
            }
            if (!(cell[0] > 0) || !(cell[4] > 0) || !isfinite(cell[0]) || !isfinite(cell[4]))
                return bad(r, "Lattice has no positive lx and ly", NULL);
            h->lx = cell[0];
            h->ly = cell[4];
            h->have_lattice = 1;
        } else if (key_len == 4 && strncasecmp(key, "Time", 4) == 0) {
            h->time = strtod(v, &end);
            if (end != v + len || len == 0 || !isfinite(h->time))
                return bad(r, "Time is not a number", NULL);
        } else if (key_len == 10 && strncasecmp(key, "Properties", 10) == 0) {
            gs_status st = parse_properties(r, v, len, h);
            if (st)
                return st;
            have_properties = 1;
        }
    }
    if (!h->have_lattice)
        return bad(r, "comment line has no Lattice", NULL);
    if (!have_properties)
        return parse_properties(r, default_properties, sizeof default_properties - 1, h);
    return GS_OK;
}

gs_status gs_traj_reader_next(gs_traj_reader *r, gs_frame *frame, const double radius[2],
                              const double mass[2], int *got)
{
    *got = 0;
    /* Blank lines between frames (or at the end) are tolerated: some tools append one. */
    const char *s;
    do {
        if (!next_line(r)) {
            if (ferror(r->fp))
                return gs_error(GS_ERR_IO, "%s: read error", r->path);
            return GS_OK;
        }
        s = skip_space(r->line);
    } while (*s == '\n' || *s == '\r' || *s == '\0');

    char *end;
    errno = 0;
    unsigned long long n = strtoull(s, &end, 10);
    const char *rest = skip_space(end);
    if (end == s || *s == '-' || errno || (*rest != '\n' && *rest != '\r' && *rest != '\0'))
        return bad(r, "expected a particle count, got", s);
    if (n > MAX_PARTICLES)
        return bad(r, "particle count too large:", s);
    if (!next_line(r))
        return gs_error(GS_ERR_PARSE, "%s:%ld: file ends before the comment line", r->path,
                        r->lineno + 1);
    frame_header h;
    gs_status st = parse_header(r, &h);
    if (st)
        return st;
    if ((!h.have_radius && !radius) || (!h.have_mass && !mass))
        return bad(r, "no radius or mass column, and no per-species values given", NULL);
    /* Storage grows with the lines actually read: a count that the file does not back with
       particle lines costs no more memory than the lines that are there. */
    st = gs_frame_resize(frame, n < 4096 ? (size_t)n : 4096);
    if (st)
        return st;

    for (size_t i = 0; i < n; i++) {
        if (i == frame->capacity) {
            st = gs_frame_resize(frame, 2 * i < n ? 2 * i : (size_t)n);
            if (st)
                return st;
        }
        if (!next_line(r))
            return gs_error(GS_ERR_PARSE, "%s:%ld: file ends after %zu of %llu particles", r->path,
                            r->lineno + 1, i, n);
        double *dst[] = {NULL,          NULL,          frame->x + i,      frame->y + i,
                         frame->vx + i, frame->vy + i, frame->radius + i, frame->mass + i};
        if (!h.have_velo)
            frame->vx[i] = frame->vy[i] = 0;
        const char *p = r->line;
        for (int c = 0; c < h.n_columns; c++) {
            p = skip_space(p);
            if (at_token_end(p))
                return bad(r, "too few columns for the Properties", NULL);
            column_use use = h.use[c];
            if (use == USE_SKIP) {
                while (!at_token_end(p))
                    p++;
            } else if (use == USE_SPECIES) {
                char letter = (char)tolower((unsigned char)p[0]);
                if (!at_token_end(p + 1) || (letter != 'c' && letter != 'p'))
                    return bad(r, "species is not c or p:", p);
                frame->species[i] = letter == 'c' ? GS_SPECIES_C : GS_SPECIES_P;
                p++;
            } else {
                double v = strtod(p, &end);
                if (end == p || !at_token_end(end) || !isfinite(v))
                    return bad(r, "not a finite number:", p);
                /* what every consumer (render, analyze, a start from a file) needs */
                if ((use == USE_RADIUS || use == USE_MASS) && !(v > 0))
                    return bad(r, use == USE_RADIUS ? "radius is not > 0:" : "mass is not > 0:", p);
                *dst[use] = v;
                p = end;
            }
        }
        p = skip_space(p);
        if (*p != '\n' && *p != '\r' && *p != '\0')
            return bad(r, "more columns than the Properties declare:", p);
        if (!h.have_radius)
            frame->radius[i] = radius[frame->species[i]];
        if (!h.have_mass)
            frame->mass[i] = mass[frame->species[i]];
    }
    st = gs_frame_resize(frame, (size_t)n);
    if (st)
        return st;
    frame->snap.time = h.time;
    frame->snap.lx = h.lx;
    frame->snap.ly = h.ly;
    frame->snap.tray_velocity = 0;
    frame->snap.collisions = 0;
    *got = 1;
    return GS_OK;
}

struct gs_traj_writer {
    int fd;
    char *path;
    uint64_t offset;
};

gs_status gs_traj_writer_open(const char *path, uint64_t resume_at, gs_traj_writer **out)
{
    *out = NULL;
    gs_traj_writer *w = calloc(1, sizeof *w);
    if (!w || !(w->path = strdup(path))) {
        free(w);
        return gs_error(GS_ERR_NOMEM, "cannot allocate a trajectory writer");
    }
    int fresh = resume_at == UINT64_MAX;
    w->fd = open(path, O_WRONLY | O_CLOEXEC | (fresh ? O_CREAT | O_TRUNC : 0), 0666);
    gs_status s = GS_OK;
    struct stat st;
    char last = '\n';
    if (w->fd < 0)
        s = gs_error(GS_ERR_IO, "cannot %s %s: %s", fresh ? "create" : "reopen", path,
                     strerror(errno));
    else if (!fresh && fstat(w->fd, &st) != 0)
        s = gs_error(GS_ERR_IO, "cannot read %s: %s", path, strerror(errno));
    else if (!fresh && (uint64_t)st.st_size < resume_at)
        s = gs_error(GS_ERR_INVALID, "%s holds %lld bytes, fewer than the %llu to resume from",
                     path, (long long)st.st_size, (unsigned long long)resume_at);
    if (!s && !fresh && resume_at > 0) {
        int rfd = open(path, O_RDONLY | O_CLOEXEC);
        if (rfd < 0 || pread(rfd, &last, 1, (off_t)resume_at - 1) != 1)
            last = 0;
        if (rfd >= 0)
            close(rfd);
        if (last != '\n')
            s = gs_error(GS_ERR_INVALID, "%s: offset %llu is not at the end of a frame", path,
                         (unsigned long long)resume_at);
    }
    if (!s && !fresh && ftruncate(w->fd, (off_t)resume_at) != 0)
        s = gs_error(GS_ERR_IO, "cannot cut %s to %llu bytes: %s", path,
                     (unsigned long long)resume_at, strerror(errno));
    if (s) {
        if (w->fd >= 0)
            close(w->fd);
        free(w->path);
        free(w);
        return s;
    }
    w->offset = fresh ? 0 : resume_at;
    *out = w;
    return GS_OK;
}

gs_status gs_traj_writer_frame(gs_traj_writer *w, const gs_snapshot *snap)
{
    char *text = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&text, &len);
    if (!mem)
        return gs_error(GS_ERR_NOMEM, "cannot format a frame of %s", w->path);
    gs_status s = gs_traj_write_frame(mem, snap);
    if (fclose(mem) != 0 && !s)
        s = gs_error(GS_ERR_NOMEM, "cannot format a frame of %s", w->path);
    for (size_t done = 0; !s && done < len;) {
        ssize_t n = pwrite(w->fd, text + done, len - done, (off_t)(w->offset + done));
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            int err = n < 0 ? errno : ENOSPC;
            /* a frame is whole or absent: what part of it reached the file goes again */
            if (ftruncate(w->fd, (off_t)w->offset) != 0) {
            }
            s = gs_error(GS_ERR_IO, "cannot write to %s: %s", w->path, strerror(err));
            break;
        }
        done += (size_t)n;
    }
    if (!s)
        w->offset += len;
    free(text);
    return s;
}

uint64_t gs_traj_writer_offset(const gs_traj_writer *w)
{
    return w->offset;
}

gs_status gs_traj_writer_sync(gs_traj_writer *w)
{
    if (fsync(w->fd) != 0)
        return gs_error(GS_ERR_IO, "cannot write to %s: %s", w->path, strerror(errno));
    return GS_OK;
}

gs_status gs_traj_writer_close(gs_traj_writer *w)
{
    if (!w)
        return GS_OK;
    gs_status s = GS_OK;
    if (close(w->fd) != 0)
        s = gs_error(GS_ERR_IO, "cannot write to %s: %s", w->path, strerror(errno));
    free(w->path);
    free(w);
    return s;
}
