/* protocol_shutter.c — the shutter controller's replies (drivers/serial/README.md):
 * STATE? and ERR?. */
#include "serial_int.h"

#include <stdio.h>
#include <string.h>

int gn_serp_shutter_state(const char *reply)
{
    if (strcmp(reply, "OPEN") == 0)
        return GN_SERP_OPEN;
    if (strcmp(reply, "CLOSED") == 0)
        return GN_SERP_CLOSED;
    if (strcmp(reply, "MOVING") == 0)
        return GN_SERP_MOVING;
    return -1;
}

int gn_serp_shutter_err(const char *reply, int *code, char *msg, size_t n)
{
    long c;
    const char *comma = strchr(reply, ',');
    char num[16];
    if (!comma) {
        if (gn_serp_int(reply, &c) || c != 0)
            return -1;
        *code = 0;
        if (n)
            msg[0] = '\0';
        return 0;
    }
    if (comma == reply || (size_t)(comma - reply) >= sizeof num)
        return -1;
    snprintf(num, sizeof num, "%.*s", (int)(comma - reply), reply);
    if (gn_serp_int(num, &c) || c <= 0 || c > 9999)
        return -1;
    *code = (int)c;
    if (n)
        snprintf(msg, n, "%s", comma + 1);
    return 0;
}
