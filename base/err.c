/* err.c — the caller-owned error context and the names of the return codes. */
#include "base.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void gn_err_clear(gn_err *e)
{
    if (!e)
        return;
    e->code = 0;
    e->msg[0] = '\0';
    e->device[0] = '\0';
}

int gn_err_set(gn_err *e, int code, const char *fmt, ...)
{
    if (!e || e->code != 0)
        return code;
    e->code = code;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->msg, sizeof e->msg, fmt, ap);
    va_end(ap);
    return code;
}

const char *gn_strerror(int code)
{
    switch (code) {
    case GN_OK: return "ok";
    case GN_EINVAL: return "invalid argument";
    case GN_ENOMEM: return "out of memory";
    case GN_EIO: return "i/o error";
    case GN_EFORMAT: return "format error";
    case GN_ERANGE: return "out of range";
    case GN_ENOTFOUND: return "not found";
    case GN_EDB: return "database error";
    case GN_ESTATE: return "wrong state";
    case GN_ECANCELED: return "interrupted";
    case GN_EBUSY: return "busy";
    case GN_ESOURCE: return "source failed";
    default: return "unknown error";
    }
}
