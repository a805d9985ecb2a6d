/* tests/test_progressive.c - vrc/progressive.h through the public API: a
 * composite state's updates equal full composites bit for bit over many
 * random narrow TF edits (every storage, encoding, depth, lazy shading,
 * thread count, a rectangle) and recomposite fewer rays than a full
 * composite, but every ray of a new image, even one at a freed one's
 * addresses; a coarse pass plus its refinement equals a full composite, and
 * the coarse pass alone fills each pixel of its rectangle from its nearest
 * composited ray and leaves the others; the grid-only coarse pass gives the
 * full composite's pixels at the grid rays; a coarse view is its coarse
 * cache's composite, each ray filling its block, and a tile's is that part
 * of the whole view's; none takes options with depth out. */
#define _POSIX_C_SOURCE 200809L
#include "check.h"
#include <math.h>

#define W 44
#define H 36
#define TABLE 256

static int same(const vrc_image *a, const vrc_image *b)
{
    return memcmp(vrc_image_data_const(a), vrc_image_data_const(b), (size_t)W * H * 4 * sizeof(float)) == 0;
}

/* A random table: colour ramps, opacity 0 on random bands (so segments are
 * skipped), else up to 1 per unit length (so rays terminate). */
static void random_table(float *t)
{
    int q;
    for (q = 0; q < TABLE; q++) {
        t[4 * q] = (float)check_rand();
        t[4 * q + 1] = (float)q / (TABLE - 1);
        t[4 * q + 2] = (float)check_rand();
        t[4 * q + 3] = q < 40 || (q / 16) % 3 == 1 ? 0.0f : (float)check_rand();
    }
}

/* Change up to 10 entries from a random one: a new colour, and a new
 * opacity (sometimes 0) unless the edit changes the colour only. */
static void narrow_edit(float *t)
{
    int a = (int)(check_rand() * TABLE), w = 1 + (int)(check_rand() * 10), q;
    int colour_only = check_rand() < 0.3;
    for (q = a; q < a + w && q < TABLE; q++) {
        t[4 * q] = (float)check_rand();
        if (!colour_only) t[4 * q + 3] = check_rand() < 0.3 ? 0.0f : (float)check_rand();
    }
}

/* A new opacity for entry q: 0 at times (its segments then skipped), else
 * up to 1 (rays then end sooner or later). */
static void t_opacity(float *t, int q)
{
    t[4 * q + 3] = check_rand() < 0.25 ? 0.0f : (float)check_rand();
}

static void check_state(const vrc_cache *c, const char *what)
{
    static float table[4 * TABLE];
    vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_composite_state *st = NULL;
    vrc_image *img = NULL, *full = NULL;
    uint64_t changed = 0, total_changed = 0, edits = 0;
    int e, fails = 0;
    REQUIRE_OK(vrc_image_create(&img, W, H));
    REQUIRE_OK(vrc_image_create(&full, W, H));
    random_table(table);
    for (e = 0; e < 40; e++) {
        vrc_tf *tf = NULL;
        opts.threads = 1 + e % 3;
        if (e == 0) REQUIRE_OK(vrc_composite_state_create(&st, c, &opts));
        if (e > 0) narrow_edit(table);
        REQUIRE_OK(vrc_tf_create(&tf, table, TABLE));
        CHECK_OK(vrc_composite_state_update(st, img, tf, &changed));
        CHECK_OK(vrc_composite(full, c, tf, &opts));
        if (!same(img, full)) fails++;
        if (e == 0) CHECK(changed == (uint64_t)W * H);
        else {
            total_changed += changed;
            edits++;
        }
        if (e == 20) { /* the same TF again: nothing to do */
            CHECK_OK(vrc_composite_state_update(st, img, tf, &changed));
            CHECK(changed == 0);
            CHECK(same(img, full));
        }
        vrc_tf_free(tf);
    }
    if (fails) fprintf(stderr, "%s: %d of 40 updates differ from a full composite\n", what, fails);
    CHECK(fails == 0);
    /* narrow edits touch some rays, not all of them every time */
    CHECK(total_changed > 0 && total_changed < edits * W * H);
    /* after a reset, a full composite again */
    vrc_composite_state_reset(st);
    {
        vrc_tf *tf = NULL;
        REQUIRE_OK(vrc_tf_create(&tf, table, TABLE));
        CHECK_OK(vrc_composite_state_update(st, img, tf, &changed));
        CHECK(changed == (uint64_t)W * H);
        vrc_tf_free(tf);
    }
    vrc_composite_state_free(st);
    vrc_image_free(img);
    vrc_image_free(full);
}

/* A drag: frame after frame, edits of the same few levels (the state
 * resumes rays from where they stood before those levels), now and then
 * one elsewhere or wider (it records anew), the state on 3 threads, the
 * SSE2 and the scalar step in turn (a record made by one, resumed by the
 * other): every update equals a full composite (on 1 to 3 threads). */
static void check_drag(const vrc_cache *c, const char *what)
{
    static float table[4 * TABLE];
    vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_composite_state *st = NULL;
    vrc_image *img = NULL, *full = NULL;
    int f, fails = 0, at = 60, width = 6;
    REQUIRE_OK(vrc_image_create(&img, W, H));
    REQUIRE_OK(vrc_image_create(&full, W, H));
    opts.threads = 3;
    REQUIRE_OK(vrc_composite_state_create(&st, c, &opts));
    random_table(table);
    for (f = 0; f < 30; f++) {
        vrc_tf *tf = NULL;
        int q;
        if (f == 10 || f == 20) at = 40 + (int)(check_rand() * 150); /* another control point */
        if (f == 15) width = 12;                                    /* wider: records anew */
        if (f > 0)
            for (q = at; q < at + width && q < TABLE; q++) {
                if (f % 5 != 3) t_opacity(table, q);
                table[4 * q] = (float)check_rand();
            }
        opts.threads = 1 + f % 3;
        if (f % 4 == 2) setenv("VRC_SCALAR", "1", 1);
        else unsetenv("VRC_SCALAR");
        /* the loops' SSE2 build on an AVX2 CPU: the frames mix all three */
        if (f % 4 == 3) setenv("VRC_NO_AVX2", "1", 1);
        else unsetenv("VRC_NO_AVX2");
        REQUIRE_OK(vrc_tf_create(&tf, table, TABLE));
        CHECK_OK(vrc_composite_state_update(st, img, tf, NULL));
        CHECK_OK(vrc_composite(full, c, tf, &opts));
        if (!same(img, full)) fails++;
        vrc_tf_free(tf);
    }
    unsetenv("VRC_SCALAR");
    unsetenv("VRC_NO_AVX2");
    if (fails) fprintf(stderr, "%s: %d of 30 frames of a drag differ from a full composite\n", what, fails);
    CHECK(fails == 0);
    vrc_composite_state_free(st);
    vrc_image_free(img);
    vrc_image_free(full);
}

/* The coarse passes of a drag through a state (vrc_composite_state_update_coarse):
 * edits of a few levels frame after frame, at k = 4, then k = 2, a full
 * update and a reset between them, on 1 to 3 threads, the SSE2 and the
 * scalar step in turn, the whole image or a rectangle: every frame equals
 * vrc_composite_coarse's with the same options, a full update
 * vrc_composite's; after the first pass at a k a frame composites fewer
 * rays than the grid has, and the same TF again none. */
static void check_coarse_drag(const vrc_cache *c, const char *what, int with_rect)
{
    static float table[4 * TABLE];
    vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_composite_state *st = NULL;
    vrc_image *img = NULL, *ref = NULL;
    int f, fails = 0, at = 70, width = 8;
    uint64_t changed = 0, fewer = 0;
    if (with_rect) {
        opts.rect[0] = 3;
        opts.rect[1] = 5;
        opts.rect[2] = 23;
        opts.rect[3] = 18;
    }
    REQUIRE_OK(vrc_image_create(&img, W, H));
    REQUIRE_OK(vrc_image_create(&ref, W, H));
    REQUIRE_OK(vrc_composite_state_create(&st, c, &opts));
    random_table(table);
    for (f = 0; f < 32; f++) {
        const int32_t k = f < 16 ? 4 : 2, rw = with_rect ? 23 : W, rh = with_rect ? 18 : H;
        const uint64_t grid = (uint64_t)((rw - 1) / k + 1) * (uint64_t)((rh - 1) / k + 1);
        vrc_tf *tf = NULL;
        int q;
        if (f == 12) at = 40 + (int)(check_rand() * 150); /* another control point */
        if (f > 0 && f != 8)
            for (q = at; q < at + width && q < TABLE; q++) {
                t_opacity(table, q);
                table[4 * q] = (float)check_rand();
            }
        opts.threads = 1 + f % 3;
        if (f % 4 == 1) setenv("VRC_SCALAR", "1", 1);
        else unsetenv("VRC_SCALAR");
        if (f % 4 == 3) setenv("VRC_NO_AVX2", "1", 1);
        else unsetenv("VRC_NO_AVX2");
        if (f == 24) vrc_composite_state_reset(st);
        REQUIRE_OK(vrc_tf_create(&tf, table, TABLE));
        if (f == 10 || f == 28) { /* a release: the full image, every ray */
            CHECK_OK(vrc_composite_state_update(st, img, tf, &changed));
            CHECK_OK(vrc_composite(ref, c, tf, &opts));
            CHECK(changed == (uint64_t)rw * (uint64_t)rh);
        } else {
            CHECK_OK(vrc_composite_state_update_coarse(st, img, tf, k, &changed));
            CHECK_OK(vrc_composite_coarse(ref, c, tf, k, &opts));
            if (f == 0 || f == 11 || f == 16 || f == 24 || f == 29) CHECK(changed == grid); /* a whole pass */
            else {
                CHECK(changed <= grid);
                if (changed < grid) fewer++;
            }
            if (f == 8) CHECK(changed == 0); /* the same TF again */
        }
        if (!same(img, ref)) fails++;
        vrc_tf_free(tf);
    }
    unsetenv("VRC_SCALAR");
    unsetenv("VRC_NO_AVX2");
    if (fails) fprintf(stderr, "%s%s: %d of 32 coarse drag frames differ\n", what, with_rect ? ", rect" : "", fails);
    CHECK(fails == 0);
    CHECK(fewer > 0);
    CHECK_RC(vrc_composite_state_update_coarse(st, img, NULL, 4, NULL), VRC_EINVAL);
    CHECK_RC(vrc_composite_state_update_coarse(st, img, NULL, 1, NULL), VRC_EINVAL);
    {
        vrc_tf *tf = NULL;
        REQUIRE_OK(vrc_tf_create(&tf, table, TABLE));
        CHECK_RC(vrc_composite_state_update_coarse(st, img, tf, 0, NULL), VRC_EINVAL);
        CHECK_RC(vrc_composite_state_update_coarse(st, img, tf, 17, NULL), VRC_EINVAL);
        CHECK_RC(vrc_composite_state_update_coarse(NULL, img, tf, 4, NULL), VRC_EINVAL);
        vrc_tf_free(tf);
    }
    vrc_composite_state_free(st);
    vrc_image_free(img);
    vrc_image_free(ref);
}

static void check_state_rect(const vrc_cache *c)
{
    static float table[4 * TABLE];
    vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_composite_state *st = NULL;
    vrc_image *img = NULL, *full = NULL;
    uint64_t changed = 0;
    int e;
    opts.rect[0] = 5;
    opts.rect[1] = 3;
    opts.rect[2] = 20;
    opts.rect[3] = 17;
    REQUIRE_OK(vrc_image_create(&img, W, H));
    REQUIRE_OK(vrc_image_create(&full, W, H));
    REQUIRE_OK(vrc_composite_state_create(&st, c, &opts));
    random_table(table);
    for (e = 0; e < 10; e++) {
        vrc_tf *tf = NULL;
        if (e > 0) narrow_edit(table);
        REQUIRE_OK(vrc_tf_create(&tf, table, TABLE));
        CHECK_OK(vrc_composite_state_update(st, img, tf, &changed));
        CHECK_OK(vrc_composite(full, c, tf, &opts));
        CHECK(same(img, full));
        CHECK(changed <= 20 * 17);
        vrc_tf_free(tf);
    }
    vrc_composite_state_free(st);
    vrc_image_free(img);
    vrc_image_free(full);
}

/* A host that frees its image and makes a new one each frame: the new
 * image (cleared) is another image, whose every ray the update composites,
 * even when the allocator hands it the freed one's addresses (glibc does
 * within a few rounds; the state once knew images by address). */
static void check_state_new_image(const vrc_cache *c, const vrc_tf *tf)
{
    vrc_composite_state *st = NULL;
    vrc_image *img = NULL, *full = NULL;
    uint64_t changed = 0;
    int round;
    REQUIRE_OK(vrc_image_create(&full, W, H));
    CHECK_OK(vrc_composite(full, c, tf, NULL));
    REQUIRE_OK(vrc_composite_state_create(&st, c, NULL));
    for (round = 0; round < 16; round++) {
        vrc_image_free(img);
        REQUIRE_OK(vrc_image_create(&img, W, H));
        CHECK_OK(vrc_composite_state_update(st, img, tf, &changed));
        CHECK(changed == (uint64_t)W * H);
        CHECK(same(img, full));
    }
    vrc_composite_state_free(st);
    vrc_image_free(img);
    vrc_image_free(full);
}

/* Pixels of the coarse pass `p` of rect r (x, y, w, h) at k that are not
 * the full composite `f`'s at their nearest grid ray (the lower one on a
 * tie, clamped to the last), plus those outside r that are not `outside`. */
static int32_t coarse_bad(const float *p, const float *f, const int32_t r[4], int32_t k, float outside)
{
    int32_t x, y, bad = 0;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            int32_t dx = x - r[0], dy = y - r[1], gx, gy, i;
            if (dx < 0 || dy < 0 || dx >= r[2] || dy >= r[3]) {
                for (i = 0; i < 4; i++) bad += p[4 * (y * W + x) + i] != outside;
                continue;
            }
            gx = (dx + (k - 1) / 2) / k * k;
            gy = (dy + (k - 1) / 2) / k * k;
            if (gx > (r[2] - 1) / k * k) gx = (r[2] - 1) / k * k;
            if (gy > (r[3] - 1) / k * k) gy = (r[3] - 1) / k * k;
            if (memcmp(p + 4 * (y * W + x), f + 4 * ((r[1] + gy) * W + r[0] + gx), 4 * sizeof(float)) != 0) bad++;
        }
    return bad;
}

static void fill(vrc_image *img, float v)
{
    float *p = vrc_image_data(img);
    size_t i, n = (size_t)vrc_image_width(img) * (size_t)vrc_image_height(img) * 4;
    for (i = 0; i < n; i++) p[i] = v;
}

static void check_progressive(const vrc_cache *c, const vrc_tf *tf)
{
    vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_image *img = NULL, *full = NULL;
    static const int32_t whole[4] = { 0, 0, W, H }, rect_k[3] = { 2, 5, 16 };
    int32_t k, threads, i;
    REQUIRE_OK(vrc_image_create(&img, W, H));
    REQUIRE_OK(vrc_image_create(&full, W, H));
    for (threads = 1; threads <= 3; threads++)
        for (k = 2; k <= 5; k++) {
            opts.threads = threads;
            CHECK_OK(vrc_composite(full, c, tf, &opts));
            CHECK_OK(vrc_composite_coarse(img, c, tf, k, &opts));
            CHECK(coarse_bad(vrc_image_data(img), vrc_image_data(full), whole, k, 0.0f) == 0);
            CHECK_OK(vrc_composite_refine(img, c, tf, k, &opts));
            CHECK(same(img, full));
        }
    /* a rectangle: the coarse pass fills it from its own grid and leaves
     * the pixels outside it; refine after coarse equals a full composite */
    opts.rect[0] = 3;
    opts.rect[1] = 7;
    opts.rect[2] = 31;
    opts.rect[3] = 22;
    for (i = 0; i < 3; i++) {
        k = rect_k[i];
        fill(img, 0.25f);
        fill(full, 0.25f);
        CHECK_OK(vrc_composite(full, c, tf, &opts));
        CHECK_OK(vrc_composite_coarse(img, c, tf, k, &opts));
        CHECK(coarse_bad(vrc_image_data(img), vrc_image_data(full), opts.rect, k, 0.25f) == 0);
        CHECK(!same(img, full)); /* the coarse pass alone is not the image */
        CHECK_OK(vrc_composite_refine(img, c, tf, k, &opts));
        CHECK(same(img, full));
    }
    CHECK_RC(vrc_composite_coarse(img, c, tf, 1, &opts), VRC_EINVAL);
    CHECK_RC(vrc_composite_refine(img, c, tf, 17, &opts), VRC_EINVAL);
    vrc_image_free(img);
    vrc_image_free(full);
}

/* The grid-only coarse pass: pixel (i, j) is the full composite's ray
 * (x0 + i k, y0 + j k), bit for bit, for the whole image and a rectangle,
 * on 1 and 2 threads; the grid image must be the rectangle's grid size. */
static void check_coarse_grid(const vrc_cache *c, const vrc_tf *tf)
{
    static const int32_t ks[] = { 2, 3, 4, 16 };
    static const int32_t rects[2][4] = { { 0, 0, 0, 0 }, { 3, 7, 31, 22 } };
    vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_image *full = NULL, *grid = NULL, *wrong = NULL;
    size_t ki, ri;
    int32_t threads;
    REQUIRE_OK(vrc_image_create(&full, W, H));
    for (ri = 0; ri < 2; ri++)
        for (ki = 0; ki < sizeof ks / sizeof ks[0]; ki++)
            for (threads = 1; threads <= 2; threads++) {
                const int32_t k = ks[ki], *r = rects[ri];
                const int32_t x0 = r[0], y0 = r[1], w = r[2] ? r[2] : W, h = r[3] ? r[3] : H;
                const int32_t gw = (w + k - 1) / k, gh = (h + k - 1) / k;
                int32_t i, j, bad = 0;
                memcpy(opts.rect, r, sizeof opts.rect);
                opts.threads = threads;
                REQUIRE_OK(vrc_image_create(&grid, gw, gh));
                CHECK_OK(vrc_composite(full, c, tf, &opts));
                CHECK_OK(vrc_composite_coarse_grid(grid, c, tf, k, &opts));
                for (j = 0; j < gh; j++)
                    for (i = 0; i < gw; i++)
                        if (memcmp(vrc_image_data(grid) + 4 * (j * gw + i),
                                   vrc_image_data(full) + 4 * ((y0 + j * k) * W + x0 + i * k), 4 * sizeof(float)) != 0)
                            bad++;
                if (bad) fprintf(stderr, "coarse grid k %d, rect %d, %d threads: %d pixels differ\n", (int)k, (int)ri,
                                 (int)threads, (int)bad);
                CHECK(bad == 0);
                /* one pixel too wide, one too high */
                REQUIRE_OK(vrc_image_create(&wrong, gw + 1, gh));
                CHECK_RC(vrc_composite_coarse_grid(wrong, c, tf, k, &opts), VRC_EMISMATCH);
                vrc_image_free(wrong);
                REQUIRE_OK(vrc_image_create(&wrong, gw, gh + 1));
                CHECK_RC(vrc_composite_coarse_grid(wrong, c, tf, k, &opts), VRC_EMISMATCH);
                vrc_image_free(wrong);
                vrc_image_free(grid);
            }
    /* the full-size image is not a grid; k outside 2 .. 16; NULLs */
    CHECK_RC(vrc_composite_coarse_grid(full, c, tf, 4, NULL), VRC_EMISMATCH);
    REQUIRE_OK(vrc_image_create(&grid, (W + 3) / 4, (H + 3) / 4));
    CHECK_RC(vrc_composite_coarse_grid(grid, c, tf, 1, NULL), VRC_EINVAL);
    CHECK_RC(vrc_composite_coarse_grid(grid, c, tf, 17, NULL), VRC_EINVAL);
    CHECK_RC(vrc_composite_coarse_grid(grid, c, tf, 0, NULL), VRC_EINVAL);
    CHECK_RC(vrc_composite_coarse_grid(NULL, c, tf, 4, NULL), VRC_EINVAL);
    CHECK_RC(vrc_composite_coarse_grid(grid, NULL, tf, 4, NULL), VRC_EINVAL);
    CHECK_RC(vrc_composite_coarse_grid(grid, c, NULL, 4, NULL), VRC_EINVAL);
    CHECK_OK(vrc_composite_coarse_grid(grid, c, tf, 4, NULL));
    vrc_image_free(grid);
    vrc_image_free(full);
}

/* A tile's coarse view is that part of the whole view's, pixel for pixel
 * (jittered too): its coarse rays are the whole coarse cache's. A tile off
 * the k grid has no such rays and is refused. */
static void check_coarse_crop(const vrc_volume *vol, const vrc_camera *cam, const vrc_tf *tf)
{
    static const int32_t rects[2][4] = { { 8, 12, 24, 20 }, { 20, 16, 24, 20 } }; /* inside; to the far corner */
    static const int32_t off_grid[4] = { 6, 12, 24, 20 };
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_cache *coarse = NULL;
    vrc_camera *tile = NULL;
    vrc_image *whole = NULL;
    const int32_t k = 4;
    size_t r;
    bo.flags = VRC_BUILD_JITTER;
    bo.jitter_seed = 7;
    REQUIRE_OK(vrc_image_create(&whole, W, H));
    REQUIRE_OK(vrc_cache_build_coarse(&coarse, vol, cam, k, &bo));
    CHECK_OK(vrc_composite_coarse_view(whole, coarse, tf, k, NULL));
    vrc_cache_free(coarse);
    for (r = 0; r < 2; r++) {
        const int32_t *rc = rects[r];
        vrc_image *img = NULL;
        int32_t y, bad = 0;
        REQUIRE_OK(vrc_camera_crop(&tile, cam, rc));
        REQUIRE_OK(vrc_image_create(&img, rc[2], rc[3]));
        REQUIRE_OK(vrc_cache_build_coarse(&coarse, vol, tile, k, &bo));
        CHECK_OK(vrc_composite_coarse_view(img, coarse, tf, k, NULL));
        for (y = 0; y < rc[3]; y++)
            bad += memcmp(vrc_image_data_const(img) + 4 * (size_t)y * (size_t)rc[2],
                          vrc_image_data_const(whole) + 4 * ((size_t)(rc[1] + y) * W + (size_t)rc[0]),
                          4 * sizeof(float) * (size_t)rc[2]) != 0;
        if (bad) fprintf(stderr, "coarse view of tile %d, %d: %d rows differ from the whole view's\n", (int)rc[0],
                         (int)rc[1], (int)bad);
        CHECK(bad == 0);
        vrc_cache_free(coarse);
        vrc_image_free(img);
        vrc_camera_free(tile);
    }
    REQUIRE_OK(vrc_camera_crop(&tile, cam, off_grid));
    coarse = NULL;
    CHECK_RC(vrc_cache_build_coarse(&coarse, vol, tile, k, &bo), VRC_EINVAL);
    CHECK(coarse == NULL);
    vrc_camera_free(tile);
    vrc_image_free(whole);
}

/* Depth in for a coarse view: the host's depth of the whole view, given
 * to vrc_cache_build_coarse, cuts each coarse ray at the depth of the
 * pixel its centre falls in. With a depth constant over each k x k block
 * that is the block's, so the coarse cache equals a build of the coarse
 * camera (an orbit at 1/k of the size) with one depth a block; given
 * bottom-up with a padded stride, the same. */
static void check_coarse_depth(const vrc_volume *vol, const vrc_tf *tf)
{
    enum { K = 4, CW = W / K, CH = H / K, STRIDE = W + 5 };
    static float full[H * W], flipped[H * STRIDE], blocks[CH * CW];
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_camera *cam = NULL, *small = NULL;
    vrc_cache *coarse = NULL, *direct = NULL, *undepthed = NULL;
    vrc_image *a = NULL, *b = NULL;
    vrc_cache_stats sa = VRC_CACHE_STATS_INIT, su = VRC_CACHE_STATS_INIT;
    double eye[3], dir[3], centre[3], dist = 0;
    int32_t x, y, i;
    co.width = W;
    co.height = H;
    REQUIRE_OK(vrc_camera_orbit(&cam, vol, 30, 20, 1.0, &co));
    co.width = CW;
    co.height = CH;
    REQUIRE_OK(vrc_camera_orbit(&small, vol, 30, 20, 1.0, &co));
    vrc_camera_ray(cam, W / 2.0, H / 2.0, eye, dir);
    vrc_volume_center(vol, centre);
    for (i = 0; i < 3; i++) dist += (eye[i] - centre[i]) * (eye[i] - centre[i]);
    dist = sqrt(dist);
    /* per block, from in front of the volume to behind it */
    for (y = 0; y < CH; y++)
        for (x = 0; x < CW; x++) blocks[y * CW + x] = (float)(dist * (0.7 + 0.6 * (double)((x * 7 + y * 3) % 11) / 10.0));
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            full[y * W + x] = blocks[(y / K) * CW + x / K];
            flipped[(H - 1 - y) * STRIDE + x] = full[y * W + x];
        }
    bo.depth_convention = VRC_DEPTH_DISTANCE;
    bo.depth = blocks;
    REQUIRE_OK(vrc_cache_build(&direct, vol, small, &bo));
    bo.depth = full;
    REQUIRE_OK(vrc_cache_build_coarse(&coarse, vol, cam, K, &bo));
    REQUIRE_OK(vrc_cache_build_coarse(&undepthed, vol, cam, K, NULL));
    CHECK_OK(vrc_cache_get_stats(&sa, coarse));
    CHECK_OK(vrc_cache_get_stats(&su, undepthed));
    CHECK(sa.width == CW && sa.height == CH);
    CHECK(sa.samples > 0 && sa.samples < su.samples); /* the depths cut some rays, not all */
    REQUIRE_OK(vrc_image_create(&a, CW, CH));
    REQUIRE_OK(vrc_image_create(&b, CW, CH));
    CHECK_OK(vrc_composite(a, coarse, tf, NULL));
    CHECK_OK(vrc_composite(b, direct, tf, NULL));
    CHECK(memcmp(vrc_image_data_const(a), vrc_image_data_const(b), sizeof(float) * 4 * CW * CH) == 0);
    vrc_cache_free(coarse);
    bo.depth = flipped;
    bo.depth_flags = VRC_DEPTH_BOTTOM_UP;
    bo.depth_stride = STRIDE;
    REQUIRE_OK(vrc_cache_build_coarse(&coarse, vol, cam, K, &bo));
    CHECK_OK(vrc_composite(a, coarse, tf, NULL));
    CHECK(memcmp(vrc_image_data_const(a), vrc_image_data_const(b), sizeof(float) * 4 * CW * CH) == 0);
    vrc_cache_free(coarse);
    coarse = NULL;
    bo.depth_stride = W - 1;
    CHECK_RC(vrc_cache_build_coarse(&coarse, vol, cam, K, &bo), VRC_EINVAL);
    CHECK(coarse == NULL);
    vrc_image_free(b);
    vrc_image_free(a);
    vrc_cache_free(undepthed);
    vrc_cache_free(direct);
    vrc_camera_free(small);
    vrc_camera_free(cam);
}

/* Options with depth out: the progressive paths write no depth, so they
 * refuse them rather than return with the host's depth image unwritten
 * (or, a coarse view, written at the coarse cache's size). */
static void check_no_depth_out(const vrc_volume *vol, const vrc_camera *cam, const vrc_tf *tf)
{
    static float depth[W * H];
    vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_composite_state *st = NULL;
    vrc_cache *c = NULL, *coarse = NULL;
    vrc_image *img = NULL, *grid = NULL;
    int i, untouched = 1;
    for (i = 0; i < W * H; i++) depth[i] = 7.0f;
    opts.depth_out = depth;
    opts.depth_convention = VRC_DEPTH_DISTANCE;
    REQUIRE_OK(vrc_cache_build(&c, vol, cam, NULL));
    REQUIRE_OK(vrc_cache_build_coarse(&coarse, vol, cam, 4, NULL));
    REQUIRE_OK(vrc_image_create(&img, W, H));
    REQUIRE_OK(vrc_image_create(&grid, (W + 3) / 4, (H + 3) / 4));
    CHECK_RC(vrc_composite_coarse(img, c, tf, 4, &opts), VRC_EUNSUPPORTED);
    CHECK_RC(vrc_composite_refine(img, c, tf, 4, &opts), VRC_EUNSUPPORTED);
    CHECK_RC(vrc_composite_coarse_grid(grid, c, tf, 4, &opts), VRC_EUNSUPPORTED);
    CHECK_RC(vrc_composite_coarse_view(img, coarse, tf, 4, &opts), VRC_EUNSUPPORTED);
    CHECK_RC(vrc_composite_state_create(&st, c, &opts), VRC_EUNSUPPORTED);
    CHECK(st == NULL);
    for (i = 0; i < W * H; i++) untouched &= depth[i] == 7.0f;
    CHECK(untouched);
    CHECK_OK(vrc_composite(img, c, tf, &opts)); /* where depth out is written */
    CHECK(depth[(H / 2) * W + W / 2] != 7.0f);
    vrc_composite_state_free(st);
    vrc_image_free(grid);
    vrc_image_free(img);
    vrc_cache_free(coarse);
    vrc_cache_free(c);
}

static void check_coarse_view(const vrc_volume *vol, const vrc_camera *cam, const vrc_tf *tf)
{
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_cache *coarse = NULL;
    vrc_image *img = NULL, *small = NULL;
    vrc_cache_stats st = VRC_CACHE_STATS_INIT;
    int32_t x, y, bad = 0;
    const int32_t k = 4;
    bo.flags = VRC_BUILD_LAZY_SHADING;
    REQUIRE_OK(vrc_image_create(&img, W, H));
    REQUIRE_OK(vrc_cache_build_coarse(&coarse, vol, cam, k, &bo));
    CHECK_OK(vrc_cache_get_stats(&st, coarse));
    CHECK(st.width == (W + k - 1) / k && st.height == (H + k - 1) / k);
    CHECK_OK(vrc_composite_coarse_view(img, coarse, tf, k, NULL));
    REQUIRE_OK(vrc_image_create(&small, st.width, st.height));
    CHECK_OK(vrc_composite(small, coarse, tf, NULL));
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++)
            if (memcmp(vrc_image_data(img) + 4 * (y * W + x),
                       vrc_image_data(small) + 4 * ((y / k) * st.width + x / k), 4 * sizeof(float)) != 0)
                bad++;
    CHECK(bad == 0);
    CHECK_RC(vrc_composite_coarse_view(img, coarse, tf, 2, NULL), VRC_EMISMATCH);
    vrc_cache_free(coarse);
    CHECK_RC(vrc_cache_build_coarse(&coarse, vol, cam, 0, &bo), VRC_EINVAL);
    CHECK(coarse == NULL);
    vrc_image_free(small);
    vrc_image_free(img);
}

/* A ray whose only samples at the edited levels lie in segments it skipped:
 * a slab along z of faint material (200), then transparent material whose
 * density climbs from 80 to 125, then faint material again. The edit makes
 * levels 118..121, met only deep in the transparent slab, visible: the
 * rays through it must be recomposited although no segment they visited
 * held those levels. */
static void check_skipped_levels(void)
{
    enum { NX = 8, NY = 8, NZ = 96 };
    static uint8_t vox[NZ][NY][NX];
    static float table[4 * TABLE];
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_state *st = NULL;
    vrc_volume *vol = NULL;
    vrc_camera *cam = NULL;
    vrc_cache *c = NULL;
    vrc_image *img = NULL, *full = NULL;
    vrc_tf *tf = NULL, *edited = NULL;
    const double eye[3] = { 0.3, 0.2, -120.0 }, target[3] = { 0.0, 0.0, 0.0 }, up[3] = { 0.0, 1.0, 0.0 };
    uint64_t changed = 0;
    int x, y, z, q;
    for (z = 0; z < NZ; z++)
        for (y = 0; y < NY; y++)
            for (x = 0; x < NX; x++)
                vox[z][y][x] = (uint8_t)(z < 10 || z >= 86 ? 0 : z < 26 || z >= 76 ? 200 : 80 + (z - 26) * 45 / 49);
    d.voxel_type = VRC_VOXEL_U8;
    d.dims[0] = NX;
    d.dims[1] = NY;
    d.dims[2] = NZ;
    REQUIRE_OK(vrc_volume_create(&vol, vox, sizeof vox, &d));
    co.projection = VRC_PROJECTION_ORTHOGRAPHIC;
    co.width = co.height = 8;
    co.ortho_height = 6.0;
    REQUIRE_OK(vrc_camera_look_at(&cam, eye, target, up, &co));
    bo.air_threshold = 0.1;
    for (q = 0; q < TABLE; q++) {
        table[4 * q] = table[4 * q + 1] = table[4 * q + 2] = 1.0f;
        table[4 * q + 3] = q >= 180 ? 0.02f : 0.0f;
    }
    REQUIRE_OK(vrc_tf_create(&tf, table, TABLE));
    for (q = 118; q <= 121; q++) table[4 * q + 3] = 0.5f;
    REQUIRE_OK(vrc_tf_create(&edited, table, TABLE));
    REQUIRE_OK(vrc_image_create(&img, 8, 8));
    REQUIRE_OK(vrc_image_create(&full, 8, 8));
    for (x = 0; x < 2; x++) {
        bo.encoding = x ? VRC_ENCODING_PACKED : VRC_ENCODING_PLAIN;
        REQUIRE_OK(vrc_cache_build(&c, vol, cam, &bo));
        REQUIRE_OK(vrc_composite_state_create(&st, c, NULL));
        CHECK_OK(vrc_composite_state_update(st, img, tf, NULL));
        CHECK_OK(vrc_composite_state_update(st, img, edited, &changed));
        CHECK_OK(vrc_composite(full, c, edited, NULL));
        CHECK(changed > 0);
        CHECK(memcmp(vrc_image_data_const(img), vrc_image_data_const(full), 8 * 8 * 4 * sizeof(float)) == 0);
        vrc_composite_state_free(st);
        vrc_cache_free(c);
    }
    vrc_tf_free(tf);
    vrc_tf_free(edited);
    vrc_image_free(img);
    vrc_image_free(full);
    vrc_camera_free(cam);
    vrc_volume_free(vol);
}

int main(void)
{
    static const uint32_t storages[] = { VRC_STORAGE_PRESHADE, VRC_STORAGE_NONE, VRC_STORAGE_REFLECTION_CUBE };
    static const uint32_t bits[] = { 8, 12, 16 };
    static float table[4 * TABLE];
    vrc_volume *vol = NULL;
    vrc_camera *cam = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_tf *tf = NULL;
    size_t s, e, b, lazy;

    REQUIRE_OK(vrc_volume_create_phantom(&vol, VRC_PHANTOM_SHEPP_LOGAN, 40, VRC_VOXEL_U16));
    co.width = W;
    co.height = H;
    REQUIRE_OK(vrc_camera_orbit(&cam, vol, 30, 20, 1.0, &co));
    random_table(table);
    REQUIRE_OK(vrc_tf_create(&tf, table, TABLE));

    for (s = 0; s < 3; s++)
        for (e = 0; e < 2; e++)
            for (b = 0; b < 3; b++)
                for (lazy = 0; lazy < (storages[s] == VRC_STORAGE_NONE ? 1u : 2u); lazy++) {
                    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
                    vrc_cache *c = NULL;
                    char what[96];
                    bo.storage = storages[s];
                    bo.encoding = e ? VRC_ENCODING_PACKED : VRC_ENCODING_PLAIN;
                    bo.density_bits = bits[b];
                    bo.flags = lazy ? VRC_BUILD_LAZY_SHADING : 0;
                    bo.air_threshold = 0.05;
                    snprintf(what, sizeof what, "storage %u, %s, %u bits%s", (unsigned)bo.storage,
                             e ? "packed" : "plain", (unsigned)bits[b], lazy ? ", lazy" : "");
                    REQUIRE_OK(vrc_cache_build(&c, vol, cam, &bo));
                    check_state(c, what);
                    check_drag(c, what);
                    check_coarse_drag(c, what, 0);
                    if (s == 0 && b == 0) {
                        check_state_rect(c);
                        check_coarse_drag(c, what, 1);
                    }
                    check_progressive(c, tf);
                    check_coarse_grid(c, tf);
                    if (s == 0 && e == 0 && b == 0 && !lazy) check_state_new_image(c, tf);
                    vrc_cache_free(c);
                }
    check_coarse_view(vol, cam, tf);
    check_coarse_crop(vol, cam, tf);
    check_no_depth_out(vol, cam, tf);
    check_coarse_depth(vol, tf);
    check_skipped_levels();
    CHECK_RC(vrc_composite_state_create(NULL, NULL, NULL), VRC_EINVAL);
    vrc_composite_state_free(NULL);
    vrc_composite_state_reset(NULL);
    vrc_tf_free(tf);
    vrc_camera_free(cam);
    vrc_volume_free(vol);
    return check_report("test_progressive");
}
