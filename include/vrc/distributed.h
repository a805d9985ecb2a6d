/* vrc/distributed.h - what a host needs to split one view over processes
 * or machines (bindings/python/vrc/distributed.py does it on Dask):
 *
 * - image tiles: a camera cropped to a rectangle of its pixels, so a build
 *   casts only that rectangle's rays (each tile's cache is its own);
 * - volume bricks: a volume made from a sub-array of a larger one, which
 *   knows where it sits in the whole, so its rays are the whole's rays cut
 *   to the brick's box and its samples equal the whole's, bit for bit;
 * - partial images: a brick's composite without early termination
 *   (vrc_composite_options.termination above 1) and each ray's entry
 *   distance into the brick (vrc_brick_entry);
 * - their merge: front to back in per-pixel order of entry distance
 *   (vrc_partials_merge). Bricks are convex and disjoint, so that order is
 *   exact.
 *
 * Since 0.2. */
#ifndef VRC_DISTRIBUTED_H
#define VRC_DISTRIBUTED_H

#include "common.h"
#include "volume.h"
#include "camera.h"
#include "cache.h"
#include "image.h"

VRC_BEGIN_DECLS

/* ---- image tiles ----------------------------------------------------------- */

/** A camera of rect's size (rect = x, y, width, height in pixels of
 *  `camera`, inside its image) whose pixel (x, y) has exactly the ray of
 *  camera's pixel (rect[0] + x, rect[1] + y), bit for bit. A cache built
 *  with it holds only those rays: its composite equals that rectangle of
 *  the whole view's composite. vrc_camera_projection_matrix of a crop is
 *  the whole view's; a crop of a crop is a crop of the original. A cache
 *  of a cropped camera cannot be saved (VRC_EUNSUPPORTED) yet.
 *  Errors: VRC_EINVAL (NULL, an empty rectangle or one outside the image),
 *  VRC_ENOMEM. Threading: any thread. */
VRC_API vrc_result vrc_camera_crop(vrc_camera **out, const vrc_camera *camera, const int32_t rect[4]);

/** 1 when the camera is a crop (then rect, if not NULL, gets its
 *  rectangle in the whole view and full its size), else 0.
 *  Threading: any thread. */
VRC_API int vrc_camera_crop_rect(const vrc_camera *camera, int32_t rect[4], int32_t full[2]);

/* ---- volume bricks ------------------------------------------------------- */

/** Where a volume sits in a larger one, and the box of the whole that is
 *  its brick. All in voxel indices of the whole. */
typedef struct vrc_volume_region {
    uint32_t version;       /**< VRC_VOLUME_REGION_VERSION */
    uint32_t flags;         /**< 0 */
    int32_t  whole_dims[3]; /**< the whole volume's dims */
    int32_t  offset[3];     /**< the whole's index of this volume's voxel (0, 0, 0) */
    /** The brick: along each axis a sample at whole index coordinate x
     *  belongs to it when box_lo <= x < box_hi, except that box_lo 0 has no
     *  lower bound and box_hi whole_dims - 1 no upper bound (the whole
     *  clamps there). Bricks whose boxes tile [0, whole_dims - 1] own every
     *  sample of every ray exactly once. This volume's voxels must cover
     *  the box plus one voxel each side (clipped to the whole):
     *  [max(box_lo - 1, 0), min(box_hi + 1, whole_dims - 1)], so that
     *  densities and gradients equal the whole's. */
    int32_t  box_lo[3];
    int32_t  box_hi[3];
} vrc_volume_region;

#define VRC_VOLUME_REGION_VERSION 1
#define VRC_VOLUME_REGION_INIT { VRC_VOLUME_REGION_VERSION, 0, { 0, 0, 0 }, { 0, 0, 0 }, { 0, 0, 0 }, { 0, 0, 0 } }

/** Fill *region with defaults (zeros but the version). VRC_EVERSION for a
 *  newer version. Threading: any thread. */
VRC_API vrc_result vrc_volume_region_init(vrc_volume_region *region, uint32_t version);

/** Make `volume` the brick `region` of a whole volume. Its geometry (the
 *  default convention, or vrc_volume_set_geometry before or after, which
 *  then places the whole: origin is the whole's voxel (0, 0, 0)) is the
 *  whole's, and so is its box for cameras (vrc_camera_orbit of the brick
 *  equals the whole's). Builds and direct renders of it cast the whole's
 *  rays and keep the samples in the box: the same sample indices (see
 *  vrc_cache_read_ray), densities, gradients and shading as the whole's;
 *  vrc_volume_sample gives the whole's density at points in the box.
 *  Give the brick the whole's window (a float volume's default window is
 *  its own data's range). Call it right after vrc_volume_create, before
 *  any camera, cache or thread uses the volume.
 *  Errors: VRC_EINVAL (NULL, a box or offset that does not fit, voxels
 *  that do not cover the box and its border, a volume held by a lazily
 *  shaded cache), VRC_EUNSUPPORTED (a volume with a model matrix),
 *  VRC_EVERSION. Threading: one thread. */
VRC_API vrc_result vrc_volume_set_region(vrc_volume *volume, const vrc_volume_region *region);

/** Per pixel of `camera` (rows of `stride` doubles; 0 = width), the world
 *  distance from the ray's origin of its first sample in the brick
 *  (t0 + k0 * dt, with the sampling of `opts` as vrc_cache_build uses
 *  them, jitter included; depth in is ignored), or +inf where no sample of the ray is in
 *  it. A volume without a region is one brick: its first sample. Along a
 *  ray the bricks' samples are disjoint runs, so sorting by this distance
 *  orders them exactly. Errors: VRC_EINVAL, VRC_EVERSION. Threading: any
 *  thread. */
VRC_API vrc_result vrc_brick_entry(double *entry, int32_t stride, const vrc_volume *brick,
                                   const vrc_camera *camera, const vrc_build_options *opts);

/* ---- merging partial images ---------------------------------------------- */

/** Composite n partial images (premultiplied RGBA, each of out's size, as
 *  vrc_composite writes with termination above 1 and no background) front
 *  to back into `out`, per pixel in increasing order of entries[i] (rows
 *  of out's width; +inf or NaN entries are skipped, ties go to the lower
 *  i): C += (1 - A) * c_i for each channel, alpha last. Then the pixel is
 *  C + (1 - A) * background (NULL = none). The result equals the whole
 *  volume's composite without early termination up to float
 *  re-association: bricks' sums are formed apart and then joined
 *  (README, "Scaling past one machine", states the bound measured).
 *  Pre-integrated classification pairs each sample with the one before,
 *  which at a brick's entry lies in the brick before: bricks' partials do
 *  not give the pre-integrated whole there (tiles do, bit for bit).
 *  Errors: VRC_EINVAL (NULL, n 0 or above 65536), VRC_EMISMATCH (a size
 *  differs), VRC_ENOMEM. Threading: any thread. */
VRC_API vrc_result vrc_partials_merge(vrc_image *out, const vrc_image *const *partials,
                                      const double *const *entries, size_t n, const float background[4]);

VRC_END_DECLS

#endif /* VRC_DISTRIBUTED_H */
