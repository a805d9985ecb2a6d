/* lib/store_cube.c - REFLECTION_CUBE: each sample stores its quantized
 * normal, a texel index of a cube map. At composite time the cube is
 * filled with the shading of each texel's direction for the composite's
 * light and material, so both can change without a rebuild.
 *
 * Shading is two-sided (|N.L|, |N.H|), so N and -N shade alike and the
 * cube needs only the three faces of the positive hemisphere: the normal
 * is flipped so its largest component is positive, that axis picks the
 * face, and the other two components divided by it pick the texel of a
 * res x res grid. Index 3 * res * res means "no normal" (zero gradient). */
#include "internal.h"

#include <math.h>

size_t vrc__cube_texels(uint32_t res)
{
    return 3 * (size_t)res * (size_t)res + 1;
}

static uint32_t texel_of(float v, uint32_t res)
{
    /* v in [-1, 1] */
    int t = (int)((v + 1.0f) * 0.5f * (float)res);
    if (t < 0) t = 0;
    if (t >= (int)res) t = (int)res - 1;
    return (uint32_t)t;
}

static uint16_t normal_index(const float g[3], uint32_t res)
{
    float ax = fabsf(g[0]), ay = fabsf(g[1]), az = fabsf(g[2]), m;
    int a = ax >= ay ? (ax >= az ? 0 : 2) : (ay >= az ? 1 : 2);
    int b = (a + 1) % 3, c = (a + 2) % 3;
    float len = sqrtf(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    if (!(len >= 1e-6f)) return (uint16_t)(3 * res * res);
    m = g[a]; /* dividing by the signed major component flips N into the hemisphere */
    return (uint16_t)(((uint32_t)a * res + texel_of(g[c] / m, res)) * res + texel_of(g[b] / m, res));
}

static void cube_encode(const vrc__store_params *params, const float *grads, size_t n, uint8_t *out)
{
    size_t i;
    for (i = 0; i < n; i++) {
        uint16_t idx = normal_index(grads + 3 * i, params->cube_resolution);
        out[2 * i] = (uint8_t)idx;
        out[2 * i + 1] = (uint8_t)(idx >> 8);
    }
}

void vrc__cube_fill(float *cube, uint32_t res, const vrc__light *light)
{
    uint32_t a, u, v;
    static const float none[3] = { 0.0f, 0.0f, 0.0f };
    for (a = 0; a < 3; a++)
        for (v = 0; v < res; v++)
            for (u = 0; u < res; u++) {
                /* the texel's centre direction */
                float dir[3];
                size_t idx = ((size_t)a * res + v) * res + u;
                dir[a] = 1.0f;
                dir[(a + 1) % 3] = ((float)u + 0.5f) / (float)res * 2.0f - 1.0f;
                dir[(a + 2) % 3] = ((float)v + 0.5f) / (float)res * 2.0f - 1.0f;
                vrc__light_terms(light, dir, &cube[2 * idx], &cube[2 * idx + 1]);
            }
    vrc__light_terms(light, none, &cube[6 * (size_t)res * res], &cube[6 * (size_t)res * res + 1]);
}

#define VRC__STORE_RECORD_BYTES 2
#define VRC__STORE_TERMS(job, sg, j, d, s, packed) /* any encoding's stride */ \
    do {                                                                   \
        const uint8_t *r_ = (sg).field[0] + (j) * (sg).field_stride[0];    \
        const float *t_ = (job)->cube + 2 * (r_[0] | r_[1] << 8);          \
        (d) = t_[0];                                                       \
        (s) = t_[1];                                                       \
    } while (0)
#define VRC__STORE_TERMS4(job, sg, j, D, S, packed)      \
    do {                                                 \
        float d4_, s4_;                                  \
        VRC__STORE_TERMS(job, sg, j, d4_, s4_, packed);  \
        vrc__terms4(d4_, s4_, &(D), &(S));               \
    } while (0)
#include "composite_loop.h"
#include "composite_loop_preint.h"
#include "composite_loop_gm.h"

/* gradient opacity or a 2D TF take their own loop (composite_loop_gm.h);
 * pre-integration and the plain loop composite_rows_any picks */
static void store_rows(const vrc__composite_job *job, int32_t y0, int32_t y1)
{
    if (job->gm) composite_rows_gm(job, y0, y1);
    else composite_rows_any(job, y0, y1);
}

const vrc__store vrc__store_cube = {
    VRC_STORAGE_REFLECTION_CUBE, 2, 1, { 16, 0 }, cube_encode, store_rows
};
