/* families.h — internal: the driver structs each hardware family defines, for the
 * static table in registry.c. A new family adds its folder, its line here and its
 * entries in registry.c. */
#ifndef GN_DRIVERS_FAMILIES_H
#define GN_DRIVERS_FAMILIES_H

#include "drivers.h"

/* drivers/usb/ */
extern const gn_driver gn_usb_detector_driver;
/* drivers/modbus/: one axis behind a Modbus TCP / RTU controller (libmodbus). */
extern const gn_driver gn_modbus_tcp_driver;
extern const gn_driver gn_modbus_rtu_driver;
/* drivers/serial/ */
extern const gn_driver gn_serial_source_driver;
extern const gn_driver gn_serial_shutter_driver;
extern const gn_driver gn_serial_detector_driver;
extern const gn_driver gn_serial_monitor_driver;

#endif
