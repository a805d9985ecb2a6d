/* cli/bench_progressive.c - `vrc bench`: what an edit or a preview costs
 * against the full operation, measured in one run. The narrow edit is one
 * control point of the TF table, 10 levels wide in the middle of the
 * visible ramp, whose opacity moves each frame (the TF changes over those
 * levels only), as when a user drags it between close neighbours; it is
 * measured at a few places along the ramp. */
#include "bench_progressive.h"

#include <stdlib.h>
#include <string.h>

#define EDIT_WIDTH 10 /* levels the edited control point spans */
#define COARSE_K 4

/* Frame f's table: `base` with a tent of EDIT_WIDTH levels from `at`, its
 * peak opacity moving with f. */
static vrc_result edit_tf(const float *base, size_t entries, size_t at, int f, vrc_tf **out)
{
    float *t = (float *)malloc(entries * 4 * sizeof(float));
    size_t q;
    vrc_result r;
    if (!t) return VRC_ENOMEM;
    memcpy(t, base, entries * 4 * sizeof(float));
    for (q = 0; q < EDIT_WIDTH && at + q < entries; q++) {
        float tent = 1.0f - (float)(q > EDIT_WIDTH / 2 ? q - EDIT_WIDTH / 2 : EDIT_WIDTH / 2 - q) / (EDIT_WIDTH / 2 + 1);
        float peak = 0.2f + 0.6f * (float)(f % 7) / 6.0f;
        t[4 * (at + q) + 3] = t[4 * (at + q) + 3] * (1.0f - tent) + peak * tent;
    }
    r = vrc_tf_create(out, t, entries);
    free(t);
    return r;
}

static int same_image(const vrc_image *a, const vrc_image *b)
{
    return memcmp(vrc_image_data_const(a), vrc_image_data_const(b),
                  (size_t)vrc_image_width(a) * (size_t)vrc_image_height(a) * 4 * sizeof(float)) == 0;
}

/* The edit frames through a state: median update ms and rays changed;
 * *identical: the last image equals a full composite. */
static vrc_result time_edits(const vrc_cache *cache, const vrc_tf *tf, size_t at, int frames, int32_t threads,
                             double *ms, double *rays, int *identical)
{
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_composite_state *st = NULL;
    vrc_image *img = NULL, *full = NULL;
    vrc_tf *e = NULL;
    double *t = (double *)calloc((size_t)frames, sizeof(double)), *n = (double *)calloc((size_t)frames, sizeof(double));
    const size_t entries = vrc_tf_entries(tf);
    vrc_result r = t && n ? VRC_OK : VRC_ENOMEM;
    int f;
    co.threads = threads;
    if (r == VRC_OK) r = vrc_image_create(&img, vrc_cache_width(cache), vrc_cache_height(cache));
    if (r == VRC_OK) r = vrc_image_create(&full, vrc_cache_width(cache), vrc_cache_height(cache));
    if (r == VRC_OK) r = vrc_composite_state_create(&st, cache, &co);
    if (r == VRC_OK) r = vrc_composite_state_update(st, img, tf, NULL); /* the full composite before the drag */
    for (f = 0; f < frames && r == VRC_OK; f++) {
        uint64_t changed = 0;
        double t0;
        vrc_tf_free(e);
        e = NULL;
        if ((r = edit_tf(vrc_tf_table(tf), entries, at, f, &e)) != VRC_OK) break;
        t0 = cli_now_ms();
        r = vrc_composite_state_update(st, img, e, &changed);
        t[f] = cli_now_ms() - t0;
        n[f] = (double)changed;
    }
    if (r == VRC_OK) r = vrc_composite(full, cache, e, &co);
    if (r == VRC_OK) {
        *ms = bench_median(t, frames);
        *rays = bench_median(n, frames);
        *identical = same_image(img, full);
    }
    vrc_tf_free(e);
    vrc_composite_state_free(st);
    vrc_image_free(img);
    vrc_image_free(full);
    free(t);
    free(n);
    return r;
}

/* Median ms of the coarse pass and of its refinement; *identical: refined == full. */
static vrc_result time_coarse(const vrc_cache *cache, const vrc_tf *tf, int frames, int32_t threads, double *coarse_ms,
                              double *refine_ms, int *identical)
{
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_image *img = NULL, *full = NULL;
    double *a = (double *)calloc((size_t)frames, sizeof(double)), *b = (double *)calloc((size_t)frames, sizeof(double));
    vrc_result r = a && b ? VRC_OK : VRC_ENOMEM;
    int f;
    co.threads = threads;
    if (r == VRC_OK) r = vrc_image_create(&img, vrc_cache_width(cache), vrc_cache_height(cache));
    if (r == VRC_OK) r = vrc_image_create(&full, vrc_cache_width(cache), vrc_cache_height(cache));
    if (r == VRC_OK) r = vrc_composite(full, cache, tf, &co);
    for (f = 0; f < frames && r == VRC_OK; f++) {
        double t0 = cli_now_ms();
        r = vrc_composite_coarse(img, cache, tf, COARSE_K, &co);
        a[f] = cli_now_ms() - t0;
        t0 = cli_now_ms();
        if (r == VRC_OK) r = vrc_composite_refine(img, cache, tf, COARSE_K, &co);
        b[f] = cli_now_ms() - t0;
    }
    if (r == VRC_OK) {
        *coarse_ms = bench_median(a, frames);
        *refine_ms = bench_median(b, frames);
        *identical = same_image(img, full);
    }
    vrc_image_free(img);
    vrc_image_free(full);
    free(a);
    free(b);
    return r;
}

/* Median ms of a coarse view change: a lazily shaded coarse cache and its
 * composite into the full image. */
static vrc_result time_coarse_view(const vrc_volume *vol, const vrc_camera *cam, const vrc_build_options *bo,
                                   const vrc_tf *tf, int32_t threads, double *ms)
{
    vrc_build_options lazy = *bo;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_image *img = NULL;
    double t[5];
    int f;
    vrc_result r = vrc_image_create(&img, vrc_camera_width(cam), vrc_camera_height(cam));
    lazy.flags |= VRC_BUILD_LAZY_SHADING;
    co.threads = threads;
    for (f = 0; f < 5 && r == VRC_OK; f++) {
        vrc_cache *coarse = NULL;
        double t0 = cli_now_ms();
        r = vrc_cache_build_coarse(&coarse, vol, cam, COARSE_K, &lazy);
        if (r == VRC_OK) r = vrc_composite_coarse_view(img, coarse, tf, COARSE_K, &co);
        t[f] = cli_now_ms() - t0;
        vrc_cache_free(coarse);
    }
    if (r == VRC_OK) *ms = bench_median(t, 5);
    vrc_image_free(img);
    return r;
}

/* Where the edited control point sits, as a fraction of the TF's domain:
 * the start of the middle frame's visible ramp, its middle, and the dense
 * end. What an edit costs depends on how many rays pass its levels before
 * they terminate, so each is reported. */
static const double edit_at[] = { 0.42, 0.55, 0.8 };
#define N_EDITS (sizeof edit_at / sizeof edit_at[0])

int bench_progressive(const vrc_volume *vol, const vrc_camera *cam, const vrc_build_options *bo, const vrc_cache *cache,
                      const vrc_tf *tf, int frames, int32_t threads, double full_ms, double build_ms, int json)
{
    double edit_ms[N_EDITS], edit_rays[N_EDITS], coarse_ms = 0, refine_ms = 0, view_ms = 0;
    int edit_same = 1, refine_same = 0, same = 0;
    const double rays = (double)vrc_cache_width(cache) * (double)vrc_cache_height(cache);
    const size_t entries = vrc_tf_entries(tf);
    vrc_result r = VRC_OK;
    size_t i;
    for (i = 0; i < N_EDITS && r == VRC_OK; i++) {
        r = time_edits(cache, tf, (size_t)(edit_at[i] * (double)(entries - 1)), frames, threads, &edit_ms[i],
                       &edit_rays[i], &same);
        edit_same &= same;
    }
    if (r == VRC_OK) r = time_coarse(cache, tf, frames, threads, &coarse_ms, &refine_ms, &refine_same);
    if (r == VRC_OK) r = time_coarse_view(vol, cam, bo, tf, threads, &view_ms);
    if (r != VRC_OK) return cli_fail("bench", "progressive", r);
    if (!edit_same || !refine_same) {
        fprintf(stderr, "vrc bench: a %s differs from a full composite (a bug)\n", edit_same ? "refined image" : "narrow edit");
        return CLI_FAILED;
    }
    if (json) {
        printf(", \"narrow_edit\": [");
        for (i = 0; i < N_EDITS; i++)
            printf("%s{\"levels\": %d, \"at\": %.2f, \"ms\": %.3f, \"rays_fraction\": %.4f, \"speedup\": %.2f, "
                   "\"identical\": true}", i ? ", " : "", EDIT_WIDTH, edit_at[i], edit_ms[i], edit_rays[i] / rays,
                   full_ms / edit_ms[i]);
        printf("], \"coarse\": {\"k\": %d, \"coarse_ms\": %.3f, \"coarse_fraction\": %.4f, \"refine_ms\": %.3f, "
               "\"refined_identical\": true, \"view_ms\": %.3f, \"view_fraction_of_build\": %.4f}",
               COARSE_K, coarse_ms, coarse_ms / full_ms, refine_ms, view_ms, view_ms / build_ms);
    } else {
        for (i = 0; i < N_EDITS; i++)
            printf("  narrow edit at %.2f      %8.2f ms  (%d levels: %.1fx faster than a full composite, %.1f%% of the "
                   "rays; identical)\n", edit_at[i], edit_ms[i], EDIT_WIDTH, full_ms / edit_ms[i],
                   100.0 * edit_rays[i] / rays);
        printf("  coarse pass k=%d        %8.2f ms  (%.3f of a full composite); refine %.2f ms (identical)\n", COARSE_K,
               coarse_ms, coarse_ms / full_ms, refine_ms);
        printf("  coarse view k=%d        %8.1f ms  (build + composite, %.3f of the eager build)\n", COARSE_K, view_ms,
               view_ms / build_ms);
    }
    return CLI_OK;
}
