/* lib/jitter.c - jittered sampling (VRC_BUILD_JITTER): each ray's first
 * sample moves by a per-pixel fraction of a step, from a fixed hash of the
 * pixel and the seed, so any thread count, tile or rectangle of the same
 * camera gets the same rays. doc/sampling-contract.md section 3. */
#include "internal.h"

#include <math.h>

double vrc__jitter_fraction(uint32_t seed, int32_t px, int32_t py)
{
    /* splitmix64's finalizer over the pixel, offset by the seed */
    uint64_t z = ((uint64_t)(uint32_t)px | (uint64_t)(uint32_t)py << 32) ^ ((uint64_t)seed * 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) * (1.0 / 9007199254740992.0); /* 53 bits: [0, 1) */
}

void vrc__ray_jitter(vrc__ray *ray, uint32_t seed, int32_t px, int32_t py)
{
    double t0, n;
    if (ray->n == 0) return;
    t0 = ray->t0 + vrc__jitter_fraction(seed, px, py) * ray->dt;
    ray->t0 = t0;
    if (!(ray->t_exit >= t0)) { /* the ray crosses less than the offset */
        ray->n = 0;
        return;
    }
    n = floor((ray->t_exit - t0) / ray->dt) + 1.0;
    ray->n = n > (double)VRC__MAX_RAY_SAMPLES ? VRC__MAX_RAY_SAMPLES : (uint32_t)n;
}

void vrc__ray_setup_sampled(vrc__ray *ray, const vrc_camera *camera, const vrc_volume *volume, double dt,
                            int32_t px, int32_t py, const vrc__depth_image *depth_in, uint32_t flags,
                            uint32_t jitter_seed)
{
    vrc__ray_setup(ray, camera, volume, dt, px, py);
    if (flags & VRC_BUILD_JITTER) {
        /* distributed.h: a crop's pixel is the whole view's; a brick keeps its jittered samples */
        vrc__ray_jitter(ray, jitter_seed, px + camera->crop_x, py + camera->crop_y);
        if (volume->has_region) vrc__ray_clip_region(ray, volume);
    }
    vrc__ray_cut_depth(ray, camera, px, py, depth_in);
}

double vrc_jitter_fraction(uint32_t seed, int32_t px, int32_t py)
{
    return vrc__jitter_fraction(seed, px, py);
}

uint32_t vrc_cache_jitter_seed(const vrc_cache *cache)
{
    return cache && (cache->flags & VRC_BUILD_JITTER) ? cache->jitter_seed : 0;
}
