/* cli/cmd_bench.c - `vrc bench`: build, composite and direct rendering of
 * one view measured in one run, with the machine's memcpy bandwidth as the
 * yardstick of the composite's streaming rate. Figures are ratios of
 * things measured side by side, so a noisy machine moves both. */
#include "cli.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static void usage(FILE *f)
{
    fprintf(f, "usage: vrc bench [--volume FILE --dims X,Y,Z --type u8|u16|f32 [--spacing SX,SY,SZ]]\n"
               "                 [--size WxH] [--frames N] [--step S] [--air A] [--threads N]\n"
               "                 [--azimuth DEG] [--elevation DEG] [--zoom Z] [--ortho] [--json]\n\n"
               "Without --volume, uses a procedural 256^3 body of air, soft and hard material.\n"
               "Composites N different TFs (default 16; a ramp whose threshold moves, as when a user\n"
               "drags a control point) and reports medians. --json prints one JSON object.\n");
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* Frame f of n: an opacity ramp whose threshold moves across the densities. */
static vrc_result bench_tf(int f, int n, vrc_tf **out)
{
    float t = n > 1 ? (float)f / (float)(n - 1) : 0.5f;
    float x0 = 0.12f + 0.55f * t, x1 = x0 + 0.2f;
    float color[] = { 0.0f, 0.9f, 0.5f, 0.3f, x0, 0.95f, 0.7f, 0.5f, 1.0f, 1.0f, 1.0f, 0.95f };
    float opacity[] = { 0.0f, 0.0f, x0, 0.0f, x1, 0.3f + 0.4f * t, 1.0f, 0.9f };
    return vrc_tf_from_points(out, color, 3, opacity, 4, 256);
}

/* Best of three copies of a buffer far larger than the caches. */
static double memcpy_gbps(void)
{
    size_t n = (size_t)256 << 20;
    char *a = (char *)malloc(n), *b = (char *)malloc(n);
    double best = 1e30;
    int k;
    if (!a || !b) {
        free(a);
        free(b);
        return 0;
    }
    memset(a, 1, n);
    memset(b, 2, n);
    for (k = 0; k < 3; k++) {
        double t0 = cli_now_ms(), dt;
        memcpy(k % 2 ? a : b, k % 2 ? b : a, n);
        dt = cli_now_ms() - t0;
        if (dt < best) best = dt;
    }
    k = a[n / 3] + b[n / 2]; /* keep the copies observable */
    free(a);
    free(b);
    return k >= 0 ? (double)n / (best * 1e6) : 0;
}

/* Median composite ms over the frames with `threads`; stream bytes too. */
static vrc_result time_composites(vrc_cache *cache, vrc_tf **tfs, int n, int32_t threads, double *ms,
                                  double *gbps)
{
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_image *img = NULL;
    double *t = (double *)calloc((size_t)n, sizeof(double)), *rate = (double *)calloc((size_t)n, sizeof(double));
    double per_sample, per_ray;
    uint64_t rays = (uint64_t)vrc_cache_width(cache) * (uint64_t)vrc_cache_height(cache);
    vrc_result r = vrc_image_create(&img, vrc_cache_width(cache), vrc_cache_height(cache));
    int f;
    if (!t || !rate) r = VRC_ENOMEM;
    co.threads = threads;
    vrc_cache_stream_bytes(cache, &per_sample, &per_ray);
    if (r == VRC_OK) r = vrc_composite(img, cache, tfs[0], &co); /* warm up */
    for (f = 0; f < n && r == VRC_OK; f++) {
        uint64_t visited = 0;
        double t0 = cli_now_ms();
        r = vrc_composite(img, cache, tfs[f], &co);
        t[f] = cli_now_ms() - t0;
        if (r == VRC_OK) r = vrc_composite_count_samples(&visited, cache, tfs[f], &co);
        rate[f] = ((double)visited * per_sample + (double)rays * per_ray) / (t[f] * 1e6);
    }
    if (r == VRC_OK) {
        *ms = median(t, n);
        *gbps = median(rate, n);
    }
    free(t);
    free(rate);
    vrc_image_free(img);
    return r;
}

int cli_bench(int argc, char **argv)
{
    cli_raw raw;
    cli_view view;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_volume *vol = NULL;
    vrc_camera *cam = NULL;
    vrc_cache *cache = NULL;
    vrc_image *img = NULL;
    vrc_tf **tfs = NULL;
    vrc_cache_stats st = VRC_CACHE_STATS_INIT;
    long frames = 16, threads = 0;
    int i, rc = CLI_OK, json = 0, f, n_direct = 3;
    double build_ms = 0, direct[3], direct_ms = 0, comp_ms = 0, comp1_ms = 0, gbps = 0, gbps1 = 0, mem = 0;
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    vrc_result r;
    const char *what;

    memset(&raw, 0, sizeof raw);
    cli_view_defaults(&view, 512, 512);
    for (i = 1; i < argc; i++) {
        const char *val;
        int missing = 0, used;
        if (cli_is_flag(argv[i], "--help") || cli_is_flag(argv[i], "-h")) {
            usage(stdout);
            return CLI_OK;
        }
        if ((used = cli_view_arg("bench", argc, argv, &i, &view)) != 0 ||
            (used = cli_raw_arg("bench", argc, argv, &i, &raw)) != 0) {
            if (used < 0) return CLI_USAGE;
            continue;
        }
        if ((val = cli_arg_value(argc, argv, &i, "--volume", &missing)) != NULL) raw.path = val;
        else if ((val = cli_arg_value(argc, argv, &i, "--frames", &missing)) != NULL) {
            if (!cli_parse_int(val, 1, 10000, &frames)) return cli_usage_error("bench", "bad --frames '%s'", val);
        } else if ((val = cli_arg_value(argc, argv, &i, "--step", &missing)) != NULL) {
            if (!cli_parse_double(val, &bo.step) || bo.step <= 0) return cli_usage_error("bench", "bad --step '%s'", val);
        } else if ((val = cli_arg_value(argc, argv, &i, "--air", &missing)) != NULL) {
            if (!cli_parse_double(val, &bo.air_threshold)) return cli_usage_error("bench", "bad --air '%s'", val);
        } else if ((val = cli_arg_value(argc, argv, &i, "--threads", &missing)) != NULL) {
            if (!cli_parse_int(val, 0, 256, &threads)) return cli_usage_error("bench", "bad --threads '%s'", val);
        } else if (cli_is_flag(argv[i], "--json")) {
            json = 1;
        } else {
            return cli_usage_error("bench", missing ? "%s needs a value" : "unknown option '%s'", argv[i]);
        }
    }
    if (cores < 1) cores = 1;
    if (threads == 0) threads = cores;
    bo.threads = co.threads = (int32_t)threads;

    if (raw.path) {
        rc = cli_load_raw("bench", &raw, &vol);
        what = raw.path;
    } else {
        r = vrc_volume_create_phantom(&vol, VRC_PHANTOM_TISSUE, 256, VRC_VOXEL_U8);
        if (r != VRC_OK) rc = cli_fail("bench", "phantom", r);
        what = "procedural tissue 256^3";
    }
    if (rc != CLI_OK) return rc;
    tfs = (vrc_tf **)calloc((size_t)frames, sizeof *tfs);
    if (!tfs) rc = cli_fail("bench", "TFs", VRC_ENOMEM);
    for (f = 0; f < frames && rc == CLI_OK; f++)
        if ((r = bench_tf(f, (int)frames, &tfs[f])) != VRC_OK) rc = cli_fail("bench", "TF", r);

    if (rc == CLI_OK && (r = cli_view_camera(&view, vol, &cam)) != VRC_OK) rc = cli_fail("bench", "camera", r);
    if (rc == CLI_OK) {
        double t0 = cli_now_ms();
        r = vrc_cache_build(&cache, vol, cam, &bo);
        build_ms = cli_now_ms() - t0;
        if (r != VRC_OK) rc = cli_fail("bench", "cache build", r);
        else vrc_cache_get_stats(&st, cache);
    }
    if (rc == CLI_OK && (r = vrc_image_create(&img, view.width, view.height)) != VRC_OK) rc = cli_fail("bench", "image", r);
    /* direct renders of the first, middle and last TF: the baseline */
    for (f = 0; f < n_direct && rc == CLI_OK; f++) {
        int k = f == 0 ? 0 : f == 1 ? (int)frames / 2 : (int)frames - 1;
        double t0 = cli_now_ms();
        r = vrc_render_direct(img, vol, cam, tfs[k], &bo, &co);
        direct[f] = cli_now_ms() - t0;
        if (r != VRC_OK) rc = cli_fail("bench", "direct render", r);
    }
    if (rc == CLI_OK) direct_ms = median(direct, n_direct);
    if (rc == CLI_OK && (r = time_composites(cache, tfs, (int)frames, (int32_t)threads, &comp_ms, &gbps)) != VRC_OK)
        rc = cli_fail("bench", "composite", r);
    if (rc == CLI_OK && (r = time_composites(cache, tfs, (int)frames, 1, &comp1_ms, &gbps1)) != VRC_OK)
        rc = cli_fail("bench", "composite", r);
    if (rc == CLI_OK) mem = memcpy_gbps();

    if (rc == CLI_OK && json) {
        printf("{\"volume\": \"%s\", \"width\": %d, \"height\": %d, \"frames\": %ld, \"step\": %g, "
               "\"air_threshold\": %g, \"build_ms\": %.3f, \"direct_ms\": %.3f, \"composite_ms\": %.3f, "
               "\"composite_1thread_ms\": %.3f, \"speedup_vs_direct\": %.2f, \"samples\": %llu, "
               "\"bytes\": %llu, \"bytes_per_sample\": %.3f, \"stream_gbps\": %.3f, \"memcpy_gbps\": %.3f, "
               "\"bandwidth_fraction\": %.3f, \"threads\": %ld, \"thread_scaling\": %.3f}\n",
               what, (int)view.width, (int)view.height, frames, st.step, bo.air_threshold, build_ms, direct_ms,
               comp_ms, comp1_ms, direct_ms / comp_ms, (unsigned long long)st.samples,
               (unsigned long long)st.bytes, st.bytes_per_sample, gbps, mem, mem > 0 ? gbps / mem : 0.0, threads,
               comp1_ms / comp_ms);
    } else if (rc == CLI_OK) {
        printf("vrc bench: %s, %dx%d, step %g, air %g, %ld TFs, %ld threads\n", what, (int)view.width,
               (int)view.height, st.step, bo.air_threshold, frames, threads);
        printf("  build                 %10.1f ms\n", build_ms);
        printf("  samples stored        %10llu  (%.2f bytes/sample, %.1f MB)\n", (unsigned long long)st.samples,
               st.bytes_per_sample, (double)st.bytes / 1e6);
        printf("  direct render         %10.1f ms  (median of %d TFs)\n", direct_ms, n_direct);
        printf("  composite             %10.2f ms  (median of %ld TFs)\n", comp_ms, frames);
        printf("  speedup vs direct     %10.1f x\n", direct_ms / comp_ms);
        printf("  composite, 1 thread   %10.2f ms\n", comp1_ms);
        printf("  thread scaling        %10.2f x  (%ld threads vs 1)\n", comp1_ms / comp_ms, threads);
        printf("  composite streams     %10.2f GB/s\n", gbps);
        printf("  memcpy bandwidth      %10.2f GB/s\n", mem);
        printf("  bandwidth fraction    %10.3f\n", mem > 0 ? gbps / mem : 0.0);
    }
    for (f = 0; tfs && f < frames; f++) vrc_tf_free(tfs[f]);
    free(tfs);
    vrc_image_free(img);
    vrc_cache_free(cache);
    vrc_camera_free(cam);
    vrc_volume_free(vol);
    return rc;
}
