/* The orientation module from anchored feet (paper §5.6) against the legacy ray-cast mode (§5.5),
   kept for comparison: both settle on a tilted plane; from the floor onto a wall the feet carry
   the body, and the rays either do not or turn it in larger jerks from one frame to the next. */
#include <math.h>
#include <stdio.h>

#include "scenes.h"
#include "testing.h"

static double angle_deg(sc_vec3 a, sc_vec3 b)
{
    double c = (a.x * b.x + a.y * b.y + a.z * b.z) /
               sqrt((a.x * a.x + a.y * a.y + a.z * a.z) * (b.x * b.x + b.y * b.y + b.z * b.z));
    return acos(fmax(-1.0, fmin(1.0, c))) * 180 / 3.14159265358979323846;
}

/* the body's up after a walk of frames toward goal; the closest approach goes to *closest, and
   the largest turn of the up axis between two frames, in degrees, to *turn */
static sc_vec3 walk(sc_model *model, const test_mesh *mesh, sc_orient_mode mode, double swing_rate,
                    sc_vec3 goal, int frames, double *closest, double *turn)
{
    sc_vec3 up = {0, 0, 0};
    *closest = 1e9;
    *turn = 0;
    sc_world *world = test_world(mesh, 4);
    if (!world)
        return up;
    char err[256];
    int id;
    sc_creature_def def = sc_default_creature_def();
    def.orient_mode = mode;
    def.orient_swing_rate = swing_rate;
    if (sc_world_add_creature(world, model, &def, &id, err, sizeof err) != SC_OK) {
        fprintf(stderr, "%s\n", err);
        sc_world_free(world);
        return up;
    }
    sc_steering steer = {SC_STEER_GOAL, {0, 0, 0}, goal, 0, 0.01};
    sc_world_set_steering(world, id, &steer, err, sizeof err);
    sc_body_state body;
    sc_vec3 last_up = {0, 0, 1};
    for (int f = 0; f < frames; f++) {
        sc_world_step(world, 1.0 / 60, err, sizeof err);
        sc_world_body_state(world, id, &body);
        sc_vec3 now_up = test_rotate(body.rotation, (sc_vec3){0, 0, 1});
        *turn = fmax(*turn, angle_deg(now_up, last_up));
        last_up = now_up;
        double d = sqrt(pow(body.position.x - goal.x, 2) + pow(body.position.y - goal.y, 2) +
                        pow(body.position.z - goal.z, 2));
        *closest = fmin(*closest, d);
    }
    /* the body frame's z axis in world */
    up = test_rotate(body.rotation, (sc_vec3){0, 0, 1});
    sc_world_free(world);
    return up;
}

int main(void)
{
    sc_model *model = test_load_model("huntsman");
    CHECK(model != NULL);
    if (!model)
        return sc_test_finish("orientation feet vs raycast");

    /* a plane tilted 15 degrees about y: both modes settle on it */
    double tilt = 15 * 3.14159265358979323846 / 180, half = 1.0;
    test_mesh slope = {0};
    test_mesh_quad(&slope, (double[]){-half, -half, -half * tan(tilt)},
                   (double[]){half, -half, half * tan(tilt)},
                   (double[]){half, half, half * tan(tilt)},
                   (double[]){-half, half, -half * tan(tilt)});
    sc_vec3 slope_normal = {-sin(tilt), 0, cos(tilt)};
    sc_vec3 slope_goal = {0.3, 0, 0.3 * tan(tilt)};
    double closest, turn;
    sc_vec3 up = walk(model, &slope, SC_ORIENT_FEET, 0, slope_goal, 240, &closest, &turn);
    double feet_slope = angle_deg(up, slope_normal);
    up = walk(model, &slope, SC_ORIENT_RAYCAST, 0, slope_goal, 240, &closest, &turn);
    double ray_slope = angle_deg(up, slope_normal);
    test_mesh_free(&slope);

    /* ground and a wall 0.35 m ahead; the goal is 0.2 m up the wall */
    test_mesh scene = test_flat_ground(2.0);
    test_mesh_box(&scene, (const double[3]){0.35, -1.0, 0.0}, (const double[3]){0.45, 1.0, 0.5});
    sc_vec3 wall_normal = {-1, 0, 0}, wall_goal = {0.35, 0, 0.2};
    double feet_close, swing_close, ray_close, feet_turn, swing_turn, ray_turn;
    double feet_wall =
        angle_deg(walk(model, &scene, SC_ORIENT_FEET, 0, wall_goal, 480, &feet_close, &feet_turn),
                  wall_normal);
    double swing_wall = angle_deg(
        walk(model, &scene, SC_ORIENT_FEET, 30, wall_goal, 480, &swing_close, &swing_turn),
        wall_normal);
    double ray_wall =
        angle_deg(walk(model, &scene, SC_ORIENT_RAYCAST, 0, wall_goal, 480, &ray_close, &ray_turn),
                  wall_normal);
    test_mesh_free(&scene);

    printf("mode                 slope error   wall error   closest to the wall goal   largest "
           "turn\n");
    printf("feet                 %8.1f deg  %8.1f deg   %6.3f m   %6.1f deg\n", feet_slope,
           feet_wall, feet_close, feet_turn);
    printf("feet + swing 30/s              -  %8.1f deg   %6.3f m   %6.1f deg\n", swing_wall,
           swing_close, swing_turn);
    printf("raycast (legacy)     %8.1f deg  %8.1f deg   %6.3f m   %6.1f deg\n", ray_slope, ray_wall,
           ray_close, ray_turn);
    CHECKF(feet_slope < 3 && ray_slope < 3, "slope: feet %.1f, raycast %.1f deg off", feet_slope,
           ray_slope);
    CHECKF(feet_wall < 30 && feet_close < 0.05, "feet: %.1f deg off the wall, %.3f m from goal",
           feet_wall, feet_close);
    CHECKF(swing_wall < 30 && swing_close < 0.05,
           "feet with swing updates: %.1f deg off the wall, %.3f m from goal", swing_wall,
           swing_close);
    /* the comparison the legacy mode is kept for: the rays under the body never turn it up the
       wall, or turn it in larger jerks than the anchored feet do */
    CHECKF(ray_wall > 45 || ray_turn > feet_turn,
           "raycast orientation climbed the wall (%.1f deg off) turning no more than the feet "
           "(%.1f <= %.1f deg)",
           ray_wall, ray_turn, feet_turn);
    sc_model_free(model);
    return sc_test_finish("orientation feet vs raycast");
}
