/* Manifests (granseg/manifest.h). SHA-256 (nettle) rather than a CRC: a manifest is there to
   catch a product changed by anything, a partial copy or an editor included, and its own last
   line makes the marker self-checking, so that a manifest cut at a line boundary is not taken
   for one that lists fewer files. */
#include "granseg/manifest.h"

#include <dirent.h>
#include <errno.h>
#include <inttypes.h>
#include <nettle/sha2.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "granseg/atomic_file.h"
#include "granseg/fs_util.h"
#include "granseg/path.h"

#define HEADER "granseg manifest 1\n"
#define BARE "finished\n"

static void hex_of(struct sha256_ctx *ctx, char hex[65])
{
    uint8_t digest[SHA256_DIGEST_SIZE];
    sha256_digest(ctx, sizeof digest, digest);
    for (size_t i = 0; i < sizeof digest; i++)
        snprintf(hex + 2 * i, 3, "%02x", digest[i]);
}

static int left_out(const char *name, const char *marker, int top)
{
    return (top && strcmp(name, marker) == 0) || strcmp(name, ".granseg.lock") == 0 ||
           strcmp(name, "checkpoint.bin") == 0 || gs_fs_is_temporary(name, NULL, 0);
}

typedef struct name_list {
    char **names;
    size_t n, cap;
} name_list;

static gs_status add_name(name_list *l, const char *name)
{
    if (l->n == l->cap) {
        size_t cap = l->cap ? 2 * l->cap : 32;
        char **names = realloc(l->names, cap * sizeof *names);
        if (!names)
            return gs_error(GS_ERR_NOMEM, "manifest: cannot allocate %zu names", cap);
        l->names = names;
        l->cap = cap;
    }
    if (!(l->names[l->n] = strdup(name)))
        return gs_error(GS_ERR_NOMEM, "manifest: cannot allocate a name");
    l->n++;
    return GS_OK;
}

/* The regular files under dir/rel (rel "" for dir itself), as names relative to dir. */
static gs_status list_files(const char *dir, const char *rel, const char *marker, name_list *l)
{
    char path[PATH_MAX];
    gs_status s = rel[0] ? gs_path_join(path, sizeof path, dir, rel)
                         : gs_path_format(path, sizeof path, "%s", dir);
    if (s)
        return s;
    DIR *d = opendir(path);
    if (!d)
        return gs_error(GS_ERR_IO, "%s: %s", path, strerror(errno));
    struct dirent *e;
    while (!s && (e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0 ||
            left_out(e->d_name, marker, !rel[0]))
            continue;
        char sub[PATH_MAX], full[PATH_MAX];
        s = rel[0] ? gs_path_join(sub, sizeof sub, rel, e->d_name)
                   : gs_path_format(sub, sizeof sub, "%s", e->d_name);
        if (!s)
            s = gs_path_join(full, sizeof full, dir, sub);
        struct stat st;
        if (s)
            break;
        if (lstat(full, &st) != 0)
            s = gs_error(GS_ERR_IO, "%s: %s", full, strerror(errno));
        else if (S_ISDIR(st.st_mode))
            s = list_files(dir, sub, marker, l);
        else if (S_ISREG(st.st_mode))
            s = add_name(l, sub);
    }
    closedir(d);
    return s;
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Reads `path` through SHA-256, handing each block to `sink` (NULL: none). */
typedef gs_status (*block_sink)(void *ctx, const char *data, size_t size);

static gs_status digest_file(const char *path, uint64_t *size, char hex[65], block_sink sink,
                             void *ctx)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return gs_error(GS_ERR_IO, "%s: %s", path, strerror(errno));
    struct sha256_ctx sha;
    sha256_init(&sha);
    char buf[65536];
    size_t got;
    uint64_t total = 0;
    gs_status s = GS_OK;
    while (!s && (got = fread(buf, 1, sizeof buf, f)) > 0) {
        sha256_update(&sha, got, (const uint8_t *)buf);
        total += got;
        if (sink)
            s = sink(ctx, buf, got);
    }
    if (!s && ferror(f))
        s = gs_error(GS_ERR_IO, "%s: read error", path);
    fclose(f);
    hex_of(&sha, hex);
    *size = total;
    return s;
}

gs_status gs_manifest_write(const char *dir, const char *marker)
{
    name_list l = {0};
    gs_status s = list_files(dir, "", marker, &l);
    if (!s)
        qsort(l.names, l.n, sizeof *l.names, by_name);
    char *text = NULL;
    size_t len = 0;
    FILE *out = s ? NULL : open_memstream(&text, &len);
    if (!s && !out)
        s = gs_error(GS_ERR_NOMEM, "manifest: cannot allocate %s's", dir);
    if (out)
        fputs(HEADER, out);
    for (size_t i = 0; !s && i < l.n; i++) {
        char path[PATH_MAX], hex[65];
        uint64_t size;
        s = gs_path_join(path, sizeof path, dir, l.names[i]);
        if (!s)
            s = digest_file(path, &size, hex, NULL, NULL);
        if (!s)
            fprintf(out, "%s %" PRIu64 " %s\n", l.names[i], size, hex);
    }
    if (out && fclose(out) != 0 && !s)
        s = gs_error(GS_ERR_NOMEM, "manifest: cannot allocate %s's", dir);
    char *all = NULL;
    if (!s) {
        struct sha256_ctx sha;
        char hex[65];
        sha256_init(&sha);
        sha256_update(&sha, len, (const uint8_t *)text);
        hex_of(&sha, hex);
        size_t size = len + 96;
        all = malloc(size);
        if (!all)
            s = gs_error(GS_ERR_NOMEM, "manifest: cannot allocate %s's", dir);
        else
            len = (size_t)snprintf(all, size, "%send %zu %s\n", text, l.n, hex);
    }
    char path[PATH_MAX];
    if (!s)
        s = gs_path_join(path, sizeof path, dir, marker);
    if (!s)
        s = gs_write_file_atomic(path, all, len);
    for (size_t i = 0; i < l.n; i++)
        free(l.names[i]);
    free(l.names);
    free(text);
    free(all);
    return s;
}

void gs_manifest_free(gs_manifest *m)
{
    for (size_t i = 0; m->entries && i < m->n; i++)
        free(m->entries[i].name);
    free(m->entries);
    m->entries = NULL;
    m->n = 0;
    m->kind = GS_MANIFEST_NONE;
}

static int is_hex64(const char *s, size_t len)
{
    if (len != 64)
        return 0;
    for (size_t i = 0; i < len; i++)
        if (!((s[i] >= '0' && s[i] <= '9') || (s[i] >= 'a' && s[i] <= 'f')))
            return 0;
    return 1;
}

/* One "NAME SIZE SHA256" line (without its newline) into `e`; 0 when it is not one. */
static int parse_entry(const char *line, size_t len, gs_manifest_entry *e)
{
    const char *sp2 = len > 66 ? line + len - 65 : NULL;
    if (!sp2 || *sp2 != ' ' || !is_hex64(sp2 + 1, 64))
        return 0;
    const char *sp1 = sp2;
    while (sp1 > line && sp1[-1] != ' ')
        sp1--;
    if (sp1 == line || sp1 == sp2 || sp1 - line < 2)
        return 0;
    uint64_t size = 0;
    for (const char *c = sp1; c < sp2; c++) {
        if (*c < '0' || *c > '9' || size > UINT64_MAX / 10)
            return 0;
        size = size * 10 + (uint64_t)(*c - '0');
    }
    size_t nlen = (size_t)(sp1 - 1 - line);
    e->name = malloc(nlen + 1);
    if (!e->name)
        return 0;
    memcpy(e->name, line, nlen);
    e->name[nlen] = 0;
    e->size = size;
    memcpy(e->sha256, sp2 + 1, 64);
    e->sha256[64] = 0;
    return 1;
}

static gs_status parse(gs_manifest *m, const char *text, size_t len)
{
    const char *why = "no manifest header";
    size_t hl = strlen(HEADER);
    if (len < hl || memcmp(text, HEADER, hl) != 0)
        goto bad;
    const char *line = text + hl, *end = text + len;
    size_t cap = 0;
    why = "no end line";
    while (line < end) {
        const char *nl = memchr(line, '\n', (size_t)(end - line));
        if (!nl)
            goto bad;
        size_t ll = (size_t)(nl - line);
        if (ll > 4 && strncmp(line, "end ", 4) == 0) {
            why = "its end line does not match the lines above";
            char count[32], hex[65];
            const char *sp = memchr(line + 4, ' ', ll - 4);
            if (!sp || nl + 1 != end || (size_t)(sp - line - 4) >= sizeof count ||
                !is_hex64(sp + 1, (size_t)(nl - sp - 1)))
                goto bad;
            snprintf(count, sizeof count, "%.*s", (int)(sp - line - 4), line + 4);
            char *stop;
            unsigned long long n = strtoull(count, &stop, 10);
            struct sha256_ctx sha;
            sha256_init(&sha);
            sha256_update(&sha, (size_t)(line - text), (const uint8_t *)text);
            hex_of(&sha, hex);
            if (*stop || !count[0] || n != m->n || memcmp(hex, sp + 1, 64) != 0)
                goto bad;
            for (size_t i = 1; i < m->n; i++)
                if (strcmp(m->entries[i - 1].name, m->entries[i].name) >= 0)
                    goto bad;
            m->kind = GS_MANIFEST_FOUND;
            return GS_OK;
        }
        if (m->n == cap) {
            cap = cap ? 2 * cap : 32;
            gs_manifest_entry *e = realloc(m->entries, cap * sizeof *e);
            if (!e) {
                gs_manifest_free(m);
                return gs_error(GS_ERR_NOMEM, "%s: cannot allocate its entries", m->path);
            }
            m->entries = e;
        }
        why = "a line is not NAME SIZE SHA256";
        if (!parse_entry(line, ll, &m->entries[m->n]))
            goto bad;
        m->n++;
        line = nl + 1;
    }
bad:
    gs_manifest_free(m);
    return gs_error(GS_ERR_PARSE, "%s: not a whole manifest (%s): the marker was cut or edited",
                    m->path, why);
}

gs_status gs_manifest_read(const char *dir, const char *marker, gs_manifest *m)
{
    memset(m, 0, sizeof *m);
    gs_status s = gs_path_join(m->path, sizeof m->path, dir, marker);
    if (s)
        return s;
    /* no marker: not finished; any other marker is read only if it is a regular file */
    struct stat st;
    if (stat(m->path, &st) != 0 && errno == ENOENT)
        return GS_OK;
    FILE *f;
    s = gs_fs_open_input(m->path, NULL, GS_FS_INI_MAX_BYTES, &f, NULL);
    if (s)
        return s;
    char *text = NULL;
    size_t len = 0, cap = 0, got;
    do {
        if (len + 4096 > cap) {
            cap = 2 * (len + 4096);
            char *t = realloc(text, cap);
            if (!t) {
                free(text);
                fclose(f);
                return gs_error(GS_ERR_NOMEM, "%s: cannot allocate", m->path);
            }
            text = t;
        }
        got = fread(text + len, 1, 4096, f);
        len += got;
    } while (got == 4096);
    int bad = ferror(f);
    fclose(f);
    if (bad)
        s = gs_error(GS_ERR_IO, "%s: read error", m->path);
    else if (len == strlen(BARE) && memcmp(text, BARE, len) == 0)
        m->kind = GS_MANIFEST_BARE;
    else
        s = parse(m, text, len);
    free(text);
    return s;
}

const gs_manifest_entry *gs_manifest_find(const gs_manifest *m, const char *name)
{
    for (size_t i = 0; i < m->n; i++)
        if (strcmp(m->entries[i].name, name) == 0)
            return &m->entries[i];
    return NULL;
}

/* Whether a file read as (size, hex) is its entry; else the error naming it. */
static gs_status compare(const gs_manifest *m, const gs_manifest_entry *e, const char *path,
                         uint64_t size, const char *hex)
{
    if (size != e->size)
        return gs_error(GS_ERR_INVALID,
                        "%s: %" PRIu64 " bytes, %s records %" PRIu64
                        ": the file changed after it was recorded",
                        path, size, m->path, e->size);
    if (strcmp(hex, e->sha256) != 0)
        return gs_error(GS_ERR_INVALID,
                        "%s: its SHA-256 digest is not the one %s records: the file changed "
                        "after it was recorded",
                        path, m->path);
    return GS_OK;
}

/* Whether dir/e->name is a regular file; else the error naming it. */
static gs_status regular(const char *dir, const gs_manifest *m, const gs_manifest_entry *e,
                         char *path, size_t size)
{
    gs_status s = gs_path_join(path, size, dir, e->name);
    struct stat st;
    if (s)
        return s;
    if (lstat(path, &st) != 0)
        return gs_error(GS_ERR_INVALID, "%s: %s; %s records it (%" PRIu64 " bytes)", path,
                        strerror(errno), m->path, e->size);
    if (!S_ISREG(st.st_mode))
        return gs_error(GS_ERR_INVALID, "%s: not a regular file; %s records one", path, m->path);
    return GS_OK;
}

gs_status gs_manifest_check(const char *dir, const gs_manifest *m, unsigned char *bad)
{
    gs_status first = GS_OK;
    char why[1500] = "";
    for (size_t i = 0; i < m->n && (bad || !first); i++) {
        const gs_manifest_entry *e = &m->entries[i];
        char path[PATH_MAX], hex[65];
        uint64_t size;
        gs_status s = regular(dir, m, e, path, sizeof path);
        if (!s)
            s = digest_file(path, &size, hex, NULL, NULL);
        if (!s)
            s = compare(m, e, path, size, hex);
        if (s && bad)
            bad[i] = 1;
        if (s && !first) {
            first = s;
            snprintf(why, sizeof why, "%s", gs_last_error());
        }
    }
    return first ? gs_error(first, "%s", why) : GS_OK;
}

static gs_status to_stream(void *ctx, const char *data, size_t size)
{
    return fwrite(data, 1, size, (FILE *)ctx) == size
               ? GS_OK
               : gs_error(GS_ERR_IO, "write error: %s", strerror(errno));
}

gs_status gs_manifest_copy(const char *dir, const gs_manifest *m, const gs_manifest_entry *e,
                           const char *to)
{
    char path[PATH_MAX], hex[65];
    uint64_t size;
    gs_status s = regular(dir, m, e, path, sizeof path);
    gs_atomic_file *f = NULL;
    if (!s)
        s = gs_atomic_open(to, &f);
    if (!s)
        s = digest_file(path, &size, hex, to_stream, gs_atomic_stream(f));
    if (!s)
        s = compare(m, e, path, size, hex);
    if (s) {
        gs_atomic_abort(f);
        return s;
    }
    return gs_atomic_commit(f);
}

typedef struct buffer {
    char *data;
    size_t size, cap;
} buffer;

static gs_status to_buffer(void *ctx, const char *data, size_t size)
{
    buffer *b = ctx;
    if (b->size + size + 1 > b->cap) {
        size_t cap = 2 * (b->size + size + 1);
        char *d = realloc(b->data, cap);
        if (!d)
            return gs_error(GS_ERR_NOMEM, "cannot allocate %zu bytes", cap);
        b->data = d;
        b->cap = cap;
    }
    memcpy(b->data + b->size, data, size);
    b->size += size;
    return GS_OK;
}

gs_status gs_manifest_load(const char *dir, const gs_manifest *m, const gs_manifest_entry *e,
                           char **text, size_t *size)
{
    char path[PATH_MAX], hex[65];
    uint64_t got;
    buffer b = {0};
    gs_status s = regular(dir, m, e, path, sizeof path);
    if (!s)
        s = to_buffer(&b, "", 0);
    if (!s)
        s = digest_file(path, &got, hex, to_buffer, &b);
    if (!s)
        s = compare(m, e, path, got, hex);
    if (s) {
        free(b.data);
        return s;
    }
    b.data[b.size] = 0;
    *text = b.data;
    *size = b.size;
    return GS_OK;
}
