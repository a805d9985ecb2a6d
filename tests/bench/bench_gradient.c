/* tests/bench/bench_gradient.c - the composite time of gradient opacity
 * and of a 2D TF against the plain 1D composite, in one run:
 *
 *   bench_gradient [DATA_DIR] [SIZE] [ROUNDS] [THREADS]
 *
 * The CT head (cthead_256x256x99_uint8.raw in DATA_DIR, default
 * $VRC_DATA_DIR; else a 128^3 Shepp-Logan phantom), a SIZE^2 view (512),
 * one cache built with VRC_BUILD_GRADIENT_MAGNITUDE, THREADS composite
 * threads (1), the composites alternating for ROUNDS rounds (15); prints
 * the median of each and its ratio to the plain 1D composite:
 * - "same work": gradient opacity 1 at every magnitude a sample has, and a
 *   2D TF of rectangles over every magnitude equal to the 1D TF, so the
 *   same samples are composited: the cost of the classification alone;
 * - "edges": gradient opacity 0 at rest rising to 1 at a boundary, and a
 *   boundary triangle: what users do, whose rays also go deeper (fewer
 *   terminate early), so more samples are composited.
 * The table time is a composite of a 1x1 rectangle: the tables a TF change
 * makes. Measure on a quiet machine. */
#define _POSIX_C_SOURCE 200809L
#include "vrc.h"
#include "bench_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* The 1D TF's opacity steps as 2D rectangles over all magnitudes. */
static vrc_tf2d *same_as_1d(double gmax)
{
    vrc_tf2d_axes ax;
    vrc_tf2d_widget w[2];
    vrc_tf2d *t = NULL;
    int k;
    memset(&ax, 0, sizeof ax);
    memset(w, 0, sizeof w);
    ax.magnitude_max = gmax > 0 ? gmax : 1.0;
    for (k = 0; k < 2; k++) {
        w[k].kind = VRC_TF2D_RECTANGLE;
        w[k].density[0] = k == 0 ? 39.5 / 255 : 89.5 / 255;
        w[k].density[1] = k == 0 ? 89.4 / 255 : 1.5;
        w[k].magnitude[0] = 0;
        w[k].magnitude[1] = 2 * ax.magnitude_max;
        w[k].rgba[0] = 1.0f;
        w[k].rgba[1] = 0.85f;
        w[k].rgba[2] = 0.7f;
        w[k].rgba[3] = k == 0 ? 0.02f : 0.4f;
    }
    return vrc_tf2d_from_widgets(&t, &ax, w, 2) == VRC_OK ? t : NULL;
}

static vrc_tf2d *edges(double gmax)
{
    vrc_tf2d_axes ax;
    vrc_tf2d_widget w;
    vrc_tf2d *t = NULL;
    memset(&ax, 0, sizeof ax);
    memset(&w, 0, sizeof w);
    ax.magnitude_max = gmax > 0 ? 0.5 * gmax : 1.0;
    w.kind = VRC_TF2D_TRIANGLE;
    w.density[0] = 0.35;
    w.density[1] = 0.25;
    w.magnitude[0] = 0.02 * ax.magnitude_max;
    w.magnitude[1] = ax.magnitude_max;
    w.rgba[0] = 1.0f;
    w.rgba[1] = 0.85f;
    w.rgba[2] = 0.7f;
    w.rgba[3] = 0.5f;
    w.falloff = 0.5f;
    return vrc_tf2d_from_widgets(&t, &ax, &w, 1) == VRC_OK ? t : NULL;
}

enum { N_CASES = 5 };

int main(int argc, char **argv)
{
    static const char *names[N_CASES] = { "plain 1D", "gradient opacity, same work", "2D TF, same work",
                                          "gradient opacity, edges", "2D TF, edges" };
    const char *dir = argc > 1 ? argv[1] : getenv("VRC_DATA_DIR");
    int size = argc > 2 ? atoi(argv[2]) : 512, rounds = argc > 3 ? atoi(argv[3]) : 15;
    int threads = argc > 4 ? atoi(argv[4]) : 1, r, k;
    vrc_volume *v = bench_ct_head_or_phantom(dir);
    vrc_camera_options cop = VRC_CAMERA_OPTIONS_INIT;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT, one = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    vrc_cache *cache = NULL;
    vrc_image *img = NULL;
    vrc_tf *tf = NULL, *gop_same = NULL, *gop_edges = NULL;
    vrc_tf2d *t2_same, *t2_edges;
    float rgba[4 * 256];
    double gmax = 0, *t[N_CASES], tables[N_CASES], med[N_CASES];

    if (!v || size < 16 || rounds < 1 || threads < 1) return 2;
    cop.width = cop.height = size;
    for (k = 0; k < 256; k++) {
        rgba[4 * k] = 1.0f;
        rgba[4 * k + 1] = 0.85f;
        rgba[4 * k + 2] = 0.7f;
        rgba[4 * k + 3] = k < 40 ? 0.0f : k < 90 ? 0.02f : 0.4f;
    }
    bo.flags = VRC_BUILD_GRADIENT_MAGNITUDE;
    if (vrc_camera_orbit(&cam, v, 20, 10, 1.0, &cop) || vrc_cache_build(&cache, v, cam, &bo) ||
        vrc_tf_create(&tf, rgba, 256) || vrc_image_create(&img, size, size) || vrc_cache_gradient_max(cache, &gmax)) {
        fprintf(stderr, "setup: %s\n", vrc_error_message());
        return 2;
    }
    {
        /* same work: 1 at every stored magnitude (codes reach gmax), 0.5 past it */
        float same[] = { 0.0f, 1.0f, (float)(gmax * 1.01), 1.0f, (float)(gmax * 2.0 + 1.0), 0.5f };
        float edge[] = { 0.0f, 0.0f, (float)(0.1 * gmax), 1.0f };
        if (vrc_tf_with_gradient_opacity(&gop_same, tf, same, 3) || vrc_tf_with_gradient_opacity(&gop_edges, tf, edge, 2)) {
            fprintf(stderr, "setup: %s\n", vrc_error_message());
            return 2;
        }
    }
    t2_same = same_as_1d(gmax);
    t2_edges = edges(gmax);
    if (!t2_same || !t2_edges) {
        fprintf(stderr, "2D TFs: %s\n", vrc_error_message());
        return 2;
    }
    co.threads = threads;
    one.threads = 1;
    one.rect[0] = size / 2;
    one.rect[1] = size / 2;
    one.rect[2] = one.rect[3] = 1;
    for (k = 0; k < N_CASES; k++) t[k] = (double *)calloc((size_t)rounds, sizeof(double));
    for (r = -1; r < rounds; r++) /* round -1 warms up */
        for (k = 0; k < N_CASES; k++) {
            const vrc_composite_options *o = &co;
            int pass;
            for (pass = 0; pass < 2; pass++) {
                double t0 = now_ms(), ms;
                vrc_result rc = k == 0 ? vrc_composite(img, cache, tf, o)
                                : k == 1 ? vrc_composite(img, cache, gop_same, o)
                                : k == 2 ? vrc_composite_tf2d(img, cache, t2_same, o)
                                : k == 3 ? vrc_composite(img, cache, gop_edges, o)
                                         : vrc_composite_tf2d(img, cache, t2_edges, o);
                ms = now_ms() - t0;
                if (rc != VRC_OK) {
                    fprintf(stderr, "%s: %s\n", names[k], vrc_error_message());
                    return 2;
                }
                if (r >= 0 && pass == 0) t[k][r] = ms;
                if (r == 0 && pass == 1) tables[k] = ms;
                o = &one;
            }
        }
    printf("%dx%d, %d composite thread%s, gmax %.4g density/mm, median of %d rounds:\n", size, size, threads,
           threads == 1 ? "" : "s", gmax, rounds);
    for (k = 0; k < N_CASES; k++) {
        qsort(t[k], (size_t)rounds, sizeof(double), cmp_double);
        med[k] = t[k][rounds / 2];
        printf("  %-30s %8.2f ms  ratio %.3f   (tables, a 1x1 composite: %.3f ms)\n", names[k], med[k], med[k] / med[0],
               tables[k]);
        free(t[k]);
    }
    vrc_tf2d_free(t2_same);
    vrc_tf2d_free(t2_edges);
    vrc_tf_free(gop_same);
    vrc_tf_free(gop_edges);
    vrc_tf_free(tf);
    vrc_image_free(img);
    vrc_cache_free(cache);
    vrc_camera_free(cam);
    vrc_volume_free(v);
    return 0;
}
