/* Private layout of the compiled creature model, shared by the simulation modules. */
#ifndef SCUTTLE_MODEL_INTERNAL_H
#define SCUTTLE_MODEL_INTERNAL_H

#include "scuttle/model.h"

/* one hinge joint of a compiled leg */
typedef struct sc_model_joint {
    int bone;
    sc_vec3 axis_bone;   /* hinge axis in the bone's rest frame: delta = R(axis_bone, angle) */
    sc_vec3 axis_parent; /* the same axis in the parent's frame */
    double rest;         /* twist of the rest rotation about axis_parent, radians */
    double lower, upper; /* limits relative to rest, radians */
    double stiffness;
    double inv_stiffness; /* 1 / stiffness, the joint's share of a least squares step */
    sc_quat rest_axis;    /* rest_local (0, axis_bone): rest_local R(axis_bone, a) is
                             cos(a/2) rest_local + sin(a/2) rest_axis */
} sc_model_joint;

/* a compiled leg: joints from coxa outward, then the end effector */
typedef struct sc_model_leg {
    sc_leg_info info;
    sc_model_joint joints[SC_MAX_LEG_JOINTS];
    int parent_bone;                        /* the body bone the coxa hangs from */
    sc_vec3 offsets[SC_MAX_LEG_JOINTS + 1]; /* rest position of each chain bone in its parent */
    sc_quat rest_local[SC_MAX_LEG_JOINTS + 1];
    sc_vec3 rest_foot_body; /* rest end effector in the body frame */
    sc_vec3 coxa_body;      /* coxa base in the body frame */
    double reach;           /* straight-line distance coxa -> foot at full extension */
    int side;               /* 0 left, 1 right */
    int rank;               /* 0 front .. n-1 back */
} sc_model_leg;

struct sc_model {
    sc_skeleton skeleton; /* owned copy */
    sc_attributes attributes;
    int root;
    sc_leg_detection detection;
    sc_body_frame frame;
    sc_quat body_rotation;   /* body axes in the skeleton frame */
    sc_quat root_in_body;    /* root bone rest rotation relative to the body frame */
    int *order;              /* bones sorted parents first */
    sc_vec3 *rest_world_pos; /* rest transforms in the skeleton frame */
    sc_quat *rest_world_rot;
    int leg_count;
    sc_model_leg legs[SC_MAX_LEGS];
    sc_vec3 hull[16]; /* body collision hull points in the body frame */
    int hull_count;
    double rest_elevation; /* body origin over the rest feet's plane, metres */
};

#endif
