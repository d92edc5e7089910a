/* test_compile_hash.c — the resume hash (gn_program_hash) follows the program, not the
 * plan text alone: the same plan compiled against two instrument configs that differ in a
 * value that changes the program (the head's speed) hashes differently; identical inputs
 * hash identically; an INI that differs only in a comment, or in a simulator setting the
 * program never sees (detector offset, seed), hashes the same; a different plan text
 * differs. */
#include "check.h"
#include "daemon.h"
#include "sim.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-hash-XXXXXX";

/* Compile the plan against an instrument INI written from text (NULL: built-in). */
static int hash_of(const char *plan_path, const char *ini_text, char hash[17], uint64_t *digest)
{
    gn_sim_config sc;
    gn_sim_config_default(&sc);
    gn_err e;
    gn_err_clear(&e);
    char ini[128];
    if (ini_text) {
        snprintf(ini, sizeof ini, "%s/instr.ini", tmp);
        FILE *f = fopen(ini, "w");
        if (!f)
            return -1;
        fputs(ini_text, f);
        fclose(f);
        int rc = gn_sim_config_load(&sc, ini, NULL, NULL, &e);
        unlink(ini);
        if (rc) {
            fprintf(stderr, "%s\n", e.msg);
            return rc;
        }
    }
    gn_plan p;
    gn_program g;
    if (gn_plan_load(&p, plan_path, &e) || gn_plan_compile(&p, &sc.model, &g, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        return -1;
    }
    snprintf(hash, 17, "%s", g.hash);
    *digest = gn_program_digest(&g);
    gn_program_free(&g);
    gn_plan_free(&p);
    return 0;
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    const char *quick = GN_SOURCE_DIR "/etc/plans/quick.json";
    const char *fast = "[axis.det_axis1]\nvmax = 200\namax = 2000\n";
    const char *fast_comment = "# the head as delivered\n[axis.det_axis1]\n; unchanged\n"
                               "vmax = 200\namax = 2000\n";
    const char *fast_sim_only = "[sim]\nseed = 99\n[detector]\ndark_offset = 3e-5\n"
                                "[axis.det_axis1]\nvmax = 200\namax = 2000\n";
    const char *slow = "[axis.det_axis1]\nvmax = 50\namax = 2000\n";
    char h0[17], h1[17], h2[17], h3[17], h4[17], h5[17];
    uint64_t d0, d1, d2, d3, d4, d5;
    CHECK(hash_of(quick, NULL, h0, &d0) == 0);
    CHECK(hash_of(quick, fast, h1, &d1) == 0);
    CHECK(hash_of(quick, fast_comment, h2, &d2) == 0);
    CHECK(hash_of(quick, fast_sim_only, h3, &d3) == 0);
    CHECK(hash_of(quick, slow, h4, &d4) == 0);
    /* Identical inputs: identical hash (the INI spells out the defaults). */
    CHECK_MSG(strcmp(h0, h1) == 0, "%s vs %s", h0, h1);
    CHECK(d0 == d1);
    /* A comment, or settings the program does not depend on: the same. */
    CHECK_MSG(strcmp(h1, h2) == 0, "%s vs %s", h1, h2);
    CHECK_MSG(strcmp(h1, h3) == 0, "%s vs %s", h1, h3);
    /* A slower head changes the program's timing: another program, another hash. */
    CHECK(d4 != d1);
    CHECK_MSG(strcmp(h1, h4) != 0, "%s vs %s", h1, h4);
    /* Another plan: another hash. */
    CHECK(hash_of(GN_SOURCE_DIR "/etc/plans/two-day-transmitting.json", fast, h5, &d5) == 0);
    CHECK(strcmp(h1, h5) != 0 && d1 != d5);
    rmdir(tmp);
    return check_done("test_compile_hash");
}
