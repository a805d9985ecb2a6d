/* lib/raycast.c - rays of a camera, clipped to the volume's box.
 *
 * Cameras live in world space; sampling runs in voxel-index space. A ray is
 * carried into index space through the inverse of the volume's
 * index-to-world matrix, with t kept as world distance, so the step and the
 * opacity correction do not depend on the orientation. For a diagonal
 * matrix (the default convention, and axis flips) the clipping runs per
 * axis in world units exactly as it always has; any other matrix clips
 * against the index box [0, n-1]. */
#include "internal.h"
#include "sampling.h"

#include <math.h>

/* Clip [*tmin, *tmax] to the slab lo <= o + t d <= hi; 0 if the ray misses. */
static int clip_slab(double o, double d, double lo, double hi, double *tmin, double *tmax)
{
    if (d == 0.0) return !(o < lo || o > hi);
    {
        double t1 = (lo - o) / d, t2 = (hi - o) / d;
        if (t1 > t2) { double t = t1; t1 = t2; t2 = t; }
        if (t1 > *tmin) *tmin = t1;
        if (t2 < *tmax) *tmax = t2;
    }
    return 1;
}

void vrc__ray_setup(vrc__ray *ray, const vrc_camera *camera, const vrc_volume *volume, double dt,
                    int32_t px, int32_t py)
{
    double o[3], d[3], tmin = 0.0, tmax = 1e300;
    int a;
    vrc_camera_ray(camera, (double)px + 0.5, (double)py + 0.5, o, d);
    const int32_t *dims = volume->geo_dims; /* the whole's box for a region */
    ray->dt = dt;
    ray->n = 0;
    ray->t0 = 0;
    ray->k0 = 0;
    for (a = 0; a < 3; a++) ray->shift[a] = (double)volume->offset[a];
    ray->t_exit = 0;
    for (a = 0; a < 3; a++) o[a] -= volume->center[a]; /* exact for the default centre 0 */
    if (volume->diagonal) {
        for (a = 0; a < 3; a++) {
            /* voxel-index coordinates; t stays world distance */
            double half = 0.5 * (double)(dims[a] - 1), s = volume->axis_scale[a];
            double ext = half * fabs(s);
            ray->origin[a] = o[a] / s + half;
            ray->dir[a] = d[a] / s;
            if (!clip_slab(o[a], d[a], -ext, ext, &tmin, &tmax)) return;
        }
    } else {
        for (a = 0; a < 3; a++) {
            const double *r = volume->inv + 3 * a;
            double half = 0.5 * (double)(dims[a] - 1);
            ray->origin[a] = r[0] * o[0] + r[1] * o[1] + r[2] * o[2] + half;
            ray->dir[a] = r[0] * d[0] + r[1] * d[1] + r[2] * d[2];
        }
        for (a = 0; a < 3; a++)
            if (!clip_slab(ray->origin[a], ray->dir[a], 0.0, (double)(dims[a] - 1), &tmin, &tmax))
                return;
    }
    if (!(tmax >= tmin)) return;
    {
        double n = floor((tmax - tmin) / dt) + 1.0;
        ray->t0 = tmin;
        ray->t_exit = tmax;
        ray->n = n > (double)VRC__MAX_RAY_SAMPLES ? VRC__MAX_RAY_SAMPLES : (uint32_t)n;
    }
    if (volume->has_region) vrc__ray_clip_region(ray, volume);
}

/* The ray's samples in a block: each coordinate of vrc__ray_point is a
 * monotone function of k (every operation rounds monotonically), and so is
 * the cell and block it falls in, so when samples k and k2 share a block
 * every sample between them does too. The exit is estimated from the
 * block's faces and then checked on the sample itself. */
static int same_block(const vrc_volume *v, const vrc__ray *ray, uint32_t k, const vrc__cell *c)
{
    double p[3];
    vrc__cell d;
    vrc__ray_point(ray, k, p);
    vrc__cell_at(v, p, &d);
    return (d.i >> VRC__BLOCK_SHIFT) == (c->i >> VRC__BLOCK_SHIFT) &&
           (d.j >> VRC__BLOCK_SHIFT) == (c->j >> VRC__BLOCK_SHIFT) &&
           (d.k >> VRC__BLOCK_SHIFT) == (c->k >> VRC__BLOCK_SHIFT);
}

void vrc__block_walk_init(vrc__block_walk *w, const vrc__ray *ray)
{
    int a;
    for (a = 0; a < 3; a++) w->inv_dir[a] = ray->dir[a] != 0.0 ? 1.0 / ray->dir[a] : 0.0;
    w->inv_dt = 1.0 / ray->dt;
}

uint32_t vrc__ray_block_last(const vrc__ray *ray, const vrc__block_walk *w, const vrc_volume *v, uint32_t k,
                             const vrc__cell *c)
{
    int32_t cell[3];
    double t_exit = 1e300, steps;
    uint32_t k2;
    int a;
    cell[0] = c->i;
    cell[1] = c->j;
    cell[2] = c->k;
    for (a = 0; a < 3; a++) {
        int32_t b = cell[a] >> VRC__BLOCK_SHIFT, last = (v->dims[a] - 2) >> VRC__BLOCK_SHIFT;
        double d = ray->dir[a], face, t;
        if (d > 0 && b < last) face = (double)((b + 1) << VRC__BLOCK_SHIFT);
        else if (d < 0 && b > 0) face = (double)(b << VRC__BLOCK_SHIFT);
        else continue; /* clamping keeps the ray in this block along a */
        t = (face + ray->shift[a] - ray->origin[a]) * w->inv_dir[a]; /* an estimate: checked below */
        if (t < t_exit) t_exit = t;
    }
    steps = (t_exit - ray->t0) * w->inv_dt; /* truncated below: floor for what passes */
    if (!(steps >= (double)k + 1.0)) return k;
    k2 = steps >= (double)(ray->n - 1) ? ray->n - 1 : (uint32_t)steps;
    if (same_block(v, ray, k2, c)) return k2;
    if (k2 > k + 1 && same_block(v, ray, k2 - 1, c)) return k2 - 1;
    return k;
}
