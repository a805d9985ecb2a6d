/* lib/cache_samples.h - walk the classified, shaded samples of one ray of a
 * cache, front to back, as vrc_composite sees them (for exports such as the
 * deep EXR). It walks the composite's segments with the composite's tables
 * and arithmetic (composite_step.h), so compositing what the walk yields
 * gives the composite's pixel, for every storage, encoding and lazy cache. */
#ifndef VRC_CACHE_SAMPLES_H
#define VRC_CACHE_SAMPLES_H

#include "internal.h"
#include "composite_step.h"
#include "lazy_shading.h"
#include "segments.h"

typedef struct vrc__sample_walk {
    const vrc__composite_job *job;
    vrc__seg sg;
    vrc__lazy_ray lr;
    int in_segment;        /* sg holds a segment with samples left */
    uint32_t j;            /* next sample of that segment */
    uint64_t run;          /* the run of the next sample, and its first sample */
    uint64_t run_first;
    int done;              /* the ray reached the termination opacity */
    vrc__acc acc;          /* what the composite has accumulated so far */
} vrc__sample_walk;

/* Start walking ray `ray` (row-major pixel index) with a job made by
 * vrc__composite_setup (single TF or intermixed; not VRC_MIX_POST). */
void vrc__sample_walk_start(vrc__sample_walk *w, const vrc__composite_job *job, size_t ray);

/* The next visible sample: premultiplied shaded colour and alpha in rgba,
 * its index along the ray in *k. Returns 0 when the ray has no more
 * samples or the previous one reached the termination opacity. */
int vrc__sample_walk_next(vrc__sample_walk *w, float rgba[4], uint32_t *k);

#endif /* VRC_CACHE_SAMPLES_H */
