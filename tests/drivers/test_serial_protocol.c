/* test_serial_protocol.c — the serial family's pure protocol functions on replies and
 * values written by hand: numbers, the SCPI error queue entry, on/off, lamp flags, the
 * CURR command, shutter states and errors, SR830 time-constant and rate tables (the
 * SR830 manual's 1-3-10 and 2^(i-4) series) and TRCA? value lists. */
#include "check.h"
#include "../../drivers/serial/serial_int.h"

int main(void)
{
    double v;
    long n;
    CHECK(gn_serp_number(" 4.25 ", &v) == 0 && v == 4.25);
    CHECK(gn_serp_number("1e-3", &v) == 0 && v == 1e-3);
    CHECK(gn_serp_number("4.25V", &v) == -1);
    CHECK(gn_serp_number("", &v) == -1);
    CHECK(gn_serp_number("nan", &v) == -1);
    CHECK(gn_serp_int("12", &n) == 0 && n == 12);
    CHECK(gn_serp_int("12.5", &n) == -1);

    int code, on;
    char msg[64];
    CHECK(gn_serp_scpi_error("0,\"No error\"", &code, msg, sizeof msg) == 0 && code == 0 &&
          strcmp(msg, "No error") == 0);
    CHECK(gn_serp_scpi_error("-222,\"Data out of range\"", &code, msg, sizeof msg) == 0 &&
          code == -222 && strcmp(msg, "Data out of range") == 0);
    CHECK(gn_serp_scpi_error("-222,Data out of range", &code, msg, sizeof msg) == -1);
    CHECK(gn_serp_scpi_error("OK", &code, msg, sizeof msg) == -1);
    CHECK(gn_serp_scpi_bool("1", &on) == 0 && on == 1);
    CHECK(gn_serp_scpi_bool("OFF", &on) == 0 && on == 0);
    CHECK(gn_serp_scpi_bool("2", &on) == -1);

    unsigned f;
    CHECK(gn_serp_lamp_flags("ON,WARM", &f) == 0 && f == (GN_SOURCE_ON | GN_SOURCE_WARM));
    CHECK(gn_serp_lamp_flags("OFF", &f) == 0 && f == 0);
    CHECK(gn_serp_lamp_flags("ON,FAULT,STANDBY", &f) == 0 &&
          f == (GN_SOURCE_ON | GN_SOURCE_FAULT | GN_SOURCE_STANDBY));
    CHECK(gn_serp_lamp_flags("ON,,WARM", &f) == -1);
    CHECK(gn_serp_lamp_flags("ON,HOT", &f) == -1);
    char cmd[32];
    gn_serp_scpi_curr(cmd, sizeof cmd, 4.8);
    CHECK(strcmp(cmd, "CURR 4.8") == 0);
    gn_serp_scpi_curr(cmd, sizeof cmd, 0.123456);
    CHECK(strcmp(cmd, "CURR 0.123456") == 0);

    CHECK(gn_serp_shutter_state("OPEN") == GN_SERP_OPEN);
    CHECK(gn_serp_shutter_state("CLOSED") == GN_SERP_CLOSED);
    CHECK(gn_serp_shutter_state("MOVING") == GN_SERP_MOVING);
    CHECK(gn_serp_shutter_state("open") == -1);
    CHECK(gn_serp_shutter_err("0", &code, msg, sizeof msg) == 0 && code == 0 && !msg[0]);
    CHECK(gn_serp_shutter_err("1,stroke timeout", &code, msg, sizeof msg) == 0 && code == 1 &&
          strcmp(msg, "stroke timeout") == 0);
    CHECK(gn_serp_shutter_err("7", &code, msg, sizeof msg) == -1);

    /* SR830: OFLT 0 = 10 µs, 1 = 30 µs, 8 = 100 ms, 9 = 300 ms, 19 = 30 ks. */
    CHECK_NEAR(gn_serp_sr830_tc(0), 1e-5, 1e-12, 0);
    CHECK_NEAR(gn_serp_sr830_tc(1), 3e-5, 1e-12, 0);
    CHECK_NEAR(gn_serp_sr830_tc(8), 0.1, 1e-12, 0);
    CHECK_NEAR(gn_serp_sr830_tc(9), 0.3, 1e-12, 0);
    CHECK_NEAR(gn_serp_sr830_tc(19), 3e4, 1e-12, 0);
    CHECK(gn_serp_sr830_oflt(0.1) == 8);
    CHECK(gn_serp_sr830_oflt(0.2) == 9);
    CHECK(gn_serp_sr830_oflt(0) == 0);
    CHECK(gn_serp_sr830_oflt(1e9) == 19);
    /* SRAT 0 = 62.5 mHz, 4 = 1 Hz, 10 = 64 Hz, 13 = 512 Hz. */
    CHECK(gn_serp_sr830_rate(0) == 0.0625 && gn_serp_sr830_rate(4) == 1 &&
          gn_serp_sr830_rate(10) == 64 && gn_serp_sr830_rate(13) == 512);
    CHECK(gn_serp_sr830_srat(64) == 10);
    CHECK(gn_serp_sr830_srat(100) == 10);
    CHECK(gn_serp_sr830_srat(1000) == 13);
    CHECK(gn_serp_sr830_srat(0.01) == 0);

    double vals[4];
    size_t m;
    CHECK(gn_serp_sr830_values("1.5e-01,2,-3.25", vals, 4, &m) == 0 && m == 3 && vals[0] == 0.15 &&
          vals[1] == 2 && vals[2] == -3.25);
    CHECK(gn_serp_sr830_values("1,2,", vals, 4, &m) == 0 && m == 2);
    CHECK(gn_serp_sr830_values("", vals, 4, &m) == 0 && m == 0);
    CHECK(gn_serp_sr830_values("1,x,3", vals, 4, &m) == -1);
    CHECK(gn_serp_sr830_values("1,2,3,4,5", vals, 4, &m) == -1);
    CHECK(gn_serp_sr830_values("1;2", vals, 4, &m) == -1);
    return check_done("test_serial_protocol");
}
