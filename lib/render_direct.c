/* lib/render_direct.c - the baseline raycaster: the cache's rays, samples,
 * quantization and shading, computed afresh on every call. */
#include "internal.h"
#include "composite_step.h"

#include <string.h>

#define VRC__BAND_ROWS 4

typedef struct direct_job {
    const vrc_volume *volume;
    const vrc_camera *camera;
    const vrc__store *store;
    vrc__light light;
    const float *lut;
    double dt;
    float termination;
    float background[4];
    uint32_t air_q;
    int32_t x0, x1, y0, y1;
    float *pixels;
    int32_t stride;
} direct_job;

static void direct_ray(const direct_job *job, int32_t x, int32_t y, float *px)
{
    vrc__ray ray;
    vrc__acc acc = { 0.0f, 0.0f, 0.0f, 0.0f };
    uint32_t k;
    const int shaded = job->store->bytes_per_sample != 0;
    vrc__ray_setup(&ray, job->camera, job->volume, job->dt, x, y);
    for (k = 0; k < ray.n; k++) {
        double p[3];
        const float *e;
        uint8_t q;
        vrc__ray_point(&ray, k, p);
        q = vrc__quantize_unit(vrc__volume_density(job->volume, p));
        if (q <= job->air_q) continue;
        e = job->lut + 4 * q;
        if (e[3] == 0.0f) continue; /* classified transparent: no need to shade */
        if (shaded) {
            float g[3];
            uint8_t terms[2];
            vrc__volume_gradient(job->volume, p, g);
            job->store->encode(&job->light, g, 1, terms);
            if (vrc__acc_add(&acc, e, vrc__unit_from_byte[terms[0]], vrc__unit_from_byte[terms[1]],
                             job->termination))
                break;
        } else if (vrc__acc_add_unshaded(&acc, e, job->termination)) {
            break;
        }
    }
    vrc__acc_finish(&acc, job->background, px);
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
    vrc__build_params bp;
    vrc__composite_params cp;
    direct_job job;
    float lut[4 * 256];
    vrc_result rc;
    double step;

    VRC__CHECK_ARG(image != NULL, "image");
    VRC__CHECK_ARG(volume != NULL, "volume");
    VRC__CHECK_ARG(camera != NULL, "camera");
    VRC__CHECK_ARG(tf != NULL, "tf");
    if (image->width != camera->width || image->height != camera->height)
        return vrc__error(VRC_EMISMATCH, "vrc_render_direct: image is %dx%d but the camera is %dx%d",
                          (int)image->width, (int)image->height, (int)camera->width, (int)camera->height);
    rc = vrc__build_params_resolve(&bp, build_opts);
    if (rc != VRC_OK) return rc;
    rc = vrc__composite_params_resolve(&cp, opts, camera->width, camera->height);
    if (rc != VRC_OK) return rc;

    step = bp.step;
    vrc__tf_classify(tf, step, 256, bp.air_q, lut);
    memset(&job, 0, sizeof job);
    job.volume = volume;
    job.camera = camera;
    job.store = vrc__store_for(bp.storage);
    vrc__light_setup(&job.light, &bp.shading, camera->forward);
    job.lut = lut;
    job.dt = step * volume->min_spacing;
    job.termination = (float)cp.termination;
    memcpy(job.background, cp.background, sizeof job.background);
    job.air_q = bp.air_q;
    job.x0 = cp.rect[0];
    job.x1 = cp.rect[0] + cp.rect[2];
    job.y0 = cp.rect[1];
    job.y1 = cp.rect[1] + cp.rect[3];
    job.pixels = image->pixels;
    job.stride = image->width;
    rc = vrc__parallel_for(cp.threads, ((size_t)cp.rect[3] + VRC__BAND_ROWS - 1) / VRC__BAND_ROWS,
                           direct_band, &job, NULL, NULL);
    if (rc != VRC_OK) return rc;
    vrc__clear_error();
    return VRC_OK;
}
