/* lib/composite.c - colour a cache through a TF and composite its rays. */
#include "internal.h"
#include "composite_step.h"

#include <stdlib.h>
#include <string.h>

#define VRC__BAND_ROWS 4 /* rows per task: small enough to balance, big enough to stream */

typedef struct composite_task {
    const vrc__composite_job *job;
    const vrc__store *store;
    int32_t y0, y1;
} composite_task;

static vrc_result composite_band(void *ctx, size_t task, int worker)
{
    const composite_task *t = (const composite_task *)ctx;
    int32_t y0 = t->y0 + (int32_t)task * VRC__BAND_ROWS;
    int32_t y1 = y0 + VRC__BAND_ROWS < t->y1 ? y0 + VRC__BAND_ROWS : t->y1;
    (void)worker;
    t->store->composite_rows(t->job, y0, y1);
    return VRC_OK;
}

vrc_result vrc_composite(vrc_image *image, const vrc_cache *cache, const vrc_tf *tf,
                         const vrc_composite_options *opts)
{
    vrc__composite_params params;
    vrc__composite_job job;
    composite_task task;
    float lut[4 * 256];
    uint16_t visible_below[257];
    vrc_result rc;
    size_t bands;

    VRC__CHECK_ARG(image != NULL, "image");
    VRC__CHECK_ARG(cache != NULL, "cache");
    VRC__CHECK_ARG(tf != NULL, "tf");
    if (image->width != cache->width || image->height != cache->height)
        return vrc__error(VRC_EMISMATCH, "vrc_composite: image is %dx%d but the cache is %dx%d",
                          (int)image->width, (int)image->height, (int)cache->width, (int)cache->height);
    rc = vrc__composite_params_resolve(&params, opts, cache->width, cache->height);
    if (rc != VRC_OK) return rc;

    vrc__tf_classify(tf, cache->step, 256, cache->air_q, lut);
    vrc__tf_visible_below(lut, 256, visible_below);
    memset(&job, 0, sizeof job);
    job.cache = cache;
    job.lut = lut;
    job.visible_below = visible_below;
    job.termination = (float)params.termination;
    memcpy(job.background, params.background, sizeof job.background);
    job.x0 = params.rect[0];
    job.x1 = params.rect[0] + params.rect[2];
    job.pixels = image->pixels;
    job.stride = image->width;

    task.job = &job;
    task.store = vrc__store_for(cache->storage);
    task.y0 = params.rect[1];
    task.y1 = params.rect[1] + params.rect[3];
    if (!task.store) return vrc__error(VRC_EINTERNAL, "vrc_composite: cache has unknown storage");
    bands = ((size_t)params.rect[3] + VRC__BAND_ROWS - 1) / VRC__BAND_ROWS;
    rc = vrc__parallel_for(params.threads, bands, composite_band, &task, NULL, NULL);
    if (rc != VRC_OK) return rc;
    vrc__clear_error();
    return VRC_OK;
}

typedef struct count_task {
    const vrc__composite_job *job;
    int32_t y0, y1;
    uint64_t *per_band;
} count_task;

/* The alpha-only walk of the composite, with the same segment skipping and
 * termination test, so it counts the samples the composite reads. */
static vrc_result count_band(void *ctx, size_t task, int worker)
{
    const count_task *t = (const count_task *)ctx;
    const vrc__composite_job *job = t->job;
    const vrc_cache *c = job->cache;
    int32_t y0 = t->y0 + (int32_t)task * VRC__BAND_ROWS, x, y;
    int32_t y1 = y0 + VRC__BAND_ROWS < t->y1 ? y0 + VRC__BAND_ROWS : t->y1;
    uint64_t n = 0;
    (void)worker;
    for (y = y0; y < y1; y++)
        for (x = job->x0; x < job->x1; x++) {
            size_t r = (size_t)y * (size_t)c->width + (size_t)x;
            uint64_t i, stop, end = c->ray_sample[r + 1];
            float acc = 0.0f;
            for (i = c->ray_sample[r]; (i = vrc__skip_invisible(job, i, end)) < end;) {
                for (stop = vrc__segment_stop(i, end); i < stop; i++) {
                    float a = job->lut[4 * c->density[i] + 3];
                    n++;
                    if (a == 0.0f) continue;
                    acc += (1.0f - acc) * a;
                    if (acc >= job->termination) goto done;
                }
            }
        done:;
        }
    t->per_band[task] = n;
    return VRC_OK;
}

vrc_result vrc_composite_count_samples(uint64_t *samples, const vrc_cache *cache, const vrc_tf *tf,
                                       const vrc_composite_options *opts)
{
    vrc__composite_params params;
    vrc__composite_job job;
    count_task t;
    float lut[4 * 256];
    uint16_t visible_below[257];
    size_t bands, b;
    vrc_result rc;
    VRC__CHECK_ARG(samples != NULL, "samples");
    VRC__CHECK_ARG(cache != NULL, "cache");
    VRC__CHECK_ARG(tf != NULL, "tf");
    *samples = 0;
    rc = vrc__composite_params_resolve(&params, opts, cache->width, cache->height);
    if (rc != VRC_OK) return rc;
    vrc__tf_classify(tf, cache->step, 256, cache->air_q, lut);
    vrc__tf_visible_below(lut, 256, visible_below);
    memset(&job, 0, sizeof job);
    job.cache = cache;
    job.lut = lut;
    job.visible_below = visible_below;
    job.termination = (float)params.termination;
    job.x0 = params.rect[0];
    job.x1 = params.rect[0] + params.rect[2];
    t.job = &job;
    t.y0 = params.rect[1];
    t.y1 = params.rect[1] + params.rect[3];
    bands = ((size_t)params.rect[3] + VRC__BAND_ROWS - 1) / VRC__BAND_ROWS;
    t.per_band = (uint64_t *)vrc__calloc(bands, sizeof(uint64_t));
    if (!t.per_band) return vrc__error(VRC_ENOMEM, "vrc_composite_count_samples: out of memory");
    rc = vrc__parallel_for(params.threads, bands, count_band, &t, NULL, NULL);
    for (b = 0; b < bands; b++) *samples += t.per_band[b];
    free(t.per_band);
    if (rc == VRC_OK) vrc__clear_error();
    return rc;
}

void vrc_cache_stream_bytes(const vrc_cache *cache, double *per_sample, double *per_ray)
{
    const vrc__store *store = vrc__store_for(cache->storage);
    if (per_sample) *per_sample = 1.0 + (store ? (double)store->bytes_per_sample : 0.0);
    if (per_ray) *per_ray = 2.0 * sizeof(uint64_t);
}
