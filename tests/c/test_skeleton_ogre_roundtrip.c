/* Our writer's files survive OGRE's own tools: XML -> OgreXMLConverter binary -> XML -> our reader.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "scenes.h"
#include "scuttle/skeleton.h"
#include "testing.h"

#define CONVERTER "/usr/bin/OgreXMLConverter"

/* OgreXMLConverter stores floats and prints 6 significant digits */
#define TOLERANCE 1e-5

static char dir[] = "/tmp/scuttle_ogre_XXXXXX";

static int convert(const char *from, const char *to)
{
    char command[1024];
    snprintf(command, sizeof command,
             "cd '%s' && " CONVERTER " -q -log '%s/converter.log' '%s' '%s' >/dev/null 2>&1", dir,
             dir, from, to);
    int rc = system(command);
    struct stat st;
    char out[600];
    snprintf(out, sizeof out, "%s/%s", dir, to);
    return rc == 0 && stat(out, &st) == 0 && st.st_size > 0;
}

static void remove_in_dir(const char *name)
{
    char path[600];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    remove(path);
}

/* writes s, converts it to binary and back with OGRE, reads it and compares bone by bone */
static void round_trip(const sc_skeleton *s, const char *label)
{
    char err[512] = "";
    char path[600], back_path[600];
    snprintf(path, sizeof path, "%s/x.skeleton.xml", dir);
    snprintf(back_path, sizeof back_path, "%s/x2.skeleton.xml", dir);
    sc_status st = sc_skeleton_save_xml(s, path, NULL, err, sizeof err);
    CHECKF(st == SC_OK, "%s: %s", label, err);
    if (st != SC_OK)
        return;
    int ok = convert("x.skeleton.xml", "x.skeleton");
    CHECKF(ok, "%s: OgreXMLConverter rejected our XML (see %s/converter.log)", label, dir);
    if (ok) {
        ok = convert("x.skeleton", "x2.skeleton.xml");
        CHECKF(ok, "%s: OgreXMLConverter could not convert its binary back", label);
    }
    sc_skeleton *b = NULL;
    if (ok) {
        st = sc_skeleton_load_xml(back_path, NULL, &b, err, sizeof err);
        CHECKF(st == SC_OK, "%s: reading OGRE's XML: %s", label, err);
    }
    if (b)
        test_check_same_skeleton(s, b, TOLERANCE, label);
    sc_skeleton_free(b);
    remove_in_dir("x.skeleton.xml");
    remove_in_dir("x.skeleton");
    remove_in_dir("x2.skeleton.xml");
}

int main(void)
{
    CHECKF(access(CONVERTER, X_OK) == 0,
           CONVERTER " is missing (setup_build.sh installs ogre-1.12-tools)");
    if (access(CONVERTER, X_OK) != 0)
        return sc_test_finish("test_skeleton_ogre_roundtrip");
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }

    const char *rigs[] = {"huntsman", "tarantula", "house_spider", "cockroach"};
    for (size_t r = 0; r < sizeof rigs / sizeof rigs[0]; r++) {
        char rig[256], err[512] = "";
        snprintf(rig, sizeof rig, "rigs/%s.skeleton.xml", rigs[r]);
        sc_skeleton *s = NULL;
        sc_status st = sc_skeleton_load_xml(sc_test_path(rig), NULL, &s, err, sizeof err);
        CHECKF(st == SC_OK, "%s", err);
        if (s)
            round_trip(s, rig);
        sc_skeleton_free(s);
    }

    /* ids with gaps (renumbered by the writer), awkward names, a scale and a second root */
    const char *xml = "<skeleton><bones>"
                      "<bone id='9' name='a&amp;b'><position x='0.5' y='-0.25' z='1'/>"
                      "<rotation angle='2'><axis x='1' y='2' z='3'/></rotation></bone>"
                      "<bone id='4' name='&lt;c&gt; &quot;d&quot;'>"
                      "<position x='0' y='0.125' z='0'/>"
                      "<rotation angle='3.1'><axis x='0' y='0' z='-1'/></rotation>"
                      "<scale x='1' y='2' z='0.5'/></bone>"
                      "<bone id='30' name='free'><position x='1' y='2' z='3'/>"
                      "<rotation angle='0'><axis x='1' y='0' z='0'/></rotation></bone>"
                      "</bones><bonehierarchy>"
                      "<boneparent bone='&lt;c&gt; &quot;d&quot;' parent='a&amp;b'/>"
                      "</bonehierarchy></skeleton>";
    char err[512] = "";
    sc_skeleton *s = NULL;
    CHECKF(sc_skeleton_parse_xml(xml, strlen(xml), "odd.xml", NULL, &s, err, sizeof err) == SC_OK,
           "%s", err);
    if (s)
        round_trip(s, "odd ids and names");
    sc_skeleton_free(s);

    /* keep the converter's log when something failed */
    if (sc_test_failed == 0) {
        remove_in_dir("converter.log");
        rmdir(dir);
    }
    return sc_test_finish("test_skeleton_ogre_roundtrip");
}
