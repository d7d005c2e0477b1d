/* Reading OGRE XML skeletons: the shipped rigs, axis conversion, animations, and error messages. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "scuttle/skeleton.h"
#include "testing.h"

/* ---- small math for world transforms ---- */

static sc_quat qmul(sc_quat a, sc_quat b)
{
    sc_quat r = {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
                 a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
                 a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
                 a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
    return r;
}

static sc_vec3 qrot(sc_quat q, sc_vec3 v)
{
    sc_quat p = {0, v.x, v.y, v.z};
    sc_quat c = {q.w, -q.x, -q.y, -q.z};
    sc_quat r = qmul(qmul(q, p), c);
    sc_vec3 out = {r.x, r.y, r.z};
    return out;
}

/* world position and rotation of bone i (parents composed recursively) */
static void world(const sc_skeleton *s, int i, sc_vec3 *pos, sc_quat *rot)
{
    const sc_bone *b = &s->bones[i];
    if (b->parent < 0) {
        *pos = b->position;
        *rot = b->rotation;
        return;
    }
    sc_vec3 pp;
    sc_quat pr;
    world(s, b->parent, &pp, &pr);
    sc_vec3 off = qrot(pr, b->position);
    pos->x = pp.x + off.x;
    pos->y = pp.y + off.y;
    pos->z = pp.z + off.z;
    *rot = qmul(pr, b->rotation);
}

static sc_vec3 world_pos(const sc_skeleton *s, const char *name)
{
    sc_vec3 p = {NAN, NAN, NAN};
    sc_quat q;
    int i = sc_skeleton_find(s, name);
    if (i >= 0)
        world(s, i, &p, &q);
    return p;
}

static double qnorm(sc_quat q)
{
    return sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
}

/* checks that bone `child` exists and has parent `parent` (NULL: a root) */
static void check_parent(const sc_skeleton *s, const char *child, const char *parent)
{
    int c = sc_skeleton_find(s, child);
    CHECKF(c >= 0, "bone %s missing", child);
    if (c < 0)
        return;
    if (!parent) {
        CHECKF(s->bones[c].parent == -1, "%s should be a root", child);
        return;
    }
    int p = sc_skeleton_find(s, parent);
    CHECKF(p >= 0 && s->bones[c].parent == p, "%s should be a child of %s", child, parent);
}

/* ---- the shipped rigs ---- */

typedef struct rig {
    const char *file;
    const char *root;
    int pairs;
    int bones;
    const char *last; /* last jointed segment before the foot */
} rig;

static const rig rigs[] = {
    {"rigs/huntsman.skeleton.xml", "cephalothorax", 4, 42, "metatarsus"},
    {"rigs/tarantula.skeleton.xml", "cephalothorax", 4, 42, "metatarsus"},
    {"rigs/house_spider.skeleton.xml", "cephalothorax", 4, 42, "metatarsus"},
    {"rigs/cockroach.skeleton.xml", "thorax", 3, 33, "tarsus"},
};

/* length of one leg: the sum of the child offsets from coxa to foot */
static double leg_length(const sc_skeleton *s, char side, int pair, const char *last)
{
    const char *segments[] = {"femur", "tibia", last, "foot"};
    double total = 0;
    for (int k = 0; k < 4; k++) {
        char name[64];
        snprintf(name, sizeof name, "%c%d_%s", side, pair, segments[k]);
        int i = sc_skeleton_find(s, name);
        if (i < 0)
            return NAN;
        sc_vec3 p = s->bones[i].position;
        total += sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
    }
    return total;
}

static void check_rig(const rig *r)
{
    char err[512] = "";
    sc_skeleton *s = NULL;
    sc_status st = sc_skeleton_load_xml(sc_test_path(r->file), NULL, &s, err, sizeof err);
    CHECKF(st == SC_OK, "%s: %s", r->file, err);
    if (st != SC_OK)
        return;
    CHECKF(s->bone_count == r->bones, "%s: %d bones", r->file, s->bone_count);
    CHECK(s->animation_count == 0);

    /* body bones by name */
    int roots = 0;
    for (int i = 0; i < s->bone_count; i++)
        roots += s->bones[i].parent < 0;
    CHECK(roots == 1);
    check_parent(s, r->root, NULL);
    check_parent(s, "abdomen", r->root);
    sc_vec3 root = world_pos(s, r->root);
    sc_vec3 abdomen = world_pos(s, "abdomen");
    CHECKF(abdomen.y < root.y - 1e-3, "%s: abdomen should be behind the root", r->file);
    if (r->pairs == 3) {
        check_parent(s, "head", r->root);
        /* the head bone points forwards: its core bone axis (local +Z) goes to +Y */
        sc_vec3 hp;
        sc_quat hq;
        world(s, sc_skeleton_find(s, "head"), &hp, &hq);
        sc_vec3 axis = qrot(hq, (sc_vec3){0, 0, 1});
        CHECKF(axis.y > 0.99, "%s: head axis %g %g %g", r->file, axis.x, axis.y, axis.z);
    }
    CHECKF(root.z > 1e-3 && root.z < 0.05, "%s: root height %g m", r->file, root.z);

    /* legs: hierarchy, feet on the ground plane z = 0, sides and front/back order */
    double front_y = 0, back_y = 0;
    for (int pair = 1; pair <= r->pairs; pair++) {
        sc_vec3 feet[2];
        for (int side = 0; side < 2; side++) {
            char c = side ? 'R' : 'L';
            char names[5][64];
            const char *seg[5] = {"coxa", "femur", "tibia", r->last, "foot"};
            for (int k = 0; k < 5; k++)
                snprintf(names[k], sizeof names[k], "%c%d_%s", c, pair, seg[k]);
            check_parent(s, names[0], r->root);
            for (int k = 1; k < 5; k++)
                check_parent(s, names[k], names[k - 1]);
            /* the foot is a leaf */
            int foot = sc_skeleton_find(s, names[4]);
            for (int i = 0; i < s->bone_count; i++)
                CHECK(s->bones[i].parent != foot || foot < 0);
            /* bones lie along their local +Z in the core frame (file +Y conjugated) */
            for (int k = 1; k < 5; k++) {
                int i = sc_skeleton_find(s, names[k]);
                if (i < 0)
                    continue;
                sc_vec3 p = s->bones[i].position;
                CHECKF(fabs(p.x) < 1e-9 && fabs(p.y) < 1e-9 && p.z > 1e-4, "%s: %s offset %g %g %g",
                       r->file, names[k], p.x, p.y, p.z);
            }
            feet[side] = world_pos(s, names[4]);
            CHECKF(fabs(feet[side].z) < 1e-9, "%s: %s at height %g", r->file, names[4],
                   feet[side].z);
            CHECKF(feet[side].z < root.z - 1e-3, "%s: %s should be below the root", r->file,
                   names[4]);
            /* the femur-tibia joint (knee) is above the body's attachment */
            sc_vec3 knee = world_pos(s, names[2]);
            sc_vec3 coxa = world_pos(s, names[0]);
            CHECKF(knee.z > coxa.z, "%s: %s knee should rise", r->file, names[0]);
        }
        CHECKF(feet[0].x < -1e-3 && feet[1].x > 1e-3, "%s: pair %d sides", r->file, pair);
        CHECKF(fabs(feet[0].x + feet[1].x) < 1e-9 && fabs(feet[0].y - feet[1].y) < 1e-9,
               "%s: pair %d not mirror symmetric", r->file, pair);
        if (pair == 1)
            front_y = feet[1].y;
        back_y = feet[1].y;
    }
    CHECKF(front_y > back_y + 0.01, "%s: front feet should be ahead of back feet", r->file);

    /* every rotation is unit length */
    for (int i = 0; i < s->bone_count; i++)
        CHECK(fabs(qnorm(s->bones[i].rotation) - 1.0) < 1e-12);
    sc_skeleton_free(s);
}

/* leg lengths per pair: the species' longest pairs */
static void check_leg_formulas(void)
{
    char err[512];
    sc_skeleton *s = NULL;
    double len[5];

    CHECK(sc_skeleton_load_xml(sc_test_path("rigs/huntsman.skeleton.xml"), NULL, &s, err,
                               sizeof err) == SC_OK);
    for (int p = 1; p <= 4 && s; p++)
        len[p] = leg_length(s, 'L', p, "metatarsus");
    /* Heteropoda: II > I > IV > III, leg II a few centimetres */
    CHECK(s && len[2] > len[1] && len[1] > len[4] && len[4] > len[3]);
    CHECK(s && len[2] > 0.04 && len[2] < 0.06);
    sc_skeleton_free(s);

    CHECK(sc_skeleton_load_xml(sc_test_path("rigs/tarantula.skeleton.xml"), NULL, &s, err,
                               sizeof err) == SC_OK);
    for (int p = 1; p <= 4 && s; p++)
        len[p] = leg_length(s, 'R', p, "metatarsus");
    CHECK(s && len[4] > len[1] && len[1] > len[2] && len[2] > len[3]);
    sc_skeleton_free(s);

    CHECK(sc_skeleton_load_xml(sc_test_path("rigs/house_spider.skeleton.xml"), NULL, &s, err,
                               sizeof err) == SC_OK);
    for (int p = 1; p <= 4 && s; p++)
        len[p] = leg_length(s, 'R', p, "metatarsus");
    CHECK(s && len[4] > 0.01 && len[4] < 0.03);
    sc_skeleton_free(s);

    CHECK(sc_skeleton_load_xml(sc_test_path("rigs/cockroach.skeleton.xml"), NULL, &s, err,
                               sizeof err) == SC_OK);
    for (int p = 1; p <= 3 && s; p++)
        len[p] = leg_length(s, 'L', p, "tarsus");
    CHECK(s && len[3] > len[2] && len[2] > len[1]);
    sc_skeleton_free(s);
}

/* ---- axis conventions ---- */

static void check_axes(void)
{
    sc_axis a = SC_AXIS_POS_X;
    CHECK(sc_axis_parse("+X", &a) == SC_OK && a == SC_AXIS_POS_X);
    CHECK(sc_axis_parse("-y", &a) == SC_OK && a == SC_AXIS_NEG_Y);
    CHECK(sc_axis_parse("Z", &a) == SC_OK && a == SC_AXIS_POS_Z);
    CHECK(sc_axis_parse("z", &a) == SC_OK && a == SC_AXIS_POS_Z);
    CHECK(sc_axis_parse("-X", &a) == SC_OK && a == SC_AXIS_NEG_X);
    CHECK(sc_axis_parse("-Z", &a) == SC_OK && a == SC_AXIS_NEG_Z);
    CHECK(sc_axis_parse("+y", &a) == SC_OK && a == SC_AXIS_POS_Y);
    const char *bad[] = {"", "+", "-", "W", "+XY", " X", "X ", "++X", "x1", "1"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        CHECKF(sc_axis_parse(bad[i], &a) == SC_ERR_INVALID, "\"%s\" accepted", bad[i]);
    CHECK(sc_axis_parse(NULL, &a) == SC_ERR_INVALID);
    CHECK(sc_axis_parse("X", NULL) == SC_ERR_INVALID);

    sc_axis_def def = sc_default_axis_def();
    CHECK(def.file_up == SC_AXIS_POS_Y && def.file_forward == SC_AXIS_NEG_Z);

    /* the default maps (x, y, z) to (x, -z, y); an identity convention keeps the file's numbers */
    const char *xml = "<skeleton><bones>"
                      "<bone id='0' name='a'><position x='1' y='2' z='3'/>"
                      "<rotation angle='0.5'><axis x='0' y='1' z='0'/></rotation></bone>"
                      "</bones></skeleton>";
    char err[512] = "";
    sc_skeleton *s = NULL;
    CHECK(sc_skeleton_parse_xml(xml, strlen(xml), "a.xml", NULL, &s, err, sizeof err) == SC_OK);
    if (s) {
        sc_vec3 p = s->bones[0].position;
        CHECK(p.x == 1 && p.y == -3 && p.z == 2);
        /* a turn about file +Y (up) is a turn about core +Z (up) */
        sc_quat q = s->bones[0].rotation;
        CHECK(fabs(q.w - cos(0.25)) < 1e-12 && fabs(q.z - sin(0.25)) < 1e-12 && fabs(q.x) < 1e-15 &&
              fabs(q.y) < 1e-15);
    }
    sc_skeleton_free(s);
    sc_axis_def same = {SC_AXIS_POS_Z, SC_AXIS_POS_Y};
    CHECK(sc_skeleton_parse_xml(xml, strlen(xml), "a.xml", &same, &s, err, sizeof err) == SC_OK);
    if (s) {
        sc_vec3 p = s->bones[0].position;
        CHECK(p.x == 1 && p.y == 2 && p.z == 3);
        CHECK(fabs(s->bones[0].rotation.y - sin(0.25)) < 1e-12);
    }
    sc_skeleton_free(s);
    /* Z up, +X forward: right = forward x up = -Y, so (x, y, z) -> (-y, x, z) */
    sc_axis_def xfwd = {SC_AXIS_POS_Z, SC_AXIS_POS_X};
    CHECK(sc_skeleton_parse_xml(xml, strlen(xml), "a.xml", &xfwd, &s, err, sizeof err) == SC_OK);
    if (s) {
        sc_vec3 p = s->bones[0].position;
        CHECK(p.x == -2 && p.y == 1 && p.z == 3);
    }
    sc_skeleton_free(s);

    /* an invalid convention is refused with a message */
    sc_axis_def parallel = {SC_AXIS_POS_Y, SC_AXIS_NEG_Y};
    err[0] = '\0';
    CHECK(sc_skeleton_parse_xml(xml, strlen(xml), "a.xml", &parallel, &s, err, sizeof err) ==
          SC_ERR_INVALID);
    CHECK(s == NULL && strstr(err, "parallel") != NULL);
    sc_axis_def same_axis = {SC_AXIS_POS_X, SC_AXIS_POS_X};
    CHECK(sc_skeleton_load_xml(sc_test_path("rigs/huntsman.skeleton.xml"), &same_axis, &s, err,
                               sizeof err) == SC_ERR_INVALID);
    sc_axis_def junk = {(sc_axis)9, SC_AXIS_POS_X};
    CHECK(sc_skeleton_parse_xml(xml, strlen(xml), "a.xml", &junk, &s, err, sizeof err) ==
          SC_ERR_INVALID);

    /* with the identity convention the file frame shows: rig bones lie along file +Y */
    CHECK(sc_skeleton_load_xml(sc_test_path("rigs/huntsman.skeleton.xml"), &same, &s, err,
                               sizeof err) == SC_OK);
    if (s) {
        int i = sc_skeleton_find(s, "R2_tibia");
        CHECK(i >= 0 && fabs(s->bones[i].position.x) < 1e-12 &&
              fabs(s->bones[i].position.z) < 1e-12 && s->bones[i].position.y > 0.01);
    }
    sc_skeleton_free(s);
}

/* ---- animations, OGRE's own output, scale and normalisation ---- */

static void check_animations_and_extras(void)
{
    const char *xml =
        "<?xml version=\"1.0\"?>\n"
        "<!-- a comment -->\n"
        "<skeleton blendmode=\"cumulative\">\n"
        "\t<bones>\n"
        "\t\t<bone id=\"1\" name=\"b\">\n"
        "\t\t\t<position x=\"0\" y=\"1\" z=\"0\" />\n"
        "\t\t\t<rotation angle=\"0.5\">\n"
        "\t\t\t\t<axis x=\"0\" y=\"0\" z=\"2\" />\n"
        "\t\t\t</rotation>\n"
        "\t\t\t<scale x=\"1\" y=\"2\" z=\"3\" />\n"
        "\t\t</bone>\n"
        "\t\t<bone id=\"0\" name=\"a\">\n"
        "\t\t\t<position x=\"0.1\" y=\" 0.2 \" z=\"-3e-1\" />\n"
        "\t\t\t<rotation angle=\"0\"><axis x=\"0\" y=\"0\" z=\"0\" /></rotation>\n"
        "\t\t\t<scale factor=\"2.5\" />\n"
        "\t\t</bone>\n"
        "\t</bones>\n"
        "\t<bonehierarchy>\n"
        "\t\t<boneparent bone=\"b\" parent=\"a\" />\n"
        "\t</bonehierarchy>\n"
        "\t<animations>\n"
        "\t\t<animation name=\"idle\" length=\"2\"><tracks /></animation>\n"
        "\t\t<animation name=\"walk\" length=\"1\">\n"
        "\t\t\t<tracks><track bone=\"b\"><keyframes>\n"
        "\t\t\t\t<keyframe time=\"0\"><translate x=\"0\" y=\"0\" z=\"0\" />\n"
        "\t\t\t\t<rotate angle=\"0\"><axis x=\"1\" y=\"0\" z=\"0\" /></rotate></keyframe>\n"
        "\t\t\t\t<keyframe time=\"1\"><translate x=\"0\" y=\"1\" z=\"0\" />\n"
        "\t\t\t\t<rotate angle=\"1\"><axis x=\"1\" y=\"0\" z=\"0\" /></rotate>\n"
        "\t\t\t\t<scale x=\"1\" y=\"1\" z=\"2\" /></keyframe>\n"
        "\t\t\t</keyframes></track></tracks>\n"
        "\t\t</animation>\n"
        "\t</animations>\n"
        "\t<animationlinks><animationlink skeletonName=\"other.skeleton\" scale=\"1\" />"
        "</animationlinks>\n"
        "</skeleton>\n";
    char err[512] = "";
    sc_skeleton *s = NULL;
    sc_status st = sc_skeleton_parse_xml(xml, strlen(xml), "anim.xml", NULL, &s, err, sizeof err);
    CHECKF(st == SC_OK, "%s", err);
    if (!s)
        return;
    CHECK(s->bone_count == 2 && s->animation_count == 2);
    /* file order and ids are kept */
    CHECK(strcmp(s->bones[0].name, "b") == 0 && s->bones[0].id == 1);
    CHECK(strcmp(s->bones[1].name, "a") == 0 && s->bones[1].id == 0);
    CHECK(s->bones[0].parent == 1 && s->bones[1].parent == -1);
    CHECK(sc_skeleton_find(s, "a") == 1 && sc_skeleton_find(s, "b") == 0);
    CHECK(sc_skeleton_find(s, "c") == -1 && sc_skeleton_find(s, NULL) == -1);
    CHECK(sc_skeleton_find(NULL, "a") == -1);
    /* OGRE builds (cos a/2, sin a/2 * axis) from the raw axis and then normalises it */
    double w = cos(0.25), z = 2 * sin(0.25), l = sqrt(w * w + z * z);
    sc_quat q = s->bones[0].rotation;
    CHECK(fabs(qnorm(q) - 1) < 1e-15);
    /* file +Z is core -Y */
    CHECK(fabs(q.w - w / l) < 1e-12 && fabs(q.y + z / l) < 1e-12 && q.x == 0 && q.z == 0);
    /* scale factors permute (file y, z -> core z, y) */
    CHECK(s->bones[0].scale.x == 1 && s->bones[0].scale.y == 3 && s->bones[0].scale.z == 2);
    CHECK(s->bones[1].scale.x == 2.5 && s->bones[1].scale.y == 2.5 && s->bones[1].scale.z == 2.5);
    /* zero axis with zero angle is the identity; whitespace and exponents are fine */
    CHECK(s->bones[1].rotation.w == 1 && s->bones[1].rotation.x == 0);
    CHECK(fabs(s->bones[1].position.x - 0.1) < 1e-15 &&
          fabs(s->bones[1].position.y - 0.3) < 1e-15 && fabs(s->bones[1].position.z - 0.2) < 1e-15);
    sc_skeleton_free(s);

    /* no bonehierarchy and an empty animations element (as OgreXMLConverter writes it) */
    const char *flat = "<skeleton><bones>"
                       "<bone id='0' name='a'><position x='0' y='0' z='0'/>"
                       "<rotation angle='0'><axis x='1' y='0' z='0'/></rotation></bone>"
                       "<bone id='1' name='b'><position x='0' y='0' z='0'/>"
                       "<rotation angle='0'><axis x='1' y='0' z='0'/></rotation></bone>"
                       "</bones><animations /></skeleton>";
    st = sc_skeleton_parse_xml(flat, strlen(flat), "flat.xml", NULL, &s, err, sizeof err);
    CHECKF(st == SC_OK, "%s", err);
    /* several roots are allowed at this layer */
    CHECK(s && s->bone_count == 2 && s->bones[0].parent == -1 && s->bones[1].parent == -1 &&
          s->animation_count == 0);
    sc_skeleton_free(s);
    sc_skeleton_free(NULL);
}

/* ---- errors ---- */

/* parses xml and checks the status and that the message contains both fragments */
static void expect_error(const char *xml, sc_status expected, const char *where, const char *what)
{
    char err[512] = "";
    sc_skeleton *s = (sc_skeleton *)&err; /* must be reset to NULL */
    sc_status st = sc_skeleton_parse_xml(xml, strlen(xml), "bad.xml", NULL, &s, err, sizeof err);
    CHECKF(st == expected, "status %d (%s), want %d, for: %s", st, err, expected, what);
    CHECK(s == NULL);
    CHECKF(strstr(err, where) == err, "message \"%s\" should start with \"%s\"", err, where);
    CHECKF(strstr(err, what) != NULL, "message \"%s\" should mention \"%s\"", err, what);
    CHECKF(strchr(err, '\n') == NULL, "message \"%s\" is not one line", err);
}

/* 1 when s is valid UTF-8 */
static int utf8_ok(const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    while (*p) {
        int extra = *p < 0x80             ? 0
                    : (*p & 0xe0) == 0xc0 ? 1
                    : (*p & 0xf0) == 0xe0 ? 2
                    : (*p & 0xf8) == 0xf0 ? 3
                                          : -1;
        if (extra < 0)
            return 0;
        for (int i = 1; i <= extra; i++)
            if ((p[i] & 0xc0) != 0x80)
                return 0;
        p += extra + 1;
    }
    return 1;
}

/* a long non-ASCII name cut short in a message still leaves valid UTF-8 */
static void check_utf8_truncation(void)
{
    char xml[2048];
    char name[512] = "x";
    for (int i = 0; i < 150; i++)
        strcat(name, "\xc3\xa9"); /* e acute */
    snprintf(xml, sizeof xml,
             "<skeleton><bones><bone id='0' name='%s'><position x='0' y='0' z='0'/>"
             "<rotation angle='0'><axis x='1' y='0' z='0'/></rotation></bone></bones>"
             "<bonehierarchy><boneparent bone='%s' parent='nobody'/></bonehierarchy></skeleton>",
             name, name);
    char err[512] = "";
    sc_skeleton *s = NULL;
    CHECK(sc_skeleton_parse_xml(xml, strlen(xml), "u.xml", NULL, &s, err, sizeof err) ==
          SC_ERR_INVALID);
    CHECK(strstr(err, "unknown parent") != NULL);
    CHECKF(utf8_ok(err), "message is not UTF-8: %s", err);
    /* and a buffer that cuts inside a character */
    char small[48];
    CHECK(sc_skeleton_parse_xml(xml, strlen(xml), "u.xml", NULL, &s, small, sizeof small) ==
          SC_ERR_INVALID);
    CHECK(utf8_ok(small));
    CHECK(s == NULL);
}

#define BONE(id, name, x)                                                                          \
    "<bone id=\"" id "\" name=\"" name "\">\n<position x=\"" x "\" y=\"0\" z=\"0\"/>\n"            \
    "<rotation angle=\"0\"><axis x=\"1\" y=\"0\" z=\"0\"/></rotation>\n</bone>\n"

static void check_errors(void)
{
    expect_error("<skeleton>\n<bones>\n<bone name=\"L1_femur\">\n</bone></bones></skeleton>",
                 SC_ERR_PARSE, "bad.xml:3: ", "bone \"L1_femur\": missing attribute \"id\"");
    expect_error("<skeleton>\n<bones>\n<bone id=\"0\">\n</bone></bones></skeleton>", SC_ERR_PARSE,
                 "bad.xml:3: ", "missing attribute \"name\"");
    expect_error("<skeleton>\n<bones>\n<bone id=\"0\" name=\"a\">\n<position x=\"0\" y=\"0\"/>\n"
                 "<rotation angle=\"0\"><axis x=\"1\" y=\"0\" z=\"0\"/></rotation>\n</bone>"
                 "</bones></skeleton>",
                 SC_ERR_PARSE, "bad.xml:4: ", "missing attribute \"z\" in <position>");
    expect_error(
        "<skeleton>\n<bones>\n" BONE(
            "0", "a", "0") "</bones>\n<bonehierarchy>\n"
                           "<boneparent bone=\"a\" parent=\"ghost\"/>\n</bonehierarchy></skeleton>",
        SC_ERR_INVALID, "bad.xml:9: ", "unknown parent \"ghost\"");
    expect_error("<skeleton>\n<bones>\n" BONE(
                     "0", "a",
                     "0") "</bones>\n<bonehierarchy>\n"
                          "<boneparent bone=\"nobody\" parent=\"a\"/>\n</bonehierarchy></skeleton>",
                 SC_ERR_INVALID, "bad.xml:9: ", "unknown bone \"nobody\"");
    expect_error(
        "<skeleton>\n<bones>\n" BONE("0", "a", "0") BONE("1", "a", "0") "</bones></skeleton>",
        SC_ERR_INVALID, "bad.xml:7: ", "bone \"a\": duplicate name (first defined at line 3)");
    expect_error("<skeleton>\n<bones>\n" BONE("0", "a", "0")
                     BONE("0", "b", "0") "</bones></skeleton>",
                 SC_ERR_INVALID, "bad.xml:7: ", "duplicate id 0");
    expect_error("<skeleton>\n<bones>\n<bone id=\"0\" name=\"a\">\n</bones></skeleton>",
                 SC_ERR_PARSE, "bad.xml:4: ", "malformed XML");
    expect_error("<skeleton>\n<bones>\n" BONE("0", "a", "abc") "</bones></skeleton>", SC_ERR_PARSE,
                 "bad.xml:4: ", "attribute \"x\" of <position> is not a number: \"abc\"");
    expect_error("<skeleton>\n<bones>\n" BONE("0", "a", "1.5x") "</bones></skeleton>", SC_ERR_PARSE,
                 "bad.xml:4: ", "not a number");
    expect_error("<skeleton>\n<bones>\n" BONE("0", "a", "0x10") "</bones></skeleton>", SC_ERR_PARSE,
                 "bad.xml:4: ", "not a number");
    expect_error("<skeleton>\n<bones>\n" BONE("0", "a", "") "</bones></skeleton>", SC_ERR_PARSE,
                 "bad.xml:4: ", "not a number");
    expect_error("<skeleton>\n<bones>\n" BONE("0", "a", "nan") "</bones></skeleton>",
                 SC_ERR_INVALID, "bad.xml:4: ", "not finite");
    expect_error("<skeleton>\n<bones>\n" BONE("0", "a", "-Infinity") "</bones></skeleton>",
                 SC_ERR_INVALID, "bad.xml:4: ", "not finite");
    expect_error("<skeleton>\n<bones>\n" BONE("0", "a", "1e999") "</bones></skeleton>",
                 SC_ERR_INVALID, "bad.xml:4: ", "not finite");
    expect_error("<skeleton>\n<bones>\n<bone id=\"0\" name=\"a\">\n"
                 "<position x=\"0\" y=\"0\" z=\"0\"/>\n<rotation angle=\"0.3\">\n"
                 "<axis x=\"0\" y=\"0\" z=\"0\"/></rotation>\n</bone></bones></skeleton>",
                 SC_ERR_INVALID, "bad.xml:6: ", "zero length");
    expect_error("<skeleton>\n<bones>\n" BONE("0", "a", "0")
                     BONE("1", "b",
                          "0") "</bones>\n<bonehierarchy>\n<boneparent bone=\"a\" parent=\"b\"/>\n"
                               "<boneparent bone=\"b\" parent=\"a\"/>\n</bonehierarchy></skeleton>",
                 SC_ERR_INVALID, "bad.xml:", "cycle");
    expect_error(
        "<skeleton>\n<bones>\n" BONE(
            "0", "a", "0") "</bones>\n<bonehierarchy>\n"
                           "<boneparent bone=\"a\" parent=\"a\"/>\n</bonehierarchy></skeleton>",
        SC_ERR_INVALID, "bad.xml:9: ", "own parent");
    expect_error("<skeleton>\n<bones>\n" BONE("0", "a", "0") BONE("1", "b", "0")
                     BONE("2", "c",
                          "0") "</bones>\n<bonehierarchy>\n<boneparent bone=\"c\" parent=\"a\"/>\n"
                               "<boneparent bone=\"c\" parent=\"b\"/>\n</bonehierarchy></skeleton>",
                 SC_ERR_INVALID, "bad.xml:18: ", "parent given twice (first at line 17)");
    expect_error("<skeleton>\n<bones>\n" BONE("-1", "a", "0") "</bones></skeleton>", SC_ERR_PARSE,
                 "bad.xml:3: ", "attribute \"id\" must be an integer");
    expect_error("<skeleton>\n<bones>\n" BONE("1.5", "a", "0") "</bones></skeleton>", SC_ERR_PARSE,
                 "bad.xml:3: ", "attribute \"id\" must be an integer");
    expect_error("<skeleton>\n<bones>\n" BONE("70000", "a", "0") "</bones></skeleton>",
                 SC_ERR_PARSE, "bad.xml:3: ", "attribute \"id\" must be an integer");
    expect_error("<skeleton>\n<bones>\n<bone id=\"0\" name=\"a\">\n"
                 "<position x=\"0\" y=\"0\" z=\"0\"/>\n</bone></bones></skeleton>",
                 SC_ERR_PARSE, "bad.xml:3: ", "<bone> has no <rotation>");
    expect_error("<skeleton>\n<bones>\n<bone id=\"0\" name=\"a\">\n"
                 "<position x=\"0\" y=\"0\" z=\"0\"/>\n<position x=\"0\" y=\"0\" z=\"0\"/>\n"
                 "</bone></bones></skeleton>",
                 SC_ERR_PARSE, "bad.xml:5: ", "more than one <position>");
    expect_error("<skeleton>\n<bones>\n<bone id=\"0\" name=\"a\">\n<wing/>\n</bone></bones>"
                 "</skeleton>",
                 SC_ERR_PARSE, "bad.xml:4: ", "unexpected element <wing>");
    expect_error("<skeleton>\n<bones>\n<bone id=\"0\" name=\"\">\n</bone></bones></skeleton>",
                 SC_ERR_INVALID, "bad.xml:3: ", "bone name is empty");
    expect_error("<mesh>\n</mesh>", SC_ERR_PARSE, "bad.xml:1: ", "root element is <mesh>");
    expect_error("<skeleton>\n<bonehierarchy/>\n</skeleton>", SC_ERR_PARSE,
                 "bad.xml:1: ", "<skeleton> has no <bones>");
    expect_error("<skeleton>\n<bones/>\n<bones/>\n</skeleton>", SC_ERR_PARSE,
                 "bad.xml:3: ", "more than one <bones>");
    expect_error("", SC_ERR_PARSE, "bad.xml: ", "malformed XML");
    expect_error("not xml at all", SC_ERR_PARSE, "bad.xml:1: ", "malformed XML");
    expect_error("<skeleton>\n<bones>\n</bones>\n</skeleton>\n<extra/>", SC_ERR_PARSE,
                 "bad.xml:5: ", "malformed XML");
    /* entities are neither expanded nor accepted */
    expect_error("<!DOCTYPE skeleton [<!ENTITY v \"1\">]>\n<skeleton>\n<bones>\n" BONE(
                     "0", "a", "&v;") "</bones></skeleton>",
                 SC_ERR_PARSE, "bad.xml:5: ", "entity");
    expect_error("<!DOCTYPE skeleton [<!ENTITY e SYSTEM \"/etc/passwd\">]>\n<skeleton>\n<bones>\n"
                 "&e;</bones></skeleton>",
                 SC_ERR_PARSE, "bad.xml:", "entity");
    expect_error(
        "<!DOCTYPE s [\n<!ENTITY a \"aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\">\n"
        "<!ENTITY b \"&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;\">\n"
        "<!ENTITY c \"&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;\">\n"
        "<!ENTITY d \"&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;\">\n"
        "<!ENTITY e \"&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;\">\n"
        "<!ENTITY f \"&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;\">\n"
        "]>\n<skeleton>\n<bones>\n<bone id=\"0\" name=\"&f;\">\n</bone></bones></skeleton>",
        SC_ERR_PARSE, "bad.xml:", "");

    /* names from the file cannot break the one-line message */
    expect_error(
        "<skeleton>\n<bones>\n" BONE(
            "0", "a",
            "0") "</bones>\n<bonehierarchy>\n"
                 "<boneparent bone=\"x&#10;y\" parent=\"a\"/>\n</bonehierarchy></skeleton>",
        SC_ERR_INVALID, "bad.xml:9: ", "unknown bone \"x y\"");
    check_utf8_truncation();

    /* the default source name, a NULL error buffer and a tiny one */
    sc_skeleton *s = NULL;
    char tiny[8];
    const char *bad = "<skeleton>";
    CHECK(sc_skeleton_parse_xml(bad, strlen(bad), NULL, NULL, &s, NULL, 0) == SC_ERR_PARSE);
    CHECK(sc_skeleton_parse_xml(bad, strlen(bad), "t.xml", NULL, &s, tiny, sizeof tiny) ==
          SC_ERR_PARSE);
    CHECK(strlen(tiny) == sizeof tiny - 1 && strncmp(tiny, "t.xml:1", 7) == 0);
    char err[256];
    CHECK(sc_skeleton_parse_xml(bad, strlen(bad), NULL, NULL, &s, err, sizeof err) == SC_ERR_PARSE);
    CHECK(strncmp(err, "<memory>", 8) == 0);
    CHECK(sc_skeleton_parse_xml(bad, strlen(bad), "t.xml", NULL, NULL, err, sizeof err) ==
          SC_ERR_INVALID);
    CHECK(sc_skeleton_parse_xml(NULL, 5, "t.xml", NULL, &s, err, sizeof err) == SC_ERR_INVALID);
    /* bytes past size are not read: the document is cut before its end */
    const char *whole = "<skeleton><bones/></skeleton>";
    CHECK(sc_skeleton_parse_xml(whole, strlen(whole), "t.xml", NULL, &s, err, sizeof err) == SC_OK);
    sc_skeleton_free(s);
    CHECK(sc_skeleton_parse_xml(whole, 12, "t.xml", NULL, &s, err, sizeof err) == SC_ERR_PARSE);
}

/* errors from files name the path and the line; libxml2 prints nothing to stderr */
static void check_file_errors(void)
{
    char dir[] = "/tmp/scuttle_skel_read_XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    char path[512];
    snprintf(path, sizeof path, "%s/broken.skeleton.xml", dir);
    FILE *f = fopen(path, "w");
    CHECK(f != NULL);
    if (!f)
        return;
    fputs("<skeleton>\n  <bones>\n    <bone id=\"0\" name=\"a\">\n  </bones>\n</skeleton>\n", f);
    fclose(f);

    /* capture file descriptor 2 while parsing */
    char log[512];
    snprintf(log, sizeof log, "%s/stderr.txt", dir);
    fflush(stderr);
    int saved = dup(2);
    FILE *capture = fopen(log, "w");
    CHECK(capture != NULL && saved >= 0);
    if (capture)
        dup2(fileno(capture), 2);
    char err[512] = "";
    sc_skeleton *s = NULL;
    sc_status st = sc_skeleton_load_xml(path, NULL, &s, err, sizeof err);
    fflush(stderr);
    if (saved >= 0) {
        dup2(saved, 2);
        close(saved);
    }
    if (capture)
        fclose(capture);
    CHECK(st == SC_ERR_PARSE && s == NULL);
    char want[600];
    snprintf(want, sizeof want, "%s:4: malformed XML", path);
    CHECKF(strncmp(err, want, strlen(want)) == 0, "got \"%s\"", err);
    FILE *printed = fopen(log, "r");
    CHECK(printed != NULL);
    if (printed) {
        CHECKF(fgetc(printed) == EOF, "libxml2 printed to stderr");
        fclose(printed);
    }
    remove(log);
    remove(path);

    /* a file that does not exist */
    st = sc_skeleton_load_xml(path, NULL, &s, err, sizeof err);
    CHECK(st == SC_ERR_IO && s == NULL);
    CHECKF(strncmp(err, path, strlen(path)) == 0 && strstr(err, "cannot open"), "got \"%s\"", err);
    CHECK(sc_skeleton_load_xml(NULL, NULL, &s, err, sizeof err) == SC_ERR_INVALID);
    /* a directory is not a skeleton */
    CHECK(sc_skeleton_load_xml(dir, NULL, &s, err, sizeof err) != SC_OK && s == NULL);
    rmdir(dir);
}

int main(void)
{
    for (size_t i = 0; i < sizeof rigs / sizeof rigs[0]; i++)
        check_rig(&rigs[i]);
    check_leg_formulas();
    check_axes();
    check_animations_and_extras();
    check_errors();
    check_file_errors();
    return sc_test_finish("test_skeleton_read");
}
