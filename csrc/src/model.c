/* Model compilation: skeleton + attributes -> legs, body frame, joint axes and limits (paper §4).
 */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "error.h"
#include "model_internal.h"
#include "vecmath.h"

sc_model_def sc_default_model_def(void)
{
    sc_model_def def;
    memset(&def, 0, sizeof def);
    return def;
}

/* deep copy of a skeleton into dst (bones and names) */
static sc_status copy_skeleton(const sc_skeleton *src, sc_skeleton *dst)
{
    memset(dst, 0, sizeof *dst);
    dst->bones = calloc((size_t)src->bone_count, sizeof(sc_bone));
    if (!dst->bones)
        return SC_ERR_NOMEM;
    dst->bone_count = src->bone_count;
    dst->animation_count = src->animation_count;
    for (int i = 0; i < src->bone_count; i++) {
        dst->bones[i] = src->bones[i];
        size_t len = strlen(src->bones[i].name);
        dst->bones[i].name = malloc(len + 1);
        if (!dst->bones[i].name)
            return SC_ERR_NOMEM;
        memcpy(dst->bones[i].name, src->bones[i].name, len + 1);
    }
    return SC_OK;
}

void sc_model_free(sc_model *model)
{
    if (!model)
        return;
    for (int i = 0; i < model->skeleton.bone_count; i++)
        free(model->skeleton.bones[i].name);
    free(model->skeleton.bones);
    free(model->order);
    free(model->rest_world_pos);
    free(model->rest_world_rot);
    free(model);
}

/* sorts bones parents-first and fills rest world transforms; fails on cycles or several roots */
static sc_status compute_rest_world(sc_model *m, char *err, size_t err_len)
{
    const sc_skeleton *s = &m->skeleton;
    int n = s->bone_count;
    m->order = malloc(sizeof(int) * (size_t)n);
    m->rest_world_pos = malloc(sizeof(sc_vec3) * (size_t)n);
    m->rest_world_rot = malloc(sizeof(sc_quat) * (size_t)n);
    char *done = calloc((size_t)n, 1);
    if (!m->order || !m->rest_world_pos || !m->rest_world_rot || !done) {
        free(done);
        return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory compiling the model");
    }
    int roots = 0;
    m->root = -1;
    for (int i = 0; i < n; i++) {
        if (s->bones[i].parent < 0) {
            roots++;
            m->root = i;
        } else if (s->bones[i].parent >= n) {
            free(done);
            return sc_fail(SC_ERR_INVALID, err, err_len,
                           "bone \"%s\": parent index %d out of range", s->bones[i].name,
                           s->bones[i].parent);
        }
    }
    if (roots != 1) {
        free(done);
        return sc_fail(SC_ERR_INVALID, err, err_len,
                       "skeleton has %d root bones; a creature needs exactly one (the body)",
                       roots);
    }
    /* repeated passes place every bone whose parent is placed; n passes at most */
    int placed = 0;
    for (int pass = 0; pass < n && placed < n; pass++) {
        for (int i = 0; i < n; i++) {
            if (done[i])
                continue;
            int p = s->bones[i].parent;
            if (p >= 0 && !done[p])
                continue;
            sc_quat local_rot = quat_normalize(s->bones[i].rotation);
            if (p < 0) {
                m->rest_world_pos[i] = s->bones[i].position;
                m->rest_world_rot[i] = local_rot;
            } else {
                m->rest_world_pos[i] = v3_add(
                    m->rest_world_pos[p], quat_rotate(m->rest_world_rot[p], s->bones[i].position));
                m->rest_world_rot[i] = quat_normalize(quat_mul(m->rest_world_rot[p], local_rot));
            }
            done[i] = 1;
            m->order[placed++] = i;
        }
    }
    free(done);
    if (placed < n)
        return sc_fail(SC_ERR_INVALID, err, err_len, "skeleton hierarchy has a cycle");
    return SC_OK;
}

static int child_count(const sc_skeleton *s, int bone, int *only_child)
{
    int count = 0;
    for (int i = 0; i < s->bone_count; i++) {
        if (s->bones[i].parent == bone) {
            if (count == 0 && only_child)
                *only_child = i;
            count++;
        }
    }
    return count;
}

/* follows single children from first to a leaf; fills chain, returns its length or -1 */
static int follow_chain(const sc_skeleton *s, int first, int *chain, int max)
{
    int length = 0, bone = first;
    for (;;) {
        if (length >= max)
            return -1;
        chain[length++] = bone;
        int next = -1;
        int count = child_count(s, bone, &next);
        if (count == 0)
            return length;
        if (count > 1)
            return -1;
        bone = next;
    }
}

/* parses a leg prefix "L1_" / "R3_" at the start of a bone name; returns 1 on a match */
static int leg_prefix(const char *name, char *side, int *number)
{
    if ((name[0] == 'L' || name[0] == 'R') && isdigit((unsigned char)name[1]) && name[2] == '_') {
        *side = name[0];
        *number = name[1] - '0';
        return 1;
    }
    return 0;
}

typedef struct leg_candidate {
    int chain[SC_MAX_LEG_JOINTS + 1];
    int length;
    double rest_length;
    char side;
    int number;
} leg_candidate;

static double chain_rest_length(const sc_model *m, const int *chain, int length)
{
    double total = 0;
    for (int i = 1; i < length; i++)
        total += v3_len(m->skeleton.bones[chain[i]].position);
    return total;
}

/* legs by the naming convention of rigs/README.md: the topmost bone named Xn_* starts a chain */
static int detect_by_naming(const sc_model *m, leg_candidate *out, int max, char *found,
                            size_t found_len)
{
    const sc_skeleton *s = &m->skeleton;
    int count = 0;
    size_t used = 0;
    found[0] = 0;
    for (int i = 0; i < s->bone_count; i++) {
        char side, parent_side;
        int number, parent_number;
        if (!leg_prefix(s->bones[i].name, &side, &number))
            continue;
        int p = s->bones[i].parent;
        if (p >= 0 && leg_prefix(s->bones[p].name, &parent_side, &parent_number) &&
            parent_side == side && parent_number == number)
            continue;
        if (count >= max)
            return -1;
        leg_candidate *c = &out[count];
        c->length = follow_chain(s, i, c->chain, SC_MAX_LEG_JOINTS + 1);
        c->side = side;
        c->number = number;
        used += (size_t)snprintf(found + used, used < found_len ? found_len - used : 0, "%s%c%d",
                                 count ? ", " : "", side, number);
        if (used >= found_len)
            used = found_len - 1;
        count++;
    }
    return count;
}

/* legs from geometry alone: leaf-ended chains of 3+ bones branching off the body */
static int detect_by_geometry(const sc_model *m, leg_candidate *out, int max)
{
    const sc_skeleton *s = &m->skeleton;
    int count = 0;
    for (int i = 0; i < s->bone_count; i++) {
        int p = s->bones[i].parent;
        if (p < 0 || child_count(s, p, NULL) < 2)
            continue;
        leg_candidate c;
        c.length = follow_chain(s, i, c.chain, SC_MAX_LEG_JOINTS + 1);
        if (c.length < 3)
            continue;
        c.rest_length = chain_rest_length(m, c.chain, c.length);
        c.side = '?';
        c.number = 0;
        /* keep the longest max chains */
        if (count < max) {
            out[count++] = c;
        } else {
            int shortest = 0;
            for (int k = 1; k < count; k++)
                if (out[k].rest_length < out[shortest].rest_length)
                    shortest = k;
            if (c.rest_length > out[shortest].rest_length)
                out[shortest] = c;
        }
    }
    return count;
}

static int find_bone(const sc_skeleton *s, const char *name)
{
    for (int i = 0; i < s->bone_count; i++)
        if (strcmp(s->bones[i].name, name) == 0)
            return i;
    return -1;
}

/* bone's direction at rest: toward its first child, or from its parent for a leaf */
static sc_vec3 bone_direction(const sc_model *m, int bone)
{
    int child = -1;
    if (child_count(&m->skeleton, bone, &child) > 0)
        return v3_norm(v3_sub(m->rest_world_pos[child], m->rest_world_pos[bone]));
    int parent = m->skeleton.bones[bone].parent;
    if (parent < 0)
        return v3(0, 0, 0);
    return v3_norm(v3_sub(m->rest_world_pos[bone], m->rest_world_pos[parent]));
}

/* unit normal of the plane that best fits points (smallest principal axis), 0 if degenerate */
static int fit_normal(const sc_vec3 *points, int count, sc_vec3 *normal)
{
    sc_vec3 mean = v3(0, 0, 0);
    for (int i = 0; i < count; i++)
        mean = v3_add(mean, points[i]);
    mean = v3_scale(mean, 1.0 / count);
    double c[3][3] = {{0}};
    for (int i = 0; i < count; i++) {
        sc_vec3 d = v3_sub(points[i], mean);
        double v[3] = {d.x, d.y, d.z};
        for (int r = 0; r < 3; r++)
            for (int k = 0; k < 3; k++)
                c[r][k] += v[r] * v[k];
    }
    /* power iteration on trace(C) I - C, whose largest eigenvector is C's smallest */
    double trace = c[0][0] + c[1][1] + c[2][2];
    if (!(trace > 0))
        return 0;
    sc_vec3 n = v3(0.31, 0.52, 0.79);
    for (int it = 0; it < 200; it++) {
        double v[3] = {n.x, n.y, n.z}, w[3];
        for (int r = 0; r < 3; r++)
            w[r] = trace * v[r] - (c[r][0] * v[0] + c[r][1] * v[1] + c[r][2] * v[2]);
        n = v3_norm(v3(w[0], w[1], w[2]));
    }
    *normal = n;
    return v3_len(n) > 0.5;
}

/* forward from the rig: a head bone points forward, an abdomen bone backward */
static int detect_forward(const sc_model *m, const leg_candidate *legs, int leg_count, sc_vec3 up,
                          sc_vec3 *forward)
{
    const sc_skeleton *s = &m->skeleton;
    int head = find_bone(s, "head");
    int abdomen = find_bone(s, "abdomen");
    sc_vec3 dir = v3(0, 0, 0);
    if (head >= 0)
        dir = v3_reject(bone_direction(m, head), up);
    if (v3_len(dir) < 1e-6 && abdomen >= 0)
        dir = v3_reject(v3_scale(bone_direction(m, abdomen), -1), up);
    if (v3_len(dir) < 1e-6) {
        /* geometry: the longest body chain that is not a leg is the abdomen, behind */
        double best = 0;
        for (int i = 0; i < s->bone_count; i++) {
            int is_leg = 0;
            for (int l = 0; l < leg_count && !is_leg; l++)
                for (int k = 0; k < legs[l].length; k++)
                    if (legs[l].chain[k] == i)
                        is_leg = 1;
            if (is_leg || i == m->root)
                continue;
            double d = v3_dist(m->rest_world_pos[i], m->rest_world_pos[m->root]);
            if (d > best) {
                best = d;
                dir = v3_sub(m->rest_world_pos[m->root], m->rest_world_pos[i]);
            }
        }
    }
    dir = v3_reject(dir, up);
    if (v3_len(dir) < 1e-9)
        return 0;
    *forward = v3_norm(dir);
    return 1;
}

/* rotation angle of q about unit axis a, measured as the twist */
static double twist(sc_quat q, sc_vec3 a)
{
    return quat_twist_angle(q, a);
}

static sc_status compile_legs(sc_model *m, leg_candidate *cands, int count, char *err,
                              size_t err_len)
{
    const sc_attributes *a = &m->attributes;
    int per_side = count / 2;
    sc_quat body_inv = quat_conj(m->body_rotation);
    for (int c = 0; c < count; c++) {
        leg_candidate *cand = &cands[c];
        int side = cand->side == 'L' ? 0 : 1;
        int index = side * per_side + (cand->number - 1);
        sc_model_leg *leg = &m->legs[index];
        int joints = cand->length - 1;
        if (joints < 1 || joints > SC_MAX_LEG_JOINTS)
            return sc_fail(SC_ERR_INVALID, err, err_len,
                           "leg %c%d (bone \"%s\"): %d jointed bones; 1..%d supported", cand->side,
                           cand->number, m->skeleton.bones[cand->chain[0]].name, joints,
                           SC_MAX_LEG_JOINTS);
        const sc_leg_attr *leg_attr = &a->legs[index];
        if (leg_attr->joint_count != joints)
            return sc_fail(SC_ERR_INVALID, err, err_len,
                           "leg %s: the rig has %d joints (%s..%s) but the attributes give %d",
                           leg_attr->name, joints, m->skeleton.bones[cand->chain[0]].name,
                           m->skeleton.bones[cand->chain[joints - 1]].name, leg_attr->joint_count);
        memset(leg, 0, sizeof *leg);
        snprintf(leg->info.name, sizeof leg->info.name, "%s", leg_attr->name);
        leg->info.joint_count = joints;
        leg->side = side;
        leg->rank = cand->number - 1;
        leg->parent_bone = m->skeleton.bones[cand->chain[0]].parent;
        for (int k = 0; k < cand->length; k++) {
            leg->info.bones[k] = cand->chain[k];
            leg->offsets[k] = m->skeleton.bones[cand->chain[k]].position;
            leg->rest_local[k] = quat_normalize(m->skeleton.bones[cand->chain[k]].rotation);
        }
        leg->info.length = chain_rest_length(m, cand->chain, cand->length);
        int foot = cand->chain[cand->length - 1];
        sc_vec3 coxa_pos = m->rest_world_pos[cand->chain[0]];
        sc_vec3 foot_pos = m->rest_world_pos[foot];
        leg->coxa_body = quat_rotate(body_inv, v3_sub(coxa_pos, m->frame.origin));
        leg->rest_foot_body = quat_rotate(body_inv, v3_sub(foot_pos, m->frame.origin));
        leg->info.rest_foot = leg->rest_foot_body;
        leg->reach = leg->info.length;
        /* the leg frame: x outward along the leg, z up, y = z x x */
        sc_vec3 outward = v3_norm_or(v3_reject(v3_sub(foot_pos, coxa_pos), m->frame.up),
                                     side == 0 ? m->frame.left : v3_scale(m->frame.left, -1));
        sc_vec3 leg_y = v3_cross(m->frame.up, outward);
        for (int j = 0; j < joints; j++) {
            const sc_joint_attr *ja = &leg_attr->joints[j];
            sc_model_joint *mj = &leg->joints[j];
            int bone = cand->chain[j];
            int parent = m->skeleton.bones[bone].parent;
            sc_vec3 axis_world =
                v3_norm(v3_add(v3_add(v3_scale(outward, ja->axis.x), v3_scale(leg_y, ja->axis.y)),
                               v3_scale(m->frame.up, ja->axis.z)));
            mj->bone = bone;
            mj->axis_parent = quat_rotate(quat_conj(m->rest_world_rot[parent]), axis_world);
            mj->axis_bone = quat_rotate(quat_conj(leg->rest_local[j]), mj->axis_parent);
            mj->rest = twist(leg->rest_local[j], mj->axis_parent);
            mj->lower = ja->limit_min * SC_PI / 180.0;
            mj->upper = ja->limit_max * SC_PI / 180.0;
            mj->stiffness = ja->stiffness;
            mj->inv_stiffness = 1.0 / ja->stiffness;
            sc_vec3 b = mj->axis_bone;
            mj->rest_axis = quat_mul(leg->rest_local[j], quat(0, b.x, b.y, b.z));
        }
    }
    return SC_OK;
}

/* box hull of the body in the body frame from non-leg bones and coxa bases */
static void compute_hull(sc_model *m)
{
    sc_quat body_inv = quat_conj(m->body_rotation);
    sc_vec3 lo = v3(1e30, 1e30, 1e30), hi = v3(-1e30, -1e30, -1e30);
    for (int i = 0; i < m->skeleton.bone_count; i++) {
        int is_leg_bone = 0;
        for (int l = 0; l < m->leg_count && !is_leg_bone; l++)
            for (int k = 1; k <= m->legs[l].info.joint_count; k++)
                if (m->legs[l].info.bones[k] == i)
                    is_leg_bone = 1;
        if (is_leg_bone)
            continue;
        sc_vec3 p = quat_rotate(body_inv, v3_sub(m->rest_world_pos[i], m->frame.origin));
        lo = v3(fmin(lo.x, p.x), fmin(lo.y, p.y), fmin(lo.z, p.z));
        hi = v3(fmax(hi.x, p.x), fmax(hi.y, p.y), fmax(hi.z, p.z));
    }
    /* give the body thickness: half its width above and below the bone line */
    double width = hi.y - lo.y;
    double length = hi.x - lo.x;
    double half_height = 0.25 * fmax(width, 0.3 * length);
    double mid_z = 0.5 * (lo.z + hi.z);
    lo.z = mid_z - half_height;
    hi.z = mid_z + half_height;
    /* keep the hull's underside above the feet, so standing never touches the ground */
    double floor_z = -0.6 * m->rest_elevation;
    if (lo.z < floor_z)
        lo.z = floor_z;
    /* ODE needs the body origin inside its hull */
    lo = v3(fmin(lo.x, -1e-4), fmin(lo.y, -1e-4), fmin(lo.z, -1e-4));
    hi = v3(fmax(hi.x, 1e-4), fmax(hi.y, 1e-4), fmax(hi.z, 1e-4));
    m->hull_count = 8;
    for (int k = 0; k < 8; k++)
        m->hull[k] = v3(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z);
}

sc_status sc_model_compile(const sc_skeleton *skeleton, const sc_attributes *attributes,
                           const sc_model_def *def, sc_model **out, char *err, size_t err_len)
{
    if (!skeleton || !attributes || !out)
        return sc_fail(SC_ERR_INVALID, err, err_len,
                       "model: skeleton, attributes and out are required");
    sc_status st = sc_attributes_validate(attributes, err, err_len);
    if (st != SC_OK)
        return st;
    sc_model_def defaults = sc_default_model_def();
    if (!def)
        def = &defaults;
    sc_model *m = calloc(1, sizeof *m);
    if (!m)
        return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory compiling the model");
    m->attributes = *attributes;
    m->leg_count = attributes->leg_count;
    if (copy_skeleton(skeleton, &m->skeleton) != SC_OK) {
        sc_model_free(m);
        return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory compiling the model");
    }
    st = compute_rest_world(m, err, err_len);
    if (st != SC_OK) {
        sc_model_free(m);
        return st;
    }

    /* legs: explicit mapping, else the naming convention, else geometry */
    leg_candidate cands[SC_MAX_LEGS * 2];
    int count = 0, explicit_count = 0;
    char found[256] = "";
    for (int i = 0; i < SC_MAX_LEGS; i++)
        explicit_count += def->leg_roots[i] != NULL;
    if (explicit_count) {
        m->detection = SC_DETECT_EXPLICIT;
        int per_side = m->leg_count / 2;
        for (int i = 0; i < m->leg_count; i++) {
            int bone = def->leg_roots[i] ? find_bone(&m->skeleton, def->leg_roots[i]) : -1;
            if (bone < 0) {
                sc_fail(SC_ERR_INVALID, err, err_len, "leg mapping: leg %d: no bone named \"%s\"",
                        i, def->leg_roots[i] ? def->leg_roots[i] : "(none)");
                sc_model_free(m);
                return SC_ERR_INVALID;
            }
            cands[count].length =
                follow_chain(&m->skeleton, bone, cands[count].chain, SC_MAX_LEG_JOINTS + 1);
            cands[count].side = i < per_side ? 'L' : 'R';
            cands[count].number = i % per_side + 1;
            count++;
        }
    } else {
        m->detection = SC_DETECT_NAMING;
        count = detect_by_naming(m, cands, SC_MAX_LEGS * 2, found, sizeof found);
        if (count <= 0) {
            m->detection = SC_DETECT_GEOMETRY;
            count = detect_by_geometry(m, cands, m->leg_count);
        }
    }
    if (count != m->leg_count) {
        sc_fail(SC_ERR_INVALID, err, err_len,
                "found %d legs (%s) but the attributes are for %d legs", count < 0 ? 0 : count,
                m->detection == SC_DETECT_NAMING && found[0] ? found : "by geometry", m->leg_count);
        sc_model_free(m);
        return SC_ERR_INVALID;
    }
    for (int i = 0; i < count; i++) {
        if (cands[i].length < 2) {
            sc_fail(
                SC_ERR_INVALID, err, err_len,
                "leg starting at bone \"%s\" has no end effector (it must end in one leaf bone)",
                m->skeleton.bones[cands[i].chain[0]].name);
            sc_model_free(m);
            return SC_ERR_INVALID;
        }
    }

    /* up: given, or the normal of the plane the rest feet stand on, pointing at the body */
    sc_vec3 root_pos = m->rest_world_pos[m->root];
    sc_vec3 feet = v3(0, 0, 0), foot_points[SC_MAX_LEGS];
    for (int i = 0; i < count; i++) {
        foot_points[i] = m->rest_world_pos[cands[i].chain[cands[i].length - 1]];
        feet = v3_add(feet, foot_points[i]);
    }
    feet = v3_scale(feet, 1.0 / count);
    sc_vec3 up;
    if (v3_len(def->up) > 0) {
        up = v3_norm(def->up);
    } else if (fit_normal(foot_points, count, &up)) {
        if (v3_dot(up, v3_sub(root_pos, feet)) < 0)
            up = v3_scale(up, -1);
    } else {
        up = v3(0, 0, 0);
    }
    if (v3_len(up) < 0.5 || v3_dot(up, v3_sub(root_pos, feet)) <= 0) {
        sc_fail(SC_ERR_INVALID, err, err_len,
                "cannot tell the creature's up axis: the feet are not below the body; give it "
                "explicitly");
        sc_model_free(m);
        return SC_ERR_INVALID;
    }
    sc_vec3 forward;
    if (v3_len(def->forward) > 0) {
        forward = v3_norm(v3_reject(def->forward, up));
    } else if (!detect_forward(m, cands, count, up, &forward)) {
        sc_fail(SC_ERR_INVALID, err, err_len,
                "cannot tell the creature's forward axis: no \"head\" or \"abdomen\" bone and no "
                "body chain behind the legs; give it explicitly");
        sc_model_free(m);
        return SC_ERR_INVALID;
    }
    if (v3_len(forward) < 0.5) {
        sc_fail(SC_ERR_INVALID, err, err_len, "forward axis is parallel to the up axis");
        sc_model_free(m);
        return SC_ERR_INVALID;
    }
    m->frame.origin = root_pos;
    m->frame.up = up;
    m->frame.forward = forward;
    m->frame.left = v3_cross(up, forward);
    m->body_rotation = quat_from_axes(m->frame.forward, m->frame.left, m->frame.up);
    m->root_in_body =
        quat_normalize(quat_mul(quat_conj(m->body_rotation), m->rest_world_rot[m->root]));
    m->rest_elevation = v3_dot(v3_sub(root_pos, feet), up);

    /* geometry-detected legs get sides from the body frame and ranks front to back */
    if (m->detection == SC_DETECT_GEOMETRY) {
        int left = 0;
        for (int i = 0; i < count; i++) {
            sc_vec3 rel = v3_sub(m->rest_world_pos[cands[i].chain[0]], root_pos);
            cands[i].side = v3_dot(rel, m->frame.left) > 0 ? 'L' : 'R';
            left += cands[i].side == 'L';
        }
        if (left * 2 != count) {
            sc_fail(SC_ERR_INVALID, err, err_len,
                    "legs found by geometry: %d on the left and %d on the right; need pairs", left,
                    count - left);
            sc_model_free(m);
            return SC_ERR_INVALID;
        }
        for (int i = 0; i < count; i++) {
            int rank = 1;
            double fi = v3_dot(m->rest_world_pos[cands[i].chain[0]], m->frame.forward);
            for (int k = 0; k < count; k++) {
                double fk = v3_dot(m->rest_world_pos[cands[k].chain[0]], m->frame.forward);
                if (k != i && cands[k].side == cands[i].side && (fk > fi || (fk == fi && k < i)))
                    rank++;
            }
            cands[i].number = rank;
        }
    }
    /* every leg name exactly once */
    int per_side = count / 2;
    unsigned seen = 0;
    for (int i = 0; i < count; i++) {
        int index = (cands[i].side == 'L' ? 0 : per_side) + cands[i].number - 1;
        if (cands[i].number < 1 || cands[i].number > per_side || (seen & (1u << index))) {
            sc_fail(SC_ERR_INVALID, err, err_len, "legs found (%s) are not L1..L%d and R1..R%d",
                    found[0] ? found : "by geometry", per_side, per_side);
            sc_model_free(m);
            return SC_ERR_INVALID;
        }
        seen |= 1u << index;
    }
    st = compile_legs(m, cands, count, err, err_len);
    if (st != SC_OK) {
        sc_model_free(m);
        return st;
    }
    compute_hull(m);
    *out = m;
    return SC_OK;
}

int sc_model_bone_count(const sc_model *model)
{
    return model->skeleton.bone_count;
}
int sc_model_leg_count(const sc_model *model)
{
    return model->leg_count;
}
int sc_model_root_bone(const sc_model *model)
{
    return model->root;
}
sc_leg_detection sc_model_leg_detection(const sc_model *model)
{
    return model->detection;
}
const sc_skeleton *sc_model_skeleton(const sc_model *model)
{
    return &model->skeleton;
}
const sc_attributes *sc_model_attributes(const sc_model *model)
{
    return &model->attributes;
}
sc_body_frame sc_model_body_frame(const sc_model *model)
{
    return model->frame;
}

void sc_model_body_hull(const sc_model *model, double corners[24])
{
    /* the hull is kept in the body frame; the root bone's frame is root_in_body from it */
    sc_quat to_root = quat_conj(model->root_in_body);
    for (int k = 0; k < 8; k++) {
        sc_vec3 c = quat_rotate(to_root, model->hull[k]);
        corners[3 * k] = c.x, corners[3 * k + 1] = c.y, corners[3 * k + 2] = c.z;
    }
}

sc_status sc_model_leg_info(const sc_model *model, int leg, sc_leg_info *out)
{
    if (leg < 0 || leg >= model->leg_count)
        return SC_ERR_INVALID;
    *out = model->legs[leg].info;
    return SC_OK;
}

sc_status sc_model_joint_info(const sc_model *model, int leg, int joint, sc_joint_info *out)
{
    if (leg < 0 || leg >= model->leg_count || joint < 0 ||
        joint >= model->legs[leg].info.joint_count)
        return SC_ERR_INVALID;
    const sc_model_joint *j = &model->legs[leg].joints[joint];
    out->bone = j->bone;
    out->axis = j->axis_parent;
    out->rest_deg = j->rest * 180.0 / SC_PI;
    out->min_deg = (j->rest + j->lower) * 180.0 / SC_PI;
    out->max_deg = (j->rest + j->upper) * 180.0 / SC_PI;
    out->stiffness = j->stiffness;
    return SC_OK;
}

void sc_model_forward_kinematics(const sc_model *model, const sc_vec3 *root_position,
                                 const sc_quat *root_rotation, double scale,
                                 const double *bone_rotations, double *out_positions)
{
    const sc_skeleton *s = &model->skeleton;
    /* world rotations are kept in a small stack buffer per call when possible */
    sc_quat stack_rot[128];
    sc_quat *rot =
        s->bone_count <= 128 ? stack_rot : malloc(sizeof(sc_quat) * (size_t)s->bone_count);
    if (!rot)
        return;
    for (int k = 0; k < s->bone_count; k++) {
        int b = model->order[k];
        const double *d = bone_rotations + 4 * b;
        sc_quat delta = quat_normalize(quat(d[0], d[1], d[2], d[3]));
        sc_vec3 pos;
        int p = s->bones[b].parent;
        if (p < 0) {
            pos = *root_position;
            rot[b] = *root_rotation;
        } else {
            sc_vec3 pp =
                v3(out_positions[3 * p], out_positions[3 * p + 1], out_positions[3 * p + 2]);
            pos = v3_add(pp, quat_rotate(rot[p], v3_scale(s->bones[b].position, scale)));
            rot[b] = quat_mul(rot[p], quat_mul(quat_normalize(s->bones[b].rotation), delta));
        }
        out_positions[3 * b] = pos.x;
        out_positions[3 * b + 1] = pos.y;
        out_positions[3 * b + 2] = pos.z;
    }
    if (rot != stack_rot)
        free(rot);
}
