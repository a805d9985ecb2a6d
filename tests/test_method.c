/* tests/test_method.c - the paper's whole method: every storage kind x
 * run encoding x lazy/eager equals the direct raycast; PACKED decodes to
 * exactly the PLAIN samples on random and real volumes; the two-TF modes
 * against references computed here; a light change on a REFLECTION_CUBE
 * cache equals a fresh build with that light; concurrent composites of a
 * lazily shaded cache; the precision of 8, 12 and 16 density bits on a
 * Hounsfield-unit phantom. */
#define _POSIX_C_SOURCE 200809L
#include "check.h"

#include <math.h>
#include <pthread.h>

static const uint32_t storages[] = { VRC_STORAGE_PRESHADE, VRC_STORAGE_REFLECTION_CUBE, VRC_STORAGE_NONE };
static const char *storage_names[] = { "preshade", "cube", "none" };

static vrc_tf *random_tf(void)
{
    return check_random_tf(256);
}

static int same(const vrc_image *a, const vrc_image *b)
{
    return memcmp(vrc_image_data_const(a), vrc_image_data_const(b),
                  (size_t)vrc_image_width(a) * (size_t)vrc_image_height(a) * 4 * sizeof(float)) == 0;
}

static double max_diff(const vrc_image *a, const vrc_image *b, double *mean)
{
    size_t i, n = (size_t)vrc_image_width(a) * (size_t)vrc_image_height(a) * 4;
    double m = 0, s = 0;
    for (i = 0; i < n; i++) {
        double d = fabs((double)vrc_image_data_const(a)[i] - (double)vrc_image_data_const(b)[i]);
        if (d > m) m = d;
        s += d;
    }
    if (mean) *mean = s / (double)n;
    return m;
}

static vrc_camera *orbit(const vrc_volume *v, double az, double el, int32_t w, int32_t h, uint32_t proj)
{
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_camera *c = NULL;
    co.width = w;
    co.height = h;
    co.projection = proj;
    REQUIRE_OK(vrc_camera_orbit(&c, v, az, el, 1.1, &co));
    return c;
}

/* Every storage x encoding x lazy: composite == direct, and all encodings
 * and lazy/eager give one image. */
static void test_matrix(vrc_volume *vol, vrc_tf **tfs, int n_tf)
{
    vrc_camera *cam = orbit(vol, 40, 25, 47, 39, VRC_PROJECTION_PERSPECTIVE);
    vrc_image *a = NULL, *b = NULL, *first = NULL;
    size_t s;
    int enc, lazy, t;
    REQUIRE_OK(vrc_image_create(&a, 47, 39));
    REQUIRE_OK(vrc_image_create(&b, 47, 39));
    REQUIRE_OK(vrc_image_create(&first, 47, 39));
    for (s = 0; s < 3; s++) {
        for (t = 0; t < n_tf; t++) {
            int variants_equal = 0, direct_equal = 0;
            for (enc = VRC_ENCODING_PLAIN; enc <= VRC_ENCODING_PACKED; enc++)
                for (lazy = 0; lazy <= 1; lazy++) {
                    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
                    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
                    vrc_cache *c = NULL;
                    bo.storage = storages[s];
                    bo.encoding = (uint32_t)enc;
                    bo.flags = lazy ? VRC_BUILD_LAZY_SHADING : 0;
                    bo.cube_resolution = 24;
                    bo.threads = 2;
                    co.threads = 1 + (t + lazy) % 2;
                    REQUIRE_OK(vrc_cache_build(&c, vol, cam, &bo));
                    CHECK_OK(vrc_composite(a, c, tfs[t], &co));
                    CHECK_OK(vrc_render_direct(b, vol, cam, tfs[t], &bo, &co));
                    direct_equal += same(a, b);
                    if (enc == VRC_ENCODING_PLAIN && !lazy) memcpy(vrc_image_data(first), vrc_image_data(a), 47 * 39 * 16);
                    else variants_equal += same(a, first);
                    /* a lazy cache composited again (now shaded) gives the same */
                    if (lazy) {
                        CHECK_OK(vrc_composite(b, c, tfs[t], &co));
                        CHECK(same(a, b));
                    }
                    vrc_cache_free(c);
                }
            CHECK(direct_equal == 4);
            CHECK(variants_equal == 3);
            if (direct_equal != 4 || variants_equal != 3)
                fprintf(stderr, "storage %s tf %d: %d/4 equal to direct, %d/3 variants equal\n", storage_names[s],
                        t, direct_equal, variants_equal);
        }
    }
    printf("matrix: 3 storages x 2 encodings x lazy/eager x %d TFs equal to direct\n", n_tf);
    vrc_image_free(a);
    vrc_image_free(b);
    vrc_image_free(first);
    vrc_camera_free(cam);
}

/* PACKED (eager and lazy) decodes to exactly the PLAIN samples. */
static void check_round_trip(vrc_volume *vol, const char *name, int32_t w, int32_t h)
{
    vrc_camera *cam = orbit(vol, 20, 30, w, h, VRC_PROJECTION_PERSPECTIVE);
    size_t s;
    enum { CAP = 1 << 16 };
    static uint32_t i1[CAP], i2[CAP];
    static uint8_t d1[CAP], d2[CAP], r1[2 * CAP], r2[2 * CAP];
    for (s = 0; s < 3; s++) {
        vrc_cache *plain = NULL, *packed = NULL, *lazy_packed = NULL;
        vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
        vrc_cache_stats sp = VRC_CACHE_STATS_INIT, sk = VRC_CACHE_STATS_INIT;
        int32_t x, y;
        int rays_equal = 0, rays = 0;
        bo.storage = storages[s];
        REQUIRE_OK(vrc_cache_build(&plain, vol, cam, &bo));
        bo.encoding = VRC_ENCODING_PACKED;
        REQUIRE_OK(vrc_cache_build(&packed, vol, cam, &bo));
        bo.flags = VRC_BUILD_LAZY_SHADING;
        REQUIRE_OK(vrc_cache_build(&lazy_packed, vol, cam, &bo));
        CHECK(vrc_cache_record_bytes(plain) == (s == 2 ? 0u : 2u));
        for (y = 0; y < h; y += 3)
            for (x = 0; x < w; x += 2) {
                size_t n1 = 0, n2 = 0, n3 = 0, bps = vrc_cache_record_bytes(plain);
                int ok;
                CHECK_OK(vrc_cache_read_ray(plain, x, y, i1, d1, r1, CAP, &n1));
                CHECK_OK(vrc_cache_read_ray(packed, x, y, i2, d2, r2, CAP, &n2));
                ok = n1 == n2 && memcmp(i1, i2, n1 * 4) == 0 && memcmp(d1, d2, n1) == 0 &&
                     memcmp(r1, r2, n1 * bps) == 0;
                CHECK_OK(vrc_cache_read_ray(lazy_packed, x, y, i2, d2, r2, CAP, &n3));
                ok = ok && n3 == n1 && memcmp(i1, i2, n1 * 4) == 0 && memcmp(d1, d2, n1) == 0 &&
                     memcmp(r1, r2, n1 * bps) == 0;
                rays_equal += ok;
                rays++;
            }
        CHECK(rays_equal == rays);
        CHECK_OK(vrc_cache_get_stats(&sp, plain));
        CHECK_OK(vrc_cache_get_stats(&sk, packed));
        CHECK(sk.samples == sp.samples && sk.encoding == VRC_ENCODING_PACKED);
        printf("round trip %-12s %-8s %d/%d rays exact; bytes/sample plain %.2f packed %.2f\n", name,
               storage_names[s], rays_equal, rays, sp.bytes_per_sample, sk.bytes_per_sample);
        vrc_cache_free(plain);
        vrc_cache_free(packed);
        vrc_cache_free(lazy_packed);
    }
    vrc_camera_free(cam);
}

static vrc_volume *random_volume(void)
{
    enum { N = 20 };
    static uint8_t vox[N * N * N];
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    vrc_volume *v = NULL;
    size_t i;
    /* noise with runs of air, plateaus and jumps: every field width */
    for (i = 0; i < sizeof vox; i++) {
        double r = check_rand();
        vox[i] = r < 0.3 ? 0 : r < 0.5 ? 200 : (uint8_t)(check_rand() * 255);
    }
    d.voxel_type = VRC_VOXEL_U8;
    d.dims[0] = d.dims[1] = d.dims[2] = N;
    REQUIRE_OK(vrc_volume_create(&v, vox, sizeof vox, &d));
    return v;
}

/* A TF table of two TFs merged the way the intermix modes are documented. */
static vrc_tf *merged_tf(const vrc_tf *a, const vrc_tf *b, uint32_t mix)
{
    float table[4 * 256];
    vrc_tf *tf = NULL;
    size_t q;
    for (q = 0; q < 256; q++) {
        const float *x = vrc_tf_table(a) + 4 * q, *y = vrc_tf_table(b) + 4 * q;
        float *o = table + 4 * q;
        if (mix == VRC_MIX_INTERMIX_MAX) {
            memcpy(o, y[3] > x[3] ? y : x, 4 * sizeof(float));
        } else {
            float sum = x[3] + y[3];
            int c;
            for (c = 0; c < 3; c++) o[c] = sum > 0 ? (x[c] * x[3] + y[c] * y[3]) / sum : 0.0f;
            o[3] = sum > 1 ? 1 : sum;
        }
    }
    REQUIRE_OK(vrc_tf_create(&tf, table, 256));
    return tf;
}

static void test_two_tfs(vrc_volume *vol, vrc_tf *skin, vrc_tf *bone)
{
    vrc_camera *cam = orbit(vol, 70, 10, 52, 44, VRC_PROJECTION_ORTHOGRAPHIC);
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_cache *c = NULL;
    vrc_image *mixed = NULL, *a = NULL, *b = NULL, *want = NULL;
    uint32_t m;
    size_t i, n = 52 * 44 * 4;
    REQUIRE_OK(vrc_cache_build(&c, vol, cam, &bo));
    REQUIRE_OK(vrc_image_create(&mixed, 52, 44));
    REQUIRE_OK(vrc_image_create(&a, 52, 44));
    REQUIRE_OK(vrc_image_create(&b, 52, 44));
    REQUIRE_OK(vrc_image_create(&want, 52, 44));

    /* post: the blend of the two single-TF images, one traversal */
    CHECK_OK(vrc_composite(a, c, skin, NULL));
    CHECK_OK(vrc_composite(b, c, bone, NULL));
    co.mix = VRC_MIX_POST;
    co.tf2 = bone;
    co.mix_weight = 0.3f;
    CHECK_OK(vrc_composite(mixed, c, skin, &co));
    for (i = 0; i < n; i++)
        vrc_image_data(want)[i] = 0.7f * vrc_image_data(a)[i] + 0.3f * vrc_image_data(b)[i];
    CHECK(max_diff(mixed, want, NULL) < 1e-6);
    CHECK(max_diff(a, b, NULL) > 0.05); /* the two TFs do differ */
    CHECK_OK(vrc_render_direct(want, vol, cam, skin, &bo, &co));
    CHECK(same(mixed, want));

    /* intermix: equals one TF merged by the documented rule (step 1, so
     * the opacity correction is the identity up to rounding) */
    for (m = VRC_MIX_INTERMIX_SUM; m <= VRC_MIX_INTERMIX_MAX; m++) {
        vrc_tf *merged = merged_tf(skin, bone, m);
        double mean, diff;
        co.mix = m;
        co.mix_weight = 0;
        CHECK_OK(vrc_composite(mixed, c, skin, &co));
        CHECK_OK(vrc_composite(want, c, merged, NULL));
        diff = max_diff(mixed, want, &mean);
        CHECK(diff < 1e-5);
        CHECK(max_diff(mixed, a, NULL) > 0.01 && max_diff(mixed, b, NULL) > 0.01);
        CHECK_OK(vrc_render_direct(want, vol, cam, skin, &bo, &co));
        CHECK(same(mixed, want));
        printf("intermix %s: max difference to the merged-TF reference %.2g\n",
               m == VRC_MIX_INTERMIX_SUM ? "sum" : "max", diff);
        vrc_tf_free(merged);
    }
    co.mix = VRC_MIX_POST;
    co.tf2 = NULL;
    CHECK_RC(vrc_composite(mixed, c, skin, &co), VRC_EINVAL);
    vrc_image_free(mixed);
    vrc_image_free(a);
    vrc_image_free(b);
    vrc_image_free(want);
    vrc_cache_free(c);
    vrc_camera_free(cam);
}

/* A REFLECTION_CUBE cache relit at composite time equals a fresh build
 * with that light; PRESHADE ignores the composite's light. */
static void test_relight(vrc_volume *vol, vrc_tf *tf)
{
    vrc_camera *cam = orbit(vol, 10, 20, 48, 48, VRC_PROJECTION_PERSPECTIVE);
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_shading side = VRC_SHADING_INIT;
    vrc_cache *headlit = NULL, *sidelit = NULL;
    vrc_image *a = NULL, *b = NULL;
    int enc;
    side.light_direction[0] = 1;
    side.light_direction[1] = -0.5;
    side.light_direction[2] = 0.8;
    side.specular = 0.6f;
    side.shininess = 12;
    REQUIRE_OK(vrc_image_create(&a, 48, 48));
    REQUIRE_OK(vrc_image_create(&b, 48, 48));
    for (enc = VRC_ENCODING_PLAIN; enc <= VRC_ENCODING_PACKED; enc++) {
        bo.storage = VRC_STORAGE_REFLECTION_CUBE;
        bo.encoding = (uint32_t)enc;
        bo.shading = NULL;
        REQUIRE_OK(vrc_cache_build(&headlit, vol, cam, &bo));
        bo.shading = &side;
        REQUIRE_OK(vrc_cache_build(&sidelit, vol, cam, &bo));
        co.shading = &side;
        CHECK_OK(vrc_composite(a, headlit, tf, &co));
        CHECK_OK(vrc_composite(b, sidelit, tf, NULL));
        CHECK(same(a, b));
        CHECK_OK(vrc_composite(b, headlit, tf, NULL));
        CHECK(max_diff(a, b, NULL) > 0.02); /* the light did change the image */
        vrc_cache_free(headlit);
        vrc_cache_free(sidelit);
    }
    /* PRESHADE: the light is fixed at build */
    bo.storage = VRC_STORAGE_PRESHADE;
    bo.encoding = 0;
    bo.shading = NULL;
    REQUIRE_OK(vrc_cache_build(&headlit, vol, cam, &bo));
    CHECK_OK(vrc_composite(a, headlit, tf, &co));
    CHECK_OK(vrc_composite(b, headlit, tf, NULL));
    CHECK(same(a, b));
    vrc_cache_free(headlit);
    vrc_image_free(a);
    vrc_image_free(b);
    vrc_camera_free(cam);
}

/* The cube approximates preshading, better with more texels. */
static void test_cube_error(vrc_volume *vol, vrc_tf *tf)
{
    vrc_camera *cam = orbit(vol, 30, 30, 64, 64, VRC_PROJECTION_PERSPECTIVE);
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_cache *c = NULL;
    vrc_image *pre = NULL, *cube = NULL;
    double err[3], mean[3];
    uint32_t res[3] = { 8, 32, 96 };
    int k;
    REQUIRE_OK(vrc_image_create(&pre, 64, 64));
    REQUIRE_OK(vrc_image_create(&cube, 64, 64));
    REQUIRE_OK(vrc_cache_build(&c, vol, cam, &bo));
    CHECK_OK(vrc_composite(pre, c, tf, NULL));
    vrc_cache_free(c);
    for (k = 0; k < 3; k++) {
        bo.storage = VRC_STORAGE_REFLECTION_CUBE;
        bo.cube_resolution = res[k];
        REQUIRE_OK(vrc_cache_build(&c, vol, cam, &bo));
        CHECK_OK(vrc_composite(cube, c, tf, NULL));
        err[k] = max_diff(pre, cube, &mean[k]);
        printf("cube %3u vs preshade: max %.4f mean %.5f\n", (unsigned)res[k], err[k], mean[k]);
        vrc_cache_free(c);
    }
    CHECK(mean[2] < mean[1] && mean[1] < mean[0]);
    CHECK(mean[1] < 0.01);
    vrc_image_free(pre);
    vrc_image_free(cube);
    vrc_camera_free(cam);
}

typedef struct lazy_arg {
    const vrc_cache *cache;
    const vrc_tf *tf;
    vrc_image *image;
    int rounds;
    vrc_result rc;
} lazy_arg;

static void *lazy_worker(void *p)
{
    lazy_arg *a = (lazy_arg *)p;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    int k;
    co.threads = 2;
    a->rc = VRC_OK;
    for (k = 0; k < a->rounds && a->rc == VRC_OK; k++) a->rc = vrc_composite(a->image, a->cache, a->tf, &co);
    return NULL;
}

/* Two threads composite different TFs on one lazily shaded cache at once;
 * each gets exactly the eager image. */
static void test_lazy_concurrent(vrc_volume *vol, vrc_tf *t1, vrc_tf *t2)
{
    vrc_camera *cam = orbit(vol, 100, 20, 96, 80, VRC_PROJECTION_PERSPECTIVE);
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_cache *eager = NULL, *lazy = NULL;
    vrc_image *w1 = NULL, *w2 = NULL;
    lazy_arg a1, a2;
    pthread_t th1, th2;
    int s;
    for (s = 0; s < 2; s++) {
        bo.storage = s ? VRC_STORAGE_REFLECTION_CUBE : VRC_STORAGE_PRESHADE;
        bo.flags = 0;
        REQUIRE_OK(vrc_cache_build(&eager, vol, cam, &bo));
        bo.flags = VRC_BUILD_LAZY_SHADING;
        REQUIRE_OK(vrc_cache_build(&lazy, vol, cam, &bo));
        REQUIRE_OK(vrc_image_create(&w1, 96, 80));
        REQUIRE_OK(vrc_image_create(&w2, 96, 80));
        REQUIRE_OK(vrc_image_create(&a1.image, 96, 80));
        REQUIRE_OK(vrc_image_create(&a2.image, 96, 80));
        CHECK_OK(vrc_composite(w1, eager, t1, NULL));
        CHECK_OK(vrc_composite(w2, eager, t2, NULL));
        a1.cache = a2.cache = lazy;
        a1.tf = t1;
        a2.tf = t2;
        a1.rounds = a2.rounds = 3;
        CHECK(pthread_create(&th1, NULL, lazy_worker, &a1) == 0);
        CHECK(pthread_create(&th2, NULL, lazy_worker, &a2) == 0);
        pthread_join(th1, NULL);
        pthread_join(th2, NULL);
        CHECK(a1.rc == VRC_OK && a2.rc == VRC_OK);
        CHECK(same(a1.image, w1));
        CHECK(same(a2.image, w2));
        /* the volume may go: the cache holds its own reference */
        vrc_image_free(w1);
        vrc_image_free(w2);
        vrc_image_free(a1.image);
        vrc_image_free(a2.image);
        vrc_cache_free(eager);
        vrc_cache_free(lazy);
    }
    vrc_camera_free(cam);
}

static void test_lazy_keeps_volume(vrc_tf *tf)
{
    vrc_volume *vol = NULL;
    vrc_camera *cam;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_cache *eager = NULL, *lazy = NULL;
    vrc_image *a = NULL, *b = NULL;
    REQUIRE_OK(vrc_volume_create_phantom(&vol, VRC_PHANTOM_TISSUE, 30, VRC_VOXEL_F32));
    cam = orbit(vol, 0, 0, 40, 40, VRC_PROJECTION_PERSPECTIVE);
    REQUIRE_OK(vrc_cache_build(&eager, vol, cam, &bo));
    bo.flags = VRC_BUILD_LAZY_SHADING;
    REQUIRE_OK(vrc_cache_build(&lazy, vol, cam, &bo));
    vrc_volume_free(vol); /* the lazy cache keeps it alive */
    vrc_camera_free(cam);
    REQUIRE_OK(vrc_image_create(&a, 40, 40));
    REQUIRE_OK(vrc_image_create(&b, 40, 40));
    CHECK_OK(vrc_composite(a, eager, tf, NULL));
    CHECK_OK(vrc_composite(b, lazy, tf, NULL));
    CHECK(same(a, b));
    vrc_cache_free(eager);
    vrc_cache_free(lazy);
    vrc_image_free(a);
    vrc_image_free(b);
}

static vrc_volume *load_data(const char *file, int32_t x, int32_t y, int32_t z)
{
    const char *dir = getenv("VRC_DATA_DIR");
    char path[4096];
    FILE *f;
    size_t n = (size_t)x * y * z;
    uint8_t *buf;
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    vrc_volume *v = NULL;
    if (!dir) return NULL;
    snprintf(path, sizeof path, "%s/%s", dir, file);
    f = fopen(path, "rb");
    if (!f) return NULL;
    buf = (uint8_t *)malloc(n);
    if (!buf || fread(buf, 1, n, f) != n) {
        fclose(f);
        free(buf);
        return NULL;
    }
    fclose(f);
    d.voxel_type = VRC_VOXEL_U8;
    d.dims[0] = x;
    d.dims[1] = y;
    d.dims[2] = z;
    REQUIRE_OK(vrc_volume_create(&v, buf, n, &d));
    free(buf);
    return v;
}

/* An int16 NRRD of Hounsfield units, made here: slabs along z (uniform
 * in x and y) of air -1000 | bone 700 | fat -100 | soft tissue 40 (SOFT
 * slices) | fat | bone | air, loaded with window -1024..3071 (12 bits of
 * CT range: density (v + 1024) / 4095). */
enum { HU_X = 12, HU_Y = 12, HU_Z = 40, HU_SOFT = 20 };

static vrc_volume *hu_phantom(void)
{
    static const char header[] = "NRRD0004\ntype: int16\ndimension: 3\nsizes: 12 12 40\nencoding: raw\n"
                                 "endian: little\nspacings: 1 1 1\n\n";
    vrc_volume_load_options lo = VRC_VOLUME_LOAD_OPTIONS_INIT;
    size_t n = (size_t)HU_X * HU_Y * HU_Z, hb = sizeof header - 1, i;
    uint8_t *file = (uint8_t *)malloc(hb + 2 * n);
    vrc_volume *v = NULL;
    memcpy(file, header, hb);
    for (i = 0; i < n; i++) {
        int z = (int)(i / (HU_X * HU_Y));
        int16_t hu = -1000;
        if (z >= 4 && z < 36) hu = 700;          /* bone: z 4..5 and 34..35 */
        if (z >= 6 && z < 34) hu = -100;         /* fat: z 6..9 and 30..33 */
        if (z >= 10 && z < 10 + HU_SOFT) hu = 40; /* soft tissue: z 10..29 */
        file[hb + 2 * i] = (uint8_t)(uint16_t)hu;
        file[hb + 2 * i + 1] = (uint8_t)((uint16_t)hu >> 8);
    }
    lo.window[0] = -1024;
    lo.window[1] = 3071;
    REQUIRE_OK(vrc_volume_load_memory(&v, file, hb + 2 * n, &lo));
    free(file);
    return v;
}

/* A TF band 10 HU wide around 40 HU (a tent: opacity `peak` per unit
 * length at 40, none at 35 and 45), in the relative domain of that window,
 * 4096 entries: one per integer HU. At 8 bits the levels nearest 40 HU
 * stand for 35.9 and 51.9 HU, so soft tissue is classified at a fifth of
 * the band's opacity (aliased); at 12 bits level 1064 is 40 HU exactly,
 * at 16 bits level 17028 is 40.005 HU, and both read the TF entry of 40 HU.
 * The pixel through the soft tissue then has the analytic opacity
 * 1 - (1 - peak)^HU_SOFT (step 1, HU_SOFT samples on the soft slices, the
 * others outside the band). What is left is float rounding: the tent's
 * evaluation at its peak (a few ulps) and HU_SOFT front-to-back steps
 * (each below 1e-7 relative), far inside the bound of 1e-4 asserted. */
static void test_precision(void)
{
    const double peak = 0.1, x35 = (35.0 + 1024) / 4095, x40 = (40.0 + 1024) / 4095, x45 = (45.0 + 1024) / 4095;
    const float op[] = { 0.0f, 0.0f, (float)x35, 0.0f, (float)x40, (float)peak, (float)x45, 0.0f, 1.0f, 0.0f };
    const double eye[3] = { 0, 0, 100 }, target[3] = { 0, 0, 0 }, up[3] = { 0, 1, 0 };
    const double analytic = 1.0 - pow(1.0 - peak, HU_SOFT);
    static const uint32_t depths[3] = { 8, 12, 16 };
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_volume *v = hu_phantom();
    vrc_camera *cam = NULL;
    vrc_tf *tf = NULL;
    vrc_image *img = NULL, *direct = NULL;
    int d;
    co.projection = VRC_PROJECTION_ORTHOGRAPHIC;
    co.width = co.height = 8;
    co.ortho_height = 8; /* inside the slabs' 12 x 12 extent */
    REQUIRE_OK(vrc_camera_look_at(&cam, eye, target, up, &co));
    REQUIRE_OK(vrc_tf_from_points(&tf, NULL, 0, op, 5, 4096));
    REQUIRE_OK(vrc_image_create(&img, 8, 8));
    REQUIRE_OK(vrc_image_create(&direct, 8, 8));
    for (d = 0; d < 3; d++) {
        vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
        vrc_cache *c = NULL;
        double alpha, err;
        bo.density_bits = depths[d];
        REQUIRE_OK(vrc_cache_build(&c, v, cam, &bo));
        REQUIRE_OK(vrc_composite(img, c, tf, NULL));
        REQUIRE_OK(vrc_render_direct(direct, v, cam, tf, &bo, NULL));
        CHECK(same(img, direct));
        alpha = vrc_image_data_const(img)[4 * (4 * 8 + 4) + 3];
        err = fabs(alpha - analytic);
        printf("precision: band 35..45 HU, %2u bits: soft-tissue pixel alpha %.6f, analytic %.6f, error %.2e\n",
               (unsigned)depths[d], alpha, analytic, err);
        if (depths[d] == 8) CHECK(err > 0.3); /* aliased: 1 - (1 - peak/5)^20 = 0.33 */
        else CHECK(err <= 1e-4);
        {
            /* the soft-tissue ray read back: 40 HU is level 66, 1064 or 17028 */
            static const uint16_t soft_level[3] = { 66, 1064, 17028 };
            uint32_t idx[64], idx8[64];
            uint16_t lv[64];
            uint8_t lv8[64];
            size_t n = 0, n8 = 0, k, soft = 0;
            CHECK_OK(vrc_cache_read_ray16(c, 4, 4, idx, lv, NULL, 64, &n));
            for (k = 0; k < n; k++) soft += lv[k] == soft_level[d];
            CHECK(soft == HU_SOFT);
            if (depths[d] == 8) {
                /* the byte reader gives the same levels */
                CHECK_OK(vrc_cache_read_ray(c, 4, 4, idx8, lv8, NULL, 64, &n8));
                CHECK(n8 == n && memcmp(idx8, idx, n * sizeof *idx) == 0);
                for (k = 0; k < n && k < n8; k++) CHECK(lv8[k] == lv[k]);
            } else {
                /* bytes cannot hold these levels: refused, unless only the indices are asked */
                CHECK_RC(vrc_cache_read_ray(c, 4, 4, idx8, lv8, NULL, 64, &n8), VRC_EUNSUPPORTED);
                CHECK_OK(vrc_cache_read_ray(c, 4, 4, idx8, NULL, NULL, 64, &n8));
                CHECK(n8 == n && memcmp(idx8, idx, n * sizeof *idx) == 0);
            }
        }
        vrc_cache_free(c);
    }
    /* the default depth of these float voxels (int16 files load as f32) is 16 */
    {
        vrc_cache *c = NULL;
        vrc_cache_stats st = VRC_CACHE_STATS_INIT;
        REQUIRE_OK(vrc_cache_build(&c, v, cam, NULL));
        CHECK_OK(vrc_cache_get_stats(&st, c));
        CHECK(st.density_bits == 16 && st.window[0] == -1024 && st.window[1] == 3071);
        vrc_cache_free(c);
    }
    vrc_image_free(img);
    vrc_image_free(direct);
    vrc_tf_free(tf);
    vrc_camera_free(cam);
    vrc_volume_free(v);
}

int main(int argc, char **argv)
{
    vrc_volume *sl = NULL, *ml = NULL, *rnd, *neghip;
    vrc_tf *tfs[5], *skin = NULL, *bone = NULL;
    float skin_op[] = { 0.0f, 0.0f, 0.2f, 0.0f, 0.3f, 0.5f, 0.4f, 0.0f };
    float skin_col[] = { 0.0f, 0.9f, 0.6f, 0.5f };
    float bone_op[] = { 0.0f, 0.0f, 0.8f, 0.0f, 0.95f, 0.9f };
    float bone_col[] = { 0.0f, 1.0f, 1.0f, 0.9f };
    int i;
    if (argc > 1 && strcmp(argv[1], "--data") == 0) {
        /* test_method --data: the real volume, its own test (exit 77 = skipped) */
        neghip = load_data("neghip_64x64x64_uint8.raw", 64, 64, 64);
        if (!neghip) {
            printf("SKIP (no data): neghip_64x64x64_uint8.raw not in VRC_DATA_DIR (../shared/data)\n");
            return 77;
        }
        check_round_trip(neghip, "neghip", 96, 96);
        vrc_volume_free(neghip);
        return check_report("test_method --data");
    }
    for (i = 0; i < 5; i++) tfs[i] = random_tf();
    REQUIRE_OK(vrc_tf_from_points(&skin, skin_col, 1, skin_op, 4, 256));
    REQUIRE_OK(vrc_tf_from_points(&bone, bone_col, 1, bone_op, 3, 256));
    REQUIRE_OK(vrc_volume_create_phantom(&sl, VRC_PHANTOM_SHEPP_LOGAN, 48, VRC_VOXEL_U8));
    REQUIRE_OK(vrc_volume_create_phantom(&ml, VRC_PHANTOM_MARSCHNER_LOBB, 41, VRC_VOXEL_F32));
    rnd = random_volume();

    test_matrix(sl, tfs, 5);
    test_matrix(ml, tfs, 3);
    check_round_trip(rnd, "random", 40, 40);
    check_round_trip(sl, "shepp-logan", 64, 64);
    test_two_tfs(sl, skin, bone);
    test_relight(sl, tfs[1]);
    test_cube_error(sl, tfs[2]);
    test_lazy_concurrent(sl, tfs[3], skin);
    test_lazy_keeps_volume(tfs[4]);
    test_precision();

    for (i = 0; i < 5; i++) vrc_tf_free(tfs[i]);
    vrc_tf_free(skin);
    vrc_tf_free(bone);
    vrc_volume_free(sl);
    vrc_volume_free(ml);
    vrc_volume_free(rnd);
    return check_report("test_method");
}
