/* lib/volume.c - volumes, the density window and trilinear sampling. */
#include "internal.h"
#include "sampling.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static size_t voxel_size(uint32_t type)
{
    switch (type) {
    case VRC_VOXEL_U8: return 1;
    case VRC_VOXEL_U16: return 2;
    case VRC_VOXEL_F32: return 4;
    default: return 0;
    }
}

vrc_result vrc_volume_create(vrc_volume **out, const void *voxels, size_t size_bytes,
                             const vrc_volume_desc *desc)
{
    vrc_volume *v;
    size_t count = 1, bytes, vs, i, levels;
    double lo, hi, scale;
    int a;

    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(voxels != NULL, "voxels");
    VRC__CHECK_ARG(desc != NULL, "desc");
    {
        vrc_result rc = vrc__check_version(desc->version, VRC_VOLUME_DESC_VERSION, "vrc_volume_desc");
        if (rc != VRC_OK) return rc;
    }
    if (desc->flags & ~(uint32_t)VRC_VOLUME_BORROW)
        return vrc__error(VRC_EINVAL, "vrc_volume_create: unknown flags 0x%x", (unsigned)desc->flags);
    vs = voxel_size(desc->voxel_type);
    if (!vs) return vrc__error(VRC_EINVAL, "vrc_volume_create: unknown voxel type %u", (unsigned)desc->voxel_type);
    for (a = 0; a < 3; a++) {
        if (desc->dims[a] < 2)
            return vrc__error(VRC_EINVAL, "vrc_volume_create: dims[%d] = %d (each must be >= 2)", a,
                              (int)desc->dims[a]);
        if (!vrc__mul_size(count, (size_t)desc->dims[a], &count) || count > ((size_t)1 << 34))
            return vrc__error(VRC_ELIMIT, "vrc_volume_create: %dx%dx%d voxels exceed the limit of 2^34",
                              (int)desc->dims[0], (int)desc->dims[1], (int)desc->dims[2]);
        if (!(desc->spacing[a] >= 0 && desc->spacing[a] < 1e30))
            return vrc__error(VRC_EINVAL, "vrc_volume_create: spacing[%d] = %g must be >= 0 and below 1e30 (0 = 1)", a,
                              desc->spacing[a]);
    }
    if (!vrc__mul_size(count, vs, &bytes) || bytes != size_bytes)
        return vrc__error(VRC_EINVAL, "vrc_volume_create: size_bytes %zu, but %dx%dx%d voxels of %zu bytes need %zu",
                          size_bytes, (int)desc->dims[0], (int)desc->dims[1], (int)desc->dims[2], vs,
                          count * vs);
    /* its width too: the density scale and voxel-domain TFs divide or
     * multiply by it */
    if (!isfinite(desc->window[0]) || !isfinite(desc->window[1]) || !isfinite(desc->window[1] - desc->window[0]))
        return vrc__error(VRC_EINVAL, "vrc_volume_create: window [%g, %g] is not finite or too wide", desc->window[0],
                          desc->window[1]);

    lo = desc->window[0];
    hi = desc->window[1];
    if (lo == 0.0 && hi == 0.0) {
        if (desc->voxel_type == VRC_VOXEL_U8) hi = 255;
        else if (desc->voxel_type == VRC_VOXEL_U16) hi = 65535;
        else {
            const float *f = (const float *)voxels;
            lo = hi = f[0];
            for (i = 0; i < count; i++) {
                if (!isfinite(f[i]))
                    return vrc__error(VRC_EINVAL, "vrc_volume_create: float voxel %zu is not finite", i);
                if (f[i] < lo) lo = f[i];
                if (f[i] > hi) hi = f[i];
            }
            if (lo == hi) hi = lo + 1; /* a constant volume: everything is density 0 */
        }
    } else if (desc->voxel_type == VRC_VOXEL_F32) {
        const float *f = (const float *)voxels;
        for (i = 0; i < count; i++)
            if (!isfinite(f[i]))
                return vrc__error(VRC_EINVAL, "vrc_volume_create: float voxel %zu is not finite", i);
    }
    if (lo == hi) return vrc__error(VRC_EINVAL, "vrc_volume_create: empty window [%g, %g]", lo, hi);
    scale = 1.0 / (hi - lo);

    v = (vrc_volume *)vrc__calloc(1, sizeof *v);
    if (!v) return vrc__error(VRC_ENOMEM, "vrc_volume_create: out of memory");
    v->refcount = 1;
    v->type = desc->voxel_type;
    memcpy(v->dims, desc->dims, sizeof v->dims);
    memcpy(v->geo_dims, desc->dims, sizeof v->geo_dims);
    v->min_spacing = 1e300;
    for (a = 0; a < 3; a++) {
        v->spacing[a] = desc->spacing[a] == 0.0 ? 1.0 : desc->spacing[a];
        if (v->spacing[a] < v->min_spacing) v->min_spacing = v->spacing[a];
    }
    v->window[0] = lo;
    v->window[1] = hi;
    v->stride_y = (size_t)v->dims[0];
    v->stride_z = (size_t)v->dims[0] * (size_t)v->dims[1];
    v->diagonal = 1;
    for (a = 0; a < 3; a++) {
        v->axis_scale[a] = v->spacing[a];
        v->dir[4 * a] = v->spacing[a];
        v->inv[4 * a] = 1.0 / v->spacing[a];
    }

    if (desc->flags & VRC_VOLUME_BORROW) {
        v->voxels = voxels;
    } else {
        v->owned = vrc__malloc_big(bytes, 1);
        if (!v->owned) {
            free(v);
            return vrc__error(VRC_ENOMEM, "vrc_volume_create: out of memory copying %zu bytes", bytes);
        }
        memcpy(v->owned, voxels, bytes);
        v->voxels = v->owned;
    }

    /* u8 and u16 map through a table, so the window costs nothing per voxel. */
    levels = v->type == VRC_VOXEL_U8 ? 256 : v->type == VRC_VOXEL_U16 ? 65536 : 0;
    if (levels) {
        v->lut = (float *)vrc__malloc_array(levels, sizeof(float));
        if (!v->lut) {
            free(v->owned);
            free(v);
            return vrc__error(VRC_ENOMEM, "vrc_volume_create: out of memory");
        }
        for (i = 0; i < levels; i++) {
            double d = ((double)i - lo) * scale;
            v->lut[i] = (float)(d < 0 ? 0 : d > 1 ? 1 : d);
        }
    }
    v->f32_lo = (float)lo;
    v->f32_scale = (float)scale;
    vrc__volume_derived_init(v);
    *out = v;
    vrc__clear_error();
    return VRC_OK;
}

vrc_volume *vrc__volume_retain(const vrc_volume *volume)
{
    vrc_volume *v = (vrc_volume *)volume;
    __atomic_add_fetch(&v->refcount, 1, __ATOMIC_RELAXED);
    return v;
}

vrc_result vrc__volume_check_unheld(const vrc_volume *volume, const char *fn)
{
    if (__atomic_load_n(&volume->refcount, __ATOMIC_ACQUIRE) != 1)
        return vrc__error(VRC_EINVAL, "%s: the volume is held by a lazily shaded cache", fn);
    return VRC_OK;
}

void vrc_volume_free(vrc_volume *volume)
{
    if (!volume) return;
    if (__atomic_sub_fetch(&volume->refcount, 1, __ATOMIC_ACQ_REL) != 0) return;
    vrc__volume_derived_free(volume);
    free(volume->lut);
    free(volume->owned);
    free(volume);
}

void vrc_volume_dims(const vrc_volume *volume, int32_t dims[3])
{
    static const int32_t zero[3] = { 0, 0, 0 };
    memcpy(dims, volume ? volume->dims : zero, 3 * sizeof(int32_t));
}

void vrc_volume_spacing(const vrc_volume *volume, double spacing[3])
{
    static const double zero[3] = { 0, 0, 0 };
    memcpy(spacing, volume ? volume->spacing : zero, 3 * sizeof(double));
}

uint32_t vrc_volume_voxel_type(const vrc_volume *volume)
{
    return volume ? volume->type : 0;
}

void vrc_volume_window(const vrc_volume *volume, double window[2])
{
    window[0] = volume ? volume->window[0] : 0.0;
    window[1] = volume ? volume->window[1] : 0.0;
}

const void *vrc_volume_voxels(const vrc_volume *volume)
{
    return volume ? volume->voxels : NULL;
}

/* ---- percentiles ---------------------------------------------------------- */

#define FLOAT_BINS 65536

vrc_result vrc__percentiles_of(uint32_t type, const void *voxels, size_t count, const double *fractions,
                               size_t n, double *values)
{
    size_t levels = type == VRC_VOXEL_U8 ? 256 : 65536, i, k;
    uint64_t *hist;
    double lo = 0, width = 1;
    if (type != VRC_VOXEL_U8 && type != VRC_VOXEL_U16 && type != VRC_VOXEL_F32)
        return vrc__error(VRC_EINTERNAL, "vrc_volume_percentiles: voxel type %u", (unsigned)type);
    hist = (uint64_t *)vrc__calloc(levels, sizeof(uint64_t));
    if (!hist) return vrc__error(VRC_ENOMEM, "vrc_volume_percentiles: out of memory");
    if (type == VRC_VOXEL_U8) {
        const uint8_t *u = (const uint8_t *)voxels;
        for (i = 0; i < count; i++) hist[u[i]]++;
    } else if (type == VRC_VOXEL_U16) {
        const uint16_t *u = (const uint16_t *)voxels;
        for (i = 0; i < count; i++) hist[u[i]]++;
    } else {
        const float *f = (const float *)voxels;
        float mn = f[0], mx = f[0];
        for (i = 1; i < count; i++) {
            if (f[i] < mn) mn = f[i];
            if (f[i] > mx) mx = f[i];
        }
        lo = mn;
        width = mx > mn ? ((double)mx - (double)mn) / FLOAT_BINS : 1.0;
        for (i = 0; i < count; i++) {
            size_t b = (size_t)(((double)f[i] - lo) / width);
            hist[b >= FLOAT_BINS ? FLOAT_BINS - 1 : b]++;
        }
    }
    for (k = 0; k < n; k++) {
        /* the smallest level with at least ceil(fraction * count) voxels at or below it */
        double want = fractions[k] * (double)count;
        uint64_t need = (uint64_t)ceil(want), seen = 0;
        if (need < 1) need = 1;
        for (i = 0; i < levels; i++) {
            seen += hist[i];
            if (seen >= need) break;
        }
        if (i == levels) i = levels - 1;
        values[k] = lo + (double)i * width;
        if (type == VRC_VOXEL_F32) {
            /* refine inside the float bin: a second histogram of its range,
             * keeping the smallest value of each sub-bin, so the answer is
             * a voxel's own value */
            const float *f = (const float *)voxels;
            double blo = lo + (double)i * width, sub = width / FLOAT_BINS;
            uint64_t below = seen - hist[i], *h2 = (uint64_t *)vrc__calloc(FLOAT_BINS, sizeof(uint64_t));
            float *mins = (float *)vrc__malloc_array(FLOAT_BINS, sizeof(float));
            size_t j;
            if (!h2 || !mins) {
                free(h2);
                free(mins);
                free(hist);
                return vrc__error(VRC_ENOMEM, "vrc_volume_percentiles: out of memory");
            }
            for (j = 0; j < count; j++) {
                size_t b = (size_t)(((double)f[j] - lo) / width), c;
                if (b >= FLOAT_BINS) b = FLOAT_BINS - 1;
                if (b != i) continue;
                c = (size_t)(((double)f[j] - blo) / sub);
                if (c >= FLOAT_BINS) c = FLOAT_BINS - 1;
                if (!h2[c] || f[j] < mins[c]) mins[c] = f[j];
                h2[c]++;
            }
            for (j = 0; j < FLOAT_BINS; j++) {
                below += h2[j];
                if (below >= need) break;
            }
            if (j < FLOAT_BINS) values[k] = mins[j];
            free(h2);
            free(mins);
        }
    }
    free(hist);
    return VRC_OK;
}

vrc_result vrc_volume_percentiles(const vrc_volume *volume, const double *fractions, size_t n, double *values)
{
    size_t k, count;
    vrc_result rc;
    VRC__CHECK_ARG(volume != NULL, "volume");
    VRC__CHECK_ARG(fractions != NULL || n == 0, "fractions");
    VRC__CHECK_ARG(values != NULL || n == 0, "values");
    for (k = 0; k < n; k++)
        if (!(fractions[k] >= 0 && fractions[k] <= 1))
            return vrc__error(VRC_EINVAL, "vrc_volume_percentiles: fraction %g outside [0, 1]", fractions[k]);
    count = (size_t)volume->dims[0] * (size_t)volume->dims[1] * (size_t)volume->dims[2];
    rc = vrc__percentiles_of(volume->type, volume->voxels, count, fractions, n, values);
    if (rc == VRC_OK) vrc__clear_error();
    return rc;
}

/* ---- geometry ------------------------------------------------------------ */

const char *vrc_space_name(uint32_t space)
{
    switch (space) {
    case VRC_SPACE_RAS: return "RAS";
    case VRC_SPACE_LPS: return "LPS";
    default: return "unknown";
    }
}

static double det3(const double m[9])
{
    /* columns c0 = m[0..2], c1 = m[3..5], c2 = m[6..8]: det = c0 . (c1 x c2) */
    return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
           m[2] * (m[3] * m[7] - m[4] * m[6]);
}

vrc_result vrc_volume_geometry_init(vrc_volume_geometry *geometry, uint32_t version)
{
    static const vrc_volume_geometry defaults = VRC_VOLUME_GEOMETRY_INIT;
    vrc_result rc;
    VRC__CHECK_ARG(geometry != NULL, "geometry");
    rc = vrc__check_version(version, VRC_VOLUME_GEOMETRY_VERSION, "vrc_volume_geometry");
    if (rc != VRC_OK) return rc;
    *geometry = defaults;
    vrc__clear_error();
    return VRC_OK;
}

/* The checks of vrc_volume_set_geometry on the matrix and origin alone (its
 * messages): the steps' lengths in len[], *det, and whether diagonal. */
static vrc_result check_geometry(const vrc_volume_geometry *g, double len[3], double *det, int *diagonal)
{
    const double *m = g->directions;
    double vol = 1.0;
    int a, i;
    *diagonal = 1;
    if (g->space > VRC_SPACE_LPS)
        return vrc__error(VRC_EINVAL, "vrc_volume_set_geometry: unknown space %u", (unsigned)g->space);
    for (a = 0; a < 3; a++) {
        if (!isfinite(g->origin[a]) || !(fabs(g->origin[a]) < 1e30))
            return vrc__error(VRC_EINVAL, "vrc_volume_set_geometry: origin[%d] = %g is not finite", a, g->origin[a]);
        for (i = 0; i < 3; i++) {
            if (!isfinite(m[3 * a + i]))
                return vrc__error(VRC_EINVAL, "vrc_volume_set_geometry: directions are not finite");
            if (i != a && m[3 * a + i] != 0.0) *diagonal = 0;
        }
        len[a] = sqrt(m[3 * a] * m[3 * a] + m[3 * a + 1] * m[3 * a + 1] + m[3 * a + 2] * m[3 * a + 2]);
        if (!(len[a] > 0 && len[a] < 1e30))
            return vrc__error(VRC_EINVAL, "vrc_volume_set_geometry: axis %d has a step of length %g "
                              "(must be > 0 and < 1e30)", a, len[a]);
        vol *= len[a];
    }
    *det = det3(m);
    /* |det| is the cell volume; relative to the product of the steps it is
     * the sine-like measure of how far from flat the cell is. */
    if (!(fabs(*det) > 1e-9 * vol))
        return vrc__error(VRC_EINVAL, "vrc_volume_set_geometry: the directions are (nearly) coplanar: "
                          "the matrix is singular");
    return VRC_OK;
}

vrc_result vrc__volume_geometry_check(const vrc_volume_geometry *g)
{
    double len[3], det;
    int diagonal;
    return check_geometry(g, len, &det, &diagonal);
}

vrc_result vrc_volume_set_geometry(vrc_volume *v, const vrc_volume_geometry *g)
{
    double len[3], det, inv[9];
    const double *m;
    int a, i, diagonal;
    vrc_result rc;

    VRC__CHECK_ARG(v != NULL, "volume");
    VRC__CHECK_ARG(g != NULL, "geometry");
    rc = vrc__check_version(g->version, VRC_VOLUME_GEOMETRY_VERSION, "vrc_volume_geometry");
    if (rc != VRC_OK) return rc;
    if ((rc = vrc__volume_check_unheld(v, "vrc_volume_set_geometry")) != VRC_OK) return rc;
    m = g->directions;
    if ((rc = check_geometry(g, len, &det, &diagonal)) != VRC_OK) return rc;
    /* inverse = adjugate / det, row-major; M(i, j) is row i, column j */
#define M(i, j) m[3 * (j) + (i)]
    inv[0] = (M(1, 1) * M(2, 2) - M(1, 2) * M(2, 1)) / det;
    inv[1] = (M(0, 2) * M(2, 1) - M(0, 1) * M(2, 2)) / det;
    inv[2] = (M(0, 1) * M(1, 2) - M(0, 2) * M(1, 1)) / det;
    inv[3] = (M(1, 2) * M(2, 0) - M(1, 0) * M(2, 2)) / det;
    inv[4] = (M(0, 0) * M(2, 2) - M(0, 2) * M(2, 0)) / det;
    inv[5] = (M(0, 2) * M(1, 0) - M(0, 0) * M(1, 2)) / det;
    inv[6] = (M(1, 0) * M(2, 1) - M(1, 1) * M(2, 0)) / det;
    inv[7] = (M(0, 1) * M(2, 0) - M(0, 0) * M(2, 1)) / det;
    inv[8] = (M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0)) / det;
#undef M

    v->space = g->space;
    v->oriented = 1;
    v->has_model = 0; /* host.h: a new geometry has no model matrix */
    v->diagonal = diagonal;
    memcpy(v->dir, m, sizeof v->dir);
    v->min_spacing = 1e300;
    for (a = 0; a < 3; a++) {
        v->spacing[a] = len[a];
        if (len[a] < v->min_spacing) v->min_spacing = len[a];
        v->axis_scale[a] = m[4 * a];
    }
    if (diagonal)
        for (i = 0; i < 9; i++) inv[i] = i % 4 == 0 ? 1.0 / m[i] : 0.0;
    memcpy(v->inv, inv, sizeof v->inv);
    for (i = 0; i < 3; i++) {
        double c = g->origin[i];
        for (a = 0; a < 3; a++) c += m[3 * a + i] * 0.5 * (double)(v->geo_dims[a] - 1);
        v->center[i] = c;
    }
    vrc__volume_placement_changed(v);
    vrc__clear_error();
    return VRC_OK;
}

vrc_result vrc_volume_get_geometry(const vrc_volume *v, vrc_volume_geometry *g)
{
    vrc_result rc;
    int a, i;
    VRC__CHECK_ARG(v != NULL, "volume");
    VRC__CHECK_ARG(g != NULL, "geometry");
    rc = vrc__check_version(g->version, VRC_VOLUME_GEOMETRY_VERSION, "vrc_volume_geometry");
    if (rc != VRC_OK) return rc;
    g->space = v->space;
    memcpy(g->directions, v->dir, sizeof v->dir);
    for (i = 0; i < 3; i++) {
        double o = v->center[i];
        for (a = 0; a < 3; a++) o -= v->dir[3 * a + i] * 0.5 * (double)(v->geo_dims[a] - 1);
        g->origin[i] = o;
    }
    vrc__clear_error();
    return VRC_OK;
}

void vrc_volume_center(const vrc_volume *volume, double center[3])
{
    static const double zero[3] = { 0, 0, 0 };
    memcpy(center, volume ? volume->center : zero, 3 * sizeof(double));
}

void vrc__volume_to_index(const vrc_volume *v, const double x[3], double p[3])
{
    int a;
    if (v->diagonal) {
        /* the default convention's arithmetic, exactly (center is 0 there) */
        for (a = 0; a < 3; a++)
            p[a] = (x[a] - v->center[a]) / v->axis_scale[a] + 0.5 * (double)(v->geo_dims[a] - 1);
        return;
    }
    for (a = 0; a < 3; a++) {
        const double *r = v->inv + 3 * a;
        p[a] = r[0] * (x[0] - v->center[0]) + r[1] * (x[1] - v->center[1]) + r[2] * (x[2] - v->center[2]) +
               0.5 * (double)(v->geo_dims[a] - 1);
    }
}

/* ---- sampling (sampling.h) ------------------------------------------------ */

float vrc__volume_density(const vrc_volume *v, const double p[3])
{
    vrc__cell c;
    float corners[8];
    vrc__cell_at(v, p, &c);
    vrc__cell_corners(v, c.base, corners);
    return vrc__trilinear(corners, c.fx, c.fy, c.fz);
}

void vrc__cell_differences(const vrc_volume *v, const vrc__cell *cl, float g[32])
{
    float n[4][4][4]; /* densities of voxels i-1..i+2, j-1..j+2, k-1..k+2 */
    size_t xs[4], ys[4], zs[4];
    int a, b, c, m;

    for (a = 0; a < 4; a++) {
        xs[a] = (size_t)vrc__clampi(cl->i - 1 + a, v->dims[0] - 1);
        ys[a] = (size_t)vrc__clampi(cl->j - 1 + a, v->dims[1] - 1) * v->stride_y;
        zs[a] = (size_t)vrc__clampi(cl->k - 1 + a, v->dims[2] - 1) * v->stride_z;
    }
    for (c = 0; c < 4; c++)
        for (b = 0; b < 4; b++)
            for (a = 0; a < 4; a++) {
                /* the 8 corners of the 4x4x4 block are never used */
                if ((a == 0 || a == 3) + (b == 0 || b == 3) + (c == 0 || c == 3) > 1) continue;
                n[c][b][a] = vrc__voxel_density(v, xs[a] + ys[b] + zs[c]);
            }
    m = 0;
    for (c = 1; c <= 2; c++)
        for (b = 1; b <= 2; b++)
            for (a = 1; a <= 2; a++, m++) {
                g[4 * m] = n[c][b][a + 1] - n[c][b][a - 1];
                g[4 * m + 1] = n[c][b + 1][a] - n[c][b - 1][a];
                g[4 * m + 2] = n[c + 1][b][a] - n[c - 1][b][a];
                g[4 * m + 3] = 0.0f;
            }
}

float vrc_volume_sample(const vrc_volume *volume, const double point[3])
{
    double p[3];
    int a;
    if (!volume) return 0.0f;
    vrc__volume_to_index(volume, point, p);
    for (a = 0; a < 3; a++) p[a] -= (double)volume->offset[a]; /* a brick's voxels (distributed.h) */
    return vrc__volume_density(volume, p);
}
