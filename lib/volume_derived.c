/* lib/volume_derived.c - what a volume keeps so every view samples faster:
 * the central differences of its densities at every voxel (the gradients'
 * inputs, as VTK keeps its normals), the highest density of each block
 * of cells (air blocks are skipped without interpolating), and a byte
 * bounding each cell's corners (so are air cells in other blocks).
 *
 * All are derived from the voxels, which never change (a borrowed volume's
 * memory must stay unchanged, vrc_volume_create), so they are computed once,
 * by the first call that needs them, under the volume's lock, and published
 * with a release store; readers load them with acquire and never lock. */
#include "internal.h"
#include "sampling.h"

#include <stdlib.h>
#include <string.h>

#define DEFAULT_LIMIT_MB 1024u

void vrc__volume_derived_init(vrc_volume *v)
{
    const char *env = getenv("VRC_GRADIENT_CACHE_MB");
    uint64_t mb = DEFAULT_LIMIT_MB;
    int a;
    if (env && *env) {
        char *end = NULL;
        unsigned long long x = strtoull(env, &end, 10);
        if (end && *end == '\0') mb = x > (1ull << 40) ? (1ull << 40) : (uint64_t)x;
    }
    v->diffs_limit = mb << 20;
    /* VRC_AIR_BLOCKS=0: no air blocks, so tests can compare with plain sampling */
    env = getenv("VRC_AIR_BLOCKS");
    v->no_air_blocks = env && strcmp(env, "0") == 0;
    for (a = 0; a < 3; a++) v->block_dims[a] = ((v->dims[a] - 2) >> VRC__BLOCK_SHIFT) + 1; /* cells 0..n-2 */
    pthread_mutex_init(&v->derived_lock, NULL);
}

void vrc__volume_derived_free(vrc_volume *v)
{
    free((void *)v->diffs);
    free((void *)v->block_max);
    free((void *)v->cell_code);
    pthread_mutex_destroy(&v->derived_lock);
}

/* ---- central differences ------------------------------------------------- */

typedef struct diff_job {
    const vrc_volume *v;
    float *out;
} diff_job;

/* Slice z: each voxel's differences with its clamped neighbours, the
 * very subtractions vrc__cell_differences makes at a cell's corners. */
static vrc_result diff_slice(void *ctx, size_t task, int worker)
{
    const diff_job *job = (const diff_job *)ctx;
    const vrc_volume *v = job->v;
    int32_t nx = v->dims[0], ny = v->dims[1], nz = v->dims[2], x, y, z = (int32_t)task;
    size_t sy = v->stride_y, sz = v->stride_z;
    size_t z0 = (size_t)vrc__clampi(z - 1, nz - 1) * sz, z1 = (size_t)vrc__clampi(z + 1, nz - 1) * sz;
    (void)worker;
    for (y = 0; y < ny; y++) {
        size_t y0 = (size_t)vrc__clampi(y - 1, ny - 1) * sy, y1 = (size_t)vrc__clampi(y + 1, ny - 1) * sy;
        size_t row = (size_t)y * sy, slice = (size_t)z * sz;
        float *o = job->out + 3 * (slice + row);
        for (x = 0; x < nx; x++, o += 3) {
            size_t x0 = (size_t)vrc__clampi(x - 1, nx - 1), x1 = (size_t)vrc__clampi(x + 1, nx - 1);
            o[0] = vrc__voxel_density(v, x1 + row + slice) - vrc__voxel_density(v, x0 + row + slice);
            o[1] = vrc__voxel_density(v, (size_t)x + y1 + slice) - vrc__voxel_density(v, (size_t)x + y0 + slice);
            o[2] = vrc__voxel_density(v, (size_t)x + row + z1) - vrc__voxel_density(v, (size_t)x + row + z0);
        }
    }
    return VRC_OK;
}

const float *vrc__volume_differences_kept(const vrc_volume *v)
{
    return __atomic_load_n(&v->diffs, __ATOMIC_ACQUIRE);
}

const float *vrc__volume_differences(const vrc_volume *v, int threads)
{
    vrc_volume *w = (vrc_volume *)v; /* the lazily kept part is the volume's own */
    const float *d = vrc__volume_differences_kept(v);
    if (d) return d;
    pthread_mutex_lock(&w->derived_lock);
    if (!w->diffs_tried) {
        size_t voxels = v->stride_z * (size_t)v->dims[2], bytes;
        float *out = NULL;
        w->diffs_tried = 1;
        /* one float of padding: 4 floats load from the last voxel (sampling.h) */
        if (vrc__mul_size(voxels, 3 * sizeof(float), &bytes) && vrc__add_size(bytes, sizeof(float), &bytes) &&
            (uint64_t)bytes <= v->diffs_limit)
            out = (float *)vrc__malloc_big(bytes, 1);
        if (out) {
            diff_job job;
            out[3 * voxels] = 0.0f;
            job.v = v;
            job.out = out;
            if (vrc__parallel_for(threads, (size_t)v->dims[2], diff_slice, &job, NULL, NULL) == VRC_OK)
                __atomic_store_n(&w->diffs, (const float *)out, __ATOMIC_RELEASE);
            else
                free(out);
        }
    }
    pthread_mutex_unlock(&w->derived_lock);
    return vrc__volume_differences_kept(v);
}

/* ---- air blocks ------------------------------------------------------------ */

static float block_max_of(const vrc_volume *v, const int32_t b[3])
{
    int32_t lo[3], hi[3], x, y, z, a;
    float mx = 0.0f;
    for (a = 0; a < 3; a++) {
        lo[a] = b[a] << VRC__BLOCK_SHIFT;
        hi[a] = lo[a] + (1 << VRC__BLOCK_SHIFT); /* the far corners of the block's last cells */
        if (hi[a] > v->dims[a] - 1) hi[a] = v->dims[a] - 1;
    }
    for (z = lo[2]; z <= hi[2]; z++)
        for (y = lo[1]; y <= hi[1]; y++) {
            size_t row = (size_t)y * v->stride_y + (size_t)z * v->stride_z;
            for (x = lo[0]; x <= hi[0]; x++) {
                float d = vrc__voxel_density(v, row + (size_t)x);
                if (d > mx) mx = d;
            }
        }
    return mx;
}

const float *vrc__volume_block_max(const vrc_volume *v)
{
    vrc_volume *w = (vrc_volume *)v;
    const float *kept = __atomic_load_n(&v->block_max, __ATOMIC_ACQUIRE);
    if (kept || v->no_air_blocks) return kept;
    pthread_mutex_lock(&w->derived_lock);
    if (!w->block_max) {
        size_t n = (size_t)v->block_dims[0] * (size_t)v->block_dims[1] * (size_t)v->block_dims[2], i = 0;
        float *out = (float *)vrc__malloc_array(n, sizeof(float));
        if (out) {
            int32_t b[3];
            for (b[2] = 0; b[2] < v->block_dims[2]; b[2]++)
                for (b[1] = 0; b[1] < v->block_dims[1]; b[1]++)
                    for (b[0] = 0; b[0] < v->block_dims[0]; b[0]++) out[i++] = block_max_of(v, b);
            __atomic_store_n(&w->block_max, (const float *)out, __ATOMIC_RELEASE);
        }
    }
    pthread_mutex_unlock(&w->derived_lock);
    return __atomic_load_n(&v->block_max, __ATOMIC_ACQUIRE);
}

/* ---- air cells ------------------------------------------------------------- */

/* The smallest q with d <= q / 255.0f, for a density d in [0, 1]. */
static uint8_t density_code(float d)
{
    uint32_t q = d > 0.0f ? (uint32_t)(d * 255.0f) : 0;
    if (q > 255) q = 255;
    while (q < 255 && d > (float)q / 255.0f) q++;
    while (q > 0 && d <= (float)(q - 1) / 255.0f) q--;
    return (uint8_t)q;
}

typedef struct code_job {
    const vrc_volume *v;
    const uint8_t *value_code; /* u8, u16: the code of each voxel value; NULL: f32 */
    uint8_t *out;
} code_job;

/* Slice z: each voxel's code, then in place the highest over x, x + 1 and
 * then over y, y + 1 (the last voxel of an axis keeps its own). */
static vrc_result code_slice(void *ctx, size_t task, int worker)
{
    const code_job *job = (const code_job *)ctx;
    const vrc_volume *v = job->v;
    const int32_t nx = v->dims[0], ny = v->dims[1];
    uint8_t *o = job->out + task * v->stride_z;
    size_t i, n = v->stride_z;
    int32_t x, y;
    (void)worker;
    for (i = 0; i < n; i++) {
        size_t at = task * v->stride_z + i;
        if (!job->value_code) o[i] = density_code(vrc__voxel_density(v, at));
        else if (v->type == VRC_VOXEL_U8) o[i] = job->value_code[((const uint8_t *)v->voxels)[at]];
        else o[i] = job->value_code[((const uint16_t *)v->voxels)[at]];
    }
    for (y = 0; y < ny; y++) {
        uint8_t *r = o + (size_t)y * v->stride_y;
        for (x = 0; x + 1 < nx; x++) r[x] = r[x] > r[x + 1] ? r[x] : r[x + 1];
    }
    for (y = 0; y + 1 < ny; y++) {
        uint8_t *r = o + (size_t)y * v->stride_y, *up = r + v->stride_y;
        for (x = 0; x < nx; x++) r[x] = r[x] > up[x] ? r[x] : up[x];
    }
    return VRC_OK;
}

/* Row y of every slice: the highest over z, z + 1, in place from the front
 * (slice z + 1 is read before it is changed). */
static vrc_result code_rows(void *ctx, size_t task, int worker)
{
    const code_job *job = (const code_job *)ctx;
    const vrc_volume *v = job->v;
    const int32_t nx = v->dims[0], nz = v->dims[2];
    int32_t x, z;
    (void)worker;
    for (z = 0; z + 1 < nz; z++) {
        uint8_t *r = job->out + (size_t)z * v->stride_z + task * v->stride_y, *up = r + v->stride_z;
        for (x = 0; x < nx; x++) r[x] = r[x] > up[x] ? r[x] : up[x];
    }
    return VRC_OK;
}

const uint8_t *vrc__volume_cell_codes(const vrc_volume *v, int threads)
{
    vrc_volume *w = (vrc_volume *)v;
    const uint8_t *kept = __atomic_load_n(&v->cell_code, __ATOMIC_ACQUIRE);
    if (kept || v->no_air_blocks) return kept;
    pthread_mutex_lock(&w->derived_lock);
    if (!w->cell_code_tried) {
        size_t voxels = v->stride_z * (size_t)v->dims[2];
        uint8_t *out = (uint64_t)voxels <= v->diffs_limit ? (uint8_t *)vrc__malloc_big(voxels, 1) : NULL;
        uint8_t *value_code = NULL;
        w->cell_code_tried = 1;
        if (out && (v->type == VRC_VOXEL_U8 || v->type == VRC_VOXEL_U16)) {
            size_t values = v->type == VRC_VOXEL_U8 ? 256 : 65536, i;
            value_code = (uint8_t *)vrc__malloc(values);
            if (value_code)
                for (i = 0; i < values; i++) value_code[i] = density_code(v->lut[i]);
            else {
                free(out);
                out = NULL;
            }
        }
        if (out) {
            code_job job;
            job.v = v;
            job.value_code = value_code;
            job.out = out;
            if (vrc__parallel_for(threads, (size_t)v->dims[2], code_slice, &job, NULL, NULL) == VRC_OK &&
                vrc__parallel_for(threads, (size_t)v->dims[1], code_rows, &job, NULL, NULL) == VRC_OK)
                __atomic_store_n(&w->cell_code, (const uint8_t *)out, __ATOMIC_RELEASE);
            else
                free(out);
        }
        free(value_code);
    }
    pthread_mutex_unlock(&w->derived_lock);
    return __atomic_load_n(&v->cell_code, __ATOMIC_ACQUIRE);
}

uint64_t vrc_volume_kept_bytes(const vrc_volume *volume)
{
    uint64_t bytes = 0;
    if (!volume) return 0;
    if (vrc__volume_differences_kept(volume))
        bytes += (uint64_t)volume->stride_z * (uint64_t)volume->dims[2] * 3 * sizeof(float) + sizeof(float);
    if (__atomic_load_n(&volume->cell_code, __ATOMIC_ACQUIRE))
        bytes += (uint64_t)volume->stride_z * (uint64_t)volume->dims[2];
    if (__atomic_load_n(&volume->block_max, __ATOMIC_ACQUIRE))
        bytes += (uint64_t)volume->block_dims[0] * (uint64_t)volume->block_dims[1] * (uint64_t)volume->block_dims[2] *
                 sizeof(float);
    return bytes;
}
