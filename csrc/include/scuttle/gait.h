/* Scuttle gait tables: stepping orders for hexapods and octopods (paper §5.2-5.3). */
#ifndef SCUTTLE_GAIT_H
#define SCUTTLE_GAIT_H

#include "scuttle/attributes.h"
#include "scuttle/base.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A stepping order: when in the cycle each leg lifts, and the share of the cycle in stance. */
typedef struct sc_gait_table {
    int leg_count;
    double offset[SC_MAX_LEGS]; /* phase in [0, 1) at which each leg (L1..Ln, R1..Rn) lifts */
    double duty_factor;         /* fraction of the cycle each leg is anchored, in (0, 1) */
} sc_gait_table;

/** Fills *out with the table of gait for leg_count legs; SC_ERR_INVALID for a mismatch. */
sc_status sc_gait_table_make(sc_gait gait, int leg_count, sc_gait_table *out, char *err,
                             size_t err_len);

/** Swing duration for a speed: initDuration scaled down with speed, bounded by MaxStride. */
double sc_gait_step_duration(double init_duration, double max_speed, double max_stride,
                             double duty_factor, double speed);

#ifdef __cplusplus
}
#endif

#endif
