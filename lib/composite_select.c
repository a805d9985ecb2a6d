/* lib/composite_select.c - composite a subset of a job's rays (see
 * composite_select.h): runs of one row through the store's loop. */
#include "composite_select.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#define SELECT_BAND_ROWS 4

typedef struct select_task {
    const vrc__composite_job *job;
    const vrc__store *store;
    const vrc__select *sel;
    int32_t x0, y0, w, h;
    uint64_t *rays; /* per task */
    float *scratch; /* GRID, GRID_ONLY, GRID_MASK: a row of x0 + w pixels per worker */
    size_t scratch_floats;
    int32_t *columns; /* MASK, GRID_MASK: w columns per worker */
} select_task;

/* Composite columns [x0, x1) of row y, every step-th. */
static uint64_t run(const select_task *t, int32_t y, int32_t x0, int32_t x1, int32_t step)
{
    vrc__composite_job j = *t->job;
    if (x0 >= x1) return 0;
    j.x0 = x0;
    j.x1 = x1;
    j.x_step = step;
    t->store->composite_rows(&j, y, y + 1);
    return (uint64_t)((x1 - x0 + step - 1) / step);
}

/* The first and last offset (from the rectangle's corner) whose nearest
 * grid index is g: offset d goes to (d + (k - 1) / 2) / k, the lower one on
 * a tie, the last grid index taking everything after it. */
static void grid_block(int32_t g, int32_t k, int32_t len, int32_t *lo, int32_t *hi)
{
    int32_t last = (len - 1) / k, half = (k - 1) / 2;
    *lo = g == 0 ? 0 : g * k - half;
    *hi = g == last ? len - 1 : (g + 1) * k - half - 1;
}

/* Store the n floats of src at dst (a row of the image), written once and
 * not read again here: streaming stores where SSE2 has them (dst 16-byte
 * aligned), so the lines are not first read from memory. A task that
 * streams ends with grid_stores_done. */
static void store_row(float *dst, const float *src, size_t n)
{
#if defined(__SSE2__)
    if (((uintptr_t)dst & 15) == 0) {
        size_t i;
        for (i = 0; i < n; i += 4) _mm_stream_ps(dst + i, _mm_loadu_ps(src + i));
        return;
    }
#endif
    memcpy(dst, src, n * sizeof(float));
}

/* Order the streaming stores before the task ends, so the caller sees them
 * once the workers are joined. */
static void grid_stores_done(void)
{
#if defined(__SSE2__)
    _mm_sfence();
#endif
}

/* The block summaries of row y over columns [x0, x1), from the masks the
 * rays there now have. */
static void mask_blocks_update(const select_task *t, int32_t y, int32_t x0, int32_t x1)
{
    const int32_t width = t->job->cache->width;
    const uint64_t *mask = t->job->ray_mask + (size_t)y * (size_t)width;
    uint64_t *blocks;
    int32_t b;
    if (!t->sel->mask_blocks) return;
    blocks = t->sel->mask_blocks + (size_t)y * vrc__mask_blocks_per_row(width);
    for (b = x0 / VRC__MASK_BLOCK; b <= (x1 - 1) / VRC__MASK_BLOCK; b++) {
        const int32_t e = (b + 1) * VRC__MASK_BLOCK < width ? (b + 1) * VRC__MASK_BLOCK : width;
        uint64_t m = 0;
        int32_t x;
        for (x = b * VRC__MASK_BLOCK; x < e; x++) m |= mask[x];
        blocks[b] = m;
    }
}

/* Composite the rays of grid row g into scratch: ray x at scratch[4x] (a
 * stride of 0 puts every row's pixel x there). */
static uint64_t grid_composite(const select_task *t, int32_t g, float *scratch)
{
    vrc__composite_job j = *t->job;
    const int32_t k = t->sel->k, y = t->y0 + g * k;
    j.pixels = scratch;
    j.stride = 0;
    j.x0 = t->x0;
    j.x1 = t->x0 + t->w;
    j.x_step = k;
    t->store->composite_rows(&j, y, y + 1);
    return (uint64_t)((t->w - 1) / k + 1);
}

/* GRID: task g composites grid row g into the worker's scratch row, widens
 * each ray there to the columns nearest it and stores that row once into
 * each image row nearest the grid row: every pixel of the rectangle is
 * written once, and none is read. */
static uint64_t grid_row(const select_task *t, int32_t g, float *scratch)
{
    const vrc__composite_job *job = t->job;
    const int32_t k = t->sel->k;
    float *line = scratch + 4 * (size_t)t->x0;
    int32_t gx, lo, hi, x, yy, ylo, yhi;
    uint64_t n = grid_composite(t, g, scratch);
    /* in place, left to right: block gx ends before ray gx + 1 */
    for (gx = 0; gx <= (t->w - 1) / k; gx++) {
        float v[4];
        memcpy(v, line + 4 * (size_t)(gx * k), sizeof v);
        grid_block(gx, k, t->w, &lo, &hi);
        for (x = lo; x <= hi; x++) memcpy(line + 4 * (size_t)x, v, sizeof v);
    }
    grid_block(g, k, t->h, &ylo, &yhi);
    for (yy = ylo; yy <= yhi; yy++)
        store_row(job->pixels + 4 * ((size_t)(t->y0 + yy) * (size_t)job->stride + (size_t)t->x0), line, 4 * (size_t)t->w);
    grid_stores_done();
    if (job->ray_mask) mask_blocks_update(t, t->y0 + g * k, t->x0, t->x0 + t->w); /* for GRID_MASK next */
    return n;
}

/* MASK, GRID_MASK: the columns x0, x0 + step, ... of row y whose rays'
 * bins meet the change, into `columns`; returns how many. Most rays of a
 * narrow edit are untouched: a block of rays the change misses is passed
 * whole. Inline, so that each caller's step is a constant (no division a
 * block). */
static VRC__ALWAYS_INLINE int32_t list_changed(const select_task *t, int32_t y, int32_t step, int32_t *columns)
{
    const int32_t width = t->job->cache->width, x1 = t->x0 + t->w;
    const uint64_t *mask = t->job->ray_mask + (size_t)y * (size_t)width, change = t->sel->change;
    const uint64_t *blocks = t->sel->mask_blocks ? t->sel->mask_blocks + (size_t)y * vrc__mask_blocks_per_row(width) : NULL;
    int32_t x = t->x0, n = 0;
    while (x < x1) {
        if (blocks && !(blocks[x / VRC__MASK_BLOCK] & change)) { /* on to the next block's first column */
            const int32_t next = (x / VRC__MASK_BLOCK + 1) * VRC__MASK_BLOCK;
            x += (next - x + step - 1) / step * step;
            continue;
        }
        if (mask[x] & change) columns[n++] = x;
        x += step;
    }
    return n;
}

/* Composite the n (>= 1) listed rays of row y, `step` apart or more, in one
 * call into `pixels` (`stride` floats x 4 a row; 0: a scratch row), which
 * rewrites their masks; then the summaries of their blocks, each once (the
 * columns ascend). */
static void composite_listed(const select_task *t, int32_t y, int32_t step, int32_t *columns, int32_t n,
                             float *pixels, int32_t stride)
{
    vrc__composite_job j = *t->job;
    int32_t i;
    j.pixels = pixels;
    j.stride = stride;
    j.x0 = columns[0];
    j.x1 = columns[n - 1] + 1;
    j.x_step = step; /* (grid rays lie k apart: the loop then prefetches ahead) */
    j.columns = columns;
    j.n_columns = n;
    t->store->composite_rows(&j, y, y + 1);
    for (i = 0; i < n; i++)
        if (i == 0 || columns[i] / VRC__MASK_BLOCK != columns[i - 1] / VRC__MASK_BLOCK)
            mask_blocks_update(t, y, columns[i], columns[i] + 1);
}

/* GRID_MASK: the rays of grid row g whose bins meet the change, composited
 * into the worker's scratch row, each then copied to its block of the
 * image. A block row is a few pixels, so plain stores. */
static uint64_t grid_mask_row(const select_task *t, int32_t g, float *scratch, int32_t *columns)
{
    const vrc__composite_job *job = t->job;
    const int32_t k = t->sel->k, y = t->y0 + g * k, n = list_changed(t, y, k, columns);
    int32_t i, ylo, yhi, yy;
    if (n == 0) return 0;
    composite_listed(t, y, k, columns, n, scratch, 0);
    grid_block(g, k, t->h, &ylo, &yhi);
    for (i = 0; i < n; i++) {
        const float *v = scratch + 4 * (size_t)columns[i];
        int32_t lo, hi, xx;
        grid_block((columns[i] - t->x0) / k, k, t->w, &lo, &hi);
        for (yy = ylo; yy <= yhi; yy++) {
            float *dst = job->pixels + 4 * ((size_t)(t->y0 + yy) * (size_t)job->stride + (size_t)(t->x0 + lo));
            for (xx = lo; xx <= hi; xx++, dst += 4) memcpy(dst, v, 4 * sizeof(float));
        }
    }
    return (uint64_t)n;
}

/* GRID_ONLY: task g composites grid row g and stores its rays side by side
 * in row g of the grid image. */
static uint64_t grid_only_row(const select_task *t, int32_t g, float *scratch)
{
    const int32_t k = t->sel->k;
    float *out = t->sel->grid + 4 * (size_t)g * (size_t)t->sel->grid_stride;
    uint64_t n = grid_composite(t, g, scratch), i;
    for (i = 0; i < n; i++) memcpy(out + 4 * i, scratch + 4 * ((size_t)t->x0 + i * (size_t)k), 4 * sizeof(float));
    return n;
}

/* REST: the rays of row y that are not on the grid. */
static uint64_t rest_row(const select_task *t, int32_t y)
{
    const int32_t k = t->sel->k, x1 = t->x0 + t->w;
    int32_t x;
    uint64_t n = 0;
    if ((y - t->y0) % k != 0) return run(t, y, t->x0, x1, 1);
    for (x = t->x0; x < x1; x += k) n += run(t, y, x + 1, x + k < x1 ? x + k : x1, 1);
    return n;
}

/* MASK: the rays of row y whose bins meet the change, listed and
 * composited in one call (a narrow edit's rays lie in short runs). */
static uint64_t mask_row(const select_task *t, int32_t y, int32_t *columns)
{
    const int32_t n = list_changed(t, y, 1, columns);
    if (n) composite_listed(t, y, 1, columns, n, t->job->pixels, t->job->stride);
    return (uint64_t)n;
}

static vrc_result select_band(void *ctx, size_t task, int worker)
{
    select_task *t = (select_task *)ctx;
    int32_t y, y0, y1, *columns;
    uint64_t n = 0;
    columns = t->columns ? t->columns + (size_t)worker * (size_t)t->w : NULL;
    if (t->sel->mode == VRC__SELECT_GRID || t->sel->mode == VRC__SELECT_GRID_ONLY || t->sel->mode == VRC__SELECT_GRID_MASK) {
        float *scratch = t->scratch + (size_t)worker * t->scratch_floats;
        t->rays[task] = t->sel->mode == VRC__SELECT_GRID        ? grid_row(t, (int32_t)task, scratch)
                        : t->sel->mode == VRC__SELECT_GRID_ONLY ? grid_only_row(t, (int32_t)task, scratch)
                                                                : grid_mask_row(t, (int32_t)task, scratch, columns);
        return VRC_OK;
    }
    y0 = t->y0 + (int32_t)task * SELECT_BAND_ROWS;
    y1 = y0 + SELECT_BAND_ROWS < t->y0 + t->h ? y0 + SELECT_BAND_ROWS : t->y0 + t->h;
    for (y = y0; y < y1; y++) {
        if (t->sel->mode == VRC__SELECT_REST) n += rest_row(t, y);
        else if (t->sel->mode == VRC__SELECT_MASK) n += mask_row(t, y, columns);
        else {
            n += run(t, y, t->x0, t->x0 + t->w, 1);
            if (t->job->ray_mask) mask_blocks_update(t, y, t->x0, t->x0 + t->w);
        }
    }
    t->rays[task] = n;
    return VRC_OK;
}

vrc_result vrc__composite_select(const vrc__composite_job *job, const vrc__composite_params *params,
                                 const vrc__select *sel, uint64_t *rays)
{
    const int grid = sel->mode == VRC__SELECT_GRID || sel->mode == VRC__SELECT_GRID_ONLY || sel->mode == VRC__SELECT_GRID_MASK;
    const int listed = sel->mode == VRC__SELECT_MASK || sel->mode == VRC__SELECT_GRID_MASK;
    const int workers = params->threads > 1 ? params->threads : 1;
    const int32_t *rect = params->rect;
    select_task t;
    size_t tasks, i;
    vrc_result rc;
    t.job = job;
    t.store = vrc__store_for(job->cache->storage);
    t.sel = sel;
    t.x0 = rect[0];
    t.y0 = rect[1];
    t.w = rect[2];
    t.h = rect[3];
    if (grid) tasks = (size_t)((t.h - 1) / sel->k + 1);
    else tasks = ((size_t)t.h + SELECT_BAND_ROWS - 1) / SELECT_BAND_ROWS;
    t.scratch_floats = 4 * (size_t)(t.x0 + t.w);
    t.scratch = grid ? (float *)vrc__malloc_array((size_t)workers, t.scratch_floats * sizeof(float)) : NULL;
    t.columns = listed ? (int32_t *)vrc__malloc_array((size_t)workers * (size_t)t.w, sizeof(int32_t)) : NULL;
    t.rays = (uint64_t *)vrc__calloc(tasks, sizeof(uint64_t));
    if (!t.rays || (grid && !t.scratch) || (listed && !t.columns)) {
        free(t.rays);
        free(t.scratch);
        free(t.columns);
        return vrc__error(VRC_ENOMEM, "composite: out of memory for %zu tasks", tasks);
    }
    rc = vrc__parallel_for_on(params->pool, workers, tasks, select_band, &t, NULL, NULL);
    if (rays) {
        *rays = 0;
        for (i = 0; i < tasks; i++) *rays += t.rays[i];
    }
    free(t.rays);
    free(t.scratch);
    free(t.columns);
    return rc;
}
