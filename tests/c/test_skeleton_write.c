/* Writing OGRE XML skeletons: save then load gives the same bones; from_arrays; writer errors. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "scenes.h"
#include "scuttle/skeleton.h"
#include "testing.h"

static char dir[] = "/tmp/scuttle_skel_write_XXXXXX";

static const char *temp_path(const char *name)
{
    static char buffer[512];
    snprintf(buffer, sizeof buffer, "%s/%s", dir, name);
    return buffer;
}

/* q and -q are the same rotation */
static char *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 1 << 20;
    char *data = malloc(cap);
    *len = data ? fread(data, 1, cap, f) : 0;
    fclose(f);
    return data;
}

static void check_rigs(void)
{
    const char *names[] = {"huntsman", "tarantula", "house_spider", "cockroach"};
    for (size_t r = 0; r < sizeof names / sizeof names[0]; r++) {
        char rig[256], out[600], out2[600], err[512] = "";
        snprintf(rig, sizeof rig, "rigs/%s.skeleton.xml", names[r]);
        snprintf(out, sizeof out, "%s", temp_path("a.skeleton.xml"));
        snprintf(out2, sizeof out2, "%s", temp_path("b.skeleton.xml"));
        sc_skeleton *a = NULL, *b = NULL, *c = NULL;
        CHECKF(sc_skeleton_load_xml(sc_test_path(rig), NULL, &a, err, sizeof err) == SC_OK, "%s",
               err);
        if (!a)
            continue;
        sc_status st = sc_skeleton_save_xml(a, out, NULL, err, sizeof err);
        CHECKF(st == SC_OK, "%s", err);
        st = sc_skeleton_load_xml(out, NULL, &b, err, sizeof err);
        CHECKF(st == SC_OK, "%s", err);
        if (b) {
            test_check_same_skeleton(a, b, 1e-9, rig);
            /* the rigs' ids are 0..n-1 in file order, so ids and order survive */
            for (int i = 0; i < a->bone_count && i < b->bone_count; i++)
                CHECK(a->bones[i].id == b->bones[i].id &&
                      strcmp(a->bones[i].name, b->bones[i].name) == 0);
            /* saving is deterministic (angle-axis round trips drift in the last digit, so the
               comparison is between two saves of the same skeleton) */
            CHECK(sc_skeleton_save_xml(a, out2, NULL, err, sizeof err) == SC_OK);
            size_t n1 = 0, n2 = 0;
            char *d1 = read_all(out, &n1), *d2 = read_all(out2, &n2);
            CHECK(d1 && d2 && n1 == n2 && n1 > 0 && memcmp(d1, d2, n1) == 0);
            free(d1);
            free(d2);
        }
        /* another axis convention written and read with the same convention is lossless too */
        sc_axis_def zup = {SC_AXIS_POS_Z, SC_AXIS_POS_X};
        CHECK(sc_skeleton_save_xml(a, out, &zup, err, sizeof err) == SC_OK);
        CHECK(sc_skeleton_load_xml(out, &zup, &c, err, sizeof err) == SC_OK);
        if (c)
            test_check_same_skeleton(a, c, 1e-9, "Z up, X forward");
        sc_skeleton_free(c);
        c = NULL;
        /* ...and differs when read with the default convention */
        CHECK(sc_skeleton_load_xml(out, NULL, &c, err, sizeof err) == SC_OK);
        if (c) {
            int moved = 0;
            for (int i = 0; i < a->bone_count; i++)
                moved += test_vec_distance(a->bones[i].position, c->bones[i].position) > 1e-6;
            CHECK(moved > 0);
        }
        sc_skeleton_free(a);
        sc_skeleton_free(b);
        sc_skeleton_free(c);
        remove(out);
        remove(out2);
    }
}

static void check_from_arrays(void)
{
    const char *names[] = {"body", "leg", "foot", "tail", "a&b<\"c'>"};
    const int parents[] = {-1, 0, 1, 0, 3};
    const double positions[] = {0, 0, 0.01, 0.002, 0.001, 0, 0, 0, 0.02, 0, -0.005, 0, 1e-7, 2, -3};
    /* the second rotation is not unit length and is normalised */
    const double rotations[] = {1,   0,   0, 0, 2, 0, 0,    2,   0.5, 0.5,
                                0.5, 0.5, 0, 0, 1, 0, -0.1, 0.7, 0.2, 0.3};
    char err[512] = "";
    sc_skeleton *s = NULL, *back = NULL;
    sc_status st =
        sc_skeleton_from_arrays(5, names, parents, positions, rotations, &s, err, sizeof err);
    CHECKF(st == SC_OK, "%s", err);
    if (!s)
        return;
    CHECK(s->bone_count == 5 && s->animation_count == 0);
    for (int i = 0; i < 5; i++) {
        CHECK(strcmp(s->bones[i].name, names[i]) == 0 && s->bones[i].parent == parents[i]);
        CHECK(s->bones[i].id == i);
        CHECK(s->bones[i].scale.x == 1 && s->bones[i].scale.y == 1 && s->bones[i].scale.z == 1);
        sc_quat q = s->bones[i].rotation;
        CHECK(fabs(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z - 1) < 1e-14);
        CHECK(s->bones[i].position.x == positions[3 * i] &&
              s->bones[i].position.z == positions[3 * i + 2]);
    }
    /* the names are copies */
    CHECK(s->bones[0].name != names[0]);
    CHECK(fabs(s->bones[1].rotation.w - sqrt(0.5)) < 1e-15 &&
          fabs(s->bones[1].rotation.z - sqrt(0.5)) < 1e-15);

    /* a scaled bone; written, read back equal */
    s->bones[2].scale.x = 1;
    s->bones[2].scale.y = 2;
    s->bones[2].scale.z = 3;
    const char *path = temp_path("arrays.skeleton.xml");
    st = sc_skeleton_save_xml(s, path, NULL, err, sizeof err);
    CHECKF(st == SC_OK, "%s", err);
    st = sc_skeleton_load_xml(path, NULL, &back, err, sizeof err);
    CHECKF(st == SC_OK, "%s", err);
    if (back) {
        test_check_same_skeleton(s, back, 1e-9, "from_arrays");
        /* special characters in names are escaped and come back */
        CHECK(sc_skeleton_find(back, "a&b<\"c'>") == 4);
        CHECK(back->bones[2].scale.y == 2 && back->bones[2].scale.z == 3);
    }
    sc_skeleton_free(back);
    back = NULL;
    /* the written file uses OGRE's Y-up frame: core z (up) is file y */
    size_t len = 0;
    char *text = read_all(path, &len);
    CHECK(text != NULL);
    if (text) {
        text[len < (1 << 20) ? len : len - 1] = '\0';
        CHECK(strstr(text, "<bone id=\"0\" name=\"body\">") != NULL);
        CHECK(strstr(text, "<position x=\"0\" y=\"0.01\" z=\"0\" />") != NULL);
        CHECK(strstr(text, "name=\"a&amp;b&lt;&quot;c&apos;&gt;\"") != NULL);
        CHECK(strstr(text, "<boneparent bone=\"foot\" parent=\"leg\" />") != NULL);
        /* core scale (1, 2, 3) is file scale (1, 3, 2) */
        CHECK(strstr(text, "<scale x=\"1\" y=\"3\" z=\"2\" />") != NULL);
        free(text);
    }
    remove(path);
    sc_skeleton_free(s);

    /* positions and rotations may be omitted */
    CHECK(sc_skeleton_from_arrays(2, names, parents, NULL, NULL, &s, err, sizeof err) == SC_OK);
    CHECK(s && s->bones[1].rotation.w == 1 && s->bones[1].position.y == 0);
    sc_skeleton_free(s);
    /* an empty skeleton is valid and survives a round trip */
    CHECK(sc_skeleton_from_arrays(0, NULL, NULL, NULL, NULL, &s, err, sizeof err) == SC_OK);
    CHECK(s && s->bone_count == 0);
    if (s) {
        CHECK(sc_skeleton_save_xml(s, temp_path("empty.skeleton.xml"), NULL, err, sizeof err) ==
              SC_OK);
        CHECK(sc_skeleton_load_xml(temp_path("empty.skeleton.xml"), NULL, &back, err, sizeof err) ==
              SC_OK);
        CHECK(back && back->bone_count == 0);
        sc_skeleton_free(back);
        remove(temp_path("empty.skeleton.xml"));
    }
    sc_skeleton_free(s);
}

/* from_arrays refuses inconsistent input and leaves *out NULL */
static void expect_array_error(int n, const char *const *names, const int *parents,
                               const double *pos, const double *rot, const char *what)
{
    char err[512] = "";
    sc_skeleton *s = (sc_skeleton *)&err;
    sc_status st = sc_skeleton_from_arrays(n, names, parents, pos, rot, &s, err, sizeof err);
    CHECKF(st == SC_ERR_INVALID, "status %d for %s", st, what);
    CHECK(s == NULL);
    CHECKF(strstr(err, what) != NULL, "message \"%s\" should mention \"%s\"", err, what);
}

static void check_array_errors(void)
{
    const char *names[] = {"a", "b", "c"};
    const char *dup[] = {"a", "b", "a"};
    const char *with_null[] = {"a", NULL, "c"};
    const char *empty[] = {"a", "", "c"};
    const char *control[] = {"a", "b\tc", "c"};
    const char *bad_utf8[] = {"a", "\xc3\x28", "c"};
    const int chain[] = {-1, 0, 1};
    const int out_of_range[] = {-1, 0, 3};
    const int cycle[] = {-1, 2, 1};
    const int self[] = {-1, 1, 1};
    const double ok_pos[9] = {0};
    const double nan_pos[9] = {0, 0, 0, 0, NAN, 0, 0, 0, 0};
    const double zero_rot[12] = {1, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0};
    const double inf_rot[12] = {1, 0, 0, 0, INFINITY, 0, 0, 0, 1, 0, 0, 0};
    expect_array_error(3, dup, chain, NULL, NULL, "duplicate name \"a\"");
    expect_array_error(3, with_null, chain, NULL, NULL, "bone 1: name is NULL");
    expect_array_error(3, empty, chain, NULL, NULL, "bone 1: name");
    expect_array_error(3, control, chain, NULL, NULL, "bone 1: name");
    expect_array_error(3, bad_utf8, chain, NULL, NULL, "bone 1: name");
    expect_array_error(3, names, out_of_range, NULL, NULL, "parent index 3 out of range");
    expect_array_error(3, names, cycle, NULL, NULL, "own ancestor");
    expect_array_error(3, names, self, NULL, NULL, "own parent");
    expect_array_error(3, names, chain, nan_pos, NULL, "non-finite");
    expect_array_error(3, names, chain, ok_pos, inf_rot, "non-finite");
    expect_array_error(3, names, chain, ok_pos, zero_rot, "zero rotation");
    expect_array_error(-1, names, chain, NULL, NULL, "bone count");
    expect_array_error(3, NULL, chain, NULL, NULL, "required");
    CHECK(sc_skeleton_from_arrays(3, names, chain, NULL, NULL, NULL, NULL, 0) == SC_ERR_INVALID);
}

/* bone ids that OgreXMLConverter could not use are renumbered; valid ones give the write order */
static void check_ids(void)
{
    const char *gaps = "<skeleton><bones>"
                       "<bone id='7' name='a'><position x='1' y='0' z='0'/>"
                       "<rotation angle='0'><axis x='1' y='0' z='0'/></rotation></bone>"
                       "<bone id='3' name='b'><position x='2' y='0' z='0'/>"
                       "<rotation angle='1'><axis x='0' y='1' z='0'/></rotation></bone>"
                       "<bone id='12' name='c'><position x='3' y='0' z='0'/>"
                       "<rotation angle='2'><axis x='0' y='0' z='1'/></rotation></bone>"
                       "</bones><bonehierarchy><boneparent bone='c' parent='a'/>"
                       "<boneparent bone='a' parent='b'/></bonehierarchy></skeleton>";
    char err[512] = "";
    sc_skeleton *s = NULL, *back = NULL;
    CHECK(sc_skeleton_parse_xml(gaps, strlen(gaps), "gaps.xml", NULL, &s, err, sizeof err) ==
          SC_OK);
    if (!s)
        return;
    CHECK(s->bones[0].id == 7 && s->bones[1].id == 3 && s->bones[2].id == 12);
    const char *path = temp_path("ids.skeleton.xml");
    CHECK(sc_skeleton_save_xml(s, path, NULL, err, sizeof err) == SC_OK);
    CHECK(sc_skeleton_load_xml(path, NULL, &back, err, sizeof err) == SC_OK);
    if (back) {
        test_check_same_skeleton(s, back, 1e-9, "renumbered");
        /* file order kept, ids now 0..n-1 */
        for (int i = 0; i < 3; i++)
            CHECK(back->bones[i].id == i && strcmp(back->bones[i].name, s->bones[i].name) == 0);
    }
    sc_skeleton_free(back);
    back = NULL;

    /* ids that are a permutation of 0..n-1 are kept, and bones are written in id order */
    s->bones[0].id = 2;
    s->bones[1].id = 0;
    s->bones[2].id = 1;
    CHECK(sc_skeleton_save_xml(s, path, NULL, err, sizeof err) == SC_OK);
    CHECK(sc_skeleton_load_xml(path, NULL, &back, err, sizeof err) == SC_OK);
    if (back) {
        test_check_same_skeleton(s, back, 1e-9, "permuted");
        CHECK(strcmp(back->bones[0].name, "b") == 0 && back->bones[0].id == 0);
        CHECK(strcmp(back->bones[1].name, "c") == 0 && back->bones[1].id == 1);
        CHECK(strcmp(back->bones[2].name, "a") == 0 && back->bones[2].id == 2);
    }
    sc_skeleton_free(back);
    remove(path);
    sc_skeleton_free(s);
}

static void check_save_errors(void)
{
    const char *names[] = {"a", "b"};
    const int parents[] = {-1, 0};
    char err[512] = "";
    sc_skeleton *s = NULL;
    CHECK(sc_skeleton_from_arrays(2, names, parents, NULL, NULL, &s, err, sizeof err) == SC_OK);
    if (!s)
        return;
    /* a directory that does not exist */
    char path[600];
    snprintf(path, sizeof path, "%s/no/such/dir/x.skeleton.xml", dir);
    CHECK(sc_skeleton_save_xml(s, path, NULL, err, sizeof err) == SC_ERR_IO);
    CHECKF(strncmp(err, path, strlen(path)) == 0, "got \"%s\"", err);
    CHECK(access(path, F_OK) != 0);
    /* bad arguments and conventions */
    CHECK(sc_skeleton_save_xml(NULL, temp_path("x.xml"), NULL, err, sizeof err) == SC_ERR_INVALID);
    CHECK(sc_skeleton_save_xml(s, NULL, NULL, err, sizeof err) == SC_ERR_INVALID);
    sc_axis_def parallel = {SC_AXIS_NEG_Z, SC_AXIS_POS_Z};
    CHECK(sc_skeleton_save_xml(s, temp_path("x.xml"), &parallel, err, sizeof err) ==
          SC_ERR_INVALID);
    CHECK(strstr(err, "parallel") != NULL);
    /* a skeleton damaged after it was built is refused, nothing is written */
    s->bones[1].parent = 5;
    CHECK(sc_skeleton_save_xml(s, temp_path("x.xml"), NULL, err, sizeof err) == SC_ERR_INVALID);
    s->bones[1].parent = 0;
    s->bones[1].position.y = NAN;
    CHECK(sc_skeleton_save_xml(s, temp_path("x.xml"), NULL, err, sizeof err) == SC_ERR_INVALID);
    s->bones[1].position.y = 0;
    char *name = s->bones[1].name;
    s->bones[1].name = s->bones[0].name;
    CHECK(sc_skeleton_save_xml(s, temp_path("x.xml"), NULL, err, sizeof err) == SC_ERR_INVALID);
    CHECK(strstr(err, "duplicate") != NULL);
    s->bones[1].name = name;
    CHECK(access(temp_path("x.xml"), F_OK) != 0);
    sc_skeleton_free(s);

    /* OgreXMLConverter takes at most 256 bones */
    enum { N = 257 };
    static char storage[N][16];
    const char *many[N];
    int chain[N];
    for (int i = 0; i < N; i++) {
        snprintf(storage[i], sizeof storage[i], "b%d", i);
        many[i] = storage[i];
        chain[i] = i - 1;
    }
    CHECK(sc_skeleton_from_arrays(N, many, chain, NULL, NULL, &s, err, sizeof err) == SC_OK);
    CHECK(s &&
          sc_skeleton_save_xml(s, temp_path("x.xml"), NULL, err, sizeof err) == SC_ERR_INVALID);
    CHECK(strstr(err, "256") != NULL);
    sc_skeleton_free(s);
    CHECK(sc_skeleton_from_arrays(N - 1, many, chain, NULL, NULL, &s, err, sizeof err) == SC_OK);
    CHECK(s && sc_skeleton_save_xml(s, temp_path("x.xml"), NULL, err, sizeof err) == SC_OK);
    sc_skeleton_free(s);
    remove(temp_path("x.xml"));
}

int main(void)
{
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    check_rigs();
    check_from_arrays();
    check_array_errors();
    check_ids();
    check_save_errors();
    rmdir(dir);
    return sc_test_finish("test_skeleton_write");
}
