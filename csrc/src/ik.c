/* Leg inverse kinematics: weighted damped least squares over hinge joints, with limits. */
#include <math.h>
#include <string.h>

#include "error.h"
#include "model_internal.h"
#include "scuttle/ik.h"
#include "vecmath.h"

/* a backtracking solve gives up after this many iterations in a row that gain under 1 % */
#define BACKTRACK_STALLS 5

sc_ik_def sc_default_ik_def(void)
{
    sc_ik_def def;
    def.max_iterations = 64;
    def.tolerance = 0.001;
    def.damping = 0.02;
    def.rest_pull = 0.02;
    def.restarts = 9;
    def.max_restart_jump = HUGE_VAL;
    def.use_floor = 0;
    def.floor_point = v3(0, 0, 0);
    def.floor_normal = v3(0, 0, 1);
    def.turn_from = NULL;
    def.max_turn = HUGE_VAL;
    return def;
}

/* Taylor coefficients of sin(h) / h and cos(h) in powers of h^2 */
static const double SIN_TERMS[9] = {1.0,
                                    -1 / 6.0,
                                    1 / 120.0,
                                    -1 / 5040.0,
                                    1 / 362880.0,
                                    -1 / 39916800.0,
                                    1 / 6227020800.0,
                                    -1 / 1307674368000.0,
                                    1 / 355687428096000.0};
static const double COS_TERMS[10] = {1.0,
                                     -1 / 2.0,
                                     1 / 24.0,
                                     -1 / 720.0,
                                     1 / 40320.0,
                                     -1 / 3628800.0,
                                     1 / 479001600.0,
                                     -1 / 87178291200.0,
                                     1 / 20922789888000.0,
                                     -1 / 6402373705728000.0};

/* sines and cosines of half of each of n angles: the Taylor polynomials above where every
   half-angle is within 0.8 rad (the terms left out are below 1.3e-19), the C library otherwise */
static void half_sincos(const double *angles, int n, double *s, double *c)
{
    int small = 1;
    for (int j = 0; j < n; j++)
        small &= fabs(angles[j]) <= 1.6;
    if (!small) {
        for (int j = 0; j < n; j++) {
            s[j] = sin(0.5 * angles[j]);
            c[j] = cos(0.5 * angles[j]);
        }
        return;
    }
    for (int j = 0; j < n; j++) {
        double h = 0.5 * angles[j], t = h * h, ps = SIN_TERMS[8], pc = COS_TERMS[9];
        for (int k = 7; k >= 0; k--)
            ps = SIN_TERMS[k] + t * ps;
        for (int k = 8; k >= 0; k--)
            pc = COS_TERMS[k] + t * pc;
        s[j] = h * ps;
        c[j] = pc;
    }
}

/* a leg's problem in the frame of the coxa's parent, in the rig's units (world lengths over
   scale): the chain then starts from a fixed first joint */
typedef struct ik_task {
    const sc_model_leg *leg;
    const sc_ik_def *def;
    sc_vec3 target;
    int use_floor;
    sc_vec3 floor_point, floor_normal;
    double tolerance, lambda;
    /* each joint's range: its limits, narrowed to max_turn about turn_from */
    double lower[SC_MAX_LEG_JOINTS], upper[SC_MAX_LEG_JOINTS];
} ik_task;

/* rotation of joint j relative to its parent for the half-angle's sine s and cosine c:
   rest_local R(axis_bone, a) = cos(a/2) rest_local + sin(a/2) rest_local (0, axis_bone) */
static inline sc_quat hinge(const sc_model_leg *leg, int j, double s, double c)
{
    sc_quat r = leg->rest_local[j], d = leg->joints[j].rest_axis;
    return quat(c * r.w + s * d.w, c * r.x + s * d.x, c * r.y + s * d.y, c * r.z + s * d.z);
}

/* joint positions, the rotations of their parents and the end effector for angles, in the
   parent frame in rig units */
static sc_vec3 chain_pose(const sc_model_leg *leg, const double *angles, sc_vec3 *joint_pos,
                          sc_quat *joint_frame)
{
    int n = leg->info.joint_count;
    double sines[SC_MAX_LEG_JOINTS], cosines[SC_MAX_LEG_JOINTS];
    half_sincos(angles, n, sines, cosines);
    /* the coxa sits at its rest place in the parent frame */
    sc_vec3 pos = leg->offsets[0];
    sc_quat rot = hinge(leg, 0, sines[0], cosines[0]);
    if (joint_pos)
        joint_pos[0] = pos;
    if (joint_frame)
        joint_frame[0] = quat_identity();
    for (int j = 1; j < n; j++) {
        pos = v3_add(pos, quat_rotate(rot, leg->offsets[j]));
        if (joint_pos)
            joint_pos[j] = pos;
        if (joint_frame)
            joint_frame[j] = rot;
        rot = quat_mul(rot, hinge(leg, j, sines[j], cosines[j]));
    }
    return v3_add(pos, quat_rotate(rot, leg->offsets[n]));
}

/* world axes of the hinges; a hinge turns about its own axis, so its parent's rotation gives it */
static void chain_axes(const sc_model_leg *leg, const sc_quat *joint_frame, sc_vec3 *joint_axis)
{
    joint_axis[0] = leg->joints[0].axis_parent;
    for (int j = 1; j < leg->info.joint_count; j++)
        joint_axis[j] = quat_rotate(joint_frame[j], leg->joints[j].axis_parent);
}

/* a point of the parent frame in rig units to world */
static sc_vec3 to_world(sc_vec3 p, sc_vec3 parent_pos, sc_quat parent_rot, double scale)
{
    return v3_madd(parent_pos, quat_rotate(parent_rot, p), scale);
}

sc_vec3 sc_ik_leg_end(const sc_model *model, int leg, const sc_vec3 *parent_position,
                      const sc_quat *parent_rotation, double scale, const double *angles)
{
    sc_vec3 end = chain_pose(&model->legs[leg], angles, NULL, NULL);
    return to_world(end, *parent_position, *parent_rotation, scale);
}

int sc_ik_leg_points(const sc_model *model, int leg, const sc_vec3 *parent_position,
                     const sc_quat *parent_rotation, double scale, const double *angles,
                     sc_vec3 *out_points)
{
    const sc_model_leg *chain = &model->legs[leg];
    int n = chain->info.joint_count;
    sc_vec3 joints[SC_MAX_LEG_JOINTS];
    sc_vec3 end = chain_pose(chain, angles, joints, NULL);
    for (int j = 0; j < n; j++)
        out_points[j] = to_world(joints[j], *parent_position, *parent_rotation, scale);
    out_points[n] = to_world(end, *parent_position, *parent_rotation, scale);
    return n + 1;
}

int sc_ik_result_points(const sc_model *model, int leg, const sc_vec3 *parent_position,
                        const sc_quat *parent_rotation, double scale, const sc_ik_result *result,
                        sc_vec3 *out_points)
{
    int n = model->legs[leg].info.joint_count;
    for (int j = 0; j < n; j++)
        out_points[j] = to_world(result->joints[j], *parent_position, *parent_rotation, scale);
    out_points[n] = result->end;
    return n + 1;
}

/* the inverse of the 3x3 matrix a by its adjugate; returns 0 when singular */
static int invert3(const double a[3][3], double inv[3][3])
{
    double c00 = a[1][1] * a[2][2] - a[1][2] * a[2][1];
    double c01 = a[0][2] * a[2][1] - a[0][1] * a[2][2];
    double c02 = a[0][1] * a[1][2] - a[0][2] * a[1][1];
    double det = a[0][0] * c00 + a[1][0] * c01 + a[2][0] * c02;
    if (fabs(det) < 1e-300)
        return 0;
    double f = 1.0 / det;
    inv[0][0] = c00 * f;
    inv[0][1] = c01 * f;
    inv[0][2] = c02 * f;
    inv[1][0] = (a[1][2] * a[2][0] - a[1][0] * a[2][2]) * f;
    inv[1][1] = (a[0][0] * a[2][2] - a[0][2] * a[2][0]) * f;
    inv[1][2] = (a[0][2] * a[1][0] - a[0][0] * a[1][2]) * f;
    inv[2][0] = (a[1][0] * a[2][1] - a[1][1] * a[2][0]) * f;
    inv[2][1] = (a[0][1] * a[2][0] - a[0][0] * a[2][1]) * f;
    inv[2][2] = (a[0][0] * a[1][1] - a[0][1] * a[1][0]) * f;
    return 1;
}

static sc_vec3 mul3(const double m[3][3], sc_vec3 v)
{
    return v3(m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
              m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
              m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z);
}

static double clamp(double v, double lo, double hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

/* depth of a point below the floor plane of task (negative above it) */
static double below_floor(const ik_task *task, sc_vec3 point)
{
    return -v3_dot(v3_sub(point, task->floor_point), task->floor_normal);
}

/* deepest joint past the coxa, or the foot, below the floor plane of task, or 0 */
static double floor_depth(const ik_task *task, const sc_vec3 *joint_pos, sc_vec3 end, int n)
{
    double deepest = 0;
    for (int i = 1; task->use_floor && i <= n; i++) {
        double depth = below_floor(task, i < n ? joint_pos[i] : end);
        if (depth > deepest)
            deepest = depth;
    }
    return deepest;
}

static sc_ik_result solve_from(const ik_task *task, sc_vec3 target, double *angles);

sc_status sc_ik_solve_leg(const sc_model *model, int leg_index, const sc_vec3 *parent_position,
                          const sc_quat *parent_rotation, double scale, const sc_vec3 *target,
                          const sc_ik_def *def, double *angles, sc_ik_result *out)
{
    if (leg_index < 0 || leg_index >= model->leg_count || !(scale > 0))
        return SC_ERR_INVALID;
    sc_ik_def defaults = sc_default_ik_def();
    if (!def)
        def = &defaults;
    const sc_model_leg *leg = &model->legs[leg_index];
    int n = leg->info.joint_count;
    /* the problem in the parent frame, in rig units */
    sc_quat to_parent = quat_conj(*parent_rotation);
    ik_task task;
    task.leg = leg;
    task.def = def;
    task.target = v3_scale(quat_rotate(to_parent, v3_sub(*target, *parent_position)), 1.0 / scale);
    task.use_floor = def->use_floor;
    task.floor_point =
        v3_scale(quat_rotate(to_parent, v3_sub(def->floor_point, *parent_position)), 1.0 / scale);
    task.floor_normal = quat_rotate(to_parent, def->floor_normal);
    for (int j = 0; j < n; j++) {
        task.lower[j] = leg->joints[j].lower;
        task.upper[j] = leg->joints[j].upper;
        if (def->turn_from && isfinite(def->turn_from[j]) && def->max_turn >= 0) {
            task.lower[j] = fmax(task.lower[j], def->turn_from[j] - def->max_turn);
            task.upper[j] = fmin(task.upper[j], def->turn_from[j] + def->max_turn);
            /* turn_from beyond a limit narrows the range to that limit */
            if (task.lower[j] > task.upper[j])
                task.lower[j] = task.upper[j] = def->turn_from[j] < leg->joints[j].lower
                                                    ? leg->joints[j].lower
                                                    : leg->joints[j].upper;
        }
    }
    task.tolerance = def->tolerance * leg->info.length;
    task.lambda = def->damping * leg->info.length;
    double tolerance = task.tolerance;

    double warm[SC_MAX_LEG_JOINTS];
    memcpy(warm, angles, sizeof(double) * (size_t)n);
    sc_ik_result result = solve_from(&task, task.target, angles);
    /* a warm start can sit in a corner of the limits: try the rest pose and poses bent toward
       the limits; of the starts that reach the target keep the one nearest the warm start, so
       that the leg moves on smoothly from where it was */
    int within_reach = v3_dist(leg->offsets[0], task.target) < leg->info.length;
    if (result.error > tolerance && within_reach) {
        double best_bend = 1e300;
        for (int start = 0; start < def->restarts; start++) {
            double fresh[SC_MAX_LEG_JOINTS], bend = 0;
            /* rest, then four patterns of bending toward the limits, halfway and most of the way */
            int pattern = (start - 1) % 4;
            double depth = start <= 4 ? 0.5 : 0.85;
            for (int j = 0; j < n; j++) {
                const sc_model_joint *joint = &leg->joints[j];
                int up = pattern == 0 || (pattern == 2 && j % 2 == 0) || (pattern == 3 && j % 2);
                fresh[j] = start == 0 ? 0.0 : depth * (up ? joint->upper : joint->lower);
            }
            sc_ik_result retry = solve_from(&task, task.target, fresh);
            int jump = 0;
            for (int j = 0; j < n; j++) {
                bend += (fresh[j] - warm[j]) * (fresh[j] - warm[j]);
                jump |= fabs(fresh[j] - warm[j]) > def->max_restart_jump;
            }
            if (jump)
                continue;
            int reached = retry.error <= tolerance, had = result.error <= tolerance;
            if ((reached && (!had || bend < best_bend)) ||
                (!reached && !had && retry.error < result.error)) {
                result = retry;
                if (reached)
                    best_bend = bend;
                for (int j = 0; j < n; j++)
                    angles[j] = fresh[j];
            }
        }
    }
    /* a target out of reach never drags the foot into its surface: the foot settles on the
       surface nearest to where it got */
    if (task.use_floor && result.error > tolerance) {
        double below = below_floor(&task, result.end);
        if (below > tolerance) {
            double settled[SC_MAX_LEG_JOINTS];
            memcpy(settled, angles, sizeof settled);
            sc_vec3 onto = v3_madd(result.end, task.floor_normal, below);
            sc_ik_result there = solve_from(&task, onto, settled);
            sc_vec3 now = there.end;
            if (below_floor(&task, now) < below) {
                memcpy(angles, settled, sizeof settled);
                result.error = v3_dist(now, task.target);
                result.end = now;
                memcpy(result.joints, there.joints, sizeof result.joints);
            }
        }
    }
    /* back to world units */
    result.error *= scale;
    result.end = to_world(result.end, *parent_position, *parent_rotation, scale);
    if (out)
        *out = result;
    return SC_OK;
}

/* one damped least squares solve from the given angles; the answer is the first iterate within
   the tolerances, or else the best one seen (an iteration can overshoot: the floor push and the
   target may take turns, and the iterate an oscillation happens to end on is chance) */
static sc_ik_result solve_from(const ik_task *task, sc_vec3 target, double *angles)
{
    const sc_model_leg *leg = task->leg;
    const sc_ik_def *def = task->def;
    int n = leg->info.joint_count;
    double lambda = task->lambda;
    double tolerance = task->tolerance;
    sc_vec3 joint_pos[SC_MAX_LEG_JOINTS], joint_axis[SC_MAX_LEG_JOINTS];
    sc_quat joint_frame[SC_MAX_LEG_JOINTS];
    for (int j = 0; j < n; j++)
        angles[j] = clamp(isfinite(angles[j]) ? angles[j] : 0.0, task->lower[j], task->upper[j]);

    sc_vec3 end = chain_pose(leg, angles, joint_pos, joint_frame);
    sc_vec3 error = v3_sub(target, end);
    double distance = v3_len(error), depth = floor_depth(task, joint_pos, end, n);
    /* the best iterate so far by distance plus floor depth */
    double best_angles[SC_MAX_LEG_JOINTS], best_residual = distance + depth;
    double best_distance = distance;
    sc_vec3 best_end = end, best_joints[SC_MAX_LEG_JOINTS];
    memcpy(best_angles, angles, sizeof(double) * (size_t)n);
    memcpy(best_joints, joint_pos, sizeof(sc_vec3) * (size_t)n);
    /* a solve held within a turn limit backtracks: its steps, clamped at the narrowed ranges,
       overshoot, and iterates taking turns between the target and the floor may never improve
       on the start */
    int backtrack = def->turn_from != NULL;
    double trust = 1.0;
    int iteration = 0, stalled = 0, converged = distance <= tolerance && depth <= tolerance;
    for (; iteration < def->max_iterations && !converged; iteration++) {
        /* jacobian columns; a joint held at a limit and pushed further drops out */
        sc_vec3 column[SC_MAX_LEG_JOINTS];
        double inv_weight[SC_MAX_LEG_JOINTS];
        chain_axes(leg, joint_frame, joint_axis);
        for (int j = 0; j < n; j++) {
            const sc_model_joint *joint = &leg->joints[j];
            column[j] = v3_cross(joint_axis[j], v3_sub(end, joint_pos[j]));
            inv_weight[j] = joint->inv_stiffness;
            double push = v3_dot(column[j], error);
            if ((angles[j] <= task->lower[j] + 1e-9 && push < 0) ||
                (angles[j] >= task->upper[j] - 1e-9 && push > 0))
                inv_weight[j] = 0;
        }
        /* (J W^-1 J^T + lambda^2 I) y = e, then delta = W^-1 J^T y */
        double l2 = lambda * lambda;
        double a[3][3] = {{l2, 0, 0}, {0, l2, 0}, {0, 0, l2}}, inv[3][3];
        for (int j = 0; j < n; j++) {
            sc_vec3 c = v3_scale(column[j], inv_weight[j]);
            a[0][0] += c.x * column[j].x;
            a[0][1] += c.x * column[j].y;
            a[0][2] += c.x * column[j].z;
            a[1][1] += c.y * column[j].y;
            a[1][2] += c.y * column[j].z;
            a[2][2] += c.z * column[j].z;
        }
        a[1][0] = a[0][1];
        a[2][0] = a[0][2];
        a[2][1] = a[1][2];
        if (!invert3(a, inv))
            break;
        /* a foot below the floor is asked back above it first */
        sc_vec3 goal = error;
        if (task->use_floor) {
            double below = below_floor(task, end);
            if (below > 0)
                goal = v3_madd(goal, task->floor_normal, 2 * below);
        }
        sc_vec3 y = mul3(inv, goal);
        /* pull toward rest projected on the null space: z - W^-1 J^T A^-1 J z */
        double z[SC_MAX_LEG_JOINTS];
        for (int j = 0; j < n; j++)
            z[j] = -def->rest_pull * angles[j] * inv_weight[j];
        /* joints below the floor plane rise, also through the null space */
        if (task->use_floor && depth > 0) {
            /* n . (axis x (p - joint)) = (p - joint) . (n x axis) */
            sc_vec3 lever[SC_MAX_LEG_JOINTS];
            for (int k = 0; k < n; k++)
                lever[k] = v3_cross(task->floor_normal, joint_axis[k]);
            for (int i = 1; i <= n; i++) {
                /* the joints past the coxa, and the foot itself */
                sc_vec3 point = i < n ? joint_pos[i] : end;
                double below = below_floor(task, point);
                if (below <= 0)
                    continue;
                double g[SC_MAX_LEG_JOINTS], norm = 0;
                for (int k = 0; k < i; k++) {
                    g[k] = v3_dot(v3_sub(point, joint_pos[k]), lever[k]);
                    norm += g[k] * g[k];
                }
                for (int k = 0; k < i && norm > 1e-18; k++)
                    z[k] += 0.5 * below * g[k] / norm;
            }
        }
        sc_vec3 jz = v3(0, 0, 0);
        for (int j = 0; j < n; j++)
            jz = v3_madd(jz, column[j], z[j]);
        sc_vec3 y2 = mul3(inv, jz);
        for (int j = 0; j < n; j++) {
            double step = inv_weight[j] * v3_dot(column[j], v3_sub(y, y2)) + z[j];
            angles[j] =
                clamp(angles[j] + clamp(trust * step, -0.5, 0.5), task->lower[j], task->upper[j]);
        }
        end = chain_pose(leg, angles, joint_pos, joint_frame);
        error = v3_sub(target, end);
        distance = v3_len(error);
        depth = floor_depth(task, joint_pos, end, n);
        converged = distance <= tolerance && depth <= tolerance;
        /* stop once iterations no longer help: the target is out of reach or blocked */
        double residual = distance + depth;
        stalled = residual > 0.99 * best_residual ? stalled + 1 : 0;
        /* a backtracking solve goes back to the best iterate after a worse one, with half the
           step, and takes longer steps again after a better one */
        if (backtrack && residual >= best_residual && !converged) {
            memcpy(angles, best_angles, sizeof(double) * (size_t)n);
            end = chain_pose(leg, angles, joint_pos, joint_frame);
            error = v3_sub(target, end);
            distance = v3_len(error);
            depth = floor_depth(task, joint_pos, end, n);
            trust *= 0.5;
        } else if (backtrack) {
            trust = fmin(1.0, 2.0 * trust);
        }
        if (residual < best_residual) {
            best_residual = residual;
            best_distance = distance;
            best_end = end;
            memcpy(best_angles, angles, sizeof(double) * (size_t)n);
            memcpy(best_joints, joint_pos, sizeof(sc_vec3) * (size_t)n);
        }
        if (stalled >= (backtrack ? BACKTRACK_STALLS : 3))
            break;
    }
    sc_ik_result result = {0};
    if (!converged) {
        memcpy(angles, best_angles, sizeof(double) * (size_t)n);
        memcpy(joint_pos, best_joints, sizeof(sc_vec3) * (size_t)n);
        distance = best_distance;
        end = best_end;
    }
    memcpy(result.joints, joint_pos, sizeof(sc_vec3) * (size_t)n);
    result.error = distance;
    result.end = end;
    result.iterations = iteration;
    for (int j = 0; j < n; j++)
        result.at_limit += angles[j] <= task->lower[j] + 1e-9 || angles[j] >= task->upper[j] - 1e-9;
    return result;
}
