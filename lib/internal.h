/* lib/internal.h - declarations shared inside libvrc; never installed. */
#ifndef VRC_INTERNAL_H
#define VRC_INTERNAL_H

#include "vrc.h"

#include <pthread.h>
#include <stdarg.h>

#if defined(__GNUC__)
#  define VRC__PRINTF(f, a) __attribute__((format(printf, f, a)))
/* for the few helpers of the hot loops that must fold into them */
#  define VRC__ALWAYS_INLINE inline __attribute__((always_inline))
#  define VRC__ALIGN16 __attribute__((aligned(16)))
/* for a loop that must get registers of its own, out of a big function */
#  define VRC__NOINLINE __attribute__((noinline))
#else
#  define VRC__NOINLINE
#  define VRC__PRINTF(f, a)
#  define VRC__ALWAYS_INLINE inline
#  define VRC__ALIGN16
#endif

/* ---- errors.c ------------------------------------------------------------ */

/* Record `rc` and a printf-style message as this thread's last error and
 * return rc, so failures read `return vrc__error(VRC_EINVAL, "...")`. */
vrc_result vrc__error(vrc_result rc, const char *fmt, ...) VRC__PRINTF(2, 3);
/* An options struct's version: VRC_EINVAL for 0, VRC_EVERSION when newer
 * than `current`; the message names `what` (options.c). */
vrc_result vrc__check_version(uint32_t version, uint32_t current, const char *what);
/* Per-thread texts of VRC__MESSAGE_MAX bytes: slot 0 the last error, slot 1
 * the last volume load's warnings (volume_read.c). NULL if none exists and
 * create is 0, or when out of memory. */
#define VRC__MESSAGE_MAX 1024
char *vrc__thread_text(int slot, int create);
/* Mark the calling thread's last call as successful. */
void vrc__clear_error(void);
/* The same for a NULL argument: names it in the message. */
#define VRC__CHECK_ARG(cond, name)                                               \
    do {                                                                          \
        if (!(cond)) return vrc__error(VRC_EINVAL, "%s: invalid argument '%s'", \
                                       __func__, name);                          \
    } while (0)

/* ---- util.c -------------------------------------------------------------- */

/* Allocation with size-overflow checks; NULL on failure (no error set). */
void *vrc__malloc(size_t size);
void *vrc__calloc(size_t count, size_t size);
void *vrc__malloc_array(size_t count, size_t size);
void *vrc__realloc_array(void *ptr, size_t count, size_t size);
/* The same for the big arrays a composite reads at scattered places (a
 * cache's densities, records and stream; an image's pixels): from
 * VRC__BIG_BYTES up, aligned to 2 MiB and, on Linux, asked for in 2 MiB
 * pages (madvise), so that its reads miss the TLB less. Freed by free(). */
#define VRC__BIG_BYTES ((size_t)4 << 20)
void *vrc__malloc_big(size_t count, size_t size);
void *vrc__calloc_big(size_t count, size_t size);
/* a * b (or a + b) into *out and 1, or 0 on overflow (*out unchanged).
 * Every size or offset computed from input goes through these. */
int vrc__mul_size(size_t a, size_t b, size_t *out);
int vrc__add_size(size_t a, size_t b, size_t *out);
int vrc__mul_u64(uint64_t a, uint64_t b, uint64_t *out);
int vrc__add_u64(uint64_t a, uint64_t b, uint64_t *out);
/* 1 when the environment variable `name` is set to a value other than ""
 * or "0" (VRC_SCALAR, VRC_SMALL_PAGES). */
int vrc__env_flag(const char *name);
/* Wall-clock milliseconds from an arbitrary origin. */
double vrc__now_ms(void);
/* Cores available, at least 1. */
int vrc__cpu_count(void);
/* requested > 0 ? requested (capped at 256) : cores. */
int vrc__resolve_threads(int32_t requested);

/* ---- threads.c ----------------------------------------------------------- */

/* A task of a parallel loop: task index in [0, n_tasks), worker index in
 * [0, workers). Returns 0, or a vrc_result to stop the loop. */
typedef vrc_result (*vrc__task_fn)(void *ctx, size_t task, int worker);

/* Run fn for every task on `workers` threads (the calling thread is one of
 * them). Tasks are claimed in increasing order. progress, if given, is
 * called on the calling thread, never concurrently, with the fraction of
 * tasks done; a non-zero return cancels (VRC_ECANCELLED). The first
 * failing task's result is returned. */
vrc_result vrc__parallel_for(int workers, size_t n_tasks, vrc__task_fn fn, void *ctx,
                             vrc_progress_cb progress, void *payload);
/* The same on a host's pool (NULL: threads started for the call); a
 * pool's threads count as `workers` up to its size. */
vrc_result vrc__parallel_for_on(vrc_thread_pool *pool, int workers, size_t n_tasks, vrc__task_fn fn,
                                void *ctx, vrc_progress_cb progress, void *payload);

/* thread_pool.c: run work(arg, 0) on the calling thread and work(arg, i)
 * on up to `helpers` of the pool's workers (i = 1, 2, ...), returning once
 * every worker that took it is done. 0, with nothing run, when the pool
 * serves another call. */
int vrc__pool_run(vrc_thread_pool *pool, int helpers, void (*work)(void *arg, int index), void *arg);

/* threads.c: into *set (a cpu_set_t) the CPUs a worker of the calling
 * thread may run on, its affinity less `cpu` (where it runs; sched_getcpu)
 * when it has another: 1, or 0 with cpu kept (the set is then its whole
 * affinity). -1 where unknown (not glibc, an error): *set unwritten. */
int vrc__cpus_off_caller(int cpu, void *set);

/* ---- volume.c ------------------------------------------------------------ */

struct vrc_volume {
    int refcount;            /* atomic: the user's handle plus lazy caches */
    uint32_t type;
    int32_t dims[3];
    double spacing[3];
    double window[2];
    double min_spacing;
    const void *voxels;
    void *owned;             /* the copy, unless borrowed */
    float *lut;              /* u8/u16: voxel value -> density */
    float f32_lo, f32_scale; /* f32: density = clamp((v - lo) * scale) */
    size_t stride_y, stride_z;
    /* Where the voxels lie (vrc_volume_set_geometry). The index point of a
     * world point x is inv * (x - center) + (dims - 1) / 2. When the
     * matrix is diagonal (the default, flips included), axis_scale holds
     * its diagonal and the per-axis arithmetic of the default convention
     * is used, so volumes without orientation sample exactly as before. */
    uint32_t space;
    int oriented;            /* a geometry was set */
    int diagonal;            /* the matrix is diagonal */
    double axis_scale[3];    /* diagonal: the signed world step of each axis */
    double dir[9];           /* column a = dir[3a .. 3a+2] */
    double inv[9];           /* row-major inverse: index_i = sum_j inv[3i+j] * x_j */
    double center[3];        /* world centre of the box */
    /* Kept for sampling (volume_derived.c, sampling.h): derived from the
     * voxels on first need, immutable after, read through acquire loads. */
    pthread_mutex_t derived_lock;
    const float *diffs;      /* atomic: per-voxel central differences, or NULL */
    int diffs_tried;         /* under derived_lock: 1 once kept or refused */
    uint64_t diffs_limit;    /* most bytes the differences may take */
    const float *block_max;  /* atomic: per block of cells, or NULL */
    int32_t block_dims[3];   /* blocks along each axis */
    int no_air_blocks;       /* VRC_AIR_BLOCKS=0 at create: never make block_max nor cell_code */
    const uint8_t *cell_code;/* atomic: per cell, a bound of its corners' densities, or NULL */
    int cell_code_tried;     /* under derived_lock: 1 once kept or refused */
    /* vrc_volume_set_model_matrix (volume_model.c): the placement before
     * the model, which set_geometry drops (has_model = 0) */
    int has_model;
    struct vrc__placement {
        uint32_t space;
        int oriented, diagonal;
        double spacing[3], min_spacing, axis_scale[3], dir[9], inv[9], center[3];
    } base;
    /* gradient_magnitude.c: the largest gradient magnitude at the voxels,
     * made on first need under derived_lock (gradient_max_done: atomic) */
    float gradient_max;
    int gradient_max_done;
    int gradient_max_set;  /* set by the host (vrc_volume_set_gradient_max), not derived */
    /* distributed.h: a region of a larger volume (vrc_volume_set_region,
     * brick.c). geo_dims are the dims of the box the geometry and the rays
     * use: the whole's with a region, else dims. Voxel (0, 0, 0) is the
     * whole's voxel offset; rays keep only samples in [box_lo, box_hi). */
    int has_region;
    int32_t geo_dims[3];
    int32_t offset[3];
    int32_t box_lo[3], box_hi[3];
};

/* gradient_magnitude.c: forget the derived gmax after the volume's placement
 * changed (it is in world units); a host-set one stays. */
void vrc__volume_placement_changed(vrc_volume *v);
/* vrc_volume_set_geometry's checks of `g` (with its messages), without a
 * volume: a reader checks a header's matrix before it reads any voxel. */
vrc_result vrc__volume_geometry_check(const vrc_volume_geometry *g);

vrc_volume *vrc__volume_retain(const vrc_volume *volume);
/* VRC_EINVAL (naming fn) while a lazily shaded cache holds the volume:
 * its samples stand where the volume stood, so the placement must not move. */
vrc_result vrc__volume_check_unheld(const vrc_volume *volume, const char *fn);
/* vrc_volume_percentiles on bare voxels of a vrc_voxel_type (count > 0,
 * fractions checked). */
vrc_result vrc__percentiles_of(uint32_t type, const void *voxels, size_t count, const double *fractions,
                               size_t n, double *values);
/* The index-space point of a world point (not clamped). */
void vrc__volume_to_index(const vrc_volume *v, const double world[3], double p[3]);

/* Trilinear density at a point in voxel-index coordinates, clamped to the
 * box. The single definition used by the build, the direct raycaster and
 * vrc_volume_sample. */
float vrc__volume_density(const vrc_volume *v, const double p[3]);

/* ---- camera.c ------------------------------------------------------------ */

struct vrc_camera {
    uint32_t projection;
    int32_t width, height;
    double eye[3], forward[3], right[3], up[3]; /* orthonormal basis */
    double fovy_degrees;
    double tan_half_fovy;
    double ortho_height;
    /* vrc_camera_from_matrices: rays unproject pixel centres through
     * inv_view_proj; eye, forward, right and up come from the view */
    int from_matrices;
    uint32_t depth_range;    /* a vrc_depth_range */
    uint32_t matrix_flags;   /* VRC_CAMERA_NDC_Y_DOWN */
    double view[16], proj[16]; /* the host's, column-major */
    double view_proj[16];    /* column-major projection * view */
    double inv_view_proj[16];
    double ndc_near, ndc_far; /* NDC z of the near and far planes */
    /* distributed.h (vrc_camera_crop): pixel (x, y) is pixel (x + crop_x,
     * y + crop_y) of a full_width x full_height view; full_width 0: none */
    int32_t crop_x, crop_y, full_width, full_height;
};

/* The ray of pixel centre (x, y) of a matrix camera (camera.c). */
void vrc__camera_matrix_ray(const vrc_camera *c, double x, double y, double origin[3], double direction[3]);
/* A world point's depth buffer value, and the distance along the ray of
 * pixel point (x, y) of a depth buffer value (HUGE_VAL at infinity). */
double vrc__camera_depth_of_point(const vrc_camera *c, const double p[3]);
double vrc__camera_t_of_depth(const vrc_camera *c, double x, double y, double depth, const double origin[3],
                              const double direction[3]);

/* ---- raycast.c ----------------------------------------------------------- */

/* One ray through the volume, in voxel-index coordinates but with t in
 * world distance, so sample k sits at origin + (t0 + k * dt) * dir. */
typedef struct vrc__ray {
    double origin[3];
    double dir[3];
    double t0;          /* where the ray's first sample lies (the box entry, or after it with jitter) */
    double t_exit;      /* where it leaves the box */
    double dt;          /* world distance between samples */
    uint32_t n;         /* samples inside the box (0: the ray misses) */
    /* distributed.h: a region volume's rays are set up in the whole's index
     * space; its samples are k0 .. n-1 (those in its box, brick.c), and
     * shift (the region's offset) takes a point to the region's voxels */
    uint32_t k0;
    double shift[3];
} vrc__ray;

/* Most samples one ray may have: keeps per-ray sizes in 32 bits. */
#define VRC__MAX_RAY_SAMPLES (1u << 24)

void vrc__ray_setup(vrc__ray *ray, const vrc_camera *camera, const vrc_volume *volume,
                    double dt, int32_t px, int32_t py);
/* Sample k's point in the whole's index space (before the shift). */
static inline void vrc__ray_point_whole(const vrc__ray *ray, uint32_t k, double p[3])
{
    double t = ray->t0 + (double)k * ray->dt;
    p[0] = ray->origin[0] + t * ray->dir[0];
    p[1] = ray->origin[1] + t * ray->dir[1];
    p[2] = ray->origin[2] + t * ray->dir[2];
}

/* Sample k's point in the volume's index space. Inline: the build takes
 * one a sample (the same arithmetic wherever it is compiled: no FP
 * contraction, -ffp-contract=off). */
static inline void vrc__ray_point(const vrc__ray *ray, uint32_t k, double p[3])
{
    /* a region's points: minus its integer offset, exact inside its box */
    vrc__ray_point_whole(ray, k, p);
    p[0] -= ray->shift[0];
    p[1] -= ray->shift[1];
    p[2] -= ray->shift[2];
}
/* brick.c: cut a region volume's ray to the samples in its box (k0, n). */
void vrc__ray_clip_region(vrc__ray *ray, const vrc_volume *volume);

/* ---- jitter.c: VRC_BUILD_JITTER ------------------------------------------ */

/* The fraction u in [0, 1) of a step that pixel (px, py) moves its first
 * sample by (doc/sampling-contract.md section 3). */
double vrc__jitter_fraction(uint32_t seed, int32_t px, int32_t py);
/* Move the ray's first sample to t0 + u * dt and recount its samples. */
void vrc__ray_jitter(vrc__ray *ray, uint32_t seed, int32_t px, int32_t py);

/* ---- depth.c: the host's depth images ------------------------------------ */

/* A depth image of the host, in (build) or out (composite), as resolved
 * from the options; data NULL: none. */
typedef struct vrc__depth_image {
    float *data;
    uint32_t convention;  /* a vrc_depth_convention */
    uint32_t flags;       /* VRC_DEPTH_BOTTOM_UP, VRC_DEPTH_NO_HIT_SET */
    int32_t stride;       /* floats per row; 0 = the image's width */
    float threshold;      /* depth out: opacity of a hit */
    double no_hit;        /* depth out with VRC_DEPTH_NO_HIT_SET */
} vrc__depth_image;

/* Check the depth image against the camera it is used with (a BUFFER
 * depth needs a matrix camera; depth in has no NaN). */
vrc_result vrc__depth_check(const vrc__depth_image *d, const vrc_camera *camera, int is_input, const char *fn);
/* vrc__ray_setup, then the ray's samples cut to t <= the depth of its
 * pixel in `depth_in` (data NULL: none): the one place depth in acts, for
 * the build and the direct raycaster alike. */
void vrc__ray_setup_depth(vrc__ray *ray, const vrc_camera *camera, const vrc_volume *volume, double dt,
                          int32_t px, int32_t py, const vrc__depth_image *depth_in);
/* The cut of depth in alone, on a ray already set up. */
void vrc__ray_cut_depth(vrc__ray *ray, const vrc_camera *camera, int32_t px, int32_t py,
                        const vrc__depth_image *depth_in);
/* The ray of a build or direct render: vrc__ray_setup, the jitter of
 * VRC_BUILD_JITTER in flags, then the cut of depth in. */
void vrc__ray_setup_sampled(vrc__ray *ray, const vrc_camera *camera, const vrc_volume *volume, double dt,
                            int32_t px, int32_t py, const vrc__depth_image *depth_in, uint32_t flags,
                            uint32_t jitter_seed);
/* Where depth out puts pixel (x, y): its float in d->data. */
float *vrc__depth_at(const vrc__depth_image *d, const vrc_camera *camera, int32_t x, int32_t y);
/* A distance along the pixel's ray as a depth of d's convention, and the
 * no-hit value. */
double vrc__depth_from_t(const vrc__depth_image *d, const vrc_camera *camera, int32_t x, int32_t y, double t);
double vrc__depth_no_hit(const vrc__depth_image *d, const vrc_camera *camera);
/* Depth out's rule, one sample at a time: the opacity went from a0 to a1
 * at the sample at distance t (the one before at t - dt). Returns 1 when
 * the threshold is reached, with *t_hit. */
static inline int vrc__depth_crossed(float thr, float a0, float a1, double t, double dt, double *t_hit)
{
    if (!(a1 >= thr)) return 0;
    *t_hit = t - dt + dt * (double)((thr - a0) / (a1 - a0));
    return 1;
}

/* ---- tf.c ---------------------------------------------------------------- */

struct vrc_tf {
    size_t entries;
    float *rgba; /* straight colour, opacity per unit length */
    uint32_t domain;  /* VRC_TF_DOMAIN_RELATIVE or VRC_TF_DOMAIN_VOXEL */
    double range[2];  /* VOXEL: the voxel values of entries 0 and entries - 1 */
    float *gop;       /* gradient opacity points (x, a), or NULL (gradient_opacity.c) */
    size_t n_gop;
};

/* How a composite's (or direct render's) density levels map to voxel
 * values: level q of `levels` is density q / (levels - 1), whose voxel
 * value is window[0] + density * (window[1] - window[0]). Levels at or
 * below air_q are air (transparent). */
typedef struct vrc__levels {
    uint32_t levels;    /* 2^density_bits: 256, 4096 or 65536 */
    uint32_t air_q;
    double window[2];   /* the voxel values of densities 0 and 1 */
} vrc__levels;

/* The classification table of a composite: for each level, premultiplied
 * RGBA with opacity corrected for `step`. */
void vrc__tf_classify(const vrc_tf *tf, double step, const vrc__levels *lv, float *lut);
/* The TF's straight RGBA entry that level q classifies with (as
 * vrc__tf_classify picks it; tf_preint.c integrates these). */
const float *vrc__tf_level_entry(const vrc_tf *tf, const vrc__levels *lv, uint32_t q);

/* ---- shading.c ----------------------------------------------------------- */

/* A vrc_shading made concrete for one view: L and H in world space. */
typedef struct vrc__light {
    float l[3], h[3];
    float ambient, diffuse, specular, shininess;
    /* |N.H| below it: the specular term is under a quarter of the step
     * that quantizes to byte 1, so it is byte 0 without powf (0: none) */
    float specular_floor;
} vrc__light;

vrc_result vrc__shading_resolve(vrc_shading *out, const vrc_shading *in);
void vrc__light_setup(vrc__light *light, const vrc_shading *shading, const double forward[3]);
/* The diffuse and specular terms of a gradient, unquantized in [0, 1]. */
void vrc__light_terms(const vrc__light *light, const float grad[3], float *d, float *s);
/* The same terms quantized to bytes (vrc__quantize_unit), as a store keeps
 * them: the bytes of vrc__light_terms, with no powf where the specular
 * byte is 0 anyway (most samples at a high shininess). */
void vrc__light_bytes(const vrc__light *light, const float grad[3], uint8_t *d, uint8_t *s);
/* Terms quantized to bytes as stored; byte b means b / 255. Inline: the
 * build quantizes two terms a sample. */
static inline uint8_t vrc__quantize_unit(float x)
{
    if (!(x > 0.0f)) return 0;
    if (x >= 1.0f) return 255;
    return (uint8_t)(x * 255.0f + 0.5f);
}
extern const float vrc__unit_from_byte[256];
extern const float vrc__diffuse_lanes[256][4];  /* (u, u, u, 1) of each byte */
extern const float vrc__specular_lanes[256][4]; /* (u, u, u, 0) */

/* ---- image.c ------------------------------------------------------------- */

struct vrc_image {
    int32_t width, height;
    float *pixels;
    /* unique per image made: a new image at a freed one's addresses is
     * still another image to a composite state */
    uint64_t serial;
};

#define VRC__MAX_IMAGE_SIDE 16384

/* ---- options.c ----------------------------------------------------------- */

/* Options with defaults filled in and ranges checked. */
typedef struct vrc__build_params {
    uint32_t flags, storage, encoding, density_bits, cube_resolution;
    double step;        /* in units of the smallest spacing */
    double air_threshold;
    uint32_t air_q;     /* quantized at density_bits: levels <= air_q are air */
    int threads;
    uint64_t max_bytes;
    vrc_shading shading;
    vrc_progress_cb progress;
    void *progress_payload;
    vrc__depth_image depth_in; /* version 2 */
    uint32_t jitter_seed;      /* version 3, with VRC_BUILD_JITTER in flags (else 0) */
} vrc__build_params;

typedef struct vrc__composite_params {
    double termination;
    float background[4];
    int threads;
    int32_t rect[4];
    uint32_t mix;
    const vrc_tf *tf2;
    float mix_weight;
    int has_shading;
    vrc_shading shading;
    vrc__depth_image depth_out; /* version 2 */
    int pre_integrated;         /* VRC_COMPOSITE_PRE_INTEGRATED (tf_preint.h) */
    vrc_thread_pool *pool;      /* version 3: the host's threads, or NULL */
} vrc__composite_params;

/* The volume sets the default density_bits (vrc__default_density_bits). */
vrc_result vrc__build_params_resolve(vrc__build_params *out, const vrc_build_options *opts,
                                     const vrc_volume *volume);
/* The density depth a build of this volume takes when density_bits is 0:
 * 8 for 8-bit voxels; for wider integer voxels 12 when the window spans
 * at most 4095 voxel values (a level per integer value, e.g. CT's
 * -1024..3071), else 16; 16 for float voxels. */
uint32_t vrc__default_density_bits(const vrc_volume *volume);
vrc_result vrc__composite_params_resolve(vrc__composite_params *out,
                                         const vrc_composite_options *opts,
                                         int32_t width, int32_t height);
/* A copy of a caller's options of any version: the fields its version
 * lacks (or all, for NULL) take their defaults; the version is kept. */
void vrc__composite_options_copy(vrc_composite_options *dst, const vrc_composite_options *src);
/* The same for build options. */
void vrc__build_options_copy(vrc_build_options *dst, const vrc_build_options *src);

/* ---- the cache (cache_build.c, composite.c, store_*.c, encoding_packed.c,
 *      lazy_shading.c) ----------------------------------------------------- */

/* A run of consecutive stored samples on one ray: sample indices
 * first .. first + count - 1 along the ray. */
typedef struct vrc__run {
    uint32_t first;
    uint32_t count;
} vrc__run;

/* Samples are grouped in segments of up to VRC__SEGMENT consecutive stored
 * samples of one ray (a ray's last segment may be shorter). A segment is
 * the unit of empty-space skipping, of the PACKED codec and of lazy
 * shading. */
#define VRC__SEGMENT 16

/* Lazy shading state of a segment. */
enum { VRC__LAZY_UNSHADED = 0, VRC__LAZY_BUSY = 1, VRC__LAZY_SHADED = 2 };

/* Per-ray offsets (ray_offsets.c): entry r of rays + 1 entries, monotonic,
 * is base[r >> VRC__OFFSET_SHIFT] + rel[r], a 64-bit base per block of 32
 * rays and a 16-bit offset from it when every block's span fits 16 bits,
 * else 32 bits. A rel entry spans at most 31 rays, so 32 bits always fit:
 * 31 * VRC__MAX_RAY_SAMPLES samples, runs or segments, or stream bytes (at
 * most 6 a sample), stay below 2^32 (still checked). In memory and in a
 * format 3 file the same bytes: base[blocks] then rel[rays + 1]. */
#define VRC__OFFSET_SHIFT 5
typedef struct vrc__offsets {
    const uint64_t *base;  /* [(rays >> VRC__OFFSET_SHIFT) + 1] */
    const uint16_t *rel16; /* [rays + 1], or NULL: rel32 */
    const uint32_t *rel32; /* [rays + 1] */
    void *owned;           /* the allocation holding both, or NULL (in a mapped file) */
    uint64_t bytes;        /* of base and rel together */
} vrc__offsets;

/* Entry r: the one place the layout is read. */
static VRC__ALWAYS_INLINE uint64_t vrc__offset(const vrc__offsets *o, size_t r)
{
    return o->base[r >> VRC__OFFSET_SHIFT] + (o->rel16 ? (uint64_t)o->rel16[r] : (uint64_t)o->rel32[r]);
}
/* Bytes of one rel entry: 2 or 4. */
static inline uint32_t vrc__offset_width(const vrc__offsets *o)
{
    return o->rel16 ? 2u : 4u;
}
/* The narrow form of values[0..rays] (monotonic): VRC_ENOMEM, or
 * VRC_ELIMIT should a block's span not fit 32 bits (what = its name). */
vrc_result vrc__offsets_make(vrc__offsets *o, const uint64_t *values, size_t rays, const char *what);
/* Point o at the narrow form in `data` (size bytes, 8-byte aligned, e.g. a
 * format 3 section), its width from its size; byte-swapped in place on a
 * big-endian host (data must then be writable). VRC_EFORMAT if the size
 * fits neither width or a block does not start at 0. */
vrc_result vrc__offsets_view(vrc__offsets *o, void *data, uint64_t size, size_t rays, const char *what);
void vrc__offsets_free(vrc__offsets *o);

struct vrc_cache {
    int32_t width, height;
    uint32_t storage, encoding, flags, density_bits, cube_resolution;
    uint32_t air_q;         /* levels at or below it are air */
    uint32_t jitter_seed;   /* VRC_BUILD_JITTER in flags: the rays' seed */
    double window[2];       /* voxel values of densities 0 and 1 (the build volume's) */
    double step;            /* units of the smallest spacing */
    double dt;              /* world distance between samples */
    double build_ms;
    vrc_shading shading;    /* the build's light and material */
    vrc_camera camera;      /* a copy: ray geometry for depths and lazy shading */
    uint64_t n_samples, n_runs, n_segments;
    /* through vrc__offset only: samples of ray r are [ray_sample(r), ray_sample(r + 1)) */
    vrc__offsets ray_sample;
    vrc__offsets ray_run;     /* runs of ray r, likewise */
    vrc__offsets ray_segment; /* segments of ray r, likewise (always owned) */
    vrc__run *runs;         /* [n_runs] */
    float *ray_t0;          /* [rays]: world distance where the ray enters the box */
    /* PLAIN: densities and store records per sample; PACKED: densities
     * are in the stream (density and density16 are NULL), and so are the
     * records unless shading is lazy. 8 density bits use `density`, 12
     * and 16 use `density16` (one level per uint16_t). */
    uint8_t *density;       /* [n_samples] quantized densities, 8 bits */
    uint16_t *density16;    /* [n_samples] quantized densities, 12 or 16 bits */
    uint8_t *shade;         /* [n_samples * store bytes] the store's records */
    /* per segment: the min and max density; PACKED: and the segment's forms
     * (3 values a segment: lo, hi, forms, see encoding_packed.c). Always owned. 8 bits:
     * segment_range; 12 and 16 bits: segment_range16 (the other is NULL). */
    uint8_t *segment_range;    /* [2 or 3 * n_segments] */
    uint16_t *segment_range16; /* [2 or 3 * n_segments] */
    /* per ray: the min and max density of its samples (an empty ray: 1, 0),
     * so that a composite skips a ray the TF makes transparent without
     * reading its segments' ranges; derived (vrc__cache_index_rays), owned,
     * at the depth of segment_range. NULL: not made, no ray is skipped. */
    uint8_t *ray_range;    /* [2 * rays] */
    uint16_t *ray_range16; /* [2 * rays] */
    /* PACKED: the segments of ray r are the bytes [ray_byte(r), ray_byte(r+1))
     * of the stream, which is followed by VRC__PACKED_PAD bytes (the
     * decoder loads 8 bytes at a time, up to 16 bytes from a field) */
    uint8_t segment_bytes[256]; /* stream bytes of a full segment's records, by its forms */
    uint32_t stream_record_bytes; /* vrc__packed_record_bytes, kept for the walk */
    vrc__offsets ray_byte;
    uint8_t *packed;        /* [packed_bytes + VRC__PACKED_PAD] */
    uint64_t packed_bytes;
    /* Lazy shading: the volume is kept; a segment's records are written the
     * first time a composite reaches it (segment_state goes 0 -> 1 -> 2). */
    vrc_volume *volume;
    uint8_t *segment_state; /* [n_segments] */
    /* cache_file.c: a cache loaded with mmap; the arrays above point into
     * this read-only mapping, which vrc_cache_free unmaps (NULL: owned arrays) */
    void *mapping;
    size_t mapping_size;
    /* VRC_BUILD_GRADIENT_MAGNITUDE (gradient_magnitude.c): a code per
     * sample, in sample order whatever the encoding, and its scale */
    uint8_t *gmag;          /* [n_samples], or NULL */
    float gmag_max;         /* the magnitude of code 255 */
};

/* What the stores need to encode records: the build's light, the cube. */
typedef struct vrc__store_params {
    vrc__light light;
    uint32_t cube_resolution;
} vrc__store_params;

/* Where a ray's composite stood before some sample: a change of the TF
 * over levels none of the samples before it holds leaves them classified
 * as they were, so a composite from there gives the same bits
 * (composite_state.c). Both steps hold the same values. */
typedef struct vrc__resume {
    float c[4];       /* premultiplied colour and opacity so far */
    float t;          /* the transmittance */
    uint32_t segment; /* the segment, counted from the ray's first */
    uint32_t sample;  /* the sample within it */
    uint32_t gen;     /* the recording it belongs to; 0: none */
} vrc__resume;

/* What a store's composite loop needs for one call. */
typedef struct vrc__composite_job {
    const vrc_cache *cache;
    const float *lut;       /* premultiplied RGBA per density level */
    const float *lut2;      /* VRC_MIX_POST: the second TF's, else NULL */
    float mix_weight;       /* VRC_MIX_POST: weight of the second image */
    /* visible_below[q]: how many densities below q are not transparent (in
     * either TF), so a segment [lo, hi] is visible iff
     * visible_below[hi + 1] > visible_below[lo]. */
    const uint32_t *visible_below; /* [levels + 1] */
    const float *cube;      /* REFLECTION_CUBE: D and S per texel */
    vrc__store_params store_params; /* lazy shading: how to make records */
    float termination;
    float background[4];
    int32_t x0, x1;         /* columns [x0, x1) */
    int32_t x_step;         /* every x_step-th column from x0 (1: all) */
    /* composite_select.c (MASK, with ray_mask): the columns to composite of
     * the one row given, in [x0, x1), instead of every x_step-th; NULL: those */
    const int32_t *columns;
    int32_t n_columns;
    float *pixels;          /* the image, row-major */
    int32_t stride;         /* pixels per row */
    /* composite_state.c: when set, each ray composited writes here (at its
     * ray index) the bins of the density levels it passed up to its
     * termination: bit (q >> mask_shift) for the samples of the segments it
     * visits, and the bins of [lo, hi] of the segments it skips. */
    uint64_t *ray_mask;
    uint32_t mask_shift;
    /* with ray_mask: each segment's bins, all its samples' (by global
     * segment index; 0 until a composite took them from the samples), for
     * the segments a ray passes whole; NULL: taken from the samples */
    uint64_t *segment_bins;
    /* composite_state.c, with ray_mask and one accumulator: each ray
     * composited whose resume record is not of generation resume_gen makes
     * one (of that generation) where it stands before its first sample in
     * the bins resume_bins, if it gets there; with resume_use, a ray whose
     * record is of that generation starts from it. NULL: neither. */
    struct vrc__resume *resume;
    uint64_t resume_bins;
    uint32_t resume_gen;
    int resume_use;
    /* with resume_use: ask for the lines where the listed rays some places
     * ahead resume (set for a change of few bins, whose rays resume deep
     * in their samples, far from the last ray's; a broad change's resume
     * at their first samples, which the hardware streams) */
    int resume_prefetch;
    /* gradient_classify.h: gradient opacity or a 2D TF (the stores then
     * run composite_loop_gm.h), else NULL */
    const struct vrc__gm_tables *gm;
    /* VRC_COMPOSITE_PRE_INTEGRATED: the pair tables (tf_preint.h), else
     * NULL; composite_loop_preint.h walks the rays then */
    const struct vrc__preint *preint;
    int scalar;             /* VRC_SCALAR: the scalar step, not SSE2 (composite_step.h) */
    int avx2;               /* the loops' AVX2 build (composite.c: the CPU has it, no VRC_SCALAR or VRC_NO_AVX2) */
} vrc__composite_job;

/* A shading store: how records are encoded at build and read at composite. */
typedef struct vrc__store {
    uint32_t kind;
    uint32_t bytes_per_sample;   /* bytes of one record (0: no shading) */
    /* The record's fields as the PACKED codec sees them: widths in bits
     * (8 or 16, little-endian), in record order. */
    uint32_t n_fields;
    uint32_t field_bits[2];
    /* Build: the records of n samples from their world gradients. */
    void (*encode)(const vrc__store_params *params, const float *grads, size_t n, uint8_t *out);
    /* Composite the rays of rows [y0, y1) of the job. */
    void (*composite_rows)(const vrc__composite_job *job, int32_t y0, int32_t y1);
} vrc__store;

extern const vrc__store vrc__store_preshade;
extern const vrc__store vrc__store_cube;
extern const vrc__store vrc__store_none;
const vrc__store *vrc__store_for(uint32_t kind);

/* store_cube.c: the shading table of a cube for a light: 2 floats (D, S)
 * per texel, 3 * res * res + 1 texels (the last: no normal). */
size_t vrc__cube_texels(uint32_t res);
void vrc__cube_fill(float *cube, uint32_t res, const vrc__light *light);

/* cache_build.c: segments, and the index of segment ranges (PLAIN). */
vrc_result vrc__cache_index_segments(vrc_cache *cache);
/* cache->ray_range(16) from the segments' ranges (after packing or loading). */
vrc_result vrc__cache_index_rays(vrc_cache *cache);
/* A density in [0, 1] quantized to a level 0..max_q (max_q = 2^bits - 1),
 * rounding half up: (uint32_t)(x * max_q + 0.5f) in float, clamped to
 * [0, max_q]. At 8 bits it is vrc__quantize_unit. The build and the
 * direct raycaster both quantize with it. */
uint32_t vrc__quantize_level(float x, uint32_t max_q);
/* The levels of a cache: 2^density_bits, its air level and window. */
void vrc__cache_levels(vrc__levels *lv, const vrc_cache *cache);
/* 12 and 16 bits store a uint16_t a density (`density16`). */
static inline int vrc__wide_density(uint32_t density_bits)
{
    return density_bits > 8;
}

/* encoding_packed.c: the PACKED codec (the decoder is vrc__seg_decode in
 * segments.h). Bytes of one record in a cache's stream: the store's, or 0
 * when shading is lazy (the records then live in cache->shade). */
#define VRC__PACKED_PAD 16u
uint32_t vrc__packed_record_bytes(const vrc_cache *cache);
/* Bits of x: 0 for 0, else 1 + floor(log2 x). */
static VRC__ALWAYS_INLINE uint32_t vrc__bit_width(uint32_t x)
{
#if defined(__GNUC__)
    return x ? 32u - (uint32_t)__builtin_clz(x) : 0u;
#else
    uint32_t b = 0;
    while (x) { b++; x >>= 1; }
    return b;
#endif
}
/* PACKED keeps 8-bit values whose offsets from their min would need this
 * many bits or more raw, read in place rather than decoded: a few bits
 * more for much less decoding. Densities follow it (their k is derived,
 * part of the format); records' k is stored, the encoder follows it. */
#define VRC__PACKED_RAW_FROM 6u
/* The bits a PACKED segment's densities lo..hi take (8 or 16: raw). */
static VRC__ALWAYS_INLINE uint32_t vrc__packed_density_bits(uint32_t lo, uint32_t hi, int wide)
{
    uint32_t k = vrc__bit_width(hi - lo);
    return wide ? k : k >= VRC__PACKED_RAW_FROM ? 8u : k;
}
/* Encode the cache's PLAIN arrays into its stream (during the build). */
vrc_result vrc__packed_encode(vrc_cache *cache);
/* Fill cache->segment_bytes (after packing or loading). */
void vrc__packed_init_sizes(vrc_cache *cache);
/* Check a loaded stream against the cache's counts: every segment well
 * formed, inside its ray's bytes, densities inside their range and above
 * air, cube indices inside the cube. */
vrc_result vrc__packed_validate(const vrc_cache *cache);
/* Stream bytes of segment g, of n samples. */
size_t vrc__packed_segment_size(const vrc_cache *cache, uint64_t g, uint32_t n);
/* packed_legacy.c: a format 1 or 2 PACKED stream (ray_byte64: its u64 ray
 * offsets, segments: its 3 values a segment) decoded, checked, into the
 * PLAIN arrays of `cache` (density or density16, and shade unless lazy),
 * which vrc__packed_encode then packs anew. */
vrc_result vrc__packed_legacy_decode(vrc_cache *cache, const uint64_t *ray_byte64, const void *segments,
                                     uint64_t n_segments, const uint8_t *stream, uint64_t stream_bytes);

/* composite.c: the tables of one composite (or direct render): the
 * classification (two TFs intermixed into one, or the second kept apart
 * for VRC_MIX_POST), which densities are visible, and the filled cube.
 * All have one entry per density level (2^density_bits). */
typedef struct vrc__tables {
    float *lut;              /* [4 * levels] */
    float *lut2;             /* [4 * levels] with a second TF, else NULL */
    uint32_t *visible_below; /* [levels + 1] */
    float *cube;             /* REFLECTION_CUBE only */
    struct vrc__preint *preint; /* VRC_COMPOSITE_PRE_INTEGRATED only */
} vrc__tables;

vrc_result vrc__tables_make(vrc__tables *t, const vrc__composite_params *p, const vrc_tf *tf, double step,
                            const vrc__levels *lv, uint32_t storage, uint32_t cube_resolution,
                            const vrc__light *light);
void vrc__tables_free(vrc__tables *t);
/* visible_below with every level visible (entry q is q), for walks that
 * visit every segment; long enough for any depth. */
const uint32_t *vrc__all_visible(void);
/* Resolve a composite's options and make its tables and job (pixels and
 * stride left unset). Free the tables with vrc__tables_free. */
vrc_result vrc__composite_setup(vrc__composite_job *job, vrc__tables *tables, vrc__composite_params *params,
                                const vrc_cache *cache, const vrc_tf *tf, const vrc_composite_options *opts);
/* composite_depth.c: depth out of a composite (nothing without depth_out). */
vrc_result vrc__composite_depth(const vrc__composite_job *job, const vrc__composite_params *params);

#endif /* VRC_INTERNAL_H */
