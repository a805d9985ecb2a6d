/* lib/depth.c - the host's depth images: where depth in cuts a ray, and
 * how a distance along a ray becomes a depth out value.
 *
 * Depth in acts in one place, vrc__ray_setup_depth, which the build and
 * the direct raycaster both call, so a depth-limited cache still composites
 * to the direct image bit for bit. A depth-limited cache needs nothing
 * more: the samples behind the depth were never stored. */
#include "internal.h"

#include <math.h>

/* The float of pixel (x, y) in a depth image of the camera's size. */
static size_t depth_index(const vrc__depth_image *d, const vrc_camera *camera, int32_t x, int32_t y)
{
    int32_t row = d->flags & VRC_DEPTH_BOTTOM_UP ? camera->height - 1 - y : y;
    size_t stride = d->stride ? (size_t)d->stride : (size_t)camera->width;
    return (size_t)row * stride + (size_t)x;
}

vrc_result vrc__depth_check(const vrc__depth_image *d, const vrc_camera *camera, int is_input, const char *fn)
{
    int32_t x, y;
    if (!d->data) return VRC_OK;
    if (d->convention == VRC_DEPTH_BUFFER && !camera->from_matrices)
        return vrc__error(VRC_EINVAL, "%s: a depth image in depth buffer values needs a camera from "
                          "vrc_camera_from_matrices (or use VRC_DEPTH_DISTANCE)", fn);
    if (d->stride != 0 && d->stride < camera->width)
        return vrc__error(VRC_EINVAL, "%s: depth stride %d is below the width %d", fn, (int)d->stride,
                          (int)camera->width);
    if (is_input)
        for (y = 0; y < camera->height; y++)
            for (x = 0; x < camera->width; x++)
                if (isnan(d->data[depth_index(d, camera, x, y)]))
                    return vrc__error(VRC_EINVAL, "%s: the depth of pixel (%d, %d) is NaN", fn, (int)x, (int)y);
    return VRC_OK;
}

void vrc__ray_setup_depth(vrc__ray *ray, const vrc_camera *camera, const vrc_volume *volume, double dt,
                          int32_t px, int32_t py, const vrc__depth_image *depth_in)
{
    vrc__ray_setup(ray, camera, volume, dt, px, py);
    vrc__ray_cut_depth(ray, camera, px, py, depth_in);
}

void vrc__ray_cut_depth(vrc__ray *ray, const vrc_camera *camera, int32_t px, int32_t py,
                        const vrc__depth_image *depth_in)
{
    double depth, t, n;
    if (!depth_in->data || ray->n == 0) return;
    depth = (double)depth_in->data[depth_index(depth_in, camera, px, py)];
    if (depth_in->convention == VRC_DEPTH_DISTANCE) {
        t = depth;
    } else {
        double o[3], d[3], far_b = camera->depth_range == VRC_DEPTH_RANGE_ZERO_TO_ONE ? camera->ndc_far
                                                                                       : 0.5 * camera->ndc_far + 0.5;
        /* the far plane (the cleared buffer) or beyond: the ray stays whole */
        if (far_b == 0.0 ? depth <= 0.0 : depth >= far_b) return;
        vrc_camera_ray(camera, (double)px + 0.5, (double)py + 0.5, o, d);
        t = vrc__camera_t_of_depth(camera, (double)px + 0.5, (double)py + 0.5, depth, o, d);
    }
    /* keep samples t0 + k dt <= t, counted as the box clip counts them */
    if (!(t >= ray->t0)) {
        ray->n = 0;
        return;
    }
    n = floor((t - ray->t0) / ray->dt) + 1.0;
    if (n < (double)ray->n) ray->n = (uint32_t)n;
}

float *vrc__depth_at(const vrc__depth_image *d, const vrc_camera *camera, int32_t x, int32_t y)
{
    return d->data + depth_index(d, camera, x, y);
}

double vrc__depth_no_hit(const vrc__depth_image *d, const vrc_camera *camera)
{
    if (d->flags & VRC_DEPTH_NO_HIT_SET) return d->no_hit;
    if (d->convention == VRC_DEPTH_DISTANCE) return HUGE_VAL;
    /* the far plane's depth buffer value */
    return camera->depth_range == VRC_DEPTH_RANGE_ZERO_TO_ONE ? camera->ndc_far : 0.5 * camera->ndc_far + 0.5;
}

double vrc__depth_from_t(const vrc__depth_image *d, const vrc_camera *camera, int32_t x, int32_t y, double t)
{
    double o[3], dir[3], p[3];
    int a;
    if (d->convention == VRC_DEPTH_DISTANCE) return t;
    vrc_camera_ray(camera, (double)x + 0.5, (double)y + 0.5, o, dir);
    for (a = 0; a < 3; a++) p[a] = o[a] + t * dir[a];
    return vrc__camera_depth_of_point(camera, p);
}
