/* Gait generator (paper §5): stepping, strides, anchoring, body regulators and the pose via IK. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "creature.h"
#include "error.h"
#include "scuttle/ik.h"
#include "vecmath.h"

/* elevation regulator: natural frequency (Hz at scale 1) and damping ratio */
#define ELEVATION_HZ 4.0
#define ELEVATION_ZETA 0.9
/* anchored legs tether the body at this frequency (Hz at scale 1) where IK falls short */
#define TETHER_HZ 6.0
/* the body never pulls an anchored foot farther than this share of the leg's reach */
#define HOLD_SHARE 0.93
/* a swing lasts at least this share of its path before it may anchor */
#define MIN_SWING_PHASE 0.3
/* the body's whiskers feel surfaces this far, as a share of initElev */
#define WHISKER_SHARE 3.5
/* ... and look for them once a frame this far */
#define WHISKER_REACH_SHARE 4.0
/* ... and the hull collides with what they feel closer than this share of initElev */
#define HULL_GATE_SHARE 0.85
/* ... and resist extension past this share of their reach */
#define RESIST_SHARE 0.85
/* a surface lies under a whisker when the way from it to the whisker is within this cosine of
   the body's up */
#define UNDER_COS 0.7
/* a concave corner ahead: the front whisker's surface lies ahead of it (the way from that
   surface to the whisker within this cosine of backward), while a middle or back whisker's lies
   behind it (the way to it within CORNER_BEHIND_COS of forward) and not square under it
   (within CORNER_UNDER_COS of up) */
#define CORNER_AHEAD_COS 0.5
#define CORNER_BEHIND_COS 0.3
#define CORNER_UNDER_COS 0.85
/* the body looks this far ahead (seconds at scale 1) for a surface it is about to meet */
#define LOOKAHEAD 0.1
/* push regulator: time constant (s at scale 1) of the velocity tracking */
#define PUSH_TAU 0.06
/* a leg is stretched past this share of its reach (limb integrity) */
#define STRETCH_LIMIT 0.92
/* ... or folded under the body closer than this share */
#define CRAMP_LIMIT 0.4
/* a swinging foot is asked no nearer its coxa than this share of the leg's reach */
#define FOLD_SHARE 0.5
/* a foot trailing on a face turned farther than this (cosine) from the body's counts as stretched
   only on a leg reaching farther than at rest */
#define BENT_COS 0.866
/* ... or when IK leaves its foot this share of the leg's length off the target */
#define UNREACHABLE_SHARE 0.002
/* ... and a planted foot IK leaves farther than this share off its contact lets go */
#define RELEASE_SHARE 0.01
/* ... and one that may not let go keeps a foot missing its foothold by up to this many release
   distances rather than flip its joints to another bend in one frame */
#define HOLD_MISS_SHARE 2.0
/* the share of the body's mass in one leg, whose momentum a swinging foot passes to a prop it
   runs into */
#define LEG_MASS_SHARE 0.05
/* a leg segment ending less than this share of a foot radius past a surface does not cut it */
#define SHALLOW_SHARE 0.25
/* a foot searching or landing this close to a surface, in foot radii, touches it; and this
   close to one facing within TOUCH_COS the way of the surface its node rests on, or it last stood
   on: a foot hovering over its foothold more than half a foot radius (1 % of the leg) up would be
   seen sliding along it */
#define TOUCH_SHARE 0.35
#define NEAR_TOUCH_SHARE 0.8
#define TOUCH_COS 0.87
/* a foot in the air keeps this far off surfaces, in foot radii, unless within CLEAR_NEAR of its
   target; one up to DEEP_SHARE behind a face is brought back out */
#define CLEAR_SHARE 1.0
#define CLEAR_NEAR 2.0
#define DEEP_SHARE 8.0
/* a swing's foot lands once it has been this far off every surface, in foot radii, or once the
   swing has lasted LIFT_GRACE frames past its time */
#define LIFT_SHARE 0.75
#define LIFT_GRACE 2.0
/* how far, in leg lengths, a leg in the air wrapped into a surface tries lifting its foot off it */
#define WRAP_LIFT_SHARE 0.2
/* early in its swing (before this phase) a target node kept off the surface its foot left (one
   whose normal is within LEAVING_COS of it) by this share of the leg's length */
#define LEAVING_PHASE 0.25
#define LEAVING_COS 0.95
#define HOVER_SHARE 0.02
/* the share of its speed the body gives up by the time it reaches an edge where the ground ends
   (in proportion as it nears it): it tips over the edge rather than run on past it */
#define EDGE_SLOW 0.8
/* a foot waiting on a surface for its leg plants with a quicker turn after this many frames,
   and gives up after this many when its leg still cannot get there */
#define WAIT_FRAMES 3.0
#define GIVE_UP_FRAMES 4.0
/* ... but only from within this many foot radii of its foothold: from farther, the foot would be
   seen jumping there, and its leg's joints snapping */
#define SNAP_SHARE 4.0
/* how far, in foot radii, the coxa may lie behind the tangent plane of a foothold on a convex
   surface (a pole, a knot's tube), whose far side a leg wraps round to */
#define FACING_SLACK 4.0
/* farther round a convex surface, a leg reaches a foothold when its knee, this share of the leg's
   reach off the foothold along its normal, is in view of the coxa */
#define WRAP_SHARE 0.3
/* a leg that has just planted and would snap to the pose that holds its foot settles onto its
   foothold instead, turning no faster than a leg in the air, where such a pose keeps its foot
   within SETTLE_SHARE foot radii of it (and on its surface while its leg is one of the half that
   must stay planted), for SETTLE_FRAMES frames at most */
#define SETTLE_SHARE 2.0
#define SETTLE_FRAMES 3
/* the most frames in a row a planted leg holds the body back (solve_pose) */
#define HOLD_BACK_FRAMES 3
/* the fewest animation frames a swing spans */
#define SWING_FRAMES 2
/* the most a joint of a leg in the air turns in one frame, radians (the bone-rotation bound of
   the scenario suite is 30 degrees) */
#define MAX_JOINT_STEP (28.0 * SC_PI / 180.0)
/* a foot on a prop lets go when the prop has turned its surface this far (degrees) */
#define PROP_TIP_DEG 35.0
/* a surface ahead whose normal is farther than this (cosine) from the body's up is across its way
 */
#define AHEAD_COS 0.7
/* a foot that strikes a surface too steep to hold slides down it this long (s at scale 1) */
#define SLIP_TIME 0.15
/* a searching foot farther than HOP_SHARE foot radii from the surface it found hops there, its
   path at least HOP_HEIGHT_SHARE of the leg's stride height high */
#define HOP_SHARE 2.0
#define HOP_HEIGHT_SHARE 0.5
/* a swing past TOUCHDOWN_PHASE of its path whose foot comes down on a surface it can hold
   anchors there (the foot is not dragged along it toward the node's foothold) */
#define TOUCHDOWN_PHASE 0.5
/* ... over this share of the leg's length */
#define SLIP_SHARE 0.4
/* while falling, feet do not take hold of surfaces facing down more than this (cosine) */
#define OVERHANG_COS 0.1

double sc_creature_random(sc_creature *c)
{
    /* xorshift64*: deterministic per seed */
    uint64_t x = c->rng;
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    c->rng = x;
    return (double)((x * 0x2545F4914F6CDD1DULL) >> 11) * (1.0 / 9007199254740992.0);
}

void sc_creature_body(const sc_creature *c, const sc_creature_env *env, sc_vec3 *position,
                      sc_quat *rotation)
{
    *position = sc_physics_position(env->physics, c->body);
    *rotation = sc_physics_rotation(env->physics, c->body);
}

/* where the foot is: the bottom of the target-node sphere, toward the surface */
static sc_vec3 foot_of(const sc_creature *c, const sc_creature_env *env, int leg, sc_vec3 up)
{
    const sc_leg_sim *sim = &c->legs[leg];
    if (sim->state == SC_LEG_STANCE)
        return sim->contact;
    return v3_madd(sc_physics_position(env->physics, sim->body), up, -c->foot_radius);
}

/* the surface point nearest p within radius, and the normal of its face's front: a point a little
   behind the face (a foot the IK left pressed into it) gets the face's own normal, not the one
   turned toward it; 0 when there is none */
static int front_nearest(const sc_creature_env *env, sc_vec3 p, double radius, sc_vec3 *point,
                         sc_vec3 *normal)
{
    sc_query_hit side;
    if (!sc_query_nearest_hit(env->query, p, radius, point, normal, &side))
        return 0;
    if (side.behind)
        *normal = v3_scale(*normal, -1);
    return 1;
}

/* the prop and material of the surface at point; the default material when the world has no
   materials or props (then nothing is looked up) */
static void surface_at(const sc_creature_env *env, sc_vec3 point, double radius, int *prop,
                       int *material)
{
    *prop = -1;
    *material = 0;
    if (!env->surfaces.any)
        return;
    sc_query_hit hit;
    if (!sc_query_nearest_hit(env->query, point, radius, NULL, NULL, &hit))
        return;
    if (hit.prop >= 0) {
        *prop = hit.prop;
        *material = env->surfaces.prop_material[hit.prop];
    } else if (hit.mesh >= 0) {
        *material = env->surfaces.mesh_material[hit.mesh];
    }
}

/* newtons a foot on material holds against pulling off */
static double material_adhesion(const sc_creature_env *env, int material)
{
    return env->surfaces.any ? env->surfaces.materials[material].adhesion
                             : sc_default_material_def().adhesion;
}

/* whether a foot slides off a surface with this normal: steeper than the material allows */
static int too_steep(const sc_creature_env *env, int material, sc_vec3 normal)
{
    if (!env->surfaces.any)
        return 0;
    double slip = env->surfaces.materials[material].slip_angle_deg;
    if (slip >= 180)
        return 0;
    double g = v3_len(env->gravity);
    if (g < 1e-12)
        return 0;
    double cosine = -v3_dot(normal, env->gravity) / g;
    double steepness = acos(cosine > 1 ? 1 : cosine < -1 ? -1 : cosine) * 180.0 / SC_PI;
    return steepness > slip;
}

/* adhesion: a falling creature's feet take no hold on surfaces facing down */
static int may_anchor(const sc_creature *c, const sc_creature_env *env, sc_vec3 normal)
{
    double g = v3_len(env->gravity);
    return !c->detached || g < 1e-12 || v3_dot(normal, env->gravity) / g <= OVERHANG_COS;
}

/* a foot striking a dusty surface: where, how fast and how much dust it kicks up */
static void record_strike(const sc_creature *c, const sc_creature_env *env, int leg, sc_vec3 point,
                          sc_vec3 normal, int material, double speed)
{
    if (!env->surfaces.any || !env->strikes)
        return;
    double dust = env->surfaces.materials[material].dust;
    sc_strike_sink *sink = env->strikes;
    if (!(dust > 0) || sink->count >= sink->capacity)
        return;
    sc_strike *s = &sink->items[sink->count++];
    s->creature = c->id;
    s->leg = leg;
    s->material = material;
    s->position[0] = point.x, s->position[1] = point.y, s->position[2] = point.z;
    s->normal[0] = normal.x, s->normal[1] = normal.y, s->normal[2] = normal.z;
    s->speed = speed;
    s->amount = dust * speed;
}

static void anchor(sc_creature *c, const sc_creature_env *env, int leg, sc_vec3 point,
                   sc_vec3 normal)
{
    sc_leg_sim *sim = &c->legs[leg];
    sim->prop = -1;
    sim->slipping = 0;
    if (env->surfaces.any) {
        /* on a moving prop the foot keeps its place in the prop's frame */
        int prop;
        surface_at(env, point, 2 * c->foot_radius, &prop, &sim->material);
        sim->anchor_normal = normal;
        if (prop >= 0 && sc_physics_prop_dynamic(env->physics, prop)) {
            sc_vec3 pp;
            sc_quat pq;
            sc_physics_prop_pose(env->physics, prop, &pp, &pq);
            sc_quat inverse = quat_conj(pq);
            sim->prop = prop;
            sim->local_contact = quat_rotate(inverse, v3_sub(point, pp));
            sim->local_normal = quat_rotate(inverse, normal);
        }
    }
    sim->state = SC_LEG_STANCE;
    sim->just_planted = 1;
    sim->phase = sim->duration > 0 ? sim->elapsed / sim->duration : 0.0;
    sim->contact = point;
    sim->normal = normal;
    sim->pending = 0;
    sim->search_probe = 0;
    sim->hopping = 0;
    sc_physics_set_position(env->physics, sim->body, v3_madd(point, normal, c->foot_radius));
    sc_physics_set_velocity(env->physics, sim->body, v3(0, 0, 0));
    sc_physics_set_held(env->physics, sim->body, 1);
}

sc_status sc_creature_init(sc_creature *c, const sc_model *model, const sc_creature_def *def,
                           const sc_creature_env *env, char *err, size_t err_len)
{
    const sc_attributes *a = &model->attributes;
    memset(c, 0, sizeof *c);
    if (!(def->scale > 0) || !isfinite(def->scale))
        return sc_fail(SC_ERR_INVALID, err, err_len, "creature scale must be > 0");
    if (!v3_finite(def->position) || !v3_finite(def->up) || !isfinite(def->heading_deg))
        return sc_fail(SC_ERR_INVALID, err, err_len,
                       "creature position and heading must be finite");
    c->model = model;
    if ((unsigned)def->orient_mode > SC_ORIENT_RAYCAST || !(def->orient_swing_rate >= 0) ||
        !isfinite(def->orient_swing_rate))
        return sc_fail(SC_ERR_INVALID, err, err_len,
                       "creature: orient_mode must be feet or raycast and orient_swing_rate >= 0");
    c->orient_mode = def->orient_mode;
    c->orient_swing_period =
        def->orient_swing_rate > 0 ? sqrt(def->scale) / def->orient_swing_rate : 0;
    for (int i = 0; i < SC_MAX_LEGS; i++)
        c->legs[i].prop = -1;
    c->scale = def->scale;
    c->time_scale = sqrt(def->scale);
    c->rng = def->seed * 0x9E3779B97F4A7C15ULL + 0x632BE59BD9B4E019ULL;
    if (c->rng == 0)
        c->rng = 1;
    c->mass = a->body_mass * def->scale * def->scale * def->scale;
    sc_status st = sc_gait_table_make(a->gait, a->leg_count, &c->gait, err, err_len);
    if (st != SC_OK)
        return st;
    c->bone_rotations = malloc(sizeof(double) * 4 * (size_t)model->skeleton.bone_count);
    if (!c->bone_rotations)
        return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory adding a creature");
    for (int b = 0; b < model->skeleton.bone_count; b++) {
        double *q = c->bone_rotations + 4 * b;
        q[0] = 1, q[1] = q[2] = q[3] = 0;
    }

    /* stand on the surface nearest the start point, up along its normal */
    sc_vec3 point, up;
    if (!sc_query_nearest(env->query, def->position, 1e6, &point, &up)) {
        sc_creature_release(c);
        return sc_fail(SC_ERR_INVALID, err, err_len, "no surface to stand on near (%g, %g, %g)",
                       def->position.x, def->position.y, def->position.z);
    }
    if (v3_len(def->up) > 1e-9)
        up = v3_norm(def->up);
    sc_vec3 reference = fabs(up.x) > 0.999 ? v3(0, 1, 0) : v3(1, 0, 0);
    sc_vec3 x0 = v3_norm(v3_reject(reference, up));
    sc_vec3 y0 = v3_cross(up, x0);
    double h = def->heading_deg * SC_PI / 180.0;
    sc_vec3 forward = v3_add(v3_scale(x0, cos(h)), v3_scale(y0, sin(h)));
    sc_quat rotation = quat_from_axes(forward, v3_cross(up, forward), up);
    sc_vec3 position = v3_madd(point, up, a->init_elev * c->scale);
    c->target_up = up;
    c->heading = forward;

    /* body: a box hull around the body bones, scaled */
    sc_vec3 lo = v3_scale(model->hull[0], c->scale), hi = v3_scale(model->hull[7], c->scale);
    c->body = sc_physics_add_hull_body(env->physics, c->mass, lo, hi, position, rotation);
    c->hull_radius = fmax(v3_len(lo), v3_len(hi));
    double mean_length = 0;
    for (int i = 0; i < model->leg_count; i++)
        mean_length += model->legs[i].info.length / model->leg_count;
    c->foot_radius = 0.02 * mean_length * c->scale;

    /* feet: each on the surface below its rest place, or searching */
    for (int i = 0; i < model->leg_count; i++) {
        sc_leg_sim *sim = &c->legs[i];
        sc_vec3 rest = v3_add(
            position, quat_rotate(rotation, v3_scale(model->legs[i].rest_foot_body, c->scale)));
        double length = model->legs[i].info.length * c->scale;
        sim->body = sc_physics_add_node(env->physics, rest);
        if (c->body < 0 || sim->body < 0) {
            sc_creature_release(c);
            return sc_fail(SC_ERR_INVALID, err, err_len, "world is full: raise max_creatures");
        }
        double t;
        sc_vec3 normal, hit;
        sc_vec3 from = v3_madd(rest, up, length);
        if (sc_query_raycast(env->query, from, v3_scale(up, -1), 2.0 * length, &t, &normal)) {
            anchor(c, env, i, v3_madd(from, up, -t), normal);
        } else if (sc_query_nearest(env->query, rest, length, &hit, &normal)) {
            anchor(c, env, i, hit, normal);
        } else {
            sim->state = SC_LEG_SEARCH;
            sim->contact = rest;
            sim->normal = up;
        }
        sim->takeoff_point = sim->contact;
        sim->takeoff_normal = sim->normal;
        sim->previous = sc_physics_position(env->physics, sim->body);
        sim->reached = sim->contact;
    }
    return SC_OK;
}

void sc_creature_release(sc_creature *c)
{
    free(c->bone_rotations);
    c->bone_rotations = NULL;
}

static int anchored_count(const sc_creature *c)
{
    int n = 0;
    for (int i = 0; i < c->model->leg_count; i++)
        n += c->legs[i].state == SC_LEG_STANCE;
    return n;
}

/* a neighbour on the same side (or the opposite leg of the pair) already swinging; a leg
   searching for a foothold does not hold its neighbours back, or a search that finds nothing
   would stop the walk */
static int neighbour_swinging(const sc_creature *c, int leg)
{
    int per_side = c->model->leg_count / 2;
    int side = leg / per_side, rank = leg % per_side;
    for (int d = -1; d <= 1; d += 2) {
        int r = rank + d;
        if (r >= 0 && r < per_side && c->legs[side * per_side + r].state == SC_LEG_SWING)
            return 1;
    }
    return c->legs[(1 - side) * per_side + rank].state == SC_LEG_SWING;
}

/* the world transform of the body bone leg hangs from, for a body at position and rotation */
static void leg_parent(const sc_creature *c, int leg, sc_vec3 position, sc_quat rotation,
                       sc_vec3 *parent_pos, sc_quat *parent_rot)
{
    const sc_model *m = c->model;
    sc_quat root_rotation = quat_mul(rotation, m->root_in_body);
    sc_quat root_inverse = quat_conj(m->rest_world_rot[m->root]);
    /* the coxa's parent: a body bone, rigid relative to the root */
    int parent = m->legs[leg].parent_bone;
    sc_vec3 rel =
        quat_rotate(root_inverse, v3_sub(m->rest_world_pos[parent], m->rest_world_pos[m->root]));
    *parent_pos = v3_add(position, quat_rotate(root_rotation, v3_scale(rel, c->scale)));
    *parent_rot = quat_mul(root_rotation, quat_mul(root_inverse, m->rest_world_rot[parent]));
}

/* the share of the way d from from that lies in view of from: 1, or up to a foot radius short of
   the first surface on the way (never behind a surface, inside a solid) */
static double share_in_view(const sc_creature *c, const sc_creature_env *env, sc_vec3 from,
                            sc_vec3 d)
{
    double distance = v3_len(d), t;
    sc_vec3 n;
    if (distance > 1e-12 &&
        sc_query_raycast(env->query, from, v3_scale(d, 1.0 / distance), distance, &t, &n))
        return fmax(0.0, t - c->foot_radius) / distance;
    return 1.0;
}

sc_vec3 sc_creature_coxa_in_view(const sc_creature *c, const sc_creature_env *env, int leg,
                                 sc_vec3 position, sc_quat rotation)
{
    sc_vec3 out = quat_rotate(rotation, v3_scale(c->model->legs[leg].coxa_body, c->scale));
    return v3_madd(position, out, share_in_view(c, env, position, out));
}

/* p, or where the line from the coxa toward it first meets a surface: a foot point seen from
   the coxa */
static sc_vec3 in_view_of_coxa(const sc_creature *c, const sc_creature_env *env, int leg,
                               sc_vec3 position, sc_quat rotation, sc_vec3 p)
{
    sc_vec3 coxa = sc_creature_coxa_in_view(c, env, leg, position, rotation);
    sc_vec3 d = v3_sub(p, coxa);
    double share = share_in_view(c, env, coxa, d);
    return share < 1.0 ? v3_madd(coxa, d, share) : p;
}

/* whether leg, with the body at position and rotation, can put its foot on point within its
   joint limits and with its knees above the surface there */
static int leg_reaches(const sc_creature *c, int leg, sc_vec3 position, sc_quat rotation,
                       sc_vec3 point, sc_vec3 normal)
{
    sc_vec3 parent_pos;
    sc_quat parent_rot;
    leg_parent(c, leg, position, rotation, &parent_pos, &parent_rot);
    sc_ik_def def = sc_default_ik_def();
    /* a quick check: the warm start and two fresh ones, each done once it is close enough */
    def.restarts = 3;
    def.tolerance = UNREACHABLE_SHARE;
    def.use_floor = 1;
    def.floor_point = point;
    def.floor_normal = normal;
    double angles[SC_MAX_LEG_JOINTS];
    memcpy(angles, c->legs[leg].angles, sizeof angles);
    sc_ik_result result;
    sc_ik_solve_leg(c->model, leg, &parent_pos, &parent_rot, c->scale, &point, &def, angles,
                    &result);
    return result.error <= UNREACHABLE_SHARE * c->model->legs[leg].info.length * c->scale;
}

/* whether no surface lies on the straight way from from to to */
static int sees(const sc_creature *c, const sc_creature_env *env, sc_vec3 from, sc_vec3 to)
{
    return share_in_view(c, env, from, v3_sub(to, from)) >= 1.0;
}

/* whether leg from coxa can turn its foot to point, a surface with normal there: the surface
   faces the coxa, or turns away from it by no more than FACING_SLACK foot radii, and the coxa
   sees the foot's centre on it (never the inner face of a pole's far side, seen through its near
   side); or the leg wraps round to it (its knee, WRAP_SHARE of its reach off the surface, in
   view of the coxa: round a pole or a knot's tube, never to the far side of a wall) */
static int turns_to(const sc_creature *c, const sc_creature_env *env, int leg, sc_vec3 coxa,
                    sc_vec3 point, sc_vec3 normal)
{
    if (v3_dot(normal, v3_sub(coxa, point)) > -FACING_SLACK * c->foot_radius &&
        sees(c, env, coxa, v3_madd(point, normal, c->foot_radius)))
        return 1;
    return sees(c, env, coxa,
                v3_madd(point, normal, WRAP_SHARE * c->model->legs[leg].reach * c->scale));
}

/* whether leg can stand on point, a surface with normal there: the foot turns to it, it lies
   within reach, and the leg's IK gets there */
static int foothold_holds(const sc_creature *c, const sc_creature_env *env, int leg,
                          sc_vec3 position, sc_quat rotation, sc_vec3 coxa, sc_vec3 point,
                          sc_vec3 normal)
{
    return turns_to(c, env, leg, coxa, point, normal) &&
           v3_dist(point, coxa) <= 0.95 * c->model->legs[leg].reach * c->scale &&
           leg_reaches(c, leg, position, rotation, point, normal);
}

/* the surface under p along -n, looked for from reach/4 off it along n, as far as reach/4 past
   it; 1 with the point and its normal */
static int surface_under(const sc_creature_env *env, sc_vec3 p, sc_vec3 n, double reach,
                         sc_vec3 *point, sc_vec3 *normal)
{
    sc_vec3 probe = v3_madd(p, n, 0.25 * reach);
    double t;
    if (!sc_query_raycast(env->query, probe, v3_scale(n, -1), 0.5 * reach, &t, normal))
        return 0;
    *point = v3_madd(probe, n, -t);
    return 1;
}

/* a foothold near landing: the first surface along the leg's reach toward it, below it, or
   around an edge beyond it or beside it, else the surface nearest to it, or the point of that
   surface the foot gets nearest reaching for it; 1 when one is found within reach of the coxa */
static int find_foothold(const sc_creature *c, const sc_creature_env *env, int leg,
                         sc_vec3 position, sc_quat rotation, sc_vec3 landing, sc_vec3 *point,
                         sc_vec3 *normal)
{
    sc_vec3 up = quat_rotate(rotation, v3(0, 0, 1));
    sc_vec3 forward = quat_rotate(rotation, v3(1, 0, 0));
    sc_vec3 coxa = sc_creature_coxa_in_view(c, env, leg, position, rotation);
    double reach = c->model->legs[leg].reach * c->scale;
    sc_vec3 from[9], dir[9];
    double length[9];
    int count = 0;
    sc_vec3 toward = v3_sub(landing, coxa);
    double distance = v3_len(toward);
    /* prefer ground below the landing point, looked for from higher and higher */
    for (int k = 1; k <= 2; k++) {
        from[count] = v3_madd(landing, up, 0.6 * k * reach);
        dir[count] = v3_scale(up, -1);
        length[count++] = (0.6 * k + 0.5) * reach;
    }
    /* then whatever the leg meets reaching toward it (a riser, a wall) */
    int reach_ray = -1;
    if (distance > 1e-9) {
        reach_ray = count;
        from[count] = coxa;
        dir[count] = v3_scale(toward, 1.0 / distance);
        length[count++] = 1.25 * distance;
    }
    /* reaching around a convex edge: turn from below toward behind, then toward the body's
       side of the landing (the flank of a beam or a pole the body stands on) */
    sc_vec3 inward = v3_reject(v3_scale(toward, -1), up);
    double aside = v3_len(inward);
    inward = v3_norm_or(inward, v3_scale(forward, -1));
    int sideways = aside > 0.25 * reach && fabs(v3_dot(inward, forward)) < 0.7;
    for (int pass = 0; pass < 1 + sideways; pass++) {
        sc_vec3 back = pass == 0 ? v3_scale(forward, -1) : inward;
        for (int k = 1; k <= 3; k++) {
            double angle = k * SC_PI / 4;
            from[count] = v3_madd(landing, up, 0.25 * reach);
            dir[count] = v3_add(v3_scale(up, -cos(angle)), v3_scale(back, sin(angle)));
            length[count++] = reach;
        }
    }
    for (int k = 0; k < count; k++) {
        double t;
        sc_vec3 n;
        if (!sc_query_raycast(env->query, from[k], dir[k], length[k], &t, &n))
            continue;
        sc_vec3 hit = v3_madd(from[k], dir[k], t);
        if (!foothold_holds(c, env, leg, position, rotation, coxa, hit, n))
            continue;
        *point = hit;
        *normal = n;
        /* a wall met on the way: the rest of the step continues up it, away from the surface
           the leg came from, as far as the leg reaches */
        double rest = k == reach_ray ? distance - t : 0;
        sc_vec3 climb = v3_norm(v3_reject(up, n));
        for (int halve = 0;
             halve < 3 && v3_dot(n, up) < 0.7 && rest > 0.1 * reach && v3_len(climb) > 0.5;
             halve++, rest *= 0.5) {
            sc_vec3 high, m;
            if (!surface_under(env, v3_madd(hit, climb, rest), n, reach, &high, &m))
                continue;
            if (foothold_holds(c, env, leg, position, rotation, coxa, high, m)) {
                *point = high;
                *normal = m;
                break;
            }
        }
        return 1;
    }
    /* no ray met a surface the leg can stand on: the surface nearest the landing point (the
       flank of a pole the landing lies beside) */
    sc_vec3 hit, n;
    if (!sc_query_nearest(env->query, landing, reach, &hit, &n))
        return 0;
    if (foothold_holds(c, env, leg, position, rotation, coxa, hit, n)) {
        *point = hit;
        *normal = n;
        return 1;
    }
    /* where the leg cannot get there, the point of that surface under where its foot gets
       reaching for it (the tread a body still pitched up its riser has climbed over) */
    sc_vec3 parent_pos;
    sc_quat parent_rot;
    leg_parent(c, leg, position, rotation, &parent_pos, &parent_rot);
    sc_ik_def def = sc_default_ik_def();
    double angles[SC_MAX_LEG_JOINTS];
    memcpy(angles, c->legs[leg].angles, sizeof angles);
    sc_vec3 aim = hit;
    for (int pass = 0; pass < 2; pass++) {
        sc_ik_result result;
        sc_ik_solve_leg(c->model, leg, &parent_pos, &parent_rot, c->scale, &aim, &def, angles,
                        &result);
        sc_vec3 under;
        if (!surface_under(env, result.end, n, reach, &aim, &under))
            return 0;
        if (foothold_holds(c, env, leg, position, rotation, coxa, aim, under)) {
            *point = aim;
            *normal = under;
            return 1;
        }
    }
    return 0;
}

/* the target node's place on its path at phase: x along the step, y along the lift (vUnitY) */
static sc_vec3 path_point(const sc_leg_sim *sim, double phase, sc_vec3 up)
{
    double x, y;
    sc_stride_eval(&sim->path, phase, &x, &y);
    sc_vec3 lift = v3_len(sim->lift) > 0 ? sim->lift : up;
    return v3_add(sim->origin, v3_add(v3_scale(sim->direction, x * sim->length),
                                      v3_scale(lift, y * sim->height)));
}

/* whether the swept path of the target node meets geometry before its last stretch */
static int path_blocked(const sc_creature *c, const sc_creature_env *env, const sc_leg_sim *sim,
                        sc_vec3 up, double until)
{
    enum { samples = 10 };
    sc_vec3 from[samples], dir[samples];
    double length[samples];
    sc_vec3 a = path_point(sim, 0.0, up);
    for (int k = 0; k < samples; k++) {
        sc_vec3 b = path_point(sim, until * (k + 1) / samples, up);
        sc_vec3 d = v3_sub(b, a);
        double l = v3_len(d);
        from[k] = a;
        dir[k] = l > 1e-12 ? v3_scale(d, 1.0 / l) : v3(0, 0, 1);
        length[k] = l > 1e-12 ? l + c->foot_radius : 0;
        a = b;
    }
    return sc_query_any_hit(env->query, samples, from, dir, length);
}

/* the surface sim's foot takes off from, into sim->takeoff_point and sim->takeoff_normal: the
   foothold it stands on; for a foot in the air (a search, or a swing that struck a surface but
   never planted on it) the surface under it, else the foothold it last stood on */
static void set_takeoff(const sc_creature *c, const sc_creature_env *env, sc_leg_sim *sim)
{
    if (sim->state != SC_LEG_STANCE && front_nearest(env, sim->reached, 2.0 * c->foot_radius,
                                                     &sim->takeoff_point, &sim->takeoff_normal))
        return;
    sim->takeoff_point = sim->contact;
    sim->takeoff_normal = sim->normal;
}

/* the length of a stride's path, summed over short chords */
static double bezier_length(const sc_leg_sim *sim)
{
    const int samples = 12;
    double length = 0;
    sc_vec3 up = v3_len(sim->lift) > 0 ? sim->lift : v3(0, 0, 1);
    sc_vec3 a = path_point(sim, 0.0, up);
    for (int k = 1; k <= samples; k++) {
        sc_vec3 b = path_point(sim, (double)k / samples, up);
        length += v3_dist(a, b);
        a = b;
    }
    return length;
}

/* a cubic Bezier stride from the target's origin onto the foothold: lifting off along the
   origin's normal, arriving along the foothold's, and ending just inside it so that it strikes */
static void plan_bezier(sc_creature *c, const sc_creature_env *env, sc_leg_sim *sim, sc_vec3 up,
                        sc_vec3 origin_normal, sc_vec3 hold, sc_vec3 hold_normal, double height)
{
    sc_vec3 goal = v3_madd(hold, hold_normal, c->foot_radius);
    sc_vec3 span = v3_sub(goal, sim->origin);
    double length = v3_len(span);
    sc_vec3 d =
        v3_norm_or(span, quat_rotate(sc_physics_rotation(env->physics, c->body), v3(1, 0, 0)));
    sc_vec3 lift = v3_norm_or(v3_reject(v3_add(v3_add(origin_normal, hold_normal), up), d), up);
    if (length < 1e-9)
        length = 1e-9;
    sim->direction = d;
    sim->lift = lift;
    sim->length = length;
    sim->path.shape = SC_STRIDE_BEZIER;
    sim->path.segment_count = 1;
    for (int attempt = 0; attempt < 4; attempt++) {
        sim->height = height;
        sc_vec3 p1 = v3_scale(origin_normal, 1.3 * height);
        sc_vec3 p2 = v3_madd(span, hold_normal, 1.3 * height);
        sc_vec3 p3 = v3_madd(span, hold_normal, -1.5 * c->foot_radius);
        double(*cp)[2] = sim->path.control[0];
        cp[0][0] = 0, cp[0][1] = 0;
        cp[1][0] = v3_dot(p1, d) / length, cp[1][1] = v3_dot(p1, lift) / height;
        cp[2][0] = v3_dot(p2, d) / length, cp[2][1] = v3_dot(p2, lift) / height;
        cp[3][0] = v3_dot(p3, d) / length, cp[3][1] = v3_dot(p3, lift) / height;
        if (!path_blocked(c, env, sim, up, 0.8))
            return;
        height *= 1.8;
    }
}

/* sim's leg lets go and swings along the path just planned; hopping: the swing is a search's hop */
static void take_off(const sc_creature_env *env, sc_leg_sim *sim, int hopping)
{
    sim->elapsed = 0;
    sim->phase = 0;
    sim->touched = 0;
    sim->cleared = 0;
    sim->slipping = 0;
    sim->prop = -1;
    sim->state = SC_LEG_SWING;
    sim->pending = 0;
    sim->hopping = hopping;
    sc_physics_set_held(env->physics, sim->body, 0);
}

/* whether an anchored foot lags its rest place by more than its stride (limb integrity): behind
   it against the way the body walks, or out past it away from the body. A foot ahead of its rest
   place, or nearer the body (planted inward, down the side of a tube the body walks along), does
   not lag. A foot on a face turned more than BENT_COS from the body's (below an edge the body
   leans over, on a riser), in view of its coxa, whose leg reaches no farther than at rest lags
   only because the surfaces turn: the leg is bent there, not stretched, and the body may walk on
   over it */
static int trailing(const sc_creature *c, const sc_creature_env *env, int leg, sc_vec3 position,
                    sc_quat rotation)
{
    const sc_model_leg *ml = &c->model->legs[leg];
    const sc_leg_sim *sim = &c->legs[leg];
    sc_vec3 up = quat_rotate(rotation, v3(0, 0, 1));
    sc_vec3 rest = v3_add(position, quat_rotate(rotation, v3_scale(ml->rest_foot_body, c->scale)));
    sc_vec3 forward = quat_rotate(rotation, v3(1, 0, 0));
    sc_vec3 way = v3_norm_or(v3_reject(c->heading, up), forward);
    sc_vec3 side = v3_norm(v3_reject(v3_reject(v3_sub(rest, position), up), way));
    /* the lag behind and outward; ahead and inward count for nothing */
    sc_vec3 d = v3_sub(sim->contact, rest);
    double behind = fmax(0.0, -v3_dot(d, way)), outward = fmax(0.0, v3_dot(d, side));
    if (hypot(behind, outward) <= 0.8 * c->model->attributes.legs[leg].max_stride * c->scale)
        return 0;
    /* the bent leg's exemption, whose rays are cast only for a foot that lags */
    if (v3_dot(sim->normal, up) >= BENT_COS)
        return 1;
    sc_vec3 coxa = sc_creature_coxa_in_view(c, env, leg, position, rotation);
    double rest_span = v3_dist(ml->coxa_body, ml->rest_foot_body) * c->scale;
    return !(v3_dist(coxa, sim->contact) < rest_span &&
             sees(c, env, coxa, v3_madd(sim->contact, sim->normal, c->foot_radius)));
}

/* how far inside a solid a point of leg i may lie and still be found there: its length */
static double inside_reach(const sc_creature *c, int i)
{
    return c->model->legs[i].info.length * c->scale;
}

/* how far point, of leg i, lies behind the face of the surface nearest it (0 in front of it) */
static double depth_behind(const sc_creature *c, const sc_creature_env *env, int i, sc_vec3 point)
{
    sc_vec3 near, near_normal;
    sc_query_hit side;
    if (sc_query_nearest_hit(env->query, point, inside_reach(c, i), &near, &near_normal, &side) &&
        side.behind)
        return v3_dist(near, point);
    return 0;
}

/* starts a stride of leg toward where its foot should land (paper §5.2-5.3) */
static void start_stride(sc_creature *c, const sc_creature_env *env, int leg, sc_vec3 position,
                         sc_quat rotation, double duration)
{
    const sc_model_leg *ml = &c->model->legs[leg];
    const sc_leg_attr *la = &c->model->attributes.legs[leg];
    sc_leg_sim *sim = &c->legs[leg];
    sc_vec3 up = quat_rotate(rotation, v3(0, 0, 1));
    sc_vec3 forward = quat_rotate(rotation, v3(1, 0, 0));
    double swing = 0.5 * duration;
    double cycle = swing / (1.0 - c->gait.duty_factor);
    double stance = cycle - swing;
    sc_vec3 v = c->desired_velocity;
    /* land ahead of the rest place by half a stance, where the body will be at touch-down */
    sc_vec3 body_then = v3_madd(position, v, swing);
    /* ... and turned as far as the body's yaw rate takes it by mid-stance */
    double yaw_rate = v3_dot(sc_physics_angular_velocity(env->physics, c->body), up);
    sc_quat turned = quat_mul(quat_axis_angle(up, yaw_rate * (swing + 0.5 * stance)), rotation);
    sc_vec3 rest = v3_add(body_then, quat_rotate(turned, v3_scale(ml->rest_foot_body, c->scale)));
    sc_vec3 landing = v3_madd(rest, v, 0.5 * stance);
    /* the stride starts from the foot: a target node the foot could not follow (left behind by
       a body that climbed on) first comes back to it, to a point of it in view of the coxa. A
       foot out of the coxa's view (the leg reaches around an edge) that stands in front of the
       surfaces is the exception: it lifts straight off its surface over a Bezier, rather than
       be dragged along it to the point in view */
    sc_vec3 origin = sc_physics_position(env->physics, sim->body);
    set_takeoff(c, env, sim);
    sc_vec3 foot_node = v3_madd(sim->reached, sim->takeoff_normal, c->foot_radius);
    sc_vec3 seen = in_view_of_coxa(c, env, leg, position, rotation, foot_node);
    double near = 0.1 * ml->info.length * c->scale;
    int hidden = v3_dist(seen, foot_node) > near && depth_behind(c, env, leg, foot_node) <= 0;
    if (!hidden)
        foot_node = seen;
    if (v3_dist(origin, foot_node) > near) {
        origin = foot_node;
        sc_physics_set_position(env->physics, sim->body, origin);
    }
    double jitter = 0.92 + 0.16 * sc_creature_random(c);
    double longest = la->max_stride * c->scale * jitter;
    double height = la->max_height * c->scale * (0.85 + 0.3 * sc_creature_random(c));
    sim->origin = origin;
    sim->lift = v3(0, 0, 0);
    sim->path = sc_stride_ellipse();
    sim->duration = duration * (0.95 + 0.1 * sc_creature_random(c));

    /* the stride module picks the path: the ellipse on even ground, a Bezier onto a foothold
       that is higher, lower, tilted or behind an obstacle */
    sc_vec3 coxa = v3_add(body_then, quat_rotate(turned, v3_scale(ml->coxa_body, c->scale)));
    double reach = ml->reach * c->scale;
    /* never aim past the comfortable reach of the coxa */
    sc_vec3 out = v3_sub(landing, coxa);
    if (v3_len(out) > RESIST_SHARE * reach)
        landing = v3_madd(coxa, v3_norm(out), RESIST_SHARE * reach);
    sc_vec3 hold = landing, hold_normal = up;
    int found = find_foothold(c, env, leg, body_then, turned, landing, &hold, &hold_normal);
    sc_vec3 step =
        v3_reject(v3_sub(v3_madd(found ? hold : landing, up, c->foot_radius), origin), up);
    double rise =
        found ? v3_dot(v3_sub(v3_madd(hold, hold_normal, c->foot_radius), origin), up) : 0;
    /* ... and only off a surface facing the body's up: off a riser or a wall the body leans
       toward, the ellipse's step runs along that surface, the foot sliding up it */
    int even = !hidden && v3_dot(sim->takeoff_normal, up) > 0.94 &&
               (!found || (v3_dot(hold_normal, up) > 0.94 && fabs(rise) < 0.5 * height));
    double length = v3_len(step);
    sim->direction = v3_norm_or(step, forward);
    sim->length = length < longest ? length : longest;
    sim->height = height;
    if (even) {
        /* the ellipse strikes even ground at half its path; check it is free */
        if (found && path_blocked(c, env, sim, up, 0.45))
            even = 0;
    }
    if (!even) {
        plan_bezier(c, env, sim, up, sim->takeoff_normal, hold, hold_normal,
                    fmax(height, 0.25 * v3_dist(origin, hold)));
        /* a Bezier strikes at its end: the same swing time as the ellipse's half path, longer
           for a path so long that the foot could not keep up with the ellipse's pace */
        double pace = longest / (0.5 * sim->duration);
        sim->duration = fmax(0.5 * sim->duration, bezier_length(sim) / pace);
    }
    sim->search_probe = 0;
    take_off(env, sim, 0);
}

/* the search reflex's foot goes to the surface it found over a short Bezier hop, lifted off
   the surface it is on, rather than dragged along it; the hop is a swing that, if it strikes
   nothing it can hold, hands back to the search where it left off */
static void start_hop(sc_creature *c, const sc_creature_env *env, int leg, sc_quat rotation,
                      sc_vec3 point, sc_vec3 normal)
{
    const sc_leg_attr *la = &c->model->attributes.legs[leg];
    sc_leg_sim *sim = &c->legs[leg];
    sc_vec3 up = quat_rotate(rotation, v3(0, 0, 1));
    sc_vec3 origin = sc_physics_position(env->physics, sim->body);
    double height =
        fmax(HOP_HEIGHT_SHARE * la->max_height * c->scale, 0.25 * v3_dist(origin, point));
    sim->origin = origin;
    set_takeoff(c, env, sim);
    plan_bezier(c, env, sim, up, sim->takeoff_normal, point, normal, height);
    /* at the pace of a stride's swing, and never shorter than a swing may be */
    double swing = 0.5 * c->model->attributes.init_duration * c->time_scale;
    double pace = la->max_stride * c->scale / swing;
    sim->duration = fmax(SWING_FRAMES * env->frame_dt, bezier_length(sim) / pace);
    take_off(env, sim, 1);
}

/* leg goes over to the search reflex (a swing that found no hold, a foot let go when adhesion
   fails); a search's hop goes on with the probes it had tried */
static void begin_search(sc_creature *c, const sc_creature_env *env, int leg)
{
    sc_leg_sim *sim = &c->legs[leg];
    sim->state = SC_LEG_SEARCH;
    if (!sim->hopping)
        sim->search_probe = 0;
    sim->hopping = 0;
    sim->touched = 0;
    sc_physics_set_velocity(env->physics, sim->body, v3(0, 0, 0));
}

/* the body looks ahead, as far as its front legs reach, for a surface across its way: a wall or
   a riser in front, or the face below an edge where the ground ends; the orientation module
   leans toward it before the feet get there (c->ahead_normal, c->ahead_share) */
static void look_ahead(sc_creature *c, const sc_creature_env *env, sc_vec3 position,
                       sc_quat rotation)
{
    const sc_model *m = c->model;
    sc_vec3 up = quat_rotate(rotation, v3(0, 0, 1));
    sc_vec3 forward = quat_rotate(rotation, v3(1, 0, 0));
    double reach = m->legs[0].reach * c->scale + m->hull[7].x * c->scale, t;
    double elev = m->attributes.init_elev * c->scale;
    sc_vec3 n;
    c->ahead_share = 0;
    c->ahead_edge = 0;
    /* a wall in front */
    if (sc_query_raycast(env->query, position, forward, reach, &t, &n)) {
        if (v3_dot(n, forward) < 0 && v3_dot(n, up) < AHEAD_COS) {
            c->ahead_normal = n;
            c->ahead_share = 1.0 - t / reach;
        }
        return;
    }
    /* the ground under the far end of the reach: where it is missing, the nearest place along
       the way where it ends, and the face below that edge */
    sc_vec3 down = v3_scale(up, -1);
    double drop = 3.0 * elev;
    if (sc_query_raycast(env->query, v3_madd(position, forward, reach), down, drop, &t, &n))
        return;
    double lo = 0, hi = reach;
    for (int k = 0; k < 4; k++) {
        double mid = 0.5 * (lo + hi);
        if (sc_query_raycast(env->query, v3_madd(position, forward, mid), down, drop, &t, &n))
            lo = mid;
        else
            hi = mid;
    }
    /* from just past the edge, down and back toward the body */
    sc_vec3 past = v3_madd(v3_madd(position, forward, hi), down, 2.0 * elev);
    sc_vec3 back = v3_norm(v3_sub(down, forward));
    if (sc_query_raycast(env->query, past, back, reach, &t, &n) && v3_dot(n, back) < 0 &&
        v3_dot(n, up) < AHEAD_COS) {
        c->ahead_normal = n;
        c->ahead_share = 1.0 - hi / reach;
        c->ahead_edge = 1;
    }
}

void sc_creature_pre_step(sc_creature *c, const sc_creature_env *env, double dt)
{
    const sc_model *m = c->model;
    const sc_attributes *a = &m->attributes;
    int n = m->leg_count;
    sc_vec3 position, velocity, omega;
    sc_quat rotation;
    sc_creature_body(c, env, &position, &rotation);
    velocity = sc_physics_velocity(env->physics, c->body);
    omega = sc_physics_angular_velocity(env->physics, c->body);
    sc_vec3 up = quat_rotate(rotation, v3(0, 0, 1));

    /* behaviour: the requested velocity, and the heading the orientation module yaws to */
    c->desired_velocity = sc_steer_desired_velocity(c, position, rotation);
    double speed = v3_len(c->desired_velocity);
    if (speed > 1e-6)
        c->heading = v3_scale(c->desired_velocity, 1.0 / speed);

    /* gait clock: step duration follows speed; each leg is due when the clock passes its offset */
    double shortest_stride = 1e30;
    for (int i = 0; i < n; i++)
        shortest_stride = fmin(shortest_stride, a->legs[i].max_stride * c->scale);
    c->step_duration = sc_gait_step_duration(a->init_duration * c->time_scale,
                                             a->max_speed * c->scale / c->time_scale,
                                             shortest_stride, c->gait.duty_factor, speed);
    /* a swing (half the path) spans SWING_FRAMES animation frames at least, so that the legs
       move smoothly on screen; where the requested speed would need quicker strides than that,
       the creature walks at the pace its strides allow */
    double shortest_path = 2.0 * SWING_FRAMES * env->frame_dt;
    if (c->step_duration < shortest_path) {
        c->step_duration = shortest_path;
        double pace = 2.0 * (1.0 - c->gait.duty_factor) * shortest_stride / shortest_path;
        if (speed > pace) {
            c->desired_velocity = v3_scale(c->desired_velocity, pace / speed);
            speed = pace;
        }
    }
    int walking = speed > 0.02 * a->max_speed * c->scale / c->time_scale;
    if (walking) {
        double cycle = 0.5 * c->step_duration / (1.0 - c->gait.duty_factor);
        double before = c->gait_clock;
        double after = before + dt / cycle;
        for (int i = 0; i < n; i++) {
            double offset = c->gait.offset[i];
            if ((offset > before && offset <= after) ||
                (offset + 1.0 > before && offset + 1.0 <= after))
                c->legs[i].pending = 1;
        }
        c->gait_clock = after - floor(after);
    }
    for (int i = 0; i < n; i++) {
        sc_leg_sim *sim = &c->legs[i];
        /* stance reflex: stretched legs, and idle legs far from their rest place, step */
        if (sim->state == SC_LEG_STANCE &&
            ((sim->flags & SC_FLAG_STRETCHED) ||
             (!walking && sc_reflex_stance(c, i, position, rotation))))
            sim->pending = 1;
        /* limb integrity: a foot trailing far behind its rest place counts as stretched */
        if (sim->state == SC_LEG_STANCE && walking && sc_reflex_stance(c, i, position, rotation) &&
            trailing(c, env, i, position, rotation))
            sim->flags |= SC_FLAG_STRETCHED;
        /* a leg lifts only if at least half stay anchored and, unless it is stretched, no
           neighbour is in the air */
        if (sim->pending && sim->state == SC_LEG_STANCE && (anchored_count(c) - 1) * 2 >= n &&
            ((sim->flags & SC_FLAG_STRETCHED) || !neighbour_swinging(c, i)))
            start_stride(c, env, i, position, rotation,
                         walking ? c->step_duration : a->init_duration * c->time_scale);
    }

    /* stride module: drive each swinging target node along its path. The nodes' slide rays go out
       together */
    sc_vec3 goals[SC_MAX_LEGS], from[SC_MAX_LEGS], dirs[SC_MAX_LEGS], normals[SC_MAX_LEGS];
    double distances[SC_MAX_LEGS], lengths[SC_MAX_LEGS], ts[SC_MAX_LEGS];
    int found[SC_MAX_LEGS], slot[SC_MAX_LEGS], rays = 0;
    sc_query_hit hits[SC_MAX_LEGS];
    for (int i = 0; i < n; i++) {
        sc_leg_sim *sim = &c->legs[i];
        slot[i] = -1;
        if (sim->state != SC_LEG_SWING || sim->slipping > 0 || sim->touched)
            continue;
        sc_vec3 previous = sc_physics_position(env->physics, sim->body);
        goals[i] = path_point(sim, (sim->elapsed + dt) / sim->duration, up);
        sc_vec3 move = v3_sub(goals[i], previous);
        distances[i] = v3_len(move);
        if (distances[i] <= 1e-12)
            continue;
        slot[i] = rays;
        from[rays] = previous;
        dirs[rays] = v3_scale(move, 1.0 / distances[i]);
        lengths[rays++] = distances[i] + c->foot_radius;
    }
    sc_query_raycast_many(env->query, rays, from, dirs, lengths, found, ts, normals, hits);
    int swinging = 0;
    for (int i = 0; i < n; i++) {
        sc_leg_sim *sim = &c->legs[i];
        sim->previous = sc_physics_position(env->physics, sim->body);
        sim->way_clear = 0;
        if (sim->state != SC_LEG_SWING)
            continue;
        sim->unreachable = 0;
        swinging++;
        if (sim->slipping > 0) {
            /* sliding down a surface too steep to hold, along it */
            sc_vec3 down = v3_norm_or(v3_reject(env->gravity, sim->touch_normal), v3(0, 0, 0));
            double speed =
                SLIP_SHARE * m->legs[i].info.length * c->scale / (SLIP_TIME * c->time_scale);
            sc_physics_set_velocity(env->physics, sim->body, v3_scale(down, speed));
            continue;
        }
        if (sim->touched) {
            sc_physics_set_velocity(env->physics, sim->body, v3(0, 0, 0));
            continue;
        }
        sc_vec3 goal = goals[i];
        /* the node slides along a surface its path would enter, never through it */
        if (slot[i] >= 0) {
            int k = slot[i];
            sc_vec3 dir = dirs[k], n = normals[k];
            double distance = distances[i], t = ts[k];
            sc_query_hit hit = hits[k];
            sim->way_clear = !found[k];
            sim->clear_to = goal;
            if (found[k] && v3_dot(dir, n) < 0) {
                double into = -(distance + c->foot_radius - t) * v3_dot(dir, n);
                /* early in the swing, a node running into the surface its foot leaves (a riser, a
                   wall it stood on) stays clear of it: a foot brushing along that surface would
                   look planted while it moves */
                if (sim->phase < LEAVING_PHASE && v3_dot(n, sim->takeoff_normal) > LEAVING_COS)
                    into += HOVER_SHARE * m->legs[i].info.length * c->scale;
                goal = v3_madd(goal, n, into);
                /* a foot swung into a loose prop kicks it: the leg pushes the prop's surface
                   along until it gives way as fast as the foot comes on */
                if (hit.prop >= 0 && sc_physics_prop_dynamic(env->physics, hit.prop)) {
                    sc_vec3 at = v3_madd(sim->previous, dir, t);
                    double closing =
                        into / dt +
                        v3_dot(sc_physics_prop_point_velocity(env->physics, hit.prop, at), n);
                    if (closing > 0)
                        sc_physics_prop_add_force_at(
                            env->physics, hit.prop,
                            v3_scale(n, -LEG_MASS_SHARE * c->mass * closing / dt), at);
                }
            }
        }
        sc_physics_set_velocity(env->physics, sim->body,
                                v3_scale(v3_sub(goal, sim->previous), 1.0 / dt));
    }

    /* elevation regulator: the body holds initElev from the surface under it, felt by whiskers
       at its front, middle and back; the legs never push it into that surface */
    int anchored = anchored_count(c);
    double omega_e = 2 * SC_PI * ELEVATION_HZ / c->time_scale;
    double target = a->init_elev * c->scale;
    sc_vec3 push_velocity = c->desired_velocity;
    sc_vec3 force = v3(0, 0, 0);
    double front = m->hull[7].x * c->scale, back = m->hull[0].x * c->scale;
    int felt = 0;
    double nearest = 1e300;
    /* the whiskers query once a frame, a little farther than they feel; the substeps in between
       measure the gap to the tangent plane found then */
    int refresh = !c->whiskers_valid || c->whisker_age >= env->frame_dt - 1e-12;
    sc_vec3 forward = quat_rotate(rotation, v3(1, 0, 0));
    const whisker_contact *head = &c->whiskers[0];
    for (int k = 0; k < 3; k++) {
        sc_vec3 whisker = v3_madd(position, forward, front + (back - front) * k / 2.0);
        whisker_contact *w = &c->whiskers[k];
        if (refresh) {
            sc_vec3 near_normal;
            w->felt = sc_query_nearest_from(env->query, whisker, WHISKER_REACH_SHARE * target,
                                            w->felt ? &w->point : NULL, &w->point, &near_normal);
            if (w->felt) {
                sc_vec3 away = v3_sub(whisker, w->point);
                w->dir = v3_len(away) > 1e-12 ? v3_norm(away) : near_normal;
            }
        }
        if (!w->felt)
            continue;
        double gap = v3_dot(v3_sub(whisker, w->point), w->dir);
        if (gap > WHISKER_SHARE * target)
            continue;
        nearest = fmin(nearest, gap);
        sc_vec3 dir = w->dir;
        double spring = omega_e * omega_e * (target - gap);
        /* over an edge where the ground ends, the front whisker draws the body only toward a
           surface under it: the face below the edge lies ahead of the body, and drawing the
           body toward that face would hold it back from tipping over the edge */
        if (k == 0 && c->ahead_edge && spring < 0 && v3_dot(dir, up) < UNDER_COS)
            spring = 0;
        /* at a concave corner (a riser or a wall ahead), the middle and back whiskers do not
           draw the body back toward the surface it is leaving behind them: that pull held the
           body down on the tread while its front feet climbed the riser */
        if (k > 0 && spring < 0 && head->felt && v3_dot(head->dir, forward) < -CORNER_AHEAD_COS &&
            v3_dot(dir, forward) > CORNER_BEHIND_COS && v3_dot(dir, up) < CORNER_UNDER_COS)
            spring = 0;
        double lift = spring - 2 * ELEVATION_ZETA * omega_e * v3_dot(velocity, dir);
        force = v3_madd(force, dir, c->mass * lift);
        felt++;
        double into = v3_dot(push_velocity, dir);
        if (into < 0)
            push_velocity = v3_madd(push_velocity, dir, -into);
    }
    if (refresh) {
        c->whiskers_valid = 1;
        c->whisker_age = 0;
    }
    c->whisker_age += dt;
    /* and approaches a surface ahead no faster than it can settle initElev from it */
    double speed_now = v3_len(velocity), t;
    sc_vec3 ahead_normal;
    if (speed_now > 1e-6 &&
        sc_query_raycast(env->query, position, v3_scale(velocity, 1.0 / speed_now),
                         target + speed_now * LOOKAHEAD * c->time_scale, &t, &ahead_normal)) {
        double allowed = fmax(0.0, t - target) / (LOOKAHEAD * c->time_scale);
        double into = -v3_dot(push_velocity, ahead_normal);
        if (into > allowed)
            push_velocity = v3_madd(push_velocity, ahead_normal, into - allowed);
    }
    /* once a frame the body looks ahead for a surface across its way */
    if (refresh)
        look_ahead(c, env, position, rotation);
    /* nearing an edge where the ground ends, the body slows while it tips over it */
    if (c->ahead_edge)
        push_velocity = v3_scale(push_velocity, 1.0 - EDGE_SLOW * c->ahead_share);
    /* the hull's contacts run only when a whisker feels a surface near enough to touch it:
       Embree's point queries are the broad phase in front of ODE's narrow phase */
    sc_physics_set_colliding(env->physics, c->body, nearest < HULL_GATE_SHARE * target);
    if (felt) {
        force = v3_scale(force, 1.0 / felt);
    } else {
        /* nothing under the body: hold it initElev over the plane of its feet */
        sc_vec3 support = v3(0, 0, 0);
        for (int i = 0; i < n; i++)
            support = v3_add(support, c->legs[i].contact);
        support = v3_scale(support, 1.0 / n);
        double height = v3_dot(v3_sub(position, support), c->target_up);
        double climb = v3_dot(velocity, c->target_up);
        force = v3_scale(c->target_up, c->mass * (omega_e * omega_e * (target - height) -
                                                  2 * ELEVATION_ZETA * omega_e * climb));
    }
    /* the legs carry the body's weight while enough feet are anchored */
    double carried = anchored >= 3 ? 1.0 : anchored / 3.0;
    force = v3_madd(force, env->gravity, -c->mass * carried);
    /* ... and pass it on to the props they stand on */
    if (env->surfaces.any && anchored > 0)
        for (int i = 0; i < n; i++)
            if (c->legs[i].state == SC_LEG_STANCE && c->legs[i].prop >= 0)
                sc_physics_prop_add_force_at(env->physics, c->legs[i].prop,
                                             v3_scale(env->gravity, c->mass * carried / anchored),
                                             c->legs[i].contact);

    /* push: each stride pushes toward the requested velocity; with no stride the feet brake */
    sc_vec3 along = v3_reject(velocity, up);
    /* anchored legs hold the body within their reach: what IK could not close, and extension
       toward the end of the reach, pull it back */
    double omega_t = 2 * SC_PI * TETHER_HZ / c->time_scale;
    double per_leg = c->mass * omega_t * omega_t;
    for (int i = 0; i < n; i++) {
        if (c->legs[i].state != SC_LEG_STANCE)
            continue;
        sc_vec3 coxa =
            v3_add(position, quat_rotate(rotation, v3_scale(m->legs[i].coxa_body, c->scale)));
        /* bounded, so that a leg left far behind cannot fling the body */
        sc_vec3 pull = c->legs[i].shortfall;
        double limit = 0.1 * m->legs[i].info.length * c->scale;
        if (v3_len(pull) > limit)
            pull = v3_scale(v3_norm(pull), limit);
        sc_vec3 span = v3_sub(c->legs[i].contact, coxa);
        double over = v3_len(span) - RESIST_SHARE * m->legs[i].reach * c->scale;
        if (over > 0)
            pull = v3_madd(pull, v3_norm(span), fmin(over, 0.1 * m->legs[i].reach * c->scale));
        if (v3_len(pull) > 0)
            force = v3_madd(force, pull, per_leg);
    }
    /* a stretched anchored leg holds the body back until it has stepped */
    int held = 0;
    for (int i = 0; i < n; i++)
        held |= c->legs[i].state == SC_LEG_STANCE && (c->legs[i].flags & SC_FLAG_STRETCHED);
    sc_vec3 wanted = swinging && !held ? push_velocity : v3(0, 0, 0);
    sc_vec3 push = v3_scale(v3_sub(wanted, along), c->mass / (PUSH_TAU * c->time_scale));
    force = v3_add(force, push);
    /* the feet push off what they stand on: a prop under an anchored foot takes its share of
       the push back */
    if (env->surfaces.any && anchored > 0)
        for (int i = 0; i < n; i++)
            if (c->legs[i].state == SC_LEG_STANCE && c->legs[i].prop >= 0)
                sc_physics_prop_add_force_at(env->physics, c->legs[i].prop,
                                             v3_scale(push, -1.0 / anchored), c->legs[i].contact);
    /* a creature whose feet let go falls: no leg holds it up or pushes it; its hull collides
       with everything, and it never moves past the first surface in its way within a substep
       (the hull is thin next to a fall's travel per substep) */
    if (c->detached) {
        force = v3(0, 0, 0);
        sc_physics_set_colliding(env->physics, c->body, 1);
        double speed = v3_len(velocity), t;
        sc_vec3 hit_normal;
        if (speed * dt > 1e-12) {
            sc_vec3 dir = v3_scale(velocity, 1.0 / speed);
            sc_vec3 local = quat_rotate(quat_conj(rotation), dir);
            sc_vec3 lo = v3_scale(m->hull[0], c->scale), hi = v3_scale(m->hull[7], c->scale);
            sc_vec3 corner =
                v3(local.x > 0 ? hi.x : lo.x, local.y > 0 ? hi.y : lo.y, local.z > 0 ? hi.z : lo.z);
            double extent = fmax(0.0, v3_dot(corner, local));
            if (sc_query_raycast(env->query, position, dir, speed * dt + extent, &t, &hit_normal)) {
                double allowed = fmax(0.0, t - extent) / dt;
                if (allowed < speed)
                    sc_physics_set_velocity(env->physics, c->body, v3_scale(dir, allowed));
            }
        }
    }
    sc_physics_add_force(env->physics, c->body, force);

    /* orientation module torque */
    sc_physics_add_torque(
        env->physics, c->body,
        sc_orient_torque(c, rotation, omega, sc_physics_inertia(env->physics, c->body)));
}

/* the first surface the sphere meets moving from a to b; 1 with the contact and normal. A way
   already cast free (way_clear) needs only the grazing check, and a sphere still at its lift-off
   (leaving, where any graze would be the surface it left) not even that */
static int sweep(const sc_creature *c, const sc_creature_env *env, sc_vec3 a, sc_vec3 b,
                 int way_clear, int leaving, sc_vec3 *point, sc_vec3 *normal)
{
    sc_vec3 motion = v3_sub(b, a);
    double distance = v3_len(motion), t;
    if (distance > 1e-12 && !way_clear) {
        sc_vec3 dir = v3_scale(motion, 1.0 / distance);
        if (sc_query_raycast(env->query, a, dir, distance + c->foot_radius, &t, normal) &&
            v3_dot(dir, *normal) < 0) {
            *point = v3_madd(a, dir, t);
            return 1;
        }
    }
    /* grazing contact: the sphere overlaps a surface it moves into */
    if (!leaving && sc_query_nearest(env->query, b, c->foot_radius, point, normal) &&
        v3_dot(motion, *normal) < 0)
        return 1;
    return 0;
}

/* how far off its contact IK may leave a planted foot before the leg lets go of it */
static double release_distance(const sc_creature *c, int leg)
{
    return RELEASE_SHARE * c->model->legs[leg].info.length * c->scale;
}

/* whether planted leg's pose, with error, no longer holds its foot (one settling onto its
   foothold is not yet expected to) */
static int loses_hold(const sc_creature *c, int leg, double error)
{
    return c->legs[leg].state == SC_LEG_STANCE && !c->legs[leg].settling &&
           error > release_distance(c, leg);
}

/* whether a foot's target node has waited frames animation frames on a surface for the foot */
static int waited(const sc_leg_sim *sim, const sc_creature_env *env, double frames)
{
    return sim->touched && sim->touch_wait >= frames * env->frame_dt - 1e-12;
}

/* whether a foot can plant on point from where the leg holds it: from within two foot radii;
   from farther, if it comes from the air, when its IK gets there, and while bounded, without a
   joint turning faster than MAX_JOINT_STEP (unbounded, from no farther than SNAP_SHARE foot
   radii) */
static int foot_can_plant(const sc_creature *c, int leg, sc_vec3 position, sc_quat rotation,
                          sc_vec3 point, sc_vec3 normal, int bounded)
{
    const sc_leg_sim *sim = &c->legs[leg];
    double away = v3_dist(sim->reached, point);
    if (away <= 2 * c->foot_radius)
        return 1;
    /* a foot resting against a surface (its last pose within CLEAR_SHARE of it) would slide
       along it to a foothold farther off: it hops there instead, or comes down onto it */
    if (sim->clearance < CLEAR_SHARE * c->foot_radius)
        return 0;
    if (!bounded && away > SNAP_SHARE * c->foot_radius)
        return 0;
    /* the answer nearest the leg's pose, from that pose alone */
    sc_vec3 parent_pos;
    sc_quat parent_rot;
    leg_parent(c, leg, position, rotation, &parent_pos, &parent_rot);
    sc_ik_def def = sc_default_ik_def();
    def.restarts = 0;
    def.use_floor = 1;
    def.floor_point = point;
    def.floor_normal = normal;
    const sc_model_leg *ml = &c->model->legs[leg];
    double angles[SC_MAX_LEG_JOINTS];
    memcpy(angles, sim->angles, sizeof angles);
    sc_ik_result result;
    sc_ik_solve_leg(c->model, leg, &parent_pos, &parent_rot, c->scale, &point, &def, angles,
                    &result);
    if (result.error > release_distance(c, leg))
        return 0;
    for (int j = 0; bounded && j < ml->info.joint_count; j++)
        if (fabs(angles[j] - sim->angles[j]) > MAX_JOINT_STEP)
            return 0;
    return 1;
}

/* whether the foot of sim, waiting on its foothold, is still closing in on it (its way there
   shorter than a frame earlier by half a foot radius): then it goes on waiting and turning at the
   bounded rate, rather than snap onto the foothold (a coxa turned 47 degrees in one frame for the
   last millimetre) or give up; records the way for the next frame */
static int closing_in(const sc_creature *c, sc_leg_sim *sim)
{
    double away = v3_dist(sim->reached, sim->touch_point);
    int closing = away < sim->touch_gap - 0.5 * c->foot_radius;
    sim->touch_gap = away;
    return closing;
}

/* the target node of leg comes to rest on point, where it waits for the foot to catch up */
static void rest_node_on(sc_creature *c, const sc_creature_env *env, int leg, sc_vec3 point,
                         sc_vec3 normal)
{
    sc_leg_sim *sim = &c->legs[leg];
    sim->touched = 1;
    sim->touch_wait = 0;
    sim->touch_gap = HUGE_VAL;
    sim->touch_point = point;
    sim->touch_normal = normal;
    sc_physics_set_position(env->physics, sim->body, v3_madd(point, normal, c->foot_radius));
    sc_physics_set_velocity(env->physics, sim->body, v3(0, 0, 0));
}

/* undoes this frame's anchoring of leg: its node rests on the foothold, where it waits for the
   foot to catch up (a foot that was already waiting there goes on counting its wait) */
static void unplant(sc_creature *c, const sc_creature_env *env, int leg)
{
    sc_leg_sim *sim = &c->legs[leg];
    double wait = sim->touched ? sim->touch_wait : 0;
    sim->state = SC_LEG_SWING;
    sim->just_planted = 0;
    sim->prop = -1;
    sc_physics_set_held(env->physics, sim->body, 0);
    rest_node_on(c, env, leg, sim->contact, sim->normal);
    sim->touch_wait = wait;
}

/* a swing may anchor after a share of its path and two animation frames */
static int swing_long_enough(const sc_leg_sim *sim, const sc_creature_env *env)
{
    return sim->phase >= MIN_SWING_PHASE && sim->elapsed >= 2.0 * env->frame_dt - 1e-12;
}

/* whether the swing of sim may land: it has lasted long enough and lifted its foot clear of the
   surfaces (a foot that never left the surface would be seen sliding along it to its new
   foothold) */
static int may_land(const sc_leg_sim *sim, const sc_creature_env *env)
{
    return swing_long_enough(sim, env) &&
           (sim->cleared || sim->elapsed >= sim->duration + LIFT_GRACE * env->frame_dt - 1e-12);
}

/* whether the foot of leg, searching or landing (its node resting on its foothold, or past
   TOUCHDOWN_PHASE of a swing that has lifted it clear), where the last pose put it, touches a
   surface it can hold (within TOUCH_SHARE of a foot radius, or NEAR_TOUCH_SHARE): then it anchors
   there, rather than be dragged along it while its node is elsewhere; the surface point goes to
   *point and its normal to *normal. Each pose is checked once */
static int foot_touches(sc_creature *c, const sc_creature_env *env, int leg, sc_vec3 position,
                        sc_quat rotation, sc_vec3 *point, sc_vec3 *normal)
{
    sc_leg_sim *sim = &c->legs[leg];
    if (!sim->reached_fresh)
        return 0;
    sim->reached_fresh = 0;
    /* a search, or a swing whose node already rests on its foothold or that is coming down */
    int coming_down = sim->state == SC_LEG_SWING && (sim->touched || sim->phase >= TOUCHDOWN_PHASE);
    int landing =
        sim->state == SC_LEG_SEARCH || (coming_down && sim->slipping <= 0 && may_land(sim, env));
    if (!landing)
        return 0;
    if (!front_nearest(env, sim->reached, NEAR_TOUCH_SHARE * c->foot_radius, point, normal))
        return 0;
    sc_vec3 foothold_normal = sim->touched ? sim->touch_normal : sim->normal;
    if (v3_dist(*point, sim->reached) > TOUCH_SHARE * c->foot_radius &&
        v3_dot(foothold_normal, *normal) < TOUCH_COS)
        return 0;
    int prop, material;
    surface_at(env, *point, 2 * c->foot_radius, &prop, &material);
    return !too_steep(env, material, *normal) && may_anchor(c, env, *normal) &&
           foothold_holds(c, env, leg, position, rotation,
                          sc_creature_coxa_in_view(c, env, leg, position, rotation), *point,
                          *normal);
}

void sc_creature_post_step(sc_creature *c, const sc_creature_env *env, double dt)
{
    const sc_model *m = c->model;
    int n = m->leg_count;
    sc_vec3 position;
    sc_quat rotation;
    sc_creature_body(c, env, &position, &rotation);
    int orient = 0;
    for (int i = 0; i < n; i++) {
        sc_leg_sim *sim = &c->legs[i];
        sc_vec3 coxa =
            v3_add(position, quat_rotate(rotation, v3_scale(m->legs[i].coxa_body, c->scale)));
        if (sim->state == SC_LEG_STANCE && sim->prop >= 0) {
            /* a foot on a prop moves with it, and lets go when the prop tips too far */
            sc_vec3 pp;
            sc_quat pq;
            sc_physics_prop_pose(env->physics, sim->prop, &pp, &pq);
            sim->contact = v3_add(pp, quat_rotate(pq, sim->local_contact));
            sim->normal = quat_rotate(pq, sim->local_normal);
            sc_physics_set_position(env->physics, sim->body,
                                    v3_madd(sim->contact, sim->normal, c->foot_radius));
            if (v3_dot(sim->normal, sim->anchor_normal) < cos(PROP_TIP_DEG * SC_PI / 180.0)) {
                start_stride(c, env, i, position, rotation,
                             m->attributes.init_duration * c->time_scale);
                continue;
            }
        }
        sc_vec3 now = sc_physics_position(env->physics, sim->body);
        sc_vec3 point, normal;
        if (foot_touches(c, env, i, position, rotation, &point, &normal)) {
            /* anchoring on contact of the foot itself (foot_touches) */
            anchor(c, env, i, point, normal);
            orient = 1;
        } else if (sim->state == SC_LEG_SWING && sim->slipping > 0) {
            /* sliding off: when the slide is over, the stride retracts and tries again */
            sim->slipping -= dt;
            if (sim->slipping <= 0)
                start_stride(c, env, i, position, rotation,
                             m->attributes.init_duration * c->time_scale);
        } else if (sim->state == SC_LEG_SWING) {
            /* anchoring: the stride ends where the target node strikes a surface (§5.4) */
            sim->elapsed += dt;
            sim->phase = sim->elapsed / sim->duration;
            if (sim->touched) {
                /* touched: wait on the surface until the swing has lasted long enough and the
                   foot, turning its joints at a bounded rate, has caught up with the node */
                sim->touch_wait += dt;
                int closing = closing_in(c, sim);
                if (may_land(sim, env) &&
                    foot_can_plant(c, i, position, rotation, sim->touch_point, sim->touch_normal,
                                   closing || !waited(sim, env, WAIT_FRAMES))) {
                    anchor(c, env, i, sim->touch_point, sim->touch_normal);
                    orient = 1;
                } else if (!closing && waited(sim, env, GIVE_UP_FRAMES)) {
                    /* the foot never got there: the stride starts again from where it is */
                    start_stride(c, env, i, position, rotation,
                                 m->attributes.init_duration * c->time_scale);
                }
            } else if (sweep(c, env, sim->previous, now,
                             sim->way_clear && v3_dist(now, sim->clear_to) < 1e-9,
                             sim->phase < 0.2 && v3_dist(now, sim->origin) < 1.9 * c->foot_radius,
                             &point, &normal) &&
                       v3_dot(normal, v3_sub(coxa, point)) > 0 &&
                       !(sim->phase < 0.2 && v3_dist(point, sim->origin) < 3 * c->foot_radius)) {
                int struck_prop, struck_material;
                surface_at(env, point, 2 * c->foot_radius, &struck_prop, &struck_material);
                sim->material = struck_material;
                record_strike(c, env, i, point, normal, struck_material,
                              v3_dist(now, sim->previous) / dt);
                if (too_steep(env, struck_material, normal) || !may_anchor(c, env, normal)) {
                    /* the foot finds no hold: it slides down the surface, then retracts */
                    sim->slipping = SLIP_TIME * c->time_scale;
                    sim->touch_normal = normal;
                    sc_physics_set_position(env->physics, sim->body,
                                            v3_madd(point, normal, c->foot_radius));
                } else if (!leg_reaches(c, i, position, rotation, point, normal)) {
                    /* a strike the leg cannot hold is a failed one: the node rests on what it
                       struck and the search reflex takes over from there */
                    sc_physics_set_position(env->physics, sim->body,
                                            v3_madd(point, normal, c->foot_radius));
                    begin_search(c, env, i);
                } else if (may_land(sim, env) &&
                           foot_can_plant(c, i, position, rotation, point, normal, 1)) {
                    anchor(c, env, i, point, normal);
                    orient = 1;
                } else {
                    rest_node_on(c, env, i, point, normal);
                }
            } else if (sim->elapsed >= sim->duration) {
                begin_search(c, env, i);
            }
        } else if (sim->state == SC_LEG_SEARCH && sim->touched) {
            /* a surface found: the foot plants on it once it has got there, turning faster after
               WAIT_FRAMES unless it is still closing in; after GIVE_UP_FRAMES the search goes on */
            sim->touch_wait += dt;
            int closing = closing_in(c, sim);
            if (foot_can_plant(c, i, position, rotation, sim->touch_point, sim->touch_normal,
                               closing || !waited(sim, env, WAIT_FRAMES))) {
                anchor(c, env, i, sim->touch_point, sim->touch_normal);
                orient = 1;
            } else if (!closing && waited(sim, env, GIVE_UP_FRAMES)) {
                /* the foot never got there: the search goes on */
                sim->touched = 0;
            }
        } else if (sim->state == SC_LEG_SEARCH) {
            /* search reflex: probe in widening circles; give up by retracting to the rest place.
               The foot is off the ground for two frames at least, as in any swing */
            sim->elapsed += dt;
            int found = 0;
            if (sim->elapsed >= 2.0 * env->frame_dt - 1e-12)
                found = sc_reflex_search(c, env, i, position, rotation, &point, &normal);
            /* a surface the foot cannot hold, or the leg cannot reach, is searched past */
            if (found > 0 && (!may_anchor(c, env, normal) ||
                              !leg_reaches(c, i, position, rotation, point, normal)))
                found = 0;
            if (found > 0 && foot_can_plant(c, i, position, rotation, point, normal, 1)) {
                anchor(c, env, i, point, normal);
                orient = 1;
            } else if (found > 0 && v3_dist(sim->reached, point) > HOP_SHARE * c->foot_radius) {
                /* the foot hops over to the surface found */
                start_hop(c, env, i, rotation, point, normal);
            } else if (found > 0) {
                /* the target node goes to the surface found and waits for the foot there */
                rest_node_on(c, env, i, point, normal);
            } else if (found < 0) {
                /* give up: retract toward the rest place with a fresh stride */
                start_stride(c, env, i, position, rotation,
                             m->attributes.init_duration * c->time_scale);
            }
        }
        /* limb integrity: flag a leg whose foot is nearly out of reach of its coxa */
        double reach = m->legs[i].reach * c->scale;
        double span = v3_dist(coxa, sim->contact);
        if (sim->state == SC_LEG_STANCE &&
            (sim->unreachable || span > STRETCH_LIMIT * reach || span < CRAMP_LIMIT * reach))
            sim->flags |= SC_FLAG_STRETCHED;
        else
            sim->flags &= ~SC_FLAG_STRETCHED;
    }
    /* the orientation module: from the feet on every anchoring and, if asked, at a steady rate
       while a leg swings; or, in the legacy mode, from rays cast down every substep */
    if (c->orient_mode == SC_ORIENT_RAYCAST) {
        sc_orient_raycast(c, env, position, rotation);
    } else {
        int swinging = 0;
        for (int i = 0; i < n; i++)
            swinging += c->legs[i].state != SC_LEG_STANCE;
        if (c->orient_swing_period > 0 && swinging) {
            c->orient_clock += dt;
            if (c->orient_clock >= c->orient_swing_period) {
                c->orient_clock -= c->orient_swing_period;
                orient = 1;
            }
        }
        if (orient)
            sc_orient_update(c, position, rotation);
    }

    /* adhesion: the anchored feet hold the body against pulling off their surfaces up to their
       materials' limit; beyond it they all let go and the creature falls */
    int holding = 0;
    double capacity = 0;
    sc_vec3 normals = v3(0, 0, 0);
    for (int i = 0; i < n; i++) {
        if (c->legs[i].state != SC_LEG_STANCE)
            continue;
        holding++;
        capacity += material_adhesion(env, c->legs[i].material);
        normals = v3_add(normals, c->legs[i].normal);
    }
    if (c->detached && holding >= 3)
        c->detached = 0;
    if (!c->detached && holding > 0 &&
        c->mass * v3_dot(env->gravity, v3_scale(normals, 1.0 / holding)) > capacity) {
        c->detached = 1;
        for (int i = 0; i < n; i++) {
            sc_leg_sim *sim = &c->legs[i];
            if (sim->state != SC_LEG_STANCE)
                continue;
            sim->prop = -1;
            sc_physics_set_held(env->physics, sim->body, 0);
            begin_search(c, env, i);
        }
        return;
    }

    /* the anchored legs are the body's tethers: where the body has drifted past a leg's reach,
       it is put back within it, and loses its speed away from that foot */
    for (int pass = 0; pass < 2; pass++) {
        sc_vec3 shift = v3(0, 0, 0);
        for (int i = 0; i < n; i++) {
            if (c->legs[i].state != SC_LEG_STANCE)
                continue;
            sc_vec3 coxa =
                v3_add(position, quat_rotate(rotation, v3_scale(m->legs[i].coxa_body, c->scale)));
            sc_vec3 span = v3_sub(c->legs[i].contact, coxa);
            double over = v3_len(span) - HOLD_SHARE * m->legs[i].reach * c->scale;
            if (over > 0)
                shift = v3_madd(shift, v3_norm(span), over);
        }
        if (v3_len(shift) < 1e-12)
            break;
        position = v3_add(position, shift);
        sc_physics_set_position(env->physics, c->body, position);
        sc_vec3 velocity = sc_physics_velocity(env->physics, c->body);
        sc_vec3 dir = v3_norm(shift);
        double away = v3_dot(velocity, dir);
        if (away < 0)
            sc_physics_set_velocity(env->physics, c->body, v3_madd(velocity, dir, -away));
    }
}

/* whether the chain of count points passes into a surface from its front, short of two foot radii
   before its end (where a foot meets the surface it stands on) and deeper than SHALLOW_SHARE of a
   foot radius (a joint resting on the surface it lies along, within the IK's tolerance, does not
   count); the first such point and its normal go to *hit and *normal */
static int segments_enter_surface(const sc_creature *c, const sc_creature_env *env,
                                  const sc_vec3 *points, int count, sc_vec3 *hit, sc_vec3 *normal)
{
    /* the segments' rays go out together */
    sc_vec3 dirs[SC_MAX_LEG_JOINTS], normals[SC_MAX_LEG_JOINTS];
    double lengths[SC_MAX_LEG_JOINTS], until[SC_MAX_LEG_JOINTS], t[SC_MAX_LEG_JOINTS];
    int found[SC_MAX_LEG_JOINTS];
    int segments = count - 1 < SC_MAX_LEG_JOINTS ? count - 1 : SC_MAX_LEG_JOINTS;
    if (segments < 1)
        return 0;
    double margin = 2 * c->foot_radius, shallow = SHALLOW_SHARE * c->foot_radius;
    for (int k = 0; k < segments; k++) {
        sc_vec3 d = v3_sub(points[k + 1], points[k]);
        lengths[k] = v3_len(d);
        until[k] = lengths[k] < 1e-12 ? 0 : (k + 2 == count ? lengths[k] - margin : lengths[k]);
        dirs[k] = lengths[k] < 1e-12 ? v3(0, 0, 1) : v3_scale(d, 1.0 / lengths[k]);
    }
    sc_query_raycast_many(env->query, segments, points, dirs, until, found, t, normals, NULL);
    for (int k = 0; k < segments; k++) {
        double into = -v3_dot(normals[k], dirs[k]);
        /* how deep the segment's end lies past the surface's plane */
        if (found[k] && into > 0 && into * (lengths[k] - t[k]) > shallow) {
            *hit = v3_madd(points[k], dirs[k], t[k]);
            *normal = normals[k];
            return 1;
        }
    }
    return 0;
}

/* the unit direction out of the surface whose point nearest point is near: against the face's
   normal from behind it, else toward point (the normal where point lies on the face) */
static sc_vec3 out_of_surface(sc_vec3 point, sc_vec3 near, sc_vec3 near_normal,
                              const sc_query_hit *side)
{
    return side->behind ? v3_scale(near_normal, -1) : v3_norm_or(v3_sub(point, near), near_normal);
}

/* how far foot lies past the floor plane through floor_point, or behind the face of the surface
   nearest it, whichever is deeper (negative: how far it is above the plane) */
static double foot_sunk(const sc_creature *c, const sc_creature_env *env, int i, sc_vec3 foot,
                        const sc_vec3 *floor_point, const sc_vec3 *floor_normal)
{
    double sunk = -v3_dot(v3_sub(foot, *floor_point), *floor_normal);
    double behind = depth_behind(c, env, i, foot);
    return behind > 0 ? fmax(sunk, behind) : sunk;
}

/* how deep the deepest joint past the coxa, or the foot, of leg at angles lies behind the face
   of the surface nearest it (0 when all are in front) */
static double pose_depth(const sc_creature *c, const sc_creature_env *env, int i,
                         const sc_vec3 *parent_pos, const sc_quat *parent_rot, const double *angles)
{
    sc_vec3 points[SC_MAX_LEG_JOINTS + 1];
    int count = sc_ik_leg_points(c->model, i, parent_pos, parent_rot, c->scale, angles, points);
    double deepest = 0;
    for (int k = 1; k < count; k++)
        deepest = fmax(deepest, depth_behind(c, env, i, points[k]));
    return deepest;
}

/* the largest turn of a joint of leg from its last frame's angles to angles, radians */
static double largest_turn(const sc_creature *c, int i, const double *angles)
{
    const double *before = c->legs[i].previous_angles;
    double largest = 0;
    for (int j = 0; j < c->model->legs[i].info.joint_count; j++)
        largest = fmax(largest, fabs(angles[j] - before[j]));
    return largest;
}

/* the pose of leg nearest goal that turns no joint more than MAX_JOINT_STEP from its last frame's
   angles, with its joints above the floor plane, solved from start into angles and *end; returns
   how far its foot sinks (foot_sunk), *clear telling whether it sinks no deeper than
   SHALLOW_SHARE of a foot radius with no segment entering a surface */
static double bounded_pose(const sc_creature *c, const sc_creature_env *env, int i,
                           const sc_vec3 *parent_pos, const sc_quat *parent_rot, sc_vec3 goal,
                           const sc_vec3 *floor_point, const sc_vec3 *floor_normal,
                           const double *start, double *angles, sc_vec3 *end, int *clear)
{
    sc_ik_def def = sc_default_ik_def();
    def.restarts = 0;
    def.use_floor = 1;
    def.floor_point = *floor_point;
    def.floor_normal = *floor_normal;
    def.turn_from = c->legs[i].previous_angles;
    def.max_turn = MAX_JOINT_STEP;
    memcpy(angles, start, sizeof(double) * (size_t)c->model->legs[i].info.joint_count);
    sc_ik_result got;
    sc_ik_solve_leg(c->model, i, parent_pos, parent_rot, c->scale, &goal, &def, angles, &got);
    sc_vec3 points[SC_MAX_LEG_JOINTS + 1], hit, hit_normal;
    int count = sc_ik_leg_points(c->model, i, parent_pos, parent_rot, c->scale, angles, points);
    *end = points[count - 1];
    double sunk = foot_sunk(c, env, i, *end, floor_point, floor_normal);
    *clear = sunk <= SHALLOW_SHARE * c->foot_radius &&
             !segments_enter_surface(c, env, points, count, &hit, &hit_normal);
    return sunk;
}

/* the pose of leg moved from its last frame's angles straight in joint space toward angles, as far
   as MAX_JOINT_STEP allows, its segments stay out of surfaces and its foot stays above the floor
   plane through floor_point and in front of the nearest surface (or, where no such pose is, the
   IK's pose within that turn nearest the answer, or off the surface, else the one whose foot
   sinks least); 1 with the pose and its end effector when angles turn some joint faster than
   that */
static int rate_limited(const sc_creature *c, const sc_creature_env *env, int i,
                        const sc_vec3 *parent_pos, const sc_quat *parent_rot, const double *angles,
                        const sc_vec3 *floor_point, const sc_vec3 *floor_normal, double *limited,
                        sc_vec3 *end)
{
    const sc_model_leg *leg = &c->model->legs[i];
    const double *before = c->legs[i].previous_angles;
    double largest = largest_turn(c, i, angles);
    if (largest <= MAX_JOINT_STEP)
        return 0;
    /* as far as allowed, or where that takes a segment into a surface a shorter way, down to
       staying put */
    int n = leg->info.joint_count;
    double full = MAX_JOINT_STEP / largest;
    double least_sunk = HUGE_VAL, fallback = full;
    for (double share = full; share >= 0; share = share > 0.1 ? 0.5 * share : -1) {
        double taken = share > 0.1 ? share : 0;
        for (int j = 0; j < n; j++)
            limited[j] = before[j] + taken * (angles[j] - before[j]);
        sc_vec3 points[SC_MAX_LEG_JOINTS + 1], hit, hit_normal;
        int count =
            sc_ik_leg_points(c->model, i, parent_pos, parent_rot, c->scale, limited, points);
        /* the turn never pushes the foot into the floor its IK kept the joints above (for a
           planted foot, the surface it stands on) */
        double sunk = foot_sunk(c, env, i, points[count - 1], floor_point, floor_normal);
        if (sunk <= SHALLOW_SHARE * c->foot_radius &&
            !segments_enter_surface(c, env, points, count, &hit, &hit_normal)) {
            *end = points[count - 1];
            return 1;
        }
        if (sunk < least_sunk - 1e-9) {
            least_sunk = sunk;
            fallback = taken;
        }
    }
    /* no such pose is clear of the surfaces: the one whose foot sinks least, rather than a snap */
    for (int j = 0; j < n; j++)
        limited[j] = before[j] + fallback * (angles[j] - before[j]);
    *end = sc_ik_leg_end(c->model, i, parent_pos, parent_rot, c->scale, limited);
    /* ... unless the IK, held within the turn, finds one clear or sinking less: the pose nearest
       the full answer's foot, else the one nearest a point off the surface that foot is nearest */
    sc_vec3 goals[2], near, near_normal;
    sc_query_hit side;
    int goal_count = 0;
    goals[goal_count++] = sc_ik_leg_end(c->model, i, parent_pos, parent_rot, c->scale, angles);
    if (sc_query_nearest_hit(env->query, *end, inside_reach(c, i), &near, &near_normal, &side)) {
        sc_vec3 out = out_of_surface(*end, near, near_normal, &side);
        goals[goal_count++] = v3_madd(near, out, CLEAR_SHARE * c->foot_radius);
    }
    double start[SC_MAX_LEG_JOINTS];
    memcpy(start, limited, sizeof start);
    for (int g = 0; g < goal_count; g++) {
        double tried[SC_MAX_LEG_JOINTS];
        sc_vec3 tried_end;
        int clear;
        double sunk = bounded_pose(c, env, i, parent_pos, parent_rot, goals[g], floor_point,
                                   floor_normal, start, tried, &tried_end, &clear);
        if (clear || sunk < least_sunk - 1e-9) {
            least_sunk = sunk;
            memcpy(limited, tried, sizeof(double) * (size_t)n);
            *end = tried_end;
        }
        if (clear)
            break;
    }
    return 1;
}

/* a foot in the air keeps CLEAR_SHARE of a foot radius off the surfaces it passes, so that it
   is never dragged along them, except near the target it is landing on once its swing has lifted
   it clear; a foot behind a face (inside a solid) goes back out through it. The leg's angles and
   result change only where a pose no faster than MAX_JOINT_STEP leaves the foot farther out, with
   no segment in a surface; returns how far the foot ends off the surfaces (negative: behind a
   face; HUGE_VAL: none within DEEP_SHARE foot radii) */
static double keep_clear(const sc_creature *c, const sc_creature_env *env, int i,
                         const sc_vec3 *parent_pos, const sc_quat *parent_rot, sc_vec3 target,
                         double *angles, sc_ik_result *result)
{
    const sc_leg_sim *sim = &c->legs[i];
    sc_vec3 near, near_normal;
    sc_query_hit side;
    double clear = CLEAR_SHARE * c->foot_radius, deep = DEEP_SHARE * c->foot_radius;
    if (!sc_query_nearest_hit(env->query, result->end, deep, &near, &near_normal, &side))
        return HUGE_VAL;
    /* how far the foot is out of the surface, or into it when behind its face */
    double distance = v3_dist(result->end, near);
    /* a swing lifting off keeps clear from the start, and until it has been clear; later, and a
       search, only away from the target */
    int lifting = sim->state == SC_LEG_SWING && !sim->touched && sim->phase < MIN_SWING_PHASE;
    int grazing = !side.behind && distance < clear &&
                  (lifting || (!sim->cleared && sim->state == SC_LEG_SWING) ||
                   v3_dist(result->end, target) > CLEAR_NEAR * c->foot_radius);
    if (!side.behind && !grazing)
        return distance;
    /* the point off the surface's front, with the joints kept above it */
    sc_vec3 out = out_of_surface(result->end, near, near_normal, &side);
    sc_vec3 off = v3_madd(near, out, clear);
    int n = c->model->legs[i].info.joint_count;
    double retry[SC_MAX_LEG_JOINTS];
    memcpy(retry, angles, sizeof retry);
    sc_ik_def def = sc_default_ik_def();
    def.restarts = 0;
    def.use_floor = 1;
    def.floor_point = near;
    def.floor_normal = out;
    sc_ik_result again;
    sc_ik_solve_leg(c->model, i, parent_pos, parent_rot, c->scale, &off, &def, retry, &again);
    double bounded[SC_MAX_LEG_JOINTS];
    sc_vec3 bounded_end;
    if (rate_limited(c, env, i, parent_pos, parent_rot, retry, &def.floor_point, &def.floor_normal,
                     bounded, &bounded_end)) {
        memcpy(retry, bounded, sizeof(double) * (size_t)n);
        again.end = bounded_end;
    }
    /* taken where the foot ends farther out of the surfaces, with no segment in one */
    sc_vec3 seen, seen_normal, points[SC_MAX_LEG_JOINTS + 1], hit, hit_normal;
    sc_query_hit seen_side;
    int seen_any =
        sc_query_nearest_hit(env->query, again.end, deep, &seen, &seen_normal, &seen_side);
    double gap = seen_any ? v3_dist(seen, again.end) : HUGE_VAL;
    double seen_distance = seen_any && seen_side.behind ? -gap : gap;
    int better = !seen_any || (!seen_side.behind && gap > (side.behind ? 0 : distance)) ||
                 (seen_side.behind && side.behind && gap < distance);
    int count = sc_ik_leg_points(c->model, i, parent_pos, parent_rot, c->scale, retry, points);
    if (better && !segments_enter_surface(c, env, points, count, &hit, &hit_normal)) {
        memcpy(angles, retry, sizeof(double) * (size_t)n);
        result->end = again.end;
        result->error = v3_dist(again.end, target);
        return seen_distance;
    }
    return side.behind ? -distance : distance;
}

/* of leg i's last frame's pose turned within the limit toward each of the two goals (the first
   its target), with its joints above the floor plane, takes into angles and result the one whose
   joints lie least deep behind a face, where that is less deep than the pose in angles (which
   stays while it lies no deeper than SHALLOW_SHARE of a foot radius) */
static void least_deep_pose(const sc_creature *c, const sc_creature_env *env, int i,
                            const sc_vec3 *parent_pos, const sc_quat *parent_rot,
                            const sc_vec3 *goals, const sc_vec3 *floor_point,
                            const sc_vec3 *floor_normal, double *angles, sc_ik_result *result)
{
    double shallow = SHALLOW_SHARE * c->foot_radius;
    double deepest = pose_depth(c, env, i, parent_pos, parent_rot, angles);
    for (int g = 0; g < 2 && deepest > shallow; g++) {
        double tried[SC_MAX_LEG_JOINTS];
        sc_vec3 tried_end;
        int clear;
        bounded_pose(c, env, i, parent_pos, parent_rot, goals[g], floor_point, floor_normal,
                     c->legs[i].previous_angles, tried, &tried_end, &clear);
        double depth = pose_depth(c, env, i, parent_pos, parent_rot, tried);
        if (depth < deepest - 1e-9) {
            deepest = depth;
            memcpy(angles, tried, sizeof(double) * (size_t)c->model->legs[i].info.joint_count);
            result->end = tried_end;
            result->error = v3_dist(tried_end, goals[0]);
        }
    }
}

/* a foot in the air still behind a surface's face (a target out of reach pulled it there, or the
   body carried a leg at its limits in) takes, of its last frame's pose turned within the limit
   toward the target and toward a point off that surface, the one whose leg lies least deep;
   clearance is keep_clear's answer for the foot, so that a foot it found in front of the surface
   nearest it (or no deeper than SHALLOW_SHARE of a foot radius) costs no further query */
static void bring_out(const sc_creature *c, const sc_creature_env *env, int i,
                      const sc_vec3 *parent_pos, const sc_quat *parent_rot, sc_vec3 target,
                      double clearance, double *angles, sc_ik_result *result)
{
    sc_vec3 near, near_normal;
    sc_query_hit side;
    double shallow = SHALLOW_SHARE * c->foot_radius;
    if ((clearance >= -shallow && clearance < HUGE_VAL) ||
        !sc_query_nearest_hit(env->query, result->end, inside_reach(c, i), &near, &near_normal,
                              &side) ||
        !side.behind || v3_dist(near, result->end) <= shallow)
        return;
    sc_vec3 out = out_of_surface(result->end, near, near_normal, &side);
    sc_vec3 goals[2] = {target, v3_madd(near, out, CLEAR_SHARE * c->foot_radius)};
    least_deep_pose(c, env, i, parent_pos, parent_rot, goals, &near, &out, angles, result);
}

/* solves leg's IK for the body at position and rotation from a warm start, with letting_go planted
   legs solved before it about to let go; returns the error */
static double solve_leg(sc_creature *c, const sc_creature_env *env, int i, sc_vec3 position,
                        sc_quat rotation, int letting_go)
{
    const sc_model_leg *leg = &c->model->legs[i];
    sc_vec3 up = quat_rotate(rotation, v3(0, 0, 1));
    sc_vec3 parent_pos;
    sc_quat parent_rot;
    leg_parent(c, i, position, rotation, &parent_pos, &parent_rot);
    sc_vec3 target = foot_of(c, env, i, up);
    /* a foot catching up with its node on a surface comes down onto it from above, never
       dragging along the surface */
    const sc_leg_sim *sim = &c->legs[i];
    if (sim->state == SC_LEG_SWING && sim->touched) {
        double along = v3_len(v3_reject(v3_sub(sim->reached, sim->touch_point), sim->touch_normal));
        double lift = fmin(along, c->model->attributes.legs[i].max_height * c->scale);
        target = v3_madd(sim->touch_point, sim->touch_normal, lift);
    }
    c->legs[i].settling = 0;
    /* a foot in the air is only asked for what the leg can reach; a swinging one also no nearer
       its coxa than FOLD_SHARE of the reach (a foot lifting beside a coxa that the body has
       carried over it is asked out to where the folded leg can put it, not dragged up the face
       behind it) */
    if (c->legs[i].state != SC_LEG_STANCE) {
        sc_vec3 coxa = v3_add(position, quat_rotate(rotation, v3_scale(leg->coxa_body, c->scale)));
        sc_vec3 out = v3_sub(target, coxa);
        double span = v3_len(out);
        double most = RESIST_SHARE * leg->reach * c->scale;
        double least = FOLD_SHARE * leg->reach * c->scale;
        if (span > most)
            target = v3_madd(coxa, v3_norm(out), most);
        else if (c->legs[i].state == SC_LEG_SWING && span < least)
            target = v3_madd(coxa, v3_norm(out), least);
    }
    /* the knees stay above the surface the foot stands on, or is landing on (a swing's node
       resting on the foothold it struck), or else took off from */
    int landing = sim->state == SC_LEG_SWING && sim->touched;
    /* ... and a search's node resting on a surface past the plane of the one it left (the tread
       above the riser it climbed): kept in front of the riser, the leg could not get there */
    if (sim->state == SC_LEG_SEARCH && sim->touched &&
        v3_dot(v3_sub(target, sim->takeoff_point), sim->takeoff_normal) < -c->foot_radius)
        landing = 1;
    sc_ik_def def = sc_default_ik_def();
    def.use_floor = 1;
    def.floor_point = landing                       ? sim->touch_point
                      : sim->state == SC_LEG_STANCE ? sim->contact
                                                    : sim->takeoff_point;
    def.floor_normal = landing                       ? sim->touch_normal
                       : sim->state == SC_LEG_STANCE ? sim->normal
                                                     : sim->takeoff_normal;
    /* a planted leg takes no fresh answer that would turn a joint faster than a leg in the air,
       unless that is the only way it keeps its foot where it stands: where its foot would miss
       the foothold by more than the release distance. One that may not let go (fewer than half
       the feet would stay planted) takes it only where the foot would miss by more than
       HOLD_MISS_SHARE release distances; short of that it keeps the answer nearest its pose */
    if (c->legs[i].state == SC_LEG_STANCE)
        def.max_restart_jump = MAX_JOINT_STEP;
    double start_angles[SC_MAX_LEG_JOINTS];
    /* warm start where the joints are heading: last frame's change carried on */
    double *angles = c->legs[i].angles;
    for (int j = 0; j < leg->info.joint_count; j++) {
        double last = angles[j];
        if (c->legs[i].state != SC_LEG_STANCE)
            angles[j] += angles[j] - c->legs[i].previous_angles[j];
        c->legs[i].previous_angles[j] = last;
    }
    memcpy(start_angles, angles, sizeof start_angles);
    sc_ik_result result;
    sc_ik_solve_leg(c->model, i, &parent_pos, &parent_rot, c->scale, &target, &def, angles,
                    &result);
    int may_release = (anchored_count(c) - letting_go - 1) * 2 >= c->model->leg_count;
    if (c->legs[i].state == SC_LEG_STANCE && result.error > release_distance(c, i)) {
        double jumped[SC_MAX_LEG_JOINTS];
        memcpy(jumped, start_angles, sizeof jumped);
        sc_ik_def any = def;
        any.max_restart_jump = HUGE_VAL;
        sc_ik_result held;
        sc_ik_solve_leg(c->model, i, &parent_pos, &parent_rot, c->scale, &target, &any, jumped,
                        &held);
        int near_enough = !may_release &&
                          result.error <= HOLD_MISS_SHARE * release_distance(c, i) &&
                          largest_turn(c, i, jumped) > MAX_JOINT_STEP;
        if (held.error < result.error && !near_enough) {
            memcpy(angles, jumped, sizeof jumped);
            result = held;
        }
    }
    /* a leg whose segments pass through a surface (a wall beside the foot, an edge under the
       knee) solves again with its joints kept above that surface; a planted one only if its foot
       still holds, and if it does not, the leg counts as one that cannot reach (it steps) */
    int cuts_through = 0;
    {
        sc_vec3 points[SC_MAX_LEG_JOINTS + 1], hit, hit_normal;
        int count =
            sc_ik_result_points(c->model, i, &parent_pos, &parent_rot, c->scale, &result, points);
        if (segments_enter_surface(c, env, points, count, &hit, &hit_normal)) {
            double retry[SC_MAX_LEG_JOINTS];
            memcpy(retry, angles, sizeof retry);
            sc_ik_def around = def;
            around.floor_point = hit;
            around.floor_normal = hit_normal;
            sc_ik_result again;
            sc_ik_solve_leg(c->model, i, &parent_pos, &parent_rot, c->scale, &target, &around,
                            retry, &again);
            count = sc_ik_result_points(c->model, i, &parent_pos, &parent_rot, c->scale, &again,
                                        points);
            int holds = c->legs[i].state != SC_LEG_STANCE ||
                        again.error <= fmax(result.error, release_distance(c, i));
            if (holds && !segments_enter_surface(c, env, points, count, &hit, &hit_normal)) {
                memcpy(angles, retry, sizeof retry);
                result = again;
            } else if (c->legs[i].state == SC_LEG_STANCE) {
                cuts_through = 1;
            } else {
                /* a leg in the air that finds no pose clear of the surface keeps last frame's,
                   if that one is clear */
                const double *before = c->legs[i].previous_angles;
                count = sc_ik_leg_points(c->model, i, &parent_pos, &parent_rot, c->scale, before,
                                         points);
                if (!segments_enter_surface(c, env, points, count, &hit, &hit_normal)) {
                    memcpy(angles, before, sizeof(double) * (size_t)leg->info.joint_count);
                    result.end = points[count - 1];
                    result.error = v3_dist(result.end, target);
                } else {
                    /* ... and if neither is, of the poses turned within the limit from last
                       frame's toward its target and toward its foot lifted off the surface
                       entered, takes the one whose joints lie least deep behind a face (a
                       tarsus wrapped into a table's corner comes back over the edge) */
                    sc_vec3 lifted = v3_madd(result.end, hit_normal,
                                             WRAP_LIFT_SHARE * leg->info.length * c->scale);
                    sc_vec3 goals[2] = {target, lifted};
                    least_deep_pose(c, env, i, &parent_pos, &parent_rot, goals, &hit, &hit_normal,
                                    angles, &result);
                }
            }
        }
    }
    /* no joint turns faster than MAX_JOINT_STEP a frame. A leg in the air lags its target node
       rather than snap. A leg planted before this frame whose answer jumped (it flipped to
       another bend at the edge of its reach) takes the turn it may; where that no longer holds
       its foot it lets go and steps (solve_pose), as long as half the feet stay planted. A leg
       that has just planted settles onto its foothold where it can (not in the first pose,
       which has none to turn from), else takes the pose that holds its foot */
    double limited[SC_MAX_LEG_JOINTS];
    sc_vec3 limited_end;
    int planted = c->legs[i].state == SC_LEG_STANCE;
    if ((!planted || (may_release && !c->legs[i].just_planted)) &&
        rate_limited(c, env, i, &parent_pos, &parent_rot, angles, &def.floor_point,
                     &def.floor_normal, limited, &limited_end)) {
        memcpy(angles, limited, sizeof(double) * (size_t)leg->info.joint_count);
        result.end = limited_end;
        result.error = v3_dist(limited_end, target);
    } else if (planted && c->legs[i].just_planted && c->settled &&
               largest_turn(c, i, angles) > MAX_JOINT_STEP) {
        int clear;
        bounded_pose(c, env, i, &parent_pos, &parent_rot, target, &def.floor_point,
                     &def.floor_normal, c->legs[i].previous_angles, limited, &limited_end, &clear);
        /* short of the foothold by SETTLE_SHARE at most, and on its surface (within the
           release distance of its plane) while the leg is one of the half that must stay
           planted, so that the feet seen planted never fall below half */
        sc_vec3 short_of = v3_sub(limited_end, target);
        int near =
            v3_len(short_of) <= SETTLE_SHARE * c->foot_radius &&
            (may_release || fabs(v3_dot(short_of, def.floor_normal)) <= release_distance(c, i));
        if (clear && near) {
            memcpy(angles, limited, sizeof(double) * (size_t)leg->info.joint_count);
            result.end = limited_end;
            result.error = v3_dist(limited_end, target);
            c->legs[i].settling = 1;
        }
    }
    /* a foot in the air keeps clear of the surfaces it passes, and is never left inside one */
    c->legs[i].clearance = 0;
    if (!planted) {
        double clearance = keep_clear(c, env, i, &parent_pos, &parent_rot, target, angles, &result);
        c->legs[i].clearance = clearance;
        bring_out(c, env, i, &parent_pos, &parent_rot, target, clearance, angles, &result);
    }
    /* a planted leg held only through a surface, or only by turning faster than a leg may while
       it may not let go, holds the body back; so does one that has just planted and could not
       settle onto its foothold within that turn (a hind foot landing on a tread below while
       the body moved on in the frame), rather than snap onto it. One settling, and the first
       pose (which has nothing to turn from), are exempt */
    int exempt = c->legs[i].just_planted && (c->legs[i].settling || !c->settled);
    int too_fast =
        planted && !may_release && !exempt && largest_turn(c, i, angles) > MAX_JOINT_STEP;
    c->legs[i].holds_back = cuts_through || too_fast;
    c->legs[i].unreachable =
        result.error > UNREACHABLE_SHARE * leg->info.length * c->scale || cuts_through;
    c->legs[i].shortfall = v3_sub(target, result.end);
    c->legs[i].reached = result.end;
    c->legs[i].reached_fresh = 1;
    return result.error;
}

/* solve_leg again from the joints the frame started with (start and start_previous), for a body
   moved back or a leg whose state changed since its first solve */
static double solve_leg_again(sc_creature *c, const sc_creature_env *env, int i, sc_vec3 position,
                              sc_quat rotation, int letting_go, const double *start,
                              const double *start_previous)
{
    memcpy(c->legs[i].angles, start, sizeof c->legs[i].angles);
    memcpy(c->legs[i].previous_angles, start_previous, sizeof c->legs[i].previous_angles);
    return solve_leg(c, env, i, position, rotation, letting_go);
}

void sc_creature_solve_pose(sc_creature *c, const sc_creature_env *env)
{
    const sc_model *m = c->model;
    int n = m->leg_count;
    sc_vec3 position;
    sc_quat rotation;
    sc_creature_body(c, env, &position, &rotation);
    double angles[SC_MAX_LEGS][SC_MAX_LEG_JOINTS], previous[SC_MAX_LEGS][SC_MAX_LEG_JOINTS];
    for (int i = 0; i < n; i++) {
        memcpy(angles[i], c->legs[i].angles, sizeof angles[i]);
        memcpy(previous[i], c->legs[i].previous_angles, sizeof previous[i]);
    }
    double error[SC_MAX_LEGS];
    int unholdable = 0, holding_back = 0;
    for (int i = 0; i < n; i++) {
        error[i] = solve_leg(c, env, i, position, rotation, unholdable);
        unholdable += loses_hold(c, i, error[i]);
        holding_back += c->legs[i].holds_back;
    }
    /* limb integrity: a body that moved where planted feet can neither be held nor let go (fewer
       than half would stay planted) goes back to where it stood a frame earlier; so does one that
       a leg holds back (solve_leg), for HOLD_BACK_FRAMES in a row at most: a leg that cannot
       step clear would otherwise hold the body for good */
    int too_many = unholdable > 0 && unholdable > anchored_count(c) - (n + 1) / 2;
    int held = holding_back > 0 && c->held_back < HOLD_BACK_FRAMES;
    c->held_back = held ? c->held_back + 1 : 0;
    /* ... unless another creature pressed on it this frame: where it stood may be where the
       other now is */
    int pressed = sc_physics_take_pressed(env->physics, c->body);
    if ((too_many || held) && c->settled && !pressed) {
        position = c->settled_position;
        rotation = c->settled_rotation;
        sc_physics_set_position(env->physics, c->body, position);
        sc_physics_set_rotation(env->physics, c->body, rotation);
        sc_physics_set_velocity(env->physics, c->body, v3(0, 0, 0));
        sc_physics_set_angular_velocity(env->physics, c->body, v3(0, 0, 0));
        unholdable = 0;
        for (int i = 0; i < n; i++) {
            error[i] =
                solve_leg_again(c, env, i, position, rotation, unholdable, angles[i], previous[i]);
            /* a foot that planted this frame against the body's new place and cannot be held
               from the old one without a snap waits on its foothold instead, as a touched swing:
               as long as half the feet stay planted, and until it has waited WAIT_FRAMES there
               (then it plants with the snap, as a waiting foot does) */
            sc_leg_sim *sim = &c->legs[i];
            if (sim->just_planted && !waited(sim, env, WAIT_FRAMES) &&
                largest_turn(c, i, sim->angles) > MAX_JOINT_STEP &&
                (anchored_count(c) - 1) * 2 >= n) {
                unplant(c, env, i);
                error[i] = solve_leg_again(c, env, i, position, rotation, unholdable, angles[i],
                                           previous[i]);
            }
            unholdable += loses_hold(c, i, error[i]);
        }
    }
    c->settled = 1;
    c->settled_position = position;
    c->settled_rotation = rotation;
    for (int i = 0; i < n; i++) {
        const sc_model_leg *leg = &m->legs[i];
        /* limb integrity: a planted foot the leg can no longer hold lets go where it is and
           steps again rather than slide, as long as half the feet stay planted (one settling
           onto its foothold is not let go) */
        if (loses_hold(c, i, error[i]) && (anchored_count(c) - 1) * 2 >= n) {
            sc_vec3 end = in_view_of_coxa(c, env, i, position, rotation,
                                          v3_sub(c->legs[i].contact, c->legs[i].shortfall));
            sc_physics_set_position(env->physics, c->legs[i].body,
                                    v3_madd(end, c->legs[i].normal, c->foot_radius));
            c->legs[i].contact = end;
            start_stride(c, env, i, position, rotation,
                         m->attributes.init_duration * c->time_scale);
            /* this frame's pose is the swing's, kept clear of the surfaces, not the failed
               stance's (which may press the foot into the surface it could not hold) */
            solve_leg_again(c, env, i, position, rotation, 0, angles[i], previous[i]);
        }
        /* a leg settling onto its foothold goes on settling until its foot holds */
        int settles = c->legs[i].state == SC_LEG_STANCE && c->legs[i].settling &&
                      error[i] > release_distance(c, i) && c->legs[i].just_planted < SETTLE_FRAMES;
        c->legs[i].just_planted = settles ? c->legs[i].just_planted + 1 : 0;
        if (c->legs[i].state != SC_LEG_STANCE &&
            c->legs[i].clearance >= LIFT_SHARE * c->foot_radius)
            c->legs[i].cleared = 1;
        for (int j = 0; j < leg->info.joint_count; j++) {
            sc_quat q = quat_axis_angle(leg->joints[j].axis_bone, c->legs[i].angles[j]);
            double *out = c->bone_rotations + 4 * leg->joints[j].bone;
            out[0] = q.w, out[1] = q.x, out[2] = q.y, out[3] = q.z;
        }
    }
}
