/* transport_tty.c — the termios link of gn_tr: a tty or pty path opened raw (no echo, no
 * line editing, no flow control) at the configured baud. libserialport refuses ptys
 * (notes/drivers.md §2), so the line simulators' pty pairs are reached this way. */
#include "transport_int.h"

#include <errno.h>
#include <fcntl.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

/* The termios speed constant of a baud rate; 0 if it has none. */
static speed_t speed_of(int baud)
{
    static const struct {
        int baud;
        speed_t s;
    } t[] = {{1200, B1200},     {2400, B2400},     {4800, B4800},    {9600, B9600},
             {19200, B19200},   {38400, B38400},   {57600, B57600},  {115200, B115200},
             {230400, B230400}, {460800, B460800}, {921600, B921600}};
    for (size_t k = 0; k < sizeof t / sizeof t[0]; k++)
        if (t[k].baud == baud)
            return t[k].s;
    return 0;
}

int gn_tri_tty_open(const gn_tr_cfg *c, int *fd, gn_err *e)
{
    speed_t sp = speed_of(c->baud);
    if (!sp)
        return gn_err_set(e, GN_EINVAL, "tty %s: baud %d is not a standard rate", c->path, c->baud);
    int f = open(c->path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (f < 0)
        return gn_err_set(e, GN_EIO, "tty %s: open: %s", c->path, strerror(errno));
    struct termios tio;
    if (tcgetattr(f, &tio) < 0) {
        int err = errno;
        close(f);
        return gn_err_set(e, GN_EIO, "tty %s: not a terminal: %s", c->path, strerror(err));
    }
    cfmakeraw(&tio);
    tio.c_cflag |= CLOCAL | CREAD;
    tio.c_cflag &= ~(tcflag_t)CRTSCTS;
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    cfsetispeed(&tio, sp);
    cfsetospeed(&tio, sp);
    if (tcsetattr(f, TCSANOW, &tio) < 0) {
        int err = errno;
        close(f);
        return gn_err_set(e, GN_EIO, "tty %s: tcsetattr: %s", c->path, strerror(err));
    }
    *fd = f;
    return 0;
}
