/* Embree 3 adapter: the only file that includes Embree; BVH ray casts and nearest-point queries. */
#include <embree3/rtcore.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "error.h"
#include "query.h"
#include "vecmath.h"

#define QUERY_MAX_MESHES 1024

typedef struct query_mesh {
    const float *vertices;     /* owned by the Embree geometry, 3 floats per vertex */
    const unsigned *triangles; /* owned by the Embree geometry, 3 indices per triangle */
} query_mesh;

/* a prop: its shape in its own frame (a scene of its own), instanced in the props scene */
typedef struct query_prop {
    RTCScene scene;
    RTCGeometry instance;
    query_mesh mesh;
    sc_vec3 position; /* the instance's frame in world */
    sc_quat rotation;
    double radius; /* farthest vertex from the frame's origin */
} query_prop;

struct sc_query {
    RTCDevice device;
    RTCScene scene; /* the static environment */
    int committed;
    int triangle_count;
    int mesh_count;
    query_mesh meshes[QUERY_MAX_MESHES];
    /* props: one instance each in a second top-level scene, re-committed when they move, so the
       static scene's BVH is never rebuilt */
    RTCScene props_scene;
    int prop_capacity;
    int prop_count;
    query_prop *props;
    int props_dirty; /* a prop moved since the last commit of the props scene */
};

/* the device's last error as text */
static const char *device_error(RTCDevice device)
{
    switch (rtcGetDeviceError(device)) {
    case RTC_ERROR_NONE:
        return "no error";
    case RTC_ERROR_INVALID_ARGUMENT:
        return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
        return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
        return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
        return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
        return "cancelled";
    default:
        return "unknown error";
    }
}

sc_status sc_query_create(sc_query **out, char *err, size_t err_len)
{
    sc_query *q = calloc(1, sizeof *q);
    if (!q)
        return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory creating the query scene");
    /* one thread keeps builds deterministic and leaves the host's cores alone; Embree's kernels
       round differently per instruction set, so a take baked on an AVX-512 machine would differ
       from the same take on an AVX2 one: AVX2 at most gives the same bits on both */
    q->device = rtcNewDevice("threads=1,max_isa=avx2");
    if (!q->device) {
        free(q);
        return sc_fail(SC_ERR_ENGINE, err, err_len, "Embree: cannot create a device");
    }
    q->scene = rtcNewScene(q->device);
    rtcSetSceneBuildQuality(q->scene, RTC_BUILD_QUALITY_HIGH);
    rtcSetSceneFlags(q->scene, RTC_SCENE_FLAG_NONE);
    *out = q;
    return SC_OK;
}

/* a triangle geometry with copies of the arrays, attached to scene; NULL on an Embree error */
static RTCGeometry new_triangles(RTCDevice device, const double *positions, int vertex_count,
                                 const int32_t *triangles, int triangle_count, query_mesh *mesh)
{
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    float *v = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                       3 * sizeof(float), (size_t)vertex_count);
    unsigned *t = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                          3 * sizeof(unsigned), (size_t)triangle_count);
    if (!v || !t) {
        rtcReleaseGeometry(geom);
        return NULL;
    }
    for (int i = 0; i < 3 * vertex_count; i++)
        v[i] = (float)positions[i];
    for (int i = 0; i < 3 * triangle_count; i++)
        t[i] = (unsigned)triangles[i];
    rtcCommitGeometry(geom);
    mesh->vertices = v;
    mesh->triangles = t;
    return geom;
}

sc_status sc_query_add_mesh(sc_query *q, const double *positions, int vertex_count,
                            const int32_t *triangles, int triangle_count, char *err, size_t err_len)
{
    if (q->committed)
        return sc_fail(SC_ERR_STATE, err, err_len, "mesh added after commit");
    if (q->mesh_count >= QUERY_MAX_MESHES)
        return sc_fail(SC_ERR_INVALID, err, err_len, "more than %d environment meshes",
                       QUERY_MAX_MESHES);
    query_mesh mesh;
    RTCGeometry geom =
        new_triangles(q->device, positions, vertex_count, triangles, triangle_count, &mesh);
    if (!geom)
        return sc_fail(SC_ERR_ENGINE, err, err_len, "Embree: %s", device_error(q->device));
    unsigned id = rtcAttachGeometry(q->scene, geom);
    rtcReleaseGeometry(geom);
    if (id != (unsigned)q->mesh_count)
        return sc_fail(SC_ERR_ENGINE, err, err_len, "Embree: unexpected geometry id %u", id);
    q->meshes[q->mesh_count] = mesh;
    q->mesh_count++;
    q->triangle_count += triangle_count;
    return SC_OK;
}

int sc_query_mesh_count(const sc_query *q)
{
    return q->mesh_count;
}

int sc_query_prop_count(const sc_query *q)
{
    return q->prop_count;
}

/* writes the instance transform of a prop (3x4, column major) */
static void set_instance_transform(query_prop *prop)
{
    sc_vec3 x = quat_rotate(prop->rotation, v3(1, 0, 0));
    sc_vec3 y = quat_rotate(prop->rotation, v3(0, 1, 0));
    sc_vec3 z = quat_rotate(prop->rotation, v3(0, 0, 1));
    float m[12] = {(float)x.x,
                   (float)x.y,
                   (float)x.z,
                   (float)y.x,
                   (float)y.y,
                   (float)y.z,
                   (float)z.x,
                   (float)z.y,
                   (float)z.z,
                   (float)prop->position.x,
                   (float)prop->position.y,
                   (float)prop->position.z};
    rtcSetGeometryTransform(prop->instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, m);
    rtcCommitGeometry(prop->instance);
}

sc_status sc_query_add_prop(sc_query *q, const double *positions, int vertex_count,
                            const int32_t *triangles, int triangle_count, sc_vec3 position,
                            sc_quat rotation, int capacity, int *out_id, char *err, size_t err_len)
{
    if (q->committed)
        return sc_fail(SC_ERR_STATE, err, err_len, "prop added after commit");
    if (!q->props) {
        q->props = calloc((size_t)capacity, sizeof *q->props);
        if (!q->props)
            return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory adding a prop");
        q->prop_capacity = capacity;
        q->props_scene = rtcNewScene(q->device);
        /* rebuilt whenever a prop moves: a fast build over few instances */
        rtcSetSceneBuildQuality(q->props_scene, RTC_BUILD_QUALITY_LOW);
        rtcSetSceneFlags(q->props_scene, RTC_SCENE_FLAG_DYNAMIC);
    }
    if (q->prop_count >= q->prop_capacity)
        return sc_fail(SC_ERR_INVALID, err, err_len, "more than %d props", q->prop_capacity);
    query_prop *prop = &q->props[q->prop_count];
    prop->scene = rtcNewScene(q->device);
    rtcSetSceneBuildQuality(prop->scene, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry geom =
        new_triangles(q->device, positions, vertex_count, triangles, triangle_count, &prop->mesh);
    if (!geom) {
        rtcReleaseScene(prop->scene);
        return sc_fail(SC_ERR_ENGINE, err, err_len, "Embree: %s", device_error(q->device));
    }
    rtcAttachGeometry(prop->scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(prop->scene);
    prop->instance = rtcNewGeometry(q->device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(prop->instance, prop->scene);
    prop->position = position;
    prop->rotation = rotation;
    prop->radius = 0;
    for (int i = 0; i < vertex_count; i++)
        prop->radius = fmax(
            prop->radius, v3_len(v3(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2])));
    set_instance_transform(prop);
    unsigned id = rtcAttachGeometry(q->props_scene, prop->instance);
    rtcReleaseGeometry(prop->instance);
    if (id != (unsigned)q->prop_count)
        return sc_fail(SC_ERR_ENGINE, err, err_len, "Embree: unexpected instance id %u", id);
    *out_id = q->prop_count++;
    q->triangle_count += triangle_count;
    return SC_OK;
}

void sc_query_set_prop_pose(sc_query *q, int prop, sc_vec3 position, sc_quat rotation,
                            double tolerance)
{
    query_prop *p = &q->props[prop];
    /* how far any point of the shape moved: the origin's move plus the turn at the radius */
    double dot = fabs(p->rotation.w * rotation.w + p->rotation.x * rotation.x +
                      p->rotation.y * rotation.y + p->rotation.z * rotation.z);
    double turn = 2 * acos(fmin(1.0, dot));
    if (v3_dist(p->position, position) + turn * p->radius <= tolerance)
        return;
    p->position = position;
    p->rotation = rotation;
    set_instance_transform(p);
    q->props_dirty = 1;
}

int sc_query_update(sc_query *q)
{
    int dirty = q->props_scene && q->props_dirty;
    if (dirty)
        rtcCommitScene(q->props_scene);
    q->props_dirty = 0;
    return dirty;
}

sc_status sc_query_commit(sc_query *q, char *err, size_t err_len)
{
    if (q->props_scene)
        rtcCommitScene(q->props_scene);
    rtcCommitScene(q->scene);
    if (rtcGetDeviceError(q->device) != RTC_ERROR_NONE)
        return sc_fail(SC_ERR_ENGINE, err, err_len, "Embree: scene build failed");
    q->committed = 1;
    return SC_OK;
}

int sc_query_triangle_count(const sc_query *q)
{
    return q->triangle_count;
}

void sc_query_free(sc_query *q)
{
    if (!q)
        return;
    for (int i = 0; i < q->prop_count; i++)
        rtcReleaseScene(q->props[i].scene);
    if (q->props_scene)
        rtcReleaseScene(q->props_scene);
    free(q->props);
    rtcReleaseScene(q->scene);
    rtcReleaseDevice(q->device);
    free(q);
}

static sc_vec3 vertex(const query_mesh *m, unsigned index)
{
    const float *p = m->vertices + 3 * index;
    return v3(p[0], p[1], p[2]);
}

/* the first hit of a ray in scene closer than *best; updates *best and the world normal */
static int cast(const sc_query *q, RTCScene scene, sc_vec3 origin, sc_vec3 dir, double *best,
                sc_vec3 *normal, sc_query_hit *hit)
{
    struct RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    struct RTCRayHit rh;
    rh.ray.org_x = (float)origin.x;
    rh.ray.org_y = (float)origin.y;
    rh.ray.org_z = (float)origin.z;
    rh.ray.dir_x = (float)dir.x;
    rh.ray.dir_y = (float)dir.y;
    rh.ray.dir_z = (float)dir.z;
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = (float)*best;
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
        return 0;
    sc_vec3 n = v3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    if (rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID) {
        /* an instance reports its normal in the prop's frame */
        n = quat_rotate(q->props[rh.hit.instID[0]].rotation, n);
        hit->prop = (int)rh.hit.instID[0];
        hit->mesh = -1;
    } else {
        hit->prop = -1;
        hit->mesh = (int)rh.hit.geomID;
    }
    n = v3_norm(n);
    if (v3_dot(n, dir) > 0)
        n = v3_scale(n, -1);
    *best = rh.ray.tfar;
    *normal = n;
    return 1;
}

int sc_query_raycast_hit(const sc_query *q, sc_vec3 origin, sc_vec3 dir, double max_t,
                         double *out_t, sc_vec3 *out_normal, sc_query_hit *out_hit)
{
    if (!q->committed || !(max_t > 0))
        return 0;
    double best = max_t;
    sc_vec3 n = v3(0, 0, 1);
    sc_query_hit hit = {-1, -1, 0};
    int found = cast(q, q->scene, origin, dir, &best, &n, &hit);
    if (q->prop_count > 0)
        found |= cast(q, q->props_scene, origin, dir, &best, &n, &hit);
    if (!found)
        return 0;
    if (out_t)
        *out_t = best;
    if (out_normal)
        *out_normal = n;
    if (out_hit)
        *out_hit = hit;
    return 1;
}

int sc_query_raycast(const sc_query *q, sc_vec3 origin, sc_vec3 dir, double max_t, double *out_t,
                     sc_vec3 *out_normal)
{
    return sc_query_raycast_hit(q, origin, dir, max_t, out_t, out_normal, NULL);
}

/* lane k of a ray packet (struct RTCRayHit4 or RTCRayHit8): the ray from origin o along d up to
   t_far, or an empty lane when t_far is not positive */
#define PACKET_LANE(rh, valid, k, o, d, t_far)                                                     \
    do {                                                                                           \
        (valid)[k] = (t_far) > 0 ? -1 : 0;                                                         \
        (rh).ray.org_x[k] = (float)(o).x;                                                          \
        (rh).ray.org_y[k] = (float)(o).y;                                                          \
        (rh).ray.org_z[k] = (float)(o).z;                                                          \
        (rh).ray.dir_x[k] = (float)(d).x;                                                          \
        (rh).ray.dir_y[k] = (float)(d).y;                                                          \
        (rh).ray.dir_z[k] = (float)(d).z;                                                          \
        (rh).ray.tnear[k] = 0.0f;                                                                  \
        (rh).ray.tfar[k] = (t_far) > 0 ? (float)(t_far) : 0.0f;                                    \
        (rh).ray.time[k] = 0.0f;                                                                   \
        (rh).ray.mask[k] = 0xFFFFFFFFu;                                                            \
        (rh).ray.id[k] = 0;                                                                        \
        (rh).ray.flags[k] = 0;                                                                     \
        (rh).hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;                                              \
        (rh).hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;                                           \
    } while (0)

/* the hit of lane k of a packet that was cast, as cast reports one ray's: *t_out, *n_out (the
   normal facing the ray's origin), *found_out and, unless NULL, *hit_out */
/* lanes 0..width-1 of packet rh: count rays from origins, dirs and lengths t_far, the lanes past
   count left invalid */
#define PACKET_FILL(rh, valid, width, count, origins, dirs, t_far)                                 \
    do {                                                                                           \
        for (int lane = 0; lane < (width); lane++)                                                 \
            PACKET_LANE(rh, valid, lane, (origins)[lane < (count) ? lane : 0],                     \
                        (dirs)[lane < (count) ? lane : 0], lane < (count) ? (t_far)[lane] : 0);    \
    } while (0)

#define PACKET_HIT(q, rh, k, dir, t_out, n_out, found_out, hit_out)                                \
    do {                                                                                           \
        sc_vec3 n_ = v3((rh).hit.Ng_x[k], (rh).hit.Ng_y[k], (rh).hit.Ng_z[k]);                     \
        sc_query_hit hit_ = {(int)(rh).hit.geomID[k], -1, 0};                                      \
        if ((rh).hit.instID[0][k] != RTC_INVALID_GEOMETRY_ID) {                                    \
            n_ = quat_rotate((q)->props[(rh).hit.instID[0][k]].rotation, n_);                      \
            hit_.mesh = -1;                                                                        \
            hit_.prop = (int)(rh).hit.instID[0][k];                                                \
        }                                                                                          \
        n_ = v3_norm(n_);                                                                          \
        if (v3_dot(n_, dir) > 0)                                                                   \
            n_ = v3_scale(n_, -1);                                                                 \
        *(t_out) = (rh).ray.tfar[k];                                                               \
        *(n_out) = n_;                                                                             \
        *(found_out) = 1;                                                                          \
        if (hit_out)                                                                               \
            *(hit_out) = hit_;                                                                     \
    } while (0)

/* the first hits of up to 8 rays in scene closer than best[k]; updates best, normals, found and
   hits (if not NULL) as cast does for one ray. Four rays or fewer go in a packet of 4, which
   Embree traverses faster than a packet of 8 with lanes left empty */
static void cast_packet(const sc_query *q, RTCScene scene, int count, const sc_vec3 *origins,
                        const sc_vec3 *dirs, double *best, sc_vec3 *normals, int *found,
                        sc_query_hit *hits)
{
    struct RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    if (count <= 4) {
        RTC_ALIGN(16) struct RTCRayHit4 rh;
        int valid[4];
        PACKET_FILL(rh, valid, 4, count, origins, dirs, best);
        rtcIntersect4(valid, scene, &context, &rh);
        for (int k = 0; k < count; k++)
            if (valid[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID)
                PACKET_HIT(q, rh, k, dirs[k], &best[k], &normals[k], &found[k],
                           hits ? &hits[k] : NULL);
        return;
    }
    RTC_ALIGN(32) struct RTCRayHit8 rh;
    int valid[8];
    PACKET_FILL(rh, valid, 8, count, origins, dirs, best);
    rtcIntersect8(valid, scene, &context, &rh);
    for (int k = 0; k < count; k++)
        if (valid[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID)
            PACKET_HIT(q, rh, k, dirs[k], &best[k], &normals[k], &found[k], hits ? &hits[k] : NULL);
}

void sc_query_raycast_many(const sc_query *q, int count, const sc_vec3 *origins,
                           const sc_vec3 *dirs, const double *max_t, int *out_found, double *out_t,
                           sc_vec3 *out_normal, sc_query_hit *out_hit)
{
    for (int k = 0; k < count; k++) {
        out_found[k] = 0;
        out_t[k] = q->committed ? max_t[k] : 0;
        out_normal[k] = v3(0, 0, 1);
        if (out_hit)
            out_hit[k] = (sc_query_hit){-1, -1, 0};
    }
    for (int first = 0; first < count; first += 8) {
        int chunk = count - first < 8 ? count - first : 8;
        sc_query_hit *hits = out_hit ? out_hit + first : NULL;
        cast_packet(q, q->scene, chunk, origins + first, dirs + first, out_t + first,
                    out_normal + first, out_found + first, hits);
        if (q->prop_count > 0)
            cast_packet(q, q->props_scene, chunk, origins + first, dirs + first, out_t + first,
                        out_normal + first, out_found + first, hits);
    }
}

/* whether any of up to 8 rays meets scene within its length: shadow rays, in a packet of 4 when
   they fit */
static int occluded_packet(RTCScene scene, int count, const sc_vec3 *origins, const sc_vec3 *dirs,
                           const double *max_t)
{
    struct RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    int any = 0;
    if (count <= 4) {
        RTC_ALIGN(16) struct RTCRayHit4 rh;
        int valid[4];
        PACKET_FILL(rh, valid, 4, count, origins, dirs, max_t);
        rtcOccluded4(valid, scene, &context, &rh.ray);
        for (int k = 0; k < count; k++)
            any |= valid[k] && rh.ray.tfar[k] < 0;
        return any;
    }
    RTC_ALIGN(32) struct RTCRayHit8 rh;
    int valid[8];
    PACKET_FILL(rh, valid, 8, count, origins, dirs, max_t);
    rtcOccluded8(valid, scene, &context, &rh.ray);
    for (int k = 0; k < count; k++)
        any |= valid[k] && rh.ray.tfar[k] < 0;
    return any;
}

int sc_query_any_hit(const sc_query *q, int count, const sc_vec3 *origins, const sc_vec3 *dirs,
                     const double *max_t)
{
    if (!q->committed)
        return 0;
    for (int first = 0; first < count; first += 8) {
        int chunk = count - first < 8 ? count - first : 8;
        if (occluded_packet(q->scene, chunk, origins + first, dirs + first, max_t + first) ||
            (q->prop_count > 0 &&
             occluded_packet(q->props_scene, chunk, origins + first, dirs + first, max_t + first)))
            return 1;
    }
    return 0;
}

/* closest point to p on triangle abc (regions of the triangle's Voronoi diagram) */
static sc_vec3 closest_on_triangle(sc_vec3 p, sc_vec3 a, sc_vec3 b, sc_vec3 c)
{
    sc_vec3 ab = v3_sub(b, a), ac = v3_sub(c, a), ap = v3_sub(p, a);
    double d1 = v3_dot(ab, ap), d2 = v3_dot(ac, ap);
    if (d1 <= 0 && d2 <= 0)
        return a;
    sc_vec3 bp = v3_sub(p, b);
    double d3 = v3_dot(ab, bp), d4 = v3_dot(ac, bp);
    if (d3 >= 0 && d4 <= d3)
        return b;
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0)
        return v3_madd(a, ab, d1 / (d1 - d3));
    sc_vec3 cp = v3_sub(p, c);
    double d5 = v3_dot(ab, cp), d6 = v3_dot(ac, cp);
    if (d6 >= 0 && d5 <= d6)
        return c;
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0)
        return v3_madd(a, ac, d2 / (d2 - d6));
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
        return v3_madd(b, v3_sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6)));
    double denom = 1.0 / (va + vb + vc);
    return v3_add(a, v3_add(v3_scale(ab, vb * denom), v3_scale(ac, vc * denom)));
}

typedef struct nearest_result {
    const sc_query *query;
    sc_vec3 p;
    double distance;
    sc_vec3 point;
    sc_vec3 normal;
    sc_query_hit hit;
    int found;
} nearest_result;

/* Embree calls this for each triangle whose bounds meet the shrinking query sphere; inside a
   prop's instance the query arrives in the prop's frame (its transform is rigid) */
static bool nearest_callback(struct RTCPointQueryFunctionArguments *args)
{
    nearest_result *r = args->userPtr;
    const query_prop *prop = NULL;
    const query_mesh *m;
    if (args->context->instStackSize > 0) {
        prop = &r->query->props[args->context->instID[0]];
        m = &prop->mesh;
    } else {
        m = &r->query->meshes[args->geomID];
    }
    const unsigned *tri = m->triangles + 3 * args->primID;
    sc_vec3 a = vertex(m, tri[0]), b = vertex(m, tri[1]), c = vertex(m, tri[2]);
    sc_vec3 p = r->p;
    if (prop)
        p = quat_rotate(quat_conj(prop->rotation), v3_sub(r->p, prop->position));
    sc_vec3 q = closest_on_triangle(p, a, b, c);
    double d = v3_dist(q, p);
    if (d >= r->distance)
        return false;
    sc_vec3 n = v3_norm(v3_cross(v3_sub(b, a), v3_sub(c, a)));
    /* face the query point; a point on the surface itself keeps the winding's side */
    double on_surface = 1e-6 * (1.0 + v3_len(p));
    int behind = d > on_surface && v3_dot(n, v3_sub(p, q)) < 0;
    if (behind)
        n = v3_scale(n, -1);
    if (prop) {
        q = v3_add(prop->position, quat_rotate(prop->rotation, q));
        n = quat_rotate(prop->rotation, n);
        r->hit.prop = (int)args->context->instID[0];
        r->hit.mesh = -1;
    } else {
        r->hit.prop = -1;
        r->hit.mesh = (int)args->geomID;
    }
    r->hit.behind = behind;
    r->distance = d;
    r->point = q;
    r->normal = n;
    r->found = 1;
    args->query->radius = (float)d;
    return true;
}

/* the nearest point of scene to r->p within r->distance */
static void nearest_in(RTCScene scene, nearest_result *r)
{
    struct RTCPointQuery pq;
    pq.x = (float)r->p.x;
    pq.y = (float)r->p.y;
    pq.z = (float)r->p.z;
    pq.time = 0.0f;
    pq.radius = (float)r->distance;
    struct RTCPointQueryContext context;
    rtcInitPointQueryContext(&context);
    rtcPointQuery(scene, &pq, &context, nearest_callback, r);
}

int sc_query_nearest_hit(const sc_query *q, sc_vec3 p, double max_distance, sc_vec3 *out_point,
                         sc_vec3 *out_normal, sc_query_hit *out_hit)
{
    if (!q->committed || !(max_distance > 0))
        return 0;
    nearest_result r = {q, p, max_distance, {0, 0, 0}, {0, 0, 1}, {-1, -1, 0}, 0};
    nearest_in(q->scene, &r);
    if (q->prop_count > 0)
        nearest_in(q->props_scene, &r);
    if (!r.found)
        return 0;
    if (out_point)
        *out_point = r.point;
    if (out_normal)
        *out_normal = r.normal;
    if (out_hit)
        *out_hit = r.hit;
    return 1;
}

int sc_query_nearest(const sc_query *q, sc_vec3 p, double max_distance, sc_vec3 *out_point,
                     sc_vec3 *out_normal)
{
    return sc_query_nearest_hit(q, p, max_distance, out_point, out_normal, NULL);
}

int sc_query_nearest_from(const sc_query *q, sc_vec3 p, double max_distance, const sc_vec3 *seen,
                          sc_vec3 *out_point, sc_vec3 *out_normal)
{
    /* the nearest point is no farther than a surface point seen before: a small sphere first,
       the whole reach only where that point has gone (a prop moved) */
    if (seen) {
        double bound = v3_dist(p, *seen) * (1.0 + 1e-6) + 1e-9;
        if (bound < max_distance) {
            if (sc_query_nearest_hit(q, p, bound, out_point, out_normal, NULL))
                return 1;
        }
    }
    return sc_query_nearest_hit(q, p, max_distance, out_point, out_normal, NULL);
}
