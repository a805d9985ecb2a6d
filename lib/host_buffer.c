/* lib/host_buffer.c - composite straight into a host's pixel buffer.
 *
 * Each worker composites one row at a time (the store's composite loop
 * with a stride of 0 puts pixel x at row[4x], whatever the row): float
 * buffers straight into their own row, RGBA8 into a row of float scratch
 * of the worker's that is then converted. No image of the cache's size is
 * ever made, and the float pixels are vrc_composite's bit for bit. */
#include "internal.h"

#include <stdlib.h>
#include <string.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#define VRC__BAND_ROWS 4

vrc_result vrc_host_buffer_init(vrc_host_buffer *buffer, uint32_t version)
{
    static const vrc_host_buffer defaults = VRC_HOST_BUFFER_INIT;
    vrc_result rc;
    VRC__CHECK_ARG(buffer != NULL, "buffer");
    rc = vrc__check_version(version, VRC_HOST_BUFFER_VERSION, "vrc_host_buffer");
    if (rc != VRC_OK) return rc;
    *buffer = defaults;
    vrc__clear_error();
    return VRC_OK;
}

typedef struct buffer_task {
    vrc__composite_job job;      /* pixels and stride set per row */
    const vrc__store *store;
    const vrc_host_buffer *buf;
    size_t stride;               /* bytes per buffer row */
    int32_t y0, y1;
    float *scratch;              /* [workers][4 * width] */
    size_t scratch_floats;       /* per worker */
} buffer_task;

#if defined(__SSE2__)
/* One RGBA8 pixel from four floats with the scalar arithmetic: clamp to
 * [0, 1], c * 255 + 0.5 in float, truncate (as the C cast), pack. */
static VRC__ALWAYS_INLINE void pixel_rgba8_sse(__m128 c, uint8_t *o)
{
    __m128i v;
    int packed;
    c = _mm_min_ps(_mm_max_ps(c, _mm_setzero_ps()), _mm_set1_ps(1.0f));
    v = _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(c, _mm_set1_ps(255.0f)), _mm_set1_ps(0.5f)));
    v = _mm_packs_epi32(v, v);
    packed = _mm_cvtsi128_si32(_mm_packus_epi16(v, v));
    memcpy(o, &packed, 4);
}
#endif

/* The buffer's row of image row y. */
static uint8_t *buffer_row(const buffer_task *t, int32_t y)
{
    const vrc_host_buffer *b = t->buf;
    const int32_t dst_y = b->flags & VRC_BUFFER_FLIP_Y ? b->height - 1 - y : y;
    return (uint8_t *)b->pixels + (size_t)dst_y * t->stride;
}

/* One converted row: premultiplied floats to the host's format (floats in
 * place when row is the buffer's own). */
static void convert_row(const buffer_task *t, const float *row, int32_t y)
{
    const vrc_host_buffer *b = t->buf;
    const int straight = (b->flags & VRC_BUFFER_STRAIGHT_ALPHA) != 0;
    uint8_t *dst = buffer_row(t, y);
    int32_t x;
    if (b->format == VRC_BUFFER_RGBA32F && !straight) return; /* composited in place */
    if (!straight) { /* RGBA8 premultiplied: the common case, a pixel at a time */
        size_t i = 4 * (size_t)t->job.x0;
        const size_t i1 = 4 * (size_t)t->job.x1;
#if defined(__SSE2__)
        for (; i < i1; i += 4) pixel_rgba8_sse(_mm_loadu_ps(row + i), dst + i);
#endif
        for (; i < i1; i++) {
            float c = row[i] < 0.0f ? 0.0f : row[i] > 1.0f ? 1.0f : row[i];
            dst[i] = (uint8_t)(c * 255.0f + 0.5f);
        }
        return;
    }
    for (x = t->job.x0; x < t->job.x1; x++) {
        const float *p = row + 4 * (size_t)x;
        const float k = p[3] > 0.0f ? 1.0f / p[3] : 0.0f;
        float v[4];
        int ch;
        for (ch = 0; ch < 3; ch++) v[ch] = p[ch] * k;
        v[3] = p[3];
        if (b->format == VRC_BUFFER_RGBA32F) {
            memcpy(dst + 16 * (size_t)x, v, sizeof v);
        } else {
#if defined(__SSE2__)
            pixel_rgba8_sse(_mm_loadu_ps(v), dst + 4 * (size_t)x);
            continue;
#endif
            uint8_t *o = dst + 4 * (size_t)x;
            for (ch = 0; ch < 4; ch++) {
                float c = v[ch] < 0.0f ? 0.0f : v[ch] > 1.0f ? 1.0f : v[ch];
                o[ch] = (uint8_t)(c * 255.0f + 0.5f);
            }
        }
    }
}

static vrc_result buffer_band(void *ctx, size_t task, int worker)
{
    const buffer_task *t = (const buffer_task *)ctx;
    int32_t y0 = t->y0 + (int32_t)task * VRC__BAND_ROWS, y;
    int32_t y1 = y0 + VRC__BAND_ROWS < t->y1 ? y0 + VRC__BAND_ROWS : t->y1;
    vrc__composite_job job = t->job;
    const int in_place = t->buf->format == VRC_BUFFER_RGBA32F;
    job.stride = 0;
    for (y = y0; y < y1; y++) {
        /* float rows are 4-byte aligned (checked): composite into them */
        job.pixels = in_place ? (float *)(void *)buffer_row(t, y) : t->scratch + (size_t)worker * t->scratch_floats;
        t->store->composite_rows(&job, y, y + 1);
        convert_row(t, job.pixels, y);
    }
    return VRC_OK;
}

vrc_result vrc_composite_to_buffer(const vrc_host_buffer *buffer, const vrc_cache *cache, const vrc_tf *tf,
                                   const vrc_composite_options *opts)
{
    vrc__composite_params params;
    vrc__tables tables;
    buffer_task t;
    size_t pixel_bytes, row_bytes, bands, workers;
    vrc_result rc;

    VRC__CHECK_ARG(buffer != NULL, "buffer");
    VRC__CHECK_ARG(cache != NULL, "cache");
    VRC__CHECK_ARG(tf != NULL, "tf");
    rc = vrc__check_version(buffer->version, VRC_HOST_BUFFER_VERSION, "vrc_host_buffer");
    if (rc != VRC_OK) return rc;
    if (buffer->format != VRC_BUFFER_RGBA8 && buffer->format != VRC_BUFFER_RGBA32F)
        return vrc__error(VRC_EINVAL, "vrc_composite_to_buffer: unknown format %u", (unsigned)buffer->format);
    if ((buffer->flags & ~(VRC_BUFFER_FLIP_Y | VRC_BUFFER_STRAIGHT_ALPHA)) || buffer->reserved)
        return vrc__error(VRC_EINVAL, "vrc_composite_to_buffer: unknown flags 0x%x", (unsigned)buffer->flags);
    if (!buffer->pixels) return vrc__error(VRC_EINVAL, "vrc_composite_to_buffer: the buffer has no pixels");
    if (buffer->width != cache->width || buffer->height != cache->height)
        return vrc__error(VRC_EMISMATCH, "vrc_composite_to_buffer: buffer is %dx%d but the cache is %dx%d",
                          (int)buffer->width, (int)buffer->height, (int)cache->width, (int)cache->height);
    pixel_bytes = buffer->format == VRC_BUFFER_RGBA8 ? 4 : 16;
    row_bytes = (size_t)cache->width * pixel_bytes; /* sides are at most 16384: no overflow */
    t.stride = buffer->stride ? buffer->stride : row_bytes;
    if (t.stride < row_bytes)
        return vrc__error(VRC_EINVAL, "vrc_composite_to_buffer: stride %zu is below a row's %zu bytes", t.stride,
                          row_bytes);
    if (buffer->format == VRC_BUFFER_RGBA32F && (((uintptr_t)buffer->pixels | t.stride) & 3u))
        return vrc__error(VRC_EINVAL, "vrc_composite_to_buffer: float pixels and stride must be 4-byte aligned");

    rc = vrc__composite_setup(&t.job, &tables, &params, cache, tf, opts);
    if (rc != VRC_OK) return rc;
    t.store = vrc__store_for(cache->storage);
    t.buf = buffer;
    t.y0 = params.rect[1];
    t.y1 = params.rect[1] + params.rect[3];
    t.scratch_floats = 4 * (size_t)cache->width;
    workers = (size_t)params.threads;
    t.scratch = (float *)vrc__malloc_array(workers, t.scratch_floats * sizeof(float));
    if (!t.scratch) {
        vrc__tables_free(&tables);
        return vrc__error(VRC_ENOMEM, "vrc_composite_to_buffer: out of memory for %zu rows of scratch", workers);
    }
    bands = ((size_t)params.rect[3] + VRC__BAND_ROWS - 1) / VRC__BAND_ROWS;
    rc = vrc__parallel_for_on(params.pool, params.threads, bands, buffer_band, &t, NULL, NULL);
    if (rc == VRC_OK) rc = vrc__composite_depth(&t.job, &params);
    free(t.scratch);
    vrc__tables_free(&tables);
    if (rc != VRC_OK) return rc;
    vrc__clear_error();
    return VRC_OK;
}
