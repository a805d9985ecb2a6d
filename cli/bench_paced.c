/* cli/bench_paced.c - `vrc bench`: the composite as a drag paces it (see
 * bench_paced.h). A user's drag yields a frame every 10 to 20 ms, and the
 * machine idles between them; back to back, the figures miss what an idle
 * machine costs the next frame (the workers' start on CPUs that slept). */
#include "bench_paced.h"
#include "bench_progressive.h" /* bench_median */

#include <stdlib.h>
#include <time.h>

#define PACED_PAUSE_MS 10
#define PACED_ROUNDS 2

static void pause_ms(int ms)
{
    struct timespec ts;
    ts.tv_sec = ms / 1000;
    ts.tv_nsec = (long)(ms % 1000) * 1000000L;
    while (nanosleep(&ts, &ts) != 0) {
    }
}

static double timed_composite(vrc_image *img, const vrc_cache *cache, const vrc_tf *tf, int32_t threads,
                              vrc_thread_pool *pool, vrc_result *r)
{
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    double t0;
    co.threads = threads;
    co.pool = pool;
    pause_ms(PACED_PAUSE_MS);
    t0 = cli_now_ms();
    *r = vrc_composite(img, cache, tf, &co);
    return cli_now_ms() - t0;
}

vrc_result bench_paced_run(const vrc_cache *cache, vrc_tf *const *tfs, int n, int32_t threads, vrc_thread_pool *pool,
                           bench_paced *out)
{
    const int frames = n * PACED_ROUNDS;
    double *all = (double *)calloc((size_t)frames, sizeof(double));
    double *one = (double *)calloc((size_t)frames, sizeof(double));
    double *ratio = (double *)calloc((size_t)frames, sizeof(double));
    vrc_image *img = NULL;
    vrc_result r = all && one && ratio ? VRC_OK : VRC_ENOMEM;
    int f;
    if (r == VRC_OK) r = vrc_image_create(&img, vrc_cache_width(cache), vrc_cache_height(cache));
    /* frame by frame in turn, so that a load which comes and goes weighs on both */
    for (f = 0; f < frames && r == VRC_OK; f++) {
        all[f] = timed_composite(img, cache, tfs[f % n], threads, pool, &r);
        if (r == VRC_OK) one[f] = timed_composite(img, cache, tfs[f % n], 1, NULL, &r);
        ratio[f] = all[f] > 0 ? one[f] / all[f] : 0;
    }
    if (r == VRC_OK) {
        out->pause_ms = PACED_PAUSE_MS;
        out->ms = bench_median(all, frames);
        out->ms_1thread = bench_median(one, frames);
        out->scaling = bench_median(ratio, frames);
    }
    vrc_image_free(img);
    free(all);
    free(one);
    free(ratio);
    return r;
}

void bench_paced_print(const bench_paced *p, int32_t threads, int json)
{
    if (json) {
        printf(", \"paced\": {\"pause_ms\": %.0f, \"composite_ms\": %.3f, \"composite_1thread_ms\": %.3f, "
               "\"thread_scaling\": %.3f}",
               p->pause_ms, p->ms, p->ms_1thread, p->scaling);
        return;
    }
    printf("  composite, paced      %10.2f ms  (each frame after a %.0f ms pause, as in a drag; 1 thread %.2f ms: "
           "%.2fx on %d threads)\n",
           p->ms, p->pause_ms, p->ms_1thread, p->scaling, (int)threads);
}
