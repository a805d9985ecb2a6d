/* vrc/cache.h - the ray-sample cache: build once per view. */
#ifndef VRC_CACHE_H
#define VRC_CACHE_H

#include "common.h"
#include "volume.h"
#include "camera.h"
#include "shading.h"

VRC_BEGIN_DECLS

/** The samples of every ray of one view: quantized densities and shading
 *  terms, uncoloured, with air left out. Opaque.
 *  Threading: immutable once built; may be read (composited) from many
 *  threads at once. */
typedef struct vrc_cache vrc_cache;

/** How the shading terms are stored per sample. */
typedef enum vrc_storage {
    VRC_STORAGE_DEFAULT         = 0, /**< PRESHADE */
    VRC_STORAGE_PRESHADE        = 1, /**< diffuse and specular terms, a byte each */
    VRC_STORAGE_REFLECTION_CUBE = 2, /**< a quantized normal: an index into a cube map */
    VRC_STORAGE_NONE            = 3  /**< densities only: emission-absorption */
} vrc_storage;

/** How the runs of samples are laid out. */
typedef enum vrc_encoding {
    VRC_ENCODING_DEFAULT = 0, /**< PLAIN */
    VRC_ENCODING_PLAIN   = 1, /**< fixed-width samples */
    VRC_ENCODING_PACKED  = 2  /**< compressed runs */
} vrc_encoding;

/** Flags of vrc_build_options. */
#define VRC_BUILD_LAZY_SHADING 0x1u /**< shade samples on first composite */
/** Jittered sampling (since 0.2): each ray's first sample moves from the
 *  box entry t0 to t0 + u * dt, u in [0, 1) a fixed hash of the pixel and
 *  jitter_seed (doc/sampling-contract.md section 3), the same for any
 *  thread count, tile or rectangle of the same camera. The cache keeps
 *  only the seed. vrc_render_direct takes the same flag and seed. */
#define VRC_BUILD_JITTER 0x2u

/** Progress of a long call: fraction in [0, 1]. Return non-zero to cancel;
 *  the call then fails with VRC_ECANCELLED. Called on the thread that made
 *  the call, never concurrently. */
typedef int (*vrc_progress_cb)(double fraction, void *payload);

/** Options of vrc_cache_build (and of vrc_render_direct's sampling). Zero
 *  fields take the defaults given; NULL options mean all defaults. */
typedef struct vrc_build_options {
    uint32_t version;        /**< VRC_BUILD_OPTIONS_VERSION */
    uint32_t flags;          /**< VRC_BUILD_* flags */
    uint32_t storage;        /**< a vrc_storage; 0 = PRESHADE */
    uint32_t encoding;       /**< a vrc_encoding; 0 = PLAIN */
    /** Distance between samples along a ray, in units of the volume's
     *  smallest spacing; 0 = 1 (one voxel). At least 1/64. */
    double   step;
    /** Densities at or below this (in [0, 1], after quantization) are air:
     *  not stored, and transparent whatever the TF says. It is quantized
     *  at the cache's depth, half up: levels at or below
     *  floor(air_threshold * (2^bits - 1) + 0.5) are air. 0 = only
     *  density 0 is air. */
    double   air_threshold;
    /** Bits of a quantized density: 8, 12 or 16 (2^bits levels; 12 and
     *  16 store 16 bits a sample). 0 = by the volume's voxel type: 8 for
     *  8-bit voxels; for wider integer voxels 12 when the window spans at
     *  most 4095 values (one level per voxel value), else 16; 16 for
     *  float voxels. A density d in [0, 1] becomes level
     *  (uint32_t)(d * (2^bits - 1) + 0.5f), rounding half up. */
    uint32_t density_bits;
    uint32_t cube_resolution;/**< REFLECTION_CUBE texels per cube edge, 2..128; 0 = 32 */
    int32_t  threads;        /**< worker threads; 0 = vrc_default_threads() (for the call
                              *   only, as vrc_composite_options.threads) */
    uint32_t reserved;       /**< 0 */
    /** Most bytes the cache may take; the build fails with VRC_ELIMIT past
     *  it. Before allocating, the build estimates the cache from a probe
     *  of up to 64 x 64 of its rays and refuses at once when the estimate
     *  exceeds this (the message gives both); during the build its
     *  growing buffers are counted against it too. 0 = 8 GiB. */
    uint64_t max_bytes;
    /** Light and material for PRESHADE (fixed at build); NULL = defaults. */
    const vrc_shading *shading;
    vrc_progress_cb progress; /**< may be NULL */
    void    *progress_payload;
    /* ---- version 2 (vrc/host.h: depth in) ---- */
    /** The host's depth per pixel, or NULL: each ray keeps only the samples
     *  at or in front of it (t <= the depth's distance), so nothing behind
     *  the host's opaque geometry is stored or composited. Values in
     *  depth_convention (a vrc_depth_convention); row 0 is the image's top
     *  unless depth_flags has VRC_DEPTH_BOTTOM_UP. A depth at or beyond
     *  the far plane (or +inf) leaves the ray whole; NaN is refused. */
    const float *depth;
    uint32_t depth_convention; /**< VRC_DEPTH_BUFFER (needs a matrix camera) or VRC_DEPTH_DISTANCE */
    uint32_t depth_flags;      /**< VRC_DEPTH_BOTTOM_UP */
    int32_t  depth_stride;     /**< floats from one row to the next; 0 = width */
    uint32_t reserved2;        /**< 0 */
    /* ---- version 3 (jittered sampling) ---- */
    uint32_t jitter_seed;      /**< with VRC_BUILD_JITTER: the hash's seed */
    uint32_t reserved3;        /**< 0 */
} vrc_build_options;

/** Version 1 is the same struct without the depth fields, version 2
 *  without the jitter seed; the library accepts all three. */
#define VRC_BUILD_OPTIONS_VERSION 3
#define VRC_BUILD_OPTIONS_INIT { VRC_BUILD_OPTIONS_VERSION, 0, 0, 0, 0.0, 0.0, 0, 0, 0, 0, 0, NULL, NULL, NULL, NULL, 0, 0, 0, 0, 0, 0 }

/** Fill *opts with defaults. VRC_EVERSION for a newer version.
 *  Threading: any thread. */
VRC_API vrc_result vrc_build_options_init(vrc_build_options *opts, uint32_t version);

/** The density_bits a build of `volume` uses when the option is 0 (see
 *  vrc_build_options.density_bits): 8, 12 or 16. NULL handle: 0.
 *  Threading: any thread. Since 0.2. */
VRC_API uint32_t vrc_volume_default_density_bits(const vrc_volume *volume);

/** Cast every ray of `camera` through `volume` once and keep each ray's
 *  non-air samples. Rays are clipped to the volume's box; the first sample
 *  of a ray lies where it enters the box and the others follow at `step`.
 *  Densities are trilinearly interpolated; the gradient is the trilinear
 *  interpolation of central differences at the voxels. The volume and
 *  camera are only read during the call, except with
 *  VRC_BUILD_LAZY_SHADING, where the cache keeps a reference to the volume.
 *  On Linux its arrays of 4 MiB or more are asked for in 2 MiB pages
 *  (transparent huge pages, madvise), which composites read faster; the
 *  environment variable VRC_SMALL_PAGES=1 keeps small pages. The same goes
 *  for images, composite states and a volume's voxels and kept data.
 *
 *  Errors: VRC_EINVAL (NULL, options out of range), VRC_EVERSION,
 *  VRC_EUNSUPPORTED (a storage, encoding or density_bits not in this
 *  build), VRC_ELIMIT (max_bytes), VRC_ENOMEM, VRC_ECANCELLED.
 *  Threading: any thread; uses opts->threads workers. */
VRC_API vrc_result vrc_cache_build(vrc_cache **out, const vrc_volume *volume,
                                   const vrc_camera *camera, const vrc_build_options *opts);

/** Release a cache (and its reference to a lazily shaded volume). NULL is
 *  fine. Threading: one thread, with no composite running on it. */
VRC_API void vrc_cache_free(vrc_cache *cache);

/** Image width / height of the cache in pixels. NULL handle: 0 (see
 *  vrc/errors.h). Threading: any thread. */
VRC_API int32_t vrc_cache_width(const vrc_cache *cache);
VRC_API int32_t vrc_cache_height(const vrc_cache *cache);

/** Figures about a cache. */
typedef struct vrc_cache_stats {
    uint32_t version;          /**< set by the caller: VRC_CACHE_STATS_VERSION */
    uint32_t storage;          /**< the vrc_storage used (never DEFAULT) */
    uint32_t encoding;         /**< the vrc_encoding used (never DEFAULT) */
    uint32_t flags;            /**< the VRC_BUILD_* flags used */
    int32_t  width, height;    /**< image size */
    uint32_t density_bits;     /**< 8, 12 or 16: levels 0 .. 2^bits - 1 */
    uint32_t cube_resolution;  /**< 0 unless REFLECTION_CUBE */
    uint64_t rays;             /**< width * height */
    uint64_t samples;          /**< stored (non-air) samples */
    uint64_t runs;             /**< runs of consecutive stored samples */
    uint64_t bytes;            /**< all memory the cache holds */
    double   bytes_per_sample; /**< bytes / samples (0 when empty) */
    double   step;             /**< step used, in units of the smallest spacing */
    double   build_ms;         /**< wall time of the build */
    /* ---- version 2 ---- */
    /** The voxel values of densities 0 and 1 (the built volume's window):
     *  level q stands for window[0] + q / (2^bits - 1) * (window[1] -
     *  window[0]). A cache loaded from a format 1 file, which did not
     *  record it, has [0, 0]: unknown (a TF in voxel values is refused on
     *  it with VRC_EMISMATCH; relative TFs work as before). */
    double   window[2];
} vrc_cache_stats;

/** Version 1 is the same struct without window; the library accepts both
 *  and fills only the fields of the version it is given. */
#define VRC_CACHE_STATS_VERSION 2
#define VRC_CACHE_STATS_INIT { VRC_CACHE_STATS_VERSION, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.0, 0.0, 0.0, { 0.0, 0.0 } }

/** Fill *stats (whose version the caller sets; older versions get their
 *  fields only). Errors: VRC_EINVAL, VRC_EVERSION. Threading: any thread. */
VRC_API vrc_result vrc_cache_get_stats(vrc_cache_stats *stats, const vrc_cache *cache);

/** Bytes of one sample's shading record: 2 for PRESHADE (diffuse, specular
 *  bytes: value / 255), 2 for REFLECTION_CUBE (a little-endian texel
 *  index), 0 for NONE. NULL handle: 0 (see vrc/errors.h).
 *  Threading: any thread. */
VRC_API uint32_t vrc_cache_record_bytes(const vrc_cache *cache);

/** Read the stored samples of the ray of pixel (x, y), front to back,
 *  decoded whatever the encoding: for each, its index along the ray (the
 *  sample at world distance index * step from where the ray enters the
 *  box, the step in world units; doc/sampling-contract.md, section 3),
 *  its quantized density and its shading record (record_bytes each; a
 *  lazily shaded cache shades them now). Any output pointer may be NULL.
 *  *count gets the ray's sample count even when capacity is too small.
 *  Densities are bytes: a cache of 12 or 16 density bits fails with
 *  VRC_EUNSUPPORTED when `density` is not NULL (read it with
 *  vrc_cache_read_ray16; with density NULL the call works at any depth).
 *  Errors: VRC_EINVAL (NULL cache or count, pixel outside), VRC_EBUFS
 *  (capacity < count), VRC_EUNSUPPORTED. Threading: as vrc_composite. */
VRC_API vrc_result vrc_cache_read_ray(const vrc_cache *cache, int32_t x, int32_t y, uint32_t *index,
                                      uint8_t *density, uint8_t *record, size_t capacity, size_t *count);

/** vrc_cache_read_ray for any density depth: the densities are levels
 *  0 .. 2^density_bits - 1 as uint16_t (an 8-bit cache gives 0..255).
 *  Errors: VRC_EINVAL, VRC_EBUFS. Threading: as vrc_composite. */
VRC_API vrc_result vrc_cache_read_ray16(const vrc_cache *cache, int32_t x, int32_t y, uint32_t *index,
                                        uint16_t *density, uint8_t *record, size_t capacity, size_t *count);

/* ---- jittered sampling (VRC_BUILD_JITTER; since 0.2) ---- */

/** The fraction u in [0, 1) of a step by which VRC_BUILD_JITTER moves the
 *  first sample of pixel (px, py)'s ray (pixel coordinates of the whole
 *  camera image, whatever tile or rectangle is built), for `seed`:
 *  splitmix64's finalizer of (px | py << 32) ^ (seed * 0x9E3779B97F4A7C15),
 *  top 53 bits / 2^53 (doc/sampling-contract.md, section 3). A host can
 *  place its own samples the same way. Threading: any thread. */
VRC_API double vrc_jitter_fraction(uint32_t seed, int32_t px, int32_t py);

/** The jitter seed a cache was built (or saved) with; 0 without
 *  VRC_BUILD_JITTER (vrc_cache_stats.flags tells which). NULL: 0.
 *  Threading: any thread. */
VRC_API uint32_t vrc_cache_jitter_seed(const vrc_cache *cache);

VRC_END_DECLS

#endif /* VRC_CACHE_H */
