/* test_tr_sp.c — GN_TR_SERIAL (libserialport) on a umockdev testbed: the hand-written
 * ttyUSB0 under USB device 0403:6001 serial SIM0001 (tests/data/serial/), a handle-ioctl
 * handler answering the modem-line ioctls a pty refuses, and the test acting as the
 * instrument on the pty master. The port is found by USB ids + serial and by path, a
 * query is answered, a wrong serial number is not found. Run under umockdev-wrapper;
 * exits 77 only when umockdev cannot set up, saying why. */
#include "check.h"
#include "drivers.h"

#include <pthread.h>
#include <sys/ioctl.h>
#include <umockdev.h>
#include <unistd.h>

/* TIOCMGET reads back 0 (no modem lines); the setters succeed. Others: not ours. */
static gboolean on_ioctl(UMockdevIoctlBase *base, UMockdevIoctlClient *client, gpointer user)
{
    (void)base;
    (void)user;
    gulong req = umockdev_ioctl_client_get_request(client);
    if (req == TIOCMGET) {
        UMockdevIoctlData *arg = umockdev_ioctl_client_get_arg(client);
        GError *err = NULL;
        UMockdevIoctlData *v = umockdev_ioctl_data_resolve(arg, 0, sizeof(int), &err);
        if (!v) {
            g_clear_error(&err);
            umockdev_ioctl_client_complete(client, -1, EINVAL);
            return TRUE;
        }
        int lines = 0;
        umockdev_ioctl_data_update(v, 0, (guint8 *)&lines, sizeof lines);
        umockdev_ioctl_data_unref(v);
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
    }
    if (req == TIOCMSET || req == TIOCMBIS || req == TIOCMBIC) {
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
    }
    return FALSE;
}

/* The instrument: one command line in, its identity out. */
static void *instrument(void *arg)
{
    int m = *(int *)arg;
    char buf[64];
    size_t n = 0;
    while (n < sizeof buf - 1) {
        ssize_t r = read(m, buf + n, sizeof buf - 1 - n);
        if (r <= 0)
            return NULL;
        n += (size_t)r;
        if (memchr(buf, '\n', n))
            break;
    }
    buf[n] = '\0';
    const char *reply = strcmp(buf, "*IDN?\r\n") == 0 ? "GONIO,SimLockIn,SIM0001\r\n" : "WRONG\r\n";
    (void)!write(m, reply, strlen(reply));
    return NULL;
}

static void query_idn(gn_tr_cfg *c, int master, const char *what)
{
    gn_tr *t = NULL;
    gn_err e;
    gn_err_clear(&e);
    int rc = gn_tr_open(&t, c, what, &e);
    CHECK_MSG(rc == 0, "%s: %s", what, e.msg);
    if (rc)
        return;
    pthread_t th;
    pthread_create(&th, NULL, instrument, &master);
    char line[64];
    gn_err_clear(&e);
    CHECK_MSG(gn_tr_query(t, "*IDN?", line, sizeof line, &e) == 0, "%s: %s", what, e.msg);
    CHECK_MSG(strcmp(line, "GONIO,SimLockIn,SIM0001") == 0, "%s: got '%s'", what, line);
    pthread_join(th, NULL);
    gn_tr_close(t);
}

int main(void)
{
    UMockdevTestbed *tb = umockdev_testbed_new();
    if (!umockdev_in_mock_environment()) {
        fprintf(stderr, "test_tr_sp: not in a umockdev environment (run under "
                        "umockdev-wrapper): skipped\n");
        g_object_unref(tb);
        return 77;
    }
    GError *err = NULL;
    const char *fixture = GN_SOURCE_DIR "/tests/data/serial/ttyUSB0.umockdev";
    if (!umockdev_testbed_add_from_file(tb, fixture, &err)) {
        fprintf(stderr, "test_tr_sp: %s: %s\n", fixture, err->message);
        return 1;
    }
    UMockdevIoctlBase *h = umockdev_ioctl_base_new();
    g_signal_connect(h, "handle-ioctl", G_CALLBACK(on_ioctl), NULL);
    if (!umockdev_testbed_attach_ioctl(tb, "/dev/ttyUSB0", h, &err)) {
        fprintf(stderr, "test_tr_sp: umockdev cannot attach the ioctl handler: %s: skipped\n",
                err->message);
        return 77;
    }
    int master = umockdev_testbed_get_dev_fd(tb, "/dev/ttyUSB0");
    if (master < 0) {
        fprintf(stderr, "test_tr_sp: umockdev gave no pty for /dev/ttyUSB0: skipped\n");
        return 77;
    }

    gn_tr_cfg c = {
        .kind = GN_TR_SERIAL, .usb_vid = 0x0403, .usb_pid = 0x6001, .baud = 115200, .timeout = 0.5};
    snprintf(c.usb_serial, sizeof c.usb_serial, "SIM0001");
    snprintf(c.eol, sizeof c.eol, "\r\n");
    query_idn(&c, master, "by usb id");

    gn_tr_cfg p = c;
    p.usb_vid = p.usb_pid = 0;
    p.usb_serial[0] = '\0';
    snprintf(p.path, sizeof p.path, "/dev/ttyUSB0");
    query_idn(&p, master, "by path");

    /* The same ids through the option parser. */
    gn_dev_opt o[] = {{"port", "serial:usb:0403:6001:SIM0001"},
                      {"eol", "crlf"},
                      {"timeout", "0.5"},
                      {"baud", "115200"}};
    gn_dev_config dc = {.name = "lockin", .opts = o, .nopts = 4, .where = "test:[device.lockin]"};
    gn_tr_cfg q;
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(gn_tr_cfg_from_dev(&q, &dc, "lf", &e) == 0, "%s", e.msg);
    query_idn(&q, master, "from options");

    /* Wrong serial number: not found, and the message says what was looked for. */
    snprintf(c.usb_serial, sizeof c.usb_serial, "SIM9999");
    gn_tr *t = NULL;
    gn_err_clear(&e);
    CHECK(gn_tr_open(&t, &c, "wrong serial", &e) == GN_ENOTFOUND);
    CHECK_MSG(strstr(e.msg, "0403:6001") && strstr(e.msg, "SIM9999"), "%s", e.msg);

    g_object_unref(h);
    g_object_unref(tb);
    return check_done("test_tr_sp");
}
