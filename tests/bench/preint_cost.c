/* tests/bench/preint_cost.c - what pre-integration costs on the CT head.
 *
 * Builds the CT head (cthead_256x256x99_uint8.raw, spacing 1, 1, 2) at
 * 512 x 512 (PRESHADE, one sample per voxel, air 0.15) at 8 and at 12 density bits,
 * then times vrc_composite plain and with VRC_COMPOSITE_PRE_INTEGRATED,
 * the best of `repeats` each, and their ratio. The table build per TF
 * change is the time of a composite of a 1 x 1 rectangle with the option
 * less the same without it (both make their tables; only one builds the
 * pairs). Ratios of one run are indicative under load.
 *
 *   build/tests/bench_preint_cost [DATA_DIR (../shared/data)] [REPEATS (7)]
 */
#define _POSIX_C_SOURCE 200809L
#include "vrc.h"
#include "bench_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static int fail(const char *what, vrc_result rc)
{
    fprintf(stderr, "bench_preint_cost: %s: %s (%s)\n", what, vrc_result_string(rc), vrc_error_message());
    return 1;
}

/* The best time of `repeats` composites with these flags (and rect). */
static double best_ms(vrc_image *img, const vrc_cache *c, const vrc_tf *tf, uint32_t flags, int small, int repeats)
{
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    double best = 1e30;
    int i;
    co.flags = flags;
    if (small) co.rect[2] = co.rect[3] = 1;
    for (i = 0; i < repeats; i++) {
        double t = now_ms(), dt;
        if (vrc_composite(img, c, tf, &co) != VRC_OK) return -1.0;
        dt = now_ms() - t;
        if (dt < best) best = dt;
    }
    return best;
}

int main(int argc, char **argv)
{
    static const float op[] = { 0.0f, 0.0f, 0.3f, 0.0f, 0.35f, 0.15f, 0.45f, 0.0f, 0.6f, 0.0f, 0.8f, 0.8f, 1.0f, 0.9f };
    static const float col[] = { 0.0f, 0.9f, 0.6f, 0.5f, 0.5f, 0.95f, 0.75f, 0.6f, 1.0f, 1.0f, 1.0f, 0.95f };
    const char *dir = argc > 1 ? argv[1] : "../shared/data";
    int repeats = argc > 2 ? atoi(argv[2]) : 7, b;
    char path[4096];
    vrc_volume *v = NULL;
    vrc_camera *cam = NULL;
    vrc_camera_options cop = VRC_CAMERA_OPTIONS_INIT;
    vrc_tf *tf = NULL;
    vrc_image *img = NULL;
    vrc_result r;
    int loaded;
    if (repeats < 1) repeats = 1;
    loaded = bench_ct_head(dir, &v, path);
    if (loaded == 0) {
        printf("bench_preint_cost: skipped: %s is absent\n", path);
        return 0;
    }
    if (loaded < 0) {
        fprintf(stderr, "bench_preint_cost: cannot read %s (%s)\n", path, vrc_error_message());
        return 1;
    }
    cop.width = cop.height = 512;
    if ((r = vrc_camera_orbit(&cam, v, 30.0, 20.0, 1.0, &cop)) != VRC_OK) return fail("camera", r);
    if ((r = vrc_tf_from_points(&tf, col, 3, op, 7, 256)) != VRC_OK) return fail("tf", r);
    if ((r = vrc_image_create(&img, 512, 512)) != VRC_OK) return fail("image", r);
    printf("CT head 256x256x99 at 512x512, step 1, PRESHADE, air 0.15, best of %d\n", repeats);
    for (b = 0; b < 2; b++) {
        vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
        vrc_cache *cache = NULL;
        double plain, pre, t_plain, t_pre;
        bo.density_bits = b ? 12 : 8;
        bo.air_threshold = 0.15; /* as the README's vrc bench figures */
        if ((r = vrc_cache_build(&cache, v, cam, &bo)) != VRC_OK) return fail("build", r);
        plain = best_ms(img, cache, tf, 0, 0, repeats);
        pre = best_ms(img, cache, tf, VRC_COMPOSITE_PRE_INTEGRATED, 0, repeats);
        t_plain = best_ms(img, cache, tf, 0, 1, repeats);
        t_pre = best_ms(img, cache, tf, VRC_COMPOSITE_PRE_INTEGRATED, 1, repeats);
        if (plain < 0 || pre < 0 || t_plain < 0 || t_pre < 0) return fail("composite", VRC_EINVAL);
        printf("  %2u bits: composite plain %.2f ms, pre-integrated %.2f ms: %.2fx; table build per TF change %.3f ms%s\n",
               (unsigned)bo.density_bits, plain, pre, pre / plain, t_pre - t_plain,
               b ? " (integral functions, pairs per sample)" : " (256 x 256 pairs)");
        vrc_cache_free(cache);
    }
    vrc_image_free(img);
    vrc_tf_free(tf);
    vrc_camera_free(cam);
    vrc_volume_free(v);
    return 0;
}
