/* Materials: a house spider climbs a 70 degree pane of rough wood (the glass pane beside it is
   test_material_glass_slip). */
#include <stdio.h>

#include "scenes.h"
#include "testing.h"

int main(void)
{
    sc_model *model = test_load_model("house_spider");
    CHECK(model != NULL);
    if (!model)
        return sc_test_finish("material wood climb");
    sc_material_def wood = test_wood();
    double length = 0;
    double high = test_climb_pane(model, &wood, 70, &length);
    printf("house spider on 70 deg wood: highest body %.1f mm of a %.0f mm pane\n", 1000 * high,
           1000 * length);
    CHECKF(high > 0.1, "climbed only %.1f mm up wood", 1000 * high);
    sc_model_free(model);
    return sc_test_finish("material wood climb");
}
