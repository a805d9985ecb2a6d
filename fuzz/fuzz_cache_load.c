/* fuzz/fuzz_cache_load.c - the cache file loader on arbitrary bytes.
 *
 * The bytes are loaded as a cache file twice: with the checksums verified
 * (what users get) and with them skipped (so the fuzzer reaches the
 * structural checks behind the CRCs). Whatever loads must composite safely
 * (the sanitizers watch), and a file that loads with its checksums must
 * load, and composite to the same image, without them. Whatever loads
 * also composites to the same image with VRC_NO_AVX2 set: the AVX2 build
 * unpacks PACKED fields its own way (pdep), and the loader checks them
 * through the other. Whatever loads also reads its first and last rays
 * back (vrc_cache_read_ray_gm) and composites with a voxel-domain 2D TF,
 * whose lookups scale by the file's window and magnitudes. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "vrc.h"

static vrc_tf *small_tf(void)
{
    static const float color[] = { 0.0f, 1.0f, 0.5f, 0.0f, 1.0f, 0.2f, 0.4f, 1.0f };
    static const float opacity[] = { 0.0f, 0.0f, 0.3f, 0.2f, 1.0f, 0.9f };
    vrc_tf *tf = NULL;
    if (vrc_tf_from_points(&tf, color, 2, opacity, 3, 16) != VRC_OK) abort();
    return tf;
}

static vrc_tf2d *voxel_tf2d(void)
{
    static const char text[] = "{\"vrc_tf2d\": 1, \"domain\": \"voxel\", \"density_range\": [-1000, 3000], "
                               "\"magnitude_max\": 500, \"bins\": [64, 16], \"widgets\": [{\"type\": \"triangle\", "
                               "\"density\": [300, 200], \"magnitude\": [10, 400], \"opacity\": 0.7}]}";
    vrc_tf2d *tf = NULL;
    if (vrc_tf2d_parse(&tf, text, sizeof text - 1) != VRC_OK) abort();
    return tf;
}

/* Read the ray of pixel (x, y) back: a loaded cache must give its samples. */
static void read_back(const vrc_cache *cache, int32_t x, int32_t y)
{
    size_t count = 0, got = 0;
    uint32_t *index;
    uint16_t *density;
    uint8_t *record, *gmag;
    vrc_result rc = vrc_cache_read_ray16(cache, x, y, NULL, NULL, NULL, 0, &count);
    if (rc != VRC_OK && rc != VRC_EBUFS) abort();
    if (count > 65536) return; /* a long ray: its reading is the same code */
    index = (uint32_t *)malloc(count * sizeof *index + 1);
    density = (uint16_t *)malloc(count * sizeof *density + 1);
    record = (uint8_t *)malloc(count * 2 + 1);
    gmag = (uint8_t *)malloc(count + 1);
    if (index && density && record && gmag) {
        rc = vrc_cache_read_ray_gm(cache, x, y, index, density, record, gmag, count, &got);
        if ((rc != VRC_OK && rc != VRC_EMISMATCH) || got != count) abort(); /* EMISMATCH: no magnitudes */
    }
    free(index);
    free(density);
    free(record);
    free(gmag);
}

static size_t image_bytes(const vrc_cache *cache)
{
    return (size_t)vrc_cache_width(cache) * (size_t)vrc_cache_height(cache) * 4 * sizeof(float);
}

/* Composite `cache` into a new image (caller frees), or NULL. */
static vrc_image *composite(const vrc_cache *cache, const vrc_tf *tf, double termination)
{
    vrc_composite_options o = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_image *img = NULL;
    if (vrc_image_create(&img, vrc_cache_width(cache), vrc_cache_height(cache)) != VRC_OK) return NULL;
    o.termination = termination;
    o.threads = 1;
    if (vrc_composite(img, cache, tf, &o) != VRC_OK) abort(); /* a loaded cache must composite */
    return img;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static vrc_tf *tf = NULL;
    static vrc_tf2d *tf2d = NULL;
    vrc_cache_load_options verified = VRC_CACHE_LOAD_OPTIONS_INIT, skip = VRC_CACHE_LOAD_OPTIONS_INIT;
    vrc_cache *a = NULL, *b = NULL;
    vrc_result ra, rb;

    if (!tf) tf = small_tf();
    if (!tf2d) tf2d = voxel_tf2d();
    verified.max_bytes = (uint64_t)64 << 20;
    skip.max_bytes = verified.max_bytes;
    skip.flags = VRC_CACHE_LOAD_SKIP_CHECKSUMS;

    ra = vrc_cache_load_memory(&a, data, size, &verified);
    rb = vrc_cache_load_memory(&b, data, size, &skip);
    if ((ra == VRC_OK) != (a != NULL) || (rb == VRC_OK) != (b != NULL)) abort();
    if (ra == VRC_OK && rb != VRC_OK) abort();
    if (b) {
        vrc_image *ib = composite(b, tf, 0.0);
        vrc_image *ib2 = composite(b, tf, 0.5), *sse2;
        vrc_cache_stats st = VRC_CACHE_STATS_INIT;
        if (vrc_cache_get_stats(&st, b) != VRC_OK) abort();
        setenv("VRC_NO_AVX2", "1", 1); /* read at each composite call */
        sse2 = composite(b, tf, 0.5);
        unsetenv("VRC_NO_AVX2");
        if (ib2 && sse2 && memcmp(vrc_image_data_const(ib2), vrc_image_data_const(sse2), image_bytes(b)) != 0) abort();
        vrc_image_free(sse2);
        read_back(b, 0, 0);
        read_back(b, vrc_cache_width(b) - 1, vrc_cache_height(b) - 1);
        {
            /* any result but a crash (no magnitudes, an unknown window) */
            vrc_composite_options o = VRC_COMPOSITE_OPTIONS_INIT;
            vrc_image *i2 = NULL;
            o.threads = 1;
            if (vrc_image_create(&i2, vrc_cache_width(b), vrc_cache_height(b)) == VRC_OK)
                (void)vrc_composite_tf2d(i2, b, tf2d, &o);
            vrc_image_free(i2);
        }
        if (a && ib) {
            vrc_image *ia = composite(a, tf, 0.0);
            if (ia && memcmp(vrc_image_data_const(ia), vrc_image_data_const(ib), image_bytes(a)) != 0) abort();
            vrc_image_free(ia);
        }
        vrc_image_free(ib);
        vrc_image_free(ib2);
    }
    vrc_cache_free(a);
    vrc_cache_free(b);
    return 0;
}
