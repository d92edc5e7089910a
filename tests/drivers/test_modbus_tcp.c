/* test_modbus_tcp.c — the modbus-tcp axis driver against the Modbus TCP wire server on
 * loopback (modbus_axis_suite.h). */
#include "modbus_axis_suite.h"

int main(void)
{
    suite(0);
    return check_done("test_modbus_tcp");
}
