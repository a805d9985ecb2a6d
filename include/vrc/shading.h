/* vrc/shading.h - the light and the Blinn-Phong material. */
#ifndef VRC_SHADING_H
#define VRC_SHADING_H

#include "common.h"

VRC_BEGIN_DECLS

/** One directional light and a Blinn-Phong material, white light.
 *
 *  A sample with unit normal N (the negated, normalized density gradient)
 *  is shaded two-sided with L the direction toward the light and H the
 *  normalized half vector of L and V, the view direction reversed
 *  (V = -forward of the camera). V is the same for every sample of a view,
 *  in perspective too, as for a viewer at infinity: shading then depends
 *  on the normal alone, which is what lets REFLECTION_CUBE store a normal
 *  and tabulate the shading per texel, and PRESHADE agree with it:
 *      diffuse term  D = ambient + diffuse * |N.L|
 *      specular term S = specular * |N.H|^shininess
 *  and the TF colour c becomes c * D + S. Where the gradient vanishes
 *  (|grad| below 1e-6 per unit length) N is undefined and D = ambient +
 *  diffuse, S = 0. D and S are clamped to [0, 1] and stored as bytes.
 *
 *  Unlike the other option structs, zero fields are not defaults here
 *  (an ambient of 0 is meaningful): start from VRC_SHADING_INIT or
 *  vrc_shading_init, or pass NULL where a vrc_shading is taken. */
typedef struct vrc_shading {
    uint32_t version;            /**< VRC_SHADING_VERSION */
    uint32_t flags;              /**< reserved, 0 */
    /** World-space direction toward the light. All zero means a headlight:
     *  the light comes from the eye (L = -view direction). */
    double   light_direction[3];
    float    ambient;            /**< default 0.25 */
    float    diffuse;            /**< default 0.75 */
    float    specular;           /**< default 0.35 */
    float    shininess;          /**< default 24 */
} vrc_shading;

#define VRC_SHADING_VERSION 1
#define VRC_SHADING_INIT { VRC_SHADING_VERSION, 0, { 0.0, 0.0, 0.0 }, 0.25f, 0.75f, 0.35f, 24.0f }

/** Fill *shading with the defaults above. VRC_EVERSION for a newer
 *  version, VRC_EINVAL for NULL. Threading: any thread. */
VRC_API vrc_result vrc_shading_init(vrc_shading *shading, uint32_t version);

VRC_END_DECLS

#endif /* VRC_SHADING_H */
