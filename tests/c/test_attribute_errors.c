/* Bad attribute presets: each error names the file, the line:column of the offending value and
   its key path, from files and from memory, and leaves the output untouched. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "scuttle/attributes.h"
#include "testing.h"

typedef struct bad_case {
    const char *name;
    const char *json;
    size_t size; /* 0: strlen(json) */
    sc_status status;
    const char *expected; /* what follows "SOURCE:" in the message (a prefix of it) */
} bad_case;

/* positions are 1-based line:column of the value (or key) at fault, counted by hand */
static const bad_case cases[] = {
    /* range errors, positioned at the value */
    {"per_leg MaxStride 0",
     "{\n  \"species\": \"x\",\n  \"legs\": 8,\n  \"per_leg\": {\n    \"L1\": {\"MaxStride\": 0}\n "
     " }\n}\n",
     0, SC_ERR_INVALID, "5:25: per_leg.L1.MaxStride: must be > 0"},
    {"leg_defaults MaxHeight < 0",
     "{\"species\": \"x\", \"legs\": 6,\n \"leg_defaults\": {\"MaxHeight\": -0.5}}", 0,
     SC_ERR_INVALID, "2:32: leg_defaults.MaxHeight: must be > 0"},
    {"MaxSpeed 0", "{\n  \"species\": \"x\",\n  \"legs\": 8,\n  \"MaxSpeed\": 0\n}", 0,
     SC_ERR_INVALID, "4:15: MaxSpeed: must be > 0"},
    {"initOrientBias < 1", "{\"species\": \"x\", \"legs\": 8, \"initOrientBias\": 0.5}", 0,
     SC_ERR_INVALID, "1:47: initOrientBias: must be >= 1"},
    {"initOrientSens < 0", "{\"species\": \"x\", \"legs\": 8, \"initOrientSens\": -1}", 0,
     SC_ERR_INVALID, "1:47: initOrientSens: must be >= 0"},
    {"mass 0", "{\"species\": \"x\", \"legs\": 8, \"mass\": 0.0}", 0, SC_ERR_INVALID,
     "1:37: mass: must be > 0"},
    {"number overflow", "{\"species\": \"x\", \"legs\": 8, \"initElev\": 1e400}", 0, SC_ERR_INVALID,
     "1:41: initElev: number out of range"},
    {"legs 7", "{\"species\": \"x\",\n   \"legs\": 7}", 0, SC_ERR_INVALID,
     "2:12: legs: must be 6 or 8"},
    {"legs 8.5", "{\"species\": \"x\", \"legs\": 8.5}", 0, SC_ERR_INVALID,
     "1:26: legs: must be 6 or 8"},
    {"gait for the wrong leg count",
     "{\n  \"species\": \"x\",\n  \"legs\": 6,\n  \"gait\": \"wave\"\n}", 0, SC_ERR_INVALID,
     "4:11: gait: \"wave\" is a gait for 8 legs, but legs is 6"},
    {"octopod with tripod", "{\"species\": \"x\", \"legs\": 8, \"gait\": \"tripod\"}", 0,
     SC_ERR_INVALID, "1:37: gait: \"tripod\" is a gait for 6 legs, but legs is 8"},
    {"unknown gait", "{\"species\": \"x\", \"legs\": 8, \"gait\": \"gallop\"}", 0, SC_ERR_INVALID,
     "1:37: gait: unknown gait \"gallop\""},
    {"limits min > 0",
     "{\"species\": \"x\", \"legs\": 8, \"leg_defaults\": {\"joints\": {\n  \"tibia\": "
     "{\"limits\": [5, 40]}}}}",
     0, SC_ERR_INVALID, "2:24: leg_defaults.joints.tibia.limits: min must be <= 0"},
    {"limits max < 0",
     "{\"species\": \"x\", \"legs\": 6, \"per_leg\": {\"R3\": {\"joints\": {\"femur\": {\n  "
     "\"limits\": [-10, -1]}}}}}",
     0, SC_ERR_INVALID, "2:19: per_leg.R3.joints.femur.limits: max must be >= 0"},
    {"limits below -180",
     "{\"species\": \"x\", \"legs\": 8, \"leg_defaults\": {\"joints\": {\n  \"coxa\": {\"limits\": "
     "[-190, 10]}}}}",
     0, SC_ERR_INVALID, "2:23: leg_defaults.joints.coxa.limits: min must be >= -180"},
    {"limits above 180",
     "{\"species\": \"x\", \"legs\": 8, \"leg_defaults\": {\"joints\": {\n  \"coxa\": {\"limits\": "
     "[-10, 200]}}}}",
     0, SC_ERR_INVALID, "2:28: leg_defaults.joints.coxa.limits: max must be <= 180"},
    {"axis zero",
     "{\"species\": \"x\", \"legs\": 8, \"leg_defaults\": {\"joints\": {\n  \"coxa\": {\"axis\": "
     "[0, 0, 0]}}}}",
     0, SC_ERR_INVALID, "2:20: leg_defaults.joints.coxa.axis: must not be the zero vector"},
    {"stiffness 0",
     "{\"species\": \"x\", \"legs\": 8, \"per_leg\": {\"L4\": {\"joints\": {\n  \"metatarsus\": "
     "{\"stiffness\": 0}}}}}",
     0, SC_ERR_INVALID, "2:31: per_leg.L4.joints.metatarsus.stiffness: must be > 0"},
    {"escaped key still checked", "{\"species\": \"x\", \"legs\": 8, \"Max\\u0053peed\": -2}", 0,
     SC_ERR_INVALID, "1:46: MaxSpeed: must be > 0"},
    {"species too long", "{\"species\": \"abcdefghijklmnopqrstuvwxyz0123456\", \"legs\": 8}", 0,
     SC_ERR_INVALID, "1:13: species: longer than 31 bytes"},
    {"species empty", "{\"species\": \"\", \"legs\": 8}", 0, SC_ERR_INVALID,
     "1:13: species: must not be empty"},
    {"species control character", "{\"species\": \"a\\nb\", \"legs\": 8}", 0, SC_ERR_INVALID,
     "1:13: species: must not contain control characters"},

    /* schema errors: unknown keys, wrong types, missing keys */
    {"unknown root key", "{\n  \"species\": \"x\",\n  \"legs\": 8,\n  \"MaxSped\": 0.3\n}", 0,
     SC_ERR_PARSE, "4:3: MaxSped: unknown key \"MaxSped\" (expected species, legs, MaxSpeed"},
    {"unknown leg key", "{\"species\":\"x\",\"legs\":8,\"per_leg\":{\"R2\":{\"MaxStrid\":0.01}}}",
     0, SC_ERR_PARSE,
     "1:42: per_leg.R2.MaxStrid: unknown key \"MaxStrid\" (expected MaxStride, MaxHeight, joints)"},
    {"unknown leg for 6 legs", "{\"species\": \"x\", \"legs\": 6, \"per_leg\": {\"L4\": {}}}", 0,
     SC_ERR_PARSE, "1:41: per_leg.L4: unknown key \"L4\" (expected L1, L2, L3, R1, R2, R3)"},
    {"insect segment on a spider",
     "{\"species\": \"x\", \"legs\": 8, \"leg_defaults\": {\"joints\": {\"tarsus\": {}}}}", 0,
     SC_ERR_PARSE,
     "1:57: leg_defaults.joints.tarsus: unknown key \"tarsus\" (expected coxa, femur, tibia, "
     "metatarsus)"},
    {"unknown joint key",
     "{\"species\": \"x\", \"legs\": 6, \"leg_defaults\": {\"joints\": {\"tarsus\": {\"limit\": "
     "[0, 1]}}}}",
     0, SC_ERR_PARSE,
     "1:68: leg_defaults.joints.tarsus.limit: unknown key \"limit\" (expected axis, limits, "
     "stiffness)"},
    {"comment key", "{\"_comment\": \"no\", \"species\": \"x\", \"legs\": 8}", 0, SC_ERR_PARSE,
     "1:2: _comment: unknown key \"_comment\""},
    {"duplicate key", "{\"legs\": 8, \"species\": \"x\", \"legs\": 8}", 0, SC_ERR_PARSE,
     "1:29: legs: duplicate key \"legs\""},
    {"duplicate leg",
     "{\"species\": \"x\", \"legs\": 8, \"per_leg\": {\"L1\": {}, \"L\\u0031\": {}}}", 0,
     SC_ERR_PARSE, "1:51: per_leg.L1: duplicate key \"L1\""},
    {"mass is a string", "{\n  \"species\": \"x\",\n  \"legs\": 8,\n  \"mass\": \"heavy\"\n}", 0,
     SC_ERR_PARSE, "4:11: mass: expected a number, got a string"},
    {"MaxSpeed is null", "{\"species\": \"x\", \"legs\": 8, \"MaxSpeed\": null}", 0, SC_ERR_PARSE,
     "1:41: MaxSpeed: expected a number, got null"},
    {"MaxSpeed is a boolean", "{\"species\": \"x\", \"legs\": 8, \"MaxSpeed\": true}", 0,
     SC_ERR_PARSE, "1:41: MaxSpeed: expected a number, got a boolean"},
    {"legs is a string", "{\"species\":\"x\",\"legs\":\"8\"}", 0, SC_ERR_PARSE,
     "1:23: legs: expected a number, got a string"},
    {"species is a number", "{\"species\": 3, \"legs\": 8}", 0, SC_ERR_PARSE,
     "1:13: species: expected a string, got a number"},
    {"gait is an array", "{\"species\": \"x\", \"legs\": 8, \"gait\": [\"wave\"]}", 0, SC_ERR_PARSE,
     "1:37: gait: expected a string, got an array"},
    {"leg_defaults is an array", "{\"species\":\"x\",\"legs\":8,\"leg_defaults\":[1]}", 0,
     SC_ERR_PARSE, "1:40: leg_defaults: expected an object, got an array"},
    {"per_leg entry is a number", "{\"species\": \"x\", \"legs\": 8, \"per_leg\": {\"L1\": 0.02}}",
     0, SC_ERR_PARSE, "1:47: per_leg.L1: expected an object, got a number"},
    {"axis element is a string",
     "{\"species\": \"x\", \"legs\": 8, \"leg_defaults\": {\"joints\": {\n  \"femur\": {\"axis\": "
     "[0, \"1\", 0]}}}}",
     0, SC_ERR_PARSE, "2:25: leg_defaults.joints.femur.axis[1]: expected a number, got a string"},
    {"axis too short",
     "{\"species\": \"x\", \"legs\": 8, \"leg_defaults\": {\"joints\": {\n  \"femur\": {\"axis\": "
     "[0, 1]}}}}",
     0, SC_ERR_PARSE,
     "2:21: leg_defaults.joints.femur.axis: expected an array of 3 numbers, got 2 elements"},
    {"limits one element",
     "{\"species\": \"x\", \"legs\": 8, \"leg_defaults\": {\"joints\": {\n  \"femur\": "
     "{\"limits\": [-10]}}}}",
     0, SC_ERR_PARSE,
     "2:23: leg_defaults.joints.femur.limits: expected an array of 2 numbers, got 1 element"},
    {"legs missing", "{\"species\":\"x\"}", 0, SC_ERR_PARSE, "1:1: legs: missing required key"},
    {"species missing", "  {\"legs\": 6}", 0, SC_ERR_PARSE, "1:3: species: missing required key"},
    {"root is an array", "[1, 2]", 0, SC_ERR_PARSE,
     "1:1: (root): expected an object, got an array"},

    /* syntax errors, positioned where the text stops being JSON */
    {"truncated file", "{\"species\": \"x\", \"legs\": 8,\n  \"per_leg\": {", 0, SC_ERR_PARSE,
     "2:15: syntax error: unexpected end of file"},
    {"truncated after a number", "{\"species\": \"x\", \"legs\": 8", 0, SC_ERR_PARSE,
     "1:27: syntax error: unexpected end of file"},
    {"trailing comma", "{\n  \"species\": \"x\",\n  \"legs\": 8,\n}\n", 0, SC_ERR_PARSE,
     "3:12: syntax error: trailing comma"},
    {"trailing comma in an array",
     "{\"species\": \"x\", \"legs\": 8, \"leg_defaults\": {\"joints\": {\"coxa\": {\"axis\": [0, "
     "0, 1,]}}}}",
     0, SC_ERR_PARSE, "1:82: syntax error: trailing comma"},
    {"missing comma", "{\"species\": \"x\" \"legs\": 8}", 0, SC_ERR_PARSE, "1:17: syntax error"},
    {"missing comma in an array", "[1 2]", 0, SC_ERR_PARSE, "1:4: syntax error"},
    {"double comma", "{\"species\": \"x\",, \"legs\": 8}", 0, SC_ERR_PARSE, "1:17: syntax error"},
    {"missing value", "{\n  \"species\": \"x\",\n  \"legs\": ,\n}\n", 0, SC_ERR_PARSE,
     "3:11: syntax error: expected a value"},
    {"missing colon", "{\"species\" \"x\"}", 0, SC_ERR_PARSE, "1:12: syntax error"},
    {"empty input", "", 0, SC_ERR_PARSE, "1:1: syntax error"},
    {"whitespace only", "  \n ", 0, SC_ERR_PARSE, "2:2: syntax error"},
    {"unterminated string", "{\"species\": \"x", 0, SC_ERR_PARSE,
     "1:13: syntax error: unterminated string"},
    {"bad escape", "{\"species\": \"a\\qb\", \"legs\": 8}", 0, SC_ERR_PARSE,
     "1:15: syntax error: invalid escape"},
    {"bad \\u escape", "{\"species\": \"a\\u12g4\", \"legs\": 8}", 0, SC_ERR_PARSE,
     "1:15: syntax error: invalid \\u escape"},
    {"lone surrogate", "{\"species\": \"a\\ud800\", \"legs\": 8}", 0, SC_ERR_PARSE,
     "1:15: syntax error: unpaired surrogate"},
    {"escaped NUL", "{\"species\": \"a\\u0000\", \"legs\": 8}", 0, SC_ERR_PARSE,
     "1:15: syntax error"},
    {"raw control character", "{\"species\": \"a\tb\", \"legs\": 8}", 0, SC_ERR_PARSE,
     "1:15: syntax error: control character in string"},
    {"invalid UTF-8", "{\"species\": \"a\xff\", \"legs\": 8}", 0, SC_ERR_PARSE,
     "1:15: syntax error: invalid UTF-8"},
    {"overlong UTF-8", "{\"species\": \"a\xc0\xaf\", \"legs\": 8}", 0, SC_ERR_PARSE,
     "1:15: syntax error: invalid UTF-8"},
    {"NUL byte", "{\"species\": \"a\0\", \"legs\": 8}", 27, SC_ERR_PARSE,
     "1:15: syntax error: NUL byte"},
    {"invalid literal", "{\"species\": \"x\", \"legs\": tru}", 0, SC_ERR_PARSE,
     "1:26: syntax error: invalid literal"},
    {"leading zero", "{\"species\": \"x\", \"legs\": 08}", 0, SC_ERR_PARSE,
     "1:26: syntax error: invalid number"},
    {"number with junk", "{\"species\": \"x\", \"legs\": 8, \"mass\": 1.5kg}", 0, SC_ERR_PARSE,
     "1:37: syntax error: invalid number"},
    {"hex number", "{\"species\": \"x\", \"legs\": 8, \"mass\": 0x10}", 0, SC_ERR_PARSE,
     "1:37: syntax error: invalid number"},
    {"bare word", "{\"species\": x}", 0, SC_ERR_PARSE, "1:13: syntax error"},
    {"single quotes", "{'species': 'x'}", 0, SC_ERR_PARSE, "1:2: syntax error"},
    {"garbage after the object", "{\"species\": \"x\", \"legs\": 8} x", 0, SC_ERR_PARSE,
     "1:29: syntax error: unexpected 'x'"},
    {"two objects", "{\"species\": \"x\", \"legs\": 8}\n{}", 0, SC_ERR_PARSE,
     "2:1: syntax error: more than one top-level value"},
    {"comma after the object", "{\"species\": \"x\", \"legs\": 8},", 0, SC_ERR_PARSE,
     "1:28: syntax error: unexpected ','"},
    {"mismatched bracket", "{\"species\": \"x\", \"legs\": 8]", 0, SC_ERR_PARSE,
     "1:27: syntax error: unexpected ']'"},
    {"colon in an array", "{\"species\": \"x\", \"legs\": 8, \"mass\": [\"a\": 1]}", 0,
     SC_ERR_PARSE, "1:41: syntax error"},

    /* positions count characters, not bytes; CR LF ends a line; a byte order mark is skipped */
    {"UTF-8 before the error", "{\"species\": \"\xc3\xa9\xc3\xa9\", \"legs\": 5}", 0,
     SC_ERR_INVALID, "1:27: legs: must be 6 or 8"},
    {"CR LF lines", "{\r\n\"species\": \"x\",\r\n\"legs\": 9}", 0, SC_ERR_INVALID,
     "3:9: legs: must be 6 or 8"},
    {"byte order mark", "\xef\xbb\xbf{\"legs\": 5}", 0, SC_ERR_INVALID,
     "1:10: legs: must be 6 or 8"},
};
#define CASE_COUNT ((int)(sizeof cases / sizeof cases[0]))

static size_t case_size(const bad_case *c)
{
    return c->size ? c->size : strlen(c->json);
}

/* parses into a patterned output and checks the status, the message and the untouched output */
static void check_parse(const bad_case *c, const char *source, int from_file)
{
    sc_attributes out, before;
    memset(&out, 0x5A, sizeof out);
    before = out;
    char err[512] = "";
    sc_status st =
        from_file ? sc_attributes_load_json(source, &out, err, sizeof err)
                  : sc_attributes_parse_json(c->json, case_size(c), source, &out, err, sizeof err);
    char expected[640];
    snprintf(expected, sizeof expected, "%s:%s", source, c->expected);
    CHECKF(st == c->status, "%s (%s): status %d, want %d (%s)", c->name,
           from_file ? "file" : "memory", st, c->status, err);
    CHECKF(strncmp(err, expected, strlen(expected)) == 0, "%s (%s):\n  got  %s\n  want %s...",
           c->name, from_file ? "file" : "memory", err, expected);
    CHECKF(strchr(err, '\n') == NULL, "%s: message is not one line", c->name);
    CHECKF(memcmp(&out, &before, sizeof out) == 0, "%s: *out changed on error", c->name);
}

/* an error over a valid result keeps the previous result intact */
static void check_out_kept(void)
{
    const char *good = "{\"species\": \"kept\", \"legs\": 6, \"MaxSpeed\": 0.5}";
    const char *bad = "{\"species\": \"other\", \"legs\": 8, \"MaxSpeed\": 0}";
    sc_attributes a, copy;
    char err[256];
    CHECK(sc_attributes_parse_json(good, strlen(good), "good.json", &a, err, sizeof err) == SC_OK);
    copy = a;
    CHECK(sc_attributes_parse_json(bad, strlen(bad), "bad.json", &a, err, sizeof err) ==
          SC_ERR_INVALID);
    CHECK(memcmp(&a, &copy, sizeof a) == 0);
    CHECK(strcmp(a.species, "kept") == 0 && a.leg_count == 6 && a.max_speed == 0.5);
}

/* nesting is bounded before tokenising (jsmn is quadratic in depth), at the 65th level; brackets
   inside strings and bare words do not count */
static void check_deep_nesting(void)
{
    enum { DEPTH = 1 << 20 };
    const char *prefix = "{\"species\": \"x\", \"legs\": 8, \"mass\": "; /* 36 characters */
    char *text = malloc(2 * DEPTH + 64);
    size_t n = (size_t)sprintf(text, "%s", prefix);
    for (int i = 0; i < DEPTH; i++)
        text[n++] = '[';
    for (int i = 0; i < DEPTH; i++)
        text[n++] = ']';
    text[n++] = '}';
    char err[256] = "";
    sc_attributes a;
    sc_status st = sc_attributes_parse_json(text, n, "deep.json", &a, err, sizeof err);
    /* the root object is level 1, so the 64th '[' (column 36 + 64) is level 65 */
    CHECKF(st == SC_ERR_PARSE &&
               strcmp(err, "deep.json:1:100: syntax error: nested deeper than 64 levels") == 0,
           "%d %s", st, err);

    /* 64 levels are fine as far as nesting goes (then mass is not a number) */
    n = (size_t)sprintf(text, "%s", prefix);
    for (int i = 0; i < 63; i++)
        text[n++] = '[';
    for (int i = 0; i < 63; i++)
        text[n++] = ']';
    text[n++] = '}';
    st = sc_attributes_parse_json(text, n, "deep.json", &a, err, sizeof err);
    CHECKF(st == SC_ERR_PARSE && strstr(err, "deep.json:1:37: mass: expected a number") == err,
           "%d %s", st, err);

    /* brackets in a string, and in a bare word, are no nesting */
    n = (size_t)sprintf(text, "{\"species\": \"x\", \"legs\": 8, \"gait\": \"");
    for (int i = 0; i < 100; i++)
        text[n++] = '[';
    n += (size_t)sprintf(text + n, "\\\"\"}");
    st = sc_attributes_parse_json(text, n, "deep.json", &a, err, sizeof err);
    CHECKF(st == SC_ERR_INVALID && strstr(err, "deep.json:1:37: gait: unknown gait") == err,
           "%d %s", st, err);
    n = (size_t)sprintf(text, "{\"species\": \"x\", \"legs\": t");
    for (int i = 0; i < 100; i++)
        text[n++] = '[';
    text[n++] = '}';
    st = sc_attributes_parse_json(text, n, "deep.json", &a, err, sizeof err);
    CHECKF(st == SC_ERR_PARSE && strcmp(err, "deep.json:1:26: syntax error: invalid literal") == 0,
           "%d %s", st, err);
    free(text);
}

/* messages are cut to the caller's buffer, never overrun it, and never split a character */
static void check_small_buffers(void)
{
    const char *bad = "{\"species\": \"x\", \"legs\": 8, \"MaxSpeed\": 0}";
    sc_attributes a;
    char err[64];
    for (size_t len = 1; len < 40; len++) {
        memset(err, '#', sizeof err);
        CHECK(sc_attributes_parse_json(bad, strlen(bad), "\xc3\xa9\xc3\xa9\xc3\xa9.json", &a, err,
                                       len) == SC_ERR_INVALID);
        size_t used = strnlen(err, sizeof err);
        CHECKF(used < len, "len %zu: %zu bytes used", len, used);
        CHECKF(err[len] == '#', "len %zu: wrote past the buffer", len);
        /* the last character is complete: no lead byte without all its continuation bytes */
        size_t i = used;
        while (i > 0 && ((unsigned char)err[i - 1] & 0xC0) == 0x80)
            i--;
        if (i > 0 && (unsigned char)err[i - 1] >= 0xC0)
            CHECKF(used - (i - 1) == 2, "len %zu: split character", len);
    }
    CHECK(sc_attributes_parse_json(bad, strlen(bad), "x.json", &a, NULL, 0) == SC_ERR_INVALID);
    CHECK(sc_attributes_parse_json(bad, strlen(bad), NULL, &a, err, sizeof err) == SC_ERR_INVALID);
    CHECK(strncmp(err, "<memory>:1:41: MaxSpeed:", 24) == 0);
}

/* bad arguments are refused without touching anything */
static void check_arguments(void)
{
    char err[128];
    sc_attributes a;
    CHECK(sc_attributes_parse_json("{}", 2, "x", NULL, err, sizeof err) == SC_ERR_INVALID);
    CHECK(sc_attributes_parse_json(NULL, 5, "x", &a, err, sizeof err) == SC_ERR_INVALID);
    CHECK(sc_attributes_parse_json(NULL, 0, "x", &a, err, sizeof err) == SC_ERR_PARSE);
    CHECK(sc_attributes_load_json(NULL, &a, err, sizeof err) == SC_ERR_INVALID);
    CHECK(sc_attributes_load_json("x.json", NULL, err, sizeof err) == SC_ERR_INVALID);
    CHECK(sc_attributes_validate(NULL, err, sizeof err) == SC_ERR_INVALID);
}

/* a validation error on a struct names the value by its path in the struct */
typedef struct struct_case {
    int legs;
    const char *expected;
} struct_case;

static void check_struct_validation(void)
{
    static const struct_case expected[] = {
        {8, "MaxSpeed: must be > 0"},
        {8, "MaxSpeed: must be finite"},
        {8, "initElev: must be > 0"},
        {8, "initDuration: must be > 0"},
        {8, "initOrientSens: must be >= 0"},
        {8, "initOrientBias: must be >= 1"},
        {8, "orientDamping: must be >= 0"},
        {8, "mass: must be > 0"},
        {6, "gait: \"wave\" is a gait for 8 legs, but legs is 6"},
        {8, "gait: unknown gait 99"},
        {8, "legs.L3.MaxStride: must be > 0"},
        {6, "legs.R3.MaxHeight: must be > 0"},
        {8, "legs.R1.joints.femur.limits: min must be <= 0"},
        {8, "legs.R4.joints.tibia.limits: max must be >= 0"},
        {6, "legs.L1.joints.tarsus.limits: max must be finite"},
        {8, "legs.L1.joints.coxa.axis: must be a unit vector"},
        {8, "legs.L2.joints.metatarsus.stiffness: must be > 0"},
        {8, "legs[0].name: must be \"L1\""},
        {6, "legs[3].name: must be \"R1\""},
        {8, "legs.L1.joint_count: must be 1..6"},
        {8, "legs.L1.joints[1].segment: \"coxa\" appears twice"},
        {8, "species: must not be empty"},
        {8, "species: must be shorter than 32 bytes"},
        {8, "legs: must be 6 or 8"},
    };
    for (int k = 0; k < (int)(sizeof expected / sizeof expected[0]); k++) {
        sc_attributes a;
        char err[256] = "";
        CHECK(sc_attributes_default(expected[k].legs, &a, err, sizeof err) == SC_OK);
        CHECK(sc_attributes_validate(&a, err, sizeof err) == SC_OK);
        switch (k) {
        case 0:
            a.max_speed = 0;
            break;
        case 1:
            a.max_speed = INFINITY;
            break;
        case 2:
            a.init_elev = -1e-9;
            break;
        case 3:
            a.init_duration = 0;
            break;
        case 4:
            a.init_orient_sens = -0.1;
            break;
        case 5:
            a.init_orient_bias = 0.99;
            break;
        case 6:
            a.orient_damping = -1;
            break;
        case 7:
            a.body_mass = 0;
            break;
        case 8:
            a.gait = SC_GAIT_WAVE;
            break;
        case 9:
            a.gait = (sc_gait)99;
            break;
        case 10:
            a.legs[2].max_stride = -0.01;
            break;
        case 11:
            a.legs[5].max_height = 0;
            break;
        case 12:
            a.legs[4].joints[1].limit_min = 3;
            break;
        case 13:
            a.legs[7].joints[2].limit_max = -3;
            break;
        case 14:
            a.legs[0].joints[3].limit_max = NAN;
            break;
        case 15:
            a.legs[0].joints[0].axis.z = 2;
            break;
        case 16:
            a.legs[1].joints[3].stiffness = 0;
            break;
        case 17:
            snprintf(a.legs[0].name, sizeof a.legs[0].name, "R1");
            break;
        case 18:
            snprintf(a.legs[3].name, sizeof a.legs[3].name, "L4");
            break;
        case 19:
            a.legs[0].joint_count = 0;
            break;
        case 20:
            snprintf(a.legs[0].joints[1].segment, SC_ATTR_NAME_MAX, "coxa");
            break;
        case 21:
            a.species[0] = '\0';
            break;
        case 22:
            memset(a.species, 'a', sizeof a.species);
            break;
        case 23:
            a.leg_count = 7;
            break;
        }
        sc_status st = sc_attributes_validate(&a, err, sizeof err);
        CHECKF(st == SC_ERR_INVALID &&
                   strncmp(err, expected[k].expected, strlen(expected[k].expected)) == 0,
               "case %d: got \"%s\", want \"%s\"", k, err, expected[k].expected);
    }
}

int main(void)
{
    /* every case from memory, then from a file of its own */
    char dir[] = "/tmp/scuttle_attr_XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    for (int k = 0; k < CASE_COUNT; k++) {
        check_parse(&cases[k], "mem.json", 0);
        char path[256];
        snprintf(path, sizeof path, "%s/case_%02d.json", dir, k);
        FILE *f = fopen(path, "wb");
        CHECK(f != NULL);
        if (!f)
            continue;
        CHECK(fwrite(cases[k].json, 1, case_size(&cases[k]), f) == case_size(&cases[k]));
        fclose(f);
        check_parse(&cases[k], path, 1);
        remove(path);
    }

    /* a missing file and a directory are i/o errors that name the path */
    char missing[256], err[512] = "";
    snprintf(missing, sizeof missing, "%s/no_such_preset.json", dir);
    sc_attributes a, before;
    memset(&a, 0x33, sizeof a);
    before = a;
    CHECK(sc_attributes_load_json(missing, &a, err, sizeof err) == SC_ERR_IO);
    CHECKF(strncmp(err, missing, strlen(missing)) == 0 && strstr(err, "cannot open"), "%s", err);
    CHECK(sc_attributes_load_json(dir, &a, err, sizeof err) == SC_ERR_IO);
    CHECKF(strncmp(err, dir, strlen(dir)) == 0, "%s", err);
    CHECK(memcmp(&a, &before, sizeof a) == 0);
    CHECK(rmdir(dir) == 0);

    check_out_kept();
    check_deep_nesting();
    check_small_buffers();
    check_arguments();
    check_struct_validation();
    return sc_test_finish("test_attribute_errors");
}
