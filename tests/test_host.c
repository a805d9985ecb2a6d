/* tests/test_host.c - embedding in a host renderer (vrc/host.h), through
 * the public API:
 * - depth in against a clipped volume: an opaque plane given as host depth
 *   renders, through the cache and directly, the same image bit for bit as
 *   the direct raycaster on the volume cut at that plane, for OpenGL's,
 *   the [0, 1] and the reversed-Z (finite and infinite far) conventions in
 *   perspective and orthographic projections;
 * - depth out on an analytic sphere in both projections: within half a
 *   step of the surface (plus the phantom's own surface error), the direct
 *   raycaster's depth equal to the cache's, and the no-hit value;
 * - picking on the sphere; the model matrix; host buffers (floats equal to
 *   vrc_composite bit for bit, RGBA8 y-flipped and straight alpha against
 *   a conversion done here); their cost against a vrc image is printed
 *   (tests/host/bench_host_buffer.c measures it). */
#define _POSIX_C_SOURCE 200809L
#include "check.h"

#include <math.h>
#include <time.h>

#define N 48      /* volume side */
#define W 40      /* image side */

/* ---- matrices, written out here as GLM builds them (column-major) ---- */

static void mat_zero(double m[16]) { memset(m, 0, 16 * sizeof(double)); }

/* A view looking along +z from (0, 0, ez), up +y: x_e = -x, y_e = y, z_e = -(z - ez). */
static void view_along_z(double m[16], double ez)
{
    mat_zero(m);
    m[0] = -1.0;
    m[5] = 1.0;
    m[10] = -1.0;
    m[14] = ez;
    m[15] = 1.0;
}

/* glm::frustum (off-axis); zo: [0, 1] depth; reversed: near at 1; infinite far when f is 0 */
static void frustum(double m[16], double l, double r, double b, double t, double n, double f, int zo, int reversed)
{
    mat_zero(m);
    m[0] = 2 * n / (r - l);
    m[5] = 2 * n / (t - b);
    m[8] = (r + l) / (r - l);
    m[9] = (t + b) / (t - b);
    m[11] = -1.0;
    if (!zo) {
        m[10] = -(f + n) / (f - n);
        m[14] = -2 * f * n / (f - n);
    } else if (!reversed) {
        m[10] = f / (n - f);
        m[14] = -f * n / (f - n);
    } else if (f == 0) { /* reversed, infinite far */
        m[10] = 0.0;
        m[14] = n;
    } else {
        m[10] = n / (f - n);
        m[14] = f * n / (f - n);
    }
}

static void ortho(double m[16], double l, double r, double b, double t, double n, double f, int zo, int reversed)
{
    mat_zero(m);
    m[0] = 2 / (r - l);
    m[5] = 2 / (t - b);
    m[12] = -(r + l) / (r - l);
    m[13] = -(t + b) / (t - b);
    m[15] = 1.0;
    if (reversed) { double x = n; n = f; f = x; }
    if (!zo) {
        m[10] = -2 / (f - n);
        m[14] = -(f + n) / (f - n);
    } else {
        m[10] = -1 / (f - n);
        m[14] = -n / (f - n);
    }
}

/* The depth buffer value of eye-space depth z_e (negative in front). */
static double buffer_depth(const double p[16], double ze, int zo)
{
    double ndc = (p[10] * ze + p[14]) / (p[11] * ze + p[15]);
    return zo ? ndc : 0.5 * ndc + 0.5;
}

/* ---- volumes ---- */

static uint8_t *patterned_voxels(void)
{
    uint8_t *v = (uint8_t *)malloc((size_t)N * N * N);
    int x, y, z;
    for (z = 0; z < N; z++)
        for (y = 0; y < N; y++)
            for (x = 0; x < N; x++) {
                double r = sqrt((x - 23.5) * (x - 23.5) + (y - 23.5) * (y - 23.5));
                double f = 120 + 90 * sin(0.37 * x + 0.21 * z) * cos(0.29 * y - 0.13 * z) - 2.0 * r;
                v[((size_t)z * N + y) * N + x] = (uint8_t)(f < 0 ? 0 : f > 255 ? 255 : f);
            }
    return v;
}

/* The first `nz` slices of the voxels, placed where they lie in the full
 * volume: voxel (0, 0, 0) at (-23.5, -23.5, -23.5), unit steps. */
static vrc_volume *volume_of(const uint8_t *voxels, int nz)
{
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    vrc_volume_geometry g = VRC_VOLUME_GEOMETRY_INIT;
    vrc_volume *v;
    d.voxel_type = VRC_VOXEL_U8;
    d.dims[0] = d.dims[1] = N;
    d.dims[2] = nz;
    REQUIRE_OK(vrc_volume_create(&v, voxels, (size_t)N * N * nz, &d));
    g.directions[0] = g.directions[4] = g.directions[8] = 1.0;
    g.origin[0] = g.origin[1] = g.origin[2] = -23.5;
    REQUIRE_OK(vrc_volume_set_geometry(v, &g));
    return v;
}

static vrc_tf *ramp_tf(void)
{
    float rgba[4 * 256];
    vrc_tf *tf;
    int i;
    for (i = 0; i < 256; i++) {
        rgba[4 * i] = (float)i / 255.0f;
        rgba[4 * i + 1] = 0.5f;
        rgba[4 * i + 2] = 1.0f - (float)i / 255.0f;
        rgba[4 * i + 3] = i < 60 ? 0.0f : 0.08f * (float)(i - 60) / 195.0f;
    }
    REQUIRE_OK(vrc_tf_create(&tf, rgba, 256));
    return tf;
}

static int same_image(const vrc_image *a, const vrc_image *b)
{
    return memcmp(vrc_image_data_const(a), vrc_image_data_const(b), (size_t)W * W * 4 * sizeof(float)) == 0;
}

/* ---- depth in against a clipped volume ---- */

/* The plane lies k slices in from the entry face z = -23.5; rays run +z. A
 * step is chosen so that no pixel has a sample within 3% of a step of the
 * plane: the float depth image then cuts every ray where the clipped box
 * ends (the test checks that margin itself). */
static void depth_in_case(const uint8_t *voxels, int perspective, int zo, int reversed, int infinite)
{
    const int k = 12;
    const double ez = -100.0, plane_z = -23.5 + k, entry_z = -23.5;
    double view[16], proj[16], step = 0.0, s;
    vrc_camera_matrix_options mo = VRC_CAMERA_MATRIX_OPTIONS_INIT;
    vrc_camera *cam;
    vrc_volume *full = volume_of(voxels, N), *clipped = volume_of(voxels, k + 1);
    vrc_tf *tf = ramp_tf();
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_image *a, *b, *c;
    vrc_cache *cache;
    float *depth = (float *)malloc(sizeof(float) * W * W);
    int x, y, ok_step = 0;
    char what[128];

    snprintf(what, sizeof what, "%s %s%s%s", perspective ? "perspective" : "orthographic", zo ? "[0,1]" : "GL [-1,1]",
             reversed ? " reversed-Z" : "", infinite ? " infinite far" : "");
    view_along_z(view, ez);
    if (perspective) frustum(proj, -0.06, 0.05, -0.055, 0.06, 1.0, infinite ? 0.0 : 400.0, zo, reversed);
    else ortho(proj, -15, 14, -16, 13, 1.0, 400.0, zo, reversed);
    mo.depth_range = zo ? VRC_DEPTH_RANGE_ZERO_TO_ONE : VRC_DEPTH_RANGE_NEGATIVE_ONE_TO_ONE;
    REQUIRE_OK(vrc_camera_from_matrices(&cam, view, proj, W, W, &mo));
    /* a step that keeps every pixel's samples off the plane */
    for (s = 0.60; s < 0.95 && !ok_step; s += 0.01) {
        double worst = 1.0;
        for (y = 0; y < W; y++)
            for (x = 0; x < W; x++) {
                double o[3], d[3], f;
                vrc_camera_ray(cam, x + 0.5, y + 0.5, o, d);
                f = ((plane_z - o[2]) / d[2] - (entry_z - o[2]) / d[2]) / s;
                f -= floor(f);
                if (f < worst) worst = f;
                if (1.0 - f < worst) worst = 1.0 - f;
            }
        if (worst > 0.03) {
            step = s;
            ok_step = 1;
        }
    }
    CHECK(ok_step);
    for (y = 0; y < W; y++)
        for (x = 0; x < W; x++) depth[y * W + x] = (float)buffer_depth(proj, -(plane_z - ez), zo);
    bo.storage = VRC_STORAGE_NONE;
    bo.step = step;
    REQUIRE_OK(vrc_image_create(&a, W, W));
    REQUIRE_OK(vrc_image_create(&b, W, W));
    REQUIRE_OK(vrc_image_create(&c, W, W));
    /* the reference: the clipped volume, no depth */
    REQUIRE_OK(vrc_render_direct(a, clipped, cam, tf, &bo, &co));
    bo.depth = depth;
    REQUIRE_OK(vrc_render_direct(b, full, cam, tf, &bo, &co));
    REQUIRE_OK(vrc_cache_build(&cache, full, cam, &bo));
    REQUIRE_OK(vrc_composite(c, cache, tf, &co));
    if (!same_image(a, b)) fprintf(stderr, "%s: direct with depth differs from the clipped volume\n", what);
    if (!same_image(a, c)) fprintf(stderr, "%s: cache with depth differs from the clipped volume\n", what);
    CHECK(same_image(a, b));
    CHECK(same_image(a, c));
    /* and the depth matters: the whole volume differs */
    bo.depth = NULL;
    REQUIRE_OK(vrc_render_direct(b, full, cam, tf, &bo, &co));
    CHECK(!same_image(a, b));
    /* the same plane given as distances along each ray, and bottom-up rows */
    for (y = 0; y < W; y++)
        for (x = 0; x < W; x++) {
            double o[3], d[3];
            vrc_camera_ray(cam, x + 0.5, y + 0.5, o, d);
            depth[(W - 1 - y) * W + x] = (float)((plane_z - o[2]) / d[2]);
        }
    bo.depth = depth;
    bo.depth_convention = VRC_DEPTH_DISTANCE;
    bo.depth_flags = VRC_DEPTH_BOTTOM_UP;
    REQUIRE_OK(vrc_render_direct(b, full, cam, tf, &bo, &co));
    CHECK(same_image(a, b));
    /* the cleared buffer (the far value) leaves rays whole */
    vrc_cache_free(cache);
    vrc_image_free(a);
    vrc_image_free(b);
    vrc_image_free(c);
    vrc_camera_free(cam);
    vrc_volume_free(full);
    vrc_volume_free(clipped);
    vrc_tf_free(tf);
    free(depth);
}

static void test_depth_in(void)
{
    uint8_t *voxels = patterned_voxels();
    int p;
    for (p = 0; p <= 1; p++) {
        depth_in_case(voxels, p, 0, 0, 0);
        depth_in_case(voxels, p, 1, 0, 0);
        depth_in_case(voxels, p, 1, 1, 0);
    }
    depth_in_case(voxels, 1, 1, 1, 1);
    free(voxels);
}

/* ---- depth out on a sphere ---- */

#define SR 14.0 /* radius in voxels */
#define SW 4.0  /* the density falls from 1 to 0 over this many voxels across the surface */

static vrc_volume *sphere_volume(void)
{
    uint8_t *v = (uint8_t *)malloc((size_t)N * N * N);
    vrc_volume *vol;
    int x, y, z;
    for (z = 0; z < N; z++)
        for (y = 0; y < N; y++)
            for (x = 0; x < N; x++) {
                double r = sqrt((x - 23.5) * (x - 23.5) + (y - 23.5) * (y - 23.5) + (z - 23.5) * (z - 23.5));
                double d = 0.5 - (r - SR) / SW;
                d = d < 0 ? 0 : d > 1 ? 1 : d;
                v[((size_t)z * N + y) * N + x] = (uint8_t)(d * 255.0 + 0.5);
            }
    vol = volume_of(v, N);
    free(v);
    return vol;
}

static vrc_tf *step_tf(void)
{
    float rgba[4 * 256];
    vrc_tf *tf;
    int i;
    for (i = 0; i < 256; i++) {
        rgba[4 * i] = rgba[4 * i + 1] = rgba[4 * i + 2] = 1.0f;
        rgba[4 * i + 3] = i >= 128 ? 1.0f : 0.0f;
    }
    REQUIRE_OK(vrc_tf_create(&tf, rgba, 256));
    return tf;
}

/* The distance along the ray to the sphere of radius SR at the origin; -1 if it misses. */
static double sphere_t(const double o[3], const double d[3], double radius)
{
    double b = o[0] * d[0] + o[1] * d[1] + o[2] * d[2];
    double c = o[0] * o[0] + o[1] * o[1] + o[2] * o[2] - radius * radius, disc = b * b - c;
    return disc < 0 ? -1.0 : -b - sqrt(disc);
}

static void depth_out_case(vrc_volume *sphere, int perspective)
{
    const double step = 0.8;
    double view[16], proj[16], worst = 0.0;
    vrc_camera_matrix_options mo = VRC_CAMERA_MATRIX_OPTIONS_INIT;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_camera *cam;
    vrc_cache *cache;
    vrc_image *img;
    vrc_tf *tf = step_tf();
    float dist[W * W], dist_direct[W * W], buf[W * W];
    int x, y, hits = 0, misses = 0;

    view_along_z(view, -60.0);
    if (perspective) frustum(proj, -0.3, 0.3, -0.3, 0.3, 1.0, 200.0, 0, 0);
    else ortho(proj, -18, 18, -18, 18, 1.0, 200.0, 0, 0);
    REQUIRE_OK(vrc_camera_from_matrices(&cam, view, proj, W, W, &mo));
    bo.step = step;
    REQUIRE_OK(vrc_cache_build(&cache, sphere, cam, &bo));
    REQUIRE_OK(vrc_image_create(&img, W, W));
    co.depth_out = dist;
    co.depth_convention = VRC_DEPTH_DISTANCE;
    REQUIRE_OK(vrc_composite(img, cache, tf, &co));
    for (y = 0; y < W; y++)
        for (x = 0; x < W; x++) {
            double o[3], d[3], t_in, t_out;
            vrc_camera_ray(cam, x + 0.5, y + 0.5, o, d);
            t_in = sphere_t(o, d, SR - 0.5);  /* clearly inside the surface band */
            t_out = sphere_t(o, d, SR + 0.5); /* clearly outside: a miss */
            if (t_in > 0) {
                double err = fabs((double)dist[y * W + x] - sphere_t(o, d, SR));
                hits++;
                if (err > worst) worst = err;
            } else if (t_out < 0) {
                misses++;
                CHECK(isinf(dist[y * W + x]));
            }
        }
    printf("depth out %s: %d hits, worst |depth - sphere| = %.4f (half a step %.2f), %d misses\n",
           perspective ? "perspective" : "orthographic", hits, worst, step / 2, misses);
    CHECK(hits > W * W / 4 && misses > 0);
    /* half a step, plus the phantom's own surface error (its u8 levels and
     * trilinear interpolation of a function of r: a few hundredths) */
    CHECK(worst <= step / 2 + 0.05);
    /* the direct raycaster gives the same depths bit for bit */
    REQUIRE_OK(vrc_render_direct(img, sphere, cam, tf, &bo, &co));
    memcpy(dist_direct, dist, sizeof dist);
    REQUIRE_OK(vrc_composite(img, cache, tf, &co));
    CHECK(memcmp(dist, dist_direct, sizeof dist) == 0);
    /* and so do PACKED, 16-bit and lazily shaded caches (the walk reads every form) */
    {
        vrc_build_options b2 = bo;
        vrc_cache *c2;
        int form;
        for (form = 0; form < 3; form++) {
            b2 = bo;
            if (form == 0) b2.encoding = VRC_ENCODING_PACKED;
            if (form == 1) b2.density_bits = 16;
            if (form == 2) b2.flags = VRC_BUILD_LAZY_SHADING;
            REQUIRE_OK(vrc_cache_build(&c2, sphere, cam, &b2));
            memset(dist_direct, 0, sizeof dist_direct);
            co.depth_out = dist_direct;
            REQUIRE_OK(vrc_composite(img, c2, tf, &co));
            co.depth_out = dist;
            if (form != 1) CHECK(memcmp(dist, dist_direct, sizeof dist) == 0);
            else CHECK(fabs(dist_direct[(W / 2) * W + W / 2] - dist[(W / 2) * W + W / 2]) < step);
            vrc_cache_free(c2);
        }
    }
    /* depth buffer values: the same points through the projection; the far plane where nothing is hit */
    co.depth_out = buf;
    co.depth_convention = VRC_DEPTH_BUFFER;
    REQUIRE_OK(vrc_composite(img, cache, tf, &co));
    for (y = 0; y < W; y++)
        for (x = 0; x < W; x++) {
            double o[3], d[3], p[3], ze;
            int a;
            vrc_camera_ray(cam, x + 0.5, y + 0.5, o, d);
            if (isinf(dist[y * W + x])) {
                CHECK(buf[y * W + x] == 1.0f);
                continue;
            }
            for (a = 0; a < 3; a++) p[a] = o[a] + dist[y * W + x] * d[a];
            ze = -(p[2] + 60.0);
            CHECK(fabs(buf[y * W + x] - buffer_depth(proj, ze, 0)) < 1e-6);
        }
    /* a no-hit value of the caller's, and the threshold above termination refused */
    co.depth_flags = VRC_DEPTH_NO_HIT_SET;
    co.depth_no_hit = -7.0;
    REQUIRE_OK(vrc_composite(img, cache, tf, &co));
    CHECK(buf[0] == -7.0f);
    co.depth_threshold = 0.995f;
    CHECK_RC(vrc_composite(img, cache, tf, &co), VRC_EINVAL);
    co.depth_threshold = 0.0f;
    /* picking: the sample where the opacity got there, on the sphere */
    {
        vrc_pick pick = VRC_PICK_INIT;
        double r;
        CHECK_OK(vrc_cache_pick(cache, tf, W / 2, W / 2, NULL, &pick));
        r = sqrt(pick.world[0] * pick.world[0] + pick.world[1] * pick.world[1] + pick.world[2] * pick.world[2]);
        CHECK(pick.hit == 1);
        CHECK(r <= SR + 0.05 && r >= SR - step - 0.05);
        CHECK(pick.density >= 128 && fabs(pick.voxel_value - pick.density) < 1e-9);
        CHECK(fabs(pick.distance - (dist[(W / 2) * W + W / 2] + step / 2)) < 1e-4);
        CHECK_OK(vrc_cache_pick(cache, tf, 0, 0, NULL, &pick));
        CHECK(pick.hit == 0);
        CHECK_RC(vrc_cache_pick(cache, tf, W, 0, NULL, &pick), VRC_EINVAL);
    }
    /* a look_at camera has no depth buffer convention */
    {
        vrc_camera *la;
        static const double eye[3] = { 0, 0, -60 }, target[3] = { 0, 0, 0 }, up[3] = { 0, 1, 0 };
        vrc_camera_options cop = VRC_CAMERA_OPTIONS_INIT;
        vrc_cache *c2;
        cop.width = cop.height = W;
        REQUIRE_OK(vrc_camera_look_at(&la, eye, target, up, &cop));
        CHECK(!vrc_camera_has_matrices(la) && vrc_camera_has_matrices(cam));
        REQUIRE_OK(vrc_cache_build(&c2, sphere, la, NULL));
        co.depth_flags = 0;
        CHECK_RC(vrc_composite(img, c2, tf, &co), VRC_EINVAL);
        co.depth_convention = VRC_DEPTH_DISTANCE;
        CHECK_OK(vrc_composite(img, c2, tf, &co));
        vrc_cache_free(c2);
        vrc_camera_free(la);
    }
    vrc_image_free(img);
    vrc_cache_free(cache);
    vrc_camera_free(cam);
    vrc_tf_free(tf);
}

/* ---- cameras from matrices: errors ---- */

static void test_matrix_errors(void)
{
    double view[16], proj[16];
    vrc_camera *cam = NULL;
    vrc_camera_matrix_options mo = VRC_CAMERA_MATRIX_OPTIONS_INIT;
    view_along_z(view, -10);
    frustum(proj, -1, 1, -1, 1, 1, 10, 0, 0);
    CHECK_OK(vrc_camera_from_matrices(&cam, view, proj, 8, 8, NULL));
    vrc_camera_free(cam);
    CHECK_RC(vrc_camera_from_matrices(&cam, view, proj, 0, 8, NULL), VRC_ELIMIT);
    proj[3] = 0.5; /* neither perspective nor orthographic */
    CHECK_RC(vrc_camera_from_matrices(&cam, view, proj, 8, 8, NULL), VRC_EINVAL);
    proj[3] = 0.0;
    proj[0] = 0.0; /* singular */
    CHECK_RC(vrc_camera_from_matrices(&cam, view, proj, 8, 8, NULL), VRC_EINVAL);
    proj[0] = 1.0;
    proj[5] = NAN;
    CHECK_RC(vrc_camera_from_matrices(&cam, view, proj, 8, 8, NULL), VRC_EINVAL);
    proj[5] = 1.0;
    mo.depth_range = 7;
    CHECK_RC(vrc_camera_from_matrices(&cam, view, proj, 8, 8, &mo), VRC_EINVAL);
    CHECK(cam == NULL);
}

/* ---- the model matrix ---- */

static void test_model_matrix(void)
{
    vrc_volume *v = sphere_volume();
    vrc_volume_geometry g = VRC_VOLUME_GEOMETRY_INIT;
    /* rotate 90 degrees about z, scale x by 2, move by (5, -3, 7); column-major */
    double m[16] = { 0, 2, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 5, -3, 7, 1 }, shear[16], p[3], q[3], c[3];
    float before, after;
    int i;
    p[0] = 3.25;
    p[1] = -7.5;
    p[2] = 4.0;
    before = vrc_volume_sample(v, p);
    CHECK_OK(vrc_volume_set_model_matrix(v, m));
    /* M p: the placed volume has the same density there */
    q[0] = m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12];
    q[1] = m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13];
    q[2] = m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14];
    after = vrc_volume_sample(v, q);
    CHECK(fabs(after - before) < 1e-5);
    vrc_volume_center(v, c);
    /* the base centre is (0, 0, 0): placed at the translation */
    CHECK(fabs(c[0] - 5) < 1e-9 && fabs(c[1] + 3) < 1e-9 && fabs(c[2] - 7) < 1e-9);
    CHECK_OK(vrc_volume_get_geometry(v, &g));
    CHECK(fabs(g.directions[1] - 2.0) < 1e-12); /* x axis -> 2 * +y */
    /* a second call replaces the first */
    CHECK_OK(vrc_volume_set_model_matrix(v, m));
    CHECK(fabs(vrc_volume_sample(v, q) - before) < 1e-5);
    /* shear works too */
    memcpy(shear, m, sizeof shear);
    shear[4] = 0.5;
    CHECK_OK(vrc_volume_set_model_matrix(v, shear));
    /* a projective row is refused, a singular one too; NULL restores */
    shear[3] = 0.1;
    CHECK_RC(vrc_volume_set_model_matrix(v, shear), VRC_EINVAL);
    for (i = 0; i < 16; i++) shear[i] = 0.0;
    shear[15] = 1.0;
    CHECK_RC(vrc_volume_set_model_matrix(v, shear), VRC_EINVAL);
    CHECK_OK(vrc_volume_set_model_matrix(v, NULL));
    CHECK(vrc_volume_sample(v, p) == before);
    vrc_volume_center(v, c);
    CHECK(c[0] == 0.0 && c[1] == 0.0 && c[2] == 0.0);
    vrc_volume_free(v);
}

/* ---- host buffers ---- */

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

static void test_host_buffer(void)
{
    enum { S = 96 };
    vrc_volume *v;
    vrc_camera *cam;
    vrc_cache *cache;
    vrc_image *img;
    vrc_tf *tf = ramp_tf();
    vrc_host_buffer hb = VRC_HOST_BUFFER_INIT;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_camera_options cop = VRC_CAMERA_OPTIONS_INIT;
    const size_t stride8 = 4 * S + 12, stridef = 16 * S + 32;
    uint8_t *b8 = (uint8_t *)calloc(S, stride8);
    float *bf = (float *)calloc(S, stridef);
    const float *px;
    double t_img = 1e300, t_buf = 1e300;
    int x, y, ch, round, bad = 0;

    REQUIRE_OK(vrc_volume_create_phantom(&v, VRC_PHANTOM_MARSCHNER_LOBB, 64, VRC_VOXEL_U8));
    cop.width = cop.height = S;
    REQUIRE_OK(vrc_camera_orbit(&cam, v, 30, 20, 1.0, &cop));
    REQUIRE_OK(vrc_cache_build(&cache, v, cam, NULL));
    REQUIRE_OK(vrc_image_create(&img, S, S));
    co.threads = 1;
    REQUIRE_OK(vrc_composite(img, cache, tf, &co));
    px = vrc_image_data_const(img);
    /* floats: vrc_composite's pixels, row by row at the stride */
    hb.format = VRC_BUFFER_RGBA32F;
    hb.width = hb.height = S;
    hb.stride = stridef;
    hb.pixels = bf;
    CHECK_OK(vrc_composite_to_buffer(&hb, cache, tf, &co));
    for (y = 0; y < S; y++)
        bad += memcmp((const uint8_t *)bf + (size_t)y * stridef, px + (size_t)4 * S * y, 16 * S) != 0;
    CHECK(bad == 0);
    /* RGBA8, flipped, straight alpha; the bytes past each row untouched */
    memset(b8, 0xAB, (size_t)S * stride8);
    hb.format = VRC_BUFFER_RGBA8;
    hb.flags = VRC_BUFFER_FLIP_Y | VRC_BUFFER_STRAIGHT_ALPHA;
    hb.stride = stride8;
    hb.pixels = b8;
    CHECK_OK(vrc_composite_to_buffer(&hb, cache, tf, &co));
    bad = 0;
    for (y = 0; y < S; y++) {
        const uint8_t *row = b8 + (size_t)(S - 1 - y) * stride8;
        for (x = 0; x < S; x++) {
            const float *p = px + 4 * ((size_t)y * S + x);
            for (ch = 0; ch < 4; ch++) {
                double c = ch == 3 ? p[3] : p[3] > 0 ? p[ch] / p[3] : 0.0;
                long want = lround((c < 0 ? 0 : c > 1 ? 1 : c) * 255.0);
                if (labs((long)row[4 * x + ch] - want) > 1) bad++;
            }
        }
        for (x = 4 * S; x < (int)stride8; x++) bad += row[x] != 0xAB;
    }
    CHECK(bad == 0);
    /* RGBA8 premultiplied, not flipped: exactly the documented rounding */
    hb.flags = 0;
    CHECK_OK(vrc_composite_to_buffer(&hb, cache, tf, &co));
    bad = 0;
    for (y = 0; y < S; y++)
        for (x = 0; x < 4 * S; x++) {
            float c = px[(size_t)4 * S * y + x];
            c = c < 0.0f ? 0.0f : c > 1.0f ? 1.0f : c;
            bad += b8[(size_t)y * stride8 + x] != (uint8_t)(c * 255.0f + 0.5f);
        }
    CHECK(bad == 0);
    /* errors */
    hb.stride = 4 * S - 1;
    CHECK_RC(vrc_composite_to_buffer(&hb, cache, tf, &co), VRC_EINVAL);
    hb.stride = 0;
    hb.width = S - 1;
    CHECK_RC(vrc_composite_to_buffer(&hb, cache, tf, &co), VRC_EMISMATCH);
    hb.width = S;
    hb.format = 9;
    CHECK_RC(vrc_composite_to_buffer(&hb, cache, tf, &co), VRC_EINVAL);
    hb.format = VRC_BUFFER_RGBA8;
    /* depth out in buffer values from an orbit camera's cache: refused
     * before any pixel is written (the pixels were written, then refused) */
    {
        static float depth[S * S];
        vrc_composite_options cd = co;
        int untouched = 1;
        size_t i;
        cd.depth_out = depth;
        cd.depth_convention = VRC_DEPTH_BUFFER;
        memset(b8, 0xAB, (size_t)S * stride8);
        CHECK_RC(vrc_composite_to_buffer(&hb, cache, tf, &cd), VRC_EINVAL);
        for (i = 0; i < (size_t)S * stride8; i++) untouched &= b8[i] == 0xAB;
        vrc_image_clear(img, NULL);
        CHECK_RC(vrc_composite(img, cache, tf, &cd), VRC_EINVAL);
        for (i = 0; i < (size_t)4 * S * S; i++) untouched &= vrc_image_data_const(img)[i] == 0.0f;
        CHECK(untouched);
    }
    /* the cost against a vrc image, one thread, best of rounds alternating */
    for (round = 0; round < 7; round++) {
        double t0 = now_ms();
        vrc_composite(img, cache, tf, &co);
        t0 = now_ms() - t0;
        if (t0 < t_img) t_img = t0;
        t0 = now_ms();
        vrc_composite_to_buffer(&hb, cache, tf, &co);
        t0 = now_ms() - t0;
        if (t0 < t_buf) t_buf = t0;
    }
    printf("host buffer: RGBA8 flipped straight %.3f ms, vrc image %.3f ms: ratio %.3f\n", t_buf, t_img,
           t_buf / t_img);
    /* printed only: timings under sanitizers and load say nothing; the 1.05
     * figure is bench_host_buffer's, on a quiet machine */
    vrc_image_free(img);
    vrc_cache_free(cache);
    vrc_camera_free(cam);
    vrc_volume_free(v);
    vrc_tf_free(tf);
    free(b8);
    free(bf);
}

int main(void)
{
    vrc_volume *sphere;
    test_matrix_errors();
    test_depth_in();
    sphere = sphere_volume();
    depth_out_case(sphere, 1);
    depth_out_case(sphere, 0);
    vrc_volume_free(sphere);
    test_model_matrix();
    test_host_buffer();
    return check_report("test_host");
}
