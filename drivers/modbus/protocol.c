/* protocol.c — register reads and writes over one libmodbus link, with the retry policy
 * of the Modbus drivers: a request that fails in transport (timeout, bad CRC, garbage,
 * lost connection) is sent again up to `retries` more times, reconnecting first when the
 * link is down; an exception reply is the controller's answer and is not repeated.
 * Every error names the register range and carries modbus_strerror's text. */
#include "modbus_int.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>

void gn_mbi_set_timeout(gn_mbi_link *l, double t)
{
    if (!(t > 0))
        t = 0.5;
    uint32_t s = (uint32_t)t, us = (uint32_t)((t - s) * 1e6);
    if (s == 0 && us == 0)
        us = 1000;
    modbus_set_response_timeout(l->ctx, s, us);
    modbus_set_byte_timeout(l->ctx, s, us);
}

int gn_mbi_connect(gn_mbi_link *l, gn_err *e)
{
    if (l->up) {
        modbus_close(l->ctx);
        l->up = 0;
    }
    if (modbus_connect(l->ctx) == -1)
        return gn_err_set(e, GN_EIO, "connect to %s: %s", l->peer, modbus_strerror(errno));
    l->up = 1;
    return 0;
}

/* An exception reply (illegal address, server failure, ...): the controller answered. */
static int is_exception(int err)
{
    return err > MODBUS_ENOBASE && err <= EMBXGTAR;
}

enum { OP_READ, OP_WRITE };

/* One request with the retry policy; see modbus_int.h. */
static int request(gn_mbi_link *l, int op, int addr, int n, uint16_t *buf, gn_err *e)
{
    const char *what = op == OP_READ ? "input registers" : "holding registers";
    int err = 0, tries = 0;
    const char *stage = "";
    for (int k = 0; k <= l->retries; k++) {
        tries++;
        if (!l->up) {
            if (modbus_connect(l->ctx) == -1) {
                err = errno;
                stage = "reconnect: ";
                continue;
            }
            l->up = 1;
        }
        int rc;
        if (op == OP_READ)
            rc = modbus_read_input_registers(l->ctx, addr, n, buf);
        else if (n == 1)
            rc = modbus_write_register(l->ctx, addr, buf[0]);
        else
            rc = modbus_write_registers(l->ctx, addr, n, buf);
        if (rc == n || (op == OP_WRITE && n == 1 && rc == 1))
            return 0;
        err = rc < 0 ? errno : EMBMDATA;
        stage = "";
        if (is_exception(err))
            return gn_err_set(e, GN_EIO, "%s %d-%d: exception reply: %s", what, addr, addr + n - 1,
                              modbus_strerror(err));
        if (l->tcp || err == ECONNRESET || err == EPIPE || err == EBADF) {
            modbus_close(l->ctx); /* lost, or out of step: a new connection resynchronises */
            l->up = 0;
        } else {
            modbus_flush(l->ctx);
        }
    }
    return gn_err_set(e, GN_EIO, "%s %d-%d: %s%s (%d %s)", what, addr, addr + n - 1, stage,
                      modbus_strerror(err), tries, tries == 1 ? "try" : "tries");
}

int gn_mbi_read_inputs(gn_mbi_link *l, int addr, int n, uint16_t *out, gn_err *e)
{
    if (n < 1 || n > MODBUS_MAX_READ_REGISTERS)
        return gn_err_set(e, GN_EINVAL, "input registers %d-%d: %d registers in one read", addr,
                          addr + n - 1, n);
    return request(l, OP_READ, addr, n, out, e);
}

int gn_mbi_write(gn_mbi_link *l, int addr, int n, const uint16_t *v, gn_err *e)
{
    if (n < 1 || n > MODBUS_MAX_WRITE_REGISTERS)
        return gn_err_set(e, GN_EINVAL, "holding registers %d-%d: %d registers in one write", addr,
                          addr + n - 1, n);
    return request(l, OP_WRITE, addr, n, (uint16_t *)v, e);
}
