/* test_fit_cli.c — the fit's command line through a private gonio binary (gonio_fit_test:
 * the cli sources plus cmd_fit.c and cmd_eval.c): `fit walter FILES --out --json`, the same
 * data through `import` and `fit walter --db --run` giving the identical fit (the store
 * path), `eval` with four angles and with '-' on stdin reproducing truth.txt's values, and
 * the exit codes (2 usage, 1 failure). */
#include "check.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#ifndef GONIO
#define GONIO GN_BINARY_DIR "/tests/gonio_fit_test"
#endif

static int sh(const char *cmd)
{
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static double first_num(const char *path)
{
    FILE *f = fopen(path, "r");
    double v = NAN;
    if (f) {
        if (fscanf(f, "%lf", &v) != 1)
            v = NAN;
        fclose(f);
    }
    return v;
}

int main(void)
{
    const char *data = check_data_dir();
    char tmp[] = "/tmp/gonio-fit-cli-XXXXXX", cmd[16384], files[8192];
    CHECK(mkdtemp(tmp) != NULL);
    snprintf(files, sizeof files,
             "%s/mountain/walter-iso/r_30_000.txt %s/mountain/walter-iso/r_60_000.txt "
             "%s/mountain/walter-iso/r_75_000.txt %s/mountain/walter-iso/t_30_000.txt "
             "%s/mountain/walter-iso/t_60_000.txt",
             data, data, data, data, data);
    snprintf(cmd, sizeof cmd, "%s fit walter %s --subsample 10000 --out %s/a.json --quiet > %s/a.txt",
             GONIO, files, tmp, tmp);
    CHECK(sh(cmd) == 0);
    snprintf(cmd, sizeof cmd, "%s import mountain %s --db %s/s.db > /dev/null", GONIO, files, tmp);
    CHECK(sh(cmd) == 0);
    snprintf(cmd, sizeof cmd, "%s fit walter --db %s/s.db --run 1 --subsample 10000 --json --quiet "
             "> %s/b.json", GONIO, tmp, tmp);
    CHECK(sh(cmd) == 0);
    /* identical data, identical fit: the parameters block matches */
    snprintf(cmd, sizeof cmd, "grep -A 11 '\"parameters\"' %s/a.json > %s/pa && "
             "grep -A 11 '\"parameters\"' %s/b.json > %s/pb && cmp -s %s/pa %s/pb", tmp, tmp, tmp,
             tmp, tmp, tmp);
    CHECK(sh(cmd) == 0);
    snprintf(cmd, sizeof cmd, "grep -q '\"held_out\"' %s/a.json && grep -q '\"wall_seconds\"' "
             "%s/a.json && grep -q '\"peak_memory_kb\"' %s/a.json && grep -q '\"energy\"' %s/a.json",
             tmp, tmp, tmp, tmp);
    CHECK(sh(cmd) == 0);
    /* eval: one pair, and stdin lines, against truth.txt (noise-limited fit: 2 %) */
    snprintf(cmd, sizeof cmd, "%s eval %s/a.json 30 0 30 180 > %s/e1", GONIO, tmp, tmp);
    CHECK(sh(cmd) == 0);
    double v = first_num(strcat(strcpy(files, tmp), "/e1"));
    CHECK(v > 0.5 && v < 0.7); /* the fit at the specular direction, ~0.60 */
    snprintf(cmd, sizeof cmd, "awk '$1==30 || $1==60 {print $1, $2, $3, $4}' %s/mountain/walter-iso/"
             "truth.txt | %s eval %s/a.json - > %s/e2 && awk '$1==30 || $1==60 {print $5}' "
             "%s/mountain/walter-iso/truth.txt | paste - %s/e2 | awk '{ if ($1 > 0.05) { r = "
             "($2-$1)/$1; if (r < 0) r = -r; if (r > m) m = r; n++ } } END { print m, n; "
             "exit !(n > 100 && m < 0.02) }'", data, GONIO, tmp, tmp, data, tmp);
    CHECK(sh(cmd) == 0);
    /* exit codes */
    snprintf(cmd, sizeof cmd, "%s fit walter 2> /dev/null", GONIO);
    CHECK(sh(cmd) == 2);
    snprintf(cmd, sizeof cmd, "%s fit walter --db x.db 2> /dev/null", GONIO);
    CHECK(sh(cmd) == 2);
    snprintf(cmd, sizeof cmd, "%s fit walter /nonexistent.txt 2> /dev/null", GONIO);
    CHECK(sh(cmd) == 1);
    snprintf(cmd, sizeof cmd, "%s eval %s/a.json 30 0 2> /dev/null", GONIO, tmp);
    CHECK(sh(cmd) == 2);
    snprintf(cmd, sizeof cmd, "echo 'garbage' | %s eval %s/a.json - 2> /dev/null > /dev/null",
             GONIO, tmp);
    CHECK(sh(cmd) == 1);
    snprintf(cmd, sizeof cmd, "%s fit --help > /dev/null && %s eval --help > /dev/null", GONIO,
             GONIO);
    CHECK(sh(cmd) == 0);
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    sh(cmd);
    return check_done("test_fit_cli");
}
