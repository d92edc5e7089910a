/* fuzz_goniod_ini.c — libFuzzer target: goniod's INI loader (daemon/config.c
 * gn_goniod_cfg_load) on arbitrary bytes given as a file. */
#include "daemon_int.h"
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64];
    int fd = fuzz_memfile(data, size, path, sizeof path);
    if (fd < 0)
        return 0;
    gn_goniod_cfg c;
    gn_goniod_cfg_default(&c);
    gn_err e;
    gn_err_clear(&e);
    (void)gn_goniod_cfg_load(&c, path, &e);
    close(fd);
    return 0;
}
