/* protocol_scpi.c — the SCPI-style lamp supply's replies (drivers/serial/README.md):
 * the error queue entry, on/off, the lamp status flags, and the current setpoint. */
#include "serial_int.h"

#include <stdio.h>
#include <string.h>
#include <strings.h>

int gn_serp_scpi_error(const char *reply, int *code, char *msg, size_t n)
{
    long c;
    char num[16];
    const char *comma = strchr(reply, ',');
    if (!comma || comma == reply || (size_t)(comma - reply) >= sizeof num)
        return -1;
    snprintf(num, sizeof num, "%.*s", (int)(comma - reply), reply);
    if (gn_serp_int(num, &c) || c < -32768 || c > 32767)
        return -1;
    const char *q = comma + 1;
    size_t len = strlen(q);
    if (len < 2 || q[0] != '"' || q[len - 1] != '"')
        return -1;
    if (n)
        snprintf(msg, n, "%.*s", (int)(len - 2), q + 1);
    *code = (int)c;
    return 0;
}

int gn_serp_scpi_bool(const char *reply, int *on)
{
    if (strcmp(reply, "1") == 0 || strcasecmp(reply, "ON") == 0)
        *on = 1;
    else if (strcmp(reply, "0") == 0 || strcasecmp(reply, "OFF") == 0)
        *on = 0;
    else
        return -1;
    return 0;
}

int gn_serp_lamp_flags(const char *reply, unsigned *flags)
{
    static const struct {
        const char *name;
        unsigned bit;
    } t[] = {{"OFF", 0},
             {"ON", GN_SOURCE_ON},
             {"WARM", GN_SOURCE_WARM},
             {"FAULT", GN_SOURCE_FAULT},
             {"STANDBY", GN_SOURCE_STANDBY}};
    unsigned f = 0;
    const char *p = reply;
    for (;;) {
        const char *end = strchr(p, ',');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        size_t k = 0;
        for (; k < sizeof t / sizeof t[0]; k++)
            if (strlen(t[k].name) == len && strncasecmp(p, t[k].name, len) == 0)
                break;
        if (k == sizeof t / sizeof t[0])
            return -1;
        f |= t[k].bit;
        if (!end)
            break;
        p = end + 1;
    }
    *flags = f;
    return 0;
}

void gn_serp_scpi_curr(char *buf, size_t n, double amps)
{
    snprintf(buf, n, "CURR %.6g", amps);
}
