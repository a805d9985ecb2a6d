/* lib/composite_step.h - one front-to-back compositing step.
 *
 * The cache composite and the direct raycaster both call this, so the two
 * agree bit for bit: same arithmetic in the same order. */
#ifndef VRC_COMPOSITE_STEP_H
#define VRC_COMPOSITE_STEP_H

typedef struct vrc__acc {
    float r, g, b, a;
} vrc__acc;

/* Add a sample classified as premultiplied `e` (rgb * a, a) and shaded
 * with diffuse term d and specular term s: colour c * d + s, i.e.
 * premultiplied e.rgb * d + s * e.a. Returns non-zero once the ray's
 * opacity reaches `term`. */
static inline int vrc__acc_add(vrc__acc *acc, const float *e, float d, float s, float term)
{
    float w = 1.0f - acc->a;
    float sa = s * e[3];
    acc->r += w * (e[0] * d + sa);
    acc->g += w * (e[1] * d + sa);
    acc->b += w * (e[2] * d + sa);
    acc->a += w * e[3];
    return acc->a >= term;
}

/* The same without shading (d = 1, s = 0 give exactly this). */
static inline int vrc__acc_add_unshaded(vrc__acc *acc, const float *e, float term)
{
    float w = 1.0f - acc->a;
    acc->r += w * e[0];
    acc->g += w * e[1];
    acc->b += w * e[2];
    acc->a += w * e[3];
    return acc->a >= term;
}

/* Composite the background behind the ray and store the pixel. */
static inline void vrc__acc_finish(const vrc__acc *acc, const float *bg, float *px)
{
    float w = 1.0f - acc->a;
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

#endif /* VRC_COMPOSITE_STEP_H */
