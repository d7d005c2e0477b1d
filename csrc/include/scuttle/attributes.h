/* Scuttle attributes: per-species locomotion parameters (paper §5.1) read from JSON presets. */
#ifndef SCUTTLE_ATTRIBUTES_H
#define SCUTTLE_ATTRIBUTES_H

#include "scuttle/base.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Stepping orders of the gait generator (paper §5.2). */
typedef enum sc_gait {
    SC_GAIT_TRIPOD = 0,   /* hexapod: two alternating tripods */
    SC_GAIT_RIPPLE = 1,   /* hexapod: back-to-front ripple, sides half a cycle apart */
    SC_GAIT_TETRAPOD = 2, /* octopod: alternating tetrapods (L1 R2 L3 R4 / R1 L2 R3 L4) */
    SC_GAIT_WAVE = 3,     /* octopod: back-to-front metachronal wave */
    SC_GAIT_COUNT = 4
} sc_gait;

/** Longest accepted name of a leg ("L1") or joint segment ("femur"), NUL included. */
#define SC_ATTR_NAME_MAX 32

/** One hinge joint of a leg: axis in the leg frame, limits relative to rest, stiffness. */
typedef struct sc_joint_attr {
    char segment[SC_ATTR_NAME_MAX]; /* segment the joint moves: "coxa", "femur", "tibia", ... */
    sc_vec3 axis;     /* unit hinge axis in the leg frame: x outward, y = z × x, z creature up */
    double limit_min; /* degrees relative to the rest pose, <= 0 */
    double limit_max; /* degrees relative to the rest pose, >= 0 */
    double stiffness; /* > 0; higher moves less in IK (weights the solver) */
} sc_joint_attr;

/** Per-leg attributes (paper §5.1 local parameters). */
typedef struct sc_leg_attr {
    char name[SC_ATTR_NAME_MAX]; /* leg name: "L1".."L4", "R1".."R4" (front to back) */
    double max_stride;           /* MaxStride: longest step along the surface, metres */
    double max_height;           /* MaxHeight: highest lift of a swing, metres */
    int joint_count;
    sc_joint_attr joints[SC_MAX_LEG_JOINTS];
} sc_leg_attr;

/** A creature's attributes: global parameters and one entry per leg. */
typedef struct sc_attributes {
    char species[SC_ATTR_NAME_MAX];
    int leg_count;           /* 6 or 8 */
    double max_speed;        /* MaxSpeed: m/s */
    double init_elev;        /* initElev: body height over the feet's surface, metres */
    double init_duration;    /* initDuration: seconds of one full stride path at MaxSpeed */
    double init_orient_sens; /* initOrientSens: c1 of the orientation torque, 1/s^2 */
    double init_orient_bias; /* initOrientBias: weight of the front legs in pitch, >= 1 */
    double orient_damping;   /* c2 of the orientation torque, 1/s */
    double body_mass;        /* kg */
    sc_gait gait;
    sc_leg_attr legs[SC_MAX_LEGS];
} sc_attributes;

/** Fills *out with the defaults for a creature of leg_count legs (6 or 8); the one source of
 * defaults. */
sc_status sc_attributes_default(int leg_count, sc_attributes *out, char *err, size_t err_len);

/** Loads a JSON preset; errors read "FILE:LINE:COL: key.path: message". */
sc_status sc_attributes_load_json(const char *path, sc_attributes *out, char *err, size_t err_len);

/** Parses a JSON preset from memory; source_name stands for the file in error messages. */
sc_status sc_attributes_parse_json(const char *data, size_t size, const char *source_name,
                                   sc_attributes *out, char *err, size_t err_len);

/** Checks ranges and consistency; err names the key path of the first bad value. */
sc_status sc_attributes_validate(const sc_attributes *attributes, char *err, size_t err_len);

/** Returns the joint attributes of segment on leg, or NULL when the leg has none. */
const sc_joint_attr *sc_attributes_joint(const sc_attributes *attributes, int leg,
                                         const char *segment);

/** Returns the gait's preset name ("tripod", "ripple", "tetrapod", "wave"). */
const char *sc_gait_name(sc_gait gait);

/** Parses a gait name into *out; SC_ERR_INVALID for unknown names. */
sc_status sc_gait_parse(const char *name, sc_gait *out);

#ifdef __cplusplus
}
#endif

#endif
