/* Materials: feet striking sand kick up dust, wood gives none, and a faster walk (faster
   strikes) kicks up more per strike. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "scenes.h"
#include "scuttle/material.h"
#include "testing.h"

typedef struct dust_result {
    int strikes;
    double amount; /* total */
    double speed;  /* mean impact speed */
    int bad;       /* strikes off the ground or with amount != dust * speed */
} dust_result;

static dust_result walk(sc_model *model, const char *material, double speed)
{
    char err[512];
    dust_result r = {0, 0, 0, 0};
    test_mesh ground = test_flat_ground(3);
    sc_world_def def = sc_default_world_def();
    sc_world *w = NULL;
    sc_material_def m = sc_default_material_def();
    strcpy(m.name, material);
    m.dust = strcmp(material, "sand") == 0 ? 40 : 0;
    int mat, id;
    if (sc_world_create(&def, &w, err, sizeof err) != SC_OK ||
        sc_world_add_mesh(w, ground.positions, ground.vertex_count, ground.triangles,
                          ground.triangle_count, err, sizeof err) != SC_OK ||
        sc_world_add_material(w, &m, &mat, err, sizeof err) != SC_OK ||
        sc_world_set_mesh_material(w, 0, mat, err, sizeof err) != SC_OK ||
        sc_world_commit(w, err, sizeof err) != SC_OK ||
        sc_world_add_creature(w, model, NULL, &id, err, sizeof err) != SC_OK) {
        fprintf(stderr, "%s\n", err);
        r.bad = 1;
        sc_world_free(w);
        test_mesh_free(&ground);
        return r;
    }
    sc_steering steer = {SC_STEER_VELOCITY, {speed, 0, 0}, {0, 0, 0}, 0, 0};
    sc_world_set_steering(w, id, &steer, err, sizeof err);
    for (int f = 0; f < 240; f++) {
        sc_world_step(w, 1.0 / 60, err, sizeof err);
        sc_strike s[64];
        int n = sc_world_read_strikes(w, s, 64);
        CHECK(n == sc_world_strike_count(w) || n == 64);
        for (int k = 0; k < n; k++) {
            r.strikes++;
            r.amount += s[k].amount;
            r.speed += s[k].speed;
            r.bad += fabs(s[k].position[2]) > 1e-3 || s[k].creature != id ||
                     fabs(s[k].amount - m.dust * s[k].speed) > 1e-12 || s[k].material != mat;
        }
    }
    if (r.strikes)
        r.speed /= r.strikes;
    sc_world_free(w);
    test_mesh_free(&ground);
    return r;
}

int main(void)
{
    sc_model *model = test_load_model("huntsman");
    CHECK(model != NULL);
    if (!model)
        return sc_test_finish("material sand dust");
    dust_result wood = walk(model, "wood", 0.15), slow = walk(model, "sand", 0.05),
                fast = walk(model, "sand", 0.25);
    printf("strikes with dust: wood %d; sand slow %d (%.3f m/s, %.2f per strike), fast %d (%.3f "
           "m/s, %.2f per strike)\n",
           wood.strikes, slow.strikes, slow.speed, slow.amount / (slow.strikes ? slow.strikes : 1),
           fast.strikes, fast.speed, fast.amount / (fast.strikes ? fast.strikes : 1));
    CHECK(wood.strikes == 0);
    CHECK(slow.strikes > 5 && fast.strikes > 5);
    CHECK(slow.bad == 0 && fast.bad == 0);
    CHECKF(fast.amount / fast.strikes > 1.2 * slow.amount / slow.strikes,
           "dust per strike does not grow with speed");
    sc_model_free(model);
    return sc_test_finish("material sand dust");
}
