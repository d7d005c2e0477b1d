/* Leg inverse kinematics: weighted damped least squares over hinge joints, with limits. */
#include <math.h>
#include <string.h>

#include "error.h"
#include "model_internal.h"
#include "scuttle/ik.h"
#include "vecmath.h"

sc_ik_def sc_default_ik_def(void)
{
    sc_ik_def def;
    def.max_iterations = 64;
    def.tolerance = 0.001;
    def.damping = 0.02;
    def.rest_pull = 0.02;
    def.restarts = 9;
    def.use_floor = 0;
    def.floor_point = v3(0, 0, 0);
    def.floor_normal = v3(0, 0, 1);
    return def;
}

/* joint positions, world axes and the end effector for angles */
static sc_vec3 chain_pose(const sc_model_leg *leg, sc_vec3 parent_pos, sc_quat parent_rot,
                          double scale, const double *angles, sc_vec3 *joint_pos,
                          sc_vec3 *joint_axis)
{
    sc_vec3 pos = parent_pos;
    sc_quat rot = parent_rot;
    int n = leg->info.joint_count;
    for (int j = 0; j < n; j++) {
        pos = v3_add(pos, quat_rotate(rot, v3_scale(leg->offsets[j], scale)));
        sc_quat delta = quat_axis_angle(leg->joints[j].axis_bone, angles[j]);
        rot = quat_mul(rot, quat_mul(leg->rest_local[j], delta));
        if (joint_pos)
            joint_pos[j] = pos;
        if (joint_axis)
            joint_axis[j] = quat_rotate(rot, leg->joints[j].axis_bone);
    }
    return v3_add(pos, quat_rotate(rot, v3_scale(leg->offsets[n], scale)));
}

sc_vec3 sc_ik_leg_end(const sc_model *model, int leg, const sc_vec3 *parent_position,
                      const sc_quat *parent_rotation, double scale, const double *angles)
{
    return chain_pose(&model->legs[leg], *parent_position, *parent_rotation, scale, angles, NULL,
                      NULL);
}

/* solves the symmetric 3x3 system a x = b by Cramer's rule; returns 0 when singular */
static int solve3(const double a[3][3], const double b[3], double x[3])
{
    double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                 a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                 a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    if (fabs(det) < 1e-300)
        return 0;
    for (int c = 0; c < 3; c++) {
        double m[3][3];
        for (int r = 0; r < 3; r++)
            for (int k = 0; k < 3; k++)
                m[r][k] = k == c ? b[r] : a[r][k];
        x[c] = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])) /
               det;
    }
    return 1;
}

static double clamp(double v, double lo, double hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

/* deepest joint past the coxa, or the foot, below the floor plane of def, or 0 */
static double floor_depth(const sc_ik_def *def, const sc_vec3 *joint_pos, sc_vec3 end, int n)
{
    double deepest = 0;
    for (int i = 1; def->use_floor && i <= n; i++) {
        sc_vec3 point = i < n ? joint_pos[i] : end;
        double depth = -v3_dot(v3_sub(point, def->floor_point), def->floor_normal);
        if (depth > deepest)
            deepest = depth;
    }
    return deepest;
}

static sc_ik_result solve_from(const sc_model_leg *leg, sc_vec3 parent_pos, sc_quat parent_rot,
                               double scale, sc_vec3 target, const sc_ik_def *def, double *angles);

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
    sc_ik_result result =
        solve_from(leg, *parent_position, *parent_rotation, scale, *target, def, angles);
    /* a warm start can sit in a corner of the limits: try the rest pose and poses bent toward
       the limits; of the starts that reach the target keep the one nearest the rest pose,
       which keeps the knees up as the rig has them */
    double tolerance = def->tolerance * leg->info.length * scale;
    sc_vec3 coxa =
        v3_add(*parent_position, quat_rotate(*parent_rotation, v3_scale(leg->offsets[0], scale)));
    int within_reach = v3_dist(coxa, *target) < leg->info.length * scale;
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
            sc_ik_result retry =
                solve_from(leg, *parent_position, *parent_rotation, scale, *target, def, fresh);
            for (int j = 0; j < n; j++)
                bend += fresh[j] * fresh[j];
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
    if (def->use_floor && result.error > tolerance) {
        sc_vec3 end =
            chain_pose(leg, *parent_position, *parent_rotation, scale, angles, NULL, NULL);
        double below = -v3_dot(v3_sub(end, def->floor_point), def->floor_normal);
        if (below > tolerance) {
            double settled[SC_MAX_LEG_JOINTS];
            memcpy(settled, angles, sizeof settled);
            sc_vec3 onto = v3_madd(end, def->floor_normal, below);
            solve_from(leg, *parent_position, *parent_rotation, scale, onto, def, settled);
            sc_vec3 now =
                chain_pose(leg, *parent_position, *parent_rotation, scale, settled, NULL, NULL);
            if (-v3_dot(v3_sub(now, def->floor_point), def->floor_normal) < below) {
                memcpy(angles, settled, sizeof settled);
                result.error = v3_dist(now, *target);
            }
        }
    }
    if (out)
        *out = result;
    return SC_OK;
}

/* one damped least squares solve from the given angles */
static sc_ik_result solve_from(const sc_model_leg *leg, sc_vec3 parent_pos, sc_quat parent_rot,
                               double scale, sc_vec3 target, const sc_ik_def *def, double *angles)
{
    int n = leg->info.joint_count;
    double length = leg->info.length * scale;
    double lambda = def->damping * length;
    double tolerance = def->tolerance * length;
    sc_vec3 joint_pos[SC_MAX_LEG_JOINTS], joint_axis[SC_MAX_LEG_JOINTS];
    for (int j = 0; j < n; j++)
        angles[j] = clamp(isfinite(angles[j]) ? angles[j] : 0.0, leg->joints[j].lower,
                          leg->joints[j].upper);

    sc_ik_result result = {0};
    sc_vec3 end = chain_pose(leg, parent_pos, parent_rot, scale, angles, joint_pos, joint_axis);
    sc_vec3 error = v3_sub(target, end);
    int iteration = 0;
    double last_residual = 1e300;
    int stalled = 0;
    for (; iteration < def->max_iterations &&
           (v3_len(error) > tolerance || floor_depth(def, joint_pos, end, n) > tolerance);
         iteration++) {
        /* jacobian columns; a joint held at a limit and pushed further drops out */
        sc_vec3 column[SC_MAX_LEG_JOINTS];
        double inv_weight[SC_MAX_LEG_JOINTS];
        for (int j = 0; j < n; j++) {
            column[j] = v3_cross(joint_axis[j], v3_sub(end, joint_pos[j]));
            inv_weight[j] = 1.0 / leg->joints[j].stiffness;
            double push = v3_dot(column[j], error);
            if ((angles[j] <= leg->joints[j].lower + 1e-9 && push < 0) ||
                (angles[j] >= leg->joints[j].upper - 1e-9 && push > 0))
                inv_weight[j] = 0;
        }
        /* (J W^-1 J^T + lambda^2 I) y = e, then delta = W^-1 J^T y */
        double a[3][3] = {
            {lambda * lambda, 0, 0}, {0, lambda * lambda, 0}, {0, 0, lambda * lambda}};
        for (int j = 0; j < n; j++) {
            double c[3] = {column[j].x, column[j].y, column[j].z};
            for (int r = 0; r < 3; r++)
                for (int k = 0; k < 3; k++)
                    a[r][k] += inv_weight[j] * c[r] * c[k];
        }
        /* a foot below the floor is asked back above it first */
        sc_vec3 task = error;
        if (def->use_floor) {
            double below = -v3_dot(v3_sub(end, def->floor_point), def->floor_normal);
            if (below > 0)
                task = v3_madd(task, def->floor_normal, 2 * below);
        }
        double e[3] = {task.x, task.y, task.z}, y[3];
        if (!solve3(a, e, y))
            break;
        /* pull toward rest projected on the null space: z - W^-1 J^T A^-1 J z */
        double z[SC_MAX_LEG_JOINTS], jz[3] = {0, 0, 0}, y2[3] = {0, 0, 0};
        for (int j = 0; j < n; j++)
            z[j] = -def->rest_pull * angles[j] * inv_weight[j];
        /* joints below the floor plane rise, also through the null space */
        if (def->use_floor) {
            for (int i = 1; i <= n; i++) {
                /* the joints past the coxa, and the foot itself */
                sc_vec3 point = i < n ? joint_pos[i] : end;
                double depth = -v3_dot(v3_sub(point, def->floor_point), def->floor_normal);
                if (depth <= 0)
                    continue;
                double g[SC_MAX_LEG_JOINTS], norm = 0;
                for (int k = 0; k < i; k++) {
                    g[k] = v3_dot(def->floor_normal,
                                  v3_cross(joint_axis[k], v3_sub(point, joint_pos[k])));
                    norm += g[k] * g[k];
                }
                for (int k = 0; k < i && norm > 1e-18; k++)
                    z[k] += 0.5 * depth * g[k] / norm;
            }
        }
        for (int j = 0; j < n; j++) {
            jz[0] += column[j].x * z[j];
            jz[1] += column[j].y * z[j];
            jz[2] += column[j].z * z[j];
        }
        if (!solve3(a, jz, y2))
            y2[0] = y2[1] = y2[2] = 0;
        sc_vec3 yv = v3(y[0], y[1], y[2]), y2v = v3(y2[0], y2[1], y2[2]);
        for (int j = 0; j < n; j++) {
            double step = inv_weight[j] * v3_dot(column[j], yv);
            step += z[j] - inv_weight[j] * v3_dot(column[j], y2v);
            angles[j] = clamp(angles[j] + clamp(step, -0.5, 0.5), leg->joints[j].lower,
                              leg->joints[j].upper);
        }
        end = chain_pose(leg, parent_pos, parent_rot, scale, angles, joint_pos, joint_axis);
        error = v3_sub(target, end);
        /* stop once an iteration no longer helps: the target is out of reach or blocked */
        double residual = v3_len(error) + floor_depth(def, joint_pos, end, n);
        stalled = residual > 0.99 * last_residual ? stalled + 1 : 0;
        if (stalled >= 3)
            break;
        last_residual = residual;
    }
    result.error = v3_len(error);
    result.end = end;
    result.iterations = iteration;
    for (int j = 0; j < n; j++)
        result.at_limit +=
            angles[j] <= leg->joints[j].lower + 1e-9 || angles[j] >= leg->joints[j].upper - 1e-9;
    return result;
}
