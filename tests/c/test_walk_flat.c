/* Scenario: a huntsman walks to a goal 1.5 m away on flat ground in 10 s at 60 Hz; measured from
   the step outputs (root transform + bone rotations through forward kinematics). */
#include "scenes.h"
#include "testing.h"

int main(void)
{
    sc_model *huntsman = test_load_model("huntsman");
    CHECK(huntsman != NULL);
    if (!huntsman)
        return sc_test_finish("walk flat");
    test_check_walk("flat", test_walk(huntsman, 0, (sc_vec3){1.5, 0, 0}),
                    sc_model_leg_count(huntsman));
    sc_model_free(huntsman);
    return sc_test_finish("walk flat");
}
