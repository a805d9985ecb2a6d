/* lib/lazy_shading.c - shading on first use. */
#include "lazy_shading.h"
#include "sampling.h"

#include <sched.h>
#include <string.h>

const uint8_t *vrc__lazy_records(const vrc__composite_job *job, vrc__lazy_ray *lr, vrc__seg *sg)
{
    const vrc_cache *c = job->cache;
    const vrc__store *store = vrc__store_for(c->storage);
    uint32_t bps = store->bytes_per_sample, j;
    uint8_t *state = &c->segment_state[sg->index];
    uint8_t expected = VRC__LAZY_UNSHADED;
    float grads[3 * VRC__SEGMENT];
    vrc__cell cells[VRC__SEGMENT];
    vrc__cell_memo memo;
    const float *diffs;

    if (__atomic_load_n(state, __ATOMIC_ACQUIRE) == VRC__LAZY_SHADED) return c->shade + sg->first * bps;
    if (!lr->have_geometry) {
        vrc__ray_setup(&lr->geometry, &c->camera, c->volume, c->dt, (int32_t)(lr->ray % (size_t)c->width),
                       (int32_t)(lr->ray / (size_t)c->width));
        if (c->flags & VRC_BUILD_JITTER)
            vrc__ray_jitter(&lr->geometry, c->jitter_seed, (int32_t)(lr->ray % (size_t)c->width) + c->camera.crop_x,
                            (int32_t)(lr->ray / (size_t)c->width) + c->camera.crop_y); /* a crop: the whole's pixel */
        lr->run = vrc__offset(&c->ray_run, lr->ray);
        lr->run_first = vrc__offset(&c->ray_sample, lr->ray);
        lr->have_geometry = 1;
    }
    diffs = vrc__volume_differences_kept(c->volume);
    /* the cells the eager build would have shaded, then their gradients
     * as it takes them (vrc__cell_gradient), the differences of all the
     * segment's cells asked for first: most are not in any cache */
    for (j = 0; j < sg->n; j++) {
        uint64_t i = sg->first + j;
        double p[3];
        while (i >= lr->run_first + c->runs[lr->run].count) {
            lr->run_first += c->runs[lr->run].count;
            lr->run++;
        }
        vrc__ray_point(&lr->geometry, c->runs[lr->run].first + (uint32_t)(i - lr->run_first), p);
        vrc__cell_at(c->volume, p, &cells[j]);
#if defined(__GNUC__)
        if (diffs) vrc__cell_prefetch(c->volume, diffs, cells[j].base);
#endif
    }
    vrc__cell_memo_reset(&memo);
    for (j = 0; j < sg->n; j++) vrc__cell_gradient(c->volume, diffs, &cells[j], &memo, grads + 3 * j);
    store->encode(&job->store_params, grads, sg->n, sg->rbuf);
    if (__atomic_compare_exchange_n(state, &expected, (uint8_t)VRC__LAZY_BUSY, 0, __ATOMIC_ACQ_REL,
                                    __ATOMIC_ACQUIRE)) {
        memcpy(c->shade + sg->first * bps, sg->rbuf, (size_t)sg->n * bps);
        __atomic_store_n(state, (uint8_t)VRC__LAZY_SHADED, __ATOMIC_RELEASE);
    }
    return sg->rbuf;
}

vrc_result vrc__lazy_shade_all(const vrc_cache *c)
{
    const uint32_t *all_visible = vrc__all_visible();
    vrc__composite_job job;
    size_t rays = (size_t)c->width * (size_t)c->height, r;
    const int packed = c->encoding == VRC_ENCODING_PACKED;
    if (!c->segment_state) return VRC_OK;
    memset(&job, 0, sizeof job);
    job.cache = c;
    vrc__light_setup(&job.store_params.light, &c->shading, c->camera.forward);
    job.store_params.cube_resolution = c->cube_resolution;
    for (r = 0; r < rays; r++) {
        vrc__seg sg;
        vrc__lazy_ray lr;
        vrc__lazy_ray_start(&lr, r);
        vrc__seg_start(&sg, c, r, packed);
        while (vrc__seg_next_any(&sg, all_visible))
            (void)vrc__lazy_records(&job, &lr, &sg);
    }
    /* A segment another thread is still shading (BUSY) is not in c->shade
     * yet: wait for it, so a save reads every record (found by TSan). */
    for (r = 0; r < c->n_segments; r++)
        while (__atomic_load_n(&c->segment_state[r], __ATOMIC_ACQUIRE) != VRC__LAZY_SHADED) sched_yield();
    return VRC_OK;
}
