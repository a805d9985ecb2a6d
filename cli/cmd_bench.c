/* cli/cmd_bench.c - `vrc bench`: build, composite and direct rendering of
 * one view measured in one run, with a streaming read of as many bytes as a
 * composite reads, on as many threads, as the yardstick of the composite's
 * streaming rate. Figures are ratios of things measured side by side, so a
 * noisy machine moves both. */
#include "cli.h"
#include "bench_entropy.h"
#include "bench_paced.h"
#include "bench_progressive.h"

#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *f)
{
    fprintf(f, "usage: vrc bench [--volume FILE [--dims X,Y,Z --type T] [--spacing SX,SY,SZ] [--window LO,HI]]\n"
               "                 [--size WxH] [--frames N] [--step S] [--air A] [--threads N]\n"
               "                 [--azimuth DEG] [--elevation DEG] [--zoom Z] [--roll DEG] [--ortho] [--json] [--quick]\n"
               "                 [--density-bits 8|12|16]\n\n"
               "FILE: NRRD, MetaImage or raw (with --dims and --type, as in 'vrc render').\n"
               "Without --volume, uses a procedural 256^3 body of air, soft and hard material.\n"
               "Composites N different TFs (default 16; a ramp whose threshold moves, as when a user\n"
               "drags a control point) and reports medians, on all threads and on one, back to back\n"
               "and then paced as a drag's frames come (each after a 10 ms pause, the two in turn).\n"
               "The composites on several threads run on a thread pool kept for the run, as a host's\n"
               "frames would (vrc/thread_pool.h); beside them, frame by frame, the same composites\n"
               "on threads each call starts and joins.\n"
               "Then a table of every storage kind and run encoding, the entropy of the shaded\n"
               "caches' sample fields (what a coder of each value, alone or knowing the one before,\n"
               "needs), lazy shading, a light change on a reflection-cube cache against a rebuild,\n"
               "and the cube's error against preshading (--quick leaves these out).\n"
               "Always: a 10-level TF edit at three places and an edit of every level's opacity through\n"
               "a composite state, and the k=4 coarse pass (their frames back to back as in a drag, in\n"
               "3 rounds with full composites of the same TFs), the coarse pass's refinement against a\n"
               "full composite, and a coarse view change (lazy k=4 build + composite) against the\n"
               "eager build (vrc/progressive.h), each frame of these two timed beside the full\n"
               "operation, so the ratios hold on a shared machine.\n"
               "The composite at 12 and 16 density bits against 8 (PLAIN and PACKED preshade caches,\n"
               "same TFs, composited in turn) is always measured; an 8-bit volume is widened to u16\n"
               "(v * 257, the same densities) for it, as CT data would be.\n"
               "--json prints one JSON object.\n");
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

double bench_median(double *v, int n)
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

/* One thread's share of the streaming read: sum its slice, 8 bytes at a
 * time with four chains, so the loads stream and do not wait on each other. */
typedef struct read_slice {
    const uint64_t *p;
    size_t words;
    uint64_t sum;
} read_slice;

static void *read_slice_run(void *arg)
{
    read_slice *s = (read_slice *)arg;
    uint64_t a = 0, b = 0, c = 0, d = 0;
    size_t i = 0;
    for (; i + 4 <= s->words; i += 4) {
        a += s->p[i];
        b += s->p[i + 1];
        c += s->p[i + 2];
        d += s->p[i + 3];
    }
    for (; i < s->words; i++) a += s->p[i];
    s->sum = a + b + c + d;
    return NULL;
}

/* GB/s of reading `bytes` bytes once, split over `threads` threads: the
 * best of 5 reads of one buffer. This is what a composite does in one
 * frame, read `bytes` (vrc_composite_count_bytes) on `threads` threads, so
 * the composite's rate over this one is the fraction of the bandwidth it
 * gets. 0 on failure. */
static double read_gbps(uint64_t bytes, long threads)
{
    size_t words = (size_t)((bytes + 7) / 8), t;
    uint64_t *buf;
    read_slice *sl;
    pthread_t *th;
    char *started;
    double best = 1e30;
    uint64_t sink = 0;
    int k;
    if (words == 0 || threads < 1 || (uint64_t)words > SIZE_MAX / 8) return 0;
    buf = (uint64_t *)malloc(words * 8);
    sl = (read_slice *)calloc((size_t)threads, sizeof *sl);
    th = (pthread_t *)calloc((size_t)threads, sizeof *th);
    started = (char *)calloc((size_t)threads, 1);
    if (!buf || !sl || !th || !started) {
        free(buf);
        free(sl);
        free(th);
        free(started);
        return 0;
    }
    for (t = 0; t < words; t++) buf[t] = (uint64_t)t * 0x9e3779b97f4a7c15ULL;
    for (k = 0; k < 6; k++) {
        double t0 = cli_now_ms(), dt;
        for (t = 0; t < (size_t)threads; t++) {
            size_t lo = words * t / (size_t)threads, hi = words * (t + 1) / (size_t)threads;
            sl[t].p = buf + lo;
            sl[t].words = hi - lo;
            /* slice 0 on this thread; a slice whose thread fails, too */
            started[t] = t > 0 && pthread_create(&th[t], NULL, read_slice_run, &sl[t]) == 0;
            if (!started[t]) read_slice_run(&sl[t]);
        }
        for (t = 1; t < (size_t)threads; t++)
            if (started[t]) pthread_join(th[t], NULL);
        dt = cli_now_ms() - t0;
        for (t = 0; t < (size_t)threads; t++) sink += sl[t].sum;
        if (k > 0 && dt < best) best = dt; /* the first read warms the pages */
    }
    free(buf);
    free(sl);
    free(th);
    free(started);
    return sink != 1 ? (double)bytes / (best * 1e6) : 0; /* keep the sums observable */
}

/* Median composite ms over the frames with `threads` (on `pool` when not
 * NULL); its streaming rate (the bytes each frame reads,
 * vrc_composite_count_bytes, over its time) and the median bytes a frame
 * reads. */
static vrc_result time_composites(vrc_cache *cache, vrc_tf **tfs, int n, int32_t threads, vrc_thread_pool *pool,
                                  double *ms, double *gbps, double *frame_bytes)
{
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_image *img = NULL;
    double *t = (double *)calloc((size_t)n, sizeof(double)), *rate = (double *)calloc((size_t)n, sizeof(double));
    double *read = (double *)calloc((size_t)n, sizeof(double));
    vrc_result r = vrc_image_create(&img, vrc_cache_width(cache), vrc_cache_height(cache));
    int f;
    if (!t || !rate || !read) r = VRC_ENOMEM;
    co.threads = threads;
    co.pool = pool;
    if (r == VRC_OK) r = vrc_composite(img, cache, tfs[0], &co); /* warm up */
    for (f = 0; f < n && r == VRC_OK; f++) {
        uint64_t bytes = 0;
        double t0 = cli_now_ms();
        r = vrc_composite(img, cache, tfs[f], &co);
        t[f] = cli_now_ms() - t0;
        if (r == VRC_OK) r = vrc_composite_count_bytes(&bytes, cache, tfs[f], &co);
        read[f] = (double)bytes;
        rate[f] = (double)bytes / (t[f] * 1e6);
    }
    if (r == VRC_OK) {
        *ms = bench_median(t, n);
        *gbps = bench_median(rate, n);
        if (frame_bytes) *frame_bytes = bench_median(read, n);
    }
    free(t);
    free(rate);
    free(read);
    vrc_image_free(img);
    return r;
}

/* Two ways of compositing the same TFs, frame by frame (b right after a, so
 * a passing load weighs on both): the medians, the median of the frames'
 * b / a ratios, and whether every frame's two images are the same bits.
 * b_env: an environment variable set to "1" while b runs (VRC_SCALAR: the
 * scalar loop; VRC_NO_AVX2: the loops' SSE2 build), or NULL. */
static vrc_result time_pair(vrc_cache *cache, vrc_tf **tfs, int n, const vrc_composite_options *co_a,
                            const vrc_composite_options *co_b, const char *b_env, double *ms, double *b_ms,
                            double *ratio, int *identical)
{
    vrc_image *a = NULL, *b = NULL;
    double *t = (double *)calloc((size_t)n, sizeof(double)), *ts = (double *)calloc((size_t)n, sizeof(double));
    double *q = (double *)calloc((size_t)n, sizeof(double));
    vrc_result r = t && ts && q ? VRC_OK : VRC_ENOMEM;
    const size_t floats = (size_t)vrc_cache_width(cache) * (size_t)vrc_cache_height(cache) * 4;
    const char *given = b_env ? getenv(b_env) : NULL; /* a user's setting stays for the default loop */
    char *kept = given ? strdup(given) : NULL;
    int f;
    *identical = 1;
    if (given && !kept) r = VRC_ENOMEM;
    if (r == VRC_OK) r = vrc_image_create(&a, vrc_cache_width(cache), vrc_cache_height(cache));
    if (r == VRC_OK) r = vrc_image_create(&b, vrc_cache_width(cache), vrc_cache_height(cache));
    for (f = 0; f < n && r == VRC_OK; f++) {
        double t0 = cli_now_ms();
        r = vrc_composite(a, cache, tfs[f], co_a);
        t[f] = cli_now_ms() - t0;
        if (b_env) setenv(b_env, "1", 1);
        t0 = cli_now_ms();
        if (r == VRC_OK) r = vrc_composite(b, cache, tfs[f], co_b);
        ts[f] = cli_now_ms() - t0;
        if (b_env && kept) setenv(b_env, kept, 1);
        else if (b_env) unsetenv(b_env);
        q[f] = t[f] > 0 ? ts[f] / t[f] : 0;
        if (memcmp(vrc_image_data_const(a), vrc_image_data_const(b), floats * sizeof(float)) != 0) *identical = 0;
    }
    if (r == VRC_OK) {
        *ms = bench_median(t, n);
        *b_ms = bench_median(ts, n);
        *ratio = bench_median(q, n);
    }
    free(kept);
    free(t);
    free(ts);
    free(q);
    vrc_image_free(a);
    vrc_image_free(b);
    return r;
}

static const char *storage_name(uint32_t s)
{
    return s == VRC_STORAGE_PRESHADE ? "preshade" : s == VRC_STORAGE_REFLECTION_CUBE ? "cube" : "none";
}

/* Max and mean absolute difference over all channels of two images. */
static void image_error(const vrc_image *a, const vrc_image *b, double *max, double *mean)
{
    size_t i, n = (size_t)vrc_image_width(a) * (size_t)vrc_image_height(a) * 4;
    const float *x = vrc_image_data_const(a), *y = vrc_image_data_const(b);
    double m = 0, sum = 0;
    for (i = 0; i < n; i++) {
        double d = x[i] > y[i] ? x[i] - y[i] : y[i] - x[i];
        if (d > m) m = d;
        sum += d;
    }
    *max = m;
    *mean = sum / (double)n;
}

/* An 8-bit volume as u16 with the same densities (v * 257 over 0..65535),
 * so the depths compare on one volume; others are kept (NULL). */
static vrc_result widen_u8(const vrc_volume *vol, vrc_volume **out, uint16_t **voxels)
{
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    const uint8_t *v8 = (const uint8_t *)vrc_volume_voxels(vol);
    size_t n, i;
    *out = NULL;
    *voxels = NULL;
    if (vrc_volume_voxel_type(vol) != VRC_VOXEL_U8) return VRC_OK;
    vrc_volume_dims(vol, d.dims);
    vrc_volume_spacing(vol, d.spacing);
    n = (size_t)d.dims[0] * (size_t)d.dims[1] * (size_t)d.dims[2];
    *voxels = (uint16_t *)malloc(n * sizeof(uint16_t));
    if (!*voxels) return VRC_ENOMEM;
    for (i = 0; i < n; i++) (*voxels)[i] = (uint16_t)(v8[i] * 257u);
    d.voxel_type = VRC_VOXEL_U16;
    d.window[0] = 0;
    d.window[1] = 65535;
    d.flags = VRC_VOLUME_BORROW;
    return vrc_volume_create(out, *voxels, n * sizeof(uint16_t), &d);
}

/* Composite time at 12 and 16 density bits against 8 on one view and the
 * same TFs, for a PLAIN and a PACKED preshade cache: one line each (or
 * JSON keys), as ratios of medians. The six caches are composited in turn
 * for each TF, so a load that comes and goes touches every depth alike. */
static int bench_depths(const vrc_volume *vol, const vrc_camera *cam, vrc_build_options bo, vrc_tf **tfs,
                        int frames, int32_t threads, vrc_thread_pool *pool, int json)
{
    static const uint32_t depths[3] = { 8, 12, 16 };
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_volume *wide = NULL;
    vrc_cache *c[6] = { NULL, NULL, NULL, NULL, NULL, NULL };
    vrc_image *img = NULL;
    uint16_t *voxels = NULL;
    double ms[6] = { 0, 0, 0, 0, 0, 0 }, *t = (double *)calloc((size_t)frames * 6, sizeof(double));
    int k, f;
    vrc_result r = t ? widen_u8(vol, &wide, &voxels) : VRC_ENOMEM;
    co.threads = threads;
    co.pool = pool;
    for (k = 0; k < 6 && r == VRC_OK; k++) {
        bo.storage = VRC_STORAGE_PRESHADE;
        bo.encoding = k >= 3 ? VRC_ENCODING_PACKED : VRC_ENCODING_PLAIN;
        bo.flags = 0;
        bo.density_bits = depths[k % 3];
        r = vrc_cache_build(&c[k], wide ? wide : vol, cam, &bo);
    }
    if (r == VRC_OK) r = vrc_image_create(&img, vrc_camera_width(cam), vrc_camera_height(cam));
    for (k = 0; k < 6 && r == VRC_OK; k++) r = vrc_composite(img, c[k], tfs[0], &co); /* warm up */
    for (f = 0; f < frames && r == VRC_OK; f++)
        for (k = 0; k < 6 && r == VRC_OK; k++) {
            double t0 = cli_now_ms();
            r = vrc_composite(img, c[k], tfs[f], &co);
            t[(size_t)k * (size_t)frames + (size_t)f] = cli_now_ms() - t0;
        }
    for (k = 0; k < 6 && r == VRC_OK; k++) ms[k] = bench_median(t + (size_t)k * (size_t)frames, frames);
    for (k = 0; k < 6; k++) vrc_cache_free(c[k]);
    vrc_image_free(img);
    vrc_volume_free(wide);
    free(voxels);
    free(t);
    if (r != VRC_OK) return cli_fail("bench", "density depths", r);
    if (json)
        printf(", \"composite_ms_8bit\": %.3f, \"composite_ms_12bit\": %.3f, \"composite_ms_16bit\": %.3f, "
               "\"ratio_12_vs_8\": %.3f, \"ratio_16_vs_8\": %.3f, \"packed_composite_ms_8bit\": %.3f, "
               "\"packed_ratio_12_vs_8\": %.3f, \"packed_ratio_16_vs_8\": %.3f",
               ms[0], ms[1], ms[2], ms[1] / ms[0], ms[2] / ms[0], ms[3], ms[4] / ms[3], ms[5] / ms[3]);
    else
        printf("  density bits 8/12/16  %6.2f / %.2f / %.2f ms plain (12: %.2fx, 16: %.2fx of 8), "
               "packed %.2fx, %.2fx%s\n",
               ms[0], ms[1], ms[2], ms[1] / ms[0], ms[2] / ms[0], ms[4] / ms[3], ms[5] / ms[3],
               wide ? " (widened to u16)" : "");
    return CLI_OK;
}

/* The method's variants on the same view: every storage x encoding, lazy
 * shading, a light change on a REFLECTION_CUBE cache against a rebuild,
 * and the cube's error against preshading. Prints a table or JSON. */
static int bench_method(const vrc_volume *vol, const vrc_camera *cam, vrc_build_options bo, vrc_tf **tfs,
                        int frames, int32_t threads, vrc_thread_pool *pool, int json)
{
    static const uint32_t storages[] = { VRC_STORAGE_PRESHADE, VRC_STORAGE_REFLECTION_CUBE, VRC_STORAGE_NONE };
    static const uint32_t cube_res[] = { 8, 32, 96 };
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_shading side = VRC_SHADING_INIT;
    vrc_image *ref = NULL, *img = NULL;
    int32_t w = vrc_camera_width(cam), h = vrc_camera_height(cam);
    double plain_ms[3] = { 0, 0, 0 };
    bench_entropy ent[2];
    int n_ent = 0;
    size_t s;
    int e, k, first = 1;
    vrc_result r = vrc_image_create(&ref, w, h);
    if (r == VRC_OK) r = vrc_image_create(&img, w, h);
    co.threads = threads;
    co.pool = pool;
    side.light_direction[0] = 1.0;
    side.light_direction[1] = -0.6;
    side.light_direction[2] = 0.7;

    if (json) printf(", \"storage_table\": [");
    else printf("\n  %-9s %-7s %10s %13s %12s %9s %12s %10s\n", "storage", "runs", "build ms", "composite ms",
                "bytes/sample", "vs plain", "frame bytes", "bandwidth");
    for (s = 0; s < 3 && r == VRC_OK; s++)
        for (e = VRC_ENCODING_PLAIN; e <= VRC_ENCODING_PACKED && r == VRC_OK; e++) {
            vrc_cache *c = NULL;
            vrc_cache_stats st = VRC_CACHE_STATS_INIT;
            double t0 = cli_now_ms(), build_ms, ms = 0, gbps = 0, frame_bytes = 0, mem = 0;
            bo.storage = storages[s];
            bo.encoding = (uint32_t)e;
            bo.flags = 0;
            r = vrc_cache_build(&c, vol, cam, &bo);
            build_ms = cli_now_ms() - t0;
            if (r == VRC_OK) r = time_composites(c, tfs, frames, threads, pool, &ms, &gbps, &frame_bytes);
            if (r == VRC_OK) r = vrc_cache_get_stats(&st, c);
            if (r == VRC_OK) mem = read_gbps((uint64_t)frame_bytes, threads); /* the yardstick, beside it */
            /* the fields' entropy of each shaded storage (the same samples in either encoding) */
            if (r == VRC_OK && e == VRC_ENCODING_PLAIN && storages[s] != VRC_STORAGE_NONE)
                r = bench_field_entropy(c, storage_name(storages[s]), &ent[n_ent++]);
            if (r == VRC_OK) {
                if (e == VRC_ENCODING_PLAIN) plain_ms[s] = ms;
                if (json)
                    printf("%s{\"storage\": \"%s\", \"encoding\": \"%s\", \"build_ms\": %.3f, \"composite_ms\": %.3f, "
                           "\"bytes_per_sample\": %.3f, \"composite_vs_plain\": %.3f, \"frame_bytes\": %.0f, "
                           "\"stream_gbps\": %.3f, \"read_gbps\": %.3f, \"bandwidth_fraction\": %.3f}",
                           first ? "" : ", ", storage_name(storages[s]), e == VRC_ENCODING_PLAIN ? "plain" : "packed",
                           build_ms, ms, st.bytes_per_sample, ms / plain_ms[s], frame_bytes, gbps, mem,
                           mem > 0 ? gbps / mem : 0.0);
                else
                    printf("  %-9s %-7s %10.1f %13.2f %12.2f %8.2fx %12.0f %10.3f\n", storage_name(storages[s]),
                           e == VRC_ENCODING_PLAIN ? "plain" : "packed", build_ms, ms, st.bytes_per_sample,
                           ms / plain_ms[s], frame_bytes, mem > 0 ? gbps / mem : 0.0);
                first = 0;
            }
            vrc_cache_free(c);
        }
    if (json) printf("]");
    if (r == VRC_OK) bench_entropy_print(ent, n_ent, json);

    /* lazy shading: build eager vs lazy, the first composite (which shades)
     * and the later ones */
    if (r == VRC_OK) {
        vrc_cache *eager = NULL, *lazy = NULL;
        double t0, eager_ms, lazy_ms, first_ms = 0, later_ms = 0, g;
        bo.storage = VRC_STORAGE_PRESHADE;
        bo.encoding = VRC_ENCODING_PLAIN;
        bo.flags = 0;
        t0 = cli_now_ms();
        r = vrc_cache_build(&eager, vol, cam, &bo);
        eager_ms = cli_now_ms() - t0;
        bo.flags = VRC_BUILD_LAZY_SHADING;
        t0 = cli_now_ms();
        if (r == VRC_OK) r = vrc_cache_build(&lazy, vol, cam, &bo);
        lazy_ms = cli_now_ms() - t0;
        t0 = cli_now_ms();
        if (r == VRC_OK) r = vrc_composite(img, lazy, tfs[frames / 2], &co);
        first_ms = cli_now_ms() - t0;
        /* the same TF again: its segments are shaded now */
        t0 = cli_now_ms();
        if (r == VRC_OK) r = vrc_composite(img, lazy, tfs[frames / 2], &co);
        later_ms = cli_now_ms() - t0;
        (void)g;
        if (r == VRC_OK && json)
            printf(", \"lazy\": {\"build_eager_ms\": %.3f, \"build_lazy_ms\": %.3f, \"first_composite_ms\": %.3f, "
                   "\"later_composite_ms\": %.3f}",
                   eager_ms, lazy_ms, first_ms, later_ms);
        else if (r == VRC_OK)
            printf("\n  lazy shading: build %.1f ms (eager %.1f ms), first composite %.2f ms, later %.2f ms\n",
                   lazy_ms, eager_ms, first_ms, later_ms);
        vrc_cache_free(eager);
        vrc_cache_free(lazy);
    }

    /* a light change on a REFLECTION_CUBE cache against a rebuild */
    if (r == VRC_OK) {
        vrc_cache *cube = NULL, *rebuilt = NULL;
        double t0, relight_ms, rebuild_ms;
        bo.storage = VRC_STORAGE_REFLECTION_CUBE;
        bo.flags = 0;
        r = vrc_cache_build(&cube, vol, cam, &bo);
        co.shading = &side;
        t0 = cli_now_ms();
        if (r == VRC_OK) r = vrc_composite(img, cube, tfs[frames / 2], &co);
        relight_ms = cli_now_ms() - t0;
        co.shading = NULL;
        bo.shading = &side;
        t0 = cli_now_ms();
        if (r == VRC_OK) r = vrc_cache_build(&rebuilt, vol, cam, &bo);
        if (r == VRC_OK) r = vrc_composite(ref, rebuilt, tfs[frames / 2], &co);
        rebuild_ms = cli_now_ms() - t0;
        bo.shading = NULL;
        if (r == VRC_OK && memcmp(vrc_image_data(img), vrc_image_data(ref), (size_t)w * (size_t)h * 16) != 0) {
            fprintf(stderr, "vrc bench: relit cube differs from a rebuild (a bug)\n");
            r = VRC_EINTERNAL;
        }
        if (r == VRC_OK && json)
            printf(", \"relight\": {\"composite_ms\": %.3f, \"rebuild_ms\": %.3f, \"speedup\": %.2f}", relight_ms,
                   rebuild_ms, rebuild_ms / relight_ms);
        else if (r == VRC_OK)
            printf("  light change on a cube cache: composite %.2f ms vs rebuild + composite %.1f ms (%.0fx)\n",
                   relight_ms, rebuild_ms, rebuild_ms / relight_ms);
        vrc_cache_free(cube);
        vrc_cache_free(rebuilt);
    }

    /* the cube's error against preshading, at three resolutions */
    if (r == VRC_OK) {
        vrc_cache *pre = NULL;
        bo.storage = VRC_STORAGE_PRESHADE;
        r = vrc_cache_build(&pre, vol, cam, &bo);
        if (r == VRC_OK) r = vrc_composite(ref, pre, tfs[frames / 2], &co);
        vrc_cache_free(pre);
        if (json) printf(", \"cube_error\": [");
        for (k = 0; k < 3 && r == VRC_OK; k++) {
            vrc_cache *c = NULL;
            double mx, mean;
            bo.storage = VRC_STORAGE_REFLECTION_CUBE;
            bo.cube_resolution = cube_res[k];
            r = vrc_cache_build(&c, vol, cam, &bo);
            if (r == VRC_OK) r = vrc_composite(img, c, tfs[frames / 2], &co);
            if (r == VRC_OK) {
                image_error(ref, img, &mx, &mean);
                if (json)
                    printf("%s{\"resolution\": %u, \"max\": %.5f, \"mean\": %.6f}", k ? ", " : "",
                           (unsigned)cube_res[k], mx, mean);
                else
                    printf("  cube %2u vs preshade: max error %.4f, mean %.5f (per channel, 0..1)\n",
                           (unsigned)cube_res[k], mx, mean);
            }
            vrc_cache_free(c);
        }
        if (json) printf("]");
    }
    vrc_image_free(ref);
    vrc_image_free(img);
    if (r != VRC_OK) return cli_fail("bench", "method table", r);
    return CLI_OK;
}

int cli_bench(int argc, char **argv)
{
    cli_volume_src raw;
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
    int i, rc = CLI_OK, json = 0, quick = 0, f, n_direct = 3;
    double build_ms = 0, direct[3], direct_ms = 0, comp_ms = 0, comp1_ms = 0, gbps = 0, gbps1 = 0, mem = 0;
    double paired_ms = 0, scalar_ms = 0, scalar_ratio = 0, pool_ms = 0, spawn_ms = 0, spawn_ratio = 0;
    int scalar_same = 1, pool_same = 1, avx2 = 0, sse2_same = 1;
    double avx2_ms = 0, sse2_ms = 0, avx2_ratio = 0;
    vrc_thread_pool *pool = NULL;
    double frame_bytes = 0, build_warm_ms = 0;
    vrc_result r;
    const char *what;

    cli_volume_defaults(&raw);
    cli_view_defaults(&view, 512, 512);
    for (i = 1; i < argc; i++) {
        const char *val;
        int missing = 0, used;
        if (cli_is_flag(argv[i], "--help") || cli_is_flag(argv[i], "-h")) {
            usage(stdout);
            return CLI_OK;
        }
        if ((used = cli_view_arg("bench", argc, argv, &i, &view)) != 0 ||
            (used = cli_volume_arg("bench", argc, argv, &i, &raw)) != 0) {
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
        } else if ((val = cli_arg_value(argc, argv, &i, "--density-bits", &missing)) != NULL) {
            long bits;
            if (!cli_parse_int(val, 8, 16, &bits) || (bits != 8 && bits != 12 && bits != 16))
                return cli_usage_error("bench", "bad --density-bits '%s' (8, 12 or 16)", val);
            bo.density_bits = (uint32_t)bits;
        } else if (cli_is_flag(argv[i], "--json")) {
            json = 1;
        } else if (cli_is_flag(argv[i], "--quick")) {
            quick = 1;
        } else {
            return cli_usage_error("bench", missing ? "%s needs a value" : "unknown option '%s'", argv[i]);
        }
    }
    if (threads == 0) threads = vrc_default_threads();
    bo.threads = co.threads = (int32_t)threads;
    /* the composites run on a pool, as a host's frames would (vrc/thread_pool.h) */
    if ((r = vrc_thread_pool_create(&pool, (int32_t)threads)) != VRC_OK) return cli_fail("bench", "thread pool", r);
    co.pool = pool;

    if (raw.path) {
        rc = cli_load_volume("bench", &raw, &vol);
        what = raw.path;
    } else {
        r = vrc_volume_create_phantom(&vol, VRC_PHANTOM_TISSUE, 256, VRC_VOXEL_U8);
        if (r != VRC_OK) rc = cli_fail("bench", "phantom", r);
        what = "procedural tissue 256^3";
    }
    if (rc != CLI_OK) {
        vrc_thread_pool_free(pool);
        return rc;
    }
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
    /* a later view (10 degrees on): the volume has kept its gradients' data */
    if (rc == CLI_OK) {
        cli_view later = view;
        vrc_camera *cam2 = NULL;
        vrc_cache *c2 = NULL;
        later.azimuth += 10.0;
        r = cli_view_camera(&later, vol, &cam2);
        if (r == VRC_OK) {
            double t0 = cli_now_ms();
            r = vrc_cache_build(&c2, vol, cam2, &bo);
            build_warm_ms = cli_now_ms() - t0;
        }
        if (r != VRC_OK) rc = cli_fail("bench", "cache build of a later view", r);
        vrc_cache_free(c2);
        vrc_camera_free(cam2);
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
    if (rc == CLI_OK) direct_ms = bench_median(direct, n_direct);
    if (rc == CLI_OK &&
        (r = time_composites(cache, tfs, (int)frames, (int32_t)threads, pool, &comp_ms, &gbps, &frame_bytes)) != VRC_OK)
        rc = cli_fail("bench", "composite", r);
    if (rc == CLI_OK && (r = time_composites(cache, tfs, (int)frames, 1, NULL, &comp1_ms, &gbps1, NULL)) != VRC_OK)
        rc = cli_fail("bench", "composite", r);
    if (rc == CLI_OK && (r = time_pair(cache, tfs, (int)frames, &co, &co, "VRC_SCALAR", &paired_ms, &scalar_ms,
                                       &scalar_ratio, &scalar_same)) != VRC_OK)
        rc = cli_fail("bench", "composite, scalar loop", r);
    if (rc == CLI_OK && !scalar_same) {
        fprintf(stderr, "vrc bench: the SIMD and scalar composite loops differ (a bug)\n");
        rc = CLI_FAILED;
    }
    /* the loops' AVX2 build against their SSE2 one, where this CPU takes it */
    if (rc == CLI_OK && strcmp(vrc_composite_path(), "avx2") == 0) {
        avx2 = 1;
        if ((r = time_pair(cache, tfs, (int)frames, &co, &co, "VRC_NO_AVX2", &avx2_ms, &sse2_ms, &avx2_ratio,
                           &sse2_same)) != VRC_OK)
            rc = cli_fail("bench", "composite, SSE2 build", r);
        else if (!sse2_same) {
            fprintf(stderr, "vrc bench: the loops' AVX2 and SSE2 builds differ (a bug)\n");
            rc = CLI_FAILED;
        }
    }
    /* the pool against threads started and joined by each call */
    if (rc == CLI_OK) {
        vrc_composite_options spawn = co;
        spawn.pool = NULL;
        if ((r = time_pair(cache, tfs, (int)frames, &co, &spawn, NULL, &pool_ms, &spawn_ms, &spawn_ratio, &pool_same)) !=
            VRC_OK)
            rc = cli_fail("bench", "composite without the pool", r);
        else if (!pool_same) {
            fprintf(stderr, "vrc bench: composites on a pool and on threads of their own differ (a bug)\n");
            rc = CLI_FAILED;
        }
    }
    /* the yardstick: a streaming read of what a frame reads, on as many threads */
    if (rc == CLI_OK) mem = read_gbps((uint64_t)frame_bytes, threads);

    if (rc == CLI_OK && json) {
        printf("{\"volume\": \"%s\", \"width\": %d, \"height\": %d, \"frames\": %ld, \"step\": %g, "
               "\"air_threshold\": %g, \"build_ms\": %.3f, \"direct_ms\": %.3f, \"composite_ms\": %.3f, "
               "\"composite_1thread_ms\": %.3f, \"speedup_vs_direct\": %.2f, \"samples\": %llu, "
               "\"bytes\": %llu, \"bytes_per_sample\": %.3f, \"frame_bytes\": %.0f, \"stream_gbps\": %.3f, \"read_gbps\": %.3f, "
               "\"bandwidth_fraction\": %.3f, \"threads\": %ld, \"thread_scaling\": %.3f",
               what, (int)view.width, (int)view.height, frames, st.step, bo.air_threshold, build_ms, direct_ms,
               comp_ms, comp1_ms, direct_ms / comp_ms, (unsigned long long)st.samples,
               (unsigned long long)st.bytes, st.bytes_per_sample, frame_bytes, gbps, mem, mem > 0 ? gbps / mem : 0.0, threads,
               comp1_ms / comp_ms);
        printf(", \"build_cold_ms\": %.3f, \"build_warm_ms\": %.3f", build_ms, build_warm_ms);
        printf(", \"composite_path\": \"%s\", \"scalar_ms\": %.3f, \"scalar_paired_ms\": %.3f, \"simd_speedup\": %.3f, "
               "\"scalar_identical\": true", vrc_composite_path(), scalar_ms, paired_ms, scalar_ratio);
        printf(", \"pool\": {\"composite_ms\": %.3f, \"threads_per_call_ms\": %.3f, \"speedup\": %.3f, "
               "\"identical\": true}", pool_ms, spawn_ms, spawn_ratio);
        if (avx2)
            printf(", \"avx2\": {\"composite_ms\": %.3f, \"sse2_ms\": %.3f, \"speedup\": %.3f, \"identical\": true}",
                   avx2_ms, sse2_ms, avx2_ratio);
    } else if (rc == CLI_OK) {
        printf("vrc bench: %s, %dx%d, step %g, air %g, %ld TFs, %ld threads\n", what, (int)view.width,
               (int)view.height, st.step, bo.air_threshold, frames, threads);
        printf("  build                 %10.1f ms\n", build_ms);
        printf("  build, a later view   %10.1f ms  (the volume keeps its gradients' differences)\n", build_warm_ms);
        printf("  samples stored        %10llu  (%.2f bytes/sample, %.1f MB)\n", (unsigned long long)st.samples,
               st.bytes_per_sample, (double)st.bytes / 1e6);
        printf("  direct render         %10.1f ms  (median of %d TFs)\n", direct_ms, n_direct);
        printf("  composite             %10.2f ms  (median of %ld TFs)\n", comp_ms, frames);
        printf("  speedup vs direct     %10.1f x\n", direct_ms / comp_ms);
        printf("  composite, 1 thread   %10.2f ms\n", comp1_ms);
        printf("  thread scaling        %10.2f x  (%ld threads vs 1)\n", comp1_ms / comp_ms, threads);
        printf("  composite, scalar     %10.2f ms  (VRC_SCALAR; the %s loop beside it %.2f ms: %.2fx faster; identical)\n",
               scalar_ms, vrc_composite_path(), paired_ms, scalar_ratio);
        printf("  composite, no pool    %10.2f ms  (threads started by each call; on the pool beside it %.2f ms: "
               "%.2fx faster; identical)\n", spawn_ms, pool_ms, spawn_ratio);
        if (avx2)
            printf("  composite, SSE2 build %10.2f ms  (VRC_NO_AVX2; the AVX2 build beside it %.2f ms: %.2fx faster; "
                   "identical)\n", sse2_ms, avx2_ms, avx2_ratio);
        printf("  bytes read per frame  %10.0f  (median; vrc_composite_count_bytes)\n", frame_bytes);
        printf("  composite streams     %10.2f GB/s\n", gbps);
        printf("  read bandwidth        %10.2f GB/s  (the same bytes, streamed on %ld threads)\n", mem, threads);
        printf("  bandwidth fraction    %10.3f\n", mem > 0 ? gbps / mem : 0.0);
    }
    if (rc == CLI_OK) {
        bench_paced paced;
        if ((r = bench_paced_run(cache, tfs, (int)frames, (int32_t)threads, pool, &paced)) != VRC_OK)
            rc = cli_fail("bench", "paced composite", r);
        else bench_paced_print(&paced, (int32_t)threads, json);
    }
    if (rc == CLI_OK)
        rc = bench_progressive(vol, cam, &bo, cache, tfs[frames / 2], (int)frames, (int32_t)threads, pool, json);
    if (rc == CLI_OK) rc = bench_depths(vol, cam, bo, tfs, (int)frames, (int32_t)threads, pool, json);
    if (rc == CLI_OK && !quick) rc = bench_method(vol, cam, bo, tfs, (int)frames, (int32_t)threads, pool, json);
    if (json && rc == CLI_OK) printf("}\n");
    for (f = 0; tfs && f < frames; f++) vrc_tf_free(tfs[f]);
    free(tfs);
    vrc_image_free(img);
    vrc_cache_free(cache);
    vrc_camera_free(cam);
    vrc_volume_free(vol);
    vrc_thread_pool_free(pool);
    return rc;
}
