#include "granseg/csv.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "granseg/fs_util.h"

/* Room for one cell: %.17g needs at most 24 characters, %.0f of DBL_MAX 309. */
#define CELL_MAX 320

struct gs_csv {
    FILE *fp;
    char *path;
    size_t n;
    int *integer;
    char *row; /* n * CELL_MAX bytes, reused for every row */
    uint64_t offset;
    int failed;
    int err; /* errno of the first failure */
};

static char *header_text(const gs_csv_column *columns, size_t n)
{
    size_t len = 1;
    for (size_t c = 0; c < n; c++)
        len += strlen(columns[c].name) + 1;
    char *text = malloc(len);
    if (!text)
        return NULL;
    size_t used = 0;
    for (size_t c = 0; c < n; c++)
        used += (size_t)sprintf(text + used, "%s%s", c ? "," : "", columns[c].name);
    strcpy(text + used, "\n");
    return text;
}

static gs_status check_columns(const char *path, const gs_csv_column *columns, size_t n)
{
    if (n == 0)
        return gs_error(GS_ERR_INVALID, "%s: a CSV needs at least one column", path);
    for (size_t c = 0; c < n; c++)
        if (!columns[c].name[0] || strpbrk(columns[c].name, ",\"\r\n"))
            return gs_error(GS_ERR_INVALID, "%s: column name '%s' is empty or needs quoting", path,
                            columns[c].name);
    return GS_OK;
}

static void csv_free(gs_csv *csv)
{
    if (csv->fp)
        fclose(csv->fp);
    free(csv->path);
    free(csv->integer);
    free(csv->row);
    free(csv);
}

/* Rows reach the file whole or not at all: each goes in one positioned write at the end of
   the last whole row, and a write that fails part-way (a full disk) is cut back, so that the
   file always ends on a complete row. The error names the file and the system's reason. */
static gs_status write_at(gs_csv *csv, const char *text, size_t len)
{
    int fd = fileno(csv->fp);
    for (size_t done = 0; done < len;) {
        ssize_t n = pwrite(fd, text + done, len - done, (off_t)(csv->offset + done));
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            csv->err = n < 0 ? errno : ENOSPC;
            csv->failed = 1;
            if (ftruncate(fd, (off_t)csv->offset) != 0) {
                /* the message below already says the file is unusable */
            }
            return gs_error(GS_ERR_IO, "cannot write to %s: %s", csv->path, strerror(csv->err));
        }
        done += (size_t)n;
    }
    csv->offset += len;
    return GS_OK;
}

/* Everything but the stream itself; the caller opens that. */
static gs_status csv_new(const char *path, const gs_csv_column *columns, size_t n, gs_csv **out)
{
    gs_status s = check_columns(path, columns, n);
    if (s)
        return s;
    gs_csv *csv = calloc(1, sizeof *csv);
    if (csv) {
        csv->n = n;
        csv->path = strdup(path);
        csv->integer = calloc(n, sizeof *csv->integer);
        csv->row = malloc(n * CELL_MAX + 2);
    }
    if (!csv || !csv->path || !csv->integer || !csv->row) {
        if (csv)
            csv_free(csv);
        return gs_error(GS_ERR_NOMEM, "cannot allocate a CSV writer for %s", path);
    }
    for (size_t c = 0; c < n; c++)
        csv->integer[c] = columns[c].integer;
    *out = csv;
    return GS_OK;
}

gs_status gs_csv_open(const char *path, const gs_csv_column *columns, size_t n, gs_csv **out)
{
    *out = NULL;
    gs_csv *csv;
    gs_status s = csv_new(path, columns, n, &csv);
    if (s)
        return s;
    char *header = header_text(columns, n);
    csv->fp = fopen(path, "w");
    if (!header || !csv->fp) {
        s = header ? gs_error(GS_ERR_IO, "cannot create %s: %s", path, strerror(errno))
                   : gs_error(GS_ERR_NOMEM, "cannot allocate a CSV header");
        free(header);
        csv_free(csv);
        return s;
    }
    size_t len = strlen(header);
    s = write_at(csv, header, len);
    free(header);
    if (s) {
        csv_free(csv);
        unlink(path); /* not even a header: nothing that looks like a table stays */
        return s;
    }
    *out = csv;
    return GS_OK;
}

gs_status gs_csv_reopen_at(const char *path, const gs_csv_column *columns, size_t n,
                           uint64_t offset, gs_csv **out)
{
    *out = NULL;
    gs_csv *csv;
    gs_status s = csv_new(path, columns, n, &csv);
    if (s)
        return s;
    char *header = header_text(columns, n), *line = NULL;
    size_t cap = 0;
    struct stat st;
    csv->fp = fopen(path, "r+");
    if (!header) {
        s = gs_error(GS_ERR_NOMEM, "cannot allocate a CSV header");
    } else if (!csv->fp || fstat(fileno(csv->fp), &st) != 0) {
        s = gs_error(GS_ERR_IO, "cannot reopen %s: %s", path, strerror(errno));
    } else if ((uint64_t)st.st_size < offset) {
        s = gs_error(GS_ERR_IO, "%s holds %lld bytes, fewer than the %llu to resume from", path,
                     (long long)st.st_size, (unsigned long long)offset);
    } else if (getline(&line, &cap, csv->fp) < 0 || strcmp(line, header) != 0) {
        s = gs_error(GS_ERR_INVALID, "%s: header row does not match the columns %.*s", path,
                     (int)strcspn(header, "\n"), header);
    } else if (offset < strlen(header)) {
        s = gs_error(GS_ERR_INVALID, "%s: offset %llu is inside the header", path,
                     (unsigned long long)offset);
    } else {
        /* A checkpoint's offset is always just after a row's newline; anything else means
         * the number belongs to another file. */
        char last = 0;
        if (pread(fileno(csv->fp), &last, 1, (off_t)offset - 1) != 1 || last != '\n')
            s = gs_error(GS_ERR_INVALID, "%s: offset %llu is not at the end of a row", path,
                         (unsigned long long)offset);
        else if (ftruncate(fileno(csv->fp), (off_t)offset) != 0 ||
                 fseeko(csv->fp, (off_t)offset, SEEK_SET) != 0)
            s = gs_error(GS_ERR_IO, "cannot cut %s to %llu bytes: %s", path,
                         (unsigned long long)offset, strerror(errno));
    }
    free(line);
    free(header);
    if (s) {
        csv_free(csv);
        return s;
    }
    csv->offset = offset;
    *out = csv;
    return GS_OK;
}

gs_status gs_csv_row(gs_csv *csv, const double *values)
{
    size_t used = 0;
    for (size_t c = 0; c < csv->n; c++) {
        if (c)
            csv->row[used++] = ',';
        double v = values[c];
        if (isnan(v))
            continue;
        /* %.0f prints every integral double exactly, beyond 2^63 included. */
        used += (size_t)snprintf(csv->row + used, CELL_MAX, csv->integer[c] ? "%.0f" : "%.17g", v);
    }
    csv->row[used++] = '\n';
    if (csv->failed)
        return gs_error(GS_ERR_IO, "cannot write to %s: %s", csv->path,
                        strerror(csv->err ? csv->err : EIO));
    return write_at(csv, csv->row, used);
}

uint64_t gs_csv_offset(const gs_csv *csv)
{
    return csv->offset;
}

gs_status gs_csv_sync(gs_csv *csv)
{
    if (!csv->failed && fsync(fileno(csv->fp)) != 0) {
        csv->failed = 1;
        csv->err = errno;
    }
    if (csv->failed)
        return gs_error(GS_ERR_IO, "cannot write to %s: %s", csv->path,
                        strerror(csv->err ? csv->err : EIO));
    return GS_OK;
}

gs_status gs_csv_close(gs_csv *csv)
{
    if (!csv)
        return GS_OK;
    int ok = !csv->failed;
    if (fclose(csv->fp) != 0 && ok) {
        ok = 0;
        csv->err = errno;
    }
    csv->fp = NULL;
    gs_status s = ok ? GS_OK
                     : gs_error(GS_ERR_IO, "cannot write to %s: %s", csv->path,
                                strerror(csv->err ? csv->err : EIO));
    csv_free(csv);
    return s;
}

/* ---- reading ----------------------------------------------------------------------------- */

void gs_csv_table_free(gs_csv_table *t)
{
    for (size_t c = 0; c < t->n_columns; c++) {
        if (t->names)
            free(t->names[c]);
        if (t->columns)
            free(t->columns[c]);
    }
    free(t->names);
    free(t->columns);
    memset(t, 0, sizeof *t);
}

const double *gs_csv_table_column(const gs_csv_table *t, const char *name)
{
    for (size_t c = 0; c < t->n_columns; c++)
        if (strcmp(t->names[c], name) == 0)
            return t->columns[c];
    return NULL;
}

static void chomp(char *line)
{
    line[strcspn(line, "\r\n")] = '\0';
}

static gs_status read_header(char *line, gs_csv_table *t)
{
    chomp(line);
    size_t n = 1;
    for (const char *s = line; *s; s++)
        n += *s == ',';
    t->names = calloc(n, sizeof *t->names);
    t->columns = calloc(n, sizeof *t->columns);
    if (!t->names || !t->columns)
        return gs_error(GS_ERR_NOMEM, "cannot allocate %zu CSV columns", n);
    t->n_columns = n;
    char *s = line;
    for (size_t c = 0; c < n; c++) {
        size_t len = strcspn(s, ",");
        if (!(t->names[c] = strndup(s, len)))
            return gs_error(GS_ERR_NOMEM, "cannot allocate a CSV column name");
        s += len + (s[len] == ',');
    }
    return GS_OK;
}

static gs_status grow_columns(gs_csv_table *t, size_t *capacity)
{
    size_t cap = *capacity ? 2 * *capacity : 256;
    for (size_t c = 0; c < t->n_columns; c++) {
        double *p = realloc(t->columns[c], cap * sizeof *p);
        if (!p)
            return gs_error(GS_ERR_NOMEM, "cannot grow CSV columns to %zu rows", cap);
        t->columns[c] = p;
    }
    *capacity = cap;
    return GS_OK;
}

static gs_status read_row(const char *path, long lineno, char *line, gs_csv_table *t)
{
    chomp(line);
    char *s = line;
    for (size_t c = 0; c < t->n_columns; c++) {
        size_t len = strcspn(s, ",");
        int last = s[len] == '\0';
        if (last != (c + 1 == t->n_columns))
            return gs_error(GS_ERR_PARSE, "%s:%ld: %s cells, expected %zu", path, lineno,
                            last ? "fewer" : "more", t->n_columns);
        s[len] = '\0';
        char *cell = s, *end;
        while (*cell == ' ')
            cell++;
        double v = NAN;
        if (*cell) {
            v = strtod(cell, &end);
            while (*end == ' ')
                end++;
            if (end == cell || *end)
                return gs_error(GS_ERR_PARSE, "%s:%ld: column %zu (%s): '%s' is not a number", path,
                                lineno, c + 1, t->names[c], cell);
        }
        t->columns[c][t->n_rows] = v;
        s += len + 1;
    }
    t->n_rows++;
    return GS_OK;
}

gs_status gs_csv_read(const char *path, gs_csv_table *t)
{
    memset(t, 0, sizeof *t);
    FILE *f;
    gs_status opened = gs_fs_open_input(path, NULL, 0, &f, NULL);
    if (opened)
        return opened;
    char *line = NULL;
    size_t cap = 0, capacity = 0;
    long lineno = 0;
    gs_status s = GS_OK;
    while (!s && getline(&line, &cap, f) >= 0) {
        lineno++;
        if (lineno == 1) {
            s = read_header(line, t);
            continue;
        }
        if (line[strspn(line, " \r\n")] == '\0')
            continue;
        if (t->n_rows == capacity)
            s = grow_columns(t, &capacity);
        if (!s)
            s = read_row(path, lineno, line, t);
    }
    if (!s && ferror(f))
        s = gs_error(GS_ERR_IO, "cannot read %s", path);
    if (!s && lineno == 0)
        s = gs_error(GS_ERR_PARSE, "%s: empty file, no header row", path);
    free(line);
    fclose(f);
    if (s)
        gs_csv_table_free(t);
    return s;
}
