/* Materials: a house spider idling on a ceiling stays up while its feet's adhesion holds its
   weight, and falls to the floor when the ceiling's adhesion is set below it. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "scenes.h"
#include "testing.h"

/* lowest body height reached in 3 s idle under a ceiling at 0.1 m of adhesion per foot */
static double hang(sc_model *model, double adhesion, int *detached_legs)
{
    char err[512];
    const double top = 0.1;
    test_mesh floor = test_flat_ground(0.3), ceiling = {0};
    test_mesh_quad(&ceiling, (double[]){-0.3, -0.3, top}, (double[]){-0.3, 0.3, top},
                   (double[]){0.3, 0.3, top}, (double[]){0.3, -0.3, top});
    sc_world_def def = sc_default_world_def();
    sc_world *w = NULL;
    sc_material_def m = sc_default_material_def();
    strcpy(m.name, "Plaster");
    m.adhesion = adhesion;
    int mat = -1, id = -1;
    double lowest = -1e9; /* -1e9: the scene failed */
    if (sc_world_create(&def, &w, err, sizeof err) != SC_OK ||
        sc_world_add_mesh(w, floor.positions, floor.vertex_count, floor.triangles,
                          floor.triangle_count, err, sizeof err) != SC_OK ||
        sc_world_add_mesh(w, ceiling.positions, ceiling.vertex_count, ceiling.triangles,
                          ceiling.triangle_count, err, sizeof err) != SC_OK ||
        sc_world_add_material(w, &m, &mat, err, sizeof err) != SC_OK ||
        sc_world_set_mesh_material(w, 1, sc_world_find_material(w, "plaster"), err, sizeof err) !=
            SC_OK ||
        sc_world_commit(w, err, sizeof err) != SC_OK)
        goto done;
    sc_creature_def cd = sc_default_creature_def();
    cd.position = (sc_vec3){0, 0, top - 0.002};
    cd.up = (sc_vec3){0, 0, -1};
    if (sc_world_add_creature(w, model, &cd, &id, err, sizeof err) != SC_OK)
        goto done;
    lowest = top;
    *detached_legs = 0;
    for (int f = 0; f < 180; f++) {
        if (sc_world_step(w, 1.0 / 60, err, sizeof err) != SC_OK) {
            lowest = -1e9;
            goto done;
        }
        sc_body_state b;
        sc_world_body_state(w, id, &b);
        lowest = fmin(lowest, b.position.z);
        if (f == 30)
            *detached_legs = sc_model_leg_count(model) - b.anchored;
    }
done:
    if (lowest == -1e9)
        fprintf(stderr, "%s\n", err);
    sc_world_free(w);
    test_mesh_free(&floor);
    test_mesh_free(&ceiling);
    return lowest;
}

int main(void)
{
    sc_model *model = test_load_model("house_spider");
    CHECK(model != NULL);
    if (!model)
        return sc_test_finish("material ceiling adhesion");
    /* the house spider weighs 0.08 g: 0.78 mN */
    double weight = 0.00008 * 9.81;
    int off_strong = 0, off_weak = 0;
    double strong = hang(model, 0.5 * weight, &off_strong);
    double weak = hang(model, 0.05 * weight, &off_weak);
    printf("ceiling at 100 mm: lowest body %.1f mm with %.2f mN per foot, %.1f mm with %.3f mN "
           "per foot\n",
           1000 * strong, 1000 * 0.5 * weight, 1000 * weak, 1000 * 0.05 * weight);
    CHECKF(strong > 0.09 && strong <= 0.1, "fell to %.1f mm although the feet hold", 1000 * strong);
    CHECKF(weak > -0.005 && weak < 0.02, "stayed at %.1f mm although the feet cannot hold",
           1000 * weak);
    sc_model_free(model);
    return sc_test_finish("material ceiling adhesion");
}
