/* fuzz_plan.c — libFuzzer target: the measurement-plan parser (daemon/plan.c gn_plan_parse)
 * on arbitrary text, as goniod's SUBMIT and gonio plan check receive it. */
#include "daemon.h"
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    gn_plan p;
    gn_err e;
    gn_err_clear(&e);
    if (gn_plan_parse(&p, (const char *)data, size, "fuzz.json", &e) == 0)
        gn_plan_free(&p);
    return 0;
}
