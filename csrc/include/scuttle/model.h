/* Scuttle creature model: the immutable compilation of a skeleton and its attributes (like
 * mjModel). */
#ifndef SCUTTLE_MODEL_H
#define SCUTTLE_MODEL_H

#include "scuttle/attributes.h"
#include "scuttle/base.h"
#include "scuttle/skeleton.h"

#ifdef __cplusplus
extern "C" {
#endif

/** An immutable creature model; share one between any number of creature instances and takes. */
typedef struct sc_model sc_model;

/** How legs and body axes are found; zero vectors and NULL names mean "detect from the rig". */
typedef struct sc_model_def {
    sc_vec3 forward; /* creature forward in the skeleton's (Z-up) frame, or zero to detect */
    sc_vec3 up;      /* creature up in the skeleton's frame, or zero to detect */
    /* optional explicit leg mapping: first bone (coxa) of each leg, in leg order
       L1..Ln then R1..Rn (front to back); all NULL to detect */
    const char *leg_roots[SC_MAX_LEGS];
} sc_model_def;

/** Returns a definition that detects everything from the rig. */
sc_model_def sc_default_model_def(void);

/** How the legs were found. */
typedef enum sc_leg_detection {
    SC_DETECT_EXPLICIT = 0, /* from sc_model_def.leg_roots */
    SC_DETECT_NAMING = 1,   /* from the naming convention of rigs/README.md */
    SC_DETECT_GEOMETRY = 2  /* from chains that branch off the body and end in leaves */
} sc_leg_detection;

/** Compiles a model; the skeleton and attributes are copied, so callers may free theirs. */
sc_status sc_model_compile(const sc_skeleton *skeleton, const sc_attributes *attributes,
                           const sc_model_def *def, sc_model **out, char *err, size_t err_len);

/** Frees a model; no creature may still use it. NULL is allowed. */
void sc_model_free(sc_model *model);

/** Returns the number of bones (the skeleton's). */
int sc_model_bone_count(const sc_model *model);

/** Returns the number of legs (6 or 8). */
int sc_model_leg_count(const sc_model *model);

/** Returns the index of the root bone that carries the body. */
int sc_model_root_bone(const sc_model *model);

/** Returns how the legs were found. */
sc_leg_detection sc_model_leg_detection(const sc_model *model);

/** Returns the model's copy of the skeleton (rest pose, Z up). */
const sc_skeleton *sc_model_skeleton(const sc_model *model);

/** Returns the model's copy of the attributes. */
const sc_attributes *sc_model_attributes(const sc_model *model);

/** The body frame: origin at the root bone's rest position, axes in the skeleton frame. */
typedef struct sc_body_frame {
    sc_vec3 origin;
    sc_vec3 forward; /* body x */
    sc_vec3 left;    /* body y = up x forward */
    sc_vec3 up;      /* body z */
} sc_body_frame;

/** Returns the body frame detected (or given) at compile time. */
sc_body_frame sc_model_body_frame(const sc_model *model);

/** A compiled leg: its bones from coxa to end effector and rest measurements. */
typedef struct sc_leg_info {
    char name[SC_ATTR_NAME_MAX];      /* "L1".."R4" */
    int joint_count;                  /* hinge joints, one per jointed bone */
    int bones[SC_MAX_LEG_JOINTS + 1]; /* joint bones, then the end effector bone */
    double length;                    /* sum of segment lengths at rest, metres */
    sc_vec3 rest_foot;                /* end effector at rest, in the body frame */
} sc_leg_info;

/** Fills *out for leg (0..leg_count-1, ordered L1..Ln, R1..Rn). */
sc_status sc_model_leg_info(const sc_model *model, int leg, sc_leg_info *out);

/** A compiled hinge joint: axis and limits as absolute angles about that axis. */
typedef struct sc_joint_info {
    int bone;
    sc_vec3 axis;    /* unit axis in the parent bone's frame (constant while the parent moves) */
    double rest_deg; /* twist of the rest rotation about the axis, degrees */
    double min_deg;  /* absolute lower limit: rest + limit_min */
    double max_deg;  /* absolute upper limit: rest + limit_max */
    double stiffness;
} sc_joint_info;

/** Fills *out for joint (0..joint_count-1) of leg. */
sc_status sc_model_joint_info(const sc_model *model, int leg, int joint, sc_joint_info *out);

/** World positions of every bone from a root transform and local rotations relative to rest. */
void sc_model_forward_kinematics(const sc_model *model, const sc_vec3 *root_position,
                                 const sc_quat *root_rotation, double scale,
                                 const double *bone_rotations, double *out_positions);

/** Writes the 8 corners of the body's collision box (x fastest) into corners[24], in the root
 * bone's frame at scale 1: in world a creature's hull is root_position + root_rotation *
 * (scale * corner), with the root transform of sc_world_read_creature. */
void sc_model_body_hull(const sc_model *model, double corners[24]);

#ifdef __cplusplus
}
#endif

#endif
