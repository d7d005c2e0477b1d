/* Default attributes: valid for 6 and 8 legs, legs and segments named and ordered as documented,
   and a preset that only names the species and leg count gives exactly the defaults. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scuttle/attributes.h"
#include "testing.h"

/* compares every field of two attribute sets except the species name; reports the first mismatch */
static int same_attributes(const sc_attributes *a, const sc_attributes *b, const char *what)
{
#define SAME(field)                                                                                \
    do {                                                                                           \
        if (!(a->field == b->field)) {                                                             \
            fprintf(stderr, "%s: %s differs\n", what, #field);                                     \
            return 0;                                                                              \
        }                                                                                          \
    } while (0)
    SAME(leg_count);
    SAME(max_speed);
    SAME(init_elev);
    SAME(init_duration);
    SAME(init_orient_sens);
    SAME(init_orient_bias);
    SAME(orient_damping);
    SAME(body_mass);
    SAME(gait);
    for (int l = 0; l < SC_MAX_LEGS; l++) {
        SAME(legs[l].max_stride);
        SAME(legs[l].max_height);
        SAME(legs[l].joint_count);
        if (strcmp(a->legs[l].name, b->legs[l].name) != 0) {
            fprintf(stderr, "%s: legs[%d].name differs\n", what, l);
            return 0;
        }
        for (int j = 0; j < SC_MAX_LEG_JOINTS; j++) {
            SAME(legs[l].joints[j].axis.x);
            SAME(legs[l].joints[j].axis.y);
            SAME(legs[l].joints[j].axis.z);
            SAME(legs[l].joints[j].limit_min);
            SAME(legs[l].joints[j].limit_max);
            SAME(legs[l].joints[j].stiffness);
            if (strcmp(a->legs[l].joints[j].segment, b->legs[l].joints[j].segment) != 0) {
                fprintf(stderr, "%s: legs[%d].joints[%d].segment differs\n", what, l, j);
                return 0;
            }
        }
    }
#undef SAME
    return 1;
}

/* writes attributes as a fully expanded preset (every key, every leg) with round-trip precision */
static size_t write_full_preset(const sc_attributes *a, char *out, size_t cap)
{
    size_t n = 0;
#define PUT(...) n += (size_t)snprintf(out + n, n < cap ? cap - n : 0, __VA_ARGS__)
    PUT("{\"species\": \"%s\", \"legs\": %d, \"gait\": \"%s\",\n", a->species, a->leg_count,
        sc_gait_name(a->gait));
    PUT(" \"MaxSpeed\": %.17g, \"initElev\": %.17g, \"initDuration\": %.17g,\n", a->max_speed,
        a->init_elev, a->init_duration);
    PUT(" \"initOrientSens\": %.17g, \"initOrientBias\": %.17g, \"orientDamping\": %.17g,\n",
        a->init_orient_sens, a->init_orient_bias, a->orient_damping);
    PUT(" \"mass\": %.17g,\n \"per_leg\": {", a->body_mass);
    for (int l = 0; l < a->leg_count; l++) {
        const sc_leg_attr *leg = &a->legs[l];
        PUT("%s\n  \"%s\": {\"MaxStride\": %.17g, \"MaxHeight\": %.17g, \"joints\": {",
            l ? "," : "", leg->name, leg->max_stride, leg->max_height);
        for (int j = 0; j < leg->joint_count; j++) {
            const sc_joint_attr *jt = &leg->joints[j];
            PUT("%s\"%s\": {\"axis\": [%.17g, %.17g, %.17g], \"limits\": [%.17g, %.17g], "
                "\"stiffness\": %.17g}",
                j ? ", " : "", jt->segment, jt->axis.x, jt->axis.y, jt->axis.z, jt->limit_min,
                jt->limit_max, jt->stiffness);
        }
        PUT("}}");
    }
    PUT("}}\n");
#undef PUT
    return n;
}

static void check_defaults(int legs)
{
    static const char *const spider[4] = {"coxa", "femur", "tibia", "metatarsus"};
    static const char *const insect[4] = {"coxa", "femur", "tibia", "tarsus"};
    const char *const *segments = legs == 8 ? spider : insect;
    sc_attributes a;
    char err[256] = "";
    CHECKF(sc_attributes_default(legs, &a, err, sizeof err) == SC_OK, "%s", err);
    CHECKF(sc_attributes_validate(&a, err, sizeof err) == SC_OK, "%d legs: %s", legs, err);
    CHECK(a.leg_count == legs);
    CHECK(a.gait == (legs == 8 ? SC_GAIT_TETRAPOD : SC_GAIT_TRIPOD));
    CHECK(a.species[0] != '\0');

    /* legs[i] is L(i+1) for the first half, then R(i-n/2+1) */
    for (int i = 0; i < legs; i++) {
        char want[8];
        snprintf(want, sizeof want, "%c%d", i < legs / 2 ? 'L' : 'R', i % (legs / 2) + 1);
        CHECKF(strcmp(a.legs[i].name, want) == 0, "legs[%d] is %s, want %s", i, a.legs[i].name,
               want);
        CHECK(a.legs[i].joint_count == 4);
        CHECK(a.legs[i].max_stride > 0 && a.legs[i].max_height > 0);
        for (int j = 0; j < 4; j++) {
            const sc_joint_attr *jt = &a.legs[i].joints[j];
            CHECKF(strcmp(jt->segment, segments[j]) == 0, "%d legs: joint %d is %s", legs, j,
                   jt->segment);
            /* coxa yaws about up (z); the others pitch about the leg frame's y */
            double want_z = j == 0 ? 1 : 0, want_y = j == 0 ? 0 : 1;
            CHECK(jt->axis.x == 0 && jt->axis.y == want_y && jt->axis.z == want_z);
            CHECK(jt->limit_min <= 0 && jt->limit_max >= 0 && jt->limit_min < jt->limit_max);
            CHECK(jt->stiffness > 0);
            CHECK(sc_attributes_joint(&a, i, segments[j]) == jt);
        }
    }
    /* legs past leg_count are unused and zero */
    for (int i = legs; i < SC_MAX_LEGS; i++)
        CHECK(a.legs[i].joint_count == 0 && a.legs[i].name[0] == '\0');

    /* a swing lifts the foot less high than the body stands */
    CHECK(a.legs[0].max_height < a.init_elev);

    /* the minimal preset: only species and legs; everything else is the default */
    char text[128];
    snprintf(text, sizeof text, "{\"species\": \"x\", \"legs\": %d}", legs);
    sc_attributes parsed;
    CHECKF(sc_attributes_parse_json(text, strlen(text), "min.json", &parsed, err, sizeof err) ==
               SC_OK,
           "%s", err);
    CHECK(strcmp(parsed.species, "x") == 0);
    CHECK(same_attributes(&parsed, &a, "minimal preset"));

    /* empty leg_defaults and per_leg objects change nothing either */
    snprintf(text, sizeof text,
             "{\"species\":\"x\",\"legs\":%d,\"leg_defaults\":{},\"per_leg\":{}}", legs);
    CHECK(sc_attributes_parse_json(text, strlen(text), "min.json", &parsed, err, sizeof err) ==
          SC_OK);
    CHECK(same_attributes(&parsed, &a, "empty objects"));

    /* the fully expanded form of the defaults reads back to the same values */
    char *full = malloc(16384);
    size_t n = write_full_preset(&a, full, 16384);
    CHECK(n < 16384);
    CHECKF(sc_attributes_parse_json(full, n, "full.json", &parsed, err, sizeof err) == SC_OK, "%s",
           err);
    CHECK(strcmp(parsed.species, a.species) == 0);
    CHECK(same_attributes(&parsed, &a, "expanded defaults"));
    free(full);
}

static void check_bad_leg_counts(void)
{
    const int bad[] = {-1, 0, 4, 5, 7, 9, 10, 16};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        sc_attributes a, before;
        memset(&a, 0x77, sizeof a);
        before = a;
        char err[128] = "";
        CHECK(sc_attributes_default(bad[k], &a, err, sizeof err) == SC_ERR_INVALID);
        CHECKF(strstr(err, "6 or 8") != NULL, "%s", err);
        CHECK(memcmp(&a, &before, sizeof a) == 0);
    }
    char err[128];
    CHECK(sc_attributes_default(8, NULL, err, sizeof err) == SC_ERR_INVALID);
    CHECK(sc_attributes_default(6, NULL, NULL, 0) == SC_ERR_INVALID);
}

static void check_gait_names(void)
{
    static const char *const names[SC_GAIT_COUNT] = {"tripod", "ripple", "tetrapod", "wave"};
    for (int g = 0; g < SC_GAIT_COUNT; g++) {
        CHECK(strcmp(sc_gait_name((sc_gait)g), names[g]) == 0);
        sc_gait parsed = SC_GAIT_COUNT;
        CHECK(sc_gait_parse(names[g], &parsed) == SC_OK && parsed == (sc_gait)g);
    }
    CHECK(strcmp(sc_gait_name(SC_GAIT_COUNT), "unknown") == 0);
    CHECK(strcmp(sc_gait_name((sc_gait)-1), "unknown") == 0);
    const char *bad[] = {"", "Tripod", "tripod ", "gallop", "wav"};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        sc_gait g = SC_GAIT_RIPPLE;
        CHECK(sc_gait_parse(bad[k], &g) == SC_ERR_INVALID);
        CHECK(g == SC_GAIT_RIPPLE);
    }
    sc_gait g;
    CHECK(sc_gait_parse(NULL, &g) == SC_ERR_INVALID);
    CHECK(sc_gait_parse("wave", NULL) == SC_ERR_INVALID);
}

static void check_joint_lookup(void)
{
    sc_attributes spider, insect;
    char err[128];
    CHECK(sc_attributes_default(8, &spider, err, sizeof err) == SC_OK);
    CHECK(sc_attributes_default(6, &insect, err, sizeof err) == SC_OK);
    CHECK(sc_attributes_joint(&spider, 7, "metatarsus") == &spider.legs[7].joints[3]);
    CHECK(sc_attributes_joint(&spider, 0, "tarsus") == NULL);
    CHECK(sc_attributes_joint(&insect, 5, "tarsus") == &insect.legs[5].joints[3]);
    CHECK(sc_attributes_joint(&insect, 0, "metatarsus") == NULL);
    CHECK(sc_attributes_joint(&insect, 6, "coxa") == NULL); /* past the 6 legs */
    CHECK(sc_attributes_joint(&spider, -1, "coxa") == NULL);
    CHECK(sc_attributes_joint(&spider, 8, "coxa") == NULL);
    CHECK(sc_attributes_joint(&spider, 0, "Femur") == NULL);
    CHECK(sc_attributes_joint(&spider, 0, "") == NULL);
    CHECK(sc_attributes_joint(&spider, 0, NULL) == NULL);
    CHECK(sc_attributes_joint(NULL, 0, "coxa") == NULL);
    /* a per_leg change shows up on that leg only */
    const char *text = "{\"species\": \"x\", \"legs\": 8, \"per_leg\": {\"R3\": {\"joints\": "
                       "{\"tibia\": {\"stiffness\": 7}}}}}";
    sc_attributes a;
    CHECK(sc_attributes_parse_json(text, strlen(text), "t.json", &a, err, sizeof err) == SC_OK);
    CHECK(sc_attributes_joint(&a, 6, "tibia")->stiffness == 7);
    CHECK(sc_attributes_joint(&a, 2, "tibia")->stiffness == spider.legs[2].joints[2].stiffness);
}

int main(void)
{
    check_defaults(6);
    check_defaults(8);
    check_bad_leg_counts();
    check_gait_names();
    check_joint_lookup();
    return sc_test_finish("test_attribute_defaults");
}
