/* vrc/host.h - embedding in a host renderer (since 0.2): cameras from the
 * host's matrices, a model matrix for the volume, depth in and out,
 * picking, and compositing straight into the host's buffers.
 * doc/host-embedding.md gives the conventions with examples. */
#ifndef VRC_HOST_H
#define VRC_HOST_H

#include "common.h"
#include "volume.h"
#include "camera.h"
#include "cache.h"
#include "composite.h"

VRC_BEGIN_DECLS

/* ---- cameras from matrices ----------------------------------------------- */

/** The NDC depth range of a projection matrix. */
typedef enum vrc_depth_range {
    /** OpenGL: NDC z in [-1, 1]; the depth buffer holds (z + 1) / 2 (the
     *  default glDepthRange), so a depth value is in [0, 1]. glm::perspective
     *  and glm::ortho without GLM_FORCE_DEPTH_ZERO_TO_ONE. */
    VRC_DEPTH_RANGE_NEGATIVE_ONE_TO_ONE = 0,
    /** Vulkan, Direct3D, Metal, GL with glClipControl(..., GL_ZERO_TO_ONE):
     *  NDC z in [0, 1], and the depth buffer holds z itself. Reversed-Z
     *  (near at 1, far at 0, finite or infinite far) is this range with
     *  such a matrix: the library finds which end is near. */
    VRC_DEPTH_RANGE_ZERO_TO_ONE = 1
} vrc_depth_range;

/** Flags of vrc_camera_matrix_options. */
#define VRC_CAMERA_NDC_Y_DOWN 0x1u /**< NDC +y points down the image (Vulkan without a flipped matrix) */

/** How to read the matrices of vrc_camera_from_matrices. */
typedef struct vrc_camera_matrix_options {
    uint32_t version;     /**< VRC_CAMERA_MATRIX_OPTIONS_VERSION */
    uint32_t depth_range; /**< a vrc_depth_range; 0 = OpenGL's [-1, 1] */
    uint32_t flags;       /**< VRC_CAMERA_* flags */
    uint32_t reserved;    /**< 0 */
} vrc_camera_matrix_options;

#define VRC_CAMERA_MATRIX_OPTIONS_VERSION 1
#define VRC_CAMERA_MATRIX_OPTIONS_INIT { VRC_CAMERA_MATRIX_OPTIONS_VERSION, 0, 0, 0 }

/** Fill *opts with defaults. VRC_EVERSION for a newer version.
 *  Threading: any thread. */
VRC_API vrc_result vrc_camera_matrix_options_init(vrc_camera_matrix_options *opts, uint32_t version);

/** A camera from the host's world-to-eye `view` and eye-to-clip
 *  `projection` matrices, column-major as OpenGL and GLM store them
 *  (element (row r, column c) at [4c + r]), for an image of width x
 *  height pixels. opts may be NULL.
 *
 *  The projection is perspective (its last row 0, 0, c, 0 with c != 0,
 *  e.g. glm::perspective, glm::frustum with any off-axis window, reversed
 *  or infinite far, left-handed with c = +1) or orthographic (last row 0,
 *  0, 0, d with d != 0, e.g. glm::ortho, off-centre too; taken to look
 *  along eye-space -z). The view is any invertible affine matrix.
 *
 *  Rays: pixel (px, py), row 0 at the top of the image, gets the ray
 *  through the unprojection of its centre: NDC x = 2 (px + 0.5) / width
 *  - 1, NDC y = 1 - 2 (py + 0.5) / height (negated with
 *  VRC_CAMERA_NDC_Y_DOWN). Perspective rays start at the eye (the view's
 *  inverse applied to the eye-space origin) and run through that point on
 *  the near plane; orthographic rays run from the near plane's point to
 *  the far plane's and start on the plane through the eye across the view
 *  direction. Directions have unit length; t is world distance.
 *  vrc_camera_view_matrix and vrc_camera_projection_matrix give the host's
 *  matrices back (near and far ignored); vrc_camera_eye the eye and view
 *  direction (lighting's headlight). Caches of such a camera are not saved
 *  to files (vrc_cache_save: VRC_EUNSUPPORTED).
 *
 *  Errors: VRC_EINVAL (NULL, non-finite values, a singular matrix, a
 *  projection neither perspective nor orthographic, the near and far
 *  planes at one depth), VRC_ELIMIT (a side above 16384 or below 1),
 *  VRC_ENOMEM. Threading: any thread. */
VRC_API vrc_result vrc_camera_from_matrices(vrc_camera **out, const double view[16], const double projection[16],
                                            int32_t width, int32_t height, const vrc_camera_matrix_options *opts);

/** 1 when the camera was made by vrc_camera_from_matrices (it has a depth
 *  buffer convention), else 0. Threading: any thread. */
VRC_API int vrc_camera_has_matrices(const vrc_camera *camera);

/* ---- depth conventions of depth images ----------------------------------- */

/** What the values of a depth image (in or out) are. */
typedef enum vrc_depth_convention {
    /** The host's depth buffer values for the camera's projection: (z + 1)
     *  / 2 for VRC_DEPTH_RANGE_NEGATIVE_ONE_TO_ONE, z for ZERO_TO_ONE,
     *  where z = clip.z / clip.w of the point. Needs a camera from
     *  vrc_camera_from_matrices. */
    VRC_DEPTH_BUFFER = 0,
    /** World distance along the pixel's ray from its origin (any camera). */
    VRC_DEPTH_DISTANCE = 1
} vrc_depth_convention;

/** Flags of a depth image. */
#define VRC_DEPTH_BOTTOM_UP 0x1u  /**< row 0 is the bottom of the image (glReadPixels) */
#define VRC_DEPTH_NO_HIT_SET 0x2u /**< depth out: write depth_no_hit where nothing is hit */

/* ---- a model matrix for the volume --------------------------------------- */

/** Place the volume in the host's world with a column-major 4x4 affine
 *  model matrix M: the volume's own index-to-world map G (its geometry:
 *  the default convention, or what vrc_volume_set_geometry or the file
 *  gave) becomes M * G. Each call replaces the model matrix of the call
 *  before (G stays); NULL or the identity removes it, and
 *  vrc_volume_set_geometry sets a new G without a model. Rigid motions,
 *  per-axis scales, mirrors and shears all work: sampling runs in index
 *  space and gradients go through the inverse transpose, and the step is
 *  in units of the smallest world length of a voxel step, so a scaled
 *  volume keeps its samples per voxel. vrc_volume_get_geometry and
 *  vrc_volume_center report the placed volume. Call it, as set_geometry,
 *  before a camera, cache or other thread uses the volume.
 *  Errors: VRC_EINVAL (NULL volume, non-finite values, a last row other
 *  than 0 0 0 1, a singular result, a volume held by a lazy cache).
 *  Threading: one thread. */
VRC_API vrc_result vrc_volume_set_model_matrix(vrc_volume *volume, const double model[16]);

/* ---- picking ------------------------------------------------------------- */

/** What vrc_cache_pick found on one pixel's ray. */
typedef struct vrc_pick {
    uint32_t version;     /**< set by the caller: VRC_PICK_VERSION */
    uint32_t hit;         /**< 1 if the ray's opacity reached the threshold */
    uint32_t sample;      /**< the index along the ray of that sample */
    uint32_t density;     /**< its quantized density level */
    double   distance;    /**< world distance of the sample from the ray's origin */
    double   world[3];    /**< the sample's world position */
    double   voxel_value; /**< the voxel value of its level (window[0] + level / (2^bits - 1) * span) */
} vrc_pick;

#define VRC_PICK_VERSION 1
#define VRC_PICK_INIT { VRC_PICK_VERSION, 0, 0, 0, 0.0, { 0.0, 0.0, 0.0 }, 0.0 }

/** The first sample of pixel (x, y)'s ray at which the opacity composited
 *  through `tf` (and opts' tf2 and mix, as vrc_composite) reaches
 *  opts->depth_threshold (0 = 0.5): the rule of depth out. pick->hit is 0
 *  when it never does (the other fields then 0). opts may be NULL.
 *  Errors: as vrc_composite, VRC_EINVAL for a pixel outside.
 *  Threading: as vrc_composite. */
VRC_API vrc_result vrc_cache_pick(const vrc_cache *cache, const vrc_tf *tf, int32_t x, int32_t y,
                                  const vrc_composite_options *opts, vrc_pick *pick);

/* ---- host buffers -------------------------------------------------------- */

/** Pixel formats of a host buffer. */
typedef enum vrc_buffer_format {
    VRC_BUFFER_RGBA8   = 1, /**< 4 bytes a pixel, value = round(255 * clamp(c, 0, 1)) */
    VRC_BUFFER_RGBA32F = 2  /**< 4 floats a pixel */
} vrc_buffer_format;

/** Flags of vrc_host_buffer. */
#define VRC_BUFFER_FLIP_Y 0x1u         /**< image row 0 goes to the buffer's last row (OpenGL textures) */
#define VRC_BUFFER_STRAIGHT_ALPHA 0x2u /**< rgb divided by alpha (0 where alpha is 0); default premultiplied */

/** A caller's pixel buffer. */
typedef struct vrc_host_buffer {
    uint32_t version;  /**< VRC_HOST_BUFFER_VERSION */
    uint32_t format;   /**< a vrc_buffer_format */
    uint32_t flags;    /**< VRC_BUFFER_* flags */
    int32_t  width;    /**< must equal the cache's */
    int32_t  height;   /**< must equal the cache's */
    uint32_t reserved; /**< 0 */
    size_t   stride;   /**< bytes from one row to the next; 0 = width * pixel bytes */
    void    *pixels;   /**< row 0 of the buffer; floats must be 4-byte aligned */
} vrc_host_buffer;

#define VRC_HOST_BUFFER_VERSION 1
#define VRC_HOST_BUFFER_INIT { VRC_HOST_BUFFER_VERSION, 0, 0, 0, 0, 0, 0, NULL }

/** Fill *buffer with defaults. VRC_EVERSION for a newer version.
 *  Threading: any thread. */
VRC_API vrc_result vrc_host_buffer_init(vrc_host_buffer *buffer, uint32_t version);

/** vrc_composite into the caller's buffer instead of a vrc_image: the same
 *  pixels (bit for bit in RGBA32F, premultiplied, not flipped), converted
 *  per row, with no image in between (each worker composites a row into a
 *  row of scratch and converts it). Only opts->rect is written (its rows
 *  flipped with VRC_BUFFER_FLIP_Y); depth out as vrc_composite.
 *  Errors: as vrc_composite; VRC_EINVAL for a bad buffer (NULL pixels,
 *  unknown format or flags, a stride below a row, misaligned floats),
 *  VRC_EMISMATCH for a size other than the cache's. Threading: as
 *  vrc_composite; the buffer's rect is written by this call alone. */
VRC_API vrc_result vrc_composite_to_buffer(const vrc_host_buffer *buffer, const vrc_cache *cache, const vrc_tf *tf,
                                           const vrc_composite_options *opts);

VRC_END_DECLS

#endif /* VRC_HOST_H */
