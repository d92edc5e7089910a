/* usb_seam.h — the seam under the USB head driver: bulk OUT and bulk IN transfers on an
 * opened head, whatever carries them. Two implementations: seam_libusb.c (the real head
 * through libusb; also what umockdev replays) and seam_tunnel.c (the same frames over TCP
 * to the tunnel simulator sim/wire_usb.c, a test/simulation transport). Control transfers
 * stay inside seam_libusb.c's open (the serial string), out of the hot path. */
#ifndef GN_USB_SEAM_H
#define GN_USB_SEAM_H

#include <stddef.h>
#include <stdint.h>

/* Results of seam calls (why holds the words). */
enum {
    GN_USBS_OK = 0,
    GN_USBS_TIMEOUT = 1, /* nothing within the timeout */
    GN_USBS_GONE = 2,    /* device unplugged (LIBUSB_ERROR_NO_DEVICE/IO, tunnel closed) */
    GN_USBS_FAIL = 3,    /* anything else */
};

/* Which head: by USB ids (and serial when not empty), or over the tunnel when tunnel. */
typedef struct gn_usb_target {
    int vid, pid;
    char serial[64];
    int tunnel;
    char host[64];
    int port;
} gn_usb_target;

typedef struct gn_usb_seam gn_usb_seam;

typedef struct gn_usb_seam_ops {
    /* Write n bytes to ep within timeout s. */
    int (*bulk_out)(gn_usb_seam *s, unsigned ep, const uint8_t *buf, size_t n, double timeout,
                    char *why, size_t wn);
    /* One transfer from ep: up to cap bytes into buf, count in *got. */
    int (*bulk_in)(gn_usb_seam *s, unsigned ep, uint8_t *buf, size_t cap, size_t *got,
                   double timeout, char *why, size_t wn);
    void (*close)(gn_usb_seam *s);
} gn_usb_seam_ops;

/* Implementations put this first in their struct. */
struct gn_usb_seam {
    const gn_usb_seam_ops *ops;
    char serial[64]; /* the serial string read at open ("" if none or unreadable) */
};

/* Find and open the head (claim interface 0). GN_USBS_GONE if no such device is
 * present, GN_USBS_FAIL for other errors; why says which. */
int gn_usb_seam_libusb_open(gn_usb_seam **s, const gn_usb_target *t, char *why, size_t wn);
/* Connect to the tunnel simulator at t->host:t->port within timeout s. GN_USBS_GONE if
 * refused (unplugged simulator). */
int gn_usb_seam_tunnel_open(gn_usb_seam **s, const gn_usb_target *t, double timeout, char *why,
                            size_t wn);

#endif
