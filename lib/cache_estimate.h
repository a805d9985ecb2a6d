/* lib/cache_estimate.h - the size of a cache before it is built. */
#ifndef VRC_CACHE_ESTIMATE_H
#define VRC_CACHE_ESTIMATE_H

#include "internal.h"

/* What a build of `volume` through `camera` with `params` is expected to
 * hold, from a probe of at most 64 x 64 of its rays. */
typedef struct vrc__cache_estimate {
    uint64_t rays;
    double samples;     /* stored (non-air) samples */
    double bytes;       /* the cache as vrc_cache_get_stats counts it */
    uint32_t probes;    /* rays cast for the estimate (0: the bound sufficed) */
} vrc__cache_estimate;

void vrc__cache_estimate_size(vrc__cache_estimate *est, const vrc_volume *volume, const vrc_camera *camera,
                              const vrc__build_params *params, double dt);

/* VRC_ELIMIT, with the estimate and the limit in the message, when the
 * estimate exceeds params->max_bytes; VRC_OK otherwise. Cheap: the probe
 * runs only when an upper bound exceeds the limit. */
vrc_result vrc__cache_refuse_early(const vrc_volume *volume, const vrc_camera *camera,
                                   const vrc__build_params *params, double dt);

#endif /* VRC_CACHE_ESTIMATE_H */
