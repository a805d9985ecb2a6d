/* cli/bench_progressive.c - `vrc bench`: what an edit or a preview costs
 * against the full operation, measured in one run. The narrow edit is one
 * control point of the TF table, 10 levels wide in the middle of the
 * visible ramp, whose opacity moves each frame (the TF changes over those
 * levels only), as when a user drags it between close neighbours; it is
 * measured at a few places along the ramp; a broad edit (every level's
 * opacity) shows what the state costs where it saves nothing. The edits and the coarse
 * passes run as in a drag: their frames back to back, then the same TFs by
 * full composites, in rounds, so that a load that comes and goes weighs on
 * both. The refinement and the coarse view are timed frame by frame beside
 * the full operation they stand for (paired). */
#include "bench_progressive.h"

#include <stdlib.h>
#include <string.h>

#define EDIT_WIDTH 10 /* levels the edited control point spans */
#define BROAD_EDIT ((size_t)-1) /* edit_tf's `at` for an edit of every level */
#define COARSE_K 4

/* Frame f's table: `base` with a tent of EDIT_WIDTH levels from `at`, its
 * peak opacity moving with f; at BROAD_EDIT, every level's opacity scaled
 * by a factor moving with f (as when a user lowers a whole ramp: every ray
 * with a visible sample changes). */
static vrc_result edit_tf(const float *base, size_t entries, size_t at, int f, vrc_tf **out)
{
    float *t = (float *)malloc(entries * 4 * sizeof(float));
    size_t q;
    vrc_result r;
    if (!t) return VRC_ENOMEM;
    memcpy(t, base, entries * 4 * sizeof(float));
    if (at == BROAD_EDIT)
        for (q = 0; q < entries; q++) t[4 * q + 3] *= 0.5f + 0.5f * (float)(f % 7) / 6.0f;
    for (q = 0; at != BROAD_EDIT && q < EDIT_WIDTH && at + q < entries; q++) {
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

/* What an operation costs against the full one, timed in pairs: each
 * frame does the operation and then the full one, so a load that comes
 * and goes on a shared machine weighs on both alike. */
typedef struct paired {
    double ms, full_ms; /* medians */
    double ratio;       /* median of the frames' full / operation */
} paired;

static vrc_result paired_make(paired *p, const double *op, const double *full, int frames)
{
    /* medians of copies: the frames' pairs stay for the next operation timed beside the same full ones */
    double *r = (double *)calloc(3 * (size_t)frames, sizeof(double)), *o = r + frames, *u = o + frames;
    int f;
    if (!r) return VRC_ENOMEM;
    for (f = 0; f < frames; f++) r[f] = op[f] > 0 ? full[f] / op[f] : 0;
    memcpy(o, op, (size_t)frames * sizeof(double));
    memcpy(u, full, (size_t)frames * sizeof(double));
    p->ratio = bench_median(r, frames);
    p->ms = bench_median(o, frames);
    p->full_ms = bench_median(u, frames);
    free(r);
    return VRC_OK;
}

#define ROUNDS 3

/* `rounds` rounds of `frames` operations and as many full ones, each
 * round's run back to back: the medians of all frames, and the median
 * over the rounds of the two medians' ratio. */
static vrc_result paired_rounds(paired *p, const double *op, const double *full, int frames, int rounds)
{
    double ratio[ROUNDS];
    paired one;
    int k;
    vrc_result r = rounds > 0 && rounds <= ROUNDS ? VRC_OK : VRC_EINVAL;
    for (k = 0; k < rounds && r == VRC_OK; k++) {
        r = paired_make(&one, op + (size_t)k * (size_t)frames, full + (size_t)k * (size_t)frames, frames);
        ratio[k] = one.ms > 0 ? one.full_ms / one.ms : 0;
    }
    if (r == VRC_OK) r = paired_make(p, op, full, frames * rounds);
    if (r == VRC_OK) p->ratio = bench_median(ratio, rounds);
    return r;
}


/* The edit frames through a state, as a drag makes them: in rounds, the
 * frames' edits back to back, then the same TFs by full composites back to
 * back (frame by frame in turn, each would find the other's data in the
 * caches: the edit then runs cold, as no drag does). *out: the medians of
 * all frames, and the median over the rounds of full / edit. Then, untimed,
 * each edit of a fresh state beside the full composite of its TF:
 * *identical, every image the same; *rays, the median rays changed. */
static vrc_result time_edits(const vrc_cache *cache, const vrc_tf *tf, size_t at, int frames, int32_t threads,
                             vrc_thread_pool *pool,
                             paired *out, double *rays, int *identical)
{
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_composite_state *st = NULL;
    vrc_image *img = NULL, *full = NULL;
    vrc_tf **e = (vrc_tf **)calloc((size_t)frames, sizeof(vrc_tf *));
    double *t = (double *)calloc((size_t)frames * ROUNDS, sizeof(double));
    double *u = (double *)calloc((size_t)frames * ROUNDS, sizeof(double));
    double *n = (double *)calloc((size_t)frames, sizeof(double));
    const size_t entries = vrc_tf_entries(tf);
    vrc_result r = e && t && u && n ? VRC_OK : VRC_ENOMEM;
    int f, k;
    co.threads = threads;
    co.pool = pool;
    *identical = 1;
    for (f = 0; f < frames && r == VRC_OK; f++) r = edit_tf(vrc_tf_table(tf), entries, at, f, &e[f]);
    if (r == VRC_OK) r = vrc_image_create(&img, vrc_cache_width(cache), vrc_cache_height(cache));
    if (r == VRC_OK) r = vrc_image_create(&full, vrc_cache_width(cache), vrc_cache_height(cache));
    if (r == VRC_OK) r = vrc_composite_state_create(&st, cache, &co);
    if (r == VRC_OK) r = vrc_composite_state_update(st, img, tf, NULL); /* the full composite before the drag */
    for (k = 0; k < ROUNDS && r == VRC_OK; k++) {
        double *tk = t + (size_t)k * (size_t)frames, *uk = u + (size_t)k * (size_t)frames;
        for (f = 0; f < frames && r == VRC_OK; f++) {
            double t0 = cli_now_ms();
            r = vrc_composite_state_update(st, img, e[f], NULL);
            tk[f] = cli_now_ms() - t0;
        }
        for (f = 0; f < frames && r == VRC_OK; f++) {
            double t0 = cli_now_ms();
            r = vrc_composite(full, cache, e[f], &co);
            uk[f] = cli_now_ms() - t0;
        }
    }
    if (r == VRC_OK) r = paired_rounds(out, t, u, frames, ROUNDS);
    /* the same sequence again, each image checked (deterministic: the timed
     * run made the same images) */
    vrc_composite_state_free(st);
    st = NULL;
    if (r == VRC_OK) r = vrc_composite_state_create(&st, cache, &co);
    if (r == VRC_OK) r = vrc_composite_state_update(st, img, tf, NULL);
    for (f = 0; f < frames && r == VRC_OK; f++) {
        uint64_t changed = 0;
        r = vrc_composite_state_update(st, img, e[f], &changed);
        n[f] = (double)changed;
        if (r == VRC_OK) r = vrc_composite(full, cache, e[f], &co);
        if (r == VRC_OK && !same_image(img, full)) *identical = 0;
    }
    if (r == VRC_OK) *rays = bench_median(n, frames);
    for (f = 0; e && f < frames; f++) vrc_tf_free(e[f]);
    free(e);
    vrc_composite_state_free(st);
    vrc_image_free(img);
    vrc_image_free(full);
    free(t);
    free(u);
    free(n);
    return r;
}

/* The coarse pass and the grid-only pass as a drag makes them: the TFs of
 * a control point dragged (the edits' frames at `at`), in rounds, each
 * pass's frames back to back, then the same TFs by full composites back to
 * back; *drag: the same coarse passes through a composite state
 * (vrc_composite_state_update_coarse: after its first whole pass, only the
 * grid rays an edit touches and their blocks). Then the refinement, frame
 * by frame beside a full composite (it comes once, when the drag stops),
 * each image checked: *identical, every refined image equals the full
 * composite, every grid image its pixels at the grid rays, and every
 * state's pass the coarse pass. */
static vrc_result time_coarse(const vrc_cache *cache, const vrc_tf *tf, size_t at, int frames, int32_t threads,
                              vrc_thread_pool *pool, paired *coarse, paired *drag, paired *refine, paired *grid,
                              int *identical)
{
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_image *img = NULL, *full = NULL, *small = NULL;
    const int32_t w = vrc_cache_width(cache), h = vrc_cache_height(cache);
    const int32_t gw = (w + COARSE_K - 1) / COARSE_K, gh = (h + COARSE_K - 1) / COARSE_K;
    const size_t n = (size_t)frames * ROUNDS;
    vrc_tf **e = (vrc_tf **)calloc((size_t)frames, sizeof(vrc_tf *));
    double *a = (double *)calloc(n, sizeof(double)), *g = (double *)calloc(n, sizeof(double));
    double *c = (double *)calloc(n, sizeof(double)), *b = (double *)calloc((size_t)frames, sizeof(double));
    double *d = (double *)calloc((size_t)frames, sizeof(double)), *s = (double *)calloc(n, sizeof(double));
    vrc_composite_state *st = NULL;
    vrc_image *dragged = NULL;
    vrc_result r = e && a && g && c && b && d && s ? VRC_OK : VRC_ENOMEM;
    int f, k;
    co.threads = threads;
    co.pool = pool;
    *identical = 1;
    for (f = 0; f < frames && r == VRC_OK; f++) r = edit_tf(vrc_tf_table(tf), vrc_tf_entries(tf), at, f, &e[f]);
    if (r == VRC_OK) r = vrc_image_create(&img, w, h);
    if (r == VRC_OK) r = vrc_image_create(&full, w, h);
    if (r == VRC_OK) r = vrc_image_create(&small, gw, gh);
    if (r == VRC_OK) r = vrc_image_create(&dragged, w, h);
    if (r == VRC_OK) r = vrc_composite_state_create(&st, cache, &co);
    if (r == VRC_OK) r = vrc_composite_state_update_coarse(st, dragged, tf, COARSE_K, NULL); /* the drag's start */
    if (r == VRC_OK) r = vrc_composite(full, cache, tf, &co); /* warm up */
    for (k = 0; k < ROUNDS && r == VRC_OK; k++) {
        const size_t o = (size_t)k * (size_t)frames;
        for (f = 0; f < frames && r == VRC_OK; f++) {
            double t0 = cli_now_ms();
            r = vrc_composite_coarse(img, cache, e[f], COARSE_K, &co);
            a[o + (size_t)f] = cli_now_ms() - t0;
        }
        for (f = 0; f < frames && r == VRC_OK; f++) {
            double t0 = cli_now_ms();
            r = vrc_composite_coarse_grid(small, cache, e[f], COARSE_K, &co);
            g[o + (size_t)f] = cli_now_ms() - t0;
        }
        for (f = 0; f < frames && r == VRC_OK; f++) {
            double t0 = cli_now_ms();
            r = vrc_composite_state_update_coarse(st, dragged, e[f], COARSE_K, NULL);
            s[o + (size_t)f] = cli_now_ms() - t0;
        }
        for (f = 0; f < frames && r == VRC_OK; f++) {
            double t0 = cli_now_ms();
            r = vrc_composite(full, cache, e[f], &co);
            c[o + (size_t)f] = cli_now_ms() - t0;
        }
    }
    for (f = 0; f < frames && r == VRC_OK; f++) {
        double t0;
        int32_t i, j;
        r = vrc_composite_coarse(img, cache, e[f], COARSE_K, &co);
        if (r == VRC_OK) r = vrc_composite_state_update_coarse(st, dragged, e[f], COARSE_K, NULL);
        if (r == VRC_OK && !same_image(img, dragged)) *identical = 0;
        t0 = cli_now_ms();
        if (r == VRC_OK) r = vrc_composite_refine(img, cache, e[f], COARSE_K, &co);
        b[f] = cli_now_ms() - t0;
        t0 = cli_now_ms();
        if (r == VRC_OK) r = vrc_composite(full, cache, e[f], &co);
        d[f] = cli_now_ms() - t0;
        if (r == VRC_OK) r = vrc_composite_coarse_grid(small, cache, e[f], COARSE_K, &co);
        if (r == VRC_OK && !same_image(img, full)) *identical = 0;
        for (j = 0; j < gh && r == VRC_OK; j++)
            for (i = 0; i < gw; i++)
                if (memcmp(vrc_image_data_const(small) + 4 * ((size_t)j * (size_t)gw + (size_t)i),
                           vrc_image_data_const(full) + 4 * ((size_t)j * COARSE_K * (size_t)w + (size_t)i * COARSE_K),
                           4 * sizeof(float)) != 0)
                    *identical = 0;
    }
    if (r == VRC_OK) r = paired_make(refine, b, d, frames);
    if (r == VRC_OK) r = paired_rounds(coarse, a, c, frames, ROUNDS);
    if (r == VRC_OK) r = paired_rounds(grid, g, c, frames, ROUNDS);
    if (r == VRC_OK) r = paired_rounds(drag, s, c, frames, ROUNDS);
    for (f = 0; e && f < frames; f++) vrc_tf_free(e[f]);
    free(e);
    vrc_composite_state_free(st);
    vrc_image_free(dragged);
    free(s);
    vrc_image_free(img);
    vrc_image_free(full);
    vrc_image_free(small);
    free(a);
    free(b);
    free(c);
    free(d);
    free(g);
    return r;
}

#define VIEW_FRAMES 3

/* A coarse view change (a lazily shaded coarse cache, built, then
 * composited into the full image) and the eager build of the full cache,
 * in pairs; *build_share: the coarse build's part of the change. */
static vrc_result time_coarse_view(const vrc_volume *vol, const vrc_camera *cam, const vrc_build_options *bo,
                                   const vrc_tf *tf, int32_t threads, vrc_thread_pool *pool, paired *out,
                                   double *build_share)
{
    vrc_build_options lazy = *bo;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_image *img = NULL;
    double t[VIEW_FRAMES], full[VIEW_FRAMES], share[VIEW_FRAMES];
    int f;
    vrc_result r = vrc_image_create(&img, vrc_camera_width(cam), vrc_camera_height(cam));
    lazy.flags |= VRC_BUILD_LAZY_SHADING;
    co.threads = threads;
    co.pool = pool;
    for (f = 0; f < VIEW_FRAMES && r == VRC_OK; f++) {
        vrc_cache *coarse = NULL, *eager = NULL;
        double t0 = cli_now_ms(), t1;
        r = vrc_cache_build_coarse(&coarse, vol, cam, COARSE_K, &lazy);
        t1 = cli_now_ms();
        if (r == VRC_OK) r = vrc_composite_coarse_view(img, coarse, tf, COARSE_K, &co);
        t[f] = cli_now_ms() - t0;
        share[f] = t[f] > 0 ? (t1 - t0) / t[f] : 0;
        vrc_cache_free(coarse);
        t0 = cli_now_ms();
        if (r == VRC_OK) r = vrc_cache_build(&eager, vol, cam, bo);
        full[f] = cli_now_ms() - t0;
        vrc_cache_free(eager);
    }
    if (r == VRC_OK) {
        *build_share = bench_median(share, VIEW_FRAMES);
        r = paired_make(out, t, full, VIEW_FRAMES);
    }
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
                      const vrc_tf *tf, int frames, int32_t threads, vrc_thread_pool *pool, int json)
{
    paired edit[N_EDITS], broad, coarse, drag, refine, grid, view;
    double edit_rays[N_EDITS], broad_rays = 0, view_build_share = 0;
    size_t edit_lo[N_EDITS];
    int edit_same = 1, refine_same = 0, same = 0;
    const double rays = (double)vrc_cache_width(cache) * (double)vrc_cache_height(cache);
    const size_t entries = vrc_tf_entries(tf);
    vrc_result r = VRC_OK;
    size_t i;
    for (i = 0; i < N_EDITS && r == VRC_OK; i++) {
        edit_lo[i] = (size_t)(edit_at[i] * (double)(entries - 1));
        r = time_edits(cache, tf, edit_lo[i], frames, threads, pool, &edit[i], &edit_rays[i], &same);
        edit_same &= same;
    }
    if (r == VRC_OK) r = time_edits(cache, tf, BROAD_EDIT, frames, threads, pool, &broad, &broad_rays, &same);
    edit_same &= same;
    if (r == VRC_OK) r = time_coarse(cache, tf, edit_lo[1], frames, threads, pool, &coarse, &drag, &refine, &grid,
                                          &refine_same);
    if (r == VRC_OK) r = time_coarse_view(vol, cam, bo, tf, threads, pool, &view, &view_build_share);
    if (r != VRC_OK) return cli_fail("bench", "progressive", r);
    if (!edit_same || !refine_same) {
        fprintf(stderr, "vrc bench: a %s differs from a full composite (a bug)\n",
                edit_same ? "refined, grid or state's coarse image" : "state's edit");
        return CLI_FAILED;
    }
    if (json) {
        printf(", \"narrow_edit\": [");
        for (i = 0; i < N_EDITS; i++)
            printf("%s{\"levels\": %d, \"at\": %.2f, \"tf_entries\": [%zu, %zu], \"ms\": %.3f, \"full_ms\": %.3f, "
                   "\"rays_fraction\": %.4f, \"speedup\": %.2f, \"identical\": true}",
                   i ? ", " : "", EDIT_WIDTH, edit_at[i], edit_lo[i], edit_lo[i] + EDIT_WIDTH - 1, edit[i].ms,
                   edit[i].full_ms, edit_rays[i] / rays, edit[i].ratio);
        printf("], \"broad_edit\": {\"ms\": %.3f, \"full_ms\": %.3f, \"rays_fraction\": %.4f, "
               "\"state_vs_composite\": %.3f, \"identical\": true}",
               broad.ms, broad.full_ms, broad_rays / rays, 1.0 / broad.ratio);
        printf(", \"coarse\": {\"k\": %d, \"coarse_ms\": %.3f, \"full_ms\": %.3f, \"coarse_fraction\": %.4f, "
               "\"refine_ms\": %.3f, \"refine_fraction\": %.4f, \"refined_identical\": true, \"grid_ms\": %.3f, "
               "\"grid_fraction\": %.4f, \"grid_identical\": true, \"drag_ms\": %.3f, \"drag_fraction\": %.4f, "
               "\"drag_identical\": true, \"view_ms\": %.3f, "
               "\"view_build_ms\": %.3f, \"view_fraction_of_build\": %.4f, \"view_coarse_build_share\": %.3f}",
               COARSE_K, coarse.ms, coarse.full_ms, 1.0 / coarse.ratio, refine.ms, 1.0 / refine.ratio, grid.ms,
               1.0 / grid.ratio, drag.ms, 1.0 / drag.ratio, view.ms, view.full_ms, 1.0 / view.ratio, view_build_share);
    } else {
        for (i = 0; i < N_EDITS; i++)
            printf("  narrow edit at %.2f      %8.2f ms  (TF entries %zu-%zu: %.1fx faster than full composites of its "
                   "TFs, in rounds; %.1f%% of the rays; identical)\n", edit_at[i], edit[i].ms, edit_lo[i],
                   edit_lo[i] + EDIT_WIDTH - 1, edit[i].ratio, 100.0 * edit_rays[i] / rays);
        printf("  broad edit              %8.2f ms  (every level's opacity: %.2fx the time of full composites of its "
               "TFs, in rounds; %.1f%% of the rays; identical)\n", broad.ms, 1.0 / broad.ratio,
               100.0 * broad_rays / rays);
        printf("  coarse pass k=%d        %8.2f ms  (%.3f of full composites of its TFs, in rounds); refine %.2f ms "
               "(%.3f of one beside it; identical); grid only %.2f ms (%.3f; identical)\n", COARSE_K, coarse.ms,
               1.0 / coarse.ratio,
               refine.ms, 1.0 / refine.ratio, grid.ms, 1.0 / grid.ratio);
        printf("  coarse drag k=%d        %8.2f ms  (the same passes through a composite state: only the grid rays "
               "an edit touches and their blocks; %.3f of full composites, in rounds; identical)\n", COARSE_K,
               drag.ms, 1.0 / drag.ratio);
        printf("  coarse view k=%d        %8.1f ms  (build + composite, %.3f of the eager build timed beside it; the "
               "build %.0f%% of it)\n", COARSE_K, view.ms, 1.0 / view.ratio, 100.0 * view_build_share);
    }
    return CLI_OK;
}
