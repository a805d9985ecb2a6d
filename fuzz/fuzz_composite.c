/* fuzz/fuzz_composite.c - determinism and the contract on arbitrary input:
 * the bytes make a small volume, a TF and a view, and pick the storage
 * (every kind), the encoding, lazy shading and a mix mode; the cache
 * composite must equal the direct render, and two composites with
 * different thread counts and tilings must hash the same. Any difference
 * or failure aborts.
 *
 * Header (16 bytes): 0-2 dims, 3 spacing, 4 projection, 5-6 image size,
 * 7 step, 8 storage, 9 air, 10 termination, 11 azimuth, 12 flags (1 PACKED,
 * 2 lazy shading), 13 cube resolution, 14 mix mode; then 64 bytes of TF
 * (16 RGBA entries; tf2 reads them backwards), then the voxels. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "vrc.h"

static uint64_t hash_image(const vrc_image *img)
{
    const unsigned char *p = (const unsigned char *)vrc_image_data_const(img);
    size_t i, n = (size_t)vrc_image_width(img) * (size_t)vrc_image_height(img) * 4 * sizeof(float);
    uint64_t h = 1469598103934665603ULL;
    for (i = 0; i < n; i++) h = (h ^ p[i]) * 1099511628211ULL;
    return h;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_volume *vol = NULL;
    vrc_camera *cam = NULL;
    vrc_cache *cache = NULL;
    vrc_tf *tf = NULL, *tf2 = NULL;
    vrc_image *a = NULL, *b = NULL;
    float table[4 * 16], table2[4 * 16];
    uint64_t ha, hb;
    double azimuth;
    size_t i, nvox;
    int k;

    if (size < 16 + 64) return 0;
    /* header: dims 2..9 each, view, step, storage, air, termination, depth */
    d.voxel_type = VRC_VOXEL_U8;
    d.dims[0] = 2 + data[0] % 8;
    d.dims[1] = 2 + data[1] % 8;
    d.dims[2] = 2 + data[2] % 8;
    d.spacing[0] = 0.5 + (data[3] % 4) * 0.5;
    co.projection = data[4] & 1;
    co.width = 1 + data[5] % 24;
    co.height = 1 + data[6] % 24;
    bo.step = 0.25 + (data[7] % 8) * 0.25;
    bo.storage = data[8] % 4; /* DEFAULT, PRESHADE, REFLECTION_CUBE, NONE */
    bo.encoding = (data[12] & 1) ? VRC_ENCODING_PACKED : VRC_ENCODING_PLAIN;
    if (data[12] & 2) bo.flags |= VRC_BUILD_LAZY_SHADING;
    bo.cube_resolution = 2 + data[13] % 31;
    opts.mix = data[14] % 4;
    bo.air_threshold = (data[9] % 4) * 0.1;
    bo.density_bits = data[11] % 3 == 0 ? 8 : data[11] % 3 == 1 ? 12 : 16;
    opts.termination = 0.5 + (data[10] % 6) * 0.1;
    azimuth = (double)data[11] * 1.5;
    for (k = 0; k < 64; k++) {
        table[k] = (float)data[16 + k] / 255.0f;
        table2[k] = (float)data[16 + 63 - k] / 255.0f;
    }
    /* the voxels follow the header; a short input leaves the rest zero */
    data += 16 + 64;
    size -= 16 + 64;
    nvox = (size_t)d.dims[0] * (size_t)d.dims[1] * (size_t)d.dims[2];
    {
        uint8_t *vox = (uint8_t *)calloc(nvox, 1);
        if (!vox) return 0;
        for (i = 0; i < nvox && i < size; i++) vox[i] = data[i];
        if (vrc_volume_create(&vol, vox, nvox, &d) != VRC_OK) abort();
        free(vox);
    }
    if (vrc_camera_orbit(&cam, vol, azimuth, 10, 1.0, &co) != VRC_OK) abort();
    if (vrc_tf_create(&tf, table, 16) != VRC_OK || vrc_tf_create(&tf2, table2, 16) != VRC_OK) abort();
    if (opts.mix) opts.tf2 = tf2;
    if (vrc_cache_build(&cache, vol, cam, &bo) != VRC_OK) abort();
    if (vrc_image_create(&a, co.width, co.height) != VRC_OK || vrc_image_create(&b, co.width, co.height) != VRC_OK)
        abort();
    opts.threads = 1;
    if (vrc_composite(a, cache, tf, &opts) != VRC_OK) abort();
    ha = hash_image(a);
    if (vrc_render_direct(b, vol, cam, tf, &bo, &opts) != VRC_OK) abort();
    if (hash_image(b) != ha) abort();
    /* again, 3 threads, in two halves */
    opts.threads = 3;
    vrc_image_clear(b, NULL);
    opts.rect[0] = 0;
    opts.rect[1] = 0;
    opts.rect[2] = co.width;
    opts.rect[3] = co.height / 2;
    if (opts.rect[3] > 0 && vrc_composite(b, cache, tf, &opts) != VRC_OK) abort();
    opts.rect[1] = co.height / 2;
    opts.rect[3] = co.height - co.height / 2;
    if (vrc_composite(b, cache, tf, &opts) != VRC_OK) abort();
    hb = hash_image(b);
    if (ha != hb) abort();
    vrc_image_free(a);
    vrc_image_free(b);
    vrc_cache_free(cache);
    vrc_tf_free(tf);
    vrc_tf_free(tf2);
    vrc_camera_free(cam);
    vrc_volume_free(vol);
    return 0;
}
