/* fuzz_request.c — libFuzzer target: the protocol's message parsers (proto/parse.c) on one
 * arbitrary line: gn_proto_parse_request (what goniod accepts from a client) and
 * gn_proto_parse_message (what gonio accepts from the daemon), re-encoding what parses. */
#include "fuzz.h"
#include "proto.h"

#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    json_t *msg = NULL;
    int cls;
    long long id;
    gn_err e;
    gn_err_clear(&e);
    if (gn_proto_parse_request((const char *)data, size, &msg, &cls, &id, &e) == 0)
        json_decref(msg);
    gn_err_clear(&e);
    if (gn_proto_parse_message((const char *)data, size, &msg, &cls, &id, &e) == 0) {
        char *line = NULL;
        size_t len;
        gn_err_clear(&e);
        if (gn_proto_encode(msg, &line, &len, &e) == 0)
            free(line);
        json_decref(msg);
    }
    return 0;
}
