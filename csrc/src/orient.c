/* Orientation module (paper §5.6): pitch and roll from the anchored feet, yaw from steering. */
#include <math.h>

#include "creature.h"
#include "vecmath.h"

/* the largest change of target up one anchoring may ask for, radians */
#define MAX_TURN (SC_PI / 3)
/* the weight of a surface ahead in the feet's normals, in front feet */
#define AHEAD_WEIGHT 4.0
/* the largest heading error the yaw torque acts on, radians: bounds the turning rate */
#define MAX_YAW_PULL 0.3

/* weighted least-squares plane z = a x + b y + c in the body frame; returns 0 if degenerate */
static int fit_plane(const sc_vec3 *p, const double *w, int n, sc_vec3 *normal)
{
    double sw = 0, sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, syy = 0, sxz = 0, syz = 0;
    for (int i = 0; i < n; i++) {
        sw += w[i];
        sx += w[i] * p[i].x;
        sy += w[i] * p[i].y;
        sz += w[i] * p[i].z;
    }
    if (sw <= 0)
        return 0;
    double mx = sx / sw, my = sy / sw, mz = sz / sw;
    for (int i = 0; i < n; i++) {
        double dx = p[i].x - mx, dy = p[i].y - my, dz = p[i].z - mz;
        sxx += w[i] * dx * dx;
        sxy += w[i] * dx * dy;
        syy += w[i] * dy * dy;
        sxz += w[i] * dx * dz;
        syz += w[i] * dy * dz;
    }
    /* feet nearly on one line (all along an edge) leave the plane's tilt undetermined */
    double det = sxx * syy - sxy * sxy;
    double spread = 0.5 * (sxx + syy);
    if (!(spread > 0) || det < 0.04 * spread * spread)
        return 0;
    double a = (sxz * syy - syz * sxy) / det;
    double b = (syz * sxx - sxz * sxy) / det;
    *normal = v3_norm(v3(-a, -b, 1));
    return 1;
}

void sc_orient_update(sc_creature *c, sc_vec3 position, sc_quat rotation)
{
    const sc_model *m = c->model;
    int n = m->leg_count, per_side = n / 2;
    sc_quat inverse = quat_conj(rotation);
    sc_vec3 local[SC_MAX_LEGS];
    double weight[SC_MAX_LEGS];
    int anchored = 0;
    for (int i = 0; i < n; i++) {
        local[i] = quat_rotate(inverse, v3_sub(c->legs[i].contact, position));
        /* the front pair leads: initOrientBias amplifies its say in pitch */
        weight[i] = m->legs[i].rank == 0 ? m->attributes.init_orient_bias : 1.0;
        anchored += c->legs[i].state == SC_LEG_STANCE;
    }
    if (anchored < 3)
        return;

    /* simplified: front vs back coupling for pitch, left vs right for roll */
    sc_vec3 front = v3_scale(v3_add(local[0], local[per_side]), 0.5);
    sc_vec3 back = v3_scale(v3_add(local[per_side - 1], local[n - 1]), 0.5);
    sc_vec3 left = v3(0, 0, 0), right = v3(0, 0, 0);
    for (int i = 0; i < per_side; i++) {
        left = v3_add(left, local[i]);
        right = v3_add(right, local[per_side + i]);
    }
    sc_vec3 pitch = v3_norm(v3_sub(front, back));
    sc_vec3 roll = v3_norm(v3_sub(left, right));
    sc_vec3 simple_up = v3_norm(v3_cross(pitch, roll));

    /* accurate: a plane through all feet, asked for on large elevation changes at the front */
    double elev = c->model->attributes.init_elev * c->scale;
    double front_change = fabs(front.z - back.z);
    sc_vec3 accurate_up;
    c->orient_accurate = front_change > elev && fit_plane(local, weight, n, &accurate_up);
    sc_vec3 up_local = c->orient_accurate ? accurate_up : simple_up;
    if (!c->orient_accurate && front_change > elev)
        up_local = v3(0, 0, 0);
    /* feet whose plane faces away from the body (folded over an edge) say nothing */
    if (up_local.z <= 0)
        up_local = v3(0, 0, 0);
    /* the surfaces under the feet lean the same way: their normals steady the estimate, and
       carry it alone where the feet line up along an edge */
    sc_vec3 normals = v3(0, 0, 0);
    for (int i = 0; i < n; i++)
        if (c->legs[i].state == SC_LEG_STANCE)
            normals = v3_madd(normals, quat_rotate(inverse, c->legs[i].normal), weight[i]);
    /* a surface across the way ahead leans the body toward it, twice as much as the front
       pair's feet would when it is at the body */
    if (c->ahead_share > 0)
        normals = v3_madd(normals, quat_rotate(inverse, c->ahead_normal),
                          AHEAD_WEIGHT * m->attributes.init_orient_bias * c->ahead_share);
    normals = v3_norm(normals);
    up_local = v3_norm(v3_add(up_local, normals));
    if (v3_len(up_local) < 0.5 || up_local.z < 0.05)
        return;
    /* one update turns the target at most MAX_TURN away from the body's up */
    double angle = acos(fmin(1.0, up_local.z));
    if (angle > MAX_TURN) {
        sc_vec3 axis = v3_norm(v3_cross(v3(0, 0, 1), up_local));
        up_local = quat_rotate(quat_axis_angle(axis, MAX_TURN), v3(0, 0, 1));
    }
    c->target_up = quat_rotate(rotation, up_local);
}

void sc_orient_raycast(sc_creature *c, const sc_creature_env *env, sc_vec3 position,
                       sc_quat rotation)
{
    const sc_model *m = c->model;
    sc_vec3 up = quat_rotate(rotation, v3(0, 0, 1));
    /* four rays down from the ends of the body and from beside it, as far as a leg reaches */
    double front = m->hull[7].x * c->scale, back = m->hull[0].x * c->scale, side = 0;
    double length = 0;
    for (int i = 0; i < m->leg_count; i++) {
        side = fmax(side, fabs(m->legs[i].coxa_body.y) * c->scale);
        length = fmax(length, m->legs[i].info.length * c->scale);
    }
    const sc_vec3 offsets[4] = {v3(front, 0, 0), v3(back, 0, 0), v3(0, side, 0), v3(0, -side, 0)};
    sc_vec3 hits[4];
    for (int k = 0; k < 4; k++) {
        sc_vec3 from = v3_add(position, quat_rotate(rotation, offsets[k]));
        double t;
        if (!sc_query_raycast(env->query, from, v3_scale(up, -1), length, &t, NULL))
            return;
        hits[k] = v3_madd(from, up, -t);
    }
    /* the slope through the four hits, on the body's side */
    sc_vec3 normal = v3_norm(v3_cross(v3_sub(hits[0], hits[1]), v3_sub(hits[2], hits[3])));
    if (v3_dot(normal, up) < 0)
        normal = v3_scale(normal, -1);
    if (v3_len(normal) > 0.5)
        c->target_up = normal;
}

sc_vec3 sc_orient_torque(const sc_creature *c, sc_quat rotation, sc_vec3 omega, double inertia)
{
    const sc_attributes *a = &c->model->attributes;
    double c1 = a->init_orient_sens / (c->time_scale * c->time_scale);
    double c2 = a->orient_damping / c->time_scale;
    sc_vec3 up = quat_rotate(rotation, v3(0, 0, 1));
    sc_vec3 forward = quat_rotate(rotation, v3(1, 0, 0));

    /* pitch and roll: about up x target, by the angle between them */
    sc_vec3 axis = v3_cross(up, c->target_up);
    double s = v3_len(axis);
    double angle = atan2(s, v3_dot(up, c->target_up));
    sc_vec3 tilt = s > 1e-12 ? v3_scale(axis, angle / s) : v3(0, 0, 0);

    /* yaw: about up, toward the steering heading on the surface */
    sc_vec3 heading = v3_reject(c->heading, up);
    sc_vec3 yaw = v3(0, 0, 0);
    if (v3_len(heading) > 1e-9) {
        heading = v3_norm(heading);
        double yaw_angle = atan2(v3_dot(v3_cross(forward, heading), up), v3_dot(forward, heading));
        /* turn at a pace the legs can follow, and not at all while a planted foot is out of
           reach: the stance reflex steps it first */
        yaw_angle = fmax(-MAX_YAW_PULL, fmin(MAX_YAW_PULL, yaw_angle));
        for (int i = 0; i < c->model->leg_count; i++)
            if (c->legs[i].state == SC_LEG_STANCE &&
                (c->legs[i].unreachable || (c->legs[i].flags & SC_FLAG_STRETCHED)))
                yaw_angle = 0;
        yaw = v3_scale(up, yaw_angle);
    }
    /* torque = axis x delta x c1 - omega x c2, in units of the body's inertia */
    return v3_scale(v3_sub(v3_scale(v3_add(tilt, yaw), c1), v3_scale(omega, c2)), inertia);
}
