/* Gait tables (paper §5.2-5.3): stepping orders for hexapods and octopods, and step duration. */
#include <math.h>

#include "error.h"
#include "scuttle/gait.h"

/* legs are ordered L1..Ln then R1..Rn; n is the number of legs per side */
static void set_side(sc_gait_table *table, int side, int n, const double *offsets)
{
    for (int i = 0; i < n; i++)
        table->offset[side * n + i] = offsets[i] - floor(offsets[i]);
}

sc_status sc_gait_table_make(sc_gait gait, int leg_count, sc_gait_table *out, char *err,
                             size_t err_len)
{
    sc_gait_table table = {0};
    table.leg_count = leg_count;
    if (leg_count == 6) {
        if (gait == SC_GAIT_TRIPOD) {
            /* L1 R2 L3 lift together, then R1 L2 R3 */
            set_side(&table, 0, 3, (const double[]){0.0, 0.5, 0.0});
            set_side(&table, 1, 3, (const double[]){0.5, 0.0, 0.5});
            table.duty_factor = 0.5;
        } else if (gait == SC_GAIT_RIPPLE) {
            /* a back-to-front wave on each side, the sides half a cycle apart */
            set_side(&table, 0, 3, (const double[]){2.0 / 3.0, 1.0 / 3.0, 0.0});
            set_side(&table, 1, 3, (const double[]){1.0 / 6.0, 5.0 / 6.0, 0.5});
            table.duty_factor = 2.0 / 3.0;
        } else {
            return sc_fail(SC_ERR_INVALID, err, err_len, "gait \"%s\" is not a hexapod gait",
                           sc_gait_name(gait));
        }
    } else if (leg_count == 8) {
        if (gait == SC_GAIT_TETRAPOD) {
            /* L1 R2 L3 R4 lift together, then R1 L2 R3 L4 */
            set_side(&table, 0, 4, (const double[]){0.0, 0.5, 0.0, 0.5});
            set_side(&table, 1, 4, (const double[]){0.5, 0.0, 0.5, 0.0});
            table.duty_factor = 0.5;
        } else if (gait == SC_GAIT_WAVE) {
            /* back to front on each side, contralateral legs half a cycle apart */
            set_side(&table, 0, 4, (const double[]){0.75, 0.5, 0.25, 0.0});
            set_side(&table, 1, 4, (const double[]){0.25, 0.0, 0.75, 0.5});
            table.duty_factor = 0.75;
        } else {
            return sc_fail(SC_ERR_INVALID, err, err_len, "gait \"%s\" is not an octopod gait",
                           sc_gait_name(gait));
        }
    } else {
        return sc_fail(SC_ERR_INVALID, err, err_len, "%d legs: only 6 and 8 are supported",
                       leg_count);
    }
    *out = table;
    return SC_OK;
}

double sc_gait_step_duration(double init_duration, double max_speed, double max_stride,
                             double duty_factor, double speed)
{
    /* slower walks take longer strides in time: duration grows as speed falls, up to 2x */
    double ratio = speed > 1e-9 ? max_speed / speed : 4.0;
    double duration = init_duration * sqrt(ratio < 4.0 ? ratio : 4.0);
    /* the stride length a cycle needs (speed x cycle time) must stay within MaxStride; the
       swing is half the path (it strikes at 50 % on flat ground) */
    if (speed > 1e-9) {
        double longest = 2.0 * (1.0 - duty_factor) * max_stride / speed;
        if (duration > longest)
            duration = longest;
    }
    return duration;
}
