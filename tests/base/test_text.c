/* test_text.c — UTF-8 validation, control-character detection and the JSON/terminal
 * cleaners of base/text.c on the edge cases RFC 3629 names. */
#include "base.h"
#include "check.h"

#include <stdlib.h>
#include <string.h>

static long bad_at(const char *s)
{
    return gn_utf8_invalid_at(s, strlen(s));
}

/* gn_text_clean(s, mode) must give exactly want. */
static void clean_is(const char *s, int mode, const char *want)
{
    char *c = gn_text_clean(s, mode);
    CHECK_MSG(c && strcmp(c, want) == 0, "'%s' -> '%s', want '%s'", s, c ? c : "(null)", want);
    free(c);
}

int main(void)
{
    CHECK(bad_at("") == -1);
    CHECK(bad_at("plain ascii") == -1);
    CHECK(bad_at("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80") == -1);
    CHECK(bad_at("\xf4\x8f\xbf\xbf") == -1); /* U+10FFFF */
    CHECK(bad_at("ab\xe9") == 2);            /* Latin-1 */
    CHECK(bad_at("\xc0\xaf") == 0);          /* overlong '/' */
    CHECK(bad_at("\xe0\x80\xaf") == 0);      /* overlong, 3 bytes */
    CHECK(bad_at("x\xed\xa0\x80") == 1);     /* surrogate U+D800 */
    CHECK(bad_at("\xf4\x90\x80\x80") == 0);  /* above U+10FFFF */
    CHECK(bad_at("\xe2\x82") == 0);          /* cut short */
    CHECK(bad_at("\x80") == 0);              /* lone continuation */
    CHECK(bad_at("\xff") == 0);

    CHECK(gn_text_control_at("name", 4) == -1);
    CHECK(gn_text_control_at("a\tb", 3) == 1);
    CHECK(gn_text_control_at("a\x7f", 2) == 1);
    CHECK(gn_text_control_at("\xc3\xa9\xc2\x85", 4) == 2); /* NEL, U+0085 */
    CHECK(gn_text_control_at("\xe9\x1b", 2) == 1);         /* invalid byte skipped */

    clean_is("ok \xc3\xa9", GN_TEXT_JSON, "ok \xc3\xa9");
    clean_is("a\xe9z", GN_TEXT_JSON, "a\xef\xbf\xbdz");
    clean_is("\xe2\x82", GN_TEXT_JSON, "\xef\xbf\xbd\xef\xbf\xbd");
    clean_is("a\x1b[2J", GN_TEXT_JSON, "a\x1b[2J");
    clean_is("a\xe9z", GN_TEXT_TERMINAL, "a\\xe9z");
    clean_is("a\x1b[2J\n", GN_TEXT_TERMINAL, "a\\x1b[2J\\x0a");
    clean_is("\xc2\x9b\xc3\xa9", GN_TEXT_TERMINAL, "\\xc2\\x9b\xc3\xa9");
    clean_is(NULL, GN_TEXT_TERMINAL, "");
    return check_done("test_text");
}
