/* test_pab_data.c — every example file in $GN_DATA_DIR/mountain/<set>/[rt]_TT_PPP.txt:
 * the header matches the file name (incident θ, φ; r/t = hemisphere), #datapoints_in_file
 * equals the samples read, and writing it out and reading it back reproduces every header
 * key and every sample bit for bit. Skips (77) without the shared data. */
#include "pabopto.h"
#include "check.h"

#include <dirent.h>
#include <stdlib.h>
#include <string.h>

static char tmpdir[256];

static int same_bits(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

/* Pass 1: read path, check it against its name, copy it to out. */
static void read_and_copy(const char *path, const char *fname, const char *out)
{
    char hemi;
    int tt, ppp, used = 0;
    if (sscanf(fname, "%c_%d_%d.txt%n", &hemi, &tt, &ppp, &used) != 3 ||
        used != (int)strlen(fname)) {
        CHECK_MSG(0, "%s: unexpected file name", path);
        return;
    }
    gn_err e;
    gn_err_clear(&e);
    gn_pab_reader *r;
    if (gn_pab_open(&r, path, &e)) {
        CHECK_MSG(0, "%s", e.msg);
        return;
    }
    const gn_pab_header *h = gn_pab_header_get(r);
    CHECK_MSG(h->theta_i == tt && h->phi_i == ppp, "%s: incident (%g, %g)", path, h->theta_i,
              h->phi_i);
    CHECK_MSG(h->quantity == GN_PAB_BSDF && h->normalised == 1 && h->channels == 1 &&
                  h->unit == NULL,
              "%s: quantity %d", path, (int)h->quantity);
    CHECK_MSG(h->sample_name && h->sample_name[0] != '"' && h->sample_label, "%s", path);
    CHECK_MSG(h->nkeys > 5 && strcmp(h->keys[0].key, "pgII") == 0, "%s", path);
    CHECK_MSG(h->datapoints > 0, "%s: no #datapoints_in_file", path);

    gn_pab_writer *w;
    if (gn_pab_writer_open(&w, out, h->keys, h->nkeys, h->channels, &e)) {
        CHECK_MSG(0, "%s", e.msg);
        gn_pab_close(r);
        return;
    }
    gn_pab_sample s;
    long n = 0;
    int rc;
    while ((rc = gn_pab_next(r, &s, &e)) == 1) {
        n++;
        if (gn_pab_writer_put(w, &s, &e))
            break;
    }
    CHECK_MSG(rc == 0, "%s: %s", path, e.msg);
    CHECK_MSG(n == h->datapoints, "%s: %ld samples, header says %ld", path, n, h->datapoints);
    CHECK_MSG(gn_pab_hemisphere(r) == hemi, "%s: hemisphere %c", path, gn_pab_hemisphere(r));
    CHECK_MSG(gn_pab_writer_close(w, &e) == 0, "%s", e.msg);
    gn_pab_close(r);
}

/* Pass 2: read the original and the copy in lockstep; everything must be identical. */
static void compare(const char *path, const char *copy)
{
    gn_err e;
    gn_err_clear(&e);
    gn_pab_reader *a, *b;
    if (gn_pab_open(&a, path, &e)) {
        CHECK_MSG(0, "%s", e.msg);
        return;
    }
    if (gn_pab_open(&b, copy, &e)) {
        CHECK_MSG(0, "%s", e.msg);
        gn_pab_close(a);
        return;
    }
    const gn_pab_header *ha = gn_pab_header_get(a), *hb = gn_pab_header_get(b);
    CHECK(ha->nkeys == hb->nkeys);
    for (size_t i = 0; i < ha->nkeys && i < hb->nkeys; i++)
        CHECK_MSG(strcmp(ha->keys[i].key, hb->keys[i].key) == 0 &&
                      strcmp(ha->keys[i].value, hb->keys[i].value) == 0,
                  "%s: key %zu differs", path, i);
    CHECK(strcmp(ha->sample_name, hb->sample_name) == 0);
    CHECK(same_bits(ha->theta_i, hb->theta_i) && same_bits(ha->phi_i, hb->phi_i) &&
          same_bits(ha->upphi, hb->upphi));
    CHECK(ha->quantity == hb->quantity && ha->channels == hb->channels &&
          ha->datapoints == hb->datapoints);
    gn_pab_sample sa, sb;
    long n = 0, diffs = 0;
    for (;;) {
        int ra = gn_pab_next(a, &sa, &e);
        int rb = gn_pab_next(b, &sb, &e);
        if (ra != 1 || rb != 1) {
            CHECK_MSG(ra == 0 && rb == 0, "%s: ends differ (%d, %d) after %ld: %s", path, ra, rb, n,
                      e.msg);
            break;
        }
        n++;
        int same = same_bits(sa.theta, sb.theta) && same_bits(sa.phi, sb.phi) && sa.line == sb.line;
        for (int c = 0; c < ha->channels; c++)
            same = same && same_bits(sa.v[c], sb.v[c]);
        if (!same && diffs++ < 3)
            CHECK_MSG(0, "%s:%ld: sample differs after round trip", path, sa.line);
    }
    CHECK_MSG(diffs == 0, "%s: %ld samples differ", path, diffs);
    CHECK(gn_pab_hemisphere(a) == gn_pab_hemisphere(b));
    gn_pab_close(a);
    gn_pab_close(b);
}

int main(void)
{
    const char *data = check_data_dir();
    const char *base = getenv("TMPDIR");
    snprintf(tmpdir, sizeof tmpdir, "%s/gn_pab_data.XXXXXX", base ? base : "/tmp");
    if (!mkdtemp(tmpdir)) {
        perror("mkdtemp");
        return 1;
    }
    char top[4096];
    snprintf(top, sizeof top, "%s/mountain", data);
    DIR *d = opendir(top);
    CHECK(d != NULL);
    int nfiles = 0, nr = 0, nt = 0;
    struct dirent *de;
    while (d && (de = readdir(d))) {
        if (de->d_name[0] == '.')
            continue;
        char sub[4096 + 256];
        snprintf(sub, sizeof sub, "%s/%s", top, de->d_name);
        DIR *sd = opendir(sub);
        if (!sd)
            continue;
        struct dirent *fe;
        while ((fe = readdir(sd))) {
            const char *f = fe->d_name;
            size_t len = strlen(f);
            if ((f[0] != 'r' && f[0] != 't') || f[1] != '_' || len < 5 ||
                strcmp(f + len - 4, ".txt") != 0)
                continue;
            char path[8192], copy[512];
            snprintf(path, sizeof path, "%s/%s", sub, f);
            snprintf(copy, sizeof copy, "%s/copy.txt", tmpdir);
            read_and_copy(path, f, copy);
            compare(path, copy);
            remove(copy);
            nfiles++;
            if (f[0] == 'r')
                nr++;
            else
                nt++;
        }
        closedir(sd);
    }
    if (d)
        closedir(d);
    remove(tmpdir);
    fprintf(stderr, "test_pab_data: %d files (%d r, %d t)\n", nfiles, nr, nt);
    CHECK(nr > 0 && nt > 0);
    return check_done("test_pab_data");
}
