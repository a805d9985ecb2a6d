/* vrc/progressive.h - composites that follow an edit: a composite state
 * that recomposites only the rays a TF change touches, a coarse pass and
 * its refinement (or the coarse pass's rays alone, at the grid's size), and
 * a coarse cache of a new view.
 *
 * All are driven by the host: each call does its work on up to `threads`
 * workers and joins them before it returns, so no thread of vrc runs
 * between calls and a host's event loop decides what runs when. None
 * writes depth out: options with depth_out (vrc/host.h) are refused with
 * VRC_EUNSUPPORTED. */
#ifndef VRC_PROGRESSIVE_H
#define VRC_PROGRESSIVE_H

#include "common.h"
#include "cache.h"
#include "camera.h"
#include "composite.h"

VRC_BEGIN_DECLS

/** The last composite of a cache, kept to recomposite only what changes:
 *  the last TF's classification, the image it was written into and, per
 *  ray, the bins of the density levels its samples passed up to its
 *  termination (levels of skipped transparent segments included). */
typedef struct vrc_composite_state vrc_composite_state;

/** Make a state for composites of `cache` with `opts` (copied, its
 *  shading too; NULL = defaults). Its tf2 and pool, and the cache, must
 *  outlive the state. It takes 8 bytes a ray and 8 a segment of 16
 *  samples (the bins of a segment's samples, found once; up to 1 GiB,
 *  beyond which it takes them from the samples each time), and the resume
 *  records below. Errors: VRC_EINVAL, VRC_EVERSION, VRC_ENOMEM,
 *  VRC_EUNSUPPORTED (depth_out). Threading: any thread. */
VRC_API vrc_result vrc_composite_state_create(vrc_composite_state **out, const vrc_cache *cache,
                                              const vrc_composite_options *opts);

/** Composite `tf` into `image` (the cache's size). The first call, and
 *  any call with another image (or after the image's pixels were changed
 *  by anything else: call vrc_composite_state_reset), composites every ray
 *  of the rectangle; later calls recomposite only the rays whose levels up
 *  to their termination meet the levels whose classification changed, and
 *  keep the other pixels. In a drag (edits that keep changing the same
 *  levels), each ray resumes where it stood before its first sample in
 *  them, as recorded at the first of those edits (28 bytes a ray, kept
 *  until the state is freed; not with a second TF under VRC_MIX_POST, nor
 *  beyond 1 GiB of records: those recomposite whole rays).
 *  The image then equals vrc_composite's with the same arguments, bit for
 *  bit. *changed (may be NULL) gets the number of rays composited. Errors: as vrc_composite; after an error the next call
 *  composites every ray. Threading: one thread at a time per state. */
VRC_API vrc_result vrc_composite_state_update(vrc_composite_state *state, vrc_image *image, const vrc_tf *tf,
                                              uint64_t *changed);

/** The coarse pass of vrc_composite_coarse (every k-th ray each way of the
 *  state's rectangle, k = 2 .. 16, the other pixels filled from the nearest)
 *  for the frames of a drag: where `image` holds this state's last coarse
 *  pass at the same k, only the grid rays whose levels up to their
 *  termination meet the levels the new TF classifies differently are
 *  composited again (resuming as vrc_composite_state_update's do), and
 *  only their blocks are written; every other block already holds what the
 *  pass would write there (a ray with no sample, most of a sparse view,
 *  never changes). The first such call, or one after an update, a reset or
 *  at another k, makes the whole pass. The image then equals
 *  vrc_composite_coarse's with the state's options, bit for bit. The next
 *  vrc_composite_state_update composites every ray (the pixels off the
 *  grid are fills). *changed (may be NULL) gets the number of rays
 *  composited. Errors: as vrc_composite_state_update, VRC_EINVAL for k.
 *  Threading: one thread at a time per state. */
VRC_API vrc_result vrc_composite_state_update_coarse(vrc_composite_state *state, vrc_image *image,
                                                     const vrc_tf *tf, int32_t k, uint64_t *changed);

/** Forget the last image: the next update composites every ray.
 *  NULL: no-op. */
VRC_API void vrc_composite_state_reset(vrc_composite_state *state);

/** NULL: no-op. */
VRC_API void vrc_composite_state_free(vrc_composite_state *state);

/** Coarse pass: composite every k-th ray each way of the rectangle
 *  (columns x0, x0 + k, ..., rows likewise; k = 2 .. 16) and fill every
 *  other pixel of the rectangle from the nearest composited ray (the upper
 *  or left one on a tie); pixels outside the rectangle are left as they
 *  are. The composited pixels equal vrc_composite's. Each pixel is written
 *  once and none is read; with SSE2 the rows go out with streaming stores
 *  (no read of the image's lines first, and the image is not left in the
 *  CPU's caches). The fill still writes the whole rectangle: on the CT head
 *  at 512x512, k = 4, the pass costs about 0.15 to 0.16 of a full
 *  composite, the grid rays alone about 0.08 to 0.09 (a grid ray costs
 *  more than a ray of a full composite: its neighbours' samples are not
 *  read with it). A host that scales a small image up itself can take
 *  vrc_composite_coarse_grid; a drag's frames can go through a composite
 *  state (vrc_composite_state_update_coarse: only the grid rays an edit
 *  touches, and their blocks, are written again; 0.065 to 0.074 of a full
 *  composite for a dragged control point).
 *  Errors: as vrc_composite, VRC_EINVAL for k. Threading: as
 *  vrc_composite. */
VRC_API vrc_result vrc_composite_coarse(vrc_image *image, const vrc_cache *cache, const vrc_tf *tf, int32_t k,
                                        const vrc_composite_options *opts);

/** Refinement of a coarse pass with the same arguments: composite every
 *  ray the coarse pass left out, so the image equals vrc_composite's, bit
 *  for bit. Errors and threading: as vrc_composite_coarse. */
VRC_API vrc_result vrc_composite_refine(vrc_image *image, const vrc_cache *cache, const vrc_tf *tf, int32_t k,
                                        const vrc_composite_options *opts);

/** Coarse pass into an image of the grid's size, for a host that scales
 *  the first image up itself (a texture with nearest or linear filtering):
 *  pixel (i, j) of `grid` is the ray (x0 + i k, y0 + j k) of the options'
 *  rectangle (x0, y0, w, h; the whole image when w or h is 0), equal to
 *  vrc_composite's pixel there bit for bit, and `grid` must be
 *  ceil(w / k) x ceil(h / k) (k = 2 .. 16). It composites the rays
 *  vrc_composite_coarse does and writes 1/k^2 of its pixels. No full-size
 *  image is made: the full one follows with vrc_composite
 *  (vrc_composite_refine completes vrc_composite_coarse's image only).
 *  Errors: as vrc_composite, VRC_EINVAL for k, VRC_EMISMATCH for the
 *  grid's size. Threading: as vrc_composite. */
VRC_API vrc_result vrc_composite_coarse_grid(vrc_image *grid, const vrc_cache *cache, const vrc_tf *tf, int32_t k,
                                             const vrc_composite_options *opts);

/** A coarse cache of a new view, for a first image while the user moves
 *  the camera: the rays of `camera` at 1/k of its width and height
 *  (rounded up; k = 2 .. 16), built with `opts` (VRC_BUILD_LAZY_SHADING
 *  makes it cheaper still). Composite it with vrc_composite_coarse_view;
 *  the full cache follows with vrc_cache_build. Of a crop (a tile,
 *  vrc/distributed.h) whose offset is a multiple of k, it is that part of
 *  the whole view's coarse cache, ray for ray. With depth in (`opts`
 *  version 2 and later), the depth is the camera's, at its full size:
 *  each coarse ray is cut at the depth of the pixel its centre falls in
 *  (about the middle of its k x k block). Errors: as
 *  vrc_cache_build, VRC_EINVAL for k or a crop off the k grid.
 *  Threading: as vrc_cache_build. */
VRC_API vrc_result vrc_cache_build_coarse(vrc_cache **out, const vrc_volume *volume, const vrc_camera *camera,
                                          int32_t k, const vrc_build_options *opts);

/** Composite a coarse cache (vrc_cache_build_coarse with the same k) into
 *  `image` of the full view's size: each coarse ray fills its k x k block.
 *  opts' rect must be 0 (the whole image). Errors: as vrc_composite,
 *  VRC_EMISMATCH when the sizes do not fit k. Threading: as vrc_composite. */
VRC_API vrc_result vrc_composite_coarse_view(vrc_image *image, const vrc_cache *coarse, const vrc_tf *tf,
                                             int32_t k, const vrc_composite_options *opts);

VRC_END_DECLS

#endif /* VRC_PROGRESSIVE_H */
