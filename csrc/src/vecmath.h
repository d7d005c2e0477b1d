/* Private vector and quaternion helpers shared by the core's modules (header-only, inline). */
#ifndef SCUTTLE_VECMATH_H
#define SCUTTLE_VECMATH_H

#include <math.h>

#include "scuttle/base.h"

#define SC_PI 3.14159265358979323846

static inline sc_vec3 v3(double x, double y, double z)
{
    sc_vec3 r = {x, y, z};
    return r;
}
static inline sc_vec3 v3_add(sc_vec3 a, sc_vec3 b)
{
    return v3(a.x + b.x, a.y + b.y, a.z + b.z);
}
static inline sc_vec3 v3_sub(sc_vec3 a, sc_vec3 b)
{
    return v3(a.x - b.x, a.y - b.y, a.z - b.z);
}
static inline sc_vec3 v3_scale(sc_vec3 a, double s)
{
    return v3(a.x * s, a.y * s, a.z * s);
}
static inline sc_vec3 v3_madd(sc_vec3 a, sc_vec3 b, double s)
{
    return v3(a.x + b.x * s, a.y + b.y * s, a.z + b.z * s);
}
static inline double v3_dot(sc_vec3 a, sc_vec3 b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
static inline sc_vec3 v3_cross(sc_vec3 a, sc_vec3 b)
{
    return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static inline double v3_len(sc_vec3 a)
{
    return sqrt(v3_dot(a, a));
}
static inline double v3_dist(sc_vec3 a, sc_vec3 b)
{
    return v3_len(v3_sub(a, b));
}
static inline sc_vec3 v3_lerp(sc_vec3 a, sc_vec3 b, double t)
{
    return v3_madd(a, v3_sub(b, a), t);
}

/* unit vector of a, or fallback when a is (nearly) zero */
static inline sc_vec3 v3_norm_or(sc_vec3 a, sc_vec3 fallback)
{
    double l = v3_len(a);
    return l > 1e-12 ? v3_scale(a, 1.0 / l) : fallback;
}
static inline sc_vec3 v3_norm(sc_vec3 a)
{
    return v3_norm_or(a, v3(0, 0, 0));
}

/* a with its component along unit n removed */
static inline sc_vec3 v3_reject(sc_vec3 a, sc_vec3 n)
{
    return v3_madd(a, n, -v3_dot(a, n));
}

static inline int v3_finite(sc_vec3 a)
{
    return isfinite(a.x) && isfinite(a.y) && isfinite(a.z);
}

static inline sc_quat quat(double w, double x, double y, double z)
{
    sc_quat q = {w, x, y, z};
    return q;
}
static inline sc_quat quat_identity(void)
{
    return quat(1, 0, 0, 0);
}

static inline sc_quat quat_mul(sc_quat a, sc_quat b)
{
    return quat(a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
                a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
                a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
                a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w);
}
static inline sc_quat quat_conj(sc_quat q)
{
    return quat(q.w, -q.x, -q.y, -q.z);
}

static inline sc_quat quat_normalize(sc_quat q)
{
    double l = sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    if (!(l > 1e-12))
        return quat_identity();
    return quat(q.w / l, q.x / l, q.y / l, q.z / l);
}

/* rotation of angle radians about unit axis */
static inline sc_quat quat_axis_angle(sc_vec3 axis, double angle)
{
    double s = sin(0.5 * angle);
    return quat(cos(0.5 * angle), axis.x * s, axis.y * s, axis.z * s);
}

static inline sc_vec3 quat_rotate(sc_quat q, sc_vec3 v)
{
    sc_vec3 u = v3(q.x, q.y, q.z);
    sc_vec3 t = v3_scale(v3_cross(u, v), 2.0);
    return v3_add(v3_add(v, v3_scale(t, q.w)), v3_cross(u, t));
}

/* shortest rotation taking unit a onto unit b */
static inline sc_quat quat_between(sc_vec3 a, sc_vec3 b)
{
    double d = v3_dot(a, b);
    if (d < -0.999999) {
        sc_vec3 axis = v3_cross(v3(1, 0, 0), a);
        if (v3_len(axis) < 1e-6)
            axis = v3_cross(v3(0, 1, 0), a);
        return quat_axis_angle(v3_norm(axis), SC_PI);
    }
    sc_vec3 c = v3_cross(a, b);
    return quat_normalize(quat(1.0 + d, c.x, c.y, c.z));
}

/* rotation whose columns are the given orthonormal axes (x, y, z) */
static inline sc_quat quat_from_axes(sc_vec3 x, sc_vec3 y, sc_vec3 z)
{
    double m00 = x.x, m01 = y.x, m02 = z.x;
    double m10 = x.y, m11 = y.y, m12 = z.y;
    double m20 = x.z, m21 = y.z, m22 = z.z;
    double tr = m00 + m11 + m22;
    sc_quat q;
    if (tr > 0) {
        double s = sqrt(tr + 1.0) * 2;
        q = quat(0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s);
    } else if (m00 > m11 && m00 > m22) {
        double s = sqrt(1.0 + m00 - m11 - m22) * 2;
        q = quat((m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s);
    } else if (m11 > m22) {
        double s = sqrt(1.0 + m11 - m00 - m22) * 2;
        q = quat((m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s);
    } else {
        double s = sqrt(1.0 + m22 - m00 - m11) * 2;
        q = quat((m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s);
    }
    return quat_normalize(q);
}

/* twist angle of q about unit axis (swing-twist decomposition), radians in (-pi, pi] */
static inline double quat_twist_angle(sc_quat q, sc_vec3 axis)
{
    double p = q.x * axis.x + q.y * axis.y + q.z * axis.z;
    double a = 2.0 * atan2(p, q.w);
    if (a > SC_PI)
        a -= 2 * SC_PI;
    if (a <= -SC_PI)
        a += 2 * SC_PI;
    return a;
}

#endif
