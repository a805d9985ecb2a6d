/* vrc/composite.h - colour a cache through a TF, and the direct raycaster. */
#ifndef VRC_COMPOSITE_H
#define VRC_COMPOSITE_H

#include "common.h"
#include "cache.h"
#include "tf.h"
#include "image.h"
#include "thread_pool.h"

VRC_BEGIN_DECLS

/** How a second transfer function (tf2) combines with the first. */
typedef enum vrc_mix {
    VRC_MIX_NONE         = 0, /**< tf2 unused */
    VRC_MIX_POST         = 1, /**< two images, blended: (1-w) * A + w * B */
    VRC_MIX_INTERMIX_SUM = 2, /**< per sample: opacity-weighted colour, summed opacity (clamped) */
    VRC_MIX_INTERMIX_MAX = 3  /**< per sample: the classification with the larger opacity */
} vrc_mix;

/** vrc_composite_options.flags: pre-integrated classification (since
 *  0.2). Each stored sample is composited as the segment from the sample
 *  one step in front of it, classified by the TF integrated along the
 *  density's straight line between the two (doc/sampling-contract.md
 *  section 9: the pairs of a ray, the air side of a run's first sample,
 *  the shading used). Removes the wood-grain rings of hard edges at one
 *  sample per voxel. One TF only (no mix, no tf2), no depth out, not in a
 *  composite state, the progressive paths, the read counts or the deep EXR
 *  export: VRC_EUNSUPPORTED there.
 *  vrc_render_direct takes the same flag and gives the same pixels. */
#define VRC_COMPOSITE_PRE_INTEGRATED 0x1u

/** Options of vrc_composite and vrc_render_direct. Zero fields take the
 *  defaults given; NULL options mean all defaults. */
typedef struct vrc_composite_options {
    uint32_t version;       /**< VRC_COMPOSITE_OPTIONS_VERSION */
    uint32_t flags;         /**< VRC_COMPOSITE_* flags (VRC_COMPOSITE_PRE_INTEGRATED) */
    /** Early ray termination: stop a ray once its opacity reaches this,
     *  in (0, 1]. 0 = 0.99. Above 1: never; a brick's partial
     *  image is composited so (vrc/distributed.h). */
    double   termination;
    /** Premultiplied RGBA composited behind each ray; zero = none. */
    float    background[4];
    int32_t  threads;       /**< worker threads; 0 = vrc_default_threads() (with a pool:
                             *   the pool's). Without a pool they live for
                             *   the call only; on Linux (glibc) they start off
                             *   the caller's CPU, within its affinity. */
    /** Only this rectangle (x, y, width, height) of the image is written;
     *  width or height 0 = the whole image. Composites of disjoint
     *  rectangles may run on one image from different threads. */
    int32_t  rect[4];
    uint32_t mix;           /**< a vrc_mix; needs tf2 */
    const vrc_tf *tf2;      /**< the second TF, or NULL */
    float    mix_weight;    /**< VRC_MIX_POST: weight of tf2's image; 0 = 0.5 */
    uint32_t reserved;      /**< 0 */
    /** REFLECTION_CUBE: the light and material to shade with; NULL = the
     *  build's. Ignored by other storage kinds (their shading is fixed at
     *  build). */
    const vrc_shading *shading;
    /* ---- version 2 (vrc/host.h: depth out) ---- */
    /** If not NULL, per pixel of the rect the depth where the ray's
     *  opacity (through tf, intermixed with tf2; VRC_MIX_POST: tf's alone)
     *  first reaches depth_threshold, linearly interpolated in opacity
     *  between that sample and one step before it; where it never does,
     *  the no-hit value: depth_no_hit with VRC_DEPTH_NO_HIT_SET, else the
     *  far plane's depth (VRC_DEPTH_BUFFER) or +inf (VRC_DEPTH_DISTANCE).
     *  Not from the progressive paths (vrc/progressive.h: VRC_EUNSUPPORTED). */
    float   *depth_out;
    uint32_t depth_convention; /**< a vrc_depth_convention */
    uint32_t depth_flags;      /**< VRC_DEPTH_BOTTOM_UP, VRC_DEPTH_NO_HIT_SET */
    int32_t  depth_stride;     /**< floats from one row to the next; 0 = width */
    float    depth_threshold;  /**< in (0, termination]; 0 = 0.5 */
    double   depth_no_hit;     /**< with VRC_DEPTH_NO_HIT_SET */
    /* ---- version 3 (vrc/thread_pool.h) ---- */
    /** If not NULL, the call runs on this pool's threads, which the host
     *  keeps between calls, instead of starting and joining its own:
     *  threads 0 = the pool's count, and at most the pool's count are
     *  used. Where the pool serves another call at that moment, this one
     *  starts threads of its own. The pool must outlive the call. */
    vrc_thread_pool *pool;
} vrc_composite_options;

/** Version 1 is the same struct without the depth fields, version 2
 *  without the pool; the library accepts all three. */
#define VRC_COMPOSITE_OPTIONS_VERSION 3
#define VRC_COMPOSITE_OPTIONS_INIT { VRC_COMPOSITE_OPTIONS_VERSION, 0, 0.0, { 0.0f, 0.0f, 0.0f, 0.0f }, 0, { 0, 0, 0, 0 }, 0, NULL, 0.0f, 0, NULL, NULL, 0, 0, 0, 0.0f, 0.0, NULL }

/** Fill *opts with defaults. VRC_EVERSION for a newer version.
 *  Threading: any thread. */
VRC_API vrc_result vrc_composite_options_init(vrc_composite_options *opts, uint32_t version);

/** Colour every stored sample through `tf` (opacity corrected for the
 *  cache's step), apply its stored shading and composite front to back,
 *  stopping each ray at the termination opacity. Writes premultiplied RGBA
 *  into `image`, which must have the cache's size. The result is the same
 *  bit for bit whatever the thread count or tiling.
 *
 *  Errors: VRC_EINVAL (NULL, bad rect or options), VRC_EVERSION,
 *  VRC_EMISMATCH (image size differs from the cache's), VRC_ENOMEM.
 *  Threading: many threads may composite one cache at once. */
VRC_API vrc_result vrc_composite(vrc_image *image, const vrc_cache *cache, const vrc_tf *tf,
                                 const vrc_composite_options *opts);

/** The inner loop vrc_composite takes in this process (since 0.2): "avx2"
 *  (x86-64 CPUs with AVX2 and BMI2: the SSE2 loop built for them, the same
 *  operations in the VEX encoding, PACKED's fields unpacked by BMI2's
 *  pdep), "sse2" (other x86-64 CPUs: each
 *  sample's colour in one SSE2 register; or with the environment variable
 *  VRC_NO_AVX2 set), or "scalar" when the library was built without SSE2,
 *  or VRC_SCALAR is set (either variable to anything but "" or "0"; read
 *  at every composite call). All give the same bits, lane for lane the same
 *  arithmetic; the other loops are there to check that, and to measure what
 *  each buys. The loops of gradient opacity, 2D TFs, pre-integration at 12
 *  and 16 density bits and VRC_MIX_POST are scalar either way
 *  (pre-integration at 8 bits takes the SSE2 step).
 *  Returns a static string.
 *  Threading: any thread. */
VRC_API const char *vrc_composite_path(void);

/** The workers a `threads` of 0 stands for in vrc_composite_options and
 *  vrc_build_options (since 0.2): the CPUs the calling thread may run on
 *  (its affinity, on Linux), else the CPUs online; 1 to 256. */
VRC_API int32_t vrc_default_threads(void);

/** Count the stored samples a composite with these arguments reads: each
 *  ray's prefix up to early termination (for benchmarks: the bytes a frame
 *  streams). Writes nothing else. Errors: as vrc_composite.
 *  Threading: as vrc_composite. */
VRC_API vrc_result vrc_composite_count_samples(uint64_t *samples, const vrc_cache *cache,
                                               const vrc_tf *tf, const vrc_composite_options *opts);

/** Count the bytes a composite with these arguments reads from the
 *  cache (for benchmarks: what a frame streams): per ray its offsets, the
 *  range of every segment it examines, the densities of the samples it
 *  visits in the segments it does not skip (PACKED: each such segment's
 *  whole stream), and the shading record of each sample it composites (not
 *  those of transparent or skipped samples, nor any after termination).
 *  Tables built per composite (TF, reflection cube) are not counted.
 *  Writes nothing else. Errors: as vrc_composite. Threading: as
 *  vrc_composite. */
VRC_API vrc_result vrc_composite_count_bytes(uint64_t *bytes, const vrc_cache *cache, const vrc_tf *tf,
                                             const vrc_composite_options *opts);

/** Bytes a composite reads per stored sample it visits (density plus the
 *  store's terms), and per ray (offsets); either pointer may be NULL.
 *  NULL handle: both 0 (see vrc/errors.h). Threading: any thread. */
VRC_API void vrc_cache_stream_bytes(const vrc_cache *cache, double *per_sample, double *per_ray);

/** The baseline raycaster: the same rays, samples, quantization and
 *  shading as vrc_cache_build with `build_opts`, composited as
 *  vrc_composite with `opts`, but with no cache: every call interpolates
 *  and shades again. vrc_composite(build(volume)) equals this image. The
 *  build options' depth (depth in) and the composite options' depth_out
 *  (depth out) act as they do for the cache (vrc/host.h).
 *  Errors: as vrc_cache_build and vrc_composite.
 *  Threading: any thread. */
VRC_API vrc_result vrc_render_direct(vrc_image *image, const vrc_volume *volume,
                                     const vrc_camera *camera, const vrc_tf *tf,
                                     const vrc_build_options *build_opts,
                                     const vrc_composite_options *opts);

VRC_END_DECLS

#endif /* VRC_COMPOSITE_H */
