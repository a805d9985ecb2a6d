/* lib/sampling.h - trilinear density and gradient sampling, inline so the
 * build's and the direct raycaster's sample loops fold it in.
 *
 * A sample is split once into its cell (the voxel below it on each axis)
 * and fractions; the density and the gradient are then read from that
 * cell. Every function here performs exactly the float operations, in the
 * same order, of the one definition in doc/sampling-contract.md, whichever
 * path it takes (precomputed differences or on the fly, a reused cell or a
 * fresh one), so every path gives the same bits. */
#ifndef VRC_SAMPLING_H
#define VRC_SAMPLING_H

#include "internal.h"

#include <string.h>

/* A sample's cell: voxel (i, j, k) at linear index base, fractions in [0, 1]. */
typedef struct vrc__cell {
    int32_t i, j, k;
    size_t base;
    float fx, fy, fz;
} vrc__cell;

/* Split coordinate x of an axis with n voxels into a cell index in
 * [0, n-2] and a fraction in [0, 1]. */
static VRC__ALWAYS_INLINE int32_t vrc__cell_axis(double x, int32_t n, float *frac)
{
    int32_t i;
    if (!(x > 0)) x = 0; /* also catches NaN */
    if (x > (double)(n - 1)) x = (double)(n - 1);
    i = (int32_t)x;
    if (i > n - 2) i = n - 2;
    *frac = (float)(x - (double)i);
    return i;
}

static VRC__ALWAYS_INLINE void vrc__cell_at(const vrc_volume *v, const double p[3], vrc__cell *c)
{
    c->i = vrc__cell_axis(p[0], v->dims[0], &c->fx);
    c->j = vrc__cell_axis(p[1], v->dims[1], &c->fy);
    c->k = vrc__cell_axis(p[2], v->dims[2], &c->fz);
    c->base = (size_t)c->i + v->stride_y * (size_t)c->j + v->stride_z * (size_t)c->k;
}

static VRC__ALWAYS_INLINE float vrc__lerp(float a, float b, float t)
{
    return a + (b - a) * t;
}

/* c[m], m = dx + 2 dy + 4 dz, are the values at the cell's 8 corners. */
static VRC__ALWAYS_INLINE float vrc__trilinear(const float c[8], float fx, float fy, float fz)
{
    float x00 = vrc__lerp(c[0], c[1], fx), x10 = vrc__lerp(c[2], c[3], fx);
    float x01 = vrc__lerp(c[4], c[5], fx), x11 = vrc__lerp(c[6], c[7], fx);
    return vrc__lerp(vrc__lerp(x00, x10, fy), vrc__lerp(x01, x11, fy), fz);
}

static VRC__ALWAYS_INLINE float vrc__f32_density(const vrc_volume *v, float x)
{
    float d = (x - v->f32_lo) * v->f32_scale;
    return d < 0.0f ? 0.0f : d > 1.0f ? 1.0f : d;
}

/* The density of the voxel at linear index i. */
static VRC__ALWAYS_INLINE float vrc__voxel_density(const vrc_volume *v, size_t i)
{
    switch (v->type) {
    case VRC_VOXEL_U8: return v->lut[((const uint8_t *)v->voxels)[i]];
    case VRC_VOXEL_U16: return v->lut[((const uint16_t *)v->voxels)[i]];
    default: return vrc__f32_density(v, ((const float *)v->voxels)[i]);
    }
}

/* The densities of the 8 corners of the cell at `base`. */
static VRC__ALWAYS_INLINE void vrc__cell_corners(const vrc_volume *v, size_t base, float c[8])
{
    size_t sy = v->stride_y, sz = v->stride_z;
    if (v->type == VRC_VOXEL_U8) {
        const uint8_t *s = (const uint8_t *)v->voxels + base;
        const float *t = v->lut;
        c[0] = t[s[0]]; c[1] = t[s[1]]; c[2] = t[s[sy]]; c[3] = t[s[sy + 1]];
        c[4] = t[s[sz]]; c[5] = t[s[sz + 1]]; c[6] = t[s[sz + sy]]; c[7] = t[s[sz + sy + 1]];
    } else if (v->type == VRC_VOXEL_U16) {
        const uint16_t *s = (const uint16_t *)v->voxels + base;
        const float *t = v->lut;
        c[0] = t[s[0]]; c[1] = t[s[1]]; c[2] = t[s[sy]]; c[3] = t[s[sy + 1]];
        c[4] = t[s[sz]]; c[5] = t[s[sz + 1]]; c[6] = t[s[sz + sy]]; c[7] = t[s[sz + sy + 1]];
    } else {
        const float *s = (const float *)v->voxels + base;
        c[0] = vrc__f32_density(v, s[0]); c[1] = vrc__f32_density(v, s[1]);
        c[2] = vrc__f32_density(v, s[sy]); c[3] = vrc__f32_density(v, s[sy + 1]);
        c[4] = vrc__f32_density(v, s[sz]); c[5] = vrc__f32_density(v, s[sz + 1]);
        c[6] = vrc__f32_density(v, s[sz + sy]); c[7] = vrc__f32_density(v, s[sz + sy + 1]);
    }
}

/* ---- reuse between consecutive samples ----------------------------------- */

/* The corner values of the last cell a ray read, so the next sample in the
 * same cell does not read them again. base == (size_t)-1: none yet. */
typedef struct vrc__cell_memo {
    size_t density_base, gradient_base;
    float density[8];
    float gradient[32]; /* the 8 corners' differences (vrc__cell_differences) */
} vrc__cell_memo;

static VRC__ALWAYS_INLINE void vrc__cell_memo_reset(vrc__cell_memo *m)
{
    m->density_base = m->gradient_base = (size_t)-1;
}

static VRC__ALWAYS_INLINE float vrc__cell_density(const vrc_volume *v, const vrc__cell *c, vrc__cell_memo *m)
{
    if (m->density_base != c->base) {
        vrc__cell_corners(v, c->base, m->density);
        m->density_base = c->base;
    }
    return vrc__trilinear(m->density, c->fx, c->fy, c->fz);
}

/* ---- air blocks ------------------------------------------------------------ */

/* Cells are grouped in blocks of VRC__BLOCK^3; a block's maximum is the
 * highest density of the voxels at its cells' corners (volume_derived.c). */
#define VRC__BLOCK_SHIFT 4

/* The highest density (float) that is surely air for a build with these
 * levels: a trilinear mix of densities at or below it quantizes at or below
 * air_q. The quarter level of margin is far above the float rounding of
 * the mix (below 1e-6 relative) and of the quantization. */
static inline float vrc__air_density_bound(uint32_t air_q, uint32_t max_q)
{
    return (float)(((double)air_q + 0.25) / (double)max_q);
}

/* 1 when the cell lies in a block whose every corner density is at or below
 * `air_bound`: its sample is air, whatever its fractions. */
static VRC__ALWAYS_INLINE int vrc__cell_is_air(const vrc_volume *v, const float *block_max, float air_bound,
                                               const vrc__cell *c)
{
    size_t b = (size_t)(c->i >> VRC__BLOCK_SHIFT) +
               (size_t)v->block_dims[0] * ((size_t)(c->j >> VRC__BLOCK_SHIFT) +
                                           (size_t)v->block_dims[1] * (size_t)(c->k >> VRC__BLOCK_SHIFT));
    return block_max[b] <= air_bound;
}

/* Air cells: per cell (at its base voxel's index), code q in 0..255 is the
 * smallest with every corner density <= q / 255.0f (volume_derived.c). A
 * cell whose code is at or below vrc__air_code(air_bound) has its corners
 * at or below air_bound, so its samples are air as a block's are: the
 * cells a build need not interpolate inside a non-air block (the thin air
 * beside and between materials). */
static inline uint32_t vrc__air_code(float air_bound)
{
    uint32_t q = 0;
    while (q < 255 && (float)(q + 1) / 255.0f <= air_bound) q++;
    return q;
}

/* raycast.c: walking a ray's air blocks. The reciprocals of a ray's
 * direction and step, once per ray (vrc__block_walk_init). */
typedef struct vrc__block_walk {
    double inv_dir[3];
    double inv_dt;
} vrc__block_walk;

void vrc__block_walk_init(vrc__block_walk *w, const vrc__ray *ray);
/* The last sample of the ray (k or later) in the block of sample k, whose
 * cell is c: samples k..that one may be skipped together. */
uint32_t vrc__ray_block_last(const vrc__ray *ray, const vrc__block_walk *w, const vrc_volume *v, uint32_t k,
                             const vrc__cell *c);

/* ---- gradients --------------------------------------------------------------- */

static VRC__ALWAYS_INLINE int32_t vrc__clampi(int32_t x, int32_t hi)
{
    return x < 0 ? 0 : x > hi ? hi : x;
}

/* The central differences (index space, not halved) at the cell's 8 corners,
 * from the voxels: corner m's x, y and z in g[4m .. 4m+2] (g[4m+3] unused). */
void vrc__cell_differences(const vrc_volume *v, const vrc__cell *c, float g[32]);

/* The same from the volume's precomputed differences (3 floats a voxel,
 * one float of padding after the last, so 4 floats load from any voxel). */
static VRC__ALWAYS_INLINE void vrc__cell_differences_kept(const vrc_volume *v, const float *diffs, size_t base,
                                                          float g[32])
{
    size_t sy = v->stride_y, sz = v->stride_z;
    memcpy(g, diffs + 3 * base, 4 * sizeof(float));
    memcpy(g + 4, diffs + 3 * (base + 1), 4 * sizeof(float));
    memcpy(g + 8, diffs + 3 * (base + sy), 4 * sizeof(float));
    memcpy(g + 12, diffs + 3 * (base + sy + 1), 4 * sizeof(float));
    memcpy(g + 16, diffs + 3 * (base + sz), 4 * sizeof(float));
    memcpy(g + 20, diffs + 3 * (base + sz + 1), 4 * sizeof(float));
    memcpy(g + 24, diffs + 3 * (base + sz + sy), 4 * sizeof(float));
    memcpy(g + 28, diffs + 3 * (base + sz + sy + 1), 4 * sizeof(float));
}

#if defined(__GNUC__)
/* Ask for the differences of the cell at `base` ahead of their use. */
static VRC__ALWAYS_INLINE void vrc__cell_prefetch(const vrc_volume *v, const float *diffs, size_t base)
{
    size_t sy = v->stride_y, sz = v->stride_z;
    /* the two corners on a row are 24 bytes from 3 * base: both ends */
    __builtin_prefetch(diffs + 3 * base);
    __builtin_prefetch(diffs + 3 * base + 5);
    __builtin_prefetch(diffs + 3 * (base + sy));
    __builtin_prefetch(diffs + 3 * (base + sy) + 5);
    __builtin_prefetch(diffs + 3 * (base + sz));
    __builtin_prefetch(diffs + 3 * (base + sz) + 5);
    __builtin_prefetch(diffs + 3 * (base + sy + sz));
    __builtin_prefetch(diffs + 3 * (base + sy + sz) + 5);
}

/* Four lanes of the same float operations: the three axes' trilinear mixes
 * at once, each lane exactly the scalar vrc__trilinear. */
typedef float vrc__v4 __attribute__((vector_size(16)));

static VRC__ALWAYS_INLINE vrc__v4 vrc__lerp4(vrc__v4 a, vrc__v4 b, vrc__v4 t)
{
    return a + (b - a) * t;
}
#endif

/* The trilinear mixes of the x, y and z differences into t[0..2]. */
static VRC__ALWAYS_INLINE void vrc__trilinear3(const float g[32], const vrc__cell *c, float t[4])
{
#if defined(__GNUC__)
    vrc__v4 k[8], fx = { c->fx, c->fx, c->fx, c->fx }, fy = { c->fy, c->fy, c->fy, c->fy };
    vrc__v4 fz = { c->fz, c->fz, c->fz, c->fz }, x00, x10, x01, x11, r;
    memcpy(k, g, sizeof k);
    x00 = vrc__lerp4(k[0], k[1], fx);
    x10 = vrc__lerp4(k[2], k[3], fx);
    x01 = vrc__lerp4(k[4], k[5], fx);
    x11 = vrc__lerp4(k[6], k[7], fx);
    r = vrc__lerp4(vrc__lerp4(x00, x10, fy), vrc__lerp4(x01, x11, fy), fz);
    memcpy(t, &r, sizeof r);
#else
    int a, m;
    for (a = 0; a < 3; a++) {
        float k[8];
        for (m = 0; m < 8; m++) k[m] = g[4 * m + a];
        t[a] = vrc__trilinear(k, c->fx, c->fy, c->fz);
    }
#endif
}

/* The world-space gradient from the corners' differences. */
static VRC__ALWAYS_INLINE void vrc__gradient_from(const vrc_volume *v, const float g[32], const vrc__cell *c,
                                                  float grad[3])
{
    float t[4];
    vrc__trilinear3(g, c, t);
    if (v->diagonal) {
        grad[0] = t[0] * (float)(0.5 / v->axis_scale[0]);
        grad[1] = t[1] * (float)(0.5 / v->axis_scale[1]);
        grad[2] = t[2] * (float)(0.5 / v->axis_scale[2]);
    } else {
        /* index-space differences to world space: the gradient goes
         * through the inverse transpose of the index-to-world matrix */
        double h[3];
        int a;
        for (a = 0; a < 3; a++) h[a] = 0.5 * (double)t[a];
        for (a = 0; a < 3; a++)
            grad[a] = (float)(v->inv[a] * h[0] + v->inv[3 + a] * h[1] + v->inv[6 + a] * h[2]);
    }
}

/* The gradient of a sample's cell: from diffs when the volume keeps them
 * (non-NULL), else from the voxels; the memo skips the corner reads when
 * the previous gradient was in the same cell. */
static VRC__ALWAYS_INLINE void vrc__cell_gradient(const vrc_volume *v, const float *diffs, const vrc__cell *c,
                                                  vrc__cell_memo *m, float grad[3])
{
    if (m->gradient_base != c->base) {
        if (diffs) vrc__cell_differences_kept(v, diffs, c->base, m->gradient);
        else vrc__cell_differences(v, c, m->gradient);
        m->gradient_base = c->base;
    }
    vrc__gradient_from(v, m->gradient, c, grad);
}

/* ---- what a volume keeps for sampling (volume_derived.c) --------------------- */

/* The per-voxel central differences of the windowed densities, x, y, z
 * per voxel (12 bytes a voxel), computed on the first call that may keep
 * them (on `threads` threads) and kept until the volume is freed. NULL
 * when the volume does not keep them: over its bound (VRC_GRADIENT_CACHE_MB,
 * default 1024 MiB, read when the volume is created; 0 never keeps them)
 * or out of memory. Thread-safe; the result is immutable. */
const float *vrc__volume_differences(const vrc_volume *v, int threads);
/* The differences if some call has kept them already, else NULL (no work). */
const float *vrc__volume_differences_kept(const vrc_volume *v);
/* The block maxima (see VRC__BLOCK_SHIFT), computed on first call and kept;
 * NULL when out of memory (then no sample is known to be air in advance). */
const float *vrc__volume_block_max(const vrc_volume *v);
/* The cell codes (see vrc__air_code), computed on `threads` threads on the
 * first call and kept (1 byte a voxel, within the bound of the
 * differences); NULL when not kept (that bound, VRC_AIR_BLOCKS=0, out of
 * memory): then only blocks are known to be air. */
const uint8_t *vrc__volume_cell_codes(const vrc_volume *v, int threads);
/* Set up a new volume's lock, bound and block grid (vrc_volume_create). */
void vrc__volume_derived_init(vrc_volume *v);
/* Free what a volume keeps (vrc_volume_free). */
void vrc__volume_derived_free(vrc_volume *v);

#endif /* VRC_SAMPLING_H */
