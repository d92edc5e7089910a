/* seam_libusb.c — the USB seam on libusb: a private libusb context per head, the device
 * found by VID:PID (and the serial string, read once at open by a control transfer; an
 * unreadable string counts as empty, as under umockdev), interface 0 claimed, then
 * synchronous bulk transfers with a timeout. LIBUSB_ERROR_NO_DEVICE and _IO mean the
 * head is gone (the driver reopens it on its next op). */
#include "usb_seam.h"

#include <libusb.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct lu_seam {
    gn_usb_seam base;
    libusb_context *ctx;
    libusb_device_handle *h;
} lu_seam;

static int map_err(int rc)
{
    if (rc == LIBUSB_ERROR_TIMEOUT)
        return GN_USBS_TIMEOUT;
    if (rc == LIBUSB_ERROR_NO_DEVICE || rc == LIBUSB_ERROR_IO)
        return GN_USBS_GONE;
    return GN_USBS_FAIL;
}

/* libusb timeouts are ms and 0 means forever: at least 1 ms. */
static unsigned to_ms(double timeout)
{
    double ms = ceil(timeout * 1000);
    return ms < 1 ? 1 : ms > 3.6e6 ? 3600000u : (unsigned)ms;
}

static int lu_out(gn_usb_seam *s, unsigned ep, const uint8_t *buf, size_t n, double timeout,
                  char *why, size_t wn)
{
    lu_seam *l = (lu_seam *)s;
    int done = 0;
    int rc = libusb_bulk_transfer(l->h, (unsigned char)ep, (unsigned char *)buf, (int)n, &done,
                                  to_ms(timeout));
    if (rc == 0 && (size_t)done == n)
        return GN_USBS_OK;
    if (rc == 0) {
        snprintf(why, wn, "bulk OUT 0x%02x: %d of %zu bytes sent", ep, done, n);
        return GN_USBS_FAIL;
    }
    snprintf(why, wn, "bulk OUT 0x%02x: %s (%s)", ep, libusb_error_name(rc), libusb_strerror(rc));
    return map_err(rc);
}

static int lu_in(gn_usb_seam *s, unsigned ep, uint8_t *buf, size_t cap, size_t *got, double timeout,
                 char *why, size_t wn)
{
    lu_seam *l = (lu_seam *)s;
    int done = 0;
    *got = 0;
    int rc = libusb_bulk_transfer(l->h, (unsigned char)ep, buf, (int)cap, &done, to_ms(timeout));
    if (rc == 0) {
        *got = (size_t)done;
        return GN_USBS_OK;
    }
    snprintf(why, wn, "bulk IN 0x%02x: %s (%s)", ep, libusb_error_name(rc), libusb_strerror(rc));
    return map_err(rc);
}

static void lu_close(gn_usb_seam *s)
{
    lu_seam *l = (lu_seam *)s;
    if (!l)
        return;
    if (l->h) {
        libusb_release_interface(l->h, 0);
        libusb_close(l->h);
    }
    if (l->ctx)
        libusb_exit(l->ctx);
    free(l);
}

static const gn_usb_seam_ops lu_ops = {lu_out, lu_in, lu_close};

/* The serial string of an open device into buf ("" when it has none or it cannot be
 * read: umockdev 0.17.16 does not replay control transfers that read data). */
static void read_serial(libusb_device_handle *h, int index, char *buf, size_t n)
{
    buf[0] = 0;
    if (index <= 0)
        return;
    unsigned char s[64];
    int rc = libusb_get_string_descriptor_ascii(h, (uint8_t)index, s, sizeof s - 1);
    if (rc > 0) {
        s[rc] = 0;
        snprintf(buf, n, "%s", (const char *)s);
    }
}

int gn_usb_seam_libusb_open(gn_usb_seam **out, const gn_usb_target *t, char *why, size_t wn)
{
    *out = NULL;
    lu_seam *l = calloc(1, sizeof *l);
    if (!l) {
        snprintf(why, wn, "out of memory");
        return GN_USBS_FAIL;
    }
    l->base.ops = &lu_ops;
    int rc = libusb_init(&l->ctx);
    if (rc) {
        l->ctx = NULL;
        snprintf(why, wn, "libusb_init: %s", libusb_error_name(rc));
        lu_close(&l->base);
        return GN_USBS_FAIL;
    }
    libusb_device **list = NULL;
    ssize_t nd = libusb_get_device_list(l->ctx, &list);
    if (nd < 0) {
        snprintf(why, wn, "libusb_get_device_list: %s", libusb_error_name((int)nd));
        lu_close(&l->base);
        return GN_USBS_FAIL;
    }
    int matched = 0, last_rc = 0;
    for (ssize_t k = 0; k < nd && !l->h; k++) {
        struct libusb_device_descriptor dd;
        if (libusb_get_device_descriptor(list[k], &dd) || dd.idVendor != t->vid ||
            dd.idProduct != t->pid)
            continue;
        matched++;
        libusb_device_handle *h = NULL;
        if ((rc = libusb_open(list[k], &h))) {
            last_rc = rc;
            continue;
        }
        char serial[64];
        read_serial(h, dd.iSerialNumber, serial, sizeof serial);
        if (t->serial[0] && strcmp(serial, t->serial) != 0) {
            libusb_close(h);
            continue;
        }
        if ((rc = libusb_claim_interface(h, 0))) {
            last_rc = rc;
            libusb_close(h);
            continue;
        }
        l->h = h;
        snprintf(l->base.serial, sizeof l->base.serial, "%s", serial);
    }
    libusb_free_device_list(list, 1);
    if (l->h) {
        *out = &l->base;
        return GN_USBS_OK;
    }
    int res = GN_USBS_GONE;
    if (last_rc) {
        snprintf(why, wn, "%04x:%04x: open or claim failed: %s (%s)", t->vid, t->pid,
                 libusb_error_name(last_rc), libusb_strerror(last_rc));
        res = GN_USBS_FAIL;
    } else if (matched)
        snprintf(why, wn, "%04x:%04x: %d device(s), none with serial '%s'", t->vid, t->pid, matched,
                 t->serial);
    else
        snprintf(why, wn, "no USB device %04x:%04x present", t->vid, t->pid);
    lu_close(&l->base);
    return res;
}
