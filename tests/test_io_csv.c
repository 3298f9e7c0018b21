/* CSV series, atomic files and mkdir -p: the file sinks every run writes through. */
#include <dirent.h>
#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "granseg/atomic_file.h"
#include "granseg/csv.h"
#include "granseg/fs_util.h"

static const gs_csv_column columns[] = {{"t", 0}, {"collisions", 1}, {"ke_c", 0}, {"pressure", 0}};

static char dir[64];

static int make_dir(void **state)
{
    (void)state;
    strcpy(dir, "/tmp/gs_csv_test_XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int remove_dir(void **state)
{
    (void)state;
    DIR *d = opendir(dir);
    struct dirent *e;
    char path[512];
    while (d && (e = readdir(d)))
        if (e->d_name[0] != '.') {
            snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
            if (unlink(path) != 0)
                rmdir(path);
        }
    if (d)
        closedir(d);
    return rmdir(dir);
}

static char *slurp(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    char *text = NULL;
    size_t cap = 0;
    FILE *m = open_memstream(&text, &cap);
    int c;
    while ((c = fgetc(f)) != EOF)
        fputc(c, m);
    fclose(m);
    fclose(f);
    if (size)
        *size = cap;
    return text;
}

static size_t count_temporaries(void)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    size_t n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        n += strstr(e->d_name, ".tmp.") != NULL;
    closedir(d);
    return n;
}

static void sample(double k, double row[4])
{
    row[0] = k / 3;
    row[1] = 1000 * k * k;
    row[2] = k == 2 ? NAN : 1e-7 / (k + 1); /* correctly rounded: no libm in the text */
    row[3] = -k * 0.1;
}

static void rows_are_exact_text_and_read_back_bit_for_bit(void **state)
{
    (void)state;
    char path[128];
    snprintf(path, sizeof path, "%s/series.csv", dir);
    gs_csv *csv;
    assert_int_equal(gs_csv_open(path, columns, 4, &csv), GS_OK);
    assert_int_equal(gs_csv_offset(csv), strlen("t,collisions,ke_c,pressure\n"));
    double row[4];
    for (int k = 0; k < 4; k++) {
        sample(k, row);
        assert_int_equal(gs_csv_row(csv, row), GS_OK);
    }
    double big[4] = {NAN, 12345678901234567.0, INFINITY, 0.1 + 0.2};
    assert_int_equal(gs_csv_row(csv, big), GS_OK);
    uint64_t offset = gs_csv_offset(csv);
    assert_int_equal(gs_csv_close(csv), GS_OK);

    size_t size;
    char *text = slurp(path, &size);
    assert_int_equal(size, offset);
    assert_string_equal(text,
                        "t,collisions,ke_c,pressure\n"
                        "0,0,9.9999999999999995e-08,-0\n"
                        "0.33333333333333331,1000,4.9999999999999998e-08,-0.10000000000000001\n"
                        "0.66666666666666663,4000,,-0.20000000000000001\n"
                        "1,9000,2.4999999999999999e-08,-0.30000000000000004\n"
                        ",12345678901234568,inf,0.30000000000000004\n");
    free(text);

    gs_csv_table t;
    assert_int_equal(gs_csv_read(path, &t), GS_OK);
    assert_int_equal(t.n_columns, 4);
    assert_int_equal(t.n_rows, 5);
    assert_string_equal(t.names[1], "collisions");
    for (int k = 0; k < 4; k++) {
        sample(k, row);
        for (int c = 0; c < 4; c++)
            if (isnan(row[c]))
                assert_true(isnan(t.columns[c][k]));
            else
                assert_memory_equal(&t.columns[c][k], &row[c], sizeof(double));
    }
    assert_true(isnan(gs_csv_table_column(&t, "t")[4]));
    assert_true(gs_csv_table_column(&t, "ke_c")[4] == INFINITY);
    assert_null(gs_csv_table_column(&t, "temp_c"));
    gs_csv_table_free(&t);
    assert_int_equal(t.n_columns, 0);
}

/* The checkpoint recorded the offset after row 3; rows 4 and 5 were written before the kill.
 * Resuming must drop them and end with the bytes of a run never stopped. */
static void resume_truncates_to_the_checkpoint_offset(void **state)
{
    (void)state;
    char whole[128], resumed[128];
    snprintf(whole, sizeof whole, "%s/whole.csv", dir);
    snprintf(resumed, sizeof resumed, "%s/resumed.csv", dir);
    double row[4];
    gs_csv *csv;
    assert_int_equal(gs_csv_open(whole, columns, 4, &csv), GS_OK);
    for (int k = 0; k < 8; k++) {
        sample(k, row);
        assert_int_equal(gs_csv_row(csv, row), GS_OK);
    }
    assert_int_equal(gs_csv_close(csv), GS_OK);

    assert_int_equal(gs_csv_open(resumed, columns, 4, &csv), GS_OK);
    uint64_t checkpoint = 0;
    for (int k = 0; k < 6; k++) {
        if (k == 4) {
            assert_int_equal(gs_csv_sync(csv), GS_OK);
            checkpoint = gs_csv_offset(csv);
        }
        sample(k, row);
        row[1] += k >= 4; /* rows past the checkpoint differ: they must vanish */
        assert_int_equal(gs_csv_row(csv, row), GS_OK);
    }
    assert_int_equal(gs_csv_close(csv), GS_OK);

    assert_int_equal(gs_csv_reopen_at(resumed, columns, 4, checkpoint, &csv), GS_OK);
    assert_int_equal(gs_csv_offset(csv), checkpoint);
    for (int k = 4; k < 8; k++) {
        sample(k, row);
        assert_int_equal(gs_csv_row(csv, row), GS_OK);
    }
    assert_int_equal(gs_csv_close(csv), GS_OK);

    size_t a_size, b_size;
    char *a = slurp(whole, &a_size), *b = slurp(resumed, &b_size);
    assert_int_equal(a_size, b_size);
    assert_memory_equal(a, b, a_size);
    free(a);
    free(b);

    /* Offsets that cannot come from a checkpoint of this file. */
    assert_int_equal(gs_csv_reopen_at(resumed, columns, 4, checkpoint + 3, &csv), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "is not at the end of a row"));
    assert_int_equal(gs_csv_reopen_at(resumed, columns, 4, b_size + 10, &csv), GS_ERR_IO);
    assert_int_equal(gs_csv_reopen_at(resumed, columns, 4, 5, &csv), GS_ERR_INVALID);
    assert_int_equal(gs_csv_reopen_at(resumed, columns, 3, checkpoint, &csv), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "header row does not match"));
    assert_null(csv);
    char missing[128];
    snprintf(missing, sizeof missing, "%s/missing.csv", dir);
    assert_int_equal(gs_csv_reopen_at(missing, columns, 4, checkpoint, &csv), GS_ERR_IO);
    /* A failed reopen leaves the file alone. */
    char *c = slurp(resumed, &a_size);
    assert_int_equal(a_size, b_size);
    free(c);
}

static void bad_column_names_are_refused(void **state)
{
    (void)state;
    char path[128];
    snprintf(path, sizeof path, "%s/names.csv", dir);
    const gs_csv_column bad[] = {{"t", 0}, {"a,b", 0}};
    gs_csv *csv;
    assert_int_equal(gs_csv_open(path, bad, 2, &csv), GS_ERR_INVALID);
    assert_int_equal(gs_csv_open(path, bad, 0, &csv), GS_ERR_INVALID);
    assert_int_equal(access(path, F_OK), -1);
}

static void malformed_csv_names_file_line_and_column(void **state)
{
    (void)state;
    char path[128], expected[256];
    snprintf(path, sizeof path, "%s/bad.csv", dir);
    static const char *const texts[] = {
        "t,x\n1,2\n3\n",
        "t,x\n1,2\n3,4,5\n",
        "t,x\n1,2\r\n\n3,abc\n",
        "",
    };
    static const char *const messages[] = {
        "%s:3: fewer cells, expected 2",
        "%s:3: more cells, expected 2",
        "%s:4: column 2 (x): 'abc' is not a number",
        "%s: empty file, no header row",
    };
    for (int k = 0; k < 4; k++) {
        FILE *f = fopen(path, "w");
        fputs(texts[k], f);
        fclose(f);
        gs_csv_table t;
        assert_int_equal(gs_csv_read(path, &t), GS_ERR_PARSE);
        snprintf(expected, sizeof expected, messages[k], path);
        assert_string_equal(gs_last_error(), expected);
        assert_null(t.names);
    }
}

static void atomic_commit_replaces_and_abort_keeps_the_old_file(void **state)
{
    (void)state;
    char path[128];
    snprintf(path, sizeof path, "%s/checkpoint.bin", dir);
    assert_int_equal(gs_write_file_atomic(path, "old contents\n", 13), GS_OK);
    assert_int_equal(count_temporaries(), 0);

    gs_atomic_file *f;
    assert_int_equal(gs_atomic_open(path, &f), GS_OK);
    fprintf(gs_atomic_stream(f), "half-written");
    assert_int_equal(count_temporaries(), 1);
    char *text = slurp(path, NULL);
    assert_string_equal(text, "old contents\n"); /* not visible before commit */
    free(text);
    gs_atomic_abort(f);
    assert_int_equal(count_temporaries(), 0);
    text = slurp(path, NULL);
    assert_string_equal(text, "old contents\n");
    free(text);

    assert_int_equal(gs_atomic_open(path, &f), GS_OK);
    fprintf(gs_atomic_stream(f), "new contents\n");
    assert_int_equal(gs_atomic_commit(f), GS_OK);
    assert_int_equal(count_temporaries(), 0);
    text = slurp(path, NULL);
    assert_string_equal(text, "new contents\n");
    free(text);

    gs_atomic_abort(NULL);
    char nowhere[160];
    snprintf(nowhere, sizeof nowhere, "%s/no/such/dir/file", dir);
    assert_int_equal(gs_atomic_open(nowhere, &f), GS_ERR_IO);
    assert_null(f);
    assert_int_equal(gs_write_file_atomic(nowhere, "x", 1), GS_ERR_IO);
}

/* A commit that cannot rename (the target is a directory) fails and leaves no temporary. */
static void failed_commit_removes_the_temporary(void **state)
{
    (void)state;
    char path[128];
    snprintf(path, sizeof path, "%s/a_directory", dir);
    assert_int_equal(mkdir(path, 0777), 0);
    gs_atomic_file *f;
    assert_int_equal(gs_atomic_open(path, &f), GS_OK);
    fprintf(gs_atomic_stream(f), "data");
    assert_int_equal(gs_atomic_commit(f), GS_ERR_IO);
    assert_non_null(strstr(gs_last_error(), "cannot rename"));
    assert_int_equal(count_temporaries(), 0);
    rmdir(path);
}

static void mkdir_p_makes_parents_and_accepts_existing(void **state)
{
    (void)state;
    char path[160], file[160];
    snprintf(path, sizeof path, "%s/out//a/b/", dir);
    assert_int_equal(gs_fs_mkdir_p(path), GS_OK);
    assert_int_equal(gs_fs_mkdir_p(path), GS_OK);
    struct stat st;
    snprintf(path, sizeof path, "%s/out/a/b", dir);
    assert_int_equal(stat(path, &st), 0);
    assert_true(S_ISDIR(st.st_mode));

    snprintf(file, sizeof file, "%s/plain", dir);
    assert_int_equal(gs_write_file_atomic(file, "", 0), GS_OK);
    snprintf(path, sizeof path, "%s/plain/sub", dir);
    assert_int_equal(gs_fs_mkdir_p(path), GS_ERR_IO);
    char expected[300];
    snprintf(expected, sizeof expected, "cannot create directory %s: exists and is not a directory",
             file);
    assert_string_equal(gs_last_error(), expected);
    assert_int_equal(gs_fs_mkdir_p(""), GS_ERR_INVALID);

    snprintf(path, sizeof path, "%s/out/a/b", dir);
    rmdir(path);
    snprintf(path, sizeof path, "%s/out/a", dir);
    rmdir(path);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(rows_are_exact_text_and_read_back_bit_for_bit),
        cmocka_unit_test(resume_truncates_to_the_checkpoint_offset),
        cmocka_unit_test(bad_column_names_are_refused),
        cmocka_unit_test(malformed_csv_names_file_line_and_column),
        cmocka_unit_test(atomic_commit_replaces_and_abort_keeps_the_old_file),
        cmocka_unit_test(failed_commit_removes_the_temporary),
        cmocka_unit_test(mkdir_p_makes_parents_and_accepts_existing),
    };
    return cmocka_run_group_tests(tests, make_dir, remove_dir);
}
