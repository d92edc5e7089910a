/* check.h — the tiny assertion harness every gonio test program uses: CHECK records a
 * failure with file:line and keeps going, CHECK_NEAR compares with a relative+absolute
 * tolerance, and check_done() turns the count into the exit status ctest reads. */
#ifndef GN_CHECK_H
#define GN_CHECK_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int check_failures;
static int check_count;

#define CHECK(cond)                                                            \
    do {                                                                       \
        check_count++;                                                         \
        if (!(cond)) {                                                         \
            check_failures++;                                                  \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__,   \
                    #cond);                                                    \
        }                                                                      \
    } while (0)

#define CHECK_MSG(cond, ...)                                                   \
    do {                                                                       \
        check_count++;                                                         \
        if (!(cond)) {                                                         \
            check_failures++;                                                  \
            fprintf(stderr, "%s:%d: CHECK failed: %s: ", __FILE__, __LINE__,   \
                    #cond);                                                    \
            fprintf(stderr, __VA_ARGS__);                                      \
            fputc('\n', stderr);                                               \
        }                                                                      \
    } while (0)

/* |a-b| <= abs_tol + rel_tol*|b| ; NaN never passes. */
#define CHECK_NEAR(a, b, rel_tol, abs_tol)                                     \
    do {                                                                       \
        double ca_ = (double)(a), cb_ = (double)(b);                           \
        check_count++;                                                         \
        if (!(fabs(ca_ - cb_) <= (abs_tol) + (rel_tol)*fabs(cb_))) {           \
            check_failures++;                                                  \
            fprintf(stderr, "%s:%d: CHECK_NEAR failed: %s = %.17g, %s = %.17g\n", \
                    __FILE__, __LINE__, #a, ca_, #b, cb_);                     \
        }                                                                      \
    } while (0)

/* Exit status for ctest: 0 if every check held. */
static inline int check_done(const char *name)
{
    if (check_count == 0) {
        fprintf(stderr, "%s: no checks ran\n", name);
        return 1;
    }
    fprintf(stderr, "%s: %d checks, %d failed\n", name, check_count, check_failures);
    return check_failures ? 1 : 0;
}

/* Path of the test data: $GN_DATA_DIR, else the sets gen_mountain wrote into the build
 * tree. Missing data is a failure (exit 1), never a skip. */
static inline const char *check_data_dir(void)
{
    const char *d = getenv("GN_DATA_DIR");
#ifdef GN_DATA_DIR_DEFAULT
    if (!d)
        d = GN_DATA_DIR_DEFAULT;
#endif
    FILE *f = NULL;
    char probe[4096];
    if (d) {
        snprintf(probe, sizeof probe, "%s/mountain/walter-iso/params.json", d);
        f = fopen(probe, "r");
    }
    if (!f) {
        fprintf(stderr, "test data not found in %s (the gn_testdata target writes it)\n",
                d ? d : "(no GN_DATA_DIR)");
        exit(1);
    }
    fclose(f);
    return d;
}

/* The "samples" count of a data set's params.json (what the generator wrote), or -1. */
static inline long long check_data_samples(const char *set)
{
    char path[4096], js[65536];
    snprintf(path, sizeof path, "%s/mountain/%s/params.json", check_data_dir(), set);
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    size_t n = fread(js, 1, sizeof js - 1, f);
    fclose(f);
    js[n] = '\0';
    const char *p = strstr(js, "\"samples\"");
    p = p ? strchr(p, ':') : NULL;
    return p ? strtoll(p + 1, NULL, 10) : -1;
}

#endif
