/* tests/test_tf_file.c - transfer-function readers and presets, through
 * the public API. */
#define _POSIX_C_SOURCE 200809L
#include "check.h"

#include <math.h>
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
    return check_report("test_tf_file");
}
