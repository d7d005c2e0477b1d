/* Scuttle world: a static environment and the creature instances walking on it (like mjData). */
#ifndef SCUTTLE_WORLD_H
#define SCUTTLE_WORLD_H

#include "scuttle/base.h"
#include "scuttle/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A simulation world: environment meshes (ODE + Embree) and creature instances. */
typedef struct sc_world sc_world;

/** World settings; get defaults from sc_default_world_def(). */
typedef struct sc_world_def {
    sc_vec3 gravity;   /* m/s^2, default (0, 0, -9.81) */
    int substeps;      /* physics substeps per sc_world_step call, default 4 */
    int max_creatures; /* capacity reserved up front so stepping never allocates, default 256 */
    int max_props; /* props the world may hold (props.h), reserved with the first, default 1024 */
    double prop_tolerance; /* metres a moving prop may stray from where feet and whiskers see it
                              before its queries are rebuilt, default 0.0005 (0: every move) */
} sc_world_def;

/** Returns the default world settings. */
sc_world_def sc_default_world_def(void);

/** Creates an empty world. */
sc_status sc_world_create(const sc_world_def *def, sc_world **out, char *err, size_t err_len);

/** Frees a world and all its creatures (the models stay the caller's). NULL is allowed. */
void sc_world_free(sc_world *world);

/** Adds a static triangle mesh: positions[3*vertex_count] world space, triangles[3*triangle_count].
 */
sc_status sc_world_add_mesh(sc_world *world, const double *positions, int vertex_count,
                            const int32_t *triangles, int triangle_count, char *err,
                            size_t err_len);

/** Builds the acceleration structures; meshes can no longer be added, creatures can. */
sc_status sc_world_commit(sc_world *world, char *err, size_t err_len);

/** How the orientation module finds the slope the body should follow. */
typedef enum sc_orient_mode {
    SC_ORIENT_FEET = 0,   /* from the anchored feet (paper §5.6): the default */
    SC_ORIENT_RAYCAST = 1 /* legacy (paper §5.5): rays cast down from the body, for comparison */
} sc_orient_mode;

/** Where and how a creature starts. */
typedef struct sc_creature_def {
    sc_vec3 position;   /* a point near the surface to stand on */
    sc_vec3 up;         /* initial body up, or zero for the normal of that surface */
    double heading_deg; /* about the surface normal, counter-clockwise from world +X projected */
    double scale;       /* uniform creature scale, default 1 */
    uint64_t seed;      /* seed of the creature's random choices */
    sc_orient_mode orient_mode; /* default SC_ORIENT_FEET */
    double orient_swing_rate;   /* extra orientation updates per second while a leg swings (the
                                   micro changes of §5.6, at scale 1); 0: on anchoring only */
} sc_creature_def;

/** Returns the default creature definition (origin, surface normal up, heading 0, scale 1, seed 1,
    orientation from the feet on anchoring only). */
sc_creature_def sc_default_creature_def(void);

/** Adds a creature of model standing on the surface nearest def->position; *out_id is its index. */
sc_status sc_world_add_creature(sc_world *world, const sc_model *model, const sc_creature_def *def,
                                int *out_id, char *err, size_t err_len);

/** Returns the number of creatures. */
int sc_world_creature_count(const sc_world *world);

/** What the behavioural layer asks the gait generator for. */
typedef enum sc_steer_mode {
    SC_STEER_IDLE = 0,     /* stand still */
    SC_STEER_VELOCITY = 1, /* walk at velocity (projected on the surface) */
    SC_STEER_GOAL = 2      /* seek the goal at speed and arrive within arrive_radius */
} sc_steer_mode;

/** A steering request. */
typedef struct sc_steering {
    sc_steer_mode mode;
    sc_vec3 velocity;     /* m/s, for SC_STEER_VELOCITY */
    sc_vec3 goal;         /* world point, for SC_STEER_GOAL */
    double speed;         /* m/s cruise speed for SC_STEER_GOAL; 0 means the model's MaxSpeed */
    double arrive_radius; /* metres; slows down inside 3x and stops inside it */
} sc_steering;

/** Sets a creature's steering; takes effect at the next step. */
sc_status sc_world_set_steering(sc_world *world, int id, const sc_steering *steering, char *err,
                                size_t err_len);

/** Advances every creature by dt seconds in def.substeps substeps; never allocates. */
sc_status sc_world_step(sc_world *world, double dt, char *err, size_t err_len);

/** State of one leg in the step cycle. */
typedef enum sc_leg_state {
    SC_LEG_STANCE = 0, /* anchored: the foot is fixed on a surface */
    SC_LEG_SWING = 1,  /* following its stride path */
    SC_LEG_SEARCH = 2  /* failed to strike: probing for a surface (search reflex) */
} sc_leg_state;

/** Flags raised by the regulator modules and reflexes, per leg. */
enum {
    SC_FLAG_STRETCHED = 1, /* limb integrity: the target is beyond the comfortable reach */
    SC_FLAG_HOP = 2        /* the swing is the search reflex's hop to a surface it found */
};

/** Caller-owned output arrays for one creature; NULL arrays are skipped. */
typedef struct sc_creature_output {
    double root_position[3]; /* world position of the root bone */
    double root_rotation[4]; /* world rotation of the root bone, wxyz */
    double *bone_rotations;  /* [4 * bone_count] local rotation relative to rest, wxyz */
    int32_t *leg_states;     /* [leg_count] sc_leg_state */
    int32_t *leg_flags;      /* [leg_count] SC_FLAG_* bits */
    double *targets;         /* [3 * leg_count] target node centres, world */
    double *contacts;        /* [3 * leg_count] last contact point of each foot, world */
    double *contact_normals; /* [3 * leg_count] surface normal at that contact, world */
    double *phases; /* [leg_count] stride phase: now if swinging, at the strike if anchored */
} sc_creature_output;

/** Copies a creature's current pose and leg states into caller-provided arrays. */
sc_status sc_world_read_creature(const sc_world *world, int id, sc_creature_output *out);

/** Body state of a creature, for tests and tools. */
typedef struct sc_body_state {
    sc_vec3 position; /* body frame origin, world */
    sc_quat rotation; /* body frame (x forward, y left, z up) in world */
    sc_vec3 velocity; /* m/s */
    double elevation; /* current height over the anchored feet's plane, metres */
    int anchored;     /* legs in stance */
} sc_body_state;

/** Fills *out with the creature's body state. */
sc_status sc_world_body_state(const sc_world *world, int id, sc_body_state *out);

/** Nearest surface point to p within max_distance (Embree point query); returns 0 when none. */
int sc_world_nearest_surface(const sc_world *world, sc_vec3 p, double max_distance,
                             sc_vec3 *out_point, sc_vec3 *out_normal);

/** First surface hit by the ray origin + t*dir (dir unit), t in [0, max_t]; returns 0 when none. */
int sc_world_raycast(const sc_world *world, sc_vec3 origin, sc_vec3 dir, double max_t,
                     double *out_t, sc_vec3 *out_normal);

#ifdef __cplusplus
}
#endif

#endif
