/* lib/gradient_magnitude.c - the gradient magnitude a cache stores: the
 * scale it is quantized with (the largest magnitude at the voxels) and
 * reading it back. */
#include "gradient_classify.h"
#include "sampling.h"
#include "segments.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct max_job {
    const vrc_volume *v;
    const float *diffs; /* kept differences, or NULL: from the voxels */
    float *slice_max;   /* [dims[2]] */
} max_job;

/* The world gradient of a voxel's central differences (index space, not
 * halved), as vrc__gradient_from maps them. */
static float voxel_magnitude(const vrc_volume *v, const float d[3])
{
    float g[3];
    int a;
    if (v->diagonal) {
        for (a = 0; a < 3; a++) g[a] = d[a] * (float)(0.5 / v->axis_scale[a]);
    } else {
        for (a = 0; a < 3; a++)
            g[a] = (float)(v->inv[a] * 0.5 * (double)d[0] + v->inv[3 + a] * 0.5 * (double)d[1] +
                           v->inv[6 + a] * 0.5 * (double)d[2]);
    }
    return sqrtf(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
}

/* The voxels whose magnitudes count along axis a: all of them, or a
 * brick's box [box_lo, box_hi] (its border voxels only lend neighbours:
 * their own differences, clamped at the brick's edge, are not the whole's). */
static void voxel_range(const vrc_volume *v, int a, int32_t *lo, int32_t *hi)
{
    *lo = 0;
    *hi = v->dims[a] - 1;
    if (v->has_region) {
        if (v->box_lo[a] - v->offset[a] > *lo) *lo = v->box_lo[a] - v->offset[a];
        if (v->box_hi[a] - v->offset[a] < *hi) *hi = v->box_hi[a] - v->offset[a];
    }
}

/* The largest magnitude at the voxels of slice z (0 outside the range). */
static float slice_max(const vrc_volume *v, const float *diffs, int32_t z)
{
    int32_t nx = v->dims[0], ny = v->dims[1], nz = v->dims[2], x, y, x_lo, x_hi, y_lo, y_hi, z_lo, z_hi;
    size_t sy = v->stride_y, sz = v->stride_z, slice = (size_t)z * sz;
    size_t z0 = (size_t)vrc__clampi(z - 1, nz - 1) * sz, z1 = (size_t)vrc__clampi(z + 1, nz - 1) * sz;
    float mx = 0.0f;
    voxel_range(v, 0, &x_lo, &x_hi);
    voxel_range(v, 1, &y_lo, &y_hi);
    voxel_range(v, 2, &z_lo, &z_hi);
    if (z < z_lo || z > z_hi) return 0.0f;
    for (y = y_lo; y <= y_hi; y++) {
        size_t row = (size_t)y * sy;
        size_t y0 = (size_t)vrc__clampi(y - 1, ny - 1) * sy, y1 = (size_t)vrc__clampi(y + 1, ny - 1) * sy;
        for (x = x_lo; x <= x_hi; x++) {
            float d[3], m;
            size_t i = slice + row + (size_t)x;
            if (diffs) {
                memcpy(d, diffs + 3 * i, sizeof d);
            } else {
                size_t x0 = (size_t)vrc__clampi(x - 1, nx - 1), x1 = (size_t)vrc__clampi(x + 1, nx - 1);
                d[0] = vrc__voxel_density(v, x1 + row + slice) - vrc__voxel_density(v, x0 + row + slice);
                d[1] = vrc__voxel_density(v, (size_t)x + y1 + slice) - vrc__voxel_density(v, (size_t)x + y0 + slice);
                d[2] = vrc__voxel_density(v, (size_t)x + row + z1) - vrc__voxel_density(v, (size_t)x + row + z0);
            }
            m = voxel_magnitude(v, d);
            if (m > mx) mx = m;
        }
    }
    return mx;
}

static vrc_result max_task(void *ctx, size_t task, int worker)
{
    const max_job *job = (const max_job *)ctx;
    (void)worker;
    job->slice_max[task] = slice_max(job->v, job->diffs, (int32_t)task);
    return VRC_OK;
}

float vrc__volume_gradient_max(const vrc_volume *v, int threads)
{
    vrc_volume *w = (vrc_volume *)v; /* derived once, the volume's own */
    if (__atomic_load_n(&v->gradient_max_done, __ATOMIC_ACQUIRE)) return v->gradient_max;
    pthread_mutex_lock(&w->derived_lock);
    if (!w->gradient_max_done) {
        max_job job;
        float mx = 0.0f;
        int32_t z;
        job.v = v;
        job.diffs = vrc__volume_differences_kept(v);
        job.slice_max = (float *)vrc__calloc((size_t)v->dims[2], sizeof(float));
        /* the same maximum whatever the threads: a max is exact */
        if (job.slice_max && vrc__parallel_for(threads, (size_t)v->dims[2], max_task, &job, NULL, NULL) == VRC_OK) {
            for (z = 0; z < v->dims[2]; z++)
                if (job.slice_max[z] > mx) mx = job.slice_max[z];
        } else { /* out of memory: one slice at a time */
            for (z = 0; z < v->dims[2]; z++) {
                float m = slice_max(v, job.diffs, z);
                if (m > mx) mx = m;
            }
        }
        free(job.slice_max);
        w->gradient_max = mx;
        __atomic_store_n(&w->gradient_max_done, 1, __ATOMIC_RELEASE);
    }
    pthread_mutex_unlock(&w->derived_lock);
    return v->gradient_max;
}

vrc_result vrc_volume_gradient_max(const vrc_volume *volume, double *gmax)
{
    VRC__CHECK_ARG(volume != NULL, "volume");
    VRC__CHECK_ARG(gmax != NULL, "gmax");
    *gmax = (double)vrc__volume_gradient_max(volume, vrc__resolve_threads(0));
    vrc__clear_error();
    return VRC_OK;
}

vrc_result vrc__gradient_scale_check(const vrc_volume *v, const char *fn)
{
    if (v->has_region && !v->gradient_max_set)
        return vrc__error(VRC_EUNSUPPORTED, "%s: a brick's gradient magnitudes need the whole volume's scale: "
                          "set it with vrc_volume_set_gradient_max", fn);
    return VRC_OK;
}

void vrc__volume_placement_changed(vrc_volume *v)
{
    if (!v->gradient_max_set) __atomic_store_n(&v->gradient_max_done, 0, __ATOMIC_RELEASE);
}

vrc_result vrc_volume_set_gradient_max(vrc_volume *volume, double gmax)
{
    VRC__CHECK_ARG(volume != NULL, "volume");
    if (!(gmax >= 0.0) || !isfinite(gmax) || gmax > (double)FLT_MAX)
        return vrc__error(VRC_EINVAL, "vrc_volume_set_gradient_max: gmax must be finite and >= 0, not %g", gmax);
    pthread_mutex_lock(&volume->derived_lock);
    volume->gradient_max = (float)gmax;
    volume->gradient_max_set = 1;
    __atomic_store_n(&volume->gradient_max_done, 1, __ATOMIC_RELEASE);
    pthread_mutex_unlock(&volume->derived_lock);
    vrc__clear_error();
    return VRC_OK;
}

vrc_result vrc_cache_gradient_max(const vrc_cache *cache, double *gmax)
{
    VRC__CHECK_ARG(cache != NULL, "cache");
    VRC__CHECK_ARG(gmax != NULL, "gmax");
    if (!cache->gmag)
        return vrc__error(VRC_EMISMATCH, "vrc_cache_gradient_max: the cache was built without "
                          "VRC_BUILD_GRADIENT_MAGNITUDE");
    *gmax = (double)cache->gmag_max;
    vrc__clear_error();
    return VRC_OK;
}

vrc_result vrc_cache_read_ray_gm(const vrc_cache *cache, int32_t x, int32_t y, uint32_t *index, uint16_t *density,
                                 uint8_t *record, uint8_t *gmag, size_t capacity, size_t *count)
{
    vrc__seg sg;
    size_t out = 0;
    vrc_result rc = vrc_cache_read_ray16(cache, x, y, index, density, record, capacity, count);
    if (rc != VRC_OK || !gmag) return rc;
    if (!cache->gmag)
        return vrc__error(VRC_EMISMATCH, "vrc_cache_read_ray_gm: the cache was built without "
                          "VRC_BUILD_GRADIENT_MAGNITUDE");
    /* the samples in ray order: every segment visited */
    vrc__seg_start(&sg, cache, (size_t)y * (size_t)cache->width + (size_t)x, cache->encoding == VRC_ENCODING_PACKED);
    while (vrc__seg_next_any(&sg, vrc__all_visible())) {
        memcpy(gmag + out, cache->gmag + sg.first, sg.n);
        out += sg.n;
    }
    vrc__clear_error();
    return VRC_OK;
}
