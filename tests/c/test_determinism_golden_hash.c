/* Determinism: the same inputs and seed give bit-identical outputs (a golden hash), two creatures
   stepped in lockstep from one model stay identical, and another seed gives another walk. */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scenes.h"
#include "testing.h"

/* hash of 300 frames of a huntsman on the stairs, seed 7, per compiler and build type (compilers
   fold constant math differently, and one ulp grows over 300 frames); update only for an
   intended change of behaviour */
typedef struct golden {
    const char *build;
    uint64_t hash;
} golden;
static const golden GOLDEN[] = {
    {"GNU-Release", 0xe777f9189c2b4b03ULL},
    {"Clang-Debug", 0xe777f9189c2b4b03ULL},
};

static uint64_t run(const sc_model *model, uint64_t seed, int frames)
{
    char err[512];
    test_mesh stairs = test_stairs();
    sc_world *world = test_world(&stairs, 4);
    test_mesh_free(&stairs);
    if (!world)
        return 0;
    int id;
    sc_creature_def def = sc_default_creature_def();
    def.seed = seed;
    def.heading_deg = 10;
    if (sc_world_add_creature(world, model, &def, &id, err, sizeof err) != SC_OK) {
        sc_world_free(world);
        return 0;
    }
    sc_steering steer = {SC_STEER_GOAL, {0, 0, 0}, {1.2, 0.1, 0.4}, 0, 0.03};
    sc_world_set_steering(world, id, &steer, err, sizeof err);
    int bones = sc_model_bone_count(model), legs = sc_model_leg_count(model);
    double *rotations = malloc(sizeof(double) * 4 * (size_t)bones);
    double targets[3 * SC_MAX_LEGS];
    int32_t states[SC_MAX_LEGS];
    sc_creature_output out = {0};
    out.bone_rotations = rotations;
    out.targets = targets;
    out.leg_states = states;
    uint64_t hash = 0xcbf29ce484222325ULL;
    for (int f = 0; f < frames; f++) {
        sc_world_step(world, 1.0 / 60, err, sizeof err);
        sc_world_read_creature(world, id, &out);
        hash = test_hash(hash, out.root_position, sizeof out.root_position);
        hash = test_hash(hash, out.root_rotation, sizeof out.root_rotation);
        hash = test_hash(hash, rotations, sizeof(double) * 4 * (size_t)bones);
        hash = test_hash(hash, targets, sizeof(double) * 3 * (size_t)legs);
        hash = test_hash(hash, states, sizeof(int32_t) * (size_t)legs);
    }
    free(rotations);
    sc_world_free(world);
    return hash;
}

int main(void)
{
    sc_model *model = test_load_model("huntsman");
    CHECK(model != NULL);
    if (!model)
        return sc_test_finish("determinism golden hash");
    uint64_t first = run(model, 7, 300), second = run(model, 7, 300), other = run(model, 8, 300);
    printf("hash seed 7: 0x%016" PRIx64 ", again: 0x%016" PRIx64 ", seed 8: 0x%016" PRIx64 "\n",
           first, second, other);
    CHECK(first == second);
    CHECK(first != other);
    int known = 0;
    for (size_t g = 0; g < sizeof GOLDEN / sizeof GOLDEN[0]; g++) {
        if (strcmp(GOLDEN[g].build, SCUTTLE_BUILD_KEY) == 0) {
            known = 1;
            CHECKF(first == GOLDEN[g].hash,
                   "%s: golden hash 0x%016" PRIx64 " changed to 0x%016" PRIx64, SCUTTLE_BUILD_KEY,
                   GOLDEN[g].hash, first);
        }
    }
    if (!known)
        printf("no golden hash recorded for build %s\n", SCUTTLE_BUILD_KEY);

    /* two creatures of one model, in two worlds stepped in lockstep, stay identical */
    char err[512];
    test_mesh ground = test_flat_ground(5);
    sc_world *a = test_world(&ground, 4), *b = test_world(&ground, 4);
    test_mesh_free(&ground);
    int ia, ib;
    sc_creature_def def = sc_default_creature_def();
    CHECK(sc_world_add_creature(a, model, &def, &ia, err, sizeof err) == SC_OK);
    CHECK(sc_world_add_creature(b, model, &def, &ib, err, sizeof err) == SC_OK);
    sc_steering steer = {SC_STEER_VELOCITY, {0.1, 0.05, 0}, {0, 0, 0}, 0, 0};
    sc_world_set_steering(a, ia, &steer, err, sizeof err);
    sc_world_set_steering(b, ib, &steer, err, sizeof err);
    int bones = sc_model_bone_count(model);
    double *ra = malloc(sizeof(double) * 4 * (size_t)bones),
           *rb = malloc(sizeof(double) * 4 * (size_t)bones);
    int differing = 0;
    for (int f = 0; f < 200; f++) {
        sc_world_step(a, 1.0 / 60, err, sizeof err);
        sc_world_step(b, 1.0 / 60, err, sizeof err);
        sc_creature_output oa = {0}, ob = {0};
        oa.bone_rotations = ra;
        ob.bone_rotations = rb;
        sc_world_read_creature(a, ia, &oa);
        sc_world_read_creature(b, ib, &ob);
        differing += memcmp(ra, rb, sizeof(double) * 4 * (size_t)bones) != 0 ||
                     memcmp(oa.root_position, ob.root_position, sizeof oa.root_position) != 0;
    }
    CHECKF(differing == 0, "%d frames differ between lockstep creatures", differing);
    free(ra);
    free(rb);
    sc_world_free(a);
    sc_world_free(b);
    sc_model_free(model);
    return sc_test_finish("determinism golden hash");
}
