/* lib/render_direct.c - the baseline raycaster: the cache's rays, samples,
 * quantization and shading, computed afresh on every call. Samples are
 * classified before they are shaded, as a good raycaster does. */
#include "internal.h"
#include "composite_step.h"
#include "gradient_classify.h"
#include "sampling.h"
#include "tf_preint.h"

#include <string.h>

#define VRC__BAND_ROWS 4

typedef struct direct_job {
    const vrc_volume *volume;
    const vrc_camera *camera;
    const vrc__store *store;
    vrc__store_params store_params;
    const vrc__tables *tables;
    const vrc__gm_tables *gm;  /* gradient.h: classified by density and gradient magnitude, or NULL */
    float gmag_scale;          /* 255 / gmax */
    const vrc__preint *preint;    /* VRC_COMPOSITE_PRE_INTEGRATED: pairs, else NULL */
    uint32_t flags, jitter_seed;  /* the build's VRC_BUILD_JITTER and seed */
    const vrc__depth_image *depth_in;  /* host.h: rays cut at the host's depth */
    const vrc__depth_image *depth_out; /* host.h: where opacity reaches the threshold */
    int post;                 /* VRC_MIX_POST: two accumulators */
    float mix_weight;
    double dt;
    float termination;
    float background[4];
    uint32_t air_q;
    uint32_t max_q;           /* the highest density level: 2^bits - 1 */
    const float *diffs;       /* the volume's central differences, or NULL: on the fly */
    const float *block_max;   /* the volume's block maxima, or NULL */
    float air_bound;          /* blocks at or below it are air */
    int32_t x0, x1, y0, y1;
    float *pixels;
    int32_t stride;
} direct_job;

/* The shading terms a cache of this storage would give the sample. */
static void direct_terms(const direct_job *job, const vrc__cell *cl, vrc__cell_memo *memo, float *d, float *s)
{
    float g[3];
    uint8_t rec[2];
    vrc__cell_gradient(job->volume, job->diffs, cl, memo, g);
    job->store->encode(&job->store_params, g, 1, rec);
    if (job->store->kind == VRC_STORAGE_REFLECTION_CUBE) {
        const float *t = job->tables->cube + 2 * (rec[0] | rec[1] << 8);
        *d = t[0];
        *s = t[1];
    } else {
        *d = vrc__unit_from_byte[rec[0]];
        *s = vrc__unit_from_byte[rec[1]];
    }
}

static void direct_ray(const direct_job *job, int32_t x, int32_t y, float *px)
{
    vrc__ray ray;
    vrc__acc acc = VRC__ACC_INIT, acc2 = VRC__ACC_INIT;
    int done1 = 0, done2 = !job->post;
    uint32_t k;
    const int shaded = job->store->bytes_per_sample != 0;
    const float *lut = job->tables->lut, *lut2 = job->tables->lut2;
    const vrc_volume *v = job->volume;
    vrc__cell_memo memo;
    vrc__block_walk walk;
    /* depth out: the cache's rule (composite_depth.c), from its float t0 */
    const float thr = job->depth_out->data ? job->depth_out->threshold : 2.0f;
    int hit = 0;
    double t_hit = 0.0, t0f;
    /* pre-integration: the front level of the next stored sample's pair
     * (UINT32_MAX at the ray's first sample: its own; air_q after air) */
    uint32_t front = UINT32_MAX;
    float pe[4];
    vrc__ray_setup_sampled(&ray, job->camera, v, job->dt, x, y, job->depth_in, job->flags, job->jitter_seed);
    t0f = (double)(float)ray.t0;
    vrc__cell_memo_reset(&memo);
    vrc__block_walk_init(&walk, &ray);
    for (k = ray.k0; k < ray.n; k++) {
        double p[3];
        vrc__cell cl;
        const float *e, *e2;
        float d = 1.0f, s = 0.0f, gm_e[4];
        uint32_t q;
        vrc__ray_point(&ray, k, p);
        vrc__cell_at(v, p, &cl);
        /* as the build: air blocks are skipped whole */
        if (job->block_max && vrc__cell_is_air(v, job->block_max, job->air_bound, &cl)) {
            k = vrc__ray_block_last(&ray, &walk, v, k, &cl);
            front = job->air_q;
            continue;
        }
        q = vrc__quantize_level(vrc__cell_density(v, &cl, &memo), job->max_q);
        if (q <= job->air_q) {
            front = job->air_q;
            continue;
        }
        if (job->preint) { /* doc/sampling-contract.md section 9 */
            e = vrc__preint_entry(job->preint, front == UINT32_MAX ? q : front, q, pe, job->max_q > 255);
            front = q;
        } else {
            e = lut + 4 * (size_t)q;
        }
        e2 = job->post ? lut2 + 4 * (size_t)q : e;
        if (job->gm) { /* as composite_loop_gm.h: by level and magnitude code (one TF) */
            float g[3];
            if (job->tables->visible_below[q + 1] == job->tables->visible_below[q]) continue;
            vrc__cell_gradient(v, job->diffs, &cl, &memo, g);
            e = e2 = vrc__gm_entry(job->gm, lut, q, vrc__gmag_code(g, job->gmag_scale), gm_e, job->gm->twod);
            if (!e) continue;
        }
        /* classified transparent: no need to shade */
        if (e[3] == 0.0f && (!job->post || e2[3] == 0.0f)) continue;
        if (shaded) direct_terms(job, &cl, &memo, &d, &s);
        if (!job->post) {
            float a0 = acc.a;
            int stop = shaded ? vrc__acc_add(&acc, e, d, s, job->termination)
                              : vrc__acc_add_unshaded(&acc, e, job->termination);
            if (!hit && e[3] != 0.0f) hit = vrc__depth_crossed(thr, a0, acc.a, t0f + (double)k * job->dt, job->dt, &t_hit);
            if (stop) break;
        } else {
            float a0 = acc.a;
            if (!done1 && e[3] != 0.0f) {
                done1 = shaded ? vrc__acc_add(&acc, e, d, s, job->termination)
                               : vrc__acc_add_unshaded(&acc, e, job->termination);
                if (!hit) hit = vrc__depth_crossed(thr, a0, acc.a, t0f + (double)k * job->dt, job->dt, &t_hit);
            }
            if (!done2 && e2[3] != 0.0f)
                done2 = shaded ? vrc__acc_add(&acc2, e2, d, s, job->termination)
                               : vrc__acc_add_unshaded(&acc2, e2, job->termination);
            if (done1 && done2) break;
        }
    }
    if (!job->post) vrc__acc_finish(&acc, job->background, px);
    else vrc__acc_finish_post(&acc, &acc2, job->background, job->mix_weight, px);
    if (job->depth_out->data)
        *vrc__depth_at(job->depth_out, job->camera, x, y) =
            (float)(hit ? vrc__depth_from_t(job->depth_out, job->camera, x, y, t_hit)
                        : vrc__depth_no_hit(job->depth_out, job->camera));
}

static vrc_result direct_band(void *ctx, size_t task, int worker)
{
    const direct_job *job = (const direct_job *)ctx;
    int32_t y0 = job->y0 + (int32_t)task * VRC__BAND_ROWS, y, x;
    int32_t y1 = y0 + VRC__BAND_ROWS < job->y1 ? y0 + VRC__BAND_ROWS : job->y1;
    (void)worker;
    for (y = y0; y < y1; y++)
        for (x = job->x0; x < job->x1; x++)
            direct_ray(job, x, y, job->pixels + 4 * ((size_t)y * (size_t)job->stride + (size_t)x));
    return VRC_OK;
}

vrc_result vrc_render_direct(vrc_image *image, const vrc_volume *volume, const vrc_camera *camera,
                             const vrc_tf *tf, const vrc_build_options *build_opts,
                             const vrc_composite_options *opts)
{
    VRC__CHECK_ARG(tf != NULL, "tf");
    return vrc__render_direct_any(image, volume, camera, tf, NULL, build_opts, opts);
}

vrc_result vrc__render_direct_any(vrc_image *image, const vrc_volume *volume, const vrc_camera *camera,
                                  const vrc_tf *tf, const vrc_tf2d *tf2d, const vrc_build_options *build_opts,
                                  const vrc_composite_options *opts)
{
    vrc__gm_tables gt;
    vrc_tf plain;
    float gmax = 0.0f;
    vrc__build_params bp;
    vrc__composite_params cp;
    vrc__tables tables;
    vrc__light cube_light;
    vrc__levels lv;
    direct_job job;
    vrc_result rc;

    VRC__CHECK_ARG(image != NULL, "image");
    VRC__CHECK_ARG(volume != NULL, "volume");
    VRC__CHECK_ARG(camera != NULL, "camera");
    if (image->width != camera->width || image->height != camera->height)
        return vrc__error(VRC_EMISMATCH, "vrc_render_direct: image is %dx%d but the camera is %dx%d",
                          (int)image->width, (int)image->height, (int)camera->width, (int)camera->height);
    rc = vrc__build_params_resolve(&bp, build_opts, volume);
    if (rc != VRC_OK) return rc;
    rc = vrc__composite_params_resolve(&cp, opts, camera->width, camera->height);
    if (rc == VRC_OK) rc = vrc__depth_check(&bp.depth_in, camera, 1, "vrc_render_direct");
    if (rc == VRC_OK) rc = vrc__depth_check(&cp.depth_out, camera, 0, "vrc_render_direct");
    if (rc == VRC_OK && cp.tf2 && cp.tf2->n_gop) /* as vrc_composite */
        rc = vrc__error(VRC_EUNSUPPORTED, "vrc_render_direct: gradient opacity takes one TF (no VRC_MIX_*)");
    if (rc == VRC_OK && (tf2d || tf->n_gop)) { /* gradient.h */
        rc = vrc__gm_check_options(&cp, "vrc_render_direct");
        if (rc == VRC_OK && !(bp.flags & VRC_BUILD_GRADIENT_MAGNITUDE))
            rc = vrc__error(VRC_EMISMATCH, "vrc_render_direct: gradient opacity and 2D TFs need "
                            "VRC_BUILD_GRADIENT_MAGNITUDE in the build options, as the cache would");
        if (rc == VRC_OK) rc = vrc__gradient_scale_check(volume, "vrc_render_direct");
        if (rc == VRC_OK) gmax = vrc__volume_gradient_max(volume, cp.threads);
    }
    if (rc != VRC_OK) return rc;
    /* as vrc_composite: the cube shades with the composite's light */
    vrc__light_setup(&cube_light, cp.has_shading ? &cp.shading : &bp.shading, camera->forward);
    /* the levels a cache built with these options would have */
    lv.levels = 1u << bp.density_bits;
    lv.air_q = bp.air_q;
    lv.window[0] = volume->window[0];
    lv.window[1] = volume->window[1];
    /* the scalar TF without its gradient function (a 2D TF: none) */
    plain = tf ? *tf : *vrc__tf_transparent();
    plain.gop = NULL;
    plain.n_gop = 0;
    rc = vrc__tables_make(&tables, &cp, &plain, bp.step, &lv, bp.storage, bp.cube_resolution, &cube_light);
    if (rc != VRC_OK) return rc;
    memset(&gt, 0, sizeof gt);
    if (tf2d) rc = vrc__gm_tables_2d(&gt, tf2d, bp.step, &lv, gmax);
    else if (tf->n_gop) rc = vrc__gm_tables_gop(&gt, tf, &lv, gmax);
    if (rc == VRC_OK && tf2d) { /* the levels visible at some magnitude */
        memcpy(tables.visible_below, gt.visible_below, ((size_t)lv.levels + 1) * sizeof(uint32_t));
    }
    if (rc != VRC_OK) {
        vrc__tables_free(&tables);
        return rc;
    }

    memset(&job, 0, sizeof job);
    job.volume = volume;
    job.camera = camera;
    job.store = vrc__store_for(bp.storage);
    vrc__light_setup(&job.store_params.light, &bp.shading, camera->forward);
    job.store_params.cube_resolution = bp.cube_resolution;
    job.tables = &tables;
    job.gm = tf2d || tf->n_gop ? &gt : NULL;
    job.gmag_scale = vrc__gmag_scale(gmax);
    job.preint = tables.preint;
    job.flags = bp.flags;
    job.jitter_seed = bp.jitter_seed;
    job.depth_in = &bp.depth_in;
    job.depth_out = &cp.depth_out;
    job.post = cp.mix == VRC_MIX_POST;
    job.mix_weight = cp.mix_weight;
    job.dt = bp.step * volume->min_spacing;
    job.termination = (float)cp.termination;
    memcpy(job.background, cp.background, sizeof job.background);
    job.air_q = bp.air_q;
    job.max_q = lv.levels - 1;
    /* the same kept data as the build, so the same samples at its speed */
    job.block_max = vrc__volume_block_max(volume);
    job.air_bound = vrc__air_density_bound(job.air_q, job.max_q);
    job.diffs = job.store->bytes_per_sample || job.gm ? vrc__volume_differences(volume, cp.threads) : NULL;
    job.x0 = cp.rect[0];
    job.x1 = cp.rect[0] + cp.rect[2];
    job.y0 = cp.rect[1];
    job.y1 = cp.rect[1] + cp.rect[3];
    job.pixels = image->pixels;
    job.stride = image->width;
    rc = vrc__parallel_for_on(cp.pool, cp.threads, ((size_t)cp.rect[3] + VRC__BAND_ROWS - 1) / VRC__BAND_ROWS, direct_band,
                           &job, bp.progress, bp.progress_payload);
    vrc__tables_free(&tables);
    vrc__gm_tables_free(&gt);
    if (rc != VRC_OK) return rc;
    vrc__clear_error();
    return VRC_OK;
}
