/* lib/phantom.c - procedural volumes: Shepp-Logan head, Marschner-Lobb,
 * a tissue benchmark body. Each voxel averages 2x2x2 sub-samples so edges
 * are smooth enough for gradients. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>

#define VRC__PI 3.14159265358979323846

/* An ellipsoid: centre, semi-axes, rotation about the long (z) axis in
 * degrees, and the density it adds inside. Axes are those of the phantom:
 * x left-right, y front-back, z the head's long axis. */
typedef struct ellipsoid {
    double cx, cy, cz, ax, ay, az, rot_deg, value;
} ellipsoid;

/* The geometry follows the 3D Shepp-Logan head of Kak & Slaney; the values
 * are our own, chosen so skin, skull and brain are distinct materials. */
static const ellipsoid shepp_logan[] = {
    { 0.0, 0.0, 0.0, 0.740, 0.860, 0.990, 0, 0.30 },      /* skin */
    { 0.0, 0.0, 0.0, 0.690, 0.810, 0.920, 0, 0.70 },      /* skull */
    { 0.0, 0.0, -0.0184, 0.6624, 0.780, 0.874, 0, -0.55 }, /* brain */
    { 0.22, 0.0, 0.0, 0.11, 0.22, 0.31, -18, -0.20 },     /* ventricles */
    { -0.22, 0.0, 0.0, 0.16, 0.28, 0.41, 18, -0.20 },
    { 0.0, -0.15, 0.35, 0.21, 0.41, 0.25, 0, 0.10 },
    { 0.0, 0.25, 0.10, 0.046, 0.050, 0.046, 0, 0.20 },    /* small tumours */
    { 0.0, 0.25, -0.10, 0.046, 0.050, 0.046, 0, 0.20 },
    { -0.08, 0.0, -0.605, 0.046, 0.050, 0.023, 0, 0.20 },
    { 0.0, 0.0, -0.606, 0.023, 0.020, 0.023, 0, 0.20 },
    { 0.06, 0.0, -0.605, 0.023, 0.020, 0.046, 0, 0.20 },
};

static double smooth_inside(double q, double width);

/* Edges are smoothed over about two voxels (edge, in [-1, 1] units), so
 * the gradients of a hard boundary are not a staircase. */
static double shepp_logan_at(double x, double y, double z, double edge)
{
    double v = 0;
    size_t i;
    for (i = 0; i < sizeof shepp_logan / sizeof shepp_logan[0]; i++) {
        const ellipsoid *e = &shepp_logan[i];
        double c = cos(e->rot_deg * VRC__PI / 180), s = sin(e->rot_deg * VRC__PI / 180);
        double dx = x - e->cx, dy = y - e->cy, dz = z - e->cz;
        double u = (c * dx + s * dy) / e->ax, w = (-s * dx + c * dy) / e->ay, h = dz / e->az;
        double amin = e->ax < e->ay ? (e->ax < e->az ? e->ax : e->az) : (e->ay < e->az ? e->ay : e->az);
        v += e->value * smooth_inside(sqrt(u * u + w * w + h * h), edge / amin);
    }
    return v;
}

static double marschner_lobb_at(double x, double y, double z, double edge)
{
    const double fm = 6.0, alpha = 0.25;
    (void)edge; /* a smooth signal */
    double r = sqrt(x * x + y * y);
    double pr = cos(2 * VRC__PI * fm * cos(VRC__PI * r / 2));
    return (1 - sin(VRC__PI * z / 2) + alpha * (1 + pr)) / (2 * (1 + alpha));
}

static double smooth_inside(double q, double width)
{
    /* 1 well inside (q << 1), 0 outside, smooth across q = 1 */
    double t = (1.0 - q) / width + 0.5;
    if (t <= 0) return 0;
    if (t >= 1) return 1;
    return t * t * (3 - 2 * t);
}

static double tissue_at(double x, double y, double z, double edge)
{
    double body = sqrt(x * x / (0.8 * 0.8) + y * y / (0.6 * 0.6) + z * z / (0.9 * 0.9));
    double v = 0.3 * smooth_inside(body, 0.04);
    double texture = 0.04 * sin(9 * x) * sin(7 * y + 1) * sin(8 * z + 2);
    double rod1 = sqrt((x - 0.3) * (x - 0.3) + y * y) / 0.12;
    double rod2 = sqrt((x + 0.3) * (x + 0.3) + (y - 0.1) * (y - 0.1)) / 0.09;
    double shell = fabs(sqrt(x * x + y * y + (z - 0.3) * (z - 0.3)) - 0.3) / 0.05;
    double hard = smooth_inside(rod1, 0.2) * smooth_inside(fabs(z) / 0.7, 0.05);
    if (smooth_inside(rod2, 0.2) * smooth_inside(fabs(z) / 0.6, 0.05) > hard)
        hard = smooth_inside(rod2, 0.2) * smooth_inside(fabs(z) / 0.6, 0.05);
    if (smooth_inside(shell, 0.3) > hard) hard = smooth_inside(shell, 0.3);
    (void)edge; /* its edges are smooth by construction */
    if (v > 0) v += texture * (v / 0.3);
    return v + (0.85 - v) * hard;
}

vrc_result vrc_volume_create_phantom(vrc_volume **out, uint32_t phantom, int32_t size, uint32_t voxel_type)
{
    double (*fn)(double, double, double, double);
    double edge;
    vrc_volume_desc desc = VRC_VOLUME_DESC_INIT;
    size_t n, i = 0, vs;
    void *data;
    int32_t x, y, z;
    vrc_result rc;

    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    switch (phantom) {
    case VRC_PHANTOM_SHEPP_LOGAN: fn = shepp_logan_at; break;
    case VRC_PHANTOM_MARSCHNER_LOBB: fn = marschner_lobb_at; break;
    case VRC_PHANTOM_TISSUE: fn = tissue_at; break;
    default: return vrc__error(VRC_EINVAL, "vrc_volume_create_phantom: unknown phantom %u", (unsigned)phantom);
    }
    vs = voxel_type == VRC_VOXEL_U8 ? 1 : voxel_type == VRC_VOXEL_U16 ? 2 : voxel_type == VRC_VOXEL_F32 ? 4 : 0;
    if (!vs) return vrc__error(VRC_EINVAL, "vrc_volume_create_phantom: unknown voxel type %u", (unsigned)voxel_type);
    if (size < 2) return vrc__error(VRC_EINVAL, "vrc_volume_create_phantom: size %d < 2", (int)size);
    if (size > 1024) return vrc__error(VRC_ELIMIT, "vrc_volume_create_phantom: size %d > 1024", (int)size);
    n = (size_t)size * (size_t)size * (size_t)size;
    edge = 4.0 / (double)(size - 1); /* two voxels */
    data = vrc__malloc_array(n, vs);
    if (!data) return vrc__error(VRC_ENOMEM, "vrc_volume_create_phantom: out of memory");

    for (z = 0; z < size; z++)
        for (y = 0; y < size; y++)
            for (x = 0; x < size; x++, i++) {
                double sum = 0, d;
                int s;
                for (s = 0; s < 8; s++) {
                    /* sub-sample positions at +-1/4 voxel, mapped to [-1, 1] */
                    double px = ((x + ((s & 1) ? 0.25 : -0.25)) / (size - 1)) * 2 - 1;
                    double py = ((y + ((s & 2) ? 0.25 : -0.25)) / (size - 1)) * 2 - 1;
                    double pz = ((z + ((s & 4) ? 0.25 : -0.25)) / (size - 1)) * 2 - 1;
                    sum += fn(px, py, pz, edge);
                }
                d = sum / 8;
                d = d < 0 ? 0 : d > 1 ? 1 : d;
                if (voxel_type == VRC_VOXEL_U8) ((uint8_t *)data)[i] = (uint8_t)(d * 255 + 0.5);
                else if (voxel_type == VRC_VOXEL_U16) ((uint16_t *)data)[i] = (uint16_t)(d * 65535 + 0.5);
                else ((float *)data)[i] = (float)d;
            }

    desc.voxel_type = voxel_type;
    desc.dims[0] = desc.dims[1] = desc.dims[2] = size;
    if (voxel_type == VRC_VOXEL_F32) desc.window[1] = 1.0;
    rc = vrc_volume_create(out, data, n * vs, &desc);
    free(data);
    return rc;
}
