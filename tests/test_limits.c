/* tests/test_limits.c - findings 1, 5 and 6 of issue 9: sizes and limits.
 *
 * - max_voxels above 2^33 with dims whose product passes 2^64: refused,
 *   not wrapped (checked multiplication).
 * - memory before refusal: a build that cannot fit in max_bytes is refused
 *   before it allocates, in well under a second, with the estimate and the
 *   limit in the message (the 16384 x 16384, step 1/64 case); the estimate
 *   is close to the real size (refused 10% under it, let through 10% over).
 * - a JSON TF of 10^6 points is refused at its point count, without the
 *   hundreds of MB a parse tree would take; one with a NUL byte is refused.
 * - spacing 1e300: the message gives the real limit.
 * - every getter with a NULL handle: 0, NULL or zeros, no crash. */
#define _POSIX_C_SOURCE 200809L
#include "check.h"

#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* Peak resident memory of the process so far, in MB. */
static double peak_mb(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_maxrss / 1024.0;
}

static void test_max_voxels_overflow(void)
{
    static const char *const headers[] = {
        /* 2^31-1 cubed: about 2^93 voxels */
        "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2147483647 2147483647 2147483647\nencoding: raw\n\n",
        /* 2^22 * 2^22 * 2^21 = 2^65: wraps to 0 in 64 bits */
        "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4194304 4194304 2097152\nencoding: raw\n\n",
    };
    vrc_volume_load_options o = VRC_VOLUME_LOAD_OPTIONS_INIT;
    vrc_volume *vol = NULL;
    size_t i;
    for (i = 0; i < 2; i++) {
        o.max_voxels = UINT64_MAX;
        CHECK_RC(vrc_volume_load_memory(&vol, headers[i], strlen(headers[i]), &o), VRC_ELIMIT);
        CHECK(strstr(vrc_error_message(), "exceed") != NULL);
        o.max_voxels = (uint64_t)1 << 40;
        CHECK_RC(vrc_volume_load_memory(&vol, headers[i], strlen(headers[i]), &o), VRC_ELIMIT);
        CHECK(vol == NULL);
    }
    /* the raw path, with the same dims */
    o.max_voxels = UINT64_MAX;
    o.raw_type = VRC_FILE_VOXEL_U16;
    o.raw_dims[0] = 4194304;
    o.raw_dims[1] = 4194304;
    o.raw_dims[2] = 2097152;
    CHECK_RC(vrc_volume_load_memory(&vol, "abcd", 4, &o), VRC_ELIMIT);
}

static vrc_volume *phantom(int size)
{
    vrc_volume *v = NULL;
    REQUIRE_OK(vrc_volume_create_phantom(&v, VRC_PHANTOM_SHEPP_LOGAN, size, VRC_VOXEL_U8));
    return v;
}

static vrc_camera *orbit(const vrc_volume *v, int32_t w, int32_t h)
{
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_camera *c = NULL;
    co.width = w;
    co.height = h;
    REQUIRE_OK(vrc_camera_orbit(&c, v, 30.0, 20.0, 1.0, &co));
    return c;
}

static void test_early_refusal(void)
{
    vrc_volume *v = phantom(96);
    vrc_camera *big = orbit(v, 16384, 16384), *small = orbit(v, 160, 120);
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_cache_stats st = VRC_CACHE_STATS_INIT;
    vrc_cache *cache = NULL;
    double t, mb = peak_mb();
    const char *msg;
    int storage;
    vrc_result rc;

    /* the case: 16384^2 rays at step 1/64, the default 8 GiB */
    bo.step = 1.0 / 64;
    t = now_s();
    CHECK_RC(vrc_cache_build(&cache, v, big, &bo), VRC_ELIMIT);
    t = now_s() - t;
    msg = vrc_error_message();
    printf("  16384x16384, step 1/64: refused in %.3f s, peak memory +%.1f MB: %s\n", t, peak_mb() - mb, msg);
    /* 0.02 s in a plain build; the bound leaves room for sanitizers on a
     * loaded machine and still fails a build that runs (minutes) */
    CHECK(t < 5.0);
    CHECK(peak_mb() - mb < 100.0);
    CHECK(cache == NULL);
    CHECK(strstr(msg, "about") && strstr(msg, "max_bytes = 8589934592"));

    /* the estimate against the real size, for each storage */
    for (storage = VRC_STORAGE_PRESHADE; storage <= VRC_STORAGE_NONE; storage++) {
        uint64_t real;
        bo = (vrc_build_options)VRC_BUILD_OPTIONS_INIT;
        bo.storage = (uint32_t)storage;
        bo.step = 0.5;
        bo.threads = 2;
        REQUIRE_OK(vrc_cache_build(&cache, v, small, &bo));
        REQUIRE_OK(vrc_cache_get_stats(&st, cache));
        real = st.bytes;
        vrc_cache_free(cache);
        cache = NULL;
        bo.max_bytes = real - real / 10;
        CHECK_RC(vrc_cache_build(&cache, v, small, &bo), VRC_ELIMIT);
        CHECK(strstr(vrc_error_message(), "estimated from 4096 probe rays") != NULL);
        /* 10% over: the estimate lets it through (the build's own running
         * check, which counts its growing buffers' capacity, may still stop
         * it, with its own message) */
        bo.max_bytes = real + real / 10;
        rc = vrc_cache_build(&cache, v, small, &bo);
        CHECK(rc == VRC_OK || (rc == VRC_ELIMIT && strstr(vrc_error_message(), "estimated") == NULL));
        vrc_cache_free(cache);
        cache = NULL;
        bo.max_bytes = 2 * real;
        CHECK_OK(vrc_cache_build(&cache, v, small, &bo));
        vrc_cache_free(cache);
        cache = NULL;
    }
    vrc_camera_free(big);
    vrc_camera_free(small);
    vrc_volume_free(v);
}

static void test_json_tf_limits(void)
{
    const size_t points = 1000000;
    size_t cap = 32 + points * 12, n, i;
    char *text = (char *)malloc(cap);
    vrc_tf *tf = NULL;
    double mb, t;
    static const char nul_tf[] = "{\"vrc_tf\": 1, \"name\": \"a\0b\", \"opacity\": [[0, 0], [1, 1]]}";
    vrc_result rc;

    n = (size_t)snprintf(text, cap, "{\"vrc_tf\": 1, \"opacity\": [");
    for (i = 0; i < points; i++) n += (size_t)snprintf(text + n, cap - n, "%s[%.4f,1]", i ? "," : "", (double)i / points);
    n += (size_t)snprintf(text + n, cap - n, "]}");
    mb = peak_mb();
    t = now_s();
    rc = vrc_tf_parse(&tf, text, n, VRC_TF_FORMAT_VRC_JSON, NULL);
#if defined(VRC_TEST_HAVE_CJSON)
    CHECK_RC(rc, VRC_ELIMIT);
    printf("  10^6-point JSON TF (%zu bytes): refused in %.3f s, peak memory +%.1f MB: %s\n", n, now_s() - t,
           peak_mb() - mb, vrc_error_message());
    CHECK(strstr(vrc_error_message(), "VRC_TF_MAX_POINTS") != NULL);
    CHECK(peak_mb() - mb < 20.0);
    CHECK(tf == NULL);
    /* a NUL inside the text is not JSON */
    CHECK_RC(vrc_tf_parse(&tf, nul_tf, sizeof nul_tf - 1, VRC_TF_FORMAT_VRC_JSON, NULL), VRC_EFORMAT);
    CHECK(strstr(vrc_error_message(), "NUL") != NULL);
    CHECK_RC(vrc_tf_parse(&tf, nul_tf, sizeof nul_tf - 1, VRC_TF_FORMAT_AUTO, NULL), VRC_EFORMAT);
    /* the same TF without it loads, and so does one at the limit */
    {
        static const char ok_tf[] = "{\"vrc_tf\": 1, \"name\": \"ab\", \"opacity\": [[0, 0], [1, 1]]}";
        CHECK_OK(vrc_tf_parse(&tf, ok_tf, sizeof ok_tf - 1, VRC_TF_FORMAT_VRC_JSON, NULL));
        vrc_tf_free(tf);
        tf = NULL;
    }
    n = (size_t)snprintf(text, cap, "{\"vrc_tf\": 1, \"opacity\": [");
    for (i = 0; i < VRC_TF_MAX_POINTS - 1; i++)
        n += (size_t)snprintf(text + n, cap - n, "%s[%.6f,1]", i ? "," : "", (double)i / VRC_TF_MAX_POINTS);
    n += (size_t)snprintf(text + n, cap - n, "]}");
    CHECK_OK(vrc_tf_parse(&tf, text, n, VRC_TF_FORMAT_VRC_JSON, NULL));
    vrc_tf_free(tf);
#else
    (void)t;
    (void)mb;
    (void)nul_tf;
    CHECK_RC(rc, VRC_EUNSUPPORTED);
    printf("  SKIP JSON TF limits: no cJSON in this build\n");
#endif
    free(text);
}

static void test_spacing_message(void)
{
    vrc_volume_load_options o = VRC_VOLUME_LOAD_OPTIONS_INIT;
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    vrc_volume *v = NULL;
    uint8_t vox[8] = { 0 };
    o.raw_type = VRC_FILE_VOXEL_U8;
    o.raw_dims[0] = o.raw_dims[1] = o.raw_dims[2] = 2;
    o.spacing[1] = 1e300;
    CHECK_RC(vrc_volume_load_memory(&v, vox, 8, &o), VRC_EINVAL);
    CHECK(strstr(vrc_error_message(), "below 1e30") != NULL);
    d.voxel_type = VRC_VOXEL_U8;
    d.dims[0] = d.dims[1] = d.dims[2] = 2;
    d.spacing[2] = 1e300;
    CHECK_RC(vrc_volume_create(&v, vox, 8, &d), VRC_EINVAL);
    CHECK(strstr(vrc_error_message(), "below 1e30") != NULL);
    d.spacing[2] = 9.9e29; /* just under the limit: accepted */
    CHECK_OK(vrc_volume_create(&v, vox, 8, &d));
    vrc_volume_free(v);
}

static void test_null_getters(void)
{
    int32_t dims[3] = { 7, 7, 7 };
    double d3[3] = { 7, 7, 7 }, e3[3] = { 7, 7, 7 }, w2[2] = { 7, 7 }, m[16], ps = 7, pr = 7;
    static const double point[3] = { 0, 0, 0 };
    vrc_tf2d_axes axes;
    int i, zero = 1;
    CHECK(vrc_cache_width(NULL) == 0 && vrc_cache_height(NULL) == 0);
    CHECK(vrc_cache_record_bytes(NULL) == 0);
    CHECK(vrc_camera_width(NULL) == 0 && vrc_camera_height(NULL) == 0 && vrc_camera_projection(NULL) == 0);
    for (i = 0; i < 16; i++) m[i] = 7;
    vrc_camera_view_matrix(NULL, m);
    for (i = 0; i < 16; i++) zero &= m[i] == 0.0;
    for (i = 0; i < 16; i++) m[i] = 7;
    vrc_camera_projection_matrix(NULL, 0.1, 10, m);
    for (i = 0; i < 16; i++) zero &= m[i] == 0.0;
    CHECK(zero);
    vrc_camera_ray(NULL, 1, 1, d3, e3);
    CHECK(d3[0] == 0 && d3[2] == 0 && e3[0] == 0 && e3[2] == 0);
    d3[0] = e3[0] = 7;
    vrc_camera_eye(NULL, d3, e3);
    CHECK(d3[0] == 0 && e3[0] == 0 && e3[1] == 0);
    vrc_cache_stream_bytes(NULL, &ps, &pr);
    CHECK(ps == 0 && pr == 0);
    vrc_cache_stream_bytes(NULL, NULL, NULL);
    CHECK(vrc_image_width(NULL) == 0 && vrc_image_height(NULL) == 0);
    CHECK(vrc_image_data(NULL) == NULL && vrc_image_data_const(NULL) == NULL);
    vrc_image_clear(NULL, NULL);
    CHECK(vrc_tf_entries(NULL) == 0 && vrc_tf_table(NULL) == NULL);
    CHECK(vrc_tf_domain(NULL, NULL) == 0);
    CHECK(vrc_tf_domain(NULL, w2) == 0 && w2[0] == 0 && w2[1] == 0);
    memset(&axes, 7, sizeof axes);
    CHECK(vrc_tf2d_table(NULL, &axes) == NULL && axes.density_bins == 0 && axes.magnitude_max == 0);
    vrc_volume_dims(NULL, dims);
    CHECK(dims[0] == 0 && dims[1] == 0 && dims[2] == 0);
    d3[0] = d3[1] = d3[2] = 7;
    vrc_volume_spacing(NULL, d3);
    CHECK(d3[0] == 0 && d3[1] == 0 && d3[2] == 0);
    CHECK(vrc_volume_voxel_type(NULL) == 0);
    vrc_volume_window(NULL, w2);
    CHECK(w2[0] == 0 && w2[1] == 0);
    CHECK(vrc_volume_voxels(NULL) == NULL);
    CHECK(vrc_volume_sample(NULL, point) == 0.0f);
}

int main(void)
{
    alarm(60);
    test_max_voxels_overflow();
    test_early_refusal();
    test_json_tf_limits();
    test_spacing_message();
    test_null_getters();
    return check_report("test_limits");
}
