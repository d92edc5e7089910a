/* test_paths.c — the default places of daemon/paths.c for each case of the environment:
 * $GONIO_SOCKET wins for the socket; root gets the system places; another user gets
 * $XDG_RUNTIME_DIR / $XDG_DATA_HOME, then $HOME, then /tmp/gonio-UID and a database in
 * the working directory. Run as root, the non-root cases run with the effective uid
 * 65534 (then root again); run as a user, the root case cannot be had and is left out. */
#include "check.h"
#include "daemon.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int same(const char *got, const char *want)
{
    if (strcmp(got, want) == 0)
        return 1;
    fprintf(stderr, "  got '%s'\n want '%s'\n", got, want);
    return 0;
}

/* The cases of a user that is not root; returns the number of failures. */
static int user_cases(void)
{
    int bad = 0;
    char buf[512], want[512];
    long uid = (long)geteuid();
    setenv("GONIO_SOCKET", "/x/given.sock", 1);
    bad += !same(gn_default_socket(buf, sizeof buf), "/x/given.sock");
    setenv("GONIO_SOCKET", "", 1); /* empty: as if unset */
    setenv("XDG_RUNTIME_DIR", "/run/user/77", 1);
    bad += !same(gn_default_socket(buf, sizeof buf), "/run/user/77/gonio/goniod.sock");
    unsetenv("GONIO_SOCKET");
    setenv("XDG_RUNTIME_DIR", "", 1);
    snprintf(want, sizeof want, "/tmp/gonio-%ld/goniod.sock", uid);
    bad += !same(gn_default_socket(buf, sizeof buf), want);
    unsetenv("XDG_RUNTIME_DIR");
    bad += !same(gn_default_socket(buf, sizeof buf), want);

    setenv("XDG_DATA_HOME", "/d/data", 1);
    setenv("HOME", "/h/me", 1);
    bad += !same(gn_default_db(buf, sizeof buf), "/d/data/gonio/session.db");
    setenv("XDG_DATA_HOME", "", 1);
    bad += !same(gn_default_db(buf, sizeof buf), "/h/me/.local/share/gonio/session.db");
    unsetenv("XDG_DATA_HOME");
    bad += !same(gn_default_db(buf, sizeof buf), "/h/me/.local/share/gonio/session.db");
    setenv("HOME", "", 1);
    bad += !same(gn_default_db(buf, sizeof buf), "gonio-session.db");
    unsetenv("HOME");
    bad += !same(gn_default_db(buf, sizeof buf), "gonio-session.db");
    bad += gn_default_config() != NULL; /* only root reads /etc/gonio/goniod.ini */
    return bad;
}

int main(void)
{
    char buf[512];
    if (geteuid() == 0) {
        setenv("GONIO_SOCKET", "/x/root.sock", 1);
        CHECK(same(gn_default_socket(buf, sizeof buf), "/x/root.sock"));
        unsetenv("GONIO_SOCKET");
        setenv("XDG_RUNTIME_DIR", "/run/user/0", 1); /* root ignores it */
        CHECK(same(gn_default_socket(buf, sizeof buf), "/run/gonio/goniod.sock"));
        setenv("XDG_DATA_HOME", "/d", 1);
        CHECK(same(gn_default_db(buf, sizeof buf), "/var/lib/gonio/session.db"));
        const char *cfg = gn_default_config();
        if (access("/etc/gonio/goniod.ini", R_OK) == 0)
            CHECK(cfg && strcmp(cfg, "/etc/gonio/goniod.ini") == 0);
        else
            CHECK(cfg == NULL);
        /* Another user: the effective uid only, so root comes back afterwards (and
         * the coverage counters are written as the file owner at exit). */
        CHECK(seteuid(65534) == 0);
        if (geteuid() == 65534) {
            CHECK(user_cases() == 0);
            CHECK(seteuid(0) == 0);
        }
    } else {
        CHECK(user_cases() == 0);
    }
    return check_done("test_paths");
}
