#define _POSIX_C_SOURCE 200809L /* mkstemp */
/* tests/test_api.c - unit tests of the public API: errors, options,
 * versions, volumes and sampling, TFs and opacity correction, images,
 * PNG writing, cache statistics, progress and limits. */
#include "check.h"

#include <math.h>
#include <sys/stat.h>
#include <unistd.h>

static void test_errors_and_versions(void)
{
    int major = -1, minor = -1, patch = -1;
    vrc_volume *v = (vrc_volume *)0x1;
    vrc_version(&major, &minor, &patch);
    CHECK(major == VRC_VERSION_MAJOR && minor == VRC_VERSION_MINOR && patch == VRC_VERSION_PATCH);
    CHECK(strcmp(vrc_version_string(), VRC_VERSION_STRING) == 0);
    CHECK(strstr(vrc_result_string(VRC_EINVAL), "VRC_EINVAL") != NULL);
    CHECK(strcmp(vrc_result_string(12345), "unknown status") == 0);
    /* a failure leaves a message naming the problem; success clears it */
    CHECK_RC(vrc_volume_create(&v, NULL, 0, NULL), VRC_EINVAL);
    CHECK(v == NULL);
    CHECK(strstr(vrc_error_message(), "voxels") != NULL);
    {
        vrc_image *img = NULL;
        CHECK_OK(vrc_image_create(&img, 2, 2));
        CHECK(strcmp(vrc_error_message(), "") == 0);
        vrc_image_free(img);
    }
    vrc_error_clear();
    CHECK(strcmp(vrc_error_message(), "") == 0);
}

static void test_options_init(void)
{
    vrc_build_options bo, bo_init = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options co, co_init = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_shading sh, sh_init = VRC_SHADING_INIT;
    vrc_camera_options cam, cam_init = VRC_CAMERA_OPTIONS_INIT;
    vrc_volume_desc vd, vd_init = VRC_VOLUME_DESC_INIT;
    CHECK_OK(vrc_build_options_init(&bo, VRC_BUILD_OPTIONS_VERSION));
    CHECK(memcmp(&bo, &bo_init, sizeof bo) == 0);
    CHECK_OK(vrc_composite_options_init(&co, VRC_COMPOSITE_OPTIONS_VERSION));
    CHECK(memcmp(&co, &co_init, sizeof co) == 0);
    CHECK_OK(vrc_shading_init(&sh, VRC_SHADING_VERSION));
    CHECK(memcmp(&sh, &sh_init, sizeof sh) == 0);
    CHECK_OK(vrc_camera_options_init(&cam, VRC_CAMERA_OPTIONS_VERSION));
    CHECK(memcmp(&cam, &cam_init, sizeof cam) == 0);
    CHECK_OK(vrc_volume_desc_init(&vd, VRC_VOLUME_DESC_VERSION));
    CHECK(memcmp(&vd, &vd_init, sizeof vd) == 0);
    CHECK_RC(vrc_build_options_init(&bo, VRC_BUILD_OPTIONS_VERSION + 1), VRC_EVERSION);
    CHECK_RC(vrc_build_options_init(&bo, 0), VRC_EINVAL);
    CHECK_RC(vrc_build_options_init(NULL, 1), VRC_EINVAL);
}

static vrc_volume *ramp_volume(int32_t n)
{
    /* value = x + 2y + 3z: trilinear interpolation reproduces it exactly */
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    vrc_volume *v = NULL;
    float *f = (float *)malloc((size_t)n * n * n * sizeof(float));
    int x, y, z, i = 0;
    for (z = 0; z < n; z++)
        for (y = 0; y < n; y++)
            for (x = 0; x < n; x++) f[i++] = (float)(x + 2 * y + 3 * z);
    d.voxel_type = VRC_VOXEL_F32;
    d.dims[0] = d.dims[1] = d.dims[2] = n;
    d.window[0] = 0;
    d.window[1] = 6.0 * (n - 1);
    REQUIRE_OK(vrc_volume_create(&v, f, (size_t)n * n * n * sizeof(float), &d));
    free(f);
    return v;
}

static void test_volume(void)
{
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    vrc_volume *v = NULL;
    uint8_t vox[8] = { 0, 10, 20, 30, 40, 50, 60, 255 };
    uint16_t vox16[8] = { 0 };
    float fvox[8] = { 0, 1, 2, 3, 4, 5, 6, NAN };
    int32_t dims[3];
    double sp[3], win[2], p[3];
    int k;

    d.voxel_type = VRC_VOXEL_U8;
    d.dims[0] = d.dims[1] = d.dims[2] = 2;
    CHECK_OK(vrc_volume_create(&v, vox, sizeof vox, &d));
    vrc_volume_dims(v, dims);
    vrc_volume_spacing(v, sp);
    vrc_volume_window(v, win);
    CHECK(dims[0] == 2 && dims[2] == 2);
    CHECK(sp[0] == 1.0 && sp[1] == 1.0 && sp[2] == 1.0);
    CHECK(win[0] == 0.0 && win[1] == 255.0);
    CHECK(vrc_volume_voxel_type(v) == VRC_VOXEL_U8);
    CHECK(vrc_volume_voxels(v) != vox); /* copied */
    /* voxel centres: (0,0,0) is at world (-0.5,-0.5,-0.5) */
    p[0] = 0.5; p[1] = 0.5; p[2] = 0.5;
    CHECK(fabsf(vrc_volume_sample(v, p) - 1.0f) < 1e-6f);
    p[0] = -0.5; p[1] = -0.5; p[2] = 0.5;
    CHECK(fabsf(vrc_volume_sample(v, p) - 40.0f / 255.0f) < 1e-6f);
    p[0] = 0; p[1] = 0; p[2] = 0; /* the centre: the mean of the 8 corners */
    CHECK(fabsf(vrc_volume_sample(v, p) - (465.0f / 8.0f) / 255.0f) < 1e-6f);
    p[0] = 100; p[1] = -100; p[2] = 100; /* clamped to the box */
    CHECK(fabsf(vrc_volume_sample(v, p) - 50.0f / 255.0f) < 1e-6f);
    vrc_volume_free(v);

    /* bad inputs */
    CHECK_RC(vrc_volume_create(&v, vox, sizeof vox - 1, &d), VRC_EINVAL);
    d.dims[2] = 1;
    CHECK_RC(vrc_volume_create(&v, vox, sizeof vox, &d), VRC_EINVAL);
    d.dims[2] = 2;
    d.voxel_type = 99;
    CHECK_RC(vrc_volume_create(&v, vox, sizeof vox, &d), VRC_EINVAL);
    d.voxel_type = VRC_VOXEL_F32;
    CHECK_RC(vrc_volume_create(&v, fvox, sizeof fvox, &d), VRC_EINVAL); /* NaN */
    d.voxel_type = VRC_VOXEL_U16;
    d.spacing[1] = -1;
    CHECK_RC(vrc_volume_create(&v, vox16, sizeof vox16, &d), VRC_EINVAL);
    d.spacing[1] = 0;
    d.window[0] = d.window[1] = 7;
    CHECK_RC(vrc_volume_create(&v, vox16, sizeof vox16, &d), VRC_EINVAL);
    d.window[0] = -1.7e308; /* finite ends, but the width overflows */
    d.window[1] = 1.7e308;
    CHECK_RC(vrc_volume_create(&v, vox16, sizeof vox16, &d), VRC_EINVAL);
    d.window[0] = 0;
    d.window[1] = 0;
    d.dims[0] = d.dims[1] = d.dims[2] = 1 << 20; /* 2^60 voxels: refused before any allocation */
    CHECK_RC(vrc_volume_create(&v, vox16, sizeof vox16, &d), VRC_ELIMIT);
    d.version = VRC_VOLUME_DESC_VERSION + 1;
    CHECK_RC(vrc_volume_create(&v, vox16, sizeof vox16, &d), VRC_EVERSION);

    /* trilinear sampling reproduces a linear field anywhere inside */
    v = ramp_volume(9);
    for (k = 0; k < 200; k++) {
        double q[3], want;
        q[0] = (check_rand() - 0.5) * 8;
        q[1] = (check_rand() - 0.5) * 8;
        q[2] = (check_rand() - 0.5) * 8;
        want = ((q[0] + 4) + 2 * (q[1] + 4) + 3 * (q[2] + 4)) / 48.0;
        CHECK(fabs(vrc_volume_sample(v, q) - want) < 2e-6);
    }
    vrc_volume_free(v);

    /* borrowed voxels are read in place */
    d.version = VRC_VOLUME_DESC_VERSION;
    d.voxel_type = VRC_VOXEL_U8;
    d.dims[0] = d.dims[1] = d.dims[2] = 2;
    d.flags = VRC_VOLUME_BORROW;
    CHECK_OK(vrc_volume_create(&v, vox, sizeof vox, &d));
    CHECK(vrc_volume_voxels(v) == vox);
    vrc_volume_free(v);
}

static void test_tf(void)
{
    vrc_tf *tf = NULL;
    float rgba[4];
    float col[] = { 0.0f, 0.0f, 0.0f, 1.0f, 1.0f, 1.0f, 0.0f, 0.0f };
    float op[] = { 0.25f, 0.0f, 0.75f, 0.8f };
    float bad[] = { 0.5f, 0.0f, 0.25f, 1.0f };
    const float *t;

    CHECK_OK(vrc_tf_from_points(&tf, col, 2, op, 2, 5));
    CHECK(vrc_tf_entries(tf) == 5);
    t = vrc_tf_table(tf);
    /* entries at densities 0, .25, .5, .75, 1 */
    CHECK(fabsf(t[4 * 0 + 0] - 0.0f) < 1e-6f && fabsf(t[4 * 0 + 2] - 1.0f) < 1e-6f);
    CHECK(fabsf(t[4 * 2 + 0] - 0.5f) < 1e-6f && fabsf(t[4 * 2 + 2] - 0.5f) < 1e-6f);
    CHECK(t[4 * 0 + 3] == 0.0f && t[4 * 1 + 3] == 0.0f); /* before the first opacity point */
    CHECK(fabsf(t[4 * 2 + 3] - 0.4f) < 1e-6f);
    CHECK(fabsf(t[4 * 4 + 3] - 0.8f) < 1e-6f); /* after the last point the end value holds */
    /* opacity correction: a' = 1 - (1 - a)^step */
    CHECK_OK(vrc_tf_lookup(tf, 2, 1.0, rgba));
    CHECK(fabsf(rgba[3] - 0.4f) < 1e-6f);
    CHECK_OK(vrc_tf_lookup(tf, 2, 0.5, rgba));
    CHECK(fabsf(rgba[3] - (float)(1.0 - sqrt(0.6))) < 1e-6f);
    CHECK_OK(vrc_tf_lookup(tf, 4, 2.0, rgba));
    CHECK(fabsf(rgba[3] - 0.96f) < 1e-6f);
    CHECK_RC(vrc_tf_lookup(tf, 5, 1.0, rgba), VRC_EINVAL);
    CHECK_RC(vrc_tf_lookup(tf, 0, 0.0, rgba), VRC_EINVAL);
    vrc_tf_free(tf);

    CHECK_RC(vrc_tf_from_points(&tf, NULL, 0, bad, 2, 256), VRC_EINVAL); /* x out of order */
    CHECK(strstr(vrc_error_message(), "opacity point 1") != NULL);
    CHECK_RC(vrc_tf_from_points(&tf, NULL, 0, op, 2, 1), VRC_EINVAL);
    CHECK_RC(vrc_tf_from_points(&tf, NULL, 3, NULL, 0, 256), VRC_EINVAL);
    {
        float table[8] = { 0, 0, 0, 0, 1, 1, 1, 1.5f };
        CHECK_RC(vrc_tf_create(&tf, table, 2), VRC_EINVAL);
        table[7] = 1.0f;
        CHECK_OK(vrc_tf_create(&tf, table, 2));
        vrc_tf_free(tf);
    }
}

/* A slab of constant density seen head-on: its opacity must not depend on
 * the step, since the library corrects opacity for it. */
static void test_opacity_correction_in_composite(void)
{
    enum { N = 24 };
    static uint8_t vox[N * N * N];
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    vrc_volume *v = NULL;
    vrc_camera *cam = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_tf *tf = NULL;
    float op[] = { 0.0f, 0.05f, 1.0f, 0.05f };
    double alpha[3];
    double eye[3] = { 0, 0, 100 }, target[3] = { 0, 0, 0 }, up[3] = { 0, 1, 0 };
    int i, s;
    memset(vox, 128, sizeof vox);
    d.voxel_type = VRC_VOXEL_U8;
    d.dims[0] = d.dims[1] = d.dims[2] = N;
    REQUIRE_OK(vrc_volume_create(&v, vox, sizeof vox, &d));
    co.projection = VRC_PROJECTION_ORTHOGRAPHIC;
    co.width = co.height = 8;
    co.ortho_height = 4;
    REQUIRE_OK(vrc_camera_look_at(&cam, eye, target, up, &co));
    REQUIRE_OK(vrc_tf_from_points(&tf, NULL, 0, op, 2, 256));
    opts.termination = 1.0;
    for (s = 0; s < 3; s++) {
        vrc_cache *c = NULL;
        vrc_image *img = NULL;
        bo.storage = VRC_STORAGE_NONE;
        bo.step = s == 0 ? 1.0 : s == 1 ? 0.5 : 0.25;
        REQUIRE_OK(vrc_cache_build(&c, v, cam, &bo));
        REQUIRE_OK(vrc_image_create(&img, 8, 8));
        CHECK_OK(vrc_composite(img, c, tf, &opts));
        alpha[s] = vrc_image_data(img)[4 * (4 * 8 + 4) + 3];
        vrc_image_free(img);
        vrc_cache_free(c);
    }
    /* the ray crosses N-1 = 23 voxel units: 1 - 0.95^23, give or take a step */
    for (i = 0; i < 3; i++) {
        double want = 1.0 - pow(0.95, 23.0 + (i == 0 ? 1.0 : i == 1 ? 0.5 : 0.25));
        CHECK(fabs(alpha[i] - want) < 1e-4);
    }
    vrc_tf_free(tf);
    vrc_camera_free(cam);
    vrc_volume_free(v);
}

static void test_camera(void)
{
    vrc_camera *c = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    double eye[3] = { 1, 2, 10 }, target[3] = { 1, 2, 0 }, up[3] = { 0, 1, 0 }, o[3], dir[3], m[16];
    co.width = 101;
    co.height = 51;
    CHECK_OK(vrc_camera_look_at(&c, eye, target, up, &co));
    CHECK(vrc_camera_width(c) == 101 && vrc_camera_height(c) == 51);
    /* the centre pixel looks straight at the target */
    vrc_camera_ray(c, 50.5, 25.5, o, dir);
    CHECK(fabs(dir[0]) < 1e-12 && fabs(dir[1]) < 1e-12 && fabs(dir[2] + 1) < 1e-12);
    CHECK(o[0] == 1 && o[1] == 2 && o[2] == 10);
    /* row 0 is the top: its rays point up */
    vrc_camera_ray(c, 50.5, 0.5, o, dir);
    CHECK(dir[1] > 0);
    vrc_camera_view_matrix(c, m);
    CHECK(fabs(m[14] + 10) < 1e-12 && fabs(m[12] + 1) < 1e-12 && fabs(m[13] + 2) < 1e-12);
    vrc_camera_free(c);
    CHECK_RC(vrc_camera_look_at(&c, eye, eye, up, &co), VRC_EINVAL);
    up[1] = 0;
    up[2] = 1; /* parallel to the view */
    CHECK_RC(vrc_camera_look_at(&c, eye, target, up, &co), VRC_EINVAL);
    up[1] = 1;
    co.width = 20000;
    CHECK_RC(vrc_camera_look_at(&c, eye, target, up, &co), VRC_ELIMIT);
    co.width = 10;
    co.fovy_degrees = 180;
    CHECK_RC(vrc_camera_look_at(&c, eye, target, up, &co), VRC_EINVAL);
    co.fovy_degrees = 0;
    /* a zoom out of range is named as such (a tiny one failed as coincident
     * eye and target, or as an ortho_height the caller never gave) */
    {
        static const double zooms[] = { 1e300, 1e-153, 1e-40 };
        vrc_volume *v = NULL;
        size_t i, p;
        REQUIRE_OK(vrc_volume_create_phantom(&v, VRC_PHANTOM_SHEPP_LOGAN, 16, VRC_VOXEL_U8));
        for (p = 0; p < 2; p++) {
            co.projection = (uint32_t)p;
            for (i = 0; i < sizeof zooms / sizeof zooms[0]; i++) {
                CHECK_RC(vrc_camera_orbit(&c, v, 0, 0, zooms[i], &co), VRC_EINVAL);
                CHECK(strstr(vrc_error_message(), "zoom") && strstr(vrc_error_message(), "outside"));
                CHECK_RC(vrc_camera_view(&c, v, VRC_VIEW_ANTERIOR, zooms[i], &co), VRC_EINVAL);
                CHECK(strstr(vrc_error_message(), "zoom") && strstr(vrc_error_message(), "outside"));
            }
        }
        CHECK_OK(vrc_camera_orbit(&c, v, 0, 0, 1e-6, &co));
        vrc_camera_free(c);
        vrc_volume_free(v);
    }
}

/* Version 2 of vrc_camera_options added roll_degrees: a caller built
 * against version 1 passes the shorter struct, which must still work, and
 * a roll of 180 degrees turns the image upside down. */
static void test_camera_versions_and_roll(void)
{
    typedef struct camera_options_v1 {
        uint32_t version, projection;
        int32_t width, height;
        double fovy_degrees, ortho_height;
    } camera_options_v1;
    /* the v1 struct, then bytes a v1 caller never wrote */
    struct {
        camera_options_v1 v1;
        double garbage;
    } old;
    vrc_camera_options rolled = VRC_CAMERA_OPTIONS_INIT;
    vrc_camera *a = NULL, *b = NULL;
    vrc_volume *v = NULL;
    double oa[3], da[3], ob[3], db[3];
    int32_t x, y;
    int close = 1;
    REQUIRE_OK(vrc_volume_create_phantom(&v, VRC_PHANTOM_TISSUE, 16, VRC_VOXEL_U8));
    memset(&old, 0, sizeof old);
    old.v1.version = 1;
    old.v1.width = 21;
    old.v1.height = 13;
    old.garbage = 1e300; /* would be an invalid roll if it were read */
    CHECK_OK(vrc_camera_orbit(&a, v, 20, 10, 1, (const vrc_camera_options *)(const void *)&old));
    rolled.width = 21;
    rolled.height = 13;
    rolled.roll_degrees = 180;
    CHECK_OK(vrc_camera_orbit(&b, v, 20, 10, 1, &rolled));
    for (y = 0; a && b && y < 13; y++)
        for (x = 0; x < 21; x++) {
            int k;
            vrc_camera_ray(a, x + 0.5, y + 0.5, oa, da);
            vrc_camera_ray(b, 21 - x - 0.5, 13 - y - 0.5, ob, db);
            for (k = 0; k < 3; k++)
                if (fabs(oa[k] - ob[k]) > 1e-9 || fabs(da[k] - db[k]) > 1e-9) close = 0;
        }
    CHECK(close);
    CHECK(a && vrc_camera_width(a) == 21 && vrc_camera_height(a) == 13);
    rolled.roll_degrees = 1e9;
    vrc_camera_free(b);
    b = NULL;
    CHECK_RC(vrc_camera_orbit(&b, v, 20, 10, 1, &rolled), VRC_EINVAL);
    vrc_camera_free(a);
    vrc_volume_free(v);
}

static int cancel_after(double fraction, void *payload)
{
    int *calls = (int *)payload;
    (*calls)++;
    return fraction >= 0.3;
}

/* Cancel at the closing call (the second 1.0 of a one-thread build: its
 * last task reports 1.0, then the call's own end does). */
static int cancel_at_end(double fraction, void *payload)
{
    int *ends = (int *)payload;
    return fraction >= 1.0 && ++*ends == 2;
}

static int count_calls(double fraction, void *payload)
{
    int *calls = (int *)payload;
    (void)fraction;
    (*calls)++;
    return 0;
}

static void test_cache_and_composite_api(void)
{
    vrc_volume *v = NULL;
    vrc_camera *cam = NULL;
    vrc_cache *c = NULL, *c0 = NULL;
    vrc_image *img = NULL, *small = NULL;
    vrc_tf *tf = NULL;
    vrc_shading shading = VRC_SHADING_INIT;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_cache_stats st = VRC_CACHE_STATS_INIT;
    vrc_camera_options camo = VRC_CAMERA_OPTIONS_INIT;
    float op[] = { 0.0f, 0.0f, 0.3f, 0.0f, 1.0f, 0.6f };
    uint64_t counted = 0, counted_all = 0;
    int calls = 0;

    REQUIRE_OK(vrc_volume_create_phantom(&v, VRC_PHANTOM_SHEPP_LOGAN, 32, VRC_VOXEL_U8));
    camo.width = 40;
    camo.height = 30;
    REQUIRE_OK(vrc_camera_orbit(&cam, v, 10, 10, 1, &camo));
    REQUIRE_OK(vrc_tf_from_points(&tf, NULL, 0, op, 3, 256));

    bo.progress = count_calls;
    bo.progress_payload = &calls;
    CHECK_OK(vrc_cache_build(&c, v, cam, &bo));
    CHECK(calls >= 2);
    CHECK_OK(vrc_cache_get_stats(&st, c));
    CHECK(st.rays == 40 * 30 && st.width == 40 && st.height == 30);
    CHECK(st.storage == VRC_STORAGE_PRESHADE && st.encoding == VRC_ENCODING_PLAIN);
    CHECK(st.samples > 1000 && st.runs > 0 && st.runs <= st.samples);
    CHECK(st.bytes > st.samples * 3 && st.bytes_per_sample > 3.0);
    CHECK(st.step == 1.0 && st.build_ms >= 0);
    st.version = 99;
    CHECK_RC(vrc_cache_get_stats(&st, c), VRC_EVERSION);

    CHECK_OK(vrc_image_create(&img, 40, 30));
    CHECK_OK(vrc_image_create(&small, 39, 30));
    CHECK_OK(vrc_composite(img, c, tf, NULL));
    CHECK_RC(vrc_composite(small, c, tf, NULL), VRC_EMISMATCH);
    CHECK_RC(vrc_composite(img, c, NULL, NULL), VRC_EINVAL);
    co.rect[0] = 30;
    co.rect[2] = 11; /* past the right edge */
    co.rect[3] = 5;
    CHECK_RC(vrc_composite(img, c, tf, &co), VRC_EINVAL);
    memset(co.rect, 0, sizeof co.rect);
    co.termination = -0.5; /* above 1 is fine: no early termination (distributed.h) */
    CHECK_RC(vrc_composite(img, c, tf, &co), VRC_EINVAL);
    co.termination = 0;
    co.mix = VRC_MIX_POST; /* without tf2 */
    CHECK_RC(vrc_composite(img, c, tf, &co), VRC_EINVAL);
    co.mix = 0;
    co.version = VRC_COMPOSITE_OPTIONS_VERSION + 1;
    CHECK_RC(vrc_composite(img, c, tf, &co), VRC_EVERSION);
    co.version = VRC_COMPOSITE_OPTIONS_VERSION;

    /* early termination reads fewer samples */
    CHECK_OK(vrc_composite_count_samples(&counted, c, tf, &co));
    co.termination = 1.0;
    CHECK_OK(vrc_composite_count_samples(&counted_all, c, tf, &co));
    CHECK(counted > 0 && counted < counted_all && counted_all <= st.samples);
    c0 = c; /* kept for the option checks below */
    c = NULL;

    /* cancel */
    calls = 0;
    bo.progress = cancel_after;
    bo.threads = 1;
    CHECK_RC(vrc_cache_build(&c, v, cam, &bo), VRC_ECANCELLED);
    CHECK(c == NULL && calls >= 1);
    CHECK(strstr(vrc_error_message(), "cancel") != NULL);
    /* at the closing call, after every task: the same message */
    bo.progress = cancel_at_end;
    calls = 0;
    CHECK_RC(vrc_cache_build(&c, v, cam, &bo), VRC_ECANCELLED);
    CHECK(c == NULL);
    CHECK(strstr(vrc_error_message(), "cancel") != NULL);
    bo.progress = NULL;

    /* limits and bad options */
    bo.max_bytes = 1000;
    CHECK_RC(vrc_cache_build(&c, v, cam, &bo), VRC_ELIMIT);
    bo.max_bytes = 0;
    bo.step = 1000;
    CHECK_RC(vrc_cache_build(&c, v, cam, &bo), VRC_EINVAL);
    bo.step = 0;
    bo.air_threshold = 1.0;
    CHECK_RC(vrc_cache_build(&c, v, cam, &bo), VRC_EINVAL);
    bo.air_threshold = 0;
    bo.storage = 17;
    CHECK_RC(vrc_cache_build(&c, v, cam, &bo), VRC_EINVAL);
    bo.storage = 0;
    bo.density_bits = 13;
    CHECK_RC(vrc_cache_build(&c, v, cam, &bo), VRC_EUNSUPPORTED);
    bo.density_bits = 0;
    bo.flags = 0x80;
    CHECK_RC(vrc_cache_build(&c, v, cam, &bo), VRC_EINVAL);
    CHECK(c == NULL);
    bo.flags = 0;
    /* fields documented 0: refused otherwise (a shading's flags went into
     * a cache file its loader refused) */
    bo.reserved = 1;
    CHECK_RC(vrc_cache_build(&c, v, cam, &bo), VRC_EINVAL);
    bo.reserved = 0;
    shading.flags = 1;
    bo.shading = &shading;
    CHECK_RC(vrc_cache_build(&c, v, cam, &bo), VRC_EINVAL);
    CHECK(c == NULL);
    bo.shading = NULL;
    co.shading = &shading;
    CHECK_RC(vrc_composite(img, c0, tf, &co), VRC_EINVAL);
    co.shading = NULL;
    co.reserved = 1;
    CHECK_RC(vrc_composite(img, c0, tf, &co), VRC_EINVAL);
    co.reserved = 0;
    CHECK_OK(vrc_composite(img, c0, tf, &co));
    vrc_cache_free(c0);

    vrc_image_free(img);
    vrc_image_free(small);
    vrc_tf_free(tf);
    vrc_camera_free(cam);
    vrc_volume_free(v);
}

static void test_image_and_png(void)
{
    vrc_image *img = NULL;
    uint8_t px[4 * 4];
    float half[4] = { 0.25f, 0.125f, 0.0f, 0.5f };
    static const float white[3] = { 1, 1, 1 };
    char path[] = "/tmp/vrc-test-XXXXXX";
    char file[64];
    struct stat st;
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    close(fd);
    unlink(path);
    CHECK(mkdir(path, 0700) == 0);

    CHECK_RC(vrc_image_create(&img, 0, 4), VRC_EINVAL);
    CHECK_RC(vrc_image_create(&img, 20000, 4), VRC_ELIMIT);
    CHECK_OK(vrc_image_create(&img, 2, 2));
    vrc_image_clear(img, half);
    CHECK_RC(vrc_image_to_rgba8(img, px, 15, NULL), VRC_EBUFS);
    CHECK_OK(vrc_image_to_rgba8(img, px, sizeof px, NULL));
    /* un-premultiplied: 0.25 / 0.5 = 0.5 -> 128 */
    CHECK(px[0] == 128 && px[1] == 64 && px[2] == 0 && px[3] == 128);
    CHECK_OK(vrc_image_to_rgba8(img, px, sizeof px, white));
    /* over white: 0.25 + 0.5 = 0.75 -> 191 */
    CHECK(px[0] == 191 && px[1] == 159 && px[2] == 128 && px[3] == 255);

    snprintf(file, sizeof file, "%s/a.png", path);
    CHECK_OK(vrc_image_write_png(img, file, NULL));
    CHECK(stat(file, &st) == 0 && st.st_size > 50);
    {
        FILE *f = fopen(file, "rb");
        unsigned char sig[8] = { 0 };
        CHECK(f && fread(sig, 1, 8, f) == 8 && memcmp(sig, "\x89PNG\r\n\x1a\n", 8) == 0);
        if (f) fclose(f);
    }
    /* a folder that does not exist: an I/O error naming the file, nothing left behind */
    snprintf(file, sizeof file, "%s/missing/b.png", path);
    CHECK_RC(vrc_image_write_png(img, file, NULL), VRC_EIO);
    CHECK(strstr(vrc_error_message(), "missing/b.png") != NULL);
    snprintf(file, sizeof file, "%s/a.png", path);
    unlink(file);
    CHECK(rmdir(path) == 0); /* empty: no temporary file remained */
    vrc_image_free(img);
}

/* The depth a build takes when density_bits is 0, by voxel type and window. */
static void test_default_density_bits(void)
{
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    vrc_volume *v = NULL;
    vrc_cache *c = NULL;
    vrc_camera *cam = NULL;
    vrc_cache_stats st = VRC_CACHE_STATS_INIT;
    uint8_t vox[8] = { 0 };
    uint16_t vox16[8] = { 0, 100, 200, 300, 400, 500, 600, 4000 };
    float fvox[8] = { 0, 1, 2, 3, 4, 5, 6, 7 };
    struct { uint32_t type; const void *vox; size_t size; double lo, hi; uint32_t bits; } cases[] = {
        { VRC_VOXEL_U8, vox, sizeof vox, 0, 0, 8 },
        { VRC_VOXEL_U16, vox16, sizeof vox16, 0, 0, 16 }, /* the default window 0..65535 */
        { VRC_VOXEL_U16, vox16, sizeof vox16, 0, 4095, 12 },
        { VRC_VOXEL_U16, vox16, sizeof vox16, 0, 4096, 16 },
        { VRC_VOXEL_F32, fvox, sizeof fvox, 0, 0, 16 },
    };
    size_t i;
    CHECK(vrc_volume_default_density_bits(NULL) == 0);
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        d.voxel_type = cases[i].type;
        d.dims[0] = d.dims[1] = d.dims[2] = 2;
        d.window[0] = cases[i].lo;
        d.window[1] = cases[i].hi;
        CHECK_OK(vrc_volume_create(&v, cases[i].vox, cases[i].size, &d));
        CHECK(vrc_volume_default_density_bits(v) == cases[i].bits);
        /* and a build with density_bits 0 takes it */
        CHECK_OK(vrc_camera_orbit(&cam, v, 10, 10, 1, NULL));
        CHECK_OK(vrc_cache_build(&c, v, cam, NULL));
        CHECK_OK(vrc_cache_get_stats(&st, c));
        CHECK(st.density_bits == cases[i].bits);
        vrc_cache_free(c);
        vrc_camera_free(cam);
        vrc_volume_free(v);
        c = NULL;
        cam = NULL;
        v = NULL;
    }
}

int main(void)
{
    test_errors_and_versions();
    test_options_init();
    test_volume();
    test_tf();
    test_opacity_correction_in_composite();
    test_camera();
    test_camera_versions_and_roll();
    test_cache_and_composite_api();
    test_image_and_png();
    test_default_density_bits();
    return check_report("test_api");
}
