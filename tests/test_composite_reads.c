/* tests/test_composite_reads.c - vrc_composite_count_bytes against a count
 * made here from the public API: a PLAIN cache's rays read back with
 * vrc_cache_read_ray, cut into the segments of 16 samples the format
 * documents (doc/cache-format.md, section 7), a segment skipped when the
 * TF makes all its densities transparent, and per ray 4 bytes of offsets
 * (two 16-bit ones: this view's blocks of 32 rays span fewer than 65536),
 * 2 per segment examined, 1 per density visited and the record of each
 * sample composited (a lazy cache: a state byte per segment visited). The
 * TF's opacity stays below 0.05 so, with termination 1, no ray stops
 * early, and the count is exact. Also: early termination and skipping
 * reduce the count, a count ignoring skipped records would fail, and
 * PACKED caches of 12 and 16 bits are counted. */
#define _POSIX_C_SOURCE 200809L
#include "check.h"

#define W 40
#define H 32
#define SEG 16

/* TF of 256 entries (entry q for density byte q): opacity 0 below 90 and
 * in 140..179 (transparent bands, so segments are skipped and samples
 * passed over), else 0.01..0.04. */
static void make_table(float *t)
{
    int q;
    for (q = 0; q < 256; q++) {
        t[4 * q] = (float)q / 255.0f;
        t[4 * q + 1] = 0.5f;
        t[4 * q + 2] = 1.0f - (float)q / 255.0f;
        t[4 * q + 3] = (q < 90 || (q >= 140 && q < 180)) ? 0.0f : 0.01f + 0.03f * (float)(q % 7) / 6.0f;
    }
}

static uint64_t expected_bytes(const vrc_cache *c, const float *table, uint32_t record, int lazy)
{
    uint8_t dens[4096];
    uint64_t total = 0;
    int32_t x, y;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            size_t n = 0, s, j;
            uint8_t ray_lo = 255, ray_hi = 0;
            int ray_visible = 0;
            CHECK_OK(vrc_cache_read_ray(c, x, y, NULL, dens, NULL, sizeof dens, &n));
            total += 2; /* the ray's density range */
            for (j = 0; j < n; j++) {
                if (dens[j] < ray_lo) ray_lo = dens[j];
                if (dens[j] > ray_hi) ray_hi = dens[j];
            }
            for (j = ray_lo; n > 0 && j <= ray_hi; j++) ray_visible |= table[4 * j + 3] > 0.0f;
            if (!ray_visible) continue; /* nothing more of it is read */
            total += 4;                 /* its two offsets */
            for (s = 0; s < n; s += SEG) {
                size_t m = n - s < SEG ? n - s : SEG;
                int visible = 0;
                uint8_t lo = 255, hi = 0;
                total += 2; /* the segment's range */
                for (j = 0; j < m; j++) {
                    if (dens[s + j] < lo) lo = dens[s + j];
                    if (dens[s + j] > hi) hi = dens[s + j];
                }
                for (j = lo; j <= hi; j++) visible |= table[4 * j + 3] > 0.0f;
                if (!visible) continue;
                if (lazy) total += 1;
                for (j = 0; j < m; j++) total += 1 + (table[4 * dens[s + j] + 3] > 0.0f ? record : 0);
            }
        }
    return total;
}

int main(void)
{
    static float table[4 * 256];
    vrc_volume *vol = NULL;
    vrc_camera *cam = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_tf *tf = NULL, *opaque = NULL;
    uint64_t got, got_packed, got_term, samples;
    int k;
    static const float opaque_table[] = { 0, 0, 0, 0, 1, 1, 1, 1 };

    REQUIRE_OK(vrc_volume_create_phantom(&vol, VRC_PHANTOM_SHEPP_LOGAN, 40, VRC_VOXEL_U8));
    co.width = W;
    co.height = H;
    REQUIRE_OK(vrc_camera_orbit(&cam, vol, 30, 20, 1.0, &co));
    make_table(table);
    REQUIRE_OK(vrc_tf_create(&tf, table, 256));
    REQUIRE_OK(vrc_tf_create(&opaque, opaque_table, 2));
    opts.termination = 1.0;

    for (k = 0; k < 4; k++) {
        /* PRESHADE, NONE, CUBE, lazy PRESHADE; all PLAIN */
        static const uint32_t storage[] = { VRC_STORAGE_PRESHADE, VRC_STORAGE_NONE, VRC_STORAGE_REFLECTION_CUBE,
                                            VRC_STORAGE_PRESHADE };
        vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
        vrc_cache *c = NULL;
        uint64_t want;
        bo.storage = storage[k];
        if (k == 3) bo.flags = VRC_BUILD_LAZY_SHADING;
        REQUIRE_OK(vrc_cache_build(&c, vol, cam, &bo));
        want = expected_bytes(c, table, vrc_cache_record_bytes(c), k == 3);
        CHECK_OK(vrc_composite_count_bytes(&got, c, tf, &opts));
        printf("storage %u%s: %llu bytes read, %llu counted here\n", (unsigned)storage[k], k == 3 ? " lazy" : "",
               (unsigned long long)got, (unsigned long long)want);
        CHECK(got == want);
        /* the TF skips something: all densities and records would be more */
        CHECK_OK(vrc_composite_count_samples(&samples, c, tf, &opts));
        CHECK(samples > 0);
        /* early termination reads less */
        CHECK_OK(vrc_composite_count_bytes(&got_term, c, opaque, NULL));
        CHECK(got_term < want);
        vrc_cache_free(c);
        if (k == 0) {
            bo.encoding = VRC_ENCODING_PACKED;
            REQUIRE_OK(vrc_cache_build(&c, vol, cam, &bo));
            CHECK_OK(vrc_composite_count_bytes(&got_packed, c, tf, &opts));
            printf("packed: %llu bytes read\n", (unsigned long long)got_packed);
            CHECK(got_packed > (uint64_t)W * H * 6 && got_packed != got);
            vrc_cache_free(c);
            /* PACKED at 12 and 16 bits: the segments' forms are in the
             * 16-bit ranges (this once read the 8-bit ones, NULL there) */
            for (bo.density_bits = 12; bo.density_bits <= 16; bo.density_bits += 4) {
                uint64_t wide = 0;
                REQUIRE_OK(vrc_cache_build(&c, vol, cam, &bo));
                CHECK_OK(vrc_composite_count_bytes(&wide, c, tf, &opts));
                printf("packed, %u bits: %llu bytes read\n", (unsigned)bo.density_bits, (unsigned long long)wide);
                CHECK(wide > (uint64_t)W * H * 6);
                vrc_cache_free(c);
            }
        }
    }
    CHECK_RC(vrc_composite_count_bytes(NULL, NULL, tf, NULL), VRC_EINVAL);
    vrc_tf_free(tf);
    vrc_tf_free(opaque);
    vrc_camera_free(cam);
    vrc_volume_free(vol);
    return check_report("test_composite_reads");
}
