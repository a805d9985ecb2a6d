/* fuzz/fuzz_tf2d.c - vrc's 2D TF JSON parser (vrc_tf2d_parse). A parsed
 * TF must have a table of its bins with values in [0, 1], and composite a
 * small cache exactly as the direct raycaster renders it (the contract). */
#include "vrc.h"

#include <stddef.h>
#include <stdint.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

enum { N = 12, S = 8 };

static vrc_volume *vol;
static vrc_camera *cam;
static vrc_cache *cache;
static vrc_image *a, *b;
static vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;

/* A small ball and its cache, made once. */
static int setup(void)
{
    static uint8_t v[N * N * N];
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    int x, y, z;
    if (cache) return 1;
    for (z = 0; z < N; z++)
        for (y = 0; y < N; y++)
            for (x = 0; x < N; x++) {
                int r2 = (2 * x - N + 1) * (2 * x - N + 1) + (2 * y - N + 1) * (2 * y - N + 1) +
                         (2 * z - N + 1) * (2 * z - N + 1);
                v[x + N * (y + N * z)] = (uint8_t)(r2 < N * N ? 255 - r2 : 0);
            }
    d.voxel_type = VRC_VOXEL_U8;
    d.dims[0] = d.dims[1] = d.dims[2] = N;
    co.width = co.height = S;
    bo.flags = VRC_BUILD_GRADIENT_MAGNITUDE;
    bo.threads = 1;
    return vrc_volume_create(&vol, v, sizeof v, &d) == VRC_OK && vrc_camera_orbit(&cam, vol, 30, 20, 1, &co) == VRC_OK &&
           vrc_cache_build(&cache, vol, cam, &bo) == VRC_OK && vrc_image_create(&a, S, S) == VRC_OK &&
           vrc_image_create(&b, S, S) == VRC_OK;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    vrc_tf2d *tf = NULL;
    vrc_tf2d_axes ax;
    vrc_result rc = vrc_tf2d_parse(&tf, (const char *)data, size);
    if (rc == VRC_OK) {
        vrc_composite_options o = VRC_COMPOSITE_OPTIONS_INIT;
        const float *t = vrc_tf2d_table(tf, &ax);
        size_t i, n = (size_t)ax.density_bins * ax.magnitude_bins;
        if (!t || ax.density_bins < 2 || ax.magnitude_bins < 2) __builtin_trap();
        for (i = 0; i < 4 * n; i++)
            if (!(t[i] >= 0.0f && t[i] <= 1.0f)) __builtin_trap();
        o.threads = 1;
        if (!setup()) __builtin_trap();
        if (vrc_composite_tf2d(a, cache, tf, &o) != VRC_OK || vrc_render_direct_tf2d(b, vol, cam, tf, &bo, &o) != VRC_OK ||
            memcmp(vrc_image_data_const(a), vrc_image_data_const(b), sizeof(float) * 4 * S * S) != 0)
            __builtin_trap();
    } else if (tf != NULL) {
        __builtin_trap();
    }
    vrc_tf2d_free(tf);
    return 0;
}
