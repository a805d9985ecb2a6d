/* tests/test_preint.c - pre-integrated classification
 * (VRC_COMPOSITE_PRE_INTEGRATED) and jittered sampling (VRC_BUILD_JITTER):
 * composite(build) == render_direct bit for bit at every density depth x
 * storage x encoding x lazy shading, any thread count and tiling; the
 * skipping rule across segment boundaries and air gaps; the refusals;
 * and that pre-integration with jitter removes a hard sphere's rings
 * (at least 4x less error against a supersampled reference than plain). */
#define _POSIX_C_SOURCE 200112L /* setenv */
#include "check.h"

#include <math.h>

enum { N = 40 };

/* Shells with air between them, so rays have several runs: an outer shell
 * (density ~0.8, hard), air, a thick faint layer (~0.15, transparent in
 * the TFs below, so its segments are skipped) around a hard ball (0.7),
 * as u8, u16 or f32. */
static vrc_volume *make_shells(uint32_t type)
{
    static float f[N * N * N];
    static uint16_t u16[N * N * N];
    static uint8_t u8[N * N * N];
    vrc_volume_desc desc = VRC_VOLUME_DESC_INIT;
    vrc_volume *v = NULL;
    int x, y, z, i = 0;
    for (z = 0; z < N; z++)
        for (y = 0; y < N; y++)
            for (x = 0; x < N; x++, i++) {
                double dx = x - 19.3, dy = y - 20.1, dz = z - 19.7, r = sqrt(dx * dx + dy * dy + dz * dz);
                double d = 0.0;
                if (r < 19.5 && r > 17.5) d = 0.8 + 0.1 * sin(x * 0.7);
                else if (r < 3.0) d = 0.7;
                else if (r < 16.0) d = 0.15 + 0.03 * sin(y * 1.3 + z);
                f[i] = (float)d;
                u16[i] = (uint16_t)(d * 65535.0 + 0.5);
                u8[i] = (uint8_t)(d * 255.0 + 0.5);
            }
    desc.voxel_type = type;
    desc.dims[0] = desc.dims[1] = desc.dims[2] = N;
    if (type == VRC_VOXEL_F32) {
        desc.window[0] = 0.0;
        desc.window[1] = 1.0;
        REQUIRE_OK(vrc_volume_create(&v, f, sizeof f, &desc));
    } else if (type == VRC_VOXEL_U16) {
        REQUIRE_OK(vrc_volume_create(&v, u16, sizeof u16, &desc));
    } else {
        REQUIRE_OK(vrc_volume_create(&v, u8, sizeof u8, &desc));
    }
    return v;
}

/* TF 0: a band [0.3, 0.4] only (pairs from air into the shell cross it
 * though no sample lies in it); 1: a ramp; 2+: random points. */
static vrc_tf *make_tf(int i)
{
    vrc_tf *tf = NULL;
    if (i == 0) {
        float op[] = { 0.0f, 0.0f, 0.3f, 0.0f, 0.3f, 0.7f, 0.4f, 0.7f, 0.4f, 0.0f, 1.0f, 0.0f };
        float col[] = { 0.0f, 1.0f, 0.6f, 0.2f, 1.0f, 0.2f, 0.5f, 1.0f };
        REQUIRE_OK(vrc_tf_from_points(&tf, col, 2, op, 6, 256));
    } else if (i == 1) {
        float op[] = { 0.0f, 0.0f, 0.2f, 0.0f, 0.9f, 0.9f };
        REQUIRE_OK(vrc_tf_from_points(&tf, NULL, 0, op, 3, 256));
    } else {
        tf = check_random_tf(97 + (size_t)i);
    }
    return tf;
}

static double image_sum(const vrc_image *a)
{
    size_t i, n = (size_t)vrc_image_width(a) * (size_t)vrc_image_height(a) * 4;
    double s = 0;
    for (i = 0; i < n; i++) s += vrc_image_data_const(a)[i];
    return s;
}

/* Every storage x encoding x lazy, at the volume's depth: pre-integrated
 * composite == pre-integrated direct render, threads 1 and 3, and four
 * tiles. jitter: the build option too. */
static void contract_at(vrc_volume *v, uint32_t bits, int jitter)
{
    static const uint32_t storages[] = { VRC_STORAGE_PRESHADE, VRC_STORAGE_REFLECTION_CUBE, VRC_STORAGE_NONE };
    vrc_camera *cam = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    int s, enc, lazy, t;
    co.width = 36;
    co.height = 30;
    REQUIRE_OK(vrc_camera_orbit(&cam, v, 23.0, 17.0, 1.0, &co));
    for (t = 0; t < 4; t++) {
        vrc_tf *tf = make_tf(t);
        for (s = 0; s < 3; s++)
            for (enc = 0; enc < 2; enc++)
                for (lazy = 0; lazy < 2; lazy++) {
                    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
                    vrc_composite_options opt = VRC_COMPOSITE_OPTIONS_INIT;
                    vrc_cache *cache = NULL;
                    vrc_image *a = NULL, *b = NULL, *c = NULL, *plain = NULL;
                    int tile;
                    if (lazy && storages[s] == VRC_STORAGE_NONE) continue;
                    bo.storage = storages[s];
                    bo.encoding = enc ? VRC_ENCODING_PACKED : VRC_ENCODING_PLAIN;
                    bo.flags = lazy ? VRC_BUILD_LAZY_SHADING : 0;
                    bo.density_bits = bits;
                    bo.air_threshold = 0.05;
                    bo.threads = 2;
                    bo.step = t % 2 ? 0.5 : 1.0; /* 0.5: whole segments inside the layer */
                    if (jitter) {
                        bo.flags |= VRC_BUILD_JITTER;
                        bo.jitter_seed = 7u + (uint32_t)t;
                    }
                    REQUIRE_OK(vrc_cache_build(&cache, v, cam, &bo));
                    REQUIRE_OK(vrc_image_create(&a, 36, 30));
                    REQUIRE_OK(vrc_image_create(&b, 36, 30));
                    REQUIRE_OK(vrc_image_create(&c, 36, 30));
                    REQUIRE_OK(vrc_image_create(&plain, 36, 30));
                    opt.threads = 1;
                    CHECK_OK(vrc_composite(plain, cache, tf, &opt));
                    opt.flags = VRC_COMPOSITE_PRE_INTEGRATED;
                    CHECK_OK(vrc_composite(a, cache, tf, &opt));
                    opt.threads = 3;
                    CHECK_OK(vrc_render_direct(b, v, cam, tf, &bo, &opt));
                    if (!check_images_equal(a, b))
                        fprintf(stderr, "  pre-integrated: bits %u storage %u enc %d lazy %d tf %d jitter %d\n",
                                (unsigned)bits, (unsigned)storages[s], enc, lazy, t, jitter);
                    CHECK(check_images_equal(a, b));
                    /* tiles, in an order that makes lazy shading meet segments out of order */
                    for (tile = 3; tile >= 0; tile--) {
                        opt.rect[0] = (tile & 1) * 18;
                        opt.rect[1] = (tile >> 1) * 15;
                        opt.rect[2] = 18;
                        opt.rect[3] = 15;
                        CHECK_OK(vrc_composite(c, cache, tf, &opt));
                    }
                    CHECK(check_images_equal(a, c));
                    /* the scalar step (VRC_SCALAR) gives the bits of the default one
                     * (at 8 bits the SSE2 step) */
                    opt.rect[0] = opt.rect[1] = opt.rect[2] = opt.rect[3] = 0;
                    setenv("VRC_SCALAR", "1", 1);
                    CHECK_OK(vrc_composite(c, cache, tf, &opt));
                    unsetenv("VRC_SCALAR");
                    CHECK(check_images_equal(a, c));
                    /* the option changes the image where there is anything */
                    if (image_sum(plain) > 0.0) CHECK(!check_images_equal(a, plain));
                    if (t == 0) CHECK(image_sum(a) > image_sum(plain)); /* the band is crossed, not sampled */
                    vrc_image_free(a);
                    vrc_image_free(b);
                    vrc_image_free(c);
                    vrc_image_free(plain);
                    vrc_cache_free(cache);
                }
        vrc_tf_free(tf);
    }
    vrc_camera_free(cam);
}

static void test_contract(void)
{
    vrc_volume *v8 = make_shells(VRC_VOXEL_U8), *v16 = make_shells(VRC_VOXEL_U16), *vf = make_shells(VRC_VOXEL_F32);
    int jitter;
    for (jitter = 0; jitter < 2; jitter++) {
        contract_at(v8, 8, jitter);
        contract_at(v16, 12, jitter);
        contract_at(vf, 16, jitter);
    }
    vrc_volume_free(v8);
    vrc_volume_free(v16);
    vrc_volume_free(vf);
}

/* An f32 volume of m^3 voxels f (window 0..1) into *v, and into *cam an
 * orthographic camera of w x w pixels looking along +z, its samples at
 * the voxels' centres along z. */
static void volume_along_z(const float *f, int m, int w, double ortho_height, vrc_volume **v, vrc_camera **cam)
{
    const double eye[3] = { 0.0, 0.0, -100.0 }, target[3] = { 0.0, 0.0, 0.0 }, up[3] = { 0.0, 1.0, 0.0 };
    vrc_volume_desc desc = VRC_VOLUME_DESC_INIT;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    desc.voxel_type = VRC_VOXEL_F32;
    desc.dims[0] = desc.dims[1] = desc.dims[2] = m;
    desc.window[1] = 1.0;
    REQUIRE_OK(vrc_volume_create(v, f, (size_t)m * m * m * sizeof *f, &desc));
    co.projection = VRC_PROJECTION_ORTHOGRAPHIC;
    co.width = co.height = w;
    co.ortho_height = ortho_height;
    REQUIRE_OK(vrc_camera_look_at(cam, eye, target, up, &co));
}

/* A ramp along z, 0.25 .. 0.75, seen orthographically along +z: the first
 * sample's density tells where it lies, so each pixel's jitter offset is
 * read back through vrc_cache_read_ray16 and compared with
 * vrc_jitter_fraction. Builds on 1 and 2 threads agree; seeds differ. */
static void test_jitter_offsets(void)
{
    enum { M = 32, W = 24 };
    static float f[M * M * M];
    vrc_volume *v = NULL;
    vrc_camera *cam = NULL;
    vrc_cache *c1 = NULL, *c2 = NULL, *c3 = NULL;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    int i, x, y, bad = 0;
    double mean = 0.0;
    for (i = 0; i < M * M * M; i++) f[i] = (float)(0.25 + 0.5 * (double)(i / (M * M)) / (M - 1));
    volume_along_z(f, M, W, 20.0, &v, &cam);
    bo.density_bits = 16;
    bo.flags = VRC_BUILD_JITTER;
    bo.jitter_seed = 12345u;
    bo.threads = 1;
    REQUIRE_OK(vrc_cache_build(&c1, v, cam, &bo));
    bo.threads = 2;
    REQUIRE_OK(vrc_cache_build(&c2, v, cam, &bo));
    bo.jitter_seed = 12346u;
    REQUIRE_OK(vrc_cache_build(&c3, v, cam, &bo));
    CHECK(vrc_cache_jitter_seed(c1) == 12345u && vrc_cache_jitter_seed(c3) == 12346u);
    for (y = 0; y < W; y++)
        for (x = 0; x < W; x++) {
            uint32_t idx[64], idx2[64];
            uint16_t d[64], d2[64], d3[64];
            size_t n = 0, n2 = 0, n3 = 0;
            double u = vrc_jitter_fraction(12345u, x, y), expect;
            CHECK(u >= 0.0 && u < 1.0);
            mean += u;
            CHECK_OK(vrc_cache_read_ray16(c1, x, y, idx, d, NULL, 64, &n));
            CHECK_OK(vrc_cache_read_ray16(c2, x, y, idx2, d2, NULL, 64, &n2));
            CHECK_OK(vrc_cache_read_ray16(c3, x, y, NULL, d3, NULL, 64, &n3));
            /* the box spans M - 1 steps: M samples, one fewer once the first moves off the entry */
            CHECK(n == (u > 0.0 ? (size_t)M - 1 : (size_t)M));
            CHECK(n == n2 && memcmp(d, d2, n * sizeof d[0]) == 0 && memcmp(idx, idx2, n * sizeof idx[0]) == 0);
            if (n == 0 || idx[0] != 0) {
                bad++;
                continue;
            }
            expect = (0.25 + 0.5 * u / (M - 1)) * 65535.0;
            if (fabs((double)d[0] - expect) > 2.0) bad++;
            if (n3 > 0 && d3[0] == d[0] && fabs(vrc_jitter_fraction(12346u, x, y) - u) > 1e-3) bad++;
        }
    CHECK(bad == 0);
    mean /= (double)(W * W);
    CHECK(mean > 0.4 && mean < 0.6); /* spread over [0, 1) */
    vrc_cache_free(c1);
    vrc_cache_free(c2);
    vrc_cache_free(c3);
    vrc_camera_free(cam);
    vrc_volume_free(v);
}

/* The jitter seed survives a save and a load (PLAIN and PACKED, lazy too),
 * the loaded cache composites the same image; a cache without jitter
 * loads with seed 0. Build options of version 2 leave the seed alone. */
static void test_jitter_file(void)
{
    vrc_volume *v = make_shells(VRC_VOXEL_U8);
    vrc_camera *cam = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_tf *tf = make_tf(1);
    vrc_build_options v2;
    const char *path = "test_preint_jitter.vrcc";
    int k;
    co.width = co.height = 24;
    REQUIRE_OK(vrc_camera_orbit(&cam, v, 40.0, 10.0, 1.0, &co));
    for (k = 0; k < 4; k++) {
        vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
        vrc_composite_options opt = VRC_COMPOSITE_OPTIONS_INIT;
        vrc_cache *c = NULL, *back = NULL;
        vrc_cache_stats st = VRC_CACHE_STATS_INIT;
        vrc_image *a = NULL, *b = NULL;
        bo.encoding = k & 1 ? VRC_ENCODING_PACKED : VRC_ENCODING_PLAIN;
        bo.flags = (k & 2 ? VRC_BUILD_LAZY_SHADING : 0) | (k < 3 ? VRC_BUILD_JITTER : 0);
        bo.jitter_seed = 99u;
        REQUIRE_OK(vrc_cache_build(&c, v, cam, &bo));
        CHECK_OK(vrc_cache_save(c, path, NULL));
        CHECK_OK(vrc_cache_load(&back, path, NULL));
        if (!back) continue;
        CHECK_OK(vrc_cache_get_stats(&st, back));
        CHECK(((st.flags & VRC_BUILD_JITTER) != 0) == (k < 3));
        CHECK(vrc_cache_jitter_seed(back) == (k < 3 ? 99u : 0u));
        REQUIRE_OK(vrc_image_create(&a, 24, 24));
        REQUIRE_OK(vrc_image_create(&b, 24, 24));
        opt.flags = VRC_COMPOSITE_PRE_INTEGRATED;
        CHECK_OK(vrc_composite(a, c, tf, &opt));
        CHECK_OK(vrc_composite(b, back, tf, &opt));
        CHECK(check_images_equal(a, b));
        CHECK_OK(vrc_render_direct(b, v, cam, tf, &bo, &opt));
        CHECK(check_images_equal(a, b));
        vrc_image_free(a);
        vrc_image_free(b);
        vrc_cache_free(c);
        vrc_cache_free(back);
    }
    remove(path);
    memset(&v2, 0xAB, sizeof v2);
    CHECK_OK(vrc_build_options_init(&v2, 2));
    CHECK(v2.version == 2 && v2.jitter_seed == 0xABABABABu && v2.reserved3 == 0xABABABABu);
    vrc_tf_free(tf);
    vrc_camera_free(cam);
    vrc_volume_free(v);
}

/* What pre-integration refuses, with VRC_EUNSUPPORTED and a message. */
static void test_refusals(void)
{
    vrc_volume *v = make_shells(VRC_VOXEL_U8);
    vrc_camera *cam = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_tf *tf = make_tf(1), *tf2 = make_tf(0);
    vrc_cache *c = NULL;
    vrc_image *img = NULL;
    vrc_composite_state *state = NULL;
    vrc_composite_options opt = VRC_COMPOSITE_OPTIONS_INIT;
    float depth[16 * 16];
    co.width = co.height = 16;
    REQUIRE_OK(vrc_camera_orbit(&cam, v, 40.0, 10.0, 1.0, &co));
    REQUIRE_OK(vrc_cache_build(&c, v, cam, NULL));
    REQUIRE_OK(vrc_image_create(&img, 16, 16));
    opt.flags = VRC_COMPOSITE_PRE_INTEGRATED;
    opt.tf2 = tf2;
    opt.mix = VRC_MIX_INTERMIX_SUM;
    CHECK_RC(vrc_composite(img, c, tf, &opt), VRC_EUNSUPPORTED);
    CHECK(strstr(vrc_error_message(), "PRE_INTEGRATED") != NULL);
    CHECK_RC(vrc_render_direct(img, v, cam, tf, NULL, &opt), VRC_EUNSUPPORTED);
    opt.tf2 = NULL;
    opt.mix = VRC_MIX_NONE;
    opt.depth_out = depth;
    opt.depth_convention = VRC_DEPTH_DISTANCE;
    CHECK_RC(vrc_composite(img, c, tf, &opt), VRC_EUNSUPPORTED);
    opt.depth_out = NULL;
    CHECK_RC(vrc_composite_state_create(&state, c, &opt), VRC_EUNSUPPORTED);
    CHECK(state == NULL);
    CHECK_RC(vrc_composite_coarse(img, c, tf, 4, &opt), VRC_EUNSUPPORTED);
    CHECK_RC(vrc_composite_refine(img, c, tf, 4, &opt), VRC_EUNSUPPORTED);
    {
        uint64_t n = 0;
        CHECK_RC(vrc_composite_count_samples(&n, c, tf, &opt), VRC_EUNSUPPORTED);
    }
    opt.flags = 0x80u;
    CHECK_RC(vrc_composite(img, c, tf, &opt), VRC_EINVAL);
    opt.flags = VRC_COMPOSITE_PRE_INTEGRATED;
    CHECK_OK(vrc_composite(img, c, tf, &opt));
    vrc_image_free(img);
    vrc_cache_free(c);
    vrc_tf_free(tf);
    vrc_tf_free(tf2);
    vrc_camera_free(cam);
    vrc_volume_free(v);
}

/* A ray whose stored samples all lie at one level the TF makes
 * transparent, after air: its only visible pairs run from the air level
 * into that level, across a band no sample lies in. Air for z < 10, 0.8
 * beyond, seen orthographically along +z (the samples at the voxels'
 * centres, so every stored one is at 0.8): a composite may pass such a ray
 * only by the levels of its pairs, the air level among them, not by its
 * samples' range. Equals the direct render at 8 and 16 bits, on the SSE2
 * and the scalar step, and is not the background. */
static void test_air_front_ray(void)
{
    enum { M = 24, W = 16 };
    static float f[M * M * M];
    const float op[] = { 0.0f, 0.0f, 0.3f, 0.0f, 0.3f, 0.8f, 0.4f, 0.8f, 0.4f, 0.0f, 1.0f, 0.0f };
    vrc_volume *v = NULL;
    vrc_camera *cam = NULL;
    vrc_tf *tf = NULL;
    int i, b, scalar;
    for (i = 0; i < M * M * M; i++) f[i] = i / (M * M) < 10 ? 0.0f : 0.8f;
    volume_along_z(f, M, W, 16.0, &v, &cam);
    REQUIRE_OK(vrc_tf_from_points(&tf, NULL, 0, op, 6, 256));
    for (b = 0; b < 2; b++) {
        vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
        vrc_composite_options opt = VRC_COMPOSITE_OPTIONS_INIT;
        vrc_cache *cache = NULL;
        vrc_image *a = NULL, *d = NULL;
        uint16_t dens[64];
        size_t n = 0;
        bo.density_bits = b ? 16 : 8;
        bo.air_threshold = 0.05;
        REQUIRE_OK(vrc_cache_build(&cache, v, cam, &bo));
        /* the premise: the middle ray's stored samples are all at 0.8 */
        CHECK_OK(vrc_cache_read_ray16(cache, W / 2, W / 2, NULL, dens, NULL, 64, &n));
        CHECK(n == (size_t)M - 10);
        for (i = 0; i < (int)n; i++) CHECK(dens[i] == dens[0]);
        REQUIRE_OK(vrc_image_create(&a, W, W));
        REQUIRE_OK(vrc_image_create(&d, W, W));
        opt.flags = VRC_COMPOSITE_PRE_INTEGRATED;
        CHECK_OK(vrc_render_direct(d, v, cam, tf, &bo, &opt));
        CHECK(vrc_image_data_const(d)[4 * (W / 2 * W + W / 2) + 3] > 0.05f);
        for (scalar = 0; scalar < 2; scalar++) {
            if (scalar) setenv("VRC_SCALAR", "1", 1);
            CHECK_OK(vrc_composite(a, cache, tf, &opt));
            unsetenv("VRC_SCALAR");
            CHECK(check_images_equal(a, d));
        }
        vrc_image_free(a);
        vrc_image_free(d);
        vrc_cache_free(cache);
    }
    vrc_tf_free(tf);
    vrc_camera_free(cam);
    vrc_volume_free(v);
}

int main(void)
{
    test_contract();
    test_jitter_offsets();
    test_jitter_file();
    test_refusals();
    test_air_front_ray();
    return check_report("test_preint");
}
