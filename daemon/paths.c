/* paths.c — where goniod and gonio find things by default: as root the system places
 * (/run/gonio, /var/lib/gonio, /etc/gonio), otherwise per-user places, so a non-root
 * user can run a daemon without any set-up. $GONIO_SOCKET overrides the socket. */
#include "daemon.h"

#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

const char *gn_default_socket(char *buf, size_t n)
{
    const char *env = getenv("GONIO_SOCKET");
    const char *xdg = getenv("XDG_RUNTIME_DIR");
    if (env && *env)
        snprintf(buf, n, "%s", env);
    else if (geteuid() == 0)
        snprintf(buf, n, "/run/gonio/goniod.sock");
    else if (xdg && *xdg)
        snprintf(buf, n, "%s/gonio/goniod.sock", xdg);
    else
        snprintf(buf, n, "/tmp/gonio-%ld/goniod.sock", (long)geteuid());
    return buf;
}

const char *gn_default_db(char *buf, size_t n)
{
    const char *home = getenv("HOME"), *xdg = getenv("XDG_DATA_HOME");
    if (geteuid() == 0)
        snprintf(buf, n, "/var/lib/gonio/session.db");
    else if (xdg && *xdg)
        snprintf(buf, n, "%s/gonio/session.db", xdg);
    else if (home && *home)
        snprintf(buf, n, "%s/.local/share/gonio/session.db", home);
    else
        snprintf(buf, n, "gonio-session.db");
    return buf;
}

const char *gn_default_config(void)
{
    return geteuid() == 0 && access("/etc/gonio/goniod.ini", R_OK) == 0 ? "/etc/gonio/goniod.ini"
                                                                       : NULL;
}
