/* ODE adapter: the only file that includes ODE; bodies, static trimeshes and contact handling. */
#include <math.h>
#include <ode/ode.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>

#include "error.h"
#include "physics.h"
#include "scuttle/material.h"
#include "vecmath.h"

#define PHYSICS_MAX_MESHES 1024
#define PHYSICS_CONTACTS_PER_PAIR 8
/* collision categories: creature hulls meet the world as convex hulls (never each other) and
   each other as boxes (ODE's box-box test is robust where convex-convex lets thin hulls sink
   into one another) */
#define CATEGORY_HULL 4UL
#define CATEGORY_HULL_BOX 2UL
/* contact error reduction: for most contacts, and between two creatures' hulls */
#define CONTACT_ERP 0.3
#define HULL_CONTACT_ERP 0.8

typedef struct physics_mesh {
    dTriMeshDataID data;
    dGeomID geom;
    double *vertices;
    dTriIndex *indices;
    int material; /* the geom's data points here */
} physics_mesh;

/* a prop: a rigid body (or a static geom) with the arrays its shape keeps alive */
typedef struct physics_prop {
    dBodyID body; /* NULL for a static prop */
    dGeomID geom;
    sc_vec3 com;  /* centre of mass in the prop's frame: the body sits there */
    int material; /* the geom's data points here */
    dReal *planes, *points;
    unsigned *polygons;
    physics_mesh mesh; /* a static mesh prop's trimesh */
} physics_prop;

/* a target node: a point a stride drives with a velocity, or holds still while its foot is
   anchored; it has no mass that matters, no gravity and no collision, so it moves here rather
   than in ODE, where each one was an island of its own and cost most of the quick step */
typedef struct physics_node {
    sc_vec3 position, velocity;
    int held;
} physics_node;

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
    dBodyID *bodies;           /* a hull body, NULL for a target node */
    physics_node *nodes;       /* a target node's state, by handle */
    dGeomID *geoms;            /* a hull body's collision geom, NULL for target nodes */
    dGeomID *boxes;            /* a hull body's box for hull-vs-hull contacts, off by default */
    uint8_t *pressed;          /* a hull body's box met another's since it was last asked */
    physics_hull *hulls;       /* one per body slot, used by hull bodies */
    unsigned long random_seed; /* this world's state of ODE's solver randomisation */
    int failed;                /* 1 once ODE failed inside a step: it is not stepped again */
    int mesh_count;
    physics_mesh meshes[PHYSICS_MAX_MESHES];
    int prop_capacity;
    int prop_count;
    physics_prop *props;
    double friction[SC_MAX_MATERIALS]; /* per material id */
    double restitution[SC_MAX_MATERIALS];
};

/* ODE reports problems through handlers; by default its errors abort the host, so they are kept
 * quiet */
static void quiet_handler(int errnum, const char *msg, va_list ap)
{
    (void)errnum;
    (void)msg;
    (void)ap;
}

/* marks the bodies of props (their ODE user data), whose contacts carry rolling friction */
static int prop_marker = 1;
/* rolling and spinning friction of a prop's contacts: the torque per newton of normal force, m.
   At 5 mm a rock resting on two facets of the ground kept rocking at about 1 rad/s, never slept
   and crept 1 mm in 50 s */
#define PROP_ROLLING_FRICTION 0.02

/* where a failing ODE call returns to: ODE aborts the process once its error or debug handler
   returns, so while a step runs the handler jumps back into sc_physics_step instead */
static _Thread_local jmp_buf *ode_guard;

static void fatal_handler(int errnum, const char *msg, va_list ap)
{
    (void)errnum;
    (void)msg;
    (void)ap;
    if (ode_guard)
        longjmp(*ode_guard, 1);
}

static int ode_ready;

sc_status sc_physics_create(sc_vec3 gravity, int max_bodies, sc_physics **out, char *err,
                            size_t err_len)
{
    if (!ode_ready) {
        dSetErrorHandler(fatal_handler);
        dSetDebugHandler(fatal_handler);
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
    p->nodes = calloc((size_t)max_bodies, sizeof(physics_node));
    p->geoms = calloc((size_t)max_bodies, sizeof(dGeomID));
    p->hulls = calloc((size_t)max_bodies, sizeof(physics_hull));
    p->boxes = calloc((size_t)max_bodies, sizeof(dGeomID));
    p->pressed = calloc((size_t)max_bodies, sizeof(uint8_t));
    if (!p->bodies || !p->nodes || !p->geoms || !p->hulls || !p->boxes || !p->pressed) {
        free(p->bodies);
        free(p->nodes);
        free(p->geoms);
        free(p->hulls);
        free(p->boxes);
        free(p->pressed);
        free(p);
        return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory creating the physics world");
    }
    p->body_capacity = max_bodies;
    p->friction[0] = 0.8;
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
    dGeomSetCollideBits(m->geom, ~CATEGORY_HULL_BOX);
    m->material = 0;
    dGeomSetData(m->geom, &m->material);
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

int sc_physics_add_hull_body(sc_physics *p, double mass, sc_vec3 lo, sc_vec3 hi, sc_vec3 position,
                             sc_quat rotation)
{
    if (p->body_count >= p->body_capacity)
        return -1;
    int handle = p->body_count++;
    dBodyID b = dBodyCreate(p->world);
    dMass box_mass;
    dMassSetBoxTotal(&box_mass, mass, hi.x - lo.x, hi.y - lo.y, hi.z - lo.z);
    dBodySetMass(b, &box_mass);
    p->bodies[handle] = b;
    physics_hull *h = &p->hulls[handle];
    build_box_hull(h, lo, hi);
    dGeomID g = dCreateConvex(p->space, h->planes, 6, h->points, 8, h->polygons);
    dGeomSetBody(g, b);
    dGeomSetCategoryBits(g, CATEGORY_HULL);
    dGeomSetCollideBits(g, ~(CATEGORY_HULL | CATEGORY_HULL_BOX));
    p->geoms[handle] = g;
    /* the same box for contacts with other creatures, enabled only while one is near */
    sc_vec3 size = v3_sub(hi, lo), centre = v3_scale(v3_add(lo, hi), 0.5);
    dGeomID box = dCreateBox(p->space, size.x, size.y, size.z);
    dGeomSetBody(box, b);
    dGeomSetOffsetPosition(box, centre.x, centre.y, centre.z);
    dGeomSetCategoryBits(box, CATEGORY_HULL_BOX);
    dGeomSetCollideBits(box, CATEGORY_HULL_BOX);
    dGeomDisable(box);
    p->boxes[handle] = box;
    dBodySetData(b, &p->pressed[handle]);
    dBodySetPosition(b, position.x, position.y, position.z);
    dQuaternion q = {rotation.w, rotation.x, rotation.y, rotation.z};
    dBodySetQuaternion(b, q);
    dBodySetAutoDisableFlag(b, 0);
    return handle;
}

int sc_physics_add_node(sc_physics *p, sc_vec3 position)
{
    if (p->body_count >= p->body_capacity)
        return -1;
    int handle = p->body_count++;
    physics_node *n = &p->nodes[handle];
    n->position = position;
    n->velocity = v3(0, 0, 0);
    n->held = 0;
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

void sc_physics_set_hull_contacts(sc_physics *p, int body, int on, double margin)
{
    dGeomID g = p->boxes[body];
    if (!g)
        return;
    if (on) {
        /* grown by the margin on every side: the contact is found before the hulls overlap */
        physics_hull *h = &p->hulls[body];
        double m = 2 * fmax(margin, 0.0);
        dGeomBoxSetLengths(g, h->points[21] - h->points[0] + m, h->points[22] - h->points[1] + m,
                           h->points[23] - h->points[2] + m);
    }
    if ((dGeomIsEnabled(g) != 0) == (on != 0))
        return;
    if (on)
        dGeomEnable(g);
    else
        dGeomDisable(g);
}

void sc_physics_set_held(sc_physics *p, int node, int held)
{
    p->nodes[node].held = held;
}

sc_vec3 sc_physics_position(const sc_physics *p, int body)
{
    if (!p->bodies[body])
        return p->nodes[body].position;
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
    if (!p->bodies[body])
        return p->nodes[body].velocity;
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
    if (!p->bodies[body]) {
        p->nodes[body].position = v;
        return;
    }
    dBodySetPosition(p->bodies[body], v.x, v.y, v.z);
}

void sc_physics_set_velocity(sc_physics *p, int body, sc_vec3 v)
{
    if (!p->bodies[body]) {
        p->nodes[body].velocity = v;
        return;
    }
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
    /* nothing to do unless one side is an awake body (a sleeping prop wakes when an awake body
       touches it: ODE enables bodies joined to awake ones) */
    if ((!ba || !dBodyIsEnabled(ba)) && (!bb || !dBodyIsEnabled(bb)))
        return;
    /* the material pair: geometric mean of the frictions, the larger restitution */
    const int *da = dGeomGetData(a), *db = dGeomGetData(b);
    int ma = da ? *da : 0, mb = db ? *db : 0;
    double mu = ma == mb ? p->friction[ma] : sqrt(p->friction[ma] * p->friction[mb]);
    double bounce = fmax(p->restitution[ma], p->restitution[mb]);
    /* two creatures' hulls push apart firmly: their thin boxes would otherwise sink a
       millimetre into one another for a frame or two */
    double erp = (dGeomGetCategoryBits(a) & CATEGORY_HULL_BOX) &&
                         (dGeomGetCategoryBits(b) & CATEGORY_HULL_BOX)
                     ? HULL_CONTACT_ERP
                     : CONTACT_ERP;
    dContactGeom geoms[PHYSICS_CONTACTS_PER_PAIR];
    int n = dCollide(a, b, PHYSICS_CONTACTS_PER_PAIR, geoms, sizeof(dContactGeom));
    /* two creatures pressing on each other: each hears of it (sc_physics_take_pressed; a hull
       body's data is its pressed flag). Only two creature boxes: the scene's meshes and the
       props keep ODE's default category, every bit set */
    if (n > 0 && dGeomGetCategoryBits(a) == CATEGORY_HULL_BOX &&
        dGeomGetCategoryBits(b) == CATEGORY_HULL_BOX) {
        *(uint8_t *)dBodyGetData(ba) = 1;
        *(uint8_t *)dBodyGetData(bb) = 1;
    }
    for (int i = 0; i < n; i++) {
        /* a degenerate contact (convex pairs can yield one) would poison the bodies' state */
        const dContactGeom *g = &geoms[i];
        double normal = sqrt(g->normal[0] * g->normal[0] + g->normal[1] * g->normal[1] +
                             g->normal[2] * g->normal[2]);
        if (!isfinite(g->pos[0]) || !isfinite(g->pos[1]) || !isfinite(g->pos[2]) ||
            !isfinite(g->depth) || !(fabs(normal - 1.0) < 1e-3))
            continue;
        dContact contact;
        memset(&contact, 0, sizeof contact);
        contact.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
        if (bounce > 0) {
            contact.surface.mode |= dContactBounce;
            contact.surface.bounce = bounce;
            contact.surface.bounce_vel = 0.05;
        }
        contact.surface.mu = mu;
        /* a prop also resists rolling and spinning on what it rests on, as real solids do:
           without it the facets of a convex rock on a mesh keep it turning slowly for ever */
        if ((ba && dBodyGetData(ba) == &prop_marker) || (bb && dBodyGetData(bb) == &prop_marker)) {
            contact.surface.mode |= dContactRolling;
            contact.surface.rho = contact.surface.rho2 = PROP_ROLLING_FRICTION;
            contact.surface.rhoN = PROP_ROLLING_FRICTION;
        }
        contact.surface.soft_erp = erp;
        contact.surface.soft_cfm = 1e-5;
        contact.geom = geoms[i];
        dJointID j = dJointCreateContact(p->world, p->contacts, &contact);
        dJointAttach(j, ba, bb);
    }
}

int sc_physics_take_pressed(sc_physics *p, int body)
{
    int pressed = p->pressed[body];
    p->pressed[body] = 0;
    return pressed;
}

int sc_physics_step(sc_physics *p, double dt)
{
    if (p->failed)
        return 0;
    jmp_buf guard;
    jmp_buf *outer = ode_guard;
    if (setjmp(guard)) {
        /* ODE gave up inside the step: its state is no longer trustworthy */
        ode_guard = outer;
        p->failed = 1;
        return 0;
    }
    ode_guard = &guard;
    /* ODE's quick step shuffles constraints with one process-wide generator: give each world its
       own stream so that worlds stay deterministic whatever else the process steps */
    dRandSetSeed(p->random_seed);
    dSpaceCollide(p->space, p, near_callback);
    dWorldQuickStep(p->world, dt);
    dJointGroupEmpty(p->contacts);
    /* the nodes that are not held move on as ODE moved a body without forces: the velocity
       gains dt * 0 / mass (which makes a -0 component +0), then the position gains dt * v */
    for (int i = 0; i < p->body_count; i++) {
        physics_node *n = &p->nodes[i];
        if (p->bodies[i] || n->held)
            continue;
        n->velocity = v3(n->velocity.x + 0.0, n->velocity.y + 0.0, n->velocity.z + 0.0);
        n->position = v3(n->position.x + dt * n->velocity.x, n->position.y + dt * n->velocity.y,
                         n->position.z + dt * n->velocity.z);
    }
    p->random_seed = dRandGetSeed();
    ode_guard = outer;
    return 1;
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
    for (int i = 0; i < p->prop_count; i++) {
        physics_prop *prop = &p->props[i];
        dGeomDestroy(prop->geom);
        if (prop->body)
            dBodyDestroy(prop->body);
        if (prop->mesh.data)
            dGeomTriMeshDataDestroy(prop->mesh.data);
        free(prop->mesh.vertices);
        free(prop->mesh.indices);
        free(prop->planes);
        free(prop->points);
        free(prop->polygons);
    }
    free(p->props);
    dSpaceDestroy(p->space);
    dWorldDestroy(p->world);
    free(p->bodies);
    free(p->nodes);
    free(p->geoms);
    free(p->hulls);
    free(p->boxes);
    free(p->pressed);
    free(p);
}

void sc_physics_set_material(sc_physics *p, int material, double friction, double restitution)
{
    p->friction[material] = friction;
    p->restitution[material] = restitution;
}

void sc_physics_set_mesh_material(sc_physics *p, int mesh, int material)
{
    p->meshes[mesh].material = material;
}

/* a convex hull for ODE from its triangles: every triangle a face, turned to face away from the
   centroid; points are shifted by -com */
static int build_convex(physics_prop *prop, const sc_prop_def *def, sc_vec3 com)
{
    int nv = def->vertex_count, nt = def->triangle_count;
    prop->points = malloc(sizeof(dReal) * 3 * (size_t)nv);
    prop->planes = malloc(sizeof(dReal) * 4 * (size_t)nt);
    prop->polygons = malloc(sizeof(unsigned) * 4 * (size_t)nt);
    if (!prop->points || !prop->planes || !prop->polygons)
        return 0;
    sc_vec3 centre = v3(0, 0, 0);
    for (int i = 0; i < nv; i++) {
        const double *v = def->positions + 3 * i;
        centre = v3_add(centre, v3(v[0], v[1], v[2]));
        prop->points[3 * i] = v[0] - com.x;
        prop->points[3 * i + 1] = v[1] - com.y;
        prop->points[3 * i + 2] = v[2] - com.z;
    }
    centre = v3_sub(v3_scale(centre, 1.0 / nv), com);
    for (int t = 0; t < nt; t++) {
        int i0 = def->triangles[3 * t], i1 = def->triangles[3 * t + 1],
            i2 = def->triangles[3 * t + 2];
        sc_vec3 a = v3(prop->points[3 * i0], prop->points[3 * i0 + 1], prop->points[3 * i0 + 2]);
        sc_vec3 b = v3(prop->points[3 * i1], prop->points[3 * i1 + 1], prop->points[3 * i1 + 2]);
        sc_vec3 c = v3(prop->points[3 * i2], prop->points[3 * i2 + 1], prop->points[3 * i2 + 2]);
        sc_vec3 n = v3_norm(v3_cross(v3_sub(b, a), v3_sub(c, a)));
        if (v3_dot(n, v3_sub(a, centre)) < 0) {
            int swap = i1;
            i1 = i2;
            i2 = swap;
            n = v3_scale(n, -1);
        }
        prop->planes[4 * t] = n.x;
        prop->planes[4 * t + 1] = n.y;
        prop->planes[4 * t + 2] = n.z;
        prop->planes[4 * t + 3] = v3_dot(n, a);
        prop->polygons[4 * t] = 3;
        prop->polygons[4 * t + 1] = (unsigned)i0;
        prop->polygons[4 * t + 2] = (unsigned)i1;
        prop->polygons[4 * t + 3] = (unsigned)i2;
    }
    return 1;
}

/* centre of mass of a closed triangle mesh of uniform density (signed tetrahedra) */
static sc_vec3 mesh_centroid(const sc_prop_def *def)
{
    sc_vec3 o = v3(def->positions[0], def->positions[1], def->positions[2]);
    sc_vec3 sum = v3(0, 0, 0);
    double volume = 0;
    for (int t = 0; t < def->triangle_count; t++) {
        const int32_t *tri = def->triangles + 3 * t;
        const double *pa = def->positions + 3 * tri[0], *pb = def->positions + 3 * tri[1],
                     *pc = def->positions + 3 * tri[2];
        sc_vec3 a = v3(pa[0], pa[1], pa[2]), b = v3(pb[0], pb[1], pb[2]),
                c = v3(pc[0], pc[1], pc[2]);
        double v = v3_dot(v3_sub(a, o), v3_cross(v3_sub(b, o), v3_sub(c, o))) / 6.0;
        sum = v3_madd(sum, v3_add(v3_add(o, a), v3_add(b, c)), v / 4.0);
        volume += v;
    }
    if (fabs(volume) < 1e-15)
        return v3(0, 0, 0);
    return v3_scale(sum, 1.0 / volume);
}

sc_status sc_physics_add_prop(sc_physics *p, const sc_prop_def *def, int capacity, int *out_id,
                              char *err, size_t err_len)
{
    if (!p->props) {
        p->props = calloc((size_t)capacity, sizeof *p->props);
        if (!p->props)
            return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory adding a prop");
        p->prop_capacity = capacity;
    }
    if (p->prop_count >= p->prop_capacity)
        return sc_fail(SC_ERR_INVALID, err, err_len, "more than %d props", p->prop_capacity);
    physics_prop *prop = &p->props[p->prop_count];
    memset(prop, 0, sizeof *prop);
    sc_vec3 s = def->size;
    sc_vec3 lo = v3(1e300, 1e300, 1e300), hi = v3(-1e300, -1e300, -1e300);
    switch (def->shape) {
    case SC_SHAPE_BOX:
        prop->geom = dCreateBox(p->space, s.x, s.y, s.z);
        break;
    case SC_SHAPE_SPHERE:
        prop->geom = dCreateSphere(p->space, s.x);
        break;
    case SC_SHAPE_CAPSULE:
        prop->geom = dCreateCapsule(p->space, s.x, s.z);
        break;
    case SC_SHAPE_CYLINDER:
        prop->geom = dCreateCylinder(p->space, s.x, s.z);
        break;
    case SC_SHAPE_CONVEX:
        if (def->dynamic)
            prop->com = mesh_centroid(def);
        if (!build_convex(prop, def, prop->com)) {
            free(prop->planes);
            free(prop->points);
            free(prop->polygons);
            return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory adding a prop");
        }
        prop->geom = dCreateConvex(p->space, prop->planes, (unsigned)def->triangle_count,
                                   prop->points, (unsigned)def->vertex_count, prop->polygons);
        for (int i = 0; i < def->vertex_count; i++) {
            sc_vec3 v = v3(prop->points[3 * i], prop->points[3 * i + 1], prop->points[3 * i + 2]);
            lo = v3(fmin(lo.x, v.x), fmin(lo.y, v.y), fmin(lo.z, v.z));
            hi = v3(fmax(hi.x, v.x), fmax(hi.y, v.y), fmax(hi.z, v.z));
        }
        break;
    case SC_SHAPE_MESH: {
        physics_mesh *m = &prop->mesh;
        m->vertices = malloc(sizeof(double) * 3 * (size_t)def->vertex_count);
        m->indices = malloc(sizeof(dTriIndex) * 3 * (size_t)def->triangle_count);
        if (!m->vertices || !m->indices) {
            free(m->vertices);
            free(m->indices);
            m->vertices = NULL;
            m->indices = NULL;
            return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory adding a prop");
        }
        memcpy(m->vertices, def->positions, sizeof(double) * 3 * (size_t)def->vertex_count);
        for (int i = 0; i < 3 * def->triangle_count; i++)
            m->indices[i] = (dTriIndex)def->triangles[i];
        m->data = dGeomTriMeshDataCreate();
        dGeomTriMeshDataBuildDouble(m->data, m->vertices, 3 * sizeof(double), def->vertex_count,
                                    m->indices, 3 * def->triangle_count, 3 * sizeof(dTriIndex));
        dGeomTriMeshDataPreprocess2(m->data, 1U << dTRIDATAPREPROCESS_BUILD_FACE_ANGLES, NULL);
        prop->geom = dCreateTriMesh(p->space, m->data, NULL, NULL, NULL);
        break;
    }
    }
    prop->material = def->material;
    dGeomSetData(prop->geom, &prop->material);
    dGeomSetCollideBits(prop->geom, ~CATEGORY_HULL_BOX);
    dQuaternion q = {def->rotation.w, def->rotation.x, def->rotation.y, def->rotation.z};
    sc_vec3 at = v3_add(def->position, quat_rotate(def->rotation, prop->com));
    if (def->dynamic) {
        dMass mass;
        switch (def->shape) {
        case SC_SHAPE_SPHERE:
            dMassSetSphereTotal(&mass, def->mass, s.x);
            break;
        case SC_SHAPE_CAPSULE:
            dMassSetCapsuleTotal(&mass, def->mass, 3, s.x, s.z);
            break;
        case SC_SHAPE_CYLINDER:
            dMassSetCylinderTotal(&mass, def->mass, 3, s.x, s.z);
            break;
        case SC_SHAPE_CONVEX:
            /* a hull's inertia is taken as that of its bounding box about its centre of mass */
            dMassSetBoxTotal(&mass, def->mass, fmax(hi.x - lo.x, 1e-6), fmax(hi.y - lo.y, 1e-6),
                             fmax(hi.z - lo.z, 1e-6));
            break;
        default:
            dMassSetBoxTotal(&mass, def->mass, s.x, s.y, s.z);
            break;
        }
        prop->body = dBodyCreate(p->world);
        dBodySetMass(prop->body, &mass);
        dGeomSetBody(prop->geom, prop->body);
        dBodySetPosition(prop->body, at.x, at.y, at.z);
        dBodySetQuaternion(prop->body, q);
        /* props at rest go to sleep, so that a settled pile costs nothing and does not creep */
        dBodySetAutoDisableFlag(prop->body, 1);
        dBodySetAutoDisableSteps(prop->body, 20);
        dBodySetData(prop->body, &prop_marker);
    } else {
        dGeomSetPosition(prop->geom, at.x, at.y, at.z);
        dGeomSetQuaternion(prop->geom, q);
    }
    *out_id = p->prop_count++;
    /* the step's working memory grows with the bodies: reserve it now, not while stepping */
    dWorldStepReserveInfo reserve = {
        sizeof reserve, 1.5f, 4096u * (unsigned)(p->body_capacity + p->prop_count) + 262144u};
    dWorldSetStepMemoryReservationPolicy(p->world, &reserve);
    return SC_OK;
}

int sc_physics_prop_dynamic(const sc_physics *p, int prop)
{
    return p->props[prop].body != NULL;
}

int sc_physics_prop_awake(const sc_physics *p, int prop)
{
    return p->props[prop].body && dBodyIsEnabled(p->props[prop].body);
}

void sc_physics_prop_pose(const sc_physics *p, int prop, sc_vec3 *position, sc_quat *rotation)
{
    const physics_prop *pr = &p->props[prop];
    const dReal *v, *q;
    if (pr->body) {
        v = dBodyGetPosition(pr->body);
        q = dBodyGetQuaternion(pr->body);
    } else {
        v = dGeomGetPosition(pr->geom);
        dQuaternion gq;
        dGeomGetQuaternion(pr->geom, gq);
        *rotation = quat(gq[0], gq[1], gq[2], gq[3]);
        *position = v3_sub(v3(v[0], v[1], v[2]), quat_rotate(*rotation, pr->com));
        return;
    }
    *rotation = quat(q[0], q[1], q[2], q[3]);
    *position = v3_sub(v3(v[0], v[1], v[2]), quat_rotate(*rotation, pr->com));
}

sc_vec3 sc_physics_prop_point_velocity(const sc_physics *p, int prop, sc_vec3 point)
{
    const physics_prop *pr = &p->props[prop];
    if (!pr->body)
        return v3(0, 0, 0);
    dVector3 v;
    dBodyGetPointVel(pr->body, point.x, point.y, point.z, v);
    return v3(v[0], v[1], v[2]);
}

void sc_physics_prop_add_force_at(sc_physics *p, int prop, sc_vec3 force, sc_vec3 point)
{
    dBodyID b = p->props[prop].body;
    if (!b)
        return;
    dBodyEnable(b);
    dBodyAddForceAtPos(b, force.x, force.y, force.z, point.x, point.y, point.z);
}

void sc_physics_prop_set_velocity(sc_physics *p, int prop, sc_vec3 linear, sc_vec3 angular)
{
    dBodyID b = p->props[prop].body;
    if (!b)
        return;
    dBodyEnable(b);
    dBodySetLinearVel(b, linear.x, linear.y, linear.z);
    dBodySetAngularVel(b, angular.x, angular.y, angular.z);
}
