/* Scenario: a cockroach (rest height 7 mm) climbs the staircase, whose 5 cm risers are seven
   times its height: each riser is a wall with a convex edge at its top. Within 20 s at 60 Hz it
   must have come over two risers (its body past the second step's riser by a body length, above
   its tread), for each of four seeds. Measured from the step outputs (root position). Open: the
   body stalls pitched over a riser's top edge, its front feet unable to reach the tread. */
#include <math.h>
#include <stdio.h>

#include "scenes.h"
#include "testing.h"

#define FRAMES 1200
#define SEEDS 4
#define STEPS_NEEDED 2

/* the steps the root has come over: past a step's riser by a body length, above its tread */
static int steps_climbed(double x, double z)
{
    const double body_length = 0.03;
    int steps = 0;
    for (int k = 0; k < STAIRS_STEPS; k++)
        if (x > STAIRS_START + k * STAIRS_TREAD + body_length && z > (k + 1) * STAIRS_RISER)
            steps = k + 1;
    return steps;
}

/* the most steps the cockroach of seed comes over in FRAMES frames; -1 on an error */
static int climb(const sc_model *cockroach, int seed, double *farthest)
{
    test_mesh mesh = test_stairs();
    sc_world *world = test_world(&mesh, 4);
    test_mesh_free(&mesh);
    if (!world)
        return -1;
    char err[512];
    int id = -1, most = 0;
    sc_creature_def def = sc_default_creature_def();
    def.position = (sc_vec3){STAIRS_START - 0.15, 0, 0};
    def.seed = (uint64_t)seed;
    sc_vec3 goal = {STAIRS_START + 1.0, 0, test_stairs_height(STAIRS_START + 1.0)};
    sc_steering steer = {SC_STEER_GOAL, {0, 0, 0}, goal, 0.0, 0.03};
    if (sc_world_add_creature(world, cockroach, &def, &id, err, sizeof err) != SC_OK ||
        sc_world_set_steering(world, id, &steer, err, sizeof err) != SC_OK) {
        fprintf(stderr, "%s\n", err);
        sc_world_free(world);
        return -1;
    }
    sc_creature_output out = {0};
    *farthest = -1e9;
    for (int f = 0; f < FRAMES; f++) {
        if (sc_world_step(world, 1.0 / 60.0, err, sizeof err) != SC_OK) {
            fprintf(stderr, "seed %d, frame %d: %s\n", seed, f, err);
            most = -1;
            break;
        }
        sc_world_read_creature(world, id, &out);
        double x = out.root_position[0], z = out.root_position[2];
        if (!isfinite(x) || !isfinite(z)) {
            fprintf(stderr, "seed %d, frame %d: a non-finite root\n", seed, f);
            most = -1;
            break;
        }
        *farthest = fmax(*farthest, x);
        int steps = steps_climbed(x, z);
        if (steps > most)
            most = steps;
    }
    sc_world_free(world);
    return most;
}

int main(void)
{
    sc_model *cockroach = test_load_model("cockroach");
    CHECK(cockroach != NULL);
    if (!cockroach)
        return sc_test_finish("cockroach stairs");
    for (int seed = 1; seed <= SEEDS; seed++) {
        double farthest = 0;
        int steps = climb(cockroach, seed, &farthest);
        printf("cockroach stairs, seed %d: %d steps climbed in %.0f s, farthest root x %.3f m\n",
               seed, steps, FRAMES / 60.0, farthest);
        CHECKF(steps >= STEPS_NEEDED, "seed %d: %d steps climbed, %d needed", seed, steps,
               STEPS_NEEDED);
    }
    sc_model_free(cockroach);
    return sc_test_finish("cockroach stairs");
}
