/* The reflexes of paper §6, seen from the step outputs: the search reflex finds a surface for a
   foot that stepped into the air over a precipice, and the stance reflex re-steps the feet of a
   creature turning on the spot. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "scenes.h"
#include "testing.h"

/* a platform TOP high with its front edge at x = EDGE, on ground at z = 0 */
#define TOP 0.1
#define EDGE 0.06

static sc_world *world_with(test_mesh *mesh)
{
    sc_world *world = test_world(mesh, 4);
    test_mesh_free(mesh);
    return world;
}

/* a huntsman walking straight over the edge with seed; adds up its searches, their hops to the
   surfaces they found, and how they end */
static void walk_over_the_edge(sc_model *model, uint64_t seed, int *searches, int *hops,
                               int *found_below, int *found_elsewhere, int *retracted)
{
    test_mesh mesh = test_flat_ground(2.0);
    test_mesh_box(&mesh, (const double[3]){-0.5, -0.4, 0.0}, (const double[3]){EDGE, 0.4, TOP});
    sc_world *world = world_with(&mesh);
    CHECK(world != NULL);
    if (!world)
        return;
    char err[256];
    int id;
    sc_creature_def def = sc_default_creature_def();
    def.position = (sc_vec3){-0.05, 0, TOP};
    def.seed = seed;
    CHECK(sc_world_add_creature(world, model, &def, &id, err, sizeof err) == SC_OK);
    sc_steering steer = {SC_STEER_VELOCITY, {0.2, 0, 0}, {0, 0, 0}, 0, 0};
    sc_world_set_steering(world, id, &steer, err, sizeof err);
    int legs = sc_model_leg_count(model);
    int32_t states[SC_MAX_LEGS], previous[SC_MAX_LEGS], flags[SC_MAX_LEGS],
        previous_flags[SC_MAX_LEGS];
    double contacts[3 * SC_MAX_LEGS], normals[3 * SC_MAX_LEGS];
    sc_creature_output out = {0};
    out.leg_states = states;
    out.leg_flags = flags;
    out.contacts = contacts;
    out.contact_normals = normals;
    sc_world_read_creature(world, id, &out);
    for (int l = 0; l < legs; l++) {
        previous[l] = states[l];
        previous_flags[l] = flags[l];
    }
    for (int f = 0; f < 180; f++) {
        sc_world_step(world, 1.0 / 60, err, sizeof err);
        sc_world_read_creature(world, id, &out);
        for (int l = 0; l < legs; l++) {
            int hopping = states[l] == SC_LEG_SWING && (flags[l] & SC_FLAG_HOP);
            int was_hopping = previous[l] == SC_LEG_SWING && (previous_flags[l] & SC_FLAG_HOP);
            /* a hop hands back to the search it belongs to: not a new one */
            if (states[l] == SC_LEG_SEARCH && previous[l] == SC_LEG_SWING && !was_hopping)
                (*searches)++;
            if (previous[l] == SC_LEG_SEARCH && hopping)
                (*hops)++;
            /* a search, or its hop, that gives up retracts with a fresh stride */
            if ((previous[l] == SC_LEG_SEARCH || was_hopping) && states[l] == SC_LEG_SWING &&
                !hopping)
                (*retracted)++;
            if ((previous[l] == SC_LEG_SEARCH || was_hopping) && states[l] == SC_LEG_STANCE) {
                /* below the edge: on the platform's front face or lower */
                const double *c = contacts + 3 * l, *n = normals + 3 * l;
                if (c[2] < TOP - 1e-3 || n[0] > 0.7)
                    (*found_below)++;
                else
                    (*found_elsewhere)++;
            }
            previous[l] = states[l];
            previous_flags[l] = flags[l];
        }
    }
    sc_world_free(world);
}

static void search_reflex_finds_the_surface_below_a_precipice(sc_model *model)
{
    /* whether a given walk's feet search where the surface below is in reach is down to its
       seed: four walks together */
    int searches = 0, hops = 0, found_below = 0, found_elsewhere = 0, retracted = 0;
    for (uint64_t seed = 1; seed <= 4; seed++)
        walk_over_the_edge(model, seed, &searches, &hops, &found_below, &found_elsewhere,
                           &retracted);
    printf("over the edge, 4 seeds: %d searches (%d hops), %d found a surface below the edge, %d "
           "elsewhere, %d retracted\n",
           searches, hops, found_below, found_elsewhere, retracted);
    CHECKF(searches >= 1, "no foot failed to strike at the edge (%d searches)", searches);
    CHECKF(found_below >= 1, "no search found the surface below the edge");
}

static void stance_reflex_steps_while_turning_on_the_spot(sc_model *model)
{
    test_mesh mesh = test_flat_ground(2.0);
    sc_world *world = world_with(&mesh);
    CHECK(world != NULL);
    if (!world)
        return;
    char err[256];
    int id;
    sc_creature_def def = sc_default_creature_def();
    CHECK(sc_world_add_creature(world, model, &def, &id, err, sizeof err) == SC_OK);
    sc_body_state start;
    sc_world_body_state(world, id, &start);
    /* a heading straight behind at a crawl too slow to count as walking: a turn on the spot */
    sc_vec3 back = test_rotate(start.rotation, (sc_vec3){-1e-3, 0, 0});
    sc_steering steer = {SC_STEER_VELOCITY, back, {0, 0, 0}, 0, 0};
    sc_world_set_steering(world, id, &steer, err, sizeof err);
    int legs = sc_model_leg_count(model);
    int32_t states[SC_MAX_LEGS], previous[SC_MAX_LEGS];
    sc_creature_output out = {0};
    out.leg_states = states;
    sc_world_read_creature(world, id, &out);
    for (int l = 0; l < legs; l++)
        previous[l] = states[l];
    int steps = 0, fewest = legs;
    for (int f = 0; f < 240; f++) {
        sc_world_step(world, 1.0 / 60, err, sizeof err);
        sc_world_read_creature(world, id, &out);
        int anchored = 0;
        for (int l = 0; l < legs; l++) {
            steps += previous[l] == SC_LEG_STANCE && states[l] == SC_LEG_SWING;
            anchored += states[l] == SC_LEG_STANCE;
            previous[l] = states[l];
        }
        if (anchored < fewest)
            fewest = anchored;
    }
    sc_body_state end;
    sc_world_body_state(world, id, &end);
    /* settled: every planted foot stepped back near its rest place under the turned body */
    double contacts[3 * SC_MAX_LEGS], worst_offset = 0, stride = 0;
    out.contacts = contacts;
    sc_world_read_creature(world, id, &out);
    const sc_attributes *attrs = sc_model_attributes(model);
    for (int l = 0; l < legs; l++) {
        sc_leg_info info;
        sc_model_leg_info(model, l, &info);
        sc_vec3 rest = test_rotate(end.rotation, info.rest_foot);
        double dx = contacts[3 * l] - end.position.x - rest.x;
        double dy = contacts[3 * l + 1] - end.position.y - rest.y;
        if (states[l] == SC_LEG_STANCE && hypot(dx, dy) > worst_offset)
            worst_offset = hypot(dx, dy);
        stride = fmax(stride, attrs->legs[l].max_stride);
    }
    sc_vec3 f0 = test_rotate(start.rotation, (sc_vec3){1, 0, 0});
    sc_vec3 f1 = test_rotate(end.rotation, (sc_vec3){1, 0, 0});
    double turned = acos(fmax(-1.0, fmin(1.0, f0.x * f1.x + f0.y * f1.y + f0.z * f1.z))) * 180 /
                    3.14159265358979323846;
    double moved =
        sqrt(pow(end.position.x - start.position.x, 2) + pow(end.position.y - start.position.y, 2));
    sc_leg_info info;
    sc_model_leg_info(model, 0, &info);
    double leg = info.length;
    printf("turning on the spot: turned %.1f deg in 4 s, %d steps, moved %.1f mm (%.2f legs), "
           "fewest anchored %d\n",
           turned, steps, moved * 1e3, moved / leg, fewest);
    CHECKF(turned > 150, "the body turned only %.1f deg toward a heading behind it", turned);
    CHECKF(steps >= legs, "the stance reflex stepped only %d times while turning", steps);
    CHECKF(moved < 0.5 * leg, "the body wandered %.1f mm while turning on the spot", moved * 1e3);
    CHECKF(fewest * 2 >= legs, "only %d feet anchored while turning", fewest);
    printf("after the turn the farthest planted foot is %.1f mm from its rest place (MaxStride "
           "%.1f mm)\n",
           worst_offset * 1e3, stride * 1e3);
    CHECKF(worst_offset < 0.5 * stride, "a planted foot stayed %.1f mm from its rest place",
           worst_offset * 1e3);
    sc_world_free(world);
}

int main(void)
{
    sc_model *model = test_load_model("huntsman");
    CHECK(model != NULL);
    if (!model)
        return sc_test_finish("reflexes");
    search_reflex_finds_the_surface_below_a_precipice(model);
    stance_reflex_steps_while_turning_on_the_spot(model);
    sc_model_free(model);
    return sc_test_finish("reflexes");
}
