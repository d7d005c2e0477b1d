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

struct sc_query {
    RTCDevice device;
    RTCScene scene;
    int committed;
    int triangle_count;
    int mesh_count;
    query_mesh meshes[QUERY_MAX_MESHES];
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
    /* one thread keeps builds deterministic and leaves the host's cores alone */
    q->device = rtcNewDevice("threads=1");
    if (!q->device) {
        free(q);
        return sc_fail(SC_ERR_ENGINE, err, err_len, "Embree: cannot create a device");
    }
    q->scene = rtcNewScene(q->device);
    rtcSetSceneBuildQuality(q->scene, RTC_BUILD_QUALITY_HIGH);
    rtcSetSceneFlags(q->scene, RTC_SCENE_FLAG_ROBUST);
    *out = q;
    return SC_OK;
}

sc_status sc_query_add_mesh(sc_query *q, const double *positions, int vertex_count,
                            const int32_t *triangles, int triangle_count, char *err, size_t err_len)
{
    if (q->committed)
        return sc_fail(SC_ERR_STATE, err, err_len, "mesh added after commit");
    if (q->mesh_count >= QUERY_MAX_MESHES)
        return sc_fail(SC_ERR_INVALID, err, err_len, "more than %d environment meshes",
                       QUERY_MAX_MESHES);
    RTCGeometry geom = rtcNewGeometry(q->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    float *v = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                       3 * sizeof(float), (size_t)vertex_count);
    unsigned *t = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                          3 * sizeof(unsigned), (size_t)triangle_count);
    if (!v || !t) {
        rtcReleaseGeometry(geom);
        return sc_fail(SC_ERR_ENGINE, err, err_len, "Embree: %s", device_error(q->device));
    }
    for (int i = 0; i < 3 * vertex_count; i++)
        v[i] = (float)positions[i];
    for (int i = 0; i < 3 * triangle_count; i++)
        t[i] = (unsigned)triangles[i];
    rtcCommitGeometry(geom);
    unsigned id = rtcAttachGeometry(q->scene, geom);
    rtcReleaseGeometry(geom);
    if (id != (unsigned)q->mesh_count)
        return sc_fail(SC_ERR_ENGINE, err, err_len, "Embree: unexpected geometry id %u", id);
    q->meshes[q->mesh_count].vertices = v;
    q->meshes[q->mesh_count].triangles = t;
    q->mesh_count++;
    q->triangle_count += triangle_count;
    return SC_OK;
}

sc_status sc_query_commit(sc_query *q, char *err, size_t err_len)
{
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
    rtcReleaseScene(q->scene);
    rtcReleaseDevice(q->device);
    free(q);
}

static sc_vec3 vertex(const query_mesh *m, unsigned index)
{
    const float *p = m->vertices + 3 * index;
    return v3(p[0], p[1], p[2]);
}

int sc_query_raycast(const sc_query *q, sc_vec3 origin, sc_vec3 dir, double max_t, double *out_t,
                     sc_vec3 *out_normal)
{
    if (!q->committed || !(max_t > 0))
        return 0;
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
    rh.ray.tfar = (float)max_t;
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(q->scene, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
        return 0;
    sc_vec3 n = v3_norm(v3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z));
    if (v3_dot(n, dir) > 0)
        n = v3_scale(n, -1);
    if (out_t)
        *out_t = rh.ray.tfar;
    if (out_normal)
        *out_normal = n;
    return 1;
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
    int found;
} nearest_result;

/* Embree calls this for each triangle whose bounds meet the shrinking query sphere */
static bool nearest_callback(struct RTCPointQueryFunctionArguments *args)
{
    nearest_result *r = args->userPtr;
    const query_mesh *m = &r->query->meshes[args->geomID];
    const unsigned *tri = m->triangles + 3 * args->primID;
    sc_vec3 a = vertex(m, tri[0]), b = vertex(m, tri[1]), c = vertex(m, tri[2]);
    sc_vec3 q = closest_on_triangle(r->p, a, b, c);
    double d = v3_dist(q, r->p);
    if (d >= r->distance)
        return false;
    r->distance = d;
    r->point = q;
    r->normal = v3_norm(v3_cross(v3_sub(b, a), v3_sub(c, a)));
    /* face the query point; a point on the surface itself keeps the winding's side */
    double on_surface = 1e-6 * (1.0 + v3_len(r->p));
    if (d > on_surface && v3_dot(r->normal, v3_sub(r->p, q)) < 0)
        r->normal = v3_scale(r->normal, -1);
    r->found = 1;
    args->query->radius = (float)d;
    return true;
}

int sc_query_nearest(const sc_query *q, sc_vec3 p, double max_distance, sc_vec3 *out_point,
                     sc_vec3 *out_normal)
{
    if (!q->committed || !(max_distance > 0))
        return 0;
    struct RTCPointQuery pq;
    pq.x = (float)p.x;
    pq.y = (float)p.y;
    pq.z = (float)p.z;
    pq.time = 0.0f;
    pq.radius = (float)max_distance;
    struct RTCPointQueryContext context;
    rtcInitPointQueryContext(&context);
    nearest_result r = {q, p, max_distance, {0, 0, 0}, {0, 0, 1}, 0};
    rtcPointQuery(q->scene, &pq, &context, nearest_callback, &r);
    if (!r.found)
        return 0;
    if (out_point)
        *out_point = r.point;
    if (out_normal)
        *out_normal = r.normal;
    return 1;
}
