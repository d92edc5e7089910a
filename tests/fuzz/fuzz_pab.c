/* fuzz_pab.c — libFuzzer target: the Mountain reader (pabopto/) on arbitrary bytes, header
 * and every data line, as gonio import reads an untrusted file. */
#include "fuzz.h"
#include "pabopto.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    FILE *fp = fmemopen((void *)data, size, "rb");
    if (!fp)
        return 0;
    gn_err e;
    gn_err_clear(&e);
    gn_pab_reader *r = NULL;
    if (gn_pab_open_fp(&r, fp, "fuzz.txt", &e) == 0) {
        const gn_pab_header *h = gn_pab_header_get(r);
        (void)h;
        gn_pab_sample s;
        while (gn_pab_next(r, &s, &e) == 1)
            ;
        (void)gn_pab_hemisphere(r);
        gn_pab_close(r);
    }
    fclose(fp);
    return 0;
}
