/* tests/test_distributed.c - vrc/distributed.h through the public API:
 * tiles (cropped cameras) give the whole view's pixels bit for bit; bricks
 * (volumes that are regions of a whole) store exactly the whole's samples,
 * split between them; partial images merged by entry distance give the
 * whole composite without early termination within the stated bound. */
#include "check.h"

#include <math.h>

#define NX 37
#define NY 33
#define NZ 29
#define W 44
#define H 38

/* The README's bound ("Scaling past one machine") for a merge of bricks'
 * partial images against one composite without early termination. */
#define MERGE_BOUND 2e-6f

static uint8_t voxels[NX * NY * NZ];

static void make_voxels(void)
{
    int x, y, z;
    for (z = 0; z < NZ; z++)
        for (y = 0; y < NY; y++)
            for (x = 0; x < NX; x++) {
                double r = sqrt((x - 18.0) * (x - 18.0) + (y - 15.0) * (y - 15.0) + (z - 14.0) * (z - 14.0) * 1.3);
                double v = 140.0 + 90.0 * sin(x * 0.37) * cos(y * 0.29) + 30.0 * sin(z * 0.5 + x * 0.1) - 6.0 * r;
                voxels[x + NX * (y + NY * z)] = (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
            }
}

/* A sheared, off-origin placement (of the whole): the non-diagonal ray path. */
static void place_oblique(vrc_volume *v)
{
    vrc_volume_geometry g = VRC_VOLUME_GEOMETRY_INIT;
    double m[9] = { 1.0, 0.1, 0.0, -0.2, 1.1, 0.05, 0.0, 0.15, 1.6 };
    memcpy(g.directions, m, sizeof m);
    g.origin[0] = 3.0;
    g.origin[1] = -7.5;
    g.origin[2] = 1.25;
    REQUIRE_OK(vrc_volume_set_geometry(v, &g));
}

static vrc_volume *whole_volume(int oblique)
{
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    vrc_volume *v;
    d.voxel_type = VRC_VOXEL_U8;
    d.dims[0] = NX;
    d.dims[1] = NY;
    d.dims[2] = NZ;
    d.spacing[0] = 1.0;
    d.spacing[1] = 1.1;
    d.spacing[2] = 1.6;
    REQUIRE_OK(vrc_volume_create(&v, voxels, sizeof voxels, &d));
    if (oblique) place_oblique(v);
    return v;
}

/* The brick box [lo, hi) of the whole along each axis, with its voxels and
 * border cut out of the whole's array. */
static vrc_volume *brick_volume(const int32_t lo[3], const int32_t hi[3], int oblique, vrc_result *rc_out)
{
    int32_t whole[3] = { NX, NY, NZ }, off[3], n[3];
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    vrc_volume_region r = VRC_VOLUME_REGION_INIT;
    vrc_volume *v;
    uint8_t *sub;
    int a, x, y, z;
    for (a = 0; a < 3; a++) {
        int32_t e = hi[a] + 1 > whole[a] - 1 ? whole[a] - 1 : hi[a] + 1;
        off[a] = lo[a] > 0 ? lo[a] - 1 : 0;
        n[a] = e - off[a] + 1;
    }
    sub = (uint8_t *)malloc((size_t)n[0] * (size_t)n[1] * (size_t)n[2]);
    for (z = 0; z < n[2]; z++)
        for (y = 0; y < n[1]; y++)
            for (x = 0; x < n[0]; x++)
                sub[x + n[0] * (y + n[1] * z)] = voxels[(x + off[0]) + NX * ((y + off[1]) + NY * (z + off[2]))];
    d.voxel_type = VRC_VOXEL_U8;
    memcpy(d.dims, n, sizeof n);
    d.spacing[0] = 1.0;
    d.spacing[1] = 1.1;
    d.spacing[2] = 1.6;
    REQUIRE_OK(vrc_volume_create(&v, sub, (size_t)n[0] * (size_t)n[1] * (size_t)n[2], &d));
    free(sub);
    memcpy(r.whole_dims, whole, sizeof whole);
    memcpy(r.offset, off, sizeof off);
    memcpy(r.box_lo, lo, 3 * sizeof(int32_t));
    memcpy(r.box_hi, hi, 3 * sizeof(int32_t));
    if (oblique) place_oblique(v); /* geometry before the region: it places the whole */
    *rc_out = vrc_volume_set_region(v, &r);
    return v;
}

static vrc_tf *make_tf(float scale)
{
    float color[] = { 0.0f, 0.9f, 0.3f, 0.1f, 0.5f, 1.0f, 0.8f, 0.4f, 1.0f, 1.0f, 1.0f, 0.9f };
    float opacity[] = { 0.0f, 0.0f, 0.35f, 0.0f, 0.55f, 0.6f, 1.0f, 0.9f };
    vrc_tf *tf;
    int i;
    for (i = 1; i < 8; i += 2) opacity[i] *= scale;
    REQUIRE_OK(vrc_tf_from_points(&tf, color, 3, opacity, 4, 256));
    return tf;
}

/* ortho 2: the same view from its matrices (vrc_camera_from_matrices) */
static vrc_camera *make_camera(const vrc_volume *v, int ortho)
{
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_camera *cam;
    co.width = W;
    co.height = H;
    co.projection = ortho == 1 ? VRC_PROJECTION_ORTHOGRAPHIC : VRC_PROJECTION_PERSPECTIVE;
    REQUIRE_OK(vrc_camera_orbit(&cam, v, 33.0, 21.0, 1.3, &co));
    if (ortho == 2) {
        double view[16], proj[16];
        vrc_camera *m;
        vrc_camera_view_matrix(cam, view);
        vrc_camera_projection_matrix(cam, 1.0, 500.0, proj);
        REQUIRE_OK(vrc_camera_from_matrices(&m, view, proj, W, H, NULL));
        vrc_camera_free(cam);
        cam = m;
    }
    return cam;
}

/* Tiles: each tile's cache (a cropped camera) composites to the whole
 * view's pixels of its rectangle, bit for bit; so does the direct render. */
/* VRC_BUILD_JITTER's seed for the jittered variants (0: none) */
static uint32_t jitter_seed = 0;

static void set_jitter(vrc_build_options *bo)
{
    if (jitter_seed) {
        bo->flags |= VRC_BUILD_JITTER;
        bo->jitter_seed = jitter_seed;
    }
}

static void test_tiles(int oblique, int ortho)
{
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_volume *v = whole_volume(oblique);
    vrc_camera *cam = make_camera(v, ortho);
    vrc_tf *tf = make_tf(1.0f);
    vrc_cache *whole;
    vrc_image *img;
    const int32_t xs[] = { 0, 17, W }, ys[] = { 0, 23, H };
    int i, j, lit = 0;
    set_jitter(&bo);
    REQUIRE_OK(vrc_cache_build(&whole, v, cam, &bo));
    REQUIRE_OK(vrc_image_create(&img, W, H));
    REQUIRE_OK(vrc_composite(img, whole, tf, NULL));
    for (j = 0; j < 2; j++)
        for (i = 0; i < 2; i++) {
            int32_t rect[4] = { xs[i], ys[j], xs[i + 1] - xs[i], ys[j + 1] - ys[j] }, got[4], full[2], x, y;
            vrc_camera *tile;
            vrc_cache *c;
            vrc_image *ti, *di;
            const float *a, *b, *dd;
            REQUIRE_OK(vrc_camera_crop(&tile, cam, rect));
            CHECK(vrc_camera_width(tile) == rect[2] && vrc_camera_height(tile) == rect[3]);
            CHECK(vrc_camera_crop_rect(tile, got, full) == 1);
            CHECK(memcmp(got, rect, sizeof rect) == 0 && full[0] == W && full[1] == H);
            {
                double o1[3], d1[3], o2[3], d2[3];
                vrc_camera_ray(tile, 3.5, 2.5, o1, d1);
                vrc_camera_ray(cam, rect[0] + 3.5, rect[1] + 2.5, o2, d2);
                CHECK(memcmp(o1, o2, sizeof o1) == 0 && memcmp(d1, d2, sizeof d1) == 0);
            }
            REQUIRE_OK(vrc_cache_build(&c, v, tile, &bo));
            REQUIRE_OK(vrc_image_create(&ti, rect[2], rect[3]));
            REQUIRE_OK(vrc_image_create(&di, rect[2], rect[3]));
            CHECK_OK(vrc_composite(ti, c, tf, NULL));
            CHECK_OK(vrc_render_direct(di, v, tile, tf, &bo, NULL));
            a = vrc_image_data_const(img);
            b = vrc_image_data_const(ti);
            dd = vrc_image_data_const(di);
            for (y = 0; y < rect[3]; y++) {
                const float *row = a + 4 * ((size_t)(y + rect[1]) * W + (size_t)rect[0]);
                CHECK(memcmp(row, b + 4 * (size_t)y * (size_t)rect[2], 4 * sizeof(float) * (size_t)rect[2]) == 0);
                CHECK(memcmp(row, dd + 4 * (size_t)y * (size_t)rect[2], 4 * sizeof(float) * (size_t)rect[2]) == 0);
                for (x = 0; x < rect[2]; x++) lit += row[4 * x + 3] > 0.05f;
            }
            /* the format does not record a crop */
            CHECK_RC(vrc_cache_save(c, "/nonexistent-dir/never.vrcc", NULL), VRC_EUNSUPPORTED);
            vrc_image_free(ti);
            vrc_image_free(di);
            vrc_cache_free(c);
            vrc_camera_free(tile);
        }
    CHECK(lit > W * H / 8); /* the view is not empty: the equality means something */
    vrc_image_free(img);
    vrc_cache_free(whole);
    vrc_tf_free(tf);
    vrc_camera_free(cam);
    vrc_volume_free(v);
}

#define NB 8
#define MAXS 4096

/* Bricks 2 x 2 x 2, split unevenly: together they store exactly the
 * whole's samples of every ray (indices, densities, shading records), each
 * sample in one brick; the entry distances order them; partial images
 * merged give the whole composite without early termination. */
static void test_bricks(int oblique, int ortho, uint32_t storage, uint32_t flags)
{
    const int32_t cut[3] = { 13, 20, 11 }, whole[3] = { NX, NY, NZ };
    vrc_volume *v = whole_volume(oblique), *b[NB];
    vrc_camera *cam = make_camera(v, ortho);
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_tf *tf = make_tf(0.4f);
    vrc_cache *wc, *bc[NB];
    vrc_image *wi, *pi[NB], *merged, *early;
    double *entry[NB];
    uint32_t *wi_idx = (uint32_t *)malloc(MAXS * 4), *bi_idx = (uint32_t *)malloc(MAXS * 4);
    uint16_t *wd = (uint16_t *)malloc(MAXS * 2), *bd = (uint16_t *)malloc(MAXS * 2);
    uint8_t *wr = (uint8_t *)malloc(MAXS * 2), *br = (uint8_t *)malloc(MAXS * 2);
    int i, x, y, bad_rays = 0, rays_split = 0;
    size_t px;
    float worst = 0.0f, early_diff = 0.0f;
    bo.storage = storage;
    bo.flags = flags;
    set_jitter(&bo);
    co.termination = 2.0; /* never */
    REQUIRE_OK(vrc_cache_build(&wc, v, cam, &bo));
    for (i = 0; i < NB; i++) {
        int32_t lo[3], hi[3];
        int a;
        vrc_result rc;
        for (a = 0; a < 3; a++) {
            int upper = (i >> a) & 1;
            lo[a] = upper ? cut[a] : 0;
            hi[a] = upper ? whole[a] - 1 : cut[a];
        }
        b[i] = brick_volume(lo, hi, oblique, &rc);
        CHECK_OK(rc);
        {   /* a brick's orbit camera is the whole's */
            vrc_camera *bcam = make_camera(b[i], ortho);
            double o1[3], d1[3], o2[3], d2[3];
            vrc_camera_ray(bcam, 7.5, 9.5, o1, d1);
            vrc_camera_ray(cam, 7.5, 9.5, o2, d2);
            CHECK(memcmp(o1, o2, sizeof o1) == 0 && memcmp(d1, d2, sizeof d1) == 0);
            vrc_camera_free(bcam);
        }
        {   /* the whole's density at a point of the brick's box */
            double c[3], q[3], idx[3];
            int k;
            for (k = 0; k < 3; k++) idx[k] = 0.5 * (lo[k] + hi[k]) + 0.37;
            if (oblique) { /* world = M index + origin */
                const double m[9] = { 1.0, 0.1, 0.0, -0.2, 1.1, 0.05, 0.0, 0.15, 1.6 }, o[3] = { 3.0, -7.5, 1.25 };
                for (k = 0; k < 3; k++) c[k] = o[k] + m[k] * idx[0] + m[3 + k] * idx[1] + m[6 + k] * idx[2];
            } else {
                const double sp[3] = { 1.0, 1.1, 1.6 };
                for (k = 0; k < 3; k++) c[k] = (idx[k] - 0.5 * (whole[k] - 1)) * sp[k];
            }
            memcpy(q, c, sizeof q);
            CHECK(vrc_volume_sample(b[i], q) == vrc_volume_sample(v, c));
        }
        REQUIRE_OK(vrc_cache_build(&bc[i], b[i], cam, &bo));
        entry[i] = (double *)malloc(sizeof(double) * W * H);
        CHECK_OK(vrc_brick_entry(entry[i], 0, b[i], cam, &bo));
        REQUIRE_OK(vrc_image_create(&pi[i], W, H));
        CHECK_OK(vrc_composite(pi[i], bc[i], tf, &co));
    }
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            size_t nw = 0, total = 0, nb, j;
            int used[NB] = { 0 }, parts = 0;
            double last_entry = -HUGE_VAL;
            CHECK_OK(vrc_cache_read_ray16(wc, x, y, wi_idx, wd, wr, MAXS, &nw));
            /* the bricks in entry order, each once: their samples follow on */
            for (;;) {
                int next = -1;
                for (i = 0; i < NB; i++)
                    if (!used[i] && entry[i][y * W + x] < HUGE_VAL &&
                        (next < 0 || entry[i][y * W + x] < entry[next][y * W + x]))
                        next = i;
                if (next < 0) break;
                used[next] = 1;
                if (!(entry[next][y * W + x] > last_entry)) bad_rays++;
                last_entry = entry[next][y * W + x];
                CHECK_OK(vrc_cache_read_ray16(bc[next], x, y, bi_idx, bd, br, MAXS, &nb));
                if (nb) parts++;
                for (j = 0; j < nb; j++, total++)
                    if (total >= nw || bi_idx[j] != wi_idx[total] || bd[j] != wd[total] ||
                        memcmp(br + 2 * j, wr + 2 * total, 2) != 0) {
                        bad_rays++;
                        break;
                    }
            }
            if (total != nw) bad_rays++;
            rays_split += parts > 1;
            /* a brick the ray never enters stores nothing for it */
            for (i = 0; i < NB; i++)
                if (!used[i]) {
                    CHECK_OK(vrc_cache_read_ray16(bc[i], x, y, NULL, NULL, NULL, 0, &nb));
                    if (nb) bad_rays++;
                }
        }
    CHECK(bad_rays == 0);
    CHECK(rays_split > W * H / 8); /* many rays cross a brick border */
    /* partial images, merged in entry order */
    REQUIRE_OK(vrc_image_create(&wi, W, H));
    REQUIRE_OK(vrc_image_create(&merged, W, H));
    REQUIRE_OK(vrc_image_create(&early, W, H));
    CHECK_OK(vrc_composite(wi, wc, tf, &co));
    CHECK_OK(vrc_composite(early, wc, tf, NULL));
    CHECK_OK(vrc_partials_merge(merged, (const vrc_image *const *)pi, (const double *const *)entry, NB, NULL));
    for (px = 0; px < 4u * W * H; px++) {
        float d = fabsf(vrc_image_data_const(wi)[px] - vrc_image_data_const(merged)[px]);
        float e = fabsf(vrc_image_data_const(wi)[px] - vrc_image_data_const(early)[px]);
        if (d > worst) worst = d;
        if (e > early_diff) early_diff = e;
    }
    printf("bricks (oblique %d, ortho %d, storage %u, flags %u): merged vs whole max |diff| %.3g (bound %.3g); "
           "early termination changes %.3g\n", oblique, ortho, (unsigned)storage, (unsigned)flags, (double)worst, (double)MERGE_BOUND,
           (double)early_diff);
    CHECK(worst <= MERGE_BOUND);
    CHECK(early_diff > 10 * MERGE_BOUND); /* the bound is tighter than early termination's effect */
    {   /* the order matters: back to front is far off */
        double *rev[NB];
        float off = 0.0f;
        for (i = 0; i < NB; i++) {
            rev[i] = (double *)malloc(sizeof(double) * W * H);
            for (px = 0; px < (size_t)W * H; px++) rev[i][px] = -entry[i][px];
        }
        CHECK_OK(vrc_partials_merge(merged, (const vrc_image *const *)pi, (const double *const *)rev, NB, NULL));
        for (px = 0; px < 4u * W * H; px++) {
            float d = fabsf(vrc_image_data_const(wi)[px] - vrc_image_data_const(merged)[px]);
            if (d > off) off = d;
        }
        CHECK(off > 0.01f);
        for (i = 0; i < NB; i++) free(rev[i]);
    }
    for (i = 0; i < NB; i++) {
        vrc_image_free(pi[i]);
        vrc_cache_free(bc[i]);
        vrc_volume_free(b[i]);
        free(entry[i]);
    }
    vrc_image_free(wi);
    vrc_image_free(merged);
    vrc_image_free(early);
    vrc_cache_free(wc);
    vrc_tf_free(tf);
    vrc_camera_free(cam);
    vrc_volume_free(v);
    free(wi_idx);
    free(bi_idx);
    free(wd);
    free(bd);
    free(wr);
    free(br);
}

static void test_errors(void)
{
    vrc_volume *v = whole_volume(0), *bv;
    vrc_camera *cam = make_camera(v, 0), *tile = NULL;
    vrc_volume_region r = VRC_VOLUME_REGION_INIT;
    vrc_image *a, *bimg;
    const vrc_image *parts[2];
    const double *ents[2];
    double *e = (double *)calloc((size_t)W * H, sizeof(double));
    int32_t rect[4] = { 40, 0, 5, 4 }, lo[3] = { 10, 0, 0 }, hi[3] = { 20, NY - 1, NZ - 1 };
    vrc_result rc;
    CHECK_RC(vrc_camera_crop(&tile, cam, rect), VRC_EINVAL); /* past the right edge */
    CHECK(tile == NULL);
    rect[0] = 0;
    rect[2] = 0;
    CHECK_RC(vrc_camera_crop(&tile, cam, rect), VRC_EINVAL);
    CHECK_RC(vrc_camera_crop(&tile, NULL, rect), VRC_EINVAL);
    CHECK(vrc_camera_crop_rect(cam, NULL, NULL) == 0);
    CHECK_RC(vrc_volume_region_init(&r, VRC_VOLUME_REGION_VERSION + 1), VRC_EVERSION);
    CHECK_OK(vrc_volume_region_init(&r, VRC_VOLUME_REGION_VERSION));
    /* the whole as a region of itself without a border to cut: fine */
    r.whole_dims[0] = NX;
    r.whole_dims[1] = NY;
    r.whole_dims[2] = NZ;
    r.box_hi[0] = NX - 1;
    r.box_hi[1] = NY - 1;
    r.box_hi[2] = NZ - 1;
    r.box_lo[0] = 5;
    r.box_hi[0] = 5; /* empty */
    CHECK_RC(vrc_volume_set_region(v, &r), VRC_EINVAL);
    r.box_hi[0] = NX; /* past the whole */
    CHECK_RC(vrc_volume_set_region(v, &r), VRC_EINVAL);
    r.box_hi[0] = NX - 1;
    r.offset[1] = 1; /* the voxels would stick out of the whole */
    CHECK_RC(vrc_volume_set_region(v, &r), VRC_EINVAL);
    r.offset[1] = 0;
    r.flags = 1;
    CHECK_RC(vrc_volume_set_region(v, &r), VRC_EINVAL);
    r.flags = 0;
    CHECK_RC(vrc_volume_set_region(NULL, &r), VRC_EINVAL);
    /* a brick without its border voxel below: refused */
    bv = brick_volume(lo, hi, 0, &rc);
    CHECK_OK(rc);
    r.whole_dims[0] = NX;
    r.offset[0] = 9;
    r.box_lo[0] = 9; /* needs voxel 8 */
    r.box_hi[0] = 20;
    CHECK_RC(vrc_volume_set_region(bv, &r), VRC_EINVAL);
    r.box_lo[0] = 10;
    r.box_hi[0] = 21; /* needs voxel 22 */
    CHECK_RC(vrc_volume_set_region(bv, &r), VRC_EINVAL);
    vrc_volume_free(bv);
    CHECK_RC(vrc_brick_entry(NULL, 0, v, cam, NULL), VRC_EINVAL);
    CHECK_RC(vrc_brick_entry(e, W - 1, v, cam, NULL), VRC_EINVAL);
    CHECK_OK(vrc_brick_entry(e, 0, v, cam, NULL)); /* no region: the ray's first sample */
    REQUIRE_OK(vrc_image_create(&a, W, H));
    REQUIRE_OK(vrc_image_create(&bimg, W, H + 1));
    parts[0] = a;
    parts[1] = bimg;
    ents[0] = e;
    ents[1] = e;
    CHECK_RC(vrc_partials_merge(a, parts, ents, 2, NULL), VRC_EMISMATCH);
    CHECK_RC(vrc_partials_merge(a, parts, ents, 0, NULL), VRC_EINVAL);
    CHECK_RC(vrc_partials_merge(NULL, parts, ents, 1, NULL), VRC_EINVAL);
    ents[0] = NULL;
    CHECK_RC(vrc_partials_merge(a, parts, ents, 1, NULL), VRC_EINVAL);
    {   /* one partial, a background: C + (1 - A) * bg */
        float bg[4] = { 0.5f, 0.25f, 0.0f, 1.0f };
        float *pa = vrc_image_data(a);
        pa[0] = 0.2f;
        pa[3] = 0.4f;
        ents[0] = e;
        CHECK_OK(vrc_partials_merge(a, parts, ents, 1, bg));
        CHECK(fabsf(pa[0] - (0.2f + 0.6f * 0.5f)) < 1e-6f && fabsf(pa[3] - 1.0f) < 1e-6f);
    }
    vrc_image_free(a);
    vrc_image_free(bimg);
    free(e);
    vrc_camera_free(cam);
    vrc_volume_free(v);
}

/* Gradient magnitudes of a brick: refused until the host sets the whole
 * volume's scale, then the brick's codes are the whole's, sample by sample. */
static void test_brick_gradient_magnitude(void)
{
    const int32_t lo[3] = { 9, 0, 5 }, hi[3] = { NX - 1, 17, NZ - 1 };
    vrc_volume *v = whole_volume(1), *b;
    vrc_camera *cam = make_camera(v, 0);
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_cache *wc, *bc;
    uint32_t *wi = (uint32_t *)malloc(MAXS * 4), *bi = (uint32_t *)malloc(MAXS * 4);
    uint8_t *wg = (uint8_t *)malloc(MAXS), *bg = (uint8_t *)malloc(MAXS);
    double whole_max = 0.0, cache_max = 0.0;
    size_t compared = 0, differing = 0;
    int x, y;
    vrc_result rc;
    bo.flags = VRC_BUILD_GRADIENT_MAGNITUDE;
    REQUIRE_OK(vrc_cache_build(&wc, v, cam, &bo));
    CHECK_OK(vrc_volume_gradient_max(v, &whole_max));
    b = brick_volume(lo, hi, 1, &rc);
    CHECK_OK(rc);
    CHECK_RC(vrc_cache_build(&bc, b, cam, &bo), VRC_EUNSUPPORTED);
    CHECK(strstr(vrc_error_message(), "vrc_volume_set_gradient_max") != NULL);
    {   /* entry distances need no gradient scale: the same options pass there */
        double *e = (double *)malloc(sizeof(double) * W * H);
        CHECK_OK(vrc_brick_entry(e, 0, b, cam, &bo));
        free(e);
    }
    CHECK_RC(vrc_volume_set_gradient_max(b, -1.0), VRC_EINVAL);
    CHECK_RC(vrc_volume_set_gradient_max(b, HUGE_VAL), VRC_EINVAL);
    CHECK_RC(vrc_volume_set_gradient_max(NULL, 1.0), VRC_EINVAL);
    {   /* The whole's gmax is the largest of its bricks' (two halves in x).
         * Voxels alternating in x (0, A, 0, A, ...) with A rising and falling
         * slowly: central differences are small, but at a brick's border
         * voxel the one-sided difference is about A, so a brick counting its
         * border voxels would report far more than the whole. */
        static uint8_t saved[NX * NY * NZ];
        const int32_t lo0[3] = { 0, 0, 0 }, hi0[3] = { 20, NY - 1, NZ - 1 };
        const int32_t lo1[3] = { 20, 0, 0 }, hi1[3] = { NX - 1, NY - 1, NZ - 1 };
        vrc_volume *wz, *h0, *h1;
        double m0 = -1.0, m1 = -1.0, mw = -1.0;
        int i;
        memcpy(saved, voxels, sizeof saved);
        for (i = 0; i < NX * NY * NZ; i++) {
            int xi = i % NX;
            double amp = 255.0 * (1.0 - fabs(xi - 20.0) / 16.0);
            voxels[i] = (uint8_t)(xi % 2 && amp > 0.0 ? amp : 0.0);
        }
        wz = whole_volume(0);
        h0 = brick_volume(lo0, hi0, 0, &rc);
        CHECK_OK(rc);
        h1 = brick_volume(lo1, hi1, 0, &rc);
        CHECK_OK(rc);
        CHECK_OK(vrc_volume_gradient_max(wz, &mw));
        CHECK_OK(vrc_volume_gradient_max(h0, &m0));
        CHECK_OK(vrc_volume_gradient_max(h1, &m1));
        CHECK(mw > 0.0 && m0 <= mw && m1 <= mw && (m0 > m1 ? m0 : m1) == mw);
        {   /* gmax is in world units: twice the spacing, half the gmax */
            vrc_volume_geometry g = VRC_VOLUME_GEOMETRY_INIT;
            double m2 = -1.0;
            CHECK_OK(vrc_volume_get_geometry(wz, &g));
            for (i = 0; i < 9; i++) g.directions[i] *= 2.0;
            CHECK_OK(vrc_volume_set_geometry(wz, &g));
            CHECK_OK(vrc_volume_gradient_max(wz, &m2));
            CHECK(fabs(m2 - 0.5 * mw) <= 1e-6 * mw);
        }
        vrc_volume_free(wz);
        vrc_volume_free(h0);
        vrc_volume_free(h1);
        memcpy(voxels, saved, sizeof saved);
    }
    CHECK_OK(vrc_volume_set_gradient_max(b, whole_max));
    REQUIRE_OK(vrc_cache_build(&bc, b, cam, &bo));
    CHECK_OK(vrc_cache_gradient_max(bc, &cache_max));
    CHECK(cache_max == (double)(float)whole_max);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            size_t nw = 0, nb = 0, i = 0, j;
            CHECK_OK(vrc_cache_read_ray_gm(wc, x, y, wi, NULL, NULL, wg, MAXS, &nw));
            CHECK_OK(vrc_cache_read_ray_gm(bc, x, y, bi, NULL, NULL, bg, MAXS, &nb));
            for (j = 0; j < nb; j++) { /* the brick's samples are some of the whole's, in order */
                while (i < nw && wi[i] != bi[j]) i++;
                if (i == nw) { differing++; break; }
                compared++;
                if (wg[i] != bg[j]) differing++;
            }
        }
    CHECK(compared > 1000);
    CHECK(differing == 0);
    vrc_cache_free(bc);
    vrc_cache_free(wc);
    vrc_volume_free(b);
    vrc_camera_free(cam);
    vrc_volume_free(v);
    free(wi);
    free(bi);
    free(wg);
    free(bg);
}

int main(void)
{
    make_voxels();
    test_tiles(0, 0);
    test_tiles(1, 1);
    test_tiles(0, 2);
    test_bricks(0, 0, VRC_STORAGE_PRESHADE, 0);
    test_bricks(0, 1, VRC_STORAGE_REFLECTION_CUBE, 0);
    test_bricks(1, 0, VRC_STORAGE_PRESHADE, 0);
    test_bricks(1, 1, VRC_STORAGE_PRESHADE, VRC_BUILD_LAZY_SHADING); /* shaded on first read, from the brick */
    jitter_seed = 12345; /* jittered sampling: each ray's start moves by its whole-view pixel's fraction */
    test_tiles(0, 0);
    test_bricks(0, 0, VRC_STORAGE_PRESHADE, 0);
    test_bricks(1, 1, VRC_STORAGE_PRESHADE, VRC_BUILD_LAZY_SHADING);
    jitter_seed = 0;
    test_brick_gradient_magnitude();
    test_errors();
    return check_report("test_distributed");
}
