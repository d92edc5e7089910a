/* naming.c — how validation messages show what they complain about: a JSON path for a
 * key, a quoted and bounded copy of a string from the peer (so a hostile message cannot
 * flood the log or smuggle control characters), and the name of a value's JSON type. */
#include "proto_int.h"

#include <stdio.h>
#include <string.h>

char *gn_proto_quote(char *buf, size_t n, const char *s)
{
    size_t o = 0;
    int chars = 0;
    if (n < 8) {
        if (n)
            buf[0] = '\0';
        return buf;
    }
    buf[o++] = '"';
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        /* Leave room for the longest escape, "...", the closing quote and the NUL. Cut
         * only before a lead byte, never inside a UTF-8 sequence (it stays valid text). */
        if ((*p & 0xc0) != 0x80 && (o + 12 > n || chars >= GN_PROTO_QUOTE_MAX)) {
            memcpy(buf + o, "...", 3);
            o += 3;
            break;
        }
        if (*p == '"' || *p == '\\') {
            buf[o++] = '\\';
            buf[o++] = (char)*p;
        } else if (*p < 0x20 || *p == 0x7f) {
            o += (size_t)snprintf(buf + o, n - o, "\\u%04x", *p);
        } else {
            buf[o++] = (char)*p;
        }
        if ((*p & 0xc0) != 0x80) /* count UTF-8 lead bytes, not continuation bytes */
            chars++;
    }
    buf[o++] = '"';
    buf[o] = '\0';
    return buf;
}

/* 1 if key is [A-Za-z_][A-Za-z0-9_]*, short enough to print as is. */
static int plain_key(const char *key)
{
    size_t k = 0;
    for (; key[k]; k++) {
        char c = key[k];
        int alpha = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
        if (!(alpha || (k > 0 && c >= '0' && c <= '9')) || k >= GN_PROTO_QUOTE_MAX)
            return 0;
    }
    return k > 0;
}

char *gn_proto_key_path(char *buf, size_t n, const char *key)
{
    if (plain_key(key)) {
        snprintf(buf, n, "$.%s", key);
    } else {
        char q[GN_PROTO_QUOTE_MAX * 6 + 16];
        snprintf(buf, n, "$[%s]", gn_proto_quote(q, sizeof q, key));
    }
    return buf;
}

const char *gn_proto_type_name(const json_t *v)
{
    switch (json_typeof(v)) {
    case JSON_OBJECT: return "an object";
    case JSON_ARRAY: return "an array";
    case JSON_STRING: return "a string";
    case JSON_INTEGER: return "an integer";
    case JSON_REAL: return "a number with a fraction or exponent";
    case JSON_TRUE: return "true";
    case JSON_FALSE: return "false";
    case JSON_NULL: return "null";
    }
    return "?";
}
