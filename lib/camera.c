/* lib/camera.c - look-at and orbit cameras, their matrices and rays. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define VRC__PI 3.14159265358979323846

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static int normalize3(double v[3])
{
    double len = sqrt(dot3(v, v));
    if (!(len > 1e-12) || !isfinite(len)) return 0;
    v[0] /= len;
    v[1] /= len;
    v[2] /= len;
    return 1;
}

/* The frozen layout of version 1 (before roll_degrees): a caller built
 * against it passes this much memory and no more. */
typedef struct camera_options_v1 {
    uint32_t version, projection;
    int32_t width, height;
    double fovy_degrees, ortho_height;
} camera_options_v1;

static vrc_result resolve_options(vrc_camera_options *o, const vrc_camera_options *opts)
{
    static const vrc_camera_options defaults = VRC_CAMERA_OPTIONS_INIT;
    vrc_result rc;
    if (!opts) opts = &defaults;
    rc = vrc__check_version(opts->version, VRC_CAMERA_OPTIONS_VERSION, "vrc_camera_options");
    if (rc != VRC_OK) return rc;
    *o = defaults;
    if (opts->version == 1) memcpy(o, opts, sizeof(camera_options_v1));
    else *o = *opts;
    o->version = VRC_CAMERA_OPTIONS_VERSION;
    if (o->projection > VRC_PROJECTION_ORTHOGRAPHIC)
        return vrc__error(VRC_EINVAL, "vrc_camera_options: unknown projection %u", (unsigned)o->projection);
    if (o->width < 0 || o->height < 0)
        return vrc__error(VRC_EINVAL, "vrc_camera_options: negative image size %dx%d", (int)o->width,
                          (int)o->height);
    if (o->width == 0) o->width = 512;
    if (o->height == 0) o->height = o->width;
    if (o->width > VRC__MAX_IMAGE_SIDE || o->height > VRC__MAX_IMAGE_SIDE)
        return vrc__error(VRC_ELIMIT, "vrc_camera_options: image %dx%d exceeds %d pixels a side",
                          (int)o->width, (int)o->height, VRC__MAX_IMAGE_SIDE);
    if (o->fovy_degrees == 0.0) o->fovy_degrees = 30.0;
    if (!(o->fovy_degrees > 0 && o->fovy_degrees < 180))
        return vrc__error(VRC_EINVAL, "vrc_camera_options: fovy_degrees %g outside (0, 180)", opts->fovy_degrees);
    if (!(o->ortho_height >= 0 && o->ortho_height < 1e30))
        return vrc__error(VRC_EINVAL, "vrc_camera_options: ortho_height %g must be >= 0 and below 1e30",
                          opts->ortho_height);
    if (!(o->roll_degrees >= -3600 && o->roll_degrees <= 3600))
        return vrc__error(VRC_EINVAL, "vrc_camera_options: roll_degrees %g outside [-3600, 3600]", o->roll_degrees);
    return VRC_OK;
}

vrc_result vrc_camera_look_at(vrc_camera **out, const double eye[3], const double target[3],
                              const double up[3], const vrc_camera_options *opts)
{
    vrc_camera_options o;
    vrc_camera *c;
    double f[3], r[3], u[3], dist;
    vrc_result rc;
    int a;

    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(eye != NULL, "eye");
    VRC__CHECK_ARG(target != NULL, "target");
    VRC__CHECK_ARG(up != NULL, "up");
    rc = resolve_options(&o, opts);
    if (rc != VRC_OK) return rc;
    for (a = 0; a < 3; a++) {
        if (!isfinite(eye[a]) || !isfinite(target[a]) || !isfinite(up[a]))
            return vrc__error(VRC_EINVAL, "vrc_camera_look_at: eye, target and up must be finite");
        f[a] = target[a] - eye[a];
        u[a] = up[a];
    }
    dist = sqrt(dot3(f, f));
    if (!normalize3(f)) return vrc__error(VRC_EINVAL, "vrc_camera_look_at: eye and target coincide");
    if (!normalize3(u)) return vrc__error(VRC_EINVAL, "vrc_camera_look_at: up is zero");
    cross3(f, u, r);
    if (!(sqrt(dot3(r, r)) > 1e-9) || !normalize3(r))
        return vrc__error(VRC_EINVAL, "vrc_camera_look_at: up is parallel to the view direction");
    cross3(r, f, u);
    if (o.roll_degrees != 0.0) {
        /* turn up toward right about the view direction */
        double angle = o.roll_degrees * VRC__PI / 180.0, ca = cos(angle), sa = sin(angle), r2[3], u2[3];
        for (a = 0; a < 3; a++) {
            u2[a] = ca * u[a] + sa * r[a];
            r2[a] = ca * r[a] - sa * u[a];
        }
        memcpy(u, u2, sizeof u2);
        memcpy(r, r2, sizeof r2);
    }

    c = (vrc_camera *)vrc__calloc(1, sizeof *c);
    if (!c) return vrc__error(VRC_ENOMEM, "vrc_camera_look_at: out of memory");
    c->projection = o.projection;
    c->width = o.width;
    c->height = o.height;
    memcpy(c->eye, eye, sizeof c->eye);
    memcpy(c->forward, f, sizeof f);
    memcpy(c->right, r, sizeof r);
    memcpy(c->up, u, sizeof u);
    c->fovy_degrees = o.fovy_degrees;
    c->tan_half_fovy = tan(o.fovy_degrees * VRC__PI / 360.0);
    c->ortho_height = o.ortho_height > 0 ? o.ortho_height : dist * tan(15.0 * VRC__PI / 180.0) * 2.0;
    *out = c;
    vrc__clear_error();
    return VRC_OK;
}

/* The zooms of orbit and named views: beyond them the eye's distance or
 * the view's height overflows what a camera takes, and the failure would
 * name a value the caller never gave. */
#define VRC__ZOOM_MIN 1e-6
#define VRC__ZOOM_MAX 1e6

static vrc_result zoom_error(double zoom, const char *fn)
{
    return vrc__error(VRC_EINVAL, "%s: zoom %g outside [%g, %g]", fn, zoom, VRC__ZOOM_MIN, VRC__ZOOM_MAX);
}

/* The radius of the sphere around the volume's box (half its longest
 * diagonal) and the eye distance that fits it in the view; fills in the
 * orthographic height the same way. */
static double fit_distance(const vrc_volume *volume, vrc_camera_options *o, double zoom)
{
    double radius = 0;
    int s1, s2, a, i;
    /* the four diagonals of the parallelepiped: +-c0 +-c1 + c2 */
    for (s1 = -1; s1 <= 1; s1 += 2)
        for (s2 = -1; s2 <= 1; s2 += 2) {
            double r2 = 0;
            for (i = 0; i < 3; i++) {
                double c = 0;
                for (a = 0; a < 3; a++) {
                    double ext = (double)(volume->geo_dims[a] - 1) * volume->dir[3 * a + i];
                    c += a == 0 ? ext * s1 : a == 1 ? ext * s2 : ext;
                }
                r2 += c * c;
            }
            if (r2 > radius) radius = r2;
        }
    radius = 0.5 * sqrt(radius);
    if (o->projection == VRC_PROJECTION_PERSPECTIVE) return radius / sin(o->fovy_degrees * VRC__PI / 360.0) / zoom;
    if (o->ortho_height == 0.0) o->ortho_height = 2.0 * radius / zoom;
    return 2.0 * radius;
}

/* eye = center + dir * dist, looking at the centre */
static vrc_result look_from(vrc_camera **out, const vrc_volume *volume, const double dir[3], double dist,
                            const double up[3], const vrc_camera_options *o)
{
    double e[3];
    int a;
    for (a = 0; a < 3; a++) e[a] = volume->center[a] + dir[a] * dist; /* exact for centre 0 */
    return vrc_camera_look_at(out, e, volume->center, up, o);
}

vrc_result vrc_camera_orbit(vrc_camera **out, const vrc_volume *volume, double azimuth_degrees,
                            double elevation_degrees, double zoom, const vrc_camera_options *opts)
{
    vrc_camera_options o;
    double dist, az, el, e[3], side;
    static const double up[3] = { 0, 0, 1 };
    vrc_result rc;

    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(volume != NULL, "volume");
    if (!isfinite(azimuth_degrees) || !isfinite(elevation_degrees))
        return vrc__error(VRC_EINVAL, "vrc_camera_orbit: azimuth and elevation must be finite");
    if (!(zoom >= VRC__ZOOM_MIN && zoom <= VRC__ZOOM_MAX)) return zoom_error(zoom, "vrc_camera_orbit");
    rc = resolve_options(&o, opts);
    if (rc != VRC_OK) return rc;
    if (elevation_degrees > 89.9) elevation_degrees = 89.9;
    if (elevation_degrees < -89.9) elevation_degrees = -89.9;
    az = azimuth_degrees * VRC__PI / 180.0;
    el = elevation_degrees * VRC__PI / 180.0;
    /* Azimuth 0 looks from the front: anterior is -y in LPS (and in the
     * default frame), +y in RAS, where the other horizontal axis flips too,
     * so positive azimuth still turns the eye toward the patient's left. */
    side = volume->space == VRC_SPACE_RAS ? -1.0 : 1.0;
    e[0] = side * (sin(az) * cos(el));
    e[1] = -side * (cos(az) * cos(el));
    e[2] = sin(el);
    dist = fit_distance(volume, &o, zoom);
    return look_from(out, volume, e, dist, up, &o);
}

static const char *const view_names[] = { "", "anterior", "posterior", "left", "right", "superior", "inferior" };

const char *vrc_view_name(uint32_t view)
{
    return view >= 1 && view <= VRC_VIEW_INFERIOR ? view_names[view] : "none";
}

uint32_t vrc_view_from_name(const char *name)
{
    uint32_t v;
    if (!name) return 0;
    for (v = 1; v <= VRC_VIEW_INFERIOR; v++) {
        const char *a = name, *b = view_names[v];
        while (*a && *b && (*a | 0x20) == *b) a++, b++;
        if (!*a && !*b) return v;
    }
    return 0;
}

vrc_result vrc_camera_view(vrc_camera **out, const vrc_volume *volume, uint32_t view, double zoom,
                           const vrc_camera_options *opts)
{
    /* Slicer's 3D view presets in RAS: where the eye is, and the image's up.
     * Superior looks down with posterior up; inferior looks up with
     * anterior up. */
    static const double ras[7][2][3] = {
        { { 0, 0, 0 }, { 0, 0, 0 } },
        { { 0, 1, 0 }, { 0, 0, 1 } },   /* anterior */
        { { 0, -1, 0 }, { 0, 0, 1 } },  /* posterior */
        { { -1, 0, 0 }, { 0, 0, 1 } },  /* left */
        { { 1, 0, 0 }, { 0, 0, 1 } },   /* right */
        { { 0, 0, 1 }, { 0, -1, 0 } },  /* superior */
        { { 0, 0, -1 }, { 0, 1, 0 } },  /* inferior */
    };
    vrc_camera_options o;
    double dir[3], up[3], dist;
    vrc_result rc;
    int a;

    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(volume != NULL, "volume");
    if (view < 1 || view > VRC_VIEW_INFERIOR)
        return vrc__error(VRC_EINVAL, "vrc_camera_view: unknown view %u", (unsigned)view);
    if (!(zoom >= VRC__ZOOM_MIN && zoom <= VRC__ZOOM_MAX)) return zoom_error(zoom, "vrc_camera_view");
    rc = resolve_options(&o, opts);
    if (rc != VRC_OK) return rc;
    for (a = 0; a < 3; a++) {
        /* RAS is the world as it is; LPS (and the default frame, taken as
         * LPS like an orbit's azimuth 0) negate x and y */
        double f = (a < 2 && volume->space != VRC_SPACE_RAS) ? -1.0 : 1.0;
        dir[a] = f * ras[view][0][a];
        up[a] = f * ras[view][1][a];
    }
    dist = fit_distance(volume, &o, zoom);
    return look_from(out, volume, dir, dist, up, &o);
}

/* The size of the view whose pixels the camera's rays are: a crop's
 * whole view (distributed.h), else the camera's own. */
static int32_t camera_full_width(const vrc_camera *c)
{
    return c->full_width ? c->full_width : c->width;
}

static int32_t camera_full_height(const vrc_camera *c)
{
    return c->full_width ? c->full_height : c->height;
}

void vrc_camera_free(vrc_camera *camera)
{
    free(camera);
}

int32_t vrc_camera_width(const vrc_camera *camera)
{
    return camera ? camera->width : 0;
}

int32_t vrc_camera_height(const vrc_camera *camera)
{
    return camera ? camera->height : 0;
}

uint32_t vrc_camera_projection(const vrc_camera *camera)
{
    return camera ? camera->projection : 0;
}

void vrc_camera_view_matrix(const vrc_camera *c, double m[16])
{
    int a;
    if (!c) {
        memset(m, 0, 16 * sizeof(double));
        return;
    }
    if (c->from_matrices) {
        memcpy(m, c->view, sizeof c->view);
        return;
    }
    for (a = 0; a < 3; a++) {
        m[a * 4 + 0] = c->right[a];
        m[a * 4 + 1] = c->up[a];
        m[a * 4 + 2] = -c->forward[a];
        m[a * 4 + 3] = 0.0;
    }
    m[12] = -dot3(c->right, c->eye);
    m[13] = -dot3(c->up, c->eye);
    m[14] = dot3(c->forward, c->eye);
    m[15] = 1.0;
}

void vrc_camera_projection_matrix(const vrc_camera *c, double n, double f, double m[16])
{
    double aspect;
    memset(m, 0, 16 * sizeof(double));
    if (!c) return;
    if (c->from_matrices) { /* the host's own, whatever near and far */
        (void)n;
        (void)f;
        memcpy(m, c->proj, sizeof c->proj);
        return;
    }
    aspect = (double)camera_full_width(c) / (double)camera_full_height(c);
    if (c->projection == VRC_PROJECTION_PERSPECTIVE) {
        m[0] = 1.0 / (aspect * c->tan_half_fovy);
        m[5] = 1.0 / c->tan_half_fovy;
        m[10] = -(f + n) / (f - n);
        m[11] = -1.0;
        m[14] = -2.0 * f * n / (f - n);
    } else {
        double h = c->ortho_height * 0.5, w = h * aspect;
        m[0] = 1.0 / w;
        m[5] = 1.0 / h;
        m[10] = -2.0 / (f - n);
        m[14] = -(f + n) / (f - n);
        m[15] = 1.0;
    }
}

void vrc_camera_ray(const vrc_camera *c, double x, double y, double origin[3], double direction[3])
{
    double aspect, nx, ny;
    int a;
    if (!c) {
        memset(origin, 0, 3 * sizeof(double));
        memset(direction, 0, 3 * sizeof(double));
        return;
    }
    if (c->from_matrices) {
        vrc__camera_matrix_ray(c, x, y, origin, direction);
        return;
    }
    if (c->full_width) { /* a crop (distributed.h): the full view's pixel */
        x += (double)c->crop_x;
        y += (double)c->crop_y;
    }
    aspect = (double)camera_full_width(c) / (double)camera_full_height(c);
    nx = 2.0 * x / (double)camera_full_width(c) - 1.0;
    ny = 1.0 - 2.0 * y / (double)camera_full_height(c);
    if (c->projection == VRC_PROJECTION_PERSPECTIVE) {
        double sx = nx * c->tan_half_fovy * aspect, sy = ny * c->tan_half_fovy;
        for (a = 0; a < 3; a++) {
            origin[a] = c->eye[a];
            direction[a] = c->forward[a] + c->right[a] * sx + c->up[a] * sy;
        }
        normalize3(direction);
    } else {
        double h = 0.5 * c->ortho_height;
        for (a = 0; a < 3; a++) {
            origin[a] = c->eye[a] + c->right[a] * (nx * h * aspect) + c->up[a] * (ny * h);
            direction[a] = c->forward[a];
        }
    }
}

void vrc_camera_eye(const vrc_camera *camera, double eye[3], double forward[3])
{
    static const double zero[3] = { 0, 0, 0 };
    memcpy(eye, camera ? camera->eye : zero, 3 * sizeof(double));
    memcpy(forward, camera ? camera->forward : zero, 3 * sizeof(double));
}

/* ---- cameras from the host's matrices ------------------------------------ */

vrc_result vrc_camera_matrix_options_init(vrc_camera_matrix_options *opts, uint32_t version)
{
    static const vrc_camera_matrix_options defaults = VRC_CAMERA_MATRIX_OPTIONS_INIT;
    vrc_result rc;
    VRC__CHECK_ARG(opts != NULL, "opts");
    rc = vrc__check_version(version, VRC_CAMERA_MATRIX_OPTIONS_VERSION, "vrc_camera_matrix_options");
    if (rc != VRC_OK) return rc;
    *opts = defaults;
    vrc__clear_error();
    return VRC_OK;
}

/* out = a * b, column-major 4x4 */
static void mat4_mul(const double a[16], const double b[16], double out[16])
{
    int r, c, k;
    for (c = 0; c < 4; c++)
        for (r = 0; r < 4; r++) {
            double sum = 0.0;
            for (k = 0; k < 4; k++) sum += a[4 * k + r] * b[4 * c + k];
            out[4 * c + r] = sum;
        }
}

/* Inverse by Gauss-Jordan elimination with partial pivoting; 0 when the
 * matrix is singular (a pivot below 1e-300 or relatively tiny). */
static int mat4_inverse(const double m[16], double inv[16])
{
    double a[4][8], scale = 0.0;
    int r, c, k;
    for (r = 0; r < 4; r++)
        for (c = 0; c < 4; c++) {
            a[r][c] = m[4 * c + r];
            a[r][c + 4] = r == c ? 1.0 : 0.0;
            if (fabs(a[r][c]) > scale) scale = fabs(a[r][c]);
        }
    if (!(scale > 0.0) || !isfinite(scale)) return 0;
    for (c = 0; c < 4; c++) {
        int p = c;
        for (r = c + 1; r < 4; r++)
            if (fabs(a[r][c]) > fabs(a[p][c])) p = r;
        if (!(fabs(a[p][c]) > 1e-13 * scale)) return 0;
        if (p != c)
            for (k = 0; k < 8; k++) {
                double t = a[c][k];
                a[c][k] = a[p][k];
                a[p][k] = t;
            }
        {
            double d = a[c][c];
            for (k = 0; k < 8; k++) a[c][k] /= d;
        }
        for (r = 0; r < 4; r++) {
            double f = a[r][c];
            if (r == c || f == 0.0) continue;
            for (k = 0; k < 8; k++) a[r][k] -= f * a[c][k];
        }
    }
    for (r = 0; r < 4; r++)
        for (c = 0; c < 4; c++) inv[4 * c + r] = a[r][c + 4];
    return 1;
}

/* The world point of NDC (x, y, z) and 1, or 0 when it lies at infinity. */
static int unproject(const vrc_camera *c, double x, double y, double z, double out[3])
{
    const double *m = c->inv_view_proj;
    double w = m[3] * x + m[7] * y + m[11] * z + m[15];
    int a;
    if (!(fabs(w) > 1e-300)) return 0;
    for (a = 0; a < 3; a++) out[a] = (m[a] * x + m[4 + a] * y + m[8 + a] * z + m[12 + a]) / w;
    return 1;
}

static void ndc_xy(const vrc_camera *c, double x, double y, double *nx, double *ny)
{
    if (c->full_width) { /* a crop (distributed.h): the full view's pixel */
        x += (double)c->crop_x;
        y += (double)c->crop_y;
    }
    *nx = 2.0 * x / (double)camera_full_width(c) - 1.0;
    *ny = 1.0 - 2.0 * y / (double)camera_full_height(c);
    if (c->matrix_flags & VRC_CAMERA_NDC_Y_DOWN) *ny = -*ny;
}

void vrc__camera_matrix_ray(const vrc_camera *c, double x, double y, double origin[3], double direction[3])
{
    double nx, ny, p[3];
    int a;
    ndc_xy(c, x, y, &nx, &ny);
    unproject(c, nx, ny, c->ndc_near, p); /* the near plane is finite: checked at creation */
    if (c->projection == VRC_PROJECTION_PERSPECTIVE) {
        for (a = 0; a < 3; a++) {
            origin[a] = c->eye[a];
            direction[a] = p[a] - c->eye[a];
        }
        normalize3(direction);
    } else {
        double q[3], back;
        unproject(c, nx, ny, c->ndc_far, q);
        for (a = 0; a < 3; a++) direction[a] = q[a] - p[a];
        normalize3(direction);
        /* start on the plane through the eye across the view, as look_at */
        for (a = 0; a < 3; a++) q[a] = p[a] - c->eye[a];
        back = dot3(q, c->forward) / dot3(direction, c->forward);
        for (a = 0; a < 3; a++) origin[a] = p[a] - direction[a] * back;
    }
}

double vrc__camera_depth_of_point(const vrc_camera *c, const double p[3])
{
    const double *m = c->view_proj;
    double z = m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14];
    double w = m[3] * p[0] + m[7] * p[1] + m[11] * p[2] + m[15];
    double ndc = z / w;
    return c->depth_range == VRC_DEPTH_RANGE_ZERO_TO_ONE ? ndc : 0.5 * ndc + 0.5;
}

double vrc__camera_t_of_depth(const vrc_camera *c, double x, double y, double depth, const double origin[3],
                              const double direction[3])
{
    double nx, ny, ndc = c->depth_range == VRC_DEPTH_RANGE_ZERO_TO_ONE ? depth : 2.0 * depth - 1.0, p[3];
    ndc_xy(c, x, y, &nx, &ny);
    if (!unproject(c, nx, ny, ndc, p)) return HUGE_VAL; /* an infinite far plane */
    p[0] -= origin[0];
    p[1] -= origin[1];
    p[2] -= origin[2];
    return dot3(p, direction);
}

vrc_result vrc_camera_from_matrices(vrc_camera **out, const double view[16], const double projection[16],
                                    int32_t width, int32_t height, const vrc_camera_matrix_options *opts)
{
    static const vrc_camera_matrix_options defaults = VRC_CAMERA_MATRIX_OPTIONS_INIT;
    double inv_view[16], pn[3], pf[3];
    vrc_camera *c;
    vrc_result rc;
    int a, fin = 1, near_finite, far_finite;
    const double lo_z = opts && opts->depth_range == VRC_DEPTH_RANGE_ZERO_TO_ONE ? 0.0 : -1.0;

    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(view != NULL, "view");
    VRC__CHECK_ARG(projection != NULL, "projection");
    if (!opts) opts = &defaults;
    rc = vrc__check_version(opts->version, VRC_CAMERA_MATRIX_OPTIONS_VERSION, "vrc_camera_matrix_options");
    if (rc != VRC_OK) return rc;
    if (opts->depth_range > VRC_DEPTH_RANGE_ZERO_TO_ONE || (opts->flags & ~VRC_CAMERA_NDC_Y_DOWN) || opts->reserved)
        return vrc__error(VRC_EINVAL, "vrc_camera_matrix_options: depth_range %u or flags 0x%x unknown",
                          (unsigned)opts->depth_range, (unsigned)opts->flags);
    if (width < 1 || height < 1 || width > VRC__MAX_IMAGE_SIDE || height > VRC__MAX_IMAGE_SIDE)
        return vrc__error(VRC_ELIMIT, "vrc_camera_from_matrices: image %dx%d outside 1..%d pixels a side", (int)width,
                          (int)height, VRC__MAX_IMAGE_SIDE);
    for (a = 0; a < 16; a++) fin &= isfinite(view[a]) && isfinite(projection[a]);
    if (!fin) return vrc__error(VRC_EINVAL, "vrc_camera_from_matrices: the matrices must be finite");
    if (view[3] != 0.0 || view[7] != 0.0 || view[11] != 0.0 || view[15] != 1.0)
        return vrc__error(VRC_EINVAL, "vrc_camera_from_matrices: the view's last row must be 0 0 0 1 (an affine map)");
    if (projection[3] != 0.0 || projection[7] != 0.0 || (projection[11] == 0.0) == (projection[15] == 0.0))
        return vrc__error(VRC_EINVAL, "vrc_camera_from_matrices: the projection's last row (%g %g %g %g) is neither "
                          "perspective (0 0 c 0) nor orthographic (0 0 0 d)",
                          projection[3], projection[7], projection[11], projection[15]);
    c = (vrc_camera *)vrc__calloc(1, sizeof *c);
    if (!c) return vrc__error(VRC_ENOMEM, "vrc_camera_from_matrices: out of memory");
    c->from_matrices = 1;
    c->projection = projection[11] != 0.0 ? VRC_PROJECTION_PERSPECTIVE : VRC_PROJECTION_ORTHOGRAPHIC;
    c->width = width;
    c->height = height;
    c->depth_range = opts->depth_range;
    c->matrix_flags = opts->flags;
    memcpy(c->view, view, sizeof c->view);
    memcpy(c->proj, projection, sizeof c->proj);
    mat4_mul(projection, view, c->view_proj);
    if (!mat4_inverse(view, inv_view) || !mat4_inverse(c->view_proj, c->inv_view_proj)) {
        free(c);
        return vrc__error(VRC_EINVAL, "vrc_camera_from_matrices: the view or the projection is singular");
    }
    /* the eye, and the basis of the inverse view's columns (as look_at's).
     * The view runs along eye-space -z (OpenGL, GLM's right-handed
     * default) unless a perspective's w = +z puts the scene at +z (a
     * left-handed projection); an orthographic one is taken as -z. */
    {
        const double toward = c->projection == VRC_PROJECTION_PERSPECTIVE && projection[11] > 0.0 ? 1.0 : -1.0;
        for (a = 0; a < 3; a++) {
            c->eye[a] = inv_view[12 + a];
            c->right[a] = inv_view[a];
            c->up[a] = inv_view[4 + a];
            c->forward[a] = toward * inv_view[8 + a];
        }
    }
    if (!normalize3(c->right) || !normalize3(c->up) || !normalize3(c->forward)) {
        free(c);
        return vrc__error(VRC_EINVAL, "vrc_camera_from_matrices: the view has a zero axis");
    }
    /* which end of the NDC depth range is near: the one closer along the
     * view (reversed-Z puts near at 1); an end at infinity is far */
    near_finite = unproject(c, 0.0, 0.0, lo_z, pn);
    far_finite = unproject(c, 0.0, 0.0, 1.0, pf);
    if (!near_finite && !far_finite) {
        free(c);
        return vrc__error(VRC_EINVAL, "vrc_camera_from_matrices: both depth planes lie at infinity");
    }
    for (a = 0; a < 3; a++) {
        pn[a] -= c->eye[a];
        pf[a] -= c->eye[a];
    }
    if (near_finite && (!far_finite || dot3(pn, c->forward) < dot3(pf, c->forward))) {
        c->ndc_near = lo_z;
        c->ndc_far = 1.0;
    } else if (far_finite && (!near_finite || dot3(pf, c->forward) < dot3(pn, c->forward))) {
        c->ndc_near = 1.0;
        c->ndc_far = lo_z;
    } else {
        free(c);
        return vrc__error(VRC_EINVAL, "vrc_camera_from_matrices: the near and far planes lie at one depth");
    }
    /* a look_at camera's fields, for code that reads them */
    c->fovy_degrees = 30.0;
    c->tan_half_fovy = tan(15.0 * VRC__PI / 180.0);
    c->ortho_height = 1.0;
    *out = c;
    vrc__clear_error();
    return VRC_OK;
}

int vrc_camera_has_matrices(const vrc_camera *camera)
{
    return camera && camera->from_matrices;
}
