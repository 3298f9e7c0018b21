/* The tagged checkpoint container: what goes in comes out, section by section, and any change
   to the bytes (each single bit, each shorter length, another version) is refused with its
   reason before a section is handed out. */
#include <gsl/gsl_errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "granseg/checkpoint.h"

static char dir[] = "/tmp/gs_checkpoint_test_XXXXXX";

static unsigned char *slurp(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    *size = (size_t)ftell(f);
    rewind(f);
    unsigned char *b = malloc(*size);
    assert_int_equal(fread(b, 1, *size, f), *size);
    fclose(f);
    return b;
}

static void write_three(const char *path)
{
    static const char def[] = "[run]\nseed = 1\n";
    static const double marks[3] = {0.25, 1e300, -0.0};
    gs_checkpoint_section sec[3] = {{"definition", (const unsigned char *)def, sizeof def - 1},
                                    {"marks", (const unsigned char *)marks, sizeof marks},
                                    {"empty_one", NULL, 0}};
    assert_int_equal(gs_checkpoint_write(path, sec, 3), GS_OK);
}

static void sections_come_back_as_written(void **state)
{
    (void)state;
    char path[256];
    snprintf(path, sizeof path, "%s/a.bin", dir);
    write_three(path);
    gs_checkpoint ck;
    assert_int_equal(gs_checkpoint_read(path, 0, &ck), GS_OK);
    assert_int_equal(ck.n_sections, 3);
    const gs_checkpoint_section *d = gs_checkpoint_find(&ck, "definition");
    assert_non_null(d);
    assert_int_equal(d->size, 15);
    assert_memory_equal(d->data, "[run]\nseed = 1\n", 15);
    const gs_checkpoint_section *m = gs_checkpoint_find(&ck, "marks");
    assert_int_equal(m->size, 3 * sizeof(double));
    double back[3];
    memcpy(back, m->data, sizeof back);
    assert_true(back[0] == 0.25 && back[1] == 1e300);
    assert_int_equal(gs_checkpoint_find(&ck, "empty_one")->size, 0);
    assert_null(gs_checkpoint_find(&ck, "sim"));
    /* 16 header + 3 x 24 section heads + 15 + 24 + 0 + 4 CRC */
    assert_int_equal(ck.size, 16 + 3 * 24 + 15 + 24 + 4);
    gs_checkpoint_free(&ck);
}

/* CRC-32 detects every single-bit error: all of them, at every bit of the file. */
static void every_bit_flip_is_refused(void **state)
{
    (void)state;
    char path[256];
    snprintf(path, sizeof path, "%s/b.bin", dir);
    write_three(path);
    size_t size;
    unsigned char *b = slurp(path, &size);
    for (size_t i = 0; i < size; i++)
        for (int bit = 0; bit < 8; bit++) {
            b[i] ^= (unsigned char)(1u << bit);
            gs_checkpoint ck;
            assert_int_not_equal(gs_checkpoint_parse("b.bin", b, size, &ck), GS_OK);
            b[i] ^= (unsigned char)(1u << bit);
        }
    for (size_t len = 0; len < size; len++) {
        gs_checkpoint ck;
        assert_int_equal(gs_checkpoint_parse("b.bin", b, len, &ck), GS_ERR_PARSE);
    }
    gs_checkpoint ck;
    assert_int_equal(gs_checkpoint_parse("b.bin", b, size, &ck), GS_OK);
    free(b);
}

static void each_refusal_says_why(void **state)
{
    (void)state;
    char path[256];
    snprintf(path, sizeof path, "%s/c.bin", dir);
    write_three(path);
    size_t size;
    unsigned char *b = slurp(path, &size);
    gs_checkpoint ck;
    b[size - 10] ^= 1;
    assert_int_equal(gs_checkpoint_parse("c.bin", b, size, &ck), GS_ERR_PARSE);
    assert_non_null(strstr(gs_last_error(), "c.bin fails its checksum"));
    b[size - 10] ^= 1;
    assert_int_equal(gs_checkpoint_parse("c.bin", b, 3, &ck), GS_ERR_PARSE);
    assert_non_null(strstr(gs_last_error(), "c.bin is not a granseg checkpoint"));
    b[8] = 2; /* version 2 */
    assert_int_equal(gs_checkpoint_parse("c.bin", b, size, &ck), GS_ERR_PARSE);
    assert_non_null(strstr(gs_last_error(), "format version 2; this granseg reads version 1"));
    /* the format before this one began with the runner's marks magic, native order */
    static const unsigned char old[16] = {'2', 'U', 'R', 'S', 'G', 0, 0, 0};
    assert_int_equal(gs_checkpoint_parse("old.bin", old, sizeof old, &ck), GS_ERR_PARSE);
    assert_non_null(strstr(gs_last_error(), "old.bin was written by an older granseg"));
    free(b);
    gs_checkpoint_section bad[1] = {{"Sim", NULL, 0}};
    assert_int_equal(gs_checkpoint_write(path, bad, 1), GS_ERR_INVALID);
    char missing[256];
    snprintf(missing, sizeof missing, "%s/none.bin", dir);
    assert_int_equal(gs_checkpoint_read(missing, 0, &ck), GS_ERR_IO);
    assert_non_null(strstr(gs_last_error(), "No such file or directory"));
}

/* Only a regular file of bounded size is read: a FIFO is refused at once (a blocking open
   would wait for a writer for ever), a device unread, a file over the limit unallocated. */
static void only_bounded_regular_files_are_read(void **state)
{
    (void)state;
    char path[256], fifo[256];
    snprintf(path, sizeof path, "%s/c.bin", dir);
    write_three(path);
    gs_checkpoint ck;
    assert_int_equal(gs_checkpoint_read(path, 16, &ck), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "more than the 16"));
    assert_non_null(strstr(gs_last_error(), path));
    snprintf(fifo, sizeof fifo, "%s/fifo.bin", dir);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    assert_int_equal(gs_checkpoint_read(fifo, 0, &ck), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "a FIFO, not a regular file"));
    unlink(fifo);
    assert_int_equal(gs_checkpoint_read("/dev/zero", 0, &ck), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "/dev/zero: a character device"));
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    assert_non_null(mkdtemp(dir));
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(sections_come_back_as_written),
        cmocka_unit_test(every_bit_flip_is_refused),
        cmocka_unit_test(each_refusal_says_why),
        cmocka_unit_test(only_bounded_regular_files_are_read),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    if (system(cmd) != 0)
        failed++;
    return failed;
}
