/* tests/host/bench_host_buffer.c - the cost of compositing into a host
 * buffer against a composite into a vrc image, in one run:
 *
 *   bench_host_buffer [DATA_DIR] [SIZE] [ROUNDS]
 *
 * The CT head (cthead_256x256x99_uint8.raw in DATA_DIR, default
 * $VRC_DATA_DIR) or, without it, a 128^3 Shepp-Logan phantom; a SIZE^2
 * view (default 512), one thread, the two composites alternating for
 * ROUNDS rounds (default 15); prints the median times and their ratios for
 * RGBA8 premultiplied, RGBA8 flipped straight and float buffers. Exit 1
 * when a ratio exceeds 1.05 (measure on a quiet machine). */
#define _POSIX_C_SOURCE 200809L
#include "vrc.h"
#include "../bench/bench_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : getenv("VRC_DATA_DIR");
    int size = argc > 2 ? atoi(argv[2]) : 512, rounds = argc > 3 ? atoi(argv[3]) : 15, r, k, worst_fail = 0;
    vrc_volume *v = bench_ct_head_or_phantom(dir);
    vrc_camera_options cop = VRC_CAMERA_OPTIONS_INIT;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_camera *cam;
    vrc_cache *cache;
    vrc_image *img;
    vrc_tf *tf;
    float rgba[4 * 256];
    static const char *names[3] = { "RGBA8 premultiplied", "RGBA8 flipped, straight alpha", "RGBA32F" };
    static const uint32_t formats[3] = { VRC_BUFFER_RGBA8, VRC_BUFFER_RGBA8, VRC_BUFFER_RGBA32F };
    static const uint32_t flags[3] = { 0, VRC_BUFFER_FLIP_Y | VRC_BUFFER_STRAIGHT_ALPHA, 0 };
    double *t_img, *t_buf[3];
    void *buffers[3];

    if (!v || size < 16 || rounds < 1) return 2;
    cop.width = cop.height = size;
    for (k = 0; k < 256; k++) {
        rgba[4 * k] = 1.0f;
        rgba[4 * k + 1] = 0.85f;
        rgba[4 * k + 2] = 0.7f;
        rgba[4 * k + 3] = k < 40 ? 0.0f : k < 90 ? 0.02f : 0.4f;
    }
    if (vrc_camera_orbit(&cam, v, 20, 10, 1.0, &cop) || vrc_cache_build(&cache, v, cam, NULL) ||
        vrc_tf_create(&tf, rgba, 256) || vrc_image_create(&img, size, size)) {
        fprintf(stderr, "setup: %s\n", vrc_error_message());
        return 2;
    }
    co.threads = 1;
    t_img = (double *)calloc((size_t)rounds, sizeof(double));
    for (k = 0; k < 3; k++) {
        t_buf[k] = (double *)calloc((size_t)rounds, sizeof(double));
        buffers[k] = malloc((size_t)size * size * (formats[k] == VRC_BUFFER_RGBA8 ? 4 : 16));
    }
    for (r = 0; r < rounds; r++) {
        double t = now_ms();
        vrc_composite(img, cache, tf, &co);
        t_img[r] = now_ms() - t;
        for (k = 0; k < 3; k++) {
            vrc_host_buffer hb = VRC_HOST_BUFFER_INIT;
            hb.format = formats[k];
            hb.flags = flags[k];
            hb.width = hb.height = size;
            hb.pixels = buffers[k];
            t = now_ms();
            if (vrc_composite_to_buffer(&hb, cache, tf, &co) != VRC_OK) {
                fprintf(stderr, "vrc_composite_to_buffer: %s\n", vrc_error_message());
                return 2;
            }
            t_buf[k][r] = now_ms() - t;
        }
    }
    qsort(t_img, (size_t)rounds, sizeof(double), cmp_double);
    printf("%dx%d, one thread, median of %d: vrc image %.2f ms\n", size, size, rounds, t_img[rounds / 2]);
    for (k = 0; k < 3; k++) {
        double ratio;
        qsort(t_buf[k], (size_t)rounds, sizeof(double), cmp_double);
        ratio = t_buf[k][rounds / 2] / t_img[rounds / 2];
        printf("  %-30s %.2f ms  ratio %.3f\n", names[k], t_buf[k][rounds / 2], ratio);
        if (ratio > 1.05) worst_fail = 1;
    }
    return worst_fail;
}
