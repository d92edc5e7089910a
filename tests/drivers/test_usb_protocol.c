/* test_usb_protocol.c — the USB head's frames (drivers/usb/protocol.c) against bytes
 * written out by hand from the README's layout: request and reply headers, every payload,
 * little-endian f64, and the rejections (short frame, wrong cmd, wrong seq, bad length). */
#include "check.h"
#include "usb/protocol.h"

static void test_request(void)
{
    uint8_t b[64];
    gn_usb_config c = {-1, 10000, 250000}; /* auto gain, 10 ms, 250 Hz */
    uint8_t p[GN_USB_CONFIG_SIZE];
    CHECK(gn_usb_config_encode(p, &c) == 10);
    const uint8_t want_p[10] = {0xff, 0x00, 0x10, 0x27, 0x00, 0x00, 0x90, 0xd0, 0x03, 0x00};
    CHECK(memcmp(p, want_p, 10) == 0);
    size_t n = gn_usb_req_build(b, sizeof b, GN_USB_CONFIGURE, 7, p, 10);
    const uint8_t want[14] = {0x02, 0x07, 0x0a, 0x00, 0xff, 0x00, 0x10,
                              0x27, 0x00, 0x00, 0x90, 0xd0, 0x03, 0x00};
    CHECK(n == 14 && memcmp(b, want, 14) == 0);
    CHECK(gn_usb_req_build(b, 13, GN_USB_CONFIGURE, 7, p, 10) == 0);
    /* Parse back from the hand bytes. */
    unsigned cmd, seq;
    const uint8_t *pl;
    size_t len;
    char why[128];
    CHECK(gn_usb_req_parse(want, 14, &cmd, &seq, &pl, &len, why, sizeof why) == 0);
    CHECK(cmd == 2 && seq == 7 && len == 10 && pl == want + 4);
    gn_usb_config d;
    CHECK(gn_usb_config_decode(pl, len, &d) == 0);
    CHECK(d.gain == -1 && d.integ_us == 10000 && d.rate_mhz == 250000);
    CHECK(gn_usb_config_decode(pl, 9, &d) == -1);
    CHECK(gn_usb_req_parse(want, 3, &cmd, &seq, &pl, &len, why, sizeof why) == -1);
    CHECK(strstr(why, "short") != NULL);
    CHECK(gn_usb_req_parse(want, 13, &cmd, &seq, &pl, &len, why, sizeof why) == -1);
    /* READ request: no payload. */
    n = gn_usb_req_build(b, sizeof b, GN_USB_READ, 0xfe, NULL, 0);
    const uint8_t rd[4] = {0x03, 0xfe, 0x00, 0x00};
    CHECK(n == 4 && memcmp(b, rd, 4) == 0);
    /* STREAM_READ of 256. */
    n = gn_usb_sreq_encode(p, 256);
    CHECK(n == 2 && p[0] == 0x00 && p[1] == 0x01);
}

static void test_reply(void)
{
    /* READ reply: value 1.25 µA = 0x3FF4000000000000, gain 3, flags saturated|ranged. */
    const uint8_t f[16] = {0x83, 0x05, 0x00, 0x00, 0x0a, 0x00, 0x00, 0x00,
                           0x00, 0x00, 0x00, 0x00, 0xf4, 0x3f, 0x03, 0x03};
    unsigned st;
    const uint8_t *pl;
    size_t len;
    char why[128];
    CHECK(gn_usb_rep_parse(f, 16, GN_USB_READ, 5, &st, &pl, &len, why, sizeof why) == 0);
    CHECK(st == 0 && len == 10);
    gn_usb_sample s;
    CHECK(gn_usb_read_decode(pl, len, &s) == 0);
    CHECK(s.value == 1.25 && s.gain == 3 && s.flags == 3 && s.tick == 0);
    uint8_t b[64], p[16];
    CHECK(gn_usb_read_encode(p, &s) == 10);
    CHECK(gn_usb_rep_build(b, sizeof b, GN_USB_READ, 5, 0, p, 10) == 16);
    CHECK(memcmp(b, f, 16) == 0);
    /* Rejections: wrong seq, wrong cmd, short frame, length field off. */
    CHECK(gn_usb_rep_parse(f, 16, GN_USB_READ, 6, &st, &pl, &len, why, sizeof why) == -1);
    CHECK(strstr(why, "seq 5, expected 6") != NULL);
    CHECK(gn_usb_rep_parse(f, 16, GN_USB_IDENT, 5, &st, &pl, &len, why, sizeof why) == -1);
    CHECK(strstr(why, "0x83, expected 0x81") != NULL);
    CHECK(gn_usb_rep_parse(f, 5, GN_USB_READ, 5, &st, &pl, &len, why, sizeof why) == -1);
    CHECK(strstr(why, "short") != NULL);
    CHECK(gn_usb_rep_parse(f, 15, GN_USB_READ, 5, &st, &pl, &len, why, sizeof why) == -1);
    CHECK(strstr(why, "length") != NULL);
    /* Status reply (error 3, streaming) with status field 4. */
    const uint8_t g[9] = {0x87, 0x01, 0x04, 0x00, 0x03, 0x00, 0x03, 0x00, 0x01};
    CHECK(gn_usb_rep_parse(g, 9, GN_USB_STATUS, 1, &st, &pl, &len, why, sizeof why) == 0);
    CHECK(st == 4 && len == 3);
    unsigned err;
    int streaming;
    CHECK(gn_usb_status_decode(pl, len, &err, &streaming) == 0 && err == 3 && streaming == 1);
}

static void test_ident_stream(void)
{
    /* IDENT payload: "PH-1", "A42", firmware 1.2.3. */
    uint8_t want[36] = {'P', 'H', '-', '1'};
    want[16] = 'A';
    want[17] = '4';
    want[18] = '2';
    want[32] = 0x03;
    want[33] = 0x02;
    want[34] = 0x01;
    gn_usb_ident id = {"PH-1", "A42", 0x010203};
    uint8_t p[36];
    CHECK(gn_usb_ident_encode(p, &id) == 36 && memcmp(p, want, 36) == 0);
    gn_usb_ident d;
    CHECK(gn_usb_ident_decode(want, 36, &d) == 0);
    CHECK(strcmp(d.model, "PH-1") == 0 && strcmp(d.serial, "A42") == 0 && d.firmware == 0x010203);
    /* A 16-character model keeps all 16 and is terminated. */
    memset(want, 'M', 16);
    CHECK(gn_usb_ident_decode(want, 36, &d) == 0 && strlen(d.model) == 16);
    CHECK(gn_usb_ident_decode(want, 35, &d) == -1);
    /* Stream payload: 2 readings, tick 0 value -0.5 (0xBFE0...), tick 258 value 2 (0x4000...). */
    /* clang-format off */
    const uint8_t sp[30] = {0x02, 0x00,
                            0x00, 0x00, 0x00, 0x00, 0, 0, 0, 0, 0, 0, 0xe0, 0xbf, 0x05, 0x00,
                            0x02, 0x01, 0x00, 0x00, 0, 0, 0, 0, 0, 0, 0x00, 0x40, 0x04, 0x02};
    /* clang-format on */
    gn_usb_sample s[4];
    size_t n;
    CHECK(gn_usb_stream_decode(sp, 30, s, 4, &n) == 0 && n == 2);
    CHECK(s[0].tick == 0 && s[0].value == -0.5 && s[0].gain == 5 && s[0].flags == 0);
    CHECK(s[1].tick == 258 && s[1].value == 2.0 && s[1].gain == 4 && s[1].flags == 2);
    uint8_t b[64];
    CHECK(gn_usb_stream_encode(b, s, 2) == 30 && memcmp(b, sp, 30) == 0);
    CHECK(gn_usb_stream_decode(sp, 29, s, 4, &n) == -1 && n == 0);
    CHECK(gn_usb_stream_decode(sp, 30, s, 1, &n) == -1); /* more than the caller's room */
    char nb[16];
    CHECK(strcmp(gn_usb_cmd_name(GN_USB_STREAM_READ, nb, sizeof nb), "STREAM_READ") == 0);
    CHECK(strcmp(gn_usb_cmd_name(0x42, nb, sizeof nb), "cmd 0x42") == 0);
}

int main(void)
{
    test_request();
    test_reply();
    test_ident_stream();
    return check_done("test_usb_protocol");
}
