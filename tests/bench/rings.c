/* tests/bench/rings.c - wood-grain rings at one sample per voxel, measured.
 *
 * A sphere with a hard edge (a binary 64^3 volume: inside 255, outside 0,
 * so the trilinear density rises from 0 to 1 within one voxel) seen through
 * a TF with a narrow opaque band at the edge's middle density. Plain
 * sampling at one sample per voxel catches the band or misses it depending
 * on where the samples fall, which varies smoothly over the image: rings.
 *
 * Ring energy: the RMS error (over every pixel and RGBA channel of the
 * premultiplied image) against a reference rendered plain at 1/8 voxel,
 * the 8x-supersampled image of the same view. Printed for plain, jitter
 * only, pre-integrated, and pre-integrated with jitter, and the last one's
 * ratio to plain.
 *
 *   build/tests/bench_rings [--check] [--png OUT.png] [--size N]
 *
 * --check: exit 1 unless pre-integrated with jitter is at least 4x below
 * plain (the figure is deterministic; the test suite runs this). --png:
 * the four images side by side (README's doc/rings.png). */
#define _POSIX_C_SOURCE 200809L /* clock_gettime, in bench_util.h */
#include "vrc.h"
#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { N = 64 };

static int fail(const char *what, vrc_result rc)
{
    fprintf(stderr, "bench_rings: %s: %s (%s)\n", what, vrc_result_string(rc), vrc_error_message());
    return 1;
}

/* The sphere: density 0.5 at radius 24, falling linearly with the radius
 * over `width` voxels (0: binary, inside 1, outside 0). */
static vrc_result make_sphere(vrc_volume **out, double width)
{
    static uint8_t vox[N * N * N];
    vrc_volume_desc desc = VRC_VOLUME_DESC_INIT;
    int x, y, z, i = 0;
    for (z = 0; z < N; z++)
        for (y = 0; y < N; y++)
            for (x = 0; x < N; x++, i++) {
                double dx = x - 31.5, dy = y - 31.5, dz = z - 31.5;
                double r = sqrt(dx * dx + dy * dy + dz * dz);
                double d = width > 0 ? 0.5 + (24.0 - r) / width : r < 24.0 ? 1.0 : 0.0;
                vox[i] = (uint8_t)(255.0 * (d < 0 ? 0 : d > 1 ? 1 : d) + 0.5);
            }
    desc.voxel_type = VRC_VOXEL_U8;
    desc.dims[0] = desc.dims[1] = desc.dims[2] = N;
    return vrc_volume_create(out, vox, sizeof vox, &desc);
}

/* One render of the sphere: step, jitter seed (0: none), pre-integrated. */
static vrc_result render(vrc_image *img, const vrc_volume *v, const vrc_camera *cam, const vrc_tf *tf, double step,
                         int jitter, int preint)
{
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_cache *cache = NULL;
    vrc_result rc;
    bo.step = step;
    bo.storage = VRC_STORAGE_PRESHADE;
    if (jitter) {
        bo.flags |= VRC_BUILD_JITTER;
        bo.jitter_seed = 1;
    }
    co.flags = preint ? VRC_COMPOSITE_PRE_INTEGRATED : 0;
    rc = vrc_cache_build(&cache, v, cam, &bo);
    if (rc == VRC_OK) rc = vrc_composite(img, cache, tf, &co);
    vrc_cache_free(cache);
    return rc;
}

static const char *const names[4] = { "plain", "jitter", "pre-integrated", "pre-integrated + jitter" };

/* The four renders of a sphere of edge `width` and their ring energies;
 * the images are kept in img (freed by the caller). */
static int measure(double width, int size, vrc_image **img, double *err)
{
    /* a thin opaque shell: the band [0.45, 0.55] (0.4 voxel of the ramp of width 4) */
    static const float op[] = { 0.0f, 0.0f, 0.45f, 0.0f, 0.45f, 0.9f, 0.55f, 0.9f, 0.55f, 0.0f, 1.0f, 0.0f };
    static const float col[] = { 0.0f, 0.95f, 0.8f, 0.6f, 1.0f, 0.95f, 0.8f, 0.6f };
    vrc_volume *v = NULL;
    vrc_camera *cam = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_tf *tf = NULL;
    vrc_image *ref = NULL;
    vrc_result r;
    int k;
    co.width = co.height = size;
    if ((r = make_sphere(&v, width)) != VRC_OK) return fail("sphere", r);
    if ((r = vrc_camera_orbit(&cam, v, 30.0, 20.0, 1.3, &co)) != VRC_OK) return fail("camera", r);
    if ((r = vrc_tf_from_points(&tf, col, 2, op, 6, 256)) != VRC_OK) return fail("tf", r);
    if ((r = vrc_image_create(&ref, size, size)) != VRC_OK) return fail("image", r);
    if ((r = render(ref, v, cam, tf, 1.0 / 8.0, 0, 0)) != VRC_OK) return fail("reference", r);
    for (k = 0; k < 4; k++) {
        if ((r = vrc_image_create(&img[k], size, size)) != VRC_OK) return fail("image", r);
        if ((r = render(img[k], v, cam, tf, 1.0, k & 1, k >> 1)) != VRC_OK) return fail(names[k], r);
        err[k] = rms_error(img[k], ref);
    }
    printf("ring energy: RMS error against a plain render at 1/8 voxel, %dx%d, sphere of radius 24 voxels,\n"
           "edge %s, a thin opaque shell of the TF, step 1:\n", size, size,
           width > 0 ? "ramp of 4 voxels (density linear with the radius)" : "binary (0 outside, 1 inside)");
    for (k = 0; k < 4; k++) printf("  %-24s %.6f  (%.2fx below plain)\n", names[k], err[k], err[0] / err[k]);
    vrc_image_free(ref);
    vrc_tf_free(tf);
    vrc_camera_free(cam);
    vrc_volume_free(v);
    return 0;
}

int main(int argc, char **argv)
{
    const char *png = NULL;
    int check = 0, size = 256, i, k, rc = 0;
    vrc_image *img[4] = { NULL, NULL, NULL, NULL }, *bin[4] = { NULL, NULL, NULL, NULL };
    double err[4], err_bin[4];
    vrc_result r;

    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--check") == 0) check = 1;
        else if (strcmp(argv[i], "--png") == 0 && i + 1 < argc) png = argv[++i];
        else if (strcmp(argv[i], "--size") == 0 && i + 1 < argc) size = atoi(argv[++i]);
        else {
            fprintf(stderr, "usage: bench_rings [--check] [--png OUT.png] [--size N]\n");
            return 2;
        }
    }
    if (size < 16 || size > 4096) size = 256;
    if (measure(4.0, size, img, err) || measure(0.0, size, bin, err_bin)) return 1;
    if (png) {
        static const float bg[3] = { 0.06f, 0.07f, 0.09f };
        vrc_image *row = NULL;
        if ((r = vrc_image_create(&row, 4 * size, size)) != VRC_OK) return fail("image", r);
        for (k = 0; k < 4; k++) {
            int y;
            for (y = 0; y < size; y++)
                memcpy(vrc_image_data(row) + 4 * ((size_t)y * 4 * (size_t)size + (size_t)k * (size_t)size),
                       vrc_image_data_const(img[k]) + 4 * (size_t)y * (size_t)size, 4 * (size_t)size * sizeof(float));
        }
        r = vrc_image_write_png(row, png, bg);
        vrc_image_free(row);
        if (r != VRC_OK) return fail(png, r);
        printf("wrote %s (the ramp edge; left to right: %s, %s, %s, %s)\n", png, names[0], names[1], names[2],
               names[3]);
    }
    if (check && !(err[3] * 4.0 <= err[0])) {
        fprintf(stderr, "bench_rings: pre-integrated + jitter is only %.2fx below plain (need 4x)\n", err[0] / err[3]);
        rc = 1;
    }
    for (k = 0; k < 4; k++) {
        vrc_image_free(img[k]);
        vrc_image_free(bin[k]);
    }
    return rc;
}
