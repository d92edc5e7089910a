/* text.c — what text from outside (files, plans, the database) must be before it reaches
 * JSON or a terminal: UTF-8 validation (RFC 3629: no overlong forms, no surrogates,
 * nothing above U+10FFFF), control-character detection, and a cleaner that turns any
 * bytes into printable UTF-8, so a stored name can always be shown and never crashes
 * an encoder or drives the terminal. */
#include "base.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Length of the valid UTF-8 sequence at s[0..n) (n > 0) and its code point, or 0 when the
 * bytes there are not one. */
static size_t utf8_seq(const unsigned char *s, size_t n, unsigned long *cp)
{
    unsigned char c = s[0];
    size_t len;
    unsigned long v, min;
    if (c < 0x80) {
        *cp = c;
        return 1;
    } else if (c >= 0xc2 && c <= 0xdf) {
        len = 2, v = c & 0x1f, min = 0x80;
    } else if (c >= 0xe0 && c <= 0xef) {
        len = 3, v = c & 0x0f, min = 0x800;
    } else if (c >= 0xf0 && c <= 0xf4) {
        len = 4, v = c & 0x07, min = 0x10000;
    } else {
        return 0;
    }
    if (len > n)
        return 0;
    for (size_t k = 1; k < len; k++) {
        if ((s[k] & 0xc0) != 0x80)
            return 0;
        v = v << 6 | (s[k] & 0x3f);
    }
    if (v < min || v > 0x10ffff || (v >= 0xd800 && v <= 0xdfff))
        return 0;
    *cp = v;
    return len;
}

/* C0 controls, DEL and the C1 controls U+0080–U+009F. */
static int is_control(unsigned long cp)
{
    return cp < 0x20 || (cp >= 0x7f && cp <= 0x9f);
}

long gn_utf8_invalid_at(const char *s, size_t n)
{
    const unsigned char *u = (const unsigned char *)s;
    unsigned long cp;
    for (size_t k = 0; k < n;) {
        size_t len = utf8_seq(u + k, n - k, &cp);
        if (!len)
            return (long)k;
        k += len;
    }
    return -1;
}

long gn_text_control_at(const char *s, size_t n)
{
    const unsigned char *u = (const unsigned char *)s;
    unsigned long cp;
    for (size_t k = 0; k < n;) {
        size_t len = utf8_seq(u + k, n - k, &cp);
        if (!len) {
            k++;
            continue;
        }
        if (is_control(cp))
            return (long)k;
        k += len;
    }
    return -1;
}

char *gn_text_clean(const char *s, int mode)
{
    if (!s)
        s = "";
    size_t n = strlen(s);
    /* Worst case: every byte becomes "\xNN" (4 bytes) or U+FFFD (3 bytes). */
    char *out = malloc(4 * n + 1);
    if (!out)
        return NULL;
    const unsigned char *u = (const unsigned char *)s;
    size_t o = 0;
    unsigned long cp;
    for (size_t k = 0; k < n;) {
        size_t len = utf8_seq(u + k, n - k, &cp);
        int escape = mode == GN_TEXT_TERMINAL && (!len || is_control(cp));
        if (escape) {
            size_t bytes = len ? len : 1; /* a C1 control is two bytes: escape both */
            for (size_t b = 0; b < bytes; b++)
                o += (size_t)sprintf(out + o, "\\x%02x", u[k + b]);
            k += bytes;
        } else if (!len) {
            memcpy(out + o, "\xef\xbf\xbd", 3); /* U+FFFD REPLACEMENT CHARACTER */
            o += 3;
            k++;
        } else {
            memcpy(out + o, s + k, len);
            o += len;
            k += len;
        }
    }
    out[o] = '\0';
    return out;
}
