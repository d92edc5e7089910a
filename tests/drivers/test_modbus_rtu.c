/* test_modbus_rtu.c — the modbus-rtu axis driver against the Modbus RTU wire server on a
 * pty pair (modbus_axis_suite.h); the client opens the symlink the server publishes. */
#include "modbus_axis_suite.h"

int main(void)
{
    suite(1);
    return check_done("test_modbus_rtu");
}
