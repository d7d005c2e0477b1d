/* A huntsman at a thin pole (3 cm across, thinner than its stance), seen from the step outputs:
   some feet anchor on the pole, every one of them on its outside, and no target node goes inside
   it (a front foot that passed through the near side once anchored on the inner face of the far
   side, which faces the coxa through the near side). */
#include <math.h>
#include <stdio.h>

#include "scenes.h"
#include "testing.h"

/* the pole: axis along z through (POLE_X, 0), radius POLE_R, open at both ends */
#define POLE_X 0.25
#define POLE_R 0.015
#define POLE_TOP 0.6
#define POLE_SIDES 16
/* a target node (a sphere of the foot's radius, about 1 mm for the huntsman) is inside the pole
   when its centre lies deeper than this behind the surface */
#define NODE_SLACK 0.001

/* adds the pole's side, its quads facing out */
static void add_pole(test_mesh *mesh)
{
    for (int k = 0; k < POLE_SIDES; k++) {
        double a = 2 * 3.14159265358979323846 * k / POLE_SIDES;
        double b = 2 * 3.14159265358979323846 * (k + 1) / POLE_SIDES;
        double xa = POLE_X + POLE_R * cos(a), ya = POLE_R * sin(a);
        double xb = POLE_X + POLE_R * cos(b), yb = POLE_R * sin(b);
        test_mesh_quad(mesh, (const double[3]){xa, ya, 0}, (const double[3]){xb, yb, 0},
                       (const double[3]){xb, yb, POLE_TOP}, (const double[3]){xa, ya, POLE_TOP});
    }
}

/* distance of p from the pole's axis */
static double radial(const double *p)
{
    return hypot(p[0] - POLE_X, p[1]);
}

int main(void)
{
    sc_model *model = test_load_model("huntsman");
    CHECK(model != NULL);
    if (!model)
        return sc_test_finish("pole footholds");
    test_mesh mesh = test_flat_ground(2.0);
    add_pole(&mesh);
    sc_world *world = test_world(&mesh, 4);
    test_mesh_free(&mesh);
    CHECK(world != NULL);
    if (!world) {
        sc_model_free(model);
        return sc_test_finish("pole footholds");
    }
    char err[256];
    int id;
    sc_creature_def def = sc_default_creature_def();
    CHECK(sc_world_add_creature(world, model, &def, &id, err, sizeof err) == SC_OK);
    sc_steering steer = {SC_STEER_GOAL, {0, 0, 0}, {POLE_X - POLE_R, 0, 0.5}, 0, 0.01};
    sc_world_set_steering(world, id, &steer, err, sizeof err);
    int legs = sc_model_leg_count(model);
    int32_t states[SC_MAX_LEGS];
    double targets[3 * SC_MAX_LEGS], contacts[3 * SC_MAX_LEGS], normals[3 * SC_MAX_LEGS];
    sc_creature_output out = {0};
    out.leg_states = states;
    out.targets = targets;
    out.contacts = contacts;
    out.contact_normals = normals;
    int nodes_inside = 0, on_pole = 0, facing_in = 0;
    double deepest_node = 0, highest_root = 0;
    for (int f = 0; f < 300; f++) {
        sc_world_step(world, 1.0 / 60, err, sizeof err);
        sc_world_read_creature(world, id, &out);
        highest_root = fmax(highest_root, out.root_position[2]);
        for (int l = 0; l < legs; l++) {
            const double *t = targets + 3 * l, *c = contacts + 3 * l, *n = normals + 3 * l;
            if (t[2] > 0 && t[2] < POLE_TOP && radial(t) < POLE_R - NODE_SLACK) {
                nodes_inside++;
                deepest_node = fmax(deepest_node, POLE_R - radial(t));
            }
            /* a foot anchored on the pole's side: its normal points away from the axis */
            if (states[l] == SC_LEG_STANCE && c[2] > 0.002 && radial(c) < POLE_R + 0.002) {
                on_pole++;
                double out_x = (c[0] - POLE_X) / radial(c), out_y = c[1] / radial(c);
                facing_in += n[0] * out_x + n[1] * out_y < 0.5;
            }
        }
    }
    printf("pole footholds: %d anchored foot-frames on the pole, %d facing into it; target nodes "
           "inside it in %d leg-frames (deepest %.1f mm); highest root %.0f mm\n",
           on_pole, facing_in, nodes_inside, 1000 * deepest_node, 1000 * highest_root);
    CHECKF(on_pole > 0, "no foot anchored on the pole");
    CHECKF(facing_in == 0, "%d anchored foot-frames face into the pole", facing_in);
    CHECKF(nodes_inside == 0, "target nodes inside the pole in %d leg-frames (deepest %.1f mm)",
           nodes_inside, 1000 * deepest_node);
    sc_world_free(world);
    sc_model_free(model);
    return sc_test_finish("pole footholds");
}
