/* Scuttle skeletons: OGRE XML .skeleton files read and written with libxml2. */
#ifndef SCUTTLE_SKELETON_H
#define SCUTTLE_SKELETON_H

#include "scuttle/base.h"

#ifdef __cplusplus
extern "C" {
#endif

/** One bone of a skeleton, its transform local to its parent, in the core's Z-up frame. */
typedef struct sc_bone {
    char *name;       /* owned, NUL-terminated, unique within the skeleton */
    int id;           /* the file's bone id (kept for round trips) */
    int parent;       /* index into sc_skeleton.bones, or -1 for a root */
    sc_vec3 position; /* rest position relative to the parent, metres */
    sc_quat rotation; /* rest rotation relative to the parent */
    sc_vec3 scale;    /* rest scale, (1,1,1) when the file gives none */
} sc_bone;

/** A skeleton: bones in file order, parents before or after children as the file has them. */
typedef struct sc_skeleton {
    int bone_count;
    sc_bone *bones;
    int animation_count; /* animations present in the file (read past, not kept) */
} sc_skeleton;

/** A signed coordinate axis used to describe a file's convention. */
typedef enum sc_axis {
    SC_AXIS_POS_X = 0,
    SC_AXIS_POS_Y,
    SC_AXIS_POS_Z,
    SC_AXIS_NEG_X,
    SC_AXIS_NEG_Y,
    SC_AXIS_NEG_Z
} sc_axis;

/** How a file's axes map onto the core's: file_up becomes +Z, file_forward becomes +Y,
 * right-handed. */
typedef struct sc_axis_def {
    sc_axis file_up;      /* OGRE convention: +Y */
    sc_axis file_forward; /* OGRE convention: -Z */
} sc_axis_def;

/** Returns OGRE's convention (up +Y, forward -Z), which maps (x, y, z) to (x, -z, y). */
sc_axis_def sc_default_axis_def(void);

/** Parses an axis name such as "+Y", "-z" or "Y" into *out; returns SC_ERR_INVALID otherwise. */
sc_status sc_axis_parse(const char *text, sc_axis *out);

/** Loads NAME.skeleton.xml into a new skeleton converted to Z up; errors name file and line. */
sc_status sc_skeleton_load_xml(const char *path, const sc_axis_def *axes, sc_skeleton **out,
                               char *err, size_t err_len);

/** Parses skeleton XML from memory; source_name is used in error messages. */
sc_status sc_skeleton_parse_xml(const char *data, size_t size, const char *source_name,
                                const sc_axis_def *axes, sc_skeleton **out, char *err,
                                size_t err_len);

/** Writes a skeleton as OGRE XML (converted back to the file convention), readable by
 * OgreXMLConverter. */
sc_status sc_skeleton_save_xml(const sc_skeleton *skeleton, const char *path,
                               const sc_axis_def *axes, char *err, size_t err_len);

/** Builds a skeleton from arrays (Z up): names[n], parents[n] (-1 root), positions[3n],
 * rotations[4n] wxyz. */
sc_status sc_skeleton_from_arrays(int bone_count, const char *const *names, const int *parents,
                                  const double *positions, const double *rotations,
                                  sc_skeleton **out, char *err, size_t err_len);

/** Returns the index of the bone with this name, or -1. */
int sc_skeleton_find(const sc_skeleton *skeleton, const char *name);

/** Frees a skeleton and its names; NULL is allowed. */
void sc_skeleton_free(sc_skeleton *skeleton);

#ifdef __cplusplus
}
#endif

#endif
