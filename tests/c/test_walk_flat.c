/* Scenario: a huntsman walks to a goal 1.5 m away on flat ground in 10 s at 60 Hz, facing it and
   starting a quarter turn away from it; measured from the step outputs (root transform + bone
   rotations through forward kinematics). */
#include "scenes.h"
#include "testing.h"

int main(void)
{
    sc_model *huntsman = test_load_model("huntsman");
    CHECK(huntsman != NULL);
    if (!huntsman)
        return sc_test_finish("walk flat");
    int legs = sc_model_leg_count(huntsman);
    test_check_walk("flat", test_walk(huntsman, 0, (sc_vec3){1.5, 0, 0}, 0.0), legs);
    test_check_walk("turning", test_walk(huntsman, 0, (sc_vec3){1.5, 0, 0}, 90.0), legs);
    sc_model_free(huntsman);
    return sc_test_finish("walk flat");
}
