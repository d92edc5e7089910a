/* transport_int.h — private to drivers/transport*.c: the opening of each link kind
 * (TCP, tty, libserialport) behind gn_tr, and the one poll-bounded I/O step they share.
 * Every link ends up as a non-blocking file descriptor; libserialport's port object is
 * kept beside it for configuration and closing. */
#ifndef GN_TRANSPORT_INT_H
#define GN_TRANSPORT_INT_H

#include "drivers.h"

struct sp_port;

/* Connect to c->host:c->port within c->timeout; *fd non-blocking, TCP_NODELAY. The
 * message names host and port. */
int gn_tri_tcp_open(const gn_tr_cfg *c, int *fd, gn_err *e);

/* Open c->path as a raw tty (termios: cfmakeraw, c->baud, CLOCAL|CREAD, no flow
 * control), non-blocking. */
int gn_tri_tty_open(const gn_tr_cfg *c, int *fd, gn_err *e);

/* Find the port (by c->path, or the USB port matching c->usb_vid/usb_pid and, when set,
 * c->usb_serial), open it read-write at c->baud 8N1 without flow control; *fd is its
 * handle for poll. */
int gn_tri_sp_open(const gn_tr_cfg *c, struct sp_port **sp, int *fd, gn_err *e);
void gn_tri_sp_close(struct sp_port *sp);

/* Seconds on CLOCK_MONOTONIC (timeouts and pacing are real time). */
double gn_tri_mono(void);

#endif
