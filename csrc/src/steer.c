/* Steering (paper §6): seek and arrive on the plane of the surface the creature stands on. */
#include <math.h>

#include "creature.h"
#include "vecmath.h"

sc_vec3 sc_steer_desired_velocity(const sc_creature *c, sc_vec3 position, sc_quat rotation)
{
    const sc_attributes *a = &c->model->attributes;
    /* the plane of the surface under the feet: the up the anchored feet ask for */
    sc_vec3 up = c->target_up;
    double max_speed = a->max_speed * c->scale / c->time_scale;
    sc_vec3 wanted = v3(0, 0, 0);
    if (c->steering.mode == SC_STEER_VELOCITY) {
        wanted = v3_reject(c->steering.velocity, up);
    } else if (c->steering.mode == SC_STEER_GOAL) {
        sc_vec3 to_goal = v3_sub(c->steering.goal, position);
        double distance = v3_len(to_goal);
        double speed = c->steering.speed > 0 ? c->steering.speed : max_speed;
        double radius = c->steering.arrive_radius;
        /* arrive: full speed outside 3 radii, easing to a stop at one radius */
        if (distance <= radius)
            speed = 0;
        else if (distance < 3 * radius)
            speed *= (distance - radius) / (2 * radius);
        /* seek along the surface plane; a goal farther off the plane than along it lies past
         * an edge or up a wall: keep walking ahead, leaning toward its side, until the surface
         * turns toward it */
        sc_vec3 along = v3_reject(to_goal, up);
        double off_plane = fabs(v3_dot(to_goal, up)) - 2.0 * a->init_elev * c->scale;
        double ratio = v3_len(along) / fmax(off_plane, 1e-12);
        sc_vec3 along_dir = v3_norm(along);
        if (ratio < 1.0) {
            sc_vec3 ahead = v3_norm_or(v3_reject(c->heading, up),
                                       v3_norm(v3_reject(quat_rotate(rotation, v3(1, 0, 0)), up)));
            /* lean toward a goal in front only: one behind would turn the walk into a circle */
            sc_vec3 side = v3_dot(along_dir, ahead) > 0 ? v3_reject(along_dir, ahead) : v3(0, 0, 0);
            along_dir = v3_norm(v3_add(ahead, v3_scale(side, ratio)));
        }
        wanted = v3_scale(along_dir, speed);
    }
    double speed = v3_len(wanted);
    if (speed > max_speed)
        wanted = v3_scale(wanted, max_speed / speed);
    /* turn before walking when the goal is well behind the heading */
    sc_vec3 forward = quat_rotate(rotation, v3(1, 0, 0));
    if (speed > 1e-9) {
        double cosine = v3_dot(forward, v3_scale(wanted, 1.0 / v3_len(wanted)));
        double factor = cosine > 0.5 ? 1.0 : fmax(0.15, cosine + 0.5);
        wanted = v3_scale(wanted, factor);
    }
    return wanted;
}
