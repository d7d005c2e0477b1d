/* libFuzzer target: the OGRE XML skeleton parser must reject or accept any bytes without crashing.
 */
#include <stddef.h>
#include <stdint.h>

#include "scuttle/skeleton.h"

/** Parses one input as a skeleton file and frees whatever came out. */
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[256];
    sc_skeleton *s = NULL;
    sc_status st = sc_skeleton_parse_xml((const char *)data, size, "fuzz.skeleton.xml", NULL, &s,
                                         err, sizeof err);
    if (st == SC_OK && s) {
        /* touch every bone so a bad parent index or name shows up under the sanitizers */
        for (int i = 0; i < s->bone_count; i++) {
            const sc_bone *b = &s->bones[i];
            if (sc_skeleton_find(s, b->name) != i || b->parent < -1 || b->parent >= s->bone_count)
                __builtin_trap();
        }
    }
    sc_skeleton_free(s);
    return 0;
}
