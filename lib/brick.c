/* lib/brick.c - a volume that is a brick of a larger one (vrc/distributed.h).
 *
 * A brick casts the whole's rays: raycast.c sets them up against the
 * whole's box (geo_dims), so t0, dt and every sample's whole index point
 * are the whole's. Here a ray is then cut to the samples inside the
 * brick's box. Each coordinate of a sample point is a monotone function of
 * its index k (every operation rounds monotonically), so the samples inside
 * the box along an axis are one run of indices, found by bisection on the
 * very points the samples use; the brick's run is the intersection of the
 * three. The point minus the brick's integer offset is exact inside the box
 * (both are non-negative and the offset is at most the point), so cells and
 * fractions equal the whole's; the one-voxel border makes the corners'
 * central differences the whole's too. */
#include "internal.h"

#include <math.h>
#include <string.h>

vrc_result vrc_volume_region_init(vrc_volume_region *region, uint32_t version)
{
    static const vrc_volume_region defaults = VRC_VOLUME_REGION_INIT;
    vrc_result rc;
    VRC__CHECK_ARG(region != NULL, "region");
    rc = vrc__check_version(version, VRC_VOLUME_REGION_VERSION, "vrc_volume_region");
    if (rc != VRC_OK) return rc;
    *region = defaults;
    vrc__clear_error();
    return VRC_OK;
}

static vrc_result check_region(const vrc_volume *v, const vrc_volume_region *r)
{
    int a;
    if (r->flags != 0)
        return vrc__error(VRC_EINVAL, "vrc_volume_set_region: unknown flags 0x%x", (unsigned)r->flags);
    for (a = 0; a < 3; a++) {
        int64_t n = r->whole_dims[a], off = r->offset[a], lo = r->box_lo[a], hi = r->box_hi[a];
        int64_t need_lo = lo - 1 < 0 ? 0 : lo - 1, need_hi = hi + 1 > n - 1 ? n - 1 : hi + 1;
        if (n < 2)
            return vrc__error(VRC_EINVAL, "vrc_volume_set_region: whole_dims[%d] = %d (each must be >= 2)", a, (int)n);
        if (off < 0 || off + v->dims[a] > n)
            return vrc__error(VRC_EINVAL, "vrc_volume_set_region: axis %d: voxels %d..%d are outside the whole's 0..%d",
                              a, (int)off, (int)(off + v->dims[a] - 1), (int)(n - 1));
        if (lo < 0 || hi > n - 1 || lo >= hi)
            return vrc__error(VRC_EINVAL, "vrc_volume_set_region: axis %d: box [%d, %d) is not inside 0..%d or empty", a,
                              (int)lo, (int)hi, (int)(n - 1));
        if (need_lo < off || need_hi > off + v->dims[a] - 1)
            return vrc__error(VRC_EINVAL, "vrc_volume_set_region: axis %d: box [%d, %d) needs voxels %d..%d (its one-voxel "
                              "border), the volume has %d..%d", a, (int)lo, (int)hi, (int)need_lo, (int)need_hi,
                              (int)off, (int)(off + v->dims[a] - 1));
    }
    return VRC_OK;
}

vrc_result vrc_volume_set_region(vrc_volume *v, const vrc_volume_region *r)
{
    vrc_volume_geometry g = VRC_VOLUME_GEOMETRY_INIT;
    vrc_result rc;
    VRC__CHECK_ARG(v != NULL, "volume");
    VRC__CHECK_ARG(r != NULL, "region");
    rc = vrc__check_version(r->version, VRC_VOLUME_REGION_VERSION, "vrc_volume_region");
    if (rc != VRC_OK) return rc;
    if ((rc = vrc__volume_check_unheld(v, "vrc_volume_set_region")) != VRC_OK) return rc;
    if (v->has_model)
        return vrc__error(VRC_EUNSUPPORTED, "vrc_volume_set_region: the volume has a model matrix");
    rc = check_region(v, r);
    if (rc != VRC_OK) return rc;
    /* an oriented volume keeps its origin (the whole's voxel 0): its
     * centre moves to the whole box's */
    if (v->oriented) vrc_volume_get_geometry(v, &g);
    memcpy(v->geo_dims, r->whole_dims, sizeof v->geo_dims);
    memcpy(v->offset, r->offset, sizeof v->offset);
    memcpy(v->box_lo, r->box_lo, sizeof v->box_lo);
    memcpy(v->box_hi, r->box_hi, sizeof v->box_hi);
    v->has_region = 1;
    vrc__volume_placement_changed(v); /* its voxels to count are now its box's */
    if (v->oriented) return vrc_volume_set_geometry(v, &g);
    vrc__clear_error();
    return VRC_OK;
}

/* The first k in [lo, hi] where `inside` holds for sample k's coordinate
 * on axis a, for a predicate false then true along k (hi: none). */
static uint32_t first_inside(const vrc__ray *ray, int a, double bound, int above, uint32_t lo, uint32_t hi)
{
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2;
        double p[3];
        int in;
        vrc__ray_point_whole(ray, mid, p);
        in = above ? p[a] >= bound : p[a] < bound;
        if (in) hi = mid;
        else lo = mid + 1;
    }
    return lo;
}

void vrc__ray_clip_region(vrc__ray *ray, const vrc_volume *v)
{
    uint32_t k0 = 0, k1 = ray->n;
    int a;
    for (a = 0; a < 3 && k0 < k1; a++) {
        int lo_open = v->box_lo[a] == 0, hi_open = v->box_hi[a] == v->geo_dims[a] - 1;
        double lo = (double)v->box_lo[a], hi = (double)v->box_hi[a], d = ray->dir[a];
        if (d > 0) { /* x grows with k: from the first x >= lo to before the first x >= hi */
            uint32_t s = lo_open ? 0 : first_inside(ray, a, lo, 1, 0, ray->n);
            uint32_t e = hi_open ? ray->n : first_inside(ray, a, hi, 1, 0, ray->n);
            if (s > k0) k0 = s;
            if (e < k1) k1 = e;
        } else if (d < 0) { /* x falls: from the first x < hi to before the first x < lo */
            uint32_t s = hi_open ? 0 : first_inside(ray, a, hi, 0, 0, ray->n);
            uint32_t e = lo_open ? ray->n : first_inside(ray, a, lo, 0, 0, ray->n);
            if (s > k0) k0 = s;
            if (e < k1) k1 = e;
        } else {
            double p[3];
            vrc__ray_point_whole(ray, 0, p);
            if (!((lo_open || p[a] >= lo) && (hi_open || p[a] < hi))) k1 = 0;
        }
    }
    if (k0 >= k1) { /* none: an empty run (n 0 only when the first sample is past the box already) */
        ray->k0 = k1;
        ray->n = k1;
    } else {
        ray->k0 = k0;
        ray->n = k1;
    }
}

vrc_result vrc_brick_entry(double *entry, int32_t stride, const vrc_volume *brick, const vrc_camera *camera,
                           const vrc_build_options *opts)
{
    vrc__build_params params;
    vrc__depth_image no_depth;
    double dt;
    int32_t x, y, w, h;
    vrc_result rc;
    VRC__CHECK_ARG(entry != NULL, "entry");
    VRC__CHECK_ARG(brick != NULL, "brick");
    VRC__CHECK_ARG(camera != NULL, "camera");
    w = vrc_camera_width(camera);
    h = vrc_camera_height(camera);
    if (stride == 0) stride = w;
    if (stride < w)
        return vrc__error(VRC_EINVAL, "vrc_brick_entry: stride %d is below the width %d", (int)stride, (int)w);
    rc = vrc__build_params_resolve(&params, opts, brick);
    if (rc != VRC_OK) return rc;
    dt = params.step * brick->min_spacing;
    memset(&no_depth, 0, sizeof no_depth);
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            vrc__ray ray;
            vrc__ray_setup_sampled(&ray, camera, brick, dt, x, y, &no_depth, params.flags, params.jitter_seed);
            entry[(size_t)y * (size_t)stride + (size_t)x] =
                ray.n > ray.k0 ? ray.t0 + (double)ray.k0 * ray.dt : HUGE_VAL;
        }
    vrc__clear_error();
    return VRC_OK;
}
