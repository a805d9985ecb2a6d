/* lib/lazy_shading.h - shade a segment the first time a composite reaches
 * it (VRC_BUILD_LAZY_SHADING). */
#ifndef VRC_LAZY_SHADING_H
#define VRC_LAZY_SHADING_H

#include "internal.h"
#include "segments.h"

/* Per-ray state of a composite over a lazily shaded cache: the ray's
 * geometry (made on first need) and a cursor into its runs, which give
 * each sample's position along the ray. */
typedef struct vrc__lazy_ray {
    size_t ray;
    int have_geometry;
    vrc__ray geometry;
    uint64_t run;        /* the run holding the samples being shaded */
    uint64_t run_first;  /* global index of that run's first sample */
} vrc__lazy_ray;

static inline void vrc__lazy_ray_start(vrc__lazy_ray *lr, size_t ray)
{
    lr->ray = ray;
    lr->have_geometry = 0;
}

/* The records of the segment `sg` (visited in order along the ray): the
 * cache's own once shaded, else shaded now into sg->rbuf and published to
 * the cache. Safe from many threads at once: a segment is claimed by one
 * (0 -> 1), written, then released (2); others compute their own copy,
 * which is identical, rather than wait. */
const uint8_t *vrc__lazy_records(const vrc__composite_job *job, vrc__lazy_ray *lr, vrc__seg *sg);

/* The same, with the common case (already shaded) inline. */
static VRC__ALWAYS_INLINE const uint8_t *vrc__lazy_records_fast(const vrc__composite_job *job, vrc__lazy_ray *lr,
                                                                 vrc__seg *sg)
{
    const vrc_cache *c = job->cache;
    if (__atomic_load_n(&c->segment_state[sg->index], __ATOMIC_ACQUIRE) == VRC__LAZY_SHADED)
        return c->shade + sg->first * 2; /* both shaded stores have 2-byte records */
    return vrc__lazy_records(job, lr, sg);
}

/* Shade every segment not yet shaded (before saving a lazy cache). */
vrc_result vrc__lazy_shade_all(const vrc_cache *cache);

#endif /* VRC_LAZY_SHADING_H */
