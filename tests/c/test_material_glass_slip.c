/* Materials: a house spider slides off a 70 degree glass pane and gets nowhere up it, while the
   same pane of rough wood is climbed (the wood half is test_material_wood_climb). */
#include <stdio.h>

#include "scenes.h"
#include "testing.h"

int main(void)
{
    sc_model *model = test_load_model("house_spider");
    CHECK(model != NULL);
    if (!model)
        return sc_test_finish("material glass slip");
    sc_material_def glass = test_glass();
    double length = 0;
    double high = test_climb_pane(model, &glass, 70, &length);
    printf("house spider on 70 deg glass: highest body %.1f mm of a %.0f mm pane\n", 1000 * high,
           1000 * length);
    CHECKF(high >= 0, "the scene failed");
    CHECKF(high < 0.02, "climbed %.1f mm up glass", 1000 * high);
    /* a shallow glass ramp (20 deg, under the slip angle) holds the feet */
    double ramp = test_climb_pane(model, &glass, 20, NULL);
    printf("house spider on 20 deg glass: highest body %.1f mm\n", 1000 * ramp);
    CHECKF(ramp > 0.03, "only %.1f mm up a 20 deg glass ramp", 1000 * ramp);
    sc_model_free(model);
    return sc_test_finish("material glass slip");
}
