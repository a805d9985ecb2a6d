/* lib/composite_progressive.c - a coarse pass and its refinement, and a
 * coarse cache of a new view (see vrc/progressive.h). */
#include "composite_select.h"

#include <stdlib.h>
#include <string.h>

#define COARSE_K_MAX 16

static vrc_result check_k(int32_t k, const char *fn)
{
    if (k < 2 || k > COARSE_K_MAX) return vrc__error(VRC_EINVAL, "%s: k = %d is not in 2 .. %d", fn, (int)k, COARSE_K_MAX);
    return VRC_OK;
}

vrc_result vrc__progressive_no_depth_out(const vrc_composite_options *opts, const char *fn)
{
    if (opts && opts->version >= 2 && opts->version <= VRC_COMPOSITE_OPTIONS_VERSION && opts->depth_out)
        return vrc__error(VRC_EUNSUPPORTED, "%s: no depth out from the progressive paths (depth_out is for "
                          "vrc_composite)", fn);
    return VRC_OK;
}

static int32_t coarse_side(int32_t side, int32_t k)
{
    return (side + k - 1) / k;
}

/* Composite the rays of `mode` (GRID, REST or GRID_ONLY) of the options'
 * rectangle: into `image` of the cache's size, or for GRID_ONLY into
 * `image` of the rectangle's grid size. */
static vrc_result composite_part(vrc_image *image, const vrc_cache *cache, const vrc_tf *tf, int32_t k,
                                 const vrc_composite_options *opts, uint32_t mode, const char *fn)
{
    vrc__composite_params params;
    vrc__composite_job job;
    vrc__tables tables;
    vrc__select sel;
    vrc_result rc;
    VRC__CHECK_ARG(image != NULL, "image");
    VRC__CHECK_ARG(cache != NULL, "cache");
    VRC__CHECK_ARG(tf != NULL, "tf");
    rc = check_k(k, fn);
    if (rc == VRC_OK) rc = vrc__progressive_no_depth_out(opts, fn);
    if (rc != VRC_OK) return rc;
    if (mode != VRC__SELECT_GRID_ONLY && (image->width != cache->width || image->height != cache->height))
        return vrc__error(VRC_EMISMATCH, "%s: image is %dx%d but the cache is %dx%d", fn, (int)image->width,
                          (int)image->height, (int)cache->width, (int)cache->height);
    rc = vrc__composite_setup(&job, &tables, &params, cache, tf, opts);
    if (rc != VRC_OK) return rc;
    if (job.preint) {
        vrc__tables_free(&tables);
        return vrc__error(VRC_EUNSUPPORTED, "%s: VRC_COMPOSITE_PRE_INTEGRATED is not supported by the progressive "
                          "passes (use vrc_composite)", fn);
    }
    if (mode == VRC__SELECT_GRID_ONLY &&
        (image->width != coarse_side(params.rect[2], k) || image->height != coarse_side(params.rect[3], k))) {
        vrc__tables_free(&tables);
        return vrc__error(VRC_EMISMATCH, "%s: the grid of a %dx%d rectangle at k = %d is %dx%d, not %dx%d", fn,
                          (int)params.rect[2], (int)params.rect[3], (int)k, (int)coarse_side(params.rect[2], k),
                          (int)coarse_side(params.rect[3], k), (int)image->width, (int)image->height);
    }
    memset(&sel, 0, sizeof sel);
    sel.mode = mode;
    sel.k = k;
    if (mode == VRC__SELECT_GRID_ONLY) {
        sel.grid = image->pixels;
        sel.grid_stride = image->width;
        job.pixels = NULL; /* the grid rays go through a scratch row */
        job.stride = 0;
    } else {
        job.pixels = image->pixels;
        job.stride = image->width;
    }
    rc = vrc__composite_select(&job, &params, &sel, NULL);
    vrc__tables_free(&tables);
    if (rc == VRC_OK) vrc__clear_error();
    return rc;
}

vrc_result vrc_composite_coarse(vrc_image *image, const vrc_cache *cache, const vrc_tf *tf, int32_t k,
                                const vrc_composite_options *opts)
{
    return composite_part(image, cache, tf, k, opts, VRC__SELECT_GRID, "vrc_composite_coarse");
}

vrc_result vrc_composite_coarse_grid(vrc_image *grid, const vrc_cache *cache, const vrc_tf *tf, int32_t k,
                                     const vrc_composite_options *opts)
{
    return composite_part(grid, cache, tf, k, opts, VRC__SELECT_GRID_ONLY, "vrc_composite_coarse_grid");
}

vrc_result vrc_composite_refine(vrc_image *image, const vrc_cache *cache, const vrc_tf *tf, int32_t k,
                                const vrc_composite_options *opts)
{
    return composite_part(image, cache, tf, k, opts, VRC__SELECT_REST, "vrc_composite_refine");
}

/* The host's depth of the whole view, one value per coarse ray: the pixel
 * its centre falls in, rows top-down. A depth of the camera's size read
 * as the coarse view's would cut each ray at another pixel's depth. */
static vrc_result coarse_depth(float **out, const vrc_build_options *o, const vrc_camera *camera,
                               const vrc_camera *small)
{
    const int32_t stride = o->depth_stride ? o->depth_stride : camera->width;
    int32_t x, y;
    float *d;
    *out = NULL;
    if (stride < camera->width)
        return vrc__error(VRC_EINVAL, "vrc_cache_build_coarse: depth stride %d is below the width %d", (int)stride,
                          (int)camera->width);
    d = (float *)vrc__malloc_array((size_t)small->width * (size_t)small->height, sizeof *d);
    if (!d) return vrc__error(VRC_ENOMEM, "vrc_cache_build_coarse: out of memory");
    for (y = 0; y < small->height; y++) {
        int32_t fy = (int32_t)(((double)y + 0.5) * camera->height / small->height), row;
        if (fy > camera->height - 1) fy = camera->height - 1;
        row = o->depth_flags & VRC_DEPTH_BOTTOM_UP ? camera->height - 1 - fy : fy;
        for (x = 0; x < small->width; x++) {
            int32_t fx = (int32_t)(((double)x + 0.5) * camera->width / small->width);
            if (fx > camera->width - 1) fx = camera->width - 1;
            d[(size_t)y * (size_t)small->width + (size_t)x] = o->depth[(size_t)row * (size_t)stride + (size_t)fx];
        }
    }
    *out = d;
    return VRC_OK;
}

vrc_result vrc_cache_build_coarse(vrc_cache **out, const vrc_volume *volume, const vrc_camera *camera, int32_t k,
                                  const vrc_build_options *opts)
{
    vrc_camera small;
    vrc_build_options o;
    float *depth = NULL;
    vrc_result rc;
    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(camera != NULL, "camera");
    rc = check_k(k, "vrc_cache_build_coarse");
    if (rc != VRC_OK) return rc;
    /* the same eye, basis and field of view at fewer pixels */
    small = *camera;
    small.width = coarse_side(camera->width, k);
    small.height = coarse_side(camera->height, k);
    if (camera->full_width) { /* a crop: its rays divide the whole view's size, so that shrinks too */
        if (camera->crop_x % k != 0 || camera->crop_y % k != 0)
            return vrc__error(VRC_EINVAL, "vrc_cache_build_coarse: the crop at (%d, %d) is not on the k = %d grid "
                              "of its whole view", (int)camera->crop_x, (int)camera->crop_y, (int)k);
        small.crop_x = camera->crop_x / k;
        small.crop_y = camera->crop_y / k;
        small.full_width = coarse_side(camera->full_width, k);
        small.full_height = coarse_side(camera->full_height, k);
    }
    if (!opts || opts->version < 2 || opts->version > VRC_BUILD_OPTIONS_VERSION || !opts->depth)
        return vrc_cache_build(out, volume, &small, opts); /* no depth in (or a version the build refuses) */
    /* depth in: the same options, with a depth of the coarse view */
    vrc__build_options_copy(&o, opts);
    if ((rc = coarse_depth(&depth, &o, camera, &small)) != VRC_OK) return rc;
    o.depth = depth;
    o.depth_flags &= ~(uint32_t)VRC_DEPTH_BOTTOM_UP;
    o.depth_stride = 0;
    rc = vrc_cache_build(out, volume, &small, &o);
    free(depth);
    return rc;
}

vrc_result vrc_composite_coarse_view(vrc_image *image, const vrc_cache *coarse, const vrc_tf *tf, int32_t k,
                                     const vrc_composite_options *opts)
{
    vrc_image *small = NULL;
    int32_t x, y, w, h;
    vrc_result rc;
    VRC__CHECK_ARG(image != NULL, "image");
    VRC__CHECK_ARG(coarse != NULL, "coarse");
    rc = check_k(k, "vrc_composite_coarse_view");
    if (rc == VRC_OK) rc = vrc__progressive_no_depth_out(opts, "vrc_composite_coarse_view");
    if (rc != VRC_OK) return rc;
    w = image->width;
    h = image->height;
    if (coarse->width != coarse_side(w, k) || coarse->height != coarse_side(h, k))
        return vrc__error(VRC_EMISMATCH, "vrc_composite_coarse_view: a %dx%d image at k = %d needs a %dx%d cache, not %dx%d",
                          (int)w, (int)h, (int)k, (int)coarse_side(w, k), (int)coarse_side(h, k), (int)coarse->width,
                          (int)coarse->height);
    if (opts && (opts->rect[2] || opts->rect[3] || opts->rect[0] || opts->rect[1]))
        return vrc__error(VRC_EINVAL, "vrc_composite_coarse_view: a rect is not supported");
    rc = vrc_image_create(&small, coarse->width, coarse->height);
    if (rc == VRC_OK) rc = vrc_composite(small, coarse, tf, opts);
    if (rc == VRC_OK) {
        for (y = 0; y < h; y++) {
            const float *src = small->pixels + 4 * (size_t)(y / k) * (size_t)small->width;
            float *dst = image->pixels + 4 * (size_t)y * (size_t)w;
            if (y % k == 0) {
                for (x = 0; x < w; x++) memcpy(dst + 4 * (size_t)x, src + 4 * (size_t)(x / k), 4 * sizeof(float));
            } else {
                memcpy(dst, dst - 4 * (size_t)w, 4 * sizeof(float) * (size_t)w); /* the row above, same source */
            }
        }
        vrc__clear_error();
    }
    vrc_image_free(small);
    return rc;
}
