/* Scenario: a huntsman climbs a staircase (riser 5 cm, tread 12 cm) to a goal 1.5 m ahead in 15 s
   at 60 Hz; measured from the step outputs. */
#include "scenes.h"
#include "testing.h"

int main(void)
{
    sc_model *huntsman = test_load_model("huntsman");
    CHECK(huntsman != NULL);
    if (!huntsman)
        return sc_test_finish("walk stairs");
    double top_x = 1.5;
    test_check_walk("stairs",
                    test_walk(huntsman, 1, (sc_vec3){top_x, 0, test_stairs_height(top_x)}, 0.0),
                    sc_model_leg_count(huntsman));
    sc_model_free(huntsman);
    return sc_test_finish("walk stairs");
}
