/* test_cli_plan_ini.c — `gonio plan check` reads the same instrument INI as goniod and
 * gonio sim: every example plan in etc/plans/ checks against the example etc/sim.ini
 * (issue 8 §4: its [sample] section was refused), while a bad [sample] is still refused
 * naming the file. */
#include "check.h"
#include "cli_run.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char tmp[] = "/tmp/gn-test-cliplanini-XXXXXX";

static void write_file(const char *name, const char *text)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", tmp, name);
    FILE *f = fopen(p, "w");
    if (!f)
        exit(1);
    fputs(text, f);
    fclose(f);
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    static cli_result r;
    DIR *d = opendir(GN_SOURCE_DIR "/etc/plans");
    CHECK(d != NULL);
    int plans = 0;
    for (struct dirent *de; d && (de = readdir(d));) {
        size_t n = strlen(de->d_name);
        if (n < 6 || strcmp(de->d_name + n - 5, ".json") != 0)
            continue;
        plans++;
        cli_run(&r, tmp, "plan check %s/etc/plans/%s --instrument %s/etc/sim.ini", GN_SOURCE_DIR,
                de->d_name, GN_SOURCE_DIR);
        CHECK_MSG(r.status == 0, "%s: exit %d: %s", de->d_name, r.status, r.err);
        CHECK_MSG(strstr(r.out, "duration") != NULL, "%s: %s", de->d_name, r.out);
    }
    if (d)
        closedir(d);
    CHECK(plans >= 3);

    /* The [sample] section is checked, not ignored. */
    write_file("model.ini", "[sample]\nmodel = nope\n");
    cli_run(&r, tmp, "plan check %s/etc/plans/quick.json --instrument %s/model.ini", GN_SOURCE_DIR,
            tmp);
    CHECK_MSG(r.status == 1 && strstr(r.err, "model.ini:2: [sample] model:") != NULL, "%s", r.err);
    write_file("alpha.ini", "[sample]\nmodel = walter\nalpha_r = -1\n");
    cli_run(&r, tmp, "plan check %s/etc/plans/quick.json --instrument %s/alpha.ini", GN_SOURCE_DIR,
            tmp);
    CHECK_MSG(r.status == 1 && strstr(r.err, "alpha.ini: [sample]: ") != NULL, "%s", r.err);
    write_file("key.ini", "[sample]\nmodel = walter\nalbedo = 0.3\n");
    cli_run(&r, tmp, "plan check %s/etc/plans/quick.json --instrument %s/key.ini", GN_SOURCE_DIR,
            tmp);
    CHECK_MSG(r.status == 1 && strstr(r.err, "key.ini:3: [sample] albedo") != NULL, "%s", r.err);

    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", tmp);
    return check_done("test_cli_plan_ini");
}
