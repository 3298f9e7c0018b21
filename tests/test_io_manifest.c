/* Manifests: a directory's files recorded in its marker with their sizes and SHA-256 digests
   (nested files included, the lock, a checkpoint and temporaries left out), read back as
   written; a file changed in its size or in one byte, or removed, is named by the check and
   flagged, a copy of it is refused and leaves the target as it was, and a marker cut at a line
   boundary, edited or emptied is not taken for a manifest; the older marker reads as bare. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "granseg/manifest.h"

static char dir[] = "/tmp/gs_manifest_test_XXXXXX";

static void put(const char *name, const char *text)
{
    char p[4200];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "wb");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static char *get(const char *name)
{
    char p[4200];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "rb");
    if (!f)
        return NULL;
    static char buf[8192];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = 0;
    fclose(f);
    return buf;
}

static void setup_dir(void)
{
    char sub[4200];
    snprintf(sub, sizeof sub, "%s/frames", dir);
    assert_int_equal(mkdir(sub, 0777), 0);
    put("series.csv", "t,msw\n0,1\n0.1,2\n");
    put("params.ini", "[run]\nseed = 1\n");
    put("frames/f0001.png", "PNG?");
    put(".granseg.lock", "123\n");
    put("checkpoint.bin", "stale");
    put("series.csv.tmp.42", "half");
}

static void a_manifest_records_and_checks_every_file(void **state)
{
    (void)state;
    assert_non_null(mkdtemp(dir));
    setup_dir();
    assert_int_equal(gs_manifest_write(dir, ".done"), GS_OK);
    gs_manifest m;
    assert_int_equal(gs_manifest_read(dir, ".done", &m), GS_OK);
    assert_int_equal(m.kind, GS_MANIFEST_FOUND);
    assert_int_equal(m.n, 3);
    assert_string_equal(m.entries[0].name, "frames/f0001.png");
    assert_string_equal(m.entries[1].name, "params.ini");
    assert_string_equal(m.entries[2].name, "series.csv");
    assert_int_equal(m.entries[2].size, 16);
    /* what coreutils sha256sum gives for "t,msw\n0,1\n0.1,2\n" */
    assert_string_equal(m.entries[2].sha256,
                        "aa19b76a94a785f1b6ceaad0f869c062945cd15da031c7a5bb7724a4561d827d");
    assert_int_equal(gs_manifest_check(dir, &m, NULL), GS_OK);

    /* one byte edited, the same size: named by its digest, flagged, its copy refused */
    put("series.csv", "t,msw\n0,1\n0.1,3\n");
    unsigned char bad[3] = {0};
    assert_int_equal(gs_manifest_check(dir, &m, bad), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "series.csv: its SHA-256 digest is not the one"));
    assert_non_null(strstr(gs_last_error(), "/.done records"));
    assert_true(!bad[0] && !bad[1] && bad[2]);
    char to[4200];
    snprintf(to, sizeof to, "%s/copy.csv", dir);
    put("copy.csv", "before\n");
    assert_int_equal(gs_manifest_copy(dir, &m, &m.entries[2], to), GS_ERR_INVALID);
    assert_string_equal(get("copy.csv"), "before\n");
    char *text;
    size_t size;
    assert_int_equal(gs_manifest_load(dir, &m, &m.entries[2], &text, &size), GS_ERR_INVALID);
    /* cut at a row: its size; removed: named */
    put("series.csv", "t,msw\n0,1\n");
    assert_int_equal(gs_manifest_check(dir, &m, NULL), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "series.csv: 10 bytes,"));
    assert_non_null(strstr(gs_last_error(), "records 16"));
    put("series.csv", "t,msw\n0,1\n0.1,2\n");
    assert_int_equal(gs_manifest_copy(dir, &m, &m.entries[2], to), GS_OK);
    assert_string_equal(get("copy.csv"), "t,msw\n0,1\n0.1,2\n");
    assert_int_equal(gs_manifest_load(dir, &m, &m.entries[2], &text, &size), GS_OK);
    assert_int_equal(size, 16);
    assert_string_equal(text, "t,msw\n0,1\n0.1,2\n");
    free(text);
    snprintf(to, sizeof to, "%s/params.ini", dir);
    unlink(to);
    memset(bad, 0, sizeof bad);
    assert_int_equal(gs_manifest_check(dir, &m, bad), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "params.ini"));
    assert_true(!bad[0] && bad[1] && !bad[2]);
    gs_manifest_free(&m);
}

static void a_damaged_marker_is_no_manifest(void **state)
{
    (void)state;
    char whole[8192];
    snprintf(whole, sizeof whole, "%s", get(".done"));
    gs_manifest m;
    /* cut at a line boundary: the end line is gone */
    char cut[8192];
    snprintf(cut, sizeof cut, "%.*s",
             (int)(strchr(whole + strlen("granseg manifest 1\n"), '\n') - whole + 1), whole);
    put(".done", cut);
    assert_int_equal(gs_manifest_read(dir, ".done", &m), GS_ERR_PARSE);
    assert_non_null(strstr(gs_last_error(), "/.done: not a whole manifest"));
    assert_int_equal(m.kind, GS_MANIFEST_NONE);
    /* a recorded size edited: the end line's digest does not match the lines */
    char edited[8192];
    snprintf(edited, sizeof edited, "%s", whole);
    char *size = strstr(edited, "series.csv 16 ");
    assert_non_null(size);
    size[12] = '7';
    put(".done", edited);
    assert_int_equal(gs_manifest_read(dir, ".done", &m), GS_ERR_PARSE);
    put(".done", "");
    assert_int_equal(gs_manifest_read(dir, ".done", &m), GS_ERR_PARSE);
    put(".done", "finished\n");
    assert_int_equal(gs_manifest_read(dir, ".done", &m), GS_OK);
    assert_int_equal(m.kind, GS_MANIFEST_BARE);
    char p[4200];
    snprintf(p, sizeof p, "%s/.done", dir);
    unlink(p);
    assert_int_equal(gs_manifest_read(dir, ".done", &m), GS_OK);
    assert_int_equal(m.kind, GS_MANIFEST_NONE);
    put(".done", whole);
    assert_int_equal(gs_manifest_read(dir, ".done", &m), GS_OK);
    assert_int_equal(m.kind, GS_MANIFEST_FOUND);
    gs_manifest_free(&m);
    char cmd[4300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(a_manifest_records_and_checks_every_file),
        cmocka_unit_test(a_damaged_marker_is_no_manifest),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
