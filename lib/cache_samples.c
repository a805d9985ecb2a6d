/* lib/cache_samples.c - the per-sample walk of lib/cache_samples.h. */
#include "cache_samples.h"

vrc_result vrc__sample_walk_supported(const vrc_cache *cache, const char *who)
{
    if ((cache->storage == VRC_STORAGE_PRESHADE || cache->storage == VRC_STORAGE_NONE) &&
        cache->encoding == VRC_ENCODING_PLAIN && !(cache->flags & VRC_BUILD_LAZY_SHADING) && cache->density)
        return VRC_OK;
    return vrc__error(VRC_EUNSUPPORTED, "%s: caches with storage %u, encoding %u, flags 0x%x are not supported yet",
                      who, (unsigned)cache->storage, (unsigned)cache->encoding, (unsigned)cache->flags);
}

void vrc__sample_walk_start(vrc__sample_walk *w, const vrc_cache *cache, const float *lut,
                            float termination, size_t ray)
{
    w->cache = cache;
    w->lut = lut;
    w->termination = termination;
    w->i = cache->ray_sample[ray];
    w->run = cache->ray_run[ray];
    w->run_end = cache->ray_run[ray + 1];
    w->k = 0;
    w->left = 0;
    w->done = 0;
    w->acc.r = w->acc.g = w->acc.b = w->acc.a = 0.0f;
}

int vrc__sample_walk_next(vrc__sample_walk *w, float rgba[4], uint32_t *k)
{
    const vrc_cache *c = w->cache;
    for (;;) {
        const float *e;
        float d = 1.0f, s = 0.0f, sa;
        uint64_t i;
        uint32_t kk;
        if (w->done) return 0;
        if (w->left == 0) {
            if (w->run >= w->run_end) return 0;
            w->k = c->runs[w->run].first;
            w->left = c->runs[w->run].count;
            w->run++;
            continue;
        }
        i = w->i++;
        kk = w->k++;
        w->left--;
        e = w->lut + 4 * (size_t)c->density[i];
        if (e[3] == 0.0f) continue; /* as the composite: transparent samples add nothing */
        if (c->storage == VRC_STORAGE_PRESHADE) {
            d = vrc__unit_from_byte[c->shade[2 * i]];
            s = vrc__unit_from_byte[c->shade[2 * i + 1]];
        }
        /* the sample's contribution before the composite weights it by
         * (1 - A): exactly the bracket of vrc__acc_add */
        sa = s * e[3];
        rgba[0] = e[0] * d + sa;
        rgba[1] = e[1] * d + sa;
        rgba[2] = e[2] * d + sa;
        rgba[3] = e[3];
        *k = kk;
        w->done = vrc__acc_add(&w->acc, e, d, s, w->termination);
        return 1;
    }
}
