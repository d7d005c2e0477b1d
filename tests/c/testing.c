/* The tiny test harness behind testing.h. */
#include "testing.h"

#include <stdlib.h>

int sc_test_passed, sc_test_failed;

int sc_test_finish(const char *suite)
{
    printf("%s: %d passed, %d failed\n", suite, sc_test_passed, sc_test_failed);
    return sc_test_failed == 0 && sc_test_passed > 0 ? 0 : 1;
}

const char *sc_test_root(void)
{
    const char *root = getenv("SCUTTLE_ROOT");
    return root && *root ? root : ".";
}

const char *sc_test_path(const char *relative)
{
    static char buffer[4096];
    snprintf(buffer, sizeof buffer, "%s/%s", sc_test_root(), relative);
    return buffer;
}
