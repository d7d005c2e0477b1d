/* Scenario: a tarantula (legs 5.6 cm, rest height 14 mm) and a cockroach (front legs 2.4 cm,
   rest height 7 mm) walk over the 90 degree edge of a table 0.3 m high onto its side face (paper
   §5.7: the body tips forward over the edge and the strides follow the new heading). The
   tarantula's front legs cannot reach the side face under their coxae while the body still
   stands on the top, so the body must lean out over the edge first; the cockroach's front feet
   swing out into the air past the edge, 2 cm from the face, and must find it by the search
   reflex. For each species and each of four seeds, within 15 s at 60 Hz: the body comes within
   3 cm of a goal on the side face, 15 cm below the edge, and ends with its up axis within 30
   degrees of the face's normal. Measured from the body state after each step. */
#include <math.h>
#include <stdio.h>

#include "scenes.h"
#include "testing.h"

#define FRAMES 900
#define SEEDS 4
#define TABLE_HALF 0.3
#define TABLE_TOP 0.3
#define GOAL_REACHED 0.03
#define UP_TOLERANCE_DEG 30.0

typedef struct edge_run {
    double closest;  /* closest approach of the body to the goal, m */
    double up_angle; /* final angle between the body's up and the side face's normal, degrees */
    int reached;     /* the first frame within GOAL_REACHED of the goal, -1 if none */
    int failed;      /* a step failed or an output was not finite */
} edge_run;

/* the creature of seed walking from the table's top toward the goal on its +x face */
static edge_run over_edge(const sc_model *creature, int seed)
{
    edge_run run = {1e9, 180.0, -1, 0};
    test_mesh mesh = test_flat_ground(2.0);
    test_mesh_box(&mesh, (const double[3]){-TABLE_HALF, -TABLE_HALF, 0.0},
                  (const double[3]){TABLE_HALF, TABLE_HALF, TABLE_TOP});
    sc_world *world = test_world(&mesh, 4);
    test_mesh_free(&mesh);
    if (!world) {
        run.failed = 1;
        return run;
    }
    char err[512];
    int id = -1;
    sc_creature_def def = sc_default_creature_def();
    def.position = (sc_vec3){0, 0, TABLE_TOP};
    def.seed = (uint64_t)seed;
    sc_vec3 goal = {TABLE_HALF, 0, 0.5 * TABLE_TOP};
    sc_steering steer = {SC_STEER_GOAL, {0, 0, 0}, goal, 0.0, 0.02};
    if (sc_world_add_creature(world, creature, &def, &id, err, sizeof err) != SC_OK ||
        sc_world_set_steering(world, id, &steer, err, sizeof err) != SC_OK) {
        fprintf(stderr, "%s\n", err);
        sc_world_free(world);
        run.failed = 1;
        return run;
    }
    sc_body_state body = {0};
    for (int f = 0; f < FRAMES; f++) {
        if (sc_world_step(world, 1.0 / 60.0, err, sizeof err) != SC_OK ||
            sc_world_body_state(world, id, &body) != SC_OK) {
            fprintf(stderr, "seed %d, frame %d: %s\n", seed, f, err);
            run.failed = 1;
            break;
        }
        sc_vec3 p = body.position;
        if (!isfinite(p.x) || !isfinite(p.y) || !isfinite(p.z)) {
            fprintf(stderr, "seed %d, frame %d: a non-finite body position\n", seed, f);
            run.failed = 1;
            break;
        }
        double distance = sqrt(pow(p.x - goal.x, 2) + pow(p.y - goal.y, 2) + pow(p.z - goal.z, 2));
        run.closest = fmin(run.closest, distance);
        if (run.reached < 0 && distance < GOAL_REACHED)
            run.reached = f + 1;
    }
    /* the body frame's z axis in world against the side face's normal, +x */
    sc_vec3 up = test_rotate(body.rotation, (sc_vec3){0, 0, 1});
    run.up_angle = acos(fmax(-1.0, fmin(1.0, up.x))) * 180.0 / 3.14159265358979323846;
    sc_world_free(world);
    return run;
}

int main(void)
{
    static const char *const species[] = {"tarantula", "cockroach"};
    for (size_t k = 0; k < sizeof species / sizeof species[0]; k++) {
        sc_model *model = test_load_model(species[k]);
        CHECK(model != NULL);
        if (!model)
            continue;
        for (int seed = 1; seed <= SEEDS; seed++) {
            edge_run run = over_edge(model, seed);
            printf("%s table edge, seed %d: goal reached at frame %d, closest %.3f m, final up "
                   "%.1f deg from the side face's normal\n",
                   species[k], seed, run.reached, run.closest, run.up_angle);
            CHECKF(!run.failed, "%s seed %d: the walk failed", species[k], seed);
            CHECKF(run.closest < GOAL_REACHED,
                   "%s seed %d: closest to the goal %.3f m, %.3f needed", species[k], seed,
                   run.closest, GOAL_REACHED);
            CHECKF(run.up_angle < UP_TOLERANCE_DEG,
                   "%s seed %d: final up %.1f deg off the side face", species[k], seed,
                   run.up_angle);
        }
        sc_model_free(model);
    }
    return sc_test_finish("table edge");
}
