/* map.c — the default Modbus axis register map and its overrides from device options
 * (modbus_map.h). One table describes every key: where it lives in gn_modbus_map, what
 * it is (input register, holding register, bit, code) and how many registers it spans,
 * so range and overlap checks are written once. */
#include "modbus_map.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

enum { K_IN, K_HOLD, K_BIT, K_CMD, K_CAP };

typedef struct key {
    const char *name;
    size_t off;
    int kind;
    int width; /* registers it spans (K_IN, K_HOLD); profile buffer: 2 · profile_cap */
} key;

#define F(x) offsetof(gn_modbus_map, x)
static const key keys[] = {
    {"reg_position", F(reg_position), K_IN, 2},
    {"reg_velocity", F(reg_velocity), K_IN, 2},
    {"reg_status", F(reg_status), K_IN, 1},
    {"reg_fault", F(reg_fault), K_IN, 1},
    {"reg_target", F(reg_target), K_HOLD, 2},
    {"reg_vmax", F(reg_vmax), K_HOLD, 2},
    {"reg_amax", F(reg_amax), K_HOLD, 2},
    {"reg_profile_dt", F(reg_profile_dt), K_HOLD, 2},
    {"reg_profile_n", F(reg_profile_n), K_HOLD, 1},
    {"reg_profile_delay", F(reg_profile_delay), K_HOLD, 2},
    {"reg_command", F(reg_command), K_HOLD, 1},
    {"reg_profile_base", F(reg_profile_base), K_HOLD, 0},
    {"profile_cap", F(profile_cap), K_CAP, 0},
    {"bit_moving", F(bit_moving), K_BIT, 0},
    {"bit_homed", F(bit_homed), K_BIT, 0},
    {"bit_limit_low", F(bit_limit_low), K_BIT, 0},
    {"bit_limit_high", F(bit_limit_high), K_BIT, 0},
    {"bit_fault", F(bit_fault), K_BIT, 0},
    {"cmd_move", F(cmd_move), K_CMD, 0},
    {"cmd_home", F(cmd_home), K_CMD, 0},
    {"cmd_stop", F(cmd_stop), K_CMD, 0},
    {"cmd_profile", F(cmd_profile), K_CMD, 0},
    {"cmd_clear", F(cmd_clear), K_CMD, 0},
};
#undef F
#define NKEYS (sizeof keys / sizeof keys[0])

static int *field(gn_modbus_map *m, const key *k)
{
    return (int *)((char *)m + k->off);
}

static int get(const gn_modbus_map *m, const key *k)
{
    return *(const int *)((const char *)m + k->off);
}

static int width(const gn_modbus_map *m, const key *k)
{
    return k->off == offsetof(gn_modbus_map, reg_profile_base) ? 2 * m->profile_cap : k->width;
}

void gn_modbus_map_default(gn_modbus_map *m)
{
    memset(m, 0, sizeof *m);
    m->reg_position = 0;
    m->reg_velocity = 2;
    m->reg_status = 4;
    m->reg_fault = 5;
    m->reg_target = 0;
    m->reg_vmax = 2;
    m->reg_amax = 4;
    m->reg_profile_dt = 6;
    m->reg_profile_n = 8;
    m->reg_profile_delay = 9;
    m->reg_command = 11;
    m->reg_profile_base = 12;
    m->profile_cap = 2048;
    m->bit_moving = 0;
    m->bit_homed = 1;
    m->bit_limit_low = 2;
    m->bit_limit_high = 3;
    m->bit_fault = 4;
    m->cmd_move = 1;
    m->cmd_home = 2;
    m->cmd_stop = 3;
    m->cmd_profile = 4;
    m->cmd_clear = 5;
}

int gn_modbus_map_is_key(const char *name)
{
    for (size_t k = 0; k < NKEYS; k++)
        if (strcmp(keys[k].name, name) == 0)
            return 1;
    return 0;
}

int gn_modbus_map_from_opts(gn_modbus_map *m, const gn_dev_config *cfg, gn_err *e)
{
    const char *where = cfg->where ? cfg->where : cfg->name;
    for (size_t k = 0; k < NKEYS; k++) {
        const key *ky = &keys[k];
        double v = 0;
        int rc = gn_dev_opt_double(cfg, ky->name, get(m, ky), &v, e);
        if (rc)
            return rc;
        double lo = 0, hi = 65535;
        if (ky->kind == K_BIT)
            hi = 15;
        else if (ky->kind == K_CMD)
            lo = 1;
        else if (ky->kind == K_CAP)
            lo = 2, hi = 16384;
        if (v != floor(v) || v < lo || v > hi)
            return gn_err_set(e, GN_ERANGE, "%s: %s = %g: expected an integer in %g..%g", where,
                              ky->name, v, lo, hi);
        *field(m, ky) = (int)v;
    }
    /* Registers fit the address space and do not overlap within their table. */
    for (size_t a = 0; a < NKEYS; a++) {
        const key *ka = &keys[a];
        if (ka->kind != K_IN && ka->kind != K_HOLD)
            continue;
        long end = (long)get(m, ka) + width(m, ka);
        if (end > 65536)
            return gn_err_set(e, GN_ERANGE, "%s: %s = %d: its %d registers end beyond 65535", where,
                              ka->name, get(m, ka), width(m, ka));
        for (size_t b = a + 1; b < NKEYS; b++) {
            const key *kb = &keys[b];
            if (kb->kind != ka->kind)
                continue;
            int a0 = get(m, ka), a1 = a0 + width(m, ka), b0 = get(m, kb), b1 = b0 + width(m, kb);
            if (a0 < b1 && b0 < a1)
                return gn_err_set(e, GN_EINVAL, "%s: %s = %d overlaps %s = %d", where, kb->name, b0,
                                  ka->name, a0);
        }
    }
    /* Bits and command codes are distinct. */
    for (size_t a = 0; a < NKEYS; a++)
        for (size_t b = a + 1; b < NKEYS; b++)
            if ((keys[a].kind == K_BIT || keys[a].kind == K_CMD) && keys[b].kind == keys[a].kind &&
                get(m, &keys[a]) == get(m, &keys[b]))
                return gn_err_set(e, GN_EINVAL, "%s: %s = %d is also %s", where, keys[b].name,
                                  get(m, &keys[b]), keys[a].name);
    return 0;
}

static int extent(const gn_modbus_map *m, int kind)
{
    int hi = 0;
    for (size_t k = 0; k < NKEYS; k++)
        if (keys[k].kind == kind && get(m, &keys[k]) + width(m, &keys[k]) > hi)
            hi = get(m, &keys[k]) + width(m, &keys[k]);
    return hi;
}

int gn_modbus_map_inputs(const gn_modbus_map *m)
{
    return extent(m, K_IN);
}

int gn_modbus_map_holdings(const gn_modbus_map *m)
{
    return extent(m, K_HOLD);
}
