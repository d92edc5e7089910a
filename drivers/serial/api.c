/* api.c — the "serial" driver family's gn_driver structs, one per class: source (SCPI
 * lamp supply), shutter (shutter controller), detector and monitor (SR830-style
 * lock-in). Each device section names its link with port = ... and may say protocol =
 * (the class's one protocol: scpi-lamp, shutter, sr830). Command sets: README.md. */
#include "../families.h"
#include "serial_int.h"

const gn_driver gn_serial_source_driver = {
    .name = "serial",
    .cls = GN_DEV_SOURCE,
    .api_version = GN_DRV_API_VERSION,
    .open = gn_serd_lamp_open,
    .ops = &gn_serd_lamp_ops,
};

const gn_driver gn_serial_shutter_driver = {
    .name = "serial",
    .cls = GN_DEV_SHUTTER,
    .api_version = GN_DRV_API_VERSION,
    .open = gn_serd_shutter_open,
    .ops = &gn_serd_shutter_ops,
};

const gn_driver gn_serial_detector_driver = {
    .name = "serial",
    .cls = GN_DEV_DETECTOR,
    .api_version = GN_DRV_API_VERSION,
    .open = gn_serd_lockin_open,
    .ops = &gn_serd_lockin_ops,
};

const gn_driver gn_serial_monitor_driver = {
    .name = "serial",
    .cls = GN_DEV_MONITOR,
    .api_version = GN_DRV_API_VERSION,
    .open = gn_serd_monitor_open,
    .ops = &gn_serd_monitor_ops,
};
