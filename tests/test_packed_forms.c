/* tests/test_packed_forms.c - the PACKED forms of cache format 3 at their
 * edges, and the narrow per-ray offsets (doc/cache-format.md, section 7):
 *  - volumes whose segments take every form: smooth ones (few bits),
 *    noise over the whole range (raw), flat ones (a constant), at 8, 12
 *    and 16 density bits (16: raw 16-bit densities);
 *  - rays whose last segment holds one sample, checked to occur;
 *  - every storage, eager and lazy, 1 and 3 threads: PACKED's image equals
 *    PLAIN's and vrc_render_direct's bit for bit, also after a save and
 *    load (format 3);
 *  - long rays whose 32-ray blocks span more than 65535 samples, so the
 *    offsets take 32 bits (checked through the bytes a composite reads),
 *    which composite as the direct raycaster does. */
#define _POSIX_C_SOURCE 200809L
#include "check.h"

#include <math.h>
#include <stdint.h>
#include <unistd.h>

#define N 24
#define W 24
#define H 20

enum { SMOOTH, NOISE, FLAT, KINDS };

/* u16 voxels of one kind (values 1..65535 for noise: the full range). */
static void make_voxels(uint16_t *v, int kind)
{
    int x, y, z;
    for (z = 0; z < N; z++)
        for (y = 0; y < N; y++)
            for (x = 0; x < N; x++) {
                double dx = x - N / 2.0, dy = y - N / 2.0, dz = z - N / 2.0, r = sqrt(dx * dx + dy * dy + dz * dz);
                uint16_t *o = &v[x + N * (y + N * z)];
                if (r > N * 0.45) *o = 0;
                else if (kind == SMOOTH) *o = (uint16_t)(20000 + 1500.0 * r);
                else if (kind == NOISE) *o = (uint16_t)(1 + check_rand() * 65534.0);
                else *o = 40000;
            }
}

static int same_image(const vrc_image *a, const vrc_image *b)
{
    size_t n = (size_t)vrc_image_width(a) * (size_t)vrc_image_height(a) * 4;
    return vrc_image_width(a) == vrc_image_width(b) && vrc_image_height(a) == vrc_image_height(b) &&
           memcmp(vrc_image_data_const(a), vrc_image_data_const(b), n * sizeof(float)) == 0;
}

static void make_tf(vrc_tf **tf)
{
    float table[4 * 64];
    int i;
    for (i = 0; i < 64; i++) {
        table[4 * i] = (float)i / 63.0f;
        table[4 * i + 1] = 0.6f;
        table[4 * i + 2] = 1.0f - (float)i / 63.0f;
        table[4 * i + 3] = (i % 9 == 4) ? 0.0f : 0.02f + 0.3f * (float)(i % 5) / 4.0f;
    }
    REQUIRE_OK(vrc_tf_create(tf, table, 64));
}

/* rays whose last segment holds a single sample */
static int one_sample_tails(const vrc_cache *c)
{
    int32_t x, y;
    int found = 0;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            size_t n = 0;
            vrc_cache_read_ray16(c, x, y, NULL, NULL, NULL, 0, &n); /* EBUFS: n is the count */
            found += n % 16 == 1;
        }
    return found;
}

static void test_forms(void)
{
    static const uint32_t storages[] = { VRC_STORAGE_PRESHADE, VRC_STORAGE_REFLECTION_CUBE, VRC_STORAGE_NONE };
    static const uint32_t depths[] = { 8, 12, 16 };
    uint16_t *vox = (uint16_t *)malloc(sizeof(uint16_t) * N * N * N);
    vrc_image *direct = NULL, *plain = NULL, *packed = NULL;
    vrc_tf *tf = NULL;
    char path[256];
    int kind, tails = 0;
    snprintf(path, sizeof path, "%s/vrc_test_packed_forms_%d.vrcc", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp",
             (int)getpid());
    make_tf(&tf);
    REQUIRE_OK(vrc_image_create(&direct, W, H));
    REQUIRE_OK(vrc_image_create(&plain, W, H));
    REQUIRE_OK(vrc_image_create(&packed, W, H));
    for (kind = 0; kind < KINDS; kind++) {
        vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
        vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
        vrc_volume *vol = NULL;
        vrc_camera *cam = NULL;
        size_t s, b, lazy, t;
        make_voxels(vox, kind);
        d.voxel_type = VRC_VOXEL_U16;
        d.dims[0] = d.dims[1] = d.dims[2] = N;
        d.window[0] = 0;
        d.window[1] = 65535;
        REQUIRE_OK(vrc_volume_create(&vol, vox, sizeof(uint16_t) * N * N * N, &d));
        co.width = W;
        co.height = H;
        REQUIRE_OK(vrc_camera_orbit(&cam, vol, 25, 15, 1.0, &co));
        for (s = 0; s < 3; s++)
            for (b = 0; b < 3; b++)
                for (lazy = 0; lazy < 2; lazy++)
                    for (t = 0; t < 2; t++) {
                        vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
                        vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
                        vrc_cache *cp = NULL, *ck = NULL, *loaded = NULL;
                        if (lazy && storages[s] == VRC_STORAGE_NONE) continue;
                        bo.storage = storages[s];
                        bo.density_bits = depths[b];
                        bo.flags = lazy ? VRC_BUILD_LAZY_SHADING : 0;
                        bo.threads = t ? 3 : 1;
                        opts.threads = bo.threads;
                        bo.encoding = VRC_ENCODING_PLAIN;
                        REQUIRE_OK(vrc_cache_build(&cp, vol, cam, &bo));
                        bo.encoding = VRC_ENCODING_PACKED;
                        REQUIRE_OK(vrc_cache_build(&ck, vol, cam, &bo));
                        CHECK_OK(vrc_render_direct(direct, vol, cam, tf, &bo, &opts));
                        CHECK_OK(vrc_composite(plain, cp, tf, &opts));
                        CHECK_OK(vrc_composite(packed, ck, tf, &opts));
                        CHECK(same_image(plain, direct));
                        CHECK(same_image(packed, direct));
                        if (!lazy && t == 0) tails += one_sample_tails(ck);
                        /* a format 3 file of it composites the same */
                        CHECK_OK(vrc_cache_save(ck, path, NULL));
                        CHECK_OK(vrc_cache_load(&loaded, path, NULL));
                        if (loaded) {
                            CHECK_OK(vrc_composite(packed, loaded, tf, &opts));
                            CHECK(same_image(packed, direct));
                        }
                        vrc_cache_free(loaded);
                        vrc_cache_free(cp);
                        vrc_cache_free(ck);
                    }
        vrc_camera_free(cam);
        vrc_volume_free(vol);
    }
    CHECK(tails > 0);
    unlink(path);
    vrc_tf_free(tf);
    vrc_image_free(direct);
    vrc_image_free(plain);
    vrc_image_free(packed);
    free(vox);
}

/* The bytes a composite with a fully transparent TF reads from a PLAIN
 * 8-bit cache: two offsets a ray and 2 a segment (all skipped). */
/* The bytes a PLAIN composite reads from a w x h cache when every sample
 * is faintly visible (no ray terminates): per ray its density range, two
 * offsets of offset_bytes, per segment its range, per sample its density
 * and record. */
static uint64_t faint_bytes(const vrc_cache *c, int32_t w, int32_t h, uint32_t offset_bytes)
{
    uint64_t total = 0;
    int32_t x, y;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            size_t n = 0;
            vrc_cache_read_ray(c, x, y, NULL, NULL, NULL, 0, &n);
            total += 2 + 2 * offset_bytes + 2 * ((n + 15) / 16) + n * (1 + vrc_cache_record_bytes(c));
        }
    return total;
}

#define M 48 /* rays of some 3000 samples at step 1/64: 32 of them span more than 65535 */

static void test_wide_offsets(void)
{
    static const float faint[] = { 0, 0, 0, 0.001f, 0, 0, 0, 0.001f }; /* every sample, no termination */
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_volume *vol8 = NULL;
    vrc_camera *cam = NULL;
    vrc_tf *tf = NULL, *faint_tf = NULL;
    vrc_image *direct = NULL, *img = NULL;
    size_t i, e;
    uint8_t *v8 = (uint8_t *)malloc(M * M * M);
    for (i = 0; i < (size_t)M * M * M; i++) /* no air: every sample is stored */
        v8[i] = (uint8_t)(1 + (i % M + (i / M) % M + i / (M * M)) * 254 / (3 * (M - 1)));
    d.voxel_type = VRC_VOXEL_U8;
    d.dims[0] = d.dims[1] = d.dims[2] = M;
    REQUIRE_OK(vrc_volume_create(&vol8, v8, (size_t)M * M * M, &d));
    co.width = 8;
    co.height = 8;
    REQUIRE_OK(vrc_camera_orbit(&cam, vol8, 10, 5, 4.0, &co)); /* zoomed in: every ray crosses the middle */
    make_tf(&tf);
    REQUIRE_OK(vrc_tf_create(&faint_tf, faint, 2));
    REQUIRE_OK(vrc_image_create(&direct, 8, 8));
    REQUIRE_OK(vrc_image_create(&img, 8, 8));
    for (e = 0; e < 2; e++) {
        double steps[2] = { 1.0, 1.0 / 64 }; /* short rays: 16-bit offsets; long ones: 32-bit */
        size_t k;
        for (k = 0; k < 2; k++) {
            vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
            vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
            vrc_cache *c = NULL;
            uint64_t got = 0;
            bo.step = steps[k];
            bo.encoding = e ? VRC_ENCODING_PACKED : VRC_ENCODING_PLAIN;
            REQUIRE_OK(vrc_cache_build(&c, vol8, cam, &bo));
            if (!e) {
                CHECK_OK(vrc_composite_count_bytes(&got, c, faint_tf, &opts));
                CHECK(got == faint_bytes(c, 8, 8, k ? 4 : 2) ||
                      (printf("step %g: %llu bytes read, %llu expected\n", steps[k], (unsigned long long)got,
                              (unsigned long long)faint_bytes(c, 8, 8, k ? 4 : 2)), 0));
            }
            CHECK_OK(vrc_render_direct(direct, vol8, cam, tf, &bo, &opts));
            CHECK_OK(vrc_composite(img, c, tf, &opts));
            CHECK(same_image(img, direct) || (printf("differs: step %g encoding %zu\n", steps[k], e), 0));
            vrc_cache_free(c);
        }
    }
    vrc_image_free(direct);
    vrc_image_free(img);
    vrc_tf_free(tf);
    vrc_tf_free(faint_tf);
    vrc_camera_free(cam);
    vrc_volume_free(vol8);
    free(v8);
}

int main(void)
{
    test_forms();
    test_wide_offsets();
    return check_report("test_packed_forms");
}
