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

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static vrc_volume *head(const char *dir)
{
    char path[4096];
    vrc_volume *v = NULL;
    FILE *f;
    snprintf(path, sizeof path, "%s/cthead_256x256x99_uint8.raw", dir ? dir : ".");
    f = fopen(path, "rb");
    if (f) {
        size_t n = 256u * 256u * 99u;
        unsigned char *voxels = (unsigned char *)malloc(n);
        if (voxels && fread(voxels, 1, n, f) == n) {
            vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
            d.voxel_type = VRC_VOXEL_U8;
            d.dims[0] = d.dims[1] = 256;
            d.dims[2] = 99;
            d.spacing[0] = d.spacing[1] = 1.0;
            d.spacing[2] = 2.0;
            if (vrc_volume_create(&v, voxels, n, &d) != VRC_OK) v = NULL;
        }
        free(voxels);
        fclose(f);
    }
    if (!v) {
        printf("no %s: a 128^3 Shepp-Logan phantom instead\n", path);
        if (vrc_volume_create_phantom(&v, VRC_PHANTOM_SHEPP_LOGAN, 128, VRC_VOXEL_U8) != VRC_OK) return NULL;
    }
    return v;
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : getenv("VRC_DATA_DIR");
    int size = argc > 2 ? atoi(argv[2]) : 512, rounds = argc > 3 ? atoi(argv[3]) : 15, r, k, worst_fail = 0;
    vrc_volume *v = head(dir);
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
    qsort(t_img, (size_t)rounds, sizeof(double), cmp);
    printf("%dx%d, one thread, median of %d: vrc image %.2f ms\n", size, size, rounds, t_img[rounds / 2]);
    for (k = 0; k < 3; k++) {
        double ratio;
        qsort(t_buf[k], (size_t)rounds, sizeof(double), cmp);
        ratio = t_buf[k][rounds / 2] / t_img[rounds / 2];
        printf("  %-30s %.2f ms  ratio %.3f\n", names[k], t_buf[k][rounds / 2], ratio);
        if (ratio > 1.05) worst_fail = 1;
    }
    return worst_fail;
}
