/* lib/options.c - option struct initialisers, versions and validation.
 *
 * Each public options struct carries its version. Version 1 is the only
 * layout so far; when a field is added, a frozen copy of the old layout
 * goes here and older versions are copied field by field. */
#include "internal.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

vrc_result vrc__check_version(uint32_t version, uint32_t current, const char *what)
{
    if (version == 0)
        return vrc__error(VRC_EINVAL, "%s: version 0 (use the _INIT macro or _init function)", what);
    if (version > current)
        return vrc__error(VRC_EVERSION, "%s: version %u is newer than this library's %u", what,
                          (unsigned)version, (unsigned)current);
    return VRC_OK;
}

#define VRC__DEFINE_INIT(fn, type, current, init)                     \
    vrc_result fn(type *opts, uint32_t version)                       \
    {                                                                 \
        static const type defaults = init;                            \
        vrc_result rc;                                                \
        VRC__CHECK_ARG(opts != NULL, "opts");                         \
        rc = vrc__check_version(version, current, #type);                  \
        if (rc != VRC_OK) return rc;                                  \
        *opts = defaults;                                             \
        vrc__clear_error();                                           \
        return VRC_OK;                                                \
    }

VRC__DEFINE_INIT(vrc_volume_desc_init, vrc_volume_desc, VRC_VOLUME_DESC_VERSION, VRC_VOLUME_DESC_INIT)
VRC__DEFINE_INIT(vrc_shading_init, vrc_shading, VRC_SHADING_VERSION, VRC_SHADING_INIT)

/* Structs that grew: version 1 callers own only the bytes before the first
 * version 2 field, so only those are written, with version 1. */
#define VRC__DEFINE_INIT_V2(fn, type, current, init, first_v2)                         \
    vrc_result fn(type *opts, uint32_t version)                                       \
    {                                                                                 \
        static const type defaults = init;                                            \
        vrc_result rc;                                                                \
        VRC__CHECK_ARG(opts != NULL, "opts");                                         \
        rc = vrc__check_version(version, current, #type);                             \
        if (rc != VRC_OK) return rc;                                                  \
        if (version == 1) {                                                           \
            memcpy(opts, &defaults, offsetof(type, first_v2));                        \
            opts->version = 1;                                                        \
        } else {                                                                      \
            *opts = defaults;                                                         \
        }                                                                             \
        vrc__clear_error();                                                           \
        return VRC_OK;                                                                \
    }

VRC__DEFINE_INIT_V2(vrc_camera_options_init, vrc_camera_options, VRC_CAMERA_OPTIONS_VERSION, VRC_CAMERA_OPTIONS_INIT,
                    roll_degrees)
/* The bytes a caller of each version owns: version 1 ends before the
 * depth fields, version 2 before the jitter seed. */
static size_t build_options_size(uint32_t version)
{
    if (version == 1) return offsetof(vrc_build_options, depth);
    if (version == 2) return offsetof(vrc_build_options, jitter_seed);
    return sizeof(vrc_build_options);
}

vrc_result vrc_build_options_init(vrc_build_options *opts, uint32_t version)
{
    static const vrc_build_options defaults = VRC_BUILD_OPTIONS_INIT;
    vrc_result rc;
    VRC__CHECK_ARG(opts != NULL, "opts");
    rc = vrc__check_version(version, VRC_BUILD_OPTIONS_VERSION, "vrc_build_options");
    if (rc != VRC_OK) return rc;
    memcpy(opts, &defaults, build_options_size(version));
    opts->version = version;
    vrc__clear_error();
    return VRC_OK;
}

void vrc__build_options_copy(vrc_build_options *dst, const vrc_build_options *src)
{
    static const vrc_build_options defaults = VRC_BUILD_OPTIONS_INIT;
    *dst = defaults;
    if (src) {
        const uint32_t v = src->version >= 1 && src->version <= VRC_BUILD_OPTIONS_VERSION
                               ? src->version : VRC_BUILD_OPTIONS_VERSION;
        memcpy(dst, src, build_options_size(v));
    }
}
/* The bytes a caller of each version owns: version 1 ends before the
 * depth fields, version 2 before the pool. */
static size_t composite_options_size(uint32_t version)
{
    if (version == 1) return offsetof(vrc_composite_options, depth_out);
    if (version == 2) return offsetof(vrc_composite_options, pool);
    return sizeof(vrc_composite_options);
}

vrc_result vrc_composite_options_init(vrc_composite_options *opts, uint32_t version)
{
    static const vrc_composite_options defaults = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_result rc;
    VRC__CHECK_ARG(opts != NULL, "opts");
    rc = vrc__check_version(version, VRC_COMPOSITE_OPTIONS_VERSION, "vrc_composite_options");
    if (rc != VRC_OK) return rc;
    memcpy(opts, &defaults, composite_options_size(version));
    opts->version = version;
    vrc__clear_error();
    return VRC_OK;
}

void vrc__composite_options_copy(vrc_composite_options *dst, const vrc_composite_options *src)
{
    static const vrc_composite_options defaults = VRC_COMPOSITE_OPTIONS_INIT;
    *dst = defaults;
    if (src) {
        const uint32_t v = src->version >= 1 && src->version <= VRC_COMPOSITE_OPTIONS_VERSION
                               ? src->version : VRC_COMPOSITE_OPTIONS_VERSION;
        memcpy(dst, src, composite_options_size(v));
    }
}

vrc_result vrc__shading_resolve(vrc_shading *out, const vrc_shading *in)
{
    static const vrc_shading defaults = VRC_SHADING_INIT;
    vrc_result rc;
    int i;
    if (!in) {
        *out = defaults;
        return VRC_OK;
    }
    rc = vrc__check_version(in->version, VRC_SHADING_VERSION, "vrc_shading");
    if (rc != VRC_OK) return rc;
    /* a cache file keeps them, and its loader takes only 0 */
    if (in->flags != 0) return vrc__error(VRC_EINVAL, "vrc_shading: flags 0x%x (reserved, must be 0)", (unsigned)in->flags);
    *out = *in;
    for (i = 0; i < 3; i++)
        if (!isfinite(in->light_direction[i]))
            return vrc__error(VRC_EINVAL, "vrc_shading: light_direction is not finite");
    if (!(in->ambient >= 0 && in->ambient <= 16) || !(in->diffuse >= 0 && in->diffuse <= 16) ||
        !(in->specular >= 0 && in->specular <= 16))
        return vrc__error(VRC_EINVAL, "vrc_shading: ambient, diffuse and specular must be in [0, 16]");
    if (!(in->shininess >= 0 && in->shininess <= 4096))
        return vrc__error(VRC_EINVAL, "vrc_shading: shininess must be in [0, 4096]");
    return VRC_OK;
}

uint32_t vrc__default_density_bits(const vrc_volume *volume)
{
    double span = volume->window[1] - volume->window[0];
    if (volume->type == VRC_VOXEL_U8) return 8;
    if (volume->type == VRC_VOXEL_F32) return 16;
    /* integer voxels: one level per voxel value when 12 bits can give it */
    return span >= -4095.0 && span <= 4095.0 ? 12 : 16;
}

uint32_t vrc_volume_default_density_bits(const vrc_volume *volume)
{
    return volume ? vrc__default_density_bits(volume) : 0;
}

vrc_result vrc__build_params_resolve(vrc__build_params *out, const vrc_build_options *opts,
                                     const vrc_volume *volume)
{
    static const vrc_build_options defaults = VRC_BUILD_OPTIONS_INIT;
    vrc_result rc;
    if (!opts) opts = &defaults;
    rc = vrc__check_version(opts->version, VRC_BUILD_OPTIONS_VERSION, "vrc_build_options");
    if (rc != VRC_OK) return rc;
    memset(out, 0, sizeof *out);

    if (opts->flags & ~(uint32_t)(VRC_BUILD_LAZY_SHADING | VRC_BUILD_JITTER | VRC_BUILD_GRADIENT_MAGNITUDE))
        return vrc__error(VRC_EINVAL, "vrc_build_options: unknown flags 0x%x", (unsigned)opts->flags);
    out->flags = opts->flags;
    /* reserved for a later version: a caller of that version is refused, not ignored */
    if (opts->reserved != 0) return vrc__error(VRC_EINVAL, "vrc_build_options: reserved must be 0");

    out->storage = opts->storage ? opts->storage : VRC_STORAGE_PRESHADE;
    if (!vrc__store_for(out->storage))
        return vrc__error(VRC_EINVAL, "vrc_build_options: unknown storage %u", (unsigned)out->storage);

    out->encoding = opts->encoding ? opts->encoding : VRC_ENCODING_PLAIN;
    if (out->encoding > VRC_ENCODING_PACKED)
        return vrc__error(VRC_EINVAL, "vrc_build_options: unknown encoding %u", (unsigned)out->encoding);

    out->step = opts->step == 0.0 ? 1.0 : opts->step;
    if (!(out->step >= 1.0 / 64 && out->step <= 64))
        return vrc__error(VRC_EINVAL, "vrc_build_options: step %g outside [1/64, 64]", opts->step);

    out->air_threshold = opts->air_threshold;
    if (!(out->air_threshold >= 0 && out->air_threshold < 1))
        return vrc__error(VRC_EINVAL, "vrc_build_options: air_threshold %g outside [0, 1)",
                          opts->air_threshold);

    out->density_bits = opts->density_bits ? opts->density_bits : vrc__default_density_bits(volume);
    if (out->density_bits != 8 && out->density_bits != 12 && out->density_bits != 16)
        return vrc__error(VRC_EUNSUPPORTED, "vrc_build_options: density_bits %u (8, 12 or 16; 0 = by voxel type)",
                          (unsigned)opts->density_bits);
    /* the air threshold at the cache's depth, rounded half up */
    out->air_q = (uint32_t)floor(out->air_threshold * (double)((1u << out->density_bits) - 1) + 0.5);

    out->cube_resolution = opts->cube_resolution ? opts->cube_resolution : 32;
    if (out->cube_resolution < 2 || out->cube_resolution > 128)
        return vrc__error(VRC_EINVAL, "vrc_build_options: cube_resolution %u outside [2, 128]",
                          (unsigned)opts->cube_resolution);
    if (out->storage != VRC_STORAGE_REFLECTION_CUBE) out->cube_resolution = 0;

    if (opts->threads < 0)
        return vrc__error(VRC_EINVAL, "vrc_build_options: threads %d < 0", (int)opts->threads);
    out->threads = vrc__resolve_threads(opts->threads);
    out->max_bytes = opts->max_bytes ? opts->max_bytes : ((uint64_t)8 << 30);

    rc = vrc__shading_resolve(&out->shading, opts->shading);
    if (rc != VRC_OK) return rc;
    out->progress = opts->progress;
    out->progress_payload = opts->progress_payload;
    if (opts->version >= 2) { /* host.h: depth in */
        if (opts->depth_convention > VRC_DEPTH_DISTANCE || (opts->depth_flags & ~VRC_DEPTH_BOTTOM_UP) ||
            opts->depth_stride < 0 || opts->reserved2 != 0)
            return vrc__error(VRC_EINVAL, "vrc_build_options: depth convention %u, flags 0x%x or stride %d invalid",
                              (unsigned)opts->depth_convention, (unsigned)opts->depth_flags, (int)opts->depth_stride);
        out->depth_in.data = (float *)(uintptr_t)opts->depth;
        out->depth_in.convention = opts->depth_convention;
        out->depth_in.flags = opts->depth_flags;
        out->depth_in.stride = opts->depth_stride;
    }
    if (opts->version >= 3) { /* jittered sampling: a seed without the flag is harmless */
        if (opts->reserved3 != 0) return vrc__error(VRC_EINVAL, "vrc_build_options: reserved3 must be 0");
        if (opts->flags & VRC_BUILD_JITTER) out->jitter_seed = opts->jitter_seed;
    }
    return VRC_OK;
}

vrc_result vrc__composite_params_resolve(vrc__composite_params *out,
                                         const vrc_composite_options *opts,
                                         int32_t width, int32_t height)
{
    static const vrc_composite_options defaults = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_result rc;
    int i;
    if (!opts) opts = &defaults;
    rc = vrc__check_version(opts->version, VRC_COMPOSITE_OPTIONS_VERSION, "vrc_composite_options");
    if (rc != VRC_OK) return rc;
    memset(out, 0, sizeof *out);
    if (opts->flags & ~(uint32_t)VRC_COMPOSITE_PRE_INTEGRATED)
        return vrc__error(VRC_EINVAL, "vrc_composite_options: unknown flags 0x%x", (unsigned)opts->flags);
    out->pre_integrated = (opts->flags & VRC_COMPOSITE_PRE_INTEGRATED) != 0;
    if (opts->reserved != 0) return vrc__error(VRC_EINVAL, "vrc_composite_options: reserved must be 0");

    out->termination = opts->termination == 0.0 ? 0.99 : opts->termination;
    /* above 1: never (a brick's partial image, vrc/distributed.h) */
    if (!(out->termination > 0))
        return vrc__error(VRC_EINVAL, "vrc_composite_options: termination %g is not above 0",
                          opts->termination);
    for (i = 0; i < 4; i++) {
        if (!(opts->background[i] >= 0 && opts->background[i] <= 1))
            return vrc__error(VRC_EINVAL, "vrc_composite_options: background must be in [0, 1]");
        out->background[i] = opts->background[i];
    }
    if (opts->threads < 0)
        return vrc__error(VRC_EINVAL, "vrc_composite_options: threads %d < 0", (int)opts->threads);
    out->threads = vrc__resolve_threads(opts->threads);
    if (opts->version >= 3 && opts->pool) { /* thread_pool.h */
        const int pooled = (int)vrc_thread_pool_threads(opts->pool);
        out->pool = opts->pool;
        if (opts->threads == 0 || out->threads > pooled) out->threads = pooled;
    }

    if (opts->rect[2] == 0 || opts->rect[3] == 0) {
        if (opts->rect[0] != 0 || opts->rect[1] != 0 || opts->rect[2] < 0 || opts->rect[3] < 0)
            return vrc__error(VRC_EINVAL, "vrc_composite_options: rect with zero size must be all zero");
        out->rect[0] = 0;
        out->rect[1] = 0;
        out->rect[2] = width;
        out->rect[3] = height;
    } else {
        const int32_t *r = opts->rect;
        if (r[0] < 0 || r[1] < 0 || r[2] < 0 || r[3] < 0 || r[0] > width - r[2] || r[1] > height - r[3])
            return vrc__error(VRC_EINVAL, "vrc_composite_options: rect (%d, %d, %d, %d) outside the %dx%d image",
                              (int)r[0], (int)r[1], (int)r[2], (int)r[3], (int)width, (int)height);
        memcpy(out->rect, r, sizeof out->rect);
    }

    out->mix = opts->mix;
    if (out->mix > VRC_MIX_INTERMIX_MAX)
        return vrc__error(VRC_EINVAL, "vrc_composite_options: unknown mix %u", (unsigned)opts->mix);
    if ((out->mix != VRC_MIX_NONE) != (opts->tf2 != NULL))
        return vrc__error(VRC_EINVAL, "vrc_composite_options: a mix mode needs tf2, and tf2 needs a mix mode");
    out->tf2 = opts->tf2;
    out->mix_weight = opts->mix_weight == 0.0f ? 0.5f : opts->mix_weight;
    if (!(out->mix_weight >= 0 && out->mix_weight <= 1))
        return vrc__error(VRC_EINVAL, "vrc_composite_options: mix_weight %g outside [0, 1]",
                          (double)opts->mix_weight);

    out->has_shading = opts->shading != NULL;
    rc = vrc__shading_resolve(&out->shading, opts->shading);
    if (rc != VRC_OK) return rc;
    out->depth_out.threshold = 0.5f;
    if (opts->version >= 2) { /* host.h: depth out */
        vrc__depth_image *d = &out->depth_out;
        if (opts->depth_convention > VRC_DEPTH_DISTANCE || (opts->depth_flags & ~(VRC_DEPTH_BOTTOM_UP | VRC_DEPTH_NO_HIT_SET)) ||
            (opts->depth_stride != 0 && opts->depth_stride < width))
            return vrc__error(VRC_EINVAL, "vrc_composite_options: depth convention %u, flags 0x%x or stride %d invalid",
                              (unsigned)opts->depth_convention, (unsigned)opts->depth_flags, (int)opts->depth_stride);
        if (opts->depth_threshold != 0.0f) d->threshold = opts->depth_threshold;
        if (!(d->threshold > 0.0f && (double)d->threshold <= out->termination))
            return vrc__error(VRC_EINVAL, "vrc_composite_options: depth_threshold %g outside (0, termination %g]",
                              (double)d->threshold, out->termination);
        if ((opts->depth_flags & VRC_DEPTH_NO_HIT_SET) && isnan(opts->depth_no_hit))
            return vrc__error(VRC_EINVAL, "vrc_composite_options: depth_no_hit is NaN");
        d->data = opts->depth_out;
        d->convention = opts->depth_convention;
        d->flags = opts->depth_flags;
        d->stride = opts->depth_stride;
        d->no_hit = opts->depth_no_hit;
    }
    if (out->pre_integrated && (out->mix != VRC_MIX_NONE || out->depth_out.data))
        return vrc__error(VRC_EUNSUPPORTED, "vrc_composite_options: VRC_COMPOSITE_PRE_INTEGRATED classifies with one "
                          "TF: not with a mix mode or tf2, nor with depth out");
    return VRC_OK;
}
