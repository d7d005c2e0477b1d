/* ODE adapter: the only file that includes ODE; bodies, static trimeshes and contact handling. */
#include <ode/ode.h>
#include <stdlib.h>
#include <string.h>

#include "error.h"
#include "physics.h"
#include "vecmath.h"

#define PHYSICS_MAX_MESHES 1024
#define PHYSICS_CONTACTS_PER_PAIR 8

typedef struct physics_mesh {
    dTriMeshDataID data;
    dGeomID geom;
    double *vertices;
    dTriIndex *indices;
} physics_mesh;

/* a box hull in ODE's convex form: planes, points and polygons stay alive with the geom */
typedef struct physics_hull {
    dReal planes[6 * 4];
    dReal points[8 * 3];
    unsigned polygons[6 * 5];
} physics_hull;

struct sc_physics {
    dWorldID world;
    dSpaceID space;
    dJointGroupID contacts;
    int body_capacity;
    int body_count;
    dBodyID *bodies;
    dGeomID *geoms;            /* a hull body's collision geom, NULL for target-node spheres */
    physics_hull *hulls;       /* one per body slot, used by hull bodies */
    unsigned long random_seed; /* this world's state of ODE's solver randomisation */
    int mesh_count;
    physics_mesh meshes[PHYSICS_MAX_MESHES];
};

/* ODE reports problems through handlers; by default its errors abort the host, so they are kept
 * quiet */
static void quiet_handler(int errnum, const char *msg, va_list ap)
{
    (void)errnum;
    (void)msg;
    (void)ap;
}

static int ode_ready;

sc_status sc_physics_create(sc_vec3 gravity, int max_bodies, sc_physics **out, char *err,
                            size_t err_len)
{
    if (!ode_ready) {
        dSetErrorHandler(quiet_handler);
        dSetDebugHandler(quiet_handler);
        dSetMessageHandler(quiet_handler);
        if (!dInitODE2(0))
            return sc_fail(SC_ERR_ENGINE, err, err_len, "ODE: initialisation failed");
        ode_ready = 1;
    }
    dAllocateODEDataForThread(dAllocateMaskAll);
    sc_physics *p = calloc(1, sizeof *p);
    if (!p)
        return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory creating the physics world");
    p->bodies = calloc((size_t)max_bodies, sizeof(dBodyID));
    p->geoms = calloc((size_t)max_bodies, sizeof(dGeomID));
    p->hulls = calloc((size_t)max_bodies, sizeof(physics_hull));
    if (!p->bodies || !p->geoms || !p->hulls) {
        free(p->bodies);
        free(p->geoms);
        free(p->hulls);
        free(p);
        return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory creating the physics world");
    }
    p->body_capacity = max_bodies;
    p->world = dWorldCreate();
    p->space = dHashSpaceCreate(0);
    p->contacts = dJointGroupCreate(0);
    dWorldSetGravity(p->world, gravity.x, gravity.y, gravity.z);
    dWorldSetQuickStepNumIterations(p->world, 20);
    dWorldSetERP(p->world, 0.2);
    dWorldSetCFM(p->world, 1e-6);
    dWorldSetContactSurfaceLayer(p->world, 1e-4);
    dWorldSetContactMaxCorrectingVel(p->world, 0.5);
    /* reserve the step's working memory up front (scaled with the bodies), so stepping does
       not go back to the allocator */
    dWorldStepReserveInfo reserve = {sizeof reserve, 1.5f, 4096u * (unsigned)max_bodies + 262144u};
    dWorldSetStepMemoryReservationPolicy(p->world, &reserve);
    *out = p;
    return SC_OK;
}

sc_status sc_physics_add_static_mesh(sc_physics *p, const double *positions, int vertex_count,
                                     const int32_t *triangles, int triangle_count, char *err,
                                     size_t err_len)
{
    if (p->mesh_count >= PHYSICS_MAX_MESHES)
        return sc_fail(SC_ERR_INVALID, err, err_len, "more than %d environment meshes",
                       PHYSICS_MAX_MESHES);
    physics_mesh *m = &p->meshes[p->mesh_count];
    m->vertices = malloc(sizeof(double) * 3 * (size_t)vertex_count);
    m->indices = malloc(sizeof(dTriIndex) * 3 * (size_t)triangle_count);
    if (!m->vertices || !m->indices) {
        free(m->vertices);
        free(m->indices);
        return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory copying a mesh");
    }
    memcpy(m->vertices, positions, sizeof(double) * 3 * (size_t)vertex_count);
    for (int i = 0; i < 3 * triangle_count; i++)
        m->indices[i] = (dTriIndex)triangles[i];
    m->data = dGeomTriMeshDataCreate();
    dGeomTriMeshDataBuildDouble(m->data, m->vertices, 3 * sizeof(double), vertex_count, m->indices,
                                3 * triangle_count, 3 * sizeof(dTriIndex));
    dGeomTriMeshDataPreprocess2(m->data, 1U << dTRIDATAPREPROCESS_BUILD_FACE_ANGLES, NULL);
    m->geom = dCreateTriMesh(p->space, m->data, NULL, NULL, NULL);
    p->mesh_count++;
    return SC_OK;
}

/* fills an ODE convex description of the box lo..hi with outward planes and CCW polygons */
static void build_box_hull(physics_hull *h, sc_vec3 lo, sc_vec3 hi)
{
    for (int k = 0; k < 8; k++) {
        h->points[3 * k] = k & 1 ? hi.x : lo.x;
        h->points[3 * k + 1] = k & 2 ? hi.y : lo.y;
        h->points[3 * k + 2] = k & 4 ? hi.z : lo.z;
    }
    /* faces as (axis, side) with their corners listed counter-clockwise seen from outside */
    static const unsigned faces[6][4] = {
        {0, 4, 6, 2}, {1, 3, 7, 5}, /* -x, +x */
        {0, 1, 5, 4}, {2, 6, 7, 3}, /* -y, +y */
        {0, 2, 3, 1}, {4, 5, 7, 6}, /* -z, +z */
    };
    double lo_v[3] = {lo.x, lo.y, lo.z}, hi_v[3] = {hi.x, hi.y, hi.z};
    for (int f = 0; f < 6; f++) {
        int axis = f / 2, positive = f % 2;
        for (int c = 0; c < 3; c++)
            h->planes[4 * f + c] = c == axis ? (positive ? 1.0 : -1.0) : 0.0;
        h->planes[4 * f + 3] = positive ? hi_v[axis] : -lo_v[axis];
        h->polygons[5 * f] = 4;
        for (int c = 0; c < 4; c++)
            h->polygons[5 * f + 1 + c] = faces[f][c];
    }
}

static int new_body(sc_physics *p, double mass_total, int sphere, double radius, sc_vec3 size)
{
    if (p->body_count >= p->body_capacity)
        return -1;
    dBodyID b = dBodyCreate(p->world);
    dMass mass;
    if (sphere)
        dMassSetSphereTotal(&mass, mass_total, radius);
    else
        dMassSetBoxTotal(&mass, mass_total, size.x, size.y, size.z);
    dBodySetMass(b, &mass);
    p->bodies[p->body_count] = b;
    return p->body_count++;
}

int sc_physics_add_hull_body(sc_physics *p, double mass, sc_vec3 lo, sc_vec3 hi, sc_vec3 position,
                             sc_quat rotation)
{
    int handle = new_body(p, mass, 0, 0, v3_sub(hi, lo));
    if (handle < 0)
        return -1;
    dBodyID b = p->bodies[handle];
    physics_hull *h = &p->hulls[handle];
    build_box_hull(h, lo, hi);
    dGeomID g = dCreateConvex(p->space, h->planes, 6, h->points, 8, h->polygons);
    dGeomSetBody(g, b);
    p->geoms[handle] = g;
    dBodySetPosition(b, position.x, position.y, position.z);
    dQuaternion q = {rotation.w, rotation.x, rotation.y, rotation.z};
    dBodySetQuaternion(b, q);
    dBodySetAutoDisableFlag(b, 0);
    return handle;
}

int sc_physics_add_sphere_body(sc_physics *p, double mass, double radius, sc_vec3 position)
{
    int handle = new_body(p, mass, 1, radius, v3(0, 0, 0));
    if (handle < 0)
        return -1;
    dBodyID b = p->bodies[handle];
    dBodySetPosition(b, position.x, position.y, position.z);
    dBodySetGravityMode(b, 0);
    dBodySetAutoDisableFlag(b, 0);
    return handle;
}

void sc_physics_set_colliding(sc_physics *p, int body, int colliding)
{
    dGeomID g = p->geoms[body];
    if (!g || (dGeomIsEnabled(g) != 0) == (colliding != 0))
        return;
    if (colliding)
        dGeomEnable(g);
    else
        dGeomDisable(g);
}

void sc_physics_set_kinematic(sc_physics *p, int body, int kinematic)
{
    /* an anchored body does not move at all: disabled, the stepper skips it */
    if (kinematic) {
        dBodySetKinematic(p->bodies[body]);
        dBodyDisable(p->bodies[body]);
    } else {
        dBodyEnable(p->bodies[body]);
        dBodySetDynamic(p->bodies[body]);
    }
}

sc_vec3 sc_physics_position(const sc_physics *p, int body)
{
    const dReal *v = dBodyGetPosition(p->bodies[body]);
    return v3(v[0], v[1], v[2]);
}

sc_quat sc_physics_rotation(const sc_physics *p, int body)
{
    const dReal *q = dBodyGetQuaternion(p->bodies[body]);
    return quat(q[0], q[1], q[2], q[3]);
}

sc_vec3 sc_physics_velocity(const sc_physics *p, int body)
{
    const dReal *v = dBodyGetLinearVel(p->bodies[body]);
    return v3(v[0], v[1], v[2]);
}

sc_vec3 sc_physics_angular_velocity(const sc_physics *p, int body)
{
    const dReal *v = dBodyGetAngularVel(p->bodies[body]);
    return v3(v[0], v[1], v[2]);
}

void sc_physics_set_position(sc_physics *p, int body, sc_vec3 v)
{
    dBodySetPosition(p->bodies[body], v.x, v.y, v.z);
}

void sc_physics_set_velocity(sc_physics *p, int body, sc_vec3 v)
{
    dBodySetLinearVel(p->bodies[body], v.x, v.y, v.z);
}

void sc_physics_set_rotation(sc_physics *p, int body, sc_quat q)
{
    dReal value[4] = {q.w, q.x, q.y, q.z};
    dBodySetQuaternion(p->bodies[body], value);
}

void sc_physics_set_angular_velocity(sc_physics *p, int body, sc_vec3 v)
{
    dBodySetAngularVel(p->bodies[body], v.x, v.y, v.z);
}

void sc_physics_add_force(sc_physics *p, int body, sc_vec3 f)
{
    dBodyAddForce(p->bodies[body], f.x, f.y, f.z);
}

void sc_physics_add_torque(sc_physics *p, int body, sc_vec3 t)
{
    dBodyAddTorque(p->bodies[body], t.x, t.y, t.z);
}

double sc_physics_inertia(const sc_physics *p, int body)
{
    dMass mass;
    dBodyGetMass(p->bodies[body], &mass);
    return (mass.I[0] + mass.I[5] + mass.I[10]) / 3.0;
}

/* ODE's near callback: contact joints between a hull and whatever it touches */
static void near_callback(void *data, dGeomID a, dGeomID b)
{
    sc_physics *p = data;
    dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
    if (!ba && !bb)
        return;
    dContactGeom geoms[PHYSICS_CONTACTS_PER_PAIR];
    int n = dCollide(a, b, PHYSICS_CONTACTS_PER_PAIR, geoms, sizeof(dContactGeom));
    for (int i = 0; i < n; i++) {
        dContact contact;
        memset(&contact, 0, sizeof contact);
        contact.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
        contact.surface.mu = 0.8;
        contact.surface.soft_erp = 0.3;
        contact.surface.soft_cfm = 1e-5;
        contact.geom = geoms[i];
        dJointID j = dJointCreateContact(p->world, p->contacts, &contact);
        dJointAttach(j, ba, bb);
    }
}

void sc_physics_step(sc_physics *p, double dt)
{
    /* ODE's quick step shuffles constraints with one process-wide generator: give each world its
       own stream so that worlds stay deterministic whatever else the process steps */
    dRandSetSeed(p->random_seed);
    dSpaceCollide(p->space, p, near_callback);
    dWorldQuickStep(p->world, dt);
    dJointGroupEmpty(p->contacts);
    p->random_seed = dRandGetSeed();
}

void sc_physics_free(sc_physics *p)
{
    if (!p)
        return;
    dJointGroupDestroy(p->contacts);
    for (int i = 0; i < p->mesh_count; i++) {
        dGeomDestroy(p->meshes[i].geom);
        dGeomTriMeshDataDestroy(p->meshes[i].data);
        free(p->meshes[i].vertices);
        free(p->meshes[i].indices);
    }
    dSpaceDestroy(p->space);
    dWorldDestroy(p->world);
    free(p->bodies);
    free(p->geoms);
    free(p->hulls);
    free(p);
}
