/* lib/composite_step.h - one front-to-back compositing step.
 *
 * The cache composite and the direct raycaster both call this, so the two
 * agree bit for bit: same arithmetic in the same order.
 *
 * The ray carries its transmittance t (the light still passing, 1 -
 * opacity) rather than its opacity: each sample multiplies t by (1 - a),
 * one multiplication on the chain that links a sample to the next, where
 * updating the opacity (a += (1 - a) a_i) puts three there. That chain is
 * what bounds a composite loop.
 *
 * vrc__acc4 is the same step on SSE2, colour in one register: lane for
 * lane the same operations in the same order as the scalar one, so the two
 * give the same bits (the compiler may not fuse them: -ffp-contract=off). */
#ifndef VRC_COMPOSITE_STEP_H
#define VRC_COMPOSITE_STEP_H

#include "internal.h"

typedef struct vrc__acc {
    float r, g, b, a; /* premultiplied colour and opacity so far */
    float t;          /* transmittance: what passes, the product of (1 - a_i) */
} vrc__acc;

#define VRC__ACC_INIT { 0.0f, 0.0f, 0.0f, 0.0f, 1.0f }

/* Add a sample classified as premultiplied `e` (rgb * a, a) and shaded
 * with diffuse term d and specular term s: colour c * d + s, i.e.
 * premultiplied e.rgb * d + s * e.a. Returns non-zero once the ray's
 * opacity reaches `term`: its transmittance falls to 1 - term (a
 * termination above 1 never stops a ray). */
static VRC__ALWAYS_INLINE int vrc__acc_add(vrc__acc *acc, const float *e, float d, float s, float term)
{
    const float w = acc->t, sa = s * e[3];
    acc->r += w * (e[0] * d + sa);
    acc->g += w * (e[1] * d + sa);
    acc->b += w * (e[2] * d + sa);
    acc->a += w * e[3];
    acc->t = w * (1.0f - e[3]);
    return acc->t <= 1.0f - term;
}

/* The same without shading. */
static VRC__ALWAYS_INLINE int vrc__acc_add_unshaded(vrc__acc *acc, const float *e, float term)
{
    const float w = acc->t;
    acc->r += w * e[0];
    acc->g += w * e[1];
    acc->b += w * e[2];
    acc->a += w * e[3];
    acc->t = w * (1.0f - e[3]);
    return acc->t <= 1.0f - term;
}

/* Composite the background behind the ray and store the pixel. */
static VRC__ALWAYS_INLINE void vrc__acc_finish(const vrc__acc *acc, const float *bg, float *px)
{
    const float w = acc->t;
    px[0] = acc->r + w * bg[0];
    px[1] = acc->g + w * bg[1];
    px[2] = acc->b + w * bg[2];
    px[3] = acc->a + w * bg[3];
}

/* VRC_MIX_POST: finish both rays and blend the two images. */
static inline void vrc__acc_finish_post(const vrc__acc *a, const vrc__acc *b, const float *bg, float weight,
                                        float *px)
{
    float pa[4], pb[4];
    int c;
    vrc__acc_finish(a, bg, pa);
    vrc__acc_finish(b, bg, pb);
    for (c = 0; c < 4; c++) px[c] = (1.0f - weight) * pa[c] + weight * pb[c];
}

/* The composite loops take the SSE2 step unless VRC_SCALAR is set in the
 * environment (to a value other than "0" or empty), which forces the
 * scalar one; tests compare the two. Read once per composite call. */
static inline int vrc__scalar_forced(void)
{
    return vrc__env_flag("VRC_SCALAR");
}

#if defined(__SSE2__) && !defined(VRC_NO_SIMD)
#include <emmintrin.h>
#define VRC__SIMD 1

typedef struct vrc__acc4 {
    __m128 c; /* r, g, b, a */
    __m128 t; /* the transmittance, in every lane */
} vrc__acc4;

static VRC__ALWAYS_INLINE void vrc__acc4_start(vrc__acc4 *a)
{
    a->c = _mm_setzero_ps();
    a->t = _mm_set1_ps(1.0f);
}

/* The shading terms as lanes: D = (d, d, d, 1), S = (s, s, s, 0), so
 * that E * D + S * e.a is (e.rgb * d + s * e.a, e.a). */
static VRC__ALWAYS_INLINE void vrc__terms4(float d, float s, __m128 *D, __m128 *S)
{
    const __m128 rgb = _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1));
    *D = _mm_or_ps(_mm_and_ps(_mm_set1_ps(d), rgb), _mm_set_ps(1.0f, 0.0f, 0.0f, 0.0f));
    *S = _mm_and_ps(_mm_set1_ps(s), rgb);
}

/* vrc__acc_add, lane for lane (t_stop: 1 - the termination). */
static VRC__ALWAYS_INLINE int vrc__acc4_add(vrc__acc4 *a, const float *e, __m128 D, __m128 S, float t_stop)
{
    const __m128 E = _mm_loadu_ps(e);
    /* the alpha broadcast by pshufd, which writes another register: shufps
     * overwrites its source, so E would be copied first (0.98x to 0.99x of
     * the composite's time) */
    const __m128 a4 = _mm_castsi128_ps(_mm_shuffle_epi32(_mm_castps_si128(E), _MM_SHUFFLE(3, 3, 3, 3)));
    const __m128 c = _mm_add_ps(_mm_mul_ps(E, D), _mm_mul_ps(S, a4));
    a->c = _mm_add_ps(a->c, _mm_mul_ps(a->t, c));
    a->t = _mm_mul_ps(a->t, _mm_sub_ps(_mm_set1_ps(1.0f), a4));
    return _mm_cvtss_f32(a->t) <= t_stop;
}

static VRC__ALWAYS_INLINE int vrc__acc4_add_unshaded(vrc__acc4 *a, const float *e, float t_stop)
{
    const __m128 E = _mm_loadu_ps(e);
    a->c = _mm_add_ps(a->c, _mm_mul_ps(a->t, E));
    a->t = _mm_mul_ps(a->t, _mm_sub_ps(_mm_set1_ps(1.0f), _mm_shuffle_ps(E, E, _MM_SHUFFLE(3, 3, 3, 3))));
    return _mm_cvtss_f32(a->t) <= t_stop;
}

/* The same values as a scalar accumulator (a composite state's resume
 * record), and back: the transmittance is the same in every lane. */
static VRC__ALWAYS_INLINE void vrc__acc4_get(const vrc__acc4 *a, vrc__acc *out)
{
    float c[4];
    _mm_storeu_ps(c, a->c);
    out->r = c[0];
    out->g = c[1];
    out->b = c[2];
    out->a = c[3];
    out->t = _mm_cvtss_f32(a->t);
}

static VRC__ALWAYS_INLINE void vrc__acc4_set(vrc__acc4 *a, const vrc__acc *in)
{
    a->c = _mm_setr_ps(in->r, in->g, in->b, in->a);
    a->t = _mm_set1_ps(in->t);
}

/* vrc__acc_finish. */
static VRC__ALWAYS_INLINE void vrc__acc4_finish(const vrc__acc4 *a, const float *bg, float *px)
{
    _mm_storeu_ps(px, _mm_add_ps(a->c, _mm_mul_ps(a->t, _mm_loadu_ps(bg))));
}
#else
#define VRC__SIMD 0
#endif

/* On x86-64 the composite loops are compiled a second time for CPUs with
 * AVX2 and BMI2 (composite_loop.h), picked at run time: the same SSE2
 * operations in the VEX encoding, whose three operands spare the register
 * copies the two-operand forms need, and BMI2's shifts. Same bits; no FMA
 * (the compiler may not fuse: -ffp-contract=off). VRC_NO_AVX2 in the
 * environment (read per composite call) keeps the SSE2 encoding. */
#if VRC__SIMD && defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(VRC_NO_AVX2)
#define VRC__AVX2 1
#define VRC__TARGET_AVX2 __attribute__((target("avx2,bmi2")))
#else
#define VRC__AVX2 0
#endif

/* The composite loops' `simd` argument for their AVX2 build: the SSE2 step
 * (any non-zero value), and PACKED's fields unpacked by BMI2's pdep. */
#define VRC__STEP_AVX2 2

#endif /* VRC_COMPOSITE_STEP_H */
