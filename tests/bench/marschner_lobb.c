/* tests/bench/marschner_lobb.c - Marschner-Lobb at step 1, plain against
 * pre-integrated.
 *
 * The phantom (vrc_volume_create_phantom, 64^3 floats) through a narrow
 * opaque band at its iso-value 0.5, shaded (PRESHADE) and unshaded
 * (NONE: the classification alone). The error of each
 * render at one sample per voxel is its RMS difference (every pixel and
 * RGBA channel, premultiplied) from a plain render at 0.25 voxel of the
 * same view; printed at 16 density bits (the pairs from the integral
 * functions) and 8 (the 256 x 256 table).
 *
 *   build/tests/bench_marschner_lobb [--size N]
 */
#define _POSIX_C_SOURCE 200809L /* clock_gettime, in bench_util.h */
#include "vrc.h"
#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fail(const char *what, vrc_result rc)
{
    fprintf(stderr, "bench_marschner_lobb: %s: %s (%s)\n", what, vrc_result_string(rc), vrc_error_message());
    return 1;
}

static vrc_result render(vrc_image *img, const vrc_volume *v, const vrc_camera *cam, const vrc_tf *tf, double step,
                         uint32_t bits, uint32_t storage, int preint)
{
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_cache *cache = NULL;
    vrc_result rc;
    bo.step = step;
    bo.density_bits = bits;
    bo.storage = storage;
    co.flags = preint ? VRC_COMPOSITE_PRE_INTEGRATED : 0;
    rc = vrc_cache_build(&cache, v, cam, &bo);
    if (rc == VRC_OK) rc = vrc_composite(img, cache, tf, &co);
    vrc_cache_free(cache);
    return rc;
}

int main(int argc, char **argv)
{
    static const float op[] = { 0.0f, 0.0f, 0.47f, 0.0f, 0.5f, 0.9f, 0.53f, 0.0f, 1.0f, 0.0f };
    static const float col[] = { 0.0f, 0.95f, 0.7f, 0.3f, 1.0f, 0.95f, 0.7f, 0.3f };
    static const uint32_t depths[2] = { 16, 8 };
    int size = 256, d;
    vrc_volume *v = NULL;
    vrc_camera *cam = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_tf *tf = NULL;
    vrc_image *ref = NULL, *img = NULL;
    vrc_result r;
    if (argc == 3 && strcmp(argv[1], "--size") == 0) size = atoi(argv[2]);
    else if (argc != 1) {
        fprintf(stderr, "usage: bench_marschner_lobb [--size N]\n");
        return 2;
    }
    if (size < 16 || size > 4096) size = 256;
    co.width = co.height = size;
    if ((r = vrc_volume_create_phantom(&v, VRC_PHANTOM_MARSCHNER_LOBB, 64, VRC_VOXEL_F32)) != VRC_OK)
        return fail("phantom", r);
    if ((r = vrc_camera_orbit(&cam, v, 20.0, 35.0, 1.1, &co)) != VRC_OK) return fail("camera", r);
    if ((r = vrc_tf_from_points(&tf, col, 2, op, 5, 1024)) != VRC_OK) return fail("tf", r);
    if ((r = vrc_image_create(&ref, size, size)) != VRC_OK || (r = vrc_image_create(&img, size, size)) != VRC_OK)
        return fail("image", r);
    printf("Marschner-Lobb 64^3, iso-band 0.47..0.53, %dx%d: RMS error against a plain render at 0.25 voxel\n",
           size, size);
    for (d = 0; d < 4; d++) {
        const uint32_t storage = d < 2 ? VRC_STORAGE_PRESHADE : VRC_STORAGE_NONE, bits = depths[d % 2];
        double plain, pre;
        if ((r = render(ref, v, cam, tf, 0.25, bits, storage, 0)) != VRC_OK) return fail("reference", r);
        if ((r = render(img, v, cam, tf, 1.0, bits, storage, 0)) != VRC_OK) return fail("plain", r);
        plain = rms_error(img, ref);
        if ((r = render(img, v, cam, tf, 1.0, bits, storage, 1)) != VRC_OK) return fail("pre-integrated", r);
        pre = rms_error(img, ref);
        printf("  %-8s %2u bits, step 1: plain %.6f, pre-integrated %.6f (%.2fx lower)\n",
               storage == VRC_STORAGE_NONE ? "unshaded" : "shaded", (unsigned)bits, plain, pre, plain / pre);
    }
    vrc_image_free(ref);
    vrc_image_free(img);
    vrc_tf_free(tf);
    vrc_camera_free(cam);
    vrc_volume_free(v);
    return 0;
}
