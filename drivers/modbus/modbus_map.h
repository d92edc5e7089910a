/* modbus_map.h — the register map of a Modbus axis controller: where the driver
 * (drivers/modbus/) reads the controller's state and writes its commands, and where the
 * wire-level simulator (sim/wire_modbus.c) keeps them. Both sides take the same default
 * map, so the simulator always speaks what the driver expects; a real controller's map
 * is given in the device section's reg_* / bit_* / cmd_* options (README.md here).
 *
 * Input registers (function 04, read-only) hold what the controller reports; holding
 * registers (03/06/16) what the client commands. 32-bit values take two registers,
 * high word first. */
#ifndef GN_MODBUS_MAP_H
#define GN_MODBUS_MAP_H

#include "drivers.h"

#include <stdint.h>

typedef struct gn_modbus_map {
    /* input registers */
    int reg_position; /* int32 counts */
    int reg_velocity; /* int32 counts/s */
    int reg_status;   /* uint16 status bits */
    int reg_fault;    /* uint16 fault code (0 = none) */
    /* holding registers */
    int reg_target;        /* int32 counts */
    int reg_vmax;          /* int32 counts/s */
    int reg_amax;          /* int32 counts/s² */
    int reg_profile_dt;    /* uint32 µs between profile points */
    int reg_profile_n;     /* uint16 number of profile points */
    int reg_profile_delay; /* uint32 µs from the profile command to the first point */
    int reg_command;       /* uint16 command code; the controller clears it once acted on */
    int reg_profile_base;  /* profile_cap int32 points */
    int profile_cap;
    /* status bit numbers (0..15) */
    int bit_moving, bit_homed, bit_limit_low, bit_limit_high, bit_fault;
    /* command codes (1..65535) */
    int cmd_move, cmd_home, cmd_stop, cmd_profile, cmd_clear;
} gn_modbus_map;

/* Fault codes the simulator reports in reg_fault (a real controller has its own). */
enum {
    GN_MODBUS_FAULT_STATE = 1,   /* command refused in this state (not homed, moving) */
    GN_MODBUS_FAULT_RANGE = 2,   /* target, limit or profile point out of range */
    GN_MODBUS_FAULT_INVALID = 3, /* malformed command (bad n, dt, profile start) */
    GN_MODBUS_FAULT_UNKNOWN = 4, /* unknown command code */
    GN_MODBUS_FAULT_DEVICE = 5,  /* any other device error */
    GN_MODBUS_FAULT_DRIVE = 6,   /* drive fault (stall) reported by the axis: home it */
};

/* The default map (README.md):
 *   input    0-1 position, 2-3 velocity, 4 status, 5 fault code
 *   holding  0-1 target, 2-3 vmax, 4-5 amax, 6-7 profile dt, 8 profile n,
 *            9-10 profile delay, 11 command, 12.. profile buffer (2048 points)
 *   bits     moving 0, homed 1, limit_low 2, limit_high 3, fault 4
 *   commands move 1, home 2, stop 3, profile 4, clear 5 */
void gn_modbus_map_default(gn_modbus_map *m);

/* Override the default with the reg_* / profile_cap / bit_* / cmd_* options of cfg.
 * Checks ranges (registers 0..65535, bits 0..15, codes 1..65535, distinct codes and bits,
 * no overlapping registers); an error names cfg->where and the key. */
int gn_modbus_map_from_opts(gn_modbus_map *m, const gn_dev_config *cfg, gn_err *e);

/* Number of input / holding registers a server needs for m (highest address + 1). */
int gn_modbus_map_inputs(const gn_modbus_map *m);
int gn_modbus_map_holdings(const gn_modbus_map *m);

/* 1 if name is one of the map's option keys. */
int gn_modbus_map_is_key(const char *name);

#endif
