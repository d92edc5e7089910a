/* log.c — one logging function: "<prio>prefix: message" lines on stderr (journald-ready). */
#include "base.h"

#include <stdarg.h>
#include <stdio.h>

void gn_log(int prio, const char *prefix, const char *fmt, ...)
{
    char line[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    fprintf(stderr, "<%d>%s: %s\n", prio, prefix, line);
}
