/* scan_ref.h — the test-only reference scan builder and orderer (scan_ref.c). */
#ifndef GN_SCAN_REF_H
#define GN_SCAN_REF_H

#include "sim.h"

/* As gn_scan_build / gn_scan_order before optimisation (same contracts). */
int ref_scan_build(gn_scan *s, const gn_scan_cfg *c, const gn_sim_config *sim, double theta_i,
                   double phi_i, int hemisphere, gn_err *e);
int ref_scan_order(gn_scan *s, const gn_axis_model ax[GN_NAXES], const double start[GN_NAXES],
                   gn_err *e);

#endif
