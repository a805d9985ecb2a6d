/* vrc/phantom.h - procedural test volumes, so demos and tests need no files. */
#ifndef VRC_PHANTOM_H
#define VRC_PHANTOM_H

#include "common.h"
#include "volume.h"

VRC_BEGIN_DECLS

typedef enum vrc_phantom {
    /** A 3D Shepp-Logan head: ellipsoids for the skin (density ~0.3), the
     *  skull (~1.0), the brain (~0.45) with ventricles and small tumours.
     *  The head's long axis is +z. */
    VRC_PHANTOM_SHEPP_LOGAN = 1,
    /** Marschner-Lobb's test signal (f_M = 6, alpha = 0.25) over [-1, 1]^3:
     *  the classic test of a reconstruction filter. */
    VRC_PHANTOM_MARSCHNER_LOBB = 2,
    /** A benchmark body: air (0) around a soft, slightly textured ellipsoid
     *  (~0.3) holding hard, dense rods and a shell (~0.85). */
    VRC_PHANTOM_TISSUE = 3
} vrc_phantom;

/** Make a size x size x size phantom of the given voxel type, with unit
 *  spacing and the type's full range as window (u8: 0..255; u16: 0..65535;
 *  f32: densities 0..1 with window 0..1). Deterministic: the same call
 *  always gives the same voxels.
 *  Errors: VRC_EINVAL (unknown phantom or type, size < 2), VRC_ELIMIT (size
 *  above 1024), VRC_ENOMEM. Threading: any thread. */
VRC_API vrc_result vrc_volume_create_phantom(vrc_volume **out, uint32_t phantom, int32_t size,
                                             uint32_t voxel_type);

VRC_END_DECLS

#endif /* VRC_PHANTOM_H */
