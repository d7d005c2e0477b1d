/* Scuttle core: shared value types, status codes and error-buffer conventions. */
#ifndef SCUTTLE_BASE_H
#define SCUTTLE_BASE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Status code returned by every fallible Scuttle call; SC_OK is zero. */
typedef enum sc_status {
    SC_OK = 0,
    SC_ERR_IO = 1,      /* a file could not be read or written */
    SC_ERR_PARSE = 2,   /* a file or buffer is not well formed */
    SC_ERR_INVALID = 3, /* a value is out of range or inconsistent */
    SC_ERR_NOMEM = 4,   /* an allocation failed */
    SC_ERR_STATE = 5,   /* a call was made in the wrong order (e.g. before commit) */
    SC_ERR_ENGINE = 6   /* ODE or Embree reported a failure */
} sc_status;

/** A 3-vector in metres (world or local frame as documented per use). */
typedef struct sc_vec3 {
    double x, y, z;
} sc_vec3;

/** A unit quaternion, scalar first (w, x, y, z), as Blender stores rotation_quaternion. */
typedef struct sc_quat {
    double w, x, y, z;
} sc_quat;

/** Maximum number of legs a creature may have (octopods). */
#define SC_MAX_LEGS 8

/** Maximum number of jointed segments in one leg chain, end effector excluded. */
#define SC_MAX_LEG_JOINTS 6

/** Returns a short English name for a status code (never NULL). */
const char *sc_status_name(sc_status status);

/** Returns the library version string, e.g. "0.1.0". */
const char *sc_version(void);

#ifdef __cplusplus
}
#endif

#endif
