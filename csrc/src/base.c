/* Status names, the version string and the error-buffer helper. */
#include <stdarg.h>
#include <stdio.h>

#include "error.h"
#include "scuttle/base.h"

const char *sc_status_name(sc_status status)
{
    switch (status) {
    case SC_OK:
        return "ok";
    case SC_ERR_IO:
        return "i/o error";
    case SC_ERR_PARSE:
        return "parse error";
    case SC_ERR_INVALID:
        return "invalid value";
    case SC_ERR_NOMEM:
        return "out of memory";
    case SC_ERR_STATE:
        return "wrong state";
    case SC_ERR_ENGINE:
        return "engine error";
    }
    return "unknown status";
}

const char *sc_version(void)
{
    return SCUTTLE_VERSION;
}

sc_status sc_fail(sc_status status, char *err, size_t err_len, const char *fmt, ...)
{
    if (err && err_len > 0) {
        va_list args;
        va_start(args, fmt);
        vsnprintf(err, err_len, fmt, args);
        va_end(args);
    }
    return status;
}
