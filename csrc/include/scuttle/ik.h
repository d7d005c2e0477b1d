/* Scuttle inverse kinematics: damped least squares on a leg's hinge chain, within joint limits. */
#ifndef SCUTTLE_IK_H
#define SCUTTLE_IK_H

#include "scuttle/base.h"
#include "scuttle/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Solver settings; defaults from sc_default_ik_def(). */
typedef struct sc_ik_def {
    int max_iterations; /* per solve, default 64 */
    double
        tolerance; /* stop when the foot is this close to the target, as a fraction of leg length */
    double damping;          /* lambda of damped least squares, as a fraction of leg length */
    double rest_pull;        /* null-space pull toward the rest pose per iteration, 0..1 */
    int restarts;            /* fresh starts tried when the warm start misses, default 9 */
    double max_restart_jump; /* radians: a fresh start's answer is taken only if no joint
                                ends farther than this from the warm start; default: any */
    int use_floor;           /* keep the joints above the plane through floor_point */
    sc_vec3 floor_point;     /* a point of the surface under the leg, world */
    sc_vec3 floor_normal;    /* its unit normal, pointing away from the surface */
    const double *turn_from; /* when set (joint_count angles), no joint ends farther than
                                max_turn from these, and a step that does worse is taken back
                                and halved; default: NULL, the joint limits only */
    double max_turn;         /* radians, with turn_from */
} sc_ik_def;

/** Returns the default IK settings. */
sc_ik_def sc_default_ik_def(void);

/** Outcome of one solve. */
typedef struct sc_ik_result {
    double error; /* distance from end effector to target, metres */
    sc_vec3 end;  /* where the end effector got, world */
    int iterations;
    int at_limit;                      /* number of joints held at a limit */
    sc_vec3 joints[SC_MAX_LEG_JOINTS]; /* where the joints got, in the parent's frame, rig units */
} sc_ik_result;

/** Solves leg so its end effector reaches target; parent_* is the world transform of the coxa's
    parent bone; angles[joint_count] (radians relative to rest) are the warm start and the answer.
 */
sc_status sc_ik_solve_leg(const sc_model *model, int leg, const sc_vec3 *parent_position,
                          const sc_quat *parent_rotation, double scale, const sc_vec3 *target,
                          const sc_ik_def *def, double *angles, sc_ik_result *out);

/** End effector world position of leg for angles (radians relative to rest). */
sc_vec3 sc_ik_leg_end(const sc_model *model, int leg, const sc_vec3 *parent_position,
                      const sc_quat *parent_rotation, double scale, const double *angles);

/** Writes the world positions of leg's joints, then its end effector, for angles; returns their
    number (joint_count + 1). */
int sc_ik_leg_points(const sc_model *model, int leg, const sc_vec3 *parent_position,
                     const sc_quat *parent_rotation, double scale, const double *angles,
                     sc_vec3 *out_points);

/** Writes the world positions of the joints of a solve's answer, then its end effector, as
    sc_ik_leg_points does for the angles it answered (without solving the chain again); returns
    their number (joint_count + 1). */
int sc_ik_result_points(const sc_model *model, int leg, const sc_vec3 *parent_position,
                        const sc_quat *parent_rotation, double scale, const sc_ik_result *result,
                        sc_vec3 *out_points);

#ifdef __cplusplus
}
#endif

#endif
