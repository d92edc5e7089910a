/* registry.c — the one static table of gonio's hardware drivers (no linker-section
 * magic): one line per driver, defined in its family folder (drivers/modbus/,
 * drivers/serial/, drivers/usb/) and declared in families.h. */
#include "families.h"

static const gn_driver *const table[] = {
    /* drivers/modbus/ */
    &gn_modbus_tcp_driver,
    &gn_modbus_rtu_driver,
    /* drivers/serial/ */
    &gn_serial_source_driver,
    &gn_serial_shutter_driver,
    &gn_serial_detector_driver,
    &gn_serial_monitor_driver,
    /* drivers/usb/ */
    &gn_usb_detector_driver,
    NULL, /* end marker, not counted */
};

static const gn_registry reg = {table, sizeof table / sizeof table[0] - 1};

const gn_registry *gn_drivers_registry(void)
{
    return &reg;
}
