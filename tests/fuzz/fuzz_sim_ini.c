/* fuzz_sim_ini.c — libFuzzer target: the simulator's INI loader (sim/config_load.c
 * gn_sim_config_load) with the [sample] keys going to a real sample, on arbitrary bytes
 * given as a file. */
#include "fuzz.h"
#include "sim.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64];
    int fd = fuzz_memfile(data, size, path, sizeof path);
    if (fd < 0)
        return 0;
    gn_sim_config c;
    gn_sim_config_default(&c);
    gn_sim_sample *s = gn_sim_sample_new();
    gn_err e;
    gn_err_clear(&e);
    if (s && gn_sim_config_load(&c, path, gn_sim_sample_kv, s, &e) == 0) {
        gn_err_clear(&e);
        (void)gn_sim_sample_ready(s, &e);
    }
    gn_sim_sample_free(s);
    close(fd);
    return 0;
}
