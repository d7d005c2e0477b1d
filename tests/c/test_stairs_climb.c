/* Scenario: a cockroach (rest height 7 mm) and a tarantula (14 mm) climb the staircase, whose
   5 cm risers are seven and four times their heights: each riser is a wall with a convex edge
   at its top. Within 20 s at 60 Hz each must have come over two risers (its body past the
   second step's riser by a body length, above its tread), for each of four seeds. Measured from
   the step outputs (root position) and the body state (pitch). Gating since session 27, when
   both species came over 3-4 risers in every run (the tarantula had come over none while its
   middle and back whiskers held its body down on the tread at the riser's foot); the pitch
   each ends with is printed. */
#include <math.h>
#include <stdio.h>

#include "scenes.h"
#include "testing.h"

#define FRAMES 1200
#define SEEDS 4
#define STEPS_NEEDED 2

/* a species on the stairs: its rig and the body length its root must clear a riser by */
typedef struct climber {
    const char *species;
    double body_length;
} climber;

/* the steps the root has come over: past a step's riser by a body length, above its tread */
static int steps_climbed(double x, double z, double body_length)
{
    int steps = 0;
    for (int k = 0; k < STAIRS_STEPS; k++)
        if (x > STAIRS_START + k * STAIRS_TREAD + body_length && z > (k + 1) * STAIRS_RISER)
            steps = k + 1;
    return steps;
}

/* the body's pitch up from the world's horizontal, degrees: the angle its forward axis (the
   body frame's x) makes with the floor's plane */
static double pitch_deg(sc_quat q)
{
    double fz = test_rotate(q, (sc_vec3){1, 0, 0}).z;
    return asin(fmax(-1.0, fmin(1.0, fz))) * 180.0 / M_PI;
}

/* the most steps the creature of seed comes over in FRAMES frames, with the farthest root x and
   the pitch at the end; -1 on an error */
static int climb(const sc_model *model, const climber *who, int seed, double *farthest,
                 double *final_pitch)
{
    static double x[FRAMES], z[FRAMES];
    sc_vec3 start = {STAIRS_START - 0.15, 0, 0};
    sc_vec3 goal = {STAIRS_START + 1.0, 0, test_stairs_height(STAIRS_START + 1.0)};
    sc_quat rotation;
    int status =
        test_stairs_track(model, who->species, start, 0.0, goal, seed, FRAMES, x, z, &rotation);
    *final_pitch = isnan(rotation.w) ? NAN : pitch_deg(rotation);
    if (status != 0)
        return -1;
    int most = 0;
    *farthest = -1e9;
    for (int f = 0; f < FRAMES; f++) {
        *farthest = fmax(*farthest, x[f]);
        int steps = steps_climbed(x[f], z[f], who->body_length);
        if (steps > most)
            most = steps;
    }
    return most;
}

int main(void)
{
    const climber climbers[] = {{"cockroach", 0.03}, {"tarantula", 0.05}};
    for (size_t k = 0; k < sizeof climbers / sizeof climbers[0]; k++) {
        const climber *who = &climbers[k];
        sc_model *model = test_load_model(who->species);
        CHECKF(model != NULL, "%s: the rig or preset did not load", who->species);
        if (!model)
            continue;
        for (int seed = 1; seed <= SEEDS; seed++) {
            double farthest = 0, pitch = 0;
            int steps = climb(model, who, seed, &farthest, &pitch);
            printf("%s stairs, seed %d: %d steps climbed in %.0f s, farthest root x %.3f m, "
                   "pitch at the end %.0f deg\n",
                   who->species, seed, steps, FRAMES / 60.0, farthest, pitch);
            CHECKF(steps >= STEPS_NEEDED, "%s seed %d: %d steps climbed, %d needed", who->species,
                   seed, steps, STEPS_NEEDED);
        }
        sc_model_free(model);
    }
    return sc_test_finish("stairs climb");
}
