/* libFuzzer target: the JSON attribute loader must accept or reject any bytes without crashing,
   and what it accepts must validate, while errors are single positioned lines. */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "scuttle/attributes.h"

/** Parses one input as a preset and checks the result or the message. */
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sc_attributes out, before;
    memset(&out, 0xA5, sizeof out);
    before = out;
    char err[256];
    memset(err, 0, sizeof err);
    sc_status st =
        sc_attributes_parse_json((const char *)data, size, "fuzz.json", &out, err, sizeof err);
    if (st == SC_OK) {
        /* an accepted preset is valid, and every joint can be found by its segment */
        if (sc_attributes_validate(&out, err, sizeof err) != SC_OK)
            __builtin_trap();
        for (int l = 0; l < out.leg_count; l++)
            for (int j = 0; j < out.legs[l].joint_count; j++)
                if (sc_attributes_joint(&out, l, out.legs[l].joints[j].segment) !=
                    &out.legs[l].joints[j])
                    __builtin_trap();
    } else {
        /* a failure leaves *out alone and says where, on one line */
        if (memcmp(&out, &before, sizeof out) != 0)
            __builtin_trap();
        if (strncmp(err, "fuzz.json:", 10) != 0 || memchr(err, '\n', sizeof err))
            __builtin_trap();
        if (st != SC_ERR_PARSE && st != SC_ERR_INVALID)
            __builtin_trap();
    }
    /* a tiny buffer is cut, never overrun */
    char tiny[8];
    memset(tiny, 'x', sizeof tiny);
    sc_attributes_parse_json((const char *)data, size, "fuzz.json", &out, tiny, 5);
    if (tiny[5] != 'x' || tiny[6] != 'x' || tiny[7] != 'x')
        __builtin_trap();
    return 0;
}
