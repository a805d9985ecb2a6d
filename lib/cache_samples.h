/* lib/cache_samples.h - walk the classified, shaded samples of one ray of a
 * cache, front to back, as vrc_composite sees them (for exports such as the
 * deep EXR). The arithmetic is the composite's own (composite_step.h), so
 * compositing what the walk yields gives the composite's pixel. */
#ifndef VRC_CACHE_SAMPLES_H
#define VRC_CACHE_SAMPLES_H

#include "internal.h"
#include "composite_step.h"

typedef struct vrc__sample_walk {
    const vrc_cache *cache;
    const float *lut;      /* premultiplied RGBA per density level (vrc__tf_classify) */
    float termination;
    uint64_t i;            /* next stored sample */
    uint64_t run, run_end; /* next run of the ray, and the end of its runs */
    uint32_t k;            /* sample index along the ray of sample i */
    uint32_t left;         /* samples left in the current run */
    int done;              /* the ray reached the termination opacity */
    vrc__acc acc;          /* what the composite has accumulated so far */
} vrc__sample_walk;

/* VRC_OK if the walk can shade this cache's storage kind, else
 * VRC_EUNSUPPORTED with a message naming `who`. */
vrc_result vrc__sample_walk_supported(const vrc_cache *cache, const char *who);

/* Start walking ray `ray` (row-major pixel index). */
void vrc__sample_walk_start(vrc__sample_walk *w, const vrc_cache *cache, const float *lut,
                            float termination, size_t ray);

/* The next visible sample: premultiplied shaded colour and alpha in rgba,
 * its index along the ray in *k. Returns 0 when the ray has no more
 * samples or the previous one reached the termination opacity. Air and
 * samples the TF makes transparent are skipped. */
int vrc__sample_walk_next(vrc__sample_walk *w, float rgba[4], uint32_t *k);

#endif /* VRC_CACHE_SAMPLES_H */
