/* Static HTML pages: text escaped, links percent-encoded and relative, tables and media as
   markup, and a page written only when its bytes change. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "granseg/html.h"

static char dir[64], page_path[128];

static int make_dir(void **state)
{
    (void)state;
    strcpy(dir, "/tmp/gs_html_test_XXXXXX");
    if (!mkdtemp(dir))
        return -1;
    snprintf(page_path, sizeof page_path, "%s/index.html", dir);
    return 0;
}

static int remove_dir(void **state)
{
    (void)state;
    unlink(page_path);
    return rmdir(dir);
}

/* The page's whole text (malloc'ed). */
static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    static char buf[1 << 16];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    return strdup(buf);
}

static char *to_string(void (*write)(FILE *, const char *), const char *in)
{
    char *text = NULL;
    size_t size = 0;
    FILE *m = open_memstream(&text, &size);
    write(m, in);
    fclose(m);
    return text;
}

static void escape_turns_markup_characters_into_entities(void **state)
{
    (void)state;
    char *out = to_string(gs_html_escape, "a<b & \"c\" 'd'>");
    assert_string_equal(out, "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;");
    free(out);
}

static void hrefs_are_percent_encoded_but_keep_paths_and_anchors(void **state)
{
    (void)state;
    char *out = to_string(gs_html_encode_href, "m000/index.html#provenance");
    assert_string_equal(out, "m000/index.html#provenance");
    free(out);
    out = to_string(gs_html_encode_href, "a b/\"x\"&%.png");
    assert_string_equal(out, "a%20b/%22x%22%26%25.png");
    free(out);
}

static void a_page_holds_its_title_table_image_and_video(void **state)
{
    (void)state;
    gs_html *h;
    assert_int_equal(gs_html_open(page_path, "Run <demo>", &h), GS_OK);
    gs_html_heading(h, 1, NULL, "Figure 5: C & MSW");
    const char *head[] = {"member", "late"};
    gs_html_table_open(h, "members", head, 2);
    const char *row[] = {"m000", "0.0015"}, *links[] = {"m000/index.html", NULL};
    gs_html_table_row(h, row, links, 2);
    gs_html_table_close(h);
    gs_html_image(h, "figure.png", "six panels", 0, NULL, NULL);
    gs_html_video(h, "movie.webm", "video/webm", "the run");
    assert_int_equal(gs_html_close(h), GS_OK);
    char *text = slurp(page_path);
    assert_non_null(strstr(text, "<!DOCTYPE html>\n"));
    assert_non_null(strstr(text, "<title>Run &lt;demo&gt;</title>"));
    assert_non_null(strstr(text, "<h1>Figure 5: C &amp; MSW</h1>"));
    assert_non_null(strstr(text, "<th scope=\"col\">member</th><th scope=\"col\">late</th>"));
    assert_non_null(
        strstr(text, "<tr><td><a href=\"m000/index.html\">m000</a></td><td class=\"n\">0.0015"));
    assert_non_null(strstr(text, "<img src=\"figure.png\" alt=\"six panels\">"));
    assert_non_null(strstr(text, "<source src=\"movie.webm\" type=\"video/webm\">"));
    assert_non_null(strstr(text, "</body>\n</html>\n"));
    /* nothing to fetch: no script, no address off the page's own directory */
    assert_null(strstr(text, "<script"));
    assert_null(strstr(text, "http"));
    free(text);
}

static void write_page(const char *words)
{
    gs_html *h;
    assert_int_equal(gs_html_open(page_path, "page", &h), GS_OK);
    gs_html_paragraph(h, words);
    assert_int_equal(gs_html_close(h), GS_OK);
}

/* The atomic write renames a new file into place: a new inode shows a write. */
static ino_t inode(void)
{
    struct stat st;
    assert_int_equal(stat(page_path, &st), 0);
    return st.st_ino;
}

static void an_unchanged_page_is_not_written_again(void **state)
{
    (void)state;
    write_page("the same bytes");
    ino_t first = inode();
    write_page("the same bytes");
    assert_true(inode() == first);
    write_page("other bytes");
    assert_true(inode() != first);
    char *text = slurp(page_path);
    assert_non_null(strstr(text, "<p>other bytes</p>"));
    free(text);
}

static void an_aborted_page_writes_nothing(void **state)
{
    (void)state;
    unlink(page_path);
    gs_html *h;
    assert_int_equal(gs_html_open(page_path, "cut", &h), GS_OK);
    gs_html_paragraph(h, "half");
    gs_html_abort(h);
    assert_int_equal(access(page_path, F_OK), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(escape_turns_markup_characters_into_entities),
        cmocka_unit_test(hrefs_are_percent_encoded_but_keep_paths_and_anchors),
        cmocka_unit_test(a_page_holds_its_title_table_image_and_video),
        cmocka_unit_test(an_unchanged_page_is_not_written_again),
        cmocka_unit_test(an_aborted_page_writes_nothing),
    };
    return cmocka_run_group_tests(tests, make_dir, remove_dir);
}
