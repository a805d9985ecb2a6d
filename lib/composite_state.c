/* lib/composite_state.c - recomposite only the rays a TF change touches.
 *
 * A TF that changes only over some density levels changes no pixel whose
 * ray, up to its termination, passes none of them: its samples classify
 * the same, so it composites the same and stops at the same sample
 * (samples in skipped segments were transparent and stay so). Each ray's
 * composite records the bins (64 a depth) of the levels it passed; an
 * update diffs the new classification against the last, and recomposites
 * the rays whose bins meet the changed ones, through the same loop. The
 * bins kept for the other rays stay a superset of what they pass. A ray
 * takes the bins of a segment it passes whole from the state's table of
 * each segment's bins, filled from the samples the first time.
 *
 * A drag changes the same few levels frame after frame. The first edit of
 * them records, for each ray it recomposites, where that ray's composite
 * stood before its first sample in the changed bins (a resume record).
 * While the next edits change no level outside those bins, the samples
 * before each record classify as they did when it was made, so a ray
 * resumes from its record: the same bits, from fewer samples. An edit
 * outside them records again.
 *
 * A coarse update (the frames of a drag, vrc_composite_state_update_coarse)
 * does the same over the grid's rays: where the image holds the state's
 * last coarse pass at the same k, a grid ray the change misses keeps its
 * pixel and so does its block, filled from it; only the blocks of the rays
 * composited again are written. The rays off the grid are then not
 * composites of the last TF, so the next full update composites every ray. */
#include "composite_select.h"

#include <stdlib.h>
#include <string.h>

#define STATE_BINS_LOG2 6 /* 64 bins: one uint64_t a ray */

struct vrc_composite_state {
    const vrc_cache *cache;
    vrc_composite_options opts;
    vrc_shading shading;        /* opts.shading points here when given */
    vrc__tables last;           /* the last update's classification */
    uint64_t *ray_mask;         /* [rays] */
    uint64_t *segment_bins;     /* [segments]: the bins of all a segment's samples, 0 until known; NULL: none */
    uint64_t *mask_blocks;      /* [height * vrc__mask_blocks_per_row(width)] (composite_select.h) */
    uint64_t image;             /* the serial of the image last written, 0: none */
    int32_t coarse_k;           /* the image holds a coarse pass at this k; 0: every ray's composite */
    vrc__resume *resume;        /* [rays], made at the first narrow edit; NULL: none */
    uint64_t resume_bins;       /* the bins the records stand before; 0: no record is valid */
    uint32_t resume_gen;        /* the generation of the valid records */
};

/* Resume records take 28 bytes a ray: beyond this, a state goes without. */
#define STATE_RESUME_MAX_BYTES ((size_t)1 << 30)

/* The segments' bins take 8 bytes a segment (half a byte a sample):
 * beyond this, a state takes them from the samples each time. */
#define STATE_SEGMENT_BINS_MAX_BYTES ((size_t)1 << 30)

/* Room for each segment's bins, filled by the composites as their rays
 * pass segments whole (0: not yet; a segment has a sample, so its bins
 * are never 0). NULL without the memory: the loop then takes the bins
 * from the samples each time. */
static uint64_t *segment_bins_alloc(const vrc_cache *c)
{
    if (c->n_segments == 0 || c->n_segments > STATE_SEGMENT_BINS_MAX_BYTES / sizeof(uint64_t)) return NULL;
    return (uint64_t *)vrc__calloc_big((size_t)c->n_segments, sizeof(uint64_t));
}

/* The most bins a change may span for the job to prefetch where its rays
 * resume (a quarter of the levels). */
#define STATE_RESUME_PREFETCH_BINS 16

static int bin_count(uint64_t m)
{
    int n = 0;
    for (; m; m &= m - 1) n++;
    return n;
}

/* Let the job resume rays from their records after a change of the bins
 * `change`, or record anew (a change outside the recorded bins). Without
 * the memory for the records, the job recomposites whole rays. */
static void resume_setup(vrc_composite_state *st, vrc__composite_job *job, uint64_t change)
{
    const size_t rays = (size_t)st->cache->width * (size_t)st->cache->height;
    if (job->lut2) return; /* two accumulators: whole rays */
    if (!st->resume && rays <= STATE_RESUME_MAX_BYTES / sizeof(vrc__resume))
        st->resume = (vrc__resume *)vrc__calloc_big(rays, sizeof(vrc__resume));
    if (!st->resume) return;
    if (!st->resume_bins || (change & ~st->resume_bins)) {
        if (++st->resume_gen == 0) { /* wrapped: no record may pass for the new generation */
            memset(st->resume, 0, rays * sizeof(vrc__resume));
            st->resume_gen = 1;
        }
        st->resume_bins = change;
    } else {
        job->resume_use = 1;
        job->resume_prefetch = bin_count(st->resume_bins) <= STATE_RESUME_PREFETCH_BINS;
    }
    job->resume = st->resume;
    job->resume_bins = st->resume_bins;
    job->resume_gen = st->resume_gen;
}

vrc_result vrc_composite_state_create(vrc_composite_state **out, const vrc_cache *cache,
                                      const vrc_composite_options *opts)
{
    vrc_composite_state *st;
    vrc__composite_params params;
    vrc_result rc;
    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(cache != NULL, "cache");
    rc = vrc__composite_params_resolve(&params, opts, cache->width, cache->height);
    if (rc == VRC_OK) rc = vrc__progressive_no_depth_out(opts, "vrc_composite_state_create");
    if (rc != VRC_OK) return rc;
    if (params.pre_integrated)
        return vrc__error(VRC_EUNSUPPORTED, "vrc_composite_state_create: VRC_COMPOSITE_PRE_INTEGRATED is not supported "
                          "by a composite state (its level bins follow single samples; use vrc_composite)");
    st = (vrc_composite_state *)vrc__calloc(1, sizeof *st);
    if (!st) return vrc__error(VRC_ENOMEM, "vrc_composite_state_create: out of memory");
    /* zeroed: a block summary may span rays outside the options' rectangle */
    st->ray_mask = (uint64_t *)vrc__calloc_big((size_t)cache->width * (size_t)cache->height, sizeof(uint64_t));
    st->mask_blocks = (uint64_t *)vrc__calloc((size_t)cache->height * vrc__mask_blocks_per_row(cache->width),
                                              sizeof(uint64_t));
    if (!st->ray_mask || !st->mask_blocks) {
        free(st->ray_mask);
        free(st->mask_blocks);
        free(st);
        return vrc__error(VRC_ENOMEM, "vrc_composite_state_create: out of memory for %dx%d rays", (int)cache->width,
                          (int)cache->height);
    }
    st->cache = cache;
    st->segment_bins = segment_bins_alloc(cache);
    vrc__composite_options_copy(&st->opts, opts); /* only the bytes of the caller's version */
    if (opts && opts->shading) {
        st->shading = *opts->shading;
        st->opts.shading = &st->shading;
    }
    *out = st;
    vrc__clear_error();
    return VRC_OK;
}

/* The bins of the levels whose classification differs between a and b. */
static uint64_t changed_bins(const vrc__tables *a, const vrc__tables *b, uint32_t levels, uint32_t shift)
{
    uint64_t m = 0;
    uint32_t q;
    for (q = 0; q < levels; q++) {
        int differs = memcmp(a->lut + 4 * (size_t)q, b->lut + 4 * (size_t)q, 4 * sizeof(float)) != 0;
        if (!differs && a->lut2) differs = memcmp(a->lut2 + 4 * (size_t)q, b->lut2 + 4 * (size_t)q, 4 * sizeof(float)) != 0;
        if (differs) m |= (uint64_t)1 << (q >> shift);
    }
    return m;
}

/* An update of every ray (k = 0) or of the grid's at k (a coarse pass). */
static vrc_result state_update(vrc_composite_state *st, vrc_image *image, const vrc_tf *tf, int32_t k,
                               uint64_t *changed, const char *fn)
{
    vrc__composite_params params;
    vrc__composite_job job;
    vrc__tables tables;
    vrc__select sel;
    vrc__levels lv;
    uint64_t rays = 0;
    vrc_result rc;
    const vrc_cache *c;
    if (changed) *changed = 0;
    VRC__CHECK_ARG(st != NULL, "state");
    VRC__CHECK_ARG(image != NULL, "image");
    VRC__CHECK_ARG(tf != NULL, "tf");
    if (k != 0 && (k < 2 || k > 16)) return vrc__error(VRC_EINVAL, "%s: k = %d is not in 2 .. 16", fn, (int)k);
    c = st->cache;
    if (image->width != c->width || image->height != c->height)
        return vrc__error(VRC_EMISMATCH, "%s: image is %dx%d but the cache is %dx%d", fn, (int)image->width,
                          (int)image->height, (int)c->width, (int)c->height);
    rc = vrc__composite_setup(&job, &tables, &params, c, tf, &st->opts);
    if (rc != VRC_OK) {
        vrc_composite_state_reset(st);
        return rc;
    }
    vrc__cache_levels(&lv, c);
    job.pixels = image->pixels;
    job.stride = image->width;
    job.ray_mask = st->ray_mask;
    job.mask_shift = c->density_bits - STATE_BINS_LOG2;
    job.segment_bins = st->segment_bins;
    memset(&sel, 0, sizeof sel);
    sel.mask_blocks = st->mask_blocks;
    sel.k = k;
    /* what the image holds decides what may be kept: every ray's composite
     * of the last TF for an update, the last coarse pass at k for another */
    if (st->image == image->serial && st->last.lut && st->coarse_k == k) {
        sel.mode = k ? VRC__SELECT_GRID_MASK : VRC__SELECT_MASK;
        sel.change = changed_bins(&tables, &st->last, lv.levels, job.mask_shift);
        if (sel.change) resume_setup(st, &job, sel.change);
    } else {
        sel.mode = k ? VRC__SELECT_GRID : VRC__SELECT_ALL;
        st->resume_bins = 0;
    }
    if (sel.mode == VRC__SELECT_ALL || sel.mode == VRC__SELECT_GRID || sel.change)
        rc = vrc__composite_select(&job, &params, &sel, &rays);
    vrc__tables_free(&st->last);
    if (rc != VRC_OK) {
        vrc__tables_free(&tables);
        vrc_composite_state_reset(st);
        return rc;
    }
    st->last = tables;
    st->image = image->serial;
    st->coarse_k = k;
    if (changed) *changed = rays;
    vrc__clear_error();
    return VRC_OK;
}

vrc_result vrc_composite_state_update(vrc_composite_state *st, vrc_image *image, const vrc_tf *tf,
                                      uint64_t *changed)
{
    return state_update(st, image, tf, 0, changed, "vrc_composite_state_update");
}

vrc_result vrc_composite_state_update_coarse(vrc_composite_state *st, vrc_image *image, const vrc_tf *tf, int32_t k,
                                             uint64_t *changed)
{
    if (k == 0) return vrc__error(VRC_EINVAL, "vrc_composite_state_update_coarse: k = 0 is not in 2 .. 16");
    return state_update(st, image, tf, k, changed, "vrc_composite_state_update_coarse");
}

void vrc_composite_state_reset(vrc_composite_state *st)
{
    if (!st) return;
    vrc__tables_free(&st->last);
    st->image = 0;
    st->coarse_k = 0;
    st->resume_bins = 0;
}

void vrc_composite_state_free(vrc_composite_state *st)
{
    if (!st) return;
    vrc__tables_free(&st->last);
    free(st->ray_mask);
    free(st->mask_blocks);
    free(st->resume);
    free(st->segment_bins);
    free(st);
}
