/* daemon_int.h — what goniod's own files share and nothing outside daemon/ may use. */
#ifndef GN_DAEMON_INT_H
#define GN_DAEMON_INT_H

#include "daemon.h"

#include <jansson.h>

/* Strict JSON reading (jsonv.c): every problem is "NAME: $.path: what was expected". */
typedef struct gn_jv {
    const char *name; /* file name or "request" for messages */
    gn_err *e;
} gn_jv;

int gn_jv_fail(gn_jv *v, const char *path, const char *fmt, const char *detail);
void gn_jv_path(char *buf, size_t n, const char *parent, const char *key);
/* obj must be an object whose keys are all in the NULL-terminated list. */
int gn_jv_known(gn_jv *v, json_t *obj, const char *path, const char *const *keys);
/* Number in [lo, hi]; absent → dflt, or an error when dflt is NAN (required). */
int gn_jv_num(gn_jv *v, json_t *obj, const char *path, const char *key, double lo, double hi,
              double dflt, double *out);
int gn_jv_int(gn_jv *v, json_t *obj, const char *path, const char *key, long lo, long hi,
              long dflt, int required, long *out);
int gn_jv_bool(gn_jv *v, json_t *obj, const char *path, const char *key, int dflt, int *out);
/* String; absent → *out = NULL (an error when required). */
int gn_jv_str(gn_jv *v, json_t *obj, const char *path, const char *key, int required,
              const char **out);
/* One of names (NULL-terminated); absent → dflt (an error when dflt < 0). */
int gn_jv_enum(gn_jv *v, json_t *obj, const char *path, const char *key,
               const char *const *names, int dflt, int *out);

#endif
