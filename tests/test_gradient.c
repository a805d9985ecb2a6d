/* tests/test_gradient.c - gradient magnitude in the cache, gradient
 * opacity and 2D TFs (vrc/gradient.h), through the public API:
 * - the contract, composite == vrc_render_direct bit for bit, with gradient
 *   opacity and with a 2D TF, for every storage x encoding x lazy x density
 *   depth, at 1 and 2 threads (and the same image at both);
 * - the stored magnitude is the world gradient's length: on a linear ramp
 *   with anisotropic spacing and an oblique orientation it is the known
 *   slope, whatever the spacing and rotation;
 * - cache files carry the magnitudes (saved, loaded, read back, composited);
 * - a Slicer .vp with a gradient opacity function renders differently from
 *   the same file with a flat one: the ball's rim keeps its opacity, its
 *   homogeneous interior fades;
 * - 2D TF JSON files and widgets, and the errors of bad input. */
#include "check.h"

#include <math.h>
#include <stdio.h>
#include <unistd.h>

enum { W = 44, H = 38, N = 40 };
#define BALL_R 13.0
#define BALL_D 0.6

static int images_equal(const vrc_image *a, const vrc_image *b)
{
    size_t n = (size_t)vrc_image_width(a) * (size_t)vrc_image_height(a) * 4;
    return memcmp(vrc_image_data_const(a), vrc_image_data_const(b), n * sizeof(float)) == 0;
}

static double image_sum(const vrc_image *a)
{
    size_t i, n = (size_t)vrc_image_width(a) * (size_t)vrc_image_height(a) * 4;
    double s = 0;
    for (i = 0; i < n; i++) s += vrc_image_data_const(a)[i];
    return s;
}

/* The ball phantom: density BALL_D inside radius BALL_R (voxels) of the
 * centre, 0 outside, a linear edge one voxel wide either side; a small
 * bump inside so the interior is not all one level. u8 (window 0..255) or
 * u16 (window 0..4095). */
static vrc_volume *make_ball(uint32_t type, int bumps)
{
    static uint8_t u8[N * N * N];
    static uint16_t u16[N * N * N];
    vrc_volume_desc desc = VRC_VOLUME_DESC_INIT;
    vrc_volume *v = NULL;
    int x, y, z, i = 0;
    for (z = 0; z < N; z++)
        for (y = 0; y < N; y++)
            for (x = 0; x < N; x++, i++) {
                double dx = x - 19.5, dy = y - 19.5, dz = z - 19.5, r = sqrt(dx * dx + dy * dy + dz * dz);
                double t = BALL_R + 1.0 - r, d;
                d = t <= 0 ? 0 : t >= 2 ? BALL_D : BALL_D * t / 2;
                if (bumps && r < 5) d += 0.2 * (5 - r) / 5; /* a soft inner blob */
                u8[i] = (uint8_t)(d * 255 + 0.5);
                u16[i] = (uint16_t)(d * 4095 + 0.5);
            }
    desc.voxel_type = type;
    desc.dims[0] = desc.dims[1] = desc.dims[2] = N;
    desc.spacing[0] = 1.0;
    desc.spacing[1] = 1.25;
    desc.spacing[2] = 0.8;
    if (type == VRC_VOXEL_U16) {
        desc.window[0] = 0;
        desc.window[1] = 4095;
        REQUIRE_OK(vrc_volume_create(&v, u16, sizeof u16, &desc));
    } else {
        REQUIRE_OK(vrc_volume_create(&v, u8, sizeof u8, &desc));
    }
    return v;
}

/* A TF in voxel values of a window w: soft tissue above 0.1 of it, the
 * blob brighter; opacity per unit length moderate. */
static vrc_tf *make_tf(double window_hi, int with_gop)
{
    float col[] = { 0.0f, 0.9f, 0.6f, 0.4f, 0.5f, 0.8f, 0.8f, 0.9f, 1.0f, 1.0f, 1.0f, 0.6f };
    float op[] = { 0.0f, 0.0f, 0.1f, 0.0f, 0.12f, 0.15f, 0.7f, 0.3f, 1.0f, 0.5f };
    /* in voxel values per world unit: 0 at rest, full at a boundary */
    float gop[6];
    double range[2];
    vrc_tf *rel = NULL, *tf = NULL, *out = NULL;
    REQUIRE_OK(vrc_tf_from_points(&rel, col, 3, op, 5, 256));
    range[0] = 0;
    range[1] = window_hi;
    REQUIRE_OK(vrc_tf_with_domain(&tf, rel, VRC_TF_DOMAIN_VOXEL, range));
    vrc_tf_free(rel);
    if (!with_gop) return tf;
    gop[0] = 0.0f;
    gop[1] = 0.05f;
    gop[2] = (float)(0.08 * window_hi);
    gop[3] = 1.0f;
    gop[4] = (float)(0.3 * window_hi);
    gop[5] = 0.7f;
    REQUIRE_OK(vrc_tf_with_gradient_opacity(&out, tf, gop, 3));
    vrc_tf_free(tf);
    return out;
}

/* A 2D TF: a boundary triangle over the ball's edge and a rectangle over
 * the blob's interior. Voxel domain over the window. */
static vrc_tf2d *make_tf2d(double window_hi)
{
    vrc_tf2d_axes ax;
    vrc_tf2d_widget w[2];
    vrc_tf2d *tf = NULL;
    memset(&ax, 0, sizeof ax);
    memset(w, 0, sizeof w);
    ax.domain = VRC_TF_DOMAIN_VOXEL;
    ax.density_range[0] = 0;
    ax.density_range[1] = window_hi;
    ax.magnitude_max = 0.5 * window_hi;
    w[0].kind = VRC_TF2D_TRIANGLE;
    w[0].density[0] = 0.3 * window_hi;
    w[0].density[1] = 0.4 * window_hi;
    w[0].magnitude[0] = 0.02 * window_hi;
    w[0].magnitude[1] = 0.4 * window_hi;
    w[0].rgba[0] = 1.0f;
    w[0].rgba[1] = 0.8f;
    w[0].rgba[2] = 0.5f;
    w[0].rgba[3] = 0.6f;
    w[0].falloff = 0.5f;
    w[1].kind = VRC_TF2D_RECTANGLE;
    w[1].density[0] = 0.62 * window_hi;
    w[1].density[1] = 0.85 * window_hi;
    w[1].magnitude[0] = 0.0;
    w[1].magnitude[1] = 0.1 * window_hi;
    w[1].rgba[0] = 0.3f;
    w[1].rgba[1] = 0.5f;
    w[1].rgba[2] = 1.0f;
    w[1].rgba[3] = 0.4f;
    w[1].falloff = 0.3f;
    REQUIRE_OK(vrc_tf2d_from_widgets(&tf, &ax, w, 2));
    return tf;
}

static int contract_reported = 0;

/* Every storage x encoding x lazy at one depth and thread count, with the
 * gradient-opacity TF and the 2D TF: composite == direct; lazy caches
 * composited twice (shading, then shaded); PACKED == PLAIN. */
static void run_matrix(vrc_volume *vol, uint32_t bits, int threads, const vrc_tf *tf_gop, const vrc_tf *tf_plain,
                       const vrc_tf2d *tf2d, int *cases, int *equal)
{
    static const uint32_t storages[3] = { VRC_STORAGE_PRESHADE, VRC_STORAGE_REFLECTION_CUBE, VRC_STORAGE_NONE };
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    vrc_image *a = NULL, *b = NULL, *plain[2] = { NULL, NULL }, *one = NULL;
    int si, enc, lazy, mode;
    co.width = W;
    co.height = H;
    REQUIRE_OK(vrc_camera_orbit(&cam, vol, 30, 20, 1.1, &co));
    REQUIRE_OK(vrc_image_create(&a, W, H));
    REQUIRE_OK(vrc_image_create(&b, W, H));
    REQUIRE_OK(vrc_image_create(&one, W, H));
    REQUIRE_OK(vrc_image_create(&plain[0], W, H));
    REQUIRE_OK(vrc_image_create(&plain[1], W, H));
    for (si = 0; si < 3; si++)
        for (lazy = 0; lazy <= (storages[si] != VRC_STORAGE_NONE); lazy++)
            for (enc = VRC_ENCODING_PLAIN; enc <= VRC_ENCODING_PACKED; enc++) {
                vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
                vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
                vrc_cache *cache = NULL;
                bo.density_bits = bits;
                bo.storage = storages[si];
                bo.encoding = (uint32_t)enc;
                bo.flags = VRC_BUILD_GRADIENT_MAGNITUDE | (lazy ? VRC_BUILD_LAZY_SHADING : 0);
                bo.threads = threads;
                opts.threads = threads;
                REQUIRE_OK(vrc_cache_build(&cache, vol, cam, &bo));
                for (mode = 0; mode < 2; mode++) {
                    int pass, ok = 1;
                    if (mode == 0) CHECK_OK(vrc_render_direct(b, vol, cam, tf_gop, &bo, &opts));
                    else CHECK_OK(vrc_render_direct_tf2d(b, vol, cam, tf2d, &bo, &opts));
                    for (pass = 0; pass < 1 + lazy; pass++) {
                        if (mode == 0) CHECK_OK(vrc_composite(a, cache, tf_gop, &opts));
                        else CHECK_OK(vrc_composite_tf2d(a, cache, tf2d, &opts));
                        ok = ok && images_equal(a, b);
                    }
                    if (enc == VRC_ENCODING_PLAIN) memcpy(vrc_image_data(plain[mode]), vrc_image_data_const(a), sizeof(float) * 4 * W * H);
                    else ok = ok && images_equal(a, plain[mode]);
                    CHECK(image_sum(a) > 1.0); /* something shows: the comparison can fail */
                    if (mode == 0) {
                        /* gradient opacity changes the image: the test sees it applied */
                        CHECK_OK(vrc_composite(one, cache, tf_plain, &opts));
                        CHECK(!images_equal(a, one));
                    }
                    (*cases)++;
                    if (ok) (*equal)++;
                    else if (contract_reported++ < 5)
                        fprintf(stderr, "contract broken: %u bits, %d threads, storage %u, encoding %d, lazy %d, %s\n",
                                (unsigned)bits, threads, (unsigned)storages[si], enc, lazy,
                                mode ? "2D TF" : "gradient opacity");
                }
                vrc_cache_free(cache);
            }
    vrc_image_free(a);
    vrc_image_free(b);
    vrc_image_free(one);
    vrc_image_free(plain[0]);
    vrc_image_free(plain[1]);
    vrc_camera_free(cam);
}

static void test_contract(void)
{
    static const uint32_t depths[3] = { 8, 12, 16 };
    vrc_volume *v8 = make_ball(VRC_VOXEL_U8, 1), *v16 = make_ball(VRC_VOXEL_U16, 1);
    vrc_tf *g8 = make_tf(255, 1), *p8 = make_tf(255, 0), *g16 = make_tf(4095, 1), *p16 = make_tf(4095, 0);
    vrc_tf2d *t8 = make_tf2d(255), *t16 = make_tf2d(4095);
    int d, threads, cases = 0, equal = 0;
    for (threads = 1; threads <= 2; threads++) {
        run_matrix(v8, 8, threads, g8, p8, t8, &cases, &equal);
        for (d = 0; d < 3; d++) run_matrix(v16, depths[d], threads, g16, p16, t16, &cases, &equal);
    }
    CHECK(cases == 2 * 4 * 10 * 2 && equal == cases);
    printf("contract: %d/%d storage x encoding x lazy x depth x threads x (gradient opacity, 2D TF) cases equal\n",
           equal, cases);
    vrc_tf_free(g8);
    vrc_tf_free(p8);
    vrc_tf_free(g16);
    vrc_tf_free(p16);
    vrc_tf2d_free(t8);
    vrc_tf2d_free(t16);
    vrc_volume_free(v8);
    vrc_volume_free(v16);
}

/* The same images at 1 and 2 threads, for both classifications. */
static void test_threads(void)
{
    vrc_volume *v = make_ball(VRC_VOXEL_U16, 1);
    vrc_tf *g = make_tf(4095, 1);
    vrc_tf2d *t = make_tf2d(4095);
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    vrc_image *img[2][2];
    int th, m;
    co.width = W;
    co.height = H;
    REQUIRE_OK(vrc_camera_orbit(&cam, v, 100, -30, 1.0, &co));
    for (th = 0; th < 2; th++) {
        vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
        vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
        vrc_cache *c = NULL;
        bo.flags = VRC_BUILD_GRADIENT_MAGNITUDE;
        bo.encoding = VRC_ENCODING_PACKED;
        bo.threads = th + 1;
        opts.threads = 2 - th;
        REQUIRE_OK(vrc_cache_build(&c, v, cam, &bo));
        for (m = 0; m < 2; m++) REQUIRE_OK(vrc_image_create(&img[th][m], W, H));
        CHECK_OK(vrc_composite(img[th][0], c, g, &opts));
        CHECK_OK(vrc_composite_tf2d(img[th][1], c, t, &opts));
        vrc_cache_free(c);
    }
    CHECK(images_equal(img[0][0], img[1][0]));
    CHECK(images_equal(img[0][1], img[1][1]));
    for (th = 0; th < 2; th++)
        for (m = 0; m < 2; m++) vrc_image_free(img[th][m]);
    vrc_camera_free(cam);
    vrc_tf_free(g);
    vrc_tf2d_free(t);
    vrc_volume_free(v);
}

/* A linear ramp along a world direction: the gradient magnitude is its
 * slope whatever the spacing and orientation. Density = s * (world . u)
 * + c for a unit u, so |gradient| = s (density per world unit). */
static void test_units(void)
{
    enum { M = 24 };
    static float f[M * M * M];
    const double s = 0.02, u[3] = { 0.48, 0.6, 0.64 }; /* |u| = 1 */
    /* an oblique index-to-world matrix: rotation about z by 30 deg, spacings 0.7, 1.1, 1.6 */
    const double c30 = sqrt(3.0) / 2, s30 = 0.5, sp[3] = { 0.7, 1.1, 1.6 };
    double dir[9];
    vrc_volume_desc desc = VRC_VOLUME_DESC_INIT;
    vrc_volume_geometry geo = VRC_VOLUME_GEOMETRY_INIT;
    vrc_volume *v = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    vrc_cache *cache = NULL;
    double gmax = 0, cgmax = 0;
    int x, y, z, i = 0, a, inside = 0, right = 0;
    uint8_t codes[512];
    size_t n = 0;
    dir[0] = c30 * sp[0]; dir[1] = s30 * sp[0]; dir[2] = 0;
    dir[3] = -s30 * sp[1]; dir[4] = c30 * sp[1]; dir[5] = 0;
    dir[6] = 0; dir[7] = 0; dir[8] = sp[2];
    for (z = 0; z < M; z++)
        for (y = 0; y < M; y++)
            for (x = 0; x < M; x++, i++) {
                double w[3] = { 0, 0, 0 };
                int idx[3] = { x, y, z };
                for (a = 0; a < 3; a++) {
                    w[0] += dir[3 * a] * idx[a];
                    w[1] += dir[3 * a + 1] * idx[a];
                    w[2] += dir[3 * a + 2] * idx[a];
                }
                f[i] = (float)(0.3 + s * (w[0] * u[0] + w[1] * u[1] + w[2] * u[2]));
            }
    desc.voxel_type = VRC_VOXEL_F32;
    desc.dims[0] = desc.dims[1] = desc.dims[2] = M;
    desc.window[0] = 0;
    desc.window[1] = 1;
    REQUIRE_OK(vrc_volume_create(&v, f, sizeof f, &desc));
    memcpy(geo.directions, dir, sizeof dir);
    REQUIRE_OK(vrc_volume_set_geometry(v, &geo));
    CHECK_OK(vrc_volume_gradient_max(v, &gmax));
    /* interior voxels have exactly the slope; the clamped faces half of one axis */
    CHECK(fabs(gmax - s) < 1e-5);
    co.width = 16;
    co.height = 16;
    REQUIRE_OK(vrc_camera_orbit(&cam, v, 10, 10, 2.5, &co));
    bo.flags = VRC_BUILD_GRADIENT_MAGNITUDE;
    bo.storage = VRC_STORAGE_NONE;
    REQUIRE_OK(vrc_cache_build(&cache, v, cam, &bo));
    CHECK_OK(vrc_cache_gradient_max(cache, &cgmax));
    CHECK(cgmax == gmax);
    /* the central ray's samples away from the faces: code 255 = slope */
    CHECK_OK(vrc_cache_read_ray_gm(cache, 8, 8, NULL, NULL, NULL, codes, sizeof codes, &n));
    CHECK(n > 10);
    for (i = 3; i + 3 < (int)n; i++) {
        inside++;
        if (codes[i] >= 253) right++;
    }
    CHECK(inside > 0 && right == inside);
    vrc_cache_free(cache);
    vrc_camera_free(cam);
    vrc_volume_free(v);
}

/* Save and load: the magnitudes come back and composite the same. */
static void test_file(void)
{
    vrc_volume *v = make_ball(VRC_VOXEL_U8, 1);
    vrc_tf *g = make_tf(255, 1);
    vrc_tf2d *t = make_tf2d(255);
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    vrc_image *a = NULL, *b = NULL;
    char path[64];
    int enc, lazy;
    co.width = W;
    co.height = H;
    REQUIRE_OK(vrc_camera_orbit(&cam, v, 60, 10, 1.1, &co));
    REQUIRE_OK(vrc_image_create(&a, W, H));
    REQUIRE_OK(vrc_image_create(&b, W, H));
    snprintf(path, sizeof path, "test_gradient_%d.vrc", (int)getpid());
    for (enc = VRC_ENCODING_PLAIN; enc <= VRC_ENCODING_PACKED; enc++)
        for (lazy = 0; lazy < 2; lazy++) {
            vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
            vrc_cache_load_options lo = VRC_CACHE_LOAD_OPTIONS_INIT;
            vrc_cache *c = NULL, *back = NULL, *plain = NULL;
            vrc_cache_stats st = VRC_CACHE_STATS_INIT;
            uint8_t g1[256], g2[256];
            uint16_t d1[256], d2[256];
            size_t n1 = 0, n2 = 0;
            double m1 = 0, m2 = 0;
            bo.encoding = (uint32_t)enc;
            bo.flags = VRC_BUILD_GRADIENT_MAGNITUDE | (lazy ? VRC_BUILD_LAZY_SHADING : 0);
            REQUIRE_OK(vrc_cache_build(&c, v, cam, &bo));
            CHECK_OK(vrc_cache_save(c, path, NULL));
            lo.flags = lazy ? VRC_CACHE_LOAD_SKIP_CHECKSUMS : 0; /* both ways of loading */
            CHECK_OK(vrc_cache_load(&back, path, &lo));
            if (!back) continue;
            CHECK_OK(vrc_cache_get_stats(&st, back));
            CHECK((st.flags & VRC_BUILD_GRADIENT_MAGNITUDE) != 0);
            CHECK_OK(vrc_cache_gradient_max(c, &m1));
            CHECK_OK(vrc_cache_gradient_max(back, &m2));
            CHECK(m1 == m2 && m1 > 0);
            CHECK_OK(vrc_cache_read_ray_gm(c, W / 2, H / 2, NULL, d1, NULL, g1, 256, &n1));
            CHECK_OK(vrc_cache_read_ray_gm(back, W / 2, H / 2, NULL, d2, NULL, g2, 256, &n2));
            CHECK(n1 == n2 && n1 > 0 && memcmp(g1, g2, n1) == 0 && memcmp(d1, d2, n1 * 2) == 0);
            CHECK_OK(vrc_composite(a, c, g, NULL));
            CHECK_OK(vrc_composite(b, back, g, NULL));
            CHECK(images_equal(a, b));
            CHECK_OK(vrc_composite_tf2d(a, c, t, NULL));
            CHECK_OK(vrc_composite_tf2d(b, back, t, NULL));
            CHECK(images_equal(a, b));
            /* a cache without magnitudes: saved without the sections, refused clearly */
            bo.flags = 0;
            REQUIRE_OK(vrc_cache_build(&plain, v, cam, &bo));
            CHECK_RC(vrc_composite(a, plain, g, NULL), VRC_EMISMATCH);
            CHECK_RC(vrc_composite_tf2d(a, plain, t, NULL), VRC_EMISMATCH);
            CHECK_RC(vrc_cache_read_ray_gm(plain, 1, 1, NULL, NULL, NULL, g1, 256, &n1), VRC_EMISMATCH);
            CHECK_OK(vrc_cache_save(plain, path, NULL));
            vrc_cache_free(back);
            back = NULL;
            CHECK_OK(vrc_cache_load(&back, path, NULL));
            CHECK_RC(vrc_cache_gradient_max(back, &m2), VRC_EMISMATCH);
            vrc_cache_free(back);
            vrc_cache_free(plain);
            vrc_cache_free(c);
        }
    remove(path);
    vrc_image_free(a);
    vrc_image_free(b);
    vrc_camera_free(cam);
    vrc_tf_free(g);
    vrc_tf2d_free(t);
    vrc_volume_free(v);
}

/* A Slicer .vp written here: shading numbers, scalar opacity (voxel values
 * 0..255), gradient opacity, colour. */
static vrc_tf *load_vp(const char *gradient_fn)
{
    char text[512], path[64];
    FILE *f;
    vrc_tf *tf = NULL;
    snprintf(text, sizeof text, "1\n0\n0.9\n0.1\n0.2\n10\n8 0 0 29 0 30 0.06 255 0.06\n%s\n8 0 1 1 1 255 1 1 1\n",
             gradient_fn);
    snprintf(path, sizeof path, "test_gradient_%d.vp", (int)getpid());
    f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "cannot write %s\n", path);
        exit(1);
    }
    fputs(text, f);
    fclose(f);
    REQUIRE_OK(vrc_tf_load(&tf, path, NULL));
    remove(path);
    return tf;
}

/* The must-show: a gradient-opacity .vp against the same file with a flat
 * gradient function, orthographic view of the ball (no inner blob). Rays
 * through the centre cross the edge twice and the homogeneous interior
 * between: with gradient opacity (0 at rest, 1 from 20 voxel values/mm)
 * the interior stops counting and they fade. Rays at the rim graze the
 * edge shell, all boundary: they keep their opacity. */
static void test_slicer_must_show(void)
{
    vrc_volume *v = make_ball(VRC_VOXEL_U8, 0);
    vrc_tf *flat = load_vp("4 0 1 255 1"), *gop = load_vp("4 0 0 20 1"), *scalar = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    vrc_cache *cache = NULL;
    vrc_image *a = NULL, *b = NULL, *c = NULL;
    const float *pts = NULL;
    double in_flat = 0, in_gop = 0, rim_flat = 0, rim_gop = 0;
    int x, y, n_in = 0, n_rim = 0;
    enum { S = 64 };
    CHECK(vrc_tf_gradient_opacity(gop, &pts) == 2 && pts && pts[2] == 20.0f && pts[1] == 0.0f);
    CHECK(vrc_tf_gradient_opacity(flat, NULL) == 0); /* all 1: no gradient opacity */
    co.width = S;
    co.height = S;
    co.projection = VRC_PROJECTION_ORTHOGRAPHIC;
    REQUIRE_OK(vrc_camera_orbit(&cam, v, 0, 0, 1.0, &co));
    bo.flags = VRC_BUILD_GRADIENT_MAGNITUDE;
    bo.storage = VRC_STORAGE_NONE;
    bo.step = 0.5;
    REQUIRE_OK(vrc_cache_build(&cache, v, cam, &bo));
    REQUIRE_OK(vrc_image_create(&a, S, S));
    REQUIRE_OK(vrc_image_create(&b, S, S));
    REQUIRE_OK(vrc_image_create(&c, S, S));
    CHECK_OK(vrc_composite(a, cache, flat, NULL));
    CHECK_OK(vrc_composite(b, cache, gop, NULL));
    /* gradient opacity 1 up to a magnitude no sample reaches changes
     * nothing: the gradient loop gives the scalar TF's image, bit for bit */
    {
        float almost_flat[] = { 0.0f, 1.0f, 1e6f, 1.0f, 2e6f, 0.5f };
        CHECK_OK(vrc_tf_with_gradient_opacity(&scalar, flat, almost_flat, 3));
        CHECK(vrc_tf_gradient_opacity(scalar, NULL) == 3);
        CHECK_OK(vrc_composite(c, cache, scalar, NULL));
        CHECK(images_equal(a, c));
    }
    CHECK(!images_equal(a, b));
    /* classify pixels by where their ray passes the ball's centre: the
     * ball's radius in pixels from where the flat image's opacity ends */
    {
        double r_pix = 0, cx = (S - 1) / 2.0;
        for (x = S / 2; x < S; x++)
            if (vrc_image_data_const(a)[4 * ((size_t)(S / 2) * S + (size_t)x) + 3] > 0.01f) r_pix = x - cx;
        CHECK(r_pix > 8);
        for (y = 0; y < S; y++)
            for (x = 0; x < S; x++) {
                double d = sqrt((x - cx) * (x - cx) + (y - cx) * (y - cx)) / r_pix;
                float fa = vrc_image_data_const(a)[4 * ((size_t)y * S + (size_t)x) + 3];
                float ga = vrc_image_data_const(b)[4 * ((size_t)y * S + (size_t)x) + 3];
                if (d < 0.5) {
                    in_flat += fa;
                    in_gop += ga;
                    n_in++;
                } else if (d > 0.85 && d < 0.97) {
                    rim_flat += fa;
                    rim_gop += ga;
                    n_rim++;
                }
            }
    }
    CHECK(n_in > 20 && n_rim > 20);
    printf("Slicer .vp must-show: mean opacity, interior %.3f flat -> %.3f with gradient opacity (%.2fx); "
           "rim %.3f -> %.3f (%.2fx)\n", in_flat / n_in, in_gop / n_in, in_gop / in_flat, rim_flat / n_rim,
           rim_gop / n_rim, rim_gop / rim_flat);
    CHECK(in_flat / n_in > 0.5);            /* the interior is opaque without gradient opacity */
    CHECK(in_gop < 0.6 * in_flat);          /* and fades with it */
    CHECK(rim_gop > 0.85 * rim_flat);       /* the boundary keeps its opacity */
    CHECK(rim_gop / rim_flat > 1.5 * (in_gop / in_flat));
    vrc_image_free(a);
    vrc_image_free(b);
    vrc_image_free(c);
    vrc_cache_free(cache);
    vrc_camera_free(cam);
    vrc_tf_free(flat);
    vrc_tf_free(gop);
    vrc_tf_free(scalar);
    vrc_volume_free(v);
}

static void test_tf2d_json(void)
{
    static const char good[] =
        "{\"vrc_tf2d\": 1, \"domain\": \"voxel\", \"density_range\": [0, 255], \"magnitude_max\": 100,\n"
        " \"bins\": [256, 64], \"name\": \"edges\",\n"
        " \"widgets\": [{\"type\": \"triangle\", \"density\": [80, 40], \"magnitude\": [5, 100],\n"
        "               \"color\": [1, 0.5, 0.2], \"opacity\": 0.7, \"falloff\": 0.5},\n"
        "              {\"type\": \"rectangle\", \"density\": [150, 200], \"magnitude\": [0, 10]}]}";
    static const char *const bad[] = {
        "{\"vrc_tf2d\": 1, \"magnitude_max\": 1, \"widgets\": [{\"type\": \"circle\", \"density\": [0, 1], \"magnitude\": [0, 1]}]}",
        "{\"vrc_tf2d\": 1, \"magnitude_max\": 1, \"widgets\": [{\"type\": \"rectangle\", \"density\": [0.5, 0.2], \"magnitude\": [0, 1]}]}",
        "{\"vrc_tf2d\": 1, \"magnitude_max\": 0, \"widgets\": []}",
        "{\"vrc_tf2d\": 1, \"magnitude_max\": 1, \"widgets\": [], \"extra\": 1}",
        "{\"vrc_tf2d\": 1, \"magnitude_max\": 1, \"bins\": [1, 64], \"widgets\": []}",
        "{\"vrc_tf2d\": 1, \"magnitude_max\": 1, \"widgets\": [{\"type\": \"triangle\", \"density\": [0.5, 0.2], \"magnitude\": [0, 1], \"opacity\": 2}]}",
        "{\"magnitude_max\": 1, \"widgets\": []}",
        "{\"vrc_tf2d\": 1, \"magnitude_max\": 1, \"widgets\": [] } x",
        "[1, 2]",
    };
    vrc_tf2d *t = NULL;
    vrc_tf2d_axes ax;
    const float *tab;
    size_t i;
    CHECK_OK(vrc_tf2d_parse(&t, good, sizeof good - 1));
    tab = vrc_tf2d_table(t, &ax);
    CHECK(tab != NULL && ax.density_bins == 256 && ax.magnitude_bins == 64 && ax.domain == VRC_TF_DOMAIN_VOXEL);
    if (tab) {
        /* the triangle: opaque at its apex density at high magnitude, empty at magnitude 0 and far away */
        const float *apex_hi = tab + 4 * (80 * 64 + 50), *apex_0 = tab + 4 * (80 * 64 + 0);
        const float *far = tab + 4 * (10 * 64 + 50), *edge = tab + 4 * (115 * 64 + 63);
        CHECK(fabsf(apex_hi[3] - 0.7f) < 1e-6f && fabsf(apex_hi[1] - 0.5f) < 1e-6f);
        CHECK(apex_0[3] == 0.0f && far[3] == 0.0f);
        CHECK(edge[3] > 0.0f && edge[3] < 0.7f); /* the soft falloff near its side */
        /* the rectangle: white, opacity 1 in its core */
        CHECK(tab[4 * (175 * 64 + 3) + 3] == 1.0f && tab[4 * (175 * 64 + 3)] == 1.0f);
        CHECK(tab[4 * (175 * 64 + 20) + 3] == 0.0f);
    }
    vrc_tf2d_free(t);
    {
        static const char newer[] = "{\"vrc_tf2d\": 2, \"magnitude_max\": 1, \"widgets\": []}";
        CHECK_RC(vrc_tf2d_parse(&t, newer, sizeof newer - 1), VRC_EVERSION);
    }
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        vrc_result rc = vrc_tf2d_parse(&t, bad[i], strlen(bad[i]));
        CHECK(rc == VRC_EFORMAT && t == NULL);
        if (rc != VRC_EFORMAT) fprintf(stderr, "bad 2D TF %zu: %s (%s)\n", i, vrc_result_string(rc), vrc_error_message());
    }
    CHECK_RC(vrc_tf2d_load(&t, "/nonexistent/x.json"), VRC_EIO);
}

/* The other Slicer forms carry the gradient function too (builds without
 * cJSON or expat report VRC_EUNSUPPORTED, which is then all we check). */
static void test_slicer_other_forms(void)
{
    static const char json[] =
        "{\"volumeProperties\": [{\"components\": [{\"scalarOpacity\": {\"points\": [{\"x\": 0, \"y\": 0}, "
        "{\"x\": 255, \"y\": 0.5}]}, \"gradientOpacity\": {\"points\": [{\"x\": 0, \"y\": 0}, {\"x\": 50, \"y\": 1}]}}]}]}";
    static const char xml[] = "<MRML><VolumeProperty name=\"a\" scalarOpacity=\"4 0 0 255 0.5\" "
                              "gradientOpacity=\"6 0 0 50 1 80 0.5\" colorTransfer=\"8 0 1 1 1 255 1 1 1\"/></MRML>";
    vrc_tf *tf = NULL;
    const float *p = NULL;
    vrc_result rc = vrc_tf_parse(&tf, json, sizeof json - 1, VRC_TF_FORMAT_SLICER_JSON, NULL);
    CHECK(rc == VRC_OK || rc == VRC_EUNSUPPORTED);
    if (rc == VRC_OK) CHECK(vrc_tf_gradient_opacity(tf, &p) == 2 && p[2] == 50.0f && p[3] == 1.0f);
    vrc_tf_free(tf);
    tf = NULL;
    rc = vrc_tf_parse(&tf, xml, sizeof xml - 1, VRC_TF_FORMAT_SLICER_PRESETS, NULL);
    CHECK(rc == VRC_OK || rc == VRC_EUNSUPPORTED);
    if (rc == VRC_OK) CHECK(vrc_tf_gradient_opacity(tf, &p) == 3 && p[4] == 80.0f && p[5] == 0.5f);
    vrc_tf_free(tf);
}

static void test_errors(void)
{
    vrc_volume *v = make_ball(VRC_VOXEL_U8, 1);
    vrc_tf *g = make_tf(255, 1), *x = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    vrc_cache *c = NULL;
    vrc_image *img = NULL;
    vrc_composite_state *st = NULL;
    float bad_order[] = { 5, 1, 2, 0 }, bad_neg[] = { -1, 1 }, bad_a[] = { 0, 1.5f };
    CHECK_RC(vrc_tf_with_gradient_opacity(&x, g, bad_order, 2), VRC_EINVAL);
    CHECK_RC(vrc_tf_with_gradient_opacity(&x, g, bad_neg, 1), VRC_EINVAL);
    CHECK_RC(vrc_tf_with_gradient_opacity(&x, g, bad_a, 1), VRC_EINVAL);
    CHECK(x == NULL);
    co.width = 16;
    co.height = 16;
    REQUIRE_OK(vrc_camera_orbit(&cam, v, 0, 0, 1, &co));
    REQUIRE_OK(vrc_image_create(&img, 16, 16));
    /* direct rendering needs the build flag, as the cache would */
    CHECK_RC(vrc_render_direct(img, v, cam, g, &bo, NULL), VRC_EMISMATCH);
    bo.flags = VRC_BUILD_GRADIENT_MAGNITUDE;
    REQUIRE_OK(vrc_cache_build(&c, v, cam, &bo));
    opts.mix = VRC_MIX_POST;
    opts.tf2 = g;
    CHECK_RC(vrc_composite(img, c, g, &opts), VRC_EUNSUPPORTED);
    CHECK_RC(vrc_render_direct(img, v, cam, g, &bo, &opts), VRC_EUNSUPPORTED);
    {
        vrc_tf *plain = make_tf(255, 0); /* the gradient function on the second TF only */
        CHECK_RC(vrc_composite(img, c, plain, &opts), VRC_EUNSUPPORTED);
        CHECK_RC(vrc_render_direct(img, v, cam, plain, &bo, &opts), VRC_EUNSUPPORTED);
        vrc_tf_free(plain);
    }
    /* paths that would ignore the gradient function refuse it */
    CHECK_RC(vrc_composite_state_create(&st, c, NULL), VRC_OK);
    if (st) {
        CHECK(vrc_composite_state_update(st, img, g, NULL) == VRC_EUNSUPPORTED);
        vrc_composite_state_free(st);
    }
    /* pre-integration does not take gradient classification (both paths) */
    opts.mix = VRC_MIX_NONE;
    opts.tf2 = NULL;
    opts.flags = VRC_COMPOSITE_PRE_INTEGRATED;
    CHECK_RC(vrc_composite(img, c, g, &opts), VRC_EUNSUPPORTED);
    CHECK_RC(vrc_render_direct(img, v, cam, g, &bo, &opts), VRC_EUNSUPPORTED);
    vrc_cache_free(c);
    /* jittered sampling does: the contract holds with it */
    {
        vrc_image *d = NULL;
        vrc_tf2d *t = make_tf2d(255);
        c = NULL;
        bo.flags = VRC_BUILD_GRADIENT_MAGNITUDE | VRC_BUILD_JITTER;
        bo.jitter_seed = 7;
        REQUIRE_OK(vrc_cache_build(&c, v, cam, &bo));
        REQUIRE_OK(vrc_image_create(&d, 16, 16));
        CHECK_OK(vrc_composite(img, c, g, NULL));
        CHECK_OK(vrc_render_direct(d, v, cam, g, &bo, NULL));
        CHECK(images_equal(img, d) && image_sum(img) > 0);
        CHECK_OK(vrc_composite_tf2d(img, c, t, NULL));
        CHECK_OK(vrc_render_direct_tf2d(d, v, cam, t, &bo, NULL));
        CHECK(images_equal(img, d) && image_sum(img) > 0);
        vrc_image_free(d);
        vrc_tf2d_free(t);
    }
    vrc_cache_free(c);
    vrc_image_free(img);
    vrc_camera_free(cam);
    vrc_tf_free(g);
    vrc_volume_free(v);
}

int main(void)
{
    test_units();
    test_contract();
    test_threads();
    test_file();
    test_slicer_must_show();
    test_tf2d_json();
    test_slicer_other_forms();
    test_errors();
    return check_report("test_gradient");
}
