/* Scenario (open: run and reported, not gating): a cockroach (rest height 7 mm) and a tarantula
   (14 mm) walk down the staircase from its top landing, each 5 cm riser a drop of seven and four
   times their heights over a convex edge. Within 20 s at 60 Hz each must have come down
   STEPS_NEEDED risers (its root past a riser's foot by a body length, below the riser's top),
   for each of four seeds. Measured from the step outputs (root position); the farthest root x
   and the risers each run came down are printed. Open since session 29: the cockroach comes down
   4, 2, 3 and 2 risers, the tarantula 0, 1, 1 and 0 (it stands at the top landing's edge, its
   middle feet stepping in place on the riser below it, README "Down a step"). */
#include <math.h>
#include <stdio.h>

#include "scenes.h"
#include "testing.h"

#define FRAMES 1200
#define SEEDS 4
#define STEPS_NEEDED 2

/* a species on the stairs: its rig and the body length its root must clear a riser by */
typedef struct descender {
    const char *species;
    double body_length;
} descender;

/* the risers the root has come down: past a riser's foot by a body length, below its top */
static int steps_descended(double x, double z, double body_length)
{
    int steps = 0;
    for (int k = STAIRS_STEPS - 1; k >= 0; k--)
        if (x < STAIRS_START + k * STAIRS_TREAD - body_length && z < (k + 1) * STAIRS_RISER)
            steps = STAIRS_STEPS - k;
    return steps;
}

/* the most risers the creature of seed comes down in FRAMES frames, with the least root x; -1
   on an error */
static int descend(const sc_model *model, const descender *who, int seed, double *least_x)
{
    static double x[FRAMES], z[FRAMES];
    double top_x = STAIRS_START + (STAIRS_STEPS - 1) * STAIRS_TREAD;
    sc_vec3 start = {top_x + 0.15, 0, STAIRS_STEPS * STAIRS_RISER};
    sc_vec3 goal = {STAIRS_START - 0.2, 0, 0};
    if (test_stairs_track(model, who->species, start, 180.0, goal, seed, FRAMES, x, z, NULL) != 0)
        return -1;
    int most = 0;
    *least_x = 1e9;
    for (int f = 0; f < FRAMES; f++) {
        *least_x = fmin(*least_x, x[f]);
        int steps = steps_descended(x[f], z[f], who->body_length);
        if (steps > most)
            most = steps;
    }
    return most;
}

int main(void)
{
    const descender descenders[] = {{"cockroach", 0.03}, {"tarantula", 0.05}};
    for (size_t k = 0; k < sizeof descenders / sizeof descenders[0]; k++) {
        const descender *who = &descenders[k];
        sc_model *model = test_load_model(who->species);
        CHECKF(model != NULL, "%s: the rig or preset did not load", who->species);
        if (!model)
            continue;
        for (int seed = 1; seed <= SEEDS; seed++) {
            double least_x = 0;
            int steps = descend(model, who, seed, &least_x);
            printf("%s down the stairs, seed %d: %d risers in %.0f s, least root x %.3f m\n",
                   who->species, seed, steps, FRAMES / 60.0, least_x);
            CHECKF(steps >= STEPS_NEEDED, "%s seed %d: %d risers came down, %d needed",
                   who->species, seed, steps, STEPS_NEEDED);
        }
        sc_model_free(model);
    }
    return sc_test_finish("stairs descent");
}
