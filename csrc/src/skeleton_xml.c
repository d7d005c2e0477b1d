/* OGRE XML skeletons (ogreskeletonxml.dtd) read and written with libxml2, converted to Z up. */
#include <errno.h>
#include <limits.h>
#include <locale.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libxml/globals.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <libxml/xmlerror.h>

#include "error.h"
#include "scuttle/skeleton.h"
#include "vecmath.h"

/* OGRE stores bone handles as unsigned 16-bit numbers */
#define SC_XML_MAX_BONE_ID 65535

/* OgreXMLConverter 1.12 refuses skeletons with more bones than this (OGRE_MAX_NUM_BONES) */
#define SC_OGRE_MAX_BONES 256

/* numbers longer than this are not accepted (no real skeleton needs them) */
#define SC_XML_MAX_NUMBER_LEN 512

/* ---- axis conventions ---- */

/* the file's right, forward and up directions in file coordinates; core = (right, forward, up) */
typedef struct axis_frame {
    sc_vec3 right, forward, up;
} axis_frame;

sc_axis_def sc_default_axis_def(void)
{
    sc_axis_def def = {SC_AXIS_POS_Y, SC_AXIS_NEG_Z};
    return def;
}

sc_status sc_axis_parse(const char *text, sc_axis *out)
{
    if (!text || !out)
        return SC_ERR_INVALID;
    int negative = 0;
    if (*text == '+' || *text == '-') {
        negative = *text == '-';
        text++;
    }
    if (text[0] == '\0' || text[1] != '\0')
        return SC_ERR_INVALID;
    int base;
    switch (text[0]) {
    case 'x':
    case 'X':
        base = SC_AXIS_POS_X;
        break;
    case 'y':
    case 'Y':
        base = SC_AXIS_POS_Y;
        break;
    case 'z':
    case 'Z':
        base = SC_AXIS_POS_Z;
        break;
    default:
        return SC_ERR_INVALID;
    }
    *out = (sc_axis)(negative ? base + 3 : base);
    return SC_OK;
}

/* unit vector of an axis, or 0 when the value is not an sc_axis */
static int axis_vector(sc_axis axis, sc_vec3 *out)
{
    static const double units[6][3] = {{1, 0, 0},  {0, 1, 0},  {0, 0, 1},
                                       {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
    int i = (int)axis;
    if (i < 0 || i > 5)
        return 0;
    *out = v3(units[i][0], units[i][1], units[i][2]);
    return 1;
}

/* builds the file frame of a convention (NULL means OGRE's) or explains why it is invalid */
static sc_status axis_frame_make(const sc_axis_def *axes, axis_frame *frame, char *err,
                                 size_t err_len)
{
    sc_axis_def def = axes ? *axes : sc_default_axis_def();
    sc_vec3 up, forward;
    if (!axis_vector(def.file_up, &up) || !axis_vector(def.file_forward, &forward))
        return sc_fail(SC_ERR_INVALID, err, err_len, "axis convention: unknown axis value");
    if (fabs(v3_dot(up, forward)) > 0.5)
        return sc_fail(SC_ERR_INVALID, err, err_len,
                       "axis convention: up and forward axes are parallel");
    frame->up = up;
    frame->forward = forward;
    frame->right = v3_cross(forward, up);
    return SC_OK;
}

static sc_vec3 to_core(const axis_frame *f, sc_vec3 v)
{
    return v3(v3_dot(f->right, v), v3_dot(f->forward, v), v3_dot(f->up, v));
}

static sc_vec3 to_file(const axis_frame *f, sc_vec3 c)
{
    return v3_add(v3_add(v3_scale(f->right, c.x), v3_scale(f->forward, c.y)), v3_scale(f->up, c.z));
}

/* which file coordinate (0, 1, 2) a unit axis vector lies along */
static int axis_index(sc_vec3 a)
{
    return a.x != 0 ? 0 : (a.y != 0 ? 1 : 2);
}

static double component(sc_vec3 v, int i)
{
    return i == 0 ? v.x : (i == 1 ? v.y : v.z);
}

/* scale factors are conjugated by the signed permutation, so they only permute (signs kept) */
static sc_vec3 scale_to_core(const axis_frame *f, sc_vec3 s)
{
    return v3(component(s, axis_index(f->right)), component(s, axis_index(f->forward)),
              component(s, axis_index(f->up)));
}

static sc_vec3 scale_to_file(const axis_frame *f, sc_vec3 c)
{
    double out[3];
    out[axis_index(f->right)] = c.x;
    out[axis_index(f->forward)] = c.y;
    out[axis_index(f->up)] = c.z;
    return v3(out[0], out[1], out[2]);
}

/* ---- small helpers ---- */

static char *dup_string(const char *s)
{
    size_t n = strlen(s) + 1;
    char *copy = malloc(n);
    if (copy)
        memcpy(copy, s, n);
    return copy;
}

/* length of the valid UTF-8 sequence at p (its code point in *cp), or 0 when invalid */
static int utf8_next(const unsigned char *p, unsigned *cp)
{
    unsigned c = p[0];
    int extra;
    unsigned value;
    if (c < 0x80) {
        *cp = c;
        return 1;
    } else if ((c & 0xe0) == 0xc0) {
        extra = 1;
        value = c & 0x1f;
    } else if ((c & 0xf0) == 0xe0) {
        extra = 2;
        value = c & 0x0f;
    } else if ((c & 0xf8) == 0xf0) {
        extra = 3;
        value = c & 0x07;
    } else {
        return 0;
    }
    for (int i = 1; i <= extra; i++) {
        if ((p[i] & 0xc0) != 0x80)
            return 0;
        value = (value << 6) | (p[i] & 0x3f);
    }
    /* overlong forms, surrogates and values past Unicode */
    if ((extra == 1 && value < 0x80) || (extra == 2 && value < 0x800) ||
        (extra == 3 && value < 0x10000) || value > 0x10ffff || (value >= 0xd800 && value <= 0xdfff))
        return 0;
    *cp = value;
    return extra + 1;
}

/* 1 when s is non-empty valid UTF-8 without control characters (which XML cannot round-trip) */
static int valid_name(const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    if (!*p)
        return 0;
    while (*p) {
        unsigned cp;
        int n = utf8_next(p, &cp);
        if (!n || cp < 0x20 || (cp >= 0x7f && cp < 0xa0) || cp == 0xfffe || cp == 0xffff)
            return 0;
        p += n;
    }
    return 1;
}

/* makes a message one line of valid UTF-8: control characters become spaces and bytes of broken
   sequences (e.g. cut by truncation) become '?' */
static void sanitize_message(char *s)
{
    unsigned char *p = (unsigned char *)s;
    while (*p) {
        unsigned cp;
        int n = utf8_next(p, &cp);
        if (!n) {
            *p++ = '?';
        } else {
            if (cp < 0x20 || cp == 0x7f)
                *p = ' ';
            p += n;
        }
    }
}

/* unit quaternion from OGRE's angle (radians) and axis: built as given, then normalised as
   Ogre::Node::setOrientation does; returns 0 when the axis is zero and the angle is not */
static int quat_from_angle_axis(double angle, sc_vec3 axis, sc_quat *out)
{
    double s = sin(0.5 * angle);
    sc_quat q = quat(cos(0.5 * angle), axis.x * s, axis.y * s, axis.z * s);
    double m = fmax(fmax(fabs(q.w), fabs(q.x)), fmax(fabs(q.y), fabs(q.z)));
    if (angle != 0.0 && v3_len(axis) == 0.0)
        return 0;
    if (!(m > 0) || !isfinite(m))
        return 0;
    q = quat(q.w / m, q.x / m, q.y / m, q.z / m);
    double l = sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    *out = quat(q.w / l, q.x / l, q.y / l, q.z / l);
    return 1;
}

/* ---- validation shared by the reader, the writer and from_arrays ---- */

/* a bone name with its index, for sorting */
typedef struct name_entry {
    const char *name;
    int index;
} name_entry;

static int compare_names(const void *a, const void *b)
{
    const name_entry *x = a, *y = b;
    int c = strcmp(x->name, y->name);
    if (c)
        return c;
    return (x->index > y->index) - (x->index < y->index);
}

/* sorted (name, index) table of the bones; NULL when out of memory */
static name_entry *name_table(const sc_bone *bones, int count)
{
    name_entry *table = malloc(sizeof *table * (size_t)(count > 0 ? count : 1));
    if (!table)
        return NULL;
    for (int i = 0; i < count; i++) {
        table[i].name = bones[i].name;
        table[i].index = i;
    }
    qsort(table, (size_t)count, sizeof *table, compare_names);
    return table;
}

/* index of the first bone (in bone order) whose name an earlier bone already has, else -1;
 *first receives the earlier bone's index */
static int first_duplicate(const name_entry *table, int count, int *first)
{
    int best = -1, group = 0;
    for (int i = 1; i < count; i++) {
        if (strcmp(table[i - 1].name, table[i].name) != 0) {
            group = i;
            continue;
        }
        /* sorted by (name, index): the group's first entry is the earliest bone of that name */
        if (best < 0 || table[i].index < best) {
            best = table[i].index;
            *first = table[group].index;
        }
    }
    return best;
}

/* index of the bone with this name via the sorted table, else -1 */
static int table_find(const name_entry *table, int count, const char *name)
{
    int lo = 0, hi = count - 1;
    while (lo <= hi) {
        int mid = lo + (hi - lo) / 2;
        int c = strcmp(table[mid].name, name);
        if (c == 0)
            return table[mid].index;
        if (c < 0)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return -1;
}

/* index of a bone that is its own ancestor, else -1; parents must already be in range */
static int find_cycle(const sc_bone *bones, int count, int *out_of_memory)
{
    unsigned char *state = calloc((size_t)(count > 0 ? count : 1), 1);
    *out_of_memory = 0;
    if (!state) {
        *out_of_memory = 1;
        return -1;
    }
    int found = -1;
    for (int i = 0; i < count && found < 0; i++) {
        /* walk up marking bones as on the current path (1) until a finished bone (2) or a root */
        int b = i;
        while (b >= 0 && state[b] == 0) {
            state[b] = 1;
            b = bones[b].parent;
        }
        if (b >= 0 && state[b] == 1)
            found = b;
        for (b = i; b >= 0 && state[b] == 1; b = bones[b].parent)
            state[b] = 2;
    }
    free(state);
    return found;
}

/* checks a skeleton built in memory: names, parents, cycles and finite values */
static sc_status validate_skeleton(const sc_skeleton *s, char *err, size_t err_len)
{
    if (s->bone_count < 0 || (s->bone_count > 0 && !s->bones))
        return sc_fail(SC_ERR_INVALID, err, err_len, "skeleton: bad bone count or bone array");
    for (int i = 0; i < s->bone_count; i++) {
        const sc_bone *b = &s->bones[i];
        if (!b->name || !valid_name(b->name))
            return sc_fail(SC_ERR_INVALID, err, err_len,
                           "bone %d: name is missing, empty, not UTF-8 or has control characters",
                           i);
        if (b->parent < -1 || b->parent >= s->bone_count)
            return sc_fail(SC_ERR_INVALID, err, err_len,
                           "bone \"%s\": parent index %d out of range", b->name, b->parent);
        if (b->parent == i)
            return sc_fail(SC_ERR_INVALID, err, err_len, "bone \"%s\": is its own parent", b->name);
        if (!v3_finite(b->position) || !v3_finite(b->scale) || !isfinite(b->rotation.w) ||
            !isfinite(b->rotation.x) || !isfinite(b->rotation.y) || !isfinite(b->rotation.z))
            return sc_fail(SC_ERR_INVALID, err, err_len, "bone \"%s\": non-finite transform",
                           b->name);
        double qn = b->rotation.w * b->rotation.w + b->rotation.x * b->rotation.x +
                    b->rotation.y * b->rotation.y + b->rotation.z * b->rotation.z;
        if (!(qn > 1e-24))
            return sc_fail(SC_ERR_INVALID, err, err_len, "bone \"%s\": zero rotation quaternion",
                           b->name);
    }
    name_entry *table = name_table(s->bones, s->bone_count);
    if (!table)
        return sc_fail(SC_ERR_NOMEM, err, err_len, "skeleton: out of memory");
    int first = -1;
    int dup = first_duplicate(table, s->bone_count, &first);
    free(table);
    if (dup >= 0)
        return sc_fail(SC_ERR_INVALID, err, err_len,
                       "bone %d: duplicate name \"%s\" (also bone %d)", dup, s->bones[dup].name,
                       first);
    int oom;
    int cycle = find_cycle(s->bones, s->bone_count, &oom);
    if (oom)
        return sc_fail(SC_ERR_NOMEM, err, err_len, "skeleton: out of memory");
    if (cycle >= 0)
        return sc_fail(SC_ERR_INVALID, err, err_len, "bone \"%s\": is its own ancestor",
                       s->bones[cycle].name);
    return SC_OK;
}

/* ---- public helpers ---- */

int sc_skeleton_find(const sc_skeleton *skeleton, const char *name)
{
    if (!skeleton || !name)
        return -1;
    for (int i = 0; i < skeleton->bone_count; i++)
        if (skeleton->bones[i].name && strcmp(skeleton->bones[i].name, name) == 0)
            return i;
    return -1;
}

void sc_skeleton_free(sc_skeleton *skeleton)
{
    if (!skeleton)
        return;
    for (int i = 0; i < skeleton->bone_count; i++)
        free(skeleton->bones[i].name);
    free(skeleton->bones);
    free(skeleton);
}

sc_status sc_skeleton_from_arrays(int bone_count, const char *const *names, const int *parents,
                                  const double *positions, const double *rotations,
                                  sc_skeleton **out, char *err, size_t err_len)
{
    if (!out)
        return sc_fail(SC_ERR_INVALID, err, err_len, "skeleton: no output pointer");
    *out = NULL;
    if (bone_count < 0 || bone_count > SC_XML_MAX_BONE_ID + 1)
        return sc_fail(SC_ERR_INVALID, err, err_len, "skeleton: bone count %d out of range",
                       bone_count);
    if (bone_count > 0 && (!names || !parents))
        return sc_fail(SC_ERR_INVALID, err, err_len, "skeleton: names and parents are required");
    sc_skeleton *s = calloc(1, sizeof *s);
    if (!s)
        return sc_fail(SC_ERR_NOMEM, err, err_len, "skeleton: out of memory");
    s->bones = calloc((size_t)(bone_count > 0 ? bone_count : 1), sizeof *s->bones);
    if (!s->bones) {
        free(s);
        return sc_fail(SC_ERR_NOMEM, err, err_len, "skeleton: out of memory");
    }
    /* copy bone by bone so that a failure frees exactly what was made */
    for (int i = 0; i < bone_count; i++) {
        sc_bone *b = &s->bones[i];
        if (!names[i]) {
            sc_skeleton_free(s);
            return sc_fail(SC_ERR_INVALID, err, err_len, "bone %d: name is NULL", i);
        }
        b->name = dup_string(names[i]);
        if (!b->name) {
            sc_skeleton_free(s);
            return sc_fail(SC_ERR_NOMEM, err, err_len, "skeleton: out of memory");
        }
        s->bone_count = i + 1;
        b->id = i;
        b->parent = parents[i];
        b->position = positions ? v3(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2])
                                : v3(0, 0, 0);
        b->rotation = rotations ? quat(rotations[4 * i], rotations[4 * i + 1], rotations[4 * i + 2],
                                       rotations[4 * i + 3])
                                : quat_identity();
        b->scale = v3(1, 1, 1);
    }
    sc_status st = validate_skeleton(s, err, err_len);
    if (st != SC_OK) {
        sc_skeleton_free(s);
        return st;
    }
    for (int i = 0; i < bone_count; i++)
        s->bones[i].rotation = quat_normalize(s->bones[i].rotation);
    *out = s;
    return SC_OK;
}

/* ---- reading ---- */

/* state of one parse: where messages go and what libxml2 reported */
typedef struct reader {
    const char *source;
    char *err;
    size_t err_len;
    axis_frame frame;
    char *xml_message; /* first libxml2 error, owned */
    long xml_line;
    int xml_failed;
} reader;

/* formats "source:line: message" into the error buffer and returns status */
static sc_status fail_at(const reader *r, long line, sc_status status, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static sc_status fail_at(const reader *r, long line, sc_status status, const char *fmt, ...)
{
    if (!r->err || r->err_len == 0)
        return status;
    int n = line > 0 ? snprintf(r->err, r->err_len, "%s:%ld: ", r->source, line)
                     : snprintf(r->err, r->err_len, "%s: ", r->source);
    if (n >= 0 && (size_t)n < r->err_len) {
        va_list args;
        va_start(args, fmt);
        vsnprintf(r->err + n, r->err_len - (size_t)n, fmt, args);
        va_end(args);
    }
    sanitize_message(r->err);
    return status;
}

/* libxml2 structured error callback: keeps the first error instead of printing it */
static void capture_xml_error(void *data, xmlErrorPtr error)
{
    reader *r = data;
    if (!error || error->level < XML_ERR_ERROR || r->xml_failed)
        return;
    r->xml_failed = 1;
    r->xml_line = error->line;
    if (error->message) {
        r->xml_message = dup_string(error->message);
        /* drop the trailing newline and any control characters from the one-line message */
        if (r->xml_message) {
            size_t n = strlen(r->xml_message);
            while (n > 0 && (r->xml_message[n - 1] == '\n' || r->xml_message[n - 1] == ' '))
                r->xml_message[--n] = '\0';
            for (char *p = r->xml_message; *p; p++)
                if ((unsigned char)*p < 0x20)
                    *p = ' ';
        }
    }
}

/* libxml2 generic error callback: swallowed (its messages also reach the structured one) */
static void ignore_generic_error(void *data, const char *msg, ...)
{
    (void)data;
    (void)msg;
}

static int is_element(xmlNodePtr n, const char *name)
{
    return n && n->type == XML_ELEMENT_NODE && xmlStrEqual(n->name, (const xmlChar *)name);
}

static long node_line(xmlNodePtr n)
{
    return n ? xmlGetLineNo(n) : -1;
}

/* what an element belongs to, used as a message prefix: bone "name" or the element */
typedef struct owner {
    const char *bone; /* bone name if known */
    const char *element;
} owner;

static sc_status fail_in(const reader *r, xmlNodePtr node, const owner *o, sc_status status,
                         const char *fmt, ...) __attribute__((format(printf, 5, 6)));
static sc_status fail_in(const reader *r, xmlNodePtr node, const owner *o, sc_status status,
                         const char *fmt, ...)
{
    char message[512];
    va_list args;
    va_start(args, fmt);
    vsnprintf(message, sizeof message, fmt, args);
    va_end(args);
    if (o && o->bone)
        return fail_at(r, node_line(node), status, "bone \"%.200s\": %s", o->bone, message);
    if (o && o->element)
        return fail_at(r, node_line(node), status, "<%s>: %s", o->element, message);
    return fail_at(r, node_line(node), status, "%s", message);
}

/* finds an attribute's text; *out stays NULL when absent; entity references are refused */
static sc_status get_attr(const reader *r, xmlNodePtr node, const owner *o, const char *name,
                          int required, const char **out)
{
    *out = NULL;
    for (xmlAttrPtr a = node->properties; a; a = a->next) {
        if (a->ns || !xmlStrEqual(a->name, (const xmlChar *)name))
            continue;
        if (!a->children) {
            *out = "";
            return SC_OK;
        }
        if (a->children->type != XML_TEXT_NODE || a->children->next || !a->children->content)
            return fail_in(r, node, o, SC_ERR_PARSE,
                           "attribute \"%s\" of <%s> uses an entity reference (not supported)",
                           name, (const char *)node->name);
        *out = (const char *)a->children->content;
        return SC_OK;
    }
    /* inside a bone, name the sub-element the attribute belongs to */
    int nested = o && o->bone && !xmlStrEqual(node->name, (const xmlChar *)"bone");
    if (required)
        return fail_in(r, node, o, SC_ERR_PARSE, "missing attribute \"%s\"%s%s%s", name,
                       nested ? " in <" : "", nested ? (const char *)node->name : "",
                       nested ? ">" : "");
    return SC_OK;
}

static int is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}
static int is_digit(char c)
{
    return c >= '0' && c <= '9';
}

/* parses a decimal number (no hex, no inf/nan) independent of the C locale;
   returns 0 on success, 1 when not a number, 2 when not finite */
static int parse_number(const char *text, double *out)
{
    const char *p = text;
    while (is_space(*p))
        p++;
    const char *start = p;
    if (*p == '+' || *p == '-')
        p++;
    /* spelled-out infinities and NaNs are numbers, just not finite ones */
    static const char *const special[] = {"infinity", "inf", "nan"};
    for (int i = 0; i < 3; i++) {
        size_t n = strlen(special[i]), k = 0;
        while (k < n && p[k] && (p[k] | 0x20) == special[i][k])
            k++;
        if (k == n) {
            const char *rest = p + n;
            while (is_space(*rest))
                rest++;
            if (!*rest)
                return 2;
        }
    }
    int digits = 0;
    while (is_digit(*p)) {
        p++;
        digits++;
    }
    if (*p == '.') {
        p++;
        while (is_digit(*p)) {
            p++;
            digits++;
        }
    }
    if (!digits)
        return 1;
    if (*p == 'e' || *p == 'E') {
        p++;
        if (*p == '+' || *p == '-')
            p++;
        if (!is_digit(*p))
            return 1;
        while (is_digit(*p))
            p++;
    }
    const char *end = p;
    while (is_space(*p))
        p++;
    if (*p)
        return 1;
    size_t len = (size_t)(end - start);
    if (len > SC_XML_MAX_NUMBER_LEN)
        return 1;
    /* copy the token, swapping '.' for the locale's decimal point, then convert */
    const char *point = localeconv()->decimal_point;
    size_t point_len = point && *point ? strlen(point) : 1;
    char buffer[SC_XML_MAX_NUMBER_LEN * 4 + 8];
    if (point_len > 4)
        return 1;
    size_t k = 0;
    for (const char *q = start; q < end; q++) {
        if (*q == '.' && point && *point) {
            memcpy(buffer + k, point, point_len);
            k += point_len;
        } else {
            buffer[k++] = *q;
        }
    }
    buffer[k] = '\0';
    errno = 0;
    char *stop = NULL;
    double v = strtod(buffer, &stop);
    if (stop != buffer + k)
        return 1;
    if (!isfinite(v))
        return 2;
    *out = v;
    return 0;
}

/* reads a required finite number attribute */
static sc_status get_number(const reader *r, xmlNodePtr node, const owner *o, const char *name,
                            double *out)
{
    const char *text;
    sc_status st = get_attr(r, node, o, name, 1, &text);
    if (st != SC_OK)
        return st;
    int rc = parse_number(text, out);
    if (rc == 1)
        return fail_in(r, node, o, SC_ERR_PARSE,
                       "attribute \"%s\" of <%s> is not a number: \"%.40s\"", name,
                       (const char *)node->name, text);
    if (rc == 2)
        return fail_in(r, node, o, SC_ERR_INVALID,
                       "attribute \"%s\" of <%s> is not finite: \"%.40s\"", name,
                       (const char *)node->name, text);
    return SC_OK;
}

/* reads x, y and z attributes */
static sc_status get_vec3(const reader *r, xmlNodePtr node, const owner *o, sc_vec3 *out)
{
    sc_status st = get_number(r, node, o, "x", &out->x);
    if (st == SC_OK)
        st = get_number(r, node, o, "y", &out->y);
    if (st == SC_OK)
        st = get_number(r, node, o, "z", &out->z);
    return st;
}

/* the only element child with this name; *out NULL if absent, error if repeated */
static sc_status only_child(const reader *r, xmlNodePtr parent, const owner *o, const char *name,
                            int required, xmlNodePtr *out)
{
    *out = NULL;
    for (xmlNodePtr c = parent->children; c; c = c->next) {
        if (!is_element(c, name))
            continue;
        if (*out)
            return fail_in(r, c, o, SC_ERR_PARSE, "more than one <%s> in <%s>", name,
                           (const char *)parent->name);
        *out = c;
    }
    if (required && !*out)
        return fail_in(r, parent, o, SC_ERR_PARSE, "<%s> has no <%s>", (const char *)parent->name,
                       name);
    return SC_OK;
}

/* refuses element children other than the allowed names (NULL-terminated list) */
static sc_status only_known_children(const reader *r, xmlNodePtr parent, const owner *o,
                                     const char *const *allowed)
{
    for (xmlNodePtr c = parent->children; c; c = c->next) {
        if (c->type == XML_ENTITY_REF_NODE)
            return fail_in(r, c, o, SC_ERR_PARSE, "entity reference in <%s> (not supported)",
                           (const char *)parent->name);
        if (c->type != XML_ELEMENT_NODE)
            continue;
        int known = 0;
        for (const char *const *a = allowed; *a && !known; a++)
            known = xmlStrEqual(c->name, (const xmlChar *)*a);
        if (!known)
            return fail_in(r, c, o, SC_ERR_PARSE, "unexpected element <%.60s> in <%s>",
                           (const char *)c->name, (const char *)parent->name);
    }
    return SC_OK;
}

/* growable bone array plus per-bone source lines */
typedef struct bone_list {
    sc_bone *bones;
    long *lines;        /* line of each <bone> */
    long *parent_lines; /* line of the <boneparent> giving each bone its parent, 0 if none */
    int count, capacity;
} bone_list;

static void bone_list_free(bone_list *l)
{
    for (int i = 0; i < l->count; i++)
        free(l->bones[i].name);
    free(l->bones);
    free(l->lines);
    free(l->parent_lines);
}

static int bone_list_grow(bone_list *l)
{
    if (l->count < l->capacity)
        return 1;
    if (l->capacity > INT_MAX / 2)
        return 0;
    int cap = l->capacity ? l->capacity * 2 : 64;
    sc_bone *bones = realloc(l->bones, sizeof *bones * (size_t)cap);
    if (!bones)
        return 0;
    l->bones = bones;
    long *lines = realloc(l->lines, sizeof *lines * (size_t)cap);
    if (!lines)
        return 0;
    l->lines = lines;
    long *plines = realloc(l->parent_lines, sizeof *plines * (size_t)cap);
    if (!plines)
        return 0;
    l->parent_lines = plines;
    l->capacity = cap;
    return 1;
}

/* reads one <bone> element into the list */
static sc_status read_bone(const reader *r, xmlNodePtr node, bone_list *list)
{
    owner o = {NULL, "bone"};
    const char *name, *id_text;
    sc_status st = get_attr(r, node, &o, "name", 1, &name);
    if (st != SC_OK)
        return st;
    if (!valid_name(name))
        return fail_in(r, node, &o, SC_ERR_INVALID, "bone name is empty or has control characters");
    o.bone = name;
    st = get_attr(r, node, &o, "id", 1, &id_text);
    if (st != SC_OK)
        return st;
    /* the id: a plain non-negative integer that fits OGRE's 16-bit handle */
    const char *p = id_text;
    while (is_space(*p))
        p++;
    if (*p == '+')
        p++;
    long id = 0;
    int digits = 0;
    while (is_digit(*p) && id <= SC_XML_MAX_BONE_ID) {
        id = id * 10 + (*p - '0');
        p++;
        digits++;
    }
    while (is_space(*p))
        p++;
    if (!digits || *p || id > SC_XML_MAX_BONE_ID)
        return fail_in(r, node, &o, SC_ERR_PARSE,
                       "attribute \"id\" must be an integer 0..%d, not \"%.40s\"",
                       SC_XML_MAX_BONE_ID, id_text);

    static const char *const allowed[] = {"position", "rotation", "scale", NULL};
    st = only_known_children(r, node, &o, allowed);
    xmlNodePtr pos_node = NULL, rot_node = NULL, scale_node = NULL, axis_node = NULL;
    if (st == SC_OK)
        st = only_child(r, node, &o, "position", 1, &pos_node);
    if (st == SC_OK)
        st = only_child(r, node, &o, "rotation", 1, &rot_node);
    if (st == SC_OK)
        st = only_child(r, node, &o, "scale", 0, &scale_node);
    if (st != SC_OK)
        return st;

    sc_vec3 position, axis, scale = v3(1, 1, 1);
    double angle;
    st = get_vec3(r, pos_node, &o, &position);
    if (st == SC_OK)
        st = get_number(r, rot_node, &o, "angle", &angle);
    static const char *const rot_allowed[] = {"axis", NULL};
    if (st == SC_OK)
        st = only_known_children(r, rot_node, &o, rot_allowed);
    if (st == SC_OK)
        st = only_child(r, rot_node, &o, "axis", 1, &axis_node);
    if (st == SC_OK)
        st = get_vec3(r, axis_node, &o, &axis);
    if (st == SC_OK && scale_node) {
        /* OGRE accepts either a uniform "factor" or x, y and z */
        const char *factor;
        st = get_attr(r, scale_node, &o, "factor", 0, &factor);
        if (st == SC_OK && factor) {
            double f;
            st = get_number(r, scale_node, &o, "factor", &f);
            scale = v3(f, f, f);
        } else if (st == SC_OK) {
            st = get_vec3(r, scale_node, &o, &scale);
        }
    }
    if (st != SC_OK)
        return st;

    sc_quat rotation;
    if (!quat_from_angle_axis(angle, axis, &rotation))
        return fail_in(r, axis_node, &o, SC_ERR_INVALID,
                       "rotation axis has zero length but the angle is not zero");

    if (!bone_list_grow(list))
        return fail_at(r, node_line(node), SC_ERR_NOMEM, "out of memory");
    sc_bone *b = &list->bones[list->count];
    b->name = dup_string(name);
    if (!b->name)
        return fail_at(r, node_line(node), SC_ERR_NOMEM, "out of memory");
    b->id = (int)id;
    b->parent = -1;
    b->position = to_core(&r->frame, position);
    sc_vec3 v = to_core(&r->frame, v3(rotation.x, rotation.y, rotation.z));
    b->rotation = quat(rotation.w, v.x, v.y, v.z);
    b->scale = scale_to_core(&r->frame, scale);
    list->lines[list->count] = node_line(node);
    list->parent_lines[list->count] = 0;
    list->count++;
    return SC_OK;
}

/* reads <bones>, then checks names and ids are unique */
static sc_status read_bones(const reader *r, xmlNodePtr bones_node, bone_list *list)
{
    static const char *const allowed[] = {"bone", NULL};
    sc_status st = only_known_children(r, bones_node, NULL, allowed);
    if (st != SC_OK)
        return st;
    for (xmlNodePtr c = bones_node->children; c; c = c->next) {
        if (!is_element(c, "bone"))
            continue;
        st = read_bone(r, c, list);
        if (st != SC_OK)
            return st;
    }
    /* unique ids: one bit per possible id */
    unsigned char *seen = calloc(SC_XML_MAX_BONE_ID / 8 + 1, 1);
    if (!seen)
        return fail_at(r, 0, SC_ERR_NOMEM, "out of memory");
    for (int i = 0; i < list->count; i++) {
        int id = list->bones[i].id;
        if (seen[id / 8] & (1u << (id % 8))) {
            int first = 0;
            while (list->bones[first].id != id)
                first++;
            free(seen);
            return fail_at(r, list->lines[i], SC_ERR_INVALID,
                           "bone \"%.200s\": duplicate id %d (also bone \"%.200s\" at line %ld)",
                           list->bones[i].name, id, list->bones[first].name, list->lines[first]);
        }
        seen[id / 8] |= (unsigned char)(1u << (id % 8));
    }
    free(seen);
    return SC_OK;
}

/* reads <bonehierarchy> into the bones' parent indices */
static sc_status read_hierarchy(const reader *r, xmlNodePtr node, bone_list *list,
                                const name_entry *table)
{
    owner o = {NULL, "boneparent"};
    static const char *const allowed[] = {"boneparent", NULL};
    sc_status st = only_known_children(r, node, NULL, allowed);
    if (st != SC_OK)
        return st;
    for (xmlNodePtr c = node->children; c; c = c->next) {
        if (!is_element(c, "boneparent"))
            continue;
        const char *bone_name, *parent_name;
        st = get_attr(r, c, &o, "bone", 1, &bone_name);
        if (st == SC_OK)
            st = get_attr(r, c, &o, "parent", 1, &parent_name);
        if (st != SC_OK)
            return st;
        int b = table_find(table, list->count, bone_name);
        if (b < 0)
            return fail_in(r, c, &o, SC_ERR_INVALID, "unknown bone \"%.200s\"", bone_name);
        owner bo = {list->bones[b].name, NULL};
        int p = table_find(table, list->count, parent_name);
        if (p < 0)
            return fail_in(r, c, &bo, SC_ERR_INVALID, "unknown parent \"%.200s\"", parent_name);
        if (list->bones[b].parent >= 0)
            return fail_in(r, c, &bo, SC_ERR_INVALID, "parent given twice (first at line %ld)",
                           list->parent_lines[b]);
        if (p == b)
            return fail_in(r, c, &bo, SC_ERR_INVALID, "bone is its own parent");
        list->bones[b].parent = p;
        list->parent_lines[b] = node_line(c);
    }
    return SC_OK;
}

/* walks a parsed document into a skeleton */
static sc_status read_document(const reader *r, xmlDocPtr doc, sc_skeleton **out)
{
    xmlNodePtr root = xmlDocGetRootElement(doc);
    if (!root)
        return fail_at(r, 0, SC_ERR_PARSE, "no root element");
    if (!is_element(root, "skeleton"))
        return fail_at(r, node_line(root), SC_ERR_PARSE, "root element is <%.60s>, not <skeleton>",
                       (const char *)root->name);
    const owner *so = NULL;
    static const char *const allowed[] = {"bones", "bonehierarchy", "animations", "animationlinks",
                                          NULL};
    xmlNodePtr bones_node, hier_node, anims_node, links_node;
    sc_status st = only_known_children(r, root, so, allowed);
    if (st == SC_OK)
        st = only_child(r, root, so, "bones", 1, &bones_node);
    if (st == SC_OK)
        st = only_child(r, root, so, "bonehierarchy", 0, &hier_node);
    if (st == SC_OK)
        st = only_child(r, root, so, "animations", 0, &anims_node);
    if (st == SC_OK)
        st = only_child(r, root, so, "animationlinks", 0, &links_node);
    if (st != SC_OK)
        return st;

    bone_list list = {0};
    st = read_bones(r, bones_node, &list);
    name_entry *table = NULL;
    if (st == SC_OK) {
        table = name_table(list.bones, list.count);
        if (!table)
            st = fail_at(r, 0, SC_ERR_NOMEM, "out of memory");
    }
    if (st == SC_OK) {
        int first = -1;
        int dup = first_duplicate(table, list.count, &first);
        if (dup >= 0)
            st = fail_at(r, list.lines[dup], SC_ERR_INVALID,
                         "bone \"%.200s\": duplicate name (first defined at line %ld)",
                         list.bones[dup].name, list.lines[first]);
    }
    if (st == SC_OK && hier_node)
        st = read_hierarchy(r, hier_node, &list, table);
    free(table);
    if (st == SC_OK) {
        int oom;
        int cycle = find_cycle(list.bones, list.count, &oom);
        if (oom)
            st = fail_at(r, 0, SC_ERR_NOMEM, "out of memory");
        else if (cycle >= 0)
            st = fail_at(r, list.parent_lines[cycle], SC_ERR_INVALID,
                         "bone \"%.200s\": parent chain forms a cycle", list.bones[cycle].name);
    }
    /* animations are only counted: the core keeps rest poses, not clips */
    int animations = 0;
    if (st == SC_OK && anims_node)
        for (xmlNodePtr c = anims_node->children; c; c = c->next)
            animations += is_element(c, "animation");

    sc_skeleton *s = NULL;
    if (st == SC_OK) {
        s = calloc(1, sizeof *s);
        if (!s)
            st = fail_at(r, 0, SC_ERR_NOMEM, "out of memory");
    }
    if (st != SC_OK) {
        bone_list_free(&list);
        return st;
    }
    s->bone_count = list.count;
    s->bones = list.bones ? list.bones : calloc(1, sizeof *s->bones);
    s->animation_count = animations;
    free(list.lines);
    free(list.parent_lines);
    if (!s->bones) {
        free(s);
        return fail_at(r, 0, SC_ERR_NOMEM, "out of memory");
    }
    *out = s;
    return SC_OK;
}

sc_status sc_skeleton_parse_xml(const char *data, size_t size, const char *source_name,
                                const sc_axis_def *axes, sc_skeleton **out, char *err,
                                size_t err_len)
{
    reader r = {0};
    r.source = source_name ? source_name : "<memory>";
    r.err = err;
    r.err_len = err_len;
    if (!out)
        return fail_at(&r, 0, SC_ERR_INVALID, "no output pointer");
    *out = NULL;
    if (!data && size > 0)
        return fail_at(&r, 0, SC_ERR_INVALID, "no data");
    sc_status st = axis_frame_make(axes, &r.frame, err, err_len);
    if (st != SC_OK)
        return st;
    if (size > (size_t)INT_MAX)
        return fail_at(&r, 0, SC_ERR_PARSE, "file too large");
    if (size == 0)
        return fail_at(&r, 0, SC_ERR_PARSE, "malformed XML: empty document");

    xmlInitParser();
    xmlParserCtxtPtr ctxt = xmlNewParserCtxt();
    if (!ctxt)
        return fail_at(&r, 0, SC_ERR_NOMEM, "out of memory");
    /* route libxml2's messages into the reader instead of stderr, restoring the caller's handlers
     */
    xmlStructuredErrorFunc saved_structured = xmlStructuredError;
    void *saved_structured_ctx = xmlStructuredErrorContext;
    xmlGenericErrorFunc saved_generic = xmlGenericError;
    void *saved_generic_ctx = xmlGenericErrorContext;
    xmlSetStructuredErrorFunc(&r, capture_xml_error);
    xmlSetGenericErrorFunc(&r, ignore_generic_error);
    /* no network, no DTD loading, no entity substitution */
    int options = XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING | XML_PARSE_BIG_LINES;
    xmlDocPtr doc = xmlCtxtReadMemory(ctxt, data, (int)size, NULL, NULL, options);
    xmlSetStructuredErrorFunc(saved_structured_ctx, saved_structured);
    xmlSetGenericErrorFunc(saved_generic_ctx, saved_generic);

    if (!doc || r.xml_failed || !ctxt->wellFormed) {
        st = fail_at(&r, r.xml_line, SC_ERR_PARSE, "malformed XML: %.300s",
                     r.xml_message ? r.xml_message : "not well formed");
    } else {
        st = read_document(&r, doc, out);
    }
    free(r.xml_message);
    if (doc)
        xmlFreeDoc(doc);
    xmlFreeParserCtxt(ctxt);
    return st;
}

sc_status sc_skeleton_load_xml(const char *path, const sc_axis_def *axes, sc_skeleton **out,
                               char *err, size_t err_len)
{
    if (!out)
        return sc_fail(SC_ERR_INVALID, err, err_len, "no output pointer");
    *out = NULL;
    if (!path)
        return sc_fail(SC_ERR_INVALID, err, err_len, "no path");
    FILE *f = fopen(path, "rb");
    if (!f)
        return sc_fail(SC_ERR_IO, err, err_len, "%s: cannot open: %s", path, strerror(errno));
    /* read the whole file into a growing buffer (works for pipes too) */
    size_t cap = 1 << 16, len = 0;
    char *data = malloc(cap);
    sc_status st = data ? SC_OK : SC_ERR_NOMEM;
    while (st == SC_OK) {
        if (len == cap) {
            if (cap > (size_t)INT_MAX) {
                st = sc_fail(SC_ERR_PARSE, err, err_len, "%s: file too large", path);
                break;
            }
            char *bigger = realloc(data, cap * 2);
            if (!bigger) {
                st = SC_ERR_NOMEM;
                break;
            }
            data = bigger;
            cap *= 2;
        }
        size_t n = fread(data + len, 1, cap - len, f);
        len += n;
        if (n == 0) {
            if (ferror(f))
                st = sc_fail(SC_ERR_IO, err, err_len, "%s: read error: %s", path, strerror(errno));
            break;
        }
    }
    fclose(f);
    if (st == SC_ERR_NOMEM)
        sc_fail(st, err, err_len, "%s: out of memory", path);
    if (st == SC_OK)
        st = sc_skeleton_parse_xml(data, len, path, axes, out, err, err_len);
    free(data);
    return st;
}

/* ---- writing ---- */

/* growable output text; failed is set once an allocation fails */
typedef struct text {
    char *data;
    size_t len, cap;
    int failed;
} text;

static void text_add(text *t, const char *s, size_t n)
{
    if (t->failed)
        return;
    if (t->len + n + 1 > t->cap) {
        size_t cap = t->cap ? t->cap : 4096;
        while (cap < t->len + n + 1)
            cap *= 2;
        char *bigger = realloc(t->data, cap);
        if (!bigger) {
            t->failed = 1;
            return;
        }
        t->data = bigger;
        t->cap = cap;
    }
    memcpy(t->data + t->len, s, n);
    t->len += n;
    t->data[t->len] = '\0';
}

static void text_str(text *t, const char *s)
{
    text_add(t, s, strlen(s));
}

/* appends s with XML attribute escaping */
static void text_escaped(text *t, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&':
            text_str(t, "&amp;");
            break;
        case '<':
            text_str(t, "&lt;");
            break;
        case '>':
            text_str(t, "&gt;");
            break;
        case '"':
            text_str(t, "&quot;");
            break;
        case '\'':
            text_str(t, "&apos;");
            break;
        default:
            text_add(t, s, 1);
        }
    }
}

/* appends the shortest of %.15g..%.17g that reads back as v, always with '.' as decimal point */
static void text_number(text *t, double v)
{
    char buffer[64];
    if (v == 0.0)
        v = 0.0; /* no "-0" */
    for (int precision = 15; precision <= 17; precision++) {
        snprintf(buffer, sizeof buffer, "%.*g", precision, v);
        if (strtod(buffer, NULL) == v)
            break;
    }
    /* the C library wrote the locale's decimal point; XML wants '.' */
    const char *point = localeconv()->decimal_point;
    if (point && *point && strcmp(point, ".") != 0) {
        char *hit = strstr(buffer, point);
        if (hit) {
            size_t pl = strlen(point);
            *hit = '.';
            memmove(hit + 1, hit + pl, strlen(hit + pl) + 1);
        }
    }
    text_str(t, buffer);
}

static void text_vec3(text *t, const char *indent, const char *element, sc_vec3 v)
{
    text_str(t, indent);
    text_str(t, "<");
    text_str(t, element);
    text_str(t, " x=\"");
    text_number(t, v.x);
    text_str(t, "\" y=\"");
    text_number(t, v.y);
    text_str(t, "\" z=\"");
    text_number(t, v.z);
    text_str(t, "\" />\n");
}

/* the order bones are written in (the k-th gets id k); NULL when out of memory */
static int *write_order(const sc_skeleton *s)
{
    int n = s->bone_count;
    int *order = malloc(sizeof(int) * (size_t)(n > 0 ? n : 1));
    if (!order)
        return NULL;
    /* OgreXMLConverter needs contiguous ids 0..n-1; keep the file's when they are, else renumber */
    for (int k = 0; k < n; k++)
        order[k] = -1;
    int contiguous = 1;
    for (int i = 0; i < n && contiguous; i++) {
        int id = s->bones[i].id;
        if (id < 0 || id >= n || order[id] >= 0)
            contiguous = 0;
        else
            order[id] = i;
    }
    if (!contiguous)
        for (int i = 0; i < n; i++)
            order[i] = i;
    return order;
}

sc_status sc_skeleton_save_xml(const sc_skeleton *skeleton, const char *path,
                               const sc_axis_def *axes, char *err, size_t err_len)
{
    if (!skeleton || !path)
        return sc_fail(SC_ERR_INVALID, err, err_len, "save: no skeleton or no path");
    axis_frame frame;
    sc_status st = axis_frame_make(axes, &frame, err, err_len);
    if (st != SC_OK)
        return st;
    st = validate_skeleton(skeleton, err, err_len);
    if (st != SC_OK)
        return st;
    if (skeleton->bone_count > SC_OGRE_MAX_BONES)
        return sc_fail(SC_ERR_INVALID, err, err_len, "%s: %d bones, more than OGRE's limit of %d",
                       path, skeleton->bone_count, SC_OGRE_MAX_BONES);
    int *order = write_order(skeleton);
    if (!order)
        return sc_fail(SC_ERR_NOMEM, err, err_len, "%s: out of memory", path);

    text t = {0};
    text_str(&t, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    text_str(&t, "<skeleton blendmode=\"average\">\n    <bones>\n");
    for (int k = 0; k < skeleton->bone_count; k++) {
        const sc_bone *b = &skeleton->bones[order[k]];
        char id[32];
        snprintf(id, sizeof id, "%d", k);
        text_str(&t, "        <bone id=\"");
        text_str(&t, id);
        text_str(&t, "\" name=\"");
        text_escaped(&t, b->name);
        text_str(&t, "\">\n");
        text_vec3(&t, "            ", "position", to_file(&frame, b->position));
        /* angle in [0, pi] about a unit axis, as OGRE's Quaternion::ToAngleAxis gives */
        sc_quat q = quat_normalize(b->rotation);
        if (q.w < 0)
            q = quat(-q.w, -q.x, -q.y, -q.z);
        sc_vec3 v = v3(q.x, q.y, q.z);
        double vl = v3_len(v);
        double angle = 2.0 * atan2(vl, q.w);
        sc_vec3 axis = vl > 0 ? to_file(&frame, v3_scale(v, 1.0 / vl)) : v3(1, 0, 0);
        if (!(vl > 0))
            angle = 0.0;
        text_str(&t, "            <rotation angle=\"");
        text_number(&t, angle);
        text_str(&t, "\">\n");
        text_vec3(&t, "                ", "axis", axis);
        text_str(&t, "            </rotation>\n");
        if (b->scale.x != 1.0 || b->scale.y != 1.0 || b->scale.z != 1.0) {
            text_vec3(&t, "            ", "scale", scale_to_file(&frame, b->scale));
        }
        text_str(&t, "        </bone>\n");
    }
    text_str(&t, "    </bones>\n    <bonehierarchy>\n");
    for (int k = 0; k < skeleton->bone_count; k++) {
        const sc_bone *b = &skeleton->bones[order[k]];
        if (b->parent < 0)
            continue;
        text_str(&t, "        <boneparent bone=\"");
        text_escaped(&t, b->name);
        text_str(&t, "\" parent=\"");
        text_escaped(&t, skeleton->bones[b->parent].name);
        text_str(&t, "\" />\n");
    }
    text_str(&t, "    </bonehierarchy>\n</skeleton>\n");
    free(order);
    if (t.failed) {
        free(t.data);
        return sc_fail(SC_ERR_NOMEM, err, err_len, "%s: out of memory", path);
    }

    FILE *f = fopen(path, "wb");
    if (!f) {
        st = sc_fail(SC_ERR_IO, err, err_len, "%s: cannot open for writing: %s", path,
                     strerror(errno));
    } else {
        size_t written = fwrite(t.data, 1, t.len, f);
        int write_errno = errno;
        int close_failed = fclose(f) != 0;
        if (written != t.len || close_failed)
            st = sc_fail(SC_ERR_IO, err, err_len, "%s: write failed: %s", path,
                         strerror(written != t.len ? write_errno : errno));
    }
    free(t.data);
    return st;
}
