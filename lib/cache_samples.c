/* lib/cache_samples.c - the per-sample walk of lib/cache_samples.h. */
#include "cache_samples.h"

void vrc__sample_walk_start(vrc__sample_walk *w, const vrc__composite_job *job, size_t ray)
{
    const vrc_cache *c = job->cache;
    w->job = job;
    vrc__seg_start(&w->sg, c, ray, c->encoding == VRC_ENCODING_PACKED);
    vrc__lazy_ray_start(&w->lr, ray);
    w->in_segment = 0;
    w->j = 0;
    w->run = vrc__offset(&c->ray_run, ray);
    w->run_first = vrc__offset(&c->ray_sample, ray);
    w->done = 0;
    w->acc.r = w->acc.g = w->acc.b = w->acc.a = 0.0f;
    w->acc.t = 1.0f;
}

/* The shading terms of sample j of the current segment, as the store's
 * composite loop reads them. */
static void terms(const vrc__sample_walk *w, uint32_t j, float *d, float *s)
{
    const vrc__composite_job *job = w->job;
    const vrc__seg *sg = &w->sg;
    switch (job->cache->storage) {
    case VRC_STORAGE_PRESHADE:
        *d = vrc__unit_from_byte[sg->field[0][j * sg->field_stride[0]]];
        *s = vrc__unit_from_byte[sg->field[1][j * sg->field_stride[1]]];
        break;
    case VRC_STORAGE_REFLECTION_CUBE: {
        const uint8_t *r = sg->field[0] + j * sg->field_stride[0];
        const float *t = job->cube + 2 * (r[0] | r[1] << 8);
        *d = t[0];
        *s = t[1];
        break;
    }
    default:
        *d = 1.0f;
        *s = 0.0f;
        break;
    }
}

int vrc__sample_walk_next(vrc__sample_walk *w, float rgba[4], uint32_t *k)
{
    const vrc__composite_job *job = w->job;
    const vrc_cache *c = job->cache;
    const int wide = vrc__wide_density(c->density_bits);
    for (;;) {
        const float *e;
        float d, s, sa;
        uint32_t j;
        uint64_t i;
        if (w->done) return 0;
        if (!w->in_segment || w->j >= w->sg.n) {
            if (!vrc__seg_next_any(&w->sg, job->visible_below)) return 0;
            if (c->segment_state) vrc__seg_records(&w->sg, vrc__lazy_records(job, &w->lr, &w->sg));
            w->in_segment = 1;
            w->j = 0;
        }
        j = w->j++;
        e = job->lut + 4 * (size_t)vrc__seg_density(&w->sg, j, wide);
        if (e[3] == 0.0f) continue; /* as the composite: transparent samples add nothing */
        /* the sample's index along the ray, from the runs */
        i = w->sg.first + j;
        while (i >= w->run_first + c->runs[w->run].count) {
            w->run_first += c->runs[w->run].count;
            w->run++;
        }
        *k = c->runs[w->run].first + (uint32_t)(i - w->run_first);
        terms(w, j, &d, &s);
        /* the sample's contribution before the composite weights it by
         * the transmittance: exactly the bracket of vrc__acc_add */
        sa = s * e[3];
        rgba[0] = e[0] * d + sa;
        rgba[1] = e[1] * d + sa;
        rgba[2] = e[2] * d + sa;
        rgba[3] = e[3];
        w->done = vrc__acc_add(&w->acc, e, d, s, job->termination);
        return 1;
    }
}
