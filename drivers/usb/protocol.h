/* protocol.h — the USB photometer head's binary frames (drivers/usb/README.md): request
 * [u8 cmd][u8 seq][u16 len][payload], reply [u8 cmd|0x80][u8 seq][u16 status][u16 len]
 * [payload], all little-endian. Pure build/parse functions shared by the driver (api.c)
 * and the tunnel simulator (sim/wire_usb.c); no I/O here. */
#ifndef GN_USB_PROTOCOL_H
#define GN_USB_PROTOCOL_H

#include <stddef.h>
#include <stdint.h>

#define GN_USB_VID 0x1209 /* pid.codes test range */
#define GN_USB_PID 0x4711
#define GN_USB_EP_OUT 0x02
#define GN_USB_EP_IN 0x81
#define GN_USB_REQ_HDR 4
#define GN_USB_REP_HDR 6
#define GN_USB_FRAME_MAX 4096 /* every bulk IN is submitted with this buffer length */
#define GN_USB_STREAM_MAX 256 /* readings per STREAM_READ reply */
#define GN_USB_SAMPLE_SIZE 14 /* u32 tick, f64 value, u8 gain, u8 flags */
#define GN_USB_IDENT_SIZE 36  /* char model[16], char serial[16], u32 firmware */
#define GN_USB_CONFIG_SIZE 10 /* i8 gain, u8 0, u32 integ_us, u32 rate_mhz */
#define GN_USB_READ_SIZE 10   /* f64 value, u8 gain, u8 flags */
#define GN_USB_STATUS_SIZE 3  /* u16 last error status, u8 streaming */

enum gn_usb_cmd {
    GN_USB_IDENT = 0x01,
    GN_USB_CONFIGURE = 0x02,
    GN_USB_READ = 0x03,
    GN_USB_STREAM_START = 0x04,
    GN_USB_STREAM_READ = 0x05,
    GN_USB_STREAM_STOP = 0x06,
    GN_USB_STATUS = 0x07,
};

/* Reply status codes. */
enum gn_usb_status {
    GN_USB_ST_OK = 0,
    GN_USB_ST_BADCMD = 1, /* unknown command */
    GN_USB_ST_BADLEN = 2, /* payload length wrong for the command */
    GN_USB_ST_RANGE = 3,  /* a parameter out of range */
    GN_USB_ST_STATE = 4,  /* not allowed now (streaming, not streaming) */
    GN_USB_ST_FAULT = 5,  /* the head's electronics failed */
};

/* Reading flags on the wire. */
enum { GN_USB_F_SATURATED = 1u << 0, GN_USB_F_RANGED = 1u << 1 };

typedef struct gn_usb_ident {
    char model[17], serial[17]; /* NUL-terminated (16 bytes on the wire, NUL-padded) */
    uint32_t firmware;          /* 0x00MMmmpp */
} gn_usb_ident;

typedef struct gn_usb_config {
    int gain;          /* -1 auto, else 0..127 */
    uint32_t integ_us; /* integration time, µs */
    uint32_t rate_mhz; /* stream rate, mHz */
} gn_usb_config;

typedef struct gn_usb_sample {
    uint32_t tick; /* 1/rate periods since STREAM_START (0 for READ) */
    double value;  /* µA */
    int gain;
    unsigned flags; /* GN_USB_F_* */
} gn_usb_sample;

/* "IDENT", "CONFIGURE", ...; "cmd 0x%02x" style for unknown ones (buf of ≥ 16). */
const char *gn_usb_cmd_name(unsigned cmd, char *buf, size_t n);
const char *gn_usb_status_name(unsigned status);

/* Build a request frame into buf (cap bytes); returns its size, 0 if it does not fit. */
size_t gn_usb_req_build(uint8_t *buf, size_t cap, unsigned cmd, unsigned seq,
                        const uint8_t *payload, size_t len);
/* Split a request frame. 0, or -1 with why (short frame, length field ≠ bytes). */
int gn_usb_req_parse(const uint8_t *buf, size_t n, unsigned *cmd, unsigned *seq,
                     const uint8_t **payload, size_t *len, char *why, size_t wn);
size_t gn_usb_rep_build(uint8_t *buf, size_t cap, unsigned cmd, unsigned seq, unsigned status,
                        const uint8_t *payload, size_t len);
/* Check a reply to request (cmd, seq): reply cmd must be cmd|0x80, seq equal, the frame at
 * least the header and its length field equal to the bytes after it. 0, or -1 with why. */
int gn_usb_rep_parse(const uint8_t *buf, size_t n, unsigned cmd, unsigned seq, unsigned *status,
                     const uint8_t **payload, size_t *len, char *why, size_t wn);

/* Payload encoders write exactly their *_SIZE bytes (stream: 2 + 14·n) and return it;
 * decoders return 0, or -1 when len is wrong. */
size_t gn_usb_ident_encode(uint8_t *p, const gn_usb_ident *id);
int gn_usb_ident_decode(const uint8_t *p, size_t len, gn_usb_ident *id);
size_t gn_usb_config_encode(uint8_t *p, const gn_usb_config *c);
int gn_usb_config_decode(const uint8_t *p, size_t len, gn_usb_config *c);
size_t gn_usb_read_encode(uint8_t *p, const gn_usb_sample *s);
int gn_usb_read_decode(const uint8_t *p, size_t len, gn_usb_sample *s);
/* STREAM_READ request payload: u16 max readings wanted. */
size_t gn_usb_sreq_encode(uint8_t *p, unsigned max);
int gn_usb_sreq_decode(const uint8_t *p, size_t len, unsigned *max);
/* STREAM_READ reply payload: u16 count, then count samples. n ≤ GN_USB_STREAM_MAX. */
size_t gn_usb_stream_encode(uint8_t *p, const gn_usb_sample *s, size_t n);
int gn_usb_stream_decode(const uint8_t *p, size_t len, gn_usb_sample *s, size_t cap, size_t *n);
size_t gn_usb_status_encode(uint8_t *p, unsigned err, int streaming);
int gn_usb_status_decode(const uint8_t *p, size_t len, unsigned *err, int *streaming);

#endif
