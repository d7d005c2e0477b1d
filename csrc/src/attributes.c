/* Species attributes (paper §5.1; joint limits relative to the rest pose as in §4.2): defaults,
   validation and the JSON preset loader, built on jsmn. The schema is in presets/README.md. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <locale.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "error.h"
#include "scuttle/attributes.h"
#include "vecmath.h"

/* jsmn's implementation lives in this translation unit only, as static functions; the loader
   relies on strict mode (bare words are numbers, booleans or null) and on parent links (key
   paths in messages), so both are forced on even if the build forgot them */
#ifndef JSMN_STRICT
#define JSMN_STRICT
#endif
#ifndef JSMN_PARENT_LINKS
#define JSMN_PARENT_LINKS
#endif
#define JSMN_STATIC
#include <jsmn.h>

#define ATTR_MAX_INPUT (16u << 20) /* bytes; presets are a few kB, refuse anything absurd */
#define ATTR_MAX_DEPTH 64          /* nesting of objects and arrays */
#define ATTR_KEY_MAX 64            /* longest key compared; longer keys cannot be known ones */
#define ATTR_PATH_MAX 256          /* longest key path in a message */
#define ATTR_SHOW_MAX 48           /* longest key or value quoted in a message */
#define ATTR_NUMBER_MAX 512        /* longest number literal */
#define ATTR_MAX_NAMES 16          /* most keys one object may have */

/* ---- gait names ---- */

static const char *const gait_names[SC_GAIT_COUNT] = {"tripod", "ripple", "tetrapod", "wave"};

/* the leg count each gait is defined for (paper §5.2: hexapod and octopod gaits) */
static const int gait_leg_counts[SC_GAIT_COUNT] = {6, 6, 8, 8};

const char *sc_gait_name(sc_gait gait)
{
    if ((unsigned)gait < SC_GAIT_COUNT)
        return gait_names[gait];
    return "unknown";
}

sc_status sc_gait_parse(const char *name, sc_gait *out)
{
    if (!name || !out)
        return SC_ERR_INVALID;
    for (int g = 0; g < SC_GAIT_COUNT; g++) {
        if (strcmp(name, gait_names[g]) == 0) {
            *out = (sc_gait)g;
            return SC_OK;
        }
    }
    return SC_ERR_INVALID;
}

/* ---- keys, value rules and defaults ---- */

typedef enum number_rule { RULE_POSITIVE, RULE_NON_NEGATIVE, RULE_AT_LEAST_ONE } number_rule;

/* a numeric attribute: its key in the preset JSON, where it lives, and its valid range */
typedef struct number_key {
    const char *key;
    size_t offset;
    number_rule rule;
} number_key;

static const number_key global_numbers[] = {
    {"MaxSpeed", offsetof(sc_attributes, max_speed), RULE_POSITIVE},
    {"initElev", offsetof(sc_attributes, init_elev), RULE_POSITIVE},
    {"initDuration", offsetof(sc_attributes, init_duration), RULE_POSITIVE},
    {"initOrientSens", offsetof(sc_attributes, init_orient_sens), RULE_NON_NEGATIVE},
    {"initOrientBias", offsetof(sc_attributes, init_orient_bias), RULE_AT_LEAST_ONE},
    {"orientDamping", offsetof(sc_attributes, orient_damping), RULE_NON_NEGATIVE},
    {"mass", offsetof(sc_attributes, body_mass), RULE_POSITIVE},
};
#define GLOBAL_NUMBER_COUNT ((int)(sizeof global_numbers / sizeof global_numbers[0]))

static const number_key leg_numbers[] = {
    {"MaxStride", offsetof(sc_leg_attr, max_stride), RULE_POSITIVE},
    {"MaxHeight", offsetof(sc_leg_attr, max_height), RULE_POSITIVE},
};
#define LEG_NUMBER_COUNT ((int)(sizeof leg_numbers / sizeof leg_numbers[0]))

/* keys of one joint object, in the order of parse_ctx.joint_tok */
static const char *const joint_keys[] = {"axis", "limits", "stiffness"};
#define JOINT_KEY_COUNT ((int)(sizeof joint_keys / sizeof joint_keys[0]))

static double *number_at(void *base, const number_key *key)
{
    return (double *)((char *)base + key->offset);
}

static double number_of(const void *base, const number_key *key)
{
    return *(const double *)((const char *)base + key->offset);
}

/* writes the name of legs[index] of a leg_count-legged creature: L1..Ln, then R1..Rn */
static void leg_name(int index, int leg_count, char *out, size_t cap)
{
    int half = leg_count / 2;
    snprintf(out, cap, "%c%d", index < half ? 'L' : 'R', index % half + 1);
}

sc_status sc_attributes_default(int leg_count, sc_attributes *out, char *err, size_t err_len)
{
    /* every default value lives here (SI units, degrees): a generic ~2 cm arthropod */
    static const char *const spider_segments[4] = {"coxa", "femur", "tibia", "metatarsus"};
    static const char *const insect_segments[4] = {"coxa", "femur", "tibia", "tarsus"};
    static const struct {
        double x, y, z, limit_min, limit_max, stiffness;
    } joint_defaults[4] = {
        {0, 0, 1, -30, 30, 1.5}, /* coxa: yaw about the creature's up */
        {0, 1, 0, -40, 30, 1.0}, /* femur: pitch; negative lifts the leg */
        {0, 1, 0, -30, 45, 1.0}, /* tibia: pitch; positive folds the leg down */
        {0, 1, 0, -20, 30, 2.0}, /* metatarsus (spiders) or tarsus (insects): pitch */
    };
    if (!out)
        return sc_fail(SC_ERR_INVALID, err, err_len, "sc_attributes_default: out is NULL");
    if (leg_count != 6 && leg_count != 8)
        return sc_fail(SC_ERR_INVALID, err, err_len, "legs: must be 6 or 8 (got %d)", leg_count);

    sc_attributes a;
    memset(&a, 0, sizeof a);
    snprintf(a.species, sizeof a.species, "%s",
             leg_count == 8 ? "generic_octopod" : "generic_hexapod");
    a.leg_count = leg_count;
    a.max_speed = 0.2;
    a.init_elev = 0.01;
    a.init_duration = 0.1;
    a.init_orient_sens = 60.0;
    a.init_orient_bias = 1.5;
    a.orient_damping = 12.0;
    a.body_mass = 0.002;
    a.gait = leg_count == 8 ? SC_GAIT_TETRAPOD : SC_GAIT_TRIPOD;
    const char *const *segments = leg_count == 8 ? spider_segments : insect_segments;
    for (int i = 0; i < leg_count; i++) {
        sc_leg_attr *leg = &a.legs[i];
        leg_name(i, leg_count, leg->name, sizeof leg->name);
        leg->max_stride = 0.02;
        leg->max_height = 0.004;
        leg->joint_count = 4;
        for (int j = 0; j < 4; j++) {
            sc_joint_attr *joint = &leg->joints[j];
            snprintf(joint->segment, sizeof joint->segment, "%s", segments[j]);
            joint->axis = v3(joint_defaults[j].x, joint_defaults[j].y, joint_defaults[j].z);
            joint->limit_min = joint_defaults[j].limit_min;
            joint->limit_max = joint_defaults[j].limit_max;
            joint->stiffness = joint_defaults[j].stiffness;
        }
    }
    *out = a;
    return SC_OK;
}

/* ---- validation ---- */

/* which value a validation fault is about */
typedef enum fault_kind {
    FAULT_SPECIES,
    FAULT_LEGS,
    FAULT_GLOBAL, /* index: global_numbers[] */
    FAULT_GAIT,
    FAULT_LEG_NAME,
    FAULT_LEG, /* index: leg_numbers[] */
    FAULT_JOINT_COUNT,
    FAULT_SEGMENT,
    FAULT_AXIS,
    FAULT_LIMITS,
    FAULT_STIFFNESS
} fault_kind;

typedef struct attr_fault {
    fault_kind kind;
    int index;
    int leg, joint;
    int element; /* FAULT_LIMITS: 0 for min, 1 for max, -1 for the pair */
    char message[128];
} attr_fault;

__attribute__((format(printf, 7, 8))) static int set_fault(attr_fault *f, fault_kind kind,
                                                           int index, int leg, int joint,
                                                           int element, const char *fmt, ...)
{
    f->kind = kind;
    f->index = index;
    f->leg = leg;
    f->joint = joint;
    f->element = element;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(f->message, sizeof f->message, fmt, ap);
    va_end(ap);
    return 1;
}

/* the message for a value outside its rule, or NULL when it is fine */
static const char *rule_violation(double v, number_rule rule)
{
    if (!isfinite(v))
        return "must be finite";
    switch (rule) {
    case RULE_POSITIVE:
        return v > 0 ? NULL : "must be > 0";
    case RULE_NON_NEGATIVE:
        return v >= 0 ? NULL : "must be >= 0";
    case RULE_AT_LEAST_ONE:
        return v >= 1 ? NULL : "must be >= 1";
    }
    return NULL;
}

static int name_ok(const char *name)
{
    return memchr(name, '\0', SC_ATTR_NAME_MAX) && name[0];
}

/* checks one joint; returns 1 and fills *f on the first bad value */
static int joint_fault(const sc_leg_attr *leg, int l, int j, attr_fault *f)
{
    const sc_joint_attr *joint = &leg->joints[j];
    if (!name_ok(joint->segment))
        return set_fault(f, FAULT_SEGMENT, 0, l, j, -1, "must be 1..%d bytes",
                         SC_ATTR_NAME_MAX - 1);
    for (int k = 0; k < j; k++)
        if (strcmp(leg->joints[k].segment, joint->segment) == 0)
            return set_fault(f, FAULT_SEGMENT, 0, l, j, -1, "\"%s\" appears twice", joint->segment);
    if (!v3_finite(joint->axis) || fabs(v3_len(joint->axis) - 1.0) > 1e-6)
        return set_fault(f, FAULT_AXIS, 0, l, j, -1, "must be a unit vector");
    double lo = joint->limit_min, hi = joint->limit_max;
    if (!isfinite(lo))
        return set_fault(f, FAULT_LIMITS, 0, l, j, 0, "min must be finite");
    if (lo < -180)
        return set_fault(f, FAULT_LIMITS, 0, l, j, 0, "min must be >= -180");
    if (lo > 0)
        return set_fault(f, FAULT_LIMITS, 0, l, j, 0, "min must be <= 0");
    if (!isfinite(hi))
        return set_fault(f, FAULT_LIMITS, 0, l, j, 1, "max must be finite");
    if (hi > 180)
        return set_fault(f, FAULT_LIMITS, 0, l, j, 1, "max must be <= 180");
    if (hi < 0)
        return set_fault(f, FAULT_LIMITS, 0, l, j, 1, "max must be >= 0");
    const char *why = rule_violation(joint->stiffness, RULE_POSITIVE);
    if (why)
        return set_fault(f, FAULT_STIFFNESS, 0, l, j, -1, "%s", why);
    return 0;
}

/* finds the first bad value in the order of the schema; returns 0 when all are fine */
static int find_fault(const sc_attributes *a, attr_fault *f)
{
    if (!memchr(a->species, '\0', sizeof a->species))
        return set_fault(f, FAULT_SPECIES, 0, -1, -1, -1, "must be shorter than %d bytes",
                         SC_ATTR_NAME_MAX);
    if (!a->species[0])
        return set_fault(f, FAULT_SPECIES, 0, -1, -1, -1, "must not be empty");
    if (a->leg_count != 6 && a->leg_count != 8)
        return set_fault(f, FAULT_LEGS, 0, -1, -1, -1, "must be 6 or 8");
    for (int g = 0; g < GLOBAL_NUMBER_COUNT; g++) {
        const char *why = rule_violation(number_of(a, &global_numbers[g]), global_numbers[g].rule);
        if (why)
            return set_fault(f, FAULT_GLOBAL, g, -1, -1, -1, "%s", why);
    }
    if ((unsigned)a->gait >= SC_GAIT_COUNT)
        return set_fault(f, FAULT_GAIT, 0, -1, -1, -1, "unknown gait %d", (int)a->gait);
    if (gait_leg_counts[a->gait] != a->leg_count)
        return set_fault(f, FAULT_GAIT, 0, -1, -1, -1,
                         "\"%s\" is a gait for %d legs, but legs is %d", gait_names[a->gait],
                         gait_leg_counts[a->gait], a->leg_count);
    for (int l = 0; l < a->leg_count; l++) {
        const sc_leg_attr *leg = &a->legs[l];
        char expected[SC_ATTR_NAME_MAX];
        leg_name(l, a->leg_count, expected, sizeof expected);
        if (strncmp(leg->name, expected, sizeof leg->name) != 0)
            return set_fault(f, FAULT_LEG_NAME, 0, l, -1, -1,
                             "must be \"%s\" (legs are ordered L1..Ln, then R1..Rn)", expected);
        for (int k = 0; k < LEG_NUMBER_COUNT; k++) {
            const char *why = rule_violation(number_of(leg, &leg_numbers[k]), leg_numbers[k].rule);
            if (why)
                return set_fault(f, FAULT_LEG, k, l, -1, -1, "%s", why);
        }
        if (leg->joint_count < 1 || leg->joint_count > SC_MAX_LEG_JOINTS)
            return set_fault(f, FAULT_JOINT_COUNT, 0, l, -1, -1, "must be 1..%d (got %d)",
                             SC_MAX_LEG_JOINTS, leg->joint_count);
        for (int j = 0; j < leg->joint_count; j++)
            if (joint_fault(leg, l, j, f))
                return 1;
    }
    return 0;
}

/* the path of a fault in the struct's terms, e.g. "legs.L1.joints.femur.limits" */
static void fault_struct_path(const sc_attributes *a, const attr_fault *f, char *out, size_t cap)
{
    const char *leg = f->leg >= 0 ? a->legs[f->leg].name : "";
    const char *segment = f->joint >= 0 ? a->legs[f->leg].joints[f->joint].segment : "";
    int n = SC_ATTR_NAME_MAX - 1; /* names are validated before anything inside them */
    switch (f->kind) {
    case FAULT_SPECIES:
        snprintf(out, cap, "species");
        break;
    case FAULT_LEGS:
        snprintf(out, cap, "legs");
        break;
    case FAULT_GLOBAL:
        snprintf(out, cap, "%s", global_numbers[f->index].key);
        break;
    case FAULT_GAIT:
        snprintf(out, cap, "gait");
        break;
    case FAULT_LEG_NAME:
        snprintf(out, cap, "legs[%d].name", f->leg);
        break;
    case FAULT_LEG:
        snprintf(out, cap, "legs.%.*s.%s", n, leg, leg_numbers[f->index].key);
        break;
    case FAULT_JOINT_COUNT:
        snprintf(out, cap, "legs.%.*s.joint_count", n, leg);
        break;
    case FAULT_SEGMENT:
        snprintf(out, cap, "legs.%.*s.joints[%d].segment", n, leg, f->joint);
        break;
    case FAULT_AXIS:
    case FAULT_LIMITS:
    case FAULT_STIFFNESS:
        snprintf(out, cap, "legs.%.*s.joints.%.*s.%s", n, leg, n, segment,
                 joint_keys[f->kind == FAULT_AXIS     ? 0
                            : f->kind == FAULT_LIMITS ? 1
                                                      : 2]);
        break;
    }
}

sc_status sc_attributes_validate(const sc_attributes *attributes, char *err, size_t err_len)
{
    if (!attributes)
        return sc_fail(SC_ERR_INVALID, err, err_len, "sc_attributes_validate: attributes is NULL");
    attr_fault f;
    if (!find_fault(attributes, &f))
        return SC_OK;
    char path[ATTR_PATH_MAX];
    fault_struct_path(attributes, &f, path, sizeof path);
    return sc_fail(SC_ERR_INVALID, err, err_len, "%s: %s", path, f.message);
}

const sc_joint_attr *sc_attributes_joint(const sc_attributes *attributes, int leg,
                                         const char *segment)
{
    if (!attributes || !segment || leg < 0 || leg >= attributes->leg_count || leg >= SC_MAX_LEGS)
        return NULL;
    /* a name no longer than the stored ones (counted up to the bound, never past its end) */
    size_t length = 0;
    while (length < SC_ATTR_NAME_MAX && segment[length])
        length++;
    if (length >= SC_ATTR_NAME_MAX)
        return NULL;
    const sc_leg_attr *l = &attributes->legs[leg];
    int count = l->joint_count < SC_MAX_LEG_JOINTS ? l->joint_count : SC_MAX_LEG_JOINTS;
    for (int j = 0; j < count; j++)
        if (strncmp(l->joints[j].segment, segment, SC_ATTR_NAME_MAX) == 0)
            return &l->joints[j];
    return NULL;
}

/* ---- UTF-8 and message text ---- */

/* length of the well-formed UTF-8 sequence (RFC 3629) at s, or 0 */
static size_t utf8_sequence(const unsigned char *s, size_t n)
{
    if (n == 0)
        return 0;
    unsigned b = s[0];
    size_t len;
    uint32_t cp, min;
    if (b < 0x80)
        return 1;
    if ((b & 0xE0) == 0xC0) {
        len = 2;
        cp = b & 0x1F;
        min = 0x80;
    } else if ((b & 0xF0) == 0xE0) {
        len = 3;
        cp = b & 0x0F;
        min = 0x800;
    } else if ((b & 0xF8) == 0xF0) {
        len = 4;
        cp = b & 0x07;
        min = 0x10000;
    } else {
        return 0;
    }
    if (n < len)
        return 0;
    for (size_t i = 1; i < len; i++) {
        if ((s[i] & 0xC0) != 0x80)
            return 0;
        cp = (cp << 6) | (s[i] & 0x3F);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
        return 0;
    return len;
}

/* byte length of the character whose (valid) lead byte is b */
static size_t utf8_lead_length(unsigned char b)
{
    return b < 0x80 ? 1 : b < 0xE0 ? 2 : b < 0xF0 ? 3 : 4;
}

static size_t utf8_encode(uint32_t cp, char *out)
{
    if (cp < 0x80) {
        out[0] = (char)cp;
        return 1;
    }
    if (cp < 0x800) {
        out[0] = (char)(0xC0 | (cp >> 6));
        out[1] = (char)(0x80 | (cp & 0x3F));
        return 2;
    }
    if (cp < 0x10000) {
        out[0] = (char)(0xE0 | (cp >> 12));
        out[1] = (char)(0x80 | ((cp >> 6) & 0x3F));
        out[2] = (char)(0x80 | (cp & 0x3F));
        return 3;
    }
    out[0] = (char)(0xF0 | (cp >> 18));
    out[1] = (char)(0x80 | ((cp >> 12) & 0x3F));
    out[2] = (char)(0x80 | ((cp >> 6) & 0x3F));
    out[3] = (char)(0x80 | (cp & 0x3F));
    return 4;
}

/* drops an incomplete UTF-8 sequence that truncation left at the end of buf */
static void trim_utf8(char *buf, size_t cap)
{
    if (!buf || cap == 0)
        return;
    size_t n = strnlen(buf, cap);
    size_t i = n;
    while (i > 0 && n - i < 4 && ((unsigned char)buf[i - 1] & 0xC0) == 0x80)
        i--;
    if (i > 0 && (unsigned char)buf[i - 1] >= 0xC0 &&
        n - (i - 1) < utf8_lead_length((unsigned char)buf[i - 1]))
        buf[i - 1] = '\0';
}

/* copies decoded text for a one-line message: control characters, quotes and backslashes are
   escaped, and long text is cut at a character boundary with "..." (also when cut is set) */
static void show_text(const char *s, int cut, char *out, size_t cap)
{
    size_t len = 0;
    for (const unsigned char *p = (const unsigned char *)s; *p;) {
        char piece[8];
        size_t n;
        if (*p < 0x20 || *p == 0x7F) {
            n = (size_t)snprintf(piece, sizeof piece, "\\u%04x", *p);
            p++;
        } else if (*p == '"' || *p == '\\') {
            piece[0] = '\\';
            piece[1] = (char)*p;
            n = 2;
            p++;
        } else {
            n = utf8_lead_length(*p);
            for (size_t k = 0; k < n; k++)
                piece[k] = (char)p[k];
            p += n;
        }
        if (len + n + 4 > cap) {
            cut = 1;
            break;
        }
        memcpy(out + len, piece, n);
        len += n;
    }
    if (cut && len + 4 <= cap) {
        memcpy(out + len, "...", 3);
        len += 3;
    }
    out[len] = '\0';
}

/* ---- the JSON loader ---- */

typedef struct parse_ctx {
    const char *data;
    size_t size;
    size_t skip; /* bytes of a UTF-8 byte order mark */
    const char *source;
    char *err;
    size_t err_len;
    jsmntok_t *tok;
    int count;
    locale_t c_locale;
    sc_attributes a; /* the result under construction; *out is only written on success */
    /* the value token that set each attribute, -1 while it holds its default */
    int global_tok[GLOBAL_NUMBER_COUNT];
    int gait_tok;
    int leg_tok[SC_MAX_LEGS][LEG_NUMBER_COUNT];
    int joint_tok[SC_MAX_LEGS][SC_MAX_LEG_JOINTS][JOINT_KEY_COUNT];
} parse_ctx;

/* offsets of a token's text, quotes of strings included */
static size_t tok_begin(const jsmntok_t *t)
{
    return (size_t)(t->type == JSMN_STRING ? t->start - 1 : t->start);
}
static size_t tok_end(const jsmntok_t *t)
{
    return (size_t)(t->type == JSMN_STRING ? t->end + 1 : t->end);
}

static int is_space(char ch)
{
    return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r';
}

/* 1-based line and column (in characters) of a byte offset */
static void line_col(const parse_ctx *c, size_t offset, long *line, long *col)
{
    if (offset > c->size)
        offset = c->size;
    *line = 1;
    *col = 1;
    for (size_t i = 0; i < offset; i++) {
        unsigned char ch = (unsigned char)c->data[i];
        if (ch == '\n') {
            ++*line;
            *col = 1;
        } else if ((ch & 0xC0) != 0x80 && !(i < c->skip)) {
            ++*col;
        }
    }
}

static sc_status vfail_at(parse_ctx *c, sc_status status, size_t offset, const char *path,
                          const char *fmt, va_list ap)
{
    char message[256];
    vsnprintf(message, sizeof message, fmt, ap);
    trim_utf8(message, sizeof message);
    long line, col;
    line_col(c, offset, &line, &col);
    if (path)
        sc_fail(status, c->err, c->err_len, "%s:%ld:%ld: %s: %s", c->source, line, col, path,
                message);
    else
        sc_fail(status, c->err, c->err_len, "%s:%ld:%ld: %s", c->source, line, col, message);
    trim_utf8(c->err, c->err_len);
    return status;
}

__attribute__((format(printf, 5, 6))) static sc_status
fail_at(parse_ctx *c, sc_status status, size_t offset, const char *path, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    sc_status st = vfail_at(c, status, offset, path, fmt, ap);
    va_end(ap);
    return st;
}

static sc_status syntax(parse_ctx *c, size_t offset, const char *what)
{
    return fail_at(c, SC_ERR_PARSE, offset, NULL, "syntax error: %s", what);
}

/* the next non-space offset at or after from (the size at the end) */
static size_t skip_space(const parse_ctx *c, size_t from)
{
    while (from < c->size && is_space(c->data[from]))
        from++;
    return from;
}

/* the index after the value token v and everything inside it */
static int skip_value(const parse_ctx *c, int v)
{
    int j = v + 1;
    if (c->tok[v].type == JSMN_OBJECT || c->tok[v].type == JSMN_ARRAY)
        while (j < c->count && c->tok[j].start < c->tok[v].end)
            j++;
    return j;
}

/* value of four hex digits at s (n bytes available), or -1 */
static long hex4(const char *s, size_t n)
{
    if (n < 4)
        return -1;
    long v = 0;
    for (int i = 0; i < 4; i++) {
        char ch = s[i];
        int d = ch >= '0' && ch <= '9'   ? ch - '0'
                : ch >= 'a' && ch <= 'f' ? ch - 'a' + 10
                : ch >= 'A' && ch <= 'F' ? ch - 'A' + 10
                                         : -1;
        if (d < 0)
            return -1;
        v = v * 16 + d;
    }
    return v;
}

/* ---- pass 1: strict JSON on top of jsmn's tokens ---- */

/* string contents: no raw control characters, valid escapes and surrogate pairs, UTF-8 */
static sc_status check_string(parse_ctx *c, int tok)
{
    const char *s = c->data;
    size_t i = (size_t)c->tok[tok].start, end = (size_t)c->tok[tok].end;
    while (i < end) {
        unsigned char ch = (unsigned char)s[i];
        if (ch < 0x20)
            return syntax(c, i, "control character in string (write it as an escape)");
        if (ch == '\\') {
            char e = i + 1 < end ? s[i + 1] : '\0';
            if (e == 'u') {
                long cp = hex4(s + i + 2, end - (i + 2));
                size_t n = 6;
                if (cp < 0)
                    return syntax(c, i, "invalid \\u escape");
                if (cp >= 0xD800 && cp <= 0xDBFF) {
                    long low = i + 8 <= end && s[i + 6] == '\\' && s[i + 7] == 'u'
                                   ? hex4(s + i + 8, end - (i + 8))
                                   : -1;
                    if (low < 0xDC00 || low > 0xDFFF)
                        return syntax(c, i, "unpaired surrogate in \\u escape");
                    n = 12;
                } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
                    return syntax(c, i, "unpaired surrogate in \\u escape");
                } else if (cp == 0) {
                    return syntax(c, i, "\\u0000 is not allowed");
                }
                i += n;
            } else if (e && strchr("\"\\/bfnrt", e)) {
                i += 2;
            } else {
                return syntax(c, i, "invalid escape");
            }
        } else if (ch >= 0x80) {
            size_t n = utf8_sequence((const unsigned char *)s + i, end - i);
            if (!n)
                return syntax(c, i, "invalid UTF-8");
            i += n;
        } else {
            i++;
        }
    }
    return SC_OK;
}

/* a JSON number (RFC 8259 grammar) spanning exactly n bytes */
static int is_json_number(const char *s, size_t n)
{
    size_t i = 0;
#define DIGIT(k) ((k) < n && s[k] >= '0' && s[k] <= '9')
    if (i < n && s[i] == '-')
        i++;
    if (i < n && s[i] == '0')
        i++;
    else if (DIGIT(i))
        while (DIGIT(i))
            i++;
    else
        return 0;
    if (i < n && s[i] == '.') {
        i++;
        if (!DIGIT(i))
            return 0;
        while (DIGIT(i))
            i++;
    }
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        i++;
        if (i < n && (s[i] == '+' || s[i] == '-'))
            i++;
        if (!DIGIT(i))
            return 0;
        while (DIGIT(i))
            i++;
    }
#undef DIGIT
    return i == n;
}

static sc_status check_primitive(parse_ctx *c, int tok)
{
    const char *p = c->data + c->tok[tok].start;
    size_t n = (size_t)(c->tok[tok].end - c->tok[tok].start);
    if ((n == 4 && memcmp(p, "true", 4) == 0) || (n == 5 && memcmp(p, "false", 5) == 0) ||
        (n == 4 && memcmp(p, "null", 4) == 0) || is_json_number(p, n))
        return SC_OK;
    return syntax(c, (size_t)c->tok[tok].start,
                  p[0] == '-' || (p[0] >= '0' && p[0] <= '9') ? "invalid number"
                                                              : "invalid literal");
}

/* the bytes between two tokens: whitespace around exactly one sep, or only whitespace (sep 0) */
static sc_status check_gap(parse_ctx *c, size_t from, size_t to, char sep, int closing)
{
    int seen = 0;
    for (size_t i = from; i < to; i++) {
        char ch = c->data[i];
        if (is_space(ch))
            continue;
        if (sep && ch == sep && !seen) {
            seen = 1;
            continue;
        }
        if (ch == ',')
            return syntax(c, i, closing ? "trailing comma" : "unexpected ','");
        return syntax(c, i, ch == ':' ? "unexpected ':'" : "unexpected character");
    }
    if (sep && !seen)
        return syntax(c, to, sep == ',' ? "expected ','" : "expected ':'");
    return SC_OK;
}

/* a value token with more children than JSON allows: report what follows it */
static sc_status extra_after(parse_ctx *c, int tok)
{
    size_t at = skip_space(c, tok_end(&c->tok[tok]));
    if (at < c->size && c->data[at] == ':')
        return syntax(c, at, "unexpected ':'");
    return syntax(c, at, "expected ','");
}

static sc_status verify_value(parse_ctx *c, int i, int depth, int *next)
{
    const jsmntok_t *t = &c->tok[i];
    sc_status st;
    if (t->type == JSMN_PRIMITIVE || t->type == JSMN_STRING) {
        st = t->type == JSMN_STRING ? check_string(c, i) : check_primitive(c, i);
        if (st != SC_OK)
            return st;
        if (t->size != 0)
            return extra_after(c, i);
        *next = i + 1;
        return SC_OK;
    }
    if (t->type != JSMN_OBJECT && t->type != JSMN_ARRAY)
        return syntax(c, tok_begin(t), "unexpected token");
    if (depth >= ATTR_MAX_DEPTH)
        return syntax(c, tok_begin(t), "nested deeper than 64 levels");
    size_t pos = (size_t)t->start + 1;
    int j = i + 1;
    for (int k = 0; k < t->size; k++) {
        if (j >= c->count)
            return syntax(c, c->size, "unexpected end of file");
        const jsmntok_t *child = &c->tok[j];
        st = check_gap(c, pos, tok_begin(child), k ? ',' : 0, 0);
        if (st != SC_OK)
            return st;
        if (t->type == JSMN_ARRAY) {
            st = verify_value(c, j, depth + 1, &j);
            if (st != SC_OK)
                return st;
            pos = tok_end(child);
            continue;
        }
        /* an object member: "key" : value */
        if (child->type != JSMN_STRING)
            return syntax(c, tok_begin(child), "expected a string key");
        st = check_string(c, j);
        if (st != SC_OK)
            return st;
        if (child->size == 0) {
            size_t at = skip_space(c, tok_end(child));
            if (at < c->size && c->data[at] == ':')
                return syntax(c, skip_space(c, at + 1), "expected a value");
            return syntax(c, at, "expected ':'");
        }
        int v = j + 1;
        if (v >= c->count)
            return syntax(c, c->size, "unexpected end of file");
        st = check_gap(c, tok_end(child), tok_begin(&c->tok[v]), ':', 0);
        if (st != SC_OK)
            return st;
        st = verify_value(c, v, depth + 1, &j);
        if (st != SC_OK)
            return st;
        if (child->size != 1)
            return syntax(c, skip_space(c, tok_end(&c->tok[v])), "expected ','");
        pos = tok_end(&c->tok[v]);
    }
    st = check_gap(c, pos, (size_t)t->end - 1, 0, t->size > 0);
    if (st != SC_OK)
        return st;
    *next = j;
    return SC_OK;
}

/* where jsmn stopped, as precisely as its parser position allows */
static sc_status jsmn_failure(parse_ctx *c, int r, size_t pos)
{
    if (r == JSMN_ERROR_NOMEM)
        return sc_fail(SC_ERR_NOMEM, c->err, c->err_len, "%s: too many JSON tokens", c->source);
    if (pos > c->size)
        pos = c->size;
    int at_quote = pos < c->size && c->data[pos] == '"';
    if (r == JSMN_ERROR_PART)
        return at_quote ? syntax(c, pos, "unterminated string")
                        : syntax(c, c->size, "unexpected end of file");
    if (at_quote) {
        /* jsmn rewinds to the opening quote; find the escape it refused */
        for (size_t i = pos + 1; i < c->size && c->data[i] != '"'; i++) {
            if (c->data[i] != '\\')
                continue;
            char e = i + 1 < c->size ? c->data[i + 1] : '\0';
            if (e == 'u' ? hex4(c->data + i + 2, c->size - (i + 2)) < 0
                         : !(e && strchr("\"\\/bfnrt", e)))
                return syntax(c, i, e == 'u' ? "invalid \\u escape" : "invalid escape");
            i++;
        }
        return syntax(c, pos, "invalid string");
    }
    char what[48];
    unsigned char ch = (unsigned char)c->data[pos];
    if (ch > 0x20 && ch < 0x7F)
        snprintf(what, sizeof what, "unexpected '%c'", ch);
    else
        snprintf(what, sizeof what, "unexpected byte 0x%02x", ch);
    return syntax(c, pos, what);
}

/* bounds the nesting before jsmn runs: jsmn walks up from the last token at every closing
   bracket, which is quadratic for deep input. The scan lexes as jsmn does in strict mode (strings
   with their escapes; primitives running to whitespace, ',', ']' or '}'), so both see the same
   brackets. */
static sc_status check_nesting(parse_ctx *c)
{
    int depth = 0;
    for (size_t i = c->skip; i < c->size; i++) {
        char ch = c->data[i];
        if (ch == '"') {
            for (i++; i < c->size && c->data[i] != '"'; i++)
                if (c->data[i] == '\\')
                    i++;
        } else if (ch == '{' || ch == '[') {
            if (++depth > ATTR_MAX_DEPTH)
                return syntax(c, i, "nested deeper than 64 levels");
        } else if (ch == '}' || ch == ']') {
            if (depth > 0)
                depth--;
        } else if (ch == '-' || (ch >= '0' && ch <= '9') || ch == 't' || ch == 'f' || ch == 'n') {
            while (i + 1 < c->size && !is_space(c->data[i + 1]) && c->data[i + 1] != ',' &&
                   c->data[i + 1] != ']' && c->data[i + 1] != '}')
                i++;
        }
    }
    return SC_OK;
}

static sc_status tokenize(parse_ctx *c)
{
    const char *nul = memchr(c->data, '\0', c->size);
    if (nul)
        return syntax(c, (size_t)(nul - c->data), "NUL byte");
    c->skip = c->size >= 3 && memcmp(c->data, "\xEF\xBB\xBF", 3) == 0 ? 3 : 0;
    sc_status st = check_nesting(c);
    if (st != SC_OK)
        return st;
    const char *js = c->data + c->skip;
    size_t len = c->size - c->skip;
    /* every token starts at a byte of its own, so len + 1 tokens always suffice */
    size_t cap = len / 8 + 16;
    if (cap > len + 1)
        cap = len + 1;
    for (;;) {
        jsmntok_t *grown = realloc(c->tok, cap * sizeof *grown);
        if (!grown)
            return sc_fail(SC_ERR_NOMEM, c->err, c->err_len, "%s: out of memory", c->source);
        c->tok = grown;
        jsmn_parser parser;
        jsmn_init(&parser);
        int r = jsmn_parse(&parser, js, len, c->tok, (unsigned)cap);
        if (r == JSMN_ERROR_NOMEM && cap < len + 1) {
            cap = cap * 4 < len + 1 ? cap * 4 : len + 1;
            continue;
        }
        if (r < 0)
            return jsmn_failure(c, r, parser.pos + c->skip);
        c->count = r;
        break;
    }
    if (c->count == 0)
        return syntax(c, c->size, "empty document");
    for (int i = 0; i < c->count; i++) {
        c->tok[i].start += (int)c->skip;
        c->tok[i].end += (int)c->skip;
    }
    /* one value, nothing but whitespace around it */
    st = check_gap(c, c->skip, tok_begin(&c->tok[0]), 0, 0);
    int next = 0;
    if (st == SC_OK)
        st = verify_value(c, 0, 0, &next);
    if (st != SC_OK)
        return st;
    size_t after = next < c->count ? tok_begin(&c->tok[next]) : c->size;
    st = check_gap(c, tok_end(&c->tok[0]), after, 0, 0);
    if (st == SC_OK && next < c->count)
        st = syntax(c, after, "more than one top-level value");
    return st;
}

/* ---- pass 2: the schema ---- */

/* decodes the checked string token into dst (NUL-terminated, cut at a character boundary);
   returns the full decoded length, so a result >= cap means it was cut */
static size_t decode_string(const parse_ctx *c, int tok, char *dst, size_t cap)
{
    const char *s = c->data + c->tok[tok].start, *e = c->data + c->tok[tok].end;
    size_t len = 0, written = 0;
    int full = 0;
    while (s < e) {
        char enc[4];
        size_t n;
        if (*s != '\\') {
            n = utf8_lead_length((unsigned char)*s);
            if (n > (size_t)(e - s))
                n = (size_t)(e - s);
            memcpy(enc, s, n);
            s += n;
        } else {
            char esc = s + 1 < e ? s[1] : '\\';
            s += 2;
            n = 1;
            switch (esc) {
            case 'b':
                enc[0] = '\b';
                break;
            case 'f':
                enc[0] = '\f';
                break;
            case 'n':
                enc[0] = '\n';
                break;
            case 'r':
                enc[0] = '\r';
                break;
            case 't':
                enc[0] = '\t';
                break;
            case 'u': {
                long cp = hex4(s, (size_t)(e - s));
                s += 4;
                if (cp >= 0xD800 && cp <= 0xDBFF) {
                    long low = hex4(s + 2, e - s > 2 ? (size_t)(e - s - 2) : 0);
                    s += 6;
                    cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
                }
                n = utf8_encode(cp < 0 ? 0xFFFD : (uint32_t)cp, enc);
                break;
            }
            default:
                enc[0] = esc;
                break;
            }
        }
        if (!full && written + n < cap) {
            memcpy(dst + written, enc, n);
            written += n;
        } else {
            full = 1;
        }
        len += n;
    }
    if (cap > 0)
        dst[written] = '\0';
    return len;
}

/* a string token as it may appear in a message */
static void show_string(const parse_ctx *c, int tok, char *out, size_t cap)
{
    char text[ATTR_SHOW_MAX];
    size_t len = decode_string(c, tok, text, sizeof text);
    show_text(text, len >= sizeof text, out, cap);
}

/* "per_leg.L1.joints.femur.limits": the keys and array indices leading to a token */
static void json_path(const parse_ctx *c, int tok, char *out, size_t cap)
{
    int chain[2 * ATTR_MAX_DEPTH + 2];
    int n = 0;
    for (int cur = tok; cur >= 0 && n < (int)(sizeof chain / sizeof chain[0]);) {
        int parent = c->tok[cur].parent;
        if (parent < 0)
            break;
        jsmntype_t type = c->tok[parent].type;
        if ((type == JSMN_OBJECT && c->tok[cur].type == JSMN_STRING) || type == JSMN_ARRAY)
            chain[n++] = cur;
        cur = parent;
    }
    if (n == 0) {
        snprintf(out, cap, "(root)");
        return;
    }
    size_t len = 0;
    out[0] = '\0';
    for (int k = n - 1; k >= 0 && len + 1 < cap; k--) {
        int t = chain[k], parent = c->tok[t].parent;
        char piece[ATTR_SHOW_MAX + 24];
        if (c->tok[parent].type == JSMN_ARRAY) {
            int index = 0;
            for (int j = parent + 1; j < t; j = skip_value(c, j))
                index++;
            snprintf(piece, sizeof piece, "[%d]", index);
        } else {
            char name[ATTR_SHOW_MAX + 8];
            show_string(c, t, name, sizeof name);
            snprintf(piece, sizeof piece, "%s%s", len ? "." : "", name);
        }
        size_t room = cap - len;
        snprintf(out + len, room, "%s", piece);
        len += strlen(piece) < room ? strlen(piece) : room - 1;
    }
    if (len + 1 >= cap && cap > 4) {
        out[cap - 4] = '\0';
        trim_utf8(out, cap - 3);
        strcat(out, "...");
    }
}

__attribute__((format(printf, 4, 5))) static sc_status fail_tok(parse_ctx *c, sc_status status,
                                                                int tok, const char *fmt, ...)
{
    char path[ATTR_PATH_MAX];
    json_path(c, tok, path, sizeof path);
    va_list ap;
    va_start(ap, fmt);
    sc_status st = vfail_at(c, status, tok_begin(&c->tok[tok]), path, fmt, ap);
    va_end(ap);
    return st;
}

static const char *type_name(const parse_ctx *c, int tok)
{
    const jsmntok_t *t = &c->tok[tok];
    switch (t->type) {
    case JSMN_OBJECT:
        return "an object";
    case JSMN_ARRAY:
        return "an array";
    case JSMN_STRING:
        return "a string";
    default:
        break;
    }
    char ch = c->data[t->start];
    return ch == 't' || ch == 'f' ? "a boolean" : ch == 'n' ? "null" : "a number";
}

static sc_status expect_object(parse_ctx *c, int tok)
{
    if (c->tok[tok].type == JSMN_OBJECT)
        return SC_OK;
    return fail_tok(c, SC_ERR_PARSE, tok, "expected an object, got %s", type_name(c, tok));
}

/* reads a number with strtod in the "C" locale over the token's exact text */
static sc_status get_number(parse_ctx *c, int tok, double *out)
{
    const jsmntok_t *t = &c->tok[tok];
    char first = c->data[t->start];
    if (t->type != JSMN_PRIMITIVE || !(first == '-' || (first >= '0' && first <= '9')))
        return fail_tok(c, SC_ERR_PARSE, tok, "expected a number, got %s", type_name(c, tok));
    size_t n = (size_t)(t->end - t->start);
    char text[ATTR_NUMBER_MAX];
    if (n >= sizeof text)
        return fail_tok(c, SC_ERR_PARSE, tok, "number longer than %d characters",
                        ATTR_NUMBER_MAX - 1);
    memcpy(text, c->data + t->start, n);
    text[n] = '\0';
    if (!c->c_locale) {
        c->c_locale = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
        if (!c->c_locale)
            return sc_fail(SC_ERR_NOMEM, c->err, c->err_len, "%s: cannot create the C locale",
                           c->source);
    }
    locale_t previous = uselocale(c->c_locale);
    char *end = NULL;
    double v = strtod(text, &end);
    if (previous)
        uselocale(previous);
    if (end != text + n)
        return fail_tok(c, SC_ERR_PARSE, tok, "invalid number");
    if (!isfinite(v))
        return fail_tok(c, SC_ERR_INVALID, tok, "number out of range");
    *out = v;
    return SC_OK;
}

/* reads an array of exactly count numbers */
static sc_status get_numbers(parse_ctx *c, int tok, int count, double *out)
{
    const jsmntok_t *t = &c->tok[tok];
    if (t->type != JSMN_ARRAY)
        return fail_tok(c, SC_ERR_PARSE, tok, "expected an array of %d numbers, got %s", count,
                        type_name(c, tok));
    if (t->size != count)
        return fail_tok(c, SC_ERR_PARSE, tok, "expected an array of %d numbers, got %d element%s",
                        count, t->size, t->size == 1 ? "" : "s");
    /* elements are read in order and the first non-number stops, so tok + 1 + i is element i */
    for (int i = 0; i < count; i++) {
        sc_status st = get_number(c, tok + 1 + i, &out[i]);
        if (st != SC_OK)
            return st;
    }
    return SC_OK;
}

/* looks a member's key up in names[count]; unknown and repeated keys are errors */
static sc_status match_key(parse_ctx *c, int key, const char *const *names, int count,
                           unsigned *seen, int *index)
{
    char name[ATTR_KEY_MAX];
    size_t len = decode_string(c, key, name, sizeof name);
    int found = -1;
    for (int i = 0; i < count && len < sizeof name && found < 0; i++)
        if (strcmp(name, names[i]) == 0)
            found = i;
    char shown[ATTR_SHOW_MAX + 8];
    show_string(c, key, shown, sizeof shown);
    if (found < 0) {
        char expected[ATTR_MAX_NAMES * (SC_ATTR_NAME_MAX + 2)];
        size_t used = 0;
        expected[0] = '\0';
        for (int i = 0; i < count && used + 1 < sizeof expected; i++) {
            int w =
                snprintf(expected + used, sizeof expected - used, "%s%s", i ? ", " : "", names[i]);
            used += w > 0 ? (size_t)w : 0;
        }
        return fail_tok(c, SC_ERR_PARSE, key, "unknown key \"%s\" (expected %s)", shown, expected);
    }
    if (*seen & (1u << found))
        return fail_tok(c, SC_ERR_PARSE, key, "duplicate key \"%s\"", shown);
    *seen |= 1u << found;
    *index = found;
    return SC_OK;
}

/* an axis scaled by its largest component first, so that no finite input overflows */
static int unit_axis(const double v[3], sc_vec3 *out)
{
    double m = fmax(fabs(v[0]), fmax(fabs(v[1]), fabs(v[2])));
    if (!(m > 0))
        return 0;
    sc_vec3 s = v3(v[0] / m, v[1] / m, v[2] / m);
    *out = v3_scale(s, 1.0 / v3_len(s));
    return 1;
}

/* one joint object {"axis", "limits", "stiffness"} for segment s of one leg (-1: every leg) */
static sc_status apply_joint(parse_ctx *c, int obj, int leg, int s)
{
    sc_status st = expect_object(c, obj);
    if (st != SC_OK)
        return st;
    int first = leg < 0 ? 0 : leg, last = leg < 0 ? c->a.leg_count - 1 : leg;
    unsigned seen = 0;
    int key = obj + 1;
    for (int m = 0; m < c->tok[obj].size; m++) {
        int value = key + 1, which = -1;
        st = match_key(c, key, joint_keys, JOINT_KEY_COUNT, &seen, &which);
        if (st != SC_OK)
            return st;
        double v[3];
        sc_vec3 axis = v3(0, 0, 0);
        if (which == 0) {
            st = get_numbers(c, value, 3, v);
            if (st == SC_OK && !unit_axis(v, &axis))
                st = fail_tok(c, SC_ERR_INVALID, value, "must not be the zero vector");
        } else if (which == 1) {
            st = get_numbers(c, value, 2, v);
        } else {
            st = get_number(c, value, v);
        }
        if (st != SC_OK)
            return st;
        for (int l = first; l <= last; l++) {
            sc_joint_attr *joint = &c->a.legs[l].joints[s];
            if (which == 0) {
                joint->axis = axis;
            } else if (which == 1) {
                joint->limit_min = v[0];
                joint->limit_max = v[1];
            } else {
                joint->stiffness = v[0];
            }
            c->joint_tok[l][s][which] = value;
        }
        key = skip_value(c, value);
    }
    return SC_OK;
}

/* "joints": {segment: joint object} for one leg (-1: every leg) */
static sc_status apply_joints(parse_ctx *c, int obj, int leg)
{
    sc_status st = expect_object(c, obj);
    if (st != SC_OK)
        return st;
    /* every leg has the segments of the defaults for its leg count */
    const sc_leg_attr *shape = &c->a.legs[0];
    const char *names[SC_MAX_LEG_JOINTS];
    for (int j = 0; j < shape->joint_count; j++)
        names[j] = shape->joints[j].segment;
    unsigned seen = 0;
    int key = obj + 1;
    for (int m = 0; m < c->tok[obj].size; m++) {
        int value = key + 1, s = -1;
        st = match_key(c, key, names, shape->joint_count, &seen, &s);
        if (st == SC_OK)
            st = apply_joint(c, value, leg, s);
        if (st != SC_OK)
            return st;
        key = skip_value(c, value);
    }
    return SC_OK;
}

/* a leg object {"MaxStride", "MaxHeight", "joints"} for one leg (-1: every leg) */
static sc_status apply_leg(parse_ctx *c, int obj, int leg)
{
    sc_status st = expect_object(c, obj);
    if (st != SC_OK)
        return st;
    const char *names[LEG_NUMBER_COUNT + 1];
    for (int k = 0; k < LEG_NUMBER_COUNT; k++)
        names[k] = leg_numbers[k].key;
    names[LEG_NUMBER_COUNT] = "joints";
    int first = leg < 0 ? 0 : leg, last = leg < 0 ? c->a.leg_count - 1 : leg;
    unsigned seen = 0;
    int key = obj + 1;
    for (int m = 0; m < c->tok[obj].size; m++) {
        int value = key + 1, which = -1;
        st = match_key(c, key, names, LEG_NUMBER_COUNT + 1, &seen, &which);
        if (st != SC_OK)
            return st;
        if (which == LEG_NUMBER_COUNT) {
            st = apply_joints(c, value, leg);
        } else {
            double v;
            st = get_number(c, value, &v);
            for (int l = first; st == SC_OK && l <= last; l++) {
                *number_at(&c->a.legs[l], &leg_numbers[which]) = v;
                c->leg_tok[l][which] = value;
            }
        }
        if (st != SC_OK)
            return st;
        key = skip_value(c, value);
    }
    return SC_OK;
}

/* "per_leg": {leg name: leg object} */
static sc_status apply_per_leg(parse_ctx *c, int obj)
{
    sc_status st = expect_object(c, obj);
    if (st != SC_OK)
        return st;
    const char *names[SC_MAX_LEGS];
    for (int l = 0; l < c->a.leg_count; l++)
        names[l] = c->a.legs[l].name;
    unsigned seen = 0;
    int key = obj + 1;
    for (int m = 0; m < c->tok[obj].size; m++) {
        int value = key + 1, leg = -1;
        st = match_key(c, key, names, c->a.leg_count, &seen, &leg);
        if (st == SC_OK)
            st = apply_leg(c, value, leg);
        if (st != SC_OK)
            return st;
        key = skip_value(c, value);
    }
    return SC_OK;
}

/* turns a validation fault into a message at the value that caused it */
static sc_status report_fault(parse_ctx *c, const attr_fault *f)
{
    int tok = -1, at = -1;
    switch (f->kind) {
    case FAULT_GLOBAL:
        tok = c->global_tok[f->index];
        break;
    case FAULT_GAIT:
        tok = c->gait_tok;
        break;
    case FAULT_LEG:
        tok = c->leg_tok[f->leg][f->index];
        break;
    case FAULT_AXIS:
        tok = c->joint_tok[f->leg][f->joint][0];
        break;
    case FAULT_LIMITS:
        tok = c->joint_tok[f->leg][f->joint][1];
        if (tok >= 0 && f->element >= 0)
            at = tok + 1 + f->element;
        break;
    case FAULT_STIFFNESS:
        tok = c->joint_tok[f->leg][f->joint][2];
        break;
    default:
        break; /* species, legs, names and segments are checked while reading */
    }
    char path[ATTR_PATH_MAX];
    if (tok < 0) {
        fault_struct_path(&c->a, f, path, sizeof path);
        return fail_at(c, SC_ERR_INVALID, tok_begin(&c->tok[0]), path, "%s", f->message);
    }
    json_path(c, tok, path, sizeof path);
    return fail_at(c, SC_ERR_INVALID, tok_begin(&c->tok[at >= 0 ? at : tok]), path, "%s",
                   f->message);
}

enum { ROOT_SPECIES, ROOT_LEGS, ROOT_GLOBALS };
#define ROOT_GAIT (ROOT_GLOBALS + GLOBAL_NUMBER_COUNT)
#define ROOT_LEG_DEFAULTS (ROOT_GAIT + 1)
#define ROOT_PER_LEG (ROOT_GAIT + 2)
#define ROOT_KEY_COUNT (ROOT_GAIT + 3)

static sc_status parse_document(parse_ctx *c)
{
    if (c->tok[0].type != JSMN_OBJECT)
        return fail_tok(c, SC_ERR_PARSE, 0, "expected an object, got %s", type_name(c, 0));
    const char *names[ROOT_KEY_COUNT];
    names[ROOT_SPECIES] = "species";
    names[ROOT_LEGS] = "legs";
    for (int g = 0; g < GLOBAL_NUMBER_COUNT; g++)
        names[ROOT_GLOBALS + g] = global_numbers[g].key;
    names[ROOT_GAIT] = "gait";
    names[ROOT_LEG_DEFAULTS] = "leg_defaults";
    names[ROOT_PER_LEG] = "per_leg";

    /* every key first: the defaults depend on "legs", and leg_defaults go before per_leg */
    int value[ROOT_KEY_COUNT];
    for (int k = 0; k < ROOT_KEY_COUNT; k++)
        value[k] = -1;
    unsigned seen = 0;
    int key = 1;
    for (int m = 0; m < c->tok[0].size; m++) {
        int which = -1;
        sc_status st = match_key(c, key, names, ROOT_KEY_COUNT, &seen, &which);
        if (st != SC_OK)
            return st;
        value[which] = key + 1;
        key = skip_value(c, key + 1);
    }

    size_t root = tok_begin(&c->tok[0]);
    if (value[ROOT_LEGS] < 0)
        return fail_at(c, SC_ERR_PARSE, root, "legs", "missing required key");
    double legs;
    sc_status st = get_number(c, value[ROOT_LEGS], &legs);
    if (st != SC_OK)
        return st;
    if (legs != 6 && legs != 8)
        return fail_tok(c, SC_ERR_INVALID, value[ROOT_LEGS], "must be 6 or 8");
    st = sc_attributes_default((int)legs, &c->a, c->err, c->err_len);
    if (st != SC_OK)
        return st;

    int t = value[ROOT_SPECIES];
    if (t < 0)
        return fail_at(c, SC_ERR_PARSE, root, "species", "missing required key");
    if (c->tok[t].type != JSMN_STRING)
        return fail_tok(c, SC_ERR_PARSE, t, "expected a string, got %s", type_name(c, t));
    size_t len = decode_string(c, t, c->a.species, sizeof c->a.species);
    if (len >= sizeof c->a.species)
        return fail_tok(c, SC_ERR_INVALID, t, "longer than %d bytes", SC_ATTR_NAME_MAX - 1);
    if (len == 0)
        return fail_tok(c, SC_ERR_INVALID, t, "must not be empty");
    for (size_t i = 0; i < len; i++)
        if ((unsigned char)c->a.species[i] < 0x20 || c->a.species[i] == 0x7F)
            return fail_tok(c, SC_ERR_INVALID, t, "must not contain control characters");

    for (int g = 0; g < GLOBAL_NUMBER_COUNT; g++) {
        t = value[ROOT_GLOBALS + g];
        if (t < 0)
            continue;
        st = get_number(c, t, number_at(&c->a, &global_numbers[g]));
        if (st != SC_OK)
            return st;
        c->global_tok[g] = t;
    }

    t = value[ROOT_GAIT];
    if (t >= 0) {
        if (c->tok[t].type != JSMN_STRING)
            return fail_tok(c, SC_ERR_PARSE, t, "expected a string, got %s", type_name(c, t));
        char name[ATTR_KEY_MAX];
        len = decode_string(c, t, name, sizeof name);
        if (len >= sizeof name || sc_gait_parse(name, &c->a.gait) != SC_OK) {
            char shown[ATTR_SHOW_MAX + 8];
            show_string(c, t, shown, sizeof shown);
            return fail_tok(c, SC_ERR_INVALID, t,
                            "unknown gait \"%s\" (expected tripod, ripple, tetrapod or wave)",
                            shown);
        }
        c->gait_tok = t;
    }

    if (value[ROOT_LEG_DEFAULTS] >= 0 && (st = apply_leg(c, value[ROOT_LEG_DEFAULTS], -1)) != SC_OK)
        return st;
    if (value[ROOT_PER_LEG] >= 0 && (st = apply_per_leg(c, value[ROOT_PER_LEG])) != SC_OK)
        return st;

    attr_fault f;
    if (find_fault(&c->a, &f))
        return report_fault(c, &f);
    return SC_OK;
}

sc_status sc_attributes_parse_json(const char *data, size_t size, const char *source_name,
                                   sc_attributes *out, char *err, size_t err_len)
{
    const char *source = source_name ? source_name : "<memory>";
    if (!out)
        return sc_fail(SC_ERR_INVALID, err, err_len, "%s: out is NULL", source);
    if (!data && size > 0)
        return sc_fail(SC_ERR_INVALID, err, err_len, "%s: data is NULL", source);
    if (size > ATTR_MAX_INPUT)
        return sc_fail(SC_ERR_PARSE, err, err_len, "%s: larger than %u bytes", source,
                       ATTR_MAX_INPUT);

    /* the context holds the result; it is large but bounded (a few kB) */
    parse_ctx c;
    memset(&c, 0, sizeof c);
    c.data = data ? data : "";
    c.size = size;
    c.source = source;
    c.err = err;
    c.err_len = err_len;
    c.gait_tok = -1;
    for (int g = 0; g < GLOBAL_NUMBER_COUNT; g++)
        c.global_tok[g] = -1;
    for (int l = 0; l < SC_MAX_LEGS; l++) {
        for (int k = 0; k < LEG_NUMBER_COUNT; k++)
            c.leg_tok[l][k] = -1;
        for (int j = 0; j < SC_MAX_LEG_JOINTS; j++)
            for (int k = 0; k < JOINT_KEY_COUNT; k++)
                c.joint_tok[l][j][k] = -1;
    }

    sc_status st = tokenize(&c);
    if (st == SC_OK)
        st = parse_document(&c);
    free(c.tok);
    if (c.c_locale)
        freelocale(c.c_locale);
    if (st == SC_OK)
        *out = c.a;
    return st;
}

sc_status sc_attributes_load_json(const char *path, sc_attributes *out, char *err, size_t err_len)
{
    if (!path)
        return sc_fail(SC_ERR_INVALID, err, err_len, "sc_attributes_load_json: path is NULL");
    if (!out)
        return sc_fail(SC_ERR_INVALID, err, err_len, "%s: out is NULL", path);
    FILE *file = fopen(path, "rb");
    if (!file)
        return sc_fail(SC_ERR_IO, err, err_len, "%s: cannot open: %s", path, strerror(errno));
    /* read it all, growing the buffer, never past ATTR_MAX_INPUT + 1 bytes */
    size_t len = 0, cap = 4096;
    char *buf = malloc(cap);
    sc_status st = SC_OK;
    if (!buf)
        st = sc_fail(SC_ERR_NOMEM, err, err_len, "%s: out of memory", path);
    while (st == SC_OK) {
        if (len > ATTR_MAX_INPUT) {
            st = sc_fail(SC_ERR_IO, err, err_len, "%s: larger than %u bytes", path, ATTR_MAX_INPUT);
            break;
        }
        if (len == cap) {
            char *grown = realloc(buf, cap * 2);
            if (!grown) {
                st = sc_fail(SC_ERR_NOMEM, err, err_len, "%s: out of memory", path);
                break;
            }
            buf = grown;
            cap *= 2;
        }
        size_t got = fread(buf + len, 1, cap - len, file);
        len += got;
        if (got == 0) {
            if (ferror(file))
                st = sc_fail(SC_ERR_IO, err, err_len, "%s: cannot read: %s", path, strerror(errno));
            break;
        }
    }
    fclose(file);
    if (st == SC_OK)
        st = sc_attributes_parse_json(buf, len, path, out, err, err_len);
    free(buf);
    return st;
}
