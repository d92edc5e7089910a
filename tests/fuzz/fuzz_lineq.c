/* fuzz_lineq.c — libFuzzer target: the protocol framer (proto/lineq.c) fed the input in
 * chunks (sizes from the first bytes) with a small line limit, every line popped and
 * given to the request parser, as the control server does with a client's bytes. */
#include "fuzz.h"
#include "proto.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 2)
        return 0;
    size_t chunk = 1 + data[0] % 64, max = 1 + (size_t)data[1] * 4;
    data += 2, size -= 2;
    gn_lineq q;
    gn_lineq_init(&q, max);
    gn_err e;
    for (size_t off = 0; off < size; off += chunk) {
        size_t n = size - off < chunk ? size - off : chunk;
        gn_err_clear(&e);
        if (gn_lineq_feed(&q, data + off, n, &e))
            break;
        const char *line;
        size_t len;
        int rc;
        while ((rc = gn_lineq_pop(&q, &line, &len, &e)) != 0) {
            if (rc < 0) {
                gn_err_clear(&e);
                continue;
            }
            json_t *msg = NULL;
            int cls;
            long long id;
            gn_err_clear(&e);
            if (gn_proto_parse_request(line, len, &msg, &cls, &id, &e) == 0)
                json_decref(msg);
        }
    }
    gn_lineq_free(&q);
    return 0;
}
