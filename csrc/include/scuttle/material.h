/* Scuttle materials: physical properties of surfaces and how feet and bodies meet them. */
#ifndef SCUTTLE_MATERIAL_H
#define SCUTTLE_MATERIAL_H

#include "scuttle/world.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Longest material name, in bytes, without the terminating zero. */
#define SC_MATERIAL_NAME_MAX 63

/** Most materials a world holds, the default one included. */
#define SC_MAX_MATERIALS 64

/** A surface material; get defaults from sc_default_material_def(). */
typedef struct sc_material_def {
    char name[SC_MATERIAL_NAME_MAX + 1];
    double friction;       /* Coulomb friction of body contacts (pairs: geometric mean) */
    double restitution;    /* bounce of body contacts, 0..1 (pairs: the larger) */
    double adhesion;       /* newtons each anchored foot holds against pulling off */
    double slip_angle_deg; /* a foot striking a surface steeper than this slides off it */
    double dust;           /* dust kicked up per strike, per m/s of impact speed */
} sc_material_def;

/** Returns the default material ("default": friction 0.8, no bounce, 1000 N adhesion, no slip,
 * no dust). */
sc_material_def sc_default_material_def(void);

/** Adds a material to the world (before or after commit); *out_id is its id (0 is the default).
 */
sc_status sc_world_add_material(sc_world *world, const sc_material_def *def, int *out_id, char *err,
                                size_t err_len);

/** Returns the id of the material named name (ASCII case-insensitive), or -1. */
int sc_world_find_material(const sc_world *world, const char *name);

/** Returns the number of materials, the default one included. */
int sc_world_material_count(const sc_world *world);

/** Gives the static mesh added mesh-th (from 0) a material. */
sc_status sc_world_set_mesh_material(sc_world *world, int mesh, int material, char *err,
                                     size_t err_len);

/** Returns the number of static meshes added so far. */
int sc_world_mesh_count(const sc_world *world);

/** A foot striking a dusty surface during the last sc_world_step. */
typedef struct sc_strike {
    int creature;       /* creature id */
    int leg;            /* leg index */
    int material;       /* material of the surface struck */
    double position[3]; /* where, world */
    double normal[3];   /* the surface normal there */
    double speed;       /* impact speed of the foot, m/s */
    double amount;      /* dust kicked up: material dust times speed */
} sc_strike;

/** Returns the number of dusty strikes during the last sc_world_step. */
int sc_world_strike_count(const sc_world *world);

/** Copies up to capacity strikes of the last step into out; returns how many were copied. */
int sc_world_read_strikes(const sc_world *world, sc_strike *out, int capacity);

/** Copies strike index (0 .. sc_world_strike_count - 1) of the last step into *out. */
sc_status sc_world_read_strikes_at(const sc_world *world, int index, sc_strike *out);

#ifdef __cplusplus
}
#endif

#endif
