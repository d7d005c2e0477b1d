/* Anchoring (paper §5.4): a stride ends when its target node strikes the surface, at 50 % of the
   ellipse on flat ground, and the anchored target node then stays exactly where it struck. */
#include <math.h>
#include <stdio.h>

#include "scenes.h"
#include "testing.h"

int main(void)
{
    char err[512];
    sc_model *model = test_load_model("huntsman");
    CHECK(model != NULL);
    test_mesh ground = test_flat_ground(5);
    /* eight substeps a frame: a strike is seen within 1.5 % of the path */
    sc_world *world = model ? test_world(&ground, 8) : NULL;
    test_mesh_free(&ground);
    CHECK(world != NULL);
    if (!world) {
        sc_model_free(model);
        return sc_test_finish("anchoring on contact");
    }
    int id;
    sc_creature_def def = sc_default_creature_def();
    CHECK(sc_world_add_creature(world, model, &def, &id, err, sizeof err) == SC_OK);
    sc_steering steer = {SC_STEER_VELOCITY, {0.15, 0, 0}, {0, 0, 0}, 0, 0};
    CHECK(sc_world_set_steering(world, id, &steer, err, sizeof err) == SC_OK);

    int legs = sc_model_leg_count(model);
    int32_t states[SC_MAX_LEGS], previous[SC_MAX_LEGS];
    double phases[SC_MAX_LEGS], targets[3 * SC_MAX_LEGS], contacts[3 * SC_MAX_LEGS];
    double held[3 * SC_MAX_LEGS];
    sc_creature_output out = {0};
    out.leg_states = states;
    out.phases = phases;
    out.targets = targets;
    out.contacts = contacts;
    sc_world_read_creature(world, id, &out);
    for (int l = 0; l < legs; l++) {
        previous[l] = states[l];
        for (int c = 0; c < 3; c++)
            held[3 * l + c] = targets[3 * l + c];
    }
    int strikes = 0, strikes_at_half = 0, moved_while_anchored = 0, off_ground = 0;
    double lowest = 1, highest = 0;
    for (int f = 0; f < 240; f++) {
        CHECK(sc_world_step(world, 1.0 / 60, err, sizeof err) == SC_OK);
        sc_world_read_creature(world, id, &out);
        for (int l = 0; l < legs; l++) {
            if (states[l] == SC_LEG_STANCE && previous[l] == SC_LEG_SWING) {
                strikes++;
                /* the strike lands just after half the path (one that let go a little above
                   the ground lands a few substeps later, and a foot that lags its node along
                   the ground comes down onto it from above, a few frames later) */
                strikes_at_half += phases[l] >= 0.5 - 1e-9 && phases[l] <= 0.62;
                lowest = fmin(lowest, phases[l]);
                highest = fmax(highest, phases[l]);
                off_ground += fabs(contacts[3 * l + 2]) > 1e-5;
                for (int c = 0; c < 3; c++)
                    held[3 * l + c] = targets[3 * l + c];
            } else if (states[l] == SC_LEG_STANCE && previous[l] == SC_LEG_STANCE && f > 0) {
                for (int c = 0; c < 3; c++)
                    moved_while_anchored += held[3 * l + c] != targets[3 * l + c];
            }
            if (states[l] == SC_LEG_STANCE && previous[l] != SC_LEG_STANCE)
                for (int c = 0; c < 3; c++)
                    held[3 * l + c] = targets[3 * l + c];
            previous[l] = states[l];
        }
    }
    printf("strikes %d, at 50%% of the path %d, phases %.3f..%.3f\n", strikes, strikes_at_half,
           lowest, highest);
    CHECKF(strikes >= 4 * legs, "only %d strikes in 4 s", strikes);
    CHECKF(strikes_at_half == strikes, "%d of %d strikes not at 50%%", strikes - strikes_at_half,
           strikes);
    CHECK(off_ground == 0);
    CHECKF(moved_while_anchored == 0, "anchored target nodes moved %d times", moved_while_anchored);
    sc_world_free(world);
    sc_model_free(model);
    return sc_test_finish("anchoring on contact");
}
