/* The tagged checkpoint container (format in include/granseg/checkpoint.h). */
#include "granseg/checkpoint.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "granseg/atomic_file.h"
#include "granseg/fs_util.h"

static const unsigned char magic[8] = {'G', 'S', 'C', 'K', 'P', 'T', '\r', '\n'};
/* The first eight bytes of the format before this one (the runner's marks, native order): such
   a file gets its own message rather than "not a checkpoint". */
static const uint64_t old_magics[] = {0x4753525531ull, 0x4753525532ull};

enum { HEAD = 16, SECTION_HEAD = GS_CHECKPOINT_NAME_MAX + 8, TRAILER = 4 };

static void put_u32(unsigned char *p, uint32_t v)
{
    for (int k = 0; k < 4; k++)
        p[k] = (unsigned char)(v >> (8 * k));
}

static void put_u64(unsigned char *p, uint64_t v)
{
    for (int k = 0; k < 8; k++)
        p[k] = (unsigned char)(v >> (8 * k));
}

static uint32_t get_u32(const unsigned char *p)
{
    uint32_t v = 0;
    for (int k = 3; k >= 0; k--)
        v = v << 8 | p[k];
    return v;
}

static uint64_t get_u64(const unsigned char *p)
{
    uint64_t v = 0;
    for (int k = 7; k >= 0; k--)
        v = v << 8 | p[k];
    return v;
}

/* zlib's crc32 takes a uInt length: long buffers go in pieces. */
static uint32_t crc_of(uint32_t crc, const unsigned char *p, size_t n)
{
    while (n > 0) {
        uInt piece = n > (1u << 30) ? 1u << 30 : (uInt)n;
        crc = (uint32_t)crc32(crc, p, piece);
        p += piece;
        n -= piece;
    }
    return crc;
}

static int valid_name(const char *name)
{
    size_t len = strlen(name);
    if (len == 0 || len > GS_CHECKPOINT_NAME_MAX)
        return 0;
    for (size_t i = 0; i < len; i++)
        if (!((name[i] >= 'a' && name[i] <= 'z') || name[i] == '_'))
            return 0;
    return 1;
}

gs_status gs_checkpoint_write(const char *path, const gs_checkpoint_section *sections, size_t n)
{
    if (n > GS_CHECKPOINT_MAX_SECTIONS)
        return gs_error(GS_ERR_INVALID, "%s: %zu checkpoint sections, at most %d", path, n,
                        GS_CHECKPOINT_MAX_SECTIONS);
    for (size_t i = 0; i < n; i++)
        if (!valid_name(sections[i].name))
            return gs_error(GS_ERR_INVALID, "%s: bad checkpoint section name '%s'", path,
                            sections[i].name);
    gs_atomic_file *f;
    gs_status s = gs_atomic_open(path, &f);
    if (s)
        return s;
    FILE *out = gs_atomic_stream(f);
    unsigned char head[HEAD];
    memcpy(head, magic, sizeof magic);
    put_u32(head + 8, GS_CHECKPOINT_VERSION);
    put_u32(head + 12, (uint32_t)n);
    uint32_t crc = crc_of((uint32_t)crc32(0, Z_NULL, 0), head, sizeof head);
    int ok = fwrite(head, sizeof head, 1, out) == 1;
    for (size_t i = 0; ok && i < n; i++) {
        unsigned char sh[SECTION_HEAD] = {0};
        memcpy(sh, sections[i].name, strlen(sections[i].name));
        put_u64(sh + GS_CHECKPOINT_NAME_MAX, (uint64_t)sections[i].size);
        crc = crc_of(crc, sh, sizeof sh);
        crc = crc_of(crc, sections[i].data, sections[i].size);
        ok = fwrite(sh, sizeof sh, 1, out) == 1 &&
             (sections[i].size == 0 || fwrite(sections[i].data, sections[i].size, 1, out) == 1);
    }
    unsigned char tail[TRAILER];
    put_u32(tail, crc);
    ok = ok && fwrite(tail, sizeof tail, 1, out) == 1;
    if (!ok) {
        s = gs_error(GS_ERR_IO, "cannot write %s: %s", path, strerror(errno));
        gs_atomic_abort(f);
        return s;
    }
    return gs_atomic_commit(f);
}

gs_status gs_checkpoint_parse(const char *what, const void *data, size_t size, gs_checkpoint *out)
{
    memset(out, 0, sizeof *out);
    const unsigned char *b = data;
    if (size >= 8) {
        uint64_t first;
        memcpy(&first, b, sizeof first);
        for (size_t k = 0; k < sizeof old_magics / sizeof old_magics[0]; k++)
            if (first == old_magics[k])
                return gs_error(GS_ERR_PARSE,
                                "%s was written by an older granseg, in a format without a "
                                "checksum that cannot be verified; start the run again "
                                "(granseg run PRESET --force)",
                                what);
    }
    if (size < HEAD + TRAILER || memcmp(b, magic, sizeof magic) != 0)
        return gs_error(GS_ERR_PARSE, "%s is not a granseg checkpoint (%zu bytes, no '%s' magic)",
                        what, size, "GSCKPT");
    uint32_t version = get_u32(b + 8);
    if (version != GS_CHECKPOINT_VERSION)
        return gs_error(GS_ERR_PARSE,
                        "%s has checkpoint format version %u; this granseg reads version %u", what,
                        version, GS_CHECKPOINT_VERSION);
    uint32_t stored = get_u32(b + size - TRAILER);
    uint32_t crc = crc_of((uint32_t)crc32(0, Z_NULL, 0), b, size - TRAILER);
    if (crc != stored)
        return gs_error(GS_ERR_PARSE,
                        "%s fails its checksum (CRC-32 %08x, the file says %08x): it is damaged "
                        "or cut short",
                        what, (unsigned)crc, (unsigned)stored);
    uint32_t n = get_u32(b + 12);
    if (n > GS_CHECKPOINT_MAX_SECTIONS)
        return gs_error(GS_ERR_PARSE, "%s: %u sections, at most %d", what, n,
                        GS_CHECKPOINT_MAX_SECTIONS);
    size_t at = HEAD, end = size - TRAILER;
    for (uint32_t i = 0; i < n; i++) {
        if (end - at < SECTION_HEAD)
            return gs_error(GS_ERR_PARSE, "%s: section %u of %u is cut short", what, i + 1, n);
        gs_checkpoint_section *sec = &out->sections[i];
        memcpy(sec->name, b + at, GS_CHECKPOINT_NAME_MAX);
        sec->name[GS_CHECKPOINT_NAME_MAX] = '\0';
        for (size_t k = strlen(sec->name); k < GS_CHECKPOINT_NAME_MAX; k++)
            if (b[at + k] != 0)
                return gs_error(GS_ERR_PARSE, "%s: section %u has a malformed name", what, i + 1);
        if (!valid_name(sec->name))
            return gs_error(GS_ERR_PARSE, "%s: section %u has a malformed name", what, i + 1);
        for (uint32_t k = 0; k < i; k++)
            if (strcmp(out->sections[k].name, sec->name) == 0)
                return gs_error(GS_ERR_PARSE, "%s: section '%s' appears twice", what, sec->name);
        uint64_t len = get_u64(b + at + GS_CHECKPOINT_NAME_MAX);
        at += SECTION_HEAD;
        if (len > end - at)
            return gs_error(GS_ERR_PARSE, "%s: section '%s' claims %llu bytes, %zu remain", what,
                            sec->name, (unsigned long long)len, end - at);
        sec->data = b + at;
        sec->size = (size_t)len;
        at += (size_t)len;
    }
    if (at != end)
        return gs_error(GS_ERR_PARSE, "%s: %zu bytes after the last section", what, end - at);
    out->n_sections = n;
    return GS_OK;
}

gs_status gs_checkpoint_read(const char *path, uint64_t max_bytes, gs_checkpoint *out)
{
    memset(out, 0, sizeof *out);
    FILE *f;
    uint64_t file_size;
    gs_status s = gs_fs_open_input(path, NULL, max_bytes, &f, &file_size);
    if (s)
        return s;
    size_t size = (size_t)file_size;
    unsigned char *bytes = malloc(size ? size : 1);
    if (!bytes) {
        fclose(f);
        return gs_error(GS_ERR_NOMEM, "cannot allocate %zu bytes for %s", size, path);
    }
    size_t got = size ? fread(bytes, 1, size, f) : 0;
    int err = ferror(f) ? errno : 0;
    fclose(f);
    if (got != size) {
        free(bytes);
        return gs_error(GS_ERR_IO, "cannot read %s: %s", path, err ? strerror(err) : "cut short");
    }
    s = gs_checkpoint_parse(path, bytes, size, out);
    if (s) {
        free(bytes);
        return s;
    }
    out->bytes = bytes;
    out->size = size;
    return GS_OK;
}

const gs_checkpoint_section *gs_checkpoint_find(const gs_checkpoint *ck, const char *name)
{
    for (size_t i = 0; i < ck->n_sections; i++)
        if (strcmp(ck->sections[i].name, name) == 0)
            return &ck->sections[i];
    return NULL;
}

void gs_checkpoint_free(gs_checkpoint *ck)
{
    free(ck->bytes);
    memset(ck, 0, sizeof *ck);
}
