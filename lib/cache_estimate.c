/* lib/cache_estimate.c - refuse a build that cannot fit before allocating.
 *
 * A cache holds, per ray, 3 offsets (2 bytes each when 32 rays span fewer
 * than 65536 entries, else 4, and 8 bytes per 32 rays; lib/ray_offsets.c),
 * an entry distance (4 bytes) and a density range (4 bytes at most), and
 * per stored sample its density (1 byte, 2 above 8 bits) and shading
 * record, plus 8 bytes a run and 2 a segment.
 * The stored samples are unknown until every ray is cast, so:
 *  1. an upper bound: every ray crosses the whole box diagonal and every
 *     sample is stored. Under the limit, the build goes ahead (and keeps
 *     its exact running check).
 *  2. else a probe: a grid of up to 64 x 64 rays spread over the image is
 *     cast, sampling densities at most PROBE_BUDGET times in all (every
 *     k-th sample along long rays), and the stored samples, runs and
 *     segments are scaled to all rays. The estimate is refused when over
 *     the limit. Thin features the probe misses make it low, never a wrong
 *     refusal of a small cache: the build's own check still stands. */
#include "cache_estimate.h"

#include <math.h>
#include <stdio.h>

#define PROBE_SIDE 64
#define PROBE_BUDGET ((uint64_t)1 << 21)

/* rays of box_samples samples at most */
static double per_ray_bytes(double box_samples)
{
    double width = box_samples * (1u << VRC__OFFSET_SHIFT) <= 65535.0 ? 2.0 : 4.0;
    return 3.0 * (width + (double)sizeof(uint64_t) / (1u << VRC__OFFSET_SHIFT)) + sizeof(float) + 4.0;
}

static double per_sample_bytes(const vrc__build_params *p)
{
    const vrc__store *store = vrc__store_for(p->storage);
    return (p->density_bits > 8 ? 2.0 : 1.0) + (store ? (double)store->bytes_per_sample : 0.0);
}

static double fixed_bytes(uint64_t rays, double box_samples)
{
    return (double)sizeof(vrc_cache) + ((double)rays + 1.0) * per_ray_bytes(box_samples);
}

void vrc__cache_estimate_size(vrc__cache_estimate *est, const vrc_volume *volume, const vrc_camera *camera,
                              const vrc__build_params *params, double dt)
{
    int32_t w = camera->width, h = camera->height, gx = w < PROBE_SIDE ? w : PROBE_SIDE,
            gy = h < PROBE_SIDE ? h : PROBE_SIDE, i, j;
    uint32_t air8 = (uint32_t)floor(params->air_threshold * 255.0 + 0.5);
    double diag2 = 0, box_samples, stored = 0, runs = 0, segments = 0, scale, lazy;
    uint64_t total = 0, stride;
    int a;

    est->rays = (uint64_t)w * (uint64_t)h;
    for (a = 0; a < 3; a++) {
        double side = (double)(volume->dims[a] - 1) * volume->spacing[a];
        diag2 += side * side;
    }
    box_samples = floor(sqrt(diag2) / dt) + 1.0;
    if (box_samples > (double)VRC__MAX_RAY_SAMPLES) box_samples = VRC__MAX_RAY_SAMPLES;
    /* lazy shading also keeps a state byte a segment */
    lazy = (params->flags & VRC_BUILD_LAZY_SHADING) ? 1.0 : 0.0;
    est->samples = (double)est->rays * box_samples;
    est->bytes = fixed_bytes(est->rays, box_samples) +
                 est->samples * (per_sample_bytes(params) + 8.0 + (2.0 + lazy) / VRC__SEGMENT);
    est->probes = 0;
    if (est->bytes <= (double)params->max_bytes) return;

    /* the probe: first the rays' lengths, to pick the stride */
    for (j = 0; j < gy; j++)
        for (i = 0; i < gx; i++) {
            vrc__ray ray;
            vrc__ray_setup(&ray, camera, volume, dt, (int32_t)(((int64_t)2 * i + 1) * w / (2 * gx)),
                           (int32_t)(((int64_t)2 * j + 1) * h / (2 * gy)));
            total += ray.n - ray.k0;
        }
    stride = total / PROBE_BUDGET + 1;
    for (j = 0; j < gy; j++)
        for (i = 0; i < gx; i++) {
            vrc__ray ray;
            uint64_t k, ray_stored = 0;
            int in_run = 0;
            vrc__ray_setup(&ray, camera, volume, dt, (int32_t)(((int64_t)2 * i + 1) * w / (2 * gx)),
                           (int32_t)(((int64_t)2 * j + 1) * h / (2 * gy)));
            for (k = ray.k0; k < ray.n; k += stride) {
                double p[3];
                uint64_t span = ray.n - k < stride ? ray.n - k : stride;
                vrc__ray_point(&ray, (uint32_t)k, p);
                if (vrc__quantize_unit(vrc__volume_density(volume, p)) <= air8) {
                    in_run = 0;
                    continue;
                }
                if (!in_run) runs += 1;
                in_run = 1;
                ray_stored += span;
            }
            stored += (double)ray_stored;
            segments += ceil((double)ray_stored / VRC__SEGMENT);
        }
    est->probes = (uint32_t)(gx * gy);
    scale = (double)est->rays / (double)est->probes;
    est->samples = stored * scale;
    est->bytes = fixed_bytes(est->rays, box_samples) + est->samples * per_sample_bytes(params) + runs * scale * 8.0 +
                 segments * scale * (2.0 + lazy);
}

vrc_result vrc__cache_refuse_early(const vrc_volume *volume, const vrc_camera *camera,
                                   const vrc__build_params *params, double dt)
{
    vrc__cache_estimate est;
    vrc__cache_estimate_size(&est, volume, camera, params, dt);
    if (est.bytes <= (double)params->max_bytes) return VRC_OK;
    return vrc__error(VRC_ELIMIT,
                      "vrc_cache_build: the cache would take about %.0f bytes (%.3g GiB: %llu rays, about %.3g "
                      "stored samples, estimated from %u probe rays), more than max_bytes = %llu bytes",
                      est.bytes, est.bytes / 1073741824.0, (unsigned long long)est.rays, est.samples,
                      (unsigned)est.probes, (unsigned long long)params->max_bytes);
}
