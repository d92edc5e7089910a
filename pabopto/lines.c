/* lines.c — the reader's input: lines from a FILE* through one reusable buffer, so a file
 * of any size streams in constant memory. The buffer grows only for a long line and never
 * beyond the cap; longer lines are refused rather than buffered. */
#include "pab_internal.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

int gn_pab_lines_init(gn_pab_lines *l, FILE *fp, size_t initial, size_t max)
{
    memset(l, 0, sizeof *l);
    if (initial < 2)
        initial = 2;
    l->buf = malloc(initial);
    if (!l->buf)
        return GN_ENOMEM;
    l->fp = fp;
    l->cap = initial;
    l->max = max;
    return 0;
}

void gn_pab_lines_free(gn_pab_lines *l)
{
    free(l->buf);
    l->buf = NULL;
    l->cap = l->start = l->end = 0;
}

/* Make room for more input after the partial line buf[start, end): slide it to the front,
 * then double the buffer if it is full. The buffer always keeps one spare byte for the
 * NUL of an unterminated last line. GN_ERANGE once the partial line exceeds l->max. */
static int make_room(gn_pab_lines *l)
{
    if (l->start > 0) {
        memmove(l->buf, l->buf + l->start, l->end - l->start);
        l->end -= l->start;
        l->start = 0;
    }
    if (l->end > l->max)
        return GN_ERANGE;
    if (l->end + 1 < l->cap)
        return 0;
    size_t ncap = l->cap * 2;
    if (ncap > l->max + 2)
        ncap = l->max + 2; /* max bytes, the '\n', the spare */
    if (ncap <= l->cap)
        return GN_ERANGE;
    char *nb = realloc(l->buf, ncap);
    if (!nb)
        return GN_ENOMEM;
    l->buf = nb;
    l->cap = ncap;
    return 0;
}

int gn_pab_lines_next(gn_pab_lines *l, char **line, size_t *len)
{
    size_t scanned = l->start; /* bytes before this offset hold no '\n' */
    for (;;) {
        char *b = l->buf;
        char *nl = memchr(b + scanned, '\n', l->end - scanned);
        if (nl) {
            *nl = '\0';
            *line = b + l->start;
            *len = (size_t)(nl - *line);
            l->start = (size_t)(nl - b) + 1;
            if (*len > l->max) {
                l->long_has_cr = memchr(*line, '\r', *len) != NULL;
                return GN_ERANGE;
            }
            return 1;
        }
        if (l->eof) {
            if (l->start == l->end)
                return 0;
            b[l->end] = '\0'; /* spare byte guaranteed by make_room */
            *line = b + l->start;
            *len = l->end - l->start;
            l->start = l->end;
            if (*len > l->max) {
                l->long_has_cr = memchr(*line, '\r', *len) != NULL;
                return GN_ERANGE;
            }
            return 1;
        }
        int rc = make_room(l);
        if (rc == GN_ERANGE)
            l->long_has_cr = memchr(l->buf + l->start, '\r', l->end - l->start) != NULL;
        if (rc)
            return rc;
        scanned = l->end; /* everything before is the partial line, already scanned */
        size_t want = l->cap - 1 - l->end;
        size_t got = fread(l->buf + l->end, 1, want, l->fp);
        l->end += got;
        if (got < want) {
            if (ferror(l->fp)) {
                if (errno == 0)
                    errno = EIO;
                return GN_EIO;
            }
            l->eof = 1;
        }
    }
}
