/* lib/composite_depth.c - depth out and picking: a walk over a cache's
 * rays apart from the composite loop, with the composite's classification,
 * skipping and opacity arithmetic, that finds where each ray's opacity
 * first reaches the threshold. The direct raycaster applies the same rule
 * in its own sample loop (render_direct.c), so both give the same depth. */
#include "internal.h"
#include "segments.h"

#define VRC__BAND_ROWS 4

/* Walk ray r to the first sample whose accumulated opacity reaches thr:
 * 1 with its distance interpolated (*t_hit), its index along the ray and
 * level; 0 if none. The opacity is the composite's, a += t a_i, t *= 1 - a_i per
 * visible sample of the first classification table. */
static int ray_hit(const vrc__composite_job *job, size_t r, float thr, double *t_hit, uint32_t *index,
                   uint32_t *level)
{
    const vrc_cache *c = job->cache;
    const int wide = vrc__wide_density(c->density_bits);
    const double t0 = (double)c->ray_t0[r];
    uint64_t run = vrc__offset(&c->ray_run, r), run_first = vrc__offset(&c->ray_sample, r);
    float acc = 0.0f, t = 1.0f; /* opacity and transmittance, as composite_step.h */
    vrc__seg sg;
    vrc__seg_start(&sg, c, r, c->encoding == VRC_ENCODING_PACKED);
    while (vrc__seg_next_any(&sg, job->visible_below)) {
        uint32_t j;
        for (j = 0; j < sg.n; j++) {
            const uint32_t q = vrc__seg_density(&sg, j, wide);
            const float a = job->lut[4 * (size_t)q + 3], a0 = acc;
            uint64_t i = sg.first + j;
            if (a == 0.0f) continue;
            acc += t * a;
            t *= 1.0f - a;
            if (!(acc >= thr)) continue;
            while (i >= run_first + c->runs[run].count) {
                run_first += c->runs[run].count;
                run++;
            }
            *index = c->runs[run].first + (uint32_t)(i - run_first);
            *level = q;
            return vrc__depth_crossed(thr, a0, acc, t0 + (double)*index * c->dt, c->dt, t_hit);
        }
    }
    return 0;
}

typedef struct depth_task {
    const vrc__composite_job *job;
    const vrc__depth_image *depth;
    int32_t y0, y1;
} depth_task;

static vrc_result depth_band(void *ctx, size_t task, int worker)
{
    const depth_task *t = (const depth_task *)ctx;
    const vrc_cache *c = t->job->cache;
    const double no_hit = vrc__depth_no_hit(t->depth, &c->camera);
    int32_t y0 = t->y0 + (int32_t)task * VRC__BAND_ROWS, x, y;
    int32_t y1 = y0 + VRC__BAND_ROWS < t->y1 ? y0 + VRC__BAND_ROWS : t->y1;
    (void)worker;
    for (y = y0; y < y1; y++)
        for (x = t->job->x0; x < t->job->x1; x++) {
            double th = 0.0;
            uint32_t index, level;
            int hit = ray_hit(t->job, (size_t)y * (size_t)c->width + (size_t)x, t->depth->threshold, &th, &index,
                              &level);
            *vrc__depth_at(t->depth, &c->camera, x, y) =
                (float)(hit ? vrc__depth_from_t(t->depth, &c->camera, x, y, th) : no_hit);
        }
    return VRC_OK;
}

vrc_result vrc__composite_depth(const vrc__composite_job *job, const vrc__composite_params *params)
{
    depth_task t;
    if (!params->depth_out.data) return VRC_OK; /* checked by vrc__composite_setup */
    t.job = job;
    t.depth = &params->depth_out;
    t.y0 = params->rect[1];
    t.y1 = params->rect[1] + params->rect[3];
    return vrc__parallel_for_on(params->pool, params->threads, ((size_t)params->rect[3] + VRC__BAND_ROWS - 1) / VRC__BAND_ROWS,
                             depth_band, &t, NULL, NULL);
}

vrc_result vrc_cache_pick(const vrc_cache *cache, const vrc_tf *tf, int32_t x, int32_t y,
                          const vrc_composite_options *opts, vrc_pick *pick)
{
    static const vrc_pick empty = VRC_PICK_INIT;
    vrc__composite_params params;
    vrc__composite_job job;
    vrc__tables tables;
    vrc__levels lv;
    double t_hit, o[3], d[3];
    uint32_t index = 0, level = 0;
    vrc_result rc;
    int a;

    VRC__CHECK_ARG(cache != NULL, "cache");
    VRC__CHECK_ARG(tf != NULL, "tf");
    VRC__CHECK_ARG(pick != NULL, "pick");
    rc = vrc__check_version(pick->version, VRC_PICK_VERSION, "vrc_pick");
    if (rc != VRC_OK) return rc;
    if (x < 0 || y < 0 || x >= cache->width || y >= cache->height)
        return vrc__error(VRC_EINVAL, "vrc_cache_pick: pixel (%d, %d) outside the %dx%d cache", (int)x, (int)y,
                          (int)cache->width, (int)cache->height);
    rc = vrc__composite_setup(&job, &tables, &params, cache, tf, opts);
    if (rc != VRC_OK) return rc;
    *pick = empty;
    if (ray_hit(&job, (size_t)y * (size_t)cache->width + (size_t)x, params.depth_out.threshold, &t_hit, &index,
                &level)) {
        vrc__cache_levels(&lv, cache);
        pick->hit = 1;
        pick->sample = index;
        pick->density = level;
        /* the sample itself, not the interpolated depth: its value is the sample's */
        pick->distance = (double)cache->ray_t0[(size_t)y * (size_t)cache->width + (size_t)x] + (double)index * cache->dt;
        vrc_camera_ray(&cache->camera, (double)x + 0.5, (double)y + 0.5, o, d);
        for (a = 0; a < 3; a++) pick->world[a] = o[a] + pick->distance * d[a];
        pick->voxel_value = lv.window[0] + (double)level / (double)(lv.levels - 1) * (lv.window[1] - lv.window[0]);
    }
    vrc__tables_free(&tables);
    vrc__clear_error();
    return VRC_OK;
}
