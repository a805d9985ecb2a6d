/* lib/store_none.c - NONE: densities only, emission-absorption. */
#include "internal.h"
#include "composite_step.h"

static void none_composite_rows(const vrc__composite_job *job, int32_t y0, int32_t y1)
{
    const vrc_cache *c = job->cache;
    const float *lut = job->lut;
    const uint8_t *dens = c->density;
    float term = job->termination;
    int32_t x, y;
    for (y = y0; y < y1; y++) {
        for (x = job->x0; x < job->x1; x++) {
            size_t r = (size_t)y * (size_t)c->width + (size_t)x;
            uint64_t i, stop, end = c->ray_sample[r + 1];
            vrc__acc acc = { 0.0f, 0.0f, 0.0f, 0.0f };
            for (i = c->ray_sample[r]; (i = vrc__skip_invisible(job, i, end)) < end;) {
                for (stop = vrc__segment_stop(i, end); i < stop; i++) {
                    const float *e = lut + 4 * dens[i];
                    if (e[3] == 0.0f) continue;
                    if (vrc__acc_add_unshaded(&acc, e, term)) goto done;
                }
            }
        done:
            vrc__acc_finish(&acc, job->background, job->pixels + 4 * ((size_t)y * (size_t)job->stride + (size_t)x));
        }
    }
}

const vrc__store vrc__store_none = { VRC_STORAGE_NONE, 0, NULL, none_composite_rows };

const vrc__store *vrc__store_for(uint32_t kind)
{
    switch (kind) {
    case VRC_STORAGE_PRESHADE: return &vrc__store_preshade;
    case VRC_STORAGE_NONE: return &vrc__store_none;
    default: return NULL;
    }
}
