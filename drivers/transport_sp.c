/* transport_sp.c — the libserialport link of gn_tr: find the port by name or by its USB
 * ids (VID:PID and serial number), open it at baud 8N1 without flow control, and expose
 * its handle so gn_tr polls it like any other descriptor. */
#include "transport_int.h"

#include <libserialport.h>
#include <stdio.h>
#include <string.h>

/* libserialport's last error text (a static buffer it owns; copied at once). */
static int sp_fail(gn_err *e, const char *where, const char *what)
{
    char *m = sp_last_error_message();
    gn_err_set(e, GN_EIO, "serial %s: %s: %s", where, what, m ? m : "failed");
    sp_free_error_message(m);
    return GN_EIO;
}

/* The listed port whose USB ids (and serial, if wanted) match; a copy in *out. */
static int find_usb(const gn_tr_cfg *c, struct sp_port **out, char *where, size_t nw, gn_err *e)
{
    struct sp_port **list = NULL;
    if (sp_list_ports(&list) != SP_OK)
        return sp_fail(e, where, "cannot list ports");
    int rc = GN_ENOTFOUND;
    for (size_t k = 0; list[k]; k++) {
        int vid = -1, pid = -1;
        if (sp_get_port_transport(list[k]) != SP_TRANSPORT_USB ||
            sp_get_port_usb_vid_pid(list[k], &vid, &pid) != SP_OK || vid != c->usb_vid ||
            pid != c->usb_pid)
            continue;
        const char *ser = sp_get_port_usb_serial(list[k]);
        if (c->usb_serial[0] && (!ser || strcmp(ser, c->usb_serial) != 0))
            continue;
        if (sp_copy_port(list[k], out) != SP_OK) {
            rc = sp_fail(e, where, "cannot copy the port");
            break;
        }
        snprintf(where, nw, "%s (usb %04x:%04x)", sp_get_port_name(*out), c->usb_vid, c->usb_pid);
        rc = 0;
        break;
    }
    sp_free_port_list(list);
    if (rc == GN_ENOTFOUND)
        gn_err_set(e, rc, "serial %s: no USB serial port with these ids%s", where,
                   c->usb_serial[0] ? " and serial number" : "");
    return rc;
}

int gn_tri_sp_open(const gn_tr_cfg *c, struct sp_port **spp, int *fd, gn_err *e)
{
    char where[224];
    struct sp_port *sp = NULL;
    int rc;
    if (c->path[0]) {
        snprintf(where, sizeof where, "%s", c->path);
        if (sp_get_port_by_name(c->path, &sp) != SP_OK)
            return sp_fail(e, where, "no such port");
    } else {
        snprintf(where, sizeof where, "usb:%04x:%04x%s%s", c->usb_vid, c->usb_pid,
                 c->usb_serial[0] ? ":" : "", c->usb_serial);
        if ((rc = find_usb(c, &sp, where, sizeof where, e)))
            return rc;
    }
    if (sp_open(sp, SP_MODE_READ_WRITE) != SP_OK) {
        sp_fail(e, where, "open");
        sp_free_port(sp);
        return GN_EIO;
    }
    if (sp_set_baudrate(sp, c->baud) != SP_OK || sp_set_bits(sp, 8) != SP_OK ||
        sp_set_parity(sp, SP_PARITY_NONE) != SP_OK || sp_set_stopbits(sp, 1) != SP_OK ||
        sp_set_flowcontrol(sp, SP_FLOWCONTROL_NONE) != SP_OK) {
        sp_fail(e, where, "cannot set baud/8N1/no flow control");
        sp_close(sp);
        sp_free_port(sp);
        return GN_EIO;
    }
    int h = -1;
    if (sp_get_port_handle(sp, &h) != SP_OK || h < 0) {
        sp_fail(e, where, "no handle");
        sp_close(sp);
        sp_free_port(sp);
        return GN_EIO;
    }
    *spp = sp;
    *fd = h;
    return 0;
}

void gn_tri_sp_close(struct sp_port *sp)
{
    if (!sp)
        return;
    sp_close(sp);
    sp_free_port(sp);
}
