/* Private: per-take creature state and the modules that step it (gait, strides, regulators). */
#ifndef SCUTTLE_CREATURE_H
#define SCUTTLE_CREATURE_H

#include "model_internal.h"
#include "physics.h"
#include "query.h"
#include "scuttle/gait.h"
#include "scuttle/material.h"
#include "scuttle/stride.h"
#include "scuttle/world.h"

/* one leg's simulation state */
typedef struct sc_leg_sim {
    sc_leg_state state;
    int flags;
    int body;          /* physics handle of the target node (a sphere of foot_radius) */
    int pending;       /* the gait or a reflex asked this leg to step */
    int unreachable;   /* the last IK solve could not put the foot on its target */
    int holds_back;    /* planted, and held only through a surface or by too fast a turn */
    sc_vec3 shortfall; /* target minus the foot the last IK solve reached, world */
    sc_vec3 reached;   /* the foot the last IK solve reached, world */
    int reached_fresh; /* reached has not yet been checked for touching a surface */
    sc_vec3 contact;   /* last contact point (foot on the surface) */
    sc_vec3 normal;    /* surface normal there */
    sc_vec3 previous;  /* target centre before the current substep */
    int way_clear;     /* the substep's way from previous to clear_to was cast and met nothing */
    sc_vec3 clear_to;
    /* the current stride */
    sc_stride_path path;
    sc_vec3 origin;        /* target centre at lift-off */
    sc_vec3 direction;     /* unit step direction on the surface (vDirection) */
    sc_vec3 lift;          /* fixed lift direction of a Bezier stride; zero: the body's up */
    double length, height; /* scale of the path's x and y, metres */
    double duration, elapsed;
    double phase;      /* elapsed / duration now, or at the strike that anchored the leg */
    int touched;       /* struck early: resting on touch_point until the swing may end */
    int cleared;       /* the foot has been LIFT_SHARE of a foot radius off every surface since
                          the stride began */
    double clearance;  /* how far the last pose put the foot off the surfaces (negative: behind
                          a face; 0 while planted) */
    double touch_wait; /* seconds resting there so far */
    double touch_gap;  /* how far the foot was from touch_point at the last check */
    int just_planted;  /* anchored since the last pose was solved, or settling onto its foothold
                          since then: the frames so far (0 once it no longer settles) */
    int settling;      /* the last pose was a settling one, short of the foothold */
    sc_vec3 touch_point, touch_normal;
    sc_vec3 takeoff_point, takeoff_normal; /* the surface the foot left for the current swing or
                                              search, and its normal */
    int search_probe;                      /* search reflex: probes tried so far */
    int hopping;                           /* the swing is a search's hop to a surface it found */
    /* the surface the foot stands on */
    int prop;              /* the prop it is anchored on, or -1 */
    int material;          /* material of the surface last struck */
    sc_vec3 local_contact; /* contact in the prop's frame, while anchored on a prop */
    sc_vec3 local_normal;  /* normal in the prop's frame */
    sc_vec3 anchor_normal; /* world normal when it anchored: a prop tipping turns it away */
    double slipping;       /* seconds left sliding down a surface too steep to hold */
    double angles[SC_MAX_LEG_JOINTS];          /* IK state, radians relative to rest */
    double previous_angles[SC_MAX_LEG_JOINTS]; /* the IK's answer a frame earlier */
} sc_leg_sim;

/* what a body whisker found at the last query: a surface point and the direction away from it */
typedef struct whisker_contact {
    int felt;
    sc_vec3 point, dir;
} whisker_contact;

/* one creature instance: the per-take state for a shared model */
typedef struct sc_creature {
    const sc_model *model;
    int id;             /* index in its world */
    double hull_radius; /* bounding sphere of the body hull, metres */
    int detached;       /* adhesion failed: falling until three feet hold again */
    double scale;
    double time_scale; /* durations scale with sqrt(scale) (dynamic similarity) */
    uint64_t rng;
    int body; /* physics handle of the body */
    sc_steering steering;
    sc_vec3 desired_velocity;
    sc_gait_table gait;
    double gait_clock;    /* phase of the gait cycle in [0, 1) */
    double step_duration; /* current full stride path duration, seconds */
    double foot_radius;
    double mass;
    sc_vec3 target_up;    /* orientation module: up the anchored feet ask for */
    sc_vec3 ahead_normal; /* a surface across the way ahead, within the front legs' reach */
    double ahead_share;   /* how near it is: 1 at the body, 0 at the reach or with none */
    int ahead_edge;       /* that surface lies past an edge where the ground ends ahead */
    sc_vec3 heading;      /* the last steering direction on the surface */
    int orient_accurate;  /* 1 when the last update used the weighted plane fit */
    sc_orient_mode orient_mode;
    double orient_swing_period;  /* seconds between updates while a leg swings; 0: none */
    double orient_clock;         /* seconds since the last update while a leg swings */
    int settled;                 /* 1 once a pose has been solved with every planted foot held */
    int held_back;               /* frames in a row a leg held the body back (solve_pose) */
    whisker_contact whiskers[3]; /* front, middle, back; queried once a frame */
    int whiskers_valid;
    double whisker_age; /* seconds since the whiskers' last query */
    sc_vec3 settled_position;
    sc_quat settled_rotation; /* the body where it last stood with every planted foot held */
    sc_leg_sim legs[SC_MAX_LEGS];
    double *bone_rotations; /* [4 * bone_count], refreshed by sc_creature_solve_pose */
} sc_creature;

/* the world's materials and which surface has which; all NULL while none was defined and no
   prop was added (then every surface is the default material) */
typedef struct sc_surfaces {
    const sc_material_def *materials;
    const int *mesh_material; /* per static mesh */
    const int *prop_material; /* per prop */
    int any;
} sc_surfaces;

/* dusty strikes collected during one sc_world_step */
typedef struct sc_strike_sink {
    sc_strike *items;
    int count, capacity;
} sc_strike_sink;

/* everything a creature's modules may touch in its world */
typedef struct sc_creature_env {
    sc_physics *physics;
    const sc_query *query;
    sc_vec3 gravity;
    double frame_dt; /* the caller's step (one animation frame): a swing spans at least two */
    sc_surfaces surfaces;
    sc_strike_sink *strikes;
} sc_creature_env;

/* places a new creature on the surface nearest def->position and creates its bodies */
sc_status sc_creature_init(sc_creature *c, const sc_model *model, const sc_creature_def *def,
                           const sc_creature_env *env, char *err, size_t err_len);

/* releases what sc_creature_init allocated */
void sc_creature_release(sc_creature *c);

/* gait, strides and body forces before the physics substep */
void sc_creature_pre_step(sc_creature *c, const sc_creature_env *env, double dt);

/* strike detection, anchoring, reflexes and regulators after the physics substep */
void sc_creature_post_step(sc_creature *c, const sc_creature_env *env, double dt);

/* solves IK for every leg and refreshes bone_rotations */
void sc_creature_solve_pose(sc_creature *c, const sc_creature_env *env);

/* body frame origin and rotation in world */
void sc_creature_body(const sc_creature *c, const sc_creature_env *env, sc_vec3 *position,
                      sc_quat *rotation);

/* steering: the velocity the behavioural layer asks for, on the surface (steer.c) */
sc_vec3 sc_steer_desired_velocity(const sc_creature *c, sc_vec3 position, sc_quat rotation);

/* orientation module: recompute target_up from the feet (orient.c) */
void sc_orient_update(sc_creature *c, sc_vec3 position, sc_quat rotation);

/* legacy orientation (paper §5.5): target up from rays cast down from the body's front, back
   and sides */
void sc_orient_raycast(sc_creature *c, const sc_creature_env *env, sc_vec3 position,
                       sc_quat rotation);

/* orientation module: the torque toward target_up and the heading (orient.c) */
sc_vec3 sc_orient_torque(const sc_creature *c, sc_quat rotation, sc_vec3 angular_velocity,
                         double inertia);

/* search reflex: one probe for a surface near a leg that failed to strike (reflex.c) */
int sc_reflex_search(sc_creature *c, const sc_creature_env *env, int leg, sc_vec3 position,
                     sc_quat rotation, sc_vec3 *out_point, sc_vec3 *out_normal);

/* stance reflex: whether an idle leg is far enough from its rest place to step (reflex.c) */
int sc_reflex_stance(const sc_creature *c, int leg, sc_vec3 position, sc_quat rotation);

/* the coxa of leg with the body at position and rotation, short of any surface between the
   body's centre and it (a body rolled against a pole): rays cast from inside a solid would find
   its inner faces */
sc_vec3 sc_creature_coxa_in_view(const sc_creature *c, const sc_creature_env *env, int leg,
                                 sc_vec3 position, sc_quat rotation);

/* a uniform random number in [0, 1) from the creature's own stream */
double sc_creature_random(sc_creature *c);

#endif
