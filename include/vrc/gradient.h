/* vrc/gradient.h - gradient magnitude in the cache, gradient-magnitude
 * opacity and 2D transfer functions (density x gradient magnitude).
 *
 * Gradient magnitude is the length of the world-space gradient of the
 * windowed density (density 0..1 per unit of world length, e.g. per mm),
 * the gradient being the one shading uses (doc/sampling-contract.md). A
 * cache built with VRC_BUILD_GRADIENT_MAGNITUDE stores it, quantized to a
 * byte per sample, linearly over [0, gmax]:
 *     code = 0 if m <= 0; 255 if m * (255 / gmax) >= 255;
 *            else (uint8_t)(m * (255 / gmax) + 0.5)       (float arithmetic)
 * and code c stands for the magnitude c * gmax / 255. gmax is the largest
 * gradient magnitude at the volume's voxels (an interpolated gradient is
 * never longer than its corners'), vrc_volume_gradient_max; the cache
 * keeps it (vrc_cache_gradient_max). In the units of a voxel-domain TF
 * (voxel values per world unit, as VTK and Slicer have them) a magnitude
 * is m * |window[1] - window[0]|.
 *
 * Classification with gradient opacity (VTK's SetGradientOpacity, the
 * second function of a Slicer .vp): the scalar TF's entry, its opacity
 * already corrected for the step, premultiplied, is multiplied (all four
 * components, in float) by the gradient opacity of the sample's code:
 *     e = lut[q] * gop[code]          (then composited as any sample)
 * so the step correction applies to the scalar opacity only, as in VTK.
 * A 2D TF looks up its own table, corrected for the step per bin. Both
 * paths, vrc_composite and vrc_render_direct, do exactly this. */
#ifndef VRC_GRADIENT_H
#define VRC_GRADIENT_H

#include "common.h"
#include "cache.h"
#include "composite.h"
#include "image.h"
#include "tf.h"

VRC_BEGIN_DECLS

/** Flag of vrc_build_options: store each sample's gradient magnitude (one
 *  byte a sample more, in every storage and encoding; computed at build
 *  also with VRC_BUILD_LAZY_SHADING, so classification never needs the
 *  volume). Since 0.2. */
#define VRC_BUILD_GRADIENT_MAGNITUDE 0x10u

/** The gmax a build of `volume` quantizes with (see the top): the largest
 *  world-space gradient magnitude at its voxels, in density per world
 *  unit (0 for a constant volume), or the one set with
 *  vrc_volume_set_gradient_max. Computed once and kept by the volume
 *  (again after its geometry changes). For a brick (vrc_volume_set_region)
 *  it is the largest over the voxels of its box, with their whole-volume
 *  neighbours: the whole's gmax is the largest of its bricks'.
 *  Errors: VRC_EINVAL (NULL). Threading: any thread. Since 0.2. */
VRC_API vrc_result vrc_volume_gradient_max(const vrc_volume *volume, double *gmax);

/** Set the gmax builds of `volume` quantize with, in place of its own.
 *  A brick (vrc_volume_set_region) needs it: its own maximum, over its
 *  box, is in general below the whole volume's, so a brick built
 *  with VRC_BUILD_GRADIENT_MAGNITUDE is refused (VRC_EUNSUPPORTED) until
 *  the host sets the whole's gmax here (the largest of the bricks'
 *  vrc_volume_gradient_max); its codes then equal the whole's. gmax must
 *  be finite and >= 0; it stays when the geometry changes.
 *  Errors: VRC_EINVAL (NULL, gmax < 0 or not finite).
 *  Threading: not while a build or render of the volume runs. Since 0.2. */
VRC_API vrc_result vrc_volume_set_gradient_max(vrc_volume *volume, double gmax);

/** The gmax of a cache built (or loaded) with gradient magnitudes.
 *  Errors: VRC_EINVAL (NULL), VRC_EMISMATCH (the cache has none).
 *  Threading: any thread. Since 0.2. */
VRC_API vrc_result vrc_cache_gradient_max(const vrc_cache *cache, double *gmax);

/** vrc_cache_read_ray16 with the gradient-magnitude codes too: gmag (may
 *  be NULL) receives one byte per sample. index, density, record may be
 *  NULL as there. Errors: those of vrc_cache_read_ray16, and
 *  VRC_EMISMATCH when gmag is given and the cache has no magnitudes.
 *  Threading: any thread. Since 0.2. */
VRC_API vrc_result vrc_cache_read_ray_gm(const vrc_cache *cache, int32_t x, int32_t y, uint32_t *index,
                                         uint16_t *density, uint8_t *record, uint8_t *gmag, size_t capacity,
                                         size_t *count);

/* ---- gradient-magnitude opacity ------------------------------------------ */

/** Most points of a gradient opacity function. */
#define VRC_GRADIENT_OPACITY_MAX_POINTS 4096

/** A copy of `tf` with a gradient opacity function: n points (x, a), x the
 *  gradient magnitude in the TF's units per world unit (voxel values per
 *  world unit for a VOXEL-domain TF, density per world unit for a
 *  RELATIVE one), non-decreasing, >= 0 and finite; a in [0, 1]; linear
 *  between points, end values held outside. n = 0 removes the function,
 *  and so does one whose opacities are all 1 (it changes nothing; Slicer
 *  files mostly carry such a "4 0 1 255 1"), so that TF composites on any
 *  cache.
 *  vrc_composite and vrc_render_direct apply it (the cache must have been
 *  built with VRC_BUILD_GRADIENT_MAGNITUDE, else VRC_EMISMATCH); the other
 *  composite paths (VRC_MIX_*, depth out, composite states, progressive
 *  passes) refuse such a TF with VRC_EUNSUPPORTED.
 *  Errors: VRC_EINVAL (NULL, points out of order or range, too many),
 *  VRC_ENOMEM. Threading: any thread. Since 0.2. */
VRC_API vrc_result vrc_tf_with_gradient_opacity(vrc_tf **out, const vrc_tf *tf, const float *points_xa, size_t n);

/** The gradient opacity points of `tf` (borrowed, 2 floats a point) and
 *  their count; 0 and NULL when it has none. Threading: any thread.
 *  Since 0.2. */
VRC_API size_t vrc_tf_gradient_opacity(const vrc_tf *tf, const float **points_xa);

/* ---- 2D transfer functions ------------------------------------------------ */

/** An RGBA table over (density, gradient magnitude), built from widgets
 *  in the manner of Kniss et al. Immutable; any thread may read it. */
typedef struct vrc_tf2d vrc_tf2d;

/** Kinds of widget. */
typedef enum vrc_tf2d_widget_kind {
    /** density in [a, b] and magnitude in [lo, hi] */
    VRC_TF2D_RECTANGLE = 1,
    /** Kniss's boundary triangle: apex at density a and magnitude 0,
     *  half-width b (in density) at magnitude hi, so at magnitude m it
     *  covers |d - a| <= b * m / hi; cut to magnitudes [lo, hi] */
    VRC_TF2D_TRIANGLE = 2
} vrc_tf2d_widget_kind;

/** One widget. Its opacity is rgba[3] times a profile in [0, 1]: 1 in
 *  the widget's core, falling linearly to 0 over the outer `falloff`
 *  fraction of its half-width (0: hard edges, 1: a tent). A rectangle
 *  multiplies the profiles of both axes; a triangle has the profile
 *  across its width at each magnitude (half-width b * m / hi) and is cut
 *  hard to magnitudes [lo, hi]. */
typedef struct vrc_tf2d_widget {
    uint32_t kind;          /**< a vrc_tf2d_widget_kind */
    uint32_t reserved;      /**< 0 */
    double density[2];      /**< rectangle: a, b (a < b); triangle: apex a, half-width b > 0 */
    double magnitude[2];    /**< lo, hi: 0 <= lo < hi */
    float rgba[4];          /**< straight colour, opacity per unit length, in [0, 1] */
    float falloff;          /**< in [0, 1] */
    float reserved2;        /**< 0 */
} vrc_tf2d_widget;

/** Where the table lies. */
typedef struct vrc_tf2d_axes {
    uint32_t domain;        /**< VRC_TF_DOMAIN_RELATIVE or VRC_TF_DOMAIN_VOXEL, as a vrc_tf */
    uint32_t density_bins;  /**< 2..4096; 0 = 256 */
    uint32_t magnitude_bins;/**< 2..256; 0 = 64 */
    uint32_t reserved;      /**< 0 */
    /** VOXEL: the voxel values the table spans (bin i at range[0] + i /
     *  (bins - 1) * (range[1] - range[0])), not empty. RELATIVE: the table
     *  spans the window (densities 0..1) and this must be [0, 0] or [0, 1]. */
    double density_range[2];
    /** The magnitude of the last magnitude bin (bin j at j / (bins - 1) *
     *  magnitude_max), in the domain's units per world unit; > 0 */
    double magnitude_max;
} vrc_tf2d_axes;

/** Most widgets of a 2D TF. */
#define VRC_TF2D_MAX_WIDGETS 64

/** A 2D TF from widgets. Each bin samples the widgets at its (density,
 *  magnitude); overlapping widgets add their opacities (clamped to 1) and
 *  average their colours weighted by opacity.
 *  Errors: VRC_EINVAL (NULL, a widget or axis out of range, more than
 *  VRC_TF2D_MAX_WIDGETS), VRC_ENOMEM. Threading: any thread. Since 0.2. */
VRC_API vrc_result vrc_tf2d_from_widgets(vrc_tf2d **out, const vrc_tf2d_axes *axes,
                                          const vrc_tf2d_widget *widgets, size_t n);

/** Parse vrc's 2D TF JSON (doc/tf-formats.md), len bytes (need not end in
 *  NUL); vrc_tf2d_load reads a file (at most 16 MiB).
 *  Errors: VRC_EFORMAT (malformed, naming the key), VRC_EVERSION (a newer
 *  "vrc_tf2d"), VRC_EINVAL (values out of range), VRC_ELIMIT, VRC_EIO,
 *  VRC_EUNSUPPORTED (a build without cJSON), VRC_ENOMEM.
 *  Threading: any thread. Since 0.2. */
VRC_API vrc_result vrc_tf2d_parse(vrc_tf2d **out, const char *text, size_t len);
VRC_API vrc_result vrc_tf2d_load(vrc_tf2d **out, const char *path);

/** Release a 2D TF. NULL is fine. */
VRC_API void vrc_tf2d_free(vrc_tf2d *tf);

/** The table: density_bins * magnitude_bins RGBA quadruples (straight,
 *  opacity per unit length), density bin i and magnitude bin j at
 *  4 * (i * magnitude_bins + j); *axes (may be NULL) gets the axes with
 *  defaults filled in. NULL handle: NULL, *axes zeros.
 *  Threading: any thread. */
VRC_API const float *vrc_tf2d_table(const vrc_tf2d *tf, vrc_tf2d_axes *axes);

/** vrc_composite with a 2D TF: each sample looks up the bin of its
 *  density level (its voxel value placed in the density range, half up,
 *  clamped, as a 1D TF) and of its magnitude code (magnitude / max *
 *  (bins - 1), half up, clamped). The cache must have gradient magnitudes
 *  (VRC_EMISMATCH). opts->mix must be VRC_MIX_NONE and there is no depth
 *  out (VRC_EUNSUPPORTED). Errors otherwise as vrc_composite.
 *  Threading: as vrc_composite. Since 0.2. */
VRC_API vrc_result vrc_composite_tf2d(vrc_image *image, const vrc_cache *cache, const vrc_tf2d *tf,
                                      const vrc_composite_options *opts);

/** vrc_render_direct with a 2D TF: the same image as vrc_composite_tf2d
 *  of a cache built with build_opts (which must have
 *  VRC_BUILD_GRADIENT_MAGNITUDE), bit for bit. Since 0.2. */
VRC_API vrc_result vrc_render_direct_tf2d(vrc_image *image, const vrc_volume *volume, const vrc_camera *camera,
                                          const vrc_tf2d *tf, const vrc_build_options *build_opts,
                                          const vrc_composite_options *opts);

VRC_END_DECLS

#endif /* VRC_GRADIENT_H */
