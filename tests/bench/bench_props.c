/* Benchmark (not a test): microseconds per step at 60 Hz for 1 and 16 huntsmen, without props and
   among 200 props (boxes, cylinders, spheres and rocks strewn and stacked on flat ground, light
   and heavy), measured in the same run; and what one re-commit of the props' Embree scene costs
   when every prop has moved, against the step it is part of. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "../../csrc/src/query.h" /* private: the props' re-commit is timed on its own */
#include "scenes.h"
#include "scuttle/props.h"
#include "testing.h"

#define PROPS 200

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* a small deterministic generator for the prop layout */
static double uniform(uint64_t *s, double lo, double hi)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * (double)(*s >> 11) / 9007199254740992.0;
}

/* an octahedron rock of half sizes a, b, c (its hull: 6 vertices, 8 triangles) */
static const int32_t rock_triangles[24] = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4,
                                           2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};

static int add_props(sc_world *w, int count, double *rock_positions)
{
    char err[512];
    uint64_t s = 12345;
    for (int i = 0; i < count; i++) {
        sc_prop_def d = sc_default_prop_def();
        d.dynamic = 1;
        double size = uniform(&s, 0.02, 0.08);
        /* a quarter heavy (1 kg), the rest light (5-50 g) */
        d.mass = i % 4 == 0 ? 1.0 : uniform(&s, 0.005, 0.05);
        int kind = i % 4;
        double height = size;
        if (kind == 0) {
            d.shape = SC_SHAPE_BOX;
            d.size = (sc_vec3){size, uniform(&s, 0.5, 1.0) * size, 0.6 * size};
            height = 0.6 * size;
        } else if (kind == 1) {
            d.shape = SC_SHAPE_CYLINDER;
            d.size = (sc_vec3){0.5 * size, 0, size};
        } else if (kind == 2) {
            d.shape = SC_SHAPE_SPHERE;
            d.size = (sc_vec3){0.5 * size, 0, 0};
        } else {
            double *v = rock_positions + 18 * i;
            double a = 0.5 * size, b = 0.4 * size, c = 0.3 * size;
            double corners[18] = {a, 0, 0, -a, 0, 0, 0, b, 0, 0, -b, 0, 0, 0, c, 0, 0, -c};
            for (int k = 0; k < 18; k++)
                v[k] = corners[k];
            d.shape = SC_SHAPE_CONVEX;
            d.positions = v;
            d.vertex_count = 6;
            d.triangles = rock_triangles;
            d.triangle_count = 8;
            height = 2 * c;
        }
        /* on a grid over the creatures' field, every fifth one stacked on its neighbour */
        double x = -1.6 + 3.2 * (i % 15) / 14.0 + uniform(&s, -0.03, 0.03);
        double y = -1.6 + 3.2 * ((i / 15) % 14) / 13.0 + uniform(&s, -0.03, 0.03);
        double z = 0.5 * height + (i % 5 == 4 ? 0.09 : 0.0);
        d.position = (sc_vec3){x, y, z};
        if (sc_world_add_prop(w, &d, NULL, err, sizeof err) != SC_OK) {
            fprintf(stderr, "prop %d: %s\n", i, err);
            return 0;
        }
    }
    return 1;
}

/* microseconds per world step for count creatures among props props, after a settling second */
static double measure(const sc_model *model, int count, int props, int frames, double tolerance,
                      int *awake)
{
    char err[512];
    test_mesh ground = test_flat_ground(2.5);
    sc_world *w = NULL;
    static double rocks[18 * PROPS];
    sc_world_def wd = sc_default_world_def();
    wd.prop_tolerance = tolerance;
    if (sc_world_create(&wd, &w, err, sizeof err) != SC_OK ||
        sc_world_add_mesh(w, ground.positions, ground.vertex_count, ground.triangles,
                          ground.triangle_count, err, sizeof err) != SC_OK ||
        !add_props(w, props, rocks) || sc_world_commit(w, err, sizeof err) != SC_OK) {
        fprintf(stderr, "%s\n", err);
        test_mesh_free(&ground);
        sc_world_free(w);
        return -1;
    }
    test_mesh_free(&ground);
    if (test_add_walkers(w, model, count) < 0) {
        sc_world_free(w);
        return -1;
    }
    for (int f = 0; f < 60; f++)
        sc_world_step(w, 1.0 / 60, err, sizeof err);
    *awake = 0;
    double start = now();
    for (int f = 0; f < frames; f++) {
        sc_world_step(w, 1.0 / 60, err, sizeof err);
        for (int i = 0; i < props; i++)
            *awake += sc_world_prop_awake(w, i);
    }
    double elapsed = now() - start;
    sc_world_free(w);
    return elapsed * 1e6 / frames;
}

/* microseconds per re-commit of the props' Embree scene of props instances, moved of them moved */
static double measure_commit(int props, int moved, int rounds)
{
    char err[512];
    sc_query *q = NULL;
    test_mesh ground = test_flat_ground(2.5);
    double box[24];
    int32_t tris[36] = {0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4,
                        2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5};
    for (int k = 0; k < 8; k++)
        box[3 * k] = k & 1 ? 0.02 : -0.02, box[3 * k + 1] = k & 2 ? 0.02 : -0.02,
                box[3 * k + 2] = k & 4 ? 0.02 : -0.02;
    if (sc_query_create(&q, err, sizeof err) != SC_OK ||
        sc_query_add_mesh(q, ground.positions, ground.vertex_count, ground.triangles,
                          ground.triangle_count, err, sizeof err) != SC_OK) {
        test_mesh_free(&ground);
        sc_query_free(q);
        return -1;
    }
    test_mesh_free(&ground);
    for (int i = 0; i < props; i++) {
        int id;
        sc_vec3 at = {-1.6 + 0.2 * (i % 16), -1.6 + 0.2 * (i / 16), 0.02};
        if (sc_query_add_prop(q, box, 8, tris, 12, at, (sc_quat){1, 0, 0, 0}, props, &id, err,
                              sizeof err) != SC_OK) {
            sc_query_free(q);
            return -1;
        }
    }
    sc_query_commit(q, err, sizeof err);
    double start = now();
    for (int r = 0; r < rounds; r++) {
        for (int i = 0; i < moved; i++) {
            sc_vec3 at = {-1.6 + 0.2 * (i % 16), -1.6 + 0.2 * (i / 16), 0.02 + 1e-4 * (r + 1)};
            sc_query_set_prop_pose(q, i, at, (sc_quat){1, 0, 0, 0}, 0.0);
        }
        sc_query_update(q);
    }
    double elapsed = now() - start;
    sc_query_free(q);
    return elapsed * 1e6 / rounds;
}

int main(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    sc_model *model = test_load_model("huntsman");
    if (!model)
        return 1;
    int creatures[2] = {1, 16}, props[2] = {0, PROPS};
    double table[2][2];
    int awake[2][2];
    int frames = 240;
    printf("scuttle props benchmark: huntsman, 60 Hz frames, 4 substeps, one core, %d frames\n",
           frames);
    printf("%10s %8s %12s %14s %16s\n", "creatures", "props", "us/step", "us/creature",
           "awake props/step");
    for (int c = 0; c < 2; c++) {
        for (int p = 0; p < 2; p++) {
            table[c][p] = measure(model, creatures[c], props[p], frames,
                                  sc_default_world_def().prop_tolerance, &awake[c][p]);
            printf("%10d %8d %12.1f %14.1f %16.1f\n", creatures[c], props[p], table[c][p],
                   table[c][p] / creatures[c], (double)awake[c][p] / frames);
        }
    }
    printf("props cost: %.1f us/step with 1 creature, %.1f us/step with 16\n",
           table[0][1] - table[0][0], table[1][1] - table[1][0]);
    /* the same worlds with the queries rebuilt on every move of a prop, and never */
    double tolerances[2] = {0, 1e2};
    const char *what[2] = {"every move (tolerance 0)", "never (tolerance 100 m)"};
    for (int t = 0; t < 2; t++)
        for (int c = 0; c < 2; c++) {
            int n;
            double us = measure(model, creatures[c], PROPS, frames, tolerances[t], &n);
            printf("%2d creatures, %d props, queries rebuilt %s: %.1f us/step\n", creatures[c],
                   PROPS, what[t], us);
        }
    int moved[3] = {1, 20, PROPS};
    for (int k = 0; k < 3; k++) {
        double commit = measure_commit(PROPS, moved[k], 1000);
        printf("Embree re-commit of %d prop instances, %d moved: %.1f us (%.0f%% of the "
               "16-creature step with props; once per substep it would be %.0f%%)\n",
               PROPS, moved[k], commit, 100 * commit / table[1][1], 400 * commit / table[1][1]);
    }
    sc_model_free(model);
    return 0;
}
