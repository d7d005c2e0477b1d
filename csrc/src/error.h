/* Private: writing messages into a caller's error buffer. */
#ifndef SCUTTLE_ERROR_H
#define SCUTTLE_ERROR_H

#include <stddef.h>

#include "scuttle/base.h"

/* formats a one-line message into err (if any) and returns status */
sc_status sc_fail(sc_status status, char *err, size_t err_len, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

#endif
