/* usb.h — internal extras of the "usb" detector driver beyond the gn_detector_ops
 * table (tests, benchmarks). */
#ifndef GN_USB_H
#define GN_USB_H

#include "drivers.h"
#include "protocol.h"

/* The IDENT answer read at open (model, serial, firmware) and the serial string from the
 * USB descriptor (empty over the tunnel, or when unreadable). d must be a "usb" device. */
void gn_usb_detector_ident(const gn_dev *d, gn_usb_ident *id, char *usb_serial, size_t n);

#endif
