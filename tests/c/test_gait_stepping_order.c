/* Gait tables: stepping orders for hexapods and octopods and their support guarantees. */
#include <math.h>
#include <string.h>

#include "scuttle/gait.h"
#include "testing.h"

/* legs are L1..Ln then R1..Rn; a leg swings during [offset, offset + 1 - duty) of the cycle */
static int swinging(const sc_gait_table *t, int leg, double phase)
{
    double since = phase - t->offset[leg];
    since -= floor(since);
    return since < 1.0 - t->duty_factor - 1e-12;
}

static void check_support(const sc_gait_table *t, int min_anchored, const char *name)
{
    for (int i = 0; i < 1000; i++) {
        double phase = i / 1000.0;
        int anchored = 0;
        for (int leg = 0; leg < t->leg_count; leg++)
            anchored += !swinging(t, leg, phase);
        CHECKF(anchored >= min_anchored, "%s: %d anchored at phase %g", name, anchored, phase);
    }
}

int main(void)
{
    char err[256];
    sc_gait_table t;

    /* tripod: L1 R2 L3 together, then R1 L2 R3 */
    CHECK(sc_gait_table_make(SC_GAIT_TRIPOD, 6, &t, err, sizeof err) == SC_OK);
    CHECK(t.offset[0] == t.offset[4] && t.offset[0] == t.offset[2]);
    CHECK(t.offset[3] == t.offset[1] && t.offset[3] == t.offset[5]);
    CHECK(fabs(fabs(t.offset[0] - t.offset[3]) - 0.5) < 1e-12);
    check_support(&t, 3, "tripod");

    /* ripple: back to front on each side, the sides half a cycle apart */
    CHECK(sc_gait_table_make(SC_GAIT_RIPPLE, 6, &t, err, sizeof err) == SC_OK);
    CHECK(fmod(t.offset[1] - t.offset[2] + 1, 1) > 0 && fmod(t.offset[0] - t.offset[1] + 1, 1) > 0);
    CHECK(fabs(fmod(t.offset[3] - t.offset[0] + 2.0, 1) - 0.5) < 1e-9);
    check_support(&t, 4, "ripple");

    /* alternating tetrapods: L1 R2 L3 R4, then R1 L2 R3 L4 */
    CHECK(sc_gait_table_make(SC_GAIT_TETRAPOD, 8, &t, err, sizeof err) == SC_OK);
    CHECK(t.offset[0] == t.offset[5] && t.offset[0] == t.offset[2] && t.offset[0] == t.offset[7]);
    CHECK(t.offset[4] == t.offset[1] && t.offset[4] == t.offset[6] && t.offset[4] == t.offset[3]);
    check_support(&t, 4, "tetrapod");

    /* wave: L4 L3 L2 L1 in order, each right leg half a cycle from its left partner */
    CHECK(sc_gait_table_make(SC_GAIT_WAVE, 8, &t, err, sizeof err) == SC_OK);
    for (int r = 0; r < 3; r++)
        CHECK(fabs(fmod(t.offset[r] - t.offset[r + 1] + 1, 1) - 0.25) < 1e-9);
    for (int r = 0; r < 4; r++)
        CHECK(fabs(fmod(t.offset[4 + r] - t.offset[r] + 1, 1) - 0.5) < 1e-9);
    check_support(&t, 6, "wave");

    /* a gait for the wrong number of legs is refused with a message */
    CHECK(sc_gait_table_make(SC_GAIT_TRIPOD, 8, &t, err, sizeof err) == SC_ERR_INVALID);
    CHECK(strstr(err, "tripod") != NULL);
    CHECK(sc_gait_table_make(SC_GAIT_WAVE, 6, &t, err, sizeof err) == SC_ERR_INVALID);
    CHECK(sc_gait_table_make(SC_GAIT_WAVE, 7, &t, err, sizeof err) == SC_ERR_INVALID);

    /* step duration: shorter when faster, never needing more than MaxStride per cycle */
    double slow = sc_gait_step_duration(0.3, 0.4, 0.05, 0.5, 0.05);
    double fast = sc_gait_step_duration(0.3, 0.4, 0.05, 0.5, 0.4);
    CHECK(slow > fast);
    for (double v = 0.01; v < 1.0; v += 0.01) {
        double d = sc_gait_step_duration(0.3, 0.4, 0.05, 0.5, v);
        double cycle = 0.5 * d / (1 - 0.5);
        CHECKF(v * cycle <= 0.05 + 1e-12, "speed %g needs %g m per cycle", v, v * cycle);
    }
    return sc_test_finish("gait stepping order");
}
