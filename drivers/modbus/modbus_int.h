/* modbus_int.h — internal to drivers/modbus/: one libmodbus link (TCP or RTU) with the
 * retry and reconnect policy (protocol.c), used by the axis driver ops (api.c). */
#ifndef GN_MODBUS_INT_H
#define GN_MODBUS_INT_H

#include "modbus_map.h"

#include <modbus/modbus.h>
#include <stdint.h>

typedef struct gn_mbi_link {
    modbus_t *ctx;
    int tcp;       /* 1: TCP (reconnect after any transport error), 0: RTU (flush) */
    int retries;   /* further attempts per request after the first */
    int up;        /* connected */
    char peer[96]; /* "tcp 127.0.0.1:502" / "rtu /dev/ttyUSB0" for connect errors */
} gn_mbi_link;

/* Set both libmodbus timeouts (response and between bytes) to t seconds. */
void gn_mbi_set_timeout(gn_mbi_link *l, double t);

/* Connect (or reconnect): modbus_close first when up. GN_EIO naming the peer. */
int gn_mbi_connect(gn_mbi_link *l, gn_err *e);

/* Read n ≤ 125 input registers from addr (function 04). Transport failures (timeouts,
 * bad CRC, malformed replies, a lost link) are tried again up to l->retries more times,
 * reconnecting first when the link is down (TCP: after every transport failure, which
 * also resynchronises the stream); a Modbus exception reply is final. Errors are GN_EIO
 * "input registers A-B: <libmodbus text> (after N tries)". */
int gn_mbi_read_inputs(gn_mbi_link *l, int addr, int n, uint16_t *out, gn_err *e);

/* Write n ≤ 123 holding registers from addr (function 06 for one, 16 for more); same
 * policy, "holding registers A-B: ...". */
int gn_mbi_write(gn_mbi_link *l, int addr, int n, const uint16_t *v, gn_err *e);

/* 32-bit values in two registers, high word first. */
static inline void gn_mbi_put32(uint16_t *r, uint32_t v)
{
    r[0] = (uint16_t)(v >> 16);
    r[1] = (uint16_t)(v & 0xffffu);
}

static inline uint32_t gn_mbi_get32(const uint16_t *r)
{
    return ((uint32_t)r[0] << 16) | r[1];
}

#endif
