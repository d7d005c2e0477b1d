/* The shipped presets: every presets/ JSON file loads and validates with plausible SI values, and
   per_leg overrides reach their own leg only, whatever the order of the keys. */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scuttle/attributes.h"
#include "testing.h"

static int near(double a, double b)
{
    return fabs(a - b) <= 1e-12 * fmax(1.0, fabs(b));
}

/* every value of two attribute sets is the same (species included) */
static int same_values(const sc_attributes *a, const sc_attributes *b)
{
    if (strcmp(a->species, b->species) != 0 || a->leg_count != b->leg_count || a->gait != b->gait ||
        a->max_speed != b->max_speed || a->init_elev != b->init_elev ||
        a->init_duration != b->init_duration || a->init_orient_sens != b->init_orient_sens ||
        a->init_orient_bias != b->init_orient_bias || a->orient_damping != b->orient_damping ||
        a->body_mass != b->body_mass)
        return 0;
    for (int l = 0; l < a->leg_count; l++) {
        const sc_leg_attr *x = &a->legs[l], *y = &b->legs[l];
        if (strcmp(x->name, y->name) != 0 || x->max_stride != y->max_stride ||
            x->max_height != y->max_height || x->joint_count != y->joint_count)
            return 0;
        for (int j = 0; j < x->joint_count; j++) {
            const sc_joint_attr *p = &x->joints[j], *q = &y->joints[j];
            if (strcmp(p->segment, q->segment) != 0 || p->axis.x != q->axis.x ||
                p->axis.y != q->axis.y || p->axis.z != q->axis.z || p->limit_min != q->limit_min ||
                p->limit_max != q->limit_max || p->stiffness != q->stiffness)
                return 0;
        }
    }
    return 1;
}

static char *read_file(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    char *buf = malloc(1 << 20);
    *size = buf ? fread(buf, 1, 1 << 20, f) : 0;
    fclose(f);
    return buf;
}

/* sanity of one loaded preset: SI ranges wide enough for any arthropod, narrow enough to catch a
   millimetre or gram slipped in for metres or kilograms */
static void check_plausible(const sc_attributes *a, const char *stem)
{
    CHECKF(strcmp(a->species, stem) == 0, "%s: species is \"%s\"", stem, a->species);
    CHECK(a->leg_count == 6 || a->leg_count == 8);
    int hexapod_gait = a->gait == SC_GAIT_TRIPOD || a->gait == SC_GAIT_RIPPLE;
    CHECKF(hexapod_gait == (a->leg_count == 6), "%s: gait %s for %d legs", stem,
           sc_gait_name(a->gait), a->leg_count);
    CHECKF(a->max_speed > 0.01 && a->max_speed < 2.0, "%s: MaxSpeed %g", stem, a->max_speed);
    CHECKF(a->init_elev > 0.001 && a->init_elev < 0.05, "%s: initElev %g", stem, a->init_elev);
    CHECKF(a->init_duration > 0.01 && a->init_duration < 1.0, "%s: initDuration %g", stem,
           a->init_duration);
    CHECKF(a->body_mass > 1e-5 && a->body_mass < 0.1, "%s: mass %g", stem, a->body_mass);
    CHECK(a->init_orient_bias >= 1.0 && a->init_orient_sens > 0 && a->orient_damping > 0);
    const char *last = a->leg_count == 8 ? "metatarsus" : "tarsus";
    for (int l = 0; l < a->leg_count; l++) {
        const sc_leg_attr *leg = &a->legs[l];
        CHECKF(leg->max_stride > 0.002 && leg->max_stride < 0.05, "%s %s: MaxStride %g", stem,
               leg->name, leg->max_stride);
        CHECKF(leg->max_height > 0 && leg->max_height < a->init_elev, "%s %s: MaxHeight %g", stem,
               leg->name, leg->max_height);
        CHECK(leg->joint_count == 4 && sc_attributes_joint(a, l, last) != NULL);
        for (int j = 0; j < leg->joint_count; j++)
            CHECK(leg->joints[j].limit_max - leg->joints[j].limit_min >= 10);
    }
}

static void check_all_presets(void)
{
    const char *required[] = {"huntsman", "tarantula", "house_spider", "cockroach"};
    int found[4] = {0};
    char dirpath[4096];
    snprintf(dirpath, sizeof dirpath, "%s", sc_test_path("presets"));
    DIR *dir = opendir(dirpath);
    CHECKF(dir != NULL, "cannot open %s", dirpath);
    if (!dir)
        return;
    int count = 0;
    struct dirent *entry;
    while ((entry = readdir(dir)) != NULL) {
        size_t n = strlen(entry->d_name);
        if (n < 6 || strcmp(entry->d_name + n - 5, ".json") != 0)
            continue;
        char path[4400], stem[256], err[512] = "";
        snprintf(path, sizeof path, "%s/%s", dirpath, entry->d_name);
        snprintf(stem, sizeof stem, "%.*s", (int)(n - 5), entry->d_name);
        sc_attributes a, b;
        sc_status st = sc_attributes_load_json(path, &a, err, sizeof err);
        CHECKF(st == SC_OK, "%s", err);
        if (st != SC_OK)
            continue;
        count++;
        CHECKF(sc_attributes_validate(&a, err, sizeof err) == SC_OK, "%s: %s", stem, err);
        check_plausible(&a, stem);
        for (int k = 0; k < 4; k++)
            found[k] |= strcmp(stem, required[k]) == 0;
        /* the same text from memory gives the same values */
        size_t size = 0;
        char *text = read_file(path, &size);
        CHECK(text != NULL);
        CHECK(sc_attributes_parse_json(text, size, path, &b, err, sizeof err) == SC_OK);
        CHECK(same_values(&a, &b));
        free(text);
    }
    closedir(dir);
    CHECK(count >= 4);
    for (int k = 0; k < 4; k++)
        CHECKF(found[k], "presets/%s.json is missing", required[k]);
}

static int load_preset(const char *stem, sc_attributes *a)
{
    char rel[128], err[512] = "";
    snprintf(rel, sizeof rel, "presets/%s.json", stem);
    sc_status st = sc_attributes_load_json(sc_test_path(rel), a, err, sizeof err);
    CHECKF(st == SC_OK, "%s", err);
    return st == SC_OK;
}

/* the shipped presets' own overrides: named legs changed, the others keep leg_defaults */
static void check_preset_overrides(void)
{
    sc_attributes h, t, s, c;
    int loaded = 0;
    if (load_preset("huntsman", &h)) {
        loaded++;
        CHECK(h.leg_count == 8 && h.gait == SC_GAIT_TETRAPOD);
        const double stride[4] = {0.034, 0.036, 0.029, 0.031}; /* legs I..IV; IV = default */
        const double femur_min[4] = {-75, -65, -65, -65}, femur_max[4] = {45, 30, 45, 45};
        for (int l = 0; l < 8; l++) {
            CHECKF(near(h.legs[l].max_stride, stride[l % 4]), "huntsman %s: %g", h.legs[l].name,
                   h.legs[l].max_stride);
            const sc_joint_attr *femur = sc_attributes_joint(&h, l, "femur");
            CHECK(femur->limit_min == femur_min[l % 4]);
            CHECK(femur->limit_max == femur_max[l % 4]);
            CHECK(femur->stiffness == 1.0); /* an override of limits alone keeps the stiffness */
            CHECK(h.legs[l].max_height == 0.005);
        }
    }
    if (load_preset("tarantula", &t)) {
        loaded++;
        CHECK(t.leg_count == 8 && t.gait == SC_GAIT_WAVE);
        for (int l = 0; l < 8; l++) {
            CHECK(near(t.legs[l].max_height, l % 4 == 0 ? 0.006 : 0.005));
            CHECK(sc_attributes_joint(&t, l, "femur")->limit_min == (l % 4 == 0 ? -75 : -65));
            CHECK(sc_attributes_joint(&t, l, "coxa")->limit_min == -35);
        }
        CHECK(near(t.legs[1].max_stride, 0.02) && near(t.legs[5].max_stride, 0.02));
        CHECK(near(t.legs[3].max_stride, 0.023) && near(t.legs[7].max_stride, 0.023));
    }
    if (load_preset("house_spider", &s)) {
        loaded++;
        CHECK(s.leg_count == 8 && s.gait == SC_GAIT_TETRAPOD);
        const double stride[4] = {0.0101, 0.009, 0.0082, 0.0107}; /* II = default */
        for (int l = 0; l < 8; l++)
            CHECK(near(s.legs[l].max_stride, stride[l % 4]));
    }
    if (load_preset("cockroach", &c)) {
        CHECK(c.leg_count == 6 && c.gait == SC_GAIT_TRIPOD);
        for (int l = 0; l < 6; l++) {
            const sc_joint_attr *coxa = sc_attributes_joint(&c, l, "coxa");
            int front = l % 3 == 0;
            CHECK(coxa->limit_min == (front ? -50 : -40) && coxa->limit_max == (front ? 50 : 40));
            CHECK(coxa->stiffness == (front ? 1.0 : 1.2));
            CHECK(coxa->axis.x == 0 && coxa->axis.y == 0 && coxa->axis.z == 1);
            CHECK(near(c.legs[l].max_stride, front ? 0.01 : l % 3 == 1 ? 0.0128 : 0.0174));
        }
    }
    if (loaded == 3) {
        /* the paper's example: the jittery house spider reacts faster than the tarantula */
        CHECK(s.init_orient_sens > t.init_orient_sens);
        CHECK(t.body_mass > h.body_mass && h.body_mass > s.body_mass);
    }
}

/* per_leg for each leg in turn: only that leg changes, partial joints keep the other fields */
static void check_override_mechanism(int legs)
{
    sc_attributes base;
    char err[512] = "";
    CHECK(sc_attributes_default(legs, &base, err, sizeof err) == SC_OK);
    for (int target = 0; target < legs; target++) {
        const char *name = base.legs[target].name;
        char text[2][512];
        /* the same content with per_leg before and after leg_defaults */
        snprintf(text[0], sizeof text[0],
                 "{\"species\": \"t\", \"legs\": %d,\n"
                 " \"leg_defaults\": {\"MaxStride\": 0.03, \"joints\": {\"femur\": "
                 "{\"stiffness\": 3}}},\n"
                 " \"per_leg\": {\"%s\": {\"MaxHeight\": 0.007, \"joints\": {\"femur\": "
                 "{\"limits\": [-11, 22]}, \"coxa\": {\"axis\": [1, 1, 0]}}}}}",
                 legs, name);
        snprintf(text[1], sizeof text[1],
                 "{\"per_leg\": {\"%s\": {\"joints\": {\"coxa\": {\"axis\": [1, 1, 0]}, \"femur\": "
                 "{\"limits\": [-11, 22]}}, \"MaxHeight\": 0.007}},\n"
                 " \"leg_defaults\": {\"joints\": {\"femur\": {\"stiffness\": 3}}, \"MaxStride\": "
                 "0.03},\n \"legs\": %d, \"species\": \"t\"}",
                 name, legs);
        sc_attributes a[2];
        for (int v = 0; v < 2; v++)
            CHECKF(sc_attributes_parse_json(text[v], strlen(text[v]), "o.json", &a[v], err,
                                            sizeof err) == SC_OK,
                   "%s", err);
        CHECK(same_values(&a[0], &a[1]));
        for (int l = 0; l < legs; l++) {
            const sc_leg_attr *leg = &a[0].legs[l];
            const sc_leg_attr *def = &base.legs[l];
            int mine = l == target;
            CHECK(leg->max_stride == 0.03);
            CHECKF(leg->max_height == (mine ? 0.007 : def->max_height), "target %s, leg %s", name,
                   leg->name);
            const sc_joint_attr *femur = sc_attributes_joint(&a[0], l, "femur");
            const sc_joint_attr *coxa = sc_attributes_joint(&a[0], l, "coxa");
            CHECK(femur->stiffness == 3);
            CHECK(femur->limit_min == (mine ? -11 : def->joints[1].limit_min));
            CHECK(femur->limit_max == (mine ? 22 : def->joints[1].limit_max));
            CHECK(femur->axis.y == def->joints[1].axis.y);
            /* the axis is normalised */
            double r = sqrt(0.5);
            CHECK(mine ? near(coxa->axis.x, r) && near(coxa->axis.y, r) && coxa->axis.z == 0
                       : coxa->axis.z == 1 && coxa->axis.x == 0);
            CHECK(coxa->limit_min == def->joints[0].limit_min);
            /* the other joints keep their defaults */
            for (int j = 2; j < 4; j++)
                CHECK(leg->joints[j].limit_min == def->joints[j].limit_min &&
                      leg->joints[j].stiffness == def->joints[j].stiffness);
        }
    }
}

/* axes are normalised without overflow or underflow */
static void check_axis_normalisation(void)
{
    const char *axes[] = {"[0, 2, 0]", "[1e308, 1e308, 0]", "[5e-324, 0, 0]", "[0, 0, -3]"};
    const double want[][3] = {{0, 1, 0}, {sqrt(0.5), sqrt(0.5), 0}, {1, 0, 0}, {0, 0, -1}};
    for (int k = 0; k < 4; k++) {
        char text[256], err[256] = "";
        snprintf(text, sizeof text,
                 "{\"species\": \"t\", \"legs\": 6, \"leg_defaults\": {\"joints\": "
                 "{\"tibia\": {\"axis\": %s}}}}",
                 axes[k]);
        sc_attributes a;
        CHECKF(sc_attributes_parse_json(text, strlen(text), "a.json", &a, err, sizeof err) == SC_OK,
               "%s: %s", axes[k], err);
        sc_vec3 v = sc_attributes_joint(&a, 4, "tibia")->axis;
        CHECKF(near(v.x, want[k][0]) && near(v.y, want[k][1]) && near(v.z, want[k][2]),
               "%s -> (%g, %g, %g)", axes[k], v.x, v.y, v.z);
    }
}

int main(void)
{
    check_all_presets();
    check_preset_overrides();
    check_override_mechanism(6);
    check_override_mechanism(8);
    check_axis_normalisation();
    return sc_test_finish("test_attribute_presets");
}
