/* lib/tf_preint.c - the pre-integration tables of a TF (tf_preint.h). */
#include "tf_preint.h"

#include <stdlib.h>
#include <string.h>

void vrc__preint_free(vrc__preint *p)
{
    if (!p) return;
    free(p->integral);
    free(p->span_scale);
    free(p->pair);
    free(p->visible_below);
    free(p);
}

/* Opacity per unit length as an extinction; the cap keeps it finite and
 * continuous where a TF reaches 1. */
static double extinction(float a)
{
    const double cap = 1.0 - 1.0 / 16777216.0;
    double x = (double)a < cap ? (double)a : cap;
    return x > 0.0 ? -log1p(-x) : 0.0;
}

vrc_result vrc__preint_make(vrc__preint **out, const vrc_tf *tf, double step, const vrc__levels *lv,
                            const float *lut)
{
    const uint32_t levels = lv->levels;
    vrc__preint *p = (vrc__preint *)vrc__calloc(1, sizeof *p);
    double prev_tau = 0.0, prev_k[3] = { 0.0, 0.0, 0.0 };
    uint32_t q, n;
    *out = NULL;
    if (!p) return vrc__error(VRC_ENOMEM, "pre-integration: out of memory");
    p->levels = levels;
    p->lut = lut;
    p->integral = (double *)vrc__malloc_array(levels, 4 * sizeof(double));
    p->span_scale = (double *)vrc__malloc_array(levels, sizeof(double));
    p->visible_below = (uint32_t *)vrc__malloc_array((size_t)levels + 1, sizeof(uint32_t));
    if (levels == 256) p->pair = (float *)vrc__malloc_array((size_t)levels * levels, 4 * sizeof(float));
    if (!p->integral || !p->span_scale || !p->visible_below || (levels == 256 && !p->pair)) {
        vrc__preint_free(p);
        return vrc__error(VRC_ENOMEM, "pre-integration: out of memory for the tables of %u levels", (unsigned)levels);
    }
    /* the prefix integrals, trapezoids between adjacent levels */
    p->visible_below[0] = 0;
    for (q = 0; q < levels; q++) {
        const float *e = vrc__tf_level_entry(tf, lv, q);
        double tau = q <= lv->air_q ? 0.0 : extinction(e[3]);
        double *I = p->integral + 4 * (size_t)q;
        int c;
        if (q == 0) {
            I[0] = I[1] = I[2] = I[3] = 0.0;
        } else {
            const double *P = I - 4;
            I[0] = P[0] + 0.5 * (prev_tau + tau);
            for (c = 0; c < 3; c++) I[1 + c] = P[1 + c] + 0.5 * (prev_k[c] + tau * (double)e[c]);
        }
        prev_tau = tau;
        for (c = 0; c < 3; c++) prev_k[c] = tau * (double)e[c];
        p->visible_below[q + 1] = p->visible_below[q] + (tau > 0.0);
    }
    p->span_scale[0] = 0.0;
    for (n = 1; n < levels; n++) p->span_scale[n] = step / (double)n;
    if (p->pair) {
        uint32_t f, b;
        for (f = 0; f < levels; f++)
            for (b = 0; b < levels; b++) vrc__preint_eval(p, f, b, p->pair + 4 * ((size_t)f * levels + b));
    }
    *out = p;
    return VRC_OK;
}
