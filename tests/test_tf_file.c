/* tests/test_tf_file.c - transfer-function readers and presets, through
 * the public API. */
#define _POSIX_C_SOURCE 200809L
#include "check.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <string.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

static int near(double a, double b)
{
    return fabs(a - b) < 1e-5;
}

/* Entry i of a TF, straight RGBA. */
static const float *entry(const vrc_tf *tf, size_t i)
{
    return vrc_tf_table(tf) + 4 * i;
}

static int entry_is(const vrc_tf *tf, size_t i, double r, double g, double b, double a)
{
    const float *e = entry(tf, i);
    int ok = near(e[0], r) && near(e[1], g) && near(e[2], b) && near(e[3], a);
    if (!ok)
        fprintf(stderr, "  entry %zu = (%g %g %g %g), want (%g %g %g %g)\n", i, e[0], e[1], e[2], e[3], r,
                g, b, a);
    return ok;
}

static int message_has(const char *needle)
{
    int ok = strstr(vrc_error_message(), needle) != NULL;
    if (!ok) fprintf(stderr, "  message \"%s\" lacks \"%s\"\n", vrc_error_message(), needle);
    return ok;
}

static vrc_result parse(vrc_tf **tf, const char *text, uint32_t format, const vrc_tf_load_options *o)
{
    return vrc_tf_parse(tf, text, strlen(text), format, o);
}

/* text must fail with rc, and the message must name `needle`. */
static void expect(const char *text, uint32_t format, vrc_result rc, const char *needle)
{
    vrc_tf *tf = (vrc_tf *)&rc;
    CHECK_RC(parse(&tf, text, format, NULL), rc);
    CHECK(tf == NULL);
    if (needle) CHECK(message_has(needle));
}

/* Every prefix parses or fails cleanly. */
static void prefixes(const char *text, uint32_t format)
{
    size_t n, len = strlen(text), bad = 0;
    for (n = 0; n < len; n++) {
        vrc_tf *tf = NULL;
        vrc_result rc = vrc_tf_parse(&tf, text, n, format, NULL);
        if ((rc == VRC_OK) != (tf != NULL) || (rc != VRC_OK && rc != VRC_EFORMAT)) bad++;
        vrc_tf_free(tf);
    }
    CHECK(bad == 0);
}

static void test_options(void)
{
    vrc_tf_load_options a = VRC_TF_LOAD_OPTIONS_INIT, b;
    vrc_tf *tf = NULL;
    memset(&b, 0xff, sizeof b);
    CHECK_OK(vrc_tf_load_options_init(&b, VRC_TF_LOAD_OPTIONS_VERSION));
    CHECK(memcmp(&a, &b, sizeof a) == 0);
    CHECK_RC(vrc_tf_load_options_init(&b, 0), VRC_EINVAL);
    CHECK_RC(vrc_tf_load_options_init(&b, 2), VRC_EVERSION);
    b.version = 2;
    CHECK_RC(parse(&tf, "0:0,0,0,0", 0, &b), VRC_EVERSION);
    b = a;
    b.entries = 1;
    CHECK_RC(parse(&tf, "0:0,0,0,0", 0, &b), VRC_EINVAL);
    b = a;
    b.range[0] = b.range[1] = 2;
    CHECK_RC(parse(&tf, "0:0,0,0,0", 0, &b), VRC_EINVAL);
    CHECK_RC(parse(&tf, "0:0,0,0,0", 99, NULL), VRC_EINVAL);
    CHECK_RC(vrc_tf_parse(&tf, NULL, 4, 0, NULL), VRC_EINVAL);
    CHECK_RC(vrc_tf_parse(NULL, "x", 1, 0, NULL), VRC_EINVAL);
    CHECK_RC(vrc_tf_load(&tf, NULL, NULL), VRC_EINVAL);
    CHECK(tf == NULL);
}

static void test_text(void)
{
    vrc_tf *tf = NULL;
    vrc_tf_load_options o = VRC_TF_LOAD_OPTIONS_INIT;

    CHECK_OK(parse(&tf, "0:0,0,0,0; 1:1,1,1,1", VRC_TF_FORMAT_TEXT, NULL));
    if (tf) {
        CHECK(vrc_tf_entries(tf) == 256);
        CHECK(entry_is(tf, 0, 0, 0, 0, 0));
        CHECK(entry_is(tf, 255, 1, 1, 1, 1));
        CHECK(entry_is(tf, 51, 0.2, 0.2, 0.2, 0.2));
    }
    vrc_tf_free(tf);

    /* Detected; comments, newlines, blanks, a step at 0.5, end values hold. */
    CHECK_OK(parse(&tf, "# a step\n 0.25 : 1 , 0 , 0 , 0.5 ;\n0.5:1,0,0,0.5\n0.5:0,0,1,1;0.75:0,0,1,1;", 0, NULL));
    if (tf) {
        CHECK(entry_is(tf, 0, 1, 0, 0, 0.5));
        CHECK(entry_is(tf, 127, 1, 0, 0, 0.5));
        CHECK(entry_is(tf, 128, 0, 0, 1, 1));
        CHECK(entry_is(tf, 255, 0, 0, 1, 1));
    }
    vrc_tf_free(tf);

    /* entries and range options: x in 0..255 units. */
    o.entries = 16;
    o.range[0] = 0;
    o.range[1] = 255;
    CHECK_OK(parse(&tf, "0:0,0,0,0; 255:1,0.5,0,1", 0, &o));
    if (tf) {
        CHECK(vrc_tf_entries(tf) == 16);
        CHECK(entry_is(tf, 15, 1, 0.5, 0, 1));
        CHECK(entry_is(tf, 5, 1.0 / 3, 1.0 / 6, 0, 1.0 / 3));
    }
    vrc_tf_free(tf);
    /* A flipped range. */
    o.range[0] = 1;
    o.range[1] = 0;
    CHECK_OK(parse(&tf, "0:0,0,0,0; 1:1,1,1,1", 0, &o));
    if (tf) {
        CHECK(entry_is(tf, 0, 1, 1, 1, 1));
        CHECK(entry_is(tf, 15, 0, 0, 0, 0));
    }
    vrc_tf_free(tf);

    expect("0:0,0,0,0; 0.5:1,1,1", VRC_TF_FORMAT_TEXT, VRC_EFORMAT, "point 2");
    expect("0:0,0,0,0; 0.5;1,1,1,1", VRC_TF_FORMAT_TEXT, VRC_EFORMAT, "point 2");
    expect("0:0,0,0,0; 0.5:1,x,1,1", VRC_TF_FORMAT_TEXT, VRC_EFORMAT, "green");
    expect("0:0,0,0,0;\n 0.5:1,1,2,1", VRC_TF_FORMAT_TEXT, VRC_EFORMAT, "line 2, column 2");
    expect("0.5:0,0,0,0; 0.2:1,1,1,1", VRC_TF_FORMAT_TEXT, VRC_EFORMAT, "before");
    expect("0:0,0,0,0 1:1,1,1,1", VRC_TF_FORMAT_TEXT, VRC_EFORMAT, "';'");
    expect("0:0,0,0,-0.5", VRC_TF_FORMAT_TEXT, VRC_EFORMAT, "opacity");
    expect("", VRC_TF_FORMAT_TEXT, VRC_EFORMAT, "no points");
    expect("   ", 0, VRC_EFORMAT, NULL);
    expect("hello", 0, VRC_EFORMAT, "known format");
    prefixes("0:0,0,0,0; 0.3:1,0.5,0.3,0.1; 1:1,1,1,0.9", VRC_TF_FORMAT_TEXT);
}

static void test_presets(void)
{
    const char *required[] = { "skin", "bone", "grayscale", "cool-warm", "hot" };
    size_t i, n = 0;
    vrc_tf *tf = NULL;
    for (i = 0; vrc_tf_preset_name(i); i++) {
        CHECK(vrc_tf_preset_text(i) != NULL);
        CHECK_OK(vrc_tf_preset(&tf, vrc_tf_preset_name(i)));
        if (tf) {
            CHECK(vrc_tf_entries(tf) == 256);
            CHECK(entry(tf, 0)[3] == 0.0f); /* density 0 is clear in every preset */
            CHECK(entry(tf, 255)[3] > 0.0f);
        }
        vrc_tf_free(tf);
        n++;
    }
    CHECK(vrc_tf_preset_text(n) == NULL);
    CHECK(n >= 5);
    for (i = 0; i < 5; i++) {
        size_t k;
        int found = 0;
        for (k = 0; vrc_tf_preset_name(k); k++) found |= strcmp(vrc_tf_preset_name(k), required[i]) == 0;
        CHECK(found);
    }
    CHECK_OK(vrc_tf_preset(&tf, "bone"));
    if (tf) {
        CHECK(entry(tf, 100)[3] == 0.0f); /* clear below 0.42 */
        CHECK(entry(tf, 200)[3] > 0.5f);
    }
    vrc_tf_free(tf);
    CHECK_RC(vrc_tf_preset(&tf, "nope"), VRC_EINVAL);
    CHECK(message_has("cool-warm"));
    CHECK_RC(vrc_tf_preset(&tf, NULL), VRC_EINVAL);
}

static const char *vrc_json =
    "{\n  \"vrc_tf\": 1,\n  \"name\": \"test\",\n  \"range\": [0, 255],\n"
    "  \"color\": [[0, 0, 0, 0], [255, 1, 0.5, 0.25]],\n  \"opacity\": [[0, 0], [51, 0], [255, 0.8]]\n}\n";

static const char *paraview_json =
    "[\n {\n  \"Name\": \"Indexed\",\n  \"IndexedColors\": [1, 0, 0]\n },\n"
    " {\n  \"ColorSpace\": \"Diverging\",\n  \"Name\": \"Cool to Warm\",\n  \"NanColor\": [1, 1, 0],\n"
    "  \"RGBPoints\": [-1, 0, 0, 1, 1, 1, 0, 0]\n },\n"
    " {\n  \"Name\": \"With opacity\",\n  \"RGBPoints\": [0, 1, 1, 1, 10, 1, 1, 1],\n"
    "  \"Points\": [0, 0, 0.5, 0, 5, 0.2, 0.5, 0, 10, 1, 0.5, 0]\n }\n]\n";

static void test_json(void)
{
    vrc_tf *tf = NULL;
    vrc_tf_load_options o = VRC_TF_LOAD_OPTIONS_INIT;
#if defined(VRC_TEST_HAVE_CJSON)
    CHECK_OK(parse(&tf, vrc_json, 0, NULL));
    if (tf) {
        CHECK(entry_is(tf, 0, 0, 0, 0, 0));
        CHECK(entry_is(tf, 51, 0.2, 0.1, 0.05, 0));
        CHECK(entry_is(tf, 255, 1, 0.5, 0.25, 0.8));
        CHECK(entry_is(tf, 153, 0.6, 0.3, 0.15, 0.4));
    }
    vrc_tf_free(tf);
    CHECK_OK(parse(&tf, "{\"vrc_tf\": 1, \"opacity\": [[0, 0], [1, 1]]}", VRC_TF_FORMAT_VRC_JSON, NULL));
    if (tf) CHECK(entry_is(tf, 255, 1, 1, 1, 1)); /* white without colour points */
    vrc_tf_free(tf);

    expect("{\"vrc_tf\": 3, \"color\": []}", 0, VRC_EVERSION, "newer");
    expect("{\"vrc_tf\": 1, \"colour\": []}", 0, VRC_EFORMAT, "\"colour\"");
    expect("{\"vrc_tf\": 1}", 0, VRC_EFORMAT, "needs");
    expect("{\"vrc_tf\": 1, \"color\": [[0, 1, 1]]}", 0, VRC_EFORMAT, "color[0]");
    expect("{\"vrc_tf\": 1, \"color\": [[0, 1, 1, 1], [1, 1, 2, 1]]}", 0, VRC_EFORMAT, "color[1]");
    expect("{\"vrc_tf\": 1, \"opacity\": [[0.5, 1], [0.2, 1]]}", 0, VRC_EFORMAT, "before");
    expect("{\"vrc_tf\": 1, \"range\": [1, 1], \"opacity\": [[0, 1]]}", 0, VRC_EFORMAT, "range");
    expect("{\"vrc_tf\": 1, \"opacity\": [[0, 1]], \"opacity\": [[0, 1]]}", 0, VRC_EFORMAT, "twice");
    expect("{\"vrc_tf\": 1,\n \"opacity\": [[0, 1]\n}", 0, VRC_EFORMAT, "line 3");
    expect("{\"vrc_tf\": 1, \"opacity\": [[0, 1]]} x", 0, VRC_EFORMAT, "after");
    expect("{\"vrc_tf\": \"1\"}", VRC_TF_FORMAT_VRC_JSON, VRC_EFORMAT, "vrc_tf");
    expect("{\"color\": []}", VRC_TF_FORMAT_VRC_JSON, VRC_EFORMAT, "vrc_tf");
    prefixes(vrc_json, 0);

    /* ParaView: the first preset with RGBPoints, x remapped from -1..1. */
    CHECK_OK(parse(&tf, paraview_json, 0, NULL));
    if (tf) {
        CHECK(entry_is(tf, 0, 0, 0, 1, 0));
        CHECK(entry_is(tf, 255, 1, 0, 0, 1));
        CHECK(entry_is(tf, 51, 0.2, 0, 0.8, 0.2));
    }
    vrc_tf_free(tf);
    o.preset = "With opacity";
    CHECK_OK(parse(&tf, paraview_json, VRC_TF_FORMAT_PARAVIEW, &o));
    if (tf) {
        CHECK(entry_is(tf, 51, 1, 1, 1, 0.08));
        CHECK(entry_is(tf, 204, 1, 1, 1, 0.68));
    }
    vrc_tf_free(tf);
    o.preset = "Missing";
    CHECK_RC(parse(&tf, paraview_json, 0, &o), VRC_EINVAL);
    CHECK(message_has("Missing"));
    /* One object on its own. */
    CHECK_OK(parse(&tf, "{\"Name\": \"x\", \"RGBPoints\": [0, 0, 0, 0, 2, 1, 1, 1]}", VRC_TF_FORMAT_PARAVIEW, NULL));
    if (tf) CHECK(entry_is(tf, 255, 1, 1, 1, 1));
    vrc_tf_free(tf);
    expect("[{\"Name\": \"x\", \"RGBPoints\": [0, 0, 0]}]", 0, VRC_EFORMAT, "RGBPoints");
    expect("[{\"Name\": \"x\", \"RGBPoints\": [0, 0, 0, \"a\"]}]", 0, VRC_EFORMAT, "element 3");
    expect("[{\"Name\": \"x\", \"RGBPoints\": [0, 0, 0, 0], \"Points\": [0, 2, 0.5, 0]}]", 0, VRC_EFORMAT,
           "Points");
    expect("[{\"Name\": \"x\"}]", 0, VRC_EFORMAT, "RGBPoints");
    expect("[]", 0, VRC_EFORMAT, "empty");
    expect("[1]", 0, VRC_EFORMAT, "preset 0");
    prefixes(paraview_json, 0);
#else
    CHECK_RC(parse(&tf, vrc_json, 0, NULL), VRC_EUNSUPPORTED);
    CHECK(message_has("cJSON"));
    (void)o;
    (void)paraview_json;
#endif
}

/* From Slicer's documentation of the .vp format (the CT-AAA-like preset). */
static const char *slicer_vp =
    "1\n1\n0.9\n0.1\n0.2\n10\n"
    "14 -3024 0 -86.9767 0 45.3791 0.169643 139.919 0.589286 347.907 0.607143 1224.16 0.607143 3071 0.616071\n"
    "4 0 1 255 1\n"
    "28 -3024 0 0 0 -86.9767 0 0.25098 1 45.3791 1 0 0 139.919 1 0.894893 0.894893 347.907 1 1 0.25098 "
    "1224.16 1 1 1 3071 0.827451 0.658824 1\n";

static void test_slicer(void)
{
    vrc_tf *tf = NULL;
    vrc_tf_load_options o = VRC_TF_LOAD_OPTIONS_INIT;
    CHECK_OK(parse(&tf, slicer_vp, 0, NULL));
    if (tf) {
        /* Range -3024..3071: entry 0 is the first point, 255 the last. */
        CHECK(entry_is(tf, 0, 0, 0, 0, 0));
        CHECK(entry_is(tf, 255, 0.827451, 0.658824, 1, 0.616071));
    }
    vrc_tf_free(tf);
    /* With the volume's window as the range: density 0.5 is x = 1024. */
    o.range[0] = 0;
    o.range[1] = 2048;
    o.entries = 3;
    CHECK_OK(parse(&tf, slicer_vp, VRC_TF_FORMAT_SLICER, &o));
    if (tf) {
        double t = (1024 - 347.907) / (1224.16 - 347.907);
        CHECK(entry_is(tf, 1, 1, 1, 0.25098 + t * (1 - 0.25098), 0.607143));
    }
    vrc_tf_free(tf);
    expect("1 1 0.9 0.1 0.2 10\n3 0 0 1\n0\n0\n", VRC_TF_FORMAT_SLICER, VRC_EFORMAT, "multiple of 2");
    expect("1 1 0.9 0.1 0.2 10\n4 0 0 1\n", VRC_TF_FORMAT_SLICER, VRC_EFORMAT, "ends");
    expect("1 1 0.9 0.1 0.2 10\n2 0 0\n0\n4 0 1 1 x\n", VRC_TF_FORMAT_SLICER, VRC_EFORMAT, "line 4");
    expect("1 1 0.9 0.1 0.2 10\n2 0 0\n0\n4 0 1 1 2\n", VRC_TF_FORMAT_SLICER, VRC_EFORMAT, "blue");
    expect("1 1 0.9 0.1 0.2 10\n2 0 0\n0\n4 0 1 1 1\n5\n", VRC_TF_FORMAT_SLICER, VRC_EFORMAT, "after");
    expect("1 1 0.9 0.1 0.2 10\n0\n0\n0\n", VRC_TF_FORMAT_SLICER, VRC_EFORMAT, "no scalar");
    expect("1 1 0.9 0.1 0.2 10\n4 5 0 1 0\n0\n0\n", VRC_TF_FORMAT_SLICER, VRC_EFORMAT, "before");
    expect("1 1 0.9 0.1 0.2 10\n1e9 0 0\n0\n0\n", VRC_TF_FORMAT_SLICER, VRC_ELIMIT, "more than");
    prefixes(slicer_vp, VRC_TF_FORMAT_SLICER);
    {
        /* a NUL byte inside a number is no number ("10\0zz" is not 10) */
        static const char nul[] = "1 1 0.9 0.1 0.2 10\0zz\n2 0 0\n0\n4 0 1 1 1\n";
        tf = (vrc_tf *)&o;
        CHECK_RC(vrc_tf_parse(&tf, nul, sizeof nul - 1, VRC_TF_FORMAT_SLICER, NULL), VRC_EFORMAT);
        CHECK(tf == NULL && message_has("specular power"));
        CHECK_OK(parse(&tf, "1 1 0.9 0.1 0.2 10\n2 0 0\n0\n4 0 1 1 1\n", VRC_TF_FORMAT_SLICER, NULL));
        vrc_tf_free(tf);
    }
}

static const char *voreen_tfi =
    "<?xml version=\"1.0\" ?>\n<VoreenData version=\"1\">\n"
    "  <TransFuncIntensity type=\"TransFuncIntensity\">\n"
    "    <domain x=\"0\" y=\"1\" />\n    <threshold x=\"0.1\" y=\"0.9\" />\n    <Keys>\n"
    "      <key type=\"TransFuncMappingKey\">\n        <intensity value=\"0\" />\n"
    "        <split value=\"false\" />\n        <colorL r=\"0\" g=\"0\" b=\"0\" a=\"0\" />\n      </key>\n"
    "      <key type=\"TransFuncMappingKey\">\n        <intensity value=\"0.5\" />\n"
    "        <split value=\"true\" />\n        <colorL r=\"255\" g=\"0\" b=\"0\" a=\"51\" />\n"
    "        <colorR r=\"0\" g=\"255\" b=\"0\" a=\"255\" />\n      </key>\n"
    "      <key type=\"TransFuncMappingKey\">\n        <intensity value=\"1\" />\n"
    "        <split value=\"false\" />\n        <colorL r=\"0\" g=\"0\" b=\"255\" a=\"255\" />\n      </key>\n"
    "    </Keys>\n  </TransFuncIntensity>\n</VoreenData>\n";

static const char *inviwo_itf =
    "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<InviwoWorkspace version=\"3\">\n"
    "    <maskMin content=\"0\" />\n    <maskMax content=\"0.8\" />\n    <type content=\"0\" />\n"
    "    <Points>\n        <Point>\n            <pos content=\"1\" />\n"
    "            <rgba x=\"0\" y=\"0.5\" z=\"1\" w=\"1\" />\n        </Point>\n"
    "        <Point>\n            <pos content=\"0\" />\n"
    "            <rgba x=\"1\" y=\"0.5\" z=\"0\" w=\"0\" />\n        </Point>\n"
    "    </Points>\n</InviwoWorkspace>\n";

static void test_xml(void)
{
    vrc_tf *tf = NULL;
#if defined(VRC_TEST_HAVE_EXPAT)
    CHECK_OK(parse(&tf, voreen_tfi, 0, NULL));
    if (tf) {
        CHECK(entry_is(tf, 0, 0, 0, 0, 0));
        CHECK(entry_is(tf, 25, 0.196078, 0, 0, 0));       /* below the threshold 0.1: clear */
        CHECK(entry_is(tf, 51, 0.4, 0, 0, 0.08));
        CHECK(entry_is(tf, 127, 0.996078, 0, 0, 0.199216)); /* left of the split */
        CHECK(entry_is(tf, 128, 0, 0.996078, 0.003922, 1)); /* right of it */
        CHECK(entry_is(tf, 255, 0, 0, 1, 0));              /* above the threshold 0.9 */
    }
    vrc_tf_free(tf);
    CHECK_OK(parse(&tf, inviwo_itf, 0, NULL));
    if (tf) {
        CHECK(entry_is(tf, 0, 1, 0.5, 0, 0));
        CHECK(entry_is(tf, 102, 0.6, 0.5, 0.4, 0.4));
        CHECK(entry_is(tf, 255, 0, 0.5, 1, 0)); /* masked above 0.8 */
    }
    vrc_tf_free(tf);
    /* Absolute positions: the range is the points' min..max. */
    CHECK_OK(parse(&tf, "<InviwoTreeData><type content=\"1\"/><Points><Point><pos content=\"100\"/>"
                        "<rgba x=\"0\" y=\"0\" z=\"0\" w=\"0\"/></Point><Point><pos content=\"300\"/>"
                        "<rgba x=\"1\" y=\"1\" z=\"1\" w=\"1\"/></Point></Points></InviwoTreeData>",
                   VRC_TF_FORMAT_INVIWO, NULL));
    if (tf) CHECK(entry_is(tf, 51, 0.2, 0.2, 0.2, 0.2));
    vrc_tf_free(tf);

    expect("<VoreenData><TransFuncIntensity><Keys><key><intensity value=\"0\"/></key></Keys>"
           "</TransFuncIntensity></VoreenData>", 0, VRC_EFORMAT, "colorL");
    expect("<VoreenData><key><intensity value=\"0\"/><split value=\"true\"/>"
           "<colorL r=\"0\" g=\"0\" b=\"0\" a=\"0\"/></key></VoreenData>", 0, VRC_EFORMAT, "colorR");
    expect("<VoreenData><key><intensity value=\"zero\"/></key></VoreenData>", 0, VRC_EFORMAT, "intensity");
    expect("<VoreenData>\n<key><intensity value=\"0\"/><colorL r=\"0\" g=\"0\" b=\"300\" a=\"0\"/></key></VoreenData>",
           0, VRC_EFORMAT, "line 2");
    expect("<VoreenData></VoreenData>", 0, VRC_EFORMAT, "no TransFuncIntensity keys");
    expect("<InviwoWorkspace><Points><Point><pos content=\"0\"/></Point></Points></InviwoWorkspace>", 0,
           VRC_EFORMAT, "rgba");
    expect("<InviwoWorkspace><Points><Point><pos content=\"0\"/><rgba x=\"0\" y=\"0\" z=\"0\" w=\"2\"/>"
           "</Point></Points></InviwoWorkspace>", 0, VRC_EFORMAT, "opacity");
    expect("<InviwoWorkspace></InviwoWorkspace>", 0, VRC_EFORMAT, "no Point");
    expect("<InviwoTreeData><type content=\"22222222221\"/><Points><Point><pos content=\"1\"/>"
           "<rgba x=\"0\" y=\"0\" z=\"0\" w=\"0\"/></Point></Points></InviwoTreeData>", 0, VRC_EFORMAT,
           "relative");
    expect("<InviwoWorkspace>\n<Points>\n</Point>", 0, VRC_EFORMAT, "line 3");
    expect("<?xml version=\"1.0\"?>\n<!DOCTYPE lol [<!ENTITY a \"aaaa\">]>\n<InviwoWorkspace/>", 0, VRC_EFORMAT,
           "document type");
    prefixes(voreen_tfi, 0);
    prefixes(inviwo_itf, 0);
#else
    CHECK_RC(parse(&tf, voreen_tfi, 0, NULL), VRC_EUNSUPPORTED);
    CHECK(message_has("expat"));
    (void)inviwo_itf;
#endif
}

static void test_files(void)
{
    char dir[64] = "/tmp/vrc-test-tf-XXXXXX", path[128], cmd[128];
    struct { const char *name, *text; int needs; } files[] = {
        { "a.vp", slicer_vp, 0 },  { "a.tfi", voreen_tfi, 2 }, { "a.itf", inviwo_itf, 2 },
        { "a.json", vrc_json, 1 }, { "pv.json", paraview_json, 1 }, { "a.txt", "0:0,0,0,0;1:1,1,1,1", 0 },
    };
    size_t i;
    vrc_tf *tf = NULL;
    vrc_tf_load_options o = VRC_TF_LOAD_OPTIONS_INIT;
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        CHECK(0);
        return;
    }
    for (i = 0; i < sizeof files / sizeof files[0]; i++) {
        FILE *f;
        vrc_result want = VRC_OK;
#if !defined(VRC_TEST_HAVE_CJSON)
        if (files[i].needs == 1) want = VRC_EUNSUPPORTED;
#endif
#if !defined(VRC_TEST_HAVE_EXPAT)
        if (files[i].needs == 2) want = VRC_EUNSUPPORTED;
#endif
        snprintf(path, sizeof path, "%s/%s", dir, files[i].name);
        f = fopen(path, "wb");
        if (!f) continue;
        fputs(files[i].text, f);
        fclose(f);
        CHECK_RC(vrc_tf_load(&tf, path, NULL), want);
        vrc_tf_free(tf);
        tf = NULL;
    }
    /* A forced format that does not fit names the file. */
    snprintf(path, sizeof path, "%s/a.txt", dir);
    o.format = VRC_TF_FORMAT_SLICER;
    CHECK_RC(vrc_tf_load(&tf, path, &o), VRC_EFORMAT);
    CHECK(message_has("a.txt"));
    snprintf(path, sizeof path, "%s/none.json", dir);
    CHECK_RC(vrc_tf_load(&tf, path, NULL), VRC_EIO);
    CHECK(message_has("none.json"));
    CHECK_RC(vrc_tf_load(&tf, dir, NULL), VRC_EIO);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", dir);
}

/* ---- domains ------------------------------------------------------------- */

static uint32_t domain_of(const vrc_tf *tf, double range[2])
{
    return vrc_tf_domain(tf, range);
}

/* text parses to a TF over voxel values lo..hi whose entry i is r, g, b, a. */
static void expect_voxel(const char *text, const vrc_tf_load_options *o, double lo, double hi, size_t i, double r,
                         double g, double b, double a)
{
    vrc_tf *tf = NULL;
    double range[2];
    CHECK_OK(parse(&tf, text, 0, o));
    if (!tf) return;
    CHECK(domain_of(tf, range) == VRC_TF_DOMAIN_VOXEL && range[0] == lo && range[1] == hi);
    CHECK(entry_is(tf, i, r, g, b, a));
    vrc_tf_free(tf);
}

static void test_domain(void)
{
    static const float op[] = { 0, 0, 1, 1 };
    vrc_tf *tf = NULL, *placed = NULL;
    double r[2], span[2] = { -1024, 3071 }, same[2] = { 5, 5 }, inf[2] = { 0, INFINITY };
    REQUIRE_OK(vrc_tf_from_points(&tf, NULL, 0, op, 2, 16));
    CHECK(domain_of(tf, r) == VRC_TF_DOMAIN_RELATIVE && r[0] == 0 && r[1] == 1);
    CHECK(vrc_tf_domain(tf, NULL) == VRC_TF_DOMAIN_RELATIVE);
    CHECK_OK(vrc_tf_with_domain(&placed, tf, VRC_TF_DOMAIN_VOXEL, span));
    if (placed) {
        CHECK(domain_of(placed, r) == VRC_TF_DOMAIN_VOXEL && r[0] == -1024 && r[1] == 3071);
        CHECK(vrc_tf_entries(placed) == 16);
        CHECK(memcmp(vrc_tf_table(placed), vrc_tf_table(tf), 16 * 4 * sizeof(float)) == 0);
    }
    /* the original is untouched: a TF is immutable */
    CHECK(domain_of(tf, r) == VRC_TF_DOMAIN_RELATIVE);
    vrc_tf_free(placed);
    placed = (vrc_tf *)&r;
    CHECK_RC(vrc_tf_with_domain(&placed, tf, VRC_TF_DOMAIN_VOXEL, same), VRC_EINVAL);
    CHECK(placed == NULL);
    CHECK_RC(vrc_tf_with_domain(&placed, tf, VRC_TF_DOMAIN_VOXEL, inf), VRC_EINVAL);
    CHECK_RC(vrc_tf_with_domain(&placed, tf, VRC_TF_DOMAIN_VOXEL, NULL), VRC_EINVAL);
    CHECK_RC(vrc_tf_with_domain(&placed, tf, 7, span), VRC_EINVAL);
    CHECK_RC(vrc_tf_with_domain(&placed, NULL, VRC_TF_DOMAIN_RELATIVE, NULL), VRC_EINVAL);
    CHECK_OK(vrc_tf_with_domain(&placed, tf, VRC_TF_DOMAIN_RELATIVE, NULL));
    if (placed) CHECK(domain_of(placed, r) == VRC_TF_DOMAIN_RELATIVE && r[0] == 0 && r[1] == 1);
    vrc_tf_free(placed);
    vrc_tf_free(tf);
}

/* Each format's domain, as its own tool reads it. */
static void test_format_domains(void)
{
    vrc_tf *tf = NULL;
    vrc_tf_load_options o = VRC_TF_LOAD_OPTIONS_INIT;
    double r[2];
    /* Slicer .vp: x are voxel values; the table spans the points. */
    CHECK_OK(parse(&tf, slicer_vp, 0, NULL));
    if (tf) CHECK(domain_of(tf, r) == VRC_TF_DOMAIN_VOXEL && r[0] == -3024 && r[1] == 3071);
    vrc_tf_free(tf);
    /* opts->range picks the voxel interval the table spans: the meaning stays */
    o.range[0] = 0;
    o.range[1] = 2048;
    CHECK_OK(parse(&tf, slicer_vp, 0, &o));
    if (tf) CHECK(domain_of(tf, r) == VRC_TF_DOMAIN_VOXEL && r[0] == 0 && r[1] == 2048);
    vrc_tf_free(tf);
#if defined(VRC_TEST_HAVE_CJSON)
    /* ParaView with AbsoluteRange: data values, both curves. */
    expect_voxel("[{\"Name\": \"a\", \"AbsoluteRange\": true, \"RGBPoints\": [100, 0, 0, 0, 300, 1, 1, 1],"
                 " \"Points\": [100, 0, 0.5, 0, 500, 1, 0.5, 0]}]", NULL, 100, 500, 255, 1, 1, 1, 1);
    /* Without it ParaView rescales each curve from its own range to the
     * data's: colour 0..10 and opacity 2..4 both span the window. */
    CHECK_OK(parse(&tf, "[{\"Name\": \"b\", \"RGBPoints\": [0, 0, 0, 0, 10, 1, 1, 1],"
                        " \"Points\": [2, 0, 0.5, 0, 4, 1, 0.5, 0]}]", 0, NULL));
    if (tf) {
        CHECK(domain_of(tf, r) == VRC_TF_DOMAIN_RELATIVE);
        CHECK(entry_is(tf, 51, 0.2, 0.2, 0.2, 0.2));
    }
    vrc_tf_free(tf);
    expect("[{\"Name\": \"x\", \"AbsoluteRange\": 1, \"RGBPoints\": [0, 0, 0, 0]}]", 0, VRC_EFORMAT, "AbsoluteRange");
    /* vrc JSON 2 states its domain; version 1 is relative. */
    CHECK_OK(parse(&tf, "{\"vrc_tf\": 2, \"domain\": \"voxel\", \"opacity\": [[-100, 0], [700, 1]]}", 0, NULL));
    if (tf) CHECK(domain_of(tf, r) == VRC_TF_DOMAIN_VOXEL && r[0] == -100 && r[1] == 700);
    vrc_tf_free(tf);
    CHECK_OK(parse(&tf, "{\"vrc_tf\": 2, \"domain\": \"voxel\", \"range\": [-1000, 1000], \"opacity\": [[0, 1]]}", 0,
                   NULL));
    if (tf) CHECK(domain_of(tf, r) == VRC_TF_DOMAIN_VOXEL && r[0] == -1000 && r[1] == 1000);
    vrc_tf_free(tf);
    CHECK_OK(parse(&tf, "{\"vrc_tf\": 2, \"domain\": \"relative\", \"opacity\": [[0, 0], [1, 1]]}", 0, NULL));
    if (tf) CHECK(domain_of(tf, r) == VRC_TF_DOMAIN_RELATIVE);
    vrc_tf_free(tf);
    CHECK_OK(parse(&tf, vrc_json, 0, NULL));
    if (tf) CHECK(domain_of(tf, r) == VRC_TF_DOMAIN_RELATIVE);
    vrc_tf_free(tf);
    expect("{\"vrc_tf\": 1, \"domain\": \"voxel\", \"opacity\": [[0, 1]]}", 0, VRC_EFORMAT, "needs \"vrc_tf\": 2");
    expect("{\"vrc_tf\": 2, \"domain\": \"hu\", \"opacity\": [[0, 1]]}", 0, VRC_EFORMAT, "\"voxel\"");
#endif
#if defined(VRC_TEST_HAVE_EXPAT)
    /* Voreen: keys in 0..1 of the domain; [0, 1] (its default) stays relative. */
    expect_voxel("<VoreenData><TransFuncIntensity><domain x=\"-1000\" y=\"1000\"/><Keys>"
                 "<key><intensity value=\"0.25\"/><split value=\"false\"/><colorL r=\"0\" g=\"0\" b=\"0\" a=\"0\"/></key>"
                 "<key><intensity value=\"0.75\"/><split value=\"false\"/><colorL r=\"255\" g=\"255\" b=\"255\" "
                 "a=\"255\"/></key></Keys></TransFuncIntensity></VoreenData>", NULL, -1000, 1000,
                 63, 0, 0, 0, 0); /* entry 63 is -506: below the first key, -500 */
    CHECK_OK(parse(&tf, voreen_tfi, 0, NULL)); /* domain 0..1 */
    if (tf) CHECK(domain_of(tf, r) == VRC_TF_DOMAIN_RELATIVE);
    vrc_tf_free(tf);
    /* Inviwo: type 1 (absolute) positions are data values; type 0 relative. */
    CHECK_OK(parse(&tf, "<InviwoTreeData><type content=\"1\"/><Points><Point><pos content=\"100\"/>"
                        "<rgba x=\"0\" y=\"0\" z=\"0\" w=\"0\"/></Point><Point><pos content=\"300\"/>"
                        "<rgba x=\"1\" y=\"1\" z=\"1\" w=\"1\"/></Point></Points></InviwoTreeData>", 0, NULL));
    if (tf) CHECK(domain_of(tf, r) == VRC_TF_DOMAIN_VOXEL && r[0] == 100 && r[1] == 300);
    vrc_tf_free(tf);
    CHECK_OK(parse(&tf, inviwo_itf, 0, NULL));
    if (tf) CHECK(domain_of(tf, r) == VRC_TF_DOMAIN_RELATIVE);
    vrc_tf_free(tf);
#endif
    (void)o;
}

/* ---- Slicer presets.xml and .vp.json; choosing by name; detection -------- */

static const char *slicer_presets_xml =
    "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<MRML>\n"
    "  <VolumeProperty name=\"Soft\" interpolation=\"1\" shade=\"1\" diffuse=\"0.9\" ambient=\"0.1\" specular=\"0.2\"\n"
    "    specularPower=\"10\" scalarOpacity=\"6 -200 0 40 0.5 200 0\" gradientOpacity=\"4 0 1 255 1\"\n"
    "    colorTransfer=\"8 -200 1 0 0 200 0 0 1\"/>\n"
    "  <VolumeProperty name=\"Hard\" interpolation=\"1\" shade=\"1\" diffuse=\"0.9\" ambient=\"0.1\" specular=\"0.2\"\n"
    "    specularPower=\"10\" scalarOpacity=\"4 300 0 1300 1\" gradientOpacity=\"4 0 1 255 1\"\n"
    "    colorTransfer=\"8 300 0.5 0.5 0.5 1300 1 1 1\"/>\n"
    "</MRML>\n";

static const char *slicer_vp_json =
    "{\n \"@schema\": \"https://raw.githubusercontent.com/Slicer/Slicer/main/Modules/Loadable/VolumeRendering/"
    "Resources/Schema/volume-property-schema-v1.0.0.json#\",\n"
    " \"volumeProperties\": [{\n  \"effectiveRange\": [-500, 1500],\n  \"interpolationType\": \"linear\",\n"
    "  \"components\": [{\n   \"shade\": true,\n   \"scalarOpacityUnitDistance\": 1.0,\n"
    "   \"rgbTransferFunction\": {\"points\": [{\"x\": -500, \"color\": [0, 0, 0], \"midpoint\": 0.5, \"sharpness\": 0},\n"
    "     {\"x\": 1500, \"color\": [1, 0.5, 0.25], \"midpoint\": 0.5, \"sharpness\": 0}]},\n"
    "   \"scalarOpacity\": {\"points\": [{\"x\": -500, \"y\": 0, \"midpoint\": 0.5, \"sharpness\": 0},\n"
    "     {\"x\": 1500, \"y\": 0.8, \"midpoint\": 0.5, \"sharpness\": 0}]},\n"
    "   \"gradientOpacity\": {\"points\": [{\"x\": 0, \"y\": 1, \"midpoint\": 0.5, \"sharpness\": 0}]}\n"
    "  }]\n }]\n}\n";

static void test_slicer_collections(void)
{
    vrc_tf *tf = NULL;
    vrc_tf_load_options o = VRC_TF_LOAD_OPTIONS_INIT;
    double r[2];
#if defined(VRC_TEST_HAVE_EXPAT)
    /* the first preset without a name; by name otherwise */
    expect_voxel(slicer_presets_xml, NULL, -200, 200, 0, 1, 0, 0, 0);
    o.preset = "Hard";
    expect_voxel(slicer_presets_xml, &o, 300, 1300, 255, 1, 1, 1, 1);
    CHECK_OK(parse(&tf, slicer_presets_xml, VRC_TF_FORMAT_SLICER_PRESETS, &o));
    vrc_tf_free(tf);
    o.preset = "Bone";
    CHECK_RC(parse(&tf, slicer_presets_xml, 0, &o), VRC_EINVAL);
    CHECK(tf == NULL);
    CHECK(message_has("no preset named \"Bone\"") && message_has("\"Soft\", \"Hard\""));
    /* once misdetected as Inviwo ("no Point elements") */
    CHECK_RC(parse(&tf, "<MRML></MRML>", 0, NULL), VRC_EFORMAT);
    CHECK(message_has("no VolumeProperty"));
    expect("<MRML><VolumeProperty name=\"a\" scalarOpacity=\"3 0 0 1\"/></MRML>", 0, VRC_EFORMAT, "multiple of 2");
    expect("<MRML><VolumeProperty name=\"a\" scalarOpacity=\"2 0 0 1 1\"/></MRML>", 0, VRC_EFORMAT, "more numbers");
    expect("<MRML><VolumeProperty name=\"a\" gradientOpacity=\"2 0 1\"/></MRML>", 0, VRC_EFORMAT, "no scalarOpacity");
    expect("<Volume><Point/></Volume>", 0, VRC_EFORMAT, "tried");
    prefixes(slicer_presets_xml, 0);
#endif
#if defined(VRC_TEST_HAVE_CJSON)
    /* .vp.json: once misdetected as ParaView, with a key error */
    expect_voxel(slicer_vp_json, NULL, -500, 1500, 255, 1, 0.5, 0.25, 0.8);
    CHECK_OK(parse(&tf, slicer_vp_json, VRC_TF_FORMAT_SLICER_JSON, NULL));
    vrc_tf_free(tf);
    expect("{\"volumeProperties\": []}", 0, VRC_EFORMAT, "volumeProperties");
    expect("{\"volumeProperties\": [{\"components\": []}]}", 0, VRC_EFORMAT, "components");
    expect("{\"volumeProperties\": [{\"components\": [{\"scalarOpacity\": {\"points\": [{\"y\": 1}]}}]}]}", 0,
           VRC_EFORMAT, "\"x\"");
    expect("{\"volumeProperties\": [{\"components\": [{\"rgbTransferFunction\": {\"points\": [{\"x\": 1, \"color\": [1]}]}}]}]}",
           0, VRC_EFORMAT, "color");
    expect("{\"volumeProperties\": [{\"components\": [{}]}]}", 0, VRC_EFORMAT, "no scalarOpacity");
    o.preset = "x";
    CHECK_RC(parse(&tf, slicer_vp_json, 0, &o), VRC_EINVAL);
    CHECK(message_has("no names"));
    expect("{\"colormap\": 1}", 0, VRC_EFORMAT, "tried");
    prefixes(slicer_vp_json, 0);
    /* one ParaView preset: the name must be its own */
    o.preset = "b";
    CHECK_RC(parse(&tf, "{\"Name\": \"a\", \"RGBPoints\": [0, 0, 0, 0, 1, 1, 1, 1]}", 0, &o), VRC_EINVAL);
    CHECK(message_has("(the file has \"a\")"));
    CHECK_RC(parse(&tf, vrc_json, 0, &o), VRC_EINVAL);
    CHECK(message_has("holds one"));
#endif
    /* a name for a format that holds one TF is an error, not ignored */
    o.preset = "x";
    CHECK_RC(parse(&tf, slicer_vp, 0, &o), VRC_EINVAL);
    CHECK(message_has("Slicer .vp file holds one"));
    CHECK_RC(parse(&tf, "0:0,0,0,0; 1:1,1,1,1", 0, &o), VRC_EINVAL);
#if defined(VRC_TEST_HAVE_EXPAT)
    CHECK_RC(parse(&tf, voreen_tfi, 0, &o), VRC_EINVAL);
    CHECK(message_has("Voreen"));
#endif
    (void)o;
    (void)r;
}

/* ---- the HU phantom: five formats, one image ----------------------------- */

/* The bone-like TF's points, voxel values -1024..3072 (x multiples of 16,
 * so Voreen's keys (x + 1024) / 4096 are exact in binary; colours and
 * opacities k/255, as Voreen stores them). */
static const double hu_points[4][5] = {
    { -1024, 0, 0, 0, 0 }, { 176, 0.6, 0.2, 0.2, 0 }, { 496, 1, 0.8, 0.6, 0.8 }, { 3072, 1, 1, 1, 0.8 },
};

enum { HU_N = 48, HU_IMG = 48 };

/* Air -1000, fat -100 around soft tissue 40, and a bone shell 700 in the middle. */
static int16_t hu_value(int x, int y, int z)
{
    double r = sqrt((x - 23.5) * (x - 23.5) + (y - 23.5) * (y - 23.5) + (z - 23.5) * (z - 23.5));
    int fat = x >= 4 && x < 44 && y >= 4 && y < 44 && z >= 4 && z < 44;
    int soft = x >= 7 && x < 41 && y >= 7 && y < 41 && z >= 7 && z < 41;
    if (r >= 7 && r < 11) return 700;
    return soft ? 40 : fat ? -100 : -1000;
}

/* printf at the end of buf. */
static void append(char *buf, size_t size, const char *fmt, ...)
{
    va_list ap;
    size_t n = strlen(buf);
    va_start(ap, fmt);
    vsnprintf(buf + n, size - n, fmt, ap);
    va_end(ap);
}

/* Write printf text to dir/name, its path into path. */
static int write_formatted(char path[160], const char *dir, const char *name, const char *fmt, ...)
{
    va_list ap;
    FILE *f;
    int ok;
    snprintf(path, 160, "%s/%s", dir, name);
    if (!(f = fopen(path, "wb"))) return 0;
    va_start(ap, fmt);
    ok = vfprintf(f, fmt, ap) > 0;
    va_end(ap);
    return fclose(f) == 0 && ok;
}

static int write_hu_nrrd(const char *path)
{
    FILE *f = fopen(path, "wb");
    int x, y, z, ok;
    if (!f) return 0;
    fprintf(f, "NRRD0004\ntype: int16\ndimension: 3\nsizes: %d %d %d\nspacings: 1 1 1\nendian: little\n"
               "encoding: raw\n\n", HU_N, HU_N, HU_N);
    for (z = 0; z < HU_N; z++)
        for (y = 0; y < HU_N; y++)
            for (x = 0; x < HU_N; x++) {
                uint16_t v = (uint16_t)hu_value(x, y, z);
                fputc(v & 0xff, f);
                fputc(v >> 8, f);
            }
    ok = !ferror(f);
    return fclose(f) == 0 && ok;
}

/* The TF in each format, written to dir; names[k] is what vrc_tf_load
 * gets, presets[k] the preset to choose. */
static int write_hu_tfs(const char *dir, char paths[5][160], const char *presets[5])
{
    char op[256] = "", co[512] = "", rgb[512] = "", pts[512] = "", keys[2048] = "";
    size_t i;
    for (i = 0; i < 4; i++) {
        const double *p = hu_points[i];
        append(op, sizeof op, " %g %g", p[0], p[4]);
        append(co, sizeof co, " %g %g %g %g", p[0], p[1], p[2], p[3]);
        append(rgb, sizeof rgb, "%s%g, %g, %g, %g", i ? ", " : "", p[0], p[1], p[2], p[3]);
        append(pts, sizeof pts, "%s%g, %g, 0.5, 0", i ? ", " : "", p[0], p[4]);
        append(keys, sizeof keys,
                 "<key type=\"TransFuncMappingKey\"><intensity value=\"%.17g\" /><split value=\"false\" />"
                 "<colorL r=\"%d\" g=\"%d\" b=\"%d\" a=\"%d\" /></key>\n",
                 (p[0] + 1024) / 4096, (int)(p[1] * 255 + 0.5), (int)(p[2] * 255 + 0.5), (int)(p[3] * 255 + 0.5),
                 (int)(p[4] * 255 + 0.5));
    }
    for (i = 0; i < 5; i++) presets[i] = NULL;
    if (!write_formatted(paths[0], dir, "bone.vp", "1\n1\n0.9\n0.1\n0.2\n10\n8%s\n4 0 1 255 1\n16%s\n", op, co)) return 0;
    if (!write_formatted(paths[1], dir, "presets.xml",
             "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<MRML>\n"
             "  <VolumeProperty name=\"Air\" scalarOpacity=\"4 -1024 0.5 -900 0\" colorTransfer=\"4 -1024 1 1 1\"/>\n"
             "  <VolumeProperty name=\"CT-Bone-Test\" interpolation=\"1\" shade=\"1\" diffuse=\"0.9\" ambient=\"0.1\" "
             "specular=\"0.2\" specularPower=\"10\" scalarOpacity=\"8%s\" gradientOpacity=\"4 0 1 255 1\" "
             "colorTransfer=\"16%s\"/>\n</MRML>\n", op, co)) return 0;
    presets[1] = "CT-Bone-Test";
    {
        char fn_c[1024] = "", fn_o[1024] = "";
        for (i = 0; i < 4; i++) {
            const double *p = hu_points[i];
            append(fn_c, sizeof fn_c, "%s{\"x\": %g, \"color\": [%g, %g, %g], \"midpoint\": 0.5, \"sharpness\": 0}",
                     i ? ", " : "", p[0], p[1], p[2], p[3]);
            append(fn_o, sizeof fn_o, "%s{\"x\": %g, \"y\": %g, \"midpoint\": 0.5, \"sharpness\": 0}",
                     i ? ", " : "", p[0], p[4]);
        }
        if (!write_formatted(paths[2], dir, "bone.vp.json",
                 "{\"@schema\": \"volume-property-schema-v1.0.0.json#\", \"volumeProperties\": [{\"effectiveRange\": "
                 "[-1024, 3072], \"components\": [{\"shade\": true, \"rgbTransferFunction\": {\"points\": [%s]}, "
                 "\"scalarOpacity\": {\"points\": [%s]}}]}]}\n", fn_c, fn_o)) return 0;
    }
    if (!write_formatted(paths[3], dir, "paraview.json",
             "[{\"Name\": \"Grey\", \"RGBPoints\": [0, 0, 0, 0, 1, 1, 1, 1]},\n"
             " {\"Name\": \"Bone HU\", \"AbsoluteRange\": true, \"ColorSpace\": \"RGB\", \"RGBPoints\": [%s], "
             "\"Points\": [%s]}]\n", rgb, pts)) return 0;
    presets[3] = "Bone HU";
    return write_formatted(paths[4], dir, "bone.tfi",
             "<?xml version=\"1.0\" ?>\n<VoreenData version=\"1\">\n<TransFuncIntensity type=\"TransFuncIntensity\">\n"
             "<Keys>\n%s</Keys>\n<lower value=\"0\" />\n<upper value=\"1\" />\n<domain x=\"-1024\" y=\"3072\" />\n"
             "</TransFuncIntensity>\n</VoreenData>\n", keys);
}

static void test_hu_phantom(void)
{
#if defined(VRC_TEST_HAVE_CJSON) && defined(VRC_TEST_HAVE_EXPAT)
    char dir[64] = "/tmp/vrc-test-hu-XXXXXX", nrrd[160], paths[5][160], cmd[128];
    const char *presets[5];
    vrc_volume *vol = NULL;
    vrc_camera *cam = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_image *img[5] = { NULL }, *cached = NULL;
    vrc_cache *cache = NULL;
    vrc_tf *tf[5] = { NULL };
    size_t k, npx = (size_t)HU_IMG * HU_IMG * 4;
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        CHECK(0);
        return;
    }
    snprintf(nrrd, sizeof nrrd, "%s/hu.nrrd", dir);
    CHECK(write_hu_nrrd(nrrd));
    CHECK(write_hu_tfs(dir, paths, presets));
    CHECK_OK(vrc_volume_load(&vol, nrrd, NULL));
    co.projection = VRC_PROJECTION_ORTHOGRAPHIC;
    co.width = co.height = HU_IMG;
    /* zoom 1.6: about one pixel per voxel across the middle */
    if (vol) CHECK_OK(vrc_camera_orbit(&cam, vol, 0, 0, 1.6, &co));
    for (k = 0; k < 5 && cam; k++) {
        vrc_tf_load_options lo = VRC_TF_LOAD_OPTIONS_INIT;
        double r[2];
        lo.preset = presets[k];
        CHECK_OK(vrc_tf_load(&tf[k], paths[k], &lo));
        if (!tf[k]) continue;
        CHECK(vrc_tf_domain(tf[k], r) == VRC_TF_DOMAIN_VOXEL && r[0] == -1024 && r[1] == 3072);
        REQUIRE_OK(vrc_image_create(&img[k], HU_IMG, HU_IMG));
        CHECK_OK(vrc_render_direct(img[k], vol, cam, tf[k], NULL, NULL));
        if (k > 0 && img[0]) {
            int same = memcmp(vrc_image_data_const(img[0]), vrc_image_data_const(img[k]), npx * sizeof(float)) == 0;
            if (!same) fprintf(stderr, "  %s renders another image than %s\n", paths[k], paths[0]);
            CHECK(same);
        }
    }
    if (img[0]) {
        const float *px = vrc_image_data_const(img[0]);
        /* the centre ray crosses the bone shell (pixels 13..34); one at
         * (9, 24) crosses fat and 34 voxels of soft tissue only */
        float centre = px[4 * (24 * HU_IMG + 24) + 3], soft = px[4 * (24 * HU_IMG + 9) + 3];
        float air = px[4 * (1 * HU_IMG + 1) + 3];
        if (!(centre > 0.95f && soft < 0.01f && air == 0.0f))
            fprintf(stderr, "  HU phantom: bone alpha %g, soft tissue %g, air %g\n", centre, soft, air);
        CHECK(centre > 0.95f);
        CHECK(soft < 0.01f);
        CHECK(air == 0.0f);
    }
    /* the cache evaluates a voxel TF as the direct render does */
    if (vol && cam && tf[0]) {
        CHECK_OK(vrc_cache_build(&cache, vol, cam, NULL));
        REQUIRE_OK(vrc_image_create(&cached, HU_IMG, HU_IMG));
        if (cache) CHECK_OK(vrc_composite(cached, cache, tf[0], NULL));
        CHECK(memcmp(vrc_image_data_const(cached), vrc_image_data_const(img[0]), npx * sizeof(float)) == 0);
    }
    for (k = 0; k < 5; k++) {
        vrc_image_free(img[k]);
        vrc_tf_free(tf[k]);
    }
    vrc_image_free(cached);
    vrc_cache_free(cache);
    vrc_camera_free(cam);
    vrc_volume_free(vol);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", dir);
#endif
}

int main(void)
{
    (void)check_rand; /* check.h's generator is not needed here */
    test_options();
    test_text();
    test_presets();
    test_json();
    test_slicer();
    test_xml();
    test_files();
    test_domain();
    test_format_domains();
    test_slicer_collections();
    test_hu_phantom();
    return check_report("test_tf_file");
}
