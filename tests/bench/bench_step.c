/* Benchmark (not a test): microseconds per creature-step at 60 Hz for 1, 16 and 256 huntsmen on
   rock fields of about 2, 10k and 100k triangles; ratios against the 2-triangle baseline of the
   same run show how cost grows with triangles. Each figure is the fastest of RUNS identical
   takes (the same world, creatures and frames), since the machines this runs on slow down by up
   to 1.5x for minutes at a time; the slowest run is printed beside it. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "scenes.h"
#include "testing.h"

/* identical takes timed per figure */
#define RUNS 5

/* a rough rock field: a height field of n x n quads over size x size metres, bumps of a few cm */
static test_mesh rock_field(int n, double size)
{
    test_mesh m = {0};
    if (n <= 1)
        return test_flat_ground(size / 2);
    m.vertex_count = (n + 1) * (n + 1);
    m.triangle_count = 2 * n * n;
    m.positions = malloc(sizeof(double) * 3 * (size_t)m.vertex_count);
    m.triangles = malloc(sizeof(int32_t) * 3 * (size_t)m.triangle_count);
    for (int j = 0; j <= n; j++) {
        for (int i = 0; i <= n; i++) {
            double x = -size / 2 + size * i / n, y = -size / 2 + size * j / n;
            double *p = m.positions + 3 * (j * (n + 1) + i);
            p[0] = x;
            p[1] = y;
            p[2] = 0.012 * sin(7.1 * x) * cos(5.3 * y) + 0.006 * sin(23.0 * x + 11.0 * y);
        }
    }
    int t = 0;
    for (int j = 0; j < n; j++) {
        for (int i = 0; i < n; i++) {
            int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            int32_t *tri = m.triangles + 6 * t++;
            tri[0] = a, tri[1] = b, tri[2] = d, tri[3] = a, tri[4] = d, tri[5] = c;
        }
    }
    return m;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* microseconds per creature-step for count creatures on mesh, after a settling second */
static double measure(const sc_model *model, const test_mesh *mesh, int count, int frames)
{
    char err[512];
    sc_world *world = test_world(mesh, 4);
    if (!world)
        return -1;
    if (test_add_walkers(world, model, count) < 0) {
        sc_world_free(world);
        return -1;
    }
    for (int f = 0; f < 60; f++)
        sc_world_step(world, 1.0 / 60, err, sizeof err);
    double start = now();
    for (int f = 0; f < frames; f++)
        sc_world_step(world, 1.0 / 60, err, sizeof err);
    double elapsed = now() - start;
    sc_world_free(world);
    return elapsed * 1e6 / ((double)frames * count);
}

int main(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    sc_model *model = test_load_model("huntsman");
    if (!model)
        return 1;
    int grids[3] = {1, 71, 224};
    int counts[3] = {1, 16, 256};
    test_mesh meshes[3];
    for (int g = 0; g < 3; g++)
        meshes[g] = rock_field(grids[g], 4.0);
    double table[3][3];
    printf("scuttle step benchmark: huntsman, 60 Hz frames, 4 substeps, one core, fastest of %d "
           "runs\n",
           RUNS);
    printf("%-12s %10s %12s %14s %10s %12s\n", "triangles", "creatures", "us/creature",
           "ratio to flat", "frames", "slowest run");
    for (int g = 0; g < 3; g++) {
        for (int c = 0; c < 3; c++) {
            int frames = counts[c] >= 256 ? 120 : 240;
            double fastest = HUGE_VAL, slowest = 0;
            for (int run = 0; run < RUNS; run++) {
                double us = measure(model, &meshes[g], counts[c], frames);
                fastest = fmin(fastest, us);
                slowest = fmax(slowest, us);
            }
            table[g][c] = fastest;
            printf("%-12d %10d %12.2f %14.2f %10d %12.2f\n", meshes[g].triangle_count, counts[c],
                   table[g][c], table[g][c] / table[0][c], frames, slowest);
        }
    }
    printf("growth 1 -> 256 creatures on %d triangles: %.2fx per creature\n",
           meshes[2].triangle_count, table[2][2] / table[2][0]);
    for (int g = 0; g < 3; g++)
        test_mesh_free(&meshes[g]);
    sc_model_free(model);
    return 0;
}
