/* Test scenes and measurements shared by the C tests and benchmarks. */
#ifndef SCUTTLE_TEST_SCENES_H
#define SCUTTLE_TEST_SCENES_H

#include "scuttle/model.h"
#include "scuttle/skeleton.h"
#include "scuttle/world.h"

/** Staircase used by the scenario tests: riser 5 cm, tread 12 cm, first riser at x = 0.3 m. */
#define STAIRS_RISER 0.05
#define STAIRS_TREAD 0.12
#define STAIRS_START 0.3
#define STAIRS_STEPS 14

/** A growable triangle mesh in flat arrays. */
typedef struct test_mesh {
    double *positions;
    int32_t *triangles;
    int vertex_count, triangle_count;
} test_mesh;

/** Adds a quad (a, b, c, d counter-clockwise seen from its front). */
void test_mesh_quad(test_mesh *mesh, const double a[3], const double b[3], const double c[3],
                    const double d[3]);

/** Frees the mesh arrays. */
void test_mesh_free(test_mesh *mesh);

/** Returns v rotated by the unit quaternion q (wxyz). */
sc_vec3 test_rotate(sc_quat q, sc_vec3 v);

/** Adds the axis-aligned box lo..hi with its faces pointing out. */
void test_mesh_box(test_mesh *mesh, const double lo[3], const double hi[3]);

/** A flat square of half-size half at height 0. */
test_mesh test_flat_ground(double half);

/** The staircase along +x, 1 m wide, with flat ground before it and a landing after it. */
test_mesh test_stairs(void);

/** Height of the staircase surface at x. */
double test_stairs_height(double x);

/** Depth of (x, z) below the staircase surface (0 when above or on it). */
double test_stairs_depth(double x, double z);

/** Walks model (seed, 60 Hz, 4 substeps) on the staircase from start at heading_deg toward goal
    for frames frames, writing the root's x and z at every frame into x and z and, if
    final_rotation is not NULL, the body's rotation at the end (w NaN if it cannot be read);
    returns 0, or -1 (printed, naming species) on an error or a non-finite root. */
int test_stairs_track(const sc_model *model, const char *species, sc_vec3 start, double heading_deg,
                      sc_vec3 goal, int seed, int frames, double *x, double *z,
                      sc_quat *final_rotation);

/** Loads rigs/NAME.skeleton.xml and presets/NAME.json into a model; prints and returns NULL on
 * error. */
sc_model *test_load_model(const char *name);

/** Creates a committed world holding mesh. */
sc_world *test_world(const test_mesh *mesh, int substeps);

/** 64-bit FNV-1a over bytes, continuing from hash. */
uint64_t test_hash(uint64_t hash, const void *data, size_t size);

/** Sum of the absolute component differences of two quaternions, up to their sign. */
double test_quat_distance(sc_quat a, sc_quat b);

/** Sum of the absolute coordinate differences of two vectors. */
double test_vec_distance(sc_vec3 a, sc_vec3 b);

/** Checks that every bone of a is in b with the same parent (by name) and transform within tol. */
void test_check_same_skeleton(const sc_skeleton *a, const sc_skeleton *b, double tol,
                              const char *what);

/** What the walk scenario measures from the step outputs (root transform + bone rotations). */
typedef struct walk_metrics {
    double final_distance; /* body to goal at the end, metres */
    double worst_slip;     /* largest drift of an anchored foot since it anchored, metres */
    double worst_depth;    /* deepest leg point below the surface, metres */
    int fewest_anchored;   /* fewest feet in stance at any frame */
    int non_finite;        /* frames with a NaN or infinity in the outputs */
    int reached_frame;     /* first frame within 0.1 m of the goal, or -1 */
    double largest_turn;   /* largest turn of any bone between two frames, degrees */
} walk_metrics;

/** Walks model for 10 s at 60 Hz toward goal on flat ground or the staircase, starting at
    heading_deg, measuring as it goes. */
walk_metrics test_walk(sc_model *model, int stairs, sc_vec3 goal, double heading_deg);

/** Prints the metrics and checks them: goal reached, slip <= 1 mm, depth <= 2 mm, half anchored,
    no bone turning more than 30 degrees between two frames. */
void test_check_walk(const char *name, walk_metrics m, int legs);

#include "scuttle/material.h"

/** Glass of the material tests (as in presets/materials.json): slippery, slip angle 30 deg. */
sc_material_def test_glass(void);

/** Rough wood of the material tests: grippy, no slip. */
sc_material_def test_wood(void);

/** Highest body height over the floor reached by model walking up a pane of material tilted
    slope_deg, starting on the floor before it; 10 s at 60 Hz. */
double test_climb_pane(sc_model *model, const sc_material_def *material, double slope_deg,
                       double *pane_length);

/** Adds count huntsman-like walkers of model on a grid over [-1.5, 1.5]^2, each walking at
    (0.12, 0.04) m/s with its own seed (the benchmarks' crowd); returns -1 (printed) on error. */
int test_add_walkers(sc_world *world, const sc_model *model, int count);

#endif
