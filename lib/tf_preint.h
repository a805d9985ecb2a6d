/* lib/tf_preint.h - pre-integrated classification (VRC_COMPOSITE_PRE_INTEGRATED).
 *
 * A pair of consecutive samples (front level f, back level b) is classified
 * by the TF integrated along the segment between them, the density taken
 * linear along it (Engel, Kraus, Ertl 2001, with the integral functions
 * of their approximation, no self-attenuation inside a segment):
 *
 *   tau(q)  = -ln(1 - a_q) of level q's TF opacity a_q (per unit length;
 *             a_q capped at 1 - 2^-24, air levels 0),
 *   T(q)    = sum over the levels below q of (tau(i) + tau(i+1)) / 2,
 *   K_c(q)  = the same of tau(i) c_i (c: straight colour),
 *   alpha   = 1 - exp(-step (T(hi) - T(lo)) / (hi - lo)),
 *   colour  = alpha (K(hi) - K(lo)) / (T(hi) - T(lo)), premultiplied,
 *
 * lo, hi = min, max of f, b; a pair of equal levels is the plain table's
 * entry. doc/sampling-contract.md section 9 fixes which pairs a ray has.
 * At 8 bits every pair is tabulated once per TF (256 x 256, from the
 * prefix integrals: incremental, as Lum et al. build theirs); at 12 and 16
 * bits the pair is evaluated per sample from the same integrals. The cache
 * composite and vrc_render_direct both read pairs through
 * vrc__preint_entry, so they agree bit for bit. */
#ifndef VRC_TF_PREINT_H
#define VRC_TF_PREINT_H

#include "internal.h"

#include <math.h>

typedef struct vrc__preint {
    uint32_t levels;
    const float *lut;         /* the plain table: pairs of equal levels */
    double *integral;         /* [4 * levels]: T, K_r, K_g, K_b at each level */
    double *span_scale;       /* [levels]: step / n for a pair n levels apart */
    float *pair;              /* 8 bits: [256 * 256 * 4], pair (f, b) at 4 * (f * 256 + b); else NULL */
    /* visible_below over the levels whose TF opacity is not zero: a pair
     * whose levels [lo, hi] hold none of them has alpha exactly 0 */
    uint32_t *visible_below;  /* [levels + 1] */
} vrc__preint;

/* Make the pre-integration of `tf` at `step` over the levels lv, with lut
 * the plain table (kept by pointer: it must outlive *out). */
vrc_result vrc__preint_make(vrc__preint **out, const vrc_tf *tf, double step, const vrc__levels *lv,
                            const float *lut);
void vrc__preint_free(vrc__preint *p);

/* The premultiplied entry of pair (f, b), computed into e. */
static VRC__ALWAYS_INLINE void vrc__preint_eval(const vrc__preint *p, uint32_t f, uint32_t b, float *e)
{
    uint32_t lo = f < b ? f : b, hi = f < b ? b : f;
    const double *L = p->integral + 4 * (size_t)lo, *H = p->integral + 4 * (size_t)hi;
    double dtau = H[0] - L[0];
    float alpha, k;
    if (lo == hi) {
        const float *s = p->lut + 4 * (size_t)lo;
        e[0] = s[0], e[1] = s[1], e[2] = s[2], e[3] = s[3];
        return;
    }
    if (!(dtau > 0.0)) {
        e[0] = e[1] = e[2] = e[3] = 0.0f;
        return;
    }
    alpha = 1.0f - expf(-(float)(dtau * p->span_scale[hi - lo]));
    k = alpha / (float)dtau;
    e[0] = (float)(H[1] - L[1]) * k;
    e[1] = (float)(H[2] - L[2]) * k;
    e[2] = (float)(H[3] - L[3]) * k;
    e[3] = alpha;
}

/* The entry of pair (f, b): from the table at 8 bits (wide = 0), else
 * computed into buf. */
static VRC__ALWAYS_INLINE const float *vrc__preint_entry(const vrc__preint *p, uint32_t f, uint32_t b, float *buf,
                                                         const int wide)
{
    if (!wide) return p->pair + 4 * ((size_t)f * 256 + b);
    vrc__preint_eval(p, f, b, buf);
    return buf;
}

#endif /* VRC_TF_PREINT_H */
