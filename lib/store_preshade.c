/* lib/store_preshade.c - PRESHADE: diffuse and specular terms, a byte each,
 * per sample, in their own array beside the densities. */
#include "internal.h"
#include "composite_step.h"

static void preshade_encode(const vrc__light *light, const float *grads, size_t n, uint8_t *out)
{
    size_t i;
    for (i = 0; i < n; i++) {
        float d, s;
        vrc__light_terms(light, grads + 3 * i, &d, &s);
        out[2 * i] = vrc__quantize_unit(d);
        out[2 * i + 1] = vrc__quantize_unit(s);
    }
}

static void preshade_composite_rows(const vrc__composite_job *job, int32_t y0, int32_t y1)
{
    const vrc_cache *c = job->cache;
    const float *lut = job->lut, *unit = vrc__unit_from_byte;
    const uint8_t *dens = c->density, *sh = c->shade;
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
                    if (vrc__acc_add(&acc, e, unit[sh[2 * i]], unit[sh[2 * i + 1]], term)) goto done;
                }
            }
        done:
            vrc__acc_finish(&acc, job->background, job->pixels + 4 * ((size_t)y * (size_t)job->stride + (size_t)x));
        }
    }
}

const vrc__store vrc__store_preshade = {
    VRC_STORAGE_PRESHADE, 2, preshade_encode, preshade_composite_rows
};
