/* vrc/tf.h - transfer functions: density -> colour and opacity. */
#ifndef VRC_TF_H
#define VRC_TF_H

#include "common.h"

VRC_BEGIN_DECLS

/** A transfer function: a table of RGBA entries evenly spaced over the
 *  density range [0, 1] (entry i is density i / (entries - 1)). Colours
 *  are straight (not premultiplied) in [0, 1]. Opacity is per unit length,
 *  the unit being one voxel of the volume's smallest spacing: a slab one
 *  voxel thick of an entry with opacity a lets 1 - a through. The library
 *  corrects opacity for the sampling step, so images do not darken or fade
 *  when the step changes.
 *
 *  A TF has a domain: where its table lies on the volume's values.
 *  - VRC_TF_DOMAIN_RELATIVE (what vrc_tf_create and vrc_tf_from_points
 *    make): the table spans the volume's window, entry 0 at density 0 and
 *    the last entry at density 1. A cache with 8 density bits looks
 *    density q up in entry round(q * (entries - 1) / 255); 256 entries map
 *    one to one.
 *  - VRC_TF_DOMAIN_VOXEL: the table spans voxel values range[0] ..
 *    range[1] (entry i at range[0] + i / (entries - 1) * (range[1] -
 *    range[0])), whatever the window: density level q, of voxel value v =
 *    window[0] + q / (levels - 1) * (window[1] - window[0]), looks up entry
 *    round(t * (entries - 1)) with t = (v - range[0]) / (range[1] -
 *    range[0]) clamped to [0, 1] (half up), so values outside the range
 *    take the end entries. This is how Slicer, ParaView (AbsoluteRange),
 *    Voreen (domain) and Inviwo (absolute) place their functions.
 *  Threading: immutable once created; may be read from many threads. */
typedef struct vrc_tf vrc_tf;

/** Most entries a table may have. */
#define VRC_TF_MAX_ENTRIES 65536

/** A table from `entries` RGBA quadruples (4 * entries floats, copied).
 *  Errors: VRC_EINVAL (NULL, entries < 2 or above VRC_TF_MAX_ENTRIES, a
 *  value outside [0, 1] or not finite), VRC_ENOMEM. Threading: any thread. */
VRC_API vrc_result vrc_tf_create(vrc_tf **out, const float *rgba, size_t entries);

/** A table from piecewise-linear control points, colour and opacity given
 *  separately as most editors do:
 *  - colour: n_color points of 4 floats (x, r, g, b);
 *  - opacity: n_opacity points of 2 floats (x, a);
 *  with x in [0, 1] and non-decreasing (equal x makes a step). Before the
 *  first point and after the last, the end values hold. n_color may be 0
 *  (white). n_opacity may be 0 (opaque everywhere). entries 0 means 256.
 *  Errors: VRC_EINVAL (NULL with a count, x out of order or range, values
 *  outside [0, 1]), VRC_ENOMEM. Threading: any thread. */
VRC_API vrc_result vrc_tf_from_points(vrc_tf **out, const float *color_xrgb, size_t n_color,
                                      const float *opacity_xa, size_t n_opacity,
                                      size_t entries);

/** Domains of a TF; see vrc_tf above. */
typedef enum vrc_tf_domain_kind {
    VRC_TF_DOMAIN_RELATIVE = 0,
    VRC_TF_DOMAIN_VOXEL    = 1
} vrc_tf_domain_kind;

/** The domain of `tf` (a vrc_tf_domain_kind). When `range` is not NULL it
 *  receives the voxel values of the first and last entries (VOXEL), or 0
 *  and 1 (RELATIVE: densities). NULL handle: 0, range [0, 0].
 *  Threading: any thread. Since 0.2. */
VRC_API uint32_t vrc_tf_domain(const vrc_tf *tf, double range[2]);

/** A new TF with the table of `tf` and another domain (a TF is immutable,
 *  so this copies it): VRC_TF_DOMAIN_VOXEL spans voxel values range[0] ..
 *  range[1] (range[1] < range[0] flips it); VRC_TF_DOMAIN_RELATIVE spans
 *  the volume's window (range is ignored and may be NULL).
 *  Errors: VRC_EINVAL (NULL, unknown domain, an empty or non-finite
 *  range), VRC_ENOMEM. Threading: any thread. Since 0.2. */
VRC_API vrc_result vrc_tf_with_domain(vrc_tf **out, const vrc_tf *tf, uint32_t domain, const double range[2]);

/** Release a transfer function. NULL is fine. Threading: one per handle. */
VRC_API void vrc_tf_free(vrc_tf *tf);

/** Number of entries. NULL handle: 0 (see vrc/errors.h). Threading: any
 *  thread. */
VRC_API size_t vrc_tf_entries(const vrc_tf *tf);

/** Borrowed pointer to 4 * entries floats (straight RGBA, opacity per
 *  unit length), valid while the TF lives. NULL handle: NULL.
 *  Threading: any thread. */
VRC_API const float *vrc_tf_table(const vrc_tf *tf);

/** Entry `index` with its opacity corrected for a step of `step` units:
 *  a' = 1 - (1 - a)^step, colour unchanged. Writes straight RGBA.
 *  Errors: VRC_EINVAL (index out of range, step <= 0 or not finite).
 *  Threading: any thread. */
VRC_API vrc_result vrc_tf_lookup(const vrc_tf *tf, size_t index, double step, float rgba[4]);

VRC_END_DECLS

#endif /* VRC_TF_H */
