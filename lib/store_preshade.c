/* lib/store_preshade.c - PRESHADE: the diffuse and specular terms of each
 * sample, a byte each, in their own array beside the densities. The light
 * and material are fixed at build. */
#include "internal.h"

static void preshade_encode(const vrc__store_params *params, const float *grads, size_t n, uint8_t *out)
{
    size_t i;
    for (i = 0; i < n; i++) vrc__light_bytes(&params->light, grads + 3 * i, out + 2 * i, out + 2 * i + 1);
}

#define VRC__STORE_RECORD_BYTES 2
/* A field's stride is a constant of the loop, not read from the segment:
 * PLAIN's records are interleaved (2), a PACKED walk's fields planes (1,
 * vrc__seg_records_packed), so the loop indexes its arrays by the sample
 * alone and keeps the TF table's pointer in a register (0.96x of the
 * composite's time, PACKED and PLAIN alike). */
#define PRESHADE_FIELD(sg, f, j, packed) ((sg).field[f][(j) * ((packed) ? 1u : 2u)])
#define VRC__STORE_TERMS(job, sg, j, d, s, packed)                  \
    do {                                                            \
        (void)(job);                                                \
        (d) = vrc__unit_from_byte[PRESHADE_FIELD(sg, 0, j, packed)]; \
        (s) = vrc__unit_from_byte[PRESHADE_FIELD(sg, 1, j, packed)]; \
    } while (0)
/* the same as SSE2 lanes (composite_step.h) */
#define VRC__STORE_TERMS4(job, sg, j, D, S, packed)                               \
    do {                                                                          \
        (void)(job);                                                              \
        (D) = _mm_loadu_ps(vrc__diffuse_lanes[PRESHADE_FIELD(sg, 0, j, packed)]);  \
        (S) = _mm_loadu_ps(vrc__specular_lanes[PRESHADE_FIELD(sg, 1, j, packed)]); \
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

const vrc__store vrc__store_preshade = {
    VRC_STORAGE_PRESHADE, 2, 2, { 8, 8 }, preshade_encode, store_rows
};
