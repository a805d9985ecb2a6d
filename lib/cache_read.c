/* lib/cache_read.c - read one ray's stored samples back, decoded. */
#include "internal.h"
#include "lazy_shading.h"

#include <string.h>

uint32_t vrc_cache_record_bytes(const vrc_cache *cache)
{
    const vrc__store *store = cache ? vrc__store_for(cache->storage) : NULL;
    return store ? store->bytes_per_sample : 0;
}

/* Both readers: densities into density8 or density16 (either or both NULL). */
static vrc_result read_ray(const vrc_cache *cache, int32_t x, int32_t y, uint32_t *index, uint8_t *density8,
                           uint16_t *density16, uint8_t *record, size_t capacity, size_t *count, const char *fn)
{
    vrc__composite_job job;
    vrc__seg sg;
    vrc__lazy_ray lr;
    size_t r, n, out = 0;
    uint64_t run, run_first;
    uint32_t bps;
    int wide;

    VRC__CHECK_ARG(cache != NULL, "cache");
    VRC__CHECK_ARG(count != NULL, "count");
    if (x < 0 || y < 0 || x >= cache->width || y >= cache->height)
        return vrc__error(VRC_EINVAL, "%s: pixel (%d, %d) outside the %dx%d cache", fn, (int)x, (int)y,
                          (int)cache->width, (int)cache->height);
    wide = vrc__wide_density(cache->density_bits);
    if (density8 && wide)
        return vrc__error(VRC_EUNSUPPORTED, "%s: the cache has %u density bits, more than a byte holds; "
                          "read its densities with vrc_cache_read_ray16", fn, (unsigned)cache->density_bits);
    r = (size_t)y * (size_t)cache->width + (size_t)x;
    n = (size_t)(vrc__offset(&cache->ray_sample, r + 1) - vrc__offset(&cache->ray_sample, r));
    *count = n;
    if (capacity < n)
        return vrc__error(VRC_EBUFS, "%s: the ray has %zu samples, capacity %zu", fn, n, capacity);
    bps = vrc_cache_record_bytes(cache);
    memset(&job, 0, sizeof job);
    job.cache = cache;
    vrc__light_setup(&job.store_params.light, &cache->shading, cache->camera.forward);
    job.store_params.cube_resolution = cache->cube_resolution;
    run = vrc__offset(&cache->ray_run, r);
    run_first = vrc__offset(&cache->ray_sample, r);
    vrc__seg_start(&sg, cache, r, cache->encoding == VRC_ENCODING_PACKED);
    vrc__lazy_ray_start(&lr, r);
    /* every density visible: the walk visits every segment */
    while (vrc__seg_next_any(&sg, vrc__all_visible())) {
        uint32_t j;
        if (bps && cache->segment_state) vrc__seg_records(&sg, vrc__lazy_records(&job, &lr, &sg));
        for (j = 0; j < sg.n; j++, out++) {
            uint64_t i = sg.first + j;
            while (i >= run_first + cache->runs[run].count) {
                run_first += cache->runs[run].count;
                run++;
            }
            if (index) index[out] = cache->runs[run].first + (uint32_t)(i - run_first);
            if (density8) density8[out] = sg.dens[j];
            if (density16) density16[out] = (uint16_t)(wide ? vrc__seg_density(&sg, j, 1) : vrc__seg_density(&sg, j, 0));
            if (record && cache->storage == VRC_STORAGE_PRESHADE) {
                record[2 * out] = sg.field[0][j * sg.field_stride[0]];
                record[2 * out + 1] = sg.field[1][j * sg.field_stride[1]];
            } else if (record && bps) { /* one 16-bit field */
                memcpy(record + 2 * out, sg.field[0] + j * sg.field_stride[0], 2);
            }
        }
    }
    vrc__clear_error();
    return VRC_OK;
}

vrc_result vrc_cache_read_ray(const vrc_cache *cache, int32_t x, int32_t y, uint32_t *index, uint8_t *density,
                              uint8_t *record, size_t capacity, size_t *count)
{
    return read_ray(cache, x, y, index, density, NULL, record, capacity, count, "vrc_cache_read_ray");
}

vrc_result vrc_cache_read_ray16(const vrc_cache *cache, int32_t x, int32_t y, uint32_t *index, uint16_t *density,
                                uint8_t *record, size_t capacity, size_t *count)
{
    return read_ray(cache, x, y, index, NULL, density, record, capacity, count, "vrc_cache_read_ray16");
}
