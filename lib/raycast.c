/* lib/raycast.c - rays of a camera, clipped to the volume's box. */
#include "internal.h"

#include <math.h>

void vrc__ray_setup(vrc__ray *ray, const vrc_camera *camera, const vrc_volume *volume, double dt,
                    int32_t px, int32_t py)
{
    double o[3], d[3], tmin = 0.0, tmax = 1e300;
    int a;
    vrc_camera_ray(camera, (double)px + 0.5, (double)py + 0.5, o, d);
    ray->dt = dt;
    ray->n = 0;
    ray->t0 = 0;
    for (a = 0; a < 3; a++) {
        /* voxel-index coordinates; t stays world distance */
        double half = 0.5 * (double)(volume->dims[a] - 1);
        double lo = -half * volume->spacing[a], hi = half * volume->spacing[a];
        ray->origin[a] = o[a] / volume->spacing[a] + half;
        ray->dir[a] = d[a] / volume->spacing[a];
        if (d[a] == 0.0) {
            if (o[a] < lo || o[a] > hi) return;
        } else {
            double t1 = (lo - o[a]) / d[a], t2 = (hi - o[a]) / d[a];
            if (t1 > t2) { double t = t1; t1 = t2; t2 = t; }
            if (t1 > tmin) tmin = t1;
            if (t2 < tmax) tmax = t2;
        }
    }
    if (!(tmax >= tmin)) return;
    {
        double n = floor((tmax - tmin) / dt) + 1.0;
        ray->t0 = tmin;
        ray->n = n > (double)VRC__MAX_RAY_SAMPLES ? VRC__MAX_RAY_SAMPLES : (uint32_t)n;
    }
}

void vrc__ray_point(const vrc__ray *ray, uint32_t k, double p[3])
{
    double t = ray->t0 + (double)k * ray->dt;
    p[0] = ray->origin[0] + t * ray->dir[0];
    p[1] = ray->origin[1] + t * ray->dir[1];
    p[2] = ray->origin[2] + t * ray->dir[2];
}
