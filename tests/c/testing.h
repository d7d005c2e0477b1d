/* A tiny test harness: checks count failures, the run ends with "N passed, N failed". */
#ifndef SCUTTLE_TESTING_H
#define SCUTTLE_TESTING_H

#include <stdio.h>

/** Number of checks that passed and failed so far in this executable. */
extern int sc_test_passed, sc_test_failed;

/** Records one check; prints the failing expression with file and line. */
#define CHECK(cond)                                                                                \
    do {                                                                                           \
        if (cond) {                                                                                \
            sc_test_passed++;                                                                      \
        } else {                                                                                   \
            sc_test_failed++;                                                                      \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);               \
        }                                                                                          \
    } while (0)

/** Records a check with a printf-style explanation on failure. */
#define CHECKF(cond, ...)                                                                          \
    do {                                                                                           \
        if (cond) {                                                                                \
            sc_test_passed++;                                                                      \
        } else {                                                                                   \
            sc_test_failed++;                                                                      \
            fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond);               \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fputc('\n', stderr);                                                                   \
        }                                                                                          \
    } while (0)

/** Prints the summary line and returns the process exit code. */
int sc_test_finish(const char *suite);

/** Returns the repository root (SCUTTLE_ROOT, else "."), for paths to rigs/ and presets/. */
const char *sc_test_root(void);

/** Joins the repository root and a relative path into a static buffer. */
const char *sc_test_path(const char *relative);

#endif
