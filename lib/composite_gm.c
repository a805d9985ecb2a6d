/* lib/composite_gm.c - vrc_composite of a TF with gradient opacity, and
 * vrc_composite_tf2d: the job of vrc_composite with gradient tables, run
 * by the stores' gradient loops (composite_loop_gm.h). */
#include "gradient_classify.h"

#include <string.h>

#define VRC__BAND_ROWS 4 /* as composite.c */

typedef struct gm_task {
    const vrc__composite_job *job;
    const vrc__store *store;
    int32_t y0;
    int32_t y1;
} gm_task;

static vrc_result gm_band(void *ctx, size_t task, int worker)
{
    const gm_task *t = (const gm_task *)ctx;
    int32_t y0 = t->y0 + (int32_t)task * VRC__BAND_ROWS;
    int32_t y1 = y0 + VRC__BAND_ROWS < t->y1 ? y0 + VRC__BAND_ROWS : t->y1;
    (void)worker;
    t->store->composite_rows(t->job, y0, y1);
    return VRC_OK;
}

/* What neither path supports with gradient classification. */
vrc_result vrc__gm_check_options(const vrc__composite_params *p, const char *fn)
{
    if (p->mix != VRC_MIX_NONE)
        return vrc__error(VRC_EUNSUPPORTED, "%s: gradient opacity and 2D TFs take one TF (no VRC_MIX_*)", fn);
    if (p->depth_out.data)
        return vrc__error(VRC_EUNSUPPORTED, "%s: no depth out with gradient opacity or a 2D TF", fn);
    if (p->pre_integrated)
        return vrc__error(VRC_EUNSUPPORTED, "%s: gradient opacity and 2D TFs are not pre-integrated "
                          "(VRC_COMPOSITE_PRE_INTEGRATED)", fn);
    return VRC_OK;
}

vrc_result vrc__composite_gm(vrc_image *image, const vrc_cache *cache, const vrc_tf *tf, const vrc_tf2d *tf2d,
                             const vrc_composite_options *opts)
{
    const char *fn = tf2d ? "vrc_composite_tf2d" : "vrc_composite";
    vrc__composite_params params;
    vrc__composite_job job;
    vrc__tables tables;
    vrc__gm_tables gt;
    vrc__levels lv;
    vrc_tf plain;
    gm_task task;
    vrc_result rc;

    if (image->width != cache->width || image->height != cache->height)
        return vrc__error(VRC_EMISMATCH, "%s: image is %dx%d but the cache is %dx%d", fn, (int)image->width,
                          (int)image->height, (int)cache->width, (int)cache->height);
    if (!cache->gmag)
        return vrc__error(VRC_EMISMATCH, "%s: the cache has no gradient magnitudes: build it with "
                          "VRC_BUILD_GRADIENT_MAGNITUDE", fn);
    /* the scalar TF without its gradient function: the tables of vrc_composite */
    plain = tf ? *tf : *vrc__tf_transparent();
    plain.gop = NULL;
    plain.n_gop = 0;
    rc = vrc__composite_setup(&job, &tables, &params, cache, &plain, opts);
    if (rc != VRC_OK) return rc;
    rc = vrc__gm_check_options(&params, fn);
    if (rc != VRC_OK) {
        vrc__tables_free(&tables);
        return rc;
    }
    vrc__cache_levels(&lv, cache);
    if (tf2d) {
        rc = vrc__gm_tables_2d(&gt, tf2d, cache->step, &lv, cache->gmag_max);
        if (rc == VRC_OK) job.visible_below = gt.visible_below;
    } else {
        rc = vrc__gm_tables_gop(&gt, tf, &lv, cache->gmag_max);
    }
    if (rc != VRC_OK) {
        vrc__tables_free(&tables);
        return rc;
    }
    job.gm = &gt;
    job.pixels = image->pixels;
    job.stride = image->width;
    task.job = &job;
    task.store = vrc__store_for(cache->storage);
    task.y0 = params.rect[1];
    task.y1 = params.rect[1] + params.rect[3];
    rc = vrc__parallel_for_on(params.pool, params.threads, ((size_t)params.rect[3] + VRC__BAND_ROWS - 1) / VRC__BAND_ROWS, gm_band,
                           &task, NULL, NULL);
    vrc__gm_tables_free(&gt);
    vrc__tables_free(&tables);
    if (rc != VRC_OK) return rc;
    vrc__clear_error();
    return VRC_OK;
}

vrc_result vrc_composite_tf2d(vrc_image *image, const vrc_cache *cache, const vrc_tf2d *tf,
                              const vrc_composite_options *opts)
{
    VRC__CHECK_ARG(image != NULL, "image");
    VRC__CHECK_ARG(cache != NULL, "cache");
    VRC__CHECK_ARG(tf != NULL, "tf");
    return vrc__composite_gm(image, cache, NULL, tf, opts);
}

vrc_result vrc_render_direct_tf2d(vrc_image *image, const vrc_volume *volume, const vrc_camera *camera,
                                  const vrc_tf2d *tf, const vrc_build_options *build_opts,
                                  const vrc_composite_options *opts)
{
    VRC__CHECK_ARG(tf != NULL, "tf");
    return vrc__render_direct_any(image, volume, camera, NULL, tf, build_opts, opts);
}
