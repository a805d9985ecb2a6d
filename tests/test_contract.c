/* tests/test_contract.c - the correctness contract:
 * composite(build(volume)) == render_direct(volume), bit for bit, over
 * many TFs, views, projections, voxel types, spacings, image sizes, steps,
 * storage kinds; at every density depth (8, 12, 16 bits) for every storage
 * x encoding x lazy shading; and the same images for any thread count and
 * tiling, and from the SSE2 and the scalar composite loops (VRC_SCALAR). */
#define _POSIX_C_SOURCE 200112L /* setenv */
#include "check.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { N_TF = 12 };

/* TF i: 0 transparent, 1 opaque, 2 narrow spike, 3+ random points. */
static vrc_tf *make_tf(int i)
{
    vrc_tf *tf = NULL;
    float color[4 * 6], opacity[2 * 8];
    size_t nc = 0, no = 0, k;
    if (i == 0) {
        float op[] = { 0.0f, 0.0f, 1.0f, 0.0f };
        REQUIRE_OK(vrc_tf_from_points(&tf, NULL, 0, op, 2, 256));
        return tf;
    }
    if (i == 1) {
        float col[] = { 0.0f, 1.0f, 0.5f, 0.2f, 1.0f, 0.2f, 0.6f, 1.0f };
        REQUIRE_OK(vrc_tf_from_points(&tf, col, 2, NULL, 0, 256));
        return tf;
    }
    if (i == 2) {
        float op[] = { 0.0f, 0.0f, 0.40f, 0.0f, 0.41f, 0.9f, 0.42f, 0.0f, 1.0f, 0.0f };
        REQUIRE_OK(vrc_tf_from_points(&tf, NULL, 0, op, 5, 256));
        return tf;
    }
    nc = 2 + (size_t)(check_rand() * 4);
    no = 2 + (size_t)(check_rand() * 6);
    for (k = 0; k < nc; k++) {
        color[4 * k] = (float)k / (float)(nc - 1);
        color[4 * k + 1] = (float)check_rand();
        color[4 * k + 2] = (float)check_rand();
        color[4 * k + 3] = (float)check_rand();
    }
    for (k = 0; k < no; k++) {
        opacity[2 * k] = (float)k / (float)(no - 1);
        opacity[2 * k + 1] = (float)(check_rand() * check_rand());
    }
    /* odd entry counts exercise the density -> entry mapping */
    REQUIRE_OK(vrc_tf_from_points(&tf, color, nc, opacity, no, (i % 3 == 0) ? 256 : 97 + (size_t)i));
    return tf;
}

static int images_equal(const vrc_image *a, const vrc_image *b)
{
    size_t n = (size_t)vrc_image_width(a) * (size_t)vrc_image_height(a) * 4;
    return vrc_image_width(a) == vrc_image_width(b) && vrc_image_height(a) == vrc_image_height(b) &&
           memcmp(vrc_image_data_const(a), vrc_image_data_const(b), n * sizeof(float)) == 0;
}

static double image_sum(const vrc_image *a)
{
    size_t i, n = (size_t)vrc_image_width(a) * (size_t)vrc_image_height(a) * 4;
    double s = 0;
    for (i = 0; i < n; i++) s += vrc_image_data_const(a)[i];
    return s;
}

/* An anisotropic, non-cubic volume of a given type: two blobs. */
static vrc_volume *make_aniso(uint32_t type)
{
    enum { X = 37, Y = 29, Z = 23 };
    static float f[X * Y * Z];
    static uint16_t u16[X * Y * Z];
    static uint8_t u8[X * Y * Z];
    vrc_volume_desc desc = VRC_VOLUME_DESC_INIT;
    vrc_volume *v = NULL;
    int x, y, z, i = 0;
    for (z = 0; z < Z; z++)
        for (y = 0; y < Y; y++)
            for (x = 0; x < X; x++, i++) {
                double dx = (x - 15.0) / 12, dy = (y - 14.0) / 10, dz = (z - 11.0) / 9;
                double r = sqrt(dx * dx + dy * dy + dz * dz);
                double d = r < 1 ? 0.3 + 0.6 * (1 - r) * (1 - r) : 0;
                if (x > 27 && y < 8) d = 0.8; /* a hard block in a corner */
                f[i] = (float)(d * 1000.0 - 200.0);
                u16[i] = (uint16_t)(d * 4000.0);
                u8[i] = (uint8_t)(d * 255.0);
            }
    desc.voxel_type = type;
    desc.dims[0] = X;
    desc.dims[1] = Y;
    desc.dims[2] = Z;
    desc.spacing[0] = 1.0;
    desc.spacing[1] = 1.5;
    desc.spacing[2] = 2.2;
    if (type == VRC_VOXEL_U16) {
        desc.window[0] = 0;
        desc.window[1] = 4000;
        REQUIRE_OK(vrc_volume_create(&v, u16, sizeof u16, &desc));
    } else if (type == VRC_VOXEL_F32) {
        REQUIRE_OK(vrc_volume_create(&v, f, sizeof f, &desc)); /* window from min..max */
    } else {
        desc.flags = VRC_VOLUME_BORROW;
        REQUIRE_OK(vrc_volume_create(&v, u8, sizeof u8, &desc));
    }
    return v;
}

typedef struct scenario {
    const char *name;
    vrc_volume *volume;
    double az, el, zoom;
    uint32_t projection;
    int32_t w, h;
    double step, air;
    uint32_t storage;
} scenario;

static int contract_failures_reported = 0;
static int scalar_cases = 0, scalar_equal = 0, sse2_cases = 0, sse2_equal = 0;

/* Composite again with the scalar loop forced (VRC_SCALAR) into scratch,
 * and, where the default is the loops' AVX2 build, with their SSE2 one
 * (VRC_NO_AVX2): each must give the bits the default loop gave in `got`. */
static void check_scalar_same(vrc_image *scratch, const vrc_image *got, const vrc_cache *cache, const vrc_tf *tf,
                              const vrc_composite_options *opts)
{
    const int avx2 = strcmp(vrc_composite_path(), "avx2") == 0;
    setenv("VRC_SCALAR", "1", 1);
    CHECK(strcmp(vrc_composite_path(), "scalar") == 0);
    CHECK_OK(vrc_composite(scratch, cache, tf, opts));
    unsetenv("VRC_SCALAR");
    scalar_cases++;
    if (images_equal(scratch, got)) scalar_equal++;
    else if (contract_failures_reported++ < 5)
        fprintf(stderr, "SIMD and scalar loops differ (%s)\n", vrc_composite_path());
    if (!avx2) return;
    setenv("VRC_NO_AVX2", "1", 1);
    CHECK(strcmp(vrc_composite_path(), "sse2") == 0);
    CHECK_OK(vrc_composite(scratch, cache, tf, opts));
    unsetenv("VRC_NO_AVX2");
    CHECK(strcmp(vrc_composite_path(), "avx2") == 0);
    sse2_cases++;
    if (images_equal(scratch, got)) sse2_equal++;
    else if (contract_failures_reported++ < 5) fprintf(stderr, "the loops' AVX2 and SSE2 builds differ\n");
}

static void run_scenario(const scenario *s, vrc_tf **tfs)
{
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    vrc_cache *cache = NULL;
    vrc_image *a = NULL, *b = NULL;
    vrc_cache_stats st = VRC_CACHE_STATS_INIT;
    int t, equal = 0;
    double visible = 0;

    co.projection = s->projection;
    co.width = s->w;
    co.height = s->h;
    REQUIRE_OK(vrc_camera_orbit(&cam, s->volume, s->az, s->el, s->zoom, &co));
    bo.step = s->step;
    bo.air_threshold = s->air;
    bo.storage = s->storage;
    bo.threads = 2;
    REQUIRE_OK(vrc_cache_build(&cache, s->volume, cam, &bo));
    REQUIRE_OK(vrc_cache_get_stats(&st, cache));
    CHECK(st.samples > 0);
    REQUIRE_OK(vrc_image_create(&a, s->w, s->h));
    REQUIRE_OK(vrc_image_create(&b, s->w, s->h));
    for (t = 0; t < N_TF; t++) {
        opts.threads = 1 + t % 3;
        if (t == 5) opts.termination = 1.0; /* no early termination */
        else if (t == 6) opts.termination = 0.5;
        else opts.termination = 0.0;
        if (t == 7) { opts.background[0] = 0.1f; opts.background[1] = 0.2f; opts.background[2] = 0.3f; opts.background[3] = 1.0f; }
        else memset(opts.background, 0, sizeof opts.background);
        CHECK_OK(vrc_composite(a, cache, tfs[t], &opts));
        CHECK_OK(vrc_render_direct(b, s->volume, cam, tfs[t], &bo, &opts));
        if (images_equal(a, b)) equal++;
        else if (contract_failures_reported++ < 5)
            fprintf(stderr, "contract broken: %s, tf %d\n", s->name, t);
        check_scalar_same(b, a, cache, tfs[t], &opts);
        if (t > 0) visible += image_sum(a);
    }
    CHECK(equal == N_TF);
    CHECK(visible > 0); /* the scenario shows something: the test can fail */
    printf("%-34s %6llu samples  %5.2f B/sample  %d/%d TFs equal\n", s->name,
           (unsigned long long)st.samples, st.bytes_per_sample, equal, N_TF);
    vrc_image_free(a);
    vrc_image_free(b);
    vrc_cache_free(cache);
    vrc_camera_free(cam);
}

/* The contract at one density depth for every storage x encoding x lazy
 * shading, with one TF, two mixed (post and intermixed) and early
 * termination off; a lazy cache composited twice (shading, then shaded).
 * Every PACKED image also equals the PLAIN one, and both read back the
 * same densities at the cache's depth. */
static void run_depth_matrix(vrc_volume *vol, const char *name, uint32_t bits, vrc_tf **tfs)
{
    static const uint32_t storages[3] = { VRC_STORAGE_PRESHADE, VRC_STORAGE_REFLECTION_CUBE, VRC_STORAGE_NONE };
    enum { W = 41, H = 35 };
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    vrc_image *a = NULL, *b = NULL, *plain = NULL;
    int si, enc, lazy, t, cases = 0, equal = 0;
    co.width = W;
    co.height = H;
    REQUIRE_OK(vrc_camera_orbit(&cam, vol, 35, 25, 1.2, &co));
    REQUIRE_OK(vrc_image_create(&a, W, H));
    REQUIRE_OK(vrc_image_create(&b, W, H));
    REQUIRE_OK(vrc_image_create(&plain, W, H));
    for (si = 0; si < 3; si++)
        for (lazy = 0; lazy <= (storages[si] != VRC_STORAGE_NONE); lazy++)
            for (t = 0; t < 4; t++)
                for (enc = VRC_ENCODING_PLAIN; enc <= VRC_ENCODING_PACKED; enc++) {
                    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
                    vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
                    vrc_cache_stats st = VRC_CACHE_STATS_INIT;
                    vrc_cache *cache = NULL;
                    int pass, ok = 1;
                    bo.density_bits = bits;
                    bo.storage = storages[si];
                    bo.encoding = (uint32_t)enc;
                    bo.flags = lazy ? VRC_BUILD_LAZY_SHADING : 0;
                    bo.air_threshold = t == 3 ? 0.1 : 0.0;
                    bo.threads = 2;
                    if (t == 1) { opts.mix = VRC_MIX_POST; opts.tf2 = tfs[2]; }
                    if (t == 2) { opts.mix = VRC_MIX_INTERMIX_SUM; opts.tf2 = tfs[8]; opts.termination = 1.0; }
                    REQUIRE_OK(vrc_cache_build(&cache, vol, cam, &bo));
                    CHECK_OK(vrc_cache_get_stats(&st, cache));
                    CHECK(st.density_bits == bits);
                    CHECK_OK(vrc_render_direct(b, vol, cam, tfs[4 + t], &bo, &opts));
                    for (pass = 0; pass < 1 + lazy; pass++) {
                        CHECK_OK(vrc_composite(a, cache, tfs[4 + t], &opts));
                        ok = ok && images_equal(a, b);
                    }
                    check_scalar_same(b, a, cache, tfs[4 + t], &opts);
                    if (enc == VRC_ENCODING_PLAIN) memcpy(vrc_image_data(plain), vrc_image_data_const(a), sizeof(float) * 4 * W * H);
                    else ok = ok && images_equal(a, plain);
                    CHECK(image_sum(a) > 0); /* something shows: the comparison can fail */
                    cases++;
                    if (ok) equal++;
                    else if (contract_failures_reported++ < 5)
                        fprintf(stderr, "contract broken: %s %u bits, storage %u, encoding %d, lazy %d, tf %d\n",
                                name, (unsigned)bits, (unsigned)storages[si], enc, lazy, 4 + t);
                    vrc_cache_free(cache);
                }
    CHECK(equal == cases);
    printf("%-22s %2u bits: %d/%d storage x encoding x lazy x TF cases equal\n", name, (unsigned)bits, equal, cases);
    vrc_image_free(a);
    vrc_image_free(b);
    vrc_image_free(plain);
    vrc_camera_free(cam);
}

/* The same images whatever the threads of build and composite, and when
 * composited tile by tile into one image. */
static void check_determinism(vrc_volume *vol, vrc_tf *tf)
{
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    vrc_cache *ref = NULL;
    vrc_image *want = NULL, *got = NULL;
    int threads, tile;

    co.width = 75;
    co.height = 61;
    REQUIRE_OK(vrc_camera_orbit(&cam, vol, 33, 21, 1.1, &co));
    bo.threads = 1;
    REQUIRE_OK(vrc_cache_build(&ref, vol, cam, &bo));
    REQUIRE_OK(vrc_image_create(&want, 75, 61));
    REQUIRE_OK(vrc_image_create(&got, 75, 61));
    opts.threads = 1;
    REQUIRE_OK(vrc_composite(want, ref, tf, &opts));

    for (threads = 2; threads <= 7; threads += 5) {
        vrc_cache *c = NULL;
        bo.threads = threads;
        REQUIRE_OK(vrc_cache_build(&c, vol, cam, &bo));
        opts.threads = threads;
        CHECK_OK(vrc_composite(got, c, tf, &opts));
        CHECK(images_equal(want, got));
        vrc_cache_free(c);
    }
    /* tiles of odd sizes, stitched */
    for (tile = 7; tile <= 32; tile += 25) {
        int32_t x, y;
        vrc_image_clear(got, NULL);
        for (y = 0; y < 61; y += tile)
            for (x = 0; x < 75; x += tile) {
                opts.rect[0] = x;
                opts.rect[1] = y;
                opts.rect[2] = x + tile > 75 ? 75 - x : tile;
                opts.rect[3] = y + tile > 61 ? 61 - y : tile;
                opts.threads = 1;
                CHECK_OK(vrc_composite(got, ref, tf, &opts));
            }
        CHECK(images_equal(want, got));
    }
    /* direct rendering: also independent of threads */
    memset(opts.rect, 0, sizeof opts.rect);
    opts.threads = 3;
    CHECK_OK(vrc_render_direct(got, vol, cam, tf, &bo, &opts));
    CHECK(images_equal(want, got));
    vrc_image_free(want);
    vrc_image_free(got);
    vrc_cache_free(ref);
    vrc_camera_free(cam);
}

int main(void)
{
    vrc_tf *tfs[N_TF];
    vrc_volume *sl = NULL, *ml = NULL, *tissue = NULL, *a8, *a16, *a32;
    int i;
    for (i = 0; i < N_TF; i++) tfs[i] = make_tf(i);
    REQUIRE_OK(vrc_volume_create_phantom(&sl, VRC_PHANTOM_SHEPP_LOGAN, 40, VRC_VOXEL_U8));
    REQUIRE_OK(vrc_volume_create_phantom(&ml, VRC_PHANTOM_MARSCHNER_LOBB, 41, VRC_VOXEL_F32));
    REQUIRE_OK(vrc_volume_create_phantom(&tissue, VRC_PHANTOM_TISSUE, 36, VRC_VOXEL_U16));
    a8 = make_aniso(VRC_VOXEL_U8);
    a16 = make_aniso(VRC_VOXEL_U16);
    a32 = make_aniso(VRC_VOXEL_F32);
    {
        const scenario list[] = {
            { "shepp-logan u8 persp", sl, 0, 0, 1, VRC_PROJECTION_PERSPECTIVE, 64, 64, 1, 0, 0 },
            { "shepp-logan u8 ortho 30/40", sl, 30, 40, 1.2, VRC_PROJECTION_ORTHOGRAPHIC, 57, 43, 1, 0, 0 },
            { "shepp-logan u8 step 0.5 air .2", sl, 200, -30, 1.5, VRC_PROJECTION_PERSPECTIVE, 49, 66, 0.5, 0.2, 0 },
            { "shepp-logan NONE storage", sl, 90, 10, 1, VRC_PROJECTION_PERSPECTIVE, 48, 48, 1, 0, VRC_STORAGE_NONE },
            { "marschner-lobb f32 persp", ml, 45, 30, 1, VRC_PROJECTION_PERSPECTIVE, 61, 47, 1, 0, 0 },
            { "marschner-lobb f32 step 1.7", ml, 10, 80, 0.9, VRC_PROJECTION_ORTHOGRAPHIC, 40, 40, 1.7, 0.05, 0 },
            { "tissue u16 persp", tissue, 120, 15, 1.3, VRC_PROJECTION_PERSPECTIVE, 50, 38, 1, 0, 0 },
            { "aniso u8 borrowed", a8, 15, 25, 1, VRC_PROJECTION_PERSPECTIVE, 53, 41, 1, 0, 0 },
            { "aniso u16 ortho", a16, 250, -60, 1, VRC_PROJECTION_ORTHOGRAPHIC, 45, 59, 0.75, 0, 0 },
            { "aniso f32 persp NONE", a32, 300, 5, 1.4, VRC_PROJECTION_PERSPECTIVE, 39, 39, 1, 0, VRC_STORAGE_NONE },
            { "aniso f32 inside-ish zoom 4", a32, 60, 20, 4, VRC_PROJECTION_PERSPECTIVE, 33, 31, 1, 0, 0 },
        };
        for (i = 0; i < (int)(sizeof list / sizeof list[0]); i++) run_scenario(&list[i], tfs);
    }
    {
        static const uint32_t depths[3] = { 8, 12, 16 };
        for (i = 0; i < 3; i++) {
            run_depth_matrix(a16, "aniso u16 0..4000", depths[i], tfs);
            run_depth_matrix(ml, "marschner-lobb f32", depths[i], tfs);
        }
    }
    check_determinism(sl, tfs[4]);
    check_determinism(a32, tfs[9]);
    /* the comparisons above were of two different loops */
#if defined(__SSE2__)
    CHECK(strcmp(vrc_composite_path(), "sse2") == 0 || strcmp(vrc_composite_path(), "avx2") == 0);
#endif
    CHECK(scalar_cases > 100 && scalar_equal == scalar_cases);
    printf("SIMD and scalar composite loops: %d/%d cases equal (default loop: %s)\n", scalar_equal, scalar_cases,
           vrc_composite_path());
    if (strcmp(vrc_composite_path(), "avx2") == 0) {
        CHECK(sse2_cases == scalar_cases && sse2_equal == sse2_cases);
        printf("the loops' AVX2 and SSE2 builds: %d/%d cases equal\n", sse2_equal, sse2_cases);
    } else {
        printf("the loops' AVX2 build: not on this CPU or build (%s)\n", vrc_composite_path());
    }
    for (i = 0; i < N_TF; i++) vrc_tf_free(tfs[i]);
    vrc_volume_free(sl);
    vrc_volume_free(ml);
    vrc_volume_free(tissue);
    vrc_volume_free(a8);
    vrc_volume_free(a16);
    vrc_volume_free(a32);
    return check_report("test_contract");
}
