/* The core never aborts its host: when ODE gives up inside a step (here a prop spun to an
   overflowing angular velocity, which poisons its orientation), the step returns SC_ERR_ENGINE
   with a message, every later step fails the same way, and the process carries on. */
#include <stdio.h>
#include <string.h>

#include "scenes.h"
#include "scuttle/props.h"
#include "testing.h"

int main(void)
{
    char err[512] = "";
    test_mesh ground = test_flat_ground(1.0);
    sc_world_def def = sc_default_world_def();
    sc_world *world = NULL;
    CHECK(sc_world_create(&def, &world, err, sizeof err) == SC_OK);
    if (!world)
        return sc_test_finish("physics failure is reported");
    CHECK(sc_world_add_mesh(world, ground.positions, ground.vertex_count, ground.triangles,
                            ground.triangle_count, err, sizeof err) == SC_OK);
    test_mesh_free(&ground);
    sc_prop_def box = sc_default_prop_def();
    box.dynamic = 1;
    box.mass = 0.1;
    box.size = (sc_vec3){0.02, 0.02, 0.02};
    box.position = (sc_vec3){0, 0, 0.5};
    int id = -1;
    CHECK(sc_world_add_prop(world, &box, &id, err, sizeof err) == SC_OK);
    CHECK(sc_world_commit(world, err, sizeof err) == SC_OK);

    /* a healthy step first */
    CHECK(sc_world_step(world, 1.0 / 60, err, sizeof err) == SC_OK);
    sc_status set = sc_world_set_prop_velocity(world, id, (sc_vec3){0, 0, 0},
                                               (sc_vec3){1e300, 1e300, 1e300}, err, sizeof err);
    if (set != SC_OK) {
        /* the setter may refuse such a value itself: then there is nothing more to provoke */
        printf("the setter refused the velocity: %s\n", err);
        CHECK(strlen(err) > 0);
    } else {
        err[0] = 0;
        sc_status first = sc_world_step(world, 1.0 / 60, err, sizeof err);
        printf("step after the spin: status %d, \"%s\"\n", (int)first, err);
        CHECK(first == SC_ERR_ENGINE);
        CHECK(strstr(err, "ODE") != NULL);
        err[0] = 0;
        CHECK(sc_world_step(world, 1.0 / 60, err, sizeof err) == SC_ERR_ENGINE);
        CHECK(strlen(err) > 0);
    }
    sc_world_free(world);
    return sc_test_finish("physics failure is reported");
}
