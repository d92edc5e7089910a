/* lineq.c — the incremental line framer. Bytes arrive in arbitrary chunks from a
 * non-blocking socket; complete lines are queued as records [size_t len][bytes]['\0'] so
 * an over-long line can keep its place in the stream as an error record (len SIZE_MAX)
 * while its bytes are thrown away. The incomplete last line waits in a separate tail
 * buffer that never grows beyond max + 1 bytes (room for a trailing "\r"). */
#include "proto.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define HDR sizeof(size_t)
#define TOO_LONG SIZE_MAX

void gn_lineq_init(gn_lineq *q, size_t max)
{
    memset(q, 0, sizeof *q);
    q->max = max ? max : GN_PROTO_MAX_LINE;
}

void gn_lineq_free(gn_lineq *q)
{
    free(q->rec);
    free(q->tail);
    q->rec = q->tail = NULL;
    q->rec_len = q->rec_cap = q->rec_pos = q->tail_len = q->tail_cap = 0;
    q->discarding = 0;
}

size_t gn_lineq_pending(const gn_lineq *q)
{
    return q->tail_len + (q->discarding ? 1 : 0);
}

/* Grow *buf to hold at least need bytes (doubling, but never beyond limit when need fits
 * in it); 0 or GN_ENOMEM with *buf untouched. */
static int reserve(char **buf, size_t *cap, size_t need, size_t limit, gn_err *e)
{
    if (need <= *cap)
        return 0;
    size_t c = *cap ? *cap : 256;
    while (c < need)
        c = c > SIZE_MAX / 2 ? need : c * 2;
    if (need <= limit && c > limit)
        c = limit;
    char *p = realloc(*buf, c);
    if (!p)
        return gn_err_set(e, GN_ENOMEM, "line buffer: out of memory (%zu bytes)", c);
    *buf = p;
    *cap = c;
    return 0;
}

/* Drop popped records so the queue does not creep; invalidates popped lines. */
static void compact(gn_lineq *q)
{
    if (q->rec_pos == 0)
        return;
    if (q->rec_pos < q->rec_len)
        memmove(q->rec, q->rec + q->rec_pos, q->rec_len - q->rec_pos);
    q->rec_len -= q->rec_pos;
    q->rec_pos = 0;
}

/* Queue an error record (space was reserved by the caller). */
static void push_error(gn_lineq *q)
{
    size_t l = TOO_LONG;
    memcpy(q->rec + q->rec_len, &l, HDR);
    q->rec_len += HDR;
}

/* Queue the line a (na bytes) followed by b (nb bytes); space was reserved. */
static void push_line(gn_lineq *q, const char *a, size_t na, const char *b, size_t nb)
{
    size_t l = na + nb;
    char *p = q->rec + q->rec_len;
    memcpy(p, &l, HDR);
    if (na)
        memcpy(p + HDR, a, na);
    if (nb)
        memcpy(p + HDR + na, b, nb);
    p[HDR + l] = '\0';
    q->rec_len += HDR + l + 1;
}

/* One line ends at nl: tail + p[0..seglen) is its content, maybe with a final "\r". */
static void finish_line(gn_lineq *q, const char *p, size_t seglen)
{
    size_t tl = q->tail_len;
    char last = seglen ? p[seglen - 1] : (tl ? q->tail[tl - 1] : '\0');
    if (last == '\r') {
        if (seglen)
            seglen--;
        else
            tl--;
    }
    if (tl + seglen > q->max)
        push_error(q);
    else if (tl + seglen > 0)
        push_line(q, q->tail, tl, p, seglen);
    q->tail_len = 0;
}

int gn_lineq_feed(gn_lineq *q, const void *bytes, size_t n, gn_err *e)
{
    if (n == 0)
        return 0;
    const char *p = bytes, *end = p + n;
    size_t lines = 1;
    for (const char *s = p; s < end && (s = memchr(s, '\n', (size_t)(end - s))); s++)
        lines++;

    /* Reserve everything first so a failure leaves q as it was. */
    compact(q);
    size_t need_tail = q->tail_len + n < q->max + 1 ? q->tail_len + n : q->max + 1;
    if (reserve(&q->rec, &q->rec_cap, q->rec_len + q->tail_len + n + lines * (HDR + 1), SIZE_MAX,
                e) ||
        reserve(&q->tail, &q->tail_cap, need_tail, q->max + 1, e))
        return GN_ENOMEM;

    while (p < end) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        if (q->discarding) {
            if (!nl)
                return 0;
            q->discarding = 0;
            p = nl + 1;
            continue;
        }
        size_t seglen = (size_t)((nl ? nl : end) - p);
        if (q->tail_len + seglen > q->max + 1) {
            /* Too long even if it ends in "\r": report it now, drop the rest. */
            push_error(q);
            q->tail_len = 0;
            if (!nl) {
                q->discarding = 1;
                return 0;
            }
            p = nl + 1;
            continue;
        }
        if (!nl) {
            memcpy(q->tail + q->tail_len, p, seglen);
            q->tail_len += seglen;
            return 0;
        }
        finish_line(q, p, seglen);
        p = nl + 1;
    }
    return 0;
}

int gn_lineq_pop(gn_lineq *q, const char **line, size_t *len, gn_err *e)
{
    if (q->rec_pos >= q->rec_len) {
        q->rec_pos = q->rec_len = 0;
        return 0;
    }
    size_t l;
    memcpy(&l, q->rec + q->rec_pos, HDR);
    if (l == TOO_LONG) {
        q->rec_pos += HDR;
        return gn_err_set(e, GN_ERANGE, "line longer than %zu bytes (discarded)", q->max);
    }
    *line = q->rec + q->rec_pos + HDR;
    *len = l;
    q->rec_pos += HDR + l + 1;
    return 1;
}
